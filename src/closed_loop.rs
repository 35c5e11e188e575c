//! The closed loop robot + faulty sensors + PID as one ODE `x' = f(x, k, φ)` (SPEC §2).
//!
//! State `x = [q̂; q'; υ]` is stored as the `N×3` matrix with those columns (column-major storage is
//! exactly the flat vector of the SPEC). Gravity: the plant feels `g(q)`, the controller compensates
//! `g(q̄)`; their difference enters explicitly (exactly zero for the cylindrical robot), so `f`
//! matches the SPEC's `q'' = M⁻¹(v + Fa·φa − C q')` without adding and subtracting `g`.

use crate::controller::{Gains, pid_effort};
use crate::faults::{FaultChannels, FaultVector};
use crate::robot::Manipulator;
use crate::scalar::Real;
use nalgebra::{SMatrix, SVector};

/// Closed-loop state, columns `[q̂, q', υ]`.
pub type LoopState<D, const N: usize> = SMatrix<D, N, 3>;

/// Everything of the loop that is not a decision variable: robot, fault channels, set-point.
#[derive(Debug, Clone, Copy)]
pub struct ClosedLoop<R, const N: usize> {
    /// The plant.
    pub robot: R,
    /// Fault channel matrices.
    pub channels: FaultChannels<N>,
    /// Set-point `q_d`.
    pub q_ref: SVector<f64, N>,
}

/// Signals of the loop at one instant, derived from `(x, k, φ)`.
#[derive(Debug, Clone, Copy)]
pub struct LoopSignals<D: Real, const N: usize> {
    /// True joint positions `q`.
    pub q: SVector<D, N>,
    /// Measured position error `q̄ − q_d = q̂ + Fp·φp`.
    pub error_measured: SVector<D, N>,
    /// Measured velocity `q̄' = q' + Fv·φv`.
    pub qdot_measured: SVector<D, N>,
    /// PID effort `v = u − g(q̄)` (what the cost weighs).
    pub effort: SVector<D, N>,
    /// Controller output `u = v + g(q̄)`.
    pub command: SVector<D, N>,
    /// Force reaching the joints `u + Fa·φa`.
    pub applied: SVector<D, N>,
}

impl<R: Manipulator<N>, const N: usize> ClosedLoop<R, N> {
    /// Build the loop.
    pub fn new(robot: R, channels: FaultChannels<N>, q_ref: SVector<f64, N>) -> Self {
        ClosedLoop {
            robot,
            channels,
            q_ref,
        }
    }

    /// `x(0) = [q0 − q_d; q0'; 0]`.
    pub fn initial_state(
        &self,
        q0: &SVector<f64, N>,
        qdot0: &SVector<f64, N>,
    ) -> LoopState<f64, N> {
        LoopState::<f64, N>::from_columns(&[q0 - self.q_ref, *qdot0, SVector::zeros()])
    }

    /// The readings `q̄ − q_d`, `q̄'` and the PID effort `v` at state `x` with gains `k` and faults
    /// `φ`: the part of [`signals`](Self::signals) that does not need the robot.
    #[inline(always)]
    fn readings_and_effort<D: Real>(
        &self,
        x: &LoopState<D, N>,
        gains: &Gains<D, N>,
        phi: &FaultVector<D, N>,
    ) -> (SVector<D, N>, SVector<D, N>, SVector<D, N>) {
        let q_hat: SVector<D, N> = x.column(0).into_owned();
        let qdot: SVector<D, N> = x.column(1).into_owned();
        let ups: SVector<D, N> = x.column(2).into_owned();
        let error_measured = self.channels.measured_position(&q_hat, phi);
        let qdot_measured = self.channels.measured_velocity(&qdot, phi);
        let effort = pid_effort(gains, &error_measured, &qdot_measured, &ups);
        (error_measured, qdot_measured, effort)
    }

    /// The two signals a sampled step holds, `(q̄ − q_d, v)` ([`rhs_sampled`](Self::rhs_sampled)'s
    /// inputs), without the gravity compensation [`signals`](Self::signals) also evaluates.
    #[inline(always)]
    pub fn held_signals<D: Real>(
        &self,
        x: &LoopState<D, N>,
        gains: &Gains<D, N>,
        phi: &FaultVector<D, N>,
    ) -> (SVector<D, N>, SVector<D, N>) {
        let (error_measured, _, effort) = self.readings_and_effort(x, gains, phi);
        (error_measured, effort)
    }

