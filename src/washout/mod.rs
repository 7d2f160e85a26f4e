//! Motion cueing for the 3-DoF (heave, roll, pitch) platform: the classical washout
//! (Reid & Nahon 1985, after Conrad & Schmidt 1970) that keeps a trial's motion inside the
//! platform's limits, the cues a rider feels at the head in the boat and in the simulator,
//! their fidelity, the search for the washout that fits, and the per-run and campaign
//! answers of whether a trial fits raw or only washed out.
//!
//! This module owns cueing and its judgement. It does not own how the boat's motion is
//! reconstructed from logs (`motion`), filter design (`dsp`, whose designs it uses), the
//! platform's mechanics and limits (`platform`), nor figures and tables (`report`).
//!
//! Input is plain data: a [`BoatMotion`] (the platform layer's [`Trajectory`] of heave,
//! roll, pitch and their derivatives at the trial's reference point, the rider's head,
//! uniformly sampled, plus optional surge/sway acceleration), a [`Platform`] and a
//! [`WashoutSpec`] (`filters/washout-*.toml`).
//!
//! - [`spec`]: the washout files.
//! - [`cueing`]: the washout channels and their discretisation.
//! - [`cues`]: specific force and angular rate at the head.
//! - [`fidelity`]: correlation and RMS error in the perception band.
//! - [`fit`]: limits with a margin, violations, margins, the parameter search.
//! - [`analysis`]: [`analyse`] for a run, [`campaign`] for many.
//! - [`io`]: the surge/sway columns of a trajectory CSV and the cue CSV.
//!
//! ```
//! use seakeep::platform::{Platform, Trajectory, TrajectoryRow, Vector3};
//! use seakeep::washout::{BoatMotion, Verdict, WashoutSpec, analyse};
//! # let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
//! let spec = WashoutSpec::from_path(&root.join("filters/washout-classical.toml")).unwrap();
//! let platform = Platform::from_file(&root.join("trials/hsb-platform.toml")).unwrap();
//! // 20 s of a gentle 0.5 Hz heave of ±2 cm at 100 Hz: it fits raw.
//! let w = std::f64::consts::TAU * 0.5;
//! let rows: Vec<TrajectoryRow> = (0..2000).map(|k| {
//!     let t = k as f64 / 100.0;
//!     TrajectoryRow { line: k as u64 + 2, t_s: t, heave_m: 0.02 * (w * t).sin(),
//!         roll_rad: 0.0, pitch_rad: 0.0,
//!         q_dot: Vector3::new(0.02 * w * (w * t).cos(), 0.0, 0.0),
//!         q_ddot: Vector3::new(-0.02 * w * w * (w * t).sin(), 0.0, 0.0) }
//! }).collect();
//! let trajectory = Trajectory::from(rows);
//! let boat = BoatMotion { trajectory: &trajectory, surge_sway_mps2: None };
//! let outcome = analyse(&boat, &platform, &spec).unwrap();
//! assert_eq!(outcome.analysis.verdict, Verdict::FitsRaw);
//! assert!(outcome.analysis.washout.is_none());
//! ```

pub mod analysis;
pub mod cueing;
pub mod cues;
mod display;
pub mod fidelity;
pub mod fit;
pub mod io;
pub mod spec;

use std::path::PathBuf;

pub use analysis::{
    CampaignWashout, Outcome, RawFit, RunAnalysis, Verdict, WashedOut, analyse, campaign,
};
pub use cueing::{SimMotion, Washout, WashoutParams};
pub use cues::{Cues, boat_cues, sim_cues, surge_sway_from_specific_force};
pub use fidelity::{ChannelFidelity, Fidelity};
pub use fit::{LimitSummary, Margins};
pub use spec::WashoutSpec;

use crate::platform::{Platform, PlatformError, Trajectory};

/// Sample steps may differ from their mean by this fraction: the washout filters are
/// designed for one sample rate, and a resampled log is uniform to rounding.
pub const DEFAULT_UNIFORM_TOL: f64 = 1e-3;

/// Fewest samples a run needs: the fidelity's zero-phase band-pass pads each end.
pub const MIN_SAMPLES: usize = 64;

/// A boat's motion at the trial's reference point (the rider's head).
#[derive(Debug, Clone, Copy)]
pub struct BoatMotion<'a> {
    /// Heave, roll, pitch and their rates and accelerations, uniformly sampled.
    pub trajectory: &'a Trajectory,
    /// Optional surge and sway acceleration in body axes, m/s², one per row: the
    /// acceleration, not the accelerometer's specific force (convert that with
    /// [`surge_sway_from_specific_force`]).
    pub surge_sway_mps2: Option<&'a [[f64; 2]]>,
}

