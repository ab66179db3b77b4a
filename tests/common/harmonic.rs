//! The fixed-contact time domain driven harmonically under one wheelset, and the complex
//! amplitude of a recorded steady state: shared by the tests that compare the time domain's
//! steady state with a transfer function.
#![allow(dead_code)]

use railvib::c64;
use railvib::time::{newmark_step, FixedContact, NewmarkSystem, State};

/// Least-squares complex amplitude `Ŷ` of `y(t) ≈ Re(Ŷ e^{iωt})` over whole periods.
pub fn amplitude(y: &[(f64, f64)], w: f64) -> c64 {
    let (mut a, mut b) = (0.0, 0.0);
    for &(t, v) in y {
        a += v * (w * t).cos();
        b += v * (w * t).sin();
    }
    let n = y.len() as f64;
    c64::new(2.0 * a / n, -2.0 * b / n)
}

/// Steps `sys` from rest `steps` times with `r_j(t_n) = sin ω t_n` under wheelset `j` (the
/// others zero) and records, after step `settle`, the time and six outputs: the car-body and
/// bogie-1 accelerations and the four wheelset forces.
pub fn drive(
    sys: &FixedContact,
    w: f64,
    j: usize,
    steps: usize,
    settle: usize,
) -> Vec<(f64, [f64; 6])> {
    let h = sys.time_step();
    let mut st = State::rest(sys.len());
    let mut hist = Vec::with_capacity(steps.saturating_sub(settle));
    for n in 1..=steps {
        let t = n as f64 * h;
        let mut r = [0.0; 4];
        r[j] = (w * t).sin();
        newmark_step(sys, &mut st, &sys.load(&r));
        if n > settle {
            let o = sys.responses(&st, &r);
            let fw = o.wheelset_force;
            hist.push((
                t,
                [
                    o.vehicle_acceleration[0],
                    o.vehicle_acceleration[2],
                    fw[0],
                    fw[1],
                    fw[2],
                    fw[3],
                ],
            ));
        }
    }
    hist
}

/// The mean square of each of `responses` on a profile periodic over `t_total` s, written out
/// from PEM's PSDs (`CoupledModel::psd`) at the profile's lines `k / t_total` Hz, each weighted
/// by the fraction of `[k ± ½] / t_total` inside `band` (Hz): the midpoint rule of PEM's
/// integral that a Monte Carlo run of that length samples.
pub fn line_mean_squares(
    model: &railvib::coupled::CoupledModel<c64>,
    spectrum: &dyn railvib::irregularity::IrregularitySpectrum,
    speed: f64,
    band: (f64, f64),
    t_total: f64,
    responses: &[railvib::coupled::Response],
) -> Vec<f64> {
    let df = 1.0 / t_total;
    let (mut fl, mut wl) = (Vec::new(), Vec::new());
    let mut k = 1.0;
    while (k - 0.5) * df < band.1 {
        let (lo, hi) = (((k - 0.5) * df).max(band.0), ((k + 0.5) * df).min(band.1));
        if hi > lo {
            fl.push(k * df);
            wl.push((hi - lo) / df);
        }
        k += 1.0;
    }
    let d = model.psd(spectrum, speed, &fl, responses).unwrap();
    d.psds
        .iter()
        .map(|p| {
            p.values
                .iter()
                .zip(&wl)
                .map(|(v, w)| v * w * 2.0 * std::f64::consts::PI * df)
                .sum()
        })
        .collect()
}
