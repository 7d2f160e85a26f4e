//! Kinematics of the 3(RPSP)-PU platform: closed-form inverse kinematics (paper §5),
//! analytic velocities and Jacobians (§6), accelerations (§7), forward kinematics by
//! Newton on the closed form, and the Jacobian's condition number. Forces are
//! `dynamics`'s job; limits are `workspace`'s. Derivations: `src/platform/DERIVATION.md`.

use nalgebra::{Matrix3, Matrix3x6, Matrix6x3, Vector3};
use serde::Serialize;

use super::config::Platform;
use super::reach::{ReachLimit, ReachViolation};
use super::{PlatformError, Result};

/// Forward kinematics stops when every length residual is below this, m. Newton
/// converges quadratically, so the pose error is then at rounding level (~1e-15).
pub const DEFAULT_FK_TOL_M: f64 = 1e-12;
/// Forward kinematics gives up after this many Newton iterations; from a pose within
/// the workspace it needs 3 to 6.
pub const DEFAULT_FK_MAX_ITERATIONS: usize = 50;

/// Relative slack on [`Platform::condition_bound`] before it alone admits a pose: far above
/// the bound's rounding (a few ulps), far below its least excess over the exact number
/// near the limit (5e-5 at κ = 100), so no pose is admitted that the exact test refuses.
const BOUND_SLACK: f64 = 1e-9;

/// A platform pose: the generalised coordinates `q = (h, roll, pitch)`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Pose {
    /// Height of the universal joint P above the base centre O, m (heave is `h - h0`).
    pub h_m: f64,
    /// Roll, rad, positive starboard-down (right-handed about x).
    pub roll_rad: f64,
    /// Pitch, rad, positive bow-down (right-handed about y_B).
    pub pitch_rad: f64,
}

impl Pose {
    /// `q` as a vector `(h, roll, pitch)`.
    pub fn to_vector(&self) -> Vector3<f64> {
        Vector3::new(self.h_m, self.roll_rad, self.pitch_rad)
    }

    /// The pose of a vector `(h, roll, pitch)`.
    pub fn from_vector(q: &Vector3<f64>) -> Self {
        Pose {
            h_m: q[0],
            roll_rad: q[1],
            pitch_rad: q[2],
        }
    }

    /// `R = Ry(pitch) · Rx(roll)`, the orientation of {M} in {B}.
    pub fn rotation(&self) -> Matrix3<f64> {
        let (sr, cr) = self.roll_rad.sin_cos();
        let (sp, cp) = self.pitch_rad.sin_cos();
        Matrix3::new(cp, sp * sr, sp * cr, 0.0, cr, -sr, -sp, cp * sr, cp * cr)
    }

    pub(crate) fn check_finite(&self) -> Result<()> {
        for (what, value) in [
            ("h_m", self.h_m),
            ("roll_rad", self.roll_rad),
            ("pitch_rad", self.pitch_rad),
        ] {
            if !value.is_finite() {
                return Err(PlatformError::NonFinite { what, value });
            }
        }
        Ok(())
    }
}

/// One limb's inverse kinematics, vectors in {B}.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct LegIk {
    /// Actuator length `l_i = |A_i D_i|`, m.
    pub length_m: f64,
    /// Revolute angle `θ_i`, rad (0 with the leg vertical, right-handed about u_i).
    pub theta_rad: f64,
    /// Platform slider position `b_i` (P to D_i along v_i), m.
    pub slider_m: f64,
    /// `u_i · v_i`: it goes to 0 at the singularity.
    pub u_dot_v: f64,
    /// Leg direction `e_i`.
    pub e: Vector3<f64>,
    /// Slider direction `v_i = R [cos λ_i, sin λ_i, 0]`.
    pub v: Vector3<f64>,
    /// Revolute axis `u_i`.
    pub u: Vector3<f64>,
    /// Revolute joint centre `A_i`, m.
    pub revolute_m: Vector3<f64>,
    /// Spherical joint centre `D_i`, m.
    pub spherical_m: Vector3<f64>,
}

