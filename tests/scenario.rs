//! Scenario files: defaults, parsing, errors with file/key/line, sweeps' `with`, grids, outputs,
//! parallel = serial bit for bit.
use crate::common;
use railvib::coupled::TrackModel;
use railvib::study::scenario::{Scenario, Spectrum};
use railvib::track::TrackParams;
use railvib::vehicle::VehicleParams;
use railvib::{c64, Error};
use std::path::Path;

fn parse(text: &str) -> railvib::Result<Scenario> {
    Scenario::from_toml_str(text, "test.toml", Path::new("."))
}

#[test]
fn empty_file_is_the_paper() {
    let s = parse("").unwrap();
    assert_eq!(s.vehicle, VehicleParams::default());
    assert_eq!(s.track, TrackParams::default());
    assert!((s.first_wheel_offset - 0.27).abs() < 1e-15);
    assert!((s.speed - 100.0 / 3.6).abs() < 1e-12);
    assert_eq!(s.spectrum, Spectrum::Paper);
    assert_eq!(s.analysis.model, TrackModel::Symplectic);
    assert_eq!((s.analysis.f_min_hz, s.analysis.f_max_hz), (0.5, 1000.0));
}

/// The module doc's complete example parses to the defaults (it lists every key at its default).
#[test]
fn documented_example_parses() {
    let doc = include_str!("../src/study/scenario.rs");
    let start = doc.find("//! ```toml").unwrap();
    let end = start + doc[start..].find("//! ```\n").unwrap();
    let text: String = doc[start..end]
        .lines()
        .skip(1)
        .map(|l| {
            l.strip_prefix("//!")
                .unwrap_or(l)
                .strip_prefix(' ')
                .unwrap_or("")
        })
        .collect::<Vec<_>>()
        .join("\n");
    let s = parse(&text).unwrap();
    assert_eq!(s.vehicle, VehicleParams::default());
    assert_eq!(s.track, TrackParams::default());
    assert_eq!(s.analysis.bands, vec![(0.5, 20.0), (20.0, 1000.0)]);
}

#[test]
fn errors_name_file_key_and_line() {
    let e = parse("[track]\nsleeper_spacing = 0.6\nrailpad_stifness = 1e8\n").unwrap_err();
    match &e {
        Error::Scenario {
            file, key, line, ..
        } => {
            assert_eq!(file, "test.toml");
            assert_eq!(key, "track.railpad_stifness");
            assert_eq!(*line, Some(3));
        }
        other => panic!("{other:?}"),
    }
    let msg = e.to_string();
    assert!(
        msg.starts_with("test.toml:3: `track.railpad_stifness`"),
        "{msg}"
    );
    let cases = [
        (
            "[track]\nloss_angle = 0.2\nsleeper_spacing = -0.5\n",
            "track.sleeper_spacing",
            Some(3),
        ),
        ("[track]\nloss_angle = 1.7\n", "track.loss_angle", Some(2)),
        (
            "[track]\nelements_per_span = 0\n",
            "track.elements_per_span",
            Some(2),
        ),
        (
            "[track]\nfirst_wheel_offset = 0.6\n",
            "track.first_wheel_offset",
            Some(2),
        ),
        (
            "[vehicle]\nbogie_mass = \"heavy\"\n",
            "vehicle.bogie_mass",
            Some(2),
        ),
        (
            "[vehicle]\nhalf_wheelbase = 10.0\n",
            "vehicle.half_bogie_spacing",
            None,
        ),
        (
            "[excitation]\nspeed_kmh = 0\n",
            "excitation.speed_kmh",
            Some(2),
        ),
        (
            "[excitation]\nspeed_kmh = 10\nspeed_m_s = 3\n",
            "excitation.speed_m_s",
            Some(3),
        ),
        (
            "[excitation]\nspectrum = \"fra-9\"\n",
            "excitation.spectrum",
            Some(2),
        ),
        ("[analysis]\nf_min_hz = 0\n", "analysis.f_min_hz", Some(2)),
        (
            "[analysis]\nf_min_hz = 10\nf_max_hz = 5\n",
            "analysis.f_max_hz",
            Some(3),
        ),
        ("[analysis]\nmodel = \"beam\"\n", "analysis.model", Some(2)),
        ("[analysis]\npoints = 1\n", "analysis.points", Some(2)),
        (
            "[analysis]\nspacing = \"cubic\"\n",
            "analysis.spacing",
            Some(2),
        ),
        (
            "[analysis]\nbands = [[5.0, 1.0]]\n",
            "analysis.bands",
            Some(2),
        ),
        ("[tracks]\nx = 1\n", "tracks", Some(1)),
    ];
    for (text, key, line) in cases {
        match parse(text) {
            Err(Error::Scenario {
                key: k, line: l, ..
            }) => {
                assert_eq!(k, key, "{text}");
                if line.is_some() {
                    assert_eq!(l, line, "{text}");
                }
            }
            other => panic!("{text}: {other:?}"),
        }
    }
}

