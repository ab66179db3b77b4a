//! `[simulation]`: Monte Carlo time-domain runs of a scenario beside PEM on the same model, band
//! and damping (`railvib simulate`, `simulation.json`, `psd_estimate.csv`, `time_history.csv`).

use super::Scenario;
use crate::coupled::filon::BandVariance;
use crate::error::{Error, Result};
use crate::time::{
    ContactLaw, ContactOptions, ContactSystem, CoupledSimulation, FixedContact, MonteCarlo,
    MonteCarloResult, Motion, SIMULATED, SIMULATED_RESPONSES,
};
use serde::{Deserialize, Serialize};
use std::path::Path;

/// How the contact points move.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Mode {
    /// The vehicle stands; the irregularity passes under the wheels with the lags (PEM's
    /// assumption: a linear time-invariant system).
    #[default]
    FixedContact,
    /// The contact points move at V along a track long enough for the whole run (sleeper
    /// passing, the moving static load), over the profile fixed in space.
    Moving,
}

/// The contact law.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Contact {
    /// The linearised Hertz spring `k_h` (as PEM).
    #[default]
    Linear,
    /// Hertz's `f = (δ/G)^{3/2}` per wheel, zero when the wheel leaves the rail.
    Hertz,
}

/// The `[simulation]` section (every key optional).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Simulation {
    /// `"fixed-contact"` (default) or `"moving"`.
    pub mode: Mode,
    /// `"linear"` (default) or `"hertz"`.
    pub contact: Contact,
    /// Recorded duration of each sample, s (default 8).
    pub duration_s: f64,
    /// Time step, s; 0 (the default) for `1 / (16 f_max_hz)`.
    pub time_step_s: f64,
    /// Simulated time discarded before recording, s (default 1.5).
    pub warm_up_s: f64,
    /// Number of samples (default 8).
    pub samples: u64,
    /// Seed of the profiles' random phases (default 1), any of `[0, 2⁶⁴ − 1]`: a TOML integer up
    /// to 2⁶³ − 1, or a string of decimal digits for the whole range (`seed = "18446744073709551615"`),
    /// as `railvib profile --seed` takes.
    #[serde(with = "seed_serde")]
    pub seed: u64,
    /// Length of the finite track in the moving mode, m; 0 (the default) for just enough: the
    /// travel (speed × (warm-up + duration)), the wheelbase and `analysis.fem_margin` (or 20 m)
    /// at each end. A longer track is centred on the travel; a shorter one is refused.
    pub track_length_m: f64,
}

/// A seed as a TOML integer where it fits in one (≤ 2⁶³ − 1), else as a string of digits.
mod seed_serde {
    use serde::{Deserialize, Deserializer, Serializer};

    pub fn serialize<S: Serializer>(v: &u64, s: S) -> Result<S::Ok, S::Error> {
        match i64::try_from(*v) {
            Ok(i) => s.serialize_i64(i),
            Err(_) => s.serialize_str(&v.to_string()),
        }
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<u64, D::Error> {
        #[derive(Deserialize)]
        #[serde(untagged)]
        enum Seed {
            Int(i64),
            Text(String),
        }
        let bad = |what: String| {
            serde::de::Error::custom(format!(
                "{what}: a seed is an integer in [0, 18446744073709551615] (above 2^63 - 1 as a string of digits)"
            ))
        };
        match Seed::deserialize(d)? {
            Seed::Int(i) => u64::try_from(i).map_err(|_| bad(format!("{i} is negative"))),
            Seed::Text(t) => t
                .trim()
                .parse::<u64>()
                .map_err(|_| bad(format!("\"{t}\" is not a decimal integer in range"))),
        }
    }
}

impl Default for Simulation {
    fn default() -> Self {
        Self {
            mode: Mode::FixedContact,
            contact: Contact::Linear,
            duration_s: 8.0,
            time_step_s: 0.0,
            warm_up_s: 1.5,
            samples: 8,
            seed: 1,
            track_length_m: 0.0,
        }
    }
}

impl Simulation {
    /// Checks the section against the analysis band `f_max_hz`.
    ///
    /// # Errors
    /// `(key, reason)` for the first bad key.
    pub(crate) fn check(&self, f_max_hz: f64) -> std::result::Result<(), (&'static str, String)> {
        let pos = |x: f64| x.is_finite() && x > 0.0;
        if !pos(self.duration_s) {
            return Err((
                "duration_s",
                format!("{} is not allowed: must be > 0 s", self.duration_s),
            ));
        }
        if !(self.warm_up_s.is_finite() && self.warm_up_s >= 0.0) {
            return Err((
                "warm_up_s",
                format!("{} is not allowed: must be >= 0 s", self.warm_up_s),
            ));
        }
        if !(self.time_step_s == 0.0 || pos(self.time_step_s) && self.time_step_s <= 0.5 / f_max_hz)
        {
            return Err((
                "time_step_s",
                format!(
                    "{} is not allowed: must be 0 (for 1/(16 f_max_hz)) or in (0, 1/(2 f_max_hz) = {}] s",
                    self.time_step_s,
                    0.5 / f_max_hz
                ),
            ));
        }
        if !(1..=100_000).contains(&self.samples) {
            return Err((
                "samples",
                format!("{} is not allowed: must be in 1..=100000", self.samples),
            ));
        }
        if !(self.track_length_m.is_finite() && self.track_length_m >= 0.0) {
            return Err((
                "track_length_m",
                format!(
                    "{} is not allowed: must be >= 0 m (0 for just enough)",
                    self.track_length_m
                ),
            ));
        }
        Ok(())
    }

