//! The coupled vehicle–track system (the paper's Section 5, eqs 17–29).
//!
//! # Contact (eq. 22)
//! `f_i = k_h (u_t,i + r_i − u_w,i)`, compression positive; `f_i` acts upward on wheelset `i`
//! and downward on the rail, through the shape functions at the contact point (eqs 18b, 19).
//!
//! # Two equivalent formulations, per frequency
//! **Receptance coupling (the fast path).** With the vehicle receptance `H_v = (K_v^d)⁻¹`, its
//! wheel block `H_ww`, and the rail receptance `G` between the four contact points of the infinite
//! track (from [`crate::periodic`]),
//! ```text
//!   (G + H_ww + I/k_h) f = r,     u_v = H_v E f,     u_t = −G f
//! ```
//! a 4×4 solve per frequency.
//!
//! **The paper's 26×26 system (eqs 25–28).** Unknowns `(u_v, b_1, a_1, …, b_4, a_4)`: the
//! vehicle dofs and the wave coefficients of the four loaded cells; the loaded-cell equations
//! (eq. 19) are coupled through the propagation matrices `w^{ij}` (eq. 21, read as docs/conventions.md
//! says: the rail displacement in wheel `i`'s cell sums the waves of every loaded cell `j`) and
//! the contact springs. The last block of eq. 28 is read `−N(ξ_4)ᵀ` like the others. For rail
//! meshes with interior nodes the contact gains a clamped-interior flexibility `G_int` and `k_h`
//! becomes `A_c = k_h (I + k_h G_int)⁻¹`, which is `k_h I` for the paper's one element per span.
//!
//! # Outputs
//! Both return a [`Transfer`]: the complex transfer matrix from the four irregularity inputs
//! `r_1…r_4` (m) to the 18 outputs — the 10 vehicle displacements, the 4 wheelset–rail forces
//! and the 4 rail displacements at the contact points. [`Response`] picks one and derives
//! velocities, accelerations and per-wheel forces from it.

use crate::error::{Error, Result};
use crate::irregularity::IrregularitySpectrum;
use crate::linalg::{eye, inv};
use crate::periodic::{ChainPoint, InfiniteChain, PreparedPoint};
use crate::scalar::{cx, re, Field};
use crate::stats::Psd;
use crate::track::{Track, TrackParams};
use crate::vehicle::{Vehicle, VehicleParams, VEHICLE_DOFS, WHEEL_DOF0};
use ndarray::{s, Array1, Array2};
use ndarray_linalg::{Factorize, Solve};

/// Number of wheelsets.
pub const WHEELS: usize = 4;
/// Row of the first wheel–rail force in a [`Transfer`].
pub const FORCE_ROW0: usize = VEHICLE_DOFS;
/// Row of the first rail displacement in a [`Transfer`].
pub const RAIL_ROW0: usize = VEHICLE_DOFS + WHEELS;
/// Number of output rows of a [`Transfer`].
pub const OUTPUTS: usize = VEHICLE_DOFS + 2 * WHEELS;
/// The most sleeper spans between the first and the last wheelset: the work per frequency of
/// propagating waves between contacts grows with their distance in spans, so it is bounded here.
pub const MAX_SPANS_APART: f64 = 1e5;
/// The largest |x| / l of a contact point: cell indices stay exact integers and offsets in a
/// span keep their digits.
pub const MAX_CELL_INDEX: f64 = 1e12;

/// Which track the vehicle runs on.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum TrackModel {
    /// The infinite periodic track by the symplectic method (the paper's model; the default).
    Symplectic,
    /// The finite clamped FEM track of the paper's verification ([`crate::fem`]), with at least
    /// `margin` m of rail beyond the outer wheelsets.
    Fem {
        /// Distance from each clamped end to the nearest wheel, m.
        margin: f64,
    },
    /// The traditional rigid track: the rail does not move, the wheels follow `r(x)` through
    /// `k_h` alone (Section 6, Fig. 7).
    Rigid,
}

