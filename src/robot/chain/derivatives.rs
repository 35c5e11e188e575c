//! [`DynamicsDerivatives`] for a URDF chain: the implicit differentiation of the module doc of
//! [`crate::robot::derivatives`]: the inverse dynamics' Jacobians (and `M(q)`) by one RNEA and one
//! reverse sweep per joint ([`super::adjoint`]), its weighted Hessian by one dual pass of the
//! RNEA's gradient per position input (`q`, and `q_c` where the compensation point varies) and
//! one `f64` pass per velocity (the gradient is linear in `q'`): `2N` dual and `N` plain passes of
//! `O(N)` work each.

use super::ChainRobot;
use super::adjoint::{GradientWork, rnea_adjoint, rnea_gradient};
use super::algorithms::{RneaWork, ldlt_in_place, ldlt_solve, rnea};
use super::spatial::{Force, Motion, Pose};
use crate::robot::Manipulator;
use crate::robot::derivatives::{DynamicsCurvature, DynamicsDerivatives, DynamicsJacobians};
use crate::scalar::Real;
use nalgebra::{SMatrix, SVector};
use num_dual::Dual64;

/// `v` over dual numbers with entry `k` seeded (`k = None`: no seed).
fn seeded<const N: usize>(v: &SVector<f64, N>, k: Option<usize>) -> SVector<Dual64, N> {
    SVector::from_fn(|i, _| Dual64::new(v[i], if Some(i) == k { 1.0 } else { 0.0 }))
}

/// The derivative parts of a dual vector.
fn eps<const N: usize>(v: &SVector<Dual64, N>) -> SVector<f64, N> {
    v.map(|d| d.eps)
}

/// `(∂/∂q, ∂/∂q', ∂/∂q'')` of `μᵀ rnea(q, q', q'')` over `D`, `qd`/`qdd` `None` for zero.
type Gradient<D, const N: usize> = (SVector<D, N>, SVector<D, N>, SVector<D, N>);

impl<const N: usize> ChainRobot<N> {
    /// `∇ μᵀ rnea` at transforms `xs` ([`rnea_gradient`] on this robot's stack arrays), with or
    /// without gravity.
    fn rnea_gradient_with<D: Real>(
        &self,
        xs: &[Pose<D>; N],
        qd: Option<&SVector<D, N>>,
        qdd: Option<&SVector<D, N>>,
        gravity: bool,
        mu: &SVector<D, N>,
    ) -> Gradient<D, N> {
        let mut v = [Motion::zero(); N];
        let mut a = [Motion::zero(); N];
        let mut f = [Force::zero(); N];
        let mut f_bar = [Motion::zero(); N];
        let (mut gq, mut gqd, mut gqdd) = (
            SVector::<D, N>::zeros(),
            SVector::<D, N>::zeros(),
            SVector::<D, N>::zeros(),
        );
        let base = if gravity { self.base_accel } else { [0.0; 3] };
        rnea_gradient(
            &self.joints,
            xs,
            qd.map(|x| x.as_slice()),
            qdd.map(|x| x.as_slice()),
            &base,
            mu.as_slice(),
            &mut GradientWork {
                rnea: RneaWork {
                    v: &mut v,
                    a: &mut a,
                    f: &mut f,
                },
                f_bar: &mut f_bar,
            },
            gq.as_mut_slice(),
            gqd.as_mut_slice(),
            gqdd.as_mut_slice(),
        );
        (gq, gqd, gqdd)
    }

    /// `∇ μᵀ ID(q, q', q'')` of the full inverse dynamics `M q'' + C q' + g + D q'` (gravity
    /// and joint damping included): the gradient [`DynamicsDerivatives`] differentiates once more.
    /// Public for the tests that check it against dual numbers.
    pub fn inverse_dynamics_gradient<D: Real>(
        &self,
        q: &SVector<D, N>,
        qdot: &SVector<D, N>,
        qddot: &SVector<D, N>,
        mu: &SVector<D, N>,
    ) -> Gradient<D, N> {
        let (gq, mut gqd, gqdd) =
            self.rnea_gradient_with(&self.poses(q), Some(qdot), Some(qddot), true, mu);
        for i in 0..N {
            gqd[i] += mu[i] * self.joints[i].damping;
        }
        (gq, gqd, gqdd)
    }

    /// The Jacobians of `rnea` at transforms `xs` in `q`, `q'` and `q''` (the last is `M(q)`),
    /// row by row: one RNEA in `f64`, then one reverse sweep per joint (`μ = e_i`).
    fn rnea_jacobians(
        &self,
        xs: &[Pose<f64>; N],
        qd: Option<&SVector<f64, N>>,
        qdd: Option<&SVector<f64, N>>,
        gravity: bool,
    ) -> [SMatrix<f64, N, N>; 3] {
        let mut v = [Motion::zero(); N];
        let mut a = [Motion::zero(); N];
        let mut f = [Force::zero(); N];
        let mut f_bar = [Motion::zero(); N];
        let mut work = GradientWork {
            rnea: RneaWork {
                v: &mut v,
                a: &mut a,
                f: &mut f,
            },
            f_bar: &mut f_bar,
        };
        let base = if gravity { self.base_accel } else { [0.0; 3] };
        let (qd, qdd) = (qd.map(|x| x.as_slice()), qdd.map(|x| x.as_slice()));
        let mut tau = [0.0; N];
        rnea(&self.joints, xs, qd, qdd, &base, &mut work.rnea, &mut tau);
        let mut rows = [SMatrix::<f64, N, N>::zeros(); 3];
        for i in 0..N {
            let mut mu = [0.0; N];
            mu[i] = 1.0;
            let (mut gq, mut gqd, mut gqdd) = ([0.0; N], [0.0; N], [0.0; N]);
            rnea_adjoint(
                &self.joints,
                xs,
                qd,
                &base,
                &mu,
                &mut work,
                &mut gq,
                &mut gqd,
                &mut gqdd,
            );
            for (block, g) in rows.iter_mut().zip([gq, gqd, gqdd]) {
                for (j, x) in g.into_iter().enumerate() {
                    block[(i, j)] = x;
                }
            }
        }
        rows
    }

