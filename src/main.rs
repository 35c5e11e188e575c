//! The `faultpid` command: simulate the fault-aware closed loop, print the default config, benchmark.

mod cli;

fn main() -> std::process::ExitCode {
    cli::run()
}
