//! The cues a rider feels at the head: specific force `f = Rᵀ (a + g z)` and angular rate
//! `Rᵀ ω`, in the cabin's (boat's) body axes, for the boat and for the simulator. How
//! they compare is [`super::fidelity`]'s job.
//!
//! - **Boat**: the trajectory is the motion of the trial's reference point, taken to be
//!   the rider's head. Its acceleration is `R (a_x, a_y, 0) + ḧ z` (surge and sway in body
//!   axes, zero when not given), so `f = (a_x, a_y, 0) + (ḧ + g) Rᵀ z`.
//! - **Simulator**: the head sits at `r` (the spec's `head_position_m`, in {M}) from the
//!   universal joint P, so `a = ḧ z + α × R r + ω × (ω × R r)` and the rotation about P
//!   adds the lever-arm terms a real cabin gives its rider.
//!
//! `R = Ry(pitch) Rx(roll)` and `ω`, `α` are those of `src/platform/DERIVATION.md`.

use serde::Serialize;

use super::BoatMotion;
use crate::platform::{Pose, TrajectoryRow, Vector3, angular_acceleration, angular_velocity};

/// Cue channels, in the order of [`Cues::channel`].
pub const CHANNELS: [&str; 5] = [
    "specific_force_x_mps2",
    "specific_force_y_mps2",
    "specific_force_z_mps2",
    "angular_rate_x_radps",
    "angular_rate_y_radps",
];

/// Cue time series at the head, body axes.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Cues {
    /// Specific force, m/s².
    pub specific_force_mps2: Vec<[f64; 3]>,
    /// Angular rate, rad/s.
    pub angular_rate_radps: Vec<[f64; 3]>,
}

impl Cues {
    /// Channel `c` of [`CHANNELS`] as a series.
    pub fn channel(&self, c: usize) -> Vec<f64> {
        match c {
            0..=2 => self.specific_force_mps2.iter().map(|f| f[c]).collect(),
            _ => self.angular_rate_radps.iter().map(|w| w[c - 3]).collect(),
        }
    }
}

fn pose(row: &TrajectoryRow) -> Pose {
    // Only the rotation is used here: the height does not change a cue.
    Pose {
        h_m: 0.0,
        roll_rad: row.roll_rad,
        pitch_rad: row.pitch_rad,
    }
}

/// The boat's cues at its reference point (the rider's head).
pub fn boat_cues(boat: &BoatMotion<'_>, g_mps2: f64) -> Cues {
    let rows = &boat.trajectory.rows;
    let mut out = Cues {
        specific_force_mps2: Vec::with_capacity(rows.len()),
        angular_rate_radps: Vec::with_capacity(rows.len()),
    };
    for (i, r) in rows.iter().enumerate() {
        let p = pose(r);
        let rt = p.rotation().transpose();
        let [ax, ay] = boat.surge_sway_mps2.map_or([0.0; 2], |xy| xy[i]);
        let f = Vector3::new(ax, ay, 0.0) + rt * Vector3::z() * (r.q_ddot[0] + g_mps2);
        let w = rt * angular_velocity(&p, &r.q_dot);
        out.specific_force_mps2.push(f.into());
        out.angular_rate_radps.push(w.into());
    }
    out
}

/// The simulator's cues at the head, `head_m` in {M} from P.
pub fn sim_cues(rows: &[TrajectoryRow], head_m: &[f64; 3], g_mps2: f64) -> Cues {
    let head = Vector3::from(*head_m);
    let mut out = Cues {
        specific_force_mps2: Vec::with_capacity(rows.len()),
        angular_rate_radps: Vec::with_capacity(rows.len()),
    };
    for r in rows {
        let p = pose(r);
        let rot = p.rotation();
        let rh = rot * head;
        let w = angular_velocity(&p, &r.q_dot);
        let alpha = angular_acceleration(&p, &r.q_dot, &r.q_ddot);
        let a = Vector3::z() * r.q_ddot[0] + alpha.cross(&rh) + w.cross(&w.cross(&rh));
        let f = rot.transpose() * (a + Vector3::z() * g_mps2);
        out.specific_force_mps2.push(f.into());
        out.angular_rate_radps.push((rot.transpose() * w).into());
    }
    out
}

/// The surge/sway acceleration `(a_x, a_y)` that [`BoatMotion`] takes, from an
/// accelerometer's body-axis specific force `(f_x, f_y)` at the reference point: the
/// gravity and heave share `(ḧ + g) Rᵀ z` is removed, i.e.
/// `a_x = f_x + (ḧ + g) sin(pitch)`, `a_y = f_y - (ḧ + g) sin(roll) cos(pitch)`.
pub fn surge_sway_from_specific_force(
    rows: &[TrajectoryRow],
    specific_force_xy_mps2: &[[f64; 2]],
    g_mps2: f64,
) -> Vec<[f64; 2]> {
    rows.iter()
        .zip(specific_force_xy_mps2)
        .map(|(r, f)| {
            let s = r.q_ddot[0] + g_mps2;
            [
                f[0] + s * r.pitch_rad.sin(),
                f[1] - s * r.roll_rad.sin() * r.pitch_rad.cos(),
            ]
        })
        .collect()
}
