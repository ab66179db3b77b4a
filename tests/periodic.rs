//! The generic periodic layer against closed forms (mass–spring chains) and the finite chain.
use crate::common;
use common::{c64_of, crel, Tol};
use ndarray::{array, Array1};
use railvib::periodic::{FiniteChain, Partition, PeriodicCell};
use railvib::scalar::re;
use railvib::{c64, Error, Field};

// Tolerances of this file, (c64, c32), each with its reason.
/// Monatomic chain against its closed form: a few ulps of the 2×2 eigenproblem and 1×1 subspace.
const CLOSED_FORM: Tol = Tol {
    c64: 1e-10,
    c32: 2e-4,
};
/// ν = 0 against ν = 1e-6: the receptance moves by O(ν) ≈ 1e-6 between the two.
const SMALL_DAMPING_LIMIT: Tol = Tol {
    c64: 1e-5,
    c32: 1e-2,
};
/// Against a 2000-cell finite chain: end reflections ~e^{-32}, then rounding of the banded LU.
const FINITE_CHAIN: Tol = Tol {
    c64: 1e-9,
    c32: 1e-3,
};
/// `cell_response` against `receptance`: the same cell solved by two routes, a few ulps.
const CELL_RESPONSE: Tol = Tol {
    c64: 1e-12,
    c32: 1e-5,
};
/// Propagation against a 12 000-cell finite chain: reflections ~e^{-55}, rounding of the LU.
const PROPAGATION: Tol = Tol {
    c64: 1e-9,
    c32: 1e-3,
};

/// Monatomic chain: masses m at the interfaces, springs k between; one cell = one spring with
/// half a mass at each end.
fn monatomic<A: Field>(k: f64, m: f64, nu: f64) -> PeriodicCell<A> {
    let kk = array![[k, -k], [-k, k]].mapv(re::<A>);
    let mm = array![[m / 2.0, 0.0], [0.0, m / 2.0]].mapv(re::<A>);
    let part = Partition {
        left: vec![0],
        right: vec![1],
        interior: vec![],
    };
    PeriodicCell::new(kk, mm, re::<A>(nu), part).unwrap()
}

/// Closed form: μ + 1/μ = 2 − ω² m / k̃, k̃ = e^{iν} k; the point receptance at a node is
/// G = μ / (k̃ (1 − μ²)) with |μ| < 1 (or, at ν = 0 in the pass band, μ = e^{−iκ}, the wave
/// that carries power away).
fn closed_form(k: f64, m: f64, nu: f64, omega: f64) -> (c64, c64) {
    let kt = c64::from_polar(k, nu);
    let b = c64::new(2.0, 0.0) - omega * omega * m / kt;
    let disc = (b * b - 4.0).sqrt();
    let (r1, r2) = ((b + disc) / 2.0, (b - disc) / 2.0);
    let mu = if (r1.norm() - r2.norm()).abs() > 1e-12 {
        if r1.norm() < r2.norm() {
            r1
        } else {
            r2
        }
    } else {
        // pass band, undamped: e^{-iκ} has negative imaginary part
        if r1.im < 0.0 {
            r1
        } else {
            r2
        }
    };
    (mu, mu / (kt * (1.0 - mu * mu)))
}

fn monatomic_matches_closed_form<A: Field>() {
    // c64: a few ulps of the 2×2 eigenproblem and the 1×1 subspace; c32: same in f32.
    let t = CLOSED_FORM.of::<A>();
    let (k, m): (f64, f64) = (2.0e6, 50.0);
    let cutoff = 2.0 * (k / m).sqrt();
    for &nu in &[0.0, 0.01, 0.2] {
        for &frac in &[0.05, 0.3, 0.7, 0.95, 1.3, 3.0] {
            let omega = frac * cutoff;
            let cell = monatomic::<A>(k, m, nu);
            let chain = cell.solve(re::<A>(omega)).unwrap();
            let (mu, g) = closed_form(k, m, nu, omega);
            let got_mu = c64_of(chain.waves().unwrap().mu()[0]);
            assert!(
                crel(got_mu, mu) < t,
                "nu={nu} w={omega}: mu {got_mu} vs {mu}"
            );
            let p = chain.prepare(&cell.point(0, array![re::<A>(1.0), re::<A>(0.0)].view()));
            let got = c64_of(chain.receptance(&p, &p));
            assert!(crel(got, g) < t, "nu={nu} w={omega}: G {got} vs {g}");
            // two cells away: G μ²
            let q = chain.prepare(&cell.point(2, array![re::<A>(1.0), re::<A>(0.0)].view()));
            let got2 = c64_of(chain.receptance(&q, &p));
            assert!(
                crel(got2, g * mu * mu) < 10.0 * t,
                "propagated: {got2} vs {}",
                g * mu * mu
            );
            let got3 = c64_of(chain.receptance(&p, &q));
            assert!(crel(got3, g * mu * mu) < 10.0 * t, "reciprocal: {got3}");
        }
    }
}
both!(monatomic_matches_closed_form);

