//! The scalar type every model equation is written over.
//!
//! All dynamics, the controller and the objective are generic over [`Real`], so the same code is
//! evaluated with `f64` (simulation, FMUs) and with num-dual's dual and hyper-dual numbers (exact
//! first and second derivatives for the synthesis and the FMUs' directional derivatives).

use num_dual::DualNum;

/// A real number or a (hyper-)dual number over `f64`.
///
/// Blanket-implemented for every num-dual type whose primitive is `f64`, and for `f64` itself.
pub trait Real: DualNum<Primitive = f64> + Copy {}

impl<T: DualNum<Primitive = f64> + Copy> Real for T {}

/// Lift a plain `f64` constant into the scalar type `D`.
#[inline(always)]
pub fn lift<D: Real>(value: f64) -> D {
    D::from(value)
}
