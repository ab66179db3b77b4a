//! Vehicles built from parameters, as [`LinearVehicle`] data: the paper's 10-dof vehicle
//! ([`paper`]), a two-axle wagon ([`two_axle_wagon`]), a vehicle on two three-axle bogies
//! ([`three_axle_bogies`]) and a train of vehicles in a row, optionally coupled ([`train`]).
//!
//! Every layout is assembled from spring–damper elements: an element of stiffness `k`
//! (N/m) and damping `c` (N·s/m) across the relative displacement `δ = Σ a_i u_i` adds
//! `k a aᵀ` to `K` and `c a aᵀ` to `C`. Signs and geometry as [`super::Vehicle`]: displacements
//! up, pitch nose-up, a point `s` m ahead of a body's centre moves by `z + s β`. Each layout's
//! contact springs are the linearised Hertz springs `k_h = 3 P_0^{1/3} / G` of its static load
//! per wheel on one rail, `P_0`, the weight shared equally by the wheels — exact for these
//! symmetric layouts, whose static equilibrium loads every wheelset equally (the test
//! `layouts_share_the_weight_equally`).

use super::linear::{
    BodyEnds, Combination, Contact, LinearVehicle, Output, OutputKind, Quantity, Rail, StaticLoads,
};
use super::VehicleParams;
use crate::error::{non_negative, positive, Error, Result};
use ndarray::Array2;

/// `M`, `C`, `K` under assembly.
struct Assembly {
    m: Array2<f64>,
    c: Array2<f64>,
    k: Array2<f64>,
}

impl Assembly {
    fn new(masses: &[f64]) -> Self {
        let n = masses.len();
        let mut m = Array2::zeros((n, n));
        for (i, &v) in masses.iter().enumerate() {
            m[[i, i]] = v;
        }
        Self {
            m,
            c: Array2::zeros((n, n)),
            k: Array2::zeros((n, n)),
        }
    }

    /// A spring `kk` and damper `cc` across `δ = Σ a_i u_i`.
    fn spring(&mut self, a: &[(usize, f64)], kk: f64, cc: f64) {
        for &(i, ai) in a {
            for &(j, aj) in a {
                self.k[[i, j]] += kk * ai * aj;
                self.c[[i, j]] += cc * ai * aj;
            }
        }
    }
}

/// The Hertz spring of a wheelset whose wheels each carry `p0` N on one rail, N/m.
fn hertz(p0: f64, contact_constant: f64) -> f64 {
    3.0 * p0.cbrt() / contact_constant
}

/// A car body of two dofs (bounce `z` at dof `bounce`, pitch `β` at `bounce + 1`) with its
/// ends `±half_length` m from its centre.
pub fn body_ends(bounce: usize, half_length: f64) -> BodyEnds {
    BodyEnds {
        front: vec![(bounce, 1.0), (bounce + 1, half_length)],
        rear: vec![(bounce, 1.0), (bounce + 1, -half_length)],
    }
}

/// The geometry and matrices of a car body on two bogies of `axles.len()` wheelsets each.
struct BogieLayout<'a> {
    body: (f64, f64),
    bogie: (f64, f64),
    wheelset_mass: f64,
    secondary: (f64, f64),
    primary: (f64, f64),
    half_bogie_spacing: f64,
    /// wheelset offsets ahead of their bogie's centre, m, leading first
    axles: &'a [f64],
}