/// A key written as a dotted key, inside an inline table or in an array of tables is named,
/// with its line, as one under a `[section]` header is (the lines come from the parser's spans:
/// a line-by-line search for `key =` under a header found none of these).
#[test]
fn keys_written_any_way_are_named_with_their_line() {
    let cases = [
        // a value refused after reading, dotted at the top level
        ("vehicle.car_body_mass = -1.0\n", "vehicle.car_body_mass", 1),
        ("\n\nanalysis.model = \"x\"\n", "analysis.model", 3),
        // in an inline table
        (
            "track = { railpad_stiffness = -1.0 }\n",
            "track.railpad_stiffness",
            1,
        ),
        // a type error inside an inline table names the key, not the table
        (
            "excitation = { speed_kmh = \"fast\" }\n",
            "excitation.speed_kmh",
            1,
        ),
        // an unknown key in an inline table
        (
            "[analysis]\nf_min_hz = 1.0\n[track]\npattern = 2\nballast = { mass = 3 }\n",
            "track.ballast",
            5,
        ),
        // a pattern's sleeper, inline and in an array of tables
        (
            "[track]\npattern = { spans = 2, sleepers = [{ span = 3 }] }\n",
            "track.pattern.sleepers",
            2,
        ),
        (
            "[track.pattern]\nspans = 2\n\n[[track.pattern.sleepers]]\nspan = 3\n",
            "track.pattern.sleepers",
            4,
        ),
    ];
    for (text, key, line) in cases {
        match parse(text) {
            Err(Error::Scenario {
                key: k,
                line: l,
                reason,
                ..
            }) => {
                assert_eq!(k, key, "{text:?}: {reason}");
                assert_eq!(l, Some(line), "{text:?}: {reason}");
            }
            other => panic!("{text:?}: {other:?}"),
        }
    }
}

