//! The vehicle on the finite clamped track with its contact points fixed: the contact springs
//! in the effective stiffness, the vehicle coupled through its Schur complement (module
//! documentation of [`super`]).

use super::vehicle_data::{check_positions, inverse, VehicleData};
use super::{BandPair, NewmarkSystem, Responses, State, SymBand, TrackBands};
use crate::coupled::{CoupledModel, FORCE_ROW0};
use crate::error::Result;
use crate::scalar::c64;
use crate::track::TrackParams;
use crate::vehicle::{layouts, LinearVehicle, VehicleParams};

/// The vehicle on the finite clamped track with fixed contact points, ready to step: any
/// [`LinearVehicle`] with `W` contacts ([`from_vehicle`](Self::from_vehicle)), or the paper's
/// ([`new`](Self::new)).
#[derive(Debug, Clone)]
pub struct FixedContact {
    h: f64,
    /// The track's damping and mass as band matrices.
    cb: SymBand,
    mb: SymBand,
    /// `M` and `C` as full rows, for the right-hand side of every step.
    md: BandPair,
    /// Banded Cholesky factor of the track's effective stiffness, with the contact springs.
    lu: SymBand,
    /// The contacts: (global unknown, shape value) pairs.
    contacts: Vec<Vec<(usize, f64)>>,
    vehicle: VehicleData,
    /// `Z = A_tt⁻¹ B` restricted to the `W` contact columns (track unknowns × W, row-major).
    z: Vec<f64>,
    /// The inverse of the vehicle's Schur complement (`n × n`, row-major).
    schur: Vec<f64>,
    nt: usize,
    positions: Vec<f64>,
    lags: Vec<f64>,
    speed: f64,
    paper: bool,
}

/// The largest vehicle (dofs and contacts) whose step keeps its work vectors on the stack
/// (larger: on the heap, once per step).
const STACK_DOFS: usize = 32;

