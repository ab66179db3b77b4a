//! An independent oracle of the moving-contact time domain ([`ContactSystem`] with
//! `Motion::Moving`): the steady state of the infinite periodic track under loads moving at V,
//! exact in time, from this file's own assembly of the track (Hermite rail elements, railpad,
//! sleeper, ballast, subgrade, viscous damping) and a Fourier integral over its Bloch waves —
//! no time stepping, and nothing of `railvib`'s track, chain or time modules on the oracle's
//! side.
//!
//! # The oracle
//! The rail nodes sit at `x = n l`, each over a sleeper. A load `P` at `x0 − V t` puts on node
//! `n` the nodal force `P g(x0 − V t − n l)`, where `g(ξ)` is the Hermite shape functions' pair
//! of the node (`(N1, N2)(ξ)` in the element to its right, `(N3, N4)(ξ + l)` in the one to its
//! left). So node `n` is loaded as node 0 is `n T` later (`T = l/V`): in the frequency domain
//! its load is `e^{iωnT}` times node 0's, and so is its response — a Bloch wave of phase
//! `μ = e^{iωT}` per span, one node's four unknowns `(w, θ, u_s, u_b)` solved at each ω from
//! `[K_aa + K_bb + μ K_ab + μ⁻¹ K_ba + supports](ω) U = Ĝ(ω)`. The rail deflection at the
//! moving point is the shape functions there on the two nodes' `e^{iωmT} U`, integrated over ω
//! (trapezoids; the integrand of `−ω` is the conjugate). The trapezoids' step `dω` makes the
//! result periodic in time with period `2π/dω`, chosen as `2 (s + 30 m)/V` for loads spread
//! over `s` (a point's response has decayed 30 m from the loads); the integral is cut at 60
//! harmonics of `V/l` (the integrand falls as `ω⁻⁵`: the load's spectrum as `ω⁻³`, the
//! track's receptance as `ω⁻²`).
//!
//! # What is compared
//! A vehicle whose contact constant makes `k_h` tiny (`G = 100 m/N^{2/3}`, `k_h ≈ 1.1 N/m`)
//! leaves the track carrying its four static loads `2 P_0` exactly, and its contact forces
//! then measure the rail under the wheels: `λ_i = k_h (w_i − w_i(0) − u_wi)` with the wheel's
//! own motion `u_wi` of order `λ/(m_w ω²)` (below 1e-7 of the rail's at 25 Hz and more). So
//! `λ_i / k_h` is the rail's deflection under wheel `i` from its static value at the start,
//! which the oracle gives as its moving-load steady state minus its quasi-static value (the
//! same integral at 1 cm/s).
//!
//! With the real contact spring the vehicle and the track are coupled through a receptance
//! that varies along the span, so the steady state is found by harmonic balance
//! (`coupled_forces`): the oracle's rail responses to moving loads `e^{inΩt}` (`Ω = 2πV/l`)
//! give the coupling between the forces' harmonics, and the vehicle — its own 10-dof assembly
//! from `common::independent` — adds its receptance per harmonic.

// parallel arrays indexed by wheel and dof, as numerical tests do
#![allow(clippy::needless_range_loop)]

use crate::common::independent::Veh;
use railvib::c64;
use railvib::time::{ContactLaw, ContactOptions, ContactSystem, Motion};
use railvib::track::{Damping, TrackParams};
use railvib::vehicle::VehicleParams;
use std::f64::consts::PI;

/// The track of the comparison: the paper's, with viscous damping (the time domain's).
fn track() -> TrackParams {
    TrackParams {
        damping: Damping::Viscous,
        ..TrackParams::default()
    }
}

/// The oracle's track, its numbers read once from the parameters.
struct Lattice {
    l: f64,
    ei: f64,
    mr: f64,
    kp: f64,
    kb: f64,
    kf: f64,
    ms: f64,
    mb: f64,
    nu: f64,
    w_ref: f64,
}

impl Lattice {
    fn new(p: &TrackParams) -> Self {
        Self {
            l: p.sleeper_spacing,
            ei: p.rail_bending_stiffness,
            mr: p.rail_mass_per_length,
            kp: p.railpad_stiffness,
            kb: p.ballast_stiffness,
            kf: p.subgrade_stiffness,
            ms: p.sleeper_mass,
            mb: p.ballast_mass,
            nu: p.loss_angle,
            w_ref: 2.0 * PI * p.damping_reference_hz,
        }
    }

    /// Hermite shape functions at `xi ∈ [0, l]`.
    fn hermite(&self, xi: f64) -> [f64; 4] {
        let l = self.l;
        let s = xi / l;
        [
            1.0 - 3.0 * s * s + 2.0 * s * s * s,
            l * s * (1.0 - s) * (1.0 - s),
            s * s * (3.0 - 2.0 * s),
            l * s * s * (s - 1.0),
        ]
    }

