//! RK4 stage derivatives by the chain rule through the step's four right-hand-side evaluations.
//!
//! An RK4 step `G = τ/6·(k₁ + 2k₂ + 2k₃ + k₄)`, `kⱼ = F(sⱼ, r)`, `s₁ = x`, `sⱼ₊₁ = x + cⱼτ·kⱼ`
//! (`c = ½, ½, 1`), is differentiated node by node instead of as one composite:
//!
//! - `r` is what the four evaluations share: `(k, φ)` for the plain RK4 step (`F` = the loop's
//!   right-hand side), the held error and applied command `(q̄ − q_d, u = v + Fa·φa)` for the
//!   sampled-data step (`F` = [`ClosedLoop::rhs_sampled_command`]), or the held rate, command and
//!   faults `(q̄ᵢ − q_d, u, φ)` for the one-sample-delay step (`F` = [`ClosedLoop::rhs_commanded`]).
//! - The chain runs over inputs `p` with `R = ∂r/∂p`: `p = y` for the plain and the
//!   one-sample-delay steps; for the sampled step `p = (x, q̄ − q_d, u)` (5N), because the gains
//!   and the faults reach its evaluations only through `r`. Its results are mapped back once by
//!   `P = ∂p/∂y`: `∂G/∂y = ∂G/∂p·P` and `∇²_yy = Pᵀ∇²_pp P + ∇²(ā_hᵀh)` (the second term below),
//!   so the four evaluations' products are 5N wide instead of `|y|` (18 or 27 at 3 joints, 36 or
//!   54 at 6). `P`'s first 3N rows select `x`, so products with it reduce to its 2N dense rows
//!   (`HeldInputs`): the congruence costs `2N·(5N + |y|)·|y|` multiply–adds.
//! - The one-sample-delay step's state block is `[x; z]`: its `G` has the rows `z⁺ − z`, where
//!   `z⁺ = (q̄ᵢ − q_d, q̄'ᵢ)` are signals `h` of `y` like the held ones.
//! - First order (forward): `Aⱼ = ∂F/∂(s, r)` at `(sⱼ, r)`, `∂kⱼ/∂p = A_sⱼ Dⱼ + A_rⱼ R` with
//!   `Dⱼ = ∂sⱼ/∂p` (`D₁ = [I 0]`, `Dⱼ₊₁ = [I 0] + cⱼτ ∂kⱼ/∂p`).
//! - Second order (reverse, then a sum): the contraction `c_Gᵀ G + c_fᵀ f + ωᵀ v` (`f = k₁`, `v`
//!   the effort) gives each evaluation its adjoint `āⱼ` through the RK4 tableau
//!   (`ā₄ = τ/6·c_G`, `ā₃ = τ/3·c_G + τ·A_s₄ᵀā₄`, `ā₂ = τ/3·c_G + τ/2·A_s₃ᵀā₃`,
//!   `ā₁ = τ/6·c_G + c_f + τ/2·A_s₂ᵀā₂`), and the exact Hessian is
//!   `Σⱼ Jⱼᵀ ∇²(āⱼᵀF)(sⱼ, r) Jⱼ + ∇²(ā_hᵀ h)(y)`, `Jⱼ = [Dⱼ; R]` (the first term over `p`, mapped
//!   by `P` for the sampled step), where `h(y) = (q̄ − q_d, v)` are the signals with their own
//!   adjoint `ā_h` (the effort's includes ω; `u` is `v` plus a term linear in φ).
//!
//! Only the structurally non-zero pairs of `∇²F` and `∇²h` are evaluated (one hyper-dual pass
//! each, found once per engine, [`super::stage_maps::StagePatterns`]), so the cost is
//! `4 × pairs(F)` passes of `F` instead of `ny²/2` passes of the whole four-evaluation composite:
//! the identity is exact, only the order of the rounding changes. A sampled or one-sample-delay
//! step on a robot with its own dynamics derivatives takes `Aⱼ` and `∇²(āⱼᵀF)` from them instead
//! ([`super::robot_node`]): the same pairs, no hyper-dual passes of `F`.

use super::flat::{Structure, contracted_seconds, values_and_jacobian};
use super::game::Hold;
use super::linalg::{Op, gemm, rows_copied, symmetrize};
use super::robot_node::RobotNode;
use super::stage::{Contraction, Layout, Point, SecondOrderPasses};
use super::stage_maps::{LoopMap, Map, StagePatterns, flatten};
use crate::closed_loop::ClosedLoop;
use crate::faults::ChannelGroup;
use crate::robot::{DynamicsJacobians, Manipulator};
use nalgebra::DMatrix;

