//! Exact derivatives of the compensated forward dynamics
//! `q'' = FD(q, q', q_c, u) = M(q)⁻¹ (u + g(q_c) − C(q, q') q' − g(q) − D q')`
//! ([`Manipulator::forward_dynamics_compensated`](super::Manipulator::forward_dynamics_compensated)), for robots that can compute them cheaper than
//! dual numbers pushed through the whole solve.
//!
//! The synthesis needs, at every evaluation point of every stage, the Jacobians of `q''` and the
//! Hessian of `λᵀ q''` for one weight `λ`. Written as dual-number passes through
//! `M(q)⁻¹(…)`, the Hessian takes one hyper-dual pass of the whole forward dynamics per pair of
//! inputs — 129 per evaluation for a 6-joint arm. Differentiating the inverse dynamics
//! `ID(q, q', q'') = M q'' + C q' + g + D q' = u + g(q_c)` implicitly instead gives, with `A` the
//! Jacobians of `q''` and `μ = M⁻ᵀ λ`:
//!
//! - `∂q''/∂q = −M⁻¹ ∂ID/∂q`, `∂q''/∂q' = −M⁻¹ ∂ID/∂q'`, `∂q''/∂q_c = M⁻¹ ∂g/∂q_c`,
//!   `∂q''/∂u = M⁻¹` (all at `q'' = FD`);
//! - `∇²(λᵀ q'') = −(∇²_zz μᵀID + H_za A + Aᵀ H_az) + ∇²(μᵀg)(q_c)`, where `z = (q, q')`,
//!   `H_za = ∂²(μᵀ ID)/∂z∂q''` (zero in the `q'` rows: `ID` is linear in `q''` through `M(q)`)
//!   and `μ` is held fixed; `u` enters only through `A`.
//!
//! So only the scalar `μᵀ ID` must be twice differentiated, which a robot with the gradient of
//! its inverse dynamics does in `N` dual passes along `q` (forward over reverse), `N` along `q_c`
//! where the compensation point varies, and `N` plain passes for `q'` (the gradient is linear in
//! `q'`). [`super::ChainRobot`]
//! implements this; robots without it return `None` from
//! [`Manipulator::dynamics_derivatives`](super::Manipulator::dynamics_derivatives) and are differentiated by dual numbers as before.

use nalgebra::{SMatrix, SVector};

/// The first-order derivatives of `q'' = FD(q, q', q_c, u)` at one point, and what the
/// second order reuses.
#[derive(Debug, Clone, Copy)]
pub struct DynamicsJacobians<const N: usize> {
    /// Joint positions `q`.
    pub q: SVector<f64, N>,
    /// Joint velocities `q'`.
    pub qdot: SVector<f64, N>,
    /// Where gravity is compensated, `q_c`.
    pub q_c: SVector<f64, N>,
    /// The force before compensation, `u`.
    pub u: SVector<f64, N>,
    /// `q''` (the same number the simulation computes, bit for bit).
    pub acceleration: SVector<f64, N>,
    /// `∂q''/∂q`.
    pub d_q: SMatrix<f64, N, N>,
    /// `∂q''/∂q'`.
    pub d_qdot: SMatrix<f64, N, N>,
    /// `∂q''/∂q_c`.
    pub d_qc: SMatrix<f64, N, N>,
    /// `∂q''/∂u = M(q)⁻¹`.
    pub d_u: SMatrix<f64, N, N>,
    /// Whether `q_c` is an argument. `false`: a fixed compensation point (the one-sample-delay
    /// step's), `d_qc` is zero and the curvature's `q_c` block is not computed.
    pub compensation_varies: bool,
}

/// One of the forward dynamics' four vector arguments.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum DynamicsArg {
    /// `q`.
    Q,
    /// `q'`.
    Qdot,
    /// `q_c`.
    Qc,
    /// `u`.
    U,
}

/// `∇²(λᵀ q'')` over `(q, q', q_c, u)`: its structurally non-zero blocks (the `(q', q_c)`,
/// `(q', u)`, `(q_c, u)`, `(q_c, q_c)`… see [`Self::entry`]).
#[derive(Debug, Clone, Copy)]
pub struct DynamicsCurvature<const N: usize> {
    /// `∂²/∂q∂q` (symmetric).
    pub q_q: SMatrix<f64, N, N>,
    /// `∂²/∂q∂q'` (row `q`, column `q'`).
    pub q_qdot: SMatrix<f64, N, N>,
    /// `∂²/∂q'∂q'` (symmetric).
    pub qdot_qdot: SMatrix<f64, N, N>,
    /// `∂²/∂q∂q_c`.
    pub q_qc: SMatrix<f64, N, N>,
    /// `∂²/∂q∂u`.
    pub q_u: SMatrix<f64, N, N>,
    /// `∂²/∂q_c∂q_c` (symmetric).
    pub qc_qc: SMatrix<f64, N, N>,
}

