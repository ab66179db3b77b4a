//! Running a scenario: the PSDs of every response on the scenario's grid, their σ, ride
//! indices and force statistics, and the files a run writes (`summary.json`, `psd.csv`, SVG).

use super::scenario::Scenario;
use crate::coupled::filon::{BandVariance, Weight};
use crate::coupled::Response;
use crate::error::{Error, Result};
use crate::scalar::Field;
use crate::stats::Psd;
use std::path::Path;

/// The responses of a scenario run, in the order of `psd.csv`'s columns, with their column names.
pub fn run_responses() -> Vec<(Response, &'static str)> {
    vec![
        (Response::Acceleration(0), "car_body_acceleration"),
        (Response::Acceleration(1), "car_body_pitch_acceleration"),
        (Response::Acceleration(2), "bogie1_acceleration"),
        (Response::Acceleration(3), "bogie1_pitch_acceleration"),
        (Response::Acceleration(4), "bogie2_acceleration"),
        (Response::Acceleration(5), "bogie2_pitch_acceleration"),
        (Response::Acceleration(6), "wheelset1_acceleration"),
        (Response::Acceleration(7), "wheelset2_acceleration"),
        (Response::Acceleration(8), "wheelset3_acceleration"),
        (Response::Acceleration(9), "wheelset4_acceleration"),
        (Response::WheelForce(0), "wheel1_force"),
        (Response::WheelForce(1), "wheel2_force"),
        (Response::WheelForce(2), "wheel3_force"),
        (Response::WheelForce(3), "wheel4_force"),
        (Response::RailDisplacement(0), "rail1_displacement"),
        (Response::RailDisplacement(1), "rail2_displacement"),
        (Response::RailDisplacement(2), "rail3_displacement"),
        (Response::RailDisplacement(3), "rail4_displacement"),
    ]
}

/// The name of a σ in `summary.json` and `sweep.csv`: the response's column name of
/// [`run_responses`] with its unit as a suffix (`rad_s2`, `n`, `m`, `m_s2`).
pub fn sigma_key(name: &str) -> String {
    let unit = if name.contains("pitch") {
        "rad_s2"
    } else if name.ends_with("force") {
        "n"
    } else if name.ends_with("displacement") {
        "m"
    } else {
        "m_s2"
    };
    format!("{name}_{unit}")
}

/// The σ-type results of a run, integrated by [`crate::coupled::filon`] (whose work does not
/// grow as the speed falls), independent of the output grid.
#[derive(Debug, Clone, PartialEq)]
pub struct Integrals {
    /// σ of every response of [`run_responses`] over the analysis band, in that order.
    pub std: Vec<f64>,
    /// Per extra band of the analysis (`bands`, inside the analysis band): σ of the car-body
    /// acceleration, the bogie-1 acceleration and the wheel-1 force.
    pub bands: Vec<[f64; 3]>,
    /// The car body's 1/3-octave bands with centres from `min(f_min, 0.5)` to
    /// `max(min(f_max, 1000), 30)` Hz, each integrated over its part inside the analysis band.
    pub third_octave: Vec<crate::indices::Band>,
    /// ISO 2631-1 Wk-weighted RMS of the car-body acceleration over the analysis band, m/s².
    pub iso2631_wk_rms: f64,
    /// The estimated absolute error of each σ of [`std`](Self::std), in its unit (the
    /// quadrature's estimate of the variance's error over `2σ`).
    pub std_error: Vec<f64>,
    /// The estimated absolute error of each σ of [`bands`](Self::bands), as
    /// [`std_error`](Self::std_error).
    pub bands_error: Vec<[f64; 3]>,
    /// The estimated absolute error of each rms of [`third_octave`](Self::third_octave), m/s²,
    /// as [`std_error`](Self::std_error).
    pub third_octave_error: Vec<f64>,
    /// The estimated absolute error of [`iso2631_wk_rms`](Self::iso2631_wk_rms), m/s², as
    /// [`std_error`](Self::std_error).
    pub iso2631_wk_rms_error: f64,
    /// The largest estimated relative error of any σ, band σ or index of the run.
    pub max_relative_error: f64,
    /// Whether every estimate is within the scenario's `sigma_tolerance` (false: the
    /// quadrature ran out of its budget first; the run's warnings say so).
    pub converged: bool,
    /// The number of frequencies at which the quadrature solved the coupled system.
    pub solves: usize,
}

