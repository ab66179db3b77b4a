//! The time-domain system with the contact forces as unknowns ([`ContactSystem`]): against the
//! fixed-contact fast path, against the coupled static equilibrium of an independent assembly
//! (a vehicle crawling along the rail), the Hertz law against the linear one, loss of contact,
//! and the sleeper-passing excitation of a moving vehicle.

// parallel arrays of responses indexed by wheel and dof, as numerical tests do
#![allow(clippy::needless_range_loop)]

use railvib::c64;
use railvib::time::{
    newmark_step, ContactLaw, ContactOptions, ContactSystem, FixedContact, Motion, NewmarkSystem,
    State,
};
use railvib::track::{fem::FemTrack, Damping, Track, TrackParams};
use railvib::vehicle::{Vehicle, VehicleParams, WHEEL_DOF0};
use std::f64::consts::PI;

fn track() -> TrackParams {
    TrackParams {
        damping: Damping::Viscous,
        ..TrackParams::default()
    }
}

fn options(speed: f64, h: f64, law: ContactLaw, motion: Motion) -> ContactOptions {
    ContactOptions {
        first_wheel_offset: 0.13,
        margin: 20.0,
        speed,
        time_step: h,
        law,
        motion,
    }
}

/// A deterministic rough record: a sum of sines of `amp` m under each wheel (different phases).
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

/// Fixed contact points, linear law: the same equations as [`FixedContact`] solved another way
/// (contact forces as unknowns instead of the contact springs in the banded matrix), so the
/// vehicle's accelerations and the four wheelset forces agree to rounding over 4000 steps
/// (measured 9.2e-14 and 3.9e-14 of the largest value; asserted 2e-13, about twice the larger:
/// rounding, though the total formulation carries the static deflection, ~100 × the dynamic).
#[test]
fn fixed_linear_equals_the_fixed_contact_path() {
    let (v, t) = (VehicleParams::default(), track());
    let h = 1.0 / 4000.0;
    let fast = FixedContact::new(&v, &t, 0.13, 20.0, 100.0 / 3.6, h).unwrap();
    let sys = ContactSystem::new(
        &v,
        &t,
        &options(100.0 / 3.6, h, ContactLaw::Linear, Motion::Fixed),
    )
    .unwrap();
    let mut st = State::rest(fast.len());
    let mut run = sys.start();
    let (mut worst, mut scale) = ([0.0f64; 2], [0.0f64; 2]);
    for n in 0..4000 {
        let r = rough(n, h, 1e-4);
        newmark_step(&fast, &mut st, &fast.load(&r));
        let a = fast.responses(&st, &r);
        let b = sys.step(&mut run, &r).unwrap().responses;
        for k in 0..10 {
            worst[0] = worst[0].max((a.vehicle_acceleration[k] - b.vehicle_acceleration[k]).abs());
            scale[0] = scale[0].max(a.vehicle_acceleration[k].abs());
        }
        for i in 0..4 {
            worst[1] = worst[1].max((a.wheelset_force[i] - b.wheelset_force[i]).abs());
            scale[1] = scale[1].max(a.wheelset_force[i].abs());
        }
        assert_eq!(a.contact_lost, b.contact_lost);
    }
    for k in 0..2 {
        assert!(scale[k] > 0.0);
        assert!(
            worst[k] <= 2e-13 * scale[k],
            "{k}: {} of {}",
            worst[k],
            scale[k]
        );
    }
}

/// Hertz against linear at small amplitude: the difference is the law's curvature, so it is
/// second order in the irregularity — relative to the dynamic force it grows in proportion to
/// the amplitude (doubling the amplitude doubles it: asserted ratio in [1.9, 2.1]) and is small
/// (at 2e-7 m the forces are ~1e-3 of the static load: measured 4.6e-4 relative, asserted below
/// 1e-2; measured ratio 2.00). Newton converges in at most 4 iterations (asserted).
#[test]
fn hertz_tends_to_linear_at_small_amplitude() {
    let (v, t) = (VehicleParams::default(), track());
    let h = 1.0 / 4000.0;
    let make = |law| ContactSystem::new(&v, &t, &options(100.0 / 3.6, h, law, Motion::Fixed));
    let (lin, her) = (
        make(ContactLaw::Linear).unwrap(),
        make(ContactLaw::Hertz).unwrap(),
    );
    let rel = |amp: f64| {
        let (mut a, mut b) = (lin.start(), her.start());
        let (mut diff, mut scale) = (0.0f64, 0.0f64);
        let mut its = 0;
        for n in 0..3000 {
            let r = rough(n, h, amp);
            let x = lin.step(&mut a, &r).unwrap().responses.wheelset_force;
            let s = her.step(&mut b, &r).unwrap();
            its = its.max(s.iterations);
            for i in 0..4 {
                diff = diff.max((x[i] - s.responses.wheelset_force[i]).abs());
                scale = scale.max(x[i].abs());
            }
        }
        assert!(its <= 4, "Newton took {its} iterations");
        diff / scale
    };
    let (r1, r2) = (rel(2e-7), rel(4e-7));
    assert!(r1 > 0.0 && r1 < 1e-2, "{r1:e}");
    assert!((1.9..=2.1).contains(&(r2 / r1)), "{r1:e} {r2:e}");
}

