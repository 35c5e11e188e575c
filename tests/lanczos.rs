//! Lanczos' λ_max (μ*(k)) says how sure it is: `converged`, the residual against the tolerance,
//! and "≥" (a lower bound) when the iteration cap stops it first — in the library
//! (`synthesis::lanczos::lambda_max`) and in `faultpid evaluate`'s output and `evaluation.json`.

use assert_cmd::Command;
use faultpid::synthesis::lanczos::{lambda_max, lambda_max_on};
use nalgebra::DVector;

/// `diag(d)·v`.
fn diagonal(d: &[f64]) -> impl FnMut(&DVector<f64>) -> DVector<f64> + '_ {
    move |v| DVector::from_iterator(d.len(), d.iter().zip(v.iter()).map(|(a, x)| a * x))
}

/// `‖diag(d)·y − θy‖` and `yᵀ diag(d) y`, computed here from the returned Ritz vector.
fn residual_and_rayleigh(d: &[f64], y: &DVector<f64>, theta: f64) -> (f64, f64) {
    let r = d
        .iter()
        .zip(y.iter())
        .map(|(a, x)| ((a - theta) * x).powi(2))
        .sum::<f64>()
        .sqrt();
    let q = d.iter().zip(y.iter()).map(|(a, x)| a * x * x).sum::<f64>();
    (r, q)
}

/// A clustered top spectrum (eigenvalues 1, 0.9999, 0.9998, …, 300 of them, spacing 1e-4) and a
/// cap of 20 iterations: Lanczos cannot resolve the top eigenvalue (Kaniel–Paige: the error decays
/// like exp(−2k·√g) with g = 1e-4/0.0299, i.e. only ≈ 10× after 20 steps), so the run must report
/// `converged = false` with a relative residual above the tolerance 1e-8, and its value must be
/// a lower bound of λ_max = 1 (the largest Ritz value is a Rayleigh quotient; allowance 4 ulp for
/// rounding). The residual it reports is recomputed here from its Ritz vector (agreement to 1e-10:
/// partial reorthogonalisation keeps the basis semi-orthogonal, `|q_jᵀq_k| ≤ √ε`), and the
/// reported state reads "≥ … not converged".
#[test]
fn a_clustered_top_spectrum_under_a_small_cap_reports_not_converged_and_a_lower_bound() {
    let d: Vec<f64> = (0..300).map(|i| 1.0 - 1e-4 * i as f64).collect();
    let lambda_true = 1.0;
    let (cap, tol) = (20, 1e-8);
    let r = lambda_max(d.len(), diagonal(&d), cap, tol);
    let s = r.state();
    let (res_here, rayleigh) = residual_and_rayleigh(&d, &r.vector, r.lambda_max);
    println!(
        "clustered: θ = {:.12}, λ_max − θ = {:.3e}, {} iterations, residual {:.3e} (recomputed {:.3e}), relative {:.3e} vs tolerance {tol:.0e}, converged {}",
        r.lambda_max,
        lambda_true - r.lambda_max,
        r.iterations,
        r.residual,
        res_here,
        s.relative_residual,
        r.converged
    );
    assert!(
        !r.converged,
        "cannot converge in {cap} steps on this spectrum"
    );
    assert_eq!(r.iterations, cap, "stopped by the cap");
    assert_eq!(r.tolerance, tol);
    assert!(
        r.residual > tol * r.lambda_max,
        "residual {} ≤ tolerance·θ",
        r.residual
    );
    assert!(s.relative_residual > s.tolerance);
    assert!((s.relative_residual - r.residual / r.lambda_max).abs() <= 1e-15 * s.relative_residual);
    // A lower bound of λ_max (to rounding), and a sensible one: above the 20th eigenvalue.
    assert!(
        r.lambda_max <= lambda_true + 4.0 * f64::EPSILON,
        "Ritz value {} above λ_max",
        r.lambda_max
    );
    assert!(r.lambda_max > d[20]);
    // The reported residual and value belong to the returned vector.
    assert!(
        (res_here - r.residual).abs() <= 1e-10 * (1.0 + r.residual),
        "reported {} vs recomputed {res_here}",
        r.residual
    );
    assert!((rayleigh - r.lambda_max).abs() <= 1e-12);
    // The reported state.
    assert_eq!((s.iterations, s.converged), (cap, false));
    assert_eq!(s.relation(), "≥");
    let line = s.line("μ*(k)", r.lambda_max);
    println!("{line}");
    assert!(
        line.starts_with(&format!("μ*(k) ≥ {:.6} (", r.lambda_max)),
        "{line}"
    );
    assert!(
        line.contains("not converged after 20 iterations") && line.contains("lower bound"),
        "{line}"
    );
}

