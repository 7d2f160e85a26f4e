//! The per-run summary (`summary.json`): what later tools and the campaign report read.
//! Its schema is written down in `trials/SUMMARY.md`; bump [`SCHEMA`] when it changes.

use serde::Serialize;

use crate::checks::{ChannelStats, CheckResult, ImpactStats};
use crate::ingest::QualityReport;
use crate::ingest::trial::Conditions;
use crate::motion::MotionInfo;
use crate::platform::{LegNeeds, Unreachable, ViolationSpan};
use crate::washout::RunAnalysis;

/// Schema id written in every summary.
pub const SCHEMA: &str = "seakeep.run-summary/2";

/// Everything one run produced, except the time series.
#[derive(Debug, Clone, Serialize)]
pub struct RunSummary {
    /// [`SCHEMA`].
    pub schema: &'static str,
    /// The seakeep version that wrote it.
    pub seakeep_version: &'static str,
    /// Trial id.
    pub id: String,
    /// The trial file, when it came from one.
    pub trial_file: Option<String>,
    /// Trial date.
    pub date: Option<String>,
    /// Sea state, speed, heading.
    pub conditions: Conditions,
    /// Hash of the inputs (files' bytes) and parameters that produced this summary.
    pub input_hash: String,
    /// Sample rate, Hz.
    pub fs_hz: f64,
    /// Samples.
    pub samples: usize,
    /// Duration, s.
    pub duration_s: f64,
    /// Methods and parameters.
    pub methods: Methods,
    /// Statistics per motion channel (SI units: m, m/s, m/s², rad, rad/s, rad/s²) and of
    /// the world-vertical acceleration `a_up`.
    pub stats: Vec<NamedStats>,
    /// Impact statistics of the vertical acceleration.
    pub impacts: Option<ImpactStats>,
    /// The requirement checks.
    pub checks: Vec<CheckResult>,
    /// `pass` when every check passes, else `fail`.
    pub verdict: Verdict,
    /// The platform stage.
    pub platform: PlatformSummary,
    /// The washout analysis (`null` when it did not run): fits raw, or only washed out,
    /// with which parameters, fidelity and margins.
    pub washout: Option<RunAnalysis>,
    /// The ingest quality report.
    pub quality: QualityReport,
}

/// Pass or fail.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Verdict {
    /// Every limit kept.
    Pass,
    /// At least one limit exceeded.
    Fail,
}

/// Statistics of one channel.
#[derive(Debug, Clone, Serialize)]
pub struct NamedStats {
    /// Channel name (`heave`, `roll`, ..., `a_up`).
    pub channel: String,
    /// SI unit.
    pub unit: &'static str,
    /// The statistics.
    #[serde(flatten)]
    pub stats: ChannelStats,
}

/// How the run was processed.
#[derive(Debug, Clone, Serialize)]
pub struct Methods {
    /// Motion reconstruction.
    pub motion: MotionInfo,
    /// Names of the heave filters of the chain.
    pub heave_filters: Vec<String>,
    /// The requirement set's name.
    pub requirements: String,
    /// The platform file (`built-in` for the spec's default without limits).
    pub platform: String,
    /// The washout spec's file, when the washout analysis ran.
    pub washout: Option<String>,
    /// Samples excluded at each end from statistics and checks (filter and window edges), s.
    pub edge_s: f64,
}

/// The platform's needs for this run.
#[derive(Debug, Clone, Serialize)]
pub struct PlatformSummary {
    /// Samples solved.
    pub samples: usize,
    /// Per actuator: stroke range, peak velocity/acceleration, force and power envelopes.
    pub legs: Option<[LegNeeds; 3]>,
    /// Largest condition number of the actuator Jacobian.
    pub condition_max: f64,
    /// Exceeded limits, in spans.
    pub violations: Vec<ViolationSpan>,
    /// Poses the platform cannot assemble, in spans.
    pub unreachable: Vec<Unreachable>,
    /// No violation and nothing unreachable.
    pub fits: bool,
}