    /// The node's load pair for a unit load at `xi ∈ (−l, l)` from it.
    fn g(&self, xi: f64) -> [f64; 2] {
        if xi >= 0.0 {
            let n = self.hermite(xi);
            [n[0], n[1]]
        } else {
            let n = self.hermite(xi + self.l);
            [n[2], n[3]]
        }
    }

    /// `∫ g(ξ) e^{iaξ} dξ` over `(−l, l)`, by composite 6-point Gauss with a panel per two
    /// radians of `a ξ` (the rule then integrates each panel to rounding).
    fn g_transform(&self, a: f64) -> [c64; 2] {
        const X: [f64; 3] = [
            0.238_619_186_083_196_9,
            0.661_209_386_466_264_5,
            0.932_469_514_203_152,
        ];
        const W: [f64; 3] = [
            0.467_913_934_572_691,
            0.360_761_573_048_138_6,
            0.171_324_492_379_170_3,
        ];
        let l = self.l;
        let panels = (a.abs() * l / 2.0).ceil() as usize + 1;
        let hp = l / panels as f64;
        let mut out = [c64::new(0.0, 0.0); 2];
        for side in [-1.0, 1.0] {
            for k in 0..panels {
                let mid = side * (k as f64 + 0.5) * hp;
                for q in 0..3 {
                    for sgn in [-1.0, 1.0] {
                        let xi = mid + sgn * X[q] * 0.5 * hp;
                        let g = self.g(xi);
                        let e = c64::from_polar(W[q] * 0.5 * hp, a * xi);
                        out[0] += e * g[0];
                        out[1] += e * g[1];
                    }
                }
            }
        }
        out
    }

    /// The node's 4×4 Bloch dynamic stiffness at `omega` with phase `mu` per span.
    fn bloch(&self, omega: f64, mu: c64) -> [[c64; 4]; 4] {
        let l = self.l;
        let f = c64::new(self.nu.cos(), omega / self.w_ref * self.nu.sin());
        let k = [
            [12.0, 6.0 * l, -12.0, 6.0 * l],
            [6.0 * l, 4.0 * l * l, -6.0 * l, 2.0 * l * l],
            [-12.0, -6.0 * l, 12.0, -6.0 * l],
            [6.0 * l, 2.0 * l * l, -6.0 * l, 4.0 * l * l],
        ]
        .map(|r| r.map(|v| v * self.ei / l.powi(3)));
        let m = [
            [156.0, 22.0 * l, 54.0, -13.0 * l],
            [22.0 * l, 4.0 * l * l, 13.0 * l, -3.0 * l * l],
            [54.0, 13.0 * l, 156.0, -22.0 * l],
            [-13.0 * l, -3.0 * l * l, -22.0 * l, 4.0 * l * l],
        ]
        .map(|r| r.map(|v| v * self.mr * l / 420.0));
        let e = |r: usize, c: usize| f * k[r][c] - omega * omega * m[r][c];
        let z = c64::new(0.0, 0.0);
        let mut a = [[z; 4]; 4];
        for r in 0..2 {
            for c in 0..2 {
                a[r][c] = e(r, c) + e(2 + r, 2 + c) + mu * e(r, 2 + c) + e(2 + r, c) / mu;
            }
        }
        let (kp, kb, kf) = (f * self.kp, f * self.kb, f * self.kf);
        a[0][0] += kp;
        a[0][2] -= kp;
        a[2][0] -= kp;
        a[2][2] += kp + kb - omega * omega * self.ms;
        a[2][3] -= kb;
        a[3][2] -= kb;
        a[3][3] += kb + kf - omega * omega * self.mb;
        a
    }

