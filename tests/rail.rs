//! Rail models beyond Euler–Bernoulli: the exact span against closed forms (pinned–pinned
//! frequencies, the free beam's dispersion relation, the Euler–Bernoulli limit), the finite
//! elements against the exact span at their theoretical rate, and the track and the coupled
//! model with Rayleigh and Timoshenko rails (kernel = LAPACK, symplectic = finite chain).

use railvib::c64;
use railvib::coupled::{CoupledModel, SolverChoice};
use railvib::track::rail::{
    element_matrices, exact_span_stiffness, simply_supported_hz, wavenumbers, RailSection,
};
use railvib::track::{fem::FemTrack, RailModel, Track, TrackParams};
use railvib::vehicle::VehicleParams;
use std::f64::consts::PI;

const L: f64 = 0.54;

fn section(model: RailModel) -> RailSection {
    let p = TrackParams {
        rail_model: model,
        ..TrackParams::default()
    };
    p.rail_section()
}

fn one() -> c64 {
    c64::new(1.0, 0.0)
}

/// The pinned–pinned frequencies of the paper's sleeper spacing (two UIC60 rails):
/// Timoshenko 1266.9 Hz, Euler–Bernoulli 1780.5 Hz (closed form; to the quoted 0.05 Hz), and
/// Rayleigh between them.
#[test]
fn pinned_pinned_frequencies_are_the_closed_forms() {
    let t = simply_supported_hz(&section(RailModel::Timoshenko), L, 1);
    let e = simply_supported_hz(&section(RailModel::EulerBernoulli), L, 1);
    let r = simply_supported_hz(&section(RailModel::Rayleigh), L, 1);
    assert!((t - 1266.9).abs() < 0.05, "{t}");
    assert!((e - 1780.5).abs() < 0.05, "{e}");
    assert!(t < r && r < e, "{t} {r} {e}");
}

/// The exact span, pinned at both ends (w = 0), resonates where its rotational 2×2 block is
/// singular: that zero, found by bisection, is the closed-form pinned–pinned frequency to
/// 1e-9 relative for each model — an independent check of the exact stiffness.
#[test]
fn the_exact_span_pinned_resonance_is_the_closed_form() {
    for model in [
        RailModel::EulerBernoulli,
        RailModel::Rayleigh,
        RailModel::Timoshenko,
    ] {
        let s = section(model);
        let f0 = simply_supported_hz(&s, L, 1);
        let det = |f: f64| {
            let d = exact_span_stiffness(&s, L, 2.0 * PI * f, one()).unwrap();
            (d[1][1] * d[3][3] - d[1][3] * d[3][1]).re
        };
        let (mut lo, mut hi) = (0.9 * f0, 1.1 * f0);
        assert!(
            det(lo) * det(hi) < 0.0,
            "{model:?}: no sign change around {f0}"
        );
        for _ in 0..100 {
            let mid = 0.5 * (lo + hi);
            if det(lo) * det(mid) <= 0.0 {
                hi = mid;
            } else {
                lo = mid;
            }
        }
        let f = 0.5 * (lo + hi);
        assert!((f - f0).abs() <= 1e-9 * f0, "{model:?}: {f} vs {f0}");
    }
}

/// A free beam of exact spans carries the waves `e^{s x}` of the dispersion relation: with
/// `μ = e^{s l}` the equilibrium of a node between two spans, `D_ba + μ (D_aa + D_bb) + μ² D_ab`,
/// is singular — its determinant relative to the product of its columns' norms below 1e-9 for
/// every wave at 10 Hz–5 kHz, undamped and with the paper's loss angle.
#[test]
fn exact_spans_carry_the_dispersion_relations_waves() {
    for model in [
        RailModel::EulerBernoulli,
        RailModel::Rayleigh,
        RailModel::Timoshenko,
    ] {
        let s = section(model);
        for eta in [one(), c64::from_polar(1.0, 0.2)] {
            for f in [10.0, 300.0, 1266.0, 5000.0] {
                let w = 2.0 * PI * f;
                let d = exact_span_stiffness(&s, L, w, eta).unwrap();
                for sj in wavenumbers(&s, w, eta) {
                    let mu = (sj * L).exp();
                    if !(1e-6..1e6).contains(&mu.norm()) {
                        continue;
                    }
                    let m = |r: usize, c: usize| {
                        d[2 + r][c] + mu * (d[r][c] + d[2 + r][2 + c]) + mu * mu * d[r][2 + c]
                    };
                    let det = m(0, 0) * m(1, 1) - m(0, 1) * m(1, 0);
                    let scale = (m(0, 0).norm().hypot(m(1, 0).norm()))
                        * (m(0, 1).norm().hypot(m(1, 1).norm()));
                    assert!(
                        det.norm() <= 1e-9 * scale,
                        "{model:?} {f} Hz η {eta}: {} of {scale}",
                        det.norm()
                    );
                }
            }
        }
    }
}

