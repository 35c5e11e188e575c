//! Tolerances, iteration limits and the gain box of the synthesis (the `[synthesis]` config section
//! maps onto this).

/// Solver settings (defaults: SPEC §5–7).
#[derive(Debug, Clone, PartialEq)]
pub struct Settings {
    /// ε_N: Newton stops on `‖∇_φ J‖_{L²} ≤ ε_N` (inner) and on the projected gradient (outer).
    pub eps_newton: f64,
    /// ε_bis: bisection stops on `(μ_u − μ_l)/μ_u ≤ ε_bis`.
    pub eps_bisection: f64,
    /// Lower gain bounds (flat `[KP; KD; KI]`).
    pub k_min: Vec<f64>,
    /// Upper gain bounds.
    pub k_max: Vec<f64>,
    /// Inner Newton iteration limit.
    pub max_inner_iterations: usize,
    /// Outer Newton iteration limit.
    pub max_outer_iterations: usize,
    /// Bisection step limit (bracket search included).
    pub max_bisection_steps: usize,
    /// Armijo constant c₁.
    pub armijo: f64,
    /// Stability guard limit on `τ·KDⱼ/Mⱼⱼ` along the trajectories; `None` disables (forced).
    pub stability_limit: Option<f64>,
    /// Bracket floor as a fraction of the first feasible μ, or of the re-based descent's start
    /// (SPEC §7: 1e-6).
    pub floor_fraction: f64,
    /// Margin over a threshold at which a test starts from gains k: the first test is at
    /// `start_factor·μ*(K0)`, and a re-based descent starts at `start_factor·μ*(k₁)`.
    pub start_factor: f64,
    /// Optional initial bracket `[μ_l, μ_u]`.
    pub bracket: Option<(f64, f64)>,
    /// Lanczos iteration limit for μ*(k).
    pub lanczos_iterations: usize,
    /// Lanczos relative residual tolerance.
    pub lanczos_tolerance: f64,
}

impl Settings {
    /// Defaults with the SPEC §6 box `[1e-3, 1e4]` for `nk` gains.
    pub fn with_gains(nk: usize) -> Self {
        Settings {
            eps_newton: 1e-4,
            eps_bisection: 1e-3,
            k_min: vec![1e-3; nk],
            k_max: vec![1e4; nk],
            max_inner_iterations: 30,
            max_outer_iterations: 30,
            max_bisection_steps: 80,
            armijo: 1e-4,
            stability_limit: Some(0.3),
            floor_fraction: 1e-6,
            start_factor: 2.0,
            bracket: None,
            lanczos_iterations: 200,
            lanczos_tolerance: 1e-8,
        }
    }
}

impl Settings {
    /// Settings from a config's `[synthesis]` section (and its stability limit, unless forced).
    pub fn from_config(config: &crate::config::Config) -> Self {
        let sy = &config.synthesis;
        Settings {
            eps_newton: sy.eps_newton,
            eps_bisection: sy.eps_bisection,
            k_min: sy.k_min.values(config.dof()),
            k_max: sy.k_max.values(config.dof()),
            max_inner_iterations: sy.max_inner_iterations,
            max_outer_iterations: sy.max_outer_iterations,
            max_bisection_steps: sy.max_bisection_steps,
            armijo: 1e-4,
            stability_limit: (!sy.force).then_some(config.integrator.stability_limit),
            floor_fraction: sy.floor_fraction,
            start_factor: sy.start_factor,
            bracket: match sy.bracket.as_slice() {
                [l, h] => Some((*l, *h)),
                _ => None,
            },
            lanczos_iterations: sy.lanczos_iterations,
            lanczos_tolerance: sy.lanczos_tolerance,
        }
    }
}

impl Settings {
    /// Fraction of the stability limit at which the KD bound is placed.
    pub const GUARD_MARGIN: f64 = 0.95;

    /// The AB4 stability guard `τ·KDⱼ/Mⱼⱼ < limit` as box bounds on KD: `KDⱼ ≤ 0.95·limit·Mⱼⱼ/τ`
    /// with `Mⱼⱼ` the smaller of its values at the initial and the target configuration. The
    /// projected Newton then treats the guard as the constraint it is (a gain on it is reported on
    /// its bound); the guard is still checked along every trial trajectory. Bounds that would fall
    /// below `k_min` (pinned gains) are left alone.
    pub fn cap_kd_for_guard<R: crate::robot::Manipulator<N> + Clone, const N: usize>(
        &mut self,
        game: &super::Game<R, N>,
    ) {
        let Some(limit) = self.stability_limit else {
            return;
        };
        let q_ref = game.closed_loop.q_ref;
        let q0 = game.x0.column(0) + q_ref;
        let robot = &game.closed_loop.robot;
        let (m0, m1) = (robot.inertia(&q0), robot.inertia(&q_ref));
        for j in 0..N {
            let cap = Self::GUARD_MARGIN * limit * m0[(j, j)].min(m1[(j, j)]) / game.tau();
            let slot = N + j;
            if cap < self.k_max[slot] && cap >= self.k_min[slot] {
                self.k_max[slot] = cap;
            }
        }
    }
}