    /// How far the vehicle travels in one sample at `speed` m/s (moving mode), m.
    pub fn travel(&self, speed: f64, f_max_hz: f64) -> f64 {
        let h = self.step(f_max_hz);
        ((self.warm_up_s + self.duration_s) / h).ceil() * h * speed
    }

    /// The time step for the band's upper limit `f_max_hz`, s.
    pub fn step(&self, f_max_hz: f64) -> f64 {
        if self.time_step_s > 0.0 {
            self.time_step_s
        } else {
            1.0 / (16.0 * f_max_hz)
        }
    }
}

/// The most rows of `time_history.csv` (about 9 MB); a longer record is written every k-th step.
pub const MAX_HISTORY_ROWS: usize = crate::time::MAX_RECORD_ROWS;

/// A simulation's results beside PEM's.
#[derive(Debug, Clone)]
pub struct SimulationResult {
    /// The scenario.
    pub scenario: Scenario,
    /// The Monte Carlo statistics.
    pub monte_carlo: MonteCarloResult,
    /// PEM's σ of the same responses, model, band and damping.
    pub pem_std: [f64; 7],
    /// What the run estimates exactly ([`crate::time::expected_mean_squares`]): the
    /// discretised system on the profile's lines, and the continuous one on the same lines;
    /// `None` for the moving mode and for Hertz contact, which are not linear time-invariant.
    pub expectation: Option<crate::time::Expectation>,
}

impl Scenario {
    /// Runs `[simulation]`: Monte Carlo samples of the vehicle on the finite track
    /// (`analysis.fem_margin`, or 20 m, beyond the outer wheels) under the scenario's spectrum,
    /// band and speed — fixed or moving contact points, linear or Hertz contact — and PEM's σ on
    /// the same model (the symplectic track) and band. The track must have viscous
    /// damping. `progress(done, total)` counts samples.
    ///
    /// # Errors
    /// [`Error::Scenario`] naming `track.damping` for hysteretic damping, or the key that
    /// drives the cost of a run estimated beyond the time-domain budget
    /// ([`Scenario::check_simulate_budget`]); as [`MonteCarlo::run`] and
    /// [`crate::coupled::filon::variances`].
    pub fn simulate(
        &self,
        parallel: bool,
        progress: &(dyn Fn(usize, usize) + Sync),
    ) -> Result<SimulationResult> {
        self.refuse_unused(super::Command::Simulate)?;
        if self.pattern.is_some() {
            return Err(Error::Scenario {
                file: self.source.clone(),
                key: "track.pattern".into(),
                reason:
                    "the time domain runs on a track of identical spans only (not yet on a pattern)"
                        .into(),
                line: None,
            });
        }
        if self.track.damping != crate::track::Damping::Viscous {
            return Err(Error::Scenario {
                file: self.source.clone(),
                key: "track.damping".into(),
                reason: "hysteretic damping is not causal: a time-domain simulation needs damping = \"viscous\" (PEM beside it uses the same)".into(),
                line: None,
            });
        }
        let a = &self.analysis;
        let sim = &self.simulation;
        // the finite track's margin (`analysis.model` is not read: the simulation runs on the
        // finite track, PEM beside it on the symplectic one)
        let margin = a.fem_margin;
        // the work, estimated before anything is built (`study::budget`)
        self.check_simulate_budget()?;
        let h = sim.step(a.f_max_hz);
        let sys: Box<dyn CoupledSimulation> = match (sim.mode, sim.contact) {
            (Mode::FixedContact, Contact::Linear) => Box::new(FixedContact::new(
                &self.vehicle,
                &self.track,
                self.first_wheel_offset,
                margin,
                self.speed,
                h,
            )?),
            (mode, contact) => {
                let options = ContactOptions {
                    first_wheel_offset: self.first_wheel_offset,
                    margin,
                    speed: self.speed,
                    time_step: h,
                    law: match contact {
                        Contact::Linear => ContactLaw::Linear,
                        Contact::Hertz => ContactLaw::Hertz,
                    },
                    motion: match mode {
                        Mode::FixedContact => Motion::Fixed,
                        Mode::Moving => Motion::Moving {
                            travel_m: sim.travel(self.speed, a.f_max_hz),
                            track_length_m: sim.track_length_m,
                        },
                    },
                };
                Box::new(
                    ContactSystem::new(&self.vehicle, &self.track, &options).map_err(
                        |e| match e {
                            Error::InvalidInput {
                                name: "track_length_m",
                                reason,
                            } => Error::Scenario {
                                file: self.source.clone(),
                                key: "simulation.track_length_m".into(),
                                reason,
                                line: None,
                            },
                            e => e,
                        },
                    )?,
                )
            }
        };
        let mc = MonteCarlo {
            band_hz: (a.f_min_hz, a.f_max_hz),
            duration_s: sim.duration_s,
            warm_up_s: sim.warm_up_s,
            samples: sim.samples,
            seed: sim.seed,
        };
        let spectrum = self.spectrum.as_dyn();
        let monte_carlo = mc.run(sys.as_ref(), spectrum.as_ref(), parallel, progress)?;
        let model = crate::coupled::CoupledModel::<crate::scalar::c64>::new(
            &self.vehicle,
            &self.track,
            self.first_wheel_offset,
        )?;
        let bands: Vec<BandVariance> = SIMULATED_RESPONSES
            .iter()
            .map(|&r| BandVariance::new(r, a.f_min_hz, a.f_max_hz))
            .collect();
        let v = crate::coupled::filon::variances_to(
            &model,
            spectrum.as_ref(),
            self.speed,
            &bands,
            &crate::coupled::filon::Accuracy {
                density: a.grid_density,
                tolerance: a.sigma_tolerance,
                ..Default::default()
            },
            parallel,
        )?;
        let expectation = match (sim.mode, sim.contact) {
            (Mode::FixedContact, Contact::Linear) => Some(crate::time::expected_mean_squares(
                &model,
                spectrum.as_ref(),
                &mc,
                h,
                self.speed,
                parallel,
            )?),
            _ => None,
        };
        Ok(SimulationResult {
            scenario: self.clone(),
            monte_carlo,
            pem_std: std::array::from_fn(|k| v.values[k].max(0.0).sqrt()),
            expectation,
        })
    }
}

/// The biases of a Monte Carlo run's σ against PEM's, per response of [`SIMULATED`] (in the
/// response's unit): what the estimator converges to as the samples grow, less PEM's σ.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Discretisation {
    /// σ of the discretised system on the profile's lines: what the run estimates.
    pub expected_std: [f64; 7],
    /// Of the time step: the discretised system against the continuous one, both on the
    /// profile's lines.
    pub time_step_bias: [f64; 7],
    /// Of the profile's resolution: the continuous system on the profile's lines against PEM's
    /// integral.
    pub profile_bias: [f64; 7],
}

