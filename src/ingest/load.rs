//! `load`: a trial's sources read, converted to canonical units and FLU, checked, and put on
//! one time base, then gathered into the frame. Reading each format is its reader's job,
//! the checks are `quality`'s, the grid and interpolation `align`'s.

use std::collections::BTreeMap;
use std::f64::consts::{PI, TAU};
use std::path::PathBuf;

use polars::prelude::{Column, DataFrame, Float64Chunked, IntoSeries};
use rayon::prelude::*;

use super::align::{self, TimeBase};
use super::quality::{self, Findings};
use super::{
    ChannelMeta, Finding, FindingKind, Frame, IngestError, IngestMeta, Ingested, QualityReport,
    QualitySettings, RawSource, SourceSpec, SourceSummary, TrialSpec, csv, mcap, nmea, units,
};

/// Times at or above this are taken as Unix epoch seconds (1973-03-03); below as relative.
/// A source mixing the two with another cannot share its time base.
pub const EPOCH_THRESHOLD_S: f64 = 1e8;

/// Reads every source of a trial, converts it to canonical channels, checks it and puts it
/// on one time base.
///
/// The time base is the uniform grid fitted to the first source that has accelerometer or
/// gyro channels (else the first source with two usable records); with timestamp jitter
/// above `quality.jitter_tolerance` periods that source is resampled and the report says
/// so. Other sources are interpolated linearly onto the grid inside their coverage only,
/// NaN outside it and inside their gaps. A relative clock counts from the trial's `date`
/// when that is a date-time (see `trials/FORMAT.md`).
///
/// # Errors
/// [`IngestError`] when a file cannot be read at all or no source has two usable records.
/// Anything less is a finding in [`Ingested::quality`].
pub fn load(spec: &TrialSpec) -> Result<Ingested, IngestError> {
    let mut out = Findings::default();
    let mut prepared = spec
        .sources
        .iter()
        .map(|source| prepare(source, spec, &mut out))
        .collect::<Result<Vec<_>, _>>()?;
    let primary = primary_source(&prepared)?;
    keep_densest_stretch(&mut prepared[primary], &mut out);
    let (base, idx) = time_base(&prepared[primary], spec, &mut out);
    if base.len < 2 || !(base.dt_s.is_finite() && base.dt_s > 0.0) {
        // Times so large that their intervals round to nothing (1e52 s): no grid.
        let p = &prepared[primary];
        return Err(IngestError::NoData {
            path: p.raw.file.clone(),
            records: p.raw.t_s.len(),
            hint: format!(
                "the times give no sample interval (grid period {} s): check the time column's unit",
                base.dt_s
            ),
        });
    }
    let mut frame = FrameBuilder::new(&base, prepared[primary].raw.file.clone());
    for (k, p) in prepared.iter_mut().enumerate() {
        let placement = (k == primary && !base.resampled).then_some(idx.as_deref());
        frame.add_source(p, k == primary, placement, spec, &mut out);
    }
    frame.finish(spec, &base, out)
}

/// A source read, converted and checked, waiting for the time base.
struct Prepared<'a> {
    spec: &'a SourceSpec,
    raw: RawSource,
    /// Median interval, s; `None` with fewer than two usable records.
    dt_s: Option<f64>,
    /// Per channel: (scale to SI, sign to FLU).
    conversions: Vec<(f64, f64)>,
}

fn prepare<'a>(
    source: &'a SourceSpec,
    trial: &TrialSpec,
    out: &mut Findings,
) -> Result<Prepared<'a>, IngestError> {
    let settings = &trial.quality;
    super::check_regular_file(source.path())?;
    let mut raw = match source {
        SourceSpec::Csv(s) => csv::read(s, out)?,
        SourceSpec::Mcap(s) => mcap::read(s, out)?,
        SourceSpec::Nmea(s) => nmea::read(s, trial.date.as_deref(), out)?,
    };
    let conversions = to_canonical(&mut raw, source);
    if let Some(off) = source.time_offset_s() {
        raw.t_s.iter_mut().for_each(|t| *t += off);
    }
    anchor_relative_clock(&mut raw, trial.date.as_deref().and_then(date_time_epoch_s));
    let dt_s = quality::check_time(&mut raw, settings, out);
    check_channels(&mut raw, settings, out);
    quality::check_stuck_gps(&mut raw, settings, out);
    Ok(Prepared {
        spec: source,
        raw,
        dt_s,
        conversions,
    })
}

