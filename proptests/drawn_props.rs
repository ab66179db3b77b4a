//! Properties that draw the newer parts (issue 26): viscous damping, every rail model and the
//! exact span over the ±90 % envelope, patterns with overrides, shifted profile samples, σ by
//! quadrature and the time domain's steady state — each against something that does not call
//! the code it checks.

use crate::clamped::{Damp, Finite, Rail, Span};
use crate::for_both;
use crate::strategies::*;
use proptest::prelude::*;
use railvib::periodic::FiniteChain;
use railvib::scalar::{re, to_f64};
use railvib::track::fem::FemTrack;
use railvib::track::pattern::{PatternSpec, SleeperOverride};
use railvib::track::{Damping, RailElement, RailModel, Track, TrackParams};
use railvib::Field;
use std::f64::consts::PI;

// Tolerances of this file, (c64, c32), each with its reason.
/// The periodic track against the independent clamped chain (its own elements and band
/// elimination): the ends' reflections (below [`DECAY`]) and the rounding of the two solves,
/// relative to the point receptance. c64: as `track_props::FINITE_CHAIN` (measured 1.3e-10
/// there for the hysteretic track); c32: single precision's ε grown by the condensation.
const CLAMPED_CHAIN: Tol = Tol {
    c64: 1e-9,
    c32: 5e-3,
};
/// What the slowest wave must decay by over the chain's half before it reaches an end and back.
const DECAY: Tol = Tol {
    c64: 1e-10,
    c32: 1e-5,
};
/// Viscous against hysteretic at `ω = ω_ref`: the same factor `cos ν + i sin ν` built two
/// ways (`e^{iν}` and `cos ν + i (ω/ω_ref) sin ν`, equal to an ulp or two), then the same
/// solve: a few ulps of the factor amplified by the solve's conditioning.
const AT_REFERENCE: Tol = Tol {
    c64: 1e-11,
    c32: 1e-3,
};
/// The pattern by cyclic reduction against the clamped chain of the same pattern, relative to
/// the point receptance: as `tests/pattern_track.rs` (measured there 5.4e-13 in c64 and
/// 2.4e-5 in c32 on a fixed 4-span pattern).
const PATTERN: Tol = Tol {
    c64: 1e-9,
    c32: 2e-4,
};
/// Reciprocity over the ±90 % envelope and every rail model, before the conditioning model
/// `100 ε |μ_min|⁻²` of `robust_props::numerical_envelope` (forming S puts `e^{±kl}` of the most
/// evanescent wave in one matrix) is added: as `track_props::RECIPROCITY`.
const WIDE_RECIPROCITY: Tol = Tol {
    c64: 1e-8,
    c32: 2e-2,
};
/// The ceiling of that conditioning model, as `robust_props::CEILING` (c64); c32: the
/// tolerance c32 keeps elsewhere near band edges (`track_props::PAIRING`).
const WIDE_CEILING: Tol = Tol {
    c64: 1e-4,
    c32: 3e-2,
};

/// Prints `name` and the ratio of an error to its tolerance when `RAILVIB_MARGINS` is set (how
/// the margins quoted in this file's comments are measured: run with `--nocapture`).
pub(crate) fn note(name: &str, ratio: f64) {
    if std::env::var_os("RAILVIB_MARGINS").is_some() {
        eprintln!("MARGIN {name} {ratio:e}");
    }
}

/// `100 ε_A |μ_min|⁻²` clamped to `[base, ceiling]`: the error model of the transfer matrix's
/// most evanescent wave (see [`WIDE_RECIPROCITY`]).
fn conditioning<A: Field>(mu_min: f64, base: f64) -> f64 {
    (100.0 * railvib::scalar::eps::<A>() / (mu_min * mu_min)).clamp(base, WIDE_CEILING.of::<A>())
}

/// The rail and the one span of a uniform track, as the oracle takes them.
fn oracle_of(p: &TrackParams) -> (Rail, Span) {
    (
        Rail {
            mass: p.rail_mass_per_length,
            ei: p.rail_bending_stiffness,
        },
        Span {
            length: p.sleeper_spacing,
            pad: p.railpad_stiffness,
            ballast: p.ballast_stiffness,
            subgrade: p.subgrade_stiffness,
            sleeper: p.sleeper_mass,
            ballast_mass: p.ballast_mass,
        },
    )
}

