//! Irregularity spectra against values computed by hand from their formulas.
use crate::common;
use common::rel;
use railvib::irregularity::*;
use std::f64::consts::PI;

#[test]
fn paper_composite_by_hand() {
    let s = PaperComposite::new();
    // Ω = 1 rad/m: 0.25·0.0339·0.8245² / (1·(1 + 0.8245²)) cm² = 0.00342976 cm² → ×1e-4 m²
    let oc2 = 0.8245f64 * 0.8245;
    let by_hand = 0.25 * 0.0339 * oc2 / (1.0 + oc2) * 1e-4;
    assert!(rel(s.psd(1.0), by_hand) < 1e-14);
    assert!(rel(s.psd(1.0), 3.42976e-7) < 1e-5);
    // Ω = 4π (f = 2 cycles/m): 0.036·2^-3.15 mm²/(cycle/m) = 0.0040556 → ÷2π per rad/m, ×1e-6
    let hand2 = 0.036 * 2f64.powf(-3.15) * 1e-6 / (2.0 * PI);
    assert!(rel(s.psd(4.0 * PI), hand2) < 1e-14);
    assert!(rel(s.psd(4.0 * PI), 6.45473e-10) < 1e-5);
    // literal reading is 2π larger
    assert!(rel(PaperComposite::literal().psd(4.0 * PI), 2.0 * PI * hand2) < 1e-14);
    // the jump at Ω = 2π
    let below = s.psd(2.0 * PI);
    let above = s.psd(2.0 * PI * (1.0 + 1e-12));
    assert!(above / below > 10.0);
    assert_eq!(s.breakpoints(), vec![2.0 * PI]);
    // temporal PSD S_r(ω/V)/V
    assert!(rel(s.temporal_psd(10.0, 20.0), s.psd(0.5) / 20.0) < 1e-15);
}

#[test]
fn fra_grades_by_hand() {
    let av = [1.2107, 1.0181, 0.6816, 0.5376, 0.2095, 0.0339];
    for g in 1..=6u8 {
        let s = Fra::new(g).unwrap();
        // Ω = 0.5 rad/m: 0.25 A_v Ω_c²/(0.25 (0.25 + Ω_c²)) cm² = A_v Ω_c²/(0.25 + Ω_c²) cm²
        let oc2 = 0.8245f64 * 0.8245;
        let hand = av[(g - 1) as usize] * oc2 / (0.25 + oc2) * 1e-4;
        assert!(rel(s.psd(0.5), hand) < 1e-14, "grade {g}");
    }
    // grade 6 is the paper's long-wave part
    assert!(
        rel(
            Fra::new(6).unwrap().psd(2.0),
            PaperComposite::new().psd(2.0)
        ) < 1e-14
    );
    assert!(Fra::new(0).is_err() && Fra::new(7).is_err());
    // better grades are smoother
    assert!(Fra::new(6).unwrap().psd(1.0) < Fra::new(1).unwrap().psd(1.0));
}

#[test]
fn german_by_hand() {
    // Ω = 1: A_v Ω_c² / ((1 + Ω_r²)(1 + Ω_c²))
    let (oc2, or2) = (0.8246f64 * 0.8246, 0.0206f64 * 0.0206);
    let low = 4.032e-7 * oc2 / ((1.0 + or2) * (1.0 + oc2));
    let high = 1.080e-6 * oc2 / ((1.0 + or2) * (1.0 + oc2));
    assert!(rel(German::Low.psd(1.0), low) < 1e-14);
    assert!(rel(German::High.psd(1.0), high) < 1e-14);
    assert!(rel(German::Low.psd(1.0), 1.63126e-7) < 1e-5);
}

#[test]
fn tabulated_is_log_log_linear() {
    let t = Tabulated::new(&[(0.1, 1e-4), (1.0, 1e-7), (10.0, 1e-11)]).unwrap();
    assert!(rel(t.psd(1.0), 1e-7) < 1e-12);
    // halfway in log between 0.1 and 1: slope −3 → 1e-4 · 10^{-1.5}
    assert!(rel(t.psd(10f64.powf(-0.5)), 1e-4 * 10f64.powf(-1.5)) < 1e-12);
    // extrapolation with the end slope (−4)
    assert!(rel(t.psd(100.0), 1e-15) < 1e-10);
    assert!(Tabulated::new(&[(1.0, 1.0)]).is_err());
    assert!(Tabulated::new(&[(1.0, 1.0), (0.5, 1.0)]).is_err());
    assert!(Tabulated::new(&[(1.0, 1.0), (2.0, -1.0)]).is_err());
    assert!(Tabulated::new(&[(1.0, 1.0), (2.0, f64::NAN)]).is_err());
}

/// Each FRA grade remembers which it is, and grades outside 1–6 are refused by name.
#[test]
fn fra_grade_round_trips() {
    for g in 1..=6u8 {
        let s = Fra::new(g).unwrap();
        assert_eq!(s.grade(), g);
        assert!(s.name().contains(&g.to_string()), "{}", s.name());
    }
    for g in [0u8, 7, 255] {
        assert!(Fra::new(g).is_err(), "grade {g}");
    }
}
