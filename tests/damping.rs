//! Viscous track damping: its definition, its agreement with the hysteretic model at the
//! reference frequency, the kernel against LAPACK and the symplectic track against the finite
//! FEM track under it, and its scenario keys.

use railvib::c64;
use railvib::coupled::{CoupledModel, SolverChoice, TrackModel};
use railvib::track::{Damping, Track, TrackParams};
use railvib::vehicle::VehicleParams;
use std::f64::consts::PI;

fn viscous(f_ref: f64) -> TrackParams {
    TrackParams {
        damping: Damping::Viscous,
        damping_reference_hz: f_ref,
        ..TrackParams::default()
    }
}

fn max_rel(a: &ndarray::Array2<c64>, b: &ndarray::Array2<c64>) -> f64 {
    let scale = a.iter().map(|z| z.norm()).fold(0.0, f64::max);
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).norm())
        .fold(0.0, f64::max)
        / scale
}

/// The cell's dynamic stiffness is `K cos ν + iω K sin ν / ω_ref − ω² M`, entry by entry, from
/// the track's own K and M (1e-15: one rounding per term).
#[test]
fn viscous_dynamic_stiffness_is_its_definition() {
    let p = viscous(30.0);
    let (k, m) = railvib::track::cell_matrices(&p);
    let cell = Track::<c64>::new(&p).unwrap().cell().clone();
    let perm = cell.perm().to_vec();
    let (nu, wref) = (p.loss_angle, 2.0 * PI * 30.0);
    for omega in [1.0, 188.0, 2000.0] {
        let d = cell.dynamic_stiffness(omega);
        for r in 0..perm.len() {
            for c in 0..perm.len() {
                let (kk, mm) = (k[[perm[r], perm[c]]], m[[perm[r], perm[c]]]);
                let want = c64::new(
                    kk * nu.cos() - omega * omega * mm,
                    omega * kk * nu.sin() / wref,
                );
                assert!(
                    (d[[r, c]] - want).norm()
                        <= 1e-15 * (kk.abs() + omega * omega * mm.abs()) + 1e-300
                );
            }
        }
    }
}

/// At the reference frequency the two damping models are the same system: the coupled
/// transfer matrices agree (both solvers) to rounding; an octave away they do not.
#[test]
fn viscous_equals_hysteretic_at_the_reference_frequency() {
    let v = VehicleParams::default();
    for f_ref in [50.0, 173.0] {
        let w = 2.0 * PI * f_ref;
        for choice in [SolverChoice::Auto, SolverChoice::Lapack] {
            let hyst = CoupledModel::<c64>::new(&v, &TrackParams::default(), 0.27)
                .unwrap()
                .with_solver(choice)
                .unwrap();
            let visc = CoupledModel::<c64>::new(&v, &viscous(f_ref), 0.27)
                .unwrap()
                .with_solver(choice)
                .unwrap();
            let (a, b) = (hyst.transfer(w).unwrap().h, visc.transfer(w).unwrap().h);
            assert!(
                max_rel(&a, &b) < 1e-12,
                "{f_ref} Hz {choice:?}: {}",
                max_rel(&a, &b)
            );
            let (a2, b2) = (
                hyst.transfer(2.0 * w).unwrap().h,
                visc.transfer(2.0 * w).unwrap().h,
            );
            assert!(
                max_rel(&a2, &b2) > 1e-3,
                "{f_ref} Hz: the models should differ an octave up"
            );
        }
    }
}

/// Under viscous damping the two-dof kernel equals the LAPACK path (1e-9 relative per row, as
/// the hysteretic property test), for 1, 2 and 4 elements per span, 0.5 Hz to 3 kHz.
#[test]
fn kernel_equals_lapack_under_viscous_damping() {
    let v = VehicleParams::default();
    for ne in [1, 2, 4] {
        let p = TrackParams {
            elements_per_span: ne,
            ..viscous(50.0)
        };
        let kernel = CoupledModel::<c64>::new(&v, &p, 0.13).unwrap();
        assert_eq!(
            kernel.plan().solver(),
            railvib::coupled::Solver::TwoDofKernel
        );
        let lapack = kernel.clone().with_solver(SolverChoice::Lapack).unwrap();
        for f in [0.5, 3.0, 40.0, 81.0, 300.0, 1000.0, 3000.0] {
            let w = 2.0 * PI * f;
            let (a, b) = (lapack.transfer(w).unwrap().h, kernel.transfer(w).unwrap().h);
            for r in 0..a.nrows() {
                let scale = a.row(r).iter().map(|z| z.norm()).fold(1e-300, f64::max);
                for c in 0..a.ncols() {
                    let d = (a[[r, c]] - b[[r, c]]).norm();
                    assert!(
                        d < 1e-9 * scale,
                        "ne {ne}, {f} Hz, row {r}: {d:e} of {scale:e}"
                    );
                }
            }
        }
    }
}

