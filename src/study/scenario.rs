//! Scenario files: a vehicle, a track, an excitation and an analysis in one TOML file, every key
//! optional and defaulting to the paper's values (SI units unless the key says otherwise).
//!
//! ```toml
//! [vehicle]                  # Table 1; per bogie (secondary) and per wheelset (primary)
//! car_body_mass = 34000.0    # kg
//! car_body_pitch_inertia = 2.277e6  # kg m^2
//! bogie_mass = 3000.0        # kg
//! bogie_pitch_inertia = 2710.0      # kg m^2
//! wheelset_mass = 1400.0     # kg
//! secondary_stiffness = 8.0e5       # N/m
//! secondary_damping = 1.6e5  # N s/m
//! primary_stiffness = 1.1e6  # N/m
//! primary_damping = 1.2e4    # N s/m
//! half_bogie_spacing = 9.0   # m
//! half_wheelbase = 1.2       # m
//! contact_constant = 5.135e-8       # m/N^(2/3)
//! gravity = 9.81             # m/s^2
//!
//! [track]                    # Table 2
//! rail_mass_per_length = 121.28     # kg/m, both rails
//! rail_bending_stiffness = 13.25e6  # N m^2, both rails
//! sleeper_mass = 237.0       # kg
//! ballast_mass = 1365.2      # kg
//! railpad_stiffness = 1.56e8 # N/m
//! ballast_stiffness = 4.8e8  # N/m
//! subgrade_stiffness = 1.3e8 # N/m
//! sleeper_spacing = 0.54     # m
//! loss_angle = 0.2           # rad (nu)
//! elements_per_span = 1
//! rail_model = "euler-bernoulli"    # or "rayleigh", "timoshenko"
//! rail_shear_stiffness = 4.97e8     # N, kappa G A of both rails (timoshenko)
//! rail_rotary_inertia = 0.48        # kg m, rho I of both rails (rayleigh, timoshenko)
//! rail_element = "finite"    # elements_per_span finite elements; "exact": one exact span
//! damping = "hysteretic"     # or "viscous": k cos(nu) and a dashpot k sin(nu)/omega_ref
//! damping_reference_hz = 50.0 # where viscous equals hysteretic
//! first_wheel_offset = 0.27  # m from the sleeper at the start of wheelset 1's span; default l/2
//!                            # (with a pattern: from the pattern's start, up to its length)
//! [track.pattern]            # optional: a repeating pattern of spans (cyclic reduction)
//! spans = 10
//! span_lengths = [0.54, 0.54, 0.54, 0.54, 0.54, 0.54, 0.54, 0.54, 0.54, 0.54]  # optional
//! [[track.pattern.sleepers]] # the sleeper at the right end of span 10: voided
//! span = 10
//! ballast_stiffness = 4.8e6  # and/or railpad_stiffness, subgrade_stiffness, sleeper_mass, ballast_mass
//!
//! [excitation]
//! speed_kmh = 100.0          # or speed_m_s
//! spectrum = "paper"         # "fra-1".."fra-6", "german-low", "german-high", { table = "file.csv" }
//!
//! [analysis]
//! f_min_hz = 0.5
//! f_max_hz = 1000.0
//! points = 2000              # of psd.csv and the pictures, at most 10000
//! spacing = "log"            # or "linear"
//! grid_density = 0.5         # initial panels of the sigma quadrature, in [0.01, 100]
//! sigma_tolerance = 1e-6     # relative error allowed on every sigma, in [1e-10, 1e-2]
//! model = "symplectic"       # "fem" | "rigid"
//! fem_margin = 20.0          # m, for model = "fem" (and the finite track of railvib simulate)
//! bands = [[0.5, 20.0], [20.0, 1000.0]]   # Hz, extra sigma bands in summary.json
//! receptance_at = [0.0, 0.27]  # m: railvib track writes these point receptances
//!                            # (with a pattern: pattern coordinates, in [0, its length])
//!
//! [simulation]               # railvib simulate (needs [track] damping = "viscous")
//! mode = "fixed-contact"     # the vehicle stands, the irregularity passes with the lags;
//!                            # "moving": the wheels run along the track (sleeper passing)
//! contact = "linear"         # the linearised Hertz spring, as PEM; "hertz": (δ/G)^1.5,
//!                            # zero when a wheel leaves the rail
//! track_length_m = 0.0       # moving mode: 0 for just enough (travel, wheelbase, margins)
//! duration_s = 8.0           # recorded per sample
//! time_step_s = 0.0          # 0: 1/(16 f_max_hz)
//! warm_up_s = 1.5            # discarded from rest
//! samples = 8
//! seed = 1
//! ```
//!
//! # A vehicle as data (`railvib run` only)
//! Instead of the paper's vehicle, `[vehicle]` may name a layout of [`crate::vehicle::layouts`]
//! with that layout's parameters as keys beside it (each its params struct's field, SI units as
//! documented there; every key optional, defaulting to the struct's `Default`; unknown keys
//! refused by name), or a file; or a `[train]` of such vehicles (these keys are tested in
//! `tests/vehicle_scenarios.rs`, not yet in the key-by-key list of `tests/keys.rs`, which reads
//! the `toml` block above):
//!
//! ```text
//! [vehicle]
//! layout = "two-axle-wagon"  # "paper" (the keys above: exactly the paper's path),
//!                            # "two-axle-wagon" (TwoAxleWagonParams: body_mass kg,
//!                            # body_pitch_inertia kg m^2, wheelset_mass kg,
//!                            # suspension_stiffness N/m, suspension_damping N s/m per wheelset,
//!                            # half_wheelbase m, body_half_length m, contact_constant, gravity),
//!                            # "three-axle-bogies" (ThreeAxleBogieParams: car_body_mass,
//!                            # car_body_pitch_inertia, bogie_mass, bogie_pitch_inertia,
//!                            # wheelset_mass, secondary_/primary_stiffness, _damping,
//!                            # half_bogie_spacing m, axle_spacing m, body_half_length m, …)
//! body_mass = 30000.0        # kg; the wagon's and the locomotive's defaults are illustrative
//! # or: file = "my_wagon.toml"  # a vehicle::spec file (M, C, K, contacts, outputs), relative
//!                            # to this file's folder, a regular file of at most 1 MiB
//!
//! # or, without [vehicle]:
//! [[train.vehicles]]         # each car: a layout with its keys, or a file
//! layout = "two-axle-wagon"
//! [[train.vehicles]]
//! layout = "two-axle-wagon"
//! offset_m = 14.0            # m behind the first car's reference point (its leading
//!                            # wheelset); required after the first car, ascending, in [0, 1e5]
//! [train.coupler]            # optional: between neighbouring bodies' ends
//! stiffness = 1.0e6          # N/m, >= 0
//! damping = 1.0e4            # N s/m, >= 0
//! ```
//!
//! `[vehicle]` and `[train]` together are refused; a train has 1 to
//! [`MAX_TRAIN_CARS`](super::vehicle_data::MAX_TRAIN_CARS) cars. Such a vehicle runs on the
//! scenario's track model ([`Scenario::run_vehicle`]): σ and PSDs of every output, contact
//! force and rail displacement; ride indices of its car-body bounce acceleration if it names one
//! ([`BOUNCE_OUTPUT`](super::vehicle_data::BOUNCE_OUTPUT)). `railvib simulate`, `track`,
//! `profile` and `sweep` refuse these keys by name ([`super::keys`]).
//!
//! Unknown keys and bad values are rejected with the file name, the key, the reason and, where it
//! can be found, the line. A key a command does not read (`[vehicle]` in `railvib track`,
//! `[simulation]` in `railvib run`, …) is refused by that command, by name ([`super::keys`]).
//! A tabulated spectrum file has two columns, wavenumber Ω in rad/m and `S_r(Ω)` in
//! m²/(rad/m), comma- or space-separated; lines starting with `#` and a header line are
//! skipped; its path is relative to the scenario file.

