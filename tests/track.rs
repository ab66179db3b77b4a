//! The track model: the beam element against closed forms, and the paper's words on Figs 4–5.
use crate::common;
use common::{c64_of, crel, rel, Tol};
use railvib::paper::figures::{fig4_propagation, fig5_receptance, uniform_hz};
use railvib::track::{
    beam_mass, beam_stiffness, cell_matrices, shape_functions, Track, TrackParams,
};
use railvib::{c64, Error, Field};

// Tolerances of this file, (c64, c32), each with its reason.
/// Static limit: 801 cells of receptance summed at 1e-3 rad/s (ω²m/k ~ 1e-12 from static). The
/// static wave decays by ≈ e^{-βl} ≈ 0.5 per cell (β = (k/4EI)^{1/4}), so the tails beyond
/// ±400 cells vanish; what remains is rounding of the 801-term sum, with generous headroom in
/// c64; c32 rounds each term.
const STATIC: Tol = Tol {
    c64: 1e-6,
    c32: 2e-3,
};
/// |μ1| = |μ2| outside the 44–65 Hz band: the pair is conjugate, equal moduli to eigenvalue
/// accuracy of the 4×4 S.
const EQUAL_MODULI: Tol = Tol {
    c64: 1e-6,
    c32: 1e-3,
};

#[test]
fn cantilever_tip_load_is_exact_with_one_element() {
    // Clamped at node 1, tip load P at node 2: w = PL³/3EI, θ = PL²/2EI (Hermite elements are
    // exact for a cubic deflection).
    let (ei, l, p) = (13.25e6, 0.54, 1.0e4);
    let k = beam_stiffness(ei, l);
    let (a, b, c, d) = (k[2][2], k[2][3], k[3][2], k[3][3]);
    let det = a * d - b * c;
    let w = d * p / det;
    let th = -c * p / det;
    assert!(rel(w, p * l.powi(3) / (3.0 * ei)) < 1e-12);
    assert!(rel(th, p * l * l / (2.0 * ei)) < 1e-12);
}

#[test]
fn consistent_mass_and_shape_functions() {
    let (m, l) = (121.28, 0.54);
    let me = beam_mass(m, l);
    // rigid translation w = 1: kinetic mass = m l
    let total: f64 = [0, 2].iter().flat_map(|&i| [0, 2].map(|j| me[i][j])).sum();
    assert!(rel(total, m * l) < 1e-14);
    // rigid rotation about the left end, w = x, θ = 1: ∫ m x² dx = m l³/3
    let v = [0.0, 1.0, l, 1.0];
    let j: f64 = (0..4)
        .flat_map(|i| (0..4).map(move |k| (i, k)))
        .map(|(i, k)| v[i] * me[i][k] * v[k])
        .sum();
    assert!(rel(j, m * l.powi(3) / 3.0) < 1e-13);
    // partition of unity and end values
    for s in [0.0, 0.13, 0.5, 0.77, 1.0] {
        let n = shape_functions(s * l, l);
        assert!((n[0] + n[2] - 1.0).abs() < 1e-14);
        // interpolates w = x exactly: N2 + l N3 + N4 = x
        assert!((n[1] + l * n[2] + n[3] - s * l).abs() < 1e-14);
    }
    let n0 = shape_functions(0.0, l);
    assert_eq!(n0, [1.0, 0.0, 0.0, 0.0]);
    // stiffness has the two rigid-body modes
    let k = beam_stiffness(13.25e6, l);
    for v in [[1.0, 0.0, 1.0, 0.0], [0.0, 1.0, l, 1.0]] {
        for row in &k {
            let r: f64 = row.iter().zip(&v).map(|(a, b)| a * b).sum();
            assert!(r.abs() < 1e-6 * 13.25e6);
        }
    }
}

#[test]
fn cell_matrices_are_the_papers_for_one_element() {
    let p = TrackParams::default();
    let (k, m) = cell_matrices(&p);
    let l = p.sleeper_spacing;
    let ei = p.rail_bending_stiffness;
    assert_eq!(k.dim(), (6, 6));
    assert!(rel(k[[2, 2]], 12.0 * ei / l.powi(3) + p.railpad_stiffness) < 1e-14);
    assert!(rel(k[[4, 4]], p.railpad_stiffness + p.ballast_stiffness) < 1e-14);
    assert!(rel(k[[5, 5]], p.ballast_stiffness + p.subgrade_stiffness) < 1e-14);
    assert!(rel(k[[2, 4]], -p.railpad_stiffness) < 1e-14);
    assert!(rel(m[[0, 0]], 156.0 * p.rail_mass_per_length * l / 420.0) < 1e-14);
    assert!(rel(m[[4, 4]], p.sleeper_mass) < 1e-14 && rel(m[[5, 5]], p.ballast_mass) < 1e-14);
    let (k4, _) = cell_matrices(&TrackParams {
        elements_per_span: 4,
        ..p
    });
    assert_eq!(k4.dim(), (12, 12));
}

/// Static check: at ω → 0 a uniform load on every cell sinks the track by
/// F (1/k_p + 1/k_b + 1/k_f) per cell; here a point load's receptance summed over all
/// cells (the response to one unit load per cell) gives that.
fn static_limit<A: Field>() {
    let t = STATIC.of::<A>();
    let p = TrackParams::default().with_loss_angle(0.0);
    let track = Track::<A>::new(&p).unwrap();
    let chain = track.solve(1e-3).unwrap();
    let load = chain.prepare(&track.rail_point_in_cell(0, 0.27));
    let mut sum = c64::new(0.0, 0.0);
    for c in -400..=400 {
        let obs = chain.prepare(&track.rail_point_in_cell(c, 0.27));
        sum += c64_of(chain.receptance(&obs, &load));
    }
    let expect = 1.0 / p.railpad_stiffness + 1.0 / p.ballast_stiffness + 1.0 / p.subgrade_stiffness;
    assert!(crel(sum, c64::new(expect, 0.0)) < t, "{sum} vs {expect}");
}
both!(static_limit);

