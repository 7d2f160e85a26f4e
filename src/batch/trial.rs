//! One trial from its description to its outputs: ingest → motion → platform → checks
//! (→ washout, when asked), and the files of `seakeep process`: `series.parquet` (or,
//! with [`SeriesFormat::Csv`], `motion.csv`, `platform.csv`, `cues.csv`), `replay.mcap`
//! and `summary.json`.

use std::path::{Path, PathBuf};

use crate::checks::stats::{IMPACT_LOWPASS_HZ, IMPACT_THRESHOLD_G};
use crate::checks::{RequirementSet, channel_stats, impact_stats};
use crate::dsp::spec::FilterSpec;
use crate::error::{Error, Result};
use crate::ingest::units::Unit;
use crate::ingest::{self, Ingested, TrialSpec};
use crate::motion::{self, Band, ChainFilters, HeaveMethod, ImuInput, Motion, MotionOptions};
use crate::platform::{Platform, Sample, Trajectory, trajectory_from_columns, violation_spans};
use crate::washout::{self, BoatMotion, WashoutSpec};

use super::replay::{REPLAY_FILE, ReplayInput, write_replay};
use super::series::{RunSeries, SeriesFormat};
use super::summary::{Methods, NamedStats, PlatformSummary, RunSummary, SCHEMA};
use super::validity::{assess_validity, input_faults};
use crate::checks::Status;
use crate::motion::validity::InputFault;

/// What a run is processed with, beyond its trial description.
#[derive(Debug, Clone)]
pub struct ProcessOptions {
    /// The requirement set.
    pub requirements: RequirementSet,
    /// The platform and the name of its file (`None`: the stage is skipped).
    pub platform: Option<(Platform, String)>,
    /// Directory of the filter files the trial names.
    pub filters_dir: PathBuf,
    /// Overrides of the trial's `[processing]`.
    pub heave: Option<HeaveMethod>,
    /// Override of the trial's band.
    pub band: Option<Band>,
    /// Override of the attitude method.
    pub attitude: Option<motion::AttitudeMethod>,
    /// The washout spec and the name of its file: with a platform, each run is also
    /// analysed for washout (does it fit raw, or only washed out). `None`: skipped.
    pub washout: Option<(WashoutSpec, String)>,
    /// Which files [`write_outputs`] writes.
    pub outputs: Outputs,
}

/// The files of a run beside `summary.json`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Outputs {
    /// The series as one Parquet table or as CSV files.
    pub series: SeriesFormat,
    /// Whether to write `replay.mcap`.
    pub replay: bool,
}

impl Default for Outputs {
    fn default() -> Self {
        Outputs {
            series: SeriesFormat::Parquet,
            replay: true,
        }
    }
}

impl ProcessOptions {
    /// The paper's requirement, the built-in platform, `filters/`.
    pub fn new(filters_dir: impl Into<PathBuf>) -> Self {
        ProcessOptions {
            requirements: RequirementSet::paper(),
            platform: Some((Platform::default_paper(), "built-in".into())),
            filters_dir: filters_dir.into(),
            heave: None,
            band: None,
            attitude: None,
            washout: None,
            outputs: Outputs::default(),
        }
    }
}

/// Wall time of each stage of [`process`], for benchmarks (never written to a summary:
/// summaries stay byte-identical between runs).
#[derive(Debug, Clone, Copy, Default)]
pub struct StageTimes {
    /// Reading and aligning the logs.
    pub ingest: std::time::Duration,
    /// Reconstructing the motion.
    pub motion: std::time::Duration,
    /// Statistics, impacts and requirement checks.
    pub checks: std::time::Duration,
    /// Inverse kinematics and dynamics, needs and violations.
    pub platform: std::time::Duration,
    /// The washout analysis (its search included).
    pub washout: std::time::Duration,
}

