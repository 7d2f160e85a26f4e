//! The aided INS as the motion layer uses it: the filter of [`super::ins`] run on a
//! trial's IMU in the toolkit's frames (ENU world, FLU body), in VRU mode without GNSS,
//! aided by GNSS height and velocity (with the antenna's lever arm) when the trial has
//! them, smoothed by the RTS pass. This module owns the aiding rules and the options;
//! the filter's maths is `ins`'s, the choice of heave from its height is `reconstruct`'s.

use serde::{Deserialize, Serialize};

use super::validity::{FaultKind, InputFault, LOCAL_RANGE_S};
use super::{Attitude, AttitudeMethod, ins};
use crate::ingest::units::STANDARD_GRAVITY_MPS2;

/// GNSS aiding of the INS, on the IMU's time base (the ingest layer interpolates the
/// receiver's fixes onto it; one measurement is used per receiver period).
#[derive(Debug, Clone, Copy)]
pub struct GnssAiding<'a> {
    /// Antenna height, m, up (NaN where there is no fix).
    pub alt_m: Option<&'a [f64]>,
    /// Its 1σ accuracy, m, when the receiver reports it.
    pub alt_std_m: Option<&'a [f64]>,
    /// Antenna velocity east, north, up, m/s.
    pub vel_enu_mps: Option<[&'a [f64]; 3]>,
    /// Its 1σ accuracy per component, m/s, when the receiver reports it.
    pub vel_std_mps: Option<&'a [f64]>,
    /// Speed over ground (m/s) and course over ground (rad, clockwise from true north),
    /// used when there is no velocity triple (an NMEA log's RMC/VTG): the horizontal
    /// velocity `(sog sin cog, sog cos cog)` aids the INS, the vertical stays unaided.
    pub course_over_ground: Option<[&'a [f64]; 2]>,
    /// Fix quality (`gps_fix`: 1 GNSS, 2 differential, 4 RTK fixed, 5 RTK float): sets
    /// the height accuracy when the receiver reports none ([`default_alt_std_m`]).
    pub fix: Option<&'a [f64]>,
    /// Antenna position from the reference point, body FLU, m.
    pub antenna_m: [f64; 3],
    /// The receiver's rate, Hz.
    pub rate_hz: f64,
}

/// The suffix of an aiding label (`gnss height (attitude only)`) when the INS gave the
/// attitude but not the heave (no height of RTK class aided it): the heave is the band's.
pub(super) const ATTITUDE_ONLY: &str = "(attitude only)";

/// Height accuracy assumed when the receiver reports neither an accuracy nor a fix
/// quality, m (a standalone receiver's vertical error, the conservative case).
pub const DEFAULT_GNSS_ALT_STD_M: f64 = 3.0;

/// Height accuracy (1σ, m) of a fix quality when the receiver reports no accuracy:
/// RTK fixed 2 cm, RTK float 0.3 m, differential 1 m, else
/// [`DEFAULT_GNSS_ALT_STD_M`] (vertical figures of a u-blox ZED-F9P / M8 class data
/// sheet, about 1.5 times the horizontal ones).
pub fn default_alt_std_m(fix: Option<f64>) -> f64 {
    match fix.map(|f| f.round() as i64) {
        Some(4) => 0.02,
        Some(5) => 0.3,
        Some(2) => 1.0,
        _ => DEFAULT_GNSS_ALT_STD_M,
    }
}
/// Velocity accuracy assumed when the receiver reports none, m/s: 0.05, a Doppler
/// velocity's figure on a u-blox M8 / ZED-F9P data sheet. (With 0.1 the normalised
/// innovations of the built-in RTK runs averaged 0.13-0.17 against 1 expected: the
/// filter was told the velocity was worse than it is.)
pub const DEFAULT_GNSS_VEL_STD_MPS: f64 = 0.05;
/// With a GNSS velocity, heights less accurate than this (1σ, m) are not used: a
/// standalone receiver's height error is correlated over minutes, and the filter's
/// white-noise model of it would pass its wander into the heave.
pub const MAX_ALT_STD_WITH_VELOCITY_M: f64 = 0.5;
/// Above this speed over ground the initial heading is taken from the course, m/s.
pub const MIN_SPEED_FOR_COURSE_MPS: f64 = 1.0;
/// Heave is the INS height about its slow mean: everything below this is tide, squat and
/// GNSS datum drift (conventions, section Heave), Hz: a 500 s period, so that a record of
/// up to 500 s keeps all but its mean. The waves' own periods are not the limit: a boat
/// running before a sea near the waves' speed meets them at periods of minutes (the
/// built-in campaign's hsb-39, following sea at 25 kn, has 10 % of its heave energy
/// below 0.01 Hz, and a 100-s cut left 8.3 cm of its heave out); an RTK height observes
/// them, and tide (centimetres in ten minutes) and an RTK datum's drift are slower.
pub const INS_HEAVE_LOW_HZ: f64 = 0.002;

impl AttitudeMethod {
    /// The INS's options with the trial's `[sensors]` data-sheet terms in place of the
    /// defaults (other methods unchanged).
    pub fn with_sensors(self, sensors: Option<&crate::ingest::trial::Sensors>) -> Self {
        let (AttitudeMethod::Ins(mut o), Some(s)) = (self, sensors) else {
            return self;
        };
        let set = |slot: &mut f64, v: Option<f64>| {
            if let Some(v) = v {
                *slot = v;
            }
        };
        set(&mut o.accel.white_noise_density, s.accel_noise_density);
        set(&mut o.accel.bias_stability, s.accel_bias_instability);
        set(&mut o.accel.bias_corr_time, s.accel_bias_corr_s);
        set(&mut o.gyro.white_noise_density, s.gyro_noise_density);
        set(&mut o.gyro.bias_stability, s.gyro_bias_instability);
        set(&mut o.gyro.bias_corr_time, s.gyro_bias_corr_s);
        set(&mut o.gyro_bias_std_radps, s.gyro_turn_on_bias);
        set(&mut o.accel_bias_std_mps2, s.accel_turn_on_bias);
        set(&mut o.accel.bias_random_walk, s.accel_bias_random_walk);
        set(&mut o.gyro.bias_random_walk, s.gyro_bias_random_walk);
        set(&mut o.accel_misalignment_rad, s.accel_misalignment);
        AttitudeMethod::Ins(o)
    }
}

/// Options of the aided-INS attitude ([`AttitudeMethod::Ins`]): the sensors' data-sheet
/// noise terms and the initial uncertainty.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct InsOptions {
    /// Accelerometer white-noise density (m/s²/√Hz), bias stability (m/s²) and its
    /// correlation time (s).
    pub accel: ins::SensorNoise,
    /// Gyro white-noise density (rad/s/√Hz), bias stability (rad/s) and its correlation
    /// time (s).
    pub gyro: ins::SensorNoise,
    /// Initial roll/pitch uncertainty (1σ), rad: the first sample's tilt is taken from
    /// the accelerometer, which a moving boat's accelerations disturb.
    pub attitude_std_rad: f64,
    /// Initial gyro-bias uncertainty (1σ), rad/s: the turn-on bias of the data sheet.
    pub gyro_bias_std_radps: f64,
    /// Initial accelerometer-bias uncertainty (1σ), m/s²: the turn-on bias of the data
    /// sheet (estimated only with GNSS aiding).
    #[serde(default = "default_accel_bias_std")]
    pub accel_bias_std_mps2: f64,
    /// How the samples drive the strapdown step.
    #[serde(default)]
    pub strapdown: Strapdown,
    /// How the bias errors evolve: a turn-on constant that drifts by default (see
    /// [`ins_params`]), or smsfusion's Gauss–Markov.
    #[serde(default = "default_bias_model")]
    pub bias_model: ins::BiasModel,
    /// How often the error covariance is carried forward: between updates by default
    /// (the same filter to third order in the aiding interval, 2.4× faster on the
    /// 10 Hz-aided bench, `benches/ins_vs_smsfusion.py`), or smsfusion's every sample.
    #[serde(default = "default_covariance_step")]
    pub covariance_step: ins::CovarianceStep,
    /// The accelerometer triad's axis misalignment (1σ of each small angle), rad: a tilt
    /// of the sensing axes against the hull that no aiding without an outside attitude
    /// reference observes, and the filter does not model. The level's 1σ in the summary
    /// is root-sum-squared with it (see [`InsEstimates::roll_std_rad`]).
    #[serde(default = "default_accel_misalignment")]
    pub accel_misalignment_rad: f64,
}

