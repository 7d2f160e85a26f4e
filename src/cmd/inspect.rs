//! `seakeep inspect FILE`: what a log holds (columns or topics, schemas, counts, rates,
//! time spans, gaps).

use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::Context;
use seakeep::ingest::inspect::inspect;

/// Arguments of `seakeep inspect`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The log file (CSV, MCAP or NMEA).
    file: PathBuf,
    /// CSV delimiter (one character; `\t` for tab).
    #[arg(long, default_value = ",")]
    delimiter: String,
    /// Print JSON instead of text.
    #[arg(long)]
    json: bool,
}

/// Runs the subcommand.
pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    let delimiter = match args.delimiter.as_str() {
        "\\t" => b'\t',
        d if d.len() == 1 => d.as_bytes()[0],
        d => anyhow::bail!("--delimiter `{d}` is not one character; hint: write `,`, `;` or `\\t`"),
    };
    let report = inspect(&args.file, delimiter)?;
    if args.json {
        println!(
            "{}",
            serde_json::to_string_pretty(&report).context("serializing the inspection")?
        );
    } else {
        print!("{report}");
    }
    Ok(ExitCode::SUCCESS)
}