/// Checks every channel of a source, in parallel; findings in channel order.
fn check_channels(raw: &mut RawSource, settings: &QualitySettings, out: &mut Findings) {
    let mut values: Vec<Vec<f64>> = raw
        .channels
        .iter_mut()
        .map(|c| std::mem::take(&mut c.values))
        .collect();
    let src: &RawSource = raw;
    let found: Vec<Findings> = values
        .par_iter_mut()
        .enumerate()
        .map(|(ch, v)| {
            let mut local = Findings::default();
            quality::check_channel(src, ch, v, settings, &mut local);
            local
        })
        .collect();
    found.into_iter().for_each(|f| out.merge(f));
    for (c, v) in raw.channels.iter_mut().zip(values) {
        c.values = v;
    }
}

/// Converts each channel to its canonical unit and to FLU, in place; returns
/// (scale, sign) per channel.
fn to_canonical(raw: &mut RawSource, spec: &SourceSpec) -> Vec<(f64, f64)> {
    raw.channels
        .iter_mut()
        .map(|ch| {
            let quantity = units::Quantity::of_channel(&ch.name).unwrap_or(units::Quantity::Code);
            let scale = ch.unit.factor_to_canonical(quantity).unwrap_or(1.0);
            let sign = if ch.flu {
                1.0
            } else {
                spec.frame().sign_to_flu(&ch.name)
            };
            let k = scale * sign;
            if k != 1.0 {
                ch.values.iter_mut().for_each(|v| *v *= k);
            }
            (scale, sign)
        })
        .collect()
}

/// Unix time of a trial `date` that is an RFC 3339 date-time (`None` for a plain date).
fn date_time_epoch_s(date: &str) -> Option<f64> {
    let d = chrono::DateTime::parse_from_rfc3339(date).ok()?;
    Some(d.timestamp() as f64 + f64::from(d.timestamp_subsec_nanos()) * 1e-9)
}

/// A relative clock (first time below [`EPOCH_THRESHOLD_S`]) counts from the trial's
/// date-time when it has one: its times become Unix times, so that it shares a time base
/// with sources that carry absolute time (NMEA UTC, ROS stamps).
fn anchor_relative_clock(raw: &mut RawSource, date_epoch_s: Option<f64>) {
    let Some(epoch) = date_epoch_s else {
        return;
    };
    if raw
        .t_s
        .iter()
        .find(|t| t.is_finite())
        .is_some_and(|t| *t < EPOCH_THRESHOLD_S)
    {
        raw.t_s.iter_mut().for_each(|t| *t += epoch);
        raw.time_source.push_str(", counted from the trial's date");
    }
}

fn is_imu(raw: &RawSource) -> bool {
    raw.channels
        .iter()
        .any(|c| c.name.starts_with("accel_") || c.name.starts_with("gyro_"))
}

/// The source that defines the time base: the first IMU with two usable records, else the
/// first source with two.
fn primary_source(prepared: &[Prepared]) -> Result<usize, IngestError> {
    prepared
        .iter()
        .position(|p| is_imu(&p.raw) && p.dt_s.is_some())
        .or_else(|| prepared.iter().position(|p| p.dt_s.is_some()))
        .ok_or_else(|| {
            let p = &prepared[0];
            IngestError::NoData {
                path: p.raw.file.clone(),
                records: p.raw.t_s.len(),
                hint: "check the time column and the findings of `seakeep ingest --quality`".into(),
            }
        })
}