/// The MEMS default of [`InsOptions::accel_misalignment_rad`]: 0.1°, a consumer MEMS data
/// sheet's cross-axis alignment (the built-in campaign's MEMS model).
fn default_accel_misalignment() -> f64 {
    0.1f64.to_radians()
}

fn default_bias_model() -> ins::BiasModel {
    ins::BiasModel::RandomWalk
}

fn default_covariance_step() -> ins::CovarianceStep {
    ins::CovarianceStep::BetweenUpdates
}

impl Default for InsOptions {
    /// A MEMS IMU of the paper's class (the built-in campaign's model, whose figures are
    /// those of a consumer MEMS data sheet): accelerometer 150 µg/√Hz, 0.1 mg bias
    /// stability over 100 s, 5e-4 m/s²/√s bias random walk; gyro 0.01 °/s/√Hz, 10 °/h
    /// bias stability over 300 s, 2e-5 rad/s/√s bias random walk, 0.2 °/s turn-on bias;
    /// accelerometer turn-on bias 5 mg; tilt known to 0.1 rad at the
    /// start.
    fn default() -> Self {
        InsOptions {
            accel: ins::SensorNoise {
                white_noise_density: 150e-6 * STANDARD_GRAVITY_MPS2,
                bias_stability: 0.1e-3 * STANDARD_GRAVITY_MPS2,
                bias_corr_time: 100.0,
                bias_random_walk: 5e-4,
            },
            gyro: ins::SensorNoise {
                white_noise_density: 0.01f64.to_radians(),
                bias_stability: (10.0f64 / 3600.0).to_radians(),
                bias_corr_time: 300.0,
                bias_random_walk: 2e-5,
            },
            attitude_std_rad: 0.1,
            gyro_bias_std_radps: 0.2f64.to_radians(),
            accel_bias_std_mps2: default_accel_bias_std(),
            strapdown: Strapdown::Trapezoid,
            bias_model: default_bias_model(),
            covariance_step: default_covariance_step(),
            accel_misalignment_rad: default_accel_misalignment(),
        }
    }
}

