//! The time domain for any vehicle (issue 28, fourth stage): [`FixedContact`] and
//! [`ContactSystem`] built from a [`LinearVehicle`] with `W` contacts. Each check has an
//! oracle that shares no code with the stepping it checks:
//! - the paper's vehicle as data against the histories the hard-wired 10-dof code gave before
//!   this stage (recorded in `tests/data/paper_time_histories.txt`);
//! - a three-axle-bogie vehicle's harmonic steady state against the frequency-domain transfer
//!   of [`VehicleTrackModel::fem`] on the same finite track;
//! - a two-axle wagon and a two-car train: Monte Carlo against PEM's σ on the profile's lines;
//! - Hertz contact on a wagon: lost and regained, and its static pre-compression against the
//!   closed form `G (P_j/2)^{2/3}`;
//! - the constructors' refusals, by name.

// parallel arrays (amplitudes, transfers, σ, expectations) indexed by series
#![allow(clippy::needless_range_loop)]

use railvib::c64;
use railvib::coupled::VehicleTrackModel;
use railvib::time::{
    expected_series_mean_squares, newmark_frequency, newmark_step, ContactLaw, ContactOptions,
    ContactSystem, FixedContact, MonteCarlo, Motion, NewmarkSystem, State,
};
use railvib::track::{Damping, TrackParams};
use railvib::vehicle::{layouts, LinearVehicle, VehicleParams};
use railvib::Error;
use std::f64::consts::PI;

fn track() -> TrackParams {
    TrackParams {
        damping: Damping::Viscous,
        ..TrackParams::default()
    }
}

/// The recorder's irregularity: a sum of sines of `amp` m under each contact (different
/// phases), as `tests/contact.rs`'s `rough`.
fn rough(n: usize, h: f64, amp: f64) -> [f64; 4] {
    let t = n as f64 * h;
    std::array::from_fn(|j| {
        [7.0, 23.0, 61.0, 149.0]
            .iter()
            .enumerate()
            .map(|(k, f)| amp / (k + 1) as f64 * (2.0 * PI * f * t + j as f64 + k as f64).sin())
            .sum()
    })
}

/// The recorded histories: per case, (step, the ten accelerations then the four forces).
fn recorded() -> Vec<(String, usize, Vec<f64>)> {
    include_str!("data/paper_time_histories.txt")
        .lines()
        .map(|l| {
            let mut it = l.split_whitespace();
            let name = it.next().unwrap().to_string();
            let n = it.next().unwrap().parse().unwrap();
            (name, n, it.map(|x| x.parse().unwrap()).collect())
        })
        .collect()
}

/// `got` against `want` column by column, each to `tol` of the column's largest magnitude
/// over the history (a value crossing zero has no relative error of its own).
fn assert_histories(case: &str, got: &[Vec<f64>], want: &[Vec<f64>], tol: f64) -> f64 {
    assert_eq!(got.len(), want.len(), "{case}: rows");
    let cols = want[0].len();
    let mut worst: f64 = 0.0;
    for k in 0..cols {
        let scale = want.iter().map(|r| r[k].abs()).fold(0.0, f64::max);
        assert!(scale > 0.0, "{case}: column {k} is zero");
        for (g, w) in got.iter().zip(want) {
            let e = (g[k] - w[k]).abs() / scale;
            worst = worst.max(e);
            assert!(e <= tol, "{case}: column {k}: {} vs {} ({e:e})", g[k], w[k]);
        }
    }
    worst
}

