//! Every statement of the paper's Section 6 beside what the library gives, with a verdict and the
//! criterion used. [`PaperResults::compute`] runs every figure once; the `paper` example writes
//! them and [`PaperResults::statements`] as `summary.md`.

use crate::error::Result;
use crate::paper::figures::{
    self, Curves, PeakPair, PropagationRow, ReceptanceRow, RigidComparison, Sigmas, Spectra,
};
use crate::scalar::Field;
use crate::stats::Psd;
use crate::study::Scenario;
use std::fmt::Write as _;

/// All computed figures of the paper (Figs 4–9).
#[derive(Debug, Clone)]
pub struct PaperResults {
    /// Fig. 4 rows, 0.5–100 Hz.
    pub fig4: Vec<PropagationRow>,
    /// Fig. 5 rows, 0.5–200 Hz.
    pub fig5: Vec<ReceptanceRow>,
    /// Fig. 6, symplectic: PSDs and σ.
    pub fig6_symplectic: Spectra,
    /// Fig. 6, FEM at 20 m margins: PSDs and σ.
    pub fig6_fem: Spectra,
    /// Fig. 7 at 160 km/h: (coupled, rigid).
    pub fig7: RigidComparison,
    /// Fig. 8: ν = 0.1, 0.2, 0.3 at 100 km/h.
    pub fig8: Vec<Curves>,
    /// Fig. 9: V = 80, 90, …, 250 km/h.
    pub fig9: Vec<Curves>,
    /// Peaks A and B of Fig. 9(a) for each speed of `fig9`.
    pub fig9_peaks: Vec<PeakPair>,
}

/// The verdict on one statement.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Verdict {
    /// The library's result meets the stated criterion.
    Agrees,
    /// It does not.
    Differs,
}

/// One statement of the paper set beside the library's result.
#[derive(Debug, Clone, PartialEq)]
pub struct Statement {
    /// Figure or section.
    pub figure: &'static str,
    /// What the paper says.
    pub paper: String,
    /// What the library gives.
    pub railvib: String,
    /// The criterion applied.
    pub criterion: String,
    /// The verdict.
    pub verdict: Verdict,
}

fn verdict(ok: bool) -> Verdict {
    if ok {
        Verdict::Agrees
    } else {
        Verdict::Differs
    }
}

impl PaperResults {
    /// Speeds of the Fig. 9 sweep, km/h: 80, 90, …, 250.
    pub fn sweep_speeds() -> Vec<f64> {
        (8..=25).map(|i| 10.0 * i as f64).collect()
    }

    /// Computes every figure with the paper's parameters and the readings of docs/conventions.md.
    ///
    /// # Errors
    /// Any numerical failure of the models (none is expected with the defaults).
    pub fn compute<A: Field>() -> Result<Self> {
        Self::compute_for::<A>(&Scenario::paper())
    }

    /// Computes every figure for `case` (the paper's case is [`Scenario::paper`]; a coarser
    /// `grid_density` gives a quick, less converged run).
    ///
    /// # Errors
    /// Any numerical failure of the models.
    pub fn compute_for<A: Field>(case: &Scenario) -> Result<Self> {
        let track = case.track;
        let fig4 = figures::fig4_propagation::<A>(&track, &figures::uniform_hz(0.5, 100.0, 0.5))?;
        let fig5 = figures::fig5_receptance::<A>(&track, &figures::uniform_hz(0.5, 200.0, 0.5))?;
        let fig6_symplectic = figures::fig6_symplectic::<A>(case)?;
        let fig6_fem = figures::fig6_fem::<A>(case, crate::track::fem::DEFAULT_MARGIN)?;
        let fig7 = figures::fig7_rigid::<A>(&Scenario {
            speed: 160.0 / 3.6,
            ..case.clone()
        })?;
        let fig8 = figures::fig8_damping::<A>(case, &[0.1, 0.2, 0.3])?;
        let fig9 = figures::fig9_velocity::<A>(case, &Self::sweep_speeds())?;
        let fig9_peaks = figures::track_body_peaks(&fig9);
        Ok(Self {
            fig4,
            fig5,
            fig6_symplectic,
            fig6_fem,
            fig7,
            fig8,
            fig9,
            fig9_peaks,
        })
    }