impl SimulationResult {
    /// The run's discretisation biases, where they are known exactly (linear fixed contact).
    pub fn discretisation(&self) -> Option<Discretisation> {
        let e = self.expectation?;
        let d = e.discretised.map(|x| x.max(0.0).sqrt());
        let l = e.lines.map(|x| x.max(0.0).sqrt());
        Some(Discretisation {
            expected_std: d,
            time_step_bias: std::array::from_fn(|k| d[k] - l[k]),
            profile_bias: std::array::from_fn(|k| l[k] - self.pem_std[k]),
        })
    }

    /// Warnings about the comparison with PEM: a response whose discretisation bias exceeds
    /// its sampling error (the defaults do not keep it below; what to change), and the modes
    /// whose bias is not known.
    pub fn warnings(&self) -> Vec<String> {
        let mc = &self.monte_carlo;
        match self.discretisation() {
            None => vec![
                "the discretisation bias of the moving mode and of Hertz contact is not estimated (they are not linear time-invariant): compare with PEM within the sampling error only with that in mind".to_string(),
            ],
            Some(d) => (0..7)
                .filter_map(|k| {
                    let bias = d.expected_std[k] - self.pem_std[k];
                    (bias.abs() > mc.std_standard_error[k]).then(|| {
                        format!(
                            "{}: the discretisation bias {:+.3e} (time step {:+.3e}, profile {:+.3e}) exceeds the sampling error {:.3e}; compare with expected_std, or lower simulation.time_step_s (time step) or raise simulation.duration_s (profile)",
                            SIMULATED[k], bias, d.time_step_bias[k], d.profile_bias[k], mc.std_standard_error[k]
                        )
                    })
                })
                .collect(),
        }
    }

