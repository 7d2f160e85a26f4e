//! Subcommands: each file maps arguments onto library calls and prints; no maths here.

mod filter;
mod platform;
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
        Command::Filter(cmd) => filter::run(cmd).map(|()| ExitCode::SUCCESS),
        Command::Platform(args) => platform::run(args),
        Command::Synth(args) => synth::run(args).map(|()| ExitCode::SUCCESS),
        Command::Washout(args) => washout::run(args),
    }
}