    fn at_speed(&self, v: f64) -> &Curves {
        self.fig9
            .iter()
            .min_by(|a, b| (a.value - v).abs().total_cmp(&(b.value - v).abs()))
            .expect("sweep is not empty")
    }

    /// The speed (km/h) at which peaks A and B have equal height, by linear interpolation of
    /// ln(B/A) between sweep speeds; `None` if they never cross.
    pub fn equal_peak_speed(&self) -> Option<f64> {
        let pts: Vec<(f64, f64)> = self
            .fig9_peaks
            .iter()
            .filter_map(|p| Some((p.speed_kmh, (p.b?.1 / p.a?.1).ln())))
            .collect();
        pts.windows(2).find_map(|w| {
            let ((v0, r0), (v1, r1)) = (w[0], w[1]);
            (r0 <= 0.0 && r1 >= 0.0 && r1 > r0).then(|| v0 + (v1 - v0) * (-r0) / (r1 - r0))
        })
    }

    /// Every statement of Section 6 with the library's result and a verdict.
    pub fn statements(&self) -> Vec<Statement> {
        let mut out = Vec::new();
        let mut push = |figure, paper: &str, railvib: String, criterion: &str, ok: bool| {
            out.push(Statement {
                figure,
                paper: paper.into(),
                railvib,
                criterion: criterion.into(),
                verdict: verdict(ok),
            })
        };
        // Fig. 4
        let outside: Vec<&PropagationRow> = self
            .fig4
            .iter()
            .filter(|r| r.f_hz <= 44.0 || r.f_hz >= 65.0)
            .collect();
        let worst = outside
            .iter()
            .map(|r| (r.abs_mu1 - r.abs_mu2).abs() / r.abs_mu2)
            .fold(0.0, f64::max);
        let below1 = outside.iter().all(|r| r.abs_mu2 < 1.0);
        push(
            "Fig. 4",
            "0-45 and 65-100 Hz: |mu1| and |mu2| almost identical and < 1",
            format!("max relative difference {worst:.1e}; all < 1: {below1}"),
            "difference < 1e-6 and both < 1",
            worst < 1e-6 && below1,
        );
        let band: Vec<&PropagationRow> = self
            .fig4
            .iter()
            .filter(|r| r.f_hz > 45.0 && r.f_hz < 64.0)
            .collect();
        let unit = band
            .iter()
            .filter(|r| (r.abs_mu2 - 1.0).abs() < 1e-9)
            .count();
        let mu1max = band.iter().map(|r| r.abs_mu1).fold(0.0, f64::max);
        push(
            "Fig. 4",
            "45-65 Hz: |mu1| significantly < 1, |mu2| = 1 for much of the range",
            format!(
                "|mu2| = 1 at {unit} of {} frequencies; max |mu1| = {mu1max:.3}",
                band.len()
            ),
            "|mu2| = 1 at >= 90 % of 45-64 Hz and |mu1| < 0.9",
            unit * 10 >= band.len() * 9 && mu1max < 0.9,
        );
        // Fig. 5
        let pk = self
            .fig5
            .iter()
            .max_by(|a, b| {
                a.abs_receptance_m_per_n
                    .total_cmp(&b.abs_receptance_m_per_n)
            })
            .map_or(f64::NAN, |r| r.f_hz);
        push(
            "Fig. 5",
            "the track resonates a little above 40 Hz",
            format!("peak at {pk:.1} Hz"),
            "peak in 40-46 Hz",
            (40.0..46.0).contains(&pk),
        );
        // Fig. 6 sigmas
        let (s, f) = (self.fig6_symplectic.sigmas, self.fig6_fem.sigmas);
        let names = [
            "car-body acceleration sigma",
            "bogie-1 acceleration sigma",
            "wheel-1 force sigma (per wheel)",
        ];
        let units = ["m/s^2", "m/s^2", "N"];
        let limits = [0.01, 0.05, 0.05];
        for k in 0..3 {
            let (p, o) = (Sigmas::PAPER.as_array()[k], s.as_array()[k]);
            let d = (o - p) / p;
            push(
                "Fig. 6",
                &format!("{}: {} {}", names[k], p, units[k]),
                format!("{o:.5} {} ({:+.2} %)", units[k], 100.0 * d),
                &format!(
                    "within {} % (issue #3's expectation for the readings of docs/conventions.md)",
                    100.0 * limits[k]
                ),
                d.abs() <= limits[k],
            );
        }
        let fd = s
            .as_array()
            .iter()
            .zip(f.as_array())
            .map(|(a, b)| ((a - b) / a).abs())
            .fold(0.0, f64::max);
        push(
            "Fig. 6",
            "present method and FEM (20 m margins) give identical sigmas",
            format!("largest relative difference {fd:.1e}"),
            "<= 1e-4 relative",
            fd <= 1e-4,
        );
        let bp = self.fig6_symplectic.psds[0]
            .peak_hz(0.5, 1000.0)
            .unwrap_or(f64::NAN);
        push(
            "Fig. 6",
            "body PSD has by far its largest values in the vicinity of 1.5 Hz",
            format!("body PSD peak at {bp:.2} Hz"),
            "peak in 0.8-2 Hz",
            (0.8..2.0).contains(&bp),
        );
        let bg40 = self.fig6_symplectic.psds[1]
            .peak_hz(30.0, 60.0)
            .unwrap_or(f64::NAN);
        let bg80 = self.fig6_symplectic.psds[1]
            .peak_hz(60.0, 120.0)
            .unwrap_or(f64::NAN);
        push(
            "Fig. 6",
            "bogie PSD has peaks at about 40 and 80 Hz",
            format!("local peaks at {bg40:.1} and {bg80:.1} Hz"),
            "peaks in 35-50 and 70-90 Hz",
            (35.0..50.0).contains(&bg40) && (70.0..90.0).contains(&bg80),
        );
        let hf = count_peaks(&self.fig6_symplectic.psds[2], 200.0, 1000.0);
        push(
            "Fig. 6",
            "force PSD has several more peaks in 200-1000 Hz",
            format!("{hf} local maxima in 200-1000 Hz (ripple of period V/2l_t included)"),
            ">= 3 local maxima",
            hf >= 3,
        );
        // Fig. 7
        let (c, r) = (&self.fig7.coupled, &self.fig7.rigid);
        let (bc, br) = (c[0].std_band(0.5, 20.0), r[0].std_band(0.5, 20.0));
        let dlow = (bc - br).abs() / bc;
        push(
            "Fig. 7",
            "excellent agreement in the low-frequency region (body, 160 km/h)",
            format!(
                "body sigma 0.5-20 Hz: coupled {bc:.4}, rigid {br:.4} m/s^2 ({:.2} %)",
                100.0 * dlow
            ),
            "within 2 %",
            dlow < 0.02,
        );
        let (pr, pc) = (
            r[1].peak_hz(20.0, 1000.0).unwrap_or(f64::NAN),
            c[1].peak_hz(20.0, 1000.0).unwrap_or(f64::NAN),
        );
        push(
            "Fig. 7",
            "rigid-track force PSD peaks near sqrt(k_h/M_w)/2pi = 201 Hz",
            format!("{pr:.1} Hz"),
            "within 190-212 Hz",
            (190.0..212.0).contains(&pr),
        );
        push(
            "Fig. 7",
            "coupled-model force PSD peaks at about 80 Hz",
            format!("{pc:.1} Hz"),
            "within 70-90 Hz",
            (70.0..90.0).contains(&pc),
        );
        // Fig. 8
        let b8: Vec<f64> = self
            .fig8
            .iter()
            .map(|c| c.sigmas.body_acc_std_m_s2)
            .collect();
        let g8: Vec<f64> = self
            .fig8
            .iter()
            .map(|c| c.sigmas.bogie1_acc_std_m_s2)
            .collect();
        let spread = (b8.iter().copied().fold(f64::NEG_INFINITY, f64::max)
            - b8.iter().copied().fold(f64::INFINITY, f64::min))
            / b8[1];
        push(
            "Fig. 8",
            "damping influences the body response insignificantly",
            format!(
                "body sigma {:.4}, {:.4}, {:.4} m/s^2 for nu = 0.1, 0.2, 0.3",
                b8[0], b8[1], b8[2]
            ),
            "spread < 1 %",
            spread < 0.01,
        );
        push(
            "Fig. 8",
            "increasing damping significantly reduces the bogie response",
            format!("bogie sigma {:.3}, {:.3}, {:.3} m/s^2", g8[0], g8[1], g8[2]),
            "strictly decreasing, by > 10 % from 0.1 to 0.3",
            g8[0] > g8[1] && g8[1] > g8[2] && g8[2] < 0.9 * g8[0],
        );
        // Fig. 9
        let dom = |v: f64| {
            self.at_speed(v).psds[0]
                .peak_hz(0.5, 4.0)
                .unwrap_or(f64::NAN)
        };
        let dmax = |v: f64| {
            let ps = &self.at_speed(v).psds[0];
            ps.values.iter().copied().fold(0.0, f64::max)
        };
        let (d120, d160, d250) = (dom(120.0), dom(160.0), dom(250.0));
        push(
            "Fig. 9",
            "120 km/h: body PSD peak at about 1.8 Hz",
            format!("{d120:.2} Hz"),
            "in 1.4-2.2 Hz",
            (1.4..2.2).contains(&d120),
        );
        push(
            "Fig. 9",
            "160 km/h: the peak decreases and shifts up to about 2 Hz",
            format!(
                "{d160:.2} Hz, height x{:.2} of 120 km/h's",
                dmax(160.0) / dmax(120.0)
            ),
            "in 1.7-2.4 Hz and lower than at 120 km/h",
            (1.7..2.4).contains(&d160) && dmax(160.0) < dmax(120.0),
        );
        push(
            "Fig. 9",
            "250 km/h: it increases greatly and shifts back to around 1 Hz",
            format!(
                "{d250:.2} Hz, height x{:.2} of 160 km/h's",
                dmax(250.0) / dmax(160.0)
            ),
            "in 0.8-1.3 Hz and > 1.5x the 160 km/h height",
            (0.8..1.3).contains(&d250) && dmax(250.0) > 1.5 * dmax(160.0),
        );
        let tracked: Vec<PeakPair> = self
            .fig9_peaks
            .iter()
            .filter(|p| p.a.is_some() && p.b.is_some())
            .copied()
            .collect();
        let right = tracked.windows(2).all(|w| {
            w[1].a.unwrap().0 > w[0].a.unwrap().0 && w[1].b.unwrap().0 > w[0].b.unwrap().0
        });
        let trend = tracked.windows(2).all(|w| {
            w[1].a.unwrap().1 < w[0].a.unwrap().1 && w[1].b.unwrap().1 > w[0].b.unwrap().1
        });
        push(
            "Fig. 9",
            "peaks A and B both move to the right as V increases; A decreases while B increases",
            format!(
                "tracked over {}-{} km/h: both move right: {right}; A falls and B rises: {trend}",
                tracked.first().map_or(f64::NAN, |p| p.speed_kmh),
                tracked.last().map_or(f64::NAN, |p| p.speed_kmh)
            ),
            "monotone at every step where both are in the band",
            right && trend && tracked.len() >= 5,
        );
        let eq = self.equal_peak_speed();
        push(
            "Fig. 9",
            "A and B are of equal height at approximately 190 km/h",
            eq.map_or("they do not cross".into(), |v| {
                format!("equal at {v:.0} km/h")
            }),
            "within 170-210 km/h",
            eq.is_some_and(|v| (170.0..210.0).contains(&v)),
        );
        let bmax = |v: f64| {
            self.at_speed(v).psds[1]
                .values
                .iter()
                .zip(&self.at_speed(v).psds[1].omega)
                .filter(|(_, w)| **w > 2.0 * std::f64::consts::PI * 20.0)
                .map(|(x, _)| *x)
                .fold(0.0, f64::max)
        };
        let ratio = bmax(160.0) / bmax(120.0);
        push(
            "Fig. 9",
            "bogie: the high-frequency peak at 120 km/h is almost equal to that at 160 km/h",
            format!("160/120 ratio of the peak above 20 Hz: {ratio:.2}"),
            "ratio within 0.75-1.33",
            (0.75..1.33).contains(&ratio),
        );
        let fmax = |v: f64| {
            self.at_speed(v).psds[2]
                .values
                .iter()
                .copied()
                .fold(0.0, f64::max)
        };
        let (f1, f2, f3) = (fmax(120.0), fmax(160.0), fmax(250.0));
        push(
            "Fig. 9",
            "wheel-rail force: the peak value increases with increasing velocity",
            format!("peak PSD {f1:.3e}, {f2:.3e}, {f3:.3e} N^2/(rad/s) at 120, 160, 250 km/h"),
            "increasing",
            f1 < f2 && f2 < f3,
        );
        out
    }

