//! Monte Carlo runs of a [`CoupledSimulation`]: samples of the irregularity, each stepped
//! from rest, with every series' mean square, Welch PSD and first record accumulated as the
//! sample is stepped. One engine ([`MonteCarlo::run_outputs`]) for any vehicle's series (its
//! named outputs and its `W` contact forces); [`MonteCarlo::run`] is the paper's seven
//! ([`SIMULATED`]) through it.

use super::{running, CoupledSimulation, Responses};
use crate::error::{Error, Result};

/// The Welch segment of a record of `n` steps of `h` s: the largest power of two of steps up to
/// 4 s and up to the record (at least 8).
fn segment_points(n: usize, h: f64) -> usize {
    let cap = ((4.0 / h) as usize).min(n).max(8);
    1usize << (usize::BITS - 1 - cap.leading_zeros())
}

/// The responses a simulation of the paper's vehicle reports, in the order of [`SIMULATED`]'s
/// names: car-body, bogie-1 and bogie-2 accelerations (m/s²), then the four wheel–rail forces
/// per wheel (N, half the wheelset's), as `summary.json`'s `"std"` keys.
pub const SIMULATED: [&str; 7] = [
    "car_body_acceleration_m_s2",
    "bogie1_acceleration_m_s2",
    "bogie2_acceleration_m_s2",
    "wheel1_force_n",
    "wheel2_force_n",
    "wheel3_force_n",
    "wheel4_force_n",
];

/// The frequency-domain responses matching [`SIMULATED`].
pub const SIMULATED_RESPONSES: [crate::coupled::Response; 7] = [
    crate::coupled::Response::Acceleration(0),
    crate::coupled::Response::Acceleration(2),
    crate::coupled::Response::Acceleration(4),
    crate::coupled::Response::WheelForce(0),
    crate::coupled::Response::WheelForce(1),
    crate::coupled::Response::WheelForce(2),
    crate::coupled::Response::WheelForce(3),
];

/// [`SIMULATED`]'s values in the paper's responses.
fn paper_series(o: &Responses, y: &mut [f64]) {
    y[0] = o.vehicle_acceleration[0];
    y[1] = o.vehicle_acceleration[2];
    y[2] = o.vehicle_acceleration[4];
    for i in 0..4 {
        y[3 + i] = 0.5 * o.wheelset_force[i];
    }
}

/// A vehicle's series in its responses: its named outputs, then its contact forces.
fn output_series(o: &Responses, y: &mut [f64]) {
    let q = o.outputs.len();
    y[..q].copy_from_slice(&o.outputs);
    y[q..].copy_from_slice(&o.wheelset_force);
}

/// What a Monte Carlo run of the fixed-contact system is.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MonteCarlo {
    /// The frequency band, Hz: the profile holds the wavelengths `V/f_hi … V/f_lo`, so that the
    /// simulated responses cover the band PEM integrates.
    pub band_hz: (f64, f64),
    /// Recorded duration of each sample, s.
    pub duration_s: f64,
    /// Simulated time discarded before recording (the transient from rest), s.
    pub warm_up_s: f64,
    /// Number of samples.
    pub samples: u64,
    /// Seed of the profiles' phases.
    pub seed: u64,
}

/// The most rows of [`MonteCarloResult::first`]: a longer record keeps every `k`-th step
/// (`time_history.csv` writes them, about 9 MB).
pub const MAX_RECORD_ROWS: usize = 50_000;

/// One sample's statistics: mean squares, steps without contact per contact, the record
/// (first sample only, at most [`MAX_RECORD_ROWS`] rows) and Welch's estimate, each
/// accumulated as the sample is stepped (nothing per step is held but the sample's profile).
struct SampleStats {
    mean_square: Vec<f64>,
    lost: Vec<usize>,
    record: Vec<(f64, Vec<f64>)>,
    welch: Vec<Vec<f64>>,
}