/// The MEMS default of [`InsOptions::accel_bias_std_mps2`]: 5 mg, a consumer MEMS data
/// sheet's turn-on bias.
fn default_accel_bias_std() -> f64 {
    5e-3 * STANDARD_GRAVITY_MPS2
}

/// How the IMU samples drive the filter's strapdown step from sample `k` to `k + 1`.
///
/// The filter (smsfusion's model, [`ins`]) integrates velocity by the rectangle rule,
/// `v ← v + (R f + g) dt` with the interval's first specific force. On a boat that pitches
/// while it heaves, the rectangle rule's error, `dt/2` times the force's rate of change,
/// rises and falls with the heave acceleration, as an error of pitch would, and the
/// smoother, which sees the accelerometer bias and the tilt only together on a straight
/// run, trades one for the other: a constant pitch offset proportional to `dt`
/// (measured on a synthetic sea-state-4 run with an MRU-class IMU and RTK height and
/// velocity, all sensors at the reference point: 0.71°, 0.36° and 0.19° at 100, 200 and
/// 400 Hz, with an equal forward-bias estimate over g; smsfusion 1.9.1 itself gives
/// 0.363° on the 200-Hz run). Fed the interval's mean force `(f_k + f_{k+1})/2` the
/// step is the trapezoid rule, and the offset falls to 0.04° (0.065° at 100 Hz). The
/// attitude step likewise: the rectangle rule's `q += dt ½ q ⊗ w_k` integrates the rate
/// half a sample late, so the estimate lags the motion by `dt/2`, an error of
/// `ω A dt / 2` on a roll of amplitude `A` at `ω` (0.04° for 5° at 0.5 Hz and 200 Hz:
/// the built-in campaign's beam-sea runs with an MRU-class IMU were 0.037-0.045° off in
/// roll; with the interval's mean rate `(w_k + w_{k+1})/2`, 0.003-0.030°). The filter
/// itself is unchanged, so its golden vectors against smsfusion still hold.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Strapdown {
    /// The interval's mean specific force and rate (the trapezoid rule for velocity and
    /// attitude).
    #[default]
    Trapezoid,
    /// Each sample as it is (smsfusion's rectangle rule).
    Rectangle,
}

/// A clipped sample's unknown excess beyond the clip, 1σ, as a multiple of how far the
/// clip lies from the channel's mean within [`LOCAL_RANGE_S`]: 1, a pulse that goes on
/// beyond the clip as far again as it rose to it.
pub const CLIP_EXCESS_STD: f64 = 1.0;
/// A missing, interpolated sample's unknown error, 1σ, as a fraction of the channel's
/// range within [`LOCAL_RANGE_S`]: 0.5, the interpolation anywhere in that range.
pub const MISSING_STD_OF_RANGE: f64 = 0.5;

/// An IMU step the filter is told to doubt ([`ins::AidedIns::doubt_next_sample`]): the
/// variances of its specific force's and rate's unknown errors, body axes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct Doubt {
    /// The step (sample) it applies to.
    pub step: usize,
    /// Accelerometer error variance, (m/s²)².
    pub accel_var: ins::Vec3,
    /// Gyro error variance, (rad/s)².
    pub gyro_var: ins::Vec3,
    /// The largest error variance of one gyro reading of the step, (rad/s)²: `σ²` of
    /// the fault, without the pulse model's `len` (for the antenna's `ω × l`).
    pub gyro_reading_var: f64,
}

