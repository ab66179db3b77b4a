"""The examples run from the package alone and print what their docstrings say (the figure
is drawn when matplotlib is installed, skipped with a message otherwise)."""

import os
import pathlib
import subprocess
import sys

import pytest

EXAMPLES = pathlib.Path(__file__).resolve().parents[1] / "examples"


@pytest.mark.parametrize(
    "name, expected",
    [
        ("fig6.py", "sigma (Filon, symplectic): car body 0.11228 m/s^2, bogie 1 0.40714 m/s^2, wheel 1 force 19356.9 N"),
        ("speed_study.py", "nu = 0.3: car body sigma"),
        ("own_numpy.py", "coherence bounce/pitch: min 1.000000000000"),
    ],
)
def test_example_runs(name, expected, tmp_path):
    env = dict(os.environ, OPENBLAS_NUM_THREADS="1")
    out = subprocess.run(
        [sys.executable, str(EXAMPLES / name), str(tmp_path / "figure.png")],
        cwd=tmp_path, env=env, capture_output=True, text=True, timeout=600,
    )
    assert out.returncode == 0, out.stderr
    assert expected in out.stdout
    drawn = (tmp_path / "figure.png").exists()
    assert drawn or "matplotlib is not installed" in out.stdout


def test_own_numpy_sigma_is_railvibs(tmp_path):
    # the example's NumPy σ from H and the pseudo excitation equals the crate's PSD σ on the
    # grid, to the five digits printed
    env = dict(os.environ, OPENBLAS_NUM_THREADS="1")
    out = subprocess.run([sys.executable, str(EXAMPLES / "own_numpy.py"), str(tmp_path / "f.png")],
                         cwd=tmp_path, env=env, capture_output=True, text=True, timeout=600)
    assert out.returncode == 0, out.stderr
    sigma = dict(l.rsplit(":", 1) for l in out.stdout.splitlines() if "grid" in l)
    numpy_sigma = sigma["car-body sigma on this grid, NumPy"].split()[0]
    assert numpy_sigma == sigma["railvib psd on the same grid"].split()[0]
