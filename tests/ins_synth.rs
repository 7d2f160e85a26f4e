//! The aided INS on the built-in campaign against its truth: with RTK GNSS (height and
//! velocity) heave is the smoothed INS height; with a standalone receiver the INS gives
//! the attitude only and heave stays the band's integration (its height wanders by
//! metres). Full-campaign figures are in the README; here three 60-s runs.

use seakeep::batch::{self, ProcessOptions};
use seakeep::motion::{AttitudeMethod, InsOptions};
use seakeep::synth::sensors::GnssKind;

/// `(heave RMS error, truth RMS)` inside the run's statistics window, m.
/// One column of the generator's `truth.csv`.
fn truth_column(truth_csv: &std::path::Path, name: &str) -> Vec<f64> {
    let mut rd = csv::Reader::from_path(truth_csv).unwrap();
    let col = rd
        .headers()
        .unwrap()
        .iter()
        .position(|h| h == name)
        .unwrap();
    rd.records()
        .map(|r| r.unwrap()[col].parse().unwrap())
        .collect()
}

fn heave_error(out: &batch::RunOutput, truth_csv: &std::path::Path) -> (f64, f64) {
    let truth = truth_column(truth_csv, "heave_m");
    let w = out.window.clone();
    let est = &out.motion.heave.position_m;
    let d: Vec<f64> = w.clone().map(|i| est[i] - truth[i]).collect();
    let mean = d.iter().sum::<f64>() / d.len() as f64;
    let rms = |x: &mut dyn Iterator<Item = f64>| {
        let v: Vec<f64> = x.collect();
        (v.iter().map(|a| a * a).sum::<f64>() / v.len() as f64).sqrt()
    };
    (
        rms(&mut d.iter().map(|x| x - mean)),
        rms(&mut w.map(|i| truth[i])),
    )
}

/// Processing options of the INS with `o`, without the platform stage.
fn ins_options(o: InsOptions) -> ProcessOptions {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut opts = ProcessOptions::new(root.join("filters"));
    opts.platform = None;
    opts.attitude = Some(AttitudeMethod::Ins(o));
    opts
}

fn campaign(gnss: GnssKind, name: &str) -> (std::path::PathBuf, seakeep::ingest::Campaign) {
    let dir = std::env::temp_dir().join(format!("seakeep-ins-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    seakeep::synth::generate_campaign(&seakeep::synth::CampaignOptions {
        out_dir: dir.clone(),
        runs: 36,
        duration_s: 60.0,
        gnss,
        ..Default::default()
    })
    .unwrap();
    let c = seakeep::ingest::Campaign::from_path(dir.join("campaign.toml")).unwrap();
    (dir, c)
}

