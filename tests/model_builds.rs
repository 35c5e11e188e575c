//! The build ledger (`synthesis::ledger`): what a solve reports about the second-order models it
//! built. Checked against the structure of the algorithm (an inner Newton solve of n iterations
//! builds n + 1 models over (x, φ); an outer solve builds one model over (x, k, φ) per iteration
//! plus the one that finds the projected gradient small, some of them made by the inner solves as
//! their last build, and every extra one a wrong guess of such a solve), against an independent
//! replay of the first feasibility test, and against the tests' own wall time.

use faultpid::config::Config;
use faultpid::synthesis::bisection::model_builds;
use faultpid::synthesis::report::solver;

/// The paper case on a short horizon (as in tests/bisection_descent.rs).
fn short(mut c: Config) -> Config {
    c.horizon.steps = 300;
    c.horizon.tf = 0.3;
    c
}

#[test]
fn the_ledger_counts_one_build_per_newton_iteration_and_one_to_certify() {
    let config = short(Config::default());
    let base = solver::<3>(&config, 0.0);
    let k0 = config.gains::<3>();
    let (mu_k0, _) = base.mu_star(&k0).unwrap();
    let mu0 = base.settings.start_factor * mu_k0;

    // An inner solve from φ = 0: its iterations plus the certifying build, all over (x, φ).
    let inner = base.at_mu(mu0);
    let solution = inner.solve_inner(&k0, None).expect("certified at 2 μ*(K0)");
    let count = inner.builds.count();
    println!("inner solve: {} iterations, {count:?}", solution.iterations);
    assert!(solution.iterations >= 1);
    assert_eq!(count.inner, solution.iterations + 1);
    assert_eq!((count.outer, count.ahead), (0, 0), "no outer step follows");
    assert!(count.inner_seconds > 0.0 && count.outer_seconds == 0.0);

    // The first feasibility test's outer solve, replayed on its own solver.
    let replay = base.at_mu(mu0);
    let outer = replay
        .solve_outer(&k0, None, |_, _, _| {})
        .expect("the first test is feasible");
    let count = replay.builds.count();
    let iterations = outer.history.len();
    println!(
        "outer solve: {iterations} outer, {} inner iterations, {count:?}",
        outer.inner_iterations
    );
    // One model over (x, k, φ) per iteration and the final one; an inner solve that made its last
    // build for an outer step that did not come (a wrong guess) adds one.
    assert!(count.outer > iterations);
    assert!(count.outer - (iterations + 1) <= count.ahead);
    assert!(
        count.ahead > 0,
        "the solves converge quadratically: some guess"
    );
    // The start's solve and every accepted trial's solve certify with one build more than they
    // iterate, in either layout; rejected trials build too.
    assert!(count.inner + count.ahead > outer.inner_iterations + iterations);

    // The search records the same first test, and its totals are the sum of its tests.
    let search = base.bisect(&k0, mu0, |_| {});
    let first = &search.steps[0];
    assert!(first.feasible);
    assert_eq!(
        (first.model_builds.inner, first.model_builds.outer),
        (count.inner, count.outer)
    );
    let total = model_builds(&search.steps);
    assert_eq!(
        total.inner,
        search
            .steps
            .iter()
            .map(|s| s.model_builds.inner)
            .sum::<usize>()
    );
    for step in &search.steps {
        let b = &step.model_builds;
        assert!(
            b.inner_seconds + b.outer_seconds <= step.seconds,
            "builds {b:?} longer than the test's {} s",
            step.seconds
        );
        // Every test builds at least the model of its first inner solve.
        assert!(b.inner >= 1, "{step:?}");
        // Every model over (x, k, φ) sits where an inner solve ended, in either layout.
        assert!(b.outer <= b.inner + b.ahead, "{step:?}");
    }
}