/// The RK4 tableau's stage offsets `cⱼ` of `sⱼ₊₁ = x + cⱼτ·kⱼ`.
const OFFSETS: [f64; 3] = [0.5, 0.5, 1.0];

/// The passes one RK4 stage's second order takes: four per pair of `F`, one per pair of the
/// signals — or, for a sampled or one-sample-delay step with the robot's own derivatives, `N`
/// dual passes of the inverse-dynamics gradient per evaluation instead of `F`'s pairs, and for
/// the sampled step `N` more, once, for the held compensation point.
pub fn passes(
    patterns: &StagePatterns,
    robot_node: Option<&RobotNode>,
    hold: Hold,
    joints: usize,
) -> SecondOrderPasses {
    let (node, signals) = maps(patterns, hold);
    let signals = signals.1.pairs.len();
    match (hold, robot_node) {
        (Hold::Sampled, Some(_)) => SecondOrderPasses {
            hyper_dual: signals,
            gradient: 4 * joints + joints,
        },
        (Hold::Delayed { .. }, Some(_)) => SecondOrderPasses {
            hyper_dual: signals,
            gradient: 4 * joints,
        },
        _ => SecondOrderPasses {
            hyper_dual: 4 * node.1.pairs.len() + signals,
            gradient: 0,
        },
    }
}

/// The right-hand side `F` one evaluation sees and the signals `h` the step holds, with their
/// structures.
fn maps(patterns: &StagePatterns, hold: Hold) -> ((Map, &Structure), (Map, &Structure)) {
    match hold {
        Hold::Continuous => (
            (Map::Plain, &patterns.plain),
            (Map::Signals, &patterns.signals),
        ),
        Hold::Sampled => (
            (Map::Sampled, &patterns.sampled),
            (Map::Signals, &patterns.signals),
        ),
        Hold::Delayed { first } => (
            (Map::Commanded, &patterns.commanded),
            (
                Map::DelayedSignals { first },
                &patterns.delayed_signals[usize::from(!first)],
            ),
        ),
    }
}

/// Where the rows of the signals `h` sit: the effort `v`, and (one-sample-delay step) the
/// readings `z⁺ = (q̄ᵢ − q_d, q̄'ᵢ)`. The held part `r` is always the first `2N` rows.
fn effort_row(hold: Hold, joints: usize) -> usize {
    match hold {
        Hold::Delayed { .. } => 2 * joints,
        _ => joints,
    }
}

/// Rows of `h` that `z⁺` copies (rate and velocity reading), for the one-sample-delay step.
fn readings_rows(joints: usize) -> impl Iterator<Item = usize> {
    (0..joints).chain(3 * joints..4 * joints)
}

/// Set the `count × count` block of `m` at `(row, col)` to the identity (the selections `R`,
/// `D₁` and `P`'s state rows are made of such blocks).
fn place_identity(m: &mut DMatrix<f64>, (row, col): (usize, usize), count: usize) {
    for a in 0..count {
        m[(row + a, col + a)] = 1.0;
    }
}

/// The sampled step's held inputs `r = (e, u)` — the measured error and the applied command
/// `u = v + Fa·φa` — and `P = ∂p/∂y` of the chain's inputs `p = (x, e, u)`, from the held
/// signals `h = (e, v)` and their Jacobian. The faults reach the step's right-hand side only
/// through `e` and `u`, so the chain runs over `p` (5N columns) instead of `y` (up to 9N + m),
/// and `P` maps its results back.
fn held_inputs<R: Manipulator<N>, const N: usize>(
    closed_loop: &ClosedLoop<R, N>,
    layout: &Layout,
    p: &Point<N>,
    h: &[f64],
    jh: &DMatrix<f64>,
) -> (Vec<f64>, HeldInputs) {
    let nl = layout.loop_n();
    debug_assert_eq!(layout.n(), nl, "the sampled step has no previous readings");
    let effort = nalgebra::SVector::<f64, N>::from_column_slice(&h[N..2 * N]);
    // The same sum as ClosedLoop::rhs_sampled's.
    let u = effort + closed_loop.channels.actuator_fault(&p.phi);
    let mut r = h[..N].to_vec();
    r.extend_from_slice(u.as_slice());
    let mut held = rows_copied(jh, 0..2 * N);
    let fa = closed_loop.channels.matrix(ChannelGroup::Actuator);
    for (slot, &flat) in layout.faults.iter().enumerate() {
        // Column-major N×3 faults: the third column is φa.
        if flat / N == 2 {
            for l in 0..N {
                held[(N + l, layout.phi_start() + slot)] += fa[(l, flat % N)];
            }
        }
    }
    (r, HeldInputs { state: nl, held })
}

