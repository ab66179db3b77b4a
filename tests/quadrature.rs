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
    let oracle = trapezoid_oracle(model, spectrum, speed, band, fine);
    compare(
        what,
        model,
        spectrum,
        speed,
        band,
        &oracle,
        &Accuracy::default(),
    );
}

/// [`check`]'s comparison at `accuracy`, against `oracle`'s `(variance, error)` per response;
/// returns the quadrature's result.
fn compare(
    what: &str,
    model: &CoupledModel<c64>,
    spectrum: &dyn IrregularitySpectrum,
    speed: f64,
    band: (f64, f64),
    oracle: &[(f64, f64)],
    accuracy: &Accuracy,
) -> filon::Variances {
    let bands: Vec<BandVariance> = RESPONSES
        .iter()
        .map(|&r| BandVariance::new(r, band.0, band.1))
        .collect();
    let v = filon::variances_to(model, spectrum, speed, &bands, accuracy, true).unwrap();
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
    v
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

// ---------------------------------------------------------------------------------------------
// The undamped track (ν = 0). Its rail receptance has square-root branch points at the band
// edges (where a wave cuts on), and just inside each stop band the coupled system has sharp
// peaks (a wheel on its contact spring over a rail whose receptance, real there, sweeps through
// every value near the edge; only the vehicle's dampers limit them). The oracle below shares no
// code with the quadrature or the track: the band edges from its own transfer matrix of the
// paper's cell (a Hermite beam element and the support chain, assembled here), the integral by
// adaptive Gauss–Kronrod (7, 15) panels in a variable that smooths the branch points.

/// The band edges (Hz) of the undamped one-element cell of `t` in `(f0, f1)`: where the number
/// of propagating wave pairs changes. Each cell transfer matrix `T` (4×4, symplectic) has
/// eigenvalues in pairs `μ, 1/μ`; `x = μ + 1/μ` solves `x² − tr(T) x + (e₂(T) − 2) = 0`, and a
/// pair propagates where its `x` is real in `[−2, 2]`.
fn undamped_band_edges(t: &TrackParams, (f0, f1): (f64, f64)) -> Vec<f64> {
    let (ei, m, l) = (
        t.rail_bending_stiffness,
        t.rail_mass_per_length,
        t.sleeper_spacing,
    );
    let (kp, kb, kf) = (
        t.railpad_stiffness,
        t.ballast_stiffness,
        t.subgrade_stiffness,
    );
    let (ms, mb) = (t.sleeper_mass, t.ballast_mass);
    let propagating = |f: f64| -> usize {
        let w2 = (2.0 * PI * f).powi(2);
        // the support's dynamic stiffness at the rail node: pad, sleeper, ballast, subgrade
        let ballast = kb - kb * kb / (kb + kf - mb * w2);
        let ks = kp - kp * kp / (kp + kb - ms * w2 - (kb - ballast));
        // Hermite element (w0, θ0, w1, θ1): stiffness and consistent mass, written out
        let k = [
            [12.0, 6.0 * l, -12.0, 6.0 * l],
            [6.0 * l, 4.0 * l * l, -6.0 * l, 2.0 * l * l],
            [-12.0, -6.0 * l, 12.0, -6.0 * l],
            [6.0 * l, 2.0 * l * l, -6.0 * l, 4.0 * l * l],
        ];
        let mm = [
            [156.0, 22.0 * l, 54.0, -13.0 * l],
            [22.0 * l, 4.0 * l * l, 13.0 * l, -3.0 * l * l],
            [54.0, 13.0 * l, 156.0, -22.0 * l],
            [-13.0 * l, -3.0 * l * l, -22.0 * l, 4.0 * l * l],
        ];
        let d = |r: usize, c: usize| ei / l.powi(3) * k[r][c] - w2 * m * l / 420.0 * mm[r][c];
        let block = |r0: usize, c0: usize| {
            [
                [d(r0, c0), d(r0, c0 + 1)],
                [d(r0 + 1, c0), d(r0 + 1, c0 + 1)],
            ]
        };
        let mut dll = block(0, 0);
        dll[0][0] += ks;
        let (dlr, drl, drr) = (block(0, 2), block(2, 0), block(2, 2));
        let mul = |a: [[f64; 2]; 2], b: [[f64; 2]; 2]| {
            let mut c = [[0.0; 2]; 2];
            for i in 0..2 {
                for j in 0..2 {
                    c[i][j] = a[i][0] * b[0][j] + a[i][1] * b[1][j];
                }
            }
            c
        };
        let det = dlr[0][0] * dlr[1][1] - dlr[0][1] * dlr[1][0];
        let inv = [
            [dlr[1][1] / det, -dlr[0][1] / det],
            [-dlr[1][0] / det, dlr[0][0] / det],
        ];
        // q_R = −D_LR⁻¹ D_LL q_L + D_LR⁻¹ p_L; p_R = −D_RL q_L − D_RR q_R
        let a11 = mul(inv, dll).map(|r| r.map(|v| -v));
        let a12 = inv;
        let drr_a11 = mul(drr, a11);
        let a21 = [
            [-drl[0][0] - drr_a11[0][0], -drl[0][1] - drr_a11[0][1]],
            [-drl[1][0] - drr_a11[1][0], -drl[1][1] - drr_a11[1][1]],
        ];
        let a22 = mul(drr, a12).map(|r| r.map(|v| -v));
        let mut tm = [[0.0; 4]; 4];
        for i in 0..2 {
            for j in 0..2 {
                tm[i][j] = a11[i][j];
                tm[i][j + 2] = a12[i][j];
                tm[i + 2][j] = a21[i][j];
                tm[i + 2][j + 2] = a22[i][j];
            }
        }
        let tr: f64 = (0..4).map(|i| tm[i][i]).sum();
        let tr2: f64 = (0..4)
            .flat_map(|i| (0..4).map(move |j| (i, j)))
            .map(|(i, j)| tm[i][j] * tm[j][i])
            .sum();
        let e2 = 0.5 * (tr * tr - tr2);
        let disc = tr * tr - 4.0 * (e2 - 2.0);
        if disc < 0.0 {
            return 0;
        }
        let s = disc.sqrt();
        [(tr + s) / 2.0, (tr - s) / 2.0]
            .iter()
            .filter(|x| x.abs() <= 2.0)
            .count()
    };
    let n = 20_000;
    let grid: Vec<f64> = (0..=n)
        .map(|k| f0 + (f1 - f0) * k as f64 / n as f64)
        .collect();
    let mut edges = Vec::new();
    for w in grid.windows(2) {
        let (mut a, mut b) = (w[0], w[1]);
        let pa = propagating(a);
        if propagating(b) == pa {
            continue;
        }
        while b - a > 1e-13 * b {
            let c = 0.5 * (a + b);
            if propagating(c) == pa {
                a = c;
            } else {
                b = c;
            }
        }
        edges.push(0.5 * (a + b));
    }
    edges
}

/// Gauss–Kronrod (7, 15) on `[-1, 1]`: the Kronrod nodes `x ≥ 0` with their weights, and the
/// Gauss weights of the odd-indexed nodes (QUADPACK's `qk15` constants).
const GK15_X: [f64; 8] = [
    0.991_455_371_120_812_6,
    0.949_107_912_342_758_5,
    0.864_864_423_359_769_1,
    0.741_531_185_599_394_4,
    0.586_087_235_467_691_1,
    0.405_845_151_377_397_2,
    0.207_784_955_007_898_5,
    0.0,
];
const GK15_WK: [f64; 8] = [
    0.022_935_322_010_529_22,
    0.063_092_092_629_978_55,
    0.104_790_010_322_250_18,
    0.140_653_259_715_525_92,
    0.169_004_726_639_267_9,
    0.190_350_578_064_785_4,
    0.204_432_940_075_298_9,
    0.209_482_141_084_727_83,
];
const GK15_WG: [f64; 4] = [
    0.129_484_966_168_869_7,
    0.279_705_391_489_276_7,
    0.381_830_050_505_118_9,
    0.417_959_183_673_469_4,
];

/// The 15 abscissae of a panel `[a, b]`, in the order of [`gk15_rule`]'s values.
fn gk15_nodes(a: f64, b: f64) -> [f64; 15] {
    let (c, h) = (0.5 * (a + b), 0.5 * (b - a));
    let mut x = [0.0; 15];
    for k in 0..7 {
        x[2 * k] = c - h * GK15_X[k];
        x[2 * k + 1] = c + h * GK15_X[k];
    }
    x[14] = c;
    x
}

/// Kronrod's and Gauss's integrals over a panel of half-width `h` from the values at
/// [`gk15_nodes`].
fn gk15_rule(h: f64, v: &[f64]) -> (f64, f64) {
    let (mut k, mut g) = (GK15_WK[7] * v[14], GK15_WG[3] * v[14]);
    for j in 0..7 {
        let pair = v[2 * j] + v[2 * j + 1];
        k += GK15_WK[j] * pair;
        if j % 2 == 1 {
            g += GK15_WG[j / 2] * pair;
        }
    }
    (h * k, h * g)
}

/// The constants are right: Kronrod exact to degree 22, Gauss to 13, Gauss inexact at 14.
#[test]
fn gauss_kronrod_constants_integrate_polynomials_exactly() {
    for p in 0..=22 {
        let v: Vec<f64> = gk15_nodes(-1.0, 1.0).iter().map(|x| x.powi(p)).collect();
        let exact = if p % 2 == 0 {
            2.0 / (p + 1) as f64
        } else {
            0.0
        };
        let (k, g) = gk15_rule(1.0, &v);
        assert!(
            (k - exact).abs() < 1e-14,
            "Kronrod, degree {p}: {k} vs {exact}"
        );
        if p <= 13 {
            assert!(
                (g - exact).abs() < 1e-14,
                "Gauss, degree {p}: {g} vs {exact}"
            );
        } else if p == 14 {
            assert!(
                (g - exact).abs() > 1e-6,
                "Gauss is exact at degree 14: wrong nodes"
            );
        }
    }
}

/// The variance of each of [`RESPONSES`] over `band` and its error bound, by adaptive
/// Gauss–Kronrod panels: the band cut at `breaks`, each piece `[a, b]` mapped from `t ∈ [0, 1]`
/// by `f = a + (b − a)(3t² − 2t³)` (a square root at either end becomes smooth in `t`), started
/// with panels narrower than half the lags' ripple period, and every panel whose `|K − G|` is
/// over its share bisected until the summed `|K − G|` of every response is under `target` of
/// its variance. Returns `(variance, Σ|K − G|)` per response.
#[allow(clippy::too_many_arguments)]
fn gauss_kronrod_oracle(
    model: &CoupledModel<c64>,
    spectrum: &dyn IrregularitySpectrum,
    speed: f64,
    band: (f64, f64),
    breaks: &[f64],
    ripple_hz: f64,
    target: f64,
    max_panels: usize,
) -> Vec<(f64, f64)> {
    let mut cuts = vec![band.0, band.1];
    cuts.extend(breaks.iter().copied().filter(|&f| f > band.0 && f < band.1));
    cuts.extend(
        spectrum
            .breakpoints()
            .iter()
            .map(|om| om * speed / (2.0 * PI))
            .filter(|&f| f > band.0 && f < band.1),
    );
    cuts.sort_by(f64::total_cmp);
    // a panel: (piece, t0, t1, values, errors)
    type Panel = (usize, f64, f64, Vec<f64>, Vec<f64>);
    let pieces: Vec<(f64, f64)> = cuts.windows(2).map(|w| (w[0], w[1])).collect();
    let map = |p: usize, t: f64| {
        let (a, b) = pieces[p];
        (
            a + (b - a) * t * t * (3.0 - 2.0 * t),
            (b - a) * 6.0 * t * (1.0 - t),
        )
    };
    let evaluate = |todo: &[(usize, f64, f64)]| -> Vec<Panel> {
        let mut f = Vec::with_capacity(15 * todo.len());
        let mut jac = Vec::with_capacity(15 * todo.len());
        for &(p, t0, t1) in todo {
            for t in gk15_nodes(t0, t1) {
                let (fk, dfdt) = map(p, t);
                f.push(fk);
                jac.push(dfdt);
            }
        }
        // the sweep wants ascending frequencies: evaluate sorted, then put back
        let mut order: Vec<usize> = (0..f.len()).collect();
        order.sort_by(|&i, &j| f[i].total_cmp(&f[j]));
        let sorted: Vec<f64> = order.iter().map(|&i| f[i]).collect();
        let sweep = railvib::coupled::sweep::psds(
            model,
            spectrum,
            speed,
            &sorted,
            &RESPONSES,
            true,
            &|_, _| {},
        )
        .unwrap();
        let mut values = vec![vec![0.0; f.len()]; RESPONSES.len()];
        for (r, psd) in sweep.psds.iter().enumerate() {
            for (k, &i) in order.iter().enumerate() {
                // ∫ S(ω) dω = ∫ S 2π (df/dt) dt
                values[r][i] = psd.values[k] * 2.0 * PI * jac[i];
            }
        }
        todo.iter()
            .enumerate()
            .map(|(n, &(p, t0, t1))| {
                let (mut v, mut e) = (Vec::new(), Vec::new());
                for vals in &values {
                    let (k, g) = gk15_rule(0.5 * (t1 - t0), &vals[15 * n..15 * n + 15]);
                    v.push(k);
                    e.push((k - g).abs());
                }
                (p, t0, t1, v, e)
            })
            .collect()
    };
    let mut todo = Vec::new();
    for (p, &(a, b)) in pieces.iter().enumerate() {
        let n = ((b - a) / (0.5 * ripple_hz)).ceil().max(4.0) as usize;
        todo.extend((0..n).map(|k| (p, k as f64 / n as f64, (k + 1) as f64 / n as f64)));
    }
    let mut panels = evaluate(&todo);
    let nr = RESPONSES.len();
    loop {
        let total: Vec<f64> = (0..nr)
            .map(|r| panels.iter().map(|p| p.3[r]).sum())
            .collect();
        let error: Vec<f64> = (0..nr)
            .map(|r| panels.iter().map(|p| p.4[r]).sum())
            .collect();
        if (0..nr).all(|r| error[r] <= target * total[r]) || panels.len() > max_panels {
            return (0..nr).map(|r| (total[r], error[r])).collect();
        }
        // bisect every panel over a tenth of its share of any response's target
        let share = 0.1 * target / panels.len() as f64;
        let (split, keep): (Vec<Panel>, Vec<Panel>) = panels
            .into_iter()
            .partition(|p| (0..nr).any(|r| p.4[r] > share * total[r]));
        let halves: Vec<(usize, f64, f64)> = split
            .iter()
            .flat_map(|&(p, t0, t1, _, _)| {
                let tm = 0.5 * (t0 + t1);
                [(p, t0, tm), (p, tm, t1)]
            })
            .collect();
        panels = keep;
        panels.extend(evaluate(&halves));
    }
}

/// The undamped track (ν = 0) of Table 2 under the paper's vehicle.
fn undamped_model() -> CoupledModel<c64> {
    let t = TrackParams {
        loss_angle: 0.0,
        ..TrackParams::default()
    };
    paper_model(&VehicleParams::default(), &t)
}

/// The undamped track's band edges over `band` (found by the oracle's own cell, `edges` of
/// them) and its Gauss–Kronrod variances at 100 km/h (panels up to `max_panels`).
fn undamped_oracle(
    band: (f64, f64),
    edges: usize,
    max_panels: usize,
) -> (Vec<f64>, Vec<(f64, f64)>) {
    let t = TrackParams {
        loss_angle: 0.0,
        ..TrackParams::default()
    };
    let found = undamped_band_edges(&t, band);
    assert_eq!(found.len(), edges, "band edges {found:?}");
    let speed = 100.0 / 3.6;
    let oracle = gauss_kronrod_oracle(
        &undamped_model(),
        &PaperComposite::new(),
        speed,
        band,
        &found,
        speed / 20.4,
        0.05 * Accuracy::default().tolerance,
        max_panels,
    );
    (found, oracle)
}

/// The undamped track over `band` at 100 km/h: Filon's σ at `accuracy` within the tolerance
/// of Gauss–Kronrod's `oracle`.
fn undamped_against(
    band: (f64, f64),
    oracle: &[(f64, f64)],
    accuracy: &Accuracy,
) -> filon::Variances {
    let what = format!("undamped {}-{} Hz", band.0, band.1);
    compare(
        &what,
        &undamped_model(),
        &PaperComposite::new(),
        100.0 / 3.6,
        band,
        oracle,
        accuracy,
    )
}

/// The undamped track over `band` at the default accuracy against its Gauss–Kronrod oracle;
/// returns the band edges.
fn undamped_against_gauss_kronrod(band: (f64, f64), edges: usize, max_panels: usize) -> Vec<f64> {
    let (found, oracle) = undamped_oracle(band, edges, max_panels);
    undamped_against(band, &oracle, &Accuracy::default());
    found
}

/// Over 30–80 Hz, across the band edges near 44 and 64.5 Hz.
#[test]
fn undamped_track_across_its_band_edges() {
    let edges = undamped_against_gauss_kronrod((30.0, 80.0), 2, 200_000);
    assert!(
        (edges[0] - 44.0).abs() < 1.0 && (edges[1] - 64.5).abs() < 1.0,
        "{edges:?}"
    );
}

/// Over 150–300 Hz, across the edges near 196 and 273 Hz, where the peaks inside the stop
/// bands are four decades above the pass band's level: the quadrature bisects its way to them.
#[test]
fn undamped_track_across_its_upper_band_edges() {
    undamped_against_gauss_kronrod((150.0, 300.0), 2, 400_000);
}

/// The full band of the undamped cases below, 0.5–350 Hz (five band edges).
const FULL_BAND: (f64, f64) = (0.5, 350.0);

/// The Gauss–Kronrod oracle of [`FULL_BAND`], computed once for the tests that share it.
fn full_band_oracle() -> &'static [(f64, f64)] {
    static ORACLE: std::sync::OnceLock<Vec<(f64, f64)>> = std::sync::OnceLock::new();
    ORACLE.get_or_init(|| undamped_oracle(FULL_BAND, 5, 400_000).1)
}

