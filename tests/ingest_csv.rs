//! CSV ingest: units (g, deg/s, deg), FRD → FLU, ms / ISO / declared-rate time, delimiters,
//! no header; and corrupt inputs (text in a numeric column, a missing mapped column, time
//! going backwards). Expected values come from the analytic truth of
//! `tests/fixtures/ingest/make_fixtures.py` and from `truth.json`, which it wrote.

use std::f64::consts::PI;
use std::path::PathBuf;

use seakeep::ingest::{FindingKind, Ingested, Severity, TrialSpec, load};

use crate::common::{ingest_fixture as fixture, trial_in};

const G: f64 = 9.80665;

fn trial(name: &str, body: &str) -> TrialSpec {
    trial_in("ingest-csv", name, body)
}

/// The FRD IMU CSV source, its sensor 1.2 m forward of and 0.4 m below the reference.
fn frd_imu() -> String {
    crate::common::frd_imu_source("position_m = [1.2, 0.0, -0.4]\n")
}

fn max_err(a: &[f64], b: impl Fn(usize) -> f64) -> f64 {
    a.iter()
        .enumerate()
        .map(|(i, v)| (v - b(i)).abs())
        .fold(0.0, f64::max)
}

#[test]
fn frd_accelerometer_at_rest_reads_plus_g_on_z() {
    let t = load(&trial(
        "rest",
        &format!(
            "[[source]]\npath = \"{}\"\nformat = \"csv\"\nframe = \"FRD\"\ntime = {{ column = \"t_s\", unit = \"s\" }}\nchannels.accel_x = {{ column = \"ax\", unit = \"g\" }}\nchannels.accel_z = {{ column = \"az\", unit = \"g\" }}\n",
            fixture("imu_rest_frd.csv")
        ),
    ))
    .unwrap();
    let az = t.channel("accel_z").unwrap();
    assert_eq!(az.len(), 300);
    assert!(
        az.iter().all(|v| *v == G),
        "FRD -1 g must read +9.80665 m/s² in FLU"
    );
    assert!(t.channel("accel_x").unwrap().iter().all(|v| *v == 0.0));
    assert!((t.fs_hz() - 100.0).abs() < 1e-9);
    assert_eq!(
        t.quality.errors() + t.quality.warnings(),
        0,
        "{}",
        t.quality
    );
}

/// The analytic truth of make_fixtures.py (FLU, SI) at t.
fn truth(name: &str, t: f64) -> f64 {
    let s = |f: f64, ph: f64| (2.0 * PI * f * t + ph).sin();
    match name {
        "accel_x" => 0.3 * s(0.7, 0.0),
        "accel_y" => 0.2 * s(1.1, 0.3),
        "accel_z" => G + 1.5 * s(1.5, 0.0),
        "gyro_x" => 0.2 * s(0.4, 0.0),
        "gyro_y" => 0.1 * (2.0 * PI * 0.6 * t).cos(),
        "gyro_z" => 0.05 * s(0.2, 0.0),
        "roll" => 0.15 * s(0.4, 0.0),
        "pitch" => 0.08 * s(0.6, 0.5),
        "yaw" => 0.6 + 0.05 * s(0.2, 0.0),
        _ => unreachable!(),
    }
}

#[test]
fn frd_g_degps_ms_csv_converts_to_si_flu() {
    let t: Ingested = load(&trial("frd", &frd_imu())).unwrap();
    assert_eq!(t.frame.height(), 2000);
    assert!((t.fs_hz() - 200.0).abs() < 1e-6, "{}", t.fs_hz());
    assert!(!t.quality.resampled);
    let ts = t.t_s();
    assert!(max_err(ts, |i| i as f64 / 200.0) < 1e-6);
    for name in [
        "accel_x", "accel_y", "accel_z", "gyro_x", "gyro_y", "gyro_z", "roll", "pitch", "yaw",
    ] {
        let v = t.channel(name).unwrap();
        // 17-digit CSV values of the analytic signal: agreement to rounding.
        let e = max_err(v, |i| truth(name, i as f64 / 200.0));
        assert!(e < 1e-12, "{name}: {e}");
    }
    let m = &t.meta.channels["accel_y"];
    assert_eq!((m.scale, m.frame_sign), (G, -1.0));
    assert_eq!(m.position_m, [1.2, 0.0, -0.4]);
    assert!((m.original_rate_hz - 200.0).abs() < 1e-6);
    assert_eq!(
        t.meta.channels["roll"].frame_sign, 1.0,
        "roll unchanged FRD → FLU"
    );
    assert_eq!(t.meta.channels["gyro_x"].scale, PI / 180.0);
    assert_eq!(
        t.meta.start_utc.as_deref(),
        Some("2026-06-01T10:00:00.000000Z")
    );
    assert_eq!(t.quality.errors(), 0, "{}", t.quality);
}

