//! The vehicle on the finite track with the contact forces as the unknowns of each step: the
//! contact points may move along the rail (sleeper passing, the moving static load) and the
//! contact law may be Hertz's, with loss of contact.
//!
//! # The step
//! The track and the vehicle (any [`LinearVehicle`]: `n` dofs, `W` contacts) are stepped by
//! Newmark's average-acceleration method as in [`FixedContact`](super::FixedContact), but
//! without the contact springs in the effective stiffness: the `W` contact forces `λ_i`
//! (compression positive) are found per step from the `W × W` system
//! ```text
//!   δ_i = δ_i^free − Σ_j (G_ij + W_ij) λ_j,   λ_i = φ_i(δ_i),
//! ```
//! where `δ_i^free` is the compression the predicted motion alone would give, `G_ij = N_iᵀ A⁻¹
//! N_j` the track's effective compliance between the contact points (the track's effective
//! stiffness `A` factorised once; its columns at the contact elements recomputed only when a
//! contact enters a new element) and `W_ij = (A_vv⁻¹)_{c_i c_j}` the vehicle's between its
//! contact dofs `c_i` (`A_vv = K + 2/h C + 4/h² M`, `n × n`, inverted once by LAPACK).
//!
//! The contact laws, per contact `j` about its static state, from the vehicle's data (static
//! load `P_j`, N, the total on the contact; spring `k_j`, N/m):
//! - linear: `φ_j(δ) = k_j δ` (eq. 22): `(I + K_h (G + W)) λ = K_h δ^free`, one `W × W` solve
//!   a step;
//! - Hertz: `φ_j(δ) = P_j [((δ_s,j + δ)₊/δ_s,j)^{3/2} − 1]` with the static compression
//!   `δ_s,j = 3 P_j / (2 k_j)`, so that its tangent at δ = 0 is `k_j`; zero total force when
//!   the contact is lost. For the paper's wheelset (`P_j = 2 P_0`, `k_j = 3 P_0^{1/3}/G`) this
//!   is `δ_s = G P_0^{2/3}`, per wheel `f = (δ/G)^{3/2}` with Table 1's `G`. The `W` equations
//!   are the stationarity conditions of a strictly convex function of δ, so Newton's method
//!   (one `W × W` solve an iteration) with a backtracking line search on it converges from any
//!   start.
//!
//! The track carries the total contact loads `P_j + λ_j` at the contact points, so a moving
//! vehicle on a discretely supported rail is excited by its static load at the sleeper-passing
//! frequency V/l even on a smooth rail; a sample starts from the static equilibrium at the
//! initial positions. The vehicle runs towards −x (contact 1 leads), meeting the profile fixed
//! in space: contact j meets `z(s − d_j)` after travelling `s`, as in the fixed mode.

use super::vehicle_data::{check_positions, inverse, solve_dense, VehicleData};
use super::{BandPair, Responses, SymBand, TrackBands};
use crate::coupled::CoupledModel;
use crate::error::{Error, Result};
use crate::periodic::FiniteChain;
use crate::scalar::c64;
use crate::track::{Track, TrackParams};
use crate::vehicle::{layouts, LinearVehicle, VehicleParams};

/// The contact law.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ContactLaw {
    /// The linearised Hertz spring `k_j` of each contact (eq. 22; as PEM).
    Linear,
    /// Hertz's law of each contact (module documentation; per wheel of the paper's wheelset
    /// `f = (δ/G)^{3/2}`), zero when the contact is lost.
    Hertz,
}

/// How the contact points move.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Motion {
    /// The contact points stay where they are (PEM's assumption).
    Fixed,
    /// The contact points run at the speed along the track.
    Moving {
        /// How far the vehicle travels, m (the simulated time × the speed): the track covers it.
        travel_m: f64,
        /// The length of the finite track, m; 0 for just enough (the travel, the wheelbase and
        /// a margin at each end). A longer track is centred on the travel.
        track_length_m: f64,
    },
}

