//! An independent oracle of Hertz contact ([`ContactSystem`] with `ContactLaw::Hertz`): this
//! file's own adaptive Runge–Kutta integrator (Dormand–Prince 5(4), error-per-step control)
//! with event location (the instants a wheel leaves and lands on the rail, found by bisection on
//! the step length, the integration restarted at each), integrating the equations written out
//! here from the paper's physics — nothing of `railvib`'s time, vehicle or track modules on the
//! oracle's side.
//!
//! # The system
//! `railvib`'s time domain always couples the vehicle to a finite FEM track; the closest simple
//! system it can represent is the paper's vehicle on the paper's track with every track
//! stiffness (railpad, ballast, subgrade, rail bending) × 1e8: the track's compliance at a wheel
//! is then ~1e-7 of the Hertz spring's, a rigid rail to that order. The oracle integrates the
//! vehicle on a rigid rail: the 10 dofs about the static equilibrium (the independent assembly
//! of `common::independent`),
//! ```text
//!   M ü + C u̇ + K u = E λ,   λ_i = 2 ((δ_s + r_i − u_wi)₊ / G)^{3/2} − 2 P_0,
//! ```
//! per wheelset two wheels with Hertz's `f = (δ/G)^{3/2}`, `δ_s = G P_0^{2/3}` the static
//! compression, no force (not a negative one) when the compression `δ_s + r_i − u_wi` is
//! negative. The irregularity is a cosine dip of depth `A` and duration `T` under wheelset 1
//! only (fixed contact points: the rail moves under a standing wheel), deep enough that the
//! rail falls away faster than the wheelset can follow (`A/2 (2π/T)²` above `2 P_0 / m_w`).

// parallel arrays indexed by wheel and dof, as numerical tests do
#![allow(clippy::needless_range_loop)]

use crate::common::independent::Veh;
use railvib::time::{ContactLaw, ContactOptions, ContactSystem, Motion};
use railvib::track::{Damping, TrackParams};
use railvib::vehicle::VehicleParams;
use std::f64::consts::PI;

/// The paper's track (viscous damping) with every stiffness × 1e8: a rigid rail to ~1e-7.
fn stiff_track() -> TrackParams {
    let p = TrackParams {
        damping: Damping::Viscous,
        ..TrackParams::default()
    };
    let s = 1e8;
    TrackParams {
        railpad_stiffness: p.railpad_stiffness * s,
        ballast_stiffness: p.ballast_stiffness * s,
        subgrade_stiffness: p.subgrade_stiffness * s,
        rail_bending_stiffness: p.rail_bending_stiffness * s,
        ..p
    }
}

/// The dip: `r(t) = −A/2 (1 − cos 2π(t − t0)/T)` on `[t0, t0 + T]`, zero elsewhere.
#[derive(Clone, Copy)]
struct Dip {
    depth: f64,
    start: f64,
    duration: f64,
}

impl Dip {
    fn at(&self, t: f64) -> f64 {
        let s = (t - self.start) / self.duration;
        if (0.0..=1.0).contains(&s) {
            -0.5 * self.depth * (1.0 - (2.0 * PI * s).cos())
        } else {
            0.0
        }
    }
}

/// The oracle's model: the vehicle's matrices, written independently, and the contact law.
struct Oracle {
    m: [f64; 10],
    k: [[f64; 10]; 10],
    c: [[f64; 10]; 10],
    g: f64,
    p0: f64,
    delta_s: f64,
    kh: f64,
    hertz: bool,
    dip: Dip,
}

/// What the oracle found.
struct Flight {
    /// (time, wheelset, true when the wheel leaves the rail) of every contact event.
    events: Vec<(f64, usize, bool)>,
    /// (time, wheelset-1 dynamic force λ_1) after every accepted step.
    force: Vec<(f64, f64)>,
    /// λ_1 at `k · grid`, `k = 1, 2, …`.
    at_grid: Vec<f64>,
}

const N: usize = 20;

impl Oracle {
    fn new(hertz: bool, dip: Dip) -> Self {
        let v = Veh::from(&VehicleParams::default());
        let p0 = (v.mc + 2.0 * v.mt + 4.0 * v.mw) * v.gravity / 8.0;
        Oracle {
            m: v.mass(),
            k: v.suspension(v.kc, v.kt),
            c: v.suspension(v.cc, v.ct),
            g: v.g_contact,
            p0,
            delta_s: v.g_contact * p0.powf(2.0 / 3.0),
            kh: v.kh(),
            hertz,
            dip,
        }
    }

