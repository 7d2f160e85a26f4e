//! One time base per trial: the uniform grid of the IMU source, fitted to its stamps, and
//! linear interpolation of slower channels onto it inside their coverage only. Checking the
//! stamps (gaps, duplicates) is `quality`'s job, done before.

use rayon::prelude::*;

/// The time base of a trial.
#[derive(Debug, Clone, PartialEq)]
pub struct TimeBase {
    /// Source time of grid point 0, s.
    pub origin_s: f64,
    /// Grid period, s.
    pub dt_s: f64,
    /// Grid points.
    pub len: usize,
    /// RMS deviation of the stamps from the fitted grid, s.
    pub jitter_rms_s: f64,
    /// Largest deviation, s.
    pub jitter_max_s: f64,
    /// Whether the source was interpolated (jitter above tolerance) rather than placed.
    pub resampled: bool,
}

impl TimeBase {
    /// Grid times since the origin, s (written in parallel: a long log's grid is tens of
    /// megabytes).
    pub fn times(&self) -> Vec<f64> {
        (0..self.len)
            .into_par_iter()
            .map(|k| k as f64 * self.dt_s)
            .collect()
    }
}

/// Fits a uniform grid to strictly increasing stamps `t_s` with nominal interval
/// `dt_nominal_s` (their median interval, or a declared rate's period), and decides how
/// samples go onto it.
///
/// Each stamp gets a grid index: the previous one plus its interval in nominal periods,
/// rounded (at least 1), so that a gap of whole samples keeps the indices after it and a
/// clock that drifts does not slip an index. The grid is then the least-squares line
/// `t ≈ t_0 + a + b n` (so a logger whose clock runs 10⁻⁵ fast does not drift by a sample
/// an hour), and the residuals are the jitter. With `max |residual| <= tolerance * b`,
/// samples are *placed* at their index (no value changes; indices no stamp reached are
/// NaN). Otherwise the source is *resampled*: interpolated linearly onto the grid by
/// [`interpolate`] (the caller bridges no gap).
///
/// Returns the time base and the grid index of each stamp (meaningful when placed):
/// `None` when they are consecutive (stamp `i` at grid point `i`, the usual case, for
/// which no index vector is made).
///
/// # Example
/// ```
/// use seakeep::ingest::align::fit_time_base;
/// // 100 Hz with a missing sample after the third: placed, one index skipped.
/// let (base, idx) = fit_time_base(&[5.0, 5.01, 5.02, 5.04], 0.01, 0.05);
/// assert_eq!(idx.as_deref(), Some(&[0, 1, 2, 4][..]));
/// assert!(!base.resampled && base.len == 5 && (base.dt_s - 0.01).abs() < 1e-12);
/// // None missing: consecutive.
/// assert!(fit_time_base(&[5.0, 5.01, 5.02], 0.01, 0.05).1.is_none());
/// ```
pub fn fit_time_base(
    t_s: &[f64],
    dt_nominal_s: f64,
    tolerance: f64,
) -> (TimeBase, Option<Vec<usize>>) {
    debug_assert!(t_s.len() >= 2 && dt_nominal_s > 0.0);
    let t0 = t_s[0];
    let (sums, offsets) = line_sums(t_s, dt_nominal_s);
    // Every index is at least its stamp's position: all equal exactly when they sum alike.
    let consecutive = sums.k == sums.n * (sums.n - 1) / 2;
    let (a, b) = sums.line(dt_nominal_s);
    // The residuals, and the indices again (from the same steps) where they are needed.
    let mut idx = if consecutive {
        Vec::new()
    } else {
        vec![0usize; t_s.len()]
    };
    let residuals = |(c, slots): (usize, &mut [usize])| {
        let range = c * CHUNK..((c + 1) * CHUNK).min(t_s.len());
        let (mut sq, mut max) = (0.0, 0.0_f64);
        let mut k = offsets[c];
        for i in range.clone() {
            k += steps(t_s, i, dt_nominal_s);
            let e = t_s[i] - t0 - (a + b * k as f64);
            sq += e * e;
            max = max.max(e.abs());
            if let Some(slot) = slots.get_mut(i - range.start) {
                *slot = k;
            }
        }
        (sq, max)
    };
    let parts: Vec<(f64, f64)> = if consecutive {
        (0..offsets.len())
            .into_par_iter()
            .map(|c| residuals((c, &mut [])))
            .collect()
    } else {
        idx.par_chunks_mut(CHUNK)
            .enumerate()
            .map(residuals)
            .collect()
    };
    let (sq, max) = parts
        .into_iter()
        .fold((0.0, 0.0_f64), |(s, m), (sq, max)| (s + sq, m.max(max)));
    let jitter_rms_s = (sq / t_s.len() as f64).sqrt();
    let resampled = max > tolerance * b;
    let span = t_s[t_s.len() - 1] - t0;
    let last = if consecutive {
        t_s.len() - 1
    } else {
        idx[t_s.len() - 1]
    };
    let (origin_s, len) = if resampled {
        (t0, (span / b).floor() as usize + 1)
    } else {
        (t0 + a, last + 1)
    };
    let base = TimeBase {
        origin_s,
        dt_s: b,
        len,
        jitter_rms_s,
        jitter_max_s: max,
        resampled,
    };
    (base, (!consecutive).then_some(idx))
}

