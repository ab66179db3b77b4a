//! A [`LinearVehicle`] as (de)serialisable data (feature `serde`), and read from TOML (feature
//! `study`). Unknown keys are refused at every level.
//!
//! ```toml
//! mass = [[1000.0, 0.0], [0.0, 200.0]]          # kg (kg·m² for a pitch)
//! damping = [[0.0, 0.0], [0.0, 0.0]]            # N·s/m
//! stiffness = [[1e6, -1e6], [-1e6, 1e6]]        # N/m
//!
//! [[contacts]]
//! dof = 1
//! distance = 0.0        # m behind the vehicle's reference point
//! stiffness = 1.2e9     # N/m
//! rail = "both_as_one"  # optional, the only rail model so far
//!
//! [[outputs]]
//! name = "body acceleration"
//! dofs = [{ dof = 0, coefficient = 1.0 }]
//! quantity = "acceleration"   # displacement | velocity | acceleration
//! unit = "m/s^2"              # optional (default: the translation's unit)
//!
//! [[outputs]]
//! name = "wheel force"
//! contact = 0
//! scale = 0.5                 # optional, default 1
//!
//! [static_loads]              # either gravity and vertical, or given (N per contact)
//! gravity = 9.81
//! vertical = [1.0, 1.0]
//!
//! [body_ends]                 # optional: where couplers attach
//! front = [{ dof = 0, coefficient = 1.0 }]
//! rear = [{ dof = 0, coefficient = 1.0 }]
//! ```

use super::linear::{
    BodyEnds, Combination, Contact, LinearVehicle, Output, Quantity, Rail, StaticLoads,
};
use crate::error::{Error, Result};
use ndarray::Array2;
use serde::{Deserialize, Serialize};

/// One term `coefficient × u_dof` of a combination.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TermSpec {
    /// The dof, `0..n`.
    pub dof: usize,
    /// Its coefficient (m/m, or m/rad for a pitch).
    pub coefficient: f64,
}

/// A contact as data ([`Contact`]).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ContactSpec {
    /// The dof the contact spring acts on.
    pub dof: usize,
    /// Distance behind the vehicle's reference point, m.
    pub distance: f64,
    /// Contact stiffness, N/m.
    pub stiffness: f64,
    /// The rail (default: both rails as one beam).
    #[serde(default)]
    pub rail: Rail,
}

/// An output as data: either `dofs` and `quantity` (a motion) or `contact` (and `scale`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OutputSpec {
    /// The output's name.
    pub name: String,
    /// A motion: its combination.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub dofs: Option<Vec<TermSpec>>,
    /// A motion: which derivative.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub quantity: Option<Quantity>,
    /// A contact force: the contact index.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub contact: Option<usize>,
    /// A contact force: its factor (default 1).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub scale: Option<f64>,
    /// The unit (default: m, m/s, m/s² for a motion; N for a force).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub unit: Option<String>,
}

/// The static loads as data: `gravity` and `vertical`, or `given`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StaticLoadsSpec {
    /// Gravity, m/s².
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub gravity: Option<f64>,
    /// The rigid vertical translation, one entry per dof.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub vertical: Option<Vec<f64>>,
    /// Given loads, N per contact.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub given: Option<Vec<f64>>,
}

/// The body ends as data.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BodyEndsSpec {
    /// The front end.
    pub front: Vec<TermSpec>,
    /// The rear end.
    pub rear: Vec<TermSpec>,
}

/// A [`LinearVehicle`] as data (module docs for the TOML form).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LinearVehicleSpec {
    /// `M`, rows, kg or kg·m².
    pub mass: Vec<Vec<f64>>,
    /// `C`, rows, N·s/m.
    pub damping: Vec<Vec<f64>>,
    /// `K`, rows, N/m.
    pub stiffness: Vec<Vec<f64>>,
    /// The contacts.
    pub contacts: Vec<ContactSpec>,
    /// The outputs.
    #[serde(default)]
    pub outputs: Vec<OutputSpec>,
    /// The static loads.
    pub static_loads: StaticLoadsSpec,
    /// The body ends, if any.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub body_ends: Option<BodyEndsSpec>,
}

