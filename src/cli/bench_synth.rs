//! `faultpid bench synth`: time per exact Newton iteration of the inner problem at N = 500 … 8000
//! (τ = 1 ms fixed, so the horizon grows with N and the cost must grow linearly), and the
//! end-to-end synthesis of the default case with its Newton iterations per feasibility test. With
//! `--config F`: the Newton iteration of that robot's game at its own horizon, and the cost of one
//! stage derivative (Jacobian, contracted Hessian, hyper-dual passes) of the inner and the outer
//! problem. Both forms also time an outer Newton step's own work (model over `(x, k, φ)`,
//! Riccati, prediction), and the inner build's thread scaling: on one thread against all, alone and
//! with the Riccati sweep streamed behind it, in the same runs; `--config F` also times one
//! Hessian–vector product, the operator of μ*(k)'s Lanczos. With `--scaling --config F…`: µs per
//! stage (model, Riccati) of each robot at N = 500 … 8000. A benchmark, not a test: it asserts
//! nothing.

use anyhow::{Result, anyhow};
use faultpid::config::Config;
use faultpid::controller::Gains;
use faultpid::robot::Robot;
use faultpid::synthesis::Solver;
use faultpid::synthesis::game::{FaultPath, Rollout};
use faultpid::synthesis::hessian::HessianProducts;
use faultpid::synthesis::model::{BuildPoint, build, build_on, default_threads};
use faultpid::synthesis::report::{mu_star_line, solver};
use faultpid::synthesis::riccati::{backward, forward};
use faultpid::synthesis::stage::{Contraction, Point, StageDerivatives, StageEngine};
use nalgebra::DVector;
use std::time::Instant;

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

/// Push the laps between consecutive `marks` into `parts[0..]`, and the whole span into the slot
/// after them (ms).
fn record_laps(parts: &mut [Vec<f64>], marks: &[Instant]) {
    let ms = |a: Instant, b: Instant| (b - a).as_secs_f64() * 1e3;
    for (slot, pair) in marks.windows(2).enumerate() {
        parts[slot].push(ms(pair[0], pair[1]));
    }
    parts[marks.len() - 1].push(ms(marks[0], marks[marks.len() - 1]));
}

/// The point every timing here builds at: the solver of `config` at fault penalty `mu`, its
/// initial gains, φ = 0, and the rollout there.
struct Start<const N: usize> {
    solver: Solver<Robot<N>, N>,
    k: Gains<f64, N>,
    phi: FaultPath<N>,
    roll: Rollout<N>,
}

impl<const N: usize> Start<N> {
    fn new(config: &Config, mu: f64) -> Result<Self> {
        let solver = solver::<N>(config, mu);
        let k = config.gains::<N>();
        let phi = solver.game.zero_faults();
        let roll = solver.game.rollout(&k, &phi)?;
        Ok(Start {
            solver,
            k,
            phi,
            roll,
        })
    }

    /// The build point with `engine` (the inner or the outer layout).
    fn at<'a>(&'a self, engine: &'a StageEngine<Robot<N>, N>) -> BuildPoint<'a, Robot<N>, N> {
        BuildPoint {
            game: &self.solver.game,
            engine,
            k: &self.k,
            phi: &self.phi,
            states: &self.roll.states,
        }
    }
}

