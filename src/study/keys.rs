//! Which scenario keys each command reads: a key written in the scenario file (or set by
//! `railvib sweep --set`) that the command would not read is refused by name, never ignored.
//!
//! | command | reads |
//! |---|---|
//! | `run` | `[vehicle]`, `[track]`, `[excitation]`, `[analysis]` but `receptance_at` |
//! | `track` | `[track]` but `first_wheel_offset`; `[analysis]` `f_min_hz`, `f_max_hz`, `points`, `spacing`, `receptance_at` |
//! | `sweep` | as `run`, but not `[analysis]` `points`, `spacing`, `bands` (its rows are the σ and indices over the band, which do not depend on them) |
//! | `simulate` | `[vehicle]`, `[track]`, `[excitation]`, `[simulation]`; `[analysis]` `f_min_hz`, `f_max_hz`, `grid_density`, `sigma_tolerance` (PEM's σ beside the simulation), `fem_margin` (the finite track's margin; not `model`) |
//! | `profile` | `[excitation]`; `[analysis]` `f_min_hz`, `f_max_hz` |
//!
//! A vehicle given as data (`[vehicle] layout` other than `"paper"`, `[vehicle] file`,
//! `[train]`) is read by `run` alone: every other command refuses its keys by name, and a sweep
//! refuses a scenario that has one.
//!
//! and in every command some keys only under another: no `[track]` key in `run` and `sweep`
//! with `analysis.model = "rigid"` (the rail does not move), `track.rail_shear_stiffness` with
//! `rail_model = "timoshenko"`, `track.rail_rotary_inertia` with `"rayleigh"` or
//! `"timoshenko"`, `track.damping_reference_hz` with `damping = "viscous"`,
//! `analysis.fem_margin` with `model = "fem"` (but in `simulate`), `simulation.track_length_m` with
//! `mode = "moving"`, and `track.sleeper_spacing` not beside `[track.pattern] span_lengths`
//! (which gives every span's length).

use super::Scenario;
use crate::coupled::TrackModel;
use crate::error::{Error, Result};
use crate::track::{Damping, RailModel};

/// A subcommand of `railvib` that reads a scenario.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Command {
    /// `railvib run`: PSDs, σ and indices ([`Scenario::run`]).
    Run,
    /// `railvib track`: the track alone ([`Scenario::track_tables`]).
    Track,
    /// `railvib sweep`: a grid of runs, one row of σ and indices per case
    /// ([`super::Sweep::new`]).
    Sweep,
    /// `railvib simulate`: Monte Carlo in the time domain beside PEM ([`Scenario::simulate`]).
    Simulate,
    /// `railvib profile`: a sample of the irregularity ([`Scenario::profile_spec`]).
    Profile,
}

impl Command {
    /// The subcommand's name.
    pub fn name(self) -> &'static str {
        match self {
            Command::Run => "run",
            Command::Track => "track",
            Command::Sweep => "sweep",
            Command::Simulate => "simulate",
            Command::Profile => "profile",
        }
    }
}

/// The keys a scenario file (or `--set`) wrote, `section.name` (a `[track.pattern]` as
/// `track.pattern`). Which keys were written is no part of the scenario's value: two scenarios
/// that differ only in it are equal.
#[derive(Debug, Clone, Default)]
pub struct Given(pub(crate) Vec<String>);

impl PartialEq for Given {
    fn eq(&self, _: &Self) -> bool {
        true
    }
}

impl Given {
    /// The keys of a scenario file's table.
    pub(crate) fn of_table(raw: &toml::Table) -> Self {
        let mut keys = Vec::new();
        for (section, v) in raw {
            match v.as_table() {
                Some(t) => keys.extend(t.keys().map(|k| format!("{section}.{k}"))),
                None => keys.push(section.clone()),
            }
        }
        Self(keys)
    }
}

impl Scenario {
    /// The keys written in the scenario's file or set by a sweep (`section.name`; a
    /// `[track.pattern]` as `track.pattern`), in no particular order.
    pub fn given_keys(&self) -> &[String] {
        &self.given.0
    }

