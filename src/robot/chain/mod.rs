//! Any serial arm from a URDF file, as a run-time [`Manipulator`].
//!
//! [`ChainModel::from_urdf_file`] reads a URDF (with urdf-rs), picks the base→tip chain, merges
//! every fixed, locked and off-chain joint's subtree into the body it hangs from (as Pinocchio's
//! `buildReducedModel`) and validates the result. [`ChainRobot<N>`] runs the dynamics on it —
//! RNEA, CRBA, an `LDLᵀ` solve, a Christoffel-form Coriolis matrix — written once over the
//! scalar [`Real`] so the synthesis can differentiate through it with (hyper-)dual numbers.
//!
//! Files: `urdf.rs` (loading and reduction), `model.rs` (the data and its validation),
//! `spatial.rs` (spatial algebra), `algorithms.rs` (RNEA, CRBA, `LDLᵀ`), `adjoint.rs` (the RNEA's
//! gradient by reverse mode), `derivatives.rs` (exact derivatives of the forward dynamics from
//! it), `error.rs`.

mod adjoint;
mod algorithms;
mod derivatives;
mod error;
mod model;
mod spatial;
mod urdf;

pub use error::RobotError;
pub use model::{BodyInfo, ChainJoint, ChainModel, DEFAULT_GRAVITY, JointInfo};

use super::{DynamicsDerivatives, JointKind, Manipulator};
use crate::scalar::Real;
use algorithms::{JointData, RneaWork, crba, ldlt_in_place, ldlt_solve, rnea, transforms};
use nalgebra::{SMatrix, SVector};
use num_dual::Dual;
use spatial::{Force, Inertia, Motion, Pose};
use std::collections::BTreeMap;
use std::path::Path;
use std::sync::Arc;

/// Which part of a URDF tree is the robot: the chain from `base` to `tip`, and joints held at a
/// fixed value. `Default` is the whole tree from its root to its only leaf, nothing locked.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct ChainSelection {
    /// The base link (fixed to the world); default the tree's root link.
    pub base: Option<String>,
    /// The tip link; default the only leaf below the base (an error when there are several).
    pub tip: Option<String>,
    /// Joints held at a value [rad or m] and merged into the body they hang from.
    pub locked: BTreeMap<String, f64>,
}

impl ChainModel {
    /// Read and reduce a URDF file (see [`ChainModel::from_urdf_str`]); errors name the file.
    pub fn from_urdf_file(
        path: &Path,
        selection: &ChainSelection,
    ) -> Result<ChainModel, RobotError> {
        let origin = path.display().to_string();
        let text = std::fs::read_to_string(path)
            .map_err(|e| RobotError::new(origin.clone(), "file", format!("cannot read: {e}")))?;
        Self::from_urdf_str(&text, &origin, selection)
    }

    /// Read and reduce a URDF text; `origin` names it in errors and in [`ChainModel::source`].
    ///
    /// The chain is the link path from `selection.base` (default: the root) to `selection.tip`
    /// (default: the only leaf below the base). Its revolute, continuous and prismatic joints
    /// are the model's joints, in order; all other joints below the base are held (off-chain
    /// movable joints and those in `selection.locked` at their locked value, default 0) and their
    /// child links merged. Inputs are validated (finite numbers, masses ≥ 0, positive definite
    /// inertias, non-zero axes, supported joint types, `M(q = 0)` positive definite); every
    /// error names the file and the link or joint at fault.
    pub fn from_urdf_str(
        text: &str,
        origin: &str,
        selection: &ChainSelection,
    ) -> Result<ChainModel, RobotError> {
        urdf::load(text, origin, selection)
    }
}

/// A [`ChainModel`] as an `N`-joint [`Manipulator`], with the joint data precomputed for the
/// algorithms. Cheap to clone (the model is shared).
#[derive(Debug, Clone)]
pub struct ChainRobot<const N: usize> {
    model: Arc<ChainModel>,
    joints: [JointData; N],
    kinds: [JointKind; N],
    /// `−gravity`: the base's fictitious upward acceleration that produces the gravity terms.
    base_accel: [f64; 3],
}