impl FixedContact {
    /// The paper's vehicle `vehicle` ([`layouts::paper`], through
    /// [`from_vehicle`](Self::from_vehicle)) on the finite clamped track of `track` (which
    /// must have [`crate::track::Damping::Viscous`]) with at least `margin` m of rail beyond the outer
    /// wheels, wheelset 1 at `first_wheel_offset` m into its span (as [`CoupledModel::new`]),
    /// stepped with `h` s at speed `speed` m/s (for the lags).
    ///
    /// # Errors
    /// [`crate::Error::InvalidInput`] naming `damping` for hysteretic track damping (not
    /// causal); [`crate::Error::InvalidParameter`] for a bad step, speed or margin; the
    /// model's own errors.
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
        let model = CoupledModel::<c64>::new(vehicle, track, first_wheel_offset)?;
        let v = layouts::paper(vehicle)?;
        let mut sys = Self::from_vehicle(&v, track, &model.wheel_positions(), margin, speed, h)?;
        sys.paper = true;
        Ok(sys)
    }

    /// `vehicle` on the finite clamped track of `track` (which must have
    /// [`crate::track::Damping::Viscous`]), contact `j` fixed at track coordinate `positions[j]` (m; e.g.
    /// [`LinearVehicle::contact_positions`]), at least `margin` m (> 0) of rail beyond the
    /// outer contacts, stepped with `h` s at speed `speed` m/s (for the lags `t_j = d_j/V`).
    ///
    /// # Errors
    /// [`crate::Error::InvalidInput`] naming `damping` for hysteretic track damping (not
    /// causal), `contacts` for a vehicle without contact, `contact_positions` for a count
    /// other than the vehicle's contacts; [`crate::Error::InvalidParameter`] naming
    /// `time_step`, `speed`, `margin`, or `contact_position` for a position not finite or
    /// beyond 1e12 spans from 0; the track's own errors.
    pub fn from_vehicle(
        vehicle: &LinearVehicle,
        track: &TrackParams,
        positions: &[f64],
        margin: f64,
        speed: f64,
        h: f64,
    ) -> Result<Self> {
        crate::error::positive("time_step", h)?;
        crate::error::positive("speed", speed)?;
        crate::error::positive("margin", margin)?;
        let vd = VehicleData::new(vehicle)?;
        check_positions(positions, vd.wheels(), track.sleeper_spacing)?;
        let lags = vehicle.lags(speed)?;
        let TrackBands {
            track: t,
            chain,
            cb,
            mb,
            eff: mut band,
            ..
        } = TrackBands::new(track, positions, margin, h)?;
        let nt = chain.unknowns();
        let (first, _) = chain.span();
        let contacts: Vec<Vec<(usize, f64)>> = positions
            .iter()
            .map(|&x| {
                let p = t.rail_point(x);
                let c = (p.cell - first) as usize;
                p.shape_values()
                    .iter()
                    .enumerate()
                    .filter(|(_, v)| **v != 0.0)
                    .filter_map(|(j, &v)| chain.global(c, j).map(|g| (g, v)))
                    .collect()
            })
            .collect();
        for (ci, &kh) in contacts.iter().zip(&vd.kh) {
            for &(g1, v1) in ci {
                for &(g2, v2) in ci {
                    band.add(g1, g2, kh * v1 * v2);
                }
            }
        }
        let lu = band.cholesky()?;
        let z = contact_columns(&lu, &contacts, &vd.kh, nt);
        let schur = inverse(
            &schur_complement(&vd, &contacts, &z, h),
            "vehicle Schur complement of the time step",
        )?;
        Ok(Self {
            h,
            md: BandPair::new(&mb, &cb),
            cb,
            mb,
            lu,
            contacts,
            vehicle: vd,
            z,
            schur,
            nt,
            positions: positions.to_vec(),
            lags,
            speed,
            paper: false,
        })
    }

    /// The lags `t_j = d_j / V` of the contacts, s.
    pub fn lags(&self) -> &[f64] {
        &self.lags
    }

    /// The speed the lags are for, m/s.
    pub fn speed(&self) -> f64 {
        self.speed
    }

    /// The time step, s.
    pub fn time_step(&self) -> f64 {
        self.h
    }

    /// The number of contacts `W`.
    pub fn wheels(&self) -> usize {
        self.vehicle.wheels()
    }

    /// The number of the vehicle's dofs `n` (its unknowns follow the track's).
    pub fn vehicle_dofs(&self) -> usize {
        self.vehicle.n
    }

    /// The contacts' track coordinates, m.
    pub fn contact_positions(&self) -> &[f64] {
        &self.positions
    }

    /// The static contact loads `P_j`, N per contact (compression positive; the paper's
    /// `2 P_0` per wheelset).
    pub fn static_loads(&self) -> &[f64] {
        &self.vehicle.loads
    }

    /// The names of a run's series ([`super::MonteCarlo::run_outputs`]): the vehicle's
    /// outputs, then `contact j force` (N), j from 1.
    pub fn series_names(&self) -> Vec<String> {
        self.vehicle.series_names()
    }

    /// The load vector for the irregularities `r` (m, one per contact).
    ///
    /// # Panics
    /// If `r` has not one entry per contact (a programming error, as a slice index).
    pub fn load(&self, r: &[f64]) -> Vec<f64> {
        let mut f = vec![0.0; self.len()];
        self.load_into(r, &mut f);
        f
    }

    /// [`load`](Self::load) into `f` (of [`NewmarkSystem::len`] entries, overwritten; the
    /// loads are on the contact dofs only, so only those are touched after the first call).
    ///
    /// # Panics
    /// As [`load`](Self::load), or if `f` is not of [`NewmarkSystem::len`] entries.
    pub fn load_into(&self, r: &[f64], f: &mut [f64]) {
        assert_eq!(r.len(), self.wheels(), "one irregularity per contact");
        assert_eq!(f.len(), self.len(), "one load per unknown");
        let (nt, vd) = (self.nt, &self.vehicle);
        for (ci, &d) in self.contacts.iter().zip(&vd.dofs) {
            for &(g, _) in ci {
                f[g] = 0.0;
            }
            f[nt + d] = 0.0;
        }
        for (i, ci) in self.contacts.iter().enumerate() {
            let kh = vd.kh[i];
            for &(g, v) in ci {
                f[g] -= kh * v * r[i];
            }
            f[nt + vd.dofs[i]] += kh * r[i];
        }
    }

    /// The responses in `state` under the irregularities `r` (m).
    ///
    /// # Panics
    /// As [`load`](Self::load), or if `state` is not of [`NewmarkSystem::len`] unknowns.
    pub fn responses(&self, state: &State, r: &[f64]) -> Responses {
        let vd = &self.vehicle;
        let mut out = Responses::zeros(vd.n, vd.wheels(), vd.outputs.len());
        self.responses_into(state, r, &mut out);
        out
    }

    /// [`responses`](Self::responses) into `out` (of this system's sizes).
    pub(super) fn responses_into(&self, state: &State, r: &[f64], out: &mut Responses) {
        assert_eq!(r.len(), self.wheels(), "one irregularity per contact");
        let (nt, vd) = (self.nt, &self.vehicle);
        out.vehicle_acceleration
            .copy_from_slice(&state.a[nt..nt + vd.n]);
        for (i, f) in out.wheelset_force.iter_mut().enumerate() {
            let rail: f64 = self.contacts[i].iter().map(|&(g, v)| v * state.u[g]).sum();
            *f = vd.kh[i] * (rail + r[i] - state.u[nt + vd.dofs[i]]);
        }
        for ((lost, f), p) in out
            .contact_lost
            .iter_mut()
            .zip(&out.wheelset_force)
            .zip(&vd.loads)
        {
            *lost = p + f < 0.0;
        }
        vd.outputs_into(
            &state.u[nt..],
            &state.v[nt..],
            &state.a[nt..],
            &out.wheelset_force,
            &mut out.outputs,
        );
    }

    /// The row of a [`crate::coupled::Transfer`] that [`Responses::wheelset_force`]`[i]` is
    /// (the paper's model).
    pub fn force_row(i: usize) -> usize {
        FORCE_ROW0 + i
    }

    /// True when built by [`new`](Self::new) (the paper's vehicle from its parameters).
    pub(super) fn is_paper(&self) -> bool {
        self.paper
    }

    /// `y = A x` for the track's band `track` and the vehicle's matrix `veh` (row-major).
    fn apply_part(&self, track: &SymBand, veh: &[f64], x: &[f64], y: &mut [f64]) {
        let (nt, n) = (self.nt, self.vehicle.n);
        y.iter_mut().for_each(|v| *v = 0.0);
        track.apply(&x[..nt], &mut y[..nt]);
        for r in 0..n {
            y[nt + r] = (0..n).map(|c| veh[r * n + c] * x[nt + c]).sum();
        }
    }
}

