//! Shared by the washout tests: the shipped spec and platform, trajectories from
//! closed-form motion.

#![allow(dead_code)]

use std::f64::consts::TAU;
use std::path::PathBuf;

use seakeep::platform::{Platform, Trajectory, TrajectoryRow, Vector3};
use seakeep::washout::WashoutSpec;

pub const G: f64 = 9.81;

pub fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

pub fn spec() -> WashoutSpec {
    WashoutSpec::from_path(&root().join("filters/washout-classical.toml")).unwrap()
}

pub fn hsb() -> Platform {
    // The large trial's legs reach 0.29 m, below the default reach's 0.3 m (the paper's
    // lower link): these tests are about the washout, so their reach allows 0.2 m.
    let text = std::fs::read_to_string(root().join("trials/hsb-platform.toml")).unwrap()
        + "\n[reach]\nmin_leg_length_m = 0.2\n";
    Platform::from_toml_str(&text, &root().join("trials/hsb-platform.toml")).unwrap()
}

/// Rows at `fs` over `duration_s`; `f(t)` gives (q, q̇, q̈) as three [heave, roll, pitch].
pub fn rows(fs: f64, duration_s: f64, f: impl Fn(f64) -> [[f64; 3]; 3]) -> Trajectory {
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
pub fn multisine(parts: &[(f64, f64, f64)], t: f64) -> [f64; 3] {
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

pub fn large_trial(fs: f64, duration_s: f64) -> Trajectory {
    // Multisines scaled so that over the run heave peaks at exactly 0.5 m, roll at 25 deg
    // and pitch at 10 deg.
    let heave = [(0.25, 0.2, 0.0), (0.15, 0.35, 1.0), (0.1, 0.6, 2.0)];
    let roll = [(0.6, 0.15, 0.3), (0.4, 0.3, 0.5)];
    let pitch = [(0.6, 0.25, 0.7), (0.4, 0.45, 1.9)];
    let n = (duration_s * fs).round() as usize;
    let peak = |parts: &[(f64, f64, f64)]| {
        (0..n)
            .map(|k| multisine(parts, k as f64 / fs)[0].abs())
            .fold(0.0, f64::max)
    };
    let scaled = |parts: &[(f64, f64, f64)], target: f64| -> Vec<(f64, f64, f64)> {
        let k = target / peak(parts);
        parts.iter().map(|&(a, f, ph)| (k * a, f, ph)).collect()
    };
    let heave = scaled(&heave, 0.5);
    let roll = scaled(&roll, 25f64.to_radians());
    let pitch = scaled(&pitch, 10f64.to_radians());
    multisine_rows(fs, duration_s, &heave, &roll, &pitch)
}

pub fn small_trial(fs: f64, duration_s: f64) -> Trajectory {
    let heave = [(0.03, 0.4, 0.0), (0.02, 0.7, 1.0)];
    let roll = [(2f64.to_radians(), 0.3, 0.5)];
    let pitch = [(1.5f64.to_radians(), 0.35, 1.2)];
    multisine_rows(fs, duration_s, &heave, &roll, &pitch)
}

/// The trajectory of heave, roll and pitch multisines (`(amplitude, Hz, phase)` each).
fn multisine_rows(
    fs: f64,
    duration_s: f64,
    heave: &[(f64, f64, f64)],
    roll: &[(f64, f64, f64)],
    pitch: &[(f64, f64, f64)],
) -> Trajectory {
    rows(fs, duration_s, |t| {
        let (h, r, p) = (multisine(heave, t), multisine(roll, t), multisine(pitch, t));
        [[h[0], r[0], p[0]], [h[1], r[1], p[1]], [h[2], r[2], p[2]]]
    })
}
