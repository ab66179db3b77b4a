//! Every example runs (with `--quick`: a coarse grid, so the numbers are not converged), writes
//! the files its header documents with the documented CSV headers, and every `--json` output is
//! exactly one JSON object with the documented keys.
//!
//! The example binaries are the ones `cargo test` builds next to this test (target/…/examples).
use std::path::{Path, PathBuf};
use std::process::Command;

/// The folder of the example binaries of this build profile.
fn examples_dir() -> PathBuf {
    let exe = std::env::current_exe().unwrap();
    // target/<profile>/deps/examples-<hash>
    exe.parent().unwrap().parent().unwrap().join("examples")
}

fn run(name: &str, args: &[&str]) -> String {
    let bin = examples_dir().join(name);
    assert!(
        bin.exists(),
        "{} is missing: run the suite with `cargo test` (which builds the examples)",
        bin.display()
    );
    let o = Command::new(&bin)
        .args(args)
        .env("OPENBLAS_NUM_THREADS", "1")
        .output()
        .unwrap();
    assert!(
        o.status.success(),
        "{name} {args:?} failed: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    String::from_utf8(o.stdout).unwrap()
}

fn out_dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("railvib-example-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

fn header(dir: &Path, file: &str) -> String {
    let text = std::fs::read_to_string(dir.join(file))
        .unwrap_or_else(|e| panic!("{file} not written: {e}"));
    assert!(text.lines().count() > 2, "{file} has no rows");
    text.lines().next().unwrap().to_string()
}

fn exists(dir: &Path, files: &[&str]) {
    for f in files {
        let p = dir.join(f);
        let len = std::fs::metadata(&p)
            .unwrap_or_else(|e| panic!("{} not written: {e}", p.display()))
            .len();
        assert!(len > 0, "{} is empty", p.display());
    }
}

/// Exactly one JSON object on standard output, with these top-level keys (and no others).
fn one_json_object(stdout: &str, keys: &[&str]) -> serde_json::Value {
    let mut it = serde_json::Deserializer::from_str(stdout).into_iter::<serde_json::Value>();
    let v = it.next().expect("no JSON").expect("not JSON");
    assert!(it.next().is_none(), "more than one JSON value: {stdout}");
    let obj = v.as_object().expect("not an object");
    let mut got: Vec<&str> = obj.keys().map(|k| k.as_str()).collect();
    got.sort_unstable();
    let mut want = keys.to_vec();
    want.sort_unstable();
    assert_eq!(got, want, "{stdout}");
    v
}

const PSD_HEADER: [&str; 3] = [
    "body_acc_psd_(m/s^2)^2/Hz",
    "bogie1_acc_psd_(m/s^2)^2/Hz",
    "wheel1_force_psd_(N)^2/Hz",
];

fn psd_header(prefixes: &[&str]) -> String {
    let mut h = vec!["f_hz".to_string()];
    for p in prefixes {
        for c in PSD_HEADER {
            h.push(format!("{p}_{c}"));
        }
    }
    h.join(",")
}

#[test]
fn fig4_and_fig5() {
    let d = out_dir("fig45");
    let ds = d.to_str().unwrap();
    run("fig4_propagation", &["--quick", "--out", ds]);
    assert_eq!(header(&d, "fig4_propagation.csv"), "f_hz,abs_mu1,abs_mu2");
    run("fig5_receptance", &["--quick", "--out", ds]);
    assert_eq!(
        header(&d, "fig5_receptance.csv"),
        "f_hz,abs_receptance_m_per_n,phase_rad"
    );
    exists(&d, &["fig4_propagation.svg", "fig5_receptance.svg"]);
    std::fs::remove_dir_all(&d).ok();
}

#[test]
fn fig6_files_and_json() {
    let d = out_dir("fig6");
    run(
        "fig6_fem_comparison",
        &["--quick", "--out", d.to_str().unwrap()],
    );
    assert_eq!(
        header(&d, "fig6_psd.csv"),
        psd_header(&["symplectic", "fem"])
    );
    exists(
        &d,
        &["fig6a_body.svg", "fig6b_bogie.svg", "fig6c_force.svg"],
    );
    let v = one_json_object(
        &run("fig6_fem_comparison", &["--quick", "--json"]),
        &["symplectic", "fem"],
    );
    // the example builds its models from the public types; `railvib paper` computes the same
    // figure through `paper::figures`: the numbers are the same (to rounding of the JSON text)
    let case = quick_case();
    let railvib::paper::figures::Spectra {
        psds: _,
        sigmas: ss,
    } = figures::fig6_symplectic::<c64>(&case).unwrap();
    let railvib::paper::figures::Spectra {
        psds: _,
        sigmas: sf,
    } = figures::fig6_fem::<c64>(&case, railvib::track::fem::DEFAULT_MARGIN).unwrap();
    for (k, want) in [("symplectic", ss), ("fem", sf)] {
        same_sigmas(&v[k], &want, k);
    }
    std::fs::remove_dir_all(&d).ok();
}

use railvib::c64;
use railvib::paper::figures::{self, Sigmas};
use railvib::study::Scenario;

/// The case the examples' `--quick` grid is for.
fn quick_case() -> Scenario {
    Scenario::paper().with_grid_density(0.02)
}

/// The three σ of a JSON object equal those of `want`, to 1e-12 relative (the examples and
/// `paper::figures` run the same per-frequency code; JSON carries 17 digits).
fn same_sigmas(got: &serde_json::Value, want: &Sigmas, what: &str) {
    for (key, w) in [
        ("body_acc_std_m_s2", want.body_acc_std_m_s2),
        ("bogie1_acc_std_m_s2", want.bogie1_acc_std_m_s2),
        ("wheel1_force_std_n", want.wheel1_force_std_n),
    ] {
        let g = got[key].as_f64().unwrap();
        assert!(
            w > 0.0 && (g - w).abs() <= 1e-12 * w,
            "{what}.{key}: {g} vs {w}"
        );
    }
}

/// The Fig. 8 example, written against the public core types, gives the numbers of
/// `paper::figures::fig8_damping` (which `railvib paper` and the summary use).
#[test]
fn fig8_example_equals_the_paper_layer() {
    let v = one_json_object(
        &run("fig8_track_damping", &["--quick", "--json"]),
        &["0.1", "0.2", "0.3"],
    );
    let curves = figures::fig8_damping::<c64>(&quick_case(), &[0.1, 0.2, 0.3]).unwrap();
    for c in &curves {
        same_sigmas(
            &v[c.value.to_string()],
            &c.sigmas,
            &format!("nu {}", c.value),
        );
    }
}

#[test]
fn fig7_fig8_fig9() {
    let d = out_dir("fig789");
    let ds = d.to_str().unwrap();
    run("fig7_rigid_track", &["--quick", "--out", ds]);
    assert_eq!(
        header(&d, "fig7_psd.csv"),
        "f_hz,coupled_body_acc_psd_(m/s^2)^2/Hz,coupled_wheel1_force_psd_(N)^2/Hz,rigid_body_acc_psd_(m/s^2)^2/Hz,rigid_wheel1_force_psd_(N)^2/Hz"
    );
    exists(&d, &["fig7a_body.svg", "fig7b_force.svg"]);
    run("fig8_track_damping", &["--quick", "--out", ds]);
    assert_eq!(
        header(&d, "fig8_psd.csv"),
        psd_header(&["nu=0.1", "nu=0.2", "nu=0.3"])
    );
    exists(
        &d,
        &["fig8a_body.svg", "fig8b_bogie.svg", "fig8c_force.svg"],
    );
    run("fig9_velocity", &["--quick", "--out", ds]);
    assert_eq!(
        header(&d, "fig9_psd.csv"),
        psd_header(&["V_kmh=120", "V_kmh=160", "V_kmh=250"])
    );
    assert_eq!(
        header(&d, "fig9_sweep.csv"),
        "speed_kmh,body_std_m_s2,bogie1_std_m_s2,wheel1_force_std_n,peak_a_hz,peak_b_hz"
    );
    exists(
        &d,
        &["fig9a_body.svg", "fig9b_bogie.svg", "fig9c_force.svg"],
    );
    std::fs::remove_dir_all(&d).ok();
}

#[test]
fn paper_writes_everything_and_json() {
    let d = out_dir("paper");
    run("paper", &["--quick", "--out", d.to_str().unwrap()]);
    exists(
        &d,
        &[
            "fig4_propagation.csv",
            "fig5_receptance.csv",
            "fig6_psd.csv",
            "fig7_psd.csv",
            "fig8_psd.csv",
            "fig9_psd.csv",
            "fig9_sweep.csv",
            "fig6a_body.svg",
            "fig9c_force.svg",
        ],
    );
    let md = std::fs::read_to_string(d.join("summary.md")).unwrap();
    for heading in [
        "## Fig. 6 standard deviations",
        "## Sensitivity of the three sigmas",
    ] {
        assert!(md.contains(heading), "summary.md lacks {heading}");
    }
    let v = one_json_object(
        &run("paper", &["--quick", "--json"]),
        &[
            "body_acc_std_m_s2",
            "bogie1_acc_std_m_s2",
            "wheel1_force_std_n",
        ],
    );
    assert!(v["wheel1_force_std_n"].as_f64().unwrap() > 0.0);
    std::fs::remove_dir_all(&d).ok();
}

#[test]
fn bench_report_json() {
    let v = one_json_object(
        &run("bench_report", &["--quick", "--json"]),
        &[
            "per_frequency_us",
            "sweep_10000_ms",
            "parallel_speedup",
            "case_sweep_ms",
            "parallel_speedup_cases",
            "two_thread_ceiling",
            "parallel_speedup_of_ceiling",
            "arithmetic_two_thread_ceiling",
            "time_domain",
            "vector_extensions",
        ],
    );
    let per = v["per_frequency_us"].as_object().unwrap();
    for k in [
        "symplectic_receptance",
        "symplectic_one_load_case",
        "symplectic_receptance_general",
        "symplectic_26x26",
        "fem_banded_20m",
        "direct_hsht",
        "pem",
        "timoshenko_exact",
        "pattern_10_spans",
    ] {
        assert!(per[k].as_f64().unwrap() > 0.0, "{k}");
    }
    for k in [
        "parallel_speedup",
        "parallel_speedup_cases",
        "two_thread_ceiling",
        "parallel_speedup_of_ceiling",
        "arithmetic_two_thread_ceiling",
    ] {
        assert!(v[k].as_f64().unwrap() > 0.0, "{k}");
    }
    for k in ["sweep_10000_ms", "case_sweep_ms"] {
        for run in ["serial", "parallel"] {
            assert!(v[k][run].as_f64().unwrap() > 0.0, "{k}.{run}");
        }
    }
    let td = &v["time_domain"];
    for k in [
        "newmark_step_us",
        "steps_per_second",
        "monte_carlo_sample_ms",
        "record_60s_s",
    ] {
        assert!(td[k].as_f64().unwrap() > 0.0, "time_domain.{k}");
    }
    let vx = &v["vector_extensions"];
    assert!(vx["avx2"].is_boolean());
    for k in ["sweep_serial_baseline_ms", "sweep_serial_ms", "speedup"] {
        assert!(vx[k].as_f64().unwrap() > 0.0, "vector_extensions.{k}");
    }
    // steps per second is the step's reciprocal, to its printed digits
    let (step, rate) = (
        td["newmark_step_us"].as_f64().unwrap(),
        td["steps_per_second"].as_f64().unwrap(),
    );
    assert!((rate * step / 1e6 - 1.0).abs() < 1e-2, "{rate} {step}");
    // and the table form
    let table = run("bench_report", &["--quick"]);
    assert!(table.contains('|'), "{table}");
}

/// The Monte Carlo example runs (quick version) and prints σ ± standard error beside PEM for
/// the seven responses of `simulation.json` (the statistics are asserted in `tests/time.rs`).
#[test]
fn monte_carlo_example_prints_its_table() {
    let v: serde_json::Value =
        serde_json::from_str(run("monte_carlo", &["--quick", "--json"]).trim()).unwrap();
    for k in railvib::time::SIMULATED {
        for field in ["monte_carlo", "standard_error", "pem"] {
            let x = v[k][field].as_f64().unwrap();
            assert!(x.is_finite() && x > 0.0, "{k}.{field} = {x}");
        }
    }
}

/// The README's tables of moving against fixed and Hertz against linear contact are this
/// example's output, line for line (same seeds: the runs are reproducible and serial = parallel).
#[test]
fn contact_models_example_prints_the_readme_tables() {
    let out = run("contact_models", &[]);
    let readme = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("docs/guide/05-time-domain.md"),
    )
    .unwrap();
    let block = readme
        .split("<!-- contact_models:begin -->")
        .nth(1)
        .and_then(|r| r.split("<!-- contact_models:end -->").next())
        .expect("the time-domain page has the contact_models block");
    let rows = |t: &str| -> Vec<String> {
        t.lines()
            .map(str::trim)
            .filter(|l| !l.is_empty())
            .map(String::from)
            .collect()
    };
    assert_eq!(rows(block), rows(&out));
    let v: serde_json::Value =
        serde_json::from_str(run("contact_models", &["--json"]).trim()).unwrap();
    assert_eq!(v["moving"].as_array().unwrap().len(), 3);
    assert_eq!(v["hertz"].as_array().unwrap().len(), 2);
}
