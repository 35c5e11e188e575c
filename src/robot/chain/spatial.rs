//! Spatial algebra (6D motion and force vectors, rigid transforms, rigid-body inertias) after
//! Featherstone, *Rigid Body Dynamics Algorithms* (2008), ch. 2, written over a generic scalar.
//!
//! Hand-written because no Rust crate offers spatial algebra generic over num-dual's dual numbers
//! (nalgebra's geometry types need `RealField`/`ComplexField`). Everything here is `Copy` and lives
//! on the stack. Vectors are `[T; 3]`, matrices row-major `[[T; 3]; 3]`. Every helper is generic in
//! the *element* type `T` of its constant operand so that a constant `f64` matrix times a dual
//! vector costs `f64 × dual` products only.

// Small fixed-size numeric kernels read best with explicit indices.
#![allow(clippy::needless_range_loop)]

use crate::scalar::Real;
use std::ops::Mul;

/// A 3-vector.
pub(crate) type V3<T> = [T; 3];
/// A 3×3 matrix, row-major.
pub(crate) type M3<T> = [[T; 3]; 3];

/// `a + b`.
#[inline(always)]
pub(crate) fn add<D: Real>(a: &V3<D>, b: &V3<D>) -> V3<D> {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}

/// `a − b`.
#[inline(always)]
pub(crate) fn sub<D: Real>(a: &V3<D>, b: &V3<D>) -> V3<D> {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

/// `a × b` with `a` of any element type `T` (`f64` or `D`).
#[inline(always)]
pub(crate) fn cross<T: Copy, D: Real + Mul<T, Output = D>>(a: &V3<T>, b: &V3<D>) -> V3<D> {
    [
        b[2] * a[1] - b[1] * a[2],
        b[0] * a[2] - b[2] * a[0],
        b[1] * a[0] - b[0] * a[1],
    ]
}

/// `a · b` with `a` of any element type `T`.
#[inline(always)]
pub(crate) fn dot<T: Copy, D: Real + Mul<T, Output = D>>(a: &V3<T>, b: &V3<D>) -> D {
    b[0] * a[0] + b[1] * a[1] + b[2] * a[2]
}

/// `s · a`.
#[inline(always)]
pub(crate) fn scale<T: Copy, D: Real + Mul<T, Output = D>>(s: T, a: &V3<D>) -> V3<D> {
    [a[0] * s, a[1] * s, a[2] * s]
}

/// `m a`.
#[inline(always)]
pub(crate) fn mat_vec<T: Copy, D: Real + Mul<T, Output = D>>(m: &M3<T>, a: &V3<D>) -> V3<D> {
    [dot(&m[0], a), dot(&m[1], a), dot(&m[2], a)]
}

/// `mᵀ a`.
#[inline(always)]
pub(crate) fn mat_t_vec<T: Copy, D: Real + Mul<T, Output = D>>(m: &M3<T>, a: &V3<D>) -> V3<D> {
    let mut out = [D::zero(); 3];
    for (k, o) in out.iter_mut().enumerate() {
        *o = a[0] * m[0][k] + a[1] * m[1][k] + a[2] * m[2][k];
    }
    out
}

/// Lift a constant vector into the scalar `D`.
#[inline(always)]
pub(crate) fn lift3<D: Real>(a: &V3<f64>) -> V3<D> {
    [D::from(a[0]), D::from(a[1]), D::from(a[2])]
}

/// A spatial motion vector (angular velocity `w`, linear velocity `v` of the frame origin), in
/// the coordinates of a body frame.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Motion<D> {
    pub w: V3<D>,
    pub v: V3<D>,
}

/// A spatial force vector (moment `n` about the frame origin, force `f`), in body coordinates.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Force<D> {
    pub n: V3<D>,
    pub f: V3<D>,
}

impl<D: Real> Motion<D> {
    /// The zero motion.
    #[inline(always)]
    pub fn zero() -> Self {
        Motion {
            w: [D::zero(); 3],
            v: [D::zero(); 3],
        }
    }

    /// `self + o`.
    #[inline(always)]
    pub fn plus(&self, o: &Motion<D>) -> Motion<D> {
        Motion {
            w: add(&self.w, &o.w),
            v: add(&self.v, &o.v),
        }
    }

    /// The motion cross product `self × m` (Featherstone's `crm(self) m`).
    #[inline(always)]
    pub fn cross_motion(&self, m: &Motion<D>) -> Motion<D> {
        Motion {
            w: cross(&self.w, &m.w),
            v: add(&cross(&self.w, &m.v), &cross(&self.v, &m.w)),
        }
    }

    /// The force cross product `self ×* f` (Featherstone's `crf(self) f`).
    #[inline(always)]
    pub fn cross_force(&self, f: &Force<D>) -> Force<D> {
        Force {
            n: add(&cross(&self.w, &f.n), &cross(&self.v, &f.f)),
            f: cross(&self.w, &f.f),
        }
    }
}

impl<D: Real> Force<D> {
    /// The zero force.
    #[inline(always)]
    pub fn zero() -> Self {
        Force {
            n: [D::zero(); 3],
            f: [D::zero(); 3],
        }
    }

    /// `self + o`.
    #[inline(always)]
    pub fn plus(&self, o: &Force<D>) -> Force<D> {
        Force {
            n: add(&self.n, &o.n),
            f: add(&self.f, &o.f),
        }
    }
}

