//! proptest strategies for code that embeds railvib (feature `proptest`), in the manner of
//! nalgebra's `proptest-support`: physically valid inputs within a stated envelope, generated
//! valid by construction, and hostile variants for robustness suites. railvib's own `proptests/`
//! use them.
//!
//! | strategy | envelope |
//! |---|---|
//! | [`track_params`] | every Table 2 value × [0.5, 1.5]; ν = 0 (¼ of cases) or in [0.01, 0.5]; 1 element/span |
//! | [`track_params_wide`] | every Table 2 value × [0.1, 1.9] (±90 %), ν in {0} ∪ [0, 0.5], 1–4 elements |
//! | [`vehicle_params`] | every Table 1 value × [0.5, 1.5], with `l_c > l_t` kept |
//! | [`spectrum`] | the paper's, FRA 1–6, German low/high |
//! | [`scenario_text`] | a valid scenario file drawing on the above |
//! | [`hostile_f64`] | any finite value, ±0, ±∞, NaN, subnormals, huge and tiny |
//! | [`hostile_track_params`], [`hostile_vehicle_params`] | every field from [`hostile_f64`] |
//! | [`mutated_scenario_text`] | a valid file with bytes flipped, lines dropped or keys misspelt |

use crate::irregularity::{Fra, German, IrregularitySpectrum, PaperComposite};
use crate::track::TrackParams;
use crate::vehicle::VehicleParams;
use proptest::prelude::*;

/// A factor in `[lo, hi]`.
fn factor(lo: f64, hi: f64) -> impl Strategy<Value = f64> {
    lo..hi
}

/// ν: exactly 0 in a quarter of the cases, else in [0.01, 0.5].
pub fn loss_angle() -> impl Strategy<Value = f64> {
    prop_oneof![1 => Just(0.0), 3 => 0.01..0.5f64]
}

fn scaled_track(f: [f64; 8], nu: f64, ne: usize) -> TrackParams {
    let p = TrackParams::default();
    TrackParams {
        rail_mass_per_length: p.rail_mass_per_length * f[0],
        rail_bending_stiffness: p.rail_bending_stiffness * f[1],
        sleeper_mass: p.sleeper_mass * f[2],
        ballast_mass: p.ballast_mass * f[3],
        railpad_stiffness: p.railpad_stiffness * f[4],
        ballast_stiffness: p.ballast_stiffness * f[5],
        subgrade_stiffness: p.subgrade_stiffness * f[6],
        sleeper_spacing: p.sleeper_spacing * f[7],
        loss_angle: nu,
        elements_per_span: ne,
        ..p
    }
}

/// A track with every parameter within ±50 % of Table 2 (one element per span), any rail model
/// ([`rail_model`]) with κGA and ρI within ±50 % of their defaults.
pub fn track_params() -> impl Strategy<Value = TrackParams> {
    (
        proptest::array::uniform8(factor(0.5, 1.5)),
        loss_angle(),
        rail_model(),
        proptest::array::uniform2(factor(0.5, 1.5)),
    )
        .prop_map(|(f, nu, model, g)| {
            let p = scaled_track(f, nu, 1);
            TrackParams {
                rail_model: model,
                rail_shear_stiffness: p.rail_shear_stiffness * g[0],
                rail_rotary_inertia: p.rail_rotary_inertia * g[1],
                ..p
            }
        })
}

/// The rail's beam theory: each of the three equally often.
pub fn rail_model() -> impl Strategy<Value = crate::track::RailModel> {
    use crate::track::RailModel;
    prop_oneof![
        Just(RailModel::EulerBernoulli),
        Just(RailModel::Rayleigh),
        Just(RailModel::Timoshenko)
    ]
}

/// A track with every parameter within ±90 % of Table 2, ν in [0, 0.5] (exact 0 included) and
/// 1–4 elements per span: the numerical envelope of issue #7 (Euler–Bernoulli rail).
pub fn track_params_wide() -> impl Strategy<Value = TrackParams> {
    (
        proptest::array::uniform8(factor(0.1, 1.9)),
        prop_oneof![1 => Just(0.0), 3 => 0.0..0.5f64],
        1usize..5,
    )
        .prop_map(|(f, nu, ne)| scaled_track(f, nu, ne))
}

