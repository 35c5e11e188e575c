//! The second-order model of `J_μ` along a trajectory: per stage the linearised stage map and the
//! Hessian of the Lagrangian, built in one backward (adjoint) sweep.
//!
//! Stage map (SPEC §3, [`StageKind`]): `ζ = [x; h₀; h₁; h₂; k]`,
//! `ζ⁺ = Π ζ + E Y(y)`, `y = (x, k, φ)`, `Y = [G; f]`, where `Π` is constant (identity on x, the
//! history weights `c`, the shift, `k⁺ = k`) and `E` puts `G` into `x⁺` and `f` into `h₀⁺` (and into
//! `h₁⁺`, `h₂⁺` when the history is filled). Games without Adams steps (RK4, sampled) drop the
//! history: `ζ = [x; k]`, `Π` the identity and `E` puts `G` into `x⁺` only; the one-sample-delay
//! game's state block also carries the previous readings, `ζ = [x; z; k]`, and its `G` has the
//! rows `z⁺ − z`. Adjoint (λ of the constraint `ζᵢ₊₁ = Φᵢ(ζᵢ, φᵢ)`):
//!
//! ```text
//! λ_N = ∇ℓ_N,   λᵢ = Πᵀλᵢ₊₁ + Sᵀ(Y_yᵀ Eᵀλᵢ₊₁ + ∇_y ℓᵢ),   ∂J/∂φᵢ = (Y_yᵀ Eᵀλᵢ₊₁ + ∇_y ℓᵢ)_φ
//! ```
//!
//! and the stage Lagrangian Hessian `Lᵢ = ∇²_yy ℓᵢ + ∇²_yy (λᵢ₊₁ᵀ E Y)` — the dynamics' second-order
//! term that the paper's eqs. 64–71 drop. With `δζ⁺ = Πδζ + E Y_y δy`, the exact Hessian of the
//! reduced objective is `δφᵀ H δφ = Σᵢ δyᵢᵀ Lᵢ δyᵢ + δx_Nᵀ ∇²ℓ_N δx_N`; [`super::riccati`] and
//! [`super::hessian`] both work from this model.

use super::game::{Game, StageKind};
use super::linalg::{Op, gemm};
use super::mu_terms::{Block, MuTerms, StageMuTerms, block_mut, flat_faults, stage_terms};
use super::parallel::pipelined_backward;
use super::riccati::{BackwardSweep, CertificateFailure, Riccati};
use super::rk4_chain::Rk4Nodes;
use super::stage::{Contraction, Layout, NodeKey, Point, StageDerivatives, StageEngine};
use crate::closed_loop::LoopState;
use crate::controller::Gains;
use crate::faults::FaultVector;
use crate::robot::Manipulator;
use nalgebra::{DMatrix, DVector};

/// One stage of the model.
#[derive(Debug, Clone)]
pub struct StageModel {
    /// The step's linear structure.
    pub kind: StageKind,
    /// `Y_y = [∂G/∂y; ∂f/∂y]` (2n × ny).
    pub yy: DMatrix<f64>,
    /// Lagrangian Hessian `Lᵢ` over `y` (ny × ny).
    pub lyy: DMatrix<f64>,
    /// `∇_y ℓᵢ` (ny).
    pub ly: DVector<f64>,
}

impl StageModel {
    /// The rows and columns `keep` of this stage's inputs ([`Model::without_gains`]).
    fn cut(&self, keep: &[usize]) -> StageModel {
        StageModel {
            kind: self.kind,
            yy: self.yy.select_columns(keep),
            lyy: DMatrix::from_fn(keep.len(), keep.len(), |a, b| self.lyy[(keep[a], keep[b])]),
            ly: self.ly.select_rows(keep),
        }
    }
}

/// Where the inputs of the layout without gains sit in the layout with them.
fn gain_free_inputs(outer: &Layout, inner: &Layout) -> Vec<usize> {
    inner
        .inputs()
        .iter()
        .map(|&input| {
            outer
                .index_of(input)
                .expect("the inner layout's inputs are the outer layout's")
        })
        .collect()
}

