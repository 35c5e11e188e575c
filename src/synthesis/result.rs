//! The result file of `faultpid synthesize` (`result.json`), named after the SPEC's symbols.
//!
//! Stable keys (issue 5 reads `gains`): `status` (`attained`, `bound_not_attained`, `game_at_mu`),
//! `mu_min`, `gamma`, `mu_lower`, `mu` (the μ of the reported solution), `gains` (`kp`, `kd`,
//! `ki`), `gains_flat`, `gains_on_bounds`, `mu_star` (μ*(k*)), `mu_star_lanczos` (its Lanczos
//! state: `iterations`, `residual`, `relative_residual`, `tolerance`, `converged`; not converged ⇒
//! `mu_star` is a lower bound), `J_star` (= `V_μ(k*)` =
//! `J_μ(k*, φ*)`), `J_star_terms`, `J_nominal`, `certificate`, `inner`, `outer`, `bisection`,
//! `comparison` (K0, the paper's gains, k*), `proposition1`, `integrator` (start-up included),
//! `timings`, `files`, `config` (the full effective configuration). A failed synthesis writes
//! `failure.json` (`status = "failed"`, `reason`, `bisection`) and never any gains.

use super::bisection::BisectionStep;
use super::outer::OuterIteration;

use super::proposition::PropositionReport;
use super::report::{BoundHit, EvaluationReport};
use crate::objective::CostBreakdown;
use crate::report::{GainsInfo, IntegratorInfo};
use serde::Serialize;

/// The concavity certificate at (k*, φ*).
#[derive(Debug, Clone, Serialize)]
pub struct CertificateInfo {
    /// Every stage's φ-block is negative definite (the Cholesky of −Q_φφ succeeded at all stages).
    pub concave: bool,
    /// Number of stages checked (N).
    pub stages: usize,
    /// Smallest Cholesky pivot over all stages (a margin; > 0).
    pub min_pivot: f64,
}

/// The inner solve at k*.
#[derive(Debug, Clone, Serialize)]
pub struct InnerInfo {
    /// Newton iterations of the final inner solve.
    pub iterations: usize,
    /// `‖∇_φ J‖_{L²}` per iteration.
    pub residuals: Vec<f64>,
}

/// The outer solve at the reported μ.
#[derive(Debug, Clone, Serialize)]
pub struct OuterInfo {
    /// Outer Newton iterations.
    pub iterations: usize,
    /// Final projected-gradient norm.
    pub projected_gradient: f64,
    /// Danskin gradient ∂V/∂k at k*.
    pub gradient: Vec<f64>,
    /// Eigenvalues of the reduced Hessian at k* (on the free gains it is positive definite at a
    /// strict local minimum).
    pub reduced_hessian_eigenvalues: Vec<f64>,
    /// Eigenvalues of the reduced Hessian restricted to the gains not on a bound (positive at a
    /// strict local minimum in the box).
    pub reduced_hessian_free_eigenvalues: Vec<f64>,
    /// Iteration history.
    pub history: Vec<OuterIteration>,
    /// Inner Newton iterations spent by this outer solve.
    pub inner_iterations: usize,
    /// `projected_gradient` (stationary in the box) or `boundary` (a minimiser on the boundary of
    /// the certified gains; see `synthesis::outer::Stop`).
    pub stopped_on: super::outer::Stop,
}

/// Proposition 1 for K0 and k*.
#[derive(Debug, Clone, Serialize)]
pub struct PropositionPair {
    /// At the initial gains.
    #[serde(rename = "K0")]
    pub k0: Option<PropositionReport>,
    /// At k*.
    pub k_star: Option<PropositionReport>,
}

/// Wall times \[s\].
#[derive(Debug, Clone, Serialize)]
pub struct Timings {
    /// μ*(K0) and set-up.
    pub setup: f64,
    /// Bisection (or the single game).
    pub solve: f64,
    /// Evaluations of K0, the paper's gains and k*.
    pub evaluation: f64,
    /// Everything.
    pub total: f64,
}

/// `result.json`.
#[derive(Debug, Clone, Serialize)]
pub struct SynthesisResult {
    /// `attained`, `bound_not_attained` or `game_at_mu`.
    pub status: &'static str,
    /// A sentence saying what the numbers mean.
    pub message: String,
    /// The built-in case or config file.
    pub case: String,
    /// μ_min ≈ μ_u (None unless attained).
    pub mu_min: Option<f64>,
    /// γ = √μ_min.
    pub gamma: Option<f64>,
    /// μ_l, the largest infeasible μ found.
    pub mu_lower: Option<f64>,
    /// The μ at which k*, φ* were computed.
    pub mu: f64,
    /// k*.
    pub gains: GainsInfo,
    /// k* flat `[KP; KD; KI]`.
    pub gains_flat: Vec<f64>,
    /// Gains of k* on a box bound.
    pub gains_on_bounds: Vec<BoundHit>,
    /// μ*(k*) (Lanczos): a lower bound unless `mu_star_lanczos.converged`.
    pub mu_star: Option<f64>,
    /// How sure `mu_star` is: `{iterations, residual, relative_residual, tolerance, converged}`.
    pub mu_star_lanczos: Option<super::lanczos::LanczosState>,
    /// `J_μ(k*, φ*)` = `V_μ(k*)`.
    #[serde(rename = "J_star")]
    pub j_star: f64,
    /// Its terms.
    #[serde(rename = "J_star_terms")]
    pub j_star_terms: CostBreakdown,
    /// `J(k*, 0)`.
    #[serde(rename = "J_nominal")]
    pub j_nominal: f64,
    /// The certificate at (k*, φ*).
    pub certificate: CertificateInfo,
    /// Final inner solve.
    pub inner: InnerInfo,
    /// Final outer solve.
    pub outer: OuterInfo,
    /// Every feasibility test.
    pub bisection: Vec<BisectionStep>,
    /// K0, the paper's gains and k* at the same μ.
    pub comparison: Vec<EvaluationReport>,
    /// Proposition 1 diagnostics.
    pub proposition1: PropositionPair,
    /// The discretisation (start-up included).
    pub integrator: IntegratorInfo,
    /// Wall times.
    pub timings: Timings,
    /// Files written (relative to the output directory).
    pub files: Vec<String>,
    /// The effective configuration.
    pub config: serde_json::Value,
}

/// `failure.json`.
#[derive(Debug, Clone, Serialize)]
pub struct SynthesisFailure {
    /// Always `failed`.
    pub status: &'static str,
    /// Why.
    pub reason: String,
    /// The case or config file.
    pub case: String,
    /// Every feasibility test made.
    pub bisection: Vec<BisectionStep>,
    /// The effective configuration.
    pub config: serde_json::Value,
}