/// `Z = A_tt⁻¹ B` on the contact columns: `B`'s column `i` is `−k_i N_i` (track unknowns × W,
/// row-major).
fn contact_columns(
    lu: &SymBand,
    contacts: &[Vec<(usize, f64)>],
    kh: &[f64],
    nt: usize,
) -> Vec<f64> {
    let w = contacts.len();
    let mut z = vec![0.0; nt * w];
    for (i, ci) in contacts.iter().enumerate() {
        let mut b = vec![0.0; nt];
        for &(g, v) in ci {
            b[g] = -kh[i] * v;
        }
        lu.solve(&mut b);
        for (g, bv) in b.iter().enumerate() {
            z[g * w + i] = *bv;
        }
    }
    z
}

/// The vehicle's Schur complement `S = A_vv + E K_h Eᵀ − Bᵀ Z` (only the contact dofs' block
/// changes from `A_vv`).
fn schur_complement(
    vd: &VehicleData,
    contacts: &[Vec<(usize, f64)>],
    z: &[f64],
    h: f64,
) -> ndarray::Array2<f64> {
    let w = vd.wheels();
    let mut s = vd.effective(h);
    for i in 0..w {
        let di = vd.dofs[i];
        s[[di, di]] += vd.kh[i];
        for j in 0..w {
            let btz: f64 = contacts[i]
                .iter()
                .map(|&(g, v)| -vd.kh[i] * v * z[g * w + j])
                .sum();
            s[[di, vd.dofs[j]]] -= btz;
        }
    }
    s
}

