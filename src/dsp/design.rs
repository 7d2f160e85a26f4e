//! IIR filter design with the semantics of scipy.signal `butter`, `cheby1` and `cheby2`.
//!
//! A pipeline of small stages on one type, [`Zpk`] (zeros, poles, gain), as in
//! scipy's `_filter_design.py`: analog low-pass prototype (`buttap`, `cheb1ap`,
//! `cheb2ap`) → frequency transform (`lp2lp`, `lp2hp`, `lp2bp`, `lp2bs`) → bilinear
//! transform with pre-warping → second-order sections ([`zpk2sos`]). Filtering with
//! the result is [`super::sos`]'s job; its frequency response is [`super::response`]'s.
//!
//! `order` means what it means in scipy and MATLAB: a band-pass or band-stop design of
//! order N has 2N poles.
//!
//! References: scipy.signal `iirfilter`, `zpk2sos` (SciPy 1.17); A. V. Oppenheim and
//! R. W. Schafer, *Discrete-Time Signal Processing*, 3rd ed., §7.1 (bilinear transform);
//! R. Lyons, *Understanding DSP*, §6 (Chebyshev prototypes).
//!
//! ```
//! use seakeep::dsp::design::{BandType, Family, IirSpec};
//! // The paper's heave high-pass: Chebyshev type I, order 2, 0.5 dB ripple, 0.5 Hz.
//! let spec = IirSpec::new(Family::Cheby1 { ripple_db: 0.5 }, 2, BandType::Highpass, &[0.5]);
//! let sos = spec.digital_sos(200.0).unwrap();
//! assert_eq!(sos.n_sections(), 1);
//! ```

use std::f64::consts::PI;
use std::fmt;

use num_complex::Complex64 as C64;
use serde::{Deserialize, Serialize};

use super::DspError;
use super::sos::Sos;

/// Tolerance of [`cplxreal`] for calling a root real or a pair conjugate, as scipy's
/// `_cplxreal` (`100 · eps` relative to the root's magnitude).
const CPLXREAL_TOL: f64 = 100.0 * f64::EPSILON;

/// The filter family and its ripple parameter.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "family", rename_all = "lowercase")]
pub enum Family {
    /// Butterworth: maximally flat pass band.
    Butter,
    /// Chebyshev type I: equiripple pass band of `ripple_db` (peak-to-peak, dB).
    Cheby1 {
        /// Pass-band ripple, dB (> 0).
        ripple_db: f64,
    },
    /// Chebyshev type II: equiripple stop band at least `stopband_db` down.
    Cheby2 {
        /// Minimum stop-band attenuation, dB (> 0).
        stopband_db: f64,
    },
}

impl Family {
    /// The family without its parameter.
    pub fn kind(&self) -> FamilyKind {
        match self {
            Family::Butter => FamilyKind::Butter,
            Family::Cheby1 { .. } => FamilyKind::Cheby1,
            Family::Cheby2 { .. } => FamilyKind::Cheby2,
        }
    }

    /// The scipy name of the family.
    pub fn name(&self) -> &'static str {
        self.kind().name()
    }
}

/// A family by its scipy name alone, as a filter file's `family` key or `--family` names
/// it (read and written as that name); with its ripple parameter it is a [`Family`].
///
/// ```
/// use seakeep::dsp::design::{Family, FamilyKind};
/// let kind: FamilyKind = "cheby1".parse().unwrap();
/// assert_eq!(kind.with(Some(0.5), None).unwrap(), Family::Cheby1 { ripple_db: 0.5 });
/// assert!(kind.with(None, None).is_err());
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase", try_from = "String")]
pub enum FamilyKind {
    /// `butter`.
    Butter,
    /// `cheby1`.
    Cheby1,
    /// `cheby2`.
    Cheby2,
}