    /// The statements as a Markdown document.
    pub fn markdown(&self) -> String {
        let mut s =
            String::from("# railvib against Lu, Kennedy, Williams, Lin (2008), Section 6\n\n");
        s.push_str("Readings of the paper as in docs/conventions.md (eq. 30 short-wave part per cycle/m, wheelset 1 at mid-span, one beam element per span, band 0.5-1000 Hz, one-sided PSDs). Nothing is tuned to the paper's numbers.\n\n");
        s.push_str("| figure | the paper says | railvib gives | criterion | verdict |\n|---|---|---|---|---|\n");
        for st in self.statements() {
            let v = match st.verdict {
                Verdict::Agrees => "agrees",
                Verdict::Differs => "differs",
            };
            let _ = writeln!(
                s,
                "| {} | {} | {} | {} | {} |",
                st.figure,
                st.paper.replace('|', "\\|"),
                st.railvib.replace('|', "\\|"),
                st.criterion.replace('|', "\\|"),
                v
            );
        }
        s
    }
}

fn count_peaks(psd: &Psd, lo: f64, hi: f64) -> usize {
    let f = psd.f_hz();
    let v = &psd.values;
    (1..v.len().saturating_sub(1))
        .filter(|&i| f[i] >= lo && f[i] <= hi && v[i] > v[i - 1] && v[i] >= v[i + 1])
        .count()
}

