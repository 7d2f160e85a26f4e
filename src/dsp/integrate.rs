//! Integration of measured rates and accelerations: cumulative trapezoid, mean and linear
//! detrend, the paper's time-domain chain (filter, then integrate and high-pass at each
//! stage) and a frequency-domain band-limited integrator. Which method a trial uses is
//! `motion`'s choice; the filters themselves come from [`super::design`].
//!
//! References: the seed paper, §3 (second-order Chebyshev high-pass 0.5 Hz and low-pass
//! 5 Hz, integrated to velocity and position); A. Brandt and R. Brincker, "Integrating
//! time signals in frequency domain – Comparison with time domain integration",
//! Measurement 58 (2014) 511–519.
//!
//! ```
//! use seakeep::dsp::integrate::cumulative_trapezoid;
//! // ∫ 2t dt = t², exact for the trapezoid rule on a linear integrand.
//! let dt = 0.1;
//! let v: Vec<f64> = (0..11).map(|i| 2.0 * i as f64 * dt).collect();
//! let x = cumulative_trapezoid(&v, dt);
//! assert!((x[10] - 1.0).abs() < 1e-12);
//! ```

use std::f64::consts::PI;

use num_complex::Complex64 as C64;
use realfft::RealFftPlanner;
use serde::{Deserialize, Serialize};

use super::DspError;
use super::sos::{Sos, SosFilter, check_signal, sosfiltfilt};

/// Cumulative trapezoidal integral with a zero initial value (scipy
/// `cumulative_trapezoid(y, dx=dt, initial=0)`): `out[i] = out[i−1] + dt (y[i] + y[i−1]) / 2`.
/// Exact for piecewise-linear integrands; error O(dt²) otherwise.
pub fn cumulative_trapezoid(y: &[f64], dt: f64) -> Vec<f64> {
    let mut out = Vec::with_capacity(y.len());
    let mut acc = 0.0;
    if let Some(&first) = y.first() {
        out.push(0.0);
        let mut prev = first;
        for &v in &y[1..] {
            acc += dt * (v + prev) / 2.0;
            out.push(acc);
            prev = v;
        }
    }
    out
}

/// Removes the mean (scipy `detrend(type='constant')`), in place.
pub fn detrend_mean(x: &mut [f64]) {
    if x.is_empty() {
        return;
    }
    let mean = x.iter().sum::<f64>() / x.len() as f64;
    x.iter_mut().for_each(|v| *v -= mean);
}

/// Removes the least-squares straight line (scipy `detrend(type='linear')`), in place.
pub fn detrend_linear(x: &mut [f64]) {
    let n = x.len();
    if n < 2 {
        detrend_mean(x);
        return;
    }
    // Fit against i − (n−1)/2, whose mean is zero, so the two coefficients decouple.
    let c = (n - 1) as f64 / 2.0;
    let mean = x.iter().sum::<f64>() / n as f64;
    let (mut sxy, mut sxx) = (0.0, 0.0);
    for (i, v) in x.iter().enumerate() {
        let u = i as f64 - c;
        sxy += u * (v - mean);
        sxx += u * u;
    }
    let slope = sxy / sxx;
    for (i, v) in x.iter_mut().enumerate() {
        *v -= mean + slope * (i as f64 - c);
    }
}

/// Causal (as the paper's real-time filter blocks) or zero-phase (forward–backward).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Phase {
    /// One forward pass: the phase lag of the paper's filters.
    Causal,
    /// Forward–backward ([`sosfiltfilt`]): no phase lag, squared magnitude.
    ZeroPhase,
}

/// Filters `x` with each design in turn, causally or zero-phase.
///
/// # Errors
/// As [`sosfiltfilt`] (a signal shorter than the padding, NaN).
pub fn apply(filters: &[Sos], x: &[f64], phase: Phase) -> Result<Vec<f64>, DspError> {
    check_signal(x)?;
    let mut y = x.to_vec();
    for sos in filters {
        match phase {
            Phase::Causal => SosFilter::new(sos).process(&mut y),
            Phase::ZeroPhase => y = sosfiltfilt(sos, &y)?,
        }
    }
    Ok(y)
}

