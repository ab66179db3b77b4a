//! The work a scenario asks for, estimated before anything is computed, and the budget every
//! accepted scenario stays within: one per command (`run` and `sweep` cases, `track`,
//! `simulate`), and [`MAX_OUTPUT_BYTES`] for every file one run writes.
//!
//! # `railvib run`
//! A run solves the coupled system at the output grid's `points` frequencies and at the nodes of
//! the σ quadrature ([`crate::coupled::filon`]): its initial panels, whose number depends on the
//! band, the vehicle's lightly damped poles and `grid_density` but not on the speed, and the
//! refinement that `sigma_tolerance` asks for, which may use what the estimate leaves of the
//! budget and no more ([`Scenario::quadrature_accuracy`]). The cost of one solve depends on the
//! track model: conservative fits (release build, one core of a 2-core machine of 2026, CPU
//! time) of `bench_report --budget` (below), with 0.04 s a run beside its solves:
//!
//! | track model | µs per frequency |
//! |---|---|
//! | rigid | 3 |
//! | symplectic, two-dof kernel | 8 (16 undamped, `loss_angle = 0`) |
//! | symplectic, LAPACK (`e` elements per span) | 40 + 1.1 e² |
//! | FEM, `n` = spans × `e` elements | 2 n (1 + n / 20000) |
//! | a pattern of `N` spans (`d` = 2 (N e + 1) + 2 N dofs), cyclic reduction | 20 + 0.15 d² |
//!
//! (The LAPACK and pattern rows were 40 + 0.4 e² and 20 + 4e-4 d³: 64 elements per span were
//! estimated at half and a pattern of 42 spans at a third of their time.) A scenario whose
//! estimate exceeds [`WORK_BUDGET_S`] one-core seconds is refused when it is read, with a
//! message that names what drives the cost; on two cores the budget leaves room for a machine
//! about twice as slow as the reference within 10 s.
//!
//! # `railvib track`
//! Per output point one solve of the track (80 + 0.6 e² µs; a pattern's 40 µs more than its
//! cyclic reduction) and per receptance position 1.5 + 0.016 e² µs (a pattern's 3 + 0.1 d),
//! within [`WORK_BUDGET_S`]; `receptance.csv` (points × (1 + 2 positions) numbers of about
//! [`BYTES_PER_NUMBER`]) within [`MAX_OUTPUT_BYTES`] ([`Scenario::check_track_budget`]). The
//! other outputs at their limits: `psd.csv` at 10 000 points under 5 MB, `time_history.csv`
//! at `MAX_HISTORY_ROWS` rows of 8 numbers about 9 MB (10 MB at 25 bytes a number). A sweep
//! writes one row per case: `sweep.csv` grows with its cases (about 25 bytes a number), the
//! one file not held to 10 MB — its size is the user's choice of cases, streamed as they run.
//!
//! # `railvib simulate`
//! Samples × steps of `1/(16 f_max_hz)` (or `time_step_s`) × a cost per step, on the finite
//! track of `n` unknowns (`(spans + 2)(2e + 2)`) and band width `w = 2e + 4`, plus the exact
//! expectation's two solves on each of the profile's lines (linear fixed contact) and PEM's σ,
//! at 15 µs a solve ([`Scenario::simulate_work`]). µs per step, the profile's FFTs and the
//! statistics included (band: `4e-3 n w` for the widths 6–12 that run with the width a
//! constant, `2.4e-2 n w` beyond):
//!
//! | contact | µs per step | measured |
//! |---|---|---|
//! | linear, fixed points | 3 + band | 460 unknowns: 14 (18 with 1 s of one sample) |
//! | Hertz, fixed points | 8 + band + 0.03 n | 460 unknowns: 28 |
//! | moving points (linear) | 10 + band + 0.01 n + 5e-5 n³/(n + 8000) | n = 1390: 71, 3340: 227, 6700: 970, 10 000: 2100, 13 300: 6700, 20 000: 11 900 |
//! | moving points, Hertz | the same + 10 | 3340 unknowns: 220–300 |
//!
//! The moving mode's cost per unknown grows with the track: each step sweeps the band factor,
//! the mass and damping rows and the four contact elements' compliance columns (16 n), a
//! working set past the caches from a few thousand unknowns. A simulation is refused beyond
//! [`SIMULATE_BUDGET_S`] one-core seconds, or when a sample exceeds [`MAX_SAMPLE_STEPS`] steps
//! (its profile is held whole), by the key whose value makes it too long
//! ([`Scenario::check_simulate_budget`]). The paper's Monte Carlo case — 8 samples of 60 s
//! after 1.5 s at 1/16 000 s, 460 unknowns — is estimated at 8 × 984 000 steps × 14 µs + 2 s
//! = 112 s (measured below: one sample of 4.5 s in 1.33 s, about 14 µs a step beside the
//! solves, so about 110 one-core seconds, a minute on two cores).
//!
//! # Estimated against measured
//! `cargo run --release --example bench_report -- --budget` (one core, CPU seconds,
//! 2026-12-19, a machine shared with three builds):
//!
//! | scenario | estimated s | measured s | ratio |
//! |---|---|---|---|
//! | run: the paper's case | 0.100 | 0.050 | 1.99 |
//! | run: rigid track | 0.062 | 0.040 | 1.56 |
//! | run: 8 elements per span | 0.100 | 0.070 | 1.42 |
//! | run: 64 elements per span, 2–100 Hz, 200 points (†) | 13.2 | 13.9 | 0.95 |
//! | run: FEM, 20 m margins, 2–200 Hz | 0.814 | 0.730 | 1.11 |
//! | run: FEM, 100 m margins, 2–100 Hz | 2.471 | 2.100 | 1.18 |
//! | run: a pattern of 10 spans | 2.164 | 1.830 | 1.18 |
//! | run: a pattern of 42 spans, 2–100 Hz, 200 points (†) | 13.0 | 10.1 | 1.29 |
//! | track: 1000 points | 0.084 | 0.110 | 0.76 |
//! | track: 1000 points, 100 positions | 0.232 | 0.270 | 0.86 |
//! | track: Timoshenko, 32 elements, 100 positions | 1.241 | 1.080 | 1.15 |
//! | track: a pattern of 10 spans | 0.469 | 0.450 | 1.04 |
//! | simulate: fixed contact, 1000 Hz, 4 s | 1.439 | 1.620 | 0.89 |
//! | simulate: fixed contact, 8 elements, 1000 Hz, 1 s | 24.06 | 18.43 | 1.31 |
//! | simulate: Hertz at fixed points, 1000 Hz, 2 s | 1.605 | 1.530 | 1.05 |
//! | simulate: moving, just enough track, 4 s | 1.325 | 1.910 | 0.69 |
//! | simulate: moving, 500 m, 1 s | 2.002 | 1.310 | 1.53 |
//! | simulate: moving, 2000 m, 0.2 s | 17.44 | 14.19 | 1.23 |
//! | simulate: moving Hertz, 500 m, 1 s (‡) | 2.10 | 1.07–1.46 | 1.4–2.0 |
//!
//! (†) measured in wall time before the estimate was refitted (the rows' solves at today's
//! cost per solve; both are now beyond the budget, so the report runs them on 10–50 Hz).
//! (‡) the extra of Hertz at moving points was 60 µs a step, 2.14 against 1.07 s; refitted to
//! 10 µs from the two measurements of 1.07 and 1.46 s. Repeated runs of one scenario on this
//! shared machine differ by up to 40 %.

