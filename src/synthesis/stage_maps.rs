//! The closed loop as flat maps of a stage's inputs `y = [x; z; k; φ_active]` (a [`Layout`]), for
//! the derivative machinery of [`super::flat`]: the loop's right-hand side and effort (Adams
//! steps), the right-hand side one RK4 evaluation sees (plain, sampled, or commanded), and the
//! signals the sampled and the one-sample-delay steps hold. Each map only unpacks the flat vector and calls the core's loop code, so the synthesis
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

/// The stage inputs `y = [x; z; k; φ_active]` of a point.
pub fn flatten<const N: usize>(layout: &Layout, p: &Point<N>) -> Vec<f64> {
    let mut y = Vec::with_capacity(layout.ny());
    y.extend_from_slice(p.x.as_slice());
    if layout.previous_readings {
        y.extend_from_slice(p.z.as_slice());
    }
    if layout.with_k {
        y.extend_from_slice(p.k.as_columns().as_slice());
    }
    y.extend(layout.faults.iter().map(|&j| p.phi.as_slice()[j]));
    y
}

/// `(k, φ)` over `D` from the inputs after the state block (`[k; φ_active]` or `[φ_active]` per
/// the layout), the others from `base`. Inlined into every map: each derivative pass calls it,
/// and as a call it moved its (hyper-)dual result through memory.
#[inline(always)]
fn gains_and_faults<D: Real, const N: usize>(
    layout: &Layout,
    all_in_order: bool,
    base: &Point<N>,
    rest: &[D],
) -> (Gains<D, N>, FaultVector<D, N>) {
    let nk = layout.nk();
    let k = if layout.with_k {
        Gains::from_columns(&SMatrix::<D, N, 3>::from_column_slice(&rest[..nk]))
    } else {
        Gains::from_columns(&base.k.as_columns().map(D::from))
    };
    (
        k,
        faults_from_known(layout, all_in_order, base, &rest[nk..]),
    )
}

/// `φ` over `D`: the active entries from `active`, the others from `base` (none when every
/// entry is active, in order: then `active` is `φ`).
#[inline(always)]
pub(super) fn faults_from<D: Real, const N: usize>(
    layout: &Layout,
    base: &Point<N>,
    active: &[D],
) -> FaultVector<D, N> {
    faults_from_known(layout, all_faults_in_order::<N>(layout), base, active)
}

/// Whether every fault entry is active, in order (then the active entries are `φ` itself).
fn all_faults_in_order<const N: usize>(layout: &Layout) -> bool {
    layout.faults.len() == 3 * N && layout.faults.iter().enumerate().all(|(s, &j)| s == j)
}

/// [`faults_from`] with [`all_faults_in_order`] already known (a map finds it once, not in
/// every derivative pass).
#[inline(always)]
fn faults_from_known<D: Real, const N: usize>(
    layout: &Layout,
    all_in_order: bool,
    base: &Point<N>,
    active: &[D],
) -> FaultVector<D, N> {
    if all_in_order {
        return FaultVector::from_column_slice(&active[..3 * N]);
    }
    let mut phi = base.phi.map(D::from);
    for (slot, &j) in layout.faults.iter().enumerate() {
        phi.as_mut_slice()[j] = active[slot];
    }
    phi
}

/// Inputs of the sampled step's right-hand side: `(s, q̄ − q_d, u)`, with the applied command
/// `u = v + Fa·φa` (the faults reach it only through `u`).
pub fn sampled_inputs(layout: &Layout) -> usize {
    layout.loop_n() + 2 * layout.joints
}

/// Inputs of the one-sample-delay step's right-hand side: `(s, q̄ᵢ − q_d, u, φ_active)`.
pub fn commanded_inputs(layout: &Layout) -> usize {
    layout.loop_n() + 2 * layout.joints + layout.m()
}

/// Which map of the loop.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Map {
    /// `y ↦ (f, v)`: right-hand side and effort (Adams steps).
    Loop,
    /// `(s, k, φ) ↦ F`: the right-hand side at an RK4 evaluation point `s`.
    Plain,
    /// `(s, q̄ − q_d, u) ↦ F`: the sampled step's right-hand side under the held error and the
    /// held applied command `u = v + Fa·φa` ([`ClosedLoop::rhs_sampled_command`]).
    Sampled,
    /// `y ↦ (q̄ − q_d, v)`: the signals a sampled step holds (and the effort the cost weighs).
    Signals,
    /// `(s, q̄ᵢ − q_d, u, φ) ↦ F`: the one-sample-delay step's right-hand side
    /// ([`ClosedLoop::rhs_commanded`]) with the integrator's rate and the command held.
    Commanded,
    /// `y ↦ (q̄ᵢ − q_d, u, v, q̄'ᵢ)`: what the one-sample-delay step holds (the rate and the command
    /// from `z`, [`ClosedLoop::delayed_command`]), the effort the cost weighs, and the velocity
    /// reading `z⁺` keeps (with the rate).
    DelayedSignals {
        /// The first step (`u = 0`).
        first: bool,
    },
}

