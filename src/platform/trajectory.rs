//! Trajectories: reading `t_s, heave_m, roll_rad, pitch_rad[, derivatives]` CSV files,
//! deriving missing rates and accelerations with a smoothing differentiator, running the
//! inverse dynamics along them, the workspace needs they add up to, and the output CSV.
//! The mechanics are `kinematics`'s and `dynamics`'s; deciding whether the needs are met
//! by a requirement set is `checks`'s job.

use std::fmt;
use std::path::{Path, PathBuf};

use nalgebra::{SMatrix, SVector, Vector3};
use serde::Serialize;

use super::config::Platform;
use super::dynamics::{Dynamics, LegDynamics, Wrench};
use super::kinematics::Pose;
use super::workspace::Violation;
use super::{PlatformError, Result};
use crate::ingest::units::Unit;
use crate::table::{NumericReader, NumericWriter, TableError};

/// Default half-width of the smoothing differentiator's window, samples: a quartic
/// fitted to 11 samples. At 50-100 Hz (trial logs after resampling) that spans 0.1-0.2 s, short
/// against a wave period of 2-10 s, long enough to average sample noise.
pub const DEFAULT_SMOOTHING_HALF_WINDOW: usize = 5;

const POSE_COLUMNS: [&str; 4] = ["t_s", "heave_m", "roll_rad", "pitch_rad"];
const RATE_COLUMNS: [&str; 6] = [
    "heave_dot_mps",
    "roll_dot_radps",
    "pitch_dot_radps",
    "heave_ddot_mps2",
    "roll_ddot_radps2",
    "pitch_ddot_radps2",
];

/// Where a trajectory's rates and accelerations come from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(tag = "source", rename_all = "snake_case")]
pub enum DerivativeSource {
    /// The file's derivative columns.
    Given,
    /// Derived from the pose columns: a quartic least-squares fit over `2 half_window + 1`
    /// samples around each one (Savitzky–Golay on the actual time stamps; the window is
    /// shifted inwards at the ends).
    Derived {
        /// Samples each side of the centre.
        half_window: usize,
    },
}

/// One sample of a trajectory: heave is `h - h0`; rates are time derivatives of heave and
/// of the Euler angles.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct TrajectoryRow {
    /// CSV line, 1-based, the header being line 1 (0 when not from a file).
    pub line: u64,
    /// Time, s.
    pub t_s: f64,
    /// Heave `h - h0`, m.
    pub heave_m: f64,
    /// Roll, rad.
    pub roll_rad: f64,
    /// Pitch, rad.
    pub pitch_rad: f64,
    /// `(heavė, roll̇, pitcḣ)`, (m/s, rad/s, rad/s).
    pub q_dot: Vector3<f64>,
    /// `(heavë, roll̈, pitcḧ)`, (m/s², rad/s², rad/s²).
    pub q_ddot: Vector3<f64>,
}

/// A trajectory of the platform.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Trajectory {
    /// The file it came from (empty when built in memory).
    pub path: PathBuf,
    /// Samples, strictly increasing in time.
    pub rows: Vec<TrajectoryRow>,
    /// Where the derivatives come from.
    pub derivatives: DerivativeSource,
}

/// The dynamics at one sample.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Sample {
    /// The input row.
    pub row: TrajectoryRow,
    /// Lengths, rates, forces, powers.
    pub dynamics: Dynamics,
    /// Condition number of the homogenised actuator Jacobian.
    pub condition_number: f64,
    /// The first limit this sample exceeds, if any.
    pub violation: Option<Violation>,
}

/// What one actuator needs over a trajectory.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, serde::Deserialize)]
pub struct LegNeeds {
    /// Shortest length, m.
    pub stroke_min_m: f64,
    /// Longest length, m.
    pub stroke_max_m: f64,
    /// Peak `|l̇|`, m/s.
    pub velocity_peak_mps: f64,
    /// Peak `|l̈|`, m/s².
    pub accel_peak_mps2: f64,
    /// Most negative force, N.
    pub force_min_n: f64,
    /// Largest force, N.
    pub force_max_n: f64,
    /// Largest power delivered `F l̇`, W.
    pub power_max_w: f64,
    /// Most negative power (absorbed), W.
    pub power_min_w: f64,
    /// Revolute angle range, rad.
    pub theta_min_rad: f64,
    /// Revolute angle range, rad.
    pub theta_max_rad: f64,
    /// Slider range, m.
    pub slider_min_m: f64,
    /// Slider range, m.
    pub slider_max_m: f64,
}