    /// The loop's signals at state `x` with gains `k` and faults `φ`.
    #[inline(always)]
    pub fn signals<D: Real>(
        &self,
        x: &LoopState<D, N>,
        gains: &Gains<D, N>,
        phi: &FaultVector<D, N>,
    ) -> LoopSignals<D, N> {
        let q_ref = self.q_ref.map(D::from);
        let q = x.column(0) + q_ref;
        let (error_measured, qdot_measured, effort) = self.readings_and_effort(x, gains, phi);
        let q_measured = error_measured + q_ref;
        let command = effort + self.robot.gravity(&q_measured);
        let applied = command + self.channels.actuator_fault(phi);
        LoopSignals {
            q,
            error_measured,
            qdot_measured,
            effort,
            command,
            applied,
        }
    }

    /// The loop's signals at a grid point of the **one-sample-delay** loop
    /// ([`crate::integrators::FixedStep::SampledDelay`]): the readings at `x` (they set the
    /// integrator's rate over the coming step), and the command that the PID computed from the
    /// readings one sample earlier (`previous`: the state and faults there) with its integrator's
    /// present value `υᵢ`: `u = −KP(q̄ᵢ₋₁ − q_d) − KD q̄'ᵢ₋₁ − KI υᵢ + g(q̄ᵢ₋₁)`, the effort
    /// `v = u − g(q̄ᵢ₋₁)`. This is what a Jacobi co-simulation master delivers to the plant: the
    /// PID's output after its step, computed from the readings it was given before the step.
    /// `previous = None` (the first step): no command has been computed yet, `u = 0` (fmpy's SSP
    /// master starts every connection at 0), and `v = −g(q̄₀)`.
    pub fn delayed_signals<D: Real>(
        &self,
        x: &LoopState<D, N>,
        previous: Option<(&LoopState<D, N>, &FaultVector<D, N>)>,
        gains: &Gains<D, N>,
        phi: &FaultVector<D, N>,
    ) -> LoopSignals<D, N> {
        let now = self.signals(x, gains, phi);
        let readings_before =
            previous.map(|(x_before, phi_before)| self.readings(x_before, phi_before));
        let ups: SVector<D, N> = x.column(2).into_owned();
        let (effort, command) =
            self.delayed_command(readings_before.as_ref(), &ups, gains, &now.error_measured);
        LoopSignals {
            effort,
            command,
            applied: command + self.channels.actuator_fault(phi),
            ..now
        }
    }

    /// The readings `(q̄ − q_d, q̄')` at state `x` under faults `φ`.
    #[inline(always)]
    pub fn readings<D: Real>(
        &self,
        x: &LoopState<D, N>,
        phi: &FaultVector<D, N>,
    ) -> (SVector<D, N>, SVector<D, N>) {
        let q_hat: SVector<D, N> = x.column(0).into_owned();
        let qdot: SVector<D, N> = x.column(1).into_owned();
        (
            self.channels.measured_position(&q_hat, phi),
            self.channels.measured_velocity(&qdot, phi),
        )
    }

    /// The effort `v` and the command `u` of the one-sample-delay loop over a step
    /// ([`delayed_signals`](Self::delayed_signals)): from the previous sample's readings
    /// `(q̄ᵢ₋₁ − q_d, q̄'ᵢ₋₁)` and the integrator's present value `υᵢ`,
    /// `v = −KP(q̄ᵢ₋₁ − q_d) − KD q̄'ᵢ₋₁ − KI υᵢ`, `u = v + g(q̄ᵢ₋₁)`; with no previous sample (the
    /// first step) `u = 0` and `v = −g(q̄ᵢ)` from the present reading `error_now = q̄ᵢ − q_d`.
    /// The simulation and the synthesis' delay game both compute the command here.
    #[inline(always)]
    pub fn delayed_command<D: Real>(
        &self,
        readings_before: Option<&(SVector<D, N>, SVector<D, N>)>,
        ups: &SVector<D, N>,
        gains: &Gains<D, N>,
        error_now: &SVector<D, N>,
    ) -> (SVector<D, N>, SVector<D, N>) {
        let q_ref = self.q_ref.map(D::from);
        match readings_before {
            Some((error, qdot)) => {
                let effort = pid_effort(gains, error, qdot, ups);
                (effort, effort + self.robot.gravity(&(error + q_ref)))
            }
            None => (-self.robot.gravity(&(error_now + q_ref)), SVector::zeros()),
        }
    }

