//! 4th-order Adams–Bashforth on the extended state `x̂ = [x; fᵢ₋₁; fᵢ₋₂; fᵢ₋₃]` (SPEC §3).
//!
//! `x(i+1) = x(i) + τ/24·(55 fᵢ − 59 fᵢ₋₁ + 37 fᵢ₋₂ − 9 fᵢ₋₃)`, `fᵢ = f(x(i), k, φ(i))`.
//! The map `x̂ → x̂⁺` is linear except through `fᵢ` ([`ExtendedState::advance`]), which is what the
//! synthesis exploits: only `f`'s derivatives are needed. The start-ups `ramp` and `const` are
//! the same linear maps with other weights ([`adams_weights`]); `rk4` takes three RK4 steps.

use super::{Startup, StepSystem, rk4};
use nalgebra::SMatrix;

/// AB4 weights of `fᵢ, fᵢ₋₁, fᵢ₋₂, fᵢ₋₃`, to be multiplied by `τ/24`.
pub const AB4_WEIGHTS: [f64; 4] = [55.0, -59.0, 37.0, -9.0];

/// Weights `w` of step `i` such that `x(i+1) = x(i) + τ·Σⱼ wⱼ fᵢ₋ⱼ`, for start-ups that are
/// Adams–Bashforth steps; `None` where the step is an RK4 step (`rk4` start-up, steps 0–2).
///
/// `ramp`: AB1, AB2, AB3 on steps 0, 1, 2. `const`: AB4 from step 0 with `f₋₁ = f₋₂ = f₋₃ = f₀`
/// (so `x(1) = x(0) + τ f₀` and step 1 sees `f₋₁ = f₋₂ = f₀`, and so on).
pub fn adams_weights(step: usize, startup: Startup) -> Option<[f64; 4]> {
    let ab4 = AB4_WEIGHTS.map(|w| w / 24.0);
    match (step, startup) {
        (0..=2, Startup::Rk4) => None,
        (0, Startup::Ramp) => Some([1.0, 0.0, 0.0, 0.0]),
        (1, Startup::Ramp) => Some([1.5, -0.5, 0.0, 0.0]),
        (2, Startup::Ramp) => Some([23.0 / 12.0, -16.0 / 12.0, 5.0 / 12.0, 0.0]),
        _ => Some(ab4),
    }
}

/// The AB4 extended state `x̂ = [x; fᵢ₋₁; fᵢ₋₂; fᵢ₋₃]` (the paper's 4n-dimensional state).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ExtendedState<const R: usize, const C: usize> {
    /// The state `x(i)`.
    pub x: SMatrix<f64, R, C>,
    /// `[fᵢ₋₁, fᵢ₋₂, fᵢ₋₃]`.
    pub history: [SMatrix<f64, R, C>; 3],
}

impl<const R: usize, const C: usize> ExtendedState<R, C> {
    /// `x̂(0)` with an empty (zero) history.
    pub fn new(x: SMatrix<f64, R, C>) -> Self {
        ExtendedState {
            x,
            history: [SMatrix::zeros(); 3],
        }
    }

    /// `x̂⁺` from `fᵢ = f(x(i), k, φ(i))` and the step's weights already multiplied by τ
    /// (`tau_weights = τ·w`, see [`adams_weights`]):
    /// `x⁺ = x + τ(w₀fᵢ + w₁fᵢ₋₁ + w₂fᵢ₋₂ + w₃fᵢ₋₃)`, history shifted by one.
    #[inline(always)]
    pub fn advance(&self, f: &SMatrix<f64, R, C>, tau_weights: &[f64; 4]) -> Self {
        ExtendedState {
            x: adams_update(&self.x, f, &self.history, tau_weights),
            history: [*f, self.history[0], self.history[1]],
        }
    }
}

/// `x + Σⱼ (τwⱼ)·fᵢ₋ⱼ`: the history part does not depend on `fᵢ`, so only one multiply-add
/// waits for the right-hand side.
#[inline(always)]
fn adams_update<const R: usize, const C: usize>(
    x: &SMatrix<f64, R, C>,
    f: &SMatrix<f64, R, C>,
    h: &[SMatrix<f64, R, C>; 3],
    tau_weights: &[f64; 4],
) -> SMatrix<f64, R, C> {
    let known = x + h[0] * tau_weights[1] + h[1] * tau_weights[2] + h[2] * tau_weights[3];
    known + f * tau_weights[0]
}

/// The stepping state of AB4 with its start-up: the extended state's history and the step count.
#[derive(Debug, Clone)]
pub struct Ab4<const R: usize, const C: usize> {
    tau: f64,
    /// `τ·AB4_WEIGHTS/24`, the weights of every step after the start-up.
    ab4: [f64; 4],
    step: usize,
    history: [SMatrix<f64, R, C>; 3],
}

impl<const R: usize, const C: usize> Ab4<R, C> {
    /// A fresh integrator with step `tau` at step 0 (empty history).
    pub fn new(tau: f64) -> Self {
        Ab4 {
            tau,
            ab4: AB4_WEIGHTS.map(|w| w / 24.0 * tau),
            step: 0,
            history: [SMatrix::zeros(); 3],
        }
    }

    /// The history `[fᵢ₋₁, fᵢ₋₂, fᵢ₋₃]` (entries not yet filled are zero).
    pub fn history(&self) -> &[SMatrix<f64, R, C>; 3] {
        &self.history
    }

    /// Number of steps taken.
    pub fn steps_taken(&self) -> usize {
        self.step
    }

    /// Advance one step from `x` (the state at the current step) with the input held.
    #[inline(always)]
    pub fn advance<S: StepSystem<R, C>>(
        &mut self,
        sys: &S,
        x: &SMatrix<f64, R, C>,
        input: &S::Input,
        startup: Startup,
    ) -> SMatrix<f64, R, C> {
        let f = sys.derivative(x, input);
        let next = if self.step >= 3 {
            adams_update(x, &f, &self.history, &self.ab4)
        } else {
            if self.step == 0 && startup == Startup::Const {
                self.history = [f; 3];
            }
            match adams_weights(self.step, startup) {
                None => rk4::step(sys, x, input, self.tau, Some(f)),
                Some(w) => adams_update(x, &f, &self.history, &w.map(|w| w * self.tau)),
            }
        };
        self.history = [f, self.history[0], self.history[1]];
        self.step += 1;
        next
    }
}
