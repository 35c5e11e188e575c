//! `faultpid fmu reference`: what an FMU experiment should produce, computed with the core
//! library alone (no FMU code), so the FMUs can be checked against it from fmpy.
//!
//! Schemes (all read inputs from an fmpy input CSV and sample it as fmpy's masters do —
//! linear, held outside the table, the value after a step at a repeated time):
//!
//! * `plant-ab4` — the plant alone under co-simulation: inputs sampled at each communication
//!   point `t_k = k·H` and held; the core's AB4 (RK4 start-up) with `H/n` steps, `H = n·h`.
//! * `plant-rk4` — the same with the plant FMU's `integrator = 2`: every internal step is one
//!   classical RK4 step of the core (`integrators::rk4::step`) with the inputs held; `H = n·h`
//!   takes `n` steps of `H/n`, any other `H` takes `⌊H/h⌋` steps of `h` and one of the remainder
//!   (the plant FMU's step rule, so here `H` need not be a multiple of `h`).
//! * `plant-exact` — the plant alone, inputs held between communication points, integrated by
//!   the core's adaptive reference (DOP853, rtol = atol = 1e-12): what model exchange under a
//!   tight-tolerance solver converges to.
//! * `cosim` — plant + PID coupled as `scripts/fmu_cosim.py` couples the FMUs: at `t_k` set the
//!   faults, read the plant's readings, feed them to the PID, read `u` (direct feedthrough),
//!   feed it to the plant, then step both by `H` with inputs held (plant: AB4; PID: the exact
//!   integral `ups += H·(q_meas − q_ref)`).
//! * `cosim-rk4` — the same loop with the plant's `integrator = 2` (RK4 with held inputs, as in
//!   `plant-rk4`): the sampled-data loop.

use super::args::load_config;
use anyhow::{Context, Result, anyhow, bail};
use clap::{Args, ValueEnum};
use faultpid::closed_loop::ClosedLoop;
use faultpid::config::{Config, vector};
use faultpid::controller::FaultAwarePid;
use faultpid::faults::table::interpolate;
use faultpid::faults::{FaultChannels, FaultVector};
use faultpid::integrators::ab4::Ab4;
use faultpid::integrators::reference::{ContinuousSystem, Tolerances, integrate_between};
use faultpid::integrators::{Startup, StepSplit, StepSystem, rk4};
use faultpid::output::{format_f64, write_atomically_with};
use faultpid::robot::{Manipulator, Robot};
use nalgebra::{SMatrix, SVector};
use std::path::PathBuf;

/// Arguments of `faultpid fmu reference`.
#[derive(Debug, Args)]
pub struct ReferenceArgs {
    /// Which experiment.
    #[arg(long, value_enum)]
    scheme: Scheme,
    /// Input CSV (fmpy format: time, u[1..3], phi_p[1..3], phi_v[1..3], phi_a[1..3]; missing
    /// columns are 0; `cosim` takes only phi columns).
    #[arg(long, value_name = "FILE")]
    input: Option<PathBuf>,
    /// Config (TOML) for robot, channels, initial state, gains, set-point (default: the paper's).
    #[arg(long, value_name = "FILE")]
    config: Option<PathBuf>,
    /// Stop time [s].
    #[arg(long, default_value_t = 2.0)]
    stop: f64,
    /// Communication step H [s].
    #[arg(long, default_value_t = 1e-3)]
    step: f64,
    /// Internal step h [s] of the plant (AB4 or RK4; default: the FMU's default, 1e-3).
    #[arg(long)]
    h: Option<f64>,
    /// Output CSV.
    #[arg(long, value_name = "FILE")]
    out: PathBuf,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
enum Scheme {
    PlantAb4,
    PlantRk4,
    PlantExact,
    Cosim,
    CosimRk4,
}

/// The plant FMU's co-simulation integrator (its parameter `integrator`: 1 = AB4, 2 = RK4).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum PlantIntegrator {
    Ab4,
    Rk4,
}

/// Input signals by name, interpolated like fmpy's `Input`.
struct InputTable {
    times: Vec<f64>,
    columns: Vec<(String, Vec<f64>)>,
}

impl InputTable {
    fn empty() -> Self {
        InputTable {
            times: vec![0.0],
            columns: Vec::new(),
        }
    }

