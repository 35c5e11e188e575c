//! Command-line interface: argument definitions and dispatch. Each subcommand lives in its own file.

mod args;
mod bench;
mod bench_synth;
mod config_cmd;
mod evaluate;
mod fmu;
mod fmu_reference;
mod fmu_score;
mod fmu_tune;
mod robot;
mod simulate;
mod synthesis_out;
mod synthesize;

use clap::{Parser, Subcommand};
use std::process::ExitCode;

/// Robust PID tuning for robot manipulators with sensor faults.
#[derive(Debug, Parser)]
#[command(name = "faultpid", version, about, long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Simulate the closed loop (default: the paper's robot, K0, no fault) and write CSV, JSON, plots.
    Simulate(simulate::SimulateArgs),
    /// Print or check configuration files.
    Config(config_cmd::ConfigArgs),
    /// Time the closed-loop simulation and the bare right-hand side (`bench synth`: the synthesis).
    Bench(bench::BenchArgs),
    /// Build the FMI 2.0 FMUs (robot plant, fault-aware PID), or compute their Rust references.
    Fmu(fmu::FmuArgs),
    /// The min–max synthesis (bisection on μ, or one game at --mu): gains, worst-case faults, report.
    Synthesize(synthesize::SynthesizeArgs),
    /// Worst-case analysis of given gains: V_μ(k) (or "not concave"), μ*(k), settling, peak torque.
    Evaluate(evaluate::EvaluateArgs),
    /// Show the robot model: joints, bodies, M(q), C(q,q')q' + g(q), g(q), q'' at a state.
    Robot(robot::RobotArgs),
}

/// Parse the command line, run, and map errors to a non-zero exit code with a message on stderr.
pub fn run() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Simulate(a) => simulate::run(a),
        Command::Config(a) => config_cmd::run(a),
        Command::Bench(a) => bench::run(a),
        Command::Fmu(a) => fmu::run(a),
        Command::Synthesize(a) => synthesize::run(a),
        Command::Evaluate(a) => evaluate::run(a),
        Command::Robot(a) => robot::run(a),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::FAILURE
        }
    }
}
