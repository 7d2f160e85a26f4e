//! Slamming of a planing hull: when impacts happen (a Poisson process whose rate grows
//! with speed and sea state), how hard (Fridsma's exponential distribution scaled to
//! Savitsky & Brown's average of the highest tenth) and their shape (a half-sine pulse
//! with a momentum-balancing relief). Adding them to the motion is [`super::boat`]'s job.
//!
//! ```
//! use seakeep::synth::slam::Slam;
//! // the impact gives back the velocity it takes: no net change after the event
//! let s = Slam { t_s: 1.0, peak_m_s2: 30.0, width_s: 0.1 };
//! let after = s.profile(1.0 + Slam::half_span_s() + 0.01);
//! assert!(after[0].abs() < 1e-12 && after[1].abs() < 1e-12 && after[2].abs() < 1e-12);
//! ```

use std::f64::consts::PI;

use rand_distr::{Distribution, Exp1};

use super::SynthRng;
use super::boat::{BoatParams, SeaConditions};
use super::encounter::{KNOT_M_S, encounter_omega};
use super::sea::uniform01;
use crate::ingest::units::STANDARD_GRAVITY_MPS2;

/// Crest height above which a wave launches the boat at `SLAM_U0_M_S`, m; it scales
/// with 1/U² (a Froude-type argument: the vertical speed a crest imparts grows with U).
const SLAM_CREST_M: f64 = 0.35;
/// Reference speed of `SLAM_CREST_M`, m/s (about 29 knots).
const SLAM_U0_M_S: f64 = 15.0;
/// Below this speed the boat is not planing and does not slam, knots.
const SLAM_MIN_SPEED_KN: f64 = 12.0;
/// Duration of the relief (fall before and rebound after) that balances each impact
/// so that the heave velocity and position return to their values before it, s.
const SLAM_RELIEF_S: f64 = 0.6;
/// Largest impact drawn, in g: a hard cap on the exponential tail.
const SLAM_MAX_G: f64 = 8.0;
/// Impacts below this peak, in g, are not modelled (they vanish in the noise).
const SLAM_MIN_G: f64 = 0.2;

/// One slamming impact.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Slam {
    /// Time of the peak, s.
    pub t_s: f64,
    /// Peak vertical acceleration at the CG above the wave motion, m/s².
    pub peak_m_s2: f64,
    /// Duration of the half-sine impact pulse, s.
    pub width_s: f64,
}

impl Slam {
    /// Heave displacement (m), velocity (m/s) and acceleration (m/s²) that this impact
    /// adds at time `t_s`: a half-sine pulse of peak A and width T centred on t0, less
    /// a centred Hann relief of width Tr and the same area `2AT/π`. Both are symmetric
    /// about t0, so the net change in velocity and in position is zero (the boat falls
    /// into the trough and is stopped hard). The integrals are in closed form.
    pub fn profile(&self, t_s: f64) -> [f64; 3] {
        let (a, w, tr) = (self.peak_m_s2, self.width_s, SLAM_RELIEF_S);
        let area = 2.0 * a * w / PI;
        // [acceleration, velocity, displacement] while summing, reversed at the end
        let mut out = [0.0; 3];
        let s = t_s - (self.t_s - 0.5 * w);
        if s > 0.0 {
            if s < w {
                out[0] += a * (PI * s / w).sin();
                out[1] += a * w / PI * (1.0 - (PI * s / w).cos());
                out[2] += a * w / PI * (s - w / PI * (PI * s / w).sin());
            } else {
                out[1] += area;
                out[2] += a * w * w / PI + area * (s - w);
            }
        }
        let u = t_s - (self.t_s - 0.5 * tr);
        if u > 0.0 {
            let k = area / tr;
            let c = 2.0 * PI / tr;
            if u < tr {
                out[0] -= k * (1.0 - (c * u).cos());
                out[1] -= k * (u - (c * u).sin() / c);
                out[2] -= k * (0.5 * u * u + ((c * u).cos() - 1.0) / (c * c));
            } else {
                out[1] -= area;
                out[2] -= 0.5 * k * tr * tr + area * (u - tr);
            }
        }
        [out[2], out[1], out[0]]
    }

    /// Half the support of [`Slam::profile`], s.
    pub fn half_span_s() -> f64 {
        0.5 * SLAM_RELIEF_S
    }
}

/// Draws the slamming impacts of one run.
///
/// Rate: a crest higher than `a_c = 0.35 m × (15 m/s / U)²` launches the boat; crest
/// heights are Rayleigh distributed, `P(a > a_c) = exp(-8 a_c² / Hs²)`, and the boat
/// meets waves at the encounter frequency of the spectral peak, so impacts arrive as a
/// Poisson process of rate `λ = |fe(fp)| exp(-8 a_c²/Hs²)`, growing with speed and sea
/// state (none below 12 knots). Peaks are exponentially distributed (Fridsma 1971,
/// "A systematic study of the rough-water performance of planing boats", Stevens
/// Inst. Tech. Rep. 1495) with the mean that makes the average of the highest tenth
/// equal Savitsky & Brown's [`BoatParams::impact_g_one_tenth`]: mean = n⅒ / (1 + ln 10);
/// capped at 8 g. Pulse width is uniform in 50–150 ms.
pub fn draw_slams(
    boat: &BoatParams,
    sea: &SeaConditions,
    t_rec_s: f64,
    rng: &mut SynthRng,
) -> Vec<Slam> {
    let hs_m = sea.spectrum.hs_m;
    if hs_m <= 0.0 || sea.speed_kn < SLAM_MIN_SPEED_KN {
        return Vec::new();
    }
    let u_m_s = sea.speed_kn * KNOT_M_S;
    let wp = 2.0 * PI / sea.spectrum.tp_s;
    let fe_hz = encounter_omega(wp, u_m_s, sea.wave_heading_deg.to_radians()).abs() / (2.0 * PI);
    let a_c = SLAM_CREST_M * (SLAM_U0_M_S / u_m_s).powi(2);
    let rate_hz = fe_hz * (-8.0 * a_c * a_c / (hs_m * hs_m)).exp();
    if rate_hz < 1e-6 {
        return Vec::new();
    }
    let mean_g = boat.impact_g_one_tenth(hs_m, sea.speed_kn) / (1.0 + 10f64.ln());
    let span = Slam::half_span_s();
    let mut slams = Vec::new();
    let mut t = span;
    loop {
        let gap: f64 = Exp1.sample(rng);
        t += gap / rate_hz;
        if t > t_rec_s - 2.0 * span {
            break;
        }
        let e: f64 = Exp1.sample(rng);
        let width_s = 0.05 + 0.1 * uniform01(rng);
        let peak_g = (mean_g * e).min(SLAM_MAX_G);
        if peak_g >= SLAM_MIN_G {
            slams.push(Slam {
                t_s: t,
                peak_m_s2: peak_g * STANDARD_GRAVITY_MPS2,
                width_s,
            });
        }
        t += 2.0 * span;
    }
    slams
}
