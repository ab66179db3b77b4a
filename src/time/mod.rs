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
//! `K cos ν`, `C = K sin ν / ω_ref`) and the vehicle's `n` (any
//! [`LinearVehicle`](crate::vehicle::LinearVehicle): the paper's ten of eq. 18a, a wagon, a
//! train). Contact `j` (of `W`) is the spring `k_j` of eq. 22 at track coordinate `x_j`, on
//! vehicle dof `c_j`: `f_j = k_j (N_jᵀ u_t + r_j − u_{c_j})`, upward on the vehicle and
//! downward on the rail through the shape functions `N_j`; its input lags by `t_j = d_j / V`.
//! The effective stiffness of a step, in blocks,
//! ```text
//!   [ A_tt   B             ] [u_t]     A_tt = K_t + 2/h C_t + 4/h² M_t + Σ_j k_j N_j N_jᵀ,
//!   [ Bᵀ     A_vv + E K_h Eᵀ] [u_v],    B = −Σ_j k_j N_j e_{c_j}ᵀ,  A_vv = K + 2/h C + 4/h² M,
//! ```
//! (`E` the `n × W` unit columns `e_{c_j}`, `K_h = diag k_j`): `A_tt` is a symmetric positive
//! definite band matrix, factorised once (banded Cholesky); the vehicle is coupled through its
//! `n × n` Schur complement `S = A_vv + E K_h Eᵀ − Bᵀ A_tt⁻¹ B`, inverted once (Gauss–Jordan,
//! `vehicle_data::inverse`, which says why not LAPACK), with
//! `Z = A_tt⁻¹ B` kept on its `W` nonzero columns (`nt × W`). A step solves
//! ```text
//!   y = A_tt⁻¹ x_t,   u_v = S⁻¹ (x_v − Bᵀ y),   u_t = y − Z (u_c)   (u_c: u_v at the c_j)
//! ```
//! so it costs one banded solve, an `n × n` product and `nt × W` multiply–adds: the paper's
//! vehicle (`n = 10`, `W = 4`) and any other through the same code ([`FixedContact`]).
//! [`ContactSystem`] keeps the contact forces as unknowns instead (a `W × W` solve a step; see
//! its documentation).

// Time stepping indexes several parallel arrays by step and by dof, as numerical codes do.
#![allow(clippy::needless_range_loop)]

use crate::error::{Error, Result};

mod band;
mod contact;
mod expectation;
mod fixed;
mod monte_carlo;
mod running;
mod vehicle_data;
use band::{BandPair, SymBand, TrackBands};
pub use contact::{ContactLaw, ContactOptions, ContactRun, ContactStep, ContactSystem, Motion};
pub use expectation::{
    expected_mean_squares, expected_series_mean_squares, newmark_frequency, Expectation,
    SeriesExpectation,
};
pub use fixed::FixedContact;
pub use monte_carlo::{
    MonteCarlo, MonteCarloResult, SeriesResult, MAX_RECORD_ROWS, SIMULATED, SIMULATED_RESPONSES,
};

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
    /// `y = M xm + C xc` (`tmp` is scratch of the same length); override to fuse the products.
    fn apply_mass_damping(&self, xm: &[f64], xc: &[f64], y: &mut [f64], tmp: &mut [f64]) {
        self.apply_mass(xm, y);
        self.apply_damping(xc, tmp);
        for (a, b) in y.iter_mut().zip(tmp.iter()) {
            *a += b;
        }
    }
}

/// One step of Newmark's average-acceleration method from `state` under the load `f_next` at
/// the end of the step (module documentation).
pub fn newmark_step<S: NewmarkSystem + ?Sized>(sys: &S, state: &mut State, f_next: &[f64]) {
    thread_local! {
        // four work vectors per thread, reused from step to step (no allocation per step)
        static WORK: std::cell::RefCell<Vec<f64>> = const { std::cell::RefCell::new(Vec::new()) };
    }
    let n = sys.len();
    let h = sys.step();
    let (c1, c2) = (4.0 / (h * h), 4.0 / h);
    WORK.with(|w| {
        let mut w = w.borrow_mut();
        // every entry is written before it is read (no zeroing per step)
        if w.len() != 4 * n {
            w.clear();
            w.resize(4 * n, 0.0);
        }
        let (xm, rest) = w.split_at_mut(n);
        let (xc, rest) = rest.split_at_mut(n);
        let (rhs, tmp) = rest.split_at_mut(n);
        for i in 0..n {
            xm[i] = c1 * state.u[i] + c2 * state.v[i] + state.a[i];
            xc[i] = 2.0 / h * state.u[i] + state.v[i];
        }
        sys.apply_mass_damping(xm, xc, rhs, tmp);
        for (r, f) in rhs.iter_mut().zip(f_next) {
            *r += f;
        }
        sys.solve_effective(rhs);
        let State { u, v, a } = state;
        for (((ui, vi), ai), &un) in u
            .iter_mut()
            .zip(v.iter_mut())
            .zip(a.iter_mut())
            .zip(rhs.iter())
        {
            let du = un - *ui;
            let vn = 2.0 / h * du - *vi;
            let an = c1 * du - c2 * *vi - *ai;
            *ui = un;
            *vi = vn;
            *ai = an;
        }
    });
}