    /// The Gaussian estimate of each wheel's loss-of-contact fraction from PEM's σ,
    /// `Φ(−P_0/σ)` (as `summary.json`'s `unloading_probability`), beside the simulated
    /// [`MonteCarloResult::loss_of_contact_fraction`].
    pub fn pem_unloading_probability(&self) -> [f64; 4] {
        let p0 = self.scenario.vehicle.static_wheel_load();
        std::array::from_fn(|i| {
            crate::indices::force_stats(self.pem_std[3 + i], p0).unloading_probability
        })
    }

    /// `simulation.json`.
    pub fn json(&self) -> serde_json::Value {
        let obj = |x: &[f64; 7]| -> serde_json::Map<String, serde_json::Value> {
            SIMULATED
                .iter()
                .zip(x)
                .map(|(k, v)| (k.to_string(), serde_json::json!(v)))
                .collect()
        };
        let s = &self.scenario.simulation;
        serde_json::json!({
            "mode": s.mode,
            "contact": s.contact,
            "samples": s.samples,
            "seed": s.seed,
            "std": obj(&self.monte_carlo.std),
            "std_standard_error": obj(&self.monte_carlo.std_standard_error),
            "pem_std": obj(&self.pem_std),
            "discretisation": self.discretisation().map(|d| serde_json::json!({
                "expected_std": obj(&d.expected_std),
                "time_step_bias": obj(&d.time_step_bias),
                "profile_bias": obj(&d.profile_bias),
                "about": "expected_std is what the run estimates: PEM on the Newmark recurrence (its transfer at (2/h) tan(omega h/2)) summed on the profile's lines; time_step_bias and profile_bias split expected_std - pem_std; left out: the transient after warm_up_s and the finite track's ends",
            })),
            "warnings": self.warnings(),
            "loss_of_contact_fraction": self.monte_carlo.loss_of_contact_fraction,
            "pem_unloading_probability": self.pem_unloading_probability(),
            "time_step_s": s.step(self.scenario.analysis.f_max_hz),
            "duration_s": s.duration_s,
            "warm_up_s": s.warm_up_s,
            "band_hz": [self.scenario.analysis.f_min_hz, self.scenario.analysis.f_max_hz],
            "scenario": self.scenario.resolved_json(),
        })
    }

