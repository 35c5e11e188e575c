//! Stage derivatives: `f`, the effort `v` and the step increment `G` of one stage, their Jacobians
//! with respect to the stage inputs `y = (x, k, φ)`, and the Hessian contracted with the adjoint,
//! `∇²(c_Gᵀ G + c_fᵀ f + ωᵀ v)`.
//!
//! Everything is evaluated through the core's generic loop code ([`ClosedLoop::rhs_and_effort`],
//! [`rk4::step_with`]) with num-dual numbers: one [`Dual64`] evaluation per Jacobian column and one
//! [`HyperDual64`] evaluation per Hessian entry. The loop is linear in most inputs, so most Hessian
//! entries vanish identically; [`HessianPattern`] finds the structurally non-zero pairs once (from
//! exact hyper-dual evaluations at random points) and only those are evaluated per stage. For the
//! cylindrical robot that is 9 of the 120 entries over `(x, φ)` (10 of 171 with actuator faults;
//! 27 of 300 over `(x, k, φ)`): a robot with denser coupling
//! only gets slower, never wrong.

use super::game::StageKind;
use crate::closed_loop::{ClosedLoop, LoopState};
use crate::controller::Gains;
use crate::faults::FaultVector;
use crate::integrators::rk4;
use crate::robot::Manipulator;
use crate::scalar::Real;
use nalgebra::{DMatrix, DVector, SVector};
use num_dual::{Dual64, HyperDual64};
use rand::{Rng, SeedableRng};

/// One stage input: an entry of the state, of the gains, or of the fault vector (flat indices in
/// the column-major `N×3` layouts `[q̂, q', υ]`, `[KP, KD, KI]`, `[φp, φv, φa]`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Input {
    /// `x[j]`.
    X(usize),
    /// `k[j]`.
    K(usize),
    /// `φ[j]`.
    Phi(usize),
}

/// Which inputs a stage is differentiated in, and their order `y = [x; k (optional); φ_active]`.
#[derive(Debug, Clone, PartialEq)]
pub struct Layout {
    /// Joints.
    pub joints: usize,
    /// Whether the gains are inputs (outer problem: `k` carried as constant augmented state).
    pub with_k: bool,
    /// Active fault entries (flat indices into the `N×3` fault vector).
    pub faults: Vec<usize>,
    inputs: Vec<Input>,
}

