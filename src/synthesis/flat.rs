//! Exact derivatives of small maps `w ↦ F(w)` of flat inputs, written once over the scalar type:
//! values and Jacobians by dual numbers, weighted second derivatives by hyper-dual numbers,
//! and the structure (which Jacobian columns and which Hessian pairs can be non-zero) found once
//! from exact evaluations at random points.
//!
//! Every stage derivative of the synthesis goes through these functions; the maps themselves
//! ([`super::stage`], [`super::rk4_chain`]) only say how a flat vector becomes the loop's inputs.

use crate::scalar::Real;
use nalgebra::DMatrix;
use num_dual::{Dual64, HyperDual64};

/// A smooth map of flat inputs, written once over the scalar type.
pub trait FlatMap {
    /// `F(w)` over any scalar (f64, dual or hyper-dual numbers), written into `out` (cleared
    /// first): the derivative passes below reuse one buffer instead of allocating per pass.
    fn eval_into<D: Real>(&self, w: &[D], out: &mut Vec<D>);

    /// `F(w)` as a new vector.
    fn eval<D: Real>(&self, w: &[D]) -> Vec<D> {
        let mut out = Vec::with_capacity(output_capacity(w.len()));
        self.eval_into(w, &mut out);
        out
    }
}

/// The capacity an output buffer starts with for `inputs` inputs: the loop's maps have at most
/// as many outputs as inputs, so their buffers do not grow (a capacity only, never a length).
#[inline(always)]
fn output_capacity(inputs: usize) -> usize {
    inputs.max(1)
}

/// The structure of a map: the inputs its Jacobian can depend on and the pairs its Hessian can.
#[derive(Debug, Clone, PartialEq)]
pub struct Structure {
    /// Inputs with a structurally non-zero Jacobian column.
    pub live: Vec<usize>,
    /// Pairs `a ≤ b` with a structurally non-zero second derivative (of any output).
    pub pairs: Vec<(usize, usize)>,
    /// Sorted inputs occurring in `pairs`.
    pub active: Vec<usize>,
    /// `slot[a]`: position of input `a` in `active` (`usize::MAX` if absent).
    pub slot: Vec<usize>,
}

impl Structure {
    /// Detect the structure of `maps[i]` at inputs `points[i]` (random points: an analytic map whose
    /// derivative vanishes at random points vanishes identically), from exact evaluations.
    pub fn detect<M: FlatMap>(maps: &[(M, Vec<f64>)]) -> Self {
        let inputs = maps.first().map_or(0, |(_, w)| w.len());
        let mut live = vec![false; inputs];
        for (map, w) in maps {
            let (_, jac) = values_and_jacobian(map, w, None);
            for (c, flag) in live.iter_mut().enumerate() {
                *flag |= jac.column(c).iter().any(|&d| d != 0.0);
            }
        }
        let live: Vec<usize> = (0..inputs).filter(|&c| live[c]).collect();
        let mut pairs = Vec::new();
        for (ia, &a) in live.iter().enumerate() {
            for &b in &live[ia..] {
                let nonzero = maps.iter().any(|(map, w)| {
                    map.eval(&hyper_seeded(w, a, b))
                        .iter()
                        .any(|d| d.eps1eps2 != 0.0)
                });
                if nonzero {
                    pairs.push((a, b));
                }
            }
        }
        let mut active: Vec<usize> = pairs.iter().flat_map(|&(a, b)| [a, b]).collect();
        active.sort_unstable();
        active.dedup();
        let mut slot = vec![usize::MAX; inputs];
        for (s, &a) in active.iter().enumerate() {
            slot[a] = s;
        }
        Structure {
            live,
            pairs,
            active,
            slot,
        }
    }
}

/// `w` over hyper-dual numbers, seeded on `a` (ε₁) and `b` (ε₂).
fn hyper_seeded(w: &[f64], a: usize, b: usize) -> Vec<HyperDual64> {
    let mut wd: Vec<HyperDual64> = w.iter().map(|&v| HyperDual64::from(v)).collect();
    seed(&mut wd, w, a, b);
    wd
}

/// Seed the lifted `w` on `a` (ε₁) and `b` (ε₂); `a == b` seeds both parts of one entry.
fn seed(lifted: &mut [HyperDual64], w: &[f64], a: usize, b: usize) {
    if a == b {
        lifted[a] = HyperDual64::new(w[a], 1.0, 1.0, 0.0);
    } else {
        lifted[a] = HyperDual64::new(w[a], 1.0, 0.0, 0.0);
        lifted[b] = HyperDual64::new(w[b], 0.0, 1.0, 0.0);
    }
}

/// `∂²(weightᵀ F)/∂w_a∂w_b` at `w` for each `(a, b)` of `pairs`, in order: one hyper-dual pass
/// each, through one lifted input vector and one output buffer (no allocation per pass).
pub fn contracted_seconds<M: FlatMap>(
    map: &M,
    w: &[f64],
    weight: &[f64],
    pairs: &[(usize, usize)],
) -> Vec<f64> {
    let mut lifted: Vec<HyperDual64> = w.iter().map(|&v| HyperDual64::from(v)).collect();
    let mut out = Vec::with_capacity(output_capacity(w.len()));
    pairs
        .iter()
        .map(|&(a, b)| {
            seed(&mut lifted, w, a, b);
            map.eval_into(&lifted, &mut out);
            lifted[a] = HyperDual64::from(w[a]);
            lifted[b] = HyperDual64::from(w[b]);
            out.iter().zip(weight).map(|(d, c)| c * d.eps1eps2).sum()
        })
        .collect()
}

/// Values and Jacobian of `map` at `w`: the plain evaluation, then one `Dual64` pass per live
/// input (measured faster than vector dual numbers at these sizes: num-dual's vector derivatives
/// are optional heap-free vectors whose every operation branches). Columns not in `live` (when
/// given) are structurally zero and left zero. The values come from the plain pass, not from the
/// dual passes' real parts: num-dual divides by multiplying with the reciprocal, so those can
/// differ from the simulation's numbers in the last bit.
pub fn values_and_jacobian<M: FlatMap>(
    map: &M,
    w: &[f64],
    live: Option<&[usize]>,
) -> (Vec<f64>, DMatrix<f64>) {
    let values: Vec<f64> = map.eval(w);
    let jac = jacobian(map, w, live, values.len());
    (values, jac)
}

/// The Jacobian of `map` (`rows` outputs) at `w` alone, by one `Dual64` pass per live input:
/// [`values_and_jacobian`] without the plain pass, for callers that have the values.
pub fn jacobian<M: FlatMap>(
    map: &M,
    w: &[f64],
    live: Option<&[usize]>,
    rows: usize,
) -> DMatrix<f64> {
    let mut lifted: Vec<Dual64> = w.iter().map(|&v| Dual64::from(v)).collect();
    let mut jac = DMatrix::zeros(rows, w.len());
    let mut out = Vec::with_capacity(rows);
    let mut column = |c: usize, lifted: &mut Vec<Dual64>| {
        lifted[c] = Dual64::new(w[c], 1.0);
        map.eval_into(lifted, &mut out);
        for (r, d) in out.iter().enumerate() {
            jac[(r, c)] = d.eps;
        }
        lifted[c] = Dual64::from(w[c]);
    };
    match live {
        Some(live) => live.iter().for_each(|&c| column(c, &mut lifted)),
        None => (0..w.len()).for_each(|c| column(c, &mut lifted)),
    }
    jac
}
