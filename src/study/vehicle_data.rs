//! A scenario's vehicle as data (issue 28): a `[vehicle] layout` other than the paper's, a
//! `[vehicle] file` in the [`crate::vehicle::spec`] format, or a `[train]` of such vehicles
//! (the keys are documented in [`super::scenario`]). Read into a [`VehicleData`]; only
//! `railvib run` takes it ([`Scenario::run_vehicle`]); every other command refuses the keys by
//! name ([`super::keys`]).

use super::scenario::{read_bounded, read_section, Scenario};
use crate::coupled::filon::{BandVariance, VehicleResponse, Weight};
use crate::coupled::{TrackModel, VehicleTrackModel};
use crate::error::{Error, Num, Result};
use crate::scalar::Field;
use crate::stats::Psd;
use crate::vehicle::layouts::{self, Coupler, ThreeAxleBogieParams, TrainCar, TwoAxleWagonParams};
use crate::vehicle::{LinearVehicle, VehicleParams};
use std::path::{Path, PathBuf};

/// The largest vehicle file read (bytes, 1 MiB, as a scenario file): a longer one, or one that
/// is not a regular file, is refused naming the `file` key and the path.
pub const MAX_VEHICLE_FILE_BYTES: u64 = 1 << 20;

/// The most cars of a `[train]` (an 8-car train of paper cars is 80 dofs and 32 contacts; the
/// work budget refuses what it cannot run in any case).
pub const MAX_TRAIN_CARS: usize = 16;

/// The name of the output [`Scenario::run_vehicle`] takes for the ride indices (Sperling's
/// W_z, ISO 2631-1 Wk, the 1/3-octave bands): the layouts' car-body bounce acceleration (a
/// vehicle file's output of that name; in a train, the first car's).
pub const BOUNCE_OUTPUT: &str = "car-body bounce acceleration";

/// Where one vehicle comes from.
#[derive(Debug, Clone, PartialEq)]
pub enum VehicleSource {
    /// `layout = "paper"` with [`VehicleParams`] (in a train; a single `[vehicle]` of layout
    /// `"paper"` is the paper's path itself).
    Paper(VehicleParams),
    /// `layout = "two-axle-wagon"`.
    TwoAxleWagon(TwoAxleWagonParams),
    /// `layout = "three-axle-bogies"`.
    ThreeAxleBogies(ThreeAxleBogieParams),
    /// `file = "…"`: a [`crate::vehicle::spec`] file, as resolved.
    File(PathBuf),
}

impl VehicleSource {
    /// The source as JSON (for `summary.json`).
    fn json(&self) -> serde_json::Value {
        match self {
            Self::Paper(p) => {
                serde_json::json!({"layout": "paper", "params": serde_json::to_value(p).unwrap_or_default()})
            }
            Self::TwoAxleWagon(p) => {
                serde_json::json!({"layout": "two-axle-wagon", "params": serde_json::to_value(p).unwrap_or_default()})
            }
            Self::ThreeAxleBogies(p) => {
                serde_json::json!({"layout": "three-axle-bogies", "params": serde_json::to_value(p).unwrap_or_default()})
            }
            Self::File(p) => serde_json::json!({"file": p.display().to_string()}),
        }
    }
}

/// What the scenario file described.
#[derive(Debug, Clone, PartialEq)]
pub enum VehicleDescription {
    /// One `[vehicle]`.
    Single(VehicleSource),
    /// A `[train]`: cars with their offsets (m behind the first car's reference point) and
    /// the coupler between neighbouring bodies, if any.
    Train {
        /// The cars and their offsets, m.
        cars: Vec<(VehicleSource, f64)>,
        /// `[train.coupler]`.
        coupler: Option<Coupler>,
    },
}

/// A vehicle given as data in a scenario: its description and the [`LinearVehicle`] built
/// from it. Two are equal when their descriptions are (the vehicle is a function of it).
#[derive(Debug, Clone)]
pub struct VehicleData {
    /// What the file said.
    pub description: VehicleDescription,
    /// The vehicle.
    pub vehicle: LinearVehicle,
    /// The output the ride indices are computed for ([`BOUNCE_OUTPUT`]), if the vehicle has it.
    pub bounce: Option<usize>,
}

impl PartialEq for VehicleData {
    fn eq(&self, other: &Self) -> bool {
        self.description == other.description
    }
}