use super::Scenario;
use crate::coupled::filon::PanelEdges;
use crate::coupled::{CoupledModel, Solver, TrackModel};
use crate::error::{Error, Result};
use crate::scalar::c64;

/// The most estimated one-core seconds of one run (see the module documentation).
pub const WORK_BUDGET_S: f64 = 8.0;

/// The estimated work of one run.
#[derive(Debug, Clone, PartialEq)]
pub struct Work {
    /// Frequencies of the output grid.
    pub output_solves: usize,
    /// Nodes of the σ quadrature's initial panels.
    pub quadrature_solves: usize,
    /// The solves counted for the quadrature's refinement: 1.5× the initial panels' (the
    /// paper's case at 1–160 km/h refines 0.4–0.8× its initial nodes, worst first, to reach
    /// the default tolerance, driven by the car body's 1/3-octave bands near 1 kHz, whose
    /// variances are small beside the terms they are summed from). Refinement may use this
    /// and whatever the estimate leaves of [`WORK_BUDGET_S`], no more.
    pub refinement_solves: usize,
    /// Estimated cost of one solve, µs.
    pub us_per_solve: f64,
    /// What the cost per solve is, in words (for messages).
    pub per_solve: String,
    /// The scenario key that sets the cost per solve (for messages).
    pub cost_key: &'static str,
}

impl Work {
    /// Estimated one-core seconds.
    pub fn seconds(&self) -> f64 {
        run_seconds(
            self.output_solves,
            self.quadrature_solves,
            self.refinement_solves,
            self.us_per_solve,
        )
    }
}

/// One-core seconds of a run of `output` + `quadrature` + `refinement` solves of `us` µs each
/// ([`Work::seconds`]; the fast validation of a sweep adds its cached parts up here too).
pub(crate) fn run_seconds(output: usize, quadrature: usize, refinement: usize, us: f64) -> f64 {
    RUN_OVERHEAD_S + (output + quadrature + refinement) as f64 * us * 1e-6
}

/// The solves counted for the refinement of `quadrature` initial nodes ([`Work`]).
pub(crate) fn refinement_solves(quadrature: usize) -> usize {
    quadrature * 3 / 2
}

/// The breakpoints of the lightly damped poles of `vehicle`, Hz ([`Scenario::pole_breaks`]).
///
/// # Errors
/// As [`crate::vehicle::Vehicle::new`] and [`crate::coupled::filon::pole_breaks_hz`].
pub(crate) fn pole_breaks(vehicle: &crate::vehicle::VehicleParams) -> Result<Vec<f64>> {
    crate::coupled::filon::pole_breaks_hz(&crate::vehicle::Vehicle::new(vehicle)?)
}

/// The largest magnitude of a field of a vehicle whose state matrix
/// [`state_matrix_finite`] vouches for (and the smallest of a non-zero field is its inverse).
const FINITE_FIELD: f64 = 1e50;

/// True when every entry of the state matrix whose eigenvalues give [`pole_breaks`] is finite
/// and [`pole_breaks`] therefore fails only if LAPACK's QR iteration does not converge on a
/// finite matrix of order 20: every field of `vehicle` zero (a damping) or of magnitude in
/// `[1e-50, 1e50]`, so that nothing the matrix forms overflows (a stiffness or damping times a
/// length squared over an inertia at most 1e200; the contact stiffness `3 P0^(1/3) / G` at
/// most about 1e84, over a wheelset mass at most 1e134). A sweep's fast validation decides the
/// budget without the eigenvalues only for such a vehicle.
pub(crate) fn state_matrix_finite(vehicle: &crate::vehicle::VehicleParams) -> bool {
    vehicle
        .fields()
        .iter()
        .all(|&(_, x)| x == 0.0 || (1.0 / FINITE_FIELD..=FINITE_FIELD).contains(&x.abs()))
}

/// The cost of one solve of a run ([`Scenario::solve_cost`]): the part of [`Work`] that depends
/// on the model (vehicle, track, wheel offset, track model) and not on the speed or the band.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct SolveCost {
    /// Estimated cost of one solve, µs.
    pub us_per_solve: f64,
    /// What the cost per solve is, in words (for messages).
    pub per_solve: String,
    /// The scenario key that sets the cost per solve (for messages).
    pub cost_key: &'static str,
}

impl Scenario {
    /// The estimated work of [`Scenario::run`] (see [`crate::study::budget`]).
    ///
    /// # Errors
    /// As [`CoupledModel::new`] for a vehicle, track or wheel layout the model refuses.
    pub fn work(&self) -> Result<Work> {
        let poles = self.pole_breaks()?;
        let quadrature_solves = self.quadrature_solves(self.spectrum.as_dyn().as_ref(), &poles)?;
        let cost = self.solve_cost()?;
        Ok(Work {
            output_solves: self.analysis.points,
            quadrature_solves,
            refinement_solves: refinement_solves(quadrature_solves),
            us_per_solve: cost.us_per_solve,
            per_solve: cost.per_solve,
            cost_key: cost.cost_key,
        })
    }