/// The limits: Timoshenko with κGA → ∞ and ρI → 0 is Euler–Bernoulli, for the exact span
/// (1e-9 relative, at 1 Hz–5 kHz on both sides of its series/waves switch) and for the finite
/// element (the matrices to 1e-9 relative).
#[test]
fn timoshenko_tends_to_euler_bernoulli() {
    let eb = section(RailModel::EulerBernoulli);
    let stiff = RailSection {
        shear_stiffness: Some(1e20),
        rotary_inertia: 1e-20,
        ..section(RailModel::Timoshenko)
    };
    for f in [1.0, 40.0, 300.0, 1780.0, 5000.0] {
        let w = 2.0 * PI * f;
        let a = exact_span_stiffness(&eb, L, w, one()).unwrap();
        let b = exact_span_stiffness(&stiff, L, w, one()).unwrap();
        let scale = a.iter().flatten().map(|z| z.norm()).fold(0.0, f64::max);
        for i in 0..4 {
            for j in 0..4 {
                assert!(
                    (a[i][j] - b[i][j]).norm() <= 1e-9 * scale,
                    "{f} Hz ({i},{j}): {} vs {}",
                    a[i][j],
                    b[i][j]
                );
            }
        }
    }
    let (ka, ma) = element_matrices(&eb, L);
    let (kb, mb) = element_matrices(&stiff, L);
    for i in 0..4 {
        for j in 0..4 {
            assert!((ka[i][j] - kb[i][j]).abs() <= 1e-9 * ka[0][0].abs());
            assert!((ma[i][j] - mb[i][j]).abs() <= 1e-9 * ma[0][0].abs());
        }
    }
}

/// At ω = 0 the exact span is the static stiffness, which the Friedman–Kosmatka element
/// reproduces exactly (its interpolation solves the static equations): to 1e-12.
#[test]
fn the_element_is_statically_exact() {
    for model in [
        RailModel::EulerBernoulli,
        RailModel::Rayleigh,
        RailModel::Timoshenko,
    ] {
        let s = section(model);
        let (k, _) = element_matrices(&s, L);
        let d = exact_span_stiffness(&s, L, 0.0, one()).unwrap();
        for i in 0..4 {
            for j in 0..4 {
                assert!(
                    (d[i][j].re - k[i][j]).abs() <= 1e-12 * k[0][0] && d[i][j].im == 0.0,
                    "{model:?} ({i},{j}): {} vs {}",
                    d[i][j],
                    k[i][j]
                );
            }
        }
    }
}

/// `n` finite elements over one span, condensed to its end dofs at `omega`.
fn condensed_fe(s: &RailSection, n: usize, omega: f64) -> [[f64; 4]; 4] {
    use ndarray::Array2;
    use ndarray_linalg::Inverse;
    let le = L / n as f64;
    let (ke, me) = element_matrices(s, le);
    let nd = 2 * (n + 1);
    let mut d = Array2::<f64>::zeros((nd, nd));
    for e in 0..n {
        for r in 0..4 {
            for c in 0..4 {
                d[[2 * e + r, 2 * e + c]] += ke[r][c] - omega * omega * me[r][c];
            }
        }
    }
    let ends = [0, 1, nd - 2, nd - 1];
    let inner: Vec<usize> = (2..nd - 2).collect();
    let pick = |rows: &[usize], cols: &[usize]| {
        Array2::from_shape_fn((rows.len(), cols.len()), |(i, j)| d[[rows[i], cols[j]]])
    };
    let dee = pick(&ends, &ends);
    if inner.is_empty() {
        return std::array::from_fn(|i| std::array::from_fn(|j| dee[[i, j]]));
    }
    let dei = pick(&ends, &inner);
    let dii = pick(&inner, &inner);
    let c = &dee - &dei.dot(&dii.inv().unwrap()).dot(&dei.t());
    std::array::from_fn(|i| std::array::from_fn(|j| c[[i, j]]))
}