    /// The rail deflection (m) under each load `i` at the times `t` (s), loads `p[i]` (N,
    /// positive down) at `x0[i] − V t`, in the steady state at speed `v`.
    fn moving(&self, v: f64, x0: &[f64], p: &[f64], t: &[f64]) -> Vec<Vec<f64>> {
        let spread = x0.iter().fold(f64::NEG_INFINITY, |a, &b| a.max(b))
            - x0.iter().fold(f64::INFINITY, |a, &b| a.min(b));
        let period = self.l / v;
        let dw = 2.0 * PI / (2.0 * (spread + 30.0) / v);
        let wmax = 2.0 * PI * 60.0 / period;
        let nw = (wmax / dw).ceil() as usize;
        // per ω: the node's response U(ω) (rail w, θ) to all loads
        let mut us = Vec::with_capacity(nw + 1);
        for k in 0..=nw {
            let w = k as f64 * dw;
            let mu = c64::from_polar(1.0, w * period);
            let gt = self.g_transform(w / v);
            // Ĝ = −Σ_j p_j e^{−iω x0_j/V} ∫ g(ξ) e^{iωξ/V} dξ / V
            let s: c64 = x0
                .iter()
                .zip(p)
                .map(|(&x, &pj)| c64::from_polar(-pj / v, -w * x / v))
                .sum();
            let b = [s * gt[0], s * gt[1], c64::new(0.0, 0.0), c64::new(0.0, 0.0)];
            let u = solve4(self.bloch(w, mu), b);
            let weight = if k == 0 { 0.5 } else { 1.0 } * dw / PI;
            us.push((w, [u[0] * weight, u[1] * weight]));
        }
        x0.iter()
            .map(|&x| {
                t.iter()
                    .map(|&tt| {
                        let xl = x - v * tt;
                        let m = (xl / self.l).floor();
                        let n = self.hermite(xl - m * self.l);
                        let mut sum = 0.0;
                        for &(w, u) in &us {
                            let e0 = c64::from_polar(1.0, w * (tt + m * period));
                            let e1 = c64::from_polar(1.0, w * (tt + (m + 1.0) * period));
                            sum += (e0 * (u[0] * n[0] + u[1] * n[1])
                                + e1 * (u[0] * n[2] + u[1] * n[3]))
                                .re;
                        }
                        sum
                    })
                    .collect()
            })
            .collect()
    }

    /// The harmonic coefficients `B[i][q][j][n]` (m/N) of the rail deflection under moving
    /// point `i` at the harmonic `q` of `Ω = 2πV/l` (`|q| ≤ nh`), in the steady state under a
    /// unit downward load `e^{inΩt}` at moving point `j` (`|n| ≤ nh`), points at `x0 − V t`:
    /// the same Bloch integral as [`Lattice::moving`] with the load's spectrum shifted by `nΩ`,
    /// over all ω (the response to a complex load has no conjugate symmetry), sampled at `ms`
    /// times of a period and transformed.
    ///
    /// With `w0 ≠ 0` the loads are `e^{i(w0 + nΩ)t}` and `B[i][q]` is the coefficient of
    /// `e^{i(w0 + qΩ)t}` (Floquet: under a moving harmonic load the response at a moving point
    /// is `e^{i w0 t}` times a function of period `l/V`); the load's spectrum is the static
    /// moving load's shifted by `w0 + nΩ`, so only the receptance's grid moves.
    #[allow(clippy::type_complexity)]
    fn harmonic(&self, v: f64, x0: &[f64], nh: i64, ms: usize, w0: f64) -> Vec<Vec<Vec<Vec<c64>>>> {
        let np = x0.len();
        let spread = x0.iter().fold(f64::NEG_INFINITY, |a, &b| a.max(b))
            - x0.iter().fold(f64::INFINITY, |a, &b| a.min(b));
        let period = self.l / v;
        let big = 2.0 * PI / period;
        // dω divides Ω, and the period 2π/dω of the trapezoids exceeds 2 (spread + 30 m)/V
        let ratio = (2.0 * (spread + 30.0) / v / period).ceil() as i64;
        let dw = big / ratio as f64;
        let half = 30 * ratio;
        // the grid ω_k = k dω, k in [−(nh·ratio + half), nh·ratio + half]
        let kmax = nh * ratio + half;
        let recep: Vec<[[c64; 2]; 2]> = (-kmax..=kmax)
            .map(|k| {
                let w = k as f64 * dw + w0;
                // the load on node n is e^{i(ω − w0 − n'Ω)nT} = e^{i(ω − w0)nT} times node 0's
                let a = self.bloch(w, c64::from_polar(1.0, (w - w0) * period));
                let z = c64::new(0.0, 0.0);
                let o = c64::new(1.0, 0.0);
                let u0 = solve4(a, [o, z, z, z]);
                let u1 = solve4(a, [z, o, z, z]);
                [[u0[0], u1[0]], [u0[1], u1[1]]]
            })
            .collect();
        // the load's transform at ω' = k dω, |k| ≤ half
        let gt: Vec<[c64; 2]> = (-half..=half)
            .map(|k| self.g_transform(k as f64 * dw / v))
            .collect();
        let times: Vec<f64> = (0..ms).map(|k| k as f64 * period / ms as f64).collect();
        let mut out = vec![
            vec![
                vec![vec![c64::new(0.0, 0.0); (2 * nh + 1) as usize]; np];
                (2 * nh + 1) as usize
            ];
            np
        ];
        for j in 0..np {
            for n in -nh..=nh {
                // the node's response U(ω) to the load harmonic n of point j, per grid point
                let us: Vec<(f64, [c64; 2])> = (-half..=half)
                    .map(|kp| {
                        let k = kp + n * ratio;
                        let w = k as f64 * dw + w0;
                        let wp = kp as f64 * dw;
                        let g = gt[(kp + half) as usize];
                        let c = c64::from_polar(-dw / (2.0 * PI * v), -wp * x0[j] / v);
                        let r = recep[(k + kmax) as usize];
                        let b = [c * g[0], c * g[1]];
                        (
                            w,
                            [
                                r[0][0] * b[0] + r[0][1] * b[1],
                                r[1][0] * b[0] + r[1][1] * b[1],
                            ],
                        )
                    })
                    .collect();
                for i in 0..np {
                    let samples: Vec<c64> = times
                        .iter()
                        .map(|&tt| {
                            let xl = x0[i] - v * tt;
                            let m = (xl / self.l).floor();
                            let sh = self.hermite(xl - m * self.l);
                            let (t0, t1) = (tt + m * period, tt + (m + 1.0) * period);
                            // e^{iω t} by recurrence along the grid
                            let (w_first, _) = us[0];
                            // node m's response is node 0's at t + mT times e^{−i w0 mT}
                            let (mut e0, mut e1) = (
                                c64::from_polar(1.0, w_first * t0 - w0 * m * period),
                                c64::from_polar(1.0, w_first * t1 - w0 * (m + 1.0) * period),
                            );
                            let (s0, s1) =
                                (c64::from_polar(1.0, dw * t0), c64::from_polar(1.0, dw * t1));
                            let mut sum = c64::new(0.0, 0.0);
                            for (_, u) in &us {
                                sum += e0 * (u[0] * sh[0] + u[1] * sh[1])
                                    + e1 * (u[0] * sh[2] + u[1] * sh[3]);
                                e0 *= s0;
                                e1 *= s1;
                            }
                            sum
                        })
                        .collect();
                    for q in -nh..=nh {
                        let c: c64 = times
                            .iter()
                            .zip(&samples)
                            .map(|(&tt, &x)| {
                                x * c64::from_polar(1.0 / ms as f64, -(q as f64 * big + w0) * tt)
                            })
                            .sum();
                        out[i][(q + nh) as usize][j][(n + nh) as usize] = c;
                    }
                }
            }
        }
        out
    }
}