/// Where and how a [`ContactSystem`] runs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContactOptions {
    /// Where the vehicle's reference point (contact 1 of the paper's, wheelset 1) is at the
    /// start, m: its offset into its span (as [`CoupledModel::new`], `0 ..= l`); contact `j`
    /// is `d_j` behind it ([`LinearVehicle::contact_positions`]).
    pub first_wheel_offset: f64,
    /// Rail beyond the outer contacts at every time, m (> 0;
    /// [`crate::track::fem::DEFAULT_MARGIN`] is 20 m).
    pub margin: f64,
    /// The speed, m/s (for the lags, and the motion of the contact points when moving).
    pub speed: f64,
    /// The time step, s.
    pub time_step: f64,
    /// The contact law.
    pub law: ContactLaw,
    /// Fixed or moving contact points.
    pub motion: Motion,
}

/// The columns of `A⁻¹` at the rail dofs of the element a contact is in.
#[derive(Debug, Clone)]
struct ElementColumns {
    /// (cell, element in the cell).
    key: (i64, usize),
    /// (index into the element's shape functions, global unknown) of its rail dofs.
    dofs: Vec<(usize, usize)>,
    /// `A⁻¹ e_g` per dof.
    cols: Vec<Vec<f64>>,
}

/// The vehicle on the finite track with moving or fixed contact points and a linear or Hertz
/// contact law, ready to step (module documentation).
#[derive(Debug, Clone)]
pub struct ContactSystem {
    h: f64,
    speed: f64,
    lags: Vec<f64>,
    law: ContactLaw,
    moving: bool,
    /// How far the vehicle may travel, m (the track covers it).
    travel: f64,
    x0: Vec<f64>,
    track: Track<c64>,
    chain: FiniteChain<c64>,
    /// The track's `M` and `C` as full rows, for the right-hand side of every step.
    md: BandPair,
    lu: SymBand,
    vehicle: VehicleData,
    /// The vehicle's effective stiffness, inverted (`n × n`, row-major).
    av_inv: Vec<f64>,
    /// The track's static deflection at the initial positions.
    u_static: Vec<f64>,
    /// `N_iᵀ u_static` at the initial positions.
    w_ref: Vec<f64>,
    nt: usize,
    paper: bool,
}

/// The state of one sample of a [`ContactSystem`]: the Newmark state and the columns of the
/// elements the contacts are in.
#[derive(Debug, Clone)]
pub struct ContactRun {
    /// The Newmark state (track unknowns, then the vehicle's `n`), total displacements of the
    /// track (with its static deflection), the vehicle's about its static equilibrium.
    pub state: super::State,
    /// How far the vehicle has travelled, m: `n V h` after `n` steps (set by
    /// [`ContactSystem::step`] from its count of steps, not summed, so that no rounding drifts).
    pub travelled: f64,
    /// Steps taken.
    steps: u64,
    cache: Vec<Option<ElementColumns>>,
    delta: Vec<f64>,
    rhs: Vec<f64>,
    xm: Vec<f64>,
    xc: Vec<f64>,
    /// Per step: the shape values at the contacts (4 per contact), the vehicle's predicted
    /// motion (n), the free compressions (W) and the compliance (W × W).
    shapes: Vec<[f64; 4]>,
    uv: Vec<f64>,
    dfree: Vec<f64>,
    comp: Vec<f64>,
    /// The linear law's matrix `I + K_h (G + W)` (W × W).
    lin: Vec<f64>,
}

/// What one step of a [`ContactSystem`] gives.
#[derive(Debug, Clone, PartialEq)]
pub struct ContactStep {
    /// The responses at the end of the step.
    pub responses: Responses,
    /// Newton iterations of the contact law (0 for the linear law).
    pub iterations: usize,
}

impl ContactSystem {
    /// The paper's vehicle `vehicle` ([`layouts::paper`], through
    /// [`from_vehicle`](Self::from_vehicle)) on the finite clamped track of `track` (viscous
    /// damping) as `options` say, wheelset 1 at `first_wheel_offset` (as
    /// [`CoupledModel::new`]).
    ///
    /// # Errors
    /// As [`from_vehicle`](Self::from_vehicle); as [`CoupledModel::new`].
    pub fn new(
        vehicle: &VehicleParams,
        track: &TrackParams,
        options: &ContactOptions,
    ) -> Result<Self> {
        crate::error::positive("time_step", options.time_step)?;
        crate::error::positive("speed", options.speed)?;
        crate::error::positive("margin", options.margin)?;
        let model = CoupledModel::<c64>::new(vehicle, track, options.first_wheel_offset)?;
        let v = layouts::paper(vehicle)?;
        // Table 1's δ_s = G P_0^{2/3} per wheel: 3 P_j / (2 k_j) to rounding, as it always was
        let ds = vehicle.contact_constant * vehicle.static_wheel_load().powf(2.0 / 3.0);
        let mut sys = Self::at_positions(&v, track, &model.wheel_positions(), options)?
            .with_static_compressions(&[ds; 4])?;
        sys.paper = true;
        Ok(sys)
    }

