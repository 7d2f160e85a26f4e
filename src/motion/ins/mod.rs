//! Aided inertial navigation: an error-state (multiplicative) extended Kalman
//! filter for position, velocity, attitude and IMU biases, plus a
//! Rauch–Tung–Striebel fixed-interval smoother (run in its modified
//! Bryson–Frazier form).
//!
//! # What this module owns
//!
//! * [`AidedIns`]: the forward filter, one call of [`AidedIns::update`] per IMU
//!   sample with optional [`Aiding`] (position, velocity, heading, gravity
//!   reference; VRU pseudo-measurements via [`Aiding::vru`]).
//! * [`Smoother`]: wraps an [`AidedIns`], stores what the backward pass needs
//!   (in preallocated `Vec`s) and runs the backward sweep in [`Smoother::smooth`].
//! * Frame helpers ([`frames`]) between NED/FRD and ENU/FLU (seakeep's world
//!   ENU z-up, body FLU x-forward y-port z-up).
//! * [`CovarianceStep`]: the covariance carried every sample (smsfusion's) or only
//!   between updates (`span`: the transitions of a span multiplied, its noise by the
//!   trapezoid rule).
//!
//! It depends on `nalgebra`, `serde` and `std` only.
//!
//! # Model (identical to `smsfusion` 1.9.1 `AidedINS`, `VRU`, `FixedIntervalSmoother`)
//!
//! The filter is a re-implementation (not a copy) of the Python package
//! `smsfusion` (MIT). Against its outputs on 60 s golden runs the forward
//! filter agrees to ~1e-13 (states, relative to range) and ~1e-14 (diagonal
//! of P); the smoother to ~2e-12 (states) / ~1e-10 (P diagonal, smsfusion's
//! own rounding sensitivity) when aided, and in VRU mode to ~7e-9 (states) /
//! ~1.6e-6 (P diagonal), which is smsfusion's own rounding sensitivity there
//! (its `P⁻` has condition numbers up to ~1e11).
//!
//! **Frames.** The navigation frame `n` is a local, fixed, inertial-like frame,
//! either NED (gravity `g_n = [0, 0, +g]`) or ENU (`g_n = [0, 0, -g]`), see
//! [`NavFrame`]; no earth rate, no transport rate, constant gravity (default
//! standard gravity 9.80665 m/s²). The body frame `m` is the IMU measurement
//! frame (FRD is the natural partner of NED, FLU of ENU, but the filter only
//! cares about the direction of gravity). The attitude is the unit quaternion
//! `q = [w, x, y, z]` rotating body vectors into the navigation frame
//! (`v_n = R(q) v_m`); Euler angles are ZYX (roll about x, pitch about y, yaw
//! about z), as in Fossen 2021.
//!
//! **Nominal state** (16): position `p` \[m\], velocity `v` \[m/s\], quaternion
//! `q`, accelerometer bias `b_a` \[m/s²\], gyro bias `b_g` \[rad/s\].
//!
//! **Strapdown** (first-order/forward-Euler form of the local-navigation-frame
//! equations of Groves 2013 ch. 5, earth rate, transport rate and Coriolis
//! neglected): with `f = f_imu - b_a`, `w = w_imu - b_g`,
//! `p += dt v`, `v += dt (R f + g_n)`, `q += dt ½ q ⊗ [0, w]`, then normalise.
//!
//! **Error state** `δx` (`N = 15`): `[δp, δv, δa, δb_a, δb_g]`; with the
//! accelerometer bias not estimated (`N = 12`, smsfusion's `ignore_bias_acc`
//! and the VRU): `[δp, δv, δa, δb_g]`. `δa` is the "2 × Gibbs vector"
//! attitude error: the true attitude is `q ⊗ δq`, `δq = [2, δa] / √(4 + |δa|²)`
//! (local, i.e. body-frame, right-multiplied error: Solà 2017 §5–6; Markley
//! 2003).
//!
//! **Continuous error dynamics** `δẋ = F δx + G w` (Groves 2013 ch. 14,
//! Fossen 2021 ch. 14), `S(·)` the cross-product matrix:
//!
//! ```text
//! δṗ   = δv
//! δv̇   = -R S(f) δa - R δb_a - R w_a
//! δȧ   = -S(w) δa - δb_g - w_g
//! δḃ_a = -β_a δb_a + w_ba          β = 1 / τ_cb
//! δḃ_g = -β_g δb_g + w_bg
//! ```
//!
//! with white-noise PSDs `W = diag(N_a² I, N_g² I, 2 B_a² β_a I, 2 B_g² β_g I)`
//! (`N` velocity/angle random walk density, `B` bias stability, `τ_cb` bias
//! correlation time: first-order Gauss–Markov bias, Groves 2013 ch. 14). Beyond
//! smsfusion, a rate random walk `K` adds `K²` to the bias PSDs, and
//! [`BiasModel::RandomWalk`] sets `β = 0` in `F` (a turn-on bias that does not decay);
//! the defaults (`K = 0`, Gauss–Markov) are smsfusion's model.
//!
//! **Discretisation** (first order): `Φ = I + dt F`, `Q = dt G W Gᵀ`, i.e.
//! `Q` block-diagonal with `dt N_a² R Rᵀ` (δv), `dt N_g² I` (δa),
//! `dt (2 B² β + K²) I` (biases).
//! `F` and `G` are evaluated at the *a-priori* nominal state of the sample
//! (before the measurement reset), with bias-compensated IMU values.
//!
//! **Step k** ([`AidedIns::update`]): (0) on a cold start, roll and pitch are
//! set from the first accelerometer sample (yaw from the heading aiding if
//! given, else kept); (1) sequential scalar measurement updates on
//! `δx = 0, P = P⁻` in the order position, velocity, gravity reference,
//! heading, each `K = P hᵀ / (h P hᵀ + r)`, `δx += K (δz - h δx)`, Joseph form
//! `P = (I - K h) P (I - K h)ᵀ + r K Kᵀ`; (2) reset: the error is injected into
//! the nominal state (`p += δp`, `v += δv`, `q = normalise(q ⊗ δq)`,
//! `b += δb`) and `δx` set to zero (its pre-reset value is kept for the
//! smoother); (3) the a-posteriori state and `P` are the outputs of sample
//! `k`; (4) the nominal state is propagated with the strapdown equations and
//! `P⁻ = Φ P Φᵀ + Q`.
//!
//! **Measurements** (innovation `δz`, row(s) `h`):
//!
//! * position of the aiding antenna at lever arm `l` (body frame):
//!   `δz = z - p - R l`, `h = [I, 0, -R S(l), 0…]`;
//! * velocity of the IMU (smsfusion's): `δz = z - v`, `h = [0, I, 0…]`; of a point
//!   moving at `u = ω × l` (body frame) relative to it ([`Aiding::vel_lever_rate`], a
//!   GNSS antenna): `δz = z - v - R u`, `h = [0, I, -R S(u), 0…]`;
//! * gravity reference (accelerometer as inclinometer): with
//!   `u_n = g_n / |g_n|`, `δz = -f/|f| - Rᵀ u_n`, `h = [0, 0, S(Rᵀ u_n), 0…]`;
//! * heading: `δz = wrap(ψ_meas - ψ(q))`, `h = [0, 0, ∂ψ/∂a, 0…]` with
//!   smsfusion's row (Fossen 2021 eq. 14.251–14.254), which is only an
//!   approximation of the true derivative (see [`HeadingJacobian`]; the exact
//!   row is selectable);
//! * VRU ([`Aiding::vru`]): zero position (variance 1e6 m²) and zero velocity
//!   (variance 1e2 m²/s²) pseudo-measurements every sample.
//!
//! Components of a vector aiding whose value or variance is not finite are
//! skipped (e.g. height-only or vertical-velocity-only aiding); with all three
//! present this is exactly smsfusion's update.
//!
//! **Smoother** (Rauch, Tung & Striebel 1965; Brown & Hwang 2012 pp. 208–212),
//! backward for `k = n-2 … 0`: `A = P_k Φ_kᵀ (P⁻_{k+1})⁻¹`,
//! `Δ = A δx^s_{k+1}`, `δx^s_k = δx_k + Δ`,
//! `P^s_k = P_k + A (P^s_{k+1} - P⁻_{k+1}) Aᵀ`, and the smoothed nominal state
//! is the forward a-posteriori state reset with `Δ` (same reset as above).
//!
//! It is computed in the modified Bryson–Frazier form (Bierman 1973, 1977
//! ch. X), which gives the same `Δ` and `P^s` for the same `Φ`, `h`, `k`, `r`
//! without inverting `P⁻`: with adjoints `λ̂_k`, `Λ̂_k` of the a-posteriori
//! estimate of step `k` (zero at `k = n-1`),
//!
//! ```text
//! λ̃_k = λ̂_k, Λ̃_k = Λ̂_k, then for each scalar update of step k, last first:
//!     λ̃ ← (I - k hᵀ)ᵀ λ̃ - h ν/s          Λ̃ ← (I - k hᵀ)ᵀ Λ̃ (I - k hᵀ) + h hᵀ/s
//! λ̂_{k-1} = Φ_{k-1}ᵀ λ̃_k                 Λ̂_{k-1} = Φ_{k-1}ᵀ Λ̃_k Φ_{k-1}
//! Δ_k = -P_k λ̂_k                          P^s_k = P_k - P_k Λ̂_k P_k
//! ```
//!
//! (`ν`, `s = hᵀ P h + r` the innovation and its variance.) Equal to RTS because
//! `δx^s_k + ... = -P⁻ λ̃` and `(P⁻)⁻¹ (P⁻ - P^s) (P⁻)⁻¹ = Λ̃` at every step.
//! Only the diagonal of `P^s` is formed, the only part the smoother returns
//! ([`Trajectory::p_diag`]); `Λ̂` is kept exactly symmetric (see
//! [`Smoother::smooth`]).
//!
//! # Why hand-written, and what is exact
//!
//! The per-sample work is a handful of `N × N` products whose structure is
//! fixed: `Φ` is identity plus five 3 × 3 blocks ([`Transition`] keeps its 29
//! free numbers), each measurement row `h` has one to four non-zero entries,
//! and the smoother needs `P Λ P` only on its diagonal. Written out as column
//! loops over static sizes (no allocation per sample, vectorised over rows;
//! AVX2 and AVX-512 builds of the filter step and of the sweep are chosen at
//! run time, without FMA, so every build gives bit-identical results) this is
//! ~20× less than dense `Φ P Φᵀ` and an `N × N` solve and product per step.
//! Per step the smoother stores the a-posteriori state, the diagonal of `P`,
//! the linearisation point (the a-priori quaternion and the IMU values, 10 numbers)
//! from which the backward pass rebuilds `Φ` bit-identically, per scalar update `h`'s
//! non-zero entries, `k`, `ν/s`, `1/s`, and the upper
//! triangle of `P` (120 numbers for `N = 15`) only at steps with an update and
//! at least every 16th: in between `P_{k+1} = Φ_k P_k Φ_kᵀ + Q_k`, which the
//! sweep recomputes (at 10 Hz aiding of a 100 Hz IMU that stores a tenth of
//! the `P`s and halves the store, now 0.5 instead of 1.4 kB a sample; measured on
//! the bench, the recomputation costs the sweep about what the smaller store
//! saves the forward pass, so the total is unchanged and the memory halved). The filter's sums are evaluated in a different order than
//! smsfusion's (numpy) ones: the agreement above is the result, not bit-equality.
//!
//! **Between updates** ([`CovarianceStep::BetweenUpdates`], the toolkit's default
//! through `motion::InsOptions`): with 10 Hz aiding of a 100 Hz IMU nine samples in ten
//! have no update, and their `P` is only ever used to reach the next one. The filter then
//! multiplies the spans' transitions (four 3 × 3 products a sample, exact) and forms `P`
//! once per span (`span`: `Φ_b (P + ½ Q_Σ) Φ_bᵀ + ½ Q_Σ`, the noise by the trapezoid
//! rule, third-order in the span's length); the smoother stores `P` once per span and
//! steps `Λ` once per span, forms the smoothed state at every sample exactly for that
//! model (`P_{k+1} λ_{k+1} = Φ_k P_k λ_k + Q λ_{k+1}`, vectors only) and the smoothed
//! covariance's diagonal at the spans' ends, linear in between. Measured: without
//! process noise the two steps agree to 1e-15 (the product is exact); with it, on the
//! built-in 300-s RTK campaigns, heave within 1.2 µm, roll and pitch within 5e-7 rad and
//! the median smoothed 1σ within 0.1 % (MEMS) and 2 % (MRU-class, whose 1σ is 1e-4 rad
//! and moves more within a span) of every-sample's; the unit tests bound a synthetic
//! run's. A doubted sample and an update at every sample (VRU) make spans of one
//! sample, which are the per-sample step bit for bit. The golden vectors check the
//! every-sample step, smsfusion's.
//!
//! # References
//!
//! * P. D. Groves, *Principles of GNSS, Inertial, and Multisensor Integrated
//!   Navigation Systems*, 2nd ed., Artech House, 2013.
//! * J. Solà, *Quaternion kinematics for the error-state Kalman filter*,
//!   arXiv:1711.02508, 2017.
//! * F. L. Markley, "Attitude error representations for Kalman filtering",
//!   J. Guidance, Control, and Dynamics 26(2), 2003.
//! * T. I. Fossen, *Handbook of Marine Craft Hydrodynamics and Motion
//!   Control*, 2nd ed., Wiley, 2021, ch. 14.
//! * H. E. Rauch, F. Tung, C. T. Striebel, "Maximum likelihood estimates of
//!   linear dynamic systems", AIAA Journal 3(8), 1965.
//! * G. J. Bierman, "Fixed interval smoothing with discrete measurements",
//!   Int. J. Control 18(1), 1973; *Factorization Methods for Discrete
//!   Sequential Estimation*, Academic Press, 1977.
//! * R. G. Brown, P. Y. C. Hwang, *Random Signals and Applied Kalman
//!   Filtering*, 4th ed., Wiley, 2012.
//! * smsfusion (SMS Motion), <https://pypi.org/project/smsfusion/>, v1.9.1.

use nalgebra::{Matrix3, Quaternion, SMatrix, SVector, Vector3};
use serde::{Deserialize, Serialize};

