//! The periodic ballasted track of the paper's Section 4.2, built on [`crate::periodic`].
//!
//! One cell is one sleeper span of length `l`: the pair of rails as a single beam (flexural
//! rigidity `EI`, mass per length `m_r`; Euler–Bernoulli in the paper, Rayleigh or Timoshenko by
//! [`TrackParams::rail_model`], see [`rail`]), discretised by `elements_per_span` elements (1
//! Hermite element in the paper), resting at its right-hand node on a railpad `k_p`, a
//! sleeper `m_s`, ballast stiffness `k_b`, a ballast mass `m_b` and the subgrade `k_f`.
//! With one element the cell has the paper's 6 dofs `(w_a, θ_a, w_b, θ_b, u_s, u_b)` and
//! ```text
//!   K = [ 12EI/l³  6EI/l²  −12EI/l³      6EI/l²              ]
//!       [ 6EI/l²   4EI/l   −6EI/l²       2EI/l               ]
//!       [−12EI/l³ −6EI/l²   12EI/l³+k_p −6EI/l²  −k_p         ]
//!       [ 6EI/l²   2EI/l   −6EI/l²       4EI/l               ]
//!       [                  −k_p                 k_p+k_b  −k_b ]
//!       [                                       −k_b   k_b+k_f]
//!   M = diag( (m_r l/420)[156 22l 54 −13l; 22l 4l² 13l −3l²; 54 13l 156 −22l; −13l −3l² −22l 4l²],
//!             m_s, m_b )
//! ```
//! (the factor `l` of the consistent mass is missing in the paper's print). Hysteretic damping
//! `e^{iν}` multiplies the whole `K` (eq. 16); [`Damping::Viscous`] replaces it by
//! `K cos ν + iω K sin ν / ω_ref`.
//!
//! The track coordinate `x` (m) runs along the rail; cell `c` covers `[c l, (c+1) l)`, and its
//! left face `x = c l` is over a sleeper (the sleeper of cell `c − 1`).

pub mod fem;
pub mod pattern;
pub mod rail;

pub use rail::{RailElement, RailModel, RailSection};

use crate::error::{positive, Error, Result};
use crate::periodic::{ChainPoint, InfiniteChain, Partition, PeriodicCell};
use crate::scalar::{re, Field};
use ndarray::{Array1, Array2};

/// Defaults of the paper's Table 2 (SI units).
pub mod defaults {
    /// Mass of the pair of rails per unit length `m_r`, kg/m (Table 2).
    pub const RAIL_MASS_PER_LENGTH: f64 = 121.28;
    /// Bending stiffness of the pair of rails `EI`, N·m² (Table 2).
    pub const RAIL_BENDING_STIFFNESS: f64 = 13.25e6;
    /// Sleeper mass `m_s`, kg (Table 2).
    pub const SLEEPER_MASS: f64 = 237.0;
    /// Ballast mass per sleeper `m_b`, kg (Table 2).
    pub const BALLAST_MASS: f64 = 1365.2;
    /// Railpad stiffness `k_p` (both rails of one sleeper), N/m (Table 2).
    pub const RAILPAD_STIFFNESS: f64 = 15.6e7;
    /// Ballast stiffness `k_b`, N/m (Table 2).
    pub const BALLAST_STIFFNESS: f64 = 4.8e8;
    /// Subgrade stiffness `k_f`, N/m (Table 2).
    pub const SUBGRADE_STIFFNESS: f64 = 13e7;
    /// Sleeper spacing `l`, m (Table 2).
    pub const SLEEPER_SPACING: f64 = 0.54;
    /// Hysteretic loss angle ν of the track, rad (Section 6: 0.2 for Figs 5–7 and 9).
    pub const LOSS_ANGLE: f64 = 0.2;
    /// Beam elements per sleeper span (the paper: 1).
    pub const ELEMENTS_PER_SPAN: usize = 1;
    /// Reference frequency of viscous track damping, Hz (where it equals the hysteretic).
    pub const DAMPING_REFERENCE_HZ: f64 = 50.0;
    /// Shear stiffness `κGA` of the pair of rails, N: two UIC60 rails (Thompson, *Railway
    /// Noise and Vibration*, 2009; used with [`super::RailModel::Timoshenko`] only).
    pub const RAIL_SHEAR_STIFFNESS: f64 = 4.97e8;
    /// Rotary inertia `ρI` of the pair of rails per length, kg·m: two UIC60 rails (as above;
    /// used with [`super::RailModel::Rayleigh`] and [`super::RailModel::Timoshenko`]).
    pub const RAIL_ROTARY_INERTIA: f64 = 0.48;
}

