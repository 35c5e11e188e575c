//! The integrators: AB4's order and accuracy against the adaptive reference, the start-up options,
//! RK4, and the reference itself on a problem with a known solution.

mod common;

use common::{config, max_state_difference, simulate};
use faultpid::integrators::reference::{ContinuousSystem, Tolerances, integrate_on};
use faultpid::integrators::{FixedStep, Grid, Method, Startup, StepSystem, integrate_fixed};
use nalgebra::SMatrix;

/// The reference trajectory of the default case on N = 4000 steps (every other point is τ = 1 ms).
fn reference() -> Vec<SMatrix<f64, 3, 3>> {
    let mut c = config(Method::Reference, Startup::Rk4, 4000);
    c.integrator.rtol = 1e-13;
    c.integrator.atol = 1e-13;
    simulate(&c).states
}

#[test]
fn ab4_is_fourth_order_against_the_reference() {
    let reference = reference();
    let errors: Vec<f64> = [2000usize, 4000, 8000]
        .iter()
        .map(|&n| {
            let ab4 = simulate(&config(Method::Ab4, Startup::Rk4, n)).states;
            max_state_difference(&ab4, n / 1000, &reference, 4)
        })
        .collect();
    for w in errors.windows(2) {
        let ratio = w[0] / w[1];
        println!("AB4 error {:.3e} -> {:.3e}: ratio {ratio:.2}", w[0], w[1]);
        assert!(
            (12.0..=20.0).contains(&ratio),
            "halving τ must cut the AB4 error by ≈16, got {ratio}"
        );
    }
}

#[test]
fn rk4_is_fourth_order_against_the_reference() {
    let reference = reference();
    let errors: Vec<f64> = [2000usize, 4000]
        .iter()
        .map(|&n| {
            let rk4 = simulate(&config(Method::Rk4, Startup::Rk4, n)).states;
            max_state_difference(&rk4, n / 1000, &reference, 4)
        })
        .collect();
    let ratio = errors[0] / errors[1];
    println!(
        "RK4 error {:.3e} -> {:.3e}: ratio {ratio:.2}",
        errors[0], errors[1]
    );
    assert!((12.0..=20.0).contains(&ratio), "RK4 ratio {ratio}");
}

#[test]
fn ab4_matches_the_reference_on_the_default_case_at_1ms() {
    let reference = reference();
    let ab4 = simulate(&config(Method::Ab4, Startup::Rk4, 2000)).states;
    let error = max_state_difference(&ab4, 1, &reference, 2);
    println!("max |x_AB4 − x_ref| at τ = 1 ms: {error:.3e}");
    assert!(error <= 5e-4, "AB4 vs reference: {error}");
}

#[test]
fn the_reference_agrees_with_itself_at_tighter_tolerance() {
    let loose = simulate(&config(Method::Reference, Startup::Rk4, 2000)).states;
    let tight = reference();
    let error = max_state_difference(&loose, 1, &tight, 2);
    println!("reference 1e-12 vs 1e-13: {error:.3e}");
    assert!(error <= 1e-10, "reference self-consistency {error}");
}

/// `x' = λx` per entry: a system with a known solution and known discrete maps.
struct Linear(f64);

impl StepSystem<1, 1> for Linear {
    type Input = ();
    fn derivative(&self, x: &SMatrix<f64, 1, 1>, _: &()) -> SMatrix<f64, 1, 1> {
        x * self.0
    }
}

impl ContinuousSystem<1, 1> for Linear {
    fn derivative(&self, _t: f64, x: &SMatrix<f64, 1, 1>) -> SMatrix<f64, 1, 1> {
        x * self.0
    }
}

fn fixed_states(lambda: f64, grid: Grid, scheme: FixedStep) -> Vec<f64> {
    let mut out = Vec::new();
    integrate_fixed(
        &Linear(lambda),
        SMatrix::<f64, 1, 1>::new(1.0),
        grid,
        scheme,
        |_, _, _| (),
        |_, _, x, _| out.push(x[0]),
    )
    .unwrap();
    out
}

