//! Vehicles as data (`railvib::vehicle::LinearVehicle`) and their first path, the rigid track
//! with W lagged coherent inputs: against the existing 10-dof rigid-track model, a closed form
//! of the two-axle wagon, trains against their cars alone, and PEM against the direct product.

// index loops mirror the matrices' formulas
#![allow(clippy::needless_range_loop)]

use ndarray::Array2;
use railvib::coupled::{CoupledModel, Response, TrackModel};
use railvib::irregularity::{IrregularitySpectrum, PaperComposite};
use railvib::stats::log_grid;
use railvib::track::TrackParams;
use railvib::vehicle::layouts::{
    self, Coupler, ThreeAxleBogieParams, TrainCar, TwoAxleWagonParams,
};
use railvib::vehicle::{
    Contact, LinearVehicle, Output, OutputKind, Quantity, Rail, RigidTransfer, StaticLoads,
    Vehicle, VehicleParams,
};
use railvib::{c32, c64, Error};
use std::f64::consts::PI;

// Tolerances of this file, each with its reason.
/// The paper's vehicle as data against the 10-dof rigid-track model, relative to the summed
/// terms ([`terms`]; per row for transfers, `(Σ_j terms_rj)² S̃` for PSDs): two algorithms (a
/// dense LU of the 10×10 `D` against the fixed-size 6×6 Schur complement), measured 2.0e-15
/// (transfer) and 5.4e-15 (PSDs); relative to the force rows' own entries instead the
/// cancellation `k_h (1 − u_w)` at low frequency shows as 6e-12.
const SAME_MODEL: f64 = 1e-12;
/// A closed form against the LU solve of a 4×4 system, relative to the summed terms:
/// measured 4.4e-16.
const CLOSED_FORM: f64 = 1e-12;
/// Train cars against each alone, relative to the summed terms: LAPACK factors the 20×20
/// block-diagonal matrix in another order than the 10×10 (the cross blocks stay exact zeros),
/// and the second car's phases `ω (t_j + 25/V)` round differently (~ε ω t ≤ 1e-13): measured
/// 2.6e-13.
const TRAIN_ALONE: f64 = 1e-12;
/// PEM against the direct `H* S_in Hᵀ`, relative to `(Σ_j terms_rj)² S̃`: exact formulas whose
/// difference is rounding in sums of products, after the phases' rounding `4 ε max|ω t_j|`:
/// measured 6.6e-16.
const PEM_DIRECT: f64 = 1e-12;
/// c32 against c64 on the same vehicle and path: single precision times the condition ~1e3.
const SINGLE: f64 = 1e-3;

fn crel(a: c64, b: c64, scale: f64) -> f64 {
    (a - b).norm() / scale.max(1e-300)
}

fn row_max(h: &Array2<c64>, r: usize) -> f64 {
    h.row(r).iter().fold(0.0f64, |s, z| s.max(z.norm()))
}

/// The magnitude of the terms summed into output `r`'s response to input `j`, before any
/// cancellation: `ω^p Σ_i |a_i| |u_ij|` for a motion, `|σ| k (δ_cj + |u_{c,j}|)` for a contact
/// force (at low frequency the wheel follows the rail, `u ≈ r`, and the force is the small
/// difference of two terms of size `k`: rounding is relative to them, not to the difference).
fn terms(v: &LinearVehicle, t: &RigidTransfer<c64>, r: usize, j: usize) -> f64 {
    match &v.outputs()[r].kind {
        OutputKind::Motion {
            combination,
            quantity,
        } => {
            let sum: f64 = combination
                .iter()
                .map(|&(i, a)| a.abs() * t.dofs[[i, j]].norm())
                .sum();
            sum * t.omega.powi(quantity.order())
        }
        OutputKind::ContactForce { contact, scale } => {
            let c = &v.contacts()[*contact];
            let delta = if *contact == j { 1.0 } else { 0.0 };
            scale.abs() * c.stiffness * (delta + t.dofs[[c.dof, j]].norm())
        }
    }
}

/// `Σ_j terms(r, j)`.
fn row_terms(v: &LinearVehicle, t: &RigidTransfer<c64>, r: usize) -> f64 {
    (0..v.wheels()).map(|j| terms(v, t, r, j)).sum()
}

/// `max_j terms(r, j)`.
fn row_terms_max(v: &LinearVehicle, t: &RigidTransfer<c64>, r: usize) -> f64 {
    (0..v.wheels())
        .map(|j| terms(v, t, r, j))
        .fold(0.0, f64::max)
}