/// 3-vector of `f64`.
pub type Vec3 = Vector3<f64>;

use crate::ingest::units::STANDARD_GRAVITY_MPS2;

mod span;
use span::Span;

/// Error-state dimension with accelerometer bias estimated.
pub const N_FULL: usize = 15;
/// Error-state dimension without accelerometer bias (VRU, smsfusion's `ignore_bias_acc`).
pub const N_NO_ACC_BIAS: usize = 12;

/// Aided INS estimating the accelerometer bias (15 error states).
pub type AidedIns15 = AidedIns<15>;
/// Aided INS / VRU with the accelerometer bias held fixed (12 error states).
pub type AidedIns12 = AidedIns<12>;

/// Navigation (world) frame convention.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, Default)]
pub enum NavFrame {
    /// North-East-Down: gravity along +z. Pair with an FRD body frame.
    #[default]
    Ned,
    /// East-North-Up: gravity along −z. Pair with an FLU body frame (seakeep).
    Enu,
}

impl NavFrame {
    /// Gravity vector in this frame \[m/s²\] for gravity magnitude `g`.
    pub fn gravity(self, g: f64) -> Vec3 {
        match self {
            NavFrame::Ned => Vec3::new(0.0, 0.0, g),
            NavFrame::Enu => Vec3::new(0.0, 0.0, -g),
        }
    }
}

/// Which measurement row is used for heading aiding.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, Default)]
pub enum HeadingJacobian {
    /// smsfusion 1.9.1's row (Fossen 2021 eq. 14.254 written with the
    /// quaternion). It is *not* the exact derivative of the yaw angle w.r.t.
    /// this filter's attitude error: e.g. at pure yaw ψ it is `cos²(ψ/2)`
    /// instead of 1, and near roll = 180° it has the wrong sign. It makes the
    /// filter depend on the choice of navigation frame (NED vs ENU).
    #[default]
    Smsfusion,
    /// Exact first-order derivative `∂ψ/∂δa = [0, sin φ, cos φ] / cos θ`
    /// (third row of the Euler-rate matrix `T(Θ)`, Fossen 2021 eq. 2.41).
    Exact,
}

/// Noise terms of one inertial sensor triad, as on a data sheet.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct SensorNoise {
    /// White-noise density `N` (velocity / angle random walk):
    /// accelerometer (m/s²)/√Hz, gyro (rad/s)/√Hz.
    pub white_noise_density: f64,
    /// Bias (in-run) stability `B`: m/s² or rad/s; the steady-state standard
    /// deviation of the first-order Gauss–Markov bias.
    pub bias_stability: f64,
    /// Bias correlation time `τ_cb` \[s\].
    pub bias_corr_time: f64,
    /// Bias (rate) random walk `K`: (m/s²)/√s or (rad/s)/√s, the bias drifting with
    /// standard deviation `K √t` (IEEE Std 952-1997's rate random walk); 0 for none,
    /// as in smsfusion.
    #[serde(default)]
    pub bias_random_walk: f64,
}

impl SensorNoise {
    /// smsfusion's default accelerometer (SMS Motion gen. 2).
    pub const MOTION2_ACC: SensorNoise = SensorNoise {
        white_noise_density: 0.0007,
        bias_stability: 0.0005,
        bias_corr_time: 50.0,
        bias_random_walk: 0.0,
    };
    /// smsfusion's default gyro (SMS Motion gen. 2).
    pub const MOTION2_GYRO: SensorNoise = SensorNoise {
        white_noise_density: 0.00005,
        bias_stability: 0.00005,
        bias_corr_time: 50.0,
        bias_random_walk: 0.0,
    };

    /// Inverse correlation time `β = 1/τ_cb` \[1/s\].
    fn beta(&self) -> f64 {
        1.0 / self.bias_corr_time
    }

    /// Driving-noise PSD of the bias, `2 B² β + K²`: the Gauss–Markov's and the random
    /// walk's.
    fn bias_psd(&self) -> f64 {
        2.0 * self.bias_stability * self.bias_stability * self.beta()
            + self.bias_random_walk * self.bias_random_walk
    }
}

/// How the bias errors evolve between samples (both models driven by the PSD
/// `2 B² β + K²` of [`SensorNoise`]).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum BiasModel {
    /// smsfusion's first-order Gauss–Markov bias, `δḃ = -β δb + w`: whatever `P0` held,
    /// the bias error decays to its stationary σ `B` within a few correlation times.
    #[default]
    GaussMarkov,
    /// A random constant that drifts, `δḃ = w`: the turn-on bias keeps the uncertainty
    /// `P0` gave it until the aiding observes it, and the in-run instability and rate
    /// random walk add to it as a random walk (the Gauss–Markov's drift over times
    /// short against `τ_cb`, more over longer ones: conservative). A data sheet's
    /// turn-on bias is such a constant; modelled as a Gauss–Markov with its in-run `τ`
    /// the filter forgets it within minutes and reports a level it cannot know (see
    /// `motion::aided`).
    RandomWalk,
}

/// How often the error covariance is carried forward.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum CovarianceStep {
    /// smsfusion's: every IMU sample, `P⁻ = Φ P Φᵀ + Q`.
    #[default]
    EverySample,
    /// Only where it is used: at a sample with a measurement update, after a doubted
    /// sample, and at least every 16th sample. In between the transitions are
    /// multiplied (exact) and the span's process noise is taken by the trapezoid rule
    /// (see `span`): the same filter to third order in the span's length, at a fraction
    /// of the cost when the aiding is slower than the IMU (10 Hz GNSS at 100 Hz: one
    /// covariance step in ten). The smoother forms the smoothed state at every sample
    /// exactly for this model; the smoothed covariance it forms at the span's ends and
    /// interpolates linearly in between, and the forward filter's `P` (and
    /// [`Trajectory::p_diag`] of [`Smoother::forward`]) holds between updates.
    BetweenUpdates,
}

/// Filter configuration.
#[derive(Clone, Debug, PartialEq)]
pub struct InsParams {
    /// IMU sampling rate \[Hz\]; `dt = 1/fs`.
    pub fs: f64,
    /// Accelerometer noise terms.
    pub acc: SensorNoise,
    /// Gyro noise terms.
    pub gyro: SensorNoise,
    /// Gravity magnitude \[m/s²\].
    pub gravity: f64,
    /// Navigation frame (NED or ENU).
    pub nav_frame: NavFrame,
    /// Position of the position-aiding point (GNSS antenna) relative to the IMU,
    /// in the body frame \[m\].
    pub lever_arm: Vec3,
    /// Vertical alignment (roll/pitch from gravity) at the first sample; the IMU
    /// should be quasi-static then.
    pub cold_start: bool,
    /// Heading-aiding measurement row (default: as smsfusion).
    pub heading_jacobian: HeadingJacobian,
    /// Bias dynamics (default: as smsfusion).
    pub bias_model: BiasModel,
    /// How often the covariance is carried forward (default: as smsfusion).
    pub covariance_step: CovarianceStep,
    /// Initial error covariance in the *full* 15-state order
    /// `[δp, δv, δa, δb_a, δb_g]`; for `N = 12` the δb_a rows/columns are dropped.
    pub p0: SMatrix<f64, 15, 15>,
}

impl InsParams {
    /// Defaults of smsfusion (`fs` given): SMS Motion gen. 2 noise, standard
    /// gravity, NED, no lever arm, cold start, `P0 = 1e-6 I`.
    pub fn new(fs: f64) -> Self {
        Self {
            fs,
            acc: SensorNoise::MOTION2_ACC,
            gyro: SensorNoise::MOTION2_GYRO,
            gravity: STANDARD_GRAVITY_MPS2,
            nav_frame: NavFrame::Ned,
            lever_arm: Vec3::zeros(),
            cold_start: true,
            heading_jacobian: HeadingJacobian::Smsfusion,
            bias_model: BiasModel::GaussMarkov,
            covariance_step: CovarianceStep::EverySample,
            p0: SMatrix::<f64, 15, 15>::identity() * 1e-6,
        }
    }

    /// Set a diagonal `P0` from standard deviations of position \[m\], velocity
    /// \[m/s\], attitude \[rad\], accelerometer bias \[m/s²\] and gyro bias \[rad/s\].
    pub fn with_p0_std(mut self, pos: f64, vel: f64, att: f64, b_acc: f64, b_gyro: f64) -> Self {
        let s = [pos, vel, att, b_acc, b_gyro];
        self.p0 = SMatrix::<f64, 15, 15>::zeros();
        for i in 0..15 {
            self.p0[(i, i)] = s[i / 3] * s[i / 3];
        }
        self
    }
}

/// One IMU sample in the body frame.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct ImuSample {
    /// Specific force \[m/s²\] (at rest: `-g` projected, i.e. +g "up").
    pub f: Vec3,
    /// Angular rate \[rad/s\].
    pub w: Vec3,
}

/// Nominal (total) state.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct NominalState {
    /// Position in the navigation frame \[m\] (of the IMU).
    pub pos: Vec3,
    /// Velocity in the navigation frame \[m/s\].
    pub vel: Vec3,
    /// Unit quaternion body → navigation, `Quaternion::new(w, x, y, z)`.
    pub q: Quaternion<f64>,
    /// Accelerometer bias \[m/s²\], body frame.
    pub bias_acc: Vec3,
    /// Gyro bias \[rad/s\], body frame.
    pub bias_gyro: Vec3,
}

impl Default for NominalState {
    fn default() -> Self {
        Self {
            pos: Vec3::zeros(),
            vel: Vec3::zeros(),
            q: Quaternion::identity(),
            bias_acc: Vec3::zeros(),
            bias_gyro: Vec3::zeros(),
        }
    }
}

impl NominalState {
    /// From smsfusion's 16-vector `[p, v, q_wxyz, b_a, b_g]` (quaternion normalised).
    pub fn from_array(x: &[f64; 16]) -> Self {
        Self {
            pos: Vec3::new(x[0], x[1], x[2]),
            vel: Vec3::new(x[3], x[4], x[5]),
            q: normalize_q(Quaternion::new(x[6], x[7], x[8], x[9])),
            bias_acc: Vec3::new(x[10], x[11], x[12]),
            bias_gyro: Vec3::new(x[13], x[14], x[15]),
        }
    }

    /// To smsfusion's 16-vector `[p, v, q_wxyz, b_a, b_g]`.
    pub fn to_array(&self) -> [f64; 16] {
        let (p, v, q, ba, bg) = (self.pos, self.vel, self.q, self.bias_acc, self.bias_gyro);
        [
            p.x, p.y, p.z, v.x, v.y, v.z, q.w, q.i, q.j, q.k, ba.x, ba.y, ba.z, bg.x, bg.y, bg.z,
        ]
    }

    /// Rotation matrix body → navigation.
    pub fn rot(&self) -> Matrix3<f64> {
        rot_from_q(&self.q)
    }

    /// ZYX Euler angles `[roll, pitch, yaw]` \[rad\] of body relative to navigation frame.
    pub fn euler(&self) -> Vec3 {
        euler_from_q(&self.q)
    }
}

/// A 3-vector aiding measurement with per-component variance.
///
/// A component whose value or variance is not finite (NaN/∞) is skipped.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct VecAiding {
    /// Measured value (navigation frame): m or m/s.
    pub value: Vec3,
    /// Measurement-noise variance per component: m² or (m/s)².
    pub var: Vec3,
}

/// A scalar aiding measurement.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ScalarAiding {
    /// Measured value.
    pub value: f64,
    /// Measurement-noise variance.
    pub var: f64,
}

/// Aiding measurements available at one IMU sample (all optional).
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct Aiding {
    /// Position of the aiding point (antenna at the lever arm) \[m\], nav frame.
    pub pos: Option<VecAiding>,
    /// Velocity \[m/s\], nav frame: of the IMU, or with [`Self::vel_lever_rate`] of a
    /// point on the body moving relative to it.
    pub vel: Option<VecAiding>,
    /// `ω × l` \[m/s\], body frame: the velocity of the point `vel` measures (a GNSS
    /// antenna at lever arm `l`) relative to the IMU's, so that `vel = v + R (ω × l)`;
    /// its attitude share `-R S(ω × l)` enters the velocity rows. `None` (smsfusion's
    /// velocity aiding): `vel` is the IMU's.
    pub vel_lever_rate: Option<Vec3>,
    /// Heading (yaw of the body w.r.t. the navigation frame, right-hand about
    /// its z axis) \[rad\], variance \[rad²\].
    pub heading: Option<ScalarAiding>,
    /// Gravity-reference pseudo-measurement: variance (dimensionless, unit
    /// vector) of the accelerometer direction as a measure of "down".
    pub gravity_ref_var: Option<Vec3>,
}

impl Aiding {
    /// Whether any measurement is given (a vector aiding counts even if none of its
    /// components is finite).
    pub fn has_updates(&self) -> bool {
        self.pos.is_some()
            || self.vel.is_some()
            || self.heading.is_some()
            || self.gravity_ref_var.is_some()
    }

    /// smsfusion `VRU` default pseudo-aiding: zero position (σ = 1000 m) and zero
    /// velocity (σ = 10 m/s).
    pub fn vru() -> Self {
        Self::vru_with(Vec3::repeat(1e6), Vec3::repeat(1e2))
    }

    /// VRU pseudo-aiding with given position \[m²\] and velocity \[(m/s)²\] variances.
    pub fn vru_with(pos_var: Vec3, vel_var: Vec3) -> Self {
        Self {
            pos: Some(VecAiding {
                value: Vec3::zeros(),
                var: pos_var,
            }),
            vel: Some(VecAiding {
                value: Vec3::zeros(),
                var: vel_var,
            }),
            heading: None,
            gravity_ref_var: None,
            vel_lever_rate: None,
        }
    }

    /// Vertical-only position aiding: navigation-frame `z` \[m\] (down for NED,
    /// up for ENU) with variance \[m²\]; x and y are not aided.
    pub fn with_z(mut self, z: f64, var: f64) -> Self {
        self.pos = Some(VecAiding {
            value: Vec3::new(f64::NAN, f64::NAN, z),
            var: Vec3::new(f64::NAN, f64::NAN, var),
        });
        self
    }

