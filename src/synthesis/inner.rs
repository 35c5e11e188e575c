//! The inner problem of SPEC §5: `V_μ(k) = max_φ J_μ(k, φ)` by Newton's method (exact step from
//! the Riccati recursion, Armijo backtracking), the per-stage concavity certificate, and the
//! independent estimate μ*(k) = λ_max(H₀)/(2τ) by Lanczos on Hessian–vector products.

use super::Solver;
use super::game::{FaultPath, Rollout};
use super::hessian::HessianProducts;
use super::lanczos::{LanczosResult, lambda_max};
use super::model::{BuildPoint, Model, NodeCache, build, default_threads};
use super::riccati::{CertificateFailure, Riccati, backward, forward};
use crate::controller::Gains;
use crate::faults::FaultVector;
use crate::robot::Manipulator;
use nalgebra::DVector;
use std::time::Instant;

/// A certified inner maximum.
#[derive(Debug, Clone)]
pub struct InnerSolution<const N: usize> {
    /// The worst-case faults φ*(k).
    pub phi: FaultPath<N>,
    /// The rollout under φ* (states and `J_μ(k, φ*) = V_μ(k)`).
    pub rollout: Rollout<N>,
    /// The model at φ* (inner layout).
    pub model: Model,
    /// The certified Riccati pass at φ* (ν = 0).
    pub riccati: Riccati,
    /// Newton iterations taken.
    pub iterations: usize,
    /// `‖∇_φ J‖_{L²}` at every iterate (the last one ≤ ε_N).
    pub residuals: Vec<f64>,
    /// The last build's RK4 evaluations (sampled and one-sample-delay stages), for the outer
    /// Newton step's build at φ* ([`super::model::NodeCache`]); `None` once taken.
    pub nodes: Option<NodeCache<N>>,
    /// The model over `(x, k, φ)` at φ* and its backward pass, when the last build was made in
    /// the outer layout because an outer Newton step was expected to follow ([`Ahead`]); `model`
    /// is then its cut ([`Model::without_gains`]). `None` once taken.
    pub outer_build: Option<OuterBuild>,
}

/// A model over `(x, k, φ)` with its backward pass (or where its certificate failed).
pub type OuterBuild = Box<(Model, Result<Riccati, CertificateFailure>)>;

/// What an inner solve called by the outer Newton method knows about the step that follows it:
/// whether the outer method would accept a certified maximum with this rollout (`accepts`: its
/// Armijo and guard tests, which read only the rollout), and the observed rate of Newton's
/// quadratic convergence. When both say that the next build will certify φ* and be followed by
/// an outer step, that build is made over `(x, k, φ)` directly: the inner model is its cut, to
/// the bit, and the outer step takes the build instead of making its own at the same point
/// (one build saved; a wrong guess costs the difference between the two layouts' builds).
pub struct Ahead<'a, const N: usize> {
    /// Whether the outer step would take a certified maximum with this rollout.
    pub accepts: &'a dyn Fn(&Rollout<N>) -> bool,
    /// The convergence rate observed over the outer solve's inner solves.
    pub rate: &'a mut NewtonRate,
}

/// Newton's quadratic convergence as observed: the constants `C = r⁺/r²` of the last full steps
/// (residual `r` before, `r⁺` after). It only decides in which layout a build is made, never a
/// result.
#[derive(Debug, Clone, Default)]
pub struct NewtonRate {
    constants: Vec<f64>,
}

impl NewtonRate {
    /// Constants kept: the prediction takes the largest of the last few (the cautious guess).
    const KEPT: usize = 3;
    /// A predicted residual this far below ε_N counts as converged (room for the scatter of `C`).
    const MARGIN: f64 = 0.3;
    /// Residuals this far below ε_N are rounding, not convergence: they give no constant.
    const NOISE: f64 = 1e-3;

    /// Record a full Newton step from residual `before` to `after` (tolerance `eps`).
    fn observe(&mut self, before: f64, after: f64, eps: f64) {
        if before > 0.0 && after >= Self::NOISE * eps && after.is_finite() {
            self.constants.push(after / (before * before));
            if self.constants.len() > Self::KEPT {
                self.constants.remove(0);
            }
        }
    }

