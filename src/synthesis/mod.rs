//! The min–max synthesis of SPEC §4–8: worst-case faults for fixed gains (inner problem), gains for
//! fixed μ (outer problem), bisection on μ, and the independent μ*(k) estimate.
//!
//! | module | job |
//! |---|---|
//! | [`game`] | the discrete game: stage map kinds, rollout, `J_μ` |
//! | [`stage`] | stage derivatives of `f`, `v` (and the RK4 start-up) by dual / hyper-dual numbers |
//! | [`model`] | the second-order model along a trajectory (adjoint sweep, Lagrangian Hessians) |
//! | `parallel` | how a build spreads its stages over threads (the same numbers for any count) |
//! | [`riccati`] | the backward Riccati recursion: exact Newton step, certificate, reduced Hessian in k |
//! | [`hessian`] | matrix-free Hessian–vector products (second-order adjoint), dense Hessian for tests |
//! | [`lanczos`] | λ_max by Lanczos |
//! | [`tridiagonal`] | the largest eigenvalue of the Lanczos matrix, and its eigenvector's last entry |
//! | [`ledger`] | how many models a solve built, and their time |
//! | [`inner`] | `V_μ(k) = max_φ J_μ(k, φ)` by Newton with Armijo backtracking, and μ*(k) |
//! | [`outer`] | `min_k V_μ(k)` in the box by projected Newton (Danskin gradient, reduced Hessian) |
//! | [`bisection`] | bracket and bisection on μ |
//! | [`proposition`] | Proposition 1's conditions (reconstructed) as diagnostics |
//! | [`settings`] | tolerances, limits, the box |

pub mod bisection;
pub mod flat;
pub mod game;
pub mod hessian;
pub mod inner;
pub mod lanczos;
pub mod ledger;
pub mod linalg;
pub mod model;
pub mod mu_terms;
pub mod outer;
mod parallel;
pub mod proposition;
pub mod report;
pub mod result;
pub mod riccati;
pub mod rk4_chain;
pub mod robot_node;
pub mod settings;
pub mod stage;
pub mod stage_maps;
pub mod tridiagonal;

pub use game::{FaultPath, Game, Rollout, StageKind};
pub use settings::Settings;

use crate::robot::Manipulator;
use stage::{Layout, StageEngine};

/// A game together with its two derivative engines (over `(x, φ)` and over `(x, k, φ)`) and the
/// solver settings: everything the inner, outer and bisection solvers share.
#[derive(Debug, Clone)]
pub struct Solver<R, const N: usize> {
    /// The game (μ is set per solve).
    pub game: Game<R, N>,
    /// Stage derivatives over `(x, φ)` (inner problem).
    pub inner_engine: StageEngine<R, N>,
    /// Stage derivatives over `(x, k, φ)` (outer problem).
    pub outer_engine: StageEngine<R, N>,
    /// Tolerances and limits.
    pub settings: Settings,
    /// The models this solver built ([`ledger::BuildLedger`]).
    pub builds: ledger::BuildLedger,
}

impl<R: Manipulator<N> + Clone, const N: usize> Solver<R, N> {
    /// Set up the engines for a game.
    pub fn new(game: Game<R, N>, settings: Settings) -> Self {
        let tau = game.tau();
        let history = game.has_adams_steps();
        let layout = |with_k: bool| {
            let layout = Layout::new(N, with_k, history, &game.active_faults);
            if game.has_previous_readings() {
                layout.with_previous_readings()
            } else {
                layout
            }
        };
        let inner_engine = StageEngine::new(&game.closed_loop, layout(false), tau);
        let outer_engine = StageEngine::new(&game.closed_loop, layout(true), tau);
        let mut settings = settings;
        settings.cap_kd_for_guard(&game);
        Solver {
            game,
            inner_engine,
            outer_engine,
            settings,
            builds: ledger::BuildLedger::default(),
        }
    }

    /// The same solver at another μ, with a fresh [`ledger::BuildLedger`].
    pub fn at_mu(&self, mu: f64) -> Self {
        let mut s = self.clone();
        s.game.weights.mu = mu;
        s.builds = ledger::BuildLedger::default();
        s
    }
}