/// The doubtful steps of `faults` on the six (gap-filled) IMU series `x` (`accel_x..z`
/// m/s², `gyro_x..z` rad/s), sorted by step. A fault's error is one pulse over its run,
/// not white noise: its per-sample variance is `σ² · len`, so that the `len` steps'
/// sum reaches the run's full `(σ len dt)²` of a constant error. A spike's σ is its
/// excursion from its neighbours' mean. A fault at sample `k` also spoils step `k - 1`,
/// whose trapezoid ([`Strapdown::Trapezoid`]) averages it in.
pub(super) fn doubts(faults: &[InputFault], x: [&[f64]; 6], fs: f64) -> Vec<Doubt> {
    let mut by_step = std::collections::BTreeMap::<usize, (ins::Vec3, ins::Vec3, f64)>::new();
    let w = (LOCAL_RANGE_S * fs) as usize;
    for f in faults.iter().filter(|f| f.channel < 6 && f.len > 0) {
        let s = x[f.channel];
        if f.start >= s.len() {
            continue;
        }
        let around = &s[f.start.saturating_sub(w)..(f.start + f.len + w).min(s.len())];
        let std = match f.kind {
            FaultKind::Clipped => {
                let mean = around.iter().sum::<f64>() / around.len() as f64;
                CLIP_EXCESS_STD * (s[f.start] - mean).abs()
            }
            // The sample's excursion from its neighbours' mean.
            FaultKind::Spike => {
                let (a, b) = (f.start.saturating_sub(1), (f.start + 1).min(s.len() - 1));
                (s[f.start] - 0.5 * (s[a] + s[b])).abs()
            }
            FaultKind::Missing => {
                let (mn, mx) = around
                    .iter()
                    .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
                        (a.min(*v), b.max(*v))
                    });
                MISSING_STD_OF_RANGE * (mx - mn)
            }
        };
        let var = std * std * f.len as f64;
        if !var.is_finite() {
            continue;
        }
        let end = (f.start + f.len).min(s.len());
        for k in f.start.saturating_sub(1)..end {
            let e = by_step
                .entry(k)
                .or_insert((ins::Vec3::zeros(), ins::Vec3::zeros(), 0.0));
            let slot = if f.channel < 3 { &mut e.0 } else { &mut e.1 };
            slot[f.channel % 3] = slot[f.channel % 3].max(var);
            if f.channel >= 3 {
                e.2 = e.2.max(std * std);
            }
        }
    }
    by_step
        .into_iter()
        .map(|(step, (accel_var, gyro_var, gyro_reading_var))| Doubt {
            step,
            accel_var,
            gyro_var,
            gyro_reading_var,
        })
        .collect()
}

/// Runs the filter over the samples, telling it of each doubtful step before it: `step`
/// gives the aiding of sample `k` (and may read the filter).
fn run_filter<const N: usize>(
    smoother: &mut ins::Smoother<N>,
    (f, w): ([&[f64]; 3], [&[f64]; 3]),
    how: Strapdown,
    doubts: &[Doubt],
    mut step: impl FnMut(usize, &ins::ImuSample, &ins::Smoother<N>) -> ins::Aiding,
    mut after: impl FnMut(usize, &ins::Aiding, &ins::Smoother<N>),
) {
    let mut next = doubts.iter().peekable();
    for k in 0..f[0].len() {
        let imu = strapdown_sample(f, w, k, how);
        let aid = step(k, &imu, smoother);
        while next.peek().is_some_and(|d| d.step < k) {
            next.next();
        }
        if let Some(d) = next.peek().filter(|d| d.step == k) {
            smoother.doubt_next_sample(d.accel_var, d.gyro_var);
        }
        smoother.update(&imu, &aid);
        after(k, &aid, smoother);
    }
}

/// The IMU sample that drives the strapdown step from `k` (see [`Strapdown`]); the last
/// sample, with no successor, as it is.
fn strapdown_sample(f: [&[f64]; 3], w: [&[f64]; 3], k: usize, how: Strapdown) -> ins::ImuSample {
    let at = |x: [&[f64]; 3], i: usize| ins::Vec3::new(x[0][i], x[1][i], x[2][i]);
    let next = (k + 1).min(f[0].len() - 1);
    match how {
        Strapdown::Trapezoid => ins::ImuSample {
            f: (at(f, k) + at(f, next)) * 0.5,
            w: (at(w, k) + at(w, next)) * 0.5,
        },
        Strapdown::Rectangle => ins::ImuSample {
            f: at(f, k),
            w: at(w, k),
        },
    }
}

/// The filter's parameters in the toolkit's frames (ENU world, FLU body), cold-started,
/// with the exact heading row and the options' bias model; `p0_std` = initial 1σ of position
/// (m), velocity (m/s) and accelerometer bias (m/s²), the attitude's and gyro bias's from
/// the options.
///
/// By default the biases are random constants that drift
/// ([`ins::BiasModel::RandomWalk`]), not smsfusion's Gauss–Markov: the data sheet's
/// turn-on bias does not decay, and a filter whose bias error decays to the in-run
/// stability within minutes believes it knows a horizontal bias that only its prior sets
/// on a straight run. On the built-in MEMS+RTK campaign the Gauss–Markov bias gave
/// hsb-10 a smoothed roll 1σ of 0.055° against a 0.91° error (normalised error squared,
/// median of the 40 runs: 11 in roll and pitch); the random walk gives it 0.18° against
/// 0.30° (medians 0.6 and 1.0).
fn ins_params(fs: f64, g: f64, o: &InsOptions, p0_std: [f64; 3]) -> ins::InsParams {
    let [pos, vel, b_acc] = p0_std;
    let mut params = ins::InsParams::new(fs).with_p0_std(
        pos,
        vel,
        o.attitude_std_rad,
        b_acc,
        o.gyro_bias_std_radps,
    );
    params.acc = o.accel;
    params.gyro = o.gyro;
    params.gravity = g;
    params.nav_frame = ins::NavFrame::Enu;
    params.heading_jacobian = ins::HeadingJacobian::Exact;
    params.cold_start = true;
    params.bias_model = o.bias_model;
    params.covariance_step = o.covariance_step;
    params
}

