//! The coupled vehicle–track model: the two formulations agree, the grid is converged, the
//! Fig. 6 numbers against the paper, and a single-dof oscillator checks PEM + integration.
use crate::common;
use common::{c64_of, rel, Tol};
use railvib::coupled::{CoupledModel, Response, OUTPUTS};
use railvib::irregularity::PaperComposite;
use railvib::paper::figures::{fig6_symplectic, Sigmas};
use railvib::stats::Psd;
use railvib::study::Scenario;
use railvib::track::TrackParams;
use railvib::vehicle::VehicleParams;
use railvib::{c64, Error, Field};
use std::f64::consts::PI;

// Tolerances of this file, (c64, c32), each with its reason.
/// 26×26 against receptance coupling: both are direct solves of well-conditioned systems except
/// where X_a is ill-conditioned (Fig. 4 band edges), measured ≤ 4e-12 in c64; in c32 the
/// low-frequency vehicle block cancels ~1e3 between H_ww and the contact terms.
const FORMULATIONS: Tol = Tol {
    c64: 1e-9,
    c32: 1e-2,
};

fn max_rel_diff<A: Field>(a: &ndarray::Array2<A>, b: &ndarray::Array2<A>, row: usize) -> f64 {
    let scale = (0..4)
        .map(|c| c64_of(a[[row, c]]).norm())
        .fold(0.0, f64::max);
    (0..4)
        .map(|c| (c64_of(a[[row, c]]) - c64_of(b[[row, c]])).norm())
        .fold(0.0, f64::max)
        / scale
}

/// The paper's 26×26 system and the receptance coupling give the same transfer matrix.
/// c64: both are direct solves of well-conditioned systems except where X_a is ill-conditioned
/// (Fig. 4 band edges), measured ≤ 4e-12; 1e-9 leaves room. c32: 1e-2 — the low-frequency
/// vehicle block cancels ~1e3 between H_ww and the contact terms.
fn formulations_agree<A: Field>() {
    let t = FORMULATIONS.of::<A>();
    let tp = TrackParams::default();
    for offset in [0.27, 0.0, 0.5] {
        let m = CoupledModel::<A>::new(&VehicleParams::default(), &tp, offset).unwrap();
        for f in [0.7, 1.5, 10.0, 44.0, 55.0, 80.0, 300.0, 900.0] {
            let w = 2.0 * PI * f;
            let a = m.transfer(w).unwrap();
            let b = m.transfer_26(w).unwrap();
            for row in 0..OUTPUTS {
                let d = max_rel_diff(&a.h, &b.h, row);
                assert!(d < t, "f = {f} Hz, offset {offset}, row {row}: {d:e}");
            }
        }
    }
}
both!(formulations_agree);

/// Two wheels in the same cell (a short wheelbase) and wheels exactly over a sleeper work in both
/// formulations, and the results are continuous in the wheel position.
#[test]
fn same_cell_and_over_sleeper() {
    let v = VehicleParams {
        half_wheelbase: 0.2,
        ..VehicleParams::default()
    };
    let tp = TrackParams {
        elements_per_span: 2,
        ..TrackParams::default()
    };
    let w = 2.0 * PI * 60.0;
    let m = CoupledModel::<c64>::new(&v, &tp, 0.05).unwrap();
    let pos = m.wheel_positions();
    assert_eq!(
        m.track().locate(pos[0]).0,
        m.track().locate(pos[1]).0,
        "wheels 1, 2 share a cell"
    );
    let (a, b) = (m.transfer(w).unwrap(), m.transfer_26(w).unwrap());
    for row in 0..OUTPUTS {
        assert!(max_rel_diff(&a.h, &b.h, row) < 1e-9, "row {row}");
    }
    // continuity across a sleeper (cell boundary) for the default vehicle
    let tp = TrackParams::default();
    let f_at = |off: f64| {
        let m = CoupledModel::<c64>::new(&VehicleParams::default(), &tp, off).unwrap();
        m.transfer(w).unwrap().h[[railvib::coupled::FORCE_ROW0, 0]]
    };
    let (a0, a1, a2) = (f_at(0.0), f_at(1e-7), f_at(0.54 - 1e-7));
    assert!((a0 - a1).norm() < 1e-5 * a0.norm(), "{a0} vs {a1}");
    // ξ = 0 of one cell is ξ = l of the previous: same physical point
    assert!((a0 - a2).norm() < 1e-5 * a0.norm(), "{a0} vs {a2}");
}

