//! The outer problem of SPEC §6: `min_k V_μ(k)` over the box `[k_min, k_max]` by projected Newton.
//!
//! Gradient by Danskin (`∂J/∂k` at φ*(k), the gain part of λ₀); Hessian: the exact reduced Hessian
//! `H_kk − H_kφ H_φφ⁻¹ H_φk`, the gain block of `P₀` from the Riccati pass with k carried as
//! constant augmented state. Gains at a bound whose gradient pushes outward are held (the active
//! set); the free block takes a Newton step (a Levenberg shift only where the reduced Hessian is
//! not positive definite); trial points are projected onto the box and accepted by Armijo on `V_μ`.
//! Convergence is judged on the projected gradient (SPEC §6).
//! A trial whose inner problem has no certified maximum, or that trips the AB4 stability guard, is
//! rejected like a failed line-search step; one whose warm start already lies above the Armijo
//! bound (so V_μ does, too) is rejected as an Armijo failure without its inner solve.

use super::Solver;
use super::game::Rollout;
use super::inner::{Ahead, InnerSolution, NewtonRate, NotCertified};
use super::model::{BuildPoint, Model, default_threads};
use super::riccati::forward;
use crate::controller::Gains;
use crate::faults::FaultVector;
use crate::robot::Manipulator;
use nalgebra::{DMatrix, DVector};
use serde::Serialize;
use std::time::Instant;

/// One outer iteration, for the report.
#[derive(Debug, Clone, Serialize)]
pub struct OuterIteration {
    /// `V_μ(k)` at the start of the iteration.
    #[serde(rename = "V")]
    pub value: f64,
    /// Projected-gradient norm `‖P(k − ∇V) − k‖`.
    pub projected_gradient: f64,
    /// Accepted step length.
    pub alpha: f64,
    /// Inner Newton iterations of the accepted trial.
    pub inner_iterations: usize,
    /// Trials rejected (Armijo, a warm start already above the Armijo bound among them; not
    /// certified; guard).
    pub rejected_trials: usize,
    /// Trials rejected because the inner problem was not certified or the guard fired.
    pub boundary_rejections: usize,
    /// Number of gains held on a bound.
    pub active_bounds: usize,
    /// The gains at the start of the iteration (flat `[KP; KD; KI]`).
    pub gains: Vec<f64>,
}

/// A converged outer solve.
#[derive(Debug, Clone)]
pub struct OuterSolution<const N: usize> {
    /// The gains k(μ).
    pub gains: Gains<f64, N>,
    /// The certified inner solution at k(μ).
    pub inner: InnerSolution<N>,
    /// Danskin gradient at k(μ).
    pub gradient: Vec<f64>,
    /// Reduced Hessian at k(μ) (flat, row-major nk×nk).
    pub reduced_hessian: DMatrix<f64>,
    /// Final projected-gradient norm.
    pub projected_gradient: f64,
    /// Iteration history.
    pub history: Vec<OuterIteration>,
    /// Total inner Newton iterations spent.
    pub inner_iterations: usize,
    /// Which test ended the solve.
    pub stopped_on: Stop,
}

/// How a converged outer solve ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Stop {
    /// The projected gradient fell below ε_N: a stationary point of V_μ in the box.
    ProjectedGradient,
    /// A minimiser of V_μ on the boundary of the certified gains: the line search is blocked by
    /// trial gains whose inner problem is not certified (or that trip the guard) while V_μ still
    /// decreases towards them. V_μ stays finite there when the fault direction that loses
    /// concavity barely moves the nominal trajectory (e.g. a velocity-sensor fault entering the
    /// effort as `KD·φv`), so the certificate acts as a constraint `μ*_cert(k) ≤ μ`.
    Boundary,
}

/// Why an outer solve failed.
#[derive(Debug, Clone)]
pub enum OuterFailure {
    /// The starting gains have no certified inner maximum.
    StartNotCertified(NotCertified),
    /// The starting gains trip the stability guard.
    StartGuard(f64),
    /// No acceptable step could be found, or the iteration limit was reached.
    NotConverged {
        /// Iterations taken.
        iterations: usize,
        /// Last projected-gradient norm.
        projected_gradient: f64,
        /// History until then.
        history: Vec<OuterIteration>,
    },
}