/// The model of a whole trajectory.
#[derive(Debug, Clone)]
pub struct Model {
    /// Input layout of every stage.
    pub layout: Layout,
    /// Stages `0 … N−1`.
    pub stages: Vec<StageModel>,
    /// `∇²ℓ_N` on x (n × n): `2·Qf` on the q̂ block.
    pub terminal_hess: DMatrix<f64>,
    /// `∇ℓ_N` on x (n).
    pub terminal_grad: DVector<f64>,
    /// `λ₀` (nζ): its gain part is `∂J/∂k` (Danskin's gradient at the current φ).
    pub lambda0: DVector<f64>,
    /// `∂J/∂φᵢ` per stage (m each).
    pub grad_phi: Vec<DVector<f64>>,
    /// The μ-dependent entries without μ, and the point of the build: the same model at another
    /// μ is [`Model::at_mu`].
    pub mu_terms: MuTerms,
}

impl Model {
    /// `∂J/∂k` (empty without gains in the layout).
    pub fn grad_k(&self) -> DVector<f64> {
        let nz = self.layout.nz();
        self.lambda0.rows(nz, self.layout.nk()).into_owned()
    }

    /// `‖∇_φ J‖` in the L² sense of SPEC §5: `(Σᵢ ‖∂J/∂φᵢ‖²/τ)^{1/2}`, the norm of the gradient's
    /// function-space representer (independent of N).
    pub fn residual(&self, tau: f64) -> f64 {
        (self.grad_phi.iter().map(|g| g.norm_squared()).sum::<f64>() / tau).sqrt()
    }

    /// The model over `(x, φ)` inside this one over `(x, k, φ)`: every stage's rows and columns
    /// of the inputs other than the gains, and `λ₀` without its gain part. Each kept entry is
    /// computed from the same numbers in the same order in both layouts (the gains' columns are
    /// separate columns of every product), so the cut equals the build over `inner` at the same
    /// point to the bit (`tests/synthesis_derivatives.rs` checks it); the inner solve uses it when
    /// its last build is made over `(x, k, φ)` for the outer step ([`super::inner`]).
    pub fn without_gains(&self, inner: &Layout) -> Model {
        assert!(
            self.layout.with_k && !inner.with_k,
            "the cut goes from the outer layout to the inner one"
        );
        let keep = gain_free_inputs(&self.layout, inner);
        let stages = self.stages.iter().map(|s| s.cut(&keep)).collect();
        self.cut_with(inner, stages)
    }

    /// The cut of [`without_gains`](Self::without_gains) with its stages already cut.
    fn cut_with(&self, inner: &Layout, stages: Vec<StageModel>) -> Model {
        Model {
            layout: inner.clone(),
            stages,
            terminal_hess: self.terminal_hess.clone(),
            terminal_grad: self.terminal_grad.clone(),
            lambda0: self.lambda0.rows(0, inner.nzeta()).into_owned(),
            grad_phi: self.grad_phi.clone(),
            mu_terms: self.mu_terms.clone(),
        }
    }
}

/// `out = Π v` (forward map of the constant part).
pub fn pi_apply(kind: StageKind, layout: &Layout, v: &DVector<f64>, out: &mut DVector<f64>) {
    let n = layout.n();
    out.as_mut_slice().fill(0.0);
    if layout.history {
        let c = kind.history_weights();
        let fill = kind.fills();
        for r in 0..n {
            out[r] = v[r] + c[0] * v[n + r] + c[1] * v[2 * n + r] + c[2] * v[3 * n + r];
            if !fill {
                out[2 * n + r] = v[n + r];
                out[3 * n + r] = v[2 * n + r];
            }
        }
    } else {
        out.rows_mut(0, n).copy_from(&v.rows(0, n));
    }
    let nz = layout.nz();
    for r in 0..layout.nk() {
        out[nz + r] = v[nz + r];
    }
}

