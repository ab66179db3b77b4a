//! Banded LU factorisation with partial pivoting (the algorithm of LAPACK's `gbtrf`/`gbtrs`),
//! generic over [`Field`]. Used by the finite chain and the FEM track, whose matrices have a
//! half-bandwidth of a few dofs but thousands of rows.

use crate::error::{Error, Result};
use crate::scalar::{to_f64, Field};

/// A square band matrix with `kl` sub- and `ku` super-diagonals, with room for the fill-in of
/// pivoting.
#[derive(Debug, Clone)]
pub struct BandMatrix<A: Field> {
    n: usize,
    kl: usize,
    ku: usize,
    width: usize,
    data: Vec<A>,
}

impl<A: Field> BandMatrix<A> {
    /// An `n × n` zero band matrix.
    pub fn zeros(n: usize, kl: usize, ku: usize) -> Self {
        let width = 2 * kl + ku + 1;
        Self {
            n,
            kl,
            ku,
            width,
            data: vec![A::zero(); n * width],
        }
    }

    #[inline]
    fn idx(&self, i: usize, j: usize) -> usize {
        debug_assert!(j + self.kl >= i && j <= i + self.kl + self.ku);
        i * self.width + (j + self.kl - i)
    }

    /// Adds `v` to entry `(i, j)`.
    ///
    /// # Panics
    /// If `(i, j)` lies outside the band.
    pub fn add(&mut self, i: usize, j: usize, v: A) {
        assert!(
            j + self.kl >= i && j <= i + self.ku && i < self.n && j < self.n,
            "entry ({i}, {j}) is outside the band"
        );
        let k = self.idx(i, j);
        self.data[k] += v;
    }

    /// Entry `(i, j)` (zero outside the band).
    pub fn get(&self, i: usize, j: usize) -> A {
        if j + self.kl < i || j > i + self.kl + self.ku {
            A::zero()
        } else {
            self.data[self.idx(i, j)]
        }
    }

    /// Factorises in place; `omega` only names the frequency in the error.
    ///
    /// # Errors
    /// [`Error::Singular`] on a zero pivot.
    #[allow(clippy::needless_range_loop)] // index arithmetic mirrors LAPACK's gbtrf
    pub fn factorize(mut self, omega: f64) -> Result<BandLu<A>> {
        let n = self.n;
        let mut piv = vec![0usize; n];
        for k in 0..n {
            let last = (k + self.kl).min(n - 1);
            let mut p = k;
            let mut best = -1.0;
            for i in k..=last {
                let v = to_f64::<A>(self.get(i, k).abs());
                if v > best {
                    best = v;
                    p = i;
                }
            }
            if best.is_nan() || best <= 0.0 {
                return Err(Error::Singular {
                    what: "banded dynamic stiffness",
                    omega,
                });
            }
            piv[k] = p;
            let jmax = (k + self.kl + self.ku).min(n - 1);
            if p != k {
                for j in k..=jmax {
                    let (a, b) = (self.idx(k, j), self.idx(p, j));
                    self.data.swap(a, b);
                }
            }
            let d = self.data[self.idx(k, k)];
            for i in (k + 1)..=last {
                let ik = self.idx(i, k);
                let l = self.data[ik] / d;
                self.data[ik] = l;
                if l == A::zero() {
                    continue;
                }
                for j in (k + 1)..=jmax {
                    let kj = self.data[self.idx(k, j)];
                    let ij = self.idx(i, j);
                    self.data[ij] -= l * kj;
                }
            }
        }
        Ok(BandLu { m: self, piv })
    }
}

/// The LU factors of a [`BandMatrix`].
#[derive(Debug, Clone)]
pub struct BandLu<A: Field> {
    m: BandMatrix<A>,
    piv: Vec<usize>,
}

impl<A: Field> BandLu<A> {
    /// Solves `A x = b` in place.
    ///
    /// # Panics
    /// If `b.len()` is not the order of the matrix.
    #[allow(clippy::needless_range_loop)] // index arithmetic mirrors LAPACK's gbtrs
    pub fn solve_inplace(&self, b: &mut [A]) {
        let m = &self.m;
        let n = m.n;
        assert_eq!(b.len(), n, "right-hand side has the wrong length");
        for k in 0..n {
            let p = self.piv[k];
            if p != k {
                b.swap(k, p);
            }
            let last = (k + m.kl).min(n - 1);
            for i in (k + 1)..=last {
                let l = m.data[m.idx(i, k)];
                let bk = b[k];
                b[i] -= l * bk;
            }
        }
        for k in (0..n).rev() {
            let jmax = (k + m.kl + m.ku).min(n - 1);
            let mut s = b[k];
            for j in (k + 1)..=jmax {
                s -= m.data[m.idx(k, j)] * b[j];
            }
            b[k] = s / m.data[m.idx(k, k)];
        }
    }
}
