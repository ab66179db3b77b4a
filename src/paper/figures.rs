//! The computations behind the paper's figures. The examples only write and draw what these
//! return, and the integration tests pin numbers from the same calls.

use crate::error::Result;
use crate::scalar::{to_f64, Field};
use crate::study::output::{chart_svg, csv_string, push_chart, write_files};
use crate::study::Scenario;
use crate::track::{Track, TrackParams};
use std::f64::consts::PI;

/// One row of Fig. 4: the moduli of the two right-going propagation constants.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PropagationRow {
    /// Frequency, Hz.
    pub f_hz: f64,
    /// Smaller modulus |μ1|.
    pub abs_mu1: f64,
    /// Larger modulus |μ2|.
    pub abs_mu2: f64,
}

/// Fig. 4: |μ1|, |μ2| of the *undamped* track (ν = 0 whatever `params.loss_angle` says) at
/// the frequencies `f_hz`.
///
/// # Errors
/// As [`Track::new`] and [`Track::propagation_moduli`].
pub fn fig4_propagation<A: Field>(
    params: &TrackParams,
    f_hz: &[f64],
) -> Result<Vec<PropagationRow>> {
    let track = Track::<A>::new(&params.with_loss_angle(0.0))?;
    f_hz.iter()
        .map(|&f| {
            let m = track.propagation_moduli(2.0 * PI * f)?;
            Ok(PropagationRow {
                f_hz: f,
                abs_mu1: m[0],
                abs_mu2: m[m.len().min(2) - 1],
            })
        })
        .collect()
}

/// One row of Fig. 5: the rail's point receptance at mid-span.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ReceptanceRow {
    /// Frequency, Hz.
    pub f_hz: f64,
    /// |u / F|, m/N.
    pub abs_receptance_m_per_n: f64,
    /// Phase of u / F, rad.
    pub phase_rad: f64,
}

/// Fig. 5: the rail displacement at the middle of a cell under a unit harmonic force at the
/// same point, with the track's own loss angle (0.2 in the paper).
///
/// # Errors
/// As [`Track::new`] and [`Track::point_receptance`].
pub fn fig5_receptance<A: Field>(params: &TrackParams, f_hz: &[f64]) -> Result<Vec<ReceptanceRow>> {
    let track = Track::<A>::new(params)?;
    let x = 0.5 * params.sleeper_spacing;
    f_hz.iter()
        .map(|&f| {
            let g = track.point_receptance(x, 2.0 * PI * f)?;
            Ok(ReceptanceRow {
                f_hz: f,
                abs_receptance_m_per_n: to_f64::<A>(g.abs()),
                phase_rad: to_f64::<A>(g.im()).atan2(to_f64::<A>(g.re())),
            })
        })
        .collect()
}

/// `f0, f0 + df, …` up to and including `f1` (within rounding).
pub fn uniform_hz(f0: f64, f1: f64, df: f64) -> Vec<f64> {
    let n = ((f1 - f0) / df + 1e-9).floor() as usize;
    (0..=n).map(|i| f0 + i as f64 * df).collect()
}

/// Writes `fig4_propagation.csv` (`f_hz,abs_mu1,abs_mu2`) and `fig4_propagation.svg` into `dir`,
/// both or neither.
///
/// # Errors
/// [`crate::Error::File`] naming the file that cannot be written.
pub fn write_fig4(dir: &std::path::Path, rows: &[PropagationRow]) -> Result<()> {
    write_files(dir, &fig4_files(rows)?)
}

/// The files of [`write_fig4`], rendered in memory.
pub(crate) fn fig4_files(rows: &[PropagationRow]) -> Result<Vec<(String, String)>> {
    let csv = csv_string(
        &["f_hz", "abs_mu1", "abs_mu2"],
        &rows
            .iter()
            .map(|r| vec![r.f_hz, r.abs_mu1, r.abs_mu2])
            .collect::<Vec<_>>(),
    );
    let mut files = vec![("fig4_propagation.csv".to_string(), csv)];
    let svg = chart_svg(
        "Fig. 4: wave propagation coefficients (undamped track)",
        "frequency (Hz)",
        "|mu|",
        (false, false),
        &[
            ("|mu1|", rows.iter().map(|r| (r.f_hz, r.abs_mu1)).collect()),
            ("|mu2|", rows.iter().map(|r| (r.f_hz, r.abs_mu2)).collect()),
        ],
    )?;
    push_chart(&mut files, "fig4_propagation.svg", svg);
    Ok(files)
}

/// Writes `fig5_receptance.csv` (`f_hz,abs_receptance_m_per_n,phase_rad`) and
/// `fig5_receptance.svg` into `dir`, both or neither.
///
/// # Errors
/// [`crate::Error::File`] naming the file that cannot be written.
pub fn write_fig5(dir: &std::path::Path, rows: &[ReceptanceRow]) -> Result<()> {
    write_files(dir, &fig5_files(rows)?)
}