impl<const N: usize> DynamicsCurvature<N> {
    /// `∂²(λᵀ q'')/∂a_i∂b_j` for arguments `a`, `b` and joints `i`, `j` (zero for the blocks in
    /// which `q''` is linear: `(q', q_c)`, `(q', u)`, `(q_c, u)`, `(u, u)`).
    pub fn entry(&self, a: DynamicsArg, i: usize, b: DynamicsArg, j: usize) -> f64 {
        use DynamicsArg::*;
        match (a, b) {
            (Q, Q) => self.q_q[(i, j)],
            (Q, Qdot) => self.q_qdot[(i, j)],
            (Qdot, Q) => self.q_qdot[(j, i)],
            (Qdot, Qdot) => self.qdot_qdot[(i, j)],
            (Q, Qc) => self.q_qc[(i, j)],
            (Qc, Q) => self.q_qc[(j, i)],
            (Q, U) => self.q_u[(i, j)],
            (U, Q) => self.q_u[(j, i)],
            (Qc, Qc) => self.qc_qc[(i, j)],
            _ => 0.0,
        }
    }
}

/// A robot that differentiates its own forward dynamics (see the module doc); what
/// [`Manipulator::dynamics_derivatives`](super::Manipulator::dynamics_derivatives) hands out (`f64` only, so it is object safe).
pub trait DynamicsDerivatives<const N: usize>: Send + Sync {
    /// `∂g/∂q` at `q_c`: what the compensation `g(q_c)` contributes to `∂q''/∂q_c` (before
    /// `M⁻¹`). A sampled step's four evaluations share `q_c`, so they share this Jacobian.
    fn gravity_jacobian(&self, q_c: &SVector<f64, N>) -> SMatrix<f64, N, N>;

    /// `q''` and its Jacobians at `(q, q', q_c, u)`, with `g_qc` = [`gravity_jacobian`](Self::gravity_jacobian)`(q_c)`
    /// computed by the caller, or `None` for a fixed compensation point (`∂q''/∂q_c` is then not
    /// needed and left zero).
    fn dynamics_jacobians_with(
        &self,
        q: &SVector<f64, N>,
        qdot: &SVector<f64, N>,
        q_c: &SVector<f64, N>,
        u: &SVector<f64, N>,
        g_qc: Option<&SMatrix<f64, N, N>>,
    ) -> DynamicsJacobians<N>;

    /// `q''` and all its Jacobians at `(q, q', q_c, u)`.
    fn dynamics_jacobians(
        &self,
        q: &SVector<f64, N>,
        qdot: &SVector<f64, N>,
        q_c: &SVector<f64, N>,
        u: &SVector<f64, N>,
    ) -> DynamicsJacobians<N> {
        let g_qc = self.gravity_jacobian(q_c);
        self.dynamics_jacobians_with(q, qdot, q_c, u, Some(&g_qc))
    }

    /// `∇²(λᵀ q'')` at the point of `at`, except that the `(q_c, q_c)` block is `∇²(μ_cᵀ g)(q_c)`
    /// for the given weight `μ_c` (zero for `None`, or where the compensation point is fixed).
    /// `λᵀq''` contains `g(q_c)` only as `(M⁻ᵀλ)ᵀ g(q_c)`, so with `μ_c = M⁻ᵀλ` this is the whole
    /// curvature; evaluations that share `q_c` (a sampled step's four) can instead take the block
    /// once, for the sum of their weights.
    fn dynamics_curvature_with(
        &self,
        at: &DynamicsJacobians<N>,
        lambda: &SVector<f64, N>,
        compensation_weight: Option<&SVector<f64, N>>,
    ) -> DynamicsCurvature<N>;

    /// `∇²(λᵀ q'')` at the point of `at`.
    fn dynamics_curvature(
        &self,
        at: &DynamicsJacobians<N>,
        lambda: &SVector<f64, N>,
    ) -> DynamicsCurvature<N> {
        let mu = at.d_u.tr_mul(lambda);
        self.dynamics_curvature_with(at, lambda, Some(&mu))
    }
}
