//! Robustness (issue #7): hostile inputs give `Ok` or a typed `Err`, never a panic, never a NaN
//! or ∞ inside an `Ok`; the numerical envelope keeps the invariants; conditioning is handled.

use crate::rules::{first_invalid_model, first_invalid_track, numerical};
use crate::strategies::*;
use proptest::prelude::*;
use proptest::test_runner::RngSeed;
use railvib::coupled::SolverChoice;
use railvib::coupled::{CoupledModel, OUTPUTS};
use railvib::strategies::{
    hostile_f64, hostile_track_params, hostile_vehicle_params, mutated_scenario_text, scenario_text,
};
use railvib::study::scenario::Scenario;
use railvib::track::Track;
use railvib::{c64, Error};
use std::f64::consts::PI;
use std::path::Path;

/// The ceiling of the envelope's tolerance (see `numerical_envelope`).
const CEILING: f64 = 1e-4;

fn config(cases: u32) -> ProptestConfig {
    ProptestConfig {
        cases,
        rng_seed: RngSeed::Fixed(0x0B0B),
        ..ProptestConfig::default()
    }
}

/// Asserts that `r` is the refusal of exactly `expected` (or success when nothing is invalid).
fn refused_as<T: std::fmt::Debug>(
    r: &railvib::Result<T>,
    expected: Option<&'static str>,
) -> Result<(), TestCaseError> {
    match (r, expected) {
        (Err(Error::InvalidParameter { name, .. }), Some(n)) => prop_assert_eq!(*name, n),
        (Ok(_), None) => {}
        (other, _) => prop_assert!(false, "expected refusal of {:?}, got {:?}", expected, other),
    }
    Ok(())
}

/// A frequency argument `omega` is refused as `omega` iff it is not finite and > 0.
fn omega_result<T>(
    r: railvib::Result<T>,
    omega: f64,
    zero_ok: bool,
) -> Result<Option<T>, TestCaseError> {
    let valid = omega.is_finite() && (omega > 0.0 || (zero_ok && omega == 0.0));
    match r {
        Ok(v) => {
            prop_assert!(valid, "omega = {omega} accepted");
            Ok(Some(v))
        }
        Err(Error::InvalidParameter { name, .. }) => {
            prop_assert!(
                !valid && name == "omega",
                "{name} refused at omega = {omega}"
            );
            Ok(None)
        }
        Err(e) => {
            prop_assert!(valid && numerical(&e), "omega = {omega}: {e:?}");
            Ok(None)
        }
    }
}

proptest! {
    #![proptest_config(config(512))]

    /// Arbitrary values into the track, vehicle and coupled constructors, and the solvers at a
    /// hostile frequency: each constructor refuses exactly the first field outside its documented
    /// range (by name), or accepts; solvers refuse a bad ω by name, and otherwise give finite
    /// results or a documented numerical error.
    #[test]
    fn hostile_constructors(t in hostile_track_params(), v in hostile_vehicle_params(), off in hostile_f64(), f in hostile_f64()) {
        let w = 2.0 * PI * f;
        let track = Track::<c64>::new(&t);
        refused_as(&track, first_invalid_track(&t))?;
        if let Ok(track) = track {
            // Track::point_receptance and propagation_moduli accept ω = 0 (the static limit)
            if let Some(g) = omega_result(track.point_receptance(0.1, w), w, true)? {
                prop_assert!(g.re.is_finite() && g.im.is_finite());
            }
            if let Some(m) = omega_result(track.propagation_moduli(w), w, true)? {
                prop_assert!(m.iter().all(|x| x.is_finite()));
            }
        }
        let expected = first_invalid_model(&v, &t, off);
        let model = CoupledModel::<c64>::new(&v, &t, off);
        refused_as(&model, expected)?;
        if let Ok(m) = model {
            if let Some(tr) = omega_result(m.transfer(w), w, false)? {
                prop_assert!(tr.h.iter().all(|z| z.re.is_finite() && z.im.is_finite()));
            }
        }
        // the vehicle with a valid track
        let model = CoupledModel::<c64>::new(&v, &railvib::track::TrackParams::default(), 0.27);
        refused_as(&model, first_invalid_model(&v, &railvib::track::TrackParams::default(), 0.27))?;
        if let Ok(m) = model {
            match m.transfer(2.0 * PI * 50.0) {
                Ok(tr) => prop_assert!(tr.h.iter().all(|z| z.re.is_finite() && z.im.is_finite())),
                Err(e) => prop_assert!(numerical(&e), "{e:?}"),
            }
        }
    }

    /// Random bytes into the scenario reader: a typed error or a valid scenario, never a panic.
    #[test]
    fn random_bytes_into_the_scenario_reader(bytes in proptest::collection::vec(any::<u8>(), 0..400)) {
        let text = String::from_utf8_lossy(&bytes);
        if let Err(e) = Scenario::from_toml_str(&text, "fuzz.toml", Path::new(".")) {
            prop_assert!(matches!(e, Error::Scenario { .. }), "{e:?}");
            prop_assert!(e.to_string().starts_with("fuzz.toml"), "{e}");
        }
    }
}

