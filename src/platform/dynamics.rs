//! Inverse dynamics of the 3(RPSP)-PU platform by the principle of virtual work (paper
//! §8): every body of the spec's table, gravity and an optional external wrench, reduced
//! to a 3×3 linear system for the actuator forces. Kinematics is `kinematics`'s job;
//! judging forces against limits is `workspace`'s. Derivation: `src/platform/DERIVATION.md`.

use nalgebra::Vector3;
use serde::Serialize;

use super::config::Platform;
use super::kinematics::{
    LegGradients, LegIk, LegRates, LegsIk, Pose, alpha_of, leg_acceleration, leg_gradients,
    omega_of,
};
use super::{PlatformError, Result};

/// Smallest `|det ∂l/∂q|` (homogenised, see [`Platform::condition_number`]) at which the
/// force system is still solved; below it the forces would be dominated by rounding.
const MIN_ACTUATOR_DET: f64 = 1e-12;

/// The motion of the platform at one instant: `q`, `q̇`, `q̈`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct State {
    /// `q = (h, roll, pitch)`.
    pub pose: Pose,
    /// `q̇ = (ḣ, roll̇, pitcḣ)`, (m/s, rad/s, rad/s): time derivatives of h and the Euler angles.
    pub q_dot: Vector3<f64>,
    /// `q̈`, (m/s², rad/s², rad/s²).
    pub q_ddot: Vector3<f64>,
}

impl State {
    /// The platform held still at `pose`.
    pub fn at_rest(pose: Pose) -> Self {
        State {
            pose,
            q_dot: Vector3::zeros(),
            q_ddot: Vector3::zeros(),
        }
    }
}

/// An external wrench on the platform, applied at its mass centre, components in {B}.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
pub struct Wrench {
    /// Force, N.
    pub force_n: Vector3<f64>,
    /// Moment about the platform's mass centre, N m.
    pub moment_nm: Vector3<f64>,
}

/// One actuator's needs at one instant.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct LegDynamics {
    /// `l_i`, m.
    pub length_m: f64,
    /// `l̇_i`, m/s.
    pub velocity_mps: f64,
    /// `l̈_i`, m/s².
    pub accel_mps2: f64,
    /// `F_i`, N, positive pushing the rod out of the cylinder.
    pub force_n: f64,
    /// `F_i l̇_i`, W, positive when the actuator delivers power.
    pub power_w: f64,
    /// Revolute angle `θ_i`, rad.
    pub theta_rad: f64,
    /// Platform slider position `b_i`, m.
    pub slider_m: f64,
}

/// The inverse dynamics at one instant.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Dynamics {
    /// Legs 1..3.
    pub legs: [LegDynamics; 3],
    /// Generalised force `Q = (∂l/∂q)ᵀ F` that the actuators supply, (N, N m, N m).
    pub generalised_force: Vector3<f64>,
}

impl Platform {
    /// Actuator forces for a motion, by the principle of virtual work.
    ///
    /// `Σ_i F_i δl_i = Σ_bodies [m (a_c + g z_B)·δr_c + (I α + ω × I ω)·δφ] - f_e·δr_p - n_e·δφ_p`
    /// for every virtual displacement `δq`; with `δl = (∂l/∂q) δq`, `δr_c = (∂r_c/∂q) δq`,
    /// `δφ = (∂φ/∂q) δq` this is `(∂l/∂q)ᵀ F = Q`, solved for `F`.
    ///
    /// # Arguments
    /// `state`: `q, q̇, q̈`; `wrench`: external force/moment on the platform at its mass
    /// centre, in {B} (`None`: no external load).
    ///
    /// # Returns
    /// Per leg `l, l̇, l̈, F, F l̇` (and `θ`, `b`).
    ///
    /// # Errors
    /// Those of [`Platform::inverse_kinematics`]; [`PlatformError::NonFinite`] for a NaN
    /// rate or wrench; [`PlatformError::ActuatorSingular`] when `∂l/∂q` is singular.
    ///
    /// # References
    /// Paper §8 (eqs. 39-80); Tsai, *Robot Analysis* (1999), §9.7.
    ///
    /// # Example
    /// ```
    /// use seakeep::platform::{Platform, State, Vector3};
    /// let p = Platform::default_paper();
    /// // Accelerating up at 1 m/s² from home: each force grows by m_total·1/3.
    /// let mut s = State::at_rest(p.home_pose());
    /// s.q_ddot = Vector3::new(1.0, 0.0, 0.0);
    /// let f = p.inverse_dynamics(&s, None).unwrap().legs[0].force_n;
    /// assert!((f - 10.81 * (1176.0 + 29.0 + 3.0 * 11.0) / 3.0).abs() < 1e-9);
    /// ```
    pub fn inverse_dynamics(&self, state: &State, wrench: Option<&Wrench>) -> Result<Dynamics> {
        let ik = self.inverse_kinematics(&state.pose)?;
        self.inverse_dynamics_at(&ik, &state.q_dot, &state.q_ddot, wrench)
    }

