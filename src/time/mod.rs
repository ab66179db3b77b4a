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
//! on the rail through the shape functions `N_i`. The track's effective stiffness is a
//! symmetric positive definite band matrix, factorised once (banded Cholesky); the vehicle is coupled through a 10×10 Schur complement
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

mod contact;
mod expectation;
mod running;
pub use contact::{ContactLaw, ContactOptions, ContactRun, ContactStep, ContactSystem, Motion};
pub use expectation::{expected_mean_squares, newmark_frequency, Expectation};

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

/// A real symmetric band matrix (lower band stored row by row: `a[i][i − j]` for
/// `0 ≤ i − j ≤ kl`), with `y = A x` and, once factorised, a banded Cholesky solve.
#[derive(Debug, Clone)]
pub(super) struct SymBand {
    n: usize,
    kl: usize,
    a: Vec<f64>,
    /// Once factorised, the substitutions' rows divided by their pivots: `fwd[i][0] = 1/L_ii`,
    /// `fwd[i][d] = L_{i,i−d}/L_ii`, and `bwd[i][d] = L_{i+d,i}/L_ii` (contiguous by row;
    /// zero outside the matrix), so that a row costs no division and its last term — on the
    /// row just solved — is one product and one difference from the result.
    fwd: Vec<f64>,
    bwd: Vec<f64>,
}

impl SymBand {
    fn zeros(n: usize, kl: usize) -> Self {
        Self {
            n,
            kl,
            a: vec![0.0; n * (kl + 1)],
            fwd: Vec::new(),
            bwd: Vec::new(),
        }
    }
    /// Adds `v` at `(i, j)` (and so at `(j, i)`): only `j ≤ i` is stored.
    fn add(&mut self, i: usize, j: usize, v: f64) {
        if j <= i {
            debug_assert!(i - j <= self.kl);
            self.a[i * (self.kl + 1) + (i - j)] += v;
        }
    }
    fn at(&self, i: usize, j: usize) -> f64 {
        let (i, j) = if j <= i { (i, j) } else { (j, i) };
        if i - j > self.kl {
            0.0
        } else {
            self.a[i * (self.kl + 1) + (i - j)]
        }
    }
    /// `y += A x`.
    fn apply(&self, x: &[f64], y: &mut [f64]) {
        let w = self.kl + 1;
        for i in 0..self.n {
            let row = &self.a[i * w..(i + 1) * w];
            y[i] += row[0] * x[i];
            for d in 1..w.min(i + 1) {
                let v = row[d];
                y[i] += v * x[i - d];
                y[i - d] += v * x[i];
            }
        }
    }
    /// Banded Cholesky `A = L Lᵀ` in place (L's band replaces A's).
    fn cholesky(mut self) -> Result<Self> {
        let w = self.kl + 1;
        for i in 0..self.n {
            for j in i.saturating_sub(self.kl)..=i {
                let mut s = self.at(i, j);
                for k in i.saturating_sub(self.kl).max(j.saturating_sub(self.kl))..j {
                    s -= self.a[i * w + (i - k)] * self.a[j * w + (j - k)];
                }
                if i == j {
                    if !(s > 0.0 && s.is_finite()) {
                        return Err(Error::Singular {
                            what: "effective stiffness of the time step (not positive definite)",
                            omega: 0.0,
                        });
                    }
                    self.a[i * w] = s.sqrt();
                } else {
                    self.a[i * w + (i - j)] = s / self.a[j * w];
                }
            }
        }
        let n = self.n;
        let (mut fwd, mut bwd) = (vec![0.0; n * w], vec![0.0; n * w]);
        for i in 0..n {
            let inv = 1.0 / self.a[i * w];
            fwd[i * w] = inv;
            bwd[i * w] = inv;
            for d in 1..w {
                if d <= i {
                    fwd[i * w + d] = self.a[i * w + d] * inv;
                }
                if i + d < n {
                    bwd[i * w + d] = self.a[(i + d) * w + d] * inv;
                }
            }
        }
        self.fwd = fwd;
        self.bwd = bwd;
        Ok(self)
    }
    /// Solves `L Lᵀ x = b` in place (after [`cholesky`](Self::cholesky)), by the rows divided
    /// by their pivots. Each row's terms are summed farthest first, so that the one on the row
    /// just solved comes last: the substitutions' chain from row to row is one product and one
    /// difference, not the whole band's sum and a division (it bounded the time step). The
    /// usual band widths run with the width a constant.
    fn solve(&self, b: &mut [f64]) {
        match self.kl + 1 {
            6 => self.solve_w::<6>(b),
            8 => self.solve_w::<8>(b),
            10 => self.solve_w::<10>(b),
            12 => self.solve_w::<12>(b),
            _ => {
                self.forward_rows(0, self.n, b);
                self.backward_rows(0, self.n, b);
            }
        }
    }

