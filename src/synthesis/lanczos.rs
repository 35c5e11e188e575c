//! The largest eigenvalue of a symmetric operator by Lanczos with full reorthogonalisation,
//! matrix-free: used for μ*(k) = λ_max(H₀)/(2τ) (SPEC §5).
//!
//! Each step subtracts the three-term recurrence `α q_k + β q_{k−1}` and then projects the
//! residual off the whole basis by classical Gram–Schmidt, repeated once when the projection
//! removed more than `1 − 1/√2` of its norm (the Daniel–Gragg–Kaufman–Stewart criterion;
//! "twice is enough"). A classical pass reads the basis twice, once for all the dot products and
//! once for the update, and both are split over threads: each dot product and each entry's update
//! is summed in the same order by one thread, so the result is the same for any thread count.
//!
//! The largest Ritz value is the Rayleigh quotient of a unit vector, so it never exceeds λ_max:
//! it is a **lower bound** always, and an estimate to the tolerance's precision only when the
//! run [`converged`](LanczosResult::converged). With a clustered top spectrum the iteration cap
//! can stop it first; every output therefore carries the [`LanczosState`] and says "≥" then.

use super::model::default_threads;
use super::parallel::each_on_a_thread;
use super::tridiagonal::{largest_eigenvalue, last_component_squared};
use nalgebra::{DMatrix, DVector};
use rand::{Rng, SeedableRng};
use serde::{Deserialize, Serialize};

/// Result of a Lanczos run.
#[derive(Debug, Clone, PartialEq)]
pub struct LanczosResult {
    /// The Ritz value estimating λ_max.
    pub lambda_max: f64,
    /// Residual norm `‖A y − θ y‖` of its Ritz vector.
    pub residual: f64,
    /// Operator applications.
    pub iterations: usize,
    /// Whether the residual reached the tolerance (`residual ≤ tolerance·|lambda_max|`), or the
    /// Krylov space became invariant (then the Ritz values are exact). When `false`,
    /// `lambda_max` is only a lower bound of λ_max.
    pub converged: bool,
    /// The relative residual tolerance the run was given.
    pub tolerance: f64,
    /// The Ritz vector of `lambda_max` (unit norm): the direction of largest gain.
    pub vector: DVector<f64>,
}

/// λ_max of the symmetric operator `apply` on `R^dim`, to relative residual `tol`; deterministic
/// start vector (ChaCha8 seeded). The reorthogonalisation runs on [`default_threads`].
pub fn lambda_max(
    dim: usize,
    apply: impl FnMut(&DVector<f64>) -> DVector<f64>,
    max_iter: usize,
    tol: f64,
) -> LanczosResult {
    lambda_max_on(dim, apply, max_iter, tol, default_threads())
}

/// [`lambda_max`] with the reorthogonalisation on `threads` threads (the same result for any
/// number).
pub fn lambda_max_on(
    dim: usize,
    mut apply: impl FnMut(&DVector<f64>) -> DVector<f64>,
    max_iter: usize,
    tol: f64,
    threads: usize,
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
        tolerance: tol,
        vector: DVector::zeros(0),
    };
    for it in 0..max_iter {
        let mut w = apply(&basis[it]);
        let a = w.dot(&basis[it]);
        alpha.push(a);
        // The three-term recurrence, then full reorthogonalisation (a second pass only where
        // the first cancelled much of the vector).
        w.axpy(-a, &basis[it], 1.0);
        if let Some(&b) = beta.last() {
            w.axpy(-b, &basis[it - 1], 1.0);
        }
        let mut before = w.norm();
        let mut bnorm = before;
        for _ in 0..2 {
            project_out(&basis, &mut w, threads);
            bnorm = w.norm();
            if bnorm >= REPEAT_BELOW * before {
                break;
            }
            before = bnorm;
        }
        // The largest Ritz value and the last entry of its eigenvector of the tridiagonal matrix,
        // in O(k) (super::tridiagonal); the dense solver only if the twisted factorisation
        // overflows.
        let theta = largest_eigenvalue(&alpha, &beta);
        let last = last_component_squared(&alpha, &beta, theta)
            .map(f64::sqrt)
            .unwrap_or_else(|| top_eigenvector(&alpha, &beta)[alpha.len() - 1].abs());
        let residual = bnorm * last;
        best = LanczosResult {
            lambda_max: theta,
            residual,
            iterations: it + 1,
            converged: residual <= tol * theta.abs().max(f64::MIN_POSITIVE),
            tolerance: tol,
            vector: DVector::zeros(0),
        };
        if best.converged || bnorm <= 1e-14 * theta.abs().max(1.0) {
            best.converged = true;
            break;
        }
        beta.push(bnorm);
        basis.push(w / bnorm);
    }
    // The Ritz vector: the tridiagonal matrix's top eigenvector (one dense solve) in the basis.
    let ritz = top_eigenvector(&alpha, &beta[..alpha.len() - 1]);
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

/// A second Gram–Schmidt pass follows when the first leaves less than this fraction of the
/// vector's norm (1/√2, the DGKS criterion).
const REPEAT_BELOW: f64 = std::f64::consts::FRAC_1_SQRT_2;