/// The vehicle on a track: everything that does not depend on frequency.
#[derive(Debug, Clone)]
pub struct CoupledModel<A: Field> {
    vehicle: Vehicle,
    track: Track<A>,
    wheel_x: [f64; WHEELS],
    points: Vec<ChainPoint<A>>,
    kind: TrackModel,
    fem: Option<crate::fem::FemTrack<A>>,
}

impl<A: Field> CoupledModel<A> {
    /// The vehicle with wheelset 1 at `first_wheel_offset` (m) from the sleeper at the start of
    /// its span, and the other wheelsets at their true distances behind it
    /// (`2l_t`, `2l_c`, `2l_c + 2l_t`), in the direction of increasing track coordinate.
    /// The default of docs/conventions.md is mid-span, `l/2`.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] for bad vehicle or track parameters, an offset outside
    /// `[0, l]`, or a vehicle longer than [`MAX_SPANS_APART`] spans (named `sleeper_spacing`).
    ///
    /// ```
    /// use railvib::{c64, coupled::CoupledModel, track::TrackParams, vehicle::VehicleParams};
    /// let t = TrackParams::default();
    /// let m = CoupledModel::<c64>::new(&VehicleParams::default(), &t, 0.5 * t.sleeper_spacing).unwrap();
    /// assert_eq!(m.wheel_positions()[1], 0.27 + 2.4);
    /// ```
    pub fn new(
        vehicle: &VehicleParams,
        track: &TrackParams,
        first_wheel_offset: f64,
    ) -> Result<Self> {
        track.validate()?;
        let l = track.sleeper_spacing;
        if !(first_wheel_offset.is_finite() && (0.0..=l).contains(&first_wheel_offset)) {
            return Err(Error::InvalidParameter {
                name: "first_wheel_offset",
                value: first_wheel_offset,
                allowed: "in [0, sleeper_spacing] m",
            });
        }
        vehicle.validate()?;
        let d = vehicle.wheel_distances();
        let spans = d[3] / l;
        if spans.is_nan() || spans > MAX_SPANS_APART {
            return Err(Error::InvalidParameter {
                name: "sleeper_spacing",
                value: l,
                allowed: "at least 2 (l_c + l_t) / 100000: the wheelsets must be at most 100000 spans apart",
            });
        }
        let x = [0, 1, 2, 3].map(|i| first_wheel_offset + d[i]);
        Self::with_wheel_positions(vehicle, track, x)
    }

