//! The documented input rules, stated again independently of the library (which field is
//! refused first, in the order the docs give), for the robustness properties.

use railvib::track::TrackParams;
use railvib::vehicle::VehicleParams;
use railvib::Error;

fn bad_positive(x: f64) -> bool {
    !(x.is_finite() && x > 0.0)
}

/// The first field of `t` outside its documented range, in the order `TrackParams::validate`
/// documents (an independent statement of the rules, not a call into them).
pub fn first_invalid_track(t: &TrackParams) -> Option<&'static str> {
    let positive = [
        ("rail_mass_per_length", t.rail_mass_per_length),
        ("rail_bending_stiffness", t.rail_bending_stiffness),
        ("sleeper_mass", t.sleeper_mass),
        ("ballast_mass", t.ballast_mass),
        ("railpad_stiffness", t.railpad_stiffness),
        ("ballast_stiffness", t.ballast_stiffness),
        ("subgrade_stiffness", t.subgrade_stiffness),
        ("sleeper_spacing", t.sleeper_spacing),
    ];
    if let Some((n, _)) = positive.iter().find(|(_, x)| bad_positive(*x)) {
        return Some(n);
    }
    if !(t.loss_angle.is_finite()
        && t.loss_angle >= 0.0
        && t.loss_angle < std::f64::consts::FRAC_PI_2)
    {
        return Some("loss_angle");
    }
    // a frequency an analysis can take: [1e-6, 1e5] Hz
    if bad_positive(t.damping_reference_hz) || !(1e-6..=1e5).contains(&t.damping_reference_hz) {
        return Some("damping_reference_hz");
    }
    if !(1..=64).contains(&t.elements_per_span) {
        return Some("elements_per_span");
    }
    // the rail models' own fields, for every model: κGA > 0, ρI ≥ 0
    if bad_positive(t.rail_shear_stiffness) {
        return Some("rail_shear_stiffness");
    }
    if !(t.rail_rotary_inertia.is_finite() && t.rail_rotary_inertia >= 0.0) {
        return Some("rail_rotary_inertia");
    }
    // the cell's matrices must be representable
    let le = t.sleeper_spacing / t.elements_per_span as f64;
    // of the two fields a derived value combines, the one furthest in decades from its default
    let d = TrackParams::default();
    let l = ("sleeper_spacing", t.sleeper_spacing, d.sleeper_spacing);
    let kb = (
        "ballast_stiffness",
        t.ballast_stiffness,
        d.ballast_stiffness,
    );
    let ei = t.rail_bending_stiffness;
    if !(12.0 * ei / (le * le * le)).is_finite() {
        return Some(furthest(
            ("rail_bending_stiffness", ei, d.rail_bending_stiffness),
            l,
        ));
    }
    if !(156.0 * t.rail_mass_per_length * le).is_finite()
        || !(156.0 * t.rail_mass_per_length * le * le * le).is_finite()
    {
        let mr = (
            "rail_mass_per_length",
            t.rail_mass_per_length,
            d.rail_mass_per_length,
        );
        return Some(furthest(mr, l));
    }
    if !(t.railpad_stiffness + t.ballast_stiffness).is_finite() {
        let kp = (
            "railpad_stiffness",
            t.railpad_stiffness,
            d.railpad_stiffness,
        );
        return Some(furthest(kp, kb));
    }
    if !(t.ballast_stiffness + t.subgrade_stiffness).is_finite() {
        let kf = (
            "subgrade_stiffness",
            t.subgrade_stiffness,
            d.subgrade_stiffness,
        );
        return Some(furthest(kf, kb));
    }
    if !(2.0 * std::f64::consts::PI * t.damping_reference_hz).is_finite() {
        return Some("damping_reference_hz");
    }
    // then the Timoshenko element's φ = 12 EI/(κGA l_e²) with 70 φ², and the rotary mass
    // ρI/l_e, ρI l_e
    let phi = 12.0 * ei / (t.rail_shear_stiffness * le * le);
    if t.rail_model == railvib::track::RailModel::Timoshenko && !(70.0 * phi * phi).is_finite() {
        return Some("rail_shear_stiffness");
    }
    let ri = t.rail_rotary_inertia;
    if t.rail_model != railvib::track::RailModel::EulerBernoulli
        && !((36.0 * ri / le).is_finite() && (10.0 * ri * le).is_finite())
    {
        return Some("rail_rotary_inertia");
    }
    None
}

