//! The reduced serial-chain model (plain data, serializable) and its validation.

// Small fixed-size numeric kernels read best with explicit indices.
#![allow(clippy::needless_range_loop)]

use super::algorithms::{JointData, crba, ldlt_in_place, transforms};
use super::error::RobotError;
use super::spatial::{Inertia, Pose};
use crate::robot::JointKind;
use serde::{Deserialize, Serialize};

/// One movable joint of the reduced chain and the rigid body it carries (every link merged into
/// it through fixed, locked or off-chain joints).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ChainJoint {
    /// URDF joint name.
    pub name: String,
    /// Revolute (URDF `revolute` or `continuous`) or prismatic.
    pub kind: JointKind,
    /// The URDF type: `"revolute"`, `"continuous"` or `"prismatic"`.
    pub urdf_type: String,
    /// Unit joint axis in the joint frame.
    pub axis: [f64; 3],
    /// Orientation of the joint frame (at zero joint motion) in the previous joint's frame (the
    /// base frame for the first joint), row-major; includes merged fixed/locked offsets.
    pub rotation: [[f64; 3]; 3],
    /// Origin of the joint frame in the previous joint's frame \[m\].
    pub translation: [f64; 3],
    /// Mass of the merged body \[kg\].
    pub mass: f64,
    /// Centre of mass of the merged body in the joint frame \[m\] (zero when massless).
    pub com: [f64; 3],
    /// Rotational inertia of the merged body about its centre of mass, in the joint frame
    /// [kg·m²], row-major.
    pub inertia: [[f64; 3]; 3],
    /// Lower position limit (none for continuous joints or when the URDF gives none).
    pub lower: Option<f64>,
    /// Upper position limit.
    pub upper: Option<f64>,
    /// Effort limit [N·m or N].
    pub effort: Option<f64>,
    /// Velocity limit [rad/s or m/s].
    pub velocity: Option<f64>,
    /// Viscous damping coefficient (`<dynamics damping>`) [N·m·s/rad or N·s/m].
    pub damping: f64,
    /// Coulomb friction (`<dynamics friction>`), recorded and ignored by the dynamics.
    pub friction: f64,
    /// Names of the links merged into this body, the joint's child link first.
    pub links: Vec<String>,
}

/// A serial manipulator reduced from a URDF: per movable joint in chain order its placement,
/// axis and merged body; the gravity vector in the base frame; where it came from.
///
/// Plain data: it serializes to JSON (e.g. into an FMU's resources) and back; call
/// [`ChainModel::validate`] on a deserialized model before use.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ChainModel {
    /// The URDF file (or origin string) it was read from.
    pub(crate) source: String,
    /// The base link (fixed to the world).
    pub(crate) base: String,
    /// The tip link.
    pub(crate) tip: String,
    /// Gravity acceleration in the base frame [m/s²].
    pub(crate) gravity: [f64; 3],
    /// The movable joints in chain order.
    pub(crate) joints: Vec<ChainJoint>,
    /// Links merged into the fixed base (their mass does not enter the dynamics).
    pub(crate) base_links: Vec<String>,
    /// Warnings collected while loading.
    pub(crate) warnings: Vec<String>,
}

/// Information about one movable joint, in chain order (see [`ChainModel::joints`]).
#[derive(Debug, Clone, Serialize)]
pub struct JointInfo {
    /// URDF joint name.
    pub name: String,
    /// Revolute or prismatic.
    pub kind: JointKind,
    /// `"revolute"`, `"continuous"` or `"prismatic"`.
    pub urdf_type: String,
    /// Unit axis in the joint frame.
    pub axis: [f64; 3],
    /// Lower position limit.
    pub lower: Option<f64>,
    /// Upper position limit.
    pub upper: Option<f64>,
    /// Effort limit.
    pub effort: Option<f64>,
    /// Velocity limit.
    pub velocity: Option<f64>,
    /// Viscous damping coefficient.
    pub damping: f64,
    /// Coulomb friction (ignored by the dynamics).
    pub friction: f64,
}

/// The rigid body a movable joint carries (see [`ChainModel::bodies`]).
#[derive(Debug, Clone, Serialize)]
pub struct BodyInfo {
    /// The joint that moves it.
    pub joint: String,
    /// The URDF links merged into it.
    pub links: Vec<String>,
    /// Its total mass \[kg\].
    pub mass: f64,
}

/// Pinocchio's default gravity: `[0, 0, −9.81]` m/s² in the base frame.
pub const DEFAULT_GRAVITY: [f64; 3] = [0.0, 0.0, -9.81];

