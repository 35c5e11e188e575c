//! The backward Riccati recursion that gives the exact Newton step in φ (Pantoja's stagewise
//! Newton) and, with the gains carried as constant augmented state, the exact reduced Hessian in k.
//!
//! From the [`Model`] (`δζ⁺ = Πδζ + E Y_y δy`, stage Lagrangian Hessians `Lᵢ`), with the quadratic
//! value function `Vᵢ(δζ) = ½δζᵀPᵢδζ + pᵢᵀδζ`, `P_N = ∇²ℓ_N`, `p_N = ∇ℓ_N`:
//!
//! ```text
//! J   = [Π + E Y_y S_ζ,  E Y_φ]                 (∂ζ⁺/∂(ζ, φ))
//! Q   = S̄ᵀ Lᵢ S̄ + Jᵀ P' J,   q = S̄ᵀ ∇_y ℓᵢ + Jᵀ p'
//! −Q_φφ = LLᵀ (Cholesky: the per-stage concavity certificate)
//! K = (−Q_φφ)⁻¹ Q_φζ,   κ = (−Q_φφ)⁻¹ q_φ,   δφᵢ = κᵢ + Kᵢ δζᵢ
//! P = Q_ζζ + Q_ζφ K,    p = q_ζ + Q_ζφ κ
//! ```
//!
//! `Jᵀ P' J` is formed from its structure (Π is a sparse copy/weight map, `E` a selection), never as
//! a dense product: `ΠᵀP'Π` by row/column axpys, then `(ΠᵀP'E)Y_y` and `Y_yᵀ(EᵀP'E)Y_y`. The cost per
//! stage is O(nζ²·n); nothing of size N×N (or 6N×6N) is ever formed.
//!
//! Because the recursion is a block elimination of the reduced Hessian H in reverse stage order,
//! every `−Q_φφ` is positive definite iff H ≺ 0: the certificate is exact, and the forward
//! [`forward`] pass of the linearised dynamics returns the exact Newton step `−H⁻¹∇J`.

use super::model::{Model, e_add, pi_apply};
use super::stage::Layout;
use crate::synthesis::game::StageKind;
use nalgebra::{DMatrix, DVector};

/// The recursion failed at a stage: `−Q_φφ` (plus the regularisation) is not positive definite.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CertificateFailure {
    /// The stage whose φ-block is not negative definite.
    pub stage: usize,
}

/// The result of a successful backward pass.
#[derive(Debug, Clone)]
pub struct Riccati {
    /// Feedback `Kᵢ` (m × nζ).
    pub feedback: Vec<DMatrix<f64>>,
    /// Feed-forward `κᵢ` (m).
    pub feedforward: Vec<DVector<f64>>,
    /// `P₀` (nζ × nζ): its gain block is the exact reduced Hessian `H_kk − H_kφ H_φφ⁻¹ H_φk`.
    pub p0: DMatrix<f64>,
    /// `p₀` (nζ): its gain part is the gradient of the φ-maximised quadratic model.
    pub p0_vec: DVector<f64>,
    /// Smallest pivot `min_i min_j Lᵢ[j, j]²` of the Cholesky factors (a concavity margin).
    pub min_pivot: f64,
}

impl Riccati {
    /// The reduced Hessian in k (`P₀`'s gain block).
    pub fn reduced_hessian(&self, layout: &Layout) -> DMatrix<f64> {
        let (nz, nk) = (layout.nz(), layout.nk());
        self.p0.view((nz, nz), (nk, nk)).into_owned()
    }
    /// The gain part of `p₀`.
    pub fn reduced_gradient(&self, layout: &Layout) -> DVector<f64> {
        self.p0_vec.rows(layout.nz(), layout.nk()).into_owned()
    }
}

/// `out = M Π` (columns of M combined as Π prescribes).
fn right_pi(kind: StageKind, layout: &Layout, m: &DMatrix<f64>, out: &mut DMatrix<f64>) {
    let n = layout.n();
    let c = kind.history_weights();
    let fill = kind.fills();
    let rows = m.nrows();
    for j in 0..n {
        for r in 0..rows {
            let mx = m[(r, j)];
            out[(r, j)] = mx;
            out[(r, n + j)] = c[0] * mx + if fill { 0.0 } else { m[(r, 2 * n + j)] };
            out[(r, 2 * n + j)] = c[1] * mx + if fill { 0.0 } else { m[(r, 3 * n + j)] };
            out[(r, 3 * n + j)] = c[2] * mx;
        }
    }
    let nz = layout.nz();
    for j in nz..nz + layout.nk() {
        out.column_mut(j).copy_from(&m.column(j));
    }
}

