//! No key ignored: for every subcommand that reads a scenario (`run`, `track`, `sweep`,
//! `simulate`, `profile`, through the library functions the CLI calls) and every scenario key,
//! setting the key changes the command's output or the command refuses it by name. The keys
//! are listed here; a key of the scenario's resolved JSON or of its documented list that this
//! list lacks fails the test, so that no key is added unchecked.
use railvib::study::{Command, Scenario, Sweep};
use railvib::{c64, Error};
use std::collections::BTreeSet;
use std::path::Path;

const COMMANDS: [Command; 5] = [
    Command::Run,
    Command::Track,
    Command::Sweep,
    Command::Simulate,
    Command::Profile,
];

/// A key's test: `context` (TOML) written in both scenarios, `value` (TOML, the key's
/// non-default value with its section) in the second only; for the commands `only` (every one
/// when empty).
struct Case {
    key: &'static str,
    context: &'static str,
    value: &'static str,
    only: &'static [Command],
}

const fn case(key: &'static str, context: &'static str, value: &'static str) -> Case {
    Case {
        key,
        context,
        value,
        only: &[],
    }
}

const PATTERN: &str =
    "[track.pattern]\nspans = 2\n[[track.pattern.sleepers]]\nspan = 2\nballast_stiffness = 4.8e6\n";
const PLAIN_PATTERN: &str = "[track.pattern]\nspans = 2\n[[track.pattern.sleepers]]\nspan = 2\n";

