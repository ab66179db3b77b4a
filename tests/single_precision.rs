//! Single precision's infinite track (issue #26): within its tolerance of c64 or refused by
//! name (`railvib::periodic::single`), and not a blanket refusal.
use railvib::periodic::single::REFINED_TOLERANCE;
use railvib::scalar::to_f64;
use railvib::track::{RailElement, RailModel, Track, TrackParams};
use railvib::{c32, c64, Error, Field};
use std::f64::consts::PI;

/// c32 against c64, relative to the larger driving-point receptance: the tolerance the property
/// `drawn_props::every_rail_model_against_fem` states for c32 where the waves decay fast enough
/// (its floor, `CLAMPED_CHAIN.c32`); what the route of `periodic::single` leaves is the f32
/// rounding of the track's data and of accurate matrices, measured 2.9e-4 at worst over the
/// ±90 % grid.
const C32_TOLERANCE: f64 = 5e-3;

/// Driving-point and transfer receptances between 0.3 l and 1.7 l, as c64.
fn receptances<A: Field>(p: &TrackParams, f: f64) -> railvib::Result<[c64; 3]> {
    let t = Track::<A>::new(p)?;
    let ch = t.solve(2.0 * PI * f)?;
    let l = p.sleeper_spacing;
    let a = ch.prepare(&t.rail_point(0.3 * l));
    let b = ch.prepare(&t.rail_point(1.7 * l));
    let c = |z: A| c64::new(to_f64::<A>(z.re()), to_f64::<A>(z.im()));
    Ok([
        c(ch.receptance(&a, &a)),
        c(ch.receptance(&a, &b)),
        c(ch.receptance(&b, &b)),
    ])
}

/// c32's error against c64 (relative to the larger driving point), or `None` where c32 refuses
/// by [`Error::Precision`] naming c32; any other error fails the test.
fn c32_error(p: &TrackParams, f: f64) -> Option<f64> {
    let r64 = receptances::<c64>(p, f).unwrap();
    match receptances::<c32>(p, f) {
        Ok(r32) => {
            let scale = r64[0].norm().max(r64[2].norm());
            Some(
                (0..3)
                    .map(|k| (r32[k] - r64[k]).norm() / scale)
                    .fold(0.0, f64::max),
            )
        }
        Err(Error::Precision { scalar, bound, .. }) => {
            assert_eq!(scalar, "c32");
            assert!(bound > 0.0);
            None
        }
        Err(e) => panic!("{f} Hz: {e}, {p:?}"),
    }
}

fn scaled(fs: f64, fe: f64, fk: f64, fm: f64, ne: usize, model: RailModel) -> TrackParams {
    let d = TrackParams::default();
    TrackParams {
        sleeper_spacing: d.sleeper_spacing * fs,
        rail_bending_stiffness: d.rail_bending_stiffness * fe,
        railpad_stiffness: d.railpad_stiffness * fk,
        ballast_stiffness: d.ballast_stiffness * fk,
        subgrade_stiffness: d.subgrade_stiffness * fk,
        rail_mass_per_length: d.rail_mass_per_length * fm,
        elements_per_span: ne.max(1),
        rail_element: if ne == 0 {
            RailElement::Exact
        } else {
            RailElement::Finite
        },
        rail_model: model,
        ..d
    }
}

