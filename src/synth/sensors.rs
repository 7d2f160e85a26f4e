//! Sensor error models: what an accelerometer, a gyro and a GNSS receiver make of the
//! true motion. White noise, turn-on bias, bias instability, bias random walk, scale
//! factor, misalignment, saturation and quantisation for the inertial triads (IEEE Std
//! 952-1997 and 1293-1998 error terms), position and velocity noise for the GNSS.
//! The true motion is [`super::boat`]'s; writing the readings is [`super::write`]'s.
//!
//! ```
//! use seakeep::synth::sensors::{TriadModel, Triad};
//! use seakeep::synth::seeded_rng;
//! // an ideal accelerometer at rest reads +g on z (FLU)
//! let mut rng = seeded_rng(1, 0, 0);
//! let acc = Triad::new(TriadModel::ideal(), &mut rng);
//! let out = acc.measure(&[[0.0, 0.0, 9.80665]; 4], 200.0, &mut rng);
//! assert_eq!(out.values[3], [0.0, 0.0, 9.80665]);
//! ```

use rand_distr::{Distribution, StandardNormal};

use super::SynthRng;
use super::encounter::KNOT_M_S;
use super::kinematics::{Motion, mat_vec};

/// Mean Earth radius used for the flat-Earth track, m (IUGG).
const EARTH_RADIUS_M: f64 = 6_371_008.8;

/// Error model of a three-axis inertial sensor; every quantity in the sensor's unit
/// (m/s² for an accelerometer, rad/s for a gyro).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TriadModel {
    /// White-noise density N, unit/√Hz, as on a datasheet: the one-sided PSD of the
    /// noise is N², so the per-sample standard deviation is `N √(fs/2)`. (The IEEE 952
    /// angle/velocity random walk coefficient of the same noise is `N/√2`.)
    pub noise_density: f64,
    /// Standard deviation of the constant turn-on bias drawn per axis, unit.
    pub bias_sigma: f64,
    /// Bias instability as a first-order Gauss–Markov process: stationary standard
    /// deviation, unit.
    pub bias_instability: f64,
    /// Correlation time of the bias instability, s.
    pub bias_corr_s: f64,
    /// Bias random walk K, unit/√s: the bias drifts with standard deviation `K √t`
    /// (rate random walk of IEEE 952). This is what makes an integrated heave climb.
    pub random_walk: f64,
    /// Standard deviation of the scale-factor error per axis (dimensionless).
    pub scale_sigma: f64,
    /// Standard deviation of each small misalignment angle, rad.
    pub misalign_sigma_rad: f64,
    /// Quantisation step (one LSB), unit; 0 for none.
    pub lsb: f64,
    /// Full-scale range ±, unit; readings beyond it clip.
    pub range: f64,
}

impl TriadModel {
    /// A perfect sensor with an unlimited range.
    pub fn ideal() -> Self {
        TriadModel {
            noise_density: 0.0,
            bias_sigma: 0.0,
            bias_instability: 0.0,
            bias_corr_s: 1.0,
            random_walk: 0.0,
            scale_sigma: 0.0,
            misalign_sigma_rad: 0.0,
            lsb: 0.0,
            range: f64::INFINITY,
        }
    }

    /// A DAQ-grade MEMS accelerometer like the paper's A1, m/s²: 150 µg/√Hz,
    /// 5 mg turn-on bias, 0.1 mg bias instability (100 s), 5e-4 m/s²/√s random walk,
    /// 0.3 % scale, 0.1° misalignment, a 24-bit data-acquisition ADC over ±`range_g` g.
    pub fn mems_accelerometer(range_g: f64) -> Self {
        let g = super::sea::G_M_S2;
        TriadModel {
            noise_density: 150e-6 * g,
            bias_sigma: 5e-3 * g,
            bias_instability: 0.1e-3 * g,
            bias_corr_s: 100.0,
            random_walk: 5e-4,
            scale_sigma: 3e-3,
            misalign_sigma_rad: 0.1f64.to_radians(),
            lsb: 2.0 * range_g * g / 16_777_216.0,
            range: range_g * g,
        }
    }

    /// A MEMS rate gyro like the paper's (under the pilot's seat), rad/s:
    /// 0.01 °/s/√Hz, 0.2 °/s turn-on bias, 10 °/h bias instability (300 s),
    /// 2e-5 rad/s/√s random walk, 0.2 % scale, 0.1° misalignment, 16 bit over ±300 °/s.
    pub fn mems_gyro() -> Self {
        let range = 300f64.to_radians();
        TriadModel {
            noise_density: 0.01f64.to_radians(),
            bias_sigma: 0.2f64.to_radians(),
            bias_instability: (10.0f64 / 3600.0).to_radians(),
            bias_corr_s: 300.0,
            random_walk: 2e-5,
            scale_sigma: 2e-3,
            misalign_sigma_rad: 0.1f64.to_radians(),
            lsb: 2.0 * range / 65536.0,
            range,
        }
    }
}

