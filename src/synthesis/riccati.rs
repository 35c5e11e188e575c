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
//! With `X = L⁻¹Q_φζ` and `s = L⁻¹q_φ`, `P = Q_ζζ + XᵀX` and `p = q_ζ + Xᵀs`; `K = L⁻ᵀX` and
//! `κ = L⁻ᵀs` are kept factored ([`Riccati`]), so the sweep solves with `L` once per stage and
//! the forward pass with `Lᵀ` once per stage and vector.
//!
//! `Jᵀ P' J` is formed from its structure (Π is a sparse copy/weight map, `E` a selection), never as
//! a dense product: `ΠᵀP'Π` by row/column axpys, then `(ΠᵀP'E)Y_y` and `Y_yᵀ(EᵀP'E)Y_y` (without a
//! history Π = I and `E` selects x, so `(EᵀP'E)Y_y` is the x rows of `(P'E)Y_y`, taken as they
//! are). The cost per stage is O(nζ²·n); nothing of size N×N (or 6N×6N) is ever formed.
//!
//! Because the recursion is a block elimination of the reduced Hessian H in reverse stage order,
//! every `−Q_φφ` is positive definite iff H ≺ 0: the certificate is exact, and the forward
//! [`forward`] pass of the linearised dynamics returns the exact Newton step `−H⁻¹∇J`.

#![allow(clippy::needless_range_loop)] // index loops mirror the block formulas

use super::linalg::{Op, copy_rows, gemm, symmetrize};
use super::model::{Model, StageModel, e_add, e_rows, pi_apply};
use super::stage::Layout;
use crate::synthesis::game::{Hold, StageKind};
use nalgebra::{DMatrix, DVector};

/// The recursion failed at a stage: `−Q_φφ` (plus the regularisation) is not positive definite.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CertificateFailure {
    /// The stage whose φ-block is not negative definite.
    pub stage: usize,
}

/// The result of a successful backward pass. The feedback `Kᵢ = Lᵢ⁻ᵀXᵢ` and feed-forward
/// `κᵢ = Lᵢ⁻ᵀsᵢ` are kept factored, as the sweep forms them (`Xᵢ = Lᵢ⁻¹Q_φζ`, `sᵢ = Lᵢ⁻¹q_φ`):
/// [`forward`] applies them as `δφᵢ = Lᵢ⁻ᵀ(sᵢ + Xᵢδζᵢ)`, one triangular solve of a vector a stage,
/// instead of the sweep solving for all of `Kᵢ`'s columns.
#[derive(Debug, Clone)]
pub struct Riccati {
    /// `Lᵢ`: the Cholesky factor of `−Q_φφ + νI` (m × m, its lower triangle; the upper holds
    /// what the factorisation did not overwrite).
    pub factor: Vec<DMatrix<f64>>,
    /// `Xᵢ = Lᵢ⁻¹Q_φζ` (m × nζ).
    pub scaled_feedback: Vec<DMatrix<f64>>,
    /// `sᵢ = Lᵢ⁻¹q_φ` (m).
    pub scaled_feedforward: Vec<DVector<f64>>,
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
    if !layout.history {
        out.as_mut_slice().copy_from_slice(m.as_slice()); // Π = I on [x; k]
        return;
    }
    let n = layout.n();
    let c = kind.history_weights();
    let fill = kind.fills();
    let rows = m.nrows();
    let (mv, ov) = (m.as_slice(), out.as_mut_slice());
    let col = |j: usize| j * rows..(j + 1) * rows;
    for j in 0..n {
        let mx = &mv[col(j)];
        ov[col(j)].copy_from_slice(mx);
        for (slot, (weight, next)) in [(c[0], 2 * n + j), (c[1], 3 * n + j)]
            .into_iter()
            .enumerate()
        {
            let dst = &mut ov[col((slot + 1) * n + j)];
            for (r, d) in dst.iter_mut().enumerate() {
                *d = weight * mx[r] + if fill { 0.0 } else { mv[next * rows + r] };
            }
        }
        for (d, x) in ov[col(3 * n + j)].iter_mut().zip(mx) {
            *d = c[2] * x;
        }
    }
    let nz = layout.nz();
    for j in nz..nz + layout.nk() {
        ov[col(j)].copy_from_slice(&mv[col(j)]);
    }
}

