//! Subcommands: each file maps arguments onto library calls and prints; no maths here.

mod synth;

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
    /// Generate the built-in synthetic campaign (40 runs with truth) or one run.
    Synth(synth::SynthArgs),
}

/// Parses the command line and runs the subcommand.
pub fn run() -> anyhow::Result<ExitCode> {
    let cli = Cli::parse();
    match cli.command {
        Command::Synth(args) => synth::run(args).map(|()| ExitCode::SUCCESS),
    }
}