impl FamilyKind {
    /// The scipy name: `butter`, `cheby1` or `cheby2`.
    pub fn name(self) -> &'static str {
        match self {
            FamilyKind::Butter => "butter",
            FamilyKind::Cheby1 => "cheby1",
            FamilyKind::Cheby2 => "cheby2",
        }
    }

    /// The family with the ripple parameter it needs (the other is ignored).
    ///
    /// # Errors
    /// cheby1 without a ripple, cheby2 without an attenuation.
    pub fn with(
        self,
        ripple_db: Option<f64>,
        stopband_db: Option<f64>,
    ) -> Result<Family, DspError> {
        match self {
            FamilyKind::Butter => Ok(Family::Butter),
            FamilyKind::Cheby1 => ripple_db
                .map(|ripple_db| Family::Cheby1 { ripple_db })
                .ok_or_else(|| {
                    DspError::invalid("a cheby1 filter needs a pass-band ripple (ripple_db)")
                }),
            FamilyKind::Cheby2 => stopband_db
                .map(|stopband_db| Family::Cheby2 { stopband_db })
                .ok_or_else(|| {
                    DspError::invalid("a cheby2 filter needs a stop-band attenuation (stopband_db)")
                }),
        }
    }
}

impl std::str::FromStr for FamilyKind {
    type Err = DspError;
    fn from_str(s: &str) -> Result<Self, DspError> {
        let all = [FamilyKind::Butter, FamilyKind::Cheby1, FamilyKind::Cheby2];
        all.into_iter().find(|k| k.name() == s).ok_or_else(|| {
            DspError::invalid(format!(
                "unknown filter family '{s}' (expected butter, cheby1 or cheby2)"
            ))
        })
    }
}

impl fmt::Display for FamilyKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.pad(self.name())
    }
}

/// Serde reads a family through [`FromStr`](std::str::FromStr), so that a filter file's
/// unknown family is named as `--family`'s is.
impl TryFrom<String> for FamilyKind {
    type Error = DspError;
    fn try_from(name: String) -> Result<Self, DspError> {
        name.parse()
    }
}

/// The band type, as scipy's `btype`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum BandType {
    /// Passes below the cutoff.
    Lowpass,
    /// Passes above the cutoff.
    Highpass,
    /// Passes between two edges.
    Bandpass,
    /// Stops between two edges.
    Bandstop,
}

impl BandType {
    /// How many critical frequencies the band type takes.
    pub fn n_edges(self) -> usize {
        match self {
            BandType::Lowpass | BandType::Highpass => 1,
            BandType::Bandpass | BandType::Bandstop => 2,
        }
    }

    /// The scipy name of the band type.
    pub fn name(self) -> &'static str {
        match self {
            BandType::Lowpass => "lowpass",
            BandType::Highpass => "highpass",
            BandType::Bandpass => "bandpass",
            BandType::Bandstop => "bandstop",
        }
    }
}

impl fmt::Display for BandType {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl std::str::FromStr for BandType {
    type Err = DspError;
    fn from_str(s: &str) -> Result<Self, DspError> {
        match s {
            "lowpass" => Ok(BandType::Lowpass),
            "highpass" => Ok(BandType::Highpass),
            "bandpass" => Ok(BandType::Bandpass),
            "bandstop" => Ok(BandType::Bandstop),
            other => Err(DspError::invalid(format!(
                "unknown band type '{other}' (expected lowpass, highpass, bandpass or bandstop)"
            ))),
        }
    }
}

/// Zeros, poles and gain of a transfer function, in the s-plane (analog, rad/s) or the
/// z-plane (digital).
#[derive(Debug, Clone, PartialEq)]
pub struct Zpk {
    /// Zeros.
    pub z: Vec<C64>,
    /// Poles.
    pub p: Vec<C64>,
    /// Gain.
    pub k: f64,
}

/// A complete IIR design request, independent of the sample rate: family, order, band
/// type and critical frequencies in Hz.
#[derive(Debug, Clone, PartialEq)]
pub struct IirSpec {
    /// Family and ripple.
    pub family: Family,
    /// Order N of the low-pass prototype (band designs have 2N poles).
    pub order: usize,
    /// Band type.
    pub btype: BandType,
    /// Critical frequencies, Hz: one for low/high-pass, two (low, high) for band types.
    pub cutoff_hz: Vec<f64>,
}

impl IirSpec {
    /// A design request; validated when a design is made from it.
    pub fn new(family: Family, order: usize, btype: BandType, cutoff_hz: &[f64]) -> Self {
        IirSpec {
            family,
            order,
            btype,
            cutoff_hz: cutoff_hz.to_vec(),
        }
    }