    /// The vehicle with its four contact points at arbitrary track coordinates `x` (m); the
    /// time lags of the excitation still follow the vehicle's geometry. Two wheels may share a
    /// cell.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] for bad parameters, non-finite positions, positions beyond
    /// [`MAX_CELL_INDEX`] spans from x = 0 or more than [`MAX_SPANS_APART`] spans apart, or two
    /// wheels at the same point.
    pub fn with_wheel_positions(
        vehicle: &VehicleParams,
        track: &TrackParams,
        x: [f64; WHEELS],
    ) -> Result<Self> {
        let vehicle = Vehicle::new(vehicle)?;
        let track = Track::<A>::new(track)?;
        let l = track.params().sleeper_spacing;
        let (lo, hi) = x
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| {
                (a.min(v), b.max(v))
            });
        for i in 0..WHEELS {
            if !(x[i].is_finite() && (x[i] / l).abs() <= MAX_CELL_INDEX) {
                return Err(Error::InvalidParameter {
                    name: "wheel_position",
                    value: x[i],
                    allowed: "finite and within 1e12 sleeper spacings of x = 0 (m)",
                });
            }
            let apart = (hi - lo) / l;
            if apart.is_nan() || apart > MAX_SPANS_APART {
                return Err(Error::InvalidParameter {
                    name: "wheel_position",
                    value: x[i],
                    allowed: "at most 100000 sleeper spacings from every other wheelset (m)",
                });
            }
            for j in 0..i {
                if (x[i] - x[j]).abs() < 1e-9 {
                    return Err(Error::InvalidParameter {
                        name: "wheel_position",
                        value: x[i],
                        allowed: "distinct for every wheelset",
                    });
                }
            }
        }
        let points = x.iter().map(|&xi| track.rail_point(xi)).collect();
        Ok(Self {
            vehicle,
            track,
            wheel_x: x,
            points,
            kind: TrackModel::Symplectic,
            fem: None,
        })
    }

    /// The same vehicle and wheel positions on another track model.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] for a bad FEM margin.
    pub fn with_track_model(mut self, kind: TrackModel) -> Result<Self> {
        self.fem = match kind {
            TrackModel::Fem { margin } => Some(crate::fem::FemTrack::new(
                &self.track,
                &self.wheel_x,
                margin,
            )?),
            _ => None,
        };
        self.kind = kind;
        Ok(self)
    }

    /// The track model in use.
    pub fn track_model(&self) -> TrackModel {
        self.kind
    }

    /// The FEM track, when that is the model in use.
    pub fn fem(&self) -> Option<&crate::fem::FemTrack<A>> {
        self.fem.as_ref()
    }

    /// The vehicle.
    pub fn vehicle(&self) -> &Vehicle {
        &self.vehicle
    }
    /// The track.
    pub fn track(&self) -> &Track<A> {
        &self.track
    }
    /// Track coordinates of the four contact points, m.
    pub fn wheel_positions(&self) -> [f64; WHEELS] {
        self.wheel_x
    }
    /// Excitation time lags at speed `speed` (m/s): `t_j = d_j / V` (eq. 9).
    pub fn lags(&self, speed: f64) -> [f64; WHEELS] {
        self.vehicle.params().wheel_distances().map(|d| d / speed)
    }

    /// The rail receptance matrix `G` (m/N) between the four contact points at `omega`, from the
    /// track model in use (zero for the rigid track).
    ///
    /// # Errors
    /// See [`Track::solve`] and [`crate::fem::FemTrack::receptance_matrix`].
    pub fn rail_receptance(&self, omega: f64) -> Result<Array2<A>> {
        let g = self.rail_receptance_unchecked(omega)?;
        if crate::linalg::all_finite(&g) {
            Ok(g)
        } else {
            Err(Error::NonFinite {
                what: "rail receptance",
                omega,
            })
        }
    }

    fn rail_receptance_unchecked(&self, omega: f64) -> Result<Array2<A>> {
        match (&self.kind, &self.fem) {
            (TrackModel::Fem { .. }, Some(fem)) => fem.receptance_matrix(omega),
            (TrackModel::Rigid, _) => Ok(Array2::zeros((WHEELS, WHEELS))),
            _ => {
                let chain = self.track.solve(omega)?;
                let pts = self.prepare(&chain);
                Ok(chain.receptance_matrix(&pts))
            }
        }
    }

    fn prepare(&self, chain: &InfiniteChain<A>) -> Vec<PreparedPoint<A>> {
        self.points.iter().map(|p| chain.prepare(p)).collect()
    }

    /// The transfer matrix at `omega` (rad/s, > 0) by receptance coupling with the track model
    /// in use.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] for `omega` ≤ 0 or non-finite; [`Error::Singular`] at a
    /// singular system (names the frequency).
    pub fn transfer(&self, omega: f64) -> Result<Transfer<A>> {
        crate::error::positive("omega", omega)?;
        let g = self.rail_receptance(omega)?;
        self.couple(omega, &g)
    }

    /// The receptance matrix of the coupled system in physical dofs (m/N), `14 × 14`: the 10
    /// vehicle dofs then the rail displacements at the 4 contact points, under external forces
    /// on the same dofs (no irregularity). With `H_f = (G + H_ww + I/k_h)⁻¹`:
    /// ```text
    ///   H_c = [ H_v − H_v E H_f Eᵀ H_v    H_v E H_f G ]
    ///         [ G H_f Eᵀ H_v              G − G H_f G ]
    /// ```
    /// By reciprocity it is complex-symmetric; nothing here forces that, so it is a check of the
    /// building blocks.
    ///
    /// # Errors
    /// As [`transfer`](Self::transfer).
    pub fn physical_receptance(&self, omega: f64) -> Result<Array2<A>> {
        crate::error::positive("omega", omega)?;
        let g = self.rail_receptance(omega)?;
        let hv = inv(
            &self.vehicle.dynamic_stiffness::<A>(omega),
            "vehicle dynamic stiffness (eq. 17)",
            omega,
        )?;
        let w0 = WHEEL_DOF0;
        let hvw = hv.slice(s![.., w0..w0 + WHEELS]).to_owned();
        let hwv = hv.slice(s![w0..w0 + WHEELS, ..]).to_owned();
        let mut a = &g + &hv.slice(s![w0..w0 + WHEELS, w0..w0 + WHEELS]);
        for i in 0..WHEELS {
            a[[i, i]] += cx::<A>(1.0 / self.vehicle.contact_stiffness());
        }
        let hf = inv(&a, "wheel-rail contact system G + H_ww + I/k_h", omega)?;
        let nv = VEHICLE_DOFS;
        let mut h = Array2::<A>::zeros((nv + WHEELS, nv + WHEELS));
        h.slice_mut(s![..nv, ..nv])
            .assign(&(&hv - &hvw.dot(&hf).dot(&hwv)));
        h.slice_mut(s![..nv, nv..]).assign(&hvw.dot(&hf).dot(&g));
        h.slice_mut(s![nv.., ..nv]).assign(&g.dot(&hf).dot(&hwv));
        h.slice_mut(s![nv.., nv..])
            .assign(&(&g - &g.dot(&hf).dot(&g)));
        Ok(h)
    }

    /// Receptance coupling with a given rail receptance matrix `g` (4×4, m/N): also used by the
    /// FEM track (`g` from a finite track) and the rigid track (`g = 0`).
    ///
    /// # Errors
    /// [`Error::Singular`] at a singular system.
    pub fn couple(&self, omega: f64, g: &Array2<A>) -> Result<Transfer<A>> {
        couple_vehicle(&self.vehicle, omega, g)
    }

    /// The transfer matrix at `omega` from the paper's 26×26 system (eqs 25–28) on the infinite
    /// periodic track (whatever the track model in use). Slower; kept as the paper's formulation
    /// and as an independent check of [`transfer`](Self::transfer).
    ///
    /// # Errors
    /// As [`transfer`](Self::transfer).
    pub fn transfer_26(&self, omega: f64) -> Result<Transfer<A>> {
        crate::error::positive("omega", omega)?;
        let chain = self.track.solve(omega)?;
        let pts = self.prepare(&chain);
        let wv = chain.waves();
        let cond = wv.condensed();
        let n = cond.kaa().nrows();
        let nb = 2 * n;
        let (xa, xb, mu) = (wv.xa(), wv.xb(), wv.mu());
        let kh = self.vehicle.contact_stiffness();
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
            .assign(&self.vehicle.dynamic_stiffness::<A>(omega));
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
        Ok(Transfer { omega, h })
    }

    /// One-sided PSDs of `responses` on the frequencies `f_hz` (Hz, > 0, ascending) at speed
    /// `speed` (m/s) under the irregularity `spectrum`, by PEM (eqs 9, 29).
    ///
    /// # Errors
    /// As [`transfer`](Self::transfer), and [`Error::InvalidParameter`] for a bad speed.
    pub fn psd(
        &self,
        spectrum: &dyn IrregularitySpectrum,
        speed: f64,
        f_hz: &[f64],
        responses: &[Response],
    ) -> Result<Vec<Psd>> {
        crate::parallel::psds(self, spectrum, speed, f_hz, responses, false, &|_, _| {})
    }
}

