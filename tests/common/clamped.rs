//! An independent finite clamped track, assembled here span by span from numbers written by the
//! caller (its own Euler–Bernoulli beam elements, pads, sleepers, ballast and subgrade; no
//! railvib cell, pattern or chain), solved by its own band elimination: the oracle of the
//! periodic and pattern tracks' receptances (`tests/pattern_track.rs`, the property tests).
#![allow(dead_code)]
// index loops mirror the matrices' formulas
#![allow(clippy::needless_range_loop)]

use super::independent::hermite;
use railvib::c64;

/// One span: its length and the parameters of the sleeper at its right end.
#[derive(Clone, Copy, Debug)]
pub struct Span {
    /// Length, m.
    pub length: f64,
    /// Railpad stiffness, N/m.
    pub pad: f64,
    /// Ballast stiffness, N/m.
    pub ballast: f64,
    /// Subgrade stiffness, N/m.
    pub subgrade: f64,
    /// Sleeper mass, kg.
    pub sleeper: f64,
    /// Ballast mass, kg.
    pub ballast_mass: f64,
}

/// The rail (both rails): mass per length (kg/m) and bending stiffness (N m²).
#[derive(Clone, Copy, Debug)]
pub struct Rail {
    /// kg/m.
    pub mass: f64,
    /// N m².
    pub ei: f64,
}

/// How every stiffness `k` is damped, written from the definitions: hysteretic `k e^{iν}`, or
/// viscous `k cos ν + iω k sin ν / ω_ref`.
#[derive(Clone, Copy, Debug)]
pub enum Damp {
    /// Loss angle ν, rad.
    Hysteretic(f64),
    /// Loss angle ν (rad) and the reference angular frequency ω_ref (rad/s).
    Viscous(f64, f64),
}

impl Damp {
    /// The factor on every stiffness at `omega` (rad/s).
    pub fn factor(self, omega: f64) -> c64 {
        match self {
            Damp::Hysteretic(nu) => c64::from_polar(1.0, nu),
            Damp::Viscous(nu, w_ref) => c64::new(nu.cos(), omega * nu.sin() / w_ref),
        }
    }
}

/// A banded complex matrix (half-bandwidth `b`), eliminated without pivoting: the damped
/// dynamic stiffness of the track is complex symmetric with a non-vanishing imaginary part,
/// and the residual of every solve is checked.
pub struct Band {
    n: usize,
    b: usize,
    a: Vec<c64>, // row i, column j at i * (2b + 1) + (j + b - i)
}

impl Band {
    fn new(n: usize, b: usize) -> Self {
        Self {
            n,
            b,
            a: vec![c64::new(0.0, 0.0); n * (2 * b + 1)],
        }
    }
    fn at(&mut self, i: usize, j: usize) -> &mut c64 {
        assert!(i.abs_diff(j) <= self.b, "outside the band");
        &mut self.a[i * (2 * self.b + 1) + (j + self.b - i)]
    }
    fn get(&self, i: usize, j: usize) -> c64 {
        if i.abs_diff(j) > self.b {
            return c64::new(0.0, 0.0);
        }
        self.a[i * (2 * self.b + 1) + (j + self.b - i)]
    }
    fn mul(&self, x: &[c64]) -> Vec<c64> {
        (0..self.n)
            .map(|i| {
                let lo = i.saturating_sub(self.b);
                let hi = (i + self.b).min(self.n - 1);
                (lo..=hi).map(|j| self.get(i, j) * x[j]).sum()
            })
            .collect()
    }
    /// `x` with `A x = f` (Gaussian elimination in the band, then back substitution).
    fn solve(&self, f: &[c64]) -> Vec<c64> {
        let mut a = Band {
            n: self.n,
            b: self.b,
            a: self.a.clone(),
        };
        let mut x = f.to_vec();
        let (n, b) = (self.n, self.b);
        for k in 0..n {
            let p = a.get(k, k);
            for i in k + 1..(k + b + 1).min(n) {
                let l = a.get(i, k) / p;
                if l == c64::new(0.0, 0.0) {
                    continue;
                }
                for j in k..(k + b + 1).min(n) {
                    let v = a.get(k, j);
                    *a.at(i, j) -= l * v;
                }
                x[i] = x[i] - l * x[k];
            }
        }
        for k in (0..n).rev() {
            let mut s = x[k];
            for j in k + 1..(k + b + 1).min(n) {
                s -= a.get(k, j) * x[j];
            }
            x[k] = s / a.get(k, k);
        }
        x
    }
}

/// The finite track: `patterns` copies of the spans of `pattern` end to end, the rail clamped
/// (w = θ = 0) at both ends; rail node dofs (w, θ), then, at a node over a sleeper, the
/// sleeper's and the ballast mass's displacements. Pattern coordinate 0 of pattern `p` is the
/// sleeper at the right end of the last span of pattern `p − 1` (the left clamped end, for
/// `p = 0`).
pub struct Finite {
    d: Band,
    /// Per element: its length and the global indices of (w_i, θ_i, w_{i+1}, θ_{i+1})
    /// (`None`: clamped).
    elements: Vec<(f64, [Option<usize>; 4])>,
    /// Start of each element along the track, m.
    starts: Vec<f64>,
}

