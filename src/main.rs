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
    quiet_vulkan_loader();
    match cli::run() {
        Ok(code) => code,
        Err(err) => {
            eprintln!("error: {err:#}");
            ExitCode::from(2)
        }
    }
}

/// Mesa's Vulkan drivers print four `error: XDG_RUNTIME_DIR is invalid or not set`
/// lines when that variable is unset (a container, a cron job, ssh without a login
/// session); the first thing a user would see reads like a failure. When it is unset,
/// it is pointed at a private folder (mode 0700, owned by this user) in the temporary
/// directory, before anything starts a thread or creates an instance.
fn quiet_vulkan_loader() {
    #[cfg(unix)]
    {
        use std::os::unix::fs::{DirBuilderExt, MetadataExt};
        if std::env::var_os("XDG_RUNTIME_DIR").is_some_and(|v| !v.is_empty()) {
            return;
        }
        // SAFETY: getuid has no preconditions.
        let uid = unsafe { libc::getuid() };
        let dir = std::env::temp_dir().join(format!("graspforge-runtime-{uid}"));
        let _ = std::fs::DirBuilder::new().mode(0o700).create(&dir);
        let ours = std::fs::symlink_metadata(&dir).is_ok_and(|m| m.is_dir() && m.uid() == uid && m.mode() & 0o077 == 0);
        if ours {
            // SAFETY: main has not started any thread yet, so nothing reads the
            // environment concurrently.
            unsafe { std::env::set_var("XDG_RUNTIME_DIR", &dir) };
        }
    }
}
