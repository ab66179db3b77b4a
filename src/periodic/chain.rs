//! The infinite chain at one frequency: the loaded cell (eq. 14) and propagation between
//! interfaces (eq. 15), by LAPACK.

use super::*;
use crate::error::Result;
use crate::linalg::{dotu, inv};
use crate::scalar::Field;
use ndarray::{concatenate, s, Array1, Array2, Axis};

/// The largest backward error of `P_a = K_aa + K_ab T_a` (and of `P_b`) accepted from the
/// transfer matrix's waves, in double precision (`4·10⁵ ε` of the scalar where that is larger:
/// 4.8e-2 in single precision, where the envelope's corners keep about 2e-2). Accurate chains
/// measure below 4e-13 (c64); a ten-span cell, whose S loses them as κ(S) ~ |μ_min|⁻²⁰ grows,
/// measures 5e-9 at 600 Hz, 8e-7 at 1 kHz, 4e-5 at 1.5 kHz and 0.8 at 3 kHz.
pub const RICCATI_TOLERANCE: f64 = 1e-6;

/// The infinite chain solved at one frequency: loaded-cell matrix (eq. 14) and the interface
/// propagators `T_a`, `T_b` (eq. 15). Made by [`PeriodicCell::solve`].
#[derive(Debug, Clone)]
pub struct InfiniteChain<A: Field> {
    /// The waves, when the chain was solved through `S` (not by cyclic reduction).
    pub(super) waves: Option<Waves<A>>,
    pub(super) cond: Condensed<A>,
    pub(super) z_inv: Array2<A>,
    pub(super) ta: Array2<A>,
    pub(super) tb: Array2<A>,
    /// The cell's exact span and its damping factor at this frequency, if any.
    pub(super) exact: Option<(std::sync::Arc<dyn super::ExactSpan>, crate::scalar::c64)>,
}

/// A load prepared at one frequency: its cell, condensed load vector and clamped-interior response.
#[derive(Debug, Clone)]
pub struct PreparedPoint<A: Field> {
    pub(super) cell: i64,
    /// Condensed load vector `p*` (2n), order [a, b].
    pub(super) load: Array1<A>,
    /// Interior response with clamped faces, `D_ii⁻¹ p_i`.
    pub(super) interior: Array1<A>,
    /// The interior part of the shape (for observation).
    pub(super) shape_i: Array1<A>,
    /// The place inside the exact span, for such a point.
    pub(super) xi: Option<f64>,
}

impl<A: Field> PreparedPoint<A> {
    /// Index of the cell of the point.
    pub fn cell(&self) -> i64 {
        self.cell
    }
    /// The condensed load vector `p*` (eq. 14), faces [a, b].
    pub fn load(&self) -> &Array1<A> {
        &self.load
    }
}

impl<A: Field> InfiniteChain<A> {
    pub(super) fn new(waves: Waves<A>) -> Result<Self> {
        let (pa, pb) = (waves.pa.clone(), waves.pb.clone());
        let cond = waves.cond.clone();
        let chain = Self::from_stiffnesses(cond, &pa, &pb, Some(waves))?;
        // The stiffnesses from S must solve the chain's own equations, P_a = K_aa + K_ab T_a
        // and P_b = K_bb + K_ba T_b: where S has lost them (a long cell, whose most evanescent
        // wave puts κ(S) beyond 1/ε) they do not, and the answer would be wrong — refuse.
        // (a backward error: `super::waves::riccati_residual`)
        let c = &chain.cond;
        let ra = super::waves::riccati_residual(&c.kaa(), &c.kab(), &chain.ta, &pa);
        let rb = super::waves::riccati_residual(&c.kbb(), &c.kba(), &chain.tb, &pb);
        let tol = RICCATI_TOLERANCE.max(4e5 * crate::scalar::eps::<A>());
        if ra.max(rb) > tol || ra.is_nan() || rb.is_nan() {
            return Err(crate::error::Error::Singular {
                what: "semi-infinite stiffnesses from S do not satisfy the chain's equations (S lost them: a long cell or strongly evanescent waves): use PeriodicCell::solve_by_reduction",
                omega: c.omega,
            });
        }
        Ok(chain)
    }