/// Over 0.5–350 Hz at the default accuracy: converged (in about 3.5e4 solves; 4.7e4 under the
/// former refinement, which shared each round's solves equally among its panels and evaluated
/// every refined panel afresh).
#[test]
fn undamped_track_from_half_a_hertz_to_350() {
    undamped_against(FULL_BAND, full_band_oracle(), &Accuracy::default());
}

/// Worst-first refinement converges within 4e4 solves on the full band, where the former one
/// stopped short (measured: 39 999 solves, not converged, the wheel-4 force's σ estimated
/// 5.8e-4 off), and its σ are within the tolerance of the oracle.
#[test]
fn undamped_track_converges_within_4e4_solves() {
    let budget = Accuracy {
        max_solves: 40_000,
        ..Accuracy::default()
    };
    let v = undamped_against(FULL_BAND, full_band_oracle(), &budget);
    assert!(v.converged && v.solves <= 40_000, "{} solves", v.solves);
}

/// Out of solves on the same band (1e4 solves, where it takes about 3.5e4), the quadrature
/// says it has not converged, and reports the error it reached: an estimate beyond the
/// tolerance (measured 6.7e-6 on the wheel-4 force's σ), which the actual error against the
/// oracle is within (measured 0.02–0.47 of the estimates; the estimates are not bounds in
/// general, see `Variances::converged`).
#[test]
fn undamped_track_out_of_solves_says_so() {
    let accuracy = Accuracy {
        max_solves: 10_000,
        ..Accuracy::default()
    };
    let bands: Vec<BandVariance> = RESPONSES
        .iter()
        .map(|&r| BandVariance::new(r, FULL_BAND.0, FULL_BAND.1))
        .collect();
    let v = filon::variances_to(
        &undamped_model(),
        &PaperComposite::new(),
        100.0 / 3.6,
        &bands,
        &accuracy,
        true,
    )
    .unwrap();
    assert!(!v.converged, "converged in {} solves", v.solves);
    assert!(v.solves <= accuracy.max_solves, "{} solves", v.solves);
    let estimated = v.sigma_relative_errors();
    assert!(
        estimated.iter().any(|&e| e > accuracy.tolerance),
        "{estimated:?}"
    );
    for (k, (&(want, err), (&got, &est))) in full_band_oracle()
        .iter()
        .zip(v.values.iter().zip(&v.errors))
        .enumerate()
    {
        assert!(
            (got - want).abs() <= est + err,
            "{:?}: error {:e} beyond the estimate {est:e} it reports",
            RESPONSES[k],
            (got - want).abs()
        );
    }
}