fn rigid_model() -> CoupledModel<c64> {
    let t = TrackParams::default();
    CoupledModel::<c64>::new(&VehicleParams::default(), &t, 0.5 * t.sleeper_spacing)
        .unwrap()
        .with_track_model(TrackModel::Rigid)
        .unwrap()
}

/// The paper's vehicle as data has the matrices of `Vehicle` entry for entry (bitwise), its
/// contacts at the wheelsets with the distances and `k_h` of `VehicleParams`, and static loads
/// of 2 P0 per wheelset (P0 per wheel on one rail).
#[test]
fn paper_layout_is_the_papers_vehicle_exactly() {
    for p in [
        VehicleParams::default(),
        VehicleParams {
            half_wheelbase: 1.37,
            primary_damping: 0.0,
            car_body_pitch_inertia: 1.9e6,
            ..VehicleParams::default()
        },
    ] {
        let old = Vehicle::new(&p).unwrap();
        let v = layouts::paper(&p).unwrap();
        assert_eq!(v.mass(), old.mass());
        assert_eq!(v.damping(), old.damping());
        assert_eq!(v.stiffness(), old.stiffness());
        assert_eq!(v.wheels(), 4);
        let d = p.wheel_distances();
        for (j, c) in v.contacts().iter().enumerate() {
            assert_eq!(c.dof, 6 + j);
            assert_eq!(c.distance.to_bits(), d[j].to_bits());
            assert_eq!(c.stiffness.to_bits(), old.contact_stiffness().to_bits());
            assert_eq!(c.rail, Rail::BothAsOne);
        }
        for &l in v.static_loads() {
            assert!((l - 2.0 * p.static_wheel_load()).abs() <= 1e-12 * l, "{l}");
        }
    }
}

/// The paper's vehicle as data on the rigid track = the 10-dof rigid-track model's transfer
/// (every dof row, every wheelset force) at 60 frequencies over 0.5–1000 Hz.
#[test]
fn paper_layout_on_rigid_track_equals_the_rigid_model_transfer() {
    let v = layouts::paper(&VehicleParams::default()).unwrap();
    let model = rigid_model();
    let mut worst = 0.0f64;
    for f in log_grid(0.5, 1000.0, 60) {
        let w = 2.0 * PI * f;
        let old = model.transfer(w).unwrap().h;
        let new = v.rigid_track_transfer::<c64>(w).unwrap();
        for r in 0..10 {
            let s = row_max(&old, r);
            for j in 0..4 {
                worst = worst.max(crel(new.dofs[[r, j]], old[[r, j]], s));
            }
        }
        // outputs 4..8 are the per-wheel forces, the model's rows 10..14 the wheelsets'
        for i in 0..4 {
            let s = 2.0 * row_terms_max(&v, &new, 4 + i);
            for j in 0..4 {
                worst = worst.max(crel(new.outputs[[4 + i, j]] * 2.0, old[[10 + i, j]], s));
            }
        }
        // accelerations: −ω² times the displacement rows
        for (o, dof) in [(0, 0), (1, 1), (2, 2), (3, 4)] {
            let s = row_terms_max(&v, &new, o);
            assert!(s >= row_max(&old, dof) * w * w * (1.0 - 1e-9));
            for j in 0..4 {
                worst = worst.max(crel(new.outputs[[o, j]], old[[dof, j]] * (-w * w), s));
            }
        }
    }
    eprintln!("paper vehicle as data against the rigid model, transfer: {worst:.2e}");
    assert!(worst < SAME_MODEL, "{worst:e}");
}

