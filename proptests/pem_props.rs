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
use railvib::strategies::vehicle_params;
use railvib::vehicle::VehicleParams;
use railvib::Field;
use std::f64::consts::PI;

// Tolerances of this file, (c64, c32), each with its reason.
/// PEM against the direct product, relative to the summed terms (Σ a_j |h_rj|)² S: exact
/// formulas whose difference is rounding in sums of m² products — and in the phases: PEM
/// rounds each `ω t_j` and the direct product each `ω (t_j − t_k)`, which differ by
/// ~ε max|ω t_j| (4.5e4 rad at 2 kHz and 20 km/h: 1e-11), so the coupled test adds
/// `4 ε max|ω t_j|` ([`phase_rounding`]).
const PEM_DIRECT: Tol = Tol {
    c64: 1e-12,
    c32: 1e-4,
};
/// Hermitian symmetry of the PEM matrix: conj(y_r) y_c against conj(y_c) y_r, one rounding.
const HERMITIAN: Tol = Tol {
    c64: 1e-14,
    c32: 1e-6,
};
/// Reciprocity, contact law and equilibrium of the fast transfer, relative to each relation's
/// largest term (the force block cancels to 1e-3 at low frequency).
const RECIPROCITY: Tol = Tol {
    c64: 1e-9,
    c32: 2e-2,
};
/// The 26×26 system against receptance coupling: X_a can have condition ~1e2–1e3 near band
/// edges.
const FORMULATIONS: Tol = Tol {
    c64: 1e-8,
    c32: 5e-2,
};
/// Production PSDs against the direct sum on the general transfer: the two transfers agree to
/// ~1e-11, relative to the summed terms (Σ |h_j|)² S.
const PRODUCTION_DIRECT: Tol = Tol {
    c64: 1e-10,
    c32: 2e-2,
};