/// The paper's integration chain: `x` is cleaned by `prefilters` (for heave acceleration,
/// the high-pass 0.5 Hz and low-pass 5 Hz), then `stages` times integrated by the
/// trapezoid rule and high-passed by `drift` to remove the integration drift.
///
/// Returns `stages + 1` signals: the filtered input, then each integral (velocity and
/// displacement for acceleration, angle for a rate).
///
/// # Errors
/// A non-positive `fs_hz`, an empty or non-finite signal, a signal shorter than the
/// zero-phase padding.
pub fn integrate_chain(
    x: &[f64],
    fs_hz: f64,
    prefilters: &[Sos],
    drift: &Sos,
    stages: usize,
    phase: Phase,
) -> Result<Vec<Vec<f64>>, DspError> {
    check_rate(fs_hz)?;
    let dt = 1.0 / fs_hz;
    let mut out = Vec::with_capacity(stages + 1);
    out.push(apply(prefilters, x, phase)?);
    for k in 0..stages {
        let integral = cumulative_trapezoid(&out[k], dt);
        out.push(apply(std::slice::from_ref(drift), &integral, phase)?);
    }
    Ok(out)
}

fn check_rate(fs_hz: f64) -> Result<(), DspError> {
    if fs_hz > 0.0 && fs_hz.is_finite() {
        Ok(())
    } else {
        Err(DspError::invalid(format!(
            "sample rate {fs_hz} Hz must be a finite value above 0"
        )))
    }
}

/// Options of the frequency-domain integrator, with documented defaults.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct FftIntegrator {
    /// Pass band `[low, high]`, Hz: outside it the output is zero.
    pub band_hz: [f64; 2],
    /// Width of each raised-cosine edge as a fraction of its band edge: the gain rises
    /// from 0 at `low (1 − taper)` to 1 at `low`, and falls from 1 at `high` to 0 at
    /// `high (1 + taper)`.
    pub taper: f64,
    /// Fraction of the record under the cosine ends of the Tukey window applied before the
    /// transform (0 = rectangular). It keeps the record's ends from leaking across the band.
    pub tukey_alpha: f64,
}

impl FftIntegrator {
    /// Default edge taper: a quarter of each edge frequency.
    pub const DEFAULT_TAPER: f64 = 0.25;
    /// Default Tukey fraction: 2.5 % of the record at each end.
    pub const DEFAULT_TUKEY_ALPHA: f64 = 0.05;

    /// An integrator for `band_hz` with the default taper and window.
    pub fn new(band_hz: [f64; 2]) -> Self {
        FftIntegrator {
            band_hz,
            taper: Self::DEFAULT_TAPER,
            tukey_alpha: Self::DEFAULT_TUKEY_ALPHA,
        }
    }

    /// Gain of the band edges at `f_hz` (0 outside, 1 inside, raised cosine between).
    pub fn band_gain(&self, f_hz: f64) -> f64 {
        let [lo, hi] = self.band_hz;
        let lo0 = lo * (1.0 - self.taper);
        let hi1 = hi * (1.0 + self.taper);
        if f_hz <= lo0 || f_hz >= hi1 || f_hz <= 0.0 {
            0.0
        } else if f_hz < lo {
            0.5 * (1.0 - (PI * (f_hz - lo0) / (lo - lo0)).cos())
        } else if f_hz <= hi {
            1.0
        } else {
            0.5 * (1.0 + (PI * (f_hz - hi) / (hi1 - hi)).cos())
        }
    }

    /// Integrates `x` (sampled at `fs_hz`) `order` times inside the band: the signal is
    /// linearly detrended and Tukey-windowed, transformed, divided by `(j 2π f)^order`
    /// and weighted by [`FftIntegrator::band_gain`], and transformed back. `order = 0`
    /// is a zero-phase band-pass.
    ///
    /// # Errors
    /// An invalid band (not `0 < low < high < fs/2`), a taper outside `[0, 1)`, a Tukey
    /// fraction outside `[0, 1]`, an order above 4, an empty or non-finite signal.
    pub fn integrate(&self, x: &[f64], fs_hz: f64, order: u32) -> Result<Vec<f64>, DspError> {
        if order > 4 {
            return Err(DspError::invalid(format!(
                "integration order {order} is above 4"
            )));
        }
        self.transform(x, fs_hz, -(order as i32))
    }

