//! Scenario keys for vehicles as data (issue 28, fifth stage): `[vehicle] layout`, `[vehicle]
//! file` and `[train]`, run by `Scenario::run_vehicle` (what `railvib run` calls), against the
//! same model built in Rust and integrated directly; the paper's path unchanged; every other
//! command refusing the keys by name.

use railvib::c64;
use railvib::coupled::filon::{self, Accuracy, BandVariance, VehicleResponse};
use railvib::coupled::VehicleTrackModel;
use railvib::study::{Command, Scenario, Sweep};
use railvib::track::TrackParams;
use railvib::vehicle::layouts::{
    self, Coupler, ThreeAxleBogieParams, TrainCar, TwoAxleWagonParams,
};
use railvib::vehicle::LinearVehicle;
use railvib::Error;
use std::path::{Path, PathBuf};

// Tolerances of this file, each with its reason.
/// The scenario's σ against `variances_of` called here on the same model: the same quadrature
/// on the same transfers, converged in both (so the solve limit, the one thing that may differ,
/// does not act); equal to rounding, allowed 1e-12 relative.
const SAME_QUADRATURE: f64 = 1e-12;
/// psd.csv against `VehicleTrackModel::psd` per Hz: the same numbers written with `{:?}`
/// (shortest round trip) and read back; allowed 1e-12 relative.
const SAME_PSD: f64 = 1e-12;

