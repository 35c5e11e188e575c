//! Joint-space dynamics of a serial chain on spatial vectors in body frames (Featherstone 2008):
//! the recursive Newton–Euler algorithm (RNEA, ch. 5.3), the composite-rigid-body algorithm
//! (CRBA, ch. 6.2) and an `LDLᵀ` factorisation of `M(q)` (the Christoffel-form Coriolis matrix
//! built from them is in `mod.rs`).
//!
//! Written once over the scalar `D` (`f64`, dual, hyper-dual, nested duals) and hand-written
//! because no Rust rigid-body crate is generic over num-dual's numbers. nalgebra's `Cholesky`
//! needs `ComplexField`: num-dual 0.15 implements it for its concrete types, but the project's
//! [`Real`] bound (`DualNum<Primitive = f64>`) does not imply it, and requiring it would bind
//! every caller and the nested duals (`Dual<D>`, used for the Coriolis matrix) to it; the `LDLᵀ`
//! here needs only `Real`, no square roots and no allocation. The functions work on slices
//! the caller provides (stack arrays in [`super::ChainRobot`], vectors in model validation), so
//! the per-call path allocates nothing and one implementation serves both.

// Small fixed-size numeric kernels read best with explicit indices.
#![allow(clippy::needless_range_loop)]

use super::spatial::{Force, Inertia, M3, Motion, Pose, V3, dot, lift3, mat_t_vec};
use crate::robot::JointKind;
use crate::scalar::Real;

/// What the algorithms need of one movable joint and the body it carries, precomputed from a
/// [`super::ChainModel`] (all `f64`, constant).
#[derive(Debug, Clone, Copy)]
pub(crate) struct JointData {
    /// Revolute or prismatic.
    pub kind: JointKind,
    /// Unit axis in the joint (= body) frame.
    pub axis: V3<f64>,
    /// Translation of the joint frame in the previous body's frame (at zero joint motion).
    pub p0: V3<f64>,
    /// Revolute: `E(q) = P + cos q · (E0 − P) − sin q · K` with `E0 = R0ᵀ`, `P = a aᵀ E0`,
    /// `K = [a]× E0` (Rodrigues' formula for `R_J(q)ᵀ E0`). Prismatic: `E = E0` (stored in `p`).
    pub p: M3<f64>,
    /// `E0 − P` (revolute only).
    pub e0_minus_p: M3<f64>,
    /// `[a]× E0` (revolute only).
    pub k: M3<f64>,
    /// `R0 a`: a prismatic joint's direction in the previous body's frame.
    pub r0_axis: V3<f64>,
    /// Inertia of the merged body about the joint frame's origin.
    pub inertia: Inertia<f64>,
    /// Viscous damping coefficient.
    pub damping: f64,
}

impl JointData {
    /// Precompute a joint from its axis, its placement (rotation `r0`, row-major, and
    /// translation `p0` in the previous frame) and its body inertia.
    pub fn new(
        kind: JointKind,
        axis: V3<f64>,
        r0: &M3<f64>,
        p0: V3<f64>,
        inertia: Inertia<f64>,
        damping: f64,
    ) -> Self {
        let mut e0 = [[0.0; 3]; 3];
        for (a, row) in e0.iter_mut().enumerate() {
            for (b, x) in row.iter_mut().enumerate() {
                *x = r0[b][a];
            }
        }
        let w = mat_t_vec(&e0, &axis); // aᵀ E0 as a column
        let skew = [
            [0.0, -axis[2], axis[1]],
            [axis[2], 0.0, -axis[0]],
            [-axis[1], axis[0], 0.0],
        ];
        let mut p = [[0.0; 3]; 3];
        let mut e0_minus_p = [[0.0; 3]; 3];
        let mut k = [[0.0; 3]; 3];
        for a in 0..3 {
            for b in 0..3 {
                p[a][b] = axis[a] * w[b];
                e0_minus_p[a][b] = e0[a][b] - p[a][b];
                k[a][b] = (0..3).map(|c| skew[a][c] * e0[c][b]).sum();
            }
        }
        if kind == JointKind::Prismatic {
            p = e0;
        }
        let r0_axis = [dot(&r0[0], &axis), dot(&r0[1], &axis), dot(&r0[2], &axis)];
        JointData {
            kind,
            axis,
            p0,
            p,
            e0_minus_p,
            k,
            r0_axis,
            inertia,
            damping,
        }
    }

