//! Small dense kernels for the Riccati pass: `C ← α·op(A)·op(B) + β·C` through `matrixmultiply`
//! with strides, so transposes cost nothing (nalgebra's `gemm_tr` on dynamic matrices does not use
//! a blocked kernel); the smallest products by plain loops, below the size where packing pays.

use nalgebra::DMatrix;

/// Whether an operand is used as is or transposed.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Op {
    /// `A`.
    N,
    /// `Aᵀ`.
    T,
}

/// Products up to this many multiply–adds take plain loops: below it the blocked kernel's packing
/// costs more than the product (the Riccati sweep's matrices are 9 … 40 wide).
const SMALL: usize = 12 * 12 * 12;

/// `c ← alpha·op(a)·op(b) + beta·c` by dot products (small sizes).
#[allow(clippy::too_many_arguments)]
fn small_gemm(
    alpha: f64,
    a: &DMatrix<f64>,
    op_a: Op,
    b: &DMatrix<f64>,
    op_b: Op,
    beta: f64,
    c: &mut DMatrix<f64>,
    k: usize,
) {
    let a_at = |i: usize, p: usize| match op_a {
        Op::N => a[(i, p)],
        Op::T => a[(p, i)],
    };
    let b_at = |p: usize, j: usize| match op_b {
        Op::N => b[(p, j)],
        Op::T => b[(j, p)],
    };
    for j in 0..c.ncols() {
        for i in 0..c.nrows() {
            let mut sum = 0.0;
            for p in 0..k {
                sum += a_at(i, p) * b_at(p, j);
            }
            let old = if beta == 0.0 { 0.0 } else { beta * c[(i, j)] };
            c[(i, j)] = alpha * sum + old;
        }
    }
}

/// `c ← alpha·op(a)·op(b) + beta·c` (column-major nalgebra matrices).
pub fn gemm(
    alpha: f64,
    a: &DMatrix<f64>,
    op_a: Op,
    b: &DMatrix<f64>,
    op_b: Op,
    beta: f64,
    c: &mut DMatrix<f64>,
) {
    let (m, k) = match op_a {
        Op::N => (a.nrows(), a.ncols()),
        Op::T => (a.ncols(), a.nrows()),
    };
    let (kb, n) = match op_b {
        Op::N => (b.nrows(), b.ncols()),
        Op::T => (b.ncols(), b.nrows()),
    };
    assert_eq!(k, kb, "inner dimensions");
    assert_eq!((c.nrows(), c.ncols()), (m, n), "output shape");
    // Column-major: element (i, j) at i + j·ld. Transposing swaps the strides.
    let (rsa, csa) = match op_a {
        Op::N => (1, a.nrows() as isize),
        Op::T => (a.nrows() as isize, 1),
    };
    let (rsb, csb) = match op_b {
        Op::N => (1, b.nrows() as isize),
        Op::T => (b.nrows() as isize, 1),
    };
    let ldc = c.nrows() as isize;
    if m == 0 || n == 0 {
        return;
    }
    if m * n * k <= SMALL {
        small_gemm(alpha, a, op_a, b, op_b, beta, c, k);
        return;
    }
    // SAFETY: the pointers and strides describe exactly the matrices' storage (checked shapes
    // above); `c` does not alias `a` or `b` (distinct borrows).
    unsafe {
        matrixmultiply::dgemm(
            m,
            k,
            n,
            alpha,
            a.as_ptr(),
            rsa,
            csa,
            b.as_ptr(),
            rsb,
            csb,
            beta,
            c.as_mut_ptr(),
            1,
            ldc,
        );
    }
}
