//! Stage derivatives: `f`, the effort `v` and the step increment `G` of one stage, their Jacobians
//! with respect to the stage inputs `y = (x, z, k, φ)` (`z`: the previous readings, in the
//! one-sample-delay game only), and the Hessian contracted with the adjoint,
//! `∇²(c_Gᵀ G + c_fᵀ f + ωᵀ v)`.
//!
//! Everything is evaluated through the core's generic loop code ([`ClosedLoop::rhs_and_effort`],
//! [`ClosedLoop::rhs_sampled`], [`ClosedLoop::held_signals`]) as flat maps of `y`
//! ([`super::stage_maps`]) with num-dual numbers ([`super::flat`]): Jacobians by one dual pass
//! per live input, one [`num_dual::HyperDual64`] pass per structurally non-zero Hessian entry. The loop is
//! linear in most inputs, so most entries vanish identically; the structure is found once per
//! engine (from exact evaluations at random points): a robot with denser coupling only gets
//! slower, never wrong. Adams steps differentiate `(f, v)` directly; RK4 steps by the chain rule
//! through their four evaluations ([`super::rk4_chain`]), a sampled step's evaluations by the
//! robot's own dynamics derivatives when it has them ([`super::robot_node`]).

use super::flat::Structure;
use super::flat::{contracted_seconds, jacobian};
use super::game::{Hold, StageKind};
use super::linalg::rows_copied;
use super::rk4_chain::{self, Rk4Chain, Rk4Nodes};
use super::robot_node::RobotNode;
use super::stage_maps::{LoopMap, Map, StagePatterns, flatten};
use crate::closed_loop::{ClosedLoop, LoopState};
use crate::controller::Gains;
use crate::faults::FaultVector;
use crate::robot::Manipulator;
use nalgebra::{DMatrix, DVector, SMatrix};

/// One stage input: an entry of the state, of the previous readings, of the gains, or of the
/// fault vector (flat indices in the column-major layouts `[q̂, q', υ]`, `[q̄ᵢ₋₁ − q_d, q̄'ᵢ₋₁]`,
/// `[KP, KD, KI]`, `[φp, φv, φa]`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Input {
    /// `x[j]`.
    X(usize),
    /// `z[j]`: the previous sample's readings (the one-sample-delay game only).
    Z(usize),
    /// `k[j]`.
    K(usize),
    /// `φ[j]`.
    Phi(usize),
}

/// Which inputs a stage is differentiated in, and their order
/// `y = [x; z (optional); k (optional); φ_active]`.
#[derive(Debug, Clone, PartialEq)]
pub struct Layout {
    /// Joints.
    pub joints: usize,
    /// Whether the gains are inputs (outer problem: `k` carried as constant augmented state).
    pub with_k: bool,
    /// Whether the augmented state carries the Adams history `h₀, h₁, h₂` (games with Adams
    /// steps). RK4 and sampled games never read it, so their `ζ = [x; k]`: a quarter of the
    /// dimension, up to 64× less work in the Riccati sweep.
    pub history: bool,
    /// Whether the stage state carries the previous sample's readings `z = [q̄ᵢ₋₁ − q_d; q̄'ᵢ₋₁]`
    /// (the one-sample-delay game, [`Hold::Delayed`]): the state block of `y` and `ζ` is
    /// `[x; z]` (5N), and `z⁺` the readings of the stage.
    pub previous_readings: bool,
    /// Active fault entries (flat indices into the `N×3` fault vector).
    pub faults: Vec<usize>,
    inputs: Vec<Input>,
}