/// The files of [`write_fig5`], rendered in memory.
pub(crate) fn fig5_files(rows: &[ReceptanceRow]) -> Result<Vec<(String, String)>> {
    let csv = csv_string(
        &["f_hz", "abs_receptance_m_per_n", "phase_rad"],
        &rows
            .iter()
            .map(|r| vec![r.f_hz, r.abs_receptance_m_per_n, r.phase_rad])
            .collect::<Vec<_>>(),
    );
    let mut files = vec![("fig5_receptance.csv".to_string(), csv)];
    let svg = chart_svg(
        "Fig. 5: rail receptance at mid-span (nu = 0.2)",
        "frequency (Hz)",
        "|u/F| (m/N)",
        (false, false),
        &[(
            "mid-span point receptance",
            rows.iter()
                .map(|r| (r.f_hz, r.abs_receptance_m_per_n))
                .collect(),
        )],
    )?;
    push_chart(&mut files, "fig5_receptance.svg", svg);
    Ok(files)
}

/// The three standard deviations the paper reports for Fig. 6 (Section 6).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sigmas {
    /// Car-body vertical acceleration σ, m/s².
    pub body_acc_std_m_s2: f64,
    /// Bogie-1 vertical acceleration σ, m/s².
    pub bogie1_acc_std_m_s2: f64,
    /// Wheel–rail force σ of wheelset 1, per wheel, N.
    pub wheel1_force_std_n: f64,
}

impl Sigmas {
    /// The paper's values (Section 6, V = 100 km/h, ν = 0.2): 0.1125 m/s², 0.4010 m/s², 18.76 kN.
    pub const PAPER: Sigmas = Sigmas {
        body_acc_std_m_s2: 0.1125,
        bogie1_acc_std_m_s2: 0.4010,
        wheel1_force_std_n: 18.76e3,
    };

    /// From the three PSDs of [`FIG6_RESPONSES`] over `[f_lo, f_hi]` Hz.
    pub fn from_psds(psds: &[crate::stats::Psd], f_lo: f64, f_hi: f64) -> Self {
        Self {
            body_acc_std_m_s2: psds[0].std_band(f_lo, f_hi),
            bogie1_acc_std_m_s2: psds[1].std_band(f_lo, f_hi),
            wheel1_force_std_n: psds[2].std_band(f_lo, f_hi),
        }
    }

    /// As a JSON object with the keys of the field names.
    pub fn to_json(&self) -> String {
        format!(
            "{{\"body_acc_std_m_s2\": {:?}, \"bogie1_acc_std_m_s2\": {:?}, \"wheel1_force_std_n\": {:?}}}",
            self.body_acc_std_m_s2, self.bogie1_acc_std_m_s2, self.wheel1_force_std_n
        )
    }

    /// The three values as an array (body, bogie 1, wheel 1).
    pub fn as_array(&self) -> [f64; 3] {
        [
            self.body_acc_std_m_s2,
            self.bogie1_acc_std_m_s2,
            self.wheel1_force_std_n,
        ]
    }
}

/// The responses of Fig. 6: car-body and bogie-1 vertical accelerations, wheel-1 force per wheel.
pub const FIG6_RESPONSES: [crate::coupled::Response; 3] = [
    crate::coupled::Response::CAR_BODY_ACCELERATION,
    crate::coupled::Response::BOGIE1_ACCELERATION,
    crate::coupled::Response::WheelForce(0),
];

/// PSDs and their σ: what [`fig6_symplectic`] and [`fig6_fem`] return.
#[derive(Debug, Clone)]
pub struct Spectra {
    /// The PSDs of [`FIG6_RESPONSES`].
    pub psds: Vec<crate::stats::Psd>,
    /// Their σ over the case's band.
    pub sigmas: Sigmas,
}

/// The two models of Fig. 7: what [`fig7_rigid`] returns.
#[derive(Debug, Clone)]
pub struct RigidComparison {
    /// The PSDs of [`FIG7_RESPONSES`] on the symplectic (coupled) track.
    pub coupled: Vec<crate::stats::Psd>,
    /// The same on the rigid track.
    pub rigid: Vec<crate::stats::Psd>,
}

/// Fig. 6 by the symplectic model: the three PSDs of [`FIG6_RESPONSES`] and their σ over the
/// case's band.
///
/// # Errors
/// As [`Scenario::transfers`].
pub fn fig6_symplectic<A: Field>(case: &Scenario) -> Result<Spectra> {
    let tr = case.transfers_on::<A>(&case.converged_grid())?;
    let psds = case.psds(&tr, &FIG6_RESPONSES)?;
    let s = Sigmas::from_psds(&psds, case.analysis.f_min_hz, case.analysis.f_max_hz);
    Ok(Spectra { psds, sigmas: s })
}

/// Fig. 6 by the FEM track (the paper's verification) with `margin` m beyond the outer wheels:
/// the three PSDs and σ, on the same grid as [`fig6_symplectic`]. `case.track_model` is ignored.
///
/// # Errors
/// As [`Scenario::transfers`].
pub fn fig6_fem<A: Field>(case: &Scenario, margin: f64) -> Result<Spectra> {
    let c = case.with_track_model(crate::coupled::TrackModel::Fem { margin });
    fig6_symplectic::<A>(&c)
}