/// Receptance coupling of a vehicle with a rail receptance `g` at `omega`.
pub(crate) fn couple_vehicle<A: Field>(
    vehicle: &Vehicle,
    omega: f64,
    g: &Array2<A>,
) -> Result<Transfer<A>> {
    let hv = inv(
        &vehicle.dynamic_stiffness::<A>(omega),
        "vehicle dynamic stiffness (eq. 17)",
        omega,
    )?;
    let w0 = WHEEL_DOF0;
    let hww = hv.slice(s![w0..w0 + WHEELS, w0..w0 + WHEELS]);
    let kh_inv = cx::<A>(1.0 / vehicle.contact_stiffness());
    let mut a = g + &hww;
    for i in 0..WHEELS {
        a[[i, i]] += kh_inv;
    }
    let hf = inv(&a, "wheel-rail contact system G + H_ww + I/k_h", omega)?;
    let mut h = Array2::<A>::zeros((OUTPUTS, WHEELS));
    h.slice_mut(s![..VEHICLE_DOFS, ..])
        .assign(&hv.slice(s![.., w0..w0 + WHEELS]).dot(&hf));
    h.slice_mut(s![FORCE_ROW0..RAIL_ROW0, ..]).assign(&hf);
    h.slice_mut(s![RAIL_ROW0.., ..]).assign(&(-g.dot(&hf)));
    check_finite(&h, omega)?;
    Ok(Transfer { omega, h })
}