/// The count of the initial panels without building them refuses what it cannot count as
/// `panels` would: further breaks out of order (even beyond the span, where they add no
/// panel), a density outside `[0.01, 100]`, a bad band; and counts nothing without bands.
#[test]
fn counted_panels_refuse_breaks_out_of_order_and_a_bad_density() {
    use railvib::coupled::filon::{panels, PanelEdges};
    use railvib::Error;
    let bands = [(0.5, 50.0)];
    let edges = PanelEdges::new(&bands, &[3.0]).unwrap();
    let named = |r: railvib::Result<usize>| match r {
        Err(Error::InvalidParameter { name, value, .. }) => (name, value),
        other => panic!("{other:?}"),
    };
    assert_eq!(named(edges.count([5.0, 4.0], 0.5)), ("extra_hz", 4.0));
    assert_eq!(named(edges.count([60.0, 55.0], 0.5)), ("extra_hz", 55.0));
    assert_eq!(named(edges.count([], 0.005)), ("density", 0.005));
    assert_eq!(named(edges.count([], f64::NAN)).0, "density");
    assert!(matches!(
        PanelEdges::new(&[(2.0, 1.0)], &[]),
        Err(Error::InvalidParameter {
            name: "f_hi_hz",
            ..
        })
    ));
    assert!(matches!(
        PanelEdges::new(&[(0.0, 1.0)], &[]),
        Err(Error::InvalidParameter {
            name: "f_lo_hz",
            ..
        })
    ));
    // in order, NaN skipped: the built panels' number
    let built = panels(&bands, &[3.0, 4.0, 5.0], 0.5).unwrap().len();
    assert_eq!(edges.count([4.0, f64::NAN, 5.0], 0.5).unwrap(), built);
    assert_eq!(
        PanelEdges::new(&[], &[3.0])
            .unwrap()
            .count([4.0], 0.5)
            .unwrap(),
        0
    );
}

