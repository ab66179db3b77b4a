//! Vertical track-irregularity spectra.
//!
//! Every spectrum is **one-sided**, in SI units: `S_r(Ω)` in m²/(rad/m) against the spatial
//! angular frequency Ω in rad/m (wavelength λ = 2π/Ω). At vehicle speed `V` the temporal PSD
//! seen by a wheel is `S̃(ω) = S_r(ω/V)/V` in m²/(rad/s) (eq. 9).
//!
//! | spectrum | formula | source |
//! |---|---|---|
//! | [`PaperComposite`] | eq. 30, read as in docs/conventions.md | the paper |
//! | [`Fra`] grade 1–6 | `k A_v Ω_c² / (Ω² (Ω² + Ω_c²))` cm²/(rad/m) | FRA (USA) |
//! | [`German`] low / high | `A_v Ω_c² / ((Ω² + Ω_r²)(Ω² + Ω_c²))` m²/(rad/m) | ERRI B176 |
//! | [`Tabulated`] | log–log interpolation of measured points | user data |

use crate::error::{Error, Result};
use std::f64::consts::PI;

/// A one-sided vertical irregularity PSD `S_r(Ω)`, m²/(rad/m), Ω in rad/m.
pub trait IrregularitySpectrum: Send + Sync + std::fmt::Debug {
    /// `S_r(Ω)` in m²/(rad/m) for Ω > 0 rad/m.
    fn psd(&self, wavenumber: f64) -> f64;

    /// Wavenumbers (rad/m) where the spectrum jumps; frequency grids put a point on each side.
    fn breakpoints(&self) -> Vec<f64> {
        Vec::new()
    }

    /// A short name for reports.
    fn name(&self) -> String;

    /// The wavenumbers `(Ω_min, Ω_max)` (rad/m) over which the spectrum is valid, when its
    /// source states them; outside, it is an extrapolation (runs warn). `None`: no range stated.
    fn valid_wavenumbers(&self) -> Option<(f64, f64)> {
        None
    }

    /// The temporal PSD at vehicle speed `speed` (m/s): `S̃(ω) = S_r(ω/V)/V`, m²/(rad/s) (eq. 9).
    fn temporal_psd(&self, omega: f64, speed: f64) -> f64 {
        self.psd(omega / speed) / speed
    }
}

const CM2: f64 = 1e-4;
const MM2: f64 = 1e-6;

/// The paper's composite spectrum (eq. 30), read as in docs/conventions.md:
/// ```text
///   Ω ≤ 2π rad/m:  S = k A_v Ω_c² / (Ω²(Ω² + Ω_c²))  cm²/(rad/m),  k = 0.25, A_v = 0.0339, Ω_c = 0.8245
///   Ω > 2π rad/m:  S = 0.036 (Ω/2π)^−3.15 mm²/(cycle/m)  → ÷ 2π for per rad/m
/// ```
/// The literal unit "mm²/rad/m" of the short-wave part is available as
/// [`PaperComposite::literal`] for the sensitivity study. The composite jumps at Ω = 2π, as the
/// paper's formula does.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PaperComposite {
    /// Read the short-wave part literally per rad/m (no ÷2π).
    pub literal_short_wave_unit: bool,
}

impl PaperComposite {
    /// The reading of docs/conventions.md (short-wave part per cycle/m, converted to per rad/m).
    pub fn new() -> Self {
        Self {
            literal_short_wave_unit: false,
        }
    }
    /// The literal reading ("mm²/rad/m"), for the sensitivity study only.
    pub fn literal() -> Self {
        Self {
            literal_short_wave_unit: true,
        }
    }
}

impl Default for PaperComposite {
    fn default() -> Self {
        Self::new()
    }
}

impl IrregularitySpectrum for PaperComposite {
    fn psd(&self, om: f64) -> f64 {
        if om <= 2.0 * PI {
            let (k, av, oc) = (0.25, 0.0339, 0.8245);
            k * av * oc * oc / (om * om * (om * om + oc * oc)) * CM2
        } else {
            let per = if self.literal_short_wave_unit {
                1.0
            } else {
                2.0 * PI
            };
            0.036 * (om / (2.0 * PI)).powf(-3.15) * MM2 / per
        }
    }
    fn breakpoints(&self) -> Vec<f64> {
        vec![2.0 * PI]
    }
    /// The long-wave part is FRA grade 6, valid up to 300 m wavelength; the paper states no
    /// short-wave limit for the Chinese part.
    fn valid_wavenumbers(&self) -> Option<(f64, f64)> {
        Some((2.0 * PI / 300.0, f64::INFINITY))
    }
    fn name(&self) -> String {
        if self.literal_short_wave_unit {
            "paper eq. 30 (literal mm2/rad/m)".into()
        } else {
            "paper eq. 30".into()
        }
    }
}

