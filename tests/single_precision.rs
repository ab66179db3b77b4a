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

/// The ±90 % corner where c32's wave split, computed in single precision, was 3.0 off in the
/// receptance and its `P_a` more than 1e-2 off (300 Hz, 0.054 m spans of four elements,
/// supports and rail mass ×0.1): the split `waves` returns is now double precision's rounded
/// ([`SPLIT_ROUNDING`] of c64's), and the receptance within tolerance or refused by name.
#[test]
fn a_bad_corner_is_refused_or_right() {
    let p = scaled(0.1, 1.0, 0.1, 0.1, 4, RailModel::EulerBernoulli);
    let w = 2.0 * PI * 300.0;
    // c64 at the frequency c32 is given (rounded to f32): what is left is the rounding
    let w32 = Track::<c32>::new(&p)
        .unwrap()
        .cell()
        .waves(w as f32)
        .unwrap();
    let w64 = Track::<c64>::new(&p)
        .unwrap()
        .cell()
        .waves(w as f32 as f64)
        .unwrap();
    for (a, b) in [(w32.pa(), w64.pa()), (w32.pb(), w64.pb())] {
        let e = relative(a, b);
        assert!(e < SPLIT_ROUNDING, "c32's split is {e:e} from c64's");
    }
    let e = relative(
        &w32.mu().clone().insert_axis(ndarray::Axis(0)),
        &w64.mu().clone().insert_axis(ndarray::Axis(0)),
    );
    assert!(e < SPLIT_ROUNDING, "c32's μ are {e:e} from c64's");
    if let Some(e) = c32_error(&p, 300.0) {
        assert!(e < C32_TOLERANCE, "accepted and {e:e} off");
    }
}

/// A split of double precision rounded to f32: each entry within ε = 6e-8 of its own size, so
/// within 6e-8 in the Frobenius norm relative to the whole; 1e-6 leaves a factor 16.
const SPLIT_ROUNDING: f64 = 1e-6;

