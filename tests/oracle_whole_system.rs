//! The paper's own verification, done independently (Section 6, Fig. 6): the whole vehicle and a
//! finite clamped track assembled into ONE dynamic-stiffness matrix — the 10 vehicle dofs, the
//! rail (w, θ) and the sleeper and ballast of every sleeper, the four contact springs `k_h` as
//! stiffness entries, and the irregularity as the force pair `+k_h r` on the wheelset and
//! `−N(ξ) k_h r` on the rail — solved directly at each frequency. Response PSDs are then formed
//! by the direct double sum over the four lagged inputs (eq. 4),
//! ```text
//!   S_y(ω) = Σ_j Σ_k H*_yj H_yk e^{iω(t_j − t_k)} S̃(ω),   S̃(ω) = S_r(ω/V)/V
//! ```
//! and set beside what the production path of railvib (`CoupledModel::psd`: the symplectic
//! track, receptance coupling, PEM) gives on the same frequencies.
//!
//! Nothing here calls railvib's numerics: the beam element, the vehicle matrices, the contact
//! constant, the spectrum of eq. 30 (the reading of docs/conventions.md: short-wave part per cycle/m), the block
//! tridiagonal elimination and the trapezoidal σ are all written below from the paper's
//! Tables 1–2 and Section 4.2. Only LAPACK-free complex arithmetic from `num-complex` is used.
//!
//! # Tolerances (c64 only: this is the oracle, and the production path is checked in c64)
//! The finite track differs from the infinite one by the waves reflected at its clamped ends.
//! At the paper's 20 m margins that is visible per frequency (bogie-1 acceleration already
//! differs by 9e-8 near 50 Hz); at 40 m the wheel forces differ by up to 7e-7 where their PSD is
//! three decades below its peak, near 500–600 Hz, where rail waves decay slowest; at
//! `MARGIN` = 80 m (about 150 spans beyond each outer wheel) it is below rounding, and
//! the measured worst differences are 1e-11 per frequency (the wheel forces at 0.5 Hz, where
//! u_rail + r − u_w ≪ r cancels three digits) and 3e-14 on σ. `PER_FREQUENCY` = 1e-9 and
//! `SIGMA` = 1e-10 leave two orders of magnitude for other machines' BLAS and rounding, and
//! would catch any modelling difference (a wrong sign, a missing factor, a wrong lag) by many
//! orders.
// index loops mirror the matrices' formulas
#![allow(clippy::needless_range_loop)]
use crate::common;
use common::independent::{eq30, hermite, Veh};
use num_complex::Complex64 as C;
use railvib::coupled::{CoupledModel, Response};
use railvib::irregularity::PaperComposite;
use railvib::track::TrackParams;
use railvib::vehicle::VehicleParams;
use std::f64::consts::PI;

/// Per-frequency relative difference allowed where a PSD is above 1e-3 of its own peak.
const PER_FREQUENCY: f64 = 1e-9;
/// Relative difference allowed on σ over the grid.
const SIGMA: f64 = 1e-10;
/// Margin of the finite track beyond the outer wheelsets, m.
const MARGIN: f64 = 80.0;

// ---------------------------------------------------------------------------------------------
// Small dense complex helpers (no LAPACK).
// ---------------------------------------------------------------------------------------------

pub(crate) type Mat = Vec<Vec<C>>;

pub(crate) fn zeros(r: usize, c: usize) -> Mat {
    vec![vec![C::new(0.0, 0.0); c]; r]
}