impl std::fmt::Display for OuterFailure {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            OuterFailure::StartNotCertified(e) => write!(f, "starting gains: {e}"),
            OuterFailure::StartGuard(r) => {
                write!(
                    f,
                    "starting gains trip the AB4 stability guard (τ·KD/M = {r:.3})"
                )
            }
            OuterFailure::NotConverged {
                iterations,
                projected_gradient,
                ..
            } => write!(
                f,
                "outer Newton did not converge in {iterations} iterations (projected gradient {projected_gradient:.3e})"
            ),
        }
    }
}

/// Iterations over which V_μ must fall by more than 1e-9 (relative) for the solve not to be stalled.
const STALL: usize = 5;

/// Smallest step length of the outer line search (2⁻¹²): every trial costs an inner solve.
const MIN_STEP: f64 = 1.0 / 4096.0;

/// How far (relative) a trial's warm start must lie above the Armijo bound to be rejected
/// without its inner solve: far above the inner ascent's own rounding slack (`1e-13` relative per
/// step), so the ascent from the warm start could not have ended below the bound by that slack.
const WARM_ABOVE: f64 = 1e-9;

fn project(k: &[f64], lo: &[f64], hi: &[f64]) -> Vec<f64> {
    k.iter()
        .zip(lo.iter().zip(hi))
        .map(|(&x, (&l, &h))| x.clamp(l, h))
        .collect()
}

/// `‖P(k − g) − k‖₂`.
pub fn projected_gradient_norm(k: &[f64], g: &[f64], lo: &[f64], hi: &[f64]) -> f64 {
    k.iter()
        .zip(g)
        .zip(lo.iter().zip(hi))
        .map(|((&x, &gi), (&l, &h))| ((x - gi).clamp(l, h) - x).powi(2))
        .sum::<f64>()
        .sqrt()
}

/// Cholesky solve of `(A + shift·I) x = b` with the smallest shift (0 first) that makes it SPD.
fn shifted_solve(a: &DMatrix<f64>, b: &DVector<f64>) -> DVector<f64> {
    let scale = a
        .diagonal()
        .iter()
        .fold(0.0_f64, |m, d| m.max(d.abs()))
        .max(1e-300);
    let mut shift = 0.0;
    loop {
        let m = a + DMatrix::identity(a.nrows(), a.ncols()) * shift;
        if let Some(ch) = m.cholesky() {
            return ch.solve(b);
        }
        shift = if shift == 0.0 {
            1e-10 * scale
        } else {
            shift * 10.0
        };
    }
}

impl<R: Manipulator<N> + Clone, const N: usize> Solver<R, N> {
    /// Largest `τ·KDⱼ/Mⱼⱼ(q)` along the states of a rollout.
    pub fn guard_ratio(
        &self,
        k: &Gains<f64, N>,
        states: &[crate::closed_loop::LoopState<f64, N>],
    ) -> f64 {
        let tau = self.game.tau();
        let q_ref = self.game.closed_loop.q_ref;
        let robot = &self.game.closed_loop.robot;
        states
            .iter()
            .map(|x| {
                let m = robot.inertia(&(x.column(0) + q_ref));
                (0..N)
                    .map(|j| tau * k.kd[j] / m[(j, j)])
                    .fold(0.0, f64::max)
            })
            .fold(0.0, f64::max)
    }

    /// Whether a rollout with gains `k` passes the stability guard (`τ·KD/M` below the limit).
    fn guard_ok(&self, k: &Gains<f64, N>, roll: &Rollout<N>) -> bool {
        match self.settings.stability_limit {
            None => true,
            Some(limit) => self.guard_ratio(k, &roll.states) < limit,
        }
    }

    /// Minimise `V_μ` over the box from `k0` (inner warm start `phi0`).
    pub fn solve_outer(
        &self,
        k0: &Gains<f64, N>,
        phi0: Option<&[FaultVector<f64, N>]>,
        progress: impl FnMut(usize, f64, f64),
    ) -> Result<OuterSolution<N>, OuterFailure> {
        self.solve_outer_from(k0, phi0, None, progress)
    }

