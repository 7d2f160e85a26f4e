//! `seakeep batch`, `seakeep summarize` and `seakeep demo`: a campaign processed in
//! parallel into `OUT/runs/ID/`, and the campaign report (`summary.csv`, `summary.json`,
//! `report.pdf`, `index.html`).
//!
//! Exit status: 0 every run processed and within its requirement; 1 some run exceeds its
//! requirement; 3 some run failed processing (whatever the others did); 2 the command
//! itself failed (bad manifest, unwritable output).

use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::sync::Mutex;

use seakeep::batch::{self, BatchOptions, CampaignResult};
use seakeep::ingest::Campaign;

use super::process::{OutputArgs, options};

/// Options of `seakeep batch`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The campaign manifest (trials/FORMAT.md).
    pub manifest: PathBuf,
    /// Output directory.
    #[arg(long, default_value = "reports")]
    pub out: PathBuf,
    /// Process one share of the runs: K/N (1-based K), for a Slurm array or an indexed Job;
    /// merge with `seakeep summarize`.
    #[arg(long, value_parser = batch::parse_shard)]
    pub shard: Option<(usize, usize)>,
    /// Re-process runs whose inputs and parameters are unchanged.
    #[arg(long)]
    pub force: bool,
    #[command(flatten)]
    pub common: Common,
}

/// Processing options shared by the campaign commands.
#[derive(Debug, clap::Args)]
pub struct Common {
    /// Requirement set file (default: the manifest's, else the paper's).
    #[arg(long)]
    pub requirements: Option<PathBuf>,
    /// Platform file (default: the manifest's `platform`, else trials/hsb-platform.toml
    /// when present, else the spec's platform without limits).
    #[arg(long)]
    pub platform: Option<PathBuf>,
    /// Directory of the filter files.
    #[arg(long, default_value = "filters")]
    pub filters: PathBuf,
    /// Washout spec for the washout analysis of every run (default:
    /// FILTERS/washout-classical.toml when present and a platform is used).
    #[arg(long)]
    pub washout: Option<PathBuf>,
    /// Leave out the washout analysis.
    #[arg(long, conflicts_with = "washout")]
    pub no_washout: bool,
    /// Worker threads (default: all cores).
    #[arg(long)]
    pub jobs: Option<usize>,
    #[command(flatten)]
    pub outputs: OutputArgs,
}

/// Options of `seakeep summarize`.
#[derive(Debug, clap::Args)]
pub struct SummarizeArgs {
    /// The campaign manifest.
    pub manifest: PathBuf,
    /// The directory the runs were processed into.
    #[arg(long, default_value = "reports")]
    pub out: PathBuf,
    /// Directory of the filter files (for the filter figure).
    #[arg(long, default_value = "filters")]
    pub filters: PathBuf,
}

/// Options of `seakeep demo`.
#[derive(Debug, clap::Args)]
pub struct DemoArgs {
    /// Where the built-in campaign is generated (when missing).
    #[arg(long, default_value = "trials/generated")]
    pub campaign: PathBuf,
    /// Output directory.
    #[arg(long, default_value = "reports")]
    pub out: PathBuf,
    /// Duration of each run when the campaign is generated, s.
    #[arg(long, default_value_t = 300.0)]
    pub duration: f64,
    #[command(flatten)]
    pub outputs: OutputArgs,
}

fn platform_for(campaign: &Campaign, common: &Common) -> Option<PathBuf> {
    common
        .platform
        .clone()
        .or_else(|| campaign.header.platform.clone())
        .or_else(|| Some(PathBuf::from("trials/hsb-platform.toml")).filter(|p| p.exists()))
}

fn washout_for(common: &Common, platform: Option<&PathBuf>) -> Option<PathBuf> {
    if common.no_washout || platform.is_none() {
        return None;
    }
    common
        .washout
        .clone()
        .or_else(|| Some(common.filters.join("washout-classical.toml")).filter(|p| p.exists()))
}

pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    let (processing_failed, requirement_failed) = run_batch(args)?;
    Ok(exit_code(processing_failed, requirement_failed))
}

/// One line per finished run: on a progress bar when stderr is a terminal, else as
/// `[n/total] line`.
struct Progress {
    total: usize,
    done: Mutex<usize>,
    bar: Option<indicatif::ProgressBar>,
}

impl Progress {
    fn new(total: usize) -> Self {
        let bar = std::io::stderr().is_terminal().then(|| {
            let pb = indicatif::ProgressBar::new(total as u64);
            pb.set_style(
                indicatif::ProgressStyle::with_template(
                    "{bar:40} {pos}/{len} runs {elapsed_precise} {msg}",
                )
                .expect("valid template"),
            );
            pb
        });
        Progress {
            total,
            done: Mutex::new(0),
            bar,
        }
    }