/// `a x = b`, 4×4 complex, Gaussian elimination with partial pivoting.
fn solve4(mut a: [[c64; 4]; 4], mut b: [c64; 4]) -> [c64; 4] {
    for k in 0..4 {
        let p = (k..4)
            .max_by(|&i, &j| a[i][k].norm().total_cmp(&a[j][k].norm()))
            .unwrap();
        a.swap(k, p);
        b.swap(k, p);
        for r in k + 1..4 {
            let f = a[r][k] / a[k][k];
            for c in k..4 {
                let v = a[k][c];
                a[r][c] -= f * v;
            }
            let v = b[k];
            b[r] -= f * v;
        }
    }
    let mut x = [c64::new(0.0, 0.0); 4];
    for k in (0..4).rev() {
        let s: c64 = (k + 1..4).map(|c| a[k][c] * x[c]).sum();
        x[k] = (b[k] - s) / a[k][k];
    }
    x
}

/// The time domain's rail deflection under four moving static loads is the oracle's steady
/// state, at 50, 150 and 300 km/h (sleeper passing at 25.7, 77 and 154 Hz): over the last
/// sleeper-passing period of a 0.5 s run (128 steps a period), `λ_i / k_h` of every wheelset
/// against the oracle's deflection at the same times and positions, relative to the oracle's
/// range over the period (4.4, 4.2 and 3.5 µm; the mean deflection is 0.58 mm).
///
/// Observed: within 6e-5–1.3e-4 of the range at every speed and wheel (after 0.25 s it is
/// still 1e-2 at 300 km/h: the start from rest has to decay, the track's viscous damping being
/// light at low frequency; the time step hardly matters — 256 steps a period give the same at
/// 0.25 s — so what is left is the start's transient and the oracle's quadrature). Asserted
/// 2e-3: 15× the worst observed. The contact points evaluated at the start of each step
/// instead of its end (issue 26's mutant: the load and the measured point one step `V h`
/// behind) shift the whole signal by one step, `2π/128` of a period: measured 3.0e-2 of the
/// range at every speed and wheel, 15× the tolerance. f64 only (the time domain is f64).
#[test]
fn moving_static_loads_deflect_the_rail_as_the_oracles_steady_state() {
    let t = track();
    let lat = Lattice::new(&t);
    let v = VehicleParams {
        contact_constant: 100.0,
        ..VehicleParams::default()
    };
    let kh = 3.0 * v.static_wheel_load().cbrt() / v.contact_constant;
    // negligible beside the primary suspension: the wheels do not load the rail dynamically
    assert!(kh < 1e-5 * v.primary_stiffness, "{kh}");
    for kmh in [50.0, 150.0, 300.0] {
        let speed = kmh / 3.6;
        let per = t.sleeper_spacing / speed;
        let steps_per = 128usize;
        let h = per / steps_per as f64;
        let periods = (0.5 / per).ceil() as usize;
        let sys = ContactSystem::new(
            &v,
            &t,
            &ContactOptions {
                first_wheel_offset: 0.13,
                margin: 20.0,
                speed,
                time_step: h,
                law: ContactLaw::Linear,
                motion: Motion::Moving {
                    travel_m: periods as f64 * t.sleeper_spacing,
                    track_length_m: 0.0,
                },
            },
        )
        .unwrap();
        let x0: Vec<f64> = (0..4).map(|i| sys.wheel_position(i, 0.0)).collect();
        let loads = vec![2.0 * sys.static_wheel_load(); 4];
        let mut run = sys.start();
        let lam: Vec<Vec<f64>> = (0..periods * steps_per)
            .map(|_| {
                sys.step(&mut run, &[0.0; 4])
                    .unwrap()
                    .responses
                    .wheelset_force
            })
            .collect();
        // step n ends at (n + 1) h
        let n0 = (periods - 1) * steps_per;
        let times: Vec<f64> = (n0..n0 + steps_per).map(|n| (n + 1) as f64 * h).collect();
        let w = lat.moving(speed, &x0, &loads, &times);
        // the static deflection at the start: the same integral at 1 cm/s, at t = 0
        let w0 = lat.moving(0.01, &x0, &loads, &[0.0]);
        for i in 0..4 {
            let oracle: Vec<f64> = w[i].iter().map(|x| x - w0[i][0]).collect();
            let (lo, hi) = oracle
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &x| {
                    (a.min(x), b.max(x))
                });
            let range = hi - lo;
            // the sleeper passing moves the rail by micrometres (not a vanishing signal)
            assert!(range > 1e-6, "{kmh} km/h wheel {i}: range {range:e}");
            let diff = (0..steps_per)
                .map(|k| (lam[n0 + k][i] / kh - oracle[k]).abs())
                .fold(0.0, f64::max);
            assert!(
                diff <= 2e-3 * range,
                "{kmh} km/h wheelset {}: the rail under it is {diff:e} m from the oracle's \
                 steady state ({:.2e} of its range {range:e} m)",
                i + 1,
                diff / range
            );
        }
    }
}

