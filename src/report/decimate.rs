//! Min/max decimation per pixel column, so a million samples draw fast and still show
//! every peak. What is drawn, and how, is the figures' job.
//!
//! Each run of consecutive samples that falls into one pixel column is reduced to at
//! most four: its first, its minimum, its maximum and its last sample, in their original
//! order (the "M4" reduction of Jugel et al., *M4: a visualization-oriented time series
//! data aggregation*, VLDB 2014). The polyline through them lights exactly the pixels
//! the full polyline lights, so no peak and no trough is lost.
//!
//! ```
//! use seakeep::report::decimate::min_max_per_column;
//! let x: Vec<f64> = (0..1_000_000).map(|i| i as f64 * 1e-3).collect();
//! let y: Vec<f64> = x.iter().map(|t| (t * 7.0).sin()).collect();
//! let (xd, yd) = min_max_per_column(&x, &y, (0.0, 1000.0), 800);
//! assert!(xd.len() <= 4 * 800);
//! assert_eq!(yd.iter().cloned().fold(f64::MIN, f64::max), y.iter().cloned().fold(f64::MIN, f64::max));
//! ```

/// Reduces `(x, y)` to at most four samples per pixel column.
///
/// * `x`, `y` — sample abscissae and values, equal lengths (extra samples of the longer
///   one are ignored). `x` is normally increasing; if it is not, samples are still
///   grouped into runs of consecutive samples in the same column, so nothing is lost.
/// * `x_range` — the abscissa span mapped onto the columns; samples outside it are
///   clamped into the first or last column.
/// * `columns` — the number of pixel columns (the plot width in pixels); at least 1.
///
/// Returns the kept abscissae and values, in their original order. Samples where `x`
/// or `y` is not finite are skipped. When there are fewer than `4 × columns` samples
/// the input is returned unchanged (less the non-finite ones).
pub fn min_max_per_column(
    x: &[f64],
    y: &[f64],
    x_range: (f64, f64),
    columns: usize,
) -> (Vec<f64>, Vec<f64>) {
    let n = x.len().min(y.len());
    let finite = |i: &usize| x[*i].is_finite() && y[*i].is_finite();
    let columns = columns.max(1);
    if n <= 4 * columns {
        return (0..n).filter(finite).map(|i| (x[i], y[i])).unzip();
    }
    let (x0, x1) = x_range;
    let span = x1 - x0;
    let scale = if span > 0.0 && span.is_finite() {
        columns as f64 / span
    } else {
        0.0
    };
    let column_of = |xi: f64| (((xi - x0) * scale).floor().max(0.0) as usize).min(columns - 1);
    let kept = if x[..n].is_sorted() && x[0].is_finite() && x[n - 1].is_finite() {
        sorted_runs(&x[..n], &y[..n], columns, column_of)
    } else {
        sequential_runs(&x[..n], &y[..n], column_of)
    };
    kept.iter().map(|&i| (x[i], y[i])).unzip()
}

/// Increasing, finite x: each column is one slice, found by bisection, then scanned
/// for its extremes without computing any column index (several times faster).
fn sorted_runs(
    x: &[f64],
    y: &[f64],
    columns: usize,
    column_of: impl Fn(f64) -> usize,
) -> Vec<usize> {
    let mut kept = Vec::with_capacity(4 * columns + 4);
    let mut start = 0;
    while start < x.len() {
        let c = column_of(x[start]);
        let end = start + x[start..].partition_point(|&v| column_of(v) <= c);
        let mut run: Option<Run> = None;
        for (i, &v) in y.iter().enumerate().take(end).skip(start) {
            if !v.is_finite() {
                continue;
            }
            match &mut run {
                Some(r) => r.push(i, v),
                None => run = Some(Run::new(c, i, v)),
            }
        }
        if let Some(r) = run {
            r.flush(&mut kept);
        }
        start = end;
    }
    kept
}

/// Any x: runs of consecutive samples in the same column, non-finite samples skipped.
fn sequential_runs(x: &[f64], y: &[f64], column_of: impl Fn(f64) -> usize) -> Vec<usize> {
    let mut kept = Vec::new();
    let mut run: Option<Run> = None;
    for i in (0..x.len()).filter(|&i| x[i].is_finite() && y[i].is_finite()) {
        let c = column_of(x[i]);
        match &mut run {
            Some(r) if r.column == c => r.push(i, y[i]),
            _ => {
                if let Some(r) = run.take() {
                    r.flush(&mut kept);
                }
                run = Some(Run::new(c, i, y[i]));
            }
        }
    }
    if let Some(r) = run {
        r.flush(&mut kept);
    }
    kept
}

/// The indices of the first, minimum, maximum and last sample of one column's run.
struct Run {
    column: usize,
    first: usize,
    last: usize,
    min: (usize, f64),
    max: (usize, f64),
}

