//! The `seakeep` command line: parses, calls the library, prints, picks the exit code.

mod cmd;

use std::process::ExitCode;

fn main() -> ExitCode {
    reset_sigpipe();
    match cmd::run() {
        Ok(code) => code,
        Err(err) => {
            eprintln!("seakeep: error: {}", one_line(&err));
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

/// The error and its causes on one line, `: `-separated, leaving out a cause whose text
/// the message before it already ends with (library errors that name their OS error).
fn one_line(err: &anyhow::Error) -> String {
    let mut line = String::new();
    for cause in err.chain() {
        let text = cause.to_string();
        if !line.ends_with(&text) {
            if !line.is_empty() {
                line.push_str(": ");
            }
            line.push_str(&text);
        }
    }
    line
}