impl BogieLayout<'_> {
    /// Dofs `(z_c, β_c, z_t1, β_t1, z_t2, β_t2, w_1 … w_{2a})`.
    fn assemble(&self) -> Assembly {
        let na = self.axles.len();
        let mut masses = vec![
            self.body.0,
            self.body.1,
            self.bogie.0,
            self.bogie.1,
            self.bogie.0,
            self.bogie.1,
        ];
        masses.extend(std::iter::repeat_n(self.wheelset_mass, 2 * na));
        let mut a = Assembly::new(&masses);
        let lc = self.half_bogie_spacing;
        for (b, s) in [(0usize, lc), (1, -lc)] {
            let (ut, tt) = (2 + 2 * b, 3 + 2 * b);
            // secondary: δ = u_tb − u_c − s θ_c
            a.spring(
                &[(ut, 1.0), (0, -1.0), (1, -s)],
                self.secondary.0,
                self.secondary.1,
            );
            for (w, &sw) in self.axles.iter().enumerate() {
                let uw = 6 + na * b + w;
                // primary: δ = u_w − u_tb − s_w θ_tb
                a.spring(
                    &[(uw, 1.0), (ut, -1.0), (tt, -sw)],
                    self.primary.0,
                    self.primary.1,
                );
            }
        }
        a
    }

    fn outputs(&self) -> Vec<Output> {
        let mut o = vec![
            Output::motion(
                "car-body bounce acceleration",
                vec![(0, 1.0)],
                Quantity::Acceleration,
            ),
            Output::rotation("car-body pitch acceleration", 1, Quantity::Acceleration),
            Output::motion(
                "bogie-1 bounce acceleration",
                vec![(2, 1.0)],
                Quantity::Acceleration,
            ),
            Output::motion(
                "bogie-2 bounce acceleration",
                vec![(4, 1.0)],
                Quantity::Acceleration,
            ),
        ];
        for j in 0..2 * self.axles.len() {
            o.push(Output::contact_force(
                format!("wheel-{} wheel-rail force per wheel", j + 1),
                j,
                0.5,
            ));
        }
        o
    }

    fn vertical(&self) -> Vec<f64> {
        let mut v = vec![1.0, 0.0, 1.0, 0.0, 1.0, 0.0];
        v.extend(std::iter::repeat_n(1.0, 2 * self.axles.len()));
        v
    }

    fn build(&self, distances: &[f64], kh: f64, gravity: f64) -> Result<LinearVehicle> {
        let a = self.assemble();
        let contacts = distances
            .iter()
            .enumerate()
            .map(|(j, &d)| Contact {
                dof: 6 + j,
                distance: d,
                stiffness: kh,
                rail: Rail::BothAsOne,
            })
            .collect();
        LinearVehicle::new(
            a.m,
            a.c,
            a.k,
            contacts,
            self.outputs(),
            StaticLoads::Equilibrium {
                gravity,
                vertical: self.vertical(),
            },
        )
    }
}

/// The paper's 10-dof vehicle (Table 1, eq. 17) as data: the matrices of
/// [`super::Vehicle`] (the same assembly, entry for entry), dofs in the order of eq. 18a, the
/// four contacts on the wheelsets at `(0, 2l_t, 2l_c, 2l_c + 2l_t)` behind wheelset 1, each of
/// stiffness [`VehicleParams::contact_stiffness`]; outputs: car-body bounce and pitch, bogie
/// bounce accelerations, and the per-wheel force of each wheelset; static loads from gravity.
///
/// # Errors
/// As [`VehicleParams::validate`].
///
/// ```
/// use railvib::vehicle::{layouts, Vehicle, VehicleParams};
/// let p = VehicleParams::default();
/// let v = layouts::paper(&p).unwrap();
/// assert_eq!(v.stiffness(), Vehicle::new(&p).unwrap().stiffness());
/// ```
pub fn paper(p: &VehicleParams) -> Result<LinearVehicle> {
    p.validate()?;
    let lt = p.half_wheelbase;
    BogieLayout {
        body: (p.car_body_mass, p.car_body_pitch_inertia),
        bogie: (p.bogie_mass, p.bogie_pitch_inertia),
        wheelset_mass: p.wheelset_mass,
        secondary: (p.secondary_stiffness, p.secondary_damping),
        primary: (p.primary_stiffness, p.primary_damping),
        half_bogie_spacing: p.half_bogie_spacing,
        axles: &[lt, -lt],
    }
    .build(&p.wheel_distances(), p.contact_stiffness(), p.gravity)
}

