//! The vehicle of the time domain: any [`LinearVehicle`]'s `M`, `C`, `K` (row-major, `n × n`),
//! its `W` contacts (dof `c_j`, Hertz spring `k_j`, static load `P_j`, distance `d_j`) and its
//! named outputs, with the products and the output evaluation that every step needs.
//!
//! # The Hertz law of a contact from its data
//! A contact's linearised spring is the tangent of Hertz's law `F = P (δ/δ_s)^{3/2}` at its
//! static load `P` (the total force on the contact, N, compression positive) and static
//! compression `δ_s`: `k = 3P / (2δ_s)`, so `δ_s = 3P / (2k)` (m). For the paper's wheelset of
//! two wheels of `P_0` each on `f = (δ/G)^{3/2}`, `P = 2P_0` and `k = 3P_0^{1/3}/G`, so
//! `δ_s = G P_0^{2/3}`, Table 1's: the law needs no data beyond the vehicle's.

use crate::error::{Error, Result};
use crate::vehicle::{LinearVehicle, Output, OutputKind, Quantity};
use ndarray::Array2;

/// A [`LinearVehicle`] as the time domain steps it.
#[derive(Debug, Clone)]
pub(super) struct VehicleData {
    /// Number of dofs `n`.
    pub(super) n: usize,
    /// `M`, `C`, `K`, row-major.
    pub(super) m: Vec<f64>,
    pub(super) c: Vec<f64>,
    pub(super) k: Vec<f64>,
    /// The dof `c_j` of each contact.
    pub(super) dofs: Vec<usize>,
    /// The contact springs `k_j`, N/m.
    pub(super) kh: Vec<f64>,
    /// The static contact loads `P_j`, N (compression positive).
    pub(super) loads: Vec<f64>,
    /// The static Hertz compressions `δ_s,j = 3 P_j / (2 k_j)`, m (module docs).
    pub(super) delta_s: Vec<f64>,
    /// The named outputs.
    pub(super) outputs: Vec<Output>,
}

impl VehicleData {
    /// The data of `v`.
    ///
    /// # Errors
    /// [`Error::InvalidInput`] naming `contacts` for a vehicle without contact (`W = 0`: the
    /// track would not carry it).
    pub(super) fn new(v: &LinearVehicle) -> Result<Self> {
        if v.wheels() == 0 {
            return Err(Error::InvalidInput {
                name: "contacts",
                reason: "0 contacts (W = 0): the time domain couples a vehicle to the track \
                         through its wheel-rail contacts, at least one"
                    .into(),
            });
        }
        let flat = |a: &Array2<f64>| a.iter().copied().collect::<Vec<f64>>();
        let cs = v.contacts();
        let loads = v.static_loads().to_vec();
        let kh: Vec<f64> = cs.iter().map(|c| c.stiffness).collect();
        Ok(Self {
            n: v.dofs(),
            m: flat(v.mass()),
            c: flat(v.damping()),
            k: flat(v.stiffness()),
            dofs: cs.iter().map(|c| c.dof).collect(),
            delta_s: loads.iter().zip(&kh).map(|(p, k)| 1.5 * p / k).collect(),
            kh,
            loads,
            outputs: v.outputs().to_vec(),
        })
    }

    /// Number of contacts `W`.
    pub(super) fn wheels(&self) -> usize {
        self.dofs.len()
    }

    /// The effective stiffness `A_vv = K + 2/h C + 4/h² M` of step `h` (s).
    pub(super) fn effective(&self, h: f64) -> Array2<f64> {
        let n = self.n;
        Array2::from_shape_fn((n, n), |(r, c)| {
            let i = r * n + c;
            self.k[i] + 2.0 / h * self.c[i] + 4.0 / (h * h) * self.m[i]
        })
    }

    /// `y = M xm + C xc` (each row's terms in column order).
    pub(super) fn apply_mass_damping(&self, xm: &[f64], xc: &[f64], y: &mut [f64]) {
        let n = self.n;
        for (r, yr) in y.iter_mut().enumerate().take(n) {
            let (m, c) = (&self.m[r * n..(r + 1) * n], &self.c[r * n..(r + 1) * n]);
            *yr = (0..n).map(|k| m[k] * xm[k] + c[k] * xc[k]).sum();
        }
    }

    /// The named outputs into `out` (one per output) from the vehicle's displacements `u`
    /// (about its static equilibrium), velocities `v` and accelerations `a`, and the contact
    /// forces `forces` (N).
    pub(super) fn outputs_into(
        &self,
        u: &[f64],
        v: &[f64],
        a: &[f64],
        forces: &[f64],
        out: &mut [f64],
    ) {
        for (o, y) in self.outputs.iter().zip(out.iter_mut()) {
            *y = match &o.kind {
                OutputKind::Motion {
                    combination,
                    quantity,
                } => {
                    let x = match quantity {
                        Quantity::Displacement => u,
                        Quantity::Velocity => v,
                        Quantity::Acceleration => a,
                    };
                    combination.iter().map(|&(d, c)| c * x[d]).sum()
                }
                OutputKind::ContactForce { contact, scale } => scale * forces[*contact],
            };
        }
    }

