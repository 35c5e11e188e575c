//! What `result.json` of a real bisection synthesis claims, checked from the file itself and
//! independently through the library: the certificate's sign, μ*(k*) ≤ μ_min, the first-order
//! optimality of gains on the box bounds (by finite differences of V_μ), and the Proposition 1
//! diagnostics (re-evaluated from the file's gains and the robot's constants).
//!
//! One synthesis is shared by all tests (a `OnceLock`): the engineering case on N = 200 steps of
//! 1 ms, ε_bis = 0.1, and a box whose upper bound on KP3 (300) lies below the unconstrained
//! optimum (≈ 373 on this horizon), so k* has a gain on an upper bound; KI1 ends on its lower bound
//! (1e-3) on its own. About 20 s of solve in release (most of it the first bracket test from K0).

use assert_cmd::Command;
use faultpid::config::{Config, GainBound};
use faultpid::controller::Gains;
use faultpid::faults::FaultVector;
use faultpid::synthesis::report::solver;
use serde_json::Value;
use std::sync::OnceLock;
use std::time::Instant;

const STEPS: usize = 200;
/// The box: `[1e-3, 1e4]` except KP3 ≤ 300.
const KP3_MAX: f64 = 300.0;

/// The synthesis' config, its `result.json` and `phi_star.csv` (read before the directory goes).
struct Run {
    config: Config,
    result: Value,
    phi_star: Vec<Vec<f64>>,
    /// `directions/kstar_mu_star.csv`: the Lanczos direction of μ*(k*) (unit energy).
    mu_star_direction: Vec<Vec<f64>>,
}

fn config() -> Config {
    let mut c = Config::engineering();
    c.horizon.steps = STEPS;
    c.horizon.tf = 0.2;
    c.synthesis.eps_bisection = 0.1;
    let mut k_max = vec![1e4; 9];
    k_max[2] = KP3_MAX;
    c.synthesis.k_max = GainBound::PerGain(k_max);
    c
}

fn run() -> &'static Run {
    static RUN: OnceLock<Run> = OnceLock::new();
    RUN.get_or_init(|| {
        let dir = tempfile::tempdir().unwrap();
        let config = config();
        let path = dir.path().join("box.toml");
        std::fs::write(&path, config.to_toml()).unwrap();
        let out = dir.path().join("run");
        let start = Instant::now();
        Command::cargo_bin("faultpid")
            .expect("the binary is built")
            .args(["synthesize", "--no-plots", "--config"])
            .arg(&path)
            .arg("--out")
            .arg(&out)
            .assert()
            .success();
        println!("synthesis: {:.1} s wall", start.elapsed().as_secs_f64());
        let result: Value =
            serde_json::from_str(&std::fs::read_to_string(out.join("result.json")).unwrap())
                .unwrap();
        let table = |name: &str| -> Vec<Vec<f64>> {
            std::fs::read_to_string(out.join(name))
                .unwrap()
                .lines()
                .skip(1)
                .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
                .collect()
        };
        Run {
            config,
            result,
            phi_star: table("phi_star.csv"),
            mu_star_direction: table("directions/kstar_mu_star.csv"),
        }
    })
}

fn f(v: &Value) -> f64 {
    v.as_f64().unwrap_or_else(|| panic!("not a number: {v}"))
}

fn floats(v: &Value) -> Vec<f64> {
    v.as_array().unwrap().iter().map(f).collect()
}

/// φ* of the file as the game's fault path: rows 0..N−1 (row N repeats the last stage's φ for a
/// co-simulation master), columns `[φp; φv; φa]` per joint after the time column.
fn phi_path(rows: &[Vec<f64>]) -> Vec<FaultVector<f64, 3>> {
    assert_eq!(rows.len(), STEPS + 1);
    rows[..STEPS]
        .iter()
        .map(|r| FaultVector::<f64, 3>::from_fn(|j, g| r[1 + 3 * g + j]))
        .collect()
}

