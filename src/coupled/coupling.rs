//! Receptance coupling of the vehicle with the rail (eqs 17, 22): the one implementation, used
//! by every track model.
//!
//! With the vehicle receptance `H_v = (K_v^d)⁻¹` (eq. 17), its wheel block `H_ww`, and the rail
//! receptance `G` between the four contacts,
//! ```text
//!   (G + H_ww + I/k_h) f = r,     u_v = H_v E f,     u_t = −G f
//! ```
//! The wheel block of `K_v^d` is diagonal (a wheelset touches only its bogie, eq. 17), so the
//! wheelsets are eliminated first and a 6×6 Schur complement is solved on the stack.

// Dense fixed-size kernels: explicit index arithmetic (as in LAPACK) reads better here than
// iterator chains over several arrays at once.
#![allow(clippy::needless_range_loop)]

use super::{OUTPUTS, WHEELS};
use crate::error::{Error, Result};
use crate::linalg::small::{cabs1, lu_solve};
use crate::scalar::{re, Field};
use crate::vehicle::{Vehicle, VEHICLE_DOFS, WHEEL_DOF0};

/// The vehicle's matrices on the stack, and `1/k_h`.
#[derive(Debug, Clone)]
pub(crate) struct Coupling<A: Field> {
    kv: [[A::Real; VEHICLE_DOFS]; VEHICLE_DOFS],
    cv: [[A::Real; VEHICLE_DOFS]; VEHICLE_DOFS],
    mv: [[A::Real; VEHICLE_DOFS]; VEHICLE_DOFS],
    /// the two body and bogie dofs each wheelset is coupled to (eq. 17: its bogie's bounce and
    /// pitch; a nonzero entry of `K`, `C` or `M` in its row or column), in fixed-length loops
    /// that the compiler unrolls. A wheelset at its bogie's centre would have one (the
    /// parameters keep `half_wheelbase > 0`); the spare slot would then hold a dof it is not
    /// coupled to, whose couplings are exact zeros
    links: [[usize; 2]; WHEELS],
    kh_inv: A,
}

impl<A: Field> Coupling<A> {
    /// The coupling data of `vehicle`.
    pub(crate) fn new(vehicle: &Vehicle) -> Self {
        let conv = |a: &ndarray::Array2<f64>| {
            std::array::from_fn(|r| std::array::from_fn(|c| re::<A>(a[[r, c]])))
        };
        for a in [vehicle.stiffness(), vehicle.damping(), vehicle.mass()] {
            for i in 0..WHEELS {
                for j in 0..WHEELS {
                    // eq. 17: wheelsets are coupled only through their bogies
                    debug_assert!(i == j || a[[WHEEL_DOF0 + i, WHEEL_DOF0 + j]] == 0.0);
                }
            }
        }
        let linked = |r: usize, w: usize| {
            let c = WHEEL_DOF0 + w;
            [vehicle.stiffness(), vehicle.damping(), vehicle.mass()]
                .iter()
                .any(|a| a[[r, c]] != 0.0 || a[[c, r]] != 0.0)
        };
        let links = std::array::from_fn(|w| {
            let on: Vec<usize> = (0..WHEEL_DOF0).filter(|&r| linked(r, w)).collect();
            let off = (0..WHEEL_DOF0).filter(|&r| !linked(r, w));
            // eq. 17: a wheelset is coupled to its bogie's two dofs and nothing else
            assert!(on.len() <= 2, "wheelset {w} coupled to {on:?}");
            let mut l = on.into_iter().chain(off);
            [l.next().unwrap_or(0), l.next().unwrap_or(1)]
        });
        Self {
            links,
            kv: conv(vehicle.stiffness()),
            cv: conv(vehicle.damping()),
            mv: conv(vehicle.mass()),
            kh_inv: A::from_real(re::<A>(1.0 / vehicle.contact_stiffness())),
        }
    }