/// The paper's vehicle as data (`layouts::paper`) through the new constructors, and the
/// `VehicleParams` entry points, give the histories the hard-wired 10-dof code gave before
/// this stage (`tests/data/paper_time_histories.txt`: every 40th of 1200 steps of 1/4000 s,
/// the ten accelerations and four wheelset forces, 17 digits): fixed contact, then the
/// contact-force system fixed and moving, linear and Hertz (the Hertz records lose contact on
/// 3 wheel-steps), and a Monte Carlo run's seven σ. Tolerance 1e-12 of each column's largest
/// value (the bound: the same data through the generalised code). Measured: 0, every
/// history bit-identical (printed with `--nocapture`). Hertz's static compression from the
/// vehicle's data alone (`3 P_j / (2 k_j)`, one rounding from Table 1's `G P_0^{2/3}`) moves
/// the Hertz histories by 3.0e-11 (asserted 1e-10, reason at the assertion); with LAPACK's
/// inverse of the Schur complement instead of Gauss–Jordan the histories moved by 4.7e-11,
/// which is why the inverse is Gauss–Jordan's (`time::vehicle_data::inverse`).
#[test]
fn the_papers_vehicle_as_data_gives_todays_histories() {
    let (p, t) = (VehicleParams::default(), track());
    let lv = layouts::paper(&p).unwrap();
    let (h, speed, steps, every) = (1.0 / 4000.0, 100.0 / 3.6, 1200usize, 40usize);
    let rec = recorded();
    let want = |case: &str| -> Vec<Vec<f64>> {
        rec.iter()
            .filter(|(c, _, _)| c == case)
            .map(|(_, _, v)| v.clone())
            .collect()
    };
    let mut worst: f64 = 0.0;
    // fixed contact, both entry points
    let x = lv.contact_positions(0.13);
    let systems = [
        FixedContact::from_vehicle(&lv, &t, &x, 20.0, speed, h).unwrap(),
        FixedContact::new(&p, &t, 0.13, 20.0, speed, h).unwrap(),
    ];
    for sys in &systems {
        let mut st = State::rest(sys.len());
        let mut got = Vec::new();
        for n in 0..steps {
            let r = rough(n, h, 1e-4);
            newmark_step(sys, &mut st, &sys.load(&r));
            if (n + 1) % every == 0 {
                let o = sys.responses(&st, &r);
                got.push([o.vehicle_acceleration, o.wheelset_force].concat());
            }
        }
        worst = worst.max(assert_histories("fixed", &got, &want("fixed"), 1e-12));
    }
    let cases = [
        (
            "contact_linear_fixed",
            ContactLaw::Linear,
            Motion::Fixed,
            1e-4,
        ),
        (
            "contact_hertz_fixed",
            ContactLaw::Hertz,
            Motion::Fixed,
            2e-4,
        ),
        (
            "contact_linear_moving",
            ContactLaw::Linear,
            Motion::Moving {
                travel_m: 12.0,
                track_length_m: 0.0,
            },
            1e-4,
        ),
        (
            "contact_hertz_moving",
            ContactLaw::Hertz,
            Motion::Moving {
                travel_m: 12.0,
                track_length_m: 0.0,
            },
            2e-4,
        ),
    ];
    for (name, law, motion, amp) in cases {
        let o = ContactOptions {
            first_wheel_offset: 0.13,
            margin: 20.0,
            speed,
            time_step: h,
            law,
            motion,
        };
        // the same data as the hard-wired code: Table 1's δ_s = G P_0^{2/3} for Hertz
        let table1 = p.contact_constant * p.static_wheel_load().powf(2.0 / 3.0);
        let systems = [
            ContactSystem::from_vehicle(&lv, &t, &o)
                .unwrap()
                .with_static_compressions(&[table1; 4])
                .unwrap(),
            ContactSystem::new(&p, &t, &o).unwrap(),
            // Hertz's δ_s from the vehicle's data alone, 3 P_j / (2 k_j): Table 1's to rounding
            ContactSystem::from_vehicle(&lv, &t, &o).unwrap(),
        ];
        for (s_i, sys) in systems.iter().enumerate() {
            let mut run = sys.start();
            let (mut got, mut lost) = (Vec::new(), 0);
            for n in 0..steps {
                let s = sys.step(&mut run, &rough(n, h, amp)).unwrap().responses;
                lost += s.contact_lost.iter().filter(|&&x| x).count();
                if (n + 1) % every == 0 {
                    got.push([s.vehicle_acceleration, s.wheelset_force].concat());
                }
            }
            if law == ContactLaw::Hertz {
                assert_eq!(lost, 3, "{name}: wheel-steps without contact");
            }
            // the data's δ_s is one rounding from Table 1's; Newton stops at steps below
            // 1e-12 δ_s, so its iterates differ by that much, which the accelerations (their
            // displacements' differences times 4/h²) show some 30 times larger
            let data_ds = s_i == 2 && law == ContactLaw::Hertz;
            let e = assert_histories(name, &got, &want(name), if data_ds { 1e-10 } else { 1e-12 });
            println!(
                "{name} ({}): {e:e}",
                ["data + Table 1 δ_s", "VehicleParams", "data"][s_i]
            );
            if !data_ds {
                worst = worst.max(e);
            }
        }
    }
    // a Monte Carlo run: the seven σ of SIMULATED, by `run` (the VehicleParams system) and
    // among the outputs of `run_outputs` (the LinearVehicle system)
    let mc = MonteCarlo {
        band_hz: (2.0, 200.0),
        duration_s: 1.0,
        warm_up_s: 0.5,
        samples: 2,
        seed: 5,
    };
    let spectrum = railvib::irregularity::PaperComposite::new();
    let h = 1.0 / 3200.0;
    let std_want = &want("monte_carlo_std")[0];
    let old = FixedContact::new(&p, &t, 0.27, 20.0, speed, h).unwrap();
    let a = mc.run(&old, &spectrum, false, &|_, _| {}).unwrap().std;
    let new =
        FixedContact::from_vehicle(&lv, &t, &lv.contact_positions(0.27), 20.0, speed, h).unwrap();
    let b = mc.run_outputs(&new, &spectrum, false, &|_, _| {}).unwrap();
    // the paper's outputs: bounce, pitch, bogie 1, bogie 2, four per-wheel forces
    let picked: Vec<f64> = [0usize, 2, 3, 4, 5, 6, 7]
        .iter()
        .map(|&k| b.std[k])
        .collect();
    for k in 0..7 {
        for (what, got) in [("run", a[k]), ("run_outputs", picked[k])] {
            let e = (got - std_want[k]).abs() / std_want[k];
            worst = worst.max(e);
            assert!(e <= 1e-12, "{what} σ {k}: {got} vs {} ({e:e})", std_want[k]);
        }
    }
    println!("paper histories: worst {worst:e} of the column's largest");
}

