//! Running one closed-loop case: integrator + faults + loop → a trajectory on the grid.

use crate::closed_loop::{ClosedLoop, LoopSignals, LoopState};
use crate::controller::Gains;
use crate::faults::{FaultProcess, FaultVector};
use crate::integrators::reference::{self, ContinuousSystem, ReferenceError, Tolerances};
use crate::integrators::{Diverged, FixedStep, Grid, Method, Startup, StepSystem, integrate_fixed};
use crate::objective::{CostAccumulator, CostBreakdown, Weights};
use crate::robot::Manipulator;
use nalgebra::SVector;

/// Everything needed to simulate the closed loop once (faults aside).
#[derive(Debug, Clone, Copy)]
pub struct Case<R, const N: usize> {
    /// Robot, fault channels and set-point.
    pub closed_loop: ClosedLoop<R, N>,
    /// PID gains.
    pub gains: Gains<f64, N>,
    /// Initial joint positions `q0`.
    pub q0: SVector<f64, N>,
    /// Initial joint velocities `q0'`.
    pub qdot0: SVector<f64, N>,
    /// Time grid.
    pub grid: Grid,
    /// Integration method.
    pub method: Method,
    /// AB4 start-up (ignored by the other methods).
    pub startup: Startup,
    /// Tolerances of the reference method.
    pub tolerances: Tolerances,
    /// Objective weights.
    pub weights: Weights<N>,
}

/// States and faults at every grid point `i = 0..=N`.
#[derive(Debug, Clone)]
pub struct Trajectory<const N: usize> {
    /// `tᵢ`.
    pub times: Vec<f64>,
    /// `x(tᵢ)`.
    pub states: Vec<LoopState<f64, N>>,
    /// `φ(tᵢ)`.
    pub faults: Vec<FaultVector<f64, N>>,
}

impl<const N: usize> Trajectory<N> {
    fn with_capacity(n: usize) -> Self {
        Trajectory {
            times: Vec::with_capacity(n),
            states: Vec::with_capacity(n),
            faults: Vec::with_capacity(n),
        }
    }

    fn push(&mut self, t: f64, x: LoopState<f64, N>, phi: FaultVector<f64, N>) {
        self.times.push(t);
        self.states.push(x);
        self.faults.push(phi);
    }

    /// Number of grid points (`N + 1`).
    pub fn len(&self) -> usize {
        self.times.len()
    }

    /// Whether the trajectory is empty.
    pub fn is_empty(&self) -> bool {
        self.times.is_empty()
    }
}

/// The simulation could not be completed.
#[derive(Debug, thiserror::Error)]
pub enum SimulationError {
    /// A fixed-step method diverged.
    #[error(transparent)]
    Diverged(#[from] Diverged),
    /// The reference integrator failed.
    #[error(transparent)]
    Reference(#[from] ReferenceError),
}

/// The loop with its gains fixed, as a fixed-step system whose input is φ.
pub struct GainedLoop<'a, R, const N: usize> {
    /// The loop.
    pub closed_loop: &'a ClosedLoop<R, N>,
    /// The gains.
    pub gains: Gains<f64, N>,
}

impl<R: Manipulator<N>, const N: usize> StepSystem<N, 3> for GainedLoop<'_, R, N> {
    type Input = FaultVector<f64, N>;
    #[inline(always)]
    fn derivative(&self, x: &LoopState<f64, N>, phi: &FaultVector<f64, N>) -> LoopState<f64, N> {
        self.closed_loop.rhs(x, &self.gains, phi)
    }
    #[inline(always)]
    fn held_derivative(
        &self,
        x: &LoopState<f64, N>,
        sample: &LoopState<f64, N>,
        phi: &FaultVector<f64, N>,
    ) -> LoopState<f64, N> {
        let held = self.closed_loop.signals(sample, &self.gains, phi);
        self.closed_loop.rhs_held(x, &held, phi)
    }
    #[inline(always)]
    fn delayed_derivative(
        &self,
        x: &LoopState<f64, N>,
        sample: &LoopState<f64, N>,
        previous: Option<(&LoopState<f64, N>, &FaultVector<f64, N>)>,
        phi: &FaultVector<f64, N>,
    ) -> LoopState<f64, N> {
        let held = self
            .closed_loop
            .delayed_signals(sample, previous, &self.gains, phi);
        self.closed_loop
            .rhs_commanded(x, &held.error_measured, &held.command, phi)
    }
}

/// The loop driven by a fault process in continuous time (for the reference integrator).
struct FaultedLoop<'a, R, const N: usize> {
    closed_loop: &'a ClosedLoop<R, N>,
    gains: Gains<f64, N>,
    faults: &'a FaultProcess<N>,
}

impl<R: Manipulator<N>, const N: usize> ContinuousSystem<N, 3> for FaultedLoop<'_, R, N> {
    fn derivative(&self, t: f64, x: &LoopState<f64, N>) -> LoopState<f64, N> {
        let (q, qdot) = true_state(&self.closed_loop.q_ref, x);
        let phi = self.faults.value(t, &q, &qdot);
        self.closed_loop.rhs(x, &self.gains, &phi)
    }
}

