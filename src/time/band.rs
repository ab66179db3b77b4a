//! The band matrices of the time step: the real symmetric band matrix with its banded
//! Cholesky solve (the effective stiffness, factorised once), the fused band products with the
//! mass and damping of a step, and the finite clamped track's bands.

// Band kernels index rows and diagonals explicitly, as LAPACK does.
#![allow(clippy::needless_range_loop)]

use crate::error::{Error, Result};
use crate::periodic::{CellDamping, FiniteChain};
use crate::scalar::c64;
use crate::track::{Damping, Track, TrackParams};

/// A real symmetric band matrix (lower band stored row by row: `a[i][i − j]` for
/// `0 ≤ i − j ≤ kl`), with `y = A x` and, once factorised, a banded Cholesky solve.
#[derive(Debug, Clone)]
pub(super) struct SymBand {
    n: usize,
    kl: usize,
    a: Vec<f64>,
    /// Once factorised, the substitutions' rows divided by their pivots: `fwd[i][0] = 1/L_ii`,
    /// `fwd[i][d] = L_{i,i−d}/L_ii`, and `bwd[i][d] = L_{i+d,i}/L_ii` (contiguous by row;
    /// zero outside the matrix), so that a row costs no division and its last term — on the
    /// row just solved — is one product and one difference from the result.
    fwd: Vec<f64>,
    bwd: Vec<f64>,
}

impl SymBand {
    pub(super) fn zeros(n: usize, kl: usize) -> Self {
        Self {
            n,
            kl,
            a: vec![0.0; n * (kl + 1)],
            fwd: Vec::new(),
            bwd: Vec::new(),
        }
    }
    /// Adds `v` at `(i, j)` (and so at `(j, i)`): only `j ≤ i` is stored.
    pub(super) fn add(&mut self, i: usize, j: usize, v: f64) {
        if j <= i {
            debug_assert!(i - j <= self.kl);
            self.a[i * (self.kl + 1) + (i - j)] += v;
        }
    }
    pub(super) fn at(&self, i: usize, j: usize) -> f64 {
        let (i, j) = if j <= i { (i, j) } else { (j, i) };
        if i - j > self.kl {
            0.0
        } else {
            self.a[i * (self.kl + 1) + (i - j)]
        }
    }
    /// `y += A x`.
    pub(super) fn apply(&self, x: &[f64], y: &mut [f64]) {
        let w = self.kl + 1;
        for i in 0..self.n {
            let row = &self.a[i * w..(i + 1) * w];
            y[i] += row[0] * x[i];
            for d in 1..w.min(i + 1) {
                let v = row[d];
                y[i] += v * x[i - d];
                y[i - d] += v * x[i];
            }
        }
    }
    /// Banded Cholesky `A = L Lᵀ` in place (L's band replaces A's).
    pub(super) fn cholesky(mut self) -> Result<Self> {
        let w = self.kl + 1;
        for i in 0..self.n {
            for j in i.saturating_sub(self.kl)..=i {
                let mut s = self.at(i, j);
                for k in i.saturating_sub(self.kl).max(j.saturating_sub(self.kl))..j {
                    s -= self.a[i * w + (i - k)] * self.a[j * w + (j - k)];
                }
                if i == j {
                    if !(s > 0.0 && s.is_finite()) {
                        return Err(Error::Singular {
                            what: "effective stiffness of the time step (not positive definite)",
                            omega: 0.0,
                        });
                    }
                    self.a[i * w] = s.sqrt();
                } else {
                    self.a[i * w + (i - j)] = s / self.a[j * w];
                }
            }
        }
        let n = self.n;
        let (mut fwd, mut bwd) = (vec![0.0; n * w], vec![0.0; n * w]);
        for i in 0..n {
            let inv = 1.0 / self.a[i * w];
            fwd[i * w] = inv;
            bwd[i * w] = inv;
            for d in 1..w {
                if d <= i {
                    fwd[i * w + d] = self.a[i * w + d] * inv;
                }
                if i + d < n {
                    bwd[i * w + d] = self.a[(i + d) * w + d] * inv;
                }
            }
        }
        self.fwd = fwd;
        self.bwd = bwd;
        Ok(self)
    }
    /// Solves `L Lᵀ x = b` in place (after [`cholesky`](Self::cholesky)), by the rows divided
    /// by their pivots. Each row's terms are summed farthest first, so that the one on the row
    /// just solved comes last: the substitutions' chain from row to row is one product and one
    /// difference, not the whole band's sum and a division (it bounded the time step). The
    /// usual band widths run with the width a constant.
    pub(super) fn solve(&self, b: &mut [f64]) {
        match self.kl + 1 {
            6 => self.solve_w::<6>(b),
            8 => self.solve_w::<8>(b),
            10 => self.solve_w::<10>(b),
            12 => self.solve_w::<12>(b),
            _ => {
                self.forward_rows(0, self.n, b);
                self.backward_rows(0, self.n, b);
            }
        }
    }

