//! Wave propagation in an infinite periodic chain of identical cells: the symplectic method of
//! the paper's Section 4.1 (eqs 10–16), for *any* cell. Nothing here knows about rails.
//!
//! # The cell (eqs 10, 16)
//! A cell has real symmetric stiffness `K` and mass `M` and its dofs are split into a left
//! interface `a` (n dofs), a right interface `b` (n dofs, matching `a` of the next cell) and
//! interior dofs `i`. With hysteretic damping of loss angle ν the harmonic (e^{iωt}) equations are
//! ```text
//!   D(ω) u = p,     D(ω) = e^{iν} K − ω² M                                    (eq. 16 × e^{iν})
//! ```
//! # Condensation and transfer matrix (eq. 12)
//! ```text
//!   K_aa = D_aa − D_ai D_ii⁻¹ D_ia,  K_ab = D_ab − D_ai D_ii⁻¹ D_ib,  K_bb likewise,  K_ba = K_abᵀ
//!   S = [ −K_ab⁻¹K_aa              K_ab⁻¹      ]      (u, p)_{k+1} = S (u, p)_k
//!       [ −K_ba + K_bb K_ab⁻¹K_aa  −K_bb K_ab⁻¹ ]
//! ```
//! where `p_k` is the force that the chain left of interface `k` exerts on the cell to its right.
//! `S` is symplectic, `SᵀJS = J` with `J = [[0, I], [−I, 0]]`, so its eigenvalues come in pairs
//! μ, 1/μ.
//!
//! # Wave basis (eqs 11, 13)
//! The `n` eigenvalues μ with |μ| < 1 are the waves that decay to the right; their eigenvectors
//! give `X_a` (displacement part) and `N_a` (force part). Their partners 1/μ give `X_b`, `N_b`.
//! With ν = 0 propagating waves have |μ| = 1; then the right-going member of each pair is the one
//! whose time-averaged power flow `(ω/2) Im(xᴴ n)` is positive (which is also the member that
//! gets |μ| < 1 as soon as ν > 0).
//!
//! The dynamic stiffnesses of the semi-infinite chains (eq. 11b) are
//! ```text
//!   P_a = N_a X_a⁻¹   (chain to the right of an interface, seen from its left end)
//!   P_b = −N_b X_b⁻¹  (chain to the left, seen from its right end)
//! ```
//! They depend only on the invariant subspaces, not on the eigenvectors: this module computes
//! them from an orthonormal basis of each subspace (the range of `∏(S − λ_j I)` over the other
//! group), which stays accurate where μ1 ≈ μ2 makes `X_a` ill-conditioned (the paper's Fig. 4).
//!
//! # Loaded cell and propagation (eqs 14, 15)
//! A load in one cell sees the rest of the chain as `P_b` on its face `a` and `P_a` on its face
//! `b`; its condensed equations are (eq. 14 with `u_a = X_b b`, `u_b = X_a a`)
//! ```text
//!   [ K_aa + P_b   K_ab     ] [u_a]   [p*_a]       p*_a = p_ae − D_ai D_ii⁻¹ p_ie
//!   [ K_ba       K_bb + P_a ] [u_b] = [p*_b]       p*_b = p_be − D_bi D_ii⁻¹ p_ie
//! ```
//! and interface displacements further away follow from eq. 15 in physical form,
//! `u_{k+1} = T_a u_k` to the right and `u_{k−1} = T_b u_k` to the left, with
//! `T_a = −(K_bb + P_a)⁻¹ K_ba = X_a μ X_a⁻¹` and `T_b = −(K_aa + P_b)⁻¹ K_ab = X_b μ X_b⁻¹`.
//!
//! Interfaces are numbered globally: interface `k` is the left face of cell `k`.
//!
//! # Without S
//! `P_a` and `P_b` also solve the chain's own equations, `P_a = K_aa − K_ab (K_bb + P_a)⁻¹ K_ba`
//! and its mirror image. [`PeriodicCell::solve_by_reduction`] finds them from the condensed
//! blocks alone by cyclic reduction, for long cells whose S cannot be formed; and every chain
//! solved through S is checked against these equations ([`RICCATI_TOLERANCE`]).
//!
//! # References
//! F. Lu, D. Kennedy, F.W. Williams, J.H. Lin, J. Sound Vib. 317 (2008) 236–249, Section 4.1;
//! W.X. Zhong, F.W. Williams, Proc. IMechE C 206 (1992) 371–379.

mod banded;
mod cell;
mod chain;
mod condense;
mod finite;
pub(crate) mod kernel2;
mod reduction;
pub mod single;
mod waves;

pub use cell::{CellDamping, ChainPoint, ExactSpan, Partition, PeriodicCell};
pub use chain::{InfiniteChain, PreparedPoint, RICCATI_TOLERANCE};
pub use condense::Condensed;
pub use finite::{FiniteChain, FiniteChainSolution};
pub use waves::{symplectic_residual, Waves};