/// A two-axle wagon: a car body (bounce, pitch) on two wheelsets through one suspension stage,
/// SI units. Dofs `(z, β, w_1, w_2)`, wheelset 1 leading at `+a`, wheelset 2 at `−a`.
///
/// The defaults are **illustrative**, of the order of a laden two-axle freight wagon (18 t
/// per axle, 9 m wheelbase, a laden leaf-spring stage); they come from no single source.
///
/// | field | unit | default |
/// |---|---|---|
/// | `body_mass` | kg | 33.6e3 |
/// | `body_pitch_inertia` | kg·m² | 4.0e5 |
/// | `wheelset_mass` | kg | 1200 |
/// | `suspension_stiffness` | N/m per wheelset | 1.8e6 |
/// | `suspension_damping` | N·s/m per wheelset | 30e3 |
/// | `half_wheelbase` | m | 4.5 |
/// | `body_half_length` | m | 7.0 |
/// | `contact_constant` | m/N^{2/3} | 5.135e-8 (Table 1) |
/// | `gravity` | m/s² | 9.81 |
///
/// Masses, inertia, stiffness, lengths, `G`, `g` finite and > 0; damping finite and ≥ 0.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize),
    serde(default, deny_unknown_fields)
)]
pub struct TwoAxleWagonParams {
    /// Car-body mass (with payload), kg.
    pub body_mass: f64,
    /// Car-body pitch inertia, kg·m².
    pub body_pitch_inertia: f64,
    /// Wheelset mass, kg.
    pub wheelset_mass: f64,
    /// Suspension stiffness per wheelset, N/m.
    pub suspension_stiffness: f64,
    /// Suspension damping per wheelset, N·s/m.
    pub suspension_damping: f64,
    /// Half the wheelbase `a`, m.
    pub half_wheelbase: f64,
    /// Half the body's length (its ends, for couplers), m.
    pub body_half_length: f64,
    /// Contact constant `G`, m/N^{2/3}.
    pub contact_constant: f64,
    /// Gravity `g`, m/s².
    pub gravity: f64,
}

impl Default for TwoAxleWagonParams {
    fn default() -> Self {
        Self {
            body_mass: 33.6e3,
            body_pitch_inertia: 4.0e5,
            wheelset_mass: 1200.0,
            suspension_stiffness: 1.8e6,
            suspension_damping: 30e3,
            half_wheelbase: 4.5,
            body_half_length: 7.0,
            contact_constant: super::defaults::CONTACT_CONSTANT,
            gravity: super::defaults::GRAVITY,
        }
    }
}

impl TwoAxleWagonParams {
    /// Checks every field.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] naming the first bad field.
    pub fn validate(&self) -> Result<()> {
        positive("body_mass", self.body_mass)?;
        positive("body_pitch_inertia", self.body_pitch_inertia)?;
        positive("wheelset_mass", self.wheelset_mass)?;
        positive("suspension_stiffness", self.suspension_stiffness)?;
        non_negative("suspension_damping", self.suspension_damping)?;
        positive("half_wheelbase", self.half_wheelbase)?;
        positive("body_half_length", self.body_half_length)?;
        positive("contact_constant", self.contact_constant)?;
        positive("gravity", self.gravity)?;
        let kh = self.contact_stiffness();
        if !(kh.is_finite() && kh > 0.0) {
            return Err(Error::InvalidParameter {
                name: "contact_constant",
                value: self.contact_constant,
                allowed:
                    "such that k_h = 3 P0^(1/3) / G is finite and > 0, P0 = (M_b + 2 M_w) g / 4",
            });
        }
        Ok(())
    }

    /// Static load of one wheel on one rail, `P_0 = (M_b + 2 M_w) g / 4`, N.
    pub fn static_wheel_load(&self) -> f64 {
        (self.body_mass + 2.0 * self.wheelset_mass) * self.gravity / 4.0
    }

    /// Linearised Hertz spring of one wheelset on the pair of rails, `3 P_0^{1/3} / G`, N/m.
    pub fn contact_stiffness(&self) -> f64 {
        hertz(self.static_wheel_load(), self.contact_constant)
    }
}