/// One exceeded limit at one sample.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct SampleViolation {
    /// CSV line of the sample.
    pub line: u64,
    /// Time, s.
    pub t_s: f64,
    /// What is exceeded.
    pub violation: Violation,
}

/// The workspace needs and actuator force envelopes of a trajectory.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Needs {
    /// Samples.
    pub samples: usize,
    /// Per actuator.
    pub legs: [LegNeeds; 3],
    /// Largest condition number met.
    pub condition_max: f64,
    /// Every exceeded limit, in time order.
    pub violations: Vec<SampleViolation>,
}

/// Reads a trajectory CSV. Required columns: `t_s, heave_m, roll_rad, pitch_rad`; the six
/// derivative columns are all present or all absent (then derived with a
/// `half_window`-sample smoothing differentiator, see [`DerivativeSource::Derived`]).
///
/// # Errors
/// [`PlatformError::TrajectoryRead`] (I/O, CSV syntax), [`PlatformError::MissingColumn`]
/// (also when only some derivative columns are given), [`PlatformError::BadValue`] (row,
/// column, text), [`PlatformError::NonMonotonicTime`], [`PlatformError::TooShort`].
pub fn read_trajectory_csv(path: &Path, half_window: usize) -> Result<Trajectory> {
    let mut reader = NumericReader::open(path).map_err(|e| table_error(path, e))?;
    let columns = TrajectoryColumns::find(&reader, path)?;
    let rows = read_rows(&mut reader, &columns, path)?;
    if rows.is_empty() {
        return Err(PlatformError::TooShort {
            path: path.to_path_buf(),
            rows: 0,
            needed: 1,
        });
    }
    let mut trajectory = Trajectory {
        path: path.to_path_buf(),
        rows,
        derivatives: DerivativeSource::Given,
    };
    if columns.rates.is_none() {
        trajectory.derive(half_window)?;
    }
    Ok(trajectory)
}

/// A table error of a trajectory file as the platform layer words it.
fn table_error(path: &Path, e: TableError) -> PlatformError {
    let message = match e {
        TableError::Io { source, .. } => format!("cannot read trajectory: {source}"),
        TableError::NotFinite {
            line, column, text, ..
        }
        | TableError::NotANumber {
            line, column, text, ..
        } => {
            return PlatformError::BadValue {
                path: path.to_path_buf(),
                line,
                column,
                value: crate::text::quote(&text, 40),
            };
        }
        TableError::Header { message, .. } | TableError::Record { message, .. } => message,
        other => other.to_string(),
    };
    PlatformError::TrajectoryRead {
        path: path.to_path_buf(),
        message,
    }
}

/// Where a trajectory file's columns are: the pose always, the six derivatives all or
/// none.
struct TrajectoryColumns {
    pose: [usize; 4],
    rates: Option<[usize; 6]>,
}

impl TrajectoryColumns {
    fn find<R: std::io::Read>(reader: &NumericReader<R>, path: &Path) -> Result<Self> {
        let missing = |column: &str, hint: &str| PlatformError::MissingColumn {
            path: path.to_path_buf(),
            column: column.to_string(),
            hint: hint.to_string(),
        };
        let mut pose = [0; 4];
        for (slot, name) in pose.iter_mut().zip(POSE_COLUMNS) {
            *slot = reader.column(name).ok_or_else(|| {
                missing(
                    name,
                    "a trajectory needs t_s, heave_m, roll_rad and pitch_rad",
                )
            })?;
        }
        let found = RATE_COLUMNS.map(|n| reader.column(n));
        if let [Some(a), Some(b), Some(c), Some(d), Some(e), Some(f)] = found {
            return Ok(TrajectoryColumns {
                pose,
                rates: Some([a, b, c, d, e, f]),
            });
        }
        if let Some(k) = found.iter().position(Option::is_none)
            && found.iter().any(Option::is_some)
        {
            return Err(missing(
                RATE_COLUMNS[k],
                "give all six derivative columns or none (then they are derived)",
            ));
        }
        Ok(TrajectoryColumns { pose, rates: None })
    }
}