/// Solves `a x = b` (b with several columns) by Gaussian elimination with partial pivoting.
pub(crate) fn gauss(mut a: Mat, mut b: Mat) -> Mat {
    let n = a.len();
    let m = b[0].len();
    for col in 0..n {
        let p = (col..n)
            .max_by(|&i, &j| a[i][col].norm().total_cmp(&a[j][col].norm()))
            .unwrap();
        a.swap(col, p);
        b.swap(col, p);
        let piv = a[col][col];
        assert!(piv.norm() > 0.0, "singular pivot");
        for r in col + 1..n {
            let f = a[r][col] / piv;
            if f.norm() == 0.0 {
                continue;
            }
            for c in col..n {
                let v = a[col][c];
                a[r][c] -= f * v;
            }
            for c in 0..m {
                let v = b[col][c];
                b[r][c] -= f * v;
            }
        }
    }
    for col in (0..n).rev() {
        for c in 0..m {
            let mut s = b[col][c];
            for k in col + 1..n {
                s -= a[col][k] * b[k][c];
            }
            b[col][c] = s / a[col][col];
        }
    }
    b
}

pub(crate) fn matmul(a: &Mat, b: &Mat) -> Mat {
    let (n, k, m) = (a.len(), b.len(), b[0].len());
    let mut c = zeros(n, m);
    for i in 0..n {
        for l in 0..k {
            let x = a[i][l];
            if x.norm() == 0.0 {
                continue;
            }
            for j in 0..m {
                c[i][j] += x * b[l][j];
            }
        }
    }
    c
}

// ---------------------------------------------------------------------------------------------
// The whole system.
// ---------------------------------------------------------------------------------------------

/// The vehicle on a finite clamped track, one Euler–Bernoulli element per span; sleepers at
/// x = k l. Track dofs are numbered node by node, (w, θ, u_sleeper, u_ballast) for each inner
/// node; the two end nodes are clamped and carry no dofs.
struct Whole {
    veh: Veh,
    tp: TrackParams,
    /// number of spans
    spans: usize,
    /// element index (from `first`) and local offset of each contact
    contact: [(usize, f64); 4],
}

/// Frequency response of the whole system at one ω: the 10 vehicle displacements, the 4
/// wheelset–rail forces and the 4 rail displacements per unit r_j (columns j = 0..4).
struct Resp {
    h: [[C; 4]; 18],
}

impl Whole {
    fn new(v: &VehicleParams, tp: &TrackParams, x: [f64; 4], margin: f64) -> Self {
        let l = tp.sleeper_spacing;
        let lo = x.iter().copied().fold(f64::INFINITY, f64::min) - margin;
        let hi = x.iter().copied().fold(f64::NEG_INFINITY, f64::max) + margin;
        let first = (lo / l).floor() as i64;
        let last = (hi / l).ceil() as i64;
        let contact = x.map(|xi| {
            let e = (xi / l).floor() as i64;
            ((e - first) as usize, xi - e as f64 * l)
        });
        Whole {
            veh: Veh::from(v),
            tp: *tp,
            spans: (last - first) as usize,
            contact,
        }
    }

    /// Global track dof of local beam dof `d` (0: w, 1: θ) of node `k` (0..=spans), or None for
    /// the clamped end nodes.
    fn rail_dof(&self, k: usize, d: usize) -> Option<usize> {
        if k == 0 || k == self.spans {
            None
        } else {
            Some(4 * (k - 1) + d)
        }
    }