impl VehicleData {
    /// The scenario key that names this vehicle (for messages): `vehicle.layout`,
    /// `vehicle.file` or `train.vehicles`.
    pub fn key(&self) -> &'static str {
        match &self.description {
            VehicleDescription::Single(VehicleSource::File(_)) => "vehicle.file",
            VehicleDescription::Single(_) => "vehicle.layout",
            VehicleDescription::Train { .. } => "train.vehicles",
        }
    }

    /// The description as JSON (for `summary.json`).
    pub fn json(&self) -> serde_json::Value {
        match &self.description {
            VehicleDescription::Single(s) => s.json(),
            VehicleDescription::Train { cars, coupler } => serde_json::json!({
                "train": cars.iter().map(|(s, o)| serde_json::json!({"vehicle": s.json(), "offset_m": o})).collect::<Vec<_>>(),
                "coupler": coupler.map(|c| serde_json::json!({"stiffness": c.stiffness, "damping": c.damping})),
            }),
        }
    }
}

/// A refusal: the full key and the reason.
type Refusal = (String, String);

fn refuse(key: impl Into<String>, reason: impl Into<String>) -> Refusal {
    (key.into(), reason.into())
}

const LAYOUTS: &str = "\"paper\", \"two-axle-wagon\" or \"three-axle-bogies\"";

/// Reads a parameter struct from the table `t` (keys under `prefix`), `extra` keys skipped,
/// then validates it with `validate`.
fn params<T>(
    t: &toml::Table,
    prefix: &str,
    extra: &[&str],
    validate: impl Fn(&T) -> Result<()>,
) -> std::result::Result<T, Refusal>
where
    T: serde::de::DeserializeOwned + serde::Serialize + Default,
{
    let p: T = read_section(t, extra).map_err(|(k, r)| refuse(format!("{prefix}.{k}"), r))?;
    validate(&p).map_err(|e| match e {
        Error::InvalidParameter {
            name,
            value,
            allowed,
        } => refuse(
            format!("{prefix}.{name}"),
            format!("{} is not allowed: must be {allowed}", Num(value)),
        ),
        other => refuse(prefix, other.to_string()),
    })?;
    Ok(p)
}

/// One vehicle from the table `t` (a `[vehicle]` or a `[[train.vehicles]]` entry, keys under
/// `prefix`), with `extra` keys of the entry skipped; `None` when it has neither `layout` nor
/// `file`.
fn source(
    t: &toml::Table,
    prefix: &str,
    extra: &[&str],
    base_dir: &Path,
) -> std::result::Result<Option<VehicleSource>, Refusal> {
    let key = |k: &str| format!("{prefix}.{k}");
    match (t.get("layout"), t.get("file")) {
        (None, None) => Ok(None),
        (Some(_), Some(_)) => Err(refuse(
            key("file"),
            "give layout or file, not both (a file is the whole vehicle)",
        )),
        (None, Some(f)) => {
            let Some(f) = f.as_str() else {
                return Err(refuse(
                    key("file"),
                    format!("{f} is not a string (a path relative to the scenario's folder)"),
                ));
            };
            if let Some(other) = t
                .keys()
                .find(|k| *k != "file" && !extra.contains(&k.as_str()))
            {
                return Err(refuse(
                    key(other),
                    format!("unknown key beside file = \"{f}\" (the file is the whole vehicle); expected only file{}", extra.iter().map(|e| format!(", {e}")).collect::<String>()),
                ));
            }
            Ok(Some(VehicleSource::File(base_dir.join(f))))
        }
        (Some(l), None) => {
            let mut skip = vec!["layout"];
            skip.extend_from_slice(extra);
            let s = match l.as_str() {
                Some("paper") => {
                    VehicleSource::Paper(params(t, prefix, &skip, VehicleParams::validate)?)
                }
                Some("two-axle-wagon") => VehicleSource::TwoAxleWagon(params(
                    t,
                    prefix,
                    &skip,
                    TwoAxleWagonParams::validate,
                )?),
                Some("three-axle-bogies") => VehicleSource::ThreeAxleBogies(params(
                    t,
                    prefix,
                    &skip,
                    ThreeAxleBogieParams::validate,
                )?),
                _ => return Err(refuse(key("layout"), format!("{l} is not {LAYOUTS}"))),
            };
            Ok(Some(s))
        }
    }
}

/// Builds the vehicle of `s` (`prefix` names its keys in errors).
fn build(s: &VehicleSource, prefix: &str) -> std::result::Result<LinearVehicle, Refusal> {
    let layout_err = |e: Error| refuse(format!("{prefix}.layout"), e.to_string());
    match s {
        VehicleSource::Paper(p) => layouts::paper(p).map_err(layout_err),
        VehicleSource::TwoAxleWagon(p) => layouts::two_axle_wagon(p).map_err(layout_err),
        VehicleSource::ThreeAxleBogies(p) => layouts::three_axle_bogies(p).map_err(layout_err),
        VehicleSource::File(path) => {
            let name = path.display().to_string();
            let text = read_bounded(path, MAX_VEHICLE_FILE_BYTES)
                .map_err(|e| refuse(format!("{prefix}.file"), format!("{name} {e}")))?;
            crate::vehicle::spec::from_toml(&name, &text).map_err(|e| {
                refuse(
                    format!("{prefix}.file"),
                    format!("{name}: {e} (the vehicle::spec format)"),
                )
            })
        }
    }
}

