//! The work a scenario asks for, estimated before anything is computed, and the budget every
//! accepted scenario stays within.
//!
//! A run solves the coupled system at the output grid's `points` frequencies and at the nodes of
//! the σ quadrature ([`crate::coupled::filon`]): its initial panels, whose number depends on the
//! band, the vehicle's lightly damped poles and `grid_density` but not on the speed, and the
//! refinement that `sigma_tolerance` asks for, which may use what the estimate leaves of the
//! budget and no more ([`Scenario::quadrature_accuracy`]). The cost of one solve depends on the track model: the
//! estimates below are conservative fits (release build, one core of a 2-core machine of 2026)
//! of the measurements in `benches/` and the README's table:
//!
//! | track model | µs per frequency |
//! |---|---|
//! | rigid | 3 |
//! | symplectic, two-dof kernel | 8 |
//! | symplectic, LAPACK (`e` elements per span) | 40 + 0.4 e² |
//! | FEM, `n` = spans × `e` elements | 2 n (1 + n / 20000) |
//! | a pattern of `N` spans (`d` = 2 (N e + 1) + 2 N dofs), cyclic reduction | 20 + 4e-4 d³ |
//!
//! A scenario whose estimate exceeds [`WORK_BUDGET_S`] one-core seconds is refused when it is
//! read, with a message that names what drives the cost; on two cores the budget leaves room for
//! a machine about twice as slow as the reference within 10 s.

use super::Scenario;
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
    /// paper's case at 1–100 km/h refines 0.7–1.2× its initial nodes to reach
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
        (self.output_solves + self.quadrature_solves + self.refinement_solves) as f64
            * self.us_per_solve
            * 1e-6
    }
}

impl Scenario {
    /// The estimated work of [`Scenario::run`] (see [`crate::study::budget`]).
    ///
    /// # Errors
    /// As [`CoupledModel::new`] for a vehicle, track or wheel layout the model refuses.
    pub fn work(&self) -> Result<Work> {
        let requests: Vec<(f64, f64)> = self
            .integral_requests()
            .iter()
            .flatten()
            .map(|b| (b.f_lo_hz, b.f_hi_hz))
            .collect();
        let mut breaks = crate::stats::breakpoints_hz(self.spectrum.as_dyn().as_ref(), self.speed);
        breaks.extend(crate::coupled::filon::pole_breaks_hz(
            &crate::vehicle::Vehicle::new(&self.vehicle)?,
        )?);
        let panels = crate::coupled::filon::panels(&requests, &breaks, self.analysis.grid_density)?;
        // five nodes a panel, the first shared with the panel before it in its chunk of 64
        let quadrature_solves = 4 * panels.len() + panels.len().div_ceil(64);
        let e = self.track.elements_per_span as f64;
        if let Some(p) = &self.pattern {
            // the pattern's cell: 2 (N e + 1) rail dofs and 2 N support dofs, condensed densely
            let n = p.spans as f64;
            let dofs = 2.0 * (n * e + 1.0) + 2.0 * n;
            return Ok(Work {
                output_solves: self.analysis.points,
                quadrature_solves,
                refinement_solves: quadrature_solves * 3 / 2,
                us_per_solve: 20.0 + 4e-4 * dofs.powi(3),
                per_solve: format!(
                    "a pattern of {} spans by cyclic reduction ({dofs} dofs per cell)",
                    p.spans
                ),
                cost_key: "track.pattern.spans",
            });
        }
        let (us_per_solve, per_solve, cost_key) = match self.analysis.model {
            TrackModel::Rigid => (3.0, "the rigid track".to_string(), "analysis.model"),
            TrackModel::Symplectic => {
                let model =
                    CoupledModel::<c64>::new(&self.vehicle, &self.track, self.first_wheel_offset)?;
                if model.plan().solver() == Solver::TwoDofKernel {
                    (
                        8.0,
                        "the symplectic track's two-dof kernel".to_string(),
                        "track.elements_per_span",
                    )
                } else {
                    (
                        40.0 + 0.4 * e * e,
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
        Ok(Work {
            output_solves: self.analysis.points,
            quadrature_solves,
            refinement_solves: quadrature_solves * 3 / 2,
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
                "the run would take about {s:.0} s on one core ({} output points + {} quadrature nodes and 1.5 times as many for their refinement, each a solve of {} at about {:.0} us), more than the budget of {WORK_BUDGET_S} s; lower analysis.points, analysis.grid_density or the band's ratio f_max_hz/f_min_hz, or the cost per solve ({})",
                w.output_solves, w.quadrature_solves, w.per_solve, w.us_per_solve, w.cost_key
            ),
            line: None,
        })
    }
}
