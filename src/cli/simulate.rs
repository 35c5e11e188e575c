//! `faultpid simulate`: one closed-loop run, written as trajectory CSV, summary JSON and plots.
//!
//! Everything is computed in memory first; only a complete, successful run writes files, each
//! atomically, so a bad input or a diverging run leaves the output directory as it was.

use super::args::{load_config, parse_fault, parse_joint_values, unsupported_dof};
use anyhow::{Context, Result};
use clap::Args;
use faultpid::config::Config;
use faultpid::faults::FaultSpec;
use faultpid::integrators::{Method, Startup};
use faultpid::output::figures::simulation_figures;
use faultpid::output::{plots, trajectory_csv, write_atomically, write_atomically_with};
use faultpid::report::SimulationSummary;
use indicatif::{ProgressBar, ProgressStyle};
use std::io::IsTerminal;
use std::path::PathBuf;

/// Arguments of `faultpid simulate`.
#[derive(Debug, Args)]
pub struct SimulateArgs {
    /// Config file (TOML); without it the built-in default case (the paper's) is used.
    #[arg(long, value_name = "FILE")]
    config: Option<PathBuf>,
    /// Proportional gains, one per joint: `a,b,c` (as many as the robot has joints).
    #[arg(long, value_name = "A,B,C", allow_hyphen_values = true)]
    kp: Option<String>,
    /// Derivative gains `a,b,c`.
    #[arg(long, value_name = "A,B,C", allow_hyphen_values = true)]
    kd: Option<String>,
    /// Integral gains `a,b,c`.
    #[arg(long, value_name = "A,B,C", allow_hyphen_values = true)]
    ki: Option<String>,
    /// A fault `kind:key=value,…`, repeatable; replaces the config's faults. Kinds: none,
    /// bias (channel, value, onset), drift (channel, rate, onset), gain-drop (channel, rho, onset),
    /// dropout (channel, mode=freeze|zero, start, duration, period, count),
    /// noise (channel, sigma, cutoff, seed, components, onset). Channels: p1..pn, v1..vn, a1..an.
    #[arg(long, value_name = "SPEC")]
    fault: Vec<String>,
    /// A fault table φ(t) in fmpy's input CSV format (columns time, phi_p[1], …); adds to --fault.
    #[arg(long, value_name = "FILE")]
    fault_csv: Option<PathBuf>,
    /// Integration method (overrides the config).
    #[arg(long, value_enum)]
    method: Option<MethodArg>,
    /// AB4 start-up (overrides the config).
    #[arg(long, value_enum)]
    startup: Option<StartupArg>,
    /// Number of steps N (overrides the config).
    #[arg(long, value_name = "N")]
    steps: Option<usize>,
    /// Output directory (created if needed; only a successful run writes into it).
    #[arg(long, value_name = "DIR", default_value = "out/simulate")]
    out: PathBuf,
    /// Skip the PNG/SVG plots.
    #[arg(long)]
    no_plots: bool,
}

#[derive(Debug, Clone, Copy, clap::ValueEnum)]
enum MethodArg {
    Ab4,
    Rk4,
    Sampled,
    SampledDelay,
    Reference,
}

#[derive(Debug, Clone, Copy, clap::ValueEnum)]
enum StartupArg {
    Rk4,
    Ramp,
    Const,
}

/// Apply the command-line overrides to the config and validate the result.
fn effective_config(args: &SimulateArgs) -> Result<Config> {
    let mut config = load_config(args.config.as_deref())?;
    if let Some(kp) = &args.kp {
        config.controller.kp = parse_joint_values(kp, "--kp", config.dof())?;
    }
    if let Some(kd) = &args.kd {
        config.controller.kd = parse_joint_values(kd, "--kd", config.dof())?;
    }
    if let Some(ki) = &args.ki {
        config.controller.ki = parse_joint_values(ki, "--ki", config.dof())?;
    }
    if !args.fault.is_empty() || args.fault_csv.is_some() {
        let mut faults = args
            .fault
            .iter()
            .enumerate()
            .map(|(i, f)| parse_fault(f, i))
            .collect::<Result<Vec<_>>>()?;
        if let Some(path) = &args.fault_csv {
            faults.push(FaultSpec::Table { path: path.clone() });
        }
        config.faults = faults;
    }
    if let Some(m) = args.method {
        config.integrator.method = match m {
            MethodArg::Ab4 => Method::Ab4,
            MethodArg::Rk4 => Method::Rk4,
            MethodArg::Sampled => Method::Sampled,
            MethodArg::SampledDelay => Method::SampledDelay,
            MethodArg::Reference => Method::Reference,
        };
    }
    if let Some(s) = args.startup {
        config.integrator.startup = match s {
            StartupArg::Rk4 => Startup::Rk4,
            StartupArg::Ramp => Startup::Ramp,
            StartupArg::Const => Startup::Const,
        };
    }
    if let Some(n) = args.steps {
        config.horizon.steps = n;
    }
    config.validate()?;
    Ok(config)
}