/// How the loss angle ν damps the track's stiffnesses.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize),
    serde(rename_all = "lowercase")
)]
pub enum Damping {
    /// Hysteretic `e^{iν}k` for every stiffness `k` (the paper's eq. 16). Not causal.
    #[default]
    Hysteretic,
    /// Viscous: every stiffness `k` becomes `k cos ν` beside a dashpot `k sin ν / ω_ref`
    /// (`ω_ref = 2π damping_reference_hz`), so that both models agree exactly at `ω_ref`.
    /// Causal: what a time-domain model can use, and here in the frequency domain to compare
    /// like with like.
    Viscous,
}

/// The finest rail mesh accepted: 64 elements per sleeper span (an element of l/64 ≈ 8 mm resolves
/// rail bending far beyond the 5 kHz the envelope covers; finer only costs time).
pub const MAX_ELEMENTS_PER_SPAN: usize = 64;

/// The lowest frequency an analysis takes, Hz (`f_min_hz`, `damping_reference_hz`): a period
/// of 11.6 days, far below any vehicle–track dynamics; the bound keeps `ω²` and the
/// wavenumbers normal numbers (an `f_min_hz` of 1e-320 Hz is subnormal and has lost its digits).
pub const MIN_FREQUENCY_HZ: f64 = 1e-6;

/// The highest frequency an analysis takes, Hz (`f_max_hz`, `damping_reference_hz`).
pub const MAX_FREQUENCY_HZ: f64 = 1e5;