use crate::coupled::{CoupledModel, TrackModel};
use crate::error::{Error, Num, Result};
use crate::irregularity::{Fra, German, IrregularitySpectrum, PaperComposite, Tabulated};
use crate::scalar::Field;
use crate::stats::defaults;
use crate::track::TrackParams;
use crate::vehicle::VehicleParams;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

#[derive(Debug, Clone, Default, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
struct FileExcitation {
    speed_kmh: Option<f64>,
    speed_m_s: Option<f64>,
    /// A name or `{ table = "file.csv" }`, read by hand so that a message says what is accepted.
    spectrum: Option<toml::Value>,
}

#[derive(Debug, Clone, Default, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
struct FileAnalysis {
    f_min_hz: Option<f64>,
    f_max_hz: Option<f64>,
    points: Option<i64>,
    spacing: Option<String>,
    model: Option<String>,
    fem_margin: Option<f64>,
    grid_density: Option<f64>,
    sigma_tolerance: Option<f64>,
    bands: Option<Vec<Vec<f64>>>,
    receptance_at: Option<Vec<f64>>,
}

/// The file's shape. `[vehicle]` and `[track]` are read into [`VehicleParams`] and
/// [`TrackParams`] themselves (their serde derive is the one list of their keys and defaults),
/// key by key so that a message names the key; `[track]` also holds `first_wheel_offset`.
#[derive(Debug, Clone, Default, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
struct ScenarioFile {
    #[serde(default)]
    vehicle: toml::Table,
    #[serde(default)]
    track: toml::Table,
    #[serde(default)]
    excitation: FileExcitation,
    #[serde(default)]
    analysis: FileAnalysis,
    #[serde(default)]
    simulation: toml::Table,
    #[serde(default)]
    train: toml::Table,
}

/// The excitation spectrum of a scenario.
#[derive(Debug, Clone, PartialEq)]
pub enum Spectrum {
    /// The paper's eq. 30 (the reading of docs/conventions.md).
    Paper,
    /// FRA grade 1–6.
    Fra(u8),
    /// German low interference.
    GermanLow,
    /// German high interference.
    GermanHigh,
    /// A measured spectrum read from a file.
    Table {
        /// The file, as resolved.
        path: PathBuf,
        /// Its data.
        data: Tabulated,
    },
}

impl Spectrum {
    /// The spectrum as a trait object.
    pub fn as_dyn(&self) -> Box<dyn IrregularitySpectrum> {
        match self {
            Spectrum::Paper => Box::new(PaperComposite::new()),
            Spectrum::Fra(g) => Box::new(Fra::new(*g).expect("validated grade")),
            Spectrum::GermanLow => Box::new(German::Low),
            Spectrum::GermanHigh => Box::new(German::High),
            Spectrum::Table { data, .. } => Box::new(data.clone()),
        }
    }
    /// The scenario-file name of the spectrum.
    pub fn key(&self) -> String {
        match self {
            Spectrum::Paper => "paper".into(),
            Spectrum::Fra(g) => format!("fra-{g}"),
            Spectrum::GermanLow => "german-low".into(),
            Spectrum::GermanHigh => "german-high".into(),
            Spectrum::Table { path, .. } => format!("table:{}", path.display()),
        }
    }
}

/// Grid spacing when `points` is given.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Spacing {
    /// Geometric from `f_min_hz` to `f_max_hz`.
    Log,
    /// Uniform.
    Linear,
}

/// The analysis settings.
#[derive(Debug, Clone, PartialEq)]
pub struct Analysis {
    /// Lower frequency, Hz (> 0: the irregularity PSDs are singular at 0).
    pub f_min_hz: f64,
    /// Upper frequency, Hz.
    pub f_max_hz: f64,
    /// Number of points of the output grid (`psd.csv`, pictures; default
    /// [`defaults::OUTPUT_POINTS`], at most [`MAX_POINTS`]). The σ do not depend on it.
    pub points: usize,
    /// Spacing of the output grid (default log).
    pub spacing: Spacing,
    /// The track model.
    pub model: TrackModel,
    /// `fem_margin`, m: the FEM track's distance from each clamped end to the nearest wheel
    /// (in `model` when it is [`TrackModel::Fem`]) and the time domain's finite track's
    /// (`railvib simulate`, whatever `model`); default [`crate::track::fem::DEFAULT_MARGIN`].
    pub fem_margin: f64,
    /// Density factor of the σ quadrature ([`crate::coupled::filon`]) and of
    /// [`Scenario::converged_grid`] (default 0.5).
    pub grid_density: f64,
    /// Relative tolerance on every σ, band σ and index of a run (default
    /// [`crate::coupled::filon::DEFAULT_TOLERANCE`] = 1e-6, in `[1e-10, 1e-2]`): the quadrature
    /// refines until its error estimate is within it, or says in `summary.json` that it could not
    /// within the budget ([`crate::coupled::filon::Accuracy`]).
    pub sigma_tolerance: f64,
    /// Extra σ bands, Hz.
    pub bands: Vec<(f64, f64)>,
    /// Track coordinates (m) where `railvib track` writes the rail's point receptance
    /// (`receptance.csv`: `f_hz, x1_re, x1_im, …`); empty (the default) for the mid-span and
    /// over-sleeper columns. At most [`MAX_RECEPTANCE_POINTS`]. With a `[track.pattern]`,
    /// pattern coordinates in `[0, L]` (`L` its length, `x = 0` the sleeper at the right end of
    /// its last span), and without positions every span's mid-span and sleeper columns.
    pub receptance_at: Vec<f64>,
}

/// The most positions of `[analysis] receptance_at`.
pub const MAX_RECEPTANCE_POINTS: usize = 100;

/// The most points of the output grid: `psd.csv` then stays under 5 MB.
pub const MAX_POINTS: usize = 10_000;

/// The largest scenario file read (bytes, 1 MiB): a longer one, or one that is not a regular
/// file (a FIFO, `/dev/zero`), is refused before it is read to the end.
pub const MAX_SCENARIO_BYTES: u64 = 1 << 20;

/// The largest `{ table = "file.csv" }` spectrum read (bytes, 64 MiB): a longer one, or one that
/// is not a regular file, is refused naming `excitation.spectrum`.
pub const MAX_TABLE_BYTES: u64 = 64 << 20;

