//! Sensor error models: what an accelerometer, a gyro and a GNSS receiver make of the
//! true motion. White noise, turn-on bias, bias instability, bias random walk, scale
//! factor, misalignment, saturation and quantisation for the inertial triads (IEEE Std
//! 952-1997 and 1293-1998 error terms) in two grades ([`ImuGrade`]: today's DAQ-grade
//! MEMS and an MRU-class unit), and the GNSS receiver in three kinds ([`GnssKind`]: RTK
//! fixed, standalone, none) with position, height and velocity errors as white noise plus
//! first-order Gauss–Markov processes, seen at the antenna through its lever arm.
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
use super::kinematics::{Motion, matrix};

/// Mean Earth radius used for the flat-Earth track, m (IUGG).
const EARTH_RADIUS_M: f64 = 6_371_008.8;

/// Geoid separation (height of the geoid above the WGS 84 ellipsoid, GGA field 11) at
/// the campaign's waters, m: about −32 m in the Strait of
/// Hormuz (EGM96), constant over a run's few km. Ellipsoidal height = MSL height + this.
pub const GEOID_SEPARATION_M: f64 = -32.0;

/// Grade of the inertial sensors of a synthetic run (`seakeep synth --imu`).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Hash)]
pub enum ImuGrade {
    /// Today's DAQ-grade MEMS accelerometer and rate gyro (the paper's).
    #[default]
    Mems,
    /// A motion reference unit (Kongsberg MRU 5 class).
    Mru,
}

impl ImuGrade {
    /// `mems` or `mru`.
    pub fn as_str(self) -> &'static str {
        match self {
            ImuGrade::Mems => "mems",
            ImuGrade::Mru => "mru",
        }
    }

    /// The accelerometer's model (range ±`range_g` g) and the gyro's.
    pub fn models(self, range_g: f64) -> (TriadModel, TriadModel) {
        match self {
            ImuGrade::Mems => (
                TriadModel::mems_accelerometer(range_g),
                TriadModel::mems_gyro(),
            ),
            ImuGrade::Mru => (
                TriadModel::mru_accelerometer(range_g),
                TriadModel::mru_gyro(),
            ),
        }
    }
}

impl std::str::FromStr for ImuGrade {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "mems" => Ok(ImuGrade::Mems),
            "mru" => Ok(ImuGrade::Mru),
            _ => Err(format!("unknown IMU grade `{s}`: give mems or mru")),
        }
    }
}

/// Kind of GNSS receiver of a synthetic run (`seakeep synth --gnss`).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Hash)]
pub enum GnssKind {
    /// RTK fixed (GGA quality 4): centimetre position and height.
    Rtk,
    /// A standalone single-frequency receiver (GGA quality 1), the paper's "GPS".
    #[default]
    Standalone,
    /// No GNSS at all: no GNSS file, topic or source.
    None,
}

impl GnssKind {
    /// `rtk`, `standalone` or `none`.
    pub fn as_str(self) -> &'static str {
        match self {
            GnssKind::Rtk => "rtk",
            GnssKind::Standalone => "standalone",
            GnssKind::None => "none",
        }
    }

    /// The receiver's error model at `rate_hz`, or `None` without GNSS.
    pub fn model(self, rate_hz: f64) -> Option<GnssModel> {
        match self {
            GnssKind::Rtk => Some(GnssModel::rtk(rate_hz)),
            GnssKind::Standalone => Some(GnssModel {
                rate_hz,
                ..GnssModel::default()
            }),
            GnssKind::None => None,
        }
    }
}

