//! The vehicle on the finite track with the contact forces as the unknowns of each step: the
//! contact points may move along the rail (sleeper passing, the moving static load) and the
//! contact law may be Hertz's, with loss of contact.
//!
//! # The step
//! The track and the vehicle are stepped by Newmark's average-acceleration method as in
//! [`FixedContact`](super::FixedContact), but without the contact springs in the effective
//! stiffness: the four wheelset forces `λ_i` (compression positive) are found per step from
//! ```text
//!   δ_i = δ_i^free − Σ_j (G_ij + W_ij) λ_j,   λ_i = φ(δ_i),
//! ```
//! where `δ_i^free` is the compression the predicted motion alone would give, `G_ij = N_iᵀ A⁻¹
//! N_j` the track's effective compliance between the contact points (the track's effective
//! stiffness `A` factorised once; its columns at the four contact elements recomputed only when
//! a wheel enters a new element) and `W` the vehicle's (`A_vv⁻¹` on the wheelset rows).
//!
//! The contact laws, per wheelset (two wheels) about the static state:
//! - linear: `φ(δ) = k_h δ`, `k_h = 3 P_0^{1/3}/G` (eq. 22);
//! - Hertz: `φ(δ) = 2 P_0 [((δ_s + δ)₊/δ_s)^{3/2} − 1]` with the static compression
//!   `δ_s = G P_0^{2/3}` (per wheel `f = (δ/G)^{3/2}`, Table 1's `G`), zero total force when
//!   the wheel leaves the rail; its tangent at δ = 0 is `k_h`. The four equations are the
//!   stationarity conditions of a strictly convex function of δ, so Newton's method with a
//!   backtracking line search on it converges from any start.
//!
//! The track carries the total wheel loads `2 P_0 + λ_i` at the contact points, so a moving
//! vehicle on a discretely supported rail is excited by its static load at the sleeper-passing
//! frequency V/l even on a smooth rail; a sample starts from the static equilibrium at the
//! initial positions. The vehicle runs towards −x (wheelset 1 leads), meeting the profile fixed
//! in space: wheelset j meets `z(s − d_j)` after travelling `s`, as in the fixed mode.

use super::{dense_inverse, BandPair, Responses, SymBand, TrackBands};
use crate::coupled::{CoupledModel, WHEELS};
use crate::error::{Error, Result};
use crate::periodic::FiniteChain;
use crate::scalar::c64;
use crate::track::{Track, TrackParams};
use crate::vehicle::{Vehicle, VehicleParams, VEHICLE_DOFS, WHEEL_DOF0};
use ndarray::Array2;

/// The contact law.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ContactLaw {
    /// The linearised Hertz spring `k_h` of eq. 22 (as PEM).
    Linear,
    /// Hertz's `f = (δ/G)^{3/2}` per wheel, zero when the wheel leaves the rail.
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
    /// Offset of wheelset 1 into its span at the start, m (as [`CoupledModel::new`]).
    pub first_wheel_offset: f64,
    /// Rail beyond the outer wheels at every time, m (> 0; [`crate::track::fem::DEFAULT_MARGIN`]
    /// is 20 m).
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

/// The columns of `A⁻¹` at the rail dofs of the element a wheel is in.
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
    lags: [f64; WHEELS],
    law: ContactLaw,
    moving: bool,
    /// How far the vehicle may travel, m (the track covers it).
    travel: f64,
    x0: [f64; WHEELS],
    track: Track<c64>,
    chain: FiniteChain<c64>,
    /// The track's `M` and `C` as full rows, for the right-hand side of every step.
    md: BandPair,
    lu: SymBand,
    vm: [[f64; VEHICLE_DOFS]; VEHICLE_DOFS],
    vc: [[f64; VEHICLE_DOFS]; VEHICLE_DOFS],
    /// The vehicle's effective stiffness, inverted.
    av_inv: [[f64; VEHICLE_DOFS]; VEHICLE_DOFS],
    p0: f64,
    kh: f64,
    delta_s: f64,
    /// The track's static deflection at the initial positions.
    u_static: Vec<f64>,
    /// `N_iᵀ u_static` at the initial positions.
    w_ref: [f64; WHEELS],
    nt: usize,
}