/// Grid points a stretch may hold beyond twice its records: a dropout of this many samples
/// (11 minutes at 100 Hz) is kept whatever the record's length.
pub const GRID_SLACK: usize = 1 << 16;

/// The longest stretch of records whose grid they fill at least half of, when the whole
/// record does not: the bound that keeps a clock jump (1e6 s after ten seconds of data)
/// from allocating a grid of 10⁸ empty samples. `None` when the record's grid, at the
/// nominal interval `dt_s`, is at most `2 n + GRID_SLACK` points for its `n` increasing
/// stamps; otherwise the range of stamps to keep, the longest `i..=j` with
/// `grid(j) - grid(i) + 1 <= 2 (j - i + 1) + GRID_SLACK`.
///
/// With `h(k) = grid(k) - 2k` the condition is `h(i) >= h(j) - GRID_SLACK - 1`; the first
/// such `i` is the first where the prefix maximum of `h` reaches that value, found by
/// bisection: `O(n log n)` time, `O(n)` memory, bounded by the input.
///
/// ```
/// use seakeep::ingest::align::densest_stretch;
/// // 100 Hz: 300 stamps, then the clock jumps by 10⁶ s and 100 more follow.
/// let mut t: Vec<f64> = (0..300).map(|k| k as f64 * 0.01).collect();
/// t.extend((0..100).map(|k| 1e6 + k as f64 * 0.01));
/// assert_eq!(densest_stretch(&t, 0.01), Some(0..300));
/// // A 5-minute dropout in a short record is kept.
/// let t: Vec<f64> = (0..400).map(|k| k as f64 * 0.01 + if k < 300 { 0.0 } else { 300.0 }).collect();
/// assert_eq!(densest_stretch(&t, 0.01), None);
/// ```
pub fn densest_stretch(t_s: &[f64], dt_s: f64) -> Option<std::ops::Range<usize>> {
    let n = t_s.len();
    // Grid index of each stamp, in a pass that allocates nothing: the usual record fills
    // its grid and returns here.
    let grid = || {
        (0..n).scan(0usize, move |k, i| {
            *k = k.saturating_add(steps(t_s, i, dt_s));
            Some(*k)
        })
    };
    let bound = n.saturating_mul(2).saturating_add(GRID_SLACK);
    if grid()
        .last()
        .is_none_or(|last| last.saturating_add(1) <= bound)
    {
        return None;
    }
    let h = |k: usize, g: usize| g as i128 - 2 * k as i128;
    let prefix_max: Vec<i128> = grid()
        .enumerate()
        .scan(i128::MIN, |m, (k, g)| {
            *m = (*m).max(h(k, g));
            Some(*m)
        })
        .collect();
    let mut best = 0..1;
    for (j, g) in grid().enumerate() {
        let need = h(j, g) - GRID_SLACK as i128 - 1;
        let i = prefix_max.partition_point(|&p| p < need);
        if i <= j && j + 1 - i > best.len() {
            best = i..j + 1;
        }
    }
    Some(best)
}

/// Samples per chunk of the parallel passes over stamps. Fixed, so that the partial sums
/// and their order, and with them every result bit, do not depend on the thread count.
const CHUNK: usize = 1 << 16;

