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
    /// Grid times since the origin, s.
    pub fn times(&self) -> Vec<f64> {
        (0..self.len).map(|k| k as f64 * self.dt_s).collect()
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
/// Returns the time base and the grid index of each stamp (meaningful when placed).
///
/// # Example
/// ```
/// use seakeep::ingest::align::fit_time_base;
/// // 100 Hz with a missing sample after the third: placed, one index skipped.
/// let (base, idx) = fit_time_base(&[5.0, 5.01, 5.02, 5.04], 0.01, 0.05);
/// assert_eq!(idx, [0, 1, 2, 4]);
/// assert!(!base.resampled && base.len == 5 && (base.dt_s - 0.01).abs() < 1e-12);
/// ```
pub fn fit_time_base(t_s: &[f64], dt_nominal_s: f64, tolerance: f64) -> (TimeBase, Vec<usize>) {
    debug_assert!(t_s.len() >= 2 && dt_nominal_s > 0.0);
    let t0 = t_s[0];
    let idx = grid_indices(t_s, dt_nominal_s);
    let (a, b) = least_squares_line(t_s, &idx, dt_nominal_s);
    let (sq, max) = fixed_chunks(t_s.len())
        .map(|r| {
            let (mut sq, mut max) = (0.0, 0.0_f64);
            for (&k, t) in idx[r.clone()].iter().zip(&t_s[r]) {
                let e = t - t0 - (a + b * k as f64);
                sq += e * e;
                max = max.max(e.abs());
            }
            (sq, max)
        })
        .collect::<Vec<_>>()
        .into_iter()
        .fold((0.0, 0.0_f64), |(s, m), (sq, max)| (s + sq, m.max(max)));
    let jitter_rms_s = (sq / t_s.len() as f64).sqrt();
    let resampled = max > tolerance * b;
    let span = t_s[t_s.len() - 1] - t0;
    let (origin_s, len) = if resampled {
        (t0, (span / b).floor() as usize + 1)
    } else {
        (t0 + a, idx.last().map_or(1, |k| k + 1))
    };
    let base = TimeBase {
        origin_s,
        dt_s: b,
        len,
        jitter_rms_s,
        jitter_max_s: max,
        resampled,
    };
    (base, idx)
}

/// Samples per chunk of the parallel passes over stamps. Fixed, so that the partial sums
/// and their order, and with them every result bit, do not depend on the thread count.
const CHUNK: usize = 1 << 16;

/// Index ranges of `len` samples in [`CHUNK`]s, as a parallel iterator.
fn fixed_chunks(len: usize) -> impl IndexedParallelIterator<Item = std::ops::Range<usize>> {
    (0..len.div_ceil(CHUNK))
        .into_par_iter()
        .map(move |c| c * CHUNK..((c + 1) * CHUNK).min(len))
}

/// Grid index of each stamp: the previous one plus the interval in nominal periods, rounded
/// (at least 1). Chunks count their steps in parallel, then add the steps before them.
fn grid_indices(t_s: &[f64], dt_s: f64) -> Vec<usize> {
    // Intervals are positive: `+ 0.5` and truncation round half up, without a libm call.
    let steps = |i: usize| (((t_s[i] - t_s[i - 1]) / dt_s + 0.5) as usize).max(1);
    let mut idx = vec![0usize; t_s.len()];
    let totals: Vec<usize> = idx
        .par_chunks_mut(CHUNK)
        .enumerate()
        .map(|(c, chunk)| {
            let mut k = 0;
            for (j, slot) in chunk.iter_mut().enumerate() {
                let i = c * CHUNK + j;
                if i > 0 {
                    k += steps(i);
                }
                *slot = k;
            }
            k
        })
        .collect();
    let mut offsets = Vec::with_capacity(totals.len());
    let mut acc = 0;
    // A chunk's first stamp already counts its step from the last stamp before it: the
    // offset is that stamp's index.
    for total in &totals {
        offsets.push(acc);
        acc += total;
    }
    idx.par_chunks_mut(CHUNK)
        .zip(offsets)
        .enumerate()
        .for_each(|(c, (chunk, offset))| {
            if c > 0 {
                chunk.iter_mut().for_each(|k| *k += offset);
            }
        });
    idx
}

/// Least-squares `t - t_0 ≈ a + b n` over (index, stamp) pairs, centred for accuracy;
/// `(0, fallback_b)` when all indices are equal.
fn least_squares_line(t_s: &[f64], idx: &[usize], fallback_b: f64) -> (f64, f64) {
    let t0 = t_s[0];
    let n = t_s.len() as f64;
    let sums = |f: &(dyn Fn(usize) -> f64 + Sync)| -> f64 {
        fixed_chunks(t_s.len())
            .map(|r| r.map(f).sum::<f64>())
            .collect::<Vec<_>>()
            .iter()
            .sum()
    };
    let mean_n = sums(&|i| idx[i] as f64) / n;
    let mean_t = sums(&|i| t_s[i] - t0) / n;
    let (sxy, sxx) = fixed_chunks(t_s.len())
        .map(|r| {
            let (mut sxy, mut sxx) = (0.0, 0.0);
            for i in r {
                let dx = idx[i] as f64 - mean_n;
                sxy += dx * (t_s[i] - t0 - mean_t);
                sxx += dx * dx;
            }
            (sxy, sxx)
        })
        .collect::<Vec<_>>()
        .into_iter()
        .fold((0.0, 0.0), |(a, b), (x, y)| (a + x, b + y));
    if sxx > 0.0 {
        let b = sxy / sxx;
        (mean_t - b * mean_n, b)
    } else {
        (0.0, fallback_b)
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
