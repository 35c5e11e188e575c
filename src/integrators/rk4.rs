//! Classical 4th-order Runge–Kutta with the input held over the step.

use super::StepSystem;
use crate::scalar::Real;
use nalgebra::SMatrix;

/// One RK4 step of length `tau` from `x` with the input held; `f0 = f(x, input)` may be passed in
/// when the caller already has it.
#[inline(always)]
pub fn step<S, const R: usize, const C: usize>(
    sys: &S,
    x: &SMatrix<f64, R, C>,
    input: &S::Input,
    tau: f64,
    f0: Option<SMatrix<f64, R, C>>,
) -> SMatrix<f64, R, C>
where
    S: StepSystem<R, C>,
{
    step_with(|x| sys.derivative(x, input), x, tau, f0)
}

/// One RK4 step of `x' = f(x)` over any scalar (f64 or dual numbers): the same arithmetic as
/// [`step`], so the synthesis differentiates exactly the start-up the simulation takes.
#[inline(always)]
pub fn step_with<D: Real, const R: usize, const C: usize>(
    f: impl Fn(&SMatrix<D, R, C>) -> SMatrix<D, R, C>,
    x: &SMatrix<D, R, C>,
    tau: f64,
    f0: Option<SMatrix<D, R, C>>,
) -> SMatrix<D, R, C> {
    let half = D::from(0.5 * tau);
    let k1 = f0.unwrap_or_else(|| f(x));
    let k2 = f(&(x + k1 * half));
    let k3 = f(&(x + k2 * half));
    let k4 = f(&(x + k3 * D::from(tau)));
    x + (k1 + (k2 + k3) * D::from(2.0) + k4) * D::from(tau / 6.0)
}