/// The sampled step's `P = ∂p/∂y` (5N × ny) of the chain's inputs `p = (x, e, u)`: its first
/// `nl = 3N` rows select `x` (the first `nl` inputs of `y`), and only the `2N` rows of the held
/// inputs below them, `J = ∂(e, u)/∂y`, are dense. Products with `P` take that structure: the
/// selection as additions, `J` by one small dense product.
#[derive(Debug, Clone)]
struct HeldInputs {
    /// `nl`: the loop state's dimension, where `p`'s held rows start.
    state: usize,
    /// `J = ∂(e, u)/∂y` (2N × ny).
    held: DMatrix<f64>,
}

impl HeldInputs {
    /// `|p|`.
    fn len(&self) -> usize {
        self.state + self.held.nrows()
    }

    /// `M·P` for `M` of `|p|` columns: `M[:, x]` on the x columns plus `M[:, (e, u)]·J`.
    fn right_mul(&self, m: &DMatrix<f64>) -> DMatrix<f64> {
        let (nl, nh) = (self.state, self.held.nrows());
        let (rows, cols) = (m.nrows(), self.held.ncols());
        // `M[:, x]` on the x columns (a copy: column-major, they are the first nl·rows
        // entries), zeros after them, then the product added: on the x columns each entry is
        // the product's sum plus `M`'s, as `gemm(β = 0)` then an addition gave; elsewhere the sum
        // plus zero, the same number (a −0 sum becomes +0).
        let mut data = Vec::with_capacity(rows * cols);
        data.extend_from_slice(&m.as_slice()[..rows * nl]);
        data.resize(rows * cols, 0.0);
        let mut out = DMatrix::from_vec(rows, cols, data);
        gemm(
            1.0,
            m.columns(nl, nh),
            Op::N,
            &self.held,
            Op::N,
            1.0,
            &mut out,
        );
        out
    }

    /// `out += Pᵀ H P` for a symmetric `H` (|p| × |p|), `out` symmetric (ny × ny) and left
    /// symmetric to the bit: `HP = [H[:, x], 0] + H[:, (e, u)]·J`, then `Pᵀ(HP)` is its x rows
    /// on `out`'s x rows plus `Jᵀ(HP)[(e, u), :]`. Two products of depth 2N, where the dense
    /// congruence takes `|p|·ny²` multiply–adds.
    fn congruence_add(&self, out: &mut DMatrix<f64>, h: &DMatrix<f64>) {
        let (nl, nh) = (self.state, self.held.nrows());
        let hp = self.right_mul(h);
        gemm(
            1.0,
            &self.held,
            Op::T,
            hp.rows(nl, nh),
            Op::N,
            1.0,
            &mut *out,
        );
        // The x rows of `HP` on `out`'s (column by column, contiguous in both).
        let (rows, hp_rows) = (out.nrows(), hp.nrows());
        for (o, h) in out
            .as_mut_slice()
            .chunks_exact_mut(rows)
            .zip(hp.as_slice().chunks_exact(hp_rows))
        {
            for (o, h) in o[..nl].iter_mut().zip(&h[..nl]) {
                *o += h;
            }
        }
        symmetrize(out);
    }
}

/// `out += A[:, from..from + B.rows] · B` for the small matrices of one stage: plain column loops
/// over the column-major storage that skip `B`'s zeros (most of `Dⱼ` and `R`), which a dense
/// product cannot; at these few rows a `linalg::gemm` call's set-up also outweighs the product
/// (measured on the held step's rows, docs/benchmarks.md).
fn mul_add(out: &mut DMatrix<f64>, a: &DMatrix<f64>, from: usize, b: &DMatrix<f64>) {
    let rows = out.nrows();
    let depth = b.nrows();
    let (av, bv) = (a.as_slice(), b.as_slice());
    for (c, oc) in out.as_mut_slice().chunks_exact_mut(rows).enumerate() {
        for t in 0..depth {
            let bt = bv[c * depth + t];
            if bt == 0.0 {
                continue;
            }
            let ac = &av[(from + t) * rows..(from + t + 1) * rows];
            for (o, x) in oc.iter_mut().zip(ac) {
                *o += x * bt;
            }
        }
    }
}