    /// Checks what does not depend on the domain: order, ripple, edge count and order.
    fn validate(&self) -> Result<(), DspError> {
        if self.order == 0 {
            return Err(DspError::invalid(
                "filter order 0 is not allowed (the order must be at least 1)",
            ));
        }
        if self.order > MAX_ORDER {
            return Err(DspError::invalid(format!(
                "filter order {} is above the supported maximum {MAX_ORDER}",
                self.order
            )));
        }
        match self.family {
            Family::Cheby1 { ripple_db } if !(ripple_db > 0.0 && ripple_db.is_finite()) => {
                return Err(DspError::invalid(format!(
                    "pass-band ripple {ripple_db} dB must be a finite value above 0 (e.g. --ripple-db 0.5)"
                )));
            }
            Family::Cheby2 { stopband_db } if !(stopband_db > 0.0 && stopband_db.is_finite()) => {
                return Err(DspError::invalid(format!(
                    "stop-band attenuation {stopband_db} dB must be a finite value above 0 (e.g. --stopband-db 40)"
                )));
            }
            _ => {}
        }
        let n = self.btype.n_edges();
        if self.cutoff_hz.len() != n {
            return Err(DspError::invalid(format!(
                "a {} filter takes {n} cutoff frequenc{}, got {}",
                self.btype,
                if n == 1 { "y" } else { "ies" },
                self.cutoff_hz.len()
            )));
        }
        for &f in &self.cutoff_hz {
            if !(f > 0.0 && f.is_finite()) {
                return Err(DspError::invalid(format!(
                    "cutoff {f} Hz must be a finite frequency above 0"
                )));
            }
        }
        if n == 2 && self.cutoff_hz[0] >= self.cutoff_hz[1] {
            return Err(DspError::invalid(format!(
                "band edges must be increasing; got {} Hz >= {} Hz",
                self.cutoff_hz[0], self.cutoff_hz[1]
            )));
        }
        Ok(())
    }

    /// The digital design at sample rate `fs_hz`, as zeros, poles and gain in the z-plane.
    ///
    /// # Errors
    /// Order 0, ripple ≤ 0, wrong number of edges, edges reversed, a cutoff at or above
    /// Nyquist (`fs_hz / 2`) or at or below 0, a non-positive sample rate; a design that
    /// f64 cannot hold (see [`usable`]).
    pub fn digital_zpk(&self, fs_hz: f64) -> Result<Zpk, DspError> {
        self.validate()?;
        if !(fs_hz > 0.0 && fs_hz.is_finite()) {
            return Err(DspError::invalid(format!(
                "sample rate {fs_hz} Hz must be a finite value above 0"
            )));
        }
        let nyquist = fs_hz / 2.0;
        for &f in &self.cutoff_hz {
            if f >= nyquist {
                return Err(DspError::invalid(format!(
                    "cutoff {f} Hz is at or above Nyquist {nyquist} Hz (fs = {fs_hz} Hz)"
                )));
            }
        }
        // scipy: Wn = Wn / (fs/2); fs = 2; warped = 2 fs tan(pi Wn / fs).
        const FS_BILINEAR: f64 = 2.0;
        let warped: Vec<f64> = self
            .cutoff_hz
            .iter()
            .map(|&f| 2.0 * FS_BILINEAR * (PI * (f / nyquist) / FS_BILINEAR).tan())
            .collect();
        let analog = transform(prototype(self.family, self.order), self.btype, &warped);
        usable(bilinear(&analog, FS_BILINEAR), self, fs_hz)
    }

