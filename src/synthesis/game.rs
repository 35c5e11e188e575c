//! The discrete game of SPEC §4–5: the stage map as the synthesis sees it, the rollout and
//! `J_μ(k, φ)`.
//!
//! The rollout runs the core integrator ([`integrate_fixed`]) on the loop with the gains fixed and
//! the fault sequence `φ(i)` held over each step, and sums the cost with the core
//! [`CostAccumulator`]: the objective the solver optimises is the `J` that `faultpid simulate`
//! reports for the same `φ` and the same `[integrator]` settings (checked by a test to rounding).
//!
//! Four discretisations (`[integrator] method`):
//! * `ab4` — SPEC §3, the paper's method: AB4 on the extended state with the configured start-up.
//! * `rk4` — every step a classical RK4 step with φ held (zero-order hold on the fault only; the
//!   controller acts continuously inside the step).
//! * `sampled` — the sampled-data loop: the PID samples the readings at tᵢ and holds its command
//!   (and its integrator's rate) over the step, the plant moves by RK4 under it. This is exactly
//!   what the plant and PID FMUs compute when co-simulated at step τ (plant `integrator = 2`), so
//!   its `J_μ(k, φ)` is the co-simulation's to rounding, and its worst case is one a digital
//!   controller sampling at 1/τ really meets.
//! * `sampled-delay` — the sampled-data loop with a one-sample computation delay: the command over
//!   [tᵢ, tᵢ₊₁) is computed from the readings of tᵢ₋₁ (zero over the first step), the integrator's
//!   rate is the reading of tᵢ. What a Jacobi co-simulation master runs. Its stage state carries
//!   the previous readings (`ζ = [x; q̄ᵢ₋₁ − q_d; q̄'ᵢ₋₁; k]`, [`super::stage::Layout`]).
//!
//! `rk4` and `sampled` are departures offered because AB4 over-weights a fault that alternates
//! from step to step: its weights sum to 160/24 ≈ 6.7 for a sign-alternating sequence instead of
//! 1, so the AB4 game's worst case can be a grid-scale oscillation the continuous loop barely
//! feels (docs/method.md, "What the AB4 worst case exploits"). And an AB4 game cannot be
//! reproduced by a co-simulation: its start-up re-evaluates the controller inside the first steps.

use crate::closed_loop::{ClosedLoop, LoopState};
use crate::controller::Gains;
use crate::faults::FaultVector;
use crate::integrators::ab4::adams_weights;
use crate::integrators::{Diverged, FixedStep, Grid, Method, Startup, integrate_fixed};
use crate::objective::{CostAccumulator, CostBreakdown, Weights};
use crate::robot::Manipulator;
use crate::simulation::{Case, GainedLoop};

/// The game discretisation of an integration method: `Some` for the fixed-step methods `ab4`
/// (with its start-up), `rk4`, `sampled` and `sampled-delay`; `None` for `reference` (adaptive,
/// not a discrete game).
pub fn game_scheme(method: Method, startup: Startup) -> Option<FixedStep> {
    match method {
        Method::Ab4 => Some(FixedStep::Ab4(startup)),
        Method::Rk4 => Some(FixedStep::Rk4),
        Method::Sampled => Some(FixedStep::Sampled),
        Method::SampledDelay => Some(FixedStep::SampledDelay),
        Method::Reference => None,
    }
}

/// A fault sequence `φ(0) … φ(N−1)`, one fault vector per stage (held over the step).
pub type FaultPath<const N: usize> = Vec<FaultVector<f64, N>>;

/// How stage `i` maps the extended state `x̂ = [x; h₀; h₁; h₂]` (`hⱼ = fᵢ₋₁₋ⱼ`) to `x̂⁺`.
///
/// Always `x⁺ = x + Σⱼ cⱼ hⱼ + G(x, k, φ)`; the history is shifted (`h⁺ = [f, h₀, h₁]`) or, on the
/// `const` start-up's first step, filled (`h⁺ = [f, f, f]`). Only `G` and `f` are nonlinear.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum StageKind {
    /// An Adams–Bashforth step: `G = g·f`, history weights `c` (all already multiplied by τ).
    Adams {
        /// Weight of `fᵢ` (τ·w₀).
        g: f64,
        /// Weights of `fᵢ₋₁, fᵢ₋₂, fᵢ₋₃` (τ·w₁..₃).
        c: [f64; 3],
        /// `h⁺ = [f, f, f]` instead of the shift (the `const` start-up's step 0).
        fill: bool,
    },
    /// A classical RK4 step with φ held (`rk4` start-up steps 0–2, and every step of the `rk4`,
    /// `sampled` and `sampled-delay` discretisations): `G = Φ_RK4(x) − x`, `c = 0`.
    Rk4 {
        /// What else the step holds.
        hold: Hold,
    },
}

