"""Python gives the crate's numbers bit for bit: the paper's three σ and transfer entries."""

import math

import numpy as np

from conftest import ROOT

import railvib

# The paper's Section 6 values as the crate's regression test pins them
# (tests/regression.rs: relative tolerance 2e-4, the rounding of the values quoted).
PAPER = {
    "car_body_acceleration_m_s2": 0.11228,
    "bogie1_acceleration_m_s2": 0.40714,
    "wheel1_force_n": 19356.9,
}


def test_three_sigma_are_the_crates_bit_for_bit(paper_run, reference):
    for key in PAPER:
        # exact equality: the same f64 as the crate's own run, printed by Rust
        assert paper_run.sigma[key] == reference["sigma"][key], key


def test_every_sigma_is_the_crates_bit_for_bit(paper_run, reference):
    assert set(paper_run.sigma) == set(reference["sigma"])
    for key, value in reference["sigma"].items():
        assert paper_run.sigma[key] == value, key


def test_three_sigma_are_the_papers(paper_run):
    for key, value in PAPER.items():
        assert math.isclose(paper_run.sigma[key], value, rel_tol=2e-4), key


def test_transfer_entries_are_the_crates_bit_for_bit(reference):
    model = railvib.CoupledModel()
    h = model.transfer([2.0 * math.pi * 10.0])
    for key, (re, im) in reference["transfer"].items():
        row, wheel = map(int, key.split(","))
        assert h[row, wheel, 0] == complex(re, im), key


def test_scenario_model_is_the_default_model():
    a = railvib.Scenario.paper().model().transfer([3.0, 30.0, 300.0])
    b = railvib.CoupledModel().transfer([3.0, 30.0, 300.0])
    assert np.array_equal(a, b)


def test_run_arrays_shapes_dtypes_units(paper_run):
    r = paper_run
    n = 2000  # analysis.points of the paper's scenario
    assert r.f_hz.shape == (n,) and r.f_hz.dtype == np.float64
    assert np.all(np.diff(r.f_hz) > 0)
    assert math.isclose(r.f_hz[0], 0.5) and math.isclose(r.f_hz[-1], 1000.0)
    assert np.allclose(r.omega, 2 * np.pi * r.f_hz, rtol=1e-15, atol=0)
    assert list(r.psd_per_hz) == list(railvib.RESPONSES)
    for name, p in r.psd_per_hz.items():
        assert p.shape == (n,) and p.dtype == np.float64, name
        assert np.all(p >= 0), name
    assert r.psd_units_per_hz["car_body_acceleration"] == "(m/s^2)^2/Hz"
    assert r.psd_units_per_hz["wheel1_force"] == "(N)^2/Hz"
    assert r.psd_units_per_hz["car_body_pitch_acceleration"] == "(rad/s^2)^2/Hz"
    assert r.fallbacks == []  # the two-dof kernel solved every frequency
    assert "two-dof" in r.plan
    assert r.converged and r.max_relative_error <= 1e-6
    assert r.summary["std"] == r.sigma
    assert set(r.indices) >= {"sperling_wz", "iso2631_wk_rms_m_s2", "wheel_rail_forces"}
    assert r.indices["third_octave_centre_hz"].shape == r.indices["third_octave_rms_m_s2"].shape
    assert isinstance(r.warnings, list)


def test_run_psd_is_the_model_psd_on_the_same_grid(paper_run):
    # the run's PSD on its grid and the model's on the same grid are one computation
    sc = railvib.Scenario.paper()
    p = sc.model().psd(sc.spectrum, sc.speed, paper_run.f_hz, ["car_body_acceleration", "wheel1_force"])
    assert np.array_equal(p.psd_per_hz["car_body_acceleration"], paper_run.psd_per_hz["car_body_acceleration"])
    assert np.array_equal(p.psd_per_hz["wheel1_force"], paper_run.psd_per_hz["wheel1_force"])


def test_readme_example_runs_and_says_what_it_prints():
    # the README's "From Python" example, run as written
    text = (ROOT / "README.md").read_text()
    block = text.split("## From Python", 1)[1].split("```python\n", 1)[1].split("```", 1)[0]
    scope = {}
    exec(compile(block, "README.md", "exec"), scope)
    r, h, t = scope["r"], scope["h"], scope["t"]
    assert round(r.sigma["car_body_acceleration_m_s2"], 5) == 0.11228
    assert r.psd_per_hz["wheel1_force"].shape == (2000,)
    assert h.shape == (18, 4, 2000) and t.rows.shape == (13, len(t.header))


def test_band_sigma_and_indices_are_the_summarys():
    sc = railvib.Scenario.from_dict({"analysis": {"bands": [[0.5, 20.0], [20.0, 1000.0]]}})
    r = sc.run()
    assert [(b["f_lo_hz"], b["f_hi_hz"]) for b in r.band_sigma] == [(0.5, 20.0), (20.0, 1000.0)]
    assert r.band_sigma == r.summary["bands"]
    # the two bands split the whole band: their variances add up to the whole σ², to the
    # quadrature's tolerance (1e-6 relative on each σ, so 2e-6 and more on the squares)
    whole = r.sigma["wheel1_force_n"] ** 2
    parts = sum(b["wheel1_force_n"] ** 2 for b in r.band_sigma)
    assert math.isclose(parts, whole, rel_tol=1e-5)
    assert r.indices["sperling_wz"] == r.summary["ride"]["sperling_wz_vertical"]
    assert r.indices["iso2631_wk_rms_m_s2"] == r.summary["ride"]["iso2631_wk_weighted_rms_m_s2"]
    assert r.sigma_error.keys() == r.sigma.keys()
