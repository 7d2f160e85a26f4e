//! Quality checks of ingested sources and the per-trial [`QualityReport`]: timestamps (gaps,
//! dropouts, duplicates, time going backwards), values (NaN runs, clipping, spikes,
//! implausible values) and stuck GPS. Every record a check drops is named in a finding.
//! Putting channels on one time base is `align`'s job.

use super::RawSource;
use super::trial::QualitySettings;
use super::units;

pub use super::report::{
    Finding, FindingKind, Findings, GAP_MIN_MISSING, MAX_FINDINGS_PER_KIND, QualityReport,
    Severity, SourceSummary,
};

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
pub(crate) fn check_time(
    src: &mut RawSource,
    settings: &QualitySettings,
    out: &mut Findings,
) -> Option<f64> {
    // The usual log: every time finite and after the one before. One branch-free pass
    // says so, and the record-by-record scan is skipped.
    let increasing = src.t_s.first().is_none_or(|t| t.is_finite())
        && src.t_s.last().is_none_or(|t| t.is_finite())
        && src.t_s.windows(2).fold(true, |all, w| all & (w[1] > w[0]));
    if !increasing {
        drop_bad_times(src, out);
    }
    report_gaps(src, settings, out)
}

/// Drops the records whose time is not finite (NaN, `inf`, a `1e400` read as infinite),
/// repeats the last kept time or goes before it, and reports each run of them. A lone
/// record whose time leaps ahead of both neighbours (the next one falls back between it
/// and the record before) is the outlier, dropped alone: without this rule one wild time
/// would drop every record after it.
fn drop_bad_times(src: &mut RawSource, out: &mut Findings) {
    let n = src.t_s.len();
    let mut keep = vec![true; n];
    let mut last = f64::NEG_INFINITY;
    // The last kept record, and the kept time before it (for the outlier rule).
    let mut last_kept: Option<usize> = None;
    let mut before_last = f64::NEG_INFINITY;
    let mut i = 0;
    while i < n {
        let t = src.t_s[i];
        if let Some(k) = last_kept.filter(|_| t.is_finite() && t < last && t > before_last) {
            keep[k] = false;
            let row = src.rows.get(k);
            out.error(FindingKind::NonMonotonic, &src.file)
                .channel("t")
                .row(row)
                .rows(1)
                .t_start_s(before_last.is_finite().then_some(before_last))
                .message(format!(
                    "time leaps to {last} s at {} and falls back to {t} s at the next record: \
                     that one record dropped as a time outlier",
                    src.locate(row)
                ));
            // The outlier's predecessor stays the reference; this record is taken below.
            last = before_last;
            last_kept = None;
        }
        let kind = if !t.is_finite() {
            Some(FindingKind::ParseError)
        } else if t == last {
            Some(FindingKind::DuplicateTime)
        } else if t < last {
            Some(FindingKind::NonMonotonic)
        } else {
            None
        };
        let Some(kind) = kind else {
            before_last = last;
            last = t;
            last_kept = Some(i);
            i += 1;
            continue;
        };
        let start = i;
        while i < n && is_bad_time(kind, src.t_s[i], last) {
            keep[i] = false;
            i += 1;
        }
        report_bad_times(src, kind, start..i, last, out);
    }
    if keep.iter().any(|k| !k) {
        src.retain(&keep);
    }
}

/// Whether time `t` continues a run of bad times of `kind` after the last kept `last`.
fn is_bad_time(kind: FindingKind, t: f64, last: f64) -> bool {
    match kind {
        FindingKind::ParseError => !t.is_finite(),
        FindingKind::DuplicateTime => t == last,
        _ => t <= last,
    }
}

/// The finding for a run of dropped records of `kind` after the last kept time `last`.
fn report_bad_times(
    src: &RawSource,
    kind: FindingKind,
    run: std::ops::Range<usize>,
    last: f64,
    out: &mut Findings,
) {
    let (start, count) = (run.start, run.len() as u64);
    let row = src.rows.get(start);
    let (severity, message) = match kind {
        FindingKind::ParseError => (
            Severity::Error,
            format!(
                "time is missing or not a finite number at {}; {count} records dropped",
                src.locate(row)
            ),
        ),
        FindingKind::DuplicateTime => (
            Severity::Warning,
            format!(
                "time {last} s repeats at {}; {count} duplicated records dropped (first kept)",
                src.locate(row)
            ),
        ),
        _ => (
            Severity::Error,
            format!(
                "time goes backwards from {last} s to {} s at {}; {count} records dropped until time passes {last} s again",
                src.t_s[start],
                src.locate(row)
            ),
        ),
    };
    out.finding(severity, kind, &src.file)
        .channel("t")
        .row(row)
        .rows(count)
        .t_start_s((last.is_finite()).then_some(last))
        .message(message);
}

