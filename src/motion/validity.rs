//! Validity of the reconstructed motion (conventions, section Validity): which samples of
//! heave and of roll/pitch can be stood behind, and how much of the heave the IMU can
//! observe at all.
//!
//! This module owns three rules; finding the faults in the logs is `ingest`'s job
//! (clipping, gaps), judging a check with them is `checks`'s.
//! - **Edges**: samples outside the statistics window ([`super::Motion::edge_seconds`])
//!   carry filter and integration transients.
//! - **Faults**: an input fault (a clipped run or a missing, interpolated run of an IMU
//!   channel) spoils every derived sample within the *influence* of the estimator: the
//!   half-width outside which the estimator's response to an impulse at the fault stays
//!   below [`INFLUENCE_FRACTION`] of its peak. Heave depends on the accelerometer, roll
//!   and pitch on the gyro (the complementary filter's tilt gate already drops slams
//!   from the accelerometer's share). The worst error a fault can cause is bounded by
//!   `gain × hidden impulse`: for a missing run, the hidden impulse is at most the
//!   channel's range within a second around it times the run's duration; for a clipped
//!   run it is unbounded (the pulse beyond the clip is unknown, and can push an
//!   integrated heave either way). A GNSS-aided INS is told to doubt the faulty samples
//!   and bridges them with its aiding; what it estimated (heave from its height, roll and
//!   pitch) is then judged by its own smoothed 1σ instead ([`apply_faults_aided`]): the
//!   samples over the fault and around it while the 1σ stays above
//!   [`INS_RAISED_STD`] times its median are invalid, with an error bound of
//!   [`INS_BOUND_SIGMAS`] times the largest 1σ there (for heave, with the GNSS height's
//!   1σ as its floor: the filter takes that correlated error as white).
//! - **Observability of heave** ([`heave_coverage`]): the fraction of the heave that lies
//!   inside the integration band, from the sea conditions (encounter frequency of a
//!   JONSWAP sea with cos² spreading) when the trial gives them, and from the
//!   displacement spectrum at the band's lower edge.
//!
//! ```
//! use seakeep::motion::validity::{HeaveCoverage, SeaConditions, heave_coverage};
//! // A 4 s sea met head-on at 25 kn: the encounter peak is near 0.6 Hz, far above a
//! // 0.1 Hz band edge.
//! let sea = SeaConditions { tp_s: 4.0, speed_mps: 12.9, wave_heading_deg: 180.0 };
//! let c = heave_coverage(None, [0.1, 5.0], Some(&sea));
//! assert!(c.from_conditions.unwrap() > 0.99 && !c.poor);
//! // The same sea from astern: much of it is met at almost zero frequency.
//! let astern = SeaConditions { wave_heading_deg: 0.0, ..sea };
//! assert!(heave_coverage(None, [0.1, 5.0], Some(&astern)).poor);
//! ```

use std::ops::Range;

use serde::{Deserialize, Serialize};

use crate::dsp::spectral::Psd;

/// The influence of an impulse ends where the response stays below this fraction of
/// its peak: 2 %, so that a fault's effect beyond it is within the 2 % accuracy asked of
/// a motion reference unit.
pub const INFLUENCE_FRACTION: f64 = 0.02;
/// A missing run's hidden values are bounded by the channel's range within this many
/// seconds on each side.
pub const LOCAL_RANGE_S: f64 = 1.0;
/// Heave is flagged as poorly observed when less than this fraction of its variance lies
/// inside the band (from the conditions): 0.9, i.e. more than 10 % of the variance (about
/// 5 % of the RMS) is lost below the band.
pub const MIN_COVERAGE: f64 = 0.9;
/// Heave is flagged as poorly observed when the smoothed displacement spectrum at the
/// band's lower edge is still at least this fraction of its in-band peak: the motion goes
/// on below the edge and is cut off there. Chosen on the built-in campaign: the head-sea
/// runs within 5 % of the truth stay below 0.32, the runs that lose 20-47 % of their heave
/// RMS below the band reach 0.5-1.
pub const MAX_EDGE_RATIO: f64 = 0.5;
/// The edge criterion needs the acceleration at the band's lower edge this many times
/// above the noise floor: below it the rising displacement spectrum there is integrated
/// sensor noise, not motion cut off.
pub const MIN_EDGE_SNR: f64 = 10.0;
/// JONSWAP peak enhancement of the conditions' sea (DNV-RP-C205 §3.5.5: 3.3 for a
/// developing wind sea, the common default when a trial gives only Hs and Tp).
pub const JONSWAP_GAMMA: f64 = 3.3;
/// Exponent of the cos^n spreading of the conditions' sea (DNV-RP-C205 §3.5.8: n = 2 to
/// 4 for wind seas; 2, the wider, is the conservative choice for coverage).
pub const SPREADING_N: f64 = 2.0;

