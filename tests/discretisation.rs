//! What a Monte Carlo run estimates (issue: Monte Carlo that knows its bias): the Newmark
//! recurrence's own transfer function, checked against the time domain step by step, and the
//! run's expectation on the profile's lines, checked against an independent line sum.

use crate::common::harmonic::{amplitude, drive};
use railvib::c64;
use railvib::coupled::{CoupledModel, TrackModel};
use railvib::time::{newmark_frequency, FixedContact};
use railvib::track::{Damping, TrackParams};
use railvib::vehicle::VehicleParams;
use std::f64::consts::PI;

/// The fixed-contact recurrence driven by `r_j(t_n) = sin ω t_n` at 16 steps a period (the
/// default step at the band's top) settles to the frequency-domain transfer of the same finite
/// track at the warped frequency `ω̃ = (2/h) tan(ωh/2)`, accelerations scaled by `ω̃²`: the
/// Newmark recurrence's transfer function, exactly. Against `ω` itself the same comparison is
/// off by the integrator's dispersion (percent here). Car-body and bogie-1 accelerations and the
/// four wheelset forces at 3, 30 and 81 Hz; 30 m margins on both sides. Tolerance 1e-6: what the
/// transient left after the settling time and the least-squares fit over whole periods leave
/// (the fit's leakage from a transient decaying over > 50 periods).
#[test]
fn the_recurrence_responds_at_the_warped_frequency() {
    let track = TrackParams {
        damping: Damping::Viscous,
        ..TrackParams::default()
    };
    let v = VehicleParams::default();
    let model = CoupledModel::<c64>::new(&v, &track, 0.27)
        .unwrap()
        .with_track_model(TrackModel::Fem { margin: 30.0 })
        .unwrap();
    for (f, j) in [(3.0, 0usize), (30.0, 2), (81.0, 1)] {
        let w = 2.0 * PI * f;
        let h = 1.0 / (f * 16.0);
        let sys = FixedContact::new(&v, &track, 0.27, 30.0, 100.0 / 3.6, h).unwrap();
        let settle = (((30.0 * f).ceil() / f + 20.0) / h).round() as usize;
        let steps = ((settle as f64 * h + 20.0 / f.min(10.0)) * f).round() as usize * 16;
        let hist = drive(&sys, w, j, steps, settle);
        let wt = newmark_frequency(w, h);
        let expect_at = |om: f64| {
            let hf = model.transfer(om).unwrap().h;
            [
                -om * om * hf[[0, j]],
                -om * om * hf[[2, j]],
                hf[[FixedContact::force_row(0), j]],
                hf[[FixedContact::force_row(1), j]],
                hf[[FixedContact::force_row(2), j]],
                hf[[FixedContact::force_row(3), j]],
            ]
        };
        let (warped, plain) = (expect_at(wt), expect_at(w));
        let mut worst_plain: f64 = 0.0;
        for k in 0..6 {
            let series: Vec<(f64, f64)> = hist.iter().map(|(t, y)| (*t, y[k])).collect();
            let got = amplitude(&series, w);
            let e = warped[k] * c64::new(0.0, -1.0);
            let rel = (got - e).norm() / e.norm();
            assert!(
                rel < 1e-6,
                "{f} Hz, wheel {j}, output {k}: {got} vs {e} ({rel:e})"
            );
            let p = plain[k] * c64::new(0.0, -1.0);
            worst_plain = worst_plain.max((got - p).norm() / p.norm());
        }
        // the dispersion is visible against the unwarped transfer
        assert!(worst_plain > 1e-3, "{f} Hz: {worst_plain:e}");
    }
}
/// A Monte Carlo run's exact expectation, checked and used: the paper's vehicle and track
/// (viscous damping) at 100 km/h, linear fixed contact, 2–200 Hz, 24 samples of 8 s after 1.5 s.
/// - `expected_mean_squares`' sum on the profile's lines with `ω` (its `lines`) equals the same
///   sum written here from `CoupledModel::psd` on the lines' frequencies (1e-12: the same
///   transfers summed in another order);
/// - the run's σ is within 3 standard errors of the discretised expectation, for every
///   response;
/// - and the comparison has power: against the expectation of a deliberately wrong model (a
///   railpad 5 % stiffer, which moves the wheel forces' σ by about 1 %), some wheel force is more
///   than 3 standard errors away.
///
/// Measured: every response within 0.55 standard errors of the expectation (standard errors
/// 0.2–0.8 %); the wrong model 5.1 standard errors away (at 12 samples it was 3.3: too close to
/// the line to show power, hence 24).
#[test]
#[allow(clippy::needless_range_loop)] // seven parallel arrays indexed by response
fn monte_carlo_estimates_its_exact_expectation_and_rejects_a_wrong_model() {
    use railvib::time::{expected_mean_squares, MonteCarlo, SIMULATED, SIMULATED_RESPONSES};
    let track = TrackParams {
        damping: Damping::Viscous,
        ..TrackParams::default()
    };
    let v = VehicleParams::default();
    let speed = 100.0 / 3.6;
    let spectrum = railvib::irregularity::PaperComposite::new();
    let band = (2.0, 200.0);
    let mc = MonteCarlo {
        band_hz: band,
        duration_s: 8.0,
        warm_up_s: 1.5,
        samples: 24,
        seed: 12,
    };
    let h = 1.0 / (16.0 * band.1);
    let sys = FixedContact::new(&v, &track, 0.27, 30.0, speed, h).unwrap();
    let r = mc.run(&sys, &spectrum, true, &|_, _| {}).unwrap();
    let model = CoupledModel::<c64>::new(&v, &track, 0.27).unwrap();
    let e = expected_mean_squares(&model, &spectrum, &mc, h, speed, true).unwrap();
    // the line sum written out from PEM's PSDs on the profile's lines
    let (steps, _) = mc.steps(h);
    let line_sums = crate::common::harmonic::line_mean_squares(
        &model,
        &spectrum,
        speed,
        band,
        steps as f64 * h,
        &SIMULATED_RESPONSES,
    );
    let wrong_track = TrackParams {
        railpad_stiffness: 1.05 * track.railpad_stiffness,
        ..track
    };
    let wrong = CoupledModel::<c64>::new(&v, &wrong_track, 0.27).unwrap();
    let ew = expected_mean_squares(&wrong, &spectrum, &mc, h, speed, true).unwrap();
    let mut worst_wrong: f64 = 0.0;
    for k in 0..7 {
        let lines = line_sums[k];
        assert!(
            (e.lines[k] / lines - 1.0).abs() < 1e-12,
            "{}: {} vs {lines}",
            SIMULATED[k],
            e.lines[k]
        );
        let (got, se) = (r.std[k], r.std_standard_error[k]);
        let want = e.discretised[k].sqrt();
        let z = (got - want) / se;
        assert!(
            z.abs() <= 3.0,
            "{}: {got} ± {se} vs {want} ({z:.2} SE)",
            SIMULATED[k]
        );
        if k >= 3 {
            worst_wrong = worst_wrong.max(((got - ew.discretised[k].sqrt()) / se).abs());
        }
    }
    assert!(
        worst_wrong > 3.0,
        "a 5 % stiffer railpad passes: {worst_wrong:.2} SE"
    );
}