/// Reports gaps and dropouts of increasing times; returns the median interval, s.
fn report_gaps(src: &RawSource, settings: &QualitySettings, out: &mut Findings) -> Option<f64> {
    let dt = median_dt(&src.t_s)?;
    let limit = settings.gap_factor * dt;
    // Blocks without a long interval (nearly all) are passed over by a branch-free test.
    const BLOCK: usize = 256;
    let t = &src.t_s;
    for start in (0..t.len().saturating_sub(1)).step_by(BLOCK) {
        let end = (start + BLOCK).min(t.len() - 1);
        if !(start..end).fold(false, |any, w| any | (t[w + 1] - t[w] > limit)) {
            continue;
        }
        for w in start..end {
            let gap = t[w + 1] - t[w];
            if gap > limit {
                let missing = ((gap / dt).round() as u64).saturating_sub(1).max(1);
                let kind = if missing >= GAP_MIN_MISSING {
                    FindingKind::Gap
                } else {
                    FindingKind::Dropout
                };
                let row = src.rows.get(w + 1);
                let message = format!(
                    "no record for {gap:.4} s (about {missing} samples at {:.3} Hz) before {}; left NaN on the time base, not interpolated",
                    1.0 / dt,
                    src.locate(row)
                );
                let (t0, d) = (Some(t[w]), Some(gap));
                out.warning(kind, &src.file)
                    .channel("t")
                    .row(row)
                    .rows(missing)
                    .t_start_s(t0)
                    .duration_s(d)
                    .message(message);
            }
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

/// Runs of NaN in `values`, as (start, length).
pub fn nan_runs(values: &[f64]) -> Vec<(usize, usize)> {
    runs(values.iter().map(|v| v.is_nan()))
}

/// The spikes ([`spikes`]) of `values` that are not within two samples of a clipped run
/// of `clipped` ((start, length), [`saturated_runs`]): the onset and end of a clipped run
/// are kinks, not spikes (the run itself is the finding).
pub fn unclipped_spikes(
    values: &[f64],
    clipped: &[(usize, usize)],
    window: usize,
    z_max: f64,
) -> Vec<(usize, f64)> {
    let near_clip = |i: usize| {
        clipped
            .iter()
            .any(|&(s, len)| i + 2 >= s && i <= s + len + 1)
    };
    let mut found = spikes(values, window, z_max);
    found.retain(|(i, _)| !near_clip(*i));
    found
}

/// Checks one channel of a source (canonical units, after time checks): NaN runs (excluding
/// `parse_failed`, already reported by the reader), implausible values (set to NaN),
/// clipping and spikes. Values other than implausible ones are kept.
pub(crate) fn check_channel(
    src: &RawSource,
    ch: usize,
    values: &mut [f64],
    settings: &QualitySettings,
    out: &mut Findings,
) {
    let name = src.channels[ch].name.as_str();
    let file = src.file.as_path();
    let bad = &src.channels[ch].parse_failed;

    // One pass first: a clean channel (the usual case) skips the NaN and range scans.
    let (lo, hi) = units::plausible_range(name);
    let (min, max, any_nan, blocks) = scan(values);
    if !any_nan && lo <= min && max <= hi && min.is_finite() && max.is_finite() {
        check_extremes(src, ch, values, (min, max), Some(&blocks), settings, out);
        return;
    }
    let nan_runs = if bad.is_empty() {
        nan_runs(values)
    } else {
        let mut is_bad = vec![false; values.len()];
        for &b in bad {
            if let Some(x) = is_bad.get_mut(b) {
                *x = true;
            }
        }
        runs(values.iter().zip(&is_bad).map(|(v, b)| v.is_nan() && !b))
    };
    for (s, len) in nan_runs {
        out.warning(FindingKind::NanRun, file)
            .channel(name)
            .samples(src, s, len)
            .message(format!(
                "{len} NaN values from {}",
                src.locate(src.rows.get(s))
            ));
    }

    // An infinity (`inf`, `1e400` in a file) is out of every range, an unbounded one too.
    let implausible = |v: &f64| v.is_infinite() || (v.is_finite() && (*v < lo || *v > hi));
    for (s, len) in runs(values.iter().map(implausible)) {
        let row = src.rows.get(s);
        out.error(FindingKind::OutOfRange, file)
            .channel(name)
            .samples(src, s, len)
            .message(format!(
                "{len} values outside the plausible range [{lo:.4}, {hi:.4}] (first {}) \
                 from {}; set to NaN",
                values[s],
                src.locate(row)
            ));
        values[s..s + len].fill(f64::NAN);
    }

    let extremes = min_max(values);
    check_extremes(src, ch, values, extremes, None, settings, out);
}

/// Samples per block of [`scan`]'s smallest and largest values.
const BLOCK: usize = 256;

/// Smallest and largest value (infinities included, NaN ignored), whether any is NaN, and
/// the smallest and largest of each [`BLOCK`] samples (for [`extreme_runs`]): one pass in
/// eight lanes, without branches, that the compiler vectorises.
fn scan(values: &[f64]) -> (f64, f64, bool, Vec<[f64; 2]>) {
    const LANES: usize = 8;
    let mut nan = [false; LANES];
    let blocks: Vec<[f64; 2]> = values
        .chunks(BLOCK)
        .map(|block| {
            let mut lo = [f64::INFINITY; LANES];
            let mut hi = [f64::NEG_INFINITY; LANES];
            let lanes = block.chunks_exact(LANES);
            for &v in lanes.remainder() {
                lo[0] = if v < lo[0] { v } else { lo[0] };
                hi[0] = if v > hi[0] { v } else { hi[0] };
                nan[0] |= v.is_nan();
            }
            for lane in lanes {
                for k in 0..LANES {
                    let v = lane[k];
                    lo[k] = if v < lo[k] { v } else { lo[k] };
                    hi[k] = if v > hi[k] { v } else { hi[k] };
                    nan[k] |= v.is_nan();
                }
            }
            [
                lo.iter().copied().fold(f64::INFINITY, f64::min),
                hi.iter().copied().fold(f64::NEG_INFINITY, f64::max),
            ]
        })
        .collect();
    let (min, max) = blocks
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), [a, b]| {
            (lo.min(*a), hi.max(*b))
        });
    (min, max, nan.iter().any(|n| *n), blocks)
}

/// Clipped runs of a series: at least `min_run` consecutive samples equal to its largest
/// or its smallest finite value (the sensor saturated), as (start, length), sorted by
/// start. The rule of the quality report's `clipped` findings, for callers that need
/// every run on a time base (the report caps its findings).
///
/// ```
/// use seakeep::ingest::quality::saturated_runs;
/// let x = [0.1, 2.0, 2.0, 2.0, 0.3, -1.0, 2.0, 2.0, -1.0];
/// assert_eq!(saturated_runs(&x, 3), vec![(1, 3)]);
/// assert_eq!(saturated_runs(&x, 2), vec![(1, 3), (6, 2)]);
/// ```
pub fn saturated_runs(values: &[f64], min_run: usize) -> Vec<(usize, usize)> {
    let (min, max) = min_max(values);
    if min >= max {
        return Vec::new();
    }
    let [hi, lo] = extreme_runs(values, min, max, None);
    let mut runs: Vec<(usize, usize)> = hi
        .into_iter()
        .chain(lo)
        .filter(|&(_, len)| len >= min_run.max(1))
        .collect();
    runs.sort_unstable();
    runs
}

/// Runs of samples equal to `max` and to `min`, as (start, length), in that order: the
/// series is taken in [`BLOCK`]s, and only blocks holding an extreme are looked into
/// (known from `blocks`, their smallest and largest values, when given).
fn extreme_runs(
    values: &[f64],
    min: f64,
    max: f64,
    blocks: Option<&[[f64; 2]]>,
) -> [Vec<(usize, usize)>; 2] {
    let mut out = [Vec::new(), Vec::new()];
    // (start, length) of the run in progress per extreme.
    let mut open: [Option<(usize, usize)>; 2] = [None, None];
    for (b, block) in values.chunks(BLOCK).enumerate() {
        let hit = match blocks {
            Some(extremes) => extremes[b][0] == min || extremes[b][1] == max,
            None => block
                .iter()
                .fold(false, |a, &v| a | (v == max) | (v == min)),
        };
        if !hit {
            for (k, run) in open.iter_mut().enumerate() {
                if let Some(r) = run.take() {
                    out[k].push(r);
                }
            }
            continue;
        }
        for (j, &v) in block.iter().enumerate() {
            let i = b * BLOCK + j;
            for (k, extreme) in [max, min].into_iter().enumerate() {
                match (&mut open[k], v == extreme) {
                    (Some((_, len)), true) => *len += 1,
                    (run @ None, true) => *run = Some((i, 1)),
                    (run @ Some(_), false) => out[k].extend(run.take()),
                    (None, false) => {}
                }
            }
        }
    }
    for (k, run) in open.into_iter().enumerate() {
        out[k].extend(run);
    }
    out
}

/// Smallest and largest finite value (`(inf, -inf)` when there is none).
fn min_max(values: &[f64]) -> (f64, f64) {
    values
        .iter()
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
            (a.min(*v), b.max(*v))
        })
}

