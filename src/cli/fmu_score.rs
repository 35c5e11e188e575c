//! `faultpid fmu score`: the figures of merit of one run given as a CSV — a co-simulation of the
//! FMUs (`scripts/fmu_cosim.py`: `time, q[j], qdot[j], q_meas[j], qdot_meas[j], u[j], ups[j]`) or a
//! trajectory of the Rust engine (`faultpid simulate`, `trajectories/*.csv` of the synthesis).
//!
//! One implementation for both sources, built on the core's own code: `J_μ` by
//! [`faultpid::objective::CostAccumulator`] (SPEC §4: `τ·Σ_{i<N} q̂ᵢᵀQq̂ᵢ + vᵢᵀRvᵢ − μφᵢᵀφᵢ` plus the
//! terminal term), final error, 2 % settling and peak torque by
//! [`faultpid::metrics::performance_of_series`]. Only the run's *outputs* enter: `q̂ᵢ = qᵢ − q_d`,
//! `vᵢ = uᵢ − g(q̄ᵢ)` with the recorded `u` and `q̄ = q + Fp·φp`, applied force `u + Fa·φa` — the
//! gains are never used to recompute anything, so a co-simulation that ran other gains scores as
//! what it did. φᵢ is the fault at `tᵢ`: from `--faults` (an fmpy input file, sampled as fmpy's
//! master samples it), else the CSV's own `phi_*` columns, else zero.

use anyhow::{Context, Result, anyhow, bail};
use clap::Args;
use faultpid::closed_loop::LoopState;
use faultpid::config::{Config, vector};
use faultpid::faults::{FaultTable, FaultVector};
use faultpid::metrics::{Performance, performance_of_series};
use faultpid::objective::{CostAccumulator, CostBreakdown};
use faultpid::output::figures::motion_figures;
use faultpid::output::plots::{self, Figure, Panel, Series};
use faultpid::robot::Manipulator;
use nalgebra::SVector;
use serde::Serialize;
use serde_json::Value;
use std::path::{Path, PathBuf};

/// Arguments of `faultpid fmu score`.
#[derive(Debug, Args)]
pub struct ScoreArgs {
    /// A synthesis result (`result.json`): its `config` (weights, channels, grid) and `mu`.
    #[arg(long, value_name = "RESULT.json", conflicts_with = "config")]
    result: Option<PathBuf>,
    /// A config file instead (`objective.mu` unless --mu).
    #[arg(long, value_name = "FILE")]
    config: Option<PathBuf>,
    /// Fault penalty μ (overrides the result's or config's).
    #[arg(long, value_name = "MU")]
    mu: Option<f64>,
    /// The run: co-simulation CSV or trajectory CSV (columns time, q[j], u[j] at least).
    #[arg(long, value_name = "FILE")]
    csv: PathBuf,
    /// Fault signals (fmpy input CSV, phi_* columns); default: the run's phi_* columns, else 0.
    #[arg(long, value_name = "FILE")]
    faults: Option<PathBuf>,
    /// A name for the run (JSON and plot titles).
    #[arg(long, default_value = "run")]
    label: String,
    /// Also draw positions, errors and applied forces into DIR (PNG and SVG).
    #[arg(long, value_name = "DIR")]
    plots: Option<PathBuf>,
    /// A second run drawn dashed in the plots (e.g. the Rust engine's trajectory).
    #[arg(long, value_name = "FILE", requires = "plots")]
    compare: Option<PathBuf>,
    /// Its name in the legends.
    #[arg(long, default_value = "compare")]
    compare_label: String,
    /// Write the JSON here (default: stdout).
    #[arg(long, value_name = "FILE")]
    out: Option<PathBuf>,
}

/// The score of a run.
#[derive(Debug, Clone, Serialize)]
pub struct Score {
    /// The run's file.
    pub source: String,
    /// Its label.
    pub label: String,
    /// Where φ came from (`--faults` file, `csv columns`, `zero`).
    pub faults: String,
    /// Grid points (N + 1).
    pub rows: usize,
    /// τ.
    pub tau: f64,
    /// `J_μ` and its terms.
    pub cost: CostBreakdown,
    /// Final error, settling, peak torque and effort.
    pub performance: Performance,
}