/// A rigid transform from a parent frame to a child frame: `e` maps parent coordinates to child
/// coordinates (`e = Rᵀ` for the child's orientation `R` in the parent) and `r` is the child's
/// origin in parent coordinates. As a motion transform this is Featherstone's `X = rot(E) xlt(r)`.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Pose<D> {
    pub e: M3<D>,
    pub r: V3<D>,
}

impl<D: Real> Pose<D> {
    /// The identity transform.
    #[inline(always)]
    pub fn identity() -> Self {
        let (o, z) = (D::one(), D::zero());
        Pose {
            e: [[o, z, z], [z, o, z], [z, z, o]],
            r: [z; 3],
        }
    }

    /// `X m`: a parent-frame motion in child coordinates.
    #[inline(always)]
    pub fn motion(&self, m: &Motion<D>) -> Motion<D> {
        Motion {
            w: mat_vec(&self.e, &m.w),
            v: mat_vec(&self.e, &sub(&m.v, &cross(&self.r, &m.w))),
        }
    }

    /// `Xᵀ f`: a child-frame force in parent coordinates.
    #[inline(always)]
    pub fn force_to_parent(&self, f: &Force<D>) -> Force<D> {
        let fp = mat_t_vec(&self.e, &f.f);
        Force {
            n: add(&mat_t_vec(&self.e, &f.n), &cross(&self.r, &fp)),
            f: fp,
        }
    }
}

/// A rigid-body inertia about a frame's origin, in that frame's coordinates: mass `m`, first
/// moment `h = m c` (`c` the centre of mass) and rotational inertia `i` about the origin
/// (symmetric, row-major). Featherstone's `[[I, h×], [h×ᵀ, m 1]]`.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Inertia<T> {
    pub m: T,
    pub h: V3<T>,
    pub i: M3<T>,
}

impl Inertia<f64> {
    /// The inertia of a body with mass `m`, centre of mass `c` and rotational inertia `i_com`
    /// about the centre of mass (parallel-axis theorem: `I_O = I_C + m (|c|² 1 − c cᵀ)`).
    pub fn from_com(m: f64, c: &V3<f64>, i_com: &M3<f64>) -> Self {
        let cc = c[0] * c[0] + c[1] * c[1] + c[2] * c[2];
        let mut i = *i_com;
        for (a, row) in i.iter_mut().enumerate() {
            for (b, x) in row.iter_mut().enumerate() {
                let delta = if a == b { cc } else { 0.0 };
                *x += m * (delta - c[a] * c[b]);
            }
        }
        Inertia {
            m,
            h: [m * c[0], m * c[1], m * c[2]],
            i,
        }
    }

    /// The same inertia with `D` entries.
    pub fn lift<D: Real>(&self) -> Inertia<D> {
        Inertia {
            m: D::from(self.m),
            h: lift3(&self.h),
            i: [lift3(&self.i[0]), lift3(&self.i[1]), lift3(&self.i[2])],
        }
    }
}

impl<T: Copy> Inertia<T> {
    /// `I m`: the momentum of a motion.
    #[inline(always)]
    pub fn apply<D: Real + Mul<T, Output = D>>(&self, m: &Motion<D>) -> Force<D> {
        // n = I w + h × v, f = m v − h × w
        Force {
            n: add(&mat_vec(&self.i, &m.w), &cross(&self.h, &m.v)),
            f: sub(&scale(self.m, &m.v), &cross(&self.h, &m.w)),
        }
    }
}

impl<D: Real> Inertia<D> {
    /// `self + o`.
    #[inline(always)]
    pub fn plus(&self, o: &Inertia<D>) -> Inertia<D> {
        let mut i = self.i;
        for a in 0..3 {
            for b in 0..3 {
                i[a][b] += o.i[a][b];
            }
        }
        Inertia {
            m: self.m + o.m,
            h: add(&self.h, &o.h),
            i,
        }
    }

    /// `Xᵀ I X`: this child-frame inertia expressed about the parent's origin in parent
    /// coordinates. With `h̃ = Eᵀ h`: `h' = h̃ + m r`,
    /// `I' = Eᵀ I E + m (|r|² 1 − r rᵀ) + 2 (r·h̃) 1 − r h̃ᵀ − h̃ rᵀ`.
    pub fn in_parent(&self, x: &Pose<D>) -> Inertia<D> {
        let e = &x.e;
        let r = &x.r;
        let ht = mat_t_vec(e, &self.h);
        // Eᵀ I E
        let mut ie = [[D::zero(); 3]; 3]; // I E
        for a in 0..3 {
            for b in 0..3 {
                ie[a][b] = self.i[a][0] * e[0][b] + self.i[a][1] * e[1][b] + self.i[a][2] * e[2][b];
            }
        }
        let rr = dot(r, r);
        let rh = dot(r, &ht) * 2.0;
        let mut i = [[D::zero(); 3]; 3];
        for a in 0..3 {
            for b in a..3 {
                let mut x = e[0][a] * ie[0][b] + e[1][a] * ie[1][b] + e[2][a] * ie[2][b];
                x += self.m * (-(r[a] * r[b]));
                x -= r[a] * ht[b] + ht[a] * r[b];
                if a == b {
                    x += self.m * rr + rh;
                }
                i[a][b] = x;
                i[b][a] = x;
            }
        }
        Inertia {
            m: self.m,
            h: add(&ht, &scale(self.m, r)),
            i,
        }
    }
}
