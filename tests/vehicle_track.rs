//! Vehicles as data on every track, with `W` contacts (issue 28, second stage):
//! [`VehicleTrackModel`] against oracles that share no code with it.
//!
//! - The paper's vehicle as data ([`layouts::paper`]) on the symplectic track, a pattern and
//!   the FEM track against [`CoupledModel`] (the fixed-size 10-dof coupling), every output row,
//!   and its PSDs at two speeds; the general `W`-point path against the two-dof kernel.
//! - The rigid track as the `G = 0` case of the coupling against
//!   [`LinearVehicle::rigid_track_transfer`] (which solves `K + iωC − ω²M + E K_h Eᵀ`, no
//!   `H_v`).
//! - A train of two paper vehicles whose neighbouring wheelsets are 4 m apart against ONE
//!   linear system assembled here: a long clamped Euler–Bernoulli track (its pads, sleepers,
//!   ballast, subgrade and hysteretic damping written out below) with both vehicles' 10-dof
//!   dynamic stiffnesses from `common::independent::Veh` (the paper's text), solved directly
//!   (the track by block tridiagonal elimination, the vehicles' dofs by their Schur complement,
//!   as in `oracle_whole_system`).
//! - A two-axle wagon and a vehicle on three-axle bogies: PEM against the direct
//!   `Σ_j Σ_k H*_rj H_rk e^{iω(t_j − t_k)} S̃`, the lagged input matrix built here;
//!   reciprocity of `G` and of the coupled receptance.
//! - Several contacts in one span: `G` against the finite clamped chain of `common::clamped`.
// index loops mirror the matrices' formulas
#![allow(clippy::needless_range_loop)]

use crate::common::clamped::{self, Span};
use crate::common::independent::{hermite, Veh};
use crate::common::{c64_of, Tol};
use crate::oracle_whole_system::{block_thomas, gauss, matmul, zeros, Mat};
use ndarray::Array2;
use num_complex::Complex64 as C;
use railvib::coupled::{CoupledModel, Response, SolverChoice, TrackModel, VehicleTrackModel};
use railvib::irregularity::{IrregularitySpectrum, PaperComposite};
use railvib::track::pattern::Pattern;
use railvib::track::TrackParams;
use railvib::vehicle::layouts::{self, TrainCar};
use railvib::vehicle::{
    Contact, LinearVehicle, Output, Quantity, Rail, StaticLoads, VehicleParams,
};
use railvib::{c64, Error, Field};
use std::f64::consts::PI;

// Tolerances of this file, each with its reason and the worst value measured.
/// The paper's vehicle as data against `CoupledModel`, relative to each output row's largest
/// entry: the same `G` (or the same chain, propagated by binary powers instead of one step at
/// a time) and two LU factorisations of the same vehicle (a 10×10 dense one against a 6×6
/// Schur complement). c64 measured 5e-15 (symplectic, pattern, FEM). c32: both models round
/// to single precision (6e-8) and the contact system amplifies it by its condition (≲ 30
/// here): measured 1.9e-6, asserted 2e-5 for other BLAS kernels.
const AS_DATA: Tol = Tol {
    c64: 1e-12,
    c32: 2e-5,
};
/// The general `W`-point path against the two-dof kernel (`W = 4`), relative to each row's
/// largest entry: two algorithms for `G` (eigenvectors by LAPACK against the kernel's
/// palindromic quadratic and subspace stiffnesses) agree to rounding times `G`'s condition.
/// c64 measured 7.5e-14. c32: the kernel works in f64 whatever the scalar, the general path
/// in f32 LAPACK: measured 1.5e-5, asserted 1e-4.
const W_PATH_KERNEL: Tol = Tol {
    c64: 1e-12,
    c32: 1e-4,
};
/// PSDs of the paper's vehicle as data against `CoupledModel::psd`, relative per frequency:
/// the transfer's [`AS_DATA`] squared into a PSD (twice the relative error, and the two
/// paths' phases rounded alike); measured 2.8e-14.
const PSD_AS_DATA: f64 = 3e-12;
/// The rigid track's coupling against `rigid_track_transfer`, relative to each row's largest
/// entry: Woodbury's identity evaluated two ways; the free vehicle's `K − ω²M` loses
/// `κ ≈ k_h / (ω² M_c)` digits at low frequency. Measured 7e-12 (0.5 Hz); asserted 1e-10.
const RIGID: f64 = 1e-10;
/// The train on the symplectic track against the finite clamped track, relative to each row's
/// largest entry, with [`TRAIN_MARGIN`] of track beyond the outer wheelsets: the ends'
/// reflections at that length are 4e-14 (`train_oracle_is_long_enough`); what is left is
/// the oracle's elimination (no pivoting across blocks) times the conditioning. Measured
/// 1.0e-12; asserted 1e-10.
const TRAIN: f64 = 1e-10;
/// Track beyond the outer wheelsets of the train's oracle, m.
const TRAIN_MARGIN: f64 = 80.0;
/// PEM against the direct double sum, relative to the direct PSD's `(Σ_j |H_rj|)² S̃`: the
/// phases' rounding `4 ε max|ω t_j|` (ω t up to 2e4 at 2 kHz and 10 m/s) and the sum.
/// Measured 3.3e-13; asserted 1e-11.
const PEM_DIRECT: f64 = 1e-11;
/// Reciprocity of `G` and of the coupled receptance, relative to the largest entry: LU
/// rounding times the condition of the symmetric matrices inverted. Measured 1.4e-14 (G) and
/// 7.2e-14 (coupled); asserted 1e-11.
const RECIPROCITY: f64 = 1e-11;
/// `G` between several contacts in one span against the finite chain, relative to the
/// largest entry: 241 spans (130 m each side) leave end reflections far below this (the
/// train's oracle: 4e-14 at 80 m); the rest is rounding of two eliminations. Measured 2.1e-12;
/// asserted 1e-10.
const ONE_SPAN: f64 = 1e-10;