/// The inverse kinematics of all three limbs at one pose.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct LegsIk {
    /// The pose.
    pub pose: Pose,
    /// `R` of the pose (not serialised: nalgebra would write it column-major).
    #[serde(skip)]
    pub rotation: Matrix3<f64>,
    /// Limbs 1..3.
    pub legs: [LegIk; 3],
    /// Condition number of the homogenised actuator Jacobian
    /// ([`Platform::condition_number`]).
    pub condition_number: f64,
}

impl LegsIk {
    /// The roll axis `Ry(pitch) x_B`, i.e. the first column of `R`.
    pub(crate) fn roll_axis(&self) -> Vector3<f64> {
        self.rotation.column(0).into_owned()
    }
}

/// Joint rates of one limb.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct LegRates {
    /// `l̇_i`, m/s.
    pub length_mps: f64,
    /// `θ̇_i`, rad/s.
    pub theta_radps: f64,
    /// `ḃ_i`, m/s.
    pub slider_mps: f64,
}

/// Joint accelerations of one limb.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct LegAccelerations {
    /// `l̈_i`, m/s².
    pub length_mps2: f64,
    /// `θ̈_i`, rad/s².
    pub theta_radps2: f64,
    /// `b̈_i`, m/s².
    pub slider_mps2: f64,
}

/// The velocity relations of a pose (paper §6.2): `J l̇ = K w` with the platform twist
/// `w = (v_P, ω)` in {B} (v_P the velocity of P, ω the angular velocity) and `w = G q̇`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Jacobians {
    /// `J = diag(-u_i · v_i)`.
    pub j: Matrix3<f64>,
    /// Row i: `[n_iᵀ, b_i (v_i × n_i)ᵀ]` with `n_i = v_i × (u_i × e_i)`.
    pub k: Matrix3x6<f64>,
    /// `w = G q̇`: columns `(z_B, 0)`, `(0, Ry(pitch) x_B)`, `(0, y_B)`.
    pub g: Matrix6x3<f64>,
    /// `∂l/∂q = J⁻¹ K G`, row i for leg i (units m/m, m/rad).
    pub length: Matrix3<f64>,
    /// `∂θ/∂q`, row i for leg i.
    pub theta: Matrix3<f64>,
    /// `∂b/∂q`, row i for leg i.
    pub slider: Matrix3<f64>,
}

/// Per-leg gradients `∂l_i/∂q`, `∂θ_i/∂q`, `∂b_i/∂q` and the helpers they are built of.
#[derive(Debug, Clone, Copy)]
pub(crate) struct LegGradients {
    pub length: Vector3<f64>,
    pub theta: Vector3<f64>,
    pub slider: Vector3<f64>,
    /// `n_i = v_i × (u_i × e_i)`.
    pub n: Vector3<f64>,
}

/// `Ry(pitch) x_B`: the roll axis in {B}.
pub(crate) fn roll_axis(pitch_rad: f64) -> Vector3<f64> {
    let (sp, cp) = pitch_rad.sin_cos();
    Vector3::new(cp, 0.0, -sp)
}

/// Platform angular velocity in {B}, rad/s: `ω = roll̇ Ry(pitch) x_B + pitcḣ y_B`.
///
/// `q_dot` = `(ḣ, roll̇, pitcḣ)` in (m/s, rad/s, rad/s).
pub fn angular_velocity(pose: &Pose, q_dot: &Vector3<f64>) -> Vector3<f64> {
    omega_of(&roll_axis(pose.pitch_rad), q_dot)
}

/// `ω` from the roll axis `c = Ry(pitch) x_B` (the first column of `R`).
pub(crate) fn omega_of(c: &Vector3<f64>, q_dot: &Vector3<f64>) -> Vector3<f64> {
    c * q_dot[1] + Vector3::y() * q_dot[2]
}

/// `α` from the roll axis `c = (cos p, 0, -sin p)`; `y_B × c = (-sin p, 0, -cos p)`.
pub(crate) fn alpha_of(
    c: &Vector3<f64>,
    q_dot: &Vector3<f64>,
    q_ddot: &Vector3<f64>,
) -> Vector3<f64> {
    let y_cross_c = Vector3::new(c[2], 0.0, -c[0]);
    c * q_ddot[1] + y_cross_c * (q_dot[1] * q_dot[2]) + Vector3::y() * q_ddot[2]
}

