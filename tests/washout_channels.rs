//! Washout channels against their analytic responses, and tilt coordination within its
//! rate limit; fidelity metrics on a cue of known error.

use crate::washout_support;

use std::f64::consts::TAU;

use seakeep::washout::{BoatMotion, Washout, WashoutSpec, sim_cues};
use washout_support::{G, rows, spec};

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
    assert_eq!((spec.heave.order, spec.heave.family.name()), (3, "butter"));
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
fn fidelity_of_a_scaled_cue_is_its_scale() {
    use seakeep::washout::Cues;
    use seakeep::washout::fidelity::fidelity;
    let fs = 100.0;
    // 60 s and one sample: the 20 Hz vibration ends on a zero crossing, so the odd
    // extension of the zero-phase filter adds no edge transient.
    let n = 6001;
    let wave = |k: usize, f: f64, ph: f64| (TAU * f * k as f64 / fs + ph).sin();
    let boat = Cues {
        specific_force_mps2: (0..n)
            .map(|k| {
                [
                    wave(k, 0.3, 0.0),
                    0.5 * wave(k, 0.7, 1.0),
                    9.81 + wave(k, 0.5, 2.0),
                ]
            })
            .collect(),
        angular_rate_radps: (0..n)
            .map(|k| [0.1 * wave(k, 0.2, 0.3), 0.05 * wave(k, 0.4, 0.1), 0.0])
            .collect(),
    };
    let k = 0.6;
    // Scaled, plus a 20 Hz vibration outside the 0.1-5 Hz band, and a different DC.
    let sim = Cues {
        specific_force_mps2: boat
            .specific_force_mps2
            .iter()
            .enumerate()
            .map(|(i, f)| {
                [
                    k * f[0] + 0.3 * wave(i, 20.0, 0.0),
                    k * f[1],
                    k * f[2] + 1.0,
                ]
            })
            .collect(),
        angular_rate_radps: boat
            .angular_rate_radps
            .iter()
            .map(|w| [k * w[0], k * w[1], 0.0])
            .collect(),
    };
    let fid = fidelity(&boat, &sim, [0.1, 5.0], fs).unwrap();
    for c in &fid.channels {
        assert!((c.correlation.unwrap() - 1.0).abs() < 1e-4, "{c:?}");
        assert!(
            (c.rms_error - (1.0 - k) * c.rms_boat).abs() < 1e-3 * c.rms_boat,
            "{c:?}"
        );
        assert!(
            (c.rms_sim - k * c.rms_boat).abs() < 1e-3 * c.rms_boat,
            "{c:?}"
        );
    }
    // In-band RMS of a unit sine is 1/√2 (away from the ends, where filtfilt is exact).
    assert!((fid.channels[0].rms_boat - 0.5f64.sqrt()).abs() < 2e-2);
    assert!((fid.score - k).abs() < 1e-3, "{}", fid.score);
}

#[test]
fn channels_equal_scipy_highpass_then_trapezoid_integration() {
    let path = washout_support::root().join("tests/golden/washout_channels.json");
    let doc: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
    let fs = doc["fs_hz"].as_f64().unwrap();
    let series = |v: &serde_json::Value| -> Vec<f64> {
        v.as_array()
            .unwrap()
            .iter()
            .map(|x| x.as_f64().unwrap())
            .collect()
    };
    let input = series(&doc["input"]);
    let mut checked = 0;
    for case in doc["cases"].as_array().unwrap() {
        let name = case["name"].as_str().unwrap();
        let mut spec = spec();
        spec.heave.limit_mps2 = 1e9;
        let family = case["family"].as_str().unwrap().parse().unwrap();
        let order = case["order"].as_u64().unwrap() as usize;
        let cutoff_hz = case["cutoff_hz"].as_f64().unwrap();
        let ripple_db = case["ripple_db"].as_f64();
        let heave = case["integrations"].as_u64() == Some(2);
        if heave {
            (spec.heave.family, spec.heave.order) = (family, order);
            (spec.heave.cutoff_hz, spec.heave.ripple_db) = (cutoff_hz, ripple_db);
        } else {
            (spec.rotation.family, spec.rotation.order) = (family, order);
            (spec.rotation.cutoff_hz, spec.rotation.ripple_db) = (cutoff_hz, ripple_db);
        }
        let traj = rows(fs, input.len() as f64 / fs, |t| {
            let x = input[(t * fs).round() as usize];
            if heave {
                [[0.0; 3], [0.0; 3], [x, 0.0, 0.0]]
            } else {
                [[0.0; 3], [0.0, x, 0.0], [0.0; 3]]
            }
        });
        let boat = BoatMotion {
            trajectory: &traj,
            surge_sway_mps2: None,
        };
        let sim = Washout::new(&spec, fs, G).unwrap().run(&boat).unwrap();
        let r = &sim.trajectory.rows;
        let ours: Vec<(&str, Vec<f64>)> = if heave {
            vec![
                ("highpass", r.iter().map(|r| r.q_ddot[0]).collect()),
                ("once", r.iter().map(|r| r.q_dot[0]).collect()),
                ("twice", r.iter().map(|r| r.heave_m).collect()),
            ]
        } else {
            vec![
                ("highpass", r.iter().map(|r| r.q_dot[1]).collect()),
                ("once", r.iter().map(|r| r.roll_rad).collect()),
            ]
        };
        for (key, got) in ours {
            let want = series(&case[key]);
            let scale = want.iter().map(|x| x.abs()).fold(0.0, f64::max);
            let worst = got
                .iter()
                .zip(&want)
                .map(|(a, b)| (a - b).abs())
                .fold(0.0, f64::max);
            assert!(worst <= 1e-10 * scale, "{name} {key}: {worst:e} of {scale}");
            checked += 1;
        }
    }
    assert_eq!(checked, 10);
}
