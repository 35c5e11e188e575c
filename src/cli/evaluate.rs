//! `faultpid evaluate`: the analysis of SPEC §8 for any gains — `V_μ(k)` (or "not concave"),
//! μ*(k), nominal error, settling time, peak torque, and the worst-case faults φ* when certified.

use super::args::{parse_joint_values, unsupported_dof};
use super::synthesis_out::{write_evaluation, write_json, write_phi_csv};
use super::synthesize::{CaseArgs, progress_bar};
use anyhow::{Result, bail};
use clap::Args;
use faultpid::config::Config;
use faultpid::report::IntegratorInfo;
use faultpid::synthesis::report::{
    EvaluationReport, comparison_table, evaluate, mu_star_line, solver,
};
use serde::Serialize;
use std::path::PathBuf;

/// Arguments of `faultpid evaluate`.
#[derive(Debug, Args)]
pub struct EvaluateArgs {
    #[command(flatten)]
    case: CaseArgs,
    /// Proportional gains `a,b,c` (default: the config's).
    #[arg(long, value_name = "A,B,C", allow_hyphen_values = true)]
    kp: Option<String>,
    /// Derivative gains `a,b,c`.
    #[arg(long, value_name = "A,B,C", allow_hyphen_values = true)]
    kd: Option<String>,
    /// Integral gains `a,b,c`.
    #[arg(long, value_name = "A,B,C", allow_hyphen_values = true)]
    ki: Option<String>,
    /// Fault penalty μ (default: the config's `objective.mu`, which must then be > 0).
    #[arg(long, value_name = "MU")]
    mu: Option<f64>,
    /// Output directory.
    #[arg(long, value_name = "DIR", default_value = "out/evaluate")]
    out: PathBuf,
    /// Skip the PNG/SVG plots.
    #[arg(long)]
    no_plots: bool,
}

#[derive(Serialize)]
struct EvaluationFile<'a> {
    #[serde(flatten)]
    report: &'a EvaluationReport,
    case: String,
    integrator: IntegratorInfo,
    config: serde_json::Value,
}

/// Run `faultpid evaluate`.
pub fn run(args: EvaluateArgs) -> Result<()> {
    let (mut config, case_name) = args.case.load()?;
    if let Some(kp) = &args.kp {
        config.controller.kp = parse_joint_values(kp, "--kp", config.dof())?;
    }
    if let Some(kd) = &args.kd {
        config.controller.kd = parse_joint_values(kd, "--kd", config.dof())?;
    }
    if let Some(ki) = &args.ki {
        config.controller.ki = parse_joint_values(ki, "--ki", config.dof())?;
    }
    if let Some(mu) = args.mu {
        config.objective.mu = mu;
    }
    config.validate()?;
    let mu = config.objective.mu;
    if mu <= 0.0 {
        bail!("--mu: the fault penalty μ must be > 0 (give --mu or objective.mu), got {mu}");
    }
    faultpid::with_dof!(config.dof(), N => run_with::<N>(&args, &config, case_name), else Err(unsupported_dof(config.dof())))
}

/// `faultpid evaluate` for an `N`-joint robot.
fn run_with<const N: usize>(args: &EvaluateArgs, config: &Config, case_name: String) -> Result<()> {
    let config = config.clone();
    let mu = config.objective.mu;
    let k = config.gains::<N>();
    let bar = progress_bar();
    bar.set_message(format!("inner maximisation and μ*(k) at μ = {mu}"));
    let s = solver::<N>(&config, mu);
    let ev = evaluate(&config, &s, &k, "given", None, None);
    bar.finish_and_clear();

    let dir = &args.out;
    std::fs::create_dir_all(dir)?;
    let mut written = Vec::new();
    if let Some((t, _)) = &ev.worst {
        let p = dir.join("phi_star.csv");
        write_phi_csv(&p, &t.times, &t.faults)?;
        written.push(p);
    }
    write_evaluation(dir, &config, &k, &ev, "given", !args.no_plots, &mut written)?;
    let file = EvaluationFile {
        report: &ev.report,
        case: case_name,
        integrator: IntegratorInfo {
            method: config.integrator.method.to_string(),
            startup: config.integrator.startup.to_string(),
            tau: s.game.tau(),
            steps: s.game.steps(),
            tf: s.game.grid.tf,
        },
        config: serde_json::to_value(&config)?,
    };
    let json = dir.join("evaluation.json");
    write_json(&json, &file)?;
    written.push(json);

    let r = &ev.report;
    match r.value {
        Some(v) => println!(
            "V_μ(k) = max_φ J_μ(k, φ) = {v:.6} at μ = {mu} (γ = {:.6}); certified: every stage's φ-block negative definite",
            mu.sqrt()
        ),
        None => println!(
            "V_μ(k): {} (at μ = {mu})",
            r.not_certified.as_deref().unwrap_or("not certified")
        ),
    }
    if let Some(m) = r.mu_star {
        println!(
            "{}, the local L2 gain² about the nominal trajectory (γ* {} {:.6})",
            mu_star_line("μ*(k)", m, r.mu_star_lanczos.as_ref()),
            r.mu_star_lanczos.as_ref().map_or("=", |s| s.relation()),
            m.sqrt()
        );
    }
    println!("\n{}", comparison_table(std::slice::from_ref(r)));
    for p in written {
        println!("wrote {}", p.display());
    }
    Ok(())
}
