//! Static condensation of a cell's interior and the transfer matrix S(ω) (eq. 12).

use crate::error::Result;
use crate::linalg::inv;
use crate::scalar::Field;
use ndarray::{concatenate, s, Array1, Array2, Axis};

/// The condensed cell at one frequency (eq. 12).
#[derive(Debug, Clone)]
pub struct Condensed<A: Field> {
    pub(super) omega: f64,
    pub(super) n: usize,
    /// `[[K_aa, K_ab], [K_ba, K_bb]]`, `2n × 2n`.
    pub(super) kff: Array2<A>,
    pub(super) dfi: Array2<A>,
    pub(super) dii_inv: Array2<A>,
}

impl<A: Field> Condensed<A> {
    /// Angular frequency in rad/s.
    pub fn omega(&self) -> f64 {
        self.omega
    }
    /// `K_aa`.
    pub fn kaa(&self) -> Array2<A> {
        self.kff.slice(s![..self.n, ..self.n]).to_owned()
    }
    /// `K_ab`.
    pub fn kab(&self) -> Array2<A> {
        self.kff.slice(s![..self.n, self.n..]).to_owned()
    }
    /// `K_ba`.
    pub fn kba(&self) -> Array2<A> {
        self.kff.slice(s![self.n.., ..self.n]).to_owned()
    }
    /// `K_bb`.
    pub fn kbb(&self) -> Array2<A> {
        self.kff.slice(s![self.n.., self.n..]).to_owned()
    }
    /// The whole condensed matrix `[[K_aa, K_ab], [K_ba, K_bb]]`.
    pub fn faces(&self) -> &Array2<A> {
        &self.kff
    }

    /// The transfer matrix `S` (eq. 12).
    ///
    /// In single precision (`c32`) it is formed in double precision from these blocks
    /// (promoted exactly) and rounded: see [`single`](super::single).
    ///
    /// # Errors
    /// [`Error::Singular`](crate::Error::Singular) when `K_ab` is singular.
    pub fn transfer_matrix(&self) -> Result<Array2<A>> {
        if crate::scalar::eps::<A>() > 1e-10 {
            let s = super::single::promote_condensed(self).transfer_matrix()?;
            return Ok(super::single::demote(&s));
        }
        let (kaa, kab, kba, kbb) = (self.kaa(), self.kab(), self.kba(), self.kbb());
        let kab_inv = inv(&kab, "K_ab", self.omega)?;
        let saa = -kab_inv.dot(&kaa);
        let sba = -(kba + kbb.dot(&saa));
        let sbb = -kbb.dot(&kab_inv);
        let top = concatenate![Axis(1), saa, kab_inv];
        let bot = concatenate![Axis(1), sba, sbb];
        Ok(concatenate![Axis(0), top, bot])
    }

    /// Condensed load vector `p* = p_f − D_fi D_ii⁻¹ p_i` of a point (eq. 14), and the interior
    /// response `D_ii⁻¹ p_i` to the same load with both faces clamped.
    pub(super) fn condensed_load(&self, shape: &Array1<A::Real>) -> (Array1<A>, Array1<A>) {
        let nf = 2 * self.n;
        let v = shape.mapv(A::from_real);
        let vf = v.slice(s![..nf]).to_owned();
        if self.dii_inv.nrows() == 0 {
            return (vf, Array1::zeros(0));
        }
        let vi = v.slice(s![nf..]);
        let y = self.dii_inv.dot(&vi);
        (vf - self.dfi.dot(&y), y)
    }
}