/// `out = Πᵀ M` (rows of M combined as Πᵀ prescribes).
fn left_pi_t(kind: StageKind, layout: &Layout, m: &DMatrix<f64>, out: &mut DMatrix<f64>) {
    let n = layout.n();
    let c = kind.history_weights();
    let fill = kind.fills();
    let nz = layout.nz();
    for col in 0..m.ncols() {
        let src = m.column(col);
        let mut dst = out.column_mut(col);
        for r in 0..n {
            let mx = src[r];
            dst[r] = mx;
            dst[n + r] = c[0] * mx + if fill { 0.0 } else { src[2 * n + r] };
            dst[2 * n + r] = c[1] * mx + if fill { 0.0 } else { src[3 * n + r] };
            dst[3 * n + r] = c[2] * mx;
        }
        for r in nz..nz + layout.nk() {
            dst[r] = src[r];
        }
    }
}

/// In-place Cholesky `A = LLᵀ` of a small SPD matrix (lower triangle); `false` if not PD.
fn cholesky_in_place(a: &mut DMatrix<f64>) -> Option<f64> {
    let m = a.nrows();
    let mut min_pivot = f64::INFINITY;
    for j in 0..m {
        let mut d = a[(j, j)];
        for k in 0..j {
            d -= a[(j, k)] * a[(j, k)];
        }
        if d.is_nan() || d <= 0.0 {
            return None;
        }
        min_pivot = min_pivot.min(d);
        let l = d.sqrt();
        a[(j, j)] = l;
        for i in j + 1..m {
            let mut s = a[(i, j)];
            for k in 0..j {
                s -= a[(i, k)] * a[(j, k)];
            }
            a[(i, j)] = s / l;
        }
    }
    Some(min_pivot)
}

/// Solve `L X = B` in place (L lower triangular from [`cholesky_in_place`]).
fn forward_subst(l: &DMatrix<f64>, b: &mut DMatrix<f64>) {
    let m = l.nrows();
    for col in 0..b.ncols() {
        for i in 0..m {
            let mut s = b[(i, col)];
            for k in 0..i {
                s -= l[(i, k)] * b[(k, col)];
            }
            b[(i, col)] = s / l[(i, i)];
        }
    }
}

/// Solve `Lᵀ X = B` in place.
fn backward_subst(l: &DMatrix<f64>, b: &mut DMatrix<f64>) {
    let m = l.nrows();
    for col in 0..b.ncols() {
        for i in (0..m).rev() {
            let mut s = b[(i, col)];
            for k in i + 1..m {
                s -= l[(k, i)] * b[(k, col)];
            }
            b[(i, col)] = s / l[(i, i)];
        }
    }
}

