"""railvib from Python: random vibration of coupled vehicle–track systems.

A 10-dof vehicle on an infinite periodic track solved by the symplectic method, PEM for the
lagged irregularity, σ by Filon quadrature, a time domain with Monte Carlo (after Lu,
Kennedy, Williams, Lin, J. Sound Vib. 317 (2008) 236–249). Every number is computed by the
Rust crate ``railvib``; this package converts arguments and results to and from NumPy.

Units are SI (kg, m, N, s, rad; speeds in m/s); frequencies are angular (rad/s) unless a
name ends in ``_hz``; PSDs are one-sided.
"""

from ._errors import FileError, NumericalError, ParameterError, RailvibError
from ._railvib import (
    RESPONSES,
    SIMULATED,
    TRANSFER_ROWS,
    CoupledModel,
    PsdResult,
    RunResult,
    Scenario,
    Simulation,
    Spectrum,
    SweepTable,
    TrackParams,
    TrackTables,
    VehicleParams,
    __version__,
    mean_square,
    profile_sample,
    profile_samples,
    sweep,
    track_tables,
    welch,
)

__all__ = [
    "RESPONSES",
    "SIMULATED",
    "TRANSFER_ROWS",
    "CoupledModel",
    "FileError",
    "NumericalError",
    "ParameterError",
    "PsdResult",
    "RailvibError",
    "RunResult",
    "Scenario",
    "Simulation",
    "Spectrum",
    "SweepTable",
    "TrackParams",
    "TrackTables",
    "VehicleParams",
    "__version__",
    "mean_square",
    "profile_sample",
    "profile_samples",
    "sweep",
    "track_tables",
    "welch",
]