fn check_finite<A: Field>(h: &Array2<A>, omega: f64) -> Result<()> {
    if crate::linalg::all_finite(h) {
        Ok(())
    } else {
        Err(Error::NonFinite {
            what: "transfer matrix",
            omega,
        })
    }
}

/// The transfer matrix at one frequency from the four irregularity inputs `r_j` (m) to the 18
/// outputs (rows: 10 vehicle displacements in the order of eq. 18a, 4 wheelset–rail forces in N,
/// 4 rail displacements at the contacts in m).
#[derive(Debug, Clone)]
pub struct Transfer<A: Field> {
    /// Angular frequency, rad/s.
    pub omega: f64,
    /// `OUTPUTS × 4`.
    pub h: Array2<A>,
}

/// One response of the coupled system.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Response {
    /// Vehicle dof `i` (0–9, eq. 18a) displacement, m or rad.
    Displacement(usize),
    /// Vehicle dof velocity, m/s or rad/s.
    Velocity(usize),
    /// Vehicle dof acceleration, m/s² or rad/s² (at the body's centre).
    Acceleration(usize),
    /// Force between wheelset `i` (0–3) and the pair of rails, N.
    WheelsetForce(usize),
    /// Force between one wheel of wheelset `i` and its rail (half the wheelset's), N — what the
    /// paper reports.
    WheelForce(usize),
    /// Rail displacement under wheelset `i`, m.
    RailDisplacement(usize),
}

impl Response {
    /// Car-body vertical acceleration.
    pub const CAR_BODY_ACCELERATION: Response = Response::Acceleration(0);
    /// Bogie-1 vertical acceleration.
    pub const BOGIE1_ACCELERATION: Response = Response::Acceleration(2);
    /// Bogie-2 vertical acceleration.
    pub const BOGIE2_ACCELERATION: Response = Response::Acceleration(4);

    /// Checks the index: vehicle dofs 0–9, wheelsets 0–3.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] naming `response` for an index out of range.
    pub fn validate(&self) -> Result<()> {
        let (i, max) = match *self {
            Response::Displacement(i) | Response::Velocity(i) | Response::Acceleration(i) => {
                (i, VEHICLE_DOFS)
            }
            Response::WheelsetForce(i)
            | Response::WheelForce(i)
            | Response::RailDisplacement(i) => (i, WHEELS),
        };
        if i < max {
            Ok(())
        } else {
            Err(Error::InvalidParameter {
                name: "response",
                value: i as f64,
                allowed: "a vehicle dof index 0..=9 or a wheelset index 0..=3",
            })
        }
    }

    /// Output row of the [`Transfer`] it derives from.
    pub fn row(&self) -> usize {
        match *self {
            Response::Displacement(i) | Response::Velocity(i) | Response::Acceleration(i) => i,
            Response::WheelsetForce(i) | Response::WheelForce(i) => FORCE_ROW0 + i,
            Response::RailDisplacement(i) => RAIL_ROW0 + i,
        }
    }