/// `out = Πᵀ v`.
pub fn pi_transpose(kind: StageKind, layout: &Layout, v: &DVector<f64>, out: &mut DVector<f64>) {
    let n = layout.n();
    if layout.history {
        let c = kind.history_weights();
        let fill = kind.fills();
        for r in 0..n {
            let vx = v[r];
            out[r] = vx;
            out[n + r] = c[0] * vx + if fill { 0.0 } else { v[2 * n + r] };
            out[2 * n + r] = c[1] * vx + if fill { 0.0 } else { v[3 * n + r] };
            out[3 * n + r] = c[2] * vx;
        }
    } else {
        out.rows_mut(0, n).copy_from(&v.rows(0, n));
    }
    let nz = layout.nz();
    for r in 0..layout.nk() {
        out[nz + r] = v[nz + r];
    }
}

/// The weight of `f` in `vᵀ ζ⁺`: the history slots `f` enters (zero without a history).
fn f_weight(kind: StageKind, layout: &Layout, v: &DVector<f64>, r: usize) -> f64 {
    let n = layout.n();
    match (layout.history, kind.fills()) {
        (false, _) => 0.0,
        (true, true) => v[n + r] + v[2 * n + r] + v[3 * n + r],
        (true, false) => v[n + r],
    }
}

/// `Eᵀ v` (2n): the weights of `[G; f]` in `vᵀ ζ⁺`.
pub fn e_transpose(kind: StageKind, layout: &Layout, v: &DVector<f64>, out: &mut DVector<f64>) {
    let n = layout.n();
    for r in 0..n {
        out[r] = v[r];
        out[n + r] = f_weight(kind, layout, v, r);
    }
}

/// The rows of `w = [δG; δf]` that [`e_add`] reads: all 2n with a history, only `δG`'s n
/// without one (`f` enters `ζ⁺` only through the history). Products that feed `e_add` compute
/// just these rows (each row is its own sum, so the others' absence changes no bit).
pub fn e_rows(layout: &Layout) -> usize {
    if layout.history {
        2 * layout.n()
    } else {
        layout.n()
    }
}

/// `out += E w` for `w = [δG; δf]` (2n; only its first [`e_rows`] are read).
pub fn e_add(kind: StageKind, layout: &Layout, w: &DVector<f64>, out: &mut DVector<f64>) {
    let n = layout.n();
    for r in 0..n {
        out[r] += w[r];
        if layout.history {
            out[n + r] += w[n + r];
            if kind.fills() {
                out[2 * n + r] += w[n + r];
                out[3 * n + r] += w[n + r];
            }
        }
    }
}

/// Where a model is built: the game, the engine (whose layout says which inputs the stages are
/// differentiated in), the gains, the faults and the rollout along which the stages are
/// evaluated.
#[derive(Debug)]
pub struct BuildPoint<'a, R, const N: usize> {
    /// The game (stage kinds, weights, τ).
    pub game: &'a Game<R, N>,
    /// The stage-derivative engine (its layout: inner or outer).
    pub engine: &'a StageEngine<R, N>,
    /// Gains.
    pub k: &'a Gains<f64, N>,
    /// Faults per stage.
    pub phi: &'a [FaultVector<f64, N>],
    /// The rollout's states `x₀ … x_N`.
    pub states: &'a [LoopState<f64, N>],
}

/// The RK4 right-hand-side evaluations of a build's sampled and one-sample-delay stages
/// ([`Rk4Nodes`]): they do not depend on whether the gains are inputs, so the outer Newton
/// step's build at the point of the inner solve's last build takes them from it
/// ([`BuildPoint::with_backward`]) instead of evaluating them again.
#[derive(Debug, Clone)]
pub struct NodeCache<const N: usize> {
    key: NodeKey,
    stages: Vec<Option<Rk4Nodes<N>>>,
}

impl<const N: usize> NodeCache<N> {
    /// Stages whose evaluations are kept.
    pub fn stages_kept(&self) -> usize {
        self.stages.iter().filter(|s| s.is_some()).count()
    }
}