/// `out = Πᵀ M` (rows of M combined as Πᵀ prescribes).
fn left_pi_t(kind: StageKind, layout: &Layout, m: &DMatrix<f64>, out: &mut DMatrix<f64>) {
    if !layout.history {
        out.as_mut_slice().copy_from_slice(m.as_slice());
        return;
    }
    let n = layout.n();
    let c = kind.history_weights();
    let fill = kind.fills();
    let nz = layout.nz();
    let rows = m.nrows();
    for (src, dst) in m
        .as_slice()
        .chunks_exact(rows)
        .zip(out.as_mut_slice().chunks_exact_mut(rows))
    {
        for r in 0..n {
            let mx = src[r];
            dst[r] = mx;
            dst[n + r] = c[0] * mx + if fill { 0.0 } else { src[2 * n + r] };
            dst[2 * n + r] = c[1] * mx + if fill { 0.0 } else { src[3 * n + r] };
            dst[3 * n + r] = c[2] * mx;
        }
        dst[nz..nz + layout.nk()].copy_from_slice(&src[nz..nz + layout.nk()]);
    }
}

/// In-place Cholesky `A = LLᵀ` of a small SPD matrix (lower triangle); `None` if not PD, else the
/// smallest pivot. Column by column over the column-major storage: `L[i, j] = (A[i, j] −
/// Σₖ L[i, k]·L[j, k]) / L[j, j]`, each sum over k ascending as the textbook row form takes it
/// (the rows of column j side by side, so the loop runs down contiguous columns).
fn cholesky_in_place(a: &mut DMatrix<f64>) -> Option<f64> {
    let m = a.nrows();
    let v = a.as_mut_slice();
    let mut min_pivot = f64::INFINITY;
    for j in 0..m {
        let (before, from_j) = v.split_at_mut(j * m);
        let column = &mut from_j[..m];
        let mut d = column[j];
        for k in 0..j {
            let x = before[k * m + j];
            d -= x * x;
        }
        if d.is_nan() || d <= 0.0 {
            return None;
        }
        min_pivot = min_pivot.min(d);
        let l = d.sqrt();
        column[j] = l;
        for k in 0..j {
            let lk = &before[k * m..(k + 1) * m];
            let ljk = lk[j];
            for (s, &lik) in column[j + 1..].iter_mut().zip(&lk[j + 1..]) {
                *s -= lik * ljk;
            }
        }
        for s in &mut column[j + 1..] {
            *s /= l;
        }
    }
    Some(min_pivot)
}

/// Solve `L X = B` (`lower`) or `Lᵀ X = B` in place, `L` lower triangular from
/// [`cholesky_in_place`]. Each column's recurrence is the textbook one, but for a multiplication
/// by the pivot's reciprocal where it divides (off the recurrence's chain of dependent
/// operations: a division's latency is several multiplications'); four columns run side by side,
/// so the loop is not bound by the latency of one running sum.
fn triangular_solve(l: &DMatrix<f64>, b: &mut [f64], lower: bool) {
    let m = l.nrows();
    if m == 0 {
        return;
    }
    let lv = l.as_slice();
    // L[(i, k)] for the forward solve, Lᵀ[(i, k)] = L[(k, i)] for the backward one.
    let at = |i: usize, k: usize| if lower { lv[k * m + i] } else { lv[i * m + k] };
    // Rows in the order the substitution needs them: down for L, up for Lᵀ.
    let row = |step: usize| if lower { step } else { m - 1 - step };
    let others = |i: usize| if lower { 0..i } else { i + 1..m };
    let mut blocks = b.chunks_exact_mut(4 * m);
    for block in &mut blocks {
        let (c0, rest) = block.split_at_mut(m);
        let (c1, rest) = rest.split_at_mut(m);
        let (c2, c3) = rest.split_at_mut(m);
        for i in (0..m).map(row) {
            let mut s = [c0[i], c1[i], c2[i], c3[i]];
            for k in others(i) {
                let lik = at(i, k);
                s[0] -= lik * c0[k];
                s[1] -= lik * c1[k];
                s[2] -= lik * c2[k];
                s[3] -= lik * c3[k];
            }
            let inverse = 1.0 / at(i, i);
            c0[i] = s[0] * inverse;
            c1[i] = s[1] * inverse;
            c2[i] = s[2] * inverse;
            c3[i] = s[3] * inverse;
        }
    }
    for col in blocks.into_remainder().chunks_exact_mut(m) {
        for i in (0..m).map(row) {
            let mut s = col[i];
            for k in others(i) {
                s -= at(i, k) * col[k];
            }
            col[i] = s * (1.0 / at(i, i));
        }
    }
}

