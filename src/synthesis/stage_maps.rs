//! The closed loop as flat maps of a stage's inputs `y = [x; k; φ_active]` (a [`Layout`]), for the
//! derivative machinery of [`super::flat`]: the loop's right-hand side and effort (Adams steps),
//! the right-hand side one RK4 evaluation sees (plain or sampled), and the signals the sampled step
//! holds. Each map only unpacks the flat vector and calls the core's loop code, so the synthesis
//! differentiates exactly what the simulation integrates.

use super::flat::{FlatMap, Structure};
use super::stage::{Layout, Point};
use crate::closed_loop::{ClosedLoop, LoopState};
use crate::controller::Gains;
use crate::faults::FaultVector;
use crate::robot::Manipulator;
use crate::scalar::Real;
use nalgebra::{SMatrix, SVector};
use rand::{Rng, SeedableRng};

/// The stage inputs `y = [x; k; φ_active]` of a point.
pub fn flatten<const N: usize>(layout: &Layout, p: &Point<N>) -> Vec<f64> {
    let mut y = Vec::with_capacity(layout.ny());
    y.extend_from_slice(p.x.as_slice());
    if layout.with_k {
        y.extend_from_slice(p.k.as_columns().as_slice());
    }
    y.extend(layout.faults.iter().map(|&j| p.phi.as_slice()[j]));
    y
}

/// `(k, φ)` over `D` from the inputs after `x` (`[k; φ_active]` or `[φ_active]` per the layout),
/// the others from `base`.
fn gains_and_faults<D: Real, const N: usize>(
    layout: &Layout,
    base: &Point<N>,
    rest: &[D],
) -> (Gains<D, N>, FaultVector<D, N>) {
    let nk = layout.nk();
    let k = if layout.with_k {
        Gains::from_columns(&SMatrix::<D, N, 3>::from_column_slice(&rest[..nk]))
    } else {
        Gains::from_columns(&base.k.as_columns().map(D::from))
    };
    (k, faults_from(layout, base, &rest[nk..]))
}

/// `φ` over `D`: the active entries from `active`, the others from `base`.
pub(super) fn faults_from<D: Real, const N: usize>(
    layout: &Layout,
    base: &Point<N>,
    active: &[D],
) -> FaultVector<D, N> {
    let mut phi = base.phi.map(D::from);
    for (slot, &j) in layout.faults.iter().enumerate() {
        phi.as_mut_slice()[j] = active[slot];
    }
    phi
}

/// Inputs of the sampled step's right-hand side: `(s, q̄ − q_d, v, φ_active)`.
pub fn sampled_inputs(layout: &Layout) -> usize {
    layout.n() + 2 * layout.joints + layout.m()
}

/// Which map of the loop.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Map {
    /// `y ↦ (f, v)`: right-hand side and effort (Adams steps).
    Loop,
    /// `(s, k, φ) ↦ F`: the right-hand side at an RK4 evaluation point `s`.
    Plain,
    /// `(s, q̄ − q_d, v, φ) ↦ F`: the sampled step's right-hand side with held signals.
    Sampled,
    /// `y ↦ (q̄ − q_d, v)`: the signals a sampled step holds (and the effort the cost weighs).
    Signals,
}

/// One of the loop's maps at a base point (which provides the inputs the layout does not vary).
pub struct LoopMap<'a, R, const N: usize> {
    closed_loop: &'a ClosedLoop<R, N>,
    layout: &'a Layout,
    base: &'a Point<N>,
    map: Map,
}

impl<'a, R, const N: usize> LoopMap<'a, R, N> {
    /// `map` of `closed_loop` in `layout`, around `base`.
    pub fn new(
        closed_loop: &'a ClosedLoop<R, N>,
        layout: &'a Layout,
        base: &'a Point<N>,
        map: Map,
    ) -> Self {
        LoopMap {
            closed_loop,
            layout,
            base,
            map,
        }
    }
}

impl<R: Manipulator<N>, const N: usize> FlatMap for LoopMap<'_, R, N> {
    fn eval<D: Real>(&self, w: &[D]) -> Vec<D> {
        let (cl, layout, base) = (self.closed_loop, self.layout, self.base);
        let n = layout.n();
        let x = LoopState::<D, N>::from_column_slice(&w[..n]);
        match self.map {
            Map::Loop => {
                let (k, phi) = gains_and_faults(layout, base, &w[n..]);
                let (f, v) = cl.rhs_and_effort(&x, &k, &phi);
                f.iter().chain(v.iter()).copied().collect()
            }
            Map::Plain => {
                let (k, phi) = gains_and_faults(layout, base, &w[n..]);
                cl.rhs(&x, &k, &phi).as_slice().to_vec()
            }
            Map::Sampled => {
                let e = SVector::<D, N>::from_column_slice(&w[n..n + N]);
                let v = SVector::<D, N>::from_column_slice(&w[n + N..n + 2 * N]);
                let phi = faults_from(layout, base, &w[n + 2 * N..]);
                cl.rhs_sampled(&x, &e, &v, &phi).as_slice().to_vec()
            }
            Map::Signals => {
                let (k, phi) = gains_and_faults(layout, base, &w[n..]);
                let (error_measured, effort) = cl.held_signals(&x, &k, &phi);
                error_measured
                    .iter()
                    .chain(effort.iter())
                    .copied()
                    .collect()
            }
        }
    }
}

/// The structure of each of the loop's maps in a layout.
#[derive(Debug, Clone, PartialEq)]
pub struct StagePatterns {
    /// [`Map::Loop`].
    pub adams: Structure,
    /// [`Map::Plain`].
    pub plain: Structure,
    /// [`Map::Sampled`].
    pub sampled: Structure,
    /// [`Map::Signals`].
    pub signals: Structure,
}

impl StagePatterns {
    /// Detect every map's structure at three random points (random inputs, gains and inactive
    /// faults alike), from exact evaluations.
    pub fn detect<R: Manipulator<N>, const N: usize>(
        closed_loop: &ClosedLoop<R, N>,
        layout: &Layout,
    ) -> Self {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(0x5eed);
        let mut draw = |len: usize, lo: f64, hi: f64| -> Vec<f64> {
            (0..len).map(|_| rng.random_range(lo..hi)).collect()
        };
        let bases: Vec<(Point<N>, Vec<f64>)> = (0..3)
            .map(|_| {
                let base = Point {
                    x: LoopState::from_column_slice(&draw(3 * N, -1.0, 1.0)),
                    k: Gains::from_columns(&SMatrix::<f64, N, 3>::from_column_slice(&draw(
                        3 * N,
                        0.5,
                        2.0,
                    ))),
                    phi: FaultVector::from_column_slice(&draw(3 * N, -1.0, 1.0)),
                };
                (base, draw(sampled_inputs(layout), -1.0, 1.0))
            })
            .collect();
        let structure = |map: Map| {
            let maps: Vec<_> = bases
                .iter()
                .map(|(base, w)| {
                    let point = if map == Map::Sampled {
                        w.clone()
                    } else {
                        flatten(layout, base)
                    };
                    (LoopMap::new(closed_loop, layout, base, map), point)
                })
                .collect();
            Structure::detect(&maps)
        };
        StagePatterns {
            adams: structure(Map::Loop),
            plain: structure(Map::Plain),
            sampled: structure(Map::Sampled),
            signals: structure(Map::Signals),
        }
    }
}
