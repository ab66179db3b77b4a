//! Fixed-size stack kernels (2×2 and 4×4 products, inverses, and an in-place LU) for the
//! two-dof-interface cells and the 10-dof vehicle: no heap allocation per frequency.

// Dense fixed-size kernels: explicit index arithmetic (as in LAPACK) reads better here than
// iterator chains over several arrays at once.
#![allow(clippy::needless_range_loop)]

use crate::scalar::{to_f64, Field};

/// A 2×2 matrix on the stack.
pub(crate) type M2<A> = [[A; 2]; 2];
/// A 4×4 matrix on the stack.
pub(crate) type M4<A> = [[A; 4]; 4];

/// |re| + |im|: the pivot measure of LAPACK's complex routines (`cabs1`), without `hypot`.
#[inline(always)]
pub(crate) fn cabs1<A: Field>(z: A) -> f64 {
    to_f64::<A>(z.re()).abs() + to_f64::<A>(z.im()).abs()
}

/// `|z|²` as `f64` (no square root).
#[inline(always)]
pub(crate) fn norm2<A: Field>(z: A) -> f64 {
    let (x, y) = (to_f64::<A>(z.re()), to_f64::<A>(z.im()));
    x * x + y * y
}

/// The principal square root of `z` by the algebraic formula (one `hypot` and one real square
/// root; `num_complex`'s goes through the polar form, with `atan2` and `sin_cos`):
/// `t = √((|x| + |z|)/2)`, then `(t, y/2t)` for `x ≥ 0` and `(|y|/2t, ±t)` otherwise.
#[inline(always)]
pub(crate) fn csqrt<A: Field>(z: A) -> A {
    let (x, y) = (to_f64::<A>(z.re()), to_f64::<A>(z.im()));
    if x == 0.0 && y == 0.0 {
        return A::zero();
    }
    let t = (0.5 * (x.abs() + x.hypot(y))).sqrt();
    let (a, b) = if x >= 0.0 {
        (t, 0.5 * y / t)
    } else {
        (0.5 * y.abs() / t, t.copysign(y))
    };
    A::complex(crate::scalar::re::<A>(a), crate::scalar::re::<A>(b))
}

#[inline(always)]
pub(crate) fn mul2<A: Field>(a: &M2<A>, b: &M2<A>) -> M2<A> {
    [
        [
            a[0][0] * b[0][0] + a[0][1] * b[1][0],
            a[0][0] * b[0][1] + a[0][1] * b[1][1],
        ],
        [
            a[1][0] * b[0][0] + a[1][1] * b[1][0],
            a[1][0] * b[0][1] + a[1][1] * b[1][1],
        ],
    ]
}

#[inline(always)]
pub(crate) fn mv2<A: Field>(a: &M2<A>, v: [A; 2]) -> [A; 2] {
    [
        a[0][0] * v[0] + a[0][1] * v[1],
        a[1][0] * v[0] + a[1][1] * v[1],
    ]
}

#[inline(always)]
pub(crate) fn inv2<A: Field>(a: &M2<A>) -> Option<M2<A>> {
    let det = a[0][0] * a[1][1] - a[0][1] * a[1][0];
    let scale = cabs1(a[0][0]) * cabs1(a[1][1]) + cabs1(a[0][1]) * cabs1(a[1][0]);
    let d = cabs1(det);
    if d.is_nan() || d <= 16.0 * crate::scalar::eps::<A>() * scale || !d.is_finite() {
        return None;
    }
    let inv = A::one() / det;
    Some([
        [a[1][1] * inv, -a[0][1] * inv],
        [-a[1][0] * inv, a[0][0] * inv],
    ])
}

#[inline(always)]
pub(crate) fn add2<A: Field>(a: &M2<A>, b: &M2<A>) -> M2<A> {
    [
        [a[0][0] + b[0][0], a[0][1] + b[0][1]],
        [a[1][0] + b[1][0], a[1][1] + b[1][1]],
    ]
}

#[inline(always)]
pub(crate) fn neg2<A: Field>(a: &M2<A>) -> M2<A> {
    [[-a[0][0], -a[0][1]], [-a[1][0], -a[1][1]]]
}

#[inline(always)]
pub(crate) fn t2<A: Field>(a: &M2<A>) -> M2<A> {
    [[a[0][0], a[1][0]], [a[0][1], a[1][1]]]
}

#[inline(always)]
pub(crate) fn mul4<A: Field>(a: &M4<A>, b: &M4<A>) -> M4<A> {
    let mut c = [[A::zero(); 4]; 4];
    for i in 0..4 {
        for k in 0..4 {
            let aik = a[i][k];
            for j in 0..4 {
                c[i][j] += aik * b[k][j];
            }
        }
    }
    c
}

/// In-place LU with partial pivoting of the leading `R × R` block, then solves for the `C − R`
/// right-hand sides stored as its columns `R..C`. Returns false on a (numerically) zero pivot.
/// The sizes are constants, so the loops are the compiler's to unroll.
#[inline(always)]
pub(crate) fn lu_solve<A: Field, const R: usize, const C: usize>(a: &mut [[A; C]; R]) -> bool {
    let (n, m) = (R, C - R);
    // reciprocal pivots, reused by the back substitution (a multiplication instead of a
    // complex division per entry)
    let mut inv_piv = [A::zero(); R];
    for k in 0..n {
        let mut p = k;
        let mut best = cabs1(a[k][k]);
        for i in (k + 1)..n {
            let v = cabs1(a[i][k]);
            if v > best {
                best = v;
                p = i;
            }
        }
        if best.is_nan() || best <= 0.0 || !best.is_finite() {
            return false;
        }
        if p != k {
            a.swap(p, k);
        }
        let inv = A::one() / a[k][k];
        inv_piv[k] = inv;
        for i in (k + 1)..n {
            let l = a[i][k] * inv;
            if l == A::zero() {
                continue;
            }
            for j in (k + 1)..(n + m) {
                let t = a[k][j];
                a[i][j] -= l * t;
            }
        }
    }
    for j in n..(n + m) {
        for k in (0..n).rev() {
            let mut s = a[k][j];
            for c in (k + 1)..n {
                s -= a[k][c] * a[c][j];
            }
            a[k][j] = s * inv_piv[k];
        }
    }
    true
}