    /// The files `railvib simulate` writes ([`write`](Self::write)); the pictures only with the
    /// `plot` feature.
    pub const OUTPUT_FILES: &'static [&'static str] = &[
        #[cfg(feature = "plot")]
        "psd_estimate_car_body.svg",
        #[cfg(feature = "plot")]
        "psd_estimate_wheel1_force.svg",
        #[cfg(feature = "plot")]
        "time_history_wheel1_force.svg",
        "time_history.csv",
        "psd_estimate.csv",
        "simulation.json",
    ];

    /// Writes `simulation.json`, `time_history.csv` (the first sample: `t_s` and the seven
    /// responses, at most [`MAX_HISTORY_ROWS`] rows), `psd_estimate.csv` (`f_hz`, per
    /// response the ensemble's Welch estimate and PEM's PSD, per Hz, inside the band) and, with
    /// the `plot` feature, `psd_estimate_car_body.svg`, `psd_estimate_wheel1_force.svg` and
    /// `time_history_wheel1_force.svg` into `dir` ([`Self::OUTPUT_FILES`]): all of them or, on any
    /// failure, none ([`crate::study::write_files`]).
    ///
    /// # Errors
    /// [`Error::File`] naming the path that cannot be written; [`Error::NoValues`] naming the
    /// chart when a curve has nothing to draw; as [`crate::profile::welch`].
    pub fn write(&self, dir: &Path) -> Result<()> {
        let rec = &self.monte_carlo.first;
        let mut header = vec!["t_s".to_string()];
        header.extend(SIMULATED.iter().map(|k| k.to_string()));
        let h: Vec<&str> = header.iter().map(String::as_str).collect();
        // at most MAX_HISTORY_ROWS rows: every k-th step of a longer record
        let every = rec.len().div_ceil(MAX_HISTORY_ROWS).max(1);
        let rows: Vec<Vec<f64>> = rec
            .iter()
            .step_by(every)
            .map(|(t, y)| std::iter::once(*t).chain(y.iter().copied()).collect())
            .collect();
        let history = super::output::csv_string(&h, &rows);
        // the ensemble's Welch estimate (per rad/s → per Hz) inside the band
        let a = &self.scenario.analysis;
        let model = crate::coupled::CoupledModel::<crate::scalar::c64>::new(
            &self.scenario.vehicle,
            &self.scenario.track,
            self.scenario.first_wheel_offset,
        )?;
        let mean = self.monte_carlo.psd_mean();
        let tau = 2.0 * std::f64::consts::PI;
        let inside: Vec<usize> = (0..self.monte_carlo.psd_omega.len())
            .filter(|&j| {
                let f = self.monte_carlo.psd_omega[j] / tau;
                f >= a.f_min_hz && f <= a.f_max_hz
            })
            .collect();
        let f_hz: Vec<f64> = inside
            .iter()
            .map(|&j| self.monte_carlo.psd_omega[j] / tau)
            .collect();
        let cols: Vec<Vec<f64>> = (0..SIMULATED.len())
            .map(|k| inside.iter().map(|&j| mean[j][k] * tau).collect())
            .collect();
        let mut header = vec!["f_hz".to_string()];
        for name in SIMULATED {
            header.push(format!("{name}_welch_per_hz"));
            header.push(format!("{name}_pem_per_hz"));
        }
        let spectrum = self.scenario.spectrum.as_dyn();
        let pem = model.psd(
            spectrum.as_ref(),
            self.scenario.speed,
            &f_hz,
            &SIMULATED_RESPONSES,
        )?;
        let mut all = Vec::new();
        for (k, est) in cols.into_iter().enumerate() {
            all.push(est);
            all.push(pem.psds[k].per_hz());
        }
        let h: Vec<&str> = header.iter().map(String::as_str).collect();
        let psd = super::output::csv_columns(&h, &f_hz, &all);
        let json = serde_json::to_string_pretty(&self.json()).map_err(|e| Error::File {
            path: dir.join("simulation.json"),
            action: "serialise",
            source: std::io::Error::other(e),
        })?;
        let mut files: Vec<(String, String)> = Vec::new();
        // pictures: the car body's and wheel 1's PSDs, simulated against PEM, and wheel 1's
        // force history of the first sample
        for (k, file, title, unit) in [
            (
                0,
                "psd_estimate_car_body.svg",
                "car-body acceleration",
                "(m/s²)²/Hz",
            ),
            (3, "psd_estimate_wheel1_force.svg", "wheel 1 force", "N²/Hz"),
        ] {
            let pts = |c: &[f64]| -> Vec<(f64, f64)> {
                f_hz.iter().copied().zip(c.iter().copied()).collect()
            };
            let svg = super::output::chart_svg(
                &format!("{title}: Monte Carlo (Welch) and PEM"),
                "frequency (Hz)",
                &format!("PSD ({unit})"),
                (true, true),
                &[
                    ("Monte Carlo", pts(&all[2 * k])),
                    ("PEM", pts(&all[2 * k + 1])),
                ],
            )?;
            super::output::push_chart(&mut files, file, svg);
        }
        let svg = super::output::chart_svg(
            "wheel 1 dynamic force, first sample",
            "time (s)",
            "force (N)",
            (false, false),
            &[("wheel 1", rec.iter().map(|(t, y)| (*t, y[3])).collect())],
        )?;
        super::output::push_chart(&mut files, "time_history_wheel1_force.svg", svg);
        files.push(("time_history.csv".into(), history));
        files.push(("psd_estimate.csv".into(), psd));
        files.push(("simulation.json".into(), json));
        super::output::write_files(dir, &files)
    }
}
