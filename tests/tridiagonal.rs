//! The Lanczos matrix's top eigenpair in O(k) (`synthesis::tridiagonal`) against nalgebra's
//! dense symmetric eigensolver (an implementation nobody here wrote): λ_max to a few ulp of the
//! matrix norm, and the squared last entry of its unit eigenvector, on random, graded, clustered
//! and tiny tridiagonal matrices.

use faultpid::synthesis::tridiagonal::{largest_eigenvalue, last_component_squared};
use nalgebra::DMatrix;
use rand::{Rng, SeedableRng};

/// λ_max and the squared last entry of its eigenvector by the dense solver, and ‖T‖_F.
fn oracle(alpha: &[f64], beta: &[f64]) -> (f64, f64, f64) {
    let k = alpha.len();
    let mut t = DMatrix::from_diagonal(&nalgebra::DVector::from_column_slice(alpha));
    for (i, &b) in beta.iter().enumerate() {
        t[(i, i + 1)] = b;
        t[(i + 1, i)] = b;
    }
    let norm = t.norm();
    let eig = t.symmetric_eigen();
    let top = eig.eigenvalues.imax();
    let last = eig.eigenvectors[(k - 1, top)];
    (eig.eigenvalues[top], last * last, norm)
}

/// Compare on one matrix: λ_max within 8 ulp of ‖T‖, `s_k²` within 1e-9 absolute of the dense
/// solver's (the Lanczos residual is `β_k·|s_k|`, compared with a relative tolerance ≥ 1e-12 of
/// λ_max, so this is far finer than what it decides), whenever the formula answers.
fn check(alpha: &[f64], beta: &[f64], label: &str) -> bool {
    let (theta_dense, s2_dense, norm) = oracle(alpha, beta);
    let theta = largest_eigenvalue(alpha, beta);
    assert!(
        (theta - theta_dense).abs() <= 8.0 * f64::EPSILON * norm.max(f64::MIN_POSITIVE),
        "{label}: λ_max {theta:e} vs dense {theta_dense:e} (‖T‖ = {norm:e})"
    );
    match last_component_squared(alpha, beta, theta) {
        Some(s2) => {
            assert!(
                (s2 - s2_dense).abs() <= 1e-9,
                "{label}: s_k² {s2:e} vs dense {s2_dense:e}"
            );
            true
        }
        None => false,
    }
}

#[test]
fn the_largest_eigenvalue_and_its_last_eigenvector_entry_match_the_dense_solver() {
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(2026);
    let mut answered = 0;
    let mut cases = 0;
    for k in [1usize, 2, 3, 5, 13, 40, 120, 200] {
        for trial in 0..6 {
            // Lanczos-like: positive off-diagonal, diagonal of one scale, with a random scale.
            let scale = 10f64.powi(rng.random_range(-3..6));
            let alpha: Vec<f64> = (0..k)
                .map(|_| scale * rng.random_range(-1.0..1.0))
                .collect();
            let beta: Vec<f64> = (1..k)
                .map(|_| scale * rng.random_range(1e-3..1.0))
                .collect();
            cases += 1;
            answered += usize::from(check(&alpha, &beta, &format!("k = {k}, trial {trial}")));
        }
    }
    // Every random case has a well-separated top eigenvalue: the formula answers all of them.
    assert_eq!(answered, cases, "the O(k) formula declined a random matrix");
}

#[test]
fn a_graded_and_a_clustered_matrix_match_the_dense_solver() {
    // Graded: diagonal from 1e6 down to 1e-6 (the Hessian spectra μ* sees span many decades).
    let k = 60;
    let alpha: Vec<f64> = (0..k).map(|i| 10f64.powf(6.0 - 0.2 * i as f64)).collect();
    let beta: Vec<f64> = (1..k).map(|i| 10f64.powf(3.0 - 0.2 * i as f64)).collect();
    assert!(check(&alpha, &beta, "graded"));
    // Clustered: the Lanczos matrix of a clustered top spectrum (the diagonal operator of
    // tests/lanczos.rs), built here by plain Lanczos with full reorthogonalisation.
    let d: Vec<f64> = (0..300).map(|i| 1.0 - 1e-4 * i as f64).collect();
    let (alpha, beta) = lanczos_matrix(&d, 80);
    let answered = check(&alpha, &beta, "clustered");
    println!("clustered: the formula answered: {answered}");
    // A one-by-one and a constant matrix.
    assert_eq!(largest_eigenvalue(&[3.5], &[]), 3.5);
    assert_eq!(last_component_squared(&[3.5], &[], 3.5), Some(1.0));
    // Nearly decoupled: the top eigenvector is e₁ to rounding, its last entry zero.
    assert!(check(&[2.0, 1.0], &[1e-300], "nearly decoupled"));
}

/// The k × k Lanczos matrix of `diag(d)` from a fixed start, with full reorthogonalisation.
fn lanczos_matrix(d: &[f64], k: usize) -> (Vec<f64>, Vec<f64>) {
    let n = d.len();
    let mut q: Vec<f64> = (0..n).map(|i| 1.0 + (i % 7) as f64).collect();
    let norm = q.iter().map(|x| x * x).sum::<f64>().sqrt();
    q.iter_mut().for_each(|x| *x /= norm);
    let mut basis = vec![q];
    let (mut alpha, mut beta) = (Vec::new(), Vec::new());
    for j in 0..k {
        let mut w: Vec<f64> = basis[j].iter().zip(d).map(|(x, a)| a * x).collect();
        alpha.push(w.iter().zip(&basis[j]).map(|(a, b)| a * b).sum());
        for _ in 0..2 {
            for b in &basis {
                let c: f64 = w.iter().zip(b).map(|(a, b)| a * b).sum();
                w.iter_mut().zip(b).for_each(|(x, y)| *x -= c * y);
            }
        }
        let norm = w.iter().map(|x| x * x).sum::<f64>().sqrt();
        if j + 1 < k {
            beta.push(norm);
            basis.push(w.iter().map(|x| x / norm).collect());
        }
    }
    (alpha, beta)
}
