//! `railvib track` on a `[track.pattern]` ([`railvib::study::Scenario::track_tables`], what the
//! command writes): the pattern's point receptances against a long finite clamped track
//! assembled span by span from the parameters written in this file (by
//! `tests/common/clamped.rs`: its own beam elements, pads, sleepers, ballast and subgrade; no
//! railvib cell, pattern or chain), and its propagation constants against the uniform track's.
use crate::common;
use common::clamped::{self, Span};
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

/// The finite track of the oracle ([`clamped::Finite`], shared with the property tests):
/// `patterns` patterns of [`spans`] end to end, the rail clamped at both ends, hysteretic
/// damping ν = [`NU`]. Pattern coordinate 0 of pattern `p` is the sleeper at the right end of
/// span 4 of pattern `p − 1` (the left clamped end, for `p = 0`).
fn finite(patterns: usize, omega: f64) -> clamped::Finite {
    let rail = clamped::Rail {
        mass: RAIL_MASS,
        ei: RAIL_EI,
    };
    clamped::Finite::new(
        rail,
        &spans(),
        ELEMENTS,
        patterns,
        clamped::Damp::Hysteretic(NU),
        omega,
    )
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
        let finite = finite(patterns, 2.0 * PI * f);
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
    let (a, b) = (finite(121, 2.0 * PI * 600.0), finite(81, 2.0 * PI * 600.0));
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
