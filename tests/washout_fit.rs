//! Washout fitting: verdicts on the shipped platform, the campaign answer, bad input.

use crate::washout_support;

use std::path::Path;

use seakeep::platform::{Platform, Trajectory};
use seakeep::washout::{BoatMotion, Verdict, WashoutError, WashoutSpec, analyse, campaign};
use washout_support::{hsb, large_trial, root, small_trial, spec};

#[test]
fn a_small_trial_fits_raw_and_needs_no_washout() {
    let traj = small_trial(50.0, 60.0);
    let boat = BoatMotion {
        trajectory: &traj,
        surge_sway_mps2: None,
    };
    // With the head at P the raw replay gives the rider exactly the boat's cues.
    let mut at_p = spec();
    at_p.head_position_m = [0.0; 3];
    let exact = analyse(&boat, &hsb(), &at_p).unwrap().analysis.raw_fidelity;
    assert!((exact.score - 1.0).abs() < 1e-12, "{exact:?}");
    for c in &exact.channels {
        assert!(c.rms_error <= 1e-12 * c.rms_boat.max(1e-3), "{c:?}");
        assert!(
            c.correlation.is_none_or(|r| (r - 1.0).abs() < 1e-9),
            "{c:?}"
        );
    }
    let out = analyse(&boat, &hsb(), &spec()).unwrap();
    let a = &out.analysis;
    assert_eq!(a.verdict, Verdict::FitsRaw);
    assert!(a.raw.fits && a.raw.exceeded.is_empty() && a.washout.is_none());
    assert_eq!(out.sim, traj);
    assert!(out.needs.as_ref().unwrap().violations.is_empty());
    // With the head 1 m above P, rolling the cabin about P adds a lateral acceleration
    // the boat's reference point does not have; angular rates are still exact.
    assert!(a.raw_fidelity.score < 1.0 - 1e-3);
    for c in &a.raw_fidelity.channels[3..] {
        assert!(c.rms_error <= 1e-12 * c.rms_boat.max(1e-3), "{c:?}");
    }
    let json = serde_json::to_value(a).unwrap();
    assert_eq!(json["verdict"], "fits_raw");
}

#[test]
fn a_large_trial_fits_after_washout_within_every_limit() {
    let platform = hsb();
    let spec = spec();
    let traj = large_trial(50.0, 60.0);
    // A slow surge and sway (a boat speeding up and turning) for the tilt coordination.
    let surge_sway: Vec<[f64; 2]> = traj
        .rows
        .iter()
        .map(|r| {
            let x = std::f64::consts::TAU * 0.02 * r.t_s;
            [1.5 * x.sin(), 0.8 * (1.0 - x.cos())]
        })
        .collect();
    let boat = BoatMotion {
        trajectory: &traj,
        surge_sway_mps2: Some(&surge_sway),
    };
    let peak = |f: fn(&seakeep::platform::TrajectoryRow) -> f64| {
        traj.rows.iter().map(|r| f(r).abs()).fold(0.0, f64::max)
    };
    assert!((peak(|r| r.heave_m) - 0.5).abs() < 1e-12);
    assert!((peak(|r| r.roll_rad) - 25f64.to_radians()).abs() < 1e-12);
    let out = analyse(&boat, &platform, &spec).unwrap();
    let a = &out.analysis;
    assert_eq!(a.verdict, Verdict::FitsWithWashout, "{a}");
    assert!(!a.raw.fits);
    assert!(
        a.raw
            .exceeded
            .iter()
            .any(|s| s.samples > 0 && s.worst_excess > 0.0)
    );
    // How often and how far, recounted from the platform's own per-sample dynamics
    // against the stroke maximum tightened by 5 % of the 0.5-1.3 m range.
    let mut raw = Vec::new();
    platform.run_trajectory(&traj, None, &mut raw).unwrap();
    let bound = 1.3 - 0.05 * 0.8;
    let over = raw
        .iter()
        .filter(|s| s.dynamics.legs.iter().any(|l| l.length_m > bound))
        .count();
    let longest = raw
        .iter()
        .flat_map(|s| s.dynamics.legs.iter().map(|l| l.length_m))
        .fold(0.0, f64::max);
    let s = a
        .raw
        .exceeded
        .iter()
        .find(|s| s.limit == seakeep::platform::LimitKind::StrokeMax)
        .unwrap();
    assert_eq!(s.samples, over);
    assert!((s.time_fraction - over as f64 / traj.rows.len() as f64).abs() < 1e-15);
    assert!((s.bound - bound).abs() < 1e-12 && (s.worst_value - longest).abs() < 1e-12);
    assert!((s.worst_excess - (longest - bound)).abs() < 1e-12);
    let w = a.washout.as_ref().unwrap();
    // Independent check: the chosen motion through the platform's own needs.
    let needs = out.needs.as_ref().unwrap();
    assert!(needs.violations.is_empty(), "{needs}");
    let mut samples = Vec::new();
    platform
        .run_trajectory(&out.sim, None, &mut samples)
        .unwrap();
    assert!(samples.iter().all(|s| s.violation.is_none()));
    // The margin: 5 % of the 0.8 m stroke range, of the 14 kN force range, of 1 m/s.
    let m = &w.margins;
    let tol = 1e-9;
    assert!(m.stroke_low_m.unwrap() >= 0.05 * 0.8 - tol, "{m:?}");
    assert!(m.stroke_high_m.unwrap() >= 0.05 * 0.8 - tol);
    assert!(m.velocity_mps.unwrap() >= 0.05 - tol);
    assert!(m.force_low_n.unwrap() >= 0.05 * 14000.0 - 1e-6);
    assert!(m.force_high_n.unwrap() >= 0.05 * 14000.0 - 1e-6);
    assert!(w.params.scale > 0.0 && w.params.scale <= 1.0);
    assert!(w.fidelity.score > 0.0 && w.fidelity.score < a.raw_fidelity.score + 1.0);
    // The chosen point is the best feasible point of the grid.
    let best = w
        .grid
        .iter()
        .filter_map(|g| g.score)
        .fold(f64::NEG_INFINITY, f64::max);
    assert_eq!(best, w.fidelity.score);
    // The tilt coordination took part, within its rate limit.
    let (outcome_tilt, rate_limit) = (
        seakeep::washout::Washout::with_params(&spec, &w.params, 50.0, 9.81)
            .unwrap()
            .run(&boat)
            .unwrap(),
        spec.tilt.rate_limit_deg_s.to_radians(),
    );
    let tilt_peak = outcome_tilt
        .tilt_rad
        .iter()
        .map(|t| t[1].abs())
        .fold(0.0, f64::max);
    assert!(tilt_peak > 1f64.to_radians(), "{tilt_peak}");
    assert_eq!(outcome_tilt.trajectory, out.sim);
    let tilt_rate = outcome_tilt
        .tilt_rad
        .windows(2)
        .map(|p| ((p[1][0] - p[0][0]).abs().max((p[1][1] - p[0][1]).abs())) * 50.0)
        .fold(0.0, f64::max);
    assert!(tilt_rate <= rate_limit * (1.0 + 1e-9), "{tilt_rate}");
    // The washed-out motion is smaller than the boat's.
    let peak = |t: &Trajectory| t.rows.iter().map(|r| r.roll_rad.abs()).fold(0.0, f64::max);
    assert!(peak(&out.sim) < peak(&traj));
}