/// Roll and pitch from the aided INS in VRU mode (no GNSS: zero-position and
/// zero-velocity pseudo-measurements, as smsfusion's `VRU`), smoothed by the RTS pass.
/// The filter runs in the toolkit's frames (ENU world, FLU body), where its ZYX Euler
/// angles are the conventions' roll and pitch.
pub(super) fn ins_attitude(
    f: [&[f64]; 3],
    w: [&[f64]; 3],
    fs: f64,
    g: f64,
    o: &InsOptions,
    doubts: &[Doubt],
) -> (Attitude, InsEstimates) {
    let params = ins_params(fs, g, o, [1.0, 1.0, o.accel.bias_stability]);
    let n = f[0].len();
    let filter = ins::AidedIns12::new(&params, ins::NominalState::default())
        .expect("12 error states are built");
    let mut smoother = ins::Smoother::new(filter, n, true);
    run_filter(
        &mut smoother,
        (f, w),
        o.strapdown,
        doubts,
        |_, _, _| ins::Aiding::vru(),
        |_, _, _| {},
    );
    let smoothed = smoother.smooth();
    let (roll_rad, pitch_rad) = smoothed
        .states
        .iter()
        .map(|s| {
            let e = s.euler();
            (e[0], e[1])
        })
        .unzip();
    (
        Attitude {
            roll_rad,
            pitch_rad,
        },
        // The accelerometer bias is not estimated in VRU mode: its turn-on tilt is
        // the level's floor with the misalignment.
        InsEstimates::of(&smoothed, None)
            .with_level_floor(o.accel_misalignment_rad.hypot(o.accel_bias_std_mps2 / g)),
    )
}