#[test]
fn no_header_tab_delimited_declared_rate() {
    let t = load(&trial(
        "rate",
        &format!(
            "[[source]]\npath = \"{}\"\nformat = \"csv\"\ndelimiter = \"\\\\t\"\nheader = false\nrate_hz = 100.0\nchannels.accel_x = {{ column = \"column_1\", unit = \"m/s^2\" }}\nchannels.accel_z = {{ column = \"column_3\", unit = \"m/s^2\" }}\n",
            fixture("imu_rate_noheader.tsv")
        ),
    ))
    .unwrap();
    assert_eq!(t.frame.height(), 500);
    assert!((t.fs_hz() - 100.0).abs() < 1e-9);
    assert!(max_err(t.t_s(), |i| i as f64 / 100.0) < 1e-12);
    assert!(
        max_err(t.channel("accel_x").unwrap(), |i| (2.0 * PI * i as f64
            / 100.0)
            .sin())
            < 1e-12
    );
    assert!(t.channel("accel_z").unwrap().iter().all(|v| *v == G));
    assert_eq!(t.quality.sources[0].time_source, "declared rate_hz = 100");
}

#[test]
fn iso_timestamps() {
    let t = load(&trial(
        "iso",
        &format!(
            "[[source]]\npath = \"{}\"\nformat = \"csv\"\ntime = {{ column = \"stamp\", unit = \"iso8601\" }}\nchannels.gyro_x = {{ column = \"gx_dps\", unit = \"deg/s\" }}\n",
            fixture("imu_iso.csv")
        ),
    ))
    .unwrap();
    assert_eq!(t.frame.height(), 250);
    assert!((t.fs_hz() - 50.0).abs() < 1e-6);
    // 90 deg/s amplitude is pi/2 rad/s.
    let e = max_err(t.channel("gyro_x").unwrap(), |i| {
        PI / 2.0 * (2.0 * PI * 0.5 * i as f64 / 50.0).sin()
    });
    assert!(e < 1e-12, "{e}");
    assert_eq!(
        t.meta.start_utc.as_deref(),
        Some("2026-06-01T10:00:00.000000Z")
    );
}

