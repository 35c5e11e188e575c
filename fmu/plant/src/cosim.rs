//! Co-simulation of the plant: inputs held over each communication step, integrated at the
//! internal step `h` by the integrator that the Integer parameter `integrator` selects
//! ([`Integrator`]):
//!
//! * `1` (default) — the core's AB4 with RK4 start-up, a multistep method whose memory persists
//!   across communication steps;
//! * `2` — classical RK4 per internal step (the core's [`rk4::step`], the same arithmetic as the
//!   core's RK4 and as the AB4 start-up): one-step, no memory, so a co-simulation with it is
//!   exactly the sampled-data loop a master forms (inputs sampled at the communication point and
//!   held).
//!
//! **Step rule.** A communication step `H`:
//!
//! * that is a multiple of `h` (`H = n·h` to within `1e-6·h`) takes `n` steps of `H/n`. With AB4,
//!   steps 0–2 after a (re)start are classical RK4 and every later step is AB4 on the stored
//!   history — exactly the core's `integrators::ab4` with the `rk4` start-up, and bit for bit the
//!   Rust AB4 when `H/n == h`; with RK4, each is one RK4 step, bit for bit the core's RK4;
//! * that is not takes `⌊H/h⌋` such steps and then one RK4 step for the remainder, which ends
//!   exactly at the communication point. With AB4 the history is then unequally spaced, so the
//!   integrator restarts (three RK4 steps) from there; every communication step size works, and
//!   the method stays 4th order; the price of an off-grid point is three RK4 steps. With RK4
//!   nothing restarts.
//!
//! **Solver memory** (part of the FMU state, [`memory_len`]`(n)` slots): the AB4 step count since
//! the last (re)start and the derivative history `f₋₁, f₋₂, f₋₃` (each `2n` numbers), evaluated with the inputs of their
//! own step (as in the core's fixed-step simulation, where φ is sampled per grid point and held).
//! With RK4 it is unused and stays zero (it is still saved and restored with the state).

use crate::PlantCore;
use faultpid::faults::FaultVector;
use faultpid::integrators::{Startup, StepSplit, StepSystem, ab4::adams_weights, rk4};
use faultpid::robot::Manipulator;
use nalgebra::{SMatrix, SVector};

/// Slots of the solver memory for `n` joints: the step count since the last restart, then
/// `f₋₁, f₋₂, f₋₃` (`2n` each).
pub const fn memory_len(n: usize) -> usize {
    1 + 3 * 2 * n
}

/// The co-simulation integrator: the value of the Integer parameter `integrator`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[repr(i32)]
pub enum Integrator {
    /// `1`: AB4 with RK4 start-up (the core's `integrators::ab4`, `Startup::Rk4`).
    #[default]
    Ab4 = 1,
    /// `2`: classical RK4 per internal step with the inputs held (the core's `rk4::step`).
    Rk4 = 2,
}

impl Integrator {
    /// Smallest value of the parameter.
    pub const MIN: Integrator = Integrator::Ab4;
    /// Largest value of the parameter.
    pub const MAX: Integrator = Integrator::Rk4;
    /// The parameter's description (model description, documentation).
    pub const DESCRIPTION: &'static str = "Co-simulation integrator: 1 = AB4 with RK4 start-up (default), 2 = classical RK4 with the inputs held over each step (one-step: exactly the sampled-data loop a co-simulation master forms)";

    /// The integrator of a parameter value (read from the `f64` value array); the error names
    /// the parameter.
    pub fn from_value(v: f64) -> Result<Self, String> {
        match v {
            1.0 => Ok(Integrator::Ab4),
            2.0 => Ok(Integrator::Rk4),
            _ => Err(format!(
                "invalid parameter: `integrator` must be 1 (AB4 with RK4 start-up) or 2 (RK4 with held inputs), got {v}"
            )),
        }
    }
}

/// The plant state `[q, q']` as an n×2 matrix.
pub type PlantState<const N: usize> = SMatrix<f64, N, 2>;

/// The inputs held over a step.
#[derive(Debug, Clone, Copy)]
pub struct HeldInput<const N: usize> {
    /// Commanded force `u`.
    pub u: SVector<f64, N>,
    /// Faults `[φp, φv, φa]`.
    pub phi: FaultVector<f64, N>,
}

impl<R: Manipulator<N>, const N: usize> StepSystem<N, 2> for PlantCore<R, N> {
    type Input = HeldInput<N>;
    #[inline]
    fn derivative(&self, x: &PlantState<N>, input: &HeldInput<N>) -> PlantState<N> {
        let q = x.column(0).into_owned();
        let qdot = x.column(1).into_owned();
        let qddot = self.acceleration(&q, &qdot, &input.u, &input.phi);
        PlantState::<N>::from_columns(&[qdot, qddot])
    }
}

fn history<const N: usize>(memory: &[f64], k: usize) -> PlantState<N> {
    PlantState::<N>::from_column_slice(&memory[1 + 2 * N * k..1 + 2 * N * (k + 1)])
}

/// One AB4 step of length `tau` (RK4 for the first three after a restart, then AB4).
fn ab4_step<R: Manipulator<N>, const N: usize>(
    plant: &PlantCore<R, N>,
    memory: &mut [f64],
    x: PlantState<N>,
    input: &HeldInput<N>,
    tau: f64,
) -> PlantState<N> {
    let count = memory[0] as usize;
    let f = plant.derivative(&x, input);
    let next = match adams_weights(count, Startup::Rk4) {
        None => rk4::step(plant, &x, input, tau, Some(f)),
        Some(w) => {
            let tw = w.map(|w| w * tau);
            let h = [
                history::<N>(memory, 0),
                history::<N>(memory, 1),
                history::<N>(memory, 2),
            ];
            let known = x + h[0] * tw[1] + h[1] * tw[2] + h[2] * tw[3];
            known + f * tw[0]
        }
    };
    let slot = 2 * N;
    memory.copy_within(1..1 + 2 * slot, 1 + slot);
    memory[1..1 + slot].copy_from_slice(f.as_slice());
    memory[0] = (count + 1).min(3) as f64;
    next
}

/// One internal step of length `tau` with the plant's integrator.
fn one_step<R: Manipulator<N>, const N: usize>(
    plant: &PlantCore<R, N>,
    memory: &mut [f64],
    x: PlantState<N>,
    input: &HeldInput<N>,
    tau: f64,
) -> PlantState<N> {
    match plant.integrator {
        Integrator::Ab4 => ab4_step(plant, memory, x, input, tau),
        Integrator::Rk4 => rk4::step(plant, &x, input, tau, None),
    }
}

/// Advance `x` over a communication step `step` with the inputs held, per the step rule above
/// ([`StepSplit`], shared with the core).
pub fn advance<R: Manipulator<N>, const N: usize>(
    plant: &PlantCore<R, N>,
    memory: &mut [f64],
    mut x: PlantState<N>,
    input: &HeldInput<N>,
    step: f64,
) -> Result<PlantState<N>, String> {
    let h = plant.h;
    let split = StepSplit::of(step, h);
    if split.steps > 1_000_000_000 {
        return Err(format!(
            "communication step {step} s is more than 1e9 internal steps of h = {h} s"
        ));
    }
    for _ in 0..split.steps {
        x = one_step(plant, memory, x, input, split.length);
    }
    if !split.is_aligned() {
        x = rk4::step(plant, &x, input, split.remainder, None);
        if plant.integrator == Integrator::Ab4 {
            memory.fill(0.0);
        }
    }
    Ok(x)
}