    /// Whether a full Newton step from residual `r` is expected to end below `eps`.
    fn converges_from(&self, r: f64, eps: f64) -> bool {
        let c = self.constants.iter().copied().fold(f64::NAN, f64::max);
        c.is_finite() && c * r * r <= Self::MARGIN * eps
    }
}

impl<const N: usize> InnerSolution<N> {
    /// `V_μ(k)`.
    pub fn value(&self) -> f64 {
        self.rollout.cost.total
    }
}

/// Why the inner problem has no certified maximum.
#[derive(Debug, Clone, PartialEq)]
pub enum NotCertified {
    /// The φ-block of the backward pass is not negative definite at φ = 0: μ ≤ μ*(k).
    NotConcaveAtZero {
        /// First failing stage (counted backwards from N−1).
        stage: usize,
    },
    /// The ascent grew without bound (J above the cap) or the loop diverged.
    Unbounded {
        /// Iterations taken.
        iterations: usize,
    },
    /// The iteration limit or a stalled line search ended the ascent without a certified point.
    NotConverged {
        /// Iterations taken.
        iterations: usize,
        /// Last residual.
        residual: f64,
    },
}

impl std::fmt::Display for NotCertified {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            NotCertified::NotConcaveAtZero { stage } => write!(
                f,
                "not concave: the φ-block of stage {stage} is not negative definite at φ = 0 (μ ≤ μ*(k))"
            ),
            NotCertified::Unbounded { iterations } => {
                write!(
                    f,
                    "not concave: the ascent is unbounded (after {iterations} iterations)"
                )
            }
            NotCertified::NotConverged {
                iterations,
                residual,
            } => write!(
                f,
                "no certified maximum after {iterations} iterations (residual {residual:.3e})"
            ),
        }
    }
}

/// Outcome of an inner solve.
pub type InnerOutcome<const N: usize> = Result<InnerSolution<N>, NotCertified>;

/// `Σᵢ aᵢ·bᵢ` over stages.
pub fn path_dot(a: &[DVector<f64>], b: &[DVector<f64>]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x.dot(y)).sum()
}

impl<R: Manipulator<N> + Clone, const N: usize> Solver<R, N> {
    /// `φ + α·δφ` (δφ over the active entries).
    pub fn step_faults(
        &self,
        phi: &[FaultVector<f64, N>],
        dir: &[DVector<f64>],
        alpha: f64,
    ) -> FaultPath<N> {
        let active = &self.game.active_faults;
        phi.iter()
            .zip(dir)
            .map(|(p, d)| {
                let mut q = *p;
                for (slot, &j) in active.iter().enumerate() {
                    q.as_mut_slice()[j] += alpha * d[slot];
                }
                q
            })
            .collect()
    }

    /// Maximise `J_μ(k, ·)` from `start` (or from φ = 0). A warm start that is not certified falls
    /// back to φ = 0; failing the certificate at φ = 0 answers "not concave" at once.
    pub fn solve_inner(
        &self,
        k: &Gains<f64, N>,
        start: Option<&[FaultVector<f64, N>]>,
    ) -> InnerOutcome<N> {
        self.solve_inner_ahead(k, start, None, None)
    }

