//! Lost digits: a vehicle or track whose fields are each in range may still be a system whose
//! solve keeps no digit (a primary damping of 1e22 N s/m beside wheelset masses of 1e3 kg, a
//! railpad of 1e30 N/m beside a rail of 1e9 N/m). [`check`] measures it once, at
//! [`PROBES`] frequencies across the band, before anything is computed:
//!
//! - the vehicle: the condition number `κ₁` (1-norm, with `|re| + |im|` for the moduli as
//!   LAPACK's condition estimates) of its dynamic stiffness
//!   `K_v^d(ω) = K_v + iωC_v − ω²M_v` (eq. 17) after the symmetric diagonal scaling
//!   `S = D^{-1/2} K_v^d D^{-1/2}`, `D = |diag K_v^d|` (so that the pitch dofs' units do not
//!   count); the solve of the coupling loses about `log₁₀ κ₁` digits;
//! - the track: the cancellation in the condensation of each sleeper's support onto the rail
//!   node above it (rail → pad → sleeper → ballast → subgrade): for each difference `a − b` it
//!   forms, `max(|a|, |b|) / |a − b|`, the factor by which the rounding error of the terms is
//!   magnified in the result.
//!
//! The measure `ρ` (the larger of the two) is refused when `ρ ε > `[`tolerance`]`::<A>()`, `ε` the
//! machine epsilon of the scalar type's real part: the bound on the relative error it leaves
//! in the responses. For `c64` (`ε` = 2.2e-16) the tolerance is 1e-6, the default
//! `sigma_tolerance` (`ρ` up to 4.5e9: the quadrature's error estimate stays the error); for
//! `c32` (`ε` = 1.2e-7) it is 1e-2, the accuracy a single-precision run has at the paper's
//! parameters anyway (`ρ` up to 8.4e4; the paper's vehicle and track measure below 1e3).
//!
//! The key named is, among the keys the measure depends on (the band's `f_min_hz` and
//! `f_max_hz` among them: the free vehicle's rigid-body modes make its dynamic stiffness
//! singular as `ω → 0`, so a band reaching below about 2e-4 Hz is refused), the one furthest
//! in decades from its default (`|log₁₀(value/default)|`; a zero damping counts as at its default): the value
//! that makes the combination impossible.

use crate::error::{Error, Result};
use crate::linalg::small::lu_solve;
use crate::scalar::{c64, eps, Field};
use crate::track::{Damping, TrackParams};
use crate::vehicle::{Vehicle, VehicleParams, VEHICLE_DOFS};

/// How many frequencies [`check`] probes, geometrically spaced over the band (both ends in).
pub const PROBES: usize = 7;

/// The largest `ρ ε` accepted for the scalar type `A` (see the [module](self) documentation):
/// 1e-6 when `ε` < 1e-10 (`c64`), else 1e-2 (`c32`).
pub fn tolerance<A: Field>() -> f64 {
    if eps::<A>() < 1e-10 {
        1e-6
    } else {
        1e-2
    }
}

/// Which measure of the [module](self) documentation found the loss.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Measure {
    /// The scaled condition number of the vehicle's dynamic stiffness.
    Vehicle,
    /// The cancellation in condensing a sleeper's support onto the rail.
    Support,
}

/// A system that has lost its digits: the measure, where, and the key to blame.
#[derive(Debug, Clone, PartialEq)]
pub struct LostDigits {
    /// `"vehicle"`, `"track"` or `"analysis"` (the band): the section of the key.
    pub section: &'static str,
    /// What was measured.
    pub kind: Measure,
    /// The key (a field of [`VehicleParams`] or [`TrackParams`], or `f_min_hz`, `f_max_hz`).
    pub key: &'static str,
    /// Its value (SI).
    pub value: f64,
    /// The measure `ρ` (dimensionless).
    pub measure: f64,
    /// The frequency where it was largest, Hz.
    pub f_hz: f64,
    /// The largest `ρ` accepted (`tolerance / ε`).
    pub limit: f64,
}

