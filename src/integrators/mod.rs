//! Time integration of the closed loop.
//!
//! * [`ab4`]: the 4th-order Adams–Bashforth scheme of SPEC §3 with its start-up options — the scheme
//!   the synthesis differentiates.
//! * [`rk4`]: classical Runge–Kutta, used for the AB4 start-up and as an alternative fixed-step method;
//!   also the plant integrator of the `sampled` scheme (a digital controller: its command is
//!   sampled at the grid point and held over the step, as in an FMU co-simulation).
//! * [`mod@reference`]: an adaptive high-accuracy integrator (Dormand–Prince 8(5,3) from
//!   `ode_solvers`) used to validate the fixed-step ones.
//!
//! Fixed-step methods see the exogenous input (the fault φ) only at grid points `tᵢ = i·τ` and hold
//! it over the step, exactly as the discrete-time game of the synthesis does.

pub mod ab4;
pub mod reference;
pub mod rk4;

use nalgebra::SMatrix;
use serde::{Deserialize, Serialize};
use std::fmt;

/// The uniform time grid `tᵢ = i·τ`, `i = 0..=N`, `τ = tf/N`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Grid {
    /// Final time `tf` \[s\].
    pub tf: f64,
    /// Number of steps `N`.
    pub steps: usize,
}

impl Grid {
    /// A grid of `steps` steps over `[0, tf]`.
    pub fn new(tf: f64, steps: usize) -> Self {
        Grid { tf, steps }
    }
    /// Step `τ = tf/N`.
    pub fn tau(&self) -> f64 {
        self.tf / self.steps as f64
    }
    /// Grid time `tᵢ = i·τ` (computed as `i·tf/N`, so `t_N = tf` exactly).
    pub fn time(&self, i: usize) -> f64 {
        i as f64 * self.tf / self.steps as f64
    }
}

/// How AB4 obtains the three past derivatives it needs on its first steps (SPEC §3; paper silent).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "lowercase")]
pub enum Startup {
    /// Steps 0–2 by classical RK4 with φ held over the step, then AB4 on the stored history.
    #[default]
    Rk4,
    /// Steps 0, 1, 2 by AB1, AB2, AB3 (variable order).
    Ramp,
    /// The history is seeded with `f(x0)`: `f₋₁ = f₋₂ = f₋₃ = f₀`.
    Const,
}

impl fmt::Display for Startup {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Startup::Rk4 => "rk4",
            Startup::Ramp => "ramp",
            Startup::Const => "const",
        })
    }
}

/// Integration method of a simulation.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "lowercase")]
pub enum Method {
    /// 4th-order Adams–Bashforth (the synthesis' discretisation).
    #[default]
    Ab4,
    /// Classical 4th-order Runge–Kutta.
    Rk4,
    /// The sampled-data loop: the controller samples the readings at each grid point and holds its
    /// command (and its integrator's rate) over the step; the plant is integrated by RK4 under the
    /// held command. Exactly what the plant and PID FMUs compute when co-simulated at step τ with
    /// the plant's `integrator = 2` (RK4).
    Sampled,
    /// The sampled-data loop with a **one-sample computation delay**: the command held over
    /// `[tᵢ, tᵢ₊₁)` is the one the controller computed from the readings at `tᵢ₋₁` (with its
    /// integrator's value at `tᵢ`), zero over the first step; the integrator's rate is the reading
    /// at `tᵢ`; the plant by RK4. What the plant and PID FMUs compute under a Jacobi master (every
    /// signal one communication step late, e.g. fmpy's SSP master) at step τ with `integrator = 2`.
    #[serde(rename = "sampled-delay")]
    SampledDelay,
    /// Adaptive Dormand–Prince 8(5,3) with tight tolerances, sampled on the grid.
    Reference,
}

impl fmt::Display for Method {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Method::Ab4 => "ab4",
            Method::Rk4 => "rk4",
            Method::Sampled => "sampled",
            Method::SampledDelay => "sampled-delay",
            Method::Reference => "reference",
        })
    }
}

/// A system integrated on a fixed grid: the input is sampled at each grid point and held.
pub trait StepSystem<const R: usize, const C: usize> {
    /// The exogenous input held over a step (the fault vector φ).
    type Input: Copy;
    /// The right-hand side `f(x, input)`.
    fn derivative(&self, x: &SMatrix<f64, R, C>, input: &Self::Input) -> SMatrix<f64, R, C>;

    /// The right-hand side at `x` with the system's sampled part (a digital controller's command)
    /// evaluated at the step's start `sample` and held: what [`FixedStep::Sampled`] integrates.
    /// Must equal [`derivative`](Self::derivative) at `x = sample`. A system without a sampled
    /// part keeps this default, for which `Sampled` is plain RK4.
    fn held_derivative(
        &self,
        x: &SMatrix<f64, R, C>,
        _sample: &SMatrix<f64, R, C>,
        input: &Self::Input,
    ) -> SMatrix<f64, R, C> {
        self.derivative(x, input)
    }

