//! Lost digits detected ([`railvib::coupled::digits`]): a combination of in-range fields whose
//! solve keeps no digit is refused by name when the scenario is read, and what is accepted is
//! right: the vehicle with a huge primary damping against the vehicle with its primary
//! suspension rigid, assembled here.
use ndarray::Array2;
use ndarray_linalg::Inverse;
use railvib::coupled::digits;
use railvib::study::scenario::Scenario;
use railvib::track::TrackParams;
use railvib::vehicle::{Vehicle, VehicleParams, VEHICLE_DOFS, WHEEL_DOF0};
use railvib::{c32, c64, Error};
use std::path::Path;

fn parse(text: &str) -> railvib::Result<Scenario> {
    Scenario::from_toml_str(text, "d.toml", Path::new("."))
}

/// The wheel-force block (`[wheel][input]`) of the transfer of the vehicle with its primary
/// suspension rigid on the rail receptance `g`: each wheelset moves with its bogie's point
/// above it, `u = T q` (`q`: the 6 body and bogie dofs), the constraint read off the primary
/// spring's row of `K_v` (`u_w = −Σ_r K[w][r] q_r / K[w][w]`), so the primary spring and
/// damper carry no strain; then `(G + T_w D₆⁻¹ T_wᵀ + I/k_h) f = r`.
fn rigid_primary_forces(v: &Vehicle, g: &Array2<c64>, omega: f64) -> Array2<c64> {
    let k = v.stiffness();
    let mut t = Array2::<f64>::zeros((VEHICLE_DOFS, WHEEL_DOF0));
    for r in 0..WHEEL_DOF0 {
        t[[r, r]] = 1.0;
    }
    for w in WHEEL_DOF0..VEHICLE_DOFS {
        for r in 0..WHEEL_DOF0 {
            t[[w, r]] = -k[[w, r]] / k[[w, w]];
        }
    }
    let tc = t.mapv(|x| c64::new(x, 0.0));
    let d10: Array2<c64> = v.dynamic_stiffness::<c64>(omega);
    let d6 = tc.t().dot(&d10).dot(&tc);
    let tw = tc.slice(ndarray::s![WHEEL_DOF0.., ..]).to_owned();
    let hww = tw.dot(&d6.inv().unwrap()).dot(&tw.t());
    let mut a = g + &hww;
    for i in 0..4 {
        a[[i, i]] += c64::new(1.0 / v.contact_stiffness(), 0.0);
    }
    a.inv().unwrap()
}

/// primary_damping 1e12 … 1e200: each computed right or refused naming the key, never an I/O
/// message. 1e12 is computed and matches the rigid primary suspension; from 1e18 the scaled
/// condition number of the vehicle's dynamic stiffness is above 4.5e9 (measured 7.9e14 at
/// 0.5 Hz for 1e18) and the scenario is refused. Tolerance 1e-4 on the wheel-force block: the
/// 1e12 vehicle differs from the rigid one by `|ω² M_w| / |ω c_p|` ≤ 1e-5 at 1 kHz, and its
/// solve's rounding is κ ε ≈ 2e-7.
#[test]
fn huge_primary_damping_is_computed_right_or_refused_by_name() {
    for value in [1e12, 1e18, 1e22, 1e25, 1e150, 1e200] {
        let text = format!("[vehicle]\nprimary_damping = {value:e}\n");
        match parse(&text) {
            Ok(sc) => {
                assert!(value <= 1e12, "{value:e} accepted");
                let m = sc.model::<c64>().unwrap();
                for f in [0.5, 5.0, 50.0, 500.0, 1000.0] {
                    let omega = 2.0 * std::f64::consts::PI * f;
                    let h = m.transfer(omega).unwrap().h;
                    let g = m.rail_receptance(omega).unwrap();
                    let want = rigid_primary_forces(m.vehicle(), &g, omega);
                    let scale = want.iter().map(|z| z.norm()).fold(0.0, f64::max);
                    for i in 0..4 {
                        for j in 0..4 {
                            let got = h[[VEHICLE_DOFS + i, j]];
                            let err = (got - want[[i, j]]).norm() / scale;
                            assert!(err < 1e-4, "{value:e} at {f} Hz [{i}][{j}]: {err:.2e}");
                        }
                    }
                }
            }
            Err(Error::Scenario { key, reason, .. }) => {
                assert!(value >= 1e18, "{value:e} refused: {reason}");
                assert_eq!(key, "vehicle.primary_damping", "{reason}");
                assert!(
                    reason.starts_with(&format!("{value:e} is not allowed")),
                    "{reason}"
                );
            }
            Err(other) => panic!("{value:e}: {other}"),
        }
    }
}

