//! Small dense kernels for the Riccati pass and the RK4 chain: `C ← α·op(A)·op(B) + β·C` over
//! column-major matrices or blocks of them, by `nano-gemm`'s kernels for small matrices (no
//! packing, the output block in registers, AVX-512 / AVX2 / NEON chosen at run time). At the
//! stage's sizes (outputs 9 … 45 wide, depth 6 … 36) they took a third to two thirds of
//! `matrixmultiply`'s time and a fifth of plain loops' (docs/benchmarks.md).
//!
//! Every element is `α·(Σₚ op(A)[i, p]·op(B)[p, j]) + β·C[i, j]`, its sum taken in ascending `p`
//! from zero (by fused multiply–adds where the CPU has them), and `C` is not read when β = 0. No
//! sum is split across threads or blocks, so the numbers do not depend on the thread count.

use nalgebra::{DMatrix, DMatrixView, DMatrixViewMut};
use std::mem::MaybeUninit;
use std::ops::Range;

/// Whether an operand is used as is or transposed.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Op {
    /// `A`.
    N,
    /// `Aᵀ`.
    T,
}

/// Elements of a transposed left operand copied on the stack (larger ones take one heap buffer):
/// the kernels read the left operand by columns.
const STACK: usize = 1024;

/// `c ← alpha·op(a)·op(b) + beta·c` over column-major matrices or blocks of them (`&m`,
/// `m.view(..)`, `m.columns(..)`, `m.rows(..)`, and their `_mut` forms for `c`).
pub fn gemm<'a, 'b, 'c>(
    alpha: f64,
    a: impl Into<DMatrixView<'a, f64>>,
    op_a: Op,
    b: impl Into<DMatrixView<'b, f64>>,
    op_b: Op,
    beta: f64,
    c: impl Into<DMatrixViewMut<'c, f64>>,
) {
    let (a, b, mut c) = (a.into(), b.into(), c.into());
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
    if m == 0 || n == 0 {
        return;
    }
    if k == 0 {
        // An empty sum: `c ← beta·c` (and not read when β = 0).
        if beta == 0.0 {
            c.fill(0.0);
        } else {
            c *= beta;
        }
        return;
    }
    // Column-major: element (i, j) at i + j·ld, ld the column stride (the row stride is 1).
    let ldb = b.strides().1 as isize;
    let (rsb, csb) = match op_b {
        Op::N => (1, ldb),
        Op::T => (ldb, 1),
    };
    // The kernels take the left operand by columns: op(a) = aᵀ is copied so (m × k, column-major),
    // into a buffer of which only the copied elements are written (and read).
    let mut stack = [MaybeUninit::<f64>::uninit(); STACK];
    let mut heap = Vec::new();
    let (lhs, ldl) = match op_a {
        Op::N => (a.as_ptr(), a.strides().1 as isize),
        Op::T => {
            let packed = if m * k <= STACK {
                &mut stack[..m * k]
            } else {
                heap.resize(m * k, MaybeUninit::uninit());
                &mut heap[..]
            };
            // Column i of a (k long, contiguous) is row i of aᵀ. Slices, not nalgebra's
            // element iterators: at these sizes their per-element bookkeeping cost more than
            // the product (2.4 % of the engineering benchmark's instructions).
            for i in 0..m {
                let column = a.column(i);
                for (p, &x) in column.as_slice().iter().enumerate() {
                    packed[p * m + i] = MaybeUninit::new(x);
                }
            }
            (packed.as_ptr().cast::<f64>(), m as isize)
        }
    };
    let ldc = c.strides().1 as isize;
    let plan = nano_gemm::Plan::new_colmajor_lhs_and_dst_f64(m, n, k);
    // SAFETY: the pointers and strides describe exactly the operands' storage (the shapes are
    // checked above; `lhs` is `a` or the copy of its transpose, every element of which the loop
    // above wrote, alive until the call returns);
    // `c` does not alias `a`, `b` or the copy (a mutable view beside shared ones). nano-gemm's
    // `dst = α'·dst + β'·lhs·rhs` takes α' = beta, β' = alpha, and does not read `dst` when
    // α' = 0.
    unsafe {
        plan.execute_unchecked(
            m,
            n,
            k,
            c.as_mut_ptr(),
            1,
            ldc,
            lhs,
            1,
            ldl,
            b.as_ptr(),
            rsb,
            csb,
            beta,
            alpha,
            false,
            false,
        );
    }
}