/// A sample of the responses of a time-domain system at one time, sized by its vehicle (`n`
/// dofs, `W` contacts, its named outputs).
#[derive(Debug, Clone, PartialEq)]
pub struct Responses {
    /// Vehicle accelerations, one per dof (the paper's in eq. 18a's order), m/s² or rad/s².
    pub vehicle_acceleration: Vec<f64>,
    /// Dynamic contact forces `f_j = k_j (N_jᵀ u_t + r_j − u_{c_j})`, N per contact
    /// (compression positive; the paper's per wheelset): about the static loads.
    pub wheelset_force: Vec<f64>,
    /// Whether each contact is lost: its total force `P_j + f_j` negative (linear contact: it
    /// would pull), or zero (Hertz contact).
    pub contact_lost: Vec<bool>,
    /// The vehicle's named outputs ([`crate::vehicle::LinearVehicle::outputs`], in their
    /// order and units; motions about the static equilibrium).
    pub outputs: Vec<f64>,
}

impl Responses {
    /// Zeros for a vehicle of `n` dofs, `w` contacts and `q` outputs.
    pub fn zeros(n: usize, w: usize, q: usize) -> Self {
        Self {
            vehicle_acceleration: vec![0.0; n],
            wheelset_force: vec![0.0; w],
            contact_lost: vec![false; w],
            outputs: vec![0.0; q],
        }
    }
}

/// A coupled vehicle–track system that steps one sample through a record of irregularities:
/// [`FixedContact`] (linear, fixed contact points, the fast path) and [`ContactSystem`] (moving
/// contact points, Hertz contact), of any vehicle.
pub trait CoupledSimulation: Sync {
    /// The time step, s.
    fn time_step(&self) -> f64;
    /// The speed, m/s.
    fn speed(&self) -> f64;
    /// The lags `t_j = d_j / V` of the `W` contacts, s.
    fn lags(&self) -> &[f64];
    /// The names of the series of [`MonteCarlo::run_outputs`]: the vehicle's named outputs,
    /// then `contact j force` (N), j from 1.
    fn series_names(&self) -> Vec<String>;
    /// True when built from [`VehicleParams`](crate::vehicle::VehicleParams) (the paper's
    /// vehicle, whose responses [`SIMULATED`] names).
    fn is_paper_vehicle(&self) -> bool;
    /// Steps a sample from rest (in its static equilibrium) for `steps` steps, the
    /// irregularity under contact `j` at the end of step `n` being `r[j][n]` (m); `visit(n,
    /// responses)` after each step.
    ///
    /// # Errors
    /// [`Error::InvalidInput`] naming `irregularities` unless `r` has one record per contact,
    /// each of at least `steps` values; [`Error::NonFinite`] if the response overflows; the
    /// system's own errors.
    fn simulate(
        &self,
        r: &[Vec<f64>],
        steps: usize,
        visit: &mut dyn FnMut(usize, &Responses),
    ) -> Result<()>;
}

/// The records `r` must be one per contact (`w`), each of at least `steps` values.
fn check_records(r: &[Vec<f64>], w: usize, steps: usize) -> Result<()> {
    if r.len() != w || r.iter().any(|x| x.len() < steps) {
        return Err(Error::InvalidInput {
            name: "irregularities",
            reason: format!(
                "{} records of at least {} values for {w} contacts and {steps} steps (one record per contact, a value per step)",
                r.len(),
                r.iter().map(Vec::len).min().unwrap_or(0)
            ),
        });
    }
    Ok(())
}

/// A sample's end state must be finite (the response did not overflow).
fn finite_state(u: &[f64]) -> Result<()> {
    if u.iter().all(|x| x.is_finite()) {
        Ok(())
    } else {
        Err(Error::NonFinite {
            what: "time-domain response",
            omega: 0.0,
        })
    }
}

impl CoupledSimulation for FixedContact {
    fn time_step(&self) -> f64 {
        self.time_step()
    }
    fn speed(&self) -> f64 {
        self.speed()
    }
    fn lags(&self) -> &[f64] {
        self.lags()
    }
    fn series_names(&self) -> Vec<String> {
        self.series_names()
    }
    fn is_paper_vehicle(&self) -> bool {
        self.is_paper()
    }
    fn simulate(
        &self,
        r: &[Vec<f64>],
        steps: usize,
        visit: &mut dyn FnMut(usize, &Responses),
    ) -> Result<()> {
        let w = self.wheels();
        check_records(r, w, steps)?;
        let mut st = State::rest(self.len());
        let mut f = vec![0.0; self.len()];
        let mut rn = vec![0.0; w];
        let mut out = self.responses(&st, &rn);
        for n in 0..steps {
            for (x, rj) in rn.iter_mut().zip(r) {
                *x = rj[n];
            }
            self.load_into(&rn, &mut f);
            newmark_step(self, &mut st, &f);
            self.responses_into(&st, &rn, &mut out);
            visit(n, &out);
        }
        finite_state(&st.u)
    }
}

impl CoupledSimulation for ContactSystem {
    fn time_step(&self) -> f64 {
        ContactSystem::time_step(self)
    }
    fn speed(&self) -> f64 {
        ContactSystem::speed(self)
    }
    fn lags(&self) -> &[f64] {
        ContactSystem::lags(self)
    }
    fn series_names(&self) -> Vec<String> {
        ContactSystem::series_names(self)
    }
    fn is_paper_vehicle(&self) -> bool {
        self.is_paper()
    }
    fn simulate(
        &self,
        r: &[Vec<f64>],
        steps: usize,
        visit: &mut dyn FnMut(usize, &Responses),
    ) -> Result<()> {
        let w = self.wheels();
        check_records(r, w, steps)?;
        let mut run = self.start();
        let mut rn = vec![0.0; w];
        let mut out = self.empty_responses();
        for n in 0..steps {
            for (x, rj) in rn.iter_mut().zip(r) {
                *x = rj[n];
            }
            self.step_into(&mut run, &rn, &mut out)?;
            visit(n, &out);
        }
        finite_state(&run.state.u)
    }
}
