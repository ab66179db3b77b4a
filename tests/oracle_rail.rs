//! An independent oracle of the exact Timoshenko span (`rail_element = "exact"`): its dynamic
//! stiffness against a sequence of finite-element spans of this file's own two-node linear
//! Timoshenko elements (reduced one-point shear integration, consistent mass; nothing of
//! `railvib::track::rail` is called on the oracle's side), Richardson-extrapolated, at
//! frequencies on both sides of the shear cut-on `ω_c = √(κGA/ρI)` (5.1 kHz for the default
//! pair of UIC60 rails), where the span's second wave branch turns from evanescent to
//! propagating.

// matrices indexed by row and column, as numerical codes do
#![allow(clippy::needless_range_loop)]

use railvib::c64;
use railvib::track::rail::{exact_span_stiffness, RailSection};
use railvib::track::{RailModel, TrackParams};
use std::f64::consts::PI;

/// The oracle's rail: the default track's pair of rails, its numbers read once from the
/// parameters and from then on used only by this file's own element.
struct Beam {
    ei: f64,
    kga: f64,
    rho_a: f64,
    rho_i: f64,
}

fn params() -> TrackParams {
    TrackParams {
        rail_model: RailModel::Timoshenko,
        ..TrackParams::default()
    }
}

fn beam() -> Beam {
    let p = params();
    Beam {
        ei: p.rail_bending_stiffness,
        kga: p.rail_shear_stiffness,
        rho_a: p.rail_mass_per_length,
        rho_i: p.rail_rotary_inertia,
    }
}

/// Stiffness (times `eta`) minus `ω²` mass of this file's linear Timoshenko element of length
/// `h`, dofs `(w1, θ1, w2, θ2)`: `w` and `θ` linear; bending energy `½EI ∫ θ'²`; shear energy
/// `½κGA ∫ (w' − θ)²` at the element's midpoint (one-point rule, free of shear locking);
/// consistent masses `ρA ∫ w²`, `ρI ∫ θ²` of the linear interpolation. Errs as `h²`.
fn linear_element(b: &Beam, h: f64, omega: f64, eta: c64) -> [[c64; 4]; 4] {
    let mut k = [[0.0; 4]; 4];
    // bending: θ' = (θ2 − θ1)/h
    let kb = b.ei / h;
    k[1][1] += kb;
    k[3][3] += kb;
    k[1][3] -= kb;
    k[3][1] -= kb;
    // shear at the midpoint: γ = (w2 − w1)/h − (θ1 + θ2)/2 = g·q
    let g = [-1.0 / h, -0.5, 1.0 / h, -0.5];
    for r in 0..4 {
        for c in 0..4 {
            k[r][c] += b.kga * h * g[r] * g[c];
        }
    }
    let mut m = [[0.0; 4]; 4];
    for (dof, rho) in [(0usize, b.rho_a), (1, b.rho_i)] {
        let (a, o) = (dof, dof + 2);
        m[a][a] += rho * h / 3.0;
        m[o][o] += rho * h / 3.0;
        m[a][o] += rho * h / 6.0;
        m[o][a] += rho * h / 6.0;
    }
    std::array::from_fn(|r| std::array::from_fn(|c| eta * k[r][c] - omega * omega * m[r][c]))
}

/// Solves `a x = b` (columns of `b`) by Gaussian elimination with partial pivoting.
fn solve(mut a: Vec<Vec<c64>>, mut b: Vec<Vec<c64>>) -> Vec<Vec<c64>> {
    let n = a.len();
    for k in 0..n {
        let p = (k..n)
            .max_by(|&i, &j| a[i][k].norm().total_cmp(&a[j][k].norm()))
            .unwrap();
        a.swap(k, p);
        b.swap(k, p);
        for r in k + 1..n {
            let f = a[r][k] / a[k][k];
            if f == c64::new(0.0, 0.0) {
                continue;
            }
            for c in k..n {
                let v = a[k][c];
                a[r][c] -= f * v;
            }
            for c in 0..b[r].len() {
                let v = b[k][c];
                b[r][c] -= f * v;
            }
        }
    }
    for k in (0..n).rev() {
        for c in 0..b[k].len() {
            let s: c64 = (k + 1..n).map(|j| a[k][j] * b[j][c]).sum();
            b[k][c] = (b[k][c] - s) / a[k][k];
        }
    }
    b
}

/// The span of length `l` as `n` linear elements, condensed to its end dofs
/// `(w_0, θ_0, w_l, θ_l)`: `D = D_ee − D_ei D_ii⁻¹ D_ie`.
fn fe_span(b: &Beam, l: f64, n: usize, omega: f64, eta: c64) -> [[c64; 4]; 4] {
    let nd = 2 * (n + 1);
    let z = c64::new(0.0, 0.0);
    let mut d = vec![vec![z; nd]; nd];
    let ke = linear_element(b, l / n as f64, omega, eta);
    for e in 0..n {
        for r in 0..4 {
            for c in 0..4 {
                d[2 * e + r][2 * e + c] += ke[r][c];
            }
        }
    }
    let ends = [0, 1, nd - 2, nd - 1];
    let inner: Vec<usize> = (2..nd - 2).collect();
    let dii: Vec<Vec<c64>> = inner
        .iter()
        .map(|&r| inner.iter().map(|&c| d[r][c]).collect())
        .collect();
    let die: Vec<Vec<c64>> = inner
        .iter()
        .map(|&r| ends.iter().map(|&c| d[r][c]).collect())
        .collect();
    let x = solve(dii, die);
    std::array::from_fn(|i| {
        std::array::from_fn(|j| {
            let s: c64 = inner
                .iter()
                .enumerate()
                .map(|(k, &r)| d[ends[i]][r] * x[k][j])
                .sum();
            d[ends[i]][ends[j]] - s
        })
    })
}