    /// The chain from its condensed cell and semi-infinite stiffnesses.
    pub(super) fn from_stiffnesses(
        cond: Condensed<A>,
        pa: &Array2<A>,
        pb: &Array2<A>,
        waves: Option<Waves<A>>,
    ) -> Result<Self> {
        let n = cond.n;
        let omega = cond.omega;
        let mut z = cond.kff.clone();
        {
            let mut zaa = z.slice_mut(s![..n, ..n]);
            zaa += pb;
        }
        {
            let mut zbb = z.slice_mut(s![n.., n..]);
            zbb += pa;
        }
        let z_inv = inv(&z, "loaded-cell stiffness (eq. 14)", omega)?;
        let kbb_pa = cond.kbb() + pa;
        let kaa_pb = cond.kaa() + pb;
        let ta = -inv(&kbb_pa, "K_bb + P_a", omega)?.dot(&cond.kba());
        let tb = -inv(&kaa_pb, "K_aa + P_b", omega)?.dot(&cond.kab());
        Ok(Self {
            waves,
            cond,
            z_inv,
            ta,
            tb,
            exact: None,
        })
    }

    /// With the cell's exact span (and its damping factor) for the points inside it.
    pub(super) fn with_exact(
        mut self,
        exact: Option<(std::sync::Arc<dyn super::ExactSpan>, crate::scalar::c64)>,
    ) -> Self {
        self.exact = exact;
        self
    }

    fn to_a(z: Option<crate::scalar::c64>) -> A {
        let z = z.unwrap_or(crate::scalar::c64::new(f64::NAN, f64::NAN));
        A::complex(crate::scalar::re::<A>(z.re), crate::scalar::re::<A>(z.im))
    }

    /// The same-cell term of two points inside the exact span: the response with both faces
    /// clamped (zero otherwise).
    fn exact_clamped(&self, obs: &PreparedPoint<A>, load: &PreparedPoint<A>) -> A {
        match (&self.exact, obs.xi, load.xi) {
            (Some((span, eta)), Some(x), Some(xi)) if obs.cell == load.cell => {
                Self::to_a(span.clamped(x, xi, self.omega(), *eta))
            }
            _ => A::zero(),
        }
    }

    /// The waves at this frequency, when the chain was solved through the transfer matrix
    /// ([`PeriodicCell::solve`]); `None` after cyclic reduction
    /// ([`PeriodicCell::solve_by_reduction`]).
    ///
    /// In single precision these are the double-precision split rounded (see
    /// [`super::single`]).
    pub fn waves(&self) -> Option<&Waves<A>> {
        self.waves.as_ref()
    }
    /// Angular frequency in rad/s.
    pub fn omega(&self) -> f64 {
        self.cond.omega
    }
    /// `T_a = −(K_bb + P_a)⁻¹ K_ba`: `u_{k+1} = T_a u_k` right of a load.
    pub fn ta(&self) -> &Array2<A> {
        &self.ta
    }
    /// `T_b = −(K_aa + P_b)⁻¹ K_ab`: `u_{k−1} = T_b u_k` left of a load.
    pub fn tb(&self) -> &Array2<A> {
        &self.tb
    }

    /// Prepares a point for use as load or observation at this frequency.
    pub fn prepare(&self, p: &ChainPoint<A>) -> PreparedPoint<A> {
        let nf = 2 * self.cond.n;
        if let (Some((span, eta)), Some(xi)) = (&self.exact, p.exact_xi) {
            // the exact span's dynamic shape functions carry the load to the faces; the interior
            // does not move under it with the faces clamped
            let n = span.shape(xi, self.omega(), *eta);
            let ni = p.shape.len() - nf;
            return PreparedPoint {
                cell: p.cell,
                load: Array1::from_shape_fn(nf, |k| Self::to_a(n.map(|n| n[k]))),
                interior: Array1::zeros(ni),
                shape_i: Array1::zeros(ni),
                xi: Some(xi),
            };
        }
        let (load, interior) = self.cond.condensed_load(&p.shape);
        PreparedPoint {
            cell: p.cell,
            load,
            interior,
            shape_i: p.shape.slice(s![nf..]).mapv(A::from_real),
            xi: None,
        }
    }

