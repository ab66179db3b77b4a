//! A linear vertical vehicle as data: matrices of any size, its wheel contacts, its named
//! outputs and its static wheel loads.
//!
//! # The data model
//! A vehicle has `n` generalised dofs `u` (m or rad, SI) and symmetric matrices `M`, `C`, `K`
//! (kg or kg·m², N·s/m, N/m and their rotational counterparts), so that in the frequency domain
//! ```text
//!   (K + iω C − ω² M) u = f
//! ```
//! It touches the rail at `W` contacts. Contact `j` is a linearised Hertz spring of stiffness
//! `k_j` (N/m) acting on one dof `c_j` (the wheelset's vertical displacement), `d_j` metres behind
//! the vehicle's reference point (so its irregularity input lags by `t_j = d_j / V`), on a rail
//! ([`Rail`]). The contact force is `f_j = k_j (u_rail,j + r_j − u_{c_j})`, compression positive,
//! `+f_j` on the vehicle at dof `c_j` (the library's convention). With `E` the `n × W` matrix
//! of unit columns `e_{c_j}` and `K_h = diag(k_j)`, the vehicle on rigid contact springs has
//! the dynamic stiffness
//! ```text
//!   D(ω) = K + iω C − ω² M + E K_h Eᵀ
//! ```
//! An output is a named linear functional of the motion, `y = aᵀ u` (a dof, or a point of a
//! body such as the car-body floor at `s` m ahead of its centre, `z + s β`) as displacement,
//! velocity `iω aᵀu` or acceleration `−ω² aᵀu`, or a scaled contact force `y = σ f_j`
//! (`σ = 1/2`: per wheel of a wheelset).
//!
//! # Validation
//! - `M` symmetric positive definite (a Cholesky factorisation succeeds);
//! - `C`, `K` symmetric positive semi-definite: every eigenvalue `λ ≥ −τ_n max|λ|` with
//!   `τ_n = 100 n ε` ([`psd_tolerance`]), the backward error of a symmetric eigensolver
//!   (`≲ p(n) ε ‖A‖₂`) with a generous `p(n)`: an exact zero eigenvalue computed as `±n ε ‖A‖`
//!   passes, a negative one of relative size above `τ_n` is refused;
//! - symmetry to `1e-12 max|a|` ([`SYMMETRY_TOL`]; the stored matrix is then `(A + Aᵀ)/2`,
//!   which is `A` itself for exactly symmetric input);
//! - every dof reachable: `K + E K_h Eᵀ` positive definite (smallest eigenvalue above
//!   `τ_n` times the largest), i.e. the vehicle on its contact springs has no zero-frequency
//!   mode. This does not depend on the values of the `k_j > 0`, only on which dofs they act on.
//!
//! # Static wheel loads
//! Either given (N per contact, compression positive) or from gravity: with `ι` the vehicle's
//! rigid vertical translation (1 for a vertical translation dof, 0 for a pitch), the gravity
//! load is `−g M ι` and the static equilibrium on a rigid track
//! ```text
//!   (K + E K_h Eᵀ) u_s = −g M ι,     P_j = −k_j u_{s,c_j}
//! ```
//! When `K ι = 0` (checked: a free vehicle's rigid translation stores no energy) and `ι_{c_j}
//! = 1` (a contact acts on a vertical translation), `Σ_j P_j = g ιᵀ M ι`, the weight.

use crate::error::{Error, Result};
use crate::scalar::{re, Field};
use ndarray::{Array1, Array2};
use ndarray_linalg::{Cholesky, EigValsh, Solve, UPLO};

/// Largest relative asymmetry `|a_ij − a_ji| / max|a|` accepted in `M`, `C`, `K`: rounding of
/// data typed or assembled in f64 is ~1e-16; 1e-12 leaves room for data printed to 13 digits
/// and refuses a matrix that is not meant to be symmetric.
pub const SYMMETRY_TOL: f64 = 1e-12;

/// Largest relative residual `‖K ι‖∞ / (max|K| ‖ι‖₁)` of the rigid vertical translation under
/// gravity loads: assembled stiffnesses cancel to rounding (~1e-16); 1e-9 admits matrices typed
/// to ten significant digits.
pub const RIGID_TRANSLATION_TOL: f64 = 1e-9;

/// The eigenvalue tolerance `τ_n = 100 n ε` of an `n × n` symmetric matrix (see the module
/// docs).
pub fn psd_tolerance(n: usize) -> f64 {
    100.0 * n.max(1) as f64 * f64::EPSILON
}