    /// [`Platform::inverse_dynamics`] at a pose already solved by
    /// [`Platform::inverse_kinematics`] (saves the IK when the caller needs it too).
    ///
    /// # Errors
    /// As [`Platform::inverse_dynamics`], IK errors excepted.
    pub fn inverse_dynamics_at(
        &self,
        ik: &LegsIk,
        q_dot: &Vector3<f64>,
        q_ddot: &Vector3<f64>,
        wrench: Option<&Wrench>,
    ) -> Result<Dynamics> {
        self.dynamics_with(ik, &leg_gradients(ik), q_dot, q_ddot, wrench)
    }

    /// [`Platform::inverse_dynamics_at`] with the leg gradients of `ik` already formed
    /// (by [`Platform::inverse_kinematics_reach`]).
    pub(crate) fn dynamics_with(
        &self,
        ik: &LegsIk,
        grads: &[LegGradients; 3],
        q_dot: &Vector3<f64>,
        q_ddot: &Vector3<f64>,
        wrench: Option<&Wrench>,
    ) -> Result<Dynamics> {
        check_finite(q_dot, q_ddot, wrench)?;
        let roll_axis = ik.roll_axis();
        let omega = omega_of(&roll_axis, q_dot);
        let alpha = alpha_of(&roll_axis, q_dot, q_ddot);
        let gz = Vector3::z() * self.g_mps2;
        let zero = Wrench::default();
        let wrench = wrench.unwrap_or(&zero);

        // Platform: δr = δh z + δφ × R c_p, δφ = δroll c + δpitch y_B.
        let rc = ik.rotation * self.c_p_m;
        let a_p = Vector3::z() * q_ddot[0] + alpha.cross(&rc) + omega.cross(&omega.cross(&rc));
        let f_p = (a_p + gz) * self.platform_kg - wrench.force_n;
        let i_rot = ik.rotation * self.i_rot_m * ik.rotation.transpose();
        let tau = i_rot * alpha + omega.cross(&(i_rot * omega)) - wrench.moment_nm;
        let mut q_force = Vector3::new(
            f_p[2] + self.central_kg * (q_ddot[0] + self.g_mps2),
            roll_axis.cross(&rc).dot(&f_p) + roll_axis.dot(&tau),
            Vector3::y().cross(&rc).dot(&f_p) + tau[1],
        );

        let mut legs = [LegDynamics {
            length_m: 0.0,
            velocity_mps: 0.0,
            accel_mps2: 0.0,
            force_n: 0.0,
            power_w: 0.0,
            theta_rad: 0.0,
            slider_m: 0.0,
        }; 3];
        for ((out, leg), gr) in legs.iter_mut().zip(&ik.legs).zip(grads) {
            let rates = LegRates {
                length_mps: gr.length.dot(q_dot),
                theta_radps: gr.theta.dot(q_dot),
                slider_mps: gr.slider.dot(q_dot),
            };
            let acc = leg_acceleration(leg, gr, &rates, q_ddot[0], &omega, &alpha);
            let (s_length, s_theta) =
                self.leg_generalised_loads(leg, &rates, acc.theta_radps2, acc.length_mps2);
            q_force += gr.length * s_length + gr.theta * s_theta;
            *out = LegDynamics {
                length_m: leg.length_m,
                velocity_mps: rates.length_mps,
                accel_mps2: acc.length_mps2,
                force_n: 0.0,
                power_w: 0.0,
                theta_rad: leg.theta_rad,
                slider_m: leg.slider_m,
            };
        }

        // (∂l/∂q)ᵀ F = Q: the columns of the transpose are the gradients ∂l_i/∂q.
        let jac_t = nalgebra::Matrix3::from_columns(&grads.map(|gr| gr.length));
        let length_scale_m = (self.a_m[0] + self.a_m[1] + self.a_m[2]) / 3.0;
        if (jac_t.determinant() / (length_scale_m * length_scale_m)).abs() < MIN_ACTUATOR_DET {
            return Err(self.actuator_singular(ik));
        }
        let forces = jac_t
            .try_inverse()
            .ok_or_else(|| self.actuator_singular(ik))?
            * q_force;
        for (i, out) in legs.iter_mut().enumerate() {
            out.force_n = forces[i];
            out.power_w = forces[i] * out.velocity_mps;
        }
        Ok(Dynamics {
            legs,
            generalised_force: q_force,
        })
    }