/// The statistics of a Monte Carlo run of the paper's vehicle ([`MonteCarlo::run`]).
#[derive(Debug, Clone, PartialEq)]
pub struct MonteCarloResult {
    /// σ of each response of [`SIMULATED`], the root of the mean over samples of each sample's
    /// mean square.
    pub std: [f64; 7],
    /// Standard error of each σ, from the spread of the samples' mean squares
    /// (`SE(σ) = SE(σ²) / 2σ`).
    pub std_standard_error: [f64; 7],
    /// Fraction of recorded steps in which each wheel's total force `P_0 + f` is negative
    /// (linear contact: the wheel would leave the rail).
    pub loss_of_contact_fraction: [f64; 4],
    /// The first sample's record: time (s) and the responses of [`SIMULATED`], at most
    /// [`MAX_RECORD_ROWS`] rows: every `k`-th recorded step from the first, `k` the number of
    /// recorded steps divided by [`MAX_RECORD_ROWS`], rounded up (every step of a record up to
    /// that length).
    pub first: Vec<(f64, [f64; 7])>,
    /// The angular frequencies (rad/s) of the Welch estimates.
    pub psd_omega: Vec<f64>,
    /// Per sample, Welch's estimate of each response's one-sided PSD (per rad/s) on
    /// [`psd_omega`](Self::psd_omega): Hann segments of the largest power of two of steps up to
    /// 4 s, 50 % overlap.
    pub psd_samples: Vec<Vec<[f64; 7]>>,
}

impl MonteCarloResult {
    /// The ensemble's Welch estimate: the mean over samples of [`psd_samples`](Self::psd_samples).
    pub fn psd_mean(&self) -> Vec<[f64; 7]> {
        let m = self.psd_samples.len().max(1) as f64;
        (0..self.psd_omega.len())
            .map(|j| {
                std::array::from_fn(|k| self.psd_samples.iter().map(|p| p[j][k]).sum::<f64>() / m)
            })
            .collect()
    }

    /// The paper's seven series of a run of the engine.
    fn from_series(s: SeriesResult) -> Self {
        let arr7 = |v: &[f64]| -> [f64; 7] { std::array::from_fn(|k| v[k]) };
        Self {
            std: arr7(&s.std),
            std_standard_error: arr7(&s.std_standard_error),
            loss_of_contact_fraction: std::array::from_fn(|i| s.loss_of_contact_fraction[i]),
            first: s.first.iter().map(|(t, y)| (*t, arr7(y))).collect(),
            psd_omega: s.psd_omega,
            psd_samples: s
                .psd_samples
                .iter()
                .map(|p| p.iter().map(|y| arr7(y)).collect())
                .collect(),
        }
    }
}

/// The statistics of a Monte Carlo run of any vehicle ([`MonteCarlo::run_outputs`]): per
/// series, in the order of [`names`](Self::names) (the vehicle's named outputs, then its `W`
/// contact forces).
#[derive(Debug, Clone, PartialEq)]
pub struct SeriesResult {
    /// The series' names: the vehicle's outputs ([`crate::vehicle::Output::name`]), then
    /// `contact j force` (N, compression positive), j from 1.
    pub names: Vec<String>,
    /// σ of each series (in its unit), the root of the mean over samples of each sample's
    /// mean square.
    pub std: Vec<f64>,
    /// Standard error of each σ, from the spread of the samples' mean squares
    /// (`SE(σ) = SE(σ²) / 2σ`).
    pub std_standard_error: Vec<f64>,
    /// Fraction of recorded steps in which each contact was lost (linear: its total force
    /// `P_j + f_j` negative; Hertz: zero), per contact.
    pub loss_of_contact_fraction: Vec<f64>,
    /// The first sample's record: time (s) and every series, at most [`MAX_RECORD_ROWS`] rows
    /// (as [`MonteCarloResult::first`]).
    pub first: Vec<(f64, Vec<f64>)>,
    /// The angular frequencies (rad/s) of the Welch estimates.
    pub psd_omega: Vec<f64>,
    /// Per sample, per frequency of [`psd_omega`](Self::psd_omega), Welch's estimate of each
    /// series' one-sided PSD (unit² per rad/s), as [`MonteCarloResult::psd_samples`].
    pub psd_samples: Vec<Vec<Vec<f64>>>,
}

