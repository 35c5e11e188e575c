//! Why no FMU co-simulation reproduces the AB4 game (SPEC §3), and hence why the FMUs are tuned
//! with the `sampled` game, which a co-simulation reproduces to rounding.
//!
//! The plant + PID co-simulation (`scripts/fmu_cosim.py`, H = h = τ) is, at loop level, the
//! monolithic AB4 loop with two differences: (1) on the three RK4 start-up steps the plant holds
//! u (and the PID its readings) over the step, where the monolithic RK4 re-evaluates the controller
//! at every stage; (2) the PID integrates υ exactly under held readings (υ += τ·r), where the
//! monolithic loop integrates υ by AB4 like the rest of the state. After the start-up an AB4 step
//! only evaluates f at the grid point, where the held u *is* the controller's output, so the plant
//! part is the same. This test models the scheme at loop level with each difference switched on or
//! off: with both off it must be the monolithic loop (the synthesis' J) to rounding; with both on
//! it must be what the FMU co-simulation with the plant's AB4 integrator gives; the start-up
//! accounts for nearly all of the gap.
//!
//! The co-simulation figure is an external oracle, measured through fmpy:
//! `scripts/fmu_cosim.py --plant faultpid_plant.fmu --pid faultpid_pid.fmu --step 1e-3 --stop 2
//! --out cosim.csv` with the FMUs of `faultpid fmu build` (plant `integrator = 1`, AB4 with RK4
//! start-up, the default; H = τ = 1 ms), scored by `faultpid fmu score --config <the default
//! config> --csv cosim.csv`: J(K0, 0) = 137.97088098568892 for the paper case (docs/fmus.md,
//! "The FMUs and the game": 137.970881).

use faultpid::closed_loop::LoopState;
use faultpid::config::{BuiltInCase, Config};
use faultpid::faults::FaultProcess;
use faultpid::integrators::Method;
use faultpid::integrators::ab4::AB4_WEIGHTS;
use faultpid::integrators::rk4;
use faultpid::objective::CostAccumulator;
use faultpid::robot::Manipulator;

/// J of the loop-level co-simulation model; `held_startup`: RK4 start-up with u and the readings
/// held; `exact_ups`: υ += τ·r after the start-up.
fn cosim_model_j(config: &Config, held_startup: bool, exact_ups: bool) -> f64 {
    let case = config.case::<3>();
    let cl = case.closed_loop.clone();
    let (g, tau, n) = (case.gains, case.grid.tau(), case.grid.steps);
    let phi = faultpid::faults::FaultVector::<f64, 3>::zeros();
    let mut x = case.initial_state();
    let mut history: Vec<LoopState<f64, 3>> = Vec::new();
    let mut acc = CostAccumulator::new(case.weights, tau);
    let w = AB4_WEIGHTS.map(|w| w / 24.0 * tau);
    for i in 0..n {
        let s = cl.signals(&x, &g, &phi);
        acc.add_stage(&x.column(0).into_owned(), &s.effort, &phi);
        let (v, r) = (s.effort, s.error_measured);
        // The loop with the controller's effort and the integrator's rate held.
        let held = |y: &LoopState<f64, 3>| -> LoopState<f64, 3> {
            let q = y.column(0) + cl.q_ref;
            let qdot = y.column(1).into_owned();
            let force = v + cl.channels.actuator_fault(&phi) - cl.robot.coriolis_force(&q, &qdot);
            LoopState::from_columns(&[qdot, cl.robot.solve_inertia(&q, &force), r])
        };
        let f = held(&x);
        assert_eq!(
            f,
            cl.rhs(&x, &g, &phi),
            "at a grid point the held loop is the loop"
        );
        x = if i < 3 {
            if held_startup {
                rk4::step_with(held, &x, tau, Some(f))
            } else {
                rk4::step_with(|y| cl.rhs(y, &g, &phi), &x, tau, None)
            }
        } else {
            let mut next = x + f * w[0] + history[0] * w[1] + history[1] * w[2] + history[2] * w[3];
            if exact_ups {
                for j in 0..3 {
                    next[(j, 2)] = x[(j, 2)] + tau * r[j];
                }
            }
            next
        };
        history.insert(0, f);
        history.truncate(3);
    }
    acc.finish(&x).total
}

/// J(K0, 0) of the paper case through the fmpy co-simulation of the plant (AB4) and PID FMUs,
/// H = τ (see the module doc for how it was measured).
const PAPER_FMPY_COSIM_J: f64 = 137.970_880_985_688_92;

/// The loop-level model of the co-simulation: with neither difference it is the monolithic AB4
/// loop to 1e-12 relative (same arithmetic, rounding only); with both it reproduces the fmpy
/// co-simulation's J for the paper case to 1e-12 relative (FMUs and model are the same
/// algorithm, possibly in a different operation order: rounding level, measured 2e-16, while dropping either difference moves
/// J by ≥ 5e-4 absolute, 4e-6 relative); the held-u start-up is ≥ 99 % of the gap and υ's rule
/// ≤ 1 % (both cases).
#[test]
fn the_gap_is_the_start_up_and_the_integral_rule() {
    for (name, mut config) in [
        ("paper", Config::built_in(BuiltInCase::Paper)),
        ("engineering", Config::built_in(BuiltInCase::Engineering)),
    ] {
        // The AB4 game (SPEC §3); the engineering case's own game is `sampled`, which the
        // co-simulation reproduces (tests/python/test_worst_case_cosim.py).
        config.integrator.method = Method::Ab4;
        let mono = config
            .case::<3>()
            .simulate(&mut FaultProcess::none(), |_| {})
            .map(|t| config.case::<3>().cost(&t).total)
            .unwrap();
        let both_off = cosim_model_j(&config, false, false);
        let startup_only = cosim_model_j(&config, true, false);
        let ups_only = cosim_model_j(&config, false, true);
        let cosim = cosim_model_j(&config, true, true);
        println!(
            "{name}, K0: monolithic AB4 J = {mono:.9}; model with neither difference {both_off:.9}; \
             held-u start-up only {startup_only:.9}; exact υ only {ups_only:.9}; both (= the FMU co-simulation) \
             {cosim:.9}; start-up share of the gap {:.4}",
            (startup_only - mono) / (cosim - mono)
        );
        assert!((both_off - mono).abs() <= 1e-12 * mono, "{name}");
        if name == "paper" {
            let diff = cosim - PAPER_FMPY_COSIM_J;
            println!(
                "paper: model with both differences {cosim:.14} vs fmpy co-simulation {PAPER_FMPY_COSIM_J:.14}: \
                 difference {diff:+.3e} ({:.2e} relative; bound 1e-12 relative)",
                diff.abs() / PAPER_FMPY_COSIM_J
            );
            assert!(
                diff.abs() <= 1e-12 * PAPER_FMPY_COSIM_J,
                "the model is not the fmpy co-simulation: {cosim} vs {PAPER_FMPY_COSIM_J}"
            );
        }
        // The start-up is nearly all of it for K0 (whose first millisecond moves joint 1 at
        // ~280 rad/s²); υ's rule is a small rest.
        assert!(
            (startup_only - mono).abs() >= 0.99 * (cosim - mono).abs(),
            "{name}"
        );
        assert!(
            (ups_only - mono).abs() <= 0.01 * (cosim - mono).abs(),
            "{name}"
        );
    }
}
