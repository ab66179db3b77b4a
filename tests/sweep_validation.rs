//! A sweep is validated whole before any case is computed, fast (issue 27): every case of a
//! grid of 1e5 is checked, and the first refused is named — its index, its axis values, the
//! `--set` argument and key to blame — with the error the case itself gives. The verdicts of
//! the fast validation (`Sweep::new`) and of the full one (`Sweep::validate_full`, each case
//! built in full) are compared here on hand-picked sweeps whose cases are invalid only
//! together, and in `proptests/sweep_validation_props.rs` on random ones. (How fast is shown by
//! `benches/sweep_validation.rs`, not here.)

use railvib::study::sweep::MAX_CASES;
use railvib::study::{Scenario, Sweep};
use railvib::Error;
use std::path::Path;

fn parse(text: &str) -> Scenario {
    Scenario::from_toml_str(text, "base.toml", Path::new(".")).unwrap()
}

/// `KEY=v1,v2,…` of `values`, each written so that it reads back the same.
fn list(key: &str, values: &[f64]) -> String {
    let v: Vec<String> = values.iter().map(|x| format!("{x:?}")).collect();
    format!("{key}={}", v.join(","))
}

/// The full verdict and the fast one agree: the same sweep or the same error.
fn same_verdict(base: &Scenario, sets: &[String]) -> Result<usize, String> {
    let fast = Sweep::new(base, sets)
        .map(|s| s.len())
        .map_err(|e| e.to_string());
    let full = Sweep::validate_full(base, sets)
        .map(|s| s.len())
        .map_err(|e| e.to_string());
    assert_eq!(fast, full, "{sets:?}");
    fast
}

/// 1000 sleeper spacings (the last the shortest) by 100 wheel offsets (the last the largest):
/// only the last case puts the wheel beyond its span.
#[test]
fn the_last_of_1e5_cases_invalid_only_together_is_refused_by_name() {
    let base = parse("[analysis]\nf_max_hz = 50.0\n");
    let spacings: Vec<f64> = (0..999)
        .map(|i| 0.6 + i as f64 * 1e-4)
        .chain([0.5])
        .collect();
    let offsets: Vec<f64> = (1..100).map(|i| i as f64 * 5e-3).chain([0.55]).collect();
    let sets = vec![
        list("track.sleeper_spacing", &spacings),
        list("track.first_wheel_offset", &offsets),
    ];
    assert_eq!(spacings.len() * offsets.len(), MAX_CASES);
    let Err(Error::Scenario {
        file, key, reason, ..
    }) = Sweep::new(&base, &sets)
    else {
        panic!("the last case is not refused");
    };
    assert_eq!(file, format!("--set {}", sets[1]));
    assert_eq!(key, "track.first_wheel_offset");
    // the case's own error, after the case named
    let own = match base.with_all(&[
        ("track.sleeper_spacing", 0.5),
        ("track.first_wheel_offset", 0.55),
    ]) {
        Err(Error::Scenario { reason, .. }) => reason,
        other => panic!("{other:?}"),
    };
    assert_eq!(
        reason,
        format!("case 99999 (track.sleeper_spacing = 0.5, track.first_wheel_offset = 0.55): {own}")
    );
    assert!(
        own.starts_with("0.55 is not allowed: must be in [0, 0.5] m"),
        "{own}"
    );
    // without the last offset every case is valid
    let sets = vec![
        sets[0].clone(),
        list("track.first_wheel_offset", &offsets[..99]),
    ];
    assert_eq!(Sweep::new(&base, &sets).unwrap().len(), 99_000);
}

/// The lost-digit check (a primary damping of 1e200, on two bands); the budget, which only a
/// denser quadrature on a costlier model exceeds (64 times the density on 16 elements per
/// span); the vehicle's rule between two keys (`half_bogie_spacing > half_wheelbase`); the
/// band's two ends (`f_max_hz > f_min_hz`); the FEM track's margin with the density and the
/// speed.
#[test]
fn combinations_invalid_only_together_get_the_full_verdict() {
    let base = parse("[analysis]\nf_max_hz = 50.0\n");
    let s = |v: &[&str]| v.iter().map(|x| x.to_string()).collect::<Vec<_>>();
    // each verdict against the oracle, and the first case refused (none: accepted)
    let cases: Vec<(Vec<String>, Option<usize>)> = vec![
        (
            s(&[
                "vehicle.primary_damping=1.2e4,1e200",
                "analysis.f_max_hz=20,50",
            ]),
            Some(2),
        ),
        (
            s(&[
                "vehicle.half_wheelbase=1.2,9.5",
                "vehicle.half_bogie_spacing=9,10",
            ]),
            Some(2),
        ),
        (
            s(&["analysis.f_max_hz=100,50", "analysis.f_min_hz=0.5,60"]),
            Some(3),
        ),
        (
            s(&[
                "analysis.grid_density=0.5,100",
                "track.elements_per_span=1,16",
            ]),
            Some(3),
        ),
        (
            s(&["excitation.speed_kmh=60,120", "track.loss_angle=0.1,0.3"]),
            None,
        ),
    ];
    for (sets, refused) in cases {
        match (same_verdict(&base, &sets), refused) {
            (Ok(n), None) => assert_eq!(n, 4),
            (Err(e), Some(i)) => assert!(e.contains(&format!(": case {i} (")), "{e}"),
            (v, _) => panic!("{sets:?}: {v:?}"),
        }
    }
    let fem = parse("[analysis]\nmodel = \"fem\"\nf_max_hz = 100.0\n");
    for (sets, ok) in [
        (
            s(&[
                "analysis.fem_margin=20,2000",
                "analysis.grid_density=0.5,50",
            ]),
            false,
        ),
        (
            s(&["analysis.fem_margin=20,40", "excitation.speed_m_s=10,30"]),
            true,
        ),
    ] {
        assert_eq!(same_verdict(&fem, &sets).is_ok(), ok, "{sets:?}");
    }
}