/// A rough rail that throws the wheels: under Hertz's law the total force per wheel is never
/// negative and is exactly zero while a wheel is off the rail; the linear law reports pulling
/// forces instead.
#[test]
fn hertz_contact_is_lost_and_regained() {
    let (v, t) = (VehicleParams::default(), track());
    let h = 1.0 / 8000.0;
    let sys = ContactSystem::new(
        &v,
        &t,
        &options(100.0 / 3.6, h, ContactLaw::Hertz, Motion::Fixed),
    )
    .unwrap();
    let lin = ContactSystem::new(
        &v,
        &t,
        &options(100.0 / 3.6, h, ContactLaw::Linear, Motion::Fixed),
    )
    .unwrap();
    let p0 = sys.static_wheel_load();
    let (mut run, mut lrun) = (sys.start(), lin.start());
    let (mut lost, mut back, mut pulled) = (0, 0, 0);
    let mut was = false;
    let mut lmin = f64::INFINITY;
    let mut hmin = f64::INFINITY;
    for n in 0..6000 {
        let r = rough(n, h, 2e-4);
        let s = sys.step(&mut run, &r).unwrap().responses;
        let l = lin.step(&mut lrun, &r).unwrap().responses;
        for i in 0..4 {
            let total = p0 + 0.5 * s.wheelset_force[i];
            hmin = hmin.min(total);
            assert!(total >= -1e-9 * p0, "step {n}, wheel {i}: {total}");
            if s.contact_lost[i] {
                assert!(total.abs() <= 1e-9 * p0, "{total}");
            }
            lmin = lmin.min(p0 + 0.5 * l.wheelset_force[i]);
            if p0 + 0.5 * l.wheelset_force[i] < 0.0 {
                pulled += 1;
            }
        }
        let any = s.contact_lost.iter().any(|&x| x);
        if any {
            lost += 1;
        }
        if was && !any {
            back += 1;
        }
        was = any;
    }
    assert!(
        lost > 0 && back > 0,
        "lost {lost}, regained {back}, linear min {lmin} of {p0}, hertz min {hmin}"
    );
    assert!(pulled > 0);
}

/// A vehicle crawling (2 cm/s) along a smooth rail is in static equilibrium at every position:
/// the wheelsets' displacements against the coupled statics of an independent assembly — the rail's
/// static compliance between the current contact points from [`FemTrack`] (at ω = 1e-6 rad/s,
/// on the same finite track), the vehicle's stiffness matrix, the linear contact — solved as one
/// 14 × 14 system; with one and with three rail elements per span. Over 1.2 spans of travel (wheels cross cell and element boundaries); the
/// dynamic part is of order (f/f_body)² and the damping lag 2ζ f/f_n at the passing frequency
/// 0.037 Hz (measured 1.0e-4 of the largest displacement with one element per span, 1.5e-4 with
/// three; asserted 3e-4, twice the larger). The wheel loads stay put (the vehicle is statically
/// determinate): measured 8.8e-6 and 9.5e-6 P_0 (0.5 N), asserted below 2e-5 P_0.
#[test]
fn crawling_vehicle_is_in_static_equilibrium() {
    for elements_per_span in [1, 3] {
        crawl(&TrackParams {
            elements_per_span,
            ..track()
        });
    }
}

