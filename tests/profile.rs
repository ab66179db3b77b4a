//! Irregularity samples against their spectrum: the exact mean square of every sample, its
//! Riemann sum bracketed by closed-form integrals, the ensemble's Welch PSD within its
//! confidence band, and reproducibility.

use railvib::irregularity::{Fra, IrregularitySpectrum, FRA_AV};
use railvib::profile::{mean_square, sample, samples, welch, ProfileSpec};

fn spec(length: f64, spacing: f64, lmin: f64, lmax: f64) -> ProfileSpec {
    ProfileSpec {
        length,
        spacing,
        wavelength_min: lmin,
        wavelength_max: lmax,
    }
}

/// `∫_a^b S dΩ` of an FRA grade in closed form: `S = k A Ω_c²/(Ω²(Ω² + Ω_c²)) = k A (1/Ω² −
/// 1/(Ω² + Ω_c²))`, so `∫ = k A [(1/a − 1/b) − (atan(b/Ω_c) − atan(a/Ω_c))/Ω_c]` (cm² → m²).
fn fra_integral(grade: u8, a: f64, b: f64) -> f64 {
    let (k, oc) = (0.25, 0.8245);
    let av = FRA_AV[(grade - 1) as usize];
    k * av * ((1.0 / a - 1.0 / b) - ((b / oc).atan() - (a / oc).atan()) / oc) * 1e-4
}

/// Over its period a sample's mean square is `Σ S(Ω_k) ΔΩ` whatever the phases (Parseval):
/// this checks the FFT's scaling and the amplitudes. 1e-12: one FFT's rounding.
#[test]
fn every_sample_has_the_band_mean_square() {
    let sp = spec(1000.0, 0.1, 1.5, 300.0);
    let fra = Fra::new(5).unwrap();
    let want = mean_square(&fra, &sp).unwrap();
    for index in 0..3 {
        let p = sample(&fra, &sp, 42, index).unwrap();
        assert_eq!(p.z.len(), 10_000);
        let got = p.z.iter().map(|z| z * z).sum::<f64>() / p.z.len() as f64;
        assert!((got - want).abs() < 1e-12 * want, "{got} vs {want}");
        let mean = p.z.iter().sum::<f64>() / p.z.len() as f64;
        assert!(mean.abs() < 1e-12 * want.sqrt(), "mean {mean}");
    }
}

/// The mean square is the midpoint rule of the spectrum's integral over the band: against the
/// closed form, its error falls at second order in ΔΩ = 2π/L (observed rate asserted ≥ 1.8 as
/// the length doubles, for three bands), and is below 1e-3 relative at L = 64 λ_max.
#[test]
fn mean_square_converges_to_the_integral_at_second_order() {
    let pi2 = 2.0 * std::f64::consts::PI;
    for (lmin, lmax) in [(1.5, 300.0), (2.0, 50.0), (1.0, 100.0)] {
        let fra = Fra::new(3).unwrap();
        let exact = fra_integral(3, pi2 / lmax, pi2 / lmin);
        let err = |length: f64| {
            let sp = spec(length, 0.25 * lmin, lmin, lmax);
            (mean_square(&fra, &sp).unwrap() - exact).abs() / exact
        };
        let (e1, e2, e3) = (err(16.0 * lmax), err(32.0 * lmax), err(64.0 * lmax));
        for (a, b) in [(e1, e2), (e2, e3)] {
            let rate = (a / b).log2();
            assert!(rate >= 1.8, "{lmin}-{lmax} m: rate {rate} ({a:e} -> {b:e})");
        }
        assert!(e3 < 1e-3, "{lmin}-{lmax} m: {e3:e}");
    }
}

/// Welch's estimate over an ensemble lies within its confidence band of the target in every
/// octave band inside the sample band (wavelengths 1.5–100 m, 0.063–4.19 rad/m: the five
/// octaves 0.125–4 rad/m): 40 samples of 4096 m, 4096-point Hann segments. The standard error
/// comes from the spread of the per-sample estimates; asserted within 4 standard errors
/// (measured ≤ 0.69), and the standard error itself below 1 % so that the check has teeth
/// (measured 0.86 % in 0.125–0.25 rad/m down to 0.25 % in 2–4 rad/m; the seed is fixed and the
/// phases are ChaCha8, so these are the same on every platform). (The window's bias does not
/// show: every band's deviation is within 0.69 of its standard error.)
#[test]
fn ensemble_welch_psd_is_within_its_confidence_band() {
    let sp = spec(4096.0, 0.25, 1.5, 100.0);
    let fra = Fra::new(5).unwrap();
    let m = 40;
    let profiles = samples(&fra, &sp, 7, m, true).unwrap();
    for (lo, hi) in [
        (0.125, 0.25),
        (0.25, 0.5),
        (0.5, 1.0),
        (1.0, 2.0),
        (2.0, 4.0),
    ] {
        let per_sample: Vec<f64> = profiles
            .iter()
            .map(|p| {
                let (om, s) = welch(&p.z, sp.spacing, 4096).unwrap();
                let (mut est, mut tgt) = (0.0, 0.0);
                for (o, v) in om.iter().zip(&s) {
                    if *o >= lo && *o < hi {
                        est += v;
                        tgt += fra.psd(*o);
                    }
                }
                est / tgt
            })
            .collect();
        let mean = per_sample.iter().sum::<f64>() / m as f64;
        let var = per_sample.iter().map(|r| (r - mean).powi(2)).sum::<f64>() / (m as f64 - 1.0);
        let se = (var / m as f64).sqrt();
        assert!(se < 0.01, "band {lo}-{hi}: standard error {se}");
        assert!(
            (mean - 1.0).abs() <= 4.0 * se,
            "band {lo}-{hi} rad/m: estimate/target {mean} ± {se}"
        );
    }
}

/// A seed and an index give the same bits, serially, in parallel and one by one; another
/// index or seed another sample.
#[test]
fn samples_are_reproducible() {
    let sp = spec(200.0, 0.05, 0.5, 100.0);
    let fra = Fra::new(4).unwrap();
    let serial = samples(&fra, &sp, 3, 4, false).unwrap();
    let parallel = samples(&fra, &sp, 3, 4, true).unwrap();
    assert_eq!(serial, parallel);
    assert_eq!(serial[2], sample(&fra, &sp, 3, 2).unwrap());
    assert_ne!(serial[0].z, serial[1].z);
    assert_ne!(serial[0].z, sample(&fra, &sp, 4, 0).unwrap().z);
}

/// Bad specs are typed errors naming the field.
#[test]
fn bad_specs_are_refused() {
    let fra = Fra::new(4).unwrap();
    for (s, name) in [
        (spec(0.0, 0.1, 1.0, 10.0), "length"),
        (spec(100.0, -0.1, 1.0, 10.0), "spacing"),
        (spec(100.0, 0.6, 1.0, 10.0), "spacing"),
        (spec(100.0, 0.1, 1.0, 0.5), "wavelength_max"),
        (spec(100.0, 0.1, 1.0, 200.0), "wavelength_max"),
        (spec(1e9, 1e-3, 1.0, 200.0), "length"),
    ] {
        match sample(&fra, &s, 1, 0) {
            Err(railvib::Error::InvalidParameter { name: n, .. }) => assert_eq!(n, name),
            other => panic!("{s:?}: {other:?}"),
        }
    }
}
