//! `railvib track` on a `[track.pattern]` ([`railvib::study::Scenario::track_tables`], what the
//! command writes): the pattern's point receptances against a long finite clamped track
//! assembled here, span by span, from the parameters written in this file (its own beam
//! elements, pads, sleepers, ballast and subgrade; no railvib cell, pattern or chain), and its
//! propagation constants against the uniform track's.
// index loops mirror the matrices' formulas
#![allow(clippy::needless_range_loop)]
use crate::common;
use common::independent::hermite;
use common::{c64_of, crel, Tol};
use railvib::study::Scenario;
use railvib::{c64, Field};
use std::f64::consts::PI;
use std::path::Path;

/// The pattern's receptances against the finite clamped track. c64: the clamped ends are
/// 60 patterns (131 m, 240 spans) from the load, where every wave here has died out (checked
/// by [`finite_clamped_track_is_long_enough`]: the end reflections are below 1e-11 of the
/// answer); what is left is rounding of the two solves (the oracle's band elimination, the
/// pattern's cyclic reduction): measured 5.4e-13, and 1e-9 is the relative accuracy the
/// receptance is claimed to. c32: single precision's ε ≈ 6e-8 grown by the condensation of the
/// 4-span cell and the reduction's products (the stiffnesses of the pattern span five
/// decades): measured 2.4e-5.
const ORACLE: Tol = Tol {
    c64: 1e-9,
    c32: 2e-4,
};
/// The uniform one-span pattern against the uniform track's waves: the same cell's propagation
/// constants and receptances by two routes (eigenvalues of `T_a` from cyclic reduction, and of
/// `S`); and two spans (μ²): rounding of each route, measured 1.3e-14 (c64) and 2.2e-5 (c32).
const SAME_WAVES: Tol = Tol {
    c64: 1e-12,
    c32: 2e-4,
};

// The track of the oracle, written out here (the scenario below says the same).
const RAIL_MASS: f64 = 121.28; // kg/m, both rails
const RAIL_EI: f64 = 13.25e6; // N m^2
const PAD: f64 = 1.56e8; // N/m
const BALLAST: f64 = 4.8e8; // N/m
const SUBGRADE: f64 = 1.3e8; // N/m
const SLEEPER: f64 = 237.0; // kg
const BALLAST_MASS: f64 = 1365.2; // kg
const NU: f64 = 0.2; // rad, hysteretic
const ELEMENTS: usize = 2; // per span

/// One span of the pattern: its length and the parameters of the sleeper at its right end.
#[derive(Clone, Copy)]
struct Span {
    length: f64,
    pad: f64,
    ballast: f64,
    subgrade: f64,
    sleeper: f64,
    ballast_mass: f64,
}

/// The pattern of the test: four spans of different lengths, every sleeper key overridden on
/// some sleeper (span 2: a soft pad and a light sleeper; span 4: voided ballast, softer
/// subgrade, a heavier ballast mass).
fn spans() -> Vec<Span> {
    let base = Span {
        length: 0.0,
        pad: PAD,
        ballast: BALLAST,
        subgrade: SUBGRADE,
        sleeper: SLEEPER,
        ballast_mass: BALLAST_MASS,
    };
    vec![
        Span {
            length: 0.54,
            ..base
        },
        Span {
            length: 0.60,
            pad: 4.0e7,
            sleeper: 150.0,
            ..base
        },
        Span {
            length: 0.48,
            ..base
        },
        Span {
            length: 0.57,
            ballast: 4.8e6,
            subgrade: 6.0e7,
            ballast_mass: 2000.0,
            ..base
        },
    ]
}

const SCENARIO: &str = "
[track]
rail_mass_per_length = 121.28
rail_bending_stiffness = 13.25e6
railpad_stiffness = 1.56e8
ballast_stiffness = 4.8e8
subgrade_stiffness = 1.3e8
sleeper_mass = 237.0
ballast_mass = 1365.2
loss_angle = 0.2
elements_per_span = 2
[track.pattern]
spans = 4
span_lengths = [0.54, 0.60, 0.48, 0.57]
[[track.pattern.sleepers]]
span = 2
railpad_stiffness = 4.0e7
sleeper_mass = 150.0
[[track.pattern.sleepers]]
span = 4
ballast_stiffness = 4.8e6
subgrade_stiffness = 6.0e7
ballast_mass = 2000.0
[analysis]
f_min_hz = 1.0
f_max_hz = 600.0
points = 4
receptance_at = [0.0, 0.13, 0.54, 0.81, 1.14, 1.5, 2.19]
";