/// ν = 0 in the pass band: the power-flow choice equals the limit of small damping.
fn undamped_choice_is_small_damping_limit<A: Field>() {
    let t = SMALL_DAMPING_LIMIT.of::<A>();
    let (k, m): (f64, f64) = (2.0e6, 50.0);
    let omega = 0.5 * 2.0 * (k / m).sqrt();
    let g0 = {
        let cell = monatomic::<A>(k, m, 0.0);
        let ch = cell.solve(re::<A>(omega)).unwrap();
        let p = ch.prepare(&cell.point(0, array![re::<A>(1.0), re::<A>(0.0)].view()));
        c64_of(ch.receptance(&p, &p))
    };
    let g1 = {
        let cell = monatomic::<A>(k, m, 1e-6);
        let ch = cell.solve(re::<A>(omega)).unwrap();
        assert!(c64_of(ch.waves().unwrap().mu()[0]).norm() < 1.0);
        let p = ch.prepare(&cell.point(0, array![re::<A>(1.0), re::<A>(0.0)].view()));
        c64_of(ch.receptance(&p, &p))
    };
    assert!(crel(g0, g1) < t, "{g0} vs {g1}");
    // power flows into the chain: Re(iω conj(G)) ... i.e. Im(G) < 0
    assert!(g0.im < 0.0);
}
both!(undamped_choice_is_small_damping_limit);

/// A cell with an interior dof (two springs, a full mass inside): the doc example, checked
/// against the long finite chain.
fn interior_dofs_against_finite_chain<A: Field>() {
    // At ω = 50 rad/s the wave decays by only ~e^{-0.016} per cell (ν = 0.1): 1000 cells to
    // each side make the end reflections ~e^{-32}; what remains is rounding.
    let t = FINITE_CHAIN.of::<A>();
    let (k, m) = (1.0e6, 10.0);
    let kk = array![[k, -k, 0.0], [-k, 2.0 * k, -k], [0.0, -k, k]].mapv(re::<A>);
    let mm = array![[m / 2.0, 0.0, 0.0], [0.0, m, 0.0], [0.0, 0.0, m / 2.0]].mapv(re::<A>);
    let part = Partition {
        left: vec![0],
        right: vec![2],
        interior: vec![1],
    };
    let cell = PeriodicCell::<A>::new(kk, mm, re::<A>(0.1), part).unwrap();
    let fin = FiniteChain::new(cell.clone(), -1000, 2000).unwrap();
    for &omega in &[50.0, 300.0, 600.0] {
        let inf = cell.solve(re::<A>(omega)).unwrap();
        let fs = fin.solve(re::<A>(omega)).unwrap();
        let shapes = [
            array![1.0, 0.0, 0.0],
            array![0.0, 1.0, 0.0],
            array![0.3, 0.5, 0.2],
        ];
        for (ca, sa) in [(0_i64, &shapes[1]), (3, &shapes[2]), (-2, &shapes[0])] {
            for (cb, sb) in [(0_i64, &shapes[2]), (1, &shapes[1])] {
                let pa = cell.point(ca, sa.mapv(re::<A>).view());
                let pb = cell.point(cb, sb.mapv(re::<A>).view());
                let gi = c64_of(inf.receptance(&inf.prepare(&pa), &inf.prepare(&pb)));
                let gf = c64_of(fs.receptance(&pa, &pb).unwrap());
                assert!(crel(gi, gf) < t, "w={omega} ({ca},{cb}): {gi} vs {gf}");
            }
        }
    }
}
both!(interior_dofs_against_finite_chain);