/// The curves of Fig. 7: car-body acceleration and wheel-1 force (per wheel).
pub const FIG7_RESPONSES: [crate::coupled::Response; 2] = [
    crate::coupled::Response::CAR_BODY_ACCELERATION,
    crate::coupled::Response::WheelForce(0),
];

/// Fig. 7: the rigid-track model against the coupled (symplectic) one at `case.speed`
/// (the paper: 160 km/h, ν = 0.2), each the PSDs of [`FIG7_RESPONSES`].
///
/// # Errors
/// As [`Scenario::transfers`].
pub fn fig7_rigid<A: Field>(case: &Scenario) -> Result<RigidComparison> {
    let grid = case.converged_grid();
    let sym = case.with_track_model(crate::coupled::TrackModel::Symplectic);
    let rig = case.with_track_model(crate::coupled::TrackModel::Rigid);
    let a = sym.psds(&sym.transfers_on::<A>(&grid)?, &FIG7_RESPONSES)?;
    let b = rig.psds(&rig.transfers_on::<A>(&grid)?, &FIG7_RESPONSES)?;
    Ok(RigidComparison {
        coupled: a,
        rigid: b,
    })
}

/// One member of a family of curves (Figs 8, 9): the parameter, the PSDs of [`FIG6_RESPONSES`]
/// and their σ.
#[derive(Debug, Clone)]
pub struct Curves {
    /// The parameter value (ν for Fig. 8, km/h for Fig. 9).
    pub value: f64,
    /// PSDs of car-body and bogie-1 acceleration and wheel-1 force.
    pub psds: Vec<crate::stats::Psd>,
    /// Their σ over the case's band.
    pub sigmas: Sigmas,
}

/// Fig. 8: the influence of the track's loss angle ν on the PSDs at `case.speed` (the paper:
/// ν = 0.1, 0.2, 0.3 at 100 km/h).
///
/// # Errors
/// As [`Scenario::transfers`].
pub fn fig8_damping<A: Field>(case: &Scenario, nus: &[f64]) -> Result<Vec<Curves>> {
    let grid = case.converged_grid();
    nus.iter()
        .map(|&nu| {
            let c = Scenario {
                track: case.track.with_loss_angle(nu),
                ..case.clone()
            };
            let psds = c.psds(&c.transfers_on::<A>(&grid)?, &FIG6_RESPONSES)?;
            let sigmas = Sigmas::from_psds(&psds, c.analysis.f_min_hz, c.analysis.f_max_hz);
            Ok(Curves {
                value: nu,
                psds,
                sigmas,
            })
        })
        .collect()
}

/// The two low-frequency peaks of the car-body acceleration PSD (Fig. 9(a)): the two largest
/// local maxima in 0.3–4 Hz, as `(lower, higher)` in frequency, each `(f_hz, value)`.
pub fn body_peaks(psd: &crate::stats::Psd) -> Option<((f64, f64), (f64, f64))> {
    let f = psd.f_hz();
    let v = &psd.values;
    let mut peaks: Vec<(f64, f64)> = (1..v.len().saturating_sub(1))
        .filter(|&i| f[i] >= 0.3 && f[i] <= 4.0 && v[i] > v[i - 1] && v[i] >= v[i + 1])
        .map(|i| (f[i], v[i]))
        .collect();
    peaks.sort_by(|a, b| b.1.total_cmp(&a.1));
    if peaks.len() < 2 {
        return None;
    }
    let (p, q) = (peaks[0], peaks[1]);
    Some(if p.0 < q.0 { (p, q) } else { (q, p) })
}

/// Fig. 9: the influence of speed (km/h) at the case's ν. The transfers do not depend on speed,
/// so they are computed once, on a grid fine enough for the slowest speed (with every speed's
/// spectrum breakpoints added).
///
/// # Errors
/// As [`Scenario::transfers`].
pub fn fig9_velocity<A: Field>(case: &Scenario, speeds_kmh: &[f64]) -> Result<Vec<Curves>> {
    let vmin = speeds_kmh.iter().copied().fold(f64::INFINITY, f64::min);
    let breaks: Vec<f64> = speeds_kmh
        .iter()
        .flat_map(|&v| crate::stats::breakpoints_hz(case.spectrum.as_dyn().as_ref(), v / 3.6))
        .collect();
    let grid = crate::stats::converged_grid(
        case.analysis.f_min_hz,
        case.analysis.f_max_hz,
        (vmin / 3.6) / case.vehicle.wheel_distances()[3],
        &breaks,
        case.analysis.grid_density,
    );
    let tr = case.transfers_on::<A>(&grid)?;
    speeds_kmh
        .iter()
        .map(|&v| {
            let c = Scenario {
                speed: v / 3.6,
                ..case.clone()
            };
            let psds = c.psds(&tr, &FIG6_RESPONSES)?;
            let sigmas = Sigmas::from_psds(&psds, c.analysis.f_min_hz, c.analysis.f_max_hz);
            Ok(Curves {
                value: v,
                psds,
                sigmas,
            })
        })
        .collect()
}

