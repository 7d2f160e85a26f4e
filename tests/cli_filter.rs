//! The `seakeep filter` command line: its contract (JSON, CSV in and out) and its errors.

use crate::common::{assert_fails, seakeep, seakeep_ok};
use std::path::{Path, PathBuf};

use seakeep::dsp::design::{BandType, cheby1};
use seakeep::dsp::sos::{sosfilt, sosfiltfilt};
use seakeep::table::NumericTable;

fn tmp(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("seakeep-cli-filter-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}

/// `filter design --json` of an order-2 cheby1 with 0.5 dB ripple.
fn cheby1_json(
    btype: &'static str,
    cutoff: &[&'static str],
    fs: &'static str,
) -> Vec<&'static str> {
    let head = [
        "filter", "design", "--family", "cheby1", "--order", "2", "--btype", btype, "--cutoff",
    ];
    let tail = ["--ripple-db", "0.5", "--fs", fs, "--json"];
    [&head[..], cutoff, &tail].concat()
}

/// `filter apply` of the heave band-pass at 200 Hz in `mode`, `input` to `output`.
fn apply_args<'a>(mode: &'a str, input: &'a Path, output: &'a Path) -> [&'a str; 12] {
    [
        "filter",
        "apply",
        "--spec",
        "filters/heave-bandpass.toml",
        "--fs",
        "200",
        "--mode",
        mode,
        "--input",
        input.to_str().unwrap(),
        "--output",
        output.to_str().unwrap(),
    ]
}

#[test]
fn design_json_has_the_sections_of_the_library() {
    let out = seakeep_ok(&cheby1_json("bandpass", &["0.5", "5"], "200"));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let want = cheby1(2, 0.5, &[0.5, 5.0], BandType::Bandpass, 200.0).unwrap();
    let rows = v["sos"].as_array().unwrap();
    assert_eq!(rows.len(), want.n_sections());
    for (row, w) in rows.iter().zip(want.sections()) {
        let got: Vec<f64> = row
            .as_array()
            .unwrap()
            .iter()
            .map(|c| c.as_f64().unwrap())
            .collect();
        assert_eq!(got, w.to_vec());
    }
    assert_eq!(v["zpk"]["poles"].as_array().unwrap().len(), 4);
}

#[test]
fn design_from_a_spec_file_equals_the_flags() {
    let spec = seakeep(&[
        "filter",
        "design",
        "--spec",
        "filters/heave-lowpass.toml",
        "--fs",
        "100",
        "--json",
    ]);
    let flags = seakeep(&cheby1_json("lowpass", &["5"], "100"));
    let a: serde_json::Value = serde_json::from_slice(&spec.stdout).unwrap();
    let b: serde_json::Value = serde_json::from_slice(&flags.stdout).unwrap();
    assert_eq!(a["sos"], b["sos"]);
}

#[test]
fn every_shipped_filter_file_designs() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("filters");
    let mut n = 0;
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        // washout-*.toml are washout specs (tests/washout_*.rs), not filter designs.
        let washout = path
            .file_name()
            .is_some_and(|n| n.to_string_lossy().starts_with("washout-"));
        if path.extension().is_some_and(|e| e == "toml") && !washout {
            seakeep_ok(&[
                "filter",
                "design",
                "--spec",
                path.to_str().unwrap(),
                "--fs",
                "200",
            ]);
            n += 1;
        }
    }
    assert!(n >= 4);
}

#[test]
fn apply_filters_every_column_but_t() {
    let fs = 200.0;
    let n = 2000;
    let t: Vec<f64> = (0..n).map(|i| i as f64 / fs).collect();
    let a: Vec<f64> = t
        .iter()
        .map(|t| (2.0 * std::f64::consts::PI * 1.2 * t).sin() + 0.1 * t)
        .collect();
    let b: Vec<f64> = t
        .iter()
        .map(|t| (2.0 * std::f64::consts::PI * 9.0 * t).cos())
        .collect();
    let input = tmp("in.csv");
    NumericTable::new(
        vec!["t".into(), "a".into(), "b".into()],
        vec![t.clone(), a.clone(), b.clone()],
    )
    .unwrap()
    .write_csv(&input)
    .unwrap();
    let sos = cheby1(2, 0.5, &[0.5, 5.0], BandType::Bandpass, fs).unwrap();
    for (mode, f) in [
        ("zero-phase", sosfiltfilt as fn(&_, &_) -> _),
        ("causal", sosfilt),
    ] {
        let output = tmp(&format!("out-{mode}.csv"));
        seakeep_ok(&apply_args(mode, &input, &output));
        let got = NumericTable::read_csv(&output).unwrap();
        assert_eq!(got.names(), ["t", "a", "b"]);
        assert_eq!(got.column("t").unwrap(), t.as_slice());
        // CSV keeps shortest round-trip digits, so the values are exact.
        assert_eq!(got.column("a").unwrap(), f(&sos, &a).unwrap().as_slice());
        assert_eq!(got.column("b").unwrap(), f(&sos, &b).unwrap().as_slice());
    }
}

