//! σ with error control (issue: every answer checked or refused): the adaptive Filon quadrature
//! of `coupled::filon` against a trapezoid converged on its own, for the cases where a fixed
//! panel width is wider than the integrand's peaks.
//!
//! The oracle shares no code with the quadrature: PEM PSDs from `coupled::sweep::psds` (the
//! sum `|Σ_j H_j e^{−iω t_j}|² S̃`, not the lag-separated form), integrated by the trapezoidal
//! rule in a variable `u` with `du/df = 1/(ρ f) + 1/Δ` (relative steps `ρ` at low frequency,
//! absolute steps `Δ` below the lags' ripple at high frequency), on 4N, 2N and N intervals of
//! one grid, extrapolated by Romberg's rule (errors `O(h²)`, `O(h⁴)` cancelled; the integrand
//! is smooth in `u` between the spectrum's jumps, where the grid breaks).

use railvib::c64;
use railvib::coupled::filon::{self, Accuracy, BandVariance};
use railvib::coupled::{CoupledModel, Response, TrackModel};
use railvib::irregularity::{IrregularitySpectrum, PaperComposite};
use railvib::track::TrackParams;
use railvib::vehicle::VehicleParams;
use std::f64::consts::PI;

/// The responses compared: car-body, bogie-1 and wheelset-1 accelerations, wheel-1 and
/// wheel-4 forces.
const RESPONSES: [Response; 5] = [
    Response::Acceleration(0),
    Response::Acceleration(2),
    Response::Acceleration(6),
    Response::WheelForce(0),
    Response::WheelForce(3),
];

/// Where the oracle's grid is fine: relative steps `rho` at low frequency, absolute steps
/// `delta` at high, and about `per_peak` points within each peak `(f_p, γ_p)` (Hz) of `peaks`.
struct Fineness {
    rho: f64,
    delta: f64,
    peaks: Vec<(f64, f64)>,
    per_peak: f64,
}

impl Fineness {
    fn smooth(rho: f64, delta: f64) -> Self {
        Self {
            rho,
            delta,
            peaks: Vec::new(),
            per_peak: 0.0,
        }
    }

    /// `u(f)`: `ln f / ρ + f / Δ + Σ_p (N/π) atan((f − f_p)/γ_p)`, smooth and increasing.
    fn u(&self, f: f64) -> f64 {
        f.ln() / self.rho
            + f / self.delta
            + self
                .peaks
                .iter()
                .map(|&(fp, g)| self.per_peak / PI * ((f - fp) / g).atan())
                .sum::<f64>()
    }

    /// `du/df`.
    fn du(&self, f: f64) -> f64 {
        1.0 / (self.rho * f)
            + 1.0 / self.delta
            + self
                .peaks
                .iter()
                .map(|&(fp, g)| self.per_peak / (PI * g) / (1.0 + ((f - fp) / g).powi(2)))
                .sum::<f64>()
    }
}

/// The lightly damped peaks `(f_n, ζ f_n)` (Hz) of the vehicle on its contact springs over
/// rigid rails, from the eigenvalues of its own 20×20 state matrix (for the oracle's grid).
fn rigid_track_peaks(vehicle: &VehicleParams) -> Vec<(f64, f64)> {
    use ndarray_linalg::{EigVals, Inverse};
    let v = railvib::vehicle::Vehicle::new(vehicle).unwrap();
    let n = v.mass().nrows();
    let mut k = v.stiffness().clone();
    for d in 6..10 {
        k[[d, d]] += v.contact_stiffness();
    }
    let minv = v.mass().inv().unwrap();
    let (mk, mc) = (minv.dot(&k), minv.dot(v.damping()));
    let mut a = ndarray::Array2::<f64>::zeros((2 * n, 2 * n));
    for i in 0..n {
        a[[i, n + i]] = 1.0;
        for j in 0..n {
            a[[n + i, j]] = -mk[[i, j]];
            a[[n + i, n + j]] = -mc[[i, j]];
        }
    }
    a.eigvals()
        .unwrap()
        .iter()
        .filter(|l| l.im > 0.0 && -l.re / l.norm() < 0.05)
        .map(|l| (l.norm() / (2.0 * PI), -l.re / (2.0 * PI)))
        .collect()
}

