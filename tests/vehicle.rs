//! The vehicle model and the linearised contact spring.
use crate::common;
use common::rel;
use ndarray_linalg::{Eigh, UPLO};
use railvib::vehicle::{Vehicle, VehicleParams};
use railvib::Error;
use std::f64::consts::PI;

#[test]
fn contact_spring_gives_the_papers_201_hz() {
    let v = Vehicle::new(&VehicleParams::default()).unwrap();
    let p = VehicleParams::default();
    // P0 = (34000 + 6000 + 5600) 9.81 / 8 = 55 917 N; k_h = 3 P0^{1/3}/G
    assert!(rel(p.static_wheel_load(), 45600.0 * 9.81 / 8.0) < 1e-14);
    let kh = 3.0 * (45600.0f64 * 9.81 / 8.0).cbrt() / 5.135e-8;
    assert!(rel(v.contact_stiffness(), kh) < 1e-14);
    let f = (kh / 1400.0).sqrt() / (2.0 * PI);
    assert!((f - 201.0).abs() < 0.5, "{f}");
}

#[test]
fn matrices_are_symmetric_with_rigid_body_modes() {
    let v = Vehicle::new(&VehicleParams::default()).unwrap();
    let (k, c) = (v.stiffness(), v.damping());
    for i in 0..10 {
        for j in 0..10 {
            assert!((k[[i, j]] - k[[j, i]]).abs() <= 1e-9 * k[[i, i]].abs().max(1.0));
            assert!((c[[i, j]] - c[[j, i]]).abs() <= 1e-9 * c[[i, i]].abs().max(1.0));
        }
    }
    // Free vehicle: rigid bounce and rigid pitch store no energy.
    let p = VehicleParams::default();
    let (lc, lt) = (p.half_bogie_spacing, p.half_wheelbase);
    let bounce = [1.0, 0.0, 1.0, 0.0, 1.0, 0.0, 1.0, 1.0, 1.0, 1.0];
    let pitch = [
        0.0,
        1.0,
        lc,
        1.0,
        -lc,
        1.0,
        lc + lt,
        lc - lt,
        -lc + lt,
        -lc - lt,
    ];
    for mode in [bounce, pitch] {
        for i in 0..10 {
            let r: f64 = (0..10).map(|j| k[[i, j]] * mode[j]).sum();
            assert!(r.abs() < 1e-6 * 1e6, "row {i}: {r}");
        }
    }
}

/// Undamped body modes with the wheelsets held fixed: the generalised eigenproblem of the
/// 6 upper dofs against the hand calculation: with the bogie masses neglected, bounce ≈ √(2 k_eq / M_c)/2π with k_eq = (1/k_c + 1/(2k_t))⁻¹, 0.935 Hz,
/// pitch ≈ √(2 k_eq l_c² / J_c)/2π, 1.028 Hz; the bogie masses lower both a little.
#[test]
fn body_modes() {
    let v = Vehicle::new(&VehicleParams::default()).unwrap();
    let k = v.stiffness().slice(ndarray::s![..6, ..6]).to_owned();
    let m = v.mass().slice(ndarray::s![..6, ..6]).to_owned();
    // symmetric reduction with M^{-1/2}
    let mut a = k.clone();
    for i in 0..6 {
        for j in 0..6 {
            a[[i, j]] /= (m[[i, i]] * m[[j, j]]).sqrt();
        }
    }
    let (ev, vecs) = a.eigh(UPLO::Lower).unwrap();
    let freqs: Vec<f64> = ev.iter().map(|l| l.sqrt() / (2.0 * PI)).collect();
    // the two lowest modes are the body's; classify by which body dof dominates
    let bounce = (0..6)
        .find(|&c| {
            vecs[[0, c]].abs() > 0.9 * vecs.column(c).iter().map(|x| x.abs()).fold(0.0, f64::max)
        })
        .unwrap();
    let pitch = (0..6)
        .find(|&c| {
            vecs[[1, c]].abs() > 0.9 * vecs.column(c).iter().map(|x| x.abs()).fold(0.0, f64::max)
        })
        .unwrap();
    // the two frequencies themselves (0.929, 1.020 Hz) are pinned in `regression.rs`
    let keq: f64 = 1.0 / (1.0 / 800e3 + 1.0 / 2.2e6);
    let hand = (2.0 * keq / 34e3).sqrt() / (2.0 * PI);
    assert!(
        freqs[bounce] < hand && freqs[bounce] > 0.98 * hand,
        "{hand}"
    );
    let hand_pitch = (2.0 * keq * 81.0 / 2.277e6).sqrt() / (2.0 * PI);
    assert!(
        freqs[pitch] < hand_pitch && freqs[pitch] > 0.98 * hand_pitch,
        "{hand_pitch}"
    );
}