/// True positions and velocities of a loop state.
pub fn true_state<const N: usize>(
    q_ref: &SVector<f64, N>,
    x: &LoopState<f64, N>,
) -> (SVector<f64, N>, SVector<f64, N>) {
    (x.column(0) + q_ref, x.column(1).into_owned())
}

impl<R: Manipulator<N>, const N: usize> Case<R, N> {
    /// `x(0)`.
    pub fn initial_state(&self) -> LoopState<f64, N> {
        self.closed_loop.initial_state(&self.q0, &self.qdot0)
    }

    /// Simulate under `faults`; `progress(i)` is called with the grid index as the run advances.
    pub fn simulate(
        &self,
        faults: &mut FaultProcess<N>,
        mut progress: impl FnMut(usize),
    ) -> Result<Trajectory<N>, SimulationError> {
        let q_ref = self.closed_loop.q_ref;
        let mut trajectory = Trajectory::with_capacity(self.grid.steps + 1);
        let fixed = match self.method {
            Method::Ab4 => FixedStep::Ab4(self.startup),
            Method::Rk4 => FixedStep::Rk4,
            Method::Sampled => FixedStep::Sampled,
            Method::SampledDelay => FixedStep::SampledDelay,
            Method::Reference => return self.simulate_reference(faults, progress),
        };
        let system = GainedLoop {
            closed_loop: &self.closed_loop,
            gains: self.gains,
        };
        integrate_fixed(
            &system,
            self.initial_state(),
            self.grid,
            fixed,
            |_, t, x| {
                let (q, qdot) = true_state(&q_ref, x);
                faults.sample(t, &q, &qdot)
            },
            |i, t, x, phi| {
                trajectory.push(t, *x, *phi);
                progress(i);
            },
        )?;
        Ok(trajectory)
    }

    /// The reference integration: exact stops at every grid time and every fault breakpoint.
    fn simulate_reference(
        &self,
        faults: &mut FaultProcess<N>,
        mut progress: impl FnMut(usize),
    ) -> Result<Trajectory<N>, SimulationError> {
        let q_ref = self.closed_loop.q_ref;
        let mut trajectory = Trajectory::with_capacity(self.grid.steps + 1);
        let breakpoints = faults.breakpoints();
        let mut x = self.initial_state();
        let mut t = 0.0;
        let mut next_break = breakpoints.iter().copied().peekable();
        for i in 0..=self.grid.steps {
            let t_grid = self.grid.time(i);
            // Stop at every breakpoint before this grid time, so frozen readings are captured there.
            while let Some(b) = next_break.next_if(|&b| b <= t_grid) {
                if b > t {
                    x = self.reference_leg(faults, t, b, &x)?;
                    t = b;
                }
                let (q, qdot) = true_state(&q_ref, &x);
                faults.sample(t, &q, &qdot);
            }
            x = self.reference_leg(faults, t, t_grid, &x)?;
            t = t_grid;
            let (q, qdot) = true_state(&q_ref, &x);
            let phi = faults.sample(t, &q, &qdot);
            trajectory.push(t, x, phi);
            progress(i);
        }
        Ok(trajectory)
    }

    fn reference_leg(
        &self,
        faults: &FaultProcess<N>,
        from: f64,
        to: f64,
        x: &LoopState<f64, N>,
    ) -> Result<LoopState<f64, N>, ReferenceError> {
        let system = FaultedLoop {
            closed_loop: &self.closed_loop,
            gains: self.gains,
            faults,
        };
        reference::integrate_between(&system, from, to, x, self.tolerances)
    }

    /// The loop's signals at grid point `i` of a trajectory (for the one-sample-delay loop, the
    /// command it applies over step `i`: [`ClosedLoop::delayed_signals`]).
    pub fn signals_at(&self, trajectory: &Trajectory<N>, i: usize) -> LoopSignals<f64, N> {
        let (x, phi) = (&trajectory.states[i], &trajectory.faults[i]);
        if self.method == Method::SampledDelay {
            let previous = i
                .checked_sub(1)
                .map(|b| (&trajectory.states[b], &trajectory.faults[b]));
            self.closed_loop
                .delayed_signals(x, previous, &self.gains, phi)
        } else {
            self.closed_loop.signals(x, &self.gains, phi)
        }
    }

    /// `J_μ` of a trajectory (stages `0..N`, terminal at `N`).
    pub fn cost(&self, trajectory: &Trajectory<N>) -> CostBreakdown {
        let mut acc = CostAccumulator::new(self.weights, self.grid.tau());
        let last = trajectory.len() - 1;
        for i in 0..last {
            let s = self.signals_at(trajectory, i);
            let q_hat = trajectory.states[i].column(0).into_owned();
            acc.add_stage(&q_hat, &s.effort, &trajectory.faults[i]);
        }
        acc.finish(&trajectory.states[last])
    }
}