/// The converged trapezoid of the variance of each of [`RESPONSES`] over `[f0, f1]` Hz, and
/// the estimate of its error (the last Romberg correction).
fn trapezoid_oracle(
    model: &CoupledModel<c64>,
    spectrum: &dyn IrregularitySpectrum,
    speed: f64,
    (f0, f1): (f64, f64),
    fine: &Fineness,
) -> Vec<(f64, f64)> {
    let mut edges = vec![f0, f1];
    edges.extend(
        spectrum
            .breakpoints()
            .iter()
            .map(|om| om * speed / (2.0 * PI))
            .filter(|&f| f > f0 && f < f1),
    );
    edges.sort_by(f64::total_cmp);
    let u = |f: f64| fine.u(f);
    let mut total = vec![(0.0, 0.0); RESPONSES.len()];
    for w in edges.windows(2) {
        let (a, b) = (w[0] * (1.0 + 1e-12), w[1] * (1.0 - 1e-12));
        let (ua, ub) = (u(a), u(b));
        let n = (((ub - ua) / 4.0).ceil() as usize).max(2);
        let m = 4 * n;
        let du = (ub - ua) / m as f64;
        // f(u) by Newton's method from the previous point
        let mut f = Vec::with_capacity(m + 1);
        let mut x = a;
        for k in 0..=m {
            let target = ua + k as f64 * du;
            for _ in 0..50 {
                let step = (u(x) - target) / fine.du(x);
                x -= step;
                if step.abs() < 1e-15 * x {
                    break;
                }
            }
            f.push(if k == 0 {
                a
            } else if k == m {
                b
            } else {
                x
            });
        }
        let sweep =
            railvib::coupled::sweep::psds(model, spectrum, speed, &f, &RESPONSES, true, &|_, _| {})
                .unwrap();
        for (r, psd) in sweep.psds.iter().enumerate() {
            // ∫ S(ω) dω = ∫ S(ω(u)) 2π f'(u) du
            let g: Vec<f64> = f
                .iter()
                .zip(&psd.values)
                .map(|(&fk, &s)| s * 2.0 * PI / fine.du(fk))
                .collect();
            let trap = |stride: usize| {
                let h = du * stride as f64;
                let inner: f64 = (stride..m).step_by(stride).map(|k| g[k]).sum();
                h * (0.5 * (g[0] + g[m]) + inner)
            };
            let (t1, t2, t4) = (trap(4), trap(2), trap(1));
            let (r1, r2) = ((4.0 * t2 - t1) / 3.0, (4.0 * t4 - t2) / 3.0);
            let best = (16.0 * r2 - r1) / 15.0;
            total[r].0 += best;
            total[r].1 += (best - r2).abs();
        }
    }
    total
}

