//! The bracket search's descent (method document, "Bisection"): below the first feasible μ it
//! halves, except that its first step is re-based at `start_factor·μ*(k₁)` (and the floor with
//! it) when the first feasible gains k₁ have a threshold more than 16 times below that μ. These tests replay the
//! first test's outer solve independently, compute μ*(k₁) by a full Lanczos run, and check the
//! placement of every descent test against the rule, and that the search still ends on its
//! stopping rule.

use faultpid::config::Config;
use faultpid::robot::Robot;
use faultpid::synthesis::Solver;
use faultpid::synthesis::bisection::{Bisection, BisectionOutcome};
use faultpid::synthesis::report::solver;

/// A case on a short horizon.
fn short(mut c: Config, steps: usize, tf: f64) -> Config {
    c.horizon.steps = steps;
    c.horizon.tf = tf;
    c
}

/// The descent tests: the `bracket` tests after the first feasible one, up to the first
/// infeasible one (included).
fn descent(b: &Bisection<3>) -> Vec<(f64, bool, Option<f64>)> {
    let first = b
        .steps
        .iter()
        .position(|s| s.feasible)
        .expect("a feasible test");
    let mut out = Vec::new();
    for s in b.steps[first + 1..]
        .iter()
        .take_while(|s| s.phase == "bracket")
    {
        out.push((s.mu, s.feasible, s.placed_at_mu_star));
        if !s.feasible {
            break;
        }
    }
    out
}

/// The search ended on its own rule: a bracket narrower than ε_bis, or the floor reached.
fn ended_on_its_rule(b: &Bisection<3>, eps: f64, floor: f64) {
    match &b.outcome {
        BisectionOutcome::Attained {
            mu_min, mu_lower, ..
        } => assert!(
            (mu_min - mu_lower) / mu_min <= eps && mu_lower < mu_min,
            "bracket [{mu_lower}, {mu_min}] wider than ε_bis"
        ),
        BisectionOutcome::NotAttained { mu_floor, .. } => {
            assert!(
                (mu_floor - floor).abs() <= 1e-12 * floor,
                "floor {mu_floor} ≠ {floor}"
            )
        }
        other => panic!("the search did not end on its rule: {other:?}"),
    }
}

/// A search from the case's K0 at `start_factor·μ*(K0)`, and the first test's gains k₁ replayed
/// independently (the same outer solve from K0, cold) with their μ*(k₁) by a full Lanczos run.
struct Search {
    solver: Solver<Robot<3>, 3>,
    mu_k0: f64,
    mu0: f64,
    bisection: Bisection<3>,
    mu_k1: f64,
    mu_k1_converged: bool,
}

fn search(config: &Config) -> Search {
    let solver = solver::<3>(config, 0.0);
    let k0 = config.gains::<3>();
    let (mu_k0, _) = solver.mu_star(&k0).unwrap();
    let mu0 = solver.settings.start_factor * mu_k0;
    let bisection = solver.bisect(&k0, mu0, |_| {});
    assert!(
        bisection.steps[0].feasible,
        "the first test at start_factor·μ*(K0)"
    );
    let k1 = solver
        .at_mu(mu0)
        .solve_outer(&k0, None, |_, _, _| {})
        .unwrap()
        .gains;
    let (mu_k1, lanczos) = solver.mu_star(&k1).unwrap();
    Search {
        solver,
        mu_k0,
        mu0,
        bisection,
        mu_k1,
        mu_k1_converged: lanczos.converged,
    }
}

#[test]
fn the_descent_is_re_based_once_at_the_first_gains_threshold_when_it_lies_far_below() {
    // The paper's case: K0's threshold is three orders above the first solution's.
    let r = search(&short(Config::default(), 300, 0.3));
    let (s, b, mu_k0, mu0, mu_k1) = (&r.solver, &r.bisection, r.mu_k0, r.mu0, r.mu_k1);
    assert!(
        r.mu_k1_converged,
        "a full Lanczos run to compare the placement with"
    );
    let steps = descent(b);
    println!(
        "μ*(K0) = {mu_k0:.6}, μ*(k₁) = {mu_k1:.6}; descent {steps:?}; outcome after {} tests",
        b.steps.len()
    );
    assert!(
        s.settings.start_factor * mu_k1 * 16.0 < mu0,
        "the case re-bases"
    );
    let (mu_first, _, placed) = steps[0];
    let placed = placed.expect("the first descent test is re-based");
    // The placement's Lanczos is a lower bound of the full run's, and close to it.
    assert!(
        placed <= mu_k1 * (1.0 + 1e-10),
        "{placed} > μ*(k₁) = {mu_k1}"
    );
    assert!(
        (mu_k1 - placed) / mu_k1 < 1e-3,
        "{placed} vs μ*(k₁) = {mu_k1}"
    );
    assert_eq!(mu_first, s.settings.start_factor * placed);
    // The floor is re-based on the descent's start; every later descent test halves.
    let floor = s.settings.floor_fraction * mu_first;
    for w in steps.windows(2) {
        assert_eq!(w[1].2, None);
        assert_eq!(w[1].0, (0.5 * w[0].0).max(floor));
    }
    ended_on_its_rule(b, s.settings.eps_bisection, floor);
}

#[test]
fn the_descent_halves_when_the_first_gains_threshold_is_near() {
    let r = search(&short(Config::engineering(), 300, 0.3));
    let (s, b, mu_k0, mu0, mu_k1) = (&r.solver, &r.bisection, r.mu_k0, r.mu0, r.mu_k1);
    let steps = descent(b);
    println!("μ*(K0) = {mu_k0:.6}, μ*(k₁) = {mu_k1:.6}; descent {steps:?}");
    assert!(
        s.settings.start_factor * mu_k1 * 16.0 > mu0,
        "the case does not re-base"
    );
    let floor = s.settings.floor_fraction * mu0;
    let mut mu = mu0;
    for (mu_t, _, placed) in &steps {
        assert_eq!(*placed, None);
        mu = (0.5 * mu).max(floor);
        assert_eq!(*mu_t, mu, "a halving");
    }
    assert!(
        steps.last().is_some_and(|s| !s.1),
        "the descent ended infeasible"
    );
    ended_on_its_rule(b, s.settings.eps_bisection, floor);
}