    fn solve(&self, omega: f64) -> Resp {
        let p = &self.tp;
        let l = p.sleeper_spacing;
        let ei = p.rail_bending_stiffness;
        let mr = p.rail_mass_per_length;
        let w2 = omega * omega;
        let e = C::from_polar(1.0, p.loss_angle);
        let kh = self.veh.kh();
        let inner = self.spans - 1;
        let nt = 4 * inner;
        // block tridiagonal track matrix: diag[k], upper[k] couples node k and k+1 (k over inner
        // nodes 0..inner)
        let mut diag = vec![[[C::new(0.0, 0.0); 4]; 4]; inner];
        let mut upper = vec![[[C::new(0.0, 0.0); 4]; 4]; inner.saturating_sub(1)];
        let add = |diag: &mut Vec<[[C; 4]; 4]>,
                   upper: &mut Vec<[[C; 4]; 4]>,
                   g1: usize,
                   g2: usize,
                   v: C| {
            let (n1, d1, n2, d2) = (g1 / 4, g1 % 4, g2 / 4, g2 % 4);
            if n1 == n2 {
                diag[n1][d1][d2] += v;
            } else if n2 == n1 + 1 {
                upper[n1][d1][d2] += v;
            } else if n1 == n2 + 1 {
                // stored once, as the transpose of upper (the matrix is complex symmetric)
            } else {
                panic!("not tridiagonal");
            }
        };
        // beam elements (consistent mass, the l of Section 4.2 included)
        let (a, b, c, d) = (
            12.0 * ei / l.powi(3),
            6.0 * ei / l.powi(2),
            4.0 * ei / l,
            2.0 * ei / l,
        );
        let ke = [[a, b, -a, b], [b, c, -b, d], [-a, -b, a, -b], [b, d, -b, c]];
        let f = mr * l / 420.0;
        let me = [
            [156.0, 22.0 * l, 54.0, -13.0 * l],
            [22.0 * l, 4.0 * l * l, 13.0 * l, -3.0 * l * l],
            [54.0, 13.0 * l, 156.0, -22.0 * l],
            [-13.0 * l, -3.0 * l * l, -22.0 * l, 4.0 * l * l],
        ];
        for el in 0..self.spans {
            let dofs = [
                self.rail_dof(el, 0),
                self.rail_dof(el, 1),
                self.rail_dof(el + 1, 0),
                self.rail_dof(el + 1, 1),
            ];
            for r in 0..4 {
                for s in 0..4 {
                    if let (Some(g1), Some(g2)) = (dofs[r], dofs[s]) {
                        add(
                            &mut diag,
                            &mut upper,
                            g1,
                            g2,
                            e * ke[r][s] - w2 * f * me[r][s],
                        );
                    }
                }
            }
        }
        // supports under every inner node: pad (rail w – sleeper), ballast (sleeper – ballast
        // mass), subgrade (ballast mass – ground)
        for node in diag.iter_mut() {
            let (kp, kb, kf) = (
                p.railpad_stiffness,
                p.ballast_stiffness,
                p.subgrade_stiffness,
            );
            node[0][0] += e * kp;
            node[0][2] -= e * kp;
            node[2][0] -= e * kp;
            node[2][2] += e * (kp + kb) - w2 * p.sleeper_mass;
            node[2][3] -= e * kb;
            node[3][2] -= e * kb;
            node[3][3] += e * (kb + kf) - w2 * p.ballast_mass;
        }
        // contacts: ½ k_h (Nᵀq − u_w)² adds k_h N Nᵀ on the rail and −k_h N between rail and
        // wheelset; the irregularity r_j is the force k_h r_j on wheelset j and −N k_h r_j on
        // the rail.
        let shapes: Vec<[(Option<usize>, f64); 4]> = self
            .contact
            .iter()
            .map(|&(el, xi)| {
                let n = hermite(xi, l);
                [
                    (self.rail_dof(el, 0), n[0]),
                    (self.rail_dof(el, 1), n[1]),
                    (self.rail_dof(el + 1, 0), n[2]),
                    (self.rail_dof(el + 1, 1), n[3]),
                ]
            })
            .collect();
        for sh in &shapes {
            for &(g1, n1) in sh {
                for &(g2, n2) in sh {
                    if let (Some(g1), Some(g2)) = (g1, g2) {
                        add(&mut diag, &mut upper, g1, g2, C::new(kh * n1 * n2, 0.0));
                    }
                }
            }
        }
        // right-hand sides of the track rows: 10 columns of the coupling to the vehicle dofs
        // (only the wheelset dofs 6..10 are coupled) and 4 columns of irregularity forces
        let ncols = 14;
        let mut rhs = zeros(nt, ncols);
        for (j, sh) in shapes.iter().enumerate() {
            for &(g, n) in sh {
                if let Some(g) = g {
                    // coupling K_tv = −k_h N (column of wheelset j)
                    rhs[g][6 + j] += C::new(-kh * n, 0.0);
                    // load −N k_h r_j
                    rhs[g][10 + j] += C::new(-kh * n, 0.0);
                }
            }
        }
        // block Thomas elimination of the track: X = A⁻¹ rhs
        let x = block_thomas(&diag, &upper, &rhs);
        // vehicle block with contact springs
        let kv = self.veh.suspension(self.veh.kc, self.veh.kt);
        let cv = self.veh.suspension(self.veh.cc, self.veh.ct);
        let mv = self.veh.mass();
        let mut sv = zeros(10, 10);
        for r in 0..10 {
            for s in 0..10 {
                sv[r][s] = C::new(kv[r][s], omega * cv[r][s]);
            }
            sv[r][r] -= C::new(w2 * mv[r], 0.0);
        }
        for j in 0..4 {
            sv[6 + j][6 + j] += C::new(kh, 0.0);
        }
        // Schur complement: (C − Bᵀ A⁻¹ B) u_v = b_v − Bᵀ A⁻¹ b_t, B = rhs[:, 0..10]
        let mut bv = zeros(10, 4);
        for j in 0..4 {
            bv[6 + j][j] = C::new(kh, 0.0);
        }
        for r in 0..10 {
            for g in 0..nt {
                let brg = rhs[g][r];
                if brg.norm() == 0.0 {
                    continue;
                }
                for s in 0..10 {
                    sv[r][s] -= brg * x[g][s];
                }
                for j in 0..4 {
                    bv[r][j] -= brg * x[g][10 + j];
                }
            }
        }
        let uv = gauss(sv, bv);
        // track response q = X_b − X_B u_v at the contacts
        let xb: Mat = (0..nt).map(|g| x[g][..10].to_vec()).collect();
        let xbu = matmul(&xb, &uv);
        let mut h = [[C::new(0.0, 0.0); 4]; 18];
        for j in 0..4 {
            for r in 0..10 {
                h[r][j] = uv[r][j];
            }
            for (i, sh) in shapes.iter().enumerate() {
                let mut ut = C::new(0.0, 0.0);
                for &(g, n) in sh {
                    if let Some(g) = g {
                        ut += (x[g][10 + j] - xbu[g][j]) * n;
                    }
                }
                let r = if i == j { 1.0 } else { 0.0 };
                h[10 + i][j] = (ut + r - uv[6 + i][j]) * kh;
                h[14 + i][j] = ut;
            }
        }
        Resp { h }
    }
}