/// The backward pass with regularisation `ν ≥ 0` (`Q_φφ − νI`; ν = 0 is the exact Newton step and
/// the certificate).
pub fn backward(model: &Model, nu: f64) -> Result<Riccati, CertificateFailure> {
    let layout = &model.layout;
    let (n, ny, m, nzeta, nz) = (
        layout.n(),
        layout.ny(),
        layout.m(),
        layout.nzeta(),
        layout.nz(),
    );
    let steps = model.stages.len();
    let qdim = nzeta + m;
    let mut p = DMatrix::zeros(nzeta, nzeta);
    p.view_mut((0, 0), (n, n)).copy_from(&model.terminal_hess);
    let mut pv = DVector::zeros(nzeta);
    pv.rows_mut(0, n).copy_from(&model.terminal_grad);

    let qmap: Vec<usize> = (0..ny).map(|a| layout.q_index(a)).collect();
    let mut t1 = DMatrix::zeros(nzeta, nzeta);
    let mut q = DMatrix::zeros(qdim, qdim);
    let mut qzz = DMatrix::zeros(nzeta, nzeta);
    let mut u = DMatrix::zeros(nzeta, 2 * n);
    let mut v1 = DMatrix::zeros(nzeta, 2 * n);
    let mut wmat = DMatrix::zeros(2 * n, 2 * n);
    let mut cmat = DMatrix::zeros(nzeta, ny);
    let mut zmat = DMatrix::zeros(2 * n, ny);
    let mut ywy = DMatrix::zeros(ny, ny);
    let mut et = DVector::zeros(2 * n);
    let mut t = DVector::zeros(ny);
    let mut qv = DVector::zeros(qdim);
    let mut pit = DVector::zeros(nzeta);
    let mut neg_qpp = DMatrix::zeros(m, m);
    let mut x = DMatrix::zeros(m, nzeta);
    let mut s = DMatrix::zeros(m, 1);
    let mut feedback = vec![DMatrix::zeros(0, 0); steps];
    let mut feedforward = vec![DVector::zeros(0); steps];
    let mut min_pivot = f64::INFINITY;

    for i in (0..steps).rev() {
        let st = &model.stages[i];
        let kind = st.kind;
        // ΠᵀP'Π.
        right_pi(kind, layout, &p, &mut t1);
        left_pi_t(kind, layout, &t1, &mut qzz);
        // U = P'E, V1 = ΠᵀU, W = EᵀP'E.
        for r in 0..nzeta {
            for j in 0..n {
                u[(r, j)] = p[(r, j)];
                u[(r, n + j)] = if kind.fills() {
                    p[(r, n + j)] + p[(r, 2 * n + j)] + p[(r, 3 * n + j)]
                } else {
                    p[(r, n + j)]
                };
            }
        }
        left_pi_t(kind, layout, &u, &mut v1);
        for c in 0..2 * n {
            for j in 0..n {
                wmat[(j, c)] = u[(j, c)];
                wmat[(n + j, c)] = if kind.fills() {
                    u[(n + j, c)] + u[(2 * n + j, c)] + u[(3 * n + j, c)]
                } else {
                    u[(n + j, c)]
                };
            }
        }
        cmat.gemm(1.0, &v1, &st.yy, 0.0);
        zmat.gemm(1.0, &wmat, &st.yy, 0.0);
        ywy.gemm_tr(1.0, &st.yy, &zmat, 0.0);
        ywy += &st.lyy;
        // Assemble Q over (ζ, φ).
        q.fill(0.0);
        q.view_mut((0, 0), (nzeta, nzeta)).copy_from(&qzz);
        for b in 0..ny {
            let qb = qmap[b];
            for r in 0..nzeta {
                let c = cmat[(r, b)];
                q[(r, qb)] += c;
                q[(qb, r)] += c;
            }
        }
        for b in 0..ny {
            let qb = qmap[b];
            for a in 0..ny {
                q[(qmap[a], qb)] += ywy[(a, b)];
            }
        }
        // Linear terms.
        super::model::e_transpose(kind, layout, &pv, &mut et);
        t.gemv_tr(1.0, &st.yy, &et, 0.0);
        t += &st.ly;
        super::model::pi_transpose(kind, layout, &pv, &mut pit);
        qv.fill(0.0);
        qv.rows_mut(0, nzeta).copy_from(&pit);
        for a in 0..ny {
            qv[qmap[a]] += t[a];
        }
        // Certificate: Cholesky of −Q_φφ + νI.
        for a in 0..m {
            for b in 0..m {
                neg_qpp[(a, b)] = -q[(nzeta + a, nzeta + b)];
            }
            neg_qpp[(a, a)] += nu;
        }
        let pivot = cholesky_in_place(&mut neg_qpp).ok_or(CertificateFailure { stage: i })?;
        min_pivot = min_pivot.min(pivot);
        // X = L⁻¹ Q_φζ, s = L⁻¹ q_φ.
        x.copy_from(&q.view((nzeta, 0), (m, nzeta)));
        forward_subst(&neg_qpp, &mut x);
        for a in 0..m {
            s[(a, 0)] = qv[nzeta + a];
        }
        forward_subst(&neg_qpp, &mut s);
        // P = Q_ζζ + XᵀX, p = q_ζ + Xᵀs.
        p.copy_from(&q.view((0, 0), (nzeta, nzeta)));
        p.gemm_tr(1.0, &x, &x, 1.0);
        pv.copy_from(&qv.rows(0, nzeta));
        pv.gemv_tr(1.0, &x, &s.column(0), 1.0);
        // Symmetrise against rounding drift.
        for a in 0..nzeta {
            for b in 0..a {
                let avg = 0.5 * (p[(a, b)] + p[(b, a)]);
                p[(a, b)] = avg;
                p[(b, a)] = avg;
            }
        }
        let mut k = x.clone();
        backward_subst(&neg_qpp, &mut k);
        let mut kap = s.clone();
        backward_subst(&neg_qpp, &mut kap);
        feedback[i] = k;
        feedforward[i] = kap.column(0).into_owned();
    }
    let _ = nz;
    Ok(Riccati {
        feedback,
        feedforward,
        p0: p,
        p0_vec: pv,
        min_pivot,
    })
}

/// The forward pass of the linearised dynamics: the Newton step `δφᵢ = κᵢ + Kᵢδζᵢ` from
/// `δζ₀ = [0; δk]` (`dk = None`: δk = 0, the inner step).
pub fn forward(model: &Model, ric: &Riccati, dk: Option<&DVector<f64>>) -> Vec<DVector<f64>> {
    let layout = &model.layout;
    let (n, ny, nzeta, nz, nk) = (
        layout.n(),
        layout.ny(),
        layout.nzeta(),
        layout.nz(),
        layout.nk(),
    );
    let mut dz = DVector::zeros(nzeta);
    if let Some(dk) = dk {
        dz.rows_mut(nz, nk).copy_from(dk);
    }
    let mut next = DVector::zeros(nzeta);
    let mut dy = DVector::zeros(ny);
    let mut w = DVector::zeros(2 * n);
    let phi_start = layout.phi_start();
    let mut out = Vec::with_capacity(model.stages.len());
    for (i, st) in model.stages.iter().enumerate() {
        let mut dphi = ric.feedforward[i].clone();
        dphi.gemv(1.0, &ric.feedback[i], &dz, 1.0);
        for a in 0..phi_start {
            dy[a] = dz[layout.q_index(a)];
        }
        dy.rows_mut(phi_start, layout.m()).copy_from(&dphi);
        w.gemv(1.0, &st.yy, &dy, 0.0);
        pi_apply(st.kind, layout, &dz, &mut next);
        e_add(st.kind, layout, &w, &mut next);
        std::mem::swap(&mut dz, &mut next);
        out.push(dphi);
    }
    out
}
