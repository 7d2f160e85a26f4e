//! Boat response: the hull of a 10–15 m planing high-speed boat and its heave, pitch and
//! roll as second-order transfer functions of the encountered waves, with the slamming
//! impacts of [`super::slam`] added, giving the motion of the centre of gravity (CG).
//! The waves are [`super::sea`]'s and the encounter mapping [`super::encounter`]'s;
//! carrying the motion to points on board is [`super::kinematics`]'.
//!
//! ```
//! use seakeep::synth::boat::SecondOrder;
//! // a 1 Hz mode with 30 % damping amplifies by 1/(2ζ) at resonance
//! let mode = SecondOrder { fn_hz: 1.0, zeta: 0.3 };
//! let h = mode.response(2.0 * std::f64::consts::PI);
//! assert!((h.norm() - 1.0 / 0.6).abs() < 1e-12);
//! ```

use std::f64::consts::PI;

use num_complex::Complex64;
use realfft::RealFftPlanner;

use super::encounter::{KNOT_M_S, encounter_omega, wave_number};
// Paths of the first version of this module, where the kinematics lived.
pub use super::kinematics::{Motion, PointState, rotation_zyx};
use super::sea::{Spectrum, WaveComponent};
use super::slam::{Slam, draw_slams};
use super::{SynthError, SynthRng};
use crate::ingest::units::STANDARD_GRAVITY_MPS2;

/// Specific weight of sea water, N/m³ (ρ = 1025 kg/m³).
const SEA_WATER_N_M3: f64 = 1025.0 * STANDARD_GRAVITY_MPS2;
/// Encounter components at or above this fraction of the sample rate are dropped
/// so that the record is free of aliasing.
const MAX_FE_OVER_FS: f64 = 0.45;
/// A damped second-order mode `H(ω) = ωn² / (ωn² - ω² + 2iζωnω)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SecondOrder {
    /// Undamped natural frequency, Hz.
    pub fn_hz: f64,
    /// Damping ratio ζ (dimensionless).
    pub zeta: f64,
}

impl SecondOrder {
    /// Complex gain at the signed angular frequency `omega_rad_s` (rad/s);
    /// `H(-ω) = conj H(ω)`. Unity at ω = 0 (the boat follows long waves).
    pub fn response(&self, omega_rad_s: f64) -> Complex64 {
        let wn = 2.0 * PI * self.fn_hz;
        let den = Complex64::new(
            wn * wn - omega_rad_s * omega_rad_s,
            2.0 * self.zeta * wn * omega_rad_s,
        );
        Complex64::new(wn * wn, 0.0) / den
    }

    fn lerp(a: SecondOrder, b: SecondOrder, x: f64) -> SecondOrder {
        SecondOrder {
            fn_hz: a.fn_hz + (b.fn_hz - a.fn_hz) * x,
            zeta: a.zeta + (b.zeta - a.zeta) * x,
        }
    }
}

/// The boat: hull particulars and its heave, pitch and roll modes.
///
/// The modes are given at 10 and 45 knots and interpolated linearly in speed: the
/// dynamic lift of a planing hull stiffens heave and pitch and adds damping as speed
/// grows (Faltinsen 2005, Hydrodynamics of High-Speed Marine Vehicles, ch. 7–9), while
/// roll stays light and lightly damped.
#[derive(Debug, Clone, PartialEq)]
pub struct BoatParams {
    /// Waterline length L, m.
    pub length_m: f64,
    /// Chine beam b, m.
    pub beam_m: f64,
    /// Deadrise β at mid-chine, degrees.
    pub deadrise_deg: f64,
    /// Running trim τ, degrees.
    pub trim_deg: f64,
    /// Displacement, kg.
    pub displacement_kg: f64,
    /// Heave mode at 10 and 45 knots.
    pub heave: [SecondOrder; 2],
    /// Pitch mode at 10 and 45 knots.
    pub pitch: [SecondOrder; 2],
    /// Roll mode at 10 and 45 knots.
    pub roll: [SecondOrder; 2],
    /// Position of the CG from the reference point (pilot seat), body FLU, m.
    pub r_ref_cg_m: [f64; 3],
    /// Distance forward of the CG at which the impact acts, m: an impact of vertical
    /// acceleration a at the CG comes with pitch acceleration -a / lever (bow up).
    pub slam_lever_m: f64,
}