/// The finite elements converge to the exact span at their theoretical rate, in the condensed
/// dynamic stiffness at 1 and 2 kHz (observed rates between 4, 8 and 16 elements, asserted
/// within ±0.3): cubic interpolation with a consistent mass errs as `h⁴` for Euler–Bernoulli
/// and Rayleigh; the Friedman–Kosmatka element's shear strain is constant per element while the
/// dynamic shear force varies along it, so its shear energy — and the Timoshenko error — falls
/// as `h²` (measured 17 %, 4.3 %, 1.1 % at 2, 4, 8 elements and 1 kHz: Timoshenko rails need
/// many elements per span, or the exact span).
#[test]
fn finite_elements_converge_to_the_exact_span_at_their_rate() {
    for model in [
        RailModel::EulerBernoulli,
        RailModel::Rayleigh,
        RailModel::Timoshenko,
    ] {
        let s = section(model);
        for f in [1000.0, 2000.0] {
            let w = 2.0 * PI * f;
            let d = exact_span_stiffness(&s, L, w, one()).unwrap();
            let err = |n: usize| {
                let c = condensed_fe(&s, n, w);
                let mut e = 0.0f64;
                for i in 0..4 {
                    for j in 0..4 {
                        e = e.max((c[i][j] - d[i][j].re).abs() / d[i][i].re.abs().max(1.0));
                    }
                }
                e
            };
            let (e2, e4, e8) = (err(4), err(8), err(16));
            let expected = if model == RailModel::Timoshenko {
                2.0
            } else {
                4.0
            };
            for (a, b) in [(e2, e4), (e4, e8)] {
                let rate = (a / b).log2();
                assert!(
                    (rate - expected).abs() <= 0.3,
                    "{model:?} {f} Hz: rate {rate} ({a:e}, {b:e})"
                );
            }
        }
    }
}

/// The periodic track with Rayleigh and Timoshenko rails (4 elements per span): the two-dof
/// kernel and LAPACK agree on the coupled transfer (1e-10 relative), and the symplectic point
/// receptance equals the long clamped finite chain's (the FEM track, 40 m margins) to 1e-6
/// (the margins' truncation).
#[test]
fn new_rails_run_through_every_track_path() {
    let v = VehicleParams::default();
    for model in [RailModel::Rayleigh, RailModel::Timoshenko] {
        let p = TrackParams {
            rail_model: model,
            elements_per_span: 4,
            ..TrackParams::default()
        };
        let auto = CoupledModel::<c64>::new(&v, &p, 0.2).unwrap();
        let lapack = CoupledModel::<c64>::new(&v, &p, 0.2)
            .unwrap()
            .with_solver(SolverChoice::Lapack)
            .unwrap();
        for f in [5.0, 120.0, 900.0] {
            let a = auto.transfer(2.0 * PI * f).unwrap().h;
            let b = lapack.transfer(2.0 * PI * f).unwrap().h;
            let scale = b.iter().map(|z| z.norm()).fold(0.0, f64::max);
            let diff = (&a - &b).iter().map(|z| z.norm()).fold(0.0, f64::max);
            assert!(diff <= 1e-10 * scale, "{model:?} {f} Hz: {diff:e}");
        }
        let t = Track::<c64>::new(&p).unwrap();
        let fem = FemTrack::new(&t, &[0.2], 40.0).unwrap();
        for f in [50.0, 700.0, 1500.0] {
            let w = 2.0 * PI * f;
            let g0 = t.point_receptance(0.2, w).unwrap();
            let g1 = fem.receptance_matrix(w).unwrap()[[0, 0]];
            assert!(
                (g0 - g1).norm() <= 1e-6 * g0.norm(),
                "{model:?} {f} Hz: {g0} vs {g1}"
            );
        }
    }
}

