//! Hostile inputs and valid extremes, kept apart.
//!
//! - **Hostile**: one field of an otherwise valid parameter set is out of its documented range;
//!   the constructor must refuse it with `Error::InvalidParameter` naming exactly that field and
//!   echoing its value.
//! - **Valid extremes**: every field inside its documented range, at its edges (the smallest
//!   positive and the largest finite double, ν = 0 and ν just below π/2, 1 and 64 elements per
//!   span) and across decades inside; the constructors must accept it, and every computation must
//!   give `Ok` with finite values or one of the documented numerical errors
//!   (`Singular` or `NonFinite` naming the frequency, or a LAPACK failure).

use crate::rules::{first_invalid_model, first_invalid_track, numerical};
use crate::strategies::freq_hz;
use proptest::prelude::*;
use proptest::test_runner::RngSeed;
use railvib::coupled::{CoupledModel, Response};
use railvib::irregularity::PaperComposite;
use railvib::track::{Track, TrackParams, MAX_ELEMENTS_PER_SPAN};
use railvib::vehicle::VehicleParams;
use railvib::{c64, Error};
use std::f64::consts::{FRAC_PI_2, PI};

fn config(cases: u32) -> ProptestConfig {
    ProptestConfig {
        cases,
        rng_seed: RngSeed::Fixed(0xE7_7E),
        ..ProptestConfig::default()
    }
}

const TRACK_FIELDS: [&str; 10] = [
    "rail_mass_per_length",
    "rail_bending_stiffness",
    "sleeper_mass",
    "ballast_mass",
    "railpad_stiffness",
    "ballast_stiffness",
    "subgrade_stiffness",
    "sleeper_spacing",
    "loss_angle",
    "damping_reference_hz",
];

fn track_field(p: &mut TrackParams, i: usize) -> &mut f64 {
    match i {
        0 => &mut p.rail_mass_per_length,
        1 => &mut p.rail_bending_stiffness,
        2 => &mut p.sleeper_mass,
        3 => &mut p.ballast_mass,
        4 => &mut p.railpad_stiffness,
        5 => &mut p.ballast_stiffness,
        6 => &mut p.subgrade_stiffness,
        7 => &mut p.sleeper_spacing,
        8 => &mut p.loss_angle,
        _ => &mut p.damping_reference_hz,
    }
}

const VEHICLE_FIELDS: [&str; 13] = [
    "car_body_mass",
    "car_body_pitch_inertia",
    "bogie_mass",
    "bogie_pitch_inertia",
    "wheelset_mass",
    "secondary_stiffness",
    "secondary_damping",
    "primary_stiffness",
    "primary_damping",
    "half_bogie_spacing",
    "half_wheelbase",
    "contact_constant",
    "gravity",
];

fn vehicle_field(p: &mut VehicleParams, i: usize) -> &mut f64 {
    match i {
        0 => &mut p.car_body_mass,
        1 => &mut p.car_body_pitch_inertia,
        2 => &mut p.bogie_mass,
        3 => &mut p.bogie_pitch_inertia,
        4 => &mut p.wheelset_mass,
        5 => &mut p.secondary_stiffness,
        6 => &mut p.secondary_damping,
        7 => &mut p.primary_stiffness,
        8 => &mut p.primary_damping,
        9 => &mut p.half_bogie_spacing,
        10 => &mut p.half_wheelbase,
        11 => &mut p.contact_constant,
        _ => &mut p.gravity,
    }
}

/// A value outside "finite and > 0" (for dampings, outside "finite and ≥ 0": `nonneg`).
fn invalid_positive(nonneg: bool) -> BoxedStrategy<f64> {
    let neg = if nonneg {
        prop_oneof![(-1e300..-1e-300f64), Just(-f64::MIN_POSITIVE)].boxed()
    } else {
        prop_oneof![(-1e300..-1e-300f64), Just(0.0), Just(-0.0)].boxed()
    };
    prop_oneof![
        3 => neg,
        1 => Just(f64::NAN),
        1 => Just(f64::INFINITY),
        1 => Just(f64::NEG_INFINITY),
    ]
    .boxed()
}

