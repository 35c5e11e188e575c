//! The objective `J_μ(k, φ)` of SPEC §4 (paper eqs. 17, 47, 55–56):
//!
//! `J_μ = τ·Σ_{i=0}^{N−1} [q̂ᵢᵀQq̂ᵢ + vᵢᵀRvᵢ − μ·φᵢᵀφᵢ] + q̂_Nᵀ Qf q̂_N`,
//! where `v = u − g` is the PID effort. μ multiplies ‖φ‖², so it is the *squared* L2 gain (γ = √μ).

use crate::closed_loop::LoopState;
use crate::faults::FaultVector;
use crate::scalar::Real;
use nalgebra::{SMatrix, SVector};
use serde::Serialize;

/// Weights of the objective (SPEC §4 defaults: `Q = R = I`, `Qf = 0`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Weights<const N: usize> {
    /// State (position error) weight `Q`.
    pub q: SMatrix<f64, N, N>,
    /// Effort weight `R`.
    pub r: SMatrix<f64, N, N>,
    /// Terminal weight `Qf`.
    pub qf: SMatrix<f64, N, N>,
    /// Fault penalty μ (squared gain).
    pub mu: f64,
}

/// `xᵀ A x` for a constant matrix and a generic vector.
#[inline(always)]
fn quadratic<D: Real, const N: usize>(a: &SMatrix<f64, N, N>, x: &SVector<D, N>) -> D {
    let mut acc = D::zero();
    for i in 0..N {
        for j in 0..N {
            let aij = a[(i, j)];
            if aij != 0.0 {
                acc += x[i] * x[j] * aij;
            }
        }
    }
    acc
}

impl<const N: usize> Weights<N> {
    /// Stage cost terms `(q̂ᵀQq̂, vᵀRv, φᵀφ)` at one grid point (without τ and μ).
    #[inline(always)]
    pub fn stage_terms<D: Real>(
        &self,
        q_hat: &SVector<D, N>,
        effort: &SVector<D, N>,
        phi: &FaultVector<D, N>,
    ) -> (D, D, D) {
        let fault_energy = phi.iter().fold(D::zero(), |acc, &p| acc + p * p);
        (
            quadratic(&self.q, q_hat),
            quadratic(&self.r, effort),
            fault_energy,
        )
    }

    /// The stage cost `q̂ᵀQq̂ + vᵀRv − μ·φᵀφ` (to be multiplied by τ).
    #[inline(always)]
    pub fn stage_cost<D: Real>(
        &self,
        q_hat: &SVector<D, N>,
        effort: &SVector<D, N>,
        phi: &FaultVector<D, N>,
    ) -> D {
        let (s, c, f) = self.stage_terms(q_hat, effort, phi);
        s + c - f * self.mu
    }

    /// The terminal cost `q̂_Nᵀ Qf q̂_N`.
    pub fn terminal_cost<D: Real>(&self, x_final: &LoopState<D, N>) -> D {
        quadratic(&self.qf, &x_final.column(0).into_owned())
    }
}

/// `J_μ` and its parts, as reported in every summary.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct CostBreakdown {
    /// `J_μ` = state + control − mu·fault_energy + terminal.
    #[serde(rename = "J")]
    pub total: f64,
    /// `τ·Σ q̂ᵀQq̂`.
    pub state: f64,
    /// `τ·Σ vᵀRv`.
    pub control: f64,
    /// `τ·Σ φᵀφ` (the fault's L2 energy on the grid).
    pub fault_energy: f64,
    /// μ.
    pub mu: f64,
    /// `q̂_Nᵀ Qf q̂_N`.
    pub terminal: f64,
}

/// Accumulates `J_μ` along a trajectory, one grid point at a time.
#[derive(Debug, Clone, Copy)]
pub struct CostAccumulator<const N: usize> {
    weights: Weights<N>,
    tau: f64,
    state: f64,
    control: f64,
    fault_energy: f64,
}

impl<const N: usize> CostAccumulator<N> {
    /// A fresh accumulator for step `tau`.
    pub fn new(weights: Weights<N>, tau: f64) -> Self {
        CostAccumulator {
            weights,
            tau,
            state: 0.0,
            control: 0.0,
            fault_energy: 0.0,
        }
    }

    /// Add the stage `i < N`.
    pub fn add_stage(
        &mut self,
        q_hat: &SVector<f64, N>,
        effort: &SVector<f64, N>,
        phi: &FaultVector<f64, N>,
    ) {
        let (s, c, f) = self.weights.stage_terms(q_hat, effort, phi);
        self.state += self.tau * s;
        self.control += self.tau * c;
        self.fault_energy += self.tau * f;
    }

    /// Close with the final state `x_N`.
    pub fn finish(self, x_final: &LoopState<f64, N>) -> CostBreakdown {
        let terminal = self.weights.terminal_cost(x_final);
        CostBreakdown {
            total: self.state + self.control - self.weights.mu * self.fault_energy + terminal,
            state: self.state,
            control: self.control,
            fault_energy: self.fault_energy,
            mu: self.weights.mu,
            terminal,
        }
    }
}
