//! The time domain: Newmark's average-acceleration method against closed forms, and the coupled
//! vehicle on the finite track with fixed contacts against the frequency-domain transfer.

use railvib::c64;
use railvib::coupled::CoupledModel;
use railvib::time::{newmark_step, FixedContact, NewmarkSystem, State};
use railvib::track::{Damping, TrackParams};
use railvib::vehicle::VehicleParams;
use std::f64::consts::PI;

/// A single-dof oscillator `m ü + c u̇ + k u = f`.
struct Sdof {
    m: f64,
    c: f64,
    k: f64,
    h: f64,
}

impl NewmarkSystem for Sdof {
    fn len(&self) -> usize {
        1
    }
    fn step(&self) -> f64 {
        self.h
    }
    fn apply_mass(&self, x: &[f64], y: &mut [f64]) {
        y[0] = self.m * x[0];
    }
    fn apply_damping(&self, x: &[f64], y: &mut [f64]) {
        y[0] = self.c * x[0];
    }
    fn solve_effective(&self, x: &mut [f64]) {
        x[0] /= self.k + 2.0 / self.h * self.c + 4.0 / (self.h * self.h) * self.m;
    }
}

/// Free vibration of a damped oscillator from `u = 1` against `e^{−ζωt}(cos ω_d t + ζω/ω_d sin ω_d t)`
/// over two periods; the error falls at second order (observed rate asserted in [1.9, 2.1]).
#[test]
fn free_vibration_converges_at_second_order() {
    let (m, k, zeta) = (2.0, 2.0 * (2.0 * PI * 3.0f64).powi(2), 0.05);
    let w = (k / m).sqrt();
    let c = 2.0 * zeta * m * w;
    let wd = w * (1.0 - zeta * zeta).sqrt();
    let t_end = 2.0 * 2.0 * PI / w;
    let err = |steps: usize| {
        let s = Sdof {
            m,
            c,
            k,
            h: t_end / steps as f64,
        };
        let mut st = State {
            u: vec![1.0],
            v: vec![0.0],
            a: vec![-k / m],
        };
        let mut worst = 0.0f64;
        for n in 1..=steps {
            newmark_step(&s, &mut st, &[0.0]);
            let t = n as f64 * s.h;
            let exact = (-zeta * w * t).exp() * ((wd * t).cos() + zeta * w / wd * (wd * t).sin());
            worst = worst.max((st.u[0] - exact).abs());
        }
        worst
    };
    let (e1, e2) = (err(400), err(800));
    let rate = (e1 / e2).log2();
    assert!((1.9..=2.1).contains(&rate), "rate {rate} ({e1:e}, {e2:e})");
    assert!(e2 < 1e-3, "{e2}");
}

/// Undamped, the average-acceleration method conserves `½ m v² + ½ k u²`: over 10⁵ steps of
/// ω h = 0.3 the drift is rounding only (a random walk of ~1e-16 per step; measured 3e-11,
/// asserted 1e-9).
#[test]
fn undamped_energy_is_conserved() {
    let (m, k): (f64, f64) = (1.5, 600.0);
    let h = 0.3 / (k / m).sqrt();
    let s = Sdof { m, c: 0.0, k, h };
    let mut st = State {
        u: vec![0.01],
        v: vec![0.2],
        a: vec![-k / m * 0.01],
    };
    let e0 = 0.5 * m * 0.04 + 0.5 * k * 1e-4;
    for _ in 0..100_000 {
        newmark_step(&s, &mut st, &[0.0]);
    }
    let e = 0.5 * m * st.v[0].powi(2) + 0.5 * k * st.u[0].powi(2);
    assert!((e - e0).abs() < 1e-9 * e0, "{e} vs {e0}");
}

/// A harmonic load `sin ωt` on a damped oscillator: after the transient, the amplitude is
/// `1/|k − mω² + icω|` to the method's period error `(ωh)²/12 = 5e-5`, magnified about 3.6×
/// by the resonance at 5 Hz next to the 4 Hz load (measured 1.5e-4, asserted 5e-4).
#[test]
fn forced_response_matches_the_closed_form() {
    let (m, k, c) = (1.0, (2.0 * PI * 5.0f64).powi(2), 6.0);
    let w = 2.0 * PI * 4.0;
    let h = 1e-3;
    let s = Sdof { m, c, k, h };
    let mut st = State::rest(1);
    let steps = 20_000;
    let (mut a, mut b, mut n2) = (0.0, 0.0, 0.0);
    for n in 1..=steps {
        let t = n as f64 * h;
        newmark_step(&s, &mut st, &[(w * t).sin()]);
        if n > steps / 2 {
            a += st.u[0] * (w * t).cos();
            b += st.u[0] * (w * t).sin();
            n2 += 1.0;
        }
    }
    let amp = 2.0 * (a * a + b * b).sqrt() / n2;
    let want = 1.0 / c64::new(k - m * w * w, c * w).norm();
    assert!((amp / want - 1.0).abs() < 5e-4, "{amp} vs {want}");
}