/// What an RK4 stage holds over the step besides φ.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Hold {
    /// Nothing: the controller acts continuously inside the step (`rk4`).
    Continuous,
    /// The controller's outputs at the step's start (`sampled`: RK4 of
    /// [`ClosedLoop::rhs_held`](crate::closed_loop::ClosedLoop::rhs_held)).
    Sampled,
    /// The command computed from the previous sample's readings (`sampled-delay`: RK4 of
    /// [`ClosedLoop::rhs_commanded`](crate::closed_loop::ClosedLoop::rhs_commanded) under
    /// [`ClosedLoop::delayed_command`](crate::closed_loop::ClosedLoop::delayed_command)); the
    /// stage state carries those readings.
    Delayed {
        /// The first step: no previous sample, `u = 0`.
        first: bool,
    },
}

impl StageKind {
    /// The kind of step `i` of a fixed-step scheme with step τ (the same weights as the
    /// simulation's integrator).
    pub fn of(step: usize, scheme: FixedStep, tau: f64) -> StageKind {
        let startup = match scheme {
            FixedStep::Rk4 => return StageKind::rk4(Hold::Continuous),
            FixedStep::Sampled => return StageKind::rk4(Hold::Sampled),
            FixedStep::SampledDelay => {
                return StageKind::rk4(Hold::Delayed { first: step == 0 });
            }
            FixedStep::Ab4(startup) => startup,
        };
        match adams_weights(step, startup) {
            None => StageKind::rk4(Hold::Continuous),
            Some(w) if step == 0 && startup == Startup::Const => {
                // History seeded with f₀: x₁ = x₀ + τ(w₀+w₁+w₂+w₃)f₀, h₁ = [f₀, f₀, f₀].
                StageKind::Adams {
                    g: tau * w.iter().sum::<f64>(),
                    c: [0.0; 3],
                    fill: true,
                }
            }
            Some(w) => StageKind::Adams {
                g: tau * w[0],
                c: [tau * w[1], tau * w[2], tau * w[3]],
                fill: false,
            },
        }
    }

    /// An RK4 step holding `hold`.
    pub fn rk4(hold: Hold) -> StageKind {
        StageKind::Rk4 { hold }
    }

    /// History weights `c` (zero for RK4 steps).
    pub fn history_weights(&self) -> [f64; 3] {
        match self {
            StageKind::Adams { c, .. } => *c,
            StageKind::Rk4 { .. } => [0.0; 3],
        }
    }

    /// Whether the history is filled with `f` rather than shifted.
    pub fn fills(&self) -> bool {
        matches!(self, StageKind::Adams { fill: true, .. })
    }
}

/// The finite-horizon game `max_φ J_μ(k, φ)` / `min_k` of SPEC §4–6 for one loop.
#[derive(Debug, Clone)]
pub struct Game<R, const N: usize> {
    /// Robot, fault channels and set-point.
    pub closed_loop: ClosedLoop<R, N>,
    /// `x(0)`.
    pub x0: LoopState<f64, N>,
    /// The grid.
    pub grid: Grid,
    /// The discretisation: AB4 with its start-up (SPEC §3), or RK4 with φ held.
    pub scheme: FixedStep,
    /// Weights Q, R, Qf and μ.
    pub weights: Weights<N>,
    /// Flat indices (into `[φp; φv; φa]`, length 3N) of the fault entries that are decision
    /// variables: φp and φv always, φa when the actuator channel is active.
    pub active_faults: Vec<usize>,
}

/// States along a rollout and the objective.
#[derive(Debug, Clone)]
pub struct Rollout<const N: usize> {
    /// `x(0) … x(N)`.
    pub states: Vec<LoopState<f64, N>>,
    /// `J_μ` and its terms.
    pub cost: CostBreakdown,
}