/// `∂kⱼ/∂p = A_s Dⱼ + A_r R` (into `dk`, overwritten) for a step whose right-hand side holds the
/// integrator's rate: `F = [q'; q''; rate]` over `w = (s, r)` with the rate in `r`, the sampled
/// and the one-sample-delay steps. Its `q̂` rows of `A` are `[0 I 0 | 0]` and its `υ` rows
/// `[0 | I 0]`, so `∂kⱼ/∂p`'s `q̂` rows are `Dⱼ`'s `q'` rows and its `υ` rows `R`'s rate rows:
/// only the `q''` rows take products (the same sums, in the same order, as the full product's).
fn held_step_product<const N: usize>(
    dk: &mut DMatrix<f64>,
    a: &DMatrix<f64>,
    chain: &DMatrix<f64>,
    shared: &DMatrix<f64>,
) {
    let nl = 3 * N;
    debug_assert_eq!(dk.nrows(), nl, "the loop state is [q̂; q'; υ]");
    let depth = shared.nrows();
    let (av, dv, sv) = (a.as_slice(), chain.as_slice(), shared.as_slice());
    // Column t of A at F's rows `from..from + N` (q'' from N, the rate from 2N).
    let rows = |t: usize, from: usize| -> &[f64] { &av[t * nl + from..t * nl + from + N] };
    for (c, oc) in dk.as_mut_slice().chunks_exact_mut(nl).enumerate() {
        let (dc, sc) = (&dv[c * nl..(c + 1) * nl], &sv[c * depth..(c + 1) * depth]);
        let (mut qdd, mut rate) = ([0.0; N], [0.0; N]);
        for (t, &b) in dc.iter().enumerate() {
            if b != 0.0 {
                for (o, x) in qdd.iter_mut().zip(rows(t, N)) {
                    *o += x * b;
                }
            }
        }
        for (t, &b) in sc.iter().enumerate() {
            if b != 0.0 {
                for (o, x) in qdd.iter_mut().zip(rows(nl + t, N)) {
                    *o += x * b;
                }
                for (o, x) in rate.iter_mut().zip(rows(nl + t, 2 * N)) {
                    *o += x * b;
                }
            }
        }
        // The q̂ rows: Dⱼ's q' rows (the same range N..2N of the state [q̂; q'; υ]).
        oc[..N].copy_from_slice(&dc[N..2 * N]);
        oc[N..2 * N].copy_from_slice(&qdd);
        oc[2 * N..].copy_from_slice(&rate);
    }
}

/// The four right-hand-side evaluations of one RK4 stage: their points, values and Jacobians
/// (and the robot's dynamics Jacobians), and, once the second order ran, each evaluation's
/// contracted second derivatives with the adjoint they were contracted with.
///
/// For the sampled and the one-sample-delay steps these do not depend on whether the gains are
/// stage inputs: their right-hand side reads the gains only through the held signals, whose
/// values are the same either way. So the outer Newton step's build at the point of the inner
/// solve's last build takes them from that build ([`super::model::NodeCache`]) instead of
/// evaluating them again. Each evaluation is reused only where its point is equal to the bit,
/// and each second derivative only where its adjoint is, so the reused numbers are the ones a
/// fresh evaluation would compute.
#[derive(Debug, Clone)]
pub struct Rk4Nodes<const N: usize> {
    /// The stage's point.
    base: Point<N>,
    /// `(sⱼ, r)` of the four evaluations.
    points: Vec<Vec<f64>>,
    /// `kⱼ = F(sⱼ, r)`.
    values: Vec<Vec<f64>>,
    /// `Aⱼ = ∂F/∂(s, r)` (n × |w|).
    jacobians: Vec<DMatrix<f64>>,
    /// The forward dynamics' Jacobians at the four evaluations, when the robot's own derivatives
    /// differentiate them ([`RobotNode`]; empty otherwise).
    dynamics: Vec<DynamicsJacobians<N>>,
    /// Per evaluation (after the second order): `āⱼ`, and `∂²(āⱼᵀF)` at the structure's pairs in
    /// their order.
    second: Vec<(Vec<f64>, Vec<f64>)>,
}

