//! The wave solver that never forms S (cyclic reduction, `PeriodicCell::solve_by_reduction`)
//! and super-cells (`track::pattern`): against the S path where S is well conditioned, against
//! long clamped finite chains (banded, no transfer matrix) at the envelope's corner and for a
//! voided sleeper every tenth, and a super-cell of identical spans against the one-span track
//! where S cannot be formed.

use railvib::c64;
use railvib::periodic::{FiniteChain, PeriodicCell};
use railvib::track::pattern::Pattern;
use railvib::track::{Track, TrackParams};
use std::f64::consts::PI;

fn rel(a: c64, b: c64) -> f64 {
    (a - b).norm() / b.norm()
}

/// Receptance between `x1` and `x2` on the infinite chain of `cell` solved by `solve`.
fn infinite(
    cell: &PeriodicCell<c64>,
    pts: (
        &railvib::periodic::ChainPoint<c64>,
        &railvib::periodic::ChainPoint<c64>,
    ),
    chain: &railvib::periodic::InfiniteChain<c64>,
) -> c64 {
    let _ = cell;
    let (a, b) = (chain.prepare(pts.0), chain.prepare(pts.1));
    chain.receptance(&a, &b)
}

/// The same on a clamped finite chain of `2 half + 1` cells centred on cell 0.
fn finite(
    cell: &PeriodicCell<c64>,
    pts: (
        &railvib::periodic::ChainPoint<c64>,
        &railvib::periodic::ChainPoint<c64>,
    ),
    half: i64,
    omega: f64,
) -> c64 {
    let ch = FiniteChain::new(cell.clone(), -half, (2 * half + 1) as usize).unwrap();
    let sol = ch.solve(omega).unwrap();
    let u = sol.response(pts.1).unwrap();
    sol.observe(&u, pts.0).unwrap()
}

/// On the paper's track the reduction and the S path give the same receptances (1e-12
/// relative; point and transfer to 3 spans away, 1 Hz–2 kHz, where κ(S) is small).
#[test]
fn reduction_equals_the_s_path_where_s_is_well_conditioned() {
    let t = Track::<c64>::new(&TrackParams::default()).unwrap();
    let (p, q) = (t.rail_point(0.2), t.rail_point(1.9));
    for f in [1.0, 50.0, 300.0, 1000.0, 2000.0] {
        let w = 2.0 * PI * f;
        let s = t.cell().solve(w).unwrap();
        let r = t.cell().solve_by_reduction(w).unwrap();
        assert!(r.waves().is_none());
        for (a, b) in [(&p, &p), (&p, &q)] {
            let (gs, gr) = (
                infinite(t.cell(), (a, b), &s),
                infinite(t.cell(), (a, b), &r),
            );
            assert!(rel(gr, gs) <= 1e-12, "{f} Hz: {gr} vs {gs}");
        }
    }
}

/// The envelope's corner (rail EI × 0.1, spacing × 1.9, ν = 0.2 and 0.05) up to 5 kHz, where
/// `|μ_min|` reaches 1e-8: the reduction's point and transfer receptances against a clamped
/// finite chain of 241 spans (long enough for the slowest wave to die out) to 1e-9 relative,
/// and the S path's too (it keeps them: the digits S loses stay in its most evanescent waves).
#[test]
fn reduction_equals_a_long_finite_chain_at_the_envelope_corner() {
    let d = TrackParams::default();
    for nu in [0.2, 0.05] {
        let p = TrackParams {
            rail_bending_stiffness: 0.1 * d.rail_bending_stiffness,
            sleeper_spacing: 1.9 * d.sleeper_spacing,
            loss_angle: nu,
            ..d
        };
        let t = Track::<c64>::new(&p).unwrap();
        let (a, b) = (
            t.rail_point(0.3),
            t.rail_point(0.3 + 2.5 * p.sleeper_spacing),
        );
        for f in [20.0, 200.0, 1000.0, 3000.0, 5000.0] {
            let w = 2.0 * PI * f;
            let r = t.cell().solve_by_reduction(w).unwrap();
            let s = t.cell().solve(w).unwrap();
            for (x, y) in [(&a, &a), (&a, &b)] {
                let fe = finite(t.cell(), (x, y), 120, w);
                let gr = infinite(t.cell(), (x, y), &r);
                let gs = infinite(t.cell(), (x, y), &s);
                assert!(
                    rel(gr, fe) <= 1e-9,
                    "ν {nu}, {f} Hz: reduction {gr} vs chain {fe}"
                );
                assert!(rel(gs, fe) <= 1e-9, "ν {nu}, {f} Hz: S {gs} vs chain {fe}");
            }
        }
    }
}

