//! Which algorithm solves the rail at each frequency, chosen once per model (as RustFFT's
//! planner picks an FFT algorithm), and what a user may ask for instead.

use std::fmt;

/// An algorithm for the rail receptance `G(ω)` between the contacts.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Solver {
    /// The fixed-size stack kernel for two-dof interfaces (eqs 12–15 specialised: palindromic
    /// dispersion quadratic, subspace stiffnesses, binary powers of the propagators). No heap
    /// allocation per frequency.
    TwoDofKernel,
    /// The LAPACK path for interfaces of any size: eigen-decomposition of `S(ω)` and orthonormal
    /// bases of its invariant subspaces (eqs 11–15).
    Lapack,
    /// The banded solver of the finite clamped FEM track.
    BandedFem,
    /// No solve: the rigid track has `G = 0`.
    Rigid,
    /// Cyclic reduction on the condensed blocks of a pattern's cell (no transfer matrix).
    CyclicReduction,
}

impl fmt::Display for Solver {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Solver::TwoDofKernel => "two-dof stack kernel",
            Solver::Lapack => "LAPACK",
            Solver::BandedFem => "banded FEM",
            Solver::Rigid => "rigid track",
            Solver::CyclicReduction => "cyclic reduction (no transfer matrix)",
        })
    }
}

/// What a user asks for; see [`crate::coupled::CoupledModel::with_solver`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum SolverChoice {
    /// The kernel where the model allows it, LAPACK otherwise; a frequency the kernel declines
    /// is solved by LAPACK and reported as a fallback. The default.
    #[default]
    Auto,
    /// The two-dof kernel only: a frequency it declines is an error (for tests of the kernel).
    TwoDofKernel,
    /// LAPACK only (the oracle of the kernel).
    Lapack,
}

/// The plan of a model: the solver chosen and why.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Plan {
    pub(crate) solver: Solver,
    pub(crate) strict: bool,
    pub(crate) reason: String,
}

impl Plan {
    /// The solver chosen for every frequency.
    pub fn solver(&self) -> Solver {
        self.solver
    }
    /// Why it was chosen (and, for LAPACK on the symplectic track, why the kernel was not).
    pub fn reason(&self) -> &str {
        &self.reason
    }
    /// True when a frequency the chosen kernel declines is an error rather than a fallback.
    pub fn is_strict(&self) -> bool {
        self.strict
    }
}

impl fmt::Display for Plan {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}: {}", self.solver, self.reason)
    }
}