#[test]
fn bad_input_is_a_typed_error() {
    let k = array![[1.0, -1.0], [-1.0, 1.0]];
    let m = array![[1.0, 0.0], [0.0, 1.0]];
    let ok = Partition {
        left: vec![0],
        right: vec![1],
        interior: vec![],
    };
    let cell = |k: ndarray::Array2<f64>, m, nu, p| PeriodicCell::<c64>::new(k, m, nu, p);
    // non-symmetric
    let ns = array![[1.0, -1.0], [-0.5, 1.0]];
    assert!(matches!(
        cell(ns, m.clone(), 0.1, ok.clone()),
        Err(Error::InvalidInput { name: "K", .. })
    ));
    // non-square
    let rect = ndarray::Array2::<f64>::zeros((2, 3));
    assert!(matches!(
        cell(rect, m.clone(), 0.1, ok.clone()),
        Err(Error::InvalidInput { .. })
    ));
    // NaN
    let nan = array![[f64::NAN, -1.0], [-1.0, 1.0]];
    assert!(matches!(
        cell(nan, m.clone(), 0.1, ok.clone()),
        Err(Error::InvalidInput { .. })
    ));
    // partition not covering / duplicate / unequal faces
    let bad = Partition {
        left: vec![0],
        right: vec![0],
        interior: vec![],
    };
    assert!(matches!(
        cell(k.clone(), m.clone(), 0.1, bad),
        Err(Error::InvalidInput {
            name: "partition",
            ..
        })
    ));
    let bad = Partition {
        left: vec![0, 1],
        right: vec![],
        interior: vec![],
    };
    assert!(matches!(
        cell(k.clone(), m.clone(), 0.1, bad),
        Err(Error::InvalidInput {
            name: "partition",
            ..
        })
    ));
    // ν out of range
    for nu in [-0.1, 1.6, f64::NAN] {
        match cell(k.clone(), m.clone(), nu, ok.clone()) {
            Err(Error::InvalidParameter { name: "nu", .. }) => {}
            other => panic!("nu = {nu}: {other:?}"),
        }
    }
    // ω < 0
    let c = cell(k, m, 0.1, ok).unwrap();
    assert!(matches!(
        c.solve(-1.0),
        Err(Error::InvalidParameter { name: "omega", .. })
    ));
    let msg = c.solve(-1.0).unwrap_err().to_string();
    assert!(msg.contains("omega") && msg.contains("-1"), "{msg}");
    let _ = Array1::<f64>::zeros(1);
}

/// Eq. 15 in physical form: the displacement of interface k under a load (propagated by
/// `T_a`, `T_b` from the loaded cell) equals that interface's displacement in a long clamped
/// finite chain assembled directly (no waves), and `cell_response` observed through a shape
/// equals the receptance to that shape (same cell and other cells; the two compute the interior
/// by different routes: `−D_ii⁻¹ D_if u_f` against the condensed load).
/// c64: at ω = 300 rad/s, ν = 0.05 the wave decays by ~e^{-0.0046} per cell, so 6000 cells to
/// each side make the end reflections ~e^{-55}; the banded solve of 12 000 unknowns is
/// backward stable: 1e-9. c32: 1e-3 (the chain's sum of 12 000 cells in f32).
fn propagation_and_cell_response<A: Field>() {
    let t = CELL_RESPONSE.of::<A>();
    let t_chain = PROPAGATION.of::<A>();
    let (k, m) = (1.0e6, 10.0);
    let kk = array![[k, -k, 0.0], [-k, 2.0 * k, -k], [0.0, -k, k]].mapv(re::<A>);
    let mm = array![[m / 2.0, 0.0, 0.0], [0.0, m, 0.0], [0.0, 0.0, m / 2.0]].mapv(re::<A>);
    let part = Partition {
        left: vec![0],
        right: vec![2],
        interior: vec![1],
    };
    let cell = PeriodicCell::<A>::new(kk, mm, re::<A>(0.05), part).unwrap();
    let omega = 300.0;
    let ch = cell.solve(re::<A>(omega)).unwrap();
    let shape_load = array![re::<A>(0.2), re::<A>(0.7), re::<A>(0.1)];
    let load = ch.prepare(&cell.point(0, shape_load.view()));
    let fin = FiniteChain::new(cell.clone(), -6000, 12000).unwrap();
    let fs = fin.solve(re::<A>(omega)).unwrap();
    let u_fin = fs.response(&cell.point(0, shape_load.view())).unwrap();
    for kidx in [-3_i64, -1, 0, 1, 2, 5, 40] {
        let u = c64_of(ch.interface_displacement(&load, kidx)[0]);
        // interface k is dof 0 (the left face) of cell k
        let at = cell.point(
            kidx,
            array![re::<A>(1.0), re::<A>(0.0), re::<A>(0.0)].view(),
        );
        let g = c64_of(fs.observe(&u_fin, &at).unwrap());
        assert!(
            crel(u, g) < t_chain,
            "interface {kidx}: {u} vs finite chain {g}"
        );
    }
    let shape = array![0.3, 0.5, 0.2];
    for c in [0_i64, 2, -2] {
        let u = cell.unpermute(&ch.cell_response(c, &load));
        let via_shape: railvib::c64 = u
            .iter()
            .zip(shape.iter())
            .map(|(a, s)| c64_of(*a) * *s)
            .sum();
        let obs = ch.prepare(&cell.point(c, shape.mapv(re::<A>).view()));
        let g = c64_of(ch.receptance(&obs, &load));
        assert!(crel(via_shape, g) < t, "cell {c}: {via_shape} vs {g}");
    }
}
both!(propagation_and_cell_response);