/// The two-axle wagon of `p` as data: contacts at `(0, 2a)` behind wheelset 1; outputs: body
/// bounce and pitch accelerations, the per-wheel force of each wheelset; body ends at
/// `±body_half_length`; static loads from gravity.
///
/// # Errors
/// As [`TwoAxleWagonParams::validate`].
pub fn two_axle_wagon(p: &TwoAxleWagonParams) -> Result<LinearVehicle> {
    p.validate()?;
    let a = p.half_wheelbase;
    let mut asm = Assembly::new(&[
        p.body_mass,
        p.body_pitch_inertia,
        p.wheelset_mass,
        p.wheelset_mass,
    ]);
    for (w, s) in [(2usize, a), (3, -a)] {
        // δ = w_i − z − s_i β
        asm.spring(
            &[(w, 1.0), (0, -1.0), (1, -s)],
            p.suspension_stiffness,
            p.suspension_damping,
        );
    }
    let kh = p.contact_stiffness();
    let contacts = [(2usize, 0.0), (3, 2.0 * a)]
        .map(|(dof, distance)| Contact {
            dof,
            distance,
            stiffness: kh,
            rail: Rail::BothAsOne,
        })
        .to_vec();
    let outputs = vec![
        Output::motion(
            "car-body bounce acceleration",
            vec![(0, 1.0)],
            Quantity::Acceleration,
        ),
        Output::rotation("car-body pitch acceleration", 1, Quantity::Acceleration),
        Output::contact_force("wheel-1 wheel-rail force per wheel", 0, 0.5),
        Output::contact_force("wheel-2 wheel-rail force per wheel", 1, 0.5),
    ];
    LinearVehicle::new(
        asm.m,
        asm.c,
        asm.k,
        contacts,
        outputs,
        StaticLoads::Equilibrium {
            gravity: p.gravity,
            vertical: vec![1.0, 0.0, 1.0, 1.0],
        },
    )?
    .with_body_ends(body_ends(0, p.body_half_length))
}

/// A car body on two three-axle bogies (e.g. a Co-Co locomotive), SI units. Dofs
/// `(z_c, β_c, z_t1, β_t1, z_t2, β_t2, w_1 … w_6)`; the bogies at `±l_c`, the axles of a bogie
/// at `+a, 0, −a` from its centre, wheelset 1 leading.
///
/// The defaults are **illustrative**, of the order of a 120 t six-axle locomotive (20 t per
/// axle); they come from no single source.
///
/// | field | unit | default |
/// |---|---|---|
/// | `car_body_mass` | kg | 84e3 |
/// | `car_body_pitch_inertia` | kg·m² | 2.8e6 |
/// | `bogie_mass` | kg | 12e3 |
/// | `bogie_pitch_inertia` | kg·m² | 1.8e4 |
/// | `wheelset_mass` | kg | 2000 |
/// | `secondary_stiffness` | N/m per bogie | 4.0e6 |
/// | `secondary_damping` | N·s/m per bogie | 80e3 |
/// | `primary_stiffness` | N/m per wheelset | 2.4e6 |
/// | `primary_damping` | N·s/m per wheelset | 30e3 |
/// | `half_bogie_spacing` | m | 5.5 |
/// | `axle_spacing` | m | 2.0 |
/// | `body_half_length` | m | 10.0 |
/// | `contact_constant` | m/N^{2/3} | 5.135e-8 (Table 1) |
/// | `gravity` | m/s² | 9.81 |
///
/// Masses, inertias, stiffnesses, lengths, `G`, `g` finite and > 0; dampings finite and ≥ 0;
/// `l_c > a` (the bogies' wheelsets do not overlap).
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize),
    serde(default, deny_unknown_fields)
)]
pub struct ThreeAxleBogieParams {
    /// Car-body mass, kg.
    pub car_body_mass: f64,
    /// Car-body pitch inertia, kg·m².
    pub car_body_pitch_inertia: f64,
    /// Bogie mass, kg.
    pub bogie_mass: f64,
    /// Bogie pitch inertia, kg·m².
    pub bogie_pitch_inertia: f64,
    /// Wheelset mass, kg.
    pub wheelset_mass: f64,
    /// Secondary stiffness per bogie, N/m.
    pub secondary_stiffness: f64,
    /// Secondary damping per bogie, N·s/m.
    pub secondary_damping: f64,
    /// Primary stiffness per wheelset, N/m.
    pub primary_stiffness: f64,
    /// Primary damping per wheelset, N·s/m.
    pub primary_damping: f64,
    /// Half the bogie-centre spacing `l_c`, m.
    pub half_bogie_spacing: f64,
    /// Distance between neighbouring axles of a bogie `a`, m.
    pub axle_spacing: f64,
    /// Half the body's length (its ends, for couplers), m.
    pub body_half_length: f64,
    /// Contact constant `G`, m/N^{2/3}.
    pub contact_constant: f64,
    /// Gravity `g`, m/s².
    pub gravity: f64,
}