/// The certificate of `result.json` is a per-stage Cholesky factorisation `−Q_φφ = LLᵀ` in the
/// backward Riccati pass (`synthesis::riccati::backward`, ν = 0); `min_pivot` is the smallest
/// pivot `L_jj²` over all stages. A Cholesky exists iff every pivot is > 0, i.e. iff −Q_φφ ≻ 0,
/// i.e. every stage's φ-block is negative definite — the concavity certificate. So the sign that
/// means "certified concave" is `min_pivot > 0` (the issue's `min_pivot < 0` is the sign of Q_φφ's
/// eigenvalues, not of the pivots). Checked: `concave = true`, one block per stage, a finite
/// positive pivot; and, independently of the Riccati pass, concavity of `J_μ(k*, ·)` at the
/// file's φ* along 8 random directions d and along the file's direction of μ*(k*) (the Lanczos
/// vector, `directions/kstar_mu_star.csv`: the direction in which the fault penalty is most
/// nearly cancelled) by second differences `J(φ*+εd) + J(φ*−εd) − 2J(φ*) < 0` with ε = 1e-3,
/// by rollouts of the game; each must lie below −4·64ε·|J|, so rounding noise of
/// up to 64 ulps of J in each rollout cannot pass for concavity), and `J_μ(k*, φ*)` of the file's
/// φ* equal to `J_star` to 1e-13 relative (φ* is written with 17 significant digits, which
/// round-trips exactly, and the rollout is the same arithmetic: equal up to a few ulps).
#[test]
fn certificate_min_pivot_is_positive_and_j_is_concave_at_phi_star() {
    use rand::{Rng, SeedableRng};
    let r = run();
    let cert = &r.result["certificate"];
    let pivot = f(&cert["min_pivot"]);
    println!("certificate: {cert}");
    assert_eq!(cert["concave"], true);
    assert_eq!(cert["stages"].as_u64(), Some(STEPS as u64));
    assert!(pivot.is_finite() && pivot > 0.0, "min_pivot = {pivot}");

    let mu = f(&r.result["mu"]);
    let s = solver::<3>(&r.config, mu);
    let k = Gains::<f64, 3>::from_flat(&floats(&r.result["gains_flat"]));
    let phi = phi_path(&r.phi_star);
    let j = |p: &[FaultVector<f64, 3>]| s.game.rollout(&k, p).unwrap().cost.total;
    let j_star = j(&phi);
    let gap = (j_star - f(&r.result["J_star"])).abs() / j_star.abs();
    println!(
        "J(k*, φ* of the file) = {j_star:.12}, J_star = {}, relative gap {gap:.2e}",
        r.result["J_star"]
    );
    assert!(gap <= 1e-13);
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(12);
    let eps = 1e-3;
    let noise = 4.0 * 64.0 * f64::EPSILON * j_star.abs();
    let mut directions: Vec<(String, Vec<FaultVector<f64, 3>>)> = (0..8)
        .map(|trial| {
            let d = (0..STEPS)
                .map(|_| FaultVector::<f64, 3>::from_fn(|_, _| rng.random_range(-1.0..1.0)))
                .collect();
            (format!("random {trial}"), d)
        })
        .collect();
    directions.push(("μ*(k*) direction".into(), phi_path(&r.mu_star_direction)));
    for (name, d) in &directions {
        let shifted = |sign: f64| -> Vec<FaultVector<f64, 3>> {
            phi.iter()
                .zip(d)
                .map(|(p, q)| p + q * (sign * eps))
                .collect()
        };
        let second = j(&shifted(1.0)) + j(&shifted(-1.0)) - 2.0 * j_star;
        // The fault penalty −μτΣ‖φᵢ‖² alone contributes −2μτε²Σ‖dᵢ‖² (printed for scale).
        let penalty: f64 =
            -2.0 * mu * s.game.tau() * eps * eps * d.iter().map(|x| x.norm_squared()).sum::<f64>();
        println!(
            "{name}: second difference {second:.3e} ({:.3} of the penalty's {penalty:.3e})",
            second / penalty
        );
        assert!(second < -noise, "J is not concave along {name}: {second}");
    }
}