/// Platform angular acceleration in {B}, rad/s²:
/// `α = roll̈ c + roll̇ pitcḣ (y_B × c) + pitcḧ y_B` with `c = Ry(pitch) x_B`.
pub fn angular_acceleration(
    pose: &Pose,
    q_dot: &Vector3<f64>,
    q_ddot: &Vector3<f64>,
) -> Vector3<f64> {
    alpha_of(&roll_axis(pose.pitch_rad), q_dot, q_ddot)
}

impl Platform {
    /// The home pose `(h0, 0, 0)`.
    pub fn home_pose(&self) -> Pose {
        Pose {
            h_m: self.h0_m,
            roll_rad: 0.0,
            pitch_rad: 0.0,
        }
    }

    /// The pose of trial data: heave `h - h0` (m), roll and pitch (rad).
    pub fn pose_from_heave(&self, heave_m: f64, roll_rad: f64, pitch_rad: f64) -> Pose {
        Pose {
            h_m: self.h0_m + heave_m,
            roll_rad,
            pitch_rad,
        }
    }

    /// Closed-form inverse kinematics (paper §5), refusing a pose outside the
    /// mechanism's reach ([`super::reach`]).
    ///
    /// For each limb: `v_i = R [cos λ_i, sin λ_i, 0]`, `b_i = a_i/(u_i · v_i)`,
    /// `D_i = h z_B + b_i v_i`, `l_i = |D_i - A_i|`, `e_i = (D_i - A_i)/l_i`,
    /// `θ_i = atan2(e_i · (u_i × z_B), e_i · z_B)`. The solution is unique.
    ///
    /// # Errors
    /// [`PlatformError::NonFinite`] for a NaN/infinite pose; [`PlatformError::Unreachable`]
    /// naming the leg, the quantity and its threshold when P or a spherical joint is not
    /// above the base plane, an actuator is too short, `u_i · v_i` is too small or the
    /// actuator Jacobian is ill-conditioned. Limits are not checked here (see
    /// [`Platform::check_pose`]).
    ///
    /// # Example
    /// ```
    /// use seakeep::platform::{Platform, Pose};
    /// let p = Platform::default_paper();
    /// let ik = p.inverse_kinematics(&p.home_pose()).unwrap();
    /// // Home: the legs are vertical, as long as h0 and b_i = a_i.
    /// assert!((ik.legs[0].length_m - 0.9).abs() < 1e-15);
    /// assert!((ik.legs[1].slider_m - 0.3).abs() < 1e-15);
    /// ```
    pub fn inverse_kinematics(&self, pose: &Pose) -> Result<LegsIk> {
        let mut ik = self.legs_ik(pose)?;
        ik.condition_number = self.condition_number(&ik);
        self.check_conditioning(ik)
    }

    /// [`Platform::inverse_kinematics`] for a caller that needs only whether the pose is
    /// within reach, not its condition number: the conditioning limit is tested first on
    /// [`Platform::condition_bound`] (no SVD), and only a pose whose bound exceeds the
    /// limit gets the exact number. Same `Ok`/`Err` as [`Platform::inverse_kinematics`];
    /// `condition_number` holds the bound when the bound sufficed.
    ///
    /// The leg gradients, which the bound is made of, come with it for the dynamics.
    pub(crate) fn inverse_kinematics_reach(
        &self,
        pose: &Pose,
    ) -> Result<(LegsIk, [LegGradients; 3])> {
        let mut ik = self.legs_ik(pose)?;
        let grads = leg_gradients(&ik);
        let jac = self.homogenised(&grads);
        let bound = bound_of(&jac);
        ik.condition_number = if bound * (1.0 + BOUND_SLACK) <= self.reach.max_condition_number {
            bound
        } else {
            condition_of(&jac)
        };
        Ok((self.check_conditioning(ik)?, grads))
    }

    /// The conditioning limit on a solved pose.
    fn check_conditioning(&self, ik: LegsIk) -> Result<LegsIk> {
        let max = self.reach.max_condition_number;
        if ik.condition_number.is_nan() || ik.condition_number > max {
            return Err(PlatformError::Unreachable {
                pose: ik.pose,
                violation: ReachViolation {
                    limit: ReachLimit::Conditioning,
                    leg: None,
                    value: ik.condition_number,
                    bound: max,
                },
            });
        }
        Ok(ik)
    }

