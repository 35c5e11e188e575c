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

/// `c ← alpha·op(a)·op(b) + beta·c` for small sizes, over the column-major slices. Every element
/// is `alpha·(Σₚ op(a)[i, p]·op(b)[p, j]) + beta·c[i, j]` with its sum taken in ascending `p` from
/// zero (and `beta·c` left out when β = 0), the textbook triple loop's operations in its order:
/// with `op(a) = a` a column of `c` is summed as a whole by axpys down `a`'s columns; with
/// `op(a) = aᵀ` each element is a dot product of two columns, four side by side.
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
    let m = c.nrows();
    let (av, bv) = (a.as_slice(), b.as_slice());
    let (lda, ldb) = (a.nrows(), b.nrows());
    // op(b)[p, j]
    let b_at = |p: usize, j: usize| match op_b {
        Op::N => bv[j * ldb + p],
        Op::T => bv[p * ldb + j],
    };
    let finish = |sum: f64, old: f64| {
        let old = if beta == 0.0 { 0.0 } else { beta * old };
        alpha * sum + old
    };
    match op_a {
        Op::N => {
            let mut sums = [0.0; SUMS];
            let mut heap = Vec::new();
            let sums: &mut [f64] = if m <= SUMS {
                &mut sums[..m]
            } else {
                heap.resize(m, 0.0);
                &mut heap
            };
            for (j, cj) in c.as_mut_slice().chunks_exact_mut(m).enumerate() {
                sums.fill(0.0);
                for (p, ap) in av.chunks_exact(lda).take(k).enumerate() {
                    let bpj = b_at(p, j);
                    for (s, &aip) in sums.iter_mut().zip(ap) {
                        *s += aip * bpj;
                    }
                }
                for (ci, &s) in cj.iter_mut().zip(sums.iter()) {
                    *ci = finish(s, *ci);
                }
            }
        }
        Op::T => {
            // op(a)[i, p] = a[p, i]: column i of a.
            let column = |i: usize| &av[i * lda..i * lda + k];
            for (j, cj) in c.as_mut_slice().chunks_exact_mut(m).enumerate() {
                let mut quads = cj.chunks_exact_mut(4);
                for (q, out) in (&mut quads).enumerate() {
                    let i = 4 * q;
                    let (a0, a1, a2, a3) = (column(i), column(i + 1), column(i + 2), column(i + 3));
                    let mut s = [0.0; 4];
                    for p in 0..k {
                        let bpj = b_at(p, j);
                        s[0] += a0[p] * bpj;
                        s[1] += a1[p] * bpj;
                        s[2] += a2[p] * bpj;
                        s[3] += a3[p] * bpj;
                    }
                    for (d, &sd) in out.iter_mut().zip(&s) {
                        *d = finish(sd, *d);
                    }
                }
                let done = m - m % 4;
                for (d, i) in quads.into_remainder().iter_mut().zip(done..m) {
                    let ai = column(i);
                    let mut s = 0.0;
                    for (p, &aip) in ai.iter().enumerate() {
                        s += aip * b_at(p, j);
                    }
                    *d = finish(s, *d);
                }
            }
        }
    }
}

/// Rows of `c` the small kernel sums on the stack (more take one heap buffer).
const SUMS: usize = 64;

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

    /// Every operand form, on both sides of the small-size switch, against nalgebra's product.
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

    /// The small kernel sums in ascending p from zero, and β = 0 ignores what `c` held: in
    /// ascending order `1 + 1e16` rounds the 1 away and the row sums to 0 (descending: to 1).
    #[test]
    fn small_gemm_sums_in_ascending_order_and_zero_beta_overwrites() {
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
}