fn omega(f: f64) -> f64 {
    2.0 * PI * f
}

/// Log-spaced frequencies (Hz) from `lo` to `hi`, `n` of them.
fn grid(lo: f64, hi: f64, n: usize) -> Vec<f64> {
    (0..n)
        .map(|k| lo * (hi / lo).powf(k as f64 / (n - 1) as f64))
        .collect()
}

/// `max_c |a[c] − b[c]| / max_c |b[c]|` of two rows.
fn row_err(a: &[c64], b: &[c64]) -> f64 {
    let scale = b.iter().map(|z| z.norm()).fold(0.0, f64::max).max(1e-300);
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).norm())
        .fold(0.0, f64::max)
        / scale
}

fn row<A: Field>(m: &Array2<A>, r: usize) -> Vec<c64> {
    m.row(r).iter().map(|&z| c64_of(z)).collect()
}

/// The rows a `CoupledModel` transfer gives for the paper's vehicle as data, in the order of
/// [`VehicleTrackModel::transfer`]: 10 dofs, the outputs of [`layouts::paper`] (car-body
/// bounce and pitch, bogie 1 and 2 bounce accelerations: `−ω²` times dofs 0, 1, 2, 4; per-wheel
/// forces: half the wheelset forces), 4 forces, 4 rail displacements.
fn coupled_rows<A: Field>(h: &Array2<A>, om: f64) -> Vec<Vec<c64>> {
    let r = |i: usize| row(h, i);
    let scale = |v: Vec<c64>, s: f64| v.into_iter().map(|z| z * s).collect::<Vec<_>>();
    let mut out: Vec<Vec<c64>> = (0..10).map(r).collect();
    for d in [0, 1, 2, 4] {
        out.push(scale(r(d), -om * om));
    }
    for j in 0..4 {
        out.push(scale(r(10 + j), 0.5));
    }
    out.extend((10..18).map(r));
    out
}

/// The same rows from a [`VehicleTrackModel`] transfer.
fn data_rows<A: Field>(t: &railvib::coupled::VehicleTrackTransfer<A>) -> Vec<Vec<c64>> {
    let mut out: Vec<Vec<c64>> = (0..t.dofs.nrows()).map(|i| row(&t.dofs, i)).collect();
    out.extend((0..t.outputs.nrows()).map(|i| row(&t.outputs, i)));
    out.extend((0..t.forces.nrows()).map(|i| row(&t.forces, i)));
    out.extend((0..t.rail.nrows()).map(|i| row(&t.rail, i)));
    out
}

fn worst_rows(a: &[Vec<c64>], b: &[Vec<c64>]) -> f64 {
    assert_eq!(a.len(), b.len());
    a.iter()
        .zip(b)
        .map(|(x, y)| row_err(x, y))
        .fold(0.0, f64::max)
}

fn paper() -> (VehicleParams, LinearVehicle) {
    let p = VehicleParams::default();
    (p, layouts::paper(&p).unwrap())
}

/// The paper's vehicle as data on the symplectic track equals `CoupledModel` (the kernel on
/// both), every output row, at 40 frequencies from 0.5 Hz to 2 kHz; so does the general path
/// against `CoupledModel`'s LAPACK path, and the general path against the kernel (`W = 4`).
fn paper_as_data_on_the_symplectic_track<A: Field>() {
    let (p, v) = paper();
    let t = TrackParams::default();
    let x0 = 0.27;
    let cm = CoupledModel::<A>::new(&p, &t, x0).unwrap();
    let x = v.contact_positions(x0);
    assert_eq!(x.as_slice(), cm.wheel_positions().as_slice());
    let vt = VehicleTrackModel::<A>::symplectic(&v, &t, &x).unwrap();
    let general = vt.clone().with_solver(SolverChoice::Lapack).unwrap();
    let cm_lapack = cm.clone().with_solver(SolverChoice::Lapack).unwrap();
    assert_eq!(vt.plan().solver(), cm.plan().solver());
    let (mut kernel, mut lapack, mut cross) = (0.0f64, 0.0f64, 0.0f64);
    for f in grid(0.5, 2000.0, 40) {
        let om = omega(f);
        let want = coupled_rows(&cm.transfer(om).unwrap().h, om);
        let got = data_rows(&vt.transfer(om).unwrap());
        kernel = kernel.max(worst_rows(&got, &want));
        let want_l = coupled_rows(&cm_lapack.transfer(om).unwrap().h, om);
        let got_l = data_rows(&general.transfer(om).unwrap());
        lapack = lapack.max(worst_rows(&got_l, &want_l));
        cross = cross.max(worst_rows(&got_l, &want));
    }
    eprintln!(
        "as data: kernel {kernel:.2e}, general path {lapack:.2e}, general vs kernel {cross:.2e}"
    );
    assert!(kernel <= AS_DATA.of::<A>(), "kernel: {kernel:.2e}");
    assert!(lapack <= AS_DATA.of::<A>(), "general path: {lapack:.2e}");
    assert!(
        cross <= W_PATH_KERNEL.of::<A>(),
        "general vs kernel: {cross:.2e}"
    );
}
both!(paper_as_data_on_the_symplectic_track);