/// Filon's σ (default accuracy) against the oracle's, every response: the quadrature's
/// estimated relative error within its tolerance (it converged), its actual error within its
/// estimate, and its σ within `tolerance` (1e-6, the default) of the oracle's — where the
/// oracle's own error estimate is below a tenth of that, so the comparison can tell. c64 only:
/// the quadrature works in f64 whatever the model's scalar (the transfers are converted), and
/// a c32 model's transfers carry ~1e-6 of rounding of their own.
fn check(
    what: &str,
    model: &CoupledModel<c64>,
    spectrum: &dyn IrregularitySpectrum,
    speed: f64,
    band: (f64, f64),
    fine: &Fineness,
) {
    let accuracy = Accuracy::default();
    let bands: Vec<BandVariance> = RESPONSES
        .iter()
        .map(|&r| BandVariance::new(r, band.0, band.1))
        .collect();
    let v = filon::variances_to(model, spectrum, speed, &bands, &accuracy, true).unwrap();
    let oracle = trapezoid_oracle(model, spectrum, speed, band, fine);
    for (k, (&(want, err), (&got, &est))) in oracle
        .iter()
        .zip(v.values.iter().zip(&v.errors))
        .enumerate()
    {
        let tol = accuracy.tolerance;
        assert!(
            err <= 0.2 * tol * want,
            "{what}: the oracle has not converged: {err:e} of {want:e}"
        );
        assert!(v.converged, "{what}: the quadrature did not converge");
        assert!(est <= 2.0 * tol * got);
        // the estimate covers the error it makes (with the oracle's own)
        assert!(
            (got - want).abs() <= est + err,
            "{what} {:?}: error {:e} beyond the estimate {est:e}",
            RESPONSES[k],
            (got - want).abs()
        );
        let rel = (got.sqrt() / want.sqrt() - 1.0).abs();
        assert!(
            rel <= tol,
            "{what} {:?}: sigma {:e} vs {:e}: {rel:e}",
            RESPONSES[k],
            got.sqrt(),
            want.sqrt()
        );
    }
}

fn paper_model(vehicle: &VehicleParams, track: &TrackParams) -> CoupledModel<c64> {
    CoupledModel::<c64>::new(vehicle, track, 0.5 * track.sleeper_spacing).unwrap()
}

/// The ripple's step at `speed`: a fortieth of the period `V / d_max` of the lags' ripple.
fn ripple_step(speed: f64) -> f64 {
    speed / 20.4 / 40.0
}

/// Fig. 7's model: the wheelset on its Hertz spring over rigid rails resonates at 201 Hz with
/// about 0.3 % damping, narrower than an initial panel (relative width 0.016).
#[test]
fn rigid_track_at_160_kmh() {
    let v = VehicleParams::default();
    let model = paper_model(&v, &TrackParams::default())
        .with_track_model(TrackModel::Rigid)
        .unwrap();
    let speed = 160.0 / 3.6;
    let fine = Fineness {
        peaks: rigid_track_peaks(&v),
        per_peak: 200.0,
        ..Fineness::smooth(2e-4, ripple_step(speed))
    };
    check(
        "rigid 160 km/h",
        &model,
        &PaperComposite::new(),
        speed,
        (0.5, 1000.0),
        &fine,
    );
    // the README's figures (the fixed panels of before gave 5.158 m/s² and 651.9 kN)
    let bands = [
        BandVariance::new(Response::Acceleration(2), 0.5, 1000.0),
        BandVariance::new(Response::WheelForce(0), 0.5, 1000.0),
    ];
    let v = filon::variances(&model, &PaperComposite::new(), speed, &bands, 0.5, true).unwrap();
    let (bogie, force) = (v.values[0].sqrt(), v.values[1].sqrt());
    assert!((bogie - 5.0104).abs() < 5e-5, "bogie sigma {bogie}");
    assert!(
        (force - 634.86e3).abs() < 5.0,
        "wheel-1 force sigma {force}"
    );
}

/// Primary dampers at 1 % and 0.01 % of Table 1's: the wheelset's mode over rigid rails at
/// ζ ≈ 3e-5 and 3e-7, peaks 0.01 Hz and 1e-4 Hz wide. At 0.01 % the a posteriori rule alone
/// (no breaks at the poles) does not converge within a million solves; with them it takes
/// about 7500 (checked by hand: the same run without `pole_breaks_hz`).
#[test]
fn tiny_primary_damping_on_the_rigid_track() {
    for cp in [120.0, 1.2] {
        let v = VehicleParams {
            primary_damping: cp,
            ..VehicleParams::default()
        };
        let model = paper_model(&v, &TrackParams::default())
            .with_track_model(TrackModel::Rigid)
            .unwrap();
        let speed = 100.0 / 3.6;
        let fine = Fineness {
            peaks: rigid_track_peaks(&v),
            per_peak: 400.0,
            ..Fineness::smooth(2e-4, ripple_step(speed))
        };
        check(
            &format!("primary damping {cp}"),
            &model,
            &PaperComposite::new(),
            speed,
            (0.5, 1000.0),
            &fine,
        );
    }
}

