//! Regression pins: numbers taken from railvib's own output, kept so that a change which moves
//! them is noticed. They are NOT oracles — each says where it comes from, and the independent
//! checks of the same quantities live in the oracle tests (closed forms, the whole-system FEM in
//! `oracle_whole_system.rs`, the finite chain, hand calculations).
//!
//! Provenance of every pin: `cargo test --test regression -- --nocapture` with
//! `RAILVIB_PRINT_PINS=1` prints the values; the pins below were taken from that output on
//! 2026-12-14 (commit after 87e9aa1, c64, x86-64, OpenBLAS 0.3.21), with the readings of
//! `docs/conventions.md` (eq. 30's short-wave part per cycle/m, wheelset 1 at mid-span, one
//! element per span, band 0.5–1000 Hz, the default converged grid). The README quotes them.
//!
//! Tolerance: 2e-4 relative for σ (the converged grid is good to ~1e-4, `stats::converged_grid`),
//! 1e-3 for values read at a grid's peak, and the stated step for frequencies and speeds read
//! off a grid.
use crate::common;
use common::rel;
use railvib::c64;
use railvib::paper::figures;
use railvib::paper::summary::PaperResults;
use railvib::study::Scenario;
use railvib::vehicle::{Vehicle, VehicleParams};
use std::sync::OnceLock;

/// Every figure, computed once for this test binary.
fn paper() -> &'static PaperResults {
    static R: OnceLock<PaperResults> = OnceLock::new();
    R.get_or_init(|| PaperResults::compute::<c64>().unwrap())
}

fn sensitivity() -> &'static Vec<figures::SensitivityRow> {
    static R: OnceLock<Vec<figures::SensitivityRow>> = OnceLock::new();
    R.get_or_init(|| figures::sensitivity::<c64>(&Scenario::paper()).unwrap())
}

fn print() -> bool {
    std::env::var_os("RAILVIB_PRINT_PINS").is_some()
}

fn pin(what: &str, got: f64, expect: f64, tol: f64) {
    if print() {
        eprintln!("PIN {what}: {got:.6e}");
    }
    assert!(
        rel(got, expect) < tol,
        "{what}: {got} against the pinned {expect} (tolerance {tol:e} relative)"
    );
}

/// The three σ of Fig. 6 (README "Results against the paper").
#[test]
fn fig6_sigmas() {
    let s = paper().fig6_symplectic.sigmas;
    pin("body sigma m/s^2", s.body_acc_std_m_s2, 0.11228, 2e-4);
    pin("bogie-1 sigma m/s^2", s.bogie1_acc_std_m_s2, 0.40714, 2e-4);
    pin("wheel-1 force sigma N", s.wheel1_force_std_n, 19356.9, 2e-4);
}

/// Fig. 5: the rail's mid-span point receptance at its resonance (c64 run: ~1.19e-8 m/N near
/// 42 Hz).
#[test]
fn fig5_peak_receptance() {
    let rows = &paper().fig5;
    let peak = rows
        .iter()
        .max_by(|a, b| {
            a.abs_receptance_m_per_n
                .total_cmp(&b.abs_receptance_m_per_n)
        })
        .unwrap();
    pin(
        "fig5 peak receptance m/N",
        peak.abs_receptance_m_per_n,
        1.1905e-8,
        1e-3,
    );
}

/// The body's bounce and pitch frequencies with the wheelsets held (the `vehicle` docs): the
/// generalised eigenproblem of the upper 6 dofs. (Oracle: the hand values 0.935 / 1.028 Hz
/// neglecting the bogie masses, in `vehicle.rs`.)
#[test]
fn body_modes() {
    use ndarray_linalg::{Eigh, UPLO};
    let v = Vehicle::new(&VehicleParams::default()).unwrap();
    let k = v.stiffness().slice(ndarray::s![..6, ..6]).to_owned();
    let m = v.mass().slice(ndarray::s![..6, ..6]).to_owned();
    let a =
        ndarray::Array2::from_shape_fn((6, 6), |(i, j)| k[[i, j]] / (m[[i, i]] * m[[j, j]]).sqrt());
    let (ev, vecs) = a.eigh(UPLO::Lower).unwrap();
    let hz = |c: usize| ev[c].sqrt() / (2.0 * std::f64::consts::PI);
    let dominated_by = |dof: usize| {
        (0..6)
            .find(|&c| {
                vecs[[dof, c]].abs()
                    > 0.9 * vecs.column(c).iter().map(|x| x.abs()).fold(0.0, f64::max)
            })
            .unwrap()
    };
    pin("body bounce Hz", hz(dominated_by(0)), 0.929, 1e-3);
    pin("body pitch Hz", hz(dominated_by(1)), 1.020, 1e-3);
}

/// Fig. 9: peaks A and B of the body PSD have equal height at 190.8 km/h (the paper: "about
/// 190"), by interpolation between the 10 km/h steps of the sweep; pinned to ±0.5 km/h.
#[test]
fn fig9_equal_peak_speed() {
    let v = paper().equal_peak_speed().unwrap();
    if print() {
        eprintln!("PIN equal-peak speed km/h: {v:.3}");
    }
    assert!((v - 190.8).abs() < 0.5, "{v}");
}