/// Clipping (runs at the series' extremes `(min, max)`) and spikes of one channel;
/// `blocks`: [`scan`]'s block extremes of `values`, when it has them.
fn check_extremes(
    src: &RawSource,
    ch: usize,
    values: &[f64],
    (min, max): (f64, f64),
    blocks: Option<&[[f64; 2]]>,
    settings: &QualitySettings,
    out: &mut Findings,
) {
    let name = src.channels[ch].name.as_str();
    let file = src.file.as_path();
    let t = &src.t_s;
    // Saturation is an inertial sensor's: a GNSS course or speed repeats at its extreme when
    // it is quantised and slow, which is no clipping.
    let inertial = name.starts_with("accel_") || name.starts_with("gyro_");
    let mut clipped: Vec<(usize, usize)> = Vec::new();
    if inertial && min < max {
        for (extreme, found) in [max, min]
            .into_iter()
            .zip(extreme_runs(values, min, max, blocks))
        {
            for (s, len) in found {
                if len >= settings.clip_min_run {
                    clipped.push((s, len));
                    let row = src.rows.get(s);
                    out.warning(FindingKind::Clipped, file)
                        .channel(name)
                        .samples(src, s, len)
                        .message(format!(
                            "{len} identical samples at the series' extreme {extreme} \
                             from {}: sensor saturated",
                            src.locate(row)
                        ));
                }
            }
        }
    }
    if !units::wraps(name) && name != "gps_fix" && !units::is_accuracy(name) {
        let found = unclipped_spikes(values, &clipped, settings.spike_window, settings.spike_z);
        for (i, z) in found {
            let row = src.rows.get(i);
            out.warning(FindingKind::Spike, file)
                .channel(name)
                .row(row)
                .rows(1)
                .t_start_s(Some(t[i]))
                .message(format!(
                    "value {} stands {z:.1} robust sigmas off the lines through its \
                     neighbours at {}; kept",
                    values[i],
                    src.locate(row)
                ));
        }
    }
}