/// On a pattern of three spans (a soft second sleeper) and on the FEM track (20 m margins) the
/// paper's vehicle as data equals `CoupledModel` on the same track, every row.
fn paper_as_data_on_a_pattern_and_the_fem_track<A: Field>() {
    let (p, v) = paper();
    let t = TrackParams::default();
    let mut soft = t;
    soft.ballast_stiffness *= 0.1;
    let pattern = Pattern::new(vec![t, soft, t]).unwrap();
    let x0 = 0.4;
    let x = v.contact_positions(x0);
    let cm_p = CoupledModel::<A>::on_pattern(&p, &pattern, x0).unwrap();
    let vt_p = VehicleTrackModel::<A>::on_pattern(&v, &pattern, &x).unwrap();
    let cm_f = CoupledModel::<A>::new(&p, &t, x0)
        .unwrap()
        .with_track_model(TrackModel::Fem { margin: 20.0 })
        .unwrap();
    let vt_f = VehicleTrackModel::<A>::fem(&v, &t, &x, 20.0).unwrap();
    let (mut wp, mut wf) = (0.0f64, 0.0f64);
    for f in grid(0.5, 2000.0, 25) {
        let om = omega(f);
        let want = coupled_rows(&cm_p.transfer(om).unwrap().h, om);
        wp = wp.max(worst_rows(&data_rows(&vt_p.transfer(om).unwrap()), &want));
        let want = coupled_rows(&cm_f.transfer(om).unwrap().h, om);
        wf = wf.max(worst_rows(&data_rows(&vt_f.transfer(om).unwrap()), &want));
    }
    eprintln!("as data: pattern {wp:.2e}, FEM {wf:.2e}");
    assert!(wp <= AS_DATA.of::<A>(), "pattern: {wp:.2e}");
    assert!(wf <= AS_DATA.of::<A>(), "FEM: {wf:.2e}");
}
both!(paper_as_data_on_a_pattern_and_the_fem_track);

/// The PSDs of the paper's vehicle as data (car-body, bogie accelerations, per-wheel forces)
/// equal `CoupledModel::psd` at 20 and 80 m/s, per frequency.
#[test]
fn paper_as_data_psds_at_two_speeds() {
    let (p, v) = paper();
    let t = TrackParams::default();
    let cm = CoupledModel::<c64>::new(&p, &t, 0.27).unwrap();
    let vt = VehicleTrackModel::<c64>::symplectic(&v, &t, &v.contact_positions(0.27)).unwrap();
    let responses = [
        Response::Acceleration(0),
        Response::Acceleration(1),
        Response::Acceleration(2),
        Response::Acceleration(4),
        Response::WheelForce(0),
        Response::WheelForce(1),
        Response::WheelForce(2),
        Response::WheelForce(3),
    ];
    let f = grid(0.5, 1000.0, 30);
    let mut worst = 0.0f64;
    for speed in [20.0, 80.0] {
        let want = cm
            .psd(&PaperComposite::new(), speed, &f, &responses)
            .unwrap();
        let got = vt.psd(&PaperComposite::new(), speed, &f).unwrap();
        assert_eq!(got.len(), 8 + 4 + 4);
        for (g, w) in got.iter().zip(&want.psds) {
            assert_eq!(g.omega, w.omega);
            for (a, b) in g.values.iter().zip(&w.values) {
                worst = worst.max((a - b).abs() / b.abs().max(1e-300));
            }
        }
    }
    eprintln!("PSDs as data: {worst:.2e}");
    assert!(worst <= PSD_AS_DATA, "{worst:.2e}");
}