    /// `∇ μᵀ g(q)`.
    pub fn gravity_gradient<D: Real>(
        &self,
        q: &SVector<D, N>,
        mu: &SVector<D, N>,
    ) -> SVector<D, N> {
        self.rnea_gradient_with(&self.poses(q), None, None, true, mu)
            .0
    }
}

impl<const N: usize> DynamicsDerivatives<N> for ChainRobot<N> {
    fn gravity_jacobian(&self, q_c: &SVector<f64, N>) -> SMatrix<f64, N, N> {
        let [g_qc, _, _] = self.rnea_jacobians(&self.poses(q_c), None, None, true);
        g_qc
    }

    fn dynamics_jacobians_with(
        &self,
        q: &SVector<f64, N>,
        qdot: &SVector<f64, N>,
        q_c: &SVector<f64, N>,
        u: &SVector<f64, N>,
        g_qc: Option<&SMatrix<f64, N, N>>,
    ) -> DynamicsJacobians<N> {
        let acceleration = self.forward_dynamics_compensated(q, qdot, q_c, u);
        // ∂ID/∂q, ∂ID/∂q' and M(q) at q'' = FD, by reverse sweeps.
        let [id_q, mut id_qdot, mut factor] =
            self.rnea_jacobians(&self.poses(q), Some(qdot), Some(&acceleration), true);
        for i in 0..N {
            id_qdot[(i, i)] += self.joints[i].damping;
        }
        // M(q)⁻¹, column by column from one LDLᵀ factor of M's symmetric part (its rows come
        // from separate reverse sweeps, symmetric only to rounding).
        factor = (factor + factor.transpose()) * 0.5;
        let _ = ldlt_in_place(factor.as_mut_slice(), N, None);
        let mut d_u = SMatrix::<f64, N, N>::identity();
        for mut column in d_u.column_iter_mut() {
            ldlt_solve(factor.as_slice(), N, column.as_mut_slice());
        }
        DynamicsJacobians {
            q: *q,
            qdot: *qdot,
            q_c: *q_c,
            u: *u,
            acceleration,
            d_q: -(d_u * id_q),
            d_qdot: -(d_u * id_qdot),
            d_qc: g_qc.map_or_else(SMatrix::zeros, |g| d_u * g),
            d_u,
            compensation_varies: g_qc.is_some(),
        }
    }

    fn dynamics_curvature_with(
        &self,
        at: &DynamicsJacobians<N>,
        lambda: &SVector<f64, N>,
        compensation_weight: Option<&SVector<f64, N>>,
    ) -> DynamicsCurvature<N> {
        // μ = M⁻ᵀ λ, held fixed while μᵀ ID is differentiated.
        let mu_f = at.d_u.tr_mul(lambda);
        let mu = seeded(&mu_f, None);
        let mu_c = compensation_weight
            .filter(|_| at.compensation_varies)
            .map(|m| seeded(m, None));
        let (qd_const, acc_const) = (seeded(&at.qdot, None), seeded(&at.acceleration, None));
        let xs = self.poses(&at.q);
        let mut h_qq = SMatrix::<f64, N, N>::zeros();
        let mut h_qdq = SMatrix::<f64, N, N>::zeros(); // row q', column q
        let mut h_aq = SMatrix::<f64, N, N>::zeros(); // row q'', column q
        let mut h_qdqd = SMatrix::<f64, N, N>::zeros();
        let mut g_cc = SMatrix::<f64, N, N>::zeros();
        for k in 0..N {
            let q_k = seeded(&at.q, Some(k));
            let (gq, gqd, gqdd) = self.inverse_dynamics_gradient(&q_k, &qd_const, &acc_const, &mu);
            h_qq.set_column(k, &eps(&gq));
            h_qdq.set_column(k, &eps(&gqd));
            h_aq.set_column(k, &eps(&gqdd));
            // The RNEA's velocity terms C(q, q')q' are quadratic in q' (and q'', gravity and
            // damping enter linearly), so ∇_q' μᵀ ID is linear in q': its velocity part at
            // q' = e_k, with no q'' and no gravity, is column k of ∂²/∂q'² — one f64 pass.
            let mut e_k = SVector::<f64, N>::zeros();
            e_k[k] = 1.0;
            let (_, gqd, _) = self.rnea_gradient_with(&xs, Some(&e_k), None, false, &mu_f);
            h_qdqd.set_column(k, &gqd);
            if let Some(mu_c) = &mu_c {
                let qc_k = seeded(&at.q_c, Some(k));
                g_cc.set_column(k, &eps(&self.gravity_gradient(&qc_k, mu_c)));
            }
        }
        let sym = |m: SMatrix<f64, N, N>| (m + m.transpose()) * 0.5;
        // H_qa = ∂²(μᵀ ID)/∂q∂q'' and its products with A (the q rows of H_ya·A).
        let h_qa = h_aq.transpose();
        let e_q = h_qa * at.d_q;
        DynamicsCurvature {
            q_q: -sym(h_qq + e_q + e_q.transpose()),
            q_qdot: -(h_qdq.transpose() + h_qa * at.d_qdot),
            qdot_qdot: -sym(h_qdqd),
            q_qc: -(h_qa * at.d_qc),
            q_u: -(h_qa * at.d_u),
            qc_qc: sym(g_cc),
        }
    }
}
