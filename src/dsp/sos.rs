//! Filtering with second-order sections: causal filtering with explicit state (so a
//! long log streams in chunks with the same result as one pass), the steady-state
//! initial conditions `sosfilt_zi`, and zero-phase forward–backward filtering equal to
//! scipy.signal.sosfiltfilt with its defaults. Designing the sections is
//! [`super::design`]'s job.
//!
//! Each section is the transposed direct form II of scipy's `sosfilt`:
//! `y = b0 x + z0; z0 = b1 x − a1 y + z1; z1 = b2 x − a2 y`. Cascades of up to eight
//! sections run sixteen samples at a time through the equivalent block state-space form
//! ([`super::sos_block`]), which equals the direct form up to rounding; the direct form
//! remains for longer cascades and where the block form would be less accurate.
//!
//! ```
//! use seakeep::dsp::design::{cheby1, BandType};
//! use seakeep::dsp::sos::{sosfilt, SosFilter};
//! let sos = cheby1(2, 0.5, &[5.0], BandType::Lowpass, 200.0).unwrap();
//! let x: Vec<f64> = (0..1000).map(|i| (i as f64 * 0.05).sin()).collect();
//! // Streaming in two chunks gives the one-pass result exactly.
//! let mut f = SosFilter::new(&sos);
//! let mut y = x.clone();
//! f.process(&mut y[..300]);
//! f.process(&mut y[300..]);
//! assert_eq!(y, sosfilt(&sos, &x).unwrap());
//! ```

use serde::Serialize;

use super::DspError;
use super::sos_block::{Backward, BlockSos, BlockState, Forward, L};

/// Second-order sections `[b0, b1, b2, a0, a1, a2]`, normalised so that `a0 = 1`.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(transparent)]
pub struct Sos {
    sections: Vec<[f64; 6]>,
}

impl Sos {
    /// Sections from rows `[b0, b1, b2, a0, a1, a2]`; each row is divided by its `a0`.
    ///
    /// # Panics
    /// Never on designs from [`super::design`]; use [`Sos::try_new`] for user rows.
    pub fn new(sections: Vec<[f64; 6]>) -> Self {
        Self::try_new(sections).expect("designed sections have a0 != 0")
    }

    /// Sections from user-supplied rows, checked: at least one row, finite values, `a0 != 0`.
    ///
    /// # Errors
    /// An empty list, a non-finite coefficient or `a0 = 0`, naming the row.
    pub fn try_new(mut sections: Vec<[f64; 6]>) -> Result<Self, DspError> {
        if sections.is_empty() {
            return Err(DspError::invalid("a filter needs at least one section"));
        }
        for (i, s) in sections.iter_mut().enumerate() {
            if s.iter().any(|c| !c.is_finite()) {
                return Err(DspError::invalid(format!(
                    "section {i} has a non-finite coefficient: {s:?}"
                )));
            }
            let a0 = s[3];
            if a0 == 0.0 {
                return Err(DspError::invalid(format!("section {i} has a0 = 0: {s:?}")));
            }
            if a0 != 1.0 {
                for c in s.iter_mut() {
                    *c /= a0;
                }
            }
        }
        Ok(Sos { sections })
    }

    /// The rows `[b0, b1, b2, 1, a1, a2]`.
    pub fn sections(&self) -> &[[f64; 6]] {
        &self.sections
    }

    /// How many sections.
    pub fn n_sections(&self) -> usize {
        self.sections.len()
    }

    /// Padding length of [`sosfiltfilt`]'s default odd extension: `3 · ntaps`, with
    /// `ntaps = 2 · n_sections + 1 − min(#(b2 = 0), #(a2 = 0))` as scipy.
    pub fn default_padlen(&self) -> usize {
        let b2_zero = self.sections.iter().filter(|s| s[2] == 0.0).count();
        let a2_zero = self.sections.iter().filter(|s| s[5] == 0.0).count();
        3 * (2 * self.n_sections() + 1 - b2_zero.min(a2_zero))
    }
}

/// Rejects empty signals and non-finite samples, naming the first bad sample.
pub(crate) fn check_signal(x: &[f64]) -> Result<(), DspError> {
    if x.is_empty() {
        return Err(DspError::invalid("the signal is empty"));
    }
    if let Some(i) = x.iter().position(|v| !v.is_finite()) {
        return Err(DspError::invalid(format!(
            "sample {i} of the signal is {} (NaN and infinite values cannot be filtered; \
             fill or cut the gap first)",
            x[i]
        )));
    }
    Ok(())
}