/// A processed run: its summary and the series behind it.
#[derive(Debug, Clone)]
pub struct RunOutput {
    /// The summary.
    pub summary: RunSummary,
    /// Time, s, of the reconstructed motion.
    pub t_s: Vec<f64>,
    /// Per sample of `t_s`: inside the statistics window and free of input faults (heave
    /// and roll/pitch alike).
    pub valid: Vec<bool>,
    /// The statistics window (samples of `t_s`).
    pub window: std::ops::Range<usize>,
    /// The reconstructed motion.
    pub motion: Motion,
    /// The platform's samples (inside the edges), when the stage ran.
    pub platform_samples: Vec<Sample>,
    /// The platform's stroke min/max and force min/max limits (m, N), for figures.
    pub platform_limits: [Option<f64>; 4],
    /// The platform's reachable roll/pitch at zero heave, as polygons in degrees (x pitch,
    /// y roll), for figures.
    pub platform_envelope: Vec<crate::report::Series>,
    /// The washout analysis with the boat's and simulator's cues, when it ran; its time
    /// base is `t_s` inside the edges.
    pub washout: Option<washout::Outcome>,
    /// How long each stage took.
    pub timings: StageTimes,
    /// The ingested frame (`t` and the canonical channels), for the replay.
    pub input: polars::prelude::DataFrame,
    /// The platform the run was analysed on (for the replay's 3D scene).
    pub platform: Option<Platform>,
    /// Which files [`write_outputs`] writes.
    pub outputs: Outputs,
}

/// The motion of a trial's logs, and the options it was reconstructed with.
fn motion_stage(
    spec: &TrialSpec,
    opts: &ProcessOptions,
    data: &Ingested,
    faults: &[InputFault],
) -> Result<(Motion, MotionOptions)> {
    let motion_opts = motion_options(spec, opts, data)?;
    let input = imu_input(spec, data, faults)?;
    let motion = motion::reconstruct(&input, &motion_opts).map_err(|e| {
        Error::input(
            trial_path(spec),
            format!("cannot reconstruct the motion: {e}"),
        )
    })?;
    Ok((motion, motion_opts))
}

/// The requirement checks over the statistics window `inner`, each channel judged with
/// the validity of its samples.
fn run_checks(
    spec: &TrialSpec,
    opts: &ProcessOptions,
    t_s: &[f64],
    motion: &Motion,
    validity: &super::validity::RunValidity,
    inner: std::ops::Range<usize>,
) -> Result<Vec<crate::checks::CheckResult>> {
    opts.requirements
        .check_valid(
            &t_s[inner.clone()],
            |name| motion.channel(name).map(|x| &x[inner.clone()]),
            |name| validity.of_channel(name),
        )
        .map_err(|m| Error::input(trial_path(spec), m))
}

/// The washout analysis of the boat's trajectory on platform `p` with spec `w`.
fn washout_stage(
    spec: &TrialSpec,
    data: &Ingested,
    traj: &Trajectory,
    inner: std::ops::Range<usize>,
    p: &Platform,
    w: &WashoutSpec,
) -> Result<washout::Outcome> {
    let surge_sway = surge_sway(data, traj, inner, p);
    let boat = BoatMotion {
        trajectory: traj,
        surge_sway_mps2: surge_sway.as_deref(),
    };
    washout::analyse(&boat, p, w)
        .map_err(|e| Error::input(trial_path(spec), format!("washout analysis: {e}")))
}

/// What the platform stage leaves: its summary, its samples, the platform's name, and the
/// washout analysis when it ran.
type PlatformStages = (
    PlatformSummary,
    Vec<Sample>,
    String,
    Option<washout::Outcome>,
);

/// The platform stage and, with a washout spec, the washout analysis (both skipped
/// without a platform); their wall times go into `timings`.
fn platform_stages(
    spec: &TrialSpec,
    opts: &ProcessOptions,
    data: &Ingested,
    motion: &Motion,
    inner: std::ops::Range<usize>,
    validity: &super::validity::RunValidity,
    timings: &mut StageTimes,
) -> Result<PlatformStages> {
    let Some((p, name)) = &opts.platform else {
        return Ok((PlatformSummary::skipped(), Vec::new(), "none".into(), None));
    };
    let clock = std::time::Instant::now();
    let traj = boat_trajectory(data.t_s(), motion, inner.clone());
    let valid = validity.motion.all();
    let (summary, samples) = platform_stage(p, &traj, data.fs_hz(), &valid[inner.clone()]);
    timings.platform = clock.elapsed();
    let clock = std::time::Instant::now();
    let washed = opts
        .washout
        .as_ref()
        .map(|(w, _)| washout_stage(spec, data, &traj, inner.clone(), p, w))
        .transpose()?;
    if washed.is_some() {
        timings.washout = clock.elapsed();
    }
    Ok((summary, samples, name.clone(), washed))
}