impl Default for ThreeAxleBogieParams {
    fn default() -> Self {
        Self {
            car_body_mass: 84e3,
            car_body_pitch_inertia: 2.8e6,
            bogie_mass: 12e3,
            bogie_pitch_inertia: 1.8e4,
            wheelset_mass: 2000.0,
            secondary_stiffness: 4.0e6,
            secondary_damping: 80e3,
            primary_stiffness: 2.4e6,
            primary_damping: 30e3,
            half_bogie_spacing: 5.5,
            axle_spacing: 2.0,
            body_half_length: 10.0,
            contact_constant: super::defaults::CONTACT_CONSTANT,
            gravity: super::defaults::GRAVITY,
        }
    }
}

impl ThreeAxleBogieParams {
    /// Checks every field.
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
        non_negative("secondary_damping", self.secondary_damping)?;
        positive("primary_stiffness", self.primary_stiffness)?;
        non_negative("primary_damping", self.primary_damping)?;
        positive("half_bogie_spacing", self.half_bogie_spacing)?;
        positive("axle_spacing", self.axle_spacing)?;
        positive("body_half_length", self.body_half_length)?;
        positive("contact_constant", self.contact_constant)?;
        positive("gravity", self.gravity)?;
        if self.half_bogie_spacing <= self.axle_spacing
            || !(2.0 * (self.half_bogie_spacing + self.axle_spacing)).is_finite()
        {
            return Err(Error::InvalidParameter {
                name: "half_bogie_spacing",
                value: self.half_bogie_spacing,
                allowed: "greater than axle_spacing (the bogies' wheelsets must not coincide), with 2 (l_c + a) finite",
            });
        }
        let kh = self.contact_stiffness();
        if !(kh.is_finite() && kh > 0.0) {
            return Err(Error::InvalidParameter {
                name: "contact_constant",
                value: self.contact_constant,
                allowed: "such that k_h = 3 P0^(1/3) / G is finite and > 0, P0 = (M_c + 2 M_t + 6 M_w) g / 12",
            });
        }
        Ok(())
    }

    /// Static load of one wheel on one rail, `P_0 = (M_c + 2 M_t + 6 M_w) g / 12`, N.
    pub fn static_wheel_load(&self) -> f64 {
        (self.car_body_mass + 2.0 * self.bogie_mass + 6.0 * self.wheelset_mass) * self.gravity
            / 12.0
    }

    /// Linearised Hertz spring of one wheelset on the pair of rails, `3 P_0^{1/3} / G`, N/m.
    pub fn contact_stiffness(&self) -> f64 {
        hertz(self.static_wheel_load(), self.contact_constant)
    }

    /// Distances of wheelsets 1–6 behind wheelset 1, m:
    /// `(0, a, 2a, 2l_c, 2l_c + a, 2l_c + 2a)`.
    pub fn wheel_distances(&self) -> [f64; 6] {
        let (a, lc) = (self.axle_spacing, self.half_bogie_spacing);
        [0.0, a, 2.0 * a, 2.0 * lc, 2.0 * lc + a, 2.0 * lc + 2.0 * a]
    }
}

