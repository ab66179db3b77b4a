//! The first path of a [`LinearVehicle`]: the rigid track with `W` lagged coherent inputs.
//!
//! On a rigid track the rail does not move; contact `j` is its spring `k_j` over the
//! irregularity `r_j` under it. The contact forces `f_j = k_j (r_j − u_{c_j})` load the vehicle,
//! so that (module [`super::linear`])
//! ```text
//!   D(ω) u = E K_h r,     D(ω) = K + iω C − ω² M + E K_h Eᵀ
//! ```
//! and the transfer from the `W` inputs to the dofs is `H_u = D⁻¹ E K_h` (`n × W`). An output
//! row is `(iω)^p aᵀ H_u` for a motion, `σ k_j (e_jᵀ − e_{c_j}ᵀ H_u)` for a contact force.
//!
//! The inputs are one irregularity seen by every wheel: `r_j(t) = r(t − t_j)`, `t_j = d_j / V`,
//! fully coherent with the input PSD matrix `S_in[j,k] = e^{iω(t_j − t_k)} S̃(ω)`
//! ([`crate::pem`], eq. 3). PEM (eqs 5, 6) solves one load case per frequency, the pseudo
//! excitation `r̃_j = e^{−iω t_j} √S̃`: `ỹ = H r̃` and the auto-PSD of output `r` is `|ỹ_r|²`,
//! equal to `(H* S_in Hᵀ)_rr`.
//!
//! This is the rigid track of [`crate::coupled::TrackModel::Rigid`] for any vehicle: the same
//! numbers for the paper's vehicle ([`super::layouts::paper`]), by a dense LU of `D` instead
//! of the 10-dof model's fixed-size Schur complement.

use super::linear::{LinearVehicle, OutputKind};
use crate::error::{Error, Result};
use crate::irregularity::IrregularitySpectrum;
use crate::scalar::{re, to_f64, Field};
use crate::stats::Psd;
use ndarray::{Array1, Array2};
use ndarray_linalg::{FactorizeInto, Solve};

/// The transfer of a vehicle on the rigid track at one frequency.
#[derive(Debug, Clone)]
pub struct RigidTransfer<A: Field> {
    /// Angular frequency, rad/s.
    pub omega: f64,
    /// `H_u`, `n × W`: dof displacement (m or rad) per metre of irregularity under each wheel.
    pub dofs: Array2<A>,
    /// One row per output of the vehicle ([`LinearVehicle::outputs`]), `outputs × W`, in the
    /// output's unit per metre of irregularity.
    pub outputs: Array2<A>,
}

/// `(iω)^p`.
pub(crate) fn derivative<A: Field>(omega: f64, p: i32) -> A {
    match p {
        0 => A::one(),
        1 => A::complex(re::<A>(0.0), re::<A>(omega)),
        _ => A::from_real(re::<A>(-omega * omega)),
    }
}

impl LinearVehicle {
    /// The LU factors of `D(ω)`, a singular one named.
    fn factor<A: Field>(
        &self,
        omega: f64,
    ) -> Result<ndarray_linalg::LUFactorized<ndarray::OwnedRepr<A>>> {
        self.dynamic_stiffness_on_contacts::<A>(omega)
            .factorize_into()
            .map_err(|_| Error::Singular {
                what: "vehicle dynamic stiffness on its contact springs",
                omega,
            })
    }

    /// The output rows for the dof responses `u` (`n × q`) to the contact inputs `r`
    /// (`W × q`): each column one load case.
    fn output_rows<A: Field>(&self, omega: f64, u: &Array2<A>, r: &Array2<A>) -> Array2<A> {
        let q = u.ncols();
        let mut y = Array2::<A>::zeros((self.outputs().len(), q));
        for (row, o) in self.outputs().iter().enumerate() {
            match &o.kind {
                OutputKind::Motion {
                    combination,
                    quantity,
                } => {
                    let d = derivative::<A>(omega, quantity.order());
                    for col in 0..q {
                        let s = combination.iter().fold(A::zero(), |s, &(dof, a)| {
                            s + u[[dof, col]].mul_real(re::<A>(a))
                        });
                        y[[row, col]] = s * d;
                    }
                }
                OutputKind::ContactForce { contact, scale } => {
                    let c = &self.contacts()[*contact];
                    let ks = re::<A>(c.stiffness * scale);
                    for col in 0..q {
                        y[[row, col]] = (r[[*contact, col]] - u[[c.dof, col]]).mul_real(ks);
                    }
                }
            }
        }
        y
    }

    fn check_omega(omega: f64) -> Result<()> {
        crate::error::positive("omega", omega).map(|_| ())
    }

