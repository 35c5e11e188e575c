//! What the synthesis reports (SPEC §8) for the configured (cylindrical, 3-joint) robot: the
//! evaluation of any gains — `V_μ(k)` or "not concave", μ*(k), nominal and worst-case performance,
//! Proposition 1's diagnostics — and the conversion of game rollouts into the core's trajectories
//! (for CSVs, plots and metrics).

use super::game::{FaultPath, Rollout};
use super::inner::InnerSolution;
use super::proposition::{self, PropositionInputs, PropositionReport};
use super::{Game, Settings, Solver};
use crate::config::{Config, DOF};
use crate::controller::Gains;
use crate::faults::FaultVector;
use crate::metrics::{Performance, performance};
use crate::objective::CostBreakdown;
use crate::report::GainsInfo;
use crate::robot::CylindricalRobot;
use crate::simulation::{Case, Trajectory};
use serde::Serialize;

/// The gains published in the paper (for comparison only, SPEC §2).
pub fn paper_gains() -> Gains<f64, DOF> {
    Gains::new(
        [126.6367, 103.1782, 10.9068].into(),
        [50.3292, 4.0766, 42.3659].into(),
        [45.9922, 79.7230, 33.0817].into(),
    )
}

/// Names of the flat gains `[KP1..3, KD1..3, KI1..3]`.
pub fn gain_names() -> Vec<String> {
    ["KP", "KD", "KI"]
        .iter()
        .flat_map(|g| (1..=DOF).map(move |j| format!("{g}{j}")))
        .collect()
}

/// Gains as the report's diagonals.
pub fn gains_info(k: &Gains<f64, DOF>) -> GainsInfo {
    GainsInfo {
        kp: k.kp.iter().copied().collect(),
        kd: k.kd.iter().copied().collect(),
        ki: k.ki.iter().copied().collect(),
    }
}

/// The solver of a config's case at fault penalty μ.
pub fn solver(config: &Config, mu: f64) -> Solver<CylindricalRobot, DOF> {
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
pub fn trajectory(
    game: &Game<CylindricalRobot, DOF>,
    roll: &Rollout<DOF>,
    phi: &[FaultVector<f64, DOF>],
) -> Trajectory<DOF> {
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
    let names = gain_names();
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

/// Proposition 1's inputs for gains `k` at μ (‖q‖, ‖q̂‖ at the initial state).
pub fn proposition_report(config: &Config, k: &Gains<f64, DOF>, mu: f64) -> PropositionReport {
    let t3 = config.robot().table3_constants();
    let case = config.case();
    let x0 = case.initial_state();
    let fv = crate::config::matrix(&config.channels.fv);
    proposition::evaluate(&PropositionInputs {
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
    })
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
    /// μ*(k) = λ_max(H₀)/(2τ) (Lanczos).
    pub mu_star: Option<f64>,
    /// Lanczos iterations and residual of μ*(k).
    pub mu_star_lanczos: Option<(usize, f64)>,
    /// `J(k, 0)` (the performance part; μ plays no role without faults).
    pub nominal_cost: CostBreakdown,
    /// Nominal final error, 2 % settling, peak torque.
    pub nominal: Performance,
    /// The same under φ*.
    pub worst: Option<Performance>,
    /// Largest `τ·KDⱼ/Mⱼⱼ` along the nominal trajectory (AB4 guard: < 0.3).
    pub stability_ratio: f64,
    /// Proposition 1 (reconstructed) at these gains and μ.
    pub proposition1: PropositionReport,
}

/// An evaluation and its trajectories.
#[derive(Debug, Clone)]
pub struct Evaluation {
    /// The report.
    pub report: EvaluationReport,
    /// The nominal trajectory.
    pub nominal: Trajectory<DOF>,
    /// The worst-case trajectory and φ* (when certified).
    pub worst: Option<(Trajectory<DOF>, FaultPath<DOF>)>,
    /// The direction of μ*(k): Lanczos' Ritz vector as a fault path of unit energy
    /// (`τ·Σᵢ‖dᵢ‖² = 1`), so `J₀(k, εd) ≈ J₀(k, 0) + (linear) + ε²·μ*(k)` for small ε.
    pub mu_star_direction: Option<FaultPath<DOF>>,
}

/// The case with other gains (for the core's metrics).
pub fn case_with(config: &Config, k: &Gains<f64, DOF>) -> Case<CylindricalRobot, DOF> {
    let mut case = config.case();
    case.gains = *k;
    case
}

/// Evaluate gains `k` at μ; `inner` may pass an already certified inner solution at (k, μ).
pub fn evaluate(
    config: &Config,
    solver: &Solver<CylindricalRobot, DOF>,
    k: &Gains<f64, DOF>,
    label: &str,
    inner: Option<&InnerSolution<DOF>>,
) -> Evaluation {
    let game = &solver.game;
    let mu = game.mu();
    let case = case_with(config, k);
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
    let mu_star = solver.mu_star(k);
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
        mu_star_lanczos: mu_star.as_ref().map(|m| (m.1.iterations, m.1.residual)),
        nominal_cost: nominal_roll.cost,
        nominal: performance(&case, &nominal),
        worst: worst.as_ref().map(|(t, _)| performance(&case, t)),
        stability_ratio: solver.guard_ratio(k, &nominal.states),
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
        r.mu_star.map_or("-".into(), |m| format!("{m:.6}"))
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
        format!("{}", r.proposition1.all_hold)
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