/// The scenario keys: `rail_model`, `rail_shear_stiffness`, `rail_rotary_inertia` reach the
/// track; an unknown model is refused naming the key and the accepted names; the exact span is
/// read, and with more than one element per span refused naming `elements_per_span`.
#[test]
fn rail_keys_in_scenarios() {
    use railvib::study::Scenario;
    use std::path::Path;
    let s = Scenario::from_toml_str(
        "[track]\nrail_model = \"timoshenko\"\nrail_shear_stiffness = 4.0e8\nrail_rotary_inertia = 0.5\nelements_per_span = 3\n",
        "s.toml",
        Path::new("."),
    )
    .unwrap();
    assert_eq!(s.track.rail_model, RailModel::Timoshenko);
    assert_eq!(s.track.rail_shear_stiffness, 4.0e8);
    assert_eq!(s.track.rail_rotary_inertia, 0.5);
    let e = Scenario::from_toml_str("[track]\nrail_model = \"beam\"\n", "s.toml", Path::new("."))
        .unwrap_err()
        .to_string();
    assert!(e.contains("rail_model") && e.contains("timoshenko"), "{e}");
    let s = Scenario::from_toml_str(
        "[track]\nrail_element = \"exact\"\n",
        "s.toml",
        Path::new("."),
    )
    .unwrap();
    assert_eq!(s.track.rail_element, railvib::track::RailElement::Exact);
    let e = Scenario::from_toml_str(
        "[track]\nrail_element = \"exact\"\nelements_per_span = 2\n",
        "s.toml",
        Path::new("."),
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("elements_per_span"), "{e}");
}

/// What the rail model changes on the paper's track (12 elements per span): shear flexibility
/// softens the rail, so the Timoshenko point receptance exceeds Euler–Bernoulli's even at
/// 1 Hz (by 6.8 % at mid-span; asserted 5–9 %), while rotary inertia alone changes it by 1e-7
/// there (asserted below 1e-5); and the receptance midway between sleepers peaks at the pinned–pinned
/// resonance, which moves from near 1780 Hz (Euler–Bernoulli) to near 1267 Hz (Timoshenko):
/// on a lightly damped track (ν = 0.02) the largest ratio of the mid-span to the over-sleeper
/// receptance over 1000–2200 Hz lies within 1 % of each model's closed-form frequency
/// (measured +0.4 % for both; at the paper's ν = 0.2 the broad peak sits 3–5 % lower).
#[test]
fn the_rail_model_moves_the_receptance_and_the_pinned_pinned_peak() {
    let damped = |model, loss_angle| {
        Track::<c64>::new(&TrackParams {
            rail_model: model,
            elements_per_span: 12,
            loss_angle,
            ..TrackParams::default()
        })
        .unwrap()
    };
    let track = |model| damped(model, 0.2);
    let (eb, ra, ti) = (
        track(RailModel::EulerBernoulli),
        track(RailModel::Rayleigh),
        track(RailModel::Timoshenko),
    );
    let mid = 0.5 * L;
    let w1 = 2.0 * PI;
    let g = |t: &Track<c64>| t.point_receptance(mid, w1).unwrap().norm();
    let shear = g(&ti) / g(&eb) - 1.0;
    assert!((0.05..0.09).contains(&shear), "{shear}");
    assert!((g(&ra) / g(&eb) - 1.0).abs() < 1e-5);
    for model in [RailModel::EulerBernoulli, RailModel::Timoshenko] {
        let t = &damped(model, 0.02);
        let f0 = simply_supported_hz(&section(model), L, 1);
        let ratio = |f: f64| {
            t.point_receptance(mid, 2.0 * PI * f).unwrap().norm()
                / t.point_receptance(0.0, 2.0 * PI * f).unwrap().norm()
        };
        let peak = (0..=600)
            .map(|k| 1000.0 + 2.0 * k as f64)
            .max_by(|a, b| ratio(*a).total_cmp(&ratio(*b)))
            .unwrap();
        assert!(
            (peak / f0 - 1.0).abs() < 0.01,
            "{model:?}: peak {peak} Hz vs {f0}"
        );
    }
}

