//! Heave (position, velocity, acceleration) from the world-vertical acceleration: the
//! frequency-domain band-limited double integration (default), the paper's chain of
//! filters and trapezoid integrations (zero-phase or causal as in the paper), and the
//! automatic choice of the band from the spectrum.

use serde::{Deserialize, Serialize};

use crate::dsp::DspError;
use crate::dsp::design::IirSpec;
use crate::dsp::integrate::{FftIntegrator, Phase, integrate_chain};
use crate::dsp::sos::Sos;
use crate::dsp::spectral::welch;

/// How heave is integrated from acceleration.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum HeaveMethod {
    /// Band-limited integration in the frequency domain ([`FftIntegrator`]).
    #[default]
    Fft,
    /// The paper's chain, each filter run forward and backward (no phase lag).
    Chain,
    /// The paper's chain with causal filters, as its real-time filter blocks did.
    ChainCausal,
}

impl HeaveMethod {
    /// The name used in trial files and summaries.
    pub fn name(self) -> &'static str {
        match self {
            HeaveMethod::Fft => "fft",
            HeaveMethod::Chain => "chain",
            HeaveMethod::ChainCausal => "chain-causal",
        }
    }
}

/// The filters of the paper's chain: `prefilters` clean the acceleration (high-pass
/// 0.5 Hz and low-pass 5 Hz), `drift` follows each integration.
#[derive(Debug, Clone, PartialEq)]
pub struct ChainFilters {
    /// Applied to the acceleration, in order.
    pub prefilters: Vec<IirSpec>,
    /// Applied after each integration.
    pub drift: IirSpec,
}

/// Heave at the reference point, up positive.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Heave {
    /// Position, m.
    pub position_m: Vec<f64>,
    /// Velocity, m/s.
    pub velocity_mps: Vec<f64>,
    /// Acceleration, band-limited as the position, m/s².
    pub accel_mps2: Vec<f64>,
}

/// The band found by [`auto_band`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, serde::Deserialize)]
pub struct AutoBand {
    /// Chosen `[low, high]`, Hz.
    pub band_hz: [f64; 2],
    /// Peak of the velocity spectrum, Hz.
    pub peak_hz: f64,
    /// Frequency resolution of the spectrum used, Hz.
    pub resolution_hz: f64,
}

/// Below the velocity-spectrum peak the band extends down to where the spectrum falls to
/// this fraction of the peak.
const LOW_EDGE_FRACTION: f64 = 1e-2;
/// The band's low edge is at least the velocity-spectrum peak divided by this.
const LOW_EDGE_RATIO: f64 = 6.0;
/// Above the peak, where the spectrum falls to this fraction.
const HIGH_EDGE_FRACTION: f64 = 1e-3;

/// Chooses the integration band from the spectrum of the vertical acceleration, so that
/// one rule serves a planing boat's 0.5–5 Hz and a ship's 0.03–0.3 Hz.
///
/// The velocity spectrum `S_a / (2πf)²` (Welch, segments of a quarter of the record,
/// smoothed over a sixth of an octave) is searched for its peak between the lowest
/// frequency a segment resolves (four periods) and 0.4 `fs`. The band spans every
/// frequency where the smoothed spectrum is at least 1 % of the peak below it and 0.1 %
/// above it; but if the spectrum rises again towards the lowest frequencies (the `1/f²`
/// and steeper signature of integrated bias drift and random walk), the band stops at the
/// minimum before that rise.
///
/// # Errors
/// A record shorter than 64 samples or non-finite samples.
pub fn auto_band(a_up: &[f64], fs_hz: f64) -> Result<AutoBand, DspError> {
    if a_up.len() < 64 {
        return Err(DspError::invalid(format!(
            "automatic band needs at least 64 samples, got {}",
            a_up.len()
        )));
    }
    let nperseg = (a_up.len() / 4).next_power_of_two().min(a_up.len());
    let psd = welch(a_up, fs_hz, Some(nperseg))?;
    let df = fs_hz / nperseg as f64;
    let (f_min, f_max) = (4.0 * df, 0.4 * fs_hz);
    let (freq, sv): (Vec<f64>, Vec<f64>) = psd
        .freq_hz
        .iter()
        .zip(&psd.psd)
        .filter(|(f, _)| **f >= f_min && **f <= f_max)
        .map(|(f, s)| (*f, s / (2.0 * std::f64::consts::PI * f).powi(2)))
        .unzip();
    let sv = smooth_log(&freq, &sv, 2f64.powf(1.0 / 12.0));
    if sv.is_empty() {
        return Err(DspError::invalid("the spectrum is empty"));
    }
    // Integrated drift and random walk make the spectrum rise monotonically towards the
    // lowest frequencies; a real low-frequency peak falls again. Walk up from the bottom
    // while the spectrum keeps falling: if it fell by more than 2x, that is noise, and
    // the motion's peak is searched above it.
    let (mut i, mut i_m) = (0, 0);
    while i + 1 < sv.len() && sv[i + 1] <= 1.2 * sv[i_m] {
        i += 1;
        if sv[i] < sv[i_m] {
            i_m = i;
        }
    }
    let start = if sv[0] > 2.0 * sv[i_m] { i_m } else { 0 };
    let Some(i_peak) = (start..sv.len()).max_by(|&a, &b| sv[a].total_cmp(&sv[b])) else {
        return Err(DspError::invalid("the spectrum is empty"));
    };
    let peak = sv[i_peak];
    if peak.is_nan() || peak <= 0.0 {
        return Err(DspError::invalid("the vertical acceleration has no power"));
    }
    // Never below a sixth of the peak: integrated sensor noise grows as f^-4 in
    // displacement, and a record's real motion below that carries little velocity.
    let floor = freq.partition_point(|&f| f < freq[i_peak] / LOW_EDGE_RATIO);
    let lo = (start.max(floor)..=i_peak)
        .find(|&i| sv[i] >= LOW_EDGE_FRACTION * peak)
        .unwrap_or(i_peak);
    let hi = (i_peak..sv.len())
        .rev()
        .find(|&i| sv[i] >= HIGH_EDGE_FRACTION * peak)
        .unwrap_or(i_peak);
    let hi = (hi + 1).min(sv.len() - 1);
    Ok(AutoBand {
        band_hz: [freq[lo], freq[hi].max(freq[lo] * 1.5).min(f_max)],
        peak_hz: freq[i_peak],
        resolution_hz: df,
    })
}