/// A well-separated top eigenvalue (λ_max = 2, the other 299 in [0, 0.997], gap δ = 1.003):
/// Lanczos converges well before the cap, `converged = true` with relative residual ≤ 1e-8, and the
/// value meets the precision the residual implies: by Kato–Temple, for the Rayleigh quotient θ of a
/// unit vector with residual r and the second eigenvalue λ₂ < θ, 0 ≤ λ_max − θ ≤ r²/(θ − λ₂);
/// asserted with an allowance of 4 ulp of λ_max for rounding (r²/(θ − λ₂) is itself ≈ 1e-16 here).
/// The reported state reads "= … converged".
#[test]
fn a_well_separated_top_eigenvalue_converges_to_the_precision_its_residual_implies() {
    let mut d: Vec<f64> = (0..300).map(|i| 1.0 - i as f64 / 300.0).collect();
    d[0] = 2.0; // the rest: 0.99667 … 0.00333
    let lambda_true = 2.0;
    let lambda2 = 1.0 - 1.0 / 300.0;
    let (cap, tol) = (200, 1e-8);
    let r = lambda_max(d.len(), diagonal(&d), cap, tol);
    let s = r.state();
    let (res_here, _) = residual_and_rayleigh(&d, &r.vector, r.lambda_max);
    let bound = r.residual.powi(2) / (r.lambda_max - lambda2);
    let err = lambda_true - r.lambda_max;
    println!(
        "separated: θ = {:.16}, λ_max − θ = {err:.3e}, Kato–Temple bound r²/(θ − λ₂) = {bound:.3e}, {} iterations, residual {:.3e} (recomputed {res_here:.3e}), relative {:.3e}",
        r.lambda_max, r.iterations, r.residual, s.relative_residual
    );
    assert!(r.converged);
    assert!(r.iterations < cap, "converged before the cap");
    assert!(s.relative_residual <= tol);
    assert!(r.residual <= tol * r.lambda_max);
    assert!(err >= -4.0 * f64::EPSILON * lambda_true, "θ above λ_max");
    assert!(
        err <= bound + 4.0 * f64::EPSILON * lambda_true,
        "{err} > {bound}"
    );
    assert!((res_here - r.residual).abs() <= 1e-10 * (1.0 + r.residual));
    assert_eq!(s.relation(), "=");
    let line = s.line("μ*(k)", r.lambda_max);
    println!("{line}");
    assert!(
        line.starts_with(&format!("μ*(k) = {:.6} (", r.lambda_max)),
        "{line}"
    );
    assert!(line.contains("Lanczos converged"), "{line}");
}