proptest! {
    #![proptest_config(config(192))]

    /// Mutated valid scenario files: rejected with a typed error naming the file, or accepted
    /// and then run to finite PSDs (or a typed error).
    #[test]
    fn mutated_scenarios(text in mutated_scenario_text()) {
        match Scenario::from_toml_str(&text, "fuzz.toml", Path::new(".")) {
            Err(e) => {
                prop_assert!(matches!(e, Error::Scenario { .. }), "{e:?}");
                prop_assert!(e.to_string().starts_with("fuzz.toml"));
            }
            Ok(s) => match s.run::<c64>(false, &|_, _| {}) {
                Ok(r) => prop_assert!(r.psds.iter().all(|p| p.values.iter().all(|v| v.is_finite() && *v >= 0.0))),
                Err(e) => prop_assert!(numerical(&e), "{e:?}"),
            },
        }
    }

    /// Valid scenario files always parse and run.
    #[test]
    fn valid_scenarios_run(text in scenario_text()) {
        let s = Scenario::from_toml_str(&text, "ok.toml", Path::new(".")).unwrap();
        let r = s.run::<c64>(false, &|_, _| {}).unwrap();
        prop_assert!(r.psds.iter().all(|p| p.values.iter().all(|v| v.is_finite() && *v >= 0.0)));
    }

    /// The numerical envelope: every track parameter ±90 % of Table 2, ν in [0, 0.5] with exact
    /// zeros, 1–4 elements per span, f 0.01–5000 Hz, V 1–600 km/h. No NaN or ∞; S stays
    /// symplectic (1e-10); the PSDs are finite and ≥ 0; the fast path runs at every case (it
    /// never declines in c64 here: zero fallbacks), and reciprocity and fast = general hold to
    /// `clamp(100 ε |μ_min|⁻², 1e-8, CEILING)`. Forming S puts e^{±kl} of the most evanescent
    /// wave in one matrix (κ(S) ≈ |μ_min|⁻²), which is where the first factor comes from; 1e-8
    /// covers the vehicle block's 12 decades at 0.01 Hz; the fixed ceiling is what the method
    /// keeps at the envelope's corner: over these 192 cases the worst is 1.5e-6 (reciprocity at
    /// |μ_min| ≈ 3.5e-6, 4.6 kHz, a rail ten times softer on spans 1.8× longer; elsewhere
    /// ≤ 1.4e-7), and inputs next to that case reach 2.1e-5 (fast against general, seen while
    /// shrinking). Without the ceiling the error model allowed 2e-3 there.
    #[test]
    fn numerical_envelope(t in track_params_wide(), off in 0.0..1.0f64, f in freq_hz(0.01, 5000.0), kmh in 1.0..600.0f64) {
        let m = CoupledModel::<c64>::new(&railvib::vehicle::VehicleParams::default(), &t, off * t.sleeper_spacing).unwrap();
        let w = 2.0 * PI * f;
        let wv = m.track().cell().waves(w).unwrap();
        prop_assert!(wv.symplectic_residual() < 1e-10, "symplectic residual {}", wv.symplectic_residual());
        let mu_min = wv.mu().iter().map(|z| z.norm()).fold(1.0, f64::min);
        let tl = (100.0 * f64::EPSILON / (mu_min * mu_min)).clamp(1e-8, CEILING);
        let lapack = m.clone().with_solver(SolverChoice::Lapack).unwrap();
        let h = lapack.physical_receptance(w).unwrap();
        let scale = h.iter().map(|z| z.norm()).fold(0.0, f64::max);
        prop_assert!(h.iter().all(|z| z.re.is_finite() && z.im.is_finite()));
        for r in 0..h.nrows() {
            for c in 0..r {
                prop_assert!((h[[r, c]] - h[[c, r]]).norm() < tl * scale, "({r},{c}) at {f} Hz, |mu_min| {mu_min:e}: {:e}", (h[[r, c]] - h[[c, r]]).norm() / scale);
            }
        }
        let a = lapack.transfer(w).unwrap();
        let kernel = m.clone().with_solver(SolverChoice::TwoDofKernel).unwrap();
        let b = kernel.transfer_array(w);
        prop_assert!(b.is_ok(), "the fast path declined at {f} Hz, |mu_min| {mu_min:e}: {:?}", b.err());
        let b = b.unwrap().h;
        for r in 0..OUTPUTS {
            let sc = (0..4).map(|c| a.h[[r, c]].norm()).fold(1e-300, f64::max);
            for c in 0..4 {
                prop_assert!((a.h[[r, c]] - b[r][c]).norm() < tl * sc, "row {r} at {f} Hz, |mu_min| {mu_min:e}");
            }
        }
        let p = m.psd(&railvib::irregularity::PaperComposite::new(), kmh / 3.6, &[f], &[railvib::coupled::Response::CAR_BODY_ACCELERATION, railvib::coupled::Response::WheelForce(0)]).unwrap();
        prop_assert!(p.fallbacks.is_empty(), "fallbacks {:?}", p.fallbacks);
        prop_assert!(p.psds.iter().all(|x| x.values[0].is_finite() && x.values[0] >= 0.0));
    }
}