impl<const N: usize> ChainRobot<N> {
    /// Wrap a model with exactly `N` movable joints (an error otherwise). Validates the model.
    pub fn new(model: Arc<ChainModel>) -> Result<Self, RobotError> {
        if model.dof() != N {
            return Err(RobotError::new(
                model.source.clone(),
                "chain",
                format!("has {} movable joints, expected {N}", model.dof()),
            ));
        }
        model.validate()?;
        let data = model.joint_data();
        let joints: [JointData; N] = std::array::from_fn(|i| data[i]);
        let kinds = std::array::from_fn(|i| data[i].kind);
        let g = model.gravity;
        Ok(ChainRobot {
            model,
            joints,
            kinds,
            base_accel: [-g[0], -g[1], -g[2]],
        })
    }

    /// The model this robot runs.
    pub fn model(&self) -> &ChainModel {
        &self.model
    }

    /// Body transforms at `q`.
    #[inline]
    fn poses<D: Real>(&self, q: &SVector<D, N>) -> [Pose<D>; N] {
        let mut xs = [Pose::identity(); N];
        transforms(&self.joints, q.as_slice(), &mut xs);
        xs
    }

    /// RNEA on given transforms: `M qdd + C(q, qd) qd (+ g if gravity)`.
    #[inline]
    fn rnea_with<D: Real>(
        &self,
        xs: &[Pose<D>; N],
        qd: Option<&SVector<D, N>>,
        qdd: Option<&SVector<D, N>>,
        gravity: bool,
    ) -> SVector<D, N> {
        let mut v = [Motion::zero(); N];
        let mut a = [Motion::zero(); N];
        let mut f = [Force::zero(); N];
        let mut tau = SVector::<D, N>::zeros();
        let base = if gravity { self.base_accel } else { [0.0; 3] };
        rnea(
            &self.joints,
            xs,
            qd.map(|x| x.as_slice()),
            qdd.map(|x| x.as_slice()),
            &base,
            &mut RneaWork {
                v: &mut v,
                a: &mut a,
                f: &mut f,
            },
            tau.as_mut_slice(),
        );
        tau
    }

    /// CRBA on given transforms.
    #[inline]
    fn mass_matrix_with<D: Real>(&self, xs: &[Pose<D>; N]) -> SMatrix<D, N, N> {
        let mut ic = [Inertia {
            m: D::zero(),
            h: [D::zero(); 3],
            i: [[D::zero(); 3]; 3],
        }; N];
        let mut m = SMatrix::<D, N, N>::zeros();
        crba(&self.joints, xs, &mut ic, m.as_mut_slice());
        m
    }

    /// Solve `M x = b` given `M` (consumed as factor storage).
    #[inline]
    fn solve_with<D: Real>(mut m: SMatrix<D, N, N>, b: &SVector<D, N>) -> SVector<D, N> {
        // Unchecked: M(q) of a validated chain is positive definite; a non-finite state gives
        // non-finite accelerations rather than a panic.
        let _ = ldlt_in_place(m.as_mut_slice(), N, None);
        let mut x = *b;
        ldlt_solve(m.as_slice(), N, x.as_mut_slice());
        x
    }
}

impl<const N: usize> Manipulator<N> for ChainRobot<N> {
    fn joint_kinds(&self) -> [JointKind; N] {
        self.kinds
    }

    /// CRBA.
    fn inertia<D: Real>(&self, q: &SVector<D, N>) -> SMatrix<D, N, N> {
        self.mass_matrix_with(&self.poses(q))
    }

