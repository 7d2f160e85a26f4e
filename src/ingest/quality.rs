//! Quality checks of ingested sources and the per-trial [`QualityReport`]: timestamps (gaps,
//! dropouts, duplicates, time going backwards), values (NaN runs, clipping, spikes,
//! implausible values) and stuck GPS. Every record a check drops is named in a finding.
//! Putting channels on one time base is `align`'s job.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use serde::Serialize;

use super::RawSource;
use super::trial::QualitySettings;
use super::units;

/// How bad a finding is: an error marks data that were dropped or are wrong; a warning marks
/// data kept but suspect.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Severity {
    /// Data dropped, missing or wrong.
    Error,
    /// Data kept but suspect, or a fallback taken.
    Warning,
}

/// What a finding is about.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize)]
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
}

/// One problem in one file, channel and row range.
#[derive(Debug, Clone, PartialEq, Serialize)]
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

/// Collects findings, capping each (file, channel, kind).
#[derive(Debug, Default)]
pub struct Findings {
    list: Vec<Finding>,
    overflow: BTreeMap<(PathBuf, Option<String>, FindingKind), (Severity, u64, u64)>,
    counts: BTreeMap<(PathBuf, Option<String>, FindingKind), usize>,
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

    /// Adds a finding built from its parts.
    #[allow(clippy::too_many_arguments)]
    pub fn add(
        &mut self,
        severity: Severity,
        kind: FindingKind,
        file: &Path,
        channel: Option<&str>,
        row: Option<u64>,
        rows: u64,
        t_start_s: Option<f64>,
        duration_s: Option<f64>,
        message: String,
    ) {
        self.push(Finding {
            severity,
            kind,
            file: file.to_path_buf(),
            channel: channel.map(str::to_string),
            row,
            rows,
            t_start_s,
            duration_s,
            message,
        });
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

/// One source as the report summarises it.
#[derive(Debug, Clone, PartialEq, Serialize)]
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
#[derive(Debug, Clone, PartialEq, Serialize)]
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
        self.findings.iter().filter(|f| f.severity == Severity::Error).count()
    }

    /// Number of warning findings.
    pub fn warnings(&self) -> usize {
        self.findings.iter().filter(|f| f.severity == Severity::Warning).count()
    }

    /// Findings of one kind.
    pub fn of_kind(&self, kind: FindingKind) -> impl Iterator<Item = &Finding> {
        self.findings.iter().filter(move |f| f.kind == kind)
    }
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
                s.t_start_s,
                s.t_end_s,
                s.time_source,
                s.channels.join(", ")
            )?;
        }
        writeln!(f, "  {} errors, {} warnings", self.errors(), self.warnings())?;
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

/// Median of `values` (NaN ignored); `None` when there is no finite value. For long series a
/// strided subsample of at most [`MEDIAN_SAMPLE`] values is used: the median of a stationary
/// series changes little, and a full select on 10⁷ values would dominate ingest time.
pub fn median(values: impl Iterator<Item = f64>, len: usize) -> Option<f64> {
    let stride = len.div_ceil(MEDIAN_SAMPLE).max(1);
    let mut v: Vec<f64> = values.step_by(stride).filter(|x| x.is_finite()).collect();
    if v.is_empty() {
        return None;
    }
    let mid = v.len() / 2;
    let (_, m, _) = v.select_nth_unstable_by(mid, f64::total_cmp);
    Some(*m)
}

/// Most values a [`median`] looks at.
pub const MEDIAN_SAMPLE: usize = 200_001;

/// Median interval of increasing times `t_s`, s; `None` with fewer than two samples.
pub fn median_dt(t_s: &[f64]) -> Option<f64> {
    if t_s.len() < 2 {
        return None;
    }
    median(t_s.windows(2).map(|w| w[1] - w[0]), t_s.len() - 1).filter(|d| *d > 0.0)
}