    /// [`solve`](Self::solve) for the band width `W = kl + 1`.
    pub(super) fn solve_w<const W: usize>(&self, b: &mut [f64]) {
        let n = self.n;
        if n < 2 * W {
            self.forward_rows(0, n, b);
            return self.backward_rows(0, n, b);
        }
        self.forward_rows(0, W - 1, b);
        let mut win = [0.0; W];
        for k in 0..W - 1 {
            win[k] = b[W - 2 - k];
        }
        substitute_w(&self.fwd, b, (W - 1)..n, win);
        self.backward_rows(n + 1 - W, n, b);
        for k in 0..W - 1 {
            win[k] = b[n + 1 - W + k];
        }
        substitute_w(&self.bwd, b, (0..n + 1 - W).rev(), win);
    }

    /// Forward substitution `L y = b` on the rows `r0..r1` (rows before `r0` solved).
    pub(super) fn forward_rows(&self, r0: usize, r1: usize, b: &mut [f64]) {
        let w = self.kl + 1;
        for i in r0..r1 {
            let mut v = b[i] * self.fwd[i * w];
            for d in (1..w.min(i + 1)).rev() {
                v -= self.fwd[i * w + d] * b[i - d];
            }
            b[i] = v;
        }
    }

    /// Back substitution `Lᵀ x = y` on the rows `r1 − 1` down to `r0` (rows from `r1` on
    /// solved).
    pub(super) fn backward_rows(&self, r0: usize, r1: usize, b: &mut [f64]) {
        let (w, n) = (self.kl + 1, self.n);
        for i in (r0..r1).rev() {
            let mut v = b[i] * self.bwd[i * w];
            for d in (1..w.min(n - i)).rev() {
                v -= self.bwd[i * w + d] * b[i + d];
            }
            b[i] = v;
        }
    }
}

/// One substitution of [`SymBand::solve`] with the band width `W` a constant, over `rows` in
/// the order given: row `i`'s value is `b[i] coef[i][0] − Σ_d coef[i][d] (the value d rows
/// back along the sweep)`, with `win` holding the `W − 1` values solved before the first row,
/// newest first. They stay in registers: reloading the one just stored (the compiler pairs it
/// with its neighbour in one 16-byte load) defeats store-to-load forwarding and stalled every
/// row.
#[inline(always)]
fn substitute_w<const W: usize>(
    coef: &[f64],
    b: &mut [f64],
    rows: impl Iterator<Item = usize>,
    mut win: [f64; W],
) {
    for i in rows {
        let c = &coef[i * W..(i + 1) * W];
        let mut v = b[i] * c[0];
        for d in (1..W).rev() {
            v -= c[d] * win[d - 1];
        }
        b[i] = v;
        for k in (1..W - 1).rev() {
            win[k] = win[k - 1];
        }
        win[0] = v;
    }
}

/// Two symmetric band matrices `A`, `B` of one structure (half-bandwidth `W − 1`) as full
/// rows, for `y = A x + B z` on every time step (the mass and damping products of the
/// right-hand side): row `i` holds `A`'s entries on the columns `i − W + 1 ..= i + W − 1`
/// (zero outside the matrix) and one zero, then `B`'s likewise, so that each row is two
/// contiguous dot products of length `2W` with contiguous windows of `x` and `z`.
#[derive(Debug, Clone)]
pub(super) struct BandPair {
    n: usize,
    w: usize,
    rows: Vec<f64>,
}