/// A loss angle outside [0, π/2).
fn invalid_loss_angle() -> impl Strategy<Value = f64> {
    prop_oneof![
        (-10.0..-1e-12f64),
        Just(FRAC_PI_2),
        (FRAC_PI_2..1e6f64),
        Just(f64::NAN),
        Just(f64::INFINITY),
        Just(f64::NEG_INFINITY),
    ]
}

/// The refused value must be echoed (NaN as NaN).
fn same(a: f64, b: f64) -> bool {
    a.to_bits() == b.to_bits() || (a.is_nan() && b.is_nan())
}

proptest! {
    #![proptest_config(config(256))]

    /// One bad track field: refused, naming that field and its value.
    #[test]
    fn hostile_track_field_is_named(i in 0usize..10, bad_pos in invalid_positive(false), bad_nu in invalid_loss_angle()) {
        let mut p = TrackParams::default();
        let bad = if i == 8 { bad_nu } else { bad_pos };
        *track_field(&mut p, i) = bad;
        match Track::<c64>::new(&p) {
            Err(Error::InvalidParameter { name, value, .. }) => {
                prop_assert_eq!(name, TRACK_FIELDS[i]);
                prop_assert!(same(value, bad), "{} echoed {} for {}", name, value, bad);
            }
            other => prop_assert!(false, "{} = {}: {:?}", TRACK_FIELDS[i], bad, other),
        }
        // and the coupled model refuses it the same way
        match CoupledModel::<c64>::new(&VehicleParams::default(), &p, 0.1) {
            Err(Error::InvalidParameter { name, .. }) => prop_assert_eq!(name, TRACK_FIELDS[i]),
            other => prop_assert!(false, "{:?}", other),
        }
    }

    /// `elements_per_span` outside 1..=64.
    #[test]
    fn hostile_mesh_is_named(ne in prop_oneof![Just(0usize), (MAX_ELEMENTS_PER_SPAN + 1)..100_000]) {
        let p = TrackParams { elements_per_span: ne, ..TrackParams::default() };
        match Track::<c64>::new(&p) {
            Err(Error::InvalidParameter { name, value, .. }) => {
                prop_assert_eq!(name, "elements_per_span");
                prop_assert_eq!(value, ne as f64);
            }
            other => prop_assert!(false, "{}: {:?}", ne, other),
        }
    }

    /// One bad vehicle field: refused, naming that field and its value. Dampings may be 0.
    #[test]
    fn hostile_vehicle_field_is_named(i in 0usize..13, bad_pos in invalid_positive(false), bad_damp in invalid_positive(true)) {
        let mut p = VehicleParams::default();
        let bad = if i == 6 || i == 8 { bad_damp } else { bad_pos };
        *vehicle_field(&mut p, i) = bad;
        match CoupledModel::<c64>::new(&p, &TrackParams::default(), 0.1) {
            Err(Error::InvalidParameter { name, value, .. }) => {
                prop_assert_eq!(name, VEHICLE_FIELDS[i]);
                prop_assert!(same(value, bad), "{} echoed {} for {}", name, value, bad);
            }
            other => prop_assert!(false, "{} = {}: {:?}", VEHICLE_FIELDS[i], bad, other),
        }
    }

    /// Geometry: l_c ≤ l_t, an offset outside [0, l], a bad frequency or speed.
    #[test]
    fn hostile_geometry_and_sweep_inputs_are_named(
        ratio in 0.01..1.0f64,
        off in prop_oneof![(-1e3..-1e-9f64), (0.5400001..1e3f64), Just(f64::NAN), Just(f64::INFINITY)],
        w in prop_oneof![(-1e6..0.0f64), Just(f64::NAN), Just(f64::INFINITY), Just(f64::NEG_INFINITY)],
        v in prop_oneof![(-1e3..0.0f64), Just(f64::NAN), Just(f64::INFINITY)],
    ) {
        let d = VehicleParams::default();
        let p = VehicleParams { half_bogie_spacing: d.half_wheelbase * ratio, ..d };
        match CoupledModel::<c64>::new(&p, &TrackParams::default(), 0.1) {
            Err(Error::InvalidParameter { name, .. }) => prop_assert_eq!(name, "half_bogie_spacing"),
            other => prop_assert!(false, "{:?}", other),
        }
        match CoupledModel::<c64>::new(&d, &TrackParams::default(), off) {
            Err(Error::InvalidParameter { name, .. }) => prop_assert_eq!(name, "first_wheel_offset"),
            other => prop_assert!(false, "offset {}: {:?}", off, other),
        }
        let m = CoupledModel::<c64>::new(&d, &TrackParams::default(), 0.27).unwrap();
        match m.transfer(w) {
            Err(Error::InvalidParameter { name, .. }) => prop_assert_eq!(name, "omega"),
            other => prop_assert!(false, "omega {}: {:?}", w, other.map(|_| ())),
        }
        match m.psd(&PaperComposite::new(), v, &[10.0], &[Response::CAR_BODY_ACCELERATION]) {
            Err(Error::InvalidParameter { name, .. }) => prop_assert_eq!(name, "speed"),
            other => prop_assert!(false, "speed {}: {:?}", v, other.map(|_| ())),
        }
        match m.psd(&PaperComposite::new(), 30.0, &[10.0, w / (2.0 * PI)], &[Response::CAR_BODY_ACCELERATION]) {
            Err(Error::InvalidParameter { name, .. }) => prop_assert_eq!(name, "f_hz"),
            other => prop_assert!(false, "f {}: {:?}", w, other.map(|_| ())),
        }
    }
}