/// Conditioning: X_a (unit columns) is worst where a wave cuts on, at the 64.7 Hz edge of the
/// pass band of Fig. 4 — unbounded undamped at the cut-on itself, ~14 or less with ν ≥ 0.01
/// over 0.5–5000 Hz, median ≈ 3 at ν = 0.2
/// (where |μ1| = |μ2| the two waves are a conjugate pair with distinct eigenvectors, so that band
/// is harmless for this track). With ν = 0.002 the receptances there, computed from orthonormal
/// subspace bases rather than X_a⁻¹, match a long finite chain in c64 to 1e-9 relative; the chain
/// is long enough for the slowest wave to decay below 1e-12 before it returns from the ends.
#[test]
fn conditioning_at_the_band_edge() {
    let p = railvib::track::TrackParams::default().with_loss_angle(0.002);
    let track = Track::<c64>::new(&p).unwrap();
    let (f_worst, cond) = (0..600)
        .map(|i| 63.5 + i as f64 * 0.005)
        .map(|f| (f, track.cell().waves(2.0 * PI * f).unwrap().xa_condition()))
        .max_by(|a, b| a.1.total_cmp(&b.1))
        .unwrap();
    // ≈ 20 at ν = 0.002, against ≈ 3 over most of the band (the README's figures)
    assert!(
        (15.0..30.0).contains(&cond) && (64.0..65.5).contains(&f_worst),
        "worst conditioning {cond} at {f_worst} Hz"
    );
    let conds = |nu: f64, f0: f64, f1: f64, n: usize| -> Vec<f64> {
        let t =
            Track::<c64>::new(&railvib::track::TrackParams::default().with_loss_angle(nu)).unwrap();
        (0..n)
            .map(|i| f0 * (f1 / f0).powf(i as f64 / (n - 1) as f64))
            .map(|f| t.cell().waves(2.0 * PI * f).unwrap().xa_condition())
            .collect()
    };
    let max = |v: &[f64]| v.iter().copied().fold(0.0, f64::max);
    // undamped, the condition grows without bound at the cut-on itself (a double μ = −1): on
    // a 5 mHz grid it reaches ~190; with ν ≥ 0.01 it stays ≤ 14 over 0.5–5000 Hz; at the
    // paper's ν = 0.2 its median over the band is about 3
    let undamped = max(&conds(0.0, 63.5, 66.5, 600));
    let nu01 = max(&conds(0.01, 0.5, 5000.0, 2000));
    let mut typical = conds(0.2, 0.5, 5000.0, 401);
    typical.sort_by(f64::total_cmp);
    let median = typical[200];
    assert!(undamped > 100.0, "undamped worst {undamped}");
    assert!(nu01 <= 14.0, "nu = 0.01 worst {nu01}");
    assert!(median <= 4.0, "median at nu = 0.2: {median}");
    let w = 2.0 * PI * f_worst;
    let ch = track.solve(w).unwrap();
    let mu_max = ch
        .waves()
        .unwrap()
        .mu()
        .iter()
        .map(|z| z.norm())
        .fold(0.0, f64::max);
    // decay to 1e-12 on the way out and back, beyond the farthest point (cell 33)
    let half = ((1e-12f64.ln() / mu_max.ln()) / 2.0).ceil() as i64 + 40;
    assert!(half < 200_000, "{half}");
    let fin = railvib::periodic::FiniteChain::new(track.cell().clone(), -half, (2 * half) as usize)
        .unwrap();
    let fs = fin.solve(w).unwrap();
    for (x1, x2) in [(0.27, 0.27), (0.27, 2.67), (0.0, 18.27), (-1.1, 0.4)] {
        let (a, b) = (track.rail_point(x1), track.rail_point(x2));
        let gi = ch.receptance(&ch.prepare(&a), &ch.prepare(&b));
        let gf = fs.receptance(&a, &b).unwrap();
        let scale = ch.receptance(&ch.prepare(&a), &ch.prepare(&a)).norm();
        assert!(
            (gi - gf).norm() < 1e-9 * scale,
            "f = {f_worst} Hz (cond {cond:.1e}), ({x1}, {x2}): {gi} vs {gf}"
        );
    }
}