/// Processes one trial.
///
/// # Errors
/// The trial's files cannot be read (ingest), a filter it names does not exist, the IMU
/// channels are missing or unusable, the motion cannot be reconstructed.
pub fn process(spec: &TrialSpec, opts: &ProcessOptions) -> Result<RunOutput> {
    let mut timings = StageTimes::default();
    let mut clock = std::time::Instant::now();
    let mut lap = |d: &mut std::time::Duration| {
        *d = clock.elapsed();
        clock = std::time::Instant::now();
    };
    let data = ingest::load(spec).map_err(|e| Error::input(trial_path(spec), e.to_string()))?;
    lap(&mut timings.ingest);
    let faults = input_faults(spec, &data);
    let (motion, motion_opts) = motion_stage(spec, opts, &data, &faults)?;
    lap(&mut timings.motion);
    let t_s = data.t_s().to_vec();
    let fs = data.fs_hz();
    let edge_s = motion.edge_seconds(t_s.len() as f64 / fs, &motion_opts);
    let edge = ((edge_s * fs) as usize).min(t_s.len() / 4);
    let inner = edge..t_s.len() - edge;

    let validity = assess_validity(spec, &data, &faults, &motion, &motion_opts, inner.clone());
    let stats = stats_of(&motion, inner.clone(), fs)?;
    let impacts = impact_stats(
        &motion.a_up_mps2[inner.clone()],
        fs,
        IMPACT_LOWPASS_HZ,
        IMPACT_THRESHOLD_G,
    )
    .ok();
    let checks = run_checks(spec, opts, &t_s, &motion, &validity, inner.clone())?;
    let verdict = Status::combine(checks.iter().map(|c| c.status));
    lap(&mut timings.checks);
    let (platform, platform_samples, platform_name, washed) = platform_stages(
        spec,
        opts,
        &data,
        &motion,
        inner.clone(),
        &validity,
        &mut timings,
    )?;
    let summary = RunSummary {
        schema: SCHEMA.into(),
        seakeep_version: env!("CARGO_PKG_VERSION").into(),
        id: spec.id.clone(),
        trial_file: spec.file.as_ref().map(|p| p.display().to_string()),
        date: spec.date.clone(),
        conditions: spec.conditions.clone(),
        input_hash: String::new(),
        fs_hz: fs,
        samples: t_s.len(),
        duration_s: t_s.len() as f64 / fs,
        methods: Methods {
            motion: motion.info.clone(),
            heave_filters: spec.processing.heave_filters.clone(),
            requirements: opts.requirements.name.clone(),
            platform: platform_name,
            washout: washed
                .as_ref()
                .and(opts.washout.as_ref())
                .map(|(_, name)| name.clone()),
            edge_s: edge as f64 / fs,
        },
        validity: validity.summary(),
        stats,
        impacts,
        checks,
        verdict,
        platform,
        washout: washed.as_ref().map(|o| o.analysis.clone()),
        quality: data.quality.clone(),
    };
    let valid = validity.motion.all();
    let (platform_limits, platform_envelope) = match &opts.platform {
        Some((p, _)) => platform_outline(p),
        None => ([None; 4], Vec::new()),
    };
    Ok(RunOutput {
        summary,
        valid,
        window: inner.clone(),
        t_s,
        motion,
        platform_samples,
        platform_limits,
        platform_envelope,
        washout: washed,
        timings,
        input: data.frame.clone(),
        platform: opts.platform.as_ref().map(|(p, _)| p.clone()),
        outputs: opts.outputs,
    })
}

fn trial_path(spec: &TrialSpec) -> PathBuf {
    spec.file
        .clone()
        .unwrap_or_else(|| PathBuf::from(format!("trial {}", spec.id)))
}