    /// The breakpoints of the vehicle's lightly damped poles, Hz
    /// ([`crate::coupled::filon::pole_breaks_hz`]): a function of `vehicle` alone.
    ///
    /// # Errors
    /// As [`crate::vehicle::Vehicle::new`] and [`crate::coupled::filon::pole_breaks_hz`].
    pub(crate) fn pole_breaks(&self) -> Result<Vec<f64>> {
        pole_breaks(&self.vehicle)
    }

    /// The nodes of the σ quadrature's initial panels, with `spectrum` the scenario's
    /// ([`Spectrum::as_dyn`](super::scenario::Spectrum::as_dyn)) and `poles` its
    /// [`pole_breaks`](Self::pole_breaks): a function of those, `speed` and `analysis`
    /// `f_min_hz`, `f_max_hz`, `bands` and `grid_density` alone.
    ///
    /// # Errors
    /// As [`crate::coupled::filon::panels`].
    pub(crate) fn quadrature_solves(
        &self,
        spectrum: &dyn crate::irregularity::IrregularitySpectrum,
        poles: &[f64],
    ) -> Result<usize> {
        let requests: Vec<(f64, f64)> = self
            .integral_requests()
            .iter()
            .flatten()
            .map(|b| (b.f_lo_hz, b.f_hi_hz))
            .collect();
        let mut breaks = crate::stats::breakpoints_hz(spectrum, self.speed);
        breaks.extend_from_slice(poles);
        let panels = crate::coupled::filon::panels(&requests, &breaks, self.analysis.grid_density)?;
        Ok(crate::coupled::filon::initial_nodes(panels.len()))
    }

    /// The part of [`quadrature_solves`](Self::quadrature_solves) that does not depend on the
    /// speed or `grid_density`: the edges of the initial panels of the run's requests with
    /// `poles` (its [`pole_breaks`](Self::pole_breaks)), a function of those and `analysis`
    /// `f_min_hz`, `f_max_hz` and `bands` alone.
    ///
    /// # Errors
    /// As [`crate::coupled::filon::PanelEdges::new`].
    pub(crate) fn quadrature_edges(&self, poles: &[f64]) -> Result<PanelEdges> {
        let requests: Vec<(f64, f64)> = self
            .integral_requests()
            .iter()
            .flatten()
            .map(|b| (b.f_lo_hz, b.f_hi_hz))
            .collect();
        PanelEdges::new(&requests, poles)
    }

    /// [`quadrature_solves`](Self::quadrature_solves) counted without building the panels:
    /// `edges` this scenario's [`quadrature_edges`](Self::quadrature_edges) and `wavenumbers`
    /// the spectrum's [`breakpoints`](crate::irregularity::IrregularitySpectrum::breakpoints)
    /// sorted ascending (rad/m). No allocation: the same number
    /// (`proptests/quadrature_count_props.rs`; on the run's requests, the unit test
    /// `counted_quadrature_nodes_are_the_built_ones`).
    ///
    /// # Errors
    /// As [`PanelEdges::count`].
    pub(crate) fn quadrature_solves_counted(
        &self,
        edges: &PanelEdges,
        wavenumbers: &[f64],
    ) -> Result<usize> {
        let panels = self.panels_counted(edges, wavenumbers)?;
        Ok(crate::coupled::filon::initial_nodes(panels))
    }

    /// An upper bound on [`quadrature_solves`](Self::quadrature_solves) whatever the vehicle:
    /// `bare` the [`quadrature_edges`](Self::quadrature_edges) with no pole breaks, and every
    /// one of the at most [`MAX_POLE_BREAKS`](crate::coupled::filon::MAX_POLE_BREAKS) breaks
    /// counted as two more panels.
    ///
    /// Why two: a break adds nothing outside the bands' span or at a point already there, and
    /// `k ≥ 1` breaks inside a piece of `ln`-width `L` between neighbouring points turn its
    /// `max(1, ⌈L/w⌉)` panels into `k + 1` pieces of widths `L_i`, `Σ max(1, ⌈L_i/w⌉) ≤
    /// Σ L_i/w + k + 1 ≤ ⌈L/w⌉ + k + 1` (the pieces not split are counted by the same
    /// arithmetic, bit for bit). Rounding: each computed `L_i` is within about 3e-16 (1 + L_i)
    /// of its value, so `Σ L_i` exceeds `L` by less than 1e-11 for at most 51 pieces and `L`
    /// below 700 (the widest ratio of positive doubles), under a millionth of the narrowest
    /// panel (`w` at least 8e-5): the sum of integers stays at most `⌈L/w⌉ + k + 1 ≤ ⌈L/w⌉ +
    /// 2k`.
    ///
    /// # Errors
    /// As [`PanelEdges::count`].
    pub(crate) fn quadrature_solves_bound(
        &self,
        bare: &PanelEdges,
        wavenumbers: &[f64],
    ) -> Result<usize> {
        let panels = self.panels_counted(bare, wavenumbers)?;
        Ok(crate::coupled::filon::initial_nodes(
            panels + 2 * crate::coupled::filon::MAX_POLE_BREAKS,
        ))
    }

    /// The initial panels on `edges` with the spectrum's jumps at the speed (`wavenumbers`
    /// ascending, rad/m) and `grid_density`.
    fn panels_counted(&self, edges: &PanelEdges, wavenumbers: &[f64]) -> Result<usize> {
        let speed = self.speed;
        let breaks = wavenumbers
            .iter()
            .map(|&om| crate::stats::breakpoint_hz(om, speed));
        edges.count(breaks, self.analysis.grid_density)
    }

