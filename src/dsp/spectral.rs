//! Spectra: Welch's averaged periodogram equal to scipy.signal.welch with its defaults
//! (periodic Hann window, 256-sample segments, 50 % overlap, constant detrend,
//! one-sided density), and the dominant frequency of a signal.
//!
//! Reference: P. D. Welch, "The use of fast Fourier transform for the estimation of power
//! spectra", IEEE Trans. Audio Electroacoust. 15 (1967) 70–73.
//!
//! ```
//! use seakeep::dsp::spectral::{dominant_frequency, welch};
//! let fs = 100.0;
//! let x: Vec<f64> = (0..4096).map(|i| (2.0 * std::f64::consts::PI * 2.5 * i as f64 / fs).sin()).collect();
//! let psd = welch(&x, fs, None).unwrap();
//! assert_eq!(psd.freq_hz.len(), 129);
//! let f = dominant_frequency(&x, fs, None).unwrap();
//! assert!((f - 2.5).abs() < 0.05);
//! ```

use std::f64::consts::PI;

use realfft::RealFftPlanner;
use serde::Serialize;

use super::DspError;
use super::sos::check_signal;

/// scipy's default segment length.
pub const DEFAULT_NPERSEG: usize = 256;

/// A one-sided power spectral density.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Psd {
    /// Frequencies, Hz (`k fs / nperseg`).
    pub freq_hz: Vec<f64>,
    /// Density, units² / Hz.
    pub psd: Vec<f64>,
    /// The segment length used.
    pub nperseg: usize,
}

impl Psd {
    /// Power between `f_lo_hz` and `f_hi_hz` (inclusive bins), units², by the rectangle rule.
    pub fn band_power(&self, f_lo_hz: f64, f_hi_hz: f64) -> f64 {
        let df = self.freq_hz.get(1).copied().unwrap_or(0.0);
        self.freq_hz
            .iter()
            .zip(&self.psd)
            .filter(|(f, _)| **f >= f_lo_hz && **f <= f_hi_hz)
            .map(|(_, p)| p * df)
            .sum()
    }
}

/// Welch PSD of `x` sampled at `fs_hz` with segments of `nperseg` samples (default
/// [`DEFAULT_NPERSEG`], shortened to `x.len()` when the signal is shorter, as scipy).
///
/// Each segment has its mean removed, is multiplied by the periodic Hann window `w`,
/// transformed, and scaled by `1 / (fs Σ w²)`; one-sided bins except DC (and Nyquist for
/// even `nperseg`) are doubled; segments are averaged.
///
/// # Errors
/// An empty or non-finite signal, `fs_hz ≤ 0`, `nperseg < 2`.
pub fn welch(x: &[f64], fs_hz: f64, nperseg: Option<usize>) -> Result<Psd, DspError> {
    check_signal(x)?;
    if !(fs_hz > 0.0 && fs_hz.is_finite()) {
        return Err(DspError::invalid(format!(
            "sample rate {fs_hz} Hz must be a finite value above 0"
        )));
    }
    let nperseg = nperseg.unwrap_or(DEFAULT_NPERSEG).min(x.len());
    if nperseg < 2 {
        return Err(DspError::invalid(format!(
            "a Welch segment needs at least 2 samples, got {nperseg}"
        )));
    }
    let noverlap = nperseg / 2;
    let step = nperseg - noverlap;
    let n_seg = (x.len() - noverlap) / step;
    let window: Vec<f64> = (0..nperseg)
        .map(|i| 0.5 - 0.5 * (2.0 * PI * i as f64 / nperseg as f64).cos())
        .collect();
    let scale = 1.0 / (fs_hz * window.iter().map(|w| w * w).sum::<f64>());

    let fft = RealFftPlanner::<f64>::new().plan_fft_forward(nperseg);
    let mut seg = fft.make_input_vec();
    let mut spec = fft.make_output_vec();
    let mut scratch = fft.make_scratch_vec();
    let mut acc = vec![0.0; nperseg / 2 + 1];
    for s in 0..n_seg {
        let chunk = &x[s * step..s * step + nperseg];
        let mean = chunk.iter().sum::<f64>() / nperseg as f64;
        for ((d, v), w) in seg.iter_mut().zip(chunk).zip(&window) {
            *d = (v - mean) * w;
        }
        fft.process_with_scratch(&mut seg, &mut spec, &mut scratch)
            .map_err(|e| DspError::invalid(format!("FFT failed: {e}")))?;
        for (a, c) in acc.iter_mut().zip(&spec) {
            *a += c.norm_sqr();
        }
    }
    let last = acc.len() - 1;
    let psd: Vec<f64> = acc
        .iter()
        .enumerate()
        .map(|(k, a)| {
            let one_sided = if k == 0 || (nperseg.is_multiple_of(2) && k == last) {
                1.0
            } else {
                2.0
            };
            a * scale * one_sided / n_seg as f64
        })
        .collect();
    let freq_hz = (0..acc.len())
        .map(|k| k as f64 * fs_hz / nperseg as f64)
        .collect();
    Ok(Psd {
        freq_hz,
        psd,
        nperseg,
    })
}

/// The frequency of the highest Welch PSD bin above DC, refined by a parabola through the
/// peak and its neighbours (in log power), Hz.
///
/// # Errors
/// As [`welch`]; a constant signal has no dominant frequency.
pub fn dominant_frequency(x: &[f64], fs_hz: f64, nperseg: Option<usize>) -> Result<f64, DspError> {
    let psd = welch(x, fs_hz, nperseg)?;
    let p = &psd.psd;
    let (k, &peak) = p
        .iter()
        .enumerate()
        .skip(1)
        .max_by(|a, b| a.1.total_cmp(b.1))
        .ok_or_else(|| DspError::invalid("the signal is too short for a spectrum"))?;
    if peak <= 0.0 {
        return Err(DspError::invalid(
            "the signal is constant: it has no dominant frequency",
        ));
    }
    let df = psd.freq_hz[1];
    if k + 1 >= p.len() || p[k - 1] <= 0.0 || p[k + 1] <= 0.0 {
        return Ok(psd.freq_hz[k]);
    }
    let (a, b, c) = (p[k - 1].ln(), peak.ln(), p[k + 1].ln());
    let denom = a - 2.0 * b + c;
    let offset = if denom.abs() > 0.0 {
        0.5 * (a - c) / denom
    } else {
        0.0
    };
    Ok(psd.freq_hz[k] + offset.clamp(-0.5, 0.5) * df)
}