/// One sensor instance: a model with its constant errors drawn.
#[derive(Debug, Clone, PartialEq)]
pub struct Triad {
    /// The error model.
    pub model: TriadModel,
    /// Turn-on bias per axis, unit.
    pub bias: [f64; 3],
    /// `(I + misalignment) diag(1 + scale)`: true axes → sensed axes.
    pub gain: [[f64; 3]; 3],
}

/// Readings of a triad.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Measured {
    /// Readings per sample, sensor axes, unit.
    pub values: Vec<[f64; 3]>,
    /// (sample, axis) of every reading that clipped at the range.
    pub saturated: Vec<(usize, usize)>,
    /// The slowly varying bias (instability + random walk) per sample, unit.
    pub drift: Vec<[f64; 3]>,
}

impl Triad {
    /// Draws the turn-on bias, scale factor and misalignment of one sensor.
    pub fn new(model: TriadModel, rng: &mut SynthRng) -> Self {
        let mut n = || -> f64 { StandardNormal.sample(rng) };
        let bias = [0; 3].map(|_| model.bias_sigma * n());
        let scale = [0; 3].map(|_| model.scale_sigma * n());
        // small-angle misalignment: a skew matrix of three independent angles
        let [ax, ay, az] = [0; 3].map(|_| model.misalign_sigma_rad * n());
        let m = [[1.0, -az, ay], [az, 1.0, -ax], [-ay, ax, 1.0]];
        let gain = [0, 1, 2].map(|i| [0, 1, 2].map(|j| m[i][j] * (1.0 + scale[j])));
        Triad { model, bias, gain }
    }

    /// Readings of the true signal `truth` sampled at `fs_hz` (Hz).
    ///
    /// Per axis: `y = [G x]_i + b0 + b_gm + b_rw + w`, then clipped to ±range and
    /// rounded to the LSB. Discrete processes with `dt = 1/fs`: white noise
    /// `w ~ N(0, N² fs/2)`; Gauss–Markov `b_gm ← e^{-dt/τ} b_gm + σ √(1 - e^{-2dt/τ}) ν`
    /// started stationary; random walk `b_rw ← b_rw + K √dt ν` started at 0
    /// (IEEE Std 952-1997 Annex C; Groves 2013, Principles of GNSS, Inertial, and
    /// Multisensor Integrated Navigation Systems, §4.4).
    pub fn measure(&self, truth: &[[f64; 3]], fs_hz: f64, rng: &mut SynthRng) -> Measured {
        let m = self.model;
        let dt = 1.0 / fs_hz;
        let sigma_w = m.noise_density * (0.5 * fs_hz).sqrt();
        let phi = (-dt / m.bias_corr_s).exp();
        let sigma_gm = m.bias_instability * (1.0 - phi * phi).sqrt();
        let sigma_rw = m.random_walk * dt.sqrt();
        let mut gm = [0; 3].map(|_| m.bias_instability * normal(rng));
        let mut rw = [0.0; 3];
        let mut out = Measured {
            values: Vec::with_capacity(truth.len()),
            saturated: Vec::new(),
            drift: Vec::with_capacity(truth.len()),
        };
        for (k, x) in truth.iter().enumerate() {
            let gx = mat_vec(&self.gain, *x);
            let mut y = [0.0; 3];
            for i in 0..3 {
                let v = gx[i] + self.bias[i] + gm[i] + rw[i] + sigma_w * normal(rng);
                let clipped = v.clamp(-m.range, m.range);
                if clipped != v {
                    out.saturated.push((k, i));
                }
                y[i] = if m.lsb > 0.0 {
                    ((clipped / m.lsb).round() * m.lsb).clamp(-m.range, m.range)
                } else {
                    clipped
                };
            }
            out.drift.push([0, 1, 2].map(|i| gm[i] + rw[i]));
            out.values.push(y);
            for i in 0..3 {
                gm[i] = phi * gm[i] + sigma_gm * normal(rng);
                rw[i] += sigma_rw * normal(rng);
            }
        }
        out
    }
}

/// Error model of a GNSS receiver.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GnssModel {
    /// Fix rate, Hz (5–10 Hz on a trial).
    pub rate_hz: f64,
    /// White horizontal position noise per axis, m.
    pub pos_white_m: f64,
    /// Slow horizontal error (multipath, atmosphere) as Gauss–Markov: σ per axis, m.
    pub pos_slow_m: f64,
    /// Correlation time of the slow error, s.
    pub pos_slow_corr_s: f64,
    /// Altitude noise, m.
    pub alt_m: f64,
    /// Velocity noise per horizontal axis, m/s: it makes the speed over ground and the
    /// course over ground noisy (σ_cog ≈ σ_v / sog).
    pub sog_m_s: f64,
}