/// The rigid track is the `G = 0` case of the coupling: its transfer equals
/// `rigid_track_transfer` (dofs and outputs) for the paper's vehicle, the two-axle wagon and
/// two paper cars joined by a coupler (one block of 20 dofs, eliminated with pivoting); the
/// rail does not move and `G` is zero.
#[test]
fn rigid_track_is_the_zero_receptance_case() {
    let wagon = layouts::two_axle_wagon(&Default::default()).unwrap();
    let car = paper()
        .1
        .with_body_ends(layouts::body_ends(0, 12.2))
        .unwrap();
    let cars = [0.0, 24.4].map(|offset| TrainCar {
        vehicle: car.clone(),
        offset,
    });
    let coupler = layouts::Coupler {
        stiffness: 5e6,
        damping: 5e4,
    };
    let coupled = layouts::train(&cars, Some(coupler)).unwrap();
    assert_eq!(
        VehicleTrackModel::<c64>::rigid(&coupled).uncoupled_blocks(),
        1
    );
    let mut worst = 0.0f64;
    for v in [paper().1, wagon, coupled] {
        let m = VehicleTrackModel::<c64>::rigid(&v);
        for f in grid(0.5, 2000.0, 30) {
            let om = omega(f);
            let got = m.transfer(om).unwrap();
            let want = v.rigid_track_transfer::<c64>(om).unwrap();
            for r in 0..v.dofs() {
                worst = worst.max(row_err(&row(&got.dofs, r), &row(&want.dofs, r)));
            }
            for r in 0..v.outputs().len() {
                worst = worst.max(row_err(&row(&got.outputs, r), &row(&want.outputs, r)));
            }
            assert!(got.rail.iter().all(|z| *z == c64::new(0.0, 0.0)));
            assert!(m
                .rail_receptance(om)
                .unwrap()
                .iter()
                .all(|z| z.norm() == 0.0));
        }
    }
    eprintln!("rigid: {worst:.2e}");
    assert!(worst <= RIGID, "{worst:.2e}");
}

// ---------------------------------------------------------------------------------------------
// The train against one linear system.
// ---------------------------------------------------------------------------------------------

/// Paper vehicles on a finite clamped track, one Euler–Bernoulli element per span, sleepers at
/// x = k l; track dofs node by node (w, θ, u_sleeper, u_ballast) of every inner node.
struct Train {
    veh: Veh,
    cars: usize,
    tp: TrackParams,
    spans: usize,
    /// element (from the first) and offset of each contact; contact j is on car j / 4,
    /// wheelset j % 4
    contact: Vec<(usize, f64)>,
}

impl Train {
    fn new(p: &VehicleParams, tp: &TrackParams, x: &[f64], margin: f64) -> Self {
        let l = tp.sleeper_spacing;
        let lo = x.iter().copied().fold(f64::INFINITY, f64::min) - margin;
        let hi = x.iter().copied().fold(f64::NEG_INFINITY, f64::max) + margin;
        let first = (lo / l).floor() as i64;
        let last = (hi / l).ceil() as i64;
        let contact = x
            .iter()
            .map(|&xi| {
                let e = (xi / l).floor() as i64;
                ((e - first) as usize, xi - e as f64 * l)
            })
            .collect();
        Train {
            veh: Veh::from(p),
            cars: x.len() / 4,
            tp: *tp,
            spans: (last - first) as usize,
            contact,
        }
    }

    fn rail_dof(&self, k: usize, d: usize) -> Option<usize> {
        (k != 0 && k != self.spans).then(|| 4 * (k - 1) + d)
    }