/// Medians over `runs` runs of one exact Newton iteration's parts [ms]: model, Riccati, step,
/// rollout, total — for `config` at fault penalty `mu`, φ = 0, the initial gains — and, with
/// `as_solved`, the iteration as the inner solve runs it: the model with the Riccati sweep behind
/// the build (its RK4 evaluations kept for the outer step), the step and the rollout.
fn newton_iteration<const N: usize>(
    config: &Config,
    mu: f64,
    runs: usize,
    as_solved: bool,
) -> Result<Vec<f64>> {
    let start = Start::<N>::new(config, mu)?;
    let (s, k, phi, roll) = (&start.solver, &start.k, &start.phi, &start.roll);
    let at = start.at(&s.inner_engine);
    let mut parts = vec![Vec::new(); 5];
    let mut solved = Vec::new();
    for _ in 0..runs {
        let t0 = Instant::now();
        let model = build(&s.game, &s.inner_engine, k, phi, &roll.states);
        let t1 = Instant::now();
        let ric =
            backward(&model, 0.0).map_err(|e| anyhow!("not certified at stage {}", e.stage))?;
        let t2 = Instant::now();
        let dir = forward(&model, &ric, None);
        let t3 = Instant::now();
        let trial = s.step_faults(phi, &dir, 1.0);
        std::hint::black_box(s.game.rollout(k, &trial)?);
        let t4 = Instant::now();
        record_laps(&mut parts, &[t0, t1, t2, t3, t4]);
        if !as_solved {
            continue;
        }
        let t5 = Instant::now();
        let built = at.with_backward(default_threads(), None, true);
        let ric = built
            .riccati
            .map_err(|e| anyhow!("not certified at stage {}", e.stage))?;
        let dir = forward(&built.model, &ric, None);
        let trial = s.step_faults(phi, &dir, 1.0);
        std::hint::black_box(s.game.rollout(k, &trial)?);
        solved.push((Instant::now() - t5).as_secs_f64() * 1e3);
    }
    let mut medians: Vec<f64> = parts.into_iter().map(median).collect();
    if as_solved {
        medians.push(median(solved));
    }
    Ok(medians)
}

/// Median time of one Hessian–vector product [ms] — the operator Lanczos applies for μ*(k),
/// [`HessianProducts`] — with the inner model at `config`'s initial gains, φ = 0 and fault
/// penalty `mu`: `runs` rounds of ten products, the direction renewed from each result.
fn hessian_product<const N: usize>(config: &Config, mu: f64, runs: usize) -> Result<f64> {
    let start = Start::<N>::new(config, mu)?;
    let s = &start.solver;
    let model = build(
        &s.game,
        &s.inner_engine,
        &start.k,
        &start.phi,
        &start.roll.states,
    );
    let dim = s.game.faults_per_stage() * s.game.steps();
    let mut products = HessianProducts::new(&model);
    let mut v = vec![1.0 / (dim as f64).sqrt(); dim];
    let mut hv = vec![0.0; dim];
    let mut times = Vec::new();
    for _ in 0..runs * 10 {
        let t0 = Instant::now();
        products.apply(&v, &mut hv);
        times.push((Instant::now() - t0).as_secs_f64() * 1e3);
        let norm = hv.iter().map(|x| x * x).sum::<f64>().sqrt().max(1e-300);
        v.iter_mut().zip(&hv).for_each(|(a, b)| *a = b / norm);
    }
    Ok(median(times))
}

/// Medians over `runs` runs of an outer Newton step's own work [ms] — the model over `(x, k, φ)`,
/// its Riccati pass (the reduced Hessian in k), the prediction of φ for a step δk — and their
/// total, at the same point as [`newton_iteration`]; then the model and Riccati pass as the
/// solver runs them: the sweep behind the build, and the RK4 evaluations of sampled and
/// one-sample-delay stages taken from the inner build at the same point (untimed); and the build
/// an inner solve makes ahead for the outer step (the model over `(x, k, φ)`, its cut to
/// `(x, φ)` and both sweeps behind the build), which replaces that inner build and this one when
/// the solve guesses its last build right. The inner re-solve of the line search is not
/// included: it is inner Newton iterations.
fn outer_step<const N: usize>(config: &Config, mu: f64, runs: usize) -> Result<Vec<f64>> {
    let start = Start::<N>::new(config, mu)?;
    let (s, k, phi, roll) = (&start.solver, &start.k, &start.phi, &start.roll);
    let dk = DVector::from_element(3 * N, 1.0);
    let at = |engine| start.at(engine);
    let mut parts = vec![Vec::new(); 4];
    let mut solver_runs = Vec::new();
    let mut ahead_runs = Vec::new();
    for _ in 0..runs {
        let t0 = Instant::now();
        let model = build(&s.game, &s.outer_engine, k, phi, &roll.states);
        let t1 = Instant::now();
        let ric =
            backward(&model, 0.0).map_err(|e| anyhow!("not certified at stage {}", e.stage))?;
        let t2 = Instant::now();
        std::hint::black_box(forward(&model, &ric, Some(&dk)));
        let t3 = Instant::now();
        record_laps(&mut parts, &[t0, t1, t2, t3]);
        let nodes = at(&s.inner_engine)
            .with_backward(default_threads(), None, true)
            .nodes;
        let t4 = Instant::now();
        std::hint::black_box(at(&s.outer_engine).with_backward(default_threads(), nodes, false));
        solver_runs.push((Instant::now() - t4).as_secs_f64() * 1e3);
        let t5 = Instant::now();
        std::hint::black_box(
            at(&s.outer_engine).with_backward_and_cut(default_threads(), s.inner_engine.layout()),
        );
        ahead_runs.push((Instant::now() - t5).as_secs_f64() * 1e3);
    }
    let mut medians: Vec<f64> = parts.into_iter().map(median).collect();
    medians.push(median(solver_runs));
    medians.push(median(ahead_runs));
    Ok(medians)
}