/// Cells on each side of the load for the slowest of the `|μ|` to decay by `decay` there and
/// back (at least 10, and 6 more).
fn half_length(mu_max: f64, decay: f64) -> i64 {
    ((decay.ln() / mu_max.ln()) / 2.0).ceil().max(10.0) as i64 + 6
}

/// Viscous damping (`damping = "viscous"`, random `damping_reference_hz` 1–1000 Hz): the
/// symplectic track's receptance between two random points against the independent clamped
/// chain of `tests/common/clamped.rs` with the viscous factor `cos ν + iω sin ν / ω_ref` written
/// there from the definition, for random tracks (±90 %, Euler–Bernoulli, 1–3 elements) and
/// frequencies 0.5–2000 Hz. Tolerance [`CLAMPED_CHAIN`], relative to the point receptance.
fn viscous_against_clamped_chain<A: Field>(
    p: TrackParams,
    ne: usize,
    nu: f64,
    f_ref: f64,
    f: f64,
    x1: f64,
    x2: f64,
) -> Result<(), TestCaseError> {
    let p = TrackParams {
        elements_per_span: ne,
        loss_angle: nu,
        damping: Damping::Viscous,
        damping_reference_hz: f_ref,
        ..p
    };
    let t = Track::<A>::new(&p).unwrap();
    let omega = 2.0 * PI * f;
    let ch = t.solve(omega).unwrap();
    let mu_max = ch
        .waves()
        .unwrap()
        .mu()
        .iter()
        .map(|z| to_f64::<A>(z.abs()))
        .fold(0.0, f64::max);
    let half = half_length(mu_max, DECAY.of::<A>());
    prop_assume!(
        half < 3000,
        "|mu| = {}: the chain would be too long",
        mu_max
    );
    let l = p.sleeper_spacing;
    let (pa, pb) = (t.rail_point(x1 * l), t.rail_point(x2 * l));
    let gi = c64_of(ch.receptance(&ch.prepare(&pa), &ch.prepare(&pb)));
    let scale = c64_of(ch.receptance(&ch.prepare(&pa), &ch.prepare(&pa))).norm();
    let (rail, span) = oracle_of(&p);
    let fin = Finite::new(
        rail,
        &[span],
        ne,
        2 * half as usize,
        Damp::Viscous(nu, 2.0 * PI * f_ref),
        omega,
    );
    let x0 = half as f64 * l;
    let gf = fin.transfer(x0 + x1 * l, x0 + x2 * l);
    let e = (gi - gf).norm() / scale;
    note(
        &format!("viscous_chain_{}", railvib::scalar::eps::<A>()),
        e / CLAMPED_CHAIN.of::<A>(),
    );
    prop_assert!(
        e < CLAMPED_CHAIN.of::<A>(),
        "infinite {gi} vs clamped {gf} ({e:e}) at {f} Hz, f_ref {f_ref}, nu {nu}, {half} cells"
    );
    Ok(())
}
for_both!(24, viscous_against_clamped_chain, (p in track_params_wide(), ne in 1usize..4, nu in 0.05..0.5f64, f_ref in freq_hz(1.0, 1000.0), f in freq_hz(0.5, 2000.0), x1 in -2.0..2.0f64, x2 in -2.0..2.0f64));