    /// The estimated cost of one solve: a function of `pattern`, `track`, `vehicle`,
    /// `first_wheel_offset` and `analysis.model` (with its margin) alone — not of the speed,
    /// the band or the quadrature's density.
    ///
    /// # Errors
    /// As [`CoupledModel::new`] for a vehicle, track or wheel layout the model refuses.
    pub(crate) fn solve_cost(&self) -> Result<SolveCost> {
        let e = self.track.elements_per_span as f64;
        if let Some(p) = &self.pattern {
            let dofs = pattern_dofs(p.spans, e);
            return Ok(SolveCost {
                us_per_solve: pattern_us(dofs),
                per_solve: pattern_words(p.spans, dofs),
                cost_key: "track.pattern.spans",
            });
        }
        let (us_per_solve, per_solve, cost_key) = match self.analysis.model {
            TrackModel::Rigid => (3.0, "the rigid track".to_string(), "analysis.model"),
            TrackModel::Symplectic => {
                let model =
                    CoupledModel::<c64>::new(&self.vehicle, &self.track, self.first_wheel_offset)?;
                if model.plan().solver() == Solver::TwoDofKernel && self.track.loss_angle <= 0.0 {
                    // undamped: the waves on the unit circle are told apart by their power
                    // flow, and the quadrature's refinement works near the band edges
                    // (measured 12–14 µs a solve on a quiet machine)
                    (
                        16.0,
                        "the undamped symplectic track's two-dof kernel".to_string(),
                        "track.loss_angle",
                    )
                } else if model.plan().solver() == Solver::TwoDofKernel {
                    (
                        8.0,
                        "the symplectic track's two-dof kernel".to_string(),
                        "track.elements_per_span",
                    )
                } else {
                    (
                        40.0 + 1.1 * e * e,
                        format!("the symplectic track by LAPACK with elements_per_span = {e}"),
                        "track.elements_per_span",
                    )
                }
            }
            TrackModel::Fem { margin } => {
                let length = 2.0 * margin + self.vehicle.wheel_distances()[3];
                let n = (length / self.track.sleeper_spacing).ceil() * e;
                (
                    2.0 * n * (1.0 + n / 20_000.0),
                    format!(
                        "the FEM track of {n} elements (fem_margin = {margin} m, elements_per_span = {e})"
                    ),
                    "analysis.fem_margin",
                )
            }
        };
        Ok(SolveCost {
            us_per_solve,
            per_solve,
            cost_key,
        })
    }

    /// The accuracy of the run's σ quadrature: the scenario's `grid_density` and
    /// `sigma_tolerance`, and as many solves as [`Scenario::work`] counts for the quadrature
    /// (initial panels and refinement) plus what its estimate leaves of [`WORK_BUDGET_S`].
    ///
    /// # Errors
    /// As [`Scenario::work`].
    pub fn quadrature_accuracy(&self) -> Result<crate::coupled::filon::Accuracy> {
        let w = self.work()?;
        let spare = (WORK_BUDGET_S - w.seconds()).max(0.0) / (w.us_per_solve * 1e-6);
        Ok(crate::coupled::filon::Accuracy {
            density: self.analysis.grid_density,
            tolerance: self.analysis.sigma_tolerance,
            max_solves: w.quadrature_solves + w.refinement_solves + spare.min(1e9) as usize,
        })
    }

    /// Refuses a scenario whose estimated work exceeds [`WORK_BUDGET_S`].
    ///
    /// # Errors
    /// [`Error::Scenario`] naming the key that drives the cost per solve, with the estimate and
    /// what to change.
    pub fn check_budget(&self) -> Result<()> {
        if let Some(vd) = &self.vehicle_data {
            return self.check_vehicle_budget(vd);
        }
        let w = self.work()?;
        let s = w.seconds();
        if s <= WORK_BUDGET_S {
            return Ok(());
        }
        // name what drives the estimate: an expensive solve, else the larger count of solves
        let key = if w.us_per_solve > 10.0 {
            w.cost_key
        } else if w.quadrature_solves + w.refinement_solves >= w.output_solves {
            "analysis.grid_density"
        } else {
            "analysis.points"
        };
        Err(Error::Scenario {
            file: self.source.clone(),
            key: key.to_string(),
            reason: format!(
                "the run would take about {} s on one core ({} output points + {} quadrature nodes and 1.5 times as many for their refinement, each a solve of {} at about {:.0} us), more than the budget of {WORK_BUDGET_S} s; lower analysis.points, analysis.grid_density or the band's ratio f_max_hz/f_min_hz, or the cost per solve ({})",
                over(s, WORK_BUDGET_S),
                w.output_solves, w.quadrature_solves, w.per_solve, w.us_per_solve, w.cost_key
            ),
            line: None,
        })
    }
}

/// The most estimated one-core seconds of one `railvib simulate` (see the module
/// documentation): the paper's Monte Carlo case (8 samples of 60 s after 1.5 s, resolving
/// 1000 Hz, fixed contact) is estimated at 112 s and must run; on two cores the budget is
/// about a minute of waiting.
pub const SIMULATE_BUDGET_S: f64 = 120.0;

/// The most time steps of one Monte Carlo sample: its profile under the four wheelsets is
/// held whole while it is stepped (32 bytes a step, and 16 more while it is drawn), about
/// 100 MB here; everything else a run keeps is independent of the duration.
pub const MAX_SAMPLE_STEPS: f64 = 2e6;

/// The estimated work of one `railvib simulate` ([`Scenario::simulate_work`]).
#[derive(Debug, Clone, PartialEq)]
pub struct SimulateWork {
    /// Monte Carlo samples.
    pub samples: f64,
    /// Time steps of one sample (warm-up and record).
    pub steps_per_sample: f64,
    /// The time step, s.
    pub time_step_s: f64,
    /// Unknowns of the finite track.
    pub unknowns: f64,
    /// Estimated cost of one time step, µs (the profile's FFTs and the statistics included).
    pub us_per_step: f64,
    /// The solves of the exact expectation beside the run (linear fixed contact: two
    /// transfers on each of the profile's lines inside the band), and of PEM's σ.
    pub other_solves: f64,
    /// What a step is, in words (for messages).
    pub per_step: String,
}