/// Grid steps from stamp `i - 1` to stamp `i` (0 for the first): the interval in nominal
/// periods, rounded, at least 1. Intervals are positive: `+ 0.5` and truncation round half
/// up, without a libm call.
#[inline(always)]
fn steps(t_s: &[f64], i: usize, dt_s: f64) -> usize {
    if i == 0 {
        0
    } else {
        (((t_s[i] - t_s[i - 1]) / dt_s + 0.5) as usize).max(1)
    }
}

/// The sums of the least-squares line through (grid index, stamp), and the grid index
/// before each [`CHUNK`] (its first stamp's index minus that stamp's steps). Each stamp's
/// index is the previous one plus its [`steps`]: the chunks sum with indices counted from
/// their own start, in parallel, and their sums are then shifted to the true indices
/// (`Σ(k + o) = Σk + n o`, and so on), exactly for the integer sums.
fn line_sums(t_s: &[f64], dt_s: f64) -> (LineSums, Vec<usize>) {
    let t0 = t_s[0];
    let parts: Vec<(LineSums, usize)> = (0..t_s.len().div_ceil(CHUNK))
        .into_par_iter()
        .map(|c| {
            let mut sums = LineSums::default();
            let mut k = 0usize;
            for i in c * CHUNK..((c + 1) * CHUNK).min(t_s.len()) {
                k += steps(t_s, i, dt_s);
                let (kk, dt) = (k as u128, t_s[i] - t0);
                sums.n += 1;
                sums.k += kk;
                sums.kk += kk * kk;
                sums.t += dt;
                sums.kt += k as f64 * dt;
            }
            (sums, k)
        })
        .collect();
    let mut offsets = Vec::with_capacity(parts.len());
    let mut total = LineSums::default();
    let mut offset = 0usize;
    for (part, steps) in &parts {
        let o = offset as u128;
        total.n += part.n;
        total.k += part.k + part.n * o;
        total.kk += part.kk + 2 * o * part.k + part.n * o * o;
        total.t += part.t;
        total.kt += part.kt + offset as f64 * part.t;
        offsets.push(offset);
        offset += steps;
    }
    (total, offsets)
}

/// Sums for the least-squares line `t - t_0 ≈ a + b k`: the index sums exact in integers,
/// the time sums in f64 over fixed chunks (the same bits whatever the thread count).
#[derive(Debug, Default, Clone, Copy)]
struct LineSums {
    n: u128,
    k: u128,
    kk: u128,
    t: f64,
    kt: f64,
}

impl LineSums {
    /// `(a, b)`; `(0, fallback_b)` when all indices are equal. The centred sums are formed
    /// exactly for the indices (`n Σk² - (Σk)²` in integers) and with a 4:1 cancellation
    /// at worst for the times, so the fit keeps about 13 digits.
    fn line(&self, fallback_b: f64) -> (f64, f64) {
        let n = self.n as f64;
        let sxx_n = self.n * self.kk - self.k * self.k; // n * Σ(k - k̄)², exact
        if sxx_n == 0 {
            return (0.0, fallback_b);
        }
        let mean_k = self.k as f64 / n;
        let mean_t = self.t / n;
        let sxy = self.kt - mean_k * self.t;
        let b = sxy * n / sxx_n as f64;
        (mean_t - b * mean_k, b)
    }
}

/// Places `values` at grid indices `idx`; grid points no sample reached are NaN.
pub fn place(values: &[f64], idx: &[usize], len: usize) -> Vec<f64> {
    let mut out = vec![f64::NAN; len];
    for (&k, &v) in idx.iter().zip(values) {
        if let Some(o) = out.get_mut(k) {
            *o = v;
        }
    }
    out
}