/// μ*(k*) ≤ μ_min: at μ ≤ μ*(k) the quadratic part of `J_μ(k, ·)` at φ = 0 has a direction of
/// non-negative curvature (μ*(k) = λ_max(∇²_φ J₀)/(2τ)), so a certified saddle at μ_min requires
/// μ*(k*) < μ_min; the reported μ*(k*) is a Lanczos Ritz value, a lower bound on λ_max/(2τ), so
/// the inequality holds for it a fortiori. Also: the status is `attained`, the bracket
/// `μ_lower < μ_min` is closed to ε_bis, and `mu` is μ_min. Exact comparisons (no tolerance:
/// the claim is an inequality).
#[test]
fn mu_star_of_k_star_is_at_most_mu_min() {
    let r = &run().result;
    assert_eq!(r["status"], "attained", "{}", r["message"]);
    let (mu_min, mu_lower, mu_star) = (f(&r["mu_min"]), f(&r["mu_lower"]), f(&r["mu_star"]));
    println!(
        "μ*(k*) = {mu_star:.6} ≤ μ_min = {mu_min:.6}: margin {:.6} ({:.1} %); bracket [{mu_lower:.6}, {mu_min:.6}]",
        mu_min - mu_star,
        100.0 * (mu_min - mu_star) / mu_min
    );
    assert!(mu_star <= mu_min);
    assert_eq!(f(&r["mu"]), mu_min);
    assert!(mu_lower < mu_min && (mu_min - mu_lower) / mu_min <= 0.1);
}