impl Run {
    fn new(column: usize, i: usize, y: f64) -> Self {
        Run {
            column,
            first: i,
            last: i,
            min: (i, y),
            max: (i, y),
        }
    }

    fn push(&mut self, i: usize, y: f64) {
        self.last = i;
        if y < self.min.1 {
            self.min = (i, y);
        }
        if y > self.max.1 {
            self.max = (i, y);
        }
    }

    /// Appends the run's distinct indices in increasing order.
    fn flush(self, kept: &mut Vec<usize>) {
        let mut idx = [self.first, self.min.0, self.max.0, self.last];
        idx.sort_unstable();
        for (k, &i) in idx.iter().enumerate() {
            if k == 0 || i != idx[k - 1] {
                kept.push(i);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A deterministic noisy signal with sharp spikes (a slamming-like record).
    fn signal(n: usize) -> (Vec<f64>, Vec<f64>) {
        let mut state = 0x2545_f491_u64;
        let x: Vec<f64> = (0..n).map(|i| i as f64 / 200.0).collect();
        let y = x
            .iter()
            .enumerate()
            .map(|(i, t)| {
                state ^= state << 13;
                state ^= state >> 7;
                state ^= state << 17;
                let noise = (state % 1000) as f64 / 1000.0 - 0.5;
                let spike = if i % 7919 == 0 { 25.0 } else { 0.0 };
                (t * 1.3).sin() * 3.0 + noise + spike
            })
            .collect();
        (x, y)
    }

    fn extremes(v: &[f64]) -> (f64, f64) {
        v.iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &y| {
                (a.min(y), b.max(y))
            })
    }

    #[test]
    fn keeps_global_and_per_column_extremes_first_and_last() {
        let (x, y) = signal(200_000);
        let range = (x[0], x[x.len() - 1]);
        let columns = 640;
        let (xd, yd) = min_max_per_column(&x, &y, range, columns);
        assert!(xd.len() <= 4 * columns, "{} kept", xd.len());
        assert!(xd.len() >= 2 * columns, "{} kept", xd.len());
        assert_eq!(extremes(&yd), extremes(&y));
        assert_eq!((xd[0], yd[0]), (x[0], y[0]));
        assert_eq!(xd[xd.len() - 1], x[x.len() - 1]);
        // Every column's min and max, found independently by brute force, is kept.
        let w = (range.1 - range.0) / columns as f64;
        for c in 0..columns {
            let inside = |t: f64| {
                let k = (((t - range.0) / w).floor() as usize).min(columns - 1);
                k == c
            };
            let col: Vec<f64> = x
                .iter()
                .zip(&y)
                .filter(|(t, _)| inside(**t))
                .map(|(_, v)| *v)
                .collect();
            let kept: Vec<f64> = xd
                .iter()
                .zip(&yd)
                .filter(|(t, _)| inside(**t))
                .map(|(_, v)| *v)
                .collect();
            assert_eq!(extremes(&kept), extremes(&col), "column {c}");
        }
        // Order is preserved (the polyline is not scrambled).
        assert!(xd.windows(2).all(|w| w[0] <= w[1]));
    }

    #[test]
    fn short_series_pass_through_and_non_finite_are_skipped() {
        let x = [0.0, 1.0, 2.0, 3.0];
        let y = [1.0, f64::NAN, 3.0, -1.0];
        let (xd, yd) = min_max_per_column(&x, &y, (0.0, 3.0), 10);
        assert_eq!(xd, vec![0.0, 2.0, 3.0]);
        assert_eq!(yd, vec![1.0, 3.0, -1.0]);
    }

    #[test]
    fn sorted_and_sequential_paths_agree_and_skip_nan() {
        let (x, mut y) = signal(50_000);
        y[20_000] = f64::NAN;
        let range = (x[0], x[x.len() - 1]);
        let sorted = min_max_per_column(&x, &y, range, 300);
        // One non-finite x forces the sequential path over the same samples.
        let mut x2 = x.clone();
        x2.push(f64::NAN);
        let mut y2 = y.clone();
        y2.push(0.0);
        let sequential = min_max_per_column(&x2, &y2, range, 300);
        assert_eq!(sorted, sequential);
        assert!(sorted.1.iter().all(|v| v.is_finite()));
    }

    #[test]
    fn degenerate_range_and_unsorted_x_lose_nothing() {
        let (x, y) = signal(10_000);
        let (_, yd) = min_max_per_column(&x, &y, (5.0, 5.0), 100);
        assert_eq!(extremes(&yd), extremes(&y));
        let xr: Vec<f64> = x.iter().rev().cloned().collect();
        let (xd, yd) = min_max_per_column(&xr, &y, (x[0], x[x.len() - 1]), 100);
        assert_eq!(extremes(&yd), extremes(&y));
        assert!(xd.len() <= 400);
    }
}