    fn read(path: &std::path::Path, allowed: &[String]) -> Result<Self> {
        let mut reader = csv::ReaderBuilder::new()
            .trim(csv::Trim::All)
            .from_path(path)
            .with_context(|| format!("cannot read {}", path.display()))?;
        let names: Vec<String> = reader
            .headers()?
            .iter()
            .map(|h| h.trim_matches('"').to_string())
            .collect();
        if names.first().map(String::as_str) != Some("time") {
            bail!("{}: the first column must be `time`", path.display());
        }
        for n in &names[1..] {
            if !allowed.contains(n) {
                bail!(
                    "{}: unknown column `{n}` (allowed: {})",
                    path.display(),
                    allowed.join(", ")
                );
            }
        }
        let mut times = Vec::new();
        let mut columns: Vec<(String, Vec<f64>)> =
            names[1..].iter().map(|n| (n.clone(), Vec::new())).collect();
        for (row, record) in reader.records().enumerate() {
            let record = record?;
            for (i, field) in record.iter().enumerate() {
                let v: f64 = field.parse().map_err(|_| {
                    anyhow!(
                        "{}, line {}: `{field}` is not a number",
                        path.display(),
                        row + 2
                    )
                })?;
                if i == 0 {
                    times.push(v);
                } else {
                    columns[i - 1].1.push(v);
                }
            }
        }
        if times.is_empty() || times.windows(2).any(|w| w[1] < w[0]) {
            bail!("{}: needs rows with non-decreasing time", path.display());
        }
        Ok(InputTable { times, columns })
    }

    fn value(&self, name: &str, t: f64) -> f64 {
        self.columns
            .iter()
            .find(|(n, _)| n == name)
            .map_or(0.0, |(_, v)| interpolate(&self.times, v, t))
    }

    fn vec3<const N: usize>(&self, prefix: &str, t: f64) -> SVector<f64, N> {
        SVector::<f64, N>::from_fn(|j, _| self.value(&format!("{prefix}[{}]", j + 1), t))
    }

    fn faults<const N: usize>(&self, t: f64) -> FaultVector<f64, N> {
        FaultVector::<f64, N>::from_columns(&[
            self.vec3("phi_p", t),
            self.vec3("phi_v", t),
            self.vec3("phi_a", t),
        ])
    }
}

/// The plant alone: state `[q, q']`, inputs `(u, φ)` held.
struct PlantSystem<const N: usize> {
    robot: Robot<N>,
    channels: FaultChannels<N>,
}

type Input<const N: usize> = (SVector<f64, N>, FaultVector<f64, N>);

impl<const N: usize> StepSystem<N, 2> for PlantSystem<N> {
    type Input = Input<N>;
    fn derivative(&self, x: &SMatrix<f64, N, 2>, (u, phi): &Input<N>) -> SMatrix<f64, N, 2> {
        let q = x.column(0).into_owned();
        let qdot = x.column(1).into_owned();
        let applied = u + self.channels.actuator_fault(phi);
        SMatrix::<f64, N, 2>::from_columns(&[
            qdot,
            self.robot.forward_dynamics(&q, &qdot, &applied),
        ])
    }
}

struct Held<'a, const N: usize> {
    plant: &'a PlantSystem<N>,
    input: Input<N>,
}

impl<const N: usize> ContinuousSystem<N, 2> for Held<'_, N> {
    fn derivative(&self, _t: f64, x: &SMatrix<f64, N, 2>) -> SMatrix<f64, N, 2> {
        self.plant.derivative(x, &self.input)
    }
}

fn names(prefixes: &[&str], n: usize) -> Vec<String> {
    prefixes
        .iter()
        .flat_map(|p| (1..=n).map(move |j| format!("{p}[{j}]")))
        .collect()
}

/// Run `faultpid fmu reference`.
pub fn run(args: ReferenceArgs) -> Result<()> {
    let config = load_config(args.config.as_deref())?;
    faultpid::with_dof!(config.dof(), N => run_with::<N>(&args, &config), else Err(super::args::unsupported_dof(config.dof())))
}