/// σ is grid-independent: doubling the density of the default grid changes none of the three σ
/// by more than 1e-4 relative.
#[test]
fn sigma_is_grid_independent() {
    let base = Scenario::paper();
    let railvib::paper::figures::Spectra {
        psds: _,
        sigmas: s1,
    } = fig6_symplectic::<c64>(&base).unwrap();
    let s2 = fig6_symplectic::<c64>(&base.with_grid_density(2.0 * base.analysis.grid_density))
        .unwrap()
        .sigmas;
    for (a, b) in s1.as_array().iter().zip(s2.as_array()) {
        assert!(rel(*a, b) < 1e-4, "{a} vs {b}");
    }
    // and a coarse uniform grid is visibly off, which is why the default is dense
    let m = base.model::<c64>().unwrap();
    let coarse: Vec<f64> = (0..200).map(|i| 0.5 + i as f64 * (999.5 / 199.0)).collect();
    let p = m
        .psd(
            &PaperComposite::new(),
            base.speed,
            &coarse,
            &[Response::WheelForce(0)],
        )
        .unwrap()
        .psds;
    assert!(rel(p[0].std(), s1.wheel1_force_std_n) > 1e-3);
}

/// The three σ of Fig. 6 set beside the paper's (the last layer of the oracles: the paper
/// itself): body within 1 %, bogie and force within 5 % (issue #3's expectation), and the
/// paper's words on where the PSDs peak. The σ themselves are pinned in `regression.rs`.
#[test]
fn fig6_against_the_paper() {
    let railvib::paper::figures::Spectra { psds, sigmas: s } =
        fig6_symplectic::<c64>(&Scenario::paper()).unwrap();
    let p = Sigmas::PAPER;
    assert!(rel(s.body_acc_std_m_s2, p.body_acc_std_m_s2) < 0.01);
    assert!(rel(s.bogie1_acc_std_m_s2, p.bogie1_acc_std_m_s2) < 0.05);
    assert!(rel(s.wheel1_force_std_n, p.wheel1_force_std_n) < 0.05);
    // the paper's words on Fig. 6: body peak near 1.5 Hz; bogie peaks near 40 and 80 Hz
    let body_peak = psds[0].peak_hz(0.5, 1000.0).unwrap();
    assert!(body_peak > 0.8 && body_peak < 2.0, "{body_peak}");
    let force_peak = psds[2].peak_hz(20.0, 150.0).unwrap();
    assert!(force_peak > 70.0 && force_peak < 90.0, "{force_peak}");
    let pa = psds[1].peak_hz(30.0, 60.0).unwrap();
    assert!(pa > 35.0 && pa < 50.0, "{pa}");
}

/// c32 against c64 on the three Fig. 6 σ: single precision loses digits in the low-frequency
/// cancellation of the contact (u_rail + r − u_w ≪ r), which the force feels most: 1e-3 on the
/// accelerations, 1e-2 on the force.
#[test]
fn c32_agrees_with_c64() {
    let case = Scenario::paper().with_grid_density(0.25);
    let railvib::paper::figures::Spectra { psds: _, sigmas: a } =
        fig6_symplectic::<c64>(&case).unwrap();
    let railvib::paper::figures::Spectra { psds: _, sigmas: b } =
        fig6_symplectic::<railvib::c32>(&case).unwrap();
    assert!(
        rel(a.body_acc_std_m_s2, b.body_acc_std_m_s2) < 1e-3,
        "{a:?} {b:?}"
    );
    assert!(
        rel(a.bogie1_acc_std_m_s2, b.bogie1_acc_std_m_s2) < 1e-3,
        "{a:?} {b:?}"
    );
    assert!(
        rel(a.wheel1_force_std_n, b.wheel1_force_std_n) < 1e-2,
        "{a:?} {b:?}"
    );
}