/// The state of one sample of a [`ContactSystem`]: the Newmark state and the columns of the
/// elements the wheels are in.
#[derive(Debug, Clone)]
pub struct ContactRun {
    /// The Newmark state (track unknowns, then the vehicle's ten), total displacements of the
    /// track (with its static deflection), the vehicle's about its static equilibrium.
    pub state: super::State,
    /// How far the vehicle has travelled, m: `n V h` after `n` steps (set by
    /// [`ContactSystem::step`] from its count of steps, not summed, so that no rounding drifts).
    pub travelled: f64,
    /// Steps taken.
    steps: u64,
    cache: [Option<ElementColumns>; WHEELS],
    delta: [f64; WHEELS],
    rhs: Vec<f64>,
    xm: Vec<f64>,
    xc: Vec<f64>,
}

/// What one step of a [`ContactSystem`] gives.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContactStep {
    /// The responses at the end of the step.
    pub responses: Responses,
    /// Newton iterations of the contact law (0 for the linear law).
    pub iterations: usize,
}

/// Solves the 4×4 system `a x = b` by Gaussian elimination with partial pivoting.
fn solve4(mut a: [[f64; WHEELS]; WHEELS], mut b: [f64; WHEELS]) -> Result<[f64; WHEELS]> {
    for k in 0..WHEELS {
        let p = (k..WHEELS)
            .max_by(|&i, &j| a[i][k].abs().total_cmp(&a[j][k].abs()))
            .unwrap_or(k);
        if !(a[p][k].abs() > 0.0 && a[p][k].is_finite()) {
            return Err(Error::Singular {
                what: "contact compliance of the time step",
                omega: 0.0,
            });
        }
        a.swap(k, p);
        b.swap(k, p);
        for r in k + 1..WHEELS {
            let l = a[r][k] / a[k][k];
            for c in k..WHEELS {
                a[r][c] -= l * a[k][c];
            }
            b[r] -= l * b[k];
        }
    }
    let mut x = [0.0; WHEELS];
    for k in (0..WHEELS).rev() {
        let s: f64 = (k + 1..WHEELS).map(|c| a[k][c] * x[c]).sum();
        x[k] = (b[k] - s) / a[k][k];
    }
    Ok(x)
}