/// The trial's `[processing]` with the options' overrides, filters read from files.
fn motion_options(
    spec: &TrialSpec,
    opts: &ProcessOptions,
    data: &Ingested,
) -> Result<MotionOptions> {
    let by_name = |name: &str| -> Result<crate::dsp::IirSpec> {
        let f = FilterSpec::by_name(&opts.filters_dir, name)?;
        let path = opts.filters_dir.join(format!("{name}.toml"));
        f.to_iir().map_err(|e| Error::input(path, e.to_string()))
    };
    let prefilters = spec
        .processing
        .heave_filters
        .iter()
        .map(|n| by_name(n))
        .collect::<Result<Vec<_>>>()?;
    let drift_file = opts.filters_dir.join("integrator-highpass.toml");
    let drift = if drift_file.exists() {
        by_name("integrator-highpass")?
    } else {
        MotionOptions::paper_chain().drift
    };
    let defaults = MotionOptions::default();
    let heave = opts.heave.unwrap_or(match spec.processing.integration {
        ingest::trial::Integration::Fft => HeaveMethod::Fft,
        ingest::trial::Integration::Chain => HeaveMethod::Chain,
        ingest::trial::Integration::ChainCausal => HeaveMethod::ChainCausal,
    });
    let band = opts.band.unwrap_or(match spec.processing.band_hz {
        ingest::trial::Band::Auto => Band::Auto,
        ingest::trial::Band::Range(r) => Band::Fixed(r),
    });
    Ok(MotionOptions {
        attitude: opts
            .attitude
            .unwrap_or_else(|| {
                use ingest::trial::MotionEstimator as E;
                let ins = motion::AttitudeMethod::Ins(Default::default());
                match spec.processing.motion {
                    E::Auto if rtk_class_height(data) => ins,
                    E::Auto | E::Complementary => defaults.attitude,
                    E::Gyro => motion::AttitudeMethod::Gyro,
                    E::Ins => ins,
                }
            })
            .with_sensors(spec.sensors.as_ref()),
        heave,
        band,
        chain: ChainFilters { prefilters, drift },
        angle_drift: by_name(&spec.processing.angle_filter)?,
        ..defaults
    })
}

/// Whether the trial's GNSS gives an RTK-class height: at least half of its fixes
/// (finite `alt` samples) with a 1σ (`alt_std`, else the fix quality's,
/// [`motion::default_alt_std_m`]) of at most [`motion::MAX_ALT_STD_WITH_VELOCITY_M`],
/// the height the INS takes the heave from.
fn rtk_class_height(data: &Ingested) -> bool {
    let Some(alt) = data.channel("alt") else {
        return false;
    };
    let (alt_std, fix) = (data.channel("alt_std"), data.channel("gps_fix"));
    let at =
        |x: Option<&[f64]>, k: usize| x.and_then(|x| x.get(k).copied()).filter(|v| v.is_finite());
    let (mut fixes, mut rtk) = (0usize, 0usize);
    for k in (0..alt.len()).filter(|&k| alt[k].is_finite()) {
        fixes += 1;
        let std = at(alt_std, k).unwrap_or_else(|| motion::default_alt_std_m(at(fix, k)));
        rtk += usize::from(std <= motion::MAX_ALT_STD_WITH_VELOCITY_M);
    }
    fixes > 0 && 2 * rtk >= fixes
}

/// The IMU channels of the ingested frame, with the accelerometer's position.
fn imu_input<'a>(
    spec: &TrialSpec,
    data: &'a Ingested,
    faults: &'a [InputFault],
) -> Result<ImuInput<'a>> {
    let get = |name: &str| {
        data.channel(name).ok_or_else(|| {
            Error::input(
                trial_path(spec),
                format!("no source provides channel {name}: motion needs accel_x..z and gyro_x..z"),
            )
        })
    };
    let accel = [get("accel_x")?, get("accel_y")?, get("accel_z")?];
    let gyro = [get("gyro_x")?, get("gyro_y")?, get("gyro_z")?];
    let accel_position_m = data
        .meta
        .channels
        .get("accel_z")
        .map_or([0.0; 3], |m| m.position_m);
    let measured_attitude = match (data.channel("roll"), data.channel("pitch")) {
        (Some(r), Some(p)) => Some([r, p]),
        _ => None,
    };
    Ok(ImuInput {
        fs_hz: data.fs_hz(),
        accel,
        gyro,
        accel_position_m,
        measured_attitude,
        gnss: gnss_aiding(data),
        faults,
    })
}