/// The symplectic (infinite) track against the finite clamped FEM track, both under viscous
/// damping, at the contacts: the rail receptance agrees with 40 m margins to rounding (the waves
/// the clamps reflect decay by e^{-40 m · Im k}; measured 1.3e-15–8.6e-15 at the five
/// frequencies; asserted 2e-14, about twice the largest).
#[test]
fn symplectic_equals_fem_under_viscous_damping() {
    let v = VehicleParams::default();
    let sym = CoupledModel::<c64>::new(&v, &viscous(50.0), 0.27).unwrap();
    let fem = sym
        .clone()
        .with_track_model(TrackModel::Fem { margin: 40.0 })
        .unwrap();
    for f in [2.0, 20.0, 81.0, 250.0, 900.0] {
        let w = 2.0 * PI * f;
        let (a, b) = (
            sym.rail_receptance(w).unwrap(),
            fem.rail_receptance(w).unwrap(),
        );
        assert!(max_rel(&a, &b) < 2e-14, "{f} Hz: {}", max_rel(&a, &b));
    }
}

/// The scenario keys: `damping = "viscous"` with `damping_reference_hz`; bad values name the
/// key and what is accepted; summary.json says which model ran.
#[test]
fn scenario_keys_for_damping() {
    let parse =
        |t: &str| railvib::study::Scenario::from_toml_str(t, "d.toml", std::path::Path::new("."));
    let s = parse(
        "[track]\ndamping = \"viscous\"\ndamping_reference_hz = 30.0\n[analysis]\npoints = 20\n",
    )
    .unwrap();
    assert_eq!(s.track.damping, Damping::Viscous);
    assert_eq!(s.track.damping_reference_hz, 30.0);
    assert_eq!(parse("").unwrap().track.damping, Damping::Hysteretic);
    let r = s.run::<c64>(false, &|_, _| {}).unwrap();
    let conv = r.summary_json()["conventions"]["track_damping"]
        .as_str()
        .unwrap()
        .to_string();
    assert!(conv.contains("viscous") && conv.contains("30 Hz"), "{conv}");
    assert_eq!(
        s.with("track.damping_reference_hz", 60.0)
            .unwrap()
            .track
            .damping_reference_hz,
        60.0
    );
    for (text, key, accepted) in [
        (
            "[track]\ndamping = \"coulomb\"\n",
            "track.damping",
            "viscous",
        ),
        (
            "[track]\ndamping_reference_hz = 0.0\n",
            "track.damping_reference_hz",
            "> 0",
        ),
    ] {
        let msg = parse(text).unwrap_err().to_string();
        assert!(
            msg.contains(&format!("`{key}`")) && msg.contains(accepted),
            "{msg}"
        );
    }
}

/// The paper's case with viscous damping referenced at 50 Hz (the README's numbers): the car
/// body barely moves (+0.12 %), the bogie −4.8 % and the wheel force −10.8 %, because above
/// 50 Hz — the wheel–rail P2 resonance near 81 Hz — the dashpot damps more than `e^{iν}` does.
#[test]
fn papers_case_with_viscous_damping() {
    let parse =
        |t: &str| railvib::study::Scenario::from_toml_str(t, "d.toml", std::path::Path::new("."));
    let h = parse("").unwrap().run::<c64>(true, &|_, _| {}).unwrap();
    let v = parse("[track]\ndamping = \"viscous\"\n")
        .unwrap()
        .run::<c64>(true, &|_, _| {})
        .unwrap();
    let sig = |r: &railvib::study::RunResult, resp| r.sigma(resp).unwrap();
    use railvib::coupled::Response;
    let body = sig(&v, Response::CAR_BODY_ACCELERATION);
    let bogie = sig(&v, Response::BOGIE1_ACCELERATION);
    let force = sig(&v, Response::WheelForce(0));
    assert!((body - 0.11241).abs() < 5e-6, "{body}");
    assert!((bogie - 0.38775).abs() < 5e-6, "{bogie}");
    assert!((force - 17273.3).abs() < 0.05, "{force}");
    let ratio = |a: f64, b: f64| a / b - 1.0;
    assert!((ratio(body, sig(&h, Response::CAR_BODY_ACCELERATION)) - 0.0012).abs() < 5e-5);
    assert!((ratio(bogie, sig(&h, Response::BOGIE1_ACCELERATION)) + 0.048).abs() < 5e-4);
    assert!((ratio(force, sig(&h, Response::WheelForce(0))) + 0.108).abs() < 5e-4);
}
