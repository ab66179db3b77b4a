//! The time domain: Newmark's average-acceleration integrator and the coupled vehicle on the
//! finite FEM track with the contact points fixed (the vehicle stands while the irregularity
//! passes under its wheels with the lags `t_j = d_j / V`: the assumption of PEM, so a linear
//! time-invariant system whose steady state is the frequency-domain transfer).
//!
//! # Newmark, average acceleration (β = 1/4, γ = 1/2)
//! For `M ü + C u̇ + K u = f(t)` with step `h`,
//! ```text
//!   K_eff u_{n+1} = f_{n+1} + M (4/h² u_n + 4/h u̇_n + ü_n) + C (2/h u_n + u̇_n),
//!   K_eff = K + 2/h C + 4/h² M,
//!   u̇_{n+1} = 2/h (u_{n+1} − u_n) − u̇_n,   ü_{n+1} = 4/h² (u_{n+1} − u_n) − 4/h u̇_n − ü_n:
//! ```
//! unconditionally stable, second order, no numerical damping (the energy of an undamped
//! system is conserved), period elongation `(ωh)²/12`.
//!
//! # The coupled system
//! Unknowns: the finite track's (the clamped chain of [`crate::track::fem`], viscous damping
//! `K cos ν`, `C = K sin ν / ω_ref`) and the vehicle's ten (eq. 18a). Each contact is the spring
//! `k_h` of eq. 22: `f_i = k_h (N_iᵀ u_t + r_i − u_w,i)`, upward on wheelset `i` and downward
//! on the rail through the shape functions `N_i`. The track's effective stiffness is a band
//! matrix, factorised once; the vehicle is coupled through a 10×10 Schur complement
//! (`S = A_vv − Bᵀ A_tt⁻¹ B`, with `B` the four contact columns), so a step costs one banded
//! solve.

// Time stepping indexes several parallel arrays by step and by dof, as numerical codes do.
#![allow(clippy::needless_range_loop)]

use crate::coupled::{CoupledModel, FORCE_ROW0, WHEELS};
use crate::error::{Error, Result};
use crate::periodic::{CellDamping, FiniteChain};
use crate::scalar::c64;
use crate::track::{Damping, Track, TrackParams};
use crate::vehicle::{Vehicle, VehicleParams, VEHICLE_DOFS, WHEEL_DOF0};
use ndarray::Array2;

/// The state of a Newmark integration: displacements, velocities, accelerations.
#[derive(Debug, Clone, PartialEq)]
pub struct State {
    /// Displacements.
    pub u: Vec<f64>,
    /// Velocities.
    pub v: Vec<f64>,
    /// Accelerations.
    pub a: Vec<f64>,
}

impl State {
    /// At rest: everything zero, `n` unknowns.
    pub fn rest(n: usize) -> Self {
        Self {
            u: vec![0.0; n],
            v: vec![0.0; n],
            a: vec![0.0; n],
        }
    }
}

/// A linear system `M ü + C u̇ + K u = f` that Newmark's method can step with step `h`: the
/// products with `M` and `C` and the solution of the effective stiffness
/// `K_eff = K + 2/h C + 4/h² M` (factorised once by the implementor).
pub trait NewmarkSystem {
    /// Number of unknowns.
    fn len(&self) -> usize;
    /// True when the system has no unknown.
    fn is_empty(&self) -> bool {
        self.len() == 0
    }
    /// The time step `h`, s.
    fn step(&self) -> f64;
    /// `y = M x`.
    fn apply_mass(&self, x: &[f64], y: &mut [f64]);
    /// `y = C x`.
    fn apply_damping(&self, x: &[f64], y: &mut [f64]);
    /// `x ← K_eff⁻¹ x`.
    fn solve_effective(&self, x: &mut [f64]);
}