#[test]
fn text_in_numeric_column_and_time_backwards_keep_the_good_records() {
    let t = load(&trial(
        "text",
        &format!(
            "[[source]]\npath = \"{}\"\nformat = \"csv\"\ntime = {{ column = \"t_ms\", unit = \"ms\" }}\nchannels.accel_x = {{ column = \"ax\", unit = \"m/s^2\" }}\nchannels.accel_y = {{ column = \"ay\", unit = \"m/s^2\" }}\nchannels.accel_z = {{ column = \"az\", unit = \"m/s^2\" }}\n",
            fixture("imu_text_backwards.csv")
        ),
    ))
    .unwrap();
    let q = &t.quality;
    let text: Vec<_> = q.of_kind(FindingKind::ParseError).collect();
    assert_eq!(text.len(), 2, "{q}");
    let az = text
        .iter()
        .find(|f| f.channel.as_deref() == Some("accel_z"))
        .unwrap();
    assert_eq!(
        (az.row, az.rows, az.severity),
        (Some(100), 1, Severity::Error)
    );
    assert!(
        az.message.contains("`abc`") && az.message.contains("line 102"),
        "{}",
        az.message
    );
    assert!(az.file.ends_with("imu_text_backwards.csv"));
    let ay = text
        .iter()
        .find(|f| f.channel.as_deref() == Some("accel_y"))
        .unwrap();
    assert_eq!(ay.row, Some(200));
    assert!(ay.message.contains("empty"), "{}", ay.message);

    let back: Vec<_> = q.of_kind(FindingKind::NonMonotonic).collect();
    assert_eq!(back.len(), 1, "{q}");
    assert_eq!(
        (back[0].row, back[0].rows, back[0].channel.as_deref()),
        (Some(500), 20, Some("t"))
    );
    assert!(back[0].message.contains("backwards"));

    // Neighbours of the bad cell are kept, the bad cell is NaN, the rest of its row kept.
    let z = t.channel("accel_z").unwrap();
    let x = t.channel("accel_x").unwrap();
    assert!(z[100].is_nan());
    assert!((z[99] - truth("accel_z", 99.0 / 200.0)).abs() < 1e-12);
    assert!((z[101] - truth("accel_z", 101.0 / 200.0)).abs() < 1e-12);
    assert!((x[100] - truth("accel_x", 0.5)).abs() < 1e-12);
    // The 20 records that went back in time are dropped: NaN on the grid, and the records
    // after them are kept in place.
    assert_eq!(t.frame.height(), 2000);
    assert!(x[500..520].iter().all(|v| v.is_nan()));
    assert!((x[520] - truth("accel_x", 520.0 / 200.0)).abs() < 1e-12);
    assert!((x[499] - truth("accel_x", 499.0 / 200.0)).abs() < 1e-12);
}

#[test]
fn missing_mapped_column_is_an_error_finding_and_the_rest_loads() {
    let body = frd_imu().replace("\"az_g\"", "\"az_missing\"");
    let t = load(&trial("missing", &body)).unwrap();
    let f: Vec<_> = t.quality.of_kind(FindingKind::Missing).collect();
    assert_eq!(f.len(), 1);
    assert_eq!(f[0].channel.as_deref(), Some("accel_z"));
    assert_eq!(f[0].severity, Severity::Error);
    assert!(
        f[0].message.contains("az_missing") && f[0].message.contains("az_g"),
        "{}",
        f[0].message
    );
    assert!(t.channel("accel_z").is_none());
    assert!((t.channel("accel_x").unwrap()[10] - truth("accel_x", 0.05)).abs() < 1e-12);
}

#[test]
fn missing_time_column_is_an_error_naming_it() {
    let body = frd_imu().replace("column = \"time_ms\"", "column = \"when\"");
    let e = load(&trial("no-time", &body)).unwrap_err().to_string();
    assert!(
        e.contains("when") && e.contains("time_ms") && e.contains("imu_frd.csv"),
        "{e}"
    );
}

/// The numeric fast path (`ingest::numeric_csv`) and polars' reader, which takes a file
/// with a quoted field, give the same frame and the same findings, bit for bit.
#[test]
fn fast_path_and_polars_reader_give_the_same_frame() {
    let text = std::fs::read_to_string(fixture("imu_frd.csv")).unwrap();
    let dir = crate::common::scratch("ingest-csv", "paths");
    let variant = |name: &str, note: &str| {
        let mut out = String::new();
        for (i, line) in text.lines().enumerate() {
            let mut fields: Vec<String> = line.split(';').map(str::to_string).collect();
            // A cell that is not a number, and an empty one, in the data.
            if i == 37 {
                fields[1] = "n/a".into(); // ax_g
            }
            if i == 900 {
                fields[3] = String::new(); // az_g
            }
            // First, so that the fast path meets it (it reads no further than it needs).
            fields.insert(
                0,
                if i == 0 {
                    "note".into()
                } else {
                    note.to_string()
                },
            );
            out.push_str(&fields.join(";"));
            out.push('\n');
        }
        let path = dir.join(name);
        std::fs::write(&path, out).unwrap();
        path
    };
    let plain = variant("plain.csv", "ok");
    let quoted = variant("quoted.csv", "\"ok\"");
    let body = frd_imu();
    let load_with = |path: &PathBuf| {
        let body = body.replace(&fixture("imu_frd.csv"), &path.display().to_string());
        load(&trial(
            &format!("paths-{}", path.file_stem().unwrap().to_string_lossy()),
            &body,
        ))
        .unwrap()
    };
    let (a, b) = (load_with(&plain), load_with(&quoted));
    assert_eq!(a.frame.get_column_names(), b.frame.get_column_names());
    for name in a.frame.get_column_names() {
        let x = a.frame.column(name).unwrap().f64().unwrap();
        let y = b.frame.column(name).unwrap().f64().unwrap();
        assert_eq!(x.len(), y.len());
        for (p, q) in x.into_no_null_iter().zip(y.into_no_null_iter()) {
            assert!(
                p.to_bits() == q.to_bits() || (p.is_nan() && q.is_nan()),
                "{name}: {p} vs {q}"
            );
        }
    }
    let findings = |t: &Ingested| {
        t.quality
            .findings
            .iter()
            .map(|f| (f.kind, f.channel.clone(), f.row, f.rows, f.message.clone()))
            .collect::<Vec<_>>()
    };
    let (fa, fb) = (findings(&a), findings(&b));
    assert_eq!(fa, fb);
    // Both name the bad cells by row and line.
    let parse: Vec<_> = a.quality.of_kind(FindingKind::ParseError).collect();
    assert_eq!(parse.len(), 2, "{}", a.quality);
    assert!(parse.iter().any(|f| f.row == Some(36)
        && f.message.contains("`n/a`")
        && f.message.contains("line 38")));
    assert!(
        parse
            .iter()
            .any(|f| f.row == Some(899) && f.message.contains("empty"))
    );
}