/// A value inside "finite and > 0": the two edges, or the default moved by up to 30 decades
/// either way, or the default itself (so that most cases vary only a few fields).
fn valid_positive(default: f64) -> impl Strategy<Value = f64> {
    prop_oneof![
        6 => Just(default),
        1 => Just(f64::MIN_POSITIVE),
        1 => Just(f64::MAX),
        1 => Just(5e-324),
        4 => (-30.0..30.0f64).prop_map(move |e| default * 10f64.powf(e)),
    ]
}

/// A loss angle inside [0, π/2), edges included.
fn valid_loss_angle() -> impl Strategy<Value = f64> {
    prop_oneof![
        Just(0.0),
        Just(FRAC_PI_2 - 1e-12),
        Just(0.2),
        (0.0..FRAC_PI_2)
    ]
}

fn valid_extreme_track() -> impl Strategy<Value = TrackParams> {
    let d = TrackParams::default();
    (
        (
            valid_positive(d.rail_mass_per_length),
            valid_positive(d.rail_bending_stiffness),
            valid_positive(d.sleeper_mass),
            valid_positive(d.ballast_mass),
        ),
        (
            valid_positive(d.railpad_stiffness),
            valid_positive(d.ballast_stiffness),
            valid_positive(d.subgrade_stiffness),
            valid_positive(d.sleeper_spacing),
        ),
        valid_loss_angle(),
        prop_oneof![4 => Just(1usize), 1 => Just(MAX_ELEMENTS_PER_SPAN), 2 => 1usize..8],
        (valid_positive(d.damping_reference_hz), any::<bool>()),
        (
            railvib::strategies::rail_model(),
            valid_positive(d.rail_shear_stiffness),
            valid_positive(d.rail_rotary_inertia),
        ),
    )
        .prop_map(
            |((a, b, c, e), (f, g, h, l), nu, ne, (fref, viscous), (model, kga, rho_i))| {
                TrackParams {
                    rail_mass_per_length: a,
                    rail_bending_stiffness: b,
                    sleeper_mass: c,
                    ballast_mass: e,
                    railpad_stiffness: f,
                    ballast_stiffness: g,
                    subgrade_stiffness: h,
                    sleeper_spacing: l,
                    loss_angle: nu,
                    elements_per_span: ne,
                    damping: if viscous {
                        railvib::track::Damping::Viscous
                    } else {
                        railvib::track::Damping::Hysteretic
                    },
                    damping_reference_hz: fref,
                    rail_model: model,
                    rail_shear_stiffness: kga,
                    rail_rotary_inertia: rho_i,
                    rail_element: railvib::track::RailElement::Finite,
                }
            },
        )
}