/// … and its PSDs by PEM = the rigid model's `psd` for the same responses, at four speeds.
#[test]
fn paper_layout_on_rigid_track_equals_the_rigid_model_psds() {
    let v = layouts::paper(&VehicleParams::default()).unwrap();
    let model = rigid_model();
    let spectrum = PaperComposite::new();
    let f_hz = log_grid(0.5, 1000.0, 80);
    let wanted = [
        Response::Acceleration(0),
        Response::Acceleration(1),
        Response::Acceleration(2),
        Response::Acceleration(4),
        Response::WheelForce(0),
        Response::WheelForce(1),
        Response::WheelForce(2),
        Response::WheelForce(3),
    ];
    let mut worst = 0.0f64;
    for speed in [20.0, 100.0 / 3.6, 50.0, 300.0 / 3.6] {
        let old = model.psd(&spectrum, speed, &f_hz, &wanted).unwrap();
        let new = v.rigid_track_psd::<c64>(&spectrum, speed, &f_hz).unwrap();
        assert_eq!(new.len(), wanted.len());
        for (k, &f) in f_hz.iter().enumerate() {
            let w = 2.0 * PI * f;
            let t = v.rigid_track_transfer::<c64>(w).unwrap();
            let s = spectrum.temporal_psd(w, speed);
            for r in 0..wanted.len() {
                let sum = row_terms(&v, &t, r);
                let scale = sum * sum * s;
                let d = (new[r].values[k] - old.psds[r].values[k]).abs() / scale;
                worst = worst.max(d);
                assert_eq!(new[r].omega[k].to_bits(), old.psds[r].omega[k].to_bits());
            }
        }
        for (n, o) in new.iter().zip(&old.psds) {
            assert_eq!(n.unit, o.unit);
        }
    }
    eprintln!("paper vehicle as data against the rigid model, PSDs: {worst:.2e}");
    assert!(worst < SAME_MODEL, "{worst:e}");
}

/// The two-axle wagon's dynamic stiffness written out by hand (dofs z, β, w1, w2), and its
/// rigid-track transfer against the closed form of the eliminated system: with
/// κ = k + iωc, d_w = κ + k_h − ω² m_w, the bounce and pitch decouple,
/// ```text
///   (−ω² M + 2κ(1 − κ/d_w)) z = κ k_h (r1 + r2) / d_w
///   (−ω² J + 2a²κ(1 − κ/d_w)) β = κ k_h a (r1 − r2) / d_w
///   w_i = (k_h r_i + κ (z + s_i β)) / d_w,   s = (+a, −a),   f_i = k_h (r_i − w_i)
/// ```
#[test]
fn wagon_on_rigid_track_matches_its_closed_form() {
    let p = TwoAxleWagonParams::default();
    let v = layouts::two_axle_wagon(&p).unwrap();
    let (mb, jb, mw, a) = (
        p.body_mass,
        p.body_pitch_inertia,
        p.wheelset_mass,
        p.half_wheelbase,
    );
    let kh = 3.0 * ((mb + 2.0 * mw) * p.gravity / 4.0).cbrt() / p.contact_constant;
    assert!((v.contacts()[0].stiffness - kh).abs() <= 1e-14 * kh);
    let mut worst = 0.0f64;
    for f in log_grid(0.2, 1000.0, 50) {
        let w = 2.0 * PI * f;
        let kappa = c64::new(p.suspension_stiffness, w * p.suspension_damping);
        let w2 = c64::from(w * w);
        let khc = c64::from(kh);
        // the dynamic stiffness on the contact springs, entry by entry
        let z = c64::new(0.0, 0.0);
        let s = [a, -a];
        let by_hand = ndarray::arr2(&[
            [-w2 * mb + kappa * 2.0, z, -kappa, -kappa],
            [
                z,
                -w2 * jb + kappa * (2.0 * a * a),
                -kappa * s[0],
                -kappa * s[1],
            ],
            [-kappa, -kappa * s[0], -w2 * mw + kappa + khc, z],
            [-kappa, -kappa * s[1], z, -w2 * mw + kappa + khc],
        ]);
        let d = v.dynamic_stiffness_on_contacts::<c64>(w);
        let dscale = by_hand.iter().fold(0.0f64, |m, x| m.max(x.norm()));
        for (x, y) in d.iter().zip(by_hand.iter()) {
            assert!((x - y).norm() <= 1e-15 * dscale, "{x} {y}");
        }
        let dw = kappa + khc - w2 * mw;
        let g = kappa * (c64::from(1.0) - kappa / dw);
        let bz = -w2 * mb + g * 2.0;
        let bb = -w2 * jb + g * (2.0 * a * a);
        let t = v.rigid_track_transfer::<c64>(w).unwrap();
        for j in 0..2 {
            let r = [
                if j == 0 { 1.0 } else { 0.0 },
                if j == 1 { 1.0 } else { 0.0 },
            ];
            let zz = kappa * khc * (r[0] + r[1]) / (dw * bz);
            let beta = kappa * khc * a * (r[0] - r[1]) / (dw * bb);
            let wheel: Vec<c64> = (0..2)
                .map(|i| (khc * r[i] + kappa * (zz + beta * s[i])) / dw)
                .collect();
            let closed = [zz, beta, wheel[0], wheel[1]];
            let scale = closed.iter().fold(0.0f64, |m, x| m.max(x.norm()));
            for (dof, c) in closed.iter().enumerate() {
                worst = worst.max(crel(t.dofs[[dof, j]], *c, scale));
            }
            // outputs: body bounce, pitch accelerations, per-wheel forces
            let force: Vec<c64> = (0..2).map(|i| khc * (r[i] - wheel[i]) * 0.5).collect();
            let fs = (0..2)
                .map(|i| 0.5 * kh * (r[i] + wheel[i].norm()))
                .fold(0.0f64, f64::max);
            worst = worst.max(crel(t.outputs[[0, j]], -w2 * zz, w * w * scale));
            worst = worst.max(crel(t.outputs[[1, j]], -w2 * beta, w * w * scale));
            worst = worst.max(crel(t.outputs[[2, j]], force[0], fs));
            worst = worst.max(crel(t.outputs[[3, j]], force[1], fs));
        }
    }
    eprintln!("wagon against its closed form: {worst:.2e}");
    assert!(worst < CLOSED_FORM, "{worst:e}");
}