    /// [`solve`](Self::solve) for the band width `W = kl + 1`.
    fn solve_w<const W: usize>(&self, b: &mut [f64]) {
        let n = self.n;
        if n < 2 * W {
            self.forward_rows(0, n, b);
            return self.backward_rows(0, n, b);
        }
        self.forward_rows(0, W - 1, b);
        let mut win = [0.0; W];
        for k in 0..W - 1 {
            win[k] = b[W - 2 - k];
        }
        substitute_w(&self.fwd, b, (W - 1)..n, win);
        self.backward_rows(n + 1 - W, n, b);
        for k in 0..W - 1 {
            win[k] = b[n + 1 - W + k];
        }
        substitute_w(&self.bwd, b, (0..n + 1 - W).rev(), win);
    }

    /// Forward substitution `L y = b` on the rows `r0..r1` (rows before `r0` solved).
    fn forward_rows(&self, r0: usize, r1: usize, b: &mut [f64]) {
        let w = self.kl + 1;
        for i in r0..r1 {
            let mut v = b[i] * self.fwd[i * w];
            for d in (1..w.min(i + 1)).rev() {
                v -= self.fwd[i * w + d] * b[i - d];
            }
            b[i] = v;
        }
    }

    /// Back substitution `Lᵀ x = y` on the rows `r1 − 1` down to `r0` (rows from `r1` on
    /// solved).
    fn backward_rows(&self, r0: usize, r1: usize, b: &mut [f64]) {
        let (w, n) = (self.kl + 1, self.n);
        for i in (r0..r1).rev() {
            let mut v = b[i] * self.bwd[i * w];
            for d in (1..w.min(n - i)).rev() {
                v -= self.bwd[i * w + d] * b[i + d];
            }
            b[i] = v;
        }
    }
}

/// One substitution of [`SymBand::solve`] with the band width `W` a constant, over `rows` in
/// the order given: row `i`'s value is `b[i] coef[i][0] − Σ_d coef[i][d] (the value d rows
/// back along the sweep)`, with `win` holding the `W − 1` values solved before the first row,
/// newest first. They stay in registers: reloading the one just stored (the compiler pairs it
/// with its neighbour in one 16-byte load) defeats store-to-load forwarding and stalled every
/// row.
#[inline(always)]
fn substitute_w<const W: usize>(
    coef: &[f64],
    b: &mut [f64],
    rows: impl Iterator<Item = usize>,
    mut win: [f64; W],
) {
    for i in rows {
        let c = &coef[i * W..(i + 1) * W];
        let mut v = b[i] * c[0];
        for d in (1..W).rev() {
            v -= c[d] * win[d - 1];
        }
        b[i] = v;
        for k in (1..W - 1).rev() {
            win[k] = win[k - 1];
        }
        win[0] = v;
    }
}

/// Two symmetric band matrices `A`, `B` of one structure (half-bandwidth `W − 1`) as full
/// rows, for `y = A x + B z` on every time step (the mass and damping products of the
/// right-hand side): row `i` holds `A`'s entries on the columns `i − W + 1 ..= i + W − 1`
/// (zero outside the matrix) and one zero, then `B`'s likewise, so that each row is two
/// contiguous dot products of length `2W` with contiguous windows of `x` and `z`.
#[derive(Debug, Clone)]
pub(super) struct BandPair {
    n: usize,
    w: usize,
    rows: Vec<f64>,
}

