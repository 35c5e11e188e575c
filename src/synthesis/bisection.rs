//! Bisection on μ (SPEC §7): `feasible(μ)` ⇔ the outer solve converges at μ and its final inner
//! problem is certified concave. The bracket is given or found from the initial gains: doubling
//! up to a feasible μ_u, then a descent to the first infeasible μ; every solve is warm-started from
//! the last feasible point; the search stops on the relative width `(μ_u − μ_l)/μ_u ≤ ε_bis`, or
//! reports that no infeasible μ exists above the floor.
//!
//! The descent halves μ. Its first step is re-based once: the first test sits at
//! `start_factor·μ*(K0)`, a scale set by the user's initial gains, and when the gains k₁ it found
//! have a threshold μ*(k₁) more than 16 times lower (light wrists on K0 give μ*(K0) ~ 1e7), the
//! descent starts at `start_factor·μ*(k₁)` instead, the same margin over k₁'s threshold as the
//! first test had over K0's, and the floor becomes `floor_fraction` times that start (a floor on
//! K0's scale can sit at the problem's own threshold: ur5like's did, 1e-6·7.7e7 = 77.3). Only
//! once: every jump changes the path of warm starts, and the predicate is path-dependent (a jump
//! at every feasible test moved the engineering case's μ_min by −1.7 %, see docs/benchmarks.md,
//! the "Synthesis speed" sections); later tests halve as before. While the bracket spans more
//! than a factor 2 the bisection splits it at the geometric mean (the width is relative), then at
//! the arithmetic mean. Neither changes the predicate or the stopping rule.
//!
//! Starts: every test is warm-started from the last feasible point; when that start fails (its
//! own threshold may lie between μ and μ_u), the floor test and the bisection tests make a second
//! outer solve cold from the lower corner of the box (the weakest control), and μ is infeasible
//! only when both fail (the descent tests use the warm start alone: their failure only triggers
//! the floor test). Only an interior
//! saddle counts as feasible: an outer solve that ends on the boundary of the certified gains
//! ([`Stop::Boundary`]: V_μ still decreasing towards gains whose inner problem is not concave) has
//! no saddle at μ. The predicate is path-dependent (the outer problem is non-convex); the report
//! lists every test and its start. When the descent first fails, the floor itself is tested before
//! bisecting: feasible there means the bound is not attained.

use super::Solver;
use super::ledger::BuildCount;
use super::model::Model;
use super::outer::{OuterFailure, OuterSolution, Stop};
use crate::controller::Gains;
use crate::faults::FaultVector;
use crate::robot::Manipulator;
use serde::Serialize;
use std::time::Instant;

/// A warm start: gains, faults (None: cold), the μ they were feasible at (None: initial gains),
/// and the model of that solution at that point (taken at the new μ instead of a first build).
type WarmStart<'a, const N: usize> = (
    &'a Gains<f64, N>,
    Option<&'a [FaultVector<f64, N>]>,
    Option<f64>,
    Option<&'a Model>,
);

/// One feasibility test, for the report.
#[derive(Debug, Clone, Serialize)]
pub struct BisectionStep {
    /// The phase: `bracket` (doubling, then the descent), `floor` (the floor itself, tested when
    /// the descent first fails) or `bisect`.
    pub phase: &'static str,
    /// μ tested.
    pub mu: f64,
    /// Whether μ is feasible.
    pub feasible: bool,
    /// Why not (empty when feasible).
    pub reason: String,
    /// Bracket after the test (`None`: side not yet found).
    pub mu_lower: Option<f64>,
    /// Upper end of the bracket after the test.
    pub mu_upper: Option<f64>,
    /// `V_μ(k(μ))` when feasible.
    #[serde(rename = "V")]
    pub value: Option<f64>,
    /// Outer iterations.
    pub outer_iterations: usize,
    /// Inner Newton iterations summed over the solve.
    pub inner_iterations: usize,
    /// Final inner residuals (feasible tests).
    pub inner_residuals: Vec<f64>,
    /// Projected gradient at the end (feasible tests).
    pub projected_gradient: Option<f64>,
    /// Extra outer solves from the box's lower corner (0: the warm start sufficed).
    pub corner_solves: usize,
    /// Whether the feasible point was found from the box's lower corner (the warm start having
    /// failed).
    pub from_corner: bool,
    /// μ*(k₁) of the first feasible gains when it re-based the descent at this test
    /// (`start_factor·μ*(k₁)`); `None` for every other test.
    pub placed_at_mu_star: Option<f64>,
    /// Wall time of the test \[s\] (the Lanczos run that placed it included).
    pub seconds: f64,
    /// The second-order models the test built, and their time: most of `seconds`
    /// ([`BuildCount`]; the iteration counts above leave out the certifying last build of every
    /// inner solve and the rejected line-search trials).
    pub model_builds: BuildCount,
}