/// Mean of `y` over `[f / r, f r]` around each frequency (log-frequency smoothing).
fn smooth_log(f: &[f64], y: &[f64], r: f64) -> Vec<f64> {
    let (mut lo, mut hi, mut sum) = (0, 0, 0.0);
    f.iter()
        .map(|&fc| {
            while hi < f.len() && f[hi] <= fc * r {
                sum += y[hi];
                hi += 1;
            }
            while f[lo] < fc / r {
                sum -= y[lo];
                lo += 1;
            }
            sum / (hi - lo) as f64
        })
        .collect()
}

/// Heave by band-limited integration in the frequency domain.
///
/// # Errors
/// An invalid band, a non-finite or empty signal.
pub fn heave_fft(a_up: &[f64], fs_hz: f64, band_hz: [f64; 2]) -> Result<Heave, DspError> {
    let integ = FftIntegrator::new(band_hz);
    Ok(Heave {
        position_m: integ.integrate(a_up, fs_hz, 2)?,
        velocity_mps: integ.integrate(a_up, fs_hz, 1)?,
        accel_mps2: integ.integrate(a_up, fs_hz, 0)?,
    })
}

/// Heave by the paper's chain: prefilter, then twice integrate and high-pass.
///
/// # Errors
/// A filter that cannot be designed at `fs_hz`, a signal shorter than the zero-phase
/// padding, non-finite samples.
pub fn heave_chain(
    a_up: &[f64],
    fs_hz: f64,
    filters: &ChainFilters,
    phase: Phase,
) -> Result<Heave, DspError> {
    let pre: Vec<Sos> = filters
        .prefilters
        .iter()
        .map(|s| s.digital_sos(fs_hz))
        .collect::<Result<_, _>>()?;
    let drift = filters.drift.digital_sos(fs_hz)?;
    let mut out = integrate_chain(a_up, fs_hz, &pre, &drift, 2, phase)?.into_iter();
    let (Some(accel_mps2), Some(velocity_mps), Some(position_m)) =
        (out.next(), out.next(), out.next())
    else {
        return Err(DspError::invalid(
            "integration chain returned fewer than 3 stages",
        ));
    };
    Ok(Heave {
        position_m,
        velocity_mps,
        accel_mps2,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    fn accel_of(amps: &[(f64, f64)], fs: f64, n: usize) -> (Vec<f64>, Vec<f64>) {
        let mut a = vec![0.0; n];
        let mut z = vec![0.0; n];
        for (i, (ai, zi)) in a.iter_mut().zip(z.iter_mut()).enumerate() {
            let t = i as f64 / fs;
            for (k, &(f, amp)) in amps.iter().enumerate() {
                let w = 2.0 * PI * f;
                let ph = k as f64;
                *zi += amp * (w * t + ph).sin();
                *ai -= amp * w * w * (w * t + ph).sin();
            }
        }
        (a, z)
    }

    #[test]
    fn auto_band_brackets_a_planing_boat_and_a_ship() {
        let (a, _) = accel_of(&[(0.8, 0.1), (1.6, 0.03), (3.0, 0.01)], 200.0, 60_000);
        let b = auto_band(&a, 200.0).unwrap();
        assert!(b.band_hz[0] < 0.8 && b.band_hz[0] > 0.1, "{b:?}");
        assert!(b.band_hz[1] > 3.0, "{b:?}");
        assert!((b.peak_hz - 0.8).abs() < 0.05, "{b:?}");
        let (a, _) = accel_of(&[(0.07, 2.0), (0.12, 1.0)], 10.0, 18_000);
        let b = auto_band(&a, 10.0).unwrap();
        assert!(b.band_hz[0] < 0.07 && b.band_hz[0] > 0.005, "{b:?}");
        assert!(b.band_hz[1] > 0.12 && b.band_hz[1] < 4.0, "{b:?}");
    }

    #[test]
    fn fft_heave_recovers_sines_and_their_derivatives() {
        let fs = 200.0;
        let (a, z) = accel_of(&[(0.8, 0.1), (2.0, 0.03)], fs, 40_000);
        let h = heave_fft(&a, fs, [0.4, 5.0]).unwrap();
        let mid = 4000..36_000;
        let rms = |e: &mut dyn Iterator<Item = f64>| {
            let v: Vec<f64> = e.collect();
            (v.iter().map(|x| x * x).sum::<f64>() / v.len() as f64).sqrt()
        };
        let err = rms(&mut mid.clone().map(|i| h.position_m[i] - z[i]));
        let scale = rms(&mut mid.clone().map(|i| z[i]));
        assert!(err / scale < 0.01, "position error {}", err / scale);
        let aerr = rms(&mut mid.clone().map(|i| h.accel_mps2[i] - a[i]));
        let ascale = rms(&mut mid.clone().map(|i| a[i]));
        assert!(aerr / ascale < 0.01, "accel error {}", aerr / ascale);
    }
}
