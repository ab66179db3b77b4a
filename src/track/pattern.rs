//! Super-cells: a repeating pattern of sleeper spans, each with its own parameters (railpad,
//! ballast and subgrade stiffness, sleeper and ballast mass, span length; the rail too), as one
//! periodic cell — a voided sleeper every tenth, alternating spacings, any periodic pattern.
//!
//! The cell of a pattern of `N` spans joins the spans' cells ([`super::cell_matrices`]) node to
//! node: its left interface is the rail node over the sleeper at the right end of span `N` of
//! the previous pattern, its right interface the rail node over the sleeper at the right end of
//! span `N`. Pattern coordinate `x = 0` is that sleeper; span `k` (1-based) covers
//! `[x_{k−1}, x_k)` with `x_k = l_1 + … + l_k`, and its sleeper is at `x_k`.
//!
//! Such a cell is long, so its waves are strongly evanescent across it (`|μ_min|` near
//! `0.03^N` at a kilohertz on the paper's track): its transfer matrix cannot be formed in double
//! precision for `N ≳ 5`, and [`crate::periodic::PeriodicCell::solve_by_reduction`] solves it
//! instead.

use super::{cell_matrices, rail, Damping, TrackParams};
use crate::error::{Error, Result};
use crate::periodic::{ChainPoint, Partition, PeriodicCell};
use crate::scalar::{re, Field};
use ndarray::{Array1, Array2};

/// A repeating pattern of spans (module documentation).
#[derive(Debug, Clone, PartialEq)]
pub struct Pattern {
    spans: Vec<TrackParams>,
}

impl Pattern {
    /// The pattern of `spans` (span `k` of the pattern is `spans[k − 1]`, its length that span's
    /// `sleeper_spacing`, its sleeper at its right end).
    ///
    /// # Errors
    /// [`Error::InvalidInput`] naming `spans` for an empty pattern, or spans that differ in loss
    /// angle, damping model, damping reference or rail model (one cell has one damping and
    /// one beam theory); each span's own errors ([`TrackParams::validate`]).
    pub fn new(spans: Vec<TrackParams>) -> Result<Self> {
        let first = *spans.first().ok_or_else(|| Error::InvalidInput {
            name: "spans",
            reason: "a pattern needs at least one span".into(),
        })?;
        for (k, s) in spans.iter().enumerate() {
            s.validate()?;
            if s.rail_element == super::RailElement::Exact {
                return Err(Error::InvalidInput {
                    name: "rail_element",
                    reason: "a pattern takes finite rail elements only (not yet the exact span)"
                        .into(),
                });
            }
            // the same values, bit for bit (one cell has one of each)
            if s.loss_angle.to_bits() != first.loss_angle.to_bits()
                || s.damping != first.damping
                || s.damping_reference_hz.to_bits() != first.damping_reference_hz.to_bits()
                || s.rail_model != first.rail_model
            {
                return Err(Error::InvalidInput {
                    name: "spans",
                    reason: format!(
                        "span {} differs from span 1 in loss_angle, damping, \
                         damping_reference_hz or rail_model: one pattern has one of each",
                        k + 1
                    ),
                });
            }
        }
        Ok(Self { spans })
    }

    /// The pattern of `n` identical spans of `span`.
    ///
    /// # Errors
    /// As [`new`](Self::new).
    pub fn uniform(span: &TrackParams, n: usize) -> Result<Self> {
        Self::new(vec![*span; n])
    }

    /// The spans.
    pub fn spans(&self) -> &[TrackParams] {
        &self.spans
    }

    /// The pattern's length, m.
    pub fn length(&self) -> f64 {
        self.spans.iter().map(|s| s.sleeper_spacing).sum()
    }

    /// The first rail node of each span in the cell's rail numbering, and the total number of
    /// rail nodes.
    fn nodes(&self) -> (Vec<usize>, usize) {
        let mut first = Vec::with_capacity(self.spans.len());
        let mut node = 0;
        for s in &self.spans {
            first.push(node);
            node += s.elements_per_span;
        }
        (first, node + 1)
    }