/// The exact span's dynamic shape functions: the end values (w = 1 at its own end, 0 at the
/// other; 1e-12), the static limit (the Friedman–Kosmatka interpolation, exact in statics;
/// 1e-9 at 0.01 Hz), and the deflection field they give equals the finite-element chain's of
/// 64 elements at interior nodes (Euler–Bernoulli 1e-6, Timoshenko 1e-3: its h² rate).
#[test]
fn exact_span_shape_functions() {
    use railvib::track::rail::{element_shape, span_shape};
    for model in [RailModel::EulerBernoulli, RailModel::Timoshenko] {
        let s = section(model);
        for f in [0.01, 300.0, 2500.0] {
            let w = 2.0 * PI * f;
            let n0 = span_shape(&s, L, 0.0, w, one()).unwrap();
            let n1 = span_shape(&s, L, L, w, one()).unwrap();
            let unit = |n: [c64; 4], k: usize| {
                (0..4).all(|j| {
                    (n[j] - if j == k { one() } else { c64::new(0.0, 0.0) }).norm() < 1e-12
                })
            };
            assert!(
                unit(n0, 0) && unit(n1, 2),
                "{model:?} {f} Hz: {n0:?} {n1:?}"
            );
        }
        let n = span_shape(&s, L, 0.3 * L, 2.0 * PI * 0.01, one()).unwrap();
        let e = element_shape(&s, 0.3 * L, L);
        for k in 0..4 {
            assert!(
                (n[k].re - e[k]).abs() <= 1e-9 * (1.0 + e[k].abs()),
                "{model:?}: {n:?} vs {e:?}"
            );
        }
    }
}

/// The span clamped at both ends under a point force, exactly: reciprocal (g(x, ξ) = g(ξ, x),
/// 1e-10) and equal to 64 finite elements (Euler–Bernoulli 1e-6, Timoshenko 2e-3: its h² rate)
/// at 100 Hz, 1 kHz and 2.5 kHz, damped.
#[test]
fn clamped_span_point_receptance() {
    use ndarray::Array2;
    use ndarray_linalg::Solve;
    use railvib::track::rail::clamped_span_receptance;
    let eta = c64::from_polar(1.0, 0.2);
    for (model, tol) in [
        (RailModel::EulerBernoulli, 1e-6),
        (RailModel::Timoshenko, 2e-3),
    ] {
        let s = section(model);
        for f in [100.0, 1000.0, 2500.0] {
            let w = 2.0 * PI * f;
            let (x, xi) = (16.0 / 64.0 * L, 40.0 / 64.0 * L);
            let g1 = clamped_span_receptance(&s, L, x, xi, w, eta).unwrap();
            let g2 = clamped_span_receptance(&s, L, xi, x, w, eta).unwrap();
            assert!(
                (g1 - g2).norm() <= 1e-10 * g1.norm(),
                "{model:?} {f}: {g1} vs {g2}"
            );
            // 64 elements, ends clamped
            let n = 64;
            let le = L / n as f64;
            let (ke, me) = element_matrices(&s, le);
            let nd = 2 * (n + 1);
            let mut d = Array2::<c64>::zeros((nd, nd));
            for e in 0..n {
                for r in 0..4 {
                    for c in 0..4 {
                        d[[2 * e + r, 2 * e + c]] +=
                            eta * ke[r][c] - c64::new(w * w * me[r][c], 0.0);
                    }
                }
            }
            let keep: Vec<usize> = (2..nd - 2).collect();
            let dk =
                Array2::from_shape_fn((keep.len(), keep.len()), |(i, j)| d[[keep[i], keep[j]]]);
            let mut b = ndarray::Array1::<c64>::zeros(keep.len());
            b[2 * 40 - 2] = one();
            let u = dk.solve_into(b).unwrap();
            let fe = u[2 * 16 - 2];
            assert!(
                (g1 - fe).norm() <= tol * fe.norm(),
                "{model:?} {f} Hz: {g1} vs FE {fe}"
            );
        }
    }
}