    /// The total compression of wheelset `i`'s wheels at `t` in state `y`.
    fn compression(&self, t: f64, y: &[f64; N], i: usize) -> f64 {
        let r = if i == 0 { self.dip.at(t) } else { 0.0 };
        self.delta_s + r - y[6 + i]
    }

    /// The dynamic wheelset force λ_i (compression positive, about the static 2 P_0).
    fn lambda(&self, t: f64, y: &[f64; N], i: usize) -> f64 {
        let d = self.compression(t, y, i);
        if self.hertz {
            2.0 * (d.max(0.0) / self.g).powf(1.5) - 2.0 * self.p0
        } else {
            self.kh * (d - self.delta_s)
        }
    }

    fn rhs(&self, t: f64, y: &[f64; N]) -> [f64; N] {
        let mut out = [0.0; N];
        for r in 0..10 {
            out[r] = y[10 + r];
            let mut f = 0.0;
            for c in 0..10 {
                f -= self.k[r][c] * y[c] + self.c[r][c] * y[10 + c];
            }
            if r >= 6 {
                f += self.lambda(t, y, r - 6);
            }
            out[10 + r] = f / self.m[r];
        }
        out
    }

    /// One Dormand–Prince 5(4) step of `h` from `(t, y)`: the fifth-order solution and the
    /// error estimate (its difference from the embedded fourth-order one).
    fn dp_step(&self, t: f64, y: &[f64; N], h: f64) -> ([f64; N], [f64; N]) {
        const A: [[f64; 6]; 6] = [
            [1.0 / 5.0, 0.0, 0.0, 0.0, 0.0, 0.0],
            [3.0 / 40.0, 9.0 / 40.0, 0.0, 0.0, 0.0, 0.0],
            [44.0 / 45.0, -56.0 / 15.0, 32.0 / 9.0, 0.0, 0.0, 0.0],
            [
                19372.0 / 6561.0,
                -25360.0 / 2187.0,
                64448.0 / 6561.0,
                -212.0 / 729.0,
                0.0,
                0.0,
            ],
            [
                9017.0 / 3168.0,
                -355.0 / 33.0,
                46732.0 / 5247.0,
                49.0 / 176.0,
                -5103.0 / 18656.0,
                0.0,
            ],
            [
                35.0 / 384.0,
                0.0,
                500.0 / 1113.0,
                125.0 / 192.0,
                -2187.0 / 6784.0,
                11.0 / 84.0,
            ],
        ];
        const C: [f64; 7] = [0.0, 1.0 / 5.0, 3.0 / 10.0, 4.0 / 5.0, 8.0 / 9.0, 1.0, 1.0];
        const B5: [f64; 7] = [
            35.0 / 384.0,
            0.0,
            500.0 / 1113.0,
            125.0 / 192.0,
            -2187.0 / 6784.0,
            11.0 / 84.0,
            0.0,
        ];
        const B4: [f64; 7] = [
            5179.0 / 57600.0,
            0.0,
            7571.0 / 16695.0,
            393.0 / 640.0,
            -92097.0 / 339200.0,
            187.0 / 2100.0,
            1.0 / 40.0,
        ];
        let mut k = [[0.0; N]; 7];
        k[0] = self.rhs(t, y);
        for s in 1..7 {
            let mut ys = *y;
            for j in 0..s {
                for q in 0..N {
                    ys[q] += h * A[s - 1][j] * k[j][q];
                }
            }
            k[s] = self.rhs(t + C[s] * h, &ys);
        }
        let mut y5 = *y;
        let mut err = [0.0; N];
        for s in 0..7 {
            for q in 0..N {
                y5[q] += h * B5[s] * k[s][q];
                err[q] += h * (B5[s] - B4[s]) * k[s][q];
            }
        }
        (y5, err)
    }

