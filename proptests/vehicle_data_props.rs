//! Random linear vehicles (random SPD mass, PSD damping and stiffness of 1–12 dofs, 1–8
//! wheelsets on random dofs at random distances): the dynamic stiffness on the contact springs
//! is symmetric and its receptances reciprocal, PEM on the rigid track equals the direct
//! `H* S_in Hᵀ`, and the static equilibrium loads sum to the weight.

use ndarray::Array2;
use proptest::prelude::*;
use railvib::c64;
use railvib::vehicle::{
    Contact, LinearVehicle, Output, OutputKind, Quantity, Rail, RigidTransfer, StaticLoads,
};
use std::f64::consts::PI;

// Tolerances of this file, each with its reason.
/// Reciprocity `H_u[c_i, j] / k_j = H_u[c_j, i] / k_i` of the computed inverse of a symmetric
/// matrix, relative to the block's largest entry: LU rounding times the condition of `D`
/// (every mode damped here, `C ≥ 0.05·1e4 I`; condition ≲ 1e6 on 0.1–300 Hz).
const RECIPROCITY: f64 = 1e-9;
/// PEM against the direct product, relative to `(Σ_j terms_rj)² S̃` ([`terms`]), after the phases' rounding
/// `4 ε max|ω t_j|` (as in pem_props).
const PEM_DIRECT: f64 = 1e-12;
/// The loads' sum against `g ιᵀ M ι`, relative to `Σ_j |P_j|`: one solve of `K + E K_h Eᵀ`
/// (condition ≲ 1e5 here: contact springs 1e8–1e10 N/m over stiffnesses ≥ 0.1·1e6 N/m).
const WEIGHT: f64 = 1e-10;

/// A drawn vehicle and what it was drawn from.
#[derive(Debug, Clone)]
pub(crate) struct Drawn {
    pub(crate) vehicle: LinearVehicle,
    vertical: Vec<f64>,
}

/// `(A Aᵀ / n + floor I) × scale` from `n²` values of the pool.
fn spd(pool: &mut impl Iterator<Item = f64>, n: usize, floor: f64, scale: f64) -> Array2<f64> {
    let a = Array2::from_shape_fn((n, n), |_| pool.next().unwrap_or(0.5));
    let mut m = a.dot(&a.t()) / n as f64;
    for i in 0..n {
        m[[i, i]] += floor;
    }
    m * scale
}

pub(crate) fn vehicle() -> impl Strategy<Value = Drawn> {
    (1usize..=8, 0usize..=4)
        .prop_flat_map(|(w, extra)| {
            let n = w + extra;
            (
                Just(w),
                Just((0..n).collect::<Vec<usize>>()).prop_shuffle(),
                prop::collection::vec(-1.0f64..1.0, 3 * n * n + 2 * w + 8),
                prop::collection::vec(any::<bool>(), n),
            )
        })
        .prop_map(|(w, dofs, pool, up)| {
            let n = dofs.len();
            let mut pool = pool.into_iter();
            let contact_dofs = &dofs[..w];
            let vertical: Vec<f64> = (0..n)
                .map(|i| {
                    if contact_dofs.contains(&i) || up[i] {
                        1.0
                    } else {
                        0.0
                    }
                })
                .collect();
            let m = spd(&mut pool, n, 0.1, 1e3);
            let c = spd(&mut pool, n, 0.05, 1e4);
            // K = P S P, P = I − ι ιᵀ / ιᵀι: the rigid translation ι stores no energy
            let s = spd(&mut pool, n, 0.1, 1e6);
            let ii: f64 = vertical.iter().map(|v| v * v).sum();
            let p = Array2::from_shape_fn((n, n), |(i, j)| {
                f64::from(u8::from(i == j)) - vertical[i] * vertical[j] / ii
            });
            let k = p.dot(&s).dot(&p);
            let contacts: Vec<Contact> = contact_dofs
                .iter()
                .map(|&dof| Contact {
                    dof,
                    distance: 15.0 * (pool.next().unwrap_or(0.0) + 1.0),
                    stiffness: 1e9 * 10f64.powf(pool.next().unwrap_or(0.0)),
                    rail: Rail::BothAsOne,
                })
                .collect();
            let mut outputs: Vec<Output> = (0..w)
                .map(|j| Output::contact_force(format!("force {j}"), j, 0.5))
                .collect();
            for (q, quantity) in [
                Quantity::Displacement,
                Quantity::Velocity,
                Quantity::Acceleration,
            ]
            .into_iter()
            .enumerate()
            {
                let (a, b) = (pool.next().unwrap_or(0.3), pool.next().unwrap_or(-0.2));
                outputs.push(Output::motion(
                    format!("motion {q}"),
                    vec![(q % n, 1.0 + a), ((q + 1) % n, 3.0 * b)],
                    quantity,
                ));
            }
            let vehicle =
                LinearVehicle::new(m, c, k, contacts, outputs, StaticLoads::Given(vec![1e4; w]))
                    .expect("a vehicle drawn valid by construction");
            Drawn { vehicle, vertical }
        })
}