    /// Rows: 10 dofs per car, the W forces, the W rail displacements; one column per input.
    fn solve(&self, omega: f64) -> Vec<Vec<C>> {
        let p = &self.tp;
        let l = p.sleeper_spacing;
        let (ei, mr) = (p.rail_bending_stiffness, p.rail_mass_per_length);
        let w2 = omega * omega;
        let e = C::from_polar(1.0, p.loss_angle);
        let kh = self.veh.kh();
        let inner = self.spans - 1;
        let nt = 4 * inner;
        let w = self.contact.len();
        let nv = 10 * self.cars;
        let z = C::new(0.0, 0.0);
        let mut diag = vec![[[z; 4]; 4]; inner];
        let mut upper = vec![[[z; 4]; 4]; inner.saturating_sub(1)];
        let mut add = |g1: usize, g2: usize, v: C| {
            let (n1, d1, n2, d2) = (g1 / 4, g1 % 4, g2 / 4, g2 % 4);
            if n1 == n2 {
                diag[n1][d1][d2] += v;
            } else if n2 == n1 + 1 {
                upper[n1][d1][d2] += v;
            }
        };
        let (a, b, c, d) = (
            12.0 * ei / l.powi(3),
            6.0 * ei / l.powi(2),
            4.0 * ei / l,
            2.0 * ei / l,
        );
        let ke = [[a, b, -a, b], [b, c, -b, d], [-a, -b, a, -b], [b, d, -b, c]];
        let f = mr * l / 420.0;
        let me = [
            [156.0, 22.0 * l, 54.0, -13.0 * l],
            [22.0 * l, 4.0 * l * l, 13.0 * l, -3.0 * l * l],
            [54.0, 13.0 * l, 156.0, -22.0 * l],
            [-13.0 * l, -3.0 * l * l, -22.0 * l, 4.0 * l * l],
        ];
        for el in 0..self.spans {
            let dofs = [
                self.rail_dof(el, 0),
                self.rail_dof(el, 1),
                self.rail_dof(el + 1, 0),
                self.rail_dof(el + 1, 1),
            ];
            for r in 0..4 {
                for s in 0..4 {
                    if let (Some(g1), Some(g2)) = (dofs[r], dofs[s]) {
                        add(g1, g2, e * ke[r][s] - w2 * f * me[r][s]);
                    }
                }
            }
        }
        let shapes: Vec<[(Option<usize>, f64); 4]> = self
            .contact
            .iter()
            .map(|&(el, xi)| {
                let n = hermite(xi, l);
                [
                    (self.rail_dof(el, 0), n[0]),
                    (self.rail_dof(el, 1), n[1]),
                    (self.rail_dof(el + 1, 0), n[2]),
                    (self.rail_dof(el + 1, 1), n[3]),
                ]
            })
            .collect();
        for sh in &shapes {
            for &(g1, n1) in sh {
                for &(g2, n2) in sh {
                    if let (Some(g1), Some(g2)) = (g1, g2) {
                        add(g1, g2, C::new(kh * n1 * n2, 0.0));
                    }
                }
            }
        }
        // supports: pad (rail w – sleeper), ballast (sleeper – ballast mass), subgrade
        let (kp, kb, kf) = (
            p.railpad_stiffness,
            p.ballast_stiffness,
            p.subgrade_stiffness,
        );
        for node in diag.iter_mut() {
            node[0][0] += e * kp;
            node[0][2] -= e * kp;
            node[2][0] -= e * kp;
            node[2][2] += e * (kp + kb) - w2 * p.sleeper_mass;
            node[2][3] -= e * kb;
            node[3][2] -= e * kb;
            node[3][3] += e * (kb + kf) - w2 * p.ballast_mass;
        }
        // the track rows' couplings to the wheelsets (−k_h N) and the irregularity loads
        // (−N k_h r_j)
        let wheel = |j: usize| 10 * (j / 4) + 6 + j % 4;
        let mut rhs = zeros(nt, nv + w);
        for (j, sh) in shapes.iter().enumerate() {
            for &(g, n) in sh {
                if let Some(g) = g {
                    rhs[g][wheel(j)] += C::new(-kh * n, 0.0);
                    rhs[g][nv + j] += C::new(-kh * n, 0.0);
                }
            }
        }
        let x = block_thomas(&diag, &upper, &rhs);
        // the vehicles' dynamic stiffness with their contact springs, block by block
        let kv = self.veh.suspension(self.veh.kc, self.veh.kt);
        let cv = self.veh.suspension(self.veh.cc, self.veh.ct);
        let mv = self.veh.mass();
        let mut sv = zeros(nv, nv);
        for car in 0..self.cars {
            let o = 10 * car;
            for r in 0..10 {
                for s in 0..10 {
                    sv[o + r][o + s] = C::new(kv[r][s], omega * cv[r][s]);
                }
                sv[o + r][o + r] -= C::new(w2 * mv[r], 0.0);
            }
        }
        let mut bv = zeros(nv, w);
        for j in 0..w {
            sv[wheel(j)][wheel(j)] += C::new(kh, 0.0);
            bv[wheel(j)][j] = C::new(kh, 0.0);
        }
        for r in 0..nv {
            for g in 0..nt {
                let brg = rhs[g][r];
                if brg.norm() == 0.0 {
                    continue;
                }
                for s in 0..nv {
                    sv[r][s] -= brg * x[g][s];
                }
                for j in 0..w {
                    bv[r][j] -= brg * x[g][nv + j];
                }
            }
        }
        let uv = gauss(sv, bv);
        let xb: Mat = (0..nt).map(|g| x[g][..nv].to_vec()).collect();
        let xbu = matmul(&xb, &uv);
        let mut h = zeros(nv + 2 * w, w);
        for j in 0..w {
            for r in 0..nv {
                h[r][j] = uv[r][j];
            }
            for (i, sh) in shapes.iter().enumerate() {
                let mut ut = z;
                for &(g, n) in sh {
                    if let Some(g) = g {
                        ut += (x[g][nv + j] - xbu[g][j]) * n;
                    }
                }
                let r = if i == j { 1.0 } else { 0.0 };
                h[nv + i][j] = (ut + r - uv[wheel(i)][j]) * kh;
                h[nv + w + i][j] = ut;
            }
        }
        h
    }
}

/// Two paper vehicles, the second 24.4 m behind the first: its leading wheelset 4 m behind
/// the first's trailing one.
fn two_car_train() -> (VehicleParams, LinearVehicle, LinearVehicle) {
    let (p, v) = paper();
    let offset = 2.0 * (p.half_bogie_spacing + p.half_wheelbase) + 4.0;
    let cars = [
        TrainCar {
            vehicle: v.clone(),
            offset: 0.0,
        },
        TrainCar {
            vehicle: v.clone(),
            offset,
        },
    ];
    (p, v, layouts::train(&cars, None).unwrap())
}

