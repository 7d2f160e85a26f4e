//! The `seakeep` command line: parses, calls the library, prints, picks the exit code.

mod cmd;

use std::process::ExitCode;

fn main() -> ExitCode {
    reset_sigpipe();
    match cmd::run() {
        Ok(code) => code,
        Err(err) => {
            eprintln!("seakeep: error: {err:#}");
            ExitCode::from(2)
        }
    }
}

/// `seakeep ... | head` must end quietly, as other Unix tools do, instead of panicking in
/// `println!` on a closed pipe: Rust ignores SIGPIPE by default, so restore its default.
fn reset_sigpipe() {
    #[cfg(unix)]
    // SAFETY: called first thing in main, before any thread exists; SIG_DFL is a valid handler.
    unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_DFL);
    }
}