/// Viscous equals hysteretic at `ω = ω_ref`: for random tracks (±50 %, every rail model,
/// finite elements and the exact span), loss angles and reference frequencies, the two
/// damping models' receptances between two random points at `f = damping_reference_hz`
/// agree to [`AT_REFERENCE`] relative to the point receptance; and half a decade away they
/// differ (by more than 1e-3 relative, the factor's imaginary part being 3× or ⅓ of
/// `sin ν`), so that the first check cannot pass on a viscous model that ignores `ω`.
fn viscous_equals_hysteretic_at_reference<A: Field>(
    p: TrackParams,
    ne: usize,
    exact: bool,
    nu: f64,
    f_ref: f64,
    x1: f64,
    x2: f64,
) -> Result<(), TestCaseError> {
    let p = with_element(p.with_loss_angle(nu), ne, exact);
    let hyst = TrackParams {
        damping: Damping::Hysteretic,
        ..p
    };
    let visc = TrackParams {
        damping: Damping::Viscous,
        damping_reference_hz: f_ref,
        ..p
    };
    let l = p.sleeper_spacing;
    let g = |q: &TrackParams, f: f64| -> Result<(railvib::c64, f64), TestCaseError> {
        let t = Track::<A>::new(q).unwrap();
        let ch = crate::track_props::or_justified_refusal::<A, _>(t.solve(2.0 * PI * f), q, f)?;
        let (a, b) = (
            ch.prepare(&t.rail_point(x1 * l)),
            ch.prepare(&t.rail_point(x2 * l)),
        );
        Ok((
            c64_of(ch.receptance(&a, &b)),
            c64_of(ch.receptance(&a, &a)).norm(),
        ))
    };
    let ((gh, scale), (gv, _)) = (g(&hyst, f_ref)?, g(&visc, f_ref)?);
    let e = (gh - gv).norm() / scale;
    note(
        &format!("at_reference_{}", railvib::scalar::eps::<A>()),
        e / AT_REFERENCE.of::<A>(),
    );
    prop_assert!(
        e < AT_REFERENCE.of::<A>(),
        "hysteretic {gh} vs viscous {gv} ({e:e}) at f_ref = {f_ref} Hz"
    );
    let off = f_ref * 3.0;
    let ((gh, scale), (gv, _)) = (g(&hyst, off)?, g(&visc, off)?);
    prop_assert!(
        (gh - gv).norm() > 1e-3 * scale,
        "viscous equals hysteretic away from f_ref ({gh} at {off} Hz)"
    );
    Ok(())
}
for_both!(48, viscous_equals_hysteretic_at_reference, (p in track_params(), ne in 1usize..5, exact in proptest::bool::weighted(0.25), nu in 0.05..0.5f64, f_ref in freq_hz(1.0, 900.0), x1 in -2.0..2.0f64, x2 in -2.0..2.0f64));

/// Every rail model over the ±90 % envelope: Table 2's values and κGA, ρI each in ×[0.1, 1.9],
/// Euler–Bernoulli, Rayleigh or Timoshenko, 1–4 finite elements per span or (a quarter of the
/// cases) the exact span.
fn wide_any_rail() -> impl Strategy<Value = TrackParams> {
    (
        track_params_wide(),
        railvib::strategies::rail_model(),
        proptest::array::uniform2(0.1..1.9f64),
        proptest::bool::weighted(0.25),
    )
        .prop_map(|(p, model, g, exact)| {
            let p = TrackParams {
                rail_model: model,
                rail_shear_stiffness: p.rail_shear_stiffness * g[0],
                rail_rotary_inertia: p.rail_rotary_inertia * g[1],
                ..p
            };
            with_element(p, p.elements_per_span, exact)
        })
}

/// The rail at the sleeper `k` (the left face of cell `k`): the point both the infinite chain
/// and a finite chain of exact spans take.
fn sleeper_point<A: Field>(t: &Track<A>, k: i64) -> railvib::periodic::ChainPoint<A> {
    let mut v = ndarray::Array1::<A::Real>::zeros(t.cell().dofs());
    v[0] = re::<A>(1.0);
    t.cell().point(k, v.view())
}