    /// The legs of `pose` and every reach limit but the conditioning (whose
    /// `condition_number` is left infinite).
    fn legs_ik(&self, pose: &Pose) -> Result<LegsIk> {
        pose.check_finite()?;
        let reach = &self.reach;
        let unreachable = |limit, leg, value, bound| PlatformError::Unreachable {
            pose: *pose,
            violation: ReachViolation {
                limit,
                leg,
                value,
                bound,
            },
        };
        // The pose is finite (checked above), so are the values compared below.
        if pose.h_m <= reach.min_clearance_m {
            return Err(unreachable(
                ReachLimit::BelowBase,
                None,
                pose.h_m,
                reach.min_clearance_m,
            ));
        }
        let rotation = pose.rotation();
        let p = Vector3::z() * pose.h_m;
        let mut legs = [LegIk {
            length_m: 0.0,
            theta_rad: 0.0,
            slider_m: 0.0,
            u_dot_v: 0.0,
            e: Vector3::zeros(),
            v: Vector3::zeros(),
            u: Vector3::zeros(),
            revolute_m: Vector3::zeros(),
            spherical_m: Vector3::zeros(),
        }; 3];
        for (i, leg) in legs.iter_mut().enumerate() {
            let u = self.u[i];
            let v = rotation * self.v_m[i];
            let u_dot_v = u.dot(&v);
            if u_dot_v < reach.min_u_dot_v {
                return Err(unreachable(
                    ReachLimit::SliderAngle,
                    Some(i + 1),
                    u_dot_v,
                    reach.min_u_dot_v,
                ));
            }
            let b = self.a_m[i] / u_dot_v;
            let a = u * self.a_m[i];
            let d = p + v * b;
            if d[2] <= reach.min_clearance_m {
                return Err(unreachable(
                    ReachLimit::BelowBase,
                    Some(i + 1),
                    d[2],
                    reach.min_clearance_m,
                ));
            }
            let ad = d - a;
            let length = ad.norm();
            if length < reach.min_leg_length_m {
                return Err(unreachable(
                    ReachLimit::LegLength,
                    Some(i + 1),
                    length,
                    reach.min_leg_length_m,
                ));
            }
            let e = ad / length;
            // u × z_B = (u_y, -u_x, 0).
            let side = Vector3::new(u[1], -u[0], 0.0);
            *leg = LegIk {
                length_m: length,
                theta_rad: e.dot(&side).atan2(e[2]),
                slider_m: b,
                u_dot_v,
                e,
                v,
                u,
                revolute_m: a,
                spherical_m: d,
            };
        }
        Ok(LegsIk {
            pose: *pose,
            rotation,
            legs,
            condition_number: f64::INFINITY,
        })
    }

    /// The velocity Jacobians of the paper (§6.2) at a solved pose.
    ///
    /// Differentiating the loop closure gives
    /// `l̇_i e_i + l_i θ̇_i (u_i × e_i) = ḣ z_B + ḃ_i v_i + b_i ω × v_i`; dotting with
    /// `n_i = v_i × (u_i × e_i)`, with `v_i × e_i` and with `u_i` isolates `l̇_i`, `θ̇_i` and
    /// `ḃ_i`: `-(u_i·v_i) l̇_i = n_i·v_P + b_i (v_i × n_i)·ω`,
    /// `l_i (u_i·v_i) θ̇_i = (v_i × e_i)·(v_P + b_i ω × v_i)`,
    /// `(u_i·v_i) ḃ_i = -b_i u_i·(ω × v_i)`.
    pub fn jacobians(&self, ik: &LegsIk) -> Jacobians {
        let grads = leg_gradients(ik);
        let c = ik.roll_axis();
        let mut j = Matrix3::zeros();
        let mut k = Matrix3x6::zeros();
        for (i, (leg, gr)) in ik.legs.iter().zip(&grads).enumerate() {
            j[(i, i)] = -leg.u_dot_v;
            let moment = leg.v.cross(&gr.n) * leg.slider_m;
            for col in 0..3 {
                k[(i, col)] = gr.n[col];
                k[(i, col + 3)] = moment[col];
            }
        }
        let mut g = Matrix6x3::zeros();
        g[(2, 0)] = 1.0;
        for row in 0..3 {
            g[(row + 3, 1)] = c[row];
        }
        g[(4, 2)] = 1.0;
        Jacobians {
            j,
            k,
            g,
            length: length_rows(&grads),
            theta: Matrix3::from_rows(&grads.map(|gr| gr.theta.transpose())),
            slider: Matrix3::from_rows(&grads.map(|gr| gr.slider.transpose())),
        }
    }