/// Variance = integral of the PSD for a closed form: a single-dof oscillator m x'' + c x' + k x =
/// F(t), F white with one-sided S0: σ² = π S0 / (2 c k) (= π S0/(4 ζ ω_n³ m²)).
#[test]
fn sdof_white_noise_variance() {
    let (m, k, zeta, s0) = (2.0f64, 8.0e4, 0.05, 3.0);
    let wn = (k / m).sqrt();
    let c = 2.0 * zeta * wn * m;
    // below 1e-6 ω_n the missing variance is S0 ω_lo / k² ≈ 6e-8 relative; above 1e3 ω_n, 1e-17
    let omega: Vec<f64> = railvib::stats::log_grid(1e-6 * wn, 1e3 * wn, 200_000);
    let values: Vec<f64> = omega
        .iter()
        .map(|&w| {
            let h = ndarray::arr2(&[[c64::new(1.0, 0.0) / c64::new(k - m * w * w, c * w)]]);
            let pseudo = railvib::pem::pseudo_excitation::<c64>(w, &[0.0], &[1.0], s0);
            railvib::pem::pem_auto_psd(&h, &pseudo)[0]
        })
        .collect();
    let psd = Psd {
        name: "x".into(),
        unit: "m".into(),
        omega,
        values,
    };
    let exact = PI * s0 / (2.0 * c * k);
    assert!(
        rel(psd.variance(), exact) < 1e-5,
        "{} vs {exact}",
        psd.variance()
    );
}

#[test]
fn coupled_inputs_are_validated() {
    let (v, t) = (VehicleParams::default(), TrackParams::default());
    assert!(matches!(
        CoupledModel::<c64>::new(&v, &t, -0.1),
        Err(Error::InvalidParameter {
            name: "first_wheel_offset",
            ..
        })
    ));
    assert!(matches!(
        CoupledModel::<c64>::new(&v, &t, f64::NAN),
        Err(Error::InvalidParameter { .. })
    ));
    assert!(matches!(
        CoupledModel::<c64>::with_wheel_positions(&v, &t, [0.1, 0.1, 3.0, 4.0]),
        Err(Error::InvalidParameter {
            name: "wheel_position",
            ..
        })
    ));
    let m = CoupledModel::<c64>::new(&v, &t, 0.27).unwrap();
    assert!(matches!(
        m.transfer(0.0),
        Err(Error::InvalidParameter { name: "omega", .. })
    ));
    assert!(matches!(
        m.transfer(-1.0),
        Err(Error::InvalidParameter { name: "omega", .. })
    ));
    let unit = [c64::new(1e-3, 0.0); 4];
    assert!(matches!(
        m.pseudo_response(f64::NAN, &unit),
        Err(Error::InvalidParameter { name: "omega", .. })
    ));
    let mut bad = unit;
    bad[2] = c64::new(0.0, f64::INFINITY);
    match m.pseudo_response(10.0, &bad) {
        Err(Error::InvalidInput {
            name: "pseudo",
            reason,
        }) => {
            assert!(reason.contains("amplitude 2"), "{reason}")
        }
        other => panic!("{:?}", other.map(|r| r.solver)),
    }
    assert!(m.pseudo_response(10.0, &unit).is_ok());
    assert!(matches!(
        m.psd(
            &PaperComposite::new(),
            0.0,
            &[1.0],
            &[Response::CAR_BODY_ACCELERATION]
        ),
        Err(Error::InvalidParameter { name: "speed", .. })
    ));
}