/// Every rail model and element over the ±90 % envelope ([`wide_any_rail`], c64 and c32), ν in
/// [0.05, 0.5], 0.5–3000 Hz: the symplectic track's receptance between two random points
/// equals the FEM track's (`FemTrack`, the clamped finite track of the same cells, long enough
/// for the slowest wave to decay by [`DECAY`], solved in c64 whatever the scalar type); for the
/// exact span, which the FEM track does not take, the finite chain of the exact cells (c64)
/// between two random sleepers. And reciprocity
/// G(a, b) = G(b, a) at the two points. Tolerances: [`CLAMPED_CHAIN`] and
/// [`WIDE_RECIPROCITY`], each raised to the conditioning model [`conditioning`].
///
/// c32: within that tolerance, or refused by its a-posteriori check (`Error::Precision`,
/// `railvib::periodic::single`; `track_props::or_justified_refusal`). Before that check c32 was
/// drawn over ±50 % only: over a 46 080-case grid of the ±90 % envelope its route taken wholly
/// in single precision was beyond 5e-3 of c64 in 3577 cases, up to 3.0. With the route of
/// `periodic::single` (condensation and Newton-refined P in double precision) the same grid
/// has 2 cases refused (3 kHz, 1.03 m exact spans, EI ×0.1: one by that check, one by the wave
/// split's own refusal), none beyond 5e-3, the worst accepted 2.0e-5; the tolerances are
/// c32's as before.
fn every_rail_model_against_fem<A: Field>(
    p: TrackParams,
    nu: f64,
    f: f64,
    x1: f64,
    x2: f64,
) -> Result<(), TestCaseError> {
    let p = p.with_loss_angle(nu);
    let t = Track::<A>::new(&p).unwrap();
    let omega = 2.0 * PI * f;
    let ch = crate::track_props::or_justified_refusal::<A, _>(t.solve(omega), &p, f)?;
    let mu: Vec<f64> = ch
        .waves()
        .unwrap()
        .mu()
        .iter()
        .map(|z| to_f64::<A>(z.abs()))
        .collect();
    let mu_max = mu.iter().copied().fold(0.0, f64::max);
    let mu_min = mu.iter().copied().fold(1.0, f64::min);
    let half = half_length(mu_max, DECAY.of::<A>());
    prop_assume!(
        half < 3000,
        "|mu| = {}: the chain would be too long",
        mu_max
    );
    let l = p.sleeper_spacing;
    let exact = p.rail_element == RailElement::Exact;
    let (pa, pb) = if exact {
        let (k1, k2) = ((x1.round()) as i64, (x2.round()) as i64);
        (sleeper_point(&t, k1), sleeper_point(&t, k2))
    } else {
        (t.rail_point(x1 * l), t.rail_point(x2 * l))
    };
    let (a, b) = (ch.prepare(&pa), ch.prepare(&pb));
    let (gab, gba) = (c64_of(ch.receptance(&a, &b)), c64_of(ch.receptance(&b, &a)));
    let scale = c64_of(ch.receptance(&a, &a))
        .norm()
        .max(c64_of(ch.receptance(&b, &b)).norm());
    let rec = conditioning::<A>(mu_min, WIDE_RECIPROCITY.of::<A>());
    note(
        &format!("rail_reciprocity_{}", railvib::scalar::eps::<A>()),
        (gab - gba).norm() / scale / rec,
    );
    prop_assert!(
        (gab - gba).norm() < rec * scale,
        "reciprocity: {gab} vs {gba} at {f} Hz, |mu_min| {mu_min:e}, {p:?}"
    );
    let gf = if exact {
        let t64 = Track::<railvib::c64>::new(&p).unwrap();
        let fin = FiniteChain::new(t64.cell().clone(), -half, (2 * half) as usize).unwrap();
        let s = fin.solve(omega).unwrap();
        let (k1, k2) = ((x1.round()) as i64, (x2.round()) as i64);
        s.receptance(&sleeper_point(&t64, k1), &sleeper_point(&t64, k2))
            .unwrap()
    } else {
        // the reference in double precision whatever A: what is compared is A's symplectic
        // path, not single precision's banded LU of a long chain
        let t64 = Track::<railvib::c64>::new(&p).unwrap();
        let fem = FemTrack::new(&t64, &[x1 * l, x2 * l], half as f64 * l).unwrap();
        fem.receptance_matrix(omega).unwrap()[[0, 1]]
    };
    let tl = conditioning::<A>(mu_min, CLAMPED_CHAIN.of::<A>());
    let e = (gab - gf).norm() / scale;
    note(
        &format!(
            "rail_fem_{}_{:?}",
            railvib::scalar::eps::<A>(),
            p.rail_element
        ),
        e / tl,
    );
    prop_assert!(
        e < tl,
        "infinite {gab} vs finite {gf} ({e:e}) at {f} Hz, |mu_min| {mu_min:e}, {p:?}"
    );
    Ok(())
}
mod every_rail_model_against_fem {
    use super::*;
    proptest! {
        #![proptest_config(ProptestConfig {
            cases: 64,
            rng_seed: proptest::test_runner::RngSeed::Fixed(0x05A1_171B),
            ..ProptestConfig::default()
        })]
        #[test]
        fn c64(p in wide_any_rail(), nu in 0.05..0.5f64, f in freq_hz(0.5, 3000.0), x1 in -3.0..3.0f64, x2 in -3.0..3.0f64) {
            super::every_rail_model_against_fem::<railvib::c64>(p, nu, f, x1, x2)?;
        }
        #[test]
        fn c32(p in wide_any_rail(), nu in 0.05..0.5f64, f in freq_hz(0.5, 3000.0), x1 in -3.0..3.0f64, x2 in -3.0..3.0f64) {
            super::every_rail_model_against_fem::<railvib::c32>(p, nu, f, x1, x2)?;
        }
    }
}

