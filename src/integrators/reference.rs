//! The adaptive reference integrator: Dormand–Prince 8(5,3) (`ode_solvers::Dop853`), run from one
//! output time to the next so every requested time is hit exactly (no dense-output interpolation).
//!
//! It integrates the *continuous-time* system: faults are evaluated at every stage time, so it is
//! the ground truth the fixed-step schemes converge to (for faults that are held-constant between
//! grid points the two problems coincide).
//!
//! Time is carried as an extra state `t' = 1` and the solver's own time argument is ignored:
//! `ode_solvers` 0.6.2 has `c₁₂ = c₁₃ = 0` instead of 1 in its DOP853 tableau, so it evaluates a
//! non-autonomous right-hand side at wrong stage times (found here: a ramp fault made it take
//! 4 µs steps). The autonomous form makes the result independent of that table entry.

use nalgebra::SMatrix;
use ode_solvers::{DVector, Dop853, OutputType, System};
use serde::{Deserialize, Serialize};

/// A continuous-time system `x' = F(t, x)`.
pub trait ContinuousSystem<const R: usize, const C: usize> {
    /// The right-hand side at time `t`.
    fn derivative(&self, t: f64, x: &SMatrix<f64, R, C>) -> SMatrix<f64, R, C>;
}

/// Error tolerances of the reference integrator.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Tolerances {
    /// Relative tolerance.
    pub rtol: f64,
    /// Absolute tolerance.
    pub atol: f64,
}

impl Default for Tolerances {
    /// `rtol = atol = 1e-12`: far below any fixed-step error studied here.
    fn default() -> Self {
        Tolerances {
            rtol: 1e-12,
            atol: 1e-12,
        }
    }
}

/// The reference integrator failed (step-size underflow, too many steps, non-finite state).
#[derive(Debug, thiserror::Error)]
#[error("reference integrator failed between t = {from} s and t = {to} s: {reason}")]
pub struct ReferenceError {
    /// Start of the failing interval.
    pub from: f64,
    /// End of the failing interval.
    pub to: f64,
    /// What the solver reported.
    pub reason: String,
}

struct Adapter<'s, S, const R: usize, const C: usize> {
    system: &'s S,
}

impl<S: ContinuousSystem<R, C>, const R: usize, const C: usize> System<f64, DVector<f64>>
    for Adapter<'_, S, R, C>
{
    fn system(&self, _solver_time: f64, y: &DVector<f64>, dy: &mut DVector<f64>) {
        let (x, t) = y.as_slice().split_at(R * C);
        let x = SMatrix::<f64, R, C>::from_column_slice(x);
        let (dx, dt) = dy.as_mut_slice().split_at_mut(R * C);
        dx.copy_from_slice(self.system.derivative(t[0], &x).as_slice());
        dt[0] = 1.0;
    }
}

/// Integrate from `(from, x)` to `to` and return the state at `to`.
pub fn integrate_between<S, const R: usize, const C: usize>(
    system: &S,
    from: f64,
    to: f64,
    x: &SMatrix<f64, R, C>,
    tolerances: Tolerances,
) -> Result<SMatrix<f64, R, C>, ReferenceError>
where
    S: ContinuousSystem<R, C>,
{
    let fail = |reason: String| ReferenceError { from, to, reason };
    if to == from {
        return Ok(*x);
    }
    let mut y0 = DVector::from_column_slice(x.as_slice());
    y0 = y0.push(from);
    let mut solver = Dop853::new(
        Adapter { system },
        from,
        to,
        to - from,
        y0,
        tolerances.rtol,
        tolerances.atol,
    );
    solver.set_output(OutputType::Sparse);
    solver.integrate().map_err(|e| fail(e.to_string()))?;
    let (times, states) = solver.results().get();
    let (last_t, last) = times
        .last()
        .zip(states.last())
        .ok_or_else(|| fail("no output".into()))?;
    if (last_t - to).abs() > 1e-12 * to.abs().max(1.0) {
        return Err(fail(format!("stopped at t = {last_t}")));
    }
    let out = SMatrix::<f64, R, C>::from_column_slice(&last.as_slice()[..R * C]);
    if !super::is_finite(&out) {
        return Err(fail("the state is not finite".into()));
    }
    Ok(out)
}

/// Integrate from `times[0]` through every later time and return the state at each of them.
pub fn integrate_on<S, const R: usize, const C: usize>(
    system: &S,
    x0: SMatrix<f64, R, C>,
    times: &[f64],
    tolerances: Tolerances,
) -> Result<Vec<SMatrix<f64, R, C>>, ReferenceError>
where
    S: ContinuousSystem<R, C>,
{
    let mut states = Vec::with_capacity(times.len());
    let mut x = x0;
    states.push(x);
    for w in times.windows(2) {
        x = integrate_between(system, w[0], w[1], &x, tolerances)?;
        states.push(x);
    }
    Ok(states)
}
