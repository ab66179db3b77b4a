//! The study layer, above the core: scenario files (TOML, every key optional with the paper's
//! defaults), runs of a scenario, sweeps over scenario keys, and their outputs (CSV, JSON,
//! SVG/PNG figures). Behind the `study` feature (serde, toml, serde_json) and, for figures, the
//! `plot` feature (plotters); the core modules depend on none of them.

pub mod budget;
pub mod keys;
pub(crate) mod output;
pub(crate) mod places;
#[cfg(feature = "plot")]
pub(crate) mod plot;
pub mod profile;
pub mod run;
pub mod scenario;
pub mod simulate;
pub mod sweep;
pub mod track;
pub mod vehicle_data;

pub use budget::{SimulateWork, TrackWork, Work, SIMULATE_BUDGET_S, WORK_BUDGET_S};
pub use keys::Command;
pub use output::{check_outputs, write_atomic, write_files, OutputLock, Staged, LOCK_FILE};
pub use run::{run_responses, Integrals, RunResult};
pub use scenario::Scenario;
pub use sweep::{CaseFailure, Resumed, Sweep, SweepFile, SweepFinished, SweepResult};
pub use vehicle_data::{VehicleData, VehicleRunResult};