fn crawl(t: &TrackParams) {
    use ndarray::{Array1, Array2};
    use ndarray_linalg::Solve;
    let v = VehicleParams::default();
    let (speed, h) = (0.02, 5e-3);
    let travel = 1.2 * t.sleeper_spacing;
    let steps = (travel / (speed * h)).round() as usize;
    let sys = ContactSystem::new(
        &v,
        t,
        &options(
            speed,
            h,
            ContactLaw::Linear,
            Motion::Moving {
                travel_m: travel,
                track_length_m: 0.0,
            },
        ),
    )
    .unwrap();
    let veh = Vehicle::new(&v).unwrap();
    let kv = veh.stiffness();
    let kh = veh.contact_stiffness();
    let p0 = v.static_wheel_load();
    let tr = Track::<c64>::new(t).unwrap();
    let x0: [f64; 4] = std::array::from_fn(|i| sys.wheel_position(i, 0.0));
    let compliance = |s: f64| -> Array2<f64> {
        let mut pts: Vec<f64> = (0..4).map(|i| sys.wheel_position(i, s)).collect();
        pts.extend([x0[0] - travel, x0[3]]);
        let g = FemTrack::new(&tr, &pts, 20.0)
            .unwrap()
            .receptance_matrix(1e-6)
            .unwrap();
        Array2::from_shape_fn((4, 4), |(i, j)| g[[i, j]].re)
    };
    let g0 = compliance(0.0);
    let w_ref: Vec<f64> = (0..4)
        .map(|i| -(0..4).map(|j| g0[[i, j]] * 2.0 * p0).sum::<f64>())
        .collect();
    let statics = |s: f64| -> [f64; 10] {
        let g = compliance(s);
        let mut a = Array2::<f64>::zeros((14, 14));
        let mut b = Array1::<f64>::zeros(14);
        for r in 0..10 {
            for c in 0..10 {
                a[[r, c]] = kv[[r, c]];
            }
        }
        for i in 0..4 {
            a[[WHEEL_DOF0 + i, 10 + i]] = -1.0;
            a[[10 + i, WHEEL_DOF0 + i]] = kh;
            a[[10 + i, 10 + i]] += 1.0;
            for j in 0..4 {
                a[[10 + i, 10 + j]] += kh * g[[i, j]];
            }
            b[10 + i] = -kh * ((0..4).map(|j| g[[i, j]] * 2.0 * p0).sum::<f64>() + w_ref[i]);
        }
        let x = a.solve_into(b).unwrap();
        // the vehicle is statically determinate: no wheel load changes (λ = 0)
        for i in 0..4 {
            assert!(x[10 + i].abs() < 1e-6, "{}", x[10 + i]);
        }
        std::array::from_fn(|k| x[k])
    };
    let mut run = sys.start();
    let nv = sys.len() - 10;
    let (mut worst, mut scale, mut force) = (0.0f64, 0.0f64, 0.0f64);
    for n in 0..steps {
        let s = sys.step(&mut run, &[0.0; 4]).unwrap().responses;
        force = force.max(s.wheelset_force.iter().fold(0.0, |m, f| m.max(f.abs())));
        if n % 100 == 99 {
            let q = statics(run.travelled);
            for k in WHEEL_DOF0..10 {
                worst = worst.max((run.state.u[nv + k] - q[k]).abs());
                scale = scale.max(q[k].abs());
            }
        }
    }
    // the wheelsets ride up and down by the rail's deflection between the sleepers
    assert!(scale > 1e-6, "{scale}");
    assert!(worst <= 3e-4 * scale, "{worst} of {scale}");
    // and the wheel loads hardly change (statically determinate vehicle): below 2e-5 P_0
    assert!(force < 2e-5 * p0, "{force}");
}

/// A vehicle at 100 km/h on a smooth rail: its static load passing the sleepers excites the
/// wheelset force at V/l; after the start-up transient the force repeats every l/V (the track
/// is periodic; one element per span, so a wheel changes cell and element together: measured
/// 3e-6 of the force range, asserted 1e-5: a factor 3 for the last digits of the step's
/// arithmetic on other machines) and is continuous as wheels cross cells (largest
/// change per step 2.0 % of the range at 256 steps per period, where a sine changes by at most
/// 2.5 %; asserted 10 %: a wrong shape or stale column at a boundary would jump). The force
/// itself, and its range, are held to an independent steady state in `oracle_moving.rs`.
#[test]
fn moving_vehicle_is_excited_at_sleeper_passing() {
    let (v, t) = (VehicleParams::default(), track());
    let speed = 100.0 / 3.6;
    let per = t.sleeper_spacing / speed;
    let steps_per = 256usize;
    let h = per / steps_per as f64;
    let periods = 60;
    let sys = ContactSystem::new(
        &v,
        &t,
        &options(
            speed,
            h,
            ContactLaw::Linear,
            Motion::Moving {
                travel_m: periods as f64 * t.sleeper_spacing,
                track_length_m: 0.0,
            },
        ),
    )
    .unwrap();
    let mut run = sys.start();
    let f: Vec<f64> = (0..periods * steps_per)
        .map(|_| {
            sys.step(&mut run, &[0.0; 4])
                .unwrap()
                .responses
                .wheelset_force[0]
        })
        .collect();
    let last = &f[(periods - 2) * steps_per..];
    let (lo, hi) = last
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &x| {
            (a.min(x), b.max(x))
        });
    let range = hi - lo;
    assert!(
        range > 10.0,
        "the force varies at sleeper passing: {range} N"
    );
    let repeat = (0..steps_per)
        .map(|k| (last[k] - last[k + steps_per]).abs())
        .fold(0.0, f64::max);
    assert!(repeat <= 1e-5 * range, "{repeat} of {range}");
    let jump = last
        .windows(2)
        .map(|w| (w[1] - w[0]).abs())
        .fold(0.0, f64::max);
    assert!(jump <= 0.1 * range, "{jump} of {range}");
}

