"""The documented shapes, dtypes and units of every array, and that each level's numbers
are the crate's (one computation seen through two doors agrees exactly)."""

import math

import numpy as np

import railvib

TRAPZ = getattr(np, "trapezoid", None) or np.trapz  # NumPy 2 renamed it


def test_transfer_and_receptance_shapes():
    m = railvib.CoupledModel()
    w = 2 * np.pi * np.array([5.0, 1.0, 50.0])  # any order
    h = m.transfer(w)
    assert h.shape == (18, 4, 3) and h.dtype == np.complex128
    assert np.array_equal(m.transfer(w[::-1])[:, :, ::-1], h)  # per frequency, order-free
    assert np.array_equal(m.transfer(w, parallel=False), h)
    assert np.array_equal(m.transfer(w[1]), h[:, :, 1:2])  # a scalar is one frequency
    g = m.rail_receptance(w)
    assert g.shape == (4, 4, 3) and g.dtype == np.complex128
    assert np.allclose(g, np.transpose(g, (1, 0, 2)), rtol=1e-9, atol=0)  # reciprocity
    assert len(railvib.TRANSFER_ROWS) == 18
    assert m.wheel_positions[1] - m.wheel_positions[0] == 2 * railvib.VehicleParams()["half_wheelbase"]


def test_rigid_track_has_no_rail_receptance():
    m = railvib.CoupledModel(track_model="rigid")
    assert np.all(m.rail_receptance([10.0]) == 0)
    assert "rigid" in m.plan


def test_psd_result():
    m = railvib.CoupledModel()
    f = np.geomspace(1.0, 100.0, 50)
    p = m.psd(railvib.Spectrum("fra-5"), 30.0, f, ["car_body_acceleration", "velocity:0", "wheel_force:1"])
    assert list(p.psd_per_rad_s) == ["car_body_acceleration", "velocity:0", "wheel_force:1"]
    assert p.units == {"car_body_acceleration": "m/s^2", "velocity:0": "m/s", "wheel_force:1": "N"}
    for v in p.psd_per_rad_s.values():
        assert v.shape == (50,) and v.dtype == np.float64
    # σ by the trapezoidal rule over the grid, per rad/s
    for name, v in p.psd_per_rad_s.items():
        assert math.isclose(p.sigma[name], math.sqrt(TRAPZ(v, p.omega)), rel_tol=1e-12)
    assert p.fallbacks == []
    # the parallel sweep is bit-identical to the serial one
    q = m.psd(railvib.Spectrum("fra-5"), 30.0, f, ["car_body_acceleration"], parallel=False)
    assert np.array_equal(q.psd_per_rad_s["car_body_acceleration"], p.psd_per_rad_s["car_body_acceleration"])


def test_model_from_params_and_dicts():
    a = railvib.CoupledModel(vehicle={"car_body_mass": 30000.0}, track=railvib.TrackParams(loss_angle=0.1))
    b = railvib.CoupledModel(vehicle=railvib.VehicleParams(car_body_mass=30000.0), track={"loss_angle": 0.1})
    assert np.array_equal(a.transfer([20.0]), b.transfer([20.0]))
    assert not np.array_equal(a.transfer([20.0]), railvib.CoupledModel().transfer([20.0]))


def test_params_round_trip():
    v = railvib.VehicleParams(car_body_mass=30000.0)
    d = v.to_dict()
    assert d["car_body_mass"] == 30000.0 and d["bogie_mass"] == 3000.0
    assert railvib.VehicleParams(d) == v
    assert railvib.VehicleParams().static_wheel_load() > 0
    assert railvib.TrackParams()["sleeper_spacing"] == 0.54
    sc = railvib.Scenario.from_dict({"vehicle": {"car_body_mass": 30000.0}})
    assert sc.vehicle == v
    assert railvib.Scenario.from_dict(sc.to_dict()).to_dict() == sc.to_dict()


def test_scenario_from_toml_file_and_dict_agree(tmp_path):
    text = '[excitation]\nspeed_kmh = 120.0\nspectrum = "fra-4"\n'
    path = tmp_path / "s.toml"
    path.write_text(text)
    a = railvib.Scenario.from_file(path)
    b = railvib.Scenario.from_toml(text)
    c = railvib.Scenario.from_dict({"excitation": {"speed_kmh": 120.0, "spectrum": "fra-4"}})
    assert a.speed == b.speed == c.speed == 120.0 / 3.6
    assert a.spectrum.key == c.spectrum.key == "fra-4"
    assert a.resolved() == b.resolved()


def test_spectra_arrays():
    s = railvib.Spectrum("paper")
    om = np.geomspace(0.01, 30.0, 64)
    v = s.psd(om)
    assert v.shape == (64,) and v.dtype == np.float64 and np.all(v > 0)
    assert np.array_equal(s.temporal(om * 25.0, 25.0), s.psd(om * 25.0 / 25.0) / 25.0)
    t = railvib.Spectrum.table([0.1, 1.0, 10.0], [1e-4, 1e-6, 1e-8])
    assert math.isclose(t.psd([1.0])[0], 1e-6, rel_tol=1e-12)
    assert math.isclose(t.psd([np.sqrt(10.0)])[0], 1e-7, rel_tol=1e-12)  # log-log interpolation
    for name in ["fra-1", "fra-6", "german-low", "german-high"]:
        assert railvib.Spectrum(name).key == name


