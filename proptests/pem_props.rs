//! PEM against the direct H* S_in Hᵀ, Hermitian PSD ≥ 0, and the coupled model's reciprocity
//! and its two formulations.

use crate::for_both;
use crate::strategies::*;
use ndarray::Array2;
use ndarray_linalg::{Eigh, UPLO};
use proptest::prelude::*;
use railvib::coupled::{CoupledModel, OUTPUTS};
use railvib::pem::{direct_psd_matrix, input_psd_matrix, pem_psd_matrix, pseudo_excitation};
use railvib::scalar::re;
use railvib::vehicle::VehicleParams;
use railvib::Field;
use std::f64::consts::PI;

fn random_h<A: Field>(rows: usize, cols: usize, vals: &[(f64, f64)]) -> Array2<A> {
    Array2::from_shape_fn((rows, cols), |(r, c)| {
        let (a, b) = vals[(r * cols + c) % vals.len()];
        A::complex(re::<A>(a), re::<A>(b))
    })
}

/// Whole-matrix PEM = direct for random linear systems (H random, 1–6 inputs, 1–8 outputs),
/// random lags and amplitudes. Both are exact formulas; the difference is rounding in sums of
/// m² products that may cancel, so it is bounded relative to the size of the summed terms,
/// max_r (Σ_j a_j |h_rj|)² S_FF: 1e-12 (c64), 1e-4 (c32).
fn pem_equals_direct<A: Field>(
    rows: usize,
    lags: Vec<f64>,
    vals: Vec<(f64, f64)>,
    omega: f64,
    s_ff: f64,
) -> Result<(), TestCaseError> {
    let m = lags.len();
    let amps: Vec<f64> = (0..m).map(|j| 0.5 + 0.25 * j as f64).collect();
    let h = random_h::<A>(rows, m, &vals);
    let pem = pem_psd_matrix(&h, &pseudo_excitation::<A>(omega, &lags, &amps, s_ff));
    let dir = direct_psd_matrix(&h, &input_psd_matrix::<A>(omega, &lags, &amps, s_ff));
    let scale = (0..rows)
        .map(|r| {
            let t: f64 = (0..m).map(|c| amps[c] * c64_of(h[[r, c]]).norm()).sum();
            t * t * s_ff
        })
        .fold(1e-300, f64::max);
    for (a, b) in pem.iter().zip(dir.iter()) {
        prop_assert!(
            (c64_of(*a) - c64_of(*b)).norm() < tol::<A>(1e-12, 1e-4) * scale,
            "{a:?} vs {b:?}"
        );
    }
    // Hermitian, and positive semi-definite (eigenvalues ≥ −tol·scale)
    for r in 0..rows {
        for c in 0..rows {
            prop_assert!(
                (c64_of(pem[[r, c]]) - c64_of(pem[[c, r]]).conj()).norm()
                    <= tol::<A>(1e-14, 1e-6) * scale
            );
        }
    }
    let (ev, _) = pem.eigh(UPLO::Lower).unwrap();
    for e in ev.iter() {
        prop_assert!(railvib::scalar::to_f64::<A>(*e) > -tol::<A>(1e-12, 1e-4) * scale);
    }
    Ok(())
}
for_both!(128, pem_equals_direct, (
    rows in 1usize..8,
    lags in proptest::collection::vec(0.0..2.0f64, 1..6),
    vals in proptest::collection::vec((-1.0..1.0f64, -1.0..1.0f64), 1..48),
    omega in 0.1..2000.0f64,
    s_ff in 1e-6..1e3f64,
));

/// A random offset of wheelset 1 and a random frequency for the coupled model on a random track.
fn model<A: Field>(p: railvib::track::TrackParams, off: f64) -> CoupledModel<A> {
    CoupledModel::<A>::new(&VehicleParams::default(), &p, off * p.sleeper_spacing).unwrap()
}