/// A banded complex matrix (half-bandwidth `b`), eliminated without pivoting: the damped
/// dynamic stiffness of the track is complex symmetric with a non-vanishing imaginary part
/// (ν = 0.2), and the residual of every solve is checked.
struct Band {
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

/// The finite track: `patterns` patterns of [`spans`] end to end, the rail clamped (w = θ = 0)
/// at both ends; rail node dofs (w, θ), then, at a node over a sleeper, the sleeper's and the
/// ballast mass's displacements. Pattern coordinate 0 of pattern `p` is the sleeper at the
/// right end of span 4 of pattern `p − 1` (the left clamped end, for `p = 0`).
struct Finite {
    d: Band,
    /// Per element: its length and the global indices of (w_i, θ_i, w_{i+1}, θ_{i+1})
    /// (`None`: clamped).
    elements: Vec<(f64, [Option<usize>; 4])>,
    /// Start of each element along the track, m.
    starts: Vec<f64>,
}

impl Finite {
    fn new(patterns: usize, omega: f64) -> Self {
        let sp = spans();
        let eta = c64::from_polar(1.0, NU);
        let w2 = omega * omega;
        // number the dofs
        let mut next = 0usize;
        let mut take = || {
            next += 1;
            Some(next - 1)
        };
        let total_elements = patterns * sp.len() * ELEMENTS;
        let mut rail: Vec<[Option<usize>; 2]> = vec![[None, None]]; // node 0 clamped
        let mut supports = Vec::new(); // (rail w, sleeper, ballast, span)
        let mut elements = Vec::new();
        let mut starts = Vec::new();
        let mut x = 0.0;
        for e in 0..total_elements {
            let span = sp[(e / ELEMENTS) % sp.len()];
            let le = span.length / ELEMENTS as f64;
            let last = e + 1 == total_elements;
            let right = if last { [None, None] } else { [take(), take()] };
            let left = *rail.last().unwrap();
            elements.push((le, [left[0], left[1], right[0], right[1]]));
            starts.push(x);
            x += le;
            rail.push(right);
            if (e + 1) % ELEMENTS == 0 && !last {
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
        for &(l, dofs) in &elements {
            let k = RAIL_EI / (l * l * l);
            let ke = [
                [12.0, 6.0 * l, -12.0, 6.0 * l],
                [6.0 * l, 4.0 * l * l, -6.0 * l, 2.0 * l * l],
                [-12.0, -6.0 * l, 12.0, -6.0 * l],
                [6.0 * l, 2.0 * l * l, -6.0 * l, 4.0 * l * l],
            ];
            let m = RAIL_MASS * l / 420.0;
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
            elements,
            starts,
        }
    }

    /// The point receptance at `x` m from the left clamped end (the residual of the solve
    /// checked).
    fn receptance(&self, x: f64) -> c64 {
        let e = self.starts.partition_point(|&s| s <= x + 1e-12) - 1;
        let (le, dofs) = self.elements[e];
        let h = hermite(x - self.starts[e], le);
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
        (0..4).filter_map(|q| dofs[q].map(|i| u[i] * h[q])).sum()
    }
}

fn scenario(text: &str) -> Scenario {
    Scenario::from_toml_str(text, "pattern-test", Path::new(".")).unwrap()
}

/// Every column of `receptance.csv` of the pattern (span lengths 0.54/0.60/0.48/0.57 m, every
/// sleeper key overridden somewhere) at positions over sleepers, at mid-element and
/// mid-span, against the finite clamped track's receptance at the same pattern coordinate of
/// its middle pattern.
fn pattern_receptance_against_finite_clamped_track<A: Field>() {
    let sc = scenario(SCENARIO);
    let t = sc.track_tables::<A>().unwrap();
    let len: f64 = spans().iter().map(|s| s.length).sum();
    let patterns = 121; // the load in pattern 60: 60 patterns of track on either side
    let mut worst = 0.0f64;
    for row in &t.receptance {
        let f = row[0];
        let finite = Finite::new(patterns, 2.0 * PI * f);
        for (k, &x) in sc.analysis.receptance_at.iter().enumerate() {
            let got = c64::new(row[1 + 2 * k], row[2 + 2 * k]);
            let want = finite.receptance(60.0 * len + x);
            let e = crel(got, want);
            worst = worst.max(e);
            assert!(
                e <= ORACLE.of::<A>(),
                "{f} Hz at x = {x} m: {got} vs the finite track's {want} ({e:.2e})"
            );
        }
    }
    assert_eq!(t.receptance.len(), 4);
    eprintln!("worst relative difference {worst:.2e}");
    // the positions are the pattern's, not one span's: over the voided sleeper (x = 0, the
    // sleeper at the right end of span 4) the rail moves more than over the sleeper of span 1
    // (x = 0.54; measured 10 % more at 1 Hz), which one span's periodicity would make equal
    let r = &t.receptance[0];
    assert!(c64::new(r[1], r[2]).norm() > 1.05 * c64::new(r[5], r[6]).norm());
}
both!(pattern_receptance_against_finite_clamped_track);

/// The oracle's own convergence: 121 and 81 patterns agree to 1e-11 at 600 Hz (the slowest
/// decay here), so 121 patterns leave the end reflections out of [`ORACLE`]'s 1e-9.
#[test]
fn finite_clamped_track_is_long_enough() {
    let len: f64 = spans().iter().map(|s| s.length).sum();
    let (a, b) = (
        Finite::new(121, 2.0 * PI * 600.0),
        Finite::new(81, 2.0 * PI * 600.0),
    );
    for x in [0.0, 0.81, 2.19] {
        let (ga, gb) = (a.receptance(60.0 * len + x), b.receptance(40.0 * len + x));
        assert!(crel(ga, gb) <= 1e-11, "{x}: {ga} vs {gb}");
    }
}

/// A pattern of one plain span is the uniform track: the same propagation constants
/// (`propagation.csv`) and receptances; two plain spans give μ² per pattern.
fn uniform_pattern_gives_the_uniform_tracks_waves<A: Field>() {
    let common = "[analysis]\nf_min_hz = 5.0\nf_max_hz = 900.0\npoints = 5\n";
    let uniform = scenario(&format!("{common}receptance_at = [0.0, 0.2]\n"))
        .track_tables::<A>()
        .unwrap();
    let one = scenario(&format!(
        "[track.pattern]\nspans = 1\n{common}receptance_at = [0.0, 0.2]\n"
    ))
    .track_tables::<A>()
    .unwrap();
    let two = scenario(&format!("[track.pattern]\nspans = 2\n{common}"))
        .track_tables::<A>()
        .unwrap();
    let tol = SAME_WAVES.of::<A>();
    let mut worst = 0.0f64;
    for i in 0..5 {
        let (u, o, t) = (
            &uniform.propagation[i],
            &one.propagation[i],
            &two.propagation[i],
        );
        for m in 0..2 {
            let mu = c64::new(u[1 + 2 * m], u[2 + 2 * m]);
            let got = c64::new(o[1 + 2 * m], o[2 + 2 * m]);
            let sq = c64::new(t[1 + 2 * m], t[2 + 2 * m]);
            worst = worst.max(crel(got, mu)).max(crel(sq, mu * mu));
            assert!(crel(got, mu) <= tol, "{} Hz: {got} vs {mu}", u[0]);
            assert!(crel(sq, mu * mu) <= tol, "{} Hz: {sq} vs {}", u[0], mu * mu);
        }
        for k in 1..5 {
            worst = worst.max(common::rel(uniform.receptance[i][k], one.receptance[i][k]));
            assert!(
                common::rel(uniform.receptance[i][k], one.receptance[i][k]) <= tol,
                "{} Hz col {k}",
                u[0]
            );
        }
    }
    eprintln!("worst relative difference {worst:.2e}");
    // the default columns of a pattern: every span's mid-span and sleeper
    assert_eq!(
        two.receptance_header,
        [
            "f_hz",
            "span1_mid_re",
            "span1_mid_im",
            "sleeper1_re",
            "sleeper1_im",
            "span2_mid_re",
            "span2_mid_im",
            "sleeper2_re",
            "sleeper2_im"
        ]
    );
    let _ = c64_of::<A>;
}
both!(uniform_pattern_gives_the_uniform_tracks_waves);

/// A position outside the pattern, `[0, L]`, is refused by name with the range.
#[test]
fn receptance_at_outside_the_pattern_is_refused_by_name() {
    for x in ["-0.01", "2.2", "100.5"] {
        let text = SCENARIO.replace("2.19]", &format!("{x}]"));
        match Scenario::from_toml_str(&text, "p", Path::new(".")) {
            Err(railvib::Error::Scenario { key, reason, .. }) => {
                assert_eq!(key, "analysis.receptance_at");
                assert!(
                    reason.contains(x) && reason.contains("[0, 2.19"),
                    "{reason}"
                );
            }
            other => panic!("{x}: {other:?}"),
        }
    }
    assert!(Scenario::from_toml_str(SCENARIO, "p", Path::new(".")).is_ok());
}