    /// Differentiates `x` `order` times inside the band, the inverse of
    /// [`FftIntegrator::integrate`] on band-limited signals: multiplies by `(j 2π f)^order`
    /// with the same detrend, window and band edges, so derivatives of the integrator's
    /// outputs are consistent with them and carry no noise from outside the band.
    ///
    /// # Errors
    /// As [`FftIntegrator::integrate`].
    pub fn differentiate(&self, x: &[f64], fs_hz: f64, order: u32) -> Result<Vec<f64>, DspError> {
        if order > 4 {
            return Err(DspError::invalid(format!(
                "differentiation order {order} is above 4"
            )));
        }
        self.transform(x, fs_hz, order as i32)
    }

    /// Multiplies the band-weighted spectrum of `x` by `(j 2π f)^power`.
    fn transform(&self, x: &[f64], fs_hz: f64, power: i32) -> Result<Vec<f64>, DspError> {
        check_signal(x)?;
        check_rate(fs_hz)?;
        self.validate(fs_hz)?;
        let n = x.len();
        let n_fft = fast_len(n);
        let mut buf = vec![0.0; n_fft];
        buf[..n].copy_from_slice(x);
        detrend_linear(&mut buf[..n]);
        apply_tukey(&mut buf[..n], self.tukey_alpha);

        let mut planner = RealFftPlanner::<f64>::new();
        let fwd = planner.plan_fft_forward(n_fft);
        let inv = planner.plan_fft_inverse(n_fft);
        let mut spec = fwd.make_output_vec();
        fwd.process(&mut buf, &mut spec)
            .map_err(|e| DspError::invalid(format!("FFT failed: {e}")))?;
        let df = fs_hz / n_fft as f64;
        let last = spec.len() - 1;
        for (k, c) in spec.iter_mut().enumerate() {
            let f = k as f64 * df;
            let g = self.band_gain(f);
            *c = if g == 0.0 || (k == last && n_fft.is_multiple_of(2)) {
                C64::new(0.0, 0.0)
            } else {
                *c * g * C64::new(0.0, 2.0 * PI * f).powi(power)
            };
        }
        inv.process(&mut spec, &mut buf)
            .map_err(|e| DspError::invalid(format!("inverse FFT failed: {e}")))?;
        buf.truncate(n);
        let scale = 1.0 / n_fft as f64;
        buf.iter_mut().for_each(|v| *v *= scale);
        Ok(buf)
    }

    fn validate(&self, fs_hz: f64) -> Result<(), DspError> {
        let [lo, hi] = self.band_hz;
        let nyquist = fs_hz / 2.0;
        if !(lo > 0.0 && lo < hi && hi < nyquist) {
            return Err(DspError::invalid(format!(
                "integration band [{lo}, {hi}] Hz must satisfy 0 < low < high < Nyquist {nyquist} Hz"
            )));
        }
        if !(0.0..1.0).contains(&self.taper) {
            return Err(DspError::invalid(format!(
                "band taper {} must be in [0, 1)",
                self.taper
            )));
        }
        if !(0.0..=1.0).contains(&self.tukey_alpha) {
            return Err(DspError::invalid(format!(
                "Tukey fraction {} must be in [0, 1]",
                self.tukey_alpha
            )));
        }
        Ok(())
    }
}

/// Tukey (tapered cosine) window with cosine fraction `alpha`, applied in place.
fn apply_tukey(x: &mut [f64], alpha: f64) {
    let n = x.len();
    if alpha <= 0.0 || n < 3 {
        return;
    }
    let width = alpha * (n - 1) as f64 / 2.0;
    for (i, v) in x.iter_mut().enumerate() {
        let d = (i as f64).min((n - 1 - i) as f64);
        if d < width {
            *v *= 0.5 * (1.0 - (PI * d / width).cos());
        }
    }
}

/// The smallest length ≥ `n` whose prime factors are 2, 3 and 5 (fast for the FFT).
fn fast_len(n: usize) -> usize {
    let mut m = n.max(1);
    loop {
        let mut r = m;
        for p in [2, 3, 5] {
            while r.is_multiple_of(p) {
                r /= p;
            }
        }
        if r == 1 {
            return m;
        }
        m += 1;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fast_len_is_5_smooth() {
        assert_eq!(fast_len(7), 8);
        assert_eq!(fast_len(121), 125);
        assert_eq!(fast_len(60000), 60000);
    }

    #[test]
    fn linear_detrend_removes_a_line_exactly() {
        let mut x: Vec<f64> = (0..100).map(|i| 3.0 - 0.25 * i as f64).collect();
        detrend_linear(&mut x);
        assert!(x.iter().all(|v| v.abs() < 1e-12));
    }
}