    /// Integrates from rest (the static equilibrium) to `t_end`: adaptive steps (relative
    /// error 1e-11 per step, at most `h_max`), stopping at the dip's ends (where `r''` jumps)
    /// and at every contact event, located by bisection on the step length to 1e-14 s; also
    /// at every multiple of `grid`, where it samples λ_1.
    fn run(&self, t_end: f64, h_max: f64, grid: f64) -> Flight {
        let (rtol, atol_u, atol_v) = (1e-11, 1e-15, 1e-12);
        let kmax = (t_end / grid).round() as usize;
        let mut breaks: Vec<(f64, bool)> = (1..=kmax).map(|k| (k as f64 * grid, true)).collect();
        for tb in [self.dip.start, self.dip.start + self.dip.duration] {
            if breaks.iter().all(|b| (b.0 - tb).abs() > 1e-12) {
                breaks.push((tb, false));
            }
        }
        breaks.sort_by(|a, b| a.0.total_cmp(&b.0));
        let mut at_grid = Vec::new();
        let (mut t, mut y) = (0.0, [0.0; N]);
        let mut h = 1e-6f64;
        let mut events = Vec::new();
        let mut force = vec![(0.0, 0.0)];
        let on = |o: &Self, t: f64, y: &[f64; N]| -> [bool; 4] {
            std::array::from_fn(|i| o.compression(t, y, i) > 0.0)
        };
        let mut state = on(self, t, &y);
        for &(tb, sample) in &breaks {
            while t < tb * (1.0 - 1e-15) {
                let s = h.min(h_max).min(tb - t);
                let (yn, e) = self.dp_step(t, &y, s);
                let err = (0..N)
                    .map(|q| {
                        let atol = if q < 10 { atol_u } else { atol_v };
                        e[q].abs() / (atol + rtol * y[q].abs().max(yn[q].abs()))
                    })
                    .fold(0.0, f64::max);
                if err > 1.0 {
                    h = s * (0.9 * err.powf(-0.2)).max(0.2);
                    continue;
                }
                let next = on(self, t + s, &yn);
                let (t_new, y_new) = if next != state && self.hertz {
                    // the first event in the step: bisect the step length on the contact
                    // states, each trial a step from (t, y)
                    let (mut lo, mut hi) = (0.0, s);
                    while hi - lo > 1e-14 {
                        let mid = 0.5 * (lo + hi);
                        let (ym, _) = self.dp_step(t, &y, mid);
                        if on(self, t + mid, &ym) == state {
                            lo = mid;
                        } else {
                            hi = mid;
                        }
                    }
                    let (yh, _) = self.dp_step(t, &y, hi);
                    let now = on(self, t + hi, &yh);
                    for i in 0..4 {
                        if now[i] != state[i] {
                            events.push((t + 0.5 * (lo + hi), i, state[i]));
                        }
                    }
                    state = now;
                    (t + hi, yh)
                } else {
                    state = next;
                    (t + s, yn)
                };
                t = t_new;
                y = y_new;
                force.push((t, self.lambda(t, &y, 0)));
                h = s * (0.9 * err.max(1e-10).powf(-0.2)).min(5.0);
            }
            t = tb;
            if sample {
                at_grid.push(self.lambda(t, &y, 0));
            }
        }
        Flight {
            events,
            force,
            at_grid,
        }
    }
}

/// railvib's Hertz (or linear) contact on the stiff track at step `h`: wheelset 1's dynamic
/// force after every step (the end of step `n` is `t = (n + 1) h`) and whether it is off.
fn railvib_run(law: ContactLaw, dip: Dip, h: f64, t_end: f64) -> Vec<(f64, f64, bool)> {
    let sys = ContactSystem::new(
        &VehicleParams::default(),
        &stiff_track(),
        &ContactOptions {
            first_wheel_offset: 0.13,
            margin: 20.0,
            speed: 100.0 / 3.6,
            time_step: h,
            law,
            motion: Motion::Fixed,
        },
    )
    .unwrap();
    let mut run = sys.start();
    let steps = (t_end / h).round() as usize;
    (0..steps)
        .map(|n| {
            let t = (n + 1) as f64 * h;
            let s = sys.step(&mut run, &[dip.at(t), 0.0, 0.0, 0.0]).unwrap();
            let r = s.responses;
            (t, r.wheelset_force[0], r.contact_lost[0])
        })
        .collect()
}

/// From a sampled record of wheelset 1's dynamic force λ_1: the first instant it leaves the rail,
/// the first landing after it, and the peak force after the landing (before it leaves again).
/// The instants by linear extrapolation of `(total / 2 P_0)^{2/3}` — proportional to the
/// compression in contact — from the two samples in contact next to the event; the peak by a
/// parabola through the largest sample and its neighbours (all second order in the step).
fn events_of(rec: &[(f64, f64, bool)], p0: f64) -> (f64, f64, f64) {
    let c = |k: usize| ((2.0 * p0 + rec[k].1).max(0.0) / (2.0 * p0)).powf(2.0 / 3.0);
    let off = rec
        .iter()
        .position(|r| r.2)
        .expect("the wheel leaves the rail");
    assert!(off >= 2);
    let (a, b) = (off - 2, off - 1);
    let h = rec[b].0 - rec[a].0;
    let t_off = rec[b].0 + c(b) * h / (c(a) - c(b));
    let land = off + rec[off..].iter().position(|r| !r.2).expect("it lands");
    let t_land = rec[land].0 - c(land) * h / (c(land + 1) - c(land));
    let end = land
        + rec[land..]
            .iter()
            .position(|r| r.2)
            .unwrap_or(rec.len() - land);
    let m = (land..end)
        .max_by(|&i, &j| rec[i].1.total_cmp(&rec[j].1))
        .unwrap();
    assert!(m > land && m + 1 < end, "the peak is inside the contact");
    let (f0, f1, f2) = (rec[m - 1].1, rec[m].1, rec[m + 1].1);
    let peak = f1 - (f2 - f0).powi(2) / (8.0 * (f2 - 2.0 * f1 + f0));
    (t_off, t_land, 2.0 * p0 + peak)
}

