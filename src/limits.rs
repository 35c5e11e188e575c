//! Joint limits (URDF `<limit>`) and the check of a trajectory against them.
//!
//! The loop is never clipped: a trajectory that leaves a position range, exceeds a velocity
//! limit, or commands more force than an actuator's effort limit is reported, joint by joint,
//! with the worst value and when the limit was first crossed. `simulate` and `synthesize` write
//! the list into their JSON and print a warning for each entry.

use crate::robot::Manipulator;
use crate::simulation::{Case, Trajectory};
use serde::Serialize;

/// The limits of one joint (`None`: not limited).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct JointLimits {
    /// Joint name.
    pub joint: String,
    /// Lower position limit [rad or m].
    pub lower: Option<f64>,
    /// Upper position limit [rad or m].
    pub upper: Option<f64>,
    /// Largest |velocity| [rad/s or m/s].
    pub velocity: Option<f64>,
    /// Largest |commanded force| [N·m or N].
    pub effort: Option<f64>,
}

/// One limit a trajectory violates.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct LimitViolation {
    /// Joint name.
    pub joint: String,
    /// `position`, `velocity` or `effort`.
    pub quantity: &'static str,
    /// The limit crossed (the bound's value; for velocity and effort the magnitude).
    pub limit: f64,
    /// The worst value along the trajectory (signed for position, magnitude otherwise).
    pub worst: f64,
    /// First time the limit is exceeded \[s\].
    pub first_time: f64,
}

impl std::fmt::Display for LimitViolation {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "joint `{}`: {} limit {} exceeded from t = {:.3} s (worst {:.6})",
            self.joint, self.quantity, self.limit, self.first_time, self.worst
        )
    }
}

/// Every limit in `limits` (in joint order) that `trajectory` of `case` violates. The effort is
/// the controller's command `u` (what the actuator is asked for), the position and velocity the
/// true joint state.
pub fn violations<R: Manipulator<N>, const N: usize>(
    case: &Case<R, N>,
    trajectory: &Trajectory<N>,
    limits: &[JointLimits],
) -> Vec<LimitViolation> {
    let mut out = Vec::new();
    if limits.iter().all(|l| {
        l.lower.is_none() && l.upper.is_none() && l.velocity.is_none() && l.effort.is_none()
    }) {
        return out;
    }
    let commands: Vec<_> = (0..trajectory.len())
        .map(|i| case.signals_at(trajectory, i).command)
        .collect();
    for (j, l) in limits.iter().enumerate().take(N) {
        let position = |i: usize| trajectory.states[i][(j, 0)] + case.closed_loop.q_ref[j];
        let velocity = |i: usize| trajectory.states[i][(j, 1)];
        let effort = |i: usize| commands[i][j];
        let mut check = |quantity: &'static str,
                         limit: f64,
                         value: &dyn Fn(usize) -> f64,
                         exceeds: &dyn Fn(f64) -> bool,
                         worse: &dyn Fn(f64, f64) -> bool| {
            let mut first = None;
            let mut worst = None::<f64>;
            for i in 0..trajectory.len() {
                let v = value(i);
                if exceeds(v) {
                    first.get_or_insert(trajectory.times[i]);
                    worst = Some(match worst {
                        Some(w) if !worse(v, w) => w,
                        _ => v,
                    });
                }
            }
            if let (Some(first_time), Some(worst)) = (first, worst) {
                out.push(LimitViolation {
                    joint: l.joint.clone(),
                    quantity,
                    limit,
                    worst,
                    first_time,
                });
            }
        };
        if let Some(lo) = l.lower {
            check("position", lo, &position, &|v| v < lo, &|v, w| v < w);
        }
        if let Some(hi) = l.upper {
            check("position", hi, &position, &|v| v > hi, &|v, w| v > w);
        }
        if let Some(vmax) = l.velocity {
            check(
                "velocity",
                vmax,
                &|i| velocity(i).abs(),
                &|v| v > vmax,
                &|v, w| v > w,
            );
        }
        if let Some(emax) = l.effort {
            check(
                "effort",
                emax,
                &|i| effort(i).abs(),
                &|v| v > emax,
                &|v, w| v > w,
            );
        }
    }
    out
}