proptest! {
    #![proptest_config(config(32))]

    /// c32 against c64 over the ±50 % envelope (ν in [0, 0.5]), per output, on what an engineer
    /// reads: the σ of
    /// car-body and bogie-1 acceleration and wheel-1 force over 0.5–500 Hz (300 log-spaced
    /// points) at a random speed. Tolerances: 1e-2 for the accelerations, 5e-2 for the force
    /// (single precision loses digits in the contact's cancellation u_rail + r − u_w ≪ r). A
    /// per-frequency, per-row comparison is not meaningful in c32: a response far below its own
    /// peak (the car body at kHz, ~1e-10 of it) comes out of cancellations and carries no digits.
    /// At the ±90 % corner (every track mass ×0.1) c32 misses the body σ by ~1 %: c32 is for
    /// tracks near the paper's, and the README says so.
    #[test]
    fn c32_agrees_with_c64_over_the_envelope(t in track_params(), off in 0.0..1.0f64, kmh in 20.0..400.0f64) {
        let v = railvib::vehicle::VehicleParams::default();
        let f = railvib::stats::log_grid(0.5, 500.0, 300);
        let resp = [railvib::coupled::Response::CAR_BODY_ACCELERATION, railvib::coupled::Response::BOGIE1_ACCELERATION, railvib::coupled::Response::WheelForce(0)];
        let sp = railvib::irregularity::PaperComposite::new();
        let a = CoupledModel::<c64>::new(&v, &t, off * t.sleeper_spacing).unwrap().psd(&sp, kmh / 3.6, &f, &resp).unwrap().psds;
        let b = CoupledModel::<railvib::c32>::new(&v, &t, off * t.sleeper_spacing).unwrap().psd(&sp, kmh / 3.6, &f, &resp).unwrap().psds;
        for (k, tl) in [1e-2, 1e-2, 5e-2].iter().enumerate() {
            let (x, y) = (a[k].std(), b[k].std());
            prop_assert!((x - y).abs() < tl * x, "{}: c64 {x} vs c32 {y}", a[k].name);
        }
    }
}