/// The text of the regular file `path`, at most `limit` bytes. Anything else (a directory, a
/// FIFO, a device such as `/dev/zero`) is refused from its metadata before it is opened, so
/// nothing blocks; the read goes through `take(limit + 1)`, so a file that grows after the check
/// is still bounded. The error (the reason; the caller names the path) gives the limit.
pub(crate) fn read_bounded(path: &Path, limit: u64) -> std::result::Result<String, String> {
    use std::io::Read;
    let not_regular = |m: &std::fs::Metadata| {
        let kind = if m.is_dir() {
            "a directory"
        } else {
            "not a regular file (a FIFO, socket or device?)"
        };
        format!("is {kind}; only regular files are read")
    };
    let too_long = || format!("is longer than the limit of {limit} bytes");
    let meta = std::fs::metadata(path).map_err(|e| format!("cannot read: {e}"))?;
    if !meta.is_file() {
        return Err(not_regular(&meta));
    }
    if meta.len() > limit {
        return Err(too_long());
    }
    let file = std::fs::File::open(path).map_err(|e| format!("cannot read: {e}"))?;
    // replaced between the check and the open (by something that opens without blocking)
    match file.metadata() {
        Ok(m) if !m.is_file() => return Err(not_regular(&m)),
        _ => {}
    }
    let mut bytes = Vec::new();
    file.take(limit.saturating_add(1))
        .read_to_end(&mut bytes)
        .map_err(|e| format!("cannot read: {e}"))?;
    if bytes.len() as u64 > limit {
        return Err(too_long());
    }
    String::from_utf8(bytes).map_err(|e| format!("is not UTF-8 text: {e}"))
}

/// A resolved, validated scenario.
#[derive(Debug, Clone, PartialEq)]
pub struct Scenario {
    /// Where it came from (for messages).
    pub source: String,
    /// Vehicle.
    pub vehicle: VehicleParams,
    /// Track.
    pub track: TrackParams,
    /// Offset of wheelset 1 from the sleeper at the start of its span, m.
    pub first_wheel_offset: f64,
    /// Speed, m/s.
    pub speed: f64,
    /// Irregularity spectrum.
    pub spectrum: Spectrum,
    /// Analysis settings.
    pub analysis: Analysis,
    /// Time-domain settings (`railvib simulate`).
    pub simulation: super::simulate::Simulation,
    /// `[track.pattern]`: a periodic pattern of spans built on `track` (`None`: every span
    /// alike). With a pattern, `first_wheel_offset` is wheelset 1's pattern coordinate, in
    /// `[0, pattern length]`.
    pub pattern: Option<crate::track::pattern::PatternSpec>,
    /// The vehicle as data: a `[vehicle] layout` other than `"paper"`, a `[vehicle] file` or a
    /// `[train]` (`None`: the paper's vehicle, [`vehicle`](Self::vehicle), as before). With
    /// it, `vehicle` holds the paper's defaults and is not used; only `railvib run` takes it
    /// ([`Scenario::run_vehicle`]).
    pub vehicle_data: Option<super::vehicle_data::VehicleData>,
    /// The keys the file wrote or a sweep set (no part of the scenario's value:
    /// [`Scenario::given_keys`], [`Scenario::refuse_unused`]).
    pub given: super::keys::Given,
}

fn scenario_err(file: &str, key: &str, reason: impl Into<String>, line: Option<usize>) -> Error {
    Error::Scenario {
        file: file.to_string(),
        key: key.to_string(),
        reason: plain_types(&reason.into()),
        line,
    }
}

/// serde's type names in words: "expected f64" → "expected a number", "expected usize" →
/// "expected an integer", and so on.
fn plain_types(reason: &str) -> String {
    let mut s = reason.to_string();
    for (rust, words) in [
        ("expected f64", "expected a number"),
        ("expected f32", "expected a number"),
        ("expected usize", "expected an integer >= 0"),
        ("expected u64", "expected an integer >= 0"),
        ("expected u32", "expected an integer >= 0"),
        ("expected u8", "expected an integer >= 0"),
        ("expected i64", "expected an integer"),
        ("expected i32", "expected an integer"),
    ] {
        s = s.replace(rust, words);
    }
    s
}

impl Scenario {
    /// The paper's scenario (every key at its default).
    pub fn paper() -> Self {
        Self::from_toml_str("", "<defaults>", Path::new(".")).expect("defaults are valid")
    }

    /// Reads a scenario file: a regular file of at most [`MAX_SCENARIO_BYTES`].
    ///
    /// # Errors
    /// [`Error::Scenario`] naming the file, the key, the reason and the line where known; an
    /// unreadable file, one that is not a regular file (a FIFO, a device) or one longer than
    /// [`MAX_SCENARIO_BYTES`] is an [`Error::Scenario`] with key `-` naming the path (and the
    /// limit).
    pub fn from_file(path: &Path) -> Result<Self> {
        let name = path.display().to_string();
        let text = read_bounded(path, MAX_SCENARIO_BYTES)
            .map_err(|e| scenario_err(&name, "-", e, None))?;
        let dir = path
            .parent()
            .map_or_else(|| PathBuf::from("."), Path::to_path_buf);
        Self::from_toml_str(&text, &name, &dir)
    }

    /// Parses scenario text; `source` names it in messages and `base_dir` resolves table paths.
    ///
    /// # Errors
    /// As [`from_file`](Self::from_file).
    pub fn from_toml_str(text: &str, source: &str, base_dir: &Path) -> Result<Self> {
        // First pass on the text, for parser messages with lines and unknown keys.
        if let Err(e) = toml::from_str::<ScenarioFile>(text) {
            // where the parser points, and the innermost key written there (however it was
            // written: under a header, dotted, in an inline table or an array of tables)
            let places = super::places::KeyPlaces::of(text);
            let start = e.span().map(|s| s.start.min(text.len()));
            let line = start.map(|st| places.line_of(st));
            let key = start
                .and_then(|st| places.key_at(st))
                .map_or_else(|| "-".to_string(), |(k, _)| k);
            return Err(scenario_err(
                source,
                &key,
                e.message().trim().to_string(),
                line,
            ));
        }
        let raw: toml::Table = text.parse().map_err(|e: toml::de::Error| {
            scenario_err(source, "-", e.message().to_string(), None)
        })?;
        Self::from_table(raw, source, base_dir, text)
    }

