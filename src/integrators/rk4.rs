//! Classical 4th-order Runge–Kutta with the input held over the step.

use super::StepSystem;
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
    let k1 = f0.unwrap_or_else(|| sys.derivative(x, input));
    let k2 = sys.derivative(&(x + k1 * (0.5 * tau)), input);
    let k3 = sys.derivative(&(x + k2 * (0.5 * tau)), input);
    let k4 = sys.derivative(&(x + k3 * tau), input);
    x + (k1 + (k2 + k3) * 2.0 + k4) * (tau / 6.0)
}