impl<R: Manipulator<N> + Clone, const N: usize> Game<R, N> {
    /// The game of a simulation case at fault penalty `mu`; `actuator` makes φa a decision
    /// variable (meaningful only when `Fa ≠ 0`). The case's method picks the discretisation
    /// (`rk4` → RK4 with φ held; `ab4` → AB4 with the case's start-up). `reference` is no grid
    /// discretisation: the synthesis commands reject it first ([`game_scheme`]); here it means AB4.
    pub fn from_case(case: &Case<R, N>, mu: f64, actuator: bool) -> Self {
        let mut weights = case.weights;
        weights.mu = mu;
        let groups = if actuator { 3 } else { 2 };
        Game {
            closed_loop: case.closed_loop.clone(),
            x0: case.initial_state(),
            grid: case.grid,
            scheme: game_scheme(case.method, case.startup).unwrap_or(FixedStep::Ab4(case.startup)),
            weights,
            active_faults: (0..groups * N).collect(),
        }
    }

    /// The same game at another μ.
    pub fn with_mu(&self, mu: f64) -> Self {
        let mut g = self.clone();
        g.weights.mu = mu;
        g
    }

    /// μ.
    pub fn mu(&self) -> f64 {
        self.weights.mu
    }

    /// Number of stages N.
    pub fn steps(&self) -> usize {
        self.grid.steps
    }

    /// Step τ.
    pub fn tau(&self) -> f64 {
        self.grid.tau()
    }

    /// Fault decision variables per stage.
    pub fn faults_per_stage(&self) -> usize {
        self.active_faults.len()
    }

    /// The kind of stage `i`.
    pub fn kind(&self, i: usize) -> StageKind {
        StageKind::of(i, self.scheme, self.tau())
    }

    /// Whether any stage is an Adams step (then the augmented state carries the history).
    pub fn has_adams_steps(&self) -> bool {
        matches!(self.scheme, FixedStep::Ab4(_))
    }

    /// Whether the stage state carries the previous sample's readings (the one-sample-delay game).
    pub fn has_previous_readings(&self) -> bool {
        self.scheme == FixedStep::SampledDelay
    }

    /// The zero fault path.
    pub fn zero_faults(&self) -> FaultPath<N> {
        vec![FaultVector::zeros(); self.steps()]
    }

    /// Roll the loop out under gains `k` and faults `φ` (length N) and evaluate `J_μ`.
    pub fn rollout(
        &self,
        k: &Gains<f64, N>,
        phi: &[FaultVector<f64, N>],
    ) -> Result<Rollout<N>, Diverged> {
        assert_eq!(phi.len(), self.steps(), "one fault vector per stage");
        let system = GainedLoop {
            closed_loop: &self.closed_loop,
            gains: *k,
        };
        let mut states = Vec::with_capacity(self.steps() + 1);
        let mut acc = CostAccumulator::new(self.weights, self.tau());
        let last = self.steps();
        let delayed = self.has_previous_readings();
        let mut previous: Option<(LoopState<f64, N>, FaultVector<f64, N>)> = None;
        integrate_fixed(
            &system,
            self.x0,
            self.grid,
            self.scheme,
            |i, _, _| {
                if i < last {
                    phi[i]
                } else {
                    FaultVector::zeros()
                }
            },
            |i, _, x, p| {
                if i < last {
                    let s = if delayed {
                        let before = previous.as_ref().map(|(x, p)| (x, p));
                        self.closed_loop.delayed_signals(x, before, k, p)
                    } else {
                        self.closed_loop.signals(x, k, p)
                    };
                    acc.add_stage(&x.column(0).into_owned(), &s.effort, p);
                    previous = Some((*x, *p));
                }
                states.push(*x);
            },
        )?;
        let cost = acc.finish(&states[last]);
        Ok(Rollout { states, cost })
    }

    /// The flat vector of the active fault entries of a path (stage-major), for tests and Lanczos.
    pub fn flatten(&self, phi: &[FaultVector<f64, N>]) -> Vec<f64> {
        phi.iter()
            .flat_map(|p| self.active_faults.iter().map(move |&j| p.as_slice()[j]))
            .collect()
    }

    /// Inverse of [`Game::flatten`].
    pub fn unflatten(&self, flat: &[f64]) -> FaultPath<N> {
        let m = self.faults_per_stage();
        assert_eq!(flat.len(), m * self.steps());
        flat.chunks(m)
            .map(|c| {
                let mut p = FaultVector::<f64, N>::zeros();
                for (slot, &j) in self.active_faults.iter().enumerate() {
                    p.as_mut_slice()[j] = c[slot];
                }
                p
            })
            .collect()
    }
}