/// The rows of a trajectory file, in strictly increasing time.
fn read_rows<R: std::io::Read>(
    reader: &mut NumericReader<R>,
    columns: &TrajectoryColumns,
    path: &Path,
) -> Result<Vec<TrajectoryRow>> {
    let mut rows = Vec::new();
    while let Some(row) = reader.next_row().map_err(|e| table_error(path, e))? {
        let line = row.line();
        let value = |idx: usize| row.finite(idx).map_err(|e| table_error(path, e));
        let mut pose = [0.0; 4];
        for (v, &idx) in pose.iter_mut().zip(&columns.pose) {
            *v = value(idx)?;
        }
        let mut rates = [0.0; 6];
        for (v, &idx) in rates.iter_mut().zip(columns.rates.iter().flatten()) {
            *v = value(idx)?;
        }
        if let Some(prev) = rows.last().map(|r: &TrajectoryRow| r.t_s)
            && pose[0] <= prev
        {
            return Err(PlatformError::NonMonotonicTime {
                path: path.to_path_buf(),
                line,
                t_s: pose[0],
                previous_s: prev,
            });
        }
        rows.push(TrajectoryRow {
            line,
            t_s: pose[0],
            heave_m: pose[1],
            roll_rad: pose[2],
            pitch_rad: pose[3],
            q_dot: Vector3::new(rates[0], rates[1], rates[2]),
            q_ddot: Vector3::new(rates[3], rates[4], rates[5]),
        });
    }
    Ok(rows)
}

impl Trajectory {
    /// Overwrites every row's `q_dot` and `q_ddot` with derivatives of the pose columns by
    /// a local quartic least-squares fit over `2 half_window + 1` samples (at the ends the
    /// window is shifted inwards), and records it in `derivatives`. A quartic rather than
    /// the usual quadratic keeps the second derivative's bias at `O(T⁴)` for a window of
    /// length `T`: for a 0.5 Hz sine at 50 Hz with 11 samples the error is 1.5e-5 of the
    /// amplitude inside and 8e-4 at the ends (a cubic gives 8e-3 and 4e-2).
    ///
    /// With `τ = (t - t_k)/s` and the fit `p(τ) = c0 + c1 τ + … + c4 τ⁴`:
    /// `ẋ(t_k) = c1/s`, `ẍ(t_k) = 2 c2/s²` (Savitzky & Golay, Anal. Chem. 36, 1964, on
    /// the actual time stamps, so uneven sampling is handled).
    ///
    /// # Errors
    /// [`PlatformError::TooShort`] with fewer than `max(2 half_window + 1, 5)` rows, or
    /// `half_window < 2`.
    pub fn derive(&mut self, half_window: usize) -> Result<()> {
        let needed = (2 * half_window + 1).max(5);
        if self.rows.len() < needed || half_window < 2 {
            return Err(PlatformError::TooShort {
                path: self.path.clone(),
                rows: self.rows.len(),
                needed,
            });
        }
        let n = self.rows.len();
        let mut derived = Vec::with_capacity(n);
        for k in 0..n {
            let lo = k.saturating_sub(half_window).min(n - needed);
            let window = &self.rows[lo..lo + needed];
            derived.push(local_quartic(window, self.rows[k].t_s));
        }
        for (row, (q_dot, q_ddot)) in self.rows.iter_mut().zip(derived) {
            row.q_dot = q_dot;
            row.q_ddot = q_ddot;
        }
        self.derivatives = DerivativeSource::Derived { half_window };
        Ok(())
    }
}

/// First and second derivatives at `t0` of quartics fitted to the window's heave, roll and
/// pitch.
fn local_quartic(window: &[TrajectoryRow], t0: f64) -> (Vector3<f64>, Vector3<f64>) {
    let first = window.first().map_or(t0, |r| r.t_s);
    let last = window.last().map_or(t0, |r| r.t_s);
    // Scale time to about [-1, 1] so the normal equations stay well conditioned.
    let s = (0.5 * (last - first)).max(f64::MIN_POSITIVE);
    let mut ata = SMatrix::<f64, 5, 5>::zeros();
    let mut aty = [SVector::<f64, 5>::zeros(); 3];
    for r in window {
        let tau = (r.t_s - t0) / s;
        let tau2 = tau * tau;
        let basis = SVector::<f64, 5>::from([1.0, tau, tau2, tau2 * tau, tau2 * tau2]);
        ata += basis * basis.transpose();
        for (acc, y) in aty.iter_mut().zip([r.heave_m, r.roll_rad, r.pitch_rad]) {
            *acc += basis * y;
        }
    }
    // Distinct times (checked at reading) make the Gram matrix positive definite.
    let chol = ata.cholesky();
    let mut q_dot = Vector3::zeros();
    let mut q_ddot = Vector3::zeros();
    if let Some(chol) = chol {
        for (k, rhs) in aty.iter().enumerate() {
            let c = chol.solve(rhs);
            q_dot[k] = c[1] / s;
            q_ddot[k] = 2.0 * c[2] / (s * s);
        }
    }
    (q_dot, q_ddot)
}