/// Solve `L X = B` in place (L lower triangular from [`cholesky_in_place`]; `B`'s columns one
/// after another, as a column-major matrix or a vector stores them).
fn forward_subst(l: &DMatrix<f64>, b: &mut [f64]) {
    triangular_solve(l, b, true);
}

/// Solve `Lᵀ X = B` in place.
fn backward_subst(l: &DMatrix<f64>, b: &mut [f64]) {
    triangular_solve(l, b, false);
}

/// Reusable buffers of the backward pass.
struct Work {
    t1: DMatrix<f64>,
    ut: DMatrix<f64>,
    pn: DMatrix<f64>,
    u: DMatrix<f64>,
    v1: DMatrix<f64>,
    w: DMatrix<f64>,
    c: DMatrix<f64>,
    z: DMatrix<f64>,
    ywy: DMatrix<f64>,
    yy: DMatrix<f64>,
    et: DVector<f64>,
    t: DVector<f64>,
    pit: DVector<f64>,
    qphi: DVector<f64>,
    qpz: DMatrix<f64>,
    neg_qpp: DMatrix<f64>,
}

/// `E'` of a stage: the weights with which the outputs `Y` enter `ζ⁺`. Adams steps have
/// `G = g·f`, so their `Y` is `f` alone (n outputs) entering `x⁺` with weight g and `h₀⁺` (and
/// `h₁⁺`, `h₂⁺` when filled) with weight 1; RK4 steps keep `Y = [G; f]` (2n outputs) when the
/// layout has a history, and `Y = G` (n outputs, into `x⁺`) when it has none.
fn outputs(kind: StageKind, layout: &Layout) -> usize {
    match kind {
        StageKind::Rk4 { .. } if layout.history => 2 * layout.n(),
        _ => layout.n(),
    }
}

/// `out = M E'` (columns).
fn right_e(kind: StageKind, layout: &Layout, m: &DMatrix<f64>, out: &mut DMatrix<f64>) {
    let n = layout.n();
    let rows = m.nrows();
    match kind {
        StageKind::Adams { g, fill, .. } => {
            for j in 0..n {
                let (cx, ch0) = (m.column(j), m.column(n + j));
                let mut dst = out.column_mut(j);
                for r in 0..rows {
                    dst[r] = g * cx[r] + ch0[r];
                }
                if fill {
                    let (c1, c2) = (m.column(2 * n + j), m.column(3 * n + j));
                    for r in 0..rows {
                        dst[r] += c1[r] + c2[r];
                    }
                }
            }
        }
        StageKind::Rk4 { .. } => {
            // The first columns, contiguous in both.
            let len = rows * outputs(kind, layout);
            out.as_mut_slice()[..len].copy_from_slice(&m.as_slice()[..len]);
        }
    }
}

/// `out = E'ᵀ v`.
fn e_t_vec(kind: StageKind, layout: &Layout, v: &DVector<f64>, out: &mut DVector<f64>) {
    let n = layout.n();
    match kind {
        StageKind::Adams { g, fill, .. } => {
            for j in 0..n {
                out[j] = g * v[j]
                    + v[n + j]
                    + if fill {
                        v[2 * n + j] + v[3 * n + j]
                    } else {
                        0.0
                    };
            }
        }
        StageKind::Rk4 { .. } => {
            for j in 0..outputs(kind, layout) {
                out[j] = v[j];
            }
        }
    }
}

/// The backward pass with regularisation `ν ≥ 0` (`Q_φφ − νI`; ν = 0 is the exact Newton step and
/// the certificate).
pub fn backward(model: &Model, nu: f64) -> Result<Riccati, CertificateFailure> {
    let steps = model.stages.len();
    let mut sweep = BackwardSweep::new(
        &model.layout,
        &model.terminal_hess,
        &model.terminal_grad,
        steps,
        nu,
    );
    for i in (0..steps).rev() {
        sweep.step(i, &model.stages[i])?;
    }
    Ok(sweep.finish())
}

/// The backward pass one stage at a time, from the last stage down to the first: [`backward`]
/// runs it over a built model, [`super::model::BuildPoint::with_backward`] behind the model's build
/// (stage i's step needs only stage i's model). The same arithmetic either way.
pub struct BackwardSweep {
    layout: Layout,
    nu: f64,
    p: DMatrix<f64>,
    pv: DVector<f64>,
    qmap: Vec<usize>,
    work_adams: Work,
    work_rk4: Work,
    factor: Vec<DMatrix<f64>>,
    scaled_feedback: Vec<DMatrix<f64>>,
    scaled_feedforward: Vec<DVector<f64>>,
    min_pivot: f64,
    /// The stage the next [`step`](Self::step) takes (one past it).
    next: usize,
}