/// The initial panels tile the union of the bands without gap or overlap, in ascending order,
/// with every band edge and every break inside it as a panel edge (breaks outside are
/// ignored), and each panel at most `0.008 / density` wide in `ln f` (the documented relative
/// width: 0.016 at the default density 0.5), at three densities. Bound with `1e-12` for the
/// rounding of `a · e^{r i}`.
#[test]
fn the_initial_panels_tile_the_bands_geometrically() {
    let bands = [(0.5, 1000.0), (20.0, 30.0)];
    let breaks = [0.1, 201.0, 201.3, 5000.0];
    for density in [0.1, 0.5, 2.0] {
        let p = filon::panels(&bands, &breaks, density).unwrap();
        assert_eq!(p.first().map(|q| q.0), Some(0.5));
        assert_eq!(p.last().map(|q| q.1), Some(1000.0));
        let width = 0.008 / density;
        for (k, &(lo, hi)) in p.iter().enumerate() {
            assert!(hi > lo, "density {density}, panel {k}: [{lo}, {hi}]");
            assert!(
                (hi / lo).ln() <= width * (1.0 + 1e-12),
                "density {density}, panel {k}: [{lo}, {hi}] wider than {width} in ln f"
            );
            if k > 0 {
                assert_eq!(
                    lo,
                    p[k - 1].1,
                    "density {density}: gap or overlap at panel {k}"
                );
            }
        }
        for edge in [20.0, 30.0, 201.0, 201.3] {
            assert!(
                p.iter().any(|q| q.1 == edge),
                "density {density}: {edge} Hz is no panel edge"
            );
        }
        assert!(!p.iter().any(|q| q.0 < 0.5 || q.1 > 1000.0));
    }
}

