//! The `seakeep` command line: parses, calls the library, prints, picks the exit code.

mod cmd;

use std::process::ExitCode;

fn main() -> ExitCode {
    match cmd::run() {
        Ok(code) => code,
        Err(err) => {
            eprintln!("seakeep: error: {err:#}");
            ExitCode::from(2)
        }
    }
}
