//! Boat response: heave, pitch and roll of a 10–15 m planing high-speed boat as
//! second-order transfer functions of the encountered waves, slamming impacts, and
//! the rigid-body kinematics that carry the motion of the centre of gravity (CG) to
//! any point on board. The waves are [`super::sea`]'s and the encounter mapping
//! [`super::encounter`]'s; what sensors make of the motion is [`super::sensors`]'.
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
use rand_distr::{Distribution, Exp1};
use realfft::RealFftPlanner;

use super::encounter::{KNOT_M_S, encounter_omega, wave_number};
use super::sea::{G_M_S2, Spectrum, WaveComponent, uniform01};
use super::{SynthError, SynthRng};

/// Specific weight of sea water, N/m³ (ρ = 1025 kg/m³).
const SEA_WATER_N_M3: f64 = 1025.0 * G_M_S2;
/// Encounter components at or above this fraction of the sample rate are dropped
/// so that the record is free of aliasing.
const MAX_FE_OVER_FS: f64 = 0.45;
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
        let c_delta = self.displacement_kg * G_M_S2 / (SEA_WATER_N_M3 * self.beam_m.powi(3));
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

/// Motion of the CG on a uniform time grid: each degree of freedom as
/// [position, rate, acceleration].
#[derive(Debug, Clone)]
pub struct Motion {
    /// Sample rate, Hz.
    pub fs_hz: f64,
    /// Boat speed, m/s (constant course).
    pub speed_m_s: f64,
    /// Yaw ψ (ENU, from east anticlockwise), rad: the constant course.
    pub yaw_rad: f64,
    /// Encountered wave elevation at the CG, m.
    pub wave_m: Vec<f64>,
    /// Heave of the CG: m, m/s, m/s².
    pub heave: [Vec<f64>; 3],
    /// Roll φ: rad, rad/s, rad/s² (Euler-angle derivatives).
    pub roll: [Vec<f64>; 3],
    /// Pitch θ: rad, rad/s, rad/s².
    pub pitch: [Vec<f64>; 3],
    /// The impacts, in time order.
    pub slams: Vec<Slam>,
}

/// Position, velocity and acceleration of a point, world frame (ENU, z up), relative
/// to where the point would be on a boat at rest in calm water moving at constant speed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PointState {
    /// Displacement, m.
    pub pos_m: [f64; 3],
    /// Velocity, m/s (without the forward speed).
    pub vel_m_s: [f64; 3],
    /// Acceleration, m/s².
    pub acc_m_s2: [f64; 3],
}

impl Motion {
    /// Number of samples.
    pub fn len(&self) -> usize {
        self.wave_m.len()
    }

    /// True when there are no samples.
    pub fn is_empty(&self) -> bool {
        self.wave_m.is_empty()
    }

    /// Body angular velocity ω_b and acceleration α_b at sample `k`, rad/s and rad/s²,
    /// from the Z-Y-X Euler angles with constant yaw (Fossen 2011, eq. 2.40):
    /// `p = φ̇, q = θ̇ cos φ, r = -θ̇ sin φ`, and their time derivatives.
    pub fn body_rates(&self, k: usize) -> ([f64; 3], [f64; 3]) {
        let (phi, dphi, ddphi) = (self.roll[0][k], self.roll[1][k], self.roll[2][k]);
        let (dth, ddth) = (self.pitch[1][k], self.pitch[2][k]);
        let (s, c) = phi.sin_cos();
        let w = [dphi, dth * c, -dth * s];
        let a = [ddphi, ddth * c - dth * dphi * s, -ddth * s - dth * dphi * c];
        (w, a)
    }

    /// Rotation body → world `R = Rz(ψ) Ry(θ) Rx(φ)` at sample `k`.
    pub fn rotation(&self, k: usize) -> [[f64; 3]; 3] {
        rotation_zyx(self.roll[0][k], self.pitch[0][k], self.yaw_rad)
    }

    /// Kinematics of the point `r_cg_point_m` (body FLU, m, from the CG) at sample `k`:
    /// `p = p_cg + R r`, `v = v_cg + R (ω × r)`, `a = a_cg + R (α × r + ω × (ω × r))`
    /// (Fossen 2011 §2.2; the CG only heaves), less the static offset `r`.
    pub fn point(&self, k: usize, r_cg_point_m: [f64; 3]) -> PointState {
        let rot = self.rotation(k);
        let (w, al) = self.body_rates(k);
        let r = r_cg_point_m;
        let rr = mat_vec(&rot, r);
        let v_rel = mat_vec(&rot, cross(w, r));
        let a_rel = mat_vec(&rot, add(cross(al, r), cross(w, cross(w, r))));
        let yaw_rot = rotation_zyx(0.0, 0.0, self.yaw_rad);
        let r_static = mat_vec(&yaw_rot, r);
        PointState {
            pos_m: [
                rr[0] - r_static[0],
                rr[1] - r_static[1],
                self.heave[0][k] + rr[2] - r_static[2],
            ],
            vel_m_s: [v_rel[0], v_rel[1], self.heave[1][k] + v_rel[2]],
            acc_m_s2: [a_rel[0], a_rel[1], self.heave[2][k] + a_rel[2]],
        }
    }