#[test]
fn rtk_aided_heave_is_within_two_percent_and_standalone_keeps_the_band() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let opts = ins_options(InsOptions::default());
    // Head sea, following sea, beam-ish SS4: CSV logs with GNSS height and velocity.
    let ids = ["hsb-25", "hsb-33", "hsb-36"];
    let (dir, rtk) = campaign(GnssKind::Rtk, "rtk");
    for run in rtk
        .runs
        .iter()
        .filter(|r| ids.iter().any(|i| r.spec.id.starts_with(i)))
    {
        let out = batch::process(&run.spec, &opts).unwrap();
        let aiding = out.motion.info.aiding.clone().unwrap_or_default();
        assert_eq!(aiding, "gnss height+velocity", "{}", run.spec.id);
        let (err, truth) = heave_error(&out, &dir.join(&run.spec.id).join("truth.csv"));
        eprintln!(
            "{}: INS heave RMS error {:.4} m of {:.4} m",
            run.spec.id, err, truth
        );
        // The MRU class's max(5 cm, 5 %) and the RTK target max(2 cm, 2 %).
        assert!(
            err <= 0.02f64.max(0.02 * truth),
            "{}: {err} of {truth}",
            run.spec.id
        );
        // The heave's 1σ the summary gives, against the error found. The filter takes the
        // GNSS height's errors as white and its own 1σ was 1.2-2.5 times smaller than the
        // error (the synthetic ones are correlated over 100 s); with the heights' 1σ as
        // its floor (`InsStd::heave_floor_m`) it covers the error: 2.6-3.5 times it on
        // these 60-s runs (0.26-1.04 of it on the 300-s campaign), held to at most 4.
        let est = out.motion.info.ins.as_ref().unwrap();
        let sigma = est.heave_std_m.unwrap();
        eprintln!(
            "{}: smoothed 1σ heave {sigma:.4} m, roll {:.4} deg, pitch {:.4} deg; accel bias {:?}; NIS {:?} (95 % band {:?})",
            run.spec.id,
            est.roll_std_rad.to_degrees(),
            est.pitch_std_rad.to_degrees(),
            est.accel_bias_mps2,
            est.nis_mean,
            est.nis_band_95
        );
        assert!(est.nis_mean.is_some_and(|m| m > 0.0 && m.is_finite()));
        let floor = seakeep::synth::sensors::GnssModel::rtk(10.0).alt_sigma_m();
        assert!(
            sigma >= floor && sigma >= err && sigma < 4.0 * err,
            "{sigma} vs {err} (floor {floor})"
        );
        let cov = &out.summary.validity.heave_coverage;
        assert!(!cov.poor && cov.observed_by.as_deref() == Some("gnss height+velocity"));
    }
    // The default `[processing] motion = "auto"`: the INS with the RTK height, the
    // complementary filter with a standalone receiver's (below).
    let defaults = ProcessOptions::new(root.join("filters"));
    let method = |out: &batch::RunOutput| {
        serde_json::to_value(out.summary.methods.motion.attitude).unwrap()["method"].clone()
    };
    let hsb33 = |c: &seakeep::ingest::Campaign| {
        c.runs
            .iter()
            .find(|r| r.spec.id.starts_with("hsb-33"))
            .unwrap()
            .spec
            .clone()
    };
    assert_eq!(
        method(&batch::process(&hsb33(&rtk), &defaults).unwrap()),
        "ins"
    );
    // The trial's own choice: `[processing] motion = "ins"` with `[sensors]` terms.
    let trial = dir.join("hsb-33-ss3-30kn-following/trial.toml");
    let text = std::fs::read_to_string(&trial).unwrap();
    let chosen = dir.join("hsb-33-ss3-30kn-following/chosen.toml");
    std::fs::write(
        &chosen,
        format!("{text}\n[processing]\nmotion = \"ins\"\n\n[sensors]\ngyro_noise_density = 2e-4\naccel_turn_on_bias = 1e-3\naccel_bias_random_walk = 0.0\ngyro_bias_random_walk = 3e-6\naccel_misalignment = 2e-3\n"),
    )
    .unwrap();
    let spec = seakeep::ingest::TrialSpec::from_path(&chosen).unwrap();
    let out = batch::process(&spec, &ProcessOptions::new(root.join("filters"))).unwrap();
    let att = serde_json::to_value(out.summary.methods.motion.attitude).unwrap();
    assert_eq!(att["method"], "ins");
    assert_eq!(att["gyro"]["white_noise_density"], 2e-4);
    assert_eq!(att["accel_bias_std_mps2"], 1e-3);
    // A random walk may be 0 (a data sheet without the term); the bias model is recorded.
    assert_eq!(att["accel"]["bias_random_walk"], 0.0);
    assert_eq!(att["gyro"]["bias_random_walk"], 3e-6);
    assert_eq!(att["bias_model"], "random_walk");
    // The misalignment the filter does not model is the level 1σ's floor.
    assert_eq!(att["accel_misalignment_rad"], 2e-3);
    let est = out.summary.methods.motion.ins.as_ref().unwrap();
    assert!(
        est.roll_std_rad >= 2e-3 && est.pitch_std_rad >= 2e-3,
        "{est:?}"
    );
    assert_eq!(
        out.motion.info.aiding.as_deref(),
        Some("gnss height+velocity")
    );
    // Bad terms are one-line errors naming the key, its value and what it must be.
    for (key, value, must) in [
        ("gyro_bias_corr_s", "-1", "positive"),
        ("accel_bias_random_walk", "-0.0001", ">= 0"),
        ("accel_misalignment", "-0.001", ">= 0"),
    ] {
        std::fs::write(&chosen, format!("{text}\n[sensors]\n{key} = {value}\n")).unwrap();
        let err = seakeep::ingest::TrialSpec::from_path(&chosen)
            .unwrap_err()
            .to_string();
        assert!(
            err.contains(&format!("sensors.{key}")) && err.contains(value) && err.contains(must),
            "{err}"
        );
    }
    let _ = std::fs::remove_dir_all(&dir);
    let (dir, standalone) = campaign(GnssKind::Standalone, "standalone");
    assert_eq!(
        method(&batch::process(&hsb33(&standalone), &defaults).unwrap()),
        "complementary"
    );
    let run = standalone
        .runs
        .iter()
        .find(|r| r.spec.id.starts_with("hsb-33"))
        .unwrap();
    let out = batch::process(&run.spec, &opts).unwrap();
    assert_eq!(
        out.motion.info.aiding.as_deref(),
        Some("gnss velocity (attitude only)")
    );
    let _ = std::fs::remove_dir_all(&dir);
}

/// Mean pitch error against the truth inside the statistics window, degrees.
fn pitch_offset_deg(out: &batch::RunOutput, truth_csv: &std::path::Path) -> f64 {
    let truth = truth_column(truth_csv, "pitch_rad");
    let est = &out.motion.attitude.pitch_rad;
    let w = out.window.clone();
    w.clone()
        .map(|i| est[i] - truth[i])
        .sum::<f64>()
        .to_degrees()
        / w.len() as f64
}

/// A 150-s fault-free run of the campaign's plan (seed `seed`) in a JONSWAP sea of
/// `sea_state` at `speed_kn` on `heading`, with the IMU's log as SI CSV.
fn sea_run(
    seed: u64,
    sea_state: u8,
    speed_kn: f64,
    heading: seakeep::synth::encounter::Heading,
) -> seakeep::synth::campaign::RunSpec {
    use seakeep::synth::campaign::{ImuFormat, plan, sea_state_hs_tp};
    use seakeep::synth::sea::{DEFAULT_GAMMA, SpectrumKind};
    let mut spec = plan(1, 150.0, 200.0, seed).remove(0);
    let (hs, tp) = sea_state_hs_tp(sea_state);
    spec.sea_state = sea_state;
    spec.spectrum.kind = SpectrumKind::Jonswap {
        gamma: DEFAULT_GAMMA,
    };
    (spec.spectrum.hs_m, spec.spectrum.tp_s) = (hs, tp);
    spec.speed_kn = speed_kn;
    spec.heading = heading;
    spec.faults = Vec::new();
    spec.imu_format = ImuFormat::CsvSi;
    spec
}