/// First-order optimality on the box: at a minimiser of V_μ over `[k_min, k_max]` a gain on its
/// lower bound has `∂V/∂k ≥ 0` and one on its upper bound `∂V/∂k ≤ 0` (else moving into the box
/// would lower V). For every gain in `gains_on_bounds` (at least one of each kind, asserted):
/// * the value is the configured bound;
/// * `∂V/∂k` by central differences of `V_μ(k) = max_φ J_μ(k, φ)` through the library, the inner
///   problem re-solved from φ = 0 to ‖∇_φ J‖ ≤ 1e-10 at each point, h = 1e-4·max(|k|, 1): it has
///   the sign above, strictly;
/// * the reported gradient (Danskin's ∂J/∂k at the reported φ*) equals a central difference of
///   `J_μ(k, φ*)` with the file's φ* held fixed, and that equals the re-maximised `∂V/∂k`
///   (envelope theorem; the file's φ* is asserted converged to ‖∇_φ J‖ ≤ 1e-10, so its residual
///   adds nothing measurable). Finite-difference tolerance `1e-6·|g| + 64ε·|J|/h`: truncation
///   O(h²) (h/k ≤ 1e-4 for KP3; for KI1 = 1e-3 the step is 1e-4, small against the gains' scale
///   of V's variation, O(10)), plus rounding of up to 32 ulps of J ≈ 1.3e3 in each evaluation
///   divided by h (1.8e-7 for KI1, 6e-10 for KP3, against gradients of 4e-3 and 3e-2). A wrong
///   entry or sign is off by the gradient's own size.
#[test]
fn gains_on_the_box_bounds_have_an_outward_gradient() {
    let r = run();
    let res = &r.result;
    let hits = res["gains_on_bounds"].as_array().unwrap();
    println!("gains on bounds: {hits:?}");
    let names = [
        "KP1", "KP2", "KP3", "KD1", "KD2", "KD3", "KI1", "KI2", "KI3",
    ];
    let lower = [1e-3; 9];
    let mut upper = [1e4; 9];
    upper[2] = KP3_MAX;
    let mu = f(&res["mu"]);
    let mut s = solver::<3>(&r.config, mu);
    s.settings.eps_newton = 1e-10;
    s.settings.max_inner_iterations = 60;
    let k_star = floats(&res["gains_flat"]);
    let reported = floats(&res["outer"]["gradient"]);
    let phi = phi_path(&r.phi_star);
    let j_star = f(&res["J_star"]);
    let residual = *floats(&res["inner"]["residuals"]).last().unwrap();
    println!("final inner residual of the file's φ*: {residual:.2e}");
    assert!(
        residual <= 1e-10,
        "the envelope comparison assumes a converged φ*"
    );
    let v = |k: &[f64]| {
        s.solve_inner(&Gains::from_flat(k), None)
            .expect("certified near k*")
            .value()
    };
    let j_fixed = |k: &[f64]| {
        s.game
            .rollout(&Gains::from_flat(k), &phi)
            .unwrap()
            .cost
            .total
    };
    let central = |g: &dyn Fn(&[f64]) -> f64, j: usize| {
        let h = 1e-4 * k_star[j].abs().max(1.0);
        let (mut up, mut down) = (k_star.clone(), k_star.clone());
        up[j] += h;
        down[j] -= h;
        (g(&up) - g(&down)) / (2.0 * h)
    };
    let mut kinds = (0, 0);
    for hit in hits {
        let name = hit["gain"].as_str().unwrap();
        let j = names.iter().position(|n| *n == name).unwrap();
        let bound = hit["bound"].as_str().unwrap();
        let dv = central(&v, j);
        let dj = central(&j_fixed, j);
        println!(
            "{name} on its {bound} bound ({}): ∂V/∂k by re-maximised differences {dv:.9e}, ∂J/∂k at the file's φ* {dj:.9e}, reported {:.9e}",
            hit["value"], reported[j]
        );
        match bound {
            "lower" => {
                kinds.0 += 1;
                assert_eq!(k_star[j], lower[j], "{name}");
                assert!(
                    dv > 0.0,
                    "{name}: ∂V/∂k = {dv} must be ≥ 0 at a lower bound"
                );
            }
            "upper" => {
                kinds.1 += 1;
                assert_eq!(k_star[j], upper[j], "{name}");
                assert!(
                    dv < 0.0,
                    "{name}: ∂V/∂k = {dv} must be ≤ 0 at an upper bound"
                );
            }
            other => panic!("unknown bound kind {other}"),
        }
        let h = 1e-4 * k_star[j].abs().max(1.0);
        let fd_tol = |g: f64| 1e-6 * g.abs() + 64.0 * f64::EPSILON * j_star.abs() / h;
        let danskin_gap = (reported[j] - dj).abs();
        let envelope_gap = (dv - dj).abs();
        println!(
            "{name}: |reported − ∂J/∂k| = {danskin_gap:.2e} (tolerance {:.2e}), |∂V/∂k − ∂J/∂k| = {envelope_gap:.2e} (tolerance {:.2e})",
            fd_tol(dj),
            2.0 * fd_tol(dj)
        );
        assert!(danskin_gap <= fd_tol(dj), "{name}");
        assert!(envelope_gap <= 2.0 * fd_tol(dj), "{name}");
    }
    assert!(
        kinds.0 >= 1 && kinds.1 >= 1,
        "the box must put a gain on each kind of bound: {kinds:?}"
    );
}

