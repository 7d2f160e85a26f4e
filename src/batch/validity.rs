//! A run's validity, composed from the layers: the input faults that ingest's rules find
//! on the trial's time base, their influence through the motion estimators and the
//! heave coverage (`motion::validity`), and what a requirement check gets of it
//! (`checks::ChannelValidity`).

use std::ops::Range;

use crate::checks::ChannelValidity;
use crate::dsp::integrate::{FftIntegrator, Phase};
use crate::ingest::trial::{Conditions, WaveHeading};
use crate::ingest::{Ingested, TrialSpec, quality};
use crate::motion::validity::{
    FaultEffect, FaultKind, HeaveCoverage, Influence, InputFault, SeaConditions, Validity,
    angle_influence, apply_faults, apply_faults_aided, influence_of, motion_coverage,
};
use crate::motion::{AttitudeMethod, HeaveMethod, Motion, MotionOptions, heave};

use super::summary::ValiditySummary;

/// The IMU channels, in the motion layer's order.
const IMU: [&str; 6] = [
    "accel_x", "accel_y", "accel_z", "gyro_x", "gyro_y", "gyro_z",
];
/// Heave depends on the accelerometer.
const HEAVE_INPUTS: [usize; 3] = [0, 1, 2];
/// Roll and pitch on the gyro (the complementary filter's tilt gate drops slams from the
/// accelerometer's share).
const ATTITUDE_INPUTS: [usize; 3] = [3, 4, 5];
/// The INS's roll and pitch on the gyro and the accelerometer: its velocity errors, which
/// the aiding turns into attitude corrections, integrate the specific force.
const INS_ATTITUDE_INPUTS: [usize; 6] = [0, 1, 2, 3, 4, 5];
/// The INS's outputs are judged unreliable when its mean normalised innovation squared
/// leaves this band: its noise model then does not fit the data by an order of magnitude
/// (a consistent filter gives 1; the built-in RTK runs give 0.26-2.1; the clipped run
/// gave 1700 before the INS was told to doubt its clipped samples, 0.40 since).
pub const INS_NIS_RANGE: [f64; 2] = [0.01, 10.0];

/// The validity of one run.
#[derive(Debug, Clone)]
pub struct RunValidity {
    /// Per-sample masks and fault effects.
    pub motion: Validity,
    /// Heave coverage.
    pub coverage: HeaveCoverage,
    fs_hz: f64,
}

/// The crossover of the attitude estimate, Hz: how far a fault's influence reaches.
fn attitude_crossover_hz(motion: &Motion, opts: &MotionOptions) -> f64 {
    match motion.info.attitude {
        AttitudeMethod::Complementary(c) => c.crossover_hz,
        AttitudeMethod::Gyro => opts.angle_drift.cutoff_hz.first().copied().unwrap_or(0.05),
        // The filter's attitude corrections act over tens of seconds: as a 0.02 Hz
        // crossover (a 20 % longer influence than the complementary filter's default).
        AttitudeMethod::Ins(_) => 0.02,
    }
}

/// The faults' effects on heave and on roll/pitch, marking their invalid samples: by the
/// GNSS-aided INS's smoothed 1σ for what it estimated (when it fits its data), else by
/// the estimators' impulse responses.
fn fault_effects(
    (heave_valid, attitude_valid): (&mut [bool], &mut [bool]),
    window: &Range<usize>,
    faults: &[InputFault],
    motion: &Motion,
    opts: &MotionOptions,
    raw: &[&[f64]; 6],
) -> (FaultEffect, FaultEffect) {
    let (n, fs) = (motion.len(), motion.fs_hz);
    // A GNSS-aided INS that fits its data doubted the faulty samples and bridged them
    // with its aiding: its smoothed 1σ says how far a fault spoils what it estimated.
    let aided = motion
        .ins_std
        .as_ref()
        .filter(|_| ins_misfit(motion).is_none());
    let heave_faults = match aided.and_then(|s| s.heave_m.as_deref()) {
        Some(std) => apply_faults_aided(
            heave_valid,
            window,
            faults,
            &INS_ATTITUDE_INPUTS,
            (std, aided.and_then(|s| s.heave_floor_m).unwrap_or(0.0)),
            fs,
        ),
        None => apply_faults(
            heave_valid,
            window,
            faults,
            &HEAVE_INPUTS,
            heave_influence(motion, opts, n, fs),
            raw,
            fs,
        ),
    };
    let ins = matches!(motion.info.attitude, AttitudeMethod::Ins(_));
    let attitude_faults = match aided {
        Some(s) => {
            let std: Vec<f64> = s
                .roll_rad
                .iter()
                .zip(&s.pitch_rad)
                .map(|(r, p)| r.max(*p))
                .collect();
            apply_faults_aided(
                attitude_valid,
                window,
                faults,
                &INS_ATTITUDE_INPUTS,
                (&std, 0.0),
                fs,
            )
        }
        None => apply_faults(
            attitude_valid,
            window,
            faults,
            if ins {
                &INS_ATTITUDE_INPUTS
            } else {
                &ATTITUDE_INPUTS
            },
            angle_influence(attitude_crossover_hz(motion, opts), fs),
            raw,
            fs,
        ),
    };
    (heave_faults, attitude_faults)
}