/// The result of running a scenario: the PSDs of [`run_responses`] on the scenario's output
/// grid ([`Scenario::grid`]) and the σ, bands and indices of [`Integrals`].
#[derive(Debug, Clone)]
pub struct RunResult {
    /// The scenario.
    pub scenario: Scenario,
    /// PSDs on the output grid, in the order of [`run_responses`] (for files and pictures; the
    /// σ come from [`integrals`](Self::integrals)).
    pub psds: Vec<Psd>,
    /// σ, band σ and ride indices.
    pub integrals: Integrals,
    /// The plan that solved the rail, and why it was chosen.
    pub plan: crate::coupled::Plan,
    /// Frequencies the planned kernel declined (solved by LAPACK), with the reason: those of
    /// the output grid, then those of the quadrature.
    pub fallbacks: Vec<crate::coupled::Fallback>,
    /// Warnings about the scenario (e.g. wavelengths outside the spectrum's range of validity).
    pub warnings: Vec<String>,
}

impl Scenario {
    /// Runs the scenario: the PSDs on the output grid and the σ by Filon quadrature, each in
    /// parallel when `parallel` (bit-identical to serial). `progress(done, total)` counts output
    /// frequencies.
    ///
    /// # Errors
    /// [`Error::Scenario`] naming a key the file wrote that a run does not read
    /// ([`Scenario::refuse_unused`]), or when the run's estimated work exceeds the budget
    /// ([`Scenario::work`]); any numerical failure, naming the frequency.
    pub fn run<A: Field>(
        &self,
        parallel: bool,
        progress: &(dyn Fn(usize, usize) + Sync),
    ) -> Result<RunResult> {
        if let Some(vd) = &self.vehicle_data {
            return Err(Error::Scenario {
                file: self.source.clone(),
                key: vd.key().into(),
                reason: "a vehicle given as data runs by Scenario::run_vehicle (its responses are its own, not the paper's)".into(),
                line: None,
            });
        }
        self.refuse_unused(super::Command::Run)?;
        self.check_budget()?;
        let model = self.model::<A>()?;
        let grid = self.grid();
        let resp: Vec<Response> = run_responses().into_iter().map(|r| r.0).collect();
        let spec = self.spectrum.as_dyn();
        let sweep = crate::coupled::sweep::psds(
            &model,
            spec.as_ref(),
            self.speed,
            &grid,
            &resp,
            parallel,
            progress,
        )?;
        let (integrals, more) = self.integrals(&model, parallel)?;
        let mut fallbacks = sweep.fallbacks;
        fallbacks.extend(more);
        let warnings = self.run_warnings(&integrals);
        Ok(RunResult {
            scenario: self.clone(),
            psds: sweep.psds,
            integrals,
            plan: sweep.plan,
            fallbacks,
            warnings,
        })
    }

    /// A run's σ and indices alone (the quadrature of [`Scenario::run`], serially; no PSDs on
    /// the output grid: `psds` is empty): a row of a sweep, which the keys were checked for
    /// when the sweep was built.
    ///
    /// # Errors
    /// As [`Scenario::run`].
    pub(crate) fn run_sigmas<A: Field>(&self) -> Result<RunResult> {
        self.check_budget()?;
        let model = self.model::<A>()?;
        let (integrals, fallbacks) = self.integrals(&model, false)?;
        let warnings = self.run_warnings(&integrals);
        Ok(RunResult {
            scenario: self.clone(),
            psds: Vec::new(),
            integrals,
            plan: model.plan(),
            fallbacks,
            warnings,
        })
    }

