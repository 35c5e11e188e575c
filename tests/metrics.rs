//! The figures of merit (`metrics::performance_of_series`, `metrics::performance`) as values:
//! 2 % settling time and final error of responses whose band crossings are known in closed form.
//!
//! The rule the code documents: the settling time of joint j is the first grid time after which
//! `|q̂ⱼ| ≤ 0.02·|q_dⱼ − q0ⱼ|` holds at every later grid point (`None` when the joint is outside
//! the band at `tf` or its step is zero). For a response that enters the band for the last time
//! at `t_c` (and whose last excursion spans several grid steps), that is the first grid time
//! `≥ t_c`: exactly one grid point, within `[t_c, t_c + Δt)`. The tests find the grid point
//! from `t_c` (closed form or bisection on the formula) and assert equality, plus the bracket.

use faultpid::config::Config;
use faultpid::faults::FaultProcess;
use faultpid::integrators::Method;
use faultpid::metrics::{Performance, SETTLING_FRACTION, performance, performance_of_series};
use nalgebra::Vector3;

/// `t_i = i·Δt` for `i = 0..=n`.
fn grid(n: usize, dt: f64) -> Vec<f64> {
    (0..=n).map(|i| i as f64 * dt).collect()
}

/// The performance of per-joint error signals `e_j(t)` sampled on `times`; applied force and
/// effort given separately.
fn perf(
    step: Vector3<f64>,
    times: &[f64],
    e: &dyn Fn(usize, f64) -> f64,
    applied: &dyn Fn(usize, f64) -> f64,
) -> Performance {
    let sample = |f: &dyn Fn(usize, f64) -> f64| -> Vec<Vector3<f64>> {
        times
            .iter()
            .map(|&t| Vector3::from_fn(|j, _| f(j, t)))
            .collect()
    };
    let q_hat = sample(e);
    let a = sample(applied);
    let v = sample(&|j, t| 0.5 * applied(j, t));
    performance_of_series(&step, times, &q_hat, &a, &v)
}

/// A root of `f` on `[a, b]` (`f(a)`, `f(b)` of opposite signs) by 200 bisections.
fn bisect(f: impl Fn(f64) -> f64, mut a: f64, mut b: f64) -> f64 {
    let fa = f(a);
    assert!(fa * f(b) < 0.0, "no sign change on [{a}, {b}]");
    for _ in 0..200 {
        let m = 0.5 * (a + b);
        if (f(m) > 0.0) == (fa > 0.0) {
            a = m;
        } else {
            b = m;
        }
    }
    0.5 * (a + b)
}

/// The first time of `times` at or after `t_c`, checked to be more than `slack` away from `t_c`
/// and from the previous grid time (so the expected grid point is not a rounding coin-flip).
fn first_grid_time_after(times: &[f64], t_c: f64, slack: f64) -> f64 {
    let i = times
        .iter()
        .position(|&t| t >= t_c)
        .expect("t_c inside the grid");
    assert!(
        times[i] - t_c > slack && t_c - times[i - 1] > slack,
        "t_c = {t_c} too close to a grid time"
    );
    times[i]
}