/// Linear interpolation of samples `(t_s, values)` (strictly increasing times, in the same
/// time base as `grid_s`) at increasing `grid_s`. A grid point outside `[t_0, t_last]` is NaN
/// (never extrapolated), and so is one inside an interval longer than `max_interval_s` (a
/// gap is not bridged). With `wrap = Some(period)` the values are angles: they are unwrapped
/// before interpolating and wrapped back into `[lo, lo + period)` after, `lo = wrap_lo`.
pub fn interpolate(
    t_s: &[f64],
    values: &[f64],
    grid_s: &[f64],
    max_interval_s: f64,
    wrap: Option<(f64, f64)>,
) -> Vec<f64> {
    let mut out = vec![f64::NAN; grid_s.len()];
    if t_s.is_empty() {
        return out;
    }
    let unwrapped;
    let v: &[f64] = match wrap {
        Some((_, period)) => {
            unwrapped = unwrap(values, period);
            &unwrapped
        }
        None => values,
    };
    let mut j = 0;
    for (o, &g) in out.iter_mut().zip(grid_s) {
        if g < t_s[0] || g > t_s[t_s.len() - 1] {
            continue;
        }
        while j + 1 < t_s.len() && t_s[j + 1] < g {
            j += 1;
        }
        if t_s[j] == g || j + 1 == t_s.len() {
            *o = v[j];
            continue;
        }
        if t_s[j + 1] == g {
            *o = v[j + 1];
            continue;
        }
        let (ta, tb) = (t_s[j], t_s[j + 1]);
        if tb - ta > max_interval_s {
            continue;
        }
        let w = (g - ta) / (tb - ta);
        *o = v[j] + w * (v[j + 1] - v[j]);
    }
    if let Some((lo, period)) = wrap {
        for o in out.iter_mut().filter(|o| o.is_finite()) {
            *o = lo + (*o - lo).rem_euclid(period);
        }
    }
    out
}

/// Removes jumps larger than half a period between consecutive finite angles.
fn unwrap(values: &[f64], period: f64) -> Vec<f64> {
    let mut out = Vec::with_capacity(values.len());
    let mut offset = 0.0;
    let mut prev: Option<f64> = None;
    for &v in values {
        if !v.is_finite() {
            out.push(v);
            continue;
        }
        if let Some(p) = prev {
            let d = v - p;
            offset -= period * (d / period).round();
        }
        prev = Some(v);
        out.push(v + offset);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A long epoch-stamped log whose clock runs 10⁻⁵ fast, with dropped samples and a
    /// gap: the fitted period and origin against the generating ones, and the indices.
    #[test]
    fn the_grid_of_a_drifting_clock_with_gaps() {
        let (t0, dt) = (1.78e9, 0.005 * (1.0 + 1e-5));
        let k: Vec<usize> = (0..3_000_000)
            .filter(|k| k % 1000 != 7 && !(1_200_000..1_200_400).contains(k))
            .collect();
        // Jitter of ±0.2 µs, deterministic.
        let t: Vec<f64> = k
            .iter()
            .map(|&k| t0 + 0.25 + k as f64 * dt + 2e-7 * (((k * 7919) % 11) as f64 / 5.0 - 1.0))
            .collect();
        let (base, idx) = fit_time_base(&t, 0.005, 0.05);
        assert_eq!(idx, Some(k));
        assert!(!base.resampled);
        // Measured: period to 2.4e-15 relative, origin exact; the jitter is the ±0.2 µs put
        // in plus the 0.24 µs resolution of f64 seconds in 2026.
        assert!(((base.dt_s - dt) / dt).abs() < 1e-13, "{}", base.dt_s);
        assert!(
            (base.origin_s - (t0 + 0.25)).abs() < 2.5e-7,
            "{}",
            base.origin_s - t0
        );
        assert!(
            base.jitter_max_s < 4.5e-7 && base.jitter_max_s > 1e-7,
            "{}",
            base.jitter_max_s
        );
        assert_eq!(base.len, 3_000_000);
    }

    #[test]
    fn unwrap_crosses_north() {
        let two_pi = std::f64::consts::TAU;
        let v = [6.2, 0.05, 0.1];
        let u = unwrap(&v, two_pi);
        assert!((u[1] - (0.05 + two_pi)).abs() < 1e-12);
        // Midway between 6.2 and 0.05 + 2π, which is already inside [0, 2π).
        let out = interpolate(&[0.0, 1.0], &v[..2], &[0.5], 2.0, Some((0.0, two_pi)));
        let expect = (6.2 + 0.05 + two_pi) / 2.0; // 6.2666, inside [0, 2π)
        assert!((out[0] - expect).abs() < 1e-12, "{} vs {expect}", out[0]);
    }
}
