//! The vehicle on a track: construction, validation (once), the plan, and the transfer matrix
//! per frequency.

use super::coupling::Coupling;
use super::rail::{RailSolution, RigidRail, SymplecticRail};
use super::{
    Plan, PseudoResponse, RailReceptance, Solver, SolverChoice, StackMatrix, Transfer,
    TransferArray, MAX_CELL_INDEX, MAX_SPANS_APART, OUTPUTS, WHEELS,
};
use crate::error::{Error, Result};
use crate::linalg::inv;
use crate::periodic::{InfiniteChain, PreparedPoint};
use crate::scalar::{cx, Field};
use crate::track::fem::FemTrack;
use crate::track::{Track, TrackParams};
use crate::vehicle::{Vehicle, VehicleParams, VEHICLE_DOFS, WHEEL_DOF0};
use ndarray::{s, Array2};

/// Which track the vehicle runs on.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum TrackModel {
    /// The infinite periodic track by the symplectic method (the paper's model; the default).
    Symplectic,
    /// The finite clamped FEM track of the paper's verification ([`crate::track::fem`]), with at least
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
    coupling: Coupling<A>,
    wheel_x: [f64; WHEELS],
    symplectic: SymplecticRail<A>,
    kind: TrackModel,
    fem: Option<FemTrack<A>>,
    /// A periodic pattern of spans, when the model stands on one ([`on_pattern`](Self::on_pattern)).
    pattern: Option<super::rail::PatternRail<A>>,
    plan: Plan,
    /// What [`with_solver`](Self::with_solver) was asked for (it applies to the infinite
    /// uniform track only: kept so that a later change of track cannot drop it unsaid).
    choice: SolverChoice,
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
        let coupling = Coupling::new(&vehicle);
        let model = Self {
            vehicle,
            coupling,
            wheel_x: x,
            symplectic: SymplecticRail::lapack(track, &x),
            kind: TrackModel::Symplectic,
            fem: None,
            pattern: None,
            plan: Plan {
                solver: Solver::Lapack,
                strict: false,
                reason: String::new(),
            },
            choice: SolverChoice::Auto,
        };
        model.with_solver(SolverChoice::Auto)
    }

    /// The same model with the rail solved as `choice` asks (the default is
    /// [`SolverChoice::Auto`]); see [`plan`](Self::plan) for what was chosen.
    ///
    /// # Errors
    /// [`Error::InvalidInput`] naming `solver` when [`SolverChoice::TwoDofKernel`] is asked for
    /// a track or wheel layout the kernel cannot take (the message says why), or when anything
    /// but [`SolverChoice::Auto`] is asked for on a pattern of spans, the FEM track or the rigid
    /// track, whose rail is solved otherwise (see [`plan`](Self::plan)): the choice is between
    /// the kernel and LAPACK on the infinite uniform track, and would be ignored there.
    pub fn with_solver(mut self, choice: SolverChoice) -> Result<Self> {
        if choice != SolverChoice::Auto
            && (self.pattern.is_some() || self.kind != TrackModel::Symplectic)
        {
            let plan = self.plan();
            return Err(Error::InvalidInput {
                name: "solver",
                reason: format!(
                    "{choice:?} chooses how the infinite uniform track is solved; this model's rail is solved by {:?} ({})",
                    plan.solver, plan.reason
                ),
            });
        }
        self.choice = choice;
        let unsuitable = self.symplectic.kernel_unsuitable();
        let x = self.wheel_x;
        let (rail, plan) = match (choice, unsuitable) {
            (SolverChoice::Lapack, _) => (
                self.symplectic.without_kernel(),
                Plan {
                    solver: Solver::Lapack,
                    strict: true,
                    reason: "LAPACK asked for".into(),
                },
            ),
            (SolverChoice::Auto, Some(why)) => (
                self.symplectic.without_kernel(),
                Plan {
                    solver: Solver::Lapack,
                    strict: false,
                    reason: format!("LAPACK for any interface: {why}"),
                },
            ),
            (SolverChoice::TwoDofKernel, Some(why)) => {
                return Err(Error::InvalidInput {
                    name: "solver",
                    reason: format!("the two-dof kernel cannot take this model: {why}"),
                })
            }
            (SolverChoice::Auto, None) => match self.symplectic.clone().with_kernel(&x, false) {
                Ok(rail) => (
                    rail,
                    Plan {
                        solver: Solver::TwoDofKernel,
                        strict: false,
                        reason: "two-dof interface: fixed-size kernel; LAPACK for a frequency it declines"
                            .into(),
                    },
                ),
                // the kernel's one-time data (static condensation, interior modes) is not
                // representable for this cell: LAPACK, with the reason
                Err(Error::InvalidInput { reason, .. }) => (
                    self.symplectic.without_kernel(),
                    Plan {
                        solver: Solver::Lapack,
                        strict: false,
                        reason: format!("LAPACK for any interface: {reason}"),
                    },
                ),
                Err(e) => return Err(e),
            },
            (c, None) => {
                let strict = c == SolverChoice::TwoDofKernel;
                (
                    self.symplectic.with_kernel(&x, strict)?,
                    Plan {
                        solver: Solver::TwoDofKernel,
                        strict,
                        reason: if strict {
                            "two-dof kernel asked for; a frequency it declines is an error".into()
                        } else {
                            "two-dof interface: fixed-size kernel; LAPACK for a frequency it declines"
                                .into()
                        },
                    },
                )
            }
        };
        self.symplectic = rail;
        self.plan = plan;
        Ok(self)
    }

    /// The vehicle on a periodic pattern of spans (the infinite track repeating `pattern`),
    /// wheelset 1 at pattern coordinate `first_wheel_x` (m; 0 is the sleeper at the right end of
    /// the pattern's last span, see [`crate::track::pattern`]) and the others at their true
    /// distances behind it. The rail is solved by cyclic reduction per frequency
    /// ([`Solver::CyclicReduction`]); the transfer-matrix path where that cannot converge,
    /// reported as a fallback. [`track`](Self::track) is the pattern's first span alone.
    ///
    /// # Errors
    /// As [`new`](Self::new) for the vehicle and the pattern's first span; as
    /// [`crate::track::pattern::Pattern::cell`].
    pub fn on_pattern(
        vehicle: &VehicleParams,
        pattern: &crate::track::pattern::Pattern,
        first_wheel_x: f64,
    ) -> Result<Self> {
        let base = pattern.spans()[0];
        let d = vehicle.wheel_distances();
        let x = [0, 1, 2, 3].map(|i| first_wheel_x + d[i]);
        let mut m = Self::with_wheel_positions(vehicle, &base, x)?;
        m.pattern = Some(super::rail::PatternRail::new(pattern, &x)?);
        Ok(m)
    }

    /// The pattern the model stands on, if any.
    pub fn pattern(&self) -> Option<&crate::track::pattern::Pattern> {
        self.pattern.as_ref().map(|p| p.pattern())
    }

    /// The plan: which solver computes the rail receptance, and why. On the FEM and rigid
    /// tracks, the banded solver and no solve.
    pub fn plan(&self) -> Plan {
        if self.pattern.is_some() {
            return Plan {
                solver: Solver::CyclicReduction,
                strict: false,
                reason: "a periodic pattern of spans: cyclic reduction; the transfer matrix for a frequency it cannot take".into(),
            };
        }
        match self.kind {
            TrackModel::Symplectic => self.plan.clone(),
            TrackModel::Fem { .. } => Plan {
                solver: Solver::BandedFem,
                strict: true,
                reason: "finite clamped FEM track".into(),
            },
            TrackModel::Rigid => Plan {
                solver: Solver::Rigid,
                strict: true,
                reason: "rigid track: G = 0".into(),
            },
        }
    }

    /// The rail of the track model in use.
    pub fn rail(&self) -> &dyn RailReceptance<A> {
        if let Some(p) = &self.pattern {
            return p;
        }
        match (&self.kind, &self.fem) {
            (TrackModel::Fem { .. }, Some(fem)) => fem,
            (TrackModel::Rigid, _) => &RigidRail,
            _ => &self.symplectic,
        }
    }

    /// The same vehicle and wheel positions on another track model.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] for a bad FEM margin; [`Error::InvalidInput`] naming `model`
    /// for the FEM or rigid track on a model for which a solver other than
    /// [`SolverChoice::Auto`] was asked ([`with_solver`](Self::with_solver): the choice would be
    /// dropped unsaid).
    pub fn with_track_model(mut self, kind: TrackModel) -> Result<Self> {
        if kind != TrackModel::Symplectic && self.choice != SolverChoice::Auto {
            return Err(Error::InvalidInput {
                name: "model",
                reason: format!(
                    "{kind:?} solves its rail by its own method; this model asked for the solver {:?}, which applies to the infinite uniform track only",
                    self.choice
                ),
            });
        }
        if self.pattern.is_some() && kind != TrackModel::Symplectic {
            return Err(Error::InvalidInput {
                name: "model",
                reason: "a model on a pattern of spans has the infinite periodic track only".into(),
            });
        }
        self.fem = match kind {
            TrackModel::Fem { margin } => Some(FemTrack::new(
                self.symplectic.track(),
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
    pub fn fem(&self) -> Option<&FemTrack<A>> {
        self.fem.as_ref()
    }

    /// The vehicle.
    pub fn vehicle(&self) -> &Vehicle {
        &self.vehicle
    }
    /// The track.
    pub fn track(&self) -> &Track<A> {
        self.symplectic.track()
    }
    /// Track coordinates of the four contact points, m.
    pub fn wheel_positions(&self) -> [f64; WHEELS] {
        self.wheel_x
    }
    /// Excitation time lags at speed `speed` (m/s): `t_j = d_j / V` (eq. 9).
    pub fn lags(&self, speed: f64) -> [f64; WHEELS] {
        self.vehicle.params().wheel_distances().map(|d| d / speed)
    }

    /// The rail receptance matrix `G` (m/N) between the four contact points at `omega`
    /// (rad/s, > 0), from the track model in use (zero for the rigid track).
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] for a bad `omega`; see [`RailReceptance::contact_receptance`].
    pub fn rail_receptance(&self, omega: f64) -> Result<Array2<A>> {
        crate::error::positive("omega", omega)?;
        let r = self.rail().contact_receptance(omega)?;
        Ok(Array2::from_shape_fn((WHEELS, WHEELS), |(i, j)| r.g[i][j]))
    }

    pub(super) fn prepare(&self, chain: &InfiniteChain<A>) -> Vec<PreparedPoint<A>> {
        self.symplectic
            .points()
            .iter()
            .map(|p| chain.prepare(p))
            .collect()
    }

    /// The transfer matrix at `omega` (rad/s, > 0) by receptance coupling with the track model
    /// in use, following the [`plan`](Self::plan).
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] for `omega` ≤ 0 or non-finite; [`Error::Singular`] at a
    /// singular system (names the frequency).
    pub fn transfer(&self, omega: f64) -> Result<Transfer<A>> {
        crate::error::positive("omega", omega)?;
        let (h, rail) = self.transfer_array_unchecked(omega)?;
        Ok(Transfer {
            omega,
            h: Array2::from_shape_fn((OUTPUTS, WHEELS), |(r, c)| h[r][c]),
            solver: rail.solver,
            fallback: rail.fallback,
        })
    }

    /// As [`transfer`](Self::transfer), as a fixed-size array, with how the rail was solved.
    /// No heap allocation on the planned path.
    ///
    /// # Errors
    /// As [`transfer`](Self::transfer).
    pub fn transfer_array(&self, omega: f64) -> Result<TransferArray<A>> {
        crate::error::positive("omega", omega)?;
        let (h, rail) = self.transfer_array_unchecked(omega)?;
        Ok(TransferArray {
            omega,
            h,
            solver: rail.solver,
            fallback: rail.fallback,
        })
    }

    /// The per-frequency work of every sweep: `omega` is validated by the caller.
    #[inline]
    pub(super) fn transfer_array_unchecked(
        &self,
        omega: f64,
    ) -> Result<(StackMatrix<A>, RailSolution<A>)> {
        let rail = self.rail_solution(omega)?;
        let h = self.coupling.couple(omega, &rail.g)?;
        Ok((h, rail))
    }

    /// The rail receptance between the contacts by the plan, `omega` validated by the caller.
    #[inline]
    fn rail_solution(&self, omega: f64) -> Result<RailSolution<A>> {
        // the symplectic track is called statically (the hot path of every sweep), the others
        // through the trait
        match (&self.pattern, self.kind) {
            (Some(p), _) => p.contact_receptance(omega),
            (None, TrackModel::Symplectic) => self.symplectic.contact_receptance(omega),
            _ => self.rail().contact_receptance(omega),
        }
    }

    /// The complex responses `ỹ = H r̃` of every output row (as [`Transfer`]) to the pseudo
    /// excitation `pseudo` (the wheels' irregularity amplitudes in m, e.g.
    /// [`crate::pem::pseudo_excitation_array`], eq. 5) at `omega` (rad/s, > 0), following the
    /// [`plan`](Self::plan). PEM's point (eq. 6): one harmonic load case, so the contact system
    /// is solved for one right-hand side, not four; the auto-PSDs are `|ỹ_r|²` and the
    /// cross-PSDs `ỹ_r* ỹ_s`. Equal to `transfer(omega).h · pseudo` to rounding. No heap
    /// allocation on the planned path.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] for `omega` ≤ 0 or non-finite, [`Error::InvalidInput`]
    /// naming `pseudo` for a non-finite amplitude; otherwise as [`transfer`](Self::transfer).
    pub fn pseudo_response(&self, omega: f64, pseudo: &[A; WHEELS]) -> Result<PseudoResponse<A>> {
        crate::error::positive("omega", omega)?;
        if let Some(j) = pseudo.iter().position(|&p| !crate::scalar::finite(p)) {
            return Err(Error::InvalidInput {
                name: "pseudo",
                reason: format!("amplitude {j} is {} (must be finite)", pseudo[j]),
            });
        }
        let (y, rail) = self.pseudo_response_unchecked(omega, pseudo)?;
        Ok(PseudoResponse {
            omega,
            y,
            solver: rail.solver,
            fallback: rail.fallback,
        })
    }

    /// The per-frequency work of every PSD sweep: `omega` and `pseudo` validated by the
    /// caller.
    #[inline]
    pub(super) fn pseudo_response_unchecked(
        &self,
        omega: f64,
        pseudo: &[A; WHEELS],
    ) -> Result<([A; OUTPUTS], RailSolution<A>)> {
        let rail = self.rail_solution(omega)?;
        let y = self.coupling.respond(omega, &rail.g, pseudo)?;
        Ok((y, rail))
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

    /// Receptance coupling with a given rail receptance matrix `g` (4×4, m/N) at `omega`
    /// (rad/s, > 0): what every track model does with its own `G`.
    ///
    /// # Errors
    /// [`Error::InvalidInput`] for a `g` that is not 4×4; [`Error::Singular`] at a singular
    /// system.
    pub fn couple(&self, omega: f64, g: &Array2<A>) -> Result<Transfer<A>> {
        crate::error::positive("omega", omega)?;
        if g.dim() != (WHEELS, WHEELS) {
            return Err(Error::InvalidInput {
                name: "g",
                reason: format!("{}x{} (must be 4x4)", g.nrows(), g.ncols()),
            });
        }
        let ga = std::array::from_fn(|i| std::array::from_fn(|j| g[[i, j]]));
        let h = self.coupling.couple(omega, &ga)?;
        Ok(Transfer {
            omega,
            h: Array2::from_shape_fn((OUTPUTS, WHEELS), |(r, c)| h[r][c]),
            solver: self.plan().solver,
            fallback: None,
        })
    }
}