impl BandPair {
    pub(super) fn new(a: &SymBand, b: &SymBand) -> Self {
        let (n, w) = (a.n, a.kl + 1);
        debug_assert!(b.n == n && b.kl == a.kl);
        let r = 2 * w;
        let mut rows = vec![0.0; n * 2 * r];
        for i in 0..n {
            for k in 0..(2 * w - 1) {
                if let Some(j) = (i + k).checked_sub(w - 1).filter(|&j| j < n) {
                    rows[i * 2 * r + k] = a.at(i, j);
                    rows[i * 2 * r + r + k] = b.at(i, j);
                }
            }
        }
        Self { n, w, rows }
    }

    /// `y = A x + B z`. The usual band widths run with the width a constant and each row's
    /// sum in four interleaved partial sums (a vector register's worth; their order is fixed,
    /// so the result does not depend on the machine). (An AVX2 copy, as in `crate::isa`, was
    /// measured no faster: the step is bound by the band solve's chain from row to row.)
    pub(super) fn set(&self, x: &[f64], z: &[f64], y: &mut [f64]) {
        match self.w {
            6 => self.set_w::<6>(x, z, y),
            8 => self.set_w::<8>(x, z, y),
            10 => self.set_w::<10>(x, z, y),
            12 => self.set_w::<12>(x, z, y),
            _ => self.set_rows(0, self.n, x, z, y),
        }
    }

    pub(super) fn set_w<const W: usize>(&self, x: &[f64], z: &[f64], y: &mut [f64]) {
        let n = self.n;
        // the rows whose window i − W + 1 ..= i + W lies inside the matrix
        if n < 2 * W + 1 {
            return self.set_rows(0, n, x, z, y);
        }
        self.set_rows(0, W - 1, x, z, y);
        for i in (W - 1)..(n - W) {
            let r = &self.rows[i * 4 * W..(i + 1) * 4 * W];
            let (ra, rb) = r.split_at(2 * W);
            let (xs, zs) = (&x[i + 1 - W..i + 1 + W], &z[i + 1 - W..i + 1 + W]);
            let mut acc = [0.0; 4];
            for k in 0..2 * W {
                acc[k % 4] += ra[k] * xs[k] + rb[k] * zs[k];
            }
            y[i] = (acc[0] + acc[1]) + (acc[2] + acc[3]);
        }
        self.set_rows(n - W, n, x, z, y);
    }

    /// [`set`](Self::set) on the rows `r0..r1`, any band width, the terms in column order.
    pub(super) fn set_rows(&self, r0: usize, r1: usize, x: &[f64], z: &[f64], y: &mut [f64]) {
        let (n, w) = (self.n, self.w);
        let r = 2 * w;
        for i in r0..r1 {
            let mut yi = 0.0;
            for k in 0..(2 * w - 1) {
                if let Some(j) = (i + k).checked_sub(w - 1).filter(|&j| j < n) {
                    yi += self.rows[i * 2 * r + k] * x[j] + self.rows[i * 2 * r + r + k] * z[j];
                }
            }
            y[i] = yi;
        }
    }
}

/// The finite clamped track's matrices as band matrices (viscous damping: `K cos ν`,
/// `C = K sin ν / ω_ref`), and its effective stiffness `K + 2/h C + 4/h² M` without contacts.
pub(super) struct TrackBands {
    pub(super) track: Track<c64>,
    pub(super) chain: FiniteChain<c64>,
    pub(super) kb: SymBand,
    pub(super) cb: SymBand,
    pub(super) mb: SymBand,
    pub(super) eff: SymBand,
}

