//! What of a model depends on μ, kept without it, so that a model built at one μ serves at
//! another point of the bisection to the bit.
//!
//! μ enters `J_μ` only as `−τμ‖φᵢ‖²` per stage. It is not part of the dynamics, of the adjoint's
//! state part (∇ℓ's x and k entries do not contain it), of `Y_y` or of any contracted second
//! derivative, so a build differs from one at another μ in three places, each the last operation
//! of its entry: `L_yy`'s φφ diagonal (`− 2τμ`), `∇ℓ`'s φ entries (`− 2τμ·φ`) and `∂J/∂φ`
//! (`(Y_yᵀEᵀλ)_φ + ∇ℓ_φ`). A build records those entries before μ's terms, and the point it was
//! made at; [`Model::at_mu`] redoes the three operations for another μ on a copy of the model,
//! so the copy equals a build at that μ at the same point. Each feasibility test of the bisection
//! starts its inner solve where the last feasible one ended, at a point and in a layout of which
//! that test's solution holds a model: the new test takes it instead of building it
//! ([`super::inner`]).

use super::model::Model;
use crate::controller::Gains;
use crate::faults::FaultVector;
use nalgebra::DVector;

/// The μ-free values of one stage's μ-dependent entries, over the active fault slots:
/// `[L_yy diagonal; ∇ℓ; (Y_yᵀEᵀλ); φ]`, each `m` long.
pub(crate) type StageMuTerms = DVector<f64>;

/// The μ-free values of a model's μ-dependent entries, and the point the model was built at.
#[derive(Debug, Clone, PartialEq)]
pub struct MuTerms {
    /// τ of the build.
    pub(crate) tau: f64,
    /// Per stage ([`StageMuTerms`]).
    pub(crate) stages: Vec<StageMuTerms>,
    /// The gains of the point, flat.
    pub(crate) gains: Vec<f64>,
    /// The faults of the point, all entries of every stage.
    pub(crate) faults: Vec<f64>,
}

/// The blocks of a [`StageMuTerms`].
#[derive(Debug, Clone, Copy)]
pub(crate) enum Block {
    /// `L_yy`'s φφ diagonal before `− 2τμ`.
    Diagonal = 0,
    /// `∇ℓ`'s φ entries before `− 2τμ·φ`.
    Gradient = 1,
    /// `(Y_yᵀEᵀλᵢ₊₁)_φ`, the adjoint's part of `∂J/∂φᵢ`.
    Adjoint = 2,
    /// The active faults `φ` the μ term of `∇ℓ` multiplies.
    Faults = 3,
}

/// An empty [`StageMuTerms`] for `m` active fault slots.
pub(crate) fn stage_terms(m: usize) -> StageMuTerms {
    DVector::zeros(4 * m)
}

/// The block `block` of a stage's terms (`m` entries).
pub(crate) fn block_mut(terms: &mut StageMuTerms, block: Block) -> &mut [f64] {
    let m = terms.len() / 4;
    let at = block as usize * m;
    &mut terms.as_mut_slice()[at..at + m]
}

/// The block `block` of a stage's terms.
fn block(terms: &StageMuTerms, block: Block) -> &[f64] {
    let m = terms.len() / 4;
    let at = block as usize * m;
    &terms.as_slice()[at..at + m]
}

/// Flat faults of a path, for [`MuTerms::faults`].
pub(crate) fn flat_faults<const N: usize>(phi: &[FaultVector<f64, N>]) -> Vec<f64> {
    phi.iter().flat_map(|p| p.iter().copied()).collect()
}

impl MuTerms {
    /// Whether the model was built at gains `k` and faults `phi` (bit for bit).
    pub fn built_at<const N: usize>(&self, k: &Gains<f64, N>, phi: &[FaultVector<f64, N>]) -> bool {
        let entries = phi.iter().map(|p| p.len()).sum::<usize>();
        let same = |a: &f64, b: &f64| a.to_bits() == b.to_bits();
        let gains = k.to_flat();
        gains.len() == self.gains.len()
            && gains.iter().zip(&self.gains).all(|(a, b)| same(a, b))
            && entries == self.faults.len()
            && phi
                .iter()
                .flat_map(|p| p.iter())
                .zip(&self.faults)
                .all(|(a, b)| same(a, b))
    }
}

impl Model {
    /// This model at `mu`: a copy with the three μ-dependent entries recomputed from its
    /// [`MuTerms`] in the build's own order of operations (the build at `mu` at the same point,
    /// to the bit).
    pub fn at_mu(&self, mu: f64) -> Model {
        let terms = &self.mu_terms;
        let mut out = self.clone();
        let phi_start = out.layout.phi_start();
        let c = 2.0 * terms.tau * mu;
        for ((stage, grad), stage_terms) in out
            .stages
            .iter_mut()
            .zip(out.grad_phi.iter_mut())
            .zip(&terms.stages)
        {
            let (diagonal, gradient, adjoint, faults) = (
                block(stage_terms, Block::Diagonal),
                block(stage_terms, Block::Gradient),
                block(stage_terms, Block::Adjoint),
                block(stage_terms, Block::Faults),
            );
            for slot in 0..diagonal.len() {
                let at = phi_start + slot;
                stage.lyy[(at, at)] = diagonal[slot] - c;
                stage.ly[at] = gradient[slot] - c * faults[slot];
                grad[slot] = adjoint[slot] + stage.ly[at];
            }
        }
        out
    }
}