/// The physical receptance (14 × 14: vehicle dofs and the rail under each wheel, under external
/// forces) against the transfer from the irregularity: the irregularity r_j acts as the force
/// pair +k_h r_j on wheelset j and −k_h r_j on the rail under it, so column j of the transfer is
/// `k_h (H_c[:, w_j] − H_c[:, t_j])` on the vehicle and rail rows. Two different routes through
/// the coupling algebra; c64 to 1e-9 of each row's size (the pair's two terms cancel at low
/// frequency, where u_w ≈ u_rail + r).
#[test]
fn physical_receptance_reproduces_the_transfer() {
    let v = VehicleParams {
        half_wheelbase: 1.3,
        ..VehicleParams::default()
    };
    let m = CoupledModel::<c64>::new(&v, &TrackParams::default(), 0.11).unwrap();
    let kh = m.vehicle().contact_stiffness();
    for f in [0.8, 6.0, 43.0, 120.0, 700.0] {
        let w = 2.0 * PI * f;
        let hc = m.physical_receptance(w).unwrap();
        let t = m.transfer(w).unwrap();
        for (row_c, row_t) in (0..10)
            .map(|r| (r, r))
            .chain((0..4).map(|i| (10 + i, 14 + i)))
        {
            let scale = (0..4).map(|j| t.h[[row_t, j]].norm()).fold(0.0, f64::max);
            for j in 0..4 {
                let via = (hc[[row_c, 6 + j]] - hc[[row_c, 10 + j]]) * kh;
                let d = (via - t.h[[row_t, j]]).norm();
                assert!(
                    d <= 1e-9 * scale,
                    "f = {f} Hz, row {row_t}, input {j}: {via} vs {}",
                    t.h[[row_t, j]]
                );
            }
        }
    }
}

/// Eq. 7: the velocity and acceleration PSDs are ω² and ω⁴ times the displacement PSD, and the
/// per-wheel force PSD a quarter of the wheelset's, for every vehicle dof and wheelset (computed
/// here from the displacement and wheelset-force PSDs that `psd` returns). 1e-12 relative: one
/// product each.
#[test]
fn eq7_velocity_acceleration_and_per_wheel_factors() {
    let m =
        CoupledModel::<c64>::new(&VehicleParams::default(), &TrackParams::default(), 0.27).unwrap();
    let f = [0.7, 3.0, 41.0, 260.0];
    let sp = PaperComposite::new();
    let mut resp = Vec::new();
    for i in 0..10 {
        resp.extend([
            Response::Displacement(i),
            Response::Velocity(i),
            Response::Acceleration(i),
        ]);
    }
    for i in 0..4 {
        resp.extend([Response::WheelsetForce(i), Response::WheelForce(i)]);
    }
    let p = m.psd(&sp, 120.0 / 3.6, &f, &resp).unwrap().psds;
    for (k, &fk) in f.iter().enumerate() {
        let w = 2.0 * PI * fk;
        for i in 0..10 {
            let d = p[3 * i].values[k];
            assert!(
                rel(p[3 * i + 1].values[k], w * w * d) < 1e-12,
                "velocity {i} at {fk} Hz"
            );
            assert!(
                rel(p[3 * i + 2].values[k], w.powi(4) * d) < 1e-12,
                "acceleration {i}"
            );
        }
        for i in 0..4 {
            let s = p[30 + 2 * i].values[k];
            assert!(
                rel(p[31 + 2 * i].values[k], 0.25 * s) < 1e-12,
                "per-wheel force {i}"
            );
        }
    }
}

/// ν = 0: the fast path's choice of the right-going wave on the unit circle (power flow) against
/// the general path's own choice, across the pass band of Fig. 4 (45–65 Hz) and up to 2.5 kHz,
/// for 1, 2 and 3 elements per span: every output row to 1e-9 of its size (as the property test
/// `fast_equals_general`, which meets ν = 0 in a pass band only in a few of its cases).
#[test]
#[allow(clippy::needless_range_loop)]
fn fast_path_picks_the_same_waves_undamped() {
    use railvib::coupled::SolverChoice;
    for ne in 1..=3 {
        let tp = TrackParams {
            loss_angle: 0.0,
            elements_per_span: ne,
            ..TrackParams::default()
        };
        let m = CoupledModel::<c64>::new(&VehicleParams::default(), &tp, 0.2).unwrap();
        let lapack = m.clone().with_solver(SolverChoice::Lapack).unwrap();
        let kernel = m.with_solver(SolverChoice::TwoDofKernel).unwrap();
        for f in [
            46.0, 50.0, 55.0, 60.0, 64.0, 150.0, 420.0, 900.0, 1500.0, 2500.0,
        ] {
            let w = 2.0 * PI * f;
            let (Ok(a), Ok(b)) = (lapack.transfer(w), kernel.transfer_array(w).map(|t| t.h)) else {
                panic!("a path failed at {f} Hz, ne {ne}");
            };
            for r in 0..OUTPUTS {
                let scale = (0..4).map(|c| a.h[[r, c]].norm()).fold(1e-300, f64::max);
                for c in 0..4 {
                    let d = (a.h[[r, c]] - b[r][c]).norm();
                    assert!(
                        d < 1e-9 * scale,
                        "f = {f} Hz, ne {ne}, row {r}: {d:e} of {scale:e}"
                    );
                }
            }
        }
    }
}