/// Below this many multiply-adds a pass (basis size × dimension) stays on the calling thread:
/// starting threads would cost more than they save.
const PARALLEL_FROM: usize = 1 << 17;

/// One classical Gram–Schmidt pass, `w ← w − B(Bᵀw)` for the orthonormal basis `B`: all dot
/// products with the incoming `w` (split by basis vector over `threads`), then the update (split
/// by entry range; each entry subtracts `cᵢ·bᵢ` in basis order).
fn project_out(basis: &[DVector<f64>], w: &mut DVector<f64>, threads: usize) {
    let k = basis.len();
    let dim = w.len();
    let threads = if k * dim < PARALLEL_FROM {
        1
    } else {
        threads.clamp(1, k)
    };
    let mut c = vec![0.0; k];
    let per = k.div_ceil(threads);
    let incoming = &*w;
    each_on_a_thread(c.chunks_mut(per).zip(basis.chunks(per)), |(cs, bs)| {
        dots(cs, bs, incoming)
    });
    let per = dim.div_ceil(threads);
    let c = &c;
    each_on_a_thread(
        w.as_mut_slice().chunks_mut(per).enumerate(),
        |(part, entries)| subtract(entries, part * per, c, basis),
    );
}

/// `cs[i] = bs[i]·w`.
fn dots(cs: &mut [f64], bs: &[DVector<f64>], w: &DVector<f64>) {
    for (c, b) in cs.iter_mut().zip(bs) {
        *c = b.dot(w);
    }
}

/// `entries −= Σᵢ cᵢ·bᵢ[from..]`, in basis order.
fn subtract(entries: &mut [f64], from: usize, c: &[f64], basis: &[DVector<f64>]) {
    for (ci, b) in c.iter().zip(basis) {
        let b = &b.as_slice()[from..from + entries.len()];
        for (x, y) in entries.iter_mut().zip(b) {
            *x -= ci * y;
        }
    }
}

/// The unit eigenvector of the largest eigenvalue of the symmetric tridiagonal matrix with
/// diagonal `alpha` and off-diagonal `beta` (nalgebra's dense symmetric eigensolver).
fn top_eigenvector(alpha: &[f64], beta: &[f64]) -> DVector<f64> {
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
    let top = eig.eigenvalues.imax();
    eig.eigenvectors.column(top).into_owned()
}

impl LanczosResult {
    /// `residual / |lambda_max|`: what `converged` compares with `tolerance`.
    pub fn relative_residual(&self) -> f64 {
        self.residual / self.lambda_max.abs().max(f64::MIN_POSITIVE)
    }

    /// The convergence record of this run (what the JSON outputs carry).
    pub fn state(&self) -> LanczosState {
        LanczosState {
            iterations: self.iterations,
            residual: self.residual,
            relative_residual: self.relative_residual(),
            tolerance: self.tolerance,
            converged: self.converged,
        }
    }
}

/// How sure a Lanczos estimate is: written next to every μ*(k) in the JSON outputs
/// (`mu_star_lanczos`) and summarised on every line that prints one.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct LanczosState {
    /// Operator applications (Lanczos steps).
    pub iterations: usize,
    /// `‖A y − θ y‖` of the Ritz pair (y unit): for μ*(k), of the Hessian `A = ∇²_φ J₀` (whose
    /// λ_max is 2τ·μ*(k)).
    pub residual: f64,
    /// `residual / |θ|` (scale-free; the same for λ_max and μ*).
    pub relative_residual: f64,
    /// The tolerance on `relative_residual` (`synthesis.lanczos_tolerance`).
    pub tolerance: f64,
    /// `relative_residual ≤ tolerance` (or an invariant Krylov space). When `false` the value is
    /// only a lower bound: the largest Ritz value never exceeds λ_max.
    pub converged: bool,
}

impl LanczosState {
    /// `=` when converged, `≥` (a lower bound) when not.
    pub fn relation(&self) -> &'static str {
        if self.converged { "=" } else { "≥" }
    }

    /// A parenthesis saying how sure the value is, e.g. `Lanczos converged: 57 iterations,
    /// relative residual 4.1e-9, tolerance 1e-8` or `lower bound: Lanczos not converged after 200
    /// iterations, residual 2.2e-5, relative residual 3.0e-5 > tolerance 1e-8`.
    pub fn describe(&self) -> String {
        if self.converged {
            format!(
                "Lanczos converged: {} iterations, relative residual {:.1e}, tolerance {:.0e}",
                self.iterations, self.relative_residual, self.tolerance
            )
        } else {
            format!(
                "lower bound: Lanczos not converged after {} iterations, residual {:.1e}, relative residual {:.1e} > tolerance {:.0e}",
                self.iterations, self.residual, self.relative_residual, self.tolerance
            )
        }
    }

    /// `{name} = {value} ({describe})` or `{name} ≥ {value} ({describe})`, value to 6 decimals.
    pub fn line(&self, name: &str, value: f64) -> String {
        format!(
            "{name} {} {value:.6} ({})",
            self.relation(),
            self.describe()
        )
    }
}
