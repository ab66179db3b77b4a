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
/// patterns; through S (|μ_min| of the pattern ≈ 0.03¹⁰ at a kilohertz) it is exact at 100 Hz
/// and refused by name at 3 kHz, instead of answering.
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
        // Through S the ten-span pattern is exact at 100 Hz (|μ|¹⁰ ≈ 3e-4; 1e-12, measured
        // 1.3e-13) and refused at 3 kHz (backward error 0.8; 69 % wrong before the check). At
        // 1 kHz, κ(S) ~ |μ_min|⁻²⁰ ~ 1e30, the check's tolerance (1e-6) sits at the chain's
        // backward error (8e-7 here): accepted within 1e-6 (measured 0.8e-7–3.2e-7 at the four
        // point pairs now, 5.4e-7 when first measured; asserted about twice that; P_b from the
        // left-going subspace of S⁻¹ = −J Sᵀ J — from S's smallest eigenvalues it was 28 % off)
        // or refused by name, depending on the last digits (which of the two is platform-
        // dependent, so both are accepted).
        let (tol, must) = match f {
            100.0 => (1e-12, Some(true)),
            1000.0 => (1e-6, None),
            _ => (0.0, Some(false)),
        };
        match cell.solve(w) {
            Ok(ch) => {
                assert_ne!(must, Some(false), "{f} Hz: S accepted");
                for (x1, x2) in [(0.2, 0.2), (0.2, 3.1), (2.7, 6.4), (5.3, 5.35)] {
                    let g1 = infinite(t.cell(), (&t.rail_point(x1), &t.rail_point(x2)), &one);
                    let (a, b) = (pat.rail_point(&cell, x1), pat.rail_point(&cell, x2));
                    let gs = infinite(&cell, (&a, &b), &ch);
                    assert!(rel(gs, g1) <= tol, "{f} Hz ({x1}, {x2}): {gs} vs {g1}");
                }
            }
            Err(e) => {
                assert_ne!(must, Some(true), "{f} Hz: {e}");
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

/// Never a wrong answer without damping: on the paper's track (finite elements), ν = 0,
/// 20 Hz–3 kHz, wherever the S path has a wave on the unit circle (|μ| = 1 to 1e-9) the
/// reduction refuses, and elsewhere it equals the S path (1e-10). The couplings of the
/// reduction can shrink while `A₀` grows; it used to accept such a result — 94 % off at
/// 2159 Hz on a soft Rayleigh rail with 0.81 m exact spans (a case the property tests drew),
/// 3e-8 off at 1 kHz. Undamped exact spans are refused outright at every frequency: the
/// reduction took a wave within 1e-11 of the circle the wrong way on some of them, passing
/// both of its checks (the soft rail here; the paper's track with 1.2 m exact spans at
/// 1962.03 Hz, 143 % off; 0.8 m at 1859.32 Hz, the S path's complex conjugate), while S
/// solves each of them.
#[test]
fn reduction_never_answers_on_the_unit_circle() {
    use railvib::track::RailModel;
    let soft = TrackParams {
        rail_mass_per_length: 178.279_298_928_087_3,
        rail_bending_stiffness: 10_703_419.093_465_496,
        sleeper_spacing: 0.808_726_515_553_446_8,
        loss_angle: 0.0,
        rail_model: RailModel::Rayleigh,
        rail_rotary_inertia: 0.24,
        rail_element: railvib::track::RailElement::Exact,
        ..TrackParams::default()
    };
    let paper = TrackParams {
        loss_angle: 0.0,
        ..TrackParams::default()
    };
    let exact = |spacing: f64| TrackParams {
        sleeper_spacing: spacing,
        rail_element: railvib::track::RailElement::Exact,
        ..paper
    };
    for (p, f) in [
        (soft, 2_158.627_031_691_924_5),
        (soft, 300.0),
        (exact(1.2), 1962.03),
        (exact(0.8), 1859.32),
        (exact(0.6), 300.0),
    ] {
        let t = Track::<c64>::new(&p).unwrap();
        let w = 2.0 * PI * f;
        let e = t.cell().solve_by_reduction(w).unwrap_err().to_string();
        assert!(e.contains("undamped exact-span"), "{f} Hz: {e}");
        assert!(t.cell().solve(w).is_ok(), "{f} Hz: S refused too");
    }
    let (mut refused, mut agreed) = (0, 0);
    for p in [paper] {
        let t = Track::<c64>::new(&p).unwrap();
        let pt = t.rail_point(0.1);
        let grid = (0..60).map(|i| 20.0 * (3000.0f64 / 20.0).powf(i as f64 / 59.0));
        for f in grid.chain([300.0, 1000.0, 2_158.627_031_691_924_5]) {
            let w = 2.0 * PI * f;
            let s = t.cell().solve(w).unwrap();
            let on_circle = s
                .waves()
                .unwrap()
                .mu()
                .iter()
                .any(|m| (m.norm() - 1.0).abs() < 1e-9);
            match t.cell().solve_by_reduction(w) {
                Ok(r) => {
                    assert!(
                        !on_circle,
                        "{f} Hz: answered with a wave on the unit circle"
                    );
                    let (gs, gr) = (
                        infinite(t.cell(), (&pt, &pt), &s),
                        infinite(t.cell(), (&pt, &pt), &r),
                    );
                    assert!(rel(gr, gs) <= 1e-10, "{f} Hz: {gr} vs {gs}");
                    agreed += 1;
                }
                Err(e) => {
                    assert!(
                        on_circle,
                        "{f} Hz: refused without a wave on the unit circle: {e}"
                    );
                    refused += 1;
                }
            }
        }
    }
    // both kinds of band were met
    assert!(
        refused >= 20 && agreed >= 20,
        "{refused} refused, {agreed} agreed"
    );
}

/// The vehicle on a pattern: ten identical spans give the one-span model's transfer (1e-9
/// relative, 5 Hz–2 kHz, planned as cyclic reduction), whatever the wheels' place in the
/// pattern; with a voided sleeper every tenth the wheel force's σ (Filon, 0.5–1000 Hz, 100
/// km/h) depends on where the vehicle stands: with wheelset 1 in a span next to the void it
/// falls to 14.46 kN against the regular track's 19.36 kN (measured 0.747 × regular; the soft
/// support lowers the wheel–rail force of this stationary, irregularity-driven model; asserted
/// below 0.8 × regular, a bound, not the figure),
/// nearly the same on both sides of the void (0.2 %; asserted 1 %), and mid-pattern it is the
/// regular track's (0.02 %; asserted 0.5 %).
#[test]
fn the_vehicle_on_a_pattern() {
    use railvib::coupled::filon::{variances, BandVariance};
    use railvib::coupled::{CoupledModel, Response, Solver};
    use railvib::irregularity::PaperComposite;
    use railvib::vehicle::VehicleParams;
    let v = VehicleParams::default();
    let p = TrackParams::default();
    let l = p.sleeper_spacing;
    let uniform = Pattern::uniform(&p, 10).unwrap();
    for x1 in [0.27, 3.0 * l + 0.1] {
        let on = CoupledModel::<c64>::on_pattern(&v, &uniform, x1).unwrap();
        assert_eq!(on.plan().solver(), Solver::CyclicReduction);
        let plain = CoupledModel::<c64>::new(&v, &p, x1 - (x1 / l).floor() * l).unwrap();
        for f in [5.0, 80.0, 700.0, 2000.0] {
            let a = on.transfer(2.0 * PI * f).unwrap();
            assert_eq!(a.solver, Solver::CyclicReduction);
            let b = plain.transfer(2.0 * PI * f).unwrap();
            let scale = b.h.iter().map(|z| z.norm()).fold(0.0, f64::max);
            let diff = (&a.h - &b.h).iter().map(|z| z.norm()).fold(0.0, f64::max);
            assert!(diff <= 1e-9 * scale, "x1 {x1}, {f} Hz: {diff:e}");
        }
    }
    let mut spans = vec![p; 10];
    spans[9].ballast_stiffness *= 0.01;
    let voided = Pattern::new(spans).unwrap();
    let sp = PaperComposite::new();
    let band = [BandVariance::new(Response::WheelForce(0), 0.5, 1000.0)];
    let sigma = |m: &CoupledModel<c64>| {
        variances(m, &sp, 100.0 / 3.6, &band, 0.5, true)
            .unwrap()
            .values[0]
            .sqrt()
    };
    let regular = sigma(&CoupledModel::<c64>::new(&v, &p, 0.27).unwrap());
    let at: Vec<(f64, f64)> = (0..10)
        .map(|k| {
            let x1 = k as f64 * l + 0.27;
            (
                x1,
                sigma(&CoupledModel::<c64>::on_pattern(&v, &voided, x1).unwrap()),
            )
        })
        .collect();
    let (after, before, middle) = (at[0].1, at[9].1, at[5].1);
    assert!(
        after < 0.8 * regular && before < 0.8 * regular,
        "{at:?} vs {regular}"
    );
    assert!((after / before - 1.0).abs() < 1e-2, "{after} vs {before}");
    assert!(
        (middle / regular - 1.0).abs() < 5e-3,
        "{middle} vs {regular}"
    );
}

/// `[track.pattern]` in a scenario: a voided sleeper every tenth runs (planned as cyclic
/// reduction), its σ are the library's on the same pattern (1e-6), `first_wheel_offset` runs
/// over the whole pattern, the pattern survives `with` (a sweep's edit), and bad pattern keys are
/// refused by name.
#[test]
fn patterns_in_scenarios() {
    use railvib::study::Scenario;
    use std::path::Path;
    let text = "[track]\nfirst_wheel_offset = 5.13\n[track.pattern]\nspans = 10\n[[track.pattern.sleepers]]\nspan = 10\nballast_stiffness = 4.8e6\n[analysis]\nf_min_hz = 0.5\nf_max_hz = 1000.0\npoints = 50\n";
    let s = Scenario::from_toml_str(text, "p.toml", Path::new(".")).unwrap();
    let spec = s.pattern.clone().unwrap();
    assert_eq!((spec.spans, spec.sleepers.len()), (10, 1));
    let r = s.run::<c64>(false, &|_, _| {}).unwrap();
    assert_eq!(r.plan.solver(), railvib::coupled::Solver::CyclicReduction);
    // the library on the same pattern
    let p = TrackParams::default();
    let mut spans = vec![p; 10];
    spans[9].ballast_stiffness = 4.8e6;
    let m = railvib::coupled::CoupledModel::<c64>::on_pattern(
        &railvib::vehicle::VehicleParams::default(),
        &Pattern::new(spans).unwrap(),
        5.13,
    )
    .unwrap();
    let v = railvib::coupled::filon::variances(
        &m,
        &railvib::irregularity::PaperComposite::new(),
        100.0 / 3.6,
        &[railvib::coupled::filon::BandVariance::new(
            railvib::coupled::Response::WheelForce(0),
            0.5,
            1000.0,
        )],
        0.5,
        false,
    )
    .unwrap();
    let got = r.sigma(railvib::coupled::Response::WheelForce(0)).unwrap();
    // (the run's quadrature also breaks its panels at the other requests' band edges: the two
    // agree to the quadrature's accuracy, 1e-6; measured 2e-9)
    assert!(
        (got / v.values[0].sqrt() - 1.0).abs() < 1e-6,
        "{got} vs {}",
        v.values[0].sqrt()
    );
    // a sweep's edit keeps the pattern
    let moved = s.with("track.first_wheel_offset", 2.97).unwrap();
    assert_eq!(moved.pattern, s.pattern);
    for (bad, key) in [
        ("[track.pattern]\nspans = 0\n", "track.pattern.spans"),
        ("[track.pattern]\nspans = 3\nspan_lengths = [0.5]\n", "track.pattern.span_lengths"),
        ("[track.pattern]\nspans = 3\n[[track.pattern.sleepers]]\nspan = 4\n", "track.pattern.sleepers"),
        ("[track.pattern]\nspans = 3\n[[track.pattern.sleepers]]\nspan = 2\nballast_stiffness = -1.0\n", "track.pattern.sleepers.ballast_stiffness"),
        ("[track.pattern]\nspans = 3\nvoids = 1\n", "track.pattern"),
        ("[track.pattern]\nspans = 3\n[analysis]\nmodel = \"fem\"\n", "analysis.model"),
        ("[track]\nfirst_wheel_offset = 2.0\n[track.pattern]\nspans = 3\n", "track.first_wheel_offset"),
    ] {
        let e = Scenario::from_toml_str(bad, "p.toml", Path::new("."))
            .unwrap_err()
            .to_string();
        assert!(e.contains(&format!("`{key}`")), "{bad}: {e}");
    }
}

/// The left-going waves' subspace keeps its digits where S is ill-conditioned. On an undamped
/// exact span at 1–3 kHz the near field's evanescent wave has |μ_min| down to 2e-3, so κ(S) ~
/// |μ_min|⁻² ~ 3e5: `P_b` taken from the subspace of S's smallest eigenvalues kept ~κ(S) ε —
/// in c32 every digit (the rail receptances 110–180 % off at 2.8–2.9 kHz, accepted by the
/// chain-equation check at its c32 tolerance; the c32 kernel declined there and fell back to
/// that answer). From the left-going subspace of S⁻¹ = −J Sᵀ J it keeps what `P_a` keeps.
/// Oracle: cyclic reduction in c64 (forms no S) at ν = 1e-10 (it needs damping). Tolerances:
/// c64 1e-8 — the oracle's own floor is 6e-10 at 1 kHz, where κ(S) is 1.6e3 (measured ≤ 1.3e-9;
/// 7.6e-9 before); c32 2e-2, c32's stated accuracy (measured ≤ 6.8e-3).
/// The c32 coupled model takes the kernel there (no fallback) and every row of its transfer
/// matrix is within 2e-2 of the c64 LAPACK path's (measured ≤ 3.9e-7 with the kernel in f64,
/// 5.7e-4 with it in f32; 9.8 before).
#[test]
fn the_left_going_subspace_keeps_its_digits_where_s_is_ill_conditioned() {
    use railvib::c32;
    use railvib::track::RailElement;

    let p = TrackParams {
        rail_mass_per_length: 160.64,
        sleeper_spacing: 0.7939,
        loss_angle: 0.0,
        rail_element: RailElement::Exact,
        ..TrackParams::default()
    };
    let t64 = Track::<c64>::new(&p).unwrap();
    let t32 = Track::<c32>::new(&p).unwrap();
    let damped = TrackParams {
        loss_angle: 1e-10,
        ..p
    };
    let tr = Track::<c64>::new(&damped).unwrap();
    let to64 = |z: c32| c64::new(z.re as f64, z.im as f64);
    let xs = [0.0, 0.3, 2.5, 5.1];
    for f in [1000.0, 2000.0, 2500.0, 2834.75, 2900.0, 3000.0] {
        let w = 2.0 * PI * f;
        let red = tr.cell().solve_by_reduction(w).unwrap();
        let s64 = t64.cell().solve(w).unwrap();
        let s32 = t32.cell().solve(w as f32).unwrap();
        for &x1 in &xs {
            for &x2 in &xs {
                let g = infinite(tr.cell(), (&tr.rail_point(x1), &tr.rail_point(x2)), &red);
                let g64 = infinite(t64.cell(), (&t64.rail_point(x1), &t64.rail_point(x2)), &s64);
                let (a, b) = (
                    s32.prepare(&t32.rail_point(x1)),
                    s32.prepare(&t32.rail_point(x2)),
                );
                let g32 = to64(s32.receptance(&a, &b));
                assert!(rel(g64, g) <= 1e-8, "c64 {f} Hz ({x1}, {x2}): {g64} vs {g}");
                assert!(rel(g32, g) <= 2e-2, "c32 {f} Hz ({x1}, {x2}): {g32} vs {g}");
            }
        }
    }
    crate::common::assert_c32_kernel_rows(&p, 0.0, &[2800.0, 2834.75, 2900.0, 3000.0], 2e-2);
}

/// A sleeper override that makes a span impossible is refused naming the override's own key,
/// `track.pattern.sleepers.<field>`, with its value — for each of the five fields an override
/// can set (the track's `track.<field>` is valid and must not be blamed). Through the scenario
/// reader and [`PatternSpec::build`](railvib::track::pattern::PatternSpec::build) itself (whose
/// key is relative to `[track]`). Another field's valid override on an earlier span does not
/// move the blame.
#[test]
fn a_sleeper_override_that_makes_a_span_impossible_is_refused_by_its_key() {
    use railvib::study::Scenario;
    use railvib::track::pattern::{PatternSpec, SleeperOverride};
    use std::path::Path;

    for field in [
        "railpad_stiffness",
        "ballast_stiffness",
        "subgrade_stiffness",
        "sleeper_mass",
        "ballast_mass",
    ] {
        let text = format!(
            "[track.pattern]\nspans = 3\n[[track.pattern.sleepers]]\nspan = 1\n\
             railpad_stiffness = 2.0e8\n[[track.pattern.sleepers]]\nspan = 3\n{field} = -2.5\n"
        );
        let e = Scenario::from_toml_str(&text, "p.toml", Path::new("."))
            .unwrap_err()
            .to_string();
        assert!(
            e.contains(&format!("`track.pattern.sleepers.{field}`")) && e.contains("-2.5"),
            "{field}: {e}"
        );
        assert!(!e.contains(&format!("`track.{field}`")), "{field}: {e}");

        let mut bad = SleeperOverride {
            span: 3,
            ..SleeperOverride::default()
        };
        let v = Some(-2.5);
        match field {
            "railpad_stiffness" => bad.railpad_stiffness = v,
            "ballast_stiffness" => bad.ballast_stiffness = v,
            "subgrade_stiffness" => bad.subgrade_stiffness = v,
            "sleeper_mass" => bad.sleeper_mass = v,
            _ => bad.ballast_mass = v,
        }
        let spec = PatternSpec {
            spans: 3,
            span_lengths: vec![],
            sleepers: vec![bad],
        };
        let (key, reason) = spec.build(&TrackParams::default()).unwrap_err();
        assert_eq!(key, format!("pattern.sleepers.{field}"), "{reason}");
    }
}