/// A random small pattern: 2–5 spans on a random track (±50 %, Euler–Bernoulli, 1–2
/// elements), each sleeper's five keys overridden or not at random (each override ×[0.1, 2]
/// of the track's value), and in half the cases random span lengths ×[0.7, 1.3].
fn small_pattern() -> impl Strategy<Value = (TrackParams, PatternSpec)> {
    let sleeper = proptest::option::weighted(0.5, proptest::array::uniform5(0.1..2.0f64));
    let keys = proptest::array::uniform5(proptest::bool::weighted(0.5));
    (
        track_params(),
        1usize..3,
        2usize..6,
        proptest::collection::vec((sleeper, keys), 5),
        proptest::option::of(proptest::collection::vec(0.7..1.3f64, 5)),
    )
        .prop_map(|(p, ne, n, over, lengths)| {
            let p = TrackParams {
                rail_model: RailModel::EulerBernoulli,
                elements_per_span: ne,
                ..p
            };
            let sleepers = over
                .iter()
                .take(n)
                .enumerate()
                .filter_map(|(k, (o, keys))| {
                    o.map(|g| {
                        let pick = |i: usize, v: f64| keys[i].then_some(v * g[i]);
                        SleeperOverride {
                            span: k + 1,
                            railpad_stiffness: pick(0, p.railpad_stiffness),
                            ballast_stiffness: pick(1, p.ballast_stiffness),
                            subgrade_stiffness: pick(2, p.subgrade_stiffness),
                            sleeper_mass: pick(3, p.sleeper_mass),
                            ballast_mass: pick(4, p.ballast_mass),
                        }
                    })
                })
                .collect();
            let span_lengths = lengths
                .map(|v| v.iter().take(n).map(|g| g * p.sleeper_spacing).collect())
                .unwrap_or_default();
            (
                p,
                PatternSpec {
                    spans: n,
                    span_lengths,
                    sleepers,
                },
            )
        })
}

/// Patterns with overrides ([`small_pattern`]): the receptance between two random points of
/// the pattern, by cyclic reduction (`Pattern::cell`, `solve_by_reduction`), against the clamped
/// finite chain of the same pattern assembled in `tests/common/clamped.rs` from the spec's
/// numbers (the overrides applied here, not by `PatternSpec::build`), ν in [0.05, 0.5], 1–1000 Hz. The chain is lengthened until two lengths (N and
/// 3N/2 patterns) agree to a hundredth of [`PATTERN`], so that its ends are out of the
/// comparison. Tolerance [`PATTERN`] relative to the point receptance.
fn pattern_against_clamped_chain<A: Field>(
    pattern: (TrackParams, PatternSpec),
    nu: f64,
    f: f64,
    x1: f64,
    x2: f64,
) -> Result<(), TestCaseError> {
    let (base, spec) = pattern;
    let base = base.with_loss_angle(nu);
    let pat = spec.build(&base).unwrap();
    let cell = pat.cell::<A>().unwrap();
    let omega = 2.0 * PI * f;
    let ch = cell.solve_by_reduction(re::<A>(omega)).unwrap();
    let len = pat.length();
    let (xa, xb) = (x1 * len, x2 * len);
    let (a, b) = (
        ch.prepare(&pat.rail_point(&cell, xa)),
        ch.prepare(&pat.rail_point(&cell, xb)),
    );
    let g = c64_of(ch.receptance(&a, &b));
    let scale = c64_of(ch.receptance(&a, &a)).norm();
    // the oracle's spans from the spec itself, not from the pattern built of it
    let (rail, plain) = oracle_of(&base);
    let spans: Vec<Span> = (0..spec.spans)
        .map(|k| {
            let mut s = Span {
                length: spec.span_lengths.get(k).copied().unwrap_or(plain.length),
                ..plain
            };
            for o in spec.sleepers.iter().filter(|o| o.span == k + 1) {
                s.pad = o.railpad_stiffness.unwrap_or(s.pad);
                s.ballast = o.ballast_stiffness.unwrap_or(s.ballast);
                s.subgrade = o.subgrade_stiffness.unwrap_or(s.subgrade);
                s.sleeper = o.sleeper_mass.unwrap_or(s.sleeper);
                s.ballast_mass = o.ballast_mass.unwrap_or(s.ballast_mass);
            }
            s
        })
        .collect();
    let ne = base.elements_per_span;
    let oracle = |half: usize| {
        let fin = Finite::new(rail, &spans, ne, 2 * half, Damp::Hysteretic(nu), omega);
        let x0 = half as f64 * len;
        fin.transfer(x0 + xa, x0 + xb)
    };
    let tl = PATTERN.of::<A>();
    let mut half = 20usize;
    let gf = loop {
        let (g1, g2) = (oracle(half), oracle(half * 3 / 2));
        if (g1 - g2).norm() < 0.01 * tl * scale {
            break g2;
        }
        half *= 2;
        prop_assume!(half <= 640, "the clamped chain does not converge");
    };
    let e = (g - gf).norm() / scale;
    note(&format!("pattern_{}", railvib::scalar::eps::<A>()), e / tl);
    prop_assert!(
        e < tl,
        "pattern {g} vs clamped {gf} ({e:e}) at {f} Hz, {spec:?}"
    );
    Ok(())
}
for_both!(24, pattern_against_clamped_chain, (pattern in small_pattern(), nu in 0.05..0.5f64, f in freq_hz(1.0, 1000.0), x1 in -1.0..2.0f64, x2 in -1.0..2.0f64));

