//! Frequency sweeps: PEM (eqs 9, 29) over a grid, serial or in parallel.
//!
//! The grid, the speed and the responses are validated once, when the sweep starts; the loop
//! over frequencies carries no validation, and each result is checked for finiteness before it
//! leaves. Every frequency is computed by the same code whether serial or parallel and results
//! are collected in order, so serial and parallel results are bit-identical. In parallel, the
//! calling thread and its helpers claim chunks of frequencies from one counter (as many threads
//! as rayon's `current_num_threads`: `RAYON_NUM_THREADS`, or the pool the call runs in).
//! Called from inside a rayon pool, the helpers are that pool's jobs; called from many threads of
//! your own that already keep every core busy, ask for the serial sweep (each parallel call
//! adds its helpers).
//! OpenBLAS's own threads fight these at such small sizes; call [`single_threaded_blas`] once
//! before a parallel sweep.

use super::{CoupledModel, Plan, Response, Transfer, OUTPUTS, WHEELS};
use crate::error::{Error, Result};
use crate::irregularity::IrregularitySpectrum;
use crate::pem::{auto_psd_row, pseudo_excitation_array};
use crate::scalar::{to_f64, Field};
use crate::stats::Psd;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::{Mutex, PoisonError};

/// A frequency that the planned kernel declined, solved by LAPACK instead.
#[derive(Debug, Clone, PartialEq)]
pub struct Fallback {
    /// Angular frequency, rad/s.
    pub omega: f64,
    /// Why the kernel declined it.
    pub reason: String,
}

/// The PSDs of a sweep, the plan that computed them and the frequencies that fell back.
#[derive(Debug, Clone)]
pub struct PsdSweep {
    /// One PSD per requested response, in the order asked (per rad/s; see [`Psd`]).
    pub psds: Vec<Psd>,
    /// The plan of the model.
    pub plan: Plan,
    /// The frequencies the planned kernel declined (solved by LAPACK), ascending.
    pub fallbacks: Vec<Fallback>,
}

/// Checks a frequency grid (Hz): finite, > 0 and strictly ascending.
pub(crate) fn check_grid(f_hz: &[f64]) -> Result<()> {
    for (k, &f) in f_hz.iter().enumerate() {
        if !(f.is_finite() && f > 0.0) || (k > 0 && f <= f_hz[k - 1]) {
            return Err(Error::InvalidParameter {
                name: "f_hz",
                value: f,
                allowed: "finite, > 0 and strictly ascending",
            });
        }
    }
    Ok(())
}

fn check_responses(responses: &[Response]) -> Result<()> {
    responses.iter().try_for_each(Response::validate)
}

/// The auto-PSDs (per rad/s) of every output row at `omega` for the pseudo excitation of
/// eq. 9, and the fallback reason if the kernel declined. No heap allocation on the planned
/// path.
fn auto_row<A: Field>(
    model: &CoupledModel<A>,
    omega: f64,
    lags: &[f64; WHEELS],
    s_tilde: f64,
) -> Result<([f64; OUTPUTS], Option<String>)> {
    let pseudo: [A; WHEELS] = pseudo_excitation_array(omega, lags, s_tilde);
    let (y, rail) = model.pseudo_response_unchecked(omega, &pseudo)?;
    let row: [f64; OUTPUTS] = std::array::from_fn(|r| to_f64::<A>(y[r].square()));
    if row.iter().all(|v| v.is_finite()) {
        Ok((row, rail.fallback))
    } else {
        Err(Error::NonFinite {
            what: "response PSD",
            omega,
        })
    }
}

/// Frequencies per task of a sweep (and per progress report): large enough that claiming a
/// task costs nothing against 128 solves of ~2 µs, small enough that two cores share a
/// 10 000-point sweep evenly.
const SWEEP_CHUNK: usize = 128;

fn omega_of(f: f64) -> f64 {
    2.0 * std::f64::consts::PI * f
}