    /// `f` at `x` with a command `u` and an integrator rate `q̄ − q_d` held over the step: the
    /// plant moves by `q'' = M(q)⁻¹(u + Fa·φa − C q' − g(q) − D q')`, as the plant FMU integrates
    /// its held input. The one-sample-delay loop integrates it.
    #[inline(always)]
    pub fn rhs_commanded<D: Real>(
        &self,
        x: &LoopState<D, N>,
        error_measured: &SVector<D, N>,
        command: &SVector<D, N>,
        phi: &FaultVector<D, N>,
    ) -> LoopState<D, N> {
        let q_ref = self.q_ref.map(D::from);
        let q: SVector<D, N> = x.column(0) + q_ref;
        let qdot: SVector<D, N> = x.column(1).into_owned();
        let applied = command + self.channels.actuator_fault(phi);
        let qddot = self.robot.forward_dynamics(&q, &qdot, &applied);
        LoopState::<D, N>::from_columns(&[qdot, qddot, *error_measured])
    }

    /// The closed-loop right-hand side `f(x, k, φ)`.
    #[inline(always)]
    pub fn rhs<D: Real>(
        &self,
        x: &LoopState<D, N>,
        gains: &Gains<D, N>,
        phi: &FaultVector<D, N>,
    ) -> LoopState<D, N> {
        self.rhs_and_effort(x, gains, phi).0
    }

    /// `f(x, k, φ)` together with the PID effort `v` the cost weighs, from one evaluation of the
    /// loop's signals (what the synthesis differentiates at every stage).
    #[inline(always)]
    pub fn rhs_and_effort<D: Real>(
        &self,
        x: &LoopState<D, N>,
        gains: &Gains<D, N>,
        phi: &FaultVector<D, N>,
    ) -> (LoopState<D, N>, SVector<D, N>) {
        let s = self.signals(x, gains, phi);
        (self.rhs_held(x, &s, phi), s.effort)
    }

    /// `f` at `x` with the controller's outputs held at `held` (signals sampled at the step's
    /// start): the plant moves under the held command `u = v + g(q̄)` while its own gravity, inertia
    /// and Coriolis terms follow `x`, and the integrator's rate is the held measured error. At
    /// `x` = the sample point this is [`rhs`](Self::rhs), bit for bit. The sampled-data scheme
    /// ([`crate::integrators::FixedStep::Sampled`]) integrates it: what a digital PID does, and
    /// what the PID FMU does between communication points.
    #[inline(always)]
    pub fn rhs_held<D: Real>(
        &self,
        x: &LoopState<D, N>,
        held: &LoopSignals<D, N>,
        phi: &FaultVector<D, N>,
    ) -> LoopState<D, N> {
        self.rhs_sampled(x, &held.error_measured, &held.effort, phi)
    }

    /// [`rhs_held`](Self::rhs_held) from the two held signals it reads: the measured position
    /// error `q̄ − q_d` and the PID effort `v`. The synthesis differentiates the sampled-data step
    /// through this map (its inputs are `x`, the two held signals and `φ`).
    #[inline(always)]
    pub fn rhs_sampled<D: Real>(
        &self,
        x: &LoopState<D, N>,
        error_measured: &SVector<D, N>,
        effort: &SVector<D, N>,
        phi: &FaultVector<D, N>,
    ) -> LoopState<D, N> {
        let command = effort + self.channels.actuator_fault(phi);
        self.rhs_sampled_command(x, error_measured, &command)
    }

    /// [`rhs_sampled`](Self::rhs_sampled) from the held error and the command the plant applies,
    /// `u = v + Fa·φa`: the faults reach the sampled step's right-hand side only through `u`, so
    /// the synthesis differentiates the step over `(x, q̄ − q_d, u)` and maps `u` back to the
    /// stage's inputs once ([`crate::synthesis::rk4_chain`]).
    #[inline(always)]
    pub fn rhs_sampled_command<D: Real>(
        &self,
        x: &LoopState<D, N>,
        error_measured: &SVector<D, N>,
        command: &SVector<D, N>,
    ) -> LoopState<D, N> {
        let q_ref = self.q_ref.map(D::from);
        let q: SVector<D, N> = x.column(0) + q_ref;
        let qdot: SVector<D, N> = x.column(1).into_owned();
        let q_measured = error_measured + q_ref;
        let qddot = self
            .robot
            .forward_dynamics_compensated(&q, &qdot, &q_measured, command);
        LoopState::<D, N>::from_columns(&[qdot, qddot, *error_measured])
    }
}