    /// The vehicle's receptances to unit wheel loads, `H_v E` (`[dof][wheel]`, m/N, eq. 17), at
    /// `omega` (rad/s, validated by the caller). The wheel block of `K_v^d` is diagonal (a
    /// wheelset touches only its bogie), so the wheels are eliminated first and a 6×6 Schur
    /// complement `S = A − B D⁻¹ Bᵀ` is solved for `u = −S⁻¹ B D⁻¹`; then
    /// `w = D⁻¹ − D⁻¹ Bᵀ u`. Only the couplings present in `K`, `C`, `M` are visited.
    #[inline(always)]
    fn wheel_columns(&self, omega: f64, hv: &mut [[A; WHEELS]; VEHICLE_DOFS]) -> Result<()> {
        let sing = |what| Error::Singular { what, omega };
        let w2 = re::<A>(omega * omega);
        let om = re::<A>(omega);
        let kd =
            |r: usize, c: usize| A::complex(self.kv[r][c] - self.mv[r][c] * w2, self.cv[r][c] * om);
        let n6 = WHEEL_DOF0;
        let mut dinv = [A::zero(); WHEELS];
        for w in 0..WHEELS {
            let d = kd(n6 + w, n6 + w);
            if cabs1(d).is_nan() || cabs1(d) == 0.0 {
                return Err(sing("vehicle wheelset block"));
            }
            dinv[w] = A::one() / d;
        }
        let mut sch = [[A::zero(); WHEEL_DOF0 + WHEELS]; WHEEL_DOF0];
        for r in 0..n6 {
            for c in 0..n6 {
                sch[r][c] = kd(r, c);
            }
        }
        // the wheels' couplings: column w of B (`bw`) and row w of its transpose block (`bt`),
        // on the rows `links[w]`
        let mut bw = [[A::zero(); WHEEL_DOF0]; WHEELS];
        let mut bt = [[A::zero(); WHEEL_DOF0]; WHEELS];
        for w in 0..WHEELS {
            for r in self.links[w] {
                bw[w][r] = kd(r, n6 + w);
                bt[w][r] = kd(n6 + w, r);
            }
        }
        for w in 0..WHEELS {
            let links = self.links[w];
            for r in links {
                let bd = bw[w][r] * dinv[w];
                for c in links {
                    sch[r][c] -= bd * bt[w][c];
                }
                sch[r][n6 + w] = -bd;
            }
        }
        if !lu_solve(&mut sch) {
            return Err(sing("vehicle dynamic stiffness"));
        }
        for r in 0..n6 {
            for k in 0..WHEELS {
                hv[r][k] = sch[r][n6 + k];
            }
        }
        for i in 0..WHEELS {
            for k in 0..WHEELS {
                let mut s = A::zero();
                for r in self.links[i] {
                    s += bt[i][r] * hv[r][k];
                }
                hv[n6 + i][k] = -dinv[i] * s;
            }
            hv[n6 + i][i] += dinv[i];
        }
        Ok(())
    }

    /// The contact matrix `G + H_ww + I/k_h` (eq. 22) in the leading `WHEELS` columns.
    #[inline(always)]
    fn contact_matrix<const C: usize>(
        &self,
        hv: &[[A; WHEELS]; VEHICLE_DOFS],
        g: &[[A; WHEELS]; WHEELS],
    ) -> [[A; C]; WHEELS] {
        let mut a = [[A::zero(); C]; WHEELS];
        for i in 0..WHEELS {
            for j in 0..WHEELS {
                a[i][j] = g[i][j] + hv[WHEEL_DOF0 + i][j];
            }
            a[i][i] += self.kh_inv;
        }
        a
    }

    /// The transfer matrix `[output][input]` (rows as [`super::Transfer`]) at `omega` (rad/s,
    /// validated by the caller) for the rail receptance `g` between the four contacts (eq. 22).
    /// No heap allocation.
    ///
    /// # Errors
    /// [`Error::Singular`] at a singular vehicle or contact system, [`Error::NonFinite`] when
    /// the result overflows.
    #[inline]
    pub(crate) fn couple(
        &self,
        omega: f64,
        g: &[[A; WHEELS]; WHEELS],
    ) -> Result<[[A; WHEELS]; OUTPUTS]> {
        crate::isa::dispatch(
            #[inline(always)]
            || self.couple_body(omega, g),
        )
    }