/// The reorthogonalisation is split over threads (dot products by basis vector, the update by
/// entry range), each sum still taken by one thread in the serial order, and where it projects
/// depends on α and β only: the whole run — Ritz value, residual, iteration count, the steps that
/// projected and Ritz vector — is the same to the bit on 1, 2, 3 and 8 threads. The operator is
/// big enough for the split to happen (4000 unknowns, up to 150 basis vectors), its top spectrum
/// clustered enough to need many steps (eigenvalues 1 − 1e-3·i), the tolerance (1e-14) tight
/// enough for the basis to need projections, and the run must still give a lower bound of
/// λ_max = 1 whose reported residual is its Ritz vector's.
#[test]
fn the_reorthogonalisation_gives_the_same_run_on_any_thread_count() {
    let d: Vec<f64> = (0..4000).map(|i| 1.0 - 1e-3 * (i as f64).sqrt()).collect();
    let (cap, tol) = (150, 1e-14);
    let runs: Vec<_> = [1, 2, 3, 8]
        .iter()
        .map(|&t| lambda_max_on(d.len(), diagonal(&d), cap, tol, t))
        .collect();
    let r = &runs[0];
    let (res_here, _) = residual_and_rayleigh(&d, &r.vector, r.lambda_max);
    println!(
        "θ = {:.15}, {} iterations ({} projected the basis), residual {:.3e} (recomputed {res_here:.3e}), converged {}",
        r.lambda_max, r.iterations, r.reorthogonalisations, r.residual, r.converged
    );
    for (t, other) in [2, 3, 8].iter().zip(&runs[1..]) {
        assert_eq!(other, r, "{t} threads differ from one");
    }
    assert!(r.iterations > 44, "the basis outgrew the serial threshold");
    assert!(
        r.reorthogonalisations > 2,
        "{} steps projected the basis: the split passes ran",
        r.reorthogonalisations
    );
    assert!(r.lambda_max <= 1.0 + 4.0 * f64::EPSILON);
    assert!(r.lambda_max > d[10]);
    assert!((res_here - r.residual).abs() <= 1e-10 * (1.0 + r.residual));
}

/// The engineering case on 300 steps of 1 ms, with `synthesis.lanczos_iterations = cap` and
/// `synthesis.lanczos_tolerance = tol`.
fn short_config(dir: &std::path::Path, cap: usize, tol: f64) -> std::path::PathBuf {
    let path = dir.join(format!("short-{cap}-{tol:e}.toml"));
    let mut c = faultpid::config::Config::engineering();
    c.horizon.steps = 300;
    c.horizon.tf = 0.3;
    c.synthesis.lanczos_iterations = cap;
    c.synthesis.lanczos_tolerance = tol;
    std::fs::write(&path, c.to_toml()).unwrap();
    path
}

/// What `faultpid evaluate` reported about μ*(k).
struct Reported {
    mu_star: f64,
    iterations: usize,
    residual: f64,
    relative: f64,
    converged: bool,
}

