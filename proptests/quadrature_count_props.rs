//! The count of the σ quadrature's initial panels without building them
//! ([`PanelEdges::count`], what a sweep's fast validation uses for every case's budget) against
//! the panels themselves ([`panels`], the allocating path the quadrature runs on, the oracle):
//! drawn vehicles (their pole breaks), bands, speeds (the spectrum's jumps), densities, and
//! further breaks that fall on an edge, on each other, outside the span or are NaN. The counts
//! must be equal, exactly: the budget compares them with a limit.

use proptest::prelude::*;
use proptest::test_runner::RngSeed;
use railvib::coupled::filon::{initial_nodes, panels, pole_breaks_hz, PanelEdges};
use railvib::strategies::{spectrum, vehicle_params};
use railvib::vehicle::Vehicle;

fn config(cases: u32) -> ProptestConfig {
    ProptestConfig {
        cases,
        rng_seed: RngSeed::Fixed(0xC0_0E7),
        ..ProptestConfig::default()
    }
}

/// 1–4 bands `(lo, hi)`, Hz, log-uniform in 0.05–3000 Hz (overlapping, nested or apart).
fn bands() -> impl Strategy<Value = Vec<(f64, f64)>> {
    let band = (0.05f64.ln()..3000f64.ln(), 0.01f64..4.0)
        .prop_map(|(lo, width)| (lo.exp(), (lo + width).exp()));
    proptest::collection::vec(band, 1..=4)
}

/// A density factor: log-uniform over `[0.01, 20]`, or one of the ends of its range.
fn density() -> impl Strategy<Value = f64> {
    prop_oneof![
        4 => (0.01f64.ln()..20f64.ln()).prop_map(f64::exp),
        1 => proptest::sample::select(&[0.01, 0.5, 1.0, 100.0][..]),
    ]
}

/// Further breaks, Hz: drawn, and some placed on the bands' edges, on the fixed breaks or
/// on each other (each kind once in four), with NaN and ±∞ now and then; ascending (NaN kept
/// where it falls, as the count ignores it).
fn further(bands: &[(f64, f64)], fixed: &[f64]) -> impl Strategy<Value = Vec<f64>> {
    let mut special: Vec<f64> = bands.iter().flat_map(|&(lo, hi)| [lo, hi]).collect();
    special.extend_from_slice(fixed);
    special.extend([f64::NAN, f64::INFINITY, f64::NEG_INFINITY, 0.0]);
    let one = prop_oneof![
        3 => (0.01f64.ln()..5000f64.ln()).prop_map(f64::exp),
        1 => proptest::sample::select(special),
    ];
    proptest::collection::vec(one, 0..8).prop_map(|mut v| {
        v.sort_by(f64::total_cmp);
        // a repeated value now and then
        if let Some(&x) = v.first() {
            v.insert(0, x);
        }
        v
    })
}

/// `(bands, pole breaks, the spectrum's jumps at a speed (ascending), density)`, Hz.
type Case = (Vec<(f64, f64)>, Vec<f64>, Vec<f64>, f64);

/// A drawn vehicle's pole breaks, bands, the jumps of a drawn spectrum at a drawn speed and a
/// density.
fn case() -> impl Strategy<Value = Case> {
    (
        vehicle_params(),
        bands(),
        spectrum(),
        0.1f64..1000.0,
        density(),
    )
        .prop_map(|(vehicle, bands, spectrum, speed, density)| {
            let poles = pole_breaks_hz(&Vehicle::new(&vehicle).expect("a valid vehicle"))
                .expect("the eigenvalues of a valid vehicle");
            let mut jumps = railvib::stats::breakpoints_hz(spectrum.as_ref(), speed);
            jumps.sort_by(f64::total_cmp);
            (bands, poles, jumps, density)
        })
}

proptest! {
    #![proptest_config(config(256))]

    /// A vehicle's pole breaks fixed, the spectrum's jumps at the speed added: the count is
    /// the number of panels the quadrature builds, and so are the nodes.
    #[test]
    fn counted_panels_are_the_built_panels((bands, poles, jumps, density) in case()) {
        let mut breaks = jumps.clone();
        breaks.extend_from_slice(&poles);
        let built = panels(&bands, &breaks, density).unwrap().len();
        let counted = PanelEdges::new(&bands, &poles).unwrap().count(jumps, density).unwrap();
        prop_assert_eq!(counted, built);
        prop_assert_eq!(initial_nodes(counted), initial_nodes(built));
    }

    /// Further breaks on the edges, on each other, outside the span, NaN or infinite: each
    /// counted as `panels` takes it (once, inside the span only).
    #[test]
    fn counted_panels_take_further_breaks_as_the_built_ones(
        (bands, poles, extra, density) in case().prop_flat_map(|(bands, poles, _, density)| {
            let extra = further(&bands, &poles);
            (Just(bands), Just(poles), extra, Just(density))
        })
    ) {
        let mut breaks = poles.clone();
        breaks.extend_from_slice(&extra);
        let built = panels(&bands, &breaks, density).unwrap().len();
        let edges = PanelEdges::new(&bands, &poles).unwrap();
        prop_assert_eq!(edges.count(extra.iter().copied(), density).unwrap(), built);
        // and with every break fixed, none further
        let all = PanelEdges::new(&bands, &breaks).unwrap();
        prop_assert_eq!(all.count([], density).unwrap(), built);
        // the edges: ascending, distinct, from the lowest band edge to the highest
        let e = all.edges();
        prop_assert!(e.windows(2).all(|w| w[0] < w[1]), "{:?}", e);
        let lo = bands.iter().map(|b| b.0).fold(f64::INFINITY, f64::min);
        let hi = bands.iter().map(|b| b.1).fold(0.0, f64::max);
        prop_assert_eq!((e[0], e[e.len() - 1]), (lo, hi));
    }
}