/// The fixed-contact system driven by `r_j(t) = sin ωt` under one wheelset settles to the
/// frequency-domain transfer of the same model (viscous damping, symplectic infinite track):
/// `Ŷ = −i H_rj`. Compared for the car-body and bogie-1 accelerations and the four wheelset
/// forces at 3, 30 and 81 Hz (200 steps per period; 30 m margins). The two models differ by the
/// integrator's dispersion, `(ωh)²/12 = 8e-5` magnified near the coupled resonances, and by the
/// finite track's ends: measured ≤ 9.3e-4 relative, asserted 2e-3.
#[test]
fn fixed_contact_steady_state_is_the_transfer() {
    let track = TrackParams {
        damping: Damping::Viscous,
        ..TrackParams::default()
    };
    let v = VehicleParams::default();
    let model = CoupledModel::<c64>::new(&v, &track, 0.27).unwrap();
    for (f, j) in [(3.0, 0usize), (30.0, 2), (81.0, 1)] {
        let w = 2.0 * PI * f;
        let h = 1.0 / (f * 200.0);
        let sys = FixedContact::new(&v, &track, 0.27, 30.0, 100.0 / 3.6, h).unwrap();
        let settle = (3.0 * f).ceil() / f + 2.0; // whole periods after 2 s of transient
        let total = settle + 10.0 / f.min(10.0);
        let steps = (total / h).round() as usize;
        let hist = crate::common::harmonic::drive(&sys, w, j, steps, (settle / h).round() as usize);
        let h_fd = model.transfer(w).unwrap().h;
        let want = [
            -w * w * h_fd[[0, j]],
            -w * w * h_fd[[2, j]],
            h_fd[[FixedContact::force_row(0), j]],
            h_fd[[FixedContact::force_row(1), j]],
            h_fd[[FixedContact::force_row(2), j]],
            h_fd[[FixedContact::force_row(3), j]],
        ];
        for (k, wk) in want.iter().enumerate() {
            let series: Vec<(f64, f64)> = hist.iter().map(|(t, y)| (*t, y[k])).collect();
            let got = crate::common::harmonic::amplitude(&series, w);
            let expect = wk * c64::new(0.0, -1.0);
            let rel = (got - expect).norm() / expect.norm();
            assert!(
                rel < 2e-3,
                "{f} Hz, wheel {j}, output {k}: {got} vs {expect} ({rel:e})"
            );
        }
    }
}