impl Layout {
    /// Layout for `joints` joints, with or without the gains, with or without the Adams history,
    /// and the given active faults.
    pub fn new(joints: usize, with_k: bool, history: bool, faults: &[usize]) -> Self {
        let n = 3 * joints;
        let mut inputs: Vec<Input> = (0..n).map(Input::X).collect();
        if with_k {
            inputs.extend((0..n).map(Input::K));
        }
        inputs.extend(faults.iter().map(|&j| Input::Phi(j)));
        Layout {
            joints,
            with_k,
            history,
            previous_readings: false,
            faults: faults.to_vec(),
            inputs,
        }
    }
    /// The same layout with the previous readings `z` after `x` in the state block (the
    /// one-sample-delay game; never together with the Adams history).
    pub fn with_previous_readings(mut self) -> Self {
        assert!(!self.history, "the delay game has no Adams steps");
        if !self.previous_readings {
            let at = self.loop_n();
            let z = (0..2 * self.joints).map(Input::Z);
            self.inputs.splice(at..at, z);
            self.previous_readings = true;
        }
        self
    }
    /// Dimension of the state block of `y`: `3N` for `x`, `5N` for `[x; z]`.
    pub fn n(&self) -> usize {
        if self.previous_readings {
            5 * self.joints
        } else {
            3 * self.joints
        }
    }
    /// The loop's own state dimension `3N` (what one right-hand-side evaluation integrates).
    pub fn loop_n(&self) -> usize {
        3 * self.joints
    }
    /// Gain inputs (0 without gains).
    pub fn nk(&self) -> usize {
        if self.with_k { 3 * self.joints } else { 0 }
    }
    /// Fault inputs per stage.
    pub fn m(&self) -> usize {
        self.faults.len()
    }
    /// Number of inputs `|y|`.
    pub fn ny(&self) -> usize {
        self.inputs.len()
    }
    /// Start of the φ block in `y`.
    pub fn phi_start(&self) -> usize {
        self.n() + self.nk()
    }
    /// Extended state dimension: `x̂ = [x; h₀; h₁; h₂]` (4n) with the history, the state block
    /// (n) without.
    pub fn nz(&self) -> usize {
        if self.history { 4 * self.n() } else { self.n() }
    }
    /// Augmented state `ζ = [x̂; k]` dimension.
    pub fn nzeta(&self) -> usize {
        self.nz() + self.nk()
    }
    /// The inputs in order.
    pub fn inputs(&self) -> &[Input] {
        &self.inputs
    }
    /// Position of an input in `y`.
    pub fn index_of(&self, input: Input) -> Option<usize> {
        self.inputs.iter().position(|&i| i == input)
    }
    /// Where `y[a]` lives in `(ζ, φ)`: states at `0..n`, gains at `nz..`, faults at `nζ..`.
    pub fn q_index(&self, a: usize) -> usize {
        let n = self.n();
        if a < n {
            a
        } else if a < n + self.nk() {
            self.nz() + (a - n)
        } else {
            self.nzeta() + (a - n - self.nk())
        }
    }
    /// [`q_index`](Self::q_index) of every input before φ, in order: the sweeps that scatter a
    /// stage's `y`-vector into ζ find it once, not per stage and input.
    pub fn q_indices(&self) -> Vec<usize> {
        (0..self.phi_start()).map(|a| self.q_index(a)).collect()
    }
}

/// A stage's operating point `(x, z, k, φ)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Point<const N: usize> {
    /// State.
    pub x: LoopState<f64, N>,
    /// The previous sample's readings, columns `[q̄ᵢ₋₁ − q_d, q̄'ᵢ₋₁]` (read only by the
    /// one-sample-delay game; zero elsewhere).
    pub z: SMatrix<f64, N, 2>,
    /// Gains.
    pub k: Gains<f64, N>,
    /// Faults.
    pub phi: FaultVector<f64, N>,
}

/// The passes one stage's contracted Hessian takes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct SecondOrderPasses {
    /// Hyper-dual evaluations of the loop's maps (one per structurally non-zero pair).
    pub hyper_dual: usize,
    /// Dual evaluations of the robot's inverse-dynamics gradient (one per input of the forward
    /// dynamics' curvature, [`super::robot_node`]).
    pub gradient: usize,
}