impl BandPair {
    pub(super) fn new(a: &SymBand, b: &SymBand) -> Self {
        let (n, w) = (a.n, a.kl + 1);
        debug_assert!(b.n == n && b.kl == a.kl);
        let r = 2 * w;
        let mut rows = vec![0.0; n * 2 * r];
        for i in 0..n {
            for k in 0..(2 * w - 1) {
                if let Some(j) = (i + k).checked_sub(w - 1).filter(|&j| j < n) {
                    rows[i * 2 * r + k] = a.at(i, j);
                    rows[i * 2 * r + r + k] = b.at(i, j);
                }
            }
        }
        Self { n, w, rows }
    }

    /// `y = A x + B z`. The usual band widths run with the width a constant and each row's
    /// sum in four interleaved partial sums (a vector register's worth; their order is fixed,
    /// so the result does not depend on the machine). (An AVX2 copy, as in `crate::isa`, was
    /// measured no faster: the step is bound by the band solve's chain from row to row.)
    pub(super) fn set(&self, x: &[f64], z: &[f64], y: &mut [f64]) {
        match self.w {
            6 => self.set_w::<6>(x, z, y),
            8 => self.set_w::<8>(x, z, y),
            10 => self.set_w::<10>(x, z, y),
            12 => self.set_w::<12>(x, z, y),
            _ => self.set_rows(0, self.n, x, z, y),
        }
    }

    fn set_w<const W: usize>(&self, x: &[f64], z: &[f64], y: &mut [f64]) {
        let n = self.n;
        // the rows whose window i − W + 1 ..= i + W lies inside the matrix
        if n < 2 * W + 1 {
            return self.set_rows(0, n, x, z, y);
        }
        self.set_rows(0, W - 1, x, z, y);
        for i in (W - 1)..(n - W) {
            let r = &self.rows[i * 4 * W..(i + 1) * 4 * W];
            let (ra, rb) = r.split_at(2 * W);
            let (xs, zs) = (&x[i + 1 - W..i + 1 + W], &z[i + 1 - W..i + 1 + W]);
            let mut acc = [0.0; 4];
            for k in 0..2 * W {
                acc[k % 4] += ra[k] * xs[k] + rb[k] * zs[k];
            }
            y[i] = (acc[0] + acc[1]) + (acc[2] + acc[3]);
        }
        self.set_rows(n - W, n, x, z, y);
    }

    /// [`set`](Self::set) on the rows `r0..r1`, any band width, the terms in column order.
    fn set_rows(&self, r0: usize, r1: usize, x: &[f64], z: &[f64], y: &mut [f64]) {
        let (n, w) = (self.n, self.w);
        let r = 2 * w;
        for i in r0..r1 {
            let mut yi = 0.0;
            for k in 0..(2 * w - 1) {
                if let Some(j) = (i + k).checked_sub(w - 1).filter(|&j| j < n) {
                    yi += self.rows[i * 2 * r + k] * x[j] + self.rows[i * 2 * r + r + k] * z[j];
                }
            }
            y[i] = yi;
        }
    }
}

/// The finite clamped track's matrices as band matrices (viscous damping: `K cos ν`,
/// `C = K sin ν / ω_ref`), and its effective stiffness `K + 2/h C + 4/h² M` without contacts.
struct TrackBands {
    track: Track<c64>,
    chain: FiniteChain<c64>,
    kb: SymBand,
    cb: SymBand,
    mb: SymBand,
    eff: SymBand,
}