    fn from_table(raw: toml::Table, source: &str, base_dir: &Path, text: &str) -> Result<Self> {
        // the line of a key, looked up only for a message
        let line_of = |key: &str| super::places::KeyPlaces::of(text).line_of_key(key);
        let given = super::keys::Given::of_table(&raw);
        let file: ScenarioFile =
            toml::Value::Table(raw.clone())
                .try_into()
                .map_err(|e: toml::de::Error| {
                    scenario_err(source, "-", e.message().trim().to_string(), None)
                })?;
        let bad = |section: &str, key: &str, reason: String| {
            scenario_err(
                source,
                &format!("{section}.{key}"),
                reason,
                line_of(&format!("{section}.{key}")),
            )
        };
        let from_param = |section: &str, e: Error| match e {
            Error::InvalidParameter {
                name,
                value,
                allowed,
            } => bad(
                section,
                name,
                format!("{} is not allowed: must be {allowed}", Num(value)),
            ),
            other => other,
        };
        let section_err =
            |section: &str, (key, reason): (String, String)| bad(section, &key, reason);
        let vehicle_data = super::vehicle_data::read(&file.vehicle, &file.train, base_dir)
            .map_err(|(key, reason)| scenario_err(source, &key, reason, line_of(&key)))?;
        let vehicle: VehicleParams = if vehicle_data.is_some() {
            VehicleParams::default()
        } else {
            // `layout = "paper"` is the paper's path: the other keys are its parameters
            let mut paper = file.vehicle.clone();
            paper.remove("layout");
            read_section(&paper, &[]).map_err(|e| section_err("vehicle", e))?
        };
        vehicle.validate().map_err(|e| from_param("vehicle", e))?;
        let track: TrackParams = read_section(&file.track, &["first_wheel_offset", "pattern"])
            .map_err(|e| section_err("track", e))?;
        track.validate().map_err(|e| from_param("track", e))?;
        let pattern = match file.track.get("pattern") {
            None => None,
            Some(v) => {
                let spec: crate::track::pattern::PatternSpec =
                    v.clone().try_into().map_err(|e: toml::de::Error| {
                        bad("track", "pattern", e.message().to_string())
                    })?;
                let built = spec.build(&track).map_err(|(key, reason)| {
                    let line = line_of(&format!("track.{key}"));
                    scenario_err(source, &format!("track.{key}"), reason, line)
                })?;
                Some((spec, built))
            }
        };
        let l = match &pattern {
            Some((_, p)) => p.length(),
            None => track.sleeper_spacing,
        };
        let first_wheel_offset = match file.track.get("first_wheel_offset") {
            None => 0.5 * l,
            Some(v) => v
                .as_float()
                .or_else(|| v.as_integer().map(|i| i as f64))
                .ok_or_else(|| {
                    bad(
                        "track",
                        "first_wheel_offset",
                        format!("{v} is not a number (m)"),
                    )
                })?,
        };
        rules::offset(first_wheel_offset, l).map_err(|r| bad("track", "first_wheel_offset", r))?;
        let ex = &file.excitation;
        let speed = match (ex.speed_kmh, ex.speed_m_s) {
            (Some(_), Some(_)) => {
                return Err(bad(
                    "excitation",
                    "speed_m_s",
                    "give speed_kmh or speed_m_s, not both".into(),
                ))
            }
            (Some(k), None) => (k, k / 3.6, "speed_kmh"),
            (None, Some(m)) => (m, m, "speed_m_s"),
            (None, None) => (defaults::SPEED_KMH, defaults::SPEED, "speed_kmh"),
        };
        rules::speed(speed.0, speed.1).map_err(|r| bad("excitation", speed.2, r))?;
        const SPECTRA: &str = "one of \"paper\", \"fra-1\" … \"fra-6\", \"german-low\", \"german-high\", or { table = \"file.csv\" } (a file of two columns: wavenumber in rad/m, PSD in m^2/(rad/m))";
        let spectrum = match &ex.spectrum {
            None => Spectrum::Paper,
            Some(toml::Value::String(n)) => match n.as_str() {
                "paper" => Spectrum::Paper,
                "german-low" => Spectrum::GermanLow,
                "german-high" => Spectrum::GermanHigh,
                s if s.starts_with("fra-")
                    && s.len() == 5
                    && (b'1'..=b'6').contains(&s.as_bytes()[4]) =>
                {
                    Spectrum::Fra(s.as_bytes()[4] - b'0')
                }
                other => {
                    return Err(bad(
                        "excitation",
                        "spectrum",
                        format!("\"{other}\" is not {SPECTRA}"),
                    ))
                }
            },
            Some(toml::Value::Table(t)) => {
                let table = match (t.get("table"), t.len()) {
                    (Some(toml::Value::String(f)), 1) => f,
                    _ => {
                        let keys: Vec<&str> = t.keys().map(String::as_str).collect();
                        return Err(bad("excitation", "spectrum", format!("a table with keys [{}] is not {{ table = \"file.csv\" }}; the spectrum is {SPECTRA}", keys.join(", "))));
                    }
                };
                let path = base_dir.join(table);
                let data = read_table(&path).map_err(|(line, r)| match line {
                    // a row of the table: its file and line
                    Some(l) => scenario_err(&path.display().to_string(), "excitation.spectrum", format!("{r} (the table of {source}; expected two columns: wavenumber in rad/m, PSD in m^2/(rad/m))"), Some(l)),
                    None => bad("excitation", "spectrum", format!("table {}: {r} (expected two columns: wavenumber in rad/m, PSD in m^2/(rad/m))", path.display())),
                })?;
                Spectrum::Table { path, data }
            }
            Some(other) => {
                return Err(bad(
                    "excitation",
                    "spectrum",
                    format!("{} `{other}` is not {SPECTRA}", other.type_str()),
                ))
            }
        };
        let a = &file.analysis;
        let f_min = a.f_min_hz.unwrap_or(defaults::F_MIN_HZ);
        let f_max = a.f_max_hz.unwrap_or(defaults::F_MAX_HZ);
        rules::f_min(f_min).map_err(|r| bad("analysis", "f_min_hz", r))?;
        rules::f_max(f_max, f_min).map_err(|r| bad("analysis", "f_max_hz", r))?;
        let points = match a.points {
            None => defaults::OUTPUT_POINTS,
            Some(p) => rules::points(p).map_err(|r| bad("analysis", "points", r))?,
        };
        let spacing = match a.spacing.as_deref() {
            None | Some("log") => Spacing::Log,
            Some("linear") => Spacing::Linear,
            Some(o) => {
                return Err(bad(
                    "analysis",
                    "spacing",
                    format!("\"{o}\" is not \"log\" or \"linear\""),
                ))
            }
        };
        let margin = a.fem_margin.unwrap_or(crate::track::fem::DEFAULT_MARGIN);
        rules::fem_margin(margin).map_err(|r| bad("analysis", "fem_margin", r))?;
        let model = match a.model.as_deref() {
            None | Some("symplectic") => TrackModel::Symplectic,
            Some("fem") => TrackModel::Fem { margin },
            Some("rigid") => TrackModel::Rigid,
            Some(o) => {
                return Err(bad(
                    "analysis",
                    "model",
                    format!("\"{o}\" is not \"symplectic\", \"fem\" or \"rigid\""),
                ))
            }
        };
        let grid_density = a.grid_density.unwrap_or(defaults::GRID_DENSITY);
        rules::grid_density(grid_density).map_err(|r| bad("analysis", "grid_density", r))?;
        let sigma_tolerance = a
            .sigma_tolerance
            .unwrap_or(crate::coupled::filon::DEFAULT_TOLERANCE);
        rules::sigma_tolerance(sigma_tolerance)
            .map_err(|r| bad("analysis", "sigma_tolerance", r))?;
        let mut bands = Vec::new();
        for b in a.bands.clone().unwrap_or_default() {
            bands.push(rules::band(&b, f_min, f_max).map_err(|r| bad("analysis", "bands", r))?);
        }
        let receptance_at = a.receptance_at.clone().unwrap_or_default();
        let pattern_length = pattern.as_ref().map(|(_, p)| p.length());
        rules::receptance_at(&receptance_at, track.sleeper_spacing, pattern_length)
            .map_err(|r| bad("analysis", "receptance_at", r))?;
        let simulation: super::simulate::Simulation =
            read_section(&file.simulation, &[]).map_err(|e| section_err("simulation", e))?;
        simulation
            .check(f_max)
            .map_err(|(key, reason)| bad("simulation", key, reason))?;
        let scenario = Self {
            source: source.to_string(),
            vehicle,
            track,
            first_wheel_offset,
            speed: speed.1,
            spectrum,
            analysis: Analysis {
                f_min_hz: f_min,
                f_max_hz: f_max,
                points,
                spacing,
                model,
                fem_margin: margin,
                grid_density,
                sigma_tolerance,
                bands,
                receptance_at,
            },
            simulation,
            pattern: pattern.map(|(spec, _)| spec),
            vehicle_data,
            given,
        };
        rules::pattern_model(scenario.pattern.is_some(), scenario.analysis.model)
            .map_err(|r| bad("analysis", "model", r))?;
        scenario.check_budget().map_err(|e| match e {
            Error::Scenario { key, reason, .. } => {
                let (sec, name) = key.split_once('.').unwrap_or(("analysis", "-"));
                bad(sec, name, reason)
            }
            Error::InvalidParameter {
                name,
                value,
                allowed,
            } => bad(
                "vehicle",
                name,
                format!(
                    "{} is not allowed for this vehicle on this track: must be {allowed}",
                    Num(value)
                ),
            ),
            other => other,
        })?;
        scenario
            .refuse_lost_digits::<crate::scalar::c64>()
            .map_err(|e| match e {
                Error::Scenario { key, reason, .. } => {
                    let (sec, name) = key.split_once('.').unwrap_or(("vehicle", "-"));
                    bad(sec, name, reason)
                }
                other => other,
            })?;
        Ok(scenario)
    }