/// Every scenario key, with a value that differs from its default (and the context it is read
/// in, where it is read only under another key; such a key is tested without it too).
fn cases() -> Vec<Case> {
    use Command::*;
    let mut c = vec![
        case(
            "vehicle.car_body_mass",
            "",
            "[vehicle]\ncar_body_mass = 30000.0",
        ),
        case(
            "vehicle.car_body_pitch_inertia",
            "",
            "[vehicle]\ncar_body_pitch_inertia = 2.0e6",
        ),
        case("vehicle.bogie_mass", "", "[vehicle]\nbogie_mass = 3300.0"),
        case(
            "vehicle.bogie_pitch_inertia",
            "",
            "[vehicle]\nbogie_pitch_inertia = 3000.0",
        ),
        case(
            "vehicle.wheelset_mass",
            "",
            "[vehicle]\nwheelset_mass = 1500.0",
        ),
        case(
            "vehicle.secondary_stiffness",
            "",
            "[vehicle]\nsecondary_stiffness = 9.0e5",
        ),
        case(
            "vehicle.secondary_damping",
            "",
            "[vehicle]\nsecondary_damping = 1.2e5",
        ),
        case(
            "vehicle.primary_stiffness",
            "",
            "[vehicle]\nprimary_stiffness = 1.3e6",
        ),
        case(
            "vehicle.primary_damping",
            "",
            "[vehicle]\nprimary_damping = 1.5e4",
        ),
        case(
            "vehicle.half_bogie_spacing",
            "",
            "[vehicle]\nhalf_bogie_spacing = 8.0",
        ),
        case(
            "vehicle.half_wheelbase",
            "",
            "[vehicle]\nhalf_wheelbase = 1.3",
        ),
        case(
            "vehicle.contact_constant",
            "",
            "[vehicle]\ncontact_constant = 4.5e-8",
        ),
        case("vehicle.gravity", "", "[vehicle]\ngravity = 9.7"),
        case(
            "track.rail_mass_per_length",
            "",
            "[track]\nrail_mass_per_length = 130.0",
        ),
        case(
            "track.rail_bending_stiffness",
            "",
            "[track]\nrail_bending_stiffness = 1.4e7",
        ),
        case("track.sleeper_mass", "", "[track]\nsleeper_mass = 260.0"),
        case("track.ballast_mass", "", "[track]\nballast_mass = 1200.0"),
        case(
            "track.railpad_stiffness",
            "",
            "[track]\nrailpad_stiffness = 1.2e8",
        ),
        case(
            "track.ballast_stiffness",
            "",
            "[track]\nballast_stiffness = 4.0e8",
        ),
        case(
            "track.subgrade_stiffness",
            "",
            "[track]\nsubgrade_stiffness = 1.1e8",
        ),
        case(
            "track.sleeper_spacing",
            "",
            "[track]\nsleeper_spacing = 0.6",
        ),
        case(
            "track.sleeper_spacing",
            "[track.pattern]\nspans = 2\nspan_lengths = [0.5, 0.6]\n",
            "[track]\nsleeper_spacing = 0.6",
        ),
        case("track.loss_angle", "", "[track]\nloss_angle = 0.25"),
        case(
            "track.elements_per_span",
            "",
            "[track]\nelements_per_span = 2",
        ),
        case("track.rail_model", "", "[track]\nrail_model = \"rayleigh\""),
        case(
            "track.rail_shear_stiffness",
            "",
            "[track]\nrail_shear_stiffness = 3.0e8",
        ),
        case(
            "track.rail_shear_stiffness",
            "[track]\nrail_model = \"timoshenko\"\n",
            "[track]\nrail_shear_stiffness = 3.0e8",
        ),
        case(
            "track.rail_rotary_inertia",
            "",
            "[track]\nrail_rotary_inertia = 0.6",
        ),
        case(
            "track.rail_rotary_inertia",
            "[track]\nrail_model = \"rayleigh\"\n",
            "[track]\nrail_rotary_inertia = 0.6",
        ),
        case(
            "track.rail_element",
            "",
            "[track]\nrail_element = \"exact\"",
        ),
        case(
            "track.damping_reference_hz",
            "",
            "[track]\ndamping_reference_hz = 30.0",
        ),
        case(
            "track.damping_reference_hz",
            "[track]\ndamping = \"viscous\"\n",
            "[track]\ndamping_reference_hz = 30.0",
        ),
        case(
            "track.first_wheel_offset",
            "",
            "[track]\nfirst_wheel_offset = 0.1",
        ),
        case("track.pattern.spans", PATTERN, "[track.pattern]\nspans = 3"),
        case(
            "track.pattern.span_lengths",
            PATTERN,
            "[track.pattern]\nspan_lengths = [0.5, 0.6]",
        ),
        case(
            "track.pattern.sleepers.span",
            PATTERN,
            "[[track.pattern.sleepers]]\nspan = 1",
        ),
        case(
            "track.pattern.sleepers.railpad_stiffness",
            PLAIN_PATTERN,
            "[[track.pattern.sleepers]]\nrailpad_stiffness = 4.0e7",
        ),
        case(
            "track.pattern.sleepers.ballast_stiffness",
            PLAIN_PATTERN,
            "[[track.pattern.sleepers]]\nballast_stiffness = 4.8e6",
        ),
        case(
            "track.pattern.sleepers.subgrade_stiffness",
            PLAIN_PATTERN,
            "[[track.pattern.sleepers]]\nsubgrade_stiffness = 1.0e7",
        ),
        case(
            "track.pattern.sleepers.sleeper_mass",
            PLAIN_PATTERN,
            "[[track.pattern.sleepers]]\nsleeper_mass = 100.0",
        ),
        case(
            "track.pattern.sleepers.ballast_mass",
            PLAIN_PATTERN,
            "[[track.pattern.sleepers]]\nballast_mass = 500.0",
        ),
        case(
            "excitation.speed_kmh",
            "",
            "[excitation]\nspeed_kmh = 150.0",
        ),
        case("excitation.speed_m_s", "", "[excitation]\nspeed_m_s = 30.0"),
        case(
            "excitation.spectrum",
            "",
            "[excitation]\nspectrum = \"fra-5\"",
        ),
        case("analysis.f_min_hz", "", "[analysis]\nf_min_hz = 3.0"),
        case("analysis.f_max_hz", "", "[analysis]\nf_max_hz = 35.0"),
        case("analysis.points", "", "[analysis]\npoints = 5"),
        case("analysis.spacing", "", "[analysis]\nspacing = \"linear\""),
        case(
            "analysis.grid_density",
            "",
            "[analysis]\ngrid_density = 0.1",
        ),
        case(
            "analysis.sigma_tolerance",
            "",
            "[analysis]\nsigma_tolerance = 1e-3",
        ),
        case("analysis.model", "", "[analysis]\nmodel = \"fem\""),
        case("analysis.model", "", "[analysis]\nmodel = \"rigid\""),
        case("analysis.fem_margin", "", "[analysis]\nfem_margin = 30.0"),
        case(
            "analysis.fem_margin",
            "[analysis]\nmodel = \"fem\"\n",
            "[analysis]\nfem_margin = 30.0",
        ),
        case("analysis.bands", "", "[analysis]\nbands = [[2.0, 10.0]]"),
        case(
            "analysis.receptance_at",
            "",
            "[analysis]\nreceptance_at = [0.1]",
        ),
        case("simulation.mode", "", "[simulation]\nmode = \"moving\""),
        case(
            "simulation.contact",
            "",
            "[simulation]\ncontact = \"hertz\"",
        ),
        case(
            "simulation.track_length_m",
            "",
            "[simulation]\ntrack_length_m = 120.0",
        ),
        case(
            "simulation.track_length_m",
            "[simulation]\nmode = \"moving\"\n",
            "[simulation]\ntrack_length_m = 120.0",
        ),
        case(
            "simulation.duration_s",
            "",
            "[simulation]\nduration_s = 0.25",
        ),
        case(
            "simulation.time_step_s",
            "",
            "[simulation]\ntime_step_s = 0.002",
        ),
        case("simulation.warm_up_s", "", "[simulation]\nwarm_up_s = 0.15"),
        case("simulation.samples", "", "[simulation]\nsamples = 3"),
        case("simulation.seed", "", "[simulation]\nseed = 2"),
    ];
    // the damping: "viscous" changes every command but simulate, whose base is viscous
    // already (it needs it) and which refuses "hysteretic"
    c.push(Case {
        key: "track.damping",
        context: "",
        value: "[track]\ndamping = \"viscous\"",
        only: &[Run, Track, Sweep, Profile],
    });
    c.push(Case {
        key: "track.damping",
        context: "",
        value: "[track]\ndamping = \"hysteretic\"",
        only: &[Simulate],
    });
    // on the rigid track (analysis.model = "rigid") the rail does not move: every [track] key
    // again, there
    let rigid: Vec<Case> = c
        .iter()
        .filter(|k| k.key.starts_with("track.") && !k.key.starts_with("track.pattern"))
        .map(|k| Case {
            key: k.key,
            context: Box::leak(
                format!("{}\n[analysis]\nmodel = \"rigid\"\n", k.context).into_boxed_str(),
            ),
            value: k.value,
            only: k.only,
        })
        .collect();
    c.extend(rigid);
    c
}

