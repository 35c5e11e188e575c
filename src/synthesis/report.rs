//! What the synthesis reports (SPEC §8) for the configured robot (any joint count `N`): the
//! evaluation of any gains — `V_μ(k)` or "not concave", μ*(k), nominal and worst-case performance,
//! Proposition 1's diagnostics — and the conversion of game rollouts into the core's trajectories
//! (for CSVs, plots and metrics).

use super::game::{FaultPath, Rollout};
use super::inner::InnerSolution;
use super::lanczos::{LanczosResult, LanczosState};
use super::proposition::{self, PropositionInputs, PropositionReport};
use super::{Game, Settings, Solver};
use crate::config::{Config, DOF};
use crate::controller::Gains;
use crate::faults::FaultVector;
use crate::limits::{LimitViolation, violations};
use crate::metrics::{Performance, performance};
use crate::objective::CostBreakdown;
use crate::report::GainsInfo;
use crate::robot::{Robot, RobotDescription};
use crate::simulation::{Case, Trajectory};
use serde::Serialize;

/// The gains published in the paper (for comparison only, SPEC §2; the 3-joint paper robot).
pub fn paper_gains() -> Gains<f64, DOF> {
    Gains::new(
        [126.6367, 103.1782, 10.9068].into(),
        [50.3292, 4.0766, 42.3659].into(),
        [45.9922, 79.7230, 33.0817].into(),
    )
}

/// The paper's gains when the configured robot is the paper's (cylindrical, 3 joints).
pub fn paper_gains_for<const N: usize>(config: &Config) -> Option<Gains<f64, N>> {
    if !matches!(config.robot_description(), RobotDescription::Cylindrical(_)) || N != DOF {
        return None;
    }
    Some(Gains::from_flat(&paper_gains().to_flat()))
}

/// Names of the flat gains `[KP1..n, KD1..n, KI1..n]` of an `n`-joint robot.
pub fn gain_names(n: usize) -> Vec<String> {
    ["KP", "KD", "KI"]
        .iter()
        .flat_map(|g| (1..=n).map(move |j| format!("{g}{j}")))
        .collect()
}

/// Gains as the report's diagonals.
pub fn gains_info<const N: usize>(k: &Gains<f64, N>) -> GainsInfo {
    GainsInfo {
        kp: k.kp.iter().copied().collect(),
        kd: k.kd.iter().copied().collect(),
        ki: k.ki.iter().copied().collect(),
    }
}

/// The solver of a config's case at fault penalty μ.
pub fn solver<const N: usize>(config: &Config, mu: f64) -> Solver<Robot<N>, N> {
    let case = config.case();
    let actuator =
        config.synthesis.actuator_faults && case.closed_loop.channels.has_actuator_faults();
    Solver::new(
        Game::from_case(&case, mu, actuator),
        Settings::from_config(config),
    )
}

/// A rollout as a core trajectory (φ held after the last stage, as a co-simulation master holds
/// the last input).
pub fn trajectory<const N: usize>(
    game: &Game<Robot<N>, N>,
    roll: &Rollout<N>,
    phi: &[FaultVector<f64, N>],
) -> Trajectory<N> {
    let mut faults = phi.to_vec();
    faults.push(phi.last().copied().unwrap_or_else(FaultVector::zeros));
    Trajectory {
        times: (0..=game.steps()).map(|i| game.grid.time(i)).collect(),
        states: roll.states.clone(),
        faults,
    }
}

/// A gain on a box bound.
#[derive(Debug, Clone, Serialize)]
pub struct BoundHit {
    /// Gain name (`KP1` … `KI3`).
    pub gain: String,
    /// `lower` or `upper`.
    pub bound: &'static str,
    /// The value.
    pub value: f64,
}

