//! Statistics of one channel: extremes, mean, RMS, significant amplitude, dominant
//! frequency; and the wave-impact statistics of high-speed craft for vertical
//! acceleration (peaks above a threshold, A1/3, A1/10, A1/100).
//!
//! References: ITTC Recommended Procedure 7.5-02-07-02.1, *Seakeeping Experiments* (2021),
//! §single amplitudes and significant values; M. R. Riley and T. W. Coats, *A Simplified
//! Approach for Analyzing Accelerations Induced by Wave-Impacts in High-Speed Planing
//! Craft*, NSWCCD-80-TR-2012/022 (rigid-body content by a 10 Hz low-pass; A1/N is the
//! mean of the highest 1/N of the impact peaks).

use serde::Serialize;

use crate::dsp::DspError;
use crate::dsp::design::{BandType, butter};
use crate::dsp::sos::sosfiltfilt;
use crate::dsp::spectral::dominant_frequency;
use crate::ingest::units::STANDARD_GRAVITY_MPS2;

/// Statistics of one signal.
#[derive(Debug, Clone, PartialEq, Serialize, serde::Deserialize)]
pub struct ChannelStats {
    /// Largest value.
    pub max: f64,
    /// Smallest value.
    pub min: f64,
    /// Mean.
    pub mean: f64,
    /// Root mean square (about zero, not the mean).
    pub rms: f64,
    /// Standard deviation.
    pub std: f64,
    /// Mean of the highest third of the crest amplitudes above the mean, one crest per
    /// zero-upcrossing cycle (ITTC). For a sine of amplitude A it is A; for a narrow-band
    /// Gaussian signal about 2 σ.
    pub significant_amplitude: f64,
    /// Number of zero-upcrossing cycles about the mean.
    pub cycles: usize,
    /// Frequency of the highest Welch PSD bin above DC, Hz (None when the signal is too
    /// short or constant).
    pub dominant_freq_hz: Option<f64>,
}

/// The statistics of `x` sampled at `fs_hz`.
///
/// # Errors
/// An empty or non-finite signal.
pub fn channel_stats(x: &[f64], fs_hz: f64) -> Result<ChannelStats, DspError> {
    if x.is_empty() || x.iter().any(|v| !v.is_finite()) {
        return Err(DspError::Invalid(
            "statistics need a non-empty, finite signal".into(),
        ));
    }
    let n = x.len() as f64;
    let mean = x.iter().sum::<f64>() / n;
    let rms = (x.iter().map(|v| v * v).sum::<f64>() / n).sqrt();
    let std = (x.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / n).sqrt();
    let max = x.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
    let min = x.iter().cloned().fold(f64::INFINITY, f64::min);
    let mut crests = crest_amplitudes(x, mean);
    let cycles = crests.len();
    let significant_amplitude = mean_of_highest(&mut crests, 3).unwrap_or(0.0);
    let nperseg = dominant_nperseg(x.len());
    let dominant_freq_hz = dominant_frequency(x, fs_hz, Some(nperseg)).ok();
    Ok(ChannelStats {
        max,
        min,
        mean,
        rms,
        std,
        significant_amplitude,
        cycles,
        dominant_freq_hz,
    })
}

/// A segment long enough to resolve slow motion: a quarter of the record, a power of
/// two, at least 256 samples.
fn dominant_nperseg(n: usize) -> usize {
    let quarter = (n / 4).max(256).min(n);
    1 << (usize::BITS - 1 - quarter.leading_zeros())
}

/// The largest excursion above `level` in each cycle between zero-upcrossings of
/// `x − level`.
fn crest_amplitudes(x: &[f64], level: f64) -> Vec<f64> {
    let up: Vec<usize> = (1..x.len())
        .filter(|&i| x[i - 1] - level < 0.0 && x[i] - level >= 0.0)
        .collect();
    up.windows(2)
        .map(|w| {
            x[w[0]..w[1]]
                .iter()
                .fold(f64::NEG_INFINITY, |m, v| m.max(v - level))
        })
        .collect()
}

/// Mean of the highest `1/n` of `values` (at least one value), sorting them in place.
fn mean_of_highest(values: &mut [f64], n: usize) -> Option<f64> {
    if values.is_empty() {
        return None;
    }
    values.sort_by(|a, b| b.total_cmp(a));
    let k = (values.len() / n).max(1);
    Some(values[..k].iter().sum::<f64>() / k as f64)
}

/// Wave-impact statistics of a vertical acceleration record, in g.
#[derive(Debug, Clone, PartialEq, Serialize, serde::Deserialize)]
pub struct ImpactStats {
    /// Low-pass corner applied first (rigid-body content), Hz.
    pub lowpass_hz: f64,
    /// Threshold above which an excursion counts as an impact, g.
    pub threshold_g: f64,
    /// Number of impacts (excursions above the threshold).
    pub count: usize,
    /// Impacts per minute.
    pub rate_per_min: f64,
    /// Largest impact peak, g.
    pub max_g: f64,
    /// Mean of the highest third of the impact peaks, g.
    pub a1_3_g: Option<f64>,
    /// Mean of the highest tenth, g.
    pub a1_10_g: Option<f64>,
    /// Mean of the highest hundredth, g.
    pub a1_100_g: Option<f64>,
}