/// The rail a contact runs on.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize),
    serde(rename_all = "snake_case")
)]
#[non_exhaustive]
pub enum Rail {
    /// Both rails as one beam (the paper's 2-D model): the contact spring is the wheelset's on
    /// the pair of rails.
    #[default]
    BothAsOne,
}

/// One wheel–rail contact of a vehicle.
#[derive(Debug, Clone, PartialEq)]
pub struct Contact {
    /// The dof the contact spring acts on (the wheelset's vertical displacement), `0..n`.
    pub dof: usize,
    /// Distance behind the vehicle's reference point, m (finite, ≥ 0): the input's lag is
    /// `distance / V`.
    pub distance: f64,
    /// Linearised contact stiffness `k_j`, N/m (finite, > 0).
    pub stiffness: f64,
    /// The rail it runs on.
    pub rail: Rail,
}

/// A linear combination `Σ a_i u_i` of dofs: `(dof, coefficient)` pairs (coefficients in m/m
/// for a translation, m/rad for a pitch, e.g. `(z, 1), (β, s)` for a body point `s` m ahead).
pub type Combination = Vec<(usize, f64)>;

/// Which time derivative of a motion an output is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize),
    serde(rename_all = "snake_case")
)]
pub enum Quantity {
    /// `aᵀ u`, m (or rad).
    Displacement,
    /// `iω aᵀ u`, m/s (or rad/s).
    Velocity,
    /// `−ω² aᵀ u`, m/s² (or rad/s²).
    Acceleration,
}

impl Quantity {
    /// The power `p` of `(iω)^p`.
    pub fn order(self) -> i32 {
        match self {
            Quantity::Displacement => 0,
            Quantity::Velocity => 1,
            Quantity::Acceleration => 2,
        }
    }

    fn unit(self, rotation: bool) -> &'static str {
        match (self, rotation) {
            (Quantity::Displacement, false) => "m",
            (Quantity::Velocity, false) => "m/s",
            (Quantity::Acceleration, false) => "m/s^2",
            (Quantity::Displacement, true) => "rad",
            (Quantity::Velocity, true) => "rad/s",
            (Quantity::Acceleration, true) => "rad/s^2",
        }
    }
}

/// What an output measures.
#[derive(Debug, Clone, PartialEq)]
pub enum OutputKind {
    /// A linear combination of dofs as displacement, velocity or acceleration.
    Motion {
        /// The combination `aᵀ u`.
        combination: Combination,
        /// Which derivative.
        quantity: Quantity,
    },
    /// `scale × f_j`, the force of contact `j` (N, compression positive).
    ContactForce {
        /// The contact index, `0..W`.
        contact: usize,
        /// The factor (1: the wheelset's force; 0.5: per wheel). Finite and ≠ 0.
        scale: f64,
    },
}

/// A named output of a vehicle.
#[derive(Debug, Clone, PartialEq)]
pub struct Output {
    /// A human-readable name (not empty).
    pub name: String,
    /// The unit of the output itself (its PSD is in `unit²` per rad/s).
    pub unit: String,
    /// What it measures.
    pub kind: OutputKind,
}

impl Output {
    /// A translation `aᵀ u` (m, m/s or m/s²).
    pub fn motion(name: impl Into<String>, combination: Combination, quantity: Quantity) -> Self {
        Self {
            name: name.into(),
            unit: quantity.unit(false).into(),
            kind: OutputKind::Motion {
                combination,
                quantity,
            },
        }
    }

    /// A rotation dof (rad, rad/s or rad/s²).
    pub fn rotation(name: impl Into<String>, dof: usize, quantity: Quantity) -> Self {
        Self {
            name: name.into(),
            unit: quantity.unit(true).into(),
            kind: OutputKind::Motion {
                combination: vec![(dof, 1.0)],
                quantity,
            },
        }
    }

    /// `scale ×` the force of contact `contact`, N.
    pub fn contact_force(name: impl Into<String>, contact: usize, scale: f64) -> Self {
        Self {
            name: name.into(),
            unit: "N".into(),
            kind: OutputKind::ContactForce { contact, scale },
        }
    }
}