/// The gains sitting on a bound of the box (relative tolerance 1e-9).
pub fn bounds_hit(k: &[f64], lo: &[f64], hi: &[f64]) -> Vec<BoundHit> {
    let names = gain_names(k.len() / 3);
    k.iter()
        .enumerate()
        .filter_map(|(j, &v)| {
            let tol = 1e-9 * v.abs().max(lo[j]);
            if (v - lo[j]).abs() <= tol {
                Some(BoundHit {
                    gain: names[j].clone(),
                    bound: "lower",
                    value: v,
                })
            } else if (v - hi[j]).abs() <= tol {
                Some(BoundHit {
                    gain: names[j].clone(),
                    bound: "upper",
                    value: v,
                })
            } else {
                None
            }
        })
        .collect()
}

/// Proposition 1's inputs for gains `k` at μ (‖q‖, ‖q̂‖ at the initial state). Its bounds
/// (the paper's Table 3 constants) exist for the cylindrical robot only: `None` for a URDF robot.
pub fn proposition_report<const N: usize>(
    config: &Config,
    k: &Gains<f64, N>,
    mu: f64,
) -> Option<PropositionReport> {
    let RobotDescription::Cylindrical(params) = config.robot_description() else {
        return None;
    };
    let t3 = crate::robot::CylindricalRobot::new(params).table3_constants();
    let case = config.case::<N>();
    let x0 = case.initial_state();
    let fv = crate::config::matrix::<DOF>(&config.channels.fv);
    Some(proposition::evaluate(&PropositionInputs {
        kd_min: k.kd.min(),
        kd_max: k.kd.max(),
        ki_min: k.ki.min(),
        ki_max: k.ki.max(),
        a1: t3.a1,
        c1: t3.c1,
        d1: t3.d1,
        q_norm: case.q0.norm(),
        q_hat_norm: x0.column(0).norm(),
        fv_sigma: fv.singular_values().max(),
        mu,
    }))
}

/// The evaluation of one set of gains at μ (SPEC §8).
#[derive(Debug, Clone, Serialize)]
pub struct EvaluationReport {
    /// Which gains (`K0`, `paper`, `k*`, `given`).
    pub label: String,
    /// The gains.
    pub gains: GainsInfo,
    /// μ.
    pub mu: f64,
    /// γ = √μ.
    pub gamma: f64,
    /// `V_μ(k) = max_φ J_μ(k, φ)`; `None` when the inner problem is not certified.
    #[serde(rename = "V")]
    pub value: Option<f64>,
    /// Whether the inner maximum is certified (every stage's φ-block negative definite).
    pub certified: bool,
    /// Why not, when not certified ("not concave", …).
    pub not_certified: Option<String>,
    /// Inner Newton iterations and residuals `‖∇_φ J‖_{L²}`.
    pub inner_residuals: Vec<f64>,
    /// The terms of `J_μ(k, φ*)`.
    pub worst_cost: Option<CostBreakdown>,
    /// μ*(k) = λ_max(H₀)/(2τ) (Lanczos): a lower bound unless `mu_star_lanczos.converged`.
    pub mu_star: Option<f64>,
    /// How sure `mu_star` is: `{iterations, residual, relative_residual, tolerance, converged}`.
    pub mu_star_lanczos: Option<LanczosState>,
    /// `J(k, 0)` (the performance part; μ plays no role without faults).
    pub nominal_cost: CostBreakdown,
    /// Nominal final error, 2 % settling, peak torque.
    pub nominal: Performance,
    /// The same under φ*.
    pub worst: Option<Performance>,
    /// Largest `τ·KDⱼ/Mⱼⱼ` along the nominal trajectory (AB4 guard: < 0.3).
    pub stability_ratio: f64,
    /// Joint limits (URDF) violated along the nominal trajectory.
    pub limit_violations_nominal: Vec<LimitViolation>,
    /// Joint limits violated under φ* (when certified).
    pub limit_violations_worst: Vec<LimitViolation>,
    /// Proposition 1 (reconstructed) at these gains and μ (cylindrical robot only).
    pub proposition1: Option<PropositionReport>,
}