/// `dst = src[rows, ..]` for column-major matrices of the same number of columns: one slice copy
/// a column (nalgebra's `copy_from` on a row view goes element by element).
pub fn copy_rows(src: &DMatrix<f64>, rows: Range<usize>, dst: &mut DMatrix<f64>) {
    let (sr, dr) = (src.nrows(), dst.nrows());
    debug_assert_eq!(rows.len(), dr);
    if dr == 0 {
        return;
    }
    for (s, d) in src
        .as_slice()
        .chunks_exact(sr)
        .zip(dst.as_mut_slice().chunks_exact_mut(dr))
    {
        d.copy_from_slice(&s[rows.clone()]);
    }
}

/// `src[rows, ..]` as a new matrix, one slice copy a column (`rows(..).into_owned()` goes
/// through nalgebra's element iterator).
pub fn rows_copied(src: &DMatrix<f64>, rows: Range<usize>) -> DMatrix<f64> {
    let count = rows.len();
    let mut data = Vec::with_capacity(count * src.ncols());
    for column in src.as_slice().chunks_exact(src.nrows().max(1)) {
        data.extend_from_slice(&column[rows.clone()]);
    }
    DMatrix::from_vec(count, src.ncols(), data)
}

/// Make a square matrix symmetric to the bit: each pair of mirrored entries takes their mean
/// (the products that fill a symmetric matrix round its two triangles differently).
pub fn symmetrize(m: &mut DMatrix<f64>) {
    let size = m.nrows();
    debug_assert_eq!(size, m.ncols(), "a square matrix");
    let v = m.as_mut_slice();
    for a in 0..size {
        let (before, from_a) = v.split_at_mut(a * size);
        let column_a = &mut from_a[..a];
        // Column a's rows b < a against row a of the columns b < a.
        for (upper, column_b) in column_a.iter_mut().zip(before.chunks_exact_mut(size)) {
            let mean = 0.5 * (*upper + column_b[a]);
            *upper = mean;
            column_b[a] = mean;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A deterministic matrix with entries of both signs over several magnitudes.
    fn sample(rows: usize, cols: usize, seed: u64) -> DMatrix<f64> {
        let mut state = seed
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        DMatrix::from_fn(rows, cols, |_, _| {
            state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            let unit = (state >> 11) as f64 / (1u64 << 53) as f64 - 0.5;
            unit * 10f64.powi((state % 5) as i32 - 2)
        })
    }

    /// Every operand form, at the stage's sizes, a transpose larger than the stack copy, and an
    /// empty depth, against nalgebra's product.
    #[test]
    fn gemm_matches_nalgebra_for_every_operand_form_and_size() {
        let shapes = [
            (1, 1, 1),
            (3, 5, 2),
            (9, 18, 9),
            (7, 4, 13),
            (18, 27, 9),
            (36, 36, 6),
            (70, 3, 5),
            (40, 5, 30),
            (4, 6, 0),
        ];
        for (seed, &(m, n, k)) in shapes.iter().enumerate() {
            let seed = seed as u64;
            for op_a in [Op::N, Op::T] {
                for op_b in [Op::N, Op::T] {
                    let a = match op_a {
                        Op::N => sample(m, k, seed),
                        Op::T => sample(k, m, seed),
                    };
                    let b = match op_b {
                        Op::N => sample(k, n, 100 + seed),
                        Op::T => sample(n, k, 100 + seed),
                    };
                    let c0 = sample(m, n, 200 + seed);
                    let oa = if op_a == Op::N {
                        a.clone()
                    } else {
                        a.transpose()
                    };
                    let ob = if op_b == Op::N {
                        b.clone()
                    } else {
                        b.transpose()
                    };
                    for (alpha, beta) in [(1.0, 0.0), (-0.5, 1.0), (2.0, -3.0)] {
                        let mut c = c0.clone();
                        gemm(alpha, &a, op_a, &b, op_b, beta, &mut c);
                        let want = &oa * &ob * alpha + &c0 * beta;
                        let scale =
                            (oa.abs() * ob.abs()).max() * alpha.abs() + c0.abs().max() * beta.abs();
                        let err = (&c - &want).abs().max();
                        assert!(
                            err <= 1e-14 * scale,
                            "{m}×{n}×{k} {op_a:?}{op_b:?} α={alpha} β={beta}: error {err:e} of {scale:e}"
                        );
                    }
                }
            }
        }
    }

    /// Blocks of larger matrices (column stride above the row count) give the same products as
    /// copies of them, for every operand form at several sizes, with `c` a block too (the
    /// elements around it untouched).
    #[test]
    fn gemm_of_blocks_equals_gemm_of_their_copies() {
        for (seed, &(m, n, k)) in [(3, 5, 2), (9, 15, 6), (15, 21, 6), (20, 18, 9)]
            .iter()
            .enumerate()
        {
            let seed = seed as u64;
            for op_a in [Op::N, Op::T] {
                for op_b in [Op::N, Op::T] {
                    let (ra, ca) = if op_a == Op::N { (m, k) } else { (k, m) };
                    let (rb, cb) = if op_b == Op::N { (k, n) } else { (n, k) };
                    let big_a = sample(ra + 3, ca + 2, seed);
                    let big_b = sample(rb + 1, cb + 4, 100 + seed);
                    let big_c = sample(m + 2, n + 3, 200 + seed);
                    let (a, b) = (big_a.view((2, 1), (ra, ca)), big_b.view((1, 3), (rb, cb)));
                    let mut want = big_c.view((1, 2), (m, n)).into_owned();
                    gemm(
                        -0.5,
                        &a.into_owned(),
                        op_a,
                        &b.into_owned(),
                        op_b,
                        1.5,
                        &mut want,
                    );
                    let mut c = big_c.clone();
                    gemm(-0.5, a, op_a, b, op_b, 1.5, c.view_mut((1, 2), (m, n)));
                    assert_eq!(c.view((1, 2), (m, n)), want, "{m}×{n}×{k} {op_a:?}{op_b:?}");
                    let mut outside = c.clone();
                    outside.view_mut((1, 2), (m, n)).fill(0.0);
                    let mut before = big_c.clone();
                    before.view_mut((1, 2), (m, n)).fill(0.0);
                    assert_eq!(outside, before, "elements outside the block");
                }
            }
        }
    }

    /// Sums run in ascending p from zero, and β = 0 ignores what `c` held: in ascending order
    /// `1 + 1e16` rounds the 1 away and the row sums to 0 (descending: to 1).
    #[test]
    fn gemm_sums_in_ascending_order_and_zero_beta_overwrites() {
        let a = DMatrix::from_row_slice(2, 3, &[1.0, 1e16, -1e16, 2.0, 3.0, 4.0]);
        let ones = DMatrix::from_element(3, 1, 1.0);
        let mut c = DMatrix::from_element(2, 1, f64::NAN);
        gemm(1.0, &a, Op::N, &ones, Op::N, 0.0, &mut c);
        assert_eq!(c[(0, 0)], 0.0);
        assert_eq!(c[(1, 0)], 9.0);
        let mut ct = DMatrix::from_element(2, 1, f64::NAN);
        gemm(1.0, &a.transpose(), Op::T, &ones, Op::N, 0.0, &mut ct);
        assert_eq!(ct, c);
    }

    /// `β = 1` adds the product's own sum to `C`, as `β = 0` then an addition would: the RK4
    /// chain's `M·P` puts `M`'s selected columns in `C` first and relies on it.
    #[test]
    fn gemm_adding_to_c_equals_the_product_then_the_addition_to_the_bit() {
        for (seed, &(m, n, k)) in [(9, 18, 6), (15, 27, 6), (3, 4, 1), (36, 9, 36)]
            .iter()
            .enumerate()
        {
            let seed = seed as u64;
            let (a, b, c0) = (
                sample(m, k, seed),
                sample(k, n, 50 + seed),
                sample(m, n, 90 + seed),
            );
            let mut added = c0.clone();
            gemm(1.0, &a, Op::N, &b, Op::N, 1.0, &mut added);
            let mut product = DMatrix::zeros(m, n);
            gemm(1.0, &a, Op::N, &b, Op::N, 0.0, &mut product);
            let then_added = &product + &c0;
            let bits = |x: &DMatrix<f64>| x.iter().map(|v| v.to_bits()).collect::<Vec<_>>();
            assert_eq!(bits(&added), bits(&then_added), "{m}×{n}×{k}");
        }
    }

    /// Row blocks copied by slices equal nalgebra's row views, copied or written into a matrix.
    #[test]
    fn row_copies_equal_nalgebras_row_views() {
        let src = sample(11, 7, 3);
        for rows in [0..11, 2..5, 10..11, 4..4] {
            let want = src.rows(rows.start, rows.len()).into_owned();
            assert_eq!(rows_copied(&src, rows.clone()), want, "{rows:?}");
            let mut dst = DMatrix::from_element(rows.len(), 7, f64::NAN);
            copy_rows(&src, rows.clone(), &mut dst);
            assert_eq!(dst, want, "{rows:?}");
        }
    }
}
