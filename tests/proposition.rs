//! Proposition 1's diagnostics (`synthesis::proposition::evaluate`) on inputs simple enough to
//! evaluate every condition by hand: the left-hand sides of (19)–(23), each holds/fails flag, and
//! the α the report picks (the α of the logarithmic grid `10^(−6 + 0.05e)`, `e = 0..=240`, that
//! satisfies most conditions, ties broken by the largest left-hand side of (19)).
//!
//! The conditions, as the module documents them (λ's of the diagonal gains, B := a₁ + (c₁ +
//! d₁‖q‖)‖q̂‖):
//!
//! ```text
//! (19)  α·λmin(KD) − λmax(KI)/α − α²·a₁ > 0
//! (20)  α·B − λmax(KD) + μ ≤ 0
//! (21)  α·(μ − λmin(KI)) ≤ 0
//! (22)  1 − λmax(KD)·σmax(Fv) ≤ 0
//! (23)  α·(α − λmax(KD)·σmax(Fv)) ≤ 0
//! ```
//!
//! The expected α is derived by hand in each test (which grid exponents satisfy which condition),
//! never taken from the code; the left-hand sides are then the conditions' arithmetic at that α,
//! written out in the test and cross-checked against values computed by hand to 5 digits.

use faultpid::synthesis::proposition::{PropositionInputs, PropositionReport, evaluate};

/// The grid point `10^(−6 + 0.05e)`, written as the module documents its grid.
fn grid_alpha(e: u32) -> f64 {
    10f64.powf(-6.0 + f64::from(e) * 0.05)
}

/// Shared inputs: λmin(KD) = 10, λmax(KD) = 20, λmin(KI) = 4, λmax(KI) = 8, c₁ = 0.5, d₁ = 1,
/// ‖q‖ = 2, ‖q̂‖ = 1 (so B = a₁ + (0.5 + 1·2)·1 = a₁ + 2.5).
fn inputs(a1: f64, ki_max: f64, fv_sigma: f64, mu: f64) -> PropositionInputs {
    PropositionInputs {
        kd_min: 10.0,
        kd_max: 20.0,
        ki_min: 4.0,
        ki_max,
        a1,
        c1: 0.5,
        d1: 1.0,
        q_norm: 2.0,
        q_hat_norm: 1.0,
        fv_sigma,
        mu,
    }
}

/// Assert the report's α, left-hand sides and flags. `lhs` is the test's own arithmetic at the
/// expected α; `by_hand` the same values rounded by hand (a check on the transcription of the
/// formulas, to 5e-5). Relative tolerance 1e-12 on α and the lhs: both sides evaluate the same
/// few-operation expressions, so only rounding (≲ 1e-15 relative) separates them; a wrong grid
/// point differs by a factor 10^0.05 ≈ 1.12.
fn check(
    name: &str,
    r: &PropositionReport,
    alpha: f64,
    lhs: [f64; 5],
    by_hand: [f64; 5],
    holds: [bool; 5],
) {
    println!(
        "{name}: α = {} (expected {alpha}), lhs = {:?}, holds = {:?}",
        r.alpha, r.lhs, r.holds
    );
    assert!(
        (r.alpha - alpha).abs() <= 1e-12 * alpha,
        "{name}: α = {}, expected {alpha}",
        r.alpha
    );
    for c in 0..5 {
        let margin = (r.lhs[c] - lhs[c]).abs();
        println!(
            "{name}: ({}) lhs {:.12} vs test {:.12}: |Δ| = {margin:.2e}; vs by hand {:.5}",
            19 + c,
            r.lhs[c],
            lhs[c],
            by_hand[c]
        );
        assert!(
            margin <= 1e-12 * lhs[c].abs().max(1.0),
            "{name}: lhs of ({}) = {}, expected {}",
            19 + c,
            r.lhs[c],
            lhs[c]
        );
        assert!(
            (lhs[c] - by_hand[c]).abs() <= 5e-5,
            "{name}: the test's arithmetic for ({}) disagrees with the hand value",
            19 + c
        );
    }
    assert_eq!(r.holds, holds, "{name}: flags");
    assert_eq!(r.all_hold, holds.iter().all(|&h| h), "{name}: all_hold");
}

/// All five conditions hold on an α interval, and the report picks the grid α in it with the
/// largest (19) margin, even though a larger α has a larger (19) lhs but violates (20).
///
/// a₁ = 0.1, σmax(Fv) = 1, μ = 2, so B = 2.6 and:
/// * (20): 2.6α − 20 + 2 ≤ 0 ⇔ α ≤ 18/2.6 = 6.923;
/// * (21): α·(2 − 4) = −2α ≤ 0 for every α;
/// * (22): 1 − 20·1 = −19 ≤ 0;
/// * (23): α(α − 20) ≤ 0 ⇔ α ≤ 20;
/// * (19): 10α − 8/α − 0.1α² > 0 ⇔ α ∈ (0.8985, ≈100), and it increases with α there
///   (derivative 10 + 8/α² − 0.2α > 0 for α < 50).
///
/// All hold on (0.8985, 6.923]; (19) is largest at its right end, i.e. at the largest grid point
/// ≤ 6.923: log10 6.923 = 0.8403, so 10^0.80 (e = 136; e = 137 gives 7.079 > 6.923).
#[test]
fn all_conditions_hold_and_alpha_is_the_largest_grid_point_satisfying_all() {
    let r = evaluate(&inputs(0.1, 8.0, 1.0, 2.0));
    let a = 10f64.powf(0.8);
    let lhs = [
        10.0 * a - 8.0 / a - 0.1 * a * a,
        a * (0.1 + (0.5 + 1.0 * 2.0) * 1.0) - 20.0 + 2.0,
        a * (2.0 - 4.0),
        1.0 - 20.0 * 1.0,
        a * (a - 20.0 * 1.0),
    ];
    // α = 6.309573: 63.09573 − 1.26791 − 3.98107; 16.40489 − 18; −2α; −19; α·(−13.690427).
    let by_hand = [57.84675, -1.59511, -12.61915, -19.0, -86.38075];
    check("all hold", &r, a, lhs, by_hand, [true; 5]);
    // The next grid point has a larger (19) lhs but breaks (20): more conditions win.
    let next = grid_alpha(137);
    assert!(10.0 * next - 8.0 / next - 0.1 * next * next > lhs[0]);
    assert!(next * 2.6 - 18.0 > 0.0);
}