/// A run read from CSV, sampled on the grid.
struct Run<const N: usize> {
    times: Vec<f64>,
    q: Vec<SVector<f64, N>>,
    u: Vec<SVector<f64, N>>,
    phi: Vec<FaultVector<f64, N>>,
    faults: String,
}

fn load_case(args: &ScoreArgs) -> Result<(Config, f64)> {
    let (config, mu) = match (&args.result, &args.config) {
        (Some(path), _) => {
            let text = std::fs::read_to_string(path)
                .with_context(|| format!("cannot read {}", path.display()))?;
            let v: Value = serde_json::from_str(&text)
                .with_context(|| format!("{}: not valid JSON", path.display()))?;
            let mut config: Config = serde_json::from_value(
                v.get("config")
                    .cloned()
                    .ok_or_else(|| anyhow!("{}: `config`: missing", path.display()))?,
            )
            .map_err(|e| anyhow!("{}: `config`: {e}", path.display()))?;
            // The recorded config holds the resolved URDF path: read the robot again.
            config.resolve(path.parent())?;
            let mu = v
                .get("mu")
                .and_then(Value::as_f64)
                .ok_or_else(|| anyhow!("{}: `mu`: missing or not a number", path.display()))?;
            (config, mu)
        }
        (None, Some(path)) => {
            let c = Config::from_file(path)?;
            let mu = c.objective.mu;
            (c, mu)
        }
        (None, None) => {
            bail!("give --result RESULT.json or --config FILE (the case to score against)")
        }
    };
    config.validate()?;
    let mu = args.mu.unwrap_or(mu);
    if !(mu.is_finite() && mu >= 0.0) {
        bail!("--mu: must be a finite number ≥ 0, got {mu}");
    }
    Ok((config, mu))
}