/// A run whose quadrature cannot reach its tolerance within the work budget says so, in its
/// warnings and in `summary.json`, with the error it reached; it is not silent (an undamped
/// track, ν = 0, at the tightest tolerance the reader accepts, 1e-10: measured 3.1e-6 after
/// 117 917 solves).
#[test]
fn a_run_out_of_its_budget_says_what_it_reached() {
    let s = railvib::study::Scenario::from_toml_str(
        "[track]\nloss_angle = 0.0\n[analysis]\nsigma_tolerance = 1e-10\npoints = 50\n",
        "t.toml",
        std::path::Path::new("."),
    )
    .unwrap();
    let max_solves = s.quadrature_accuracy().unwrap().max_solves;
    let r = s.run::<c64>(false, &|_, _| {}).unwrap();
    assert!(!r.integrals.converged);
    assert!(
        r.integrals.solves <= max_solves,
        "{} solves",
        r.integrals.solves
    );
    let reached = r.integrals.max_relative_error;
    assert!(reached > 1e-10, "{reached:e}");
    let j = r.summary_json();
    assert_eq!(j["sigma_quadrature"]["converged"], false);
    assert_eq!(
        j["sigma_quadrature"]["max_relative_error"]
            .as_f64()
            .unwrap()
            .to_bits(),
        reached.to_bits()
    );
    let w: Vec<&str> = j["warnings"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_str().unwrap())
        .collect();
    let said = format!("the largest estimated relative error is {reached:.2e}");
    assert!(
        w.iter().any(
            |m| m.contains("did not reach analysis.sigma_tolerance = 1e-10") && m.contains(&said)
        ),
        "{w:?}"
    );
}