/// How the static wheel loads are obtained.
#[derive(Debug, Clone, PartialEq)]
pub enum StaticLoads {
    /// From gravity and the static equilibrium on a rigid track (module docs).
    Equilibrium {
        /// Acceleration of gravity, m/s² (finite, > 0).
        gravity: f64,
        /// The rigid vertical translation `ι`, one entry per dof (1 for a vertical
        /// translation, 0 for a pitch); `K ι = 0` and `ι = 1` at every contact dof.
        vertical: Vec<f64>,
    },
    /// Given, N per contact (finite, > 0).
    Given(Vec<f64>),
}

/// The two ends of a car body, as combinations of dofs (where couplers attach, m).
#[derive(Debug, Clone, PartialEq)]
pub struct BodyEnds {
    /// The front end's vertical displacement.
    pub front: Combination,
    /// The rear end's vertical displacement.
    pub rear: Combination,
}

/// A validated linear vehicle (module docs): `M`, `C`, `K`, contacts, outputs, static loads.
#[derive(Debug, Clone)]
pub struct LinearVehicle {
    m: Array2<f64>,
    c: Array2<f64>,
    k: Array2<f64>,
    contacts: Vec<Contact>,
    outputs: Vec<Output>,
    static_loads: StaticLoads,
    loads: Vec<f64>,
    ends: Option<BodyEnds>,
}

fn invalid(name: &'static str, reason: String) -> Error {
    Error::InvalidInput { name, reason }
}

/// Square `n × n`, finite, symmetric to [`SYMMETRY_TOL`]; returns `(A + Aᵀ)/2`.
fn symmetric(name: &'static str, a: &Array2<f64>, n: usize) -> Result<Array2<f64>> {
    if a.dim() != (n, n) {
        return Err(invalid(
            name,
            format!(
                "{}x{} (must be {n}x{n}, as the mass matrix)",
                a.nrows(),
                a.ncols()
            ),
        ));
    }
    if let Some(((i, j), v)) = a.indexed_iter().find(|(_, v)| !v.is_finite()) {
        return Err(invalid(
            name,
            format!("entry ({i}, {j}) is {v} (must be finite)"),
        ));
    }
    let scale = a.iter().fold(0.0f64, |s, v| s.max(v.abs()));
    for i in 0..n {
        for j in 0..i {
            let d = (a[[i, j]] - a[[j, i]]).abs();
            if d > SYMMETRY_TOL * scale {
                return Err(invalid(
                    name,
                    format!(
                        "not symmetric: entries ({i}, {j}) = {} and ({j}, {i}) = {} differ by {d:e} (allowed: {SYMMETRY_TOL:e} x max|a| = {:e})",
                        a[[i, j]],
                        a[[j, i]],
                        SYMMETRY_TOL * scale
                    ),
                ));
            }
        }
    }
    Ok(Array2::from_shape_fn((n, n), |(i, j)| {
        0.5 * (a[[i, j]] + a[[j, i]])
    }))
}

/// Eigenvalues of a symmetric matrix, ascending.
fn eigenvalues(name: &'static str, a: &Array2<f64>) -> Result<Array1<f64>> {
    a.eigvalsh(UPLO::Lower)
        .map_err(|e| invalid(name, format!("symmetric eigensolver failed: {e}")))
}

/// Positive semi-definite to [`psd_tolerance`].
fn semi_definite(name: &'static str, a: &Array2<f64>) -> Result<()> {
    let ev = eigenvalues(name, a)?;
    let top = ev.iter().fold(0.0f64, |s, v| s.max(v.abs()));
    let tol = psd_tolerance(a.nrows());
    let low = ev.iter().copied().fold(f64::INFINITY, f64::min);
    if low < -tol * top {
        return Err(invalid(
            name,
            format!(
                "not positive semi-definite: eigenvalue {low:e} (allowed: >= -{tol:e} x max|eigenvalue| = {:e})",
                -tol * top
            ),
        ));
    }
    Ok(())
}

fn check_combination(what: &str, comb: &Combination, n: usize) -> std::result::Result<(), String> {
    if comb.is_empty() {
        return Err(format!(
            "{what}: empty combination (needs at least one dof)"
        ));
    }
    for &(dof, a) in comb {
        if dof >= n {
            return Err(format!(
                "{what}: dof {dof} (must be < {n}, the number of dofs)"
            ));
        }
        if !a.is_finite() {
            return Err(format!(
                "{what}: coefficient {a} of dof {dof} (must be finite)"
            ));
        }
    }
    Ok(())
}

