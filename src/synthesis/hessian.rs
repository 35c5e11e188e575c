//! Matrix-free products with the exact Hessian `H = ∇²_φ J` (second-order adjoint), independent of
//! the Riccati recursion — the basis of the μ* estimate and of the tests that check the recursion.
//!
//! `H v`: forward tangent `δζ₀ = 0`, `δyᵢ = (δxᵢ, vᵢ)`, `δζᵢ₊₁ = Πδζᵢ + E Y_y δyᵢ`; backward
//! second-order adjoint `η_N = ∇²ℓ_N δx_N`, `tᵢ = Y_yᵀ Eᵀ ηᵢ₊₁ + Lᵢ δyᵢ`, `(Hv)ᵢ = (tᵢ)_φ`,
//! `ηᵢ = Πᵀηᵢ₊₁ + S_ζᵀ tᵢ`. Two sweeps, O(N).

use super::model::{Model, e_add, e_rows, e_transpose, pi_apply, pi_transpose};
use nalgebra::{DMatrix, DVector, DVectorView};

/// `H v` for a fault-direction `v` (one m-vector per stage). The model must be built without the
/// gains in its layout (the inner problem). [`HessianProducts`] is the same product over flat
/// vectors, without allocating per call (Lanczos' operator).
pub fn hessian_vector(model: &Model, v: &[DVector<f64>]) -> Vec<DVector<f64>> {
    let m = model.layout.m();
    let flat: Vec<f64> = v.iter().flat_map(|vi| vi.iter().copied()).collect();
    let mut out = vec![0.0; flat.len()];
    HessianProducts::new(model).apply(&flat, &mut out);
    (0..model.stages.len())
        .map(|i| DVector::from_column_slice(&out[i * m..(i + 1) * m]))
        .collect()
}

/// Repeated products `H v` with one model (the Lanczos operator of μ*(k)): the tangents of every
/// stage in one buffer kept between calls, and `v`, `H v` flat (stage after stage, m each). The
/// arithmetic is [`hessian_vector`]'s, operation for operation (the same nalgebra products on
/// views of the same numbers), so both give the same bits.
#[derive(Debug)]
pub struct HessianProducts<'a> {
    model: &'a Model,
    /// `δyᵢ` of every stage, ny each (the forward sweep's, read by the backward one).
    tangents: Vec<f64>,
}

impl<'a> HessianProducts<'a> {
    /// The products with `model` (built over `(x, φ)`).
    pub fn new(model: &'a Model) -> Self {
        let layout = &model.layout;
        assert!(!layout.with_k, "Hessian–vector products are over φ only");
        HessianProducts {
            model,
            tangents: vec![0.0; layout.ny() * model.stages.len()],
        }
    }

    /// `out = H v` for the flat fault direction `v` (m·N entries, as `out`).
    pub fn apply(&mut self, v: &[f64], out: &mut [f64]) {
        let model = self.model;
        let layout = &model.layout;
        let (n, ny, nzeta, m) = (layout.n(), layout.ny(), layout.nzeta(), layout.m());
        let phi_start = layout.phi_start();
        let steps = model.stages.len();
        assert_eq!(v.len(), m * steps, "one m-vector per stage");
        assert_eq!(out.len(), m * steps, "one m-vector per stage");
        let mut dz = DVector::zeros(nzeta);
        let mut next = DVector::zeros(nzeta);
        let mut w = DVector::zeros(2 * n);
        let used = e_rows(layout);
        let q_of = layout.q_indices();
        for (i, st) in model.stages.iter().enumerate() {
            let dy = &mut self.tangents[i * ny..(i + 1) * ny];
            // y = (x, φ): no gains between them in this layout (n = phi_start).
            dy[..n].copy_from_slice(&dz.as_slice()[..n]);
            dy[phi_start..].copy_from_slice(&v[i * m..(i + 1) * m]);
            w.rows_mut(0, used).gemv(
                1.0,
                &st.yy.rows(0, used),
                &DVectorView::from_slice(dy, ny),
                0.0,
            );
            pi_apply(st.kind, layout, &dz, &mut next);
            e_add(st.kind, layout, &w, &mut next);
            std::mem::swap(&mut dz, &mut next);
        }
        let mut eta = DVector::zeros(nzeta);
        let mut eta_x = DVector::zeros(n);
        eta_x.gemv(1.0, &model.terminal_hess, &dz.rows(0, n), 0.0);
        eta.rows_mut(0, n).copy_from(&eta_x);
        let mut et = DVector::zeros(2 * n);
        let mut t = DVector::zeros(ny);
        for i in (0..steps).rev() {
            let st = &model.stages[i];
            let dy = DVectorView::from_slice(&self.tangents[i * ny..(i + 1) * ny], ny);
            e_transpose(st.kind, layout, &eta, &mut et);
            t.gemv_tr(1.0, &st.yy, &et, 0.0);
            t.gemv(1.0, &st.lyy, &dy, 1.0);
            out[i * m..(i + 1) * m].copy_from_slice(&t.as_slice()[phi_start..phi_start + m]);
            pi_transpose(st.kind, layout, &eta, &mut next);
            for (&qa, &ta) in q_of.iter().zip(&t.as_slice()[..phi_start]) {
                next[qa] += ta;
            }
            std::mem::swap(&mut eta, &mut next);
        }
    }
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