impl Platform {
    /// Runs the inverse dynamics along a trajectory, overwriting `out` (its allocation is
    /// reused) with one [`Sample`] per row.
    ///
    /// # Errors
    /// [`PlatformError::AtSample`] naming the file, line and time of the first sample whose
    /// pose is singular or impossible.
    pub fn run_trajectory(
        &self,
        trajectory: &Trajectory,
        wrench: Option<&Wrench>,
        out: &mut Vec<Sample>,
    ) -> Result<()> {
        out.clear();
        out.reserve(trajectory.rows.len());
        let mut violations = Vec::new();
        for row in &trajectory.rows {
            let at_sample = |source: PlatformError| PlatformError::AtSample {
                path: trajectory.path.clone(),
                line: row.line,
                t_s: row.t_s,
                source: Box::new(source),
            };
            let pose = self.pose_from_heave(row.heave_m, row.roll_rad, row.pitch_rad);
            let ik = self.inverse_kinematics(&pose).map_err(at_sample)?;
            let dynamics = self
                .inverse_dynamics_at(&ik, &row.q_dot, &row.q_ddot, wrench)
                .map_err(at_sample)?;
            violations.clear();
            self.dynamics_violations(&dynamics.legs, &mut violations);
            out.push(Sample {
                row: *row,
                dynamics,
                condition_number: ik.condition_number,
                violation: violations.first().copied(),
            });
        }
        Ok(())
    }

    /// The workspace needs of samples from [`Platform::run_trajectory`]: per actuator the
    /// ranges and peaks, and every exceeded limit per sample.
    pub fn needs(&self, samples: &[Sample]) -> Needs {
        let inf = f64::INFINITY;
        let mut legs = [LegNeeds {
            stroke_min_m: inf,
            stroke_max_m: -inf,
            velocity_peak_mps: 0.0,
            accel_peak_mps2: 0.0,
            force_min_n: inf,
            force_max_n: -inf,
            power_max_w: -inf,
            power_min_w: inf,
            theta_min_rad: inf,
            theta_max_rad: -inf,
            slider_min_m: inf,
            slider_max_m: -inf,
        }; 3];
        let mut condition_max: f64 = 0.0;
        let mut violations = Vec::new();
        let mut buffer = Vec::new();
        for s in samples {
            for (n, d) in legs.iter_mut().zip(&s.dynamics.legs) {
                n.stroke_min_m = n.stroke_min_m.min(d.length_m);
                n.stroke_max_m = n.stroke_max_m.max(d.length_m);
                n.velocity_peak_mps = n.velocity_peak_mps.max(d.velocity_mps.abs());
                n.accel_peak_mps2 = n.accel_peak_mps2.max(d.accel_mps2.abs());
                n.force_min_n = n.force_min_n.min(d.force_n);
                n.force_max_n = n.force_max_n.max(d.force_n);
                n.power_max_w = n.power_max_w.max(d.power_w);
                n.power_min_w = n.power_min_w.min(d.power_w);
                n.theta_min_rad = n.theta_min_rad.min(d.theta_rad);
                n.theta_max_rad = n.theta_max_rad.max(d.theta_rad);
                n.slider_min_m = n.slider_min_m.min(d.slider_m);
                n.slider_max_m = n.slider_max_m.max(d.slider_m);
            }
            condition_max = condition_max.max(s.condition_number);
            buffer.clear();
            self.dynamics_violations(&s.dynamics.legs, &mut buffer);
            violations.extend(buffer.iter().map(|&violation| SampleViolation {
                line: s.row.line,
                t_s: s.row.t_s,
                violation,
            }));
        }
        Needs {
            samples: samples.len(),
            legs,
            condition_max,
            violations,
        }
    }
}