impl<A: Field> CoupledModel<A> {
    /// One-sided PSDs of `responses` on the frequencies `f_hz` (Hz, > 0, ascending) at speed
    /// `speed` (m/s) under the irregularity `spectrum`, by PEM (eqs 9, 29).
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] for a bad speed, grid or response index; a numerical failure
    /// at the first frequency (in grid order) that fails.
    pub fn psd(
        &self,
        spectrum: &dyn IrregularitySpectrum,
        speed: f64,
        f_hz: &[f64],
        responses: &[Response],
    ) -> Result<PsdSweep> {
        psds(self, spectrum, speed, f_hz, responses, false, &|_, _| {})
    }

    /// One-sided PSDs (per rad/s) of every output row at the frequencies `f_hz` (Hz) under
    /// `spectrum` at `speed` (m/s), into `out[row][k]` (preallocated by the caller: `OUTPUTS`
    /// rows of `f_hz.len()`), as the rows' displacements, forces per wheelset and rail
    /// displacements (multiply by [`Response::psd_factor`] for velocities, accelerations and
    /// per-wheel forces). Returns the frequencies the kernel declined. On the planned path the
    /// loop makes no heap allocation.
    ///
    /// # Errors
    /// As [`psd`](Self::psd), and [`Error::InvalidInput`] naming `out` for a buffer of the
    /// wrong shape.
    pub fn psd_into(
        &self,
        spectrum: &dyn IrregularitySpectrum,
        speed: f64,
        f_hz: &[f64],
        out: &mut [Vec<f64>],
    ) -> Result<Vec<Fallback>> {
        crate::error::positive("speed", speed)?;
        check_grid(f_hz)?;
        if out.len() != OUTPUTS || out.iter().any(|o| o.len() != f_hz.len()) {
            return Err(Error::InvalidInput {
                name: "out",
                reason: format!(
                    "{} rows (must be {OUTPUTS} rows of {} values, one per frequency)",
                    out.len(),
                    f_hz.len()
                ),
            });
        }
        let lags = self.lags(speed);
        let mut fallbacks = Vec::new();
        for (k, &f) in f_hz.iter().enumerate() {
            let omega = omega_of(f);
            let (row, fb) = auto_row(self, omega, &lags, spectrum.temporal_psd(omega, speed))?;
            for (o, v) in out.iter_mut().zip(row) {
                o[k] = v;
            }
            if let Some(reason) = fb {
                fallbacks.push(Fallback { omega, reason });
            }
        }
        Ok(fallbacks)
    }
}

/// Transfer matrices of `model` on the frequencies `f_hz` (Hz, > 0, ascending), in order, in
/// parallel when `parallel`. `progress(done, total)` is called after each frequency. Each
/// [`Transfer`] says which solver computed it and whether the plan fell back.
///
/// # Errors
/// [`Error::InvalidParameter`] for a bad grid; the first failure in frequency order, as
/// [`CoupledModel::transfer`].
pub fn transfers<A: Field>(
    model: &CoupledModel<A>,
    f_hz: &[f64],
    parallel: bool,
    progress: &(dyn Fn(usize, usize) + Sync),
) -> Result<Vec<Transfer<A>>> {
    check_grid(f_hz)?;
    let done = AtomicUsize::new(0);
    let n = f_hz.len();
    let chunks: Vec<&[f64]> = f_hz.chunks(SWEEP_CHUNK).collect();
    let chunk = |k: usize| -> Result<Vec<Transfer<A>>> {
        chunks[k]
            .iter()
            .map(|&f| {
                let omega = omega_of(f);
                let t = model
                    .transfer_array_unchecked(omega)
                    .map(|(h, rail)| Transfer {
                        omega,
                        h: ndarray::Array2::from_shape_fn((OUTPUTS, WHEELS), |(r, c)| h[r][c]),
                        solver: rail.solver,
                        fallback: rail.fallback,
                    });
                progress(done.fetch_add(1, Ordering::Relaxed) + 1, n);
                t
            })
            .collect()
    };
    let parts = crate::parallel::try_map(chunks.len(), parallel, chunk)?;
    Ok(parts.into_iter().flatten().collect())
}

