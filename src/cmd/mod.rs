//! Subcommands: each file maps arguments onto library calls and prints; no maths here.

mod batch;
mod export;
mod filter;
mod ingest;
mod inspect;
mod platform;
mod process;
mod synth;
mod washout;

use std::process::ExitCode;

use clap::{Parser, Subcommand};

/// Sea-trial logs of high-speed boats to motion-simulator requirements.
#[derive(Debug, Parser)]
#[command(name = "seakeep", version, about, long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// List what a log file holds: columns or topics, schemas, counts, rates, spans, gaps.
    Inspect(inspect::Args),
    /// One trial through the whole chain: series.parquet, replay.mcap, summary.json.
    Process(process::Args),
    /// A campaign in parallel, and its report (summary.csv/json, report.pdf, index.html).
    Batch(batch::Args),
    /// Merge the runs of a sharded campaign into its report.
    Summarize(batch::SummarizeArgs),
    /// The built-in demo: generate the synthetic campaign if missing, batch it.
    Demo(batch::DemoArgs),
    /// Write series.parquet and replay.mcap for runs already processed.
    Export(export::Args),
    /// Read a trial's logs into the canonical frame and write it (Parquet or CSV).
    Ingest(ingest::Args),
    /// Design, apply and inspect the filters of the DSP layer.
    #[command(subcommand)]
    Filter(filter::FilterCmd),
    /// The motion platform: kinematics, inverse dynamics, workspace.
    #[command(subcommand)]
    Platform(platform::Args),
    /// Generate the built-in synthetic campaign (40 runs with truth) or one run.
    Synth(synth::SynthArgs),
    /// Motion cueing: does a trajectory fit the platform raw, or only washed out?
    Washout(washout::Args),
}

/// Parses the command line and runs the subcommand; the exit code is chosen here.
pub fn run() -> anyhow::Result<ExitCode> {
    let cli = Cli::parse();
    match cli.command {
        Command::Inspect(args) => inspect::run(args),
        Command::Process(args) => process::run(args),
        Command::Batch(args) => batch::run(args),
        Command::Summarize(args) => batch::run_summarize(args),
        Command::Demo(args) => batch::run_demo(args),
        Command::Export(args) => export::run(args),
        Command::Ingest(args) => ingest::run(args),
        Command::Filter(cmd) => filter::run(cmd).map(|()| ExitCode::SUCCESS),
        Command::Platform(args) => platform::run(args),
        Command::Synth(args) => synth::run(args).map(|()| ExitCode::SUCCESS),
        Command::Washout(args) => washout::run(args),
    }
}