/// One step of Newmark's average-acceleration method from `state` under the load `f_next` at
/// the end of the step (module documentation).
pub fn newmark_step<S: NewmarkSystem + ?Sized>(sys: &S, state: &mut State, f_next: &[f64]) {
    let n = sys.len();
    let h = sys.step();
    let (c1, c2) = (4.0 / (h * h), 4.0 / h);
    let mut xm = vec![0.0; n];
    let mut xc = vec![0.0; n];
    for i in 0..n {
        xm[i] = c1 * state.u[i] + c2 * state.v[i] + state.a[i];
        xc[i] = 2.0 / h * state.u[i] + state.v[i];
    }
    let mut rhs = vec![0.0; n];
    let mut tmp = vec![0.0; n];
    sys.apply_mass(&xm, &mut rhs);
    sys.apply_damping(&xc, &mut tmp);
    for ((r, t), f) in rhs.iter_mut().zip(&tmp).zip(f_next) {
        *r += t + f;
    }
    sys.solve_effective(&mut rhs);
    let State { u, v, a } = state;
    for (((ui, vi), ai), &un) in u.iter_mut().zip(v.iter_mut()).zip(a.iter_mut()).zip(&rhs) {
        let du = un - *ui;
        let vn = 2.0 / h * du - *vi;
        let an = c1 * du - c2 * *vi - *ai;
        *ui = un;
        *vi = vn;
        *ai = an;
    }
}

/// The vehicle on the finite clamped track with fixed contact points, ready to step.
#[derive(Debug, Clone)]
pub struct FixedContact {
    h: f64,
    chain: FiniteChain<c64>,
    /// Cell matrices in the order [a, b, i]: stiffness, damping, mass (real).
    kc: Array2<f64>,
    cc: Array2<f64>,
    mc: Array2<f64>,
    /// Banded LU of the track's effective stiffness, with the contact springs.
    lu: crate::periodic::banded::BandLu<c64>,
    /// The contacts: (global unknown, shape value) pairs.
    contacts: [Vec<(usize, f64)>; WHEELS],
    vehicle: Vehicle,
    kh: f64,
    /// `Z = A_tt⁻¹ B` restricted to the four wheel columns (track unknowns × 4).
    z: Vec<[f64; WHEELS]>,
    /// LU of the vehicle's Schur complement (10 × 10, row-major, with pivots).
    schur: Array2<f64>,
    nt: usize,
    lags: [f64; WHEELS],
    speed: f64,
}

/// A sample of the responses of [`FixedContact`] at one time.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Responses {
    /// Vehicle accelerations (eq. 18a order), m/s² or rad/s².
    pub vehicle_acceleration: [f64; VEHICLE_DOFS],
    /// Dynamic wheelset–rail forces `f_i = k_h (N_iᵀ u_t + r_i − u_w,i)`, N (per wheelset).
    pub wheelset_force: [f64; WHEELS],
}