/// A vehicle with every Table 1 parameter within ±50 %, `l_c > l_t` kept.
pub fn vehicle_params() -> impl Strategy<Value = VehicleParams> {
    (proptest::array::uniform12(factor(0.5, 1.5))).prop_map(|f| {
        let p = VehicleParams::default();
        VehicleParams {
            car_body_mass: p.car_body_mass * f[0],
            car_body_pitch_inertia: p.car_body_pitch_inertia * f[1],
            bogie_mass: p.bogie_mass * f[2],
            bogie_pitch_inertia: p.bogie_pitch_inertia * f[3],
            wheelset_mass: p.wheelset_mass * f[4],
            secondary_stiffness: p.secondary_stiffness * f[5],
            secondary_damping: p.secondary_damping * f[6],
            primary_stiffness: p.primary_stiffness * f[7],
            primary_damping: p.primary_damping * f[8],
            half_bogie_spacing: p.half_bogie_spacing * f[9],
            half_wheelbase: p.half_wheelbase * f[10],
            contact_constant: p.contact_constant * f[11],
            gravity: p.gravity,
        }
    })
}

/// One of the built-in spectra.
pub fn spectrum() -> impl Strategy<Value = Box<dyn IrregularitySpectrum>> {
    prop_oneof![
        Just(()).prop_map(|_| Box::new(PaperComposite::new()) as Box<dyn IrregularitySpectrum>),
        (1u8..=6).prop_map(
            |g| Box::new(Fra::new(g).expect("grade in 1..=6")) as Box<dyn IrregularitySpectrum>
        ),
        Just(()).prop_map(|_| Box::new(German::Low) as Box<dyn IrregularitySpectrum>),
        Just(()).prop_map(|_| Box::new(German::High) as Box<dyn IrregularitySpectrum>),
    ]
}

/// Any `f64` a hostile caller might pass: ordinary values, ±0, ±∞, NaN, subnormals, extremes.
pub fn hostile_f64() -> impl Strategy<Value = f64> {
    prop_oneof![
        4 => -1e3..1e3f64,
        2 => proptest::num::f64::ANY,
        1 => Just(f64::NAN),
        1 => Just(f64::INFINITY),
        1 => Just(f64::NEG_INFINITY),
        1 => Just(0.0),
        1 => Just(-0.0),
        1 => Just(f64::MIN_POSITIVE / 4.0),
        1 => Just(f64::MAX),
        1 => Just(1e-300),
    ]
}

/// A track whose every field comes from [`hostile_f64`] (and any `elements_per_span`, either
/// damping model).
pub fn hostile_track_params() -> impl Strategy<Value = TrackParams> {
    (proptest::array::uniform12(hostile_f64()), 0usize..3000).prop_map(|(v, ne)| TrackParams {
        rail_mass_per_length: v[0],
        rail_bending_stiffness: v[1],
        sleeper_mass: v[2],
        ballast_mass: v[3],
        railpad_stiffness: v[4],
        ballast_stiffness: v[5],
        subgrade_stiffness: v[6],
        sleeper_spacing: v[7],
        loss_angle: v[8],
        elements_per_span: ne,
        damping: if ne % 2 == 0 {
            crate::track::Damping::Hysteretic
        } else {
            crate::track::Damping::Viscous
        },
        damping_reference_hz: v[9],
        rail_shear_stiffness: v[10],
        rail_rotary_inertia: v[11],
        rail_model: match ne % 3 {
            0 => crate::track::RailModel::EulerBernoulli,
            1 => crate::track::RailModel::Rayleigh,
            _ => crate::track::RailModel::Timoshenko,
        },
        rail_element: crate::track::RailElement::Finite,
    })
}

