//! `railvib track`: the track alone, on the scenario's grid — the uniform track's or the
//! `[track.pattern]`'s propagation constants and point receptances.

use super::Scenario;
use crate::error::{Error, Result};
use crate::paper::figures::{pattern_track_tables, track_tables, TrackTables};
use crate::scalar::Field;

impl Scenario {
    /// The tables of `railvib track` (`propagation.csv`, `receptance.csv`, and on a pattern the
    /// frequencies cyclic reduction declined, `fallbacks.csv`) on the output grid
    /// ([`Scenario::grid`]): on the uniform track ([`track_tables`]; `receptance_at` in track
    /// coordinates), or on the scenario's `[track.pattern]` ([`pattern_track_tables`];
    /// `receptance_at` in pattern coordinates, `[0, L]` m with `x = 0` the sleeper at the right
    /// end of span `N` — as `first_wheel_offset` on a pattern).
    ///
    /// # Errors
    /// [`Error::Scenario`] when the work or `receptance.csv` is estimated beyond the budget
    /// ([`Scenario::check_track_budget`]); as [`track_tables`] and [`pattern_track_tables`]; a pattern the track refuses is an
    /// [`Error::Scenario`] naming its `track.pattern` key.
    pub fn track_tables<A: Field>(&self) -> Result<TrackTables> {
        self.refuse_unused(super::Command::Track)?;
        self.check_track_budget()?;
        let at = &self.analysis.receptance_at;
        match &self.pattern {
            None => track_tables::<A>(&self.track, &self.grid(), at),
            Some(spec) => {
                let pattern = spec
                    .build(&self.track)
                    .map_err(|(key, reason)| Error::Scenario {
                        file: self.source.clone(),
                        key: format!("track.{key}"),
                        reason,
                        line: None,
                    })?;
                pattern_track_tables::<A>(&pattern, &self.grid(), at)
            }
        }
    }
}
