//! The largest eigenvalue of a symmetric tridiagonal matrix, and the last entry of its unit
//! eigenvector, in O(k) work per call: what Lanczos needs at every step to decide convergence
//! ([`super::lanczos`]). A dense eigendecomposition of the k × k Lanczos matrix costs O(k³) per
//! step, O(k⁴) over a run: at the 200 steps of a clustered spectrum it cost more than the
//! Hessian–vector products themselves.
//!
//! `T` has diagonal `α₁ … α_k` and off-diagonal `β₁ … β_{k−1}`; the Lanczos matrix is unreduced
//! (every `βᵢ > 0`). Hand-written: nalgebra has no tridiagonal eigensolver, and the two formulas
//! below are a few lines each.
//!
//! - **λ_max by Sturm bisection.** The number of negative pivots `dᵢ` of the LDLᵀ factorisation
//!   of `T − x I` (`d₁ = α₁ − x`, `dᵢ = αᵢ − x − βᵢ₋₁²/dᵢ₋₁`) is the number of eigenvalues below
//!   `x` (Sylvester's law of inertia); the count is backward stable (Kahan), so bisection between
//!   the Gershgorin bounds converges to the eigenvalue to working accuracy.
//! - **The last eigenvector entry** by the twisted factorisation of `T − θI` (Dhillon and
//!   Parlett's MRRR kernel; Parlett, *The Symmetric Eigenvalue Problem*, SIAM 1998): the pivots
//!   `d⁺` top-down and `d⁻` bottom-up, the twist `r` where `γ_r = d⁺_r + d⁻_r − (α_r − θ)` is
//!   smallest in magnitude (the eigenvector's largest entries), then `z_r = 1` and the two
//!   bidiagonal recurrences outwards. This is inverse iteration from the best unit vector, as
//!   accurate as a dense solver (`≈ ε‖T‖/gap`). A closed form such as `s_k² = −1/d_k'(θ)` is not:
//!   at convergence θ lies within rounding of the leading block's largest eigenvalue, and the
//!   formula loses every digit there (measured: 3 % on a converged run).

/// The smallest pivot magnitude of the Sturm count (LAPACK's `pivmin`): a zero pivot is replaced
/// by `−pivmin`, as if `x` were perturbed by that much.
fn pivmin(beta: &[f64]) -> f64 {
    let largest = beta.iter().fold(1.0_f64, |m, b| m.max(b * b));
    f64::MIN_POSITIVE * largest
}

/// The number of eigenvalues of `T` below `x`: the negative pivots of `T − x I`.
fn count_below(alpha: &[f64], beta: &[f64], x: f64, pivmin: f64) -> usize {
    let mut count = 0;
    let mut d = 1.0;
    for (i, &a) in alpha.iter().enumerate() {
        let coupling = if i == 0 {
            0.0
        } else {
            beta[i - 1] * beta[i - 1] / d
        };
        d = a - x - coupling;
        if d.abs() < pivmin {
            d = -pivmin;
        }
        if d < 0.0 {
            count += 1;
        }
    }
    count
}

/// λ_max of the symmetric tridiagonal `T` (diagonal `alpha`, off-diagonal `beta`,
/// `beta.len() + 1 == alpha.len() ≥ 1`), by bisection on the Sturm count between the Gershgorin
/// bounds, to the last bit the count resolves.
pub fn largest_eigenvalue(alpha: &[f64], beta: &[f64]) -> f64 {
    let k = alpha.len();
    assert!(k >= 1 && beta.len() + 1 == k, "a k × k tridiagonal matrix");
    let radius = |i: usize| {
        let below = if i > 0 { beta[i - 1].abs() } else { 0.0 };
        let above = if i + 1 < k { beta[i].abs() } else { 0.0 };
        below + above
    };
    let (mut lo, mut hi) = (0..k).fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), i| {
        (lo.min(alpha[i] - radius(i)), hi.max(alpha[i] + radius(i)))
    });
    if lo == hi {
        return lo;
    }
    let pivmin = pivmin(beta);
    // Invariant: fewer than k eigenvalues below lo (λ_max ≥ lo) and all k below hi (λ_max < hi);
    // λ_max may equal the Gershgorin bound itself, so hi is raised by a rounding margin.
    hi += f64::EPSILON * hi.abs().max(lo.abs()).max(f64::MIN_POSITIVE);
    for _ in 0..256 {
        let mid = 0.5 * (lo + hi);
        if mid <= lo || mid >= hi {
            break;
        }
        if count_below(alpha, beta, mid, pivmin) == k {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    0.5 * (lo + hi)
}

/// `s_k²`, the squared last entry of the unit eigenvector of `T`'s eigenvalue `theta` (computed
/// to working accuracy, e.g. by [`largest_eigenvalue`]), by the twisted factorisation of
/// `T − θI`. `None` if the recurrences overflow: the caller then takes the eigenvector another way.
pub fn last_component_squared(alpha: &[f64], beta: &[f64], theta: f64) -> Option<f64> {
    let k = alpha.len();
    assert!(k >= 1 && beta.len() + 1 == k, "a k × k tridiagonal matrix");
    let pivmin = pivmin(beta);
    let guard = |d: f64| if d.abs() < pivmin { -pivmin } else { d };
    // Pivots of the top-down (d⁺) and the bottom-up (d⁻) factorisations.
    let mut down = vec![0.0; k];
    let mut up = vec![0.0; k];
    for i in 0..k {
        let coupling = if i == 0 {
            0.0
        } else {
            beta[i - 1] * beta[i - 1] / down[i - 1]
        };
        down[i] = guard(alpha[i] - theta - coupling);
    }
    for i in (0..k).rev() {
        let coupling = if i + 1 == k {
            0.0
        } else {
            beta[i] * beta[i] / up[i + 1]
        };
        up[i] = guard(alpha[i] - theta - coupling);
    }
    // The twist r minimising |γ_r|, γ_r = d⁺_r + d⁻_r − (α_r − θ) = 1/[(T − θI)⁻¹]_rr: where
    // the eigenvector is largest.
    let twist = (0..k)
        .map(|r| (r, (down[r] + up[r] - (alpha[r] - theta)).abs()))
        .fold(
            (0, f64::INFINITY),
            |best, (r, g)| if g < best.1 { (r, g) } else { best },
        )
        .0;
    // z_r = 1, then outwards: z_i = −β_i/d⁺_i·z_{i+1} above the twist, z_i = −β_{i−1}/d⁻_i·z_{i−1}
    // below it.
    let mut z = vec![0.0; k];
    z[twist] = 1.0;
    for i in (0..twist).rev() {
        z[i] = -beta[i] / down[i] * z[i + 1];
    }
    for i in twist + 1..k {
        z[i] = -beta[i - 1] / up[i] * z[i - 1];
    }
    let norm2: f64 = z.iter().map(|x| x * x).sum();
    let squared = z[k - 1] * z[k - 1] / norm2;
    (norm2.is_finite() && squared.is_finite()).then_some(squared)
}
