//! The `railvib` command end to end.
#![cfg(feature = "cli")]
use std::process::Command;

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_railvib"))
}

/// `railvib CMD DIR/FILE --out DIR/OUT EXTRA…`, with `text` written to `DIR/FILE` first.
fn run_in(
    d: &std::path::Path,
    cmd: &str,
    text: &str,
    out: &str,
    extra: &[&str],
) -> std::process::Output {
    let file = d.join(format!("{out}.toml"));
    std::fs::write(&file, text).unwrap();
    bin()
        .arg(cmd)
        .arg(&file)
        .arg("--out")
        .arg(d.join(out))
        .args(extra)
        .output()
        .unwrap()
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
    std::fs::write(d.join("ok.toml"), "[analysis]\nf_max_hz = 50\n").unwrap();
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
    // the track alone has no speed: the file's speed_kmh is refused by name, nothing written
    let o = bin()
        .arg("track")
        .arg(d.join("s.toml"))
        .arg("--out")
        .arg(d.join("track"))
        .output()
        .unwrap();
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("`excitation.speed_kmh`"));
    assert!(!d.join("track").exists());
    std::fs::write(
        d.join("t.toml"),
        "[analysis]\nf_min_hz = 1\nf_max_hz = 100\npoints = 60\nspacing = \"log\"\n",
    )
    .unwrap();
    let o = bin()
        .arg("track")
        .arg(d.join("t.toml"))
        .arg("--out")
        .arg(d.join("track"))
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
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
    // a sweep's rows do not depend on the output grid: the base file without points, spacing
    std::fs::write(
        d.join("w.toml"),
        "[analysis]\nf_min_hz = 1\nf_max_hz = 100\n",
    )
    .unwrap();
    let o = bin()
        .arg("sweep")
        .arg(d.join("w.toml"))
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

/// The slowest speed of the table: `railvib run` finishes with every file, under
/// 10 MB, and says nothing is wrong.
#[test]
fn a_crawling_vehicle_runs_within_the_budget() {
    let d = tmp("crawl");
    let o = run_in(&d, "run", "[excitation]\nspeed_kmh = 0.001\n", "run", &[]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let bytes: u64 = std::fs::read_dir(d.join("run"))
        .unwrap()
        .map(|e| e.unwrap().metadata().unwrap().len())
        .sum();
    assert!(bytes < 10_000_000, "{bytes}");
    let csv = std::fs::read_to_string(d.join("run/psd.csv")).unwrap();
    assert_eq!(csv.lines().count(), 1 + 2000);
    std::fs::remove_dir_all(&d).ok();
}

/// A warning goes to stderr, and the run still succeeds.
#[test]
fn warnings_go_to_stderr() {
    let d = tmp("warn");
    let text = "[excitation]\nspectrum = \"fra-4\"\n[analysis]\npoints = 20\n";
    let o = run_in(&d, "run", text, "run", &[]);
    assert!(o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("railvib: warning:") && err.contains("FRA grade 4"),
        "{err}"
    );
    std::fs::remove_dir_all(&d).ok();
}

fn sweep_cmd(d: &std::path::Path, extra: &[&str]) -> Command {
    let mut c = bin();
    c.arg("sweep")
        .arg(d.join("s.toml"))
        .args([
            "--set",
            "excitation.speed_kmh=40:300:2",
            "--set",
            "track.loss_angle=0.1,0.2",
            "--out",
        ])
        .arg(d.join("out"))
        .args(extra);
    c
}

/// `--shard K/N` files concatenated in order are the whole sweep's file, bit for bit.
#[test]
fn sweep_shards_concatenate_to_the_whole() {
    let d = tmp("shard");
    std::fs::write(d.join("s.toml"), "[analysis]\nf_max_hz = 100\n").unwrap();
    let o = sweep_cmd(&d, &[]).output().unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let full = std::fs::read(d.join("out/sweep.csv")).unwrap();
    let mut cat = Vec::new();
    for k in 1..=3 {
        let o = sweep_cmd(&d, &["--shard", &format!("{k}/3")])
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        cat.extend(std::fs::read(d.join(format!("out/sweep-{k}-of-3.csv"))).unwrap());
    }
    assert!(cat == full);
    let o = sweep_cmd(&d, &["--shard", "4/3"]).output().unwrap();
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("shard"));
    std::fs::remove_dir_all(&d).ok();
}

