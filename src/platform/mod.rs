//! The 3(RPSP)-PU motion platform of the paper's sections 4–9: closed-form inverse
//! kinematics, analytic velocity and acceleration analysis, inverse dynamics by the
//! principle of virtual work, forward kinematics, conditioning, and the workspace a
//! platform offers and a trajectory needs.
//!
//! This module owns the mechanism: frames, signs and bodies follow
//! `shared/spec/platform.md`, derivations are in `src/platform/DERIVATION.md`. It does not own how a
//! trial's heave/roll/pitch are reconstructed from sensor logs (that is `motion`'s job),
//! nor filter design (`dsp`), nor how results are judged against requirements (`checks`).
//!
//! Generalised coordinates are `q = (h, roll, pitch)` in (m, rad, rad), with `h` the height
//! of the universal joint above the base centre; trial data carry heave `h - h0`.
//!
//! ```
//! use seakeep::platform::{Platform, Pose, State, Vector3};
//!
//! let platform = Platform::default_paper();
//! // Static home pose: each actuator carries a third of the weight above the revolutes.
//! let state = State::at_rest(platform.home_pose());
//! let dynamics = platform.inverse_dynamics(&state, None).unwrap();
//! for leg in &dynamics.legs {
//!     assert!((leg.force_n - 9.81 * (1176.0 + 29.0 + 3.0 * (8.0 + 3.0)) / 3.0).abs() < 1e-9);
//! }
//! // Heave is h - h0: the home pose has zero heave.
//! let pose = platform.pose_from_heave(0.0, 0.0, 0.0);
//! assert_eq!(pose, Pose { h_m: 0.9, roll_rad: 0.0, pitch_rad: 0.0 });
//! # let _ = Vector3::<f64>::zeros();
//! ```

mod config;
mod dynamics;
mod kinematics;
pub mod reach;
mod spans;
mod trajectory;
mod workspace;

pub use config::{DESIGN_GRAVITY_MPS2, Limits, Platform, PlatformConfig};
pub use dynamics::{Dynamics, LegDynamics, State, Wrench};
pub use kinematics::{
    DEFAULT_FK_MAX_ITERATIONS, DEFAULT_FK_TOL_M, Jacobians, LegAccelerations, LegIk, LegRates,
    LegsIk, Pose, angular_acceleration, angular_velocity,
};
pub use nalgebra::{Matrix3, Matrix3x6, Matrix6x3, Vector3};
pub use reach::{Reach, ReachLimit, ReachViolation};
pub use spans::{Unreachable, ViolationSpan, trajectory_from_columns, violation_spans};
pub use trajectory::{
    DEFAULT_SMOOTHING_HALF_WINDOW, DerivativeSource, LEG_COLUMNS, LegColumn, LegNeeds, Needs,
    Sample, SampleViolation, Trajectory, TrajectoryRow, leg_column_names, read_trajectory_csv,
    write_samples_csv,
};
pub use workspace::{
    Binding, DEFAULT_ENVELOPE_MAX_ANGLE_RAD, DEFAULT_ENVELOPE_TOL_RAD, Envelope, EnvelopeRow,
    LimitKind, Violation,
};

use std::path::PathBuf;