impl ContactSystem {
    /// The system of `vehicle` on the finite clamped track of `track` (viscous damping) as
    /// `options` say: the track holds `margin` m of rail beyond the outer wheels over the whole
    /// motion.
    ///
    /// # Errors
    /// [`Error::InvalidInput`] naming `damping` for hysteretic damping, or `track_length_m` for
    /// a track shorter than the travel needs; [`Error::InvalidParameter`] for a bad step, speed,
    /// margin or travel; the model's own errors.
    pub fn new(
        vehicle: &VehicleParams,
        track: &TrackParams,
        options: &ContactOptions,
    ) -> Result<Self> {
        let ContactOptions {
            first_wheel_offset,
            margin,
            speed,
            time_step: h,
            law,
            motion,
        } = *options;
        crate::error::positive("time_step", h)?;
        crate::error::positive("speed", speed)?;
        crate::error::positive("margin", margin)?;
        let model = CoupledModel::<c64>::new(vehicle, track, first_wheel_offset)?;
        let x0 = model.wheel_positions();
        let lags = model.lags(speed);
        let (lo, hi) = (x0[0], x0[WHEELS - 1]);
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
        let veh = Vehicle::new(vehicle)?;
        let av = Array2::from_shape_fn((VEHICLE_DOFS, VEHICLE_DOFS), |(r, c)| {
            veh.stiffness()[[r, c]]
                + 2.0 / h * veh.damping()[[r, c]]
                + 4.0 / (h * h) * veh.mass()[[r, c]]
        });
        let av_inv = dense_inverse(&av)?;
        let arr = |m: &Array2<f64>| std::array::from_fn(|r| std::array::from_fn(|c| m[[r, c]]));
        let p0 = veh.params().static_wheel_load();
        let mut sys = Self {
            h,
            speed,
            lags,
            law,
            moving,
            travel,
            x0,
            track: t,
            chain,
            md: BandPair::new(&mb, &cb),
            lu,
            vm: arr(veh.mass()),
            vc: arr(veh.damping()),
            av_inv: arr(&av_inv),
            p0,
            kh: veh.contact_stiffness(),
            delta_s: veh.params().contact_constant * p0.powf(2.0 / 3.0),
            u_static: Vec::new(),
            w_ref: [0.0; WHEELS],
            nt,
        };
        // the static deflection under the four wheelset loads 2 P_0 at the initial positions
        let k = kb.cholesky()?;
        let mut us = vec![0.0; nt];
        let shapes: Vec<Vec<(usize, f64)>> = (0..WHEELS).map(|i| sys.shape(x0[i])).collect();
        for s in &shapes {
            for &(g, v) in s {
                us[g] -= 2.0 * p0 * v;
            }
        }
        k.solve(&mut us);
        sys.w_ref = std::array::from_fn(|i| shapes[i].iter().map(|&(g, v)| v * us[g]).sum());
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

    /// Number of unknowns (track, then the vehicle's ten).
    pub fn len(&self) -> usize {
        self.nt + VEHICLE_DOFS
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
    pub fn lags(&self) -> [f64; WHEELS] {
        self.lags
    }

    /// The contact law.
    pub fn law(&self) -> ContactLaw {
        self.law
    }

    /// The static compression of a wheel on the rail, `δ_s = G P_0^{2/3}`, m.
    pub fn static_compression(&self) -> f64 {
        self.delta_s
    }

    /// How far the vehicle may travel, m (0 with fixed contact points).
    pub fn travel(&self) -> f64 {
        self.travel
    }

    /// The static load of one wheel `P_0`, N.
    pub fn static_wheel_load(&self) -> f64 {
        self.p0
    }

    /// A sample at rest in the static equilibrium at the initial positions.
    pub fn start(&self) -> ContactRun {
        let mut state = super::State::rest(self.len());
        state.u[..self.nt].copy_from_slice(&self.u_static);
        ContactRun {
            state,
            travelled: 0.0,
            steps: 0,
            cache: std::array::from_fn(|_| None),
            delta: [0.0; WHEELS],
            rhs: vec![0.0; self.len()],
            xm: vec![0.0; self.len()],
            xc: vec![0.0; self.len()],
        }
    }

    /// The track coordinate of wheelset `i` after travelling `s` m.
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

    /// One step: the vehicle travels on to `(n + 1) V h` after `n` steps and the irregularities under
    /// the wheels at the end of the step are `r` (m).
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] naming `travel_m` when the step would take the vehicle
    /// beyond the travel the track was built for; [`Error::Singular`] if the contact equations
    /// cannot be solved (Newton fails to converge in 100 iterations, or a singular compliance).
    pub fn step(&self, run: &mut ContactRun, r: &[f64; WHEELS]) -> Result<ContactStep> {
        let (nt, h) = (self.nt, self.h);
        let (c1, c2) = (4.0 / (h * h), 4.0 / h);
        let ContactRun {
            state: st,
            travelled,
            steps,
            cache,
            delta,
            rhs,
            xm,
            xc,
        } = run;
        // from the count of steps: a sum of N steps drifts by about N ε (46 080 steps of a
        // 60 s-class run refused their last step as beyond the travel)
        let s_next = if self.moving {
            (*steps + 1) as f64 * h * self.speed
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
        // the contact elements' columns and shape values at the end of the step
        let shapes: [[f64; 4]; WHEELS] = std::array::from_fn(|i| {
            let x = self.wheel_position(i, s_next);
            self.columns(&mut cache[i], x)
        });
        let cols: [(&ElementColumns, &[f64]); WHEELS] = std::array::from_fn(|i| {
            (
                cache[i].as_ref().expect("filled by columns"),
                shapes[i].as_slice(),
            )
        });
        // rhs = M (c1 u + c2 v + a) + C (2/h u + v), track and vehicle
        for i in 0..self.len() {
            xm[i] = c1 * st.u[i] + c2 * st.v[i] + st.a[i];
            xc[i] = 2.0 / h * st.u[i] + st.v[i];
        }
        self.md.set(&xm[..nt], &xc[..nt], &mut rhs[..nt]);
        for rr in 0..VEHICLE_DOFS {
            rhs[nt + rr] = (0..VEHICLE_DOFS)
                .map(|k| self.vm[rr][k] * xm[nt + k] + self.vc[rr][k] * xc[nt + k])
                .sum();
        }
        // the static wheel loads on the rail
        for (k, n) in &cols {
            for (&(_, g), v) in k.dofs.iter().zip(n.iter()) {
                rhs[g] -= 2.0 * self.p0 * v;
            }
        }
        let (yt, yv) = rhs.split_at_mut(nt);
        self.lu.solve(yt);
        let uv: [f64; VEHICLE_DOFS] =
            std::array::from_fn(|rr| (0..VEHICLE_DOFS).map(|c| self.av_inv[rr][c] * yv[c]).sum());
        // free compression and the compliance G + W
        let dfree: [f64; WHEELS] = std::array::from_fn(|i| {
            let (k, n) = &cols[i];
            let rail: f64 = k
                .dofs
                .iter()
                .zip(n.iter())
                .map(|(&(_, g), v)| v * yt[g])
                .sum();
            rail - self.w_ref[i] + r[i] - uv[WHEEL_DOF0 + i]
        });
        let comp: [[f64; WHEELS]; WHEELS] = std::array::from_fn(|i| {
            std::array::from_fn(|j| {
                let (ki, ni) = &cols[i];
                let (kj, nj) = &cols[j];
                let mut g = 0.0;
                for (&(_, ga), va) in ki.dofs.iter().zip(ni.iter()) {
                    for (col, vb) in kj.cols.iter().zip(nj.iter()) {
                        g += va * vb * col[ga];
                    }
                }
                g + self.av_inv[WHEEL_DOF0 + i][WHEEL_DOF0 + j]
            })
        });
        let (lambda, iterations) = match self.law {
            ContactLaw::Linear => {
                let a = std::array::from_fn(|i| {
                    std::array::from_fn(|j| f64::from(u8::from(i == j)) + self.kh * comp[i][j])
                });
                (solve4(a, dfree.map(|d| self.kh * d))?, 0)
            }
            ContactLaw::Hertz => self.hertz(&comp, &dfree, delta)?,
        };
        // u_t = y_t − Σ_j λ_j A⁻¹ N_j, u_v = y_v + A_vv⁻¹ E λ
        for (j, (k, n)) in cols.iter().enumerate() {
            for (col, v) in k.cols.iter().zip(n.iter()) {
                let w = lambda[j] * v;
                for (y, c) in yt.iter_mut().zip(col) {
                    *y -= w * c;
                }
            }
        }
        let uv: [f64; VEHICLE_DOFS] = std::array::from_fn(|rr| {
            uv[rr]
                + (0..WHEELS)
                    .map(|j| self.av_inv[rr][WHEEL_DOF0 + j] * lambda[j])
                    .sum::<f64>()
        });
        yv.copy_from_slice(&uv);
        for i in 0..self.len() {
            let du = rhs[i] - st.u[i];
            let vn = 2.0 / h * du - st.v[i];
            let an = c1 * du - c2 * st.v[i] - st.a[i];
            st.u[i] = rhs[i];
            st.v[i] = vn;
            st.a[i] = an;
        }
        *travelled = s_next;
        *steps += 1;
        if !lambda.iter().all(|l| l.is_finite()) {
            return Err(Error::NonFinite {
                what: "time-domain contact force",
                omega: 0.0,
            });
        }
        let lost = std::array::from_fn(|i| match self.law {
            ContactLaw::Linear => self.p0 + 0.5 * lambda[i] < 0.0,
            ContactLaw::Hertz => self.delta_s + delta[i] <= 0.0,
        });
        Ok(ContactStep {
            responses: Responses {
                vehicle_acceleration: std::array::from_fn(|k| st.a[nt + k]),
                wheelset_force: lambda,
                contact_lost: lost,
            },
            iterations,
        })
    }

    /// Hertz's law: Newton on the compressions δ from the previous step's, with a backtracking
    /// line search on `ψ(δ) = ½ (δ − δ_f)ᵀ C⁻¹ (δ − δ_f) + Σ Φ(δ_i)` (`Φ' = φ`), strictly
    /// convex; returns the wheelset forces and the iterations.
    fn hertz(
        &self,
        comp: &[[f64; WHEELS]; WHEELS],
        dfree: &[f64; WHEELS],
        delta: &mut [f64; WHEELS],
    ) -> Result<([f64; WHEELS], usize)> {
        let (p0, ds) = (self.p0, self.delta_s);
        let phi = |d: f64| 2.0 * p0 * (((ds + d).max(0.0) / ds).powf(1.5) - 1.0);
        let dphi = |d: f64| 3.0 * p0 / ds * ((ds + d).max(0.0) / ds).sqrt();
        let big_phi = |d: f64| 2.0 * p0 * (ds / 2.5 * ((ds + d).max(0.0) / ds).powf(2.5) - d);
        // C⁻¹ column by column
        let cinv: [[f64; WHEELS]; WHEELS] = {
            let cols: Vec<[f64; WHEELS]> = (0..WHEELS)
                .map(|j| solve4(*comp, std::array::from_fn(|i| f64::from(u8::from(i == j)))))
                .collect::<Result<_>>()?;
            std::array::from_fn(|i| std::array::from_fn(|j| cols[j][i]))
        };
        let psi = |d: &[f64; WHEELS]| {
            let e: [f64; WHEELS] = std::array::from_fn(|i| d[i] - dfree[i]);
            let mut q = 0.0;
            for i in 0..WHEELS {
                for j in 0..WHEELS {
                    q += e[i] * cinv[i][j] * e[j];
                }
            }
            0.5 * q + d.iter().map(|&x| big_phi(x)).sum::<f64>()
        };
        let mut d = *delta;
        for it in 1..=100 {
            // F = δ + C φ(δ) − δ_f, J = I + C diag φ'
            let f: [f64; WHEELS] = std::array::from_fn(|i| {
                d[i] + (0..WHEELS).map(|j| comp[i][j] * phi(d[j])).sum::<f64>() - dfree[i]
            });
            let jac = std::array::from_fn(|i| {
                std::array::from_fn(|j| f64::from(u8::from(i == j)) + comp[i][j] * dphi(d[j]))
            });
            let p = solve4(jac, f.map(|v| -v))?;
            // near the solution (a step below 1e-6 δ_s) the full step is taken: there ψ's
            // decrease is below its rounding; farther away, backtracking (Armijo) on ψ
            let pmax = p.iter().fold(0.0f64, |m, x| m.max(x.abs()));
            let mut next: [f64; WHEELS] = std::array::from_fn(|i| d[i] + p[i]);
            if pmax > 1e-6 * ds {
                let p0v = psi(&d);
                let slope: f64 = (0..WHEELS)
                    .map(|i| {
                        let g: f64 = (0..WHEELS)
                            .map(|j| cinv[i][j] * (d[j] - dfree[j]))
                            .sum::<f64>()
                            + phi(d[i]);
                        g * p[i]
                    })
                    .sum();
                let mut t = 1.0;
                for _ in 0..60 {
                    next = std::array::from_fn(|i| d[i] + t * p[i]);
                    if psi(&next) <= p0v + 1e-4 * t * slope.min(0.0) {
                        break;
                    }
                    t *= 0.5;
                }
            }
            let step = (0..WHEELS)
                .map(|i| (next[i] - d[i]).abs())
                .fold(0.0, f64::max);
            d = next;
            if step <= 1e-12 * ds {
                *delta = d;
                return Ok((d.map(phi), it));
            }
        }
        Err(Error::Singular {
            what: "Hertz contact: Newton's method did not converge in 100 iterations",
            omega: 0.0,
        })
    }
}