/// Errors of the washout layer; each names the file, key, row or quantity at fault.
#[derive(Debug, thiserror::Error)]
pub enum WashoutError {
    /// A washout file could not be read.
    #[error("{path}: cannot read washout spec: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// What the operating system said.
        #[source]
        source: std::io::Error,
    },
    /// A washout file is not valid TOML for its keys (missing, unknown or mistyped key).
    #[error("{path}: {message}")]
    SpecParse {
        /// The file.
        path: PathBuf,
        /// What the TOML reader said, naming the key.
        message: String,
    },
    /// A washout parameter has an invalid value.
    #[error("{path}: {key} = {value}: {hint}")]
    Spec {
        /// The file.
        path: PathBuf,
        /// The key, e.g. `heave.order`.
        key: String,
        /// The value as written.
        value: String,
        /// What is valid.
        hint: String,
    },
    /// A filter of the washout cannot be designed at this sample rate.
    #[error("{what}: {message}")]
    Design {
        /// Which filter.
        what: &'static str,
        /// What the DSP layer said.
        message: String,
    },
    /// The trajectory's sampling is not uniform.
    #[error(
        "{path}: line {line} (t_s = {t_s} s): step {step_s} s differs from the mean step {mean_s} s by more than {tol}: resample the run to a uniform rate first"
    )]
    NonUniform {
        /// The file (empty when built in memory).
        path: PathBuf,
        /// Line of the sample.
        line: u64,
        /// Its time, s.
        t_s: f64,
        /// The step before it, s.
        step_s: f64,
        /// The mean step, s.
        mean_s: f64,
        /// The relative tolerance.
        tol: f64,
    },
    /// Too few samples.
    #[error("{path}: {rows} samples are too few for washout analysis (need at least {needed})")]
    TooShort {
        /// The file.
        path: PathBuf,
        /// Samples found.
        rows: usize,
        /// Samples needed.
        needed: usize,
    },
    /// A series given beside the trajectory has the wrong length.
    #[error("{what} has {len} samples but the trajectory has {rows}")]
    Length {
        /// The series.
        what: &'static str,
        /// Its length.
        len: usize,
        /// Rows of the trajectory.
        rows: usize,
    },
    /// A value of an in-memory trajectory is not finite.
    #[error("{path}: line {line} (t_s = {t_s} s): {what} = {value} is not finite")]
    NonFinite {
        /// The file.
        path: PathBuf,
        /// Line of the sample.
        line: u64,
        /// Its time, s.
        t_s: f64,
        /// The quantity.
        what: &'static str,
        /// Its value.
        value: f64,
    },
    /// A platform error.
    #[error(transparent)]
    Platform(#[from] PlatformError),
}

/// The sample rate of a boat motion, Hz, after checking that it is uniform, long enough
/// and finite.
///
/// # Errors
/// [`WashoutError::TooShort`], [`WashoutError::NonUniform`], [`WashoutError::NonFinite`],
/// [`WashoutError::Length`].
pub fn sample_rate(boat: &BoatMotion<'_>) -> Result<f64, WashoutError> {
    let t = boat.trajectory;
    let rows = &t.rows;
    if rows.len() < MIN_SAMPLES {
        return Err(WashoutError::TooShort {
            path: t.path.clone(),
            rows: rows.len(),
            needed: MIN_SAMPLES,
        });
    }
    if let Some(xy) = boat.surge_sway_mps2
        && xy.len() != rows.len()
    {
        return Err(WashoutError::Length {
            what: "surge_sway_mps2",
            len: xy.len(),
            rows: rows.len(),
        });
    }
    for (i, r) in rows.iter().enumerate() {
        let surge = boat.surge_sway_mps2.map_or([0.0; 2], |xy| xy[i]);
        let values = [
            ("t_s", r.t_s),
            ("heave_m", r.heave_m),
            ("roll_rad", r.roll_rad),
            ("pitch_rad", r.pitch_rad),
            ("heave_dot_mps", r.q_dot[0]),
            ("roll_dot_radps", r.q_dot[1]),
            ("pitch_dot_radps", r.q_dot[2]),
            ("heave_ddot_mps2", r.q_ddot[0]),
            ("roll_ddot_radps2", r.q_ddot[1]),
            ("pitch_ddot_radps2", r.q_ddot[2]),
            ("surge_mps2", surge[0]),
            ("sway_mps2", surge[1]),
        ];
        if let Some(&(what, value)) = values.iter().find(|(_, v)| !v.is_finite()) {
            return Err(WashoutError::NonFinite {
                path: if t.path.as_os_str().is_empty() {
                    PathBuf::from("in-memory trajectory")
                } else {
                    t.path.clone()
                },
                line: r.line,
                t_s: r.t_s,
                what,
                value,
            });
        }
    }
    let n = rows.len();
    let mean = (rows[n - 1].t_s - rows[0].t_s) / (n - 1) as f64;
    for w in rows.windows(2) {
        let step = w[1].t_s - w[0].t_s;
        if mean <= 0.0 || (step - mean).abs() > DEFAULT_UNIFORM_TOL * mean {
            return Err(WashoutError::NonUniform {
                path: t.path.clone(),
                line: w[1].line,
                t_s: w[1].t_s,
                step_s: step,
                mean_s: mean,
                tol: DEFAULT_UNIFORM_TOL,
            });
        }
    }
    Ok(1.0 / mean)
}

/// Runs the spec's washout (its own scale and cut-offs, no search) on `boat` for
/// `platform`'s gravity: the simulator motion.
///
/// # Errors
/// As [`sample_rate`] and [`Washout::new`].
pub fn run_spec(
    boat: &BoatMotion<'_>,
    platform: &Platform,
    spec: &WashoutSpec,
) -> Result<SimMotion, WashoutError> {
    let fs = sample_rate(boat)?;
    Washout::new(spec, fs, platform.config().gravity_mps2)?.run(boat)
}
