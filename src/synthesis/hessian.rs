//! Matrix-free products with the exact Hessian `H = ∇²_φ J` (second-order adjoint), independent of
//! the Riccati recursion — the basis of the μ* estimate and of the tests that check the recursion.
//!
//! `H v`: forward tangent `δζ₀ = 0`, `δyᵢ = (δxᵢ, vᵢ)`, `δζᵢ₊₁ = Πδζᵢ + E Y_y δyᵢ`; backward
//! second-order adjoint `η_N = ∇²ℓ_N δx_N`, `tᵢ = Y_yᵀ Eᵀ ηᵢ₊₁ + Lᵢ δyᵢ`, `(Hv)ᵢ = (tᵢ)_φ`,
//! `ηᵢ = Πᵀηᵢ₊₁ + S_ζᵀ tᵢ`. Two sweeps, O(N).

use super::model::{Model, e_add, e_transpose, pi_apply, pi_transpose};
use nalgebra::{DMatrix, DVector};

/// `H v` for a fault-direction `v` (one m-vector per stage). The model must be built without the
/// gains in its layout (the inner problem).
pub fn hessian_vector(model: &Model, v: &[DVector<f64>]) -> Vec<DVector<f64>> {
    let layout = &model.layout;
    assert!(!layout.with_k, "Hessian–vector products are over φ only");
    let (n, ny, nzeta, m) = (layout.n(), layout.ny(), layout.nzeta(), layout.m());
    let phi_start = layout.phi_start();
    let steps = model.stages.len();
    let mut dz = DVector::zeros(nzeta);
    let mut next = DVector::zeros(nzeta);
    let mut w = DVector::zeros(2 * n);
    let mut dys = Vec::with_capacity(steps);
    for (i, st) in model.stages.iter().enumerate() {
        let mut dy = DVector::zeros(ny);
        dy.rows_mut(0, n).copy_from(&dz.rows(0, n));
        dy.rows_mut(phi_start, m).copy_from(&v[i]);
        w.gemv(1.0, &st.yy, &dy, 0.0);
        pi_apply(st.kind, layout, &dz, &mut next);
        e_add(st.kind, layout, &w, &mut next);
        std::mem::swap(&mut dz, &mut next);
        dys.push(dy);
    }
    let mut eta = DVector::zeros(nzeta);
    let mut eta_x = DVector::zeros(n);
    eta_x.gemv(1.0, &model.terminal_hess, &dz.rows(0, n), 0.0);
    eta.rows_mut(0, n).copy_from(&eta_x);
    let mut et = DVector::zeros(2 * n);
    let mut t = DVector::zeros(ny);
    let mut out = vec![DVector::zeros(m); steps];
    for i in (0..steps).rev() {
        let st = &model.stages[i];
        e_transpose(st.kind, layout, &eta, &mut et);
        t.gemv_tr(1.0, &st.yy, &et, 0.0);
        t.gemv(1.0, &st.lyy, &dys[i], 1.0);
        out[i].copy_from(&t.rows(phi_start, m));
        pi_transpose(st.kind, layout, &eta, &mut next);
        for a in 0..phi_start {
            next[layout.q_index(a)] += t[a];
        }
        std::mem::swap(&mut eta, &mut next);
    }
    out
}

/// The dense Hessian `∇²_φ J` (mN × mN) from mN Hessian–vector products: for tests at small N.
pub fn dense_hessian(model: &Model) -> DMatrix<f64> {
    let m = model.layout.m();
    let steps = model.stages.len();
    let dim = m * steps;
    let mut h = DMatrix::zeros(dim, dim);
    let mut e = vec![DVector::zeros(m); steps];
    for col in 0..dim {
        e[col / m][col % m] = 1.0;
        let hv = hessian_vector(model, &e);
        for (i, hi) in hv.iter().enumerate() {
            h.view_mut((i * m, col), (m, 1)).copy_from(hi);
        }
        e[col / m][col % m] = 0.0;
    }
    h
}