    /// The scenario's warnings, and one when the quadrature did not reach its tolerance.
    fn run_warnings(&self, integrals: &Integrals) -> Vec<String> {
        let mut warnings = self.warnings();
        if !integrals.converged {
            warnings.push(format!(
                "the sigma quadrature did not reach analysis.sigma_tolerance = {:e} within the work budget: the largest estimated relative error is {:.2e} (after {} solves), an estimate from panels that have not resolved every peak and not a bound (the actual error can be several times larger); raise sigma_tolerance or narrow the band",
                self.analysis.sigma_tolerance, integrals.max_relative_error, integrals.solves
            ));
        }
        warnings
    }

    /// The requests of a run's quadrature, in the order [`Integrals`] is filled: σ of every
    /// response, the extra bands, the 1/3-octave bands, ISO 2631-1.
    pub(crate) fn integral_requests(&self) -> Vec<Option<BandVariance>> {
        let a = &self.analysis;
        let (f0, f1) = (a.f_min_hz, a.f_max_hz);
        let clip = |r: Response, lo: f64, hi: f64| {
            let (lo, hi) = (lo.max(f0), hi.min(f1));
            (hi > lo).then(|| BandVariance::new(r, lo, hi))
        };
        let mut q: Vec<Option<BandVariance>> = run_responses()
            .into_iter()
            .map(|(r, _)| Some(BandVariance::new(r, f0, f1)))
            .collect();
        for &(lo, hi) in &a.bands {
            for r in BAND_RESPONSES {
                q.push(clip(r, lo, hi));
            }
        }
        for (_, lo, hi) in third_octave_span(f0, f1) {
            q.push(clip(Response::CAR_BODY_ACCELERATION, lo, hi));
        }
        q.push(Some(
            BandVariance::new(Response::CAR_BODY_ACCELERATION, f0, f1).weighted(Weight::Iso2631Wk),
        ));
        q
    }

    fn integrals<A: Field>(
        &self,
        model: &crate::coupled::CoupledModel<A>,
        parallel: bool,
    ) -> Result<(Integrals, Vec<crate::coupled::Fallback>)> {
        let req = self.integral_requests();
        let asked: Vec<BandVariance> = req.iter().flatten().copied().collect();
        let spec = self.spectrum.as_dyn();
        let v = crate::coupled::filon::variances_to(
            model,
            spec.as_ref(),
            self.speed,
            &asked,
            &self.quadrature_accuracy()?,
            parallel,
        )?;
        let relative = v.sigma_relative_errors();
        let max_relative_error = relative.iter().copied().fold(0.0, f64::max);
        let n = run_responses().len();
        let (converged, solves) = (v.converged, v.solves);
        // (σ, its estimated error) per request, in the order of `req`: the quadrature's
        // variance and its error `e` give σ = √x and an error of σ of `e / 2σ`; a request that
        // asked nothing (a band outside the analysis band) is (0, 0)
        let sigma_and_error = |x: f64, e: f64| {
            let sigma = x.max(0.0).sqrt();
            (sigma, if e == 0.0 { 0.0 } else { e / (2.0 * sigma) })
        };
        let mut asked_values = v.values.iter().zip(&v.errors);
        let mut all = req.iter().map(|r| match r {
            Some(_) => asked_values
                .next()
                .map_or((0.0, 0.0), |(&x, &e)| sigma_and_error(x, e)),
            None => (0.0, 0.0),
        });
        // the first n requests are the σ of every response, over the whole band (never clipped)
        let (std, std_error): (Vec<f64>, Vec<f64>) = all.by_ref().take(n).unzip();
        let (bands, bands_error): (Vec<[f64; 3]>, Vec<[f64; 3]>) = self
            .analysis
            .bands
            .iter()
            .map(|_| {
                let three: [(f64, f64); 3] =
                    std::array::from_fn(|_| all.next().unwrap_or((0.0, 0.0)));
                (three.map(|t| t.0), three.map(|t| t.1))
            })
            .unzip();
        let (f0, f1) = (self.analysis.f_min_hz, self.analysis.f_max_hz);
        let (third_octave, third_octave_error): (Vec<crate::indices::Band>, Vec<f64>) =
            third_octave_span(f0, f1)
                .into_iter()
                .map(|(c, lo, hi)| {
                    let (rms, err) = all.next().unwrap_or((0.0, 0.0));
                    (
                        crate::indices::Band {
                            centre_hz: c,
                            lower_hz: lo,
                            upper_hz: hi,
                            rms,
                        },
                        err,
                    )
                })
                .unzip();
        let (iso2631_wk_rms, iso2631_wk_rms_error) = all.next().unwrap_or((0.0, 0.0));
        Ok((
            Integrals {
                std,
                bands,
                bands_error,
                third_octave,
                third_octave_error,
                iso2631_wk_rms,
                iso2631_wk_rms_error,
                std_error,
                max_relative_error,
                converged,
                solves,
            },
            v.fallbacks,
        ))
    }
}

