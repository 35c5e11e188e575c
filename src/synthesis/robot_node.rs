//! The sampled-data step's right-hand side differentiated by the robot's own derivatives of its
//! forward dynamics ([`crate::robot::derivatives`]) instead of dual numbers through the whole
//! right-hand side.
//!
//! The right-hand side one RK4 evaluation of the sampled step sees,
//! `F(s, e, u) = [q'; q''(q̂ + q_d, q', e + q_d, u); e]` over the inputs
//! `w = (s = [q̂; q'; υ], e = q̄ − q_d, u = v + Fa·φa)` ([`super::stage_maps::Map::Sampled`]), is
//! linear except through `q''`. So its Jacobian is the forward dynamics' four Jacobians placed in
//! the `q''` rows (plus the identities of `q'` and `e`), and the Hessian of `λᵀF` is the curvature
//! of `λ_{q''}ᵀ q''` with each input of `w` mapped to the argument it feeds. Robots without their
//! own derivatives keep the dual-number path.
//!
//! The one-sample-delay step's right-hand side ([`super::stage_maps::Map::Commanded`],
//! `w = (s, rate, u, φ_active)`) is the plain forward dynamics under the held command,
//! `q''(q, q', u + Fa·φa)`: the compensated dynamics at a constant compensation point `c`
//! (here `q_d`) with `u + Fa·φa − g(c)`, so the same derivatives serve it with the rate feeding no
//! argument of `q''`, `u` feeding `U`, and an actuator fault `U` with the weights of `Fa`.

use super::stage::{Layout, Point};
use super::stage_maps::faults_from;
use crate::closed_loop::{ClosedLoop, LoopState};
use crate::faults::ChannelGroup;
use crate::robot::{DynamicsArg, DynamicsCurvature, DynamicsJacobians, Manipulator};
use nalgebra::{DMatrix, SMatrix, SVector};

/// One argument a sampled-step input feeds: `(argument, joint, weight)`.
type Feed = (DynamicsArg, usize, f64);

/// How each input of the sampled step's right-hand side feeds the forward dynamics.
#[derive(Debug, Clone, PartialEq)]
pub struct RobotNode {
    /// Per input of `w`, the arguments of `q''` it enters and with which weight.
    feeds: Vec<Vec<Feed>>,
    /// The one-sample-delay step's map (held rate and command) instead of the sampled step's
    /// (held error and effort).
    commanded: bool,
}

impl RobotNode {
    /// The map for `layout` — of the sampled step, or with `commanded` of the one-sample-delay
    /// step — or `None` when the loop's robot has no derivatives of its own.
    pub fn new<R: Manipulator<N>, const N: usize>(
        closed_loop: &ClosedLoop<R, N>,
        layout: &Layout,
        commanded: bool,
    ) -> Option<Self> {
        closed_loop.robot.dynamics_derivatives()?;
        let fa = closed_loop.channels.matrix(ChannelGroup::Actuator);
        let faults = if commanded {
            layout.faults.as_slice()
        } else {
            &[]
        };
        let mut feeds: Vec<Vec<Feed>> = Vec::with_capacity(5 * N + faults.len());
        for arg in [DynamicsArg::Q, DynamicsArg::Qdot] {
            feeds.extend((0..N).map(|j| vec![(arg, j, 1.0)]));
        }
        feeds.extend((0..N).map(|_| Vec::new())); // υ: not read by F
        if commanded {
            feeds.extend((0..N).map(|_| Vec::new())); // the rate: υ' only
        } else {
            feeds.extend((0..N).map(|j| vec![(DynamicsArg::Qc, j, 1.0)]));
        }
        feeds.extend((0..N).map(|j| vec![(DynamicsArg::U, j, 1.0)]));
        for &flat in faults {
            // Column-major N×3 faults: the third column is φa, entering as u += Fa·φa.
            let feed = if flat / N == 2 {
                let c = flat % N;
                (0..N)
                    .filter(|&l| fa[(l, c)] != 0.0)
                    .map(|l| (DynamicsArg::U, l, fa[(l, c)]))
                    .collect()
            } else {
                Vec::new()
            };
            feeds.push(feed);
        }
        Some(RobotNode { feeds, commanded })
    }