/// A sweep killed part way and continued with `--resume` writes the bytes of an uninterrupted
/// one, without recomputing the finished cases.
#[test]
fn sweep_resumes_after_a_kill() {
    let d = tmp("resume");
    std::fs::write(d.join("s.toml"), "[analysis]\nf_max_hz = 100\n").unwrap();
    let o = sweep_cmd(&d, &["--serial"]).output().unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let full = std::fs::read(d.join("out/sweep.csv")).unwrap();
    std::fs::remove_file(d.join("out/sweep.csv")).unwrap();
    let partial = d.join("out/sweep.csv.partial");
    let mut child = sweep_cmd(&d, &["--serial"]).spawn().unwrap();
    // kill it once the first batch of rows is on disk
    let t0 = std::time::Instant::now();
    loop {
        let rows = std::fs::read_to_string(&partial).map_or(0, |s| s.lines().count());
        if rows > 1 || t0.elapsed().as_secs() > 120 {
            break;
        }
        std::thread::sleep(std::time::Duration::from_millis(5));
    }
    child.kill().unwrap();
    let _ = child.wait();
    assert!(
        partial.exists() && !d.join("out/sweep.csv").exists(),
        "the sweep finished before it could be interrupted"
    );
    // a copy of the killed run's folder with 300 lines `1,2,3` appended to its partial table
    let g = d.join("garbage");
    std::fs::create_dir_all(g.join("out")).unwrap();
    std::fs::copy(d.join("s.toml"), g.join("s.toml")).unwrap();
    for f in ["sweep.csv.partial", "sweep.csv.resume"] {
        std::fs::copy(d.join("out").join(f), g.join("out").join(f)).unwrap();
    }
    let text = std::fs::read_to_string(&partial).unwrap();
    // the complete rows after the header; a half row merges with the first garbage line
    let rows = text.matches('\n').count() - 1;
    let mut bad = text.clone();
    bad.push_str(&"1,2,3\n".repeat(300));
    std::fs::write(g.join("out/sweep.csv.partial"), bad).unwrap();
    let o = sweep_cmd(&d, &["--serial", "--resume"]).output().unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let msg = String::from_utf8_lossy(&o.stdout);
    assert!(msg.contains("from the interrupted run"), "{msg}");
    let dropped = usize::from(!text.ends_with('\n'));
    assert!(
        msg.contains(&format!("({rows} rows kept, {dropped} lines dropped")),
        "{msg}"
    );
    assert!(std::fs::read(d.join("out/sweep.csv")).unwrap() == full);
    assert!(!partial.exists());
    let o = sweep_cmd(&g, &["--serial", "--resume"]).output().unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let msg = String::from_utf8_lossy(&o.stdout);
    assert!(
        msg.contains(&format!("({rows} rows kept, 300 lines dropped")),
        "{msg}"
    );
    assert!(std::fs::read(g.join("out/sweep.csv")).unwrap() == full);
    std::fs::remove_dir_all(&d).ok();
}