/// The primary source's nominal interval: its declared rate's period, else its median.
fn nominal_dt_s(p: &Prepared) -> f64 {
    p.raw
        .declared_rate_hz
        .map_or(p.dt_s.unwrap_or(1.0), |r| 1.0 / r)
}

/// Bounds the time base by the data: when the primary source's grid would be mostly empty
/// (a clock jump), only its longest stretch that fills at least half its grid is kept
/// ([`align::densest_stretch`]), and the records outside it are dropped with an error
/// finding that gives the jumps.
fn keep_densest_stretch(p: &mut Prepared, out: &mut Findings) {
    let Some(kept) = align::densest_stretch(&p.raw.t_s, nominal_dt_s(p)) else {
        return;
    };
    let (n, t) = (p.raw.t_s.len(), &p.raw.t_s);
    let jump = |i: usize| {
        format!(
            "{:.6e} s before {}",
            t[i] - t[i - 1],
            p.raw.locate(p.raw.rows.get(i))
        )
    };
    let mut jumps = Vec::new();
    if kept.start > 0 {
        jumps.push(jump(kept.start));
    }
    if kept.end < n {
        jumps.push(jump(kept.end));
    }
    let (first, last) = (
        p.raw.locate(p.raw.rows.get(kept.start)),
        p.raw.locate(p.raw.rows.get(kept.end - 1)),
    );
    let dropped = n - kept.len();
    let message = format!(
        "the clock jumps ({}): a grid across the jump would be mostly empty, so the time base keeps {first} to {last} ({} of {n} records, the longest stretch that fills at least half its grid) and drops the other {dropped} records",
        jumps.join("; "),
        kept.len(),
    );
    let at = if kept.start > 0 { 0 } else { kept.end };
    out.error(FindingKind::Gap, &p.raw.file)
        .channel("t")
        .row(p.raw.rows.get(at))
        .rows(dropped as u64)
        .t_start_s(Some(t[at]))
        .message(message);
    let keep: Vec<bool> = (0..n).map(|i| kept.contains(&i)).collect();
    p.raw.retain(&keep);
}

/// Fits the time base to the primary source (its declared rate, if any, as the nominal
/// interval) and reports resampling.
fn time_base(
    p: &Prepared,
    trial: &TrialSpec,
    out: &mut Findings,
) -> (TimeBase, Option<Vec<usize>>) {
    let tolerance = trial.quality.jitter_tolerance;
    let (base, idx) = align::fit_time_base(&p.raw.t_s, nominal_dt_s(p), tolerance);
    if base.resampled {
        let message = format!(
            "timestamp jitter {:.3e} s (max) exceeds the tolerance {:.3e} s ({} of the {:.6} s period): resampled onto a uniform grid by linear interpolation",
            base.jitter_max_s,
            tolerance * base.dt_s,
            tolerance,
            base.dt_s
        );
        let rows = p.raw.t_s.len() as u64;
        out.warning(FindingKind::Resampled, &p.raw.file)
            .channel("t")
            .rows(rows)
            .message(message);
    }
    (base, idx)
}

/// The columns of the frame as sources are put on the time base.
struct FrameBuilder {
    grid: Vec<f64>,
    /// The grid in source time, made when a source is first interpolated (a placed IMU
    /// alone never needs it).
    grid_abs: Option<Vec<f64>>,
    dt_s: f64,
    origin_s: f64,
    absolute: bool,
    primary_file: PathBuf,
    columns: BTreeMap<String, Vec<f64>>,
    metas: BTreeMap<String, ChannelMeta>,
    summaries: Vec<SourceSummary>,
}

impl FrameBuilder {
    fn new(base: &TimeBase, primary_file: PathBuf) -> Self {
        let grid = base.times();
        FrameBuilder {
            grid,
            grid_abs: None,
            dt_s: base.dt_s,
            origin_s: base.origin_s,
            absolute: base.origin_s >= EPOCH_THRESHOLD_S,
            primary_file,
            columns: BTreeMap::new(),
            metas: BTreeMap::new(),
            summaries: Vec::new(),
        }
    }