    /// Refuses a vehicle or track (the scenario's, and with a pattern each of its spans; no
    /// track with `model = "rigid"`) whose solve in the scalar type `A` would lose its digits
    /// on the band (see [`crate::coupled::digits`]).
    ///
    /// # Errors
    /// [`Error::Scenario`] naming the key furthest in decades from its default among those the
    /// measure depends on, its value, the measure and the frequency.
    pub fn refuse_lost_digits<A: Field>(&self) -> Result<()> {
        self.vehicle_lost_digits::<A>()
            .and_then(|()| self.track_lost_digits::<A>())
            .map_err(|l| Error::Scenario {
                file: self.source.clone(),
                key: format!("{}.{}", l.section, l.key),
                reason: l.reason(),
                line: None,
            })
    }

    /// The vehicle's part of [`refuse_lost_digits`](Self::refuse_lost_digits): a function of
    /// `vehicle`, `analysis.f_min_hz` and `analysis.f_max_hz` alone.
    pub(crate) fn vehicle_lost_digits<A: Field>(
        &self,
    ) -> std::result::Result<(), crate::coupled::digits::LostDigits> {
        let a = &self.analysis;
        crate::coupled::digits::check_vehicle::<A>(&self.vehicle, a.f_min_hz, a.f_max_hz)
    }

    /// The track's part of [`refuse_lost_digits`](Self::refuse_lost_digits): a function of
    /// `track`, `pattern`, whether `analysis.model` is rigid, `analysis.f_min_hz` and
    /// `analysis.f_max_hz` alone.
    pub(crate) fn track_lost_digits<A: Field>(
        &self,
    ) -> std::result::Result<(), crate::coupled::digits::LostDigits> {
        let a = &self.analysis;
        let mut tracks = Vec::new();
        if a.model != TrackModel::Rigid {
            tracks.push(self.track);
            if let Some(p) = self
                .pattern
                .as_ref()
                .and_then(|s| s.build(&self.track).ok())
            {
                tracks.extend_from_slice(p.spans());
            }
        }
        tracks
            .iter()
            .try_for_each(|t| crate::coupled::digits::check_track::<A>(t, a.f_min_hz, a.f_max_hz))
    }

    /// Warnings about the scenario: the band reaching wavelengths outside the spectrum's range
    /// of validity ([`IrregularitySpectrum::valid_wavenumbers`]).
    pub fn warnings(&self) -> Vec<String> {
        let mut w = Vec::new();
        let spec = self.spectrum.as_dyn();
        let a = &self.analysis;
        let tau = 2.0 * std::f64::consts::PI;
        if let Some((lo, hi)) = spec.valid_wavenumbers() {
            // the band's wavenumbers: Ω = 2π f / V
            let (om0, om1) = (tau * a.f_min_hz / self.speed, tau * a.f_max_hz / self.speed);
            // km/h as the user wrote it (m/s × 3.6 is not exact in binary)
            let kmh = (self.speed * 3.6 * 1e9).round() / 1e9;
            if om0 < lo {
                w.push(format!(
                    "the band reaches wavelengths up to {:.4} m (f_min_hz = {} at {kmh} km/h); {} is valid up to {:.4} m and is extrapolated beyond (below {:.4} Hz)",
                    tau / om0, a.f_min_hz, spec.name(), tau / lo, lo * self.speed / tau
                ));
            }
            if om1 > hi {
                w.push(format!(
                    "the band reaches wavelengths down to {:.4} m (f_max_hz = {} at {kmh} km/h); {} is valid down to {:.4} m and is extrapolated beyond (above {:.4} Hz)",
                    tau / om1, a.f_max_hz, spec.name(), tau / hi, hi * self.speed / tau
                ));
            }
        }
        w
    }

    /// A copy with `key` (`section.name`, as in the file) set to `value`, re-validated: what
    /// `railvib sweep --set` does.
    ///
    /// # Errors
    /// [`Error::Scenario`] for a key that is not `section.name` or a value the key rejects.
    pub fn with(&self, key: &str, value: f64) -> Result<Self> {
        self.with_all(&[(key, value)])
    }

    /// A copy with every `(key, value)` of `edits` set (in order), validated once: what a case
    /// of `railvib sweep` is.
    ///
    /// # Errors
    /// As [`with`](Self::with).
    pub fn with_all(&self, edits: &[(&str, f64)]) -> Result<Self> {
        if let Some(vd) = &self.vehicle_data {
            return Err(scenario_err(
                &self.source,
                vd.key(),
                "a scenario whose vehicle is data (a layout, file or train) cannot be edited key by key yet (railvib sweep does not take it): only railvib run takes it",
                None,
            ));
        }
        let mut raw = self.to_table();
        for &(key, value) in edits {
            let (section, name) = key.split_once('.').ok_or_else(|| {
                scenario_err(
                    &self.source,
                    key,
                    "expected section.key, e.g. excitation.speed_kmh",
                    None,
                )
            })?;
            let entry = raw
                .entry(section.to_string())
                .or_insert_with(|| toml::Value::Table(toml::Table::new()));
            let table = entry.as_table_mut().ok_or_else(|| {
                scenario_err(
                    &self.source,
                    key,
                    format!("[{section}] is not a table"),
                    None,
                )
            })?;
            let v = self.edit_value(key, table, name, value)?;
            if section == "excitation" && (name == "speed_kmh" || name == "speed_m_s") {
                table.remove("speed_kmh");
                table.remove("speed_m_s");
            }
            table.insert(name.to_string(), v);
        }
        // table paths are stored resolved: no base folder to add
        let mut s = Self::from_table(raw, &self.source, Path::new(""), "")?;
        // the keys written are the base's and the edits' (not every key of `to_table`)
        let mut given = self.given.0.clone();
        for &(key, _) in edits {
            if !given.iter().any(|g| g == key) {
                given.push(key.to_string());
            }
        }
        s.given = super::keys::Given(given);
        Ok(s)
    }

