//! The quality report of a trial and its findings: what a check found, where (file,
//! channel, row, time), how bad, and the cap that keeps a badly broken log's report
//! readable. Running the checks is `quality`'s job.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use serde::Serialize;

/// How bad a finding is: an error marks data that were dropped or are wrong; a warning marks
/// data kept but suspect.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Severity {
    /// Data dropped, missing or wrong.
    Error,
    /// Data kept but suspect, or a fallback taken.
    Warning,
}

/// What a finding is about.
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, serde::Deserialize,
)]
#[serde(rename_all = "snake_case")]
pub enum FindingKind {
    /// An interval longer than `gap_factor` periods and at least [`GAP_MIN_MISSING`] samples.
    Gap,
    /// A few missing samples (fewer than [`GAP_MIN_MISSING`]).
    Dropout,
    /// A timestamp equal to the previous one; the record is dropped.
    DuplicateTime,
    /// Time going backwards; records are dropped until time passes the last good one.
    NonMonotonic,
    /// NaN values in the file.
    NanRun,
    /// Identical samples at the series' extreme: the sensor saturated.
    Clipped,
    /// A sample far from its rolling median, in robust sigmas.
    Spike,
    /// Values outside the channel's plausible range; set to NaN.
    OutOfRange,
    /// An NMEA sentence whose checksum does not match; dropped.
    BadChecksum,
    /// A value or record that could not be parsed; NaN or dropped.
    ParseError,
    /// A GPS position unchanged while the boat moves.
    Stuck,
    /// A mapped column, field or topic that the file lacks.
    Missing,
    /// A file that ends early (truncated MCAP).
    Truncated,
    /// A fallback time source (log time for missing header stamps).
    TimeSource,
    /// Sources whose time bases cannot be put together.
    TimeBase,
    /// A GPS record without a valid fix; position NaN.
    NoFix,
    /// A channel outside the time base's span: NaN there.
    Coverage,
    /// A channel given by two sources: the first wins.
    Duplicate,
    /// Timestamp jitter above tolerance: the IMU was resampled.
    Resampled,
    /// GNSS heights of one file on different datums (some GGA without a geoid
    /// separation): all kept above mean sea level.
    Datum,
}

/// One problem in one file, channel and row range.
#[derive(Debug, Clone, PartialEq, Serialize, serde::Deserialize)]
pub struct Finding {
    /// Error or warning.
    pub severity: Severity,
    /// What it is.
    pub kind: FindingKind,
    /// The file.
    pub file: PathBuf,
    /// The canonical channel (`t` for time), when it concerns one.
    pub channel: Option<String>,
    /// First affected record, 0-based: data row of a CSV (header excluded), message of the
    /// topic in an MCAP, line of an NMEA log.
    pub row: Option<u64>,
    /// Affected records.
    pub rows: u64,
    /// Start, s since the trial's start (source time until the report is finished).
    pub t_start_s: Option<f64>,
    /// Duration, s.
    pub duration_s: Option<f64>,
    /// What happened and what was done, naming values.
    pub message: String,
}

/// Most findings of one kind kept per file and channel; the rest are counted in one summary
/// finding so that a badly broken 10-million-row log still gives a readable report.
pub const MAX_FINDINGS_PER_KIND: usize = 50;

/// A gap of at least this many missing samples is a `gap`; fewer is a `dropout`.
pub const GAP_MIN_MISSING: u64 = 10;

/// What the cap counts by: file, channel, kind.
type FindingKey = (PathBuf, Option<String>, FindingKind);

/// Collects findings, capping each (file, channel, kind).
#[derive(Debug, Default)]
pub struct Findings {
    list: Vec<Finding>,
    /// Per key: severity, findings not listed, their records.
    overflow: BTreeMap<FindingKey, (Severity, u64, u64)>,
    counts: BTreeMap<FindingKey, usize>,
}

impl Findings {
    /// Adds a finding (or counts it, past the cap).
    pub fn push(&mut self, finding: Finding) {
        let key = (finding.file.clone(), finding.channel.clone(), finding.kind);
        let n = self.counts.entry(key.clone()).or_insert(0);
        *n += 1;
        if *n <= MAX_FINDINGS_PER_KIND {
            self.list.push(finding);
        } else {
            let e = self.overflow.entry(key).or_insert((finding.severity, 0, 0));
            e.1 += 1;
            e.2 += finding.rows;
        }
    }

