//! `seakeep export RUN_DIR...`: `series.parquet` and `replay.mcap` for runs already
//! processed, without reprocessing (`seakeep::batch::export`).

use std::path::PathBuf;
use std::process::ExitCode;

use seakeep::batch::export::{ExportOptions, export_run};
use seakeep::platform::Platform;

/// Options of `seakeep export`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Run directories (`OUT/runs/ID`, or the `--out` of `seakeep process`).
    #[arg(required = true)]
    pub runs: Vec<PathBuf>,
    /// Platform file for the 3D scene (default: the one the summary names).
    #[arg(long)]
    pub platform: Option<PathBuf>,
    /// Write only `series.parquet` (from the CSV files of `--series csv`).
    #[arg(long)]
    pub no_replay: bool,
}

pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    let opts = ExportOptions {
        platform: args
            .platform
            .as_deref()
            .map(Platform::from_file)
            .transpose()?,
        no_replay: args.no_replay,
    };
    for dir in &args.runs {
        let done = export_run(dir, &opts)?;
        for w in &done.warnings {
            eprintln!("warning: {}: {w}", dir.display());
        }
        if let Some(p) = &done.parquet {
            println!("{}", p.display());
        }
        if let Some((p, counts)) = &done.replay {
            let total: usize = counts.iter().sum();
            println!("{} ({total} messages)", p.display());
        }
    }
    Ok(ExitCode::SUCCESS)
}