/// The offset of a train car, `offset_m` (m; default 0 for the first car only).
fn offset(t: &toml::Table, prefix: &str, first: bool) -> std::result::Result<f64, Refusal> {
    let key = format!("{prefix}.offset_m");
    match t.get("offset_m") {
        None if first => Ok(0.0),
        None => Err(refuse(
            key,
            "missing: every car after the first needs offset_m, m from the first car's reference point (its leading wheelset) to this car's",
        )),
        Some(v) => {
            let x = v
                .as_float()
                .or_else(|| v.as_integer().map(|i| i as f64))
                .ok_or_else(|| refuse(key.clone(), format!("{v} is not a number (m)")))?;
            if !(x.is_finite() && (0.0..=1e5).contains(&x)) {
                return Err(refuse(
                    key,
                    format!("{} is not allowed: must be in [0, 1e5] m", Num(x)),
                ));
            }
            Ok(x)
        }
    }
}

/// `[train.coupler]`: `stiffness` (N/m) and `damping` (N·s/m), both required, finite, ≥ 0.
fn coupler(v: &toml::Value) -> std::result::Result<Coupler, Refusal> {
    let t = v
        .as_table()
        .ok_or_else(|| refuse("train.coupler", "not a table (stiffness, damping)"))?;
    if let Some(k) = t
        .keys()
        .find(|k| !matches!(k.as_str(), "stiffness" | "damping"))
    {
        return Err(refuse(
            format!("train.coupler.{k}"),
            "unknown key; expected one of stiffness, damping",
        ));
    }
    let num = |k: &str, unit: &str| {
        let key = format!("train.coupler.{k}");
        let v = t
            .get(k)
            .ok_or_else(|| refuse(key.clone(), format!("missing ({unit})")))?;
        let x = v
            .as_float()
            .or_else(|| v.as_integer().map(|i| i as f64))
            .ok_or_else(|| refuse(key.clone(), format!("{v} is not a number ({unit})")))?;
        if !(x.is_finite() && x >= 0.0) {
            return Err(refuse(
                key,
                format!("{} is not allowed: must be finite and >= 0 {unit}", Num(x)),
            ));
        }
        Ok(x)
    };
    Ok(Coupler {
        stiffness: num("stiffness", "N/m")?,
        damping: num("damping", "N s/m")?,
    })
}

/// The train of `[train]`.
fn train(t: &toml::Table, base_dir: &Path) -> std::result::Result<VehicleData, Refusal> {
    if let Some(k) = t
        .keys()
        .find(|k| !matches!(k.as_str(), "vehicles" | "coupler"))
    {
        return Err(refuse(
            format!("train.{k}"),
            "unknown key; expected vehicles ([[train.vehicles]]) and coupler ([train.coupler])",
        ));
    }
    let entries = t
        .get("vehicles")
        .and_then(toml::Value::as_array)
        .ok_or_else(|| {
            refuse(
                "train.vehicles",
                "missing or not an array of tables: give each car as [[train.vehicles]]",
            )
        })?;
    if entries.is_empty() || entries.len() > MAX_TRAIN_CARS {
        return Err(refuse(
            "train.vehicles",
            format!("{} cars: a train has 1..={MAX_TRAIN_CARS}", entries.len()),
        ));
    }
    let mut cars = Vec::new();
    let mut built = Vec::new();
    for (i, e) in entries.iter().enumerate() {
        let prefix = format!("train.vehicles[{}]", i + 1);
        let et = e
            .as_table()
            .ok_or_else(|| refuse(prefix.clone(), "not a table ([[train.vehicles]])"))?;
        let s = source(et, &prefix, &["offset_m"], base_dir)?.ok_or_else(|| {
            refuse(
                format!("{prefix}.layout"),
                format!("missing: give layout = {LAYOUTS} or file = \"vehicle.toml\""),
            )
        })?;
        let off = offset(et, &prefix, i == 0)?;
        built.push(TrainCar {
            vehicle: build(&s, &prefix)?,
            offset: off,
        });
        cars.push((s, off));
    }
    let coupler = t.get("coupler").map(coupler).transpose()?;
    let vehicle =
        layouts::train(&built, coupler).map_err(|e| refuse("train.vehicles", e.to_string()))?;
    let bounce = vehicle
        .outputs()
        .iter()
        .position(|o| o.name == format!("car 1: {BOUNCE_OUTPUT}"));
    Ok(VehicleData {
        description: VehicleDescription::Train { cars, coupler },
        vehicle,
        bounce,
    })
}