/// One row of the sensitivity study: a reading of the paper and the σ it gives.
#[derive(Debug, Clone, PartialEq)]
pub struct SensitivityRow {
    /// The reading, in words.
    pub reading: String,
    /// The three σ.
    pub sigmas: Sigmas,
}

/// The sensitivity of the three σ of Fig. 6 to the readings the paper leaves implicit: the band
/// limits (0.5 or 1 Hz to 100, 500, 1000, 2000 Hz), the wheel offset (mid-span or over a
/// sleeper), the elements per span (1, 2, 4) and the literal unit of eq. 30's short-wave part.
/// The first row is the reading of docs/conventions.md.
///
/// # Errors
/// As [`fig6_symplectic`].
pub fn sensitivity<A: Field>(base: &Scenario) -> Result<Vec<SensitivityRow>> {
    let mut rows = Vec::new();
    let wide = base.with_band(0.5, 2000.0);
    let tr = wide.transfers_on::<A>(&wide.converged_grid())?;
    let m = wide.model::<A>()?;
    let lags = m.lags(base.speed);
    let psds = crate::coupled::psd_from_transfers(
        &tr,
        &lags,
        base.spectrum.as_dyn().as_ref(),
        base.speed,
        &FIG6_RESPONSES,
    )?;
    rows.push(SensitivityRow {
        reading: format!(
            "reading of docs/conventions.md: {}-{} Hz, mid-span, 1 element/span, eq. 30 per cycle/m",
            base.analysis.f_min_hz, base.analysis.f_max_hz
        ),
        sigmas: Sigmas::from_psds(&psds, base.analysis.f_min_hz, base.analysis.f_max_hz),
    });
    for lo in [0.5, 1.0] {
        for hi in [100.0, 500.0, 1000.0, 2000.0] {
            rows.push(SensitivityRow {
                reading: format!("band {lo}-{hi} Hz"),
                sigmas: Sigmas::from_psds(&psds, lo, hi),
            });
        }
    }
    let lit = crate::coupled::psd_from_transfers(
        &tr,
        &lags,
        &crate::irregularity::PaperComposite::literal(),
        base.speed,
        &FIG6_RESPONSES,
    )?;
    rows.push(SensitivityRow {
        reading: "eq. 30 short-wave part literally per rad/m".into(),
        sigmas: Sigmas::from_psds(&lit, base.analysis.f_min_hz, base.analysis.f_max_hz),
    });
    let over = Scenario {
        first_wheel_offset: 0.0,
        ..base.clone()
    };
    rows.push(SensitivityRow {
        reading: "wheelset 1 over a sleeper".into(),
        sigmas: fig6_symplectic::<A>(&over)?.sigmas,
    });
    for ne in [2, 4] {
        let c = Scenario {
            track: TrackParams {
                elements_per_span: ne,
                ..base.track
            },
            ..base.clone()
        };
        rows.push(SensitivityRow {
            reading: format!("{ne} elements per span"),
            sigmas: fig6_symplectic::<A>(&c)?.sigmas,
        });
    }
    // the rail's beam theory (two UIC60 rails: κGA = 4.97e8 N, ρI = 0.48 kg m), each with 12
    // elements per span (converged to 0.1 % in σ for Euler–Bernoulli and Rayleigh; the
    // Timoshenko element converges as h², tests/rail.rs)
    for (model, name) in [
        (crate::track::RailModel::EulerBernoulli, "Euler-Bernoulli"),
        (crate::track::RailModel::Rayleigh, "Rayleigh"),
        (crate::track::RailModel::Timoshenko, "Timoshenko"),
    ] {
        let c = Scenario {
            track: TrackParams {
                elements_per_span: 12,
                rail_model: model,
                ..base.track
            },
            ..base.clone()
        };
        rows.push(SensitivityRow {
            reading: format!("{name} rail, 12 elements per span"),
            sigmas: fig6_symplectic::<A>(&c)?.sigmas,
        });
        let c = Scenario {
            track: TrackParams {
                elements_per_span: 1,
                rail_model: model,
                rail_element: crate::track::RailElement::Exact,
                ..base.track
            },
            ..base.clone()
        };
        rows.push(SensitivityRow {
            reading: format!("{name} rail, exact span"),
            sigmas: fig6_symplectic::<A>(&c)?.sigmas,
        });
    }
    Ok(rows)
}

/// One panel of a figure: the file suffix, title and y label, and which PSD of each series.
#[derive(Debug, Clone, Copy)]
pub struct Panel<'a> {
    /// File name suffix, e.g. `a_body`.
    pub suffix: &'a str,
    /// Title.
    pub title: &'a str,
    /// CSV column stem, e.g. `body_acc`.
    pub column: &'a str,
    /// Index into each series' PSDs.
    pub index: usize,
}