    fn end_s(&self) -> f64 {
        self.grid.last().copied().unwrap_or(0.0)
    }

    /// Summarises a source and puts its channels on the grid: placed at `placement` (the
    /// primary source when not resampled; `Some(None)`: sample i at grid point i), else
    /// interpolated.
    fn add_source(
        &mut self,
        p: &mut Prepared,
        primary: bool,
        placement: Option<Option<&[usize]>>,
        trial: &TrialSpec,
        out: &mut Findings,
    ) {
        let raw = &p.raw;
        let n = raw.t_s.len();
        // The time-base source's rate is the fitted one: a median interval of f64 Unix
        // seconds (0.24 µs resolution in 2026) is good to 5e-5 only.
        let rate_hz = if primary {
            1.0 / self.dt_s
        } else {
            p.dt_s.map_or(f64::NAN, |d| 1.0 / d)
        };
        let (first, last) = match (raw.t_s.first(), raw.t_s.last()) {
            (Some(a), Some(b)) => (*a - self.origin_s, *b - self.origin_s),
            _ => (f64::NAN, f64::NAN),
        };
        self.summaries.push(SourceSummary {
            file: raw.file.clone(),
            format: raw.format.name().into(),
            records: n,
            rate_hz,
            t_start_s: first,
            t_end_s: last,
            time_source: raw.time_source.clone(),
            channels: raw.channels.iter().map(|c| c.name.clone()).collect(),
        });
        if n == 0 || (!primary && !self.compatible(raw, out)) {
            return;
        }
        if !primary && (last < 0.0 || first > self.end_s()) {
            let message = format!(
                "covers {first:.3}..{last:.3} s, outside the time base 0..{:.3} s: its channels are all NaN; hint: time_offset_s",
                self.end_s()
            );
            out.error(FindingKind::Coverage, &raw.file)
                .row(0)
                .rows(n as u64)
                .t_start_s(Some(raw.t_s[0]))
                .duration_s(Some(last - first))
                .message(message);
        }
        let max_interval_s = p
            .dt_s
            .map_or(f64::INFINITY, |d| trial.quality.gap_factor * d);
        for c in 0..p.raw.channels.len() {
            self.add_channel(p, c, placement, max_interval_s, [first, last], rate_hz, out);
        }
    }

    /// Whether a non-primary source's clock is of the same kind (epoch or relative) as the
    /// time base; if not, an error finding and its channels are not used.
    fn compatible(&self, raw: &RawSource, out: &mut Findings) -> bool {
        if (raw.t_s[0] >= EPOCH_THRESHOLD_S) == self.absolute {
            return true;
        }
        let kind = |abs: bool| if abs { "absolute (epoch)" } else { "relative" };
        let message = format!(
            "times start at {} s, {} while the time base ({}) is {}: channels not used; hint: time_offset_s, or a date-time as the trial's `date`",
            raw.t_s[0],
            kind(!self.absolute),
            self.primary_file.display(),
            kind(self.absolute)
        );
        out.error(FindingKind::TimeBase, &raw.file)
            .channel("t")
            .row(0)
            .rows(raw.t_s.len() as u64)
            .message(message);
        false
    }