    /// The same system with Hertz's static compression of contact `j` given, `delta_s[j]` m
    /// (finite, > 0), instead of `3 P_j / (2 k_j)` from the vehicle's data: for a vehicle whose
    /// contacts come with Hertz's constant `G` (m/N^{2/3}), `δ_s = G (P_j/2)^{2/3}` per wheel
    /// of a wheelset, which the data's form equals to rounding (the paper's entry point,
    /// [`new`](Self::new), gives Table 1's). The law's tangent at the static state is then
    /// `3 P_j / (2 δ_s,j)`; the linear law does not use it.
    ///
    /// # Errors
    /// [`Error::InvalidInput`] naming `static_compressions` for a count other than the
    /// contacts', or a value not finite and > 0.
    pub fn with_static_compressions(mut self, delta_s: &[f64]) -> Result<Self> {
        let w = self.wheels();
        if delta_s.len() != w {
            return Err(Error::InvalidInput {
                name: "static_compressions",
                reason: format!(
                    "{} values for {w} contacts (one per contact)",
                    delta_s.len()
                ),
            });
        }
        if let Some((j, d)) = delta_s
            .iter()
            .enumerate()
            .find(|(_, d)| !(d.is_finite() && **d > 0.0))
        {
            return Err(Error::InvalidInput {
                name: "static_compressions",
                reason: format!("contact {j}: {d} m (must be finite and > 0)"),
            });
        }
        self.vehicle.delta_s = delta_s.to_vec();
        Ok(self)
    }

    /// `vehicle` on the finite clamped track of `track` (viscous damping) as `options` say:
    /// its reference point at `options.first_wheel_offset` m (in `0 ..= l`, the sleeper
    /// spacing), contact `j` at `first_wheel_offset + d_j`
    /// ([`LinearVehicle::contact_positions`]); the track holds `margin` m of rail beyond the
    /// outer contacts over the whole motion. The contact laws from the vehicle's data (module
    /// documentation).
    ///
    /// # Errors
    /// [`Error::InvalidInput`] naming `damping` for hysteretic damping, or `track_length_m` for
    /// a track shorter than the travel needs; [`Error::InvalidParameter`] naming
    /// `first_wheel_offset`, `time_step`, `speed`, `margin`, `travel_m` or `track_length_m`;
    /// the track's own errors.
    pub fn from_vehicle(
        vehicle: &LinearVehicle,
        track: &TrackParams,
        options: &ContactOptions,
    ) -> Result<Self> {
        let off = options.first_wheel_offset;
        let l = track.sleeper_spacing;
        if !(off.is_finite() && (0.0..=l).contains(&off)) {
            return Err(Error::InvalidParameter {
                name: "first_wheel_offset",
                value: off,
                allowed: "finite, within [0, sleeper_spacing] (m)",
            });
        }
        Self::at_positions(vehicle, track, &vehicle.contact_positions(off), options)
    }

