//! The paper's 26×26 formulation of the coupled system (eqs 19–28), kept as the reference that
//! receptance coupling ([`super::coupling`]) is checked against.
//!
//! Unknowns `(u_v, b_1, a_1, …, b_4, a_4)`: the vehicle dofs and the wave coefficients of the
//! four loaded cells; the loaded-cell equations (eq. 19) are coupled through the propagation
//! matrices `w^{ij}` (eq. 21, read so that the rail displacement in wheel `i`'s cell sums the
//! waves of every loaded cell `j`) and the contact springs. The last block of eq. 28 is read
//! `−N(ξ_4)ᵀ` like the others. For rail meshes with interior nodes the contact gains a
//! clamped-interior flexibility `G_int` and `k_h` becomes `A_c = k_h (I + k_h G_int)⁻¹`, which is
//! `k_h I` for the paper's one element per span.

use super::{check_finite, CoupledModel, Solver, Transfer, FORCE_ROW0, OUTPUTS, RAIL_ROW0, WHEELS};
use crate::error::{Error, Result};
use crate::linalg::{eye, inv};
use crate::scalar::{re, Field};
use crate::vehicle::{VEHICLE_DOFS, WHEEL_DOF0};
use ndarray::{s, Array1, Array2};
use ndarray_linalg::{Factorize, Solve};