/// The spectra of the shifted-sample property: the built-in ones.
fn any_spectrum() -> impl Strategy<Value = Box<dyn railvib::irregularity::IrregularitySpectrum>> {
    railvib::strategies::spectrum()
}

/// Shifted profile samples (`profile::sample_shifted`): for random spectra, lengths (N = 64–512
/// points), bands, seeds and shifts d (any real, several periods either way), the sample shifted
/// by d equals the unshifted sample (`profile::sample`) evaluated at x − d, periodically. The
/// unshifted sample is evaluated between its points by its own trigonometric interpolant,
/// computed here by a direct DFT of its N values (exact: the sample's lines are all below
/// N/2). And a shift by a whole number m of spacings is the sample's values rotated by m.
/// Tolerance, f64 only (profiles are f64): 1e-12 of the largest |z| — rounding of an FFT and of
/// a DFT sum of N ≤ 512 terms, each ~ε of the amplitude, and the phases' rounding
/// `ε Ω_max |d|` with |d| up to 4 L; measured worst 1.9e-14.
#[allow(clippy::too_many_arguments)]
fn shifted_sample_is_the_sample_at_x_minus_d(
    spectrum: &dyn railvib::irregularity::IrregularitySpectrum,
    n: usize,
    dx: f64,
    lo: f64,
    hi: f64,
    seed: u64,
    d: f64,
    m: i64,
) -> Result<(), TestCaseError> {
    use railvib::profile::{sample, sample_shifted, ProfileSpec};
    let length = n as f64 * dx;
    let spec = ProfileSpec {
        length,
        spacing: dx,
        wavelength_min: 2.0 * dx + lo * (length - 2.0 * dx),
        wavelength_max: length * hi,
    };
    prop_assume!(spec.wavelength_max > spec.wavelength_min);
    let z0 = sample(spectrum, &spec, seed, 3).unwrap().z;
    let dm = m as f64 * dx;
    let shifted = sample_shifted(spectrum, &spec, seed, 3, &[d * length, dm]).unwrap();
    let zmax = z0.iter().map(|z| z.abs()).fold(0.0, f64::max);
    prop_assume!(zmax > 0.0);
    let nn = z0.len();
    prop_assert_eq!(nn, n);
    // the DFT Z_k = Σ_n z_n e^{−2πi k n / N}, and z(x) = Σ_k (2/N) Re(Z_k e^{i k ΔΩ x})
    // over 1 ≤ k < N/2 (the sample has no mean and no Nyquist line)
    let dom = 2.0 * PI / length;
    let big_z: Vec<railvib::c64> = (0..nn.div_ceil(2))
        .map(|k| {
            z0.iter()
                .enumerate()
                .map(|(j, &z)| {
                    railvib::c64::from_polar(z, -2.0 * PI * ((k * j) % nn) as f64 / nn as f64)
                })
                .sum()
        })
        .collect();
    let at = |x: f64| -> f64 {
        (1..nn.div_ceil(2))
            .map(|k| {
                let ph = (k as f64 * dom * x).rem_euclid(2.0 * PI);
                2.0 / nn as f64 * (big_z[k] * railvib::c64::from_polar(1.0, ph)).re
            })
            .sum()
    };
    let tl = 1e-12 * zmax;
    for j in 0..nn {
        let x = j as f64 * dx;
        let want = at(x - d * length);
        let e = (shifted[0][j] - want).abs();
        note("shift", e / tl);
        prop_assert!(e < tl, "point {j}: {} vs {want} ({e:e})", shifted[0][j]);
        let rot = z0[(j as i64 - m).rem_euclid(nn as i64) as usize];
        let e = (shifted[1][j] - rot).abs();
        prop_assert!(e < tl, "whole shift {m} at {j}: {} vs {rot}", shifted[1][j]);
    }
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig {
        cases: 48,
        rng_seed: proptest::test_runner::RngSeed::Fixed(0x05A1_171B),
        ..ProptestConfig::default()
    })]

    /// See [`shifted_sample_is_the_sample_at_x_minus_d`].
    #[test]
    fn shifted_profile_samples(
        spectrum in any_spectrum(),
        n in 64usize..512,
        dx in 0.01..0.5f64,
        lo in 0.0..0.2f64,
        hi in 0.3..1.0f64,
        seed in any::<u64>(),
        d in -4.0..4.0f64,
        m in -600i64..600,
    ) {
        shifted_sample_is_the_sample_at_x_minus_d(spectrum.as_ref(), n, dx, lo, hi, seed, d, m)?;
    }
}