    /// The system with contact `j` starting at `x0[j]` (m).
    fn at_positions(
        vehicle: &LinearVehicle,
        track: &TrackParams,
        x0: &[f64],
        options: &ContactOptions,
    ) -> Result<Self> {
        let ContactOptions {
            margin,
            speed,
            time_step: h,
            law,
            motion,
            ..
        } = *options;
        crate::error::positive("time_step", h)?;
        crate::error::positive("speed", speed)?;
        crate::error::positive("margin", margin)?;
        let vd = VehicleData::new(vehicle)?;
        check_positions(x0, vd.wheels(), track.sleeper_spacing)?;
        let lags = vehicle.lags(speed)?;
        let lo = x0.iter().copied().fold(f64::INFINITY, f64::min);
        let hi = x0.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        let (moving, travel, cover, margin) = match motion {
            Motion::Fixed => (false, 0.0, vec![lo, hi], margin),
            Motion::Moving {
                travel_m,
                track_length_m,
            } => {
                crate::error::non_negative("travel_m", travel_m)?;
                crate::error::non_negative("track_length_m", track_length_m)?;
                let need = hi - (lo - travel_m) + 2.0 * margin;
                let margin = if track_length_m == 0.0 {
                    margin
                } else if track_length_m >= need {
                    margin + 0.5 * (track_length_m - need)
                } else {
                    return Err(Error::InvalidInput {
                        name: "track_length_m",
                        reason: format!(
                            "{track_length_m} m is too short: the travel ({travel_m:.1} m), the \
                             wheelbase and {margin} m at each end need at least {need:.1} m \
                             (or 0 for just enough)"
                        ),
                    });
                };
                (true, travel_m, vec![lo - travel_m, hi], margin)
            }
        };
        let TrackBands {
            track: t,
            chain,
            kb,
            cb,
            mb,
            eff,
        } = TrackBands::new(track, &cover, margin, h)?;
        let nt = chain.unknowns();
        let lu = eff.cholesky()?;
        let av_inv = inverse(
            &vd.effective(h),
            "vehicle effective stiffness of the time step",
        )?;
        let mut sys = Self {
            h,
            speed,
            lags,
            law,
            moving,
            travel,
            x0: x0.to_vec(),
            track: t,
            chain,
            md: BandPair::new(&mb, &cb),
            lu,
            vehicle: vd,
            av_inv,
            u_static: Vec::new(),
            w_ref: Vec::new(),
            nt,
            paper: false,
        };
        // the static deflection under the static contact loads at the initial positions
        let k = kb.cholesky()?;
        let mut us = vec![0.0; nt];
        let shapes: Vec<Vec<(usize, f64)>> = x0.iter().map(|&x| sys.shape(x)).collect();
        for (s, p) in shapes.iter().zip(&sys.vehicle.loads) {
            for &(g, v) in s {
                us[g] -= p * v;
            }
        }
        k.solve(&mut us);
        sys.w_ref = shapes
            .iter()
            .map(|s| s.iter().map(|&(g, v)| v * us[g]).sum())
            .collect();
        sys.u_static = us;
        Ok(sys)
    }

    /// The (global unknown, shape value) pairs of the rail point at `x` (m).
    fn shape(&self, x: f64) -> Vec<(usize, f64)> {
        let (first, _) = self.chain.span();
        let (c, xi) = self.track.locate(x);
        let v = self.track.rail_point_in_cell(c, xi).shape_values();
        v.iter()
            .enumerate()
            .filter(|(_, v)| **v != 0.0)
            .filter_map(|(j, &v)| self.chain.global((c - first) as usize, j).map(|g| (g, v)))
            .collect()
    }

    /// Number of unknowns (track, then the vehicle's `n`).
    pub fn len(&self) -> usize {
        self.nt + self.vehicle.n
    }

    /// True when the system has no unknown (never).
    pub fn is_empty(&self) -> bool {
        false
    }

    /// The time step, s.
    pub fn time_step(&self) -> f64 {
        self.h
    }

    /// The speed, m/s.
    pub fn speed(&self) -> f64 {
        self.speed
    }

    /// The lags `t_j = d_j / V`, s.
    pub fn lags(&self) -> &[f64] {
        &self.lags
    }

    /// The number of contacts `W`.
    pub fn wheels(&self) -> usize {
        self.vehicle.wheels()
    }

    /// The number of the vehicle's dofs `n`.
    pub fn vehicle_dofs(&self) -> usize {
        self.vehicle.n
    }

    /// The contact law.
    pub fn law(&self) -> ContactLaw {
        self.law
    }

    /// The static Hertz compression of contact 1, m: the paper's `δ_s = G P_0^{2/3}` of a
    /// wheel ([`static_compressions`](Self::static_compressions) for every contact).
    pub fn static_compression(&self) -> f64 {
        self.vehicle.delta_s[0]
    }

    /// The static Hertz compression of each contact, `δ_s,j = 3 P_j / (2 k_j)`, m (module
    /// documentation).
    pub fn static_compressions(&self) -> &[f64] {
        &self.vehicle.delta_s
    }