fn read_run<const N: usize>(path: &Path, config: &Config, faults: Option<&Path>) -> Result<Run<N>> {
    let origin = path.display().to_string();
    let mut reader = csv::ReaderBuilder::new()
        .trim(csv::Trim::All)
        .from_path(path)
        .with_context(|| format!("cannot read {origin}"))?;
    let names: Vec<String> = reader
        .headers()
        .with_context(|| format!("{origin}: cannot read the header"))?
        .iter()
        .map(|h| h.trim_matches('"').to_string())
        .collect();
    let col = |n: &str| names.iter().position(|h| h == n);
    let need = |n: &str| col(n).ok_or_else(|| anyhow!("{origin}: no column `{n}`"));
    let t_col = need("time")?;
    let q_cols: Vec<usize> = (1..=N)
        .map(|j| need(&format!("q[{j}]")))
        .collect::<Result<_>>()?;
    let u_cols: Vec<usize> = (1..=N)
        .map(|j| need(&format!("u[{j}]")))
        .collect::<Result<_>>()?;
    let phi_cols: Vec<Option<usize>> = faultpid::faults::Channel::all(N)
        .map(|c| col(&c.csv_name()))
        .collect();
    let mut rows: Vec<Vec<f64>> = Vec::new();
    for (i, record) in reader.records().enumerate() {
        let record = record.with_context(|| format!("{origin}, line {}", i + 2))?;
        let row: Vec<f64> = record
            .iter()
            .enumerate()
            .map(|(c, f)| {
                f.parse::<f64>().map_err(|_| {
                    anyhow!(
                        "{origin}, line {}, column `{}`: `{f}` is not a number",
                        i + 2,
                        names[c]
                    )
                })
            })
            .collect::<Result<_>>()?;
        rows.push(row);
    }
    let grid = config.case::<N>().grid;
    if rows.len() != grid.steps + 1 {
        bail!(
            "{origin}: {} rows, but the case's grid has N + 1 = {} points (tf = {}, N = {})",
            rows.len(),
            grid.steps + 1,
            grid.tf,
            grid.steps
        );
    }
    for (i, r) in rows.iter().enumerate() {
        let t = grid.time(i);
        if (r[t_col] - t).abs() > 1e-9 * grid.tf {
            bail!(
                "{origin}, line {}: time {} is not the grid time t_{i} = {t} (τ = {})",
                i + 2,
                r[t_col],
                grid.tau()
            );
        }
    }
    let vec3 = |r: &Vec<f64>, cols: &[usize]| SVector::<f64, N>::from_fn(|j, _| r[cols[j]]);
    let channels: Vec<_> = faultpid::faults::Channel::all(N).collect();
    let (phi, source): (Vec<FaultVector<f64, N>>, String) = match faults {
        Some(p) => {
            let table = FaultTable::read(p, N)?;
            let phi = (0..rows.len())
                .map(|i| {
                    let t = grid.time(i);
                    let mut v = FaultVector::<f64, N>::zeros();
                    for (c, ch) in table.channels().iter().enumerate() {
                        v[(ch.joint, ch.group.column())] = table.value(c, t);
                    }
                    v
                })
                .collect();
            (phi, p.display().to_string())
        }
        None if phi_cols.iter().any(Option::is_some) => {
            let phi = rows
                .iter()
                .map(|r| {
                    let mut v = FaultVector::<f64, N>::zeros();
                    for (ch, c) in channels.iter().zip(&phi_cols) {
                        if let Some(c) = c {
                            v[(ch.joint, ch.group.column())] = r[*c];
                        }
                    }
                    v
                })
                .collect();
            (phi, "csv columns".to_string())
        }
        None => (
            vec![FaultVector::<f64, N>::zeros(); rows.len()],
            "zero".to_string(),
        ),
    };
    Ok(Run {
        times: (0..rows.len()).map(|i| grid.time(i)).collect(),
        q: rows.iter().map(|r| vec3(r, &q_cols)).collect(),
        u: rows.iter().map(|r| vec3(r, &u_cols)).collect(),
        phi,
        faults: source,
    })
}

/// The signals a score is made of: `(q̂, applied force, effort v)` per grid point.
type Signals<const N: usize> = (
    Vec<SVector<f64, N>>,
    Vec<SVector<f64, N>>,
    Vec<SVector<f64, N>>,
);

fn signals<const N: usize>(run: &Run<N>, config: &Config) -> Signals<N> {
    let q_ref = vector::<N>(&config.controller.q_ref);
    let channels = config.fault_channels();
    let robot = config.robot::<N>();
    let mut out: Signals<N> = (Vec::new(), Vec::new(), Vec::new());
    for i in 0..run.times.len() {
        let (q, u, phi) = (run.q[i], run.u[i], &run.phi[i]);
        let q_meas = channels.measured_position(&q, phi);
        out.0.push(q - q_ref);
        out.1.push(u + channels.actuator_fault(phi));
        out.2.push(u - robot.gravity(&q_meas));
    }
    out
}

/// Score a run against a case at μ.
fn score<const N: usize>(
    run: &Run<N>,
    config: &Config,
    mu: f64,
    source: &str,
    label: &str,
) -> Score {
    let (q_hat, applied, effort) = signals(run, config);
    let mut weights = config.weights();
    weights.mu = mu;
    let tau = config.case::<N>().grid.tau();
    let mut acc = CostAccumulator::new(weights, tau);
    let last = run.times.len() - 1;
    for i in 0..last {
        acc.add_stage(&q_hat[i], &effort[i], &run.phi[i]);
    }
    let mut x_final = LoopState::<f64, N>::zeros();
    x_final.set_column(0, &q_hat[last]);
    let step = vector::<N>(&config.controller.q_ref) - vector::<N>(&config.initial.q0);
    Score {
        source: source.to_string(),
        label: label.to_string(),
        faults: run.faults.clone(),
        rows: run.times.len(),
        tau,
        cost: acc.finish(&x_final),
        performance: performance_of_series(&step, &run.times, &q_hat, &applied, &effort),
    }
}