/// Contraction weights of the stage Hessian: `∇²(c_Gᵀ G + c_fᵀ f + ωᵀ v)`.
#[derive(Debug, Clone)]
pub struct Contraction {
    /// Weight of `G` (used on RK4 steps only; Adams steps fold it into `c_f`).
    pub c_g: DVector<f64>,
    /// Weight of `f`.
    pub c_f: DVector<f64>,
    /// Weight of the effort `v`.
    pub omega: DVector<f64>,
}

/// Values, Jacobians and the contracted Hessian of one stage in a [`Layout`].
#[derive(Debug, Clone)]
pub struct StageDerivatives<const N: usize> {
    /// `f(x, k, φ)` (flat, length n; the rows of `z` are zero).
    pub f: DVector<f64>,
    /// Effort `v` (length N).
    pub v: DVector<f64>,
    /// `∂G/∂y` (n × ny).
    pub jg: DMatrix<f64>,
    /// `∂f/∂y` (n × ny).
    pub jf: DMatrix<f64>,
    /// `∂v/∂y` (N × ny).
    pub jv: DMatrix<f64>,
    /// `∇²_yy(c_Gᵀ G + c_fᵀ f + ωᵀ v)` (ny × ny, symmetric).
    pub hess: DMatrix<f64>,
    /// RK4 stages: what the first-order pass keeps for the chain-rule second order.
    rk4: Option<Rk4Chain<N>>,
}

impl<const N: usize> StageDerivatives<N> {
    /// Buffers for a layout: the values zeroed; the Jacobians empty until
    /// [`StageEngine::first_order`] sets them (an RK4 stage's chain builds its own, so zeroed
    /// buffers here would only be thrown away), and the Hessian until
    /// [`StageEngine::second_order`] does.
    pub fn new(layout: &Layout) -> Self {
        let (n, j) = (layout.n(), layout.joints);
        StageDerivatives {
            f: DVector::zeros(n),
            v: DVector::zeros(j),
            jg: DMatrix::zeros(0, 0),
            jf: DMatrix::zeros(0, 0),
            jv: DMatrix::zeros(0, 0),
            hess: DMatrix::zeros(0, 0),
            rk4: None,
        }
    }

    /// Whether this stage's RK4 evaluations, and their second derivatives, were taken from the
    /// [`Rk4Nodes`] given to [`StageEngine::first_order_reusing`].
    pub fn reused(&self) -> (bool, bool) {
        self.rk4.as_ref().map_or((false, false), |c| c.reused)
    }

    /// The RK4 right-hand-side evaluations of a sampled or one-sample-delay stage, for an outer
    /// build at the same point ([`StageEngine::first_order_reusing`]); `None` for other stages.
    pub fn take_nodes(&mut self) -> Option<Rk4Nodes<N>> {
        self.rk4.take().and_then(Rk4Chain::into_nodes)
    }
}

/// What an engine's sampled and one-sample-delay right-hand-side evaluations depend on besides
/// the loop and the point: the right-hand sides' structures, how the robot's own derivatives
/// feed them, and τ. Two engines of one loop with equal keys evaluate them alike, so one can take
/// the other's [`Rk4Nodes`].
#[derive(Debug, Clone, PartialEq)]
pub struct NodeKey {
    sampled: Structure,
    commanded: Structure,
    robot_node: Option<RobotNode>,
    commanded_node: Option<RobotNode>,
    tau: f64,
}

/// The stage-derivative engine of one loop: the loop, a layout and the structure of the loop's
/// maps in it.
#[derive(Debug, Clone)]
pub struct StageEngine<R, const N: usize> {
    closed_loop: ClosedLoop<R, N>,
    layout: Layout,
    patterns: StagePatterns,
    /// The sampled step by the robot's own dynamics derivatives, when it has them.
    robot_node: Option<RobotNode>,
    /// The one-sample-delay step likewise (layouts with the previous readings only).
    commanded_node: Option<RobotNode>,
    tau: f64,
}

