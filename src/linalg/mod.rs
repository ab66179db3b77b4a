//! Small dense helpers on top of ndarray-linalg, and the fixed-size stack kernels (internal).

pub(crate) mod small;

use crate::error::{Error, Result};
use crate::scalar::{to_f64, Field};
use ndarray::{Array1, Array2, ArrayView1, ArrayView2};
use ndarray_linalg::Inverse;

/// Inverse of a small square matrix; a singular matrix is an [`Error::Singular`] naming `what`
/// and the angular frequency `omega`.
pub(crate) fn inv<A: Field>(a: &Array2<A>, what: &'static str, omega: f64) -> Result<Array2<A>> {
    if a.nrows() == 0 {
        return Ok(a.clone());
    }
    let r = a.inv().map_err(|_| Error::Singular { what, omega })?;
    if all_finite(&r) {
        Ok(r)
    } else {
        Err(Error::Singular { what, omega })
    }
}

/// Plain (non-conjugating) bilinear product `xᵀ y`.
#[inline]
pub(crate) fn dotu<A: Field>(x: ArrayView1<A>, y: ArrayView1<A>) -> A {
    x.iter()
        .zip(y.iter())
        .fold(A::zero(), |acc, (&a, &b)| acc + a * b)
}

/// Frobenius norm, as f64.
pub(crate) fn fro<A: Field>(a: ArrayView2<A>) -> f64 {
    a.iter()
        .map(|z| {
            let v = to_f64::<A>(z.abs());
            v * v
        })
        .sum::<f64>()
        .sqrt()
}

/// `n×n` identity.
pub(crate) fn eye<A: Field>(n: usize) -> Array2<A> {
    Array2::from_diag(&Array1::from_elem(n, A::one()))
}

/// True when every entry is finite.
pub(crate) fn all_finite<A: Field>(a: &Array2<A>) -> bool {
    a.iter().all(|&z| crate::scalar::finite(z))
}