fn figures<const N: usize>(config: &Config, runs: &[(&str, &Run<N>)], label: &str) -> Vec<Figure> {
    let kinds = config.robot::<N>().joint_kinds();
    let q_ref = vector::<N>(&config.controller.q_ref);
    let sig: Vec<Signals<N>> = runs.iter().map(|(_, r)| signals(r, config)).collect();
    let series = |k: usize, j: usize, f: &dyn Fn(usize) -> f64, what: &str| Series {
        label: format!("{what}{} {}", j + 1, runs[k].0),
        points: runs[k]
            .1
            .times
            .iter()
            .enumerate()
            .map(|(i, &t)| (t, f(i)))
            .collect(),
        dashed: k > 0,
    };
    let panel = |j: usize, unit: String, pick: &dyn Fn(usize, usize) -> f64, what: &str| Panel {
        y_label: unit,
        series: (0..runs.len())
            .map(|k| series(k, j, &|i| pick(k, i), what))
            .collect(),
    };
    let positions = (0..N)
        .map(|j| {
            let mut p = panel(
                j,
                format!("q{} [{}]", j + 1, kinds[j].position_unit()),
                &|k, i| sig[k].0[i][j] + q_ref[j],
                "q",
            );
            p.series.push(Series {
                label: format!("q{}d", j + 1),
                points: vec![
                    (runs[0].1.times[0], q_ref[j]),
                    (*runs[0].1.times.last().unwrap_or(&0.0), q_ref[j]),
                ],
                dashed: true,
            });
            p
        })
        .collect();
    let errors = (0..N)
        .map(|j| {
            panel(
                j,
                format!("q{} − q{}d [{}]", j + 1, j + 1, kinds[j].position_unit()),
                &|k, i| sig[k].0[i][j],
                "error q",
            )
        })
        .collect();
    let torques = (0..N)
        .map(|j| {
            panel(
                j,
                format!("u{} [{}]", j + 1, kinds[j].effort_unit()),
                &|k, i| sig[k].1[i][j],
                "u applied ",
            )
        })
        .collect();
    motion_figures(label, positions, errors, torques)
}

/// Run `faultpid fmu score`.
pub fn run(args: ScoreArgs) -> Result<()> {
    let (config, mu) = load_case(&args)?;
    faultpid::with_dof!(config.dof(), N => run_with::<N>(&args, &config, mu), else Err(super::args::unsupported_dof(config.dof())))
}

/// `faultpid fmu score` for an `N`-joint robot.
fn run_with<const N: usize>(args: &ScoreArgs, config: &Config, mu: f64) -> Result<()> {
    let config = config.clone();
    let run = read_run::<N>(&args.csv, &config, args.faults.as_deref())?;
    let result = score(
        &run,
        &config,
        mu,
        &args.csv.display().to_string(),
        &args.label,
    );
    if let Some(dir) = &args.plots {
        std::fs::create_dir_all(dir).with_context(|| format!("cannot create {}", dir.display()))?;
        let other = match &args.compare {
            Some(p) => Some(read_run(p, &config, args.faults.as_deref())?),
            None => None,
        };
        let mut runs: Vec<(&str, &Run<N>)> = vec![(args.label.as_str(), &run)];
        if let Some(o) = &other {
            runs.push((args.compare_label.as_str(), o));
        }
        for figure in figures(&config, &runs, &args.label) {
            plots::render(&figure, dir).map_err(|e| anyhow!("plot: {e}"))?;
        }
    }
    let text = serde_json::to_string_pretty(&result)?;
    match &args.out {
        Some(p) => faultpid::output::write_atomically(p, text.as_bytes())
            .with_context(|| format!("cannot write {}", p.display()))?,
        None => println!("{text}"),
    }
    Ok(())
}