/// An undamped Timoshenko track of short spans (0.41 m, three elements per span) and stiff
/// elements (the c32 cases below; the rest of Table 2).
fn short_stiff_timoshenko() -> TrackParams {
    TrackParams {
        rail_mass_per_length: 84.13,
        rail_bending_stiffness: 7.309e6,
        railpad_stiffness: 1.5358e8,
        sleeper_spacing: 0.40824,
        loss_angle: 0.0,
        elements_per_span: 3,
        rail_model: railvib::track::RailModel::Timoshenko,
        rail_shear_stiffness: 5.44e8,
        rail_rotary_inertia: 0.5859,
        ..TrackParams::default()
    }
}

/// c32 on short, stiff Timoshenko elements (0.41 m spans, three elements, stiffnesses ~1e10):
/// the kernel's dispersion coefficients are quadratic in the face blocks and their
/// discriminant quadratic again — ~1e40, beyond f32 — and the c32 kernel answered `G = 0` (every
/// rail row 100 % off, the wheel forces 290 %) without declining. It now works on the blocks
/// divided by a power of two near ‖K_ab‖, and in f64 for every scalar. Every row within 2e-2 of
/// the c64 LAPACK path (c32's stated accuracy, kept although the kernel's part is now f64's:
/// what is asserted is the c32 model; measured ≤ 3.1e-6, 2.3e-3 with the kernel in f32), with no
/// fallback, 20 Hz–3 kHz.
#[test]
fn c32_kernel_on_stiff_short_elements() {
    let p = short_stiff_timoshenko();
    common::assert_c32_kernel_rows(
        &p,
        0.0,
        &[20.0, 200.0, 1000.0, 1983.63, 2500.0, 3000.0],
        2e-2,
    );
}

/// c32 between far wheels: on an undamped track in a stop band at 1.98 kHz (the slow wave has
/// μ = −0.98, the other 0.14) the receptance between wheelsets 43 cells apart was 3 % off in
/// c32 while the kernel's waves were computed in f32 (an error e in T_a grows as k|μ|^{k−1} e
/// over k cells of powers), and the car-body rows 16 %. The kernel now works in f64 for every
/// scalar and rounds G once. Against the c64 LAPACK path: every G entry within 1e-3 (measured
/// ≤ 3.7e-6) and every transfer row within 2e-2 (c32's stated accuracy; measured 7.2e-6), with
/// no fallback.
#[test]
fn c32_kernel_between_far_wheels() {
    use railvib::coupled::SolverChoice;
    let p = TrackParams {
        sleeper_mass: 221.05,
        ballast_mass: 717.23,
        ballast_stiffness: 6.4598e8,
        subgrade_stiffness: 1.9407e8,
        ..short_stiff_timoshenko()
    };
    let v = VehicleParams::default();
    let off = 0.5129 * p.sleeper_spacing;
    let lapack = CoupledModel::<c64>::new(&v, &p, off)
        .unwrap()
        .with_solver(SolverChoice::Lapack)
        .unwrap();
    let m32 = CoupledModel::<railvib::c32>::new(&v, &p, off).unwrap();
    let w = 2.0 * PI * 1983.63;
    let (g, g32) = (
        lapack.rail_receptance(w).unwrap(),
        m32.rail_receptance(w).unwrap(),
    );
    for i in 0..4 {
        for j in 0..4 {
            let e = (c64_of(g32[[i, j]]) - g[[i, j]]).norm() / g[[i, j]].norm();
            assert!(e <= 1e-3, "G[{i}][{j}]: {e:e}");
        }
    }
    common::assert_c32_kernel_rows(&p, off, &[1983.63], 2e-2);
}