/// The vehicle of a scenario file's `[vehicle]` and `[train]` tables: `None` for the paper's
/// path (no `layout`/`file`, or `layout = "paper"`: then `[vehicle]` less `layout` is read
/// into [`VehicleParams`] as before). Errors are the full key and the reason.
pub(crate) fn read(
    vehicle: &toml::Table,
    train_table: &toml::Table,
    base_dir: &Path,
) -> std::result::Result<Option<VehicleData>, Refusal> {
    if !train_table.is_empty() {
        if !vehicle.is_empty() {
            return Err(refuse(
                "train",
                "[vehicle] and [train] together: give one vehicle in [vehicle], or every car (its layout or file) in [[train.vehicles]]",
            ));
        }
        return train(train_table, base_dir).map(Some);
    }
    match source(vehicle, "vehicle", &[], base_dir)? {
        None | Some(VehicleSource::Paper(_)) => Ok(None),
        Some(s) => {
            let v = build(&s, "vehicle")?;
            let bounce = v.outputs().iter().position(|o| o.name == BOUNCE_OUTPUT);
            Ok(Some(VehicleData {
                description: VehicleDescription::Single(s),
                vehicle: v,
                bounce,
            }))
        }
    }
}

/// The result of [`Scenario::run_vehicle`].
#[derive(Debug, Clone)]
pub struct VehicleRunResult {
    /// The scenario.
    pub scenario: Scenario,
    /// The responses' names and units, in the order of [`VehicleTrackModel::psd`]: every
    /// output, then each contact's force (N), then the rail's displacement under it (m).
    pub responses: Vec<(String, String)>,
    /// PSDs on the output grid, one per response (per rad/s; `psd.csv` writes them per Hz).
    pub psds: Vec<Psd>,
    /// σ of every response over the analysis band, and its estimated error (its unit).
    pub std: Vec<(f64, f64)>,
    /// Per extra band: σ of every response and its estimated error.
    pub bands: Vec<Vec<(f64, f64)>>,
    /// The ride indices, if the vehicle has [`BOUNCE_OUTPUT`].
    pub ride: Option<Ride>,
    /// The largest estimated relative error of any σ of the run.
    pub max_relative_error: f64,
    /// Whether every estimate is within `sigma_tolerance`.
    pub converged: bool,
    /// Solves of the quadrature.
    pub solves: usize,
    /// The plan that solved the rail.
    pub plan: crate::coupled::Plan,
    /// Frequencies the planned kernel declined: of the quadrature.
    pub fallbacks: Vec<crate::coupled::Fallback>,
    /// Warnings.
    pub warnings: Vec<String>,
}

/// The ride indices of a vehicle's car-body bounce acceleration ([`BOUNCE_OUTPUT`]).
#[derive(Debug, Clone, PartialEq)]
pub struct Ride {
    /// The output's name.
    pub output: String,
    /// 1/3-octave bands (rms, m/s²) and their estimated errors.
    pub third_octave: Vec<(crate::indices::Band, f64)>,
    /// ISO 2631-1 Wk-weighted rms, m/s², and its estimated error.
    pub iso2631_wk_rms: (f64, f64),
}

impl Ride {
    /// Sperling's W_z on the bands with centres in 0.5–30 Hz, each rms raised by `errors`
    /// times its estimated error.
    fn sperling(&self, errors: f64) -> f64 {
        let bands: Vec<crate::indices::Band> = self
            .third_octave
            .iter()
            .filter(|(b, _)| b.centre_hz >= 0.5 * (1.0 - 1e-12) && b.centre_hz <= 30.0)
            .map(|(b, e)| crate::indices::Band {
                rms: b.rms + errors * e,
                ..*b
            })
            .collect();
        crate::indices::sperling_from_bands(&bands)
    }

    /// Sperling's W_z of the bounce acceleration.
    pub fn sperling_wz(&self) -> f64 {
        self.sperling(0.0)
    }
}

