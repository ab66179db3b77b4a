"""Every documented exception for bad input: the class, the key, the value, the range."""

import math

import numpy as np
import pytest

import railvib
from railvib import NumericalError, ParameterError, RailvibError


def test_classes():
    assert issubclass(ParameterError, ValueError) and issubclass(ParameterError, RailvibError)
    assert issubclass(NumericalError, RuntimeError) and issubclass(NumericalError, RailvibError)
    assert issubclass(railvib.FileError, OSError)


def test_vehicle_value_out_of_range():
    with pytest.raises(ParameterError) as e:
        railvib.VehicleParams(car_body_mass=-1.0)
    assert e.value.key == "vehicle.car_body_mass"
    assert e.value.value == -1.0
    assert "car_body_mass" in str(e.value) and "-1" in str(e.value)


def test_vehicle_unknown_key():
    with pytest.raises(ParameterError) as e:
        railvib.VehicleParams(car_body_mas=34000.0)
    assert "car_body_mas" in e.value.key
    assert e.value.value == 34000.0


def test_vehicle_wrong_type():
    with pytest.raises(ParameterError) as e:
        railvib.VehicleParams(car_body_mass="heavy")
    assert e.value.key == "vehicle.car_body_mass"
    with pytest.raises(ParameterError) as e:
        railvib.VehicleParams(car_body_mass=object())
    assert e.value.key == "vehicle.car_body_mass"


def test_key_given_twice():
    with pytest.raises(ParameterError) as e:
        railvib.VehicleParams({"bogie_mass": 3000.0}, bogie_mass=3100.0)
    assert e.value.key == "bogie_mass" and e.value.value == 3100.0


def test_track_value_and_foreign_keys():
    with pytest.raises(ParameterError) as e:
        railvib.TrackParams(loss_angle=float("nan"))
    assert e.value.key == "track.loss_angle"
    with pytest.raises(ParameterError) as e:
        railvib.TrackParams(first_wheel_offset=0.1)
    assert e.value.key == "track.first_wheel_offset"


def test_scenario_dict_bad_value_and_unknown_section():
    with pytest.raises(ParameterError) as e:
        railvib.Scenario.from_dict({"excitation": {"speed_kmh": -5.0}})
    assert e.value.key == "excitation.speed_kmh" and e.value.value == -5.0
    with pytest.raises(ParameterError) as e:
        railvib.Scenario.from_dict({"excitations": {"speed_kmh": 80.0}})
    assert "excitations" in e.value.key


def test_scenario_key_a_run_does_not_read():
    sc = railvib.Scenario.from_dict({"simulation": {"samples": 2}})
    with pytest.raises(ParameterError) as e:
        sc.run()
    assert e.value.key == "simulation.samples"


def test_scenario_file_missing(tmp_path):
    with pytest.raises(ParameterError) as e:
        railvib.Scenario.from_file(tmp_path / "none.toml")
    assert "none.toml" in e.value.source


def test_scenario_toml_line():
    with pytest.raises(ParameterError) as e:
        railvib.Scenario.from_toml("[analysis]\nf_min_hz = 0.5\nf_max_hz = -3.0\n")
    assert e.value.key == "analysis.f_max_hz" and e.value.line == 3


def test_with_values():
    with pytest.raises(ParameterError) as e:
        railvib.Scenario.paper().with_values({"vehicle.bogie_mass": -3.0})
    assert e.value.key == "vehicle.bogie_mass" and e.value.value == -3.0


def test_model_parameters():
    with pytest.raises(ParameterError) as e:
        railvib.CoupledModel(first_wheel_offset=10.0)
    assert e.value.key == "first_wheel_offset" and e.value.value == 10.0
    assert "sleeper_spacing" in e.value.allowed
    with pytest.raises(ParameterError) as e:
        railvib.CoupledModel(track_model="elastic")
    assert e.value.key == "track_model" and e.value.value == "elastic"
    with pytest.raises(ParameterError) as e:
        railvib.CoupledModel(vehicle=3)
    assert e.value.key == "vehicle"