/// Errors of the platform layer. Every message names the offending key, leg, column or
/// row and value, and says what would fix it.
#[derive(Debug, thiserror::Error)]
pub enum PlatformError {
    /// A platform file could not be read.
    #[error("{path}: cannot read platform file: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// What the operating system said.
        #[source]
        source: std::io::Error,
    },
    /// A platform file is not valid TOML for the spec's keys (missing or unknown key, wrong type).
    #[error(
        "{path}: {message} (a platform file has exactly the keys of the spec's default table, plus an optional [limits] table)"
    )]
    ConfigParse {
        /// The file (`<string>` when parsed from memory).
        path: PathBuf,
        /// What the TOML reader said, naming the key.
        message: String,
    },
    /// A platform parameter has an invalid value.
    #[error("{path}: {key} = {value}: {hint}")]
    InvalidParameter {
        /// The file (`<default>` or `<string>` when not from a file).
        path: PathBuf,
        /// The key, e.g. `platform_kg` or `limits.stroke_max_m`.
        key: String,
        /// The offending value as written.
        value: String,
        /// What is wrong and what would be valid.
        hint: String,
    },
    /// A pose, rate or wrench component is NaN or infinite.
    #[error("{what} = {value} is not finite: poses, rates and wrenches must be finite numbers")]
    NonFinite {
        /// The quantity.
        what: &'static str,
        /// Its value.
        value: f64,
    },
    /// The pose is outside the mechanism's reach ([`reach`]): the platform below the
    /// base, an actuator too short, a slider near its singularity or an ill-conditioned
    /// actuator Jacobian.
    #[error(
        "pose h = {} m, roll = {:.4} deg, pitch = {:.4} deg is outside the mechanism's reach: {violation}",
        pose.h_m,
        pose.roll_rad.to_degrees(),
        pose.pitch_rad.to_degrees()
    )]
    Unreachable {
        /// The pose.
        pose: Pose,
        /// The condition it breaks, with its leg, value and threshold.
        violation: ReachViolation,
    },
    /// The pose violates a limit of the platform file's `[limits]` table.
    #[error("{0}; the pose is outside the platform's workspace")]
    OutsideLimits(Violation),
    /// The actuator Jacobian is singular: the actuators cannot hold or move the platform.
    #[error(
        "pose h = {h_m} m, roll = {roll_deg:.4} deg, pitch = {pitch_deg:.4} deg: the actuator Jacobian dl/dq is singular (|det| = {det:.3e}): the actuators cannot control the platform here"
    )]
    ActuatorSingular {
        /// Height of P, m.
        h_m: f64,
        /// Roll, deg.
        roll_deg: f64,
        /// Pitch, deg.
        pitch_deg: f64,
        /// Determinant of the (homogenised) Jacobian.
        det: f64,
    },
    /// Forward kinematics did not converge.
    #[error(
        "forward kinematics for lengths {lengths_m:?} m did not converge in {iterations} Newton iterations (residual {residual_m:.3e} m): the lengths may be unreachable; try another initial pose"
    )]
    NoConvergence {
        /// The requested actuator lengths, m.
        lengths_m: [f64; 3],
        /// Iterations done.
        iterations: usize,
        /// Largest length residual at the end, m.
        residual_m: f64,
    },
    /// A trajectory file could not be read or parsed as CSV.
    #[error("{path}: {message}")]
    TrajectoryRead {
        /// The file.
        path: PathBuf,
        /// What went wrong.
        message: String,
    },
    /// A trajectory file lacks a column.
    #[error("{path}: missing column `{column}`: {hint}")]
    MissingColumn {
        /// The file.
        path: PathBuf,
        /// The column.
        column: String,
        /// Which columns are needed.
        hint: String,
    },
    /// A trajectory value is not a finite number.
    #[error("{path}: line {line}, column `{column}`: `{value}` is not a finite number")]
    BadValue {
        /// The file.
        path: PathBuf,
        /// CSV line, 1-based, the header being line 1.
        line: u64,
        /// The column.
        column: String,
        /// The text found.
        value: String,
    },
    /// Time does not increase strictly.
    #[error(
        "{path}: line {line}: t_s = {t_s} s does not increase (previous {previous_s} s): time must be strictly increasing"
    )]
    NonMonotonicTime {
        /// The file.
        path: PathBuf,
        /// CSV line, 1-based, the header being line 1.
        line: u64,
        /// The time at that line.
        t_s: f64,
        /// The time at the line before.
        previous_s: f64,
    },
    /// Too few rows to derive the derivatives.
    #[error(
        "{path}: {rows} rows are too few to derive rates and accelerations (need at least {needed}); give the derivative columns or a longer trajectory"
    )]
    TooShort {
        /// The file.
        path: PathBuf,
        /// Rows found.
        rows: usize,
        /// Rows needed.
        needed: usize,
    },
    /// A sample of a trajectory failed (its pose is singular or impossible).
    #[error("{path}: line {line} (t_s = {t_s} s): {source}")]
    AtSample {
        /// The file.
        path: PathBuf,
        /// CSV line, 1-based, the header being line 1.
        line: u64,
        /// Its time, s.
        t_s: f64,
        /// What failed.
        #[source]
        source: Box<PlatformError>,
    },
}

/// The platform layer's result type.
pub type Result<T, E = PlatformError> = std::result::Result<T, E>;