impl SimulateWork {
    /// Estimated one-core seconds.
    pub fn seconds(&self) -> f64 {
        self.samples * self.steps_per_sample * self.us_per_step * 1e-6
            + self.other_solves * SOLVE_US * 1e-6
    }

    /// Whether the run fits: within [`SIMULATE_BUDGET_S`] and [`MAX_SAMPLE_STEPS`] (false for
    /// anything not finite).
    pub fn fits(&self) -> bool {
        let s = self.seconds();
        s.is_finite() && s <= SIMULATE_BUDGET_S && self.steps_per_sample <= MAX_SAMPLE_STEPS
    }
}

/// µs of one solve of the coupled model beside a simulation (the two-dof kernel's, with
/// margin for the LAPACK path of a few elements per span).
const SOLVE_US: f64 = 15.0;

/// µs per time step on the finite track: a fixed part (the vehicle, the contacts, the
/// profile's FFTs and the statistics) and the band products and solves, which grow with the
/// unknowns `n` and the band width `w`; moving contact points add the four contact elements'
/// compliance columns (16 n per step) and, past a few thousand unknowns, a working set that no
/// longer fits the caches (measured: see the module documentation).
fn us_per_step(mode: super::simulate::Mode, hertz: bool, n: f64, w: f64) -> f64 {
    use super::simulate::Mode;
    // the band widths 6, 8, 10, 12 (1 to 4 elements per span) run with the width a constant
    let band = if w <= 12.0 { 4e-3 } else { 2.4e-2 } * n * w;
    match mode {
        Mode::FixedContact if !hertz => 3.0 + band,
        Mode::FixedContact => 8.0 + band + 0.03 * n,
        Mode::Moving => {
            10.0 + band
                + 0.01 * n
                + 5e-5 * n * n * n / (n + 8000.0)
                + if hertz { 10.0 } else { 0.0 }
        }
    }
}

/// The largest value in `[lo, hi]` (bisected on a log scale) for which `fits` holds, if `lo`
/// fits.
fn largest_fit(lo: f64, hi: f64, fits: impl Fn(f64) -> bool) -> Option<f64> {
    if !fits(lo) {
        return None;
    }
    let (mut a, mut b) = (lo.ln(), hi.min(f64::MAX).ln());
    for _ in 0..80 {
        let m = 0.5 * (a + b);
        if fits(m.exp()) {
            a = m;
        } else {
            b = m;
        }
    }
    Some(a.exp())
}

/// `s` with enough digits to differ from `budget` when it exceeds it ("8.004", not "8").
fn over(s: f64, budget: f64) -> String {
    for d in 0..8 {
        let t = format!("{s:.d$}");
        if t.parse::<f64>().is_ok_and(|v| v > budget) {
            return t;
        }
    }
    format!("{s:e}")
}

impl Scenario {
    /// The estimated work of [`Scenario::simulate`] with `sim` for its `[simulation]` (see
    /// [`crate::study::budget`]): pure arithmetic, nothing is built.
    pub fn simulate_work_of(&self, sim: &super::simulate::Simulation) -> SimulateWork {
        use super::simulate::{Contact, Mode};
        let a = &self.analysis;
        let h = sim.step(a.f_max_hz);
        let steps = ((sim.warm_up_s + sim.duration_s) / h).ceil();
        let l = self.track.sleeper_spacing;
        let wheelbase = self.vehicle.wheel_distances()[3];
        let length = match sim.mode {
            Mode::FixedContact => wheelbase + 2.0 * a.fem_margin,
            Mode::Moving => {
                (wheelbase + 2.0 * a.fem_margin + steps * h * self.speed).max(sim.track_length_m)
            }
        };
        let e = self.track.elements_per_span as f64;
        let unknowns = ((length / l).ceil() + 2.0) * (2.0 * e + 2.0);
        let hertz = sim.contact == Contact::Hertz;
        let lines = if sim.mode == Mode::FixedContact && !hertz {
            2.0 * (a.f_max_hz - a.f_min_hz) * steps * h
        } else {
            0.0
        };
        let what = match (sim.mode, hertz) {
            (Mode::FixedContact, false) => "the fixed-contact system",
            (Mode::FixedContact, true) => "Hertz contact at fixed points",
            (Mode::Moving, false) => "moving contact points",
            (Mode::Moving, true) => "Hertz contact at moving points",
        };
        SimulateWork {
            samples: sim.samples as f64,
            steps_per_sample: steps,
            time_step_s: h,
            unknowns,
            us_per_step: us_per_step(sim.mode, hertz, unknowns, 2.0 * e + 4.0),
            other_solves: lines + 20_000.0,
            per_step: format!("{what} on {unknowns:.0} track unknowns"),
        }
    }

    /// [`Scenario::simulate_work_of`] the scenario's own `[simulation]`.
    pub fn simulate_work(&self) -> SimulateWork {
        self.simulate_work_of(&self.simulation)
    }