/// Track parameters (the paper's Table 2), SI units.
///
/// | field | symbol | unit | default | source |
/// |---|---|---|---|---|
/// | `rail_mass_per_length` | m_r | kg/m | 121.28 | Table 2 |
/// | `rail_bending_stiffness` | EI | N·m² | 13.25e6 | Table 2 |
/// | `sleeper_mass` | m_s | kg | 237 | Table 2 |
/// | `ballast_mass` | m_b | kg | 1365.2 | Table 2 |
/// | `railpad_stiffness` | k_p | N/m | 15.6e7 | Table 2 |
/// | `ballast_stiffness` | k_b | N/m | 4.8e8 | Table 2 |
/// | `subgrade_stiffness` | k_f | N/m | 13e7 | Table 2 |
/// | `sleeper_spacing` | l | m | 0.54 | Table 2 |
/// | `loss_angle` | ν | rad | 0.2 | Section 6 |
/// | `elements_per_span` | – | – | 1 | Section 4.2 |
/// | `damping` | – | – | `Hysteretic` | Section 4.2 (eq. 16); `Viscous` beyond the paper |
/// | `damping_reference_hz` | f_ref | Hz | 50 | where viscous equals hysteretic |
///
/// All masses, stiffnesses, the spacing and `damping_reference_hz` must be finite and > 0;
/// ν in [0, π/2);
/// `elements_per_span` in 1..=64; and the cell's matrices must be representable in `f64`
/// (`12 EI / l_e³`, `m_r l_e³`, `k_p + k_b`, `k_b + k_f`, `2π f_ref` finite,
/// `l_e = l / elements_per_span`).
///
/// ```
/// use railvib::track::{defaults, TrackParams};
/// let p = TrackParams::default();
/// assert_eq!(p.sleeper_spacing, defaults::SLEEPER_SPACING);
/// assert_eq!(p.elements_per_span, 1);
/// ```
///
/// With the `serde` feature it (de)serialises with every field optional (absent fields take the
/// defaults above) and unknown fields refused: the `[track]` section of a scenario file.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize),
    serde(default, deny_unknown_fields)
)]
pub struct TrackParams {
    /// Mass of the pair of rails per length `m_r`, kg/m.
    pub rail_mass_per_length: f64,
    /// Bending stiffness of the pair of rails `EI`, N·m².
    pub rail_bending_stiffness: f64,
    /// Sleeper mass `m_s`, kg.
    pub sleeper_mass: f64,
    /// Ballast mass per sleeper `m_b`, kg.
    pub ballast_mass: f64,
    /// Railpad stiffness per sleeper `k_p`, N/m.
    pub railpad_stiffness: f64,
    /// Ballast stiffness per sleeper `k_b`, N/m.
    pub ballast_stiffness: f64,
    /// Subgrade stiffness per sleeper `k_f`, N/m.
    pub subgrade_stiffness: f64,
    /// Sleeper spacing `l`, m.
    pub sleeper_spacing: f64,
    /// Hysteretic loss angle ν, rad.
    pub loss_angle: f64,
    /// Rail elements per sleeper span.
    pub elements_per_span: usize,
    /// The rail's beam theory (default Euler–Bernoulli, the paper's).
    pub rail_model: RailModel,
    /// Shear stiffness `κGA` of the pair of rails, N (default 4.97e8; Timoshenko only).
    pub rail_shear_stiffness: f64,
    /// Rotary inertia `ρI` of the pair of rails per length, kg·m (default 0.48; Rayleigh and
    /// Timoshenko).
    pub rail_rotary_inertia: f64,
    /// How a span is discretised (default finite elements).
    pub rail_element: RailElement,
    /// Hysteretic or viscous damping of the stiffnesses.
    pub damping: Damping,
    /// The frequency where viscous damping equals the hysteretic, Hz (used with
    /// [`Damping::Viscous`]).
    pub damping_reference_hz: f64,
}

impl Default for TrackParams {
    fn default() -> Self {
        use defaults::*;
        Self {
            rail_mass_per_length: RAIL_MASS_PER_LENGTH,
            rail_bending_stiffness: RAIL_BENDING_STIFFNESS,
            sleeper_mass: SLEEPER_MASS,
            ballast_mass: BALLAST_MASS,
            railpad_stiffness: RAILPAD_STIFFNESS,
            ballast_stiffness: BALLAST_STIFFNESS,
            subgrade_stiffness: SUBGRADE_STIFFNESS,
            sleeper_spacing: SLEEPER_SPACING,
            loss_angle: LOSS_ANGLE,
            elements_per_span: ELEMENTS_PER_SPAN,
            rail_model: RailModel::EulerBernoulli,
            rail_shear_stiffness: RAIL_SHEAR_STIFFNESS,
            rail_rotary_inertia: RAIL_ROTARY_INERTIA,
            rail_element: RailElement::Finite,
            damping: Damping::Hysteretic,
            damping_reference_hz: DAMPING_REFERENCE_HZ,
        }
    }
}