/// Loads a trial of one CSV `text` (columns `t`, `ax`, `note`; `ax` as accel_x).
fn load_csv(name: &str, text: &str) -> Ingested {
    let dir = crate::common::scratch("ingest", name);
    std::fs::write(dir.join("q.csv"), text).unwrap();
    let p = dir.join("trial.toml");
    std::fs::write(
        &p,
        "id = \"q\"\n[[source]]\npath = \"q.csv\"\nformat = \"csv\"\nframe = \"FLU\"\ntime = { column = \"t\", unit = \"s\" }\n[source.channels]\naccel_x = { column = \"ax\", unit = \"m/s^2\" }\n",
    )
    .unwrap();
    load(&TrialSpec::from_path(&p).unwrap()).unwrap()
}

/// A `"` inside a text field is text (RFC 4180): every record is kept and a bad number
/// after it is an error finding naming its row, without a panic (polars, asked for the
/// cell's text, reads the quote as opening a field and has fewer records).
#[test]
fn a_quote_inside_a_field_keeps_every_record() {
    let t = load_csv(
        "quote",
        "t,ax,note\n0.0,1.5,a\n0.01,-2.25,b\"c\n0.02,x,d\n0.03,3.0,e\n",
    );
    let ax = t.channel("accel_x").unwrap();
    assert_eq!(ax.len(), 4);
    assert_eq!((ax[0], ax[1], ax[3]), (1.5, -2.25, 3.0));
    assert!(ax[2].is_nan());
    let f: Vec<_> = t.quality.of_kind(FindingKind::ParseError).collect();
    assert_eq!(f.len(), 1);
    assert_eq!(
        (f[0].row, f[0].channel.as_deref()),
        (Some(2), Some("accel_x"))
    );
    assert!(f[0].message.contains("row 2 (line 4)"), "{}", f[0].message);
}

/// Read by polars (a quoted field), a stray `"` joins lines into one record: a warning
/// counts the lines joined and names the first line with an odd number of quotes.
#[test]
fn lines_joined_by_a_stray_quote_are_a_warning_naming_the_line() {
    let t = load_csv(
        "joined",
        "t,ax,note\n\"0.0\",1.5,a\n0.01,-2.25,b\"c\n0.02,2.0,d\n0.03,3.0,e\"\n0.04,4.0,f\n",
    );
    let f: Vec<_> = t
        .quality
        .of_kind(FindingKind::ParseError)
        .filter(|f| f.severity == Severity::Warning)
        .collect();
    assert_eq!(f.len(), 1, "{:?}", t.quality.findings);
    assert_eq!(f[0].rows, 2);
    assert!(
        f[0].message.contains("5 non-blank lines") && f[0].message.contains("line 3"),
        "{}",
        f[0].message
    );
}