/// Steps `sys` from rest `steps` times with `r_j(t_n) = sin ω t_n` under contact `j` (the
/// others zero) and records, after step `settle`, the time and every series: the vehicle's
/// outputs, then the `W` contact forces.
fn drive(
    sys: &FixedContact,
    w: f64,
    j: usize,
    steps: usize,
    settle: usize,
) -> Vec<(f64, Vec<f64>)> {
    let h = sys.time_step();
    let mut st = State::rest(sys.len());
    let mut r = vec![0.0; sys.wheels()];
    let mut hist = Vec::with_capacity(steps.saturating_sub(settle));
    for n in 1..=steps {
        let t = n as f64 * h;
        r[j] = (w * t).sin();
        newmark_step(sys, &mut st, &sys.load(&r));
        if n > settle {
            let o = sys.responses(&st, &r);
            hist.push((t, [o.outputs, o.wheelset_force].concat()));
        }
    }
    hist
}

/// Least-squares complex amplitude `Ŷ` of `y(t) ≈ Re(Ŷ e^{iωt})` over whole periods.
fn amplitude(hist: &[(f64, Vec<f64>)], k: usize, w: f64) -> c64 {
    let (mut a, mut b) = (0.0, 0.0);
    for (t, y) in hist {
        a += y[k] * (w * t).cos();
        b += y[k] * (w * t).sin();
    }
    let n = hist.len() as f64;
    c64::new(2.0 * a / n, -2.0 * b / n)
}

/// The transfer of every series (outputs, then contact forces) from contact `j` at `omega`.
fn transfer_column(m: &VehicleTrackModel<c64>, omega: f64, j: usize) -> Vec<c64> {
    let t = m.transfer(omega).unwrap();
    let outs = (0..t.outputs.nrows()).map(|r| t.outputs[[r, j]]);
    outs.chain((0..t.forces.nrows()).map(|r| t.forces[[r, j]]))
        .collect()
}