/// No silent fallback, and no silent wrong answer. Undamped (ν = 0), the clamped interior of a
/// cell (sleeper on its railpad under a clamped rail, ballast on the subgrade) resonates at the
/// lower root of `det(K_ii − ω² M_ii) = 0` (64.5 Hz): there the condensed blocks of the cell are
/// dominated by `1/(λ_k − ω²)`, the two-dof kernel declines the frequency, and LAPACK's pivoted
/// LU of `D_ii` used to answer — 14 % off (rail receptance 5.85e-11 m/N against 6.80e-11 a
/// relative 1e-9 away): its semi-infinite stiffnesses fail the chain's own equations (backward
/// error 0.1), so it now refuses too, naming the frequency, and every way of asking says so —
/// the transfer, a sweep, the allocation-free sweep, the strict kernel. A relative 1e-7 away
/// both answer, and agree (1e-8).
#[test]
fn a_declined_frequency_is_reported_not_hidden() {
    use railvib::coupled::{Solver, SolverChoice};

    let t = TrackParams {
        loss_angle: 0.0,
        ..TrackParams::default()
    };
    let m = CoupledModel::<c64>::new(&VehicleParams::default(), &t, 0.27).unwrap();
    assert_eq!(m.plan().solver(), Solver::TwoDofKernel);
    let (kp, kb, kf) = (
        t.railpad_stiffness,
        t.ballast_stiffness,
        t.subgrade_stiffness,
    );
    let (ms, mb) = (t.sleeper_mass, t.ballast_mass);
    // det [[kp + kb − λ ms, −kb], [−kb, kb + kf − λ mb]] = a λ² + b λ + c
    let (a, b, c) = (
        ms * mb,
        -((kp + kb) * mb + (kb + kf) * ms),
        (kp + kb) * (kb + kf) - kb * kb,
    );
    let w = ((-b - (b * b - 4.0 * a * c).sqrt()) / (2.0 * a)).sqrt();
    let f = w / (2.0 * PI);
    assert!((f - 64.49).abs() < 0.01, "{f}");
    let refused = |r: railvib::Result<railvib::coupled::Transfer<c64>>, what: &str| match r {
        Err(Error::Singular { what: got, omega }) => {
            assert!(got.contains(what), "{got}");
            assert_eq!(omega, w);
        }
        other => panic!(
            "expected a refusal at {f} Hz, got {:?}",
            other.map(|t| t.solver)
        ),
    };
    // the model (kernel, then LAPACK) and LAPACK alone refuse: S's stiffnesses fail the check
    refused(m.transfer(w), "do not satisfy the chain's equations");
    let lapack = m.clone().with_solver(SolverChoice::Lapack).unwrap();
    assert_eq!(lapack.plan().solver(), Solver::Lapack);
    refused(lapack.transfer(w), "do not satisfy the chain's equations");
    // the strict kernel refuses, naming the interior
    let strict = m.clone().with_solver(SolverChoice::TwoDofKernel).unwrap();
    refused(strict.transfer(w), "interior");
    // a neighbouring frequency is the kernel's, and LAPACK agrees there
    let near = m.transfer(w * (1.0 + 1e-7)).unwrap();
    assert_eq!(
        (near.solver, near.fallback.clone()),
        (Solver::TwoDofKernel, None)
    );
    let l = lapack.transfer(w * (1.0 + 1e-7)).unwrap();
    let scale = l.h.iter().map(|z| z.norm()).fold(0.0, f64::max);
    let diff = (&near.h - &l.h)
        .iter()
        .map(|z| z.norm())
        .fold(0.0, f64::max);
    assert!(diff <= 1e-8 * scale, "{diff:e}");
    // sweeps through it are errors naming it, not silent substitutes
    let grid = [0.5 * f, f, 2.0 * f];
    let sp = PaperComposite::new();
    assert!(m
        .psd(&sp, 30.0, &grid, &[Response::CAR_BODY_ACCELERATION])
        .is_err());
    let mut out = vec![vec![0.0; grid.len()]; railvib::coupled::OUTPUTS];
    assert!(m.psd_into(&sp, 30.0, &grid, &mut out).is_err());
    assert!(strict
        .psd(&sp, 30.0, &grid, &[Response::CAR_BODY_ACCELERATION])
        .is_err());
}