/// Of `a` and `b` (name, value, default), the one whose value is further in decades from its
/// default (`a` on a tie).
fn furthest(a: (&'static str, f64, f64), b: (&'static str, f64, f64)) -> &'static str {
    let dec = |(_, v, d): (&str, f64, f64)| (v / d).log10().abs();
    if dec(b) > dec(a) {
        b.0
    } else {
        a.0
    }
}

/// The same for a vehicle (`VehicleParams::validate`'s order; dampings may be 0).
pub fn first_invalid_vehicle(v: &VehicleParams) -> Option<&'static str> {
    let fields = [
        ("car_body_mass", v.car_body_mass, false),
        ("car_body_pitch_inertia", v.car_body_pitch_inertia, false),
        ("bogie_mass", v.bogie_mass, false),
        ("bogie_pitch_inertia", v.bogie_pitch_inertia, false),
        ("wheelset_mass", v.wheelset_mass, false),
        ("secondary_stiffness", v.secondary_stiffness, false),
        ("secondary_damping", v.secondary_damping, true),
        ("primary_stiffness", v.primary_stiffness, false),
        ("primary_damping", v.primary_damping, true),
        ("half_bogie_spacing", v.half_bogie_spacing, false),
        ("half_wheelbase", v.half_wheelbase, false),
        ("contact_constant", v.contact_constant, false),
        ("gravity", v.gravity, false),
    ];
    for (n, x, may_be_zero) in fields {
        let bad = if may_be_zero {
            !(x.is_finite() && x >= 0.0)
        } else {
            bad_positive(x)
        };
        if bad {
            return Some(n);
        }
    }
    if v.half_bogie_spacing <= v.half_wheelbase {
        return Some("half_bogie_spacing");
    }
    if !(2.0 * (v.half_bogie_spacing + v.half_wheelbase)).is_finite() {
        return Some("half_bogie_spacing");
    }
    let p0 = (v.car_body_mass + 2.0 * v.bogie_mass + 4.0 * v.wheelset_mass) * v.gravity / 8.0;
    if !p0.is_finite() {
        // of the masses and gravity, the one furthest in decades from its default
        let d = VehicleParams::default();
        let dec = |x: f64, dx: f64| (x / dx).log10().abs();
        let mut best = ("car_body_mass", dec(v.car_body_mass, d.car_body_mass));
        for (n, x, dx) in [
            ("bogie_mass", v.bogie_mass, d.bogie_mass),
            ("wheelset_mass", v.wheelset_mass, d.wheelset_mass),
            ("gravity", v.gravity, d.gravity),
        ] {
            if dec(x, dx) > best.1 {
                best = (n, dec(x, dx));
            }
        }
        return Some(best.0);
    }
    let kh = 3.0 * p0.cbrt() / v.contact_constant;
    if !(kh.is_finite() && kh > 0.0) {
        return Some("contact_constant");
    }
    None
}

/// What `CoupledModel::new(v, t, off)` must refuse first: the track, the offset in [0, l], the
/// vehicle, then a vehicle more than 100000 spans long (named `sleeper_spacing`).
pub fn first_invalid_model(v: &VehicleParams, t: &TrackParams, off: f64) -> Option<&'static str> {
    first_invalid_track(t)
        .or_else(|| {
            (!(off.is_finite() && off >= 0.0 && off <= t.sleeper_spacing))
                .then_some("first_wheel_offset")
        })
        .or_else(|| first_invalid_vehicle(v))
        .or_else(|| {
            let len = 2.0 * v.half_bogie_spacing + 2.0 * v.half_wheelbase;
            let spans = len / t.sleeper_spacing;
            (spans.is_nan() || spans > 1e5).then_some("sleeper_spacing")
        })
        .or_else(|| {
            // contact points at least 1e-9 m apart
            let (lt, lc) = (v.half_wheelbase, v.half_bogie_spacing);
            let x = [
                off,
                off + 2.0 * lt,
                off + 2.0 * lc,
                off + 2.0 * lc + 2.0 * lt,
            ];
            let close = (0..4).any(|i| (0..i).any(|j| (x[i] - x[j]).abs() < 1e-9));
            close.then_some("wheel_position")
        })
}

/// The numerical failures that a valid input may meet, each naming the frequency: a singular or
/// non-finite system, a LAPACK failure, or a single-precision answer refused by its check.
pub fn numerical(e: &Error) -> bool {
    matches!(
        e,
        Error::Singular { .. }
            | Error::NonFinite { .. }
            | Error::Linalg(_)
            | Error::Precision { .. }
    )
}