impl Layout {
    /// Layout for `joints` joints, with or without the gains, and the given active faults.
    pub fn new(joints: usize, with_k: bool, faults: &[usize]) -> Self {
        let n = 3 * joints;
        let mut inputs: Vec<Input> = (0..n).map(Input::X).collect();
        if with_k {
            inputs.extend((0..n).map(Input::K));
        }
        inputs.extend(faults.iter().map(|&j| Input::Phi(j)));
        Layout {
            joints,
            with_k,
            faults: faults.to_vec(),
            inputs,
        }
    }
    /// State dimension `n = 3N`.
    pub fn n(&self) -> usize {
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
    /// Extended state `x̂ = [x; h₀; h₁; h₂]` dimension (4n).
    pub fn nz(&self) -> usize {
        4 * self.n()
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
}

/// The structurally non-zero second derivatives of `(f, v)` over all inputs `(x, k, φ)`.
#[derive(Debug, Clone, PartialEq)]
pub struct HessianPattern {
    pairs: Vec<(Input, Input)>,
}

impl HessianPattern {
    /// Detect the pattern of a loop from exact hyper-dual evaluations at three random points: an
    /// entry counts when any output's second derivative is non-zero at any of them (an analytic
    /// function whose derivative vanishes at random points vanishes identically).
    pub fn detect<R: Manipulator<N>, const N: usize>(closed_loop: &ClosedLoop<R, N>) -> Self {
        let n = 3 * N;
        let all: Vec<Input> = (0..n)
            .map(Input::X)
            .chain((0..n).map(Input::K))
            .chain((0..n).map(Input::Phi))
            .collect();
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(0x5eed);
        let points: Vec<Point<N>> = (0..3)
            .map(|_| Point {
                x: LoopState::from_fn(|_, _| rng.random_range(-1.0..1.0)),
                k: Gains::from_columns(&nalgebra::SMatrix::<f64, N, 3>::from_fn(|_, _| {
                    rng.random_range(0.5..2.0)
                })),
                phi: FaultVector::from_fn(|_, _| rng.random_range(-1.0..1.0)),
            })
            .collect();
        let mut pairs = Vec::new();
        for (ia, &a) in all.iter().enumerate() {
            for &b in &all[ia..] {
                let nonzero = points.iter().any(|p| {
                    let (f, v) = hyper_eval(closed_loop, p, a, b);
                    f.iter().chain(v.iter()).any(|d| d.eps1eps2 != 0.0)
                });
                if nonzero {
                    pairs.push((a, b));
                }
            }
        }
        HessianPattern { pairs }
    }

    /// The non-zero pairs `(a, b)` (each unordered pair once).
    pub fn pairs(&self) -> &[(Input, Input)] {
        &self.pairs
    }

    /// The pairs present in a layout, as `y` indices.
    pub fn in_layout(&self, layout: &Layout) -> Vec<(usize, usize)> {
        self.pairs
            .iter()
            .filter_map(|&(a, b)| Some((layout.index_of(a)?, layout.index_of(b)?)))
            .collect()
    }
}

/// A stage's operating point `(x, k, φ)`.
#[derive(Debug, Clone, Copy)]
pub struct Point<const N: usize> {
    /// State.
    pub x: LoopState<f64, N>,
    /// Gains.
    pub k: Gains<f64, N>,
    /// Faults.
    pub phi: FaultVector<f64, N>,
}

/// Lift a point to scalar `D`; `seeds` replace the listed inputs by dual numbers.
fn lift_point<D: Real, const N: usize>(
    p: &Point<N>,
    seeds: &[(Input, D)],
) -> (LoopState<D, N>, Gains<D, N>, FaultVector<D, N>) {
    let mut x = p.x.map(D::from);
    let mut k = p.k.as_columns().map(D::from);
    let mut phi = p.phi.map(D::from);
    for &(input, d) in seeds {
        match input {
            Input::X(j) => x.as_mut_slice()[j] = d,
            Input::K(j) => k.as_mut_slice()[j] = d,
            Input::Phi(j) => phi.as_mut_slice()[j] = d,
        }
    }
    (x, Gains::from_columns(&k), phi)
}

/// `(f, v)` with hyper-dual seeds on inputs `a` (ε₁) and `b` (ε₂).
fn hyper_eval<R: Manipulator<N>, const N: usize>(
    cl: &ClosedLoop<R, N>,
    p: &Point<N>,
    a: Input,
    b: Input,
) -> (LoopState<HyperDual64, N>, SVector<HyperDual64, N>) {
    let (x, k, phi) = lift_point::<HyperDual64, N>(p, &hyper_seeds(p, a, b));
    cl.rhs_and_effort(&x, &k, &phi)
}

fn input_value<const N: usize>(p: &Point<N>, input: Input) -> f64 {
    match input {
        Input::X(j) => p.x.as_slice()[j],
        Input::K(j) => p.k.as_columns().as_slice()[j],
        Input::Phi(j) => p.phi.as_slice()[j],
    }
}

fn hyper_seeds<const N: usize>(p: &Point<N>, a: Input, b: Input) -> Vec<(Input, HyperDual64)> {
    let va = input_value(p, a);
    if a == b {
        vec![(a, HyperDual64::new(va, 1.0, 1.0, 0.0))]
    } else {
        let vb = input_value(p, b);
        vec![
            (a, HyperDual64::new(va, 1.0, 0.0, 0.0)),
            (b, HyperDual64::new(vb, 0.0, 1.0, 0.0)),
        ]
    }
}

fn dual_seed<const N: usize>(p: &Point<N>, a: Input) -> [(Input, Dual64); 1] {
    [(a, Dual64::new(input_value(p, a), 1.0))]
}

/// `(G, f, v)` of a stage over scalar `D`; `G` only for RK4 steps (for Adams steps `G = g·f`).
#[inline(always)]
fn outputs<D: Real, R: Manipulator<N>, const N: usize>(
    cl: &ClosedLoop<R, N>,
    kind: StageKind,
    tau: f64,
    x: &LoopState<D, N>,
    k: &Gains<D, N>,
    phi: &FaultVector<D, N>,
) -> (Option<LoopState<D, N>>, LoopState<D, N>, SVector<D, N>) {
    let (f, v) = cl.rhs_and_effort(x, k, phi);
    let g = match kind {
        StageKind::Rk4 { sampled: false } => {
            Some(rk4::step_with(|x| cl.rhs(x, k, phi), x, tau, Some(f)) - x)
        }
        StageKind::Rk4 { sampled: true } => {
            let held = cl.signals(x, k, phi);
            Some(rk4::step_with(|y| cl.rhs_held(y, &held, phi), x, tau, Some(f)) - x)
        }
        StageKind::Adams { .. } => None,
    };
    (g, f, v)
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
pub struct StageDerivatives {
    /// `f(x, k, φ)` (flat, length n).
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
}

impl StageDerivatives {
    /// Zeroed buffers for a layout.
    pub fn new(layout: &Layout) -> Self {
        let (n, ny, j) = (layout.n(), layout.ny(), layout.joints);
        StageDerivatives {
            f: DVector::zeros(n),
            v: DVector::zeros(j),
            jg: DMatrix::zeros(n, ny),
            jf: DMatrix::zeros(n, ny),
            jv: DMatrix::zeros(j, ny),
            hess: DMatrix::zeros(ny, ny),
        }
    }
}

/// The stage-derivative engine of one loop: the loop, its Hessian pattern and a layout.
#[derive(Debug, Clone)]
pub struct StageEngine<R, const N: usize> {
    closed_loop: ClosedLoop<R, N>,
    layout: Layout,
    /// Non-zero `(a, b)` pairs of `(f, v)` in this layout.
    pairs: Vec<(usize, usize)>,
    tau: f64,
}

impl<R: Manipulator<N> + Clone, const N: usize> StageEngine<R, N> {
    /// An engine for `layout`, with the loop's Hessian pattern.
    pub fn new(
        closed_loop: &ClosedLoop<R, N>,
        layout: Layout,
        pattern: &HessianPattern,
        tau: f64,
    ) -> Self {
        assert_eq!(layout.joints, N);
        let pairs = pattern.in_layout(&layout);
        StageEngine {
            closed_loop: closed_loop.clone(),
            layout,
            pairs,
            tau,
        }
    }

    /// The layout.
    pub fn layout(&self) -> &Layout {
        &self.layout
    }

    /// The value `v` (effort) and `f` at a point, in f64.
    pub fn values(&self, p: &Point<N>) -> (LoopState<f64, N>, SVector<f64, N>) {
        self.closed_loop.rhs_and_effort(&p.x, &p.k, &p.phi)
    }

    /// Fill `out` at point `p` of a stage of `kind`; `weights(v)` gives the contraction once the
    /// effort `v` is known (ω depends on it). [`first_order`](Self::first_order) then
    /// [`second_order`](Self::second_order).
    pub fn evaluate(
        &self,
        kind: StageKind,
        p: &Point<N>,
        weights: impl FnOnce(&DVector<f64>) -> Contraction,
        out: &mut StageDerivatives,
    ) {
        self.first_order(kind, p, out);
        let w = weights(&out.v);
        self.second_order(kind, p, &w, out);
    }

    /// Fill the values `f`, `v` and the Jacobians `jf`, `jv`, `jg` of `out` (one `Dual64` pass
    /// per input). Independent of the adjoint, so the stages can be evaluated in any order.
    pub fn first_order(&self, kind: StageKind, p: &Point<N>, out: &mut StageDerivatives) {
        let cl = &self.closed_loop;
        let tau = self.tau;
        let (f, v) = cl.rhs_and_effort(&p.x, &p.k, &p.phi);
        out.f.copy_from_slice(f.as_slice());
        out.v.copy_from_slice(v.as_slice());
        let inputs = self.layout.inputs();
        for (col, &input) in inputs.iter().enumerate() {
            let (x, k, phi) = lift_point::<Dual64, N>(p, &dual_seed(p, input));
            let (g, f, v) = outputs(cl, kind, tau, &x, &k, &phi);
            for (r, d) in f.iter().enumerate() {
                out.jf[(r, col)] = d.eps;
            }
            for (r, d) in v.iter().enumerate() {
                out.jv[(r, col)] = d.eps;
            }
            match (kind, g) {
                (StageKind::Adams { g: gw, .. }, _) => {
                    for r in 0..f.len() {
                        out.jg[(r, col)] = gw * out.jf[(r, col)];
                    }
                }
                (StageKind::Rk4 { .. }, Some(g)) => {
                    for (r, d) in g.iter().enumerate() {
                        out.jg[(r, col)] = d.eps;
                    }
                }
                (StageKind::Rk4 { .. }, None) => unreachable!("RK4 stages return G"),
            }
        }
    }

    /// Fill the contracted Hessian `hess` of `out`: `∇²(c_Gᵀ G + c_fᵀ f + ωᵀ v)` with the weights
    /// `w` (one `HyperDual64` pass per structurally non-zero pair).
    pub fn second_order(
        &self,
        kind: StageKind,
        p: &Point<N>,
        w: &Contraction,
        out: &mut StageDerivatives,
    ) {
        let cl = &self.closed_loop;
        let tau = self.tau;
        let inputs = self.layout.inputs();
        out.hess.fill(0.0);
        let c_f: Vec<f64> = match kind {
            StageKind::Adams { g, .. } => {
                (0..w.c_f.len()).map(|r| w.c_f[r] + g * w.c_g[r]).collect()
            }
            StageKind::Rk4 { .. } => w.c_f.iter().copied().collect(),
        };
        let contract = |g: &Option<LoopState<HyperDual64, N>>,
                        f: &LoopState<HyperDual64, N>,
                        v: &SVector<HyperDual64, N>| {
            let mut s = 0.0;
            for (r, d) in f.iter().enumerate() {
                s += c_f[r] * d.eps1eps2;
            }
            for (r, d) in v.iter().enumerate() {
                s += w.omega[r] * d.eps1eps2;
            }
            if let Some(g) = g {
                for (r, d) in g.iter().enumerate() {
                    s += w.c_g[r] * d.eps1eps2;
                }
            }
            s
        };
        let mut fill_pair = |a: usize, b: usize| {
            let (x, k, phi) =
                lift_point::<HyperDual64, N>(p, &hyper_seeds(p, inputs[a], inputs[b]));
            let (g, f, v) = outputs(cl, kind, tau, &x, &k, &phi);
            let h = contract(&g, &f, &v);
            out.hess[(a, b)] = h;
            out.hess[(b, a)] = h;
        };
        match kind {
            StageKind::Adams { .. } => {
                for &(a, b) in &self.pairs {
                    fill_pair(a, b);
                }
            }
            StageKind::Rk4 { .. } => {
                // The RK4 composite couples inputs through its stages: every pair is evaluated.
                for a in 0..inputs.len() {
                    for b in a..inputs.len() {
                        fill_pair(a, b);
                    }
                }
            }
        }
    }
}
