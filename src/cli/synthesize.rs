//! `faultpid synthesize`: the min–max synthesis of SPEC §4–8 (bisection on μ, or one game at a
//! given μ), with a progress display, and the outputs of SPEC §8.
//!
//! Everything is computed first; files are written only after success, each atomically, and
//! `result.json` last. A failure (no feasible μ, non-convergence, the stability guard) exits
//! non-zero, writes `failure.json` without gains, and no other file.
//!
//! `--fmu-out DIR` then writes the self-contained bundle — the three FMUs carrying the case, k*
//! and φ*, the SSP ([`faultpid::packaging::bundle`]); the untuned FMUs are located (or packaged
//! from the binaries built into `faultpid`) before the solve, and nothing is written to DIR
//! unless the synthesis succeeded.

use super::args::{load_config, unsupported_dof};
use super::fmu_tune::warn_if_not_attained;
use super::synthesis_out::{write_evaluation, write_json, write_phi_csv};
use anyhow::{Result, bail};
use clap::{Args, ValueEnum};
use faultpid::config::{BuiltInCase, Config};
use faultpid::integrators::Method;
use faultpid::output::write_atomically;
use faultpid::packaging::bundle::{self, BundlePlan};
use faultpid::packaging::tuning::Tuning;
use faultpid::report::IntegratorInfo;
use faultpid::synthesis::bisection::{BisectionOutcome, BisectionStep, Progress};
use faultpid::synthesis::game::game_scheme;
use faultpid::synthesis::outer::{OuterSolution, Stop};
use faultpid::synthesis::report::{
    bounds_hit, comparison_table, evaluate, gains_info, mu_star_line, paper_gains_for,
    proposition_report, solver,
};
use faultpid::synthesis::result::{
    CertificateInfo, InnerInfo, OuterInfo, PropositionPair, SynthesisFailure, SynthesisResult,
    Timings,
};
use indicatif::{ProgressBar, ProgressStyle};
use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

/// The built-in cases.
#[derive(Debug, Clone, Copy, ValueEnum)]
pub enum CaseArg {
    /// The paper's case (Fa = 0, Q = R = I): the default.
    Paper,
    /// Actuator faults and engineering weights (see docs/method.md, "The two built-in cases").
    Engineering,
}

/// Arguments shared by `synthesize` and `evaluate`: which case.
#[derive(Debug, Args)]
pub struct CaseArgs {
    /// Config file (TOML); without it the built-in case given by --case.
    #[arg(long, value_name = "FILE", conflicts_with = "case")]
    pub config: Option<PathBuf>,
    /// Built-in case (default: paper).
    #[arg(long, value_enum)]
    pub case: Option<CaseArg>,
    /// Number of steps N (overrides the config; τ = tf/N).
    #[arg(long, value_name = "N")]
    pub steps: Option<usize>,
    /// Game discretisation (overrides `integrator.method`): `ab4` (the paper's), `rk4` (every
    /// step RK4 with the fault held), `sampled` (the PID's command held over each step, the plant
    /// by RK4: exactly the FMU co-simulation under a feedthrough master) or `sampled-delay` (the
    /// same loop with the command one sample late: what a Jacobi master runs).
    #[arg(long, value_enum)]
    pub method: Option<GameMethodArg>,
}

/// The discretisations a game can use.
#[derive(Debug, Clone, Copy, ValueEnum)]
pub enum GameMethodArg {
    /// AB4 with the configured start-up.
    Ab4,
    /// RK4 with φ held over each step.
    Rk4,
    /// The sampled-data loop: the PID's command held over each step, the plant by RK4.
    Sampled,
    /// The sampled-data loop with a one-sample computation delay (what a Jacobi co-simulation
    /// master runs): the command over each step from the previous sample's readings.
    SampledDelay,
}