/// A railpad ten times stiffer than Table 2's.
#[test]
fn stiff_railpad() {
    let t = TrackParams {
        railpad_stiffness: 1.56e9,
        ..TrackParams::default()
    };
    let model = paper_model(&VehicleParams::default(), &t);
    let speed = 100.0 / 3.6;
    check(
        "stiff railpad",
        &model,
        &PaperComposite::new(),
        speed,
        (0.5, 1000.0),
        &Fineness::smooth(2e-4, ripple_step(speed)),
    );
}

/// The FEM track with little damping (ν = 0.01): its finite length gives it modes of its own.
#[test]
fn lightly_damped_fem_track() {
    let t = TrackParams {
        loss_angle: 0.01,
        ..TrackParams::default()
    };
    let model = paper_model(&VehicleParams::default(), &t)
        .with_track_model(TrackModel::Fem { margin: 5.0 })
        .unwrap();
    let speed = 100.0 / 3.6;
    check(
        "fem nu 0.01",
        &model,
        &PaperComposite::new(),
        speed,
        (0.5, 300.0),
        &Fineness::smooth(2e-4, ripple_step(speed)),
    );
}

/// Speeds from a crawl to 600 km/h: the lags' ripples from 0.014 Hz to 8 Hz apart.
#[test]
fn speeds_from_1_to_600_kmh() {
    let model = paper_model(&VehicleParams::default(), &TrackParams::default());
    for (kmh, band) in [
        (1.0, (0.5, 30.0)),
        (20.0, (0.5, 200.0)),
        (300.0, (0.5, 1000.0)),
        (600.0, (0.5, 1000.0)),
    ] {
        let speed = kmh / 3.6;
        check(
            &format!("{kmh} km/h"),
            &model,
            &PaperComposite::new(),
            speed,
            band,
            &Fineness::smooth(2e-4, ripple_step(speed)),
        );
    }
}

/// Refinement that runs out of solves says so: the initial panels are evaluated, the result
/// is not converged, and some estimate is beyond the tolerance. A tolerance outside
/// `[1e-10, 1e-2]` is refused by name.
#[test]
fn a_quadrature_out_of_solves_says_so() {
    let model = paper_model(&VehicleParams::default(), &TrackParams::default())
        .with_track_model(TrackModel::Rigid)
        .unwrap();
    let speed = 160.0 / 3.6;
    let bands = [BandVariance::new(Response::WheelForce(0), 0.5, 1000.0)];
    let short = Accuracy {
        max_solves: 10,
        ..Accuracy::default()
    };
    let v =
        filon::variances_to(&model, &PaperComposite::new(), speed, &bands, &short, false).unwrap();
    assert!(!v.converged);
    assert!(v.errors[0] > 2.0 * short.tolerance * v.values[0], "{:?}", v);
    let full = filon::variances_to(
        &model,
        &PaperComposite::new(),
        speed,
        &bands,
        &Accuracy::default(),
        false,
    )
    .unwrap();
    assert!(full.converged && full.solves > v.solves);
    for tol in [0.0, 1e-11, 0.02, f64::NAN] {
        let bad = Accuracy {
            tolerance: tol,
            ..Accuracy::default()
        };
        let e = filon::variances_to(&model, &PaperComposite::new(), speed, &bands, &bad, false)
            .unwrap_err();
        assert!(e.to_string().contains("sigma_tolerance"), "{e}");
    }
}

