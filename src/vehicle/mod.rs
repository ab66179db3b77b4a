//! The 10-dof vertical vehicle of the paper's Section 5.1 (eq. 17) and the linearised Hertz
//! contact spring of Section 2.
//!
//! Dofs (eq. 18a, with the typo θ_c2 read as θ_t2):
//! ```text
//!   u_v = (u_c, θ_c, u_t1, θ_t1, u_t2, θ_t2, u_w1, u_w2, u_w3, u_w4)
//! ```
//! Displacements are upward, pitch angles positive nose-up: a point at distance `s` ahead of a
//! body's centre moves by `u + s θ`. Bogie 1 is at `s = +l_c` (leading), bogie 2 at `−l_c`;
//! wheelset 1 leads (`+l_t` on bogie 1), then 2 (`−l_t` on bogie 1), 3 and 4 on bogie 2. The
//! secondary suspension (k_c, c_c) is one spring–damper per bogie, the primary (k_t, c_t) one per
//! wheelset, as the 2-D model uses Table 1 (per bogie / per wheelset). Then
//! ```text
//!   (K_v + iω C_v − ω² M_v) u_v = f_v,    f_v = (0, 0, 0, 0, 0, 0, f_1, f_2, f_3, f_4)   (eqs 17, 18b)
//! ```
//! with `f_i` the wheel–rail force on wheelset `i` (upward, compression positive).
//!
//! The contact spring of one wheelset on the pair of rails is `k_h = 3 P_0^{1/3} / G` with
//! `P_0 = (M_c + 2 M_t + 4 M_w) g / 8` the static load of one wheel on one rail (docs/conventions.md:
//! √(k_h/M_w)/2π ≈ 201 Hz, the paper's check).
//!
//! # Vehicles as data
//! [`LinearVehicle`] is any linear vertical vehicle: symmetric `M`, `C`, `K` of any size, its
//! wheel contacts (the dof each contact spring acts on, where the wheel is, which rail), its
//! named outputs and its static wheel loads, validated once (module [`linear`]:
//! [`LinearVehicle::new`]). [`layouts`] builds the paper's vehicle, a two-axle wagon, a vehicle
//! on three-axle bogies and trains from parameters; `spec` reads one from TOML (features
//! `serde`, `study`). Its first path is the rigid track with `W` lagged coherent inputs
//! ([`LinearVehicle::rigid_track_transfer`], [`LinearVehicle::rigid_track_psd`]):
//! ```text
//!   (K + iω C − ω² M + E K_h Eᵀ) u = E K_h r,   r_j = r(t − d_j / V)
//! ```
//! Its second path is every track in the frequency domain,
//! [`crate::coupled::VehicleTrackModel`]: `W` contacts at any positions on the symplectic
//! track, a pattern of spans, the FEM track or the rigid track (its `G = 0` case), coupled by
//! `(G + H_cc + K_h⁻¹) f = r`, and PEM with the `W` lags. The 10-dof [`Vehicle`] below is what
//! [`crate::coupled::CoupledModel`], the quadrature and the time domain still use.
//!
//! With the default parameters and the wheelsets held fixed, the body's undamped bounce and
//! pitch frequencies are 0.929 Hz and 1.020 Hz (the test `body_modes`; by hand, neglecting the
//! bogie masses, 0.935 Hz and 1.028 Hz).

pub mod layouts;
pub mod linear;
pub mod rigid;
#[cfg(feature = "serde")]
pub mod spec;

pub use linear::{
    psd_tolerance, BodyEnds, Combination, Contact, LinearVehicle, Output, OutputKind, Quantity,
    Rail, StaticLoads, RIGID_TRANSLATION_TOL, SYMMETRY_TOL,
};
pub use rigid::RigidTransfer;

use crate::error::{positive, Error, Result};
use crate::scalar::{re, Field};
use ndarray::Array2;

