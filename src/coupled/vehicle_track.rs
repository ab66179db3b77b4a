//! Any linear vehicle ([`LinearVehicle`], a train too) on any track, with `W` contacts, in the
//! frequency domain: one receptance coupling for the symplectic infinite track, a periodic
//! pattern of spans, the finite FEM track and the rigid track.
//!
//! # The coupling (eq. 22 for `W` contacts)
//! Contact `j` acts on vehicle dof `c_j` through its Hertz spring `k_j` (N/m), at track
//! coordinate `x_j` (m); `E` is the `n × W` matrix of unit columns `e_{c_j}`,
//! `K_h = diag(k_j)`. The contact force is `f_j = k_j (u_t,j + r_j − u_{c_j})` (N, compression
//! positive), upward on the vehicle and downward on the rail (as [`super`]'s eq. 22). With the
//! free vehicle's receptance `H_v = (K + iωC − ω²M)⁻¹` (m/N), its contact block
//! `H_cc = Eᵀ H_v E` and the rail receptance `G` between the contacts
//! ([`super::points::PointReceptance`], `W × W`, m/N),
//! ```text
//!   (G + H_cc + K_h⁻¹) f = r,     u_v = H_v E f,     u_t = −G f
//! ```
//! The transfer from the `W` irregularity inputs `r_j` (m) is then `H_f = (G + H_cc + K_h⁻¹)⁻¹`
//! (N/m) for the forces, `H_v E H_f` for the vehicle's dofs and `−G H_f` for the rail under the
//! contacts; a named output ([`crate::vehicle::Output`]) is `(iω)^p aᵀ u_v` or `σ f_j`. The
//! rigid track is `G = 0` of the same equations, `f = (H_cc + K_h⁻¹)⁻¹ r`: by Woodbury's
//! identity the rigid-track transfer `D⁻¹ E K_h` of [`LinearVehicle::rigid_track_transfer`]
//! (`D = K + iωC − ω²M + E K_h Eᵀ`), computed there without `H_v`.
//!
//! # PEM with `W` lags (eq. 9 generalised)
//! Contact `j` is `d_j` m behind the vehicle's reference ([`crate::vehicle::Contact::distance`]),
//! so at speed `V` its input lags by `t_j = d_j / V`; PEM's pseudo excitation is
//! `r̃_j = e^{−iω t_j} √S̃(ω)` ([`crate::pem::pseudo_excitation`]), one load case per
//! frequency: `(G + H_cc + K_h⁻¹) f̃ = r̃`, and the auto-PSD of a response `ỹ` is `|ỹ|²`
//! ([`VehicleTrackModel::psd`]).
//!
//! # Work per frequency
//! The vehicle's dofs split, once per model, into the blocks that `K`, `C`, `M` do not couple
//! (the cars of a train without couplers); `H_v E` is solved block by block by one Gaussian
//! elimination with partial pivoting for all the block's contacts (no LAPACK call per small
//! block; a zero multiplier skips its row, so couplers' banded blocks cost their band), then
//! the `W × W` contact system by LAPACK. On the symplectic track with exactly four contacts the two-dof
//! kernel computes `G` (the paper's fast path, [`SolverChoice::Auto`]); otherwise the general
//! path ([`super::points`]).
//!
//! The scalar `A` is `c64` or `c32`, as elsewhere; frequencies are `omega` in rad/s.

use super::points::{PointReceptance, PointsSolution};
use super::rail::{PatternRail, RigidRail, SymplecticRail};
use super::{Plan, Solver, SolverChoice, MAX_CELL_INDEX, MAX_SPANS_APART, WHEELS};
use crate::error::{Error, Result};
use crate::irregularity::IrregularitySpectrum;
use crate::linalg::inv;
use crate::scalar::{re, to_f64, Field};
use crate::stats::Psd;
use crate::track::fem::FemTrack;
use crate::track::pattern::Pattern;
use crate::track::{Track, TrackParams};
use crate::vehicle::{LinearVehicle, OutputKind};
use ndarray::{Array1, Array2};
use ndarray_linalg::Solve;

