//! Every message exact: the key it blames is the key whose value is wrong, and numbers are
//! printed readably ([`railvib::error::Num`]: shortest round trip, exponent notation for
//! |x| >= 1e6 or < 1e-4).
use railvib::error::Num;
use railvib::study::scenario::Scenario;
use railvib::study::Sweep;
use railvib::Error;
use std::path::Path;

fn parse(text: &str) -> railvib::Result<Scenario> {
    Scenario::from_toml_str(text, "m.toml", Path::new("."))
}

/// The scenario error of `r`: (file, key, reason); panics on anything else.
fn scenario_error<T: std::fmt::Debug>(r: railvib::Result<T>) -> (String, String, String) {
    match r {
        Err(Error::Scenario {
            file, key, reason, ..
        }) => (file, key, reason),
        other => panic!("expected a scenario error, got {other:?}"),
    }
}

/// The one rule: plain in [1e-4, 1e6), exponent notation outside, shortest round trip.
#[test]
fn numbers_print_in_the_one_readable_form() {
    for (x, want) in [
        (1e308, "1e308"),
        (1e-300, "1e-300"),
        (5.5e-9, "5.5e-9"),
        (0.25, "0.25"),
        (120000.0, "120000"),
        (999999.0, "999999"),
        (1e6, "1e6"),
        (-2.5e7, "-2.5e7"),
        (1e-4, "0.0001"),
        (9.9e-5, "9.9e-5"),
        (5.135e-8, "5.135e-8"),
        (0.0, "0"),
        (f64::INFINITY, "inf"),
        (5e-324, "5e-324"),
    ] {
        assert_eq!(Num(x).to_string(), want, "{x:?}");
        // round trip: the printed text reads back to the same number
        if x.is_finite() {
            assert_eq!(want.parse::<f64>().unwrap(), x, "{want}");
        }
    }
    let e = Error::InvalidParameter {
        name: "railpad_stiffness",
        value: 1e308,
        allowed: "finite and > 0",
    };
    assert_eq!(
        e.to_string(),
        "invalid parameter `railpad_stiffness` = 1e308: must be finite and > 0"
    );
}

/// Each case users found blaming the wrong key, or none: the key named and the value as
/// written.
#[test]
fn each_bad_value_is_blamed_on_its_own_key() {
    for (text, key, value) in [
        (
            "[track]\nrailpad_stiffness = 1e308\n",
            "track.railpad_stiffness",
            "1e308",
        ),
        (
            "[track]\ndamping = \"viscous\"\ndamping_reference_hz = 1e-300\n",
            "track.damping_reference_hz",
            "1e-300",
        ),
        (
            "[analysis]\nf_min_hz = 1e-320\n",
            "analysis.f_min_hz",
            "1e-320",
        ),
        (
            "[vehicle]\ncar_body_mass = 1e308\n",
            "vehicle.car_body_mass",
            "1e308",
        ),
        (
            "[track]\nsleeper_spacing = 1e308\n",
            "track.sleeper_spacing",
            "1e308",
        ),
        (
            "[track.pattern]\nspans = 2\nspan_lengths = [0.54, -1.0]\n",
            "track.pattern.span_lengths",
            "-1",
        ),
    ] {
        let (file, k, reason) = scenario_error(parse(text));
        assert_eq!(file, "m.toml");
        assert_eq!(k, key, "{text}: {reason}");
        assert!(
            reason.starts_with(&format!("{value} is not allowed")),
            "{text}: {reason}"
        );
        // never a 309-digit integer
        assert!(!reason.contains("00000000"), "{reason}");
    }
    // exact elements with a pattern: the element kind, not the pattern's span count
    let (_, k, reason) = scenario_error(parse(
        "[track]\nrail_element = \"exact\"\n[track.pattern]\nspans = 2\n",
    ));
    assert_eq!(k, "track.rail_element", "{reason}");
    // the frequency bounds are read with the file (not at run time)
    assert!(parse("[analysis]\nf_min_hz = 1e-3\nf_max_hz = 1.0\n").is_ok());
    assert!(parse("[track]\ndamping = \"viscous\"\ndamping_reference_hz = 1e-6\n").is_ok());
    let (_, k, _) = scenario_error(parse("[analysis]\nf_min_hz = 9.9e-7\n"));
    assert_eq!(k, "analysis.f_min_hz");
    let (_, k, _) = scenario_error(parse("[track]\ndamping_reference_hz = 1.1e5\n"));
    assert_eq!(k, "track.damping_reference_hz");
}

/// `--set` errors name the `--set` argument as the file, the key, and the case.
#[test]
fn set_errors_name_the_set_argument() {
    let base = parse("[analysis]\nf_max_hz = 20.0\n").unwrap();
    let set = |s: &str| Sweep::new(&base, &[s.to_string()]);
    // a string key given a number
    let (file, key, reason) = scenario_error(set("analysis.model=1"));
    assert_eq!(file, "--set analysis.model=1");
    assert_eq!(key, "analysis.model");
    assert!(reason.contains("a string"), "{reason}");
    // a bad value of the second case
    let (file, key, reason) = scenario_error(set("track.railpad_stiffness=1e8,-1"));
    assert_eq!(file, "--set track.railpad_stiffness=1e8,-1");
    assert_eq!(key, "track.railpad_stiffness");
    assert!(
        reason.starts_with("case 1 (track.railpad_stiffness = -1): -1 is not allowed"),
        "{reason}"
    );
    // a malformed spec and a repeated key: the argument too
    let (file, key, _) = scenario_error(set("track.railpad_stiffness=1e8:x:1"));
    assert_eq!(file, "--set track.railpad_stiffness=1e8:x:1");
    assert_eq!(key, "track.railpad_stiffness");
    let twice = Sweep::new(
        &base,
        &[
            "vehicle.bogie_mass=3000".to_string(),
            "vehicle.bogie_mass=3100".to_string(),
        ],
    );
    let (file, key, _) = scenario_error(twice);
    assert_eq!(file, "--set vehicle.bogie_mass=3100");
    assert_eq!(key, "vehicle.bogie_mass");
    // a key of the file that a case's combination refuses stays the file's, the case named
    let base = parse("[track]\nfirst_wheel_offset = 0.5\n[analysis]\nf_max_hz = 20.0\n").unwrap();
    let (file, key, reason) = scenario_error(Sweep::new(
        &base,
        &["track.sleeper_spacing=0.6,0.4".to_string()],
    ));
    assert_eq!(
        (file.as_str(), key.as_str()),
        ("m.toml", "track.first_wheel_offset")
    );
    assert!(
        reason.starts_with("case 1 (track.sleeper_spacing = 0.4): 0.5 is not allowed"),
        "{reason}"
    );
}