/// A causal SOS filter with its state, for streaming a signal through in chunks.
///
/// With the block kernel, blocks are aligned to the sample index since the filter was
/// made, so any chunking gives the one-pass result exactly; each call costs at least
/// one block's work, so feed chunks of many samples.
#[derive(Debug, Clone)]
pub struct SosFilter {
    sos: Sos,
    /// The state after the last sample processed.
    zi: Vec<[f64; 2]>,
    /// The block kernel and where the stream is in its block, if it applies.
    block: Option<(BlockSos, BlockState)>,
}

impl SosFilter {
    /// A filter at rest (zero state).
    pub fn new(sos: &Sos) -> Self {
        Self::starting(sos, vec![[0.0; 2]; sos.n_sections()])
    }

    fn starting(sos: &Sos, zi: Vec<[f64; 2]>) -> Self {
        let block = BlockSos::new(sos.sections()).map(|b| (b, BlockState::new(&zi)));
        SosFilter {
            sos: sos.clone(),
            zi,
            block,
        }
    }

    /// A filter starting from the given state (one `[z0, z1]` per section).
    ///
    /// # Errors
    /// A state of the wrong length.
    pub fn with_state(sos: &Sos, zi: Vec<[f64; 2]>) -> Result<Self, DspError> {
        if zi.len() != sos.n_sections() {
            return Err(DspError::invalid(format!(
                "initial state has {} sections, the filter has {}",
                zi.len(),
                sos.n_sections()
            )));
        }
        Ok(Self::starting(sos, zi))
    }

    /// The current state, one `[z0, z1]` per section.
    pub fn state(&self) -> &[[f64; 2]] {
        &self.zi
    }

    /// Filters `x` in place (overwrites it with the output), carrying the state on.
    /// Samples are not checked here: a NaN propagates. The checked entry points are
    /// [`sosfilt`] and [`sosfiltfilt`].
    pub fn process(&mut self, x: &mut [f64]) {
        let sos = self.sos.sections();
        match &mut self.block {
            Some((b, st)) => {
                b.process(st, &mut Forward(x));
                // The state after the pending part of the block, from its start.
                st.block_start(&mut self.zi);
                let mut rest = [0.0; L];
                let rest = &mut rest[..st.pending().len()];
                rest.copy_from_slice(st.pending());
                run(sos, &mut self.zi, rest);
            }
            None => run(sos, &mut self.zi, x),
        }
    }
}

/// The direct form: dispatches to the fastest kernel for this machine and section count.
pub(super) fn run(sos: &[[f64; 6]], zi: &mut [[f64; 2]], x: &mut [f64]) {
    run_dir::<false>(sos, zi, x);
}

/// As [`run`], from the last sample to the first (the backward pass of [`sosfiltfilt`],
/// without reversing the buffer twice).
pub(super) fn run_backward(sos: &[[f64; 6]], zi: &mut [[f64; 2]], x: &mut [f64]) {
    run_dir::<true>(sos, zi, x);
}

fn run_dir<const REV: bool>(sos: &[[f64; 6]], zi: &mut [[f64; 2]], x: &mut [f64]) {
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("fma") {
        // SAFETY: the CPU supports FMA (checked just above), the only requirement of
        // `run_fma`'s `target_feature`.
        unsafe { run_fma::<REV>(sos, zi, x) };
        return;
    }
    run_with::<Plain, REV>(sos, zi, x);
}

/// The FMA build of the kernels: fused multiply–adds shorten each section's recurrence
/// from four dependent operations to two and halve the instruction count. Results differ
/// from the plain kernel by rounding only (a few ulps per section).
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "fma")]
fn run_fma<const REV: bool>(sos: &[[f64; 6]], zi: &mut [[f64; 2]], x: &mut [f64]) {
    run_with::<Fused, REV>(sos, zi, x);
}

/// One transposed-direct-form-II section, with or without fused multiply–adds.
trait Section {
    fn step(c: &[f64; 6], z: &mut [f64; 2], x: f64) -> f64;
}

/// Separate multiplies and adds, in scipy's order of operations.
struct Plain;
/// Fused multiply–adds (only called where the CPU has FMA).
struct Fused;

