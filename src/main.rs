//! The `graspforge` command: parses the command line ([`cli`]) and turns an error into
//! one line on stderr and exit code 2.

mod cli;

use std::process::ExitCode;

fn main() -> ExitCode {
    // Rust ignores SIGPIPE, which turns `graspforge eval ... | head` into a panic on the
    // next print; a command-line tool should just stop, as other Unix tools do.
    #[cfg(unix)]
    unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_DFL);
    }
    match cli::run() {
        Ok(code) => code,
        Err(err) => {
            eprintln!("error: {err:#}");
            ExitCode::from(2)
        }
    }
}