/// Writes `spec` as the one run `id` of a campaign in a fresh temporary directory, logged
/// by an MRU-class IMU (with its data sheet) and an RTK receiver as CSV; returns the
/// directory (the run's files under `id/`) and the run's trial.
fn mru_rtk_run(
    mut spec: seakeep::synth::campaign::RunSpec,
    id: &str,
    seed: u64,
) -> (std::path::PathBuf, seakeep::ingest::TrialSpec) {
    use seakeep::synth::campaign::{GpsFormat, ImuGrade};
    let dir = std::env::temp_dir().join(format!("seakeep-ins-{id}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    spec.gps_format = GpsFormat::Csv;
    (spec.gnss, spec.imu) = (GnssKind::Rtk, ImuGrade::Mru);
    spec.id = id.into();
    seakeep::synth::generate_runs(&[spec], &dir, id, seed).unwrap();
    let campaign = seakeep::ingest::Campaign::from_path(dir.join("campaign.toml")).unwrap();
    let run = campaign.runs[0].spec.clone();
    (dir, run)
}

/// A boat pitching as it heaves (sea state 4, 15 kn, head sea) logged by an MRU-class IMU
/// with RTK height and velocity. The filter's rectangle-rule velocity step makes an error
/// that rises and falls with the heave acceleration, which the smoother takes for a pitch
/// offset traded against the forward accelerometer bias (0.36° at 200 Hz on 300 s, half
/// that at 400 Hz); the trapezoid step the toolkit feeds it
/// ([`seakeep::motion::Strapdown`]) removes most of it. The MRU's data sheet
/// (`[sensors]`, its 1-mg accelerometer turn-on bias) leaves the bias too little room to
/// take the error for a trim with either step.
#[test]
fn the_trapezoid_strapdown_step_removes_the_pitch_offset_of_a_heaving_pitching_boat() {
    let mut spec = sea_run(7, 4, 15.0, seakeep::synth::encounter::Heading::Head);
    spec.spreading_n = Some(2.0);
    let (dir, with_sheet) = mru_rtk_run(spec, "strapdown", 7);
    let with_sheet = &with_sheet;
    assert!(
        with_sheet.sensors.is_some(),
        "synth writes the MRU's data sheet"
    );
    // The INS's MEMS defaults (a 5-mg accelerometer-bias prior) on the MRU's data: the
    // bias is free to take the rectangle step's error for a trim.
    let mut defaults = with_sheet.clone();
    defaults.sensors = None;
    let truth = dir.join("strapdown/truth.csv");
    let offset = |run: &seakeep::ingest::TrialSpec, strapdown| {
        let opts = ins_options(InsOptions {
            strapdown,
            ..InsOptions::default()
        });
        let out = batch::process(run, &opts).unwrap();
        assert_eq!(
            out.motion.info.aiding.as_deref(),
            Some("gnss height+velocity")
        );
        pitch_offset_deg(&out, &truth)
    };
    use seakeep::motion::Strapdown::{Rectangle, Trapezoid};
    let rectangle = offset(&defaults, Rectangle);
    let trapezoid = offset(&defaults, Trapezoid);
    eprintln!("mean pitch error: rectangle {rectangle:.3} deg, trapezoid {trapezoid:.3} deg");
    // With the data sheet's 1-mg prior the bias cannot absorb it: both steps are close.
    let (r, t) = (offset(with_sheet, Rectangle), offset(with_sheet, Trapezoid));
    eprintln!("with the data sheet: rectangle {r:.3} deg, trapezoid {t:.3} deg");
    // Measured 0.450° and 0.141° (0.063° before the antenna's `ω × l` took the fix's own
    // rate: the half-sample shift of that term had hidden part of the 5-mg prior's trade).
    assert!(rectangle > 0.2, "{rectangle}");
    assert!(
        trapezoid.abs() < rectangle / 3.0,
        "{trapezoid} against {rectangle}"
    );
    assert!(r.abs() < 0.08 && t.abs() < 0.08, "{r} {t}");
    let _ = std::fs::remove_dir_all(&dir);
}

/// `(sample, estimate − truth)` of `name` inside the run's statistics window.
fn window_errors(
    out: &batch::RunOutput,
    truth_csv: &std::path::Path,
    est: &[f64],
    name: &str,
) -> Vec<(usize, f64)> {
    let truth = truth_column(truth_csv, name);
    out.window.clone().map(|i| (i, est[i] - truth[i])).collect()
}

/// RMS of `est - truth` inside the run's statistics window, degrees.
fn rms_error_deg(
    out: &batch::RunOutput,
    truth_csv: &std::path::Path,
    est: &[f64],
    name: &str,
) -> f64 {
    let d = window_errors(out, truth_csv, est, name);
    (d.iter().map(|(_, e)| e * e).sum::<f64>() / d.len() as f64)
        .sqrt()
        .to_degrees()
}

/// An NMEA log gives a height (GGA) and a speed and course over ground (RMC/VTG) but no
/// vertical velocity: the INS takes the course as horizontal velocity aiding and the RTK
/// height for the vertical channel. Without it the horizontal channels had only the VRU's
/// loose zero-velocity pseudo-measurements, and on the built-in campaign's NMEA runs the
/// level wandered (hsb-30, sea state 3 beam: 1.42° pitch RMS error with a MEMS IMU; 0.08°
/// aided by the course). With a standalone receiver the INS gives the attitude only, and
/// the heave's coverage is the band's, not the GNSS's.
#[test]
fn an_nmea_course_aids_the_horizontal_channels_and_a_standalone_height_not_the_heave() {
    use seakeep::synth::campaign::{GpsFormat, ImuGrade};
    let dir = std::env::temp_dir().join(format!("seakeep-ins-nmea-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let run_spec = |gnss: GnssKind, id: &str| {
        let mut spec = sea_run(11, 3, 30.0, seakeep::synth::encounter::Heading::Beam);
        spec.gps_format = GpsFormat::Nmea;
        (spec.gnss, spec.imu) = (gnss, ImuGrade::Mems);
        spec.id = id.into();
        spec
    };
    let specs = [
        run_spec(GnssKind::Rtk, "nmea-rtk"),
        run_spec(GnssKind::Standalone, "nmea-standalone"),
    ];
    seakeep::synth::generate_runs(&specs, &dir, "nmea", 11).unwrap();
    let campaign = seakeep::ingest::Campaign::from_path(dir.join("campaign.toml")).unwrap();
    let opts = ins_options(InsOptions::default());

    let rtk = batch::process(&campaign.runs[0].spec, &opts).unwrap();
    assert_eq!(
        rtk.motion.info.aiding.as_deref(),
        Some("gnss height+course")
    );
    let truth = dir.join("nmea-rtk/truth.csv");
    let (err, rms) = heave_error(&rtk, &truth);
    let roll = rms_error_deg(&rtk, &truth, &rtk.motion.attitude.roll_rad, "roll_rad");
    let pitch = rms_error_deg(&rtk, &truth, &rtk.motion.attitude.pitch_rad, "pitch_rad");
    eprintln!(
        "NMEA + RTK: heave {err:.4} m of {rms:.4} m, roll {roll:.3} deg, pitch {pitch:.3} deg"
    );
    assert!(err <= 0.02f64.max(0.02 * rms), "{err} of {rms}");
    // The level error no filter observes on a straight run: the drawn forward bias over g
    // and misalignment (README, Aided INS): 0.31° of pitch on this run. Aided by the
    // course the pitch is within the 1.25 times it (1.13; 1.23 with smsfusion's
    // decaying bias and no random walk, 1.79 and 0.55° with the VRU's pseudo-measurements),
    // the roll at 0.07° (0.12°, 0.24°).
    let acc = &serde_json::from_str::<serde_json::Value>(
        &std::fs::read_to_string(dir.join("nmea-rtk/truth.json")).unwrap(),
    )
    .unwrap()["sensors"]["accel"];
    let g = seakeep::ingest::units::STANDARD_GRAVITY_MPS2;
    let bound = (acc["gain"][0][2].as_f64().unwrap()
        + acc["turn_on_bias"][0].as_f64().unwrap() / g)
        .abs()
        .to_degrees();
    assert!(
        pitch <= 1.25 * bound,
        "pitch {pitch} against the bound {bound}"
    );
    assert!(roll < 0.18, "roll {roll}");
    let cov = &rtk.summary.validity.heave_coverage;
    assert_eq!(cov.observed_by.as_deref(), Some("gnss height+course"));

    let sa = batch::process(&campaign.runs[1].spec, &opts).unwrap();
    assert_eq!(
        sa.motion.info.aiding.as_deref(),
        Some("gnss height+course (attitude only)")
    );
    // The heave is the band's integration: its coverage is judged on the spectrum.
    let cov = &sa.summary.validity.heave_coverage;
    assert_eq!(cov.observed_by, None, "{cov:?}");
    assert!(cov.edge_ratio.is_some(), "{cov:?}");
    let _ = std::fs::remove_dir_all(&dir);
}

/// A boat running before a sea near the waves' speed meets them at periods of minutes: a
/// sea-state-4 following sea at 25 kn (the built-in campaign's hsb-39) has a tenth of its
/// heave energy below 0.01 Hz. The RTK-aided INS height observes it, and the heave keeps
/// it (cut at [`seakeep::motion::INS_HEAVE_LOW_HZ`], a 500-s period: all but the mean of
/// this 300-s record); cut at 0.01 Hz it was 8 cm off.
#[test]
fn rtk_heave_keeps_a_following_seas_slow_encounters() {
    use seakeep::synth::campaign::{GpsFormat, ImuFormat, ImuGrade, plan};
    let dir = std::env::temp_dir().join(format!("seakeep-ins-following-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    // The built-in campaign's run 39 as `seakeep synth` plans it, without its faults.
    let mut spec = plan(40, 300.0, 200.0, 7).remove(38);
    assert!(
        spec.id.starts_with("hsb-39-ss4-25kn-following"),
        "{}",
        spec.id
    );
    spec.faults = Vec::new();
    (spec.imu_format, spec.gps_format) = (ImuFormat::CsvSi, GpsFormat::Csv);
    (spec.gnss, spec.imu) = (GnssKind::Rtk, ImuGrade::Mems);
    spec.id = "following".into();
    seakeep::synth::generate_runs(&[spec], &dir, "following", 39).unwrap();
    let campaign = seakeep::ingest::Campaign::from_path(dir.join("campaign.toml")).unwrap();
    let opts = ins_options(InsOptions::default());
    let out = batch::process(&campaign.runs[0].spec, &opts).unwrap();
    let truth = dir.join("following/truth.csv");
    // The truth's share of heave variance below 0.01 Hz, from its DFT in the window.
    let h = truth_column(&truth, "heave_m");
    let w = out.window.clone();
    let x: Vec<f64> = {
        let mean = w.clone().map(|i| h[i]).sum::<f64>() / w.len() as f64;
        w.clone().map(|i| h[i] - mean).collect()
    };
    let fs = out.summary.fs_hz;
    let n = x.len();
    let power = |k: usize| {
        let (mut re, mut im) = (0.0, 0.0);
        for (j, v) in x.iter().enumerate() {
            let a = 2.0 * std::f64::consts::PI * (k * j) as f64 / n as f64;
            re += v * a.cos();
            im -= v * a.sin();
        }
        re * re + im * im
    };
    // Parseval: the one-sided sum over k = 1..n/2 is about half of n Σx².
    let total = n as f64 * x.iter().map(|v| v * v).sum::<f64>() / 2.0;
    let slow: f64 = (1..)
        .take_while(|&k| (k as f64) * fs / (n as f64) < 0.01)
        .map(power)
        .sum();
    let (err, rms) = heave_error(&out, &truth);
    eprintln!(
        "following sea: {:.1} % of the heave variance below 0.01 Hz; INS heave error {err:.4} m of {rms:.4} m",
        100.0 * slow / total
    );
    assert!(slow / total > 0.05, "{}", slow / total);
    assert_eq!(
        out.motion.info.aiding.as_deref(),
        Some("gnss height+velocity")
    );
    assert!(err <= 0.02f64.max(0.02 * rms), "{err} of {rms}");
    let _ = std::fs::remove_dir_all(&dir);
}

/// The truth's verdict per channel (`fail` when `truth.json` lists it as exceeding).
fn truth_verdict(truth_json: &std::path::Path, channel: &str) -> &'static str {
    let t: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(truth_json).unwrap()).unwrap();
    let exceeds = t["exceeds"].as_array().unwrap();
    if exceeds.iter().any(|c| c.as_str() == Some(channel)) {
        "fail"
    } else {
        "pass"
    }
}

/// Largest |error| of [`window_errors`] `d` (with their mean removed when `demean`, as
/// for heave) over the samples that `out.valid` marks invalid, in SI units.
fn worst_invalid_error(out: &batch::RunOutput, d: &[(usize, f64)], demean: bool) -> f64 {
    let mean = if demean {
        d.iter().map(|(_, e)| e).sum::<f64>() / d.len() as f64
    } else {
        0.0
    };
    d.iter()
        .filter(|(i, _)| !out.valid[*i])
        .map(|(_, e)| (e - mean).abs())
        .fold(0.0, f64::max)
}

/// A clipped accelerometer (the built-in campaign's hsb-27: ±2 g, its forward
/// accelerometer clipping on most wave encounters, 11 % of the record) and half a
/// second of missing IMU samples (hsb-34's logger stall), each with RTK height and
/// velocity. The INS is told to doubt those samples
/// ([`seakeep::motion::CLIP_EXCESS_STD`], [`seakeep::motion::MISSING_STD_OF_RANGE`]), so
/// the aiding bridges them: before, the clipped run's INS diverged (heave 71 cm off,
/// roll 12.6°, its innovations 1700 times their variance), and the gap's left a 0.7°
/// pitch error and 9.5 cm of heave error. The validity rule judges the doubted samples
/// by the smoother's own 1σ: the checks are no longer inconclusive, their verdicts are
/// the truth's, and the true error of every doubted sample stays within the bound
/// ([`seakeep::motion::validity::INS_BOUND_SIGMAS`] × 1σ).
#[test]
fn rtk_aiding_bridges_a_clipped_accelerometer_and_an_imu_gap() {
    use seakeep::synth::campaign::{Fault, GpsFormat, ImuFormat, ImuGrade, plan};
    let dir = std::env::temp_dir().join(format!("seakeep-ins-faults-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let mut clipped = plan(40, 150.0, 200.0, 7).remove(26);
    assert_eq!(clipped.faults, vec![Fault::Saturation]);
    let mut gap = sea_run(5, 3, 40.0, seakeep::synth::encounter::Heading::Following);
    gap.faults = vec![Fault::Gap];
    for (spec, id) in [(&mut clipped, "clipped"), (&mut gap, "gap")] {
        (spec.imu_format, spec.gps_format) = (ImuFormat::CsvSi, GpsFormat::Csv);
        (spec.gnss, spec.imu) = (GnssKind::Rtk, ImuGrade::Mems);
        spec.id = id.into();
    }
    seakeep::synth::generate_runs(&[clipped, gap], &dir, "faults", 27).unwrap();
    let campaign = seakeep::ingest::Campaign::from_path(dir.join("campaign.toml")).unwrap();
    let opts = ins_options(InsOptions::default());
    for run in &campaign.runs {
        let id = run.spec.id.clone();
        let out = batch::process(&run.spec, &opts).unwrap();
        let truth = dir.join(format!("{id}/truth.csv"));
        let s = &out.summary;
        let ins = s.methods.motion.ins.as_ref().unwrap();
        let nis = ins.nis_mean.unwrap();
        let (err, rms) = heave_error(&out, &truth);
        let v = &s.validity;
        eprintln!(
            "{id}: heave error {err:.4} m of {rms:.3} m; NIS {nis:.2}; invalid heave {:.1} %, bound {:.3} m; attitude bound {:.3} deg",
            100.0 * v.heave_faults.invalid_fraction,
            v.heave_faults.error_bound,
            v.attitude_faults.error_bound.to_degrees()
        );
        assert!(v.heave_faults.faults > 0, "{id}: the faults are found");
        assert!(err <= 0.02f64.max(0.02 * rms), "{id}: {err} of {rms}");
        assert!((0.1..=2.0).contains(&nis), "{id}: NIS {nis}");
        assert!(v.heave_faults.invalid_fraction < 0.2, "{id}");
        let m = &out.motion;
        for (est, name, bound) in [
            (&m.heave.position_m, "heave_m", v.heave_faults.error_bound),
            (
                &m.attitude.roll_rad,
                "roll_rad",
                v.attitude_faults.error_bound,
            ),
            (
                &m.attitude.pitch_rad,
                "pitch_rad",
                v.attitude_faults.error_bound,
            ),
        ] {
            let errors = window_errors(&out, &truth, est, name);
            let worst = worst_invalid_error(&out, &errors, name == "heave_m");
            // Roll and pitch carry the level error no filter observes (a MEMS bias over
            // g, up to 0.5°) besides what the fault adds.
            let unobservable = if name == "heave_m" {
                0.0
            } else {
                0.5f64.to_radians()
            };
            assert!(
                worst <= bound + unobservable,
                "{id} {name}: {worst} > {bound}"
            );
        }
        let truth_json = dir.join(format!("{id}/truth.json"));
        for c in &s.checks {
            assert_eq!(
                c.status.name(),
                truth_verdict(&truth_json, &c.channel),
                "{id} {}: {:?}",
                c.channel,
                c.reasons
            );
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// One gyro sample off by 3 rad/s (the built-in campaign's hsb-09 and hsb-28) steps the
/// integrated roll by almost a degree. Ingest's spike rule finds it and the INS doubts it,
/// so the aiding takes the step out within seconds: with an MRU-class IMU and its data
/// sheet the spike costs under 0.01° of roll RMS error (on hsb-09 it cost 0.06°, 0.012°
/// against 0.073°, before the INS was told).
#[test]
fn the_ins_doubts_a_gyro_spike() {
    use seakeep::synth::campaign::{Fault, GpsFormat, ImuGrade};
    let dir = std::env::temp_dir().join(format!("seakeep-ins-spike-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let specs: Vec<_> = [("clean", vec![]), ("spike", vec![Fault::Spike])]
        .into_iter()
        .map(|(id, faults)| {
            let mut spec = sea_run(9, 2, 25.0, seakeep::synth::encounter::Heading::Head);
            spec.faults = faults;
            spec.gps_format = GpsFormat::Csv;
            (spec.gnss, spec.imu) = (GnssKind::Rtk, ImuGrade::Mru);
            spec.id = id.into();
            spec
        })
        .collect();
    seakeep::synth::generate_runs(&specs, &dir, "spike", 9).unwrap();
    let campaign = seakeep::ingest::Campaign::from_path(dir.join("campaign.toml")).unwrap();
    let opts = ins_options(InsOptions::default());
    let roll: Vec<f64> = campaign
        .runs
        .iter()
        .map(|run| {
            let out = batch::process(&run.spec, &opts).unwrap();
            let truth = dir.join(format!("{}/truth.csv", run.spec.id));
            rms_error_deg(&out, &truth, &out.motion.attitude.roll_rad, "roll_rad")
        })
        .collect();
    eprintln!(
        "roll RMS error: clean {:.4} deg, with the spike {:.4} deg",
        roll[0], roll[1]
    );
    assert!(roll[1] <= roll[0] + 0.01, "{roll:?}");
    let _ = std::fs::remove_dir_all(&dir);
}

/// A boat rolling in a beam sea (sea state 3, 30 kn) logged by an MRU-class IMU with its
/// data sheet and RTK. The rectangle rule's attitude step integrates each interval's rate
/// from its first sample, so the attitude lags the motion by half a sample: an error of
/// `ω A dt / 2` that no aiding sees at wave frequencies (the built-in campaign's hsb-30:
/// 0.037° of roll). The trapezoid step ([`seakeep::motion::Strapdown`]) feeds the
/// interval's mean rate, and the lag goes.
#[test]
fn the_trapezoid_strapdown_step_removes_the_half_sample_lag_of_a_rolling_boat() {
    let spec = sea_run(30, 3, 30.0, seakeep::synth::encounter::Heading::Beam);
    let (dir, run) = mru_rtk_run(spec, "beam", 30);
    let run = &run;
    let truth = dir.join("beam/truth.csv");
    let roll = |strapdown| {
        let opts = ins_options(InsOptions {
            strapdown,
            ..InsOptions::default()
        });
        let out = batch::process(run, &opts).unwrap();
        rms_error_deg(&out, &truth, &out.motion.attitude.roll_rad, "roll_rad")
    };
    use seakeep::motion::Strapdown::{Rectangle, Trapezoid};
    let (r, t) = (roll(Rectangle), roll(Trapezoid));
    eprintln!("roll RMS error: rectangle {r:.4} deg, trapezoid {t:.4} deg");
    assert!(t < 0.015 && r > 2.0 * t, "{r} {t}");
    let _ = std::fs::remove_dir_all(&dir);
}

/// The RTK-aided INS height observes heave to zero frequency, but the heave is that
/// height above its band's lower edge, and a 10-s record cannot tell heave slower than
/// itself from the slow mean: in a following sea (sea state 3, 20 kn) the conditions put
/// 39 % of the heave variance below 0.1 Hz, so the heave is a lower bound and its check
/// cannot pass. The same sea over 150 s keeps 98 % of it above 0.0067 Hz: covered.
#[test]
fn a_short_rtk_record_in_a_following_sea_is_a_lower_bound_of_the_heave() {
    let mut coverage = Vec::new();
    for duration_s in [10.0, 150.0] {
        let mut spec = sea_run(4, 3, 20.0, seakeep::synth::encounter::Heading::Following);
        spec.duration_s = duration_s;
        let id = format!("following-{duration_s}");
        let (dir, run) = mru_rtk_run(spec, &id, 4);
        let out = batch::process(&run, &ins_options(InsOptions::default())).unwrap();
        let c = out.summary.validity.heave_coverage.clone();
        let heave = out
            .summary
            .checks
            .iter()
            .find(|c| c.channel == "heave")
            .unwrap();
        eprintln!("{duration_s} s: {c:?}; heave {}", heave.status.name());
        assert_eq!(c.observed_by.as_deref(), Some("gnss height+velocity"));
        coverage.push((c, heave.status.name()));
        let _ = std::fs::remove_dir_all(&dir);
    }
    let (short, long) = (&coverage[0], &coverage[1]);
    let min = seakeep::motion::validity::MIN_COVERAGE;
    assert!(
        short.0.poor && short.0.from_conditions.unwrap() < min,
        "{short:?}"
    );
    // A lower bound never passes: it fails only where it exceeds the limit already.
    assert_ne!(short.1, "pass");
    assert!(
        !long.0.poor && long.0.from_conditions.unwrap() > min,
        "{long:?}"
    );
}

/// The level error a MEMS IMU's drawn errors set on a straight run, roll and pitch,
/// degrees: `|G_yz + b_y/g|` and `|G_xz + b_x/g|` (README, Aided INS).
/// Run `index` of the built-in campaign's plan (seed 7, 200 Hz, `duration_s`) with RTK
/// GNSS, changed by `set`, generated alone into a fresh directory as run `name`.
fn planned_rtk_run(
    index: usize,
    duration_s: f64,
    name: &str,
    set: impl FnOnce(&mut seakeep::synth::campaign::RunSpec),
) -> (std::path::PathBuf, seakeep::ingest::Campaign) {
    let dir = std::env::temp_dir().join(format!("seakeep-ins-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let mut spec = seakeep::synth::campaign::plan(40, duration_s, 200.0, 7).remove(index);
    set(&mut spec);
    spec.gnss = GnssKind::Rtk;
    spec.id = name.into();
    seakeep::synth::generate_runs(&[spec], &dir, name, 10).unwrap();
    let campaign = seakeep::ingest::Campaign::from_path(dir.join("campaign.toml")).unwrap();
    (dir, campaign)
}

fn unobservable_level_deg(truth_json: &std::path::Path) -> [f64; 2] {
    let t: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(truth_json).unwrap()).unwrap();
    let acc = &t["sensors"]["accel"];
    let g = seakeep::ingest::units::STANDARD_GRAVITY_MPS2;
    let term = |i: usize| {
        (acc["gain"][i][2].as_f64().unwrap() + acc["turn_on_bias"][i].as_f64().unwrap() / g)
            .abs()
            .to_degrees()
    };
    [term(1), term(0)]
}

/// A calm sea (the built-in campaign's hsb-10: sea state 2, head seas at 35 kn, NMEA RTK
/// receiver, MEMS IMU, without its stuck-receiver fault), where the heave accelerations
/// are too small to tell a tilt from a horizontal accelerometer bias. smsfusion's
/// Gauss–Markov bias forgets the 5-mg turn-on prior within minutes: the smoother reports
/// a roll 1σ of 0.06° and is 0.50° off (the bound the drawn errors set is 0.43°; on the
/// campaign's hsb-10, with its fault, 0.91°). With the turn-on bias a drifting constant
/// ([`seakeep::motion::ins::BiasModel::RandomWalk`], the default) and the data sheet's
/// bias random walk, the level is within 1.25 times its bound and within 3 times its own
/// smoothed 1σ (measured: 0.30° / 0.06° against bounds of 0.43° / 0.26° and a 1σ of
/// 0.18°).
#[test]
fn a_turn_on_bias_that_does_not_decay_keeps_the_calm_sea_level_honest() {
    use seakeep::motion::ins::BiasModel;
    let (dir, campaign) = planned_rtk_run(9, 300.0, "calm", |spec| {
        assert!(spec.id.starts_with("hsb-10-ss2-35kn-head"), "{}", spec.id);
        spec.faults = Vec::new();
    });
    let run = &campaign.runs[0].spec;
    let truth = dir.join("calm/truth.csv");
    let bound = unobservable_level_deg(&dir.join("calm/truth.json"));
    // [roll, pitch] RMS errors and smoothed 1σ, degrees.
    let level = |bias_model| {
        let out = batch::process(
            run,
            &ins_options(InsOptions {
                bias_model,
                ..InsOptions::default()
            }),
        )
        .unwrap();
        assert_eq!(
            out.motion.info.aiding.as_deref(),
            Some("gnss height+course")
        );
        let a = &out.motion.attitude;
        let err = [
            rms_error_deg(&out, &truth, &a.roll_rad, "roll_rad"),
            rms_error_deg(&out, &truth, &a.pitch_rad, "pitch_rad"),
        ];
        let est = out.motion.info.ins.as_ref().unwrap();
        let std = [est.roll_std_rad, est.pitch_std_rad].map(f64::to_degrees);
        eprintln!("{bias_model:?}: roll/pitch {err:.3?} deg, 1σ {std:.3?}, bound {bound:.3?}");
        (err, std)
    };
    let (err, std) = level(BiasModel::RandomWalk);
    for i in 0..2 {
        assert!(err[i] <= 1.25 * bound[i], "{err:?} against {bound:?}");
        assert!(err[i] <= 3.0 * std[i], "{err:?} against 1σ {std:?}");
    }
    // smsfusion's bias model on the same run: an error its 1σ does not cover.
    let (err, std) = level(BiasModel::GaussMarkov);
    assert!(
        (0..2).any(|i| err[i] > 3.0 * std[i]),
        "{err:?} against 1σ {std:?}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

/// The covariance carried only between updates (the toolkit's default) against every
/// sample (smsfusion's filter) on the built-in campaign's hsb-27 with RTK aiding, 150 s:
/// its clipped accelerometer makes doubted samples, which end the spans. The two are the
/// same filter to third order in the 0.1-s aiding interval: heave, roll and pitch agree
/// to far below their errors (measured on the 300-s RTK campaigns: heave within 1.2 µm,
/// roll and pitch within 5e-7 rad), the smoothed 1σ's medians within a few percent (the
/// smoothed covariance is linear between updates), and the validity and the verdicts are
/// the same.
#[test]
fn the_covariance_between_updates_gives_every_samples_motion() {
    use seakeep::motion::ins::CovarianceStep;
    let (dir, campaign) = planned_rtk_run(26, 150.0, "spans", |spec| {
        assert!(spec.id.starts_with("hsb-27"), "{}", spec.id);
    });
    let run = |covariance_step| {
        let o = InsOptions {
            covariance_step,
            ..InsOptions::default()
        };
        batch::process(&campaign.runs[0].spec, &ins_options(o)).unwrap()
    };
    let (every, spans) = (
        run(CovarianceStep::EverySample),
        run(CovarianceStep::BetweenUpdates),
    );
    assert_eq!(
        InsOptions::default().covariance_step,
        CovarianceStep::BetweenUpdates
    );
    let max_diff = |a: &[f64], b: &[f64]| {
        a.iter()
            .zip(b)
            .map(|(x, y)| (x - y).abs())
            .fold(0.0f64, f64::max)
    };
    let (m, n) = (&every.motion, &spans.motion);
    let heave = max_diff(&m.heave.position_m, &n.heave.position_m);
    let roll = max_diff(&m.attitude.roll_rad, &n.attitude.roll_rad);
    let pitch = max_diff(&m.attitude.pitch_rad, &n.attitude.pitch_rad);
    let (e, s) = (
        every.summary.methods.motion.ins.as_ref().unwrap(),
        spans.summary.methods.motion.ins.as_ref().unwrap(),
    );
    let rel = |a: f64, b: f64| (a - b).abs() / a;
    let std = [
        rel(e.heave_std_m.unwrap(), s.heave_std_m.unwrap()),
        rel(e.roll_std_rad, s.roll_std_rad),
        rel(e.pitch_std_rad, s.pitch_std_rad),
    ];
    eprintln!("heave {heave:.1e} m, roll {roll:.1e} rad, pitch {pitch:.1e} rad; 1σ {std:?}");
    assert!(heave < 1e-5 && roll < 1e-5 && pitch < 1e-5);
    assert!(std.iter().all(|&r| r < 0.03), "{std:?}");
    assert!(e.nis_mean.is_some() && rel(e.nis_mean.unwrap(), s.nis_mean.unwrap()) < 1e-3);
    assert_eq!(every.valid, spans.valid);
    let verdicts = |o: &batch::RunOutput| {
        o.summary
            .checks
            .iter()
            .map(|c| (c.channel.clone(), c.status.name()))
            .collect::<Vec<_>>()
    };
    assert_eq!(verdicts(&every), verdicts(&spans));
    let _ = std::fs::remove_dir_all(&dir);
}
