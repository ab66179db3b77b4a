//! Running a scenario: the PSDs of every response on the scenario's grid, their σ, ride
//! indices and force statistics, and the files a run writes (`summary.json`, `psd.csv`, SVG).

use super::scenario::Scenario;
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

/// The result of running a scenario: the PSDs of [`run_responses`] on the scenario's grid.
#[derive(Debug, Clone)]
pub struct RunResult {
    /// The scenario.
    pub scenario: Scenario,
    /// PSDs, in the order of [`run_responses`].
    pub psds: Vec<Psd>,
    /// The plan that solved the rail, and why it was chosen.
    pub plan: crate::coupled::Plan,
    /// Frequencies the planned kernel declined (solved by LAPACK), with the reason.
    pub fallbacks: Vec<crate::coupled::Fallback>,
}

impl Scenario {
    /// Runs the scenario: transfers on the grid (in parallel when `parallel`), then PEM.
    ///
    /// # Errors
    /// Any numerical failure, naming the frequency.
    pub fn run<A: Field>(
        &self,
        parallel: bool,
        progress: &(dyn Fn(usize, usize) + Sync),
    ) -> Result<RunResult> {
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
        Ok(RunResult {
            scenario: self.clone(),
            psds: sweep.psds,
            plan: sweep.plan,
            fallbacks: sweep.fallbacks,
        })
    }
}

impl RunResult {
    fn psd(&self, name: &str) -> &Psd {
        let i = run_responses()
            .iter()
            .position(|r| r.1 == name)
            .expect("known response");
        &self.psds[i]
    }

    /// σ of `response` over the analysis band, if the run computed it (every response of
    /// [`run_responses`]).
    pub fn sigma(&self, response: Response) -> Option<f64> {
        let a = &self.scenario.analysis;
        run_responses()
            .iter()
            .position(|r| r.0 == response)
            .map(|i| self.psds[i].std_band(a.f_min_hz, a.f_max_hz))
    }

    /// Sperling's W_z of the car-body vertical acceleration (see [`crate::indices`]).
    pub fn sperling_wz(&self) -> f64 {
        crate::indices::sperling_index(self.psd("car_body_acceleration"))
    }

    /// ISO 2631-1 Wk-weighted RMS of the car-body vertical acceleration, m/s².
    pub fn iso2631_wk_rms(&self) -> f64 {
        crate::indices::iso2631_weighted_rms(self.psd("car_body_acceleration"))
    }

    /// σ of every response over the analysis band.
    pub fn stds(&self) -> Vec<(&'static str, f64)> {
        let (lo, hi) = (
            self.scenario.analysis.f_min_hz,
            self.scenario.analysis.f_max_hz,
        );
        run_responses()
            .iter()
            .zip(&self.psds)
            .map(|(r, p)| (r.1, p.std_band(lo, hi)))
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
        let body = self.psd("car_body_acceleration");
        let p0 = self.scenario.vehicle.static_wheel_load();
        let forces: Vec<serde_json::Value> = (1..=4)
            .map(|i| {
                let s = self.psd(&format!("wheel{i}_force")).std_band(self.scenario.analysis.f_min_hz, self.scenario.analysis.f_max_hz);
                let f = crate::indices::force_stats(s, p0);
                serde_json::json!({
                    "wheel": i, "std_n": f.std_n, "static_load_n": f.static_load_n,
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
            .map(|&(lo, hi)| {
                serde_json::json!({
                    "f_lo_hz": lo, "f_hi_hz": hi,
                    "car_body_acceleration_m_s2": body.std_band(lo, hi),
                    "bogie1_acceleration_m_s2": self.psd("bogie1_acceleration").std_band(lo, hi),
                    "wheel1_force_n": self.psd("wheel1_force").std_band(lo, hi),
                })
            })
            .collect();
        let third: Vec<serde_json::Value> = crate::indices::third_octave_bands(
            body,
            self.scenario.analysis.f_min_hz,
            self.scenario.analysis.f_max_hz.min(1000.0),
        )
        .iter()
        .map(|b| serde_json::json!({"centre_hz": b.centre_hz, "rms_m_s2": b.rms}))
        .collect();
        serde_json::json!({
            "std": std,
            "ride": {
                "sperling_wz_vertical": crate::indices::sperling_index(body),
                "iso2631_wk_weighted_rms_m_s2": crate::indices::iso2631_weighted_rms(body),
                "standards": "Sperling W_z on 1/3-octave bands 0.5-30 Hz (GB/T 5599 weighting); ISO 2631-1:1997 Wk",
            },
            "wheel_rail_forces": forces,
            "bands": bands,
            "car_body_third_octave": third,
            "conventions": {
                "psd": "one-sided; psd.csv per Hz, S(f) = 2 pi S(omega)",
                "std": "sigma^2 = integral of the PSD over [f_min_hz, f_max_hz]; zero-mean, so RMS = sigma",
                "units": "SI; accelerations at body centres; wheel forces per wheel (half the wheelset's)",
                "track_damping": "hysteretic e^{i nu} K",
                "grid_points": self.psds[0].omega.len(),
            },
            "solver": {
                "plan": self.plan.to_string(),
                "fallbacks": self.fallbacks.iter().map(|f| serde_json::json!({"omega_rad_s": f.omega, "reason": f.reason})).collect::<Vec<_>>(),
            },
            "scenario": self.scenario.resolved_json(),
        })
    }

    /// Writes `summary.json`, `psd.csv` and the pictures into `dir` (the folder is created).
    /// Every file is rendered in memory first and then written atomically, so a failure leaves no
    /// partial file.
    ///
    /// # Errors
    /// [`Error::Io`] when a file cannot be rendered or written.
    pub fn write(&self, dir: &Path) -> Result<()> {
        let summary = serde_json::to_string_pretty(&self.summary_json())
            .map_err(|e| Error::Io(std::io::Error::other(e)))?;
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
        let mut files: Vec<(&str, String)> =
            vec![("psd.csv", crate::study::output::csv_columns(&h, &f, &cols))];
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
            if let Some(svg) = crate::study::output::render_psd_chart(title, &self.psds[idx])? {
                files.push((file, svg));
            }
        }
        files.push(("summary.json", summary));
        for (name, body) in files {
            crate::study::output::write_atomic(&dir.join(name), body.as_bytes())?;
        }
        Ok(())
    }
}