def test_frequencies_and_responses():
    m = railvib.CoupledModel()
    s = railvib.Spectrum()
    with pytest.raises(ParameterError) as e:
        m.transfer([1.0, -2.0])
    assert e.value.key == "omega" and e.value.value == -2.0
    with pytest.raises(ParameterError) as e:
        m.transfer(np.ones((2, 2)))
    assert e.value.key == "omega"
    with pytest.raises(ParameterError) as e:
        m.psd(s, 27.0, [2.0, 1.0])
    assert e.value.key == "f_hz" and e.value.value == 1.0
    with pytest.raises(ParameterError) as e:
        m.psd(s, 0.0, [1.0, 2.0])
    assert e.value.key == "speed" and e.value.value == 0.0
    with pytest.raises(ParameterError) as e:
        m.psd(s, 27.0, [1.0, 2.0], ["car_body_jerk"])
    assert e.value.key == "responses" and e.value.value == "car_body_jerk"
    with pytest.raises(ParameterError) as e:
        m.psd(s, 27.0, [1.0, 2.0], ["acceleration:10"])
    assert e.value.key == "responses"
    with pytest.raises(ParameterError) as e:
        m.pseudo_response([1.0, 2.0], np.ones(3))
    assert e.value.key == "pseudo"
    with pytest.raises(ParameterError) as e:
        m.pseudo_response([1.0], [1.0, 1.0, math.inf, 1.0])
    assert e.value.key == "pseudo"
    with pytest.raises(ParameterError) as e:
        m.lags(-1.0)
    assert e.value.key == "speed"


def test_spectra():
    with pytest.raises(ParameterError) as e:
        railvib.Spectrum("fra-9")
    assert e.value.key == "excitation.spectrum" and e.value.value == "fra-9"
    with pytest.raises(ParameterError) as e:
        railvib.Spectrum.table([1.0, 2.0], [1e-6])
    assert e.value.key == "psd"
    with pytest.raises(ParameterError) as e:
        railvib.Spectrum.table([2.0, 1.0], [1e-6, 1e-7])
    assert e.value.key == "table"
    with pytest.raises(ParameterError) as e:
        railvib.Spectrum().psd([0.0])
    assert e.value.key == "wavenumber"
    with pytest.raises(ParameterError) as e:
        railvib.Spectrum().temporal([1.0], -3.0)
    assert e.value.key == "speed"


def test_profiles_and_welch():
    s = railvib.Spectrum()
    with pytest.raises(ParameterError) as e:
        railvib.profile_sample(s, length=-1.0, spacing=0.1, wavelength_min=1.0, wavelength_max=10.0)
    assert e.value.key == "length" and e.value.value == -1.0
    with pytest.raises(ParameterError) as e:
        railvib.welch(np.zeros(64), 0.0, 16)
    assert e.value.key == "dx"
    with pytest.raises(ParameterError) as e:
        railvib.welch(np.zeros(64), 0.1, 4)
    assert e.value.key == "segment"


def test_non_finite_spectrum_is_a_numerical_error():
    # a table whose extrapolated slope overflows: S_r is infinite inside the band
    s = railvib.Spectrum.table([1.0, 1.0000001], [1e-300, 1e300])
    with pytest.raises(NumericalError) as e:
        railvib.profile_sample(s, length=100.0, spacing=0.1, wavelength_min=0.5, wavelength_max=50.0)
    assert e.value.what == "irregularity PSD" and e.value.omega > 0


def test_sweep_inputs():
    base = railvib.Scenario.paper()
    with pytest.raises(ParameterError) as e:
        railvib.sweep(base, {"excitation.speed_kmh": []})
    assert e.value.key == "excitation.speed_kmh"
    with pytest.raises(ParameterError) as e:
        railvib.sweep(base, {"excitation.speed_kmh": [80.0, -10.0]})
    assert e.value.key == "excitation.speed_kmh"
    with pytest.raises(ParameterError) as e:
        railvib.sweep(base, [{"excitation.speed_kmh": 80.0}, {"vehicle.bogie_mass": 3000.0}])
    assert e.value.key == "cases[1]"
    with pytest.raises(ParameterError) as e:
        railvib.sweep(base, [{"excitation.speed_kmh": 80.0}, {"excitation.speed_kmh": -1.0}])
    assert e.value.key == "excitation.speed_kmh" and e.value.case_index == 1
    with pytest.raises(ParameterError) as e:
        railvib.sweep(base, "speed")
    assert e.value.key == "cases"


def test_files_written_and_refused(tmp_path, paper_run):
    import json

    out = tmp_path / "study"
    paper_run.write(out)
    assert json.loads((out / "summary.json").read_text())["std"] == paper_run.sigma
    assert (out / "psd.csv").read_text().startswith("f_hz,car_body_acceleration_psd_")
    # a file where the folder should be: refused, naming the path
    blocked = tmp_path / "blocked"
    blocked.write_text("not a folder")
    with pytest.raises(railvib.FileError) as e:
        paper_run.write(blocked)
    assert "blocked" in e.value.path and isinstance(e.value, OSError)


def test_too_many_profile_samples():
    with pytest.raises(ParameterError) as e:
        railvib.profile_samples(railvib.Spectrum(), length=100.0, spacing=0.01, wavelength_min=0.5,
                                wavelength_max=50.0, count=10**9)
    assert e.value.key == "count" and e.value.value == 10**9
