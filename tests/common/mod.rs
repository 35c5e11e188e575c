//! Helpers shared by the integration tests.
#![allow(dead_code)]

use faultpid::closed_loop::LoopState;
use faultpid::config::Config;
use faultpid::faults::FaultProcess;
use faultpid::integrators::{Method, Startup};
use faultpid::simulation::Trajectory;

/// The default case with the given method, start-up and number of steps.
pub fn config(method: Method, startup: Startup, steps: usize) -> Config {
    let mut c = Config::default();
    c.integrator.method = method;
    c.integrator.startup = startup;
    c.horizon.steps = steps;
    c
}

/// Simulate a config without faults.
pub fn simulate(config: &Config) -> Trajectory<3> {
    config
        .case::<3>()
        .simulate(&mut FaultProcess::none(), |_| {})
        .expect("simulation succeeds")
}

/// Max abs difference over all states of two trajectories sampled on a common coarse grid
/// (every `stride_a`-th point of `a` against every `stride_b`-th point of `b`).
pub fn max_state_difference(
    a: &[LoopState<f64, 3>],
    stride_a: usize,
    b: &[LoopState<f64, 3>],
    stride_b: usize,
) -> f64 {
    let points = (a.len() - 1) / stride_a;
    assert_eq!(
        points,
        (b.len() - 1) / stride_b,
        "grids must cover the same times"
    );
    (0..=points)
        .map(|i| (a[i * stride_a] - b[i * stride_b]).amax())
        .fold(0.0, f64::max)
}

/// A random stage operating point of the 3-joint loop: state and previous readings in (−1, 1),
/// gains in (5, 100), faults in (−0.5, 0.5) — where the derivative tests evaluate the stage maps
/// (z is drawn last, so the other draws are those of a point without it).
pub fn random_stage_point(
    rng: &mut rand_chacha::ChaCha8Rng,
) -> faultpid::synthesis::stage::Point<3> {
    use rand::Rng;
    faultpid::synthesis::stage::Point {
        x: nalgebra::SMatrix::<f64, 3, 3>::from_fn(|_, _| rng.random_range(-1.0..1.0)),
        k: faultpid::controller::Gains::from_columns(&nalgebra::SMatrix::<f64, 3, 3>::from_fn(
            |_, _| rng.random_range(5.0..100.0),
        )),
        phi: nalgebra::SMatrix::<f64, 3, 3>::from_fn(|_, _| rng.random_range(-0.5..0.5)),
        z: nalgebra::SMatrix::<f64, 3, 2>::from_fn(|_, _| rng.random_range(-1.0..1.0)),
    }
}