/// Drops records whose time is NaN, equal to the last kept time (duplicate) or before it
/// (time going backwards), reports each run of dropped records, then reports gaps and
/// dropouts. Returns the nominal interval (median), s, or `None` with fewer than two records.
pub(crate) fn check_time(src: &mut RawSource, settings: &QualitySettings, out: &mut Findings) -> Option<f64> {
    let n = src.t_s.len();
    let mut keep = vec![true; n];
    let mut last = f64::NEG_INFINITY;
    let mut i = 0;
    while i < n {
        let t = src.t_s[i];
        let kind = if t.is_nan() {
            Some(FindingKind::ParseError)
        } else if t == last {
            Some(FindingKind::DuplicateTime)
        } else if t < last {
            Some(FindingKind::NonMonotonic)
        } else {
            None
        };
        let Some(kind) = kind else {
            last = t;
            i += 1;
            continue;
        };
        let start = i;
        while i < n {
            let t = src.t_s[i];
            let same = match kind {
                FindingKind::ParseError => t.is_nan(),
                FindingKind::DuplicateTime => t == last,
                _ => t < last || t == last,
            };
            if !same {
                break;
            }
            keep[i] = false;
            i += 1;
        }
        let count = (i - start) as u64;
        let row = src.rows[start];
        let (severity, message) = match kind {
            FindingKind::ParseError => (Severity::Error, format!("time is missing or not a number at {}; {count} records dropped", src.locate(row))),
            FindingKind::DuplicateTime => (Severity::Warning, format!("time {last} s repeats at {}; {count} duplicated records dropped (first kept)", src.locate(row))),
            _ => (Severity::Error, format!("time goes backwards from {last} s to {} s at {}; {count} records dropped until time passes {last} s again", src.t_s[start], src.locate(row))),
        };
        out.add(severity, kind, &src.file, Some("t"), Some(row), count, (last.is_finite()).then_some(last), None, message);
    }
    if keep.iter().any(|k| !k) {
        src.retain(&keep);
    }
    let dt = median_dt(&src.t_s)?;
    for w in 0..src.t_s.len().saturating_sub(1) {
        let gap = src.t_s[w + 1] - src.t_s[w];
        if gap > settings.gap_factor * dt {
            let missing = ((gap / dt).round() as u64).saturating_sub(1).max(1);
            let kind = if missing >= GAP_MIN_MISSING { FindingKind::Gap } else { FindingKind::Dropout };
            let row = src.rows[w + 1];
            out.add(
                Severity::Warning,
                kind,
                &src.file,
                Some("t"),
                Some(row),
                missing,
                Some(src.t_s[w]),
                Some(gap),
                format!("no record for {gap:.4} s (about {missing} samples at {:.3} Hz) before {}; left NaN on the time base, not interpolated", 1.0 / dt, src.locate(row)),
            );
        }
    }
    Some(dt)
}

/// Runs of `true` in `flags`, as (start, length).
fn runs(flags: impl Iterator<Item = bool>) -> Vec<(usize, usize)> {
    let mut out = Vec::new();
    let mut start = None;
    let mut i = 0;
    for f in flags {
        match (f, start) {
            (true, None) => start = Some(i),
            (false, Some(s)) => {
                out.push((s, i - s));
                start = None;
            }
            _ => {}
        }
        i += 1;
    }
    if let Some(s) = start {
        out.push((s, i - s));
    }
    out
}

/// Checks one channel of a source (canonical units, after time checks): NaN runs (excluding
/// `parse_failed`, already reported by the reader), implausible values (set to NaN),
/// clipping and spikes. Values other than implausible ones are kept.
pub(crate) fn check_channel(src: &RawSource, ch: usize, values: &mut [f64], settings: &QualitySettings, out: &mut Findings) {
    let name = src.channels[ch].name.as_str();
    let file = src.file.as_path();
    let t = &src.t_s;
    let bad = &src.channels[ch].parse_failed;
    let span = |s: usize, len: usize| (Some(t[s]), Some(t[s + len - 1] - t[s]));

    let mut is_bad = vec![false; values.len()];
    for &b in bad {
        if let Some(x) = is_bad.get_mut(b) {
            *x = true;
        }
    }
    for (s, len) in runs(values.iter().zip(&is_bad).map(|(v, b)| v.is_nan() && !b)) {
        let (t0, d) = span(s, len);
        out.add(Severity::Warning, FindingKind::NanRun, file, Some(name), Some(src.rows[s]), len as u64, t0, d, format!("{len} NaN values from {}", src.locate(src.rows[s])));
    }

    let (lo, hi) = units::plausible_range(name);
    for (s, len) in runs(values.iter().map(|v| v.is_finite() && (*v < lo || *v > hi))) {
        let (t0, d) = span(s, len);
        out.add(Severity::Error, FindingKind::OutOfRange, file, Some(name), Some(src.rows[s]), len as u64, t0, d, format!("{len} values outside the plausible range [{lo:.4}, {hi:.4}] (first {}) from {}; set to NaN", values[s], src.locate(src.rows[s])));
        values[s..s + len].fill(f64::NAN);
    }

    let (min, max) = values.iter().filter(|v| v.is_finite()).fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| (a.min(*v), b.max(*v)));
    if min < max {
        for extreme in [max, min] {
            for (s, len) in runs(values.iter().map(|v| *v == extreme)) {
                if len >= settings.clip_min_run {
                    let (t0, d) = span(s, len);
                    out.add(Severity::Warning, FindingKind::Clipped, file, Some(name), Some(src.rows[s]), len as u64, t0, d, format!("{len} identical samples at the series' extreme {extreme} from {}: sensor saturated", src.locate(src.rows[s])));
                }
            }
        }
    }
    if !units::wraps(name) && name != "gps_fix" {
        for (i, z) in spikes(values, settings.spike_window, settings.spike_z) {
            out.add(Severity::Warning, FindingKind::Spike, file, Some(name), Some(src.rows[i]), 1, Some(t[i]), None, format!("value {} is {z:.1} robust sigmas from its rolling median at {}; kept", values[i], src.locate(src.rows[i])));
        }
    }
}

