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

/// The largest `x` in `(lo, hi)` (found by bisection, to a ratio of 1 + 1e-9) at which
/// `accepted` still holds, with the smallest found above it where it does not: `accepted(lo)`
/// must hold and `accepted(hi)` not. On a logarithmic scale when `log` (for `lo > 0`).
fn edge(lo: f64, hi: f64, log: bool, accepted: impl Fn(f64) -> bool) -> (f64, f64) {
    let (mut a, mut b) = (lo, hi);
    while b / a > 1.0 + 1e-9 {
        let m = if log { (a * b).sqrt() } else { 0.5 * (a + b) };
        if accepted(m) {
            a = m;
        } else {
            b = m;
        }
    }
    (a, b)
}

/// A drawn vehicle: `(key, value)` edits of the car body's mass, the primary stiffness and,
/// when `light`, dampings a thousandth of Table 1's (so that every pole breaks the panels).
fn vehicle_edits(mass: f64, stiffness: f64, light: bool) -> Vec<(&'static str, f64)> {
    let mut e = vec![
        ("vehicle.car_body_mass", mass),
        ("vehicle.primary_stiffness", stiffness),
    ];
    if light {
        e.extend([
            ("vehicle.primary_damping", 12.0),
            ("vehicle.secondary_damping", 160.0),
        ]);
    }
    e
}

/// `--set` arguments of `edits`, one value each, and `key` with `values`.
fn edit_sets(edits: &[(&str, f64)], key: &str, values: &[f64]) -> Vec<String> {
    let mut sets: Vec<String> = edits.iter().map(|(k, v)| format!("{k}={v:?}")).collect();
    let v: Vec<String> = values.iter().map(|x| format!("{x:?}")).collect();
    sets.push(format!("{key}={}", v.join(",")));
    sets
}

proptest! {
    #![proptest_config(config(24))]

    /// Vehicles at the budget's limit: on a costly model (FEM, 100 m margins, about 0.75 ms a
    /// solve) the quadrature's density at which the drawn vehicle's case stops fitting the
    /// budget is found by bisection, and a sweep over that vehicle and a slightly heavier one
    /// by the densities on both sides of the limit and 20 % below it is validated both ways.
    /// Near the limit the bound that holds for any vehicle does not decide the budget, and
    /// the fast validation must count the vehicle's own nodes; 20 % below it the bound
    /// decides alone. The verdicts must be the same.
    #[test]
    fn vehicles_at_the_budgets_limit_get_the_full_verdict(
        mass in 2.5e4..4.5e4f64, stiffness in 0.6e6..1.6e6f64, light in proptest::bool::ANY,
    ) {
        let base = Scenario::from_toml_str(
            "[analysis]\nmodel = \"fem\"\nfem_margin = 100.0\nf_max_hz = 100.0\n",
            "base.toml",
            Path::new("."),
        )
        .unwrap();
        let vehicle = vehicle_edits(mass, stiffness, light);
        let at = |d: f64| {
            let mut e = vehicle.clone();
            e.push(("analysis.grid_density", d));
            base.with_all(&e).is_ok()
        };
        prop_assume!(at(0.01) && !at(100.0));
        let (lo, hi) = edge(0.01, 100.0, true, at);
        let mut sets = edit_sets(&vehicle, "analysis.grid_density", &[0.8 * lo, lo, hi]);
        sets[0] = format!("vehicle.car_body_mass={mass:?},{:?}", mass * 1.001);
        let fast = verdict(Sweep::new(&base, &sets));
        let full = verdict(Sweep::validate_full(&base, &sets));
        prop_assert_eq!(fast, full, "{:?}", sets);
    }

    /// Vehicles at the lost-digit limit: the primary damping at which the drawn vehicle's
    /// case starts to lose too many digits is found by bisection, and a sweep over the
    /// dampings on both sides of it by two car-body masses and two speeds is validated both
    /// ways. The verdicts must be the same.
    #[test]
    fn vehicles_at_the_lost_digit_limit_get_the_full_verdict(
        mass in 2.5e4..4.5e4f64, stiffness in 0.6e6..1.6e6f64,
    ) {
        let base = Scenario::from_toml_str(
            "[analysis]\nf_max_hz = 50.0\n",
            "base.toml",
            Path::new("."),
        )
        .unwrap();
        let vehicle = vehicle_edits(mass, stiffness, false);
        let at = |c: f64| {
            let mut e = vehicle.clone();
            e.push(("vehicle.primary_damping", c));
            base.with_all(&e).is_ok()
        };
        prop_assume!(at(1e4) && !at(1e30));
        let (lo, hi) = edge(1e4, 1e30, true, at);
        let mut sets = edit_sets(&vehicle, "vehicle.primary_damping", &[lo, hi]);
        sets[0] = format!("vehicle.car_body_mass={mass:?},{:?}", mass * 1.001);
        sets.push("excitation.speed_kmh=80,200".to_string());
        let fast = verdict(Sweep::new(&base, &sets));
        let full = verdict(Sweep::validate_full(&base, &sets));
        prop_assert_eq!(fast, full, "{:?}", sets);
    }
}