/// The models every test of a search built, summed.
pub fn model_builds(steps: &[BisectionStep]) -> BuildCount {
    let mut total = BuildCount::default();
    for step in steps {
        total += step.model_builds;
    }
    total
}

/// How the search ended.
#[derive(Debug, Clone)]
pub enum BisectionOutcome<const N: usize> {
    /// μ_min bracketed to ε_bis.
    Attained {
        /// μ_u: the smallest feasible μ found (μ_min).
        mu_min: f64,
        /// μ_l: the largest infeasible μ found.
        mu_lower: f64,
        /// The outer solution at μ_u.
        solution: Box<OuterSolution<N>>,
    },
    /// The floor is feasible (reached by the descent, or tested directly when it first failed):
    /// the bound is not attained.
    NotAttained {
        /// The smallest μ tested (feasible), at the floor.
        mu_floor: f64,
        /// The outer solution there.
        solution: Box<OuterSolution<N>>,
    },
    /// No feasible μ was found (doubling limit reached, or the given μ_u is infeasible).
    NoFeasible {
        /// The largest μ tried.
        mu_max_tried: f64,
        /// Why it failed.
        reason: String,
    },
    /// The step limit was reached before the bracket closed.
    StepLimit {
        /// Bracket at the end.
        mu_lower: Option<f64>,
        /// Upper end.
        mu_upper: Option<f64>,
    },
}

/// A search and its history.
#[derive(Debug, Clone)]
pub struct Bisection<const N: usize> {
    /// How it ended.
    pub outcome: BisectionOutcome<N>,
    /// Every feasibility test in order.
    pub steps: Vec<BisectionStep>,
}

/// What the progress callback sees.
#[derive(Debug, Clone, Copy)]
pub struct Progress {
    /// Feasibility test number.
    pub step: usize,
    /// μ under test.
    pub mu: f64,
    /// Current bracket.
    pub bracket: (Option<f64>, Option<f64>),
    /// Outer Newton iteration.
    pub outer_iteration: usize,
    /// Current `V_μ`.
    pub value: f64,
    /// Current projected gradient.
    pub residual: f64,
}

/// How the first descent test was placed: μ*(k_u) when it re-based the descent, and the seconds
/// its Lanczos run took (charged to that test).
#[derive(Debug, Clone, Copy)]
struct Placement {
    mu_star: Option<f64>,
    seconds: f64,
    builds: BuildCount,
}

impl<R: Manipulator<N> + Clone, const N: usize> Solver<R, N> {
    /// Lanczos tolerance and iteration limit for placing the re-based descent (a placement, not
    /// a reported value: the Ritz value is a lower bound of μ*(k) at any iteration count).
    const PLACEMENT_TOLERANCE: f64 = 1e-3;
    const PLACEMENT_ITERATIONS: usize = 40;
    /// The descent is re-based only when it saves at least four halvings.
    const REBASE_RATIO: f64 = 16.0;

    /// The first descent test below the first feasible `mu_u` (gains `k_u`): `start_factor·μ*(k_u)`
    /// when that lies more than [`REBASE_RATIO`](Self::REBASE_RATIO) times below μ_u (K0's
    /// threshold, which placed the first test, says little about k_u's; the caller then re-bases
    /// the floor on it too), else the halving μ_u/2, never below the floor.
    fn first_descent(&self, mu_u: f64, k_u: &Gains<f64, N>, floor: f64) -> (f64, Placement) {
        let start = Instant::now();
        let probe = self.at_mu(mu_u);
        let threshold = probe
            .mu_star_to(k_u, Self::PLACEMENT_ITERATIONS, Self::PLACEMENT_TOLERANCE)
            .map(|(m, _)| m)
            .filter(|m| m.is_finite() && *m > 0.0);
        let seconds = start.elapsed().as_secs_f64();
        let factor = self.settings.start_factor;
        let mu_star = threshold.filter(|m| factor * m * Self::REBASE_RATIO < mu_u);
        let mu = mu_star.map_or((0.5 * mu_u).max(floor), |m| factor * m);
        let placement = Placement {
            mu_star,
            seconds,
            builds: probe.builds.count(),
        };
        (mu, placement)
    }

