//! The `faultpid` command: simulate, synthesise, evaluate, build FMUs, print configs, benchmark.

mod cli;

fn main() -> std::process::ExitCode {
    restore_default_sigpipe();
    cli::run()
}

/// Let a closed pipe end the process quietly (`faultpid simulate | head`), as Unix tools do.
///
/// Rust ignores SIGPIPE, which turns a write to a closed pipe into a panic in `println!`; with the
/// default disposition the process simply ends when the reader goes away.
fn restore_default_sigpipe() {
    #[cfg(unix)]
    // SAFETY: called first thing in `main`, before any thread exists; SIG_DFL is a valid handler.
    unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_DFL);
    }
}