/// What the first-order pass keeps for the second: the evaluations, the chain `Dⱼ`, and `R`.
#[derive(Debug, Clone)]
pub struct Rk4Chain<const N: usize> {
    hold: Hold,
    /// `y` of the stage.
    y: Vec<f64>,
    /// The four evaluations of `F`.
    nodes: Rk4Nodes<N>,
    /// `Dⱼ = ∂sⱼ/∂p` (n × |p|).
    chain: Vec<DMatrix<f64>>,
    /// `R = ∂r/∂p` (|r| × |p|).
    shared: DMatrix<f64>,
    /// The sampled step's `P = ∂p/∂y` of the chain's inputs `p = (x, e, u)`; `None` where the
    /// chain runs over `y` itself (`p = y`).
    inputs: Option<HeldInputs>,
    /// `f = k₁` (3N) and the effort `v` (N) at the stage's point.
    pub(super) values: (Vec<f64>, Vec<f64>),
    /// Whether the four evaluations, and their second derivatives, came from a reused
    /// [`Rk4Nodes`].
    pub(super) reused: (bool, bool),
}

impl<const N: usize> Rk4Chain<N> {
    /// The evaluations, for a build at the same point in another layout, if this is a sampled or
    /// a one-sample-delay step (a plain RK4 step's right-hand side reads the gains directly).
    pub fn into_nodes(self) -> Option<Rk4Nodes<N>> {
        (self.hold != Hold::Continuous).then_some(self.nodes)
    }
}