    /// [`solve_inner`](Self::solve_inner) for the outer Newton method: with `ahead`, the build
    /// expected to certify φ* is made over `(x, k, φ)` for the outer step that follows
    /// ([`Ahead`]); with `start_model`, a model over `(x, φ)` at `(k, start)` built at any μ by
    /// this solver's engines (the last feasible test's solution, [`super::mu_terms`]) replaces
    /// the first build (it is taken only if its point is `(k, start)` to the bit). The iterates,
    /// the residuals and the solution are the same to the bit.
    pub fn solve_inner_ahead(
        &self,
        k: &Gains<f64, N>,
        start: Option<&[FaultVector<f64, N>]>,
        start_model: Option<&Model>,
        mut ahead: Option<Ahead<'_, N>>,
    ) -> InnerOutcome<N> {
        let game = &self.game;
        let s = &self.settings;
        let tau = game.tau();
        let mut cold = start.is_none();
        let mut phi: FaultPath<N> = match start {
            Some(p) => p.to_vec(),
            None => game.zero_faults(),
        };
        let mut roll = match game.rollout(k, &phi) {
            Ok(r) => r,
            Err(_) if !cold => {
                cold = true;
                phi = game.zero_faults();
                game.rollout(k, &phi)
                    .map_err(|_| NotCertified::Unbounded { iterations: 0 })?
            }
            Err(_) => return Err(NotCertified::Unbounded { iterations: 0 }),
        };
        let j_cap = 1e6 * roll.cost.total.abs().max(1.0);
        let mut residuals = Vec::new();
        let mut iterations = 0;
        let mut at_start = true;
        // The residual before the last step, when that step was a full Newton step.
        let mut full_step_from: Option<f64> = None;
        loop {
            let started = Instant::now();
            let at = BuildPoint {
                game,
                engine: &self.inner_engine,
                k,
                phi: &phi,
                states: &roll.states,
            };
            let for_outer = match (&ahead, full_step_from) {
                (Some(a), Some(r)) => a.rate.converges_from(r, s.eps_newton) && (a.accepts)(&roll),
                _ => false,
            };
            // The warm start's model, made at another μ: the same model at this μ, no build.
            let reused = start_model
                .filter(|m| {
                    at_start
                        && !cold
                        && m.layout == *self.inner_engine.layout()
                        && m.mu_terms.built_at(k, &phi)
                })
                .map(|m| m.at_mu(game.mu()));
            // `model` is `None` only when the build stopped at a failed certificate, which
            // ends the solve or restarts it below.
            let (model, certificate, nodes, outer_build) = if let Some(model) = reused {
                let certificate = backward(&model, 0.0);
                self.builds.record_reused(started.elapsed());
                (Some(model), certificate, None, None)
            } else if for_outer {
                let both = BuildPoint {
                    engine: &self.outer_engine,
                    ..at
                }
                .with_backward_and_cut(default_threads(), self.inner_engine.layout());
                self.builds.record_ahead(started.elapsed());
                let outer: OuterBuild = Box::new((both.built.model, both.built.riccati));
                (Some(both.cut), both.cut_riccati, None, Some(outer))
            } else if cold && !at_start {
                // A model that fails the certificate here still gives a regularised ascent.
                let built = at.with_backward(default_threads(), None, true);
                self.builds.record(false, started.elapsed());
                (Some(built.model), built.riccati, built.nodes, None)
            } else {
                // A failed certificate here ends the solve or restarts it from φ = 0, so the
                // build may stop where it fails.
                let built = at.with_backward_or_stop(default_threads(), None, true);
                self.builds.record(false, started.elapsed());
                match built {
                    Ok(b) => (Some(b.model), b.riccati, b.nodes, None),
                    Err(fail) => (None, Err(fail), None, None),
                }
            };
            let residual = model.as_ref().map(|m| m.residual(tau));
            if let (Some(a), Some(before), Some(after)) = (ahead.as_mut(), full_step_from, residual)
            {
                a.rate.observe(before, after, s.eps_newton);
            }
            let riccati = match certificate {
                Ok(r) => Some(r),
                Err(fail) => {
                    if cold && at_start {
                        return Err(NotCertified::NotConcaveAtZero { stage: fail.stage });
                    }
                    if !cold {
                        // Uncertified warm start: restart from φ = 0.
                        cold = true;
                        at_start = true;
                        phi = game.zero_faults();
                        roll = game
                            .rollout(k, &phi)
                            .map_err(|_| NotCertified::Unbounded { iterations })?;
                        residuals.clear();
                        full_step_from = None;
                        continue;
                    }
                    None
                }
            };
            let model = model.expect("a build stops only where the solve ends or restarts");
            let residual = residual.expect("a model has a residual");
            residuals.push(residual);
            if let Some(ric) = &riccati
                && residual <= s.eps_newton
            {
                // φ = 0 is admissible, so V_μ(k) ≥ J(k, 0): a warm-started ascent that ends on a
                // lower local maximum is discarded and the ascent restarted from φ = 0.
                if !cold {
                    let zero = game.zero_faults();
                    if let Ok(r0) = game.rollout(k, &zero)
                        && r0.cost.total > roll.cost.total + 1e-12 * r0.cost.total.abs()
                    {
                        cold = true;
                        at_start = true;
                        phi = zero;
                        roll = r0;
                        residuals.clear();
                        full_step_from = None;
                        continue;
                    }
                }
                return Ok(InnerSolution {
                    phi,
                    rollout: roll,
                    model,
                    riccati: ric.clone(),
                    iterations,
                    residuals,
                    nodes,
                    outer_build,
                });
            }
            if iterations >= s.max_inner_iterations {
                return Err(NotCertified::NotConverged {
                    iterations,
                    residual,
                });
            }
            // Direction: exact Newton, or Levenberg-regularised ascent where H is not ≺ 0.
            let newton = riccati.is_some();
            let ric = match riccati {
                Some(r) => r,
                None => {
                    let scale = 2.0 * tau * game.mu().max(1e-12);
                    let mut nu = 1e-3 * scale;
                    loop {
                        if let Ok(r) = backward(&model, nu) {
                            break r;
                        }
                        nu *= 10.0;
                        if nu > 1e12 * scale {
                            return Err(NotCertified::Unbounded { iterations });
                        }
                    }
                }
            };
            let dir = forward(&model, &ric, None);
            let slope = path_dot(&model.grad_phi, &dir);
            let j0 = roll.cost.total;
            // Rounding slack: near the solution J changes below its own rounding noise.
            let noise = 1e-13 * j0.abs().max(1.0);
            let mut alpha = 1.0;
            let accepted = loop {
                let trial = self.step_faults(&phi, &dir, alpha);
                if let Ok(r) = game.rollout(k, &trial)
                    && r.cost.total >= j0 + s.armijo * alpha * slope - noise
                {
                    break Some((trial, r));
                }
                alpha *= 0.5;
                if alpha < 1e-10 {
                    break None;
                }
            };
            iterations += 1;
            at_start = false;
            full_step_from = (newton && alpha == 1.0).then_some(residual);
            match accepted {
                Some((trial, r)) => {
                    phi = trial;
                    roll = r;
                }
                None => {
                    return Err(NotCertified::NotConverged {
                        iterations,
                        residual,
                    });
                }
            }
            if roll.cost.total > j_cap {
                return Err(NotCertified::Unbounded { iterations });
            }
        }
    }

