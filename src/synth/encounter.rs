//! Encounter: the frequency at which a boat moving through a wave field meets each
//! wave, and the named relative headings of a trial plan. The waves themselves are
//! [`super::sea`]'s; the boat's response to them is [`super::boat`]'s.
//!
//! ```
//! use seakeep::synth::encounter::encounter_omega;
//! // a 5 s wave met head-on at 30 knots: ωe = ω + ω² U / g
//! let w = 2.0 * std::f64::consts::PI / 5.0;
//! let u = 30.0 * 0.514444;
//! let we = encounter_omega(w, u, std::f64::consts::PI);
//! assert!((we - (w + w * w * u / 9.80665)).abs() < 1e-12);
//! ```

use std::fmt;
use std::str::FromStr;

use super::SynthError;
use crate::ingest::units::STANDARD_GRAVITY_MPS2;

/// One knot in m/s (the trial format's `knots` unit).
pub const KNOT_M_S: f64 = 0.514444;

/// Encounter angular frequency, rad/s (signed: negative when the boat overtakes the wave).
///
/// * `omega_rad_s`: absolute wave angular frequency ω, rad/s.
/// * `speed_m_s`: boat speed U, m/s.
/// * `mu_rad`: relative wave heading μ, rad: π for head seas, 0 for following seas
///   (the angle between the boat's heading and the waves' direction of propagation).
///
/// Formula: `ωe = ω - k U cos μ` with the deep-water dispersion relation `k = ω²/g`
/// (ITTC Recommended Procedure 7.5-02-07-02.1, Seakeeping Experiments; Fossen 2011,
/// Handbook of Marine Craft Hydrodynamics and Motion Control, §5.1.2). Deep water is
/// adequate when the depth exceeds half a wavelength (20 m for a 5 s wave).
pub fn encounter_omega(omega_rad_s: f64, speed_m_s: f64, mu_rad: f64) -> f64 {
    omega_rad_s - omega_rad_s * omega_rad_s / STANDARD_GRAVITY_MPS2 * speed_m_s * mu_rad.cos()
}

/// Wave number in deep water, rad/m: `k = ω²/g`.
pub fn wave_number(omega_rad_s: f64) -> f64 {
    omega_rad_s * omega_rad_s / STANDARD_GRAVITY_MPS2
}

/// The relative headings of a seakeeping trial plan (ITTC 7.5-04-01-01.1, sea trials).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Heading {
    /// Waves from ahead, μ = 180°.
    Head,
    /// Waves from 45° off the bow, μ = 135°.
    Bow,
    /// Waves from the side, μ = 90°.
    Beam,
    /// Waves from 45° off the stern, μ = 45°.
    Quartering,
    /// Waves from astern, μ = 0°.
    Following,
}

impl Heading {
    /// All headings, head to following.
    pub const ALL: [Heading; 5] = [
        Heading::Head,
        Heading::Bow,
        Heading::Beam,
        Heading::Quartering,
        Heading::Following,
    ];

    /// The relative wave heading μ, degrees (180 = head seas), of the trial format.
    pub fn wave_heading_deg(self) -> f64 {
        match self {
            Heading::Head => 180.0,
            Heading::Bow => 135.0,
            Heading::Beam => 90.0,
            Heading::Quartering => 45.0,
            Heading::Following => 0.0,
        }
    }

    /// The name used in trial files.
    pub fn as_str(self) -> &'static str {
        match self {
            Heading::Head => "head",
            Heading::Bow => "bow",
            Heading::Beam => "beam",
            Heading::Quartering => "quartering",
            Heading::Following => "following",
        }
    }
}

impl fmt::Display for Heading {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.as_str())
    }
}

impl FromStr for Heading {
    type Err = SynthError;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        Heading::ALL
            .into_iter()
            .find(|h| h.as_str() == s)
            .ok_or_else(|| SynthError::Choice {
                name: "heading",
                value: s.to_string(),
                expected: "head | bow | beam | quartering | following",
            })
    }
}