/// The requests of a vehicle run: every response over the band, every response per extra
/// band, and with a bounce output its 1/3-octave bands and its Wk-weighted variance.
fn requests(s: &Scenario, vd: &VehicleData) -> Vec<Option<BandVariance<VehicleResponse>>> {
    let (f0, f1) = (s.analysis.f_min_hz, s.analysis.f_max_hz);
    let all = all_responses(&vd.vehicle);
    let mut q: Vec<Option<BandVariance<VehicleResponse>>> = all
        .iter()
        .map(|&r| Some(BandVariance::new(r, f0, f1)))
        .collect();
    for &(lo, hi) in &s.analysis.bands {
        q.extend(all.iter().map(|&r| Some(BandVariance::new(r, lo, hi))));
    }
    if let Some(b) = vd.bounce {
        let r = VehicleResponse::Output(b);
        for (_, lo, hi) in super::run::third_octave_span(f0, f1) {
            let (lo, hi) = (lo.max(f0), hi.min(f1));
            q.push((hi > lo).then(|| BandVariance::new(r, lo, hi)));
        }
        q.push(Some(
            BandVariance::new(r, f0, f1).weighted(Weight::Iso2631Wk),
        ));
    }
    q
}

/// Every response of `v`, in the order of [`VehicleTrackModel::psd`].
fn all_responses(v: &LinearVehicle) -> Vec<VehicleResponse> {
    let w = v.wheels();
    (0..v.outputs().len())
        .map(VehicleResponse::Output)
        .chain((0..w).map(VehicleResponse::ContactForce))
        .chain((0..w).map(VehicleResponse::RailDisplacement))
        .collect()
}

/// The names and units of [`all_responses`].
fn response_names(v: &LinearVehicle) -> Vec<(String, String)> {
    let w = v.wheels();
    v.outputs()
        .iter()
        .map(|o| (o.name.clone(), o.unit.clone()))
        .chain((1..=w).map(|j| (format!("contact {j} force"), "N".into())))
        .chain((1..=w).map(|j| (format!("rail displacement at contact {j}"), "m".into())))
        .collect()
}

/// Estimated µs per solve of a vehicle of `w` contacts on the general `W`-contact coupling
/// beside the rail's own solve: `4 W²` (the coupling and the quadrature's `W(W − 1)/2` cross
/// factors per node; fitted above the measured points: the paper's vehicle as data on the
/// general path 207 µs a transfer, an 8-car train of 32 contacts 1.65 ms a transfer and
/// 11.7 s for 2873 quadrature solves, 4.1 ms a solve; `benches/vehicle_track.rs`,
/// `benches/vehicle_sigma.rs`).
pub(crate) fn contact_us(w: usize) -> f64 {
    4.0 * (w * w) as f64
}

impl Scenario {
    /// The model of the scenario's vehicle data on its track model.
    ///
    /// # Errors
    /// As [`VehicleTrackModel::symplectic`], [`VehicleTrackModel::on_pattern`],
    /// [`VehicleTrackModel::fem`].
    pub fn vehicle_model<A: Field>(&self, v: &LinearVehicle) -> Result<VehicleTrackModel<A>> {
        let x = v.contact_positions(self.first_wheel_offset);
        if let Some(spec) = &self.pattern {
            let pattern = spec
                .build(&self.track)
                .map_err(|(key, reason)| Error::Scenario {
                    file: self.source.clone(),
                    key: format!("track.{key}"),
                    reason,
                    line: None,
                })?;
            return VehicleTrackModel::on_pattern(v, &pattern, &x);
        }
        match self.analysis.model {
            TrackModel::Symplectic => VehicleTrackModel::symplectic(v, &self.track, &x),
            TrackModel::Fem { margin } => VehicleTrackModel::fem(v, &self.track, &x, margin),
            TrackModel::Rigid => Ok(VehicleTrackModel::rigid(v)),
        }
    }

