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
    /// Bracket floor as a fraction of the first feasible μ (SPEC §7: 1e-6).
    pub floor_fraction: f64,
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
            max_inner_iterations: 60,
            max_outer_iterations: 60,
            max_bisection_steps: 80,
            armijo: 1e-4,
            stability_limit: Some(0.3),
            floor_fraction: 1e-6,
            bracket: None,
            lanczos_iterations: 200,
            lanczos_tolerance: 1e-8,
        }
    }
}
