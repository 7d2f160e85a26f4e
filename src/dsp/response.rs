//! Frequency response of a design on a grid: complex response, magnitude (dB), phase and
//! group delay, for digital second-order sections (scipy `sosfreqz`, `group_delay`) and
//! analog zeros/poles/gain (scipy `freqs_zpk`). Designing is [`super::design`]'s job.
//!
//! ```
//! use seakeep::dsp::design::{cheby1, BandType};
//! use seakeep::dsp::response::sos_response;
//! let sos = cheby1(2, 0.5, &[5.0], BandType::Lowpass, 200.0).unwrap();
//! let r = sos_response(&sos, &[0.0, 5.0], 200.0);
//! assert!(r[0].mag_db().abs() < 0.51);       // DC is within the 0.5 dB ripple
//! assert!((r[1].mag_db() + 0.5).abs() < 1e-9); // a Chebyshev I edge is at -ripple dB
//! ```

use std::f64::consts::PI;

use num_complex::Complex64 as C64;

use super::design::Zpk;
use super::sos::Sos;

/// The response at one frequency.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Point {
    /// Frequency, Hz.
    pub freq_hz: f64,
    /// Complex response H.
    pub h: C64,
    /// Group delay `−dφ/dω`, s.
    pub group_delay_s: f64,
}

impl Point {
    /// `20 log10 |H|`, dB.
    pub fn mag_db(&self) -> f64 {
        20.0 * self.h.norm().log10()
    }

    /// `arg H`, rad, in (−π, π].
    pub fn phase_rad(&self) -> f64 {
        self.h.arg()
    }
}

/// Response of one section `b(z)/a(z)` at `zm1 = e^{−jω}` (Horner, ascending powers).
fn section_h(s: &[f64; 6], zm1: C64) -> C64 {
    let b = (zm1 * s[2] + s[1]) * zm1 + s[0];
    let a = (zm1 * s[5] + s[4]) * zm1 + s[3];
    b / a
}

/// Group delay of one section, samples: `Re(z⁻¹B'/B) − Re(z⁻¹A'/A)` with
/// `z⁻¹B' = Σ n bₙ z⁻ⁿ`. Evaluated per polynomial rather than through scipy's convolution
/// `b ∗ reverse(a)`, which loses digits where a high-pass section nearly cancels.
fn section_gd(s: &[f64; 6], zm1: C64) -> f64 {
    let delay = |c: &[f64]| {
        let p = (zm1 * c[2] + c[1]) * zm1 + c[0];
        let dp = (zm1 * (2.0 * c[2]) + c[1]) * zm1;
        if p.norm() == 0.0 { 0.0 } else { (dp / p).re }
    };
    delay(&s[..3]) - delay(&s[3..])
}

/// Digital response of `sos` at the frequencies `freq_hz` for sample rate `fs_hz`.
pub fn sos_response(sos: &Sos, freq_hz: &[f64], fs_hz: f64) -> Vec<Point> {
    freq_hz
        .iter()
        .map(|&f| {
            let w = 2.0 * PI * f / fs_hz;
            let zm1 = C64::new(0.0, -w).exp();
            let h = sos.sections().iter().map(|s| section_h(s, zm1)).product();
            let gd: f64 = sos.sections().iter().map(|s| section_gd(s, zm1)).sum();
            Point {
                freq_hz: f,
                h,
                group_delay_s: gd / fs_hz,
            }
        })
        .collect()
}

/// Analog response of `zpk` (s-plane, rad/s) at the frequencies `freq_hz`
/// (`ω = 2π f`): `H(jω) = k Π(jω − z) / Π(jω − p)`, group delay
/// `Σₚ Re 1/(jω − p) − Σ_z Re 1/(jω − z)`.
pub fn analog_response(zpk: &Zpk, freq_hz: &[f64]) -> Vec<Point> {
    freq_hz
        .iter()
        .map(|&f| {
            let s = C64::new(0.0, 2.0 * PI * f);
            let num: C64 = zpk.z.iter().map(|z| s - z).product();
            let den: C64 = zpk.p.iter().map(|p| s - p).product();
            let gd: f64 = zpk.p.iter().map(|p| (1.0 / (s - p)).re).sum::<f64>()
                - zpk.z.iter().map(|z| (1.0 / (s - z)).re).sum::<f64>();
            Point {
                freq_hz: f,
                h: num / den * zpk.k,
                group_delay_s: gd,
            }
        })
        .collect()
}

/// `n` log-spaced frequencies from `f_min_hz` to `f_max_hz` inclusive.
pub fn log_grid(f_min_hz: f64, f_max_hz: f64, n: usize) -> Vec<f64> {
    if n < 2 {
        return vec![f_min_hz; n];
    }
    let (a, b) = (f_min_hz.ln(), f_max_hz.ln());
    (0..n)
        .map(|i| (a + (b - a) * i as f64 / (n - 1) as f64).exp())
        .collect()
}