impl<R: Manipulator<N> + Clone, const N: usize> StageEngine<R, N> {
    /// An engine for `layout` (detects the structure of the loop's maps in it once).
    pub fn new(closed_loop: &ClosedLoop<R, N>, layout: Layout, tau: f64) -> Self {
        assert_eq!(layout.joints, N);
        let patterns = StagePatterns::detect(closed_loop, &layout);
        let robot_node = RobotNode::new(closed_loop, &layout, false);
        let commanded_node = layout
            .previous_readings
            .then(|| RobotNode::new(closed_loop, &layout, true))
            .flatten();
        StageEngine {
            closed_loop: closed_loop.clone(),
            layout,
            patterns,
            robot_node,
            commanded_node,
            tau,
        }
    }

    /// What one stage's second order ([`second_order`](Self::second_order)) costs: hyper-dual
    /// passes of the loop's maps, and dual passes of the robot's inverse-dynamics gradient.
    pub fn second_order_passes(&self, kind: StageKind) -> SecondOrderPasses {
        match kind {
            StageKind::Adams { .. } => SecondOrderPasses {
                hyper_dual: self.patterns.adams.pairs.len(),
                gradient: 0,
            },
            StageKind::Rk4 { hold } => {
                rk4_chain::passes(&self.patterns, self.node_for(hold), hold, N)
            }
        }
    }

    /// The robot's own derivatives of the step's right-hand side, when it has them (the sampled
    /// and the one-sample-delay steps).
    fn node_for(&self, hold: Hold) -> Option<&RobotNode> {
        match hold {
            Hold::Continuous => None,
            Hold::Sampled => self.robot_node.as_ref(),
            Hold::Delayed { .. } => self.commanded_node.as_ref(),
        }
    }

    /// The key of this engine's RK4 right-hand-side evaluations ([`NodeKey`]).
    pub fn node_key(&self) -> NodeKey {
        NodeKey {
            sampled: self.patterns.sampled.clone(),
            commanded: self.patterns.commanded.clone(),
            robot_node: self.robot_node.clone(),
            commanded_node: self.commanded_node.clone(),
            tau: self.tau,
        }
    }

    /// Whether the sampled step is differentiated by the robot's own dynamics derivatives
    /// ([`super::robot_node`]) rather than by dual numbers through the loop.
    pub fn uses_robot_derivatives(&self) -> bool {
        self.robot_node.is_some()
    }

    /// The layout.
    pub fn layout(&self) -> &Layout {
        &self.layout
    }

    /// Fill `out` at point `p` of a stage of `kind`; `weights(v)` gives the contraction once the
    /// effort `v` is known (ω depends on it). [`first_order`](Self::first_order) then
    /// [`second_order`](Self::second_order).
    pub fn evaluate(
        &self,
        kind: StageKind,
        p: &Point<N>,
        weights: impl FnOnce(&DVector<f64>) -> Contraction,
        out: &mut StageDerivatives<N>,
    ) {
        self.first_order(kind, p, out);
        let w = weights(&out.v);
        self.second_order(kind, p, &w, out);
    }

    /// Fill the values `f`, `v` and the Jacobians `jf`, `jv`, `jg` of `out` (Adams steps: one
    /// `Dual64` pass per input; RK4 steps: by the chain rule, [`rk4_chain::first_order`]).
    /// Independent of the adjoint, so the stages can be evaluated in any order.
    pub fn first_order(&self, kind: StageKind, p: &Point<N>, out: &mut StageDerivatives<N>) {
        self.first_order_reusing(kind, p, out, None);
    }