impl<A: Field> CoupledModel<A> {
    /// The transfer matrix at `omega` from the paper's 26×26 system (eqs 25–28) on the infinite
    /// periodic track (whatever the track model in use). Slower; kept as the paper's formulation
    /// and as an independent check of [`transfer`](Self::transfer).
    ///
    /// In single precision (`c32`) the 26×26 system is formed and solved in double precision,
    /// on the same vehicle, track and wheel positions, and the transfer rounded: formed in `c32`
    /// from the chain's waves it was beyond 5e-3 of `c64` in 3312 of 80 000 cases of the ±90 %
    /// envelope, up to 1.2 (EI ×0.1, 3 kHz), without a word.
    ///
    /// # Errors
    /// As [`transfer`](Self::transfer).
    pub fn transfer_26(&self, omega: f64) -> Result<Transfer<A>> {
        crate::error::positive("omega", omega)?;
        if self.pattern().is_some() {
            return Err(Error::InvalidInput {
                name: "track",
                reason: "the 26×26 system is for the one-span periodic track, not a pattern".into(),
            });
        }
        if crate::scalar::eps::<A>() > 1e-10 {
            return self.transfer_26_in_double(omega);
        }
        let chain = self.track().solve(omega)?;
        let pts = self.prepare(&chain);
        let wv = chain
            .waves()
            .expect("Track::solve goes through S, so its chain has waves");
        let cond = wv.condensed();
        let n = cond.kaa().nrows();
        let nb = 2 * n;
        let (xa, xb, mu) = (wv.xa(), wv.xb(), wv.mu());
        let kh = self.vehicle().contact_stiffness();
        // K* of eq. 14 (same for every loaded cell)
        let mut kstar = Array2::<A>::zeros((nb, nb));
        kstar
            .slice_mut(s![..n, ..n])
            .assign(&(cond.kaa() + wv.pb()).dot(xb));
        kstar.slice_mut(s![..n, n..]).assign(&cond.kab().dot(xa));
        kstar.slice_mut(s![n.., ..n]).assign(&cond.kba().dot(xb));
        kstar
            .slice_mut(s![n.., n..])
            .assign(&(cond.kbb() + wv.pa()).dot(xa));
        let mu_pow = |k: i64| -> Array2<A> {
            Array2::from_diag(&mu.mapv(|m| {
                let mut r = A::one();
                for _ in 0..k {
                    r *= m;
                }
                r
            }))
        };
        // w^{ij} (eq. 21) and C: u_t,i = Σ_j L_iᵀ w^{ij} x_j
        let mut cmat = Array2::<A>::zeros((WHEELS, WHEELS * nb));
        for i in 0..WHEELS {
            for j in 0..WHEELS {
                let (ci, cj) = (pts[i].cell(), pts[j].cell());
                let mut w = Array2::<A>::zeros((nb, nb));
                if ci == cj {
                    w.slice_mut(s![..n, ..n]).assign(xb);
                    w.slice_mut(s![n.., n..]).assign(xa);
                } else if ci > cj {
                    let d = ci - cj;
                    w.slice_mut(s![..n, n..]).assign(&xa.dot(&mu_pow(d - 1)));
                    w.slice_mut(s![n.., n..]).assign(&xa.dot(&mu_pow(d)));
                } else {
                    let e = cj - ci;
                    w.slice_mut(s![..n, ..n]).assign(&xb.dot(&mu_pow(e)));
                    w.slice_mut(s![n.., ..n]).assign(&xb.dot(&mu_pow(e - 1)));
                }
                let row = pts[i].load().dot(&w);
                cmat.slice_mut(s![i, j * nb..(j + 1) * nb]).assign(&row);
            }
        }
        // contact matrix A_c = k_h (I + k_h G_int)⁻¹
        let gint = Array2::from_shape_fn((WHEELS, WHEELS), |(i, j)| {
            chain.clamped_interior_receptance(&pts[i], &pts[j])
        });
        let ac = inv(
            &(eye::<A>(WHEELS) + gint.mapv(|z| z.mul_real(re::<A>(kh)))),
            "contact matrix",
            omega,
        )?
        .mapv(|z| z.mul_real(re::<A>(kh)));
        let acc = ac.dot(&cmat);
        let nv = VEHICLE_DOFS;
        let ntot = nv + WHEELS * nb;
        let mut k = Array2::<A>::zeros((ntot, ntot));
        k.slice_mut(s![..nv, ..nv])
            .assign(&self.vehicle().dynamic_stiffness::<A>(omega));
        for a in 0..WHEELS {
            for b in 0..WHEELS {
                k[[WHEEL_DOF0 + a, WHEEL_DOF0 + b]] += ac[[a, b]];
            }
            for c in 0..WHEELS * nb {
                k[[WHEEL_DOF0 + a, nv + c]] -= acc[[a, c]];
            }
        }
        for i in 0..WHEELS {
            let li = pts[i].load();
            let r0 = nv + i * nb;
            for p in 0..nb {
                for q in 0..nb {
                    k[[r0 + p, r0 + q]] += kstar[[p, q]];
                }
                for c in 0..WHEELS * nb {
                    k[[r0 + p, nv + c]] += li[p] * acc[[i, c]];
                }
                for b in 0..WHEELS {
                    k[[r0 + p, WHEEL_DOF0 + b]] -= li[p] * ac[[i, b]];
                }
            }
        }
        let lu = k.factorize().map_err(|_| Error::Singular {
            what: "coupled 26x26 dynamic stiffness (eq. 25)",
            omega,
        })?;
        let mut h = Array2::<A>::zeros((OUTPUTS, WHEELS));
        for input in 0..WHEELS {
            let mut rhs = Array1::<A>::zeros(ntot);
            for a in 0..WHEELS {
                rhs[WHEEL_DOF0 + a] = ac[[a, input]];
            }
            for i in 0..WHEELS {
                let li = pts[i].load();
                for p in 0..nb {
                    rhs[nv + i * nb + p] = -li[p] * ac[[i, input]];
                }
            }
            let sol = lu.solve(&rhs).map_err(|_| Error::Singular {
                what: "coupled 26x26 dynamic stiffness (eq. 25)",
                omega,
            })?;
            let uv = sol.slice(s![..nv]);
            let x = sol.slice(s![nv..]);
            let cx_ = cmat.dot(&x);
            let mut arg = cx_.clone();
            arg[input] += A::one();
            for a in 0..WHEELS {
                arg[a] -= uv[WHEEL_DOF0 + a];
            }
            let f = ac.dot(&arg);
            let ut = &cx_ - &gint.dot(&f);
            h.slice_mut(s![..nv, input]).assign(&uv);
            h.slice_mut(s![FORCE_ROW0..RAIL_ROW0, input]).assign(&f);
            h.slice_mut(s![RAIL_ROW0.., input]).assign(&ut);
        }
        check_finite(&h, omega)?;
        Ok(Transfer {
            omega,
            h,
            solver: Solver::Lapack,
            fallback: None,
        })
    }

    /// [`transfer_26`](Self::transfer_26) in double precision, rounded to the scalar type.
    fn transfer_26_in_double(&self, omega: f64) -> Result<Transfer<A>> {
        let double = CoupledModel::<crate::c64>::with_wheel_positions(
            self.vehicle().params(),
            self.track().params(),
            self.wheel_positions(),
        )?;
        let t = double.transfer_26(omega)?;
        let h = t.h.mapv(|z| A::complex(re::<A>(z.re), re::<A>(z.im)));
        check_finite(&h, omega)?;
        Ok(Transfer {
            omega,
            h,
            solver: t.solver,
            fallback: t.fallback,
        })
    }
}