    /// How far the vehicle may travel, m (0 with fixed contact points).
    pub fn travel(&self) -> f64 {
        self.travel
    }

    /// Half the static load of contact 1, N: the paper's static load of one wheel `P_0`
    /// ([`static_loads`](Self::static_loads) for every contact).
    pub fn static_wheel_load(&self) -> f64 {
        0.5 * self.vehicle.loads[0]
    }

    /// The static load of each contact `P_j`, N (compression positive; the paper's `2 P_0`
    /// per wheelset).
    pub fn static_loads(&self) -> &[f64] {
        &self.vehicle.loads
    }

    /// The names of a run's series ([`super::MonteCarlo::run_outputs`]): the vehicle's
    /// outputs, then `contact j force` (N), j from 1.
    pub fn series_names(&self) -> Vec<String> {
        self.vehicle.series_names()
    }

    /// True when built by [`new`](Self::new) (the paper's vehicle from its parameters).
    pub(super) fn is_paper(&self) -> bool {
        self.paper
    }

    /// Empty responses of this system's sizes.
    pub(super) fn empty_responses(&self) -> Responses {
        let vd = &self.vehicle;
        Responses::zeros(vd.n, vd.wheels(), vd.outputs.len())
    }

    /// A sample at rest in the static equilibrium at the initial positions.
    pub fn start(&self) -> ContactRun {
        let (n, w) = (self.len(), self.wheels());
        let mut state = super::State::rest(n);
        state.u[..self.nt].copy_from_slice(&self.u_static);
        ContactRun {
            state,
            travelled: 0.0,
            steps: 0,
            cache: vec![None; w],
            delta: vec![0.0; w],
            rhs: vec![0.0; n],
            xm: vec![0.0; n],
            xc: vec![0.0; n],
            shapes: vec![[0.0; 4]; w],
            uv: vec![0.0; self.vehicle.n],
            dfree: vec![0.0; w],
            comp: vec![0.0; w * w],
            lin: vec![0.0; w * w],
        }
    }

    /// The track coordinate of contact `i` after travelling `s` m.
    pub fn wheel_position(&self, i: usize, s: f64) -> f64 {
        if self.moving {
            self.x0[i] - s
        } else {
            self.x0[i]
        }
    }
    /// Makes `cache` hold the columns of the element at `x`, and returns the shape values on
    /// its dofs (in the order of `cache.dofs`; no allocation unless the element changes).
    fn columns(&self, cache: &mut Option<ElementColumns>, x: f64) -> [f64; 4] {
        let (first, _) = self.chain.span();
        let (c, xi) = self.track.locate(x);
        let p = self.track.params();
        let ne = p.elements_per_span;
        let le = p.sleeper_spacing / ne as f64;
        let e = ((xi / le).floor().max(0.0) as usize).min(ne - 1);
        if cache.as_ref().map(|k| k.key) != Some((c, e)) {
            // the element's rail dofs 2e..2e+4 (the cell's original order) in the chain's
            // order [a, b, i], and their global unknowns
            let perm = self.track.cell().perm();
            let dofs: Vec<(usize, usize)> = (0..4)
                .filter_map(|q| {
                    let j = perm.iter().position(|&old| old == 2 * e + q)?;
                    self.chain.global((c - first) as usize, j).map(|g| (q, g))
                })
                .collect();
            let cols = dofs
                .iter()
                .map(|&(_, g)| {
                    let mut b = vec![0.0; self.nt];
                    b[g] = 1.0;
                    self.lu.solve(&mut b);
                    b
                })
                .collect();
            *cache = Some(ElementColumns {
                key: (c, e),
                dofs,
                cols,
            });
        }
        let n = crate::track::rail::element_shape(&p.rail_section(), xi - e as f64 * le, le);
        let k = cache.as_ref().expect("filled above");
        let mut out = [0.0; 4];
        for (o, &(q, _)) in out.iter_mut().zip(&k.dofs) {
            *o = n[q];
        }
        out
    }