    /// The estimated work of [`Scenario::run_vehicle`]: the output grid's points and the
    /// quadrature's initial nodes (its panels broken at the spectrum's jumps and at the
    /// vehicle's own pole breaks, at most [`crate::coupled::filon::max_pole_breaks`] of its
    /// dofs) and 1.5 times as many for the refinement, each at the track's cost per solve
    /// (as [`Scenario::work`], the symplectic track by its general path) plus
    /// [`contact_us`] for its `W` contacts.
    ///
    /// # Errors
    /// As [`crate::coupled::filon::vehicle_pole_breaks_hz`], [`crate::coupled::filon::panels`].
    pub(crate) fn vehicle_work(&self, vd: &VehicleData) -> Result<super::Work> {
        let poles = crate::coupled::filon::vehicle_pole_breaks_hz(&vd.vehicle)?;
        debug_assert!(poles.len() <= crate::coupled::filon::max_pole_breaks(vd.vehicle.dofs()));
        let ranges: Vec<(f64, f64)> = requests(self, vd)
            .iter()
            .flatten()
            .map(|b| (b.f_lo_hz, b.f_hi_hz))
            .collect();
        let mut breaks = crate::stats::breakpoints_hz(self.spectrum.as_dyn().as_ref(), self.speed);
        breaks.extend_from_slice(&poles);
        let panels = crate::coupled::filon::panels(&ranges, &breaks, self.analysis.grid_density)?;
        let quadrature_solves = crate::coupled::filon::initial_nodes(panels.len());
        let w = vd.vehicle.wheels();
        let e = self.track.elements_per_span as f64;
        let (track_us, what, cost_key) = match (&self.pattern, self.analysis.model) {
            (Some(p), _) => {
                let d = 2.0 * (p.spans as f64 * e + 1.0) + 2.0 * p.spans as f64;
                (
                    20.0 + 0.15 * d * d,
                    format!("a pattern of {} spans", p.spans),
                    "track.pattern.spans",
                )
            }
            (None, TrackModel::Rigid) => (3.0, "the rigid track".to_string(), "analysis.model"),
            (None, TrackModel::Symplectic) => (
                200.0 + 1.1 * e * e,
                format!("the symplectic track's general path with elements_per_span = {e}"),
                "track.elements_per_span",
            ),
            (None, TrackModel::Fem { margin }) => {
                let d = vd
                    .vehicle
                    .contacts()
                    .iter()
                    .map(|c| c.distance)
                    .fold(0.0, f64::max);
                let n = ((2.0 * margin + d) / self.track.sleeper_spacing).ceil() * e;
                (
                    2.0 * n * (1.0 + n / 20_000.0),
                    format!("the FEM track of {n} elements"),
                    "analysis.fem_margin",
                )
            }
        };
        Ok(super::Work {
            output_solves: self.analysis.points,
            quadrature_solves,
            refinement_solves: super::budget::refinement_solves(quadrature_solves),
            us_per_solve: track_us + contact_us(w),
            per_solve: format!("{what}, with {w} contacts"),
            cost_key,
        })
    }

    /// Refuses a run of the vehicle data over [`super::WORK_BUDGET_S`], naming the key that
    /// drives it: the vehicle's key (`train.vehicles`, …) when its contacts' cost is the
    /// larger part of a solve, else as [`Scenario::check_budget`].
    ///
    /// # Errors
    /// [`Error::Scenario`] naming that key, with the estimate.
    pub(crate) fn check_vehicle_budget(&self, vd: &VehicleData) -> Result<()> {
        let w = self.vehicle_work(vd)?;
        let s = w.seconds();
        if s <= super::WORK_BUDGET_S {
            return Ok(());
        }
        let contacts = contact_us(vd.vehicle.wheels());
        let key = if w.quadrature_solves + w.refinement_solves < w.output_solves {
            "analysis.points"
        } else if contacts * 2.0 > w.us_per_solve {
            vd.key()
        } else if w.us_per_solve - contacts > 100.0 {
            w.cost_key
        } else {
            "analysis.grid_density"
        };
        Err(Error::Scenario {
            file: self.source.clone(),
            key: key.into(),
            reason: format!(
                "the run would take about {s:.1} s on one core ({} output points + {} quadrature nodes and 1.5 times as many for their refinement, each a solve of {} at about {:.0} us), more than the budget of {} s; lower analysis.points, analysis.grid_density or the band's ratio f_max_hz/f_min_hz, or the vehicle's contacts",
                w.output_solves, w.quadrature_solves, w.per_solve, w.us_per_solve, super::WORK_BUDGET_S
            ),
            line: None,
        })
    }

