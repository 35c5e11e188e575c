//! Proposition 1 of the paper (its eqs. 19–23), reconstructed, evaluated as diagnostics only.
//!
//! The extracted text lost every operator; the reconstruction below restores them from the proof
//! (eqs. 33–39: the Lyapunov candidate's positivity and the dissipation inequality's coefficients of
//! `‖q̂‖²`, `‖q'‖²`, `‖q'‖‖φ̂v‖`, `‖q̂‖‖φ̂v‖`), with the constants a₁, c₁, d₁ of Table 3:
//!
//! ```text
//! (19)  α·λmin(KD) − λmax(KI)/α − α²·a₁ > 0
//! (20)  α·(a₁ + (c₁ + d₁‖q‖)‖q̂‖) − λmax(KD) + μ ≤ 0
//! (21)  α·(μ − λmin(KI)) ≤ 0
//! (22)  1 − λmax(KD)·σmax(Fv) ≤ 0
//! (23)  α·(α − λmax(KD)·σmax(Fv)) ≤ 0
//! ```
//!
//! for some α > 0, with ‖q‖, ‖q̂‖ taken at the initial state. The signs are our reading; the
//! synthesis never uses these conditions (the bisection's predicate is the certificate, SPEC §7).

use serde::Serialize;

/// The inputs of the conditions.
#[derive(Debug, Clone, Copy)]
pub struct PropositionInputs {
    /// λmin(KD), λmax(KD), λmin(KI), λmax(KI).
    pub kd_min: f64,
    /// λmax(KD).
    pub kd_max: f64,
    /// λmin(KI).
    pub ki_min: f64,
    /// λmax(KI).
    pub ki_max: f64,
    /// Table 3's a₁, c₁, d₁.
    pub a1: f64,
    /// c₁.
    pub c1: f64,
    /// d₁.
    pub d1: f64,
    /// ‖q‖ and ‖q̂‖ at the initial state.
    pub q_norm: f64,
    /// ‖q̂‖.
    pub q_hat_norm: f64,
    /// σmax(Fv).
    pub fv_sigma: f64,
    /// μ.
    pub mu: f64,
}

/// The conditions' left-hand sides at the best α found, and whether each holds.
#[derive(Debug, Clone, Serialize)]
pub struct PropositionReport {
    /// α used (the one satisfying most conditions, then largest margin of (19)).
    pub alpha: f64,
    /// Left-hand sides of (19)–(23).
    pub lhs: [f64; 5],
    /// Whether each condition holds.
    pub holds: [bool; 5],
    /// Whether all hold (the proposition's premise).
    pub all_hold: bool,
    /// A note on the reconstruction.
    pub note: &'static str,
}

/// Evaluate the conditions on a logarithmic α grid and report the best α.
pub fn evaluate(p: &PropositionInputs) -> PropositionReport {
    let at = |alpha: f64| -> ([f64; 5], [bool; 5]) {
        let lhs = [
            alpha * p.kd_min - p.ki_max / alpha - alpha * alpha * p.a1,
            alpha * (p.a1 + (p.c1 + p.d1 * p.q_norm) * p.q_hat_norm) - p.kd_max + p.mu,
            alpha * (p.mu - p.ki_min),
            1.0 - p.kd_max * p.fv_sigma,
            alpha * (alpha - p.kd_max * p.fv_sigma),
        ];
        let holds = [
            lhs[0] > 0.0,
            lhs[1] <= 0.0,
            lhs[2] <= 0.0,
            lhs[3] <= 0.0,
            lhs[4] <= 0.0,
        ];
        (lhs, holds)
    };
    let mut best: Option<(f64, [f64; 5], [bool; 5])> = None;
    for e in 0..=240 {
        let alpha = 10f64.powf(-6.0 + e as f64 * 0.05);
        let (lhs, holds) = at(alpha);
        let score = holds.iter().filter(|&&h| h).count();
        let better = match &best {
            None => true,
            Some((_, bl, bh)) => {
                let bs = bh.iter().filter(|&&h| h).count();
                score > bs || (score == bs && lhs[0] > bl[0])
            }
        };
        if better {
            best = Some((alpha, lhs, holds));
        }
    }
    let (alpha, lhs, holds) = best.expect("grid is not empty");
    PropositionReport {
        alpha,
        lhs,
        holds,
        all_hold: holds.iter().all(|&h| h),
        note: "reconstructed from the garbled eqs. 19-23 (see synthesis::proposition); diagnostics only",
    }
}
