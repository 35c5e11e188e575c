//! The robot a case runs on, chosen at run time: its description (data, serialisable, what the
//! config and the FMUs' `resources/robot.json` carry) and the const-generic model built from it.
//!
//! The joint count `n` is known only after the robot is read, while the dynamics, integrators and
//! synthesis are written over a compile-time `N` (stack-allocated vectors inside the hyper-dual
//! loops). [`with_dof!`](crate::with_dof) bridges the two: one `match n` into the generic code,
//! monomorphised for every supported `N` ([`MAX_DOF`]).

use super::chain::{ChainModel, ChainRobot, RobotError};
use super::{CylindricalParams, CylindricalRobot, DynamicsDerivatives, JointKind, Manipulator};
use crate::limits::JointLimits;
use crate::scalar::Real;
use nalgebra::{SMatrix, SVector};
use serde::{Deserialize, Serialize};
use std::sync::Arc;

/// The largest joint count a robot may have (the dispatch covers `1..=MAX_DOF`).
pub const MAX_DOF: usize = 7;

/// Run a block with the const `N` bound to a run-time joint count in `1..=MAX_DOF`.
///
/// `with_dof!(n, N => expr)` evaluates `expr` (which may use `N` as a const generic argument)
/// with `N = n`; for an `n` outside the range it evaluates to the `else` expression.
#[macro_export]
macro_rules! with_dof {
    ($n:expr, $N:ident => $body:expr, else $other:expr) => {
        match $n {
            1 => {
                const $N: usize = 1;
                $body
            }
            2 => {
                const $N: usize = 2;
                $body
            }
            3 => {
                const $N: usize = 3;
                $body
            }
            4 => {
                const $N: usize = 4;
                $body
            }
            5 => {
                const $N: usize = 5;
                $body
            }
            6 => {
                const $N: usize = 6;
                $body
            }
            7 => {
                const $N: usize = 7;
                $body
            }
            _ => $other,
        }
    };
}

/// A robot as data: what a config selects and what an FMU carries in `resources/robot.json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "model", rename_all = "lowercase")]
pub enum RobotDescription {
    /// The paper's 3-DOF cylindrical robot in closed form.
    Cylindrical(CylindricalParams),
    /// A serial chain read from a URDF file (reduced to its movable joints).
    Urdf(Arc<ChainModel>),
}

impl RobotDescription {
    /// Number of joints.
    pub fn dof(&self) -> usize {
        match self {
            RobotDescription::Cylindrical(_) => 3,
            RobotDescription::Urdf(m) => m.dof(),
        }
    }

    /// Kind of every joint, in joint order.
    pub fn joint_kinds(&self) -> Vec<JointKind> {
        match self {
            RobotDescription::Cylindrical(p) => CylindricalRobot::new(*p).joint_kinds().to_vec(),
            RobotDescription::Urdf(m) => m.joint_kinds(),
        }
    }

    /// Joint names, in joint order (`joint1`, … for the closed-form robot).
    pub fn joint_names(&self) -> Vec<String> {
        match self {
            RobotDescription::Cylindrical(_) => (1..=3).map(|j| format!("joint{j}")).collect(),
            RobotDescription::Urdf(m) => m.joints().into_iter().map(|j| j.name).collect(),
        }
    }

    /// The joint limits to check trajectories against (none for the closed-form robot). A URDF
    /// position range is used only when `lower < upper`, velocity and effort limits only when
    /// positive (URDF writes 0 for "not given").
    pub fn joint_limits(&self) -> Vec<JointLimits> {
        match self {
            RobotDescription::Cylindrical(_) => Vec::new(),
            RobotDescription::Urdf(m) => m
                .joints()
                .into_iter()
                .map(|j| {
                    let range = matches!((j.lower, j.upper), (Some(l), Some(u)) if l < u);
                    JointLimits {
                        joint: j.name,
                        lower: j.lower.filter(|_| range),
                        upper: j.upper.filter(|_| range),
                        velocity: j.velocity.filter(|v| *v > 0.0),
                        effort: j.effort.filter(|e| *e > 0.0),
                    }
                })
                .collect(),
        }
    }

    /// Check a description that came from outside (a deserialised `robot.json`).
    pub fn validate(&self) -> Result<(), RobotError> {
        match self {
            RobotDescription::Cylindrical(p) => {
                let fields = [
                    ("L2", p.l2),
                    ("L3", p.l3),
                    ("LA", p.la),
                    ("m2", p.m2),
                    ("m3", p.m3),
                    ("I1", p.i1),
                ];
                for (name, v) in fields {
                    if !(v.is_finite() && v > 0.0) {
                        return Err(RobotError {
                            file: "robot description".into(),
                            element: format!("cylindrical.{name}"),
                            message: format!("must be a finite number > 0, got {v}"),
                        });
                    }
                }
                if !p.g.is_finite() {
                    return Err(RobotError {
                        file: "robot description".into(),
                        element: "cylindrical.g".into(),
                        message: format!("must be finite, got {}", p.g),
                    });
                }
                Ok(())
            }
            RobotDescription::Urdf(m) => m.validate(),
        }
    }