/// Writes samples as CSV: `t_s, heave_m, roll_rad, pitch_rad`, then per leg i = 1..3
/// `length{i}_m, velocity{i}_mps, accel{i}_mps2, force{i}_n, power{i}_w, theta{i}_rad,
/// slider{i}_m`, then `condition_number, violation` (the first exceeded limit, or empty),
/// then `valid` (1, or 0 where `valid[k]` says the sample's motion is spoilt by an input
/// fault; all 1 without `valid`).
///
/// # Errors
/// [`PlatformError::TrajectoryRead`] naming the output file when it cannot be written.
pub fn write_samples_csv(path: &Path, samples: &[Sample], valid: Option<&[bool]>) -> Result<()> {
    let err = |e: TableError| PlatformError::TrajectoryRead {
        path: path.to_path_buf(),
        message: match e {
            TableError::Io { source, .. } => format!("cannot write output: {source}"),
            other => format!("cannot write output: {other}"),
        },
    };
    let mut writer = NumericWriter::create(path).map_err(err)?;
    writer.header(sample_columns()).map_err(err)?;
    let mut fields: Vec<f64> = Vec::with_capacity(4 + 21 + 1);
    for (k, s) in samples.iter().enumerate() {
        fields.clear();
        let r = &s.row;
        fields.extend([r.t_s, r.heave_m, r.roll_rad, r.pitch_rad]);
        for (_, _, get) in LEG_COLUMNS {
            fields.extend(s.dynamics.legs.iter().map(get));
        }
        fields.push(s.condition_number);
        writer.numbers(fields.iter().copied()).map_err(err)?;
        let violation = s.violation.map_or(String::new(), |v| v.to_string());
        writer.text(&violation).map_err(err)?;
        let ok = valid.is_none_or(|v| v.get(k).copied().unwrap_or(true));
        writer.text(if ok { "1" } else { "0" }).map_err(err)?;
        writer.end_row().map_err(err)?;
    }
    writer.finish().map_err(err)
}

/// A leg quantity of the sample tables: its column group, its unit and its value.
pub type LegColumn = (&'static str, Unit, fn(&LegDynamics) -> f64);

/// The leg quantities of the sample tables, in column order; each is three columns
/// ([`leg_column_names`]).
pub const LEG_COLUMNS: [LegColumn; 7] = [
    ("length", Unit::Metre, |d| d.length_m),
    ("velocity", Unit::MetrePerSecond, |d| d.velocity_mps),
    ("accel", Unit::MetrePerSecond2, |d| d.accel_mps2),
    ("force", Unit::Newton, |d| d.force_n),
    ("power", Unit::Watt, |d| d.power_w),
    ("theta", Unit::Rad, |d| d.theta_rad),
    ("slider", Unit::Metre, |d| d.slider_m),
];

/// The three columns of a leg quantity, `{group}{leg}_{unit suffix}` (`length1_m`).
pub fn leg_column_names(group: &str, unit: Unit) -> impl Iterator<Item = String> + '_ {
    let suffix = unit.suffix().map_or(String::new(), |s| format!("_{s}"));
    (1..=3).map(move |i| format!("{group}{i}{suffix}"))
}

/// The header of [`write_samples_csv`].
fn sample_columns() -> Vec<String> {
    let mut header: Vec<String> = POSE_COLUMNS.iter().map(|s| s.to_string()).collect();
    for (group, unit, _) in LEG_COLUMNS {
        header.extend(leg_column_names(group, unit));
    }
    header.extend([
        "condition_number".to_string(),
        "violation".to_string(),
        "valid".to_string(),
    ]);
    header
}

/// Builds an in-memory trajectory (no file) from rows, for callers that compute poses.
impl From<Vec<TrajectoryRow>> for Trajectory {
    fn from(rows: Vec<TrajectoryRow>) -> Self {
        Trajectory {
            path: PathBuf::new(),
            rows,
            derivatives: DerivativeSource::Given,
        }
    }
}

/// The pose of a row on `platform`.
impl TrajectoryRow {
    /// The row's pose (`h = h0 + heave`).
    pub fn pose(&self, platform: &Platform) -> Pose {
        platform.pose_from_heave(self.heave_m, self.roll_rad, self.pitch_rad)
    }
}

impl fmt::Display for Needs {
    /// Per-actuator needs, then the number of exceeded limits and the first ten.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        writeln!(
            f,
            "{} samples; largest condition number {:.3}",
            self.samples, self.condition_max
        )?;
        writeln!(
            f,
            "leg  stroke_min_m stroke_max_m  |v|max_mps |a|max_mps2  force_min_n  force_max_n  power_max_w  power_min_w"
        )?;
        for (i, n) in self.legs.iter().enumerate() {
            writeln!(
                f,
                "{:>3} {:>13.4} {:>12.4} {:>11.4} {:>11.4} {:>12.1} {:>12.1} {:>12.1} {:>12.1}",
                i + 1,
                n.stroke_min_m,
                n.stroke_max_m,
                n.velocity_peak_mps,
                n.accel_peak_mps2,
                n.force_min_n,
                n.force_max_n,
                n.power_max_w,
                n.power_min_w
            )?;
        }
        write!(f, "{} limit violations", self.violations.len())?;
        for v in self.violations.iter().take(10) {
            write!(f, "\n  line {} (t = {} s): {}", v.line, v.t_s, v.violation)?;
        }
        Ok(())
    }
}
