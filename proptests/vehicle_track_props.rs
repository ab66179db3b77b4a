//! Random linear vehicles (the drawn vehicles of `vehicle_data_props`: 1–8 contacts on random
//! dofs at random distances) with their contacts at random positions on random tracks (±50 %
//! of Table 2, ν in [0, 0.5], 1–3 elements per span), on the symplectic track's general
//! `W`-point path: `G` is symmetric, PEM equals the direct double sum with the lagged input
//! matrix built here, and where `W = 4` the general path equals the two-dof kernel.

use crate::strategies::*;
use crate::vehicle_data_props::vehicle;
use ndarray::Array2;
use proptest::prelude::*;
use railvib::c64;
use railvib::coupled::{CoupledModel, SolverChoice, VehicleTrackModel};
use railvib::irregularity::{IrregularitySpectrum, PaperComposite};
use railvib::track::TrackParams;
use railvib::vehicle::VehicleParams;
use std::f64::consts::PI;

// Tolerances of this file, each with its reason.
/// Asymmetry of `G`, relative to its largest entry: every ordered pair is computed (loads to
/// the right through `T_a`, to the left through `T_b`), so the two halves agree to the
/// rounding of the chain's stiffnesses times the propagation (tests/vehicle_track.rs measures
/// 1.4e-14 on two layouts).
const SYMMETRY: f64 = 1e-10;
/// PEM against the direct sum, relative to `(Σ_j |H_rj|)² S̃`, after the phases' rounding
/// `4 ε max|ω t_j|` (as in pem_props).
const PEM_DIRECT: f64 = 1e-12;
/// The general path's `G` and coupled transfer against the two-dof kernel's (`W = 4`),
/// relative to the largest entry: two backward-stable algorithms for `G` on random tracks
/// (as `fast_props`' 1e-9 for the rows, measured 1.1e-10 there).
const W_PATH_KERNEL: f64 = 1e-9;

/// Distinct positions (m) from the pool: `x_j = 3 p_j`, refused when two are within 1 mm.
pub(crate) fn positions(pool: &[f64], w: usize) -> Option<Vec<f64>> {
    let x: Vec<f64> = pool[..w].iter().map(|p| 3.0 * p).collect();
    let mut s = x.clone();
    s.sort_by(f64::total_cmp);
    s.windows(2).all(|p| p[1] - p[0] > 1e-3).then_some(x)
}

fn asym(a: &Array2<c64>) -> f64 {
    let scale = a.iter().map(|z| z.norm()).fold(0.0, f64::max).max(1e-300);
    let mut w = 0.0f64;
    for i in 0..a.nrows() {
        for j in 0..i {
            w = w.max((a[[i, j]] - a[[j, i]]).norm());
        }
    }
    w / scale
}

pub(crate) fn track(p: TrackParams, ne: usize) -> TrackParams {
    TrackParams {
        elements_per_span: ne,
        ..p
    }
}