    /// The transform from the previous body's frame to this body's frame at joint position `q`.
    #[inline(always)]
    pub fn transform<D: Real>(&self, q: D) -> Pose<D> {
        match self.kind {
            JointKind::Revolute => {
                let (s, c) = q.sin_cos();
                let mut e = [[D::zero(); 3]; 3];
                for a in 0..3 {
                    for b in 0..3 {
                        e[a][b] = c * self.e0_minus_p[a][b] - s * self.k[a][b] + self.p[a][b];
                    }
                }
                Pose {
                    e,
                    r: lift3(&self.p0),
                }
            }
            JointKind::Prismatic => Pose {
                e: [lift3(&self.p[0]), lift3(&self.p[1]), lift3(&self.p[2])],
                r: [
                    q * self.r0_axis[0] + self.p0[0],
                    q * self.r0_axis[1] + self.p0[1],
                    q * self.r0_axis[2] + self.p0[2],
                ],
            },
        }
    }

    /// `S q'`: the joint's motion for the rate `qd`.
    #[inline(always)]
    pub fn motion<D: Real>(&self, qd: D) -> Motion<D> {
        let z = [D::zero(); 3];
        let m = [qd * self.axis[0], qd * self.axis[1], qd * self.axis[2]];
        match self.kind {
            JointKind::Revolute => Motion { w: m, v: z },
            JointKind::Prismatic => Motion { w: z, v: m },
        }
    }

    /// `Sᵀ f`: the generalised force a spatial force exerts on the joint.
    #[inline(always)]
    pub fn project<D: Real>(&self, f: &Force<D>) -> D {
        match self.kind {
            JointKind::Revolute => dot(&self.axis, &f.n),
            JointKind::Prismatic => dot(&self.axis, &f.f),
        }
    }
}

/// Body transforms `xs[i]` (previous body → body `i`) at the joint positions `q`.
#[inline]
pub(crate) fn transforms<D: Real>(joints: &[JointData], q: &[D], xs: &mut [Pose<D>]) {
    for ((j, &qi), x) in joints.iter().zip(q).zip(xs.iter_mut()) {
        *x = j.transform(qi);
    }
}

/// Scratch space of the RNEA, one entry per body.
pub(crate) struct RneaWork<'a, D> {
    pub v: &'a mut [Motion<D>],
    pub a: &'a mut [Motion<D>],
    pub f: &'a mut [Force<D>],
}

/// Recursive Newton–Euler: `tau = M(q) qdd + C(q, qd) qd + g(q)` (with `base_accel` the linear
/// acceleration of the base, `−gravity`, or zero for no gravity term). `qd = None` and
/// `qdd = None` mean zero (and skip their arithmetic).
#[inline]
pub(crate) fn rnea<D: Real>(
    joints: &[JointData],
    xs: &[Pose<D>],
    qd: Option<&[D]>,
    qdd: Option<&[D]>,
    base_accel: &V3<f64>,
    work: &mut RneaWork<'_, D>,
    tau: &mut [D],
) {
    let n = joints.len();
    let mut a_prev = Motion {
        w: [D::zero(); 3],
        v: lift3(base_accel),
    };
    let mut v_prev = Motion::zero();
    for i in 0..n {
        let j = &joints[i];
        let x = &xs[i];
        let mut a = x.motion(&a_prev);
        let v = if let Some(qd) = qd {
            let vj = j.motion(qd[i]);
            let v = if i == 0 {
                vj
            } else {
                x.motion(&v_prev).plus(&vj)
            };
            a = a.plus(&v.cross_motion(&vj));
            v
        } else {
            Motion::zero()
        };
        if let Some(qdd) = qdd {
            a = a.plus(&j.motion(qdd[i]));
        }
        let mut f = j.inertia.apply(&a);
        if qd.is_some() {
            f = f.plus(&v.cross_force(&j.inertia.apply(&v)));
        }
        work.v[i] = v;
        work.a[i] = a;
        work.f[i] = f;
        v_prev = v;
        a_prev = a;
    }
    for i in (0..n).rev() {
        tau[i] = joints[i].project(&work.f[i]);
        if i > 0 {
            let fp = xs[i].force_to_parent(&work.f[i]);
            work.f[i - 1] = work.f[i - 1].plus(&fp);
        }
    }
}