impl TrackBands {
    /// The track of `track` covering the points `x` (m) with `margin` (m) beyond them.
    fn new(track: &TrackParams, x: &[f64], margin: f64, h: f64) -> Result<Self> {
        if track.damping != Damping::Viscous {
            return Err(Error::InvalidInput {
                name: "damping",
                reason:
                    "hysteretic damping is not causal: time stepping needs damping = \"viscous\""
                        .into(),
            });
        }
        if track.rail_element == crate::track::RailElement::Exact {
            return Err(Error::InvalidInput {
                name: "rail_element",
                reason: "the exact span is frequency-dependent: time stepping needs rail_element = \"finite\"".into(),
            });
        }
        let t = Track::<c64>::new(track)?;
        let fem = crate::track::fem::FemTrack::new(&t, x, margin)?;
        let chain = FiniteChain::new(t.cell().clone(), fem.first_cell(), fem.spans())?;
        let cell = t.cell();
        let (nu, wref) = match cell.damping() {
            CellDamping::Viscous { reference_omega } => (cell.loss_angle(), reference_omega),
            CellDamping::Hysteretic => unreachable!("checked above"),
        };
        let nd = cell.dofs();
        let k = |r: usize, c: usize| cell.stiffness()[[r, c]].re;
        let m = |r: usize, c: usize| cell.mass()[[r, c]].re;
        let nt = chain.unknowns();
        let assemble = |local: &dyn Fn(usize, usize) -> f64| {
            let mut b = SymBand::zeros(nt, nd - 1);
            chain.assemble(|gr, gq, r, q| b.add(gr, gq, local(r, q)));
            b
        };
        let kb = assemble(&|r, c| k(r, c) * nu.cos());
        let cb = assemble(&|r, c| k(r, c) * nu.sin() / wref);
        let mb = assemble(&m);
        let eff = assemble(&|r, c| {
            k(r, c) * nu.cos() + 2.0 / h * k(r, c) * nu.sin() / wref + 4.0 / (h * h) * m(r, c)
        });
        Ok(Self {
            track: t,
            chain,
            kb,
            cb,
            mb,
            eff,
        })
    }
}