/// `a x = b`, dense complex, Gaussian elimination with partial pivoting.
fn solve_dense(mut a: Vec<Vec<c64>>, mut b: Vec<c64>) -> Vec<c64> {
    let n = b.len();
    for k in 0..n {
        let p = (k..n)
            .max_by(|&i, &j| a[i][k].norm().total_cmp(&a[j][k].norm()))
            .unwrap();
        a.swap(k, p);
        b.swap(k, p);
        for r in k + 1..n {
            let f = a[r][k] / a[k][k];
            if f == c64::new(0.0, 0.0) {
                continue;
            }
            for c in k..n {
                let v = a[k][c];
                a[r][c] -= f * v;
            }
            let v = b[k];
            b[r] -= f * v;
        }
    }
    let mut x = vec![c64::new(0.0, 0.0); n];
    for k in (0..n).rev() {
        let s: c64 = (k + 1..n).map(|c| a[k][c] * x[c]).sum();
        x[k] = (b[k] - s) / a[k][k];
    }
    x
}

/// The steady state of the vehicle (this crate's independent 10-dof assembly,
/// `common::independent::Veh`) on the oracle's track at speed `v`, linear contact about the
/// static state at the wheels' start `x0`: the harmonics `Λ[i][n]` (`|n| ≤ nh`) of the four
/// wheelset forces, by harmonic balance — per harmonic the vehicle's `(K + inΩC − n²Ω²M) u_n
/// = E Λ_n`, and the contact `Λ_n = k_h (w_n − w_ref δ_n0 − E ᵀu_n)` with the rail's
/// harmonics `w_n = Σ B (2P_0 δ_{n'0} + Λ_{n'})` coupling them (the receptance under a moving
/// point varies along the span).
fn coupled_forces(lat: &Lattice, veh: &Veh, v: f64, x0: &[f64], nh: i64) -> Vec<Vec<c64>> {
    let b = lat.harmonic(v, x0, nh, 64, 0.0);
    let p0 = 2.0 * (veh.mc + 2.0 * veh.mt + 4.0 * veh.mw) * veh.gravity / 8.0;
    let w_ref = lat.moving(0.01, x0, &[p0; 4], &[0.0]);
    let kh = veh.kh();
    let nn = (2 * nh + 1) as usize;
    // per wheel and harmonic: the static loads' rail deflection less its value at the start
    let mut rhs = vec![vec![c64::new(0.0, 0.0); nn]; 4];
    for (i, row) in rhs.iter_mut().enumerate() {
        for (ni, n) in (-nh..=nh).enumerate() {
            for j in 0..4 {
                row[ni] += b[i][ni][j][nh as usize] * (kh * p0);
            }
            if n == 0 {
                row[ni] -= c64::new(kh * w_ref[i][0], 0.0);
            }
        }
    }
    balance(&b, veh, 2.0 * PI * v / lat.l, nh, 0.0, &rhs)
}