    /// Factor on the auto-PSD of its row: ω² (velocity, eq. 7), ω⁴ (acceleration, eq. 7),
    /// 1/4 (per-wheel force), else 1.
    pub fn psd_factor(&self, omega: f64) -> f64 {
        match self {
            Response::Velocity(_) => omega * omega,
            Response::Acceleration(_) => omega.powi(4),
            Response::WheelForce(_) => 0.25,
            _ => 1.0,
        }
    }

    /// Unit of the response.
    pub fn unit(&self) -> &'static str {
        let rot = matches!(self, Response::Displacement(i) | Response::Velocity(i) | Response::Acceleration(i) if [1, 3, 5].contains(i));
        match (self, rot) {
            (Response::Displacement(_), false) | (Response::RailDisplacement(_), _) => "m",
            (Response::Displacement(_), true) => "rad",
            (Response::Velocity(_), false) => "m/s",
            (Response::Velocity(_), true) => "rad/s",
            (Response::Acceleration(_), false) => "m/s^2",
            (Response::Acceleration(_), true) => "rad/s^2",
            (Response::WheelsetForce(_), _) | (Response::WheelForce(_), _) => "N",
        }
    }

    /// A human-readable name.
    pub fn name(&self) -> String {
        const DOF: [&str; 10] = [
            "car-body bounce",
            "car-body pitch",
            "bogie-1 bounce",
            "bogie-1 pitch",
            "bogie-2 bounce",
            "bogie-2 pitch",
            "wheelset-1",
            "wheelset-2",
            "wheelset-3",
            "wheelset-4",
        ];
        let dof = |i: usize| DOF.get(i).copied().unwrap_or("?");
        match *self {
            Response::Displacement(i) => format!("{} displacement", dof(i)),
            Response::Velocity(i) => format!("{} velocity", dof(i)),
            Response::Acceleration(i) => format!("{} acceleration", dof(i)),
            Response::WheelsetForce(i) => format!("wheelset-{} wheel-rail force", i + 1),
            Response::WheelForce(i) => format!("wheel-{} wheel-rail force per wheel", i + 1),
            Response::RailDisplacement(i) => format!("rail displacement under wheelset {}", i + 1),
        }
    }
}

/// PEM on precomputed transfer matrices (each response checked by [`Response::validate`]): the pseudo excitation
/// `r̃_j = e^{−iω t_j} √(S_r(ω/V)/V)` (eq. 9) applied to each [`Transfer`], auto-PSDs
/// `|H r̃|²` (eq. 29) scaled per [`Response::psd_factor`]. The transfers do not depend on speed,
/// so a speed sweep reuses them.
pub fn psd_from_transfers<A: Field>(
    transfers: &[Transfer<A>],
    lags: &[f64; WHEELS],
    spectrum: &dyn IrregularitySpectrum,
    speed: f64,
    responses: &[Response],
) -> Result<Vec<Psd>> {
    for r in responses {
        r.validate()?;
    }
    let omega: Vec<f64> = transfers.iter().map(|t| t.omega).collect();
    let mut values = vec![Vec::with_capacity(transfers.len()); responses.len()];
    for t in transfers {
        let s = spectrum.temporal_psd(t.omega, speed);
        let pseudo = crate::pem::pseudo_excitation::<A>(t.omega, lags, &[1.0; WHEELS], s);
        for (k, r) in responses.iter().enumerate() {
            let y = t.h.row(r.row()).dot(&pseudo);
            values[k].push(crate::scalar::to_f64::<A>(y.square()) * r.psd_factor(t.omega));
        }
    }
    Ok(responses
        .iter()
        .zip(values)
        .map(|(r, v)| Psd {
            name: r.name(),
            unit: r.unit().to_string(),
            omega: omega.clone(),
            values: v,
        })
        .collect())
}