/// A track too short for the travel is refused by name, with the length it needs.
#[test]
fn a_short_track_is_refused_by_name() {
    let e = ContactSystem::new(
        &VehicleParams::default(),
        &track(),
        &options(
            30.0,
            1e-4,
            ContactLaw::Linear,
            Motion::Moving {
                travel_m: 100.0,
                track_length_m: 50.0,
            },
        ),
    )
    .unwrap_err()
    .to_string();
    assert!(
        e.contains("track_length_m") && e.contains("at least"),
        "{e}"
    );
}

/// At 20 km/h the moving load hardly matters: Monte Carlo σ of every wheel force and of the car
/// body in the moving mode within 1 % of the fixed mode's on the same profiles (measured 0.3 %;
/// at 100–300 km/h the leading wheelsets differ by 2–7 %, the README's table).
#[test]
fn slow_moving_vehicle_agrees_with_fixed_contact() {
    use railvib::irregularity::PaperComposite;
    use railvib::time::MonteCarlo;
    let (v, t) = (VehicleParams::default(), track());
    let speed = 20.0 / 3.6;
    let h = 1.0 / 3200.0;
    let mc = MonteCarlo {
        band_hz: (2.0, 200.0),
        duration_s: 2.0,
        warm_up_s: 0.5,
        samples: 4,
        seed: 2008,
    };
    let steps = (2.5f64 / h).ceil();
    let fixed = FixedContact::new(&v, &t, 0.27, 20.0, speed, h).unwrap();
    let moving = ContactSystem::new(
        &v,
        &t,
        &ContactOptions {
            first_wheel_offset: 0.27,
            ..options(
                speed,
                h,
                ContactLaw::Linear,
                Motion::Moving {
                    travel_m: steps * h * speed,
                    track_length_m: 0.0,
                },
            )
        },
    )
    .unwrap();
    let spectrum = PaperComposite::new();
    let a = mc.run(&fixed, &spectrum, true, &|_, _| {}).unwrap();
    let b = mc.run(&moving, &spectrum, true, &|_, _| {}).unwrap();
    for k in [0, 3, 4, 5, 6] {
        let rel = (a.std[k] - b.std[k]).abs() / a.std[k];
        assert!(
            rel < 1e-2,
            "response {k}: {} vs {} ({rel:e})",
            a.std[k],
            b.std[k]
        );
    }
}

/// A moving run reaches the end of its travel: 46 080 steps of 1/16 000 s at 100 km/h over the
/// travel `ceil(T/h) h V` that `railvib simulate` builds the track for. The distance used to be
/// summed step by step, and its rounding drift (about N ε) refused the last steps as beyond
/// the travel.
#[test]
fn a_long_moving_run_reaches_the_end_of_its_travel() {
    let (speed, h) = (100.0 / 3.6, 1.0 / 16_000.0);
    let steps = (2.88_f64 / h).ceil();
    let sys = ContactSystem::new(
        &VehicleParams::default(),
        &TrackParams {
            damping: Damping::Viscous,
            ..TrackParams::default()
        },
        &options(
            speed,
            h,
            ContactLaw::Linear,
            Motion::Moving {
                travel_m: steps * h * speed,
                track_length_m: 0.0,
            },
        ),
    )
    .unwrap();
    let mut run = sys.start();
    for n in 0..steps as usize {
        if let Err(e) = sys.step(&mut run, &[0.0; 4]) {
            panic!("step {} of {steps}: {e}", n + 1);
        }
    }
    assert!((run.travelled / sys.travel() - 1.0).abs() < 1e-14);
}
