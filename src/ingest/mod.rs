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
pub mod csv;
pub mod inspect;
pub mod mcap;
pub mod nmea;
mod output;
pub mod quality;
pub mod ros2;
pub mod trial;
pub mod units;

use std::collections::BTreeMap;
use std::path::PathBuf;

use polars::prelude::{Column, DataFrame};
use serde::Serialize;

pub use output::write_frame;
pub use quality::{Finding, FindingKind, QualityReport, Severity, SourceSummary};
pub use trial::{Campaign, Format, QualitySettings, Run, SourceSpec, TrialSpec};
pub use units::{Frame, Unit};

/// Errors of the ingest layer. Problems inside a log that leave the rest usable are not
/// errors but [`Finding`]s of the quality report.
#[derive(Debug, thiserror::Error)]
pub enum IngestError {
    /// A file could not be opened or read.
    #[error("{}: cannot read: {source}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// What the operating system said.
        #[source]
        source: std::io::Error,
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

/// How records of a source are named in findings.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum RowLabel {
    /// CSV data rows; the value is the number of lines before the first data row.
    Csv(u64),
    /// Messages of one MCAP topic.
    Message,
    /// Lines of a text log.
    Line,
}

/// One channel as a reader produced it, in the source's unit and frame.
#[derive(Debug, Clone)]
pub(crate) struct RawChannel {
    /// Canonical name.
    pub name: String,
    /// Column, field or sentence it came from.
    pub source: String,
    /// Its unit.
    pub unit: Unit,
    /// Whether the reader already put it in FLU (NMEA heading → yaw).
    pub flu: bool,
    /// Values; NaN where not parsable.
    pub values: Vec<f64>,
    /// Indices (into `values`) the reader reported as parse errors.
    pub parse_failed: Vec<usize>,
}

/// One source as a reader produced it.
#[derive(Debug, Clone)]
pub(crate) struct RawSource {
    pub file: PathBuf,
    pub format: Format,
    /// Source time, s (epoch or relative), NaN where not parsable.
    pub t_s: Vec<f64>,
    /// Record index of each sample in the source.
    pub rows: Vec<u64>,
    pub channels: Vec<RawChannel>,
    /// Where the times came from.
    pub time_source: String,
    pub row_label: RowLabel,
    /// A declared uniform rate (CSV `rate_hz`), Hz.
    pub declared_rate_hz: Option<f64>,
}

impl RawSource {
    /// Human name of record `row` ("row 12 (line 14)", "message 3", "line 7").
    pub fn locate(&self, row: u64) -> String {
        match self.row_label {
            RowLabel::Csv(head) => format!("row {row} (line {})", row + head + 1),
            RowLabel::Message => format!("message {row}"),
            RowLabel::Line => format!("line {}", row + 1),
        }
    }

    /// Keeps the records where `keep` is true (parse-failure indices follow).
    pub fn retain(&mut self, keep: &[bool]) {
        fn filter<T: Copy>(v: &[T], keep: &[bool]) -> Vec<T> {
            v.iter().zip(keep).filter(|(_, k)| **k).map(|(x, _)| *x).collect()
        }
        let mut new_index = Vec::with_capacity(keep.len());
        let mut n = 0;
        for &k in keep {
            new_index.push(n);
            n += usize::from(k);
        }
        self.t_s = filter(&self.t_s, keep);
        self.rows = filter(&self.rows, keep);
        for ch in &mut self.channels {
            ch.values = filter(&ch.values, keep);
            ch.parse_failed = ch
                .parse_failed
                .iter()
                .filter(|&&i| keep.get(i).copied().unwrap_or(false))
                .map(|&i| new_index[i])
                .collect();
        }
    }

    /// Values of a channel.
    pub fn channel(&self, name: &str) -> Option<&[f64]> {
        self.channels.iter().find(|c| c.name == name).map(|c| c.values.as_slice())
    }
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
    pub unit: String,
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

/// Times at or above this are taken as Unix epoch seconds (1973-03-03); below as relative.
/// A source mixing the two with another cannot share its time base.
pub const EPOCH_THRESHOLD_S: f64 = 1e8;

fn read_source(spec: &SourceSpec, trial: &TrialSpec, out: &mut quality::Findings) -> Result<RawSource, IngestError> {
    match spec.format {
        Format::Csv => csv::read(spec, out),
        Format::Mcap => mcap::read(spec, out),
        Format::Nmea => nmea::read(spec, trial.date.as_deref(), out),
    }
}

/// Converts each channel to its canonical unit and to FLU, in place.
fn to_canonical(raw: &mut RawSource, spec: &SourceSpec) -> Vec<(f64, f64)> {
    raw.channels
        .iter_mut()
        .map(|ch| {
            let quantity = units::Quantity::of_channel(&ch.name).unwrap_or(units::Quantity::Code);
            let scale = ch.unit.factor_to_canonical(quantity).unwrap_or(1.0);
            let sign = if ch.flu { 1.0 } else { spec.frame.sign_to_flu(&ch.name) };
            let k = scale * sign;
            if k != 1.0 {
                for v in &mut ch.values {
                    *v *= k;
                }
            }
            (scale, sign)
        })
        .collect()
}

struct Prepared<'a> {
    spec: &'a SourceSpec,
    raw: RawSource,
    dt_s: Option<f64>,
    conversions: Vec<(f64, f64)>,
}

