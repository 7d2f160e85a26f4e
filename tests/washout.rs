//! Washout: each channel against its analytic response, tilt coordination within its rate
//! limit, the fit verdicts on the shipped platform, the campaign answer, and bad input.

use std::f64::consts::{PI, TAU};
use std::path::{Path, PathBuf};

use seakeep::platform::{Platform, Trajectory, TrajectoryRow, Vector3};
use seakeep::washout::{
    BoatMotion, Verdict, Washout, WashoutError, WashoutSpec, analyse, campaign, sim_cues,
};

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn spec() -> WashoutSpec {
    WashoutSpec::from_path(&root().join("filters/washout-classical.toml")).unwrap()
}

fn hsb() -> Platform {
    Platform::from_file(&root().join("trials/hsb-platform.toml")).unwrap()
}

const G: f64 = 9.81;

/// Rows at `fs` over `duration_s`; `f(t)` gives (q, q̇, q̈) as three [heave, roll, pitch].
fn rows(fs: f64, duration_s: f64, f: impl Fn(f64) -> [[f64; 3]; 3]) -> Trajectory {
    let n = (duration_s * fs).round() as usize;
    Trajectory::from(
        (0..n)
            .map(|k| {
                let t = k as f64 / fs;
                let [q, qd, qdd] = f(t);
                TrajectoryRow {
                    line: k as u64 + 2,
                    t_s: t,
                    heave_m: q[0],
                    roll_rad: q[1],
                    pitch_rad: q[2],
                    q_dot: Vector3::from(qd),
                    q_ddot: Vector3::from(qdd),
                }
            })
            .collect::<Vec<_>>(),
    )
}

/// A sum of sines `Σ a sin(2π f t + φ)` and its two derivatives.
fn multisine(parts: &[(f64, f64, f64)], t: f64) -> [f64; 3] {
    parts.iter().fold([0.0; 3], |acc, &(a, f, ph)| {
        let w = TAU * f;
        let x = w * t + ph;
        [
            acc[0] + a * x.sin(),
            acc[1] + a * w * x.cos(),
            acc[2] - a * w * w * x.sin(),
        ]
    })
}

fn large_trial(fs: f64, duration_s: f64) -> Trajectory {
    // Heave peaks near 0.5 m, roll near 25 deg, pitch near 10 deg.
    let heave = [(0.25, 0.2, 0.0), (0.15, 0.35, 1.0), (0.1, 0.6, 2.0)];
    let roll = [
        (15f64.to_radians(), 0.15, 0.3),
        (10f64.to_radians(), 0.3, 0.5),
    ];
    let pitch = [
        (6f64.to_radians(), 0.25, 0.7),
        (4f64.to_radians(), 0.45, 1.9),
    ];
    rows(fs, duration_s, |t| {
        let (h, r, p) = (
            multisine(&heave, t),
            multisine(&roll, t),
            multisine(&pitch, t),
        );
        [[h[0], r[0], p[0]], [h[1], r[1], p[1]], [h[2], r[2], p[2]]]
    })
}

fn small_trial(fs: f64, duration_s: f64) -> Trajectory {
    let heave = [(0.03, 0.4, 0.0), (0.02, 0.7, 1.0)];
    let roll = [(2f64.to_radians(), 0.3, 0.5)];
    let pitch = [(1.5f64.to_radians(), 0.35, 1.2)];
    rows(fs, duration_s, |t| {
        let (h, r, p) = (
            multisine(&heave, t),
            multisine(&roll, t),
            multisine(&pitch, t),
        );
        [[h[0], r[0], p[0]], [h[1], r[1], p[1]], [h[2], r[2], p[2]]]
    })
}

/// Step response of `1/(s² + 2ζωs + ω²)`.
fn second_order_step(w: f64, zeta: f64, t: f64) -> f64 {
    let wd = w * (1.0 - zeta * zeta).sqrt();
    let c = zeta / (1.0 - zeta * zeta).sqrt();
    (1.0 - (-zeta * w * t).exp() * ((wd * t).cos() + c * (wd * t).sin())) / (w * w)
}

/// Step response of `s / ((s + ω)(s² + ωs + ω²))`, the position of a third-order
/// Butterworth high-pass `s³/((s+ω)(s²+ωs+ω²))` after `1/s²`:
/// `(1/ω²)[e^{-ωt} - e^{-ωt/2}(cos ω_d t - sin ω_d t/√3)]`, `ω_d = ω√3/2`.
fn third_order_step(w: f64, t: f64) -> f64 {
    let wd = w * 3f64.sqrt() / 2.0;
    ((-w * t).exp() - (-0.5 * w * t).exp() * ((wd * t).cos() - (wd * t).sin() / 3f64.sqrt()))
        / (w * w)
}