impl BackwardSweep {
    /// A sweep of `steps` stages in `layout` from the terminal cost's Hessian and gradient on x,
    /// with regularisation `nu`.
    pub fn new(
        layout: &Layout,
        terminal_hess: &DMatrix<f64>,
        terminal_grad: &DVector<f64>,
        steps: usize,
        nu: f64,
    ) -> Self {
        let (n, ny, m, nzeta) = (layout.n(), layout.ny(), layout.m(), layout.nzeta());
        let mut p = DMatrix::zeros(nzeta, nzeta);
        // Symmetric to the bit, as every later P is (a weight within the configuration's 1e-12
        // of symmetric is averaged with its transpose).
        p.view_mut((0, 0), (n, n))
            .copy_from(&((terminal_hess + terminal_hess.transpose()) * 0.5));
        let mut pv = DVector::zeros(nzeta);
        pv.rows_mut(0, n).copy_from(terminal_grad);
        let alloc = |no: usize| Work {
            t1: DMatrix::zeros(nzeta, nzeta),
            ut: DMatrix::zeros(no, nzeta),
            pn: DMatrix::zeros(nzeta, nzeta),
            u: DMatrix::zeros(nzeta, no),
            v1: DMatrix::zeros(nzeta, no),
            w: DMatrix::zeros(no, no),
            c: DMatrix::zeros(nzeta, ny),
            z: DMatrix::zeros(no, ny),
            ywy: DMatrix::zeros(ny, ny),
            yy: DMatrix::zeros(no, ny),
            et: DVector::zeros(no),
            t: DVector::zeros(ny),
            pit: DVector::zeros(nzeta),
            qphi: DVector::zeros(m),
            qpz: DMatrix::zeros(m, nzeta),
            neg_qpp: DMatrix::zeros(m, m),
        };
        BackwardSweep {
            layout: layout.clone(),
            nu,
            p,
            pv,
            qmap: layout.q_indices(),
            work_adams: alloc(n),
            work_rk4: alloc(outputs(StageKind::rk4(Hold::Continuous), layout)),
            factor: vec![DMatrix::zeros(0, 0); steps],
            scaled_feedback: vec![DMatrix::zeros(0, 0); steps],
            scaled_feedforward: vec![DVector::zeros(0); steps],
            min_pivot: f64::INFINITY,
            next: steps,
        }
    }