/// Two conditions fail for every α and the others cannot all hold together: the report keeps the
/// best count (2) and breaks the tie by (19)'s margin.
///
/// a₁ = 0.1, σmax(Fv) = 0.04 (λmax(KD)·σ = 0.8), μ = 5:
/// * (21): α·(5 − 4) = α > 0: fails for every α;
/// * (22): 1 − 0.8 = 0.2 > 0: fails (no α in it);
/// * (23): α(α − 0.8) ≤ 0 ⇔ α ≤ 0.8;
/// * (20): 2.6α − 15 ≤ 0 ⇔ α ≤ 5.769;
/// * (19): α > 0.8985 (as above).
///
/// Counts: α ≤ 0.8 → {(20), (23)} = 2 with (19)'s lhs < 0; α ∈ (0.8985, 5.769] → {(19), (20)} = 2
/// with (19)'s lhs > 0 and increasing; elsewhere ≤ 1. The tie goes to the largest grid point
/// ≤ 5.769: log10 5.769 = 0.7611, so 10^0.75 (e = 135).
#[test]
fn failing_conditions_are_flagged_and_the_tie_is_broken_by_the_margin_of_19() {
    let r = evaluate(&inputs(0.1, 8.0, 0.04, 5.0));
    let a = 10f64.powf(0.75);
    let lhs = [
        10.0 * a - 8.0 / a - 0.1 * a * a,
        a * (0.1 + (0.5 + 1.0 * 2.0) * 1.0) - 20.0 + 5.0,
        a * (5.0 - 4.0),
        1.0 - 20.0 * 0.04,
        a * (a - 20.0 * 0.04),
    ];
    // α = 5.623413: 56.23413 − 1.42262 − 3.16228; 14.62087 − 15; α; 0.2; α·4.823413.
    let by_hand = [51.64923, -0.37913, 5.62341, 0.2, 27.12405];
    check(
        "some fail",
        &r,
        a,
        lhs,
        by_hand,
        [true, true, false, false, false],
    );
    assert!(!r.all_hold);
}

/// When (19)'s lhs peaks inside the interval where all conditions hold, the report picks the grid
/// point nearest the peak (largest margin), not the largest admissible α.
///
/// a₁ = 2, λmax(KI) = 7, σmax(Fv) = 1, μ = 2: B = 4.5, (20) ⇔ α ≤ 4; (21)–(23) hold as in the
/// first test for α ≤ 20; (19): 10α − 7/α − 2α² > 0 ⇔ 10α² − 2α³ > 7, true on ≈ (0.93, 4.85).
/// All hold on ≈ (0.93, 4], whose largest grid point is 10^0.6 = 3.98 (e = 132). But (19)'s lhs
/// is concave (second derivative −14/α³ − 4 < 0) with its peak where 10 + 7/α² − 4α = 0, at
/// α ≈ 2.734 (solved below by bisection): its maximum over the grid is at one of the two grid
/// points bracketing the peak, 10^0.40 = 2.512 (e = 128) and 10^0.45 = 2.818 (e = 129); by hand
/// 25.119 − 2.787 − 12.619 = 9.713 < 28.184 − 2.484 − 15.887 = 9.814, so 10^0.45.
#[test]
fn alpha_maximises_the_margin_of_19_not_alpha_itself() {
    let r = evaluate(&inputs(2.0, 7.0, 1.0, 2.0));
    let lhs19 = |a: f64| 10.0 * a - 7.0 / a - 2.0 * a * a;
    // Peak of (19)'s lhs: its derivative changes sign once on [1, 4].
    let (mut lo, mut hi) = (1.0_f64, 4.0_f64);
    for _ in 0..100 {
        let mid = 0.5 * (lo + hi);
        if 10.0 + 7.0 / (mid * mid) - 4.0 * mid > 0.0 {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    let peak = 0.5 * (lo + hi);
    println!("peak of (19)'s lhs at α = {peak:.6}");
    assert!(grid_alpha(128) < peak && peak < grid_alpha(129));
    assert!(lhs19(grid_alpha(129)) > lhs19(grid_alpha(128)));
    // 10^0.6 still satisfies (20) (4.5·3.981 − 18 = −0.085 ≤ 0): it is admissible, just worse.
    assert!(4.5 * grid_alpha(132) - 18.0 <= 0.0 && lhs19(grid_alpha(132)) < lhs19(grid_alpha(129)));
    let a = 10f64.powf(0.45);
    let lhs = [
        lhs19(a),
        a * (2.0 + (0.5 + 1.0 * 2.0) * 1.0) - 20.0 + 2.0,
        a * (2.0 - 4.0),
        1.0 - 20.0 * 1.0,
        a * (a - 20.0 * 1.0),
    ];
    // α = 2.818383: 28.18383 − 2.48370 − 15.88656; 12.68272 − 18; −2α; −19; α·(−17.181617).
    let by_hand = [9.81357, -5.31728, -5.63677, -19.0, -48.42438];
    check("interior peak", &r, a, lhs, by_hand, [true; 5]);
}