/// First order of an RK4 step at `p`: `∂G/∂y`, `∂f/∂y`, `∂v/∂y`, and the chain for
/// [`second_order`]. The evaluations of a sampled or a one-sample-delay step are differentiated
/// by `robot_node` when given (the engine gives it for those steps only), or taken from `reuse`
/// where their points are equal (an engine of the same loop and node structure evaluated them:
/// [`Rk4Nodes`]).
#[allow(clippy::too_many_arguments)] // the engine's parts, the step, the point, the reuse
pub fn first_order<R: Manipulator<N>, const N: usize>(
    closed_loop: &ClosedLoop<R, N>,
    layout: &Layout,
    patterns: &StagePatterns,
    robot_node: Option<&RobotNode>,
    hold: Hold,
    tau: f64,
    p: &Point<N>,
    reuse: Option<Rk4Nodes<N>>,
) -> (DMatrix<f64>, DMatrix<f64>, DMatrix<f64>, Rk4Chain<N>) {
    let (n, nl, ny, joints) = (layout.n(), layout.loop_n(), layout.ny(), layout.joints);
    let y = flatten(layout, p);
    let ((map, structure), (signal_map, signal_structure)) = maps(patterns, hold);
    let signals = LoopMap::new(closed_loop, layout, p, signal_map);
    let (h, jh) = values_and_jacobian(&signals, &y, Some(&signal_structure.live));
    let effort_at = effort_row(hold, joints);
    let jv = rows_copied(&jh, effort_at..effort_at + joints);
    let effort = h[effort_at..effort_at + joints].to_vec();
    // r, and the chain's inputs: y itself, or (sampled step) `p = (x, e, u)` with `P = ∂p/∂y`.
    let (r, shared, inputs) = match hold {
        Hold::Continuous => {
            let mut shared = DMatrix::zeros(ny - n, ny);
            place_identity(&mut shared, (0, n), ny - n);
            (y[n..].to_vec(), shared, None)
        }
        Hold::Sampled => {
            let (r, inputs) = held_inputs(closed_loop, layout, p, &h, &jh);
            let np = inputs.len();
            let mut shared = DMatrix::zeros(2 * joints, np);
            place_identity(&mut shared, (0, nl), 2 * joints);
            (r, shared, Some(inputs))
        }
        Hold::Delayed { .. } => {
            let m = layout.m();
            let mut r = h[..2 * joints].to_vec();
            r.extend_from_slice(&y[layout.phi_start()..]);
            let mut shared = DMatrix::zeros(2 * joints + m, ny);
            shared
                .rows_mut(0, 2 * joints)
                .copy_from(&jh.rows(0, 2 * joints));
            place_identity(&mut shared, (2 * joints, layout.phi_start()), m);
            (r, shared, None)
        }
    };
    // Columns of the chain: |y|, or |p| = 5N for the sampled step.
    let np = inputs.as_ref().map_or(ny, HeldInputs::len);
    let node = LoopMap::new(closed_loop, layout, p, map);
    let mut cached =
        reuse.filter(|c| c.base == *p && c.dynamics.len() == robot_node.map_or(0, |_| 4));
    let mut nodes = Rk4Nodes {
        base: *p,
        points: Vec::with_capacity(4),
        values: Vec::with_capacity(4),
        jacobians: Vec::with_capacity(4),
        dynamics: Vec::new(),
        second: Vec::new(),
    };
    let mut chain = Vec::with_capacity(4);
    let mut d1 = DMatrix::zeros(nl, np);
    place_identity(&mut d1, (0, 0), nl);
    chain.push(d1);
    let mut jg = DMatrix::zeros(n, np);
    let mut jf = DMatrix::zeros(n, np);
    let mut dk = DMatrix::zeros(nl, np);
    let mut s = y[..nl].to_vec();
    let mut k1 = Vec::new();
    let weights = [1.0, 2.0, 2.0, 1.0];
    let mut compensation = None;
    for j in 0..4 {
        let mut w = Vec::with_capacity(nl + r.len());
        w.extend_from_slice(&s);
        w.extend_from_slice(&r);
        // The same point as the cached evaluation's: its numbers, not recomputed.
        let hit = cached.as_mut().filter(|c| c.points[j] == w);
        let (k, a) = match (hit, robot_node) {
            (Some(c), _) => {
                nodes.dynamics.extend(c.dynamics.get(j).copied());
                (
                    std::mem::take(&mut c.values[j]),
                    std::mem::replace(&mut c.jacobians[j], DMatrix::zeros(0, 0)),
                )
            }
            (None, Some(rn)) => {
                cached = None;
                let (k, a, d) = rn.first_order(closed_loop, layout, p, &w, &mut compensation);
                nodes.dynamics.push(d);
                (k, a)
            }
            (None, None) => {
                cached = None;
                values_and_jacobian(&node, &w, Some(&structure.live))
            }
        };
        // ∂kⱼ/∂p = A_s Dⱼ + A_r R.
        if hold == Hold::Continuous {
            dk.as_mut_slice().fill(0.0);
            mul_add(&mut dk, &a, 0, &chain[j]);
            mul_add(&mut dk, &a, nl, &shared);
        } else {
            held_step_product::<N>(&mut dk, &a, &chain[j], &shared);
        }
        let wj = weights[j] * tau / 6.0;
        for (g, d) in jg
            .as_mut_slice()
            .chunks_exact_mut(n)
            .zip(dk.as_slice().chunks_exact(nl))
        {
            for (g, d) in g[..nl].iter_mut().zip(d) {
                *g += wj * d;
            }
        }
        if j == 0 {
            jf.rows_mut(0, nl).copy_from(&dk);
            k1 = k.clone();
        }
        if j < 3 {
            let c = OFFSETS[j] * tau;
            for (i, si) in s.iter_mut().enumerate() {
                *si = y[i] + k[i] * c;
            }
            let mut next = dk.clone();
            next.as_mut_slice().iter_mut().for_each(|d| *d *= c);
            for a in 0..nl {
                next[(a, a)] += 1.0;
            }
            chain.push(next);
        }
        nodes.points.push(w);
        nodes.values.push(k);
        nodes.jacobians.push(a);
    }
    // All four evaluations reused: so are their second derivatives (where the adjoints match).
    let reused = cached.is_some();
    if let Some(c) = cached {
        nodes.second = c.second;
    }
    // Back from p to y: `∂G/∂y = ∂G/∂p · P`.
    if let Some(pm) = &inputs {
        jg = pm.right_mul(&jg);
        jf = pm.right_mul(&jf);
    }
    if matches!(hold, Hold::Delayed { .. }) {
        // z⁺ − z: the readings of the stage less the previous ones.
        for (slot, row) in readings_rows(joints).enumerate() {
            jg.row_mut(nl + slot).copy_from(&jh.row(row));
            jg[(nl + slot, nl + slot)] -= 1.0;
        }
    }
    let kept = Rk4Chain {
        hold,
        y,
        nodes,
        chain,
        shared,
        inputs,
        values: (k1, effort),
        reused: (reused, false),
    };
    (jg, jf, jv, kept)
}