    /// The part of the same-cell receptance that the faces do not carry: `obs_iᵀ D_ii⁻¹ load_i`,
    /// the interior response with both faces clamped (zero when the load has no interior part,
    /// as for the paper's one-element rail). Zero for points in different cells.
    pub fn clamped_interior_receptance(
        &self,
        obs: &PreparedPoint<A>,
        load: &PreparedPoint<A>,
    ) -> A {
        if obs.cell == load.cell {
            dotu(obs.shape_i.view(), load.interior.view()) + self.exact_clamped(obs, load)
        } else {
            A::zero()
        }
    }

    /// Face displacements `[u_a; u_b]` of the loaded cell under a unit load at `p` (eq. 14).
    pub fn loaded_faces(&self, p: &PreparedPoint<A>) -> Array1<A> {
        self.z_inv.dot(&p.load)
    }

    /// Displacement of interface `k` (the left face of cell `k`) under a unit load at `p`
    /// (eq. 15).
    pub fn interface_displacement(&self, p: &PreparedPoint<A>, k: i64) -> Array1<A> {
        let q = self.loaded_faces(p);
        self.interface_from_faces(&q, p.cell, k)
    }

    fn interface_from_faces(&self, q: &Array1<A>, cell: i64, k: i64) -> Array1<A> {
        let n = self.cond.n;
        if k > cell {
            let mut u = q.slice(s![n..]).to_owned();
            for _ in 0..(k - cell - 1) {
                u = self.ta.dot(&u);
            }
            u
        } else {
            let mut u = q.slice(s![..n]).to_owned();
            for _ in 0..(cell - k) {
                u = self.tb.dot(&u);
            }
            u
        }
    }

    /// Receptance: the response measured by `obs` to a unit load at `load` (both prepared at
    /// this frequency). For beam shape functions this is the displacement at one point due to a
    /// unit force at another. By reciprocity it is symmetric in its two arguments.
    pub fn receptance(&self, obs: &PreparedPoint<A>, load: &PreparedPoint<A>) -> A {
        let n = self.cond.n;
        let q = self.loaded_faces(load);
        if obs.cell == load.cell {
            return dotu(obs.load.view(), q.view())
                + dotu(obs.shape_i.view(), load.interior.view())
                + self.exact_clamped(obs, load);
        }
        let ul = self.interface_from_faces(&q, load.cell, obs.cell);
        let ur = self.interface_from_faces(&q, load.cell, obs.cell + 1);
        dotu(obs.load.slice(s![..n]), ul.view()) + dotu(obs.load.slice(s![n..]), ur.view())
    }

    /// The receptance matrix between a set of prepared points, `G[i][j] = receptance(i, j)`.
    pub fn receptance_matrix(&self, pts: &[PreparedPoint<A>]) -> Array2<A> {
        let m = pts.len();
        Array2::from_shape_fn((m, m), |(i, j)| self.receptance(&pts[i], &pts[j]))
    }

    /// Full dof response of the cell `obs_cell` to a unit load at `load`, in the order
    /// [a, b, i] (map it back with [`PeriodicCell::unpermute`]).
    pub fn cell_response(&self, obs_cell: i64, load: &PreparedPoint<A>) -> Array1<A> {
        let q = self.loaded_faces(load);
        let faces = if obs_cell == load.cell {
            q.clone()
        } else {
            let ul = self.interface_from_faces(&q, load.cell, obs_cell);
            let ur = self.interface_from_faces(&q, load.cell, obs_cell + 1);
            concatenate![Axis(0), ul, ur]
        };
        let c = &self.cond;
        let mut interior = -c.dii_inv.dot(&c.dfi.t().dot(&faces));
        if obs_cell == load.cell {
            interior += &load.interior;
        }
        concatenate![Axis(0), faces, interior]
    }
}