/// A vehicle on two three-axle bogies (`layouts::three_axle_bogies`, six contacts, 12 dofs) on
/// the fixed-contact FEM track, driven by `r_j = sin ωt` under one contact at 3, 30 and 81 Hz
/// (30 m margins), settles to the frequency-domain transfer of `VehicleTrackModel::fem` on the
/// same track (same positions, margin and viscous damping): `Ŷ = −i H_rj`, for all ten named
/// outputs and six contact forces, relative to the largest amplitude of the series' kind
/// (accelerations, per-wheel forces, contact forces).
/// - At 200 steps a period, 2 s settling, against the transfer at `ω`: the difference is
///   Newmark's period error `(ωh)²/12 = 8.2e-5`, magnified near the coupled resonances (the
///   paper's vehicle's steady-state test measures 9.3e-4 with the infinite track's ends
///   besides): asserted 2e-3, measured 4.5e-4 (printed with `--nocapture`).
/// - At 16 steps a period (`(ωh)²/12 = 1.3 %`), settled 30 periods + 20 s, against the transfer
///   at the warped `ω̃` (the recurrence's own transfer function, `time::expectation`): the
///   period error is gone, asserted 1e-6 (as `discretisation.rs` for the paper's vehicle: what
///   the transient and the fit over whole periods leave; measured 9.0e-9); and against `ω` the
///   dispersion shows (above 1e-3), so that the warped agreement is the recurrence's.
#[test]
fn three_axle_bogies_steady_state_is_the_fem_transfer() {
    let t = track();
    let lv = layouts::three_axle_bogies(&Default::default()).unwrap();
    let x = lv.contact_positions(0.27);
    let model = VehicleTrackModel::<c64>::fem(&lv, &t, &x, 30.0).unwrap();
    let q = lv.outputs().len();
    let (mut worst_plain, mut worst_warped): (f64, f64) = (0.0, 0.0);
    for (f, j) in [(3.0, 0usize), (30.0, 4), (81.0, 2)] {
        let w = 2.0 * PI * f;
        let plain = transfer_column(&model, w, j);
        // the scale of a series' kind: accelerations (0..4), per-wheel forces (4..q), contact
        // forces (q..)
        let kind = |k: usize| match k {
            k if k < 4 => 0..4,
            k if k < q => 4..q,
            _ => q..plain.len(),
        };
        let scale = |k: usize| kind(k).map(|i| plain[i].norm()).fold(0.0, f64::max);
        let mi = c64::new(0.0, -1.0);
        // 200 steps a period against ω
        let h = 1.0 / (f * 200.0);
        let sys = FixedContact::from_vehicle(&lv, &t, &x, 30.0, 100.0 / 3.6, h).unwrap();
        let settle = (3.0 * f).ceil() / f + 2.0; // whole periods after 2 s of transient
        let total = settle + 10.0 / f.min(10.0);
        let hist = drive(
            &sys,
            w,
            j,
            (total / h).round() as usize,
            (settle / h).round() as usize,
        );
        for k in 0..plain.len() {
            let got = amplitude(&hist, k, w);
            let rp = (got - plain[k] * mi).norm() / scale(k);
            worst_plain = worst_plain.max(rp);
            assert!(
                rp < 2e-3,
                "{f} Hz, contact {j}, series {k}: {got} vs {} ({rp:e})",
                plain[k] * mi
            );
        }
        // 16 steps a period against ω̃
        let h = 1.0 / (f * 16.0);
        let sys = FixedContact::from_vehicle(&lv, &t, &x, 30.0, 100.0 / 3.6, h).unwrap();
        let settle = (((30.0 * f).ceil() / f + 20.0) / h).round() as usize;
        let steps = ((settle as f64 * h + 20.0 / f.min(10.0)) * f).round() as usize * 16;
        let hist = drive(&sys, w, j, steps, settle);
        let warped = transfer_column(&model, newmark_frequency(w, h), j);
        let mut dispersion: f64 = 0.0;
        for k in 0..plain.len() {
            let got = amplitude(&hist, k, w);
            let rw = (got - warped[k] * mi).norm() / scale(k);
            worst_warped = worst_warped.max(rw);
            dispersion = dispersion.max((got - plain[k] * mi).norm() / scale(k));
            assert!(
                rw < 1e-6,
                "{f} Hz, contact {j}, series {k}: {got} vs {} at ω̃ ({rw:e})",
                warped[k] * mi
            );
        }
        assert!(dispersion > 1e-3, "{f} Hz: no dispersion ({dispersion:e})");
    }
    println!("three-axle steady state: {worst_plain:e} against ω (200 steps a period), {worst_warped:e} against ω̃ (16)");
}