/// The cheapest scenario of each command (only keys it reads: a band of a few hertz to tens
/// of hertz, few points, a coarse quadrature, short simulations).
fn base(cmd: Command) -> &'static str {
    match cmd {
        Command::Run => "[analysis]\nf_min_hz = 2.0\nf_max_hz = 40.0\npoints = 4\ngrid_density = 0.05\n",
        Command::Track => "[analysis]\nf_min_hz = 2.0\nf_max_hz = 400.0\npoints = 4\n",
        Command::Sweep => "[analysis]\nf_min_hz = 2.0\nf_max_hz = 40.0\ngrid_density = 0.05\n",
        Command::Simulate => "[track]\ndamping = \"viscous\"\n[analysis]\nf_min_hz = 2.0\nf_max_hz = 20.0\ngrid_density = 0.05\n[simulation]\nduration_s = 0.2\nwarm_up_s = 0.1\nsamples = 2\n",
        Command::Profile => "[analysis]\nf_min_hz = 2.0\nf_max_hz = 40.0\n",
    }
}

/// `b` merged into `a`: tables key by key; an array of tables element by element (the first
/// element of `b`'s into the first of `a`'s); anything else replaced.
fn merge(a: &mut toml::Table, b: &toml::Table) {
    for (k, v) in b {
        match (a.get_mut(k), v) {
            (Some(toml::Value::Table(x)), toml::Value::Table(y)) => merge(x, y),
            (Some(toml::Value::Array(x)), toml::Value::Array(y))
                if x.iter().chain(y).all(toml::Value::is_table) =>
            {
                for (i, e) in y.iter().enumerate() {
                    match (x.get_mut(i), e) {
                        (Some(toml::Value::Table(p)), toml::Value::Table(q)) => merge(p, q),
                        _ => x.push(e.clone()),
                    }
                }
            }
            _ => {
                a.insert(k.clone(), v.clone());
            }
        }
    }
}

fn text(parts: &[&str]) -> String {
    let mut t = toml::Table::new();
    for p in parts {
        merge(&mut t, &p.parse::<toml::Table>().unwrap());
    }
    toml::to_string(&t).unwrap()
}

