//! The one scalar bound of the crate.
//!
//! Every numerical routine is generic over a LAPACK-backed *complex* scalar, [`c32`] or
//! [`c64`]. Physical parameters enter as [`Field::Real`](ndarray_linalg::Scalar::Real)
//! (`f32` or `f64`) and are mixed into complex arithmetic with `from_real` / `mul_real`.

use ndarray_linalg::{Lapack, Scalar};

pub use ndarray_linalg::{c32, c64};

/// A LAPACK-backed complex scalar: [`c32`] or [`c64`].
///
/// This is a trait alias with a blanket implementation, in the manner of argmin's
/// `ArgminFloat` or RustFFT's `FftNum`; it is implemented for exactly the complex types that
/// ndarray-linalg can hand to LAPACK.
pub trait Field:
    Scalar<Complex = Self, Real: Send + Sync> + Lapack + Send + Sync + 'static
{
}

impl<T> Field for T where T: Scalar<Complex = T, Real: Send + Sync> + Lapack + Send + Sync + 'static {}

/// Converts an `f64` to the real type of `A` (exact for `f64`, rounded for `f32`).
#[inline]
pub fn re<A: Field>(x: f64) -> A::Real {
    A::real(x)
}

/// Converts an `f64` to the complex type `A` (imaginary part zero).
#[inline]
pub fn cx<A: Field>(x: f64) -> A {
    A::from_real(A::real(x))
}

/// Converts a real value of `A` to `f64`.
#[inline]
pub fn to_f64<A: Field>(x: A::Real) -> f64 {
    num_traits::ToPrimitive::to_f64(&x).unwrap_or(f64::NAN)
}

/// Machine epsilon of the real type of `A`, as `f64`.
#[inline]
pub fn eps<A: Field>() -> f64 {
    to_f64::<A>(<A::Real as num_traits::Float>::epsilon())
}

/// True when both parts of `z` are finite.
#[inline]
pub fn finite<A: Field>(z: A) -> bool {
    to_f64::<A>(z.re()).is_finite() && to_f64::<A>(z.im()).is_finite()
}
