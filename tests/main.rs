//! The integration tests, in one binary: the generic core is compiled and linked once for all of
//! them instead of once per file (the files were separate binaries). Each file is a module;
//! `cargo test --test integration coupled::` runs one of them.

#[macro_use]
mod common;

mod alloc;
mod bounded;
mod cli;
mod contact;
mod coupled;
mod damping;
mod discretisation;
mod docs;
mod examples;
mod figures;
mod indices;
mod irregularity;
mod keys;
mod lost_digits;
mod messages;
mod oracle_hertz;
mod oracle_moving;
mod oracle_rail;
mod oracle_whole_system;
mod outputs;
mod paper_outputs;
mod pattern_track;
mod pem;
mod periodic;
mod profile;
mod quadrature;
mod rail;
mod reduction;
mod regression;
mod scenario;
mod single_precision;
mod stats;
mod streaming;
mod sweep_validation;
mod threads;
mod time;
mod track;
mod track_fallbacks;
mod vehicle;
mod vehicle_data;
mod vehicle_scenarios;
mod vehicle_sigma;
mod vehicle_time;
mod vehicle_track;