impl Section for Plain {
    #[inline(always)]
    fn step(c: &[f64; 6], z: &mut [f64; 2], x: f64) -> f64 {
        let y = c[0] * x + z[0];
        z[0] = c[1] * x - c[4] * y + z[1];
        z[1] = c[2] * x - c[5] * y;
        y
    }
}

impl Section for Fused {
    #[inline(always)]
    fn step(c: &[f64; 6], z: &mut [f64; 2], x: f64) -> f64 {
        let y = c[0].mul_add(x, z[0]);
        z[0] = (-c[4]).mul_add(y, c[1].mul_add(x, z[1]));
        z[1] = (-c[5]).mul_add(y, c[2] * x);
        y
    }
}

/// A kernel whose section count is known at compile time keeps the state in registers;
/// the general loop serves longer cascades.
#[inline(always)]
fn run_with<K: Section, const REV: bool>(sos: &[[f64; 6]], zi: &mut [[f64; 2]], x: &mut [f64]) {
    match sos.len() {
        1 => run_fixed::<K, REV, 1>(sos, zi, x),
        2 => run_fixed::<K, REV, 2>(sos, zi, x),
        3 => run_fixed::<K, REV, 3>(sos, zi, x),
        4 => run_fixed::<K, REV, 4>(sos, zi, x),
        5 => run_fixed::<K, REV, 5>(sos, zi, x),
        6 => run_fixed::<K, REV, 6>(sos, zi, x),
        7 => run_fixed::<K, REV, 7>(sos, zi, x),
        8 => run_fixed::<K, REV, 8>(sos, zi, x),
        _ => run_general::<K, REV>(sos, zi, x),
    }
}

/// Visits `x` front to back, or back to front when `REV`.
#[inline(always)]
fn each<const REV: bool>(x: &mut [f64], mut f: impl FnMut(&mut f64)) {
    if REV {
        x.iter_mut().rev().for_each(&mut f);
    } else {
        x.iter_mut().for_each(&mut f);
    }
}

#[inline(always)]
fn run_fixed<K: Section, const REV: bool, const S: usize>(
    sos: &[[f64; 6]],
    zi: &mut [[f64; 2]],
    x: &mut [f64],
) {
    let mut c = [[0.0; 6]; S];
    c.copy_from_slice(sos);
    let mut z = [[0.0; 2]; S];
    z.copy_from_slice(zi);
    each::<REV>(x, |v| {
        let mut xc = *v;
        for s in 0..S {
            xc = K::step(&c[s], &mut z[s], xc);
        }
        *v = xc;
    });
    zi.copy_from_slice(&z);
}

#[inline(always)]
fn run_general<K: Section, const REV: bool>(sos: &[[f64; 6]], zi: &mut [[f64; 2]], x: &mut [f64]) {
    each::<REV>(x, |v| {
        let mut xc = *v;
        for (c, z) in sos.iter().zip(zi.iter_mut()) {
            xc = K::step(c, z, xc);
        }
        *v = xc;
    });
}

/// Causal filtering from rest (scipy.signal.sosfilt).
///
/// # Errors
/// An empty signal or a non-finite sample.
pub fn sosfilt(sos: &Sos, x: &[f64]) -> Result<Vec<f64>, DspError> {
    check_signal(x)?;
    let mut y = x.to_vec();
    SosFilter::new(sos).process(&mut y);
    Ok(y)
}

/// Initial state for a step response at steady state (scipy.signal.sosfilt_zi): filtering
/// a constant `c` from state `c · zi` outputs `c · H(1)` from the first sample on.
///
/// Per section, `zi` solves `(I − Aᵀ) zi = b[1:] − a[1:] b0` (scipy `lfilter_zi`),
/// scaled by the DC gain of the sections before it.
pub fn sosfilt_zi(sos: &Sos) -> Vec<[f64; 2]> {
    let mut scale = 1.0;
    sos.sections()
        .iter()
        .map(|s| {
            let [b0, b1, b2, _, a1, a2] = *s;
            let (r0, r1) = (b1 - a1 * b0, b2 - a2 * b0);
            // (1 + a1) z0 − z1 = r0 ; a2 z0 + z1 = r1.
            let z0 = (r0 + r1) / (1.0 + a1 + a2);
            let z1 = r1 - a2 * z0;
            let zi = [scale * z0, scale * z1];
            scale *= (b0 + b1 + b2) / (1.0 + a1 + a2);
            zi
        })
        .collect()
}