/// Consistency constant of the MAD for a Gaussian, 1/Φ⁻¹(3/4).
const MAD_TO_SIGMA: f64 = 1.482_602_218_505_602;

/// Error of predicting `x[i]` by extending the line through `x[i-2]` and `x[i-1]`
/// (`i ≥ 2`): the second difference, about `σ√6` for white noise of sigma `σ`.
fn left_error(x: &[f64], i: usize) -> f64 {
    x[i] - (2.0 * x[i - 1] - x[i - 2])
}

/// The same from the right: extending the line through `x[i+2]` and `x[i+1]` (`i + 2 < len`).
fn right_error(x: &[f64], i: usize) -> f64 {
    x[i] - (2.0 * x[i + 1] - x[i + 2])
}

/// Height of a one-sample spike at `x[i]` (2 ≤ i < len − 2): the smaller of the errors of
/// extending the lines from both sides onto it, when they agree in sign, else 0. A spike of
/// `h` gives `h`; a kink (a slam pulse's end), a step, a clipped plateau's edge or a gap
/// gives about 0, because the sample lies on the line from one side.
fn spike_height(x: &[f64], i: usize) -> f64 {
    let (l, r) = (left_error(x, i), right_error(x, i));
    if l * r > 0.0 {
        l.signum() * l.abs().min(r.abs())
    } else {
        0.0
    }
}

