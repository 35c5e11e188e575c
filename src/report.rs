//! The summary of one simulation, as written to `summary.json`.

use crate::limits::{JointLimits, LimitViolation, violations};
use crate::metrics::{Performance, StabilityGuard, performance, stability_guard};
use crate::objective::CostBreakdown;
use crate::robot::Manipulator;
use crate::simulation::{Case, Trajectory};
use serde::Serialize;

/// What `faultpid simulate` reports about a run.
#[derive(Debug, Clone, Serialize)]
pub struct SimulationSummary {
    /// The objective and its parts.
    #[serde(flatten)]
    pub cost: CostBreakdown,
    /// Final error, settling time and peak torques per joint.
    #[serde(flatten)]
    pub performance: Performance,
    /// The integration that produced the numbers.
    pub integrator: IntegratorInfo,
    /// The AB4 stability guard along the trajectory.
    pub stability_guard: StabilityGuard,
    /// Gains used.
    pub gains: GainsInfo,
    /// Every joint limit (URDF `<limit>`) the trajectory violates; empty when none.
    pub limit_violations: Vec<LimitViolation>,
}

/// How a run was integrated.
#[derive(Debug, Clone, Serialize)]
pub struct IntegratorInfo {
    /// `ab4`, `rk4` or `reference`.
    pub method: String,
    /// AB4 start-up (`rk4`, `ramp`, `const`); recorded for every method for completeness.
    pub startup: String,
    /// Step τ \[s\].
    pub tau: f64,
    /// Number of steps N.
    #[serde(rename = "N")]
    pub steps: usize,
    /// Final time \[s\].
    pub tf: f64,
}

/// Gains as diagonals.
#[derive(Debug, Clone, Serialize)]
pub struct GainsInfo {
    /// Diagonal of KP.
    pub kp: Vec<f64>,
    /// Diagonal of KD.
    pub kd: Vec<f64>,
    /// Diagonal of KI.
    pub ki: Vec<f64>,
}

impl SimulationSummary {
    /// Summarise a trajectory of `case`.
    pub fn new<R: Manipulator<N>, const N: usize>(
        case: &Case<R, N>,
        trajectory: &Trajectory<N>,
        stability_limit: f64,
        limits: &[JointLimits],
    ) -> Self {
        SimulationSummary {
            cost: case.cost(trajectory),
            performance: performance(case, trajectory),
            integrator: IntegratorInfo {
                method: case.method.to_string(),
                startup: case.startup.to_string(),
                tau: case.grid.tau(),
                steps: case.grid.steps,
                tf: case.grid.tf,
            },
            stability_guard: stability_guard(case, trajectory, stability_limit),
            gains: GainsInfo {
                kp: case.gains.kp.iter().copied().collect(),
                kd: case.gains.kd.iter().copied().collect(),
                ki: case.gains.ki.iter().copied().collect(),
            },
            limit_violations: violations(case, trajectory, limits),
        }
    }
}