/// How much of a build came from a [`NodeCache`]: stages whose four right-hand-side
/// evaluations were reused, and stages whose evaluations' second derivatives were too.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct NodeReuse {
    /// Stages with all four evaluations (values and Jacobians) from the cache.
    pub evaluations: usize,
    /// Stages with all four evaluations' contracted second derivatives from the cache.
    pub second_derivatives: usize,
}

/// A model with its exact backward pass ([`backward`](super::riccati::backward) with ν = 0: the
/// Newton step and the certificate), and what its RK4 evaluations leave for another build at the
/// same point.
#[derive(Debug)]
pub struct Built<const N: usize> {
    /// The model.
    pub model: Model,
    /// The backward pass, or the stage where the certificate failed.
    pub riccati: Result<Riccati, CertificateFailure>,
    /// This build's evaluations, when asked to keep them.
    pub nodes: Option<NodeCache<N>>,
    /// What came from the cache the build was given.
    pub reused: NodeReuse,
}

/// Build the model of `J_μ` at gains `k` and faults `φ` along the rollout `states`.
///
/// Three passes, the same arithmetic as one sweep: (1) every stage's values and Jacobians, and
/// what of its cost does not depend on the adjoint (`∇ℓᵢ`, `Y_y`, the effort's weight ω), in
/// parallel; (2) the backward adjoint sweep, the only sequential part, which gives each stage its
/// contraction weights from `λᵢ₊₁` and `∂J/∂φᵢ`; (3) every stage's contracted Hessian and
/// Lagrangian Hessian, in parallel. The passes overlap, stage by stage in descending order
/// (`parallel::pipelined_backward`). Stages are independent in (1) and (3), so the result does not
/// depend on the number of threads ([`default_threads`]; [`build_on`] takes it explicitly).
pub fn build<R: Manipulator<N> + Clone, const N: usize>(
    game: &Game<R, N>,
    engine: &StageEngine<R, N>,
    k: &Gains<f64, N>,
    phi: &[FaultVector<f64, N>],
    states: &[LoopState<f64, N>],
) -> Model {
    build_on(game, engine, k, phi, states, default_threads())
}

/// The threads [`build`] uses: `FAULTPID_THREADS` if set to a positive integer, else one per core.
pub fn default_threads() -> usize {
    std::env::var("FAULTPID_THREADS")
        .ok()
        .and_then(|v| v.parse::<usize>().ok())
        .filter(|&n| n > 0)
        .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()))
}

/// [`build`] on `threads` threads (the result is the same, bit for bit, for any number).
pub fn build_on<R: Manipulator<N> + Clone, const N: usize>(
    game: &Game<R, N>,
    engine: &StageEngine<R, N>,
    k: &Gains<f64, N>,
    phi: &[FaultVector<f64, N>],
    states: &[LoopState<f64, N>],
    threads: usize,
) -> Model {
    let at = BuildPoint {
        game,
        engine,
        k,
        phi,
        states,
    };
    build_with(&at, threads, None, None, false, false)
        .model
        .expect("a build that does not stop is complete")
}

/// [`BuildPoint::with_backward`] on `threads` threads, without a cache.
pub fn build_with_backward_on<R: Manipulator<N> + Clone, const N: usize>(
    game: &Game<R, N>,
    engine: &StageEngine<R, N>,
    k: &Gains<f64, N>,
    phi: &[FaultVector<f64, N>],
    states: &[LoopState<f64, N>],
    threads: usize,
) -> (Model, Result<Riccati, CertificateFailure>) {
    let at = BuildPoint {
        game,
        engine,
        k,
        phi,
        states,
    };
    let built = at.with_backward(threads, None, false);
    (built.model, built.riccati)
}