    /// Specific force at the point `r_cg_point_m` (body FLU, m, from the CG) at sample
    /// `k`, body FLU, m/s²: `f = Rᵀ (a + g e_z)`; at rest it is `[0, 0, +g]`.
    pub fn specific_force(&self, k: usize, r_cg_point_m: [f64; 3]) -> [f64; 3] {
        let rot = self.rotation(k);
        let a = self.point(k, r_cg_point_m).acc_m_s2;
        mat_t_vec(&rot, [a[0], a[1], a[2] + G_M_S2])
    }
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
    let t_rec_s = n as f64 / fs_hz;
    let u_m_s = sea.speed_kn * KNOT_M_S;
    let mu0_rad = sea.wave_heading_deg.to_radians();
    let modes = boat.modes(sea.speed_kn);
    let half = n / 2;
    // spectra of: wave elevation, heave, pitch, roll
    let mut spec = vec![vec![Complex64::new(0.0, 0.0); half + 1]; 4];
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
    let mut planner = RealFftPlanner::<f64>::new();
    let ifft = planner.plan_fft_inverse(n);
    let time_series = |s: &[Complex64], order: i32| -> Vec<f64> {
        let mut buf: Vec<Complex64> = s
            .iter()
            .enumerate()
            .map(|(j, v)| v * Complex64::new(0.0, 2.0 * PI * j as f64 / t_rec_s).powi(order))
            .collect();
        buf[0].im = 0.0;
        if n.is_multiple_of(2) {
            buf[half].im = 0.0;
        }
        let mut out = vec![0.0; n];
        // lengths match by construction: n/2 + 1 bins for n samples
        if ifft.process(&mut buf, &mut out).is_err() {
            debug_assert!(false, "inverse FFT length mismatch");
        }
        out
    };
    let wave_m = time_series(&spec[0], 0);
    let mut heave = [
        time_series(&spec[1], 0),
        time_series(&spec[1], 1),
        time_series(&spec[1], 2),
    ];
    let mut pitch = [
        time_series(&spec[2], 0),
        time_series(&spec[2], 1),
        time_series(&spec[2], 2),
    ];
    let roll = [
        time_series(&spec[3], 0),
        time_series(&spec[3], 1),
        time_series(&spec[3], 2),
    ];
    let slams = draw_slams(boat, sea, t_rec_s, rng);
    for slam in &slams {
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
    // The course is irrelevant to the motion; it only orients the GNSS track.
    Ok(Motion {
        fs_hz,
        speed_m_s: u_m_s,
        yaw_rad: 0.0,
        wave_m,
        heave,
        roll,
        pitch,
        slams,
    })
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
                peak_m_s2: peak_g * G_M_S2,
                width_s,
            });
        }
        t += 2.0 * span;
    }
    slams
}

/// `sin x / x`, 1 at 0.
fn sinc(x: f64) -> f64 {
    if x.abs() < 1e-8 { 1.0 } else { x.sin() / x }
}

/// `R = Rz(ψ) Ry(θ) Rx(φ)` (body FLU → world ENU), rad.
pub fn rotation_zyx(roll_rad: f64, pitch_rad: f64, yaw_rad: f64) -> [[f64; 3]; 3] {
    let (sf, cf) = roll_rad.sin_cos();
    let (st, ct) = pitch_rad.sin_cos();
    let (sp, cp) = yaw_rad.sin_cos();
    [
        [cp * ct, cp * st * sf - sp * cf, cp * st * cf + sp * sf],
        [sp * ct, sp * st * sf + cp * cf, sp * st * cf - cp * sf],
        [-st, ct * sf, ct * cf],
    ]
}

pub(crate) fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

pub(crate) fn add(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}

pub(crate) fn mat_vec(m: &[[f64; 3]; 3], v: [f64; 3]) -> [f64; 3] {
    [0, 1, 2].map(|i| m[i][0] * v[0] + m[i][1] * v[1] + m[i][2] * v[2])
}

pub(crate) fn mat_t_vec(m: &[[f64; 3]; 3], v: [f64; 3]) -> [f64; 3] {
    [0, 1, 2].map(|i| m[0][i] * v[0] + m[1][i] * v[1] + m[2][i] * v[2])
}