    /// The names of a run's series: every named output, then `contact j force` (N, j from 1),
    /// as [`crate::coupled::VehicleTrackModel::psd`] names them.
    pub(super) fn series_names(&self) -> Vec<String> {
        self.outputs
            .iter()
            .map(|o| o.name.clone())
            .chain((1..=self.wheels()).map(|j| format!("contact {j} force")))
            .collect()
    }
}

/// The inverse of a small dense matrix (`n × n`, the vehicle's), row-major, by Gauss–Jordan
/// elimination with partial pivoting; a zero or non-finite pivot is an [`Error::Singular`]
/// naming `what`.
///
/// Not LAPACK's `getrf`/`getri` (`ndarray_linalg::Inverse`), by measurement: the paper's
/// histories must stay within 1e-12 of what this code gave before the time domain took any
/// vehicle (`tests/vehicle_time.rs`), and LAPACK's inverse of the same Schur complement,
/// equally accurate, moved them by up to 4.7e-11 of a history's largest value (the
/// accelerations are differences of displacements scaled by `4/h²`, so an inverse's last
/// bits show there) and a Monte Carlo σ by 1.4e-12. Once per system, so its cost does not
/// matter.
pub(super) fn inverse(a: &Array2<f64>, what: &'static str) -> Result<Vec<f64>> {
    let n = a.nrows();
    let mut m = a.clone();
    let mut inv = Array2::<f64>::eye(n);
    for k in 0..n {
        let p = (k..n)
            .max_by(|&i, &j| m[[i, k]].abs().total_cmp(&m[[j, k]].abs()))
            .unwrap_or(k);
        if !(m[[p, k]].abs() > 0.0 && m[[p, k]].is_finite()) {
            return Err(Error::Singular { what, omega: 0.0 });
        }
        for c in 0..n {
            m.swap([k, c], [p, c]);
            inv.swap([k, c], [p, c]);
        }
        let d = m[[k, k]];
        for c in 0..n {
            m[[k, c]] /= d;
            inv[[k, c]] /= d;
        }
        for r in 0..n {
            if r != k {
                let l = m[[r, k]];
                if l != 0.0 {
                    for c in 0..n {
                        m[[r, c]] -= l * m[[k, c]];
                        inv[[r, c]] -= l * inv[[k, c]];
                    }
                }
            }
        }
    }
    if inv.iter().all(|x| x.is_finite()) {
        Ok(inv.iter().copied().collect())
    } else {
        Err(Error::Singular { what, omega: 0.0 })
    }
}

/// Solves the `w × w` system `a x = b` (`a` row-major, overwritten; `b` overwritten by `x`)
/// by Gaussian elimination with partial pivoting.
///
/// Not LAPACK's `dgesv`, by measurement: one call through `ndarray_linalg` (its allocations
/// included) costs about 1.0 µs for a 4 × 4 (benchmark `time_domain/lapack_solve_4x4`, loaded
/// 2-core machine), and Hertz's law makes `W` solves for `C⁻¹` and one a Newton iteration,
/// at least five a step of the paper's vehicle: 5 µs or more of a 38 µs step
/// (`time_domain/contact_step_fixed_hertz_20m`), where this elimination costs tens of ns.
///
/// # Errors
/// [`Error::Singular`] naming the contact compliance on a zero or non-finite pivot.
pub(super) fn solve_dense(a: &mut [f64], b: &mut [f64], w: usize) -> Result<()> {
    for k in 0..w {
        let p = (k..w)
            .max_by(|&i, &j| a[i * w + k].abs().total_cmp(&a[j * w + k].abs()))
            .unwrap_or(k);
        let pivot = a[p * w + k];
        if !(pivot.abs() > 0.0 && pivot.is_finite()) {
            return Err(Error::Singular {
                what: "contact compliance of the time step",
                omega: 0.0,
            });
        }
        if p != k {
            for c in 0..w {
                a.swap(k * w + c, p * w + c);
            }
            b.swap(k, p);
        }
        for r in k + 1..w {
            let l = a[r * w + k] / a[k * w + k];
            for c in k..w {
                a[r * w + c] -= l * a[k * w + c];
            }
            b[r] -= l * b[k];
        }
    }
    for k in (0..w).rev() {
        let s: f64 = (k + 1..w).map(|c| a[k * w + c] * b[c]).sum();
        b[k] = (b[k] - s) / a[k * w + k];
    }
    Ok(())
}

/// The contacts' track coordinates `x` (m) for `w` contacts on spans of `l` m.
///
/// # Errors
/// [`Error::InvalidInput`] naming `contact_positions` for a count other than `w`;
/// [`Error::InvalidParameter`] naming `contact_position` for a position not finite or beyond
/// [`crate::coupled::MAX_CELL_INDEX`] spans from 0.
pub(super) fn check_positions(x: &[f64], w: usize, l: f64) -> Result<()> {
    if x.len() != w {
        return Err(Error::InvalidInput {
            name: "contact_positions",
            reason: format!("{} positions for {w} contacts (one per contact)", x.len()),
        });
    }
    match x
        .iter()
        .find(|xi| !(xi.is_finite() && (*xi / l).abs() <= crate::coupled::MAX_CELL_INDEX))
    {
        Some(&xi) => Err(Error::InvalidParameter {
            name: "contact_position",
            value: xi,
            allowed: "finite and within 1e12 sleeper spacings of x = 0 (m)",
        }),
        None => Ok(()),
    }
}