/// Defaults of the paper's Table 1 (SI units).
pub mod defaults {
    /// Car-body mass `M_c`, kg.
    pub const CAR_BODY_MASS: f64 = 34.0e3;
    /// Car-body pitch moment of inertia `J_c`, kg·m² (Table 1 prints m⁴).
    pub const CAR_BODY_PITCH_INERTIA: f64 = 2.277e6;
    /// Bogie mass `M_t`, kg.
    pub const BOGIE_MASS: f64 = 3000.0;
    /// Bogie pitch moment of inertia `J_t`, kg·m² (Table 1 prints m⁴).
    pub const BOGIE_PITCH_INERTIA: f64 = 2710.0;
    /// Wheelset mass `M_w`, kg.
    pub const WHEELSET_MASS: f64 = 1400.0;
    /// Secondary suspension stiffness per bogie `k_c`, N/m.
    pub const SECONDARY_STIFFNESS: f64 = 800.0e3;
    /// Secondary suspension damping per bogie `c_c`, N·s/m.
    pub const SECONDARY_DAMPING: f64 = 160.0e3;
    /// Primary suspension stiffness per wheelset `k_t`, N/m.
    pub const PRIMARY_STIFFNESS: f64 = 1100.0e3;
    /// Primary suspension damping per wheelset `c_t`, N·s/m (Table 1 prints N·s).
    pub const PRIMARY_DAMPING: f64 = 12.0e3;
    /// Half the bogie-centre spacing `l_c`, m.
    pub const HALF_BOGIE_SPACING: f64 = 9.0;
    /// Half the wheelbase of a bogie `l_t`, m.
    pub const HALF_WHEELBASE: f64 = 1.2;
    /// Wheel–rail contact constant `G`, m/N^{2/3}.
    pub const CONTACT_CONSTANT: f64 = 5.135e-8;
    /// Acceleration of gravity `g`, m/s² (for the static wheel load).
    pub const GRAVITY: f64 = 9.81;
}

/// Vehicle parameters (the paper's Table 1), SI units.
///
/// | field | symbol | unit | default | source |
/// |---|---|---|---|---|
/// | `car_body_mass` | M_c | kg | 34e3 | Table 1 |
/// | `car_body_pitch_inertia` | J_c | kg·m² | 2.277e6 | Table 1 |
/// | `bogie_mass` | M_t | kg | 3000 | Table 1 |
/// | `bogie_pitch_inertia` | J_t | kg·m² | 2710 | Table 1 |
/// | `wheelset_mass` | M_w | kg | 1400 | Table 1 |
/// | `secondary_stiffness` | k_c | N/m per bogie | 800e3 | Table 1 |
/// | `secondary_damping` | c_c | N·s/m per bogie | 160e3 | Table 1 |
/// | `primary_stiffness` | k_t | N/m per wheelset | 1100e3 | Table 1 |
/// | `primary_damping` | c_t | N·s/m per wheelset | 12e3 | Table 1 |
/// | `half_bogie_spacing` | l_c | m | 9 | Table 1 |
/// | `half_wheelbase` | l_t | m | 1.2 | Table 1 |
/// | `contact_constant` | G | m/N^{2/3} | 5.135e-8 | Table 1 |
/// | `gravity` | g | m/s² | 9.81 | standard |
///
/// Masses, inertias, stiffnesses, lengths and `G`, `g` must be finite and > 0; dampings finite
/// and ≥ 0; `l_c > l_t` so that the two bogies' wheelsets do not overlap; the vehicle's length
/// `2 (l_c + l_t)` and the contact stiffness `k_h` must be finite (and `k_h` > 0).
///
/// ```
/// use railvib::vehicle::{defaults, VehicleParams};
/// assert_eq!(VehicleParams::default().car_body_mass, defaults::CAR_BODY_MASS);
/// ```
///
/// With the `serde` feature it (de)serialises with every field optional (absent fields take the
/// defaults above) and unknown fields refused: the `[vehicle]` section of a scenario file.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize),
    serde(default, deny_unknown_fields)
)]
pub struct VehicleParams {
    /// Car-body mass `M_c`, kg.
    pub car_body_mass: f64,
    /// Car-body pitch inertia `J_c`, kg·m².
    pub car_body_pitch_inertia: f64,
    /// Bogie mass `M_t`, kg.
    pub bogie_mass: f64,
    /// Bogie pitch inertia `J_t`, kg·m².
    pub bogie_pitch_inertia: f64,
    /// Wheelset mass `M_w`, kg.
    pub wheelset_mass: f64,
    /// Secondary stiffness per bogie `k_c`, N/m.
    pub secondary_stiffness: f64,
    /// Secondary damping per bogie `c_c`, N·s/m.
    pub secondary_damping: f64,
    /// Primary stiffness per wheelset `k_t`, N/m.
    pub primary_stiffness: f64,
    /// Primary damping per wheelset `c_t`, N·s/m.
    pub primary_damping: f64,
    /// Half bogie spacing `l_c`, m.
    pub half_bogie_spacing: f64,
    /// Half wheelbase `l_t`, m.
    pub half_wheelbase: f64,
    /// Contact constant `G`, m/N^{2/3}.
    pub contact_constant: f64,
    /// Gravity `g`, m/s².
    pub gravity: f64,
}

