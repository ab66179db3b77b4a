//! Issue #4: the FEM verification track, the rigid track, Figs 6–9 and the Section 6 summary.
use crate::common;
use common::rel;
use ndarray_linalg::Solve;
use railvib::coupled::{CoupledModel, TrackModel};
use railvib::paper::figures;
use railvib::paper::summary::{PaperResults, Verdict};
use railvib::study::Scenario;
use railvib::track::fem::FemTrack;
use railvib::track::{Track, TrackParams};
use railvib::vehicle::VehicleParams;
use railvib::{c64, Field};
use std::f64::consts::PI;

/// The FEM track converges to the infinite (symplectic) track as the margins grow. The largest
/// relative difference of the three σ is the reflection from the clamped ends, a deterministic
/// function of the margin: measured 2.3e-3 at 5 m, 2.8e-5 at 10 m and 8.6e-8 at the paper's 20 m
/// (the README's figures); asserted at twice those (rounding is 1e-13 of them). On a coarser
/// grid than the default (the same for both, so the grid cancels) to keep the test short.
#[test]
fn fem_converges_to_the_symplectic_track() {
    let case = Scenario::paper().with_grid_density(0.25);
    let railvib::paper::figures::Spectra { psds: _, sigmas: s } =
        figures::fig6_symplectic::<c64>(&case).unwrap();
    for (margin, claimed) in [(5.0, 2.3e-3), (10.0, 2.8e-5), (20.0, 8.6e-8)] {
        let railvib::paper::figures::Spectra { psds: _, sigmas: f } =
            figures::fig6_fem::<c64>(&case, margin).unwrap();
        let d = s
            .as_array()
            .iter()
            .zip(f.as_array())
            .map(|(a, b)| rel(*a, b))
            .fold(0.0, f64::max);
        assert!(
            d <= 2.0 * claimed && d >= 0.5 * claimed,
            "margin {margin} m: sigma differs by {d:e}, the README says {claimed:e}"
        );
    }
}

/// The banded solve against a dense LAPACK solve of the same finite track (short, so dense is
/// cheap): receptances to 1e-10 relative in c64.
#[test]
fn banded_equals_dense_on_a_short_track() {
    let tp = TrackParams {
        elements_per_span: 2,
        ..TrackParams::default()
    };
    let track = Track::<c64>::new(&tp).unwrap();
    let x = [0.3, 1.1, 2.0];
    let fem = FemTrack::new(&track, &x, 1.5).unwrap();
    let omega = 2.0 * PI * 57.0;
    let g = fem.receptance_matrix(omega).unwrap();
    // dense assembly of the same clamped chain
    let cell = track.cell();
    let nd = cell.dofs();
    let d = cell.dynamic_stiffness(omega);
    let (n, ni) = (cell.interface_dofs(), nd - 2 * cell.interface_dofs());
    let cells = fem.spans();
    let total = cells * (n + ni) + n;
    let glob = |c: usize, j: usize| -> usize {
        if j < n {
            c * (n + ni) + j
        } else if j < 2 * n {
            (c + 1) * (n + ni) + j - n
        } else {
            c * (n + ni) + n + j - 2 * n
        }
    };
    let mut a = ndarray::Array2::<c64>::zeros((total, total));
    for c in 0..cells {
        for r in 0..nd {
            for s in 0..nd {
                a[[glob(c, r), glob(c, s)]] += d[[r, s]];
            }
        }
    }
    // clamp: keep dofs n .. total - n
    let keep: Vec<usize> = (n..total - n).collect();
    let ak =
        ndarray::Array2::from_shape_fn((keep.len(), keep.len()), |(i, j)| a[[keep[i], keep[j]]]);
    let perm = cell.perm();
    for (j, &xj) in x.iter().enumerate() {
        let load = track.rail_point(xj);
        let (cj, _) = track.locate(xj);
        let cidx = (cj - fem.first_cell()) as usize;
        // the point's shape vector in original cell order, placed in the global vector
        let shape = shape_of(&track, xj);
        let mut b = ndarray::Array1::<c64>::zeros(keep.len());
        for (pos, &old) in perm.iter().enumerate() {
            let gi = glob(cidx, pos);
            if gi >= n && gi < total - n {
                b[gi - n] += c64::new(shape[old], 0.0);
            }
        }
        let u = ak.solve(&b).unwrap();
        for (i, &xi) in x.iter().enumerate() {
            let (ci, _) = track.locate(xi);
            let cidx = (ci - fem.first_cell()) as usize;
            let shape = shape_of(&track, xi);
            let mut v = c64::new(0.0, 0.0);
            for (pos, &old) in perm.iter().enumerate() {
                let gi = glob(cidx, pos);
                if gi >= n && gi < total - n {
                    v += u[gi - n] * shape[old];
                }
            }
            assert!(
                (v - g[[i, j]]).norm() < 1e-10 * g[[j, j]].norm(),
                "({i},{j}): {v} vs {}",
                g[[i, j]]
            );
        }
        let _ = load;
    }
}

/// The rail shape vector of the point at `x`, in the cell's original dof order.
fn shape_of(track: &Track<c64>, x: f64) -> Vec<f64> {
    track.rail_shape(track.locate(x).1).to_vec()
}