    /// Vertical-only velocity aiding \[m/s\] with variance \[(m/s)²\].
    pub fn with_vz(mut self, vz: f64, var: f64) -> Self {
        self.vel = Some(VecAiding {
            value: Vec3::new(f64::NAN, f64::NAN, vz),
            var: Vec3::new(f64::NAN, f64::NAN, var),
        });
        self
    }
}

/// Error returned for an unsupported error-state size.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct UnsupportedStateSize(pub usize);

impl std::fmt::Display for UnsupportedStateSize {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "error-state size {} unsupported (use 12 or 15)", self.0)
    }
}

impl std::error::Error for UnsupportedStateSize {}

/// Error-state aided INS (multiplicative EKF) with `N` = 15 (accelerometer bias
/// estimated) or 12 (accelerometer bias fixed at its initial value) error states.
///
/// See the module documentation for the model.
#[derive(Clone, Debug)]
pub struct AidedIns<const N: usize> {
    dt: f64,
    g_n: Vec3,
    nav_frame: NavFrame,
    lever_arm: Vec3,
    cold: bool,
    heading_jacobian: HeadingJacobian,
    // PSDs of W
    psd_acc: f64,
    psd_gyro: f64,
    psd_bacc: f64,
    psd_bgyro: f64,
    beta_acc: f64,
    beta_gyro: f64,
    /// Nominal state being propagated (a priori before `update`).
    ins: NominalState,
    /// A-posteriori nominal state of the last update.
    x: NominalState,
    /// A-priori covariance for the next update.
    p_prior: SMatrix<f64, N, N>,
    /// A-posteriori covariance of the last update.
    p: SMatrix<f64, N, N>,
    /// Error-state estimate of the last update before the reset.
    dx: SVector<f64, N>,
    /// Transition from the last sample to the next.
    phi: Transition,
    /// Where `phi` was evaluated.
    lin: Linearization,
    /// The a-priori attitude `lin.r` is of.
    lin_q: Quaternion<f64>,
    /// The scalar measurement updates of the last step, in order (`nis.1` of them).
    meas: [ScalarMeas<N>; MAX_SCALAR_UPDATES],
    /// Normalised innovation squared of the last update, and its dimension.
    nis: (f64, usize),
    /// Variances of the next sample's unknown IMU error, accelerometer (m/s²)² and gyro
    /// (rad/s)² per body axis ([`AidedIns::doubt_next_sample`]), added to the next
    /// propagation's `Q` and then cleared.
    doubt: Option<(Vec3, Vec3)>,
    /// Whether `p_prior` is `Φ P Φᵀ + Q` exactly (no doubt added), so that the smoother
    /// can rebuild it from the last `P`.
    p_prior_plain: bool,
    /// Whether the last update started from a plain `p_prior`.
    step_prior_plain: bool,
    /// How often `P` is carried forward.
    covariance_step: CovarianceStep,
    /// [`CovarianceStep::BetweenUpdates`]: the transition since the last formed `P`
    /// (`p`, the span's start), empty when `p_prior` is formed.
    span: Span,
    /// Whether the last step formed its `P` (always with [`CovarianceStep::EverySample`]).
    fresh: bool,
    /// Whether the next step is to form its `P` whatever its aiding (a smoother's buffer
    /// starts there).
    span_break: bool,
}

/// Where `Φ` was evaluated: attitude (body → nav) and bias-compensated IMU
/// values of the a-priori state.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Linearization {
    r: Matrix3<f64>,
    f: Vec3,
    w: Vec3,
}

/// A [`Linearization`] as the smoother stores it: the a-priori attitude as its
/// quaternion (10 numbers, from which [`Self::expand`] rebuilds the rotation, and so
/// `Φ`, bit-identically).
#[derive(Clone, Copy, Debug, PartialEq)]
struct StoredLin {
    q: Quaternion<f64>,
    f: Vec3,
    w: Vec3,
}

impl StoredLin {
    #[inline(always)]
    fn expand(&self) -> Linearization {
        Linearization {
            r: rot_from_q(&self.q),
            f: self.f,
            w: self.w,
        }
    }
}

/// Longest run of steps without a stored `P` in the smoother.
const CHECKPOINT_EVERY: usize = 16;

/// Most scalar updates in one step: position 3, velocity 3, gravity 3, heading 1.
const MAX_SCALAR_UPDATES: usize = 10;

/// Column of the gyro-bias error block.
const fn bg_idx(n: usize) -> usize {
    n - 3
}

impl<const N: usize> AidedIns<N> {
    /// Whether this variant estimates the accelerometer bias.
    pub const ESTIMATES_ACC_BIAS: bool = N == N_FULL;

    /// New filter from parameters and an initial (a-priori) nominal state.
    pub fn new(params: &InsParams, x0: NominalState) -> Result<Self, UnsupportedStateSize> {
        if N != N_FULL && N != N_NO_ACC_BIAS {
            return Err(UnsupportedStateSize(N));
        }
        let mut p0 = SMatrix::<f64, N, N>::zeros();
        let map = |i: usize| if N == N_FULL || i < 9 { i } else { i + 3 };
        for r in 0..N {
            for c in 0..N {
                p0[(r, c)] = params.p0[(map(r), map(c))];
            }
        }
        let mut ins = x0;
        ins.q = normalize_q(ins.q);
        let decay = |n: &SensorNoise| match params.bias_model {
            BiasModel::GaussMarkov => n.beta(),
            BiasModel::RandomWalk => 0.0,
        };
        Ok(Self {
            dt: 1.0 / params.fs,
            g_n: params.nav_frame.gravity(params.gravity),
            nav_frame: params.nav_frame,
            lever_arm: params.lever_arm,
            cold: params.cold_start,
            heading_jacobian: params.heading_jacobian,
            psd_acc: params.acc.white_noise_density.powi(2),
            psd_gyro: params.gyro.white_noise_density.powi(2),
            psd_bacc: params.acc.bias_psd(),
            psd_bgyro: params.gyro.bias_psd(),
            beta_acc: decay(&params.acc),
            beta_gyro: decay(&params.gyro),
            ins,
            x: ins,
            p_prior: p0,
            p: p0,
            dx: SVector::zeros(),
            phi: Transition::identity(),
            lin: Linearization {
                r: Matrix3::identity(),
                f: Vec3::zeros(),
                w: Vec3::zeros(),
            },
            lin_q: Quaternion::identity(),
            meas: [ScalarMeas::zero(); MAX_SCALAR_UPDATES],
            nis: (0.0, 0),
            doubt: None,
            p_prior_plain: true,
            step_prior_plain: true,
            covariance_step: params.covariance_step,
            span: Span::new(),
            fresh: true,
            span_break: false,
        })
    }

    /// A-posteriori nominal state of the last [`update`](Self::update).
    pub fn state(&self) -> &NominalState {
        &self.x
    }

    /// A-priori nominal state for the next sample.
    pub fn state_prior(&self) -> &NominalState {
        &self.ins
    }

    /// A-posteriori error covariance of the last update.
    pub fn p(&self) -> &SMatrix<f64, N, N> {
        &self.p
    }

    /// A-priori error covariance for the next update.
    pub fn p_prior(&self) -> &SMatrix<f64, N, N> {
        &self.p_prior
    }

    /// Error-state estimate of the last update (before it was reset into the
    /// nominal state).
    pub fn dx(&self) -> &SVector<f64, N> {
        &self.dx
    }

    /// State transition matrix `Φ` from the last sample to the next (built
    /// from the free entries the filter keeps).
    pub fn phi(&self) -> SMatrix<f64, N, N> {
        self.phi.dense()
    }

    /// Sum of normalised innovations squared `δz²/(h P hᵀ + r)` of the
    /// sequential scalar updates of the last step, and their number.
    pub fn nis(&self) -> (f64, usize) {
        self.nis
    }

    /// Declares the IMU sample of the next [`update`](Self::update) doubtful (a clipped
    /// or a missing, interpolated sample): its specific force and rate carry an unknown
    /// error of variance `accel_var` ((m/s²)², body axes) and `gyro_var` ((rad/s)²),
    /// white over the sample, so that the propagation from it adds
    /// `dt² R diag(accel_var) Rᵀ` to the velocity block of `Q` and `dt² diag(gyro_var)`
    /// to the attitude block. The aiding then corrects what the sample got wrong instead
    /// of the filter trading it into the attitude and the biases. Not a part of
    /// smsfusion's filter: without a call the filter is exactly its.
    pub fn doubt_next_sample(&mut self, accel_var: Vec3, gyro_var: Vec3) {
        self.doubt = Some((accel_var, gyro_var));
    }

    /// `Φ` at a linearisation point.
    #[inline]
    fn transition(&self, lin: &Linearization) -> Transition {
        Transition::new(
            self.dt,
            &lin.r,
            &lin.f,
            &lin.w,
            self.beta_acc,
            self.beta_gyro,
        )
    }

    /// Process one IMU sample with the aiding available at that sample:
    /// measurement update + reset (outputs: [`state`](Self::state),
    /// [`p`](Self::p)), then time propagation to the next sample.
    pub fn update(&mut self, imu: &ImuSample, aid: &Aiding) {
        #[cfg(target_arch = "x86_64")]
        {
            use std::arch::is_x86_feature_detected as has;
            if has!("avx512f") {
                // SAFETY: the CPU has AVX-512F, the only feature `update_avx512` enables.
                return unsafe { self.update_avx512(imu, aid) };
            }
            if has!("avx2") {
                // SAFETY: the CPU has AVX2, the only feature `update_avx2` enables.
                return unsafe { self.update_avx2(imu, aid) };
            }
        }
        self.update_impl(imu, aid)
    }

    /// [`Self::update`] compiled for AVX-512 (see `update_avx2`).
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx512f")]
    unsafe fn update_avx512(&mut self, imu: &ImuSample, aid: &Aiding) {
        self.update_impl(imu, aid)
    }

    /// [`Self::update`] compiled for AVX2 (bit-identical results, see
    /// [`Smoother::smooth`]).
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    unsafe fn update_avx2(&mut self, imu: &ImuSample, aid: &Aiding) {
        self.update_impl(imu, aid)
    }

    #[inline(always)]
    fn update_impl(&mut self, imu: &ImuSample, aid: &Aiding) {
        let mut f_ins = imu.f - self.ins.bias_acc;
        let w_ins = imu.w - self.ins.bias_gyro;

        if self.cold {
            let (roll, pitch) = roll_pitch_from_acc(&f_ins, self.nav_frame);
            let yaw = match aid.heading {
                Some(h) => h.value,
                None => heading_from_q(&self.ins.q),
            };
            self.ins.q = q_from_euler(&Vec3::new(roll, pitch, yaw));
            self.cold = false;
        }

        let spans = self.covariance_step == CovarianceStep::BetweenUpdates;
        // A doubted sample starts a span of its own, so that its noise never falls
        // inside a span the smoother interpolates over.
        let must_close = aid.has_updates() || self.doubt.is_some() || self.span_break;
        self.span_break = false;
        if spans && self.span.len() > 0 && must_close {
            self.p_prior = self.close_span();
            self.span = Span::new();
        }
        // Between updates (spans) `p` keeps the span's start and this step has no
        // update (`has_updates` closed the span otherwise).
        let fresh = self.span.len() == 0;
        self.fresh = fresh;
        let q = self.ins.q;
        let r = rot_from_q(&q);
        let mut dx = SVector::<f64, N>::zeros();
        if fresh {
            self.p = self.p_prior;
            self.step_prior_plain = self.p_prior_plain;
        }
        let p = &mut self.p;
        let mut nis = 0.0;
        let mut n_meas = 0;
        let mut upd = |p: &mut SMatrix<f64, N, N>, h: &SVector<f64, N>, dz: f64, var: f64| {
            let (e, m) = scalar_update(&mut dx, p, h, dz, var);
            nis += e;
            self.meas[n_meas] = m;
            n_meas += 1;
        };

        if let Some(pa) = &aid.pos {
            let dz = pa.value - self.ins.pos - r * self.lever_arm;
            let h_att = -(r * skew(&self.lever_arm));
            for i in 0..3 {
                if !(pa.value[i].is_finite() && pa.var[i].is_finite()) {
                    continue;
                }
                let mut h = SVector::<f64, N>::zeros();
                h[i] = 1.0;
                for j in 0..3 {
                    h[6 + j] = h_att[(i, j)];
                }
                upd(p, &h, dz[i], pa.var[i]);
            }
        }
        if let Some(va) = &aid.vel {
            let (dz, h_att) = match &aid.vel_lever_rate {
                Some(u) => (va.value - self.ins.vel - r * u, -(r * skew(u))),
                None => (va.value - self.ins.vel, Matrix3::zeros()),
            };
            for i in 0..3 {
                if !(va.value[i].is_finite() && va.var[i].is_finite()) {
                    continue;
                }
                let mut h = SVector::<f64, N>::zeros();
                h[3 + i] = 1.0;
                for j in 0..3 {
                    h[6 + j] = h_att[(i, j)];
                }
                upd(p, &h, dz[i], va.var[i]);
            }
        }
        if let Some(gvar) = &aid.gravity_ref_var {
            let u_n = self.g_n / self.g_n.norm();
            let u_m = r.transpose() * u_n;
            let dz = -f_ins / f_ins.norm() - u_m;
            let h_att = skew(&u_m);
            for i in 0..3 {
                let mut h = SVector::<f64, N>::zeros();
                for j in 0..3 {
                    h[6 + j] = h_att[(i, j)];
                }
                upd(p, &h, dz[i], gvar[i]);
            }
        }
        if let Some(ha) = &aid.heading {
            let dz = wrap_pi(ha.value - heading_from_q(&q));
            let grad = match self.heading_jacobian {
                HeadingJacobian::Smsfusion => heading_gradient(&q),
                HeadingJacobian::Exact => heading_gradient_exact(&q),
            };
            let mut h = SVector::<f64, N>::zeros();
            for j in 0..3 {
                h[6 + j] = grad[j];
            }
            upd(p, &h, dz, ha.var);
        }
        self.nis = (nis, n_meas);
        self.dx = dx;

        // System matrices at the a-priori nominal state, bias-compensated IMU values.
        let lin = Linearization {
            r,
            f: f_ins,
            w: w_ins,
        };
        let phi = self.transition(&lin);
        self.lin = lin;
        self.lin_q = q;

        // Reset the error state into the nominal state.
        if dx.iter().any(|&v| v != 0.0) {
            reset::<N>(&mut self.ins, &dx);
        }
        self.x = self.ins;
        self.phi = phi;

        // Propagate to the next sample: P⁻ = Φ P Φᵀ + Q, Q = dt G W Gᵀ block
        // diagonal (δv: dt N_a² R Rᵀ; δa: dt N_g² I; biases dt 2 B² β I).
        f_ins = imu.f - self.ins.bias_acc;
        let w_new = imu.w - self.ins.bias_gyro;
        strapdown(&mut self.ins, &f_ins, &w_new, &self.g_n, self.dt);
        if spans {
            self.span.push(&phi);
            if self.doubt.is_some() || self.span.len() >= CHECKPOINT_EVERY {
                self.p_prior = self.close_span();
                self.span = Span::new();
                self.add_doubt(&r);
            }
        } else {
            self.p_prior = self.propagate(&phi, &r, &self.p);
            self.add_doubt(&r);
        }
    }