/// Default rigid-body low-pass of Riley and Coats, Hz.
pub const IMPACT_LOWPASS_HZ: f64 = 10.0;
/// Default impact threshold: vertical acceleration (gravity removed) above 0.5 g.
pub const IMPACT_THRESHOLD_G: f64 = 0.5;

/// Impact statistics of `accel_up_mps2` (vertical acceleration with gravity removed,
/// positive up) sampled at `fs_hz`: a 4th-order zero-phase Butterworth low-pass at
/// `lowpass_hz` (skipped when it is at or above Nyquist), then the peak of every
/// excursion above `threshold_g`, then the A1/N averages.
///
/// # Errors
/// An empty or non-finite record, or one shorter than the filter's padding.
pub fn impact_stats(
    accel_up_mps2: &[f64],
    fs_hz: f64,
    lowpass_hz: f64,
    threshold_g: f64,
) -> Result<ImpactStats, DspError> {
    let filtered = if lowpass_hz < 0.5 * fs_hz {
        let lp = butter(4, &[lowpass_hz], BandType::Lowpass, fs_hz)?;
        sosfiltfilt(&lp, accel_up_mps2)?
    } else {
        accel_up_mps2.to_vec()
    };
    let thr = threshold_g * STANDARD_GRAVITY_MPS2;
    let mut peaks = Vec::new();
    let mut current: Option<f64> = None;
    for &v in &filtered {
        if v > thr {
            current = Some(current.map_or(v, |c: f64| c.max(v)));
        } else if let Some(c) = current.take() {
            peaks.push(c / STANDARD_GRAVITY_MPS2);
        }
    }
    if let Some(c) = current {
        peaks.push(c / STANDARD_GRAVITY_MPS2);
    }
    let duration_min = filtered.len() as f64 / fs_hz / 60.0;
    let max_g = peaks.iter().cloned().fold(0.0, f64::max);
    let count = peaks.len();
    Ok(ImpactStats {
        lowpass_hz,
        threshold_g,
        count,
        rate_per_min: count as f64 / duration_min,
        max_g,
        a1_3_g: mean_of_highest(&mut peaks, 3),
        a1_10_g: mean_of_highest(&mut peaks, 10),
        a1_100_g: mean_of_highest(&mut peaks, 100),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    #[test]
    fn a_sine_has_its_amplitude_as_significant_amplitude() {
        let fs = 100.0;
        let x: Vec<f64> = (0..10_000)
            .map(|i| 0.3 + 2.0 * (2.0 * PI * 0.7 * i as f64 / fs).sin())
            .collect();
        let s = channel_stats(&x, fs).unwrap();
        assert!(
            (s.significant_amplitude - 2.0).abs() < 1e-3,
            "{}",
            s.significant_amplitude
        );
        assert!((s.mean - 0.3).abs() < 1e-3);
        assert!((s.std - 2.0 / 2f64.sqrt()).abs() < 1e-3);
        assert!((s.dominant_freq_hz.unwrap() - 0.7).abs() < 0.02);
        assert!((s.max - 2.3).abs() < 1e-3 && (s.min + 1.7).abs() < 1e-3);
        // Upcrossings at k / 0.7 s for k = 1..=69 inside 100 s: 68 whole cycles between them.
        assert_eq!(s.cycles, 68);
    }

    #[test]
    fn impacts_are_counted_and_averaged() {
        // 100 half-sine pulses of 80 ms at 1 s spacing; heights 1..=100 × 0.05 g + 0.5 g.
        let fs = 400.0;
        let mut x = vec![0.0; (101.0 * fs) as usize];
        let width = (0.08 * fs) as usize;
        for k in 0..100 {
            let h = (0.5 + 0.05 * (k + 1) as f64) * STANDARD_GRAVITY_MPS2;
            let start = ((k as f64 + 0.5) * fs) as usize;
            for j in 0..width {
                x[start + j] = h * (PI * j as f64 / width as f64).sin();
            }
        }
        // No low-pass here (corner above Nyquist) so the peaks are exact.
        let s = impact_stats(&x, fs, 1e9, 0.5).unwrap();
        assert_eq!(s.count, 100);
        let top = |n: usize| (0..n).map(|i| 0.5 + 0.05 * (100 - i) as f64).sum::<f64>() / n as f64;
        // Peaks are sampled: a half-sine of 32 samples peaks at its 16th sample exactly.
        assert!((s.a1_10_g.unwrap() - top(10)).abs() < 1e-9);
        assert!((s.a1_100_g.unwrap() - top(1)).abs() < 1e-9);
        assert!((s.a1_3_g.unwrap() - top(33)).abs() < 1e-9);
        assert!((s.max_g - 5.5).abs() < 1e-9);
    }
}