proptest! {
    #![proptest_config(ProptestConfig {
        cases: 48,
        rng_seed: proptest::test_runner::RngSeed::Fixed(0x28_5EC0),
        ..ProptestConfig::default()
    })]

    /// `G` is symmetric and PEM equals `Σ_j Σ_k H*_rj H_rk e^{iω(t_j − t_k)} S̃` for every
    /// output, force and rail row.
    #[test]
    fn general_path_symmetric_and_pem_equals_direct(
        d in vehicle(),
        p in track_params(),
        ne in 1usize..4,
        pool in prop::collection::vec(-1.0f64..1.0, 8),
        f in freq_hz(0.5, 2000.0),
        speed in 5.0f64..120.0,
    ) {
        let v = &d.vehicle;
        let x = positions(&pool, v.wheels());
        prop_assume!(x.is_some());
        let x = x.unwrap_or_default();
        let m = VehicleTrackModel::<c64>::symplectic(v, &track(p, ne), &x)
            .unwrap()
            .with_solver(SolverChoice::Lapack)
            .unwrap();
        let om = 2.0 * PI * f;
        let g = m.rail_receptance(om).unwrap();
        let e = asym(&g);
        prop_assert!(e <= SYMMETRY, "G asymmetric by {:e}", e);
        let spectrum = PaperComposite::new();
        let psd = m.psd(&spectrum, speed, &[f]).unwrap();
        let s = spectrum.temporal_psd(om, speed);
        let t: Vec<f64> = v.contacts().iter().map(|c| c.distance / speed).collect();
        let h = m.transfer(om).unwrap();
        let rows: Vec<Vec<c64>> = (0..h.outputs.nrows()).map(|i| h.outputs.row(i).to_vec())
            .chain((0..h.forces.nrows()).map(|i| h.forces.row(i).to_vec()))
            .chain((0..h.rail.nrows()).map(|i| h.rail.row(i).to_vec()))
            .collect();
        let phase = 4.0 * f64::EPSILON * om * t.iter().fold(0.0f64, |a, b| a.max(*b));
        for (r, hr) in rows.iter().enumerate() {
            let mut direct = c64::new(0.0, 0.0);
            for j in 0..t.len() {
                for l in 0..t.len() {
                    direct += hr[j].conj() * c64::from_polar(s, om * (t[j] - t[l])) * hr[l];
                }
            }
            let scale = hr.iter().map(|z| z.norm()).sum::<f64>().powi(2) * s;
            let e = (psd[r].values[0] - direct.re).abs() / scale.max(1e-300) - phase;
            prop_assert!(e < PEM_DIRECT, "row {}: {:e}", r, e);
        }
    }

    /// Where `W = 4` the general path equals the two-dof kernel: `G` at four random positions
    /// against `CoupledModel`'s (the kernel), and a drawn vehicle of four contacts coupled both
    /// ways.
    #[test]
    fn general_path_equals_the_kernel_for_four_contacts(
        d in vehicle(),
        p in track_params(),
        ne in 1usize..4,
        pool in prop::collection::vec(-1.0f64..1.0, 8),
        f in freq_hz(0.5, 2000.0),
    ) {
        let x = positions(&pool, 4);
        prop_assume!(x.is_some());
        let x = x.unwrap_or_default();
        let tp = track(p, ne);
        let om = 2.0 * PI * f;
        let x4 = [x[0], x[1], x[2], x[3]];
        let cm = CoupledModel::<c64>::with_wheel_positions(&VehicleParams::default(), &tp, x4).unwrap();
        prop_assume!(cm.plan().solver() == railvib::coupled::Solver::TwoDofKernel);
        let want = cm.rail_receptance(om).unwrap();
        let paper = railvib::vehicle::layouts::paper(&VehicleParams::default()).unwrap();
        let m = VehicleTrackModel::<c64>::symplectic(&paper, &tp, &x)
            .unwrap()
            .with_solver(SolverChoice::Lapack)
            .unwrap();
        let got = m.rail_receptance(om).unwrap();
        let scale = want.iter().map(|z| z.norm()).fold(0.0, f64::max);
        let e = (&got - &want).iter().map(|z| z.norm()).fold(0.0, f64::max) / scale;
        prop_assert!(e <= W_PATH_KERNEL, "G: {:e}", e);
        let v = &d.vehicle;
        if v.wheels() == 4 {
            let kernel = VehicleTrackModel::<c64>::symplectic(v, &tp, &x).unwrap();
            if kernel.plan().solver() == railvib::coupled::Solver::TwoDofKernel {
                let general = kernel.clone().with_solver(SolverChoice::Lapack).unwrap();
                let (a, b) = (kernel.transfer(om).unwrap(), general.transfer(om).unwrap());
                for (ma, mb) in [(&a.forces, &b.forces), (&a.rail, &b.rail), (&a.dofs, &b.dofs)] {
                    for r in 0..ma.nrows() {
                        let s = ma.row(r).iter().map(|z| z.norm()).fold(0.0, f64::max).max(1e-300);
                        let e = ma.row(r).iter().zip(mb.row(r)).map(|(p, q)| (p - q).norm()).fold(0.0, f64::max) / s;
                        prop_assert!(e <= W_PATH_KERNEL, "row {}: {:e}", r, e);
                    }
                }
            }
        }
    }
}