/// Every layout's static equilibrium on a rigid track shares the weight equally between its
/// wheelsets (the layouts are symmetric), and sums to the weight.
#[test]
fn layouts_share_the_weight_equally() {
    let p = VehicleParams::default();
    let w = ThreeAxleBogieParams::default();
    let g = TwoAxleWagonParams::default();
    for (v, weight) in [
        (
            layouts::paper(&p).unwrap(),
            (p.car_body_mass + 2.0 * p.bogie_mass + 4.0 * p.wheelset_mass) * p.gravity,
        ),
        (
            layouts::three_axle_bogies(&w).unwrap(),
            (w.car_body_mass + 2.0 * w.bogie_mass + 6.0 * w.wheelset_mass) * w.gravity,
        ),
        (
            layouts::two_axle_wagon(&g).unwrap(),
            (g.body_mass + 2.0 * g.wheelset_mass) * g.gravity,
        ),
    ] {
        let n = v.wheels() as f64;
        for &l in v.static_loads() {
            assert!(
                (l - weight / n).abs() <= 1e-11 * weight,
                "{l} {}",
                weight / n
            );
        }
        let sum: f64 = v.static_loads().iter().sum();
        assert!((sum - weight).abs() <= 1e-11 * weight);
        // the contact springs are the Hertz springs of that share per wheel on one rail
        let kh = 3.0 * (weight / (2.0 * n)).cbrt() / 5.135e-8;
        for c in v.contacts() {
            assert!((c.stiffness - kh).abs() <= 1e-13 * kh);
        }
    }
    assert_eq!(layouts::three_axle_bogies(&w).unwrap().dofs(), 12);
}

fn paper_with_ends() -> LinearVehicle {
    layouts::paper(&VehicleParams::default())
        .unwrap()
        .with_body_ends(layouts::body_ends(0, 12.5))
        .unwrap()
}