/// The harmonic balance of [`coupled_forces`] at the frequencies `w0 + nΩ` (`|n| ≤ nh`): per
/// harmonic the vehicle's `(K + iωC − ω²M) u_n = E Λ_n` and the contact rows
/// `Λ_{i,n} + k_h E ᵀu_n − k_h Σ_{j,n'} B[i][n][j][n'] Λ_{j,n'} = rhs[i][n]`; returns `Λ[i][n]`.
fn balance(
    b: &[Vec<Vec<Vec<c64>>>],
    veh: &Veh,
    big: f64,
    nh: i64,
    w0: f64,
    rhs_in: &[Vec<c64>],
) -> Vec<Vec<c64>> {
    let kh = veh.kh();
    let (k, c, m) = (
        veh.suspension(veh.kc, veh.kt),
        veh.suspension(veh.cc, veh.ct),
        veh.mass(),
    );
    let nn = (2 * nh + 1) as usize;
    let dim = 14 * nn;
    let z = c64::new(0.0, 0.0);
    let mut a = vec![vec![z; dim]; dim];
    let mut rhs = vec![z; dim];
    for (ni, n) in (-nh..=nh).enumerate() {
        let w = n as f64 * big + w0;
        let base = 14 * ni;
        for r in 0..10 {
            for q in 0..10 {
                a[base + r][base + q] = c64::new(k[r][q], w * c[r][q]);
            }
            a[base + r][base + r] -= c64::new(w * w * m[r], 0.0);
        }
        for i in 0..4 {
            a[base + 6 + i][base + 10 + i] -= c64::new(1.0, 0.0);
            let row = base + 10 + i;
            a[row][base + 10 + i] += c64::new(1.0, 0.0);
            a[row][base + 6 + i] += c64::new(kh, 0.0);
            for j in 0..4 {
                for (nj, _) in (-nh..=nh).enumerate() {
                    a[row][14 * nj + 10 + j] -= b[i][ni][j][nj] * kh;
                }
            }
            rhs[row] = rhs_in[i][ni];
        }
    }
    let x = solve_dense(a, rhs);
    (0..4)
        .map(|i| (0..nn).map(|ni| x[14 * ni + 10 + i]).collect())
        .collect()
}

/// The paper's vehicle with linear contact moving at `speed` (m/s) with step `h` (s) over
/// `periods` spans, wheelset 1 0.13 m into its span, 20 m margins.
fn moving_system(
    vp: &VehicleParams,
    t: &TrackParams,
    speed: f64,
    h: f64,
    periods: usize,
) -> ContactSystem {
    ContactSystem::new(
        vp,
        t,
        &ContactOptions {
            first_wheel_offset: 0.13,
            margin: 20.0,
            speed,
            time_step: h,
            law: ContactLaw::Linear,
            motion: Motion::Moving {
                travel_m: periods as f64 * t.sleeper_spacing,
                track_length_m: 0.0,
            },
        },
    )
    .unwrap()
}