/// One-sided PSDs of `responses` on `f_hz` (Hz) for `model` at `speed` (m/s) under `spectrum`,
/// the whole per-frequency work (transfer and PEM) done in parallel when `parallel`. On the
/// planned path nothing is allocated per frequency but the output row. Bit-identical to serial.
///
/// # Errors
/// As [`CoupledModel::psd`].
pub fn psds<A: Field>(
    model: &CoupledModel<A>,
    spectrum: &dyn IrregularitySpectrum,
    speed: f64,
    f_hz: &[f64],
    responses: &[Response],
    parallel: bool,
    progress: &(dyn Fn(usize, usize) + Sync),
) -> Result<PsdSweep> {
    crate::error::positive("speed", speed)?;
    check_responses(responses)?;
    check_grid(f_hz)?;
    let lags = model.lags(speed);
    let done = AtomicUsize::new(0);
    let n = f_hz.len();
    // chunks of frequencies: one progress count (a shared atomic) per chunk, and each chunk
    // writes its PSDs, scaled, straight into its slice of every response's values, so that
    // nothing is copied after the parallel part
    let nr = responses.len();
    let mut values: Vec<Vec<f64>> = (0..nr).map(|_| vec![0.0; n]).collect();
    let mut slots: Vec<Vec<&mut [f64]>> = (0..n.div_ceil(SWEEP_CHUNK))
        .map(|_| Vec::with_capacity(nr))
        .collect();
    for v in values.iter_mut() {
        for (slot, part) in slots.iter_mut().zip(v.chunks_mut(SWEEP_CHUNK)) {
            slot.push(part);
        }
    }
    // each chunk's slot is locked once, by the thread that claimed the chunk (never contended)
    let slots: Vec<Mutex<Vec<&mut [f64]>>> = slots.into_iter().map(Mutex::new).collect();
    let chunks: Vec<&[f64]> = f_hz.chunks(SWEEP_CHUNK).collect();
    let chunk = |k: usize| -> Result<Vec<Fallback>> {
        let c = chunks[k];
        let mut out = slots[k].lock().unwrap_or_else(PoisonError::into_inner);
        let mut fbs = Vec::new();
        for (i, &f) in c.iter().enumerate() {
            let omega = omega_of(f);
            let (row, fb) = auto_row(model, omega, &lags, spectrum.temporal_psd(omega, speed))?;
            for (o, r) in out.iter_mut().zip(responses) {
                o[i] = row[r.row()] * r.psd_factor(omega);
            }
            if let Some(reason) = fb {
                fbs.push(Fallback { omega, reason });
            }
        }
        progress(done.fetch_add(c.len(), Ordering::Relaxed) + c.len(), n);
        Ok(fbs)
    };
    let fallbacks = crate::parallel::try_map(chunks.len(), parallel, chunk)?;
    drop(slots);
    let fallbacks = fallbacks.into_iter().flatten().collect();
    let omega: Vec<f64> = f_hz.iter().map(|&f| omega_of(f)).collect();
    let psds = responses
        .iter()
        .zip(values)
        .map(|(r, values)| Psd {
            name: r.name(),
            unit: r.unit().to_string(),
            omega: omega.clone(),
            values,
        })
        .collect();
    Ok(PsdSweep {
        psds,
        plan: model.plan(),
        fallbacks,
    })
}

/// Maps `f` over `items` in order, in parallel when `parallel`.
pub fn map<T: Sync, R: Send>(
    items: &[T],
    parallel: bool,
    f: impl Fn(&T) -> R + Sync + Send,
) -> Vec<R> {
    let all = crate::parallel::try_map(items.len(), parallel, |k| {
        Ok::<R, std::convert::Infallible>(f(&items[k]))
    });
    match all {
        Ok(v) => v,
        Err(never) => match never {},
    }
}

#[cfg(feature = "openblas-system")]
extern "C" {
    fn openblas_set_num_threads(n: std::os::raw::c_int);
}

/// Makes OpenBLAS single-threaded (with the `openblas-system` feature; a no-op otherwise), so
/// that the sweep's threads are the only ones.
pub fn single_threaded_blas() {
    #[cfg(feature = "openblas-system")]
    // SAFETY: a plain setter of OpenBLAS's thread count, safe to call at any time.
    unsafe {
        openblas_set_num_threads(1)
    }
}

/// PEM on precomputed transfer matrices (each response checked by [`Response::validate`]): the pseudo excitation
/// `r̃_j = e^{−iω t_j} √(S_r(ω/V)/V)` (eq. 9) applied to each [`Transfer`], auto-PSDs
/// `|H r̃|²` (eq. 29) scaled per [`Response::psd_factor`]. The transfers do not depend on speed,
/// so a speed sweep reuses them.
pub fn psd_from_transfers<A: Field>(
    transfers: &[Transfer<A>],
    lags: &[f64; WHEELS],
    spectrum: &dyn IrregularitySpectrum,
    speed: f64,
    responses: &[Response],
) -> Result<Vec<Psd>> {
    crate::error::positive("speed", speed)?;
    check_responses(responses)?;
    let omega: Vec<f64> = transfers.iter().map(|t| t.omega).collect();
    let mut values = vec![Vec::with_capacity(transfers.len()); responses.len()];
    for t in transfers {
        let s = spectrum.temporal_psd(t.omega, speed);
        let pseudo: [A; WHEELS] = pseudo_excitation_array(t.omega, lags, s);
        for (k, r) in responses.iter().enumerate() {
            values[k].push(auto_psd_row(t.h.row(r.row()), &pseudo) * r.psd_factor(t.omega));
        }
    }
    Ok(responses
        .iter()
        .zip(values)
        .map(|(r, v)| Psd {
            name: r.name(),
            unit: r.unit().to_string(),
            omega: omega.clone(),
            values: v,
        })
        .collect())
}