/// The INS's mean normalised innovation squared when it is outside [`INS_NIS_RANGE`]: its
/// innovations do not fit its noise model, and nothing of it is stood behind.
fn ins_misfit(motion: &Motion) -> Option<f64> {
    let nis = motion.info.ins.as_ref()?.nis_mean?;
    (!(INS_NIS_RANGE[0]..=INS_NIS_RANGE[1]).contains(&nis)).then_some(nis)
}

/// Marks every sample of a quantity invalid because of the INS's misfit `nis`.
fn invalidate_all(mask: &mut [bool], effect: &mut FaultEffect, window_len: usize, nis: f64) {
    mask.iter_mut().for_each(|v| *v = false);
    effect.invalid_samples = window_len;
    effect.invalid_fraction = 1.0;
    effect.error_bound = f64::INFINITY;
    effect.summary.push(format!(
        "the INS's mean normalised innovation squared is {nis:.3e}, outside {:?}: its noise model does not fit the data",
        INS_NIS_RANGE
    ));
}

/// Finds the input faults, spreads them through the estimators and estimates the heave
/// coverage.
pub fn assess_validity(
    spec: &TrialSpec,
    data: &Ingested,
    faults: &[InputFault],
    motion: &Motion,
    opts: &MotionOptions,
    window: Range<usize>,
) -> RunValidity {
    let n = motion.len();
    let fs = motion.fs_hz;
    let raw = imu_channels(data);
    let in_window = |i: usize| window.contains(&i);
    let mut heave_valid: Vec<bool> = (0..n).map(in_window).collect();
    let mut attitude_valid = heave_valid.clone();
    let (mut heave_faults, mut attitude_faults) = fault_effects(
        (&mut heave_valid, &mut attitude_valid),
        &window,
        faults,
        motion,
        opts,
        &raw,
    );
    if let Some(nis) = ins_misfit(motion) {
        for (mask, effect) in [
            (&mut heave_valid, &mut heave_faults),
            (&mut attitude_valid, &mut attitude_faults),
        ] {
            invalidate_all(mask, effect, window.len(), nis);
        }
    }
    let coverage = motion_coverage(
        motion,
        window.clone(),
        chain_band(opts),
        sea(&spec.conditions).as_ref(),
    );
    RunValidity {
        motion: Validity {
            window,
            heave: heave_valid,
            attitude: attitude_valid,
            heave_faults,
            attitude_faults,
        },
        coverage,
        fs_hz: fs,
    }
}

