//! The `faultpid` command: simulate, synthesise, evaluate, build FMUs, print configs, benchmark.

mod cli;

/// mimalloc instead of the system allocator: building the synthesis model allocates and frees
/// small matrices per stage on the worker threads, and glibc's malloc/free took a fifth of the
/// engineering synthesis' samples (`docs/benchmarks.md`, "The allocator"). The arithmetic is
/// untouched, so every result is the same to the bit.
#[global_allocator]
static ALLOCATOR: mimalloc::MiMalloc = mimalloc::MiMalloc;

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