/// Solves the complex-symmetric block tridiagonal system (diagonal blocks `diag`, super-diagonal
/// blocks `upper`, sub-diagonal blocks their transposes) for every column of `rhs`.
pub(crate) fn block_thomas(diag: &[[[C; 4]; 4]], upper: &[[[C; 4]; 4]], rhs: &Mat) -> Mat {
    let nb = diag.len();
    let m = rhs[0].len();
    let to_mat = |b: &[[C; 4]; 4]| -> Mat { b.iter().map(|r| r.to_vec()).collect() };
    let transpose =
        |b: &[[C; 4]; 4]| -> Mat { (0..4).map(|r| (0..4).map(|c| b[c][r]).collect()).collect() };
    // forward: D'_k = D_k − L_k D'_{k−1}⁻¹ U_{k−1}, y_k = b_k − L_k D'_{k−1}⁻¹ y_{k−1}
    let mut dinv_u: Vec<Mat> = Vec::with_capacity(nb);
    let mut y: Vec<Mat> = Vec::with_capacity(nb);
    let mut dprime: Vec<Mat> = Vec::with_capacity(nb);
    for k in 0..nb {
        let mut dk = to_mat(&diag[k]);
        let mut bk: Mat = (0..4).map(|r| rhs[4 * k + r].clone()).collect();
        if k > 0 {
            let lk = transpose(&upper[k - 1]);
            let t = matmul(&lk, &dinv_u[k - 1]);
            let ty = matmul(&lk, &y[k - 1]);
            for r in 0..4 {
                for c in 0..4 {
                    dk[r][c] -= t[r][c];
                }
                for c in 0..m {
                    bk[r][c] -= ty[r][c];
                }
            }
        }
        // solve D'_k [Z, w] = [U_k, b_k]
        let mut both = zeros(4, 4 + m);
        for r in 0..4 {
            if k + 1 < nb {
                for c in 0..4 {
                    both[r][c] = upper[k][r][c];
                }
            }
            for c in 0..m {
                both[r][4 + c] = bk[r][c];
            }
        }
        let sol = gauss(dk.clone(), both);
        dinv_u.push(sol.iter().map(|r| r[..4].to_vec()).collect());
        y.push(sol.iter().map(|r| r[4..].to_vec()).collect());
        dprime.push(dk);
    }
    // backward: x_k = y_k − D'_k⁻¹ U_k x_{k+1}
    let mut x = zeros(4 * nb, m);
    for k in (0..nb).rev() {
        let mut xk = y[k].clone();
        if k + 1 < nb {
            let next: Mat = (0..4).map(|r| x[4 * (k + 1) + r].clone()).collect();
            let t = matmul(&dinv_u[k], &next);
            for r in 0..4 {
                for c in 0..m {
                    xk[r][c] -= t[r][c];
                }
            }
        }
        for r in 0..4 {
            x[4 * k + r] = xk[r].clone();
        }
    }
    x
}

