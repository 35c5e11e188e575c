//! The gradient of a weighted inverse dynamics, `∇ μᵀ·rnea(q, q', q'')`, by reverse mode through
//! the RNEA's two sweeps: the RNEA itself (which keeps the bodies' motions and forces), then one
//! sweep of adjoints from the root to the tip and one back. Its cost is a small multiple of one RNEA, whatever the joint count.
//!
//! Written over the scalar `D` like the RNEA itself, so that one dual-number pass seeded along an
//! input gives a whole column of the Hessian `∇² μᵀ·rnea` (forward over reverse): `2N` passes for
//! the curvature of the forward dynamics instead of one hyper-dual pass per pair of inputs. The
//! robot-level formulas that use it are in [`super::derivatives`].
//!
//! Conventions (Featherstone 2008, ch. 2): adjoints of motions are forces and vice versa; `S × m`
//! is the motion cross product, `m ×* f` the force cross product, and `f · m` their pairing. A joint
//! transform moves with its coordinate as `∂(X m)/∂q = −S × (X m)` (revolute and prismatic alike),
//! so a term `αᵀ (X m)` contributes `−α · (S × X m)` to `∂/∂q`.

// Small fixed-size numeric kernels read best with explicit indices.
#![allow(clippy::needless_range_loop)]

use super::algorithms::{JointData, RneaWork, rnea};
use super::spatial::{Force, Motion, Pose, V3, dot, lift3};
use crate::scalar::Real;

/// Scratch space of the gradient: the RNEA's own (velocities, accelerations, transmitted forces)
/// and the adjoints of the transmitted forces.
pub(crate) struct GradientWork<'a, 'b, D> {
    /// The RNEA's forward and backward sweep (its `f` ends as the forces the joints transmit).
    pub rnea: RneaWork<'a, D>,
    /// Adjoints of the transmitted forces (motions: `Σ_{k ≤ i} S_k μ_k` carried to body `i`).
    pub f_bar: &'b mut [Motion<D>],
}

/// The force–motion pairing `f · m`.
#[inline(always)]
fn pair<D: Real>(f: &Force<D>, m: &Motion<D>) -> D {
    dot(&f.n, &m.w) + dot(&f.f, &m.v)
}

/// `∂/∂q_i` of a term `αᵀ (X_i m)` with `w = X_i m`: `−α · (S_i × w)`.
#[inline(always)]
fn transform_sensitivity<D: Real>(joint: &JointData, alpha: &Force<D>, w: &Motion<D>) -> D {
    -pair(alpha, &joint.motion(D::one()).cross_motion(w))
}

/// `f` scaled by `−1`.
#[inline(always)]
fn neg_force<D: Real>(f: &Force<D>) -> Force<D> {
    Force {
        n: [-f.n[0], -f.n[1], -f.n[2]],
        f: [-f.f[0], -f.f[1], -f.f[2]],
    }
}

/// `μᵀ rnea(q, q', q'')` differentiated in `q`, `q'` and `q''` (into `gq`, `gqd`, `gqdd`), with
/// the same inputs as [`super::algorithms::rnea`]: body transforms `xs` at `q`, `qd = None` or
/// `qdd = None` for zero, and the base acceleration that produces gravity. Joint damping is not
/// part of the RNEA; the caller adds it. The RNEA, then [`rnea_adjoint`].
#[allow(clippy::too_many_arguments)] // the RNEA's inputs, the weight, the workspace, three outputs
pub(crate) fn rnea_gradient<D: Real>(
    joints: &[JointData],
    xs: &[Pose<D>],
    qd: Option<&[D]>,
    qdd: Option<&[D]>,
    base_accel: &V3<f64>,
    mu: &[D],
    work: &mut GradientWork<'_, '_, D>,
    gq: &mut [D],
    gqd: &mut [D],
    gqdd: &mut [D],
) {
    // The RNEA itself: velocities, accelerations and (accumulated) transmitted forces F_i.
    rnea(joints, xs, qd, qdd, base_accel, &mut work.rnea, gqdd);
    rnea_adjoint(joints, xs, qd, base_accel, mu, work, gq, gqd, gqdd);
}

/// The reverse sweeps of [`rnea_gradient`] for the weight `μ`, on `work` as the RNEA left it
/// (same `xs`, `qd`, base acceleration). Several weights can share one RNEA: `N` of them give
/// the whole Jacobian of the inverse dynamics, `M(q)` included, from one forward sweep.
#[allow(clippy::too_many_arguments)] // the RNEA's inputs, the weight, the workspace, three outputs
pub(crate) fn rnea_adjoint<D: Real>(
    joints: &[JointData],
    xs: &[Pose<D>],
    qd: Option<&[D]>,
    base_accel: &V3<f64>,
    mu: &[D],
    work: &mut GradientWork<'_, '_, D>,
    gq: &mut [D],
    gqd: &mut [D],
    gqdd: &mut [D],
) {
    let n = joints.len();
    let (v, a, f) = (&*work.rnea.v, &*work.rnea.a, &*work.rnea.f);
    let base = Motion {
        w: [D::zero(); 3],
        v: lift3(base_accel),
    };
    // Adjoints of F: F̄_i = X_i F̄_{i−1} + S_i μ_i (a motion, root to tip), and the transforms'
    // share through F_{i−1} += X_iᵀ F_i.
    for i in 0..n {
        let own = joints[i].motion(mu[i]);
        gq[i] = D::zero();
        if i == 0 {
            work.f_bar[0] = own;
        } else {
            let w = xs[i].motion(&work.f_bar[i - 1]);
            gq[i] = transform_sensitivity(&joints[i], &f[i], &w);
            work.f_bar[i] = w.plus(&own);
        }
    }
    // Backward sweep of the motion adjoints: ā_i (of a_i), v̄_i (of v_i), both forces.
    let mut a_bar_child = Force::zero();
    let mut v_bar_child = Force::zero();
    for i in (0..n).rev() {
        let j = &joints[i];
        let fb = work.f_bar[i];
        // f_i = I a_i + v_i ×* (I v_i).
        let h = j.inertia.apply(&v[i]);
        let mut a_bar = j.inertia.apply(&fb);
        let mut v_bar = neg_force(&fb.cross_force(&h))
            .plus(&neg_force(&j.inertia.apply(&v[i].cross_motion(&fb))));
        if i + 1 < n {
            a_bar = a_bar.plus(&xs[i + 1].force_to_parent(&a_bar_child));
            v_bar = v_bar.plus(&xs[i + 1].force_to_parent(&v_bar_child));
        }
        // a_i = X_i a_{i−1} + v_i × vj_i + S_i q''_i.
        gqdd[i] = j.project(&a_bar);
        let a_in = xs[i].motion(if i == 0 { &base } else { &a[i - 1] });
        let mut sens = transform_sensitivity(j, &a_bar, &a_in);
        match qd {
            Some(qd) => {
                let vj = j.motion(qd[i]);
                v_bar = v_bar.plus(&vj.cross_force(&a_bar));
                // v_i = X_i v_{i−1} + vj_i, vj_i = S_i q'_i.
                let vj_bar = v_bar.plus(&neg_force(&v[i].cross_force(&a_bar)));
                gqd[i] = j.project(&vj_bar);
                if i > 0 {
                    let v_in = xs[i].motion(&v[i - 1]);
                    sens += transform_sensitivity(j, &v_bar, &v_in);
                }
            }
            None => gqd[i] = D::zero(),
        }
        gq[i] += sens;
        a_bar_child = a_bar;
        v_bar_child = v_bar;
    }
}
