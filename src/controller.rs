//! The fault-aware decentralised PID with gravity compensation (SPEC §2).
//!
//! The controller sees only the sensor readings `q̄`, `q̄'`:
//! `u = −KP(q̄ − q_d) − KD q̄' − KI υ + g(q̄)`, `υ' = q̄ − q_d`, `υ(0) = 0`.
//! Gravity is compensated with the *measured* position `g(q̄)`, which is what a real controller
//! (and the PID FMU) can compute; the paper writes `g(q)`. For the cylindrical robot `g` is constant,
//! so both agree exactly; a robot whose `g` depends on `q` would expose the difference.

use crate::robot::Manipulator;
use crate::scalar::Real;
use nalgebra::{SMatrix, SVector};

/// Diagonal PID gains `KP`, `KD`, `KI`; flattened as `k = [diag KP; diag KD; diag KI]` (SPEC §2).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Gains<D: Real, const N: usize> {
    /// Proportional gains (diagonal of KP).
    pub kp: SVector<D, N>,
    /// Derivative gains (diagonal of KD).
    pub kd: SVector<D, N>,
    /// Integral gains (diagonal of KI).
    pub ki: SVector<D, N>,
}

impl<D: Real, const N: usize> Gains<D, N> {
    /// Gains from the three diagonals.
    pub fn new(kp: SVector<D, N>, kd: SVector<D, N>, ki: SVector<D, N>) -> Self {
        Gains { kp, kd, ki }
    }

    /// Gains as the columns `[kp, kd, ki]`, whose column-major storage is the flat vector `k`.
    pub fn as_columns(&self) -> SMatrix<D, N, 3> {
        SMatrix::<D, N, 3>::from_columns(&[self.kp, self.kd, self.ki])
    }

    /// Inverse of [`Gains::as_columns`].
    pub fn from_columns(k: &SMatrix<D, N, 3>) -> Self {
        Gains {
            kp: k.column(0).into_owned(),
            kd: k.column(1).into_owned(),
            ki: k.column(2).into_owned(),
        }
    }

    /// The flat gain vector `k = [KP; KD; KI]` of length `3N`.
    pub fn to_flat(&self) -> Vec<D> {
        self.as_columns().as_slice().to_vec()
    }

    /// Gains from a flat vector of length `3N`.
    pub fn from_flat(k: &[D]) -> Self {
        assert_eq!(k.len(), 3 * N, "a gain vector has 3N entries");
        Self::from_columns(&SMatrix::<D, N, 3>::from_column_slice(k))
    }
}

impl<const N: usize> Gains<f64, N> {
    /// Lift plain gains into the scalar type `D` (constant, zero derivative).
    pub fn lift<D: Real>(&self) -> Gains<D, N> {
        Gains {
            kp: self.kp.map(D::from),
            kd: self.kd.map(D::from),
            ki: self.ki.map(D::from),
        }
    }
}

/// The PID part of the control `v = −KP(q̄ − q_d) − KD q̄' − KI υ` (the `u − g` of the cost, eq. 46).
#[inline(always)]
pub fn pid_effort<D: Real, const N: usize>(
    gains: &Gains<D, N>,
    position_error_measured: &SVector<D, N>,
    velocity_measured: &SVector<D, N>,
    integral: &SVector<D, N>,
) -> SVector<D, N> {
    -(gains.kp.component_mul(position_error_measured)
        + gains.kd.component_mul(velocity_measured)
        + gains.ki.component_mul(integral))
}

/// The complete controller: gains, set-point and the robot whose gravity it compensates.
#[derive(Debug, Clone, Copy)]
pub struct FaultAwarePid<'r, R, const N: usize> {
    /// The robot model used for gravity compensation.
    pub robot: &'r R,
    /// Gains.
    pub gains: Gains<f64, N>,
    /// Set-point `q_d`.
    pub q_ref: SVector<f64, N>,
}

impl<R: Manipulator<N>, const N: usize> FaultAwarePid<'_, R, N> {
    /// Control output `u = v + g(q̄)` from the readings and the integrator state `υ`.
    pub fn torque<D: Real>(
        &self,
        gains: &Gains<D, N>,
        q_meas: &SVector<D, N>,
        qdot_meas: &SVector<D, N>,
        ups: &SVector<D, N>,
    ) -> SVector<D, N> {
        let error = q_meas - self.q_ref.map(D::from);
        pid_effort(gains, &error, qdot_meas, ups) + self.robot.gravity(q_meas)
    }

    /// Integrator derivative `υ' = q̄ − q_d`.
    pub fn integrator_rate<D: Real>(&self, q_meas: &SVector<D, N>) -> SVector<D, N> {
        q_meas - self.q_ref.map(D::from)
    }
}