    /// Stage `i`'s step (the stages come in descending order, each once).
    pub fn step(&mut self, i: usize, st: &StageModel) -> Result<(), CertificateFailure> {
        assert_eq!(
            i + 1,
            self.next,
            "the backward sweep takes the stages in descending order"
        );
        self.next = i;
        let layout = &self.layout;
        let (n, m, nzeta, ny) = (layout.n(), layout.m(), layout.nzeta(), layout.ny());
        let phi_start = layout.phi_start();
        let (p, pv, qmap, nu) = (&mut self.p, &mut self.pv, &self.qmap, self.nu);
        let kind = st.kind;
        let wk = match kind {
            StageKind::Adams { .. } => &mut self.work_adams,
            StageKind::Rk4 { .. } => &mut self.work_rk4,
        };
        let no = outputs(kind, layout);
        // Y_y: f's Jacobian (Adams), [G; f]'s (RK4 with a history) or G's (RK4 without).
        match kind {
            StageKind::Adams { .. } => copy_rows(&st.yy, n..2 * n, &mut wk.yy),
            StageKind::Rk4 { .. } => copy_rows(&st.yy, 0..no, &mut wk.yy),
        }
        // U = P'E', V1 = ΠᵀU; C = V1·Y_y.
        right_e(kind, layout, p, &mut wk.u);
        left_pi_t(kind, layout, &wk.u, &mut wk.v1);
        gemm(1.0, &wk.v1, Op::N, &wk.yy, Op::N, 0.0, &mut wk.c);
        // Z = W·Y_y with W = E'ᵀP'E'.
        if layout.history {
            wk.u.transpose_to(&mut wk.ut);
            right_e(kind, layout, &wk.ut, &mut wk.w);
            gemm(1.0, &wk.w, Op::N, &wk.yy, Op::N, 0.0, &mut wk.z);
        } else {
            // Without a history Π = I and E' selects x: V1 = P'[:, x] and W = P'[x, x], so Z is
            // C's x rows (P' is symmetric to the bit, and each entry is the same sum).
            copy_rows(&wk.c, 0..no, &mut wk.z);
        }
        // YWY = Y_yᵀ W Y_y + L.
        gemm(1.0, &wk.yy, Op::T, &wk.z, Op::N, 0.0, &mut wk.ywy);
        for (y, l) in wk.ywy.as_mut_slice().iter_mut().zip(st.lyy.as_slice()) {
            *y += l;
        }
        // Linear terms: t = Y_yᵀE'ᵀp' + ∇ℓ, q_ζ = Πᵀp' + S_ζᵀt, q_φ = t_φ.
        e_t_vec(kind, layout, pv, &mut wk.et);
        wk.t.gemv_tr(1.0, &wk.yy, &wk.et, 0.0);
        for (t, l) in wk.t.as_mut_slice().iter_mut().zip(st.ly.as_slice()) {
            *t += l;
        }
        super::model::pi_transpose(kind, layout, pv, &mut wk.pit);
        for (&qa, &ta) in qmap.iter().zip(&wk.t.as_slice()[..phi_start]) {
            wk.pit[qa] += ta;
        }
        wk.qphi
            .as_mut_slice()
            .copy_from_slice(&wk.t.as_slice()[phi_start..phi_start + m]);
        // Q_φζ = C_φᵀ + YWY[φ, ζ-inputs]; Q_φφ = YWY[φ, φ].
        {
            let (cv, yv) = (wk.c.as_slice(), wk.ywy.as_slice());
            let qpz = wk.qpz.as_mut_slice();
            for b in 0..m {
                let cb = &cv[(phi_start + b) * nzeta..(phi_start + b + 1) * nzeta];
                for (r, &c) in cb.iter().enumerate() {
                    qpz[r * m + b] = c;
                }
                for (a, &qa) in qmap.iter().enumerate() {
                    qpz[qa * m + b] += yv[a * ny + phi_start + b];
                }
            }
        }
        // Certificate: Cholesky of −Q_φφ + νI.
        {
            let yv = wk.ywy.as_slice();
            let neg = wk.neg_qpp.as_mut_slice();
            for b in 0..m {
                let yb =
                    &yv[(phi_start + b) * ny + phi_start..(phi_start + b) * ny + phi_start + m];
                for (d, &y) in neg[b * m..(b + 1) * m].iter_mut().zip(yb) {
                    *d = -y;
                }
                neg[b * m + b] += nu;
            }
        }
        let pivot = cholesky_in_place(&mut wk.neg_qpp).ok_or(CertificateFailure { stage: i })?;
        self.min_pivot = self.min_pivot.min(pivot);
        // P = ΠᵀP'Π + S C + Cᵀ Sᵀ + S YWY Sᵀ + XᵀX with X = L⁻¹ Q_φζ.
        right_pi(kind, layout, p, &mut wk.t1);
        left_pi_t(kind, layout, &wk.t1, &mut wk.pn);
        {
            let (cv, yv) = (wk.c.as_slice(), wk.ywy.as_slice());
            let pn = wk.pn.as_mut_slice();
            for (b, &qb) in qmap.iter().enumerate() {
                let cb = &cv[b * nzeta..(b + 1) * nzeta];
                for (r, &c) in cb.iter().enumerate() {
                    pn[qb * nzeta + r] += c;
                    pn[r * nzeta + qb] += c;
                }
                for (a, &qa) in qmap.iter().enumerate() {
                    pn[qb * nzeta + qa] += yv[b * ny + a];
                }
            }
        }
        let mut x = wk.qpz.clone();
        forward_subst(&wk.neg_qpp, x.as_mut_slice());
        let mut s = wk.qphi.clone();
        forward_subst(&wk.neg_qpp, s.as_mut_slice());
        gemm(1.0, &x, Op::T, &x, Op::N, 1.0, &mut wk.pn);
        pv.as_mut_slice().copy_from_slice(wk.pit.as_slice());
        pv.gemv_tr(1.0, &x, &s, 1.0);
        // Symmetrise against rounding drift.
        symmetrize(&mut wk.pn);
        std::mem::swap(p, &mut wk.pn);
        self.factor[i] = wk.neg_qpp.clone();
        self.scaled_feedback[i] = x;
        self.scaled_feedforward[i] = s;
        Ok(())
    }