/// The rows of a transfer without the outputs: dofs, forces, rail (the oracle's order).
fn physical_rows(t: &railvib::coupled::VehicleTrackTransfer<c64>) -> Vec<Vec<c64>> {
    let mut out: Vec<Vec<c64>> = (0..t.dofs.nrows()).map(|i| row(&t.dofs, i)).collect();
    out.extend((0..t.forces.nrows()).map(|i| row(&t.forces, i)));
    out.extend((0..t.rail.nrows()).map(|i| row(&t.rail, i)));
    out
}

/// The train of two paper vehicles on the symplectic track equals the finite clamped track
/// with both vehicles solved as one system (every row: 20 dofs, 8 forces, 8 rail
/// displacements), at 14 frequencies from 1 Hz to 1.5 kHz; and the vehicles interact through
/// the rail: car 2's leading wheelset feels car 1's trailing input, and car 1's own
/// receptances differ from those of car 1 alone.
#[test]
fn two_car_train_against_one_linear_system() {
    let (p, v, train) = two_car_train();
    let t = TrackParams::default();
    let x = train.contact_positions(0.27);
    let vt = VehicleTrackModel::<c64>::symplectic(&train, &t, &x).unwrap();
    assert_eq!(vt.plan().solver(), railvib::coupled::Solver::Lapack);
    assert_eq!(vt.uncoupled_blocks(), 2);
    let alone = VehicleTrackModel::<c64>::symplectic(&v, &t, &x[..4]).unwrap();
    let oracle = Train::new(&p, &t, &x, TRAIN_MARGIN);
    let (mut worst, mut cross, mut own) = (0.0f64, 0.0f64, 0.0f64);
    for f in grid(1.0, 1500.0, 14) {
        let om = omega(f);
        let got = vt.transfer(om).unwrap();
        let want = oracle.solve(om);
        worst = worst.max(worst_rows(&physical_rows(&got), &want));
        // car 2's leading wheelset (contact 5) under car 1's trailing input (contact 4)
        cross = cross.max(got.forces[[4, 3]].norm() / got.forces[[3, 3]].norm());
        let a = alone.transfer(om).unwrap();
        own = own.max((got.forces[[3, 3]] - a.forces[[3, 3]]).norm() / a.forces[[3, 3]].norm());
    }
    eprintln!(
        "train: {worst:.2e} against the oracle; cross force {cross:.2e}; own change {own:.2e}"
    );
    assert!(worst <= TRAIN, "{worst:.2e}");
    // measured 0.27 and 0.12 at their largest: far above any rounding
    assert!(cross > 1e-2, "the cars do not interact: {cross:.2e}");
    assert!(own > 1e-3, "car 1 does not feel car 2: {own:.2e}");
}

/// Two paper vehicles 2 km apart on the symplectic track are each alone: the train's transfer
/// (20 dofs, 8 forces, 8 rail displacements from the 8 inputs) against car 1 alone at its
/// contacts and car 2 alone at its own, block by block, and the blocks between the cars zero,
/// at 12 frequencies from 0.5 Hz to 2 kHz. The rail's waves decay over 2 km far below
/// rounding (80 m already leave the train's oracle below its 1e-9 tolerance), so what is left
/// is the rounding of the 8-contact solve: measured 2.6e-14, asserted 1e-12 of each row's
/// largest entry. At 4 m apart (`two_car_train_against_one_linear_system`) the blocks between
/// the cars reach 0.27.
#[test]
fn two_cars_2_km_apart_are_each_alone() {
    let (p, v) = paper();
    let offset = 2.0 * (p.half_bogie_spacing + p.half_wheelbase) + 2000.0;
    let cars = [
        TrainCar {
            vehicle: v.clone(),
            offset: 0.0,
        },
        TrainCar {
            vehicle: v.clone(),
            offset,
        },
    ];
    let train = layouts::train(&cars, None).unwrap();
    let t = TrackParams::default();
    let x = train.contact_positions(0.27);
    let vt = VehicleTrackModel::<c64>::symplectic(&train, &t, &x).unwrap();
    let alone = [
        VehicleTrackModel::<c64>::symplectic(&v, &t, &x[..4]).unwrap(),
        VehicleTrackModel::<c64>::symplectic(&v, &t, &x[4..]).unwrap(),
    ];
    let n = v.dofs();
    let mut worst = 0.0f64;
    for f in grid(0.5, 2000.0, 12) {
        let om = omega(f);
        let got = vt.transfer(om).unwrap();
        let one = [
            alone[0].transfer(om).unwrap(),
            alone[1].transfer(om).unwrap(),
        ];
        // (train matrix, car's matrix, rows per car) for dofs, forces and rail displacements
        #[allow(clippy::type_complexity)]
        let blocks: [(&Array2<c64>, [&Array2<c64>; 2], usize); 3] = [
            (&got.dofs, [&one[0].dofs, &one[1].dofs], n),
            (&got.forces, [&one[0].forces, &one[1].forces], 4),
            (&got.rail, [&one[0].rail, &one[1].rail], 4),
        ];
        for (m, cars, rows) in blocks {
            for car in 0..2 {
                for r in 0..rows {
                    let big = (0..4).map(|j| cars[car][[r, j]].norm()).fold(0.0, f64::max);
                    for j in 0..8 {
                        let want = if j / 4 == car {
                            cars[car][[r, j % 4]]
                        } else {
                            c64::new(0.0, 0.0)
                        };
                        let e = (m[[car * rows + r, j]] - want).norm() / big;
                        worst = worst.max(e);
                    }
                }
            }
        }
    }
    eprintln!("two cars 2 km apart against each alone: {worst:.2e}");
    assert!(worst <= 1e-12, "{worst:.2e}");
}

