//! Engineering outputs against published tables and hand calculations.
use crate::common;
use common::rel;
use railvib::indices::*;
use railvib::stats::Psd;
use std::f64::consts::PI;

/// ISO 2631-1:1997 Table 3, weighting Wk (×1000) at the 1/3-octave centres.
#[test]
fn wk_matches_iso_table() {
    let table = [
        (0.5, 418.0),
        (1.0, 482.0),
        (2.0, 531.0),
        (4.0, 967.0),
        (8.0, 1036.0),
        (16.0, 768.0),
        (31.5, 405.0),
        (63.0, 186.0),
    ];
    for (f, w) in table {
        // the table gives three digits; the formula and the table agree to its rounding
        assert!(
            (1000.0 * iso2631_wk(f) - w).abs() < 1.5,
            "f = {f}: {} vs {w}",
            1000.0 * iso2631_wk(f)
        );
    }
}

/// A flat acceleration PSD S0 per Hz on 1–80 Hz: a_w² = S0 ∫ Wk² df; checked against a fine
/// midpoint sum of the same weighting (the integral by hand).
#[test]
fn weighted_rms_of_a_flat_spectrum() {
    let s0_hz: f64 = 0.01;
    let f: Vec<f64> = (0..=79_000).map(|i| 1.0 + i as f64 * 1e-3).collect();
    let psd = Psd {
        name: "a".into(),
        unit: "m/s^2".into(),
        omega: f.iter().map(|x| 2.0 * PI * x).collect(),
        values: vec![s0_hz / (2.0 * PI); f.len()],
    };
    let hand: f64 = (0..79_000)
        .map(|i| iso2631_wk(1.0 + (i as f64 + 0.5) * 1e-3).powi(2) * 1e-3)
        .sum::<f64>()
        * s0_hz;
    assert!(rel(iso2631_weighted_rms(&psd), hand.sqrt()) < 1e-6);
}

/// 1/3-octave bands of white noise: band RMS² = S0 (f_hi − f_lo) with IEC 61260 base-10 edges.
#[test]
fn third_octave_bands_of_white_noise() {
    let f: Vec<f64> = (0..=200_000).map(|i| 0.1 + i as f64 * 1e-3).collect();
    let s0 = 2.0; // per Hz
    let psd = Psd {
        name: "x".into(),
        unit: "m".into(),
        omega: f.iter().map(|x| 2.0 * PI * x).collect(),
        values: vec![s0 / (2.0 * PI); f.len()],
    };
    let bands = third_octave_bands(&psd, 1.0, 100.0);
    assert_eq!(bands.len(), 21); // 1, 1.25, …, 100 Hz
    assert!(rel(bands[0].centre_hz, 1.0) < 1e-12 && rel(bands[10].centre_hz, 10.0) < 1e-12);
    for b in &bands {
        assert!(rel(b.upper_hz / b.lower_hz, 10f64.powf(0.1)) < 1e-12);
        assert!(
            rel(b.rms * b.rms, s0 * (b.upper_hz - b.lower_hz)) < 1e-9,
            "{b:?}"
        );
    }
}

/// Sperling: one band carries all the energy. For a PSD confined to the 4 Hz band with band RMS
/// σ = 0.1 m/s², a = √2·10 cm/s², F(4) = 0.325·16 = 5.2, so W_z = 0.896 (a³ · 5.2 / f_c)^{1/10}
/// with the band's exact centre f_c = 10^{0.6}.
#[test]
fn sperling_by_hand() {
    let fc = 10f64.powf(0.6);
    let (lo, hi) = (fc * 10f64.powf(-0.05), fc * 10f64.powf(0.05));
    let sigma: f64 = 0.1;
    let s_hz = sigma * sigma / (hi - lo);
    // grid exactly on the band, zero outside (tiny ramps keep the grid ascending)
    let mut f = vec![0.5, lo * (1.0 - 1e-9)];
    let mut v = vec![0.0, 0.0];
    for i in 0..=1000 {
        f.push(lo + (hi - lo) * i as f64 / 1000.0);
        v.push(s_hz / (2.0 * PI));
    }
    f.extend([hi * (1.0 + 1e-9), 30.0]);
    v.extend([0.0, 0.0]);
    let psd = Psd {
        name: "a".into(),
        unit: "m/s^2".into(),
        omega: f.iter().map(|x| 2.0 * PI * x).collect(),
        values: v,
    };
    let a_cm = std::f64::consts::SQRT_2 * sigma * 100.0;
    let hand = 0.896 * (a_cm.powi(3) * 0.325 * fc * fc / fc).powf(0.1);
    assert!(
        rel(sperling_index(&psd), hand) < 1e-5,
        "{} vs {hand}",
        sperling_index(&psd)
    );
    assert!((sperling_weight(10.0) - 4.0).abs() < 1e-12 && sperling_weight(25.0) == 1.0);
}

/// Force statistics: σ = P0/2 ⇒ DLC 0.5, 3σ max 2.5 P0, P(unload) = Φ(−2) = 0.0227501.
#[test]
fn force_statistics_by_hand() {
    let p0 = 55_917.0;
    let s = force_stats(0.5 * p0, p0);
    assert!(rel(s.dynamic_load_coefficient, 0.5) < 1e-15);
    assert!(rel(s.max_3sigma_n, 2.5 * p0) < 1e-15);
    assert!(rel(s.total_rms_n, p0 * 1.25f64.sqrt()) < 1e-15);
    assert!(
        rel(s.unloading_probability, 0.022_750_131_948_179_21) < 1e-13,
        "{}",
        s.unloading_probability
    );
    assert!(rel(normal_cdf(0.0), 0.5) < 1e-15);
    // Φ by mpmath (`ncdf`, 40 digits, rounded to f64), far into the tail where the unloading probability of
    // a lightly loaded wheel lies; 1e-13: libm's erfc is within a few ulps, and rounding
    // −x/√2 costs |x|² ε of relative error (4e-13 at x = −37 would not pass: that point is
    // checked at 1e-12)
    for (x, phi) in [
        (1.0, 0.841_344_746_068_542_9),
        (-2.0, 0.022_750_131_948_179_21),
        (0.5, 0.691_462_461_274_013_1),
        (-5.0, 2.866_515_718_791_939e-7),
        (-10.0, 7.619_853_024_160_525e-24),
        (-20.0, 2.753_624_118_606_233_7e-89),
    ] {
        assert!(
            rel(normal_cdf(x), phi) < 1e-13,
            "Φ({x}) = {:e}",
            normal_cdf(x)
        );
    }
    assert!(rel(normal_cdf(-37.0), 5.725_571_222_524_577e-300) < 1e-12);
}