fn paper_fig4_statements<A: Field>() {
    let f = uniform_hz(0.5, 100.0, 0.5);
    let rows = fig4_propagation::<A>(&TrackParams::default(), &f).unwrap();
    let same = EQUAL_MODULI.of::<A>();
    let mut unit_in_band = 0;
    let mut in_band = 0;
    for r in &rows {
        assert!(r.abs_mu2 <= 1.0 + same);
        if r.f_hz <= 44.0 || r.f_hz >= 65.0 {
            assert!(
                rel(r.abs_mu1, r.abs_mu2) < same,
                "f = {}: {} vs {}",
                r.f_hz,
                r.abs_mu1,
                r.abs_mu2
            );
            assert!(r.abs_mu2 < 1.0 - 1e-3, "f = {}", r.f_hz);
        } else if r.f_hz > 45.0 && r.f_hz < 64.0 {
            in_band += 1;
            assert!(r.abs_mu1 < 0.9, "f = {}", r.f_hz);
            if (r.abs_mu2 - 1.0).abs() < same {
                unit_in_band += 1;
            }
        }
    }
    // "|μ2| is equal to 1 for much of the range"
    assert!(
        unit_in_band * 10 >= in_band * 9,
        "{unit_in_band} of {in_band}"
    );
}
both!(paper_fig4_statements);

fn paper_fig5_resonance<A: Field>() {
    let f = uniform_hz(0.5, 200.0, 0.5);
    let rows = fig5_receptance::<A>(&TrackParams::default(), &f).unwrap();
    let peak = rows
        .iter()
        .max_by(|a, b| {
            a.abs_receptance_m_per_n
                .total_cmp(&b.abs_receptance_m_per_n)
        })
        .unwrap();
    assert!(
        peak.f_hz > 40.0 && peak.f_hz < 46.0,
        "resonance at {} Hz",
        peak.f_hz
    );
    // the receptance at the peak is pinned in `regression.rs`
}
both!(paper_fig5_resonance);

#[test]
fn track_parameters_are_validated() {
    let base = TrackParams::default();
    let cases: Vec<(&str, TrackParams)> = vec![
        (
            "rail_mass_per_length",
            TrackParams {
                rail_mass_per_length: 0.0,
                ..base
            },
        ),
        (
            "rail_bending_stiffness",
            TrackParams {
                rail_bending_stiffness: -1.0,
                ..base
            },
        ),
        (
            "sleeper_mass",
            TrackParams {
                sleeper_mass: f64::NAN,
                ..base
            },
        ),
        (
            "ballast_mass",
            TrackParams {
                ballast_mass: f64::INFINITY,
                ..base
            },
        ),
        (
            "railpad_stiffness",
            TrackParams {
                railpad_stiffness: 0.0,
                ..base
            },
        ),
        (
            "ballast_stiffness",
            TrackParams {
                ballast_stiffness: -3.0,
                ..base
            },
        ),
        (
            "subgrade_stiffness",
            TrackParams {
                subgrade_stiffness: 0.0,
                ..base
            },
        ),
        (
            "sleeper_spacing",
            TrackParams {
                sleeper_spacing: 0.0,
                ..base
            },
        ),
        (
            "loss_angle",
            TrackParams {
                loss_angle: 2.0,
                ..base
            },
        ),
        (
            "elements_per_span",
            TrackParams {
                elements_per_span: 0,
                ..base
            },
        ),
    ];
    for (name, p) in cases {
        match Track::<c64>::new(&p) {
            Err(Error::InvalidParameter { name: n, .. }) => assert_eq!(n, name),
            other => panic!("{name}: {other:?}"),
        }
    }
}

/// Fields valid one by one whose combination would put ∞ into the cell's matrices are refused
/// naming the field, at the edges where a misplaced operator in the check would pass them.
#[test]
fn unrepresentable_tracks_are_refused_by_name() {
    let b = TrackParams::default();
    let cases = [
        (
            "rail_bending_stiffness",
            TrackParams {
                rail_bending_stiffness: 1e308,
                elements_per_span: 64,
                ..b
            },
        ),
        (
            "rail_mass_per_length",
            TrackParams {
                rail_mass_per_length: 1e306,
                sleeper_spacing: 2.0,
                ..b
            },
        ),
        (
            "railpad_stiffness",
            TrackParams {
                railpad_stiffness: 1e308,
                ballast_stiffness: 1e308,
                ..b
            },
        ),
        (
            "subgrade_stiffness",
            TrackParams {
                ballast_stiffness: 1e308,
                subgrade_stiffness: 1e308,
                ..b
            },
        ),
    ];
    for (name, p) in cases {
        match Track::<c64>::new(&p) {
            Err(Error::InvalidParameter { name: n, .. }) => assert_eq!(n, name),
            other => panic!("{name}: {:?}", other.map(|_| ())),
        }
    }
    // just inside: 156 m_r l_e^3 finite
    let ok = TrackParams {
        rail_mass_per_length: 1e305,
        sleeper_spacing: 2.0,
        ..b
    };
    assert!(ok.validate().is_ok());
}