impl LostDigits {
    /// What was measured, in words (for messages).
    pub fn reason(&self) -> String {
        use crate::error::Num;
        let what = match self.kind {
            Measure::Vehicle => "the scaled condition number of the vehicle's dynamic stiffness",
            Measure::Support => "the cancellation in condensing a sleeper's support onto the rail",
        };
        let lost = if self.measure.is_finite() {
            format!(
                "about {:.0} of the solve's digits lost",
                self.measure.log10()
            )
        } else {
            "every digit lost".to_string()
        };
        format!(
            "{} is not allowed with the other keys: {what} is {:.1e} at {} Hz, above {:.1e} ({lost}); the key furthest in decades from its default is named",
            Num(self.value),
            self.measure,
            Num((self.f_hz * 1e4).round() / 1e4),
            self.limit,
        )
    }

    /// As an [`Error::InvalidParameter`] naming the key.
    pub fn into_error(self) -> Error {
        Error::InvalidParameter {
            name: self.key,
            value: self.value,
            allowed: "such that the system keeps its digits (crate::coupled::digits)",
        }
    }
}

/// The key, among `(name, value, default)`, furthest in decades from its default.
pub(crate) fn furthest(keys: &[(&'static str, f64, f64)]) -> (&'static str, f64) {
    let decades = |v: f64, d: f64| {
        if v > 0.0 && d > 0.0 {
            (v / d).log10().abs()
        } else {
            0.0
        }
    };
    let mut best = keys[0];
    for &k in keys {
        if decades(k.1, k.2) > decades(best.1, best.2) {
            best = k;
        }
    }
    (best.0, best.1)
}

/// The vehicle keys its dynamic stiffness depends on, with their defaults.
pub(crate) fn vehicle_keys(p: &VehicleParams) -> [(&'static str, f64, f64); 11] {
    let d = VehicleParams::default();
    [
        ("car_body_mass", p.car_body_mass, d.car_body_mass),
        (
            "car_body_pitch_inertia",
            p.car_body_pitch_inertia,
            d.car_body_pitch_inertia,
        ),
        ("bogie_mass", p.bogie_mass, d.bogie_mass),
        (
            "bogie_pitch_inertia",
            p.bogie_pitch_inertia,
            d.bogie_pitch_inertia,
        ),
        ("wheelset_mass", p.wheelset_mass, d.wheelset_mass),
        (
            "secondary_stiffness",
            p.secondary_stiffness,
            d.secondary_stiffness,
        ),
        (
            "secondary_damping",
            p.secondary_damping,
            d.secondary_damping,
        ),
        (
            "primary_stiffness",
            p.primary_stiffness,
            d.primary_stiffness,
        ),
        ("primary_damping", p.primary_damping, d.primary_damping),
        (
            "half_bogie_spacing",
            p.half_bogie_spacing,
            d.half_bogie_spacing,
        ),
        ("half_wheelbase", p.half_wheelbase, d.half_wheelbase),
    ]
}

/// The band's keys, with their defaults: the measures depend on the frequency too (the free
/// vehicle's rigid-body modes make its dynamic stiffness singular as `ω → 0`).
fn band_keys(f_lo_hz: f64, f_hi_hz: f64) -> [(&'static str, f64, f64); 2] {
    [
        ("f_min_hz", f_lo_hz, crate::stats::defaults::F_MIN_HZ),
        ("f_max_hz", f_hi_hz, crate::stats::defaults::F_MAX_HZ),
    ]
}

/// The section of `key`: `analysis` for the band's, else `other`.
fn section_of(key: &str, other: &'static str) -> &'static str {
    if key.starts_with("f_m") {
        "analysis"
    } else {
        other
    }
}

/// The track keys the support's condensation depends on, with their defaults.
fn track_keys(p: &TrackParams) -> [(&'static str, f64, f64); 8] {
    let d = TrackParams::default();
    [
        (
            "railpad_stiffness",
            p.railpad_stiffness,
            d.railpad_stiffness,
        ),
        (
            "ballast_stiffness",
            p.ballast_stiffness,
            d.ballast_stiffness,
        ),
        (
            "subgrade_stiffness",
            p.subgrade_stiffness,
            d.subgrade_stiffness,
        ),
        ("sleeper_mass", p.sleeper_mass, d.sleeper_mass),
        ("ballast_mass", p.ballast_mass, d.ballast_mass),
        (
            "rail_bending_stiffness",
            p.rail_bending_stiffness,
            d.rail_bending_stiffness,
        ),
        (
            "rail_mass_per_length",
            p.rail_mass_per_length,
            d.rail_mass_per_length,
        ),
        ("sleeper_spacing", p.sleeper_spacing, d.sleeper_spacing),
    ]
}

/// `max(|a|, |b|) / |a − b|`: how much a difference magnifies its terms' rounding.
fn cancellation(a: c64, b: c64) -> f64 {
    let r = (a - b).norm();
    let m = a.norm().max(b.norm());
    if m == 0.0 {
        1.0
    } else if r == 0.0 || !r.is_finite() {
        f64::INFINITY
    } else {
        m / r
    }
}

/// The scaled 1-norm condition number of the vehicle's dynamic stiffness at `omega` (rad/s);
/// infinite when it cannot be inverted.
pub fn vehicle_condition(vehicle: &Vehicle, omega: f64) -> f64 {
    const N: usize = VEHICLE_DOFS;
    let (k, c, m) = (vehicle.stiffness(), vehicle.damping(), vehicle.mass());
    let w2 = omega * omega;
    let kd = |i: usize, j: usize| c64::new(k[[i, j]] - w2 * m[[i, j]], omega * c[[i, j]]);
    // |re| + |im| (LAPACK's cabs1) for the moduli: within √2 of |z|, no hypot
    let abs1 = |z: c64| z.re.abs() + z.im.abs();
    let s: [f64; N] = std::array::from_fn(|i| abs1(kd(i, i)).sqrt());
    if s.iter().any(|&x| !(x.is_finite() && x > 0.0)) {
        return f64::INFINITY;
    }
    // [S | I], S = D^{-1/2} K_v^d D^{-1/2}, solved in place for S⁻¹ (the stack LU of the
    // coupling's own solve)
    let mut a = [[c64::new(0.0, 0.0); 2 * N]; N];
    for i in 0..N {
        for j in 0..N {
            a[i][j] = kd(i, j) / (s[i] * s[j]);
        }
        a[i][N + i] = c64::new(1.0, 0.0);
    }
    let norm1 = |a: &[[c64; 2 * N]; N], off: usize| {
        (0..N)
            .map(|j| (0..N).map(|i| abs1(a[i][off + j])).sum::<f64>())
            .fold(0.0, f64::max)
    };
    let n_s = norm1(&a, 0);
    if !lu_solve(&mut a) {
        return f64::INFINITY;
    }
    let n_inv = norm1(&a, N);
    if n_inv.is_finite() {
        n_s * n_inv
    } else {
        f64::INFINITY
    }
}

/// The largest cancellation in condensing one sleeper's support (sleeper, ballast, subgrade)
/// onto the rail node above it, at `omega` (rad/s), beside the rail's own dynamic stiffness
/// at that node (the diagonal of its elements).
pub fn support_cancellation(track: &TrackParams, omega: f64) -> f64 {
    let nu = track.loss_angle;
    let eta = match track.damping {
        Damping::Hysteretic => c64::new(nu.cos(), nu.sin()),
        Damping::Viscous => {
            let w_ref = 2.0 * std::f64::consts::PI * track.damping_reference_hz;
            c64::new(nu.cos(), omega / w_ref * nu.sin())
        }
    };
    let w2 = omega * omega;
    let (kp, kb, kf) = (
        eta * track.railpad_stiffness,
        eta * track.ballast_stiffness,
        eta * track.subgrade_stiffness,
    );
    // the rail's own diagonal at the pad's node: its cell's entry less the pad
    let (k, m) = crate::track::cell_matrices(track);
    let wb = 2 * track.elements_per_span;
    let rail = eta * (k[[wb, wb]] - track.railpad_stiffness) - w2 * m[[wb, wb]];
    let zb = kb + kf - w2 * track.ballast_mass;
    let ks = kp + kb - w2 * track.sleeper_mass;
    let rho_b = cancellation(ks, kb * kb / zb);
    let zs = ks - kb * kb / zb;
    let rho_s = cancellation(rail + kp, kp * kp / zs);
    let rho_f = cancellation(kb + kf, c64::new(w2 * track.ballast_mass, 0.0));
    rho_b.max(rho_s).max(rho_f)
}

/// The probe frequencies, Hz: [`PROBES`] geometrically spaced in `[f_lo, f_hi]`.
fn probes(f_lo: f64, f_hi: f64) -> Vec<f64> {
    crate::stats::log_grid(f_lo, f_hi, PROBES)
}

/// The worst of `measure(ω)` over the probes of `[f_lo_hz, f_hi_hz]`, and its frequency (Hz);
/// a NaN measure is the worst.
fn worst(f_lo_hz: f64, f_hi_hz: f64, measure: &dyn Fn(f64) -> f64) -> (f64, f64) {
    let tau = 2.0 * std::f64::consts::PI;
    probes(f_lo_hz, f_hi_hz)
        .into_iter()
        .map(|f| (measure(tau * f), f))
        .fold((0.0, f_lo_hz), |a, b| if b.0 <= a.0 { a } else { b })
}

/// Refuses a vehicle whose dynamic stiffness, solved in the scalar type `A`, would lose more
/// digits than `A` allows on the band `[f_lo_hz, f_hi_hz]` (see the [module](self)
/// documentation). A vehicle [`Vehicle::new`] refuses is left to it.
///
/// # Errors
/// The [`LostDigits`] found.
pub fn check_vehicle<A: Field>(
    vehicle: &VehicleParams,
    f_lo_hz: f64,
    f_hi_hz: f64,
) -> std::result::Result<(), LostDigits> {
    let limit = tolerance::<A>() / eps::<A>();
    let Ok(v) = Vehicle::new(vehicle) else {
        return Ok(());
    };
    let (rho, f) = worst(f_lo_hz, f_hi_hz, &|w| vehicle_condition(&v, w));
    if rho <= limit {
        return Ok(());
    }
    let mut keys = vehicle_keys(vehicle).to_vec();
    keys.extend(band_keys(f_lo_hz, f_hi_hz));
    let (key, value) = furthest(&keys);
    Err(LostDigits {
        section: section_of(key, "vehicle"),
        kind: Measure::Vehicle,
        key,
        value,
        measure: rho,
        f_hz: f,
        limit,
    })
}

/// As [`check_vehicle`], for the condensation of a track's sleeper support.
///
/// # Errors
/// The [`LostDigits`] found.
pub fn check_track<A: Field>(
    track: &TrackParams,
    f_lo_hz: f64,
    f_hi_hz: f64,
) -> std::result::Result<(), LostDigits> {
    let limit = tolerance::<A>() / eps::<A>();
    let (rho, f) = worst(f_lo_hz, f_hi_hz, &|w| support_cancellation(track, w));
    if rho <= limit {
        return Ok(());
    }
    let mut keys = track_keys(track).to_vec();
    keys.extend(band_keys(f_lo_hz, f_hi_hz));
    let (key, value) = furthest(&keys);
    Err(LostDigits {
        section: section_of(key, "track"),
        kind: Measure::Support,
        key,
        value,
        measure: rho,
        f_hz: f,
        limit,
    })
}

/// [`check_vehicle`], then (when given) [`check_track`].
///
/// # Errors
/// The [`LostDigits`] found (the vehicle's first).
pub fn check<A: Field>(
    vehicle: &VehicleParams,
    track: Option<&TrackParams>,
    f_lo_hz: f64,
    f_hi_hz: f64,
) -> std::result::Result<(), LostDigits> {
    check_vehicle::<A>(vehicle, f_lo_hz, f_hi_hz)?;
    match track {
        Some(t) => check_track::<A>(t, f_lo_hz, f_hi_hz),
        None => Ok(()),
    }
}

/// As [`check`], as a [`Result`] whose error is an [`Error::InvalidParameter`] naming the key.
///
/// # Errors
/// As [`check`].
pub fn check_params<A: Field>(
    vehicle: &VehicleParams,
    track: Option<&TrackParams>,
    f_lo_hz: f64,
    f_hi_hz: f64,
) -> Result<()> {
    check::<A>(vehicle, track, f_lo_hz, f_hi_hz).map_err(LostDigits::into_error)
}