/// The track under a [`VehicleTrackModel`].
#[derive(Debug, Clone)]
enum Rails<A: Field> {
    /// Boxed: the two-dof kernel's one-time data is some 4.5 kB on the stack.
    Symplectic(Box<SymplecticRail<A>>),
    Pattern(PatternRail<A>),
    Fem(FemTrack<A>),
    Rigid,
}

impl<A: Field> Rails<A> {
    fn rail(&self) -> &dyn PointReceptance<A> {
        match self {
            Rails::Symplectic(r) => r.as_ref(),
            Rails::Pattern(r) => r,
            Rails::Fem(r) => r,
            Rails::Rigid => &RigidRail,
        }
    }
}

/// Dofs of the vehicle that `K`, `C`, `M` couple to each other and to no other dof, and the
/// contacts acting on them.
#[derive(Debug, Clone)]
struct Block {
    dofs: Vec<usize>,
    /// `(contact, its dof's place in dofs)`.
    contacts: Vec<(usize, usize)>,
}

/// The transfer of a [`VehicleTrackModel`] at one frequency, one column per contact input
/// `r_j` (m).
#[derive(Debug, Clone)]
pub struct VehicleTrackTransfer<A: Field> {
    /// Angular frequency, rad/s.
    pub omega: f64,
    /// `n × W`: the vehicle's dofs, m (or rad) per m.
    pub dofs: Array2<A>,
    /// One row per output of the vehicle ([`LinearVehicle::outputs`]), in its unit per m.
    pub outputs: Array2<A>,
    /// `W × W`: the contact forces, N per m (compression positive).
    pub forces: Array2<A>,
    /// `W × W`: the rail's displacement under each contact, m per m.
    pub rail: Array2<A>,
    /// The algorithm that computed the rail receptance.
    pub solver: Solver,
    /// Why the planned kernel declined this frequency, when it did.
    pub fallback: Option<String>,
}

/// The responses of a [`VehicleTrackModel`] to one harmonic pseudo excitation (eqs 5, 6).
#[derive(Debug, Clone)]
pub struct VehicleTrackResponse<A: Field> {
    /// Angular frequency, rad/s.
    pub omega: f64,
    /// The vehicle's dofs, m or rad per the excitation's m.
    pub dofs: Array1<A>,
    /// One entry per output of the vehicle, in its unit.
    pub outputs: Array1<A>,
    /// The contact forces, N.
    pub forces: Array1<A>,
    /// The rail's displacement under each contact, m.
    pub rail: Array1<A>,
    /// The algorithm that computed the rail receptance.
    pub solver: Solver,
    /// Why the planned kernel declined this frequency, when it did.
    pub fallback: Option<String>,
}

/// A [`LinearVehicle`] on a track with its contacts at given track coordinates: everything
/// that does not depend on frequency (module docs).
///
/// ```
/// use railvib::{c64, coupled::VehicleTrackModel, track::TrackParams};
/// use railvib::vehicle::{layouts, VehicleParams};
/// let v = layouts::paper(&VehicleParams::default()).unwrap();
/// let x = v.contact_positions(0.27);
/// let m = VehicleTrackModel::<c64>::symplectic(&v, &TrackParams::default(), &x).unwrap();
/// let h = m.transfer(2.0 * std::f64::consts::PI * 50.0).unwrap();
/// assert_eq!(h.forces.dim(), (4, 4));
/// ```
#[derive(Debug, Clone)]
pub struct VehicleTrackModel<A: Field> {
    vehicle: LinearVehicle,
    x: Vec<f64>,
    rails: Rails<A>,
    blocks: Vec<Block>,
    plan: Plan,
}

