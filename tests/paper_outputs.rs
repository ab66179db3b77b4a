//! `railvib paper --out DIR` checks every path it will write before it computes anything (as
//! `run` and `simulate` do), not only `summary.md`.
#![cfg(feature = "cli")]
use railvib::paper::summary::OUTPUT_FILES;
use std::process::Command;
use std::time::{Duration, Instant};

fn tmp(name: &str) -> std::path::PathBuf {
    let d = std::env::temp_dir().join(format!("railvib-paper-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// A folder where a later file of the paper goes (`fig9_sweep.csv`, the last table): refused
/// naming it, and nothing written. The paper's computation takes minutes; the refusal comes
/// before it, so the command is stopped (and the test fails) if it has not exited after
/// 120 s — a bound on "it started computing", not a measure of speed.
#[test]
fn a_folder_where_a_later_file_goes_is_refused_before_computing() {
    let d = tmp("later");
    let out = d.join("out");
    std::fs::create_dir_all(out.join("fig9_sweep.csv")).unwrap();
    assert!(OUTPUT_FILES.contains(&"fig9_sweep.csv"));
    let mut child = Command::new(env!("CARGO_BIN_EXE_railvib"))
        .arg("paper")
        .arg("--out")
        .arg(&out)
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let start = Instant::now();
    let status = loop {
        if let Some(s) = child.try_wait().unwrap() {
            break s;
        }
        if start.elapsed() > Duration::from_secs(120) {
            child.kill().ok();
            child.wait().ok();
            panic!("railvib paper is computing instead of refusing its output folder");
        }
        std::thread::sleep(Duration::from_millis(50));
    };
    let o = child.wait_with_output().unwrap();
    let err = String::from_utf8(o.stderr).unwrap();
    assert!(!status.success());
    assert!(err.contains("fig9_sweep.csv"), "{err}");
    // nothing but the folder that was in the way (no figure, no summary, no temporary file)
    let mut left: Vec<String> = std::fs::read_dir(&out)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n != railvib::study::LOCK_FILE)
        .collect();
    left.sort();
    assert_eq!(left, ["fig9_sweep.csv"]);
    std::fs::remove_dir_all(&d).ok();
}
