//! What comes out of the coupled system: the transfer matrix from the four irregularity inputs
//! to the 18 outputs, and the responses derived from its rows (eq. 7).

use super::{Solver, FORCE_ROW0, RAIL_ROW0, WHEELS};
use crate::error::{Error, Result};
use crate::scalar::Field;
use crate::vehicle::VEHICLE_DOFS;
use ndarray::Array2;

/// The transfer matrix at one frequency from the four irregularity inputs `r_j` (m) to the 18
/// outputs (rows: 10 vehicle displacements in the order of eq. 18a, 4 wheelset–rail forces in N,
/// 4 rail displacements at the contacts in m).
#[derive(Debug, Clone)]
pub struct Transfer<A: Field> {
    /// Angular frequency, rad/s.
    pub omega: f64,
    /// `OUTPUTS × 4`.
    pub h: Array2<A>,
    /// The algorithm that computed the rail receptance at this frequency.
    pub solver: Solver,
    /// Why the model's planned kernel declined this frequency, when it did (the frequency was
    /// then solved by [`Solver::Lapack`]); `None` when the plan was followed.
    pub fallback: Option<String>,
}

/// As [`Transfer`], on the stack: what the allocation-free paths use.
#[derive(Debug, Clone)]
pub struct TransferArray<A: Field> {
    /// Angular frequency, rad/s.
    pub omega: f64,
    /// `[output][input]`, rows as [`Transfer`].
    pub h: [[A; WHEELS]; super::OUTPUTS],
    /// The algorithm that computed the rail receptance at this frequency.
    pub solver: Solver,
    /// Why the planned kernel declined this frequency, when it did.
    pub fallback: Option<String>,
}

/// The coupled system's complex responses to one harmonic pseudo excitation (eqs 5, 6), from
/// [`super::CoupledModel::pseudo_response`].
#[derive(Debug, Clone)]
pub struct PseudoResponse<A: Field> {
    /// Angular frequency, rad/s.
    pub omega: f64,
    /// `ỹ = H r̃`, one entry per output row (rows as [`Transfer`]; m, rad or N per the
    /// pseudo excitation's m). Auto-PSD of row r: `|ỹ_r|²`; cross-PSD of rows r, s: `ỹ_r* ỹ_s`.
    pub y: [A; super::OUTPUTS],
    /// The algorithm that computed the rail receptance at this frequency.
    pub solver: Solver,
    /// Why the planned kernel declined this frequency, when it did.
    pub fallback: Option<String>,
}

/// One response of the coupled system.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Response {
    /// Vehicle dof `i` (0–9, eq. 18a) displacement, m or rad.
    Displacement(usize),
    /// Vehicle dof velocity, m/s or rad/s.
    Velocity(usize),
    /// Vehicle dof acceleration, m/s² or rad/s² (at the body's centre).
    Acceleration(usize),
    /// Force between wheelset `i` (0–3) and the pair of rails, N.
    WheelsetForce(usize),
    /// Force between one wheel of wheelset `i` and its rail (half the wheelset's), N — what the
    /// paper reports.
    WheelForce(usize),
    /// Rail displacement under wheelset `i`, m.
    RailDisplacement(usize),
}

impl Response {
    /// Car-body vertical acceleration.
    pub const CAR_BODY_ACCELERATION: Response = Response::Acceleration(0);
    /// Bogie-1 vertical acceleration.
    pub const BOGIE1_ACCELERATION: Response = Response::Acceleration(2);
    /// Bogie-2 vertical acceleration.
    pub const BOGIE2_ACCELERATION: Response = Response::Acceleration(4);

    /// Checks the index: vehicle dofs 0–9, wheelsets 0–3.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] naming `response` for an index out of range.
    pub fn validate(&self) -> Result<()> {
        let (i, max) = match *self {
            Response::Displacement(i) | Response::Velocity(i) | Response::Acceleration(i) => {
                (i, VEHICLE_DOFS)
            }
            Response::WheelsetForce(i)
            | Response::WheelForce(i)
            | Response::RailDisplacement(i) => (i, WHEELS),
        };
        if i < max {
            Ok(())
        } else {
            Err(Error::InvalidParameter {
                name: "response",
                value: i as f64,
                allowed: "a vehicle dof index 0..=9 or a wheelset index 0..=3",
            })
        }
    }

    /// Output row of the [`Transfer`] it derives from.
    pub fn row(&self) -> usize {
        match *self {
            Response::Displacement(i) | Response::Velocity(i) | Response::Acceleration(i) => i,
            Response::WheelsetForce(i) | Response::WheelForce(i) => FORCE_ROW0 + i,
            Response::RailDisplacement(i) => RAIL_ROW0 + i,
        }
    }

    /// Factor on the auto-PSD of its row: ω² (velocity, eq. 7), ω⁴ (acceleration, eq. 7),
    /// 1/4 (per-wheel force), else 1.
    pub fn psd_factor(&self, omega: f64) -> f64 {
        match self {
            Response::Velocity(_) => omega * omega,
            Response::Acceleration(_) => omega.powi(4),
            Response::WheelForce(_) => 0.25,
            _ => 1.0,
        }
    }

    /// Unit of the response.
    pub fn unit(&self) -> &'static str {
        let rot = matches!(self, Response::Displacement(i) | Response::Velocity(i) | Response::Acceleration(i) if [1, 3, 5].contains(i));
        match (self, rot) {
            (Response::Displacement(_), false) | (Response::RailDisplacement(_), _) => "m",
            (Response::Displacement(_), true) => "rad",
            (Response::Velocity(_), false) => "m/s",
            (Response::Velocity(_), true) => "rad/s",
            (Response::Acceleration(_), false) => "m/s^2",
            (Response::Acceleration(_), true) => "rad/s^2",
            (Response::WheelsetForce(_), _) | (Response::WheelForce(_), _) => "N",
        }
    }

    /// A human-readable name.
    pub fn name(&self) -> String {
        const DOF: [&str; 10] = [
            "car-body bounce",
            "car-body pitch",
            "bogie-1 bounce",
            "bogie-1 pitch",
            "bogie-2 bounce",
            "bogie-2 pitch",
            "wheelset-1",
            "wheelset-2",
            "wheelset-3",
            "wheelset-4",
        ];
        let dof = |i: usize| DOF.get(i).copied().unwrap_or("?");
        match *self {
            Response::Displacement(i) => format!("{} displacement", dof(i)),
            Response::Velocity(i) => format!("{} velocity", dof(i)),
            Response::Acceleration(i) => format!("{} acceleration", dof(i)),
            Response::WheelsetForce(i) => format!("wheelset-{} wheel-rail force", i + 1),
            Response::WheelForce(i) => format!("wheel-{} wheel-rail force per wheel", i + 1),
            Response::RailDisplacement(i) => format!("rail displacement under wheelset {}", i + 1),
        }
    }
}