/// A fault of one IMU input channel, in samples of the trial's time base.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct InputFault {
    /// Channel index, `accel_x, accel_y, accel_z, gyro_x, gyro_y, gyro_z` = 0..6.
    pub channel: usize,
    /// What it is.
    pub kind: FaultKind,
    /// First sample.
    pub start: usize,
    /// Samples.
    pub len: usize,
}

/// What kind of fault.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum FaultKind {
    /// Identical samples at the series' extreme: the sensor saturated.
    Clipped,
    /// Missing samples (a gap or dropout), interpolated by the motion layer.
    Missing,
    /// One sample far off the lines through its neighbours (ingest's spike rule): kept
    /// and reported by the quality check; the INS doubts it (its excursion from its
    /// neighbours at 1σ), the validity rules leave it to the quality report (the rule's
    /// false alarms on a slam's peak would otherwise spread an influence over seconds).
    Spike,
}

/// How the faults of its inputs affect one derived quantity.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FaultEffect {
    /// Faults of the inputs it depends on.
    pub faults: usize,
    /// Samples in the statistics window made invalid.
    pub invalid_samples: usize,
    /// Their fraction of the window.
    pub invalid_fraction: f64,
    /// Half-width of the estimator's influence, s.
    pub influence_s: f64,
    /// Worst error the faults can cause, SI (m, rad); infinite for a clipped input (JSON
    /// has no infinity: `null` in `summary.json`, read back as infinite).
    #[serde(deserialize_with = "null_is_infinite")]
    pub error_bound: f64,
    /// What was found, e.g. `accel_z clipped: 148 runs, 1.9 s`.
    pub summary: Vec<String>,
}

/// An `f64` that JSON wrote as `null` (serde_json writes a non-finite number so) read
/// back as `+∞`, the only non-finite [`FaultEffect::error_bound`] there is.
fn null_is_infinite<'de, D: serde::Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
    Ok(Option::<f64>::deserialize(d)?.unwrap_or(f64::INFINITY))
}

/// The validity of one run's heave and roll/pitch.
#[derive(Debug, Clone, PartialEq)]
pub struct Validity {
    /// The statistics window (edges outside it).
    pub window: Range<usize>,
    /// Per sample: heave valid (inside the window, no fault within the influence).
    pub heave: Vec<bool>,
    /// Per sample: roll and pitch valid.
    pub attitude: Vec<bool>,
    /// Fault effect on heave.
    pub heave_faults: FaultEffect,
    /// Fault effect on roll and pitch.
    pub attitude_faults: FaultEffect,
}

impl Validity {
    /// Per sample: every channel valid.
    pub fn all(&self) -> Vec<bool> {
        self.heave
            .iter()
            .zip(&self.attitude)
            .map(|(a, b)| *a && *b)
            .collect()
    }
}

/// The response of an estimator to an impulse: its peak gain and influence half-width.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Influence {
    /// Peak `|response|` to a unit-area impulse (SI per unit impulse, e.g. m per m/s).
    pub gain: f64,
    /// Half-width beyond which `|response| < INFLUENCE_FRACTION · gain`, samples.
    pub half_width: usize,
}

/// Measures the influence of a linear estimator `f` on a record of `n` samples at
/// `fs_hz`: `f` gets a unit-area impulse at the centre (`fs_hz` at one sample).
pub fn influence_of(n: usize, fs_hz: f64, f: impl Fn(&[f64]) -> Option<Vec<f64>>) -> Influence {
    let mid = n / 2;
    let mut x = vec![0.0; n];
    x[mid] = fs_hz;
    let Some(y) = f(&x) else {
        return Influence {
            gain: f64::INFINITY,
            half_width: n,
        };
    };
    let gain = y.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let cut = INFLUENCE_FRACTION * gain;
    let first = y.iter().position(|v| v.abs() >= cut).unwrap_or(mid);
    let last = y.iter().rposition(|v| v.abs() >= cut).unwrap_or(mid);
    Influence {
        gain,
        half_width: (mid - first.min(mid)).max(last.max(mid) - mid),
    }
}