/// Run `faultpid evaluate` with a Lanczos cap and tolerance; check that the CLI line, the table
/// row and `evaluation.json`'s `mu_star_lanczos` agree with each other and with residual vs
/// tolerance (see the test below).
fn evaluate(dir: &std::path::Path, cap: usize, tol: f64) -> Reported {
    let cfg = short_config(dir, cap, tol);
    let out = dir.join(format!("eval-{cap}-{tol:e}"));
    let a = Command::cargo_bin("faultpid")
        .unwrap()
        .args(["evaluate", "--no-plots", "--mu", "1", "--config"])
        .arg(&cfg)
        .arg("--out")
        .arg(&out)
        .assert()
        .success();
    let text = String::from_utf8(a.get_output().stdout.clone()).unwrap();
    let e: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("evaluation.json")).unwrap())
            .unwrap();
    let mu_star = e["mu_star"].as_f64().unwrap();
    let l = &e["mu_star_lanczos"];
    let r = Reported {
        mu_star,
        iterations: l["iterations"].as_u64().unwrap() as usize,
        residual: l["residual"].as_f64().unwrap(),
        relative: l["relative_residual"].as_f64().unwrap(),
        converged: l["converged"].as_bool().unwrap(),
    };
    let tolerance = l["tolerance"].as_f64().unwrap();
    let tau = e["integrator"]["tau"].as_f64().unwrap();
    let line = text
        .lines()
        .find(|l| l.starts_with("μ*(k) "))
        .unwrap_or_else(|| panic!("no μ*(k) line in {text}"));
    let row = text
        .lines()
        .find(|l| l.starts_with("| μ*(k) |"))
        .unwrap_or_else(|| panic!("no μ*(k) row in {text}"));
    println!("cap {cap}, tolerance {tol:e}:\n    {line}\n    table: {row}\n    json: {l}");
    assert_eq!(tolerance, tol, "the config's synthesis.lanczos_tolerance");
    assert!(r.iterations >= 1 && r.iterations <= cap);
    let lambda = 2.0 * tau * mu_star;
    assert!(
        (r.relative - r.residual / lambda).abs() <= 1e-12 * r.relative,
        "relative residual {} vs residual/(2τμ*) {}",
        r.relative,
        r.residual / lambda
    );
    assert_eq!(
        r.converged,
        r.relative <= tolerance,
        "converged {} with relative residual {}, tolerance {tolerance}",
        r.converged,
        r.relative
    );
    if r.converged {
        let head = format!(
            "μ*(k) = {mu_star:.6} (Lanczos converged: {} iterations, relative residual {:.1e}",
            r.iterations, r.relative
        );
        assert!(line.starts_with(&head), "{line}");
        assert!(row.contains(&format!("| {mu_star:.6} |")), "{row}");
    } else {
        let head = format!(
            "μ*(k) ≥ {mu_star:.6} (lower bound: Lanczos not converged after {} iterations, residual {:.1e}, relative residual {:.1e} > tolerance",
            r.iterations, r.residual, r.relative
        );
        assert!(line.starts_with(&head), "{line}");
        assert!(line.contains("γ* ≥"), "{line}");
        assert!(
            row.contains(&format!("≥ {mu_star:.6} (not converged)")),
            "{row}"
        );
    }
    r
}

/// `faultpid evaluate` prints μ*(k) with its convergence state and writes the same state to
/// `evaluation.json` (`mu_star_lanczos`), consistently: `converged ⇔ relative_residual ≤
/// tolerance`, `relative_residual = residual/(2τ·μ*)` (the residual is of the Hessian, λ_max =
/// 2τμ*; 1e-12 relative, the two are one division apart), "=" or "≥" on the CLI line and in the
/// table as converged or not. Three runs, from the same seeded start vector (so their Krylov
/// spaces are nested and a longer run's Ritz value is never smaller; allowance 1e-12 relative):
/// * cap 3, tolerance 1e-8: not converged (2700 fault unknowns; three Krylov vectors do not span
///   an invariant subspace of this Hessian), stopped by the cap;
/// * cap 200, tolerance 1e-8 (the defaults): whichever state it reports, consistent;
/// * cap 200, tolerance 1e-4: when the previous run's final relative residual is ≤ 1e-4, this run
///   (the same iteration, another stopping test) must stop at or before step 200 converged.
#[test]
fn evaluate_prints_and_records_whether_lanczos_converged() {
    let dir = tempfile::tempdir().unwrap();
    let capped = evaluate(dir.path(), 3, 1e-8);
    assert!(!capped.converged);
    assert_eq!(capped.iterations, 3);
    let full = evaluate(dir.path(), 200, 1e-8);
    let loose = evaluate(dir.path(), 200, 1e-4);
    println!(
        "μ*: {:.9} (3 steps) ≤ {:.9} ({} steps, relative residual {:.2e}); tolerance 1e-4: {:.9} after {} steps, converged {}",
        capped.mu_star,
        full.mu_star,
        full.iterations,
        full.relative,
        loose.mu_star,
        loose.iterations,
        loose.converged
    );
    assert!(capped.mu_star <= full.mu_star * (1.0 + 1e-12));
    assert!(loose.mu_star <= full.mu_star * (1.0 + 1e-12));
    assert!(
        full.relative <= 1e-4,
        "premise: the default run ends below 1e-4"
    );
    assert!(loose.converged && loose.iterations <= full.iterations);
    assert!(loose.relative <= 1e-4);
}