impl TrackParams {
    /// Checks every parameter.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] naming the first bad field.
    pub fn validate(&self) -> Result<()> {
        positive("rail_mass_per_length", self.rail_mass_per_length)?;
        positive("rail_bending_stiffness", self.rail_bending_stiffness)?;
        positive("sleeper_mass", self.sleeper_mass)?;
        positive("ballast_mass", self.ballast_mass)?;
        positive("railpad_stiffness", self.railpad_stiffness)?;
        positive("ballast_stiffness", self.ballast_stiffness)?;
        positive("subgrade_stiffness", self.subgrade_stiffness)?;
        positive("sleeper_spacing", self.sleeper_spacing)?;
        crate::error::loss_angle("loss_angle", self.loss_angle)?;
        positive("damping_reference_hz", self.damping_reference_hz)?;
        if !(MIN_FREQUENCY_HZ..=MAX_FREQUENCY_HZ).contains(&self.damping_reference_hz) {
            return Err(Error::InvalidParameter {
                name: "damping_reference_hz",
                value: self.damping_reference_hz,
                allowed: "in [1e-6, 1e5] Hz (the frequencies an analysis can take)",
            });
        }
        if self.elements_per_span == 0 || self.elements_per_span > MAX_ELEMENTS_PER_SPAN {
            return Err(Error::InvalidParameter {
                name: "elements_per_span",
                value: self.elements_per_span as f64,
                allowed: "an integer in 1..=64",
            });
        }
        positive("rail_shear_stiffness", self.rail_shear_stiffness)?;
        crate::error::non_negative("rail_rotary_inertia", self.rail_rotary_inertia)?;
        if self.rail_element == RailElement::Exact && self.elements_per_span != 1 {
            return Err(Error::InvalidParameter {
                name: "elements_per_span",
                value: self.elements_per_span as f64,
                allowed: "1 with rail_element = \"exact\" (the exact span is one element)",
            });
        }
        self.representable()
    }

    /// The cell's matrices must be representable: each field is finite on its own, but
    /// `12 EI / l_e³`, the consistent-mass entries `m_r l_e³` and the sums `k_p + k_b`,
    /// `k_b + k_f` of the cell's stiffness must be finite too (`l_e = l / elements_per_span`).
    fn representable(&self) -> Result<()> {
        let le = self.sleeper_spacing / self.elements_per_span as f64;
        let d = Self::default();
        // of the two keys a derived value combines, the one furthest in decades from its
        // default is named (crate::coupled::digits)
        let blame = |a: (&'static str, f64, f64), b: (&'static str, f64, f64)| {
            crate::coupled::digits::furthest(&[a, b])
        };
        let ei = (
            "rail_bending_stiffness",
            self.rail_bending_stiffness,
            d.rail_bending_stiffness,
        );
        let mr = (
            "rail_mass_per_length",
            self.rail_mass_per_length,
            d.rail_mass_per_length,
        );
        let l = ("sleeper_spacing", self.sleeper_spacing, d.sleeper_spacing);
        let kp = (
            "railpad_stiffness",
            self.railpad_stiffness,
            d.railpad_stiffness,
        );
        let kb = (
            "ballast_stiffness",
            self.ballast_stiffness,
            d.ballast_stiffness,
        );
        let kf = (
            "subgrade_stiffness",
            self.subgrade_stiffness,
            d.subgrade_stiffness,
        );
        let (n_ei, v_ei) = blame(ei, l);
        let (n_mr, v_mr) = blame(mr, l);
        let (n_kp, v_kp) = blame(kp, kb);
        let (n_kf, v_kf) = blame(kf, kb);
        let checks = [
            (
                n_ei,
                v_ei,
                12.0 * self.rail_bending_stiffness / le.powi(3),
                "finite, > 0 and such that 12 EI / l_e^3 is finite (l_e = l / elements_per_span; of EI and l, the one furthest in decades from its default is named)",
            ),
            (
                n_mr,
                v_mr,
                156.0 * self.rail_mass_per_length * le.max(le.powi(3)),
                "finite, > 0 and such that the element masses m_r l_e and m_r l_e^3 are finite (of m_r and l, the one furthest in decades from its default is named)",
            ),
            (
                n_kp,
                v_kp,
                self.railpad_stiffness + self.ballast_stiffness,
                "finite, > 0 and such that k_p + k_b is finite (of the two, the one furthest in decades from its default is named)",
            ),
            (
                n_kf,
                v_kf,
                self.ballast_stiffness + self.subgrade_stiffness,
                "finite, > 0 and such that k_b + k_f is finite (of the two, the one furthest in decades from its default is named)",
            ),
            (
                "damping_reference_hz",
                self.damping_reference_hz,
                2.0 * std::f64::consts::PI * self.damping_reference_hz,
                "finite, > 0 and such that 2 pi f is finite",
            ),
        ];
        for (name, value, derived, allowed) in checks {
            if !derived.is_finite() {
                return Err(Error::InvalidParameter {
                    name,
                    value,
                    allowed,
                });
            }
        }
        // the rail element's polynomials in φ = 12 EI/(κGA l_e²) and its rotary mass ρI/l_e,
        // ρI l_e (rail::element_matrices)
        let phi = 12.0 * self.rail_bending_stiffness / (self.rail_shear_stiffness * le * le);
        if self.rail_model == RailModel::Timoshenko && !(70.0 * phi * phi).is_finite() {
            return Err(Error::InvalidParameter {
                name: "rail_shear_stiffness",
                value: self.rail_shear_stiffness,
                allowed:
                    "finite, > 0 and such that phi = 12 EI / (kGA l_e^2) and 70 phi^2 are finite",
            });
        }
        let ri = self.rail_rotary_inertia;
        if self.rail_model != RailModel::EulerBernoulli
            && !((36.0 * ri / le).is_finite() && (10.0 * ri * le).is_finite())
        {
            return Err(Error::InvalidParameter {
                name: "rail_rotary_inertia",
                value: ri,
                allowed: "finite, >= 0 and such that 36 rhoI / l_e and 10 rhoI l_e are finite",
            });
        }
        Ok(())
    }