impl<R: Manipulator<N> + Clone, const N: usize> BuildPoint<'_, R, N> {
    /// The model and the exact backward pass on it, the sweep running behind the build: the
    /// build's passes run in descending stage order and overlap, and the calling thread takes
    /// each stage's Riccati step as soon as that stage is done (`parallel::pipelined_backward`).
    /// Stages whose evaluations `reuse` holds at the same points take them from it (a cache from
    /// an engine with another [`NodeKey`] is ignored); with `keep`, this build's own are returned.
    /// Model and sweep are the same to the bit as [`build_on`] then
    /// [`backward`](super::riccati::backward), on any number of threads, with or without the
    /// cache.
    pub fn with_backward(
        &self,
        threads: usize,
        reuse: Option<NodeCache<N>>,
        keep: bool,
    ) -> Built<N> {
        self.streamed(threads, reuse, keep, false)
            .expect("a build that does not stop is complete")
    }

    /// [`with_backward`](Self::with_backward) for a caller that has no use for a model whose
    /// certificate fails: the build stops at the failing stage (the stages below it are not
    /// computed), and the failure is all it returns. The sweep behind the build finds the failure
    /// at the same stage as [`backward`](super::riccati::backward) on the whole model would.
    pub fn with_backward_or_stop(
        &self,
        threads: usize,
        reuse: Option<NodeCache<N>>,
        keep: bool,
    ) -> Result<Built<N>, CertificateFailure> {
        let built = self.streamed(threads, reuse, keep, true)?;
        match built.riccati {
            Err(failure) => Err(failure),
            Ok(_) => Ok(built),
        }
    }

    /// The build with the sweep behind it; `Err` only when `stop` and the certificate failed
    /// (the build then stopped where it failed).
    fn streamed(
        &self,
        threads: usize,
        reuse: Option<NodeCache<N>>,
        keep: bool,
        stop: bool,
    ) -> Result<Built<N>, CertificateFailure> {
        let layout = self.engine.layout();
        let (hess, grad) = terminal(self.game, self.states, layout.n());
        let mut sweep = BackwardSweep::new(layout, &hess, &grad, self.game.steps(), 0.0);
        let pieces = build_with(
            self,
            threads,
            Some(&mut |i, stage| sweep.step(i, stage)),
            reuse,
            keep,
            stop,
        );
        let riccati = pieces.failure.map_or_else(|| Ok(sweep.finish()), Err);
        let model = match (pieces.model, &riccati) {
            (Some(model), _) => model,
            (None, Err(failure)) => return Err(*failure),
            (None, Ok(_)) => unreachable!("a build stops only where its certificate fails"),
        };
        Ok(Built {
            model,
            riccati,
            nodes: pieces.nodes,
            reused: pieces.reused,
        })
    }
}

/// A build over `(x, k, φ)` and its cut to `(x, φ)` ([`Model::without_gains`]), each with its
/// backward pass ([`BuildPoint::with_backward_and_cut`]).
#[derive(Debug)]
pub struct BuiltWithCut<const N: usize> {
    /// The build over `(x, k, φ)`.
    pub built: Built<N>,
    /// Its cut to the layout without gains.
    pub cut: Model,
    /// The backward pass on the cut, or where its certificate failed.
    pub cut_riccati: Result<Riccati, CertificateFailure>,
}

impl<R: Manipulator<N> + Clone, const N: usize> BuildPoint<'_, R, N> {
    /// [`with_backward`](Self::with_backward) over an engine with the gains, and the cut of the
    /// model to `inner` with its own backward pass, both sweeps running behind the build on the
    /// calling thread. The cut and its sweep equal [`Model::without_gains`] then
    /// [`backward`](super::riccati::backward) to the bit, so they equal the build over `inner` and
    /// its sweep (`tests/synthesis_derivatives.rs`).
    pub fn with_backward_and_cut(&self, threads: usize, inner: &Layout) -> BuiltWithCut<N> {
        let layout = self.engine.layout();
        let keep = gain_free_inputs(layout, inner);
        let steps = self.game.steps();
        let (hess, grad) = terminal(self.game, self.states, layout.n());
        let mut sweep = BackwardSweep::new(layout, &hess, &grad, steps, 0.0);
        let mut cut_sweep = BackwardSweep::new(inner, &hess, &grad, steps, 0.0);
        let (mut failure, mut cut_failure) = (None, None);
        let mut cut_stages = Vec::with_capacity(steps);
        let pieces = build_with(
            self,
            threads,
            Some(&mut |i, stage: &StageModel| {
                if failure.is_none() {
                    failure = sweep.step(i, stage).err();
                }
                let cut = stage.cut(&keep);
                if cut_failure.is_none() {
                    cut_failure = cut_sweep.step(i, &cut).err();
                }
                cut_stages.push(cut);
                Ok(())
            }),
            None,
            false,
            false,
        );
        cut_stages.reverse();
        let model = pieces.model.expect("a build that does not stop");
        let cut = model.cut_with(inner, cut_stages);
        BuiltWithCut {
            built: Built {
                model,
                riccati: failure.map_or_else(|| Ok(sweep.finish()), Err),
                nodes: pieces.nodes,
                reused: pieces.reused,
            },
            cut,
            cut_riccati: cut_failure.map_or_else(|| Ok(cut_sweep.finish()), Err),
        }
    }
}