/// The cell reports what it was built with: interface and total dofs, the loss angle, and a
/// permutation that lists every dof once in the order [a, b, i].
#[test]
fn cell_accessors() {
    let (k, m) = (1.0e6, 10.0);
    let kk = array![[k, -k, 0.0], [-k, 2.0 * k, -k], [0.0, -k, k]];
    let mm = array![[m / 2.0, 0.0, 0.0], [0.0, m, 0.0], [0.0, 0.0, m / 2.0]];
    let part = Partition {
        left: vec![0],
        right: vec![2],
        interior: vec![1],
    };
    let cell = PeriodicCell::<c64>::new(kk, mm, 0.125, part).unwrap();
    assert_eq!(cell.interface_dofs(), 1);
    assert_eq!(cell.dofs(), 3);
    assert_eq!(cell.loss_angle(), 0.125);
    assert_eq!(cell.perm(), &[0, 2, 1]);
}

/// The wave basis of the paper's track cell: it reports its frequency, its right-going
/// constants in the order of increasing |μ| (undamped in the pass band of Fig. 4 the evanescent
/// wave first, then the propagating one with |μ| = 1), and its scaled transfer matrix is
/// `diag(I, I/κ) S diag(I, κ I)` with κ = ‖K_ab‖_F / n.
#[test]
fn waves_report_order_and_scaling() {
    let p = railvib::track::TrackParams::default().with_loss_angle(0.0);
    let track = railvib::track::Track::<c64>::new(&p).unwrap();
    let omega = 2.0 * std::f64::consts::PI * 55.0;
    let w = track.cell().waves(omega).unwrap();
    assert_eq!(w.omega(), omega);
    let m: Vec<f64> = w.mu().iter().map(|z| z.norm()).collect();
    assert!(m[0] < 0.9 && (m[1] - 1.0).abs() < 1e-9, "{m:?}");
    let kab = w.condensed().kab();
    let n = kab.nrows() as f64;
    let kappa = kab.iter().map(|z| z.norm_sqr()).sum::<f64>().sqrt() / n;
    assert!((w.force_scale() - kappa).abs() <= 1e-14 * kappa);
    let (s, ss) = (w.transfer_matrix(), w.scaled_transfer_matrix());
    let nn = kab.nrows();
    for r in 0..2 * nn {
        for c in 0..2 * nn {
            let f = match (r < nn, c < nn) {
                (true, false) => kappa,
                (false, true) => 1.0 / kappa,
                _ => 1.0,
            };
            let e = s[[r, c]] * f;
            assert!(
                (ss[[r, c]] - e).norm() <= 1e-14 * e.norm().max(1e-300),
                "({r},{c})"
            );
        }
    }
}