/// The auto-PSD (per rad/s) of output row `row` by the direct sum over the four lagged inputs.
fn direct_sum(h: &[[C; 4]; 18], row: usize, omega: f64, lags: &[f64; 4], s: f64) -> f64 {
    let mut acc = C::new(0.0, 0.0);
    for j in 0..4 {
        for k in 0..4 {
            acc += h[row][j].conj() * h[row][k] * C::from_polar(1.0, omega * (lags[j] - lags[k]));
        }
    }
    acc.re * s
}

fn trapezoid(x: &[f64], y: &[f64]) -> f64 {
    (1..x.len())
        .map(|i| 0.5 * (x[i] - x[i - 1]) * (y[i] + y[i - 1]))
        .sum()
}

/// The outputs compared: every vehicle acceleration, every per-wheel force, every rail
/// displacement under a wheel; with the oracle's row and the factor on |H r̃|².
/// A response, its row of the oracle's transfer and the factor on |H r̃|².
type Output = (Response, usize, fn(f64) -> f64);

fn outputs() -> Vec<Output> {
    let mut v: Vec<Output> = Vec::new();
    for i in 0..10 {
        v.push((Response::Acceleration(i), i, |w| w.powi(4)));
    }
    for i in 0..4 {
        v.push((Response::WheelForce(i), 10 + i, |_| 0.25));
    }
    for i in 0..4 {
        v.push((Response::RailDisplacement(i), 14 + i, |_| 1.0));
    }
    v
}