/// The trial's GNSS height and velocity, when it has either, for the aided INS.
fn gnss_aiding(data: &Ingested) -> Option<motion::GnssAiding<'_>> {
    let alt_m = data.channel("alt");
    let vel = match (
        data.channel("vel_e"),
        data.channel("vel_n"),
        data.channel("vel_u"),
    ) {
        (Some(e), Some(n), Some(u)) => Some([e, n, u]),
        _ => None,
    };
    let course = match (data.channel("sog"), data.channel("cog")) {
        (Some(s), Some(c)) if vel.is_none() => Some([s, c]),
        _ => None,
    };
    if alt_m.is_none() && vel.is_none() && course.is_none() {
        return None;
    }
    let meta = data
        .meta("alt")
        .or_else(|| data.meta("vel_u"))
        .or_else(|| data.meta("sog"))?;
    Some(motion::GnssAiding {
        alt_m,
        alt_std_m: data.channel("alt_std"),
        vel_enu_mps: vel,
        vel_std_mps: data.channel("vel_std"),
        course_over_ground: course,
        fix: data.channel("gps_fix"),
        antenna_m: meta.position_m,
        rate_hz: meta.original_rate_hz,
    })
}

const STATS_CHANNELS: [(&str, Unit); 10] = [
    ("heave", Unit::Metre),
    ("heave_velocity", Unit::MetrePerSecond),
    ("heave_accel", Unit::MetrePerSecond2),
    ("roll", Unit::Rad),
    ("roll_rate", Unit::RadPerSecond),
    ("roll_accel", Unit::RadPerSecond2),
    ("pitch", Unit::Rad),
    ("pitch_rate", Unit::RadPerSecond),
    ("pitch_accel", Unit::RadPerSecond2),
    ("a_up", Unit::MetrePerSecond2),
];

fn stats_of(motion: &Motion, inner: std::ops::Range<usize>, fs: f64) -> Result<Vec<NamedStats>> {
    STATS_CHANNELS
        .iter()
        .map(|&(channel, unit)| {
            let x = if channel == "a_up" {
                &motion.a_up_mps2[..]
            } else {
                motion.channel(channel).expect("known channel")
            };
            let stats = channel_stats(&x[inner.clone()], fs)?;
            Ok(NamedStats {
                channel: channel.into(),
                unit,
                stats,
            })
        })
        .collect()
}

/// The reconstructed motion inside the edges, as the platform layer's trajectory.
fn boat_trajectory(t_s: &[f64], m: &Motion, inner: std::ops::Range<usize>) -> Trajectory {
    let c = |x: &[f64]| x[inner.clone()].to_vec();
    let (h, r, p) = (
        c(&m.heave.position_m),
        c(&m.attitude.roll_rad),
        c(&m.attitude.pitch_rad),
    );
    let (hd, rd, pd) = (
        c(&m.heave.velocity_mps),
        c(&m.roll_rate_radps),
        c(&m.pitch_rate_radps),
    );
    let (hdd, rdd, pdd) = (
        c(&m.heave.accel_mps2),
        c(&m.roll_accel_radps2),
        c(&m.pitch_accel_radps2),
    );
    trajectory_from_columns(
        &t_s[inner.clone()],
        [&h, &r, &p],
        [&hd, &rd, &pd],
        [&hdd, &rdd, &pdd],
    )
}

/// Surge and sway acceleration for the washout's tilt coordination, from the
/// accelerometer's body-axis specific force (`accel_x`, `accel_y`, its lever arm
/// neglected: tilt coordination keeps only what is below its low-pass, a fraction of a
/// hertz). Missing samples (dropouts, gaps) are interpolated as the motion layer does
/// for its own channels. `None` when the log has no such channels or none is usable.
fn surge_sway(
    data: &Ingested,
    traj: &Trajectory,
    inner: std::ops::Range<usize>,
    platform: &Platform,
) -> Option<Vec<[f64; 2]>> {
    let mut fx = data.channel("accel_x")?[inner.clone()].to_vec();
    let mut fy = data.channel("accel_y")?[inner].to_vec();
    motion::attitude::fill_gaps(&mut fx).ok()?;
    motion::attitude::fill_gaps(&mut fy).ok()?;
    let f: Vec<[f64; 2]> = fx.into_iter().zip(fy).map(|(x, y)| [x, y]).collect();
    Some(washout::surge_sway_from_specific_force(
        &traj.rows,
        &f,
        platform.config().gravity_mps2,
    ))
}