fn check_contacts(contacts: &[Contact], n: usize) -> Result<()> {
    if contacts.is_empty() {
        return Err(invalid(
            "contacts",
            "none (a vehicle needs at least one wheel contact)".into(),
        ));
    }
    for (j, c) in contacts.iter().enumerate() {
        if c.dof >= n {
            return Err(invalid(
                "contacts",
                format!(
                    "contact {j}: dof {} (must be < {n}, the number of dofs)",
                    c.dof
                ),
            ));
        }
        if !(c.distance.is_finite() && c.distance >= 0.0) {
            return Err(invalid(
                "contacts",
                format!(
                    "contact {j}: distance {} m (must be finite and >= 0)",
                    c.distance
                ),
            ));
        }
        if !(c.stiffness.is_finite() && c.stiffness > 0.0) {
            return Err(invalid(
                "contacts",
                format!(
                    "contact {j}: stiffness {} N/m (must be finite and > 0)",
                    c.stiffness
                ),
            ));
        }
        if let Some(i) = contacts[..j]
            .iter()
            .position(|o| o.dof == c.dof && o.rail == c.rail)
        {
            return Err(invalid(
                "contacts",
                format!(
                    "contacts {i} and {j} both act on dof {} on the same rail (one contact per dof and rail)",
                    c.dof
                ),
            ));
        }
    }
    Ok(())
}

fn check_outputs(outputs: &[Output], n: usize, w: usize) -> Result<()> {
    for (r, o) in outputs.iter().enumerate() {
        if o.name.trim().is_empty() {
            return Err(invalid("outputs", format!("output {r}: empty name")));
        }
        match &o.kind {
            OutputKind::Motion { combination, .. } => {
                check_combination(&format!("output {r} ({})", o.name), combination, n)
                    .map_err(|e| invalid("outputs", e))?;
            }
            OutputKind::ContactForce { contact, scale } => {
                if *contact >= w {
                    return Err(invalid(
                        "outputs",
                        format!(
                            "output {r} ({}): contact {contact} (must be < {w}, the number of contacts)",
                            o.name
                        ),
                    ));
                }
                if !(scale.is_finite() && *scale != 0.0) {
                    return Err(invalid(
                        "outputs",
                        format!(
                            "output {r} ({}): scale {scale} (must be finite and nonzero)",
                            o.name
                        ),
                    ));
                }
            }
        }
    }
    Ok(())
}

impl LinearVehicle {
    /// Validates and builds the vehicle (module docs: what is checked, with which tolerance).
    ///
    /// # Errors
    /// [`Error::InvalidInput`] naming `mass`, `damping`, `stiffness`, `contacts`, `outputs` or
    /// `static_loads`, with the offending entry, its value and the allowed range.
    ///
    /// ```
    /// use ndarray::array;
    /// use railvib::vehicle::{Contact, LinearVehicle, Rail, StaticLoads};
    /// // one wheelset of 1000 kg on a contact spring of 1e9 N/m
    /// let v = LinearVehicle::new(
    ///     array![[1000.0]], array![[0.0]], array![[0.0]],
    ///     vec![Contact { dof: 0, distance: 0.0, stiffness: 1e9, rail: Rail::BothAsOne }],
    ///     vec![],
    ///     StaticLoads::Equilibrium { gravity: 9.81, vertical: vec![1.0] },
    /// ).unwrap();
    /// assert!((v.static_loads()[0] - 9810.0).abs() < 1e-9);
    /// ```
    pub fn new(
        mass: Array2<f64>,
        damping: Array2<f64>,
        stiffness: Array2<f64>,
        contacts: Vec<Contact>,
        outputs: Vec<Output>,
        static_loads: StaticLoads,
    ) -> Result<Self> {
        let n = mass.nrows();
        if n == 0 {
            return Err(invalid(
                "mass",
                "0x0 (a vehicle needs at least one dof)".into(),
            ));
        }
        let m = symmetric("mass", &mass, n)?;
        m.cholesky(UPLO::Lower).map_err(|_| {
            invalid(
                "mass",
                "not positive definite (its Cholesky factorisation fails): every dof needs mass or inertia".into(),
            )
        })?;
        let c = symmetric("damping", &damping, n)?;
        semi_definite("damping", &c)?;
        let k = symmetric("stiffness", &stiffness, n)?;
        semi_definite("stiffness", &k)?;
        check_contacts(&contacts, n)?;
        check_outputs(&outputs, n, contacts.len())?;
        let mut v = Self {
            m,
            c,
            k,
            contacts,
            outputs,
            static_loads: static_loads.clone(),
            loads: Vec::new(),
            ends: None,
        };
        v.check_reachable()?;
        v.loads = match &static_loads {
            StaticLoads::Given(p) => {
                v.check_given(p)?;
                p.clone()
            }
            StaticLoads::Equilibrium { gravity, vertical } => {
                let p = v.equilibrium_loads(*gravity, vertical)?;
                if let Some((j, pj)) = p.iter().enumerate().find(|(_, &x)| x.is_nan() || x <= 0.0) {
                    return Err(invalid(
                        "static_loads",
                        format!(
                            "contact {j}: static load {pj} N from the equilibrium (must be > 0: a wheel that lifts off is beyond a linear contact)"
                        ),
                    ));
                }
                p
            }
        };
        Ok(v)
    }

