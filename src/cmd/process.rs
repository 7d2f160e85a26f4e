//! `seakeep process TRIAL.toml --out DIR`: one trial through the whole chain. Exit 0 when
//! every requirement holds (or with `--no-fail`), 1 when one fails, 2 on error.

use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::Context;
use seakeep::batch::{self, ProcessOptions, Verdict};
use seakeep::checks::RequirementSet;
use seakeep::ingest::TrialSpec;
use seakeep::motion::{AttitudeMethod, Band, Complementary, HeaveMethod};
use seakeep::platform::Platform;

/// Options of `seakeep process`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The trial description (trials/FORMAT.md).
    pub trial: PathBuf,
    /// Output directory: series.parquet (or the CSV files), replay.mcap, summary.json.
    #[arg(long)]
    pub out: PathBuf,
    #[command(flatten)]
    pub outputs: OutputArgs,
    /// Requirement set file (default: the paper's roll/pitch ±15°, heave ±250 mm).
    #[arg(long)]
    pub requirements: Option<PathBuf>,
    /// Platform file (default: the spec's platform, no limits).
    #[arg(long)]
    pub platform: Option<PathBuf>,
    /// Directory of the filter files the trial names.
    #[arg(long, default_value = "filters")]
    pub filters: PathBuf,
    /// Heave integration, overriding the trial's.
    #[arg(long, value_parser = ["fft", "chain", "chain-causal"])]
    pub method: Option<String>,
    /// Integration band: `auto` or `LOW,HIGH` in Hz, overriding the trial's.
    #[arg(long)]
    pub band: Option<String>,
    /// Attitude estimator, overriding the trial's `[processing] motion` (whose default,
    /// `auto`, is the INS with an RTK-class GNSS height, else the complementary filter).
    #[arg(long, value_parser = ["complementary", "gyro", "ins"])]
    pub attitude: Option<String>,
    /// Leave out the platform stage.
    #[arg(long, conflicts_with_all = ["platform", "washout"])]
    pub no_platform: bool,
    /// Washout spec (e.g. filters/washout-classical.toml): also analyse whether the run
    /// fits the platform raw or only washed out (summary.json `washout`, cues.csv).
    #[arg(long)]
    pub washout: Option<PathBuf>,
    /// Exit 0 even when a requirement fails.
    #[arg(long)]
    pub no_fail: bool,
}

/// Which files a run gets (shared by `process`, `batch` and `demo`).
#[derive(Debug, Clone, clap::Args)]
pub struct OutputArgs {
    /// The time series as one Parquet table (`series.parquet`) or as `motion.csv`,
    /// `platform.csv` and `cues.csv`.
    #[arg(long, value_parser = ["parquet", "csv"], default_value = "parquet")]
    pub series: String,
    /// Do not write `replay.mcap`.
    #[arg(long)]
    pub no_replay: bool,
}

impl OutputArgs {
    /// The library's [`batch::Outputs`].
    pub fn outputs(&self) -> batch::Outputs {
        batch::Outputs {
            series: if self.series == "csv" {
                batch::SeriesFormat::Csv
            } else {
                batch::SeriesFormat::Parquet
            },
            replay: !self.no_replay,
        }
    }
}

/// Parses `auto` or `LOW,HIGH`.
pub fn parse_band(s: &str) -> anyhow::Result<Band> {
    if s == "auto" {
        return Ok(Band::Auto);
    }
    let v: Vec<f64> = s
        .split(',')
        .map(|x| x.trim().parse::<f64>())
        .collect::<Result<_, _>>()
        .with_context(|| format!("--band {s}: expected auto or LOW,HIGH in Hz"))?;
    match v[..] {
        [lo, hi] => Ok(Band::Fixed([lo, hi])),
        _ => anyhow::bail!("--band {s}: expected auto or two frequencies LOW,HIGH in Hz"),
    }
}

/// The options shared by `process` and `batch`.
pub fn options(
    requirements: Option<&PathBuf>,
    platform: Option<&PathBuf>,
    filters: &PathBuf,
    method: Option<&str>,
    band: Option<&str>,
    attitude: Option<&str>,
    washout: Option<&PathBuf>,
) -> anyhow::Result<ProcessOptions> {
    let mut opts = ProcessOptions::new(filters);
    if let Some(path) = requirements {
        opts.requirements = RequirementSet::from_path(path)?;
    }
    if let Some(path) = platform {
        opts.platform = Some((Platform::from_file(path)?, path.display().to_string()));
    }
    opts.heave = method.map(|m| match m {
        "chain" => HeaveMethod::Chain,
        "chain-causal" => HeaveMethod::ChainCausal,
        _ => HeaveMethod::Fft,
    });
    opts.band = band.map(parse_band).transpose()?;
    if let Some(path) = washout {
        let spec = seakeep::washout::WashoutSpec::from_path(path)?;
        opts.washout = Some((spec, path.display().to_string()));
    }
    opts.attitude = attitude.map(|a| match a {
        "gyro" => AttitudeMethod::Gyro,
        "ins" => AttitudeMethod::Ins(Default::default()),
        _ => AttitudeMethod::Complementary(Complementary::default()),
    });
    Ok(opts)
}

pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    let mut opts = options(
        args.requirements.as_ref(),
        args.platform.as_ref(),
        &args.filters,
        args.method.as_deref(),
        args.band.as_deref(),
        args.attitude.as_deref(),
        args.washout.as_ref(),
    )?;
    if args.no_platform {
        opts.platform = None;
    }
    opts.outputs = args.outputs.outputs();
    let spec = TrialSpec::from_path(&args.trial)?;
    let run = batch::process(&spec, &opts)?;
    batch::write_outputs(&args.out, &run)?;
    let s = &run.summary;
    println!(
        "{}: {} samples at {:.3} Hz, {:.1} s",
        s.id, s.samples, s.fs_hz, s.duration_s
    );
    if let Some(w) = &s.methods.motion.band_fallback {
        eprintln!("warning: {}: {w}", s.id);
    }
    for c in &s.checks {
        println!(
            "  {:<8} peak {:>9.3} {:<4} limit {:>8.3}  margin {:>8.3}  {}",
            c.channel,
            c.peak,
            c.unit,
            c.limit,
            c.margin,
            match c.status {
                Verdict::Fail => "FAIL",
                v => v.name(),
            }
        );
        for why in &c.reasons {
            println!("           {why}");
        }
    }
    let q = &s.quality;
    println!(
        "  quality: {} errors, {} warnings",
        q.errors(),
        q.warnings()
    );
    if s.platform.fits == Some(false) {
        println!(
            "  platform: {} limit spans exceeded, {} unreachable spans",
            s.platform.violations.len(),
            s.platform.unreachable.len()
        );
    }
    if let Some(w) = &s.washout {
        let how = match &w.washout {
            Some(x) => format!(
                ": scale {:.2}, heave high-pass {} Hz, rotation high-pass {} Hz, fidelity {:.3}",
                x.params.scale,
                x.params.heave_cutoff_hz,
                x.params.rotation_cutoff_hz,
                x.fidelity.score
            ),
            None => String::new(),
        };
        println!("  washout: {:?}{how}", w.verdict);
    }
    println!(
        "  verdict: {}; wrote {}",
        s.verdict.name(),
        args.out.display()
    );
    Ok(if s.verdict == Verdict::Fail && !args.no_fail {
        ExitCode::from(1)
    } else {
        ExitCode::SUCCESS
    })
}