#[test]
fn spectra_models_and_tables() {
    assert_eq!(
        parse("[excitation]\nspectrum = \"fra-3\"")
            .unwrap()
            .spectrum,
        Spectrum::Fra(3)
    );
    assert_eq!(
        parse("[excitation]\nspectrum = \"german-high\"")
            .unwrap()
            .spectrum,
        Spectrum::GermanHigh
    );
    assert_eq!(
        parse("[analysis]\nmodel = \"fem\"\nfem_margin = 30")
            .unwrap()
            .analysis
            .model,
        TrackModel::Fem { margin: 30.0 }
    );
    assert_eq!(
        parse("[analysis]\nmodel = \"rigid\"")
            .unwrap()
            .analysis
            .model,
        TrackModel::Rigid
    );
    let dir = std::env::temp_dir().join(format!("railvib-table-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(
        dir.join("s.csv"),
        "# measured\nwavenumber,psd\n0.1,1e-4\n1.0,1e-7\n10.0,1e-11\n",
    )
    .unwrap();
    std::fs::write(
        dir.join("sc.toml"),
        "[excitation]\nspectrum = { table = \"s.csv\" }\n",
    )
    .unwrap();
    let s = Scenario::from_file(&dir.join("sc.toml")).unwrap();
    let spec = s.spectrum.as_dyn();
    assert!(common::rel(spec.psd(1.0), 1e-7) < 1e-12);
    std::fs::write(dir.join("s.csv"), "1.0,1e-7\n0.5,1e-6\n").unwrap();
    assert!(matches!(
        Scenario::from_file(&dir.join("sc.toml")),
        Err(Error::Scenario { .. })
    ));
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn with_sets_and_revalidates() {
    let s = parse("[excitation]\nspeed_kmh = 100").unwrap();
    let t = s.with("excitation.speed_kmh", 250.0).unwrap();
    assert!((t.speed - 250.0 / 3.6).abs() < 1e-12);
    let u = s.with("excitation.speed_m_s", 10.0).unwrap();
    assert!((u.speed - 10.0).abs() < 1e-12);
    let v = s.with("track.elements_per_span", 4.0).unwrap();
    assert_eq!(v.track.elements_per_span, 4);
    assert!(matches!(
        s.with("track.loss_angle", -1.0),
        Err(Error::Scenario { .. })
    ));
    assert!(matches!(s.with("nokey", 1.0), Err(Error::Scenario { .. })));
    assert!(matches!(
        s.with("track.no_such", 1.0),
        Err(Error::Scenario { .. })
    ));
}

#[test]
fn log_grid_is_exactly_geometric() {
    let s =
        parse("[analysis]\nf_min_hz = 1\nf_max_hz = 1000\npoints = 4\nspacing = \"log\"").unwrap();
    let g = s.grid();
    assert_eq!(g.len(), 4);
    for (a, b) in g.iter().zip([1.0, 10.0, 100.0, 1000.0]) {
        assert!(common::rel(*a, b) < 1e-14, "{a} vs {b}");
    }
    assert_eq!(*g.last().unwrap(), 1000.0);
}

/// Parallel frequency sweeps give the same bits as serial ones.
#[test]
fn parallel_is_bit_identical() {
    let s = parse("[analysis]\npoints = 400\nf_max_hz = 300").unwrap();
    let a = s.run::<c64>(false, &|_, _| {}).unwrap();
    let b = s.run::<c64>(true, &|_, _| {}).unwrap();
    for (p, q) in a.psds.iter().zip(&b.psds) {
        assert_eq!(p.values.len(), q.values.len());
        for (x, y) in p.values.iter().zip(&q.values) {
            assert_eq!(x.to_bits(), y.to_bits());
        }
    }
}

/// A run writes summary.json with the keys the issue names, psd.csv with units in the header,
/// and the numbers agree with the Fig. 6 computation for the paper's scenario.
#[test]
fn run_outputs() {
    let s = parse("").unwrap();
    let r = s.run::<c64>(true, &|_, _| {}).unwrap();
    let j = r.summary_json();
    for k in [
        "car_body_acceleration_m_s2",
        "bogie1_acceleration_m_s2",
        "bogie2_acceleration_m_s2",
        "wheel1_force_n",
        "wheel2_force_n",
        "wheel3_force_n",
        "wheel4_force_n",
    ] {
        assert!(j["std"][k].as_f64().unwrap() > 0.0, "{k}");
    }
    let railvib::paper::figures::Spectra {
        psds: _,
        sigmas: fig6,
    } = railvib::paper::figures::fig6_symplectic::<c64>(&Scenario::paper()).unwrap();
    // the run integrates by Filon quadrature, Fig. 6 by the trapezoidal rule on the converged
    // grid at density 0.5, whose own error is about 1.4e-6 on the body's σ (module
    // `bounded` pins the quadrature to 1e-6 of the converged grid at density 5)
    assert!(
        common::rel(
            j["std"]["car_body_acceleration_m_s2"].as_f64().unwrap(),
            fig6.body_acc_std_m_s2
        ) < 1e-5
    );
    assert!(
        common::rel(
            j["std"]["wheel1_force_n"].as_f64().unwrap(),
            fig6.wheel1_force_std_n
        ) < 1e-5
    );
    assert!(j["ride"]["sperling_wz_vertical"].as_f64().unwrap() > 0.0);
    assert!(
        j["wheel_rail_forces"][0]["dynamic_load_coefficient"]
            .as_f64()
            .unwrap()
            > 0.0
    );
    assert_eq!(j["scenario"]["track"]["loss_angle"].as_f64(), Some(0.2));
    let dir = std::env::temp_dir().join(format!("railvib-run-{}", std::process::id()));
    r.write(&dir).unwrap();
    let csv = std::fs::read_to_string(dir.join("psd.csv")).unwrap();
    let header = csv.lines().next().unwrap();
    assert!(
        header.starts_with("f_hz,car_body_acceleration_psd_(m/s^2)^2/Hz,"),
        "{header}"
    );
    assert!(header.contains("wheel1_force_psd_(N)^2/Hz"));
    assert!(dir.join("summary.json").exists());
    std::fs::remove_dir_all(&dir).ok();
}

/// A sweep is every combination of its axes, validated before anything runs; its table has the
/// axis columns then the σ columns, one row per case; a sweep beyond MAX_CASES is refused.
#[test]
fn sweep_cases_and_table() {
    use railvib::study::sweep::{Sweep, MAX_CASES, SWEEP_SIGMAS};
    let base = Scenario::from_toml_str(
        "[analysis]\nf_max_hz = 100.0\n",
        "test.toml",
        std::path::Path::new("."),
    )
    .unwrap();
    let sets = [
        "excitation.speed_kmh=80:120:20".to_string(),
        "track.loss_angle=0.1,0.3".to_string(),
    ];
    let sweep = Sweep::new(&base, &sets).unwrap();
    assert_eq!(sweep.len(), 6);
    assert_eq!(sweep.case(5).unwrap().0, vec![120.0, 0.3]);
    let t = sweep.run::<c64>(false, &|_, _| {}).unwrap();
    assert_eq!(t.header.len(), 2 + SWEEP_SIGMAS.len() + 3);
    assert_eq!(t.header[2], "car_body_acceleration_m_s2");
    // the last column: each case's largest estimated relative error, within its tolerance
    assert_eq!(t.header.last().unwrap(), "sigma_max_relative_error");
    for row in &t.rows {
        let e = *row.last().unwrap();
        assert!(e > 0.0 && e <= base.analysis.sigma_tolerance, "{e}");
    }
    assert_eq!(t.rows.len(), 6);
    // each row is that case's own run
    let one = sweep
        .case(4)
        .unwrap()
        .1
        .run::<c64>(false, &|_, _| {})
        .unwrap();
    let want = one
        .sigma(railvib::coupled::Response::CAR_BODY_ACCELERATION)
        .unwrap();
    assert_eq!(t.rows[4][2], want);
    // a bad value is refused by key before anything is computed
    let bad = ["track.loss_angle=0.1,2.0".to_string()];
    match Sweep::new(&base, &bad) {
        Err(Error::Scenario { key, .. }) => assert_eq!(key, "track.loss_angle"),
        other => panic!("{other:?}"),
    }
    let huge = [
        "excitation.speed_kmh=10:400:1".to_string(),
        "track.loss_angle=0:0.5:0.001".to_string(),
    ];
    match Sweep::new(&base, &huge) {
        Err(Error::Scenario { reason, .. }) => {
            assert!(reason.contains(&MAX_CASES.to_string()), "{reason}")
        }
        other => panic!("{:?}", other.map(|s| s.len())),
    }
}

/// The fields are the truth: a scenario changed field by field keeps the change through
/// `with` (which edits `to_table` and re-validates), and `to_table` reads back to the same
/// scenario.
#[test]
fn fields_survive_with_and_to_table_round_trips() {
    let mut s = Scenario::paper();
    s.track.loss_angle = 0.31;
    s.vehicle.bogie_mass = 2900.0;
    s.analysis.points = 300;
    let t = s.with("excitation.speed_kmh", 150.0).unwrap();
    assert_eq!(t.track.loss_angle, 0.31);
    assert_eq!(t.vehicle.bogie_mass, 2900.0);
    assert_eq!(t.analysis.points, 300);
    assert!((t.speed - 150.0 / 3.6).abs() < 1e-15);
    let text = toml::to_string(&s.to_table()).unwrap();
    let back = Scenario::from_toml_str(&text, &s.source, std::path::Path::new("")).unwrap();
    assert_eq!(back, s);
}

/// The README's scenario example (`examples/scenario.toml`): the numbers its console line and
/// `summary.json` excerpt print, to the digits printed, and its warning.
#[test]
fn readme_scenario_example() {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/scenario.toml");
    let s = Scenario::from_file(&path).unwrap();
    let r = s.run::<c64>(true, &|_, _| {}).unwrap();
    let j = r.summary_json();
    let near = |got: f64, want: f64, half_digit: f64, what: &str| {
        assert!((got - want).abs() <= half_digit, "{what}: {got} vs {want}");
    };
    near(
        j["std"]["car_body_acceleration_m_s2"].as_f64().unwrap(),
        0.29852,
        5e-6,
        "body",
    );
    near(
        j["std"]["bogie1_acceleration_m_s2"].as_f64().unwrap(),
        0.68549,
        5e-6,
        "bogie",
    );
    near(
        j["std"]["wheel1_force_n"].as_f64().unwrap(),
        9484.61,
        5e-3,
        "force",
    );
    near(r.sperling_wz(), 2.418, 5e-4, "Sperling");
    near(r.iso2631_wk_rms(), 0.1674, 5e-5, "ISO");
    let f = &j["wheel_rail_forces"][0];
    near(
        f["dynamic_load_coefficient"].as_f64().unwrap(),
        0.1696,
        5e-5,
        "DLC",
    );
    near(
        f["max_3sigma_n"].as_f64().unwrap(),
        84370.8,
        5e-2,
        "3 sigma",
    );
    near(f["static_load_n"].as_f64().unwrap(), 55917.0, 0.5, "P0");
    near(
        f["unloading_probability"].as_f64().unwrap(),
        1.87e-9,
        5e-12,
        "unloading",
    );
    assert_eq!(
        r.warnings,
        vec!["the band reaches wavelengths down to 0.0667 m (f_max_hz = 500 at 120 km/h); FRA grade 5 is valid down to 1.5000 m and is extrapolated beyond (above 22.2222 Hz)".to_string()]
    );
}

/// `with` (and so `railvib sweep --set`) keeps a key's type: integer keys take whole numbers
/// only, and say so, instead of truncating.
#[test]
fn with_keeps_integer_keys_whole() {
    let s = Scenario::paper();
    assert_eq!(
        s.with("track.elements_per_span", 2.0)
            .unwrap()
            .track
            .elements_per_span,
        2
    );
    assert_eq!(
        s.with("simulation.samples", 3.0)
            .unwrap()
            .simulation
            .samples,
        3
    );
    match s.with("track.elements_per_span", 2.5) {
        Err(Error::Scenario { key, reason, .. }) => {
            assert_eq!(key, "track.elements_per_span");
            assert!(reason.contains("whole number"), "{reason}");
        }
        other => panic!("{other:?}"),
    }
    assert!(s.with("analysis.points", 300.5).is_err());
    assert_eq!(
        s.with("track.loss_angle", 0.25).unwrap().track.loss_angle,
        0.25
    );
}

/// An extra σ band reaching outside the analysis band is refused by name (it was reported under
/// its own label while integrated over the part inside).
#[test]
fn bands_outside_the_analysis_band_are_refused() {
    for bands in ["[[0.0, 2000.0]]", "[[0.4, 10.0]]", "[[10.0, 1000.5]]"] {
        let e = Scenario::from_toml_str(
            &format!("[analysis]\nbands = {bands}\n"),
            "t.toml",
            std::path::Path::new("."),
        )
        .unwrap_err()
        .to_string();
        assert!(e.contains("analysis.bands") && e.contains("outside"), "{e}");
    }
    Scenario::from_toml_str(
        "[analysis]\nbands = [[0.5, 1000.0]]\n",
        "t.toml",
        std::path::Path::new("."),
    )
    .unwrap();
}

/// `[simulation] seed` takes the whole u64 range, as `railvib profile --seed` does: a TOML
/// integer up to 2⁶³ − 1, a string of digits beyond; negative or non-numeric seeds are refused
/// by name. The resolved scenario keeps it.
#[test]
fn simulation_seed_takes_the_whole_u64_range() {
    let parse = |seed: &str| {
        Scenario::from_toml_str(
            &format!("[track]\ndamping = \"viscous\"\n[simulation]\nseed = {seed}\n"),
            "t.toml",
            std::path::Path::new("."),
        )
    };
    for (text, want) in [
        ("9223372036854775807", i64::MAX as u64),
        ("\"18446744073709551615\"", u64::MAX),
        ("\"7\"", 7),
        ("0", 0),
    ] {
        let sc = parse(text).unwrap();
        assert_eq!(sc.simulation.seed, want, "{text}");
        assert_eq!(
            sc.resolved_json()["simulation"]["seed"]
                .to_string()
                .trim_matches('"'),
            want.to_string()
        );
    }
    for bad in ["-1", "\"18446744073709551616\"", "\"x\"", "1.5"] {
        let e = parse(bad).unwrap_err().to_string();
        assert!(e.contains("simulation.seed"), "{bad}: {e}");
    }
}

/// A fresh directory under the temp dir, unique to this process, test and call.
fn io_dir(test: &str) -> std::path::PathBuf {
    use std::sync::atomic::{AtomicUsize, Ordering};
    static N: AtomicUsize = AtomicUsize::new(0);
    let dir = std::env::temp_dir().join(format!(
        "railvib-io-{test}-{}-{}",
        std::process::id(),
        N.fetch_add(1, Ordering::Relaxed)
    ));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// A scenario whose spectrum is the table `table` (a path, relative to `dir` or absolute).
fn with_table(dir: &Path, table: &str) -> railvib::Result<Scenario> {
    Scenario::from_toml_str(
        &format!("[excitation]\nspectrum = {{ table = \"{table}\" }}\n"),
        "sc.toml",
        dir,
    )
}

/// Runs `f` on a thread and asserts that it returns within 5 s (a FIFO or `/dev/zero` read
/// blocked forever, or until memory ran out).
fn within_5_s<T: Send + 'static>(f: impl FnOnce() -> T + Send + 'static) -> T {
    let (tx, rx) = std::sync::mpsc::channel();
    std::thread::spawn(move || tx.send(f()).ok());
    rx.recv_timeout(std::time::Duration::from_secs(5))
        .expect("the read did not return within 5 s")
}

/// A spectrum table's header is only a non-numeric first line (after `#` comments): a first
/// data row with a typo (`0.001,1e-2O`) was taken as a header and dropped; it, and any later
/// row that does not parse, is refused naming `excitation.spectrum`, the table and its 1-based
/// line. A genuine header (with comments and blank lines before it) is still accepted.
#[test]
fn table_rows_that_do_not_parse_are_refused_with_their_line() {
    let dir = io_dir("rows");
    let csv = dir.join("s.csv");
    for (text, line) in [
        ("# measured\n\n0.001,1e-2O\n0.1,1e-4\n1.0,1e-7\n", 3),
        ("0.001,1e-2O\n0.1,1e-4\n1.0,1e-7\n", 1),
        ("k,psd\n0.1,1e-4\n1.0,1e-7\n1x,1e-9\n", 4),
        ("k,psd\n0.1,1e-4\nk,psd\n1.0,1e-7\n", 3),
    ] {
        std::fs::write(&csv, text).unwrap();
        match with_table(&dir, "s.csv") {
            Err(Error::Scenario {
                file,
                key,
                reason,
                line: l,
            }) => {
                assert_eq!(key, "excitation.spectrum", "{text:?}");
                assert_eq!(l, Some(line), "{text:?}: {reason}");
                assert!(file.ends_with("s.csv"), "{file}");
                assert!(reason.contains("not two numbers"), "{reason}");
            }
            other => panic!("{text:?}: {other:?}"),
        }
    }
    // the message names the file and line
    std::fs::write(&csv, "0.001,1e-2O\n0.1,1e-4\n1.0,1e-7\n").unwrap();
    let e = with_table(&dir, "s.csv").unwrap_err().to_string();
    assert!(e.contains("s.csv:1") && e.contains("1e-2O"), "{e}");
    // a genuine header, after comments and blank lines
    std::fs::write(
        &csv,
        "# measured\n\n# k in rad/m\nwavenumber, psd\n0.1,1e-4\n1.0 1e-7\n\n10.0,1e-11\n",
    )
    .unwrap();
    let s = with_table(&dir, "s.csv").unwrap();
    assert!(common::rel(s.spectrum.as_dyn().psd(1.0), 1e-7) < 1e-12);
    std::fs::remove_dir_all(&dir).ok();
}

/// A FIFO as the scenario or the table blocked forever; it is refused from its metadata, naming
/// the path, without opening it. Skipped only where `mkfifo` is absent.
#[cfg(unix)]
#[test]
fn a_fifo_is_refused_without_blocking() {
    let dir = io_dir("fifo");
    let fifo = dir.join("f");
    match std::process::Command::new("mkfifo").arg(&fifo).status() {
        Ok(s) => assert!(s.success(), "mkfifo failed: {s}"),
        Err(e) => {
            eprintln!("mkfifo absent ({e}): skipping");
            std::fs::remove_dir_all(&dir).ok();
            return;
        }
    }
    let f = fifo.clone();
    let e = within_5_s(move || Scenario::from_file(&f).map(|_| ()));
    match e {
        Err(Error::Scenario {
            file, key, reason, ..
        }) => {
            assert_eq!(key, "-");
            assert!(
                file.ends_with('f') && reason.contains("not a regular file"),
                "{reason}"
            );
            assert_eq!(file, fifo.display().to_string());
        }
        other => panic!("{other:?}"),
    }
    let d = dir.clone();
    let e = within_5_s(move || with_table(&d, "f").map(|_| ()))
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("excitation.spectrum") && e.contains("not a regular file"),
        "{e}"
    );
    std::fs::remove_dir_all(&dir).ok();
}

/// `/dev/zero` as the scenario or as the table was read until memory ran out; it is refused
/// quickly, naming the path.
#[cfg(unix)]
#[test]
fn dev_zero_is_refused_quickly() {
    let zero = Path::new("/dev/zero");
    if !zero.exists() {
        eprintln!("no /dev/zero: skipping");
        return;
    }
    let e = within_5_s(|| Scenario::from_file(Path::new("/dev/zero")).map(|_| ()))
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("/dev/zero") && e.contains("not a regular file"),
        "{e}"
    );
    let e = within_5_s(|| with_table(Path::new("."), "/dev/zero").map(|_| ()))
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("excitation.spectrum")
            && e.contains("/dev/zero")
            && e.contains("not a regular file"),
        "{e}"
    );
}

