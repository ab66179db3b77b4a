"""Sweeps: the crate's rows, the GIL released while they run, Ctrl-C and progress."""

import _thread
import threading
import time

import numpy as np
import pytest

import railvib

SIGMA = "car_body_acceleration_m_s2"


def test_sweep_row_is_the_run_sigma(paper_run):
    t = railvib.sweep(railvib.Scenario.paper(), {"excitation.speed_kmh": [100.0]})
    assert t.header[0] == "excitation.speed_kmh"
    assert t.rows.shape == (1, len(t.header)) and t.rows.dtype == np.float64
    for key in ["car_body_acceleration_m_s2", "bogie1_acceleration_m_s2", "wheel1_force_n"]:
        assert t.columns[key][0] == paper_run.sigma[key], key
    assert t.columns["sperling_wz"][0] == paper_run.indices["sperling_wz"]
    assert t.failures == []


def test_grid_and_list_forms_agree():
    base = railvib.Scenario.from_dict({"analysis": {"sigma_tolerance": 1e-4}})
    grid = railvib.sweep(base, {"excitation.speed_kmh": np.array([80.0, 120.0]), "track.loss_angle": [0.1, 0.2]})
    assert grid.rows.shape == (4, len(grid.header))
    # the last key varies fastest
    assert np.array_equal(grid.columns["track.loss_angle"], [0.1, 0.2, 0.1, 0.2])
    cases = [{"excitation.speed_kmh": v, "track.loss_angle": d} for v in (80.0, 120.0) for d in (0.1, 0.2)]
    listed = railvib.sweep(base, cases, parallel=False)
    assert listed.header == grid.header
    assert np.array_equal(listed.rows, grid.rows)


def test_progress():
    calls = []
    base = railvib.Scenario.from_dict({"analysis": {"sigma_tolerance": 1e-4}})
    railvib.sweep(base, {"excitation.speed_kmh": [60.0, 80.0, 100.0]}, parallel=False,
                  progress=lambda done, total: calls.append((done, total)))
    assert calls == [(1, 3), (2, 3), (3, 3)]


def _one_case_seconds(base):
    t0 = time.perf_counter()
    railvib.sweep(base, {"excitation.speed_kmh": [90.0]}, parallel=False)
    return time.perf_counter() - t0


def test_gil_is_released_while_a_sweep_runs():
    base = railvib.Scenario.paper()
    case = _one_case_seconds(base)
    speeds = [70.0, 90.0, 110.0, 130.0]
    done = []
    worker = threading.Thread(
        target=lambda: done.append(railvib.sweep(base, {"excitation.speed_kmh": speeds}, parallel=False))
    )
    ticks = []
    worker.start()
    while worker.is_alive():
        ticks.append(time.perf_counter())
        sum(range(1000))  # Python work on this thread
    worker.join()
    assert len(done) == 1 and done[0].rows.shape[0] == 4
    gaps = np.diff(ticks)
    # Holding the GIL through a case would stall this loop for a whole case, four times;
    # released, it runs on (stalls of a few ms: the interpreter's switch interval; one longer
    # stall of scheduling noise on a loaded machine is tolerated).
    assert len(ticks) > 100
    stalls = np.count_nonzero(gaps > 0.5 * case)
    assert stalls <= 1, (stalls, gaps.max(), case)


def test_ctrl_c_stops_a_sweep():
    base = railvib.Scenario.paper()
    case = _one_case_seconds(base)
    speeds = list(np.linspace(60.0, 200.0, 30))
    timer = threading.Timer(case, _thread.interrupt_main)
    t0 = time.perf_counter()
    timer.start()
    with pytest.raises(KeyboardInterrupt):
        railvib.sweep(base, {"excitation.speed_kmh": speeds}, parallel=False)
    elapsed = time.perf_counter() - t0
    timer.cancel()
    # stopped within a block (one case when serial) of the signal, not after 30 cases
    assert elapsed < case * 10, (elapsed, case)