    /// `P⁻` at the end of the open span from `p`, its start (see `span`).
    #[inline(always)]
    fn close_span(&self) -> SMatrix<f64, N, N> {
        self.span_prior(&self.span, &self.phi, &self.lin.r, &self.p)
    }

    /// `P⁻` at the end of `span` from `p` at its start: `Φ_b (P + ½ Q_Σ) Φ_bᵀ + ½ Q_Σ`,
    /// or for a span of one step, `last` at attitude `r`, the per-sample
    /// [`Self::propagate`].
    #[inline(always)]
    fn span_prior(
        &self,
        span: &Span,
        last: &Transition,
        r: &Matrix3<f64>,
        p: &SMatrix<f64, N, N>,
    ) -> SMatrix<f64, N, N> {
        if span.len() == 1 {
            return self.propagate(last, r, p);
        }
        let half = 0.5 * span.len() as f64;
        let mut m = *p;
        self.add_q(&mut m, half);
        let mut out = span.mul_t(&span.mul_t(&m).transpose());
        self.add_q(&mut out, half);
        out
    }

    /// `m += scale · Q` (`Q` of one sample, its velocity block `dt N_a² I`).
    #[inline(always)]
    fn add_q(&self, m: &mut SMatrix<f64, N, N>, scale: f64) {
        let q = self.q_diag(scale);
        for i in 0..N {
            m[(i, i)] += q[i];
        }
    }

    /// Diagonal of `scale · Q` (one sample's, velocity block `dt N_a² I`; the one owner of
    /// `Q`'s terms, which [`Self::propagate`] takes with the velocity block `dt N_a² R Rᵀ`,
    /// smsfusion's).
    #[inline(always)]
    fn q_diag(&self, scale: f64) -> SVector<f64, N> {
        let s = scale * self.dt;
        let bg = bg_idx(N);
        let mut q = SVector::<f64, N>::zeros();
        for i in 0..3 {
            q[3 + i] = s * self.psd_acc;
            q[6 + i] = s * self.psd_gyro;
            q[bg + i] = s * self.psd_bgyro;
            if N == N_FULL {
                q[9 + i] = s * self.psd_bacc;
            }
        }
        q
    }

    /// Adds a doubted sample's noise ([`Self::doubt_next_sample`]) at attitude `r` to
    /// `p_prior`, and notes whether `p_prior` is plain.
    #[inline(always)]
    fn add_doubt(&mut self, r: &Matrix3<f64>) {
        self.p_prior_plain = self.doubt.is_none();
        let Some((acc, gyro)) = self.doubt.take() else {
            return;
        };
        let dt2 = self.dt * self.dt;
        let v = (r * Matrix3::from_diagonal(&(acc * dt2))) * r.transpose();
        for i in 0..3 {
            for j in 0..3 {
                self.p_prior[(3 + i, 3 + j)] += v[(i, j)];
            }
            self.p_prior[(6 + i, 6 + i)] += dt2 * gyro[i];
        }
    }

    /// `Φ P Φᵀ + Q` with `Q` at attitude `r` (the smoother repeats it bit for
    /// bit between its checkpoints).
    #[inline(always)]
    fn propagate(
        &self,
        phi: &Transition,
        r: &Matrix3<f64>,
        p: &SMatrix<f64, N, N>,
    ) -> SMatrix<f64, N, N> {
        let mut pp = phi.mul_t(&phi.mul_t(p).transpose());
        let rrt = (r * (self.dt * self.psd_acc)) * r.transpose();
        for i in 0..3 {
            for j in 0..3 {
                pp[(3 + i, 3 + j)] += rrt[(i, j)];
            }
        }
        // The attitude's and the biases' blocks are diagonal, [`Self::q_diag`]'s.
        let q = self.q_diag(1.0);
        for i in 6..N {
            pp[(i, i)] += q[i];
        }
        pp
    }
}

/// `Φ = I + dt F` by its free entries. In 3 × 3 blocks over
/// `[δp, δv, δa, δb_a, δb_g]` (for `N = 12` without the δb_a row and column):
///
/// ```text
///        δp   δv     δa     δb_a    δb_g
/// δp  [  I   dt I    0       0       0    ]
/// δv  [  0    I     VA      VB       0    ]   VA = -dt R S(f), VB = -dt R
/// δa  [  0    0     AA       0     -dt I  ]   AA = I - dt S(w)
/// δb_a[  0    0      0    β_a' I     0    ]   β' = 1 - dt β
/// δb_g[  0    0      0       0    β_g' I  ]
/// ```
///
/// The products below are these blocks written out: about 50 of Φ's 225
/// entries are non-zero, and the structure is fixed.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Transition {
    dt: f64,
    va: Matrix3<f64>,
    vb: Matrix3<f64>,
    aa: Matrix3<f64>,
    ba: f64,
    bg: f64,
}

impl Transition {
    /// `Φ = I`.
    fn identity() -> Self {
        Transition {
            dt: 0.0,
            va: Matrix3::zeros(),
            vb: Matrix3::zeros(),
            aa: Matrix3::identity(),
            ba: 1.0,
            bg: 1.0,
        }
    }

    /// At attitude `r` with bias-compensated `f`, `w`.
    fn new(dt: f64, r: &Matrix3<f64>, f: &Vec3, w: &Vec3, beta_acc: f64, beta_gyro: f64) -> Self {
        Transition {
            dt,
            va: (r * skew(f)) * -dt,
            vb: r * -dt,
            aa: Matrix3::identity() + skew(w) * -dt,
            ba: 1.0 - dt * beta_acc,
            bg: 1.0 - dt * beta_gyro,
        }
    }

    /// The full matrix (for [`AidedIns::phi`] and the tests).
    fn dense<const N: usize>(&self) -> SMatrix<f64, N, N> {
        let bg = bg_idx(N);
        let mut phi = SMatrix::<f64, N, N>::identity();
        for i in 0..3 {
            phi[(i, 3 + i)] = self.dt;
            phi[(6 + i, bg + i)] = -self.dt;
            phi[(bg + i, bg + i)] = self.bg;
            if N == N_FULL {
                phi[(9 + i, 9 + i)] = self.ba;
            }
            for j in 0..3 {
                phi[(3 + i, 6 + j)] = self.va[(i, j)];
                phi[(6 + i, 6 + j)] = self.aa[(i, j)];
                if N == N_FULL {
                    phi[(3 + i, 9 + j)] = self.vb[(i, j)];
                }
            }
        }
        phi
    }

    /// `M Φᵀ`: column `j` is `Σ_c Φ[j, c] M[:, c]` (row `j` of Φ).
    #[inline(always)]
    fn mul_t<const N: usize>(&self, m: &SMatrix<f64, N, N>) -> SMatrix<f64, N, N> {
        let bg = bg_idx(N);
        let full = N == N_FULL;
        let mut out = SMatrix::<f64, N, N>::zeros();
        for i in 0..3 {
            let (va, vb, aa) = (self.va.row(i), self.vb.row(i), self.aa.row(i));
            for r in 0..N {
                out[(r, i)] = m[(r, i)] + self.dt * m[(r, 3 + i)];
                let mut v =
                    m[(r, 3 + i)] + va[0] * m[(r, 6)] + va[1] * m[(r, 7)] + va[2] * m[(r, 8)];
                if full {
                    v += vb[0] * m[(r, 9)] + vb[1] * m[(r, 10)] + vb[2] * m[(r, 11)];
                }
                out[(r, 3 + i)] = v;
                out[(r, 6 + i)] = aa[0] * m[(r, 6)] + aa[1] * m[(r, 7)] + aa[2] * m[(r, 8)]
                    - self.dt * m[(r, bg + i)];
                if full {
                    out[(r, 9 + i)] = self.ba * m[(r, 9 + i)];
                }
                out[(r, bg + i)] = self.bg * m[(r, bg + i)];
            }
        }
        out
    }

    /// `M Φ`: column `j` is `Σ_c M[:, c] Φ[c, j]` (column `j` of Φ).
    #[inline(always)]
    fn mul<const N: usize>(&self, m: &SMatrix<f64, N, N>) -> SMatrix<f64, N, N> {
        let bg = bg_idx(N);
        let full = N == N_FULL;
        let mut out = SMatrix::<f64, N, N>::zeros();
        for i in 0..3 {
            let (va, vb, aa) = (self.va.column(i), self.vb.column(i), self.aa.column(i));
            for r in 0..N {
                out[(r, i)] = m[(r, i)];
                out[(r, 3 + i)] = self.dt * m[(r, i)] + m[(r, 3 + i)];
                out[(r, 6 + i)] = va[0] * m[(r, 3)]
                    + va[1] * m[(r, 4)]
                    + va[2] * m[(r, 5)]
                    + aa[0] * m[(r, 6)]
                    + aa[1] * m[(r, 7)]
                    + aa[2] * m[(r, 8)];
                if full {
                    out[(r, 9 + i)] = vb[0] * m[(r, 3)]
                        + vb[1] * m[(r, 4)]
                        + vb[2] * m[(r, 5)]
                        + self.ba * m[(r, 9 + i)];
                }
                out[(r, bg + i)] = self.bg * m[(r, bg + i)] - self.dt * m[(r, 6 + i)];
            }
        }
        out
    }

    /// `Φ y` (the formulas of [`Self::mul_t`] on one row `yᵀ`).
    #[inline(always)]
    fn mul_vec<const N: usize>(&self, y: &SVector<f64, N>) -> SVector<f64, N> {
        let bg = bg_idx(N);
        let mut out = SVector::<f64, N>::zeros();
        for i in 0..3 {
            let (va, vb, aa) = (self.va.row(i), self.vb.row(i), self.aa.row(i));
            out[i] = y[i] + self.dt * y[3 + i];
            let mut v = y[3 + i] + va[0] * y[6] + va[1] * y[7] + va[2] * y[8];
            if N == N_FULL {
                v += vb[0] * y[9] + vb[1] * y[10] + vb[2] * y[11];
                out[9 + i] = self.ba * y[9 + i];
            }
            out[3 + i] = v;
            out[6 + i] = aa[0] * y[6] + aa[1] * y[7] + aa[2] * y[8] - self.dt * y[bg + i];
            out[bg + i] = self.bg * y[bg + i];
        }
        out
    }

    /// `Φᵀ y` (the formulas of [`Self::mul`] on one row `yᵀ`).
    #[inline]
    fn tr_mul_vec<const N: usize>(&self, y: &SVector<f64, N>) -> SVector<f64, N> {
        let bg = bg_idx(N);
        let mut out = SVector::<f64, N>::zeros();
        for i in 0..3 {
            let (va, vb, aa) = (self.va.column(i), self.vb.column(i), self.aa.column(i));
            out[i] = y[i];
            out[3 + i] = self.dt * y[i] + y[3 + i];
            out[6 + i] = va[0] * y[3]
                + va[1] * y[4]
                + va[2] * y[5]
                + aa[0] * y[6]
                + aa[1] * y[7]
                + aa[2] * y[8];
            if N == N_FULL {
                out[9 + i] = vb[0] * y[3] + vb[1] * y[4] + vb[2] * y[5] + self.ba * y[9 + i];
            }
            out[bg + i] = self.bg * y[bg + i] - self.dt * y[6 + i];
        }
        out
    }
}

/// Most non-zero entries of a measurement row `h`: a position row's 1 and its three
/// lever-arm attitude terms.
const MAX_ROW_ENTRIES: usize = 4;

/// What the smoother needs of one scalar measurement update: the row `h` (its non-zero
/// entries, in index order), the gain `k`, `ν/s` (innovation over its variance) and
/// `1/s`.
#[derive(Clone, Copy, Debug, PartialEq)]
struct ScalarMeas<const N: usize> {
    k: SVector<f64, N>,
    nu_s: f64,
    inv_s: f64,
    h_val: [f64; MAX_ROW_ENTRIES],
    h_idx: [u8; MAX_ROW_ENTRIES],
    h_len: u8,
}

impl<const N: usize> ScalarMeas<N> {
    fn zero() -> Self {
        ScalarMeas {
            k: SVector::zeros(),
            nu_s: 0.0,
            inv_s: 0.0,
            h_val: [0.0; MAX_ROW_ENTRIES],
            h_idx: [0; MAX_ROW_ENTRIES],
            h_len: 0,
        }
    }

    /// The row's non-zero entries, `(index, value)`.
    #[inline(always)]
    fn h(&self) -> impl Iterator<Item = (usize, f64)> + '_ {
        let n = self.h_len as usize;
        self.h_idx[..n]
            .iter()
            .zip(&self.h_val[..n])
            .map(|(&i, &v)| (i as usize, v))
    }

    /// The adjoints back through this update, from after it to before it
    /// (Bierman 1977 ch. X): `λ ← (I - k hᵀ)ᵀ λ - h ν/s` and, when `big` is
    /// given, `Λ ← (I - k hᵀ)ᵀ Λ (I - k hᵀ) + h hᵀ / s`. With `u = Λ k`,
    /// `c = kᵀ u` the latter is the symmetric rank-two update
    /// `Λ - h wᵀ - w hᵀ`, `w = u - ½ (c + 1/s) h`, which only touches the rows
    /// and columns where `h` is non-zero (one to four of them).
    #[inline(always)]
    fn adjoint(&self, lam: &mut SVector<f64, N>, big: Option<&mut SMatrix<f64, N, N>>) {
        if let Some(big) = big {
            let u = mat_vec(big, &self.k);
            let c = self.k.dot(&u);
            let half = 0.5 * (c + self.inv_s);
            let mut w = u;
            for (i, hi) in self.h() {
                w[i] -= hi * half;
            }
            for (i, hi) in self.h() {
                for j in 0..N {
                    big[(i, j)] -= hi * w[j];
                }
                for j in 0..N {
                    big[(j, i)] -= hi * w[j];
                }
            }
        }
        let g = self.nu_s + self.k.dot(lam);
        for (i, hi) in self.h() {
            lam[i] -= hi * g;
        }
    }
}