/// Checks `W` contact positions `x` (m) on a track of sleeper spacing `l` (m).
fn check_positions(x: &[f64], w: usize, l: f64) -> Result<()> {
    if x.len() != w {
        return Err(Error::InvalidInput {
            name: "contact_positions",
            reason: format!("{} positions for {w} contacts (one per contact)", x.len()),
        });
    }
    for &xi in x {
        if !(xi.is_finite() && (xi / l).abs() <= MAX_CELL_INDEX) {
            return Err(Error::InvalidParameter {
                name: "contact_position",
                value: xi,
                allowed: "finite and within 1e12 sleeper spacings of x = 0 (m)",
            });
        }
    }
    let mut sorted = x.to_vec();
    sorted.sort_by(f64::total_cmp);
    let (lo, hi) = (sorted[0], sorted[w - 1]);
    let apart = (hi - lo) / l;
    if apart.is_nan() || apart > MAX_SPANS_APART {
        return Err(Error::InvalidParameter {
            name: "contact_position",
            value: hi,
            allowed: "at most 100000 sleeper spacings from every other contact (m)",
        });
    }
    if let Some(p) = sorted.windows(2).find(|p| p[1] - p[0] < 1e-9) {
        return Err(Error::InvalidParameter {
            name: "contact_position",
            value: p[1],
            allowed: "distinct for every contact (at least 1e-9 m apart)",
        });
    }
    Ok(())
}

/// The blocks of dofs that `K`, `C`, `M` leave uncoupled (union–find over their nonzeros).
fn blocks(v: &LinearVehicle) -> Vec<Block> {
    let n = v.dofs();
    let mut parent: Vec<usize> = (0..n).collect();
    fn root(p: &mut [usize], mut i: usize) -> usize {
        while p[i] != i {
            p[i] = p[p[i]];
            i = p[i];
        }
        i
    }
    for i in 0..n {
        for j in 0..i {
            let linked = [v.stiffness(), v.damping(), v.mass()]
                .iter()
                .any(|a| a[[i, j]] != 0.0 || a[[j, i]] != 0.0);
            if linked {
                let (a, b) = (root(&mut parent, i), root(&mut parent, j));
                parent[a.max(b)] = a.min(b);
            }
        }
    }
    let mut out: Vec<Block> = Vec::new();
    let mut index = vec![usize::MAX; n];
    for i in 0..n {
        let r = root(&mut parent, i);
        if index[r] == usize::MAX {
            index[r] = out.len();
            out.push(Block {
                dofs: Vec::new(),
                contacts: Vec::new(),
            });
        }
        out[index[r]].dofs.push(i);
    }
    for (j, c) in v.contacts().iter().enumerate() {
        let b = &mut out[index[root(&mut parent, c.dof)]];
        let at = b.dofs.iter().position(|&d| d == c.dof).unwrap_or(0);
        b.contacts.push((j, at));
    }
    out
}

fn general_plan(solver: Solver, reason: &str) -> Plan {
    Plan {
        solver,
        strict: true,
        reason: reason.into(),
    }
}

/// Solves `a x = b` in place: `a` dense `n × n` and `b` `n × m`, both row-major, by Gaussian
/// elimination with partial pivoting (on `|re| + |im|`); the solution overwrites `b`. A zero
/// multiplier skips its row, so a banded `a` (the cars of a train joined by couplers) costs
/// what its band does. `false` when a pivot is zero or not finite.
fn dense_solve<A: Field>(a: &mut [A], n: usize, b: &mut [A], m: usize) -> bool {
    use crate::linalg::small::cabs1;
    for k in 0..n {
        let (mut p, mut best) = (k, cabs1(a[k * n + k]));
        for i in k + 1..n {
            let v = cabs1(a[i * n + k]);
            if v > best {
                (p, best) = (i, v);
            }
        }
        if !(best > 0.0 && best.is_finite()) {
            return false;
        }
        if p != k {
            for c in 0..n {
                a.swap(k * n + c, p * n + c);
            }
            for c in 0..m {
                b.swap(k * m + c, p * m + c);
            }
        }
        let inv = A::one() / a[k * n + k];
        for i in k + 1..n {
            if cabs1(a[i * n + k]) == 0.0 {
                continue;
            }
            let f = a[i * n + k] * inv;
            for c in k + 1..n {
                let v = a[k * n + c];
                a[i * n + c] -= f * v;
            }
            for c in 0..m {
                let v = b[k * m + c];
                b[i * m + c] -= f * v;
            }
        }
    }
    for k in (0..n).rev() {
        let inv = A::one() / a[k * n + k];
        for c in 0..m {
            let mut s = b[k * m + c];
            for j in k + 1..n {
                s -= a[k * n + j] * b[j * m + c];
            }
            b[k * m + c] = s * inv;
        }
    }
    true
}

