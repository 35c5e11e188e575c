//! The largest eigenvalue of a symmetric operator by Lanczos with partial reorthogonalisation,
//! matrix-free: used for μ*(k) = λ_max(H₀)/(2τ) (docs/method.md, "μ*(k)").
//!
//! Each step subtracts the three-term recurrence `α q_j + β q_{j−1}`. In floating point the basis
//! then loses orthogonality, slowly at first and fast once a Ritz pair converges; left alone, that
//! brings spurious copies of converged Ritz values and residuals that do not belong to the
//! returned vector. Simon's partial reorthogonalisation (H. D. Simon, "The Lanczos algorithm with
//! partial reorthogonalization", Math. Comp. 42 (1984) 115–142; as in R. M. Larsen's PROPACK)
//! keeps the basis **semi-orthogonal**, `|q_jᵀq_k| ≤ √ε` for all `j ≠ k`, which is enough for the
//! tridiagonal matrix to be the operator's projection onto the Krylov space to rounding (its
//! Ritz values as accurate as with a fully orthogonal basis). It tracks estimates
//! `ω_{j,k} ≈ q_jᵀq_k` by the recurrence the three-term relation implies
//!
//! `β_{j+1} ω_{j+1,k} = β_{k+1} ω_{j,k+1} + (α_k − α_j) ω_{j,k} + β_k ω_{j,k−1} − β_j ω_{j−1,k}`
//!
//! (plus a rounding term `ε√n·‖T‖` of the sign of the sum, and `ω_{j+1,j} = ε√n·‖T‖/β_{j+1}`), and
//! only when an estimate exceeds √ε projects the new residual off the whole basis — at that step
//! and the next (the vector before it is only semi-orthogonal). The projection is classical
//! Gram–Schmidt, repeated once when it removed more than `1 − 1/√2` of the norm (the
//! Daniel–Gragg–Kaufman–Stewart criterion; "twice is enough"); a pass reads the basis twice, once
//! for all the dot products and once for the update, and both are split over threads: each dot
//! product and each entry's update is summed in the same order by one thread, and the estimates
//! depend on α and β only, so the run is the same for any thread count. On the engineering k*
//! (200 steps, 18 000 unknowns) it projects 6 times where full reorthogonalisation projected at
//! every step (docs/benchmarks.md, "Lanczos reorthogonalises where the basis needs it").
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
    /// Steps whose residual was projected off the whole basis (partial reorthogonalisation:
    /// only where the estimated loss of orthogonality called for it).
    pub reorthogonalisations: usize,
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
    apply: impl FnMut(&DVector<f64>) -> DVector<f64>,
    max_iter: usize,
    tol: f64,
    threads: usize,
) -> LanczosResult {
    run(dim, apply, max_iter, tol, threads).0
}