/// `faultpid fmu reference` for an `N`-joint robot.
fn run_with<const N: usize>(args: &ReferenceArgs, config: &Config) -> Result<()> {
    let config = config.clone();
    if !(args.step > 0.0 && args.stop > 0.0) {
        bail!("--step and --stop must be > 0");
    }
    let steps = (args.stop / args.step).round();
    if (steps * args.step - args.stop).abs() > 1e-9 * args.stop {
        bail!(
            "--stop {} is not a multiple of --step {}",
            args.stop,
            args.step
        );
    }
    let h = args.h.unwrap_or(config.case::<N>().grid.tau());
    if !(h.is_finite() && h > 0.0 && args.step / h <= 1e9) {
        bail!(
            "--h must be > 0 and --step at most 1e9 internal steps (H = {}, h = {h})",
            args.step
        );
    }
    let cosim_scheme = matches!(args.scheme, Scheme::Cosim | Scheme::CosimRk4);
    let allowed = match args.scheme {
        Scheme::Cosim | Scheme::CosimRk4 => names(&["phi_p", "phi_v", "phi_a"], N),
        _ => names(&["u", "phi_p", "phi_v", "phi_a"], N),
    };
    let table = match &args.input {
        Some(p) => InputTable::read(p, &allowed)?,
        None => InputTable::empty(),
    };
    let rows = match args.scheme {
        Scheme::PlantAb4 => plant_ab4::<N>(&config, &table, args.step, h, steps as usize)?,
        Scheme::PlantRk4 => plant_rk4::<N>(&config, &table, args.step, h, steps as usize),
        Scheme::PlantExact => plant_exact::<N>(&config, &table, args.step, steps as usize)?,
        Scheme::Cosim => cosim::<N>(
            &config,
            &table,
            args.step,
            h,
            steps as usize,
            PlantIntegrator::Ab4,
        )?,
        Scheme::CosimRk4 => cosim::<N>(
            &config,
            &table,
            args.step,
            h,
            steps as usize,
            PlantIntegrator::Rk4,
        )?,
    };
    let mut header = vec!["time".to_string()];
    header.extend(names(&["q", "qdot", "q_meas", "qdot_meas"], N));
    if cosim_scheme {
        header.extend(names(&["u", "ups"], N));
    }
    write_atomically_with(&args.out, |w| {
        writeln!(w, "{}", header.join(","))?;
        for row in &rows {
            let line: Vec<String> = row.iter().map(|v| format_f64(*v)).collect();
            writeln!(w, "{}", line.join(","))?;
        }
        Ok(())
    })
    .with_context(|| format!("cannot write {}", args.out.display()))?;
    println!("wrote {} ({} rows)", args.out.display(), rows.len());
    Ok(())
}

fn plant<const N: usize>(config: &Config) -> PlantSystem<N> {
    PlantSystem {
        robot: config.robot(),
        channels: config.fault_channels(),
    }
}

fn row<const N: usize>(
    t: f64,
    x: &SMatrix<f64, N, 2>,
    channels: &FaultChannels<N>,
    phi: &FaultVector<f64, N>,
) -> Vec<f64> {
    let q = x.column(0).into_owned();
    let qdot = x.column(1).into_owned();
    let mut r = vec![t];
    r.extend(q.iter());
    r.extend(qdot.iter());
    r.extend(channels.measured_position(&q, phi).iter());
    r.extend(channels.measured_velocity(&qdot, phi).iter());
    r
}

fn internal_steps(step: f64, h: f64) -> Result<usize> {
    let split = StepSplit::of(step, h);
    if !split.is_aligned() || split.steps == 0 {
        bail!(
            "the reference supports communication steps that are multiples of h only (H = {step}, h = {h})"
        );
    }
    Ok(split.steps as usize)
}

fn initial<const N: usize>(config: &Config) -> SMatrix<f64, N, 2> {
    SMatrix::<f64, N, 2>::from_columns(&[vector(&config.initial.q0), vector(&config.initial.qdot0)])
}

/// The plant alone driven by the input table, inputs sampled at each communication point and
/// held; `advance(x, input)` is one communication step of the chosen integrator.
fn plant_driven<const N: usize>(
    config: &Config,
    table: &InputTable,
    step: f64,
    steps: usize,
    mut advance: impl FnMut(&PlantSystem<N>, SMatrix<f64, N, 2>, &Input<N>) -> SMatrix<f64, N, 2>,
) -> Vec<Vec<f64>> {
    let sys = plant::<N>(config);
    let mut x = initial::<N>(config);
    let phi0 = table.faults(0.0);
    let mut rows = vec![row(0.0, &x, &sys.channels, &phi0)];
    for k in 0..steps {
        let t = k as f64 * step;
        let input = (table.vec3::<N>("u", t), table.faults(t));
        x = advance(&sys, x, &input);
        rows.push(row((k + 1) as f64 * step, &x, &sys.channels, &input.1));
    }
    rows
}