    /// `F(w)` and `∂F/∂w` (3N × |w|), and the forward dynamics' Jacobians for
    /// [`second`](Self::second). `base` provides the faults the layout does not vary (the
    /// one-sample-delay step's; the sampled step's `w` holds the applied command instead).
    /// `compensation` holds `(q_c, ∂g/∂q_c)` from an earlier evaluation of the same step (its
    /// four evaluations share the held `q_c`), computed here where it does not match.
    pub fn first_order<R: Manipulator<N>, const N: usize>(
        &self,
        closed_loop: &ClosedLoop<R, N>,
        layout: &Layout,
        base: &Point<N>,
        w: &[f64],
        compensation: &mut Option<(SVector<f64, N>, SMatrix<f64, N, N>)>,
    ) -> (Vec<f64>, DMatrix<f64>, DynamicsJacobians<N>) {
        let dynamics = closed_loop
            .robot
            .dynamics_derivatives()
            .expect("a RobotNode exists only for robots with their own derivatives");
        let n = 3 * N;
        // The same arithmetic as ClosedLoop::rhs_sampled, so the values are the simulation's (the
        // commanded step's to rounding: g(c) is added and taken off again).
        let x = LoopState::<f64, N>::from_column_slice(&w[..n]);
        let q: SVector<f64, N> = x.column(0) + closed_loop.q_ref;
        let qdot: SVector<f64, N> = x.column(1).into_owned();
        let e = SVector::<f64, N>::from_column_slice(&w[n..n + N]);
        let held = SVector::<f64, N>::from_column_slice(&w[n + N..n + 2 * N]);
        let (q_c, u) = if self.commanded {
            let c = closed_loop.q_ref;
            let phi = faults_from(layout, base, &w[n + 2 * N..]);
            let applied = held + closed_loop.channels.actuator_fault(&phi);
            (c, applied - closed_loop.robot.gravity(&c))
        } else {
            (e + closed_loop.q_ref, held)
        };
        // The one-sample-delay step compensates at the fixed q_d: no q_c derivatives.
        let g_qc = if self.commanded {
            None
        } else {
            if compensation.as_ref().is_none_or(|(at, _)| *at != q_c) {
                *compensation = Some((q_c, dynamics.gravity_jacobian(&q_c)));
            }
            compensation.as_ref().map(|(_, g)| g)
        };
        let jac = dynamics.dynamics_jacobians_with(&q, &qdot, &q_c, &u, g_qc);
        let values = LoopState::<f64, N>::from_columns(&[qdot, jac.acceleration, e]);

        let mut a = DMatrix::zeros(n, w.len());
        for i in 0..N {
            a[(i, N + i)] = 1.0; // (q̂)' = q'
            a[(2 * N + i, n + i)] = 1.0; // υ' = e
        }
        for (col, feed) in self.feeds.iter().enumerate() {
            for &(arg, j, weight) in feed {
                let block = match arg {
                    DynamicsArg::Q => &jac.d_q,
                    DynamicsArg::Qdot => &jac.d_qdot,
                    DynamicsArg::Qc => &jac.d_qc,
                    DynamicsArg::U => &jac.d_u,
                };
                for i in 0..N {
                    a[(N + i, col)] += weight * block[(i, j)];
                }
            }
        }
        (values.as_slice().to_vec(), a, jac)
    }

    /// `∂²(λᵀF)/∂w_a∂w_b` from the curvature of `λ_{q''}ᵀ q''` (the only non-linear rows).
    pub fn second<const N: usize>(
        &self,
        curvature: &DynamicsCurvature<N>,
        a: usize,
        b: usize,
    ) -> f64 {
        let mut sum = 0.0;
        for &(ea, ia, wa) in &self.feeds[a] {
            for &(eb, ib, wb) in &self.feeds[b] {
                sum += wa * wb * curvature.entry(ea, ia, eb, ib);
            }
        }
        sum
    }
}