/// The command's output as text (its numbers, not the scenario's echo), or its error.
fn output(cmd: Command, text: &str) -> Result<String, Error> {
    let sc = Scenario::from_toml_str(text, "keys.toml", Path::new("."))?;
    match cmd {
        Command::Run => {
            let r = sc.run::<c64>(false, &|_, _| {})?;
            let mut j = r.summary_json();
            if let Some(o) = j.as_object_mut() {
                o.remove("scenario");
            }
            Ok(format!("{j} {:?} {:?}", r.psds, r.integrals))
        }
        Command::Track => Ok(format!("{:?}", sc.track_tables::<c64>()?)),
        Command::Sweep => {
            let s = Sweep::new(&sc, &[])?;
            Ok(format!("{:?}", s.run::<c64>(false, &|_, _| {})?))
        }
        Command::Simulate => {
            let r = sc.simulate(false, &|_, _| {})?;
            Ok(format!("{:?} {:?}", r.monte_carlo, r.pem_std))
        }
        Command::Profile => Ok(format!("{:?}", sc.profile(40.0, None, 1, 0)?)),
    }
}

/// The parameter an error names, if it is a refusal by name.
fn named(e: &Error) -> Option<String> {
    match e {
        Error::Scenario { key, .. } => Some(key.clone()),
        Error::InvalidInput { name, .. } => Some(name.to_string()),
        Error::InvalidParameter { name, .. } => Some(name.to_string()),
        _ => None,
    }
}

/// Whether `e` refuses `key` by name: the key itself, its table (`track.pattern` for
/// `track.pattern.spans`), or, from a core constructor, the key's field name.
fn refuses(e: &Error, key: &str) -> bool {
    named(e).is_some_and(|n| {
        n == key
            || key.starts_with(&format!("{n}."))
            || key.rsplit('.').next() == Some(n.as_str()) && !matches!(e, Error::Scenario { .. })
    })
}