    /// Refuses a simulation whose estimate exceeds [`SIMULATE_BUDGET_S`] or whose samples
    /// exceed [`MAX_SAMPLE_STEPS`], before anything is built.
    ///
    /// # Errors
    /// [`Error::Scenario`] naming the key whose value makes the run too long — the one that
    /// alone brings it within the budget when lowered (`simulation.samples` if one sample
    /// fits; else `simulation.track_length_m`, `simulation.warm_up_s`,
    /// `simulation.duration_s`, `simulation.time_step_s`, `analysis.f_max_hz`), with the
    /// estimate and the value that would fit.
    pub fn check_simulate_budget(&self) -> Result<()> {
        let sim = self.simulation;
        let w = self.simulate_work_of(&sim);
        if w.fits() {
            return Ok(());
        }
        let default = super::simulate::Simulation::default();
        let fits = |s: super::simulate::Simulation| self.simulate_work_of(&s).fits();
        let one = super::simulate::Simulation { samples: 1, ..sim };
        type Sim = super::simulate::Simulation;
        // (key, the value that fits if it is lowered alone, unit)
        let (key, fit, unit): (&str, Option<f64>, &str) = if fits(one) {
            let n = largest_fit(1.0, sim.samples as f64, |n| {
                fits(Sim {
                    samples: n.floor() as u64,
                    ..sim
                })
            });
            ("simulation.samples", n.map(f64::floor), "")
        } else if sim.mode == super::simulate::Mode::Moving
            && sim.track_length_m > 0.0
            && fits(Sim {
                track_length_m: 0.0,
                ..one
            })
        {
            let fit = largest_fit(1e-3, sim.track_length_m, |x| {
                fits(Sim {
                    track_length_m: x,
                    ..sim
                })
            });
            ("simulation.track_length_m", fit, " m")
        } else if sim.warm_up_s > default.warm_up_s
            && fits(Sim {
                warm_up_s: default.warm_up_s,
                ..one
            })
        {
            let fit = largest_fit(default.warm_up_s, sim.warm_up_s, |x| {
                fits(Sim {
                    warm_up_s: x,
                    ..one
                })
            });
            ("simulation.warm_up_s", fit, " s")
        } else if fits(Sim {
            duration_s: sim.duration_s.min(default.duration_s),
            ..one
        }) {
            let fit = largest_fit(
                sim.duration_s.min(default.duration_s),
                sim.duration_s,
                |x| {
                    fits(Sim {
                        duration_s: x,
                        ..one
                    })
                },
            );
            ("simulation.duration_s", fit, " s")
        } else if sim.time_step_s > 0.0 {
            // the step is the user's: the shortest that fits (the largest 1/h)
            let inv = largest_fit(2.0 * self.analysis.f_max_hz, 1.0 / sim.time_step_s, |inv| {
                fits(Sim {
                    time_step_s: 1.0 / inv,
                    ..one
                })
            });
            ("simulation.time_step_s", inv.map(|i| 1.0 / i), " s")
        } else {
            ("analysis.f_max_hz", None, "")
        };
        let hint = match (key, fit) {
            ("simulation.samples", Some(n)) => format!("lower simulation.samples ({n:.0} fit)"),
            ("simulation.time_step_s", Some(v)) => {
                format!("raise simulation.time_step_s (a step of {v:.4e} s fits)")
            }
            ("simulation.time_step_s", None) => {
                "raise simulation.time_step_s, or shorten simulation.duration_s".to_string()
            }
            ("analysis.f_max_hz", _) => "lower analysis.f_max_hz (the time step is 1/(16 f_max_hz)), or set a longer simulation.time_step_s".to_string(),
            (_, Some(v)) => format!("lower {key} (about {v:.4e}{unit} fits)"),
            (_, None) => format!("lower {key}"),
        };
        let s = w.seconds();
        let reason = if w.steps_per_sample > MAX_SAMPLE_STEPS && s <= SIMULATE_BUDGET_S {
            format!(
                "a sample of {:.4e} time steps ({} s each) holds its profile whole ({:.0} MB): at most {MAX_SAMPLE_STEPS:e} steps per sample; {hint}",
                w.steps_per_sample,
                w.time_step_s,
                48.0 * w.steps_per_sample * 1e-6
            )
        } else {
            format!(
                "railvib simulate would take about {} s on one core ({} samples of {:.4e} time steps of {} s, each about {:.3} us on {}), more than the time-domain budget of {SIMULATE_BUDGET_S} s; {hint}",
                over(s, SIMULATE_BUDGET_S),
                w.samples,
                w.steps_per_sample,
                w.time_step_s,
                w.us_per_step,
                w.per_step
            )
        };
        Err(Error::Scenario {
            file: self.source.clone(),
            key: key.to_string(),
            reason,
            line: None,
        })
    }
}

/// The largest file one run writes, bytes (10 MB; a sweep's file grows with its cases, about
/// 25 bytes a number, each case a row).
pub const MAX_OUTPUT_BYTES: f64 = 10e6;

/// About the bytes a number takes in a CSV file (`-1.2345678901234567e-10,`).
pub const BYTES_PER_NUMBER: f64 = 25.0;

/// The estimated work and output of one `railvib track` ([`Scenario::track_work`]).
#[derive(Debug, Clone, PartialEq)]
pub struct TrackWork {
    /// Frequencies of the output grid (`analysis.points`).
    pub points: usize,
    /// Receptance positions (`analysis.receptance_at`, or the defaults: mid-span and over the
    /// sleeper, per span of a pattern).
    pub positions: usize,
    /// Estimated cost of the track's solve at one frequency, µs.
    pub us_per_solve: f64,
    /// Estimated cost of one position's receptance at one frequency, µs.
    pub us_per_position: f64,
    /// What a solve is, in words (for messages).
    pub per_solve: String,
    /// The scenario key that sets the cost per solve (for messages).
    pub cost_key: &'static str,
}

impl TrackWork {
    /// Estimated one-core seconds.
    pub fn seconds(&self) -> f64 {
        self.points as f64
            * (self.us_per_solve + self.positions as f64 * self.us_per_position)
            * 1e-6
    }

    /// Estimated bytes of `receptance.csv`, the larger table (`propagation.csv` has 5 columns).
    pub fn receptance_bytes(&self) -> f64 {
        self.points as f64 * (1.0 + 2.0 * self.positions as f64) * BYTES_PER_NUMBER
    }
}

impl Scenario {
    /// The estimated work of [`Scenario::track_tables`] (see [`crate::study::budget`]).
    ///
    /// # Errors
    /// None today (kept for a track the estimate would have to build).
    pub fn track_work(&self) -> Result<TrackWork> {
        let e = self.track.elements_per_span as f64;
        let given = self.analysis.receptance_at.len();
        Ok(match &self.pattern {
            Some(p) => {
                let dofs = pattern_dofs(p.spans, e);
                TrackWork {
                    points: self.analysis.points,
                    positions: if given > 0 { given } else { 2 * p.spans },
                    us_per_solve: 40.0 + pattern_us(dofs),
                    us_per_position: 3.0 + 0.1 * dofs,
                    per_solve: pattern_words(p.spans, dofs),
                    cost_key: "track.pattern.spans",
                }
            }
            None => TrackWork {
                points: self.analysis.points,
                positions: if given > 0 { given } else { 2 },
                us_per_solve: 80.0 + 0.6 * e * e,
                us_per_position: 1.5 + 0.016 * e * e,
                per_solve: format!("the track with elements_per_span = {e}"),
                cost_key: "track.elements_per_span",
            },
        })
    }