/// Runs the boat's trajectory through the platform.
fn platform_stage(
    platform: &Platform,
    traj: &Trajectory,
    fs_hz: f64,
    valid: &[bool],
) -> (PlatformSummary, Vec<Sample>) {
    let (samples, unreachable) = platform.run_trajectory_lenient(traj);
    // Envelopes from valid samples only: a sample whose motion an input fault spoils
    // would size the platform for a motion that did not happen.
    let t0 = traj.rows.first().map_or(0.0, |r| r.t_s);
    let is_valid = |s: &Sample| {
        let k = ((s.row.t_s - t0) * fs_hz).round() as usize;
        valid.get(k).copied().unwrap_or(true)
    };
    let kept: Vec<Sample> = samples.iter().filter(|s| is_valid(s)).copied().collect();
    let invalid_samples = samples.len() - kept.len();
    let needs = platform.needs(&kept);
    let violations = violation_spans(&needs, 0.1);
    let unreachable_samples: usize = unreachable.iter().map(|u| u.samples).sum();
    let summary = PlatformSummary {
        samples: samples.len(),
        legs: (!kept.is_empty()).then_some(needs.legs),
        invalid_samples,
        condition_max: needs.condition_max,
        fits: Some(violations.is_empty() && unreachable.is_empty()),
        violations,
        unreachable,
        unreachable_samples,
        unreachable_s: unreachable_samples as f64 / fs_hz,
        reachable_fraction: samples.len() as f64 / traj.rows.len().max(1) as f64,
    };
    (summary, samples)
}

/// The platform's limits and its roll/pitch reach at zero heave (axis extents as a
/// diamond, and the square every pose inside of which keeps every limit).
fn platform_outline(p: &Platform) -> ([Option<f64>; 4], Vec<crate::report::Series>) {
    let l = &p.config().limits;
    let limits = l.as_ref().map_or([None; 4], |l| {
        [l.stroke_min_m, l.stroke_max_m, l.force_min_n, l.force_max_n]
    });
    let env = p.envelope(&[0.0]);
    let Some(row) = env.rows.first().filter(|r| r.reachable) else {
        return (limits, Vec::new());
    };
    let d = 180.0 / std::f64::consts::PI;
    let diamond = crate::report::Series::new(
        "reach along the axes",
        vec![
            row.pitch_max_rad * d,
            0.0,
            row.pitch_min_rad * d,
            0.0,
            row.pitch_max_rad * d,
        ],
        vec![0.0, row.roll_max_rad * d, 0.0, row.roll_min_rad * d, 0.0],
    );
    let q = row.square_rad * d;
    let square = crate::report::Series::new(
        "all poses reachable",
        vec![q, -q, -q, q, q],
        vec![q, q, -q, -q, q],
    );
    (limits, vec![diamond, square])
}

impl PlatformSummary {
    fn skipped() -> Self {
        PlatformSummary {
            samples: 0,
            legs: None,
            condition_max: 0.0,
            violations: vec![],
            unreachable: vec![],
            unreachable_samples: 0,
            unreachable_s: 0.0,
            invalid_samples: 0,
            reachable_fraction: 1.0,
            fits: None,
        }
    }
}

/// Writes the run's files into `dir` (as [`RunOutput::outputs`] says): `series.parquet`
/// or the CSV files, `replay.mcap`, and `summary.json`. Files of the other series format
/// left by an earlier run are removed, so that a directory never holds two versions.
///
/// # Errors
/// The directory or a file cannot be written.
pub fn write_outputs(dir: &Path, run: &RunOutput) -> Result<()> {
    std::fs::create_dir_all(dir).map_err(|e| Error::io(dir, e))?;
    let stale: &[&str] = match run.outputs.series {
        SeriesFormat::Parquet => &["motion.csv", "platform.csv", "cues.csv"],
        SeriesFormat::Csv => &[SERIES_FILE],
    };
    let replay = dir.join(REPLAY_FILE);
    for name in stale
        .iter()
        .map(|n| dir.join(n))
        .chain((!run.outputs.replay).then_some(replay.clone()))
    {
        if name.exists() {
            std::fs::remove_file(&name).map_err(|e| Error::io(&name, e))?;
        }
    }
    let needs_table = run.outputs.series == SeriesFormat::Parquet || run.outputs.replay;
    let table = needs_table.then(|| RunSeries::from_run(run)).transpose()?;
    if let Some(table) = &table {
        if run.outputs.series == SeriesFormat::Parquet {
            table.write_parquet(&dir.join(SERIES_FILE), &run.summary.id)?;
        }
        if run.outputs.replay {
            let input = ReplayInput {
                run_id: &run.summary.id,
                series: table,
                raw: Some(&run.input),
                platform: run.platform.as_ref(),
            };
            write_replay(&replay, &input)?;
        }
    }
    if run.outputs.series == SeriesFormat::Csv {
        write_csv_series(dir, run)?;
    }
    write_summary(dir, run)
}