/// `∇²_yy(c_Gᵀ G + c_fᵀ f + ωᵀ v)` of an RK4 step from its [`first_order`] chain. Each
/// evaluation's second derivatives are kept in the chain's [`Rk4Nodes`], and taken from there
/// where the chain already holds them for the same adjoint.
#[allow(clippy::too_many_arguments)] // the engine's parts, the point, its chain, weights, output
pub fn second_order<R: Manipulator<N>, const N: usize>(
    closed_loop: &ClosedLoop<R, N>,
    layout: &Layout,
    patterns: &StagePatterns,
    tau: f64,
    robot_node: Option<&RobotNode>,
    p: &Point<N>,
    kept: &mut Rk4Chain<N>,
    w: &Contraction,
    hess: &mut DMatrix<f64>,
) {
    let (n, joints) = (layout.loop_n(), layout.joints);
    // The chain's inputs: y, or the sampled step's p (its Hessian mapped to y at the end).
    let np = kept.chain[0].ncols();
    // Adjoints of k₄ … k₁ through the tableau (over the loop state: F's outputs).
    // Column c of Aⱼ (n rows, contiguous) against v: the sum over r ascending.
    let column_dot = |j: usize, c: usize, v: &[f64]| -> f64 {
        let a = &kept.nodes.jacobians[j];
        let rows = a.nrows();
        a.as_slice()[c * rows..c * rows + n]
            .iter()
            .zip(v)
            .map(|(x, y)| x * y)
            .sum()
    };
    let a_s = |j: usize, v: &[f64]| -> Vec<f64> { (0..n).map(|c| column_dot(j, c, v)).collect() };
    let mut adj = vec![Vec::new(); 4];
    adj[3] = (0..n).map(|r| tau / 6.0 * w.c_g[r]).collect();
    let s4 = a_s(3, &adj[3]);
    adj[2] = (0..n).map(|r| tau / 3.0 * w.c_g[r] + tau * s4[r]).collect();
    let s3 = a_s(2, &adj[2]);
    adj[1] = (0..n)
        .map(|r| tau / 3.0 * w.c_g[r] + 0.5 * tau * s3[r])
        .collect();
    let s2 = a_s(1, &adj[1]);
    adj[0] = (0..n)
        .map(|r| tau / 6.0 * w.c_g[r] + w.c_f[r] + 0.5 * tau * s2[r])
        .collect();

    let ny = layout.ny();
    *hess = DMatrix::zeros(ny, ny);
    let ((map, pattern), (signal_map, signal_pattern)) = maps(patterns, kept.hold);
    let node = LoopMap::new(closed_loop, layout, p, map);
    let act = &pattern.active;
    // The second derivatives of an earlier build of this stage, if made with the same adjoints.
    let mut cached = std::mem::take(&mut kept.nodes.second);
    let reuse = cached.len() == adj.len()
        && cached
            .iter()
            .zip(&adj)
            .all(|((adjoint, _), adj_j)| adjoint == adj_j);
    // With the robot's own derivatives: the curvature of λⱼᵀq'' (λⱼ = the q'' rows of āⱼ). A
    // sampled step's evaluations share the held q_c, which enters λⱼᵀq'' only as μⱼᵀg(q_c)
    // (μⱼ = Mⱼ⁻ᵀλⱼ) through the same rows R of every Jⱼ: its block is taken once, at the last
    // evaluation, for Σⱼ μⱼ (the other evaluations' q_c block is zero).
    let nodes = &kept.nodes;
    let robot = robot_node.filter(|_| !nodes.dynamics.is_empty()).map(|rn| {
        let dynamics = closed_loop
            .robot
            .dynamics_derivatives()
            .expect("the first order used the robot's derivatives");
        let lambdas: Vec<nalgebra::SVector<f64, N>> = adj
            .iter()
            .map(|a| nalgebra::SVector::<f64, N>::from_column_slice(&a[N..2 * N]))
            .collect();
        // The one-sample-delay step compensates at the fixed q_d: no q_c block.
        let mu_c = (kept.hold == Hold::Sampled).then(|| {
            let mut sum = nalgebra::SVector::<f64, N>::zeros();
            for (at, lambda) in nodes.dynamics.iter().zip(&lambdas) {
                sum += at.d_u.tr_mul(lambda);
            }
            sum
        });
        (rn, dynamics, lambdas, mu_c)
    });
    let mut fresh = Vec::with_capacity(adj.len());
    if !act.is_empty() {
        // Jⱼ[act, :] and ∇²(āⱼᵀF)[act, act] · Jⱼ[act, :] of the four evaluations side by side,
        // both stored transposed (|p| × 4|act|, evaluation j in the columns j·|act| onwards), so
        // that `Σⱼ Jⱼ[act, :]ᵀ ∇²(āⱼᵀF) Jⱼ[act, :]` is one product `JT·PTᵀ` of depth 4|act|.
        let width = act.len();
        // Rows of Jⱼ = [Dⱼ; R] at the active inputs, evaluation after evaluation: JT's columns
        // in storage order (row a of a column-major matrix: every `nrows`-th entry from a).
        let mut data = Vec::with_capacity(np * adj.len() * width);
        for chain_j in &kept.chain {
            for &a in act {
                let (m, a) = if a < n {
                    (chain_j, a)
                } else {
                    (&kept.shared, a - n)
                };
                let (rows, entries) = (m.nrows(), m.as_slice());
                data.extend((0..np).map(|c| entries[c * rows + a]));
            }
        }
        let jt = DMatrix::from_vec(np, adj.len() * width, data);
        let mut pt = DMatrix::zeros(np, adj.len() * width);
        for (j, adj_j) in adj.iter().enumerate() {
            let first = j * width;
            let values: Vec<f64> = if reuse {
                std::mem::take(&mut cached[j].1)
            } else {
                let curvature = robot.as_ref().map(|(rn, dynamics, lambdas, mu_c)| {
                    let weight = mu_c.as_ref().filter(|_| j + 1 == adj.len());
                    let c =
                        dynamics.dynamics_curvature_with(&nodes.dynamics[j], &lambdas[j], weight);
                    (rn, c)
                });
                match &curvature {
                    Some((rn, c)) => pattern
                        .pairs
                        .iter()
                        .map(|&(a, b)| rn.second(c, a, b))
                        .collect(),
                    None => contracted_seconds(&node, &nodes.points[j], adj_j, &pattern.pairs),
                }
            };
            let (jv, pv) = (jt.as_slice(), pt.as_mut_slice());
            for (&(a, b), &h) in pattern.pairs.iter().zip(&values) {
                let (sa, sb) = (first + pattern.slot[a], first + pattern.slot[b]);
                for (p, x) in pv[sa * np..(sa + 1) * np]
                    .iter_mut()
                    .zip(&jv[sb * np..(sb + 1) * np])
                {
                    *p += h * x;
                }
                if a != b {
                    for (p, x) in pv[sb * np..(sb + 1) * np]
                        .iter_mut()
                        .zip(&jv[sa * np..(sa + 1) * np])
                    {
                        *p += h * x;
                    }
                }
            }
            fresh.push((adj_j.clone(), values));
        }
        match &kept.inputs {
            // Over p, then mapped to y by P.
            Some(held) => {
                let mut over_p = DMatrix::zeros(np, np);
                gemm(1.0, &jt, Op::N, &pt, Op::T, 0.0, &mut over_p);
                held.congruence_add(hess, &over_p);
            }
            None => {
                gemm(1.0, &jt, Op::N, &pt, Op::T, 0.0, &mut *hess);
                symmetrize(hess);
            }
        }
    }
    kept.nodes.second = fresh;
    kept.reused.1 = reuse;
    // The signals' own curvature: adjoint of h = Σⱼ A_rⱼᵀāⱼ on the held rows (sampled and
    // delayed steps), ω on the effort, and (delayed step) G's weights on the rows z⁺ copies.
    let rows = match kept.hold {
        Hold::Delayed { .. } => 4 * joints,
        _ => 2 * joints,
    };
    let mut adj_h = vec![0.0; rows];
    if kept.hold != Hold::Continuous {
        for (j, adj_j) in adj.iter().enumerate() {
            for (c, slot) in adj_h.iter_mut().take(2 * joints).enumerate() {
                *slot += column_dot(j, n + c, adj_j);
            }
        }
    }
    let effort_at = effort_row(kept.hold, joints);
    for r in 0..joints {
        adj_h[effort_at + r] += w.omega[r];
    }
    if matches!(kept.hold, Hold::Delayed { .. }) {
        for (slot, row) in readings_rows(joints).enumerate() {
            adj_h[row] += w.c_g[n + slot];
        }
    }
    let signals = LoopMap::new(closed_loop, layout, p, signal_map);
    let second = contracted_seconds(&signals, &kept.y, &adj_h, &signal_pattern.pairs);
    for (&(a, b), &h) in signal_pattern.pairs.iter().zip(&second) {
        hess[(a, b)] += h;
        if a != b {
            hess[(b, a)] += h;
        }
    }
}