/// A fresh folder for one test.
fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("railvib-vsc-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// A short band and grid, so that every run here is quick.
const ANALYSIS: &str = "[analysis]\nf_min_hz = 0.5\nf_max_hz = 100.0\npoints = 40\n";

fn scenario(dir: &Path, text: &str) -> railvib::Result<Scenario> {
    let p = dir.join("s.toml");
    std::fs::write(&p, text).unwrap();
    Scenario::from_file(&p)
}

fn key_of(e: &Error) -> String {
    match e {
        Error::Scenario { key, .. } => key.clone(),
        other => panic!("not a scenario error: {other}"),
    }
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / a.abs().max(b.abs()).max(f64::MIN_POSITIVE)
}

/// σ of every response of `v` on the scenario's symplectic track by `variances_of` directly:
/// the requests a run makes (module docs of `study::vehicle_data`; they shape the panels and
/// the refinement, so σ agrees to rounding only on the same list): every response over the
/// band, then per extra band, then the bounce output's 1/3-octave bands and its Wk-weighted
/// variance. Returns the σ of the first `(1 + bands) × responses` requests.
fn direct_sigmas(s: &Scenario, v: &LinearVehicle) -> Vec<f64> {
    let x = v.contact_positions(s.first_wheel_offset);
    let m = VehicleTrackModel::<c64>::symplectic(v, &TrackParams::default(), &x).unwrap();
    let w = v.wheels();
    let all: Vec<VehicleResponse> = (0..v.outputs().len())
        .map(VehicleResponse::Output)
        .chain((0..w).map(VehicleResponse::ContactForce))
        .chain((0..w).map(VehicleResponse::RailDisplacement))
        .collect();
    let (f0, f1) = (s.analysis.f_min_hz, s.analysis.f_max_hz);
    let mut req: Vec<BandVariance<VehicleResponse>> =
        all.iter().map(|&r| BandVariance::new(r, f0, f1)).collect();
    for &(lo, hi) in &s.analysis.bands {
        req.extend(all.iter().map(|&r| BandVariance::new(r, lo, hi)));
    }
    let n = req.len();
    let bounce = v
        .outputs()
        .iter()
        .position(|o| o.name.ends_with("car-body bounce acceleration"))
        .map(VehicleResponse::Output)
        .unwrap();
    for (_, lo, hi) in railvib::indices::third_octave_edges(f0.min(0.5), f1.clamp(30.0, 1000.0)) {
        let (lo, hi) = (lo.max(f0), hi.min(f1));
        if hi > lo {
            req.push(BandVariance::new(bounce, lo, hi));
        }
    }
    req.push(BandVariance::new(bounce, f0, f1).weighted(filon::Weight::Iso2631Wk));
    let acc = Accuracy {
        density: s.analysis.grid_density,
        tolerance: s.analysis.sigma_tolerance,
        max_solves: 1_000_000,
    };
    let spec = s.spectrum.as_dyn();
    let r = filon::variances_of(&m, spec.as_ref(), s.speed, &req, &acc, false).unwrap();
    assert!(r.converged);
    r.values[..n].iter().map(|x| x.sqrt()).collect()
}

/// The run written to `dir/out`: summary.json and psd.csv read back.
fn run_and_read(s: &Scenario, dir: &Path) -> (serde_json::Value, Vec<Vec<f64>>) {
    let r = s.run_vehicle::<c64>(false).unwrap();
    assert!(r.converged, "{:?}", r.warnings);
    let out = dir.join("out");
    r.write(&out).unwrap();
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    let csv = std::fs::read_to_string(out.join("psd.csv")).unwrap();
    let rows: Vec<Vec<f64>> = csv
        .lines()
        .skip(1)
        .map(|l| l.split(',').map(|x| x.parse().unwrap()).collect())
        .collect();
    (summary, rows)
}

/// summary.json's σ (keyed by name) and psd.csv's columns against the direct computation.
fn check_against_direct(s: &Scenario, v: &LinearVehicle, dir: &Path) {
    let (summary, rows) = run_and_read(s, dir);
    let names: Vec<String> = v
        .outputs()
        .iter()
        .map(|o| o.name.clone())
        .chain((1..=v.wheels()).map(|j| format!("contact {j} force")))
        .chain((1..=v.wheels()).map(|j| format!("rail displacement at contact {j}")))
        .collect();
    let direct = direct_sigmas(s, v);
    assert_eq!(summary["std"].as_object().unwrap().len(), names.len());
    for (n, d) in names.iter().zip(&direct) {
        let got = summary["std"][n]["sigma"].as_f64().unwrap();
        assert!(rel(got, *d) <= SAME_QUADRATURE, "{n}: {got} against {d}");
    }
    assert_eq!(summary["vehicle"]["dofs"], v.dofs());
    assert_eq!(summary["vehicle"]["contacts"], v.wheels());
    let x = v.contact_positions(s.first_wheel_offset);
    let m = VehicleTrackModel::<c64>::symplectic(v, &TrackParams::default(), &x).unwrap();
    let spec = s.spectrum.as_dyn();
    let psds = m.psd(spec.as_ref(), s.speed, &s.grid()).unwrap();
    assert_eq!(rows.len(), s.grid().len());
    for (j, p) in psds.iter().enumerate() {
        for (row, want) in rows.iter().zip(p.per_hz()) {
            assert!(
                rel(row[j + 1], want) <= SAME_PSD,
                "column {j}: {} against {want}",
                row[j + 1]
            );
        }
    }
}

#[test]
fn layout_paper_is_the_default_scenario_bit_for_bit() {
    let d = tmp("paper");
    let plain = scenario(
        &d,
        &format!("[vehicle]\ncar_body_mass = 34000.0\n{ANALYSIS}"),
    )
    .unwrap();
    let paper = scenario(
        &d,
        &format!("[vehicle]\nlayout = \"paper\"\ncar_body_mass = 34000.0\n{ANALYSIS}"),
    )
    .unwrap();
    assert!(paper.vehicle_data.is_none());
    assert_eq!(plain.vehicle, paper.vehicle);
    let (a, b) = (
        plain.run::<c64>(false, &|_, _| {}).unwrap(),
        paper.run::<c64>(false, &|_, _| {}).unwrap(),
    );
    assert_eq!(a.integrals, b.integrals);
    for (p, q) in a.psds.iter().zip(&b.psds) {
        assert_eq!(p.values, q.values);
    }
}

#[test]
fn a_two_axle_wagon_scenario_is_its_model_integrated_directly() {
    let d = tmp("wagon");
    let s = scenario(
        &d,
        &format!("[vehicle]\nlayout = \"two-axle-wagon\"\nbody_mass = 30000.0\n{ANALYSIS}"),
    )
    .unwrap();
    let p = TwoAxleWagonParams {
        body_mass: 30000.0,
        ..TwoAxleWagonParams::default()
    };
    let v = layouts::two_axle_wagon(&p).unwrap();
    check_against_direct(&s, &v, &d);
    // the wagon names its car-body bounce acceleration: its ride indices are computed
    let (summary, _) = run_and_read(&s, &d);
    assert_eq!(summary["ride"]["output"], "car-body bounce acceleration");
    assert!(summary["ride"]["sperling_wz_vertical"].as_f64().unwrap() > 0.0);
}

#[test]
fn a_three_axle_bogie_scenario_is_its_model_integrated_directly() {
    let d = tmp("bogies");
    let s = scenario(
        &d,
        &format!("[vehicle]\nlayout = \"three-axle-bogies\"\naxle_spacing = 1.8\n{ANALYSIS}bands = [[1.0, 20.0]]\n"),
    )
    .unwrap();
    let p = ThreeAxleBogieParams {
        axle_spacing: 1.8,
        ..ThreeAxleBogieParams::default()
    };
    let v = layouts::three_axle_bogies(&p).unwrap();
    check_against_direct(&s, &v, &d);
    let (summary, _) = run_and_read(&s, &d);
    let direct = direct_sigmas(&s, &v);
    // the band's σ follow the whole band's in the request list
    let responses = v.outputs().len() + 2 * v.wheels();
    let got = summary["bands"][0]["std"]["car-body bounce acceleration"]["sigma"]
        .as_f64()
        .unwrap();
    let want = direct[responses];
    assert!(rel(got, want) <= SAME_QUADRATURE, "{got} against {want}");
}

/// `v` in the `vehicle::spec` format, every number with `{:?}` (exact).
fn spec_toml(v: &LinearVehicle) -> String {
    let mat = |a: &ndarray::Array2<f64>| {
        let rows: Vec<String> = a
            .rows()
            .into_iter()
            .map(|r| {
                format!(
                    "[{}]",
                    r.iter()
                        .map(|x| format!("{x:?}"))
                        .collect::<Vec<_>>()
                        .join(", ")
                )
            })
            .collect();
        format!("[{}]", rows.join(", "))
    };
    let mut s = format!(
        "mass = {}\ndamping = {}\nstiffness = {}\n",
        mat(v.mass()),
        mat(v.damping()),
        mat(v.stiffness())
    );
    for c in v.contacts() {
        s += &format!(
            "[[contacts]]\ndof = {}\ndistance = {:?}\nstiffness = {:?}\n",
            c.dof, c.distance, c.stiffness
        );
    }
    s += "[[outputs]]\nname = \"car-body bounce acceleration\"\ndofs = [{ dof = 0, coefficient = 1.0 }]\nquantity = \"acceleration\"\n";
    s += "[[outputs]]\nname = \"car-body pitch acceleration\"\ndofs = [{ dof = 1, coefficient = 1.0 }]\nquantity = \"acceleration\"\nunit = \"rad/s^2\"\n";
    s += "[[outputs]]\nname = \"wheel-1 wheel-rail force per wheel\"\ncontact = 0\nscale = 0.5\n";
    s += "[[outputs]]\nname = \"wheel-2 wheel-rail force per wheel\"\ncontact = 1\nscale = 0.5\n";
    s += "[static_loads]\ngravity = 9.81\nvertical = [1.0, 0.0, 1.0, 1.0]\n";
    s
}

#[test]
fn a_vehicle_file_is_the_same_layout_built_in_rust() {
    let d = tmp("file");
    let v = layouts::two_axle_wagon(&TwoAxleWagonParams::default()).unwrap();
    std::fs::write(d.join("my_wagon.toml"), spec_toml(&v)).unwrap();
    let s = scenario(
        &d,
        &format!("[vehicle]\nfile = \"my_wagon.toml\"\n{ANALYSIS}"),
    )
    .unwrap();
    check_against_direct(&s, &v, &d);
    let by_layout = scenario(
        &d,
        &format!("[vehicle]\nlayout = \"two-axle-wagon\"\n{ANALYSIS}"),
    )
    .unwrap();
    let (a, b) = (
        s.run_vehicle::<c64>(false).unwrap(),
        by_layout.run_vehicle::<c64>(false).unwrap(),
    );
    for ((x, _), (y, _)) in a.std.iter().zip(&b.std) {
        assert!(rel(*x, *y) <= SAME_QUADRATURE, "{x} against {y}");
    }
}

#[test]
fn a_two_car_train_scenario_is_the_train_built_with_layouts_train() {
    let d = tmp("train");
    let s = scenario(
        &d,
        &format!(
            "[[train.vehicles]]\nlayout = \"two-axle-wagon\"\n\n[[train.vehicles]]\nlayout = \"two-axle-wagon\"\nbody_mass = 20000.0\noffset_m = 14.0\n\n[train.coupler]\nstiffness = 1.0e6\ndamping = 1.0e4\n{ANALYSIS}"
        ),
    )
    .unwrap();
    let car = |m: f64, offset: f64| TrainCar {
        vehicle: layouts::two_axle_wagon(&TwoAxleWagonParams {
            body_mass: m,
            ..TwoAxleWagonParams::default()
        })
        .unwrap(),
        offset,
    };
    let v = layouts::train(
        &[car(33.6e3, 0.0), car(20000.0, 14.0)],
        Some(Coupler {
            stiffness: 1e6,
            damping: 1e4,
        }),
    )
    .unwrap();
    check_against_direct(&s, &v, &d);
    let (summary, _) = run_and_read(&s, &d);
    assert_eq!(
        summary["ride"]["output"],
        "car 1: car-body bounce acceleration"
    );
}

fn refused(dir: &Path, text: &str) -> String {
    key_of(&scenario(dir, text).unwrap_err())
}

#[test]
fn bad_vehicle_keys_are_refused_by_name() {
    let d = tmp("refusals");
    assert_eq!(
        refused(&d, "[vehicle]\nlayout = \"monorail\"\n"),
        "vehicle.layout"
    );
    assert_eq!(
        refused(
            &d,
            "[vehicle]\nlayout = \"two-axle-wagon\"\nbogie_mass = 3000.0\n"
        ),
        "vehicle.bogie_mass"
    );
    assert_eq!(
        refused(
            &d,
            "[vehicle]\nlayout = \"two-axle-wagon\"\nbody_mass = -1.0\n"
        ),
        "vehicle.body_mass"
    );
    assert_eq!(
        refused(&d, "[vehicle]\nlayout = \"two-axle-wagon\"\n[[train.vehicles]]\nlayout = \"two-axle-wagon\"\n"),
        "train"
    );
    assert_eq!(
        refused(&d, "[vehicle]\nfile = \"missing.toml\"\n"),
        "vehicle.file"
    );
    std::fs::write(d.join("big.toml"), vec![b'#'; (1 << 20) + 1]).unwrap();
    let e = scenario(&d, "[vehicle]\nfile = \"big.toml\"\n").unwrap_err();
    assert_eq!(key_of(&e), "vehicle.file");
    assert!(e.to_string().contains("big.toml"), "{e}");
    assert_eq!(
        refused(&d, "[[train.vehicles]]\nlayout = \"two-axle-wagon\"\n[[train.vehicles]]\nlayout = \"two-axle-wagon\"\n"),
        "train.vehicles[2].offset_m"
    );
    assert_eq!(
        refused(
            &d,
            "[[train.vehicles]]\nlayout = \"two-axle-wagon\"\n[train.coupler]\nstiffness = 1.0\n"
        ),
        "train.coupler.damping"
    );
}

#[test]
fn other_commands_refuse_a_vehicle_given_as_data_by_name() {
    let d = tmp("commands");
    let s = scenario(
        &d,
        "[vehicle]\nlayout = \"two-axle-wagon\"\n[track]\ndamping = \"viscous\"\n",
    )
    .unwrap();
    let e = s.track_tables::<c64>().unwrap_err();
    assert!(key_of(&e).starts_with("vehicle."), "{e}");
    let e = s.simulate(false, &|_, _| {}).unwrap_err();
    assert!(key_of(&e).starts_with("vehicle."), "{e}");
    assert!(e.to_string().contains("simulate"), "{e}");
    let e = Sweep::new(&s, &["excitation.speed_kmh=50,100".to_string()]).unwrap_err();
    assert_eq!(key_of(&e), "vehicle.layout");
    let e = s.run::<c64>(false, &|_, _| {}).unwrap_err();
    assert_eq!(key_of(&e), "vehicle.layout");
    let t = scenario(&d, "[[train.vehicles]]\nlayout = \"two-axle-wagon\"\n").unwrap();
    assert!(t.refuse_unused(Command::Simulate).is_err());
    assert_eq!(
        key_of(&t.refuse_unused(Command::Profile).unwrap_err()),
        "train.vehicles"
    );
    let e = Sweep::new(&t, &["excitation.speed_kmh=50,100".to_string()]).unwrap_err();
    assert_eq!(key_of(&e), "train.vehicles");
    // the paper's layout is the paper's vehicle: every command that reads [vehicle] takes it
    let p = scenario(&d, "[vehicle]\nlayout = \"paper\"\n").unwrap();
    assert!(p.refuse_unused(Command::Simulate).is_ok());
    assert!(p.refuse_unused(Command::Sweep).is_ok());
}

#[test]
fn an_over_budget_train_is_refused_by_its_key() {
    let d = tmp("budget");
    let mut text = String::new();
    for k in 0..8 {
        text += &format!(
            "[[train.vehicles]]\nlayout = \"three-axle-bogies\"\noffset_m = {}\n",
            25.0 * k as f64
        );
    }
    // 48 contacts over 0.5-1000 Hz: about 9 ms a solve, thousands of solves
    let e = scenario(&d, &text).unwrap_err();
    assert_eq!(key_of(&e), "train.vehicles", "{e}");
    assert!(e.to_string().contains("48 contacts"), "{e}");
    // the same train over a narrow band fits
    scenario(
        &d,
        &format!("{text}[analysis]\nf_min_hz = 1.0\nf_max_hz = 2.0\npoints = 10\n"),
    )
    .unwrap();
}

#[cfg(feature = "cli")]
#[test]
fn railvib_run_writes_a_wagon_s_summary_and_psd_and_simulate_refuses_it() {
    let d = tmp("cli");
    let file = d.join("wagon.toml");
    std::fs::write(
        &file,
        format!("[vehicle]\nlayout = \"two-axle-wagon\"\n{ANALYSIS}"),
    )
    .unwrap();
    let bin = env!("CARGO_BIN_EXE_railvib");
    let out = std::process::Command::new(bin)
        .arg("run")
        .arg(&file)
        .arg("--out")
        .arg(d.join("out"))
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(d.join("out/summary.json")).unwrap())
            .unwrap();
    let s = Scenario::from_file(&file).unwrap();
    let r = s.run_vehicle::<c64>(false).unwrap();
    let want = r.sigma("contact 1 force").unwrap();
    let got = summary["std"]["contact 1 force"]["sigma"].as_f64().unwrap();
    assert!(rel(got, want) <= SAME_QUADRATURE, "{got} against {want}");
    let header = std::fs::read_to_string(d.join("out/psd.csv")).unwrap();
    let header = header.lines().next().unwrap().to_string();
    assert!(
        header.starts_with("f_hz,car_body_bounce_acceleration_psd_"),
        "{header}"
    );
    assert_eq!(header.split(',').count(), 1 + 4 + 2 + 2);
    let out = std::process::Command::new(bin)
        .arg("simulate")
        .arg(&file)
        .arg("--out")
        .arg(d.join("sim"))
        .output()
        .unwrap();
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("vehicle.layout") && err.contains("simulate"),
        "{err}"
    );
}
