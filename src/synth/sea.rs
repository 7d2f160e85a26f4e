//! Irregular sea: JONSWAP and Pierson–Moskowitz wave spectra, their random-phase
//! realisation on a periodic record, and cos^n directional spreading. What the boat
//! sees of these waves (encounter frequency) is [`super::encounter`]'s job; how it
//! responds is [`super::boat`]'s.
//!
//! ```
//! use seakeep::synth::sea::{Spectrum, SpectrumKind};
//! let sea = Spectrum { kind: SpectrumKind::Jonswap { gamma: 3.3 }, hs_m: 1.0, tp_s: 5.0 };
//! // the density peaks at the peak frequency 1/Tp
//! let fp_hz = 0.2;
//! assert!(sea.density_hz(fp_hz) > sea.density_hz(0.9 * fp_hz));
//! assert!(sea.density_hz(fp_hz) > sea.density_hz(1.1 * fp_hz));
//! ```

use std::f64::consts::PI;

use rand_distr::{Distribution, StandardUniform};

use super::{SynthError, SynthRng};

/// JONSWAP peak-enhancement factor of the mean JONSWAP spectrum (Hasselmann et al. 1973).
pub const DEFAULT_GAMMA: f64 = 3.3;

/// Spectrum components below this fraction of the peak frequency carry a negligible
/// share of the energy (the PM factor `exp(-1.25 (fp/f)^4)` is below 1e-8 there).
const F_LOW_OVER_FP: f64 = 0.3;
/// Spectrum components above this multiple of the peak frequency are dropped: the
/// `f^-5` tail beyond holds well under 0.1 % of the variance.
const F_HIGH_OVER_FP: f64 = 6.0;

/// The shape of a one-dimensional wave spectrum.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum SpectrumKind {
    /// Pierson–Moskowitz (fully developed sea): JONSWAP with γ = 1.
    PiersonMoskowitz,
    /// JONSWAP (fetch-limited sea) with peak-enhancement factor γ ≥ 1.
    Jonswap {
        /// Peak-enhancement factor, 1 ≤ γ ≤ 10 (3.3 on average).
        gamma: f64,
    },
}

/// A wave spectrum given by significant wave height and peak period.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Spectrum {
    /// Shape.
    pub kind: SpectrumKind,
    /// Significant wave height Hs = 4 √m0, m.
    pub hs_m: f64,
    /// Peak period Tp, s.
    pub tp_s: f64,
}

/// One regular wave of a realisation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WaveComponent {
    /// Absolute (fixed-point) frequency, Hz; a multiple of 1/duration.
    pub f_hz: f64,
    /// Amplitude, m.
    pub amp_m: f64,
    /// Phase at t = 0, rad.
    pub phase_rad: f64,
    /// Direction of propagation relative to the mean wave direction, rad.
    pub dir_offset_rad: f64,
}

impl Spectrum {
    /// Checks Hs ≥ 0, Tp > 0 and 1 ≤ γ ≤ 10.
    ///
    /// # Errors
    /// [`SynthError::InvalidParameter`] naming the offending value.
    pub fn validate(&self) -> Result<(), SynthError> {
        if !(self.hs_m >= 0.0 && self.hs_m.is_finite()) {
            return Err(SynthError::invalid("hs_m", self.hs_m, "give Hs ≥ 0 m"));
        }
        if !(self.tp_s > 0.0 && self.tp_s.is_finite()) {
            return Err(SynthError::invalid("tp_s", self.tp_s, "give Tp > 0 s"));
        }
        if let SpectrumKind::Jonswap { gamma } = self.kind
            && !(1.0..=10.0).contains(&gamma)
        {
            return Err(SynthError::invalid(
                "gamma",
                gamma,
                "JONSWAP γ lies in 1..10",
            ));
        }
        Ok(())
    }

    /// One-sided spectral density in angular frequency, m²·s/rad.
    ///
    /// * `omega_rad_s`: angular frequency ω > 0, rad/s.
    ///
    /// Formula (DNV-RP-C205 (2010) §3.5.5): with ωp = 2π/Tp,
    /// `S_PM(ω) = 5/16 Hs² ωp⁴ ω⁻⁵ exp(-5/4 (ω/ωp)⁻⁴)` and
    /// `S_J(ω) = A_γ S_PM(ω) γ^exp(-(ω-ωp)²/(2 σ² ωp²))`, σ = 0.07 (ω ≤ ωp) or 0.09,
    /// `A_γ = 1 - 0.287 ln γ`. References: Hasselmann et al. (1973), "Measurements of
    /// wind-wave growth and swell decay during the JONSWAP", Dtsch. Hydrogr. Z. A8(12);
    /// Pierson & Moskowitz (1964), J. Geophys. Res. 69(24).
    pub fn density_rad(&self, omega_rad_s: f64) -> f64 {
        if omega_rad_s <= 0.0 {
            return 0.0;
        }
        let wp = 2.0 * PI / self.tp_s;
        let r = omega_rad_s / wp;
        let s_pm = 5.0 / 16.0
            * self.hs_m.powi(2)
            * wp.powi(4)
            * omega_rad_s.powi(-5)
            * (-1.25 * r.powi(-4)).exp();
        match self.kind {
            SpectrumKind::PiersonMoskowitz => s_pm,
            SpectrumKind::Jonswap { gamma } => {
                let sigma = if omega_rad_s <= wp { 0.07 } else { 0.09 };
                let peak = (-(omega_rad_s - wp).powi(2) / (2.0 * sigma * sigma * wp * wp)).exp();
                (1.0 - 0.287 * gamma.ln()) * s_pm * gamma.powf(peak)
            }
        }
    }