/// The train's oracle is long enough: its responses with 80 m and 120 m of track beyond the
/// outer wheelsets agree far below [`TRAIN`] at 600 Hz, where rail waves decay slowest, and
/// 40 m against 120 m shows the reflections that a short track keeps.
#[test]
fn train_oracle_is_long_enough() {
    let (p, _, train) = two_car_train();
    let t = TrackParams::default();
    let x = train.contact_positions(0.27);
    let om = omega(600.0);
    let long = Train::new(&p, &t, &x, 120.0).solve(om);
    let diff = |margin: f64| {
        let h = Train::new(&p, &t, &x, margin).solve(om);
        worst_rows(&h, &long)
    };
    let (d40, d80) = (diff(40.0), diff(TRAIN_MARGIN));
    eprintln!("oracle length: 40 m {d40:.2e}, 80 m {d80:.2e} against 120 m");
    assert!(d80 <= 0.1 * TRAIN, "{d80:.2e}");
    assert!(d40 > d80, "{d40:.2e} vs {d80:.2e}");
}

// ---------------------------------------------------------------------------------------------
// Other layouts: PEM against the direct sum, reciprocity.
// ---------------------------------------------------------------------------------------------

/// PEM against `Σ_j Σ_k H*_rj H_rk e^{iω(t_j − t_k)} S̃` on the symplectic track for the
/// two-axle wagon and the vehicle on three-axle bogies (every output, force and rail row), at
/// two speeds; `G` is symmetric; the coupled receptance in physical dofs is symmetric.
#[test]
fn other_layouts_pem_and_reciprocity() {
    let wagon = layouts::two_axle_wagon(&Default::default()).unwrap();
    let loco = layouts::three_axle_bogies(&Default::default()).unwrap();
    let t = TrackParams::default();
    let spectrum = PaperComposite::new();
    let (mut pem, mut recip_g, mut recip_c) = (0.0f64, 0.0f64, 0.0f64);
    for v in [wagon, loco] {
        let m = VehicleTrackModel::<c64>::symplectic(&v, &t, &v.contact_positions(0.1)).unwrap();
        let f = grid(0.5, 2000.0, 12);
        for speed in [10.0, 60.0] {
            let psd = m.psd(&spectrum, speed, &f).unwrap();
            let lags: Vec<f64> = v.contacts().iter().map(|c| c.distance / speed).collect();
            for (k, &fk) in f.iter().enumerate() {
                let om = omega(fk);
                let s = spectrum.temporal_psd(om, speed);
                let h = m.transfer(om).unwrap();
                let rows: Vec<Vec<c64>> = (0..h.outputs.nrows())
                    .map(|i| row(&h.outputs, i))
                    .chain((0..h.forces.nrows()).map(|i| row(&h.forces, i)))
                    .chain((0..h.rail.nrows()).map(|i| row(&h.rail, i)))
                    .collect();
                for (r, hr) in rows.iter().enumerate() {
                    let mut direct = C::new(0.0, 0.0);
                    for j in 0..hr.len() {
                        for l in 0..hr.len() {
                            let ph = C::from_polar(1.0, om * (lags[j] - lags[l]));
                            direct += hr[j].conj() * hr[l] * ph * s;
                        }
                    }
                    let scale = hr.iter().map(|z| z.norm()).sum::<f64>().powi(2) * s;
                    pem = pem.max((psd[r].values[k] - direct.re).abs() / scale.max(1e-300));
                }
            }
        }
        for fk in grid(0.5, 2000.0, 12) {
            let om = omega(fk);
            let g = m.rail_receptance(om).unwrap();
            recip_g = recip_g.max(asym(&g));
            recip_c = recip_c.max(asym(&m.physical_receptance(om).unwrap()));
        }
    }
    eprintln!(
        "PEM {pem:.2e}; asymmetry of G {recip_g:.2e}, of the coupled receptance {recip_c:.2e}"
    );
    assert!(pem <= PEM_DIRECT, "{pem:.2e}");
    assert!(recip_g <= RECIPROCITY, "{recip_g:.2e}");
    assert!(recip_c <= RECIPROCITY, "{recip_c:.2e}");
}

/// `max |a_ij − a_ji| / max |a|`.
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

// ---------------------------------------------------------------------------------------------
// Several contacts in one span.
// ---------------------------------------------------------------------------------------------