    /// The value `value` takes as `section.name` = `key` of the scenario's table, whose section
    /// `table` holds every key explicitly ([`to_table`](Self::to_table)): an integer key takes
    /// only whole numbers, a string, boolean, list or table key no number (what
    /// [`with_all`](Self::with_all) inserts, and the fast validation of a sweep too).
    ///
    /// # Errors
    /// [`Error::Scenario`] naming `key`: a number that is not whole for an integer key, or a
    /// key that takes no number.
    pub(crate) fn edit_value(
        &self,
        key: &str,
        table: &toml::Table,
        name: &str,
        value: f64,
    ) -> Result<toml::Value> {
        // the key's type is the one the full table already holds for it (every key is
        // explicit there): an integer key takes only whole numbers
        match table.get(name) {
            Some(toml::Value::Integer(_)) => {
                if !(value.is_finite() && value.fract() == 0.0 && value.abs() < 9.0e15) {
                    return Err(scenario_err(
                        &self.source,
                        key,
                        format!("{} is not allowed: must be a whole number", Num(value)),
                        None,
                    ));
                }
                Ok(toml::Value::Integer(value as i64))
            }
            Some(
                other @ (toml::Value::String(_)
                | toml::Value::Boolean(_)
                | toml::Value::Array(_)
                | toml::Value::Table(_)
                | toml::Value::Datetime(_)),
            ) => Err(scenario_err(
                &self.source,
                key,
                format!(
                    "takes {} (here {other}), not a number: --set gives numbers only; write it in the scenario file",
                    match other {
                        toml::Value::String(_) => "a string",
                        toml::Value::Boolean(_) => "true or false",
                        toml::Value::Array(_) => "a list",
                        _ => "a table",
                    }
                ),
                None,
            )),
            _ => Ok(toml::Value::Float(value)),
        }
    }

    /// The scenario as a scenario file's table, every key explicit (what [`with`](Self::with)
    /// edits and re-validates). The fields are the truth: a scenario changed field by field
    /// is changed here too.
    pub fn to_table(&self) -> toml::Table {
        use toml::Value;
        let table = |t: std::result::Result<toml::Table, _>| Value::Table(t.unwrap_or_default());
        let mut track = toml::Table::try_from(self.track).unwrap_or_default();
        track.insert(
            "first_wheel_offset".into(),
            Value::Float(self.first_wheel_offset),
        );
        if let Some(p) = &self.pattern {
            if let Ok(v) = Value::try_from(p) {
                track.insert("pattern".into(), v);
            }
        }
        let spectrum = match &self.spectrum {
            Spectrum::Table { path, .. } => {
                let mut t = toml::Table::new();
                t.insert("table".into(), Value::String(path.display().to_string()));
                Value::Table(t)
            }
            other => Value::String(other.key()),
        };
        let mut excitation = toml::Table::new();
        excitation.insert("speed_m_s".into(), Value::Float(self.speed));
        excitation.insert("spectrum".into(), spectrum);
        let a = &self.analysis;
        let mut analysis = toml::Table::new();
        analysis.insert("f_min_hz".into(), Value::Float(a.f_min_hz));
        analysis.insert("f_max_hz".into(), Value::Float(a.f_max_hz));
        analysis.insert("points".into(), Value::Integer(a.points as i64));
        let spacing = match a.spacing {
            Spacing::Log => "log",
            Spacing::Linear => "linear",
        };
        analysis.insert("spacing".into(), Value::String(spacing.into()));
        let model = match a.model {
            TrackModel::Symplectic => "symplectic",
            TrackModel::Fem { .. } => "fem",
            TrackModel::Rigid => "rigid",
        };
        analysis.insert("model".into(), Value::String(model.into()));
        let margin = match a.model {
            TrackModel::Fem { margin } => margin,
            _ => a.fem_margin,
        };
        analysis.insert("fem_margin".into(), Value::Float(margin));
        analysis.insert("grid_density".into(), Value::Float(a.grid_density));
        analysis.insert("sigma_tolerance".into(), Value::Float(a.sigma_tolerance));
        let bands = a
            .bands
            .iter()
            .map(|&(lo, hi)| Value::Array(vec![Value::Float(lo), Value::Float(hi)]))
            .collect();
        analysis.insert("bands".into(), Value::Array(bands));
        if !a.receptance_at.is_empty() {
            analysis.insert(
                "receptance_at".into(),
                Value::Array(a.receptance_at.iter().map(|&x| Value::Float(x)).collect()),
            );
        }
        let mut t = toml::Table::new();
        t.insert("vehicle".into(), table(toml::Table::try_from(self.vehicle)));
        t.insert("track".into(), Value::Table(track));
        t.insert("excitation".into(), Value::Table(excitation));
        t.insert("analysis".into(), Value::Table(analysis));
        t.insert(
            "simulation".into(),
            table(toml::Table::try_from(self.simulation)),
        );
        t
    }

    /// The output grid, Hz: `points` frequencies from `f_min_hz` to `f_max_hz` with `spacing`
    /// (what `psd.csv` and the pictures show; the σ do not depend on it).
    pub fn grid(&self) -> Vec<f64> {
        let a = &self.analysis;
        match a.spacing {
            Spacing::Log => crate::stats::log_grid(a.f_min_hz, a.f_max_hz, a.points),
            Spacing::Linear => crate::stats::linear_grid(a.f_min_hz, a.f_max_hz, a.points),
        }
    }

    /// The grid of [`crate::stats::converged_grid`] for this scenario: fine enough for the
    /// trapezoidal rule on the PSD to converge σ (about 1e-4 relative at density 0.5), so its
    /// size grows as 1/speed. The oracle of the quadrature of [`Scenario::run`], and the grid of
    /// the paper's figures.
    pub fn converged_grid(&self) -> Vec<f64> {
        let a = &self.analysis;
        let dmax = self.vehicle.wheel_distances()[3];
        let breaks = crate::stats::breakpoints_hz(self.spectrum.as_dyn().as_ref(), self.speed);
        crate::stats::converged_grid(
            a.f_min_hz,
            a.f_max_hz,
            self.speed / dmax,
            &breaks,
            a.grid_density,
        )
    }

    /// A copy on another track model (unvalidated here: the model checks it when built).
    pub fn with_track_model(&self, model: TrackModel) -> Self {
        let mut c = self.clone();
        c.analysis.model = model;
        c
    }