/// Reciprocity: the coupled receptance in physical dofs (10 vehicle dofs + rail at 4 contacts) is
/// complex-symmetric. Tolerance relative to the largest entry: 1e-9 (c64), 2e-2 (c32; the
/// vehicle receptance entries span ~8 decades at low frequency).
fn coupled_reciprocity<A: Field>(
    p: railvib::track::TrackParams,
    off: f64,
    f: f64,
) -> Result<(), TestCaseError> {
    let h = model::<A>(p, off)
        .physical_receptance(2.0 * PI * f)
        .unwrap();
    let scale = h.iter().map(|z| c64_of(*z).norm()).fold(0.0, f64::max);
    let n = h.nrows();
    for r in 0..n {
        for c in 0..r {
            let d = (c64_of(h[[r, c]]) - c64_of(h[[c, r]])).norm();
            prop_assert!(
                d < tol::<A>(1e-9, 2e-2) * scale,
                "({r},{c}): {:?} vs {:?} at {f} Hz",
                h[[r, c]],
                h[[c, r]]
            );
        }
    }
    Ok(())
}
for_both!(64, coupled_reciprocity, (p in track_params(), off in 0.0..1.0f64, f in freq_hz(0.5, 2000.0)));

/// The paper's 26×26 system and the receptance coupling agree on every output, and the force
/// block of the 26×26 path is symmetric (reciprocity, not built in there). Tolerances: 1e-8
/// (c64: X_a can have condition ~1e2–1e3 near band edges), 5e-2 (c32) of each row's size.
fn formulations_agree<A: Field>(
    p: railvib::track::TrackParams,
    off: f64,
    f: f64,
) -> Result<(), TestCaseError> {
    let m = model::<A>(p, off);
    let w = 2.0 * PI * f;
    let (a, b) = (m.transfer(w).unwrap(), m.transfer_26(w).unwrap());
    for row in 0..OUTPUTS {
        let scale = (0..4)
            .map(|c| c64_of(a.h[[row, c]]).norm())
            .fold(1e-300, f64::max);
        for c in 0..4 {
            let d = (c64_of(a.h[[row, c]]) - c64_of(b.h[[row, c]])).norm();
            prop_assert!(
                d < tol::<A>(1e-8, 5e-2) * scale,
                "row {row} col {c} at {f} Hz: {d}"
            );
        }
    }
    let f0 = railvib::coupled::FORCE_ROW0;
    let scale = (0..4)
        .map(|c| c64_of(b.h[[f0 + c, c]]).norm())
        .fold(0.0, f64::max);
    for i in 0..4 {
        for j in 0..i {
            let d = (c64_of(b.h[[f0 + i, j]]) - c64_of(b.h[[f0 + j, i]])).norm();
            prop_assert!(
                d < tol::<A>(1e-8, 5e-2) * scale,
                "force block ({i},{j}) at {f} Hz"
            );
        }
    }
    Ok(())
}
for_both!(64, formulations_agree, (p in track_params(), off in 0.0..1.0f64, f in freq_hz(0.5, 2000.0)));

/// PEM on the coupled model itself equals the direct H* S_in Hᵀ with the wheel lags (eq. 4 vs
/// eq. 6), for random speeds. The four lagged inputs can cancel in a row, so rounding is bounded
/// by the size of the summed terms, (Σ_j |h_j|)² S: 1e-10 (c64), 1e-4 (c32) of that.
fn coupled_pem_equals_direct<A: Field>(
    p: railvib::track::TrackParams,
    off: f64,
    f: f64,
    v_kmh: f64,
) -> Result<(), TestCaseError> {
    let m = model::<A>(p, off);
    let w = 2.0 * PI * f;
    let t = m.transfer(w).unwrap();
    let speed = v_kmh / 3.6;
    let lags = m.lags(speed);
    let s = railvib::irregularity::IrregularitySpectrum::temporal_psd(
        &railvib::irregularity::PaperComposite::new(),
        w,
        speed,
    );
    let pem = pem_psd_matrix(&t.h, &pseudo_excitation::<A>(w, &lags, &[1.0; 4], s));
    let dir = direct_psd_matrix(&t.h, &input_psd_matrix::<A>(w, &lags, &[1.0; 4], s));
    for r in 0..OUTPUTS {
        let terms: f64 = (0..4).map(|c| c64_of(t.h[[r, c]]).norm()).sum();
        let scale = (terms * terms * s).max(1e-300);
        let d = (c64_of(pem[[r, r]]) - c64_of(dir[[r, r]])).norm();
        prop_assert!(d < tol::<A>(1e-10, 1e-4) * scale, "row {r}: {d} of {scale}");
    }
    Ok(())
}
for_both!(64, coupled_pem_equals_direct, (p in track_params(), off in 0.0..1.0f64, f in freq_hz(0.5, 2000.0), v in 20.0..400.0f64));