/// One of the loop's maps at a base point (which provides the inputs the layout does not vary).
pub struct LoopMap<'a, R, const N: usize> {
    closed_loop: &'a ClosedLoop<R, N>,
    layout: &'a Layout,
    base: &'a Point<N>,
    map: Map,
    /// [`all_faults_in_order`] of the layout.
    all_faults: bool,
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
            all_faults: all_faults_in_order::<N>(layout),
        }
    }
}

impl<R: Manipulator<N>, const N: usize> FlatMap for LoopMap<'_, R, N> {
    fn eval_into<D: Real>(&self, w: &[D], out: &mut Vec<D>) {
        out.clear();
        let (cl, layout, base) = (self.closed_loop, self.layout, self.base);
        // The loop state leads every map's inputs; the maps of y continue after the state block.
        let (nl, n) = (layout.loop_n(), layout.n());
        let x = LoopState::<D, N>::from_column_slice(&w[..nl]);
        match self.map {
            Map::Loop => {
                let (k, phi) = gains_and_faults(layout, self.all_faults, base, &w[n..]);
                let (f, v) = cl.rhs_and_effort(&x, &k, &phi);
                out.extend_from_slice(f.as_slice());
                out.extend_from_slice(v.as_slice());
            }
            Map::Plain => {
                let (k, phi) = gains_and_faults(layout, self.all_faults, base, &w[n..]);
                out.extend_from_slice(cl.rhs(&x, &k, &phi).as_slice());
            }
            Map::Sampled | Map::Commanded => {
                let e = SVector::<D, N>::from_column_slice(&w[nl..nl + N]);
                let held = SVector::<D, N>::from_column_slice(&w[nl + N..nl + 2 * N]);
                let f = if self.map == Map::Sampled {
                    cl.rhs_sampled_command(&x, &e, &held)
                } else {
                    let phi = faults_from_known(layout, self.all_faults, base, &w[nl + 2 * N..]);
                    cl.rhs_commanded(&x, &e, &held, &phi)
                };
                out.extend_from_slice(f.as_slice());
            }
            Map::DelayedSignals { first } => {
                let (k, phi) = gains_and_faults(layout, self.all_faults, base, &w[n..]);
                let (error, qdot) = cl.readings(&x, &phi);
                let before = (!first).then(|| {
                    (
                        SVector::<D, N>::from_column_slice(&w[nl..nl + N]),
                        SVector::<D, N>::from_column_slice(&w[nl + N..nl + 2 * N]),
                    )
                });
                let ups: SVector<D, N> = x.column(2).into_owned();
                let (effort, command) = cl.delayed_command(before.as_ref(), &ups, &k, &error);
                for s in [error, command, effort, qdot] {
                    out.extend_from_slice(s.as_slice());
                }
            }
            Map::Signals => {
                let (k, phi) = gains_and_faults(layout, self.all_faults, base, &w[n..]);
                let (error_measured, effort) = cl.held_signals(&x, &k, &phi);
                out.extend_from_slice(error_measured.as_slice());
                out.extend_from_slice(effort.as_slice());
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
    /// [`Map::Commanded`] (layouts with the previous readings only; empty otherwise).
    pub commanded: Structure,
    /// [`Map::DelayedSignals`] of the first step and of the others (layouts with the previous
    /// readings only; empty otherwise).
    pub delayed_signals: [Structure; 2],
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
                    z: SMatrix::<f64, N, 2>::from_column_slice(&draw(2 * N, -1.0, 1.0)),
                    k: Gains::from_columns(&SMatrix::<f64, N, 3>::from_column_slice(&draw(
                        3 * N,
                        0.5,
                        2.0,
                    ))),
                    phi: FaultVector::from_column_slice(&draw(3 * N, -1.0, 1.0)),
                };
                (base, draw(commanded_inputs(layout), -1.0, 1.0))
            })
            .collect();
        let structure = |map: Map| {
            let maps: Vec<_> = bases
                .iter()
                .map(|(base, w)| {
                    let point = if map == Map::Sampled {
                        w[..sampled_inputs(layout)].to_vec()
                    } else if map == Map::Commanded {
                        w.clone()
                    } else {
                        flatten(layout, base)
                    };
                    (LoopMap::new(closed_loop, layout, base, map), point)
                })
                .collect();
            Structure::detect(&maps)
        };
        let delayed = |map: Map| {
            if layout.previous_readings {
                structure(map)
            } else {
                Structure::detect::<LoopMap<'_, R, N>>(&[])
            }
        };
        StagePatterns {
            adams: structure(Map::Loop),
            plain: structure(Map::Plain),
            sampled: structure(Map::Sampled),
            signals: structure(Map::Signals),
            commanded: delayed(Map::Commanded),
            delayed_signals: [
                delayed(Map::DelayedSignals { first: true }),
                delayed(Map::DelayedSignals { first: false }),
            ],
        }
    }
}