    /// [`first_order`](Self::first_order), taking an RK4 stage's right-hand-side evaluations
    /// from `reuse` where they were evaluated at the same points (by an engine with the same
    /// [`NodeKey`], [`StageDerivatives::take_nodes`]); the result is the same to the bit.
    pub fn first_order_reusing(
        &self,
        kind: StageKind,
        p: &Point<N>,
        out: &mut StageDerivatives<N>,
        reuse: Option<Rk4Nodes<N>>,
    ) {
        let cl = &self.closed_loop;
        let nl = self.layout.loop_n();
        match kind {
            StageKind::Adams { g, .. } => {
                let (f, v) = cl.rhs_and_effort(&p.x, &p.k, &p.phi);
                out.f.copy_from_slice(f.as_slice());
                out.v.copy_from_slice(v.as_slice());
                out.rk4 = None;
                let map = LoopMap::new(cl, &self.layout, p, Map::Loop);
                let y = flatten(&self.layout, p);
                let n = self.layout.n();
                // f and v come from rhs_and_effort above: the Jacobian alone.
                let jac = jacobian(&map, &y, Some(&self.patterns.adams.live), n + N);
                out.jf = rows_copied(&jac, 0..n);
                out.jv = rows_copied(&jac, n..n + N);
                out.jg = &out.jf * g;
            }
            StageKind::Rk4 { hold } => {
                let (jg, jf, jv, kept) = rk4_chain::first_order(
                    cl,
                    &self.layout,
                    &self.patterns,
                    self.node_for(hold),
                    hold,
                    self.tau,
                    p,
                    reuse,
                );
                if matches!(hold, Hold::Delayed { .. }) {
                    // The delay loop's own f = k₁ and effort (rhs_and_effort is the undelayed loop's).
                    let (f, v) = &kept.values;
                    out.f.as_mut_slice().fill(0.0);
                    out.f.rows_mut(0, nl).copy_from_slice(f);
                    out.v.copy_from_slice(v);
                } else {
                    let (f, v) = cl.rhs_and_effort(&p.x, &p.k, &p.phi);
                    out.f.rows_mut(0, nl).copy_from_slice(f.as_slice());
                    out.v.copy_from_slice(v.as_slice());
                }
                out.jg = jg;
                out.jf = jf;
                out.jv = jv;
                out.rk4 = Some(kept);
            }
        }
    }

    /// Fill the contracted Hessian `hess` of `out`: `∇²(c_Gᵀ G + c_fᵀ f + ωᵀ v)` with the weights
    /// `w` (Adams steps: one `HyperDual64` pass per structurally non-zero pair; RK4 steps: by the
    /// chain rule from `out`'s first order, [`rk4_chain::second_order`]).
    pub fn second_order(
        &self,
        kind: StageKind,
        p: &Point<N>,
        w: &Contraction,
        out: &mut StageDerivatives<N>,
    ) {
        let cl = &self.closed_loop;
        match kind {
            StageKind::Adams { g, .. } => {
                let ny = self.layout.ny();
                out.hess = DMatrix::zeros(ny, ny);
                let map = LoopMap::new(cl, &self.layout, p, Map::Loop);
                let y = flatten(&self.layout, p);
                let weight: Vec<f64> = (0..w.c_f.len())
                    .map(|r| w.c_f[r] + g * w.c_g[r])
                    .chain(w.omega.iter().copied())
                    .collect();
                let pairs = &self.patterns.adams.pairs;
                let second = contracted_seconds(&map, &y, &weight, pairs);
                for (&(a, b), &h) in pairs.iter().zip(&second) {
                    out.hess[(a, b)] = h;
                    out.hess[(b, a)] = h;
                }
            }
            StageKind::Rk4 { hold } => {
                let mut kept = out
                    .rk4
                    .take()
                    .expect("first_order runs before second_order on an RK4 stage");
                rk4_chain::second_order(
                    cl,
                    &self.layout,
                    &self.patterns,
                    self.tau,
                    self.node_for(hold),
                    p,
                    &mut kept,
                    w,
                    &mut out.hess,
                );
                out.rk4 = Some(kept);
            }
        }
    }
}