    #[allow(clippy::too_many_arguments)]
    fn add_channel(
        &mut self,
        p: &mut Prepared,
        c: usize,
        placement: Option<Option<&[usize]>>,
        max_interval_s: f64,
        coverage_s: [f64; 2],
        rate_hz: f64,
        out: &mut Findings,
    ) {
        let raw = &mut p.raw;
        let ch = &mut raw.channels[c];
        if let Some(m) = self.metas.get(&ch.name) {
            let message = format!(
                "channel also read from {}; this copy ignored",
                m.file.display()
            );
            out.warning(FindingKind::Duplicate, &raw.file)
                .channel(&ch.name)
                .rows(raw.t_s.len() as u64)
                .message(message);
            return;
        }
        let values = std::mem::take(&mut ch.values);
        let column = match placement {
            // Sample i at grid point i: the values are the column, as they are.
            Some(None) => values,
            Some(Some(idx)) => align::place(&values, idx, self.grid.len()),
            None => {
                let wrap = match ch.name.as_str() {
                    "cog" => Some((0.0, TAU)),
                    "yaw" => Some((-PI, TAU)),
                    _ => None,
                };
                let origin = self.origin_s;
                let grid = &self.grid;
                let grid_abs = self
                    .grid_abs
                    .get_or_insert_with(|| grid.iter().map(|g| g + origin).collect());
                align::interpolate(&raw.t_s, &values, grid_abs, max_interval_s, wrap)
            }
        };
        let (scale, frame_sign) = p.conversions[c];
        let meta = ChannelMeta {
            file: raw.file.clone(),
            format: raw.format,
            source: ch.source.clone(),
            unit: ch.unit,
            scale,
            frame: if ch.flu { Frame::Flu } else { p.spec.frame() },
            frame_sign,
            position_m: p.spec.position_m(),
            original_rate_hz: rate_hz,
            time_source: raw.time_source.clone(),
            interpolated: placement.is_none(),
            coverage_s,
        };
        self.metas.insert(ch.name.clone(), meta);
        self.columns.insert(ch.name.clone(), column);
    }

    /// The frame (`t`, then the channels in canonical order), its metadata and the report.
    fn finish(
        mut self,
        spec: &TrialSpec,
        base: &TimeBase,
        out: Findings,
    ) -> Result<Ingested, IngestError> {
        let findings: Vec<Finding> = out
            .finish()
            .into_iter()
            .map(|mut f| {
                if let Some(t) = f.t_start_s.as_mut() {
                    *t -= base.origin_s;
                }
                f
            })
            .collect();
        // `from_vec` moves the buffers into the frame (`Column::new` would copy them).
        let column = |name: &str, v: Vec<f64>| {
            Column::from(Float64Chunked::from_vec(name.into(), v).into_series())
        };
        let mut frame_cols = vec![column("t", std::mem::take(&mut self.grid))];
        for name in units::CANONICAL_CHANNELS {
            if let Some(v) = self.columns.remove(*name) {
                frame_cols.push(column(name, v));
            }
        }
        let frame = DataFrame::new(base.len, frame_cols).map_err(|e| IngestError::Read {
            path: self.primary_file.clone(),
            message: format!("cannot build the frame: {e}"),
            hint: "this is a bug; please report it with the trial".into(),
        })?;
        let fs_hz = 1.0 / base.dt_s;
        let quality = QualityReport {
            trial_id: spec.id.clone(),
            fs_hz,
            duration_s: base.len.saturating_sub(1) as f64 * base.dt_s,
            samples: base.len,
            jitter_rms_s: base.jitter_rms_s,
            jitter_max_s: base.jitter_max_s,
            jitter_tolerance_s: spec.quality.jitter_tolerance * base.dt_s,
            resampled: base.resampled,
            sources: self.summaries,
            findings,
        };
        let meta = IngestMeta {
            trial_id: spec.id.clone(),
            fs_hz,
            time_base_file: self.primary_file,
            origin_s: base.origin_s,
            start_utc: self.absolute.then(|| utc_string(base.origin_s)).flatten(),
            channels: self.metas,
        };
        Ok(Ingested {
            frame,
            meta,
            quality,
        })
    }
}

/// RFC 3339 UTC of Unix time `t_s`.
fn utc_string(t_s: f64) -> Option<String> {
    let secs = t_s.floor();
    let nanos = ((t_s - secs) * 1e9).round().min(999_999_999.0) as u32;
    chrono::DateTime::from_timestamp(secs as i64, nanos)
        .map(|d| d.to_rfc3339_opts(chrono::SecondsFormat::Micros, true))
}
