//! Motion reconstruction: from an IMU's specific force and body rates to the heave, roll
//! and pitch of the trial's reference point, with the velocities and accelerations the
//! platform's inverse dynamics needs.
//!
//! This module owns the estimation: attitude ([`attitude`]), the lever-arm transfer and the
//! world-vertical acceleration ([`vertical`]), heave integration and its band ([`heave`]).
//! It works on plain slices: reading logs is `ingest`'s job, filter maths is `dsp`'s,
//! judging the motion is `checks`'s, and the platform is `platform`'s.
//!
//! The default chain, per sample rate `fs`:
//! 1. `α = dω/dt` in the frequency domain below [`MotionOptions::rate_band_hi_hz`];
//! 2. the accelerometer's specific force moved to the reference point;
//! 3. roll and pitch by complementary fusion (or the paper's gyro integration);
//! 4. world-vertical acceleration `a_up = R₃·f − g`;
//! 5. heave, its velocity and acceleration by band-limited integration of `a_up` (band from
//!    the trial, or [`heave::auto_band`]), or by the paper's chain;
//! 6. roll and pitch rates and accelerations as spectral derivatives of the angles, so they
//!    are consistent with them and carry no differentiated noise above the band.

mod aided;
pub mod attitude;
pub mod heave;
pub mod ins;
pub mod validity;
pub mod vertical;

use serde::{Deserialize, Serialize};

use crate::dsp::DspError;
use crate::dsp::design::{BandType, Family, IirSpec};
use crate::dsp::integrate::{FftIntegrator, Phase};

use aided::{ATTITUDE_ONLY, Doubt, doubts, ins_aided, ins_attitude};
pub use aided::{
    CLIP_EXCESS_STD, DEFAULT_GNSS_ALT_STD_M, DEFAULT_GNSS_VEL_STD_MPS, GnssAiding,
    INS_HEAVE_LOW_HZ, InsEstimates, InsOptions, InsStd, MAX_ALT_STD_WITH_VELOCITY_M,
    MIN_SPEED_FOR_COURSE_MPS, MISSING_STD_OF_RANGE, Strapdown, default_alt_std_m,
};
pub use attitude::{Attitude, Complementary};
pub use heave::{AutoBand, ChainFilters, Heave, HeaveMethod};

use crate::ingest::units::STANDARD_GRAVITY_MPS2;

/// Errors of motion reconstruction.
#[derive(Debug, thiserror::Error)]
pub enum MotionError {
    /// The input series are inconsistent (lengths, rate, too short).
    #[error("motion input: {0}")]
    Input(String),
    /// A channel has no usable sample.
    #[error("channel {channel}: {message}")]
    Channel {
        /// Canonical channel name.
        channel: String,
        /// What is wrong.
        message: String,
    },
    /// A filtering or integration step failed.
    #[error("{stage}: {source}")]
    Dsp {
        /// Which step.
        stage: &'static str,
        /// The DSP error.
        #[source]
        source: DspError,
    },
}

fn at(stage: &'static str) -> impl Fn(DspError) -> MotionError {
    move |source| MotionError::Dsp { stage, source }
}

