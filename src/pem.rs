//! The pseudo-excitation method for `m` fully coherent stationary inputs with time lags
//! (the paper's Section 3, eqs 2–7), and the direct product it replaces.
//!
//! Inputs `f_j(t) = a_j F(t − t_j)` from one source of one-sided PSD `S_FF(ω)` have the input
//! PSD matrix (eq. 3) `S_in[j,k] = a_j a_k e^{iω(t_j − t_k)} S_FF`, and a linear system with
//! frequency-response matrix `H(ω)` (outputs × inputs) responds with (eq. 4)
//! ```text
//!   S_out = H* S_in Hᵀ.
//! ```
//! PEM applies the single pseudo excitation (eq. 5) `f̃_j = a_j e^{−iω t_j} √S_FF` and forms
//! `ỹ = H f̃`; then `S_out = ỹ* ỹᵀ` (eq. 6), and the diagonal is `|ỹ_r|²`.

use crate::scalar::{re, Field};
use ndarray::{Array1, Array2};

/// The pseudo excitation vector of eq. 5 (without the `e^{iωt}` factor):
/// `f̃_j = a_j e^{−iω t_j} √S_FF`.
///
/// # Panics
/// If `lags` and `amplitudes` differ in length.
pub fn pseudo_excitation<A: Field>(
    omega: f64,
    lags: &[f64],
    amplitudes: &[f64],
    s_ff: f64,
) -> Array1<A> {
    assert_eq!(lags.len(), amplitudes.len(), "one amplitude per lag");
    let r = s_ff.max(0.0).sqrt();
    Array1::from_iter(
        lags.iter()
            .zip(amplitudes)
            .map(|(&t, &a)| pseudo_component(omega, t, a * r)),
    )
}

/// The pseudo excitation of eq. 5 for `M` inputs of unit amplitude, on the stack (no heap
/// allocation): `f̃_j = e^{−iω t_j} √S_FF`.
pub fn pseudo_excitation_array<A: Field, const M: usize>(
    omega: f64,
    lags: &[f64; M],
    s_ff: f64,
) -> [A; M] {
    let r = s_ff.max(0.0).sqrt();
    std::array::from_fn(|j| pseudo_component(omega, lags[j], r))
}

/// `a e^{−iω t}` (eq. 5, one input).
#[inline]
fn pseudo_component<A: Field>(omega: f64, t: f64, a: f64) -> A {
    let (sin, cos) = (-omega * t).sin_cos();
    A::complex(re::<A>(a * cos), re::<A>(a * sin))
}

/// One auto-PSD of eq. 6: `|ỹ_r|² = |Σ_j h_rj f̃_j|²` for the row `h_r` of `H`.
#[inline]
pub fn auto_psd_row<'a, A: Field>(row: impl IntoIterator<Item = &'a A>, pseudo: &[A]) -> f64 {
    let y = row
        .into_iter()
        .zip(pseudo)
        .fold(A::zero(), |acc, (&h, &f)| acc + h * f);
    crate::scalar::to_f64::<A>(y.square())
}

/// The input PSD matrix of eq. 3.
///
/// # Panics
/// If `lags` and `amplitudes` differ in length.
pub fn input_psd_matrix<A: Field>(
    omega: f64,
    lags: &[f64],
    amplitudes: &[f64],
    s_ff: f64,
) -> Array2<A> {
    assert_eq!(lags.len(), amplitudes.len(), "one amplitude per lag");
    let m = lags.len();
    Array2::from_shape_fn((m, m), |(j, k)| {
        let ph = omega * (lags[j] - lags[k]);
        let a = amplitudes[j] * amplitudes[k] * s_ff;
        A::complex(re::<A>(a * ph.cos()), re::<A>(a * ph.sin()))
    })
}

/// The direct response PSD matrix `S_out = H* S_in Hᵀ` (eq. 4): the reference PEM replaces.
pub fn direct_psd_matrix<A: Field>(h: &Array2<A>, s_in: &Array2<A>) -> Array2<A> {
    h.mapv(|z| z.conj()).dot(s_in).dot(&h.t())
}

/// The PEM response PSD matrix `S_out = ỹ* ỹᵀ` with `ỹ = H f̃` (eq. 6).
pub fn pem_psd_matrix<A: Field>(h: &Array2<A>, pseudo: &Array1<A>) -> Array2<A> {
    let y = h.dot(pseudo);
    Array2::from_shape_fn((y.len(), y.len()), |(r, c)| y[r].conj() * y[c])
}

/// Auto-PSDs only (the diagonal of eq. 6): `|ỹ_r|²` for each output row of `H`.
pub fn pem_auto_psd<A: Field>(h: &Array2<A>, pseudo: &Array1<A>) -> Vec<f64> {
    let f = pseudo.to_vec();
    h.rows().into_iter().map(|r| auto_psd_row(r, &f)).collect()
}