/// One scalar Kalman update (Joseph form), in place. Returns the normalised
/// innovation squared `ν²/s` and what the smoother needs of it.
///
/// `(I - k hᵀ) P (I - k hᵀ)ᵀ + r k kᵀ` is evaluated as rank-one corrections
/// (`M = P - k (hᵀP)`, `M - (M h) kᵀ + r k kᵀ`): the same product, O(N²). `h`
/// has one to four non-zero entries, so `P h`, `hᵀ P` and `M h` take O(N) each
/// and `M` is never stored: the one pass over `P` forms `M` and the result.
/// (Dropping the Joseph terms, `P - k (hᵀP)`, is the same in exact arithmetic
/// but loses ~1e-9 of the golden agreement to cancellation.)
#[inline(always)]
fn scalar_update<const N: usize>(
    dx: &mut SVector<f64, N>,
    p: &mut SMatrix<f64, N, N>,
    h: &SVector<f64, N>,
    dz: f64,
    var: f64,
) -> (f64, ScalarMeas<N>) {
    let mut ph = SVector::<f64, N>::zeros(); // P h
    let mut htp = SVector::<f64, N>::zeros(); // (hᵀ P)ᵀ: P is symmetric only up to rounding,
    // and here (a precise aiding, a large P) using P h for it instead costs ~3e-9.
    for j in 0..N {
        let hj = h[j];
        if hj != 0.0 {
            ph += p.column(j) * hj;
            htp += p.row(j).transpose() * hj;
        }
    }
    let s = h.dot(&ph) + var;
    let k = ph / s;
    let nu = dz - h.dot(dx);
    *dx += k * nu;
    let mut mh = SVector::<f64, N>::zeros(); // M h
    for j in 0..N {
        let hj = h[j];
        if hj != 0.0 {
            mh += (p.column(j) - k * htp[j]) * hj;
        }
    }
    let rk = k * var;
    for c in 0..N {
        let (tc, kc) = (htp[c], k[c]);
        for r in 0..N {
            p[(r, c)] = (p[(r, c)] - k[r] * tc) - mh[r] * kc + rk[r] * kc;
        }
    }
    let mut meas = ScalarMeas {
        k,
        nu_s: nu / s,
        inv_s: 1.0 / s,
        ..ScalarMeas::zero()
    };
    for (j, &hj) in h.iter().enumerate() {
        if hj != 0.0 {
            let slot = meas.h_len as usize;
            assert!(
                slot < MAX_ROW_ENTRIES,
                "a measurement row with over four entries"
            );
            meas.h_idx[slot] = j as u8;
            meas.h_val[slot] = hj;
            meas.h_len += 1;
        }
    }
    (nu * nu / s, meas)
}

/// Inject an error state into a nominal state (multiplicative attitude reset).
fn reset<const N: usize>(x: &mut NominalState, dx: &SVector<f64, N>) {
    let da = Vec3::new(dx[6], dx[7], dx[8]);
    let scale = 1.0 / (4.0 + da.dot(&da)).sqrt();
    let dq = Quaternion::new(2.0 * scale, da.x * scale, da.y * scale, da.z * scale);
    x.pos += Vec3::new(dx[0], dx[1], dx[2]);
    x.vel += Vec3::new(dx[3], dx[4], dx[5]);
    x.q = normalize_q(q_mul(&x.q, &dq));
    let bg = bg_idx(N);
    x.bias_gyro += Vec3::new(dx[bg], dx[bg + 1], dx[bg + 2]);
    if N == N_FULL {
        x.bias_acc += Vec3::new(dx[9], dx[10], dx[11]);
    }
}

/// Strapdown propagation over `dt` with bias-compensated `f`, `w` (forward Euler).
fn strapdown(x: &mut NominalState, f: &Vec3, w: &Vec3, g_n: &Vec3, dt: f64) {
    let r = rot_from_q(&x.q);
    let acc = r * f + g_n;
    x.pos += x.vel * dt;
    x.vel += acc * dt;
    let q = x.q;
    // q̇ = ½ q ⊗ [0, w]
    let qd = Quaternion::new(
        -q.i * w.x - q.j * w.y - q.k * w.z,
        q.w * w.x - q.k * w.y + q.j * w.z,
        q.k * w.x + q.w * w.y - q.i * w.z,
        -q.j * w.x + q.i * w.y + q.w * w.z,
    );
    let h = 0.5 * dt;
    x.q = normalize_q(Quaternion::new(
        q.w + h * qd.w,
        q.i + h * qd.i,
        q.j + h * qd.j,
        q.k + h * qd.k,
    ));
}

/// `M v`, column by column (vectorises over rows).
#[inline(always)]
fn mat_vec<const N: usize>(m: &SMatrix<f64, N, N>, v: &SVector<f64, N>) -> SVector<f64, N> {
    let mut out = SVector::<f64, N>::zeros();
    for c in 0..N {
        let vc = v[c];
        for r in 0..N {
            out[r] += m[(r, c)] * vc;
        }
    }
    out
}

/// Diagonal of `P - P Λ P` for symmetric `P`, `Λ`: with `p_r` the columns
/// (= rows) of `P`, `diag(P Λ P) = Σ_j p_j ∘ t_j`,
/// `t_j = Λ_jj p_j + Σ_{r<j} 2 Λ_rj p_r` (`∘` elementwise): N (N + 1) / 2
/// vector multiply–adds over the N diagonal entries at once, half of forming
/// `Λ P`.
#[inline(always)]
fn diag_sub_congruence<const N: usize>(
    p: &SMatrix<f64, N, N>,
    big: &SMatrix<f64, N, N>,
) -> SVector<f64, N> {
    let mut acc = [0.0; N];
    for j in 0..N {
        let mut t = [0.0; N];
        let l = big[(j, j)];
        for c in 0..N {
            t[c] = l * p[(c, j)];
        }
        for r in 0..j {
            let l2 = 2.0 * big[(r, j)];
            for c in 0..N {
                t[c] += l2 * p[(c, r)];
            }
        }
        for c in 0..N {
            acc[c] += t[c] * p[(c, j)];
        }
    }
    SVector::<f64, N>::from_fn(|c, _| p[(c, c)] - acc[c])
}

/// Ask for the cache lines of `s` ahead of use (the backward sweep reads the
/// store in reverse, ~1 kB a step, which the hardware prefetcher does not
/// anticipate across steps).
#[inline(always)]
fn prefetch(s: &[f64]) {
    #[cfg(target_arch = "x86_64")]
    for line in s.chunks(8) {
        // SAFETY: a prefetch is a hint; it never faults nor changes memory.
        unsafe {
            std::arch::x86_64::_mm_prefetch::<{ std::arch::x86_64::_MM_HINT_T0 }>(
                line.as_ptr().cast(),
            )
        };
    }
    #[cfg(not(target_arch = "x86_64"))]
    let _ = s;
}

/// Entries of a packed symmetric `N × N` matrix (upper triangle by columns).
const fn packed_len(n: usize) -> usize {
    n * (n + 1) / 2
}

/// Append the upper triangle of `p`, column by column.
#[inline(always)]
fn pack<const N: usize>(p: &SMatrix<f64, N, N>, out: &mut Vec<f64>) {
    let start = out.len();
    out.resize(start + packed_len(N), 0.0);
    let dst = &mut out[start..];
    let mut o = 0;
    for c in 0..N {
        for r in 0..=c {
            dst[o] = p[(r, c)];
            o += 1;
        }
    }
}

/// The diagonal of a [`pack`]ed upper triangle.
#[inline(always)]
fn packed_diag<const N: usize>(s: &[f64]) -> SVector<f64, N> {
    SVector::<f64, N>::from_fn(|c, _| s[c * (c + 1) / 2 + c])
}

/// The symmetric matrix of a [`pack`]ed upper triangle.
#[inline(always)]
fn unpack<const N: usize>(s: &[f64]) -> SMatrix<f64, N, N> {
    let mut m = SMatrix::<f64, N, N>::zeros();
    let mut o = 0;
    for c in 0..N {
        for r in 0..=c {
            m[(r, c)] = s[o];
            m[(c, r)] = s[o];
            o += 1;
        }
    }
    m
}

/// An empty vector of at least `capacity` whose pages the kernel is asked to map as
/// transparent huge pages (Linux): the smoother's store is ~0.5-1.4 kB a sample, written
/// once, and is then mapped 2 MiB at a time instead of one 4 KiB page fault every few
/// samples (as `ingest::numeric_csv` does for its columns; in a virtual machine a fault
/// costs about a microsecond).
///
/// A large vector is sized to whole huge pages less one 4 KiB page: glibc then maps it
/// (with its 16-byte chunk header) as a whole number of huge pages, which Linux places on
/// a huge-page boundary, so that the advice covers the vector from its first byte (the
/// header's page is the allocation's own). Any other placement only narrows the advice
/// to the whole huge pages inside the vector; none changes a byte.
fn huge_vec<T>(capacity: usize) -> Vec<T> {
    #[cfg(target_os = "linux")]
    {
        const HUGE: usize = 2 << 20;
        const PAGE: usize = 4096;
        let size = std::mem::size_of::<T>().max(1);
        let bytes = capacity.saturating_mul(size);
        let capacity = if (HUGE / 2..usize::MAX / 2).contains(&bytes) {
            ((bytes + PAGE).next_multiple_of(HUGE) - PAGE) / size
        } else {
            capacity
        };
        let v = Vec::with_capacity(capacity);
        let begin = v.as_ptr() as usize;
        let start = if begin % HUGE < PAGE {
            begin - begin % HUGE
        } else {
            begin.next_multiple_of(HUGE)
        };
        let end = (begin + v.capacity() * std::mem::size_of::<T>()) & !(HUGE - 1);
        if end > start {
            // SAFETY: advice on whole pages of the vector's own allocation (the page below
            // `begin` only when it is the one holding the allocator's header for it); it
            // changes no content (MADV_HUGEPAGE never discards data). A refusal (no THP) is
            // harmless.
            unsafe { libc::madvise(start as *mut libc::c_void, end - start, libc::MADV_HUGEPAGE) };
        }
        v
    }
    #[cfg(not(target_os = "linux"))]
    Vec::with_capacity(capacity)
}

/// Output of the smoother (or of the forward pass) at each sample.
#[derive(Clone, Debug, Default)]
pub struct Trajectory<const N: usize> {
    /// Nominal states.
    pub states: Vec<NominalState>,
    /// Diagonal of the error covariance (error-state order, see module doc).
    pub p_diag: Vec<SVector<f64, N>>,
}

/// Fixed-interval smoother around an [`AidedIns`] (the modified
/// Bryson–Frazier form of the Rauch–Tung–Striebel smoother, see the module
/// documentation).
#[derive(Clone, Debug)]
pub struct Smoother<const N: usize> {
    ins: AidedIns<N>,
    /// A-posteriori nominal state of each step.
    xs: Vec<NominalState>,
    /// Diagonal of the a-posteriori `P` of each step.
    p_diags: Vec<SVector<f64, N>>,
    /// Steps whose a-posteriori `P` is stored: every step with a measurement
    /// update or after a doubtful sample, and at least every [`CHECKPOINT_EVERY`] steps. In between,
    /// `P_{k+1} = Φ_k P_k Φ_kᵀ + Q_k` exactly, and the sweep recomputes it.
    checkpoints: Vec<usize>,
    /// `P` at each checkpoint, packed ([`packed_len`] entries each).
    ps: Vec<f64>,
    /// Where `Φ` from each step to the next was evaluated.
    lins: Vec<StoredLin>,
    /// The scalar updates of all steps, in order.
    meas: Vec<ScalarMeas<N>>,
    /// End of each step's updates in `meas`.
    meas_end: Vec<usize>,
    cov_smoothing: bool,
}

impl<const N: usize> Smoother<N> {
    /// Wrap a filter; `capacity` samples are preallocated: `27 · 8` bytes a sample
    /// (state, linearisation point, index), `N · 8` more with
    /// [`CovarianceStep::EverySample`] (the forward diagonal), plus
    /// `N (N + 1) / 2 · 8` (960 bytes for `N = 15`) per stored `P` (every step with an
    /// update and at least every 16th), plus `(N + 7) · 8` bytes per scalar update (176
    /// for `N = 15`): about 0.5 kB a sample at 10 Hz aiding of a 100 Hz IMU. With
    /// `cov_smoothing = false` the smoothed covariance is not computed (returned as
    /// forward).
    pub fn new(ins: AidedIns<N>, capacity: usize, cov_smoothing: bool) -> Self {
        Self {
            ins,
            xs: huge_vec(capacity),
            p_diags: huge_vec(capacity),
            checkpoints: huge_vec(capacity),
            ps: huge_vec(capacity * packed_len(N)),
            lins: huge_vec(capacity),
            meas: huge_vec(capacity),
            meas_end: huge_vec(capacity),
            cov_smoothing,
        }
    }

    /// The wrapped forward filter.
    pub fn ins(&self) -> &AidedIns<N> {
        &self.ins
    }

    /// Number of buffered samples.
    pub fn len(&self) -> usize {
        self.xs.len()
    }

    /// Whether no sample is buffered.
    pub fn is_empty(&self) -> bool {
        self.xs.is_empty()
    }

    /// Drop the buffered interval (the filter keeps running; the next step forms its `P`,
    /// which the new interval starts from).
    pub fn clear(&mut self) {
        self.ins.span_break = true;
        self.xs.clear();
        self.p_diags.clear();
        self.checkpoints.clear();
        self.ps.clear();
        self.lins.clear();
        self.meas.clear();
        self.meas_end.clear();
    }

