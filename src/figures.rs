//! The computations behind the paper's figures. The examples only write and draw what these
//! return, and the integration tests pin numbers from the same calls.

use crate::error::Result;
use crate::scalar::{to_f64, Field};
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

/// Draws a chart if the `plot` feature is on (no-op otherwise).
#[allow(unused_variables)]
pub(crate) fn chart(
    path: &std::path::Path,
    title: &str,
    x_label: &str,
    y_label: &str,
    log: (bool, bool),
    series: &[(&str, Vec<(f64, f64)>)],
) -> Result<()> {
    #[cfg(feature = "plot")]
    {
        use crate::plot::{line_chart, Chart, Series};
        let s: Vec<Series> = series
            .iter()
            .map(|(l, p)| Series {
                label: l,
                points: p,
            })
            .collect();
        line_chart(
            path,
            &Chart {
                title,
                x_label,
                y_label,
                log_x: log.0,
                log_y: log.1,
            },
            &s,
        )?;
    }
    Ok(())
}

/// Writes `fig4_propagation.csv` (`f_hz,abs_mu1,abs_mu2`) and `fig4_propagation.svg` into `dir`.
///
/// # Errors
/// [`crate::Error::Io`] when a file cannot be written.
pub fn write_fig4(dir: &std::path::Path, rows: &[PropagationRow]) -> Result<()> {
    crate::output::write_csv(
        &dir.join("fig4_propagation.csv"),
        &["f_hz", "abs_mu1", "abs_mu2"],
        &rows
            .iter()
            .map(|r| vec![r.f_hz, r.abs_mu1, r.abs_mu2])
            .collect::<Vec<_>>(),
    )?;
    chart(
        &dir.join("fig4_propagation.svg"),
        "Fig. 4: wave propagation coefficients (undamped track)",
        "frequency (Hz)",
        "|mu|",
        (false, false),
        &[
            ("|mu1|", rows.iter().map(|r| (r.f_hz, r.abs_mu1)).collect()),
            ("|mu2|", rows.iter().map(|r| (r.f_hz, r.abs_mu2)).collect()),
        ],
    )
}

/// Writes `fig5_receptance.csv` (`f_hz,abs_receptance_m_per_n,phase_rad`) and
/// `fig5_receptance.svg` into `dir`.
///
/// # Errors
/// [`crate::Error::Io`] when a file cannot be written.
pub fn write_fig5(dir: &std::path::Path, rows: &[ReceptanceRow]) -> Result<()> {
    crate::output::write_csv(
        &dir.join("fig5_receptance.csv"),
        &["f_hz", "abs_receptance_m_per_n", "phase_rad"],
        &rows
            .iter()
            .map(|r| vec![r.f_hz, r.abs_receptance_m_per_n, r.phase_rad])
            .collect::<Vec<_>>(),
    )?;
    chart(
        &dir.join("fig5_receptance.svg"),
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
    )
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

/// One case of the paper's Section 6: vehicle, track, wheel placement, speed, band and spectrum.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PaperCase {
    /// Vehicle (Table 1).
    pub vehicle: crate::vehicle::VehicleParams,
    /// Track (Table 2), with its loss angle and elements per span.
    pub track: TrackParams,
    /// Offset of wheelset 1 from the sleeper at the start of its span, m (default mid-span).
    pub first_wheel_offset: f64,
    /// Speed, m/s (default 100 km/h).
    pub speed: f64,
    /// Lower band limit, Hz (default 0.5).
    pub f_min_hz: f64,
    /// Upper band limit, Hz (default 1000).
    pub f_max_hz: f64,
    /// The excitation (default: eq. 30 as DESIGN.md reads it).
    pub spectrum: crate::irregularity::PaperComposite,
    /// Grid density factor of [`crate::stats::converged_grid`] (default 0.5).
    pub grid_density: f64,
}

impl Default for PaperCase {
    fn default() -> Self {
        let track = TrackParams::default();
        Self {
            vehicle: crate::vehicle::VehicleParams::default(),
            track,
            first_wheel_offset: 0.5 * track.sleeper_spacing,
            speed: 100.0 / 3.6,
            f_min_hz: 0.5,
            f_max_hz: 1000.0,
            spectrum: crate::irregularity::PaperComposite::new(),
            grid_density: 0.5,
        }
    }
}

impl PaperCase {
    /// The converged frequency grid of this case (Hz).
    pub fn grid(&self) -> Vec<f64> {
        use crate::irregularity::IrregularitySpectrum;
        let dmax = self.vehicle.wheel_distances()[3];
        let breaks: Vec<f64> = self
            .spectrum
            .breakpoints()
            .iter()
            .map(|om| om * self.speed / (2.0 * PI))
            .collect();
        crate::stats::converged_grid(
            self.f_min_hz,
            self.f_max_hz,
            self.speed / dmax,
            &breaks,
            self.grid_density,
        )
    }

    /// The coupled model of this case.
    ///
    /// # Errors
    /// As [`crate::coupled::CoupledModel::new`].
    pub fn model<A: Field>(&self) -> Result<crate::coupled::CoupledModel<A>> {
        crate::coupled::CoupledModel::new(&self.vehicle, &self.track, self.first_wheel_offset)
    }