impl MonteCarlo {
    /// The steps simulated per sample and the first recorded one, at time step `h` (s).
    pub fn steps(&self, h: f64) -> (usize, usize) {
        let steps = ((self.warm_up_s + self.duration_s) / h).ceil() as usize;
        let warm = (self.warm_up_s / h).round() as usize;
        (steps, warm)
    }

    /// The profile of every sample at time step `h` (s) and speed `speed` (m/s): under
    /// contact 1 at `x = V t`, one point per step, periodic over the simulated length (so its
    /// lines are `1 / (steps h)` apart in frequency), with the wavelengths `V/f_hi … V/f_lo`;
    /// contact `j` meets it `d_j` later.
    pub fn profile_spec(&self, h: f64, speed: f64) -> crate::profile::ProfileSpec {
        let (steps, _) = self.steps(h);
        crate::profile::ProfileSpec {
            length: steps as f64 * speed * h,
            spacing: speed * h,
            wavelength_min: speed / self.band_hz.1,
            wavelength_max: (speed / self.band_hz.0).min(steps as f64 * speed * h),
        }
    }

    /// Runs the samples of the paper's system `sys` (fixed or moving contact, built from
    /// [`crate::vehicle::VehicleParams`]) under `spectrum` (in parallel when `parallel`;
    /// bit-identical to serial); `progress(done, total)` after each sample. The series are
    /// [`SIMULATED`]'s; [`run_outputs`](Self::run_outputs) runs any vehicle's.
    ///
    /// # Errors
    /// [`Error::InvalidInput`] naming `vehicle` for a system not built from the paper's
    /// parameters; as [`run_outputs`](Self::run_outputs).
    pub fn run(
        &self,
        sys: &dyn CoupledSimulation,
        spectrum: &dyn crate::irregularity::IrregularitySpectrum,
        parallel: bool,
        progress: &(dyn Fn(usize, usize) + Sync),
    ) -> Result<MonteCarloResult> {
        if !sys.is_paper_vehicle() {
            return Err(Error::InvalidInput {
                name: "vehicle",
                reason: "MonteCarlo::run reports the paper's seven responses (SIMULATED) of a \
                         system built from VehicleParams; MonteCarlo::run_outputs runs any \
                         vehicle's outputs and contact forces"
                    .into(),
            });
        }
        let names = SIMULATED.iter().map(|s| s.to_string()).collect();
        let s = self.run_series(sys, spectrum, parallel, progress, names, &paper_series)?;
        Ok(MonteCarloResult::from_series(s))
    }

    /// Runs the samples of `sys` (any vehicle, fixed or moving contact, linear or Hertz) under
    /// `spectrum` (in parallel when `parallel`; bit-identical to serial); `progress(done,
    /// total)` after each sample. The series are the vehicle's named outputs, then its `W`
    /// contact forces ([`SeriesResult::names`]).
    ///
    /// # Errors
    /// As [`crate::profile::sample_shifted`]; [`Error::InvalidParameter`] for a bad band,
    /// duration, warm-up or sample count; [`Error::NonFinite`] if the response overflows.
    pub fn run_outputs(
        &self,
        sys: &dyn CoupledSimulation,
        spectrum: &dyn crate::irregularity::IrregularitySpectrum,
        parallel: bool,
        progress: &(dyn Fn(usize, usize) + Sync),
    ) -> Result<SeriesResult> {
        let names = sys.series_names();
        self.run_series(sys, spectrum, parallel, progress, names, &output_series)
    }

    /// The parameters' checks.
    fn check(&self) -> Result<usize> {
        crate::error::positive("duration_s", self.duration_s)?;
        crate::error::non_negative("warm_up_s", self.warm_up_s)?;
        crate::error::positive("f_min_hz", self.band_hz.0)?;
        if !(self.band_hz.1.is_finite() && self.band_hz.1 > self.band_hz.0) {
            return Err(Error::InvalidParameter {
                name: "f_max_hz",
                value: self.band_hz.1,
                allowed: "finite and > f_min_hz",
            });
        }
        if self.samples == 0 {
            return Err(Error::InvalidParameter {
                name: "samples",
                value: 0.0,
                allowed: "at least 1",
            });
        }
        usize::try_from(self.samples).map_err(|_| Error::InvalidParameter {
            name: "samples",
            value: self.samples as f64,
            allowed: "at most usize::MAX",
        })
    }