/// `simulation.json` states the run's discretisation: the expectation it estimates and the
/// two biases that split its distance from PEM (which add up); null with a warning for the
/// moving mode, whose bias is not known.
#[test]
fn simulation_json_states_the_discretisation() {
    let base = "[track]\ndamping = \"viscous\"\n[analysis]\nf_min_hz = 2.0\nf_max_hz = 20.0\n[simulation]\nduration_s = 0.5\nwarm_up_s = 0.2\nsamples = 2\n";
    let run = |extra: &str| {
        let sc = railvib::study::Scenario::from_toml_str(
            &format!("{base}{extra}"),
            "t.toml",
            std::path::Path::new("."),
        )
        .unwrap();
        sc.simulate(false, &|_, _| {}).unwrap()
    };
    let r = run("");
    let j = r.json();
    let d = &j["discretisation"];
    for name in railvib::time::SIMULATED {
        let e = d["expected_std"][name].as_f64().unwrap();
        let p = j["pem_std"][name].as_f64().unwrap();
        let (ts, pr) = (
            d["time_step_bias"][name].as_f64().unwrap(),
            d["profile_bias"][name].as_f64().unwrap(),
        );
        assert!(e > 0.0 && ts != 0.0 && pr != 0.0, "{name}");
        assert!((e - p - ts - pr).abs() <= 1e-12 * e, "{name}");
    }
    assert!(j["warnings"].is_array());
    // a warning names a response exactly when its bias (expected_std − pem_std) exceeds its
    // sampling error: at the default step (none expected at 2 × 0.5 s) and at a step of
    // 0.02 s, 2.5 rad a step at 20 Hz, whose bias must exceed the sampling error somewhere
    let names_exactly_the_biased = |j: &serde_json::Value| -> usize {
        let w: Vec<&str> = j["warnings"]
            .as_array()
            .unwrap()
            .iter()
            .map(|x| x.as_str().unwrap())
            .collect();
        let mut biased = 0;
        for name in railvib::time::SIMULATED {
            let bias = j["discretisation"]["expected_std"][name].as_f64().unwrap()
                - j["pem_std"][name].as_f64().unwrap();
            let se = j["std_standard_error"][name].as_f64().unwrap();
            let named = w.iter().any(|m| m.starts_with(&format!("{name}:")));
            assert_eq!(
                named,
                bias.abs() > se,
                "{name}: bias {bias:e}, error {se:e}: {w:?}"
            );
            if named {
                assert!(w.iter().any(|m| m.contains("simulation.time_step_s")));
                biased += 1;
            }
        }
        biased
    };
    names_exactly_the_biased(&j);
    let coarse = run("time_step_s = 0.02\n").json();
    assert!(
        names_exactly_the_biased(&coarse) > 0,
        "{}",
        coarse["warnings"]
    );
    let moving = run("mode = \"moving\"\n");
    let j = moving.json();
    assert!(j["discretisation"].is_null());
    assert!(j["warnings"][0].as_str().unwrap().contains("not estimated"));
}
/// The issue's case — the paper's vehicle and track with viscous damping, 0.5–1000 Hz at
/// 100 km/h, 8 × 60 s after 1.5 s, the default step 1/(16 f_max) — where Monte Carlo gave the
/// wheel-1 force σ 17 301 ± 4 N against PEM's 17 273 N: its expectation is 17 295 N (so the run
/// was 1.6 standard errors from what it estimates, not 7 from PEM), the time step's bias is
/// about 0.12 % and second order (a quarter at half the step), and the profile's lines move it
/// by under 1e-4. Asserted: the bias at the default step between 0.08 % and 0.16 %, its ratio to
/// the half step's in [3.5, 4.5], the profile's share below 1e-4 of PEM.
#[test]
fn the_issues_bias_is_the_time_step() {
    use railvib::coupled::filon::{variances, BandVariance};
    use railvib::coupled::Response;
    use railvib::time::{expected_mean_squares, MonteCarlo};
    let track = TrackParams {
        damping: Damping::Viscous,
        ..TrackParams::default()
    };
    let v = VehicleParams::default();
    let speed = 100.0 / 3.6;
    let spectrum = railvib::irregularity::PaperComposite::new();
    let mc = MonteCarlo {
        band_hz: (0.5, 1000.0),
        duration_s: 60.0,
        warm_up_s: 1.5,
        samples: 8,
        seed: 1,
    };
    let model = CoupledModel::<c64>::new(&v, &track, 0.27).unwrap();
    let pem = variances(
        &model,
        &spectrum,
        speed,
        &[BandVariance::new(Response::WheelForce(0), 0.5, 1000.0)],
        0.5,
        true,
    )
    .unwrap()
    .values[0]
        .sqrt();
    let e1 = expected_mean_squares(&model, &spectrum, &mc, 1.0 / 16000.0, speed, true).unwrap();
    let e2 = expected_mean_squares(&model, &spectrum, &mc, 1.0 / 32000.0, speed, true).unwrap();
    let bias = |e: &railvib::time::Expectation| e.discretised[3].sqrt() / e.lines[3].sqrt() - 1.0;
    let (b1, b2) = (bias(&e1), bias(&e2));
    assert!((8e-4..1.6e-3).contains(&b1), "{b1:e}");
    assert!((3.5..4.5).contains(&(b1 / b2)), "{b1:e} / {b2:e}");
    assert!((e1.lines[3].sqrt() / pem - 1.0).abs() < 1e-4);
}

/// The expectation is refused, by name, for a step at or beyond the band's Nyquist limit
/// (`tan(ωh/2)` has its pole at `ωh = π`), and computed just inside it.
#[test]
fn the_expectation_refuses_a_step_beyond_nyquist() {
    use railvib::time::{expected_mean_squares, MonteCarlo};
    let track = TrackParams {
        damping: Damping::Viscous,
        ..TrackParams::default()
    };
    let model = CoupledModel::<c64>::new(&VehicleParams::default(), &track, 0.27).unwrap();
    let mc = MonteCarlo {
        band_hz: (2.0, 50.0),
        duration_s: 1.0,
        warm_up_s: 0.1,
        samples: 1,
        seed: 1,
    };
    let sp = railvib::irregularity::PaperComposite::new();
    for h in [1.0 / 100.0, 1.0 / 60.0, f64::NAN] {
        let e = expected_mean_squares(&model, &sp, &mc, h, 27.0, false).unwrap_err();
        assert!(e.to_string().contains("time_step"), "{h}: {e}");
    }
    let ok = expected_mean_squares(&model, &sp, &mc, 1.0 / 101.0, 27.0, false).unwrap();
    assert!(ok.discretised.iter().all(|x| x.is_finite() && *x > 0.0));
}