    /// [`solve_outer`](Self::solve_outer) with the model of the warm start: a model over
    /// `(x, φ)` at `(k0, phi0)` made at another μ (a feasible test's solution,
    /// [`InnerSolution::model`]), which the first inner solve takes instead of building it. The
    /// same solution to the bit.
    pub fn solve_outer_from(
        &self,
        k0: &Gains<f64, N>,
        phi0: Option<&[FaultVector<f64, N>]>,
        start_model: Option<&Model>,
        mut progress: impl FnMut(usize, f64, f64),
    ) -> Result<OuterSolution<N>, OuterFailure> {
        let s = &self.settings;
        let (lo, hi) = (&s.k_min, &s.k_max);
        let nk = 3 * N;
        let mut k = project(&k0.to_flat(), lo, hi);
        let mut gains = Gains::from_flat(&k);
        let mut rate = NewtonRate::default();
        let starts = |roll: &Rollout<N>| self.guard_ok(&gains, roll);
        let ahead = Ahead {
            accepts: &starts,
            rate: &mut rate,
        };
        let mut inner = self
            .solve_inner_ahead(&gains, phi0, start_model, Some(ahead))
            .map_err(OuterFailure::StartNotCertified)?;
        if !self.guard_ok(&gains, &inner.rollout) {
            return Err(OuterFailure::StartGuard(
                self.guard_ratio(&gains, &inner.rollout.states),
            ));
        }
        let mut history = Vec::new();
        let mut values: Vec<f64> = Vec::new();
        let mut inner_total = inner.iterations;
        for it in 0.. {
            // At φ*, where the inner solve built its last model: its RK4 evaluations serve.
            // (The inner solve may have made that build over (x, k, φ) already.)
            let (model, riccati) = match inner.outer_build.take() {
                Some(built) => *built,
                None => {
                    let started = Instant::now();
                    let built = BuildPoint {
                        game: &self.game,
                        engine: &self.outer_engine,
                        k: &gains,
                        phi: &inner.phi,
                        states: &inner.rollout.states,
                    }
                    .with_backward(
                        default_threads(),
                        inner.nodes.take(),
                        false,
                    );
                    self.builds.record(true, started.elapsed());
                    (built.model, built.riccati)
                }
            };
            let ric = match riccati {
                Ok(r) => r,
                Err(_) => {
                    return Err(OuterFailure::NotConverged {
                        iterations: it,
                        projected_gradient: f64::NAN,
                        history,
                    });
                }
            };
            // ∂V/∂k: Danskin's ∂J/∂k at φ* corrected for the inner residual (the gradient of the
            // φ-maximised quadratic model, p₀'s gain part; equal to Danskin's at an exact φ*).
            let danskin: Vec<f64> = model.grad_k().iter().copied().collect();
            let g: Vec<f64> = ric
                .reduced_gradient(&model.layout)
                .iter()
                .copied()
                .collect();
            let h = ric.reduced_hessian(&model.layout);
            let h = (&h + h.transpose()) * 0.5;
            let pg = projected_gradient_norm(&k, &g, lo, hi);
            progress(it, inner.value(), pg);
            let done = |stopped_on: Stop, history: Vec<OuterIteration>, inner: InnerSolution<N>| {
                OuterSolution {
                    gains,
                    gradient: danskin.clone(),
                    reduced_hessian: h.clone(),
                    projected_gradient: pg,
                    history,
                    inner_iterations: inner_total,
                    inner,
                    stopped_on,
                }
            };
            if pg <= s.eps_newton {
                return Ok(done(Stop::ProjectedGradient, history, inner));
            }
            let boundary_limited = |h: &[OuterIteration]| {
                h.len() >= STALL
                    && h[h.len() - STALL..]
                        .iter()
                        .all(|it| it.boundary_rejections > 0)
            };
            // Stall: the last STALL iterations lowered V_μ by less than 1e-9 relative in total.
            values.push(inner.value());
            let stalled = values.len() > STALL && {
                let then = values[values.len() - 1 - STALL];
                then - inner.value() <= 1e-9 * then.abs().max(1.0)
            };
            if stalled && boundary_limited(&history) {
                return Ok(done(Stop::Boundary, history, inner));
            }
            if it >= s.max_outer_iterations || stalled {
                return Err(OuterFailure::NotConverged {
                    iterations: it,
                    projected_gradient: pg,
                    history,
                });
            }
            // Active set: pinned gains and gains on a bound pushed outward.
            let span = |j: usize| (hi[j] - lo[j]).max(1e-300);
            let active: Vec<bool> = (0..nk)
                .map(|j| {
                    let eps = 1e-12 * span(j);
                    hi[j] - lo[j] <= 0.0
                        || (k[j] <= lo[j] + eps && g[j] > 0.0)
                        || (k[j] >= hi[j] - eps && g[j] < 0.0)
                })
                .collect();
            let free: Vec<usize> = (0..nk).filter(|&j| !active[j]).collect();
            let mut du = vec![0.0; nk];
            if !free.is_empty() {
                let hf = DMatrix::from_fn(free.len(), free.len(), |a, b| h[(free[a], free[b])]);
                let gf = DVector::from_iterator(free.len(), free.iter().map(|&j| -g[j]));
                let df = shifted_solve(&hf, &gf);
                for (a, &j) in free.iter().enumerate() {
                    du[j] = df[a];
                }
            }
            let v0 = inner.value();
            let mut alpha = 1.0;
            let mut rejected = 0;
            let mut boundary = 0;
            let accepted = loop {
                let trial: Vec<f64> = project(
                    &k.iter()
                        .zip(&du)
                        .map(|(a, b)| a + alpha * b)
                        .collect::<Vec<_>>(),
                    lo,
                    hi,
                );
                let dk: Vec<f64> = trial.iter().zip(&k).map(|(a, b)| a - b).collect();
                let decrease: f64 = g.iter().zip(&dk).map(|(a, b)| a * b).sum();
                if dk.iter().all(|&x| x == 0.0) {
                    break None;
                }
                let tg = Gains::from_flat(&trial);
                // Warm start: φ* plus the joint Newton prediction for this δk.
                let pred = forward(&model, &ric, Some(&DVector::from_column_slice(&dk)));
                let warm = self.step_faults(&inner.phi, &pred, 1.0);
                // The trial is taken when its maximum passes the guard and the Armijo test, both
                // read off the rollout (so the inner solve can tell ahead of its last build).
                let bound = v0 + s.armijo * decrease;
                let accepts =
                    |roll: &Rollout<N>| self.guard_ok(&tg, roll) && roll.cost.total <= bound;
                // V_μ(k) ≥ J_μ(k, φ) for every φ: a warm start already above the Armijo bound
                // shows that V_μ fails the test, so the trial is rejected (an Armijo failure)
                // without its inner solve. That solve could end below the bound only on a lower
                // local maximum, after a restart from φ = 0, which does not make V_μ smaller.
                let above = self
                    .game
                    .rollout(&tg, &warm)
                    .is_ok_and(|r| r.cost.total > bound + WARM_ABOVE * bound.abs().max(1.0));
                if !above {
                    let ahead = Ahead {
                        accepts: &accepts,
                        rate: &mut rate,
                    };
                    match self.solve_inner_ahead(&tg, Some(&warm), None, Some(ahead)) {
                        Ok(ti) if !self.guard_ok(&tg, &ti.rollout) => boundary += 1,
                        Ok(ti) if accepts(&ti.rollout) => {
                            break Some((trial, tg, ti));
                        }
                        Ok(_) => {}
                        Err(_) => boundary += 1,
                    }
                }
                rejected += 1;
                alpha *= 0.5;
                if alpha < MIN_STEP {
                    break None;
                }
            };
            match accepted {
                Some((trial, tg, ti)) => {
                    history.push(OuterIteration {
                        value: v0,
                        projected_gradient: pg,
                        alpha,
                        inner_iterations: ti.iterations,
                        rejected_trials: rejected,
                        boundary_rejections: boundary,
                        active_bounds: active.iter().filter(|&&a| a).count(),
                        gains: k.clone(),
                    });
                    inner_total += ti.iterations;
                    k = trial;
                    gains = tg;
                    inner = ti;
                }
                None if boundary > 0 && boundary * 2 >= rejected => {
                    return Ok(done(Stop::Boundary, history, inner));
                }
                None => {
                    return Err(OuterFailure::NotConverged {
                        iterations: it,
                        projected_gradient: pg,
                        history,
                    });
                }
            }
        }
        unreachable!()
    }
}
