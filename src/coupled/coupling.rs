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
        Self {
            kv: conv(vehicle.stiffness()),
            cv: conv(vehicle.damping()),
            mv: conv(vehicle.mass()),
            kh_inv: A::from_real(re::<A>(1.0 / vehicle.contact_stiffness())),
        }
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
        let sing = |what| Error::Singular { what, omega };
        let w2 = re::<A>(omega * omega);
        // vehicle: H_v[:, wheels], the responses to unit wheel loads. The wheel block of K_v^d
        // is diagonal (a wheelset touches only its bogie), so the wheels are eliminated first and
        // a 6×6 Schur complement S = A − B D⁻¹ Bᵀ is solved for u = −S⁻¹ B D⁻¹; then
        // w = D⁻¹ − D⁻¹ Bᵀ u.
        let om = re::<A>(omega);
        let mut kd = [[A::zero(); VEHICLE_DOFS]; VEHICLE_DOFS];
        for r in 0..VEHICLE_DOFS {
            for c in 0..VEHICLE_DOFS {
                kd[r][c] = A::complex(self.kv[r][c] - self.mv[r][c] * w2, self.cv[r][c] * om);
            }
        }
        let n6 = WHEEL_DOF0;
        let mut dinv = [A::zero(); WHEELS];
        for w in 0..WHEELS {
            let d = kd[n6 + w][n6 + w];
            if cabs1(d).is_nan() || cabs1(d) == 0.0 {
                return Err(sing("vehicle wheelset block"));
            }
            dinv[w] = A::one() / d;
        }
        let mut sch = [[A::zero(); WHEEL_DOF0 + WHEELS]; WHEEL_DOF0];
        for r in 0..n6 {
            for c in 0..n6 {
                sch[r][c] = kd[r][c];
            }
            for w in 0..WHEELS {
                let b = kd[r][n6 + w];
                if b == A::zero() {
                    continue;
                }
                let bd = b * dinv[w];
                for c in 0..n6 {
                    sch[r][c] -= bd * kd[n6 + w][c];
                }
                sch[r][n6 + w] = -bd;
            }
        }
        if !lu_solve(&mut sch, n6, WHEELS) {
            return Err(sing("vehicle dynamic stiffness"));
        }
        let mut hv = [[A::zero(); WHEELS]; VEHICLE_DOFS];
        for r in 0..n6 {
            for k in 0..WHEELS {
                hv[r][k] = sch[r][n6 + k];
            }
        }
        for i in 0..WHEELS {
            for k in 0..WHEELS {
                let mut s = A::zero();
                for r in 0..n6 {
                    s += kd[n6 + i][r] * hv[r][k];
                }
                hv[n6 + i][k] = -dinv[i] * s;
            }
            hv[n6 + i][i] += dinv[i];
        }
        // contact system (G + H_ww + I/k_h) H_f = I
        let mut a = [[A::zero(); 2 * WHEELS]; WHEELS];
        for i in 0..WHEELS {
            for j in 0..WHEELS {
                a[i][j] = g[i][j] + hv[WHEEL_DOF0 + i][j];
            }
            a[i][i] += self.kh_inv;
            a[i][WHEELS + i] = A::one();
        }
        if !lu_solve(&mut a, WHEELS, WHEELS) {
            return Err(sing("wheel-rail contact system"));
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
}