    /// One-sided spectral density in frequency, m²/Hz: `S(f) = 2π S(ω = 2πf)`.
    ///
    /// * `f_hz`: frequency, Hz.
    pub fn density_hz(&self, f_hz: f64) -> f64 {
        2.0 * PI * self.density_rad(2.0 * PI * f_hz)
    }

    /// Draws the regular waves of one realisation on the grid `k / duration_s`.
    ///
    /// * `duration_s`: record length T, s; the components are the Fourier
    ///   frequencies of a periodic record of that length, so a record of exactly T
    ///   holds each of them an integer number of times.
    /// * `spreading_n`: exponent n of the cos^n directional spreading
    ///   `D(θ) ∝ cos^n(θ)`, |θ| < π/2 (DNV-RP-C205 §3.5.8; n = 2 for wind seas);
    ///   `None` for long-crested waves.
    /// * `rng`: the random stream of the phases and directions.
    ///
    /// Returns components between 0.3 fp and 6 fp with amplitude `a = √(2 S(f) Δf)`
    /// (the deterministic-amplitude, random-phase method; Tucker et al. 1984) and a
    /// uniform phase; each has one direction drawn from D(θ) (the single-summation
    /// method, which avoids the phase locking of a double sum). The amplitudes are
    /// scaled so that Σ a²/2 = Hs²/16 exactly: `A_γ` of the formula is an
    /// approximation (within ±2 % for γ ≤ 7) and the grid truncates the tails.
    ///
    /// # Errors
    /// [`SynthError::InvalidParameter`] for an invalid spectrum, duration or spreading.
    pub fn realise(
        &self,
        duration_s: f64,
        spreading_n: Option<f64>,
        rng: &mut SynthRng,
    ) -> Result<Vec<WaveComponent>, SynthError> {
        self.validate()?;
        if !(duration_s > 0.0 && duration_s.is_finite()) {
            return Err(SynthError::invalid(
                "duration_s",
                duration_s,
                "give a duration > 0 s",
            ));
        }
        if let Some(n) = spreading_n
            && !(n > 0.0 && n <= 100.0)
        {
            return Err(SynthError::invalid(
                "spreading_n",
                n,
                "cos^n spreading needs 0 < n ≤ 100",
            ));
        }
        let df_hz = 1.0 / duration_s;
        let fp_hz = 1.0 / self.tp_s;
        let k_lo = ((F_LOW_OVER_FP * fp_hz / df_hz).ceil() as usize).max(1);
        let k_hi = (F_HIGH_OVER_FP * fp_hz / df_hz).floor() as usize;
        let mut comps: Vec<WaveComponent> = (k_lo..=k_hi)
            .map(|k| {
                let f_hz = k as f64 * df_hz;
                let amp_m = (2.0 * self.density_hz(f_hz) * df_hz).sqrt();
                let phase_rad = 2.0 * PI * uniform01(rng);
                let dir_offset_rad = spreading_n.map_or(0.0, |n| draw_cos_n(n, rng));
                WaveComponent {
                    f_hz,
                    amp_m,
                    phase_rad,
                    dir_offset_rad,
                }
            })
            .collect();
        let m0: f64 = comps.iter().map(|c| 0.5 * c.amp_m * c.amp_m).sum();
        let target_m0 = self.hs_m * self.hs_m / 16.0;
        if m0 > 0.0 {
            let scale = (target_m0 / m0).sqrt();
            comps.iter_mut().for_each(|c| c.amp_m *= scale);
        }
        Ok(comps)
    }
}

/// The JONSWAP γ that DNV-RP-C205 §3.5.5.5 recommends for a given Hs and Tp:
/// 5 for `Tp/√Hs ≤ 3.6`, `exp(5.75 - 1.15 Tp/√Hs)` up to 5, and 1 beyond (s, m).
pub fn dnv_gamma(hs_m: f64, tp_s: f64) -> f64 {
    let r = tp_s / hs_m.max(1e-9).sqrt();
    if r <= 3.6 {
        5.0
    } else if r < 5.0 {
        (5.75 - 1.15 * r).exp()
    } else {
        1.0
    }
}

/// Wave elevation at a fixed point, m, sampled at `fs_hz` for `n` samples:
/// `η(t) = Σ a_i cos(2π f_i t + φ_i)`.
///
/// Direct summation (cost n × components): meant for tests and short records; the
/// campaign synthesises by inverse FFT in [`super::boat`].
pub fn elevation_fixed(comps: &[WaveComponent], fs_hz: f64, n: usize) -> Vec<f64> {
    let mut eta_m = vec![0.0; n];
    for c in comps {
        let w = 2.0 * PI * c.f_hz / fs_hz;
        // rotate a phasor instead of calling cos per sample; renormalised each step
        let (mut re, mut im) = (c.phase_rad.cos(), c.phase_rad.sin());
        let (cw, sw) = (w.cos(), w.sin());
        for (k, e) in eta_m.iter_mut().enumerate() {
            if k % 1024 == 0 {
                let ph = c.phase_rad + w * k as f64;
                (re, im) = (ph.cos(), ph.sin());
            }
            *e += c.amp_m * re;
            (re, im) = (re * cw - im * sw, re * sw + im * cw);
        }
    }
    eta_m
}

/// A uniform draw in [0, 1).
pub(crate) fn uniform01(rng: &mut SynthRng) -> f64 {
    StandardUniform.sample(rng)
}

/// A direction offset θ ∈ (-π/2, π/2) with density ∝ cos^n θ, by rejection.
fn draw_cos_n(n: f64, rng: &mut SynthRng) -> f64 {
    loop {
        let theta = PI * (uniform01(rng) - 0.5);
        if uniform01(rng) <= theta.cos().powf(n) {
            return theta;
        }
    }
}