    /// The model with `N` joints; an error unless `N == self.dof()`.
    pub fn build<const N: usize>(&self) -> Result<Robot<N>, RobotError> {
        let mismatch = || RobotError {
            file: "robot description".into(),
            element: "dof".into(),
            message: format!("the robot has {} joints, not {N}", self.dof()),
        };
        match self {
            RobotDescription::Cylindrical(p) if N == 3 => {
                Ok(Robot::Cylindrical(CylindricalRobot::new(*p)))
            }
            RobotDescription::Cylindrical(_) => Err(mismatch()),
            RobotDescription::Urdf(m) => Ok(Robot::Chain(ChainRobot::new(m.clone())?)),
        }
    }
}

/// An `N`-joint robot of either kind, for the generic code of the loop, integrators and synthesis.
#[derive(Debug, Clone)]
pub enum Robot<const N: usize> {
    /// The closed-form cylindrical robot (only ever built with `N == 3`).
    Cylindrical(CylindricalRobot),
    /// A URDF chain.
    Chain(ChainRobot<N>),
}

/// Copy an `N`-vector into a 3-vector (`N == 3` by construction of [`Robot::Cylindrical`]).
#[inline(always)]
fn to3<D: Real, const N: usize>(v: &SVector<D, N>) -> SVector<D, 3> {
    SVector::<D, 3>::from_fn(|i, _| v[i])
}

/// Copy a 3-vector into an `N`-vector (`N == 3`).
#[inline(always)]
fn from3<D: Real, const N: usize>(v: &SVector<D, 3>) -> SVector<D, N> {
    SVector::<D, N>::from_fn(|i, _| v[i])
}

/// Copy a 3×3 matrix into an `N×N` one (`N == 3`).
#[inline(always)]
fn from33<D: Real, const N: usize>(m: &SMatrix<D, 3, 3>) -> SMatrix<D, N, N> {
    SMatrix::<D, N, N>::from_fn(|i, j| m[(i, j)])
}

impl<const N: usize> Manipulator<N> for Robot<N> {
    fn joint_kinds(&self) -> [JointKind; N] {
        match self {
            Robot::Cylindrical(r) => {
                let k = r.joint_kinds();
                std::array::from_fn(|i| k[i])
            }
            Robot::Chain(r) => r.joint_kinds(),
        }
    }

    #[inline(always)]
    fn inertia<D: Real>(&self, q: &SVector<D, N>) -> SMatrix<D, N, N> {
        match self {
            Robot::Cylindrical(r) => from33(&r.inertia(&to3(q))),
            Robot::Chain(r) => r.inertia(q),
        }
    }

    #[inline(always)]
    fn coriolis_matrix<D: Real>(
        &self,
        q: &SVector<D, N>,
        qdot: &SVector<D, N>,
    ) -> SMatrix<D, N, N> {
        match self {
            Robot::Cylindrical(r) => from33(&r.coriolis_matrix(&to3(q), &to3(qdot))),
            Robot::Chain(r) => r.coriolis_matrix(q, qdot),
        }
    }

    #[inline(always)]
    fn gravity<D: Real>(&self, q: &SVector<D, N>) -> SVector<D, N> {
        match self {
            Robot::Cylindrical(r) => from3(&r.gravity(&to3(q))),
            Robot::Chain(r) => r.gravity(q),
        }
    }

    #[inline(always)]
    fn coriolis_force<D: Real>(&self, q: &SVector<D, N>, qdot: &SVector<D, N>) -> SVector<D, N> {
        match self {
            Robot::Cylindrical(r) => from3(&r.coriolis_force(&to3(q), &to3(qdot))),
            Robot::Chain(r) => r.coriolis_force(q, qdot),
        }
    }

    #[inline(always)]
    fn solve_inertia<D: Real>(&self, q: &SVector<D, N>, b: &SVector<D, N>) -> SVector<D, N> {
        match self {
            Robot::Cylindrical(r) => from3(&r.solve_inertia(&to3(q), &to3(b))),
            Robot::Chain(r) => r.solve_inertia(q, b),
        }
    }

    #[inline(always)]
    fn forward_dynamics_compensated<D: Real>(
        &self,
        q: &SVector<D, N>,
        qdot: &SVector<D, N>,
        q_c: &SVector<D, N>,
        u: &SVector<D, N>,
    ) -> SVector<D, N> {
        match self {
            Robot::Cylindrical(r) => {
                from3(&r.forward_dynamics_compensated(&to3(q), &to3(qdot), &to3(q_c), &to3(u)))
            }
            Robot::Chain(r) => r.forward_dynamics_compensated(q, qdot, q_c, u),
        }
    }

    fn dynamics_derivatives(&self) -> Option<&dyn DynamicsDerivatives<N>> {
        match self {
            Robot::Cylindrical(_) => None,
            Robot::Chain(r) => r.dynamics_derivatives(),
        }
    }

    #[inline(always)]
    fn damping_force<D: Real>(&self, qdot: &SVector<D, N>) -> SVector<D, N> {
        match self {
            Robot::Cylindrical(_) => SVector::zeros(),
            Robot::Chain(r) => r.damping_force(qdot),
        }
    }
}
