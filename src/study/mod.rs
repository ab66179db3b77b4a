//! The study layer, above the core: scenario files (TOML, every key optional with the paper's
//! defaults), runs of a scenario, and their outputs (CSV, JSON, SVG/PNG figures). Behind the
//! `study` feature (serde, toml, serde_json) and, for figures, the `plot` feature (plotters);
//! the core modules depend on none of them.

pub mod output;
#[cfg(feature = "plot")]
pub mod plot;
pub mod scenario;