fn ab4_from(x: &[f64], lambda: f64, tau: f64, i: usize) -> f64 {
    let f = |k: usize| lambda * x[k];
    x[i] + tau / 24.0 * (55.0 * f(i) - 59.0 * f(i - 1) + 37.0 * f(i - 2) - 9.0 * f(i - 3))
}

#[test]
fn startup_options_do_what_they_promise() {
    let (lambda, tau) = (-3.0, 0.01);
    let grid = Grid::new(0.1, 10);
    let z = lambda * tau;
    let rk4_factor = 1.0 + z + z * z / 2.0 + z * z * z / 6.0 + z * z * z * z / 24.0;
    let close = |a: f64, b: f64| (a - b).abs() <= 1e-15;

    let x = fixed_states(lambda, grid, FixedStep::Ab4(Startup::Rk4));
    for (i, xi) in x.iter().enumerate().take(4).skip(1) {
        assert!(
            close(*xi, rk4_factor.powi(i as i32)),
            "rk4 start-up step {i}"
        );
    }
    for i in 3..10 {
        assert!(
            close(x[i + 1], ab4_from(&x, lambda, tau, i)),
            "AB4 step {i}"
        );
    }

    let x = fixed_states(lambda, grid, FixedStep::Ab4(Startup::Ramp));
    assert!(close(x[1], 1.0 + z), "AB1");
    assert!(
        close(
            x[2],
            x[1] + tau / 2.0 * (3.0 * lambda * x[1] - lambda * x[0])
        ),
        "AB2"
    );
    assert!(
        close(
            x[3],
            x[2] + tau / 12.0 * (23.0 * lambda * x[2] - 16.0 * lambda * x[1] + 5.0 * lambda * x[0])
        ),
        "AB3"
    );
    assert!(close(x[4], ab4_from(&x, lambda, tau, 3)));

    let x = fixed_states(lambda, grid, FixedStep::Ab4(Startup::Const));
    // History f₋₁ = f₋₂ = f₋₃ = f₀: the first step is τ·f₀·(55 − 59 + 37 − 9)/24 = τ·f₀.
    assert!(close(x[1], 1.0 + z));
    let f0 = lambda;
    let x2 = x[1] + tau / 24.0 * (55.0 * lambda * x[1] - 59.0 * f0 + 37.0 * f0 - 9.0 * f0);
    assert!(close(x[2], x2));
    assert!(close(x[4], ab4_from(&x, lambda, tau, 3)));
}

#[test]
fn reference_integrator_hits_the_exact_solution() {
    let lambda = -7.0;
    let times: Vec<f64> = (0..=20).map(|i| i as f64 * 0.05).collect();
    let states = integrate_on(
        &Linear(lambda),
        SMatrix::<f64, 1, 1>::new(1.0),
        &times,
        Tolerances::default(),
    )
    .unwrap();
    for (t, x) in times.iter().zip(&states) {
        let exact = (lambda * t).exp();
        assert!(
            (x[0] - exact).abs() <= 1e-11,
            "t = {t}: {} vs {exact}",
            x[0]
        );
    }
}

#[test]
fn rk4_step_is_the_classical_scheme() {
    let (lambda, tau) = (2.0, 0.1);
    let x = fixed_states(lambda, Grid::new(0.3, 3), FixedStep::Rk4);
    let z = lambda * tau;
    let factor = 1.0 + z + z * z / 2.0 + z * z * z / 6.0 + z * z * z * z / 24.0;
    for (i, xi) in x.iter().enumerate() {
        assert!((xi - factor.powi(i as i32)).abs() <= 1e-14);
    }
}

#[test]
fn divergence_is_reported_not_returned_as_numbers() {
    let mut out = 0;
    let result = integrate_fixed(
        &Linear(1e6),
        SMatrix::<f64, 1, 1>::new(1.0),
        Grid::new(1.0, 100),
        FixedStep::Ab4(Startup::Rk4),
        |_, _, _| (),
        |_, _, _, _| out += 1,
    );
    let err = result.expect_err("x' = 1e6·x with τ = 0.01 overflows");
    assert!(err.step > 0 && err.step <= 100);
    assert!(err.to_string().contains("diverged"));
}