/// Relative tolerance of the positive-definiteness checks (of `M(q)` and of inertia tensors).
pub(crate) const PD_TOL: f64 = 1e-12;

impl ChainModel {
    /// Number of movable joints.
    pub fn dof(&self) -> usize {
        self.joints.len()
    }

    /// The movable joints in chain order, with their limits and friction data.
    pub fn joints(&self) -> Vec<JointInfo> {
        self.joints
            .iter()
            .map(|j| JointInfo {
                name: j.name.clone(),
                kind: j.kind,
                urdf_type: j.urdf_type.clone(),
                axis: j.axis,
                lower: j.lower,
                upper: j.upper,
                effort: j.effort,
                velocity: j.velocity,
                damping: j.damping,
                friction: j.friction,
            })
            .collect()
    }

    /// The full per-joint data (placements and merged inertias), in chain order.
    pub fn chain_joints(&self) -> &[ChainJoint] {
        &self.joints
    }

    /// The merged bodies, one per movable joint.
    pub fn bodies(&self) -> Vec<BodyInfo> {
        self.joints
            .iter()
            .map(|j| BodyInfo {
                joint: j.name.clone(),
                links: j.links.clone(),
                mass: j.mass,
            })
            .collect()
    }

    /// The kind of every movable joint.
    pub fn joint_kinds(&self) -> Vec<JointKind> {
        self.joints.iter().map(|j| j.kind).collect()
    }

    /// Warnings from loading (ignored Coulomb friction, inertias violating the triangle
    /// inequality), for the user to read.
    pub fn warnings(&self) -> Vec<String> {
        self.warnings.clone()
    }

    /// The base link.
    pub fn base(&self) -> &str {
        &self.base
    }

    /// The tip link.
    pub fn tip(&self) -> &str {
        &self.tip
    }

    /// The URDF file the model came from.
    pub fn source(&self) -> &str {
        &self.source
    }

    /// Links merged into the fixed base.
    pub fn base_links(&self) -> &[String] {
        &self.base_links
    }

    /// Gravity in the base frame [m/s²].
    pub fn gravity(&self) -> [f64; 3] {
        self.gravity
    }

    /// Set gravity in the base frame [m/s²] (default [`DEFAULT_GRAVITY`], as Pinocchio's).
    pub fn set_gravity(&mut self, g: [f64; 3]) {
        self.gravity = g;
    }

    fn err(&self, element: impl Into<String>, message: impl Into<String>) -> RobotError {
        RobotError::new(self.source.clone(), element, message)
    }

    /// The precomputed joint data the algorithms run on.
    pub(crate) fn joint_data(&self) -> Vec<JointData> {
        self.joints
            .iter()
            .map(|j| {
                JointData::new(
                    j.kind,
                    j.axis,
                    &j.rotation,
                    j.translation,
                    Inertia::from_com(j.mass, &j.com, &j.inertia),
                    j.damping,
                )
            })
            .collect()
    }