/// The rigid track: the wheel–rail force PSD peaks near √(k_h/M_w)/2π ≈ 201 Hz, the coupled one
/// near 80 Hz, and below 20 Hz the body σ of the two agree within a few per cent (160 km/h).
fn rigid_track<A: Field>() {
    let case = Scenario {
        speed: 160.0 / 3.6,
        ..Scenario::paper().with_grid_density(0.25)
    };
    let railvib::paper::figures::RigidComparison {
        coupled: c,
        rigid: r,
    } = figures::fig7_rigid::<A>(&case).unwrap();
    let pr = r[1].peak_hz(20.0, 1000.0).unwrap();
    let pc = c[1].peak_hz(20.0, 1000.0).unwrap();
    assert!((pr - 201.0).abs() < 5.0, "rigid peak {pr}");
    assert!((pc - 80.0).abs() < 10.0, "coupled peak {pc}");
    assert!(rel(c[0].std_band(0.5, 20.0), r[0].std_band(0.5, 20.0)) < 0.02);
    // over the whole band the rigid model overestimates the force grossly
    assert!(r[1].std() > 5.0 * c[1].std());
}
both!(rigid_track);

/// The rigid track against its closed form, written independently of the library: on a rigid
/// rail the wheelsets ride on the contact springs alone, so
/// `(K_v + iωC_v − ω²M_v + k_h E Eᵀ) u_v = k_h E r` and `f = k_h (r − u_w)`, with the vehicle
/// matrices of `common::independent`. The rail rows are zero. c64, a 10×10 solve on either side:
/// 1e-10 relative to each row's size.
#[test]
#[allow(clippy::needless_range_loop)]
fn rigid_track_matches_its_closed_form() {
    use common::independent::Veh;
    use ndarray::Array2;
    let v = VehicleParams {
        half_wheelbase: 1.35,
        primary_damping: 20e3,
        ..VehicleParams::default()
    };
    let tp = TrackParams::default();
    let m = CoupledModel::<c64>::new(&v, &tp, 0.1)
        .unwrap()
        .with_track_model(TrackModel::Rigid)
        .unwrap();
    let ind = Veh::from(&v);
    let (k, c, mm) = (
        ind.suspension(ind.kc, ind.kt),
        ind.suspension(ind.cc, ind.ct),
        ind.mass(),
    );
    let kh = ind.kh();
    for f in [0.7, 1.9, 12.0, 95.0, 201.0, 640.0] {
        let w = 2.0 * PI * f;
        let mut a = Array2::<c64>::zeros((10, 10));
        for i in 0..10 {
            for j in 0..10 {
                a[[i, j]] = c64::new(k[i][j], w * c[i][j]);
            }
            a[[i, i]] -= c64::new(w * w * mm[i], 0.0);
        }
        let mut rhs = Array2::<c64>::zeros((10, 4));
        for j in 0..4 {
            a[[6 + j, 6 + j]] += c64::new(kh, 0.0);
            rhs[[6 + j, j]] = c64::new(kh, 0.0);
        }
        let mut uv = Array2::<c64>::zeros((10, 4));
        for j in 0..4 {
            let col = a.solve(&rhs.column(j).to_owned()).unwrap();
            uv.column_mut(j).assign(&col);
        }
        let t = m.transfer(w).unwrap();
        for row in 0..18 {
            let expect: Vec<c64> = (0..4)
                .map(|j| match row {
                    0..=9 => uv[[row, j]],
                    10..=13 => {
                        let i = row - 10;
                        let r = if i == j { 1.0 } else { 0.0 };
                        (c64::new(r, 0.0) - uv[[6 + i, j]]) * kh
                    }
                    _ => c64::new(0.0, 0.0),
                })
                .collect();
            let scale = expect.iter().map(|z| z.norm()).fold(0.0, f64::max);
            for j in 0..4 {
                let d = (t.h[[row, j]] - expect[j]).norm();
                assert!(
                    d <= 1e-10 * scale,
                    "f = {f} Hz, row {row}, input {j}: {} vs {}",
                    t.h[[row, j]],
                    expect[j]
                );
            }
        }
    }
}

/// Every statement of the paper's Section 6 that `summary.md` lists agrees under its criterion,
/// and the paper's Fig. 9 words: A and B cross near 190 km/h, and the peaks are not monotone
/// with speed.
#[test]
fn section6_statements() {
    let r = PaperResults::compute::<c64>().unwrap();
    for s in r.statements() {
        assert_eq!(
            s.verdict,
            Verdict::Agrees,
            "{}: {} — got {} ({})",
            s.figure,
            s.paper,
            s.railvib,
            s.criterion
        );
    }
    // the paper: "of equal height at approximately V = 190 km/h" (the railvib value, 190.8 km/h,
    // is pinned in `regression.rs`)
    let v = r.equal_peak_speed().unwrap();
    assert!((v - 190.0).abs() < 5.0, "{v}");
    // not monotone with speed: body peak at 160 km/h below 120's, 250's far above both
    let dmax = |v: f64| {
        let c = r.fig9.iter().find(|c| c.value == v).unwrap();
        c.psds[0].values.iter().copied().fold(0.0, f64::max)
    };
    assert!(dmax(160.0) < dmax(120.0) && dmax(250.0) > dmax(120.0));
    // the sweep CSV: header and one row per speed
    let dir = std::env::temp_dir().join(format!("railvib-fig9-{}", std::process::id()));
    figures::write_fig9_sweep(&dir, &r.fig9).unwrap();
    let csv = std::fs::read_to_string(dir.join("fig9_sweep.csv")).unwrap();
    let mut lines = csv.lines();
    assert_eq!(
        lines.next().unwrap(),
        "speed_kmh,body_std_m_s2,bogie1_std_m_s2,wheel1_force_std_n,peak_a_hz,peak_b_hz"
    );
    assert_eq!(lines.count(), 18);
    std::fs::remove_dir_all(&dir).ok();
}
