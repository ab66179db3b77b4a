//! The `railvib` command end to end.
#![cfg(feature = "cli")]
use std::process::Command;

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_railvib"))
}

fn tmp(name: &str) -> std::path::PathBuf {
    let d = std::env::temp_dir().join(format!("railvib-cli-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

#[test]
fn bad_file_one_line_nonzero_nothing_written() {
    let d = tmp("bad");
    std::fs::write(d.join("s.toml"), "[track]\nrailpad_stifness = 1e8\n").unwrap();
    let out = d.join("out");
    let o = bin()
        .args(["run"])
        .arg(d.join("s.toml"))
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    assert!(!o.status.success());
    let err = String::from_utf8(o.stderr).unwrap();
    assert_eq!(err.trim_end().lines().count(), 1, "{err}");
    assert!(
        err.contains("track.railpad_stifness") && err.contains(":2:"),
        "{err}"
    );
    assert!(!out.exists());
    // a sweep with one bad case writes nothing either
    std::fs::write(d.join("ok.toml"), "[analysis]\npoints = 50\n").unwrap();
    let o = bin()
        .args(["sweep"])
        .arg(d.join("ok.toml"))
        .args(["--set", "track.loss_angle=0.1,2.0", "--out"])
        .arg(&out)
        .output()
        .unwrap();
    assert!(!o.status.success());
    assert!(String::from_utf8(o.stderr)
        .unwrap()
        .contains("track.loss_angle"));
    assert!(!out.exists());
    std::fs::remove_dir_all(&d).ok();
}

#[test]
fn run_track_and_sweep_write_their_files() {
    let d = tmp("ok");
    std::fs::write(d.join("s.toml"), "[excitation]\nspeed_kmh = 120\n[analysis]\nf_min_hz = 1\nf_max_hz = 100\npoints = 60\nspacing = \"log\"\n").unwrap();
    let o = bin()
        .arg("run")
        .arg(d.join("s.toml"))
        .arg("--out")
        .arg(d.join("run"))
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let j: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(d.join("run/summary.json")).unwrap())
            .unwrap();
    assert!(j["std"]["car_body_acceleration_m_s2"].as_f64().unwrap() > 0.0);
    assert!(d.join("run/psd.csv").exists());
    let o = bin()
        .arg("track")
        .arg(d.join("s.toml"))
        .arg("--out")
        .arg(d.join("track"))
        .output()
        .unwrap();
    assert!(o.status.success());
    let p = std::fs::read_to_string(d.join("track/propagation.csv")).unwrap();
    assert_eq!(
        p.lines().next().unwrap(),
        "f_hz,mu1_re,mu1_im,mu2_re,mu2_im"
    );
    assert_eq!(p.lines().count(), 61);
    let first: f64 = p
        .lines()
        .nth(1)
        .unwrap()
        .split(',')
        .next()
        .unwrap()
        .parse()
        .unwrap();
    let second: f64 = p
        .lines()
        .nth(2)
        .unwrap()
        .split(',')
        .next()
        .unwrap()
        .parse()
        .unwrap();
    assert!((second / first - 100f64.powf(1.0 / 59.0)).abs() < 1e-12);
    let r = std::fs::read_to_string(d.join("track/receptance.csv")).unwrap();
    assert_eq!(
        r.lines().next().unwrap(),
        "f_hz,mid_span_re,mid_span_im,over_sleeper_re,over_sleeper_im"
    );
    let o = bin()
        .arg("sweep")
        .arg(d.join("s.toml"))
        .args([
            "--set",
            "excitation.speed_kmh=80:120:20",
            "--set",
            "track.loss_angle=0.1,0.3",
            "--out",
        ])
        .arg(d.join("sweep"))
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let s = std::fs::read_to_string(d.join("sweep/sweep.csv")).unwrap();
    assert!(s
        .lines()
        .next()
        .unwrap()
        .starts_with("excitation.speed_kmh,track.loss_angle,car_body_acceleration_m_s2"));
    assert_eq!(s.lines().count(), 1 + 3 * 2);
    std::fs::remove_dir_all(&d).ok();
}
