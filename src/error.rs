//! The crate's error type.

use thiserror::Error;

/// Everything that can go wrong in `railvib`.
///
/// Bad input is reported at construction with the parameter's name, its value and the allowed
/// range; a numerical failure inside a frequency sweep names the angular frequency.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum Error {
    /// A scalar parameter is outside its allowed range (or is NaN / infinite).
    #[error("invalid parameter `{name}` = {}: must be {allowed}", Num(*value))]
    InvalidParameter {
        /// The parameter's name, as in the API (and scenario files).
        name: &'static str,
        /// The value given.
        value: f64,
        /// The allowed range, in words.
        allowed: &'static str,
    },
    /// A matrix or partition has the wrong shape or structure.
    #[error("invalid input `{name}`: {reason}")]
    InvalidInput {
        /// What was wrong.
        name: &'static str,
        /// Why.
        reason: String,
    },
    /// A dynamic-stiffness matrix (or another system matrix) is numerically singular.
    #[error("singular {what} at omega = {} rad/s", Num(*omega))]
    Singular {
        /// Which matrix.
        what: &'static str,
        /// Angular frequency in rad/s.
        omega: f64,
    },
    /// A result that should be finite is not (the inputs are beyond what can be computed).
    #[error("non-finite {what} at omega = {} rad/s", Num(*omega))]
    NonFinite {
        /// Which quantity.
        what: &'static str,
        /// Angular frequency in rad/s.
        omega: f64,
    },
    /// An answer in the scalar type `scalar` that may be beyond its stated tolerance, refused by
    /// an a-posteriori check (see [`crate::periodic::single`]): what was measured, its value and
    /// the bound it exceeds.
    #[error("{scalar} answer refused at omega = {} rad/s: {what} is {}, beyond the bound {} (it may be beyond {scalar}'s tolerance; use c64)", Num(*omega), Num(*measured), Num(*bound))]
    Precision {
        /// The scalar type, `"c32"` or `"c64"`.
        scalar: &'static str,
        /// Angular frequency in rad/s.
        omega: f64,
        /// What was measured.
        what: &'static str,
        /// Its value (dimensionless).
        measured: f64,
        /// The largest value accepted.
        bound: f64,
    },
    /// A scenario file is invalid: unknown key, bad value or unreadable.
    #[error("{file}{}: `{key}`: {reason}", line.map(|l| format!(":{l}")).unwrap_or_default())]
    Scenario {
        /// The file (or source) name.
        file: String,
        /// The key, `section.name`, or `-` when none applies.
        key: String,
        /// Why it was rejected.
        reason: String,
        /// The 1-based line, where known.
        line: Option<usize>,
    },
    /// An error from LAPACK via ndarray-linalg.
    #[error("LAPACK: {0}")]
    Linalg(#[from] ndarray_linalg::error::LinalgError),
    /// An I/O error where no path is known (the study layer's files report
    /// [`Error::File`] instead).
    #[error("I/O: {0}")]
    Io(#[from] std::io::Error),
    /// A file or folder could not be read, written, renamed or locked: its path, what was being
    /// done, and the system's reason (e.g. "cannot write D/psd.csv: a folder is there, …").
    #[error("cannot {action} {}: {source}", path.display())]
    File {
        /// The file or folder.
        path: std::path::PathBuf,
        /// What was being done, as a verb phrase ("write", "lock the output folder", …).
        action: &'static str,
        /// The system's error.
        source: std::io::Error,
    },
    /// A figure could not be drawn (a failure of the plotting library, not of the numbers).
    #[error("cannot draw the chart `{chart}`: {reason}")]
    Plot {
        /// The chart's title.
        chart: String,
        /// Why.
        reason: String,
    },
    /// A computed result has no usable value (e.g. a PSD whose every value is 0, NaN or
    /// infinite, so that nothing can be drawn on a logarithmic axis): a numerical failure
    /// upstream, named by the result.
    #[error("numerical failure: {what}: {reason}")]
    NoValues {
        /// The result (response and quantity).
        what: String,
        /// What is wrong with its values.
        reason: String,
    },
    /// One case of a sweep failed at run time (`study::Sweep::row`).
    #[error("case {index} ({values}): {source}")]
    Case {
        /// The case's index (0-based, last axis fastest).
        index: usize,
        /// Its axis values, `key = value, …`.
        values: String,
        /// Why it failed.
        source: Box<Error>,
    },
    /// Some cases of a sweep failed at run time; the others were computed and written.
    #[error("{failed} of {total} cases failed; see {} (their rows in the table are NaN)", report.display())]
    CasesFailed {
        /// How many failed.
        failed: usize,
        /// How many cases the table has.
        total: usize,
        /// The file listing each failed case, its axis values and its reason.
        report: std::path::PathBuf,
    },
}

/// A number as every message prints it: the shortest decimal that reads back to the same
/// `f64`, in plain notation when `1e-4 <= |x| < 1e6` (`0.25`, `120000`, `0.0001`) and in
/// exponent notation otherwise (`1e308`, `1e-300`, `5.5e-9`, `1.2e6`); `0`, `-0`, `NaN`,
/// `inf` and `-inf` as Rust prints them. The one rule of every message of the crate.
///
/// ```
/// use railvib::error::Num;
/// assert_eq!(Num(1e308).to_string(), "1e308");
/// assert_eq!(Num(5.5e-9).to_string(), "5.5e-9");
/// assert_eq!(Num(0.25).to_string(), "0.25");
/// assert_eq!(Num(120000.0).to_string(), "120000");
/// assert_eq!(Num(1.2e6).to_string(), "1.2e6");
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Num(pub f64);

impl std::fmt::Display for Num {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let x = self.0;
        let a = x.abs();
        if !x.is_finite() || x == 0.0 || (1e-4..1e6).contains(&a) {
            // Rust's `{}` of an f64 is the shortest round-trip decimal
            write!(f, "{x}")
        } else {
            write!(f, "{x:e}")
        }
    }
}

/// The crate's result type.
pub type Result<T> = std::result::Result<T, Error>;

/// Checks that `value` is finite and strictly positive.
pub(crate) fn positive(name: &'static str, value: f64) -> Result<f64> {
    if value.is_finite() && value > 0.0 {
        Ok(value)
    } else {
        Err(Error::InvalidParameter {
            name,
            value,
            allowed: "finite and > 0",
        })
    }
}

/// Checks that `value` is finite and ≥ 0.
pub(crate) fn non_negative(name: &'static str, value: f64) -> Result<f64> {
    if value.is_finite() && value >= 0.0 {
        Ok(value)
    } else {
        Err(Error::InvalidParameter {
            name,
            value,
            allowed: "finite and >= 0",
        })
    }
}

/// Checks a hysteretic loss angle ν ∈ [0, π/2).
pub(crate) fn loss_angle(name: &'static str, value: f64) -> Result<f64> {
    if value.is_finite() && (0.0..std::f64::consts::FRAC_PI_2).contains(&value) {
        Ok(value)
    } else {
        Err(Error::InvalidParameter {
            name,
            value,
            allowed: "in [0, pi/2) rad",
        })
    }
}