#[test]
fn every_key_changes_the_output_or_is_refused_by_name() {
    let mut failures = Vec::new();
    let mut honoured: BTreeSet<&str> = BTreeSet::new();
    let cases = cases();
    for cmd in COMMANDS {
        let plain = output(cmd, base(cmd))
            .unwrap_or_else(|e| panic!("{}: the base scenario fails: {e}", cmd.name()));
        for c in cases
            .iter()
            .filter(|c| c.only.is_empty() || c.only.contains(&cmd))
        {
            let a = text(&[base(cmd), c.context]);
            let b = text(&[base(cmd), c.context, c.value]);
            let (ra, rb): (Result<String, Error>, _) = match output(cmd, &a) {
                // the context is read: the key must change the output or be refused
                Ok(oa) => (Ok(oa), output(cmd, &b)),
                // the context itself is refused by this command: then the key alone
                Err(_) => (Ok(plain.clone()), output(cmd, &text(&[base(cmd), c.value]))),
            };
            let verdict = match (&ra, &rb) {
                (Ok(x), Ok(y)) if x != y => {
                    honoured.insert(c.key);
                    None
                }
                (Ok(_), Ok(_)) => Some("ignored: the same output".to_string()),
                (_, Err(e)) if refuses(e, c.key) => None,
                (_, Err(e)) => Some(format!("refused, but not by its name: {e}")),
                (Err(e), Ok(_)) => Some(format!("the scenario without it fails: {e}")),
            };
            if let Some(v) = verdict {
                failures.push(format!(
                    "railvib {} with {} (context {:?}): {v}",
                    cmd.name(),
                    c.key,
                    c.context
                ));
            }
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
    // every key's test value is one some command honours (a refusal everywhere would be a bad
    // test value, not a refused key)
    let keys: BTreeSet<&str> = cases.iter().map(|c| c.key).collect();
    let never: Vec<_> = keys.difference(&honoured).collect();
    assert!(never.is_empty(), "honoured by no command: {never:?}");
}

/// `section.key` of every leaf of a resolved scenario (arrays of tables by their elements'
/// keys: `track.pattern.sleepers.span`).
fn leaves(prefix: &str, v: &serde_json::Value, out: &mut BTreeSet<String>) {
    match v {
        serde_json::Value::Object(o) => {
            for (k, x) in o {
                let p = if prefix.is_empty() {
                    k.clone()
                } else {
                    format!("{prefix}.{k}")
                };
                leaves(&p, x, out);
            }
        }
        serde_json::Value::Array(a) if a.iter().any(|x| x.is_object()) => {
            for x in a {
                leaves(prefix, x, out);
            }
        }
        _ => {
            out.insert(prefix.to_string());
        }
    }
}

/// The keys of the scenario format's documented example (the module documentation of
/// `study::scenario`): `key = …` lines under their `[section]` headers.
fn documented() -> BTreeSet<String> {
    let src = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("src/study/scenario.rs"),
    )
    .unwrap();
    let mut keys = BTreeSet::new();
    let mut section = String::new();
    let mut inside = false;
    for line in src.lines() {
        let Some(doc) = line.strip_prefix("//!") else {
            continue;
        };
        let t = doc.trim();
        if t.starts_with("```") {
            inside = t == "```toml";
            continue;
        }
        if !inside {
            continue;
        }
        let t = t.split('#').next().unwrap().trim();
        if t.starts_with('[') {
            section = t.trim_matches(|c| c == '[' || c == ']').to_string();
        } else if let Some((k, _)) = t.split_once('=') {
            keys.insert(format!("{section}.{}", k.trim()));
        }
    }
    keys
}

/// The test's list has every key of the resolved scenario (with a pattern overriding every
/// sleeper key) and of the documented format, and no other.
#[test]
fn the_list_has_every_key_of_the_scenario_format() {
    let listed: BTreeSet<String> = cases().iter().map(|c| c.key.to_string()).collect();
    let sc = Scenario::from_toml_str(
        "[track.pattern]\nspans = 2\nspan_lengths = [0.5, 0.6]\n[[track.pattern.sleepers]]\nspan = 2\nrailpad_stiffness = 1e8\nballast_stiffness = 1e8\nsubgrade_stiffness = 1e8\nsleeper_mass = 200.0\nballast_mass = 1000.0\n[analysis]\nreceptance_at = [0.1]\n",
        "k",
        Path::new("."),
    )
    .unwrap();
    let mut resolved = BTreeSet::new();
    leaves("", &sc.resolved_json(), &mut resolved);
    let docs = documented();
    assert!(docs.len() > 50, "{docs:?}");
    for (what, keys) in [
        ("resolved_json", &resolved),
        ("the documented format", &docs),
    ] {
        let missing: Vec<_> = keys.difference(&listed).collect();
        assert!(
            missing.is_empty(),
            "{what} has keys the test lacks: {missing:?}"
        );
    }
    let unknown: Vec<_> = listed
        .iter()
        .filter(|k| !resolved.contains(*k) && !docs.contains(*k))
        .collect();
    assert!(
        unknown.is_empty(),
        "listed but no scenario key: {unknown:?}"
    );
}

/// `railvib sweep`'s own refusals: both speed keys (they say the same thing), a key given
/// twice, and any `[simulation]` key (a sweep runs no simulation) — each by name, before any
/// case runs; a `--set` speed replaces the file's other speed key.
#[test]
fn sweep_refuses_two_speeds_a_repeated_key_and_simulation_keys() {
    let sc = Scenario::from_toml_str(base(Command::Sweep), "s", Path::new(".")).unwrap();
    let refused = |sets: &[&str], key: &str| {
        let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
        match Sweep::new(&sc, &sets) {
            Err(Error::Scenario { key: k, reason, .. }) => {
                assert_eq!(k, key, "{sets:?}: {reason}");
                reason
            }
            other => panic!("{sets:?}: {:?}", other.map(|s| s.len())),
        }
    };
    let r = refused(
        &["excitation.speed_kmh=100,120", "excitation.speed_m_s=10"],
        "excitation.speed_m_s",
    );
    assert!(r.contains("excitation.speed_kmh"), "{r}");
    refused(
        &["excitation.speed_m_s=10", "excitation.speed_kmh=100,120"],
        "excitation.speed_kmh",
    );
    refused(
        &[
            "track.loss_angle=0.1",
            "vehicle.bogie_mass=3000",
            "track.loss_angle=0.2",
        ],
        "track.loss_angle",
    );
    for key in [
        "simulation.duration_s",
        "simulation.samples",
        "analysis.points",
    ] {
        let r = refused(&[&format!("{key}=3")], key);
        assert!(r.contains("railvib sweep"), "{r}");
    }
    // the file's speed_kmh, and --set speed_m_s: the --set one is the speed of every case
    let file = Scenario::from_toml_str(
        &format!("{}[excitation]\nspeed_kmh = 100.0\n", base(Command::Sweep)),
        "s",
        Path::new("."),
    )
    .unwrap();
    let s = Sweep::new(&file, &["excitation.speed_m_s=10,20".to_string()]).unwrap();
    for (i, v) in [10.0, 20.0].into_iter().enumerate() {
        assert_eq!(s.case(i).unwrap().1.speed, v);
    }
}