/// Spikes of `x`: isolated samples far from their neighbours. Returns (index, z).
///
/// A sample's spike height (see `spike_height`) is measured against the robust sigma
/// (`1.4826 MAD`) of the one-sided prediction errors in the centred `window`, floored at that
/// of the whole series: a Hampel identifier (Pearson, "Outliers in process modeling and
/// identification", IEEE TCST 10(1), 2002) on prediction errors rather than values, so that
/// a steep but smooth motion is not taken for noise and a slam (many samples of large
/// curvature) raises its own scale. A sample whose height exceeds `z_max` scales is a spike.
/// The first and last two samples are not tested.
///
/// Only samples whose height exceeds `z_max` series scales get a local scale, which keeps
/// the test linear in the length of a 10⁷-sample log.
///
/// # Example
/// ```
/// use seakeep::ingest::quality::spikes;
/// let mut x: Vec<f64> = (0..200).map(|i| (i as f64 * 0.05).sin() + 1e-3 * ((i * 7 % 11) as f64 - 5.0)).collect();
/// x[120] += 0.2;
/// let found: Vec<usize> = spikes(&x, 15, 8.0).into_iter().map(|(i, _)| i).collect();
/// assert_eq!(found, [120]);
/// ```
pub fn spikes(x: &[f64], window: usize, z_max: f64) -> Vec<(usize, f64)> {
    let n = x.len();
    if n < window.max(5) {
        return Vec::new();
    }
    let Some(floor) = robust_sigma(n - 2, |k| left_error(x, k + 2)) else {
        return Vec::new();
    };
    let half = window / 2;
    let threshold = z_max * floor;
    let mut out = Vec::new();
    let mut buf = Vec::with_capacity(window);
    // Blocks of samples none of which can be a spike (both one-sided errors within the
    // threshold, or of opposite signs) are skipped by a branch-free test.
    const BLOCK: usize = 128;
    let mut start = 2;
    while start < n - 2 {
        let end = (start + BLOCK).min(n - 2);
        let candidate = (start..end).fold(false, |a, i| {
            let (l, r) = (left_error(x, i), right_error(x, i));
            a | ((l > threshold) & (r > threshold)) | ((l < -threshold) & (r < -threshold))
        });
        let block = start..end;
        start = end;
        if !candidate {
            continue;
        }
        for i in block {
            let h = spike_height(x, i);
            // Samples near a NaN have a NaN height and are not tested.
            if h.is_nan() || h.abs() <= threshold {
                continue;
            }
            let (a, b) = (i.saturating_sub(half).max(2), (i + half + 1).min(n));
            buf.clear();
            buf.extend((a..b).map(|j| left_error(x, j)).filter(|v| v.is_finite()));
            let local = if buf.len() >= 5 {
                mad_sigma(&mut buf)
            } else {
                0.0
            };
            let z = h.abs() / local.max(floor);
            if z > z_max {
                out.push((i, z));
            }
        }
    }
    out
}

/// `1.4826 MAD` of the finite values `f(0..len)` (a strided subsample of at most
/// [`MEDIAN_SAMPLE`], as [`median`]); for quantised, mostly flat data whose MAD is zero, the
/// smallest non-zero |value|; `None` if there is none.
fn robust_sigma(len: usize, f: impl Fn(usize) -> f64) -> Option<f64> {
    let stride = len.div_ceil(MEDIAN_SAMPLE).max(1);
    let mut v: Vec<f64> = (0..len)
        .step_by(stride)
        .map(&f)
        .filter(|x| x.is_finite())
        .collect();
    if v.is_empty() {
        return None;
    }
    let sigma = mad_sigma(&mut v);
    if sigma > 0.0 {
        return Some(sigma);
    }
    let step = (0..len)
        .map(|i| f(i).abs())
        .filter(|x| *x > 0.0)
        .fold(f64::INFINITY, f64::min);
    step.is_finite().then_some(step)
}