/// Two uncoupled paper vehicles, 25 m apart, on the rigid track: each car's block of the
/// train's transfer is the car's alone and the cross blocks are exact zeros; the second car's
/// lags are its own shifted by 25 m / V, so its pseudo responses are its own times
/// `e^{−iω 25/V}` and its PSDs its own. Coupled, the first car's body responds differently.
#[test]
fn uncoupled_train_is_each_car_alone_and_coupled_is_not() {
    let car = paper_with_ends();
    let cars = [
        TrainCar {
            vehicle: car.clone(),
            offset: 0.0,
        },
        TrainCar {
            vehicle: car.clone(),
            offset: 25.0,
        },
    ];
    let train = layouts::train(&cars, None).unwrap();
    assert_eq!(
        (train.dofs(), train.wheels(), train.outputs().len()),
        (20, 8, 16)
    );
    assert_eq!(
        train.outputs()[8].name,
        "car 2: car-body bounce acceleration"
    );
    let speed = 30.0;
    let (lt, lc) = (train.lags(speed).unwrap(), car.lags(speed).unwrap());
    for j in 0..4 {
        assert_eq!(lt[j].to_bits(), lc[j].to_bits());
        assert!((lt[4 + j] - (lc[j] + 25.0 / speed)).abs() <= 1e-15 * lt[7]);
    }
    let mut worst = 0.0f64;
    for f in log_grid(0.5, 500.0, 30) {
        let w = 2.0 * PI * f;
        let t = train.rigid_track_transfer::<c64>(w).unwrap();
        let a = car.rigid_track_transfer::<c64>(w).unwrap();
        for blk in 0..2 {
            for r in 0..10 {
                let s = row_max(&a.dofs, r);
                for j in 0..4 {
                    worst = worst.max(crel(t.dofs[[10 * blk + r, 4 * blk + j]], a.dofs[[r, j]], s));
                    assert_eq!(t.dofs[[10 * blk + r, 4 * (1 - blk) + j]].norm(), 0.0);
                }
            }
        }
        // the pseudo excitation of the train: car 2's is car 1's delayed by 25 m / V
        let pseudo: Vec<c64> = lt.iter().map(|&tj| c64::from_polar(1.0, -w * tj)).collect();
        let y = train.rigid_track_response::<c64>(w, &pseudo).unwrap();
        let alone = car.rigid_track_response::<c64>(w, &pseudo[..4]).unwrap();
        let delay = c64::from_polar(1.0, -w * 25.0 / speed);
        for r in 0..8 {
            let s = row_terms(&car, &a, r);
            worst = worst.max(crel(y[r], alone[r], s));
            worst = worst.max(crel(y[8 + r], alone[r] * delay, s));
        }
    }
    eprintln!("uncoupled train against its cars alone: {worst:.2e}");
    assert!(worst < TRAIN_ALONE, "{worst:e}");
    // PSDs: both cars' = the car's alone
    let spectrum = PaperComposite::new();
    let f_hz = log_grid(0.5, 200.0, 40);
    let pt = train
        .rigid_track_psd::<c64>(&spectrum, speed, &f_hz)
        .unwrap();
    let pa = car.rigid_track_psd::<c64>(&spectrum, speed, &f_hz).unwrap();
    // (relative to the summed terms: at 200 Hz the pitch's lagged contributions cancel to
    // 1e-9 of them)
    for (k, &f) in f_hz.iter().enumerate() {
        let w = 2.0 * PI * f;
        let a = car.rigid_track_transfer::<c64>(w).unwrap();
        let s = spectrum.temporal_psd(w, speed);
        for r in 0..8 {
            let sum = row_terms(&car, &a, r);
            for blk in 0..2 {
                let (x, y) = (pt[8 * blk + r].values[k], pa[r].values[k]);
                let e = (x - y).abs() / (sum * sum * s);
                assert!(e <= TRAIN_ALONE, "output {r}, {f} Hz: {x} {y}, {e:e}");
            }
        }
    }
    // coupled: the first car's body bounce differs by more than 1 % somewhere in 0.5–200 Hz
    let coupled = layouts::train(
        &cars,
        Some(Coupler {
            stiffness: 5e6,
            damping: 5e4,
        }),
    )
    .unwrap();
    let pc = coupled
        .rigid_track_psd::<c64>(&spectrum, speed, &f_hz)
        .unwrap();
    let most = (0..f_hz.len())
        .map(|k| (pc[0].values[k] - pa[0].values[k]).abs() / pa[0].values[k])
        .fold(0.0f64, f64::max);
    eprintln!("coupled train against the car alone, body bounce PSD: up to {most:.2e}");
    assert!(most > 1e-2, "{most:e}");
    // the coupler's spring sits between car 1's rear end and car 2's front end
    // (δ = z_1 − 12.5 β_1 − z_2 − 12.5 β_2: K gains k a aᵀ)
    let (k0, k1) = (car.stiffness(), coupled.stiffness());
    let lh = 12.5;
    assert_eq!(k1[[0, 10]], -5e6);
    assert_eq!(k1[[1, 11]], 5e6 * lh * lh);
    assert_eq!(k1[[0, 0]], k0[[0, 0]] + 5e6);
    assert_eq!(k1[[10, 10]], k0[[0, 0]] + 5e6);
    assert_eq!(k1[[2, 12]], 0.0);
    let sum: f64 = coupled.static_loads().iter().sum();
    let one: f64 = car.static_loads().iter().sum();
    assert!((sum - 2.0 * one).abs() <= 1e-11 * sum);
}

