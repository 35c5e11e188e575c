//! The paper's 3-DOF cylindrical manipulator (SPEC §1; paper eqs. 94–97, Tables 2–3).
//!
//! Joint 1 rotates about the vertical axis \[rad\], joint 2 slides vertically \[m\], joint 3
//! slides horizontally (the arm) \[m\]. L1, m1 and H1 of Table 2 do not enter the dynamics and
//! are omitted.

use super::{JointKind, Manipulator};
use crate::scalar::{Real, lift};
use nalgebra::{SMatrix, SVector, Vector3};
use serde::{Deserialize, Serialize};

/// Physical constants of the cylindrical robot (Table 2 of the paper by default).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct CylindricalParams {
    /// Length of link 2 \[m\].
    #[serde(rename = "L2")]
    pub l2: f64,
    /// Length of link 3 \[m\].
    #[serde(rename = "L3")]
    pub l3: f64,
    /// Length of the vertical column carrying link 2 \[m\].
    #[serde(rename = "LA")]
    pub la: f64,
    /// Mass of link 2 \[kg\].
    pub m2: f64,
    /// Mass of link 3 \[kg\].
    pub m3: f64,
    /// Moment of inertia of link 1 about the vertical axis [kg·m²].
    #[serde(rename = "I1")]
    pub i1: f64,
    /// Gravitational acceleration [m/s²].
    pub g: f64,
}

impl Default for CylindricalParams {
    /// Table 2 of the paper.
    fn default() -> Self {
        CylindricalParams {
            l2: 0.5,
            l3: 0.3,
            la: 0.4,
            m2: 2.5,
            m3: 1.0,
            i1: 0.1,
            g: 9.81,
        }
    }
}

/// The bounds of properties (4)–(6) of the paper, as listed in its Table 3.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Table3Constants {
    /// `a1 = I1 + L3²m3/12 + LA²m2/3` (as printed in the paper).
    pub a1: f64,
    /// `a2 = p`, the configuration-independent part of `M11` (as printed; see SPEC §1).
    pub a2: f64,
    /// `c1 = (L3m3 + 2L2m3)/√2`.
    pub c1: f64,
    /// `d1 = √2·m3`.
    pub d1: f64,
    /// `c2 = L3m3 + 2L2m3`.
    pub c2: f64,
    /// `d2 = m3`.
    pub d2: f64,
}

/// The cylindrical robot model with its constants precomputed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CylindricalRobot {
    params: CylindricalParams,
    /// `p = I1 + L2L3m3 + L2²m3 + (LA²m2 + L3²m3)/3`.
    p: f64,
    /// `L3m3 + 2L2m3`: the coefficient of `q3` in `M11` and the constant part of `h`.
    c: f64,
}

impl CylindricalRobot {
    /// Build the model from its physical constants (validated by the config layer).
    pub fn new(params: CylindricalParams) -> Self {
        let CylindricalParams {
            l2,
            l3,
            la,
            m2,
            m3,
            i1,
            ..
        } = params;
        let p = i1 + l2 * l3 * m3 + l2 * l2 * m3 + (la * la * m2 + l3 * l3 * m3) / 3.0;
        let c = l3 * m3 + 2.0 * l2 * m3;
        CylindricalRobot { params, p, c }
    }

    /// The physical constants.
    pub fn params(&self) -> &CylindricalParams {
        &self.params
    }

    /// `p`, the constant part of the rotary inertia `M11`.
    pub fn p(&self) -> f64 {
        self.p
    }

    /// The Table 3 constants computed from the parameters.
    pub fn table3_constants(&self) -> Table3Constants {
        let CylindricalParams {
            l3, la, m2, m3, i1, ..
        } = self.params;
        Table3Constants {
            a1: i1 + l3 * l3 * m3 / 12.0 + la * la * m2 / 3.0,
            a2: self.p,
            c1: self.c / std::f64::consts::SQRT_2,
            d1: std::f64::consts::SQRT_2 * m3,
            c2: self.c,
            d2: m3,
        }
    }

    /// `M11(q3) = p + (L3m3 + 2L2m3) q3 + m3 q3²`.
    #[inline(always)]
    fn m11<D: Real>(&self, q3: D) -> D {
        q3 * (q3 * self.params.m3 + self.c) + self.p
    }

    /// `h(q3) = L3m3 + 2L2m3 + 2m3 q3 = dM11/dq3`.
    #[inline(always)]
    fn h<D: Real>(&self, q3: D) -> D {
        q3 * (2.0 * self.params.m3) + self.c
    }
}

impl Default for CylindricalRobot {
    fn default() -> Self {
        CylindricalRobot::new(CylindricalParams::default())
    }
}

impl Manipulator<3> for CylindricalRobot {
    fn joint_kinds(&self) -> [JointKind; 3] {
        [
            JointKind::Revolute,
            JointKind::Prismatic,
            JointKind::Prismatic,
        ]
    }

    fn inertia<D: Real>(&self, q: &SVector<D, 3>) -> SMatrix<D, 3, 3> {
        let z = D::zero();
        SMatrix::<D, 3, 3>::new(
            self.m11(q[2]),
            z,
            z,
            z,
            lift(self.params.m2 + self.params.m3),
            z,
            z,
            z,
            lift(self.params.m3),
        )
    }

    fn coriolis_matrix<D: Real>(
        &self,
        q: &SVector<D, 3>,
        qdot: &SVector<D, 3>,
    ) -> SMatrix<D, 3, 3> {
        let half_h = self.h(q[2]) * 0.5;
        let z = D::zero();
        SMatrix::<D, 3, 3>::new(
            half_h * qdot[2],
            z,
            half_h * qdot[0],
            z,
            z,
            z,
            -half_h * qdot[0],
            z,
            z,
        )
    }

    fn gravity<D: Real>(&self, _q: &SVector<D, 3>) -> SVector<D, 3> {
        Vector3::new(
            D::zero(),
            lift(self.params.g * (self.params.m2 + self.params.m3)),
            D::zero(),
        )
    }

    fn coriolis_force<D: Real>(&self, q: &SVector<D, 3>, qdot: &SVector<D, 3>) -> SVector<D, 3> {
        let h = self.h(q[2]);
        Vector3::new(
            h * qdot[0] * qdot[2],
            D::zero(),
            -(h * qdot[0] * qdot[0]) * 0.5,
        )
    }

    fn solve_inertia<D: Real>(&self, q: &SVector<D, 3>, b: &SVector<D, 3>) -> SVector<D, 3> {
        Vector3::new(
            b[0] / self.m11(q[2]),
            b[1] / (self.params.m2 + self.params.m3),
            b[2] / self.params.m3,
        )
    }
}