    /// Refuses a `railvib track` estimated beyond [`WORK_BUDGET_S`] or whose `receptance.csv`
    /// would exceed [`MAX_OUTPUT_BYTES`].
    ///
    /// # Errors
    /// [`Error::Scenario`] naming `analysis.receptance_at` (or `track.pattern.spans`, whose
    /// default positions are two per span) for too many columns, `analysis.points` or the key
    /// that sets the cost per solve for too much work, with the estimate.
    pub fn check_track_budget(&self) -> Result<()> {
        let w = self.track_work()?;
        let (s, bytes) = (w.seconds(), w.receptance_bytes());
        let positions_key = if self.analysis.receptance_at.is_empty() {
            "track.pattern.spans"
        } else {
            "analysis.receptance_at"
        };
        let refuse = |key: &str, reason: String| {
            Err(Error::Scenario {
                file: self.source.clone(),
                key: key.to_string(),
                reason,
                line: None,
            })
        };
        if bytes > MAX_OUTPUT_BYTES {
            let most = (MAX_OUTPUT_BYTES / (w.points as f64 * BYTES_PER_NUMBER) - 1.0) / 2.0;
            let key = if most >= 1.0 {
                positions_key
            } else {
                "analysis.points"
            };
            return refuse(
                key,
                format!(
                    "receptance.csv would hold {} rows of {} numbers, about {:.1} MB, more than the {:.0} MB an output may take; lower analysis.points or the positions ({} fit at {} points)",
                    w.points,
                    1 + 2 * w.positions,
                    bytes * 1e-6,
                    MAX_OUTPUT_BYTES * 1e-6,
                    most.floor().max(0.0),
                    w.points
                ),
            );
        }
        if s > WORK_BUDGET_S {
            let per_position = w.positions as f64 * w.us_per_position;
            let key = if per_position > w.us_per_solve {
                positions_key
            } else if w.us_per_solve > 100.0 {
                w.cost_key
            } else {
                "analysis.points"
            };
            return refuse(
                key,
                format!(
                    "railvib track would take about {} s on one core ({} points, each a solve of {} at about {:.0} us and {} receptance positions at about {:.1} us each), more than the budget of {WORK_BUDGET_S} s; lower analysis.points, the positions or the cost per solve ({})",
                    over(s, WORK_BUDGET_S),
                    w.points,
                    w.per_solve,
                    w.us_per_solve,
                    w.positions,
                    w.us_per_position,
                    w.cost_key
                ),
            );
        }
        Ok(())
    }
}

/// The dofs of a pattern's cell of `spans` spans of `elements` elements each: `2 (N e + 1)`
/// rail dofs and `2 N` support dofs (a sleeper and a ballast mass per span), condensed densely.
fn pattern_dofs(spans: usize, elements: f64) -> f64 {
    let n = spans as f64;
    2.0 * (n * elements + 1.0) + 2.0 * n
}

/// A pattern's solve, in words (for messages).
fn pattern_words(spans: usize, dofs: f64) -> String {
    format!("a pattern of {spans} spans by cyclic reduction ({dofs} dofs per cell)")
}

/// µs of one cyclic-reduction solve of a pattern's cell of `dofs` dofs (the run's and the
/// track's; see the module documentation).
fn pattern_us(dofs: f64) -> f64 {
    20.0 + 0.15 * dofs * dofs
}

/// One-core seconds of a run beside its solves (the model, the breakpoints and panels, the
/// quadrature's bookkeeping): the rigid track's run of the paper's case measured 0.05 s.
const RUN_OVERHEAD_S: f64 = 0.04;

#[cfg(test)]
mod tests {
    use crate::study::Scenario;
    use proptest::prelude::*;
    use proptest::test_runner::RngSeed;

    /// Every key of `[vehicle]` (as serde writes the section) is a field `field_mut` and
    /// `fields` name, the same field: each set alone changes that key's value alone.
    #[test]
    fn every_vehicle_key_is_its_field() {
        let d = crate::vehicle::VehicleParams::default();
        let keys = toml::Table::try_from(d).unwrap();
        assert_eq!(keys.len(), d.fields().len());
        for (key, value) in &keys {
            let mut p = d;
            *p.field_mut(key).unwrap() = 123.5;
            let t = toml::Table::try_from(p).unwrap();
            for (k, v) in &t {
                let want = if k == key {
                    &toml::Value::Float(123.5)
                } else {
                    &keys[k]
                };
                assert_eq!(v, want, "{key}: {k}");
            }
            let named = d.fields().iter().find(|f| f.0 == key).map(|f| f.1);
            assert_eq!(named.map(toml::Value::Float).as_ref(), Some(value), "{key}");
        }
        let mut p = d;
        assert!(p.field_mut("wheel_count").is_none());
    }

    /// The state matrix is vouched for with every field zero or within [1e-50, 1e50].
    #[test]
    fn state_matrix_finite_at_its_limits() {
        let d = crate::vehicle::VehicleParams::default();
        let with = |f: fn(&mut crate::vehicle::VehicleParams) -> &mut f64, x: f64| {
            let mut p = d;
            *f(&mut p) = x;
            super::state_matrix_finite(&p)
        };
        assert!(super::state_matrix_finite(&d));
        assert!(with(|p| &mut p.primary_damping, 0.0));
        assert!(with(|p| &mut p.car_body_mass, 1e50));
        assert!(with(|p| &mut p.gravity, 1e-50));
        assert!(!with(|p| &mut p.car_body_mass, 1.0000001e50));
        assert!(!with(|p| &mut p.contact_constant, 0.9999999e-50));
        assert!(!with(|p| &mut p.half_wheelbase, f64::INFINITY));
        assert!(!with(|p| &mut p.secondary_damping, f64::NAN));
    }