    /// Starts an error finding of `kind` in `file`; [`NewFinding::message`] adds it.
    pub fn error(&mut self, kind: FindingKind, file: &Path) -> NewFinding<'_> {
        self.finding(Severity::Error, kind, file)
    }

    /// Starts a warning finding of `kind` in `file`; [`NewFinding::message`] adds it.
    pub fn warning(&mut self, kind: FindingKind, file: &Path) -> NewFinding<'_> {
        self.finding(Severity::Warning, kind, file)
    }

    /// Starts a finding of `severity` and `kind` in `file`, without channel, row, time or
    /// records until the builder's methods set them; [`NewFinding::message`] adds it.
    pub fn finding(
        &mut self,
        severity: Severity,
        kind: FindingKind,
        file: &Path,
    ) -> NewFinding<'_> {
        NewFinding {
            out: self,
            finding: Finding {
                severity,
                kind,
                file: file.to_path_buf(),
                channel: None,
                row: None,
                rows: 0,
                t_start_s: None,
                duration_s: None,
                message: String::new(),
            },
        }
    }

    /// Adds another collector's findings after this one's (caps counted over both).
    pub fn merge(&mut self, other: Findings) {
        for f in other.list {
            self.push(f);
        }
        for (key, (severity, n, rows)) in other.overflow {
            *self.counts.entry(key.clone()).or_insert(0) += n as usize;
            let e = self.overflow.entry(key).or_insert((severity, 0, 0));
            e.1 += n;
            e.2 += rows;
        }
    }

    /// Whether a finding of `kind` for `file` was added.
    pub fn contains(&self, file: &Path, kind: FindingKind) -> bool {
        self.counts.keys().any(|(f, _, k)| f == file && *k == kind)
    }

    /// All findings, summaries of capped kinds last.
    pub fn finish(mut self) -> Vec<Finding> {
        for ((file, channel, kind), (severity, n, rows)) in self.overflow {
            self.list.push(Finding {
                severity,
                kind,
                file,
                channel,
                row: None,
                rows,
                t_start_s: None,
                duration_s: None,
                message: format!("{n} more findings of this kind not listed ({rows} records)"),
            });
        }
        self.list
    }
}

/// A finding being built (from [`Findings::error`], [`Findings::warning`] or
/// [`Findings::finding`]): set what is known, then [`NewFinding::message`] adds it.
#[must_use = "a finding is added by `message`"]
pub struct NewFinding<'a> {
    out: &'a mut Findings,
    finding: Finding,
}

impl NewFinding<'_> {
    /// The canonical channel it concerns (`t` for time).
    pub fn channel(mut self, channel: &str) -> Self {
        self.finding.channel = Some(channel.to_string());
        self
    }

    /// Its first record, 0-based (see [`Finding::row`]).
    pub fn row(mut self, row: u64) -> Self {
        self.finding.row = Some(row);
        self
    }

    /// How many records it affects (default 0).
    pub fn rows(mut self, rows: u64) -> Self {
        self.finding.rows = rows;
        self
    }

    /// Its start, s, when known.
    pub fn t_start_s(mut self, t_start_s: Option<f64>) -> Self {
        self.finding.t_start_s = t_start_s;
        self
    }

    /// Its duration, s, when known.
    pub fn duration_s(mut self, duration_s: Option<f64>) -> Self {
        self.finding.duration_s = duration_s;
        self
    }

    /// Records `start..start + len` of `src` (`len` >= 1): the first record, their count,
    /// the first one's time and the span to the last one's.
    pub(crate) fn samples(self, src: &super::raw::RawSource, start: usize, len: usize) -> Self {
        let t = &src.t_s;
        self.row(src.rows.get(start))
            .rows(len as u64)
            .t_start_s(Some(t[start]))
            .duration_s(Some(t[start + len - 1] - t[start]))
    }

    /// What happened and what was done: adds the finding (or counts it, past the cap).
    pub fn message(mut self, message: impl Into<String>) {
        self.finding.message = message.into();
        self.out.push(self.finding);
    }
}

/// One source as the report summarises it.
#[derive(Debug, Clone, PartialEq, Serialize, serde::Deserialize)]
pub struct SourceSummary {
    /// The file.
    pub file: PathBuf,
    /// `csv`, `mcap` or `nmea`.
    pub format: String,
    /// Records kept.
    pub records: usize,
    /// Nominal rate (median interval), Hz.
    pub rate_hz: f64,
    /// First and last kept time, s since the trial's start.
    pub t_start_s: f64,
    /// Last kept time, s since the trial's start.
    pub t_end_s: f64,
    /// Where times came from (`column time [ms]`, `header.stamp`, `log_time`, ...).
    pub time_source: String,
    /// Canonical channels read.
    pub channels: Vec<String>,
}