/// `∇²ℓ_N` and `∇ℓ_N` of the terminal cost `q̂ᵀ Qf q̂` on x.
fn terminal<R: Manipulator<N> + Clone, const N: usize>(
    game: &Game<R, N>,
    states: &[LoopState<f64, N>],
    n: usize,
) -> (DMatrix<f64>, DVector<f64>) {
    let w = &game.weights;
    let mut hess = DMatrix::zeros(n, n);
    let mut grad = DVector::zeros(n);
    let q_hat_n = states[game.steps()].column(0).into_owned();
    for a in 0..N {
        for b in 0..N {
            hess[(a, b)] = 2.0 * w.qf[(a, b)];
            grad[a] += 2.0 * w.qf[(a, b)] * q_hat_n[b];
        }
    }
    (hess, grad)
}

/// What [`build_with`] gives: a [`Built`] before its sweep is finished.
struct Pieces<const N: usize> {
    /// The model (`None` when the build stopped at a failing stage).
    model: Option<Model>,
    /// Where the streamed sweep failed (never, without one).
    failure: Option<CertificateFailure>,
    nodes: Option<NodeCache<N>>,
    reused: NodeReuse,
}

/// What takes each stage of a streamed build as it arrives (stage index, stage), in descending
/// order: one backward pass or two ([`build_with`]).
type StageSink<'a> = dyn FnMut(usize, &StageModel) -> Result<(), CertificateFailure> + 'a;