/// A vehicle at `kmh` on a smooth rail (linear contact, `steps_per` steps a sleeper-passing
/// period, `periods` periods from rest, wheelset 1 0.13 m into its span): every wheelset force
/// over the last period against the harmonic-balance steady state of `coupled_forces` (24
/// harmonics of V/l), pointwise and in range, to 5e-3 of the oracle's range; returns the
/// oracle's ranges (N).
fn vehicle_on_the_oracles_track(kmh: f64, steps_per: usize, periods: usize) -> [f64; 4] {
    let t = track();
    let lat = Lattice::new(&t);
    let vp = VehicleParams::default();
    let veh = Veh::from(&vp);
    let speed = kmh / 3.6;
    let per = t.sleeper_spacing / speed;
    let h = per / steps_per as f64;
    let sys = moving_system(&vp, &t, speed, h, periods);
    let x0: Vec<f64> = (0..4).map(|i| sys.wheel_position(i, 0.0)).collect();
    // the wheels where the independent vehicle puts them: wheelset 1 first, 0.13 m into its
    // span, the others d_j behind it
    assert!(
        (x0[0].rem_euclid(t.sleeper_spacing) - 0.13).abs() < 1e-12,
        "{x0:?}"
    );
    for (x, d) in x0.iter().zip(veh.distances()) {
        assert!((x - x0[0] - d).abs() < 1e-12, "{x0:?}");
    }
    let mut run = sys.start();
    let lam: Vec<Vec<f64>> = (0..periods * steps_per)
        .map(|_| {
            sys.step(&mut run, &[0.0; 4])
                .unwrap()
                .responses
                .wheelset_force
        })
        .collect();
    let nh = 24;
    let f = coupled_forces(&lat, &veh, speed, &x0, nh);
    let big = 2.0 * PI / per;
    let n0 = (periods - 1) * steps_per;
    let range = |x: &[f64]| {
        x.iter().fold(f64::NEG_INFINITY, |a, &b| a.max(b))
            - x.iter().fold(f64::INFINITY, |a, &b| a.min(b))
    };
    let mut ranges = [(0.0, 0.0); 4];
    for i in 0..4 {
        // step n ends at (n + 1) h
        let oracle: Vec<f64> = (0..steps_per)
            .map(|k| {
                let tt = (n0 + k + 1) as f64 * h;
                (-nh..=nh)
                    .zip(&f[i])
                    .map(|(n, c)| (c * c64::from_polar(1.0, n as f64 * big * tt)).re)
                    .sum()
            })
            .collect();
        let td: Vec<f64> = (0..steps_per).map(|k| lam[n0 + k][i]).collect();
        let diff = (0..steps_per)
            .map(|k| (td[k] - oracle[k]).abs())
            .fold(0.0, f64::max);
        ranges[i] = (range(&td), range(&oracle));
        let tol = 5e-3 * ranges[i].1;
        assert!(
            diff <= tol,
            "{kmh} km/h wheelset {}: the force is {diff} N from the oracle's steady state \
             (ranges {} and {} N; tolerance {tol} N)",
            i + 1,
            ranges[i].0,
            ranges[i].1
        );
        assert!(
            (ranges[i].0 - ranges[i].1).abs() <= tol,
            "{kmh} km/h wheelset {}: ranges {:?}",
            i + 1,
            ranges[i]
        );
    }
    ranges.map(|r| r.1)
}

/// The README's moving-contact figure at 100 km/h (256 steps a period, 60 periods, as
/// `contact::moving_vehicle_is_excited_at_sleeper_passing`).
///
/// Observed: the oracle's truncation dominates — the largest difference over the period is
/// 6.1, 2.4 and 0.93 N with 10, 16 and 24 harmonics (the force's harmonics fall slowly); the
/// ranges are 783.44 N (time domain) and 783.16 N (oracle, 24 harmonics; 784.5 with 16).
/// Asserted: 5e-3 of the range, 3.9 N, pointwise and between the ranges (4× the observed
/// 0.93 N). The contact points evaluated at the start of the step (issue 26's mutant) put the
/// forces 15.4–15.7 N from the oracle (a shift by one step, `2π/256` of a period), 4× the
/// tolerance. The README's "783 N range" is read from it and must be the oracle's range to
/// the same 5e-3. f64 only (the time domain is f64).
#[test]
fn moving_vehicle_forces_are_the_harmonic_balance_steady_state() {
    let ranges = vehicle_on_the_oracles_track(100.0, 256, 60);
    // the README's figure for wheelset 1
    let readme = include_str!("../docs/guide/05-time-domain.md");
    let at = readme
        .find("at 100 km/h the wheel force repeats every l/V")
        .expect("the time-domain page states the moving-contact figure");
    let tail = &readme[at..];
    let quoted: f64 = tail[tail.find("with a ").unwrap() + 7..]
        .split(' ')
        .next()
        .unwrap()
        .parse()
        .unwrap();
    assert!(
        (quoted - ranges[0]).abs() <= 5e-3 * ranges[0],
        "the guide quotes {quoted} N, the oracle gives {} N",
        ranges[0]
    );
}

/// The same at 300 km/h (sleeper passing at 154 Hz; 128 steps a period, 180 periods: 1.2 s from
/// rest, as at 100 km/h). Observed: 2.0–2.5 N over a 1263–1267 N range (2e-3), asserted 5e-3
/// (6.3 N); the contact points at the start of the step (`2π/128` of a period) put the forces
/// 62.5 N from the oracle (wheelset 1), 10× the tolerance.
#[test]
fn moving_vehicle_forces_at_300_kmh_are_the_harmonic_balance_steady_state() {
    vehicle_on_the_oracles_track(300.0, 128, 180);
}