/// Settling and final error of three closed-form responses on a 1 ms grid over [0, 1] s:
/// * joint 1, first order `e = e0·exp(−t/T)`, T = 0.1 s: it enters the 2 % band `|e| ≤ 0.02|e0|`
///   at `t_c = T·ln 50 = 0.391202 s` and stays: settling at the grid time 0.392;
/// * joint 2, critically damped `e = e0(1 + ωt)e^{−ωt}`, ω = 20 rad/s (monotone: ė =
///   −e0ω²t·e^{−ωt}): `t_c = x*/ω` with `(1 + x*)e^{−x*} = 0.02`, x* ≈ 5.8339 (bisection below);
/// * joint 3, first order towards an offset, `e = e0(0.05 + 0.95·exp(−t/T))`: it ends at 5 % of
///   its step, outside the band: never settles (`None`).
///
/// `e0 = −step` (the error starts at `q0 − q_d`), negative for joints 1 and 3 so a final error
/// reported without its sign would fail. The settling times are asserted equal to the grid point
/// (the rule's resolution is one grid step; `t_c` is checked to be ≥ 1e-6 s from any grid time);
/// the final error is `q̂(tf)` itself, asserted bit for bit against the formula evaluated at tf
/// (the series holds exactly those values). Peak torque: `max|applied|`, with a known maximum
/// at a grid point.
#[test]
fn settling_time_and_final_error_of_first_and_second_order_responses() {
    let (dt, n) = (1e-3, 1000);
    let times = grid(n, dt);
    let step = Vector3::new(0.5, -0.2, 0.1);
    let (tc, w) = (0.1, 20.0);
    let e = |j: usize, t: f64| -> f64 {
        let e0 = -step[j];
        match j {
            0 => e0 * (-t / tc).exp(),
            1 => e0 * (1.0 + w * t) * (-w * t).exp(),
            _ => e0 * (0.05 + 0.95 * (-t / tc).exp()),
        }
    };
    // Applied force with |peak| c_j at t = 0.25 (a grid point), the sign negative for joint 2.
    let peaks = [3.0, -7.0, 0.4];
    let applied = |j: usize, t: f64| peaks[j] * (-(t - 0.25) * (t - 0.25) * 40.0).exp();
    let p = perf(step, &times, &e, &applied);

    let t1 = tc * 50f64.ln();
    let x_star = bisect(|x| (1.0 + x) * (-x).exp() - SETTLING_FRACTION, 1.0, 20.0);
    let t2 = x_star / w;
    println!(
        "closed-form band entries: t1 = T·ln 50 = {t1:.9}, t2 = x*/ω = {t2:.9} (x* = {x_star:.9})"
    );
    let expected = [
        first_grid_time_after(&times, t1, 1e-6),
        first_grid_time_after(&times, t2, 1e-6),
    ];
    for j in 0..2 {
        let got = p.settling_time_2pct[j].expect("settles");
        let t_c = [t1, t2][j];
        println!(
            "joint {}: settling {got} s, closed-form crossing {t_c:.9} s, grid point {} s, lag {:.3e} s (< Δt = {dt})",
            j + 1,
            expected[j],
            got - t_c
        );
        assert_eq!(got, expected[j], "joint {}", j + 1);
        assert!(got >= t_c && got - t_c < dt);
    }
    assert_eq!(
        p.settling_time_2pct[2], None,
        "joint 3 ends at 5 % of its step"
    );
    for (j, peak) in peaks.iter().enumerate() {
        let closed_form = e(j, 1.0);
        println!(
            "joint {}: final error {:.6e}, closed form {closed_form:.6e}",
            j + 1,
            p.final_error[j]
        );
        assert_eq!(p.final_error[j], closed_form, "joint {}", j + 1);
        assert_eq!(p.peak_torque[j], peak.abs());
        assert_eq!(p.peak_effort[j], 0.5 * peak.abs());
    }
    // The hand values: −0.5·e^{−10} = −2.27e-5; 0.2·21·e^{−20} = 8.7e-9; −0.1·(0.05 + 0.95e^{−10}).
    assert!((p.final_error[0] + 2.2700e-5).abs() < 5e-9);
    assert!((p.final_error[2] + 0.1 * 0.05).abs() < 1e-5);
}

/// An underdamped response enters the band early and leaves it again: the settling time is its
/// *final* entry into the band, not the first; a sustained oscillation never settles.
///
/// Joint 1: `e = e0·e^{−ζωt}(cos ω_d t + (ζω/ω_d) sin ω_d t)`, ζ = 0.3, ω = 20, ω_d = ω√(1−ζ²),
/// e0 = −0.5. Its band crossings are found by scanning the formula every Δt/50 and bisecting each
/// sign change: first entry ≈ 0.0965 s, final entry ≈ 0.5615 s; the last excursion outside the
/// band spans ≈ 0.12 s (> 2Δt, asserted), so the grid sees it and the settling time is the first
/// grid time ≥ the final entry (one grid step resolution, as for the monotone responses).
/// Joint 2: `e = e0·cos(ωt)`: outside the band at tf, `None`. Joint 3: zero step, `None`.
#[test]
fn settling_is_the_final_entry_into_the_band_and_oscillations_never_settle() {
    let (dt, n) = (1e-3, 1500);
    let times = grid(n, dt);
    let step = Vector3::new(0.5, 0.3, 0.0);
    let (zeta, w) = (0.3_f64, 20.0_f64);
    let wd = w * (1.0 - zeta * zeta).sqrt();
    let under =
        |t: f64| -0.5 * (-zeta * w * t).exp() * ((wd * t).cos() + zeta * w / wd * (wd * t).sin());
    let e = |j: usize, t: f64| match j {
        0 => under(t),
        1 => -0.3 * (w * t).cos(),
        _ => 1e-3 * t,
    };
    let p = perf(step, &times, &e, &|_, _| 0.0);

    let band = SETTLING_FRACTION * 0.5;
    let g = |t: f64| under(t).abs() - band;
    let fine = dt / 50.0;
    let mut crossings = Vec::new();
    let mut k = 1;
    while (k as f64) * fine <= 1.5 {
        let (a, b) = ((k - 1) as f64 * fine, k as f64 * fine);
        if (g(a) > 0.0) != (g(b) > 0.0) {
            crossings.push(bisect(g, a, b));
        }
        k += 1;
    }
    println!("band crossings of the underdamped response: {crossings:?}");
    assert!(
        crossings.len() >= 5,
        "the response re-enters the band several times"
    );
    let final_entry = *crossings.last().unwrap();
    let last_excursion = final_entry - crossings[crossings.len() - 2];
    assert!(last_excursion > 2.0 * dt, "{last_excursion}");
    let expected = first_grid_time_after(&times, final_entry, 1e-6);
    let got = p.settling_time_2pct[0].expect("settles");
    println!(
        "underdamped: settling {got} s, final entry {final_entry:.9} s (first entry {:.6} s), lag {:.3e} s",
        crossings[0],
        got - final_entry
    );
    assert_eq!(got, expected);
    assert!(got >= final_entry && got - final_entry < dt);
    assert_eq!(p.settling_time_2pct[1], None, "a sustained oscillation");
    assert_eq!(p.settling_time_2pct[2], None, "a joint that does not move");
    assert_eq!(p.final_error[0], under(1.5));
    assert_eq!(p.final_error[1], -0.3 * (w * 1.5).cos());
}

