//! Subcommands: each file maps arguments onto library calls and prints; no maths here.

mod ingest;
mod inspect;

use std::process::ExitCode;

use clap::{Parser, Subcommand};

/// Sea-trial logs of high-speed boats to motion-simulator requirements.
#[derive(Debug, Parser)]
#[command(name = "seakeep", version, about)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// List what a log file holds: columns or topics, schemas, counts, rates, spans, gaps.
    Inspect(inspect::Args),
    /// Read a trial's logs into the canonical frame and write it (Parquet or CSV).
    Ingest(ingest::Args),
}

/// Parses the command line and runs the subcommand.
pub fn run() -> anyhow::Result<ExitCode> {
    let cli = Cli::parse();
    match cli.command {
        Command::Inspect(args) => inspect::run(args),
        Command::Ingest(args) => ingest::run(args),
    }
}