/// Run `faultpid simulate`.
pub fn run(args: SimulateArgs) -> Result<()> {
    let config = effective_config(&args)?;
    faultpid::with_dof!(config.dof(), N => run_with::<N>(args, &config), else Err(unsupported_dof(config.dof())))
}

/// `faultpid simulate` for an `N`-joint robot.
fn run_with<const N: usize>(args: SimulateArgs, config: &Config) -> Result<()> {
    let case = config.case::<N>();
    let mut faults = config.fault_process::<N>()?;

    let steps = case.grid.steps;
    let show =
        std::io::stderr().is_terminal() && (steps >= 100_000 || case.method == Method::Reference);
    let bar = if show {
        ProgressBar::new(steps as u64 + 1)
    } else {
        ProgressBar::hidden()
    };
    bar.set_style(
        ProgressStyle::with_template("simulating {bar:40} {pos}/{len} steps ({eta})")
            .expect("static template"),
    );
    let every = (steps / 200).max(1);
    let trajectory = case
        .simulate(&mut faults, |i| {
            if i % every == 0 {
                bar.set_position(i as u64);
            }
        })
        .context("simulation failed; no output was written")?;
    bar.finish_and_clear();

    let limits = config.robot_description().joint_limits();
    let summary = SimulationSummary::new(
        &case,
        &trajectory,
        config.integrator.stability_limit,
        &limits,
    );
    let figures =
        (!args.no_plots).then(|| simulation_figures(&case, &trajectory, "faultpid simulate"));

    let dir = args.out;
    std::fs::create_dir_all(&dir).with_context(|| format!("cannot create {}", dir.display()))?;
    write_atomically_with(&dir.join("trajectory.csv"), |w| {
        trajectory_csv::write(w, &case, &trajectory)
    })?;
    let json = serde_json::to_string_pretty(&summary)? + "\n";
    write_atomically(&dir.join("summary.json"), json.as_bytes())?;
    write_atomically(&dir.join("config.toml"), config.to_toml().as_bytes())?;
    let mut written = vec!["trajectory.csv", "summary.json", "config.toml"]
        .into_iter()
        .map(|f| dir.join(f))
        .collect::<Vec<_>>();
    for figure in figures.iter().flatten() {
        written.extend(plots::render(figure, &dir).map_err(|e| anyhow::anyhow!("plot: {e}"))?);
    }

    if summary.stability_guard.fired {
        eprintln!(
            "warning: AB4 stability guard: τ·KD/M reached {:.3} ≥ {} (max per joint {:?}); \
             refine the grid (larger N) or lower KD",
            summary
                .stability_guard
                .max_ratio
                .iter()
                .fold(0.0_f64, |a, &b| a.max(b)),
            summary.stability_guard.limit,
            summary.stability_guard.max_ratio
        );
    }
    for v in &summary.limit_violations {
        eprintln!("warning: limit violated: {v}");
    }
    println!(
        "J = {:.6}  (state {:.6}, control {:.6}, fault energy {:.6}, mu {}, terminal {:.6})",
        summary.cost.total,
        summary.cost.state,
        summary.cost.control,
        summary.cost.fault_energy,
        summary.cost.mu,
        summary.cost.terminal
    );
    println!(
        "integrator {} (start-up {}), tau = {} s, N = {}",
        summary.integrator.method,
        summary.integrator.startup,
        summary.integrator.tau,
        summary.integrator.steps
    );
    let settling: Vec<String> = summary
        .performance
        .settling_time_2pct
        .iter()
        .map(|s| s.map_or("not settled".to_string(), |t| format!("{t:.3} s")))
        .collect();
    println!("final error  {:?}", summary.performance.final_error);
    println!("settling 2 % {settling:?}");
    println!("peak torque  {:?}", summary.performance.peak_torque);
    for path in written {
        println!("wrote {}", path.display());
    }
    Ok(())
}
