//! Quality checks and alignment: spikes, clipping, NaN runs, gaps, dropouts, duplicated
//! time, implausible values, jitter and resampling, clock drift, no extrapolation.

use std::f64::consts::PI;

use seakeep::ingest::align::{fit_time_base, interpolate};
use seakeep::ingest::quality::spikes;
use seakeep::ingest::{FindingKind, Severity, TrialSpec, load};

use crate::common::{ingest_fixture as fixture, trial_in};

fn trial(name: &str, body: &str) -> TrialSpec {
    trial_in("ingest-quality", name, body)
}

fn faults() -> seakeep::ingest::Ingested {
    load(&trial(
        "faults",
        &format!(
            "[[source]]\npath = \"{}\"\nformat = \"csv\"\ntime = {{ column = \"time\", unit = \"s\" }}\nchannels.accel_x = {{ column = \"ax\", unit = \"m/s^2\" }}\nchannels.accel_z = {{ column = \"az\", unit = \"m/s^2\" }}\n",
            fixture("imu_faults.csv")
        ),
    ))
    .unwrap()
}

#[test]
fn injected_faults_are_each_found_once_with_file_channel_row() {
    let t = faults();
    let q = &t.quality;
    let one = |kind: FindingKind| {
        let v: Vec<_> = q.of_kind(kind).collect();
        assert_eq!(v.len(), 1, "{kind:?}: {q}");
        v[0].clone()
    };
    let spike = one(FindingKind::Spike);
    assert_eq!(
        (spike.channel.as_deref(), spike.row),
        (Some("accel_z"), Some(700))
    );
    assert!(spike.file.ends_with("imu_faults.csv"));
    let clip = one(FindingKind::Clipped);
    assert_eq!(
        (clip.channel.as_deref(), clip.row, clip.rows),
        (Some("accel_x"), Some(1000), 11)
    );
    let nan = one(FindingKind::NanRun);
    assert_eq!(
        (nan.channel.as_deref(), nan.row, nan.rows),
        (Some("accel_z"), Some(1200), 10)
    );
    assert!((nan.t_start_s.unwrap() - 12.0).abs() < 1e-9);
    // Records 1500..1550 missing: the record after the gap is file row 1500.
    let gap = one(FindingKind::Gap);
    assert_eq!((gap.row, gap.rows), (Some(1500), 50));
    assert!(
        (gap.duration_s.unwrap() - 0.51).abs() < 1e-9
            && (gap.t_start_s.unwrap() - 14.99).abs() < 1e-9
    );
    let drop = one(FindingKind::Dropout);
    assert_eq!((drop.row, drop.rows), (Some(1650), 1));
    let dup = one(FindingKind::DuplicateTime);
    assert_eq!(
        (dup.row, dup.rows, dup.severity),
        (Some(1750), 1, Severity::Warning)
    );

    // Placed on the grid, not resampled: holes are NaN, nothing is invented.
    assert!(!q.resampled);
    assert_eq!(t.frame.height(), 2000);
    let x = t.channel("accel_x").unwrap();
    assert!(x[1500..1550].iter().all(|v| v.is_nan()) && x[1700].is_nan());
    assert!(x[1499].is_finite() && x[1550].is_finite() && x[1801].is_finite());
    assert_eq!(q.errors(), 0, "{q}");
}