/// The influence of a first-order complementary (or high-passed integration) stage with
/// crossover `crossover_hz` on an angle: gain 1 rad per rad of impulse, decaying with
/// `τ = 1/(2π fc)` to [`INFLUENCE_FRACTION`] after `τ ln(1/fraction)`.
pub fn angle_influence(crossover_hz: f64, fs_hz: f64) -> Influence {
    let tau_s = 1.0 / (2.0 * std::f64::consts::PI * crossover_hz);
    Influence {
        gain: 1.0,
        half_width: (tau_s * (1.0 / INFLUENCE_FRACTION).ln() * fs_hz).ceil() as usize,
    }
}

/// The effect of `faults` on one derived series of `n` samples: marks `valid[i] = false`
/// within the influence of each fault of a channel in `depends_on`, and bounds the error.
/// `raw[k]` is input channel `k` as read (NaN where missing), for the local ranges.
pub fn apply_faults(
    valid: &mut [bool],
    window: &Range<usize>,
    faults: &[InputFault],
    depends_on: &[usize],
    influence: Influence,
    raw: &[&[f64]; 6],
    fs_hz: f64,
) -> FaultEffect {
    let n = valid.len();
    let mut bound = 0.0f64;
    let mut count = 0;
    let mut used = Vec::new();
    // A spike is left to the quality report here, as the estimators take it.
    let judged = faults
        .iter()
        .filter(|f| depends_on.contains(&f.channel) && f.kind != FaultKind::Spike);
    for f in judged {
        count += 1;
        let lo = f.start.saturating_sub(influence.half_width);
        let hi = (f.start + f.len + influence.half_width).min(n);
        valid[lo..hi].iter_mut().for_each(|v| *v = false);
        let hidden = match f.kind {
            FaultKind::Clipped => f64::INFINITY,
            FaultKind::Spike => 0.0,
            FaultKind::Missing => {
                let w = (LOCAL_RANGE_S * fs_hz) as usize;
                let x = raw[f.channel];
                let around = x[f.start.saturating_sub(w)..(f.start + f.len + w).min(x.len())]
                    .iter()
                    .filter(|v| v.is_finite());
                let (mn, mx) = around.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
                    (a.min(*v), b.max(*v))
                });
                let range = if mx >= mn { mx - mn } else { f64::INFINITY };
                range * f.len as f64 / fs_hz
            }
        };
        bound += influence.gain * hidden;
        used.push(*f);
    }
    let invalid = valid[window.clone()].iter().filter(|v| !**v).count();
    let summary = fault_summary(&used, fs_hz);
    FaultEffect {
        faults: count,
        invalid_samples: invalid,
        invalid_fraction: invalid as f64 / window.len().max(1) as f64,
        influence_s: influence.half_width as f64 / fs_hz,
        error_bound: bound,
        summary,
    }
}

/// `accel_z clipped: 148 runs, 1.9 s` per channel and kind of `faults`, in order of
/// first appearance.
fn fault_summary(faults: &[InputFault], fs_hz: f64) -> Vec<String> {
    let mut per_kind: Vec<(usize, FaultKind, usize, usize)> = Vec::new();
    for f in faults {
        match per_kind
            .iter_mut()
            .find(|(c, k, _, _)| *c == f.channel && *k == f.kind)
        {
            Some(e) => {
                e.2 += 1;
                e.3 += f.len;
            }
            None => per_kind.push((f.channel, f.kind, 1, f.len)),
        }
    }
    per_kind
        .iter()
        .map(|&(c, k, runs, len)| {
            format!(
                "{} {}: {runs} run{}, {:.2} s",
                super::CHANNELS[c],
                match k {
                    FaultKind::Clipped => "clipped",
                    FaultKind::Missing => "missing",
                    FaultKind::Spike => "spike",
                },
                if runs == 1 { "" } else { "s" },
                len as f64 / fs_hz
            )
        })
        .collect()
}

/// Around a fault, the aided INS's smoothed 1σ counts as raised by it while it stays
/// above this multiple of its median over the window.
pub const INS_RAISED_STD: f64 = 2.0;
/// The error bound of the samples an aided INS doubted, in smoothed 1σ: 3 (99.7 % of a
/// normal error).
pub const INS_BOUND_SIGMAS: f64 = 3.0;