/// σ by quadrature (`coupled::filon::variances`, lag-separated PEM by Filon's rule) against the
/// trapezoid of the PEM PSDs (`coupled::sweep::psds`, the sum `|Σ_j H_j e^{−iωt_j}|² S̃`) on
/// the converged grid of `stats::converged_grid` at density 2, for random vehicles (±50 %),
/// tracks (±50 %, every rail model), speeds 20–300 km/h and one narrow band [f₀, 1.4 f₀],
/// f₀ in 2–60 Hz, for the car body's acceleration, bogie 1's and wheel 1's force. c64 only: the
/// quadrature works in f64 whatever the model's scalar. Tolerance 1e-4 relative in σ: the
/// converged grid's documented accuracy at density 0.5, which density 2 (4× finer, error
/// ∝ h²) improves about 16-fold; the quadrature's own tolerance is 1e-6.
fn sigma_by_quadrature_is_the_converged_trapezoid(
    p: TrackParams,
    v: railvib::vehicle::VehicleParams,
    kmh: f64,
    f0: f64,
) -> Result<(), TestCaseError> {
    use railvib::coupled::filon::{self, BandVariance};
    use railvib::coupled::{CoupledModel, Response};
    let model = CoupledModel::<railvib::c64>::new(&v, &p, 0.27 * p.sleeper_spacing).unwrap();
    let sp = railvib::irregularity::PaperComposite::new();
    let speed = kmh / 3.6;
    let f1 = 1.4 * f0;
    let responses = [
        Response::CAR_BODY_ACCELERATION,
        Response::BOGIE1_ACCELERATION,
        Response::WheelForce(0),
    ];
    let bands: Vec<BandVariance> = responses
        .iter()
        .map(|&r| BandVariance::new(r, f0, f1))
        .collect();
    let q = filon::variances(&model, &sp, speed, &bands, 0.5, false).unwrap();
    prop_assert!(q.converged);
    let d = 2.0 * (v.half_bogie_spacing + v.half_wheelbase);
    let breaks = railvib::stats::breakpoints_hz(&sp, speed);
    let grid = railvib::stats::converged_grid(f0, f1, speed / d, &breaks, 2.0);
    let sweep =
        railvib::coupled::sweep::psds(&model, &sp, speed, &grid, &responses, false, &|_, _| {})
            .unwrap();
    for (k, psd) in sweep.psds.iter().enumerate() {
        let (sq, st) = (q.values[k].sqrt(), psd.variance().sqrt());
        let e = (sq - st).abs() / st;
        note("sigma", e / 1e-4);
        prop_assert!(
            e < 1e-4,
            "{:?}: Filon {sq:e} vs trapezoid {st:e} ({e:e}) on {} points, {kmh} km/h, {f0} Hz",
            responses[k],
            grid.len()
        );
    }
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig {
        cases: 12,
        rng_seed: proptest::test_runner::RngSeed::Fixed(0x05A1_171B),
        ..ProptestConfig::default()
    })]

    /// See [`sigma_by_quadrature_is_the_converged_trapezoid`].
    #[test]
    fn sigma_by_quadrature(
        p in track_params(),
        v in railvib::strategies::vehicle_params(),
        kmh in 20.0..300.0f64,
        f0 in freq_hz(2.0, 60.0),
    ) {
        sigma_by_quadrature_is_the_converged_trapezoid(p, v, kmh, f0)?;
    }
}