    /// The right-hand side at `x` in a step of the one-sample-delay loop
    /// ([`FixedStep::SampledDelay`]): the sampled part is read at the step's start `sample`, but
    /// the command it holds was computed at the previous grid point (`previous`: the state and
    /// input there; `None` on the first step). A system without a sampled part keeps this
    /// default, [`held_derivative`](Self::held_derivative).
    fn delayed_derivative(
        &self,
        x: &SMatrix<f64, R, C>,
        sample: &SMatrix<f64, R, C>,
        previous: Option<(&SMatrix<f64, R, C>, &Self::Input)>,
        input: &Self::Input,
    ) -> SMatrix<f64, R, C> {
        let _ = previous;
        self.held_derivative(x, sample, input)
    }
}

/// The state stopped being finite: the loop (or the integrator) diverged.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
#[error("the simulation diverged: the state is not finite at t = {time} s (step {step})")]
pub struct Diverged {
    /// Time of the first non-finite state.
    pub time: f64,
    /// Grid index of the first non-finite state.
    pub step: usize,
}

/// Whether every entry of a state is finite.
pub fn is_finite<const R: usize, const C: usize>(x: &SMatrix<f64, R, C>) -> bool {
    x.iter().all(|v| v.is_finite())
}

/// Integrate `sys` on `grid` with a fixed-step method.
///
/// `input_at(i, tᵢ, xᵢ)` is called once per grid point `i = 0..=N` in time order (so it may keep
/// memory, e.g. a frozen sensor); `visit(i, tᵢ, xᵢ, inputᵢ)` sees every grid point including the last.
pub fn integrate_fixed<S, const R: usize, const C: usize>(
    sys: &S,
    x0: SMatrix<f64, R, C>,
    grid: Grid,
    method: FixedStep,
    mut input_at: impl FnMut(usize, f64, &SMatrix<f64, R, C>) -> S::Input,
    mut visit: impl FnMut(usize, f64, &SMatrix<f64, R, C>, &S::Input),
) -> Result<(), Diverged>
where
    S: StepSystem<R, C>,
{
    let tau = grid.tau();
    let mut x = x0;
    let mut ab4 = ab4::Ab4::new(tau);
    // The previous grid point's state and input (the one-sample-delay loop's command).
    let mut previous: Option<(SMatrix<f64, R, C>, S::Input)> = None;
    for i in 0..grid.steps {
        let t = grid.time(i);
        let input = input_at(i, t, &x);
        visit(i, t, &x, &input);
        let start = x;
        x = match method {
            FixedStep::Rk4 => rk4::step(sys, &x, &input, tau, None),
            FixedStep::Sampled => {
                let sample = x;
                let f0 = sys.derivative(&x, &input);
                rk4::step_with(
                    |y| sys.held_derivative(y, &sample, &input),
                    &x,
                    tau,
                    Some(f0),
                )
            }
            FixedStep::SampledDelay => {
                let before = previous.as_ref().map(|(x, input)| (x, input));
                rk4::step_with(
                    |y| sys.delayed_derivative(y, &start, before, &input),
                    &x,
                    tau,
                    None,
                )
            }
            FixedStep::Ab4(startup) => ab4.advance(sys, &x, &input, startup),
        };
        previous = Some((start, input));
        if !is_finite(&x) {
            return Err(Diverged {
                time: grid.time(i + 1),
                step: i + 1,
            });
        }
    }
    let t = grid.time(grid.steps);
    let input = input_at(grid.steps, t, &x);
    visit(grid.steps, t, &x, &input);
    Ok(())
}

/// How a communication step `H` splits into internal steps of nominal length `h` — the plant
/// FMU's co-simulation rule, shared with `faultpid fmu reference` so the two cannot drift apart.
///
/// `H = n·h` (to within [`StepSplit::TOLERANCE`]`·h`): `n` steps of `H/n`, no remainder.
/// Otherwise `⌊H/h⌋` steps of `h` and a `remainder` that ends exactly at the communication point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StepSplit {
    /// Number of internal steps of length `length` (saturating: callers bound it).
    pub steps: u64,
    /// Their length (`H/n` when aligned, else `h`).
    pub length: f64,
    /// The last, shorter step (0 when `H` is a multiple of `h`).
    pub remainder: f64,
}

impl StepSplit {
    /// Relative tolerance (in units of `h`) within which `H` counts as a multiple of `h`.
    pub const TOLERANCE: f64 = 1e-6;

    /// The split of `step` by `h` (both > 0).
    pub fn of(step: f64, h: f64) -> StepSplit {
        let n = (step / h).round();
        if n >= 1.0 && (step - n * h).abs() <= Self::TOLERANCE * h {
            StepSplit {
                steps: n as u64,
                length: step / n,
                remainder: 0.0,
            }
        } else {
            let full = (step / h).floor();
            StepSplit {
                steps: full as u64,
                length: h,
                remainder: step - full * h,
            }
        }
    }

    /// Whether `H` is a multiple of `h` (the internal steps are then equal).
    pub fn is_aligned(&self) -> bool {
        self.remainder == 0.0
    }
}

/// A fixed-step scheme: AB4 with its start-up, RK4, or the sampled-data loop (RK4 on the plant under
/// the held controller command).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FixedStep {
    /// Adams–Bashforth 4 with the given start-up.
    Ab4(Startup),
    /// Classical Runge–Kutta 4.
    Rk4,
    /// RK4 with the system's sampled part held ([`StepSystem::held_derivative`]).
    Sampled,
    /// RK4 with the system's sampled part held one sample late
    /// ([`StepSystem::delayed_derivative`]).
    SampledDelay,
}