/// The vehicle on two three-axle bogies of `p` as data: outputs: car-body bounce and pitch,
/// bogie bounce accelerations, the per-wheel force of each wheelset; body ends at
/// `±body_half_length`; static loads from gravity.
///
/// # Errors
/// As [`ThreeAxleBogieParams::validate`].
pub fn three_axle_bogies(p: &ThreeAxleBogieParams) -> Result<LinearVehicle> {
    p.validate()?;
    let a = p.axle_spacing;
    BogieLayout {
        body: (p.car_body_mass, p.car_body_pitch_inertia),
        bogie: (p.bogie_mass, p.bogie_pitch_inertia),
        wheelset_mass: p.wheelset_mass,
        secondary: (p.secondary_stiffness, p.secondary_damping),
        primary: (p.primary_stiffness, p.primary_damping),
        half_bogie_spacing: p.half_bogie_spacing,
        axles: &[a, 0.0, -a],
    }
    .build(&p.wheel_distances(), p.contact_stiffness(), p.gravity)?
    .with_body_ends(body_ends(0, p.body_half_length))
}

/// A coupler between neighbouring car bodies' ends: a spring–damper across
/// `δ = u_rear(car k) − u_front(car k+1)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Coupler {
    /// Vertical stiffness, N/m (finite, ≥ 0).
    pub stiffness: f64,
    /// Vertical damping, N·s/m (finite, ≥ 0).
    pub damping: f64,
}

/// One vehicle of a train and where it is.
#[derive(Debug, Clone)]
pub struct TrainCar {
    /// The vehicle.
    pub vehicle: LinearVehicle,
    /// Distance of its reference point behind the train's (the first car's), m: finite, ≥ 0,
    /// ascending along the train.
    pub offset: f64,
}

fn shift(comb: &Combination, by: usize) -> Combination {
    comb.iter().map(|&(d, a)| (d + by, a)).collect()
}

/// Block-diagonal `M`, `C`, `K` of the cars, and the dof offset of each.
fn blocks(cars: &[TrainCar]) -> (Assembly, Vec<usize>) {
    let n: usize = cars.iter().map(|c| c.vehicle.dofs()).sum();
    let mut a = Assembly::new(&vec![0.0; n]);
    let mut base = Vec::with_capacity(cars.len());
    let mut o = 0;
    for car in cars {
        let v = &car.vehicle;
        let nv = v.dofs();
        let r = o..o + nv;
        a.m.slice_mut(ndarray::s![r.clone(), r.clone()])
            .assign(v.mass());
        a.c.slice_mut(ndarray::s![r.clone(), r.clone()])
            .assign(v.damping());
        a.k.slice_mut(ndarray::s![r.clone(), r])
            .assign(v.stiffness());
        base.push(o);
        o += nv;
    }
    (a, base)
}

fn check_train(cars: &[TrainCar], coupler: Option<Coupler>) -> Result<()> {
    if cars.is_empty() {
        return Err(Error::InvalidInput {
            name: "cars",
            reason: "none (a train needs at least one vehicle)".into(),
        });
    }
    for (k, car) in cars.iter().enumerate() {
        let prev = if k == 0 { 0.0 } else { cars[k - 1].offset };
        if !(car.offset.is_finite() && car.offset >= prev) {
            return Err(Error::InvalidInput {
                name: "cars",
                reason: format!(
                    "car {k}: offset {} m (must be finite, >= 0 and >= the previous car's, {prev} m)",
                    car.offset
                ),
            });
        }
        if coupler.is_some() && car.vehicle.body_ends().is_none() {
            return Err(Error::InvalidInput {
                name: "cars",
                reason: format!("car {k} has no body ends (a coupled train needs them: LinearVehicle::with_body_ends)"),
            });
        }
    }
    if let Some(c) = coupler {
        non_negative("coupler_stiffness", c.stiffness)?;
        non_negative("coupler_damping", c.damping)?;
    }
    Ok(())
}