/// The most fallbacks `summary.json` lists one by one (it counts them all).
pub const MAX_LISTED_FALLBACKS: usize = 100;

/// The files `railvib run` writes ([`RunResult::write`]); the pictures only with the `plot`
/// feature.
pub const OUTPUT_FILES: &[&str] = &[
    "psd.csv",
    #[cfg(feature = "plot")]
    "car_body_acceleration.svg",
    #[cfg(feature = "plot")]
    "bogie1_acceleration.svg",
    #[cfg(feature = "plot")]
    "wheel1_force.svg",
    "summary.json",
];

/// The responses of the extra bands in `summary.json`.
const BAND_RESPONSES: [Response; 3] = [
    Response::CAR_BODY_ACCELERATION,
    Response::BOGIE1_ACCELERATION,
    Response::WheelForce(0),
];

/// The 1/3-octave bands a run integrates: centres from `min(f0, 0.5)` to `max(min(f1, 1000), 30)`
/// Hz (the summary's spectrum and Sperling's 0.5–30 Hz).
pub(crate) fn third_octave_span(f0: f64, f1: f64) -> Vec<(f64, f64, f64)> {
    crate::indices::third_octave_edges(f0.min(0.5), f1.clamp(30.0, 1000.0))
}

impl RunResult {
    /// σ of `response` over the analysis band, if the run computed it (every response of
    /// [`run_responses`]).
    pub fn sigma(&self, response: Response) -> Option<f64> {
        run_responses()
            .iter()
            .position(|r| r.0 == response)
            .map(|i| self.integrals.std[i])
    }

    /// Sperling's W_z of the car-body vertical acceleration (see [`crate::indices`]), on the
    /// 1/3-octave bands with centres in 0.5–30 Hz.
    pub fn sperling_wz(&self) -> f64 {
        crate::indices::sperling_from_bands(&self.sperling_bands(0.0))
    }

    /// The estimated error of [`sperling_wz`](Self::sperling_wz): W_z grows with every band's
    /// rms, so it is W_z of the bands raised by their estimated errors
    /// ([`Integrals::third_octave_error`]) less W_z.
    pub fn sperling_wz_error(&self) -> f64 {
        crate::indices::sperling_from_bands(&self.sperling_bands(1.0)) - self.sperling_wz()
    }

    /// The 1/3-octave bands of Sperling's W_z (centres in 0.5–30 Hz), each rms raised by
    /// `errors` times its estimated error.
    fn sperling_bands(&self, errors: f64) -> Vec<crate::indices::Band> {
        self.integrals
            .third_octave
            .iter()
            .zip(&self.integrals.third_octave_error)
            .filter(|(b, _)| b.centre_hz >= 0.5 * (1.0 - 1e-12) && b.centre_hz <= 30.0)
            .map(|(b, e)| crate::indices::Band {
                rms: b.rms + errors * e,
                ..*b
            })
            .collect()
    }

