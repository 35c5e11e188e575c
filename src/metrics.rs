//! Figures of merit of a trajectory: final error, 2 % settling time, peak torque, stability guard.

use crate::robot::Manipulator;
use crate::simulation::{Case, Trajectory};
use nalgebra::SVector;
use serde::Serialize;

/// Settling band: `|q̂ⱼ(t)| ≤ SETTLING_FRACTION·|q_dⱼ − q0ⱼ|` for good.
pub const SETTLING_FRACTION: f64 = 0.02;

/// Per-joint performance figures of one run.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Performance {
    /// `q̂(tf) = q(tf) − q_d` per joint.
    pub final_error: Vec<f64>,
    /// First grid time after which `|q̂ⱼ|` stays within 2 % of the joint's step `|q_dⱼ − q0ⱼ|`;
    /// `None` if the joint is outside the band at `tf` or does not move (zero step).
    pub settling_time_2pct: Vec<Option<f64>>,
    /// `max |u_appliedⱼ|` over the grid [N.m or N], gravity compensation included.
    pub peak_torque: Vec<f64>,
    /// `max |vⱼ|`: the PID part alone (what the cost weighs).
    pub peak_effort: Vec<f64>,
}

/// The AB4 stability guard of SPEC §3: `τ·KDⱼ/Mⱼⱼ(q) < limit` along the trajectory.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct StabilityGuard {
    /// The limit (0.3: AB4's real stability interval is (−0.3, 0)).
    pub limit: f64,
    /// `max over the grid of τ·KDⱼ/Mⱼⱼ(q)` per joint.
    pub max_ratio: Vec<f64>,
    /// Whether any joint reached the limit.
    pub fired: bool,
    /// First grid time at which it did.
    pub first_violation_time: Option<f64>,
}

/// Performance figures of a trajectory of `case`.
pub fn performance<R: Manipulator<N>, const N: usize>(
    case: &Case<R, N>,
    trajectory: &Trajectory<N>,
) -> Performance {
    let signals: Vec<_> = (0..trajectory.len())
        .map(|i| case.signals_at(trajectory, i))
        .collect();
    let q_hat: Vec<SVector<f64, N>> = trajectory
        .states
        .iter()
        .map(|x| x.column(0).into_owned())
        .collect();
    let applied: Vec<SVector<f64, N>> = signals.iter().map(|s| s.applied).collect();
    let effort: Vec<SVector<f64, N>> = signals.iter().map(|s| s.effort).collect();
    performance_of_series(
        &(case.closed_loop.q_ref - case.q0),
        &trajectory.times,
        &q_hat,
        &applied,
        &effort,
    )
}

/// Performance figures from sampled signals at the grid times: the position error `q̂ᵢ`, the
/// force reaching the joints `u + Fa·φa` and the PID effort `v = u − g(q̄)`; `step` is
/// `q_d − q0` (the settling band's reference). The one implementation behind [`performance`]
/// and the scoring of co-simulation results (`faultpid fmu score`).
pub fn performance_of_series<const N: usize>(
    step: &SVector<f64, N>,
    times: &[f64],
    q_hat: &[SVector<f64, N>],
    applied: &[SVector<f64, N>],
    effort: &[SVector<f64, N>],
) -> Performance {
    let last = times.len() - 1;
    let mut peak_torque = vec![0.0_f64; N];
    let mut peak_effort = vec![0.0_f64; N];
    for (a, v) in applied.iter().zip(effort) {
        for j in 0..N {
            peak_torque[j] = peak_torque[j].max(a[j].abs());
            peak_effort[j] = peak_effort[j].max(v[j].abs());
        }
    }
    let settling_time_2pct = (0..N)
        .map(|j| {
            let band = SETTLING_FRACTION * step[j].abs();
            if band == 0.0 {
                return None;
            }
            let outside = |i: &usize| q_hat[*i][j].abs() > band;
            match (0..times.len()).rev().find(outside) {
                None => Some(times[0]),
                Some(i) if i == last => None,
                Some(i) => Some(times[i + 1]),
            }
        })
        .collect();
    Performance {
        final_error: (0..N).map(|j| q_hat[last][j]).collect(),
        settling_time_2pct,
        peak_torque,
        peak_effort,
    }
}

/// Evaluate the stability guard along a trajectory.
pub fn stability_guard<R: Manipulator<N>, const N: usize>(
    case: &Case<R, N>,
    trajectory: &Trajectory<N>,
    limit: f64,
) -> StabilityGuard {
    let tau = case.grid.tau();
    let mut max_ratio = vec![0.0_f64; N];
    let mut first_violation_time = None;
    for (t, x) in trajectory.times.iter().zip(&trajectory.states) {
        let q = x.column(0) + case.closed_loop.q_ref;
        let m = case.closed_loop.robot.inertia(&q);
        for j in 0..N {
            let ratio = tau * case.gains.kd[j] / m[(j, j)];
            max_ratio[j] = max_ratio[j].max(ratio);
            if ratio >= limit && first_violation_time.is_none() {
                first_violation_time = Some(*t);
            }
        }
    }
    StabilityGuard {
        limit,
        fired: first_violation_time.is_some(),
        max_ratio,
        first_violation_time,
    }
}