/// The three panels of Figs 6, 8, 9: car-body and bogie-1 acceleration, wheel-1 force.
pub const PANELS3: [Panel<'static>; 3] = [
    Panel {
        suffix: "a_body",
        title: "car-body vertical acceleration PSD",
        column: "body_acc",
        index: 0,
    },
    Panel {
        suffix: "b_bogie",
        title: "bogie-1 vertical acceleration PSD",
        column: "bogie1_acc",
        index: 1,
    },
    Panel {
        suffix: "c_force",
        title: "wheel-1 wheel-rail force PSD (per wheel)",
        column: "wheel1_force",
        index: 2,
    },
];

/// Writes a family of PSD curves: `{stem}_psd.csv` (`f_hz`, then for each series and panel a
/// column `{label}_{column}_psd` per Hz, units in the header) and one SVG per panel,
/// `{stem}{suffix}.svg`, all or none. Every series must share the frequency grid.
///
/// # Errors
/// [`crate::Error::File`] naming the file that cannot be written; [`crate::Error::NoValues`]
/// naming the chart when a panel has nothing to draw; [`crate::Error::InvalidInput`] when the
/// series do not share a grid.
pub fn write_family(
    dir: &std::path::Path,
    stem: &str,
    figure: &str,
    series: &[(String, &[crate::stats::Psd])],
    panels: &[Panel],
) -> Result<()> {
    write_files(dir, &family_files(stem, figure, series, panels)?)
}

/// The files of [`write_family`], rendered in memory.
pub(crate) fn family_files(
    stem: &str,
    figure: &str,
    series: &[(String, &[crate::stats::Psd])],
    panels: &[Panel],
) -> Result<Vec<(String, String)>> {
    let f = series[0].1[0].f_hz();
    if series
        .iter()
        .any(|(_, p)| p.iter().any(|x| x.omega.len() != f.len()))
    {
        return Err(crate::Error::InvalidInput {
            name: "series",
            reason: "PSDs of a figure must share one frequency grid".into(),
        });
    }
    let mut header = vec!["f_hz".to_string()];
    for (label, psds) in series {
        for p in panels {
            let unit = psds[p.index].psd_unit(crate::stats::PsdBasis::PerHz);
            header.push(format!("{label}_{}_psd_{unit}", p.column).replace(' ', ""));
        }
    }
    let cols: Vec<Vec<f64>> = series
        .iter()
        .flat_map(|(_, psds)| panels.iter().map(|p| psds[p.index].per_hz()))
        .collect();
    let h: Vec<&str> = header.iter().map(String::as_str).collect();
    let csv = crate::study::output::csv_columns(&h, &f, &cols);
    let mut files = vec![(format!("{stem}_psd.csv"), csv)];
    for p in panels {
        let s: Vec<(&str, Vec<(f64, f64)>)> = series
            .iter()
            .map(|(l, psds)| {
                let y = psds[p.index].per_hz();
                (l.as_str(), f.iter().copied().zip(y).collect())
            })
            .collect();
        let unit = series[0].1[p.index].psd_unit(crate::stats::PsdBasis::PerHz);
        let svg = chart_svg(
            &format!("{figure}: {}", p.title),
            "frequency (Hz)",
            &format!("PSD ({unit})"),
            (true, true),
            &s,
        )?;
        push_chart(&mut files, &format!("{stem}{}.svg", p.suffix), svg);
    }
    Ok(files)
}

/// Writes Fig. 6: `fig6_psd.csv` and `fig6a_body.svg`, `fig6b_bogie.svg`, `fig6c_force.svg`.
///
/// # Errors
/// As [`write_family`].
pub fn write_fig6(dir: &std::path::Path, series: &[(String, &[crate::stats::Psd])]) -> Result<()> {
    write_family(dir, "fig6", "Fig. 6", series, &PANELS3)
}

/// Peaks A and B of Fig. 9(a) at one speed: `(f_hz, PSD per rad/s)`, `None` where the peak has
/// left the band.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PeakPair {
    /// Speed, km/h.
    pub speed_kmh: f64,
    /// Peak A: the higher-frequency one of the two (about 2 Hz at 160 km/h).
    pub a: Option<(f64, f64)>,
    /// Peak B: the lower-frequency one (about 1 Hz at 250 km/h).
    pub b: Option<(f64, f64)>,
}

fn local_maxima(psd: &crate::stats::Psd, lo: f64, hi: f64) -> Vec<(f64, f64)> {
    let f = psd.f_hz();
    let v = &psd.values;
    (1..v.len().saturating_sub(1))
        .filter(|&i| f[i] >= lo && f[i] <= hi && v[i] > v[i - 1] && v[i] >= v[i + 1])
        .map(|i| (f[i], v[i]))
        .collect()
}