/// Every band σ, 1/3-octave rms, the ISO 2631-1 rms and Sperling's W_z carry an estimate of
/// their own error (issue 26: "every σ, band σ and index"), in `Integrals` and `summary.json`:
/// positive, within the tolerance where the run converged, and covering the actual error
/// against a run at a tolerance 1e5 times tighter (the rigid track at 160 km/h, two extra
/// bands; tolerance 1e-4, where the default 1e-6 leaves differences near rounding).
#[test]
fn every_band_and_index_carries_its_error() {
    let run = |tol: &str| {
        let s = railvib::study::Scenario::from_toml_str(
            &format!("[excitation]\nspeed_kmh = 160.0\n[analysis]\nmodel = \"rigid\"\npoints = 50\nbands = [[1.0, 10.0], [100.0, 300.0]]\nsigma_tolerance = {tol}\n"),
            "t.toml",
            std::path::Path::new("."),
        )
        .unwrap();
        s.run::<c64>(false, &|_, _| {}).unwrap()
    };
    let (r, fine) = (run("1e-4"), run("1e-9"));
    assert!(r.integrals.converged && fine.integrals.converged);
    let tol = 1e-4;
    // (name, value, its estimated error, the tighter run's value)
    let mut items: Vec<(String, f64, f64, f64)> = vec![];
    for (b, ((s, e), f)) in r
        .integrals
        .bands
        .iter()
        .zip(&r.integrals.bands_error)
        .zip(&fine.integrals.bands)
        .enumerate()
    {
        for k in 0..3 {
            items.push((format!("band {b} quantity {k}"), s[k], e[k], f[k]));
        }
    }
    for ((b, e), f) in r
        .integrals
        .third_octave
        .iter()
        .zip(&r.integrals.third_octave_error)
        .zip(&fine.integrals.third_octave)
    {
        items.push((
            format!("1/3 octave at {} Hz", b.centre_hz),
            b.rms,
            *e,
            f.rms,
        ));
    }
    items.push((
        "ISO 2631-1".into(),
        r.integrals.iso2631_wk_rms,
        r.integrals.iso2631_wk_rms_error,
        fine.integrals.iso2631_wk_rms,
    ));
    items.push((
        "Sperling W_z".into(),
        r.sperling_wz(),
        r.sperling_wz_error(),
        fine.sperling_wz(),
    ));
    for (name, x, e, reference) in &items {
        assert!(*x > 0.0 && *e > 0.0, "{name}: {x} ± {e}");
        assert!(*e <= tol * x, "{name}: error {e:e} of {x}");
        assert!(
            (x - reference).abs() <= tol * x,
            "{name}: {x} against {reference}"
        );
    }
    let j = r.summary_json();
    assert_eq!(
        j["bands"][1]["error"]["wheel1_force_n"]
            .as_f64()
            .unwrap()
            .to_bits(),
        r.integrals.bands_error[1][2].to_bits()
    );
    assert!(
        j["car_body_third_octave"][0]["rms_error_m_s2"]
            .as_f64()
            .unwrap()
            > 0.0
    );
    assert_eq!(
        j["ride"]["iso2631_wk_weighted_rms_error_m_s2"]
            .as_f64()
            .unwrap()
            .to_bits(),
        r.integrals.iso2631_wk_rms_error.to_bits()
    );
    assert_eq!(
        j["ride"]["sperling_wz_vertical_error"]
            .as_f64()
            .unwrap()
            .to_bits(),
        r.sperling_wz_error().to_bits()
    );
}