fn matrix(name: &'static str, rows: &[Vec<f64>]) -> Result<Array2<f64>> {
    let n = rows.len();
    if let Some((i, r)) = rows.iter().enumerate().find(|(_, r)| r.len() != n) {
        return Err(Error::InvalidInput {
            name,
            reason: format!(
                "row {i} has {} entries (must be {n}: a square matrix)",
                r.len()
            ),
        });
    }
    Ok(Array2::from_shape_fn((n, n), |(i, j)| rows[i][j]))
}

fn combination(terms: &[TermSpec]) -> Combination {
    terms.iter().map(|t| (t.dof, t.coefficient)).collect()
}

fn output(r: usize, o: &OutputSpec) -> Result<Output> {
    let bad = |reason: String| Error::InvalidInput {
        name: "outputs",
        reason: format!("output {r} ({}): {reason}", o.name),
    };
    let mut out = match (&o.dofs, o.quantity, o.contact) {
        (Some(d), Some(q), None) if o.scale.is_none() => Output::motion(o.name.clone(), combination(d), q),
        (None, None, Some(c)) => Output::contact_force(o.name.clone(), c, o.scale.unwrap_or(1.0)),
        _ => {
            return Err(bad(
                "give either `dofs` and `quantity` (a motion) or `contact` and optionally `scale` (a contact force)".into(),
            ))
        }
    };
    if let Some(u) = &o.unit {
        out.unit = u.clone();
    }
    Ok(out)
}

fn static_loads(s: &StaticLoadsSpec) -> Result<StaticLoads> {
    match (s.gravity, &s.vertical, &s.given) {
        (Some(g), Some(v), None) => Ok(StaticLoads::Equilibrium {
            gravity: g,
            vertical: v.clone(),
        }),
        (None, None, Some(p)) => Ok(StaticLoads::Given(p.clone())),
        _ => Err(Error::InvalidInput {
            name: "static_loads",
            reason: "give either `gravity` and `vertical` (the equilibrium on a rigid track) or `given` (N per contact)".into(),
        }),
    }
}

impl LinearVehicleSpec {
    /// Validates the data into a vehicle.
    ///
    /// # Errors
    /// [`Error::InvalidInput`] naming the key (`mass`, `damping`, `stiffness`, `contacts`,
    /// `outputs`, `static_loads`, `body_ends`) with what is wrong; as [`LinearVehicle::new`].
    pub fn build(&self) -> Result<LinearVehicle> {
        let contacts = self
            .contacts
            .iter()
            .map(|c| Contact {
                dof: c.dof,
                distance: c.distance,
                stiffness: c.stiffness,
                rail: c.rail,
            })
            .collect();
        let outputs = self
            .outputs
            .iter()
            .enumerate()
            .map(|(r, o)| output(r, o))
            .collect::<Result<Vec<_>>>()?;
        let v = LinearVehicle::new(
            matrix("mass", &self.mass)?,
            matrix("damping", &self.damping)?,
            matrix("stiffness", &self.stiffness)?,
            contacts,
            outputs,
            static_loads(&self.static_loads)?,
        )?;
        match &self.body_ends {
            Some(e) => v.with_body_ends(BodyEnds {
                front: combination(&e.front),
                rear: combination(&e.rear),
            }),
            None => Ok(v),
        }
    }
}

/// Reads a vehicle from TOML text (module docs), `source` naming it in errors.
///
/// # Errors
/// [`Error::Scenario`] naming `source`, the line and the parser's reason (an unknown key is
/// named there); then as [`LinearVehicleSpec::build`].
#[cfg(feature = "study")]
pub fn from_toml(source: &str, text: &str) -> Result<LinearVehicle> {
    let spec: LinearVehicleSpec = toml::from_str(text).map_err(|e| Error::Scenario {
        file: source.to_string(),
        key: "vehicle".into(),
        reason: e.message().to_string(),
        line: e.span().map(|s| {
            text.as_bytes()[..s.start.min(text.len())]
                .iter()
                .filter(|&&b| b == b'\n')
                .count()
                + 1
        }),
    })?;
    spec.build()
}