#[test]
fn response_table_has_digital_and_analog_columns() {
    let out = seakeep_ok(&[
        "filter",
        "response",
        "--spec",
        "filters/heave-highpass.toml",
        "--fs",
        "200",
        "--analog",
        "--points",
        "50",
    ]);
    let t = NumericTable::from_reader(out.stdout.as_slice(), "stdout").unwrap();
    assert_eq!(t.n_rows(), 50);
    let f = t.column("f_hz").unwrap();
    let d = t.column("digital_mag_db").unwrap();
    let a = t.column("analog_mag_db").unwrap();
    // Far above the 0.5 Hz corner both are within the 0.5 dB ripple band; at 0.005 Hz both
    // are ~80 dB down (second order, two decades below the corner).
    let hi = f.iter().position(|&x| x > 5.0).unwrap();
    assert!(
        d[hi].abs() <= 0.5 + 1e-9 && a[hi].abs() <= 0.5 + 1e-9,
        "{} {}",
        d[hi],
        a[hi]
    );
    assert!(d[0] < -70.0 && a[0] < -70.0, "{} {}", d[0], a[0]);
    assert!(
        (d[0] - a[0]).abs() < 0.5,
        "the bilinear warping is small far below fs"
    );
}

#[test]
fn bad_designs_fail_with_the_value_named() {
    let design = |family: &'static str, btype: &'static str, extra: &[&'static str]| {
        let base = [
            "filter", "design", "--family", family, "--btype", btype, "--fs", "200",
        ];
        [base.as_slice(), extra].concat()
    };
    let cheby1 = |extra: &[&'static str]| design("cheby1", "lowpass", extra);
    let cases = [
        (
            cheby1(&["--order", "0", "--cutoff", "5", "--ripple-db", "0.5"]),
            "order 0",
        ),
        (
            cheby1(&["--order", "2", "--cutoff", "100", "--ripple-db", "0.5"]),
            "cutoff 100 Hz is at or above Nyquist 100 Hz",
        ),
        (
            cheby1(&["--order", "2", "--cutoff", "0", "--ripple-db", "0.5"]),
            "cutoff 0 Hz",
        ),
        (
            cheby1(&["--order", "2", "--cutoff", "5", "--ripple-db", "-1"]),
            "ripple -1 dB",
        ),
        (
            cheby1(&["--order", "2", "--cutoff", "5"]),
            "needs a pass-band ripple",
        ),
        (
            design(
                "butter",
                "bandpass",
                &["--order", "2", "--cutoff", "5", "1"],
            ),
            "band edges must be increasing; got 5 Hz >= 1 Hz",
        ),
        (
            design(
                "butter",
                "bandpass",
                &["--order", "2", "--cutoff", "2", "2"],
            ),
            "band edges must be increasing",
        ),
        (
            design("ellip", "lowpass", &["--order", "2", "--cutoff", "5"]),
            "unknown filter family 'ellip'",
        ),
        (
            design("butter", "notch", &["--order", "2", "--cutoff", "5"]),
            "unknown band type 'notch'",
        ),
        (
            vec![
                "filter",
                "design",
                "--spec",
                "filters/missing.toml",
                "--fs",
                "200",
            ],
            "filters/missing.toml",
        ),
    ];
    for (args, needle) in cases {
        assert_fails(&args, needle);
    }
}

#[test]
fn bad_signals_fail_naming_file_row_and_column() {
    let run = |name: &str, body: &str, mode: &'static str, needle: &str| {
        let input = tmp(name);
        std::fs::write(&input, body).unwrap();
        let output = tmp(&format!("{name}.out"));
        assert_fails(&apply_args(mode, &input, &output), needle);
    };
    let long: String = (0..100)
        .map(|i| format!("{i},{}\n", (i as f64 * 0.3).sin()))
        .collect();
    run(
        "text.csv",
        &format!("t,a\n{long}0.5,abc\n"),
        "causal",
        "line 102, column 'a': 'abc' is not a number",
    );
    run(
        "nan.csv",
        &format!("t,a\n{long}0.5,NaN\n"),
        "causal",
        "sample 100 of the signal is NaN",
    );
    run("empty.csv", "t,a\n", "causal", "the signal is empty");
    run(
        "short.csv",
        "t,a\n0,1\n0.005,2\n0.01,3\n",
        "zero-phase",
        "needs more than the padding of 15 samples",
    );
    run("ragged.csv", "t,a\n0,1\n0.005\n", "causal", "line 3");
}

#[test]
fn a_missing_file_is_one_line_naming_it_with_the_os_error_once() {
    for args in [
        &[
            "filter",
            "design",
            "--spec",
            "/nonexistent/spec.toml",
            "--fs",
            "200",
        ][..],
        &[
            "platform",
            "workspace",
            "--config",
            "/nonexistent/platform.toml",
        ][..],
        &["process", "/nonexistent/trial.toml", "--out", "/tmp/never"][..],
    ] {
        let o = seakeep(args);
        assert_eq!(o.status.code(), Some(2), "{args:?}");
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(err.lines().count(), 1, "{err}");
        assert!(err.contains("/nonexistent/"), "{err}");
        assert_eq!(err.matches("No such file or directory").count(), 1, "{err}");
    }
}
