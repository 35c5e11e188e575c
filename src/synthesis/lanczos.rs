//! The largest eigenvalue of a symmetric operator by Lanczos with full reorthogonalisation,
//! matrix-free: used for μ*(k) = λ_max(H₀)/(2τ) (SPEC §5).

use nalgebra::{DMatrix, DVector};
use rand::{Rng, SeedableRng};

/// Result of a Lanczos run.
#[derive(Debug, Clone, PartialEq)]
pub struct LanczosResult {
    /// The Ritz value estimating λ_max.
    pub lambda_max: f64,
    /// Residual norm `‖A y − θ y‖` of its Ritz vector.
    pub residual: f64,
    /// Operator applications.
    pub iterations: usize,
    /// Whether the residual reached the tolerance.
    pub converged: bool,
    /// The Ritz vector of `lambda_max` (unit norm): the direction of largest gain.
    pub vector: DVector<f64>,
}

/// λ_max of the symmetric operator `apply` on `R^dim`, to relative residual `tol`; deterministic
/// start vector (ChaCha8 seeded).
pub fn lambda_max(
    dim: usize,
    mut apply: impl FnMut(&DVector<f64>) -> DVector<f64>,
    max_iter: usize,
    tol: f64,
) -> LanczosResult {
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
    let mut q = DVector::from_fn(dim, |_, _| rng.random_range(-1.0..1.0));
    q /= q.norm();
    let mut basis: Vec<DVector<f64>> = vec![q];
    let mut alpha: Vec<f64> = Vec::new();
    let mut beta: Vec<f64> = Vec::new();
    let max_iter = max_iter.min(dim).max(1);
    let mut best = LanczosResult {
        lambda_max: f64::NAN,
        residual: f64::INFINITY,
        iterations: 0,
        converged: false,
        vector: DVector::zeros(0),
    };
    let mut ritz = DVector::zeros(0);
    for it in 0..max_iter {
        let qj = basis[it].clone();
        let mut w = apply(&qj);
        let a = w.dot(&qj);
        alpha.push(a);
        // Full reorthogonalisation (twice is enough).
        for _ in 0..2 {
            for b in &basis {
                let c = w.dot(b);
                w.axpy(-c, b, 1.0);
            }
        }
        let bnorm = w.norm();
        // Ritz values of the tridiagonal matrix.
        let k = alpha.len();
        let t = DMatrix::from_fn(k, k, |r, c| {
            if r == c {
                alpha[r]
            } else if r + 1 == c {
                beta[r]
            } else if c + 1 == r {
                beta[c]
            } else {
                0.0
            }
        });
        let eig = t.symmetric_eigen();
        let (imax, theta) = eig.eigenvalues.iter().copied().enumerate().fold(
            (0, f64::NEG_INFINITY),
            |acc, (i, v)| if v > acc.1 { (i, v) } else { acc },
        );
        let residual = (bnorm * eig.eigenvectors[(k - 1, imax)]).abs();
        ritz = eig.eigenvectors.column(imax).into_owned();
        best = LanczosResult {
            lambda_max: theta,
            residual,
            iterations: it + 1,
            converged: residual <= tol * theta.abs().max(f64::MIN_POSITIVE),
            vector: DVector::zeros(0),
        };
        if best.converged || bnorm <= 1e-14 * theta.abs().max(1.0) {
            best.converged = true;
            break;
        }
        beta.push(bnorm);
        basis.push(w / bnorm);
    }
    let mut y = DVector::zeros(dim);
    for (b, c) in basis.iter().zip(ritz.iter()) {
        y.axpy(*c, b, 1.0);
    }
    let norm = y.norm();
    if norm > 0.0 {
        y /= norm;
    }
    best.vector = y;
    best
}