    /// Christoffel form `C_ij = ½ Σ_k (∂_k M_ij + ∂_j M_ik − ∂_i M_jk) q'_k`, computed as
    /// `C = ½ (Ṁ + J − Jᵀ)` with `Ṁ = Σ_k ∂_k M q'_k` (one CRBA over `Dual<D>` seeded along
    /// `q'`) and `J = ∂(M(q) q')/∂q` at fixed `q'` (column `j`: one RNEA `M(q) q'` over `Dual<D>`
    /// seeded along `e_j`). Exact (no differencing); `O(N²)`. So `Ṁ − 2C = Jᵀ − J` is skew.
    fn coriolis_matrix<D: Real>(
        &self,
        q: &SVector<D, N>,
        qdot: &SVector<D, N>,
    ) -> SMatrix<D, N, N> {
        let qd_dual: SVector<Dual<D>, N> = qdot.map(Dual::from_re);
        let q_dir = SVector::<Dual<D>, N>::from_fn(|i, _| Dual::new(q[i], qdot[i]));
        let m_dot = self.mass_matrix_with(&self.poses(&q_dir)).map(|x| x.eps);
        let mut jac = SMatrix::<D, N, N>::zeros();
        for j in 0..N {
            let qj = SVector::<Dual<D>, N>::from_fn(|i, _| {
                Dual::new(q[i], if i == j { D::one() } else { D::zero() })
            });
            let mq = self.rnea_with(&self.poses(&qj), None, Some(&qd_dual), false);
            for i in 0..N {
                jac[(i, j)] = mq[i].eps;
            }
        }
        (m_dot + jac - jac.transpose()).map(|x| x * 0.5)
    }

    /// RNEA with zero velocity and acceleration.
    fn gravity<D: Real>(&self, q: &SVector<D, N>) -> SVector<D, N> {
        self.rnea_with(&self.poses(q), None, None, true)
    }

    /// RNEA without gravity and with zero acceleration: `C(q, q') q'`.
    fn coriolis_force<D: Real>(&self, q: &SVector<D, N>, qdot: &SVector<D, N>) -> SVector<D, N> {
        self.rnea_with(&self.poses(q), Some(qdot), None, false)
    }

    /// CRBA + `LDLᵀ`.
    fn solve_inertia<D: Real>(&self, q: &SVector<D, N>, b: &SVector<D, N>) -> SVector<D, N> {
        Self::solve_with(self.inertia(q), b)
    }

    /// By the adjoint of the RNEA ([`DynamicsDerivatives`]).
    fn dynamics_derivatives(&self) -> Option<&dyn DynamicsDerivatives<N>> {
        Some(self)
    }

    /// `D q'` with the URDF joints' `<dynamics damping>`.
    fn damping_force<D: Real>(&self, qdot: &SVector<D, N>) -> SVector<D, N> {
        SVector::<D, N>::from_fn(|i, _| qdot[i] * self.joints[i].damping)
    }

    /// One set of transforms, one RNEA (`C q' + g`), one CRBA and an `LDLᵀ` solve.
    fn forward_dynamics<D: Real>(
        &self,
        q: &SVector<D, N>,
        qdot: &SVector<D, N>,
        u: &SVector<D, N>,
    ) -> SVector<D, N> {
        let xs = self.poses(q);
        let nle = self.rnea_with(&xs, Some(qdot), None, true);
        let rhs = u - nle - self.damping_force(qdot);
        Self::solve_with(self.mass_matrix_with(&xs), &rhs)
    }

    /// [`forward_dynamics`](Manipulator::forward_dynamics) under `u + g(q_c)`: one gravity RNEA
    /// at `q_c`, then the transforms at `q` shared by one RNEA and the CRBA (not the default's
    /// three RNEAs and four sets of transforms).
    fn forward_dynamics_compensated<D: Real>(
        &self,
        q: &SVector<D, N>,
        qdot: &SVector<D, N>,
        q_c: &SVector<D, N>,
        u: &SVector<D, N>,
    ) -> SVector<D, N> {
        self.forward_dynamics(q, qdot, &(u + self.gravity(q_c)))
    }
}