/// Zero-phase forward–backward filtering, equal to scipy.signal.sosfiltfilt with its
/// defaults: odd extension of [`Sos::default_padlen`] samples at both ends, each pass
/// started from [`sosfilt_zi`] scaled by its first sample. The magnitude response is
/// squared and the phase is zero.
///
/// # Errors
/// An empty signal, a non-finite sample, or a signal not longer than the padding.
pub fn sosfiltfilt(sos: &Sos, x: &[f64]) -> Result<Vec<f64>, DspError> {
    sosfiltfilt_padded(sos, x, sos.default_padlen())
}

/// [`sosfiltfilt`] with an explicit odd-extension length (`padlen = 0` for none).
///
/// # Errors
/// As [`sosfiltfilt`].
pub fn sosfiltfilt_padded(sos: &Sos, x: &[f64], padlen: usize) -> Result<Vec<f64>, DspError> {
    check_signal(x)?;
    let n = x.len();
    if padlen > 0 && n <= padlen {
        return Err(DspError::invalid(format!(
            "the signal has {n} samples; zero-phase filtering needs more than the padding of \
             {padlen} samples ({} sections)",
            sos.n_sections()
        )));
    }
    // `buf` is the signal and its end extension; only the state after the front
    // extension matters, and the backward pass need not reach it.
    let (first, last) = (x[0], x[n - 1]);
    let mut head: Vec<f64> = (1..=padlen).rev().map(|i| 2.0 * first - x[i]).collect();
    let mut buf = Vec::with_capacity(n + padlen);
    buf.extend_from_slice(x);
    buf.extend((1..=padlen).map(|i| 2.0 * last - x[n - 1 - i]));

    let zi = sosfilt_zi(sos);
    let scaled = |c: f64| zi.iter().map(|z| [z[0] * c, z[1] * c]).collect::<Vec<_>>();
    let x0 = head.first().copied().unwrap_or(first);
    let block = BlockSos::new(sos.sections());
    match &block {
        Some(b) => {
            let mut st = BlockState::new(&scaled(x0));
            b.process(&mut st, &mut Forward(&mut head));
            b.process(&mut st, &mut Forward(&mut buf));
            let y0 = buf[buf.len() - 1];
            b.process(&mut BlockState::new(&scaled(y0)), &mut Backward(&mut buf));
        }
        None => {
            let mut z = scaled(x0);
            run(sos.sections(), &mut z, &mut head);
            run(sos.sections(), &mut z, &mut buf);
            let y0 = buf[buf.len() - 1];
            run_backward(sos.sections(), &mut scaled(y0), &mut buf);
        }
    }
    buf.truncate(n);
    Ok(buf)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn zi_gives_a_steady_step_response() {
        let sos = Sos::new(vec![
            [0.2, 0.4, 0.2, 1.0, -0.5, 0.3],
            [1.0, -1.0, 0.5, 1.0, 0.1, 0.2],
        ]);
        let zi = sosfilt_zi(&sos);
        let mut f = SosFilter::with_state(&sos, zi).unwrap();
        let mut x = vec![1.0; 50];
        f.process(&mut x);
        let dc: f64 = sos
            .sections()
            .iter()
            .map(|s| (s[0] + s[1] + s[2]) / (1.0 + s[4] + s[5]))
            .product();
        for y in x {
            assert!((y - dc).abs() < 1e-12, "{y} vs {dc}");
        }
    }

    #[test]
    fn a_signal_shorter_than_the_padding_is_an_error() {
        let sos = Sos::new(vec![[1.0, 0.0, 0.0, 1.0, -0.5, 0.0]]);
        let err = sosfiltfilt(&sos, &[1.0; 5]).unwrap_err().to_string();
        assert!(err.contains("padding"), "{err}");
    }

    #[test]
    fn nan_is_reported_with_its_index() {
        let sos = Sos::new(vec![[1.0, 0.0, 0.0, 1.0, 0.0, 0.0]]);
        let err = sosfilt(&sos, &[1.0, f64::NAN]).unwrap_err().to_string();
        assert!(err.contains("sample 1"), "{err}");
    }
}