impl<A: Field> VehicleTrackModel<A> {
    fn build(vehicle: &LinearVehicle, x: Vec<f64>, rails: Rails<A>, plan: Plan) -> Self {
        Self {
            blocks: blocks(vehicle),
            vehicle: vehicle.clone(),
            x,
            rails,
            plan,
        }
    }

    /// `vehicle` on the infinite periodic track `track` (the symplectic method), contact `j` at
    /// track coordinate `x[j]` (m; e.g. [`LinearVehicle::contact_positions`]). Several
    /// contacts may share a span. With four contacts the two-dof kernel computes `G` where the
    /// track allows it ([`SolverChoice::Auto`]); [`with_solver`](Self::with_solver) chooses.
    ///
    /// # Errors
    /// As [`Track::new`]; [`Error::InvalidInput`] naming `contact_positions` for a count other
    /// than the vehicle's contacts; [`Error::InvalidParameter`] naming `contact_position` for
    /// a position not finite, beyond [`MAX_CELL_INDEX`] spans from 0, more than
    /// [`MAX_SPANS_APART`] spans from another, or within 1e-9 m of another.
    pub fn symplectic(vehicle: &LinearVehicle, track: &TrackParams, x: &[f64]) -> Result<Self> {
        let t = Track::<A>::new(track)?;
        check_positions(x, vehicle.wheels(), track.sleeper_spacing)?;
        let rail = SymplecticRail::lapack(t, x);
        let plan = general_plan(Solver::Lapack, "");
        Self::build(vehicle, x.to_vec(), Rails::Symplectic(Box::new(rail)), plan)
            .with_solver(SolverChoice::Auto)
    }

    /// The same model with the symplectic track's `G` computed as `choice` asks:
    /// [`SolverChoice::Auto`] the two-dof kernel for four contacts where the track allows it
    /// (a frequency it declines by LAPACK, reported), the general path otherwise;
    /// [`SolverChoice::Lapack`] the general path ([`super::points`]) for any `W`;
    /// [`SolverChoice::TwoDofKernel`] the kernel only. Other tracks keep their solver for
    /// `Auto` and `Lapack`.
    ///
    /// # Errors
    /// [`Error::InvalidInput`] naming `solver` when the kernel is asked for and cannot take
    /// the model (not four contacts, the track's cell, or not the symplectic track; the
    /// message says why).
    pub fn with_solver(mut self, choice: SolverChoice) -> Result<Self> {
        let Rails::Symplectic(rail) = &self.rails else {
            if choice == SolverChoice::TwoDofKernel {
                return Err(Error::InvalidInput {
                    name: "solver",
                    reason: format!(
                        "the two-dof kernel takes the symplectic track only (this model's G is solved by {})",
                        self.plan.solver
                    ),
                });
            }
            return Ok(self);
        };
        let four: Option<[f64; WHEELS]> = self.x.as_slice().try_into().ok();
        let why = match four {
            None => Some(format!(
                "{} contacts (the kernel takes {WHEELS})",
                self.x.len()
            )),
            Some(_) => rail.kernel_unsuitable(),
        };
        let (rail, plan) = match (choice, why, four) {
            (SolverChoice::Lapack, _, _) => (
                rail.clone().without_kernel(),
                general_plan(Solver::Lapack, "general path asked for"),
            ),
            (SolverChoice::TwoDofKernel, Some(why), _) => {
                return Err(Error::InvalidInput {
                    name: "solver",
                    reason: format!("the two-dof kernel cannot take this model: {why}"),
                })
            }
            (SolverChoice::Auto, Some(why), _) => (
                rail.clone().without_kernel(),
                general_plan(
                    Solver::Lapack,
                    &format!("general path for W contacts: {why}"),
                ),
            ),
            (c, None, Some(x4)) => {
                let strict = c == SolverChoice::TwoDofKernel;
                match rail.clone().with_kernel(&x4, strict) {
                    Ok(r) => (
                        r,
                        Plan {
                            solver: Solver::TwoDofKernel,
                            strict,
                            reason: "four contacts on a two-dof interface: the fixed-size kernel"
                                .into(),
                        },
                    ),
                    Err(Error::InvalidInput { reason, .. }) if !strict => (
                        rail.clone().without_kernel(),
                        general_plan(Solver::Lapack, &format!("general path: {reason}")),
                    ),
                    Err(e) => return Err(e),
                }
            }
            (_, None, None) => unreachable!("no kernel check without four contacts"),
        };
        self.rails = Rails::Symplectic(Box::new(rail));
        self.plan = plan;
        Ok(self)
    }