    /// ISO 2631-1 Wk-weighted RMS of the car-body vertical acceleration, m/s².
    pub fn iso2631_wk_rms(&self) -> f64 {
        self.integrals.iso2631_wk_rms
    }

    /// σ of every response over the analysis band.
    pub fn stds(&self) -> Vec<(&'static str, f64)> {
        run_responses()
            .iter()
            .zip(&self.integrals.std)
            .map(|(r, &s)| (r.1, s))
            .collect()
    }

    /// `summary.json`: σ (`"std"`, keys with units), indices, force statistics, bands,
    /// conventions, and the scenario as resolved.
    pub fn summary_json(&self) -> serde_json::Value {
        let std: serde_json::Map<String, serde_json::Value> = self
            .stds()
            .into_iter()
            .map(|(n, s)| (sigma_key(n), serde_json::json!(s)))
            .collect();
        let std_error: serde_json::Map<String, serde_json::Value> = run_responses()
            .iter()
            .zip(&self.integrals.std_error)
            .map(|(r, &e)| (sigma_key(r.1), serde_json::json!(e)))
            .collect();
        let p0 = self.scenario.vehicle.static_wheel_load();
        let forces: Vec<serde_json::Value> = (0..4)
            .map(|i| {
                let s = self.sigma(Response::WheelForce(i)).unwrap_or(f64::NAN);
                let f = crate::indices::force_stats(s, p0);
                serde_json::json!({
                    "wheel": i + 1, "std_n": f.std_n, "static_load_n": f.static_load_n,
                    "dynamic_load_coefficient": f.dynamic_load_coefficient, "max_3sigma_n": f.max_3sigma_n,
                    "total_rms_n": f.total_rms_n, "unloading_probability": f.unloading_probability,
                })
            })
            .collect();
        let bands: Vec<serde_json::Value> = self
            .scenario
            .analysis
            .bands
            .iter()
            .zip(self.integrals.bands.iter().zip(&self.integrals.bands_error))
            .map(|(&(lo, hi), (s, e))| {
                serde_json::json!({
                    "f_lo_hz": lo, "f_hi_hz": hi,
                    "car_body_acceleration_m_s2": s[0],
                    "bogie1_acceleration_m_s2": s[1],
                    "wheel1_force_n": s[2],
                    "error": {
                        "car_body_acceleration_m_s2": e[0],
                        "bogie1_acceleration_m_s2": e[1],
                        "wheel1_force_n": e[2],
                    },
                })
            })
            .collect();
        let (f0, f1) = (
            self.scenario.analysis.f_min_hz,
            self.scenario.analysis.f_max_hz.min(1000.0),
        );
        let third: Vec<serde_json::Value> = self
            .integrals
            .third_octave
            .iter()
            .zip(&self.integrals.third_octave_error)
            .filter(|(b, _)| b.centre_hz >= f0 && b.centre_hz <= f1)
            .map(|(b, e)| serde_json::json!({"centre_hz": b.centre_hz, "rms_m_s2": b.rms, "rms_error_m_s2": e}))
            .collect();
        serde_json::json!({
            "std": std,
            "std_error": std_error,
            "sigma_quadrature": {
                "tolerance": self.scenario.analysis.sigma_tolerance,
                "converged": self.integrals.converged,
                "max_relative_error": self.integrals.max_relative_error,
                "solves": self.integrals.solves,
                "error_estimate": "per sigma, the sum over the final panels of |whole-panel rule - two half-panel rules| of its variance, over 2 sigma; panels refined until it is within the tolerance",
            },
            "ride": {
                "sperling_wz_vertical": self.sperling_wz(),
                "sperling_wz_vertical_error": self.sperling_wz_error(),
                "iso2631_wk_weighted_rms_m_s2": self.iso2631_wk_rms(),
                "iso2631_wk_weighted_rms_error_m_s2": self.integrals.iso2631_wk_rms_error,
                "standards": "Sperling W_z on 1/3-octave bands 0.5-30 Hz (GB/T 5599 weighting); ISO 2631-1:1997 Wk",
            },
            "wheel_rail_forces": forces,
            "bands": bands,
            "car_body_third_octave": third,
            "conventions": {
                "psd": "one-sided; psd.csv per Hz, S(f) = 2 pi S(omega)",
                "std": "sigma^2 = integral of the PSD over [f_min_hz, f_max_hz] by Filon quadrature of PEM in lag-separated form; zero-mean, so RMS = sigma",
                "units": "SI; accelerations at body centres; wheel forces per wheel (half the wheelset's)",
                "track_damping": match self.scenario.track.damping {
                    crate::track::Damping::Hysteretic => "hysteretic e^{i nu} K".to_string(),
                    crate::track::Damping::Viscous => format!(
                        "viscous K cos nu + i omega K sin nu / omega_ref, f_ref = {} Hz",
                        self.scenario.track.damping_reference_hz
                    ),
                },
                "grid_points": self.psds[0].omega.len(),
                "quadrature_solves": self.integrals.solves,
            },
            "warnings": self.warnings,
            "solver": {
                "plan": self.plan.to_string(),
                "fallback_count": self.fallbacks.len(),
                "fallbacks": self.fallbacks.iter().take(MAX_LISTED_FALLBACKS).map(|f| serde_json::json!({"omega_rad_s": f.omega, "reason": f.reason})).collect::<Vec<_>>(),
            },
            "scenario": self.scenario.resolved_json(),
        })
    }