def test_profiles_and_welch():
    s = railvib.Spectrum("fra-5")
    args = dict(length=200.0, spacing=0.05, wavelength_min=0.5, wavelength_max=50.0)
    x, z = railvib.profile_sample(s, seed=3, index=2, **args)
    assert x.shape == z.shape == (4000,) and z.dtype == np.float64
    assert np.array_equal(x, np.arange(4000) * 0.05)
    # the mean square of every sample: Parseval, to rounding
    assert math.isclose(np.mean(z**2), railvib.mean_square(s, **args), rel_tol=1e-9)
    xs, zs = railvib.profile_samples(s, count=3, seed=3, **args)
    assert zs.shape == (3, 4000) and np.array_equal(zs[2], z) and np.array_equal(xs, x)
    om, est = railvib.welch(z, 0.05, 512)
    assert om.shape == est.shape == (255,)
    assert math.isclose(om[0], 2 * np.pi / (512 * 0.05), rel_tol=1e-12)


def test_scenario_profile_is_the_sample_of_its_spec():
    sc = railvib.Scenario.from_dict({"excitation": {"spectrum": "fra-5"}})
    x, z = sc.profile(100.0, seed=7)
    lmin = sc.speed / 1000.0
    x2, z2 = railvib.profile_sample(sc.spectrum, 100.0, 0.25 * lmin, lmin, sc.speed / 0.5, seed=7)
    assert np.array_equal(z, z2) and np.array_equal(x, x2)


def test_track_tables():
    f = np.array([10.0, 100.0, 1000.0])
    t = railvib.track_tables(f)
    assert t.mu.shape == (3, 2) and t.mu.dtype == np.complex128
    assert np.all(np.abs(t.mu) < 1)  # the decaying waves (sorted by modulus)
    assert t.receptance.shape == (3, 2) and t.receptance_names == ["mid_span", "over_sleeper"]
    p = railvib.track_tables(f, positions=[0.0, 0.1, 0.27])
    assert p.receptance.shape == (3, 3)
    # over a sleeper (x = 0) both ways
    assert np.array_equal(p.receptance[:, 0], t.receptance[:, 1])


def test_pattern_track_tables():
    sc = railvib.Scenario.from_dict({
        "analysis": {"points": 20, "f_max_hz": 200.0},
        "track": {"pattern": {"spans": 4, "sleepers": [{"span": 4, "ballast_stiffness": 4.8e6}]}},
    })
    t = sc.track_tables()
    assert t.mu.shape == (20, 2)
    assert (
        t.receptance_names == sum(([f"span{k}_mid", f"sleeper{k}"] for k in range(1, 5)), [])
    )
    assert t.receptance.shape == (20, 8)
    uniform = railvib.Scenario.from_dict({"analysis": {"points": 20, "f_max_hz": 200.0}}).track_tables()
    # below the track's resonances (quasi-static), the voided sleeper (the right end of span 4)
    # is the softest sleeper of the pattern, and softer than a sleeper of the uniform track
    low = t.f_hz < 20.0
    assert np.count_nonzero(low) >= 5 and np.array_equal(t.f_hz, uniform.f_hz)
    over = np.abs(t.receptance[low][:, 1::2])
    assert np.all(over[:, 3] > over[:, :3].max(axis=1))
    assert np.all(over[:, 3] > np.abs(uniform.receptance[low, 1]))


def test_simulation(tmp_path):
    sc = railvib.Scenario.from_dict({
        "track": {"damping": "viscous"},
        "analysis": {"f_max_hz": 40.0, "f_min_hz": 1.0},
        "simulation": {"samples": 2, "duration_s": 2.0, "warm_up_s": 0.5},
    })
    r = sc.simulate()
    assert r.names == list(railvib.SIMULATED)
    assert set(r.std) == set(railvib.SIMULATED) == set(r.pem_std)
    m = r.time.shape[0]
    assert r.record.shape == (m, 7) and r.time.dtype == np.float64
    assert r.psd_samples.shape == (2, r.psd_omega.shape[0], 7)
    assert r.loss_of_contact_fraction.shape == (4,)
    assert r.std == r.summary["std"] and r.pem_std == r.summary["pem_std"]
    assert r.expected_std == r.summary["discretisation"]["expected_std"]
    # the first sample's record, every step finite
    assert r.record.dtype == np.float64 and np.all(np.isfinite(r.record))
    r.write(tmp_path / "sim")
    import json

    assert json.loads((tmp_path / "sim" / "simulation.json").read_text())["std"] == r.std


def test_simulation_needs_viscous_damping():
    with np.testing.assert_raises(railvib.ParameterError) as e:
        railvib.Scenario.paper().simulate()
    assert e.exception.key == "track.damping"


def test_model_on_a_pattern():
    sc = railvib.Scenario.from_dict({
        "track": {"pattern": {"spans": 4, "sleepers": [{"span": 2, "ballast_stiffness": 4.8e6}]}},
    })
    m = sc.model()
    assert "cyclic reduction" in m.plan
    w = 2 * np.pi * np.array([2.0, 40.0])
    h = m.transfer(w)
    assert h.shape == (18, 4, 2)
    assert not np.allclose(h, railvib.CoupledModel().transfer(w))