/// Follows peaks A and B of the car-body PSD across the speeds of `curves` (Fig. 9(a)). At the
/// highest speed they are the two largest local maxima in 0.3–4 Hz (B the lower); towards lower
/// speeds each is followed to the local maximum nearest (in log frequency) to its previous
/// frequency scaled by the speed ratio, as peaks shaped by the wheel lags move in proportion to
/// V. A peak whose predicted frequency leaves the band is `None`.
pub fn track_body_peaks(curves: &[Curves]) -> Vec<PeakPair> {
    let mut order: Vec<usize> = (0..curves.len()).collect();
    order.sort_by(|&i, &j| curves[j].value.total_cmp(&curves[i].value));
    let mut out = vec![
        PeakPair {
            speed_kmh: 0.0,
            a: None,
            b: None
        };
        curves.len()
    ];
    let mut prev: Option<(f64, Option<f64>, Option<f64>)> = None;
    for &k in &order {
        let c = &curves[k];
        let (lo, hi) = (c.psds[0].f_hz().first().copied().unwrap_or(0.0), 4.0);
        let maxima = local_maxima(&c.psds[0], lo.max(0.3), hi);
        let pick = |target: Option<f64>, exclude: Option<f64>| -> Option<(f64, f64)> {
            let t = target?;
            if t < lo || t > hi {
                return None;
            }
            maxima
                .iter()
                .filter(|m| Some(m.0) != exclude)
                .min_by(|x, y| (x.0 / t).ln().abs().total_cmp(&(y.0 / t).ln().abs()))
                .copied()
                .filter(|m| (m.0 / t).ln().abs() < 0.5)
        };
        let (a, b) = match prev {
            None => match body_peaks(&c.psds[0]) {
                Some((lower, higher)) => (Some(higher), Some(lower)),
                None => (None, None),
            },
            Some((v0, fa, fb)) => {
                let r = c.value / v0;
                let a = pick(fa.map(|f| f * r), None);
                let b = pick(fb.map(|f| f * r), a.map(|x| x.0));
                (a, b)
            }
        };
        out[k] = PeakPair {
            speed_kmh: c.value,
            a,
            b,
        };
        prev = Some((c.value, a.map(|x| x.0), b.map(|x| x.0)));
    }
    out
}

/// Writes `fig9_sweep.csv` with header
/// `speed_kmh,body_std_m_s2,bogie1_std_m_s2,wheel1_force_std_n,peak_a_hz,peak_b_hz`, peaks as
/// [`track_body_peaks`] follows them (`NaN` where a peak has left the band).
///
/// # Errors
/// [`crate::Error::File`] naming the file when it cannot be written.
pub fn write_fig9_sweep(dir: &std::path::Path, curves: &[Curves]) -> Result<()> {
    write_files(dir, &[fig9_sweep_file(curves)])
}

/// The file of [`write_fig9_sweep`], rendered in memory.
pub(crate) fn fig9_sweep_file(curves: &[Curves]) -> (String, String) {
    let peaks = track_body_peaks(curves);
    let rows: Vec<Vec<f64>> = curves
        .iter()
        .zip(&peaks)
        .map(|(c, p)| {
            let a = p.a.map_or(f64::NAN, |x| x.0);
            let b = p.b.map_or(f64::NAN, |x| x.0);
            vec![
                c.value,
                c.sigmas.body_acc_std_m_s2,
                c.sigmas.bogie1_acc_std_m_s2,
                c.sigmas.wheel1_force_std_n,
                a,
                b,
            ]
        })
        .collect();
    let csv = csv_string(
        &[
            "speed_kmh",
            "body_std_m_s2",
            "bogie1_std_m_s2",
            "wheel1_force_std_n",
            "peak_a_hz",
            "peak_b_hz",
        ],
        &rows,
    );
    ("fig9_sweep.csv".to_string(), csv)
}

/// The two panels of Fig. 7: car-body acceleration and wheel-1 force.
pub const PANELS7: [Panel<'static>; 2] = [
    Panel {
        suffix: "a_body",
        title: "car-body vertical acceleration PSD",
        column: "body_acc",
        index: 0,
    },
    Panel {
        suffix: "b_force",
        title: "wheel-1 wheel-rail force PSD (per wheel)",
        column: "wheel1_force",
        index: 1,
    },
];

/// Writes Fig. 7 (`fig7_psd.csv`, `fig7a_body.svg`, `fig7b_force.svg`): coupled against rigid.
///
/// # Errors
/// As [`write_family`].
pub fn write_fig7(
    dir: &std::path::Path,
    coupled: &[crate::stats::Psd],
    rigid: &[crate::stats::Psd],
) -> Result<()> {
    write_family(
        dir,
        "fig7",
        "Fig. 7",
        &[("coupled".into(), coupled), ("rigid".into(), rigid)],
        &PANELS7,
    )
}

/// Writes a family of [`Curves`] (Figs 8, 9) with labels `{name}={value}`.
///
/// # Errors
/// As [`write_family`].
pub fn write_curves(
    dir: &std::path::Path,
    stem: &str,
    figure: &str,
    name: &str,
    curves: &[Curves],
) -> Result<()> {
    write_files(dir, &curves_files(stem, figure, name, curves)?)
}