fn write_summary(dir: &Path, run: &RunOutput) -> Result<()> {
    let path = dir.join("summary.json");
    let json = serde_json::to_string_pretty(&run.summary)
        .map_err(|e| Error::input(&path, e.to_string()))?;
    std::fs::write(&path, json + "\n").map_err(|e| Error::io(&path, e))
}

/// `motion.csv`, `platform.csv` (when the stage ran), `cues.csv` (when the washout ran).
fn write_csv_series(dir: &Path, run: &RunOutput) -> Result<()> {
    write_motion_csv(&dir.join("motion.csv"), &run.t_s, &run.motion, &run.valid)?;
    if !run.platform_samples.is_empty() {
        let valid = run.valid_at(run.platform_samples.iter().map(|s| s.row.t_s));
        crate::platform::write_samples_csv(
            &dir.join("platform.csv"),
            &run.platform_samples,
            Some(&valid),
        )?;
    }
    if let Some(outcome) = &run.washout {
        let path = dir.join("cues.csv");
        let valid = run.valid_at(outcome.sim.rows.iter().map(|r| r.t_s));
        washout::io::write_cues_csv(&path, outcome, Some(&valid))
            .map_err(|e| Error::input(&path, e.to_string()))?;
    }
    Ok(())
}

impl RunOutput {
    /// The validity of the samples at times `t_s` (s on the run's time base).
    pub fn valid_at(&self, t_s: impl Iterator<Item = f64>) -> Vec<bool> {
        let (t0, fs) = (self.t_s.first().copied().unwrap_or(0.0), self.motion.fs_hz);
        t_s.map(|t| {
            let k = ((t - t0) * fs).round() as usize;
            self.valid.get(k).copied().unwrap_or(false)
        })
        .collect()
    }
}

/// The series table's file name in a run directory.
pub const SERIES_FILE: &str = "series.parquet";

/// Columns of `motion.csv`, with their series (then `valid`: 1 inside the statistics
/// window and free of input faults, else 0).
pub const MOTION_COLUMNS: [&str; 11] = [
    "t_s",
    "heave_m",
    "heave_velocity_mps",
    "heave_accel_mps2",
    "roll_rad",
    "roll_rate_radps",
    "roll_accel_radps2",
    "pitch_rad",
    "pitch_rate_radps",
    "pitch_accel_radps2",
    "a_up_mps2",
];

/// The motion's series in [`MOTION_COLUMNS`] order after `t_s`.
pub(crate) fn motion_series(m: &Motion) -> [&[f64]; 10] {
    [
        &m.heave.position_m,
        &m.heave.velocity_mps,
        &m.heave.accel_mps2,
        &m.attitude.roll_rad,
        &m.roll_rate_radps,
        &m.roll_accel_radps2,
        &m.attitude.pitch_rad,
        &m.pitch_rate_radps,
        &m.pitch_accel_radps2,
        &m.a_up_mps2,
    ]
}

fn write_motion_csv(path: &Path, t_s: &[f64], m: &Motion, valid: &[bool]) -> Result<()> {
    use crate::table::{NumericWriter, TableError};
    let err = |e: TableError| match e {
        TableError::Io { source, .. } => Error::input(path, format!("cannot write: {source}")),
        other => other.into(),
    };
    let mut w = NumericWriter::create(path).map_err(err)?;
    w.header(MOTION_COLUMNS.iter().chain(&["valid"]))
        .map_err(err)?;
    let cols = motion_series(m);
    for i in 0..t_s.len() {
        let row = std::iter::once(t_s[i]).chain(cols.iter().map(|c| c[i]));
        w.numbers(row).map_err(err)?;
        let ok = valid.get(i).copied().unwrap_or(false);
        w.text(if ok { "1" } else { "0" }).map_err(err)?;
        w.end_row().map_err(err)?;
    }
    w.finish().map_err(|e| match e {
        TableError::Io { source, .. } => Error::io(path, source),
        other => other.into(),
    })
}