/// PEM on the rigid track = the direct `(H* S_in Hᵀ)_rr` with the lagged coherent input matrix
/// `S_in[j,k] = e^{iω(t_j − t_k)} S̃(ω)` built here, for the six-wheel vehicle and the wagon.
#[test]
fn rigid_track_pem_equals_the_direct_product() {
    let spectrum = PaperComposite::new();
    let mut worst = 0.0f64;
    for v in [
        layouts::three_axle_bogies(&ThreeAxleBogieParams::default()).unwrap(),
        layouts::two_axle_wagon(&TwoAxleWagonParams::default()).unwrap(),
    ] {
        for speed in [15.0, 40.0, 90.0] {
            let f_hz = log_grid(0.3, 800.0, 25);
            let psd = v.rigid_track_psd::<c64>(&spectrum, speed, &f_hz).unwrap();
            let t: Vec<f64> = v.contacts().iter().map(|c| c.distance / speed).collect();
            for (k, &f) in f_hz.iter().enumerate() {
                let w = 2.0 * PI * f;
                let s = spectrum.temporal_psd(w, speed);
                let tr = v.rigid_track_transfer::<c64>(w).unwrap();
                let h = &tr.outputs;
                let n = t.len();
                let phase = 4.0 * f64::EPSILON * w * t.iter().fold(0.0f64, |m, x| m.max(*x));
                for r in 0..h.nrows() {
                    let mut direct = c64::new(0.0, 0.0);
                    for j in 0..n {
                        for l in 0..n {
                            let sin = c64::from_polar(s, w * (t[j] - t[l]));
                            direct += h[[r, j]].conj() * sin * h[[r, l]];
                        }
                    }
                    let sum = row_terms(&v, &tr, r);
                    let scale = sum * sum * s;
                    assert!(direct.im.abs() <= 1e-12 * scale);
                    let d = (psd[r].values[k] - direct.re).abs() / scale;
                    worst = worst.max(d - phase);
                }
            }
        }
    }
    eprintln!("PEM against the direct product on the rigid track: {worst:.2e}");
    assert!(worst < PEM_DIRECT, "{worst:e}");
}

/// The generic scalar: c32 answers as c64 to single precision.
#[test]
fn rigid_track_in_single_precision() {
    let v = layouts::three_axle_bogies(&ThreeAxleBogieParams::default()).unwrap();
    let mut worst = 0.0f64;
    for f in log_grid(0.5, 1000.0, 30) {
        let w = 2.0 * PI * f;
        let a = v.rigid_track_transfer::<c64>(w).unwrap().outputs;
        let b = v.rigid_track_transfer::<c32>(w).unwrap().outputs;
        for r in 0..a.nrows() {
            let s = row_max(&a, r);
            for j in 0..a.ncols() {
                let bj = c64::new(b[[r, j]].re as f64, b[[r, j]].im as f64);
                worst = worst.max(crel(bj, a[[r, j]], s));
            }
        }
    }
    eprintln!("c32 against c64: {worst:.2e}");
    assert!(worst < SINGLE, "{worst:e}");
}

const WAGON_TOML: &str = r#"
mass = [[1000.0, 0.0], [0.0, 200.0]]
damping = [[500.0, -500.0], [-500.0, 500.0]]
stiffness = [[1e6, -1e6], [-1e6, 1e6]]

[[contacts]]
dof = 1
distance = 0.0
stiffness = 1.2e9

[[outputs]]
name = "body acceleration"
dofs = [{ dof = 0, coefficient = 1.0 }]
quantity = "acceleration"

[[outputs]]
name = "wheel force"
contact = 0
scale = 0.5

[static_loads]
gravity = 9.81
vertical = [1.0, 1.0]
"#;

/// A vehicle read from TOML: the matrices, contacts, outputs and static loads as written; an
/// unknown key anywhere is refused by name.
#[test]
fn vehicle_from_toml_and_unknown_keys_refused() {
    let v = railvib::vehicle::spec::from_toml("two.toml", WAGON_TOML).unwrap();
    assert_eq!(v.dofs(), 2);
    assert_eq!(v.mass()[[1, 1]].to_bits(), 200.0f64.to_bits());
    assert_eq!(v.contacts()[0].dof, 1);
    assert_eq!(v.outputs()[0].unit, "m/s^2");
    assert_eq!(v.outputs()[1].unit, "N");
    assert!((v.static_loads()[0] - 1200.0 * 9.81).abs() <= 1e-9 * 1200.0 * 9.81);
    for (from, to, key) in [
        ("mass =", "masse = [[1.0]]\nmass =", "masse"),
        (
            "distance = 0.0",
            "distance = 0.0\nposition = 1.0",
            "position",
        ),
        ("scale = 0.5", "scale = 0.5\nfactor = 2.0", "factor"),
        ("gravity = 9.81", "gravity = 9.81\ng = 9.8", "g"),
    ] {
        let text = WAGON_TOML.replacen(from, to, 1);
        match railvib::vehicle::spec::from_toml("two.toml", &text) {
            Err(Error::Scenario {
                file, reason, line, ..
            }) => {
                assert_eq!(file, "two.toml");
                assert!(reason.contains(&format!("`{key}`")), "{reason}");
                assert!(line.is_some());
            }
            other => panic!("{key}: {other:?}"),
        }
    }
    let bad = WAGON_TOML.replacen("[[1e6, -1e6], [-1e6, 1e6]]", "[[1e6, -1e6], [-1e6]]", 1);
    match railvib::vehicle::spec::from_toml("two.toml", &bad) {
        Err(Error::InvalidInput { name, reason }) => {
            assert_eq!(name, "stiffness");
            assert!(reason.contains("row 1 has 1 entries"), "{reason}");
        }
        other => panic!("{other:?}"),
    }
    let both = WAGON_TOML.replacen("scale = 0.5", "scale = 0.5\nquantity = \"velocity\"", 1);
    match railvib::vehicle::spec::from_toml("two.toml", &both) {
        Err(Error::InvalidInput { name, .. }) => assert_eq!(name, "outputs"),
        other => panic!("{other:?}"),
    }
}

