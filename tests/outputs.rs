//! Output files: nothing partial (all of a command's files or none, no temporary file left),
//! every I/O error naming its path, one writer per folder, `--resume` trusting only rows that
//! verify, and sweeps that survive a case failing at run time.
use railvib::c64;
use railvib::study::{OutputLock, Scenario, Sweep, SweepFile};
use railvib::Error;
use std::path::{Path, PathBuf};

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("railvib-outputs-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// The names in `dir`, sorted.
fn names(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}

fn parse(text: &str) -> Scenario {
    Scenario::from_toml_str(text, "test.toml", Path::new(".")).unwrap()
}

/// Writing several files where one target is a folder writes none of them, leaves no
/// temporary file, and names the path; the same call into a clean folder writes them all.
#[test]
fn write_files_writes_all_or_none() {
    let d = tmp("all-or-none");
    std::fs::create_dir(d.join("b.csv")).unwrap();
    let files = vec![
        ("a.csv".to_string(), "x\n1\n".to_string()),
        ("b.csv".to_string(), "y\n2\n".to_string()),
    ];
    let e = railvib::study::write_files(&d, &files).unwrap_err();
    match &e {
        Error::File { path, .. } => assert_eq!(path, &d.join("b.csv")),
        other => panic!("{other}"),
    }
    assert!(
        e.to_string().contains(&*d.join("b.csv").to_string_lossy()),
        "{e}"
    );
    assert_eq!(names(&d), ["b.csv"]);
    std::fs::remove_dir(d.join("b.csv")).unwrap();
    railvib::study::write_files(&d, &files).unwrap();
    assert_eq!(names(&d), ["a.csv", "b.csv"]);
    assert_eq!(std::fs::read_to_string(d.join("b.csv")).unwrap(), "y\n2\n");
    std::fs::remove_dir_all(&d).ok();
}

/// An output folder below a regular file cannot be made: the error names the folder.
#[test]
fn an_impossible_folder_is_named() {
    let d = tmp("no-folder");
    std::fs::write(d.join("f"), "").unwrap();
    let out = d.join("f").join("sub");
    let e = railvib::study::check_outputs(&out, &["psd.csv"]).unwrap_err();
    assert!(
        matches!(&e, Error::File { path, action: "create the folder", .. } if *path == out),
        "{e}"
    );
    std::fs::remove_dir_all(&d).ok();
}

// ---- a sweep's table: resume verifies, failures are recorded ----

/// Eight cases over speed on a coarse band: a few milliseconds each.
fn small_sweep() -> Sweep {
    let base = parse("[analysis]\nf_max_hz = 50\n");
    Sweep::new(&base, &["excitation.speed_kmh=60:200:20".into()]).unwrap()
}

/// Writes cases `0..stop` of `sweep` to `path`'s partial table (the process then "dies").
fn interrupted(sweep: &Sweep, path: &Path, stop: usize) {
    let (mut f, _) =
        SweepFile::open(path, &sweep.header(), true, 0..sweep.len(), "id", false).unwrap();
    sweep
        .stream::<c64>(0..stop, false, &|_, _| {}, &mut |_, r| f.push_outcome(r))
        .unwrap();
}

/// Resumes `path`'s table, finishes it, and returns what was kept and the table's bytes.
fn resumed(sweep: &Sweep, path: &Path) -> (railvib::study::Resumed, Vec<u8>) {
    let (mut f, r) =
        SweepFile::open(path, &sweep.header(), true, 0..sweep.len(), "id", true).unwrap();
    sweep
        .stream::<c64>(r.kept..sweep.len(), false, &|_, _| {}, &mut |_, o| {
            f.push_outcome(o)
        })
        .unwrap();
    let done = f.finish().unwrap();
    assert_eq!((done.rows, done.failed), (sweep.len(), 0));
    (r, std::fs::read(path).unwrap())
}

fn partial_of(path: &Path) -> PathBuf {
    let mut s = path.as_os_str().to_owned();
    s.push(".partial");
    PathBuf::from(s)
}

/// Garbage after the kept rows (300 lines `1,2,3`), a changed digit in a kept row, a
/// truncated last row, and two rows swapped: each resumes to the bytes of an uninterrupted run,
/// keeping exactly the rows before the first that does not verify.
#[test]
fn resume_keeps_only_rows_that_verify() {
    let sweep = small_sweep();
    assert_eq!(sweep.len(), 8);
    let d = tmp("verify");
    let full = {
        let p = d.join("full.csv");
        interrupted(&sweep, &p, 0);
        resumed(&sweep, &p).1
    };
    assert_eq!(String::from_utf8_lossy(&full).lines().count(), 9);
    assert!(!String::from_utf8_lossy(&full).contains("check"));
    type Edit = fn(&mut Vec<String>);
    let cases: [(&str, Edit, usize, usize); 4] = [
        // 5 rows and 300 garbage lines: the 5 kept, all 300 dropped
        (
            "garbage",
            |l| l.extend(std::iter::repeat_n("1,2,3".to_string(), 300)),
            5,
            300,
        ),
        // a digit of row 3's speed changed: rows 0..3 kept, rows 3 and 4 dropped
        (
            "digit",
            |l| {
                let row = &mut l[1 + 3];
                let at = row.find('.').unwrap() - 1;
                let old = row.as_bytes()[at];
                let new = if old == b'9' { '8' } else { (old + 1) as char };
                row.replace_range(at..at + 1, &new.to_string());
            },
            3,
            2,
        ),
        // the last row cut in the middle (no newline)
        (
            "truncated",
            |l| {
                let last = l.last_mut().unwrap();
                last.truncate(last.len() / 2);
            },
            4,
            1,
        ),
        // rows 1 and 2 swapped: each is another case's row, its check fails
        ("swapped", |l| l.swap(2, 3), 1, 4),
    ];
    for (name, edit, kept, dropped) in cases {
        let path = d.join(format!("{name}.csv"));
        interrupted(&sweep, &path, 5);
        let partial = partial_of(&path);
        let text = std::fs::read_to_string(&partial).unwrap();
        let mut lines: Vec<String> = text.lines().map(String::from).collect();
        assert_eq!(lines.len(), 6, "{name}: header and 5 rows");
        edit(&mut lines);
        let mut text = lines.join("\n");
        if name != "truncated" {
            text.push('\n');
        }
        std::fs::write(&partial, text).unwrap();
        let (r, bytes) = resumed(&sweep, &path);
        assert_eq!((r.kept, r.dropped), (kept, dropped), "{name}");
        assert!(
            bytes == full,
            "{name}:\n{}",
            String::from_utf8_lossy(&bytes)
        );
        assert!(!partial.exists());
    }
    std::fs::remove_dir_all(&d).ok();
}

/// The base of the failing-case tests: a ten-span pattern at 2.5–3 kHz. Damped, cyclic
/// reduction solves it; undamped (`track.loss_angle = 0`) the reduction declines (waves on the
/// unit circle) and the transfer matrix of ten spans is too ill-conditioned for its wave split
/// (κ(S) ~ |μ_min|⁻²⁰), so that case passes validation and fails at run time.
const FAILING_BASE: &str =
    "[track.pattern]\nspans = 10\n[analysis]\nf_min_hz = 2500.0\nf_max_hz = 3000.0\n";

/// A case that passes validation and fails at run time (the undamped ten-span pattern of
/// [`FAILING_BASE`]) is handed on by `stream` as a failure and
/// the sweep goes on: its row is NaN beyond its axis value, `sweep-errors.csv` names its index,
/// value and reason, and the other rows are those of a sweep without it. `Sweep::run` stops at
/// it naming the case and its key.
#[test]
fn a_failing_case_is_recorded_and_the_sweep_goes_on() {
    let base = parse(FAILING_BASE);
    let sweep = Sweep::new(&base, &["track.loss_angle=0.2,0.0,0.1".into()]).unwrap();
    let good = Sweep::new(&base, &["track.loss_angle=0.2,0.1".into()]).unwrap();
    let d = tmp("failing");
    let path = d.join("sweep.csv");
    let (mut f, _) = SweepFile::open(&path, &sweep.header(), true, 0..3, "id", false).unwrap();
    let failed = sweep
        .stream::<c64>(0..3, true, &|_, _| {}, &mut |_, o| f.push_outcome(o))
        .unwrap();
    assert_eq!(failed, 1);
    let done = f.finish().unwrap();
    assert_eq!(done.failed, 1);
    assert_eq!(
        done.errors.as_deref(),
        Some(d.join("sweep-errors.csv").as_path())
    );
    let table = std::fs::read_to_string(&path).unwrap();
    let rows: Vec<&str> = table.lines().collect();
    let good_rows = good.run::<c64>(false, &|_, _| {}).unwrap().rows;
    let line = |r: &[f64]| {
        r.iter()
            .map(|v| format!("{v:?}"))
            .collect::<Vec<_>>()
            .join(",")
    };
    assert_eq!(rows.len(), 4);
    assert_eq!(rows[1], line(&good_rows[0]));
    assert_eq!(rows[3], line(&good_rows[1]));
    let nan = std::iter::repeat_n("NaN", sweep.header().len() - 1)
        .collect::<Vec<_>>()
        .join(",");
    assert_eq!(rows[2], format!("0.0,{nan}"));
    let errors = std::fs::read_to_string(d.join("sweep-errors.csv")).unwrap();
    let e: Vec<&str> = errors.lines().collect();
    assert_eq!(e.len(), 2, "{errors}");
    assert_eq!(e[0], "case,track.loss_angle,error");
    assert!(e[1].starts_with("1,0.0,\"singular"), "{errors}");
    match sweep.run::<c64>(false, &|_, _| {}) {
        Err(e @ Error::Case { index: 1, .. }) => {
            assert!(e.to_string().contains("track.loss_angle = 0"), "{e}")
        }
        other => panic!("{other:?}"),
    }
    // a later sweep in the folder without failures removes the old errors file
    let (mut f, _) = SweepFile::open(&path, &good.header(), true, 0..2, "id2", false).unwrap();
    good.stream::<c64>(0..2, true, &|_, _| {}, &mut |_, o| f.push_outcome(o))
        .unwrap();
    assert_eq!(f.finish().unwrap().errors, None);
    assert_eq!(names(&d), ["sweep.csv"]);
    std::fs::remove_dir_all(&d).ok();
}

// ---- the command ----

#[cfg(feature = "cli")]
mod cli {
    use super::*;
    use std::process::{Command, Output};

    fn railvib(args: &[&str], scenario: &Path, out: &Path) -> Output {
        Command::new(env!("CARGO_BIN_EXE_railvib"))
            .arg(args[0])
            .arg(scenario)
            .arg("--out")
            .arg(out)
            .args(&args[1..])
            .output()
            .unwrap()
    }

    fn stderr(o: &Output) -> String {
        String::from_utf8_lossy(&o.stderr).into_owned()
    }

    /// No name of `dir` but the lock file and `keep` (no output, no temporary file).
    fn only(dir: &Path, keep: &str) {
        assert_eq!(names(dir), [railvib::study::LOCK_FILE, keep]);
    }

    /// `mkdir -p D/psd.csv; railvib run base.toml --out D` is refused before computing,
    /// naming D/psd.csv; nothing is written (no other output, no temporary file).
    #[test]
    fn run_refuses_a_folder_where_a_file_goes() {
        let d = tmp("cli-run-folder");
        std::fs::write(d.join("base.toml"), "[analysis]\nf_max_hz = 50\n").unwrap();
        let out = d.join("D");
        std::fs::create_dir_all(out.join("psd.csv")).unwrap();
        let o = railvib(&["run"], &d.join("base.toml"), &out);
        assert!(!o.status.success());
        let err = stderr(&o);
        assert!(
            err.contains(&format!("cannot write {}", out.join("psd.csv").display())),
            "{err}"
        );
        assert!(!err.contains("I/O"), "{err}");
        only(&out, "psd.csv");
        assert_eq!(names(&out.join("psd.csv")).len(), 0);
        std::fs::remove_dir_all(&d).ok();
    }

    /// With D/simulation.json a folder, `simulate` writes none of its six files and no
    /// temporary file, naming the path.
    #[test]
    fn simulate_refuses_a_folder_where_a_file_goes() {
        let d = tmp("cli-sim-folder");
        let sc = "[track]\ndamping = \"viscous\"\n[analysis]\nf_max_hz = 50\n[simulation]\nsamples = 2\n";
        std::fs::write(d.join("base.toml"), sc).unwrap();
        let out = d.join("D");
        std::fs::create_dir_all(out.join("simulation.json")).unwrap();
        let o = railvib(&["simulate"], &d.join("base.toml"), &out);
        assert!(!o.status.success());
        let err = stderr(&o);
        let named = format!("cannot write {}", out.join("simulation.json").display());
        assert!(err.contains(&named), "{err}");
        only(&out, "simulation.json");
        std::fs::remove_dir_all(&d).ok();
    }

    /// While a process holds the folder's lock, a command writing there is refused naming the
    /// folder, and writes nothing; once the lock is released the same command succeeds.
    #[test]
    fn a_second_writer_is_refused() {
        let d = tmp("cli-lock");
        std::fs::write(
            d.join("base.toml"),
            "[analysis]\nf_max_hz = 50\npoints = 20\n",
        )
        .unwrap();
        let out = d.join("D");
        let lock = OutputLock::acquire(&out).unwrap();
        let o = railvib(&["track"], &d.join("base.toml"), &out);
        assert!(!o.status.success());
        let err = stderr(&o);
        assert!(
            err.contains(&format!("cannot lock the output folder {}", out.display()))
                && err.contains("another railvib command"),
            "{err}"
        );
        assert_eq!(names(&out), [railvib::study::LOCK_FILE]);
        drop(lock);
        let o = railvib(&["track"], &d.join("base.toml"), &out);
        assert!(o.status.success(), "{}", stderr(&o));
        assert!(out.join("propagation.csv").exists() && out.join("receptance.csv").exists());
        std::fs::remove_dir_all(&d).ok();
    }

    /// A sweep with a case that fails at run time computes the others, exits non-zero with
    /// "1 of 3 cases failed; see …sweep-errors.csv", and writes both files.
    #[test]
    fn a_failing_case_does_not_stop_the_sweep() {
        let d = tmp("cli-failing");
        std::fs::write(d.join("base.toml"), super::FAILING_BASE).unwrap();
        let out = d.join("D");
        let o = railvib(
            &["sweep", "--set", "track.loss_angle=0.2,0.0,0.1"],
            &d.join("base.toml"),
            &out,
        );
        assert!(!o.status.success());
        let err = stderr(&o);
        let report = out.join("sweep-errors.csv");
        assert!(
            err.contains(&format!("1 of 3 cases failed; see {}", report.display())),
            "{err}"
        );
        let table = std::fs::read_to_string(out.join("sweep.csv")).unwrap();
        assert_eq!(table.lines().count(), 4);
        assert!(
            table.lines().nth(3).unwrap().starts_with("0.1,1.3"),
            "{table}"
        );
        let errors = std::fs::read_to_string(&report).unwrap();
        assert!(
            errors
                .lines()
                .nth(1)
                .unwrap()
                .starts_with("1,0.0,\"singular"),
            "{errors}"
        );
        std::fs::remove_dir_all(&d).ok();
    }

    /// A primary damper of 1e200 N s/m (a car-body PSD of 0 everywhere: it used to stop with
    /// "I/O: plot: nothing to draw") is refused when the scenario is read, naming the key whose
    /// digits are lost — a numerical refusal, not an I/O error — and writes nothing (not even
    /// the folder).
    #[test]
    fn lost_digits_are_refused_before_anything_is_drawn() {
        let d = tmp("cli-draw");
        std::fs::write(
            d.join("base.toml"),
            "[vehicle]\nprimary_damping = 1e200\n[analysis]\nf_max_hz = 50\n",
        )
        .unwrap();
        let out = d.join("D");
        let o = railvib(&["run"], &d.join("base.toml"), &out);
        assert!(!o.status.success());
        let err = stderr(&o);
        assert!(
            err.contains("`vehicle.primary_damping`") && !err.contains("I/O"),
            "{err}"
        );
        // the folder the command made is gone again
        assert!(!out.exists());
        std::fs::remove_dir_all(&d).ok();
    }
}

/// The PSD charts of a run are drawings of the PSD: SVG documents with the response's name,
/// both axis labels and the unit, and a curve with a vertex per point (a mutant that rendered
/// every chart as an empty document passed every test before: `docs/mutation-testing.md`,
/// run G).
#[cfg(feature = "plot")]
#[test]
fn a_run_draws_its_psds() {
    let sc = Scenario::from_toml_str(
        "[analysis]\nf_min_hz = 1.0\nf_max_hz = 100.0\npoints = 40\n",
        "test.toml",
        Path::new("."),
    )
    .unwrap();
    let dir = tmp("charts");
    sc.run::<c64>(false, &|_, _| {})
        .unwrap()
        .write(&dir)
        .unwrap();
    for (file, label) in [
        ("car_body_acceleration.svg", "frequency (Hz)"),
        ("bogie1_acceleration.svg", "frequency (Hz)"),
        ("wheel1_force.svg", "frequency (Hz)"),
    ] {
        let svg = std::fs::read_to_string(dir.join(file)).unwrap();
        assert!(svg.contains("<svg"), "{file}: {svg:.200}");
        assert!(
            svg.contains(label) && svg.contains("PSD ("),
            "{file}: axis labels"
        );
        let pairs = svg.matches(',').count();
        assert!(
            pairs >= 40,
            "{file}: {pairs} coordinate pairs for a 40-point curve"
        );
    }
    let _ = std::fs::remove_dir_all(&dir);
}