/// The effect of `faults` on a quantity the GNSS-aided INS estimated, which was told to
/// doubt the faulty samples and bridged them with its aiding: its smoothed 1σ `std`
/// says how far the fault spoils it. Marks `valid[i] = false` over each fault of a
/// channel in `depends_on` and on both sides of it while `std` stays above
/// [`INS_RAISED_STD`] times its median over `window`, and bounds the error by
/// [`INS_BOUND_SIGMAS`] times the largest `std` there, root-sum-squared with `floor`
/// (an error the filter's 1σ leaves out, such as the GNSS height's correlated part;
/// 0 for none), instead of [`apply_faults`]'s impulse rule, which assumes no aiding.
///
/// ```
/// use seakeep::motion::validity::{FaultKind, InputFault, apply_faults_aided};
/// // 1σ of 4 mm, raised to 10-30 mm around a 2-sample gap at 5..7.
/// let mut std = vec![0.004; 12];
/// std[4..9].copy_from_slice(&[0.01, 0.03, 0.03, 0.02, 0.01]);
/// let gap = InputFault { channel: 2, kind: FaultKind::Missing, start: 5, len: 2 };
/// let mut valid = vec![true; 12];
/// let e = apply_faults_aided(&mut valid, &(0..12), &[gap], &[2], (&std, 0.016), 100.0);
/// // Invalid over the gap and while the 1σ stays above twice its median (4 mm).
/// assert_eq!(valid.iter().position(|v| !v), Some(4));
/// assert_eq!(valid.iter().rposition(|v| !v), Some(8));
/// // 3 × hypot(30 mm, the 16-mm floor) = 0.102 m.
/// assert!((e.error_bound - 3.0 * 0.03f64.hypot(0.016)).abs() < 1e-12);
/// // No fault of a channel it depends on: nothing is invalid and there is no bound.
/// let mut valid = vec![true; 12];
/// let e = apply_faults_aided(&mut valid, &(0..12), &[gap], &[0], (&std, 0.016), 100.0);
/// assert!(valid.iter().all(|v| *v) && e.error_bound == 0.0);
/// ```
pub fn apply_faults_aided(
    valid: &mut [bool],
    window: &Range<usize>,
    faults: &[InputFault],
    depends_on: &[usize],
    (std, floor): (&[f64], f64),
    fs_hz: f64,
) -> FaultEffect {
    let n = valid.len().min(std.len());
    let in_window = &std[window.start.min(n)..window.end.min(n)];
    let median =
        crate::ingest::quality::median(in_window.iter().copied(), in_window.len()).unwrap_or(0.0);
    let raised = |i: usize| std[i] > INS_RAISED_STD * median;
    let (mut worst, mut reach) = (0.0f64, 0usize);
    let mut used = Vec::new();
    // A spike is left to the quality report, as in `apply_faults`: the INS doubted it,
    // and a lone sample's raised 1σ says nothing that the smoothed 1σ does not.
    let judged = faults
        .iter()
        .filter(|f| depends_on.contains(&f.channel) && f.kind != FaultKind::Spike);
    for f in judged {
        used.push(*f);
        let mut lo = f.start.saturating_sub(1).min(n);
        let mut hi = (f.start + f.len).min(n);
        while lo > 0 && raised(lo - 1) {
            lo -= 1;
        }
        while hi < n && raised(hi) {
            hi += 1;
        }
        valid[lo..hi].iter_mut().for_each(|v| *v = false);
        worst = std[lo..hi].iter().fold(worst, |a, &b| a.max(b));
        reach = reach
            .max(f.start.saturating_sub(lo))
            .max(hi.saturating_sub(f.start + f.len));
    }
    let invalid = valid[window.clone()].iter().filter(|v| !**v).count();
    FaultEffect {
        faults: used.len(),
        invalid_samples: invalid,
        invalid_fraction: invalid as f64 / window.len().max(1) as f64,
        influence_s: reach as f64 / fs_hz,
        error_bound: if used.is_empty() {
            0.0
        } else {
            INS_BOUND_SIGMAS * worst.hypot(floor)
        },
        summary: fault_summary(&used, fs_hz),
    }
}

/// The sea of a trial's conditions, as the coverage estimate needs it.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SeaConditions {
    /// Peak period, s.
    pub tp_s: f64,
    /// Boat speed, m/s.
    pub speed_mps: f64,
    /// Relative wave heading μ, deg: 180 head seas, 90 beam, 0 following.
    pub wave_heading_deg: f64,
}