    /// The digital design at `fs_hz` as second-order sections (scipy `output='sos'`).
    ///
    /// # Errors
    /// As [`IirSpec::digital_zpk`].
    pub fn digital_sos(&self, fs_hz: f64) -> Result<Sos, DspError> {
        zpk2sos(&self.digital_zpk(fs_hz)?)
    }

    /// The analog (continuous-time) design: zeros, poles and gain in the s-plane, rad/s,
    /// with the critical frequencies taken as `2π · cutoff_hz` (scipy `analog=True`).
    ///
    /// # Errors
    /// Order 0, ripple ≤ 0, wrong number of edges, edges reversed, a cutoff ≤ 0.
    pub fn analog_zpk(&self) -> Result<Zpk, DspError> {
        self.validate()?;
        let w: Vec<f64> = self.cutoff_hz.iter().map(|f| 2.0 * PI * f).collect();
        Ok(transform(
            prototype(self.family, self.order),
            self.btype,
            &w,
        ))
    }
}

/// The highest order accepted: beyond it, even second-order sections of a narrow band
/// design lose all their digits in f64.
pub const MAX_ORDER: usize = 24;

/// Distance from the unit circle below which a digital pole is taken to be on it: a
/// cutoff of 10⁻³⁰⁰ of Nyquist (`fs` = 1e300 Hz) rounds its poles to exactly 1, and the
/// filter would integrate rather than filter. The paper's 0.5 Hz at 200 Hz is 0.016 away.
pub const MIN_POLE_DISTANCE: f64 = 1e-10;

/// Refuses a digital design that f64 cannot hold, which scipy returns silently: a gain
/// that underflows to 0 or overflows (a ripple of 10⁶ dB gives an all-zero numerator),
/// a pole within [`MIN_POLE_DISTANCE`] of the unit circle or outside it.
///
/// # Errors
/// [`DspError::Invalid`] naming the design and what went wrong.
fn usable(zpk: Zpk, spec: &IirSpec, fs_hz: f64) -> Result<Zpk, DspError> {
    let fs = if (1e-3..1e6).contains(&fs_hz) {
        format!("{fs_hz}")
    } else {
        format!("{fs_hz:e}")
    };
    let what = || {
        format!(
            "{} order {} {} {:?} Hz at fs = {fs} Hz",
            spec.family.name(),
            spec.order,
            spec.btype,
            spec.cutoff_hz
        )
    };
    if !(zpk.k.is_finite() && zpk.k != 0.0) {
        return Err(DspError::invalid(format!(
            "{}: the gain is {} in f64, so the filter's output would be all zeros or infinite (a ripple or attenuation this large cannot be designed)",
            what(),
            zpk.k
        )));
    }
    if let Some(p) = zpk
        .p
        .iter()
        .find(|p| p.norm().is_nan() || p.norm() >= 1.0 - MIN_POLE_DISTANCE)
    {
        return Err(DspError::invalid(format!(
            "{}: a pole at |z| = {:.15} is on or outside the unit circle in f64 (cutoff over Nyquist {:.3e}), so the filter would not be stable",
            what(),
            p.norm(),
            spec.cutoff_hz[0] / (fs_hz / 2.0)
        )));
    }
    Ok(zpk)
}

/// Butterworth design at `fs_hz` as second-order sections (scipy.signal.butter).
///
/// # Errors
/// As [`IirSpec::digital_zpk`].
pub fn butter(
    order: usize,
    cutoff_hz: &[f64],
    btype: BandType,
    fs_hz: f64,
) -> Result<Sos, DspError> {
    IirSpec::new(Family::Butter, order, btype, cutoff_hz).digital_sos(fs_hz)
}

/// Chebyshev type I design at `fs_hz` as second-order sections (scipy.signal.cheby1).
///
/// # Errors
/// As [`IirSpec::digital_zpk`].
pub fn cheby1(
    order: usize,
    ripple_db: f64,
    cutoff_hz: &[f64],
    btype: BandType,
    fs_hz: f64,
) -> Result<Sos, DspError> {
    IirSpec::new(Family::Cheby1 { ripple_db }, order, btype, cutoff_hz).digital_sos(fs_hz)
}

/// Chebyshev type II design at `fs_hz` as second-order sections (scipy.signal.cheby2).
///
/// # Errors
/// As [`IirSpec::digital_zpk`].
pub fn cheby2(
    order: usize,
    stopband_db: f64,
    cutoff_hz: &[f64],
    btype: BandType,
    fs_hz: f64,
) -> Result<Sos, DspError> {
    IirSpec::new(Family::Cheby2 { stopband_db }, order, btype, cutoff_hz).digital_sos(fs_hz)
}

/// `m = -N+1, -N+3, …, N-1`, as numpy's `arange(-N+1, N, 2)`.
fn symmetric_indices(n: usize) -> impl Iterator<Item = f64> {
    let n = n as i64;
    (0..n).map(move |i| (-n + 1 + 2 * i) as f64)
}

/// The analog low-pass prototype of the family with cutoff 1 rad/s.
fn prototype(family: Family, n: usize) -> Zpk {
    let nf = n as f64;
    match family {
        Family::Butter => {
            let p = symmetric_indices(n)
                .map(|m| -C64::new(0.0, PI * m / (2.0 * nf)).exp())
                .collect();
            Zpk {
                z: vec![],
                p,
                k: 1.0,
            }
        }
        Family::Cheby1 { ripple_db } => {
            let eps = (10f64.powf(0.1 * ripple_db) - 1.0).sqrt();
            let mu = 1.0 / nf * (1.0 / eps).asinh();
            let p: Vec<C64> = symmetric_indices(n)
                .map(|m| -C64::new(mu, PI * m / (2.0 * nf)).sinh())
                .collect();
            let mut k = p.iter().fold(C64::new(1.0, 0.0), |acc, &pi| acc * -pi).re;
            if n.is_multiple_of(2) {
                k /= (1.0 + eps * eps).sqrt();
            }
            Zpk { z: vec![], p, k }
        }
        Family::Cheby2 { stopband_db } => {
            let de = 1.0 / (10f64.powf(0.1 * stopband_db) - 1.0).sqrt();
            let mu = (1.0 / de).asinh() / nf;
            // Zeros at j / sin(m π / 2N), skipping m = 0 for odd N.
            let ni = n as i64;
            let m: Vec<f64> = if n % 2 == 1 {
                (-ni + 1..0)
                    .step_by(2)
                    .chain((2..ni).step_by(2))
                    .map(|m| m as f64)
                    .collect()
            } else {
                symmetric_indices(n).collect()
            };
            let z: Vec<C64> = m
                .iter()
                .map(|&m| -(C64::new(0.0, 1.0) / (m * PI / (2.0 * nf)).sin()).conj())
                .collect();
            let p: Vec<C64> = symmetric_indices(n)
                .map(|m| {
                    let b = -C64::new(0.0, PI * m / (2.0 * nf)).exp();
                    let warped = C64::new(mu.sinh() * b.re, mu.cosh() * b.im);
                    C64::new(1.0, 0.0) / warped
                })
                .collect();
            let num = p.iter().fold(C64::new(1.0, 0.0), |acc, &pi| acc * -pi);
            let den = z.iter().fold(C64::new(1.0, 0.0), |acc, &zi| acc * -zi);
            Zpk {
                z,
                p,
                k: (num / den).re,
            }
        }
    }
}

/// Product of `-r` over the roots, as numpy's `prod(-r)`.
fn prod_neg(r: &[C64]) -> C64 {
    r.iter().fold(C64::new(1.0, 0.0), |acc, &x| acc * -x)
}

/// Low-pass prototype → the band type at the (pre-warped) critical frequencies, rad/s.
fn transform(proto: Zpk, btype: BandType, w: &[f64]) -> Zpk {
    let Zpk { z, p, k } = proto;
    let degree = p.len() - z.len();
    match btype {
        BandType::Lowpass => {
            let wo = w[0];
            Zpk {
                z: z.iter().map(|&x| x * wo).collect(),
                p: p.iter().map(|&x| x * wo).collect(),
                k: k * wo.powi(degree as i32),
            }
        }
        BandType::Highpass => {
            let wo = w[0];
            let mut zh: Vec<C64> = z.iter().map(|&x| wo / x).collect();
            zh.extend(std::iter::repeat_n(C64::new(0.0, 0.0), degree));
            Zpk {
                z: zh,
                p: p.iter().map(|&x| wo / x).collect(),
                k: k * (prod_neg(&z) / prod_neg(&p)).re,
            }
        }
        BandType::Bandpass => {
            let bw = w[1] - w[0];
            let wo = (w[0] * w[1]).sqrt();
            let split = |r: &[C64]| -> Vec<C64> {
                let lp: Vec<C64> = r.iter().map(|&x| x * bw / 2.0).collect();
                let root = |x: C64| (x * x - wo * wo).sqrt();
                lp.iter()
                    .map(|&x| x + root(x))
                    .chain(lp.iter().map(|&x| x - root(x)))
                    .collect()
            };
            let mut zb = split(&z);
            zb.extend(std::iter::repeat_n(C64::new(0.0, 0.0), degree));
            Zpk {
                z: zb,
                p: split(&p),
                k: k * bw.powi(degree as i32),
            }
        }
        BandType::Bandstop => {
            let bw = w[1] - w[0];
            let wo = (w[0] * w[1]).sqrt();
            let split = |r: &[C64]| -> Vec<C64> {
                let hp: Vec<C64> = r.iter().map(|&x| (bw / 2.0) / x).collect();
                let root = |x: C64| (x * x - wo * wo).sqrt();
                hp.iter()
                    .map(|&x| x + root(x))
                    .chain(hp.iter().map(|&x| x - root(x)))
                    .collect()
            };
            let mut zs = split(&z);
            zs.extend(std::iter::repeat_n(C64::new(0.0, wo), degree));
            zs.extend(std::iter::repeat_n(C64::new(0.0, -wo), degree));
            Zpk {
                z: zs,
                p: split(&p),
                k: k * (prod_neg(&z) / prod_neg(&p)).re,
            }
        }
    }
}

/// Bilinear transform s → z at sample rate `fs` (scipy `bilinear_zpk`); zeros at
/// infinity map to z = -1.
fn bilinear(a: &Zpk, fs: f64) -> Zpk {
    let degree = a.p.len() - a.z.len();
    let fs2 = 2.0 * fs;
    let map = |x: &C64| (fs2 + x) / (fs2 - x);
    let mut z: Vec<C64> = a.z.iter().map(map).collect();
    z.extend(std::iter::repeat_n(C64::new(-1.0, 0.0), degree));
    let num =
        a.z.iter()
            .fold(C64::new(1.0, 0.0), |acc, x| acc * (fs2 - x));
    let den =
        a.p.iter()
            .fold(C64::new(1.0, 0.0), |acc, x| acc * (fs2 - x));
    Zpk {
        z,
        p: a.p.iter().map(map).collect(),
        k: a.k * (num / den).re,
    }
}

/// Splits roots into complex pairs (one of each, positive imaginary part, averaged with
/// its conjugate) and reals, both sorted as scipy's `_cplxreal`.
fn cplxreal(roots: &[C64]) -> Result<(Vec<C64>, Vec<f64>), DspError> {
    let mut v = roots.to_vec();
    v.sort_by(|a, b| {
        a.re.total_cmp(&b.re)
            .then(a.im.abs().total_cmp(&b.im.abs()))
    });
    let is_real = |x: &C64| x.im.abs() <= CPLXREAL_TOL * x.norm();
    let reals: Vec<f64> = v.iter().filter(|x| is_real(x)).map(|x| x.re).collect();
    let cplx: Vec<C64> = v.into_iter().filter(|x| !is_real(x)).collect();
    let mut zp: Vec<C64> = cplx.iter().copied().filter(|x| x.im > 0.0).collect();
    let mut zn: Vec<C64> = cplx.iter().copied().filter(|x| x.im < 0.0).collect();
    if zp.len() != zn.len() {
        return Err(DspError::invalid(
            "a complex root has no matching conjugate: the design is not real",
        ));
    }
    // Within runs of (nearly) equal real part, order by |imag|.
    let mut start = 0;
    while start < zp.len() {
        let mut stop = start;
        while stop + 1 < zp.len() && zp[stop + 1].re - zp[stop].re <= CPLXREAL_TOL * zp[stop].norm()
        {
            stop += 1;
        }
        let by_imag = |a: &C64, b: &C64| a.im.abs().total_cmp(&b.im.abs());
        zp[start..=stop].sort_by(by_imag);
        zn[start..=stop].sort_by(by_imag);
        start = stop + 1;
    }
    let mut pairs = Vec::with_capacity(zp.len());
    for (a, b) in zp.iter().zip(&zn) {
        if (a - b.conj()).norm() > CPLXREAL_TOL * b.norm() {
            return Err(DspError::invalid(
                "a complex root has no matching conjugate: the design is not real",
            ));
        }
        pairs.push((a + b.conj()) / 2.0);
    }
    Ok((pairs, reals))
}

/// Index of the root closest to the unit circle (the first, on ties).
fn idx_worst(p: &[C64]) -> usize {
    let mut best = 0;
    for (i, x) in p.iter().enumerate() {
        if (1.0 - x.norm()).abs() < (1.0 - p[best].norm()).abs() {
            best = i;
        }
    }
    best
}

#[derive(Clone, Copy, PartialEq)]
enum Which {
    Any,
    Real,
    Complex,
}

/// Index of the element of `from` nearest to `to` of the given kind (scipy's
/// `_nearest_real_complex_idx`, a stable order of distances).
fn nearest_idx(from: &[C64], to: C64, which: Which) -> Option<usize> {
    let mut order: Vec<usize> = (0..from.len()).collect();
    order.sort_by(|&a, &b| (from[a] - to).norm().total_cmp(&(from[b] - to).norm()));
    order.into_iter().find(|&i| match which {
        Which::Any => true,
        Which::Real => from[i].im == 0.0,
        Which::Complex => from[i].im != 0.0,
    })
}

/// Monic polynomial with the given roots, real part (numpy `poly`).
fn poly(roots: &[C64]) -> Vec<f64> {
    let mut c = vec![C64::new(1.0, 0.0)];
    for &r in roots {
        let mut next = vec![C64::new(0.0, 0.0); c.len() + 1];
        for (i, &ci) in c.iter().enumerate() {
            next[i] += ci;
            next[i + 1] -= ci * r;
        }
        c = next;
    }
    c.iter().map(|x| x.re).collect()
}

/// One section from up to two zeros and two poles, right-aligned as scipy's
/// `_single_zpksos`.
fn single_section(z: &[C64], p: &[C64]) -> [f64; 6] {
    let mut s = [0.0; 6];
    let b = poly(z);
    let a = poly(p);
    s[3 - b.len()..3].copy_from_slice(&b);
    s[6 - a.len()..6].copy_from_slice(&a);
    s
}

fn take(v: &mut Vec<C64>, i: usize) -> C64 {
    v.remove(i)
}

/// Removes and returns the zero of the given kind nearest to `to`.
fn take_nearest(z: &mut Vec<C64>, to: C64, which: Which) -> Result<C64, DspError> {
    let i = nearest_idx(z, to, which).ok_or_else(pairing_error)?;
    Ok(z.remove(i))
}

fn pairing_error() -> DspError {
    DspError::invalid("zeros and poles could not be paired into second-order sections")
}

/// Zeros, poles and gain → second-order sections, with scipy's `pairing='nearest'`
/// (digital): poles closest to the unit circle go last, each paired with its nearest
/// zeros; the gain goes into the first section.
///
/// # Errors
/// A complex root without its conjugate (the system is not real).
pub fn zpk2sos(zpk: &Zpk) -> Result<Sos, DspError> {
    let (mut z, mut p) = (zpk.z.clone(), zpk.p.clone());
    if z.is_empty() && p.is_empty() {
        return Ok(Sos::new(vec![[zpk.k, 0.0, 0.0, 1.0, 0.0, 0.0]]));
    }
    let zero = C64::new(0.0, 0.0);
    if z.len() < p.len() {
        z.resize(p.len(), zero);
    }
    if p.len() < z.len() {
        p.resize(z.len(), zero);
    }
    let n_sections = p.len().div_ceil(2);
    if p.len() % 2 == 1 {
        p.push(zero);
        z.push(zero);
    }
    let join = |(c, r): (Vec<C64>, Vec<f64>)| -> Vec<C64> {
        c.into_iter()
            .chain(r.into_iter().map(|x| C64::new(x, 0.0)))
            .collect()
    };
    let mut z = join(cplxreal(&z)?);
    let mut p = join(cplxreal(&p)?);
    let is_real = |x: &C64| x.im == 0.0;
    let mut sos = vec![[0.0; 6]; n_sections];
    for si in (0..n_sections).rev() {
        let worst = idx_worst(&p);
        let p1 = take(&mut p, worst);
        let n_real_p = p.iter().filter(|x| is_real(x)).count();
        if is_real(&p1) && n_real_p == 0 {
            // Last remaining real pole: pair with the nearest real zero.
            let z1 = take_nearest(&mut z, p1, Which::Real)?;
            sos[si] = single_section(&[z1, zero], &[p1, zero]);
        } else if p.len() + 1 == z.len()
            && !is_real(&p1)
            && n_real_p == 1
            && z.iter().filter(|x| is_real(x)).count() == 1
        {
            // One real pole and one real zero left: the complex pole takes a complex zero.
            let z1 = take_nearest(&mut z, p1, Which::Complex)?;
            sos[si] = single_section(&[z1, z1.conj()], &[p1, p1.conj()]);
        } else {
            let p2 = if is_real(&p1) {
                let real_idx: Vec<usize> = (0..p.len()).filter(|&i| is_real(&p[i])).collect();
                let reals: Vec<C64> = real_idx.iter().map(|&i| p[i]).collect();
                take(&mut p, real_idx[idx_worst(&reals)])
            } else {
                p1.conj()
            };
            if z.is_empty() {
                sos[si] = single_section(&[], &[p1, p2]);
            } else {
                let z1 = take_nearest(&mut z, p1, Which::Any)?;
                if !is_real(&z1) {
                    sos[si] = single_section(&[z1, z1.conj()], &[p1, p2]);
                } else if !z.is_empty() {
                    let z2 = take_nearest(&mut z, p1, Which::Real)?;
                    sos[si] = single_section(&[z1, z2], &[p1, p2]);
                } else {
                    sos[si] = single_section(&[z1], &[p1, p2]);
                }
            }
        }
    }
    if !p.is_empty() || !z.is_empty() {
        return Err(pairing_error());
    }
    for c in &mut sos[0][..3] {
        *c *= zpk.k;
    }
    Ok(Sos::new(sos))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn butter_prototype_poles_are_on_the_unit_circle() {
        let proto = prototype(Family::Butter, 5);
        for p in &proto.p {
            assert!((p.norm() - 1.0).abs() < 1e-15);
            assert!(p.re < 0.0);
        }
    }

    #[test]
    fn cplxreal_rejects_an_unpaired_root() {
        let err = cplxreal(&[C64::new(0.5, 0.5)]).unwrap_err();
        assert!(err.to_string().contains("conjugate"));
    }
}