    /// One step: the vehicle travels on to `(n + 1) V h` after `n` steps and the irregularities
    /// under the contacts at the end of the step are `r` (m, one per contact).
    ///
    /// # Errors
    /// [`Error::InvalidInput`] naming `irregularities` unless `r` has one entry per contact;
    /// [`Error::InvalidParameter`] naming `travel_m` when the step would take the vehicle
    /// beyond the travel the track was built for; [`Error::Singular`] if the contact equations
    /// cannot be solved (Newton fails to converge in 100 iterations, or a singular compliance).
    pub fn step(&self, run: &mut ContactRun, r: &[f64]) -> Result<ContactStep> {
        let mut responses = self.empty_responses();
        let iterations = self.step_into(run, r, &mut responses)?;
        Ok(ContactStep {
            responses,
            iterations,
        })
    }

    /// [`step`](Self::step) with the responses written into `out` (of this system's sizes, as
    /// from a previous step): no allocation per step unless a contact enters a new element.
    /// Returns the Newton iterations of the contact law (0 for the linear law).
    ///
    /// # Errors
    /// As [`step`](Self::step).
    pub fn step_into(&self, run: &mut ContactRun, r: &[f64], out: &mut Responses) -> Result<usize> {
        let w = self.wheels();
        if r.len() != w {
            return Err(Error::InvalidInput {
                name: "irregularities",
                reason: format!("{} values for {w} contacts (one per contact)", r.len()),
            });
        }
        let s_next = self.next_travel(run)?;
        for i in 0..w {
            let x = self.wheel_position(i, s_next);
            run.shapes[i] = self.columns(&mut run.cache[i], x);
        }
        self.predict(run, r);
        let ContactRun {
            cache,
            delta,
            shapes,
            uv,
            dfree,
            comp,
            rhs,
            lin: a,
            ..
        } = &mut *run;
        let lambda = &mut out.wheelset_force;
        let iterations = match self.law {
            ContactLaw::Linear => {
                // I + K_h C
                let kh = &self.vehicle.kh;
                for (q, x) in a.iter_mut().enumerate() {
                    *x = f64::from(u8::from(q / w == q % w)) + kh[q / w] * comp[q];
                }
                for i in 0..w {
                    lambda[i] = kh[i] * dfree[i];
                }
                solve_dense(a, lambda, w)?;
                0
            }
            ContactLaw::Hertz => self.hertz(comp, dfree, delta, lambda)?,
        };
        // u_t = y_t − Σ_j λ_j A⁻¹ N_j, u_v = y_v + A_vv⁻¹ E λ
        let nt = self.nt;
        let (yt, yv) = rhs.split_at_mut(nt);
        for (j, k) in cache.iter().enumerate() {
            let k = k.as_ref().expect("filled by columns");
            for (col, v) in k.cols.iter().zip(shapes[j].iter()) {
                let f = lambda[j] * v;
                for (y, c) in yt.iter_mut().zip(col) {
                    *y -= f * c;
                }
            }
        }
        let (n, dofs) = (self.vehicle.n, &self.vehicle.dofs);
        for (rr, y) in yv.iter_mut().enumerate() {
            *y = uv[rr]
                + (0..w)
                    .map(|j| self.av_inv[rr * n + dofs[j]] * lambda[j])
                    .sum::<f64>();
        }
        self.finish_step(run, s_next, out)?;
        Ok(iterations)
    }

    /// The travel at the end of the next step, m, from the count of steps: a sum of N steps
    /// drifts by about N ε (46 080 steps of a 60 s-class run refused their last step as beyond
    /// the travel).
    fn next_travel(&self, run: &ContactRun) -> Result<f64> {
        let s_next = if self.moving {
            (run.steps + 1) as f64 * self.h * self.speed
        } else {
            0.0
        };
        if s_next > self.travel * (1.0 + 1e-12) + 1e-12 {
            return Err(Error::InvalidParameter {
                name: "travel_m",
                value: self.travel,
                allowed: "at least the distance stepped: the vehicle would leave the track",
            });
        }
        Ok(s_next)
    }

