//! Parallel sweeps over frequencies and over cases (rayon), explicit and optional.
//!
//! Every frequency (or case) is computed by the same code whether serial or parallel, and
//! results are collected in order, so serial and parallel results are bit-identical (the test
//! `parallel_is_bit_identical` checks it). OpenBLAS's own threads fight rayon's at these small
//! sizes; call [`single_threaded_blas`] once before a parallel sweep.

use crate::coupled::{CoupledModel, Transfer};
use crate::error::Result;
use crate::scalar::Field;
use rayon::prelude::*;
use std::sync::atomic::{AtomicUsize, Ordering};

/// Transfer matrices of `model` on the frequencies `f_hz` (Hz), in order, in parallel when
/// `parallel`. `progress(done, total)` is called after each frequency. On the symplectic track
/// with a two-dof interface (every [`crate::track`] cell) this uses the allocation-free fast path
/// of [`crate::fast`], which falls back to the general path where it declines.
///
/// # Errors
/// The first failure in frequency order, as [`CoupledModel::transfer`].
pub fn transfers<A: Field>(
    model: &CoupledModel<A>,
    f_hz: &[f64],
    parallel: bool,
    progress: &(dyn Fn(usize, usize) + Sync),
) -> Result<Vec<Transfer<A>>> {
    let done = AtomicUsize::new(0);
    let n = f_hz.len();
    let fast = crate::fast::FastCoupled::new(model).ok();
    let one = |f: &f64| {
        let omega = 2.0 * std::f64::consts::PI * f;
        let t = match &fast {
            Some(fc) => fc.transfer_or_general(omega),
            None => model.transfer(omega),
        };
        progress(done.fetch_add(1, Ordering::Relaxed) + 1, n);
        t
    };
    if parallel {
        f_hz.par_iter().map(one).collect()
    } else {
        f_hz.iter().map(one).collect()
    }
}

/// Maps `f` over `items` in order, in parallel when `parallel`.
pub fn map<T: Sync, R: Send>(
    items: &[T],
    parallel: bool,
    f: impl Fn(&T) -> R + Sync + Send,
) -> Vec<R> {
    if parallel {
        items.par_iter().map(f).collect()
    } else {
        items.iter().map(f).collect()
    }
}

#[cfg(feature = "openblas-system")]
extern "C" {
    fn openblas_set_num_threads(n: std::os::raw::c_int);
}

/// Makes OpenBLAS single-threaded (with the `openblas-system` feature; a no-op otherwise), so
/// that rayon's threads are the only ones.
pub fn single_threaded_blas() {
    #[cfg(feature = "openblas-system")]
    // SAFETY: a plain setter of OpenBLAS's thread count, safe to call at any time.
    unsafe {
        openblas_set_num_threads(1)
    }
}

/// One-sided PSDs of `responses` on `f_hz` (Hz) for `model` at `speed` (m/s) under `spectrum`,
/// the whole per-frequency work (transfer and PEM) done in parallel when `parallel`. On the
/// fast path nothing is allocated per frequency but the output row. Bit-identical to serial.
///
/// # Errors
/// The first failure in frequency order, as [`CoupledModel::transfer`].
pub fn psds<A: Field>(
    model: &CoupledModel<A>,
    spectrum: &dyn crate::irregularity::IrregularitySpectrum,
    speed: f64,
    f_hz: &[f64],
    responses: &[crate::coupled::Response],
    parallel: bool,
    progress: &(dyn Fn(usize, usize) + Sync),
) -> Result<Vec<crate::stats::Psd>> {
    crate::error::positive("speed", speed)?;
    for r in responses {
        r.validate()?;
    }
    for (k, &f) in f_hz.iter().enumerate() {
        if !(f.is_finite() && f > 0.0) || (k > 0 && f <= f_hz[k - 1]) {
            return Err(crate::Error::InvalidParameter {
                name: "f_hz",
                value: f,
                allowed: "finite, > 0 and strictly ascending",
            });
        }
    }
    let fast = crate::fast::FastCoupled::new(model).ok();
    let lags = model.lags(speed);
    let done = AtomicUsize::new(0);
    let n = f_hz.len();
    let one = |f: &f64| -> Result<[f64; crate::coupled::OUTPUTS]> {
        let omega = 2.0 * std::f64::consts::PI * f;
        let s = spectrum.temporal_psd(omega, speed);
        let mut row = [0.0; crate::coupled::OUTPUTS];
        let fast_ok = fast
            .as_ref()
            .is_some_and(|fc| fc.auto_psd_into(omega, &lags, s, &mut row).is_ok());
        if !fast_ok {
            let t = model.transfer(omega)?;
            let pseudo =
                crate::pem::pseudo_excitation::<A>(omega, &lags, &[1.0; crate::coupled::WHEELS], s);
            for (r, v) in row.iter_mut().enumerate() {
                *v = crate::scalar::to_f64::<A>(t.h.row(r).dot(&pseudo).square());
            }
        }
        progress(done.fetch_add(1, Ordering::Relaxed) + 1, n);
        if row.iter().all(|v| v.is_finite()) {
            Ok(row)
        } else {
            Err(crate::Error::NonFinite {
                what: "response PSD",
                omega,
            })
        }
    };
    let rows: Vec<[f64; crate::coupled::OUTPUTS]> = if parallel {
        f_hz.par_iter().map(one).collect::<Result<_>>()?
    } else {
        f_hz.iter().map(one).collect::<Result<_>>()?
    };
    let omega: Vec<f64> = f_hz
        .iter()
        .map(|f| 2.0 * std::f64::consts::PI * f)
        .collect();
    Ok(responses
        .iter()
        .map(|r| crate::stats::Psd {
            name: r.name(),
            unit: r.unit().to_string(),
            omega: omega.clone(),
            values: rows
                .iter()
                .zip(&omega)
                .map(|(row, &w)| row[r.row()] * r.psd_factor(w))
                .collect(),
        })
        .collect())
}