/// The whole-system oracle against railvib's production path on `f_hz` for the vehicle `v` on
/// the paper's track, wheelset 1 at `x1` (m), at `speed` (m/s).
fn compare(v: &VehicleParams, x1: f64, speed: f64, f_hz: &[f64]) {
    let tp = TrackParams::default();
    let model = CoupledModel::<railvib::c64>::new(v, &tp, x1).unwrap();
    let x = model.wheel_positions();
    let whole = Whole::new(v, &tp, x, MARGIN);
    let lags = whole.veh.distances().map(|d| d / speed);
    let outs = outputs();
    let responses: Vec<Response> = outs.iter().map(|o| o.0).collect();
    let got = model
        .psd(&PaperComposite::new(), speed, f_hz, &responses)
        .unwrap()
        .psds;
    let omega: Vec<f64> = f_hz.iter().map(|f| 2.0 * PI * f).collect();
    let mut oracle = vec![vec![0.0; f_hz.len()]; outs.len()];
    for (k, &w) in omega.iter().enumerate() {
        let r = whole.solve(w);
        let s = eq30(w / speed) / speed;
        for (o, (_, row, factor)) in outs.iter().enumerate() {
            oracle[o][k] = direct_sum(&r.h, *row, w, &lags, s) * factor(w);
        }
    }
    for (o, (resp, _, _)) in outs.iter().enumerate() {
        let peak = oracle[o].iter().copied().fold(0.0, f64::max);
        let mut worst = (0.0, 0.0);
        for k in 0..f_hz.len() {
            let (a, b) = (got[o].values[k], oracle[o][k]);
            if b > 1e-3 * peak {
                let d = (a - b).abs() / b;
                if d > worst.0 {
                    worst = (d, f_hz[k]);
                }
            }
        }
        if std::env::var_os("RAILVIB_ORACLE_REPORT").is_some() {
            eprintln!("{resp:?}: worst {:.2e} at {:.2} Hz", worst.0, worst.1);
        }
        assert!(
            worst.0 < PER_FREQUENCY,
            "{resp:?}: per-frequency difference {:.2e} at {:.3} Hz (x1 = {x1} m, V = {speed} m/s)",
            worst.0,
            worst.1
        );
        let (sa, sb) = (
            trapezoid(&omega, &got[o].values).sqrt(),
            trapezoid(&omega, &oracle[o]).sqrt(),
        );
        let d = (sa - sb).abs() / sb;
        if std::env::var_os("RAILVIB_ORACLE_REPORT").is_some() {
            eprintln!("{resp:?}: sigma diff {d:.2e}");
        }
        assert!(d < SIGMA, "{resp:?}: sigma {sa} vs oracle {sb} ({d:.2e})");
    }
}

/// A grid over the paper's band: 80 log-spaced points below 5 Hz (the body's fine structure),
/// then every 0.75 Hz to 1000 Hz. Both sides are evaluated on the same points, so the
/// comparison of σ is like for like; the grid need not converge σ.
fn grid() -> Vec<f64> {
    let mut f = railvib_free_log_grid(0.5, 5.0, 80);
    let mut x = 5.0;
    while x < 1000.0 {
        f.push(x);
        x += 0.75;
    }
    f.push(1000.0);
    f
}

fn railvib_free_log_grid(a: f64, b: f64, n: usize) -> Vec<f64> {
    (0..n)
        .map(|i| a * (b / a).powf(i as f64 / n as f64))
        .collect()
}

/// The paper's case (Fig. 6): 100 km/h, wheelset 1 at mid-span.
#[test]
fn whole_system_fem_matches_the_production_path_papers_case() {
    compare(&VehicleParams::default(), 0.27, 100.0 / 3.6, &every(1));
}

/// The grid, or every `k`-th point of it; mutation runs (`RAILVIB_MUTANTS` set, see
/// docs/mutation-testing.md) take every fourth point more, to keep each mutant's run short.
fn every(k: usize) -> Vec<f64> {
    let k = if std::env::var_os("RAILVIB_MUTANTS").is_some() {
        4 * k
    } else {
        k
    };
    grid().into_iter().step_by(k).collect()
}

/// Two wheelsets in one span (a 0.4 m wheelbase) at 160 km/h: the contact pairs share an
/// element, so the coupling between them is local, not through propagation.
#[test]
fn whole_system_fem_matches_the_production_path_two_wheels_in_one_span() {
    let v = VehicleParams {
        half_wheelbase: 0.2,
        ..VehicleParams::default()
    };
    compare(&v, 0.05, 160.0 / 3.6, &every(3));
}