/// [`lambda_max_on`], with the Lanczos basis it built (for the tests of its orthogonality).
fn run(
    dim: usize,
    mut apply: impl FnMut(&DVector<f64>) -> DVector<f64>,
    max_iter: usize,
    tol: f64,
    threads: usize,
) -> (LanczosResult, Vec<DVector<f64>>) {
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
        reorthogonalisations: 0,
    };
    let mut orthogonality = Orthogonality::new(dim);
    let mut reorthogonalisations = 0;
    for it in 0..max_iter {
        let mut w = apply(&basis[it]);
        let a = w.dot(&basis[it]);
        alpha.push(a);
        // The three-term recurrence, then the whole basis projected off only where the
        // estimated loss of orthogonality calls for it.
        w.axpy(-a, &basis[it], 1.0);
        if let Some(&b) = beta.last() {
            w.axpy(-b, &basis[it - 1], 1.0);
        }
        let mut bnorm = w.norm();
        if orthogonality.advance(&alpha, &beta, bnorm) {
            bnorm = reorthogonalise(&basis, &mut w, bnorm, threads);
            orthogonality.reset();
            reorthogonalisations += 1;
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
            reorthogonalisations,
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
    (best, basis)
}

/// Simon's estimates `ω_{j,k} ≈ q_jᵀq_k` of the basis' loss of orthogonality (module doc), for
/// the newest vector and the one before, and when to project.
struct Orthogonality {
    /// `ω_{j,k}` for the newest vector `q_j`, `k = 0..=j` (`ω_{j,j} = 1`).
    newest: Vec<f64>,
    /// `ω_{j−1,k}`, `k = 0..j`.
    before: Vec<f64>,
    /// The rounding one step adds, relative to `‖T‖`: `ε√n`.
    unit: f64,
    /// The running estimate of `‖T‖`: the largest `|α_j| + β_j + β_{j+1}` so far.
    norm: f64,
    /// The last step projected because an estimate exceeded √ε: the next one projects too.
    again: bool,
}

impl Orthogonality {
    fn new(dim: usize) -> Self {
        Orthogonality {
            newest: vec![1.0],
            before: Vec::new(),
            unit: f64::EPSILON * (dim as f64).sqrt(),
            norm: 0.0,
            again: false,
        }
    }

    /// The estimates for `q_{j+1} = r/β_{j+1}` from `α_0..=α_j`, `β_1..=β_j` (`beta[k]` couples
    /// `q_k` and `q_{k+1}`) and `β_{j+1}`; whether `r` must be projected off the basis.
    fn advance(&mut self, alpha: &[f64], beta: &[f64], beta_next: f64) -> bool {
        let j = alpha.len() - 1;
        let a = alpha[j];
        let beta_j = if j >= 1 { beta[j - 1] } else { 0.0 };
        self.norm = self.norm.max(a.abs() + beta_j + beta_next);
        let noise = self.unit * self.norm;
        let (w, before) = (&self.newest, &self.before);
        let mut next = vec![0.0; j + 2];
        for k in 0..j {
            let mut t = beta[k] * w[k + 1] + (alpha[k] - a) * w[k] - beta_j * before[k];
            if k >= 1 {
                t += beta[k - 1] * w[k - 1];
            }
            next[k] = (t + t.signum() * noise) / beta_next;
        }
        next[j] = noise / beta_next;
        next[j + 1] = 1.0;
        // A NaN (β = 0 with nothing to divide) projects too.
        let exceeded = next[..j]
            .iter()
            .any(|x| x.abs() > SEMI_ORTHOGONAL || x.is_nan());
        self.before = std::mem::replace(&mut self.newest, next);
        let project = exceeded || self.again;
        self.again = exceeded && !self.again;
        project
    }

    /// The newest vector was projected off the whole basis: orthogonal to it to rounding.
    fn reset(&mut self) {
        let j = self.newest.len() - 1;
        self.newest[..j].fill(self.unit);
    }
}

/// The loss of orthogonality partial reorthogonalisation tolerates: √ε = 2⁻²⁶.
const SEMI_ORTHOGONAL: f64 = 1.490_116_119_384_765_6e-8;

/// Project `w` (norm `norm`) off the whole basis: a classical Gram–Schmidt pass, and a second
/// where the first left less than 1/√2 of the norm. Returns the new norm.
fn reorthogonalise(basis: &[DVector<f64>], w: &mut DVector<f64>, norm: f64, threads: usize) -> f64 {
    let mut before = norm;
    let mut after = norm;
    for _ in 0..2 {
        project_out(basis, w, threads);
        after = w.norm();
        if after >= REPEAT_BELOW * before {
            break;
        }
        before = after;
    }
    after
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

#[cfg(test)]
mod tests {
    use super::{SEMI_ORTHOGONAL, run};
    use nalgebra::DVector;

    /// `diag(d)·v`.
    fn diagonal(d: &[f64]) -> impl FnMut(&DVector<f64>) -> DVector<f64> + '_ {
        move |v| DVector::from_iterator(d.len(), d.iter().zip(v.iter()).map(|(a, x)| a * x))
    }

    /// The largest `|q_jᵀq_k|`, `j ≠ k`, and `|‖q_j‖ − 1|` of a basis, computed here.
    fn loss_of_orthogonality(basis: &[DVector<f64>]) -> (f64, f64) {
        let mut off: f64 = 0.0;
        let mut unit: f64 = 0.0;
        for (j, qj) in basis.iter().enumerate() {
            unit = unit.max((qj.norm() - 1.0).abs());
            for qk in &basis[..j] {
                off = off.max(qj.dot(qk).abs());
            }
        }
        (off, unit)
    }

    /// `SEMI_ORTHOGONAL` is √ε.
    #[test]
    fn the_tolerated_loss_is_the_square_root_of_epsilon() {
        assert_eq!(SEMI_ORTHOGONAL, f64::EPSILON.sqrt());
    }

    /// A run long past the convergence of its top Ritz pairs (eigenvalues 1 − 0.01·√i, i < 2000, a
    /// tolerance it cannot meet, 300 steps): without reorthogonalisation such a basis loses
    /// orthogonality completely (measured here on the same operator: the three-term recurrence
    /// alone). With partial reorthogonalisation, every pair of the 300 basis vectors, computed
    /// here, is orthogonal to within a small multiple of √ε, while only some steps projected.
    #[test]
    fn partial_reorthogonalisation_keeps_the_basis_semi_orthogonal() {
        let d: Vec<f64> = (0..2000).map(|i| 1.0 - 0.01 * (i as f64).sqrt()).collect();
        let (result, basis) = run(d.len(), diagonal(&d), 300, 1e-300, 2);
        let (off, unit) = loss_of_orthogonality(&basis);
        println!(
            "{} steps, {} projected; largest |q_jᵀq_k| = {off:.3e}, largest |‖q_j‖ − 1| = {unit:.3e}",
            result.iterations, result.reorthogonalisations
        );
        assert_eq!(result.iterations, 300);
        assert!(off <= 10.0 * SEMI_ORTHOGONAL, "{off:.3e}");
        assert!(unit <= 1e-14, "{unit:.3e}");
        assert!(result.reorthogonalisations > 0, "the basis needed some");
        assert!(
            result.reorthogonalisations < result.iterations / 2,
            "{} of {} steps projected",
            result.reorthogonalisations,
            result.iterations
        );
        // The same operator without any projection: the three-term recurrence alone.
        let mut plain = vec![basis[0].clone()];
        let mut beta = 0.0;
        for j in 0..299 {
            let mut w = diagonal(&d)(&plain[j]);
            let a = w.dot(&plain[j]);
            w.axpy(-a, &plain[j], 1.0);
            if j > 0 {
                w.axpy(-beta, &plain[j - 1], 1.0);
            }
            beta = w.norm();
            plain.push(w / beta);
        }
        let (plain_off, _) = loss_of_orthogonality(&plain);
        println!("three-term recurrence alone: largest |q_jᵀq_k| = {plain_off:.3e}");
        assert!(
            plain_off > 0.1,
            "{plain_off:.3e}: the operator loses orthogonality"
        );
    }
}