/// The one-load-case response against the transfer matrix times the pseudo excitation, relative
/// to Σ_j |h_rj||r̃_j|: one LU, one right-hand side or four, so the contact system's conditioning
/// times ε. Measured over 1000 cases × 18 rows: 1.8e-14 (c64), 1.1e-5 (c32).
const ONE_LOAD_CASE: Tol = Tol {
    c64: 1e-12,
    c32: 1e-4,
};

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
            (c64_of(*a) - c64_of(*b)).norm() < PEM_DIRECT.of::<A>() * scale,
            "{a:?} vs {b:?}"
        );
    }
    // Hermitian, and positive semi-definite (eigenvalues ≥ −tol·scale)
    for r in 0..rows {
        for c in 0..rows {
            prop_assert!(
                (c64_of(pem[[r, c]]) - c64_of(pem[[c, r]]).conj()).norm()
                    <= HERMITIAN.of::<A>() * scale
            );
        }
    }
    let (ev, _) = pem.eigh(UPLO::Lower).unwrap();
    for e in ev.iter() {
        prop_assert!(railvib::scalar::to_f64::<A>(*e) > -PEM_DIRECT.of::<A>() * scale);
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

/// The coupled model for a random vehicle (±50 % of Table 1) on a random track (±50 % of
/// Table 2) with 1–4 elements per span. `place` picks the wheel positions: below 0.8 the true
/// geometry with wheelset 1 at a random offset in its span; above, four arbitrary positions
/// (two may share a span) with the vehicle's own lags.
fn model<A: Field>(
    p: railvib::track::TrackParams,
    v: VehicleParams,
    ne: usize,
    off: f64,
    place: (f64, [f64; 4]),
) -> CoupledModel<A> {
    let p = railvib::track::TrackParams {
        elements_per_span: ne,
        ..p
    };
    if place.0 < 0.8 {
        CoupledModel::<A>::new(&v, &p, off * p.sleeper_spacing).unwrap()
    } else {
        // cumulative, strictly increasing positions 0.05–3 spans apart
        let l = p.sleeper_spacing;
        let mut x = [0.0; 4];
        let mut acc = off * l;
        for i in 0..4 {
            x[i] = acc;
            acc += (0.05 + 2.95 * place.1[i]) * l;
        }
        CoupledModel::<A>::with_wheel_positions(&v, &p, x).unwrap()
    }
}

fn placement() -> impl Strategy<Value = (f64, [f64; 4])> {
    (0.0..1.0f64, proptest::array::uniform4(0.0..1.0f64))
}

/// Reciprocity and equilibrium of the transfer that sweeps run (the fast path's
/// `transfer_array`, which every `psd` and sweep uses on the symplectic track):
/// - the wheel–rail force block is symmetric: the force at contact i due to the irregularity
///   under wheel j is the force at j due to i (Maxwell–Betti for the contact gaps; the
///   kernel's rail receptance is symmetric by construction, so here this checks the vehicle's
///   receptance and the contact solve; `track_props::reciprocity` checks the rail's on the
///   LAPACK path, which computes both triangles);
/// - the contact law f = k_h (u_rail + r − u_w) holds row by row;
/// - the vehicle rows are in equilibrium with the forces, K_v^d u_v = (0, f), for the vehicle
///   matrices written independently in `independent.rs`.
///
/// c64: 1e-9 of each relation's largest term (the force block's terms cancel to 1e-3 at low
/// frequency, where u_rail + r − u_w ≪ r); c32: 2e-2.
fn coupled_reciprocity<A: Field>(
    p: railvib::track::TrackParams,
    v: VehicleParams,
    ne: usize,
    off: f64,
    place: (f64, [f64; 4]),
    f: f64,
) -> Result<(), TestCaseError> {
    let m = model::<A>(p, v, ne, off, place);
    let kernel = m
        .clone()
        .with_solver(railvib::coupled::SolverChoice::TwoDofKernel)
        .unwrap();
    let w = 2.0 * PI * f;
    let h = match kernel.transfer_array(w) {
        Ok(t) => t.h,
        Err(e) => {
            // the fast path never declines in c64 over this envelope (fast_props asserts it)
            prop_assert!(
                railvib::scalar::eps::<A>() > 1e-10,
                "c64 fast path declined: {e:?}"
            );
            return Ok(());
        }
    };
    let tl = RECIPROCITY.of::<A>();
    let c = |r: usize, j: usize| c64_of(h[r][j]);
    let f0 = railvib::coupled::FORCE_ROW0;
    let r0 = railvib::coupled::RAIL_ROW0;
    let scale = (0..4)
        .flat_map(|i| (0..4).map(move |j| (i, j)))
        .map(|(i, j)| c(f0 + i, j).norm())
        .fold(0.0, f64::max);
    for i in 0..4 {
        for j in 0..i {
            let d = (c(f0 + i, j) - c(f0 + j, i)).norm();
            prop_assert!(
                d < tl * scale,
                "force block ({i},{j}) at {f} Hz: {d:e} of {scale:e}"
            );
        }
    }
    let kh = m.vehicle().contact_stiffness();
    for i in 0..4 {
        for j in 0..4 {
            let r = if i == j { 1.0 } else { 0.0 };
            let law = (c(r0 + i, j) + r - c(6 + i, j)) * kh;
            let big = kh * 1f64.max(c(r0 + i, j).norm()).max(c(6 + i, j).norm());
            prop_assert!(
                (law - c(f0 + i, j)).norm() < tl * big,
                "contact law ({i},{j}) at {f} Hz"
            );
        }
    }
    let ind = crate::independent::Veh::from(&v);
    let (kv, cv, mv) = (
        ind.suspension(ind.kc, ind.kt),
        ind.suspension(ind.cc, ind.ct),
        ind.mass(),
    );
    for j in 0..4 {
        for r in 0..10 {
            let mut lhs = railvib::c64::new(0.0, 0.0);
            let mut big = 0.0f64;
            for s in 0..10 {
                let mrs = if r == s { mv[r] } else { 0.0 };
                let kd = railvib::c64::new(kv[r][s] - w * w * mrs, w * cv[r][s]);
                lhs += kd * c(s, j);
                big = big.max((kd * c(s, j)).norm());
            }
            let rhs = if r >= 6 {
                c(f0 + r - 6, j)
            } else {
                railvib::c64::new(0.0, 0.0)
            };
            prop_assert!(
                (lhs - rhs).norm() < tl * big.max(rhs.norm()),
                "equilibrium row {r}, input {j} at {f} Hz: {lhs} vs {rhs}"
            );
        }
    }
    Ok(())
}
for_both!(64, coupled_reciprocity, (p in track_params(), v in vehicle_params(), ne in 1usize..5, off in 0.0..1.0f64, place in placement(), f in freq_hz(0.5, 2000.0)));

/// The paper's 26×26 system and the receptance coupling agree on every output, and the force
/// block of the 26×26 path is symmetric (reciprocity, not built in there), for random vehicles,
/// wheel positions and meshes. Tolerances: 1e-8 (c64: X_a can have condition ~1e2–1e3 near band
/// edges), 5e-2 (c32) of each row's size.
fn formulations_agree<A: Field>(
    p: railvib::track::TrackParams,
    v: VehicleParams,
    ne: usize,
    off: f64,
    place: (f64, [f64; 4]),
    f: f64,
) -> Result<(), TestCaseError> {
    let m = model::<A>(p, v, ne, off, place);
    let w = 2.0 * PI * f;
    let (a, b) = (m.transfer(w).unwrap(), m.transfer_26(w).unwrap());
    for row in 0..OUTPUTS {
        let scale = (0..4)
            .map(|c| c64_of(a.h[[row, c]]).norm())
            .fold(1e-300, f64::max);
        for c in 0..4 {
            let d = (c64_of(a.h[[row, c]]) - c64_of(b.h[[row, c]])).norm();
            prop_assert!(
                d < FORMULATIONS.of::<A>() * scale,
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
                d < FORMULATIONS.of::<A>() * scale,
                "force block ({i},{j}) at {f} Hz"
            );
        }
    }
    Ok(())
}
for_both!(64, formulations_agree, (p in track_params(), v in vehicle_params(), ne in 1usize..5, off in 0.0..1.0f64, place in placement(), f in freq_hz(0.5, 2000.0)));

/// The rounding of the wheels' phases, relative: `4 ε max_j |ω t_j|` (see [`PEM_DIRECT`]).
fn phase_rounding<A: Field>(omega: f64, lags: &[f64; 4]) -> f64 {
    4.0 * railvib::scalar::eps::<A>() * lags.iter().map(|t| (omega * t).abs()).fold(0.0, f64::max)
}

/// The PSDs that `CoupledModel::psd` returns (the production path: the planned transfer and
/// PEM per frequency) equal the direct H* S_in Hᵀ (eq. 4) formed from the same model's planned
/// transfer (`m.transfer`, so this checks PEM and the sweep's bookkeeping, not the transfer:
/// `lapack_pem_equals_direct` takes H from the general LAPACK path) with the wheel lags, for
/// random vehicles, speeds, positions and meshes. The four lagged inputs can cancel in a row,
/// so rounding is bounded by the size of the summed terms, (Σ_j |h_j|)² S: 1e-10 (c64),
/// 2e-2 (c32) of that, plus the rounding of the phases ([`phase_rounding`]).
fn coupled_pem_equals_direct<A: Field>(
    p: railvib::track::TrackParams,
    v: VehicleParams,
    ne: usize,
    off: f64,
    place: (f64, [f64; 4]),
    f: f64,
    v_kmh: f64,
) -> Result<(), TestCaseError> {
    use railvib::coupled::Response;
    let m = model::<A>(p, v, ne, off, place);
    let w = 2.0 * PI * f;
    let t = m.transfer(w).unwrap();
    let speed = v_kmh / 3.6;
    let lags = m.lags(speed);
    let sp = railvib::irregularity::PaperComposite::new();
    let s = railvib::irregularity::IrregularitySpectrum::temporal_psd(&sp, w, speed);
    let dir = direct_psd_matrix(&t.h, &input_psd_matrix::<A>(w, &lags, &[1.0; 4], s));
    let responses: Vec<Response> = (0..10)
        .map(Response::Displacement)
        .chain((0..4).map(Response::WheelsetForce))
        .chain((0..4).map(Response::RailDisplacement))
        .collect();
    let got = m.psd(&sp, speed, &[f], &responses).unwrap();
    let phase = phase_rounding::<A>(w, &lags);
    prop_assert!(got.fallbacks.is_empty() || railvib::scalar::eps::<A>() > 1e-10);
    for (r, psd) in got.psds.iter().enumerate() {
        let terms: f64 = (0..4).map(|c| c64_of(t.h[[r, c]]).norm()).sum();
        let scale = (terms * terms * s).max(1e-300);
        let d = (psd.values[0] - c64_of(dir[[r, r]]).re).abs();
        prop_assert!(
            d < (PRODUCTION_DIRECT.of::<A>() + phase) * scale,
            "row {r}: {d} of {scale}"
        );
    }
    // and the whole-matrix PEM of eq. 6 on the same transfer
    let pem = pem_psd_matrix(&t.h, &pseudo_excitation::<A>(w, &lags, &[1.0; 4], s));
    for r in 0..OUTPUTS {
        let terms: f64 = (0..4).map(|c| c64_of(t.h[[r, c]]).norm()).sum();
        let scale = (terms * terms * s).max(1e-300);
        let d = (c64_of(pem[[r, r]]) - c64_of(dir[[r, r]])).norm();
        prop_assert!(
            d < (PEM_DIRECT.of::<A>() + phase) * scale,
            "eq. 6 row {r}: {d} of {scale}"
        );
    }
    Ok(())
}
for_both!(64, coupled_pem_equals_direct, (p in track_params(), v in vehicle_params(), ne in 1usize..5, off in 0.0..1.0f64, place in placement(), f in freq_hz(0.5, 2000.0), v_kmh in 20.0..400.0f64));

/// PEM's one load case: [`CoupledModel::pseudo_response`] (the contact system solved for the
/// pseudo excitation alone, what every PSD sweep runs) equals the transfer matrix times the
/// pseudo excitation, row by row, for random vehicles, positions, meshes, speeds and
/// frequencies. The same LU on the same matrix, one right-hand side against four combined
/// afterwards: rounding in the solve and in the sum over the four lagged inputs (which can
/// cancel), so relative to the summed terms Σ_j |h_rj||r̃_j| ([`ONE_LOAD_CASE`]).
fn pseudo_response_equals_transfer_times_pseudo<A: Field>(
    p: railvib::track::TrackParams,
    v: VehicleParams,
    ne: usize,
    off: f64,
    place: (f64, [f64; 4]),
    f: f64,
    v_kmh: f64,
) -> Result<(), TestCaseError> {
    let m = model::<A>(p, v, ne, off, place);
    let w = 2.0 * PI * f;
    let lags = m.lags(v_kmh / 3.6);
    let pseudo: [A; 4] = railvib::pem::pseudo_excitation_array(w, &lags, 1e-6);
    let (t, y) = match (m.transfer_array(w), m.pseudo_response(w, &pseudo)) {
        (Ok(t), Ok(y)) => (t, y),
        (Err(_), Err(_)) if railvib::scalar::eps::<A>() > 1e-10 => return Ok(()),
        (t, y) => {
            return Err(TestCaseError::fail(format!(
                "one path failed alone at {f} Hz: {:?} / {:?}",
                t.err(),
                y.err()
            )))
        }
    };
    prop_assert_eq!(t.solver, y.solver);
    for r in 0..OUTPUTS {
        let hp = (0..4).fold(railvib::c64::new(0.0, 0.0), |acc, j| {
            acc + c64_of(t.h[r][j]) * c64_of(pseudo[j])
        });
        let terms: f64 = (0..4)
            .map(|j| c64_of(t.h[r][j]).norm() * c64_of(pseudo[j]).norm())
            .sum();
        let d = (c64_of(y.y[r]) - hp).norm();
        prop_assert!(
            d <= ONE_LOAD_CASE.of::<A>() * terms,
            "row {r} at {f} Hz: {d:e} of {terms:e}"
        );
    }
    Ok(())
}
for_both!(64, pseudo_response_equals_transfer_times_pseudo, (p in track_params(), v in vehicle_params(), ne in 1usize..5, off in 0.0..1.0f64, place in placement(), f in freq_hz(0.5, 2000.0), v_kmh in 20.0..400.0f64));

/// The AVX2 copies of the per-frequency kernels (the two-dof rail kernel and the coupling,
/// `railvib::isa`) give the baseline copies' every bit: the transfer matrix and the pseudo
/// response, for random tracks (finite elements and the exact span), vehicles, wheel positions
/// and frequencies. Exact equality, no tolerance: the copies run the same IEEE operations in the
/// same order. (On a processor without AVX2 both sides are the baseline and this checks
/// nothing more than determinism.)
fn vector_extensions_change_no_bit<A: Field>(
    p: railvib::track::TrackParams,
    v: VehicleParams,
    ne: usize,
    exact: bool,
    off: f64,
    place: (f64, [f64; 4]),
    f: f64,
) -> Result<(), TestCaseError> {
    let p = with_element(p, ne, exact);
    let m = model::<A>(p, v, p.elements_per_span, off, place);
    let w = 2.0 * PI * f;
    let pseudo: [A; 4] = railvib::pem::pseudo_excitation_array(w, &m.lags(30.0), 1e-8);
    let run = || (m.transfer(w), m.pseudo_response(w, &pseudo));
    let (fast, base) = (run(), railvib::isa::baseline_only(run));
    let bits = |z: &A| {
        (
            railvib::scalar::to_f64::<A>(z.re()).to_bits(),
            railvib::scalar::to_f64::<A>(z.im()).to_bits(),
        )
    };
    match (fast, base) {
        ((Ok(t1), Ok(y1)), (Ok(t0), Ok(y0))) => {
            prop_assert_eq!(t1.solver, t0.solver);
            for (a, b) in t1.h.iter().zip(t0.h.iter()) {
                prop_assert_eq!(bits(a), bits(b), "transfer at {} Hz", f);
            }
            for (a, b) in y1.y.iter().zip(y0.y.iter()) {
                prop_assert_eq!(bits(a), bits(b), "pseudo response at {} Hz", f);
            }
        }
        // a refusal (c32 near a resonance) must be the same refusal
        ((t1, y1), (t0, y0)) => {
            prop_assert_eq!(format!("{:?}", t1.err()), format!("{:?}", t0.err()));
            prop_assert_eq!(format!("{:?}", y1.err()), format!("{:?}", y0.err()));
        }
    }
    Ok(())
}
for_both!(64, vector_extensions_change_no_bit, (p in track_params(), v in vehicle_params(), ne in 1usize..5, exact in proptest::bool::weighted(0.25), off in 0.0..1.0f64, place in placement(), f in freq_hz(0.1, 3000.0)));

/// PEM against the direct `H* S_in Hᵀ` with `H` from the general LAPACK path
/// (`with_solver(SolverChoice::Lapack)`, not the planned kernel), for random vehicles (±50 %),
/// tracks (±50 %, every rail model, finite elements and the exact span), wheel positions,
/// speeds and frequencies. The direct side is written here from eq. 3–4 without the `pem`
/// module: `S_rr = S Σ_jk conj(h_rj) e^{iω(t_j − t_k)} h_rk`. The PEM side is both the `pem`
/// module's whole-matrix eq. 6 on that `H` and the LAPACK model's own `psd`. Tolerance
/// [`PEM_DIRECT`] plus the phases' rounding ([`phase_rounding`]), relative to the summed terms
/// `(Σ_j |h_rj|)² S`.
#[allow(clippy::too_many_arguments)]
fn lapack_pem_equals_direct<A: Field>(
    p: railvib::track::TrackParams,
    v: VehicleParams,
    ne: usize,
    exact: bool,
    off: f64,
    place: (f64, [f64; 4]),
    f: f64,
    v_kmh: f64,
) -> Result<(), TestCaseError> {
    use railvib::coupled::{Response, Solver, SolverChoice};
    let p = with_element(p, ne, exact);
    let m = model::<A>(p, v, p.elements_per_span, off, place)
        .with_solver(SolverChoice::Lapack)
        .unwrap();
    let w = 2.0 * PI * f;
    let t = match m.transfer(w) {
        Ok(t) => t,
        // c32 near a clamped-span resonance, or refused by its check: the refusal by name is the
        // answer
        Err(railvib::Error::Singular { .. } | railvib::Error::Precision { .. })
            if railvib::scalar::eps::<A>() > 1e-10 =>
        {
            return Ok(())
        }
        Err(e) => return Err(TestCaseError::fail(format!("{f} Hz: {e}"))),
    };
    prop_assert_eq!(t.solver, Solver::Lapack);
    let speed = v_kmh / 3.6;
    let lags = m.lags(speed);
    let sp = railvib::irregularity::PaperComposite::new();
    let s = railvib::irregularity::IrregularitySpectrum::temporal_psd(&sp, w, speed);
    let direct = |r: usize| -> f64 {
        let mut acc = railvib::c64::new(0.0, 0.0);
        for j in 0..4 {
            for k in 0..4 {
                let ph = railvib::c64::from_polar(s, w * (lags[j] - lags[k]));
                acc += c64_of(t.h[[r, j]]).conj() * ph * c64_of(t.h[[r, k]]);
            }
        }
        acc.re
    };
    let pem = pem_psd_matrix(&t.h, &pseudo_excitation::<A>(w, &lags, &[1.0; 4], s));
    let responses: Vec<Response> = (0..10)
        .map(Response::Displacement)
        .chain((0..4).map(Response::WheelsetForce))
        .chain((0..4).map(Response::RailDisplacement))
        .collect();
    let got = m.psd(&sp, speed, &[f], &responses).unwrap();
    prop_assert!(got.fallbacks.is_empty());
    let tl = PEM_DIRECT.of::<A>() + phase_rounding::<A>(w, &lags);
    for r in 0..OUTPUTS {
        let terms: f64 = (0..4).map(|c| c64_of(t.h[[r, c]]).norm()).sum();
        let scale = (terms * terms * s).max(1e-300);
        let d = direct(r);
        let e1 = (c64_of(pem[[r, r]]) - d).norm() / scale;
        let e2 = (got.psds[r].values[0] - d).abs() / scale;
        crate::drawn_props::note(
            &format!("lapack_pem_{}", railvib::scalar::eps::<A>()),
            e1.max(e2) / tl,
        );
        prop_assert!(e1 < tl, "eq. 6 row {r} at {f} Hz: {e1:e}");
        prop_assert!(e2 < tl, "psd row {r} at {f} Hz: {e2:e}");
    }
    Ok(())
}
for_both!(64, lapack_pem_equals_direct, (p in track_params(), v in vehicle_params(), ne in 1usize..5, exact in proptest::bool::weighted(0.25), off in 0.0..1.0f64, place in placement(), f in freq_hz(0.5, 2000.0), v_kmh in 20.0..400.0f64));
