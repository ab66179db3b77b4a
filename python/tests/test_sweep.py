"""Sweeps: the crate's rows, the GIL released while they run, Ctrl-C and progress."""

import _thread
import signal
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


def _loop_rate(seconds=None, alive=None):
    """Iterations per second of a small Python loop on this thread: for `seconds`, or while
    `alive()` holds."""
    n, t0 = 0, time.perf_counter()
    while (time.perf_counter() - t0 < seconds) if alive is None else alive():
        sum(range(1000))  # Python work on this thread
        n += 1
    return n / (time.perf_counter() - t0)


def _rate_beside(work):
    """The loop's rate while `work()` runs on another thread."""
    worker = threading.Thread(target=work)
    worker.start()
    rate = _loop_rate(alive=worker.is_alive)
    worker.join()
    return rate


def test_gil_is_released_while_a_sweep_runs():
    base = railvib.Scenario.paper()
    speeds = list(np.linspace(70.0, 130.0, 8))
    done = []
    solo = _loop_rate(seconds=0.3)
    beside = _rate_beside(lambda: done.append(railvib.sweep(base, {"excitation.speed_kmh": speeds}, parallel=False)))
    assert len(done) == 1 and done[0].rows.shape[0] == 8
    # Released, the loop runs on beside the sweep (two cores; half its speed if they are
    # shared with other work); held, it would get the GIL only between cases.
    assert beside > 0.2 * solo, (beside, solo)


def test_the_gil_measure_sees_a_held_gil():
    # The control of the measure above: a call of the extension that keeps the GIL
    # (Spectrum.psd evaluates a spectrum without releasing it: microseconds of work per call in
    # use; here five million wavenumbers, about a quarter of a second a call) leaves the loop
    # the moments between calls only, far below a fifth of its speed.
    s = railvib.Spectrum("paper")
    x = np.geomspace(0.01, 10.0, 5_000_000)
    solo = _loop_rate(seconds=0.3)
    beside = _rate_beside(lambda: [s.psd(x) for _ in range(3)])
    assert beside < 0.2 * solo, (beside, solo)


def test_ctrl_c_stops_a_sweep():
    # Ctrl-C from another thread while the crate computes (the GIL released, no Python code
    # between cases: no progress callback), timed by a case of a long sweep: 20 cases measure
    # it (a one-case sweep costs more than a case of a long one, and timing by it raced: the
    # whole sweep could end before the signal). The signal comes after about 5 cases of 200;
    # the sweep must stop at its next check (one case when serial), long before its end.
    base = railvib.Scenario.paper()
    t0 = time.perf_counter()
    railvib.sweep(base, {"excitation.speed_kmh": list(np.linspace(60.0, 200.0, 20))}, parallel=False)
    case = (time.perf_counter() - t0) / 20
    speeds = list(np.linspace(60.0, 200.0, 200))
    timer = threading.Timer(5 * case, _thread.interrupt_main)
    t0 = time.perf_counter()
    timer.start()
    # Python's own SIGINT handler, whatever the test process inherited: a process started in
    # the background by a shell without job control has SIGINT ignored, and interrupt_main
    # then does nothing (that, not a race, failed CI runs of this test)
    previous = signal.signal(signal.SIGINT, signal.default_int_handler)
    try:
        with pytest.raises(KeyboardInterrupt):
            railvib.sweep(base, {"excitation.speed_kmh": speeds}, parallel=False)
    finally:
        signal.signal(signal.SIGINT, previous)
    elapsed = time.perf_counter() - t0
    timer.cancel()
    assert elapsed < 50 * case, (elapsed, case)