    fn done(&self, rec: &batch::RunRecord) {
        let line = match &rec.status {
            batch::RunStatus::Processed { verdict } => format!("{}: {}", rec.id, verdict.name()),
            batch::RunStatus::Unchanged { verdict } => {
                format!("{}: {} (unchanged, skipped)", rec.id, verdict.name())
            }
            batch::RunStatus::Failed { error } => format!("{}: FAILED: {error}", rec.id),
        };
        let mut n = self.done.lock().expect("not poisoned");
        *n += 1;
        match &self.bar {
            Some(pb) => {
                pb.set_message(line);
                pb.inc(1);
            }
            None => eprintln!("[{}/{}] {line}", *n, self.total),
        }
    }

    fn finish(self) {
        if let Some(pb) = self.bar {
            pb.finish_and_clear();
        }
    }
}

/// Runs the batch; returns whether a run failed processing and whether one failed its
/// requirement.
fn run_batch(args: Args) -> anyhow::Result<(bool, bool)> {
    let campaign = Campaign::from_path(&args.manifest)?;
    let platform = platform_for(&campaign, &args.common);
    let washout = washout_for(&args.common, platform.as_ref());
    let mut process = options(
        args.common.requirements.as_ref(),
        platform.as_ref(),
        &args.common.filters,
        None,
        None,
        None,
        washout.as_ref(),
    )?;
    process.outputs = args.common.outputs.outputs();
    if let Some(j) = args.common.jobs {
        rayon::ThreadPoolBuilder::new()
            .num_threads(j)
            .build_global()
            .ok();
    }
    let opts = BatchOptions {
        process,
        out_dir: args.out.clone(),
        shard: args.shard,
        force: args.force,
    };
    let total = batch::shard_runs(&campaign, args.shard).len()
        + campaign
            .unreadable
            .iter()
            .filter(|u| batch::in_shard(u.index, args.shard))
            .count();
    let progress = Progress::new(total);
    let records = batch::run_campaign(&campaign, &opts, |rec| progress.done(rec));
    progress.finish();
    for r in records.iter().filter(|r| r.failed()) {
        if let batch::RunStatus::Failed { error } = &r.status {
            eprintln!("seakeep: run {} failed: {error}", r.id);
        }
    }
    let processing_failed = records.iter().any(|r| r.failed());
    let requirement_failed = records.iter().any(|r| r.requirement_failed());
    if args.shard.is_none() {
        let result = batch::summarize(&campaign, &args.out, &args.common.filters)?;
        print_result(&result, &args.out);
    } else {
        println!(
            "shard {:?}: {} runs into {}; merge with `seakeep summarize {} --out {}`",
            args.shard.unwrap_or((1, 1)),
            records.len(),
            args.out.display(),
            args.manifest.display(),
            args.out.display()
        );
    }
    Ok((processing_failed, requirement_failed))
}

fn exit_code(processing_failed: bool, requirement_failed: bool) -> ExitCode {
    if processing_failed {
        ExitCode::from(3)
    } else if requirement_failed {
        ExitCode::from(1)
    } else {
        ExitCode::SUCCESS
    }
}

fn print_result(r: &CampaignResult, out: &Path) {
    println!(
        "{}: {} runs, {} processed, {} failed processing, {} exceed the requirement, {} exceed the platform",
        r.name,
        r.runs.len(),
        r.processed,
        r.failed,
        r.requirement_failed,
        r.platform_misfits
    );
    println!("report: {}", out.join("report.pdf").display());
    println!("        {}", out.join("index.html").display());
    println!(
        "tables: {} and summary.json",
        out.join("summary.csv").display()
    );
}

pub fn run_summarize(args: SummarizeArgs) -> anyhow::Result<ExitCode> {
    let campaign = Campaign::from_path(&args.manifest)?;
    let result = batch::summarize(&campaign, &args.out, &args.filters)?;
    print_result(&result, &args.out);
    Ok(exit_code(result.failed > 0, result.requirement_failed > 0))
}

/// The README's main command: the built-in campaign, generated if missing, batched.
pub fn run_demo(args: DemoArgs) -> anyhow::Result<ExitCode> {
    let manifest = args.campaign.join("campaign.toml");
    if !manifest.exists() {
        eprintln!(
            "generating the built-in campaign into {} ...",
            args.campaign.display()
        );
        let opts = seakeep::synth::CampaignOptions {
            out_dir: args.campaign.clone(),
            duration_s: args.duration,
            ..Default::default()
        };
        seakeep::synth::generate_campaign(&opts)?;
    }
    let (processing_failed, _) = run_batch(Args {
        manifest,
        out: args.out,
        shard: None,
        force: false,
        common: Common {
            requirements: None,
            platform: None,
            filters: PathBuf::from("filters"),
            washout: None,
            no_washout: false,
            jobs: None,
            outputs: args.outputs,
        },
    })?;
    // The built-in campaign has exceedances and faults on purpose: only a run that could
    // not be processed makes the demo fail.
    Ok(exit_code(processing_failed, false))
}