/// The scenario key: honoured (a looser tolerance takes fewer solves, and `summary.json`
/// reports it, the errors and whether it converged) and bounded.
#[test]
fn sigma_tolerance_is_a_scenario_key() {
    let base = "[excitation]\nspeed_kmh = 160.0\n[analysis]\nmodel = \"rigid\"\npoints = 50\n";
    let run = |extra: &str| {
        let s = railvib::study::Scenario::from_toml_str(
            &format!("{base}sigma_tolerance = {extra}\n"),
            "t.toml",
            std::path::Path::new("."),
        )
        .unwrap();
        s.run::<c64>(false, &|_, _| {}).unwrap()
    };
    let (tight, loose) = (run("1e-8"), run("1e-3"));
    assert!(tight.integrals.solves > loose.integrals.solves);
    for r in [&tight, &loose] {
        let j = r.summary_json();
        assert_eq!(j["sigma_quadrature"]["converged"], true);
        let tol = j["sigma_quadrature"]["tolerance"].as_f64().unwrap();
        assert!(
            j["sigma_quadrature"]["max_relative_error"]
                .as_f64()
                .unwrap()
                <= tol
        );
        let e = j["std_error"]["wheel1_force_n"].as_f64().unwrap();
        let s = j["std"]["wheel1_force_n"].as_f64().unwrap();
        assert!(e > 0.0 && e <= tol * s, "{e} of {s}");
    }
    for bad in ["0.0", "1e-12", "0.5"] {
        let e = railvib::study::Scenario::from_toml_str(
            &format!("{base}sigma_tolerance = {bad}\n"),
            "t.toml",
            std::path::Path::new("."),
        )
        .unwrap_err();
        assert!(e.to_string().contains("sigma_tolerance"), "{e}");
    }
}

/// The pole breaks are the rigid-track peaks `f_n (1 + k ζ)`, `k = −2 … 2`, of the vehicle's own
/// state matrix written in this file (`rigid_track_peaks`, 1e-9 relative), and the wheelset's
/// hop on its contact spring is among them near `√(k_h / m_w) / 2π` ≈ 201 Hz.
#[test]
fn pole_breaks_are_the_lightly_damped_peaks() {
    let p = VehicleParams::default();
    let v = railvib::vehicle::Vehicle::new(&p).unwrap();
    let got = filon::pole_breaks_hz(&v).unwrap();
    let mut want: Vec<f64> = rigid_track_peaks(&p)
        .iter()
        .flat_map(|&(f, g)| (-2..=2).map(move |k| f + k as f64 * g))
        .collect();
    want.sort_by(f64::total_cmp);
    assert_eq!(got.len(), want.len());
    for (a, b) in got.iter().zip(&want) {
        assert!((a / b - 1.0).abs() < 1e-9, "{a} vs {b}");
    }
    let hop = (v.contact_stiffness() / p.wheelset_mass).sqrt() / (2.0 * PI);
    assert!(
        got.iter().any(|f| (f / hop - 1.0).abs() < 0.05),
        "{got:?} vs {hop}"
    );
}

/// `variances`' density is honoured: half the density, about half the initial solves.
#[test]
fn the_initial_density_is_honoured() {
    let model = paper_model(&VehicleParams::default(), &TrackParams::default());
    let bands = [BandVariance::new(Response::WheelForce(0), 0.5, 1000.0)];
    let sp = PaperComposite::new();
    let lean = Accuracy {
        tolerance: 1e-2,
        ..Accuracy::with_density(0.25)
    };
    let rich = Accuracy {
        tolerance: 1e-2,
        ..Accuracy::with_density(0.5)
    };
    let a = filon::variances_to(&model, &sp, 27.0, &bands, &lean, false).unwrap();
    let b = filon::variances_to(&model, &sp, 27.0, &bands, &rich, false).unwrap();
    let ratio = b.solves as f64 / a.solves as f64;
    assert!(
        (1.7..2.3).contains(&ratio),
        "{} vs {} solves",
        b.solves,
        a.solves
    );
    let c = filon::variances(&model, &sp, 27.0, &bands, 0.25, false).unwrap();
    let d = filon::variances(&model, &sp, 27.0, &bands, 0.5, false).unwrap();
    assert!(c.solves < d.solves, "{} vs {}", c.solves, d.solves);
}