/// The IMU series of one trial on one uniform time base, canonical units and FLU axes.
#[derive(Debug, Clone, Copy)]
pub struct ImuInput<'a> {
    /// Sample rate, Hz.
    pub fs_hz: f64,
    /// Specific force at the accelerometer, m/s² (`accel_x`, `accel_y`, `accel_z`).
    pub accel: [&'a [f64]; 3],
    /// Body rates, rad/s (`gyro_x`, `gyro_y`, `gyro_z`).
    pub gyro: [&'a [f64]; 3],
    /// Accelerometer position from the reference point, body FLU, m.
    pub accel_position_m: [f64; 3],
    /// Roll and pitch reported by the sensor, rad, when the log has them.
    pub measured_attitude: Option<[&'a [f64]; 2]>,
    /// GNSS height and velocity on the same time base, for the aided INS
    /// ([`AttitudeMethod::Ins`]); `None` when the trial has none.
    pub gnss: Option<GnssAiding<'a>>,
    /// The input faults (clipped and missing runs and spikes, found by ingest's rules):
    /// the INS doubts those samples ([`CLIP_EXCESS_STD`], [`MISSING_STD_OF_RANGE`], a
    /// spike's excursion) and lets its aiding bridge them; the other methods do not use
    /// them (validity judges their effect).
    pub faults: &'a [validity::InputFault],
}

/// How roll and pitch are estimated.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "method", rename_all = "kebab-case")]
pub enum AttitudeMethod {
    /// Accelerometer tilt fused with the gyro ([`attitude::complementary`]).
    Complementary(Complementary),
    /// The paper's way: gyro rates integrated, drift high-passed
    /// ([`attitude::gyro_integration`]) with the angle high-pass of the options.
    Gyro,
    /// The aided inertial navigation filter of [`ins`] (error-state Kalman filter and
    /// Rauch-Tung-Striebel smoother) in VRU mode: roll and pitch from the smoothed
    /// attitude, the gyro bias estimated.
    Ins(InsOptions),
}

/// Where the heave integration band comes from.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Band {
    /// From the spectrum ([`heave::auto_band`]).
    Auto,
    /// Given `[low, high]`, Hz.
    Fixed([f64; 2]),
}

/// Choices of the reconstruction. [`MotionOptions::default`] is the paper's filters with
/// seakeep's default methods.
#[derive(Debug, Clone, PartialEq)]
pub struct MotionOptions {
    /// Attitude estimator.
    pub attitude: AttitudeMethod,
    /// Heave integration.
    pub heave: HeaveMethod,
    /// Band of the frequency-domain integration.
    pub band: Band,
    /// The chain's filters (used by the chain methods).
    pub chain: ChainFilters,
    /// High-pass removing the drift of gyro-integrated angles ([`AttitudeMethod::Gyro`]).
    pub angle_drift: IirSpec,
    /// Upper edge of the band of rate and angular-acceleration derivatives, Hz (clamped to
    /// 0.4 `fs`).
    pub rate_band_hi_hz: f64,
    /// Gravity, m/s².
    pub g_mps2: f64,
}

impl MotionOptions {
    /// The paper's filters (Chebyshev I, order 2, 0.5 dB ripple, as in `filters/`):
    /// high-pass 0.5 Hz and low-pass 5 Hz before integration, high-pass 0.5 Hz after each.
    pub fn paper_chain() -> ChainFilters {
        let ch = Family::Cheby1 { ripple_db: 0.5 };
        ChainFilters {
            prefilters: vec![
                IirSpec::new(ch, 2, BandType::Highpass, &[0.5]),
                IirSpec::new(ch, 2, BandType::Lowpass, &[5.0]),
            ],
            drift: IirSpec::new(ch, 2, BandType::Highpass, &[0.5]),
        }
    }
}

impl Default for MotionOptions {
    fn default() -> Self {
        MotionOptions {
            attitude: AttitudeMethod::Complementary(Complementary::default()),
            heave: HeaveMethod::Fft,
            band: Band::Fixed([0.5, 5.0]),
            chain: Self::paper_chain(),
            angle_drift: IirSpec::new(
                Family::Cheby1 { ripple_db: 0.5 },
                2,
                BandType::Highpass,
                &[0.05],
            ),
            rate_band_hi_hz: 10.0,
            g_mps2: STANDARD_GRAVITY_MPS2,
        }
    }
}

/// The paper's heave band, Hz: its Chebyshev high-pass 0.5 Hz and low-pass 5 Hz.
pub const PAPER_BAND_HZ: [f64; 2] = [0.5, 5.0];

/// The automatic band of `a_up`, or why it cannot be resolved: its Welch segments (a
/// quarter of the record) resolve no lower than four periods per segment, about `16 / T`
/// for a record of `T` s; when that is above the paper's 0.5 Hz low edge (records
/// shorter than about 32 s) the band could only be cut too high. A spectrum the search
/// cannot read (no power) is the other reason.
fn auto_band_or_why(a_up: &[f64], fs_hz: f64) -> Result<AutoBand, String> {
    let n = a_up.len();
    let nperseg = (n / 4).next_power_of_two().min(n);
    let f_min_hz = 4.0 * fs_hz / nperseg as f64;
    let duration_s = n as f64 / fs_hz;
    if f_min_hz > PAPER_BAND_HZ[0] {
        return Err(format!(
            "the record ({duration_s:.1} s) is too short for the automatic band: its spectrum resolves nothing below {f_min_hz:.2} Hz, above the paper's {} Hz low edge (about 32 s are needed); the paper's {}-{} Hz band is used",
            PAPER_BAND_HZ[0], PAPER_BAND_HZ[0], PAPER_BAND_HZ[1]
        ));
    }
    heave::auto_band(a_up, fs_hz).map_err(|e| {
        format!(
            "the automatic band cannot be chosen ({e}); the paper's {}-{} Hz band is used",
            PAPER_BAND_HZ[0], PAPER_BAND_HZ[1]
        )
    })
}

/// How the measured attitude compares with the estimate.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, serde::Deserialize)]
pub struct AttitudeComparison {
    /// RMS of (estimate − measured) roll, rad.
    pub roll_rms_diff_rad: f64,
    /// RMS of (estimate − measured) pitch, rad.
    pub pitch_rms_diff_rad: f64,
    /// Correlation of estimated and measured roll.
    pub roll_correlation: f64,
    /// Correlation of estimated and measured pitch.
    pub pitch_correlation: f64,
}

/// What the reconstruction did, for the summary.
#[derive(Debug, Clone, PartialEq, Serialize, serde::Deserialize)]
pub struct MotionInfo {
    /// Attitude method and options.
    pub attitude: AttitudeMethod,
    /// Heave method.
    pub heave: HeaveMethod,
    /// Integration band used, Hz (`None` for the chain methods, whose band is their filters').
    pub band_hz: Option<[f64; 2]>,
    /// The automatic band's details when it was used.
    pub auto_band: Option<AutoBand>,
    /// Band of the rate derivatives, Hz.
    pub rate_band_hz: [f64; 2],
    /// The aiding of the INS (`vru`: pseudo-measurements; `gnss height`, `gnss velocity`,
    /// `gnss height+velocity`), when it ran; with GNSS, heave is the INS's smoothed height
    /// about its slow mean (below [`INS_HEAVE_LOW_HZ`]) and `band_hz` only bounds it.
    pub aiding: Option<String>,
    /// What the INS estimated besides the motion (biases, smoothed 1σ), when it ran.
    pub ins: Option<InsEstimates>,
    /// Why the automatic band was not used and the paper's 0.5-5 Hz was (a record too
    /// short to resolve it, or a spectrum it cannot read); `None` when it was used or not
    /// asked for.
    pub band_fallback: Option<String>,
    /// Samples per channel that were missing (NaN) and interpolated, in channel order
    /// `accel_x..z, gyro_x..z`.
    pub filled_samples: [usize; 6],
    /// RMS difference between the paper's plain `f_z − g` and the world-vertical
    /// acceleration, m/s² (what the tilt coupling of the plain version costs).
    pub plain_vs_world_rms_mps2: f64,
    /// The sensor's own attitude against the estimate, when the log has it.
    pub attitude_vs_measured: Option<AttitudeComparison>,
}

/// The motion of the reference point.
#[derive(Debug, Clone, PartialEq)]
pub struct Motion {
    /// Sample rate, Hz.
    pub fs_hz: f64,
    /// Heave position, velocity, acceleration.
    pub heave: Heave,
    /// Roll, pitch, rad.
    pub attitude: Attitude,
    /// Roll rate, rad/s.
    pub roll_rate_radps: Vec<f64>,
    /// Pitch rate, rad/s.
    pub pitch_rate_radps: Vec<f64>,
    /// Roll acceleration, rad/s².
    pub roll_accel_radps2: Vec<f64>,
    /// Pitch acceleration, rad/s².
    pub pitch_accel_radps2: Vec<f64>,
    /// World-vertical acceleration before integration, m/s².
    pub a_up_mps2: Vec<f64>,
    /// The smoothed 1σ per sample when a GNSS-aided INS gave the attitude.
    pub ins_std: Option<InsStd>,
    /// How it was computed.
    pub info: MotionInfo,
}

impl Motion {
    /// Seconds at each end of a record of `duration_s` where the estimate has not settled,
    /// which statistics and checks leave out: the FFT integrator's window (2.5 % of the
    /// record) or three periods of the band's low edge (of the chain's lowest cut-off
    /// without a band), whichever is longer, at most a tenth of the record.
    pub fn edge_seconds(&self, duration_s: f64, opts: &MotionOptions) -> f64 {
        let low = self.info.band_hz.map(|b| b[0]).unwrap_or_else(|| {
            opts.chain
                .prefilters
                .iter()
                .chain(std::iter::once(&opts.chain.drift))
                .flat_map(|s| s.cutoff_hz.iter().copied())
                .fold(f64::INFINITY, f64::min)
        });
        (0.025 * duration_s).max(3.0 / low).min(0.1 * duration_s)
    }

    /// The named series (`heave`, `heave_velocity`, `heave_accel`, `roll`, `roll_rate`,
    /// `roll_accel`, `pitch`, `pitch_rate`, `pitch_accel`) in SI units, as requirement
    /// checks name them.
    pub fn channel(&self, name: &str) -> Option<&[f64]> {
        Some(match name {
            "heave" => &self.heave.position_m,
            "heave_velocity" => &self.heave.velocity_mps,
            "heave_accel" => &self.heave.accel_mps2,
            "roll" => &self.attitude.roll_rad,
            "roll_rate" => &self.roll_rate_radps,
            "roll_accel" => &self.roll_accel_radps2,
            "pitch" => &self.attitude.pitch_rad,
            "pitch_rate" => &self.pitch_rate_radps,
            "pitch_accel" => &self.pitch_accel_radps2,
            _ => return None,
        })
    }

    /// Number of samples.
    pub fn len(&self) -> usize {
        self.a_up_mps2.len()
    }

    /// Whether there are no samples.
    pub fn is_empty(&self) -> bool {
        self.a_up_mps2.is_empty()
    }
}

const CHANNELS: [&str; 6] = [
    "accel_x", "accel_y", "accel_z", "gyro_x", "gyro_y", "gyro_z",
];

/// Reconstructs the reference point's motion from one IMU (see the module docs).
///
/// Stages: check the input ([`check_input`]); fill gaps and move the specific force to
/// the reference point ([`reference_force`]); estimate the attitude and its world vertical,
/// choosing the heave band ([`choose_band`], which may slow the complementary filter);
/// integrate the heave ([`integrate_heave`]); aid the INS with GNSS ([`aid_with_gnss`]);
/// differentiate the angles ([`angle_derivatives`]).
///
/// # Errors
/// Series of different lengths, a bad rate, a channel with no finite sample, a record too
/// short for the filters, a band the rate cannot carry.
pub fn reconstruct(input: &ImuInput<'_>, opts: &MotionOptions) -> Result<Motion, MotionError> {
    let (fs, n) = (input.fs_hz, check_input(input)?);
    let (raw, filled_samples) = filled(input)?;
    let [_, _, _, gx, gy, gz] = &raw;
    let gyro = [&gx[..], &gy[..], &gz[..]];
    let rate_hi = opts.rate_band_hi_hz.min(0.4 * fs);
    let f = reference_force(&raw, fs, rate_hi, input.accel_position_m)?;
    let f_ref = [&f[0][..], &f[1][..], &f[2][..]];
    let doubted = match opts.attitude {
        AttitudeMethod::Ins(_) => doubts(input.faults, raw.each_ref().map(|x| &x[..]), fs),
        _ => Vec::new(),
    };
    let (attitude, a_up, ins) =
        attitude_and_vertical(f_ref, gyro, fs, opts, &opts.attitude, &doubted)?;
    let mut est = Estimate {
        attitude,
        a_up,
        ins,
        ins_std: None,
        method: opts.attitude,
    };
    let choice = choose_band(f_ref, gyro, fs, opts, &mut est)?;
    let plain = vertical::plain_vertical(&f[2], opts.g_mps2);
    let plain_vs_world_rms_mps2 = rms_diff(&plain, &est.a_up);
    let (mut heave, mut band_hz) = integrate_heave(&est.a_up, fs, opts, &choice)?;
    let aiding = aid_with_gnss(
        input,
        (f_ref, gyro),
        &doubted,
        opts,
        &mut est,
        &mut heave,
        &mut band_hz,
    )?;
    let (rate_band_hz, [roll_rate, pitch_rate, roll_accel, pitch_accel]) =
        angle_derivatives(&est.attitude, fs, n, rate_hi)?;
    let attitude_vs_measured = input
        .measured_attitude
        .map(|[r, p]| compare(&est.attitude, r, p));
    Ok(Motion {
        fs_hz: fs,
        heave,
        roll_rate_radps: roll_rate,
        pitch_rate_radps: pitch_rate,
        roll_accel_radps2: roll_accel,
        pitch_accel_radps2: pitch_accel,
        a_up_mps2: est.a_up,
        ins_std: est.ins_std,
        info: MotionInfo {
            attitude: est.method,
            heave: opts.heave,
            band_hz,
            auto_band: if opts.heave == HeaveMethod::Fft {
                choice.auto
            } else {
                None
            },
            rate_band_hz,
            aiding,
            ins: est.ins,
            band_fallback: choice.fallback,
            filled_samples,
            plain_vs_world_rms_mps2,
            attitude_vs_measured,
        },
        attitude: est.attitude,
    })
}

/// The fewest samples a record may have.
const MIN_SAMPLES: usize = 64;

/// Checks the rate and that the six series have one length of at least
/// [`MIN_SAMPLES`]; returns the length.
fn check_input(input: &ImuInput<'_>) -> Result<usize, MotionError> {
    let fs = input.fs_hz;
    if !(fs > 0.0 && fs.is_finite()) {
        return Err(MotionError::Input(format!(
            "sample rate {fs} Hz must be finite and above 0"
        )));
    }
    let n = input.accel[0].len();
    let series = input.accel.iter().chain(input.gyro.iter());
    if let Some((name, s)) = CHANNELS.iter().zip(series).find(|(_, s)| s.len() != n) {
        return Err(MotionError::Input(format!(
            "channel {name} has {} samples, accel_x has {n}",
            s.len()
        )));
    }
    if n < MIN_SAMPLES {
        return Err(MotionError::Input(format!(
            "{n} samples are too few (at least {MIN_SAMPLES})"
        )));
    }
    Ok(n)
}

/// The specific force at the reference point from the gap-filled channels `raw`
/// (`accel_x..z, gyro_x..z`), the accelerometer's position and the angular acceleration
/// (gyro rates differentiated below `rate_hi` Hz).
fn reference_force(
    raw: &[Vec<f64>; 6],
    fs: f64,
    rate_hi: f64,
    accel_position_m: [f64; 3],
) -> Result<[Vec<f64>; 3], MotionError> {
    let [ax, ay, az, gx, gy, gz] = raw;
    let gyro = [&gx[..], &gy[..], &gz[..]];
    let alpha =
        vertical::angular_acceleration(gyro, fs, rate_hi).map_err(at("angular acceleration"))?;
    Ok(vertical::transfer_to_reference(
        [&ax[..], &ay[..], &az[..]],
        gyro,
        [&alpha[0], &alpha[1], &alpha[2]],
        accel_position_m,
    ))
}

/// The attitude, its world vertical acceleration, the INS's estimates and the attitude
/// method that gave them.
struct Estimate {
    attitude: Attitude,
    a_up: Vec<f64>,
    ins: Option<InsEstimates>,
    ins_std: Option<InsStd>,
    method: AttitudeMethod,
}

/// The heave band after the automatic band was looked for.
struct BandChoice {
    /// The band to integrate in: the options', or the paper's when no band was found.
    band: Band,
    /// The automatic band found.
    auto: Option<AutoBand>,
    /// Why no automatic band was found.
    fallback: Option<String>,
}

/// Finds the automatic band (FFT heave only). With an automatic band, a slow vessel's
/// motion may sit below the default crossover: the crossover moves under the band and
/// `est` is estimated again with the slower filter.
fn choose_band(
    f_ref: [&[f64]; 3],
    gyro: [&[f64]; 3],
    fs: f64,
    opts: &MotionOptions,
    est: &mut Estimate,
) -> Result<BandChoice, MotionError> {
    let mut choice = BandChoice {
        band: opts.band,
        auto: None,
        fallback: None,
    };
    if !(opts.band == Band::Auto && opts.heave == HeaveMethod::Fft) {
        return Ok(choice);
    }
    let mut b = match auto_band_or_why(&est.a_up, fs) {
        Ok(b) => b,
        Err(why) => {
            choice.fallback = Some(why);
            choice.band = Band::Fixed(PAPER_BAND_HZ);
            return Ok(choice);
        }
    };
    if let AttitudeMethod::Complementary(c) = opts.attitude {
        let limit = b.band_hz[0] / 4.0;
        if limit < c.crossover_hz {
            let slower = AttitudeMethod::Complementary(Complementary {
                crossover_hz: limit,
                ..c
            });
            (est.attitude, est.a_up, _) =
                attitude_and_vertical(f_ref, gyro, fs, opts, &slower, &[])?;
            est.method = slower;
            b = heave::auto_band(&est.a_up, fs).map_err(at("automatic band"))?;
        }
    }
    choice.auto = Some(b);
    Ok(choice)
}

/// The heave of `a_up` by the options' method, and the band of an FFT integration.
fn integrate_heave(
    a_up: &[f64],
    fs: f64,
    opts: &MotionOptions,
    choice: &BandChoice,
) -> Result<(Heave, Option<[f64; 2]>), MotionError> {
    match opts.heave {
        HeaveMethod::Fft => {
            let band = match (choice.band, &choice.auto) {
                (Band::Fixed(b), _) => b,
                (Band::Auto, Some(b)) => b.band_hz,
                (Band::Auto, None) => unreachable!("the automatic band is found before"),
            };
            let h = heave::heave_fft(a_up, fs, band).map_err(at("heave integration"))?;
            Ok((h, Some(band)))
        }
        HeaveMethod::Chain | HeaveMethod::ChainCausal => {
            let phase = if opts.heave == HeaveMethod::Chain {
                Phase::ZeroPhase
            } else {
                Phase::Causal
            };
            let h = heave::heave_chain(a_up, fs, &opts.chain, phase).map_err(at("heave chain"))?;
            Ok((h, None))
        }
    }
}

/// For an INS attitude with GNSS, the aided INS's attitude, world vertical and
/// estimates; its height becomes the heave when it is of RTK class. Returns the aiding
/// (`vru` for an INS without GNSS, none for another attitude method).
fn aid_with_gnss(
    input: &ImuInput<'_>,
    (f_ref, gyro): ([&[f64]; 3], [&[f64]; 3]),
    doubted: &[Doubt],
    opts: &MotionOptions,
    est: &mut Estimate,
    heave: &mut Heave,
    band_hz: &mut Option<[f64; 2]>,
) -> Result<Option<String>, MotionError> {
    let fs = input.fs_hz;
    let mut aiding = matches!(est.method, AttitudeMethod::Ins(_)).then(|| "vru".to_string());
    let (AttitudeMethod::Ins(o), Some(gnss)) = (est.method, input.gnss.as_ref()) else {
        return Ok(aiding);
    };
    let Some(aided) = ins_aided(f_ref, gyro, fs, opts.g_mps2, &o, gnss, doubted) else {
        return Ok(aiding);
    };
    let what = aided.aiding;
    est.ins = Some(aided.estimates);
    est.ins_std = Some(aided.std);
    est.attitude = aided.attitude;
    est.a_up = vertical::world_vertical(f_ref, &est.attitude, opts.g_mps2);
    match aided.height_m {
        Some(z) => {
            let n = input.accel[0].len();
            let hi = band_hz.map_or(0.4 * fs, |b| b[1]).min(0.4 * fs);
            let band = [INS_HEAVE_LOW_HZ.max(fs / n as f64), hi];
            let d = FftIntegrator::new(band);
            *heave = Heave {
                position_m: d.differentiate(&z, fs, 0).map_err(at("INS heave"))?,
                velocity_mps: d.differentiate(&z, fs, 1).map_err(at("INS heave"))?,
                accel_mps2: d.differentiate(&z, fs, 2).map_err(at("INS heave"))?,
            };
            *band_hz = Some(band);
            aiding = Some(what);
        }
        // Without a height of RTK class the INS height is no better than the band's
        // integration (a Doppler velocity's error is correlated over tens of seconds
        // and builds a height wander of decimetres): the attitude is the INS's, the
        // heave the band's, from the INS's world vertical.
        None => {
            if let (HeaveMethod::Fft, Some(band)) = (opts.heave, *band_hz) {
                *heave = heave::heave_fft(&est.a_up, fs, band).map_err(at("heave integration"))?;
            }
            aiding = Some(format!("{what} {ATTITUDE_ONLY}"));
        }
    }
    Ok(aiding)
}

/// The band of the angle derivatives (from the record's lowest frequency, or a decade
/// under `rate_hi`, to `rate_hi`) and roll rate, pitch rate, roll and pitch acceleration.
fn angle_derivatives(
    attitude: &Attitude,
    fs: f64,
    n: usize,
    rate_hi: f64,
) -> Result<([f64; 2], [Vec<f64>; 4]), MotionError> {
    let rate_lo = (fs / n as f64).min(rate_hi / 10.0);
    let rate_band_hz = [rate_lo, rate_hi];
    let d = FftIntegrator::new(rate_band_hz);
    let deriv = |x: &[f64], k: u32| d.differentiate(x, fs, k).map_err(at("angle derivatives"));
    let derivatives = [
        deriv(&attitude.roll_rad, 1)?,
        deriv(&attitude.pitch_rad, 1)?,
        deriv(&attitude.roll_rad, 2)?,
        deriv(&attitude.pitch_rad, 2)?,
    ];
    Ok((rate_band_hz, derivatives))
}

/// Roll and pitch by `method`, and the world-vertical acceleration they give.
fn attitude_and_vertical(
    f_ref: [&[f64]; 3],
    gyro: [&[f64]; 3],
    fs: f64,
    opts: &MotionOptions,
    method: &AttitudeMethod,
    doubted: &[Doubt],
) -> Result<(Attitude, Vec<f64>, Option<InsEstimates>), MotionError> {
    let mut estimates = None;
    let attitude = match method {
        AttitudeMethod::Complementary(c) => {
            attitude::complementary(f_ref, gyro, fs, opts.g_mps2, c)
        }
        AttitudeMethod::Gyro => opts
            .angle_drift
            .digital_sos(fs)
            .and_then(|hp| attitude::gyro_integration(gyro, fs, &hp)),
        AttitudeMethod::Ins(o) => {
            let (attitude, e) = ins_attitude(f_ref, gyro, fs, opts.g_mps2, o, doubted);
            estimates = Some(e);
            Ok(attitude)
        }
    }
    .map_err(at("attitude"))?;
    let a_up = vertical::world_vertical(f_ref, &attitude, opts.g_mps2);
    Ok((attitude, a_up, estimates))
}

/// Copies the six IMU series with NaN runs interpolated, counting what was filled.
fn filled(input: &ImuInput<'_>) -> Result<([Vec<f64>; 6], [usize; 6]), MotionError> {
    let mut counts = [0; 6];
    let mut out: [Vec<f64>; 6] = Default::default();
    let series = input.accel.iter().chain(input.gyro.iter());
    for (k, s) in series.enumerate() {
        let mut v = s.to_vec();
        counts[k] = attitude::fill_gaps(&mut v).map_err(|e| MotionError::Channel {
            channel: CHANNELS[k].to_string(),
            message: e.to_string(),
        })?;
        out[k] = v;
    }
    Ok((out, counts))
}

fn rms_diff(a: &[f64], b: &[f64]) -> f64 {
    let n = a.len().max(1) as f64;
    (a.iter().zip(b).map(|(x, y)| (x - y) * (x - y)).sum::<f64>() / n).sqrt()
}

/// Pearson correlation over the samples where both are finite.
fn correlation(a: &[f64], b: &[f64]) -> f64 {
    let pairs: Vec<(f64, f64)> = a
        .iter()
        .zip(b)
        .filter(|(x, y)| x.is_finite() && y.is_finite())
        .map(|(x, y)| (*x, *y))
        .collect();
    let n = pairs.len() as f64;
    let (ma, mb) = pairs
        .iter()
        .fold((0.0, 0.0), |(sa, sb), (x, y)| (sa + x / n, sb + y / n));
    let (mut sab, mut saa, mut sbb) = (0.0, 0.0, 0.0);
    for (x, y) in &pairs {
        sab += (x - ma) * (y - mb);
        saa += (x - ma) * (x - ma);
        sbb += (y - mb) * (y - mb);
    }
    sab / (saa * sbb).sqrt()
}

fn compare(est: &Attitude, roll: &[f64], pitch: &[f64]) -> AttitudeComparison {
    let finite_rms = |a: &[f64], b: &[f64]| {
        let d: Vec<f64> = a
            .iter()
            .zip(b)
            .filter(|(_, y)| y.is_finite())
            .map(|(x, y)| x - y)
            .collect();
        (d.iter().map(|x| x * x).sum::<f64>() / d.len().max(1) as f64).sqrt()
    };
    AttitudeComparison {
        roll_rms_diff_rad: finite_rms(&est.roll_rad, roll),
        pitch_rms_diff_rad: finite_rms(&est.pitch_rad, pitch),
        roll_correlation: correlation(&est.roll_rad, roll),
        pitch_correlation: correlation(&est.pitch_rad, pitch),
    }
}