impl FixedContact {
    /// The system of `vehicle` on the finite clamped track of `track` (which must have
    /// [`Damping::Viscous`]) with at least `margin` m of rail beyond the outer wheels, wheelset 1
    /// at `first_wheel_offset` m into its span (as [`CoupledModel::new`]), stepped with `h` s
    /// at speed `speed` m/s (for the lags).
    ///
    /// # Errors
    /// [`Error::InvalidInput`] naming `damping` for hysteretic track damping (not causal);
    /// [`Error::InvalidParameter`] for a bad step, speed or margin; the model's own errors.
    pub fn new(
        vehicle: &VehicleParams,
        track: &TrackParams,
        first_wheel_offset: f64,
        margin: f64,
        speed: f64,
        h: f64,
    ) -> Result<Self> {
        crate::error::positive("time_step", h)?;
        crate::error::positive("speed", speed)?;
        if track.damping != Damping::Viscous {
            return Err(Error::InvalidInput {
                name: "damping",
                reason:
                    "hysteretic damping is not causal: time stepping needs damping = \"viscous\""
                        .into(),
            });
        }
        let model = CoupledModel::<c64>::new(vehicle, track, first_wheel_offset)?;
        let x = model.wheel_positions();
        let lags = model.lags(speed);
        let t = Track::<c64>::new(track)?;
        let fem = crate::track::fem::FemTrack::new(&t, &x, margin)?;
        let chain = FiniteChain::new(t.cell().clone(), fem.first_cell(), fem.spans())?;
        let cell = t.cell();
        let (nu, wref) = match cell.damping() {
            CellDamping::Viscous { reference_omega } => (cell.loss_angle(), reference_omega),
            CellDamping::Hysteretic => unreachable!("checked above"),
        };
        let nd = cell.dofs();
        let kc = Array2::from_shape_fn((nd, nd), |(r, c)| cell.stiffness()[[r, c]].re * nu.cos());
        let cc = Array2::from_shape_fn((nd, nd), |(r, c)| {
            cell.stiffness()[[r, c]].re * nu.sin() / wref
        });
        let mc = Array2::from_shape_fn((nd, nd), |(r, c)| cell.mass()[[r, c]].re);
        let eff = Array2::from_shape_fn((nd, nd), |(r, c)| {
            c64::new(
                kc[[r, c]] + 2.0 / h * cc[[r, c]] + 4.0 / (h * h) * mc[[r, c]],
                0.0,
            )
        });
        let mut band = chain.assemble_band(&eff);
        let veh = Vehicle::new(vehicle)?;
        let kh = veh.contact_stiffness();
        let (first, _) = chain.span();
        let contacts: [Vec<(usize, f64)>; WHEELS] = std::array::from_fn(|i| {
            let p = t.rail_point(x[i]);
            let c = (p.cell - first) as usize;
            p.shape_values()
                .iter()
                .enumerate()
                .filter(|(_, v)| **v != 0.0)
                .filter_map(|(j, &v)| chain.global(c, j).map(|g| (g, v)))
                .collect()
        });
        for ci in &contacts {
            for &(g1, v1) in ci {
                for &(g2, v2) in ci {
                    band.add(g1, g2, c64::new(kh * v1 * v2, 0.0));
                }
            }
        }
        let lu = band.factorize(0.0)?;
        let nt = chain.unknowns();
        // Z = A_tt⁻¹ B, B's wheel column i = −k_h N_i
        let mut z = vec![[0.0; WHEELS]; nt];
        for (i, ci) in contacts.iter().enumerate() {
            let mut b = vec![c64::new(0.0, 0.0); nt];
            for &(g, v) in ci {
                b[g] = c64::new(-kh * v, 0.0);
            }
            lu.solve_inplace(&mut b);
            for (zr, bv) in z.iter_mut().zip(&b) {
                zr[i] = bv.re;
            }
        }
        // S = A_vv − Bᵀ Z (only the wheel block changes)
        let mut s = Array2::from_shape_fn((VEHICLE_DOFS, VEHICLE_DOFS), |(r, c)| {
            veh.stiffness()[[r, c]]
                + 2.0 / h * veh.damping()[[r, c]]
                + 4.0 / (h * h) * veh.mass()[[r, c]]
        });
        for i in 0..WHEELS {
            s[[WHEEL_DOF0 + i, WHEEL_DOF0 + i]] += kh;
            for j in 0..WHEELS {
                let btz: f64 = contacts[i].iter().map(|&(g, v)| -kh * v * z[g][j]).sum();
                s[[WHEEL_DOF0 + i, WHEEL_DOF0 + j]] -= btz;
            }
        }
        Ok(Self {
            h,
            chain,
            kc,
            cc,
            mc,
            lu,
            contacts,
            vehicle: veh,
            kh,
            z,
            schur: dense_inverse(&s)?,
            nt,
            lags,
            speed,
        })
    }

    /// The lags `t_j = d_j / V` of the four wheelsets, s.
    pub fn lags(&self) -> [f64; WHEELS] {
        self.lags
    }

    /// The speed the lags are for, m/s.
    pub fn speed(&self) -> f64 {
        self.speed
    }

    /// The time step, s.
    pub fn time_step(&self) -> f64 {
        self.h
    }

    /// The load vector for the irregularities `r` (m) under the four wheels.
    pub fn load(&self, r: &[f64; WHEELS]) -> Vec<f64> {
        let mut f = vec![0.0; self.len()];
        for (i, ci) in self.contacts.iter().enumerate() {
            for &(g, v) in ci {
                f[g] -= self.kh * v * r[i];
            }
            f[self.nt + WHEEL_DOF0 + i] += self.kh * r[i];
        }
        f
    }