    /// The periodic cell of the pattern: dofs `(w, θ)` of every rail node from left to right,
    /// then each span's sleeper and ballast.
    ///
    /// # Errors
    /// As [`PeriodicCell::new`].
    pub fn cell<A: Field>(&self) -> Result<PeriodicCell<A>> {
        let (first, nodes) = self.nodes();
        let nr = 2 * nodes;
        let nd = nr + 2 * self.spans.len();
        let mut k = Array2::<f64>::zeros((nd, nd));
        let mut m = Array2::<f64>::zeros((nd, nd));
        for (j, s) in self.spans.iter().enumerate() {
            let (ks, ms) = cell_matrices(s);
            let ns = ks.nrows();
            let rail_dofs = ns - 2;
            // span-local dof → cell dof
            let map = |q: usize| {
                if q < rail_dofs {
                    2 * first[j] + q
                } else {
                    nr + 2 * j + (q - rail_dofs)
                }
            };
            for r in 0..ns {
                for c in 0..ns {
                    k[[map(r), map(c)]] += ks[[r, c]];
                    m[[map(r), map(c)]] += ms[[r, c]];
                }
            }
        }
        let part = Partition {
            left: vec![0, 1],
            right: vec![nr - 2, nr - 1],
            interior: (2..nr - 2).chain(nr..nd).collect(),
        };
        let p = &self.spans[0];
        let cell = PeriodicCell::new(
            k.mapv(re::<A>),
            m.mapv(re::<A>),
            re::<A>(p.loss_angle),
            part,
        )?
        .with_double_data(&k, &m)?;
        match p.damping {
            Damping::Hysteretic => Ok(cell),
            Damping::Viscous => {
                cell.with_viscous_damping(2.0 * std::f64::consts::PI * p.damping_reference_hz)
            }
        }
    }

    /// The rail point at track coordinate `x` (m; pattern `c` covers `[c L, (c+1) L)`) of the
    /// pattern's `cell`.
    pub fn rail_point<A: Field>(&self, cell: &PeriodicCell<A>, x: f64) -> ChainPoint<A> {
        let len = self.length();
        let c = (x / len).floor();
        let mut xi = (x - c * len).clamp(0.0, len);
        let (first, _) = self.nodes();
        let mut j = self.spans.len() - 1;
        for (k, s) in self.spans.iter().enumerate() {
            if xi < s.sleeper_spacing || k == self.spans.len() - 1 {
                j = k;
                break;
            }
            xi -= s.sleeper_spacing;
        }
        let s = &self.spans[j];
        let ne = s.elements_per_span;
        let le = s.sleeper_spacing / ne as f64;
        let e = ((xi / le).floor().max(0.0) as usize).min(ne - 1);
        let n = rail::element_shape(&s.rail_section(), xi - e as f64 * le, le);
        let mut v = Array1::<f64>::zeros(cell.dofs());
        for (q, nq) in n.iter().enumerate() {
            v[2 * (first[j] + e) + q] = *nq;
        }
        cell.point(c as i64, v.mapv(re::<A>).view())
    }
}

/// The most spans of a pattern read from a scenario file (its cell's condensation is dense,
/// cubic in the dofs).
pub const MAX_PATTERN_SPANS: usize = 50;

/// A pattern as a scenario file's `[track.pattern]` gives it: `spans` spans of the track's
/// parameters, optional `span_lengths`, and per-sleeper overrides.
#[derive(Debug, Clone, PartialEq, Default)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize),
    serde(deny_unknown_fields)
)]
pub struct PatternSpec {
    /// Number of spans in the pattern (1..=[`MAX_PATTERN_SPANS`]).
    pub spans: usize,
    /// The spans' lengths, m (`spans` of them); empty for the track's `sleeper_spacing`.
    #[cfg_attr(feature = "serde", serde(default))]
    pub span_lengths: Vec<f64>,
    /// Overrides for the sleepers at the right ends of some spans.
    #[cfg_attr(feature = "serde", serde(default))]
    pub sleepers: Vec<SleeperOverride>,
}