    /// The same vehicle with its car body's ends (where couplers attach in a train).
    ///
    /// # Errors
    /// [`Error::InvalidInput`] naming `body_ends` for a dof out of range or a non-finite
    /// coefficient.
    pub fn with_body_ends(mut self, ends: BodyEnds) -> Result<Self> {
        let n = self.dofs();
        check_combination("front", &ends.front, n).map_err(|e| invalid("body_ends", e))?;
        check_combination("rear", &ends.rear, n).map_err(|e| invalid("body_ends", e))?;
        self.ends = Some(ends);
        Ok(self)
    }

    fn check_given(&self, p: &[f64]) -> Result<()> {
        if p.len() != self.contacts.len() {
            return Err(invalid(
                "static_loads",
                format!(
                    "{} loads given (must be {}, one per contact)",
                    p.len(),
                    self.contacts.len()
                ),
            ));
        }
        if let Some((j, pj)) = p
            .iter()
            .enumerate()
            .find(|(_, x)| !(x.is_finite() && **x > 0.0))
        {
            return Err(invalid(
                "static_loads",
                format!("contact {j}: {pj} N (must be finite and > 0)"),
            ));
        }
        Ok(())
    }

    /// `K + E K_h Eᵀ`, N/m.
    pub fn stiffness_on_contacts(&self) -> Array2<f64> {
        let mut kc = self.k.clone();
        for c in &self.contacts {
            kc[[c.dof, c.dof]] += c.stiffness;
        }
        kc
    }

    fn check_reachable(&self) -> Result<()> {
        let kc = self.stiffness_on_contacts();
        let ev = eigenvalues("stiffness", &kc)?;
        let top = ev.iter().fold(0.0f64, |s, v| s.max(v.abs()));
        let tol = psd_tolerance(self.dofs());
        let low = ev.iter().copied().fold(f64::INFINITY, f64::min);
        if low.is_nan() || low <= tol * top {
            return Err(invalid(
                "contacts",
                format!(
                    "the vehicle on its contact springs has a zero-frequency mode: smallest eigenvalue of K + E K_h E^T is {low:e} (must be > {tol:e} x largest = {:e}); some dof is held by no contact spring",
                    tol * top
                ),
            ));
        }
        Ok(())
    }

