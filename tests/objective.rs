//! The objective J_μ: the SPEC's check values, the accounting of its terms, and the AB4 stability
//! guard.

mod common;

use common::{config, simulate};
use faultpid::config::Config;
use faultpid::faults::{FaultProcess, FaultSpec};
use faultpid::integrators::{Method, Startup};
use faultpid::metrics::stability_guard;

fn nominal_cost(startup: Startup) -> f64 {
    let c = config(Method::Ab4, startup, 2000);
    c.case::<3>().cost(&simulate(&c)).total
}

/// The SPEC's independent check values of J(K0, 0) are given to three decimals, i.e. known to
/// ±0.0005: |J − check| ≤ 5e-4 absolute (a relative 5e-4 would allow ±0.072, 144 times more).
fn assert_matches_check_value(j: f64, check: f64, startup: &str) {
    let diff = j - check;
    println!(
        "J(K0, 0), {startup} start-up = {j:.6}; check value {check:.3}: J − check = {diff:+.6} (bound ±5e-4, margin {:.6})",
        5e-4 - diff.abs()
    );
    assert!(diff.abs() <= 5e-4, "J = {j}, check value {check}");
}

/// J(K0, 0) of the paper case (AB4, τ = 1 ms, `rk4` start-up) against the SPEC's check value
/// 143.975 (three decimals: absolute 5e-4).
#[test]
fn j_of_k0_without_faults_matches_the_independent_check_value_rk4_startup() {
    assert_matches_check_value(nominal_cost(Startup::Rk4), 143.975, "rk4");
}

/// The same with the `const` start-up against 143.470 (three decimals: absolute 5e-4).
#[test]
fn j_of_k0_without_faults_matches_the_independent_check_value_const_startup() {
    assert_matches_check_value(nominal_cost(Startup::Const), 143.470, "const");
}

#[test]
fn cost_terms_add_up_and_the_fault_energy_is_tau_sum_phi_squared() {
    let mut c = Config::default();
    c.objective.mu = 3.0;
    let (bias, onset) = (0.05, 0.5);
    c.faults = vec![FaultSpec::Bias {
        channel: "v2".into(),
        value: bias,
        onset,
    }];
    let case = c.case::<3>();
    let trajectory = case
        .simulate(&mut c.fault_process::<3>().unwrap(), |_| {})
        .unwrap();
    let cost = case.cost(&trajectory);
    // Stages i = 0..N−1 with tᵢ ≥ onset carry φ = bias: 1500 of 2000.
    let tau = case.grid.tau();
    let active = (0..case.grid.steps)
        .filter(|&i| case.grid.time(i) >= onset)
        .count();
    assert_eq!(active, 1500);
    let expected_energy = active as f64 * tau * bias * bias;
    assert!((cost.fault_energy - expected_energy).abs() <= 1e-12);
    let sum = cost.state + cost.control - 3.0 * cost.fault_energy + cost.terminal;
    assert!((cost.total - sum).abs() <= 1e-12 * cost.total.abs());
}

#[test]
fn terminal_weight_adds_the_final_error_quadratic() {
    let mut c = Config::default();
    let base = c.case::<3>().cost(&simulate(&c));
    c.objective.qf = vec![
        vec![2.0, 0.0, 0.0],
        vec![0.0, 1.0, 0.0],
        vec![0.0, 0.0, 1.0],
    ];
    let trajectory = simulate(&c);
    let with = c.case::<3>().cost(&trajectory);
    let e = trajectory.states.last().unwrap().column(0).into_owned();
    let expected = 2.0 * e[0] * e[0] + e[1] * e[1] + e[2] * e[2];
    assert!((with.terminal - expected).abs() <= 1e-15);
    assert!((with.total - base.total - expected).abs() <= 1e-12);
}

#[test]
fn weights_scale_their_terms() {
    let mut c = Config::default();
    let base = c.case::<3>().cost(&simulate(&c));
    c.objective.q = vec![
        vec![10.0, 0.0, 0.0],
        vec![0.0, 10.0, 0.0],
        vec![0.0, 0.0, 10.0],
    ];
    c.objective.r = vec![
        vec![0.5, 0.0, 0.0],
        vec![0.0, 0.5, 0.0],
        vec![0.0, 0.0, 0.5],
    ];
    let scaled = c.case::<3>().cost(&simulate(&c));
    assert!((scaled.state - 10.0 * base.state).abs() <= 1e-12 * base.state);
    assert!((scaled.control - 0.5 * base.control).abs() <= 1e-12 * base.control);
}

#[test]
fn stability_guard_fires_for_k0_at_2ms_and_not_at_1ms() {
    for (steps, should_fire) in [(1000usize, true), (2000, false)] {
        let c = config(Method::Ab4, Startup::Rk4, steps);
        let case = c.case::<3>();
        let trajectory = case
            .simulate(&mut FaultProcess::none(), |_| {})
            .expect("the run completes (perhaps inaccurately)");
        let guard = stability_guard(&case, &trajectory, c.integrator.stability_limit);
        println!(
            "τ = {}: max τ·KD/M = {:?}",
            case.grid.tau(),
            guard.max_ratio
        );
        assert_eq!(guard.fired, should_fire, "τ = {}", case.grid.tau());
        if should_fire {
            // Joint 1 at q3 = 0: 0.002·110/0.6633 = 0.3317 ≥ 0.3, at the very start.
            let p = faultpid::robot::CylindricalRobot::default().p();
            assert!((guard.max_ratio[0] - 0.002 * 110.0 / p).abs() < 1e-12);
            assert_eq!(guard.first_violation_time, Some(0.0));
        }
    }
}