    /// The rail's section as its beam theory sees it.
    pub fn rail_section(&self) -> RailSection {
        RailSection::new(
            self.rail_model,
            self.rail_bending_stiffness,
            self.rail_mass_per_length,
            self.rail_shear_stiffness,
            self.rail_rotary_inertia,
        )
    }

    /// Same parameters with another loss angle.
    pub fn with_loss_angle(mut self, nu: f64) -> Self {
        self.loss_angle = nu;
        self
    }
}

/// Stiffness of an Euler–Bernoulli beam element of length `l`, dofs `(w1, θ1, w2, θ2)`.
pub fn beam_stiffness(ei: f64, l: f64) -> [[f64; 4]; 4] {
    let (a, b, c, d) = (
        12.0 * ei / l.powi(3),
        6.0 * ei / l.powi(2),
        4.0 * ei / l,
        2.0 * ei / l,
    );
    [[a, b, -a, b], [b, c, -b, d], [-a, -b, a, -b], [b, d, -b, c]]
}

/// Consistent mass of an Euler–Bernoulli beam element, `(m l/420)[…]` (Section 4.2).
pub fn beam_mass(m: f64, l: f64) -> [[f64; 4]; 4] {
    let f = m * l / 420.0;
    [
        [156.0 * f, 22.0 * l * f, 54.0 * f, -13.0 * l * f],
        [
            22.0 * l * f,
            4.0 * l * l * f,
            13.0 * l * f,
            -3.0 * l * l * f,
        ],
        [54.0 * f, 13.0 * l * f, 156.0 * f, -22.0 * l * f],
        [
            -13.0 * l * f,
            -3.0 * l * l * f,
            -22.0 * l * f,
            4.0 * l * l * f,
        ],
    ]
}

/// Hermite shape functions `N(ξ)` of a beam element of length `l` (eq. 19): the deflection at
/// `ξ ∈ [0, l]` is `N(ξ)ᵀ (w1, θ1, w2, θ2)`.
pub fn shape_functions(xi: f64, l: f64) -> [f64; 4] {
    let s = xi / l;
    let (s2, s3) = (s * s, s * s * s);
    [
        1.0 - 3.0 * s2 + 2.0 * s3,
        l * (s - 2.0 * s2 + s3),
        3.0 * s2 - 2.0 * s3,
        l * (s3 - s2),
    ]
}