    /// The contact loads (N, compression positive) of the static equilibrium under gravity
    /// `gravity` (m/s²) with the rigid vertical translation `vertical` (module docs). No sign
    /// check: a negative load is a wheel that would lift.
    ///
    /// # Errors
    /// [`Error::InvalidInput`] naming `static_loads` for a bad `gravity`, a `vertical` of the
    /// wrong length or not finite, `vertical ≠ 1` at a contact dof, or `‖K ι‖∞` above
    /// [`RIGID_TRANSLATION_TOL`] `× max|K| ‖ι‖₁`.
    pub fn equilibrium_loads(&self, gravity: f64, vertical: &[f64]) -> Result<Vec<f64>> {
        let n = self.dofs();
        if !(gravity.is_finite() && gravity > 0.0) {
            return Err(invalid(
                "static_loads",
                format!("gravity {gravity} m/s^2 (must be finite and > 0)"),
            ));
        }
        if vertical.len() != n || vertical.iter().any(|v| !v.is_finite()) {
            return Err(invalid(
                "static_loads",
                format!(
                    "vertical has {} entries (must be {n} finite ones, one per dof)",
                    vertical.len()
                ),
            ));
        }
        for (j, c) in self.contacts.iter().enumerate() {
            if (vertical[c.dof] - 1.0).abs() > 0.0 {
                return Err(invalid(
                    "static_loads",
                    format!(
                        "vertical[{}] = {} at contact {j}'s dof (must be 1: a contact acts on a vertical translation)",
                        c.dof, vertical[c.dof]
                    ),
                ));
            }
        }
        let iota = Array1::from(vertical.to_vec());
        let res = self.k.dot(&iota);
        let worst = res.iter().fold(0.0f64, |s, v| s.max(v.abs()));
        let kmax = self.k.iter().fold(0.0f64, |s, v| s.max(v.abs()));
        let norm1: f64 = vertical.iter().map(|v| v.abs()).sum();
        if worst > RIGID_TRANSLATION_TOL * kmax * norm1 {
            return Err(invalid(
                "static_loads",
                format!(
                    "vertical is not a rigid translation of the free vehicle: |K vertical| = {worst:e} N/m (allowed: {RIGID_TRANSLATION_TOL:e} x max|K| x |vertical|_1 = {:e})",
                    RIGID_TRANSLATION_TOL * kmax * norm1
                ),
            ));
        }
        let b = self.m.dot(&iota).mapv(|x| -gravity * x);
        let u = self
            .stiffness_on_contacts()
            .solve_into(b)
            .map_err(|e| invalid("static_loads", format!("static equilibrium: {e}")))?;
        Ok(self
            .contacts
            .iter()
            .map(|c| -c.stiffness * u[c.dof])
            .collect())
    }

    /// Number of dofs `n`.
    pub fn dofs(&self) -> usize {
        self.m.nrows()
    }
    /// Number of contacts `W`.
    pub fn wheels(&self) -> usize {
        self.contacts.len()
    }
    /// Mass matrix `M`.
    pub fn mass(&self) -> &Array2<f64> {
        &self.m
    }
    /// Damping matrix `C`.
    pub fn damping(&self) -> &Array2<f64> {
        &self.c
    }
    /// Stiffness matrix `K`.
    pub fn stiffness(&self) -> &Array2<f64> {
        &self.k
    }
    /// The contacts.
    pub fn contacts(&self) -> &[Contact] {
        &self.contacts
    }
    /// The outputs.
    pub fn outputs(&self) -> &[Output] {
        &self.outputs
    }
    /// How the static loads were obtained.
    pub fn static_loads_spec(&self) -> &StaticLoads {
        &self.static_loads
    }
    /// Static contact loads, N per contact (compression positive).
    pub fn static_loads(&self) -> &[f64] {
        &self.loads
    }
    /// The car body's ends, if given.
    pub fn body_ends(&self) -> Option<&BodyEnds> {
        self.ends.as_ref()
    }

    /// Excitation time lags `t_j = d_j / V` (s) at speed `speed` (m/s).
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] naming `speed` unless finite and > 0.
    pub fn lags(&self, speed: f64) -> Result<Vec<f64>> {
        crate::error::positive("speed", speed)?;
        Ok(self.contacts.iter().map(|c| c.distance / speed).collect())
    }

    /// The contacts' track coordinates (m) with the reference point at `first` (m): contact `j`
    /// at `first + d_j`, behind the reference in the direction of increasing track
    /// coordinate (as [`crate::coupled::CoupledModel::new`] places the paper's wheelsets).
    pub fn contact_positions(&self, first: f64) -> Vec<f64> {
        self.contacts.iter().map(|c| first + c.distance).collect()
    }

    /// `K + iω C − ω² M` at `omega` (rad/s).
    pub fn dynamic_stiffness<A: Field>(&self, omega: f64) -> Array2<A> {
        let w2 = omega * omega;
        Array2::from_shape_fn(self.k.dim(), |(i, j)| {
            A::complex(
                re::<A>(self.k[[i, j]] - w2 * self.m[[i, j]]),
                re::<A>(omega * self.c[[i, j]]),
            )
        })
    }

    /// `D(ω) = K + iω C − ω² M + E K_h Eᵀ` at `omega` (rad/s): the vehicle on rigid contact
    /// springs.
    pub fn dynamic_stiffness_on_contacts<A: Field>(&self, omega: f64) -> Array2<A> {
        let mut d = self.dynamic_stiffness::<A>(omega);
        for c in &self.contacts {
            d[[c.dof, c.dof]] += A::from_real(re::<A>(c.stiffness));
        }
        d
    }
}