    /// Check a model (typically deserialized from JSON): at least one joint, finite numbers,
    /// unit axes, orthonormal right-handed rotations, masses ≥ 0, symmetric inertias that are
    /// positive definite for a body with mass and zero for a massless one, damping and friction
    /// ≥ 0, `lower ≤ upper`, and `M(q = 0)` positive definite (else names the first joint whose
    /// pivot fails: it moves no mass).
    pub fn validate(&self) -> Result<(), RobotError> {
        if self.joints.is_empty() {
            return Err(self.err("chain", "has no movable joint"));
        }
        if self.gravity.iter().any(|x| !x.is_finite()) {
            return Err(self.err("gravity", "must be finite"));
        }
        for j in &self.joints {
            let el = format!("joint `{}`", j.name);
            let scalars = [j.mass, j.damping, j.friction];
            let numbers = j
                .axis
                .iter()
                .chain(j.rotation.iter().flatten())
                .chain(j.translation.iter())
                .chain(scalars.iter())
                .chain(j.com.iter())
                .chain(j.inertia.iter().flatten())
                .chain(j.lower.iter())
                .chain(j.upper.iter())
                .chain(j.effort.iter())
                .chain(j.velocity.iter());
            for x in numbers {
                if !x.is_finite() {
                    return Err(self.err(el, format!("non-finite number {x}")));
                }
            }
            let expected_kind = match j.urdf_type.as_str() {
                "revolute" | "continuous" => JointKind::Revolute,
                "prismatic" => JointKind::Prismatic,
                other => {
                    return Err(self.err(el, format!("unsupported joint type `{other}`")));
                }
            };
            if expected_kind != j.kind {
                return Err(self.err(el, "kind does not match its URDF type"));
            }
            let norm = j.axis.iter().map(|x| x * x).sum::<f64>().sqrt();
            if (norm - 1.0).abs() > 1e-9 {
                return Err(self.err(el, format!("axis is not a unit vector (norm {norm})")));
            }
            let r = &j.rotation;
            for a in 0..3 {
                for b in 0..3 {
                    let rtr: f64 = (0..3).map(|k| r[k][a] * r[k][b]).sum();
                    let id = if a == b { 1.0 } else { 0.0 };
                    if (rtr - id).abs() > 1e-9 {
                        return Err(self.err(el, "rotation is not orthonormal"));
                    }
                }
            }
            let det = r[0][0] * (r[1][1] * r[2][2] - r[1][2] * r[2][1])
                - r[0][1] * (r[1][0] * r[2][2] - r[1][2] * r[2][0])
                + r[0][2] * (r[1][0] * r[2][1] - r[1][1] * r[2][0]);
            if det <= 0.0 {
                return Err(self.err(el, "rotation is not right-handed"));
            }
            check_inertia(j.mass, &j.inertia).map_err(|m| self.err(el.clone(), m))?;
            if j.damping < 0.0 || j.friction < 0.0 {
                return Err(self.err(el, "damping and friction must be ≥ 0"));
            }
            if let (Some(lo), Some(hi)) = (j.lower, j.upper)
                && lo > hi
            {
                return Err(self.err(el, format!("lower limit {lo} > upper limit {hi}")));
            }
        }
        self.check_mass_matrix()
    }

    /// `M(q = 0)` positive definite, else an error naming the first joint that moves no mass.
    pub(crate) fn check_mass_matrix(&self) -> Result<(), RobotError> {
        let data = self.joint_data();
        let n = data.len();
        let q = vec![0.0; n];
        let mut xs = vec![Pose::<f64>::identity(); n];
        transforms(&data, &q, &mut xs);
        let mut ic = vec![data[0].inertia; n];
        let mut m = vec![0.0; n * n];
        crba(&data, &xs, &mut ic, &mut m);
        ldlt_in_place(&mut m, n, Some(PD_TOL)).map_err(|k| {
            let name = &self.joints[k].name;
            self.err(
                format!("joint `{name}`"),
                format!(
                    "joint {name} moves no mass: the inertia matrix M(q = 0) is singular at its \
                     pivot (add mass or inertia to the links it moves, or lock it)"
                ),
            )
        })
    }
}

/// The inertia tensor checks shared by the URDF loader and [`ChainModel::validate`]: symmetric,
/// positive definite (all eigenvalues > `PD_TOL` times the largest) when `mass > 0`, zero when
/// `mass = 0`; `mass ≥ 0`.
pub(crate) fn check_inertia(mass: f64, i: &[[f64; 3]; 3]) -> Result<(), String> {
    if mass < 0.0 {
        return Err(format!("negative mass {mass}"));
    }
    let scale = i.iter().flatten().fold(0.0f64, |a, b| a.max(b.abs()));
    for a in 0..3 {
        for b in 0..3 {
            if (i[a][b] - i[b][a]).abs() > 1e-12 * scale.max(1e-300) {
                return Err("inertia tensor is not symmetric".into());
            }
        }
    }
    if mass == 0.0 {
        if scale > 0.0 {
            return Err("mass is 0 but the inertia tensor is not zero".into());
        }
        return Ok(());
    }
    let eig = principal_moments(i);
    if eig[0].is_nan() || eig[0] <= PD_TOL * eig[2].abs() || eig[2] <= 0.0 {
        return Err(format!(
            "inertia tensor is not positive definite (principal moments {:.6e}, {:.6e}, {:.6e})",
            eig[0], eig[1], eig[2]
        ));
    }
    Ok(())
}

/// The eigenvalues of a symmetric 3×3 tensor, ascending.
pub(crate) fn principal_moments(i: &[[f64; 3]; 3]) -> [f64; 3] {
    let m = nalgebra::Matrix3::from_fn(|a, b| i[a][b]);
    let e = m.symmetric_eigenvalues();
    let mut v = [e[0], e[1], e[2]];
    v.sort_by(f64::total_cmp);
    v
}