/// The stiffness and mass of one track cell (real, SI), dofs in the order
/// `(w_0, θ_0, w_1, θ_1, …, w_ne, θ_ne, u_sleeper, u_ballast)`; the pad is under node `ne`.
/// The rail elements are [`rail::element_matrices`] of the track's [`RailSection`] (the
/// Hermite element of [`beam_stiffness`] and [`beam_mass`] for Euler–Bernoulli).
pub fn cell_matrices(p: &TrackParams) -> (Array2<f64>, Array2<f64>) {
    cell_matrices_with(p, true)
}

/// [`cell_matrices`], with the rail elements or without them (the supports alone, for the
/// exact span added per frequency).
fn cell_matrices_with(p: &TrackParams, rail: bool) -> (Array2<f64>, Array2<f64>) {
    let ne = p.elements_per_span;
    let le = p.sleeper_spacing / ne as f64;
    let nd = 2 * (ne + 1) + 2;
    let mut k = Array2::<f64>::zeros((nd, nd));
    let mut m = Array2::<f64>::zeros((nd, nd));
    let (ke, me) = rail::element_matrices(&p.rail_section(), le);
    for e in (0..ne).filter(|_| rail) {
        for r in 0..4 {
            for c in 0..4 {
                k[[2 * e + r, 2 * e + c]] += ke[r][c];
                m[[2 * e + r, 2 * e + c]] += me[r][c];
            }
        }
    }
    let (wb, s, b) = (2 * ne, nd - 2, nd - 1);
    let (kp, kb, kf) = (
        p.railpad_stiffness,
        p.ballast_stiffness,
        p.subgrade_stiffness,
    );
    k[[wb, wb]] += kp;
    k[[wb, s]] -= kp;
    k[[s, wb]] -= kp;
    k[[s, s]] += kp + kb;
    k[[s, b]] -= kb;
    k[[b, s]] -= kb;
    k[[b, b]] += kb + kf;
    m[[s, s]] += p.sleeper_mass;
    m[[b, b]] += p.ballast_mass;
    (k, m)
}

/// The infinite periodic track: a validated [`TrackParams`] and its [`PeriodicCell`].
#[derive(Debug, Clone)]
pub struct Track<A: Field> {
    params: TrackParams,
    cell: PeriodicCell<A>,
}

impl<A: Field> Track<A> {
    /// Builds the periodic track.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] for any parameter out of range (see [`TrackParams`]).
    ///
    /// ```
    /// use railvib::{c64, track::{Track, TrackParams}};
    /// let track = Track::<c64>::new(&TrackParams::default()).unwrap();
    /// assert_eq!(track.cell().dofs(), 6);
    /// ```
    pub fn new(params: &TrackParams) -> Result<Self> {
        params.validate()?;
        let exact = params.rail_element == RailElement::Exact;
        let (k, m) = cell_matrices_with(params, !exact);
        let ne = params.elements_per_span;
        let nd = k.nrows();
        let mut interior: Vec<usize> = (2..2 * ne).collect();
        interior.extend([nd - 2, nd - 1]);
        let part = Partition {
            left: vec![0, 1],
            right: vec![2 * ne, 2 * ne + 1],
            interior,
        };
        let cell = PeriodicCell::new(
            k.mapv(re::<A>),
            m.mapv(re::<A>),
            re::<A>(params.loss_angle),
            part,
        )?
        .with_double_data(&k, &m)?;
        let cell = match params.damping {
            Damping::Hysteretic => cell,
            Damping::Viscous => {
                cell.with_viscous_damping(2.0 * std::f64::consts::PI * params.damping_reference_hz)?
            }
        };
        let cell = if exact {
            cell.with_exact_span(std::sync::Arc::new(rail::ExactRailSpan {
                section: params.rail_section(),
                length: params.sleeper_spacing,
            }))?
        } else {
            cell
        };
        Ok(Self {
            params: *params,
            cell,
        })
    }

    /// The parameters.
    pub fn params(&self) -> &TrackParams {
        &self.params
    }