    /// The engine: the series `names.len()` values that `pick` writes from each step's
    /// responses.
    fn run_series(
        &self,
        sys: &dyn CoupledSimulation,
        spectrum: &dyn crate::irregularity::IrregularitySpectrum,
        parallel: bool,
        progress: &(dyn Fn(usize, usize) + Sync),
        names: Vec<String>,
        pick: &(dyn Fn(&Responses, &mut [f64]) + Sync),
    ) -> Result<SeriesResult> {
        let samples = self.check()?;
        let (q, w) = (names.len(), sys.lags().len());
        let (h, speed) = (sys.time_step(), sys.speed());
        let (steps, warm) = self.steps(h);
        let spec = self.profile_spec(h, speed);
        let shifts: Vec<f64> = sys.lags().iter().map(|t| t * speed).collect();
        let done = std::sync::atomic::AtomicUsize::new(0);
        let recorded = steps - warm;
        let seg = segment_points(recorded, h);
        // the first sample's record: every k-th recorded step, at most MAX_RECORD_ROWS rows
        let every = recorded.div_ceil(MAX_RECORD_ROWS).max(1);
        let one = |index: u64| -> Result<SampleStats> {
            let r = crate::profile::sample_shifted(spectrum, &spec, self.seed, index, &shifts)?;
            let mut sq = vec![0.0; q];
            let mut lost = vec![0usize; w];
            let mut rec = Vec::new();
            let mut welch = running::RunningWelch::new(seg, recorded, q)?;
            let mut y = vec![0.0; q];
            sys.simulate(&r, steps, &mut |n, o| {
                if n >= warm {
                    pick(o, &mut y);
                    for (s, v) in sq.iter_mut().zip(&y) {
                        *s += v * v;
                    }
                    for (l, &gone) in lost.iter_mut().zip(&o.contact_lost) {
                        if gone {
                            *l += 1;
                        }
                    }
                    if index == 0 && (n - warm).is_multiple_of(every) {
                        rec.push(((n + 1) as f64 * h, y.clone()));
                    }
                    welch.push(&y);
                }
            })?;
            drop(r);
            let m = recorded as f64;
            let welch = welch.finish(h);
            progress(
                done.fetch_add(1, std::sync::atomic::Ordering::Relaxed) + 1,
                samples,
            );
            Ok(SampleStats {
                mean_square: sq.iter().map(|s| s / m).collect(),
                lost,
                record: rec,
                welch,
            })
        };
        let per: Vec<SampleStats> = crate::parallel::try_map(samples, parallel, |i| one(i as u64))?;
        let m = self.samples as f64;
        let mut std = vec![0.0; q];
        let mut se = vec![0.0; q];
        for k in 0..q {
            let mean = per.iter().map(|p| p.mean_square[k]).sum::<f64>() / m;
            let var = if self.samples > 1 {
                per.iter()
                    .map(|p| (p.mean_square[k] - mean).powi(2))
                    .sum::<f64>()
                    / (m - 1.0)
            } else {
                0.0
            };
            std[k] = mean.sqrt();
            se[k] = (var / m).sqrt() / (2.0 * std[k]).max(f64::MIN_POSITIVE);
        }
        let all_recorded = recorded as f64 * m;
        let loss_of_contact_fraction = (0..w)
            .map(|i| per.iter().map(|p| p.lost[i]).sum::<usize>() as f64 / all_recorded)
            .collect();
        let psd_omega: Vec<f64> = (1..seg.div_ceil(2))
            .map(|j| j as f64 * 2.0 * std::f64::consts::PI / (seg as f64 * h))
            .collect();
        let mut per = per.into_iter();
        let head = per.next();
        let mut psd_samples = Vec::with_capacity(samples);
        let first = head.map(|p| {
            psd_samples.push(p.welch);
            p.record
        });
        psd_samples.extend(per.map(|p| p.welch));
        Ok(SeriesResult {
            names,
            std,
            std_standard_error: se,
            loss_of_contact_fraction,
            first: first.unwrap_or_default(),
            psd_omega,
            psd_samples,
        })
    }
}