/// `railvib profile` writes `profile.csv` (`x_m,z_m`) of the scenario's band; the same seed
/// gives the same bytes, another seed another profile; a profile too long for the file is
/// refused naming `length`.
#[test]
fn profile_writes_a_reproducible_sample() {
    let d = tmp("profile");
    std::fs::write(
        d.join("s.toml"),
        "[excitation]\nspectrum = \"fra-5\"\n[analysis]\nf_max_hz = 100\n",
    )
    .unwrap();
    let run = |seed: &str, out: &str| {
        bin()
            .arg("profile")
            .arg(d.join("s.toml"))
            .args(["--length", "300", "--seed", seed, "--out"])
            .arg(d.join(out))
            .output()
            .unwrap()
    };
    let o = run("5", "a");
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(run("5", "b").status.success());
    assert!(run("6", "c").status.success());
    let a = std::fs::read_to_string(d.join("a/profile.csv")).unwrap();
    assert_eq!(a.lines().next().unwrap(), "x_m,z_m");
    // 100 km/h and 100 Hz: shortest wavelength 0.2778 m, spacing a quarter of it
    assert_eq!(
        a.lines().count(),
        1 + (300.0f64 / (0.25 * 100.0 / 3.6 / 100.0)).round() as usize
    );
    assert_eq!(a, std::fs::read_to_string(d.join("b/profile.csv")).unwrap());
    assert_ne!(a, std::fs::read_to_string(d.join("c/profile.csv")).unwrap());
    let o = bin()
        .arg("profile")
        .arg(d.join("s.toml"))
        .args(["--length", "1e6", "--out"])
        .arg(d.join("big"))
        .output()
        .unwrap();
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("`length`"));
    assert!(!d.join("big").exists());
    std::fs::remove_dir_all(&d).ok();
}

/// `railvib simulate` writes simulation.json with the keys, psd_estimate.csv,
/// time_history.csv and the pictures, in the fixed and the moving mode, linear and Hertz;
/// hysteretic damping, unknown modes, a short track and too much work are refused by key.
#[test]
fn simulate_writes_its_files_and_refuses_what_it_cannot_do() {
    let d = tmp("simulate");
    let text = "[track]\ndamping = \"viscous\"\n[analysis]\nf_min_hz = 5.0\nf_max_hz = 100.0\n[simulation]\nduration_s = 2.0\nwarm_up_s = 1.0\nsamples = 2\nseed = 4\n";
    let o = run_in(&d, "simulate", text, "out", &[]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let j: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(d.join("out/simulation.json")).unwrap())
            .unwrap();
    assert_eq!(j["mode"], "fixed-contact");
    assert_eq!(j["contact"], "linear");
    assert_eq!(j["samples"], 2);
    assert_eq!(j["seed"], 4);
    for obj in ["std", "std_standard_error", "pem_std"] {
        for k in railvib::time::SIMULATED {
            assert!(j[obj][k].as_f64().unwrap() >= 0.0, "{obj}.{k}");
        }
    }
    assert_eq!(j["loss_of_contact_fraction"].as_array().unwrap().len(), 4);
    assert_eq!(j["pem_unloading_probability"].as_array().unwrap().len(), 4);
    let psd = std::fs::read_to_string(d.join("out/psd_estimate.csv")).unwrap();
    assert!(psd.starts_with(
        "f_hz,car_body_acceleration_m_s2_welch_per_hz,car_body_acceleration_m_s2_pem_per_hz,"
    ));
    let hist = std::fs::read_to_string(d.join("out/time_history.csv")).unwrap();
    assert!(hist.starts_with("t_s,car_body_acceleration_m_s2,"));
    for svg in [
        "psd_estimate_car_body.svg",
        "psd_estimate_wheel1_force.svg",
        "time_history_wheel1_force.svg",
    ] {
        assert!(d.join("out").join(svg).exists(), "{svg}");
    }
    let moving = "[track]\ndamping = \"viscous\"\n[analysis]\nf_min_hz = 5.0\nf_max_hz = 100.0\n[simulation]\nmode = \"moving\"\ncontact = \"hertz\"\nduration_s = 1.0\nwarm_up_s = 0.5\nsamples = 1\n";
    let o = run_in(&d, "simulate", moving, "moving", &[]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let j: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(d.join("moving/simulation.json")).unwrap())
            .unwrap();
    assert_eq!(j["mode"], "moving");
    assert_eq!(j["contact"], "hertz");
    assert!(j["std"]["wheel1_force_n"].as_f64().unwrap() > 0.0);
    for (text, key) in [
        (
            "[analysis]\nf_max_hz = 100.0\n[simulation]\nsamples = 1\n",
            "track.damping",
        ),
        (
            "[track]\ndamping = \"viscous\"\n[simulation]\nmode = \"sliding\"\n",
            "simulation.mode",
        ),
        (
            "[track]\ndamping = \"viscous\"\n[simulation]\ncontact = \"rigid\"\n",
            "simulation.contact",
        ),
        (
            "[track]\ndamping = \"viscous\"\n[analysis]\nf_max_hz = 100.0\n[simulation]\nmode = \"moving\"\nsamples = 1\ntrack_length_m = 100.0\n",
            "simulation.track_length_m",
        ),
        (
            "[track]\ndamping = \"viscous\"\n[analysis]\nf_max_hz = 1000.0\n[simulation]\nmode = \"moving\"\nduration_s = 200.0\nsamples = 8\n",
            "simulation.duration_s",
        ),
        (
            "[track]\ndamping = \"viscous\"\n[simulation]\nsamples = 0\n",
            "simulation.samples",
        ),
        (
            "[track]\ndamping = \"viscous\"\n[simulation]\nduration = 3\n",
            "simulation.duration",
        ),
    ] {
        let o = run_in(&d, "simulate", text, "bad", &[]);
        assert!(!o.status.success(), "{text}");
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(err.contains(&format!("`{key}`")), "{text}: {err}");
        assert!(!d.join("bad").exists());
    }
    std::fs::remove_dir_all(&d).ok();
}

