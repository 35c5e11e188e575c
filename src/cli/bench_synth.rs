//! `faultpid bench synth`: time per exact Newton iteration of the inner problem at N = 500 … 8000
//! (τ = 1 ms fixed, so the horizon grows with N and the cost must grow linearly), and the
//! end-to-end synthesis of the default case. A benchmark, not a test: it asserts nothing.

use anyhow::{Result, anyhow};
use faultpid::config::Config;
use faultpid::synthesis::model::build;
use faultpid::synthesis::report::solver;
use faultpid::synthesis::riccati::{backward, forward};
use std::time::Instant;

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

/// Medians over 7 runs of one exact Newton iteration's parts [ms]: model, Riccati, step,
/// rollout, total — for `config` at fault penalty `mu`, φ = 0, the initial gains.
fn newton_iteration(config: &Config, mu: f64) -> Result<Vec<f64>> {
    let s = solver::<3>(config, mu);
    let k = config.gains::<3>();
    let phi = s.game.zero_faults();
    let roll = s.game.rollout(&k, &phi)?;
    let mut parts = vec![Vec::new(); 5];
    for _ in 0..7 {
        let t0 = Instant::now();
        let model = build(&s.game, &s.inner_engine, &k, &phi, &roll.states);
        let t1 = Instant::now();
        let ric =
            backward(&model, 0.0).map_err(|e| anyhow!("not certified at stage {}", e.stage))?;
        let t2 = Instant::now();
        let dir = forward(&model, &ric, None);
        let t3 = Instant::now();
        let trial = s.step_faults(&phi, &dir, 1.0);
        std::hint::black_box(s.game.rollout(&k, &trial)?);
        let t4 = Instant::now();
        for (slot, (a, b)) in [(t0, t1), (t1, t2), (t2, t3), (t3, t4), (t0, t4)]
            .into_iter()
            .enumerate()
        {
            parts[slot].push((b - a).as_secs_f64() * 1e3);
        }
    }
    Ok(parts.into_iter().map(median).collect())
}

fn print_row(label: &str, tf: f64, m: &[f64]) {
    println!(
        "{label:>6} {tf:>10.1} {:>12.2} {:>12.2} {:>12.2} {:>12.2} {:>12.2}",
        m[0], m[1], m[2], m[3], m[4]
    );
}

/// Run the synthesis benchmark.
pub fn run() -> Result<()> {
    println!(
        "exact Newton iteration of the inner problem (paper case, K0, τ = 1 ms, φ = 0, μ = 3e5), median of 7"
    );
    println!(
        "{:>6} {:>10} {:>12} {:>12} {:>12} {:>12} {:>12}",
        "N", "tf [s]", "model [ms]", "Riccati [ms]", "step [ms]", "rollout [ms]", "total [ms]"
    );
    let mut per_stage = Vec::new();
    for steps in [500usize, 1000, 2000, 4000, 8000] {
        let mut config = Config::default();
        config.horizon.steps = steps;
        config.horizon.tf = steps as f64 * 1e-3;
        config.validate()?;
        let m = newton_iteration(&config, 3e5)?;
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
    let m = newton_iteration(&engineering, 3e5)?;
    print_row(
        &engineering.horizon.steps.to_string(),
        engineering.horizon.tf,
        &m,
    );

    println!(
        "\nend-to-end synthesis of the default case (μ*(K0), bracket search, bisection; no evaluation or files)"
    );
    let config = Config::default();
    let t = Instant::now();
    let base = solver::<3>(&config, 0.0);
    let k0 = config.gains::<3>();
    let (mu0, _) = base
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
        "{secs:.2} s, {} feasibility tests: {outcome}",
        b.steps.len()
    );
    Ok(())
}