    /// The transfer on the rigid track at `omega` (rad/s, finite and > 0): one column per
    /// contact (module docs).
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] naming `omega`; [`Error::Singular`] at a singular `D(ω)`;
    /// [`Error::NonFinite`] when the result overflows.
    pub fn rigid_track_transfer<A: Field>(&self, omega: f64) -> Result<RigidTransfer<A>> {
        Self::check_omega(omega)?;
        let (n, w) = (self.dofs(), self.wheels());
        let lu = self.factor::<A>(omega)?;
        let mut dofs = Array2::<A>::zeros((n, w));
        for (j, c) in self.contacts().iter().enumerate() {
            let mut b = Array1::<A>::zeros(n);
            b[c.dof] = A::from_real(re::<A>(c.stiffness));
            let x = lu.solve_into(b).map_err(|_| Error::Singular {
                what: "vehicle dynamic stiffness on its contact springs",
                omega,
            })?;
            dofs.column_mut(j).assign(&x);
        }
        let eye = Array2::from_shape_fn((w, w), |(i, j)| if i == j { A::one() } else { A::zero() });
        let outputs = self.output_rows(omega, &dofs, &eye);
        if !(crate::linalg::all_finite(&dofs) && crate::linalg::all_finite(&outputs)) {
            return Err(Error::NonFinite {
                what: "rigid-track transfer",
                omega,
            });
        }
        Ok(RigidTransfer {
            omega,
            dofs,
            outputs,
        })
    }

    /// The outputs' complex responses `ỹ = H r̃` to one harmonic excitation `pseudo` (m per
    /// contact, e.g. the pseudo excitation of eq. 5) at `omega` (rad/s, > 0): one solve of
    /// `D u = E K_h r̃` (PEM's single load case, eq. 6).
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] naming `omega`; [`Error::InvalidInput`] naming `pseudo` for
    /// a wrong length or a non-finite amplitude; otherwise as
    /// [`rigid_track_transfer`](Self::rigid_track_transfer).
    pub fn rigid_track_response<A: Field>(&self, omega: f64, pseudo: &[A]) -> Result<Vec<A>> {
        Self::check_omega(omega)?;
        let w = self.wheels();
        check_pseudo(pseudo, w)?;
        let lu = self.factor::<A>(omega)?;
        let mut b = Array1::<A>::zeros(self.dofs());
        for (c, &p) in self.contacts().iter().zip(pseudo) {
            b[c.dof] += p.mul_real(re::<A>(c.stiffness));
        }
        let u = lu.solve_into(b).map_err(|_| Error::Singular {
            what: "vehicle dynamic stiffness on its contact springs",
            omega,
        })?;
        let u = u.insert_axis(ndarray::Axis(1));
        let r = Array1::from(pseudo.to_vec()).insert_axis(ndarray::Axis(1));
        let y = self.output_rows(omega, &u, &r);
        if !crate::linalg::all_finite(&y) {
            return Err(Error::NonFinite {
                what: "rigid-track pseudo response",
                omega,
            });
        }
        Ok(y.column(0).to_vec())
    }

    /// One-sided PSDs (per rad/s) of every output on the rigid track, on the frequencies
    /// `f_hz` (Hz, finite, > 0, strictly ascending) at speed `speed` (m/s) under `spectrum`,
    /// by PEM (module docs): `S_r(ω) = |ỹ_r|²`, `r̃_j = e^{−iω t_j} √S̃(ω)`, `t_j = d_j / V`.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] naming `speed` or `f_hz`; a numerical failure at the first
    /// frequency that fails, as [`rigid_track_response`](Self::rigid_track_response).
    pub fn rigid_track_psd<A: Field>(
        &self,
        spectrum: &dyn IrregularitySpectrum,
        speed: f64,
        f_hz: &[f64],
    ) -> Result<Vec<Psd>> {
        let lags = self.lags(speed)?;
        crate::coupled::sweep::check_grid(f_hz)?;
        let ones = vec![1.0; lags.len()];
        let omega: Vec<f64> = f_hz
            .iter()
            .map(|f| 2.0 * std::f64::consts::PI * f)
            .collect();
        let mut values = vec![Vec::with_capacity(f_hz.len()); self.outputs().len()];
        for &w in &omega {
            let s = spectrum.temporal_psd(w, speed);
            let pseudo = crate::pem::pseudo_excitation::<A>(w, &lags, &ones, s).to_vec();
            let y = self.rigid_track_response(w, &pseudo)?;
            for (v, yr) in values.iter_mut().zip(&y) {
                let p = to_f64::<A>(yr.square());
                if !p.is_finite() {
                    return Err(Error::NonFinite {
                        what: "rigid-track response PSD",
                        omega: w,
                    });
                }
                v.push(p);
            }
        }
        Ok(self
            .outputs()
            .iter()
            .zip(values)
            .map(|(o, values)| Psd {
                name: o.name.clone(),
                unit: o.unit.clone(),
                omega: omega.clone(),
                values,
            })
            .collect())
    }
}

/// Refuses pseudo amplitudes that are not one finite value per contact (`w` contacts),
/// naming `pseudo`: what every path taking a PEM load case checks first.
pub(crate) fn check_pseudo<A: Field>(pseudo: &[A], w: usize) -> Result<()> {
    if pseudo.len() != w {
        return Err(Error::InvalidInput {
            name: "pseudo",
            reason: format!("{} amplitudes (must be {w}, one per contact)", pseudo.len()),
        });
    }
    if let Some(j) = pseudo.iter().position(|&p| !crate::scalar::finite(p)) {
        return Err(Error::InvalidInput {
            name: "pseudo",
            reason: format!("amplitude {j} is {} (must be finite)", pseudo[j]),
        });
    }
    Ok(())
}