impl RunValidity {
    /// What a requirement check on `channel` gets: its samples' validity inside the
    /// window, the faults' error bound, and whether it is a lower bound.
    pub fn of_channel(&self, channel: &str) -> ChannelValidity<'_> {
        let w = self.motion.window.clone();
        let (mask, effect) = if channel.starts_with("heave") {
            (&self.motion.heave, &self.motion.heave_faults)
        } else {
            (&self.motion.attitude, &self.motion.attitude_faults)
        };
        // Poor coverage loses the slow heave: position and velocity are lower bounds.
        let lower_bound = (matches!(channel, "heave" | "heave_velocity") && self.coverage.poor)
            .then(|| self.coverage.reason.clone().unwrap_or_default());
        ChannelValidity {
            valid: Some(&mask[w]),
            error_bound: if matches!(channel, "heave" | "roll" | "pitch") {
                effect.error_bound
            } else if effect.faults == 0 {
                0.0
            } else {
                f64::INFINITY
            },
            faults: effect.summary.clone(),
            lower_bound,
        }
    }

    /// The summary's `validity` object.
    pub fn summary(&self) -> ValiditySummary {
        let w = &self.motion.window;
        let all = self.motion.all();
        let valid = all[w.clone()].iter().filter(|v| **v).count();
        ValiditySummary {
            window_s: [w.start as f64 / self.fs_hz, w.end as f64 / self.fs_hz],
            heave_faults: self.motion.heave_faults.clone(),
            attitude_faults: self.motion.attitude_faults.clone(),
            heave_coverage: self.coverage.clone(),
            valid_fraction: valid as f64 / w.len().max(1) as f64,
        }
    }
}

/// The six IMU channels as ingested (empty where a channel is absent).
fn imu_channels(data: &Ingested) -> [&[f64]; 6] {
    IMU.map(|c| data.channel(c).unwrap_or(&[]))
}

/// Missing (NaN) and clipped runs and one-sample spikes of the six IMU channels on the
/// trial's time base, by ingest's rules with the trial's `[quality]` settings.
pub fn input_faults(spec: &TrialSpec, data: &Ingested) -> Vec<InputFault> {
    let q = &spec.quality;
    let raw = imu_channels(data);
    let mut out = Vec::new();
    for (channel, x) in raw.iter().enumerate() {
        let fault = |kind| {
            move |(start, len)| InputFault {
                channel,
                kind,
                start,
                len,
            }
        };
        out.extend(
            quality::nan_runs(x)
                .into_iter()
                .map(fault(FaultKind::Missing)),
        );
        let clipped = if channel < 3 {
            // Saturation is an accelerometer's in slams; the quality report lists the
            // gyro's too, but a gyro clip is rarer than its rule's false alarms on a
            // quantised, quiet channel.
            quality::saturated_runs(x, q.clip_min_run)
        } else {
            Vec::new()
        };
        out.extend(clipped.iter().copied().map(fault(FaultKind::Clipped)));
        let spikes = quality::unclipped_spikes(x, &clipped, q.spike_window, q.spike_z);
        out.extend(
            spikes
                .into_iter()
                .map(|(i, _)| fault(FaultKind::Spike)((i, 1))),
        );
    }
    out
}

/// The heave estimator's response to an impulse of acceleration.
fn heave_influence(motion: &Motion, opts: &MotionOptions, n: usize, fs: f64) -> Influence {
    influence_of(n, fs, |x| match (motion.info.heave, motion.info.band_hz) {
        // Position only: the integrator's other two outputs are not needed here.
        (HeaveMethod::Fft, Some(band)) => FftIntegrator::new(band).integrate(x, fs, 2).ok(),
        (HeaveMethod::Chain, _) => heave::heave_chain(x, fs, &opts.chain, Phase::ZeroPhase)
            .ok()
            .map(|h| h.position_m),
        (HeaveMethod::ChainCausal, _) => heave::heave_chain(x, fs, &opts.chain, Phase::Causal)
            .ok()
            .map(|h| h.position_m),
        _ => None,
    })
}

/// The band of the paper's chain: its lowest cut-off to its low-pass.
fn chain_band(opts: &MotionOptions) -> [f64; 2] {
    let cutoffs = opts
        .chain
        .prefilters
        .iter()
        .chain(std::iter::once(&opts.chain.drift))
        .flat_map(|s| s.cutoff_hz.iter().copied());
    let (lo, hi) = cutoffs.fold((f64::INFINITY, 0.0f64), |(a, b), c| (a.min(c), b.max(c)));
    [lo, hi]
}

/// The conditions' sea, when they give a peak period, a speed and a heading.
fn sea(c: &Conditions) -> Option<SeaConditions> {
    let mu = c
        .wave_heading_deg
        .or_else(|| c.heading.map(WaveHeading::wave_heading_deg))?;
    Some(SeaConditions {
        tp_s: c.tp_s?,
        speed_mps: c.speed_kn? * crate::ingest::units::KNOT_MPS,
        wave_heading_deg: mu,
    })
}