/// `[analysis] receptance_at`: `railvib track` writes the point receptances at those positions
/// (`f_hz,x1_re,x1_im,x2_re,x2_im`), equal to `Track::point_receptance` there (1e-12; here on a
/// Timoshenko rail); a bad position is refused by key.
#[test]
fn track_writes_receptances_at_the_asked_positions() {
    let d = tmp("receptance_at");
    let text = "[track]\nrail_model = \"timoshenko\"\nelements_per_span = 3\n[analysis]\nf_min_hz = 10\nf_max_hz = 2000\npoints = 7\nreceptance_at = [0.1, 1.37]\n";
    std::fs::write(d.join("s.toml"), text).unwrap();
    let o = bin()
        .arg("track")
        .arg(d.join("s.toml"))
        .arg("--out")
        .arg(d.join("track"))
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let r = std::fs::read_to_string(d.join("track/receptance.csv")).unwrap();
    let mut lines = r.lines();
    assert_eq!(lines.next().unwrap(), "f_hz,x1_re,x1_im,x2_re,x2_im");
    let t = railvib::track::Track::<railvib::c64>::new(&railvib::track::TrackParams {
        rail_model: railvib::track::RailModel::Timoshenko,
        elements_per_span: 3,
        ..Default::default()
    })
    .unwrap();
    let mut rows = 0;
    for line in lines {
        let v: Vec<f64> = line.split(',').map(|x| x.parse().unwrap()).collect();
        for (k, x) in [0.1, 1.37].iter().enumerate() {
            let g = t
                .point_receptance(*x, 2.0 * std::f64::consts::PI * v[0])
                .unwrap();
            let got = railvib::c64::new(v[1 + 2 * k], v[2 + 2 * k]);
            assert!(
                (got - g).norm() <= 1e-12 * g.norm(),
                "{} Hz at {x}: {got} vs {g}",
                v[0]
            );
        }
        rows += 1;
    }
    assert_eq!(rows, 7);
    std::fs::write(
        d.join("bad.toml"),
        "[analysis]\nreceptance_at = [0.1, inf]\n",
    )
    .unwrap();
    let o = bin()
        .arg("track")
        .arg(d.join("bad.toml"))
        .arg("--out")
        .arg(d.join("bad"))
        .output()
        .unwrap();
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("`analysis.receptance_at`"));
    assert!(!d.join("bad").exists());
    std::fs::remove_dir_all(&d).ok();
}