/// A vehicle whose every field comes from [`hostile_f64`].
pub fn hostile_vehicle_params() -> impl Strategy<Value = VehicleParams> {
    (proptest::array::uniform13(hostile_f64())).prop_map(|v| VehicleParams {
        car_body_mass: v[0],
        car_body_pitch_inertia: v[1],
        bogie_mass: v[2],
        bogie_pitch_inertia: v[3],
        wheelset_mass: v[4],
        secondary_stiffness: v[5],
        secondary_damping: v[6],
        primary_stiffness: v[7],
        primary_damping: v[8],
        half_bogie_spacing: v[9],
        half_wheelbase: v[10],
        contact_constant: v[11],
        gravity: v[12],
    })
}

/// A valid scenario file: random track and vehicle values in the ±50 % envelope, a speed in
/// 20–400 km/h, a built-in spectrum and a short log grid (so that running it is quick).
pub fn scenario_text() -> impl Strategy<Value = String> {
    (track_params(), vehicle_params(), 20.0..400.0f64, 0usize..9, 10usize..60).prop_map(|(t, v, kmh, sp, pts)| {
        let spectra = ["paper", "fra-1", "fra-2", "fra-3", "fra-4", "fra-5", "fra-6", "german-low", "german-high"];
        format!(
            "[vehicle]\ncar_body_mass = {:?}\nbogie_mass = {:?}\nwheelset_mass = {:?}\nsecondary_stiffness = {:?}\nprimary_stiffness = {:?}\nhalf_bogie_spacing = {:?}\nhalf_wheelbase = {:?}\n\n\
             [track]\nrail_mass_per_length = {:?}\nrail_bending_stiffness = {:?}\nsleeper_mass = {:?}\nballast_mass = {:?}\nrailpad_stiffness = {:?}\n\
             ballast_stiffness = {:?}\nsubgrade_stiffness = {:?}\nsleeper_spacing = {:?}\nloss_angle = {:?}\n\n\
             [excitation]\nspeed_kmh = {:?}\nspectrum = \"{}\"\n\n[analysis]\nf_min_hz = 1.0\nf_max_hz = 200.0\npoints = {pts}\nspacing = \"log\"\n",
            v.car_body_mass, v.bogie_mass, v.wheelset_mass, v.secondary_stiffness, v.primary_stiffness, v.half_bogie_spacing, v.half_wheelbase,
            t.rail_mass_per_length, t.rail_bending_stiffness, t.sleeper_mass, t.ballast_mass, t.railpad_stiffness,
            t.ballast_stiffness, t.subgrade_stiffness, t.sleeper_spacing, t.loss_angle, kmh, spectra[sp]
        )
    })
}

/// A valid scenario file mutated: a byte replaced, a line dropped or duplicated, a key
/// misspelt, or a value replaced by a hostile one.
pub fn mutated_scenario_text() -> impl Strategy<Value = String> {
    (
        scenario_text(),
        0usize..5,
        any::<usize>(),
        any::<u8>(),
        hostile_f64(),
    )
        .prop_map(|(text, kind, pos, byte, v)| {
            let lines: Vec<&str> = text.lines().collect();
            let n = lines.len().max(1);
            match kind {
                0 => {
                    let mut b = text.into_bytes();
                    if !b.is_empty() {
                        let i = pos % b.len();
                        b[i] = byte;
                    }
                    String::from_utf8_lossy(&b).into_owned()
                }
                1 => lines
                    .iter()
                    .enumerate()
                    .filter(|(i, _)| *i != pos % n)
                    .map(|(_, l)| *l)
                    .collect::<Vec<_>>()
                    .join("\n"),
                2 => {
                    let mut l: Vec<&str> = lines.clone();
                    l.insert(pos % n, lines[pos % n]);
                    l.join("\n")
                }
                3 => lines
                    .iter()
                    .enumerate()
                    .map(|(i, l)| {
                        if i == pos % n {
                            l.replacen('_', "", 1)
                        } else {
                            l.to_string()
                        }
                    })
                    .collect::<Vec<_>>()
                    .join("\n"),
                _ => lines
                    .iter()
                    .enumerate()
                    .map(|(i, l)| match l.split_once('=') {
                        Some((k, _)) if i == pos % n => format!("{k}= {v:?}"),
                        _ => l.to_string(),
                    })
                    .collect::<Vec<_>>()
                    .join("\n"),
            }
        })
}