/// Computes every figure, writes them into `dir` with `summary.md` (statements, the Fig. 6 σ
/// table and the sensitivity table), all files or none ([`crate::study::write_files`]), and
/// returns the Markdown. What `railvib paper` and the `paper` example do.
///
/// # Errors
/// Any numerical failure, or [`crate::Error::File`] naming a file that cannot be written.
pub fn write_paper<A: Field>(dir: &std::path::Path) -> Result<String> {
    write_paper_for::<A>(dir, &Scenario::paper())
}

/// Every file [`write_paper`] writes (the SVG charts with the `plot` feature): what
/// `railvib paper` checks before it computes anything ([`crate::study::check_outputs`]).
pub const OUTPUT_FILES: &[&str] = &[
    "fig4_propagation.csv",
    "fig4_propagation.svg",
    "fig5_receptance.csv",
    "fig5_receptance.svg",
    "fig6_psd.csv",
    "fig6a_body.svg",
    "fig6b_bogie.svg",
    "fig6c_force.svg",
    "fig7_psd.csv",
    "fig7a_body.svg",
    "fig7b_force.svg",
    "fig8_psd.csv",
    "fig8a_body.svg",
    "fig8b_bogie.svg",
    "fig8c_force.svg",
    "fig9_sweep.csv",
    "fig9_psd.csv",
    "fig9a_body.svg",
    "fig9b_bogie.svg",
    "fig9c_force.svg",
    "summary.md",
];