impl CaseArgs {
    /// The effective config and a name for it.
    pub fn load(&self) -> Result<(Config, String)> {
        let (mut config, name) = match (&self.config, self.case) {
            (Some(path), _) => (load_config(Some(path))?, path.display().to_string()),
            (None, Some(CaseArg::Engineering)) => (
                Config::built_in(BuiltInCase::Engineering),
                "engineering".to_string(),
            ),
            (None, _) => (Config::built_in(BuiltInCase::Paper), "paper".to_string()),
        };
        if let Some(n) = self.steps {
            config.horizon.steps = n;
        }
        if let Some(m) = self.method {
            config.integrator.method = match m {
                GameMethodArg::Ab4 => Method::Ab4,
                GameMethodArg::Rk4 => Method::Rk4,
                GameMethodArg::Sampled => Method::Sampled,
                GameMethodArg::SampledDelay => Method::SampledDelay,
            };
        }
        config.validate()?;
        if game_scheme(config.integrator.method, config.integrator.startup).is_none() {
            bail!(
                "invalid config: `integrator.method`: the synthesis needs a fixed-step game \
                 discretisation (ab4, rk4, sampled or sampled-delay), got {}",
                config.integrator.method,
            );
        }
        Ok((config, name))
    }
}

/// Arguments of `faultpid synthesize`.
#[derive(Debug, Args)]
pub struct SynthesizeArgs {
    #[command(flatten)]
    case: CaseArgs,
    /// Solve one game at this μ (no bisection).
    #[arg(long, value_name = "MU")]
    mu: Option<f64>,
    /// Output directory.
    #[arg(long, value_name = "DIR", default_value = "out/synthesize")]
    out: PathBuf,
    /// Synthesise even if the AB4 stability guard fires (overrides `synthesis.force`).
    #[arg(long)]
    force: bool,
    /// Skip the PNG/SVG plots.
    #[arg(long)]
    no_plots: bool,
    /// After a successful synthesis, write the self-contained bundle into DIR: the plant, PID and
    /// faults FMUs carrying the case, k* and φ* (new GUIDs), and the SSP that wires them.
    #[arg(long, value_name = "DIR")]
    fmu_out: Option<PathBuf>,
    /// The untuned FMUs to start from (default: those already in --fmu-out, else the ones built
    /// into faultpid).
    #[arg(long, value_name = "DIR", requires = "fmu_out")]
    fmu_from: Option<PathBuf>,
}

/// A progress display on stderr (hidden when stderr is not a terminal).
pub fn progress_bar() -> ProgressBar {
    let bar = if std::io::stderr().is_terminal() {
        ProgressBar::new_spinner()
    } else {
        ProgressBar::hidden()
    };
    bar.set_style(
        ProgressStyle::with_template("{spinner} [{elapsed}] {msg}").expect("valid template"),
    );
    bar.enable_steady_tick(Duration::from_millis(120));
    bar
}

fn fmt_bracket(b: (Option<f64>, Option<f64>)) -> String {
    let f = |x: Option<f64>| x.map_or("?".to_string(), |v| format!("{v:.6e}"));
    format!("[{}, {}]", f(b.0), f(b.1))
}

/// Where the descent from the initial gains stopped, when the floor was reached by a direct test.
fn path_note(steps: &[BisectionStep]) -> String {
    let floor = steps.iter().rposition(|s| s.phase == "floor");
    match floor {
        Some(f) if f > 0 => {
            let failed = steps[..f].iter().rev().find(|s| !s.feasible).map(|s| s.mu);
            let last_ok = steps[..f].iter().rev().find(|s| s.feasible).map(|s| s.mu);
            format!(
                " (the descent from the initial gains was feasible down to μ = {}, not at μ = {}; the floor itself was \
                 then found feasible{})",
                last_ok.map_or("?".into(), |m| format!("{m:.6}")),
                failed.map_or("?".into(), |m| format!("{m:.6}")),
                if steps[f].from_corner {
                    " from the box's lower corner"
                } else {
                    ""
                }
            )
        }
        _ => " (reached by the descent)".to_string(),
    }
}