/// The Proposition 1 diagnostics of `result.json` (for K0 and k*, at the result's μ) equal an
/// evaluation in the test: λmin/λmax of the diagonal gains from the file (K0 from the config),
/// Table 3's constants from the robot's Table 2 parameters (a₁ = I1 + L3²m3/12 + LA²m2/3, c₁ =
/// (L3m3 + 2L2m3)/√2, d₁ = √2·m3), ‖q‖ = ‖q0‖ and ‖q̂‖ = ‖q0 − q_d‖ at the initial state,
/// σmax(Fv) = 0.1 (Fv = 0.1·I in the engineering case): the five left-hand sides at the reported
/// α to 1e-12 relative (same few operations, different order), each flag from its lhs' sign, and α
/// the grid point of the documented rule (most conditions, then the largest (19) lhs, first such
/// point of `10^(−6 + 0.05e)`, e = 0..=240).
#[test]
fn proposition1_in_result_json_matches_an_independent_evaluation() {
    let r = run();
    let c = &r.config;
    let p = &c.robot.cylindrical;
    let a1 = p.i1 + p.l3 * p.l3 * p.m3 / 12.0 + p.la * p.la * p.m2 / 3.0;
    let c1 = (p.l3 * p.m3 + 2.0 * p.l2 * p.m3) / 2f64.sqrt();
    let d1 = 2f64.sqrt() * p.m3;
    let norm = |v: &[f64]| v.iter().map(|x| x * x).sum::<f64>().sqrt();
    let q0 = &c.initial.q0;
    let q_hat0: Vec<f64> = q0
        .iter()
        .zip(&c.controller.q_ref)
        .map(|(a, b)| a - b)
        .collect();
    let (q_norm, q_hat_norm) = (norm(q0), norm(&q_hat0));
    let fv_sigma = 0.1;
    assert!(
        (0..3).all(|i| (0..3).all(|j| c.channels.fv[i][j] == if i == j { 0.1 } else { 0.0 })),
        "Fv = 0.1·I"
    );
    let mu = f(&r.result["mu"]);
    let gains = &r.result["gains"];
    let k_star = (floats(&gains["kd"]), floats(&gains["ki"]));
    let k0 = (c.controller.kd.clone(), c.controller.ki.clone());
    let min = |v: &[f64]| v.iter().copied().fold(f64::INFINITY, f64::min);
    let max = |v: &[f64]| v.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    println!(
        "a1 = {a1:.6}, c1 = {c1:.6}, d1 = {d1:.6}, ‖q‖ = {q_norm}, ‖q̂‖ = {q_hat_norm:.6}, μ = {mu:.6}"
    );
    for (label, (kd, ki)) in [("K0", k0), ("k_star", k_star)] {
        let report = &r.result["proposition1"][label];
        let (kd_min, kd_max, ki_min, ki_max) = (min(&kd), max(&kd), min(&ki), max(&ki));
        let lhs = |a: f64| {
            [
                a * kd_min - ki_max / a - a * a * a1,
                a * (a1 + (c1 + d1 * q_norm) * q_hat_norm) - kd_max + mu,
                a * (mu - ki_min),
                1.0 - kd_max * fv_sigma,
                a * (a - kd_max * fv_sigma),
            ]
        };
        let holds = |l: &[f64; 5]| {
            [
                l[0] > 0.0,
                l[1] <= 0.0,
                l[2] <= 0.0,
                l[3] <= 0.0,
                l[4] <= 0.0,
            ]
        };
        let alpha = f(&report["alpha"]);
        let expected = lhs(alpha);
        let got = floats(&report["lhs"]);
        println!(
            "{label}: α = {alpha:.6}, lhs {got:?}, flags {}",
            report["holds"]
        );
        for i in 0..5 {
            let gap = (got[i] - expected[i]).abs();
            println!("{label}: ({}) |Δ lhs| = {gap:.2e}", 19 + i);
            assert!(
                gap <= 1e-12 * expected[i].abs().max(1.0),
                "{label} ({})",
                19 + i
            );
        }
        let flags: Vec<bool> = report["holds"]
            .as_array()
            .unwrap()
            .iter()
            .map(|b| b.as_bool().unwrap())
            .collect();
        let expected_flags = holds(&expected);
        assert_eq!(flags, expected_flags, "{label}");
        assert_eq!(
            report["all_hold"],
            expected_flags.iter().all(|&h| h),
            "{label}"
        );
        // The α rule over the grid, evaluated here.
        let score = |a: f64| {
            let l = lhs(a);
            (holds(&l).iter().filter(|&&h| h).count(), l[0])
        };
        let mut best: Option<(f64, (usize, f64))> = None;
        for e in 0..=240 {
            let a = 10f64.powf(-6.0 + e as f64 * 0.05);
            let sc = score(a);
            if best.is_none_or(|(_, b)| sc.0 > b.0 || (sc.0 == b.0 && sc.1 > b.1)) {
                best = Some((a, sc));
            }
        }
        let (best_alpha, best_score) = best.unwrap();
        println!(
            "{label}: the rule picks α = {best_alpha:.6} ({} conditions, (19) lhs {:.6})",
            best_score.0, best_score.1
        );
        assert!(
            (alpha - best_alpha).abs() <= 1e-12 * best_alpha,
            "{label}: α"
        );
    }
}