/// The files of [`write_curves`], rendered in memory.
pub(crate) fn curves_files(
    stem: &str,
    figure: &str,
    name: &str,
    curves: &[Curves],
) -> Result<Vec<(String, String)>> {
    let series: Vec<(String, &[crate::stats::Psd])> = curves
        .iter()
        .map(|c| (format!("{name}={}", c.value), c.psds.as_slice()))
        .collect();
    family_files(stem, figure, &series, &PANELS3)
}

/// The two tables of `railvib track` (rows of numbers, see [`track_tables`]).
#[derive(Debug, Clone, PartialEq)]
pub struct TrackTables {
    /// `f_hz, mu1_re, mu1_im, mu2_re, mu2_im`.
    pub propagation: Vec<Vec<f64>>,
    /// `f_hz, mid_span_re, mid_span_im, over_sleeper_re, over_sleeper_im`, or with positions
    /// `f_hz, x1_re, x1_im, x2_re, …` (see [`receptance_header`](Self::receptance_header)).
    pub receptance: Vec<Vec<f64>>,
    /// The columns of [`receptance`](Self::receptance).
    pub receptance_header: Vec<String>,
    /// The frequencies where the solver of the rows declined and another solved them, in the
    /// order of the rows: on a pattern, where cyclic reduction declines (a wave on the unit circle, an
    /// undamped track in a pass band) and the transfer matrix `S` is used instead
    /// ([`pattern_track_tables`]). Empty on the uniform track, which is solved through `S`.
    pub fallbacks: Vec<crate::coupled::Fallback>,
}

impl TrackTables {
    /// The files of `railvib track` ([`write`](Self::write)).
    pub const OUTPUT_FILES: &'static [&'static str] =
        &["propagation.csv", "receptance.csv", "fallbacks.csv"];

    /// Writes `propagation.csv`, `receptance.csv` and `fallbacks.csv` (`f_hz,omega_rad_s,reason`,
    /// one row per [`fallbacks`](Self::fallbacks), the reason quoted; the header alone when there
    /// are none) into `dir`, all or none.
    ///
    /// # Errors
    /// [`crate::Error::File`] naming the file that cannot be written.
    pub fn write(&self, dir: &std::path::Path) -> Result<()> {
        let propagation = csv_string(
            &["f_hz", "mu1_re", "mu1_im", "mu2_re", "mu2_im"],
            &self.propagation,
        );
        let header: Vec<&str> = self.receptance_header.iter().map(String::as_str).collect();
        let receptance = csv_string(&header, &self.receptance);
        write_files(
            dir,
            &[
                ("propagation.csv".into(), propagation),
                ("receptance.csv".into(), receptance),
                ("fallbacks.csv".into(), self.fallbacks_csv()),
            ],
        )
    }

    /// `fallbacks.csv`: `f_hz,omega_rad_s,reason`, the reason in double quotes (quotes in it
    /// doubled).
    fn fallbacks_csv(&self) -> String {
        let mut s = String::from("f_hz,omega_rad_s,reason\n");
        for f in &self.fallbacks {
            let reason = f.reason.replace('"', "\"\"");
            s.push_str(&format!(
                "{:?},{:?},\"{reason}\"\n",
                f.omega / (2.0 * PI),
                f.omega
            ));
        }
        s
    }
}

/// The tables of `railvib track`: rows `f_hz, mu1_re, mu1_im, mu2_re, mu2_im` (|μ| ascending,
/// the track's own ν) and the rail point receptances (m/N) at the frequencies `f_hz`: at the
/// track coordinates `positions` (m; columns `x1_re, x1_im, …` in their order), or, with none,
/// `mid_span_re, mid_span_im, over_sleeper_re, over_sleeper_im`.
///
/// # Errors
/// As [`Track::new`] and [`Track::solve`].
pub fn track_tables<A: Field>(
    params: &TrackParams,
    f_hz: &[f64],
    positions: &[f64],
) -> Result<TrackTables> {
    let track = Track::<A>::new(params)?;
    let l = params.sleeper_spacing;
    let mut prop = Vec::with_capacity(f_hz.len());
    let mut rec = Vec::with_capacity(f_hz.len());
    for &f in f_hz {
        let chain = track.solve(2.0 * PI * f)?;
        let mut mu: Vec<A> = chain
            .waves()
            .expect("Track::solve goes through S, so its chain has waves")
            .mu()
            .to_vec();
        mu.sort_by(|a, b| to_f64::<A>(a.abs()).total_cmp(&to_f64::<A>(b.abs())));
        let mut row = vec![f];
        for m in mu.iter().take(2) {
            row.push(to_f64::<A>(m.re()));
            row.push(to_f64::<A>(m.im()));
        }
        prop.push(row);
        let points: Vec<_> = if positions.is_empty() {
            vec![
                track.rail_point_in_cell(0, 0.5 * l),
                track.rail_point_in_cell(0, 0.0),
            ]
        } else {
            positions.iter().map(|&x| track.rail_point(x)).collect()
        };
        let mut row = vec![f];
        for p in &points {
            let p = chain.prepare(p);
            let g = chain.receptance(&p, &p);
            row.push(to_f64::<A>(g.re()));
            row.push(to_f64::<A>(g.im()));
        }
        rec.push(row);
    }
    let mut receptance_header = vec!["f_hz".to_string()];
    if positions.is_empty() {
        for name in ["mid_span", "over_sleeper"] {
            receptance_header.push(format!("{name}_re"));
            receptance_header.push(format!("{name}_im"));
        }
    } else {
        for k in 1..=positions.len() {
            receptance_header.push(format!("x{k}_re"));
            receptance_header.push(format!("x{k}_im"));
        }
    }
    Ok(TrackTables {
        propagation: prop,
        receptance: rec,
        receptance_header,
        fallbacks: Vec::new(),
    })
}