impl Default for BoatParams {
    /// A 12 m, 10 t planing patrol boat with 20° deadrise, 4° trim: heave/pitch
    /// 0.7–1.2 Hz with ζ 0.2–0.35, stiffened and damped by dynamic lift as speed grows
    /// (Faltinsen 2005, ch. 7 and 9; a hydrostatic estimate gives 0.56 Hz at rest), roll
    /// about 0.4 Hz with ζ 0.1–0.2. How these were chosen: `src/synth/PHYSICS.md` §3.
    fn default() -> Self {
        BoatParams {
            length_m: 12.0,
            beam_m: 3.0,
            deadrise_deg: 20.0,
            trim_deg: 4.0,
            displacement_kg: 10_000.0,
            heave: [
                SecondOrder {
                    fn_hz: 0.8,
                    zeta: 0.2,
                },
                SecondOrder {
                    fn_hz: 1.2,
                    zeta: 0.35,
                },
            ],
            pitch: [
                SecondOrder {
                    fn_hz: 0.7,
                    zeta: 0.2,
                },
                SecondOrder {
                    fn_hz: 1.1,
                    zeta: 0.3,
                },
            ],
            roll: [
                SecondOrder {
                    fn_hz: 0.45,
                    zeta: 0.1,
                },
                SecondOrder {
                    fn_hz: 0.4,
                    zeta: 0.2,
                },
            ],
            r_ref_cg_m: [0.5, 0.0, -1.0],
            slam_lever_m: 6.0,
        }
    }
}

impl BoatParams {
    /// Heave, pitch and roll modes at `speed_kn` (clamped to 10–45 knots).
    pub fn modes(&self, speed_kn: f64) -> [SecondOrder; 3] {
        let x = ((speed_kn - 10.0) / 35.0).clamp(0.0, 1.0);
        [
            SecondOrder::lerp(self.heave[0], self.heave[1], x),
            SecondOrder::lerp(self.pitch[0], self.pitch[1], x),
            SecondOrder::lerp(self.roll[0], self.roll[1], x),
        ]
    }

    /// Average of the ten percent highest impact accelerations at the CG, g, by
    /// Savitsky & Brown (1976), "Procedures for hydrodynamic evaluation of planing
    /// hulls in smooth and rough water", Marine Technology 13(4):
    /// `n = 0.0104 (H⅓/b + 0.084) (τ/4) (5/3 - β/30) (V/√L)² (L/b) / C_Δ`
    /// with V in knots, L in feet, τ and β in degrees, `C_Δ = Δ / (w b³)`.
    ///
    /// * `hs_m`: significant wave height H⅓, m; `speed_kn`: V, knots.
    pub fn impact_g_one_tenth(&self, hs_m: f64, speed_kn: f64) -> f64 {
        let l_ft = self.length_m / 0.3048;
        let c_delta =
            self.displacement_kg * STANDARD_GRAVITY_MPS2 / (SEA_WATER_N_M3 * self.beam_m.powi(3));
        0.0104
            * (hs_m / self.beam_m + 0.084)
            * (self.trim_deg / 4.0)
            * (5.0 / 3.0 - self.deadrise_deg / 30.0)
            * (speed_kn / l_ft.sqrt()).powi(2)
            * (self.length_m / self.beam_m)
            / c_delta
    }

    /// Validates the particulars.
    ///
    /// # Errors
    /// [`SynthError::InvalidParameter`] for a non-positive size or a mode with
    /// frequency ≤ 0 or damping outside (0, 2].
    pub fn validate(&self) -> Result<(), SynthError> {
        for (name, v) in [
            ("length_m", self.length_m),
            ("beam_m", self.beam_m),
            ("displacement_kg", self.displacement_kg),
            ("slam_lever_m", self.slam_lever_m),
        ] {
            if !(v > 0.0 && v.is_finite()) {
                return Err(SynthError::invalid(name, v, "boat particulars must be > 0"));
            }
        }
        for m in self.heave.iter().chain(&self.pitch).chain(&self.roll) {
            if !(m.fn_hz > 0.0 && m.zeta > 0.0 && m.zeta <= 2.0) {
                return Err(SynthError::invalid(
                    "mode fn_hz/zeta",
                    m.fn_hz,
                    "need fn > 0 Hz and 0 < ζ ≤ 2",
                ));
            }
        }
        Ok(())
    }
}