impl Default for GnssModel {
    /// A 5 Hz single-frequency receiver: 0.5 m white + 1.5 m slow (60 s) per axis,
    /// 2 m altitude, 0.05 m/s velocity per axis (u-blox class, as on small-craft trials).
    fn default() -> Self {
        GnssModel {
            rate_hz: 5.0,
            pos_white_m: 0.5,
            pos_slow_m: 1.5,
            pos_slow_corr_s: 60.0,
            alt_m: 2.0,
            sog_m_s: 0.05,
        }
    }
}

/// One GNSS fix.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GnssFix {
    /// Time since the start of the run, s.
    pub t_s: f64,
    /// Latitude, degrees north.
    pub lat_deg: f64,
    /// Longitude, degrees east.
    pub lon_deg: f64,
    /// Altitude above the mean sea level, m.
    pub alt_m: f64,
    /// Speed over ground, m/s.
    pub sog_m_s: f64,
    /// Course over ground, degrees true (clockwise from north), 0..360.
    pub cog_deg: f64,
}

/// The GNSS fixes of a run along a straight course.
///
/// * `motion`: the boat's motion; `r_cg_antenna_m`: antenna from the CG, body FLU, m.
/// * `start`: (latitude, longitude) at t = 0, degrees; `course_deg`: true course.
/// * `antenna_height_m`: height of the antenna above the sea at rest, m.
///
/// The antenna's track is `U t` along the course plus its lever-arm motion
/// ([`Motion::point`]), mapped to latitude/longitude on a local tangent plane
/// (`Δlat = ΔN / R`, `Δlon = ΔE / (R cos lat)`; adequate over the few km of a run).
pub fn gnss_fixes(
    motion: &Motion,
    model: &GnssModel,
    r_cg_antenna_m: [f64; 3],
    start: (f64, f64),
    course_deg: f64,
    antenna_height_m: f64,
    rng: &mut SynthRng,
) -> Vec<GnssFix> {
    let step = (motion.fs_hz / model.rate_hz).round().max(1.0) as usize;
    let dt = step as f64 / motion.fs_hz;
    let (s, c) = course_deg.to_radians().sin_cos();
    // forward and port unit vectors in (east, north)
    let (fwd, port) = ((s, c), (-c, s));
    let phi = (-dt / model.pos_slow_corr_s).exp();
    let mut slow = [
        model.pos_slow_m * normal(rng),
        model.pos_slow_m * normal(rng),
    ];
    let lat0 = start.0.to_radians();
    let mut fixes = Vec::with_capacity(motion.len() / step + 1);
    for k in (0..motion.len()).step_by(step) {
        let t_s = k as f64 / motion.fs_hz;
        let p = motion.point(k, r_cg_antenna_m);
        let x = motion.speed_m_s * t_s + p.pos_m[0];
        let e = x * fwd.0 + p.pos_m[1] * port.0 + slow[0] + model.pos_white_m * normal(rng);
        let nn = x * fwd.1 + p.pos_m[1] * port.1 + slow[1] + model.pos_white_m * normal(rng);
        let vx = motion.speed_m_s + p.vel_m_s[0];
        let ve = vx * fwd.0 + p.vel_m_s[1] * port.0 + model.sog_m_s * normal(rng);
        let vn = vx * fwd.1 + p.vel_m_s[1] * port.1 + model.sog_m_s * normal(rng);
        let sog_m_s = (ve * ve + vn * vn).sqrt();
        let cog_deg = ve.atan2(vn).to_degrees().rem_euclid(360.0);
        fixes.push(GnssFix {
            t_s,
            lat_deg: start.0 + (nn / EARTH_RADIUS_M).to_degrees(),
            lon_deg: start.1 + (e / (EARTH_RADIUS_M * lat0.cos())).to_degrees(),
            alt_m: antenna_height_m + p.pos_m[2] + model.alt_m * normal(rng),
            sog_m_s,
            cog_deg,
        });
        let q = model.pos_slow_m * (1.0 - phi * phi).sqrt();
        slow = [
            phi * slow[0] + q * normal(rng),
            phi * slow[1] + q * normal(rng),
        ];
    }
    fixes
}

/// Speed in knots from m/s.
pub fn m_s_to_kn(v_m_s: f64) -> f64 {
    v_m_s / KNOT_M_S
}

fn normal(rng: &mut SynthRng) -> f64 {
    StandardNormal.sample(rng)
}