    /// The loads of one limb's lower link, upper link and slider, projected on its joint
    /// coordinates: `(s_l, s_θ)` with `Q += s_l ∂l/∂q + s_θ ∂θ/∂q`.
    ///
    /// In {K_i} with `w = u × e`: the lower link's centre `A + r1 e` moves by
    /// `r1 w δθ`; the upper link's `A + (l - r2) e` by `e δl + (l - r2) w δθ`; the slider's
    /// `D = A + l e` by `e δl + l w δθ`. Both links turn by `u δθ`, about a principal axis, so
    /// their inertia moment is `I_xx θ̈ u` and the gyroscopic term vanishes. The slider turns
    /// with the platform (its inertia is in [`Platform`]'s rotating inertia).
    fn leg_generalised_loads(
        &self,
        leg: &LegIk,
        rates: &LegRates,
        theta_ddot: f64,
        length_ddot: f64,
    ) -> (f64, f64) {
        let (e, w, l) = (leg.e, leg.u.cross(&leg.e), leg.length_m);
        let gz = Vector3::z() * self.g_mps2;
        let th_dot = rates.theta_radps;
        // Rotation of e about u: tangential θ̈ w, centripetal -θ̇² e.
        let swing = w * theta_ddot - e * (th_dot * th_dot);
        let coriolis = w * (2.0 * rates.length_mps * th_dot);
        let f_lower = (swing * self.r1_m + gz) * self.lower_kg;
        let f_upper = (e * length_ddot + coriolis + swing * (l - self.r2_m) + gz) * self.upper_kg;
        let f_slider = (e * length_ddot + coriolis + swing * l + gz) * self.slider_kg;
        let s_length = e.dot(&(f_upper + f_slider));
        let s_theta = self.r1_m * w.dot(&f_lower)
            + (l - self.r2_m) * w.dot(&f_upper)
            + l * w.dot(&f_slider)
            + self.i_links_axis_kgm2 * theta_ddot;
        (s_length, s_theta)
    }
}

fn check_finite(
    q_dot: &Vector3<f64>,
    q_ddot: &Vector3<f64>,
    wrench: Option<&Wrench>,
) -> Result<()> {
    const NAMES: [&str; 12] = [
        "h_dot_mps",
        "roll_dot_radps",
        "pitch_dot_radps",
        "h_ddot_mps2",
        "roll_ddot_radps2",
        "pitch_ddot_radps2",
        "wrench.force_n.x",
        "wrench.force_n.y",
        "wrench.force_n.z",
        "wrench.moment_nm.x",
        "wrench.moment_nm.y",
        "wrench.moment_nm.z",
    ];
    let w = wrench.copied().unwrap_or_default();
    let all_finite = |v: &Vector3<f64>| v.iter().all(|x| x.is_finite());
    // The common case in one pass; the names only when something is not finite.
    if [q_dot, q_ddot, &w.force_n, &w.moment_nm]
        .into_iter()
        .all(all_finite)
    {
        return Ok(());
    }
    let values = q_dot
        .iter()
        .chain(q_ddot.iter())
        .chain(w.force_n.iter())
        .chain(w.moment_nm.iter());
    for (what, &value) in NAMES.iter().zip(values) {
        if !value.is_finite() {
            return Err(PlatformError::NonFinite { what, value });
        }
    }
    Ok(())
}