/// The aided INS with GNSS height and/or velocity (15 error states: the accelerometer
/// bias too), smoothed: roll, pitch and the reference point's height (`None` when no
/// height of at most [`MAX_ALT_STD_WITH_VELOCITY_M`] aided it), with what aided it.
/// `None` when the GNSS gives no usable sample.
pub(super) fn ins_aided(
    f: [&[f64]; 3],
    w: [&[f64]; 3],
    fs: f64,
    g: f64,
    o: &InsOptions,
    gnss: &GnssAiding<'_>,
    doubts: &[Doubt],
) -> Option<Aided> {
    let n = f[0].len();
    let step = ((fs / gnss.rate_hz).round() as usize).clamp(1, n);
    let finite =
        |x: Option<&[f64]>, k: usize| x.and_then(|x| x.get(k).copied()).filter(|v| v.is_finite());
    let vel = |k: usize| antenna_velocity(gnss, k);
    // A velocity triple aids the vertical channel as well; a course over ground only the
    // horizontal ones.
    let vertical_velocity = gnss.vel_enu_mps.is_some();
    let horizontal_velocity = vertical_velocity || gnss.course_over_ground.is_some();
    let first = (0..n)
        .step_by(step)
        .find(|&k| finite(gnss.alt_m, k).is_some() || vel(k).is_some())?;
    let lever = ins::Vec3::from(gnss.antenna_m);
    // The accelerometer's turn-on bias is what the height aiding observes on the
    // vertical axis.
    let mut params = ins_params(
        fs,
        g,
        o,
        [DEFAULT_GNSS_ALT_STD_M, 0.5, o.accel_bias_std_mps2],
    );
    params.lever_arm = lever;
    let mut x0 = ins::NominalState::default();
    if let Some(h) = finite(gnss.alt_m, first) {
        x0.pos[2] = h - lever[2];
    }
    if let Some(v) = vel(first) {
        // A course over ground gives no vertical velocity: start it level.
        x0.vel = ins::Vec3::new(v[0], v[1], if v[2].is_finite() { v[2] } else { 0.0 });
        // The heading starts on the course over ground (a planing boat's drift angle is a
        // few degrees): with no heading aiding, yaw is only weakly observable, and a yaw
        // far off maps the hull's accelerations onto the wrong axes.
        if v[0].hypot(v[1]) > MIN_SPEED_FOR_COURSE_MPS {
            x0.q = ins::q_from_euler(&ins::Vec3::new(0.0, 0.0, v[1].atan2(v[0])));
        }
    }
    let filter = ins::AidedIns15::new(&params, x0).expect("15 error states are built");
    let mut smoother = ins::Smoother::new(filter, n, true);
    let (mut used_h, mut used_v, mut rtk_class_h) = (false, false, false);
    // The 1σ of each RTK-class height that aided it, for the heave's floor.
    let mut height_std = Vec::new();
    // Normalised innovations squared of the GNSS epochs' scalar updates: (sum, count).
    let mut nis = (0.0, 0usize);
    // The error variance of sample `k`'s gyro reading when the INS doubts it (the steps
    // into and out of it), else 0.
    let gyro_reading_var = |k: usize| {
        let from = doubts.partition_point(|d| d.step + 1 < k);
        doubts[from..]
            .iter()
            .take_while(|d| d.step <= k)
            .fold(0.0f64, |a, d| a.max(d.gyro_reading_var))
    };
    let epoch_aiding = |k: usize, _: &ins::ImuSample, s: &ins::Smoother<15>| {
        // Without GNSS velocity the horizontal channels get the VRU's pseudo-measurements
        // (zero position and velocity, loosely): a boat at a steady speed has no
        // horizontal acceleration to integrate, and without them the level drifts.
        let mut aid = if !horizontal_velocity {
            horizontal_vru()
        } else {
            ins::Aiding::default()
        };
        if !k.is_multiple_of(step) {
            return aid;
        }
        let std =
            finite(gnss.alt_std_m, k).unwrap_or_else(|| default_alt_std_m(finite(gnss.fix, k)));
        // A standalone receiver's height wanders by metres over minutes: modelled as
        // white it would pull the heave along; with a Doppler vertical velocity it is
        // left out (without one it is all the vertical channel has).
        let height_helps = std <= MAX_ALT_STD_WITH_VELOCITY_M || !vertical_velocity;
        if let Some(h) = finite(gnss.alt_m, k).filter(|_| height_helps) {
            let mut pos = aid.pos.unwrap_or(ins::VecAiding {
                value: ins::Vec3::repeat(f64::NAN),
                var: ins::Vec3::repeat(f64::NAN),
            });
            pos.value[2] = h;
            pos.var[2] = std * std;
            aid.pos = Some(pos);
            used_h = true;
            if std <= MAX_ALT_STD_WITH_VELOCITY_M {
                rtk_class_h = true;
                height_std.push(std);
            }
        }
        if let Some(v_ant) = vel(k) {
            // The antenna's velocity, which the filter takes as `v + R (ω × l)`
            // (`ins::Aiding::vel_lever_rate`, attitude share and all), with the rate of
            // the fix's own sample less the gyro bias. (The strapdown sample's
            // rate is the interval's mean, half a sample later: on a mast-top antenna that
            // is `l dt/2` times the angular acceleration, which rises and falls with the
            // heave in a head or bow sea, and the smoother took it for a pitch error
            // traded against the forward accelerometer bias; hsb-28, MEMS IMU with RTK:
            // 0.157° of pitch RMS error, 0.025° with the antenna at the IMU.) Where the
            // INS doubts that rate, its error variance times |l|² adds to the velocity's.
            let st = s.ins().state_prior();
            let w_k = ins::Vec3::new(w[0][k], w[1][k], w[2][k]) - st.bias_gyro;
            let std = finite(gnss.vel_std_mps, k).unwrap_or(DEFAULT_GNSS_VEL_STD_MPS);
            let var = std * std + lever.norm_squared() * gyro_reading_var(k);
            aid.vel = Some(ins::VecAiding {
                value: v_ant,
                var: ins::Vec3::repeat(var),
            });
            aid.vel_lever_rate = Some(w_k.cross(&lever));
            used_v = true;
        }
        aid
    };
    let count_nis = |k: usize, aid: &ins::Aiding, s: &ins::Smoother<15>| {
        if k.is_multiple_of(step) && (aid.pos.is_some() || aid.vel.is_some()) {
            let (sum, m) = s.ins().nis();
            nis.0 += sum;
            nis.1 += m;
        }
    };
    run_filter(
        &mut smoother,
        (f, w),
        o.strapdown,
        doubts,
        epoch_aiding,
        count_nis,
    );
    let smoothed = smoother.smooth();
    let floor = rtk_class_h.then(|| {
        crate::ingest::quality::median(height_std.iter().copied(), height_std.len()).unwrap_or(0.0)
    });
    let std = InsStd::of(&smoothed, floor);
    let mut roll = Vec::with_capacity(n);
    let mut pitch = Vec::with_capacity(n);
    let mut z = Vec::with_capacity(n);
    for s in &smoothed.states {
        let e = s.euler();
        roll.push(e[0]);
        pitch.push(e[1]);
        z.push(s.pos[2]);
    }
    let velocity = if vertical_velocity {
        "velocity"
    } else {
        "course"
    };
    let what = match (used_h, used_v) {
        (true, true) => format!("gnss height+{velocity}"),
        (true, false) => "gnss height".to_string(),
        (false, true) => format!("gnss {velocity}"),
        (false, false) => return None,
    };
    Some(Aided {
        attitude: Attitude {
            roll_rad: roll,
            pitch_rad: pitch,
        },
        estimates: InsEstimates::of(&smoothed, rtk_class_h.then_some(9))
            .with_heave_floor(floor)
            .with_level_floor(o.accel_misalignment_rad)
            .with_nis(nis),
        height_m: rtk_class_h.then_some(z),
        aiding: what,
        std,
    })
}

/// What [`ins_aided`] gives.
pub(super) struct Aided {
    /// Smoothed roll and pitch.
    pub attitude: Attitude,
    /// Biases and uncertainties.
    pub estimates: InsEstimates,
    /// The reference point's smoothed height, m, when an RTK-class height aided it.
    pub height_m: Option<Vec<f64>>,
    /// What aided it.
    pub aiding: String,
    /// The smoothed 1σ per sample.
    pub std: InsStd,
}