/// The time domain's harmonic steady state is the frequency-domain transfer: for random
/// vehicles (±50 %), tracks (±50 %, Euler–Bernoulli, viscous damping with ν in [0.1, 0.5] and
/// a random reference frequency), wheel offsets, driven wheelsets and frequencies 3–80 Hz, the
/// fixed-contact Newmark recurrence (`time::FixedContact`, 16 steps a period, 30 m margins)
/// driven by `r_j(t_n) = sin ω t_n` settles to the FEM track's transfer
/// (`TrackModel::Fem { margin: 30 }`, the same finite track) at the warped frequency
/// `ω̃ = (2/h) tan(ωh/2)` (`time::newmark_frequency`), accelerations scaled by `ω̃²`: the
/// car-body and bogie-1 accelerations and the four wheelset forces. f64 only (the time domain
/// is). Tolerance 1e-6 relative, per output, as `tests/discretisation.rs` on the paper's case:
/// what the transient leaves after the settling time and the least-squares fit over whole
/// periods leave; measured worst 7.8e-9 over these cases.
fn steady_state_is_the_transfer(
    p: TrackParams,
    v: railvib::vehicle::VehicleParams,
    nu: f64,
    f_ref: f64,
    off: f64,
    j: usize,
    f: f64,
) -> Result<(), TestCaseError> {
    use railvib::coupled::{CoupledModel, TrackModel};
    use railvib::time::{newmark_frequency, FixedContact};
    let track = TrackParams {
        rail_model: RailModel::EulerBernoulli,
        loss_angle: nu,
        damping: Damping::Viscous,
        damping_reference_hz: f_ref,
        ..p
    };
    let off = off * track.sleeper_spacing;
    let model = CoupledModel::<railvib::c64>::new(&v, &track, off)
        .unwrap()
        .with_track_model(TrackModel::Fem { margin: 30.0 })
        .unwrap();
    let w = 2.0 * PI * f;
    let h = 1.0 / (f * 16.0);
    let sys = FixedContact::new(&v, &track, off, 30.0, 100.0 / 3.6, h).unwrap();
    // whole periods of settling (30 periods and 20 s) and of the fit (20 s, at least 20 periods)
    let settle = ((30.0 + 20.0 * f).ceil() as usize) * 16;
    let steps = settle + ((20.0 * f.max(1.0)).ceil() as usize) * 16;
    let hist = crate::harmonic::drive(&sys, w, j, steps, settle);
    let wt = newmark_frequency(w, h);
    let hf = model.transfer(wt).unwrap().h;
    let want = [
        -wt * wt * hf[[0, j]],
        -wt * wt * hf[[2, j]],
        hf[[FixedContact::force_row(0), j]],
        hf[[FixedContact::force_row(1), j]],
        hf[[FixedContact::force_row(2), j]],
        hf[[FixedContact::force_row(3), j]],
    ];
    for (k, wk) in want.iter().enumerate() {
        let series: Vec<(f64, f64)> = hist.iter().map(|(t, y)| (*t, y[k])).collect();
        let got = crate::harmonic::amplitude(&series, w);
        let e = wk * railvib::c64::new(0.0, -1.0);
        let rel = (got - e).norm() / e.norm();
        note("time", rel / 1e-6);
        prop_assert!(
            rel < 1e-6,
            "{f} Hz, wheel {j}, output {k}: {got} vs {e} ({rel:e})"
        );
    }
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig {
        cases: 4,
        rng_seed: proptest::test_runner::RngSeed::Fixed(0x05A1_171B),
        ..ProptestConfig::default()
    })]

    /// See [`steady_state_is_the_transfer`].
    #[test]
    fn time_domain_steady_state(
        p in track_params(),
        v in railvib::strategies::vehicle_params(),
        nu in 0.1..0.5f64,
        f_ref in freq_hz(5.0, 200.0),
        off in 0.0..1.0f64,
        j in 0usize..4,
        f in freq_hz(3.0, 80.0),
    ) {
        steady_state_is_the_transfer(p, v, nu, f_ref, off, j, f)?;
    }
}