    /// The result, once every stage has taken its step.
    pub fn finish(self) -> Riccati {
        assert_eq!(self.next, 0, "the backward sweep finishes after stage 0");
        Riccati {
            factor: self.factor,
            scaled_feedback: self.scaled_feedback,
            scaled_feedforward: self.scaled_feedforward,
            p0: self.p,
            p0_vec: self.pv,
            min_pivot: self.min_pivot,
        }
    }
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
    let used = e_rows(layout);
    let q_of = layout.q_indices();
    let mut out = Vec::with_capacity(model.stages.len());
    for (i, st) in model.stages.iter().enumerate() {
        // δφ = L⁻ᵀ(s + X δζ) = κ + K δζ.
        let mut dphi = ric.scaled_feedforward[i].clone();
        dphi.gemv(1.0, &ric.scaled_feedback[i], &dz, 1.0);
        backward_subst(&ric.factor[i], dphi.as_mut_slice());
        for (d, &qa) in dy.as_mut_slice()[..phi_start].iter_mut().zip(&q_of) {
            *d = dz[qa];
        }
        dy.rows_mut(phi_start, layout.m()).copy_from(&dphi);
        w.rows_mut(0, used)
            .gemv(1.0, &st.yy.rows(0, used), &dy, 0.0);
        pi_apply(st.kind, layout, &dz, &mut next);
        e_add(st.kind, layout, &w, &mut next);
        std::mem::swap(&mut dz, &mut next);
        out.push(dphi);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::cholesky_in_place;
    use nalgebra::DMatrix;

    /// The textbook row form of the factorisation (each entry's sum over k ascending), the
    /// order the column form must reproduce.
    fn row_form(a: &DMatrix<f64>) -> Option<(DMatrix<f64>, f64)> {
        let m = a.nrows();
        let mut l = a.clone();
        let mut min_pivot = f64::INFINITY;
        for j in 0..m {
            let mut d = l[(j, j)];
            for k in 0..j {
                d -= l[(j, k)] * l[(j, k)];
            }
            if d.is_nan() || d <= 0.0 {
                return None;
            }
            min_pivot = min_pivot.min(d);
            let pivot = d.sqrt();
            l[(j, j)] = pivot;
            for i in j + 1..m {
                let mut s = l[(i, j)];
                for k in 0..j {
                    s -= l[(i, k)] * l[(j, k)];
                }
                l[(i, j)] = s / pivot;
            }
        }
        Some((l, min_pivot))
    }

    /// `B Bᵀ + shift·I` from a deterministic `B` with entries of both signs.
    fn spd(m: usize, shift: f64, seed: u64) -> DMatrix<f64> {
        let mut state = seed.wrapping_mul(6364136223846793005).wrapping_add(1);
        let b = DMatrix::from_fn(m, m, |_, _| {
            state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (state >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        });
        &b * b.transpose() + DMatrix::identity(m, m) * shift
    }

    #[test]
    fn the_column_form_gives_the_row_forms_factor_and_pivot_to_the_bit() {
        for (seed, m) in [1, 2, 3, 6, 9, 14, 21].into_iter().enumerate() {
            let a = spd(m, 1e-3, seed as u64);
            let (expected, expected_pivot) = row_form(&a).expect("positive definite");
            let mut l = a.clone();
            let pivot = cholesky_in_place(&mut l).expect("positive definite");
            assert_eq!(pivot.to_bits(), expected_pivot.to_bits(), "m = {m}");
            for j in 0..m {
                for i in j..m {
                    assert_eq!(
                        l[(i, j)].to_bits(),
                        expected[(i, j)].to_bits(),
                        "m = {m}, ({i}, {j})"
                    );
                }
            }
            // And it is the factor nalgebra's own Cholesky finds, to rounding.
            let reference = a.clone().cholesky().expect("positive definite").l();
            for j in 0..m {
                for i in j..m {
                    let scale = reference[(j, j)].abs();
                    assert!(
                        (l[(i, j)] - reference[(i, j)]).abs() <= 1e-12 * scale,
                        "m = {m}, ({i}, {j})"
                    );
                }
            }
        }
    }

    #[test]
    fn an_indefinite_matrix_has_no_factor() {
        for m in [1, 4, 9] {
            let mut a = spd(m, 1e-3, 7);
            a[(m - 1, m - 1)] = -1.0;
            assert!(row_form(&a).is_none());
            assert!(cholesky_in_place(&mut a.clone()).is_none(), "m = {m}");
        }
    }
}