fn two_dof(
    m: [[f64; 2]; 2],
    c: [[f64; 2]; 2],
    k: [[f64; 2]; 2],
    loads: StaticLoads,
) -> railvib::Result<LinearVehicle> {
    LinearVehicle::new(
        ndarray::arr2(&m),
        ndarray::arr2(&c),
        ndarray::arr2(&k),
        vec![Contact {
            dof: 1,
            distance: 0.0,
            stiffness: 1e9,
            rail: Rail::BothAsOne,
        }],
        vec![Output::motion(
            "body",
            vec![(0, 1.0)],
            Quantity::Displacement,
        )],
        loads,
    )
}

fn refused(r: railvib::Result<LinearVehicle>, name: &str, says: &str) {
    match r {
        Err(Error::InvalidInput { name: n, reason }) => {
            assert_eq!(n, name, "{reason}");
            assert!(reason.contains(says), "{reason}");
        }
        Err(e) => panic!("{name}: {e}"),
        Ok(_) => panic!("{name}: accepted"),
    }
}

/// Bad vehicles are refused with a typed error naming what is wrong.
#[test]
fn bad_vehicles_are_refused_by_name() {
    let m = [[1000.0, 0.0], [0.0, 200.0]];
    let c0 = [[0.0; 2]; 2];
    let k = [[1e6, -1e6], [-1e6, 1e6]];
    let g = || StaticLoads::Equilibrium {
        gravity: 9.81,
        vertical: vec![1.0, 1.0],
    };
    assert!(two_dof(m, c0, k, g()).is_ok());
    refused(
        two_dof([[1000.0, 0.0], [0.0, -1.0]], c0, k, g()),
        "mass",
        "not positive definite",
    );
    refused(
        two_dof(m, c0, [[1e6, -1e6], [-0.9e6, 1e6]], g()),
        "stiffness",
        "not symmetric",
    );
    refused(
        two_dof(m, c0, [[-1e6, 0.0], [0.0, 1e6]], g()),
        "stiffness",
        "not positive semi-definite",
    );
    refused(
        two_dof(m, [[f64::NAN, 0.0], [0.0, 0.0]], k, g()),
        "damping",
        "must be finite",
    );
    // the body on nothing: a zero-frequency mode on the contact springs
    refused(
        two_dof(m, c0, [[0.0; 2]; 2], g()),
        "contacts",
        "zero-frequency mode",
    );
    refused(
        two_dof(m, c0, k, StaticLoads::Given(vec![1.0, 2.0])),
        "static_loads",
        "one per contact",
    );
    refused(
        two_dof(m, c0, k, StaticLoads::Given(vec![-1.0])),
        "static_loads",
        "must be finite and > 0",
    );
    refused(
        two_dof(
            m,
            c0,
            k,
            StaticLoads::Equilibrium {
                gravity: 9.81,
                vertical: vec![1.0, 0.0],
            },
        ),
        "static_loads",
        "must be 1",
    );
    refused(
        two_dof(m, c0, [[2e6, -1e6], [-1e6, 1e6]], g()),
        "static_loads",
        "not a rigid translation",
    );
    let mk = |contacts: Vec<Contact>, outputs: Vec<Output>| {
        LinearVehicle::new(
            ndarray::arr2(&m),
            ndarray::arr2(&c0),
            ndarray::arr2(&k),
            contacts,
            outputs,
            StaticLoads::Given(vec![1.0]),
        )
    };
    let contact = |dof, distance, stiffness| Contact {
        dof,
        distance,
        stiffness,
        rail: Rail::BothAsOne,
    };
    refused(mk(vec![], vec![]), "contacts", "at least one");
    refused(mk(vec![contact(2, 0.0, 1e9)], vec![]), "contacts", "dof 2");
    refused(
        mk(vec![contact(1, -1.0, 1e9)], vec![]),
        "contacts",
        "distance -1",
    );
    refused(
        mk(vec![contact(1, 0.0, 0.0)], vec![]),
        "contacts",
        "stiffness 0",
    );
    refused(
        mk(
            vec![contact(1, 0.0, 1e9)],
            vec![Output::motion("x", vec![(5, 1.0)], Quantity::Velocity)],
        ),
        "outputs",
        "dof 5",
    );
    refused(
        mk(
            vec![contact(1, 0.0, 1e9)],
            vec![Output::contact_force("f", 1, 1.0)],
        ),
        "outputs",
        "contact 1",
    );
    // a body whose centre of mass is behind both its wheels: the rear wheel would have to pull
    // (P1 + P2 = W, P1·1 + P2·3 = 0 gives P2 = −W/2)
    let (mb, jb, mw, ks) = (1000.0, 500.0, 100.0, 1e7);
    let mut kk = Array2::<f64>::zeros((4, 4));
    for (wdof, s) in [(2usize, 1.0), (3, 3.0)] {
        let a = [(wdof, 1.0), (0, -1.0), (1, -s)];
        for &(i, ai) in &a {
            for &(j, aj) in &a {
                kk[[i, j]] += ks * ai * aj;
            }
        }
    }
    let lifted = LinearVehicle::new(
        Array2::from_diag(&ndarray::arr1(&[mb, jb, mw, mw])),
        Array2::zeros((4, 4)),
        kk,
        vec![contact(2, 2.0, 1e9), contact(3, 0.0, 1e9)],
        vec![],
        StaticLoads::Equilibrium {
            gravity: 9.81,
            vertical: vec![1.0, 0.0, 1.0, 1.0],
        },
    );
    refused(lifted, "static_loads", "lifts off");
    // trains
    let car = layouts::paper(&VehicleParams::default()).unwrap();
    let at = |offset| TrainCar {
        vehicle: car.clone(),
        offset,
    };
    refused(layouts::train(&[], None), "cars", "at least one");
    refused(
        layouts::train(&[at(20.0), at(10.0)], None),
        "cars",
        "car 1: offset 10",
    );
    refused(
        layouts::train(
            &[at(0.0), at(25.0)],
            Some(Coupler {
                stiffness: 1e6,
                damping: 0.0,
            }),
        ),
        "cars",
        "no body ends",
    );
    let ends = paper_with_ends();
    let at = |offset| TrainCar {
        vehicle: ends.clone(),
        offset,
    };
    match layouts::train(
        &[at(0.0), at(25.0)],
        Some(Coupler {
            stiffness: -1.0,
            damping: 0.0,
        }),
    ) {
        Err(Error::InvalidParameter { name, .. }) => assert_eq!(name, "coupler_stiffness"),
        other => panic!("{other:?}"),
    }
    match layouts::two_axle_wagon(&TwoAxleWagonParams {
        half_wheelbase: 0.0,
        ..TwoAxleWagonParams::default()
    }) {
        Err(Error::InvalidParameter { name, .. }) => assert_eq!(name, "half_wheelbase"),
        other => panic!("{other:?}"),
    }
    match layouts::three_axle_bogies(&ThreeAxleBogieParams {
        axle_spacing: 6.0,
        ..ThreeAxleBogieParams::default()
    }) {
        Err(Error::InvalidParameter { name, .. }) => assert_eq!(name, "half_bogie_spacing"),
        other => panic!("{other:?}"),
    }
    let v = paper_with_ends();
    match v.rigid_track_psd::<c64>(&PaperComposite::new(), 0.0, &[1.0]) {
        Err(Error::InvalidParameter { name, .. }) => assert_eq!(name, "speed"),
        other => panic!("{other:?}"),
    }
    match v.rigid_track_psd::<c64>(&PaperComposite::new(), 10.0, &[2.0, 1.0]) {
        Err(Error::InvalidParameter { name, .. }) => assert_eq!(name, "f_hz"),
        other => panic!("{other:?}"),
    }
    match v.rigid_track_response::<c64>(1.0, &[c64::new(1.0, 0.0)]) {
        Err(Error::InvalidInput { name, .. }) => assert_eq!(name, "pseudo"),
        other => panic!("{other:?}"),
    }
}
