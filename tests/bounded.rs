//! Bounded work at every accepted input (the σ quadrature against the converged-grid oracle,
//! slow speeds, the budget, output sizes), messages a person can act on, warnings, and sweeps
//! that stream, resume and split into shards.

use railvib::c64;
use railvib::coupled::Response;
use railvib::stats::Psd;
use railvib::study::{run_responses, Scenario, Sweep, SweepFile};
use railvib::Error;

fn parse(text: &str) -> railvib::Result<Scenario> {
    Scenario::from_toml_str(text, "test.toml", std::path::Path::new("."))
}

/// σ of every run response by the trapezoidal rule on `sc.converged_grid()` — today's method
/// before the quadrature, the oracle here — computed in chunks so that memory stays small.
fn oracle_sigmas(sc: &Scenario) -> Vec<f64> {
    let grid = sc.converged_grid();
    let model = sc.model::<c64>().unwrap();
    let spec = sc.spectrum.as_dyn();
    let resp: Vec<Response> = run_responses().into_iter().map(|r| r.0).collect();
    let mut var = vec![0.0; resp.len()];
    let mut start = 0;
    while start + 1 < grid.len() {
        let end = (start + 100_000).min(grid.len() - 1);
        let part = &grid[start..=end];
        let p = railvib::coupled::sweep::psds(
            &model,
            spec.as_ref(),
            sc.speed,
            part,
            &resp,
            true,
            &|_, _| {},
        )
        .unwrap();
        for (v, psd) in var.iter_mut().zip(&p.psds) {
            *v += railvib::stats::trapezoid(&psd.omega, &psd.values);
        }
        start = end;
    }
    var.into_iter().map(f64::sqrt).collect()
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

/// The quadrature's σ (default density 0.5) against the trapezoidal rule on the converged grid
/// at density 5 (error about 1e-8…1e-7 there, measured against density 2 and 10), for every
/// response, across 10–600 km/h and at 1 and 0.1 km/h on narrower bands (the oracle's grid
/// grows as 1/V). Tolerance 1e-6 relative, the issue's; the rail displacements of the slow
/// cases are far below every other response and are held to the same.
#[test]
fn quadrature_sigma_equals_the_converged_grid_oracle() {
    for (kmh, band) in [
        (10.0, (0.5, 1000.0)),
        (100.0, (0.5, 1000.0)),
        (300.0, (0.5, 1000.0)),
        (600.0, (0.5, 1000.0)),
        (1.0, (0.5, 20.0)),
        (0.1, (0.5, 2.0)),
    ] {
        let sc = parse(&format!(
            "[excitation]\nspeed_kmh = {kmh}\n[analysis]\nf_min_hz = {}\nf_max_hz = {}\npoints = 50\n",
            band.0, band.1
        ))
        .unwrap();
        let r = sc.run::<c64>(true, &|_, _| {}).unwrap();
        let oracle = oracle_sigmas(&sc.with_grid_density(5.0));
        for ((name, got), want) in r.stds().into_iter().zip(oracle) {
            assert!(
                rel(got, want) < 1e-6,
                "{kmh} km/h {band:?} {name}: quadrature {got} vs oracle {want} ({:.2e})",
                rel(got, want)
            );
        }
    }
}

/// At a crawl the lags decorrelate the wheels: σ² tends to the sum over wheels of
/// `∫ S̃ |H_j|²`, a smooth integrand whose trapezoidal rule on a fine log grid is the oracle
/// (the cross terms left are of order 1/(ω τ) ~ 1e-7 at 0.001 km/h). It is an oracle of the
/// quadrature (Filon's panels, the lags' limit V → 0), not of the transfers: it sums the
/// library's own `sweep::transfers`.
#[test]
fn crawling_vehicle_has_incoherent_wheels() {
    let sc = parse("[excitation]\nspeed_kmh = 0.001\n[analysis]\npoints = 50\n").unwrap();
    let r = sc.run::<c64>(true, &|_, _| {}).unwrap();
    let f = railvib::stats::log_grid(0.5, 1000.0, 200_000);
    let model = sc.model::<c64>().unwrap();
    let tr = railvib::coupled::sweep::transfers(&model, &f, true, &|_, _| {}).unwrap();
    let spec = sc.spectrum.as_dyn();
    for (resp, name) in run_responses() {
        let vals: Vec<f64> = tr
            .iter()
            .map(|t| {
                let s = spec.temporal_psd(t.omega, sc.speed) * resp.psd_factor(t.omega);
                t.h.row(resp.row())
                    .iter()
                    .map(|z| z.norm_sqr())
                    .sum::<f64>()
                    * s
            })
            .collect();
        let omega: Vec<f64> = tr.iter().map(|t| t.omega).collect();
        let want = railvib::stats::trapezoid(&omega, &vals).sqrt();
        let got = r.sigma(resp).unwrap();
        assert!(rel(got, want) < 1e-6, "{name}: {got} vs incoherent {want}");
    }
}

fn dir_bytes(d: &std::path::Path) -> u64 {
    std::fs::read_dir(d)
        .unwrap()
        .map(|e| e.unwrap().metadata().unwrap().len())
        .sum()
}

/// The speeds of the table: the work does not grow as the speed falls (the same
/// initial panels at 10, 1, 0.1 and 0.001 km/h, and no more refinement than at 10 km/h, within
/// what the budget counts), the σ converged, and the outputs stay under 10 MB with every
/// picture line at most 2000 vertices.
#[test]
fn slow_speeds_stay_within_the_budget() {
    let mut solves = Vec::new();
    for kmh in [10.0, 1.0, 0.1, 0.001] {
        let sc = parse(&format!("[excitation]\nspeed_kmh = {kmh}\n")).unwrap();
        let w = sc.work().unwrap();
        assert!(w.seconds() <= railvib::study::WORK_BUDGET_S, "{kmh}: {w:?}");
        let r = sc.run::<c64>(true, &|_, _| {}).unwrap();
        assert!(r.integrals.converged, "{kmh}");
        assert!(r.integrals.solves >= w.quadrature_solves, "{kmh}");
        assert!(
            r.integrals.solves <= w.quadrature_solves + w.refinement_solves,
            "{kmh}: {} solves",
            r.integrals.solves
        );
        if let Some(first) = solves.first() {
            assert!(
                r.integrals.solves + r.psds[0].omega.len() <= *first,
                "{kmh}"
            );
        }
        assert!(r.integrals.std.iter().all(|s| s.is_finite() && *s > 0.0));
        solves.push(r.integrals.solves + r.psds[0].omega.len());
        let d = std::env::temp_dir().join(format!("railvib-bounded-{kmh}-{}", std::process::id()));
        r.write(&d).unwrap();
        let bytes = dir_bytes(&d);
        assert!(bytes < 10_000_000, "{kmh} km/h: {bytes} bytes");
        for svg in ["car_body_acceleration.svg", "wheel1_force.svg"] {
            let text = std::fs::read_to_string(d.join(svg)).unwrap();
            let longest = text
                .split("points=\"")
                .skip(1)
                .map(|p| p.split('"').next().unwrap_or("").split_whitespace().count())
                .max()
                .unwrap_or(0);
            assert!(longest <= 2000, "{kmh} km/h {svg}: {longest} vertices");
        }
        std::fs::remove_dir_all(&d).ok();
    }
}

/// The largest output grid still writes under 10 MB.
#[test]
fn the_largest_output_grid_fits_in_ten_megabytes() {
    let sc = parse(&format!(
        "[analysis]\npoints = {}\nbands = [[0.5, 20.0], [20.0, 1000.0]]\n",
        railvib::study::scenario::MAX_POINTS
    ))
    .unwrap();
    let r = sc.run::<c64>(true, &|_, _| {}).unwrap();
    let d = std::env::temp_dir().join(format!("railvib-bounded-max-{}", std::process::id()));
    r.write(&d).unwrap();
    assert!(dir_bytes(&d) < 10_000_000, "{} bytes", dir_bytes(&d));
    std::fs::remove_dir_all(&d).ok();
}

/// The output grid is the user's: psd.csv has `points` rows on it, whatever the speed, and its
/// values are the PEM PSD at those frequencies.
#[test]
fn psd_csv_is_on_the_users_grid() {
    let sc = parse("[excitation]\nspeed_kmh = 1\n[analysis]\npoints = 300\nspacing = \"linear\"\n")
        .unwrap();
    let r = sc.run::<c64>(false, &|_, _| {}).unwrap();
    let g = sc.grid();
    assert_eq!(g.len(), 300);
    assert_eq!(r.psds[0].f_hz().len(), 300);
    let model = sc.model::<c64>().unwrap();
    let direct: Psd = model
        .psd(
            sc.spectrum.as_dyn().as_ref(),
            sc.speed,
            &g[..5],
            &[Response::WheelForce(0)],
        )
        .unwrap()
        .psds
        .remove(0);
    for k in 0..5 {
        assert_eq!(r.psds[10].values[k], direct.values[k]);
    }
}

/// What the budget refuses, up front, naming the key and the estimate.
#[test]
fn over_budget_scenarios_are_refused_with_the_key() {
    for (text, key) in [
        (
            "[analysis]\nmodel = \"fem\"\nfem_margin = 2000.0\n[track]\nelements_per_span = 8\n",
            "analysis.fem_margin",
        ),
        (
            "[analysis]\ngrid_density = 100\nf_min_hz = 1e-6\nf_max_hz = 1e5\n",
            "analysis.grid_density",
        ),
        ("[analysis]\npoints = 20000\n", "analysis.points"),
    ] {
        match parse(text) {
            Err(Error::Scenario { key: k, reason, .. }) => {
                assert_eq!(k, key, "{text}: {reason}");
                assert!(
                    reason.contains("budget") || reason.contains("2..=10000"),
                    "{reason}"
                );
            }
            other => panic!("{text}: {other:?}"),
        }
    }
    // a field-edited scenario over the budget is refused by run itself
    let mut sc = Scenario::paper();
    sc.analysis.grid_density = 100.0;
    sc.analysis.f_min_hz = 1e-9;
    sc.analysis.f_max_hz = 1e5;
    assert!(matches!(
        sc.run::<c64>(false, &|_, _| {}),
        Err(Error::Scenario { .. })
    ));
}

/// Every error of the scenario reader names its key and says what is accepted.
#[test]
fn messages_name_the_key_and_what_is_accepted() {
    for (text, key, accepted) in [
        (
            "[excitation]\nspectrum = 3\n",
            "excitation.spectrum",
            "\"fra-1\"",
        ),
        (
            "[excitation]\nspectrum = \"fra-7\"\n",
            "excitation.spectrum",
            "\"german-low\"",
        ),
        (
            "[excitation]\nspectrum = { file = \"x.csv\" }\n",
            "excitation.spectrum",
            "{ table = \"file.csv\" }",
        ),
        (
            "[excitation]\nspectrum = { table = \"no-such.csv\" }\n",
            "excitation.spectrum",
            "two columns",
        ),
        (
            "[excitation]\nspectrum = [1, 2]\n",
            "excitation.spectrum",
            "wavenumber in rad/m",
        ),
        (
            "[analysis]\npoints = \"many\"\n",
            "analysis.points",
            "integer",
        ),
        ("[analysis]\npoints = 1\n", "analysis.points", "2..=10000"),
        (
            "[analysis]\nspacing = \"cubic\"\n",
            "analysis.spacing",
            "\"linear\"",
        ),
        (
            "[analysis]\nmodel = \"beam\"\n",
            "analysis.model",
            "\"symplectic\"",
        ),
        (
            "[analysis]\nf_max_hz = \"high\"\n",
            "analysis.f_max_hz",
            "expected a number",
        ),
        (
            "[analysis]\nbands = [[1.0]]\n",
            "analysis.bands",
            "[lo, hi]",
        ),
        (
            "[excitation]\nspeed_kmh = 0\n",
            "excitation.speed_kmh",
            "> 0",
        ),
        (
            "[track]\nelements_per_span = 1.5\n",
            "track.elements_per_span",
            "integer",
        ),
        (
            "[track]\nloss_angle = \"x\"\n",
            "track.loss_angle",
            "expected a number",
        ),
        ("[vehicle]\nbogie_mass = -1\n", "vehicle.bogie_mass", "> 0"),
        ("[nonsense]\nx = 1\n", "nonsense", "vehicle"),
    ] {
        let msg = match parse(text) {
            Err(e) => e.to_string(),
            Ok(_) => panic!("{text} was accepted"),
        };
        assert!(msg.contains(&format!("`{key}`")), "{text}: {msg}");
        assert!(msg.contains(accepted), "{text}: {msg}");
    }
}

/// A band beyond a spectrum's stated wavelengths warns, on stderr and in summary.json.
#[test]
fn extrapolated_spectra_warn() {
    let fra = parse("[excitation]\nspectrum = \"fra-5\"\n").unwrap();
    let w = fra.warnings();
    assert_eq!(w.len(), 1, "{w:?}");
    assert!(
        w[0].contains("1.5000 m") && w[0].contains("FRA grade 5"),
        "{w:?}"
    );
    assert!(parse("").unwrap().warnings().is_empty());
    let fast = parse("[excitation]\nspeed_kmh = 600\n[analysis]\npoints = 50\n").unwrap();
    assert!(
        fast.warnings()[0].contains("300.0000 m"),
        "{:?}",
        fast.warnings()
    );
    let r = fast.run::<c64>(false, &|_, _| {}).unwrap();
    assert_eq!(r.summary_json()["warnings"].as_array().unwrap().len(), 1);
    let slow_fra =
        parse("[excitation]\nspectrum = \"fra-6\"\nspeed_kmh = 10\n[analysis]\nf_min_hz = 0.02\n")
            .unwrap();
    assert_eq!(slow_fra.warnings().len(), 1, "{:?}", slow_fra.warnings());
}

fn small_sweep() -> Sweep {
    let base = parse("[analysis]\nf_max_hz = 200\n").unwrap();
    Sweep::new(
        &base,
        &[
            "excitation.speed_kmh=60:200:20".into(),
            "track.loss_angle=0.1,0.3".into(),
        ],
    )
    .unwrap()
}

fn table(
    sweep: &Sweep,
    range: std::ops::Range<usize>,
    header: bool,
    path: &std::path::Path,
) -> Vec<u8> {
    let (mut f, done) =
        SweepFile::open(path, &sweep.header(), header, range.clone(), "id", false).unwrap();
    assert_eq!(done.kept, 0);
    sweep
        .stream::<c64>(range, true, &|_, _| {}, &mut |_, r| f.push(&r.unwrap()))
        .unwrap();
    f.finish().unwrap();
    std::fs::read(path).unwrap()
}

/// Shards are disjoint, contiguous and cover the sweep; their files concatenated in order are
/// the whole sweep's, bit for bit, for every number of parts up to more parts than cases.
#[test]
fn shards_concatenate_to_the_full_sweep() {
    let sweep = small_sweep();
    assert_eq!(sweep.len(), 16);
    let d = std::env::temp_dir().join(format!("railvib-shard-{}", std::process::id()));
    let full = table(&sweep, 0..sweep.len(), true, &d.join("full.csv"));
    let collected = sweep.run::<c64>(false, &|_, _| {}).unwrap();
    assert_eq!(collected.rows.len(), 16);
    for n in [1, 2, 3, 7, 16, 20] {
        let mut cat = Vec::new();
        let mut next = 0;
        for k in 1..=n {
            let r = sweep.shard(k, n).unwrap();
            assert_eq!(r.start, next);
            next = r.end;
            cat.extend(table(
                &sweep,
                r.clone(),
                k == 1,
                &d.join(format!("s-{k}-{n}.csv")),
            ));
        }
        assert_eq!(next, sweep.len());
        assert!(
            cat == full,
            "{n} shards:\n{}\n---\n{}",
            String::from_utf8_lossy(&cat),
            String::from_utf8_lossy(&full)
        );
    }
    assert!(sweep.shard(0, 3).is_err() && sweep.shard(4, 3).is_err());
    std::fs::remove_dir_all(&d).ok();
}

/// An interrupted table (some rows, then half a row) resumes to the same bytes as an
/// uninterrupted run; a partial table of another sweep is refused.
#[test]
fn resume_gives_the_bytes_of_an_uninterrupted_sweep() {
    let sweep = small_sweep();
    let d = std::env::temp_dir().join(format!("railvib-resume-{}", std::process::id()));
    let full = table(&sweep, 0..sweep.len(), true, &d.join("full.csv"));
    for stop in [0usize, 1, 5, 15] {
        let path = d.join(format!("sweep-{stop}.csv"));
        {
            let (mut f, _) =
                SweepFile::open(&path, &sweep.header(), true, 0..sweep.len(), "id", false).unwrap();
            sweep
                .stream::<c64>(0..stop, false, &|_, _| {}, &mut |_, r| f.push(&r.unwrap()))
                .unwrap();
            // dropped without finish: the process died; and half a row made it to disk
        }
        let partial = d.join(format!("sweep-{stop}.csv.partial"));
        let mut bytes = std::fs::read(&partial).unwrap();
        bytes.extend_from_slice(b"123.0,0.1,4.5");
        std::fs::write(&partial, bytes).unwrap();
        assert!(matches!(
            SweepFile::open(&path, &sweep.header(), true, 0..sweep.len(), "other", true),
            Err(Error::InvalidInput { name: "resume", .. })
        ));
        let (mut f, done) =
            SweepFile::open(&path, &sweep.header(), true, 0..sweep.len(), "id", true).unwrap();
        assert_eq!(done.kept, stop);
        // the half row is dropped (and a partial of stop 0 holds only the header and it)
        assert_eq!(done.dropped, 1);
        sweep
            .stream::<c64>(done.kept..sweep.len(), true, &|_, _| {}, &mut |_, r| {
                f.push(&r.unwrap())
            })
            .unwrap();
        f.finish().unwrap();
        assert!(
            std::fs::read(&path).unwrap() == full,
            "stopped after {stop}"
        );
        assert!(!partial.exists() && !d.join(format!("sweep-{stop}.csv.resume")).exists());
    }
    std::fs::remove_dir_all(&d).ok();
}

/// The key and reason of a scenario refused by `railvib simulate`'s budget (pure arithmetic:
/// nothing is built), or `None` when it is within the budget.
fn simulate_refusal(text: &str) -> Option<(String, String)> {
    let sc = parse(text).unwrap();
    match sc.check_simulate_budget() {
        Ok(()) => None,
        Err(Error::Scenario { key, reason, .. }) => Some((key, reason)),
        Err(e) => panic!("{text}: {e}"),
    }
}

/// The estimate `about X s` of a budget message, which must exceed the budget it is compared
/// with (enough digits that the two differ).
fn estimate_in(reason: &str) -> f64 {
    let after = reason
        .split("about ")
        .nth(1)
        .unwrap_or_else(|| panic!("{reason}"));
    after
        .split(' ')
        .next()
        .unwrap()
        .parse()
        .unwrap_or_else(|_| panic!("{reason}"))
}

const VISCOUS: &str = "[track]\ndamping = \"viscous\"\n";

/// The time-domain cases, each refused by the key whose value makes it impossible
/// (with the estimate, what to lower, and no internal names), or bounded: estimated within the
/// budget and with at most `MAX_SAMPLE_STEPS` steps a sample (what a sample holds).
#[test]
fn the_time_domain_is_refused_by_the_key_that_drives_it() {
    use railvib::study::budget::{MAX_SAMPLE_STEPS, SIMULATE_BUDGET_S};
    let moving = |len: &str, extra: &str| {
        format!("{VISCOUS}[analysis]\nf_min_hz = 2.0\nf_max_hz = 200.0\n[simulation]\nmode = \"moving\"\ntrack_length_m = {len}\nduration_s = 1.0\nsamples = 1\n{extra}")
    };
    for (text, key) in [
        (moving("20000.0", ""), "simulation.track_length_m"),
        (
            format!("{VISCOUS}[simulation]\nduration_s = 1000.0\nsamples = 1\n"),
            "simulation.duration_s",
        ),
        (
            format!("{VISCOUS}[simulation]\nduration_s = 380.0\nsamples = 8\n"),
            "simulation.duration_s",
        ),
        (
            format!("{VISCOUS}[simulation]\nduration_s = 1e308\n"),
            "simulation.duration_s",
        ),
        (
            format!("{VISCOUS}[simulation]\nduration_s = 3000.0\n"),
            "simulation.duration_s",
        ),
        (
            format!("{VISCOUS}[simulation]\ntime_step_s = 1e-300\n"),
            "simulation.time_step_s",
        ),
        (
            format!("{VISCOUS}[simulation]\nwarm_up_s = 1e6\nsamples = 1\n"),
            "simulation.warm_up_s",
        ),
        (
            format!("{VISCOUS}[simulation]\nduration_s = 60.0\nsamples = 100\n"),
            "simulation.samples",
        ),
        (
            format!("{VISCOUS}[analysis]\nf_max_hz = 1e5\n[simulation]\nduration_s = 1.0\nsamples = 1\n"),
            "analysis.f_max_hz",
        ),
    ] {
        let (k, reason) = simulate_refusal(&text).unwrap_or_else(|| panic!("{text} accepted"));
        assert_eq!(k, key, "{text}: {reason}");
        assert!(reason.contains("lower") || reason.contains("raise"), "{reason}");
        assert!(!reason.contains("length ="), "{reason}");
        if reason.contains("budget") {
            assert!(estimate_in(&reason) > SIMULATE_BUDGET_S, "{reason}");
        } else {
            assert!(reason.contains("steps per sample"), "{reason}");
        }
        // and simulate itself refuses it the same way, before building anything
        let sc = parse(&text).unwrap();
        match sc.simulate(false, &|_, _| {}) {
            Err(Error::Scenario { key: k, .. }) => assert_eq!(k, key),
            other => panic!("{text}: {other:?}"),
        }
    }
    // bounded: the 2000 m moving track of the issue (85 s wall, 42 CPU-s, at 0.5 % of the old
    // step cap) is estimated within the budget; so are Hertz at moving points with the
    // defaults and a fixed-contact sample at the per-sample cap
    for text in [
        moving("2000.0", ""),
        format!("{VISCOUS}[simulation]\nmode = \"moving\"\ncontact = \"hertz\"\nsamples = 2\n"),
        format!("{VISCOUS}[simulation]\nduration_s = 100.0\nsamples = 1\n"),
    ] {
        assert_eq!(simulate_refusal(&text), None, "{text}");
        let w = parse(&text).unwrap().simulate_work();
        assert!(w.seconds() <= SIMULATE_BUDGET_S, "{text}: {w:?}");
        assert!(w.steps_per_sample <= MAX_SAMPLE_STEPS, "{text}: {w:?}");
    }
}

/// The paper's Monte Carlo case (8 samples of 60 s after 1.5 s resolving 1000 Hz, fixed
/// contact) and the README's simulate examples are accepted by the budget; the paper's case
/// is estimated within it with room (above half the budget, so that a model of the step's
/// cost cut in half would show here).
#[test]
fn the_papers_monte_carlo_case_stays_accepted() {
    use railvib::study::budget::SIMULATE_BUDGET_S;
    let paper = format!("{VISCOUS}[simulation]\nduration_s = 60.0\nwarm_up_s = 1.5\nsamples = 8\n");
    assert_eq!(simulate_refusal(&paper), None);
    let w = parse(&paper).unwrap().simulate_work();
    assert!(
        w.seconds() > 0.5 * SIMULATE_BUDGET_S && w.seconds() <= SIMULATE_BUDGET_S,
        "{w:?}: {} s",
        w.seconds()
    );
    for text in [
        format!("{VISCOUS}[analysis]\nf_max_hz = 100.0\n[simulation]\nsamples = 1\n"),
        format!("{VISCOUS}[analysis]\nf_min_hz = 5.0\nf_max_hz = 100.0\n[simulation]\nmode = \"moving\"\ncontact = \"hertz\"\nduration_s = 1.0\nwarm_up_s = 0.5\nsamples = 1\n"),
        format!("{VISCOUS}[simulation]\n"),
    ] {
        assert_eq!(simulate_refusal(&text), None, "{text}");
    }
}

/// `railvib track` under the same limits: 10 000 points at 100 positions (a 50 MB
/// `receptance.csv`) refused naming `analysis.receptance_at`; a pattern's default positions
/// (two per span) naming `track.pattern.spans`; work beyond the budget naming its key; the
/// estimate in the message above the budget. Refused before anything is solved.
#[test]
fn track_is_refused_beyond_its_budget_and_output_size() {
    use railvib::study::budget::{MAX_OUTPUT_BYTES, WORK_BUDGET_S};
    let positions: Vec<String> = (0..100)
        .map(|i| format!("{:.3}", 0.006 * i as f64))
        .collect();
    let at = format!("receptance_at = [{}]\n", positions.join(", "));
    let refusal = |text: &str| -> Option<(String, String)> {
        let sc = parse(text).unwrap();
        match sc.track_tables::<c64>() {
            Ok(_) => None,
            Err(Error::Scenario { key, reason, .. }) => Some((key, reason)),
            Err(e) => panic!("{text}: {e}"),
        }
    };
    let big = format!("[analysis]\npoints = 10000\n{at}");
    let (k, reason) = refusal(&big).unwrap();
    assert_eq!(k, "analysis.receptance_at", "{reason}");
    assert!(reason.contains("MB"), "{reason}");
    let w = parse(&big).unwrap().track_work().unwrap();
    assert!(w.receptance_bytes() > MAX_OUTPUT_BYTES, "{w:?}");
    // 2000 points at 100 positions: 10 MB would not fit either; 1000 do
    let fits = parse(&format!("[analysis]\npoints = 1000\n{at}")).unwrap();
    assert!(fits.check_track_budget().is_ok());
    assert!(fits.track_work().unwrap().receptance_bytes() <= MAX_OUTPUT_BYTES);
    // the work: 64 Timoshenko elements at 100 positions over 5000 points
    let slow = format!("[track]\nrail_model = \"timoshenko\"\nelements_per_span = 64\n[analysis]\nf_min_hz = 10.0\nf_max_hz = 100.0\npoints = 5000\n{at}");
    match parse(&slow) {
        // the reader's own run budget may refuse it first: by name too
        Err(Error::Scenario { key, .. }) => assert_eq!(key, "track.elements_per_span"),
        Err(e) => panic!("{e}"),
        Ok(sc) => {
            let w = sc.track_work().unwrap();
            assert!(w.seconds() > WORK_BUDGET_S, "{w:?}");
            let (k, reason) = refusal(&slow).unwrap();
            assert!(
                k == "analysis.receptance_at" || k == "track.elements_per_span",
                "{k}: {reason}"
            );
            assert!(estimate_in(&reason) > WORK_BUDGET_S, "{reason}");
        }
    }
}

/// Every output of a command at its limits stays under 10 MB: `psd.csv` at 10 000 points is
/// checked by `the_largest_output_grid_fits_in_ten_megabytes`; `time_history.csv` at
/// `MAX_HISTORY_ROWS` rows of eight numbers; `receptance.csv` at the track budget's largest
/// table (the estimate's 25 bytes a number against the longest number written, 24 bytes and a
/// separator).
#[test]
fn outputs_at_their_limits_stay_under_ten_megabytes() {
    use railvib::study::budget::{BYTES_PER_NUMBER, MAX_OUTPUT_BYTES};
    let history = railvib::study::simulate::MAX_HISTORY_ROWS as f64 * 8.0 * BYTES_PER_NUMBER;
    assert!(history <= MAX_OUTPUT_BYTES, "{history}");
    // the CSV writer's `{:?}`: the shortest digits that round-trip, an exponent when small
    let longest = format!("{:?},", -1.2345678901234567e-100_f64);
    assert!(longest.len() as f64 <= BYTES_PER_NUMBER, "{longest}");
}

/// The run's budget message prints enough digits that the estimate differs from the budget.
#[test]
fn budget_messages_show_the_estimate_beyond_the_budget() {
    use railvib::study::WORK_BUDGET_S;
    for text in [
        "[track.pattern]\nspans = 42\n",
        "[analysis]\nmodel = \"fem\"\nfem_margin = 2000.0\n[track]\nelements_per_span = 8\n",
        "[track]\nelements_per_span = 64\n",
    ] {
        match parse(text) {
            Err(Error::Scenario { key, reason, .. }) => {
                assert!(reason.contains("budget"), "{text}: {reason}");
                assert!(estimate_in(&reason) > WORK_BUDGET_S, "{text}: {reason}");
                assert!(
                    key.starts_with("track.") || key.starts_with("analysis."),
                    "{key}"
                );
            }
            Ok(sc) => {
                // within the budget by the estimate: then the estimate is what the run measures
                // (bench_report --budget), here only that it is within it
                assert!(sc.work().unwrap().seconds() <= WORK_BUDGET_S, "{text}");
            }
            Err(e) => panic!("{text}: {e}"),
        }
    }
}

/// The track budget's size of a pattern's cell (what its cost per solve is fitted on) is the
/// cell's own number of dofs, counted by building the cell: rail nodes (two dofs each), a
/// sleeper and a ballast mass per span (a mutation run found `2 n` of the sleepers and ballast
/// masses changed to `2 + n` unnoticed).
#[test]
fn the_track_budget_counts_the_pattern_cells_dofs() {
    use railvib::track::{pattern::Pattern, TrackParams};
    for (spans, e) in [(3usize, 1usize), (10, 1), (10, 2), (20, 1)] {
        let sc = parse(&format!(
            "[track]\nelements_per_span = {e}\n[track.pattern]\nspans = {spans}\n[analysis]\nf_max_hz = 100.0\npoints = 100\n"
        ))
        .unwrap();
        let span = TrackParams {
            elements_per_span: e,
            ..TrackParams::default()
        };
        let dofs = Pattern::new(vec![span; spans])
            .unwrap()
            .cell::<c64>()
            .unwrap()
            .dofs();
        let w = sc.track_work().unwrap();
        assert!(
            w.per_solve.contains(&format!("({dofs} dofs per cell)")),
            "{spans} spans of {e} elements: the cell has {dofs} dofs; the budget says {}",
            w.per_solve
        );
    }
}