fn valid_extreme_vehicle() -> impl Strategy<Value = VehicleParams> {
    let d = VehicleParams::default();
    (
        (
            valid_positive(d.car_body_mass),
            valid_positive(d.car_body_pitch_inertia),
            valid_positive(d.bogie_mass),
            valid_positive(d.bogie_pitch_inertia),
            valid_positive(d.wheelset_mass),
        ),
        (
            valid_positive(d.secondary_stiffness),
            prop_oneof![Just(0.0), valid_positive(d.secondary_damping)],
            valid_positive(d.primary_stiffness),
            prop_oneof![Just(0.0), valid_positive(d.primary_damping)],
        ),
        (
            valid_positive(d.half_wheelbase),
            // l_c = l_t (1 + δ), δ > 0 across decades
            prop_oneof![Just(6.5), (-12.0..12.0f64).prop_map(|e| 10f64.powf(e))],
            valid_positive(d.contact_constant),
            valid_positive(d.gravity),
        ),
    )
        .prop_map(
            |((mc, jc, mt, jt, mw), (kc, cc, kt, ct), (lt, delta, g, grav))| VehicleParams {
                car_body_mass: mc,
                car_body_pitch_inertia: jc,
                bogie_mass: mt,
                bogie_pitch_inertia: jt,
                wheelset_mass: mw,
                secondary_stiffness: kc,
                secondary_damping: cc,
                primary_stiffness: kt,
                primary_damping: ct,
                half_bogie_spacing: lt * (1.0 + delta),
                half_wheelbase: lt,
                contact_constant: g,
                gravity: grav,
            },
        )
        .prop_filter("l_c > l_t after rounding", |v| {
            v.half_bogie_spacing > v.half_wheelbase && v.half_bogie_spacing.is_finite()
        })
}

fn finite(z: c64) -> bool {
    z.re.is_finite() && z.im.is_finite()
}

/// A value of "finite and > 0" across decades but representable with every other field so
/// drawn: the default moved by up to 30 decades either way, or the default itself.
fn decades(default: f64) -> impl Strategy<Value = f64> {
    prop_oneof![
        2 => Just(default),
        3 => (-30.0..30.0f64).prop_map(move |e| default * 10f64.powf(e)),
    ]
}