    /// See [`AidedIns::doubt_next_sample`].
    pub fn doubt_next_sample(&mut self, accel_var: Vec3, gyro_var: Vec3) {
        self.ins.doubt_next_sample(accel_var, gyro_var);
    }

    /// Forward filter step (see [`AidedIns::update`]) and buffer it.
    pub fn update(&mut self, imu: &ImuSample, aid: &Aiding) {
        self.ins.update(imu, aid);
        self.record();
    }

    /// Buffer the filter's last step.
    #[inline(always)]
    fn record(&mut self) {
        let ins = &self.ins;
        let k = self.xs.len();
        self.xs.push(ins.x);
        let spans = ins.covariance_step == CovarianceStep::BetweenUpdates;
        if !spans {
            // Between updates the diagonals are those of the checkpoints.
            self.p_diags.push(ins.p.diagonal());
        }
        self.lins.push(StoredLin {
            q: ins.lin_q,
            f: ins.lin.f,
            w: ins.lin.w,
        });
        let n_meas = ins.nis.1;
        if n_meas > 0 {
            self.meas.extend_from_slice(&ins.meas[..n_meas]);
        }
        self.meas_end.push(self.meas.len());
        let due = match self.checkpoints.last() {
            Some(&c) => k - c >= CHECKPOINT_EVERY,
            None => true,
        };
        // A step whose prior had a doubtful sample's noise added cannot be rebuilt by
        // propagation from the one before: its `P` is stored. Between updates each
        // formed `P` is, and only those.
        let store = match ins.covariance_step {
            CovarianceStep::EverySample => n_meas > 0 || due || !ins.step_prior_plain,
            CovarianceStep::BetweenUpdates => ins.fresh,
        };
        if store {
            self.checkpoints.push(k);
            pack(&ins.p, &mut self.ps);
        }
    }

    /// Packed `P` of checkpoint `i`.
    fn p_packed(&self, i: usize) -> &[f64] {
        let m = packed_len(N);
        &self.ps[i * m..(i + 1) * m]
    }

    /// Diagonal of `P` at each step from the checkpoints' (held between them).
    fn checkpoint_diags(&self) -> Vec<SVector<f64, N>> {
        let mut out = Vec::with_capacity(self.len());
        for (i, &a) in self.checkpoints.iter().enumerate() {
            let end = self.checkpoints.get(i + 1).copied().unwrap_or(self.len());
            let d = packed_diag::<N>(self.p_packed(i));
            out.extend(std::iter::repeat_n(d, end - a));
        }
        out
    }

    /// Forward (filtered) trajectory of the buffered interval.
    pub fn forward(&self) -> Trajectory<N> {
        Trajectory {
            states: self.xs.clone(),
            p_diag: match self.ins.covariance_step {
                CovarianceStep::EverySample => self.p_diags.clone(),
                CovarianceStep::BetweenUpdates => self.checkpoint_diags(),
            },
        }
    }

    /// Backward sweep over the buffered interval (modified Bryson–Frazier):
    /// the adjoints `λ`, `Λ` run back through each step's scalar updates and
    /// `Φ`; the smoothed error is `-P λ` and the smoothed covariance
    /// `P - P Λ P` (only its diagonal is formed).
    pub fn smooth(&self) -> Trajectory<N> {
        #[cfg(target_arch = "x86_64")]
        {
            use std::arch::is_x86_feature_detected as has;
            if has!("avx512f") {
                // SAFETY: the CPU has AVX-512F, the only feature `smooth_avx512` enables.
                return unsafe { self.smooth_avx512() };
            }
            if has!("avx2") {
                // SAFETY: the CPU has AVX2, the only feature `smooth_avx2` enables.
                return unsafe { self.smooth_avx2() };
            }
        }
        self.smooth_impl()
    }

    /// [`Self::smooth`] compiled for AVX-512 (see `smooth_avx2`).
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx512f")]
    unsafe fn smooth_avx512(&self) -> Trajectory<N> {
        self.smooth_impl()
    }

    /// [`Self::smooth`] compiled for AVX2 (wider vectors only: no FMA, so the
    /// results are bit-identical to the baseline build's).
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    unsafe fn smooth_avx2(&self) -> Trajectory<N> {
        self.smooth_impl()
    }

    #[inline(always)]
    fn smooth_impl(&self) -> Trajectory<N> {
        if self.ins.covariance_step == CovarianceStep::BetweenUpdates {
            return self.smooth_spans_impl();
        }
        let n = self.len();
        let mut states = huge_vec(n);
        states.resize(n, NominalState::default());
        let mut p_diag = huge_vec(n);
        p_diag.resize(n, SVector::<f64, N>::zeros());
        let cov = self.cov_smoothing;
        // λ̂_k, Λ̂_k: adjoints of the a-posteriori estimate of step k (zero at the end).
        let mut lam = SVector::<f64, N>::zeros();
        let mut big = SMatrix::<f64, N, N>::zeros();
        // Segment by segment, last first: P at the checkpoint, then the steps
        // up to the next checkpoint by propagation (no update in between).
        let mut seg = [SMatrix::<f64, N, N>::zeros(); CHECKPOINT_EVERY];
        let mut seg_end = n;
        for i in (0..self.checkpoints.len()).rev() {
            let a = self.checkpoints[i];
            if i > 0 {
                prefetch(self.p_packed(i - 1));
            }
            seg[0] = unpack::<N>(self.p_packed(i));
            for j in 1..seg_end - a {
                let lin = &self.lins[a + j - 1].expand();
                seg[j] = self
                    .ins
                    .propagate(&self.ins.transition(lin), &lin.r, &seg[j - 1]);
            }
            for k in (a..seg_end).rev() {
                let p = &seg[k - a];
                if k == n - 1 {
                    states[k] = self.xs[k];
                    p_diag[k] = self.p_diags[k];
                } else {
                    let mut x = self.xs[k];
                    reset::<N>(&mut x, &-mat_vec(p, &lam));
                    states[k] = x;
                    p_diag[k] = if cov {
                        diag_sub_congruence(p, &big)
                    } else {
                        self.p_diags[k]
                    };
                }
                if k == 0 {
                    break;
                }
                // Back through the updates of step k, last first, then Φ_{k-1}.
                let start = self.meas_end[k - 1];
                for m in self.meas[start..self.meas_end[k]].iter().rev() {
                    m.adjoint(&mut lam, cov.then_some(&mut big));
                }
                let phi = &self.ins.transition(&self.lins[k - 1].expand());
                lam = phi.tr_mul_vec(&lam);
                if cov {
                    big = phi.mul(&phi.mul(&big).transpose());
                    // Keep Λ exactly symmetric: left alone, the rounding's
                    // antisymmetric part grows over the sweep and costs ~1e-8 of
                    // the smoothed P (golden agreement 1e-10 with this).
                    for c in 0..N {
                        for r in 0..c {
                            big[(c, r)] = big[(r, c)];
                        }
                    }
                }
            }
            seg_end = a;
        }
        Trajectory { states, p_diag }
    }
}

impl<const N: usize> Smoother<N> {
    /// The backward sweep with [`CovarianceStep::BetweenUpdates`], span by span, last
    /// first. Over the span `[a, e)` from checkpoint `a` (where `P_a` is stored) to the
    /// next, with `λ̃_e`, `Λ̃_e` the adjoints after the updates of step `e`:
    ///
    /// * `λ̂_k = Φ_kᵀ λ̂_{k+1}` back from `λ̂_{e-1} = Φ_{e-1}ᵀ λ̃_e`, sample by sample;
    /// * the smoothed error at each sample, `-P_k λ̂_k` with the per-sample
    ///   `P_k = Φ_{k←a} P_a Φ_{k←a}ᵀ + Q_{k←a}`, without forming `P_k`:
    ///   `P_k λ̂_k = u_k + v_k`, `u_a = P_a λ̂_a`, `u_{k+1} = Φ_k u_k`, `v_a = 0`,
    ///   `v_{k+1} = Φ_k v_k + Q λ̂_{k+1}` (since `Φ_{k←a}ᵀ λ̂_k = λ̂_a`), i.e.
    ///   `P_{k+1} λ̂_{k+1} = Φ_k P_k λ̂_k + Q λ̂_{k+1}`;
    /// * `Λ̂_a = Φ_bᵀ Λ̃_e Φ_b` and the smoothed covariance `P_a - P_a Λ̂_a P_a` at `a`,
    ///   linear in between to the next span's (the last span's end: the forward `P`
    ///   there, where nothing follows).
    #[inline(always)]
    fn smooth_spans_impl(&self) -> Trajectory<N> {
        let n = self.len();
        // Written once each, back to front, without a first pass to fill them.
        let mut states: Vec<NominalState> = huge_vec(n);
        let mut p_diag: Vec<SVector<f64, N>> = huge_vec(n);
        let st = &mut states.spare_capacity_mut()[..n];
        let pd = &mut p_diag.spare_capacity_mut()[..n];
        // The smoothed diagonal at the next span's start.
        let mut d_next = SVector::<f64, N>::zeros();
        let cov = self.cov_smoothing;
        let ins = &self.ins;
        let q = ins.q_diag(1.0);
        let mut lam = SVector::<f64, N>::zeros();
        let mut big = SMatrix::<f64, N, N>::zeros();
        let mut phis = [Transition::identity(); CHECKPOINT_EVERY];
        let mut lams = [SVector::<f64, N>::zeros(); CHECKPOINT_EVERY];
        // The spans tile 0..n: the first sample is always a checkpoint (its `P` is P0, or
        // formed after `clear`), which the writes below and `set_len` rely on.
        assert!(n == 0 || self.checkpoints.first() == Some(&0));
        let mut seg_end = n;
        for i in (0..self.checkpoints.len()).rev() {
            let a = self.checkpoints[i];
            let len = seg_end - a;
            let last = seg_end == n;
            if i > 0 {
                prefetch(self.p_packed(i - 1));
            }
            let p_a = unpack::<N>(self.p_packed(i));
            // The steps out of the span's samples; the record's last has no successor.
            let steps = if last { len - 1 } else { len };
            let mut span = Span::new();
            for (phi, lin) in phis.iter_mut().zip(&self.lins[a..a + steps]) {
                *phi = ins.transition(&lin.expand());
                span.push(phi);
            }
            let mut l = if last {
                SVector::zeros()
            } else {
                phis[len - 1].tr_mul_vec(&lam)
            };
            lams[len - 1] = l;
            for j in (0..len - 1).rev() {
                l = phis[j].tr_mul_vec(&l);
                lams[j] = l;
            }
            // P_k λ̂_k = u_k + v_k, both carried by Φ_k: one recursion.
            let mut pl = mat_vec(&p_a, &lams[0]);
            for j in 0..len {
                let k = a + j;
                if j > 0 {
                    pl = phis[j - 1].mul_vec(&pl) + q.component_mul(&lams[j]);
                }
                if k == n - 1 {
                    st[k].write(self.xs[k]);
                } else {
                    let mut x = self.xs[k];
                    reset::<N>(&mut x, &-pl);
                    st[k].write(x);
                }
            }
            if cov {
                let (d_a, d_e, to) = if last {
                    // Nothing follows: the forward P, at the span's start and at the
                    // record's last sample.
                    let d_a = p_a.diagonal();
                    let d_e = if len > 1 {
                        ins.span_prior(&span, &phis[0], &self.lins[a].expand().r, &p_a)
                            .diagonal()
                    } else {
                        d_a
                    };
                    (d_a, d_e, (len - 1).max(1))
                } else {
                    // A one-sample span as the per-sample sweep steps it, so that the two
                    // covariance steps agree bit for bit there (VRU, doubted samples).
                    big = if len == 1 {
                        phis[0].mul(&phis[0].mul(&big).transpose())
                    } else {
                        span.mul(&span.mul(&big).transpose())
                    };
                    for c in 0..N {
                        for r in 0..c {
                            big[(c, r)] = big[(r, c)];
                        }
                    }
                    (diag_sub_congruence(&p_a, &big), d_next, len)
                };
                let step = (d_e - d_a) / to as f64;
                for (j, d) in pd[a..seg_end].iter_mut().enumerate() {
                    d.write(d_a + step * j as f64);
                }
                d_next = d_a;
            } else {
                for d in &mut pd[a..seg_end] {
                    d.write(p_a.diagonal());
                }
            }
            lam = lams[0];
            if a > 0 {
                let start = self.meas_end[a - 1];
                for m in self.meas[start..self.meas_end[a]].iter().rev() {
                    m.adjoint(&mut lam, cov.then_some(&mut big));
                }
            }
            seg_end = a;
        }
        // SAFETY: every index of 0..n was written above (each span writes all of its
        // samples, and the spans tile 0..n), and the capacity is at least n.
        unsafe {
            states.set_len(n);
            p_diag.set_len(n);
        }
        Trajectory { states, p_diag }
    }
}

/// Batch helper: forward filter over `imu` with `aiding[k]` at sample `k`
/// (`aiding` may be empty for no aiding, otherwise it must have the length of
/// `imu`), then the backward sweep. Returns `(forward, smoothed)`.
///
/// # Panics
/// If `aiding` is neither empty nor as long as `imu`.
pub fn filter_and_smooth<const N: usize>(
    ins: AidedIns<N>,
    imu: &[ImuSample],
    aiding: &[Aiding],
    cov_smoothing: bool,
) -> (Trajectory<N>, Trajectory<N>) {
    assert!(
        aiding.is_empty() || aiding.len() == imu.len(),
        "aiding: {} samples for {} IMU samples",
        aiding.len(),
        imu.len()
    );
    let none = Aiding::default();
    let mut sm = Smoother::new(ins, imu.len(), cov_smoothing);
    for (k, s) in imu.iter().enumerate() {
        sm.update(s, aiding.get(k).unwrap_or(&none));
    }
    (sm.forward(), sm.smooth())
}

// ---------------------------------------------------------------------------
// Attitude helpers (quaternion [w, x, y, z], body → navigation)
// ---------------------------------------------------------------------------

/// Hamilton product `a ⊗ b`.
pub fn q_mul(a: &Quaternion<f64>, b: &Quaternion<f64>) -> Quaternion<f64> {
    Quaternion::new(
        a.w * b.w - (a.i * b.i + a.j * b.j + a.k * b.k),
        a.w * b.i + b.w * a.i + (a.j * b.k - a.k * b.j),
        a.w * b.j + b.w * a.j + (a.k * b.i - a.i * b.k),
        a.w * b.k + b.w * a.k + (a.i * b.j - a.j * b.i),
    )
}