/// `x' = cos(ωt)·x`: non-autonomous, exact solution `exp(sin(ωt)/ω)`; counts its evaluations.
struct TimeVarying(f64, std::cell::Cell<usize>);

impl ContinuousSystem<1, 1> for TimeVarying {
    fn derivative(&self, t: f64, x: &SMatrix<f64, 1, 1>) -> SMatrix<f64, 1, 1> {
        self.1.set(self.1.get() + 1);
        x * (self.0 * t).cos()
    }
}

#[test]
fn reference_integrator_handles_time_dependent_right_hand_sides() {
    let omega = 5.0;
    let times: Vec<f64> = (0..=40).map(|i| i as f64 * 0.05).collect();
    let system = TimeVarying(omega, Default::default());
    let states = integrate_on(
        &system,
        SMatrix::<f64, 1, 1>::new(1.0),
        &times,
        Tolerances::default(),
    )
    .unwrap();
    for (t, x) in times.iter().zip(&states) {
        let exact = ((omega * t).sin() / omega).exp();
        assert!(
            (x[0] - exact).abs() <= 1e-11,
            "t = {t}: {} vs {exact}",
            x[0]
        );
    }
    // Wrong stage times (the upstream tableau bug the adapter avoids) show up as tiny steps:
    // the correct method needs a few 8th-order steps per 50 ms leg.
    let evaluations = system.1.get();
    println!("{evaluations} evaluations for 40 legs");
    assert!(
        evaluations < 40 * 100,
        "{evaluations} evaluations: the stage times are wrong"
    );
}

#[test]
fn the_extended_state_map_reproduces_the_integrator() {
    use faultpid::faults::FaultVector;
    use faultpid::integrators::ab4::{ExtendedState, adams_weights};
    use faultpid::simulation::GainedLoop;
    for startup in [Startup::Ramp, Startup::Const] {
        let c = config(Method::Ab4, startup, 2000);
        let case = c.case::<3>();
        let expected = simulate(&c).states;
        let system = GainedLoop {
            closed_loop: &case.closed_loop,
            gains: case.gains,
        };
        let phi = FaultVector::<f64, 3>::zeros();
        let tau = case.grid.tau();
        let mut xhat = ExtendedState::new(case.initial_state());
        let f0 = system.derivative(&xhat.x, &phi);
        if startup == Startup::Const {
            xhat.history = [f0; 3];
        }
        for (i, x) in expected.iter().enumerate() {
            assert_eq!(xhat.x, *x, "{startup}, step {i}");
            let f = system.derivative(&xhat.x, &phi);
            let w = adams_weights(i, startup).expect("ramp and const are Adams steps");
            xhat = xhat.advance(&f, &w.map(|w| w * tau));
        }
    }
    assert_eq!(adams_weights(2, Startup::Rk4), None);
    assert_eq!(
        adams_weights(3, Startup::Rk4),
        Some([55.0 / 24.0, -59.0 / 24.0, 37.0 / 24.0, -9.0 / 24.0])
    );
}

#[test]
fn a_communication_step_splits_by_the_plant_fmus_rule() {
    use faultpid::integrators::StepSplit;
    let h = 1e-3;
    // A multiple of h (also within the tolerance): n equal steps of H/n, no remainder.
    let s = StepSplit::of(2e-3, h);
    assert_eq!((s.steps, s.length, s.remainder), (2, 1e-3, 0.0));
    assert!(s.is_aligned());
    let s = StepSplit::of(3e-3 * (1.0 + 1e-9), h);
    assert_eq!(s.steps, 3);
    assert!(s.is_aligned());
    assert_eq!(s.length * 3.0, 3e-3 * (1.0 + 1e-9));
    // Not a multiple: ⌊H/h⌋ steps of h, then the remainder to the communication point.
    let s = StepSplit::of(2.5e-3, h);
    assert_eq!((s.steps, s.length), (2, h));
    assert!((s.remainder - 0.5e-3).abs() < 1e-18 && !s.is_aligned());
    let s = StepSplit::of(3e-4, h);
    assert_eq!((s.steps, s.remainder), (0, 3e-4));
    assert!(!s.is_aligned());
}