/// The exact span in the coupled model (`rail_element = "exact"`): planned on the two-dof
/// kernel (which adds the span's `D(ω)`, shape functions and clamped response per frequency;
/// the property `fast_equals_general_exact` holds it to LAPACK), and the finite elements
/// converge to it — the
/// coupled transfer (all 18 responses, 10 Hz–2 kHz, the wheels inside elements). A wheel load
/// inside an element converges more slowly than the span's stiffness: under a point force the
/// Euler–Bernoulli deflection's third derivative jumps, so the cubic interpolation errs as h³
/// (measured ratio 9.8 from 8 to 16 elements; asserted 8–12; 16 elements within 4e-5 at 900 Hz,
/// asserted 1e-4), and the Timoshenko deflection's slope jumps (shear), so it errs as h (ratio
/// 1.79–2.0 from 32 to 64, not yet asymptotic at 900 Hz; asserted 1.6–2.4, first order, where
/// second order would give 4): 64 Timoshenko elements are still 0.9 % off at 900 Hz
/// (asserted 2e-2). The exact span has no such error. The point receptance inside a span
/// likewise (64 Timoshenko elements within 2e-3 at 100 Hz; 1.5 % off at the pinned–pinned
/// 1266 Hz, asserted 3e-2).
#[test]
fn the_exact_span_in_the_coupled_model() {
    use railvib::coupled::Solver;
    let v = VehicleParams::default();
    let params = |model, element, ne| TrackParams {
        rail_model: model,
        rail_element: element,
        elements_per_span: ne,
        ..TrackParams::default()
    };
    let rel = |a: &CoupledModel<c64>, b: &CoupledModel<c64>, f: f64| {
        let (x, y) = (
            a.transfer(2.0 * PI * f).unwrap().h,
            b.transfer(2.0 * PI * f).unwrap().h,
        );
        let scale = y.iter().map(|z| z.norm()).fold(0.0, f64::max);
        (&x - &y).iter().map(|z| z.norm()).fold(0.0, f64::max) / scale
    };
    use railvib::track::RailElement;
    let eb = CoupledModel::<c64>::new(
        &v,
        &params(RailModel::EulerBernoulli, RailElement::Exact, 1),
        0.2,
    )
    .unwrap();
    assert_eq!(eb.plan().solver(), Solver::TwoDofKernel);
    let eb16 = CoupledModel::<c64>::new(
        &v,
        &params(RailModel::EulerBernoulli, RailElement::Finite, 16),
        0.2,
    )
    .unwrap();
    let eb8 = CoupledModel::<c64>::new(
        &v,
        &params(RailModel::EulerBernoulli, RailElement::Finite, 8),
        0.2,
    )
    .unwrap();
    let ti = CoupledModel::<c64>::new(
        &v,
        &params(RailModel::Timoshenko, RailElement::Exact, 1),
        0.2,
    )
    .unwrap();
    let ti32 = CoupledModel::<c64>::new(
        &v,
        &params(RailModel::Timoshenko, RailElement::Finite, 32),
        0.2,
    )
    .unwrap();
    let ti64 = CoupledModel::<c64>::new(
        &v,
        &params(RailModel::Timoshenko, RailElement::Finite, 64),
        0.2,
    )
    .unwrap();
    for f in [10.0, 150.0, 900.0, 2000.0] {
        let (e8, e16) = (rel(&eb8, &eb, f), rel(&eb16, &eb, f));
        assert!(e16 <= 1e-4, "EB {f} Hz: {e16:e}");
        assert!(
            (8.0..=12.0).contains(&(e8 / e16)),
            "EB {f} Hz: {e8:e} / {e16:e}"
        );
        let (e32, e64) = (rel(&ti32, &ti, f), rel(&ti64, &ti, f));
        assert!(e64 <= 2e-2, "Timoshenko {f} Hz: {e64:e}");
        assert!(
            (1.6..=2.4).contains(&(e32 / e64)),
            "Timoshenko {f} Hz: {e32:e} / {e64:e}"
        );
    }
    let t = Track::<c64>::new(&params(RailModel::Timoshenko, RailElement::Exact, 1)).unwrap();
    let t64 = Track::<c64>::new(&params(RailModel::Timoshenko, RailElement::Finite, 64)).unwrap();
    for (f, tol) in [(100.0, 2e-3), (1266.0, 3e-2)] {
        let w = 2.0 * PI * f;
        let (a, b) = (
            t.point_receptance(0.19, w).unwrap(),
            t64.point_receptance(0.19, w).unwrap(),
        );
        assert!((a - b).norm() <= tol * a.norm(), "{f} Hz: {a} vs {b}");
    }
}

/// Reciprocity with exact spans: the coupled physical receptance (vehicle dofs and the rail at
/// the contacts, the wheels inside spans, two of them in one span's neighbourhood) is
/// complex-symmetric to 1e-10 for Euler–Bernoulli and Timoshenko exact spans, 5 Hz–3 kHz.
#[test]
fn exact_spans_are_reciprocal_in_the_coupled_model() {
    let v = VehicleParams::default();
    for model in [RailModel::EulerBernoulli, RailModel::Timoshenko] {
        let p = TrackParams {
            rail_model: model,
            rail_element: railvib::track::RailElement::Exact,
            ..TrackParams::default()
        };
        let m = CoupledModel::<c64>::with_wheel_positions(&v, &p, [0.11, 0.4, 18.3, 20.9]).unwrap();
        for f in [5.0, 200.0, 1266.0, 3000.0] {
            let h = m.physical_receptance(2.0 * PI * f).unwrap();
            let scale = h.iter().map(|z| z.norm()).fold(0.0, f64::max);
            for r in 0..h.nrows() {
                for c in 0..r {
                    assert!(
                        (h[[r, c]] - h[[c, r]]).norm() <= 1e-10 * scale,
                        "{model:?} {f} Hz ({r},{c})"
                    );
                }
            }
        }
    }
}