/// A scenario of `MAX_SCENARIO_BYTES` + 1 bytes, and a table of `MAX_TABLE_BYTES` + 1 bytes (a
/// sparse file), are refused naming the path and the limit; a scenario of exactly the limit
/// (comments) is read.
#[test]
fn files_over_the_limit_are_refused() {
    use railvib::study::scenario::{MAX_SCENARIO_BYTES, MAX_TABLE_BYTES};
    let dir = io_dir("limit");
    let sc = dir.join("sc.toml");
    let at_limit = |n: u64| {
        let mut s = String::from("# padding\n");
        s.push_str(&"#".repeat(n as usize - s.len()));
        s
    };
    std::fs::write(&sc, at_limit(MAX_SCENARIO_BYTES)).unwrap();
    Scenario::from_file(&sc).unwrap();
    std::fs::write(&sc, at_limit(MAX_SCENARIO_BYTES + 1)).unwrap();
    let e = Scenario::from_file(&sc).unwrap_err().to_string();
    assert!(
        e.contains(&sc.display().to_string()) && e.contains(&MAX_SCENARIO_BYTES.to_string()),
        "{e}"
    );
    let csv = dir.join("big.csv");
    std::fs::File::create(&csv)
        .unwrap()
        .set_len(MAX_TABLE_BYTES + 1)
        .unwrap();
    let e = within_5_s({
        let d = dir.clone();
        move || with_table(&d, "big.csv").map(|_| ())
    })
    .unwrap_err()
    .to_string();
    assert!(
        e.contains("excitation.spectrum")
            && e.contains("big.csv")
            && e.contains(&MAX_TABLE_BYTES.to_string()),
        "{e}"
    );
    std::fs::remove_dir_all(&dir).ok();
}