fn fail(
    dir: &Path,
    config: &Config,
    case: &str,
    reason: String,
    steps: Vec<BisectionStep>,
) -> Result<()> {
    std::fs::create_dir_all(dir)?;
    let failure = SynthesisFailure {
        status: "failed",
        reason: reason.clone(),
        case: case.to_string(),
        bisection: steps,
        config: serde_json::to_value(config)?,
    };
    write_json(&dir.join("failure.json"), &failure)?;
    bail!(
        "synthesis failed: {reason} (details in {}; no gains written)",
        dir.join("failure.json").display()
    )
}

/// Run `faultpid synthesize`.
pub fn run(args: SynthesizeArgs) -> Result<()> {
    let t_start = Instant::now();
    let (mut config, case_name) = args.case.load()?;
    if args.force {
        config.synthesis.force = true;
    }
    if let Some(mu) = args.mu
        && !(mu.is_finite() && mu > 0.0)
    {
        bail!("--mu: must be a finite number > 0, got {mu}");
    }
    // Locate (or build) the FMUs to tune before solving, so a bad set-up fails fast.
    let fmu_plan = match &args.fmu_out {
        Some(dir) => Some(bundle::plan(dir, args.fmu_from.as_deref())?),
        None => None,
    };
    if fmu_plan.is_some() && config.integrator.method != Method::Sampled {
        eprintln!(
            "note: the game is discretised by `{}`, which no FMU co-simulation reproduces (the \
             PID FMU holds its command over each communication step); the co-simulated J_μ will \
             differ from J*. `--method sampled` synthesises the loop the FMUs run.",
            config.integrator.method
        );
    }
    faultpid::with_dof!(config.dof(), N => run_with::<N>(&args, &config, case_name, fmu_plan, t_start), else Err(unsupported_dof(config.dof())))
}