/// The plant FMU's AB4 (RK4 start-up) at `H = n·h`.
fn plant_ab4<const N: usize>(
    config: &Config,
    table: &InputTable,
    step: f64,
    h: f64,
    steps: usize,
) -> Result<Vec<Vec<f64>>> {
    let n = internal_steps(step, h)?;
    let mut ab4 = Ab4::<N, 2>::new(step / n as f64);
    Ok(plant_driven(
        config,
        table,
        step,
        steps,
        |sys, mut x, input| {
            for _ in 0..n {
                x = ab4.advance(sys, &x, input, Startup::Rk4);
            }
            x
        },
    ))
}

/// One communication step `step` of the plant with the inputs held, RK4 at the internal step `h`
/// by the plant FMU's rule ([`StepSplit`]).
fn rk4_advance<const N: usize>(
    sys: &PlantSystem<N>,
    mut x: SMatrix<f64, N, 2>,
    input: &Input<N>,
    step: f64,
    h: f64,
) -> SMatrix<f64, N, 2> {
    let split = StepSplit::of(step, h);
    for _ in 0..split.steps {
        x = rk4::step(sys, &x, input, split.length, None);
    }
    if !split.is_aligned() {
        x = rk4::step(sys, &x, input, split.remainder, None);
    }
    x
}

/// The plant FMU's RK4 (`integrator = 2`) at any `H`.
fn plant_rk4<const N: usize>(
    config: &Config,
    table: &InputTable,
    step: f64,
    h: f64,
    steps: usize,
) -> Vec<Vec<f64>> {
    plant_driven::<N>(config, table, step, steps, |sys, x, input| {
        rk4_advance(sys, x, input, step, h)
    })
}

fn plant_exact<const N: usize>(
    config: &Config,
    table: &InputTable,
    step: f64,
    steps: usize,
) -> Result<Vec<Vec<f64>>> {
    let sys = plant::<N>(config);
    let mut x = initial::<N>(config);
    let mut rows = vec![row(0.0, &x, &sys.channels, &table.faults(0.0))];
    for k in 0..steps {
        let (t0, t1) = (k as f64 * step, (k + 1) as f64 * step);
        let held = Held {
            plant: &sys,
            input: (table.vec3::<N>("u", t0), table.faults(t0)),
        };
        x = integrate_between(&held, t0, t1, &x, Tolerances::default())?;
        rows.push(row(t1, &x, &sys.channels, &table.faults(t1)));
    }
    Ok(rows)
}

fn cosim<const N: usize>(
    config: &Config,
    table: &InputTable,
    step: f64,
    h: f64,
    steps: usize,
    integrator: PlantIntegrator,
) -> Result<Vec<Vec<f64>>> {
    let sys = plant::<N>(config);
    let case = config.case::<N>();
    let ClosedLoop { q_ref, .. } = case.closed_loop;
    let robot = config.robot::<N>();
    let pid = FaultAwarePid {
        robot: &robot,
        gains: case.gains,
        q_ref,
    };
    // RK4 follows the plant's rule for any H; AB4 needs H = n·h.
    let n = match integrator {
        PlantIntegrator::Ab4 => internal_steps(step, h)?,
        PlantIntegrator::Rk4 => 1,
    };
    let mut ab4 = Ab4::<N, 2>::new(step / n as f64);
    let mut x = initial::<N>(config);
    let mut ups = SVector::<f64, N>::zeros();
    let mut rows = Vec::with_capacity(steps + 1);
    for k in 0..=steps {
        let t = k as f64 * step;
        let phi = table.faults(t);
        let q = x.column(0).into_owned();
        let qdot = x.column(1).into_owned();
        let q_meas = sys.channels.measured_position(&q, &phi);
        let qdot_meas = sys.channels.measured_velocity(&qdot, &phi);
        let u = pid.torque(&case.gains, &q_meas, &qdot_meas, &ups);
        let mut r = row(t, &x, &sys.channels, &phi);
        r.extend(u.iter());
        r.extend(ups.iter());
        rows.push(r);
        if k == steps {
            break;
        }
        let input = (u, phi);
        match integrator {
            PlantIntegrator::Ab4 => {
                for _ in 0..n {
                    x = ab4.advance(&sys, &x, &input, Startup::Rk4);
                }
            }
            PlantIntegrator::Rk4 => x = rk4_advance(&sys, x, &input, step, h),
        }
        ups += pid.integrator_rate(&q_meas) * step;
        if !x.iter().all(|v| v.is_finite()) {
            return Err(anyhow!("the coupled simulation diverged at t = {t}"));
        }
    }
    Ok(rows)
}