/// [`write_paper`] for another case (e.g. a coarser grid for a quick run).
///
/// # Errors
/// As [`write_paper`].
pub fn write_paper_for<A: Field>(dir: &std::path::Path, case: &Scenario) -> Result<String> {
    let r = PaperResults::compute_for::<A>(case)?;
    let mut files = figures::fig4_files(&r.fig4)?;
    files.extend(figures::fig5_files(&r.fig5)?);
    files.extend(figures::family_files(
        "fig6",
        "Fig. 6",
        &[
            ("symplectic".into(), &r.fig6_symplectic.psds),
            ("fem".into(), &r.fig6_fem.psds),
        ],
        &figures::PANELS3,
    )?);
    files.extend(figures::family_files(
        "fig7",
        "Fig. 7",
        &[
            ("coupled".into(), &r.fig7.coupled),
            ("rigid".into(), &r.fig7.rigid),
        ],
        &figures::PANELS7,
    )?);
    files.extend(figures::curves_files("fig8", "Fig. 8", "nu", &r.fig8)?);
    files.push(figures::fig9_sweep_file(&r.fig9));
    let three: Vec<_> = r
        .fig9
        .iter()
        .filter(|c| [120.0, 160.0, 250.0].contains(&c.value))
        .cloned()
        .collect();
    files.extend(figures::curves_files("fig9", "Fig. 9", "V_kmh", &three)?);
    let mut md = r.markdown();
    md.push_str("\n## Fig. 6 standard deviations (V = 100 km/h, nu = 0.2, 0.5-1000 Hz)\n\n");
    md.push_str("| response | paper | railvib (symplectic) | railvib (FEM, 20 m) | difference to paper |\n|---|---|---|---|---|\n");
    let names = [
        "car-body acceleration (m/s^2)",
        "bogie-1 acceleration (m/s^2)",
        "wheel-1 force per wheel (kN)",
    ];
    let scale = [1.0, 1.0, 1e-3];
    for k in 0..3 {
        let (p, o, f) = (
            Sigmas::PAPER.as_array()[k],
            r.fig6_symplectic.sigmas.as_array()[k],
            r.fig6_fem.sigmas.as_array()[k],
        );
        let _ = writeln!(
            md,
            "| {} | {:.4} | {:.4} | {:.4} | {:+.2} % |",
            names[k],
            p * scale[k],
            o * scale[k],
            f * scale[k],
            100.0 * (o - p) / p
        );
    }
    md.push_str(
        "\n## Sensitivity of the three sigmas to the readings the paper leaves implicit\n\n",
    );
    md.push_str("| reading | body (m/s^2) | bogie 1 (m/s^2) | wheel 1 (kN) |\n|---|---|---|---|\n");
    for row in figures::sensitivity::<A>(case)? {
        let a = row.sigmas.as_array();
        let _ = writeln!(
            md,
            "| {} | {:.4} | {:.4} | {:.3} |",
            row.reading,
            a[0],
            a[1],
            a[2] * 1e-3
        );
    }
    files.push(("summary.md".into(), md.clone()));
    // the list checked before computing must hold every file written
    if let Some((name, _)) = files
        .iter()
        .find(|(n, _)| !OUTPUT_FILES.contains(&n.as_str()))
    {
        return Err(crate::Error::InvalidInput {
            name: "files",
            reason: format!(
                "{name} is not in paper::summary::OUTPUT_FILES, the files checked before computing"
            ),
        });
    }
    crate::study::output::write_files(dir, &files)?;
    Ok(md)
}