impl Default for VehicleParams {
    fn default() -> Self {
        use defaults::*;
        Self {
            car_body_mass: CAR_BODY_MASS,
            car_body_pitch_inertia: CAR_BODY_PITCH_INERTIA,
            bogie_mass: BOGIE_MASS,
            bogie_pitch_inertia: BOGIE_PITCH_INERTIA,
            wheelset_mass: WHEELSET_MASS,
            secondary_stiffness: SECONDARY_STIFFNESS,
            secondary_damping: SECONDARY_DAMPING,
            primary_stiffness: PRIMARY_STIFFNESS,
            primary_damping: PRIMARY_DAMPING,
            half_bogie_spacing: HALF_BOGIE_SPACING,
            half_wheelbase: HALF_WHEELBASE,
            contact_constant: CONTACT_CONSTANT,
            gravity: GRAVITY,
        }
    }
}

impl VehicleParams {
    /// The field named `name` (its key in a scenario's `[vehicle]` section), or `None` for
    /// no such field: what a sweep's fast validation writes an axis's value into.
    #[cfg(feature = "study")]
    pub(crate) fn field_mut(&mut self, name: &str) -> Option<&mut f64> {
        Some(match name {
            "car_body_mass" => &mut self.car_body_mass,
            "car_body_pitch_inertia" => &mut self.car_body_pitch_inertia,
            "bogie_mass" => &mut self.bogie_mass,
            "bogie_pitch_inertia" => &mut self.bogie_pitch_inertia,
            "wheelset_mass" => &mut self.wheelset_mass,
            "secondary_stiffness" => &mut self.secondary_stiffness,
            "secondary_damping" => &mut self.secondary_damping,
            "primary_stiffness" => &mut self.primary_stiffness,
            "primary_damping" => &mut self.primary_damping,
            "half_bogie_spacing" => &mut self.half_bogie_spacing,
            "half_wheelbase" => &mut self.half_wheelbase,
            "contact_constant" => &mut self.contact_constant,
            "gravity" => &mut self.gravity,
            _ => return None,
        })
    }