    /// Why `command` would not read `key` of this scenario, or `None` when it does.
    pub fn unused_reason(&self, command: Command, key: &str) -> Option<String> {
        use Command::*;
        let (section, name) = key.split_once('.').unwrap_or((key, ""));
        let cmd = command.name();
        let not = |what: &str| Some(format!("railvib {cmd} does not use it: {what}"));
        if command != Run
            && (section == "train"
                || (section == "vehicle" && self.vehicle_data.is_some())
                || key == "vehicle.file")
        {
            return Some(format!("railvib {cmd} does not take a vehicle given as data ([vehicle] layout other than \"paper\", [vehicle] file, [train]) yet: only railvib run does"));
        }
        match (command, section) {
            (Profile, "excitation") => return None,
            (Profile, "analysis") if matches!(name, "f_min_hz" | "f_max_hz") => return None,
            (Profile, _) => {
                return not("a profile takes only [excitation] and the band [analysis] f_min_hz, f_max_hz")
            }
            (Track, "vehicle" | "excitation" | "simulation") => {
                return not("the track alone has no vehicle, speed, spectrum or simulation")
            }
            (Track, "track") if name == "first_wheel_offset" => {
                return not("the track alone has no wheels")
            }
            (Track, "analysis")
                if !matches!(
                    name,
                    "f_min_hz" | "f_max_hz" | "points" | "spacing" | "receptance_at"
                ) =>
            {
                return not("the infinite periodic track on the output grid (f_min_hz, f_max_hz, points, spacing) at receptance_at; no sigma, no FEM track")
            }
            (Run | Sweep, "simulation") => {
                return not("[simulation] is read by railvib simulate")
            }
            (Run | Sweep, "track") if self.analysis.model == TrackModel::Rigid => {
                return not("with model = \"rigid\" the rail does not move: no [track] key is read")
            }
            (Run | Sweep | Simulate, "analysis") if name == "receptance_at" => {
                return not("receptance_at is read by railvib track")
            }
            (Sweep, "analysis") if matches!(name, "points" | "spacing" | "bands") => {
                return not("a sweep's rows are the sigma and indices over the band, which do not depend on the output grid (points, spacing) or the extra bands of summary.json")
            }
            (Simulate, "analysis") if matches!(name, "points" | "spacing" | "bands") => {
                return not("simulation.json has the sigma over the band only")
            }
            (Simulate, "analysis") if name == "model" => {
                return not("the simulation runs on the finite track (its fem_margin), PEM beside it on the symplectic one")
            }
            _ => {}
        }
        let t = &self.track;
        match key {
            "track.rail_shear_stiffness" if t.rail_model != RailModel::Timoshenko => {
                not("rail_shear_stiffness is read with rail_model = \"timoshenko\" only")
            }
            "track.rail_rotary_inertia" if t.rail_model == RailModel::EulerBernoulli => not(
                "rail_rotary_inertia is read with rail_model = \"rayleigh\" or \"timoshenko\" only",
            ),
            "track.damping_reference_hz" if t.damping != Damping::Viscous => {
                not("damping_reference_hz is read with damping = \"viscous\" only")
            }
            "analysis.fem_margin"
                if command != Simulate
                    && !matches!(self.analysis.model, TrackModel::Fem { .. }) =>
            {
                not("fem_margin is read with model = \"fem\" only")
            }
            "simulation.track_length_m"
                if self.simulation.mode != super::simulate::Mode::Moving =>
            {
                not("track_length_m is read with mode = \"moving\" only")
            }
            "track.sleeper_spacing"
                if self
                    .pattern
                    .as_ref()
                    .is_some_and(|p| !p.span_lengths.is_empty()) =>
            {
                not("[track.pattern] span_lengths gives every span's length")
            }
            _ => None,
        }
    }

    /// Refuses a key the scenario's file wrote (or a sweep set) that `command` would not read.
    ///
    /// # Errors
    /// [`Error::Scenario`] naming the first such key (a key of a vehicle given as data
    /// before any other) and why it is not read.
    pub fn refuse_unused(&self, command: Command) -> Result<()> {
        // a vehicle given as data first: it is what most commands do not take yet
        let data = |k: &&String| {
            self.vehicle_data.is_some() && (k.starts_with("vehicle.") || k.starts_with("train"))
        };
        let (first, rest): (Vec<&String>, Vec<&String>) = self.given.0.iter().partition(data);
        for key in first.into_iter().chain(rest) {
            if let Some(reason) = self.unused_reason(command, key) {
                return Err(Error::Scenario {
                    file: self.source.clone(),
                    key: key.clone(),
                    reason,
                    line: None,
                });
            }
        }
        Ok(())
    }
}