/// The header of [`outer_step`]'s rows.
fn print_outer_header() {
    println!(
        "{:>6} {:>12} {:>12} {:>12} {:>12}   {:>12} {:>12}",
        "", "model", "Riccati", "prediction", "total", "as solved", "made ahead",
    );
    println!("(as solved: model + Riccati streamed, the inner build's RK4 evaluations reused;");
    println!(
        " made ahead: the inner solve's last build over (x, k, φ), its cut to (x, φ), both sweeps streamed)"
    );
}

/// One row of [`outer_step`]'s medians.
fn print_outer(label: &str, m: &[f64]) {
    println!(
        "{label:>6} {:>12.2} {:>12.2} {:>12.2} {:>12.2}   {:>12.2} {:>12.2}",
        m[0], m[1], m[2], m[3], m[4], m[5]
    );
}

/// Medians over `runs` runs [ms] of the inner problem's model build and of the build with the
/// Riccati sweep streamed behind it, each on one thread and on `threads` threads, interleaved in
/// the same runs so that the host's drift falls on both alike: `[build on 1, build on threads,
/// streamed on 1, streamed on threads]`. Their ratios are the build's thread scaling.
fn thread_scaling<const N: usize>(
    config: &Config,
    mu: f64,
    runs: usize,
    threads: usize,
) -> Result<[f64; 4]> {
    let start = Start::<N>::new(config, mu)?;
    let (s, k, phi, roll) = (&start.solver, &start.k, &start.phi, &start.roll);
    let at = start.at(&s.inner_engine);
    let mut laps: [Vec<f64>; 4] = Default::default();
    let ms = |t: Instant| (Instant::now() - t).as_secs_f64() * 1e3;
    for _ in 0..runs {
        for (slot, on) in [(0, 1), (1, threads)] {
            let t = Instant::now();
            std::hint::black_box(build_on(&s.game, &s.inner_engine, k, phi, &roll.states, on));
            laps[slot].push(ms(t));
        }
        for (slot, on) in [(2, 1), (3, threads)] {
            let t = Instant::now();
            let built = at.with_backward(on, None, true);
            built
                .riccati
                .map_err(|e| anyhow!("not certified at stage {}", e.stage))?;
            laps[slot].push(ms(t));
        }
    }
    Ok(laps.map(median))
}

/// The header of [`thread_scaling`]'s rows.
fn print_scaling_header(threads: usize) {
    println!(
        "{:>6} {:>12} {:>12} {:>10}   {:>12} {:>12} {:>10}",
        "",
        "model, 1",
        format!("model, {threads}"),
        "speed-up",
        "streamed, 1",
        format!("streamed, {threads}"),
        "speed-up",
    );
}

/// One row of [`thread_scaling`]'s medians, with the speed-ups.
fn print_scaling(label: &str, m: &[f64; 4]) {
    println!(
        "{label:>6} {:>12.2} {:>12.2} {:>10.2}   {:>12.2} {:>12.2} {:>10.2}",
        m[0],
        m[1],
        m[0] / m[1],
        m[2],
        m[3],
        m[2] / m[3]
    );
}

/// One row of [`newton_iteration`]'s medians.
fn print_row(label: &str, tf: f64, m: &[f64]) {
    println!(
        "{label:>6} {tf:>10.1} {:>12.2} {:>12.2} {:>12.2} {:>12.2} {:>12.2}   {:>12.2}",
        m[0], m[1], m[2], m[3], m[4], m[5]
    );
}

