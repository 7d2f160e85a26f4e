//! Ingest: whatever the logger wrote (CSV, MCAP with ROS 2 or JSON messages, NMEA 0183)
//! becomes one polars frame per trial in the canonical channels, SI units and FLU axes of
//! `conventions.md`, on one uniform time base, with per-channel metadata and a quality
//! report. Filtering, integration and lever arms are later stages' jobs; this layer only
//! converts, aligns and reports, and drops nothing without a finding.
//!
//! ```
//! use seakeep::ingest::{TrialSpec, load};
//! let dir = std::env::temp_dir().join("seakeep-ingest-doctest");
//! std::fs::create_dir_all(&dir).unwrap();
//! // An FRD accelerometer at rest reads -1 g on z; after ingest it is +g, FLU.
//! let csv: String = (0..50).map(|i| format!("{},0,0,-1\n", i * 10)).collect();
//! std::fs::write(dir.join("imu.csv"), format!("t_ms,ax,ay,az\n{csv}")).unwrap();
//! std::fs::write(dir.join("trial.toml"), r#"
//! id = "rest"
//! [[source]]
//! path = "imu.csv"
//! format = "csv"
//! frame = "FRD"
//! time = { column = "t_ms", unit = "ms" }
//! channels.accel_z = { column = "az", unit = "g" }
//! "#).unwrap();
//! let trial = load(&TrialSpec::from_path(dir.join("trial.toml")).unwrap()).unwrap();
//! assert!((trial.fs_hz() - 100.0).abs() < 1e-9);
//! assert!((trial.channel("accel_z").unwrap()[0] - 9.80665).abs() < 1e-12);
//! ```

pub mod align;
pub mod campaign;
pub mod csv;
pub mod inspect;
mod load;
pub mod mcap;
pub mod nmea;
pub mod numeric_csv;
mod output;
pub mod quality;
mod raw;
mod report;
pub mod ros2;
pub mod source;
pub mod trial;
pub mod units;

use std::collections::BTreeMap;
use std::path::PathBuf;

use polars::prelude::DataFrame;
use serde::Serialize;

pub use campaign::{Campaign, CampaignEntry, Run, UnreadableRun};
pub use load::{EPOCH_THRESHOLD_S, load};
pub use output::write_frame;
pub use quality::{Finding, FindingKind, QualityReport, Severity, SourceSummary};
pub(crate) use raw::{RawChannel, RawSource, Records, RowLabel};
pub use source::{Format, SourceSpec};
pub use trial::{QualitySettings, TrialSpec};
pub use units::{Frame, Unit};

/// Errors of the ingest layer. Problems inside a log that leave the rest usable are not
/// errors but [`Finding`]s of the quality report.
#[derive(Debug, thiserror::Error)]
pub enum IngestError {
    /// A file could not be opened or read.
    // The OS error is in the message, not a `#[source]`: a source would print twice
    // under anyhow's `{:#}`, and summaries keep only the message.
    #[error("{}: cannot read: {error}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// What the operating system said.
        error: std::io::Error,
    },

    /// Bad TOML, an unknown key or a wrong type in a trial or campaign file.
    #[error("{}: {message}", path.display())]
    Toml {
        /// The file.
        path: PathBuf,
        /// The parser's message, naming the key and line.
        message: String,
    },
    /// A value of a trial file that parses but is invalid.
    #[error("{}: `{key}` = {value}: {problem}; hint: {hint}", path.display())]
    Spec {
        /// The file.
        path: PathBuf,
        /// The key (`source[0].channels.accel_x.unit`).
        key: String,
        /// Its value.
        value: String,
        /// What is wrong.
        problem: String,
        /// What would be valid.
        hint: String,
    },
    /// A log that cannot be read as its format at all (not an MCAP, not a CSV).
    #[error("{}: {message}; hint: {hint}", path.display())]
    Read {
        /// The file.
        path: PathBuf,
        /// What is wrong.
        message: String,
        /// What to check.
        hint: String,
    },
    /// The time-base source yielded too few usable records.
    #[error("{}: {records} usable records, need at least 2 for a time base; hint: {hint}", path.display())]
    NoData {
        /// The file.
        path: PathBuf,
        /// Records left after the checks.
        records: usize,
        /// What to check.
        hint: String,
    },
    /// The frame could not be written.
    #[error("{}: cannot write: {message}; hint: {hint}", path.display())]
    Write {
        /// The file.
        path: PathBuf,
        /// What went wrong.
        message: String,
        /// What to check.
        hint: String,
    },
}