/// The aided INS's smoothed 1σ per sample: what the validity rule judges a fault's
/// effect by when GNSS aided the filter.
#[derive(Debug, Clone, PartialEq)]
pub struct InsStd {
    /// Of the height, m, when heave is the INS's (the filter's own, which takes the GNSS
    /// height's errors as white).
    pub heave_m: Option<Vec<f64>>,
    /// The heave's 1σ floor, m, when heave is the INS's: the median 1σ of the heights that
    /// aided it. A receiver's height error is correlated over tens of seconds (multipath,
    /// troposphere), and the part of it within the heave's band is not averaged down by
    /// the filter; with no correlation time given, the whole 1σ is taken (conservative:
    /// on the built-in campaign's RTK runs the heave error is 0.26-1.04 times the 1σ
    /// this gives, median 0.50).
    pub heave_floor_m: Option<f64>,
    /// Of roll (the body-x attitude error), rad.
    pub roll_rad: Vec<f64>,
    /// Of pitch, rad.
    pub pitch_rad: Vec<f64>,
}

impl InsStd {
    /// From a smoothed 15-state trajectory; the height's when heave is the INS's, with its
    /// `floor`.
    fn of(t: &ins::Trajectory<15>, floor: Option<f64>) -> Self {
        let col = |k: usize| t.p_diag.iter().map(|p| p[k].max(0.0).sqrt()).collect();
        InsStd {
            heave_m: floor.map(|_| col(2)),
            heave_floor_m: floor,
            roll_rad: col(6),
            pitch_rad: col(7),
        }
    }
}

/// What the INS estimated besides the motion, for the summary: the sensor biases and the
/// smoothed 1σ of roll, pitch and (when heave is the INS's) heave, so that a reader can
/// tell what the run's numbers stand on.
#[derive(Debug, Clone, PartialEq, Serialize, serde::Deserialize)]
pub struct InsEstimates {
    /// Accelerometer bias, body FLU, m/s², the record's mean of the smoothed estimate
    /// (`None` in VRU mode, which does not estimate it).
    pub accel_bias_mps2: Option<[f64; 3]>,
    /// Gyro bias, body FLU, rad/s, the record's mean of the smoothed estimate.
    pub gyro_bias_radps: [f64; 3],
    /// Median over the record of the smoothed 1σ of roll, rad (the body-x attitude
    /// error; equal to roll's at the small pitch of a boat), root-sum-squared with the
    /// level's floor: the accelerometer misalignment's 1σ
    /// ([`InsOptions::accel_misalignment_rad`]), which the filter does not model, and in
    /// VRU mode, which does not estimate the accelerometer bias, its turn-on 1σ over g
    /// too. (Without it the MRU-class campaign's normalised error squared was 1.27 / 2.03
    /// in roll / pitch: its level errors are mostly the misalignment.)
    pub roll_std_rad: f64,
    /// Median over the record of the smoothed 1σ of pitch, rad, with the same floor.
    pub pitch_std_rad: f64,
    /// 1σ of the heave, m, when heave is the INS's: the median over the record of the
    /// smoothed height's 1σ, root-sum-squared with the GNSS height's floor
    /// ([`InsStd::heave_floor_m`]).
    pub heave_std_m: Option<f64>,
    /// Mean normalised innovation squared of the GNSS updates (per scalar measurement;
    /// 1 for a filter whose noise model fits the data), when GNSS aided it.
    pub nis_mean: Option<f64>,
    /// The two-sided 95 % band of `nis_mean` for a consistent filter, `1 ± 1.96 √(2/m)`
    /// for `m` scalar updates (the chi-square's normal limit).
    pub nis_band_95: Option<[f64; 2]>,
}

impl InsEstimates {
    /// From a smoothed trajectory (12 or 15 error states: `[δp, δv, δa, (δb_a,) δb_g]`);
    /// `accel_bias_at`: where δb_a starts, when estimated (15 states, 9).
    fn of<const N: usize>(t: &ins::Trajectory<N>, accel_bias_at: Option<usize>) -> Self {
        let n = t.states.len().max(1) as f64;
        let mean = |f: &dyn Fn(&ins::NominalState) -> ins::Vec3| {
            let s = t.states.iter().fold(ins::Vec3::zeros(), |a, x| a + f(x)) / n;
            [s[0], s[1], s[2]]
        };
        let median_std = |k: usize| {
            let mut v: Vec<f64> = t.p_diag.iter().map(|p| p[k].max(0.0).sqrt()).collect();
            v.sort_by(f64::total_cmp);
            v.get(v.len() / 2).copied().unwrap_or(f64::NAN)
        };
        InsEstimates {
            accel_bias_mps2: accel_bias_at.map(|_| mean(&|x| x.bias_acc)),
            gyro_bias_radps: mean(&|x| x.bias_gyro),
            roll_std_rad: median_std(6),
            pitch_std_rad: median_std(7),
            heave_std_m: accel_bias_at.map(|_| median_std(2)),
            nis_mean: None,
            nis_band_95: None,
        }
    }