/// The same through the simulation and `metrics::performance`: the cylindrical robot with joint 1
/// at its set-point (q̂₁ = q̇₁ = 0, so it stays there exactly and joints 2–3 feel no Coriolis
/// force), joint 2 (vertical, gravity compensated exactly: `g(q̄) = g(q)` without faults) and
/// joint 3 (horizontal) are the linear loops `m q̈ = −KP q̂ − KD q̇` (KI = 0) with `m = m2 + m3 =
/// 3.5 kg` and `m = m3 = 1 kg` (Table 2). With `KP = mω²`, `KD = 2mω` they are critically damped:
/// `q̂(t) = q̂(0)(1 + ωt)e^{−ωt}`; ω = 10 and 15 rad/s. Settling: the first grid time ≥ `x*/ω`
/// (as above); final error: the closed form at tf to 1e-11 (the reference integrator runs at
/// rtol = atol = 1e-12 per step; the crossing is ≥ 1e-6 s from a grid time, far more than the
/// integration error ≲ 1e-11 divided by the slope |q̂'| ≈ 0.03–0.05 m/s at the crossing). A final
/// error read one grid step early would be off by |q̂'(tf)|·Δt ≈ 9e-7 (joint 2), 7e-9 (joint 3).
/// Joint 1 has a zero step: `None`.
#[test]
fn a_simulated_critically_damped_joint_settles_at_the_closed_form_time() {
    let mut c = Config::default();
    let q_ref = [std::f64::consts::FRAC_PI_2, 0.2, 0.1];
    c.controller.q_ref = q_ref.to_vec();
    c.initial.q0 = vec![q_ref[0], 0.0, 0.0];
    let (m2, m3) = (2.5, 1.0);
    let (w2, w3) = (10.0, 15.0);
    let (m_2, m_3) = (m2 + m3, m3);
    c.controller.kp = vec![120.0, m_2 * w2 * w2, m_3 * w3 * w3];
    c.controller.kd = vec![110.0, 2.0 * m_2 * w2, 2.0 * m_3 * w3];
    c.controller.ki = vec![50.0, 0.0, 0.0];
    c.horizon.tf = 1.0;
    c.horizon.steps = 1000;
    c.integrator.method = Method::Reference;
    let case = c.case::<3>();
    let traj = case
        .simulate(&mut FaultProcess::none(), |_| {})
        .expect("simulation succeeds");
    let p = performance(&case, &traj);

    let x_star = bisect(|x| (1.0 + x) * (-x).exp() - SETTLING_FRACTION, 1.0, 20.0);
    let closed = |q0: f64, w: f64, t: f64| q0 * (1.0 + w * t) * (-w * t).exp();
    assert_eq!(p.settling_time_2pct[0], None, "joint 1 does not move");
    for (j, w) in [(1usize, w2), (2, w3)] {
        let q_hat0 = -q_ref[j];
        let t_c = x_star / w;
        let expected = first_grid_time_after(&traj.times, t_c, 1e-6);
        let got = p.settling_time_2pct[j].expect("settles");
        let final_closed = closed(q_hat0, w, 1.0);
        let final_gap = (p.final_error[j] - final_closed).abs();
        println!(
            "joint {}: settling {got} s vs closed form {t_c:.9} s (grid point {expected}); final error {:.9e} vs {final_closed:.9e} (|Δ| = {final_gap:.2e})",
            j + 1,
            p.final_error[j]
        );
        assert_eq!(got, expected, "joint {}", j + 1);
        assert!(final_gap <= 1e-11, "joint {}: {final_gap}", j + 1);
    }
    assert_eq!(p.final_error[0], 0.0, "joint 1 stays at its set-point");
}
