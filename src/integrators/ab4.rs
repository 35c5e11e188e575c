//! 4th-order Adams–Bashforth on the extended state `x̂ = [x; fᵢ₋₁; fᵢ₋₂; fᵢ₋₃]` (SPEC §3).
//!
//! `x(i+1) = x(i) + τ/24·(55 fᵢ − 59 fᵢ₋₁ + 37 fᵢ₋₂ − 9 fᵢ₋₃)`, `fᵢ = f(x(i), k, φ(i))`.
//! The map `x̂ → x̂⁺` is linear except through `fᵢ`, which is what the synthesis exploits.

use super::{Startup, StepSystem, rk4};
use nalgebra::SMatrix;

/// AB4 weights of `fᵢ, fᵢ₋₁, fᵢ₋₂, fᵢ₋₃` (to be multiplied by `τ/24`).
pub const AB4_WEIGHTS: [f64; 4] = [55.0, -59.0, 37.0, -9.0];
/// AB3 weights of `fᵢ, fᵢ₋₁, fᵢ₋₂` (times `τ/12`), the `ramp` start-up's third step.
pub const AB3_WEIGHTS: [f64; 3] = [23.0, -16.0, 5.0];
/// AB2 weights of `fᵢ, fᵢ₋₁` (times `τ/2`), the `ramp` start-up's second step.
pub const AB2_WEIGHTS: [f64; 2] = [3.0, -1.0];

/// The AB4 update from the current derivative and the three stored ones.
#[inline(always)]
pub fn ab4_update<const R: usize, const C: usize>(
    x: &SMatrix<f64, R, C>,
    f: &SMatrix<f64, R, C>,
    history: &[SMatrix<f64, R, C>; 3],
    tau: f64,
) -> SMatrix<f64, R, C> {
    let [w0, w1, w2, w3] = AB4_WEIGHTS;
    let h = tau / 24.0;
    // The history part does not depend on fᵢ, so only one multiply-add waits for f.
    let known = x + (history[0] * w1 + history[1] * w2 + history[2] * w3) * h;
    known + f * (w0 * h)
}

/// The stepping state of AB4: the derivative history `[fᵢ₋₁, fᵢ₋₂, fᵢ₋₃]` and the step count.
#[derive(Debug, Clone)]
pub struct Ab4<const R: usize, const C: usize> {
    tau: f64,
    step: usize,
    history: [SMatrix<f64, R, C>; 3],
}

impl<const R: usize, const C: usize> Ab4<R, C> {
    /// A fresh integrator with step `tau` at step 0 (empty history).
    pub fn new(tau: f64) -> Self {
        Ab4 {
            tau,
            step: 0,
            history: [SMatrix::zeros(); 3],
        }
    }

    /// The extended-state history `[fᵢ₋₁, fᵢ₋₂, fᵢ₋₃]` (entries not yet filled are zero).
    pub fn history(&self) -> &[SMatrix<f64, R, C>; 3] {
        &self.history
    }

    /// Number of steps taken.
    pub fn steps_taken(&self) -> usize {
        self.step
    }

    /// Advance one step from `x` (the state at the current step) with the input held.
    pub fn advance<S: StepSystem<R, C>>(
        &mut self,
        sys: &S,
        x: &SMatrix<f64, R, C>,
        input: &S::Input,
        startup: Startup,
    ) -> SMatrix<f64, R, C> {
        let f = sys.derivative(x, input);
        let tau = self.tau;
        let h = &self.history;
        let next = match (self.step, startup) {
            (0..=2, Startup::Rk4) => rk4::step(sys, x, input, tau, Some(f)),
            (0, Startup::Ramp) => x + f * tau,
            (1, Startup::Ramp) => {
                let [w0, w1] = AB2_WEIGHTS;
                x + (f * w0 + h[0] * w1) * (tau / 2.0)
            }
            (2, Startup::Ramp) => {
                let [w0, w1, w2] = AB3_WEIGHTS;
                x + (f * w0 + h[0] * w1 + h[1] * w2) * (tau / 12.0)
            }
            (0, Startup::Const) => {
                self.history = [f; 3];
                ab4_update(x, &f, &self.history, tau)
            }
            _ => ab4_update(x, &f, h, tau),
        };
        self.history = [f, self.history[0], self.history[1]];
        self.step += 1;
        next
    }
}