    /// The predictor: `y = A⁻¹ (rhs without the contact forces)` for the track (in
    /// `run.rhs`'s track part) and the vehicle (`run.uv`), the free compressions `δ^free` and
    /// the compliance `G + W` at the contacts (`run.dfree`, `run.comp`).
    fn predict(&self, run: &mut ContactRun, r: &[f64]) {
        let (nt, h, w, n) = (self.nt, self.h, self.wheels(), self.vehicle.n);
        let (c1, c2) = (4.0 / (h * h), 4.0 / h);
        let ContactRun {
            state: st,
            cache,
            rhs,
            xm,
            xc,
            shapes,
            uv,
            dfree,
            comp,
            ..
        } = run;
        // rhs = M (c1 u + c2 v + a) + C (2/h u + v), track and vehicle
        for i in 0..self.len() {
            xm[i] = c1 * st.u[i] + c2 * st.v[i] + st.a[i];
            xc[i] = 2.0 / h * st.u[i] + st.v[i];
        }
        self.md.set(&xm[..nt], &xc[..nt], &mut rhs[..nt]);
        self.vehicle
            .apply_mass_damping(&xm[nt..], &xc[nt..], &mut rhs[nt..]);
        let col = |i: usize| cache[i].as_ref().expect("filled by columns");
        // the static contact loads on the rail
        for (i, (sv, p)) in shapes.iter().zip(&self.vehicle.loads).enumerate() {
            let k = col(i);
            for (&(_, g), v) in k.dofs.iter().zip(sv.iter()) {
                rhs[g] -= p * v;
            }
        }
        let (yt, yv) = rhs.split_at_mut(nt);
        self.lu.solve(yt);
        for (rr, u) in uv.iter_mut().enumerate() {
            let row = &self.av_inv[rr * n..(rr + 1) * n];
            *u = (0..n).map(|c| row[c] * yv[c]).sum();
        }
        let dofs = &self.vehicle.dofs;
        for i in 0..w {
            let rail: f64 = col(i)
                .dofs
                .iter()
                .zip(shapes[i].iter())
                .map(|(&(_, g), v)| v * yt[g])
                .sum();
            dfree[i] = rail - self.w_ref[i] + r[i] - uv[dofs[i]];
        }
        for i in 0..w {
            for j in 0..w {
                let (ki, ni) = (col(i), &shapes[i]);
                let (kj, nj) = (col(j), &shapes[j]);
                let mut g = 0.0;
                for (&(_, ga), va) in ki.dofs.iter().zip(ni.iter()) {
                    for (col, vb) in kj.cols.iter().zip(nj.iter()) {
                        g += va * vb * col[ga];
                    }
                }
                comp[i * w + j] = g + self.av_inv[dofs[i] * n + dofs[j]];
            }
        }
    }

    /// The corrector's end: Newmark's update of the state from the displacements in
    /// `run.rhs`, the step counted, and the responses (the forces already in
    /// `out.wheelset_force`).
    fn finish_step(&self, run: &mut ContactRun, s_next: f64, out: &mut Responses) -> Result<()> {
        let (nt, h) = (self.nt, self.h);
        let (c1, c2) = (4.0 / (h * h), 4.0 / h);
        let st = &mut run.state;
        for i in 0..self.len() {
            let du = run.rhs[i] - st.u[i];
            let vn = 2.0 / h * du - st.v[i];
            let an = c1 * du - c2 * st.v[i] - st.a[i];
            st.u[i] = run.rhs[i];
            st.v[i] = vn;
            st.a[i] = an;
        }
        run.travelled = s_next;
        run.steps += 1;
        let lambda = &out.wheelset_force;
        if !lambda.iter().all(|l| l.is_finite()) {
            return Err(Error::NonFinite {
                what: "time-domain contact force",
                omega: 0.0,
            });
        }
        let vd = &self.vehicle;
        for (i, lost) in out.contact_lost.iter_mut().enumerate() {
            *lost = match self.law {
                ContactLaw::Linear => vd.loads[i] + lambda[i] < 0.0,
                ContactLaw::Hertz => vd.delta_s[i] + run.delta[i] <= 0.0,
            };
        }
        out.vehicle_acceleration.copy_from_slice(&st.a[nt..]);
        vd.outputs_into(
            &st.u[nt..],
            &st.v[nt..],
            &st.a[nt..],
            &out.wheelset_force,
            &mut out.outputs,
        );
        Ok(())
    }