fn is_imu(raw: &RawSource) -> bool {
    raw.channels.iter().any(|c| c.name.starts_with("accel_") || c.name.starts_with("gyro_"))
}

/// Reads every source of a trial, converts it to canonical channels, checks it and puts it
/// on one time base (see the module doc).
///
/// The time base is the uniform grid fitted to the first source that has accelerometer or
/// gyro channels (else the first source); with timestamp jitter above
/// `quality.jitter_tolerance` periods that source is resampled and the report says so.
/// Other sources are interpolated linearly onto the grid inside their coverage only, NaN
/// outside it and inside their gaps.
///
/// # Errors
/// [`IngestError`] when a file cannot be read at all or the time-base source has fewer than
/// two usable records. Anything less is a finding in [`Ingested::quality`].
pub fn load(spec: &TrialSpec) -> Result<Ingested, IngestError> {
    let settings = &spec.quality;
    let mut out = quality::Findings::default();
    let mut prepared = Vec::with_capacity(spec.sources.len());
    for source in &spec.sources {
        let mut raw = read_source(source, spec, &mut out)?;
        let conversions = to_canonical(&mut raw, source);
        if let Some(off) = source.time_offset_s {
            raw.t_s.iter_mut().for_each(|t| *t += off);
        }
        let dt_s = quality::check_time(&mut raw, settings, &mut out);
        for ch in 0..raw.channels.len() {
            let mut values = std::mem::take(&mut raw.channels[ch].values);
            quality::check_channel(&raw, ch, &mut values, settings, &mut out);
            raw.channels[ch].values = values;
        }
        quality::check_stuck_gps(&raw, settings, &mut out);
        prepared.push(Prepared { spec: source, raw, dt_s, conversions });
    }

    let primary = prepared
        .iter()
        .position(|p| is_imu(&p.raw) && p.dt_s.is_some())
        .or_else(|| prepared.iter().position(|p| p.dt_s.is_some()));
    let Some(primary) = primary else {
        let p = &prepared[0];
        return Err(IngestError::NoData {
            path: p.raw.file.clone(),
            records: p.raw.t_s.len(),
            hint: "check the time column and the findings of `seakeep ingest --quality`".into(),
        });
    };
    let (base, idx) = {
        let p = &prepared[primary];
        let dt = p.raw.declared_rate_hz.map_or(p.dt_s.unwrap_or(1.0), |r| 1.0 / r);
        align::fit_time_base(&p.raw.t_s, dt, settings.jitter_tolerance)
    };
    let grid = base.times();
    let grid_abs: Vec<f64> = grid.iter().map(|g| g + base.origin_s).collect();
    let primary_file = prepared[primary].raw.file.clone();
    if base.resampled {
        out.add(
            Severity::Warning,
            FindingKind::Resampled,
            &primary_file,
            Some("t"),
            None,
            prepared[primary].raw.t_s.len() as u64,
            None,
            None,
            format!(
                "timestamp jitter {:.3e} s (max) exceeds the tolerance {:.3e} s ({} of the {:.6} s period): resampled onto a uniform grid by linear interpolation",
                base.jitter_max_s,
                settings.jitter_tolerance * base.dt_s,
                settings.jitter_tolerance,
                base.dt_s
            ),
        );
    }
    let primary_absolute = base.origin_s >= EPOCH_THRESHOLD_S;

    let mut columns: BTreeMap<String, Vec<f64>> = BTreeMap::new();
    let mut metas = BTreeMap::new();
    let mut summaries = Vec::new();
    for (k, p) in prepared.iter_mut().enumerate() {
        let raw = &mut p.raw;
        let n = raw.t_s.len();
        let rate_hz = p.dt_s.map_or(f64::NAN, |d| 1.0 / d);
        let (first, last) = match (raw.t_s.first(), raw.t_s.last()) {
            (Some(a), Some(b)) => (*a - base.origin_s, *b - base.origin_s),
            _ => (f64::NAN, f64::NAN),
        };
        summaries.push(SourceSummary {
            file: raw.file.clone(),
            format: raw.format.name().into(),
            records: n,
            rate_hz,
            t_start_s: first,
            t_end_s: last,
            time_source: raw.time_source.clone(),
            channels: raw.channels.iter().map(|c| c.name.clone()).collect(),
        });
        if k != primary && n > 0 && (raw.t_s[0] >= EPOCH_THRESHOLD_S) != primary_absolute {
            out.add(
                Severity::Error,
                FindingKind::TimeBase,
                &raw.file,
                Some("t"),
                Some(0),
                n as u64,
                None,
                None,
                format!(
                    "times start at {} s, {} while the time base ({}) is {}: channels not used",
                    raw.t_s[0],
                    if primary_absolute { "relative" } else { "absolute (epoch)" },
                    primary_file.display(),
                    if primary_absolute { "absolute (epoch)" } else { "relative" }
                ),
            );
            continue;
        }
        if k != primary && n > 0 && (last < 0.0 || first > grid.last().copied().unwrap_or(0.0)) {
            out.add(Severity::Error, FindingKind::Coverage, &raw.file, None, Some(0), n as u64, Some(raw.t_s[0]), Some(last - first), format!("covers {first:.3}..{last:.3} s, outside the time base 0..{:.3} s: its channels are all NaN; hint: time_offset_s", grid.last().copied().unwrap_or(0.0)));
        }
        for (c, ch) in raw.channels.iter_mut().enumerate() {
            if columns.contains_key(&ch.name) {
                let first_file = metas.get(&ch.name).map(|m: &ChannelMeta| m.file.display().to_string()).unwrap_or_default();
                out.add(Severity::Warning, FindingKind::Duplicate, &raw.file, Some(&ch.name), None, n as u64, None, None, format!("channel also read from {first_file}; this copy ignored"));
                continue;
            }
            let values = std::mem::take(&mut ch.values);
            let interpolated = k != primary || base.resampled;
            let col = if k == primary && !base.resampled {
                align::place(&values, &idx, base.len)
            } else {
                let max_interval = p.dt_s.map_or(f64::INFINITY, |d| settings.gap_factor * d);
                let wrap = match ch.name.as_str() {
                    "cog" => Some((0.0, std::f64::consts::TAU)),
                    "yaw" => Some((-std::f64::consts::PI, std::f64::consts::TAU)),
                    _ => None,
                };
                align::interpolate(&raw.t_s, &values, &grid_abs, max_interval, wrap)
            };
            let (scale, sign) = p.conversions[c];
            metas.insert(
                ch.name.clone(),
                ChannelMeta {
                    file: raw.file.clone(),
                    format: raw.format,
                    source: ch.source.clone(),
                    unit: ch.unit.name().into(),
                    scale,
                    frame: if ch.flu { Frame::Flu } else { p.spec.frame },
                    frame_sign: sign,
                    position_m: p.spec.position_m,
                    original_rate_hz: rate_hz,
                    time_source: raw.time_source.clone(),
                    interpolated,
                    coverage_s: [first, last],
                },
            );
            columns.insert(ch.name.clone(), col);
        }
    }

    let mut findings = out.finish();
    for f in &mut findings {
        if let Some(t) = f.t_start_s.as_mut() {
            *t -= base.origin_s;
        }
    }
    let mut frame_cols = Vec::with_capacity(columns.len() + 1);
    frame_cols.push(Column::new("t".into(), grid));
    for name in units::CANONICAL_CHANNELS {
        if let Some(v) = columns.remove(*name) {
            frame_cols.push(Column::new((*name).into(), v));
        }
    }
    let frame = DataFrame::new(base.len, frame_cols).map_err(|e| IngestError::Read {
        path: primary_file.clone(),
        message: format!("cannot build the frame: {e}"),
        hint: "this is a bug; please report it with the trial".into(),
    })?;
    let fs_hz = 1.0 / base.dt_s;
    let start_utc = primary_absolute.then(|| utc_string(base.origin_s)).flatten();
    let quality = QualityReport {
        trial_id: spec.id.clone(),
        fs_hz,
        duration_s: (base.len.saturating_sub(1)) as f64 * base.dt_s,
        samples: base.len,
        jitter_rms_s: base.jitter_rms_s,
        jitter_max_s: base.jitter_max_s,
        jitter_tolerance_s: settings.jitter_tolerance * base.dt_s,
        resampled: base.resampled,
        sources: summaries,
        findings,
    };
    Ok(Ingested {
        frame,
        meta: IngestMeta {
            trial_id: spec.id.clone(),
            fs_hz,
            time_base_file: primary_file,
            origin_s: base.origin_s,
            start_utc,
            channels: metas,
        },
        quality,
    })
}

/// RFC 3339 UTC of Unix time `t_s`.
fn utc_string(t_s: f64) -> Option<String> {
    let secs = t_s.floor();
    let nanos = ((t_s - secs) * 1e9).round().min(999_999_999.0) as u32;
    chrono::DateTime::from_timestamp(secs as i64, nanos).map(|d| d.to_rfc3339_opts(chrono::SecondsFormat::Micros, true))
}