impl std::str::FromStr for GnssKind {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "rtk" => Ok(GnssKind::Rtk),
            "standalone" => Ok(GnssKind::Standalone),
            "none" => Ok(GnssKind::None),
            _ => Err(format!(
                "unknown GNSS kind `{s}`: give rtk, standalone or none"
            )),
        }
    }
}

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
        let g = crate::ingest::units::STANDARD_GRAVITY_MPS2;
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

    /// An MRU-class accelerometer (a Kongsberg MRU 5-like motion reference unit), m/s²:
    /// 20 µg/√Hz, 0.1 mg residual turn-on bias after the unit's calibration, 0.01 mg
    /// bias instability (300 s), 2e-5 m/s²/√s random walk, 0.02 % scale, 0.01°
    /// misalignment, 24 bit over ±`range_g` g. The figures are chosen so that the tilt a
    /// bias alone makes (b/g ≈ 0.006°) stays inside the MRU 5 data sheet's 0.01–0.02°
    /// roll/pitch accuracy; the data sheet does not list the sensor-level terms, so these
    /// are assumptions of that class (see PHYSICS.md).
    pub fn mru_accelerometer(range_g: f64) -> Self {
        let g = crate::ingest::units::STANDARD_GRAVITY_MPS2;
        TriadModel {
            noise_density: 20e-6 * g,
            bias_sigma: 0.1e-3 * g,
            bias_instability: 0.01e-3 * g,
            bias_corr_s: 300.0,
            random_walk: 2e-5,
            scale_sigma: 2e-4,
            misalign_sigma_rad: 0.01f64.to_radians(),
            lsb: 2.0 * range_g * g / 16_777_216.0,
            range: range_g * g,
        }
    }

    /// An MRU-class rate gyro, rad/s: 0.002 °/s/√Hz, 0.001 °/s (3.6 °/h) residual
    /// turn-on bias, 0.1 °/h bias instability (300 s), 1e-7 rad/s/√s random walk, 0.02 %
    /// scale, 0.01° misalignment, 24 bit over ±150 °/s (the MRU 5 data sheet's
    /// angular-rate range is of this order; the error terms are assumptions of the
    /// class, PHYSICS.md).
    pub fn mru_gyro() -> Self {
        let range = 150f64.to_radians();
        TriadModel {
            noise_density: 0.002f64.to_radians(),
            bias_sigma: 0.001f64.to_radians(),
            bias_instability: (0.1f64 / 3600.0).to_radians(),
            bias_corr_s: 300.0,
            random_walk: 1e-7,
            scale_sigma: 2e-4,
            misalign_sigma_rad: 0.01f64.to_radians(),
            lsb: 2.0 * range / 16_777_216.0,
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
    /// Scale-factor error per axis (dimensionless), as drawn.
    pub scale: [f64; 3],
    /// Small misalignment angles about x, y, z, rad, as drawn.
    pub misalign_rad: [f64; 3],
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
        Triad {
            model,
            bias,
            scale,
            misalign_rad: [ax, ay, az],
            gain,
        }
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
        let gain = matrix(&self.gain);
        for (k, x) in truth.iter().enumerate() {
            let gx = gain * nalgebra::Vector3::from(*x);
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

/// Error model of a GNSS receiver. Every error is white noise plus, where named, a
/// first-order Gauss–Markov process `e ← e^{-dt/τ} e + σ √(1 - e^{-2dt/τ}) ν`, started
/// stationary, so its standard deviation is σ at every fix and its correlation
/// `e^{-|Δt|/τ}` (Groves 2013, §9.4 and §14.2.7 on correlated GNSS errors).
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
    /// White height noise, m.
    pub alt_white_m: f64,
    /// Slow height error (Gauss–Markov): σ, m.
    pub alt_slow_m: f64,
    /// Its correlation time, s.
    pub alt_slow_corr_s: f64,
    /// Velocity noise per horizontal axis, m/s (white): it makes the speed over ground
    /// and the course over ground noisy (σ_cog ≈ σ_v / sog).
    pub sog_m_s: f64,
    /// White vertical (Doppler) velocity noise, m/s.
    pub vel_u_white_m_s: f64,
    /// Correlated vertical velocity error (Gauss–Markov): σ, m/s.
    pub vel_u_slow_m_s: f64,
    /// Its correlation time, s.
    pub vel_u_slow_corr_s: f64,
    /// GGA fix quality the receiver reports (1 GNSS, 4 RTK fixed).
    pub fix_quality: u8,
}

impl Default for GnssModel {
    /// A 5 Hz standalone single-frequency receiver (u-blox M8 class, as on small-craft
    /// trials; its data sheet: 2.5 m CEP horizontal, 0.05 m/s velocity): 0.5 m white +
    /// 1.5 m slow (60 s) per horizontal axis; height 0.3 m white + 3 m slow with a 300 s
    /// correlation (vertical errors are 1.5–2× the horizontal ones, and wander over
    /// minutes with the satellite geometry and the ionosphere); 0.05 m/s horizontal
    /// velocity noise; vertical Doppler velocity 0.03 m/s white + 0.05 m/s correlated
    /// over 5 s; GGA quality 1.
    fn default() -> Self {
        GnssModel {
            rate_hz: 5.0,
            pos_white_m: 0.5,
            pos_slow_m: 1.5,
            pos_slow_corr_s: 60.0,
            alt_white_m: 0.3,
            alt_slow_m: 3.0,
            alt_slow_corr_s: 300.0,
            sog_m_s: 0.05,
            vel_u_white_m_s: 0.03,
            vel_u_slow_m_s: 0.05,
            vel_u_slow_corr_s: 5.0,
            fix_quality: 1,
        }
    }
}

impl GnssModel {
    /// An RTK-fixed receiver at `rate_hz` (u-blox ZED-F9P class; its data sheet: RTK
    /// 0.01 m + 1 ppm CEP horizontal, velocity 0.05 m/s): for a base within ~10 km,
    /// 0.005 m white + 0.01 m slow (60 s) per horizontal axis; height 1.5× that:
    /// 0.005 m white + 0.015 m slow with a 100 s correlation (σ ≈ 1.6 cm in all, the
    /// multipath and residual troposphere of a fixed solution); 0.03 m/s horizontal
    /// velocity noise; vertical velocity 0.03 m/s white + 0.03 m/s over 5 s; GGA
    /// quality 4.
    pub fn rtk(rate_hz: f64) -> Self {
        GnssModel {
            rate_hz,
            pos_white_m: 0.005,
            pos_slow_m: 0.01,
            pos_slow_corr_s: 60.0,
            alt_white_m: 0.005,
            alt_slow_m: 0.015,
            alt_slow_corr_s: 100.0,
            sog_m_s: 0.03,
            vel_u_white_m_s: 0.03,
            vel_u_slow_m_s: 0.03,
            vel_u_slow_corr_s: 5.0,
            fix_quality: 4,
        }
    }

    /// Standard deviation of the height error at any fix, m: `√(white² + slow²)`.
    pub fn alt_sigma_m(&self) -> f64 {
        self.alt_white_m.hypot(self.alt_slow_m)
    }

    /// Standard deviation of the horizontal position error per axis, m.
    pub fn pos_sigma_m(&self) -> f64 {
        self.pos_white_m.hypot(self.pos_slow_m)
    }

    /// Standard deviation of the vertical velocity error, m/s.
    pub fn vel_u_sigma_m_s(&self) -> f64 {
        self.vel_u_white_m_s.hypot(self.vel_u_slow_m_s)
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
    /// Antenna height above the mean sea level, m (the ellipsoidal height is this plus
    /// [`GEOID_SEPARATION_M`]).
    pub alt_m: f64,
    /// Speed over ground, m/s.
    pub sog_m_s: f64,
    /// Course over ground, degrees true (clockwise from north), 0..360.
    pub cog_deg: f64,
    /// Velocity of the antenna, world east, north, up, m/s (the horizontal part is the one
    /// `sog` and `cog` come from).
    pub vel_enu_m_s: [f64; 3],
    /// GGA fix quality (1 GNSS, 4 RTK fixed).
    pub fix_quality: u8,
    /// The height error drawn for this fix, m (truth bookkeeping; not written to logs).
    pub alt_err_m: f64,
    /// The vertical velocity error drawn for this fix, m/s (truth bookkeeping).
    pub vel_u_err_m_s: f64,
}

/// The GNSS fixes of a run along a straight course.
///
/// * `motion`: the boat's motion; `r_cg_antenna_m`: antenna from the CG, body FLU, m.
/// * `start`: (latitude, longitude) at t = 0, degrees; `course_deg`: true course.
/// * `antenna_height_m`: height of the antenna above the sea at rest, m.
/// * `rng`: the horizontal errors' stream (and the white height noise); `rng_v`: the
///   correlated height and the vertical velocity errors' (a separate stream, so that the
///   horizontal fixes of a seed do not change with the vertical model).
///
/// The antenna's track is `U t` along the course plus its lever-arm motion
/// ([`Motion::point`]: the CG's translation plus the rotation acting on the lever arm, so
/// the antenna's height and vertical velocity include what roll and pitch make of a
/// mast-top antenna), mapped to latitude/longitude on a local tangent plane
/// (`Δlat = ΔN / R`, `Δlon = ΔE / (R cos lat)`; adequate over the few km of a run).
#[allow(clippy::too_many_arguments)]
pub fn gnss_fixes(
    motion: &Motion,
    model: &GnssModel,
    r_cg_antenna_m: [f64; 3],
    start: (f64, f64),
    course_deg: f64,
    antenna_height_m: f64,
    rng: &mut SynthRng,
    rng_v: &mut SynthRng,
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
    let mut alt_gm = GaussMarkov::new(model.alt_slow_m, model.alt_slow_corr_s, dt, rng_v);
    let mut vel_gm = GaussMarkov::new(model.vel_u_slow_m_s, model.vel_u_slow_corr_s, dt, rng_v);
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
        let alt_err_m = model.alt_white_m * normal(rng) + alt_gm.value;
        let vel_u_err_m_s = model.vel_u_white_m_s * normal(rng_v) + vel_gm.value;
        fixes.push(GnssFix {
            t_s,
            lat_deg: start.0 + (nn / EARTH_RADIUS_M).to_degrees(),
            lon_deg: start.1 + (e / (EARTH_RADIUS_M * lat0.cos())).to_degrees(),
            alt_m: antenna_height_m + p.pos_m[2] + alt_err_m,
            sog_m_s,
            cog_deg,
            vel_enu_m_s: [ve, vn, p.vel_m_s[2] + vel_u_err_m_s],
            fix_quality: model.fix_quality,
            alt_err_m,
            vel_u_err_m_s,
        });
        let q = model.pos_slow_m * (1.0 - phi * phi).sqrt();
        slow = [
            phi * slow[0] + q * normal(rng),
            phi * slow[1] + q * normal(rng),
        ];
        alt_gm.step(rng_v);
        vel_gm.step(rng_v);
    }
    fixes
}

/// A first-order Gauss–Markov process sampled every `dt`: stationary σ, correlation
/// time τ, started from its stationary distribution.
#[derive(Debug, Clone, Copy)]
struct GaussMarkov {
    value: f64,
    phi: f64,
    q: f64,
}

impl GaussMarkov {
    fn new(sigma: f64, corr_s: f64, dt: f64, rng: &mut SynthRng) -> Self {
        let phi = (-dt / corr_s).exp();
        GaussMarkov {
            value: sigma * normal(rng),
            phi,
            q: sigma * (1.0 - phi * phi).sqrt(),
        }
    }

    fn step(&mut self, rng: &mut SynthRng) {
        self.value = self.phi * self.value + self.q * normal(rng);
    }
}

/// Speed in knots from m/s.
pub fn m_s_to_kn(v_m_s: f64) -> f64 {
    v_m_s / KNOT_M_S
}

fn normal(rng: &mut SynthRng) -> f64 {
    StandardNormal.sample(rng)
}
