//! The synthetic campaign's GNSS height and velocity and its IMU grades: the height and
//! vertical-velocity errors of RTK and standalone fixes have the standard deviation of
//! their model (the error is measured against the antenna's own motion, lever arm
//! included, recomputed here); `--gnss none` writes no GNSS at all; the MRU grade's
//! drawn errors are smaller than the MEMS grade's and `truth.json` records them; every
//! format carries the height and the velocity it can; same seed, same bytes.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use seakeep::ingest::{TrialSpec, load};
use seakeep::synth::boat::BoatParams;
use seakeep::synth::campaign::{
    GNSS_HEIGHT_M, GnssKind, GpsFormat, ImuFormat, ImuGrade, R_REF_GNSS_M, RunSpec, plan,
};
use seakeep::synth::run::simulate_run;
use seakeep::synth::sensors::{GEOID_SEPARATION_M, GnssFix, GnssModel, gnss_fixes};
use seakeep::synth::{generate_runs, seeded_rng};

fn tmp_dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("seakeep-synth-gnss-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

fn specs(runs: usize, duration_s: f64, seed: u64, gnss: GnssKind, imu: ImuGrade) -> Vec<RunSpec> {
    let mut s = plan(runs, duration_s, 100.0, seed);
    for r in &mut s {
        (r.gnss, r.imu, r.faults) = (gnss, imu, Vec::new());
    }
    s
}

/// Height and vertical-velocity errors of every fix of `runs` runs, against the antenna's
/// true height and vertical velocity recomputed from the motion and the lever arm.
fn errors(runs: usize, duration_s: f64, gnss: GnssKind) -> (Vec<f64>, Vec<f64>, GnssModel) {
    let boat = BoatParams::default();
    let r: [f64; 3] = std::array::from_fn(|i| R_REF_GNSS_M[i] - boat.r_ref_cg_m[i]);
    let (mut dh, mut dv) = (Vec::new(), Vec::new());
    let mut model = None;
    for spec in specs(runs, duration_s, 11, gnss, ImuGrade::Mems) {
        let run = simulate_run(&spec, &boat).unwrap();
        model = run.gnss_model;
        for fix in &run.gnss {
            let k = (fix.t_s * run.motion.fs_hz).round() as usize;
            let p = run.motion.point(k, r);
            let e = fix.alt_m - (GNSS_HEIGHT_M + p.pos_m[2]);
            assert!(
                (e - fix.alt_err_m).abs() < 1e-9,
                "lever arm: {e} vs {}",
                fix.alt_err_m
            );
            dh.push(e);
            dv.push(fix.vel_enu_m_s[2] - p.vel_m_s[2]);
        }
    }
    (dh, dv, model.unwrap())
}

fn rms(x: &[f64]) -> f64 {
    (x.iter().map(|v| v * v).sum::<f64>() / x.len() as f64).sqrt()
}

/// The height and vertical-velocity errors of `runs` runs of 300 s with a `kind`
/// receiver: their RMS within `height_tol` and `vel_tol` (relative) of the model's
/// sigmas. Returns the height RMS and the height errors.
fn errors_match_the_model(
    runs: usize,
    kind: GnssKind,
    height_tol: f64,
    vel_tol: f64,
) -> (f64, Vec<f64>) {
    let (dh, dv, model) = errors(runs, 300.0, kind);
    let (sh, sv) = (rms(&dh), rms(&dv));
    eprintln!(
        "{kind:?}: height error RMS {sh:.4} m (model {:.4}), vel_u {sv:.4} m/s (model {:.4})",
        model.alt_sigma_m(),
        model.vel_u_sigma_m_s()
    );
    assert!((sh / model.alt_sigma_m() - 1.0).abs() < height_tol, "{sh}");
    assert!((sv / model.vel_u_sigma_m_s() - 1.0).abs() < vel_tol, "{sv}");
    (sh, dh)
}

#[test]
fn rtk_height_and_vertical_velocity_errors_have_the_models_sigma() {
    // 30 runs of 300 s: ~90 correlation times of the 100 s height error, so the RMS is
    // known to about ±8 % (1/√(2 N_eff)); tolerance 20 %. The 5 s velocity error: ±2 %,
    // tolerance 8 %.
    let (sh, _) = errors_match_the_model(30, GnssKind::Rtk, 0.2, 0.08);
    assert!(
        (0.01..=0.02).contains(&sh),
        "RTK height noise is 1-2 cm: {sh}"
    );
    assert!(run_fix_quality(GnssKind::Rtk) == 4);
}

#[test]
fn standalone_height_wanders_by_metres_with_the_models_sigma() {
    // 40 runs of 300 s against a 300 s correlation: ~40-80 independent values, ±10 %;
    // tolerance 30 %.
    let (sh, dh) = errors_match_the_model(40, GnssKind::Standalone, 0.3, 0.08);
    assert!(sh > 1.0, "metres of wander: {sh}");
    // correlated: consecutive height errors (0.1-0.2 s apart) nearly equal
    let lag1: f64 = dh.windows(2).map(|w| (w[1] - w[0]).powi(2)).sum::<f64>() / dh.len() as f64;
    assert!(lag1.sqrt() < 0.5, "{}", lag1.sqrt());
    assert!(run_fix_quality(GnssKind::Standalone) == 1);
}

fn run_fix_quality(gnss: GnssKind) -> u8 {
    let run = simulate_run(
        &specs(1, 20.0, 3, gnss, ImuGrade::Mems)[0],
        &BoatParams::default(),
    )
    .unwrap();
    run.gnss[0].fix_quality
}

fn files(dir: &Path) -> BTreeMap<String, Vec<u8>> {
    let mut out = BTreeMap::new();
    for e in walk(dir) {
        out.insert(
            e.strip_prefix(dir).unwrap().display().to_string(),
            std::fs::read(&e).unwrap(),
        );
    }
    out
}

fn walk(dir: &Path) -> Vec<PathBuf> {
    let mut v = Vec::new();
    for e in std::fs::read_dir(dir).unwrap() {
        let p = e.unwrap().path();
        if p.is_dir() {
            v.extend(walk(&p));
        } else {
            v.push(p);
        }
    }
    v.sort();
    v
}

fn truth_json(dir: &Path, spec: &RunSpec) -> serde_json::Value {
    let text = std::fs::read_to_string(dir.join(&spec.id).join("truth.json")).unwrap();
    serde_json::from_str(&text).unwrap()
}

#[test]
fn gnss_none_writes_no_gnss_file_topic_or_source() {
    // runs 0..4: CSV, NMEA, CSV, MCAP GNSS formats in the plan
    let s = specs(4, 20.0, 5, GnssKind::None, ImuGrade::Mems);
    assert_eq!(s[1].gps_format, GpsFormat::Nmea);
    assert_eq!(s[3].imu_format, ImuFormat::Mcap);
    let dir = tmp_dir("none");
    generate_runs(&s, &dir, "none", 5).unwrap();
    for spec in &s {
        let d = dir.join(&spec.id);
        assert!(!d.join("gps.csv").exists() && !d.join("gps.nmea").exists());
        let trial = TrialSpec::from_path(d.join("trial.toml")).unwrap();
        assert_eq!(trial.sources.len(), 1, "{}", spec.id);
        let t = load(&trial).unwrap();
        for ch in ["alt", "lat", "vel_u", "gps_fix"] {
            assert!(t.channel(ch).is_none(), "{}: {ch}", spec.id);
        }
        let j = truth_json(&dir, spec);
        assert_eq!(j["sensors"]["gnss"]["kind"], "none");
        assert!(j["sensors"]["gnss"].get("model").is_none());
    }
    let bytes = std::fs::read(dir.join(&s[3].id).join("log.mcap")).unwrap();
    let summary = mcap::Summary::read(&bytes).unwrap().unwrap();
    let topics: Vec<&str> = summary
        .channels
        .values()
        .map(|c| c.topic.as_str())
        .collect();
    assert_eq!(topics, ["/imu/data"]);
}

#[test]
fn every_format_carries_the_rtk_height_and_what_velocity_it_can() {
    let s = specs(4, 20.0, 9, GnssKind::Rtk, ImuGrade::Mems);
    let dir = tmp_dir("rtk-formats");
    generate_runs(&s, &dir, "rtk", 9).unwrap();
    let level = GNSS_HEIGHT_M + GEOID_SEPARATION_M;
    for spec in &s {
        let t =
            load(&TrialSpec::from_path(dir.join(&spec.id).join("trial.toml")).unwrap()).unwrap();
        let alt = t
            .channel("alt")
            .unwrap_or_else(|| panic!("{}: no alt", spec.id));
        let fin: Vec<f64> = alt.iter().copied().filter(|a| a.is_finite()).collect();
        let mean = fin.iter().sum::<f64>() / fin.len() as f64;
        // ellipsoidal in every format: the antenna's 2.6 m above the sea, less 32 m
        assert!(
            (mean - level).abs() < 0.3,
            "{}: mean height {mean}",
            spec.id
        );
        assert!(
            t.meta("alt").unwrap().source.contains("ellipsoid")
                || spec.gps_format == GpsFormat::Csv
        );
        let fix = t.channel("gps_fix").unwrap()[0];
        let vu = t.channel("vel_u");
        match spec.gps_format {
            GpsFormat::Nmea => {
                assert_eq!(fix, 4.0);
                assert!(vu.is_none(), "NMEA 0183 has no vertical velocity");
            }
            // NavSatFix cannot say RTK: GBAS, code 2
            GpsFormat::Mcap => {
                assert_eq!(fix, 2.0);
                assert!(t.channel("alt_std").unwrap()[0] < 0.02);
                assert!(vu.is_some());
            }
            GpsFormat::Csv => {
                assert_eq!(fix, 4.0);
                assert!(t.channel("alt_std").unwrap()[0] < 0.02);
                assert!(vu.is_some() && t.channel("vel_e").is_some());
            }
        }
        let j = truth_json(&dir, spec);
        let m = &j["sensors"]["gnss"]["model"];
        assert_eq!(m["fix_quality"], 4);
        assert!(m["alt_error_rms_m"].as_f64().unwrap() < 0.05);
    }
}

#[test]
fn mru_errors_are_smaller_than_mems_and_truth_json_records_them() {
    let boat = BoatParams::default();
    let dir = tmp_dir("mru");
    let mems = specs(3, 20.0, 21, GnssKind::Standalone, ImuGrade::Mems);
    let mru = specs(3, 20.0, 21, GnssKind::Standalone, ImuGrade::Mru);
    generate_runs(&mru, &dir, "mru", 21).unwrap();
    for (a, b) in mems.iter().zip(&mru) {
        let (ra, rb) = (
            simulate_run(a, &boat).unwrap(),
            simulate_run(b, &boat).unwrap(),
        );
        for i in 0..3 {
            assert!(rb.accel_sensor.bias[i].abs() < ra.accel_sensor.bias[i].abs());
            assert!(rb.gyro_sensor.bias[i].abs() < ra.gyro_sensor.bias[i].abs());
            assert!(rb.accel_sensor.misalign_rad[i].abs() < ra.accel_sensor.misalign_rad[i].abs());
            assert!(rb.gyro_sensor.scale[i].abs() < ra.gyro_sensor.scale[i].abs());
        }
        assert!(rb.accel_sensor.model.bias_sigma < ra.accel_sensor.model.bias_sigma / 10.0);
        // the horizontal bias over g: below 0.02° of tilt for the MRU's 3-σ
        let tilt = (3.0 * rb.accel_sensor.model.bias_sigma / 9.80665)
            .atan()
            .to_degrees();
        assert!(tilt < 0.02, "{tilt}");
        let j = truth_json(&dir, b);
        let s = &j["sensors"];
        assert_eq!(s["imu_grade"], "mru");
        for (i, v) in s["accel"]["turn_on_bias"]
            .as_array()
            .unwrap()
            .iter()
            .enumerate()
        {
            assert!((v.as_f64().unwrap() - rb.accel_sensor.bias[i]).abs() < 1e-12);
        }
        for (i, v) in s["gyro"]["misalignment_rad"]
            .as_array()
            .unwrap()
            .iter()
            .enumerate()
        {
            assert!((v.as_f64().unwrap() - rb.gyro_sensor.misalign_rad[i]).abs() < 1e-12);
        }
        assert_eq!(s["accel"]["scale_factor"].as_array().unwrap().len(), 3);
        assert_eq!(s["gnss"]["kind"], "standalone");
    }
}

#[test]
fn same_seed_gives_the_same_bytes_for_every_gnss_kind_and_imu_grade() {
    for (gnss, imu) in [
        (GnssKind::Standalone, ImuGrade::Mems),
        (GnssKind::Rtk, ImuGrade::Mru),
        (GnssKind::None, ImuGrade::Mems),
    ] {
        let s = specs(4, 20.0, 42, gnss, imu);
        let (a, b) = (tmp_dir("det-a"), tmp_dir("det-b"));
        generate_runs(&s, &a, "det", 42).unwrap();
        generate_runs(&s, &b, "det", 42).unwrap();
        assert_eq!(files(&a), files(&b), "{gnss:?} {imu:?}");
    }
}

#[test]
fn the_gnss_kind_changes_no_imu_byte_and_the_height_model_no_horizontal_fix() {
    // the vertical errors have their own stream: the IMU readings are the same whatever
    // the GNSS, and lat/lon/sog of a fix do not depend on the height model
    let boat = BoatParams::default();
    let a = simulate_run(
        &specs(1, 20.0, 8, GnssKind::Standalone, ImuGrade::Mems)[0],
        &boat,
    )
    .unwrap();
    let b = simulate_run(&specs(1, 20.0, 8, GnssKind::Rtk, ImuGrade::Mems)[0], &boat).unwrap();
    let c = simulate_run(&specs(1, 20.0, 8, GnssKind::None, ImuGrade::Mems)[0], &boat).unwrap();
    assert_eq!(a.accel.values, b.accel.values);
    assert_eq!(a.gyro.values, c.gyro.values);
    assert!(c.gnss.is_empty());
    let model = a.gnss_model.unwrap();
    assert_eq!(
        model,
        GnssModel {
            rate_hz: a.spec.gnss_hz,
            ..GnssModel::default()
        }
    );
    let fixes = |m: &GnssModel| {
        gnss_fixes(
            &a.motion,
            m,
            [-1.0, 0.0, 1.5],
            (26.95, 56.3),
            45.0,
            GNSS_HEIGHT_M,
            &mut seeded_rng(1, 0, 4),
            &mut seeded_rng(1, 0, 6),
        )
    };
    let flat = GnssModel {
        alt_slow_m: 0.0,
        vel_u_slow_m_s: 0.5,
        vel_u_white_m_s: 0.0,
        ..model
    };
    let (f1, f2) = (fixes(&model), fixes(&flat));
    let horizontal = |f: &GnssFix| (f.lat_deg, f.lon_deg, f.sog_m_s, f.cog_deg);
    assert!(f1.iter().map(horizontal).eq(f2.iter().map(horizontal)));
    assert!(f1.iter().zip(&f2).any(|(x, y)| x.alt_m != y.alt_m));
}
