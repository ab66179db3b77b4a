"""The Python overhead of a 10 000-frequency PSD sweep: the same serial sweep of every
response (the paper's model and spectrum, 100 km/h, 0.5–1000 Hz log-spaced) timed from Python
(`CoupledModel.psd`, arrays in and out) and in Rust (`benches/examples/python_reference.rs
--time N`, the workload of `cargo bench -p railvib-benches -- sweep_10000_frequencies/serial`),
each the median of N repetitions, alternated in rounds so that the machine's slow and fast
moments fall on both sides; wall time and the CPU time of the calling thread (Python's
`time.thread_time`, the Rust side's `/proc/thread-self/schedstat`: the crate runs on the
calling thread when serial, the GIL released), which varies much less with the machine's load.

    python python/bench/psd_overhead.py [N] [ROUNDS]
"""

import json
import os
import pathlib
import subprocess
import sys
import time

import numpy as np

import railvib

ROOT = pathlib.Path(__file__).resolve().parents[2]


def rust_ms(n):
    """(wall, cpu) medians in ms."""
    env = dict(os.environ, OPENBLAS_NUM_THREADS="1")
    out = subprocess.run(
        ["cargo", "run", "--release", "-q", "-p", "railvib-benches", "--example", "python_reference",
         "--", "--time", str(n)],
        cwd=ROOT, env=env, check=True, capture_output=True, text=True,
    )
    r = json.loads(out.stdout)
    return r["sweep_10000_serial_ms"], r["sweep_10000_serial_cpu_ms"]


def python_ms(n):
    """(wall, cpu) medians in ms."""
    model = railvib.CoupledModel()
    spectrum = railvib.Spectrum("paper")
    f = np.geomspace(0.5, 1000.0, 10_000)
    wall, cpu = [], []
    for _ in range(n):
        t0, c0 = time.perf_counter(), time.thread_time()
        model.psd(spectrum, 100.0 / 3.6, f, parallel=False).psd_per_rad_s  # the arrays, made
        wall.append((time.perf_counter() - t0) * 1e3)
        cpu.append((time.thread_time() - c0) * 1e3)
    return float(np.median(wall)), float(np.median(cpu))


def python_fixed_ms(n=300):
    """Python's own work per call: the median time of the same call on 1 and on 10 frequencies
    (all 18 responses, arrays made), extrapolated to none; and the crate's per frequency."""
    model = railvib.CoupledModel()
    spectrum = railvib.Spectrum("paper")
    f = np.geomspace(0.5, 1000.0, 10_000)

    def med(k):
        times = []
        for _ in range(n):
            t0 = time.perf_counter()
            model.psd(spectrum, 100.0 / 3.6, f[:k], parallel=False).psd_per_rad_s
            times.append((time.perf_counter() - t0) * 1e3)
        return float(np.median(times))

    one, ten = med(1), med(10)
    per = (ten - one) / 9
    return one - per, per


def main(n=20, rounds=3):
    n, rounds = int(n), int(rounds)
    rust_ms(1)  # build and warm up
    pairs = [(python_ms(n), rust_ms(n)) for _ in range(rounds)]
    for (pw, pc), (rw, rc) in pairs:
        print("wall: python %.2f ms, rust %.2f ms (%+.1f %%); thread CPU: python %.2f ms, rust %.2f ms (%+.1f %%)"
              % (pw, rw, 100 * (pw / rw - 1), pc, rc, 100 * (pc / rc - 1)))
    summary = {}
    for k, name in enumerate(["wall", "cpu"]):
        ratio = float(np.median([p[k] / r[k] for p, r in pairs]))
        summary[name] = {"python_ms": float(np.median([p[k] for p, _ in pairs])),
                         "rust_ms": float(np.median([r[k] for _, r in pairs])),
                         "overhead_percent": 100 * (ratio - 1)}
    fixed, per = python_fixed_ms()
    print("python's own work per call: %.3f ms (the crate: %.2f us per frequency)" % (fixed, 1e3 * per))
    summary["python_fixed_ms"] = fixed
    print(json.dumps(summary))


if __name__ == "__main__":
    main(*sys.argv[1:3])