/// Consistency constant of the MAD for a Gaussian, 1/Φ⁻¹(3/4).
const MAD_TO_SIGMA: f64 = 1.482_602_218_505_602;

/// Spikes of `x`: samples whose robust z-score `|x_i - med_i| / (1.4826 MAD_i)` against the
/// median and MAD of the centred `window` exceeds `z_max` (Hampel identifier; Pearson,
/// "Outliers in process modeling and identification", IEEE TCST 10(1), 2002). Returns
/// (index, z).
///
/// The local scale is floored at the series' noise level, `sigma_d / sqrt 2` with `sigma_d`
/// the robust sigma of first differences, so a quiet window does not turn a one-count
/// change into a spike. Only windows around a first difference above `z_max` times that floor
/// / 2 are evaluated: a sample `z_max` floors from its median differs from a neighbour by at
/// least half of that unless it sits on a smooth plateau, which is no spike. This keeps the
/// test linear in the length of a 10⁷-sample log.
pub fn spikes(x: &[f64], window: usize, z_max: f64) -> Vec<(usize, f64)> {
    let n = x.len();
    if n < window {
        return Vec::new();
    }
    let Some(med_d) = median(x.windows(2).map(|w| w[1] - w[0]), n - 1) else {
        return Vec::new();
    };
    let mad_d = median(x.windows(2).map(|w| (w[1] - w[0] - med_d).abs()), n - 1).unwrap_or(0.0);
    let mut floor = MAD_TO_SIGMA * mad_d / std::f64::consts::SQRT_2;
    if floor == 0.0 {
        // Quantised, mostly flat data: use the smallest step as the noise level.
        floor = x
            .windows(2)
            .map(|w| (w[1] - w[0]).abs())
            .filter(|d| *d > 0.0)
            .fold(f64::INFINITY, f64::min);
        if !floor.is_finite() {
            return Vec::new();
        }
    }
    let jump = 0.5 * z_max * floor;
    let half = window / 2;
    let mut checked_to = 0usize;
    let mut out = Vec::new();
    let mut buf = Vec::with_capacity(window);
    for i in 1..n {
        if (x[i] - x[i - 1]).abs() <= jump || x[i].is_nan() {
            continue;
        }
        let lo = i.saturating_sub(half + 1).max(checked_to);
        let hi = (i + half + 1).min(n);
        for j in lo..hi {
            let a = j.saturating_sub(half);
            let b = (j + half + 1).min(n);
            buf.clear();
            buf.extend(x[a..b].iter().copied().filter(|v| v.is_finite()));
            if buf.len() < 3 || !x[j].is_finite() {
                continue;
            }
            let mid = buf.len() / 2;
            let med = *buf.select_nth_unstable_by(mid, f64::total_cmp).1;
            for v in buf.iter_mut() {
                *v = (*v - med).abs();
            }
            let mad = *buf.select_nth_unstable_by(mid, f64::total_cmp).1;
            let scale = (MAD_TO_SIGMA * mad).max(floor);
            let z = (x[j] - med).abs() / scale;
            if z > z_max {
                out.push((j, z));
            }
        }
        checked_to = hi;
    }
    out
}

/// Reports runs where latitude and longitude stay exactly equal for at least `stuck_min_s`
/// while speed over ground exceeds `stuck_sog_mps` (a receiver repeating its last fix).
pub(crate) fn check_stuck_gps(src: &RawSource, settings: &QualitySettings, out: &mut Findings) {
    let (Some(lat), Some(lon), Some(sog)) = (src.channel("lat"), src.channel("lon"), src.channel("sog")) else {
        return;
    };
    let t = &src.t_s;
    let n = t.len();
    let mut i = 1;
    while i < n {
        let moving_same = |j: usize| lat[j] == lat[j - 1] && lon[j] == lon[j - 1] && lat[j].is_finite() && sog[j] > settings.stuck_sog_mps;
        if !moving_same(i) {
            i += 1;
            continue;
        }
        let start = i - 1;
        while i < n && moving_same(i) {
            i += 1;
        }
        let dur = t[i - 1] - t[start];
        if dur >= settings.stuck_min_s {
            let row = src.rows[start];
            out.add(Severity::Warning, FindingKind::Stuck, &src.file, Some("lat"), Some(row), (i - start) as u64, Some(t[start]), Some(dur), format!("position {}, {} unchanged for {dur:.2} s from {} while sog > {} m/s: GPS stuck", lat[start], lon[start], src.locate(row), settings.stuck_sog_mps));
        }
    }
}