/// The sea and how the boat meets it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SeaConditions {
    /// The wave spectrum.
    pub spectrum: Spectrum,
    /// cos^n spreading exponent; `None` for long-crested waves.
    pub spreading_n: Option<f64>,
    /// Boat speed through the water, knots.
    pub speed_kn: f64,
    /// Relative wave heading μ, degrees: 180 head seas, 0 following seas.
    pub wave_heading_deg: f64,
}

/// Synthesises the boat's motion for one run.
///
/// * `boat`: the hull and its modes; `sea`: the waves and how they are met.
/// * `comps`: the wave components (from [`Spectrum::realise`] with the same duration).
/// * `duration_s`, `fs_hz`: record length (s) and sample rate (Hz); n = duration × fs.
/// * `rng`: the random stream of the slams.
///
/// Each wave component of amplitude A, phase φ, direction μ meets the boat at
/// `ωe = ω - k U cos μ` and excites (a long-wave, Froude–Krylov-type averaging over the
/// L × b planing footprint, `F = sinc(kL cos μ / 2) sinc(kb sin μ / 2)`; PHYSICS.md §3):
/// heave by the mean elevation `F A`, pitch (bow down) by minus the mean slope along x
/// `i k cos μ F A`, roll (starboard down) by the mean slope along y `-i k sin μ F A`;
/// each passes through its mode's [`SecondOrder`]. The complex amplitudes are placed
/// in the Fourier bin nearest |fe| (conjugated when ωe < 0) and brought to time by
/// inverse real FFT, the rates and accelerations by multiplying with (iωe)ⁿ first.
/// Impacts (see [`draw_slams`]) are added in closed form.
///
/// # Errors
/// [`SynthError::InvalidParameter`] for a bad sample rate, duration or boat.
pub fn synthesise_motion(
    boat: &BoatParams,
    sea: &SeaConditions,
    comps: &[WaveComponent],
    duration_s: f64,
    fs_hz: f64,
    rng: &mut SynthRng,
) -> Result<Motion, SynthError> {
    let n = check_record(boat, sea, duration_s, fs_hz)?;
    let t_rec_s = n as f64 / fs_hz;
    let spec = encounter_spectra(boat, sea, comps, n, fs_hz);
    let to_time = InverseFft::new(n, t_rec_s);
    let wave_m = to_time.series(&spec[0], 0);
    let [mut heave, mut pitch, roll] =
        [&spec[1], &spec[2], &spec[3]].map(|s| [0, 1, 2].map(|order| to_time.series(s, order)));
    let slams = draw_slams(boat, sea, t_rec_s, rng);
    add_slams(&slams, boat, fs_hz, &mut heave, &mut pitch);
    // The course is irrelevant to the motion; it only orients the GNSS track.
    Ok(Motion {
        fs_hz,
        speed_m_s: sea.speed_kn * KNOT_M_S,
        yaw_rad: 0.0,
        wave_m,
        heave,
        roll,
        pitch,
        slams,
    })
}

/// Checks the boat, rate, duration and speed; returns the number of samples.
fn check_record(
    boat: &BoatParams,
    sea: &SeaConditions,
    duration_s: f64,
    fs_hz: f64,
) -> Result<usize, SynthError> {
    boat.validate()?;
    if !(1.0..=10_000.0).contains(&fs_hz) {
        return Err(SynthError::invalid(
            "fs_hz",
            fs_hz,
            "give a sample rate of 1..10000 Hz",
        ));
    }
    let n = (duration_s * fs_hz).round() as usize;
    if !(duration_s.is_finite() && n >= 16) {
        return Err(SynthError::invalid(
            "duration_s",
            duration_s,
            "the record needs at least 16 samples",
        ));
    }
    if !(sea.speed_kn >= 0.0 && sea.speed_kn <= 80.0) {
        return Err(SynthError::invalid(
            "speed_kn",
            sea.speed_kn,
            "give a speed of 0..80 knots",
        ));
    }
    Ok(n)
}