/// PEM's mean square of every series (outputs, then contact forces) of `model` over `band`
/// (Hz): the trapezoid rule on a 0.02 Hz grid of `VehicleTrackModel::psd` (per rad/s; the
/// narrowest resonance in the band, the wheelsets' on the track, is some Hz wide).
fn pem_mean_squares(
    model: &VehicleTrackModel<c64>,
    spectrum: &dyn railvib::irregularity::IrregularitySpectrum,
    speed: f64,
    band: (f64, f64),
) -> Vec<f64> {
    let n = ((band.1 - band.0) / 0.02).round() as usize;
    let f: Vec<f64> = (0..=n)
        .map(|i| band.0 + (band.1 - band.0) * i as f64 / n as f64)
        .collect();
    let psd = model.psd(spectrum, speed, &f).unwrap();
    let q = model.vehicle().outputs().len() + model.vehicle().wheels();
    psd[..q]
        .iter()
        .map(|p| {
            p.values
                .windows(2)
                .zip(p.omega.windows(2))
                .map(|(v, o)| 0.5 * (v[0] + v[1]) * (o[1] - o[0]))
                .sum()
        })
        .collect()
}

/// Monte Carlo of `lv` (fixed contact, linear) against PEM on the same finite track
/// (`VehicleTrackModel::fem`, 30 m margins), with the discretisation's biases accounted for
/// as `time.rs` and `discretisation.rs` do for the paper's vehicle:
/// - the profile's share: PEM summed on the profile's lines (`expected_series_mean_squares`'
///   `lines`) against PEM's integral ([`pem_mean_squares`]), within 2 % (the lines are
///   1/5.5 s = 0.18 Hz apart: measured at most 1.5 %, the train's car-body bounce, whose
///   resonance at the band's foot is sharp on that spacing; the paper's case at 9.5 s measures
///   0.5 %): a bound on the share, which the expectation below includes;
/// - every series' σ within three standard errors of the run's exact expectation (PEM on the
///   lines at the warped frequencies: the time step's bias, here about 1 % on the wheel forces
///   at 16 steps a period of the band's top, included), the standard errors below 3 % of σ so that
///   the check has teeth.
///
/// Returns the largest |σ − σ_expected| / SE.
fn monte_carlo_against_pem(lv: &LinearVehicle, name: &str) -> f64 {
    let t = track();
    let speed = 100.0 / 3.6;
    let band = (2.0, 80.0);
    let h = 1.0 / (16.0 * band.1);
    let spectrum = railvib::irregularity::PaperComposite::new();
    let mc = MonteCarlo {
        band_hz: band,
        duration_s: 4.0,
        warm_up_s: 1.5,
        samples: 12,
        seed: 28,
    };
    let x = lv.contact_positions(0.27);
    let sys = FixedContact::from_vehicle(lv, &t, &x, 30.0, speed, h).unwrap();
    let r = mc.run_outputs(&sys, &spectrum, true, &|_, _| {}).unwrap();
    let model = VehicleTrackModel::<c64>::fem(lv, &t, &x, 30.0).unwrap();
    let e = expected_series_mean_squares(&model, &spectrum, &mc, h, speed, true).unwrap();
    assert_eq!(r.names.len(), lv.outputs().len() + lv.wheels());
    let mut worst: f64 = 0.0;
    let pem = pem_mean_squares(&model, &spectrum, speed, band);
    for k in 0..r.names.len() {
        let (disc, lines, p) = (e.discretised[k].sqrt(), e.lines[k].sqrt(), pem[k].sqrt());
        let (got, se) = (r.std[k], r.std_standard_error[k]);
        assert!(
            (lines / p - 1.0).abs() < 0.02,
            "{name} {}: PEM on the lines {lines} vs PEM {p}",
            r.names[k]
        );
        assert!(
            se > 0.0 && se < 0.03 * disc,
            "{name} {}: standard error {se}",
            r.names[k]
        );
        let z = (got - disc) / se;
        worst = worst.max(z.abs());
        assert!(
            z.abs() <= 3.0,
            "{name} {}: Monte Carlo {got} ± {se} vs PEM {disc} ({z:.2} standard errors)",
            r.names[k]
        );
    }
    worst
}

