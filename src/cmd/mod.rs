//! Subcommands: each file maps arguments onto library calls and prints; no maths here.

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
enum Command {}

/// Parses the command line and runs the subcommand.
pub fn run() -> anyhow::Result<ExitCode> {
    let cli = Cli::parse();
    match cli.command {}
}