/// The parameters of the sleeper at the right end of span `span` (1-based) of a pattern that
/// differ from the track's (every field but `span` optional).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize),
    serde(deny_unknown_fields)
)]
pub struct SleeperOverride {
    /// The span, 1-based.
    pub span: usize,
    /// Railpad stiffness, N/m.
    #[cfg_attr(
        feature = "serde",
        serde(default, skip_serializing_if = "Option::is_none")
    )]
    pub railpad_stiffness: Option<f64>,
    /// Ballast stiffness, N/m.
    #[cfg_attr(
        feature = "serde",
        serde(default, skip_serializing_if = "Option::is_none")
    )]
    pub ballast_stiffness: Option<f64>,
    /// Subgrade stiffness, N/m.
    #[cfg_attr(
        feature = "serde",
        serde(default, skip_serializing_if = "Option::is_none")
    )]
    pub subgrade_stiffness: Option<f64>,
    /// Sleeper mass, kg.
    #[cfg_attr(
        feature = "serde",
        serde(default, skip_serializing_if = "Option::is_none")
    )]
    pub sleeper_mass: Option<f64>,
    /// Ballast mass, kg.
    #[cfg_attr(
        feature = "serde",
        serde(default, skip_serializing_if = "Option::is_none")
    )]
    pub ballast_mass: Option<f64>,
}

impl PatternSpec {
    /// The pattern of this spec on the track `base`.
    ///
    /// # Errors
    /// `(key, reason)`, the key inside `[track]`: `pattern.spans`, `pattern.span_lengths` or
    /// `pattern.sleepers` for a bad span count, length list or override (a span's own
    /// error from a length is `pattern.span_lengths`, from an override
    /// `pattern.sleepers.<field>`), the track's own key otherwise (`rail_element`, or
    /// a field whose value makes a span impossible).
    pub fn build(&self, base: &TrackParams) -> std::result::Result<Pattern, (String, String)> {
        if !(1..=MAX_PATTERN_SPANS).contains(&self.spans) {
            return Err((
                "pattern.spans".into(),
                format!(
                    "{} is not allowed: must be in 1..={MAX_PATTERN_SPANS}",
                    self.spans
                ),
            ));
        }
        if !self.span_lengths.is_empty() && self.span_lengths.len() != self.spans {
            return Err((
                "pattern.span_lengths".into(),
                format!(
                    "{} lengths for {} spans: give one per span, or none",
                    self.span_lengths.len(),
                    self.spans
                ),
            ));
        }
        let mut spans = vec![*base; self.spans];
        for (s, &len) in spans.iter_mut().zip(&self.span_lengths) {
            s.sleeper_spacing = len;
        }
        for o in &self.sleepers {
            if !(1..=self.spans).contains(&o.span) {
                return Err((
                    "pattern.sleepers".into(),
                    format!(
                        "span = {} is not allowed: must be in 1..={}",
                        o.span, self.spans
                    ),
                ));
            }
            let s = &mut spans[o.span - 1];
            let set = |field: &mut f64, v: Option<f64>| {
                if let Some(v) = v {
                    *field = v;
                }
            };
            set(&mut s.railpad_stiffness, o.railpad_stiffness);
            set(&mut s.ballast_stiffness, o.ballast_stiffness);
            set(&mut s.subgrade_stiffness, o.subgrade_stiffness);
            set(&mut s.sleeper_mass, o.sleeper_mass);
            set(&mut s.ballast_mass, o.ballast_mass);
        }
        // the key inside [track] to blame: a span's length is `span_lengths`, a sleeper's
        // override `sleepers`; any other field is the track's own
        let overridden = |name: &str| {
            self.sleepers.iter().any(|o| {
                let given = match name {
                    "railpad_stiffness" => o.railpad_stiffness,
                    "ballast_stiffness" => o.ballast_stiffness,
                    "subgrade_stiffness" => o.subgrade_stiffness,
                    "sleeper_mass" => o.sleeper_mass,
                    "ballast_mass" => o.ballast_mass,
                    _ => None,
                };
                given.is_some()
            })
        };
        Pattern::new(spans).map_err(|e| match e {
            Error::InvalidParameter {
                name,
                value,
                allowed,
            } => {
                let key = match name {
                    "sleeper_spacing" if !self.span_lengths.is_empty() => {
                        "pattern.span_lengths".to_string()
                    }
                    n if overridden(n) => format!("pattern.sleepers.{n}"),
                    n => n.to_string(),
                };
                (
                    key,
                    format!(
                        "{} is not allowed in the pattern ({name} of a span): must be {allowed}",
                        crate::error::Num(value)
                    ),
                )
            }
            Error::InvalidInput {
                name: "rail_element",
                reason,
            } => ("rail_element".into(), reason),
            Error::InvalidInput { reason, .. } => ("pattern.spans".into(), reason),
            other => ("pattern.spans".into(), other.to_string()),
        })
    }
}