impl TrackBands {
    /// The track of `track` covering the points `x` (m) with `margin` (m) beyond them.
    pub(super) fn new(track: &TrackParams, x: &[f64], margin: f64, h: f64) -> Result<Self> {
        if track.damping != Damping::Viscous {
            return Err(Error::InvalidInput {
                name: "damping",
                reason:
                    "hysteretic damping is not causal: time stepping needs damping = \"viscous\""
                        .into(),
            });
        }
        if track.rail_element == crate::track::RailElement::Exact {
            return Err(Error::InvalidInput {
                name: "rail_element",
                reason: "the exact span is frequency-dependent: time stepping needs rail_element = \"finite\"".into(),
            });
        }
        let t = Track::<c64>::new(track)?;
        let fem = crate::track::fem::FemTrack::new(&t, x, margin)?;
        let chain = FiniteChain::new(t.cell().clone(), fem.first_cell(), fem.spans())?;
        let cell = t.cell();
        let (nu, wref) = match cell.damping() {
            CellDamping::Viscous { reference_omega } => (cell.loss_angle(), reference_omega),
            CellDamping::Hysteretic => unreachable!("checked above"),
        };
        let nd = cell.dofs();
        let k = |r: usize, c: usize| cell.stiffness()[[r, c]].re;
        let m = |r: usize, c: usize| cell.mass()[[r, c]].re;
        let nt = chain.unknowns();
        let assemble = |local: &dyn Fn(usize, usize) -> f64| {
            let mut b = SymBand::zeros(nt, nd - 1);
            chain.assemble(|gr, gq, r, q| b.add(gr, gq, local(r, q)));
            b
        };
        let kb = assemble(&|r, c| k(r, c) * nu.cos());
        let cb = assemble(&|r, c| k(r, c) * nu.sin() / wref);
        let mb = assemble(&m);
        let eff = assemble(&|r, c| {
            k(r, c) * nu.cos() + 2.0 / h * k(r, c) * nu.sin() / wref + 4.0 / (h * h) * m(r, c)
        });
        Ok(Self {
            track: t,
            chain,
            kb,
            cb,
            mb,
            eff,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::{BandPair, SymBand};

    /// A symmetric band matrix of half-bandwidth `w − 1`, diagonally dominant (so positive
    /// definite), with entries from a fixed linear congruential sequence.
    fn band(n: usize, w: usize, seed: &mut u64) -> (SymBand, Vec<Vec<f64>>) {
        let mut next = || {
            *seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (*seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        };
        let mut b = SymBand::zeros(n, w - 1);
        let mut dense = vec![vec![0.0; n]; n];
        for i in 0..n {
            for j in i.saturating_sub(w - 1)..i {
                let v = next();
                b.add(i, j, v);
                dense[i][j] = v;
                dense[j][i] = v;
            }
        }
        for i in 0..n {
            let v = 2.0 * w as f64 + next();
            b.add(i, i, v);
            dense[i][i] = v;
        }
        (b, dense)
    }

    /// `BandPair::set` and `SymBand::solve` (the constant-width paths for 6, 8, 10, 12 and the
    /// general loops for other widths and for matrices shorter than two bands) against dense
    /// arithmetic: products to 1e-13 of their terms' size (a few ε times the 2w terms), solves
    /// to a residual of 1e-13 (entries below 2w + 1 ≤ 27 on solutions below 1: backward
    /// stable Cholesky leaves ~w ε of that).
    #[test]
    fn band_products_and_solves_against_dense() {
        let mut seed = 0x5EED_u64;
        for w in [2, 3, 6, 7, 8, 10, 12, 13] {
            for n in [1, 5, w, 2 * w - 1, 2 * w, 3 * w + 1, 61] {
                let (a, da) = band(n, w, &mut seed);
                let (b, db) = band(n, w, &mut seed);
                let x: Vec<f64> = (0..n).map(|i| (i as f64 * 0.7).sin()).collect();
                let z: Vec<f64> = (0..n).map(|i| (i as f64 * 1.3).cos()).collect();
                let mut y = vec![f64::NAN; n];
                let pair = BandPair::new(&a, &b);
                pair.set(&x, &z, &mut y);
                for i in 0..n {
                    let (mut want, mut size) = (0.0, 0.0);
                    for j in 0..n {
                        want += da[i][j] * x[j] + db[i][j] * z[j];
                        size += (da[i][j] * x[j]).abs() + (db[i][j] * z[j]).abs();
                    }
                    assert!(
                        (y[i] - want).abs() <= 1e-13 * size,
                        "BandPair::set w {w} n {n} row {i}: {} vs {want}",
                        y[i]
                    );
                }
                let l = a.clone().cholesky().unwrap();
                let mut u = x.clone();
                l.solve(&mut u);
                for i in 0..n {
                    let r: f64 = (0..n).map(|j| da[i][j] * u[j]).sum::<f64>() - x[i];
                    assert!(
                        r.abs() <= 1e-13,
                        "solve w {w} n {n} row {i}: residual {r:e}"
                    );
                }
            }
        }
    }
}