/// Runs the heave channel on a step of acceleration `a`; returns (t, z) pairs.
fn heave_step(spec: &WashoutSpec, fs: f64, a: f64) -> Vec<(f64, f64)> {
    let traj = rows(fs, 40.0, |_| [[0.0; 3], [0.0; 3], [a, 0.0, 0.0]]);
    let boat = BoatMotion {
        trajectory: &traj,
        surge_sway_mps2: None,
    };
    let sim = Washout::new(spec, fs, G).unwrap().run(&boat).unwrap();
    sim.trajectory
        .rows
        .iter()
        .map(|r| (r.t_s, r.heave_m))
        .collect()
}

#[test]
fn heave_third_order_step_matches_the_inverse_laplace_transform() {
    let (fs, a) = (200.0, 1.5);
    let spec = spec();
    assert_eq!(
        (spec.heave.order, spec.heave.family.as_str()),
        (3, "butter")
    );
    let w = TAU * spec.heave.cutoff_hz;
    let z = heave_step(&spec, fs, a);
    // The trapezoid rule sees the step as a ramp over the first sample: the analytic
    // response is delayed by half a sample.
    let peak = z.iter().map(|p| p.1.abs()).fold(0.0, f64::max);
    let worst = z
        .iter()
        .map(|&(t, zi)| (zi - a * third_order_step(w, t + 0.5 / fs)).abs())
        .fold(0.0, f64::max);
    assert!(worst < 2e-4 * peak, "worst {worst:e} of peak {peak}");
    // The washout returns the platform to neutral after a sustained acceleration.
    assert!(z.last().unwrap().1.abs() < 1e-3 * peak);
    // Peak of the analytic response (found numerically): a / ω² times 0.5-ish, here checked
    // against the formula at its own maximum.
    let analytic_peak = (0..40000)
        .map(|k| (a * third_order_step(w, k as f64 * 1e-3)).abs())
        .fold(0.0, f64::max);
    assert!((peak - analytic_peak).abs() < 1e-4 * analytic_peak);
}

#[test]
fn heave_second_order_step_settles_at_a_over_omega_squared() {
    let (fs, a) = (100.0, -2.0);
    let mut spec = spec();
    spec.heave.order = 2;
    spec.heave.cutoff_hz = 0.5;
    let w = TAU * 0.5;
    let z = heave_step(&spec, fs, a);
    let worst = z
        .iter()
        .map(|&(t, zi)| (zi - a * second_order_step(w, 0.5f64.sqrt(), t + 0.5 / fs)).abs())
        .fold(0.0, f64::max);
    assert!(worst < 5e-4 * (a / (w * w)).abs(), "worst {worst:e}");
    // It settles at a/ω_w² with ω_w = 2 fs tan(ω/(2 fs)), the pre-warped cut-off of the
    // bilinear design (1.7e-5 above ω² at this rate).
    let w_warped = 2.0 * fs * (w / (2.0 * fs)).tan();
    assert!((z.last().unwrap().1 - a / (w_warped * w_warped)).abs() < 1e-9);
}

#[test]
fn heave_limiter_clamps_the_scaled_acceleration() {
    let mut spec = spec();
    spec.heave.limit_mps2 = 1.0;
    let unlimited = heave_step(
        &{
            let mut s = spec.clone();
            s.heave.limit_mps2 = 100.0;
            s
        },
        100.0,
        1.0,
    );
    let limited = heave_step(&spec, 100.0, 3.0);
    for (u, l) in unlimited.iter().zip(&limited) {
        assert!((u.1 - l.1).abs() < 1e-12);
    }
}

/// Impulse response of `1/(s² + 2ζωs + ω²)`: `e^{-ζωt} sin(ω_d t) / ω_d`.
fn second_order_impulse(w: f64, zeta: f64, t: f64) -> f64 {
    let wd = w * (1.0 - zeta * zeta).sqrt();
    (-zeta * w * t).exp() * (wd * t).sin() / wd
}

/// Worst error of the rotation channel's angle after a step of rate at `fs`, against the
/// inverse Laplace transform of `(H_hp/s)(R/s) = R/(s² + √2 ωs + ω²)` at `t + T/2`,
/// relative to its peak.
fn rotation_step_error(fs: f64) -> f64 {
    let rate = 5f64.to_radians();
    let spec = spec();
    let w = TAU * spec.rotation.cutoff_hz;
    let zeta = 0.5f64.sqrt();
    let traj = rows(fs, 60.0, |_| [[0.0; 3], [0.0, rate, -rate], [0.0; 3]]);
    let boat = BoatMotion {
        trajectory: &traj,
        surge_sway_mps2: None,
    };
    let sim = Washout::new(&spec, fs, G).unwrap().run(&boat).unwrap();
    let (mut worst, mut peak): (f64, f64) = (0.0, 0.0);
    for r in &sim.trajectory.rows {
        let expected = rate * second_order_impulse(w, zeta, r.t_s + 0.5 / fs);
        worst = worst.max((r.roll_rad - expected).abs());
        peak = peak.max(expected.abs());
        // Pitch gets the negated rate: the channel is linear.
        assert!((r.pitch_rad + r.roll_rad).abs() < 1e-15);
    }
    worst / peak
}