    /// The periodic cell.
    pub fn cell(&self) -> &PeriodicCell<A> {
        &self.cell
    }

    /// The cell index and the offset ξ ∈ [0, l) of track coordinate `x` (m).
    pub fn locate(&self, x: f64) -> (i64, f64) {
        let l = self.params.sleeper_spacing;
        let c = (x / l).floor();
        let xi = (x - c * l).clamp(0.0, l);
        (c as i64, xi)
    }

    /// The rail point at track coordinate `x` (m): shape functions of the element containing it,
    /// on the cell's dofs.
    pub fn rail_point(&self, x: f64) -> ChainPoint<A> {
        let (c, xi) = self.locate(x);
        self.rail_point_in_cell(c, xi)
    }

    /// The rail point at offset `xi` ∈ [0, l] (m) from the left face of cell `cell`.
    pub fn rail_point_in_cell(&self, cell: i64, xi: f64) -> ChainPoint<A> {
        if self.params.rail_element == RailElement::Exact {
            return self.cell.exact_point(cell, xi);
        }
        let v = self.rail_shape(xi).mapv(re::<A>);
        self.cell.point(cell, v.view())
    }

    /// The rail's shape vector at offset `xi` ∈ [0, l] (m) in a cell, over the cell's dofs in
    /// their original order: the shape functions of the element containing `xi` (Hermite's
    /// for Euler–Bernoulli and Rayleigh, [`rail::element_shape`] for Timoshenko).
    pub fn rail_shape(&self, xi: f64) -> Array1<f64> {
        let ne = self.params.elements_per_span;
        let le = self.params.sleeper_spacing / ne as f64;
        let e = ((xi / le).floor().max(0.0) as usize).min(ne - 1);
        let n = rail::element_shape(&self.params.rail_section(), xi - e as f64 * le, le);
        let mut v = Array1::<f64>::zeros(self.cell.dofs());
        for (j, nj) in n.iter().enumerate() {
            v[2 * e + j] = *nj;
        }
        v
    }

    /// Solves the infinite track at angular frequency `omega` (rad/s).
    ///
    /// # Errors
    /// See [`PeriodicCell::solve`].
    pub fn solve(&self, omega: f64) -> Result<InfiniteChain<A>> {
        crate::error::non_negative("omega", omega)?;
        self.solve_unchecked(omega)
    }

    /// [`solve`](Self::solve) for an `omega` the caller has validated.
    pub(crate) fn solve_unchecked(&self, omega: f64) -> Result<InfiniteChain<A>> {
        self.cell.solve_unchecked(re::<A>(omega))
    }

    /// Point receptance of the rail (m/N) at track coordinate `x` at angular frequency `omega`.
    ///
    /// # Errors
    /// See [`PeriodicCell::solve`].
    pub fn point_receptance(&self, x: f64, omega: f64) -> Result<A> {
        let chain = self.solve(omega)?;
        let p = chain.prepare(&self.rail_point(x));
        let g = chain.receptance(&p, &p);
        if crate::scalar::finite(g) {
            Ok(g)
        } else {
            Err(Error::NonFinite {
                what: "rail point receptance",
                omega,
            })
        }
    }

    /// The moduli of the `n` right-going propagation constants, ascending (the paper's Fig. 4).
    ///
    /// # Errors
    /// See [`PeriodicCell::waves`].
    pub fn propagation_moduli(&self, omega: f64) -> Result<Vec<f64>> {
        crate::error::non_negative("omega", omega)?;
        let w = self.cell.waves(re::<A>(omega))?;
        let mut m: Vec<f64> = w
            .mu()
            .iter()
            .map(|z| crate::scalar::to_f64::<A>(ndarray_linalg::Scalar::abs(*z)))
            .collect();
        m.sort_by(f64::total_cmp);
        if m.iter().all(|v| v.is_finite()) {
            Ok(m)
        } else {
            Err(Error::NonFinite {
                what: "propagation constants",
                omega,
            })
        }
    }
}