/// `W` unit wheelsets (1000 kg on a 1e6 N/m spring each, no body): a vehicle that is only its
/// contacts, to read `G` between any points.
fn probes(w: usize) -> LinearVehicle {
    let m = Array2::from_diag(&ndarray::Array1::from_elem(w, 1000.0));
    let k = Array2::from_diag(&ndarray::Array1::from_elem(w, 1e6));
    let c = Array2::from_diag(&ndarray::Array1::from_elem(w, 1e3));
    let contacts = (0..w)
        .map(|j| Contact {
            dof: j,
            distance: j as f64,
            stiffness: 1e9,
            rail: Rail::BothAsOne,
        })
        .collect();
    let outputs = vec![Output::motion(
        "probe 1",
        vec![(0, 1.0)],
        Quantity::Displacement,
    )];
    LinearVehicle::new(m, c, k, contacts, outputs, StaticLoads::Given(vec![1e5; w])).unwrap()
}

/// `G` between five contacts, three of them in one span (two in one element), on a track of
/// four elements per span, against the finite clamped chain of `common::clamped` (its own
/// Hermite elements and supports), at 5 frequencies from 2 Hz to 1.5 kHz.
#[test]
fn several_contacts_in_one_span_against_the_finite_chain() {
    let t = TrackParams {
        elements_per_span: 4,
        ..TrackParams::default()
    };
    let l = t.sleeper_spacing;
    // pattern coordinate = track coordinate: the chain's sleepers at x = k l, clamped ends
    // 120 spans away
    let spans = 241;
    let x0 = 120.0 * l;
    let x = [
        x0 + 0.02,
        x0 + 0.09,
        x0 + 0.41,
        x0 + l + 0.3,
        x0 + 4.0 * l + 0.1,
    ];
    let m = VehicleTrackModel::<c64>::symplectic(&probes(5), &t, &x).unwrap();
    let span = Span {
        length: l,
        pad: t.railpad_stiffness,
        ballast: t.ballast_stiffness,
        subgrade: t.subgrade_stiffness,
        sleeper: t.sleeper_mass,
        ballast_mass: t.ballast_mass,
    };
    let rail = clamped::Rail {
        mass: t.rail_mass_per_length,
        ei: t.rail_bending_stiffness,
    };
    let mut worst = 0.0f64;
    for f in [2.0, 40.0, 300.0, 800.0, 1500.0] {
        let om = omega(f);
        let fin = clamped::Finite::new(
            rail,
            &[span],
            t.elements_per_span,
            spans,
            clamped::Damp::Hysteretic(t.loss_angle),
            om,
        );
        let g = m.rail_receptance(om).unwrap();
        let scale = g.iter().map(|z| z.norm()).fold(0.0, f64::max);
        for i in 0..5 {
            for j in 0..5 {
                let want = fin.transfer(x[j], x[i]);
                worst = worst.max((g[[i, j]] - want).norm() / scale);
            }
        }
    }
    eprintln!("one span: {worst:.2e}");
    assert!(worst <= ONE_SPAN, "{worst:.2e}");
}

/// Bad positions are refused by name: a count other than the contacts', a non-finite one, two
/// contacts at one point; the kernel asked for five contacts or for the rigid track; a pseudo
/// excitation of the wrong length.
#[test]
fn bad_positions_and_solvers_are_refused() {
    let t = TrackParams::default();
    let v = probes(5);
    let err = VehicleTrackModel::<c64>::symplectic(&v, &t, &[0.0, 1.0]).unwrap_err();
    assert!(
        matches!(err, Error::InvalidInput { name: "contact_positions", ref reason } if reason.contains("2 positions for 5")),
        "{err}"
    );
    let err =
        VehicleTrackModel::<c64>::symplectic(&v, &t, &[0.0, 1.0, f64::NAN, 3.0, 4.0]).unwrap_err();
    assert!(
        matches!(err, Error::InvalidParameter { name: "contact_position", value, .. } if value.is_nan()),
        "{err}"
    );
    let err = VehicleTrackModel::<c64>::symplectic(&v, &t, &[0.0, 1.0, 2.0, 1.0, 4.0]).unwrap_err();
    assert!(
        matches!(err, Error::InvalidParameter { name: "contact_position", value, allowed } if value == 1.0 && allowed.contains("distinct")),
        "{err}"
    );
    let m = VehicleTrackModel::<c64>::symplectic(&v, &t, &[0.0, 1.0, 2.0, 3.0, 4.0]).unwrap();
    let err = m.with_solver(SolverChoice::TwoDofKernel).unwrap_err();
    assert!(
        matches!(err, Error::InvalidInput { name: "solver", ref reason } if reason.contains("5 contacts")),
        "{err}"
    );
    let m = VehicleTrackModel::<c64>::rigid(&v);
    let err = m
        .clone()
        .with_solver(SolverChoice::TwoDofKernel)
        .unwrap_err();
    assert!(
        matches!(err, Error::InvalidInput { name: "solver", ref reason } if reason.contains("symplectic track only")),
        "{err}"
    );
    let err = m
        .pseudo_response(1.0, &[c64::new(1.0, 0.0); 3])
        .unwrap_err();
    assert!(
        matches!(err, Error::InvalidInput { name: "pseudo", .. }),
        "{err}"
    );
}