#[test]
fn rotation_rate_step_gives_the_second_order_angle_response() {
    let (e100, e400) = (rotation_step_error(100.0), rotation_step_error(400.0));
    assert!(e100 < 1e-5, "{e100:e}");
    // Second-order accuracy: four times the rate, a sixteenth of the error.
    assert!(e400 < e100 / 10.0, "{e100:e} -> {e400:e}");
}

#[test]
fn sustained_surge_tilts_the_cabin_within_the_rate_limit_and_returns_it() {
    let fs = 100.0;
    let spec = spec();
    let traj = rows(fs, 120.0, |_| [[0.0; 3]; 3]);
    let n = traj.rows.len();
    // 2 m/s² forward from 5 s to 45 s, 1 m/s² to port from 10 s to 40 s.
    let xy: Vec<[f64; 2]> = traj
        .rows
        .iter()
        .map(|r| {
            let on = |a: f64, b: f64| if r.t_s >= a && r.t_s < b { 1.0 } else { 0.0 };
            [2.0 * on(5.0, 45.0), on(10.0, 40.0)]
        })
        .collect();
    let boat = BoatMotion {
        trajectory: &traj,
        surge_sway_mps2: Some(&xy),
    };
    let sim = Washout::new(&spec, fs, G).unwrap().run(&boat).unwrap();
    let limit = spec.tilt.rate_limit_deg_s.to_radians();
    let rates: Vec<[f64; 2]> = sim
        .trajectory
        .rows
        .iter()
        .map(|r| [r.q_dot[1], r.q_dot[2]])
        .collect();
    let max_rate = rates
        .iter()
        .flat_map(|r| r.iter().map(|x| x.abs()))
        .fold(0.0, f64::max);
    assert!(max_rate <= limit * (1.0 + 1e-12), "{max_rate} > {limit}");
    // The limiter worked: without it the 2 m/s² step would tilt faster than 3 deg/s.
    assert!(max_rate > limit * (1.0 - 1e-9));
    // The tilt reaches the angle whose gravity component is the acceleration...
    let at = |t: f64| &sim.trajectory.rows[(t * fs) as usize];
    let pitch_target = -(2.0f64 / G).asin();
    assert!((at(39.0).pitch_rad - pitch_target).abs() < 1e-4);
    let roll_target = (1.0 / (G * pitch_target.cos())).asin();
    assert!((at(39.0).roll_rad - roll_target).abs() < 1e-4);
    // ...so the rider at the head feels the boat's specific force (2, 1, ~g) m/s².
    let cues = sim_cues(&sim.trajectory.rows, &spec.head_position_m, G);
    let f = cues.specific_force_mps2[(39.0 * fs) as usize];
    assert!(
        (f[0] - 2.0).abs() < 1e-3 && (f[1] - 1.0).abs() < 1e-3,
        "{f:?}"
    );
    // The tilt rate and acceleration are continuous enough for the actuators: bounded.
    let acc_max = sim
        .trajectory
        .rows
        .iter()
        .map(|r| r.q_ddot[2].abs())
        .fold(0.0, f64::max);
    // Before the rate limit engages the tilt follows its low-passed target, whose second
    // derivative after a step θ peaks at ω_lp² θ (h'(0) of the low-pass); the tracker adds
    // at most K × rate limit.
    let w_lp = TAU * spec.tilt.cutoff_hz;
    let bound = w_lp * w_lp * pitch_target.abs() + spec.tilt.tracking_gain_per_s * limit;
    assert!(
        acc_max < bound,
        "tilt acceleration {acc_max} > {bound} rad/s²"
    );
    // And it returns the cabin to level.
    let last = &sim.trajectory.rows[n - 1];
    assert!(last.pitch_rad.abs() < 1e-4 && last.roll_rad.abs() < 1e-4);
    assert_eq!(sim.tilt_rad[n - 1], [last.roll_rad, last.pitch_rad]);
}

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
    let boat = BoatMotion {
        trajectory: &traj,
        surge_sway_mps2: None,
    };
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
    let _ = PI;
}