/// How much of a run's heave the integration band observes.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct HeaveCoverage {
    /// The band judged, Hz.
    pub band_hz: [f64; 2],
    /// Fraction of the heave variance met at encounter frequencies above the band's lower
    /// edge, from the conditions (null without them).
    pub from_conditions: Option<f64>,
    /// The smoothed displacement spectrum at the band's lower edge over its in-band peak
    /// (null without a spectrum).
    pub edge_ratio: Option<f64>,
    /// The smoothed acceleration spectrum at the band's lower edge over the noise floor
    /// (the spectrum's smallest smoothed value): how far the motion at the edge stands
    /// above the sensor's noise (null without a spectrum).
    pub edge_snr: Option<f64>,
    /// Whether the heave is poorly observed: the check on it is a lower bound.
    pub poor: bool,
    /// Why, when poor.
    pub reason: Option<String>,
    /// The aiding that observes the heave down to zero frequency (`gnss height`, ...),
    /// when the INS had one; the band's lower edge then loses nothing.
    pub observed_by: Option<String>,
}

/// Estimates how much of the heave lies inside `band_hz`.
///
/// From the conditions: a JONSWAP spectrum (γ = [`JONSWAP_GAMMA`], peak `1/tp`) spread
/// cos^n about the mean direction (n = [`SPREADING_N`]), each component met at the
/// encounter frequency `|ω - ω² U cos μ / g|` (deep water), heave following the wave
/// elevation (response amplitude 1: a small craft's heave at wave periods well above its
/// natural period). The coverage is the variance met above the band's lower edge over the
/// total: what lies below is what the IMU cannot see.
///
/// From the spectrum `psd` of the vertical acceleration: the displacement spectrum
/// `S_a / (2πf)⁴`, smoothed over a third of an octave, at the band's lower edge over its
/// peak inside the band.
///
/// Poor when the coverage is below [`MIN_COVERAGE`] or the edge ratio at least
/// [`MAX_EDGE_RATIO`].
pub fn heave_coverage(
    psd: Option<&Psd>,
    band_hz: [f64; 2],
    sea: Option<&SeaConditions>,
) -> HeaveCoverage {
    let from_conditions = sea
        .filter(|s| s.tp_s > 0.0 && s.tp_s.is_finite() && s.speed_mps.is_finite())
        .map(|s| conditions_coverage(s, band_hz));
    let edge_ratio = psd.and_then(|p| edge_ratio(p, band_hz));
    let edge_snr = psd.and_then(|p| edge_snr(p, band_hz[0]));
    let mut reasons = Vec::new();
    if let Some(c) = from_conditions.filter(|c| *c < MIN_COVERAGE) {
        reasons.push(format!(
            "the sea conditions put {:.0} % of the heave variance at encounter frequencies below the band's {:.3} Hz lower edge",
            100.0 * (1.0 - c),
            band_hz[0]
        ));
    }
    if let (Some(r), Some(snr)) = (edge_ratio, edge_snr)
        && r >= MAX_EDGE_RATIO
        && snr >= MIN_EDGE_SNR
    {
        reasons.push(format!(
            "the displacement spectrum at the band's lower edge {:.3} Hz is still {:.0} % of its peak, its acceleration {snr:.0} times the noise floor: motion goes on below the band",
            band_hz[0],
            100.0 * r
        ));
    }
    HeaveCoverage {
        band_hz,
        from_conditions,
        edge_ratio,
        edge_snr,
        poor: !reasons.is_empty(),
        reason: (!reasons.is_empty()).then(|| reasons.join("; ")),
        observed_by: None,
    }
}

/// [`heave_coverage`] of a reconstructed motion over its statistics window: the band it
/// integrated in (`chain_band_hz` for the chain methods, which have none of their own)
/// and the Welch spectrum of its vertical acceleration (segments of a quarter of the
/// record, as the automatic band's).
pub fn motion_coverage(
    motion: &super::Motion,
    window: Range<usize>,
    chain_band_hz: [f64; 2],
    sea: Option<&SeaConditions>,
) -> HeaveCoverage {
    let band = motion.info.band_hz.unwrap_or(chain_band_hz);
    // The INS's smoothed height is the heave (its 1σ is given) only when a GNSS height of
    // RTK class aided it; with `(attitude only)` the heave is the band's.
    let heave_is_ins = motion
        .info
        .ins
        .as_ref()
        .is_some_and(|e| e.heave_std_m.is_some());
    if let Some(aid) = motion.info.aiding.as_deref().filter(|_| heave_is_ins) {
        // The INS's height, aided by a GNSS height, observes heave down to zero frequency,
        // and the heave is that height above its band's lower edge: the INS's 500-s
        // period, or a shorter record's own length, below which a short record cannot
        // tell heave from the slow mean. The conditions say how much of the sea's heave
        // lies below it (the accelerometer's spectrum, which the height does not need, is
        // not asked).
        return HeaveCoverage {
            observed_by: Some(aid.to_string()),
            ..heave_coverage(None, band, sea)
        };
    }
    let a = &motion.a_up_mps2[window];
    let nperseg = (a.len() / 4).next_power_of_two().min(a.len());
    let psd = crate::dsp::spectral::welch(a, motion.fs_hz, Some(nperseg)).ok();
    heave_coverage(psd.as_ref(), band, sea)
}