/// `faultpid synthesize` for an `N`-joint robot.
fn run_with<const N: usize>(
    args: &SynthesizeArgs,
    config: &Config,
    case_name: String,
    fmu_plan: Option<BundlePlan>,
    t_start: Instant,
) -> Result<()> {
    let config = config.clone();
    let k0 = config.gains::<N>();
    let base = solver::<N>(&config, 0.0);
    // The stability guard at the initial gains (SPEC §3).
    let nominal0 = base.game.rollout(&k0, &base.game.zero_faults())?;
    let ratio0 = base.guard_ratio(&k0, &nominal0.states);
    if ratio0 >= config.integrator.stability_limit && !config.synthesis.force {
        bail!(
            "AB4 stability guard: τ·KD/M reaches {ratio0:.3} ≥ {} along the nominal trajectory of the initial gains; \
             refine the grid (larger N), lower KD, or pass --force",
            config.integrator.stability_limit
        );
    }
    let bar = progress_bar();
    bar.set_message("μ*(K0) by Lanczos");
    let Some(mu_star_k0) = base.mu_star(&k0) else {
        bail!("the nominal loop of the initial gains diverges");
    };
    let t_setup = t_start.elapsed().as_secs_f64();
    let t_solve = Instant::now();
    let on_progress = |p: &Progress| {
        bar.set_message(format!(
            "test {} μ = {:.6e} bracket {}  outer it {}  V = {:.6}  ‖P∇V‖ = {:.2e}",
            p.step,
            p.mu,
            fmt_bracket(p.bracket),
            p.outer_iteration,
            p.value,
            p.residual
        ))
    };
    let (status, message, mu, mu_min, mu_lower, solution, steps): (
        &str,
        String,
        f64,
        Option<f64>,
        Option<f64>,
        OuterSolution<N>,
        Vec<BisectionStep>,
    ) = match args.mu {
        Some(mu) => {
            let s = base.at_mu(mu);
            match s.solve_outer(&k0, None, |it, v, r| {
                on_progress(&Progress {
                    step: 0,
                    mu,
                    bracket: (None, None),
                    outer_iteration: it,
                    value: v,
                    residual: r,
                })
            }) {
                Ok(sol) if sol.stopped_on == Stop::Boundary => {
                    bar.finish_and_clear();
                    return fail(
                        &args.out,
                        &config,
                        &case_name,
                        format!(
                            "at μ = {mu}: no interior saddle — the minimiser of V_μ lies on the boundary of the certified gains \
                             (projected gradient {:.3e}, V_μ = {:.6})",
                            sol.projected_gradient,
                            sol.inner.value()
                        ),
                        Vec::new(),
                    );
                }
                Ok(sol) => (
                    "game_at_mu",
                    format!(
                        "one game at μ = {mu}: k* minimises V_μ over the box, φ* its certified worst case"
                    ),
                    mu,
                    None,
                    None,
                    sol,
                    Vec::new(),
                ),
                Err(e) => {
                    bar.finish_and_clear();
                    return fail(
                        &args.out,
                        &config,
                        &case_name,
                        format!("at μ = {mu}: {e}"),
                        Vec::new(),
                    );
                }
            }
        }
        None => {
            let mu_start = config.synthesis.start_factor * mu_star_k0.0.max(1e-12);
            let b = base.bisect(&k0, mu_start, on_progress);
            match b.outcome {
                BisectionOutcome::Attained {
                    mu_min,
                    mu_lower,
                    solution,
                } => (
                    "attained",
                    format!(
                        "μ_min = {mu_min:.6} (γ = {:.6}) bracketed to ε_bis: feasible at μ_u = {mu_min:.6}, infeasible at μ_l = {mu_lower:.6}",
                        mu_min.sqrt()
                    ),
                    mu_min,
                    Some(mu_min),
                    Some(mu_lower),
                    *solution,
                    b.steps,
                ),
                BisectionOutcome::NotAttained { mu_floor, solution } => {
                    let on = bounds_hit(
                        &solution.gains.to_flat(),
                        &base.settings.k_min,
                        &base.settings.k_max,
                    );
                    let names: Vec<String> = on
                        .iter()
                        .map(|h| format!("{} ({})", h.gain, h.bound))
                        .collect();
                    (
                        "bound_not_attained",
                        format!(
                            "the bound is not attained: μ is feasible down to the floor μ = {mu_floor:.6e} (floor_fraction × the \
                             descent's start){}; the criterion rewards ever weaker control. Gains on the box: {}",
                            path_note(&b.steps),
                            if names.is_empty() {
                                "none".to_string()
                            } else {
                                names.join(", ")
                            }
                        ),
                        mu_floor,
                        None,
                        None,
                        *solution,
                        b.steps,
                    )
                }
                BisectionOutcome::NoFeasible {
                    mu_max_tried,
                    reason,
                } => {
                    bar.finish_and_clear();
                    return fail(
                        &args.out,
                        &config,
                        &case_name,
                        format!("no feasible μ found (largest tried {mu_max_tried:.6e}): {reason}"),
                        b.steps,
                    );
                }
                BisectionOutcome::StepLimit { mu_lower, mu_upper } => {
                    bar.finish_and_clear();
                    return fail(
                        &args.out,
                        &config,
                        &case_name,
                        format!(
                            "bisection step limit reached with bracket {}",
                            fmt_bracket((mu_lower, mu_upper))
                        ),
                        b.steps,
                    );
                }
            }
        }
    };
    let t_solve = t_solve.elapsed().as_secs_f64();

    // Evaluate K0, the paper's gains and k* under the same criterion (same μ).
    bar.set_message("evaluating K0, the paper's gains and k*");
    let t_eval = Instant::now();
    let s = base.at_mu(mu);
    let k_star = solution.gains;
    // The paper's published gains belong to the paper's robot only.
    let paper = paper_gains_for::<N>(&config);
    // k*'s evaluation (its μ* by Lanczos: the longest) on a thread of its own beside the others;
    // each evaluation is a function of its gains alone, so the numbers are the same either way.
    let (ev_k0, ev_paper, ev_star) = std::thread::scope(|scope| {
        let star =
            scope.spawn(|| evaluate(&config, &s, &k_star, "k*", Some(&solution.inner), None));
        // μ*(K0) does not depend on μ: the set-up's, not computed again.
        let ev_k0 = evaluate(&config, &s, &k0, "K0", None, Some(mu_star_k0));
        let ev_paper = paper.map(|k| evaluate(&config, &s, &k, "paper", None, None));
        let ev_star = star
            .join()
            .unwrap_or_else(|panic| std::panic::resume_unwind(panic));
        (ev_k0, ev_paper, ev_star)
    });
    let t_eval = t_eval.elapsed().as_secs_f64();
    bar.finish_and_clear();

    // Write: trajectories, φ*, plots, table, config — then result.json.
    let dir = &args.out;
    std::fs::create_dir_all(dir)?;
    let mut written: Vec<PathBuf> = Vec::new();
    let phi_path = dir.join("phi_star.csv");
    let (worst_traj, _) = ev_star.worst.as_ref().expect("k* is certified");
    write_phi_csv(&phi_path, &worst_traj.times, &worst_traj.faults)?;
    written.push(phi_path);
    let mut evaluations = vec![(&ev_k0, k0, "k0")];
    if let (Some(ev), Some(k)) = (&ev_paper, paper) {
        evaluations.push((ev, k, "paper"));
    }
    evaluations.push((&ev_star, k_star, "kstar"));
    for (ev, k, stem) in &evaluations {
        let plots = !args.no_plots && *stem == "kstar";
        write_evaluation(dir, &config, k, ev, stem, plots, &mut written)?;
    }
    let rows: Vec<_> = evaluations
        .iter()
        .map(|(ev, _, _)| ev.report.clone())
        .collect();
    let table = comparison_table(&rows);
    let table_path = dir.join("comparison.md");
    write_atomically(&table_path, table.as_bytes())?;
    written.push(table_path);
    let config_path = dir.join("config.toml");
    write_atomically(&config_path, config.to_toml().as_bytes())?;
    written.push(config_path);

    let eig = solution
        .reduced_hessian
        .clone()
        .symmetric_eigen()
        .eigenvalues;
    let mut eigenvalues: Vec<f64> = eig.iter().copied().collect();
    eigenvalues.sort_by(f64::total_cmp);
    // On the free gains only (the bound-active ones are fixed by the box): positive definite at a
    // strict local minimum in the box.
    let flat = k_star.to_flat();
    let hits = bounds_hit(&flat, &base.settings.k_min, &base.settings.k_max);
    let names = faultpid::synthesis::report::gain_names(N);
    let free: Vec<usize> = (0..flat.len())
        .filter(|&j| !hits.iter().any(|h| h.gain == names[j]))
        .collect();
    let h = &solution.reduced_hessian;
    let sub = nalgebra::DMatrix::from_fn(free.len(), free.len(), |a, b| h[(free[a], free[b])]);
    // Every gain on the box leaves no free block (nalgebra's eigensolver rejects an empty matrix).
    let mut free_eigenvalues: Vec<f64> = if free.is_empty() {
        Vec::new()
    } else {
        sub.symmetric_eigen().eigenvalues.iter().copied().collect()
    };
    free_eigenvalues.sort_by(f64::total_cmp);
    let inner = &solution.inner;
    let result = SynthesisResult {
        status,
        message: message.clone(),
        case: case_name,
        mu_min,
        gamma: mu_min.map(f64::sqrt),
        mu_lower,
        mu,
        gains: gains_info(&k_star),
        gains_flat: k_star.to_flat(),
        gains_on_bounds: bounds_hit(
            &k_star.to_flat(),
            &base.settings.k_min,
            &base.settings.k_max,
        ),
        mu_star: ev_star.report.mu_star,
        mu_star_lanczos: ev_star.report.mu_star_lanczos,
        j_star: inner.value(),
        j_star_terms: inner.rollout.cost,
        j_nominal: ev_star.report.nominal_cost.total,
        certificate: CertificateInfo {
            concave: true,
            stages: base.game.steps(),
            min_pivot: inner.riccati.min_pivot,
        },
        inner: InnerInfo {
            iterations: inner.iterations,
            residuals: inner.residuals.clone(),
        },
        outer: OuterInfo {
            iterations: solution.history.len(),
            projected_gradient: solution.projected_gradient,
            gradient: solution.gradient.clone(),
            reduced_hessian_eigenvalues: eigenvalues,
            reduced_hessian_free_eigenvalues: free_eigenvalues,
            history: solution.history.clone(),
            inner_iterations: solution.inner_iterations,
            stopped_on: solution.stopped_on,
        },
        bisection: steps,
        comparison: rows,
        proposition1: PropositionPair {
            k0: proposition_report(&config, &k0, mu),
            k_star: proposition_report(&config, &k_star, mu),
        },
        integrator: IntegratorInfo {
            method: config.integrator.method.to_string(),
            startup: config.integrator.startup.to_string(),
            tau: base.game.tau(),
            steps: base.game.steps(),
            tf: base.game.grid.tf,
        },
        timings: Timings {
            setup: t_setup,
            solve: t_solve,
            evaluation: t_eval,
            total: t_start.elapsed().as_secs_f64(),
        },
        files: written
            .iter()
            .map(|p| p.strip_prefix(dir).unwrap_or(p).display().to_string())
            .chain(std::iter::once("result.json".to_string()))
            .collect(),
        config: serde_json::to_value(&config)?,
    };
    write_json(&dir.join("result.json"), &result)?;
    let stale = dir.join("failure.json");
    if stale.exists() {
        std::fs::remove_file(stale)?;
    }
    let fmu_files = match &fmu_plan {
        Some(plan) => {
            let tuning = Tuning::from_json(
                &serde_json::to_value(&result)?,
                &dir.join("result.json").display().to_string(),
            )?;
            let phi = std::fs::read(dir.join("phi_star.csv"))?;
            let written = bundle::write_bundle(plan, &tuning, &phi)?;
            warn_if_not_attained(&tuning);
            println!(
                "bundle {}: {} GUID {}, {} GUID {}, {} GUID {} (playing φ*), {}",
                written.ssp.parent().unwrap_or(Path::new(".")).display(),
                bundle::PID_FMU,
                written.pid.guid,
                bundle::PLANT_FMU,
                written.plant.guid,
                bundle::FAULTS_FMU,
                written.faults.guid,
                bundle::SSP
            );
            written.files
        }
        None => Vec::new(),
    };

    if status == "bound_not_attained" {
        eprintln!("warning: {message}");
    }
    for (when, list) in [
        ("nominally", &ev_star.report.limit_violations_nominal),
        ("under φ*", &ev_star.report.limit_violations_worst),
    ] {
        for v in list {
            eprintln!("warning: k* {when}: limit violated: {v}");
        }
    }
    println!("{message}");
    println!(
        "k*: KP = {:?}, KD = {:?}, KI = {:?}",
        result.gains.kp, result.gains.kd, result.gains.ki
    );
    println!(
        "μ = {mu:.6} (γ = {:.6}), V_μ(k*) = J_μ(k*, φ*) = {:.6}, {}, certificate: all {} stages negative definite",
        mu.sqrt(),
        result.j_star,
        result.mu_star.map_or("μ*(k*) = -".into(), |m| mu_star_line(
            "μ*(k*)",
            m,
            result.mu_star_lanczos.as_ref()
        )),
        result.certificate.stages
    );
    if !result.gains_on_bounds.is_empty() {
        let names: Vec<String> = result
            .gains_on_bounds
            .iter()
            .map(|h| format!("{} = {} ({})", h.gain, h.value, h.bound))
            .collect();
        println!("gains on the box: {}", names.join(", "));
    }
    let builds = faultpid::synthesis::bisection::model_builds(&result.bisection);
    println!(
        "{} feasibility tests, {:.2} s (set-up {:.2} s, solve {:.2} s, evaluation {:.2} s); the tests built {}",
        result.bisection.len(),
        result.timings.total,
        t_setup,
        t_solve,
        t_eval,
        builds.describe()
    );
    println!("\n{table}");
    println!(
        "wrote {} files to {} (result.json last)",
        result.files.len(),
        dir.display()
    );
    for f in fmu_files {
        println!("wrote {}", f.display());
    }
    Ok(())
}