/// Where one channel of the frame came from and what was done to it.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ChannelMeta {
    /// Source file.
    pub file: PathBuf,
    /// Its format.
    pub format: Format,
    /// Column, field or sentence.
    pub source: String,
    /// Unit in the file.
    pub unit: Unit,
    /// Factor applied to reach the canonical unit.
    pub scale: f64,
    /// Axes of the source.
    pub frame: Frame,
    /// Sign applied to reach FLU (−1 for FRD y, z, pitch, yaw, heave).
    pub frame_sign: f64,
    /// Sensor position from the reference point, FLU, m (for the lever-arm stage).
    pub position_m: [f64; 3],
    /// The source's own rate (median interval), Hz.
    pub original_rate_hz: f64,
    /// Where its times came from.
    pub time_source: String,
    /// Whether it was interpolated onto the time base.
    pub interpolated: bool,
    /// Its first and last sample, s since the trial's start.
    pub coverage_s: [f64; 2],
}

/// Trial-level metadata of an ingested trial.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct IngestMeta {
    /// Trial id.
    pub trial_id: String,
    /// Sample rate of the time base, Hz.
    pub fs_hz: f64,
    /// File whose stamps define the time base (the first IMU source).
    pub time_base_file: PathBuf,
    /// Source time of `t = 0`, s (Unix epoch when the sources carry absolute time).
    pub origin_s: f64,
    /// `t = 0` as an RFC 3339 UTC time, when the sources carry absolute time.
    pub start_utc: Option<String>,
    /// Per canonical channel.
    pub channels: BTreeMap<String, ChannelMeta>,
}

/// An ingested trial: the canonical frame, its metadata and its quality report.
#[derive(Debug, Clone)]
pub struct Ingested {
    /// Column `t` (s since the start, uniform) and the canonical channels present (f64,
    /// SI, FLU; NaN where a channel has no valid sample).
    pub frame: DataFrame,
    /// Where each channel came from.
    pub meta: IngestMeta,
    /// What the checks found.
    pub quality: QualityReport,
}

/// Refuses a log that is not a regular file (a device such as `/dev/zero`, a FIFO, a
/// directory): readers take a file whole or map it, and a stream has no end to read to.
pub(crate) fn check_regular_file(path: &std::path::Path) -> Result<(), IngestError> {
    let meta = std::fs::metadata(path).map_err(|error| IngestError::Io {
        path: path.to_path_buf(),
        error,
    })?;
    if meta.is_file() {
        return Ok(());
    }
    let what = if meta.is_dir() {
        "a directory"
    } else {
        "not a regular file (a device, FIFO or socket)"
    };
    Err(IngestError::Read {
        path: path.to_path_buf(),
        message: format!("{what}: a log is read whole, and a stream has no end"),
        hint: "record the stream to a file and name that file".into(),
    })
}

impl Ingested {
    /// Values of a column (`t` or a canonical channel), or `None` when absent.
    pub fn channel(&self, name: &str) -> Option<&[f64]> {
        self.frame.column(name).ok()?.f64().ok()?.cont_slice().ok()
    }

    /// The time column, s.
    pub fn t_s(&self) -> &[f64] {
        self.channel("t").unwrap_or(&[])
    }

    /// Sample rate of the time base, Hz.
    pub fn fs_hz(&self) -> f64 {
        self.meta.fs_hz
    }

    /// Where a channel came from: file, unit, frame, sensor position (FLU, m, from the
    /// reference point), original rate; `None` when absent.
    pub fn meta(&self, name: &str) -> Option<&ChannelMeta> {
        self.meta.channels.get(name)
    }

    /// Names of the canonical channels present, in frame order (without `t`).
    pub fn channel_names(&self) -> Vec<String> {
        self.frame
            .get_column_names()
            .into_iter()
            .map(|n| n.to_string())
            .filter(|n| n != "t")
            .collect()
    }
}