    /// μ*(k) = λ_max(∇²_φ J₀)/(2τ) at φ = 0 with μ = 0 (SPEC §5), by Lanczos on exact
    /// Hessian–vector products. The [`LanczosResult`] says whether it converged
    /// ([`LanczosResult::state`]); when not, the value is a lower bound of μ*(k) (the largest
    /// Ritz value never exceeds λ_max), still the one that seeds the bisection.
    pub fn mu_star(&self, k: &Gains<f64, N>) -> Option<(f64, LanczosResult)> {
        self.mu_star_to(
            k,
            self.settings.lanczos_iterations,
            self.settings.lanczos_tolerance,
        )
    }

    /// [`mu_star`](Self::mu_star) to a given Lanczos iteration limit and relative residual
    /// tolerance (the bisection places tests with a looser one than the reported μ*).
    pub fn mu_star_to(
        &self,
        k: &Gains<f64, N>,
        iterations: usize,
        tolerance: f64,
    ) -> Option<(f64, LanczosResult)> {
        let game = self.game.with_mu(0.0);
        let phi = game.zero_faults();
        let roll = game.rollout(k, &phi).ok()?;
        let started = Instant::now();
        let model = build(&game, &self.inner_engine, k, &phi, &roll.states);
        self.builds.record(false, started.elapsed());
        let dim = game.faults_per_stage() * game.steps();
        let mut products = HessianProducts::new(&model);
        let result = lambda_max(
            dim,
            |v| {
                let mut hv = DVector::zeros(dim);
                products.apply(v.as_slice(), hv.as_mut_slice());
                hv
            },
            iterations,
            tolerance,
        );
        Some((result.lambda_max / (2.0 * game.tau()), result))
    }
}