#[test]
fn campaign_counts_runs_and_finds_the_stroke_that_fits_raw() {
    let platform = hsb();
    let spec = spec();
    let (small, large) = (small_trial(50.0, 60.0), large_trial(50.0, 60.0));
    let runs: Vec<_> = [&small, &large]
        .iter()
        .map(|t| {
            let boat = BoatMotion {
                trajectory: t,
                surge_sway_mps2: None,
            };
            analyse(&boat, &platform, &spec).unwrap().analysis
        })
        .collect();
    let c = campaign(&runs);
    assert_eq!(
        (c.runs, c.fit_raw, c.need_washout, c.do_not_fit),
        (2, 1, 1, 0)
    );
    let [lo, hi] = c.stroke_needed_m.unwrap();
    let legs = runs[1].raw.legs.unwrap();
    let min = legs
        .iter()
        .map(|l| l.stroke_min_m)
        .fold(f64::INFINITY, f64::min);
    let max = legs.iter().map(|l| l.stroke_max_m).fold(0.0, f64::max);
    assert!(lo <= min && hi >= max);
    // A platform with the suggested stroke (and every other limit opened where the
    // campaign says the stroke alone is not enough) fits the large run raw.
    let [slo, shi] = c.stroke_with_margin_m.unwrap();
    assert!((slo + 0.05 * (shi - slo) - lo).abs() < 1e-12);
    let mut config = platform.config().clone();
    let limits = config.limits.as_mut().unwrap();
    limits.stroke_min_m = Some(slo - 1e-9);
    limits.stroke_max_m = Some(shi + 1e-9);
    for other in &c.other_limits_exceeded {
        use seakeep::platform::LimitKind as K;
        match other {
            K::Velocity => limits.velocity_max_mps = None,
            K::ForceMin | K::ForceMax => (limits.force_min_n, limits.force_max_n) = (None, None),
            K::ThetaMin | K::ThetaMax => {
                (limits.theta_min_deg, limits.theta_max_deg) = (None, None)
            }
            K::SliderMin | K::SliderMax => {
                (limits.slider_min_m, limits.slider_max_m) = (None, None)
            }
            _ => {}
        }
    }
    let bigger = Platform::from_config(config).unwrap();
    let boat = BoatMotion {
        trajectory: &large,
        surge_sway_mps2: None,
    };
    let again = analyse(&boat, &bigger, &spec).unwrap().analysis;
    assert_eq!(again.verdict, Verdict::FitsRaw, "{again}");
}