    /// The responses in `state` under the irregularities `r` (m).
    pub fn responses(&self, state: &State, r: &[f64; WHEELS]) -> Responses {
        let vehicle_acceleration = std::array::from_fn(|k| state.a[self.nt + k]);
        let wheelset_force = std::array::from_fn(|i| {
            let rail: f64 = self.contacts[i].iter().map(|&(g, v)| v * state.u[g]).sum();
            self.kh * (rail + r[i] - state.u[self.nt + WHEEL_DOF0 + i])
        });
        Responses {
            vehicle_acceleration,
            wheelset_force,
        }
    }

    /// The row of a [`crate::coupled::Transfer`] that [`Responses::wheelset_force`]`[i]` is.
    pub fn force_row(i: usize) -> usize {
        FORCE_ROW0 + i
    }
}

/// The inverse of a small dense matrix by Gauss–Jordan with partial pivoting.
fn dense_inverse(a: &Array2<f64>) -> Result<Array2<f64>> {
    let n = a.nrows();
    let mut m = a.clone();
    let mut inv = Array2::<f64>::eye(n);
    for k in 0..n {
        let p = (k..n)
            .max_by(|&i, &j| m[[i, k]].abs().total_cmp(&m[[j, k]].abs()))
            .unwrap_or(k);
        if !(m[[p, k]].abs() > 0.0 && m[[p, k]].is_finite()) {
            return Err(Error::Singular {
                what: "vehicle Schur complement of the time step",
                omega: 0.0,
            });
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
    Ok(inv)
}

impl NewmarkSystem for FixedContact {
    fn len(&self) -> usize {
        self.nt + VEHICLE_DOFS
    }
    fn step(&self) -> f64 {
        self.h
    }
    fn apply_mass(&self, x: &[f64], y: &mut [f64]) {
        y.iter_mut().for_each(|v| *v = 0.0);
        self.chain.apply(&self.mc, &x[..self.nt], &mut y[..self.nt]);
        let m = self.vehicle.mass();
        for r in 0..VEHICLE_DOFS {
            y[self.nt + r] = (0..VEHICLE_DOFS).map(|c| m[[r, c]] * x[self.nt + c]).sum();
        }
    }
    fn apply_damping(&self, x: &[f64], y: &mut [f64]) {
        y.iter_mut().for_each(|v| *v = 0.0);
        self.chain.apply(&self.cc, &x[..self.nt], &mut y[..self.nt]);
        let c = self.vehicle.damping();
        for r in 0..VEHICLE_DOFS {
            y[self.nt + r] = (0..VEHICLE_DOFS).map(|k| c[[r, k]] * x[self.nt + k]).sum();
        }
    }
    fn solve_effective(&self, x: &mut [f64]) {
        let nt = self.nt;
        // y = A_tt⁻¹ x_t
        let mut y: Vec<c64> = x[..nt].iter().map(|&v| c64::new(v, 0.0)).collect();
        self.lu.solve_inplace(&mut y);
        // u_v = S⁻¹ (x_v − Bᵀ y), Bᵀ nonzero on the wheel rows only
        let mut rv: Vec<f64> = x[nt..].to_vec();
        for i in 0..WHEELS {
            let bty: f64 = self.contacts[i]
                .iter()
                .map(|&(g, v)| -self.kh * v * y[g].re)
                .sum();
            rv[WHEEL_DOF0 + i] -= bty;
        }
        let uv: Vec<f64> = (0..VEHICLE_DOFS)
            .map(|r| (0..VEHICLE_DOFS).map(|c| self.schur[[r, c]] * rv[c]).sum())
            .collect();
        for g in 0..nt {
            let zu: f64 = (0..WHEELS).map(|i| self.z[g][i] * uv[WHEEL_DOF0 + i]).sum();
            x[g] = y[g].re - zu;
        }
        x[nt..].copy_from_slice(&uv);
    }
}

impl FixedContact {
    /// `y = K x` of the track part (for energy checks).
    pub fn apply_track_stiffness(&self, x: &[f64], y: &mut [f64]) {
        self.chain.apply(&self.kc, x, y);
    }
}

/// The responses a simulation reports, in the order of [`SIMULATED`]'s names: car-body,
/// bogie-1 and bogie-2 accelerations (m/s²), then the four wheel–rail forces per wheel (N, half
/// the wheelset's), as `summary.json`'s `"std"` keys.
pub const SIMULATED: [&str; 7] = [
    "car_body_acceleration_m_s2",
    "bogie1_acceleration_m_s2",
    "bogie2_acceleration_m_s2",
    "wheel1_force_n",
    "wheel2_force_n",
    "wheel3_force_n",
    "wheel4_force_n",
];

/// The frequency-domain responses matching [`SIMULATED`].
pub const SIMULATED_RESPONSES: [crate::coupled::Response; 7] = [
    crate::coupled::Response::Acceleration(0),
    crate::coupled::Response::Acceleration(2),
    crate::coupled::Response::Acceleration(4),
    crate::coupled::Response::WheelForce(0),
    crate::coupled::Response::WheelForce(1),
    crate::coupled::Response::WheelForce(2),
    crate::coupled::Response::WheelForce(3),
];

/// What a Monte Carlo run of the fixed-contact system is.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MonteCarlo {
    /// The frequency band, Hz: the profile holds the wavelengths `V/f_hi … V/f_lo`, so that the
    /// simulated responses cover the band PEM integrates.
    pub band_hz: (f64, f64),
    /// Recorded duration of each sample, s.
    pub duration_s: f64,
    /// Simulated time discarded before recording (the transient from rest), s.
    pub warm_up_s: f64,
    /// Number of samples.
    pub samples: u64,
    /// Seed of the profiles' phases.
    pub seed: u64,
}

/// One sample's statistics: mean squares, steps without contact per wheel, and the record.
struct SampleStats {
    mean_square: [f64; 7],
    lost: [usize; 4],
    record: Vec<(f64, [f64; 7])>,
}

/// The statistics of a Monte Carlo run.
#[derive(Debug, Clone, PartialEq)]
pub struct MonteCarloResult {
    /// σ of each response of [`SIMULATED`], the root of the mean over samples of each sample's
    /// mean square.
    pub std: [f64; 7],
    /// Standard error of each σ, from the spread of the samples' mean squares
    /// (`SE(σ) = SE(σ²) / 2σ`).
    pub std_standard_error: [f64; 7],
    /// Fraction of recorded steps in which each wheel's total force `P_0 + f` is negative
    /// (linear contact: the wheel would leave the rail).
    pub loss_of_contact_fraction: [f64; 4],
    /// The first sample's record: time (s) and the responses of [`SIMULATED`].
    pub first: Vec<(f64, [f64; 7])>,
}

impl MonteCarlo {
    /// Runs the samples of the fixed-contact system `sys` under `spectrum` (in parallel when
    /// `parallel`; bit-identical to serial); `progress(done, total)` after each sample.
    ///
    /// # Errors
    /// As [`crate::profile::sample_shifted`]; [`Error::InvalidParameter`] for a bad band,
    /// duration, warm-up or sample count; [`Error::NonFinite`] if the response overflows.
    pub fn run(
        &self,
        sys: &FixedContact,
        spectrum: &dyn crate::irregularity::IrregularitySpectrum,
        parallel: bool,
        progress: &(dyn Fn(usize, usize) + Sync),
    ) -> Result<MonteCarloResult> {
        crate::error::positive("duration_s", self.duration_s)?;
        crate::error::non_negative("warm_up_s", self.warm_up_s)?;
        crate::error::positive("f_min_hz", self.band_hz.0)?;
        if !(self.band_hz.1.is_finite() && self.band_hz.1 > self.band_hz.0) {
            return Err(Error::InvalidParameter {
                name: "f_max_hz",
                value: self.band_hz.1,
                allowed: "finite and > f_min_hz",
            });
        }
        if self.samples == 0 {
            return Err(Error::InvalidParameter {
                name: "samples",
                value: 0.0,
                allowed: "at least 1",
            });
        }
        let (h, speed) = (sys.time_step(), sys.speed());
        let steps = ((self.warm_up_s + self.duration_s) / h).ceil() as usize;
        let warm = (self.warm_up_s / h).round() as usize;
        // the profile under wheelset 1 at x = V t, one point per step (periodic, of the
        // simulated length); wheelset j meets it d_j later
        let spec = crate::profile::ProfileSpec {
            length: steps as f64 * speed * h,
            spacing: speed * h,
            wavelength_min: speed / self.band_hz.1,
            wavelength_max: (speed / self.band_hz.0).min(steps as f64 * speed * h),
        };
        let shifts: Vec<f64> = sys.lags().iter().map(|t| t * speed).collect();
        let p0 = sys.vehicle.params().static_wheel_load();
        let done = std::sync::atomic::AtomicUsize::new(0);
        let one = |index: u64| -> Result<SampleStats> {
            let r = crate::profile::sample_shifted(spectrum, &spec, self.seed, index, &shifts)?;
            let mut st = State::rest(sys.len());
            let mut sq = [0.0; 7];
            let mut lost = [0usize; 4];
            let mut rec = Vec::new();
            for n in 0..steps {
                let rn: [f64; WHEELS] = std::array::from_fn(|j| r[j][n]);
                newmark_step(sys, &mut st, &sys.load(&rn));
                if n >= warm {
                    let o = sys.responses(&st, &rn);
                    let y = [
                        o.vehicle_acceleration[0],
                        o.vehicle_acceleration[2],
                        o.vehicle_acceleration[4],
                        0.5 * o.wheelset_force[0],
                        0.5 * o.wheelset_force[1],
                        0.5 * o.wheelset_force[2],
                        0.5 * o.wheelset_force[3],
                    ];
                    for (s, v) in sq.iter_mut().zip(&y) {
                        *s += v * v;
                    }
                    for (l, f) in lost.iter_mut().zip(&y[3..]) {
                        // the dynamic force pulls the wheel off when p0 + f < 0 (compression +)
                        if p0 + f < 0.0 {
                            *l += 1;
                        }
                    }
                    if index == 0 {
                        rec.push(((n + 1) as f64 * h, y));
                    }
                }
            }
            if !st.u.iter().all(|x| x.is_finite()) {
                return Err(Error::NonFinite {
                    what: "time-domain response",
                    omega: 0.0,
                });
            }
            let m = (steps - warm) as f64;
            progress(
                done.fetch_add(1, std::sync::atomic::Ordering::Relaxed) + 1,
                self.samples as usize,
            );
            Ok(SampleStats {
                mean_square: sq.map(|s| s / m),
                lost,
                record: rec,
            })
        };
        let per: Vec<SampleStats> = if parallel {
            use rayon::prelude::*;
            (0..self.samples)
                .into_par_iter()
                .map(one)
                .collect::<Result<_>>()?
        } else {
            (0..self.samples).map(one).collect::<Result<_>>()?
        };
        let m = self.samples as f64;
        let mut std = [0.0; 7];
        let mut se = [0.0; 7];
        for k in 0..7 {
            let mean = per.iter().map(|p| p.mean_square[k]).sum::<f64>() / m;
            let var = if self.samples > 1 {
                per.iter()
                    .map(|p| (p.mean_square[k] - mean).powi(2))
                    .sum::<f64>()
                    / (m - 1.0)
            } else {
                0.0
            };
            std[k] = mean.sqrt();
            se[k] = (var / m).sqrt() / (2.0 * std[k]).max(f64::MIN_POSITIVE);
        }
        let recorded = (steps - warm) as f64 * m;
        let loss_of_contact_fraction =
            std::array::from_fn(|i| per.iter().map(|p| p.lost[i]).sum::<usize>() as f64 / recorded);
        let first = per.into_iter().next().map(|p| p.record).unwrap_or_default();
        Ok(MonteCarloResult {
            std,
            std_standard_error: se,
            loss_of_contact_fraction,
            first,
        })
    }
}