    /// A copy with the band `[f_min_hz, f_max_hz]` (unvalidated here, as
    /// [`with_track_model`](Self::with_track_model)).
    pub fn with_band(&self, f_min_hz: f64, f_max_hz: f64) -> Self {
        let mut c = self.clone();
        c.analysis.f_min_hz = f_min_hz;
        c.analysis.f_max_hz = f_max_hz;
        c
    }

    /// A copy with the density factor `grid_density` of the converged grid (unvalidated here,
    /// as [`with_track_model`](Self::with_track_model)).
    pub fn with_grid_density(&self, grid_density: f64) -> Self {
        let mut c = self.clone();
        c.analysis.grid_density = grid_density;
        c
    }

    /// The transfer matrices of this scenario's model on its output grid ([`Scenario::grid`]).
    ///
    /// # Errors
    /// As [`CoupledModel::transfer`].
    pub fn transfers<A: Field>(&self) -> Result<Vec<crate::coupled::Transfer<A>>> {
        self.transfers_on::<A>(&self.grid())
    }

    /// The transfer matrices of this scenario's model on the frequencies `f_hz`.
    ///
    /// # Errors
    /// As [`CoupledModel::transfer`].
    pub fn transfers_on<A: Field>(&self, f_hz: &[f64]) -> Result<Vec<crate::coupled::Transfer<A>>> {
        let m = self.model::<A>()?;
        crate::coupled::sweep::transfers(&m, f_hz, false, &|_, _| {})
    }

    /// PSDs of `responses` from precomputed transfers at this scenario's speed and spectrum.
    ///
    /// # Errors
    /// As [`crate::coupled::psd_from_transfers`].
    pub fn psds<A: Field>(
        &self,
        transfers: &[crate::coupled::Transfer<A>],
        responses: &[crate::coupled::Response],
    ) -> Result<Vec<crate::stats::Psd>> {
        let lags = self.vehicle.wheel_distances().map(|d| d / self.speed);
        let spectrum = self.spectrum.as_dyn();
        crate::coupled::psd_from_transfers(
            transfers,
            &lags,
            spectrum.as_ref(),
            self.speed,
            responses,
        )
    }

    /// The coupled model of the scenario.
    ///
    /// # Errors
    /// As [`CoupledModel::new`].
    pub fn model<A: Field>(&self) -> Result<CoupledModel<A>> {
        if let Some(spec) = &self.pattern {
            let pattern = spec
                .build(&self.track)
                .map_err(|(key, reason)| Error::Scenario {
                    file: self.source.clone(),
                    key: format!("track.{key}"),
                    reason,
                    line: None,
                })?;
            self.refuse_lost_digits::<A>()?;
            return CoupledModel::on_pattern(&self.vehicle, &pattern, self.first_wheel_offset);
        }
        self.refuse_lost_digits::<A>()?;
        CoupledModel::new(&self.vehicle, &self.track, self.first_wheel_offset)?
            .with_track_model(self.analysis.model)
    }

    /// The scenario as resolved, every key explicit, as a JSON value.
    pub fn resolved_json(&self) -> serde_json::Value {
        let a = &self.analysis;
        let mut track = serde_json::to_value(self.track).unwrap_or_default();
        if let Some(t) = track.as_object_mut() {
            t.insert("first_wheel_offset".into(), self.first_wheel_offset.into());
            if let Some(p) = &self.pattern {
                t.insert(
                    "pattern".into(),
                    serde_json::to_value(p).unwrap_or_default(),
                );
            }
        }
        serde_json::json!({
            "vehicle": match &self.vehicle_data {
                Some(vd) => vd.json(),
                None => serde_json::to_value(self.vehicle).unwrap_or_default(),
            },
            "track": track,
            "excitation": { "speed_m_s": self.speed, "speed_kmh": self.speed * 3.6, "spectrum": self.spectrum.key() },
            "analysis": {
                "f_min_hz": a.f_min_hz, "f_max_hz": a.f_max_hz, "points": a.points,
                "spacing": match a.spacing { Spacing::Log => "log", Spacing::Linear => "linear" },
                "model": match a.model { TrackModel::Symplectic => "symplectic", TrackModel::Fem { .. } => "fem", TrackModel::Rigid => "rigid" },
                "fem_margin": match a.model { TrackModel::Fem { margin } => margin, _ => a.fem_margin },
                "grid_density": a.grid_density,
                "sigma_tolerance": a.sigma_tolerance,
                "bands": a.bands.iter().map(|(l, h)| vec![*l, *h]).collect::<Vec<_>>(),
                "receptance_at": a.receptance_at,
            },
            "simulation": serde_json::to_value(self.simulation).unwrap_or_default(),
        })
    }
}

/// Reads a parameter section into `T` (whose serde derive has defaults and refuses unknown
/// fields), key by key so that an error names its key; `extra` keys belong to the section but
/// not to `T`. Errors are `(key, reason)`.
pub(crate) fn read_section<T>(
    table: &toml::Table,
    extra: &[&str],
) -> std::result::Result<T, (String, String)>
where
    T: serde::de::DeserializeOwned + Serialize + Default,
{
    let known = toml::Table::try_from(T::default()).unwrap_or_default();
    let mut own = toml::Table::new();
    for (key, value) in table {
        if extra.contains(&key.as_str()) {
            continue;
        }
        if !known.contains_key(key) {
            let mut keys: Vec<&str> = known.keys().map(String::as_str).collect();
            keys.extend(extra);
            return Err((
                key.clone(),
                format!("unknown key; expected one of {}", keys.join(", ")),
            ));
        }
        let mut one = toml::Table::new();
        one.insert(key.clone(), value.clone());
        T::deserialize(one).map_err(|e| (key.clone(), e.message().trim().to_string()))?;
        own.insert(key.clone(), value.clone());
    }
    T::deserialize(own).map_err(|e| ("-".to_string(), e.message().trim().to_string()))
}

/// A tabulated spectrum: `#` comment lines and blank lines skipped, then one optional header
/// (a non-numeric first line), then rows of two numbers. Any other row that does not parse is
/// refused with its 1-based line (the first element of the error). A regular file of at most
/// [`MAX_TABLE_BYTES`].
fn read_table(path: &Path) -> std::result::Result<Tabulated, (Option<usize>, String)> {
    let text = read_bounded(path, MAX_TABLE_BYTES).map_err(|e| (None, e))?;
    let mut pts = Vec::new();
    let mut first = true;
    for (i, line) in text.lines().enumerate() {
        let t = line.trim();
        if t.is_empty() || t.starts_with('#') {
            continue;
        }
        let is_first = std::mem::replace(&mut first, false);
        let cols: Vec<&str> = t
            .split(|c: char| c == ',' || c.is_whitespace())
            .filter(|s| !s.is_empty())
            .collect();
        let nums: std::result::Result<Vec<f64>, _> =
            cols.iter().map(|c| c.parse::<f64>()).collect();
        // a header has no numeric field: `0.001,1e-2O` is a data row with a typo
        let header = is_first && cols.iter().all(|c| c.parse::<f64>().is_err());
        match nums {
            Ok(v) if v.len() == 2 => pts.push((v[0], v[1])),
            Ok(v) => return Err((Some(i + 1), format!("{} columns, expected 2", v.len()))),
            Err(_) if header => continue,
            Err(_) => {
                let bad: Vec<&str> = cols
                    .iter()
                    .copied()
                    .filter(|c| c.parse::<f64>().is_err())
                    .collect();
                let shown: String = t.chars().take(80).collect();
                return Err((
                    Some(i + 1),
                    format!(
                        "`{shown}` is not two numbers (not a number: {}); only a non-numeric first line is a header",
                        bad.iter().map(|b| format!("`{}`", b.chars().take(40).collect::<String>())).collect::<Vec<_>>().join(", ")
                    ),
                ));
            }
        }
    }
    Tabulated::new(&pts).map_err(|e| (None, e.to_string()))
}