/// The static loads of a train: from gravity when every car's are (with one `g`), else each
/// car's loads as they are.
fn train_loads(cars: &[TrainCar]) -> StaticLoads {
    let mut g0 = None;
    let mut vertical = Vec::new();
    for car in cars {
        match car.vehicle.static_loads_spec() {
            StaticLoads::Equilibrium {
                gravity,
                vertical: v,
            } if g0.is_none_or(|g: f64| g.to_bits() == gravity.to_bits()) => {
                g0 = Some(*gravity);
                vertical.extend_from_slice(v);
            }
            _ => {
                return StaticLoads::Given(
                    cars.iter()
                        .flat_map(|c| c.vehicle.static_loads().to_vec())
                        .collect(),
                )
            }
        }
    }
    StaticLoads::Equilibrium {
        gravity: g0.unwrap_or(super::defaults::GRAVITY),
        vertical,
    }
}

/// A train: the cars' matrices block-diagonal, their contacts in order with distances
/// `offset + d_j`, their outputs named `car k: …` (k from 1), and, with `coupler`, a
/// spring–damper between each car's rear end and the next car's front end. Static loads from
/// gravity when every car's are (one `g`), else the cars' own loads (couplers then transmit no
/// static load). The train's body ends are the first car's front and the last car's rear.
/// Uncoupled on a rigid track, the cars do not interact.
///
/// # Errors
/// [`Error::InvalidInput`] naming `cars` for no car, an offset not finite, negative or
/// descending, or (with a coupler) a car without body ends; [`Error::InvalidParameter`] naming
/// `coupler_stiffness` or `coupler_damping`; as [`LinearVehicle::new`] for the assembled train.
pub fn train(cars: &[TrainCar], coupler: Option<Coupler>) -> Result<LinearVehicle> {
    check_train(cars, coupler)?;
    let (mut asm, base) = blocks(cars);
    let mut contacts = Vec::new();
    let mut outputs = Vec::new();
    for (k, (car, &b)) in cars.iter().zip(&base).enumerate() {
        let w0 = contacts.len();
        for c in car.vehicle.contacts() {
            contacts.push(Contact {
                dof: c.dof + b,
                distance: car.offset + c.distance,
                ..c.clone()
            });
        }
        for o in car.vehicle.outputs() {
            let kind = match &o.kind {
                OutputKind::Motion {
                    combination,
                    quantity,
                } => OutputKind::Motion {
                    combination: shift(combination, b),
                    quantity: *quantity,
                },
                OutputKind::ContactForce { contact, scale } => OutputKind::ContactForce {
                    contact: contact + w0,
                    scale: *scale,
                },
            };
            outputs.push(Output {
                name: format!("car {}: {}", k + 1, o.name),
                unit: o.unit.clone(),
                kind,
            });
        }
    }
    if let Some(cp) = coupler {
        for k in 0..cars.len().saturating_sub(1) {
            // every car has its ends (check_train)
            if let (Some(e0), Some(e1)) =
                (cars[k].vehicle.body_ends(), cars[k + 1].vehicle.body_ends())
            {
                let mut d = shift(&e0.rear, base[k]);
                d.extend(e1.front.iter().map(|&(i, a)| (i + base[k + 1], -a)));
                asm.spring(&d, cp.stiffness, cp.damping);
            }
        }
    }
    let v = LinearVehicle::new(asm.m, asm.c, asm.k, contacts, outputs, train_loads(cars))?;
    let last = cars.len() - 1;
    match (cars[0].vehicle.body_ends(), cars[last].vehicle.body_ends()) {
        (Some(f), Some(r)) => v.with_body_ends(BodyEnds {
            front: shift(&f.front, base[0]),
            rear: shift(&r.rear, base[last]),
        }),
        _ => Ok(v),
    }
}
