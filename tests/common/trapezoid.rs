//! A trapezoid oracle of σ that shares no code with `coupled::filon`: one-sided PSDs per
//! rad/s, given at the oracle's own frequencies, integrated by the trapezoidal rule in a
//! variable `u` with `du/df = 1/(ρ f) + 1/Δ + Σ_p (N/π) γ_p/((f − f_p)² + γ_p²)` (relative
//! steps at low frequency, steps below the lags' ripple at high frequency, `N` points across
//! each lightly damped peak of the vehicle, from its own state matrix built here), on 4N, 2N
//! and N intervals of one grid, extrapolated by Romberg's rule, the grid broken at the
//! spectrum's jumps. Used by tests/vehicle_sigma.rs and proptests/vehicle_sigma_props.rs.
#![allow(dead_code)]

use ndarray::Array2;
use railvib::irregularity::IrregularitySpectrum;
use railvib::vehicle::LinearVehicle;
use std::f64::consts::PI;

/// Where the oracle's grid is fine: relative steps `rho`, absolute steps `delta`, and about
/// `per_peak` points within each peak `(f_p, γ_p)` (Hz) of `peaks`.
pub struct Fineness {
    /// Relative step at low frequency.
    pub rho: f64,
    /// Absolute step at high frequency, Hz.
    pub delta: f64,
    /// `(f_p, γ_p)`, Hz.
    pub peaks: Vec<(f64, f64)>,
    /// Points across each peak.
    pub per_peak: f64,
}

impl Fineness {
    /// `u(f)`.
    pub fn u(&self, f: f64) -> f64 {
        f.ln() / self.rho
            + f / self.delta
            + self
                .peaks
                .iter()
                .map(|&(fp, g)| self.per_peak / PI * ((f - fp) / g).atan())
                .sum::<f64>()
    }

    /// `du/df`.
    pub fn du(&self, f: f64) -> f64 {
        1.0 / (self.rho * f)
            + 1.0 / self.delta
            + self
                .peaks
                .iter()
                .map(|&(fp, g)| self.per_peak / (PI * g) / (1.0 + ((f - fp) / g).powi(2)))
                .sum::<f64>()
    }
}

/// The lightly damped peaks `(f_n, ζ f_n)` (Hz, ζ < 0.05) of `v` on its contact springs over
/// rigid rails, from the eigenvalues of its state matrix built here.
pub fn peaks(v: &LinearVehicle) -> Vec<(f64, f64)> {
    use ndarray_linalg::{EigVals, Inverse};
    let n = v.dofs();
    let mut k = v.stiffness().clone();
    for c in v.contacts() {
        k[[c.dof, c.dof]] += c.stiffness;
    }
    let minv = v.mass().inv().unwrap();
    let (mk, mc) = (minv.dot(&k), minv.dot(v.damping()));
    let mut a = Array2::<f64>::zeros((2 * n, 2 * n));
    for i in 0..n {
        a[[i, n + i]] = 1.0;
        for j in 0..n {
            a[[n + i, j]] = -mk[[i, j]];
            a[[n + i, n + j]] = -mc[[i, j]];
        }
    }
    a.eigvals()
        .unwrap()
        .iter()
        .filter(|l| l.im > 0.0 && -l.re / l.norm() < 0.05)
        .map(|l| (l.norm() / (2.0 * PI), -l.re / (2.0 * PI)))
        .collect()
}

/// The oracle's grid of `u` on `[a, b]` (Hz): `m + 1` frequencies equally spaced in `u`
/// (`m` a multiple of 4), by Newton's method from the previous point.
pub fn grid(fine: &Fineness, a: f64, b: f64, per_unit: f64) -> (Vec<f64>, f64) {
    let (ua, ub) = (fine.u(a), fine.u(b));
    let n = (((ub - ua) * per_unit / 4.0).ceil() as usize).max(2);
    let m = 4 * n;
    let du = (ub - ua) / m as f64;
    let mut f = Vec::with_capacity(m + 1);
    let mut x = a;
    for k in 0..=m {
        let target = ua + k as f64 * du;
        for _ in 0..60 {
            let step = (fine.u(x) - target) / fine.du(x);
            x -= step;
            if step.abs() < 1e-15 * x {
                break;
            }
        }
        f.push(if k == 0 {
            a
        } else if k == m {
            b
        } else {
            x
        });
    }
    (f, du)
}

/// The trapezoid of one-sided PSDs per rad/s, `psds(f)[r][i]` at the grid's frequencies,
/// over `[f0, f1]` (Hz, broken at the spectrum's jumps at `speed`), per row: the Romberg
/// value of the 4N, 2N and N interval rules, and its last correction (its error estimate).
/// `per_unit` scales the grid (1: one interval per unit of `u`).
pub fn trapezoid(
    spectrum: &dyn IrregularitySpectrum,
    speed: f64,
    (f0, f1): (f64, f64),
    fine: &Fineness,
    per_unit: f64,
    psds: &dyn Fn(&[f64]) -> Vec<Vec<f64>>,
) -> Vec<(f64, f64)> {
    let mut edges = vec![f0, f1];
    edges.extend(
        spectrum
            .breakpoints()
            .iter()
            .map(|om| om * speed / (2.0 * PI))
            .filter(|&f| f > f0 && f < f1),
    );
    edges.sort_by(f64::total_cmp);
    let mut total: Vec<(f64, f64)> = Vec::new();
    for w in edges.windows(2) {
        let (a, b) = (w[0] * (1.0 + 1e-12), w[1] * (1.0 - 1e-12));
        let (f, du) = grid(fine, a, b, per_unit);
        let m = f.len() - 1;
        let rows = psds(&f);
        total.resize(rows.len(), (0.0, 0.0));
        for (r, values) in rows.iter().enumerate() {
            // ∫ S(ω) dω = ∫ S(ω(u)) 2π f'(u) du
            let g: Vec<f64> = f
                .iter()
                .zip(values)
                .map(|(&fk, &s)| s * 2.0 * PI / fine.du(fk))
                .collect();
            let trap = |stride: usize| {
                let h = du * stride as f64;
                let inner: f64 = (stride..m).step_by(stride).map(|k| g[k]).sum();
                h * (0.5 * (g[0] + g[m]) + inner)
            };
            let (t1, t2, t4) = (trap(4), trap(2), trap(1));
            let (r1, r2) = ((4.0 * t2 - t1) / 3.0, (4.0 * t4 - t2) / 3.0);
            let best = (16.0 * r2 - r1) / 15.0;
            total[r].0 += best;
            total[r].1 += (best - r2).abs();
        }
    }
    total
}