impl Finite {
    /// The finite track of `patterns` patterns of `pattern` on `rail`, `elements` beam
    /// elements per span, damped by `damp`, at angular frequency `omega` (rad/s).
    pub fn new(
        rail: Rail,
        pattern: &[Span],
        elements: usize,
        patterns: usize,
        damp: Damp,
        omega: f64,
    ) -> Self {
        let sp = pattern;
        let eta = damp.factor(omega);
        let w2 = omega * omega;
        // number the dofs
        let mut next = 0usize;
        let mut take = || {
            next += 1;
            Some(next - 1)
        };
        let per_span = elements;
        let total_elements = patterns * sp.len() * per_span;
        let mut rail_nodes: Vec<[Option<usize>; 2]> = vec![[None, None]]; // node 0 clamped
        let mut supports = Vec::new(); // (rail w, sleeper, ballast, span)
        let mut els = Vec::new();
        let mut starts = Vec::new();
        let mut x = 0.0;
        for e in 0..total_elements {
            let span = sp[(e / per_span) % sp.len()];
            let le = span.length / per_span as f64;
            let last = e + 1 == total_elements;
            let right = if last { [None, None] } else { [take(), take()] };
            let left = *rail_nodes.last().unwrap();
            els.push((le, [left[0], left[1], right[0], right[1]]));
            starts.push(x);
            x += le;
            rail_nodes.push(right);
            if (e + 1) % per_span == 0 && !last {
                let (s, b) = (take().unwrap(), take().unwrap());
                supports.push((right[0].unwrap(), s, b, span));
            }
        }
        let n = next;
        let mut d = Band::new(n, 6);
        let mut add = |i: Option<usize>, j: Option<usize>, v: c64| {
            if let (Some(i), Some(j)) = (i, j) {
                *d.at(i, j) += v;
            }
        };
        for &(l, dofs) in &els {
            let k = rail.ei / (l * l * l);
            let ke = [
                [12.0, 6.0 * l, -12.0, 6.0 * l],
                [6.0 * l, 4.0 * l * l, -6.0 * l, 2.0 * l * l],
                [-12.0, -6.0 * l, 12.0, -6.0 * l],
                [6.0 * l, 2.0 * l * l, -6.0 * l, 4.0 * l * l],
            ];
            let m = rail.mass * l / 420.0;
            let me = [
                [156.0, 22.0 * l, 54.0, -13.0 * l],
                [22.0 * l, 4.0 * l * l, 13.0 * l, -3.0 * l * l],
                [54.0, 13.0 * l, 156.0, -22.0 * l],
                [-13.0 * l, -3.0 * l * l, -22.0 * l, 4.0 * l * l],
            ];
            for r in 0..4 {
                for c in 0..4 {
                    add(dofs[r], dofs[c], eta * (k * ke[r][c]) - w2 * m * me[r][c]);
                }
            }
        }
        for &(w, s, b, span) in &supports {
            let (w, s, b) = (Some(w), Some(s), Some(b));
            add(w, w, eta * span.pad);
            add(w, s, -eta * span.pad);
            add(s, w, -eta * span.pad);
            add(s, s, eta * (span.pad + span.ballast) - w2 * span.sleeper);
            add(s, b, -eta * span.ballast);
            add(b, s, -eta * span.ballast);
            add(
                b,
                b,
                eta * (span.ballast + span.subgrade) - w2 * span.ballast_mass,
            );
        }
        Self {
            d,
            elements: els,
            starts,
        }
    }

    /// The rail's load (and observation) vector at `x` m from the left clamped end: the
    /// element containing it and its Hermite shape functions.
    fn shape(&self, x: f64) -> (usize, [f64; 4]) {
        let e = self.starts.partition_point(|&s| s <= x + 1e-12) - 1;
        let (le, _) = self.elements[e];
        (e, hermite(x - self.starts[e], le))
    }

    /// The receptance at `obs` due to a unit force at `load` (m from the left clamped end; the
    /// residual of the solve checked).
    pub fn transfer(&self, load: f64, obs: f64) -> c64 {
        let (e, h) = self.shape(load);
        let dofs = self.elements[e].1;
        let mut f = vec![c64::new(0.0, 0.0); self.d.n];
        for q in 0..4 {
            if let Some(i) = dofs[q] {
                f[i] += h[q];
            }
        }
        let u = self.d.solve(&f);
        let r = self.d.mul(&u);
        let res: f64 = r
            .iter()
            .zip(&f)
            .map(|(a, b)| (a - b).norm())
            .fold(0.0, f64::max);
        let unorm = u.iter().map(|z| z.norm()).fold(0.0, f64::max);
        let dnorm = self.d.a.iter().map(|z| z.norm()).fold(0.0, f64::max);
        assert!(res <= 1e-10 * dnorm * unorm, "residual {res}");
        let (eo, ho) = self.shape(obs);
        let dofs_o = self.elements[eo].1;
        (0..4).filter_map(|q| dofs_o[q].map(|i| u[i] * ho[q])).sum()
    }

    /// The point receptance at `x` m from the left clamped end (the residual of the solve
    /// checked).
    pub fn receptance(&self, x: f64) -> c64 {
        self.transfer(x, x)
    }
}