/// What [`newton_iteration`]'s last column is.
fn print_row_note() {
    println!(
        "(as solved: model + Riccati streamed, step, rollout, as the inner solve runs an iteration)"
    );
}

/// Median µs of one stage's Jacobians and of its contracted Hessian, over the first stages of
/// the rollout under the initial gains (unit contraction weights: the cost does not depend on
/// them).
fn stage_costs<const N: usize>(
    s: &Solver<Robot<N>, N>,
    engine: &StageEngine<Robot<N>, N>,
    config: &Config,
) -> Result<(f64, f64)> {
    let k = config.gains::<N>();
    let phi = s.game.zero_faults();
    let roll = s.game.rollout(&k, &phi)?;
    let layout = engine.layout();
    let w = Contraction {
        c_g: DVector::from_element(layout.n(), 1.0),
        c_f: DVector::from_element(layout.n(), 1.0),
        omega: DVector::from_element(N, 1.0),
    };
    let mut out = StageDerivatives::new(layout);
    let stages = s.game.steps().min(50);
    let (mut first, mut second) = (Vec::new(), Vec::new());
    for (i, (x, phi_i)) in roll.states.iter().zip(&phi).take(stages).enumerate() {
        let p = Point {
            x: *x,
            z: nalgebra::SMatrix::zeros(),
            k,
            phi: *phi_i,
        };
        let t0 = Instant::now();
        engine.first_order(s.game.kind(i), &p, &mut out);
        let t1 = Instant::now();
        engine.second_order(s.game.kind(i), &p, &w, &mut out);
        let t2 = Instant::now();
        std::hint::black_box(&out);
        first.push((t1 - t0).as_secs_f64() * 1e6);
        second.push((t2 - t1).as_secs_f64() * 1e6);
    }
    Ok((median(first), median(second)))
}

/// `bench synth --config F` for an `N`-joint robot.
fn run_config<const N: usize>(config: &Config) -> Result<()> {
    // μ = 2 μ*(K0), where the bracket search starts: the inner problem is concave there.
    let (mu_star, lanczos) = solver::<N>(config, 0.0)
        .mu_star(&config.gains::<N>())
        .ok_or_else(|| anyhow!("the nominal loop diverges under K0"))?;
    let mu = 2.0 * mu_star;
    let s = solver::<N>(config, mu);
    println!(
        "robot: {} ({N} joints), method {:?}, N = {}, τ = {} s, {} fault inputs per stage",
        super::bench::robot_label(config),
        config.integrator.method,
        config.horizon.steps,
        s.game.tau(),
        s.game.faults_per_stage()
    );
    println!(
        "{}",
        mu_star_line("μ*(K0)", mu_star, Some(&lanczos.state()))
    );
    println!(
        "one stage derivative (median over the first 50 stages, µs): inputs, Jacobians, contracted Hessian"
    );
    for (label, engine) in [
        ("inner (x, φ)", &s.inner_engine),
        ("outer (x, k, φ)", &s.outer_engine),
    ] {
        let (jac, hess) = stage_costs::<N>(&s, engine, config)?;
        let passes = engine.second_order_passes(s.game.kind(s.game.steps() - 1));
        let gradient = if passes.gradient > 0 {
            format!(
                " + {} dual passes of the robot's inverse-dynamics gradient",
                passes.gradient
            )
        } else {
            String::new()
        };
        println!(
            "{label:>16} {:>6} {jac:>12.1} {hess:>14.1}   ({} hyper-dual passes{gradient})",
            engine.layout().ny(),
            passes.hyper_dual
        );
    }
    // Beyond 3 joints one iteration takes seconds to minutes: one run, not a median.
    let runs = if N <= 3 { 7 } else { 1 };
    println!(
        "exact Newton iteration of the inner problem (K0, φ = 0, μ = 2 μ*(K0) = {mu:.6}), median of {runs} [ms]\n{:>6} {:>10} {:>12} {:>12} {:>12} {:>12} {:>12}   {:>12}",
        "N", "tf [s]", "model", "Riccati", "step", "rollout", "total", "as solved"
    );
    print_row_note();
    let m = newton_iteration::<N>(config, mu, runs, true)?;
    print_row(&config.horizon.steps.to_string(), config.horizon.tf, &m);
    println!(
        "an outer Newton step's own work at the same point (over (x, k, φ); its inner re-solve not included), median of {runs} [ms]"
    );
    let m = outer_step::<N>(config, mu, runs)?;
    print_outer_header();
    print_outer(&config.horizon.steps.to_string(), &m);
    let threads = default_threads();
    println!(
        "the inner model's build on one thread and on {threads} (alone, and with the Riccati sweep streamed behind it), interleaved, median of {runs} [ms]"
    );
    print_scaling_header(threads);
    let m = thread_scaling::<N>(config, mu, runs, threads)?;
    print_scaling(&config.horizon.steps.to_string(), &m);
    println!(
        "one Hessian–vector product (Lanczos' operator for μ*(k); K0, φ = 0), median of {} [ms]: {:.3}",
        runs * 10,
        hessian_product::<N>(config, mu, runs)?
    );
    Ok(())
}