/// The largest scaled difference between two span stiffnesses: each entry relative to the
/// largest entry of `reference` of its kind (force–displacement, mixed, moment–rotation: the
/// row and column parities), so that every block is measured in its own units.
fn dist(reference: &[[c64; 4]; 4], x: &[[c64; 4]; 4], y: &[[c64; 4]; 4]) -> f64 {
    let kind = |i: usize, j: usize| (i % 2) + (j % 2);
    let mut big = [0.0f64; 3];
    for i in 0..4 {
        for j in 0..4 {
            big[kind(i, j)] = big[kind(i, j)].max(reference[i][j].norm());
        }
    }
    let mut e = 0.0f64;
    for i in 0..4 {
        for j in 0..4 {
            e = e.max((x[i][j] - y[i][j]).norm() / big[kind(i, j)]);
        }
    }
    e
}

/// Richardson's table of the sequence `d[k]` of meshes halving `h` each time, whose error is a
/// series in `h²`: column `m` removes the `h^{2m}` term (`(4^m d_fine − d_coarse)/(4^m − 1)`).
/// Returns the table's columns (the last column holds one entry).
fn richardson(d: &[[[c64; 4]; 4]]) -> Vec<Vec<[[c64; 4]; 4]>> {
    let mut cols = vec![d.to_vec()];
    for m in 1..d.len() {
        let f = 4f64.powi(m as i32);
        let prev = &cols[m - 1];
        let next: Vec<[[c64; 4]; 4]> = prev
            .windows(2)
            .map(|w| {
                std::array::from_fn(|i| {
                    std::array::from_fn(|j| (w[1][i][j] * f - w[0][i][j]) / (f - 1.0))
                })
            })
            .collect();
        cols.push(next);
    }
    cols
}

/// The exact span's dynamic stiffness is the limit of this file's own finite-element spans:
/// 8, 16, 32 and 64 linear Timoshenko elements per span, condensed to the span's ends and
/// Richardson-extrapolated (errors in powers of `h²`), at 1.5, 3 and 4.5 kHz below the shear
/// cut-on (5.12 kHz) and 5.8, 6.5 and 8 kHz above it, undamped and with a loss factor
/// `η = e^{0.05i}` on both stiffnesses. Each entry is compared relative to the largest exact
/// entry of its kind (`dist`).
///
/// Observed (f64 throughout; the oracle's elimination on ≤ 130 unknowns loses a few of 16
/// digits, far below what is asserted):
/// - the raw meshes converge as `h²`: the differences of successive meshes fall by 3.39–4.69
///   between 16/32 and 32/64 (asserted 3–5.5: a first-order or fourth-order element would give
///   2 or 16, and the extrapolation below would then be invalid). The 8-element mesh is not yet
///   asymptotic above the cut-on (ratio 8–13 there), so the extrapolation uses 16, 32, 64.
/// - the two-step extrapolation agrees with the exact span to 3e-7 at 1.5 kHz, 1e-5 at
///   4.5 kHz, 1.5e-4 at 5.8 kHz and 7.9e-4 at 8 kHz (its error grows with the wavenumber times
///   the element length). Asserted 5e-3: 6× the worst observed. The moment of the cut-on
///   branch's waves scaled by 1.1 in the exact span moves it by 6.5e-2–8.5e-2 at every one of
///   these frequencies (issue 26's mutant), 13× the tolerance or more.
///
/// 7 and 9 kHz are left out: the undamped span clamped at both ends resonates near them,
/// where `D` is ill-conditioned and the meshes' resonances, shifted by their `h²` error, spoil
/// the extrapolation.
#[test]
fn the_exact_timoshenko_span_is_the_limit_of_independent_elements() {
    let p = params();
    let b = beam();
    let s: RailSection = p.rail_section();
    let l = p.sleeper_spacing;
    let fc = (b.kga / b.rho_i).sqrt() / (2.0 * PI);
    let freqs = [1500.0, 3000.0, 4500.0, 5800.0, 6500.0, 8000.0];
    // both sides of the cut-on are covered
    assert!(freqs.iter().filter(|&&f| f < fc).count() >= 3, "{fc}");
    assert!(freqs.iter().filter(|&&f| f > fc).count() >= 3, "{fc}");
    for eta in [c64::new(1.0, 0.0), c64::from_polar(1.0, 0.05)] {
        for f in freqs {
            let w = 2.0 * PI * f;
            let exact = exact_span_stiffness(&s, l, w, eta).unwrap();
            let d: Vec<[[c64; 4]; 4]> = [8, 16, 32, 64]
                .iter()
                .map(|&n| fe_span(&b, l, n, w, eta))
                .collect();
            // the h² rate of the raw sequence
            let rate = dist(&exact, &d[1], &d[2]) / dist(&exact, &d[2], &d[3]);
            assert!(
                (3.0..=5.5).contains(&rate),
                "{f} Hz η {eta}: successive differences fall by {rate}, not 4 (8 elements: {})",
                dist(&exact, &d[0], &d[1]) / dist(&exact, &d[1], &d[2])
            );
            let table = richardson(&d[1..]);
            let best = &table[2][0];
            let err = dist(&exact, best, &exact);
            assert!(
                err <= 5e-3,
                "{f} Hz η {eta}: the exact span is {err:e} (scaled) from the extrapolated \
                 elements ({:e} from 64 elements)",
                dist(&exact, &d[3], &exact)
            );
        }
    }
}