    /// Hertz's law: Newton on the compressions δ from the previous step's, with a backtracking
    /// line search on `ψ(δ) = ½ (δ − δ_f)ᵀ C⁻¹ (δ − δ_f) + Σ Φ_j(δ_j)` (`Φ_j' = φ_j`), strictly
    /// convex; writes the contact forces into `lambda` and returns the iterations.
    fn hertz(
        &self,
        comp: &[f64],
        dfree: &[f64],
        delta: &mut [f64],
        lambda: &mut [f64],
    ) -> Result<usize> {
        let w = self.wheels();
        let (p, ds) = (&self.vehicle.loads, &self.vehicle.delta_s);
        let phi = |j: usize, d: f64| p[j] * (((ds[j] + d).max(0.0) / ds[j]).powf(1.5) - 1.0);
        let dphi = |j: usize, d: f64| 1.5 * p[j] / ds[j] * ((ds[j] + d).max(0.0) / ds[j]).sqrt();
        let big_phi =
            |j: usize, d: f64| p[j] * (ds[j] / 2.5 * ((ds[j] + d).max(0.0) / ds[j]).powf(2.5) - d);
        // C⁻¹ column by column
        let mut cinv = vec![0.0; w * w];
        let mut a = vec![0.0; w * w];
        let mut e = vec![0.0; w];
        for j in 0..w {
            a.copy_from_slice(comp);
            e.iter_mut()
                .enumerate()
                .for_each(|(i, x)| *x = f64::from(u8::from(i == j)));
            solve_dense(&mut a, &mut e, w)?;
            for i in 0..w {
                cinv[i * w + j] = e[i];
            }
        }
        let psi = |d: &[f64], e: &mut [f64]| {
            for i in 0..w {
                e[i] = d[i] - dfree[i];
            }
            let mut q = 0.0;
            for i in 0..w {
                for j in 0..w {
                    q += e[i] * cinv[i * w + j] * e[j];
                }
            }
            0.5 * q + (0..w).map(|j| big_phi(j, d[j])).sum::<f64>()
        };
        let ds_min = ds.iter().copied().fold(f64::INFINITY, f64::min);
        let mut d = delta.to_vec();
        let (mut step_p, mut next) = (vec![0.0; w], vec![0.0; w]);
        for it in 1..=100 {
            // F = δ + C φ(δ) − δ_f, J = I + C diag φ'
            for i in 0..w {
                step_p[i] = -(d[i] + (0..w).map(|j| comp[i * w + j] * phi(j, d[j])).sum::<f64>()
                    - dfree[i]);
                for j in 0..w {
                    a[i * w + j] = f64::from(u8::from(i == j)) + comp[i * w + j] * dphi(j, d[j]);
                }
            }
            solve_dense(&mut a, &mut step_p, w)?;
            // near the solution (a step below 1e-6 δ_s) the full step is taken: there ψ's
            // decrease is below its rounding; farther away, backtracking (Armijo) on ψ
            let pmax = step_p.iter().fold(0.0f64, |m, x| m.max(x.abs()));
            for i in 0..w {
                next[i] = d[i] + step_p[i];
            }
            if pmax > 1e-6 * ds_min {
                let p0v = psi(&d, &mut e);
                let slope: f64 = (0..w)
                    .map(|i| {
                        let g: f64 = (0..w)
                            .map(|j| cinv[i * w + j] * (d[j] - dfree[j]))
                            .sum::<f64>()
                            + phi(i, d[i]);
                        g * step_p[i]
                    })
                    .sum();
                let mut t = 1.0;
                for _ in 0..60 {
                    for i in 0..w {
                        next[i] = d[i] + t * step_p[i];
                    }
                    if psi(&next, &mut e) <= p0v + 1e-4 * t * slope.min(0.0) {
                        break;
                    }
                    t *= 0.5;
                }
            }
            let step = (0..w).map(|i| (next[i] - d[i]).abs()).fold(0.0, f64::max);
            d.copy_from_slice(&next);
            if step <= 1e-12 * ds_min {
                delta.copy_from_slice(&d);
                for (l, (j, &dj)) in lambda.iter_mut().zip(d.iter().enumerate()) {
                    *l = phi(j, dj);
                }
                return Ok(it);
            }
        }
        Err(Error::Singular {
            what: "Hertz contact: Newton's method did not converge in 100 iterations",
            omega: 0.0,
        })
    }
}