    /// Table 1 with its masses, inertias, stiffnesses and dampings scaled by `f`.
    fn vehicle(f: [f64; 9]) -> crate::vehicle::VehicleParams {
        let p = crate::vehicle::VehicleParams::default();
        crate::vehicle::VehicleParams {
            car_body_mass: p.car_body_mass * f[0],
            car_body_pitch_inertia: p.car_body_pitch_inertia * f[1],
            bogie_mass: p.bogie_mass * f[2],
            bogie_pitch_inertia: p.bogie_pitch_inertia * f[3],
            wheelset_mass: p.wheelset_mass * f[4],
            secondary_stiffness: p.secondary_stiffness * f[5],
            secondary_damping: p.secondary_damping * f[6],
            primary_stiffness: p.primary_stiffness * f[7],
            primary_damping: p.primary_damping * f[8],
            ..p
        }
    }

    /// The paper's scenario with a drawn vehicle (its masses, stiffnesses and dampings within
    /// ±50 % of Table 1), band (`f_min_hz` log-uniform in 0.05–20 Hz, 0.3–5 decades wide),
    /// 0–2 extra bands inside it, speed, spectrum and `grid_density`; half the time one more
    /// band ending on the spectrum's jump at the speed (an edge the jump falls on).
    fn scenario() -> impl Strategy<Value = Scenario> {
        use crate::study::scenario::Spectrum;
        let spectra = [
            Spectrum::Paper,
            Spectrum::Fra(3),
            Spectrum::Fra(6),
            Spectrum::GermanLow,
            Spectrum::GermanHigh,
        ];
        (
            proptest::array::uniform9(0.5f64..1.5).prop_map(vehicle),
            0.05f64.ln()..20f64.ln(),
            0.3f64..5.0,
            proptest::collection::vec((0.0f64..1.0, 0.0f64..1.0), 0..3),
            prop_oneof![
                (0.5f64..1000.0),
                proptest::sample::select(&[1.0, 27.78, 100.0][..])
            ],
            proptest::sample::select(spectra.to_vec()),
            prop_oneof![
                3 => (0.05f64.ln()..5f64.ln()).prop_map(f64::exp),
                1 => proptest::sample::select(&[0.01, 0.5, 1.0][..]),
            ],
            any::<bool>(),
        )
            .prop_map(
                |(vehicle, f0, decades, bands, speed, spectrum, density, on_jump)| {
                    let mut s = Scenario::paper();
                    let (f0, f1) = (f0.exp(), (f0 + decades * 10f64.ln()).exp());
                    s.vehicle = vehicle;
                    s.speed = speed;
                    s.spectrum = spectrum;
                    s.analysis.f_min_hz = f0;
                    s.analysis.f_max_hz = f1;
                    s.analysis.grid_density = density;
                    let at = |u: f64| f0 * (f1 / f0).powf(u);
                    s.analysis.bands = bands
                        .iter()
                        .map(|&(a, b)| (at(a.min(b)), at(a.max(b))))
                        .filter(|(a, b)| b > a)
                        .collect();
                    let jumps = crate::stats::breakpoints_hz(s.spectrum.as_dyn().as_ref(), speed);
                    if let (true, Some(&j)) = (on_jump, jumps.first()) {
                        if j > f0 && j < f1 {
                            s.analysis.bands.push((f0, j));
                        }
                    }
                    s
                },
            )
    }

    proptest! {
        #![proptest_config(ProptestConfig {
            cases: 128,
            rng_seed: RngSeed::Fixed(0xB0D6E7),
            ..ProptestConfig::default()
        })]

        /// What a sweep's fast validation counts for a case's budget
        /// ([`Scenario::quadrature_solves_counted`], on the run's requests: σ, the extra
        /// bands, the 1/3-octave bands, ISO 2631-1) is the number of nodes of the panels the
        /// quadrature builds ([`Scenario::quadrature_solves`]), exactly.
        #[test]
        fn counted_quadrature_nodes_are_the_built_ones(s in scenario()) {
            let poles = s.pole_breaks().unwrap();
            let spectrum = s.spectrum.as_dyn();
            let built = s.quadrature_solves(spectrum.as_ref(), &poles).unwrap();
            let mut wavenumbers = spectrum.breakpoints();
            wavenumbers.sort_by(f64::total_cmp);
            let edges = s.quadrature_edges(&poles).unwrap();
            let counted = s.quadrature_solves_counted(&edges, &wavenumbers).unwrap();
            prop_assert_eq!(counted, built);
        }

        /// The bound a sweep's fast validation decides the budget by, with no vehicle, is at
        /// least the count with the vehicle's pole breaks, and those breaks are at most
        /// `MAX_POLE_BREAKS` (on the drawn vehicles, lightly damped half the time: dampings
        /// down to a thousandth of Table 1's, so that most poles break the panels).
        #[test]
        fn the_bound_without_a_vehicle_is_at_least_the_count_with_it(
            s in scenario(), light in proptest::bool::ANY,
        ) {
            let mut s = s;
            if light {
                s.vehicle.primary_damping *= 1e-3;
                s.vehicle.secondary_damping *= 1e-3;
            }
            let poles = s.pole_breaks().unwrap();
            prop_assert!(poles.len() <= crate::coupled::filon::MAX_POLE_BREAKS);
            let mut wavenumbers = s.spectrum.as_dyn().breakpoints();
            wavenumbers.sort_by(f64::total_cmp);
            let with = s.quadrature_edges(&poles).unwrap();
            let counted = s.quadrature_solves_counted(&with, &wavenumbers).unwrap();
            let bare = s.quadrature_edges(&[]).unwrap();
            let bound = s.quadrature_solves_bound(&bare, &wavenumbers).unwrap();
            prop_assert!(counted <= bound, "{} > {}", counted, bound);
            // and not far above: 4 nodes a panel, 2 panels a break, a few chunks' first
            // nodes, and a few panels that rounding may take off the bare count
            let slack = 8 * crate::coupled::filon::MAX_POLE_BREAKS + 8;
            prop_assert!(bound <= counted + slack, "{} > {} + {}", bound, counted, slack);
        }
    }
}