/// Fig. 7 (160 km/h): the force PSD peaks of the rigid and the coupled track, read on the
/// converged grid. (Oracle for the rigid peak: √(k_h/M_w)/2π = 201 Hz, `vehicle.rs`.)
#[test]
fn fig7_force_peaks() {
    let (c, r) = (&paper().fig7.coupled, &paper().fig7.rigid);
    let pr = r[1].peak_hz(20.0, 1000.0).unwrap();
    let pc = c[1].peak_hz(20.0, 1000.0).unwrap();
    if print() {
        eprintln!("PIN fig7 peaks Hz: rigid {pr:.3}, coupled {pc:.3}");
    }
    assert!((pr - 201.0).abs() < 1.0, "rigid {pr}");
    assert!((pc - 81.0).abs() < 1.0, "coupled {pc}");
}

/// Fig. 8 (README): damping moves the body σ by 0.27 % between ν = 0.1 and 0.3, and the bogie σ
/// from 0.51 to 0.36 m/s².
#[test]
fn fig8_damping_sigmas() {
    let f8 = &paper().fig8;
    let body: Vec<f64> = f8.iter().map(|c| c.sigmas.body_acc_std_m_s2).collect();
    let bogie: Vec<f64> = f8.iter().map(|c| c.sigmas.bogie1_acc_std_m_s2).collect();
    let spread = (body.iter().copied().fold(f64::MIN, f64::max)
        - body.iter().copied().fold(f64::MAX, f64::min))
        / body[1];
    if print() {
        eprintln!("PIN fig8 body {body:?} spread {spread:.4e}; bogie {bogie:?}");
    }
    pin("fig8 body sigma spread", spread, 2.726e-3, 2e-3);
    pin("fig8 bogie sigma nu=0.1", bogie[0], 0.5102, 1e-3);
    pin("fig8 bogie sigma nu=0.3", bogie[2], 0.3638, 1e-3);
}

/// The sensitivity table (README "Results against the paper"): the force σ with the band's upper
/// limit at 100 and 2000 Hz, with 2 and 4 elements per span, with Euler–Bernoulli, Rayleigh and
/// Timoshenko rails (12 elements per span), and the bogie acceleration and the force with eq.
/// 30's short-wave part read literally per rad/m.
#[test]
fn sensitivity_rows() {
    let rows = sensitivity();
    let get = |name: &str| {
        rows.iter()
            .find(|r| r.reading == name)
            .unwrap_or_else(|| panic!("no row {name}"))
            .sigmas
    };
    if print() {
        for r in rows {
            eprintln!("PIN row {}: {:?}", r.reading, r.sigmas.as_array());
        }
    }
    pin(
        "force sigma band 0.5-100 Hz",
        get("band 0.5-100 Hz").wheel1_force_std_n,
        16.7e3,
        3e-3,
    );
    pin(
        "force sigma band 0.5-2000 Hz",
        get("band 0.5-2000 Hz").wheel1_force_std_n,
        19.8e3,
        3e-3,
    );
    pin(
        "force sigma 2 elements",
        get("2 elements per span").wheel1_force_std_n,
        18.97e3,
        5e-4,
    );
    pin(
        "force sigma 4 elements",
        get("4 elements per span").wheel1_force_std_n,
        18.97e3,
        5e-4,
    );
    // the rail's beam theory, 12 elements per span: Rayleigh within 0.04 % of Euler–Bernoulli,
    // Timoshenko's shear softens the rail and lowers the force σ by 8 % (18.97 → 17.46 kN)
    pin(
        "force sigma Euler-Bernoulli 12 elements",
        get("Euler-Bernoulli rail, 12 elements per span").wheel1_force_std_n,
        18.97e3,
        5e-4,
    );
    pin(
        "force sigma Rayleigh 12 elements",
        get("Rayleigh rail, 12 elements per span").wheel1_force_std_n,
        18.96e3,
        5e-4,
    );
    pin(
        "force sigma Timoshenko 12 elements",
        get("Timoshenko rail, 12 elements per span").wheel1_force_std_n,
        17.46e3,
        5e-4,
    );
    pin(
        "bogie sigma Timoshenko 12 elements",
        get("Timoshenko rail, 12 elements per span").bogie1_acc_std_m_s2,
        0.4049,
        5e-4,
    );
    // the exact spans: the finite elements' limits (Timoshenko's 12 elements are 2e-4 high: the
    // element errs as h at a wheel inside it)
    pin(
        "force sigma Euler-Bernoulli exact",
        get("Euler-Bernoulli rail, exact span").wheel1_force_std_n,
        18.966e3,
        1e-4,
    );
    pin(
        "force sigma Rayleigh exact",
        get("Rayleigh rail, exact span").wheel1_force_std_n,
        18.959e3,
        1e-4,
    );
    pin(
        "force sigma Timoshenko exact",
        get("Timoshenko rail, exact span").wheel1_force_std_n,
        17.453e3,
        1e-4,
    );
    let lit = get("eq. 30 short-wave part literally per rad/m");
    pin(
        "literal eq. 30 bogie sigma",
        lit.bogie1_acc_std_m_s2,
        0.894,
        1e-3,
    );
    pin(
        "literal eq. 30 force sigma",
        lit.wheel1_force_std_n,
        48.4e3,
        1e-3,
    );
}