    /// Writes [`OUTPUT_FILES`] into `dir` (the folder is created): `summary.json`, `psd.csv`
    /// and the pictures. Every file is rendered in memory first, then all are written together
    /// ([`crate::study::write_files`]): all of them or, on any failure, none.
    ///
    /// # Errors
    /// [`Error::NoValues`] naming the response when a PSD has nothing to draw;
    /// [`Error::File`] naming the path that cannot be written.
    pub fn write(&self, dir: &Path) -> Result<()> {
        let summary =
            serde_json::to_string_pretty(&self.summary_json()).map_err(|e| Error::File {
                path: dir.join("summary.json"),
                action: "serialise",
                source: std::io::Error::other(e),
            })?;
        let f = self.psds[0].f_hz();
        let mut header = vec!["f_hz".to_string()];
        for ((_, name), p) in run_responses().iter().zip(&self.psds) {
            header.push(format!(
                "{name}_psd_{}",
                p.psd_unit(crate::stats::PsdBasis::PerHz)
            ));
        }
        let cols: Vec<Vec<f64>> = self.psds.iter().map(|p| p.per_hz()).collect();
        let h: Vec<&str> = header.iter().map(String::as_str).collect();
        let mut files: Vec<(String, String)> = vec![(
            "psd.csv".into(),
            crate::study::output::csv_columns(&h, &f, &cols),
        )];
        for (file, idx, title) in [
            (
                "car_body_acceleration.svg",
                0usize,
                "car-body vertical acceleration PSD",
            ),
            (
                "bogie1_acceleration.svg",
                2,
                "bogie-1 vertical acceleration PSD",
            ),
            (
                "wheel1_force.svg",
                10,
                "wheel-1 wheel-rail force PSD (per wheel)",
            ),
        ] {
            let svg = crate::study::output::render_psd_chart(title, &self.psds[idx])?;
            crate::study::output::push_chart(&mut files, file, svg);
        }
        files.push(("summary.json".into(), summary));
        crate::study::output::write_files(dir, &files)
    }
}