    /// Runs a scenario whose vehicle is data ([`Scenario::vehicle_data`]): its
    /// [`VehicleTrackModel`] on the scenario's track model, σ of every response over the
    /// analysis band and the extra bands by [`crate::coupled::filon::variances_of`], PSDs on
    /// the output grid by [`VehicleTrackModel::psd`], and the ride indices of
    /// [`BOUNCE_OUTPUT`] if the vehicle has it.
    ///
    /// # Errors
    /// [`Error::Scenario`] naming `vehicle.layout` when the scenario has no vehicle data (run
    /// it by [`Scenario::run`]); as [`Scenario::run`] for the keys and the budget; any
    /// numerical failure.
    pub fn run_vehicle<A: Field>(&self, parallel: bool) -> Result<VehicleRunResult> {
        let Some(vd) = &self.vehicle_data else {
            return Err(Error::Scenario {
                file: self.source.clone(),
                key: "vehicle.layout".into(),
                reason: "the scenario's vehicle is the paper's: run it by Scenario::run".into(),
                line: None,
            });
        };
        self.refuse_unused(super::Command::Run)?;
        self.check_vehicle_budget(vd)?;
        let model = self.vehicle_model::<A>(&vd.vehicle)?;
        let spec = self.spectrum.as_dyn();
        let psds = model.psd(spec.as_ref(), self.speed, &self.grid())?;
        let req = requests(self, vd);
        let asked: Vec<BandVariance<VehicleResponse>> = req.iter().flatten().copied().collect();
        let work = self.vehicle_work(vd)?;
        let spare = (super::WORK_BUDGET_S - work.seconds()).max(0.0) / (work.us_per_solve * 1e-6);
        let accuracy = crate::coupled::filon::Accuracy {
            density: self.analysis.grid_density,
            tolerance: self.analysis.sigma_tolerance,
            max_solves: work.quadrature_solves + work.refinement_solves + spare.min(1e9) as usize,
        };
        let v = crate::coupled::filon::variances_of(
            &model,
            spec.as_ref(),
            self.speed,
            &asked,
            &accuracy,
            parallel,
        )?;
        let max_relative_error = v
            .sigma_relative_errors()
            .iter()
            .copied()
            .fold(0.0, f64::max);
        let sigma_and_error = |x: f64, e: f64| {
            let sigma = x.max(0.0).sqrt();
            (sigma, if e == 0.0 { 0.0 } else { e / (2.0 * sigma) })
        };
        let mut values = v.values.iter().zip(&v.errors);
        let mut all = req.iter().map(|r| match r {
            Some(_) => values
                .next()
                .map_or((0.0, 0.0), |(&x, &e)| sigma_and_error(x, e)),
            None => (0.0, 0.0),
        });
        let n = all_responses(&vd.vehicle).len();
        let std: Vec<(f64, f64)> = all.by_ref().take(n).collect();
        let bands: Vec<Vec<(f64, f64)>> = self
            .analysis
            .bands
            .iter()
            .map(|_| all.by_ref().take(n).collect())
            .collect();
        let ride = vd.bounce.map(|b| {
            let (f0, f1) = (self.analysis.f_min_hz, self.analysis.f_max_hz);
            let third_octave = super::run::third_octave_span(f0, f1)
                .into_iter()
                .map(|(c, lo, hi)| {
                    let (rms, err) = all.next().unwrap_or((0.0, 0.0));
                    let band = crate::indices::Band {
                        centre_hz: c,
                        lower_hz: lo,
                        upper_hz: hi,
                        rms,
                    };
                    (band, err)
                })
                .collect();
            Ride {
                output: vd.vehicle.outputs()[b].name.clone(),
                third_octave,
                iso2631_wk_rms: all.next().unwrap_or((0.0, 0.0)),
            }
        });
        let mut warnings = self.warnings();
        if !v.converged {
            warnings.push(format!(
                "the sigma quadrature did not reach analysis.sigma_tolerance = {:e} within the work budget: the largest estimated relative error is {:.2e} (after {} solves), an estimate and not a bound; raise sigma_tolerance or narrow the band",
                self.analysis.sigma_tolerance, max_relative_error, v.solves
            ));
        }
        Ok(VehicleRunResult {
            scenario: self.clone(),
            responses: response_names(&vd.vehicle),
            psds,
            std,
            bands,
            ride,
            max_relative_error,
            converged: v.converged,
            solves: v.solves,
            plan: model.plan(),
            fallbacks: v.fallbacks,
            warnings,
        })
    }
}

/// A column name for `psd.csv`: the response's name with every character but letters and
/// digits as `_` (no comma or quote can break the file), then `_psd_` and its unit per Hz.
pub fn psd_column(name: &str, psd: &Psd) -> String {
    let mut s = String::new();
    for c in name.chars() {
        if c.is_ascii_alphanumeric() {
            s.push(c.to_ascii_lowercase());
        } else if !s.ends_with('_') {
            s.push('_');
        }
    }
    format!(
        "{}_psd_{}",
        s.trim_matches('_'),
        psd.psd_unit(crate::stats::PsdBasis::PerHz)
    )
}

impl VehicleRunResult {
    /// σ of the response called `name` (its name in [`responses`](Self::responses)).
    pub fn sigma(&self, name: &str) -> Option<f64> {
        self.responses
            .iter()
            .position(|(n, _)| n == name)
            .map(|i| self.std[i].0)
    }

