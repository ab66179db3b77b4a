//! The pseudo-excitation method (Section 3, eqs 2–7) against values written out by hand: the
//! pseudo excitation of eq. 5, the input PSD matrix of eq. 3, the direct product of eq. 4 as an
//! explicit double sum, and PEM's eq. 6 and its diagonal. Deterministic and quick: the
//! property tests (`proptests/pem_props.rs`) cover random systems.
//!
//! Tolerances: every quantity here is a handful of products of O(1) numbers, so c64 agrees to
//! 1e-14 relative and c32 to 1e-6 (a few ulps of f32).
use crate::common;
use common::{c64_of, Tol};
use ndarray::{array, Array2};
use railvib::pem::{
    direct_psd_matrix, input_psd_matrix, pem_auto_psd, pem_psd_matrix, pseudo_excitation,
};
use railvib::scalar::re;
use railvib::{c64, Field};

// Tolerances of this file, (c64, c32), each with its reason.
/// Hand values: a handful of products of O(1) numbers, a few ulps.
const BY_HAND: Tol = Tol {
    c64: 1e-14,
    c32: 1e-6,
};
/// Eq. 4 against eq. 6: sums of nine products of O(1) numbers.
const SUMS: Tol = Tol {
    c64: 1e-13,
    c32: 1e-5,
};

fn close(a: c64, b: c64, t: f64) -> bool {
    (a - b).norm() <= t * b.norm().max(1.0)
}

/// Eq. 5 by hand: f̃_j = a_j e^{−iωt_j} √S_FF, for three inputs.
fn pseudo_excitation_by_hand<A: Field>() {
    let t = BY_HAND.of::<A>();
    let (omega, s) = (3.0, 4.0);
    let lags = [0.0, 0.5, 1.25];
    let amps = [1.0, 2.0, 0.5];
    let p = pseudo_excitation::<A>(omega, &lags, &amps, s);
    assert_eq!(p.len(), 3);
    for j in 0..3 {
        let expect = c64::from_polar(amps[j] * 2.0, -omega * lags[j]);
        assert!(
            close(c64_of(p[j]), expect, t),
            "j = {j}: {:?} vs {expect}",
            p[j]
        );
    }
    // a negative PSD (rounding below zero) is read as zero, not as NaN
    let z = pseudo_excitation::<A>(omega, &lags, &amps, -1e-30);
    assert!(z.iter().all(|v| c64_of(*v).norm() == 0.0));
}
both!(pseudo_excitation_by_hand);

/// Eq. 3 by hand: S_in[j,k] = a_j a_k e^{iω(t_j − t_k)} S_FF.
fn input_psd_matrix_by_hand<A: Field>() {
    let t = BY_HAND.of::<A>();
    let (omega, s) = (2.0, 0.5);
    let lags = [0.1, 0.7];
    let amps = [1.5, 0.25];
    let m = input_psd_matrix::<A>(omega, &lags, &amps, s);
    let e01 = c64::from_polar(1.5 * 0.25 * 0.5, 2.0 * (0.1 - 0.7));
    assert!(close(c64_of(m[[0, 0]]), c64::new(1.5 * 1.5 * 0.5, 0.0), t));
    assert!(close(
        c64_of(m[[1, 1]]),
        c64::new(0.25 * 0.25 * 0.5, 0.0),
        t
    ));
    assert!(close(c64_of(m[[0, 1]]), e01, t), "{:?} vs {e01}", m[[0, 1]]);
    assert!(close(c64_of(m[[1, 0]]), e01.conj(), t));
}
both!(input_psd_matrix_by_hand);

fn h_example<A: Field>() -> Array2<A> {
    let c = |a: f64, b: f64| A::complex(re::<A>(a), re::<A>(b));
    array![
        [c(1.0, 0.5), c(-0.3, 0.2), c(0.0, -1.0)],
        [c(0.2, 0.0), c(0.7, -0.4), c(-0.5, 0.5)]
    ]
}

/// Eq. 4 as the explicit double sum S_out[r,c] = Σ_j Σ_k H*_rj S_in[j,k] H_ck, and PEM (eq. 6)
/// giving the same matrix; its diagonal is `pem_auto_psd`.
fn direct_and_pem_by_hand<A: Field>() {
    let t = SUMS.of::<A>();
    let h = h_example::<A>();
    let (omega, s) = (5.0, 2.0);
    let lags = [0.0, 0.3, 0.9];
    let amps = [1.0, 0.8, 1.2];
    let s_in = input_psd_matrix::<A>(omega, &lags, &amps, s);
    let dir = direct_psd_matrix(&h, &s_in);
    let hc = h.mapv(c64_of);
    for r in 0..2 {
        for c in 0..2 {
            let mut expect = c64::new(0.0, 0.0);
            for j in 0..3 {
                for k in 0..3 {
                    let sjk = c64::from_polar(amps[j] * amps[k] * s, omega * (lags[j] - lags[k]));
                    expect += hc[[r, j]].conj() * sjk * hc[[c, k]];
                }
            }
            assert!(close(c64_of(dir[[r, c]]), expect, t), "direct ({r},{c})");
        }
    }
    let pseudo = pseudo_excitation::<A>(omega, &lags, &amps, s);
    let pem = pem_psd_matrix(&h, &pseudo);
    let auto = pem_auto_psd(&h, &pseudo);
    for r in 0..2 {
        for c in 0..2 {
            assert!(
                close(c64_of(pem[[r, c]]), c64_of(dir[[r, c]]), t),
                "PEM ({r},{c}): {:?} vs {:?}",
                pem[[r, c]],
                dir[[r, c]]
            );
        }
        let d = c64_of(dir[[r, r]]);
        assert!(d.im.abs() <= t * d.re, "diagonal is real");
        assert!(
            (auto[r] - d.re).abs() <= t * d.re,
            "auto {r}: {} vs {}",
            auto[r],
            d.re
        );
    }
}
both!(direct_and_pem_by_hand);

/// One input, no lag: PEM reduces to |H|² S_FF (the single-input formula of random vibration).
#[test]
fn single_input_is_h_squared_s() {
    let h = array![[c64::new(0.3, -0.4)]];
    let p = pseudo_excitation::<c64>(10.0, &[0.7], &[1.0], 9.0);
    let auto = pem_auto_psd(&h, &p);
    assert!((auto[0] - 0.25 * 9.0).abs() < 1e-15);
}

/// Two equal inputs half a period apart cancel exactly in a system that sums them (a
/// consequence of the lags that Fig. 9's discussion relies on).
#[test]
fn lagged_inputs_cancel_at_half_period() {
    let omega = 2.0 * std::f64::consts::PI * 4.0;
    let h = array![[c64::new(1.0, 0.0), c64::new(1.0, 0.0)]];
    let p = pseudo_excitation::<c64>(omega, &[0.0, 0.125], &[1.0, 1.0], 1.0);
    assert!(pem_auto_psd(&h, &p)[0] < 1e-28);
    let q = pseudo_excitation::<c64>(omega, &[0.0, 0.25], &[1.0, 1.0], 1.0);
    assert!((pem_auto_psd(&h, &q)[0] - 4.0).abs() < 1e-14);
}