/// The quality report of one trial.
#[derive(Debug, Clone, PartialEq, Serialize, serde::Deserialize)]
pub struct QualityReport {
    /// Trial id.
    pub trial_id: String,
    /// Sample rate of the time base, Hz.
    pub fs_hz: f64,
    /// Span of the time base, s.
    pub duration_s: f64,
    /// Rows of the frame.
    pub samples: usize,
    /// RMS deviation of the time-base source's stamps from the fitted uniform grid, s.
    pub jitter_rms_s: f64,
    /// Largest such deviation, s.
    pub jitter_max_s: f64,
    /// The tolerance on `jitter_max_s` (fraction × period), s.
    pub jitter_tolerance_s: f64,
    /// Whether the time-base source was interpolated onto a uniform grid.
    pub resampled: bool,
    /// The sources.
    pub sources: Vec<SourceSummary>,
    /// Every finding.
    pub findings: Vec<Finding>,
}

impl QualityReport {
    /// Number of error findings.
    pub fn errors(&self) -> usize {
        self.findings
            .iter()
            .filter(|f| f.severity == Severity::Error)
            .count()
    }

    /// Number of warning findings.
    pub fn warnings(&self) -> usize {
        self.findings
            .iter()
            .filter(|f| f.severity == Severity::Warning)
            .count()
    }

    /// Findings of one kind.
    pub fn of_kind(&self, kind: FindingKind) -> impl Iterator<Item = &Finding> {
        self.findings.iter().filter(move |f| f.kind == kind)
    }
}

/// `x` as `{:.3}` shows it, without the sign of a value that shows as zero (the first stamp
/// of a fitted time base sits 1e-12 s before or after the origin, not at -0.000 s).
fn shown(x: f64) -> f64 {
    if (x * 1e3).round() == 0.0 { 0.0 } else { x }
}

impl std::fmt::Display for QualityReport {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        writeln!(
            f,
            "trial {}: {} samples at {:.3} Hz, {:.3} s; jitter rms {:.3e} s, max {:.3e} s (tolerance {:.3e} s){}",
            self.trial_id,
            self.samples,
            self.fs_hz,
            self.duration_s,
            self.jitter_rms_s,
            self.jitter_max_s,
            self.jitter_tolerance_s,
            if self.resampled { "; resampled" } else { "" }
        )?;
        for s in &self.sources {
            writeln!(
                f,
                "  source {} ({}): {} records at {:.3} Hz, t {:.3}..{:.3} s, time from {}; channels {}",
                s.file.display(),
                s.format,
                s.records,
                s.rate_hz,
                shown(s.t_start_s),
                shown(s.t_end_s),
                s.time_source,
                s.channels.join(", ")
            )?;
        }
        writeln!(
            f,
            "  {} errors, {} warnings",
            self.errors(),
            self.warnings()
        )?;
        for x in &self.findings {
            let sev = match x.severity {
                Severity::Error => "error",
                Severity::Warning => "warning",
            };
            let kind = serde_json::to_value(x.kind)
                .ok()
                .and_then(|v| v.as_str().map(str::to_string))
                .unwrap_or_default();
            write!(f, "  {sev} [{kind}] {}", x.file.display())?;
            if let Some(c) = &x.channel {
                write!(f, " channel {c}")?;
            }
            if let Some(r) = x.row {
                write!(f, " row {r}")?;
            }
            if x.rows > 1 {
                write!(f, " ({} rows)", x.rows)?;
            }
            if let Some(t) = x.t_start_s {
                write!(f, " t {t:.3} s")?;
            }
            writeln!(f, ": {}", x.message)?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_span_that_starts_a_picosecond_early_shows_from_zero() {
        let report = QualityReport {
            trial_id: "t".into(),
            fs_hz: 200.0,
            duration_s: 10.0,
            samples: 2001,
            jitter_rms_s: 0.0,
            jitter_max_s: 0.0,
            jitter_tolerance_s: 2.5e-4,
            resampled: false,
            sources: vec![SourceSummary {
                file: "imu.csv".into(),
                format: "csv".into(),
                records: 2001,
                rate_hz: 200.0,
                t_start_s: -1.2e-12,
                t_end_s: 10.0004,
                time_source: "column `t` [s]".into(),
                channels: vec!["accel_z".into()],
            }],
            findings: Vec::new(),
        };
        let text = report.to_string();
        assert!(text.contains(", t 0.000..10.000 s,"), "{text}");
        assert_eq!(shown(-0.0004), 0.0);
        assert_eq!(shown(-0.0006), -0.0006);
    }
}