/// The vehicle on the finite clamped track with fixed contact points, ready to step.
#[derive(Debug, Clone)]
pub struct FixedContact {
    h: f64,
    /// The track's stiffness, damping and mass as band matrices.
    cb: SymBand,
    mb: SymBand,
    /// `M` and `C` as full rows, for the right-hand side of every step.
    md: BandPair,
    /// Banded Cholesky factor of the track's effective stiffness, with the contact springs.
    lu: SymBand,
    /// The contacts: (global unknown, shape value) pairs.
    contacts: [Vec<(usize, f64)>; WHEELS],
    /// The static load per wheel `P_0`, N.
    p0: f64,
    kh: f64,
    /// `Z = A_tt⁻¹ B` restricted to the four wheel columns (track unknowns × 4).
    z: Vec<[f64; WHEELS]>,
    /// LU of the vehicle's Schur complement (10 × 10, row-major, with pivots).
    schur: [[f64; VEHICLE_DOFS]; VEHICLE_DOFS],
    /// The vehicle's mass and damping on the stack.
    vm: [[f64; VEHICLE_DOFS]; VEHICLE_DOFS],
    vc: [[f64; VEHICLE_DOFS]; VEHICLE_DOFS],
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
    /// Whether each wheel has left the rail: the total force per wheel `P_0 + f_i / 2` is
    /// negative (linear contact: it would pull), or zero (Hertz contact).
    pub contact_lost: [bool; WHEELS],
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
        let model = CoupledModel::<c64>::new(vehicle, track, first_wheel_offset)?;
        let x = model.wheel_positions();
        let lags = model.lags(speed);
        let TrackBands {
            track: t,
            chain,
            cb,
            mb,
            eff: mut band,
            ..
        } = TrackBands::new(track, &x, margin, h)?;
        let nt = chain.unknowns();
        let (first, _) = chain.span();
        let veh = Vehicle::new(vehicle)?;
        let kh = veh.contact_stiffness();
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
                    band.add(g1, g2, kh * v1 * v2);
                }
            }
        }
        let lu = band.cholesky()?;
        // Z = A_tt⁻¹ B, B's wheel column i = −k_h N_i
        let mut z = vec![[0.0; WHEELS]; nt];
        for (i, ci) in contacts.iter().enumerate() {
            let mut b = vec![0.0; nt];
            for &(g, v) in ci {
                b[g] = -kh * v;
            }
            lu.solve(&mut b);
            for (zr, bv) in z.iter_mut().zip(&b) {
                zr[i] = *bv;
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
            md: BandPair::new(&mb, &cb),
            cb,
            mb,
            lu,
            contacts,
            vm: std::array::from_fn(|r| std::array::from_fn(|c| veh.mass()[[r, c]])),
            vc: std::array::from_fn(|r| std::array::from_fn(|c| veh.damping()[[r, c]])),
            p0: veh.params().static_wheel_load(),
            kh,
            z,
            schur: {
                let si = dense_inverse(&s)?;
                std::array::from_fn(|r| std::array::from_fn(|c| si[[r, c]]))
            },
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
        self.load_into(r, &mut f);
        f
    }

    /// [`load`](Self::load) into `f` (of [`NewmarkSystem::len`] entries, overwritten; the
    /// loads are on the contact dofs only, so only those are touched after the first call).
    pub fn load_into(&self, r: &[f64; WHEELS], f: &mut [f64]) {
        for (i, ci) in self.contacts.iter().enumerate() {
            for &(g, _) in ci {
                f[g] = 0.0;
            }
            f[self.nt + WHEEL_DOF0 + i] = 0.0;
        }
        for (i, ci) in self.contacts.iter().enumerate() {
            for &(g, v) in ci {
                f[g] -= self.kh * v * r[i];
            }
            f[self.nt + WHEEL_DOF0 + i] += self.kh * r[i];
        }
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
            contact_lost: wheelset_force.map(|f| self.p0 + 0.5 * f < 0.0),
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

impl FixedContact {
    /// `y = A x` for the track's band `track` and the vehicle's matrix `veh`.
    fn apply_part(
        &self,
        track: &SymBand,
        veh: &[[f64; VEHICLE_DOFS]; VEHICLE_DOFS],
        x: &[f64],
        y: &mut [f64],
    ) {
        let nt = self.nt;
        y.iter_mut().for_each(|v| *v = 0.0);
        track.apply(&x[..nt], &mut y[..nt]);
        for r in 0..VEHICLE_DOFS {
            y[nt + r] = (0..VEHICLE_DOFS).map(|c| veh[r][c] * x[nt + c]).sum();
        }
    }
}

impl NewmarkSystem for FixedContact {
    fn len(&self) -> usize {
        self.nt + VEHICLE_DOFS
    }
    fn step(&self) -> f64 {
        self.h
    }
    fn apply_mass(&self, x: &[f64], y: &mut [f64]) {
        self.apply_part(&self.mb, &self.vm, x, y);
    }
    fn apply_damping(&self, x: &[f64], y: &mut [f64]) {
        self.apply_part(&self.cb, &self.vc, x, y);
    }
    fn apply_mass_damping(&self, xm: &[f64], xc: &[f64], y: &mut [f64], _tmp: &mut [f64]) {
        let nt = self.nt;
        self.md.set(&xm[..nt], &xc[..nt], &mut y[..nt]);
        let (m, c) = (&self.vm, &self.vc);
        for r in 0..VEHICLE_DOFS {
            y[nt + r] = (0..VEHICLE_DOFS)
                .map(|k| m[r][k] * xm[nt + k] + c[r][k] * xc[nt + k])
                .sum();
        }
    }
    fn solve_effective(&self, x: &mut [f64]) {
        let nt = self.nt;
        // y = A_tt⁻¹ x_t, in place
        let (xt, xv) = x.split_at_mut(nt);
        self.lu.solve(xt);
        // u_v = S⁻¹ (x_v − Bᵀ y), Bᵀ nonzero on the wheel rows only
        let mut rv = [0.0; VEHICLE_DOFS];
        rv.copy_from_slice(xv);
        for i in 0..WHEELS {
            let bty: f64 = self.contacts[i]
                .iter()
                .map(|&(g, v)| -self.kh * v * xt[g])
                .sum();
            rv[WHEEL_DOF0 + i] -= bty;
        }
        let uv: [f64; VEHICLE_DOFS] =
            std::array::from_fn(|r| (0..VEHICLE_DOFS).map(|c| self.schur[r][c] * rv[c]).sum());
        for (g, xg) in xt.iter_mut().enumerate() {
            let zu: f64 = (0..WHEELS).map(|i| self.z[g][i] * uv[WHEEL_DOF0 + i]).sum();
            *xg -= zu;
        }
        xv.copy_from_slice(&uv);
    }
}

/// A coupled vehicle–track system that steps one sample through a record of irregularities:
/// [`FixedContact`] (linear, fixed contact points, the fast path) and [`ContactSystem`] (moving
/// contact points, Hertz contact).
pub trait CoupledSimulation: Sync {
    /// The time step, s.
    fn time_step(&self) -> f64;
    /// The speed, m/s.
    fn speed(&self) -> f64;
    /// The lags `t_j = d_j / V` of the four wheelsets, s.
    fn lags(&self) -> [f64; WHEELS];
    /// Steps a sample from rest (in its static equilibrium) for `steps` steps, the
    /// irregularity under wheelset `j` at the end of step `n` being `r[j][n]` (m); `visit(n,
    /// responses)` after each step.
    ///
    /// # Errors
    /// [`Error::NonFinite`] if the response overflows; the system's own errors.
    fn simulate(
        &self,
        r: &[Vec<f64>],
        steps: usize,
        visit: &mut dyn FnMut(usize, &Responses),
    ) -> Result<()>;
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
        self.h
    }
    fn speed(&self) -> f64 {
        self.speed
    }
    fn lags(&self) -> [f64; WHEELS] {
        self.lags
    }
    fn simulate(
        &self,
        r: &[Vec<f64>],
        steps: usize,
        visit: &mut dyn FnMut(usize, &Responses),
    ) -> Result<()> {
        let mut st = State::rest(self.len());
        let mut f = vec![0.0; self.len()];
        for n in 0..steps {
            let rn: [f64; WHEELS] = std::array::from_fn(|j| r[j][n]);
            self.load_into(&rn, &mut f);
            newmark_step(self, &mut st, &f);
            visit(n, &self.responses(&st, &rn));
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
    fn lags(&self) -> [f64; WHEELS] {
        ContactSystem::lags(self)
    }
    fn simulate(
        &self,
        r: &[Vec<f64>],
        steps: usize,
        visit: &mut dyn FnMut(usize, &Responses),
    ) -> Result<()> {
        let mut run = self.start();
        for n in 0..steps {
            let rn: [f64; WHEELS] = std::array::from_fn(|j| r[j][n]);
            let s = self.step(&mut run, &rn)?;
            visit(n, &s.responses);
        }
        finite_state(&run.state.u)
    }
}

/// The Welch segment of a record of `n` steps of `h` s: the largest power of two of steps up to
/// 4 s and up to the record (at least 8).
fn segment_points(n: usize, h: f64) -> usize {
    let cap = ((4.0 / h) as usize).min(n).max(8);
    1usize << (usize::BITS - 1 - cap.leading_zeros())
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

/// The most rows of [`MonteCarloResult::first`]: a longer record keeps every `k`-th step
/// (`time_history.csv` writes them, about 9 MB).
pub const MAX_RECORD_ROWS: usize = 50_000;

/// One sample's statistics: mean squares, steps without contact per wheel, the record (first
/// sample only, at most [`MAX_RECORD_ROWS`] rows) and Welch's estimate, each accumulated as
/// the sample is stepped (nothing per step is held but the sample's profile).
struct SampleStats {
    mean_square: [f64; 7],
    lost: [usize; 4],
    record: Vec<(f64, [f64; 7])>,
    welch: Vec<[f64; 7]>,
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
    /// The first sample's record: time (s) and the responses of [`SIMULATED`], at most
    /// [`MAX_RECORD_ROWS`] rows: every `k`-th recorded step from the first, `k` the number of
    /// recorded steps divided by [`MAX_RECORD_ROWS`], rounded up (every step of a record up to
    /// that length).
    pub first: Vec<(f64, [f64; 7])>,
    /// The angular frequencies (rad/s) of the Welch estimates.
    pub psd_omega: Vec<f64>,
    /// Per sample, Welch's estimate of each response's one-sided PSD (per rad/s) on
    /// [`psd_omega`](Self::psd_omega): Hann segments of the largest power of two of steps up to
    /// 4 s, 50 % overlap.
    pub psd_samples: Vec<Vec<[f64; 7]>>,
}

impl MonteCarloResult {
    /// The ensemble's Welch estimate: the mean over samples of [`psd_samples`](Self::psd_samples).
    pub fn psd_mean(&self) -> Vec<[f64; 7]> {
        let m = self.psd_samples.len().max(1) as f64;
        (0..self.psd_omega.len())
            .map(|j| {
                std::array::from_fn(|k| self.psd_samples.iter().map(|p| p[j][k]).sum::<f64>() / m)
            })
            .collect()
    }
}

impl MonteCarlo {
    /// The steps simulated per sample and the first recorded one, at time step `h` (s).
    pub fn steps(&self, h: f64) -> (usize, usize) {
        let steps = ((self.warm_up_s + self.duration_s) / h).ceil() as usize;
        let warm = (self.warm_up_s / h).round() as usize;
        (steps, warm)
    }

    /// The profile of every sample at time step `h` (s) and speed `speed` (m/s): under
    /// wheelset 1 at `x = V t`, one point per step, periodic over the simulated length (so its
    /// lines are `1 / (steps h)` apart in frequency), with the wavelengths `V/f_hi … V/f_lo`;
    /// wheelset `j` meets it `d_j` later.
    pub fn profile_spec(&self, h: f64, speed: f64) -> crate::profile::ProfileSpec {
        let (steps, _) = self.steps(h);
        crate::profile::ProfileSpec {
            length: steps as f64 * speed * h,
            spacing: speed * h,
            wavelength_min: speed / self.band_hz.1,
            wavelength_max: (speed / self.band_hz.0).min(steps as f64 * speed * h),
        }
    }

    /// Runs the samples of the system `sys` (fixed or moving contact) under `spectrum` (in parallel when
    /// `parallel`; bit-identical to serial); `progress(done, total)` after each sample.
    ///
    /// # Errors
    /// As [`crate::profile::sample_shifted`]; [`Error::InvalidParameter`] for a bad band,
    /// duration, warm-up or sample count; [`Error::NonFinite`] if the response overflows.
    pub fn run(
        &self,
        sys: &dyn CoupledSimulation,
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
        let (steps, warm) = self.steps(h);
        let spec = self.profile_spec(h, speed);
        let shifts: Vec<f64> = sys.lags().iter().map(|t| t * speed).collect();
        let done = std::sync::atomic::AtomicUsize::new(0);
        let recorded = steps - warm;
        let seg = segment_points(recorded, h);
        // the first sample's record: every k-th recorded step, at most MAX_RECORD_ROWS rows
        let every = recorded.div_ceil(MAX_RECORD_ROWS).max(1);
        let one = |index: u64| -> Result<SampleStats> {
            let r = crate::profile::sample_shifted(spectrum, &spec, self.seed, index, &shifts)?;
            let mut sq = [0.0; 7];
            let mut lost = [0usize; 4];
            let mut rec = Vec::new();
            let mut welch = running::RunningWelch::new(seg, recorded)?;
            sys.simulate(&r, steps, &mut |n, o| {
                if n >= warm {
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
                    for (l, &gone) in lost.iter_mut().zip(&o.contact_lost) {
                        if gone {
                            *l += 1;
                        }
                    }
                    if index == 0 && (n - warm).is_multiple_of(every) {
                        rec.push(((n + 1) as f64 * h, y));
                    }
                    welch.push(&y);
                }
            })?;
            drop(r);
            let m = recorded as f64;
            let welch = welch.finish(h);
            progress(
                done.fetch_add(1, std::sync::atomic::Ordering::Relaxed) + 1,
                self.samples as usize,
            );
            Ok(SampleStats {
                mean_square: sq.map(|s| s / m),
                lost,
                record: rec,
                welch,
            })
        };
        let samples = usize::try_from(self.samples).map_err(|_| Error::InvalidParameter {
            name: "samples",
            value: self.samples as f64,
            allowed: "at most usize::MAX",
        })?;
        let per: Vec<SampleStats> = crate::parallel::try_map(samples, parallel, |i| one(i as u64))?;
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
        let all_recorded = recorded as f64 * m;
        let loss_of_contact_fraction = std::array::from_fn(|i| {
            per.iter().map(|p| p.lost[i]).sum::<usize>() as f64 / all_recorded
        });
        let psd_omega: Vec<f64> = (1..seg.div_ceil(2))
            .map(|j| j as f64 * 2.0 * std::f64::consts::PI / (seg as f64 * h))
            .collect();
        let mut per = per.into_iter();
        let head = per.next();
        let mut psd_samples = Vec::with_capacity(self.samples as usize);
        let first = head.map(|p| {
            psd_samples.push(p.welch);
            p.record
        });
        psd_samples.extend(per.map(|p| p.welch));
        Ok(MonteCarloResult {
            std,
            std_standard_error: se,
            loss_of_contact_fraction,
            first: first.unwrap_or_default(),
            psd_omega,
            psd_samples,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::SymBand;

    /// A symmetric band matrix of half-bandwidth `w − 1`, diagonally dominant (so positive
    /// definite), with entries from a fixed linear congruential sequence.
    fn band(n: usize, w: usize, seed: &mut u64) -> (SymBand, Vec<Vec<f64>>) {
        let mut next = || {
            *seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (*seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        };
        let mut b = SymBand::zeros(n, w - 1);
        let mut dense = vec![vec![0.0; n]; n];
        for i in 0..n {
            for j in i.saturating_sub(w - 1)..i {
                let v = next();
                b.add(i, j, v);
                dense[i][j] = v;
                dense[j][i] = v;
            }
        }
        for i in 0..n {
            let v = 2.0 * w as f64 + next();
            b.add(i, i, v);
            dense[i][i] = v;
        }
        (b, dense)
    }

    /// `BandPair::set` and `SymBand::solve` (the constant-width paths for 6, 8, 10, 12 and the
    /// general loops for other widths and for matrices shorter than two bands) against dense
    /// arithmetic: products to 1e-13 of their terms' size (a few ε times the 2w terms), solves
    /// to a residual of 1e-13 (entries below 2w + 1 ≤ 27 on solutions below 1: backward
    /// stable Cholesky leaves ~w ε of that).
    #[test]
    fn band_products_and_solves_against_dense() {
        let mut seed = 0x5EED_u64;
        for w in [2, 3, 6, 7, 8, 10, 12, 13] {
            for n in [1, 5, w, 2 * w - 1, 2 * w, 3 * w + 1, 61] {
                let (a, da) = band(n, w, &mut seed);
                let (b, db) = band(n, w, &mut seed);
                let x: Vec<f64> = (0..n).map(|i| (i as f64 * 0.7).sin()).collect();
                let z: Vec<f64> = (0..n).map(|i| (i as f64 * 1.3).cos()).collect();
                let mut y = vec![f64::NAN; n];
                let pair = super::BandPair::new(&a, &b);
                pair.set(&x, &z, &mut y);
                for i in 0..n {
                    let (mut want, mut size) = (0.0, 0.0);
                    for j in 0..n {
                        want += da[i][j] * x[j] + db[i][j] * z[j];
                        size += (da[i][j] * x[j]).abs() + (db[i][j] * z[j]).abs();
                    }
                    assert!(
                        (y[i] - want).abs() <= 1e-13 * size,
                        "BandPair::set w {w} n {n} row {i}: {} vs {want}",
                        y[i]
                    );
                }
                let l = a.clone().cholesky().unwrap();
                let mut u = x.clone();
                l.solve(&mut u);
                for i in 0..n {
                    let r: f64 = (0..n).map(|j| da[i][j] * u[j]).sum::<f64>() - x[i];
                    assert!(
                        r.abs() <= 1e-13,
                        "solve w {w} n {n} row {i}: residual {r:e}"
                    );
                }
            }
        }
    }
}