const T_END: f64 = 0.06;

fn dip(depth: f64) -> Dip {
    Dip {
        depth,
        start: 0.005,
        duration: 0.012,
    }
}

/// The oracle's events of wheelset 1: the first loss, the first landing and the landing force's
/// peak (total, N), the other wheelsets staying on the rail. Steps of at most 5e-7 s, so the
/// largest sample is the peak to `(ω' h)²/8` ≈ 2e-7 relative (ω' ≈ 2400 rad/s, the Hertz
/// spring's frequency at the peak load, stiffer as `F^{1/3}`): 1 % of railvib's finest error.
fn oracle_events(o: &Oracle) -> (f64, f64, f64) {
    let fl = o.run(T_END, 5e-7, 1e-3);
    assert!(
        fl.events.iter().all(|e| e.1 == 0),
        "only wheelset 1 leaves the rail: {:?}",
        fl.events
    );
    let t_off = fl.events.iter().find(|e| e.2).expect("it leaves").0;
    let t_land = fl
        .events
        .iter()
        .find(|e| !e.2 && e.0 > t_off)
        .expect("it lands")
        .0;
    let t_next = fl
        .events
        .iter()
        .find(|e| e.2 && e.0 > t_land)
        .map_or(T_END, |e| e.0);
    let peak = fl
        .force
        .iter()
        .filter(|f| f.0 > t_land && f.0 < t_next)
        .map(|f| f.1)
        .fold(f64::NEG_INFINITY, f64::max);
    (t_off, t_land, 2.0 * o.p0 + peak)
}

/// The angular frequency of a wheelset on its linearised Hertz spring on a rigid rail,
/// `ω = √(k_h/m_w)` (the primary suspension is 5e-4 of `k_h`): the time scale of the
/// contact, and so of Newmark's error, `(ωh)²` per radian of motion.
fn contact_omega() -> f64 {
    let v = Veh::from(&VehicleParams::default());
    (v.kh() / v.mw).sqrt()
}

/// A 2 mm dip of 12 ms under wheelset 1 (the rail falls at up to 270 m/s², the wheelset can
/// follow at about 2 P_0 / m_w ≈ 80 m/s²): the wheel leaves the rail 0.77 ms into the dip, flies
/// for 6.4 ms and lands with a peak force of 2.7 MN (the oracle's). railvib (Newmark, h = 1e-4 …
/// 6.25e-6 s, four halvings) against the oracle:
/// - the instant of loss and the flight time: Newmark's error is `(ωh)²` per radian of the
///   contact motion (ω the wheelset on its Hertz spring, 1260 rad/s), and the instant is read
///   off by extrapolation over the step, also second order, with a coefficient that depends on
///   where in a step the event falls — so the error is not a smooth h² (successive ratios
///   1.7–9) but stays below `(ωh)²/ω` at every step (asserted; measured ≤ 0.72 of it for the
///   loss, ≤ 0.61 for the flight), and falls by at least 100 over the four halvings (asserted;
///   h² gives 256, h 16; measured 441 and 934);
/// - the landing force's peak, relative: second order, smoothly — each halving divides the
///   error by 4 ± 20 % (asserted; measured 3.79–4.41), 1.3e-5 at the finest step.
#[test]
fn hertz_flight_against_an_adaptive_runge_kutta_oracle() {
    let d = dip(2e-3);
    let o = Oracle::new(true, d);
    let (t_off, t_land, peak) = oracle_events(&o);
    let flight = t_land - t_off;
    // the scenario is as described: loss early in the dip, a flight of several ms, an impact
    assert!(
        t_off > d.start && t_off < d.start + 0.25 * d.duration,
        "{t_off}"
    );
    assert!(flight > 1e-3, "{flight}");
    assert!(peak > 4.0 * o.p0, "{peak}");
    let w = contact_omega();
    let steps = [1e-4, 5e-5, 2.5e-5, 1.25e-5, 6.25e-6];
    let errs: Vec<[f64; 3]> = steps
        .iter()
        .map(|&h| {
            let rec = railvib_run(ContactLaw::Hertz, d, h, T_END);
            let (a, b, p) = events_of(&rec, o.p0);
            let e = [
                (a - t_off).abs(),
                ((b - a) - flight).abs(),
                (p - peak).abs() / peak,
            ];
            for k in 0..2 {
                assert!(
                    e[k] <= w * h * h,
                    "h {h}: event {k} off by {:e} s, beyond (ωh)²/ω = {:e}",
                    e[k],
                    w * h * h
                );
            }
            e
        })
        .collect();
    let last = errs.len() - 1;
    for k in 0..2 {
        assert!(errs[0][k] >= 100.0 * errs[last][k], "{k}: {errs:?}");
    }
    for j in 1..errs.len() {
        let r = errs[j - 1][2] / errs[j][2];
        assert!(
            (3.2..=4.8).contains(&r),
            "peak: ratio {r} at h {}: {errs:?}",
            steps[j]
        );
    }
    assert!(errs[last][2] < 2e-5, "{errs:?}");
}