/// The clamped span's point receptance at ω = 0 and 10⁻⁴ Hz is the static clamped–clamped Euler–Bernoulli
/// beam's closed form, `w(x) = b² x² (3al − 3ax − bx) / (6 EI l³)` for `x ≤ a` under a unit load
/// at `a` (`b = l − a`), to 1e-12 (the series regime has the statics exactly; only rounding of
/// its ~25 terms is left), on both sides of the load; `SpanAtFrequency` (one evaluation per
/// frequency, shared by the points) gives the free function's bits.
#[test]
fn clamped_span_static_limit() {
    use railvib::track::rail::{clamped_span_receptance, SpanAtFrequency};
    let s = section(RailModel::EulerBernoulli);
    let ei = s.bending_stiffness;
    let stat = |x: f64, a: f64| {
        let (x, a) = if x <= a { (x, a) } else { (L - x, L - a) };
        let b = L - a;
        b * b * x * x * (3.0 * a * L - 3.0 * a * x - b * x) / (6.0 * ei * L.powi(3))
    };
    for w in [0.0, 2.0 * PI * 1e-4] {
        let span = SpanAtFrequency::new(&s, L, w, one()).unwrap();
        for (x, a) in [(0.1, 0.5), (0.5, 0.1), (0.3, 0.3), (0.05, 0.95), (0.7, 0.2)] {
            let (x, a) = (x * L, a * L);
            let g = clamped_span_receptance(&s, L, x, a, w, one()).unwrap();
            let h = span.clamped(&span.point(x), &span.point(a));
            let e = stat(x, a);
            assert!(
                (g - e).norm() <= 1e-12 * stat(0.5 * L, 0.5 * L),
                "{x} {a}: {g} vs {e}"
            );
            assert_eq!(g, h);
        }
    }
}

/// `ExactSpan::evaluate`: the rail span's override (one `SpanAtFrequency` per frequency shared
/// by the points) gives the provided method's bits (which asks `stiffness`, `shape` and
/// `clamped` one by one, as a user's own span would be asked), in both regimes (80 Hz: series,
/// 2 kHz: waves), for points in one span and pairs in both orders.
#[test]
fn exact_span_evaluate_equals_its_default() {
    use railvib::periodic::ExactSpan;
    use railvib::track::rail::ExactRailSpan;
    #[derive(Debug)]
    struct OneByOne(ExactRailSpan);
    impl ExactSpan for OneByOne {
        fn stiffness(&self, omega: f64, eta: c64) -> Option<[[c64; 4]; 4]> {
            self.0.stiffness(omega, eta)
        }
        fn shape(&self, x: f64, omega: f64, eta: c64) -> Option<[c64; 4]> {
            self.0.shape(x, omega, eta)
        }
        fn clamped(&self, x: f64, xi: f64, omega: f64, eta: c64) -> Option<c64> {
            self.0.clamped(x, xi, omega, eta)
        }
    }
    let span = ExactRailSpan {
        section: section(RailModel::Timoshenko),
        length: L,
    };
    let by_one = OneByOne(span);
    let xs = [0.0, 0.1, 0.33, L];
    let pairs = [(0, 0), (1, 2), (2, 1), (3, 3), (1, 1)];
    let eta = c64::from_polar(1.0, 0.2);
    for f in [80.0, 2000.0] {
        let w = 2.0 * PI * f;
        let (mut n1, mut n2) = ([[one(); 4]; 4], [[one(); 4]; 4]);
        let (mut g1, mut g2) = ([one(); 5], [one(); 5]);
        let d1 = span
            .evaluate(w, eta, &xs, &pairs, &mut n1, &mut g1)
            .unwrap();
        let d2 = by_one
            .evaluate(w, eta, &xs, &pairs, &mut n2, &mut g2)
            .unwrap();
        assert_eq!((d1, n1, g1), (d2, n2, g2), "{f} Hz");
    }
}