/// The three passes of [`build_on`]; with `sweep`, each stage of the third handed to it as it
/// arrives, in descending order (a backward pass, [`BuildPoint::with_backward`], or two,
/// [`BuildPoint::with_backward_and_cut`]); its first failure is the result's, and with `stop` the
/// build stops there (no model).
fn build_with<R: Manipulator<N> + Clone, const N: usize>(
    at: &BuildPoint<'_, R, N>,
    threads: usize,
    sweep: Option<&mut StageSink<'_>>,
    reuse: Option<NodeCache<N>>,
    keep: bool,
    stop: bool,
) -> Pieces<N> {
    let BuildPoint {
        game,
        engine,
        k,
        phi,
        states,
    } = *at;
    let layout = engine.layout().clone();
    let (n, ny, nzeta) = (layout.n(), layout.ny(), layout.nzeta());
    let steps = game.steps();
    let tau = game.tau();
    let w = &game.weights;
    let mu = w.mu;
    let phi_start = layout.phi_start();
    let delayed = layout.previous_readings;
    let point = |i: usize| Point {
        x: states[i],
        // The previous sample's readings (the delay game's z; stage 0 has none and reads none).
        z: match i.checked_sub(1) {
            Some(b) if delayed => {
                let (e, qdot) = game.closed_loop.readings(&states[b], &phi[b]);
                nalgebra::SMatrix::<f64, N, 2>::from_columns(&[e, qdot])
            }
            _ => nalgebra::SMatrix::zeros(),
        },
        k: *k,
        phi: phi[i],
    };
    let (terminal_hess, terminal_grad) = terminal(game, states, n);
    let key = engine.node_key();
    let cached: Vec<Option<Rk4Nodes<N>>> = match reuse {
        Some(cache) if cache.key == key && cache.stages.len() == steps => cache.stages,
        _ => (0..steps).map(|_| None).collect(),
    };

    // (1) Values and Jacobians of every stage, and what of the stage's cost and map does not
    // depend on the adjoint: ω, ∇ℓ and Y_y.
    let local = |i: usize, d: &StageDerivatives<N>| -> StageLocal {
        let p = point(i);
        let omega = DVector::from_fn(N, |a, _| {
            (0..N).map(|b| 2.0 * tau * w.r[(a, b)] * d.v[b]).sum()
        });
        // ℓ = τ(q̂ᵀQq̂ + vᵀRv − μφᵀφ): gradient over y.
        let mut ly = DVector::zeros(ny);
        let rv = DVector::from_fn(N, |a, _| (0..N).map(|b| w.r[(a, b)] * d.v[b]).sum::<f64>());
        for a in 0..ny {
            let mut s = 0.0;
            for r in 0..N {
                s += d.jv[(r, a)] * rv[r];
            }
            ly[a] += 2.0 * tau * s;
        }
        for a in 0..N {
            for b in 0..N {
                let qab = w.q[(a, b)];
                if qab != 0.0 {
                    ly[a] += 2.0 * tau * qab * p.x[(b, 0)];
                }
            }
        }
        let mut terms = stage_terms(layout.faults.len());
        let faults = phi_start..phi_start + layout.m();
        block_mut(&mut terms, Block::Gradient).copy_from_slice(&ly.as_slice()[faults]);
        for (slot, &j) in layout.faults.iter().enumerate() {
            block_mut(&mut terms, Block::Faults)[slot] = p.phi.as_slice()[j];
            ly[phi_start + slot] -= 2.0 * tau * mu * p.phi.as_slice()[j];
        }
        // Y_y = [∂G/∂y; ∂f/∂y], column by column (both are n × ny, column-major).
        let mut data = Vec::with_capacity(2 * n * ny);
        for (g, f) in
            d.jg.as_slice()
                .chunks_exact(n)
                .zip(d.jf.as_slice().chunks_exact(n))
        {
            data.extend_from_slice(g);
            data.extend_from_slice(f);
        }
        let yy = DMatrix::from_vec(2 * n, ny, data);
        StageLocal {
            omega,
            yy,
            ly,
            terms,
        }
    };
    // (1) Values and Jacobians of every stage, then (2) the adjoint sweep: contraction weights
    // and ∂J/∂φ per stage, in reverse order (the only sequential part but the Riccati sweep),
    // then (3) the contracted Hessians and the Lagrangian Hessians; the passes overlap
    // ([`pipelined_backward`]).
    let first = |i: usize, nodes: Option<Rk4Nodes<N>>| {
        let mut d = StageDerivatives::new(&layout);
        engine.first_order_reusing(game.kind(i), &point(i), &mut d, nodes);
        let parts = local(i, &d);
        (d, parts)
    };
    let mut lambda = DVector::zeros(nzeta);
    lambda.rows_mut(0, n).copy_from(&terminal_grad);
    let mut grad_phi = vec![DVector::zeros(layout.m()); steps];
    let mut evaluations = 0;
    let mut et = DVector::zeros(2 * n);
    let mut t = DVector::zeros(ny);
    let mut next = DVector::zeros(nzeta);
    let q_of = layout.q_indices();
    let link = |i: usize,
                (
        d,
        StageLocal {
            omega,
            yy,
            ly,
            mut terms,
        },
    ): (StageDerivatives<N>, StageLocal)| {
        evaluations += usize::from(d.reused().0);
        let kind = game.kind(i);
        let contraction = Contraction {
            c_g: DVector::from_fn(n, |r, _| lambda[r]),
            c_f: DVector::from_fn(n, |r, _| f_weight(kind, &layout, &lambda, r)),
            omega,
        };
        // Adjoint step.
        e_transpose(kind, &layout, &lambda, &mut et);
        t.gemv_tr(1.0, &yy, &et, 0.0);
        block_mut(&mut terms, Block::Adjoint)
            .copy_from_slice(&t.as_slice()[phi_start..phi_start + layout.m()]);
        t += &ly;
        pi_transpose(kind, &layout, &lambda, &mut next);
        for (&qa, &ta) in q_of.iter().zip(&t.as_slice()[..phi_start]) {
            next[qa] += ta;
        }
        grad_phi[i].copy_from(&t.rows(phi_start, layout.m()));
        std::mem::swap(&mut lambda, &mut next);
        let part: AdjointPart = (contraction, yy, ly, terms);
        (d, part)
    };
    let second = |i: usize, (mut d, (c, yy, ly, mut terms)): (StageDerivatives<N>, AdjointPart)| {
        let kind = game.kind(i);
        engine.second_order(kind, &point(i), &c, &mut d);
        let reused = d.reused().1;
        let nodes = if keep { d.take_nodes() } else { None };
        let mut lyy = std::mem::replace(&mut d.hess, DMatrix::zeros(0, 0));
        let rjv = DMatrix::from_fn(N, ny, |a, col| {
            (0..N).map(|b| w.r[(a, b)] * d.jv[(b, col)]).sum()
        });
        gemm(2.0 * tau, &d.jv, Op::T, &rjv, Op::N, 1.0, &mut lyy);
        for a in 0..N {
            for b in 0..N {
                let qab = w.q[(a, b)];
                if qab != 0.0 {
                    lyy[(a, b)] += 2.0 * tau * qab;
                }
            }
        }
        for slot in 0..layout.faults.len() {
            let at = phi_start + slot;
            block_mut(&mut terms, Block::Diagonal)[slot] = lyy[(at, at)];
            lyy[(at, at)] -= 2.0 * tau * mu;
        }
        (StageModel { kind, yy, lyy, ly }, nodes, reused, terms)
    };
    // Without a sweep behind the build, a step that never fails (and so never stops it).
    let mut no_sweep = |_: usize, _: &StageModel| Ok(());
    let sweep: &mut StageSink<'_> = sweep.unwrap_or(&mut no_sweep);
    let (results, failure) = pipelined_backward(
        threads,
        cached,
        first,
        link,
        second,
        |i, stage| sweep(i, &stage.0),
        stop,
    );
    let Some(results) = results else {
        return Pieces {
            model: None,
            failure,
            nodes: None,
            reused: NodeReuse::default(),
        };
    };
    let mut stages = Vec::with_capacity(steps);
    let mut kept = Vec::with_capacity(if keep { steps } else { 0 });
    let mut second_derivatives = 0;
    let mut terms = Vec::with_capacity(steps);
    for (stage, nodes, reused, stage_terms) in results {
        stages.push(stage);
        terms.push(stage_terms);
        if keep {
            kept.push(nodes);
        }
        second_derivatives += usize::from(reused);
    }
    let model = Model {
        layout,
        stages,
        terminal_hess,
        terminal_grad,
        lambda0: lambda,
        grad_phi,
        mu_terms: MuTerms {
            tau,
            stages: terms,
            gains: k.to_flat(),
            faults: flat_faults(phi),
        },
    };
    Pieces {
        model: Some(model),
        failure,
        nodes: keep.then_some(NodeCache { key, stages: kept }),
        reused: NodeReuse {
            evaluations,
            second_derivatives,
        },
    }
}

/// What a stage's first-order pass gives beside its derivatives, independent of the adjoint:
/// the effort's contraction weight ω, `Y_y = [∂G/∂y; ∂f/∂y]` and `∇ℓ`.
struct StageLocal {
    omega: DVector<f64>,
    yy: DMatrix<f64>,
    ly: DVector<f64>,
    /// μ's entries without μ, as far as known here ([`Block::Gradient`], [`Block::Faults`]).
    terms: StageMuTerms,
}

/// What the adjoint sweep gives each stage: contraction weights, `Y_y`, `∇ℓ`, and μ's entries
/// without μ so far.
type AdjointPart = (Contraction, DMatrix<f64>, DVector<f64>, StageMuTerms);