/// Hertz tends to the linearised law beyond its slope: for small dips (no loss of contact) the
/// difference between the Hertz and the linear wheelset force is the law's curvature,
/// `(δ_s + δ)^{3/2}`'s second-order term, so it is second order in the amplitude: as the dip's
/// depth halves (4, 2, 1 µm against δ_s = 75 µm) it falls by 4 (asserted 4 ± 2.5 %: the next
/// term is relative `x/6`, `x = δ/δ_s` ≤ 0.06, 1 %; measured 3.998–3.999 for both). And railvib's
/// difference is the oracle's, time step by time step: within Newmark's phase error over the
/// record, `(ωh)² ω t / 12` of its largest value (asserted; measured 0.78–0.79 of it at h = 5e-5,
/// 2.5e-5 and 1.25e-5 s), quartering as the step halves (asserted 4 ± 10 %; measured 3.98–4.00).
#[test]
fn hertz_tends_to_linear_at_second_order_against_the_oracle() {
    let grid = 1.25e-5;
    let t_end = 0.04;
    let w = contact_omega();
    let mut prev: Option<(f64, f64)> = None;
    for depth in [4e-6, 2e-6, 1e-6] {
        let d = dip(depth);
        let (oh, ol) = (Oracle::new(true, d), Oracle::new(false, d));
        let (fh, fl) = (oh.run(t_end, grid, grid), ol.run(t_end, grid, grid));
        assert!(fh.events.is_empty() && fl.events.is_empty());
        let od: Vec<f64> = fh
            .at_grid
            .iter()
            .zip(&fl.at_grid)
            .map(|(a, b)| a - b)
            .collect();
        let omax = od.iter().fold(0.0f64, |m, x| m.max(x.abs()));
        let mut devs = Vec::new();
        let mut rmax = 0.0;
        for h in [5e-5, 2.5e-5, 1.25e-5] {
            let k = (h / grid).round() as usize;
            let a = railvib_run(ContactLaw::Hertz, d, h, t_end);
            let b = railvib_run(ContactLaw::Linear, d, h, t_end);
            assert_eq!(a.len() * k, od.len());
            let rd: Vec<f64> = a.iter().zip(&b).map(|(x, y)| x.1 - y.1).collect();
            rmax = rd.iter().fold(0.0f64, |m, x| m.max(x.abs()));
            let dev = rd
                .iter()
                .enumerate()
                .map(|(m, r)| (r - od[(m + 1) * k - 1]).abs())
                .fold(0.0f64, f64::max);
            let bound = (w * h).powi(2) * w * t_end / 12.0;
            assert!(dev <= bound * omax, "depth {depth}, h {h}: {dev} of {omax}");
            devs.push(dev);
        }
        for j in 1..devs.len() {
            let r = devs[j - 1] / devs[j];
            assert!((3.6..=4.4).contains(&r), "depth {depth}: {devs:?}");
        }
        if let Some((po, pr)) = prev {
            assert!((3.9..=4.1).contains(&(po / omax)), "{po} {omax}");
            assert!((3.9..=4.1).contains(&(pr / rmax)), "{pr} {rmax}");
        }
        prev = Some((omax, rmax));
    }
}