/// `‖a − b‖_F / ‖b‖_F` of a c32 matrix against a c64 one.
fn relative(a: &ndarray::Array2<c32>, b: &ndarray::Array2<c64>) -> f64 {
    let (mut num, mut den) = (0.0f64, 0.0f64);
    for (a, b) in a.iter().zip(b.iter()) {
        num += (c64::new(a.re as f64, a.im as f64) - b).norm_sqr();
        den += b.norm_sqr();
    }
    (num / den).sqrt()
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

/// A track of [`scaled`] with loss angle `nu` (Euler–Bernoulli: the two-dof kernel's cells).
fn kernel_track(fs: f64, fe: f64, fk: f64, fm: f64, ne: usize, nu: f64) -> TrackParams {
    TrackParams {
        loss_angle: nu,
        ..scaled(fs, fe, fk, fm, ne, RailModel::EulerBernoulli)
    }
}

/// The coupled model's transfer in c32 against c64 on the same track, each row relative to
/// its c64 norm (the largest), or `None` where c32 refuses by [`Error::Precision`] naming
/// c32; the c32 model's plan must be the two-dof kernel.
fn coupled_c32_error(p: &TrackParams, f: f64) -> Option<f64> {
    use railvib::coupled::{CoupledModel, Solver};
    let v = railvib::vehicle::VehicleParams::default();
    let off = 0.5 * p.sleeper_spacing;
    let m64 = CoupledModel::<c64>::new(&v, p, off).unwrap();
    let m32 = CoupledModel::<c32>::new(&v, p, off).unwrap();
    assert!(
        matches!(m32.plan().solver(), Solver::TwoDofKernel),
        "{:?}",
        m32.plan()
    );
    let w = 2.0 * PI * f;
    let t64 = m64.transfer(w).unwrap();
    match m32.transfer(w) {
        Ok(t32) => Some(row_error(&t32.h, &t64.h)),
        Err(Error::Precision { scalar, bound, .. }) => {
            assert_eq!(scalar, "c32");
            assert!(bound > 0.0);
            None
        }
        Err(e) => panic!("{f} Hz: {e}, {p:?}"),
    }
}

/// The coupled model on the two-dof kernel at the ±90 % corner where c32 was worst (supports
/// ×0.1, rail mass ×1.45, 0.054 m spans of four elements, ν = 0.05, 208 Hz): measured 4.7 off c64 (rows
/// relative to their c64 norm) when the kernel condensed the cell's `f32` `K` and `M`; now
/// from the track's `f64` data, within [`C32_TOLERANCE`] or refused by name.
#[test]
fn the_kernel_bad_corner_is_right_or_refused() {
    let p = kernel_track(0.1, 1.0, 0.1, 1.45, 4, 0.05);
    let f = 3000f64.powf(10.0 / 15.0);
    if let Some(e) = coupled_c32_error(&p, f) {
        assert!(e < C32_TOLERANCE, "accepted and {e:e} off at {f} Hz");
    }
}

/// The paper's coupled model (one element per span and 2–4, the exact span) at 60
/// frequencies over 0.5–3000 Hz on the kernel: every case accepted, each within
/// [`C32_TOLERANCE`] of c64 (measured: at most 3.1e-6 over the ±90 % grid).
#[test]
fn the_paper_coupled_model_is_accepted_on_the_kernel() {
    for ne in 0..5 {
        let p = kernel_track(1.0, 1.0, 1.0, 1.0, ne, TrackParams::default().loss_angle);
        for f in band(60) {
            let e = coupled_c32_error(&p, f).unwrap_or_else(|| panic!("refused at {f} Hz"));
            assert!(e < C32_TOLERANCE, "{e:e} at {f} Hz, {ne} elements");
        }
    }
}

/// A pattern's contact receptance by cyclic reduction in c32 against c64, relative to the
/// largest c64 driving point, or `None` where c32 refuses by [`Error::Precision`].
fn pattern_c32_error(p: &TrackParams, f: f64) -> Option<f64> {
    use railvib::coupled::{PatternRail, RailReceptance, Solver};
    use railvib::track::pattern::Pattern;
    let pat = Pattern::uniform(p, 3).unwrap();
    let l = pat.length();
    let x = [0.1 * l, 0.37 * l, 0.71 * l, 1.3 * l];
    let w = 2.0 * PI * f;
    let g64 = PatternRail::<c64>::new(&pat, &x)
        .unwrap()
        .contact_receptance(w)
        .unwrap();
    match PatternRail::<c32>::new(&pat, &x)
        .unwrap()
        .contact_receptance(w)
    {
        Ok(g32) => {
            assert!(
                matches!(g32.solver, Solver::CyclicReduction),
                "{:?}",
                g32.solver
            );
            let scale = (0..4).map(|i| g64.g[i][i].norm()).fold(0.0, f64::max);
            let e = g32
                .g
                .iter()
                .flatten()
                .zip(g64.g.iter().flatten())
                .map(|(z, r)| (c64::new(z.re as f64, z.im as f64) - r).norm() / scale)
                .fold(0.0, f64::max);
            Some(e)
        }
        Err(Error::Precision { scalar, bound, .. }) => {
            assert_eq!(scalar, "c32");
            assert!(bound > 0.0);
            None
        }
        Err(e) => panic!("{f} Hz: {e}, {p:?}"),
    }
}

/// A pattern (three equal spans) at the ±90 % corner where c32's cyclic reduction was worst
/// (spacing and supports ×0.1, rail mass ×1.9, three elements, ν = 0.05, 355 Hz): measured
/// 14.1 off c64 when the reduction ran in single precision on the `f32` data; now within
/// [`C32_TOLERANCE`] or refused by name.
#[test]
fn the_pattern_bad_corner_is_right_or_refused() {
    let p = kernel_track(0.1, 1.0, 0.1, 1.9, 3, 0.05);
    let f = 3000f64.powf(11.0 / 15.0);
    if let Some(e) = pattern_c32_error(&p, f) {
        assert!(e < C32_TOLERANCE, "accepted and {e:e} off at {f} Hz");
    }
}

/// Patterns over a coarse grid of the ±90 % envelope (spacing, EI, supports, rail mass ×0.1,
/// 1, 1.9; 1–4 elements; ν 0.05 and 0.2; 6 frequencies over 0.5–3000 Hz: 3888 cases): none
/// refused (measured), the floor asserted 99 % (as for the track), every accepted case within
/// [`C32_TOLERANCE`] (measured at most 5.7e-5 over the finer grid of the CHANGELOG, of whose
/// 80 000 cases 12 211 were beyond it before).
#[test]
fn patterns_over_the_wide_envelope_are_accepted() {
    let (mut n, mut accepted) = (0usize, 0usize);
    for fs in [0.1, 1.0, 1.9] {
        for fe in [0.1, 1.0, 1.9] {
            for fk in [0.1, 1.0, 1.9] {
                for fm in [0.1, 1.0, 1.9] {
                    for ne in 1..5 {
                        for nu in [0.05, 0.2] {
                            let p = kernel_track(fs, fe, fk, fm, ne, nu);
                            for f in band(6) {
                                n += 1;
                                if let Some(e) = pattern_c32_error(&p, f) {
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
    assert_eq!(n, 3888);
    assert!(
        accepted as f64 >= 0.99 * n as f64,
        "{accepted} of {n} accepted"
    );
}

/// The largest of `h32`'s rows' distances from `h64`'s, each relative to its `c64` row's norm.
fn row_error(h32: &ndarray::Array2<c32>, h64: &ndarray::Array2<c64>) -> f64 {
    (0..h64.nrows())
        .map(|r| {
            let norm = h64.row(r).iter().map(|z| z.norm_sqr()).sum::<f64>().sqrt();
            let d = (0..h64.ncols())
                .map(|k| {
                    let z = h32[[r, k]];
                    (c64::new(z.re as f64, z.im as f64) - h64[[r, k]]).norm_sqr()
                })
                .sum::<f64>()
                .sqrt();
            if norm > 0.0 {
                d / norm
            } else {
                d
            }
        })
        .fold(0.0, f64::max)
}

/// The paper's 26×26 system in c32 at the ±90 % corners where, formed from c32's own wave
/// split, it was worst (EI ×0.1, spacing ×1.9, four elements, ν = 0.05): 1.23 off c64 at 3 kHz
/// (supports and rail mass ×1.45), 1.00 at 1032 Hz (×1.9). It is now the double-precision
/// system rounded: each row within [`SPLIT_ROUNDING`] of c64's (measured at most 6.0e-8 over
/// 80 000 cases of the envelope).
#[test]
fn the_26_dof_system_at_its_bad_corners_is_double_precision_rounded() {
    use railvib::coupled::CoupledModel;
    let v = railvib::vehicle::VehicleParams::default();
    for (fk, fm, f) in [(1.45, 1.45, 3000.0), (1.9, 1.9, 3000f64.powf(13.0 / 15.0))] {
        let p = kernel_track(1.9, 0.1, fk, fm, 4, 0.05);
        let off = 0.5 * p.sleeper_spacing;
        let w = 2.0 * PI * f;
        let t64 = CoupledModel::<c64>::new(&v, &p, off)
            .unwrap()
            .transfer_26(w)
            .unwrap();
        let t32 = CoupledModel::<c32>::new(&v, &p, off)
            .unwrap()
            .transfer_26(w)
            .unwrap();
        let e = row_error(&t32.h, &t64.h);
        assert!(e < SPLIT_ROUNDING, "{e:e} off at {f} Hz, {p:?}");
    }
}