    /// `summary.json` of the run.
    pub fn summary_json(&self) -> serde_json::Value {
        let keyed = |vals: &[(f64, f64)]| -> serde_json::Map<String, serde_json::Value> {
            self.responses
                .iter()
                .zip(vals)
                .map(|((n, u), (s, e))| {
                    (
                        n.clone(),
                        serde_json::json!({"sigma": s, "unit": u, "error": e}),
                    )
                })
                .collect()
        };
        let vd = self.scenario.vehicle_data.as_ref();
        let v = vd.map(|d| &d.vehicle);
        let bands: Vec<serde_json::Value> = self
            .scenario
            .analysis
            .bands
            .iter()
            .zip(&self.bands)
            .map(|(&(lo, hi), vals)| serde_json::json!({"f_lo_hz": lo, "f_hi_hz": hi, "std": keyed(vals)}))
            .collect();
        let ride = match &self.ride {
            Some(r) => serde_json::json!({
                "output": r.output,
                "sperling_wz_vertical": r.sperling_wz(),
                "sperling_wz_vertical_error": r.sperling(1.0) - r.sperling_wz(),
                "iso2631_wk_weighted_rms_m_s2": r.iso2631_wk_rms.0,
                "iso2631_wk_weighted_rms_error_m_s2": r.iso2631_wk_rms.1,
                "car_body_third_octave": r.third_octave.iter()
                    .filter(|(b, _)| b.centre_hz >= self.scenario.analysis.f_min_hz && b.centre_hz <= self.scenario.analysis.f_max_hz.min(1000.0))
                    .map(|(b, e)| serde_json::json!({"centre_hz": b.centre_hz, "rms_m_s2": b.rms, "rms_error_m_s2": e})).collect::<Vec<_>>(),
                "standards": "Sperling W_z on 1/3-octave bands 0.5-30 Hz (GB/T 5599 weighting); ISO 2631-1:1997 Wk",
            }),
            None => serde_json::json!({
                "computed": false,
                "reason": format!("the vehicle has no output named '{BOUNCE_OUTPUT}' (in a train: 'car 1: {BOUNCE_OUTPUT}'): no ride index is computed"),
            }),
        };
        serde_json::json!({
            "vehicle": {
                "description": vd.map(VehicleData::json),
                "dofs": v.map(LinearVehicle::dofs),
                "contacts": v.map(LinearVehicle::wheels),
                "contact_distances_m": v.map(|v| v.contacts().iter().map(|c| c.distance).collect::<Vec<_>>()),
            },
            "std": keyed(&self.std),
            "sigma_quadrature": {
                "tolerance": self.scenario.analysis.sigma_tolerance,
                "converged": self.converged,
                "max_relative_error": self.max_relative_error,
                "solves": self.solves,
                "error_estimate": "per sigma, the sum over the final panels of |whole-panel rule - two half-panel rules| of its variance, over 2 sigma; panels refined until it is within the tolerance",
            },
            "ride": ride,
            "bands": bands,
            "plots": "not drawn for a vehicle given as data (psd.csv has every PSD)",
            "conventions": {
                "psd": "one-sided; psd.csv per Hz, S(f) = 2 pi S(omega)",
                "std": "sigma^2 = integral of the PSD over [f_min_hz, f_max_hz] by Filon quadrature of PEM in lag-separated form; zero-mean, so RMS = sigma",
                "units": "SI; each output in its unit; contact forces per contact (the vehicle's contact springs), compression positive",
                "grid_points": self.psds.first().map_or(0, |p| p.omega.len()),
            },
            "warnings": self.warnings,
            "solver": {
                "plan": self.plan.to_string(),
                "fallback_count": self.fallbacks.len(),
                "fallbacks": self.fallbacks.iter().take(super::run::MAX_LISTED_FALLBACKS).map(|f| serde_json::json!({"omega_rad_s": f.omega, "reason": f.reason})).collect::<Vec<_>>(),
            },
            "scenario": self.scenario.resolved_json(),
        })
    }

    /// Writes `psd.csv` (a column per response, [`psd_column`]) and `summary.json` into `dir`,
    /// both or neither ([`crate::study::write_files`]).
    ///
    /// # Errors
    /// [`Error::File`] naming the path that cannot be written.
    pub fn write(&self, dir: &Path) -> Result<()> {
        let summary =
            serde_json::to_string_pretty(&self.summary_json()).map_err(|e| Error::File {
                path: dir.join("summary.json"),
                action: "serialise",
                source: std::io::Error::other(e),
            })?;
        let f = self.psds.first().map(Psd::f_hz).unwrap_or_default();
        let mut header = vec!["f_hz".to_string()];
        header.extend(
            self.responses
                .iter()
                .zip(&self.psds)
                .map(|((n, _), p)| psd_column(n, p)),
        );
        let cols: Vec<Vec<f64>> = self.psds.iter().map(Psd::per_hz).collect();
        let h: Vec<&str> = header.iter().map(String::as_str).collect();
        let files = vec![
            (
                "psd.csv".to_string(),
                super::output::csv_columns(&h, &f, &cols),
            ),
            ("summary.json".to_string(), summary),
        ];
        super::output::write_files(dir, &files)
    }
}