/// A two-axle wagon (`layouts::two_axle_wagon`: four dofs, two contacts) and a two-car train of
/// wagons joined by a coupler (eight dofs, four contacts): Monte Carlo (12 samples of 4 s
/// after 1.5 s, 2–80 Hz, 16 steps a period at the top) against PEM
/// ([`monte_carlo_against_pem`]). Measured: every series within 1.21 (wagon) and 2.45 (train)
/// standard errors of its expectation (printed with `--nocapture`); 18 s on the shared 2-core
/// machine.
#[test]
fn wagon_and_train_monte_carlo_agree_with_pem() {
    let wagon = layouts::two_axle_wagon(&Default::default()).unwrap();
    let z1 = monte_carlo_against_pem(&wagon, "wagon");
    let car = |offset| layouts::TrainCar {
        vehicle: wagon.clone(),
        offset,
    };
    let train = layouts::train(
        &[car(0.0), car(15.0)],
        Some(layouts::Coupler {
            stiffness: 2e6,
            damping: 2e4,
        }),
    )
    .unwrap();
    let z2 = monte_carlo_against_pem(&train, "train");
    println!("Monte Carlo against PEM: wagon {z1:.2}, train {z2:.2} standard errors at most");
}

/// Hertz contact on a two-axle wagon: each contact's static pre-compression is its static
/// load through Hertz's law, `δ_s = G (P_j/2)^{2/3}` per wheel (`G` the wagon's contact
/// constant, `P_j` the contact's static load from the equilibrium), to 1e-12 (the rounding of
/// the equilibrium's solve and of the cube roots); at rest on a smooth rail the wagon stays in
/// its static equilibrium (contact forces below 1e-9 of the static loads, the static
/// deflection's rounding); under a rough record of 1 mm the contact is lost and regained, the
/// contact force exactly `−P_j` (zero total) while lost, and the linear law on the same record
/// pulls instead (a total force below zero). Measured: 64 contact-steps lost, contact
/// regained 3 times, the linear law pulling on 21 contact-steps.
#[test]
fn hertz_on_a_wagon_loses_and_regains_contact() {
    let p = layouts::TwoAxleWagonParams::default();
    let wagon = layouts::two_axle_wagon(&p).unwrap();
    let h = 1.0 / 8000.0;
    let options = |law| ContactOptions {
        first_wheel_offset: 0.13,
        margin: 20.0,
        speed: 100.0 / 3.6,
        time_step: h,
        law,
        motion: Motion::Fixed,
    };
    let sys = ContactSystem::from_vehicle(&wagon, &track(), &options(ContactLaw::Hertz)).unwrap();
    let lin = ContactSystem::from_vehicle(&wagon, &track(), &options(ContactLaw::Linear)).unwrap();
    let loads = sys.static_loads().to_vec();
    assert_eq!(loads.len(), 2);
    for (j, (&ds, &pj)) in sys.static_compressions().iter().zip(&loads).enumerate() {
        let closed = p.contact_constant * (0.5 * pj).powf(2.0 / 3.0);
        assert!(
            (ds / closed - 1.0).abs() < 1e-12,
            "contact {j}: δ_s {ds} vs {closed}"
        );
    }
    // at rest on a smooth rail
    let mut run = sys.start();
    for _ in 0..200 {
        let s = sys.step(&mut run, &[0.0, 0.0]).unwrap().responses;
        for (f, pj) in s.wheelset_force.iter().zip(&loads) {
            assert!(f.abs() < 1e-9 * pj, "smooth rail: force {f} N");
        }
    }
    let (mut run, mut lrun) = (sys.start(), lin.start());
    let (mut lost, mut back, mut pulled) = (0, 0, 0);
    let mut was = [false; 2];
    for n in 0..6000 {
        let r = rough(n, h, 1e-3);
        let s = sys.step(&mut run, &r[..2]).unwrap().responses;
        let l = lin.step(&mut lrun, &r[..2]).unwrap().responses;
        for i in 0..2 {
            if s.contact_lost[i] {
                lost += 1;
                assert_eq!(
                    s.wheelset_force[i], -loads[i],
                    "step {n}: a lost contact's force"
                );
            } else {
                assert!(
                    s.wheelset_force[i] > -loads[i],
                    "step {n}: pulling Hertz contact"
                );
            }
            if was[i] && !s.contact_lost[i] {
                back += 1;
            }
            was[i] = s.contact_lost[i];
            if loads[i] + l.wheelset_force[i] < 0.0 {
                pulled += 1;
                assert!(l.contact_lost[i]);
            }
        }
    }
    assert!(lost > 0 && back > 0, "lost {lost}, regained {back}");
    assert!(pulled > 0, "the linear law never pulled");
    println!(
        "Hertz wagon: {lost} contact-steps lost, regained {back} times; linear pulled {pulled}"
    );
}

