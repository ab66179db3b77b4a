"""Shared fixtures: the crate's own numbers, printed by a tiny Rust program."""

import json
import os
import pathlib
import subprocess

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]


@pytest.fixture(scope="session")
def reference():
    """The crate's σ of the paper's scenario and transfer entries, from
    ``benches/examples/python_reference.rs`` (built in release, as the extension is)."""
    env = dict(os.environ, OPENBLAS_NUM_THREADS="1")
    out = subprocess.run(
        ["cargo", "run", "--release", "-q", "-p", "railvib-benches", "--example", "python_reference"],
        cwd=ROOT,
        env=env,
        check=True,
        capture_output=True,
        text=True,
    )
    return json.loads(out.stdout)


@pytest.fixture(scope="session")
def paper_run():
    """The paper's scenario, run once from Python."""
    import railvib

    return railvib.Scenario.paper().run()