/// `x_t ← x_t − Z u_c` (`u_c` the contact dofs' displacements), each row's `w` terms in
/// order. Inlined so that a constant `w` (the call in [`FixedContact::solve_effective`])
/// unrolls the row.
#[inline(always)]
fn subtract_contact_columns(z: &[f64], w: usize, uc: &[f64], xt: &mut [f64]) {
    for (xg, zr) in xt.iter_mut().zip(z.chunks_exact(w)) {
        let zu: f64 = (0..w).map(|i| zr[i] * uc[i]).sum();
        *xg -= zu;
    }
}

impl NewmarkSystem for FixedContact {
    fn len(&self) -> usize {
        self.nt + self.vehicle.n
    }
    fn step(&self) -> f64 {
        self.h
    }
    fn apply_mass(&self, x: &[f64], y: &mut [f64]) {
        self.apply_part(&self.mb, &self.vehicle.m, x, y);
    }
    fn apply_damping(&self, x: &[f64], y: &mut [f64]) {
        self.apply_part(&self.cb, &self.vehicle.c, x, y);
    }
    fn apply_mass_damping(&self, xm: &[f64], xc: &[f64], y: &mut [f64], _tmp: &mut [f64]) {
        let nt = self.nt;
        self.md.set(&xm[..nt], &xc[..nt], &mut y[..nt]);
        self.vehicle
            .apply_mass_damping(&xm[nt..], &xc[nt..], &mut y[nt..]);
    }
    fn solve_effective(&self, x: &mut [f64]) {
        let (n, w) = (self.vehicle.n, self.vehicle.wheels());
        if n <= STACK_DOFS && w <= STACK_DOFS {
            let mut work = [0.0; 3 * STACK_DOFS];
            self.solve_with(x, &mut work[..2 * n + w]);
        } else {
            self.solve_with(x, &mut vec![0.0; 2 * n + w]);
        }
    }
}

impl FixedContact {
    /// [`NewmarkSystem::solve_effective`] with `work` (`2n + W` entries) as scratch:
    /// `y = A_tt⁻¹ x_t`, `u_v = S⁻¹ (x_v − Bᵀ y)`, `u_t = y − Z u_c`.
    fn solve_with(&self, x: &mut [f64], work: &mut [f64]) {
        let (nt, vd) = (self.nt, &self.vehicle);
        let (n, w) = (vd.n, vd.wheels());
        let (xt, xv) = x.split_at_mut(nt);
        self.lu.solve(xt);
        let (rv, rest) = work.split_at_mut(n);
        let (uv, uc) = rest.split_at_mut(n);
        rv.copy_from_slice(xv);
        // Bᵀ is nonzero on the contact dofs' rows only
        for i in 0..w {
            let bty: f64 = self.contacts[i]
                .iter()
                .map(|&(g, v)| -vd.kh[i] * v * xt[g])
                .sum();
            rv[vd.dofs[i]] -= bty;
        }
        for (r, u) in uv.iter_mut().enumerate() {
            let row = &self.schur[r * n..(r + 1) * n];
            *u = (0..n).map(|c| row[c] * rv[c]).sum();
        }
        // the contact dofs' displacements, gathered
        for (u, &d) in uc.iter_mut().zip(&vd.dofs) {
            *u = uv[d];
        }
        let uc = &*uc;
        // the paper's four contacts with the width a constant (one code, unrolled)
        match w {
            4 => subtract_contact_columns(&self.z, 4, uc, xt),
            _ => subtract_contact_columns(&self.z, w, uc, xt),
        }
        xv.copy_from_slice(uv);
    }
}