/// `1.4826 MAD` of a non-empty buffer of finite values (reorders and overwrites it).
fn mad_sigma(buf: &mut [f64]) -> f64 {
    let m = median_in_place(buf);
    buf.iter_mut().for_each(|d| *d = (*d - m).abs());
    MAD_TO_SIGMA * median_in_place(buf)
}

/// Median of a non-empty buffer of finite values (reorders it).
fn median_in_place(buf: &mut [f64]) -> f64 {
    let mid = buf.len() / 2;
    *buf.select_nth_unstable_by(mid, f64::total_cmp).1
}

/// The channels a GNSS receiver repeating its last fix repeats: set to NaN after the first
/// fix of a stuck run ([`check_stuck_gps`]).
const STUCK_CHANNELS: [&str; 11] = [
    "lat", "lon", "sog", "cog", "alt", "alt_std", "vel_e", "vel_n", "vel_u", "vel_std", "gps_fix",
];

/// Reports runs where latitude and longitude stay exactly equal for at least `stuck_min_s`
/// while speed over ground exceeds `stuck_sog_mps` (a receiver repeating its last fix), and
/// sets the repeated fixes after the first to NaN in the receiver's channels
/// ([`STUCK_CHANNELS`]): an aided INS would otherwise take a frozen height and velocity for
/// measurements of a boat that moves.
pub(crate) fn check_stuck_gps(src: &mut RawSource, settings: &QualitySettings, out: &mut Findings) {
    for (start, end) in stuck_runs(src, settings, out) {
        for ch in src
            .channels
            .iter_mut()
            .filter(|c| STUCK_CHANNELS.contains(&c.name.as_str()))
        {
            ch.values[start + 1..end].fill(f64::NAN);
        }
    }
}

/// The stuck runs `[start, end)` of [`check_stuck_gps`], each reported.
fn stuck_runs(
    src: &RawSource,
    settings: &QualitySettings,
    out: &mut Findings,
) -> Vec<(usize, usize)> {
    let mut found = Vec::new();
    let (Some(lat), Some(lon), Some(sog)) =
        (src.channel("lat"), src.channel("lon"), src.channel("sog"))
    else {
        return found;
    };
    let t = &src.t_s;
    let n = t.len();
    let mut i = 1;
    while i < n {
        let moving_same = |j: usize| {
            lat[j] == lat[j - 1]
                && lon[j] == lon[j - 1]
                && lat[j].is_finite()
                && sog[j] > settings.stuck_sog_mps
        };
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
            let row = src.rows.get(start);
            out.warning(FindingKind::Stuck, &src.file)
                .channel("lat")
                .samples(src, start, i - start)
                .message(format!(
                    "position {}, {} unchanged for {dur:.2} s from {} while sog > {} m/s: \
                     GPS stuck; its {} repeated fixes set to NaN",
                    lat[start],
                    lon[start],
                    src.locate(row),
                    settings.stuck_sog_mps,
                    i - start - 1
                ));
            found.push((start, i));
        }
    }
    found
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Clipping runs found through the block extremes of `scan` equal those found by
    /// looking at every block, for runs across block edges, at the ends and of one sample.
    #[test]
    fn extreme_runs_from_block_extremes_equal_a_full_look() {
        let mut x: Vec<f64> = (0..2000)
            .map(|i| ((i * 7919) % 1000) as f64 * 1e-3)
            .collect();
        let (lo, hi) = (-2.0, 2.0);
        x[250..520].fill(hi);
        x[1990..].fill(lo);
        x[700] = hi;
        x[0] = lo;
        let (min, max, nan, blocks) = scan(&x);
        assert_eq!((min, max, nan, blocks.len()), (lo, hi, false, 8));
        let fast = extreme_runs(&x, min, max, Some(&blocks));
        assert_eq!(fast, extreme_runs(&x, min, max, None));
        assert_eq!(fast, [vec![(250, 270), (700, 1)], vec![(0, 1), (1990, 10)]]);
    }
}