/// Composite-rigid-body algorithm: the joint-space inertia `M(q)` into `m` (row-major `n × n`,
/// symmetric), with `ic` as scratch for the composite inertias.
#[inline]
pub(crate) fn crba<D: Real>(
    joints: &[JointData],
    xs: &[Pose<D>],
    ic: &mut [Inertia<D>],
    m: &mut [D],
) {
    let n = joints.len();
    for i in (0..n).rev() {
        let own = joints[i].inertia.lift::<D>();
        ic[i] = if i + 1 < n {
            own.plus(&ic[i + 1].in_parent(&xs[i + 1]))
        } else {
            own
        };
    }
    for i in 0..n {
        let s = joints[i].motion(D::one());
        let mut f = ic[i].apply(&s);
        m[i * n + i] = joints[i].project(&f);
        for j in (0..i).rev() {
            f = xs[j + 1].force_to_parent(&f);
            let mij = joints[j].project(&f);
            m[i * n + j] = mij;
            m[j * n + i] = mij;
        }
    }
}

/// In-place `LDLᵀ` factorisation of the symmetric `n × n` matrix `m` (row-major; the strict lower
/// triangle receives `L`, the diagonal `D`). No square roots, so it stays cheap and exact for dual
/// numbers. With `tol = Some(t)`: returns the index of the first pivot that is not positive (by
/// its real part) or not above `t` times the largest diagonal entry. With `None` it never fails:
/// a non-finite state then yields non-finite results (for the integrators' guards to catch)
/// instead of a panic inside the dynamics.
pub(crate) fn ldlt_in_place<D: Real>(m: &mut [D], n: usize, tol: Option<f64>) -> Result<(), usize> {
    let scale_re = match tol {
        Some(_) => (0..n)
            .map(|i| m[i * n + i].re())
            .fold(0.0f64, |a, b| a.max(b.abs())),
        None => 0.0,
    };
    for j in 0..n {
        let mut d = m[j * n + j];
        for k in 0..j {
            let l = m[j * n + k];
            d -= l * l * m[k * n + k];
        }
        if let Some(tol) = tol {
            let dre = d.re();
            if dre.is_nan() || dre <= tol * scale_re || dre.is_infinite() {
                return Err(j);
            }
        }
        m[j * n + j] = d;
        let inv = d.recip();
        for i in (j + 1)..n {
            let mut s = m[i * n + j];
            for k in 0..j {
                s -= m[i * n + k] * m[j * n + k] * m[k * n + k];
            }
            m[i * n + j] = s * inv;
        }
    }
    Ok(())
}

/// Solve `L D Lᵀ x = b` in place (`b` becomes `x`) with the factor of [`ldlt_in_place`].
pub(crate) fn ldlt_solve<D: Real>(l: &[D], n: usize, b: &mut [D]) {
    for i in 0..n {
        let mut s = b[i];
        for k in 0..i {
            s -= l[i * n + k] * b[k];
        }
        b[i] = s;
    }
    for i in 0..n {
        b[i] /= l[i * n + i];
    }
    for i in (0..n).rev() {
        let mut s = b[i];
        for k in (i + 1)..n {
            s -= l[k * n + i] * b[k];
        }
        b[i] = s;
    }
}
