//! `railvib track` on a `[track.pattern]` lists the frequencies its cyclic reduction declined
//! (issue 26): an undamped pattern (ν = 0) has waves on the unit circle in its pass bands,
//! where the reduction cannot converge and the transfer matrix `S` solves the chain instead —
//! as the coupled model on a pattern reports them (`Transfer::fallback`).

use railvib::c64;
use railvib::study::Scenario;
use std::path::Path;

/// One plain span (so that the uniform track, solved through `S` at every frequency, is the
/// oracle of the fallback rows), undamped, over pass and stop bands.
const UNDAMPED: &str = "[track]\nloss_angle = 0.0\n[track.pattern]\nspans = 1\n\
[analysis]\nf_min_hz = 5.0\nf_max_hz = 900.0\npoints = 24\nreceptance_at = [0.0, 0.2]\n";

fn scenario(text: &str) -> Scenario {
    Scenario::from_toml_str(text, "fallback-test", Path::new(".")).unwrap()
}

/// Undamped: some frequencies fall back and some do not (the stop bands, where every wave
/// decays, are the reduction's); each listed one is a row's frequency, with the reduction's
/// reason; its row is the transfer matrix's answer (the uniform track's receptances, which go
/// through `S`, to 1e-9: rounding of two assemblies of the same cell, measured below 1e-12
/// on the damped track in `pattern_track::uniform_pattern_gives_the_uniform_tracks_waves`).
/// `fallbacks.csv` lists them, one line each. Damped (ν = 0.2, the default), none.
#[test]
fn an_undamped_pattern_lists_its_fallbacks() {
    let t = scenario(UNDAMPED).track_tables::<c64>().unwrap();
    let uniform = scenario(&UNDAMPED.replace("[track.pattern]\nspans = 1\n", ""))
        .track_tables::<c64>()
        .unwrap();
    assert!(!t.fallbacks.is_empty(), "no fallback");
    assert!(
        t.fallbacks.len() < t.receptance.len(),
        "every frequency fell back: {}",
        t.fallbacks.len()
    );
    for f in &t.fallbacks {
        let f_hz = f.omega / (2.0 * std::f64::consts::PI);
        let i = t
            .receptance
            .iter()
            .position(|row| (row[0] / f_hz - 1.0).abs() < 1e-12)
            .unwrap_or_else(|| panic!("{f_hz} Hz is not a row"));
        assert!(f.reason.contains("cyclic reduction"), "{}", f.reason);
        for k in [1, 3] {
            let got = c64::new(t.receptance[i][k], t.receptance[i][k + 1]);
            let want = c64::new(uniform.receptance[i][k], uniform.receptance[i][k + 1]);
            assert!(
                (got - want).norm() <= 1e-9 * want.norm(),
                "{f_hz} Hz: {got} vs the uniform track's {want}"
            );
        }
    }
    let dir = std::env::temp_dir().join(format!("railvib-fallbacks-{}", std::process::id()));
    t.write(&dir).unwrap();
    let csv = std::fs::read_to_string(dir.join("fallbacks.csv")).unwrap();
    let mut lines = csv.lines();
    assert_eq!(lines.next(), Some("f_hz,omega_rad_s,reason"));
    let listed: Vec<f64> = lines
        .map(|l| l.split(',').next().unwrap().parse().unwrap())
        .collect();
    assert_eq!(listed.len(), t.fallbacks.len());
    for (f, l) in t.fallbacks.iter().zip(&listed) {
        assert!((f.omega / (2.0 * std::f64::consts::PI) / l - 1.0).abs() < 1e-15);
    }
    std::fs::remove_dir_all(&dir).ok();
    let damped = scenario(&UNDAMPED.replace("loss_angle = 0.0", "loss_angle = 0.2"))
        .track_tables::<c64>()
        .unwrap();
    assert!(damped.fallbacks.is_empty(), "{:?}", damped.fallbacks);
}