#[test]
fn vehicle_parameters_are_validated() {
    let b = VehicleParams::default();
    let cases = [
        (
            "car_body_mass",
            VehicleParams {
                car_body_mass: 0.0,
                ..b
            },
        ),
        (
            "car_body_pitch_inertia",
            VehicleParams {
                car_body_pitch_inertia: -1.0,
                ..b
            },
        ),
        (
            "bogie_mass",
            VehicleParams {
                bogie_mass: f64::NAN,
                ..b
            },
        ),
        (
            "bogie_pitch_inertia",
            VehicleParams {
                bogie_pitch_inertia: 0.0,
                ..b
            },
        ),
        (
            "wheelset_mass",
            VehicleParams {
                wheelset_mass: f64::INFINITY,
                ..b
            },
        ),
        (
            "secondary_stiffness",
            VehicleParams {
                secondary_stiffness: 0.0,
                ..b
            },
        ),
        (
            "secondary_damping",
            VehicleParams {
                secondary_damping: -1.0,
                ..b
            },
        ),
        (
            "primary_stiffness",
            VehicleParams {
                primary_stiffness: -5.0,
                ..b
            },
        ),
        (
            "primary_damping",
            VehicleParams {
                primary_damping: f64::NAN,
                ..b
            },
        ),
        (
            "half_bogie_spacing",
            VehicleParams {
                half_bogie_spacing: 1.0,
                ..b
            },
        ),
        (
            "half_wheelbase",
            VehicleParams {
                half_wheelbase: 0.0,
                ..b
            },
        ),
        (
            "contact_constant",
            VehicleParams {
                contact_constant: 0.0,
                ..b
            },
        ),
    ];
    for (name, p) in cases {
        match Vehicle::new(&p) {
            Err(Error::InvalidParameter { name: n, value, .. }) => {
                assert_eq!(n, name);
                let msg = Vehicle::new(&p).unwrap_err().to_string();
                assert!(
                    msg.contains(name) && msg.contains(&format!("{value}")),
                    "{msg}"
                );
            }
            other => panic!("{name}: {other:?}"),
        }
    }
}

/// The library's M_v, C_v, K_v and K_v^d(ω) (eq. 17) against the matrices written entry by entry
/// from the suspension's potential energy in `common::independent` (which shares no code with
/// `railvib::vehicle`), for the default vehicle and two others. Both are sums of a few products:
/// 1e-13 relative to the largest entry.
#[test]
fn matrices_match_an_independent_assembly() {
    use common::independent::Veh;
    let d = VehicleParams::default();
    let others = [
        d,
        VehicleParams {
            half_bogie_spacing: 6.3,
            half_wheelbase: 1.45,
            secondary_damping: 0.0,
            bogie_pitch_inertia: 1900.0,
            ..d
        },
        VehicleParams {
            car_body_mass: 51_000.0,
            primary_stiffness: 1.7e6,
            primary_damping: 30e3,
            contact_constant: 4.1e-8,
            gravity: 9.80665,
            ..d
        },
    ];
    for p in others {
        let v = Vehicle::new(&p).unwrap();
        let ind = Veh::from(&p);
        let (k, c, m) = (
            ind.suspension(ind.kc, ind.kt),
            ind.suspension(ind.cc, ind.ct),
            ind.mass(),
        );
        let kmax = k.iter().flatten().fold(0.0f64, |a, b| a.max(b.abs()));
        let cmax = c
            .iter()
            .flatten()
            .fold(0.0f64, |a, b| a.max(b.abs()))
            .max(1.0);
        for i in 0..10 {
            for j in 0..10 {
                assert!(
                    (v.stiffness()[[i, j]] - k[i][j]).abs() <= 1e-13 * kmax,
                    "K ({i},{j})"
                );
                assert!(
                    (v.damping()[[i, j]] - c[i][j]).abs() <= 1e-13 * cmax,
                    "C ({i},{j})"
                );
                let mij = if i == j { m[i] } else { 0.0 };
                assert!(
                    (v.mass()[[i, j]] - mij).abs() <= 1e-13 * mij.abs().max(1.0),
                    "M ({i},{j})"
                );
            }
        }
        assert!(rel(v.contact_stiffness(), ind.kh()) < 1e-14);
        let w = 2.0 * PI * 7.3;
        let kd = v.dynamic_stiffness::<railvib::c64>(w);
        for i in 0..10 {
            for j in 0..10 {
                let mij = if i == j { m[i] } else { 0.0 };
                let e = railvib::c64::new(k[i][j] - w * w * mij, w * c[i][j]);
                assert!(
                    (kd[[i, j]] - e).norm() <= 1e-13 * kmax.max(w * w * m[1]),
                    "K^d ({i},{j})"
                );
            }
        }
    }
}

/// Fields valid one by one whose combination is not representable are refused by name: a
/// vehicle whose length 2 (l_c + l_t) overflows, and a contact stiffness k_h = 3 P0^{1/3}/G that
/// is infinite or zero — with the cases at the edges where a misplaced operator would pass them.
#[test]
fn unrepresentable_vehicles_are_refused_by_name() {
    let b = VehicleParams::default();
    let long = [
        (1e308, 1.0),
        (1.5e308, 1e308),
        (1e308, 1e-300),
        (5e307, 4e307),
    ];
    for (lc, lt) in long {
        let p = VehicleParams {
            half_bogie_spacing: lc,
            half_wheelbase: lt,
            ..b
        };
        match Vehicle::new(&p) {
            Err(Error::InvalidParameter { name, .. }) => assert_eq!(name, "half_bogie_spacing"),
            other => panic!("l_c = {lc}, l_t = {lt}: {other:?}"),
        }
    }
    // 2 (l_c + l_t) just below the largest double is fine
    let p = VehicleParams {
        half_bogie_spacing: 4e307,
        half_wheelbase: 4e307 * 0.999,
        ..b
    };
    assert!(p.validate().is_ok());
    let infinite_kh = VehicleParams {
        contact_constant: 5e-324,
        ..b
    };
    let zero_kh = VehicleParams {
        car_body_mass: 5e-324,
        bogie_mass: 5e-324,
        wheelset_mass: 5e-324,
        gravity: 5e-324,
        ..b
    };
    for p in [infinite_kh, zero_kh] {
        match Vehicle::new(&p) {
            Err(Error::InvalidParameter { name, .. }) => assert_eq!(name, "contact_constant"),
            other => panic!("k_h = {}: {other:?}", p.contact_stiffness()),
        }
    }
}