/// Divide a quaternion by its Euclidean norm.
pub fn normalize_q(q: Quaternion<f64>) -> Quaternion<f64> {
    let n = (q.w * q.w + q.i * q.i + q.j * q.j + q.k * q.k).sqrt();
    Quaternion::new(q.w / n, q.i / n, q.j / n, q.k / n)
}

/// Rotation matrix of a unit quaternion (body → navigation).
pub fn rot_from_q(q: &Quaternion<f64>) -> Matrix3<f64> {
    let (w, x, y, z) = (q.w, q.i, q.j, q.k);
    let (x2, y2, z2) = (x + x, y + y, z + z);
    let (xx, xy, xz) = (x * x2, x * y2, x * z2);
    let (yy, yz, zz) = (y * y2, y * z2, z * z2);
    let (wx, wy, wz) = (w * x2, w * y2, w * z2);
    Matrix3::new(
        1.0 - (yy + zz),
        xy - wz,
        xz + wy,
        xy + wz,
        1.0 - (xx + zz),
        yz - wx,
        xz - wy,
        yz + wx,
        1.0 - (xx + yy),
    )
}

/// ZYX Euler angles `[roll, pitch, yaw]` \[rad\] from a unit quaternion.
pub fn euler_from_q(q: &Quaternion<f64>) -> Vec3 {
    let (w, x, y, z) = (q.w, q.i, q.j, q.k);
    let roll = (2.0 * (y * z + x * w)).atan2(1.0 - 2.0 * (x * x + y * y));
    let pitch = -(2.0 * (x * z - y * w)).asin();
    let yaw = (2.0 * (x * y + z * w)).atan2(1.0 - 2.0 * (y * y + z * z));
    Vec3::new(roll, pitch, yaw)
}

/// Unit quaternion (body → navigation) from ZYX Euler angles `[roll, pitch, yaw]` \[rad\].
pub fn q_from_euler(e: &Vec3) -> Quaternion<f64> {
    let (sr, cr) = (e.x / 2.0).sin_cos();
    let (sp, cp) = (e.y / 2.0).sin_cos();
    let (sy, cy) = (e.z / 2.0).sin_cos();
    normalize_q(Quaternion::new(
        cy * cp * cr + sy * sp * sr,
        cy * cp * sr - sy * sp * cr,
        cy * sp * cr + sy * cp * sr,
        sy * cp * cr - cy * sp * sr,
    ))
}

/// Yaw angle \[rad\] of a unit quaternion.
fn heading_from_q(q: &Quaternion<f64>) -> f64 {
    let uy = 2.0 * (q.i * q.j + q.k * q.w);
    let ux = 1.0 - 2.0 * (q.j * q.j + q.k * q.k);
    uy.atan2(ux)
}

/// Gradient of the yaw angle w.r.t. the attitude error `δa` (Fossen 2021 eq. 14.254).
fn heading_gradient(q: &Quaternion<f64>) -> Vec3 {
    let (w, x, y, z) = (q.w, q.i, q.j, q.k);
    let uy = 2.0 * (x * y + z * w);
    let ux = 1.0 - 2.0 * (y * y + z * z);
    let u = uy / ux;
    let scale = 1.0 / (ux * ux);
    let d = Vec3::new(
        -(w * y) * (1.0 - 2.0 * w * w) - (2.0 * w * w * x * z),
        (w * x) * (1.0 - 2.0 * z * z) + (2.0 * w * w * y * z),
        w * w * (1.0 - 2.0 * y * y) + (2.0 * w * x * y * z),
    ) * scale;
    d * (1.0 / (1.0 + u * u))
}

/// Exact gradient of the yaw angle w.r.t. the body-frame attitude error `δa`:
/// `[0, sin φ, cos φ] / cos θ` (singular at pitch ±90°).
fn heading_gradient_exact(q: &Quaternion<f64>) -> Vec3 {
    let e = euler_from_q(q);
    let (s, c) = e.x.sin_cos();
    Vec3::new(0.0, s, c) / e.y.cos()
}

/// Roll and pitch \[rad\] from a (quasi-static) specific-force measurement.
pub fn roll_pitch_from_acc(f: &Vec3, frame: NavFrame) -> (f64, f64) {
    let h = (f.y * f.y + f.z * f.z).sqrt();
    match frame {
        NavFrame::Ned => ((-f.y).atan2(-f.z), f.x.atan2(h)),
        NavFrame::Enu => (f.y.atan2(f.z), -f.x.atan2(h)),
    }
}

/// Skew-symmetric cross-product matrix, `S(a) b = a × b`.
pub fn skew(a: &Vec3) -> Matrix3<f64> {
    Matrix3::new(0.0, -a.z, a.y, a.z, 0.0, -a.x, -a.y, a.x, 0.0)
}

/// Wrap an angle to `[-π, π)`.
pub fn wrap_pi(a: f64) -> f64 {
    use std::f64::consts::PI;
    (a + PI).rem_euclid(2.0 * PI) - PI
}

/// Conversions between NED/FRD and ENU/FLU.
///
/// seakeep: world ENU (x east, y north, z up), body FLU (x forward, y port,
/// z up). The filter runs in either [`NavFrame`]; these helpers convert inputs
/// and outputs of an NED/FRD filter to ENU/FLU and back. All maps are their
/// own inverse.
pub mod frames {
    use super::{Quaternion, Vec3, q_mul, wrap_pi};
    use std::f64::consts::{FRAC_1_SQRT_2, FRAC_PI_2};

    /// NED ↔ ENU vector: `[n, e, d] ↦ [e, n, -d]`.
    pub fn ned_to_enu(v: &Vec3) -> Vec3 {
        Vec3::new(v.y, v.x, -v.z)
    }

    /// FRD ↔ FLU vector (body): `[x, y, z] ↦ [x, -y, -z]`. Applies to specific
    /// force (at rest FRD reads −g on z, FLU +g), rates, lever arms, biases.
    pub fn frd_to_flu(v: &Vec3) -> Vec3 {
        Vec3::new(v.x, -v.y, -v.z)
    }

    /// Attitude `q_ned←frd` ↦ `q_enu←flu` (`R_enu_flu = C_enu_ned R_ned_frd C_frd_flu`).
    pub fn q_ned_frd_to_enu_flu(q: &Quaternion<f64>) -> Quaternion<f64> {
        // C_enu_ned: 180° about (1, 1, 0)/√2; C_frd_flu: 180° about x.
        let q_enu_ned = Quaternion::new(0.0, FRAC_1_SQRT_2, FRAC_1_SQRT_2, 0.0);
        let q_frd_flu = Quaternion::new(0.0, 1.0, 0.0, 0.0);
        q_mul(&q_mul(&q_enu_ned, q), &q_frd_flu)
    }

    /// Inverse of [`q_ned_frd_to_enu_flu`] (the same map).
    pub fn q_enu_flu_to_ned_frd(q: &Quaternion<f64>) -> Quaternion<f64> {
        q_ned_frd_to_enu_flu(q)
    }

    /// ZYX Euler `[roll, pitch, yaw]` of FRD in NED ↦ of FLU in ENU:
    /// roll unchanged, pitch sign flips, yaw `↦ π/2 − yaw` (compass heading to
    /// ENU yaw, counter-clockwise from east), wrapped to `[-π, π)`.
    /// (For a z-up frame x-north, i.e. NWU, it would be `−yaw`.)
    pub fn euler_ned_frd_to_enu_flu(e: &Vec3) -> Vec3 {
        Vec3::new(e.x, -e.y, wrap_pi(FRAC_PI_2 - e.z))
    }