/// Extremes that are representable together (every rule of `rules::first_invalid_track`
/// holds): masses, stiffnesses, κGA, ρI and the damping reference across ±30 decades, the
/// sleeper spacing across ×[0.1, 1000], ν at its edges (0 and π/2 − 1e-12) or inside, 1, 64
/// or 1–7 elements per span, either damping and any rail model. The largest product the
/// rules form (`12 EI / l_e³`, the Timoshenko `70 φ²`) stays below 1e250.
fn representable_extreme_track() -> impl Strategy<Value = TrackParams> {
    let d = TrackParams::default();
    (
        (
            decades(d.rail_mass_per_length),
            decades(d.rail_bending_stiffness),
            decades(d.sleeper_mass),
            decades(d.ballast_mass),
        ),
        (
            decades(d.railpad_stiffness),
            decades(d.ballast_stiffness),
            decades(d.subgrade_stiffness),
            (-1.0..3.0f64).prop_map(move |e| d.sleeper_spacing * 10f64.powf(e)),
        ),
        valid_loss_angle(),
        prop_oneof![4 => Just(1usize), 1 => Just(MAX_ELEMENTS_PER_SPAN), 2 => 1usize..8],
        // within its range, [1e-6, 1e5] Hz (a frequency an analysis can take)
        (
            prop_oneof![
                2 => Just(d.damping_reference_hz),
                3 => (-6.0..5.0f64).prop_map(|e| 10f64.powf(e)),
            ],
            any::<bool>(),
        ),
        (
            railvib::strategies::rail_model(),
            decades(d.rail_shear_stiffness),
            decades(d.rail_rotary_inertia),
        ),
    )
        .prop_map(
            |((a, b, c, e), (f, g, h, l), nu, ne, (fref, viscous), (model, kga, rho_i))| {
                TrackParams {
                    rail_mass_per_length: a,
                    rail_bending_stiffness: b,
                    sleeper_mass: c,
                    ballast_mass: e,
                    railpad_stiffness: f,
                    ballast_stiffness: g,
                    subgrade_stiffness: h,
                    sleeper_spacing: l,
                    loss_angle: nu,
                    elements_per_span: ne,
                    damping: if viscous {
                        railvib::track::Damping::Viscous
                    } else {
                        railvib::track::Damping::Hysteretic
                    },
                    damping_reference_hz: fref,
                    rail_model: model,
                    rail_shear_stiffness: kga,
                    rail_rotary_inertia: rho_i,
                    rail_element: railvib::track::RailElement::Finite,
                }
            },
        )
}

/// A vehicle of extremes that are representable on [`representable_extreme_track`]: masses,
/// inertias, stiffnesses, the contact constant and gravity across ±30 decades, dampings 0 or
/// across ±30 decades, `l_t` across ×[1e-3, 10] and `l_c = l_t (1 + δ)` with δ in
/// [1e-6, 100] — so the vehicle is at most 1e5 spans long and its wheels at least 1e-9 m apart
/// (`rules::first_invalid_model`).
fn representable_extreme_vehicle() -> impl Strategy<Value = VehicleParams> {
    let d = VehicleParams::default();
    (
        (
            decades(d.car_body_mass),
            decades(d.car_body_pitch_inertia),
            decades(d.bogie_mass),
            decades(d.bogie_pitch_inertia),
            decades(d.wheelset_mass),
        ),
        (
            decades(d.secondary_stiffness),
            prop_oneof![Just(0.0), decades(d.secondary_damping)],
            decades(d.primary_stiffness),
            prop_oneof![Just(0.0), decades(d.primary_damping)],
        ),
        (
            (-3.0..1.0f64).prop_map(move |e| d.half_wheelbase * 10f64.powf(e)),
            (-6.0..2.0f64).prop_map(|e| 10f64.powf(e)),
            decades(d.contact_constant),
            decades(d.gravity),
        ),
    )
        .prop_map(
            |((mc, jc, mt, jt, mw), (kc, cc, kt, ct), (lt, delta, g, grav))| VehicleParams {
                car_body_mass: mc,
                car_body_pitch_inertia: jc,
                bogie_mass: mt,
                bogie_pitch_inertia: jt,
                wheelset_mass: mw,
                secondary_stiffness: kc,
                secondary_damping: cc,
                primary_stiffness: kt,
                primary_damping: ct,
                half_bogie_spacing: lt * (1.0 + delta),
                half_wheelbase: lt,
                contact_constant: g,
                gravity: grav,
            },
        )
}

/// Two thirds of the cases are extremes representable together, one third the edges of every
/// field's range (the smallest positive and the largest finite double, subnormals), mostly
/// refused by the representability rules.
fn extreme_case() -> impl Strategy<Value = (TrackParams, VehicleParams)> {
    prop_oneof![
        2 => (representable_extreme_track(), representable_extreme_vehicle()),
        1 => (valid_extreme_track(), valid_extreme_vehicle()),
    ]
}