/// Variance fraction met inside the band (see [`heave_coverage`]).
fn conditions_coverage(s: &SeaConditions, band_hz: [f64; 2]) -> f64 {
    use std::f64::consts::PI;
    const G: f64 = crate::ingest::units::STANDARD_GRAVITY_MPS2;
    let wp = 2.0 * PI / s.tp_s;
    let mu0 = s.wave_heading_deg.to_radians();
    let (nw, nd) = (600, 73);
    let (w_lo, w_hi) = (0.3 * wp, 6.0 * wp);
    let dw = (w_hi - w_lo) / nw as f64;
    let (mut total, mut inside) = (0.0, 0.0);
    for i in 0..nw {
        let w = w_lo + (i as f64 + 0.5) * dw;
        let sigma = if w <= wp { 0.07 } else { 0.09 };
        let r = (-(w - wp).powi(2) / (2.0 * sigma * sigma * wp * wp)).exp();
        // Pierson-Moskowitz shape times the peak enhancement (the scale cancels).
        let s_w = w.powi(-5) * (-1.25 * (wp / w).powi(4)).exp() * JONSWAP_GAMMA.powf(r);
        for j in 0..nd {
            let theta = -PI / 2.0 + (j as f64 + 0.5) * PI / nd as f64;
            let d = theta.cos().powf(SPREADING_N);
            let e = s_w * d;
            let fe = (w - w * w / G * s.speed_mps * (mu0 + theta).cos()).abs() / (2.0 * PI);
            total += e;
            // Only the slow side is lost to the IMU: above the band the hull's response
            // is small (its heave follows the waves only at periods well above its
            // natural period), which the elevation spectrum here does not model.
            if fe >= band_hz[0] {
                inside += e;
            }
        }
    }
    if total > 0.0 { inside / total } else { 1.0 }
}

/// Smoothed acceleration spectrum at `f_hz` over its smallest smoothed value (the white
/// noise floor, between the motion and the drift of the lowest frequencies).
fn edge_snr(psd: &Psd, f_hz: f64) -> Option<f64> {
    let r = 2f64.powf(1.0 / 6.0);
    let smooth = |f: f64| {
        let (mut sum, mut n) = (0.0, 0);
        for (fk, s) in psd.freq_hz.iter().zip(&psd.psd) {
            if *fk >= f / r && *fk <= f * r && *fk > 0.0 {
                sum += s;
                n += 1;
            }
        }
        (n > 0).then(|| sum / n as f64)
    };
    let at_edge = smooth(f_hz)?;
    let f_max = psd.freq_hz.last().copied().unwrap_or(0.0) * 0.8;
    let mut floor = f64::INFINITY;
    let mut f = psd.freq_hz.get(1).copied().unwrap_or(f_hz);
    while f <= f_max {
        if let Some(v) = smooth(f).filter(|v| *v > 0.0) {
            floor = floor.min(v);
        }
        f *= r;
    }
    floor.is_finite().then(|| at_edge / floor)
}

/// Displacement spectrum at the lower edge over its in-band peak (see [`heave_coverage`]).
fn edge_ratio(psd: &Psd, band_hz: [f64; 2]) -> Option<f64> {
    let r = 2f64.powf(1.0 / 6.0);
    let disp = |f: f64| {
        let (lo, hi) = (f / r, f * r);
        let (mut sum, mut n) = (0.0, 0);
        for (fk, s) in psd.freq_hz.iter().zip(&psd.psd) {
            if *fk >= lo && *fk <= hi && *fk > 0.0 {
                sum += s / (2.0 * std::f64::consts::PI * fk).powi(4);
                n += 1;
            }
        }
        (n > 0).then(|| sum / n as f64)
    };
    let edge = disp(band_hz[0])?;
    let mut peak = 0.0f64;
    let mut f = band_hz[0];
    while f <= band_hz[1] {
        if let Some(v) = disp(f) {
            peak = peak.max(v);
        }
        f *= r;
    }
    (peak > 0.0).then(|| (edge / peak).min(1.0))
}