/// The ±90 % corner where c32's wave split alone was 3.0 off (300 Hz, 0.054 m spans of four
/// elements, supports and rail mass ×0.1): the split's P_a is still wrong (by more than 1e-2
/// against c64's: the case is a bad one), and the answer is within tolerance or refused by
/// name, never wrong.
#[test]
fn a_bad_corner_is_refused_or_right() {
    let p = scaled(0.1, 1.0, 0.1, 0.1, 4, RailModel::EulerBernoulli);
    let w = 2.0 * PI * 300.0;
    let pa32 = Track::<c32>::new(&p)
        .unwrap()
        .cell()
        .waves(w as f32)
        .unwrap()
        .pa()
        .clone();
    let pa64 = Track::<c64>::new(&p)
        .unwrap()
        .cell()
        .waves(w)
        .unwrap()
        .pa()
        .clone();
    let (mut num, mut den) = (0.0f64, 0.0f64);
    for (a, b) in pa32.iter().zip(pa64.iter()) {
        num += (c64::new(a.re as f64, a.im as f64) - b).norm_sqr();
        den += b.norm_sqr();
    }
    let split = (num / den).sqrt();
    assert!(
        split > 1e-2,
        "c32's own split is {split:e} from c64's: not a bad case"
    );
    if let Some(e) = c32_error(&p, 300.0) {
        assert!(e < C32_TOLERANCE, "accepted and {e:e} off");
    }
}

/// The ±50 % case reported 6.5e-3 off (spacing ×0.5, supports ×0.5, EI ×1.5, four elements,
/// 1 Hz): within the tolerance now, and not refused.
#[test]
fn the_reported_half_envelope_case_is_within_tolerance() {
    let p = scaled(0.5, 1.5, 0.5, 1.0, 4, RailModel::EulerBernoulli);
    let e = c32_error(&p, 1.0).expect("refused");
    assert!(e < C32_TOLERANCE, "{e:e}");
}

/// Frequencies log-spaced over 0.5–3000 Hz.
fn band(k: usize) -> impl Iterator<Item = f64> {
    (0..k).map(move |i| 0.5 * (6000.0f64).powf(i as f64 / (k - 1) as f64))
}

/// The paper's track (one element, and 2–4 elements, and the exact span; the three rail
/// models) at 60 frequencies over 0.5–3000 Hz: every case accepted (measured: all 900), each
/// within [`C32_TOLERANCE`] of c64.
#[test]
fn the_paper_track_is_accepted() {
    for model in [
        RailModel::EulerBernoulli,
        RailModel::Rayleigh,
        RailModel::Timoshenko,
    ] {
        for ne in 0..5 {
            let p = scaled(1.0, 1.0, 1.0, 1.0, ne, model);
            for f in band(60) {
                let e = c32_error(&p, f).unwrap_or_else(|| panic!("refused at {f} Hz, {p:?}"));
                assert!(e < C32_TOLERANCE, "{e:e} at {f} Hz, {p:?}");
            }
        }
    }
}

/// Over a grid of the ±50 % envelope (spacing, EI, supports, rail mass each ×0.5, 1, 1.5;
/// 1–4 elements and the exact span; Euler–Bernoulli and Timoshenko; 12 frequencies over
/// 0.5–3000 Hz: 9720 cases) the check is no blanket refusal: measured, none refused; the floor
/// asserted, 99 %, leaves room for a case at a clamped-span resonance that a change of
/// LAPACK's rounding could tip over the bound. Every accepted case within [`C32_TOLERANCE`].
#[test]
fn the_half_envelope_is_accepted() {
    let (mut n, mut accepted) = (0usize, 0usize);
    for fs in [0.5, 1.0, 1.5] {
        for fe in [0.5, 1.0, 1.5] {
            for fk in [0.5, 1.0, 1.5] {
                for fm in [0.5, 1.0, 1.5] {
                    for ne in 0..5 {
                        for model in [RailModel::EulerBernoulli, RailModel::Timoshenko] {
                            let p = scaled(fs, fe, fk, fm, ne, model);
                            for f in band(12) {
                                n += 1;
                                if let Some(e) = c32_error(&p, f) {
                                    accepted += 1;
                                    assert!(e < C32_TOLERANCE, "{e:e} at {f} Hz, {p:?}");
                                }
                            }
                        }
                    }
                }
            }
        }
    }
    assert_eq!(n, 9720);
    if std::env::var_os("RAILVIB_MARGINS").is_some() {
        eprintln!("half envelope: {accepted} of {n} accepted");
    }
    assert!(
        accepted as f64 >= 0.99 * n as f64,
        "{accepted} of {n} accepted (bound {REFINED_TOLERANCE:e})"
    );
}