#[test]
fn bad_specs_name_the_key_and_the_file() {
    let text = std::fs::read_to_string(root().join("filters/washout-classical.toml")).unwrap();
    let path = Path::new("filters/washout-test.toml");
    let err = |t: &str| WashoutSpec::from_toml_str(t, path).unwrap_err().to_string();
    let e = err(&text.replace("scale = 1.0", "scale = 1.0\nscael = 2"));
    assert!(
        e.contains("washout-test.toml") && e.contains("scael"),
        "{e}"
    );
    let e = err(&text.replace("order = 3", "order = 1"));
    assert!(e.contains("heave.order = 1"), "{e}");
    let e = err(&text.replace(
        "family = \"butter\"\norder = 3",
        "family = \"cheby2\"\norder = 3",
    ));
    assert!(e.contains("heave"), "{e}");
    let e = err(&text.replace("margin = 0.05", "margin = 0.7"));
    assert!(e.contains("fit.margin = 0.7"), "{e}");
    let e = err(&text.replace("band_hz = [0.1, 5.0]", "band_hz = [5.0, 0.1]"));
    assert!(e.contains("fidelity.band_hz"), "{e}");
    let e = err(&text.replace("limit_mps2 = 5.0", ""));
    assert!(e.contains("limit_mps2"), "{e}");
}

#[test]
fn every_shipped_washout_spec_parses() {
    let mut n = 0;
    for entry in std::fs::read_dir(root().join("filters")).unwrap() {
        let path = entry.unwrap().path();
        let name = path.file_name().unwrap().to_string_lossy().into_owned();
        if name.starts_with("washout-") && name.ends_with(".toml") {
            WashoutSpec::from_path(&path).unwrap();
            n += 1;
        }
    }
    assert!(n >= 1);
}

#[test]
fn bad_trajectories_are_refused_with_the_row() {
    let spec = spec();
    let platform = hsb();
    let mut traj = small_trial(50.0, 10.0);
    traj.rows[100].t_s += 0.005;
    let boat = BoatMotion {
        trajectory: &traj,
        surge_sway_mps2: None,
    };
    let e = analyse(&boat, &platform, &spec).unwrap_err();
    assert!(
        matches!(e, WashoutError::NonUniform { line: 102, .. }),
        "{e}"
    );
    let mut traj = small_trial(50.0, 10.0);
    traj.rows[7].q_ddot[1] = f64::NAN;
    let boat = BoatMotion {
        trajectory: &traj,
        surge_sway_mps2: None,
    };
    let e = analyse(&boat, &platform, &spec).unwrap_err().to_string();
    assert!(
        e.contains("line 9") && e.contains("roll_ddot_radps2"),
        "{e}"
    );
    let xy = vec![[0.0; 2]; 3];
    let boat = BoatMotion {
        trajectory: &traj,
        surge_sway_mps2: Some(&xy),
    };
    let e = analyse(&boat, &platform, &spec).unwrap_err().to_string();
    assert!(e.contains("surge_sway_mps2 has 3 samples"), "{e}");
    let short = small_trial(50.0, 0.5);
    let boat = BoatMotion {
        trajectory: &short,
        surge_sway_mps2: None,
    };
    assert!(matches!(
        analyse(&boat, &platform, &spec).unwrap_err(),
        WashoutError::TooShort { rows: 25, .. }
    ));
    // A cut-off above Nyquist is a design error, not a panic.
    let mut s = spec.clone();
    s.heave.cutoff_hz = 30.0;
    let traj = small_trial(50.0, 10.0);
    let boat = BoatMotion {
        trajectory: &traj,
        surge_sway_mps2: None,
    };
    let e = seakeep::washout::run_spec(&boat, &platform, &s)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("heave high-pass") && e.contains("Nyquist"),
        "{e}"
    );
}

#[test]
fn a_decimated_search_is_as_faithful_as_the_full_rate_one_and_holds_at_full_rate() {
    let platform = hsb();
    let traj = large_trial(200.0, 30.0);
    let boat = BoatMotion {
        trajectory: &traj,
        surge_sway_mps2: None,
    };
    let mut full = spec();
    full.fit.search_rate_hz = None;
    let mut coarse = spec();
    coarse.fit.search_rate_hz = Some(50.0);
    let a = analyse(&boat, &platform, &full).unwrap();
    let b = analyse(&boat, &platform, &coarse).unwrap();
    assert_eq!(a.analysis.verdict, Verdict::FitsWithWashout);
    assert_eq!(b.analysis.verdict, Verdict::FitsWithWashout);
    let (wa, wb) = (
        a.analysis.washout.as_ref().unwrap(),
        b.analysis.washout.as_ref().unwrap(),
    );
    // Grid points whose scores are close may swap; what the search maximises, the
    // fidelity at the full rate, is within 0.02 of the full-rate search's.
    assert!(
        (wa.fidelity.score - wb.fidelity.score).abs() <= 0.02,
        "{:?} {} / {:?} {}",
        wa.params,
        wa.fidelity.score,
        wb.params,
        wb.fidelity.score
    );
    // The decimated choice, run at 200 Hz, keeps the limits tightened by the margin.
    let tight = seakeep::washout::fit::tightened(&platform, coarse.fit.margin).unwrap();
    assert_eq!(b.sim.rows.len(), traj.rows.len());
    assert!(seakeep::washout::fit::fits(&tight, &b.sim));
}