    /// Joint rates `l̇_i, θ̇_i, ḃ_i` from `q̇ = (ḣ, roll̇, pitcḣ)` (m/s, rad/s, rad/s), analytic
    /// (see [`Platform::jacobians`]).
    pub fn leg_rates(&self, ik: &LegsIk, q_dot: &Vector3<f64>) -> [LegRates; 3] {
        leg_gradients(ik).map(|gr| LegRates {
            length_mps: gr.length.dot(q_dot),
            theta_radps: gr.theta.dot(q_dot),
            slider_mps: gr.slider.dot(q_dot),
        })
    }

    /// Joint accelerations `l̈_i, θ̈_i, b̈_i` from `q̇` and `q̈` (paper §7), analytic.
    ///
    /// With `a_D = ḧ z_B + 2 ḃ_i ω × v_i + b_i α × v_i + b_i ω × (ω × v_i)` the second
    /// derivative of the loop closure gives `b̈_i = -u_i·a_D/(u_i·v_i)`,
    /// `l̈_i = l_i θ̇_i² - n_i·a_D/(u_i·v_i)`,
    /// `θ̈_i = ((v_i × e_i)·a_D/(u_i·v_i) - 2 l̇_i θ̇_i)/l_i`.
    pub fn leg_accelerations(
        &self,
        ik: &LegsIk,
        q_dot: &Vector3<f64>,
        q_ddot: &Vector3<f64>,
    ) -> [LegAccelerations; 3] {
        let grads = leg_gradients(ik);
        let omega = omega_of(&ik.roll_axis(), q_dot);
        let alpha = alpha_of(&ik.roll_axis(), q_dot, q_ddot);
        let mut out = [LegAccelerations {
            length_mps2: 0.0,
            theta_radps2: 0.0,
            slider_mps2: 0.0,
        }; 3];
        for ((o, leg), gr) in out.iter_mut().zip(&ik.legs).zip(&grads) {
            let rates = LegRates {
                length_mps: gr.length.dot(q_dot),
                theta_radps: gr.theta.dot(q_dot),
                slider_mps: gr.slider.dot(q_dot),
            };
            *o = leg_acceleration(leg, gr, &rates, q_ddot[0], &omega, &alpha);
        }
        out
    }

    /// Condition number of the homogenised actuator Jacobian
    /// `[∂l/∂h, ∂l/∂roll / L, ∂l/∂pitch / L]` with `L` the mean revolute radius: the ratio
    /// of its largest to smallest singular value, 1 at best, infinite at a singularity.
    /// Dividing the angle columns by `L` makes them lengths, so the number does not depend
    /// on the units chosen (Angeles, *Fundamentals of Robotic Mechanical Systems*, §4.9).
    pub fn condition_number(&self, ik: &LegsIk) -> f64 {
        condition_of(&self.homogenised_jacobian(ik))
    }

    /// An upper bound on [`Platform::condition_number`] from the Frobenius norm and the
    /// determinant of the homogenised Jacobian `J`, without an SVD.
    ///
    /// With singular values `s1 ≥ s2 ≥ s3`, `κ = s1/s3 = s1² s2 / |det J|`, and `s1² s2`
    /// under `s1² + s2² ≤ ‖J‖²_F` is largest at `s1² = 2‖J‖²_F/3`, so
    /// `κ ≤ 2‖J‖³_F / (3√3 |det J|)`. The bound is 2κ for an isotropic `J`, tends to κ
    /// only as `s3 → 0` with `s1 = √2 s2`, and is looser when `s2` is small beside `s1`;
    /// infinite (or NaN) where `det J` is 0 (or not finite).
    ///
    /// ```
    /// use seakeep::platform::Platform;
    /// let p = Platform::default_paper();
    /// let ik = p.inverse_kinematics(&p.pose_from_heave(0.05, 0.2, -0.1)).unwrap();
    /// let (exact, bound) = (p.condition_number(&ik), p.condition_bound(&ik));
    /// assert!(exact <= bound && bound <= 3.0 * exact, "{exact} {bound}");
    /// ```
    pub fn condition_bound(&self, ik: &LegsIk) -> f64 {
        bound_of(&self.homogenised_jacobian(ik))
    }

