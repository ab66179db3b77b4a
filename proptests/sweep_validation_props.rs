//! The fast validation of a sweep ([`Sweep::new`]) against the full one, case by case
//! ([`Sweep::validate_full`], the oracle): random sweeps of 2–4 axes over a few bases, values
//! drawn valid, at the edges of their ranges and beyond, and some invalid only together (an
//! offset beyond a shorter spacing, a lost-digit measure over a wider band, a budget that a
//! denser quadrature on a costlier model exceeds). The verdicts must be the same: both accept
//! the sweep, or both refuse it with the same error text (case, `--set` argument, key, value,
//! reason). A case the fast validation refused and the full one accepts fails a debug
//! assertion inside `Sweep::new` (the tests build with debug assertions).

use proptest::prelude::*;
use proptest::test_runner::RngSeed;
use railvib::study::{Scenario, Sweep};
use std::path::Path;

fn config(cases: u32) -> ProptestConfig {
    ProptestConfig {
        cases,
        rng_seed: RngSeed::Fixed(0x5EE9),
        ..ProptestConfig::default()
    }
}

/// The bases: the paper's case on a short band, a FEM track, a rigid track, a pattern of
/// spans, an undamped track with a wheel offset near the span's end.
const BASES: [&str; 5] = [
    "[analysis]\nf_max_hz = 50.0\n",
    "[analysis]\nmodel = \"fem\"\nfem_margin = 20.0\nf_max_hz = 100.0\n",
    "[analysis]\nmodel = \"rigid\"\nf_max_hz = 80.0\n",
    "[track.pattern]\nspans = 3\n[[track.pattern.sleepers]]\nspan = 2\nballast_stiffness = 4.8e6\n[analysis]\nf_max_hz = 60.0\n",
    "[track]\nloss_angle = 0.0\nfirst_wheel_offset = 0.5\n[analysis]\nf_max_hz = 40.0\n",
];

/// A key, values within its range, and values at the edges of the range or beyond it (some
/// valid only with the base's other values, some refused alone).
type KeyValues = (&'static str, &'static [f64], &'static [f64]);

const KEYS: [KeyValues; 16] = [
    (
        "excitation.speed_kmh",
        &[40.0, 80.0, 250.0],
        &[3600.0, 3601.0, 0.0, 0.5],
    ),
    (
        "excitation.speed_m_s",
        &[10.0, 30.0, 70.0],
        &[1000.0, 1000.5, -1.0],
    ),
    (
        "vehicle.primary_damping",
        &[0.0, 1.2e4, 5e4],
        &[1e6, 1e200, -1.0],
    ),
    (
        "vehicle.car_body_mass",
        &[3e4, 3.4e4, 5e4],
        &[1e-3, 1e9, 1e300],
    ),
    (
        "vehicle.half_wheelbase",
        &[1.0, 1.2, 1.5],
        &[8.9, 9.0, 1e-4],
    ),
    (
        "vehicle.wheelset_mass",
        &[1200.0, 1400.0, 2000.0],
        &[1e-2, 1e8],
    ),
    (
        "track.sleeper_spacing",
        &[0.5, 0.54, 0.6],
        &[0.3, 2.0, 1e-3],
    ),
    (
        "track.first_wheel_offset",
        &[0.1, 0.27, 0.4],
        &[0.0, 0.5, 0.55, 1.0, -0.1],
    ),
    ("track.loss_angle", &[0.1, 0.2, 0.3], &[0.0, 1.5, 1.6]),
    (
        "track.elements_per_span",
        &[1.0, 2.0, 4.0],
        &[16.0, 1.5, 0.0, 65.0],
    ),
    (
        "track.railpad_stiffness",
        &[1e8, 1.56e8, 3e8],
        &[1e3, 1e13, 1e200],
    ),
    (
        "analysis.f_min_hz",
        &[0.5, 1.0, 2.0],
        &[1e-6, 1e-7, 30.0, 200.0],
    ),
    (
        "analysis.f_max_hz",
        &[30.0, 50.0, 100.0],
        &[1000.0, 1e5, 2e5, 0.5],
    ),
    (
        "analysis.grid_density",
        &[0.2, 0.5, 1.0],
        &[0.01, 50.0, 100.0, 101.0],
    ),
    (
        "analysis.sigma_tolerance",
        &[1e-8, 1e-6, 1e-4],
        &[1e-10, 1e-2, 0.1],
    ),
    (
        "analysis.fem_margin",
        &[10.0, 20.0, 40.0],
        &[1e3, 1e4, 2e4, 0.0],
    ),
];

/// Keys refused for every case: not read by a sweep, taking no number, or no such key.
const REFUSED: [&str; 5] = [
    "analysis.points=100",
    "simulation.samples=2",
    "analysis.model=1",
    "track.pattern=1",
    "vehicle.wheel_count=4",
];

/// The values of one axis: 1–3, each within the range five times in six.
fn axis(k: usize) -> impl Strategy<Value = String> {
    let (key, within, edge) = KEYS[k];
    let value = prop_oneof![
        5 => proptest::sample::select(within),
        1 => proptest::sample::select(edge),
    ];
    proptest::collection::vec(value, 1..=3).prop_map(move |v| {
        let v: Vec<String> = v.iter().map(|x| format!("{x:e}")).collect();
        format!("{key}={}", v.join(","))
    })
}

/// `--set` arguments: 2–4 distinct keys in a drawn order, and one time in ten a key refused
/// for every case among them.
fn sets() -> impl Strategy<Value = Vec<String>> {
    (
        proptest::sample::subsequence((0..KEYS.len()).collect::<Vec<_>>(), 2..=4),
        proptest::option::weighted(0.1, proptest::sample::select(&REFUSED[..])),
    )
        .prop_flat_map(|(picked, refused)| {
            let axes: Vec<_> = picked.iter().map(|&k| axis(k)).collect();
            (axes, Just(refused))
        })
        .prop_map(|(mut sets, refused)| {
            sets.extend(refused.map(str::to_string));
            sets
        })
        .prop_shuffle()
}

fn verdict(r: railvib::Result<Sweep>) -> Result<usize, String> {
    r.map(|s| s.len()).map_err(|e| e.to_string())
}

proptest! {
    #![proptest_config(config(256))]

    /// The fast verdict is the full one: the same sweep, or the same error.
    #[test]
    fn fast_validation_gives_the_full_verdict(base in 0..BASES.len(), sets in sets()) {
        let base = Scenario::from_toml_str(BASES[base], "base.toml", Path::new(".")).unwrap();
        let fast = verdict(Sweep::new(&base, &sets));
        let full = verdict(Sweep::validate_full(&base, &sets));
        prop_assert_eq!(fast, full, "{:?}", sets);
    }
}