/// The rules on a scenario's values that [`Scenario::from_toml_str`] applies once the file is
/// read, one function each (the reason of the refusal; the caller names the key): the same
/// rules decide whether a case of a sweep is valid ([`super::Sweep::new`]).
pub(crate) mod rules {
    use super::{MAX_POINTS, MAX_RECEPTANCE_POINTS};
    use crate::coupled::TrackModel;
    use crate::error::Num;

    /// `track.first_wheel_offset` = `x` in `[0, l]`, m (`l` the sleeper spacing, or the
    /// pattern's length).
    pub(crate) fn offset(x: f64, l: f64) -> Result<(), String> {
        if !(x.is_finite() && (0.0..=l).contains(&x)) {
            return Err(format!(
                "{} is not allowed: must be in [0, {}] m (the sleeper spacing, or the pattern's length)",
                Num(x),
                Num(l)
            ));
        }
        Ok(())
    }

    /// The speed `m_s` (m/s) in `(0, 1000]`; `given` is the value as written (km/h or m/s).
    pub(crate) fn speed(given: f64, m_s: f64) -> Result<(), String> {
        if !(m_s.is_finite() && m_s > 0.0 && m_s <= 1000.0) {
            return Err(format!(
                "{} is not allowed: must be > 0 and at most 3600 km/h (1000 m/s)",
                Num(given)
            ));
        }
        Ok(())
    }

    /// `analysis.f_min_hz` at least [`crate::track::MIN_FREQUENCY_HZ`].
    pub(crate) fn f_min(f_min: f64) -> Result<(), String> {
        if !(f_min.is_finite() && f_min >= crate::track::MIN_FREQUENCY_HZ) {
            return Err(format!("{} is not allowed: must be at least 1e-6 Hz (the irregularity PSDs are singular at 0; below 1e-6 Hz, a period of 11.6 days, nothing moves and the numbers lose their digits)", Num(f_min)));
        }
        Ok(())
    }

    /// `analysis.f_max_hz` above `f_min` and at most 1e5 Hz.
    pub(crate) fn f_max(f_max: f64, f_min: f64) -> Result<(), String> {
        if !(f_max.is_finite() && f_max > f_min && f_max <= 1e5) {
            return Err(format!(
                "{} is not allowed: must be above f_min_hz = {} and at most 1e5 Hz",
                Num(f_max),
                Num(f_min)
            ));
        }
        Ok(())
    }

    /// `analysis.points` in `2..=MAX_POINTS`, as a count.
    pub(crate) fn points(p: i64) -> Result<usize, String> {
        if (2..=MAX_POINTS as i64).contains(&p) {
            return Ok(p as usize);
        }
        Err(format!("{p} is not allowed: must be an integer in 2..={MAX_POINTS} (the points of psd.csv and the pictures; the sigma do not depend on them)"))
    }

    /// `analysis.fem_margin` in `(0, 1e4]` m.
    pub(crate) fn fem_margin(margin: f64) -> Result<(), String> {
        if !(margin.is_finite() && margin > 0.0 && margin <= 1e4) {
            return Err(format!(
                "{} is not allowed: must be in (0, 1e4] m",
                Num(margin)
            ));
        }
        Ok(())
    }

    /// `analysis.grid_density` in `[0.01, 100]`.
    pub(crate) fn grid_density(d: f64) -> Result<(), String> {
        if !(d.is_finite() && (0.01..=100.0).contains(&d)) {
            return Err(format!("{} is not allowed: must be in [0.01, 100]", Num(d)));
        }
        Ok(())
    }

    /// `analysis.sigma_tolerance` in `[1e-10, 1e-2]`.
    pub(crate) fn sigma_tolerance(t: f64) -> Result<(), String> {
        if !(t.is_finite() && (1e-10..=1e-2).contains(&t)) {
            return Err(format!(
                "{} is not allowed: must be in [1e-10, 1e-2]",
                Num(t)
            ));
        }
        Ok(())
    }

    /// One band `[lo, hi]` of `analysis.bands` (Hz), within `[f_min, f_max]`.
    pub(crate) fn band(b: &[f64], f_min: f64, f_max: f64) -> Result<(f64, f64), String> {
        if b.len() != 2 || !(b[0].is_finite() && b[1].is_finite() && b[0] >= 0.0 && b[1] > b[0]) {
            return Err(format!(
                "{b:?} is not a band [lo, hi] with 0 <= lo < hi (Hz)"
            ));
        }
        if b[0] < f_min || b[1] > f_max {
            return Err(format!(
                "[{}, {}] Hz reaches outside the analysis band [{}, {}] Hz (f_min_hz, f_max_hz): its sigma would be labelled with a band it was not integrated over",
                Num(b[0]), Num(b[1]), Num(f_min), Num(f_max)
            ));
        }
        Ok((b[0], b[1]))
    }

    /// `analysis.receptance_at`: at most [`MAX_RECEPTANCE_POINTS`] positions, finite, within
    /// 1e6 sleeper spacings `spacing` of x = 0, and on a pattern of length `pattern_length`
    /// (m) in `[0, pattern_length]`.
    pub(crate) fn receptance_at(
        xs: &[f64],
        spacing: f64,
        pattern_length: Option<f64>,
    ) -> Result<(), String> {
        let limit = 1e6 * spacing;
        if xs.len() > MAX_RECEPTANCE_POINTS {
            return Err(format!(
                "{} positions: at most {MAX_RECEPTANCE_POINTS}",
                xs.len()
            ));
        }
        if let Some(x) = xs.iter().find(|x| !(x.is_finite() && x.abs() <= limit)) {
            return Err(format!("{} is not allowed: positions must be finite and within 1e6 sleeper spacings of x = 0 (m)", Num(*x)));
        }
        // on a pattern, positions are pattern coordinates (as `first_wheel_offset`): [0, L]
        if let Some(len) = pattern_length {
            if let Some(x) = xs
                .iter()
                .find(|x| !(x.is_finite() && (0.0..=len).contains(*x)))
            {
                return Err(format!("{} is not allowed with a [track.pattern]: positions are pattern coordinates, in [0, {}] m (the pattern's length; x = 0 is the sleeper at the right end of its last span)", Num(*x), Num(len)));
            }
        }
        Ok(())
    }

    /// A `[track.pattern]` runs on the symplectic track only.
    pub(crate) fn pattern_model(pattern: bool, model: TrackModel) -> Result<(), String> {
        if pattern && model != TrackModel::Symplectic {
            return Err(
                "a [track.pattern] runs on the infinite periodic track only (\"symplectic\")"
                    .into(),
            );
        }
        Ok(())
    }
}
