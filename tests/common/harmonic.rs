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
