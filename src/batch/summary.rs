//! The per-run summary (`summary.json`): what later tools and the campaign report read.
//! Its schema is written down in `trials/SUMMARY.md`; bump [`SCHEMA`] when it changes.

use serde::{Deserialize, Serialize};

use crate::checks::{ChannelStats, CheckResult, ImpactStats, Status};
use crate::ingest::QualityReport;
use crate::ingest::trial::Conditions;
use crate::motion::MotionInfo;
use crate::motion::validity::{FaultEffect, HeaveCoverage};
use crate::platform::{LegNeeds, Unreachable, ViolationSpan};
use crate::washout::RunAnalysis;

/// Schema id written in every summary.
pub const SCHEMA: &str = "seakeep.run-summary/3";

/// Everything one run produced, except the time series.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RunSummary {
    /// [`SCHEMA`].
    pub schema: String,
    /// The seakeep version that wrote it.
    pub seakeep_version: String,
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
    /// What of the motion can be stood behind: edges, input faults, heave coverage.
    pub validity: ValiditySummary,
    /// The requirement checks.
    pub checks: Vec<CheckResult>,
    /// `fail` when a check fails, else `inconclusive` when one is, else `pass`.
    pub verdict: Status,
    /// The platform stage.
    pub platform: PlatformSummary,
    /// The washout analysis (`null` when it did not run): fits raw, or only washed out,
    /// with which parameters, fidelity and margins.
    pub washout: Option<RunAnalysis>,
    /// The ingest quality report.
    pub quality: QualityReport,
}

/// A run's verdict: the checks' statuses combined.
pub type Verdict = Status;

/// What of a run's motion is valid (`summary.json`'s `validity`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ValiditySummary {
    /// The statistics window, s from the start: `[start, end)`; outside it, filter and
    /// integration transients.
    pub window_s: [f64; 2],
    /// Input faults and the heave samples they spoil.
    pub heave_faults: FaultEffect,
    /// Input faults and the roll/pitch samples they spoil.
    pub attitude_faults: FaultEffect,
    /// How much of the heave the band observes.
    pub heave_coverage: HeaveCoverage,
    /// Fraction of the window where every channel is valid.
    pub valid_fraction: f64,
}

/// Statistics of one channel.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct NamedStats {
    /// Channel name (`heave`, `roll`, ..., `a_up`).
    pub channel: String,
    /// SI unit.
    pub unit: crate::ingest::units::Unit,
    /// The statistics.
    #[serde(flatten)]
    pub stats: ChannelStats,
}

/// How the run was processed.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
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
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PlatformSummary {
    /// Samples solved (inside the reach).
    pub samples: usize,
    /// Solved samples left out of the envelopes because an input fault spoils their
    /// motion (see `validity`).
    pub invalid_samples: usize,
    /// Per actuator: stroke range, peak velocity/acceleration, force and power envelopes.
    pub legs: Option<[LegNeeds; 3]>,
    /// Largest condition number of the actuator Jacobian.
    pub condition_max: f64,
    /// Exceeded limits, in spans.
    pub violations: Vec<ViolationSpan>,
    /// Poses outside the mechanism's reach, in spans; left out of every envelope.
    pub unreachable: Vec<Unreachable>,
    /// Samples outside the reach (the sum over `unreachable`).
    pub unreachable_samples: usize,
    /// Time outside the reach, s (`unreachable_samples / fs`).
    pub unreachable_s: f64,
    /// Fraction of the run's samples inside the reach (1 when the stage did not run).
    pub reachable_fraction: f64,
    /// No violation and nothing unreachable; `None` (JSON `null`) when the platform stage
    /// did not run, which says nothing about the fit.
    pub fits: Option<bool>,
}