/// FRA (American) track classes 1–6: `S = k A_v Ω_c² / (Ω²(Ω² + Ω_c²))` cm²/(rad/m),
/// `k = 0.25`, `Ω_c = 0.8245` rad/m, `A_v` = 1.2107, 1.0181, 0.6816, 0.5376, 0.2095, 0.0339
/// cm²·rad/m for grades 1…6. Valid for wavelengths of about 1.5–300 m.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Fra {
    grade: u8,
}

/// `A_v` of FRA grades 1–6, cm²·rad/m.
pub const FRA_AV: [f64; 6] = [1.2107, 1.0181, 0.6816, 0.5376, 0.2095, 0.0339];

impl Fra {
    /// FRA grade 1–6.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] for a grade outside 1–6.
    pub fn new(grade: u8) -> Result<Self> {
        if (1..=6).contains(&grade) {
            Ok(Self { grade })
        } else {
            Err(Error::InvalidParameter {
                name: "grade",
                value: grade as f64,
                allowed: "an integer in 1..=6",
            })
        }
    }
    /// The grade.
    pub fn grade(&self) -> u8 {
        self.grade
    }
}

impl IrregularitySpectrum for Fra {
    fn psd(&self, om: f64) -> f64 {
        let (k, oc) = (0.25, 0.8245);
        let av = FRA_AV[(self.grade - 1) as usize];
        k * av * oc * oc / (om * om * (om * om + oc * oc)) * CM2
    }
    fn name(&self) -> String {
        format!("FRA grade {}", self.grade)
    }
    /// Wavelengths 1.5–300 m.
    fn valid_wavenumbers(&self) -> Option<(f64, f64)> {
        Some((2.0 * PI / 300.0, 2.0 * PI / 1.5))
    }
}

/// German (ERRI B176) spectra: `S = A_v Ω_c² / ((Ω² + Ω_r²)(Ω² + Ω_c²))` m²/(rad/m),
/// `Ω_c = 0.8246`, `Ω_r = 0.0206` rad/m, `A_v` = 4.032e-7 (low) or 1.080e-6 (high) m·rad.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum German {
    /// Low interference.
    Low,
    /// High interference.
    High,
}

impl IrregularitySpectrum for German {
    fn psd(&self, om: f64) -> f64 {
        let (oc, or) = (0.8246, 0.0206);
        let av = match self {
            German::Low => 4.032e-7,
            German::High => 1.080e-6,
        };
        av * oc * oc / ((om * om + or * or) * (om * om + oc * oc))
    }
    fn name(&self) -> String {
        match self {
            German::Low => "German low interference".into(),
            German::High => "German high interference".into(),
        }
    }
}

/// A measured spectrum: points `(Ω, S)` with Ω in rad/m ascending, S in m²/(rad/m), interpolated
/// linearly in log–log and extrapolated with the slopes of the end segments.
#[derive(Debug, Clone, PartialEq)]
pub struct Tabulated {
    ln_om: Vec<f64>,
    ln_s: Vec<f64>,
}

impl Tabulated {
    /// From points `(Ω, S)`.
    ///
    /// # Errors
    /// [`Error::InvalidInput`] when there are fewer than 2 points, Ω is not strictly ascending,
    /// or any value is non-finite or ≤ 0.
    pub fn new(points: &[(f64, f64)]) -> Result<Self> {
        if points.len() < 2 {
            return Err(Error::InvalidInput {
                name: "table",
                reason: format!("{} point(s): at least 2 are needed", points.len()),
            });
        }
        for (i, &(o, s)) in points.iter().enumerate() {
            if !(o.is_finite() && o > 0.0 && s.is_finite() && s > 0.0) {
                return Err(Error::InvalidInput {
                    name: "table",
                    reason: format!("row {i}: ({o}, {s}) must be finite and > 0"),
                });
            }
            if i > 0 && o <= points[i - 1].0 {
                return Err(Error::InvalidInput {
                    name: "table",
                    reason: format!("row {i}: wavenumber {o} is not above the previous one"),
                });
            }
        }
        Ok(Self {
            ln_om: points.iter().map(|p| p.0.ln()).collect(),
            ln_s: points.iter().map(|p| p.1.ln()).collect(),
        })
    }
}

impl IrregularitySpectrum for Tabulated {
    fn psd(&self, om: f64) -> f64 {
        let x = om.ln();
        let n = self.ln_om.len();
        let i = match self.ln_om.iter().position(|&v| v > x) {
            Some(0) => 0,
            Some(i) => i - 1,
            None => n - 2,
        }
        .min(n - 2);
        let t = (x - self.ln_om[i]) / (self.ln_om[i + 1] - self.ln_om[i]);
        (self.ln_s[i] + t * (self.ln_s[i + 1] - self.ln_s[i])).exp()
    }
    fn name(&self) -> String {
        format!("tabulated ({} points)", self.ln_om.len())
    }
    /// The table's first and last wavenumber (beyond, the end slopes extrapolate).
    fn valid_wavenumbers(&self) -> Option<(f64, f64)> {
        Some((self.ln_om[0].exp(), self.ln_om[self.ln_om.len() - 1].exp()))
    }
}