/// The same at 200 km/h, between the two (sleeper passing at 103 Hz; 128 steps a period, 120
/// periods: 1.3 s from rest). Observed: 1.9–2.0 N over a 1968–2019 N range (1e-3; the range
/// is the largest of the three speeds), asserted 5e-3 (9.8–10.1 N), as at 100 and 300 km/h.
#[test]
fn moving_vehicle_forces_at_200_kmh_are_the_harmonic_balance_steady_state() {
    vehicle_on_the_oracles_track(200.0, 128, 120);
}

/// A harmonic irregularity under the moving vehicle: `r_i(t) = a cos(w0 (t − d_i/V))` under
/// wheelset `i` (`d_i` its distance behind wheelset 1), at 17.3 Hz, 100 km/h (sleeper passing
/// at 46.3 Hz: the two are incommensurate, so the forces are quasi-periodic). The time domain
/// (linear contact, 256 steps a sleeper-passing period, 120 periods from rest, run with and
/// without the irregularity and subtracted: the system is linear, so the difference is the
/// irregularity's part alone, the sleeper passing's cancelled to rounding) against the
/// oracle's harmonic balance at `w0 + nΩ`, `|n| ≤ 16`, over the last two periods. What the
/// moving contact adds to the fixed one is the receptance varying along the span (the
/// sidebands `w0 ± nΩ`) and the contact point carried through the elements.
///
/// Observed: 0.046–0.061 N over ranges of 2638–3468 N (2.1e-5 at most): Newmark's period
/// error `(w0 h)²/12 = 7e-6` and the oracle's 16 sidebands. Asserted 1e-4 of the oracle's
/// range, pointwise (0.26–0.35 N). The irregularity taken at the start of the step instead of
/// its end puts wheelset 1's force 14.4 N off, 55× the tolerance.
#[test]
fn moving_vehicle_forces_under_a_harmonic_irregularity_are_the_harmonic_balance() {
    let t = track();
    let lat = Lattice::new(&t);
    let vp = VehicleParams::default();
    let veh = Veh::from(&vp);
    let speed = 100.0 / 3.6;
    let per = t.sleeper_spacing / speed;
    let steps_per = 256;
    let periods = 120;
    let h = per / steps_per as f64;
    let sys = moving_system(&vp, &t, speed, h, periods);
    let x0: Vec<f64> = (0..4).map(|i| sys.wheel_position(i, 0.0)).collect();
    let (a, w0) = (1e-4, 2.0 * PI * 17.3);
    let d = veh.distances();
    let r_at =
        |tt: f64| -> [f64; 4] { std::array::from_fn(|i| a * (w0 * (tt - d[i] / speed)).cos()) };
    let n_steps = periods * steps_per;
    let (mut with, mut without) = (sys.start(), sys.start());
    let lam: Vec<[f64; 4]> = (0..n_steps)
        .map(|n| {
            // the irregularity at the end of the step
            let r = r_at((n + 1) as f64 * h);
            let f1 = sys.step(&mut with, &r).unwrap().responses.wheelset_force;
            let f0 = sys
                .step(&mut without, &[0.0; 4])
                .unwrap()
                .responses
                .wheelset_force;
            std::array::from_fn(|i| f1[i] - f0[i])
        })
        .collect();
    let nh = 16;
    let b = lat.harmonic(speed, &x0, nh, 64, w0);
    let kh = veh.kh();
    let nn = (2 * nh + 1) as usize;
    let rhs: Vec<Vec<c64>> = (0..4)
        .map(|i| {
            let mut row = vec![c64::new(0.0, 0.0); nn];
            row[nh as usize] = c64::from_polar(kh * a, -w0 * d[i] / speed);
            row
        })
        .collect();
    let big = 2.0 * PI / per;
    let f = balance(&b, &veh, big, nh, w0, &rhs);
    let n0 = (periods - 2) * steps_per;
    let range = |x: &[f64]| {
        x.iter().fold(f64::NEG_INFINITY, |a, &b| a.max(b))
            - x.iter().fold(f64::INFINITY, |a, &b| a.min(b))
    };
    for i in 0..4 {
        let oracle: Vec<f64> = (n0..n_steps)
            .map(|n| {
                let tt = (n + 1) as f64 * h;
                (-nh..=nh)
                    .zip(&f[i])
                    .map(|(q, c)| (c * c64::from_polar(1.0, (q as f64 * big + w0) * tt)).re)
                    .sum()
            })
            .collect();
        let td: Vec<f64> = (n0..n_steps).map(|n| lam[n][i]).collect();
        let diff = td
            .iter()
            .zip(&oracle)
            .map(|(x, y)| (x - y).abs())
            .fold(0.0, f64::max);
        let r = range(&oracle);
        assert!(
            diff <= 1e-4 * r,
            "wheelset {}: the force is {diff} N from the oracle's (range {r} N)",
            i + 1
        );
    }
}