/// Valid but extreme parameters are accepted, and every result is finite or a documented
/// numerical error — never a panic, never a NaN inside an `Ok`; and the drawing reaches the
/// computations: a coupled model is built in at least half of the 160 cases (without the
/// representable extremes of [`extreme_case`], 18 of 164 were).
#[test]
fn valid_extremes_are_accepted_and_finite() {
    use proptest::test_runner::TestRunner;
    use std::sync::atomic::{AtomicUsize, Ordering};
    let (built, cases) = (AtomicUsize::new(0), AtomicUsize::new(0));
    let strategy = (
        extreme_case(),
        0.0..=1.0f64,
        freq_hz(1e-3, 1e4),
        prop_oneof![Just(1e-6f64), Just(3600.0), (1e-3..3600.0f64)],
    );
    let mut runner = TestRunner::new(config(160));
    let result = runner.run(&strategy, |((t, v), off, f, kmh)| {
        cases.fetch_add(1, Ordering::Relaxed);
        // OpenBLAS 0.3.21's threaded zgetrf crashed (SIGSEGV) on a 126-dof cell with a subnormal
        // rail mass; railvib's matrices are far too small for BLAS threads, and sweeps run it
        // single-threaded anyway.
        railvib::single_threaded_blas();
        // the documented refusals of valid fields whose combination is not representable
        let track = Track::<c64>::new(&t);
        match (&track, first_invalid_track(&t)) {
            (Ok(_), None) => {}
            (Err(Error::InvalidParameter { name, .. }), Some(n)) => {
                prop_assert_eq!(*name, n);
                return Ok(());
            }
            (other, expected) => prop_assert!(
                false,
                "{:?}: expected {:?}, got {:?}",
                t,
                expected,
                other.as_ref().err()
            ),
        }
        let track = track.unwrap();
        let w = 2.0 * PI * f;
        match track.point_receptance(0.3 * t.sleeper_spacing, w) {
            Ok(g) => prop_assert!(finite(g)),
            Err(e) => prop_assert!(numerical(&e), "{e:?}"),
        }
        match track.propagation_moduli(w) {
            Ok(m) => prop_assert!(m.iter().all(|x| x.is_finite() && *x <= 1.0 + 1e-6), "{m:?}"),
            Err(e) => prop_assert!(numerical(&e), "{e:?}"),
        }
        let off = off * t.sleeper_spacing;
        let model = CoupledModel::<c64>::new(&v, &t, off);
        match (&model, first_invalid_model(&v, &t, off)) {
            (Ok(_), None) => {}
            (Err(Error::InvalidParameter { name, .. }), Some(n)) => {
                prop_assert_eq!(*name, n);
                return Ok(());
            }
            (other, expected) => prop_assert!(
                false,
                "{:?} {:?}: expected {:?}, got {:?}",
                v,
                t,
                expected,
                other.as_ref().err()
            ),
        }
        let model = model.unwrap();
        built.fetch_add(1, Ordering::Relaxed);
        match model.transfer(w) {
            Ok(tr) => prop_assert!(tr.h.iter().all(|z| finite(*z))),
            Err(e) => prop_assert!(numerical(&e), "{e:?}"),
        }
        match model.psd(
            &PaperComposite::new(),
            kmh / 3.6,
            &[0.5 * f, f],
            &[
                Response::CAR_BODY_ACCELERATION,
                Response::WheelForce(0),
                Response::RailDisplacement(3),
            ],
        ) {
            Ok(p) => prop_assert!(p
                .psds
                .iter()
                .all(|x| x.values.iter().all(|v| v.is_finite() && *v >= 0.0))),
            Err(e) => prop_assert!(numerical(&e), "{e:?}"),
        }
        Ok(())
    });
    if let Err(e) = result {
        panic!("{e}");
    }
    let (built, cases) = (built.into_inner(), cases.into_inner());
    eprintln!("a coupled model in {built} of {cases} cases");
    assert!(
        2 * built >= cases,
        "a coupled model in only {built} of {cases} cases"
    );
}