#[test]
fn implausible_values_become_nan_with_an_error() {
    let dir = std::env::temp_dir().join(format!("seakeep-ingest-range-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let rows: String = (0..100)
        .map(|i| {
            format!(
                "{},{}\n",
                i as f64 * 0.01,
                if i == 40 {
                    1000.0
                } else {
                    (i as f64 * 0.1).sin()
                }
            )
        })
        .collect();
    std::fs::write(dir.join("imu.csv"), format!("t,ax\n{rows}")).unwrap();
    std::fs::write(dir.join("t.toml"), "id = \"r\"\n[[source]]\npath = \"imu.csv\"\nformat = \"csv\"\ntime = { column = \"t\", unit = \"s\" }\nchannels.accel_x = { column = \"ax\", unit = \"g\" }\n").unwrap();
    let t = load(&TrialSpec::from_path(dir.join("t.toml")).unwrap()).unwrap();
    let f: Vec<_> = t.quality.of_kind(FindingKind::OutOfRange).collect();
    assert_eq!(
        (f.len(), f[0].row, f[0].severity),
        (1, Some(40), Severity::Error)
    );
    assert!(t.channel("accel_x").unwrap()[40].is_nan());
    assert!((t.channel("accel_x").unwrap()[41] - 4.1_f64.sin() * 9.80665).abs() < 1e-12);
}

#[test]
fn jitter_above_tolerance_is_resampled_and_said() {
    let t = load(&trial(
        "jitter",
        &format!("[[source]]\npath = \"{}\"\nformat = \"csv\"\ntime = {{ column = \"t\", unit = \"s\" }}\nchannels.accel_x = {{ column = \"ax\", unit = \"m/s^2\" }}\n", fixture("imu_jitter.csv")),
    ))
    .unwrap();
    let q = &t.quality;
    assert!(q.resampled);
    assert_eq!(q.of_kind(FindingKind::Resampled).count(), 1);
    // Uniform jitter of ±2 ms: the largest deviation is near 2 ms, RMS near 2/√3 = 1.15 ms.
    assert!(
        (1.7e-3..2.1e-3).contains(&q.jitter_max_s),
        "{}",
        q.jitter_max_s
    );
    assert!(
        (1.0e-3..1.3e-3).contains(&q.jitter_rms_s),
        "{}",
        q.jitter_rms_s
    );
    assert_eq!(q.findings.len(), 1, "only the resampling is reported: {q}");
    assert!((t.fs_hz() - 100.0).abs() < 0.05, "{}", t.fs_hz());
    // Linear interpolation of sin(2πt) over intervals ≤ 14 ms errs by ≤ ω²h²/8 = 9.7e-4.
    let ts = t.t_s();
    let x = t.channel("accel_x").unwrap();
    let origin = t.meta.origin_s;
    let e = ts
        .iter()
        .zip(x)
        .filter(|(_, v)| v.is_finite())
        .map(|(tt, v)| (v - (2.0 * PI * (tt + origin)).sin()).abs())
        .fold(0.0, f64::max);
    assert!(e < 9.7e-4, "{e}");
    assert!(t.meta.channels["accel_x"].interpolated);
}

#[test]
fn drifting_clock_is_fitted_not_resampled() {
    // A 200 Hz logger whose clock runs 20 ppm fast, with ±0.1 ms of scheduling noise and a
    // gap of 7 samples; 10⁵ samples (500 s).
    let dt = 0.005 * (1.0 + 20e-6);
    let mut t: Vec<f64> = (0..100_000)
        .filter(|i| !(5000..5007).contains(i))
        .map(|i| i as f64 * dt + 1e-4 * ((i as f64) * 1.7).sin())
        .collect();
    t[0] = 0.0;
    let (base, idx) = fit_time_base(&t, 0.005, 0.05);
    assert!(!base.resampled);
    assert!((base.dt_s - dt).abs() < 1e-10, "{}", base.dt_s);
    assert_eq!(base.len, 100_000);
    assert_eq!(idx.expect("a gap: not consecutive")[5000], 5007);
    assert!(
        base.jitter_max_s < 1.01e-4 && base.jitter_max_s > 0.9e-4,
        "{}",
        base.jitter_max_s
    );
}

#[test]
fn interpolation_never_extrapolates_nor_bridges_gaps() {
    let t = [1.0, 2.0, 3.0, 6.0, 7.0];
    let v = [10.0, 20.0, 30.0, 60.0, 70.0];
    let grid: Vec<f64> = (0..16).map(|k| k as f64 * 0.5).collect();
    let out = interpolate(&t, &v, &grid, 1.5, None);
    for (g, o) in grid.iter().zip(&out) {
        let inside = (1.0..=3.0).contains(g) || (6.0..=7.0).contains(g);
        if inside {
            assert!((o - 10.0 * g).abs() < 1e-12, "{g}: {o}");
        } else {
            assert!(o.is_nan(), "{g}: {o}");
        }
    }
}

#[test]
fn hampel_finds_exactly_the_injected_spikes() {
    // 10⁵ samples of a 1 Hz, 1 m/s² sine at 200 Hz with 0.01 Gaussian-like noise
    // (deterministic: sum of incommensurate sines), spikes of 0.5 at known places.
    let n = 100_000;
    let mut x: Vec<f64> = (0..n)
        .map(|i| {
            let t = i as f64 / 200.0;
            (2.0 * PI * t).sin() + 0.01 * ((i as f64 * 12.9898).sin() * 43758.5453).fract()
        })
        .collect();
    let at = [1234, 50_000, 77_777, 99_000];
    for &i in &at {
        x[i] += 0.5;
    }
    let found: Vec<usize> = spikes(&x, 15, 8.0).into_iter().map(|(i, _)| i).collect();
    assert_eq!(found, at);
}