    pub(crate) fn homogenised_jacobian(&self, ik: &LegsIk) -> Matrix3<f64> {
        self.homogenised(&leg_gradients(ik))
    }

    /// `[∂l/∂h, ∂l/∂roll / L, ∂l/∂pitch / L]` from the leg gradients.
    fn homogenised(&self, grads: &[LegGradients; 3]) -> Matrix3<f64> {
        let length_scale_m = (self.a_m[0] + self.a_m[1] + self.a_m[2]) / 3.0;
        let mut jac = length_rows(grads);
        for row in 0..3 {
            jac[(row, 1)] /= length_scale_m;
            jac[(row, 2)] /= length_scale_m;
        }
        jac
    }

    /// One Newton step of forward kinematics from `pose`: returns the next pose and the
    /// largest length residual `|l_i(pose) - lengths_m[i]|` at `pose`, m.
    ///
    /// # Errors
    /// As [`Platform::inverse_kinematics`] at `pose`; [`PlatformError::ActuatorSingular`]
    /// when `∂l/∂q` cannot be inverted there.
    pub fn forward_kinematics_step(
        &self,
        lengths_m: &[f64; 3],
        pose: &Pose,
    ) -> Result<(Pose, f64)> {
        let ik = self.inverse_kinematics(pose)?;
        let residual = Vector3::from_fn(|i, _| ik.legs[i].length_m - lengths_m[i]);
        let jac = length_rows(&leg_gradients(&ik));
        let step = jac
            .lu()
            .solve(&residual)
            .ok_or_else(|| self.actuator_singular(&ik))?;
        Ok((
            Pose::from_vector(&(pose.to_vector() - step)),
            residual.amax(),
        ))
    }

    /// Forward kinematics: the pose whose actuator lengths are `lengths_m` (m), by Newton
    /// on the closed-form IK from `initial` (the home pose is a good start). Stops when all
    /// residuals are below [`DEFAULT_FK_TOL_M`]; gives up after
    /// [`DEFAULT_FK_MAX_ITERATIONS`]. A step that leaves the assembled region is halved.
    ///
    /// # Errors
    /// [`PlatformError::NoConvergence`]; [`PlatformError::ActuatorSingular`] at a pose
    /// where the actuators lose control; errors of the IK at `initial`. Nothing is
    /// changed on failure (the function is pure).
    ///
    /// # Example
    /// ```
    /// use seakeep::platform::{Platform, Pose};
    /// let p = Platform::default_paper();
    /// let pose = Pose { h_m: 1.0, roll_rad: 0.1, pitch_rad: -0.2 };
    /// let l = p.inverse_kinematics(&pose).unwrap().legs.map(|leg| leg.length_m);
    /// let back = p.forward_kinematics(&l, &p.home_pose()).unwrap();
    /// assert!((back.pitch_rad + 0.2).abs() < 1e-12);
    /// ```
    pub fn forward_kinematics(&self, lengths_m: &[f64; 3], initial: &Pose) -> Result<Pose> {
        for (i, &l) in lengths_m.iter().enumerate() {
            if !l.is_finite() {
                return Err(PlatformError::NonFinite {
                    what: ["length1_m", "length2_m", "length3_m"][i],
                    value: l,
                });
            }
        }
        let mut pose = *initial;
        let mut residual_m = f64::INFINITY;
        for _ in 0..DEFAULT_FK_MAX_ITERATIONS {
            let (mut next, res) = self.forward_kinematics_step(lengths_m, &pose)?;
            residual_m = res;
            if res <= DEFAULT_FK_TOL_M {
                return Ok(pose);
            }
            // Halve a step that lands on a singular or unassembled pose.
            let mut halvings = 0;
            while self.inverse_kinematics(&next).is_err() && halvings < 30 {
                next = Pose::from_vector(&((pose.to_vector() + next.to_vector()) * 0.5));
                halvings += 1;
            }
            pose = next;
        }
        Err(PlatformError::NoConvergence {
            lengths_m: *lengths_m,
            iterations: DEFAULT_FK_MAX_ITERATIONS,
            residual_m,
        })
    }