    /// With the level's 1σ floor `floor_rad` (see [`Self::roll_std_rad`]) added to the
    /// roll and pitch 1σ.
    fn with_level_floor(mut self, floor_rad: f64) -> Self {
        self.roll_std_rad = self.roll_std_rad.hypot(floor_rad);
        self.pitch_std_rad = self.pitch_std_rad.hypot(floor_rad);
        self
    }

    /// With the heave's 1σ floor (see [`InsStd::heave_floor_m`]) added to its 1σ.
    fn with_heave_floor(mut self, floor: Option<f64>) -> Self {
        if let (Some(s), Some(f)) = (self.heave_std_m.as_mut(), floor) {
            *s = s.hypot(f);
        }
        self
    }

    /// With the GNSS updates' `(sum, count)` of normalised innovations squared.
    fn with_nis(self, (sum, m): (f64, usize)) -> Self {
        if m == 0 {
            return self;
        }
        let half = 1.96 * (2.0 / m as f64).sqrt();
        InsEstimates {
            nis_mean: Some(sum / m as f64),
            nis_band_95: Some([1.0 - half, 1.0 + half]),
            ..self
        }
    }
}

/// The antenna's velocity at sample `k`, east, north, up (m/s): the receiver's triple, or
/// from its speed and course over ground with the vertical NaN (not aided). `None` where
/// the sample is not finite.
fn antenna_velocity(gnss: &GnssAiding<'_>, k: usize) -> Option<ins::Vec3> {
    let v = if let Some(v) = gnss.vel_enu_mps {
        ins::Vec3::new(v[0][k], v[1][k], v[2][k])
    } else {
        let [sog, cog] = gnss.course_over_ground?;
        let (s, c) = (sog[k], cog[k]);
        ins::Vec3::new(s * c.sin(), s * c.cos(), f64::NAN)
    };
    let horizontal = v[0].is_finite() && v[1].is_finite();
    (horizontal && (v[2].is_finite() || gnss.vel_enu_mps.is_none())).then_some(v)
}

/// The VRU's pseudo-measurements (smsfusion's variances: 1e6 m², 1e2 m²/s²) on the
/// horizontal axes only.
fn horizontal_vru() -> ins::Aiding {
    let mut vru = ins::Aiding::vru();
    for a in [&mut vru.pos, &mut vru.vel].into_iter().flatten() {
        a.value[2] = f64::NAN;
        a.var[2] = f64::NAN;
    }
    vru
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A clipped run doubts its samples by the clip's height above the local mean, a
    /// missing one by half the local range, both as one pulse over the run, and each
    /// also the step before it (whose trapezoid averages the first sample in).
    #[test]
    fn doubts_follow_the_faults() {
        let fs = 10.0;
        let mut az = vec![1.0; 40];
        az[20..24].iter_mut().for_each(|v| *v = 3.0);
        let gx: Vec<f64> = (0..40)
            .map(|k| if k % 2 == 0 { 0.2 } else { -0.2 })
            .collect();
        let zero = vec![0.0; 40];
        let x = [&zero[..], &zero[..], &az[..], &gx[..], &zero[..], &zero[..]];
        let faults = [
            InputFault {
                channel: 2,
                kind: FaultKind::Clipped,
                start: 20,
                len: 4,
            },
            InputFault {
                channel: 3,
                kind: FaultKind::Missing,
                start: 30,
                len: 2,
            },
        ];
        let d = doubts(&faults, x, fs);
        let steps: Vec<usize> = d.iter().map(|d| d.step).collect();
        assert_eq!(steps, vec![19, 20, 21, 22, 23, 29, 30, 31]);
        // Mean within ±1 s (samples 10..34): (20 · 1 + 4 · 3) / 24; the clip 3 above it.
        let sigma = 3.0 - 32.0 / 24.0;
        assert!(
            (d[0].accel_var[2] - sigma * sigma * 4.0).abs() < 1e-12,
            "{:?}",
            d[0]
        );
        assert_eq!(d[0].accel_var[0], 0.0);
        assert_eq!(d[0].gyro_var, ins::Vec3::zeros());
        // Range 0.4 within ±1 s: σ = 0.2, over 2 samples.
        assert!((d[5].gyro_var[0] - 0.04 * 2.0).abs() < 1e-12, "{:?}", d[5]);
        assert_eq!(d[5].accel_var, ins::Vec3::zeros());
        assert!(doubts(&[], x, fs).is_empty());
        // A spike of 3 on a quiet 1: its excursion, one sample.
        let spike = [InputFault {
            channel: 2,
            kind: FaultKind::Spike,
            start: 5,
            len: 1,
        }];
        let mut az = vec![1.0; 40];
        az[5] = 4.0;
        let x = [&zero[..], &zero[..], &az[..], &gx[..], &zero[..], &zero[..]];
        let d = doubts(&spike, x, fs);
        assert_eq!(d.iter().map(|d| d.step).collect::<Vec<_>>(), vec![4, 5]);
        assert!((d[1].accel_var[2] - 9.0).abs() < 1e-12, "{:?}", d[1]);
    }
}