/// The one-sided spectra (n/2 + 1 bins of an n-sample record) of the wave elevation,
/// heave, pitch and roll: each component in the bin nearest its encounter frequency
/// (see [`synthesise_motion`]).
fn encounter_spectra(
    boat: &BoatParams,
    sea: &SeaConditions,
    comps: &[WaveComponent],
    n: usize,
    fs_hz: f64,
) -> [Vec<Complex64>; 4] {
    let t_rec_s = n as f64 / fs_hz;
    let u_m_s = sea.speed_kn * KNOT_M_S;
    let mu0_rad = sea.wave_heading_deg.to_radians();
    let modes = boat.modes(sea.speed_kn);
    let half = n / 2;
    let mut spec: [Vec<Complex64>; 4] =
        std::array::from_fn(|_| vec![Complex64::new(0.0, 0.0); half + 1]);
    let fe_max_hz = MAX_FE_OVER_FS * fs_hz;
    for c in comps {
        let w = 2.0 * PI * c.f_hz;
        let k = wave_number(w);
        let mu = mu0_rad + c.dir_offset_rad;
        let we = encounter_omega(w, u_m_s, mu);
        let bin = (we.abs() / (2.0 * PI) * t_rec_s).round() as usize;
        if bin == 0 || bin >= half || we.abs() / (2.0 * PI) >= fe_max_hz {
            continue;
        }
        let a = Complex64::from_polar(c.amp_m, c.phase_rad);
        let foot =
            sinc(0.5 * k * boat.length_m * mu.cos()) * sinc(0.5 * k * boat.beam_m * mu.sin());
        let i = Complex64::new(0.0, 1.0);
        let x = [
            a,
            modes[0].response(we) * foot * a,
            modes[1].response(we) * i * k * mu.cos() * foot * a,
            modes[2].response(we) * (-i) * k * mu.sin() * foot * a,
        ];
        for (s, xv) in spec.iter_mut().zip(x) {
            s[bin] += 0.5 * if we < 0.0 { xv.conj() } else { xv };
        }
    }
    spec
}

/// The inverse real FFT of an n-sample record of length `t_rec_s`.
struct InverseFft {
    n: usize,
    t_rec_s: f64,
    ifft: std::sync::Arc<dyn realfft::ComplexToReal<f64>>,
}

impl InverseFft {
    fn new(n: usize, t_rec_s: f64) -> Self {
        let ifft = RealFftPlanner::<f64>::new().plan_fft_inverse(n);
        InverseFft { n, t_rec_s, ifft }
    }

    /// The time series of spectrum `s` differentiated `order` times (times (iω)ⁿ).
    fn series(&self, s: &[Complex64], order: i32) -> Vec<f64> {
        let (n, t_rec_s) = (self.n, self.t_rec_s);
        let mut buf: Vec<Complex64> = s
            .iter()
            .enumerate()
            .map(|(j, v)| v * Complex64::new(0.0, 2.0 * PI * j as f64 / t_rec_s).powi(order))
            .collect();
        buf[0].im = 0.0;
        if n.is_multiple_of(2) {
            buf[n / 2].im = 0.0;
        }
        let mut out = vec![0.0; n];
        // lengths match by construction: n/2 + 1 bins for n samples
        if self.ifft.process(&mut buf, &mut out).is_err() {
            debug_assert!(false, "inverse FFT length mismatch");
        }
        out
    }
}

/// Adds each slam's heave (position, velocity, acceleration) profile, and the pitch it
/// gives through the slam lever (`-p / slam_lever_m`), to the motion.
fn add_slams(
    slams: &[Slam],
    boat: &BoatParams,
    fs_hz: f64,
    heave: &mut [Vec<f64>; 3],
    pitch: &mut [Vec<f64>; 3],
) {
    let n = heave[0].len();
    for slam in slams {
        let span = Slam::half_span_s();
        let k0 = ((slam.t_s - span) * fs_hz).floor().max(0.0) as usize;
        let k1 = (((slam.t_s + span) * fs_hz).ceil() as usize).min(n - 1);
        for k in k0..=k1 {
            let p = slam.profile(k as f64 / fs_hz);
            for d in 0..3 {
                heave[d][k] += p[d];
                pitch[d][k] -= p[d] / boat.slam_lever_m;
            }
        }
    }
}

/// `sin x / x`, 1 at 0.
fn sinc(x: f64) -> f64 {
    if x.abs() < 1e-8 { 1.0 } else { x.sin() / x }
}