/// A super-cell of ten identical spans is the one-span track: its receptances by reduction
/// equal the one-span track's (1e-9 relative) at 100 Hz–3 kHz, points in different spans and
/// patterns — where the ten-span S cannot be formed (|μ_min| of the pattern ≈ 0.03¹⁰ at a
/// kilohertz), which the S path now says instead of answering.
#[test]
fn a_pattern_of_identical_spans_is_the_one_span_track() {
    let p = TrackParams::default();
    let t = Track::<c64>::new(&p).unwrap();
    let pat = Pattern::uniform(&p, 10).unwrap();
    let cell = pat.cell::<c64>().unwrap();
    for f in [100.0, 1000.0, 3000.0] {
        let w = 2.0 * PI * f;
        let one = t.cell().solve(w).unwrap();
        let ten = cell.solve_by_reduction(w).unwrap();
        for (x1, x2) in [(0.2, 0.2), (0.2, 3.1), (2.7, 6.4), (5.3, 5.35)] {
            let g1 = infinite(t.cell(), (&t.rail_point(x1), &t.rail_point(x2)), &one);
            let g10 = infinite(
                &cell,
                (&pat.rail_point(&cell, x1), &pat.rail_point(&cell, x2)),
                &ten,
            );
            assert!(rel(g10, g1) <= 1e-9, "{f} Hz ({x1}, {x2}): {g10} vs {g1}");
        }
        // through S the ten-span pattern is exact at 100 Hz (|μ|¹⁰ ≈ 3e-4) and refused from a
        // kilohertz, where its K_ab falls below 1e-7 of its stiffness (it gave 28 % and 69 %
        // errors at 1 and 3 kHz before the refusal)
        let x = pat.rail_point(&cell, 0.2);
        let g1 = infinite(t.cell(), (&t.rail_point(0.2), &t.rail_point(0.2)), &one);
        match cell.solve(w) {
            Ok(ch) => {
                assert!(f < 1000.0, "{f} Hz: S accepted");
                assert!(rel(infinite(&cell, (&x, &x), &ch), g1) <= 1e-12);
            }
            Err(e) => {
                assert!(f >= 1000.0, "{f} Hz: {e}");
                assert!(e.to_string().contains("solve_by_reduction"), "{e}");
            }
        }
    }
}

/// A voided sleeper (ballast stiffness × 0.01) in every tenth: the pattern's receptances by
/// reduction against a clamped finite chain of the same pattern, 31 patterns long (167 m), to
/// 1e-9 relative, over the voided sleeper and between it and its neighbours, 100 Hz–3 kHz;
/// and the void matters (the receptance over it differs from the regular track's by more than
/// 5 % at 100 Hz).
#[test]
fn a_voided_sleeper_every_tenth_against_a_long_finite_chain() {
    let p = TrackParams::default();
    let mut spans = vec![p; 10];
    spans[9].ballast_stiffness *= 0.01;
    let pat = Pattern::new(spans).unwrap();
    let cell = pat.cell::<c64>().unwrap();
    let l = p.sleeper_spacing;
    let over = 10.0 * l; // the voided sleeper at the right end of span 10 = x_10
    let t = Track::<c64>::new(&p).unwrap();
    for f in [100.0, 1000.0, 3000.0] {
        let w = 2.0 * PI * f;
        let ch = cell.solve_by_reduction(w).unwrap();
        for (x1, x2) in [
            (over - 1e-9, over - 1e-9),
            (over - 0.2, over + 0.9),
            (2.0, 4.1),
        ] {
            let (a, b) = (pat.rail_point(&cell, x1), pat.rail_point(&cell, x2));
            let gi = infinite(&cell, (&a, &b), &ch);
            let gf = finite(&cell, (&a, &b), 15, w);
            assert!(rel(gi, gf) <= 1e-9, "{f} Hz ({x1}, {x2}): {gi} vs {gf}");
        }
        if f == 100.0 {
            let a = pat.rail_point(&cell, over - 1e-9);
            let gi = infinite(&cell, (&a, &a), &ch);
            let g0 = t.point_receptance(over - 1e-9, w).unwrap();
            assert!(rel(gi, g0) > 0.05, "{gi} vs {g0}");
        }
    }
}

/// Without damping, in a pass band (1 kHz on the paper's track: one wave with |μ| = 1), the
/// reduction does not converge and says so (the S path handles ν = 0); in a stop band (300 Hz:
/// a conjugate pair |μ| = 0.49) it converges and equals the S path (1e-12).
#[test]
fn reduction_refuses_an_undamped_pass_band() {
    let p = TrackParams {
        loss_angle: 0.0,
        ..TrackParams::default()
    };
    let t = Track::<c64>::new(&p).unwrap();
    let e = t
        .cell()
        .solve_by_reduction(2.0 * PI * 1000.0)
        .unwrap_err()
        .to_string();
    assert!(e.contains("unit circle"), "{e}");
    assert!(t.cell().solve(2.0 * PI * 1000.0).is_ok());
    let w = 2.0 * PI * 300.0;
    let pt = t.rail_point(0.2);
    let (s, r) = (
        t.cell().solve(w).unwrap(),
        t.cell().solve_by_reduction(w).unwrap(),
    );
    let (gs, gr) = (
        infinite(t.cell(), (&pt, &pt), &s),
        infinite(t.cell(), (&pt, &pt), &r),
    );
    assert!(rel(gr, gs) <= 1e-12, "{gr} vs {gs}");
}