    /// Run the search from gains `k0`; `mu_start` seeds the bracket search when no bracket is
    /// configured (the caller passes 2·μ*(k0)).
    pub fn bisect(
        &self,
        k0: &Gains<f64, N>,
        mu_start: f64,
        mut progress: impl FnMut(&Progress),
    ) -> Bisection<N> {
        let s = &self.settings;
        let mut steps: Vec<BisectionStep> = Vec::new();
        let mut lower: Option<f64> = None;
        let mut upper: Option<(f64, Box<OuterSolution<N>>)>;
        let mut test = |mu: f64,
                        phase: &'static str,
                        warm: WarmStart<'_, N>,
                        lower: Option<f64>,
                        upper: Option<f64>,
                        steps: &mut Vec<BisectionStep>| {
            let start = Instant::now();
            let step = steps.len();
            let mut builds = BuildCount::default();
            let mut solve = |mu_t: f64,
                             k: &Gains<f64, N>,
                             phi: Option<&[FaultVector<f64, N>]>,
                             start_model: Option<&Model>| {
                let solver = self.at_mu(mu_t);
                let solution = solver.solve_outer_from(k, phi, start_model, |it, v, r| {
                    progress(&Progress {
                        step,
                        mu: mu_t,
                        bracket: (lower, upper),
                        outer_iteration: it,
                        value: v,
                        residual: r,
                    })
                });
                builds += solver.builds.count();
                solution
            };
            let mut corner_solves = 0;
            let mut from_corner = false;
            let mut result = solve(mu, warm.0, warm.1, warm.3);
            // Only an interior saddle counts (SPEC §7: the outer solve converges).
            let interior = |r: &Result<OuterSolution<N>, OuterFailure>| matches!(r, Ok(sol) if sol.stopped_on == Stop::ProjectedGradient);
            if !interior(&result) && phase != "bracket" && (warm.2.is_some() || warm.1.is_some()) {
                // Second start: the lower corner of the box (weakest control), cold.
                let corner = Gains::from_flat(&s.k_min);
                if corner.to_flat() != warm.0.to_flat() {
                    corner_solves += 1;
                    let r = solve(mu, &corner, None, None);
                    if interior(&r) {
                        result = r;
                        from_corner = true;
                    }
                }
            }
            let result = match result {
                Ok(sol) if sol.stopped_on == Stop::Boundary => Err(format!(
                    "no interior saddle: the minimiser of V_μ lies on the boundary of the certified gains \
                     (V_μ = {:.6}, projected gradient {:.3e}, μ*(k) ≈ μ)",
                    sol.inner.value(),
                    sol.projected_gradient
                )),
                Ok(sol) => Ok(sol),
                Err(e) => Err(e.to_string()),
            };
            let seconds = start.elapsed().as_secs_f64();
            let (feasible, reason) = match &result {
                Ok(_) => (true, String::new()),
                Err(e) => (false, e.clone()),
            };
            let (mut lo, mut up) = (lower, upper);
            if feasible {
                up = Some(mu);
            } else {
                lo = Some(mu);
            }
            steps.push(BisectionStep {
                phase,
                mu,
                feasible,
                reason,
                mu_lower: lo,
                mu_upper: up,
                value: result.as_ref().ok().map(|r| r.inner.value()),
                outer_iterations: result.as_ref().map(|r| r.history.len()).unwrap_or(0),
                inner_iterations: result.as_ref().map(|r| r.inner_iterations).unwrap_or(0),
                inner_residuals: result
                    .as_ref()
                    .map(|r| r.inner.residuals.clone())
                    .unwrap_or_default(),
                projected_gradient: result.as_ref().ok().map(|r| r.projected_gradient),
                corner_solves,
                from_corner,
                placed_at_mu_star: None,
                seconds,
                model_builds: builds,
            });
            result.ok()
        };

        // 1. An upper end: the configured μ_u, or doubling from mu_start.
        let (mut mu, doubling) = match s.bracket {
            Some((_, mu_u)) => (mu_u, false),
            None => (mu_start, true),
        };
        loop {
            if steps.len() >= s.max_bisection_steps {
                return Bisection {
                    outcome: BisectionOutcome::NoFeasible {
                        mu_max_tried: mu,
                        reason: "bisection step limit reached while searching a feasible μ".into(),
                    },
                    steps,
                };
            }
            match test(
                mu,
                "bracket",
                (k0, None, None, None),
                lower,
                None,
                &mut steps,
            ) {
                Some(sol) => {
                    upper = Some((mu, Box::new(sol)));
                    break;
                }
                None => {
                    lower = Some(mu);
                    if !doubling || mu > 1e12 {
                        let reason = steps.last().map(|s| s.reason.clone()).unwrap_or_default();
                        return Bisection {
                            outcome: BisectionOutcome::NoFeasible {
                                mu_max_tried: mu,
                                reason,
                            },
                            steps,
                        };
                    }
                    mu *= 2.0;
                }
            }
        }
        let mu_u0 = upper.as_ref().map(|u| u.0).expect("found above");
        let mut floor = s.floor_fraction * mu_u0;
        // 2. A lower end: the configured μ_l, or the descent down to the floor.
        if lower.is_none() {
            let (mut mu, mut placement) = match s.bracket {
                Some((mu_l, _)) => (mu_l, None),
                None => {
                    let (_, sol) = upper.as_ref().expect("upper end known");
                    let (mu, p) = self.first_descent(mu_u0, &sol.gains, floor);
                    if p.mu_star.is_some() {
                        // The re-based start is the problem's scale, K0's was not.
                        floor = s.floor_fraction * mu;
                    }
                    (mu, Some(p))
                }
            };
            loop {
                let (mu_u, sol) = upper.as_ref().expect("upper end known");
                let warm = (sol.gains, sol.inner.phi.clone(), *mu_u);
                let up = Some(*mu_u);
                let outcome = test(
                    mu,
                    "bracket",
                    (&warm.0, Some(&warm.1), Some(warm.2), Some(&sol.inner.model)),
                    None,
                    up,
                    &mut steps,
                );
                if let (Some(last), Some(p)) = (steps.last_mut(), placement.take()) {
                    last.placed_at_mu_star = p.mu_star;
                    last.seconds += p.seconds;
                    last.model_builds += p.builds;
                }
                match outcome {
                    Some(sol) => {
                        if mu <= floor {
                            return Bisection {
                                outcome: BisectionOutcome::NotAttained {
                                    mu_floor: mu,
                                    solution: Box::new(sol),
                                },
                                steps,
                            };
                        }
                        upper = Some((mu, Box::new(sol)));
                        mu = (0.5 * mu).max(floor);
                    }
                    None => {
                        lower = Some(mu);
                        // The predicate is path-dependent: before bisecting, test the floor itself
                        // (warm, then from the box's lower corner). Feasible there means the
                        // feasible μ reach the floor and the bound is not attained.
                        if mu > floor {
                            let (mu_u, sol) = upper.as_ref().expect("upper end known");
                            let warm = (sol.gains, sol.inner.phi.clone(), *mu_u);
                            if let Some(sol) = test(
                                floor,
                                "floor",
                                (&warm.0, Some(&warm.1), None, Some(&sol.inner.model)),
                                Some(mu),
                                Some(*mu_u),
                                &mut steps,
                            ) {
                                return Bisection {
                                    outcome: BisectionOutcome::NotAttained {
                                        mu_floor: floor,
                                        solution: Box::new(sol),
                                    },
                                    steps,
                                };
                            }
                        }
                        break;
                    }
                }
                if steps.len() >= s.max_bisection_steps {
                    return Bisection {
                        outcome: BisectionOutcome::StepLimit {
                            mu_lower: lower,
                            mu_upper: upper.map(|u| u.0),
                        },
                        steps,
                    };
                }
            }
        }
        // 3. Bisection.
        loop {
            let (mu_u, sol) = upper.as_ref().expect("upper end known");
            let mu_l = lower.expect("lower end known");
            if (mu_u - mu_l) / mu_u <= s.eps_bisection {
                let (mu_min, solution) = upper.expect("upper end known");
                return Bisection {
                    outcome: BisectionOutcome::Attained {
                        mu_min,
                        mu_lower: mu_l,
                        solution,
                    },
                    steps,
                };
            }
            if steps.len() >= s.max_bisection_steps {
                return Bisection {
                    outcome: BisectionOutcome::StepLimit {
                        mu_lower: lower,
                        mu_upper: Some(*mu_u),
                    },
                    steps,
                };
            }
            let mu = if *mu_u > 2.0 * mu_l {
                (mu_l * mu_u).sqrt()
            } else {
                0.5 * (mu_l + mu_u)
            };
            let warm = (sol.gains, sol.inner.phi.clone(), *mu_u);
            let up = Some(*mu_u);
            match test(
                mu,
                "bisect",
                (&warm.0, Some(&warm.1), Some(warm.2), Some(&sol.inner.model)),
                lower,
                up,
                &mut steps,
            ) {
                Some(sol) => upper = Some((mu, Box::new(sol))),
                None => lower = Some(mu),
            }
        }
    }
}