    /// [`couple`](Self::couple), compiled for the baseline and for AVX2 (see `crate::isa`).
    #[inline(always)]
    fn couple_body(&self, omega: f64, g: &[[A; WHEELS]; WHEELS]) -> Result<[[A; WHEELS]; OUTPUTS]> {
        let mut hv = [[A::zero(); WHEELS]; VEHICLE_DOFS];
        self.wheel_columns(omega, &mut hv)?;
        // contact system (G + H_ww + I/k_h) H_f = I
        let mut a: [[A; 2 * WHEELS]; WHEELS] = self.contact_matrix(&hv, g);
        for i in 0..WHEELS {
            a[i][WHEELS + i] = A::one();
        }
        if !lu_solve(&mut a) {
            return Err(Error::Singular {
                what: "wheel-rail contact system",
                omega,
            });
        }
        let mut h = [[A::zero(); WHEELS]; OUTPUTS];
        for c in 0..WHEELS {
            for r in 0..VEHICLE_DOFS {
                let mut s = A::zero();
                for k in 0..WHEELS {
                    s += hv[r][k] * a[k][WHEELS + c];
                }
                h[r][c] = s;
            }
            for i in 0..WHEELS {
                h[VEHICLE_DOFS + i][c] = a[i][WHEELS + c];
                let mut s = A::zero();
                for k in 0..WHEELS {
                    s += g[i][k] * a[k][WHEELS + c];
                }
                h[VEHICLE_DOFS + WHEELS + i][c] = -s;
            }
        }
        if h.iter().flatten().any(|&x| !crate::scalar::finite(x)) {
            return Err(Error::NonFinite {
                what: "transfer matrix",
                omega,
            });
        }
        Ok(h)
    }

    /// The responses `ỹ = H r̃` (rows as [`super::Transfer`]) to the one harmonic pseudo
    /// excitation `r̃` of eq. 5 at `omega` (rad/s, validated by the caller): the contact system
    /// solved for one right-hand side, `(G + H_ww + I/k_h) f = r̃`, then `u_v = H_v E f`,
    /// `u_t = −G f`. The same numbers as `couple(…) · r̃` to rounding, at a third of the work
    /// after the vehicle: what PEM is for (eq. 6). No heap allocation.
    ///
    /// # Errors
    /// As [`couple`](Self::couple).
    #[inline]
    pub(crate) fn respond(
        &self,
        omega: f64,
        g: &[[A; WHEELS]; WHEELS],
        pseudo: &[A; WHEELS],
    ) -> Result<[A; OUTPUTS]> {
        crate::isa::dispatch(
            #[inline(always)]
            || self.respond_body(omega, g, pseudo),
        )
    }

    /// [`respond`](Self::respond), compiled for the baseline and for AVX2 (see `crate::isa`).
    #[inline(always)]
    fn respond_body(
        &self,
        omega: f64,
        g: &[[A; WHEELS]; WHEELS],
        pseudo: &[A; WHEELS],
    ) -> Result<[A; OUTPUTS]> {
        let mut hv = [[A::zero(); WHEELS]; VEHICLE_DOFS];
        self.wheel_columns(omega, &mut hv)?;
        let mut a: [[A; WHEELS + 1]; WHEELS] = self.contact_matrix(&hv, g);
        for i in 0..WHEELS {
            a[i][WHEELS] = pseudo[i];
        }
        if !lu_solve(&mut a) {
            return Err(Error::Singular {
                what: "wheel-rail contact system",
                omega,
            });
        }
        let f: [A; WHEELS] = std::array::from_fn(|i| a[i][WHEELS]);
        let mut y = [A::zero(); OUTPUTS];
        for r in 0..VEHICLE_DOFS {
            let mut s = A::zero();
            for k in 0..WHEELS {
                s += hv[r][k] * f[k];
            }
            y[r] = s;
        }
        for i in 0..WHEELS {
            y[VEHICLE_DOFS + i] = f[i];
            let mut s = A::zero();
            for k in 0..WHEELS {
                s += g[i][k] * f[k];
            }
            y[VEHICLE_DOFS + WHEELS + i] = -s;
        }
        if y.iter().any(|&x| !crate::scalar::finite(x)) {
            return Err(Error::NonFinite {
                what: "pseudo response",
                omega,
            });
        }
        Ok(y)
    }
}
