//! `seakeep ingest TRIAL.toml --output OUT.{parquet|csv}`: the canonical frame of a trial,
//! and its quality report with `--quality` (JSON with `--json`).

use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::Context;
use seakeep::ingest::{TrialSpec, load, write_frame};

/// Arguments of `seakeep ingest`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The trial description.
    trial: PathBuf,
    /// Where to write the frame (`.parquet` or `.csv`).
    #[arg(long, short)]
    output: Option<PathBuf>,
    /// Print the quality report.
    #[arg(long)]
    quality: bool,
    /// Print the quality report as JSON (implies --quality).
    #[arg(long)]
    json: bool,
}

/// Runs the subcommand. Exits 0 when the frame was made, even when the report has errors:
/// they are findings of the data, shown with `--quality`; a summary goes to stderr.
pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    let spec = TrialSpec::from_path(&args.trial)?;
    let mut trial = load(&spec)?;
    if let Some(out) = &args.output {
        write_frame(&mut trial.frame, out)?;
    }
    let q = &trial.quality;
    if args.json {
        println!(
            "{}",
            serde_json::to_string_pretty(q).context("serializing the quality report")?
        );
    } else if args.quality {
        print!("{q}");
    }
    eprintln!(
        "seakeep: {}: {} samples at {:.3} Hz, {} channels; {} errors, {} warnings{}",
        spec.id,
        q.samples,
        q.fs_hz,
        trial.channel_names().len(),
        q.errors(),
        q.warnings(),
        args.output
            .as_ref()
            .map(|o| format!("; wrote {}", o.display()))
            .unwrap_or_default()
    );
    Ok(ExitCode::SUCCESS)
}
