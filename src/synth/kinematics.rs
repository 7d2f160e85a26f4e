//! Rigid-body kinematics of the boat: the motion of the centre of gravity (CG) on a time
//! grid, the body rates of its Euler angles, and the position, velocity, acceleration and
//! specific force of any point on board (Fossen 2011 §2.2). How the motion arises is
//! [`super::boat`]'s; what sensors make of it is [`super::sensors`]'.
//!
//! ```
//! use seakeep::synth::kinematics::rotation_zyx;
//! // pitch is bow-down positive in FLU: +10° takes the bow (x) below the horizon
//! let r = rotation_zyx(0.0, 10f64.to_radians(), 0.0);
//! assert!(r[2][0] < 0.0);
//! ```

use nalgebra::{Matrix3, Vector3};

use super::slam::Slam;
use crate::ingest::units::STANDARD_GRAVITY_MPS2;

/// Motion of the CG on a uniform time grid: each degree of freedom as
/// [position, rate, acceleration].
#[derive(Debug, Clone)]
pub struct Motion {
    /// Sample rate, Hz.
    pub fs_hz: f64,
    /// Boat speed, m/s (constant course).
    pub speed_m_s: f64,
    /// Yaw ψ (ENU, from east anticlockwise), rad: the constant course.
    pub yaw_rad: f64,
    /// Encountered wave elevation at the CG, m.
    pub wave_m: Vec<f64>,
    /// Heave of the CG: m, m/s, m/s².
    pub heave: [Vec<f64>; 3],
    /// Roll φ: rad, rad/s, rad/s² (Euler-angle derivatives).
    pub roll: [Vec<f64>; 3],
    /// Pitch θ: rad, rad/s, rad/s².
    pub pitch: [Vec<f64>; 3],
    /// The impacts, in time order.
    pub slams: Vec<Slam>,
}

/// Position, velocity and acceleration of a point, world frame (ENU, z up), relative
/// to where the point would be on a boat at rest in calm water moving at constant speed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PointState {
    /// Displacement, m.
    pub pos_m: [f64; 3],
    /// Velocity, m/s (without the forward speed).
    pub vel_m_s: [f64; 3],
    /// Acceleration, m/s².
    pub acc_m_s2: [f64; 3],
}

impl Motion {
    /// Number of samples.
    pub fn len(&self) -> usize {
        self.wave_m.len()
    }

    /// True when there are no samples.
    pub fn is_empty(&self) -> bool {
        self.wave_m.is_empty()
    }

    /// Body angular velocity ω_b and acceleration α_b at sample `k`, rad/s and rad/s²,
    /// from the Z-Y-X Euler angles with constant yaw (Fossen 2011, eq. 2.40):
    /// `p = φ̇, q = θ̇ cos φ, r = -θ̇ sin φ`, and their time derivatives.
    pub fn body_rates(&self, k: usize) -> ([f64; 3], [f64; 3]) {
        let (phi, dphi, ddphi) = (self.roll[0][k], self.roll[1][k], self.roll[2][k]);
        let (dth, ddth) = (self.pitch[1][k], self.pitch[2][k]);
        let (s, c) = phi.sin_cos();
        let w = [dphi, dth * c, -dth * s];
        let a = [ddphi, ddth * c - dth * dphi * s, -ddth * s - dth * dphi * c];
        (w, a)
    }

    /// Rotation body → world `R = Rz(ψ) Ry(θ) Rx(φ)` at sample `k`.
    pub fn rotation(&self, k: usize) -> [[f64; 3]; 3] {
        rotation_zyx(self.roll[0][k], self.pitch[0][k], self.yaw_rad)
    }

    /// Kinematics of the point `r_cg_point_m` (body FLU, m, from the CG) at sample `k`:
    /// `p = p_cg + R r`, `v = v_cg + R (ω × r)`, `a = a_cg + R (α × r + ω × (ω × r))`
    /// (Fossen 2011 §2.2; the CG only heaves), less the static offset `r`.
    pub fn point(&self, k: usize, r_cg_point_m: [f64; 3]) -> PointState {
        let rot = matrix(&self.rotation(k));
        let (w, al) = self.body_rates(k);
        let (w, al, r) = (
            Vector3::from(w),
            Vector3::from(al),
            Vector3::from(r_cg_point_m),
        );
        let rr = rot * r;
        let v_rel = rot * w.cross(&r);
        let a_rel = rot * (al.cross(&r) + w.cross(&w.cross(&r)));
        let r_static = matrix(&rotation_zyx(0.0, 0.0, self.yaw_rad)) * r;
        PointState {
            pos_m: [
                rr[0] - r_static[0],
                rr[1] - r_static[1],
                self.heave[0][k] + rr[2] - r_static[2],
            ],
            vel_m_s: [v_rel[0], v_rel[1], self.heave[1][k] + v_rel[2]],
            acc_m_s2: [a_rel[0], a_rel[1], self.heave[2][k] + a_rel[2]],
        }
    }

    /// Specific force at the point `r_cg_point_m` (body FLU, m, from the CG) at sample
    /// `k`, body FLU, m/s²: `f = Rᵀ (a + g e_z)`; at rest it is `[0, 0, +g]`.
    pub fn specific_force(&self, k: usize, r_cg_point_m: [f64; 3]) -> [f64; 3] {
        let rot = matrix(&self.rotation(k));
        let a = self.point(k, r_cg_point_m).acc_m_s2;
        (rot.transpose() * Vector3::new(a[0], a[1], a[2] + STANDARD_GRAVITY_MPS2)).into()
    }
}

/// `R = Rz(ψ) Ry(θ) Rx(φ)` (body FLU → world ENU), rad.
pub fn rotation_zyx(roll_rad: f64, pitch_rad: f64, yaw_rad: f64) -> [[f64; 3]; 3] {
    let (sf, cf) = roll_rad.sin_cos();
    let (st, ct) = pitch_rad.sin_cos();
    let (sp, cp) = yaw_rad.sin_cos();
    [
        [cp * ct, cp * st * sf - sp * cf, cp * st * cf + sp * sf],
        [sp * ct, sp * st * sf + cp * cf, sp * st * cf - cp * sf],
        [-st, ct * sf, ct * cf],
    ]
}

/// The nalgebra matrix of rows `m`.
pub(crate) fn matrix(m: &[[f64; 3]; 3]) -> Matrix3<f64> {
    Matrix3::from_fn(|i, j| m[i][j])
}
