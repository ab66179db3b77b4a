//! Banded LU factorisation with partial pivoting by LAPACK (`zgbtrf`/`cgbtrf`, solves by
//! `zgbtrs`/`cgbtrs`), generic over [`Field`]. Used by the finite chain and the FEM track,
//! whose matrices have a half-bandwidth of a few dofs but thousands of rows.
//!
//! The matrix is held in LAPACK's band storage (column-major, `2 kl + ku + 1` rows per column,
//! `kl` of them for the fill-in of pivoting), so it is handed to LAPACK as it is assembled.

use crate::error::{Error, Result};
use crate::scalar::{c32, c64, to_f64, Field};
use lapack_sys::__BindgenComplex;
use std::any::TypeId;
use std::os::raw::{c_char, c_int};

/// A square band matrix with `kl` sub- and `ku` super-diagonals, with room for the fill-in of
/// pivoting.
#[derive(Debug, Clone)]
pub struct BandMatrix<A: Field> {
    n: usize,
    kl: usize,
    ku: usize,
    ldab: usize,
    data: Vec<A>,
}

impl<A: Field> BandMatrix<A> {
    /// An `n × n` zero band matrix.
    pub fn zeros(n: usize, kl: usize, ku: usize) -> Self {
        let ldab = 2 * kl + ku + 1;
        Self {
            n,
            kl,
            ku,
            ldab,
            data: vec![A::zero(); n * ldab],
        }
    }

    /// The place of `(i, j)` in LAPACK's band storage: row `kl + ku + i − j` of column `j`.
    #[inline]
    fn idx(&self, i: usize, j: usize) -> usize {
        debug_assert!(i <= j + self.kl && j <= i + self.kl + self.ku);
        j * self.ldab + (self.kl + self.ku + i - j)
    }

    /// Adds `v` to entry `(i, j)`.
    ///
    /// # Panics
    /// If `(i, j)` lies outside the band.
    pub fn add(&mut self, i: usize, j: usize, v: A) {
        assert!(
            i <= j + self.kl && j <= i + self.ku && i < self.n && j < self.n,
            "entry ({i}, {j}) is outside the band"
        );
        let k = self.idx(i, j);
        self.data[k] += v;
    }

    /// Entry `(i, j)` (zero outside the band).
    #[cfg(test)]
    fn get(&self, i: usize, j: usize) -> A {
        if i > j + self.kl || j > i + self.ku {
            A::zero()
        } else {
            self.data[self.idx(i, j)]
        }
    }

    /// Factorises in place (LAPACK `?gbtrf`); `omega` only names the frequency in the error.
    ///
    /// # Errors
    /// [`Error::Singular`] on a zero pivot, or on a pivot that is not finite (LAPACK itself
    /// carries a NaN through without a word).
    pub fn factorize(mut self, omega: f64) -> Result<BandLu<A>> {
        let singular = Error::Singular {
            what: "banded dynamic stiffness",
            omega,
        };
        let dims = [self.n, self.kl, self.ku, self.ldab].map(c_int::try_from);
        let [Ok(n), Ok(kl), Ok(ku), Ok(ldab)] = dims else {
            return Err(Error::InvalidInput {
                name: "banded matrix",
                reason: format!(
                    "{} unknowns with half-bandwidth {} exceed LAPACK's 32-bit sizes",
                    self.n, self.kl
                ),
            });
        };
        let mut ipiv: Vec<c_int> = vec![0; self.n];
        let mut info: c_int = 0;
        // SAFETY: `data` holds `ldab · n` entries in LAPACK's band layout, `ipiv` `n`; `A` is
        // `c64` or `c32` (checked), laid out as LAPACK's complex (`re`, `im`).
        unsafe {
            let ab = self.data.as_mut_ptr();
            if is::<A, c64>() {
                lapack_sys::zgbtrf_(
                    &n,
                    &n,
                    &kl,
                    &ku,
                    ab.cast::<__BindgenComplex<f64>>(),
                    &ldab,
                    ipiv.as_mut_ptr(),
                    &mut info,
                );
            } else if is::<A, c32>() {
                lapack_sys::cgbtrf_(
                    &n,
                    &n,
                    &kl,
                    &ku,
                    ab.cast::<__BindgenComplex<f32>>(),
                    &ldab,
                    ipiv.as_mut_ptr(),
                    &mut info,
                );
            } else {
                unreachable!("Field is c32 or c64");
            }
        }
        if info != 0 {
            return Err(singular);
        }
        // U's diagonal: row kl + ku of each column
        let d = self.kl + self.ku;
        if (0..self.n).any(|k| {
            let u = to_f64::<A>(self.data[k * self.ldab + d].abs());
            !(u.is_finite() && u > 0.0)
        }) {
            return Err(singular);
        }
        Ok(BandLu { m: self, ipiv })
    }
}

fn is<A: 'static, B: 'static>() -> bool {
    TypeId::of::<A>() == TypeId::of::<B>()
}

/// The LU factors of a [`BandMatrix`].
#[derive(Debug, Clone)]
pub struct BandLu<A: Field> {
    m: BandMatrix<A>,
    ipiv: Vec<c_int>,
}