/// Bad input to the constructors, the step and the Monte Carlo run is refused by name, with
/// its value and the allowed range.
#[test]
fn the_any_vehicle_time_domain_refuses_bad_input_by_name() {
    let (t, speed, h) = (track(), 100.0 / 3.6, 1.0 / 4000.0);
    let wagon = layouts::two_axle_wagon(&Default::default()).unwrap();
    let x = wagon.contact_positions(0.2);
    let named = |e: Error| match e {
        Error::InvalidInput { name, .. } | Error::InvalidParameter { name, .. } => name,
        e => panic!("not a named refusal: {e}"),
    };
    let e = FixedContact::from_vehicle(&wagon, &t, &x[..1], 20.0, speed, h).unwrap_err();
    assert_eq!(named(e), "contact_positions");
    let e = FixedContact::from_vehicle(&wagon, &t, &[0.2, f64::NAN], 20.0, speed, h).unwrap_err();
    assert_eq!(named(e), "contact_position");
    let e = FixedContact::from_vehicle(&wagon, &t, &x, 0.0, speed, h).unwrap_err();
    assert_eq!(named(e), "margin");
    let e = FixedContact::from_vehicle(&wagon, &t, &x, 20.0, speed, -h).unwrap_err();
    assert_eq!(named(e), "time_step");
    let hysteretic = TrackParams::default();
    let e = FixedContact::from_vehicle(&wagon, &hysteretic, &x, 20.0, speed, h).unwrap_err();
    assert_eq!(named(e), "damping");
    let options = |off| ContactOptions {
        first_wheel_offset: off,
        margin: 20.0,
        speed,
        time_step: h,
        law: ContactLaw::Hertz,
        motion: Motion::Fixed,
    };
    let e = ContactSystem::from_vehicle(&wagon, &t, &options(-0.1)).unwrap_err();
    assert_eq!(named(e), "first_wheel_offset");
    let e = ContactSystem::from_vehicle(&wagon, &t, &options(f64::INFINITY)).unwrap_err();
    assert_eq!(named(e), "first_wheel_offset");
    let sys = ContactSystem::from_vehicle(&wagon, &t, &options(0.2)).unwrap();
    let e = sys.step(&mut sys.start(), &[0.0; 4]).unwrap_err();
    assert_eq!(named(e), "irregularities");
    // the paper's seven series are the paper's vehicle's only
    let fixed = FixedContact::from_vehicle(&wagon, &t, &x, 20.0, speed, h).unwrap();
    let mc = MonteCarlo {
        band_hz: (2.0, 100.0),
        duration_s: 1.0,
        warm_up_s: 0.1,
        samples: 1,
        seed: 1,
    };
    let spectrum = railvib::irregularity::PaperComposite::new();
    let e = mc.run(&fixed, &spectrum, false, &|_, _| {}).unwrap_err();
    assert_eq!(named(e), "vehicle");
}
