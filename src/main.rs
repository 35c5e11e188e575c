//! The `faultpid` command: simulate, synthesise, evaluate, build FMUs, print configs, benchmark.

mod cli;

/// mimalloc instead of the system allocator: building the synthesis model allocates and frees
/// small matrices per stage on the worker threads, and glibc's malloc/free took a fifth of the
/// engineering synthesis' samples (`docs/benchmarks.md`, "The allocator"). The arithmetic is
/// untouched, so every result is the same to the bit.
#[global_allocator]
static ALLOCATOR: mimalloc::MiMalloc = mimalloc::MiMalloc;

/// mimalloc's option numbers the bindings do not name, read from its header by `build.rs`.
mod mimalloc_options {
    include!(concat!(env!("OUT_DIR"), "/mimalloc_options.rs"));
}

fn main() -> std::process::ExitCode {
    restore_default_sigpipe();
    keep_freed_memory();
    ordinary_pages();
    cli::run()
}

/// Keep the memory the synthesis frees for its next model instead of returning it to the OS:
/// each model build frees tens of megabytes of stage matrices and the next one allocates them
/// again, and by default mimalloc decommits freed pages after a short delay, so every build paid
/// for fresh, zeroed pages (115 000–171 000 page faults, a tenth of the engineering synthesis'
/// wall time; `docs/benchmarks.md`, "The allocator keeps what it frees"). The peak resident
/// memory rose by a few per cent (191 → 196–208 MB for that synthesis).
fn keep_freed_memory() {
    // SAFETY: sets one of mimalloc's options (its index read from mimalloc.h at build time) to a
    // documented value (−1: never purge), before any thread allocates; mimalloc reads it when it
    // considers a purge.
    unsafe {
        libmimalloc_sys::mi_option_set(mimalloc_options::PURGE_DELAY, -1);
    }
}

/// Take memory in ordinary pages, not transparent huge pages, unless `FAULTPID_HUGE_PAGES=1`.
/// The first touch of a fresh 2 MB page can stall in the kernel (compaction, zeroing, a
/// hypervisor backing it): on the project's 2-core VM the engineering synthesis spent 1.6–2.2 s of
/// system time so against 0.2 s with 4 KiB pages, and ended 0.6–0.9 s sooner with them, although
/// its builds run 5–10 % slower once their memory is resident (more TLB misses;
/// `docs/benchmarks.md`, "Ordinary pages, and stage matrices without wasted zeroing"). Where
/// fresh huge pages are cheap (a machine with free, unfragmented memory) `FAULTPID_HUGE_PAGES=1`
/// keeps them. mimalloc has already asked for huge pages on its first arena before `main` (its
/// `allow_thp` option is read at start-up), so this is the process-wide switch mimalloc itself
/// uses for that option: it applies to the mappings that exist as well, and child processes
/// inherit it.
fn ordinary_pages() {
    if std::env::var_os("FAULTPID_HUGE_PAGES").is_some_and(|v| v == "1") {
        return;
    }
    #[cfg(target_os = "linux")]
    // SAFETY: prctl with PR_SET_THP_DISABLE takes one integer argument (1: disable) and the
    // rest zero; it changes only how the kernel backs this process' anonymous memory.
    unsafe {
        libc::prctl(libc::PR_SET_THP_DISABLE, 1, 0, 0, 0);
    }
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