/// Monte Carlo against PEM, the short version: the paper's vehicle, track (viscous damping)
/// and spectrum at 100 km/h, fixed contact, linear, band 2–200 Hz, 12 samples of 8 s after
/// 1.5 s from rest; every σ within three standard errors of PEM's (Filon, same model and band).
/// The profiles are periodic over the simulated 9.5 s, so their lines are 0.105 Hz apart: PEM
/// summed on those lines differs from the integral by at most 0.5 % (asserted 1 %), below one
/// standard error (0.2–1.4 %; asserted below 2 % so that the check has teeth). Measured: all
/// seven within 1.7 standard errors. The ensemble's Welch PSD (4 s Hann segments) against
/// PEM's PSD, octave by octave over 4–128 Hz, every response: within 3 standard errors of the
/// sample spread (35 comparisons; measured at most 2.8; standard errors 1–5 %).
#[test]
#[allow(clippy::needless_range_loop)] // seven parallel arrays indexed by response
fn monte_carlo_agrees_with_pem() {
    use railvib::time::{MonteCarlo, SIMULATED, SIMULATED_RESPONSES};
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
        samples: 12,
        seed: 12,
    };
    let sys = FixedContact::new(&v, &track, 0.27, 30.0, speed, 1.0 / (16.0 * band.1)).unwrap();
    let r = mc.run(&sys, &spectrum, true, &|_, _| {}).unwrap();
    let model = CoupledModel::<c64>::new(&v, &track, 0.27).unwrap();
    let bands: Vec<_> = SIMULATED_RESPONSES
        .iter()
        .map(|&resp| railvib::coupled::filon::BandVariance::new(resp, band.0, band.1))
        .collect();
    let pem =
        railvib::coupled::filon::variances(&model, &spectrum, speed, &bands, 0.5, true).unwrap();
    // the discrete expectation: PEM on the profile's lines
    let h = sys.time_step();
    let steps = ((mc.warm_up_s + mc.duration_s) / h).ceil();
    let lines = crate::common::harmonic::line_mean_squares(
        &model,
        &spectrum,
        speed,
        band,
        steps * h,
        &SIMULATED_RESPONSES,
    );
    for k in 0..7 {
        let p = pem.values[k].sqrt();
        let disc = lines[k].sqrt();
        // the discretisation's share: PEM on the profile's lines against the integral
        assert!(
            (disc / p - 1.0).abs() < 0.01,
            "{}: lines {disc} vs PEM {p}",
            SIMULATED[k]
        );
        let (got, se) = (r.std[k], r.std_standard_error[k]);
        assert!(
            se > 0.0 && se < 0.02 * p,
            "{}: standard error {se}",
            SIMULATED[k]
        );
        assert!(
            (got - p).abs() <= 3.0 * se,
            "{}: Monte Carlo {got} ± {se} vs PEM {p} ({:.2} standard errors)",
            SIMULATED[k],
            (got - p) / se
        );
    }
    // the fraction of time a wheel would leave the rail beside the Gaussian Φ(−P₀/σ): rare,
    // strongly correlated events, so only within a factor 3 (a sign error in the contact force
    // would give 0 or nearly 1)
    let p0 = v.static_wheel_load();
    for (i, frac) in r.loss_of_contact_fraction.iter().enumerate() {
        let gauss = railvib::indices::normal_cdf(-p0 / pem.values[3 + i].sqrt());
        assert!(
            *frac > gauss / 3.0 && *frac < 3.0 * gauss,
            "wheel {}: {frac:e} vs Gaussian {gauss:e}",
            i + 1
        );
    }
    // the ensemble's Welch PSD against PEM's PSD, octave by octave where the 4 s segments
    // resolve the response (0.25 Hz bins): per sample the ratio of the band sums, then mean ±
    // standard error across samples
    let om = &r.psd_omega;
    for (lo, hi) in [
        (4.0, 8.0),
        (8.0, 16.0),
        (16.0, 32.0),
        (32.0, 64.0),
        (64.0, 128.0),
    ] {
        let bins: Vec<usize> = (0..om.len())
            .filter(|&j| om[j] >= 2.0 * PI * lo && om[j] < 2.0 * PI * hi)
            .collect();
        let f: Vec<f64> = bins.iter().map(|&j| om[j] / (2.0 * PI)).collect();
        let target = model
            .psd(&spectrum, speed, &f, &SIMULATED_RESPONSES)
            .unwrap();
        for k in 0..7 {
            let t: f64 = target.psds[k].values.iter().sum();
            let ratios: Vec<f64> = r
                .psd_samples
                .iter()
                .map(|p| bins.iter().map(|&j| p[j][k]).sum::<f64>() / t)
                .collect();
            let m = ratios.len() as f64;
            let mean = ratios.iter().sum::<f64>() / m;
            let se =
                (ratios.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (m - 1.0) / m).sqrt();
            assert!(
                se > 0.0 && se < 0.06,
                "{lo}-{hi} Hz {}: standard error {se}",
                SIMULATED[k]
            );
            assert!(
                (mean - 1.0).abs() <= 3.0 * se,
                "{lo}-{hi} Hz {}: Welch / PEM {mean} ± {se}",
                SIMULATED[k]
            );
        }
    }
    // the first sample's record is kept, on the recorded steps
    assert_eq!(r.first.len(), (mc.duration_s / h).round() as usize);
}

/// The simulation's response names are summary.json's σ keys of the same responses (one naming
/// rule, `study::run::sigma_key`).
#[test]
fn simulated_names_are_the_summary_keys() {
    let names = railvib::study::run_responses();
    for (key, resp) in railvib::time::SIMULATED
        .iter()
        .zip(railvib::time::SIMULATED_RESPONSES)
    {
        let name = names.iter().find(|(r, _)| *r == resp).unwrap().1;
        assert_eq!(*key, railvib::study::run::sigma_key(name));
    }
}