/// The plan says why: LAPACK for a mesh beyond the kernel's stack size, with the reason; the
/// strict kernel refused there by name.
#[test]
fn the_plan_says_which_solver_and_why() {
    use railvib::coupled::{Solver, SolverChoice};

    let t = TrackParams {
        elements_per_span: 20,
        ..TrackParams::default()
    };
    let m = CoupledModel::<c64>::new(&VehicleParams::default(), &t, 0.27).unwrap();
    assert_eq!(m.plan().solver(), Solver::Lapack);
    assert!(m.plan().reason().contains("44 dofs"), "{}", m.plan());
    let tr = m.transfer(2.0 * PI * 50.0).unwrap();
    assert_eq!((tr.solver, tr.fallback), (Solver::Lapack, None));
    match m.with_solver(SolverChoice::TwoDofKernel) {
        Err(Error::InvalidInput { name, reason }) => {
            assert_eq!(name, "solver");
            assert!(reason.contains("44 dofs"), "{reason}");
        }
        other => panic!("expected a refusal, got {:?}", other.map(|m| m.plan())),
    }
    let rigid = CoupledModel::<c64>::new(&VehicleParams::default(), &TrackParams::default(), 0.27)
        .unwrap()
        .with_track_model(railvib::coupled::TrackModel::Rigid)
        .unwrap();
    assert_eq!(rigid.plan().solver(), Solver::Rigid);
    assert_eq!(rigid.transfer(100.0).unwrap().solver, Solver::Rigid);
}

/// The plan (the two-dof kernel, PEM's one load case) against the general LAPACK path on the
/// paper's case, every response of a run at 100 km/h, 2000 frequencies over 0.5–1000 Hz (c64):
/// σ within 1e-12 (measured 1.6e-15) and each PSD value within 1e-11 of the general path's
/// (measured 4.7e-12: the car-body pitch near a deep minimum of its PSD, where the value is
/// orders below its neighbours and the two paths' different elimination orders show).
#[test]
fn the_plan_equals_the_general_path_on_the_papers_case() {
    use railvib::coupled::{Solver, SolverChoice};
    let (v, t) = (VehicleParams::default(), TrackParams::default());
    let m = CoupledModel::<c64>::new(&v, &t, 0.5 * t.sleeper_spacing).unwrap();
    assert_eq!(m.plan().solver(), Solver::TwoDofKernel);
    let g = m.clone().with_solver(SolverChoice::Lapack).unwrap();
    let grid = railvib::stats::log_grid(0.5, 1000.0, 2000);
    let resp: Vec<Response> = railvib::study::run_responses()
        .into_iter()
        .map(|r| r.0)
        .collect();
    let sp = PaperComposite::new();
    let a = m.psd(&sp, 100.0 / 3.6, &grid, &resp).unwrap();
    let b = g.psd(&sp, 100.0 / 3.6, &grid, &resp).unwrap();
    assert!(a.fallbacks.is_empty());
    for (pa, pb) in a.psds.iter().zip(&b.psds) {
        assert!(
            rel(pa.std(), pb.std()) <= 1e-12,
            "{}: σ {} vs {}",
            pa.name,
            pa.std(),
            pb.std()
        );
        for (k, (x, y)) in pa.values.iter().zip(&pb.values).enumerate() {
            assert!(
                (x - y).abs() <= 1e-11 * y.abs(),
                "{} at {} Hz: {x:e} vs {y:e}",
                pa.name,
                grid[k]
            );
        }
    }
}