    /// `vehicle` on the infinite track repeating `pattern`, contact `j` at pattern coordinate
    /// `x[j]` (m, see [`crate::track::pattern`]); `G` by cyclic reduction per frequency (the
    /// transfer matrix where that cannot converge, reported).
    ///
    /// # Errors
    /// As [`symplectic`](Self::symplectic) (positions against the first span's spacing); as
    /// [`Pattern::cell`].
    pub fn on_pattern(vehicle: &LinearVehicle, pattern: &Pattern, x: &[f64]) -> Result<Self> {
        check_positions(x, vehicle.wheels(), pattern.spans()[0].sleeper_spacing)?;
        let rail = PatternRail::at(pattern, x)?;
        let plan = general_plan(
            Solver::CyclicReduction,
            "a periodic pattern of spans: cyclic reduction",
        );
        Ok(Self::build(vehicle, x.to_vec(), Rails::Pattern(rail), plan))
    }

    /// `vehicle` on the finite clamped FEM track of `track`'s cells ([`FemTrack`]), at least
    /// `margin` m (> 0) of rail beyond the outer contacts.
    ///
    /// # Errors
    /// As [`symplectic`](Self::symplectic); as [`FemTrack::new`].
    pub fn fem(
        vehicle: &LinearVehicle,
        track: &TrackParams,
        x: &[f64],
        margin: f64,
    ) -> Result<Self> {
        let t = Track::<A>::new(track)?;
        check_positions(x, vehicle.wheels(), track.sleeper_spacing)?;
        let fem = FemTrack::new(&t, x, margin)?;
        let plan = general_plan(Solver::BandedFem, "finite clamped FEM track");
        Ok(Self::build(vehicle, x.to_vec(), Rails::Fem(fem), plan))
    }

    /// `vehicle` on the rigid track (`G = 0`): the contacts' positions do not matter; they are
    /// taken as the contacts' distances.
    pub fn rigid(vehicle: &LinearVehicle) -> Self {
        let x = vehicle.contacts().iter().map(|c| c.distance).collect();
        let plan = general_plan(Solver::Rigid, "rigid track: G = 0");
        Self::build(vehicle, x, Rails::Rigid, plan)
    }

    /// The vehicle.
    pub fn vehicle(&self) -> &LinearVehicle {
        &self.vehicle
    }
    /// The contacts' track coordinates, m.
    pub fn contact_positions(&self) -> &[f64] {
        &self.x
    }
    /// Which solver computes `G`, and why.
    pub fn plan(&self) -> Plan {
        self.plan.clone()
    }
    /// The number of blocks of dofs that `K`, `C`, `M` leave uncoupled (one per car of a train
    /// without couplers).
    pub fn uncoupled_blocks(&self) -> usize {
        self.blocks.len()
    }