/// An evaluation and its trajectories.
#[derive(Debug, Clone)]
pub struct Evaluation<const N: usize> {
    /// The report.
    pub report: EvaluationReport,
    /// The nominal trajectory.
    pub nominal: Trajectory<N>,
    /// The worst-case trajectory and φ* (when certified).
    pub worst: Option<(Trajectory<N>, FaultPath<N>)>,
    /// The direction of μ*(k): Lanczos' Ritz vector as a fault path of unit energy
    /// (`τ·Σᵢ‖dᵢ‖² = 1`), so `J₀(k, εd) ≈ J₀(k, 0) + (linear) + ε²·μ*(k)` for small ε.
    pub mu_star_direction: Option<FaultPath<N>>,
}

/// The case with other gains (for the core's metrics).
pub fn case_with<const N: usize>(config: &Config, k: &Gains<f64, N>) -> Case<Robot<N>, N> {
    let mut case = config.case();
    case.gains = *k;
    case
}

/// Evaluate gains `k` at μ; `inner` may pass an already certified inner solution at (k, μ), and
/// `mu_star` μ*(k) already computed by [`Solver::mu_star`] (which does not depend on μ: the
/// synthesis' set-up computes μ*(K0) to place its first test).
pub fn evaluate<const N: usize>(
    config: &Config,
    solver: &Solver<Robot<N>, N>,
    k: &Gains<f64, N>,
    label: &str,
    inner: Option<&InnerSolution<N>>,
    mu_star: Option<(f64, LanczosResult)>,
) -> Evaluation<N> {
    let game = &solver.game;
    let mu = game.mu();
    let case = case_with(config, k);
    let limits = config.robot_description().joint_limits();
    let zero = game.zero_faults();
    let nominal_roll = game.rollout(k, &zero);
    let nominal_roll = nominal_roll.unwrap_or_else(|_| Rollout {
        states: vec![case.initial_state(); game.steps() + 1],
        cost: CostBreakdown {
            total: f64::INFINITY,
            state: f64::INFINITY,
            control: f64::INFINITY,
            fault_energy: 0.0,
            mu,
            terminal: 0.0,
        },
    });
    let nominal = trajectory(game, &nominal_roll, &zero);
    let solved;
    let inner_result = match inner {
        Some(s) => Ok(s),
        None => {
            solved = solver.solve_inner(k, None);
            solved.as_ref().map_err(|e| e.clone())
        }
    };
    let mu_star = mu_star.or_else(|| solver.mu_star(k));
    let (worst, value, not_certified, residuals, worst_cost) = match inner_result {
        Ok(s) => {
            let t = trajectory(game, &s.rollout, &s.phi);
            (
                Some((t, s.phi.clone())),
                Some(s.value()),
                None,
                s.residuals.clone(),
                Some(s.rollout.cost),
            )
        }
        Err(e) => (None, None, Some(e.to_string()), Vec::new(), None),
    };
    let report = EvaluationReport {
        label: label.to_string(),
        gains: gains_info(k),
        mu,
        gamma: mu.sqrt(),
        value,
        certified: value.is_some(),
        not_certified,
        inner_residuals: residuals,
        worst_cost,
        mu_star: mu_star.as_ref().map(|m| m.0),
        mu_star_lanczos: mu_star.as_ref().map(|m| m.1.state()),
        nominal_cost: nominal_roll.cost,
        nominal: performance(&case, &nominal),
        worst: worst.as_ref().map(|(t, _)| performance(&case, t)),
        stability_ratio: solver.guard_ratio(k, &nominal.states),
        limit_violations_nominal: violations(&case, &nominal, &limits),
        limit_violations_worst: worst
            .as_ref()
            .map_or_else(Vec::new, |(t, _)| violations(&case, t, &limits)),
        proposition1: proposition_report(config, k, mu),
    };
    let mu_star_direction = mu_star.map(|(_, l)| {
        // Unit flat vector v → fault path d = v/√τ with τ·Σᵢ‖dᵢ‖² = 1.
        let scaled: Vec<f64> = l.vector.iter().map(|x| x / game.tau().sqrt()).collect();
        game.unflatten(&scaled)
    });
    Evaluation {
        report,
        nominal,
        worst,
        mu_star_direction,
    }
}

