//! The track model: the production rail element (every rail model) against closed forms, and
//! the paper's words on Figs 4–5.
use crate::common;
use common::{c64_of, crel, rel, Tol};
use railvib::paper::figures::{fig4_propagation, fig5_receptance, uniform_hz};
use railvib::track::rail::{element_matrices, element_shape};
use railvib::track::{
    beam_mass, beam_stiffness, cell_matrices, shape_functions, RailModel, RailSection, Track,
    TrackParams,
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

/// The three rail models' sections (the default track's numbers).
fn sections() -> [(RailModel, RailSection); 3] {
    [
        RailModel::EulerBernoulli,
        RailModel::Rayleigh,
        RailModel::Timoshenko,
    ]
    .map(|model| {
        (
            model,
            TrackParams {
                rail_model: model,
                ..TrackParams::default()
            }
            .rail_section(),
        )
    })
}

/// `a x = b` for a 2×2 `a`.
fn solve2(a: [[f64; 2]; 2], b: [f64; 2]) -> [f64; 2] {
    let det = a[0][0] * a[1][1] - a[0][1] * a[1][0];
    [
        (a[1][1] * b[0] - a[0][1] * b[1]) / det,
        (a[0][0] * b[1] - a[1][0] * b[0]) / det,
    ]
}

/// The production element ([`element_matrices`], what every track's cell assembles) is
/// statically exact for each rail model: one element clamped at node 1 under a tip force `P`
/// deflects `PL³/3EI + PL/κGA` and rotates `PL²/2EI`, under a tip moment `M` deflects `ML²/2EI`
/// and rotates `ML/EI`; two elements clamped at both ends under a central force deflect
/// `PL³/192EI + PL/4κGA` there (the shear terms for Timoshenko only). To 1e-12 relative: a 2×2
/// solve of well-scaled numbers in f64 (its interpolation solves the static equations, so
/// nothing but rounding separates it from the closed forms).
#[test]
fn the_production_element_is_statically_exact_for_every_rail_model() {
    let (l, p, m) = (0.54, 1.0e4, 2.0e3);
    for (model, s) in sections() {
        let ei = s.bending_stiffness;
        let shear = s.shear_stiffness.map_or(0.0, |kga| 1.0 / kga);
        let (k, _) = element_matrices(&s, l);
        let a = [[k[2][2], k[2][3]], [k[3][2], k[3][3]]];
        let [w, th] = solve2(a, [p, 0.0]);
        assert!(
            rel(w, p * l.powi(3) / (3.0 * ei) + p * l * shear) < 1e-12,
            "{model:?}: tip deflection {w}"
        );
        assert!(rel(th, p * l * l / (2.0 * ei)) < 1e-12, "{model:?}: {th}");
        let [w, th] = solve2(a, [0.0, m]);
        assert!(rel(w, m * l * l / (2.0 * ei)) < 1e-12, "{model:?}: {w}");
        assert!(rel(th, m * l / ei) < 1e-12, "{model:?}: {th}");
        // two elements of l/2, both ends clamped: the middle node's (w, θ)
        let (k, _) = element_matrices(&s, l / 2.0);
        let a = [
            [k[2][2] + k[0][0], k[2][3] + k[0][1]],
            [k[3][2] + k[1][0], k[3][3] + k[1][1]],
        ];
        let [w, th] = solve2(a, [p, 0.0]);
        assert!(
            rel(w, p * l.powi(3) / (192.0 * ei) + p * l * shear / 4.0) < 1e-12,
            "{model:?}: central deflection {w}"
        );
        assert!(th.abs() < 1e-12 * w.abs() / l, "{model:?}: {th}");
    }
}

/// The production element's mass and stiffness have the rigid-body properties for each rail
/// model and two lengths: the translation `q = (1, 0, 1, 0)` has the mass `ρA l`, the rotation
/// about the middle `q = (−l/2, 1, l/2, 1)` the inertia `ρA l³/12 + ρI l` (translational and
/// rotary), the two are orthogonal through `M`, and `K` annihilates both; `M` and `K` are
/// symmetric. Relative 1e-13 (sums of a few products in f64, with the element's polynomial
/// coefficients in φ), `K q` relative to `EI/l³`·`l` of its entries 1e-12.
#[test]
fn the_production_element_has_the_rigid_body_mass() {
    let quad = |a: &[[f64; 4]; 4], x: [f64; 4], y: [f64; 4]| -> f64 {
        (0..4)
            .flat_map(|i| (0..4).map(move |j| (i, j)))
            .map(|(i, j)| x[i] * a[i][j] * y[j])
            .sum()
    };
    for (model, s) in sections() {
        for l in [0.54, 0.54 / 16.0] {
            let (k, m) = element_matrices(&s, l);
            let t = [1.0, 0.0, 1.0, 0.0];
            let r = [-0.5 * l, 1.0, 0.5 * l, 1.0];
            let (ra, ri) = (s.mass_per_length, s.rotary_inertia);
            assert!(rel(quad(&m, t, t), ra * l) < 1e-13, "{model:?} {l}");
            let j = ra * l.powi(3) / 12.0 + ri * l;
            assert!(rel(quad(&m, r, r), j) < 1e-13, "{model:?} {l}");
            assert!(quad(&m, t, r).abs() < 1e-13 * ra * l * l, "{model:?} {l}");
            for i in 0..4 {
                for c in 0..4 {
                    assert_eq!(m[i][c], m[c][i], "{model:?}");
                    assert_eq!(k[i][c], k[c][i], "{model:?}");
                }
                for q in [t, r] {
                    let f: f64 = (0..4).map(|c| k[i][c] * q[c]).sum();
                    assert!(f.abs() < 1e-12 * k[0][0] * l, "{model:?} {l}: K q = {f}");
                }
            }
        }
    }
}

/// The production element against the textbook matrices written out here: Euler–Bernoulli is
/// the Hermite element (`EI/l³ [12 6l …]`, `ρA l/420 [156 22l …]`, to 1e-14 relative: the
/// same products in another order); Rayleigh adds the rotary matrix `ρI/(30 l) [36 3l −36 3l;
/// 3l 4l² −3l −l²; …]` to the same mass (1e-14); Timoshenko tends to Rayleigh as `κGA → ∞`
/// (κGA = 1e16 N: φ ≈ 5e-8, so the matrices differ by O(φ); asserted 1e-6 relative to the
/// largest entry, and at the default κGA they differ by more than 1e-2: the limit is not
/// trivially met). The public helpers `beam_stiffness` and `beam_mass` equal the
/// Euler–Bernoulli element to 1e-14. And the production shape functions
/// ([`element_shape`], what the moving-contact time domain loads the rail with) integrate to
/// the element's translational mass, `ρA ∫ N Nᵀ`, by 4-point Gauss (exact for the degree-6
/// products) to 1e-13 relative to the largest entry, for every model; at φ = 0 they are Hermite's.
#[test]
fn the_production_element_is_the_textbook_one_and_tends_to_its_limits() {
    let l = 0.54;
    let sec = sections();
    let (eb, ray, tim) = (sec[0].1, sec[1].1, sec[2].1);
    let (ei, ra, ri) = (eb.bending_stiffness, eb.mass_per_length, ray.rotary_inertia);
    let hk = [
        [12.0, 6.0 * l, -12.0, 6.0 * l],
        [6.0 * l, 4.0 * l * l, -6.0 * l, 2.0 * l * l],
        [-12.0, -6.0 * l, 12.0, -6.0 * l],
        [6.0 * l, 2.0 * l * l, -6.0 * l, 4.0 * l * l],
    ]
    .map(|r| r.map(|v| v * ei / l.powi(3)));
    let hm = [
        [156.0, 22.0 * l, 54.0, -13.0 * l],
        [22.0 * l, 4.0 * l * l, 13.0 * l, -3.0 * l * l],
        [54.0, 13.0 * l, 156.0, -22.0 * l],
        [-13.0 * l, -3.0 * l * l, -22.0 * l, 4.0 * l * l],
    ]
    .map(|r| r.map(|v| v * ra * l / 420.0));
    let rot = [
        [36.0, 3.0 * l, -36.0, 3.0 * l],
        [3.0 * l, 4.0 * l * l, -3.0 * l, -l * l],
        [-36.0, -3.0 * l, 36.0, -3.0 * l],
        [3.0 * l, -l * l, -3.0 * l, 4.0 * l * l],
    ]
    .map(|r| r.map(|v| v * ri / (30.0 * l)));
    let close = |a: &[[f64; 4]; 4], b: &[[f64; 4]; 4], tol: f64, what: &str| {
        let big = a.iter().flatten().fold(0.0f64, |m, v| m.max(v.abs()));
        for i in 0..4 {
            for j in 0..4 {
                assert!(
                    (a[i][j] - b[i][j]).abs() <= tol * big,
                    "{what} ({i},{j}): {} vs {}",
                    a[i][j],
                    b[i][j]
                );
            }
        }
    };
    let (k, m) = element_matrices(&eb, l);
    close(&k, &hk, 1e-14, "Euler–Bernoulli K");
    close(&m, &hm, 1e-14, "Euler–Bernoulli M");
    close(&beam_stiffness(ei, l), &k, 1e-14, "beam_stiffness");
    close(&beam_mass(ra, l), &m, 1e-14, "beam_mass");
    let (k, m) = element_matrices(&ray, l);
    let hmr: [[f64; 4]; 4] = std::array::from_fn(|i| std::array::from_fn(|j| hm[i][j] + rot[i][j]));
    close(&k, &hk, 1e-14, "Rayleigh K");
    close(&m, &hmr, 1e-14, "Rayleigh M");
    let stiff = RailSection {
        shear_stiffness: Some(1e16),
        ..tim
    };
    let (ks, ms) = element_matrices(&stiff, l);
    close(&ks, &k, 1e-6, "Timoshenko K, κGA → ∞");
    close(&ms, &m, 1e-6, "Timoshenko M, κGA → ∞");
    let (kt, _) = element_matrices(&tim, l);
    let moved = (0..4)
        .flat_map(|i| (0..4).map(move |j| (i, j)))
        .map(|(i, j)| (kt[i][j] - k[i][j]).abs() / k[0][0])
        .fold(0.0, f64::max);
    assert!(moved > 1e-2, "the default shear stiffness matters: {moved}");
    // ρA ∫ N Nᵀ by 4-point Gauss
    let g = [
        (-0.861_136_311_594_052_6, 0.347_854_845_137_453_9),
        (-0.339_981_043_584_856_3, 0.652_145_154_862_546_1),
        (0.339_981_043_584_856_3, 0.652_145_154_862_546_1),
        (0.861_136_311_594_052_6, 0.347_854_845_137_453_9),
    ];
    for (model, s) in sec {
        let (_, m) = element_matrices(&s, l);
        let mut mt = [[0.0; 4]; 4];
        for &(x, wq) in &g {
            let n = element_shape(&s, 0.5 * l * (1.0 + x), l);
            for i in 0..4 {
                for j in 0..4 {
                    mt[i][j] += s.mass_per_length * 0.5 * l * wq * n[i] * n[j];
                }
            }
        }
        let rotary: [[f64; 4]; 4] = match model {
            RailModel::EulerBernoulli => [[0.0; 4]; 4],
            // the rotary part, to be compared with the translational one removed
            _ => std::array::from_fn(|i| std::array::from_fn(|j| m[i][j] - mt[i][j])),
        };
        let translational: [[f64; 4]; 4] =
            std::array::from_fn(|i| std::array::from_fn(|j| m[i][j] - rotary[i][j]));
        close(&translational, &mt, 1e-13, &format!("{model:?}: ρA ∫ N Nᵀ"));
        if model == RailModel::Rayleigh {
            close(
                &rotary,
                &rot,
                1e-12,
                "Rayleigh: M − ρA ∫ N Nᵀ is the rotary matrix",
            );
        }
    }
    for xi in [0.0, 0.1, 0.27, 0.5, 0.9, 0.54] {
        let a = element_shape(&eb, xi, l);
        let b = shape_functions(xi, l);
        for k in 0..4 {
            assert!((a[k] - b[k]).abs() < 1e-15, "{xi}: {a:?} vs {b:?}");
        }
        // the Timoshenko shape functions interpolate the rigid motions exactly
        let n = element_shape(&tim, xi, l);
        assert!((n[0] + n[2] - 1.0).abs() < 1e-14, "{n:?}");
        let w: f64 = (0..4)
            .map(|k| n[k] * [-0.5 * l, 1.0, 0.5 * l, 1.0][k])
            .sum();
        assert!((w - (xi - 0.5 * l)).abs() < 1e-14, "{xi}: {w}");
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
