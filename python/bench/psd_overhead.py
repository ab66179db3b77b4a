"""The Python overhead of a 10 000-frequency PSD sweep: the same serial sweep of every
response (the paper's model and spectrum, 100 km/h, 0.5–1000 Hz log-spaced) timed from Python
(`CoupledModel.psd`, arrays in and out) and in Rust (`benches/examples/python_reference.rs
--time N`, the workload of `cargo bench -p railvib-benches -- sweep_10000_frequencies/serial`),
each the median of N repetitions, alternated in rounds so that the machine's slow and fast
moments fall on both sides.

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
    env = dict(os.environ, OPENBLAS_NUM_THREADS="1")
    out = subprocess.run(
        ["cargo", "run", "--release", "-q", "-p", "railvib-benches", "--example", "python_reference",
         "--", "--time", str(n)],
        cwd=ROOT, env=env, check=True, capture_output=True, text=True,
    )
    return json.loads(out.stdout)["sweep_10000_serial_ms"]


def python_ms(n):
    model = railvib.CoupledModel()
    spectrum = railvib.Spectrum("paper")
    f = np.geomspace(0.5, 1000.0, 10_000)
    times = []
    for _ in range(n):
        t0 = time.perf_counter()
        model.psd(spectrum, 100.0 / 3.6, f, parallel=False)
        times.append((time.perf_counter() - t0) * 1e3)
    return float(np.median(times))


def main(n=20, rounds=3):
    n, rounds = int(n), int(rounds)
    rust_ms(1)  # build and warm up
    pairs = [(python_ms(n), rust_ms(n)) for _ in range(rounds)]
    for p, r in pairs:
        print("python %.2f ms, rust %.2f ms: overhead %+.2f %%" % (p, r, 100 * (p / r - 1)))
    ratio = float(np.median([p / r for p, r in pairs]))
    print(json.dumps({"python_ms": float(np.median([p for p, _ in pairs])),
                      "rust_ms": float(np.median([r for _, r in pairs])),
                      "overhead_percent": 100 * (ratio - 1)}))


if __name__ == "__main__":
    main(*sys.argv[1:3])