/// The tables of `railvib track` on a periodic pattern of spans ([`crate::track::pattern`]):
/// rows `f_hz, mu1_re, mu1_im, mu2_re, mu2_im` — the pattern's propagation constants over one
/// pattern (the eigenvalues of its interface propagator `T_a`, |μ| ascending) — and the rail
/// point receptances (m/N) at the pattern coordinates `positions` (m, in `[0, L]` with `L` the
/// pattern's length; `x = 0` is the sleeper at the right end of span `N`; columns
/// `x1_re, x1_im, …`), or, with none, `span{k}_mid_re, span{k}_mid_im, sleeper{k}_re,
/// sleeper{k}_im` for every span `k` (mid-span, and over its sleeper at its right end).
///
/// Each frequency is solved by cyclic reduction, and through the transfer matrix where the
/// reduction declines (as the coupled model on a pattern does); those frequencies and the
/// reduction's reason are listed in [`TrackTables::fallbacks`].
///
/// # Errors
/// As [`crate::track::pattern::Pattern::cell`] and the two solves; [`crate::Error::InvalidParameter`]
/// naming `receptance_at` for a position outside `[0, L]`.
pub fn pattern_track_tables<A: Field>(
    pattern: &crate::track::pattern::Pattern,
    f_hz: &[f64],
    positions: &[f64],
) -> Result<TrackTables> {
    use ndarray_linalg::EigVals;
    let len = pattern.length();
    if let Some(&x) = positions
        .iter()
        .find(|x| !(x.is_finite() && (0.0..=len).contains(*x)))
    {
        return Err(crate::Error::InvalidParameter {
            name: "receptance_at",
            value: x,
            allowed: "in [0, L] m, L the pattern's length (pattern coordinates)",
        });
    }
    let cell = pattern.cell::<A>()?;
    let (xs, header): (Vec<f64>, Vec<String>) = if positions.is_empty() {
        let mut xs = Vec::new();
        let mut names = Vec::new();
        let mut x0 = 0.0;
        for (k, s) in pattern.spans().iter().enumerate() {
            xs.push(x0 + 0.5 * s.sleeper_spacing);
            x0 += s.sleeper_spacing;
            xs.push(x0.min(len));
            names.push(format!("span{}_mid", k + 1));
            names.push(format!("sleeper{}", k + 1));
        }
        (xs, names)
    } else {
        let names = (1..=positions.len()).map(|k| format!("x{k}")).collect();
        (positions.to_vec(), names)
    };
    let points: Vec<_> = xs.iter().map(|&x| pattern.rail_point(&cell, x)).collect();
    let mut prop = Vec::with_capacity(f_hz.len());
    let mut rec = Vec::with_capacity(f_hz.len());
    let mut fallbacks = Vec::new();
    for &f in f_hz {
        let w = crate::scalar::re::<A>(2.0 * PI * f);
        let chain = match cell.solve_by_reduction(w) {
            Ok(c) => c,
            Err(e) => {
                fallbacks.push(crate::coupled::Fallback {
                    omega: 2.0 * PI * f,
                    reason: format!("cyclic reduction declined ({e}); solved through S"),
                });
                cell.solve(w)?
            }
        };
        let mut mu: Vec<A> = chain
            .ta()
            .eigvals()
            .map_err(|_| crate::Error::Singular {
                what: "eigenvalues of the pattern's interface propagator",
                omega: 2.0 * PI * f,
            })?
            .to_vec();
        mu.sort_by(|a, b| to_f64::<A>(a.abs()).total_cmp(&to_f64::<A>(b.abs())));
        let mut row = vec![f];
        for m in mu.iter().take(2) {
            row.push(to_f64::<A>(m.re()));
            row.push(to_f64::<A>(m.im()));
        }
        prop.push(row);
        let mut row = vec![f];
        for p in &points {
            let p = chain.prepare(p);
            let g = chain.receptance(&p, &p);
            row.push(to_f64::<A>(g.re()));
            row.push(to_f64::<A>(g.im()));
        }
        rec.push(row);
    }
    let mut receptance_header = vec!["f_hz".to_string()];
    for name in header {
        receptance_header.push(format!("{name}_re"));
        receptance_header.push(format!("{name}_im"));
    }
    Ok(TrackTables {
        propagation: prop,
        receptance: rec,
        receptance_header,
        fallbacks,
    })
}