/// A huge railpad stiffness: refused by name once the pad's condensation loses more than
/// 4.5e9 (1e20: 1.5e11 measured; 1e30, 1e308); 1e15 is accepted and is the rigid-pad limit
/// that 1e14 approaches (the wheel forces agree to 1e-4: the pad's compliance 1e-14 m/N
/// beside the rail's 1e-9).
#[test]
fn huge_railpad_stiffness_is_refused_by_name() {
    for value in [1e20, 1e30, 1e308] {
        match parse(&format!("[track]\nrailpad_stiffness = {value:e}\n")) {
            Err(Error::Scenario { key, reason, .. }) => {
                assert_eq!(key, "track.railpad_stiffness", "{reason}");
                assert!(
                    reason.starts_with(&format!("{value:e} is not allowed")),
                    "{reason}"
                );
            }
            other => panic!("{value:e}: {other:?}"),
        }
    }
    let forces = |kp: f64| {
        let sc = parse(&format!("[track]\nrailpad_stiffness = {kp:e}\n")).unwrap();
        let m = sc.model::<c64>().unwrap();
        [0.5, 50.0, 1000.0].map(|f| m.transfer(2.0 * std::f64::consts::PI * f).unwrap().h)
    };
    let (a, b) = (forces(1e15), forces(1e14));
    for (ha, hb) in a.iter().zip(&b) {
        let scale = ha.iter().map(|z| z.norm()).fold(0.0, f64::max);
        for i in VEHICLE_DOFS..VEHICLE_DOFS + 4 {
            for j in 0..4 {
                assert!((ha[[i, j]] - hb[[i, j]]).norm() / scale < 1e-4);
            }
        }
    }
}

/// A tiny car-body mass: its row is then the secondary springs' (a massless body), which
/// keeps its digits; accepted and finite, or refused naming it.
#[test]
fn tiny_car_body_mass_is_computed_or_refused_by_name() {
    for value in [1e-3, 1e-30, 1e-300] {
        match parse(&format!("[vehicle]\ncar_body_mass = {value:e}\n")) {
            Ok(sc) => {
                let m = sc.model::<c64>().unwrap();
                let h = m.transfer(2.0 * std::f64::consts::PI * 5.0).unwrap().h;
                assert!(h.iter().all(|z| z.re.is_finite() && z.im.is_finite()));
            }
            Err(Error::Scenario { key, .. }) => assert!(key.starts_with("vehicle.car_body")),
            Err(other) => panic!("{value:e}: {other}"),
        }
    }
}

/// The thresholds per scalar type: c64 accepts what c32 refuses (primary_damping 1e9: κ ≈
/// 7.9e5 at 0.5 Hz, above c32's 8.4e4 and below c64's 4.5e9), and the paper's vehicle and
/// track measure below 1e3 on 0.5–1000 Hz, so that c32 takes them.
#[test]
fn thresholds_per_scalar_type() {
    let sc = parse("[vehicle]\nprimary_damping = 1e9\n").unwrap();
    assert!(sc.model::<c64>().is_ok());
    match sc.model::<c32>() {
        Err(Error::Scenario { key, .. }) => assert_eq!(key, "vehicle.primary_damping"),
        other => panic!("{:?}", other.map(|_| ())),
    }
    assert!((digits::tolerance::<c64>() / 1e-6 - 1.0).abs() < 1e-12);
    assert!((digits::tolerance::<c32>() / 1e-2 - 1.0).abs() < 1e-12);
    let v = Vehicle::new(&VehicleParams::default()).unwrap();
    let t = TrackParams::default();
    for f in railvib::stats::log_grid(0.5, 1000.0, 50) {
        let omega = 2.0 * std::f64::consts::PI * f;
        let kv = digits::vehicle_condition(&v, omega);
        let ks = digits::support_cancellation(&t, omega);
        assert!(kv < 1e3 && ks < 1e3, "{f} Hz: {kv:.2e}, {ks:.2e}");
    }
    assert!(Scenario::paper().model::<c32>().is_ok());
}