/// Run the synthesis benchmark: the built-in cases, or with `config` that robot's game.
pub fn run(config: Option<&Config>) -> Result<()> {
    if let Some(config) = config {
        return faultpid::with_dof!(config.dof(), N => run_config::<N>(config), else Err(super::args::unsupported_dof(config.dof())));
    }
    println!(
        "exact Newton iteration of the inner problem (paper case, K0, τ = 1 ms, φ = 0, μ = 3e5), median of 7"
    );
    println!(
        "{:>6} {:>10} {:>12} {:>12} {:>12} {:>12} {:>12}   {:>12}",
        "N",
        "tf [s]",
        "model [ms]",
        "Riccati [ms]",
        "step [ms]",
        "rollout [ms]",
        "total [ms]",
        "as solved"
    );
    print_row_note();
    let mut per_stage = Vec::new();
    for steps in [500usize, 1000, 2000, 4000, 8000] {
        let mut config = Config::default();
        config.horizon.steps = steps;
        config.horizon.tf = steps as f64 * 1e-3;
        config.validate()?;
        let m = newton_iteration::<3>(&config, 3e5, 7, true)?;
        per_stage.push(m[4] / steps as f64 * 1e3);
        print_row(&steps.to_string(), config.horizon.tf, &m);
    }
    println!(
        "µs per stage: {}",
        per_stage
            .iter()
            .map(|x| format!("{x:.2}"))
            .collect::<Vec<_>>()
            .join(", ")
    );

    println!(
        "\nthe same for the engineering case's game (sampled: RK4 stages, actuator faults; K0, μ = 3e5)"
    );
    let engineering = Config::engineering();
    let m = newton_iteration::<3>(&engineering, 3e5, 7, true)?;
    print_row(
        &engineering.horizon.steps.to_string(),
        engineering.horizon.tf,
        &m,
    );
    println!(
        "\nan outer Newton step's own work at the same points (over (x, k, φ); its inner re-solve not included), median of 7 [ms]"
    );
    let paper = Config::default();
    print_outer_header();
    for (label, config) in [("paper", &paper), ("eng.", &engineering)] {
        let m = outer_step::<3>(config, 3e5, 7)?;
        print_outer(label, &m);
    }

    let threads = default_threads();
    println!(
        "\nthe inner model's build on one thread and on {threads} (alone, and with the Riccati sweep streamed behind it), interleaved, median of 7 [ms]"
    );
    print_scaling_header(threads);
    for (label, config) in [("paper", &paper), ("eng.", &engineering)] {
        let m = thread_scaling::<3>(config, 3e5, 7, threads)?;
        print_scaling(label, &m);
    }

    println!(
        "\nend-to-end synthesis of the default case (μ*(K0), bracket search, bisection; no evaluation or files)"
    );
    let config = Config::default();
    let t = Instant::now();
    let base = solver::<3>(&config, 0.0);
    let k0 = config.gains::<3>();
    let (mu0, lanczos0) = base
        .mu_star(&k0)
        .ok_or_else(|| anyhow!("nominal loop diverges"))?;
    let b = base.bisect(&k0, config.synthesis.start_factor * mu0, |_| {});
    let secs = t.elapsed().as_secs_f64();
    let outcome = match &b.outcome {
        faultpid::synthesis::bisection::BisectionOutcome::Attained { mu_min, .. } => {
            format!("attained, μ_min = {mu_min:.6}")
        }
        faultpid::synthesis::bisection::BisectionOutcome::NotAttained { mu_floor, .. } => {
            format!("bound not attained (floor μ = {mu_floor:.6e})")
        }
        other => format!("{other:?}").chars().take(80).collect(),
    };
    println!(
        "{secs:.2} s, {} feasibility tests: {outcome}; {}",
        b.steps.len(),
        mu_star_line("μ*(K0)", mu0, Some(&lanczos0.state()))
    );
    print_tests(&b.steps);
    Ok(())
}

