//! Frequency grids and breakpoints (`stats`) against their definitions, by hand.
use railvib::irregularity::PaperComposite;
use railvib::stats::{breakpoints_hz, converged_grid, linear_grid, log_grid};

fn close(a: &[f64], b: &[f64]) -> bool {
    a.len() == b.len()
        && a.iter()
            .zip(b)
            .all(|(x, y)| (x - y).abs() <= 1e-12 * y.abs())
}

#[test]
fn linear_and_log_grids() {
    assert!(close(
        &linear_grid(2.0, 10.0, 5),
        &[2.0, 4.0, 6.0, 8.0, 10.0]
    ));
    assert!(close(&linear_grid(2.0, 10.0, 2), &[2.0, 10.0]));
    assert!(close(&linear_grid(2.0, 10.0, 1), &[2.0]));
    assert!(close(&log_grid(1.0, 100.0, 3), &[1.0, 10.0, 100.0]));
    assert!(close(&log_grid(1.0, 100.0, 2), &[1.0, 100.0]));
    assert!(close(&log_grid(1.0, 100.0, 1), &[1.0]));
    // a subnormal start (f1 / f0 overflows): still finite, strictly ascending, ends exact, and
    // geometric (each step the same ratio to 1e-12 in the logarithms)
    let g = log_grid(5.562684646268003e-309, 200.0, 10);
    assert_eq!((g[0], g[9]), (5.562684646268003e-309, 200.0));
    assert!(
        g.iter().all(|f| f.is_finite()) && g.windows(2).all(|w| w[1] > w[0]),
        "{g:?}"
    );
    let steps: Vec<f64> = g.windows(2).map(|w| w[1].ln() - w[0].ln()).collect();
    assert!(
        steps
            .iter()
            .all(|s| (s - steps[0]).abs() <= 1e-12 * steps[0]),
        "{steps:?}"
    );
}

/// Eq. 30 jumps at Ω = 2π rad/m, which a wheel at V m/s meets at f = Ω V / 2π = V Hz.
#[test]
fn breakpoints_of_eq30() {
    let v = 100.0 / 3.6;
    assert!(close(&breakpoints_hz(&PaperComposite::new(), v), &[v]));
}

/// The converged grid's spacing is min(ρ f, Δ) with ρ = 0.002 / density and
/// Δ = ripple / (40 density), and it straddles each breakpoint by 1e-9 relative.
#[test]
fn converged_grid_spacing() {
    let (ripple, density) = (1.36, 0.5);
    let g = converged_grid(0.5, 1000.0, ripple, &[27.0], density);
    let delta = ripple / (40.0 * density);
    let rho = 0.002 / density;
    let steps: Vec<(f64, f64)> = g.windows(2).map(|w| (w[0], w[1] - w[0])).collect();
    // high frequencies: the ripple limit; low: the relative limit
    let high = steps.iter().filter(|(f, _)| *f > 500.0).map(|s| s.1);
    assert!(high.clone().all(|d| d <= delta * (1.0 + 1e-9)));
    assert!(high.fold(0.0, f64::max) > 0.99 * delta);
    let low: Vec<f64> = steps
        .iter()
        .filter(|(f, _)| *f < 1.0)
        .map(|(f, d)| d / f)
        .collect();
    assert!(
        low.iter().all(|r| (r - rho).abs() < 1e-9),
        "{:?}",
        &low[..3]
    );
    assert!(g.contains(&(27.0 * (1.0 - 1e-9))) && g.contains(&(27.0 * (1.0 + 1e-9))));
    assert_eq!(g[0], 0.5);
    assert_eq!(*g.last().unwrap(), 1000.0);
}