/// Units do not matter: every stiffness and every mass of the track times 2^266 (~1e80; exact
/// in binary) leaves its dynamics unchanged and divides its receptances by 2^266. The kernel's
/// dispersion discriminant is quartic in the face stiffnesses (~1e90 here): unscaled it
/// overflowed f64. Measured: bit-identical (the kernel works on the face blocks divided by a
/// power of two); asserted 1e-12 of each entry, at 0.5 Hz–3 kHz, with no fallback.
#[test]
#[allow(clippy::needless_range_loop)]
fn the_kernel_does_not_care_for_units() {
    use railvib::coupled::Solver;
    let p = TrackParams::default();
    let s = 2f64.powi(266);
    let big = TrackParams {
        rail_mass_per_length: p.rail_mass_per_length * s,
        rail_bending_stiffness: p.rail_bending_stiffness * s,
        sleeper_mass: p.sleeper_mass * s,
        ballast_mass: p.ballast_mass * s,
        railpad_stiffness: p.railpad_stiffness * s,
        ballast_stiffness: p.ballast_stiffness * s,
        subgrade_stiffness: p.subgrade_stiffness * s,
        rail_shear_stiffness: p.rail_shear_stiffness * s,
        rail_rotary_inertia: p.rail_rotary_inertia * s,
        ..p
    };
    let v = VehicleParams::default();
    let m = CoupledModel::<c64>::new(&v, &p, 0.27).unwrap();
    let mb = CoupledModel::<c64>::new(&v, &big, 0.27).unwrap();
    assert_eq!(mb.plan().solver(), Solver::TwoDofKernel);
    for f in [0.5, 50.0, 500.0, 3000.0] {
        let w = 2.0 * PI * f;
        let g = m.rail().contact_receptance(w).unwrap().g;
        let sol = mb.rail().contact_receptance(w).unwrap();
        assert_eq!(
            (sol.solver, sol.fallback),
            (Solver::TwoDofKernel, None),
            "{f} Hz"
        );
        for i in 0..4 {
            for j in 0..4 {
                let e = (sol.g[i][j] * s - g[i][j]).norm() / g[i][j].norm();
                assert!(e <= 1e-12, "{f} Hz G[{i}][{j}]: {e:e}");
            }
        }
    }
}

/// A solver asked for where it does not apply is refused by name, never dropped: on a pattern
/// of spans (cyclic reduction), on the FEM and the rigid track, and a change to the FEM or
/// rigid track after a solver was asked for. `Auto` is taken everywhere, and the uniform
/// track still takes every choice.
#[test]
fn a_solver_that_does_not_apply_is_refused_by_name() {
    use railvib::coupled::{SolverChoice, TrackModel};
    use railvib::track::pattern::Pattern;
    let v = VehicleParams::default();
    let t = TrackParams::default();
    let uniform = || CoupledModel::<c64>::new(&v, &t, 0.27).unwrap();
    let named = |r: railvib::Result<CoupledModel<c64>>, key: &str| match r {
        Err(Error::InvalidInput { name, reason }) => {
            assert_eq!(name, key, "{reason}");
            reason
        }
        other => panic!("expected a refusal naming {key}, got {other:?}"),
    };
    let pattern = Pattern::uniform(&t, 3).unwrap();
    let on_pattern = || CoupledModel::<c64>::on_pattern(&v, &pattern, 0.27).unwrap();
    for choice in [SolverChoice::Lapack, SolverChoice::TwoDofKernel] {
        let why = named(on_pattern().with_solver(choice), "solver");
        assert!(why.contains("CyclicReduction"), "{why}");
        for kind in [TrackModel::Fem { margin: 20.0 }, TrackModel::Rigid] {
            let m = uniform().with_track_model(kind).unwrap();
            named(m.with_solver(choice), "solver");
            named(
                uniform()
                    .with_solver(choice)
                    .unwrap()
                    .with_track_model(kind),
                "model",
            );
        }
        assert!(uniform().with_solver(choice).is_ok());
    }
    assert!(on_pattern().with_solver(SolverChoice::Auto).is_ok());
    let fem = uniform()
        .with_track_model(TrackModel::Fem { margin: 20.0 })
        .unwrap();
    assert!(fem.with_solver(SolverChoice::Auto).is_ok());
    let back = uniform()
        .with_solver(SolverChoice::Lapack)
        .unwrap()
        .with_track_model(TrackModel::Symplectic)
        .unwrap();
    assert_eq!(back.plan().solver(), railvib::coupled::Solver::Lapack);
}
