//! Helpers shared by the integration-test modules.

use std::process::{Command, Output};

/// Runs the `seakeep` binary with `args` from the package root (where `filters/` and
/// `trials/` are) and returns what it did.
pub fn seakeep(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_seakeep"))
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .expect("the binary runs")
}