/// A table cell for μ*(k): `73.198310` when Lanczos converged, `≥ 73.198310 (not converged)`
/// when the value is only a lower bound, `-` when there is none.
pub fn mu_star_cell(mu_star: Option<f64>, state: Option<&LanczosState>) -> String {
    match (mu_star, state) {
        (None, _) => "-".into(),
        (Some(m), Some(s)) if !s.converged => format!("≥ {m:.6} (not converged)"),
        (Some(m), _) => format!("{m:.6}"),
    }
}

/// `μ*(k) = …` / `μ*(k) ≥ …` with its convergence state, for the CLI (`name` is e.g. `μ*(k*)`).
pub fn mu_star_line(name: &str, mu_star: f64, state: Option<&LanczosState>) -> String {
    match state {
        Some(s) => s.line(name, mu_star),
        None => format!("{name} = {mu_star:.6}"),
    }
}

/// A Markdown table comparing evaluations side by side (one column per gain set).
pub fn comparison_table(rows: &[EvaluationReport]) -> String {
    let mut out = String::new();
    let header: Vec<String> = rows.iter().map(|r| r.label.clone()).collect();
    out.push_str(&format!("| quantity | {} |\n", header.join(" | ")));
    out.push_str(&format!("|---|{}\n", "---|".repeat(rows.len())));
    let line = |name: &str, f: &dyn Fn(&EvaluationReport) -> String| -> String {
        let cells: Vec<String> = rows.iter().map(f).collect();
        format!("| {name} | {} |\n", cells.join(" | "))
    };
    let vec3 = |v: &[f64]| {
        v.iter()
            .map(|x| format!("{x:.4}"))
            .collect::<Vec<_>>()
            .join(", ")
    };
    out.push_str(&line("KP", &|r| vec3(&r.gains.kp)));
    out.push_str(&line("KD", &|r| vec3(&r.gains.kd)));
    out.push_str(&line("KI", &|r| vec3(&r.gains.ki)));
    out.push_str(&line("μ (γ)", &|r| {
        format!("{:.6} ({:.4})", r.mu, r.gamma)
    }));
    out.push_str(&line("V_μ(k) = max_φ J_μ", &|r| {
        r.value
            .map_or_else(|| "not concave".to_string(), |v| format!("{v:.6}"))
    }));
    out.push_str(&line("μ*(k)", &|r| {
        mu_star_cell(r.mu_star, r.mu_star_lanczos.as_ref())
    }));
    out.push_str(&line("J(k, 0)", &|r| {
        format!("{:.6}", r.nominal_cost.total)
    }));
    out.push_str(&line("nominal 2 % settling [s]", &|r| settling(&r.nominal)));
    out.push_str(&line("nominal final error", &|r| {
        r.nominal
            .final_error
            .iter()
            .map(|x| format!("{x:.2e}"))
            .collect::<Vec<_>>()
            .join(", ")
    }));
    out.push_str(&line("nominal peak torque", &|r| {
        r.nominal
            .peak_torque
            .iter()
            .map(|x| format!("{x:.2}"))
            .collect::<Vec<_>>()
            .join(", ")
    }));
    out.push_str(&line("worst-case 2 % settling [s]", &|r| {
        r.worst.as_ref().map_or("-".into(), settling)
    }));
    out.push_str(&line("worst-case peak torque", &|r| {
        r.worst.as_ref().map_or("-".into(), |w| {
            w.peak_torque
                .iter()
                .map(|x| format!("{x:.2}"))
                .collect::<Vec<_>>()
                .join(", ")
        })
    }));
    out.push_str(&line("max τ·KD/M (nominal)", &|r| {
        format!("{:.4}", r.stability_ratio)
    }));
    out.push_str(&line("Proposition 1 holds", &|r| {
        r.proposition1
            .as_ref()
            .map_or("- (no bounds for this robot)".into(), |p| {
                p.all_hold.to_string()
            })
    }));
    out
}

fn settling(p: &Performance) -> String {
    p.settling_time_2pct
        .iter()
        .map(|s| s.map_or("no".to_string(), |t| format!("{t:.3}")))
        .collect::<Vec<_>>()
        .join(", ")
}