    pub(crate) fn actuator_singular(&self, ik: &LegsIk) -> PlatformError {
        PlatformError::ActuatorSingular {
            h_m: ik.pose.h_m,
            roll_deg: ik.pose.roll_rad.to_degrees(),
            pitch_deg: ik.pose.pitch_rad.to_degrees(),
            det: self.homogenised_jacobian(ik).determinant(),
        }
    }
}

/// `∂l/∂q`: one row per leg, the gradient of its length by heave, roll and pitch.
fn length_rows(grads: &[LegGradients; 3]) -> Matrix3<f64> {
    Matrix3::from_rows(&grads.map(|gr| gr.length.transpose()))
}

/// The 2-norm condition number `s_max / s_min` of a homogenised Jacobian (infinite when it
/// is singular): [`Platform::condition_number`].
fn condition_of(jac: &Matrix3<f64>) -> f64 {
    let sv = jac.singular_values();
    let (max, min) = (sv.max(), sv.min());
    if min <= 0.0 { f64::INFINITY } else { max / min }
}

/// The SVD-free upper bound of [`Platform::condition_bound`] on `jac`'s condition number.
fn bound_of(jac: &Matrix3<f64>) -> f64 {
    2.0 * jac.norm().powi(3) / (3.0 * 3f64.sqrt() * jac.determinant().abs())
}

/// Gradients of `l_i`, `θ_i`, `b_i` with respect to `q`, from the velocity relations of
/// [`Platform::jacobians`] applied to the three columns `∂(ḣ z_B + b_i ω × v_i)/∂q̇`:
/// `z_B`, `b_i c × v_i`, `b_i y_B × v_i`.
pub(crate) fn leg_gradients(ik: &LegsIk) -> [LegGradients; 3] {
    let c = ik.roll_axis();
    ik.legs.map(|leg| {
        let inv_uv = 1.0 / leg.u_dot_v;
        let n = leg.u * leg.v.dot(&leg.e) - leg.e * leg.u_dot_v;
        let side = leg.v.cross(&leg.e) * (inv_uv / leg.length_m);
        let cols = [
            Vector3::z(),
            c.cross(&leg.v) * leg.slider_m,
            Vector3::y().cross(&leg.v) * leg.slider_m,
        ];
        LegGradients {
            length: Vector3::from_fn(|k, _| -n.dot(&cols[k]) * inv_uv),
            theta: Vector3::from_fn(|k, _| side.dot(&cols[k])),
            slider: Vector3::from_fn(|k, _| -leg.u.dot(&cols[k]) * inv_uv),
            n,
        }
    })
}

/// The acceleration relations of [`Platform::leg_accelerations`] for one leg.
pub(crate) fn leg_acceleration(
    leg: &LegIk,
    gr: &LegGradients,
    rates: &LegRates,
    h_ddot_mps2: f64,
    omega: &Vector3<f64>,
    alpha: &Vector3<f64>,
) -> LegAccelerations {
    let inv_uv = 1.0 / leg.u_dot_v;
    let w_v = omega.cross(&leg.v);
    let a_d = Vector3::z() * h_ddot_mps2
        + w_v * (2.0 * rates.slider_mps)
        + (alpha.cross(&leg.v) + omega.cross(&w_v)) * leg.slider_m;
    let theta_dot = rates.theta_radps;
    LegAccelerations {
        length_mps2: leg.length_m * theta_dot * theta_dot - gr.n.dot(&a_d) * inv_uv,
        theta_radps2: (leg.v.cross(&leg.e).dot(&a_d) * inv_uv - 2.0 * rates.length_mps * theta_dot)
            / leg.length_m,
        slider_mps2: -leg.u.dot(&a_d) * inv_uv,
    }
}