impl<A: Field> BandLu<A> {
    /// Solves `A x = b` in place (LAPACK `?gbtrs`).
    ///
    /// # Panics
    /// If `b.len()` is not the order of the matrix.
    pub fn solve_inplace(&self, b: &mut [A]) {
        let m = &self.m;
        assert_eq!(b.len(), m.n, "right-hand side has the wrong length");
        // the sizes fitted c_int at the factorisation
        let [n, kl, ku, ldab] = [m.n, m.kl, m.ku, m.ldab].map(|x| x as c_int);
        let (trans, nrhs) = (b'N' as c_char, 1 as c_int);
        let mut info: c_int = 0;
        // SAFETY: as in `factorize`; `b` holds `n` entries.
        unsafe {
            let (ab, x) = (m.data.as_ptr(), b.as_mut_ptr());
            if is::<A, c64>() {
                lapack_sys::zgbtrs_(
                    &trans,
                    &n,
                    &kl,
                    &ku,
                    &nrhs,
                    ab.cast::<__BindgenComplex<f64>>(),
                    &ldab,
                    self.ipiv.as_ptr(),
                    x.cast::<__BindgenComplex<f64>>(),
                    &n,
                    &mut info,
                );
            } else if is::<A, c32>() {
                lapack_sys::cgbtrs_(
                    &trans,
                    &n,
                    &kl,
                    &ku,
                    &nrhs,
                    ab.cast::<__BindgenComplex<f32>>(),
                    &ldab,
                    self.ipiv.as_ptr(),
                    x.cast::<__BindgenComplex<f32>>(),
                    &n,
                    &mut info,
                );
            } else {
                unreachable!("Field is c32 or c64");
            }
        }
        // info < 0 flags an argument LAPACK refuses; every argument is valid by construction
        debug_assert_eq!(info, 0);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use ndarray::{Array1, Array2};
    use ndarray_linalg::Solve;

    /// A band matrix with entries that need pivoting (small diagonal), and its dense copy.
    fn example<A: Field>(n: usize, kl: usize, ku: usize) -> (BandMatrix<A>, Array2<A>) {
        let mut b = BandMatrix::<A>::zeros(n, kl, ku);
        let mut d = Array2::<A>::zeros((n, n));
        for i in 0..n {
            for j in i.saturating_sub(kl)..(i + ku + 1).min(n) {
                let x = ((i * 7 + j * 13) % 17) as f64 - 8.0;
                let y = ((i * 5 + j * 3) % 11) as f64 - 5.0;
                let v = if i == j {
                    A::complex(crate::scalar::re::<A>(0.01 * x), crate::scalar::re::<A>(y))
                } else {
                    A::complex(crate::scalar::re::<A>(x), crate::scalar::re::<A>(0.5 * y))
                };
                b.add(i, j, v);
                d[[i, j]] = v;
            }
        }
        (b, d)
    }

    fn against_dense<A: Field>(tol: f64) {
        for (n, kl, ku) in [(1, 0, 0), (9, 2, 3), (40, 3, 3), (25, 5, 1)] {
            let (band, dense) = example::<A>(n, kl, ku);
            for i in 0..n {
                for j in 0..n {
                    assert_eq!(band.get(i, j), dense[[i, j]]);
                }
            }
            let rhs = Array1::from_shape_fn(n, |i| {
                A::complex(
                    crate::scalar::re::<A>(1.0 + i as f64),
                    crate::scalar::re::<A>(-0.5 * i as f64),
                )
            });
            let want = dense.solve(&rhs).unwrap();
            let lu = band.factorize(1.0).unwrap();
            let mut got = rhs.to_vec();
            lu.solve_inplace(&mut got);
            let scale = want
                .iter()
                .map(|z| to_f64::<A>(z.abs()))
                .fold(0.0, f64::max);
            for (g, w) in got.iter().zip(want.iter()) {
                let e = to_f64::<A>((*g - *w).abs()) / scale;
                assert!(e < tol, "n {n} kl {kl} ku {ku}: {e:e}");
            }
        }
    }

    /// LAPACK's banded and dense solvers on the same matrices. Tolerances: a few hundred
    /// roundings of either factorisation on these matrices (measured worst c64 1.5e-15, c32
    /// 1.5e-6: single precision's 6e-8 times the growth of a 25-row elimination).
    #[test]
    fn band_solve_equals_dense_solve() {
        against_dense::<c64>(1e-12);
        against_dense::<c32>(1e-5);
    }

    #[test]
    fn singular_and_nan_pivots_are_refused() {
        let mut b = BandMatrix::<c64>::zeros(3, 1, 1);
        b.add(0, 0, c64::new(1.0, 0.0));
        b.add(1, 1, c64::new(1.0, 0.0));
        assert!(
            matches!(b.factorize(2.0), Err(Error::Singular { omega, .. }) if omega.to_bits() == 2.0f64.to_bits())
        );
        let mut b = BandMatrix::<c64>::zeros(2, 1, 1);
        b.add(0, 0, c64::new(f64::NAN, 0.0));
        b.add(1, 1, c64::new(1.0, 0.0));
        assert!(matches!(b.factorize(0.0), Err(Error::Singular { .. })));
    }
}
