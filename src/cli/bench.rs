//! `faultpid bench`: ns per closed-loop step against the bare cost of one right-hand side.
//!
//! A benchmark, not a test: it prints figures and asserts nothing about time.

use anyhow::{Result, bail};
use clap::Args;
use faultpid::closed_loop::LoopState;
use faultpid::config::Config;
use faultpid::faults::{FaultProcess, FaultVector};
use faultpid::integrators::{FixedStep, Method, Startup, integrate_fixed};
use faultpid::simulation::GainedLoop;
use std::hint::black_box;
use std::time::Instant;

/// What to benchmark.
#[derive(Debug, Clone, Copy, clap::ValueEnum)]
pub enum BenchTarget {
    /// The synthesis: time per exact Newton iteration at N = 500 … 8000, and the default case
    /// end to end; with `--config`, that robot's Newton iteration and stage-derivative costs.
    Synth,
}

/// Arguments of `faultpid bench`.
#[derive(Debug, Args)]
pub struct BenchArgs {
    /// `synth` for the synthesis benchmark; without it, the simulation benchmark.
    #[arg(value_enum)]
    target: Option<BenchTarget>,
    /// Number of steps of the simulated horizon.
    #[arg(long, default_value_t = 2000)]
    steps: usize,
    /// Timed repetitions (the median is reported).
    #[arg(long, default_value_t = 200)]
    repeat: usize,
    /// Config file of the robot and case to time (default: the paper's case). With `--scaling`,
    /// repeat it for each robot of the table.
    #[arg(long, value_name = "FILE")]
    config: Vec<std::path::PathBuf>,
    /// `bench synth`: the scaling table instead — µs per stage of one exact Newton iteration
    /// (model, Riccati) for each `--config` robot at N = 500 … 8000.
    #[arg(long)]
    scaling: bool,
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

/// Run `faultpid bench`.
pub fn run(args: BenchArgs) -> Result<()> {
    if args.config.len() > 1 && !args.scaling {
        bail!("--config is given more than once: only `bench synth --scaling` takes several");
    }
    if args.scaling && !matches!(args.target, Some(BenchTarget::Synth)) {
        bail!("--scaling is an option of `bench synth`");
    }
    if let Some(BenchTarget::Synth) = args.target {
        let configs = args
            .config
            .iter()
            .map(|path| super::args::load_config(Some(path)))
            .collect::<Result<Vec<_>>>()?;
        if args.scaling {
            return super::bench_synth::run_scaling(&configs);
        }
        return super::bench_synth::run(configs.first());
    }
    let mut config = super::args::load_config(args.config.first().map(|p| p.as_path()))?;
    config.horizon.steps = args.steps;
    config.validate()?;
    faultpid::with_dof!(config.dof(), N => run_with::<N>(&args, &config), else Err(super::args::unsupported_dof(config.dof())))
}

/// The robot a benchmark runs: its URDF file, or the paper's robot.
pub(super) fn robot_label(config: &Config) -> String {
    config
        .robot
        .urdf
        .as_ref()
        .map_or("the paper's cylindrical robot".to_string(), |p| {
            p.display().to_string()
        })
}

/// The simulation benchmark for an `N`-joint robot.
fn run_with<const N: usize>(args: &BenchArgs, config: &Config) -> Result<()> {
    let repeat = args.repeat.max(3);
    println!("robot: {} ({N} joints)", robot_label(config));

    // Bare right-hand side: evaluated along the nominal trajectory's states.
    let case = config.case::<N>();
    let trajectory = case.simulate(&mut FaultProcess::none(), |_| {})?;
    let states: Vec<LoopState<f64, N>> = trajectory.states.clone();
    let phi = FaultVector::<f64, N>::zeros();
    let rhs_ns = median(
        (0..repeat)
            .map(|_| {
                let start = Instant::now();
                let mut acc = LoopState::<f64, N>::zeros();
                for x in &states {
                    acc += case.closed_loop.rhs(black_box(x), &case.gains, &phi);
                }
                black_box(acc);
                start.elapsed().as_nanos() as f64 / states.len() as f64
            })
            .collect(),
    );

    // Bare f as a dependent chain: x ← x + τ·f(x) (explicit Euler, the cheapest 1-f integrator),
    // the latency floor of any explicit method that evaluates f once per step.
    let tau = case.grid.tau();
    let x0 = case.initial_state();
    let chain_ns = median(
        (0..repeat)
            .map(|_| {
                let start = Instant::now();
                let mut x = x0;
                for _ in 0..args.steps {
                    x += case.closed_loop.rhs(black_box(&x), &case.gains, &phi) * tau;
                }
                black_box(x);
                start.elapsed().as_nanos() as f64 / args.steps as f64
            })
            .collect(),
    );

    println!(
        "closed-loop simulation, default case, N = {}, median of {repeat} runs",
        args.steps
    );
    println!("{:<34} {:>10} {:>12}", "", "ns/step", "× bare f");
    println!(
        "{:<34} {:>10.1} {:>12}",
        "bare f, independent evaluations", rhs_ns, "-"
    );
    println!(
        "{:<34} {:>10.1} {:>12}",
        "bare f, dependent chain (Euler)", chain_ns, "1.00"
    );
    let system = GainedLoop {
        closed_loop: &case.closed_loop,
        gains: case.gains,
    };
    for (scheme, label, evals) in [
        (FixedStep::Ab4(Startup::Rk4), "AB4 step (rk4 start-up)", 1),
        (FixedStep::Rk4, "RK4 step", 4),
        (FixedStep::Sampled, "sampled step (RK4, held PID)", 4),
    ] {
        let mut times = Vec::with_capacity(repeat);
        for _ in 0..repeat {
            let start = Instant::now();
            let run = integrate_fixed(
                &system,
                x0,
                case.grid,
                scheme,
                |_, _, _| phi,
                |_, _, x, _| {
                    black_box(x);
                },
            );
            if let Err(e) = run {
                anyhow::bail!(
                    "{label}: the nominal loop diverged ({e:?}) at τ = {} s",
                    case.grid.tau()
                );
            }
            times.push(start.elapsed().as_nanos() as f64 / args.steps as f64);
        }
        let per_step = median(times);
        println!(
            "{:<34} {:>10.1} {:>12.2}   ({evals} f per step)",
            label,
            per_step,
            per_step / chain_ns
        );
    }
    for (method, label) in [
        (Method::Ab4, "simulate, AB4, trajectory kept"),
        (Method::Rk4, "simulate, RK4, trajectory kept"),
        (Method::Sampled, "simulate, sampled, trajectory kept"),
    ] {
        let mut c = config.clone();
        c.integrator.method = method;
        let case = c.case::<N>();
        let per_step = median(
            (0..repeat)
                .map(|_| {
                    let start = Instant::now();
                    let t = case
                        .simulate(&mut FaultProcess::none(), |_| {})
                        .expect("the nominal case did not diverge above");
                    black_box(&t);
                    start.elapsed().as_nanos() as f64 / args.steps as f64
                })
                .collect(),
        );
        println!(
            "{:<34} {:>10.1} {:>12.2}",
            label,
            per_step,
            per_step / chain_ns
        );
    }
    println!(
        "(\"simulate\" includes fault sampling and allocating and filling the N+1-point trajectory)"
    );
    Ok(())
}