/// Where an end-to-end synthesis spent its time: per feasibility test its seconds, its Newton
/// iterations (inner, on φ; outer, on k), and the second-order models it built with their time
/// (the builds are most of the time, and more than the iterations: each inner solve's certifying
/// last build and every rejected line-search trial build too).
fn print_tests(steps: &[faultpid::synthesis::bisection::BisectionStep]) {
    let inner: usize = steps.iter().map(|s| s.inner_iterations).sum();
    let outer: usize = steps.iter().map(|s| s.outer_iterations).sum();
    let builds = faultpid::synthesis::bisection::model_builds(steps);
    let seconds: f64 = steps.iter().map(|s| s.seconds).sum();
    println!(
        "Newton iterations: {inner} inner, {outer} outer; built {}, of {seconds:.2} s in the tests",
        builds.describe()
    );
    println!(
        "per test: phase, μ, s, Newton iterations (inner, outer), models built (inner, outer) and moved to its μ, their s"
    );
    for s in steps {
        let placed = s.placed_at_mu_star.map_or(String::new(), |m| {
            format!("  (re-based: start_factor·μ*(k₁), μ*(k₁) ≥ {m:.6})")
        });
        let b = &s.model_builds;
        println!(
            "  {:>9} {:>14.6e} {:>8.2} {:>5} {:>5} {:>6} {:>5} {:>5} {:>8.2}{placed}",
            s.phase,
            s.mu,
            s.seconds,
            s.inner_iterations,
            s.outer_iterations,
            b.inner,
            b.outer,
            b.reused,
            b.inner_seconds + b.outer_seconds + b.reused_seconds
        );
    }
}

/// Per-stage costs [µs] of one exact Newton iteration (model, Riccati) of `config`'s game at
/// N = 500 … 8000 (τ fixed at the config's, so the horizon grows with N), μ = 2 μ*(K0).
fn scaling_row<const N: usize>(config: &Config) -> Result<()> {
    let (mu_star, _) = solver::<N>(config, 0.0)
        .mu_star(&config.gains::<N>())
        .ok_or_else(|| anyhow!("the nominal loop diverges under K0"))?;
    let tau = config.horizon.tf / config.horizon.steps as f64;
    let mut cells = Vec::new();
    for steps in [500usize, 1000, 2000, 4000, 8000] {
        let mut c = config.clone();
        c.horizon.steps = steps;
        c.horizon.tf = steps as f64 * tau;
        c.validate()?;
        let runs = if N <= 3 { 3 } else { 1 };
        let m = newton_iteration::<N>(&c, 2.0 * mu_star, runs, false)?;
        let per = |ms: f64| ms / steps as f64 * 1e3;
        cells.push(format!("{:>7.1} {:>6.1}", per(m[0]), per(m[1])));
    }
    println!(
        "{:>28} {N:>3} {:>9?}  {}",
        super::bench::robot_label(config),
        config.integrator.method,
        cells.join("  ")
    );
    Ok(())
}

/// `bench synth --scaling`: [`scaling_row`] for each robot.
pub fn run_scaling(configs: &[Config]) -> Result<()> {
    println!(
        "µs per stage of one exact Newton iteration (model, Riccati), K0, φ = 0, μ = 2 μ*(K0)\n{:>28} {:>3} {:>9}  {}",
        "robot",
        "n",
        "method",
        [500, 1000, 2000, 4000, 8000]
            .map(|n| format!("{:>14}", format!("N = {n}")))
            .join("  ")
    );
    for config in configs {
        faultpid::with_dof!(config.dof(), N => scaling_row::<N>(config), else Err(super::args::unsupported_dof(config.dof())))?;
    }
    Ok(())
}