/// The magnitude of the terms summed into output `r`'s response to input `j`, before any
/// cancellation (as tests/vehicle_data.rs): a contact force `σ k (δ_cj − u_{c,j})` is the
/// small difference of two terms of size `k` where the wheel follows the rail.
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

fn freq_hz() -> impl Strategy<Value = f64> {
    ((0.1f64).ln()..(300.0f64).ln()).prop_map(f64::exp)
}

proptest! {
    #![proptest_config(ProptestConfig {
        cases: 96,
        rng_seed: proptest::test_runner::RngSeed::Fixed(0x7EA1_DA7A),
        ..ProptestConfig::default()
    })]

    /// `D(ω)` on the contact springs is symmetric (the stored matrices are, whatever the
    /// rounding of the drawn ones) and its receptances between the contacts reciprocal.
    #[test]
    fn dynamic_stiffness_is_symmetric_and_reciprocal(d in vehicle(), f in freq_hz()) {
        let v = &d.vehicle;
        let w = 2.0 * PI * f;
        let dd = v.dynamic_stiffness_on_contacts::<c64>(w);
        for i in 0..v.dofs() {
            for j in 0..i {
                prop_assert_eq!(dd[[i, j]], dd[[j, i]]);
            }
        }
        let h = v.rigid_track_transfer::<c64>(w).unwrap().dofs;
        let c = v.contacts();
        let g = |i: usize, j: usize| h[[c[i].dof, j]] / c[j].stiffness;
        let scale = (0..c.len())
            .flat_map(|i| (0..c.len()).map(move |j| (i, j)))
            .fold(0.0f64, |m, (i, j)| m.max(g(i, j).norm()));
        for i in 0..c.len() {
            for j in 0..i {
                let e = (g(i, j) - g(j, i)).norm() / scale;
                prop_assert!(e < RECIPROCITY, "contacts {} {}: {:e}", i, j, e);
            }
        }
    }

    /// PEM on the rigid track = `(H* S_in Hᵀ)_rr` with `S_in[j,k] = e^{iω(t_j − t_k)} S̃`
    /// built here, for every output.
    #[test]
    fn rigid_track_pem_equals_direct(d in vehicle(), f in freq_hz(), speed in 5.0f64..120.0) {
        let v = &d.vehicle;
        let spectrum = railvib::irregularity::PaperComposite::new();
        let w = 2.0 * PI * f;
        let psd = v.rigid_track_psd::<c64>(&spectrum, speed, &[f]).unwrap();
        let s = railvib::irregularity::IrregularitySpectrum::temporal_psd(&spectrum, w, speed);
        let t: Vec<f64> = v.contacts().iter().map(|c| c.distance / speed).collect();
        let tr = v.rigid_track_transfer::<c64>(w).unwrap();
        let h = &tr.outputs;
        let phase = 4.0 * f64::EPSILON * w * t.iter().fold(0.0f64, |m, x| m.max(*x));
        for r in 0..h.nrows() {
            let mut direct = c64::new(0.0, 0.0);
            for j in 0..t.len() {
                for l in 0..t.len() {
                    direct += h[[r, j]].conj() * c64::from_polar(s, w * (t[j] - t[l])) * h[[r, l]];
                }
            }
            let sum: f64 = (0..t.len()).map(|j| terms(v, &tr, r, j)).sum();
            let scale = sum * sum * s;
            let e = (psd[r].values[0] - direct.re).abs() / scale - phase;
            prop_assert!(e < PEM_DIRECT, "output {}: {:e}", r, e);
        }
    }

    /// The static equilibrium on a rigid track under gravity carries the weight `g ιᵀ M ι`.
    #[test]
    fn static_loads_sum_to_the_weight(d in vehicle(), g in 1.0f64..20.0) {
        let v = &d.vehicle;
        let p = v.equilibrium_loads(g, &d.vertical).unwrap();
        let iota = ndarray::Array1::from(d.vertical.clone());
        let weight = g * iota.dot(&v.mass().dot(&iota));
        let sum: f64 = p.iter().sum();
        let scale: f64 = p.iter().map(|x| x.abs()).sum();
        prop_assert!((sum - weight).abs() <= WEIGHT * scale, "{} {}", sum, weight);
    }
}