    /// The transfer matrices of the symplectic model on this case's grid.
    ///
    /// # Errors
    /// As [`crate::coupled::CoupledModel::transfer`].
    pub fn transfers<A: Field>(&self) -> Result<Vec<crate::coupled::Transfer<A>>> {
        let m = self.model::<A>()?;
        self.grid()
            .iter()
            .map(|&f| m.transfer(2.0 * PI * f))
            .collect()
    }
}

/// Fig. 6 by the symplectic model: the three PSDs of [`FIG6_RESPONSES`] and their σ over the
/// case's band.
///
/// # Errors
/// As [`PaperCase::transfers`].
pub fn fig6_symplectic<A: Field>(case: &PaperCase) -> Result<(Vec<crate::stats::Psd>, Sigmas)> {
    let tr = case.transfers::<A>()?;
    let m = case.model::<A>()?;
    let psds = crate::coupled::psd_from_transfers(
        &tr,
        &m.lags(case.speed),
        &case.spectrum,
        case.speed,
        &FIG6_RESPONSES,
    );
    let s = Sigmas::from_psds(&psds, case.f_min_hz, case.f_max_hz);
    Ok((psds, s))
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
/// The first row is DESIGN.md's reading.
///
/// # Errors
/// As [`fig6_symplectic`].
pub fn sensitivity<A: Field>(base: &PaperCase) -> Result<Vec<SensitivityRow>> {
    let mut rows = Vec::new();
    let wide = PaperCase {
        f_min_hz: 0.5,
        f_max_hz: 2000.0,
        ..*base
    };
    let tr = wide.transfers::<A>()?;
    let m = wide.model::<A>()?;
    let lags = m.lags(base.speed);
    let psds =
        crate::coupled::psd_from_transfers(&tr, &lags, &base.spectrum, base.speed, &FIG6_RESPONSES);
    rows.push(SensitivityRow {
        reading: format!(
            "DESIGN.md reading: {}-{} Hz, mid-span, 1 element/span, eq. 30 per cycle/m",
            base.f_min_hz, base.f_max_hz
        ),
        sigmas: Sigmas::from_psds(&psds, base.f_min_hz, base.f_max_hz),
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
    );
    rows.push(SensitivityRow {
        reading: "eq. 30 short-wave part literally per rad/m".into(),
        sigmas: Sigmas::from_psds(&lit, base.f_min_hz, base.f_max_hz),
    });
    let over = PaperCase {
        first_wheel_offset: 0.0,
        ..*base
    };
    rows.push(SensitivityRow {
        reading: "wheelset 1 over a sleeper".into(),
        sigmas: fig6_symplectic::<A>(&over)?.1,
    });
    for ne in [2, 4] {
        let c = PaperCase {
            track: TrackParams {
                elements_per_span: ne,
                ..base.track
            },
            ..*base
        };
        rows.push(SensitivityRow {
            reading: format!("{ne} elements per span"),
            sigmas: fig6_symplectic::<A>(&c)?.1,
        });
    }
    Ok(rows)
}

/// Writes `fig6_psd.csv` (`f_hz` and the three PSDs per Hz) and `fig6_*.svg` into `dir`.
///
/// # Errors
/// [`crate::Error::Io`] when a file cannot be written.
pub fn write_fig6(dir: &std::path::Path, series: &[(&str, &[crate::stats::Psd])]) -> Result<()> {
    let f = series[0].1[0].f_hz();
    let mut header = vec!["f_hz".to_string()];
    let cols = [
        "body_acc_psd_(m/s^2)^2/Hz",
        "bogie1_acc_psd_(m/s^2)^2/Hz",
        "wheel1_force_psd_N^2/Hz",
    ];
    for (label, _) in series {
        for c in cols {
            header.push(if series.len() == 1 {
                c.to_string()
            } else {
                format!("{label}_{c}")
            });
        }
    }
    let per_hz: Vec<Vec<Vec<f64>>> = series
        .iter()
        .map(|(_, p)| p.iter().map(|x| x.per_hz()).collect())
        .collect();
    let rows: Vec<Vec<f64>> = (0..f.len())
        .map(|i| {
            let mut r = vec![f[i]];
            for s in &per_hz {
                for c in s {
                    r.push(c[i]);
                }
            }
            r
        })
        .collect();
    let h: Vec<&str> = header.iter().map(String::as_str).collect();
    crate::output::write_csv(&dir.join("fig6_psd.csv"), &h, &rows)?;
    let titles = [
        (
            "fig6a_body.svg",
            "Fig. 6(a): car-body vertical acceleration PSD",
            "PSD ((m/s^2)^2/Hz)",
        ),
        (
            "fig6b_bogie.svg",
            "Fig. 6(b): bogie-1 vertical acceleration PSD",
            "PSD ((m/s^2)^2/Hz)",
        ),
        (
            "fig6c_force.svg",
            "Fig. 6(c): wheel-1 wheel-rail force PSD (per wheel)",
            "PSD (N^2/Hz)",
        ),
    ];
    for (k, (file, title, yl)) in titles.iter().enumerate() {
        let s: Vec<(&str, Vec<(f64, f64)>)> = series
            .iter()
            .zip(&per_hz)
            .map(|((l, p), v)| {
                (
                    *l,
                    p[k].f_hz().into_iter().zip(v[k].iter().copied()).collect(),
                )
            })
            .collect();
        chart(
            &dir.join(file),
            title,
            "frequency (Hz)",
            yl,
            (true, true),
            &s,
        )?;
    }
    Ok(())
}
