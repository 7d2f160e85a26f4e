//! Cue fidelity: how closely the simulator's cues at the rider's head follow the boat's,
//! in the perception band. Computing the cues is [`super::cues`]'s job.
//!
//! Both cues are band-passed (Butterworth order 2, zero phase, `fidelity.band_hz`; the
//! shipped 0.1–5 Hz spans ISO 2631-1:1997's motion-sickness band, 0.1–0.5 Hz, up to the
//! paper's 5 Hz low-pass on the heave acceleration, above which the trial carries no
//! motion); per channel we report the Pearson correlation and the RMS error. The score
//! the fit maximises is `1 − ½ (E_f + E_ω)` with `E_f = √(Σ err²/Σ boat²)` over the three
//! specific-force channels, and `E_ω` the same over the two angular rates (when the boat
//! has no rotation, `E_f` alone): a false cue in a quiet channel counts against it.
//! Following the evaluation of Reid & Nahon (UTIAS Report 296, 1985) of specific force and
//! angular rate at the pilot's head.

use serde::{Deserialize, Serialize};

use super::WashoutError;
use super::cues::{CHANNELS, Cues};
use crate::dsp::design::{BandType, butter};
use crate::dsp::sos::sosfiltfilt;

/// One channel's agreement in the perception band.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ChannelFidelity {
    /// Channel name (see [`CHANNELS`]).
    pub channel: String,
    /// Pearson correlation of boat and simulator (`None` when either is constant).
    pub correlation: Option<f64>,
    /// RMS of simulator minus boat (m/s² or rad/s).
    pub rms_error: f64,
    /// RMS of the boat's cue (m/s² or rad/s).
    pub rms_boat: f64,
    /// RMS of the simulator's cue.
    pub rms_sim: f64,
}

/// Fidelity of a run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Fidelity {
    /// The perception band, Hz.
    pub band_hz: [f64; 2],
    /// Per channel.
    pub channels: Vec<ChannelFidelity>,
    /// `1 − ½ (E_f + E_ω)` (see the module doc): 1 is perfect.
    pub score: f64,
}

/// Compares boat and simulator cues sampled at `fs_hz` in `band_hz`.
///
/// # Errors
/// [`WashoutError::Design`] when the band is at or above Nyquist or the series is too
/// short for the zero-phase filter.
pub fn fidelity(
    boat: &Cues,
    sim: &Cues,
    band_hz: [f64; 2],
    fs_hz: f64,
) -> Result<Fidelity, WashoutError> {
    let err = |e: crate::dsp::DspError| WashoutError::Design {
        what: "fidelity band-pass",
        message: e.to_string(),
    };
    let sos = butter(2, &band_hz, BandType::Bandpass, fs_hz).map_err(err)?;
    let mut channels = Vec::with_capacity(CHANNELS.len());
    for (c, name) in CHANNELS.iter().enumerate() {
        let b = sosfiltfilt(&sos, &boat.channel(c)).map_err(err)?;
        let s = sosfiltfilt(&sos, &sim.channel(c)).map_err(err)?;
        channels.push(compare(name, &b, &s));
    }
    let energy = |range: std::ops::Range<usize>| {
        let e: f64 = channels[range.clone()]
            .iter()
            .map(|c| c.rms_error.powi(2))
            .sum();
        let b: f64 = channels[range].iter().map(|c| c.rms_boat.powi(2)).sum();
        (b > 0.0).then(|| (e / b).sqrt())
    };
    let score = match (energy(0..3), energy(3..5)) {
        (Some(f), Some(w)) => 1.0 - 0.5 * (f + w),
        (Some(e), None) | (None, Some(e)) => 1.0 - e,
        (None, None) => 1.0,
    };
    Ok(Fidelity {
        band_hz,
        channels,
        score,
    })
}

fn compare(name: &str, b: &[f64], s: &[f64]) -> ChannelFidelity {
    let n = b.len() as f64;
    let mean = |x: &[f64]| x.iter().sum::<f64>() / n;
    let (mb, ms) = (mean(b), mean(s));
    let (mut sbb, mut sss, mut sbs, mut see) = (0.0, 0.0, 0.0, 0.0);
    for (x, y) in b.iter().zip(s) {
        let (db, ds) = (x - mb, y - ms);
        sbb += db * db;
        sss += ds * ds;
        sbs += db * ds;
        see += (y - x) * (y - x);
    }
    let rms = |x: &[f64]| (x.iter().map(|v| v * v).sum::<f64>() / n).sqrt();
    ChannelFidelity {
        channel: name.to_string(),
        correlation: (sbb > 0.0 && sss > 0.0).then(|| sbs / (sbb * sss).sqrt()),
        rms_error: (see / n).sqrt(),
        rms_boat: rms(b),
        rms_sim: rms(s),
    }
}