    /// The fields, each with its key (as [`field_mut`](Self::field_mut) names them).
    #[cfg(feature = "study")]
    pub(crate) fn fields(&self) -> [(&'static str, f64); 13] {
        [
            ("car_body_mass", self.car_body_mass),
            ("car_body_pitch_inertia", self.car_body_pitch_inertia),
            ("bogie_mass", self.bogie_mass),
            ("bogie_pitch_inertia", self.bogie_pitch_inertia),
            ("wheelset_mass", self.wheelset_mass),
            ("secondary_stiffness", self.secondary_stiffness),
            ("secondary_damping", self.secondary_damping),
            ("primary_stiffness", self.primary_stiffness),
            ("primary_damping", self.primary_damping),
            ("half_bogie_spacing", self.half_bogie_spacing),
            ("half_wheelbase", self.half_wheelbase),
            ("contact_constant", self.contact_constant),
            ("gravity", self.gravity),
        ]
    }

    /// Checks every parameter.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] naming the first bad field.
    pub fn validate(&self) -> Result<()> {
        positive("car_body_mass", self.car_body_mass)?;
        positive("car_body_pitch_inertia", self.car_body_pitch_inertia)?;
        positive("bogie_mass", self.bogie_mass)?;
        positive("bogie_pitch_inertia", self.bogie_pitch_inertia)?;
        positive("wheelset_mass", self.wheelset_mass)?;
        positive("secondary_stiffness", self.secondary_stiffness)?;
        crate::error::non_negative("secondary_damping", self.secondary_damping)?;
        positive("primary_stiffness", self.primary_stiffness)?;
        crate::error::non_negative("primary_damping", self.primary_damping)?;
        positive("half_bogie_spacing", self.half_bogie_spacing)?;
        positive("half_wheelbase", self.half_wheelbase)?;
        positive("contact_constant", self.contact_constant)?;
        positive("gravity", self.gravity)?;
        if self.half_bogie_spacing <= self.half_wheelbase {
            return Err(Error::InvalidParameter {
                name: "half_bogie_spacing",
                value: self.half_bogie_spacing,
                allowed:
                    "greater than half_wheelbase (wheelsets of the two bogies must not coincide)",
            });
        }
        if !(2.0 * (self.half_bogie_spacing + self.half_wheelbase)).is_finite() {
            return Err(Error::InvalidParameter {
                name: "half_bogie_spacing",
                value: self.half_bogie_spacing,
                allowed: "such that the vehicle's length 2 (l_c + l_t) is finite",
            });
        }
        if !self.static_wheel_load().is_finite() {
            let d = Self::default();
            let (name, value) = crate::coupled::digits::furthest(&[
                ("car_body_mass", self.car_body_mass, d.car_body_mass),
                ("bogie_mass", self.bogie_mass, d.bogie_mass),
                ("wheelset_mass", self.wheelset_mass, d.wheelset_mass),
                ("gravity", self.gravity, d.gravity),
            ]);
            return Err(Error::InvalidParameter {
                name,
                value,
                allowed: "such that the static wheel load P0 = (M_c + 2 M_t + 4 M_w) g / 8 is finite (of the masses and gravity, the one furthest in decades from its default is named)",
            });
        }
        let kh = self.contact_stiffness();
        if !(kh.is_finite() && kh > 0.0) {
            return Err(Error::InvalidParameter {
                name: "contact_constant",
                value: self.contact_constant,
                allowed: "such that k_h = 3 P0^(1/3) / G is finite and > 0, P0 = (M_c + 2 M_t + 4 M_w) g / 8",
            });
        }
        Ok(())
    }

    /// Static load of one wheel on one rail, `P_0 = (M_c + 2M_t + 4M_w) g / 8`, N.
    pub fn static_wheel_load(&self) -> f64 {
        (self.car_body_mass + 2.0 * self.bogie_mass + 4.0 * self.wheelset_mass) * self.gravity / 8.0
    }

    /// Linearised Hertz spring of one wheelset on the pair of rails, `k_h = 3 P_0^{1/3}/G`, N/m.
    pub fn contact_stiffness(&self) -> f64 {
        3.0 * self.static_wheel_load().cbrt() / self.contact_constant
    }

    /// Distances of wheelsets 1–4 behind wheelset 1, m: `(0, 2l_t, 2l_c, 2l_c + 2l_t)` (eq. 8).
    pub fn wheel_distances(&self) -> [f64; 4] {
        let (lt, lc) = (self.half_wheelbase, self.half_bogie_spacing);
        [0.0, 2.0 * lt, 2.0 * lc, 2.0 * lc + 2.0 * lt]
    }
}

/// Index of the first wheelset dof in `u_v`.
pub const WHEEL_DOF0: usize = 6;
/// Number of vehicle dofs.
pub const VEHICLE_DOFS: usize = 10;

/// The validated vehicle with its 10×10 matrices `M_v`, `C_v`, `K_v` (eq. 17).
#[derive(Debug, Clone)]
pub struct Vehicle {
    params: VehicleParams,
    m: Array2<f64>,
    c: Array2<f64>,
    k: Array2<f64>,
    kh: f64,
}

impl Vehicle {
    /// Builds the vehicle.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] for any parameter out of range (see [`VehicleParams`]).
    ///
    /// ```
    /// use railvib::vehicle::{Vehicle, VehicleParams};
    /// let v = Vehicle::new(&VehicleParams::default()).unwrap();
    /// let f = (v.contact_stiffness() / 1400.0).sqrt() / (2.0 * std::f64::consts::PI);
    /// assert!((f - 201.0).abs() < 1.0);
    /// ```
    pub fn new(params: &VehicleParams) -> Result<Self> {
        params.validate()?;
        let p = params;
        let n = VEHICLE_DOFS;
        let mut m = Array2::zeros((n, n));
        for (i, v) in [
            p.car_body_mass,
            p.car_body_pitch_inertia,
            p.bogie_mass,
            p.bogie_pitch_inertia,
            p.bogie_mass,
            p.bogie_pitch_inertia,
            p.wheelset_mass,
            p.wheelset_mass,
            p.wheelset_mass,
            p.wheelset_mass,
        ]
        .iter()
        .enumerate()
        {
            m[[i, i]] = *v;
        }
        let mut k = Array2::zeros((n, n));
        let mut c = Array2::zeros((n, n));
        let mut spring = |a: &[(usize, f64)], kk: f64, cc: f64| {
            for &(i, ai) in a {
                for &(j, aj) in a {
                    k[[i, j]] += kk * ai * aj;
                    c[[i, j]] += cc * ai * aj;
                }
            }
        };
        let (lc, lt) = (p.half_bogie_spacing, p.half_wheelbase);
        for (b, s) in [(0usize, lc), (1, -lc)] {
            let (ut, tt) = (2 + 2 * b, 3 + 2 * b);
            // secondary: δ = u_tb − u_c − s θ_c
            spring(
                &[(ut, 1.0), (0, -1.0), (1, -s)],
                p.secondary_stiffness,
                p.secondary_damping,
            );
            for (w, sw) in [(0usize, lt), (1, -lt)] {
                let uw = WHEEL_DOF0 + 2 * b + w;
                // primary: δ = u_w − u_tb − s_w θ_tb
                spring(
                    &[(uw, 1.0), (ut, -1.0), (tt, -sw)],
                    p.primary_stiffness,
                    p.primary_damping,
                );
            }
        }
        Ok(Self {
            params: *p,
            m,
            c,
            k,
            kh: p.contact_stiffness(),
        })
    }

    /// The parameters.
    pub fn params(&self) -> &VehicleParams {
        &self.params
    }
    /// Mass matrix `M_v`.
    pub fn mass(&self) -> &Array2<f64> {
        &self.m
    }
    /// Damping matrix `C_v`.
    pub fn damping(&self) -> &Array2<f64> {
        &self.c
    }
    /// Stiffness matrix `K_v`.
    pub fn stiffness(&self) -> &Array2<f64> {
        &self.k
    }
    /// Contact stiffness `k_h` of one wheelset, N/m.
    pub fn contact_stiffness(&self) -> f64 {
        self.kh
    }

    /// `K_v^d = K_v + iω C_v − ω² M_v` (eq. 17).
    pub fn dynamic_stiffness<A: Field>(&self, omega: f64) -> Array2<A> {
        let w2 = omega * omega;
        Array2::from_shape_fn(self.k.dim(), |(i, j)| {
            A::complex(
                re::<A>(self.k[[i, j]] - w2 * self.m[[i, j]]),
                re::<A>(omega * self.c[[i, j]]),
            )
        })
    }
}