    /// The rail receptance `G` (m/N, `W × W`) between the contacts at `omega` (rad/s, > 0).
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] naming `omega`; as [`PointReceptance::receptance_into`].
    pub fn rail_receptance(&self, omega: f64) -> Result<Array2<A>> {
        crate::error::positive("omega", omega)?;
        Ok(self.rail_solution(omega)?.0)
    }

    fn rail_solution(&self, omega: f64) -> Result<(Array2<A>, PointsSolution)> {
        let w = self.x.len();
        let mut g = Array2::<A>::zeros((w, w));
        let s = self.rails.rail().receptance_into(omega, &mut g)?;
        Ok((g, s))
    }

    /// `K + iωC − ω²M` of one block.
    fn block_stiffness(&self, b: &Block, omega: f64) -> Array2<A> {
        let (k, c, m) = (
            self.vehicle.stiffness(),
            self.vehicle.damping(),
            self.vehicle.mass(),
        );
        let w2 = omega * omega;
        let nb = b.dofs.len();
        Array2::from_shape_fn((nb, nb), |(r, s)| {
            let (i, j) = (b.dofs[r], b.dofs[s]);
            A::complex(
                re::<A>(k[[i, j]] - w2 * m[[i, j]]),
                re::<A>(omega * c[[i, j]]),
            )
        })
    }

    /// `H_v E` (`n × W`, m/N): the free vehicle's dofs under a unit upward force at each
    /// contact, block by block ([`dense_solve`], one elimination per block for all its
    /// contacts).
    fn contact_columns(&self, omega: f64) -> Result<Array2<A>> {
        let n = self.vehicle.dofs();
        let mut h = Array2::<A>::zeros((n, self.x.len()));
        for b in self.blocks.iter().filter(|b| !b.contacts.is_empty()) {
            let nb = b.dofs.len();
            let nc = b.contacts.len();
            let d = self.block_stiffness(b, omega);
            let mut a: Vec<A> = d.iter().copied().collect();
            let mut rhs = vec![A::zero(); nb * nc];
            for (k, &(_, at)) in b.contacts.iter().enumerate() {
                rhs[at * nc + k] = A::one();
            }
            if !dense_solve(&mut a, nb, &mut rhs, nc) {
                return Err(Error::Singular {
                    what: "vehicle dynamic stiffness K + i omega C - omega^2 M",
                    omega,
                });
            }
            for (k, &(j, _)) in b.contacts.iter().enumerate() {
                for (r, &dof) in b.dofs.iter().enumerate() {
                    h[[dof, j]] = rhs[r * nc + k];
                }
            }
        }
        Ok(h)
    }

    /// `G + H_cc + K_h⁻¹` (eq. 22 for `W` contacts).
    fn contact_matrix(&self, hve: &Array2<A>, g: &Array2<A>) -> Array2<A> {
        let cs = self.vehicle.contacts();
        let mut a = g.clone();
        for (i, ci) in cs.iter().enumerate() {
            for j in 0..cs.len() {
                a[[i, j]] += hve[[ci.dof, j]];
            }
            a[[i, i]] += A::from_real(re::<A>(1.0 / ci.stiffness));
        }
        a
    }

    /// The output rows for the dofs `u` (`n × q`) and contact forces `f` (`W × q`).
    fn output_rows(&self, omega: f64, u: &Array2<A>, f: &Array2<A>) -> Array2<A> {
        let q = u.ncols();
        let outs = self.vehicle.outputs();
        let mut y = Array2::<A>::zeros((outs.len(), q));
        for (row, o) in outs.iter().enumerate() {
            match &o.kind {
                OutputKind::Motion {
                    combination,
                    quantity,
                } => {
                    let d = crate::vehicle::rigid::derivative::<A>(omega, quantity.order());
                    for col in 0..q {
                        let s = combination.iter().fold(A::zero(), |s, &(dof, a)| {
                            s + u[[dof, col]].mul_real(re::<A>(a))
                        });
                        y[[row, col]] = s * d;
                    }
                }
                OutputKind::ContactForce { contact, scale } => {
                    for col in 0..q {
                        y[[row, col]] = f[[*contact, col]].mul_real(re::<A>(*scale));
                    }
                }
            }
        }
        y
    }

    /// The transfer at `omega` (rad/s, > 0) from the `W` irregularity inputs to the vehicle's
    /// dofs and outputs, the contact forces and the rail under the contacts (module docs).
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] naming `omega`; [`Error::Singular`] at a singular vehicle
    /// or contact system, or a resonance the track's solver cannot pass;
    /// [`Error::NonFinite`] when the result overflows.
    pub fn transfer(&self, omega: f64) -> Result<VehicleTrackTransfer<A>> {
        crate::error::positive("omega", omega)?;
        let (g, sol) = self.rail_solution(omega)?;
        let hve = self.contact_columns(omega)?;
        let a = self.contact_matrix(&hve, &g);
        let forces = inv(&a, "wheel-rail contact system G + H_cc + K_h^-1", omega)?;
        let dofs = hve.dot(&forces);
        let rail = -g.dot(&forces);
        let outputs = self.output_rows(omega, &dofs, &forces);
        let ok = [&dofs, &outputs, &forces, &rail]
            .iter()
            .all(|m| crate::linalg::all_finite(m));
        if !ok {
            return Err(Error::NonFinite {
                what: "transfer matrix",
                omega,
            });
        }
        Ok(VehicleTrackTransfer {
            omega,
            dofs,
            outputs,
            forces,
            rail,
            solver: sol.solver,
            fallback: sol.fallback,
        })
    }

    /// The responses `ỹ = H r̃` to the pseudo excitation `pseudo` (m per contact, e.g.
    /// [`crate::pem::pseudo_excitation`] with [`LinearVehicle::lags`]) at `omega` (rad/s,
    /// > 0): the contact system solved for one right-hand side (eq. 6).
    ///
    /// # Errors
    /// [`Error::InvalidInput`] naming `pseudo` for a wrong length or a non-finite amplitude;
    /// otherwise as [`transfer`](Self::transfer).
    pub fn pseudo_response(&self, omega: f64, pseudo: &[A]) -> Result<VehicleTrackResponse<A>> {
        crate::error::positive("omega", omega)?;
        let w = self.x.len();
        crate::vehicle::rigid::check_pseudo(pseudo, w)?;
        let (g, sol) = self.rail_solution(omega)?;
        let hve = self.contact_columns(omega)?;
        let a = self.contact_matrix(&hve, &g);
        let f = a
            .solve_into(Array1::from(pseudo.to_vec()))
            .map_err(|_| Error::Singular {
                what: "wheel-rail contact system G + H_cc + K_h^-1",
                omega,
            })?;
        let dofs = hve.dot(&f);
        let rail = -g.dot(&f);
        let col = |v: &Array1<A>| v.clone().insert_axis(ndarray::Axis(1));
        let outputs = self
            .output_rows(omega, &col(&dofs), &col(&f))
            .column(0)
            .to_owned();
        let ok = [&dofs, &outputs, &f, &rail]
            .iter()
            .all(|v| v.iter().all(|&z| crate::scalar::finite(z)));
        if !ok {
            return Err(Error::NonFinite {
                what: "pseudo response",
                omega,
            });
        }
        Ok(VehicleTrackResponse {
            omega,
            dofs,
            outputs,
            forces: f,
            rail,
            solver: sol.solver,
            fallback: sol.fallback,
        })
    }

    /// One-sided PSDs (per rad/s) on the frequencies `f_hz` (Hz, finite, > 0, strictly
    /// ascending) at speed `speed` (m/s) under `spectrum`, by PEM with the `W` lags
    /// `t_j = d_j / V` (module docs): every output of the vehicle, then the force of each
    /// contact (`contact j force`, N) and the rail's displacement under it (`rail displacement
    /// at contact j`, m), j from 1.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] naming `speed` or `f_hz`; the first frequency that fails,
    /// as [`pseudo_response`](Self::pseudo_response).
    pub fn psd(
        &self,
        spectrum: &dyn IrregularitySpectrum,
        speed: f64,
        f_hz: &[f64],
    ) -> Result<Vec<Psd>> {
        let lags = self.vehicle.lags(speed)?;
        super::sweep::check_grid(f_hz)?;
        let w = lags.len();
        let ones = vec![1.0; w];
        let mut psds: Vec<Psd> = self
            .vehicle
            .outputs()
            .iter()
            .map(|o| (o.name.clone(), o.unit.clone()))
            .chain((1..=w).map(|j| (format!("contact {j} force"), "N".into())))
            .chain((1..=w).map(|j| (format!("rail displacement at contact {j}"), "m".into())))
            .map(|(name, unit)| Psd {
                name,
                unit,
                omega: Vec::with_capacity(f_hz.len()),
                values: Vec::with_capacity(f_hz.len()),
            })
            .collect();
        for &f in f_hz {
            let om = 2.0 * std::f64::consts::PI * f;
            let s = spectrum.temporal_psd(om, speed);
            let pseudo = crate::pem::pseudo_excitation::<A>(om, &lags, &ones, s).to_vec();
            let y = self.pseudo_response(om, &pseudo)?;
            let all = y.outputs.iter().chain(&y.forces).chain(&y.rail);
            for (p, v) in psds.iter_mut().zip(all) {
                let v = to_f64::<A>(v.square());
                if !v.is_finite() {
                    return Err(Error::NonFinite {
                        what: "response PSD",
                        omega: om,
                    });
                }
                p.omega.push(om);
                p.values.push(v);
            }
        }
        Ok(psds)
    }

    /// The receptance of the coupled system in physical dofs (m/N), `(n + W) × (n + W)`: the
    /// vehicle's dofs, then the rail under the contacts, under external forces on the same dofs
    /// (no irregularity). With `H_f = (G + H_cc + K_h⁻¹)⁻¹`:
    /// ```text
    ///   H_c = [ H_v − H_v E H_f Eᵀ H_v    H_v E H_f G ]
    ///         [ G H_f Eᵀ H_v              G − G H_f G ]
    /// ```
    /// By reciprocity it is complex-symmetric; nothing here forces that, so it is a check of
    /// the building blocks.
    ///
    /// # Errors
    /// As [`transfer`](Self::transfer).
    pub fn physical_receptance(&self, omega: f64) -> Result<Array2<A>> {
        crate::error::positive("omega", omega)?;
        let (g, _) = self.rail_solution(omega)?;
        let n = self.vehicle.dofs();
        let w = self.x.len();
        let mut hv = Array2::<A>::zeros((n, n));
        for b in &self.blocks {
            let hb = inv(
                &self.block_stiffness(b, omega),
                "vehicle dynamic stiffness K + i omega C - omega^2 M",
                omega,
            )?;
            for (r, &i) in b.dofs.iter().enumerate() {
                for (s, &j) in b.dofs.iter().enumerate() {
                    hv[[i, j]] = hb[[r, s]];
                }
            }
        }
        let cs = self.vehicle.contacts();
        let hve = Array2::from_shape_fn((n, w), |(i, j)| hv[[i, cs[j].dof]]);
        let hev = Array2::from_shape_fn((w, n), |(j, i)| hv[[cs[j].dof, i]]);
        let hf = inv(
            &self.contact_matrix(&hve, &g),
            "wheel-rail contact system G + H_cc + K_h^-1",
            omega,
        )?;
        let mut h = Array2::<A>::zeros((n + w, n + w));
        use ndarray::s;
        h.slice_mut(s![..n, ..n])
            .assign(&(&hv - &hve.dot(&hf).dot(&hev)));
        h.slice_mut(s![..n, n..]).assign(&hve.dot(&hf).dot(&g));
        h.slice_mut(s![n.., ..n]).assign(&g.dot(&hf).dot(&hev));
        h.slice_mut(s![n.., n..])
            .assign(&(&g - &g.dot(&hf).dot(&g)));
        Ok(h)
    }
}