/// Keys refused for every case keep their messages: one a sweep does not read, one that
/// takes no number, one given twice.
#[test]
fn keys_refused_for_every_case_are_refused_at_the_first() {
    let base = parse("[analysis]\nf_max_hz = 50.0\n");
    for (sets, key) in [
        (
            vec!["excitation.speed_kmh=60,80", "analysis.points=100"],
            "analysis.points",
        ),
        (
            vec!["excitation.speed_kmh=60,80", "analysis.model=1"],
            "analysis.model",
        ),
        (
            vec!["simulation.samples=2", "track.loss_angle=0.1"],
            "simulation.samples",
        ),
    ] {
        let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
        let e = same_verdict(&base, &sets).unwrap_err();
        assert!(e.contains(key) && e.contains("case 0 "), "{e}");
    }
}

/// The largest `x` in `(lo, hi)` found by bisection (in the logarithm, to a ratio of
/// 1 + 1e-9) at which `accepted` still holds, and the smallest found above it where it does
/// not; `accepted(lo)` must hold and `accepted(hi)` not.
fn edge(lo: f64, hi: f64, accepted: impl Fn(f64) -> bool) -> (f64, f64) {
    assert!(accepted(lo) && !accepted(hi), "no edge in ({lo}, {hi})");
    let (mut a, mut b) = (lo, hi);
    while b / a > 1.0 + 1e-9 {
        let m = (a * b).sqrt();
        if accepted(m) {
            a = m;
        } else {
            b = m;
        }
    }
    (a, b)
}

/// A FEM track of 100 m margins (about 0.75 ms a solve), so that a density of a few tenths
/// reaches the budget.
const COSTLY: &str = "[analysis]\nmodel = \"fem\"\nfem_margin = 100.0\nf_max_hz = 100.0\n";

/// Lightly damped vehicles (dampings a thousandth of Table 1's: every pole breaks the
/// panels) at the budget's limit: the density at which the first case stops fitting is found
/// by bisection, and a sweep of two car-body masses by densities half of it, at it and just
/// above it is validated both ways. Half the limit the bound that holds for any vehicle
/// decides; at it only the vehicle's own count does, which fits (the sweep of the two lower
/// densities is accepted); just above it the case is refused, and both name it.
#[test]
fn vehicles_at_the_budgets_limit_get_the_full_verdict() {
    let base = parse(COSTLY);
    let light = [
        ("vehicle.primary_damping", 12.0),
        ("vehicle.secondary_damping", 160.0),
        ("vehicle.car_body_mass", 3.4e4),
    ];
    let (lo, hi) = edge(0.01, 100.0, |d| {
        let mut e = light.to_vec();
        e.push(("analysis.grid_density", d));
        base.with_all(&e).is_ok()
    });
    let sets = |densities: &[f64]| {
        vec![
            list("vehicle.primary_damping", &[12.0]),
            list("vehicle.secondary_damping", &[160.0]),
            list("vehicle.car_body_mass", &[3.4e4, 3.5e4]),
            list("analysis.grid_density", densities),
        ]
    };
    let heavier = [("vehicle.car_body_mass", 3.5e4)];
    let heavier_fits = base
        .with_all(&[
            light[0],
            light[1],
            heavier[0],
            ("analysis.grid_density", lo),
        ])
        .is_ok();
    match same_verdict(&base, &sets(&[0.5 * lo, lo])) {
        Ok(n) => assert!(heavier_fits && n == 4),
        Err(e) => assert!(!heavier_fits && e.contains(": case 3 ("), "{e}"),
    }
    let e = same_verdict(&base, &sets(&[0.5 * lo, lo, hi])).unwrap_err();
    assert!(
        e.contains(": case 2 (") && e.contains("analysis.fem_margin"),
        "{e}"
    );
}

/// The cost per solve reads the vehicle's wheel distances: on a FEM track of 20 m margins a
/// half wheelbase of 8 m instead of 1.2 m is a track 13.6 m longer (22 % more elements, a
/// solve about 25 % dearer, more than the vehicle's pole breaks change the count of nodes),
/// so at the density where the Table 1 vehicle just fits, a sweep of the two half wheelbases
/// refuses the second, by its own cost per solve.
#[test]
fn the_cost_per_solve_is_the_wheelbases_own() {
    let base = parse("[analysis]\nmodel = \"fem\"\nfem_margin = 20.0\nf_max_hz = 100.0\n");
    let (lo, _) = edge(0.01, 100.0, |d| {
        base.with_all(&[("analysis.grid_density", d)]).is_ok()
    });
    let sets = vec![
        list("analysis.grid_density", &[lo]),
        list("vehicle.half_wheelbase", &[1.2, 8.0]),
    ];
    let e = same_verdict(&base, &sets).unwrap_err();
    assert!(
        e.contains(": case 1 (") && e.contains("analysis.fem_margin"),
        "{e}"
    );
}