    /// Inverse of [`euler_ned_frd_to_enu_flu`] (the same map).
    pub fn euler_enu_flu_to_ned_frd(e: &Vec3) -> Vec3 {
        euler_ned_frd_to_enu_flu(e)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Numerical gradient of the yaw angle w.r.t. the attitude error δa.
    fn fd_heading_grad(q: &Quaternion<f64>) -> Vec3 {
        let mut g = Vec3::zeros();
        let eps = 1e-6;
        for i in 0..3 {
            let mut dx = SVector::<f64, 12>::zeros();
            dx[6 + i] = eps;
            let mut xp = NominalState {
                q: *q,
                ..Default::default()
            };
            reset::<12>(&mut xp, &dx);
            dx[6 + i] = -eps;
            let mut xm = NominalState {
                q: *q,
                ..Default::default()
            };
            reset::<12>(&mut xm, &dx);
            g[i] = wrap_pi(heading_from_q(&xp.q) - heading_from_q(&xm.q)) / (2.0 * eps);
        }
        g
    }

    #[test]
    fn heading_gradient_vs_finite_difference() {
        for e in [
            Vec3::new(0.1, -0.05, 0.6),
            Vec3::new(0.0, 0.0, 0.3),
            Vec3::new(3.0, 0.05, -1.0),
            Vec3::new(-0.3, 0.4, 2.5),
        ] {
            let q = q_from_euler(&e);
            let fd = fd_heading_grad(&q);
            let exact = heading_gradient_exact(&q);
            let sms = heading_gradient(&q);
            println!("{e:?}: exact {exact:?} smsfusion {sms:?} fd {fd:?}");
            assert!((exact - fd).abs().max() < 1e-8);
        }
        // smsfusion's row at pure yaw ψ is cos²(ψ/2) on z (documented deviation)
        let g = heading_gradient(&q_from_euler(&Vec3::new(0.0, 0.0, 0.3)));
        assert!((g.z - 0.15f64.cos().powi(2)).abs() < 1e-15);
    }

    #[test]
    fn quaternion_helpers() {
        let e = Vec3::new(0.2, -0.3, 1.1);
        let q = q_from_euler(&e);
        assert!((euler_from_q(&q) - e).abs().max() < 1e-14);
        let r = rot_from_q(&q);
        assert!((r * r.transpose() - Matrix3::identity()).abs().max() < 1e-15);
        let nq = nalgebra::UnitQuaternion::from_quaternion(q).to_rotation_matrix();
        assert!((nq.matrix() - r).abs().max() < 1e-15);
        let a = q_from_euler(&Vec3::new(0.5, 0.1, -0.2));
        assert!((q_mul(&q, &a) - q * a).norm() < 1e-15);
        assert!((wrap_pi(3.5) - (3.5 - 2.0 * std::f64::consts::PI)).abs() < 1e-15);
    }

    #[test]
    fn vertical_only_aiding_skips_components() {
        let mut p = InsParams::new(100.0).with_p0_std(1.0, 0.1, 0.01, 0.01, 0.001);
        p.cold_start = false;
        let mut ins = AidedIns::<15>::new(&p, NominalState::default()).unwrap();
        let imu = ImuSample {
            f: Vec3::new(0.0, 0.0, -STANDARD_GRAVITY_MPS2),
            w: Vec3::zeros(),
        };
        let aid = Aiding::default().with_z(0.5, 0.01).with_vz(0.0, 0.01);
        ins.update(&imu, &aid);
        let x = ins.state();
        assert_eq!((x.pos.x, x.pos.y), (0.0, 0.0));
        assert!(x.pos.z > 0.45 && x.pos.z < 0.5);
        assert_eq!(ins.nis().1, 2);
        assert!(AidedIns::<13>::new(&p, NominalState::default()).is_err());
    }

    /// The velocity of a point moving at `ω × l` relative to the IMU: its innovation is
    /// `z - v - R (ω × l)` and its rows' attitude share the derivative of `R (ω × l)`
    /// with respect to the attitude error, checked by central differences.
    #[test]
    fn velocity_lever_rate_row_vs_finite_difference() {
        let mut p = InsParams::new(100.0).with_p0_std(1.0, 0.1, 0.01, 0.01, 0.001);
        p.cold_start = false;
        let x0 = NominalState {
            q: q_from_euler(&Vec3::new(0.2, -0.1, 0.7)),
            vel: Vec3::new(3.0, -1.0, 0.2),
            ..NominalState::default()
        };
        let mut ins = AidedIns::<15>::new(&p, x0).unwrap();
        let u = Vec3::new(0.3, -0.5, 0.1);
        let z = Vec3::new(3.1, -0.8, 0.3);
        let aid = Aiding {
            vel: Some(VecAiding {
                value: z,
                var: Vec3::repeat(1e-2),
            }),
            vel_lever_rate: Some(u),
            ..Aiding::default()
        };
        let imu = ImuSample {
            f: Vec3::new(0.0, 0.0, -STANDARD_GRAVITY_MPS2),
            w: Vec3::zeros(),
        };
        ins.update(&imu, &aid);
        let r = rot_from_q(&x0.q);
        // The first update's innovation, ν = ν/s · 1/(1/s).
        let m0 = &ins.meas[0];
        assert!((m0.nu_s / m0.inv_s - (z - x0.vel - r * u)[0]).abs() < 1e-12);
        let eps = 1e-6;
        let moved = |j: usize, e: f64| {
            let mut da = Vec3::zeros();
            da[j] = e;
            let s = 1.0 / (4.0 + da.dot(&da)).sqrt();
            let dq = Quaternion::new(2.0 * s, da.x * s, da.y * s, da.z * s);
            rot_from_q(&q_mul(&x0.q, &dq)) * u
        };
        for (i, m) in ins.meas[..3].iter().enumerate() {
            let h: Vec<(usize, f64)> = m.h().collect();
            assert_eq!(h[0], (3 + i, 1.0));
            for j in 0..3 {
                let fd = (moved(j, eps)[i] - moved(j, -eps)[i]) / (2.0 * eps);
                let row = h.iter().find(|e| e.0 == 6 + j).map_or(0.0, |e| e.1);
                assert!((row - fd).abs() < 1e-8, "row {i} col {j}: {row} vs {fd}");
            }
        }
    }

    /// A short aided run (10 Hz position, velocity and heading, 1 Hz gravity
    /// reference, a lever arm) of `n` samples in a slow roll/pitch/yaw motion.
    /// Also returns the filter's `P` of each step.
    fn synthetic_run<const N: usize>(
        n: usize,
        vector_builds: bool,
    ) -> (Smoother<N>, Vec<SMatrix<f64, N, N>>) {
        synthetic_run_doubting(n, vector_builds, &(0..0))
    }

    /// Variances of the doubted samples of [`synthetic_run_doubting`]: accelerometer
    /// (m/s²)², gyro (rad/s)².
    const DOUBT: (f64, f64) = (4.0, 0.1);

    /// [`synthetic_run`] with the samples of `doubted` declared doubtful ([`DOUBT`]).
    fn synthetic_run_doubting<const N: usize>(
        n: usize,
        vector_builds: bool,
        doubted: &std::ops::Range<usize>,
    ) -> (Smoother<N>, Vec<SMatrix<f64, N, N>>) {
        synthetic_run_with(n, vector_builds, doubted, |_| {})
    }

    /// [`synthetic_run_doubting`] with the parameters changed by `set`.
    fn synthetic_run_with<const N: usize>(
        n: usize,
        vector_builds: bool,
        doubted: &std::ops::Range<usize>,
        set: impl Fn(&mut InsParams),
    ) -> (Smoother<N>, Vec<SMatrix<f64, N, N>>) {
        let mut ps = Vec::new();
        let mut p = InsParams::new(100.0).with_p0_std(1.0, 0.1, 0.05, 0.01, 0.001);
        p.lever_arm = Vec3::new(0.5, -0.2, -1.0);
        set(&mut p);
        let ins = AidedIns::<N>::new(&p, NominalState::default()).unwrap();
        let mut sm = Smoother::new(ins, n, true);
        for k in 0..n {
            let t = k as f64 / 100.0;
            let imu = ImuSample {
                f: Vec3::new(0.1 * t.sin(), -0.2 * t.cos(), -STANDARD_GRAVITY_MPS2),
                w: Vec3::new(0.02 * t.cos(), 0.01 * (2.0 * t).sin(), 0.005),
            };
            let mut aid = Aiding::default();
            if k % 10 == 0 {
                aid.pos = Some(VecAiding {
                    value: Vec3::new(0.01 * t, 0.0, 0.1 * t.sin()),
                    var: Vec3::repeat(0.01),
                });
                aid.vel = Some(VecAiding {
                    value: Vec3::new(0.01, 0.0, 0.1 * t.cos()),
                    var: Vec3::repeat(0.001),
                });
                aid.heading = Some(ScalarAiding {
                    value: 0.005 * t,
                    var: 1e-4,
                });
            }
            if k % 100 == 0 {
                aid.gravity_ref_var = Some(Vec3::repeat(1e-3));
            }
            if doubted.contains(&k) {
                sm.doubt_next_sample(Vec3::repeat(DOUBT.0), Vec3::repeat(DOUBT.1));
            }
            if vector_builds {
                sm.update(&imu, &aid);
            } else {
                // the baseline build of the filter step, as `Smoother::update`
                sm.ins.update_impl(&imu, &aid);
                sm.record();
            }
            ps.push(sm.ins.p);
        }
        (sm, ps)
    }

    /// The AVX2 / AVX-512 builds chosen at run time give the baseline build's
    /// results bit for bit (no FMA, no reassociation), forward and backward.
    #[test]
    fn vector_builds_are_bit_identical() {
        fn check<const N: usize>(step: CovarianceStep) {
            let set = |p: &mut InsParams| p.covariance_step = step;
            let (a, pa) = synthetic_run_with::<N>(600, true, &(0..0), set);
            let (b, pb) = synthetic_run_with::<N>(600, false, &(0..0), set);
            assert_eq!(pa, pb);
            assert_eq!(a.ps, b.ps);
            assert_eq!(a.xs, b.xs);
            let fa = a.forward();
            assert_eq!(
                fa.p_diag,
                pa.iter().map(|p| p.diagonal()).collect::<Vec<_>>()
            );
            let (sa, sb) = (a.smooth(), b.smooth_impl());
            assert_eq!(sa.states, sb.states);
            assert_eq!(sa.p_diag, sb.p_diag);
        }
        for step in [CovarianceStep::EverySample, CovarianceStep::BetweenUpdates] {
            check::<15>(step);
            check::<12>(step);
        }
    }

    /// The Bryson–Frazier sweep against a dense RTS pass (`A = P Φᵀ (P⁻)⁻¹`)
    /// on the same forward run.
    #[test]
    fn bryson_frazier_equals_dense_rts() {
        dense_rts_check(&(0..0));
    }

    /// The same with a run of doubted samples between two aiding epochs (their extra
    /// `Q` in the dense pass; the smoother stores each of their `P`s instead of
    /// rebuilding it).
    #[test]
    fn bryson_frazier_equals_dense_rts_over_doubted_samples() {
        let doubted = 153..178;
        let (plain, _) = synthetic_run::<15>(400, true);
        let (sm, _) = synthetic_run_doubting::<15>(400, true, &doubted);
        // The step after each doubted one is a checkpoint.
        assert!((154..=178).all(|k| sm.checkpoints.contains(&k)));
        assert!(!(154..=178).all(|k| plain.checkpoints.contains(&k)));
        // The doubt raises the velocity and attitude uncertainty over the run.
        let (fp, fd) = (plain.forward(), sm.forward());
        assert!(fd.p_diag[177][5] > 10.0 * fp.p_diag[177][5]);
        assert!(fd.p_diag[177][6] > 2.0 * fp.p_diag[177][6]);
        dense_rts_check(&doubted);
    }

    fn dense_rts_check(doubted: &std::ops::Range<usize>) {
        let (sm, p_fwd) = synthetic_run_doubting::<15>(400, true, doubted);
        let n = sm.len();
        let s = sm.smooth();
        let q = |k: usize| {
            // P⁻_{k+1} - Φ P_k Φᵀ = Q_k, recovered from the filter's own step
            let lin = &sm.lins[k].expand();
            let ins = &sm.ins;
            let r = lin.r;
            let mut qd = SMatrix::<f64, 15, 15>::zeros();
            let rrt = (r * (ins.dt * ins.psd_acc)) * r.transpose();
            for i in 0..3 {
                for j in 0..3 {
                    qd[(3 + i, 3 + j)] = rrt[(i, j)];
                }
                qd[(6 + i, 6 + i)] = ins.dt * ins.psd_gyro;
                qd[(9 + i, 9 + i)] = ins.dt * ins.psd_bacc;
                qd[(12 + i, 12 + i)] = ins.dt * ins.psd_bgyro;
            }
            if doubted.contains(&k) {
                let dt2 = ins.dt * ins.dt;
                let v = r * (dt2 * DOUBT.0) * r.transpose();
                for i in 0..3 {
                    for j in 0..3 {
                        qd[(3 + i, 3 + j)] += v[(i, j)];
                    }
                    qd[(6 + i, 6 + i)] += dt2 * DOUBT.1;
                }
            }
            qd
        };
        let p = |k: usize| p_fwd[k];
        let mut p_next = p(n - 1);
        // δx of the last step: Σ k ν over its updates (the filter's dx)
        let mut dx_next = SVector::<f64, 15>::zeros();
        for m in &sm.meas[sm.meas_end[n - 2]..sm.meas_end[n - 1]] {
            dx_next += m.k * (m.nu_s / m.inv_s); // k ν
        }
        let mut worst = (0.0f64, 0.0f64);
        for k in (0..n - 1).rev() {
            let phi = sm.ins.transition(&sm.lins[k].expand()).dense::<15>();
            let pk = p(k);
            let pp = phi * pk * phi.transpose() + q(k);
            let a = pk * phi.transpose() * pp.try_inverse().unwrap();
            let ddx = a * dx_next;
            let ps = pk + a * (p_next - pp) * a.transpose();
            let mut x = sm.xs[k];
            reset::<15>(&mut x, &ddx);
            let e = (x.pos - s.states[k].pos).abs().max()
                + (x.q.coords - s.states[k].q.coords).abs().max();
            worst.0 = worst.0.max(e);
            for i in 0..15 {
                worst.1 = worst
                    .1
                    .max((ps[(i, i)] - s.p_diag[k][i]).abs() / ps[(i, i)]);
            }
            // δx_k of the filter: Σ k ν over the updates of step k
            let (a0, b0) = (if k == 0 { 0 } else { sm.meas_end[k - 1] }, sm.meas_end[k]);
            let mut dx = SVector::<f64, 15>::zeros();
            for m in &sm.meas[a0..b0] {
                dx += m.k * (m.nu_s / m.inv_s); // k ν
            }
            dx_next = dx + ddx;
            p_next = ps;
        }
        println!(
            "BF vs dense RTS: state {:.1e}, P diag rel {:.1e}",
            worst.0, worst.1
        );
        assert!(worst.0 < 1e-12 && worst.1 < 1e-10, "{worst:?}");
    }

    /// Smoothed states and covariance diagonals of the two covariance steps on the same
    /// run, and the forward `P`s at the update samples: the largest differences
    /// (position m, attitude quaternion, relative diagonal, relative forward `P`).
    fn span_vs_every_sample<const N: usize>(
        doubted: &std::ops::Range<usize>,
        set: impl Fn(&mut InsParams) + Copy,
    ) -> [f64; 4] {
        let (e, pe) = synthetic_run_with::<N>(600, true, doubted, set);
        let (b, pb) = synthetic_run_with::<N>(600, true, doubted, |p| {
            set(p);
            p.covariance_step = CovarianceStep::BetweenUpdates;
        });
        let (se, sb) = (e.smooth(), b.smooth());
        let mut worst = [0.0f64; 4];
        for k in 0..600 {
            let (x, y) = (&se.states[k], &sb.states[k]);
            worst[0] = worst[0].max((x.pos - y.pos).abs().max());
            worst[1] = worst[1].max((x.q.coords - y.q.coords).abs().max());
            for i in 0..N {
                let d = se.p_diag[k][i];
                worst[2] = worst[2].max((d - sb.p_diag[k][i]).abs() / d);
            }
            if b.checkpoints.binary_search(&k).is_ok() {
                let scale = pe[k].diagonal().max();
                worst[3] = worst[3].max((pe[k] - pb[k]).abs().max() / scale);
            }
        }
        worst
    }

    /// Without process noise the span's transition is exact: the two steps agree to
    /// rounding in the forward `P`s they both form and in the smoothed states (the
    /// smoothed covariance in between updates is interpolated, so only its ends are
    /// compared).
    #[test]
    fn between_updates_is_exact_without_process_noise() {
        let quiet = |p: &mut InsParams| {
            for n in [&mut p.acc, &mut p.gyro] {
                n.white_noise_density = 0.0;
                n.bias_stability = 0.0;
            }
        };
        let w = span_vs_every_sample::<15>(&(0..0), quiet);
        println!("no process noise: {w:?}");
        assert!(w[0] < 1e-12 && w[1] < 1e-12 && w[3] < 1e-12, "{w:?}");
    }

    /// With smsfusion's default noise, and over doubted samples, the two steps are the
    /// same filter to far below its own uncertainty.
    #[test]
    fn between_updates_agrees_with_every_sample() {
        // Measured: position 1.3-3.6e-6 m, quaternion 4-6e-8 (rad/2), forward P 5e-6 to
        // 2e-5 of its largest variance, smoothed variances 0.3-1.1 % (the velocity's in
        // the middle of a span, where the linear interpolation is furthest from its
        // curve).
        for doubted in [0..0, 153..178] {
            let w15 = span_vs_every_sample::<15>(&doubted, |_| {});
            let w12 = span_vs_every_sample::<12>(&doubted, |_| {});
            println!("{doubted:?}: {w15:?} (15), {w12:?} (12)");
            for w in [w15, w12] {
                assert!(w[0] < 1e-5 && w[1] < 2e-7, "{w:?}");
                assert!(w[2] < 0.02 && w[3] < 1e-4, "{w:?}");
            }
        }
    }

    /// With an update at every sample (the VRU's pseudo-measurements) every span is one
    /// sample long, and the two steps give the same numbers bit for bit.
    #[test]
    fn between_updates_with_an_update_every_sample_is_every_sample() {
        let run = |step: CovarianceStep| {
            let mut p = InsParams::new(100.0);
            p.covariance_step = step;
            let ins = AidedIns::<12>::new(&p, NominalState::default()).unwrap();
            let mut sm = Smoother::new(ins, 300, true);
            for k in 0..300 {
                let t = k as f64 / 100.0;
                let imu = ImuSample {
                    f: Vec3::new(0.3 * t.sin(), -0.2 * t.cos(), -STANDARD_GRAVITY_MPS2),
                    w: Vec3::new(0.05 * t.cos(), 0.02 * (3.0 * t).sin(), 0.01),
                };
                if k == 120 {
                    sm.doubt_next_sample(Vec3::repeat(1.0), Vec3::repeat(0.01));
                }
                sm.update(&imu, &Aiding::vru());
            }
            (sm.forward(), sm.smooth())
        };
        let (fe, se) = run(CovarianceStep::EverySample);
        let (fb, sb) = run(CovarianceStep::BetweenUpdates);
        assert_eq!(fe.p_diag, fb.p_diag);
        assert_eq!(se.states, sb.states);
        assert_eq!(se.p_diag, sb.p_diag);
    }

    /// A buffer cleared in the middle of a span starts from a formed `P`: the next step is
    /// stored, and the sweep over the new interval runs.
    #[test]
    fn a_buffer_cleared_mid_span_starts_from_a_formed_p() {
        let (mut sm, _) = synthetic_run_with::<15>(35, true, &(0..0), |p| {
            p.covariance_step = CovarianceStep::BetweenUpdates;
        });
        assert!(!sm.ins.fresh, "sample 34 is inside a span");
        sm.clear();
        for k in 35..80 {
            let t = k as f64 / 100.0;
            let imu = ImuSample {
                f: Vec3::new(0.1 * t.sin(), -0.2 * t.cos(), -STANDARD_GRAVITY_MPS2),
                w: Vec3::new(0.02 * t.cos(), 0.01 * (2.0 * t).sin(), 0.005),
            };
            let mut aid = Aiding::default();
            if k % 10 == 0 {
                aid = aid.with_z(0.0, 0.01);
            }
            sm.update(&imu, &aid);
        }
        assert_eq!(sm.checkpoints.first(), Some(&0));
        let s = sm.smooth();
        assert_eq!(s.states.len(), 45);
        assert!(
            s.p_diag
                .iter()
                .all(|d| d.iter().all(|v| v.is_finite() && *v > 0.0))
        );
    }
}
