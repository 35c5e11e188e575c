//! Rigid-body manipulator models: `M(q) q'' + C(q, q') q' + g(q) = u`.
//!
//! A robot is anything implementing [`Manipulator`]; the closed loop, the integrators, the objective
//! and the FMUs only see this trait. Two implementations: the paper's closed-form
//! [`CylindricalRobot`], and [`ChainRobot`], any serial arm read from a URDF file at run time
//! ([`chain`]).

mod any;
pub mod chain;
mod cylindrical;
pub mod derivatives;

pub use any::{MAX_DOF, Robot, RobotDescription};
pub use chain::{BodyInfo, ChainModel, ChainRobot, ChainSelection, JointInfo, RobotError};
pub use cylindrical::{CylindricalParams, CylindricalRobot, Table3Constants};
pub use derivatives::{DynamicsArg, DynamicsCurvature, DynamicsDerivatives, DynamicsJacobians};

use crate::scalar::Real;
use nalgebra::{SMatrix, SVector};

/// What a joint moves: decides the physical units of its coordinate and its generalised force.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum JointKind {
    /// Angle in rad, torque in N·m.
    Revolute,
    /// Displacement in m, force in N.
    Prismatic,
}

impl JointKind {
    /// Unit of the joint coordinate.
    pub fn position_unit(self) -> &'static str {
        match self {
            JointKind::Revolute => "rad",
            JointKind::Prismatic => "m",
        }
    }
    /// Unit of the joint velocity.
    pub fn velocity_unit(self) -> &'static str {
        match self {
            JointKind::Revolute => "rad/s",
            JointKind::Prismatic => "m/s",
        }
    }
    /// Unit of the generalised force acting on the joint.
    pub fn effort_unit(self) -> &'static str {
        match self {
            JointKind::Revolute => "N.m",
            JointKind::Prismatic => "N",
        }
    }
}

/// An `N`-joint rigid manipulator in Euler–Lagrange form.
///
/// Every quantity is generic over the scalar [`Real`] so derivatives come from dual numbers.
/// Implementations must satisfy Property 1 (`Ṁ − 2C` skew-symmetric) for the `C` they return.
/// A robot is plain parameter data, shared by the threads that evaluate the synthesis' stages
/// (`Send + Sync`).
pub trait Manipulator<const N: usize>: Send + Sync {
    /// Kind of every joint, in joint order.
    fn joint_kinds(&self) -> [JointKind; N];

    /// Inertia matrix `M(q)` (symmetric positive definite).
    fn inertia<D: Real>(&self, q: &SVector<D, N>) -> SMatrix<D, N, N>;

    /// Coriolis/centrifugal matrix `C(q, q')` in the Christoffel form (so that `Ṁ − 2C` is skew).
    fn coriolis_matrix<D: Real>(&self, q: &SVector<D, N>, qdot: &SVector<D, N>)
    -> SMatrix<D, N, N>;

    /// Gravity vector `g(q)`.
    fn gravity<D: Real>(&self, q: &SVector<D, N>) -> SVector<D, N>;

    /// Coriolis/centrifugal force `C(q, q') q'`. Override when a cheaper closed form exists.
    fn coriolis_force<D: Real>(&self, q: &SVector<D, N>, qdot: &SVector<D, N>) -> SVector<D, N> {
        self.coriolis_matrix(q, qdot) * qdot
    }

    /// Solve `M(q) a = b` for `a`. Override when `M` has structure (e.g. diagonal).
    fn solve_inertia<D: Real>(&self, q: &SVector<D, N>, b: &SVector<D, N>) -> SVector<D, N> {
        let lu = num_dual::linalg::LU::new(self.inertia(q))
            .expect("the inertia matrix of a manipulator is positive definite");
        lu.solve(b)
    }

    /// The robot's own exact derivatives of [`forward_dynamics_compensated`](Self::forward_dynamics_compensated)
    /// (by the adjoint of its inverse dynamics, [`derivatives`]), or `None`: the synthesis then
    /// differentiates the loop by dual numbers.
    fn dynamics_derivatives(&self) -> Option<&dyn DynamicsDerivatives<N>> {
        None
    }

    /// Viscous joint friction `D q'` (URDF `<dynamics damping>`), a generalised force that opposes
    /// the motion. Zero unless a robot overrides it (the cylindrical robot has none).
    fn damping_force<D: Real>(&self, qdot: &SVector<D, N>) -> SVector<D, N> {
        let _ = qdot;
        SVector::<D, N>::zeros()
    }

    /// Joint acceleration `q'' = M(q)⁻¹ (u − C(q, q') q' − g(q) − D q')` under the generalised force
    /// `u` (`D q'` is [`Manipulator::damping_force`]).
    fn forward_dynamics<D: Real>(
        &self,
        q: &SVector<D, N>,
        qdot: &SVector<D, N>,
        u: &SVector<D, N>,
    ) -> SVector<D, N> {
        let rhs = u - self.coriolis_force(q, qdot) - self.gravity(q) - self.damping_force(qdot);
        self.solve_inertia(q, &rhs)
    }

    /// Joint acceleration under a command with gravity compensation evaluated at another position
    /// `q_c` (the faulty reading): `q'' = M(q)⁻¹ (u + g(q_c) − g(q) − C(q, q') q' − D q')`. What the
    /// closed loop integrates. The default forms `g(q_c) − g(q)` first (exactly zero for a robot
    /// whose gravity does not depend on `q`); a robot whose terms share work (the URDF chain's
    /// transforms) overrides it.
    fn forward_dynamics_compensated<D: Real>(
        &self,
        q: &SVector<D, N>,
        qdot: &SVector<D, N>,
        q_c: &SVector<D, N>,
        u: &SVector<D, N>,
    ) -> SVector<D, N> {
        let gravity_mismatch = self.gravity(q_c) - self.gravity(q);
        let force = u + gravity_mismatch - self.coriolis_force(q, qdot) - self.damping_force(qdot);
        self.solve_inertia(q, &force)
    }
}
