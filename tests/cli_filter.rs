//! The `seakeep filter` command line: its contract (JSON, CSV in and out) and its errors.

use crate::common::seakeep;
use std::path::{Path, PathBuf};

use seakeep::dsp::design::{BandType, cheby1};
use seakeep::dsp::sos::{sosfilt, sosfiltfilt};
use seakeep::table::NumericTable;

fn tmp(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("seakeep-cli-filter-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}

/// A failing run: exit code 2, one line on stderr naming `needle`, no panic.
fn assert_fails(args: &[&str], needle: &str) {
    let out = seakeep(args);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
    assert!(err.contains(needle), "{args:?}: '{err}' lacks '{needle}'");
    assert!(!err.contains("panicked"), "{args:?} panicked: {err}");
    assert_eq!(
        err.trim_end().lines().count(),
        1,
        "{args:?}: one line expected: {err}"
    );
}

#[test]
fn design_json_has_the_sections_of_the_library() {
    let out = seakeep(&[
        "filter",
        "design",
        "--family",
        "cheby1",
        "--order",
        "2",
        "--btype",
        "bandpass",
        "--cutoff",
        "0.5",
        "5",
        "--ripple-db",
        "0.5",
        "--fs",
        "200",
        "--json",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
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
    let flags = seakeep(&[
        "filter",
        "design",
        "--family",
        "cheby1",
        "--order",
        "2",
        "--btype",
        "lowpass",
        "--cutoff",
        "5",
        "--ripple-db",
        "0.5",
        "--fs",
        "100",
        "--json",
    ]);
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
            let out = seakeep(&[
                "filter",
                "design",
                "--spec",
                path.to_str().unwrap(),
                "--fs",
                "200",
            ]);
            assert!(
                out.status.success(),
                "{}: {}",
                path.display(),
                String::from_utf8_lossy(&out.stderr)
            );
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
        let out = seakeep(&[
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
        ]);
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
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
    let out = seakeep(&[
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
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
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
    let base = [
        "filter", "design", "--family", "cheby1", "--btype", "lowpass", "--fs", "200",
    ];
    let with = |extra: &[&'static str]| [base.as_slice(), extra].concat();
    assert_fails(
        &with(&["--order", "0", "--cutoff", "5", "--ripple-db", "0.5"]),
        "order 0",
    );
    assert_fails(
        &with(&["--order", "2", "--cutoff", "100", "--ripple-db", "0.5"]),
        "cutoff 100 Hz is at or above Nyquist 100 Hz",
    );
    assert_fails(
        &with(&["--order", "2", "--cutoff", "0", "--ripple-db", "0.5"]),
        "cutoff 0 Hz",
    );
    assert_fails(
        &with(&["--order", "2", "--cutoff", "5", "--ripple-db", "-1"]),
        "ripple -1 dB",
    );
    assert_fails(
        &with(&["--order", "2", "--cutoff", "5"]),
        "needs a pass-band ripple",
    );
    assert_fails(
        &[
            "filter", "design", "--family", "butter", "--order", "2", "--btype", "bandpass",
            "--cutoff", "5", "1", "--fs", "200",
        ],
        "band edges must be increasing; got 5 Hz >= 1 Hz",
    );
    assert_fails(
        &[
            "filter", "design", "--family", "butter", "--order", "2", "--btype", "bandpass",
            "--cutoff", "2", "2", "--fs", "200",
        ],
        "band edges must be increasing",
    );
    assert_fails(
        &[
            "filter", "design", "--family", "ellip", "--order", "2", "--btype", "lowpass",
            "--cutoff", "5", "--fs", "200",
        ],
        "unknown filter family 'ellip'",
    );
    assert_fails(
        &[
            "filter", "design", "--family", "butter", "--order", "2", "--btype", "notch",
            "--cutoff", "5", "--fs", "200",
        ],
        "unknown band type 'notch'",
    );
    assert_fails(
        &[
            "filter",
            "design",
            "--spec",
            "filters/missing.toml",
            "--fs",
            "200",
        ],
        "filters/missing.toml",
    );
}

#[test]
fn bad_signals_fail_naming_file_row_and_column() {
    let design = [
        "filter",
        "apply",
        "--spec",
        "filters/heave-bandpass.toml",
        "--fs",
        "200",
    ];
    let run = |name: &str, body: &str, mode: &'static str, needle: &str| {
        let input = tmp(name);
        std::fs::write(&input, body).unwrap();
        let output = tmp(&format!("{name}.out"));
        let args = [
            design.as_slice(),
            &[
                "--mode",
                mode,
                "--input",
                input.to_str().unwrap(),
                "--output",
                output.to_str().unwrap(),
            ],
        ]
        .concat();
        assert_fails(&args, needle);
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
