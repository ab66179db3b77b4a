"""Type stubs of the extension ``railvib._railvib`` (SI units throughout)."""

import os
from typing import Any, Callable, Dict, List, Mapping, Optional, Sequence, Tuple, Union

import numpy as np
import numpy.typing as npt

ArrayLike = npt.ArrayLike
F64 = npt.NDArray[np.float64]
C128 = npt.NDArray[np.complex128]
PathLike = Union[str, "os.PathLike[str]"]

__version__: str
RESPONSES: List[str]
"""The responses of a run, in the order of ``psd.csv``'s columns."""
TRANSFER_ROWS: List[str]
"""The 18 output rows of a transfer matrix."""
SIMULATED: List[str]
"""The 7 responses of a simulation, with their units."""

class VehicleParams:
    """Table 1's vehicle: keys as a scenario's ``[vehicle]`` (kg, kg m², N/m, N s/m, m)."""
    def __init__(self, values: Optional[Mapping[str, Any]] = None, **kwargs: Any) -> None: ...
    def to_dict(self) -> Dict[str, Any]: ...
    def static_wheel_load(self) -> float:
        """N."""
    def wheel_distances(self) -> Tuple[float, float, float, float]:
        """m behind wheelset 1."""
    def __getitem__(self, key: str) -> Any: ...

class TrackParams:
    """Table 2's track: keys as a scenario's ``[track]`` (kg/m, N m², kg, N/m, m, rad)."""
    def __init__(self, values: Optional[Mapping[str, Any]] = None, **kwargs: Any) -> None: ...
    def to_dict(self) -> Dict[str, Any]: ...
    def __getitem__(self, key: str) -> Any: ...

class Spectrum:
    """A one-sided irregularity spectrum S_r(Ω), m²/(rad/m), Ω in rad/m."""
    def __init__(self, name: str = "paper") -> None: ...
    @staticmethod
    def table(wavenumber: ArrayLike, psd: ArrayLike) -> "Spectrum": ...
    def psd(self, wavenumber: ArrayLike) -> F64:
        """m²/(rad/m) at rad/m, shape (n,)."""
    def temporal(self, omega: ArrayLike, speed: float) -> F64:
        """S_r(ω/V)/V, m²/(rad/s), at rad/s; speed in m/s."""
    @property
    def name(self) -> str: ...
    @property
    def key(self) -> str: ...
    @property
    def valid_wavenumbers(self) -> Optional[Tuple[float, float]]: ...
    @property
    def breakpoints(self) -> List[float]: ...

class PsdResult:
    f_hz: F64
    omega: F64
    psd_per_rad_s: Dict[str, F64]
    psd_per_hz: Dict[str, F64]
    units: Dict[str, str]
    sigma: Dict[str, float]
    plan: str
    fallbacks: List[Tuple[float, str]]

class CoupledModel:
    """The 10-dof vehicle on a track (symplectic, fem or rigid)."""
    def __init__(
        self,
        vehicle: Union[VehicleParams, Mapping[str, Any], None] = None,
        track: Union[TrackParams, Mapping[str, Any], None] = None,
        first_wheel_offset: Optional[float] = None,
        track_model: str = "symplectic",
        fem_margin: float = 20.0,
    ) -> None: ...
    @property
    def plan(self) -> str: ...
    @property
    def wheel_positions(self) -> Tuple[float, float, float, float]:
        """m."""
    def lags(self, speed: float) -> Tuple[float, float, float, float]:
        """s, at speed in m/s."""
    def transfer(self, omega: ArrayLike, parallel: bool = True) -> C128:
        """Shape (18, 4, n); omega in rad/s."""
    def rail_receptance(self, omega: ArrayLike) -> C128:
        """m/N, shape (4, 4, n)."""
    def pseudo_response(self, omega: ArrayLike, pseudo: ArrayLike) -> C128:
        """Shape (18, n); pseudo (4,) or (n, 4) in m."""
    def psd(
        self,
        spectrum: Spectrum,
        speed: float,
        f_hz: ArrayLike,
        responses: Optional[Sequence[str]] = None,
        parallel: bool = True,
    ) -> PsdResult: ...

class RunResult:
    f_hz: F64
    omega: F64
    psd_per_hz: Dict[str, F64]
    psd_units_per_hz: Dict[str, str]
    sigma: Dict[str, float]
    sigma_error: Dict[str, float]
    band_sigma: List[Dict[str, Any]]
    indices: Dict[str, Any]
    warnings: List[str]
    plan: str
    fallbacks: List[Tuple[float, str]]
    converged: bool
    max_relative_error: float
    solves: int
    summary: Dict[str, Any]
    def write(self, dir: PathLike) -> None:
        """summary.json, psd.csv, SVG pictures; raises FileError."""

class TrackTables:
    f_hz: F64
    mu: C128
    """Shape (n, 2)."""
    receptance: C128
    """m/N, shape (n, p)."""
    receptance_names: List[str]
    fallbacks: List[Tuple[float, str]]

class Simulation:
    names: List[str]
    std: Dict[str, float]
    std_standard_error: Dict[str, float]
    pem_std: Dict[str, float]
    expected_std: Optional[Dict[str, float]]
    loss_of_contact_fraction: F64
    time: F64
    record: F64
    """Shape (m, 7)."""
    psd_omega: F64
    psd_samples: F64
    """Shape (samples, k, 7), per rad/s."""
    warnings: List[str]
    summary: Dict[str, Any]
    def write(self, dir: PathLike) -> None:
        """simulation.json, time_history.csv, psd_estimate.csv, SVG pictures; raises FileError."""

class Scenario:
    """A scenario (the crate's TOML files; every key optional, the paper's defaults)."""
    @staticmethod
    def paper() -> "Scenario": ...
    @staticmethod
    def from_file(path: PathLike) -> "Scenario": ...
    @staticmethod
    def from_toml(text: str, source: str = "<string>", base_dir: Optional[PathLike] = None) -> "Scenario": ...
    @staticmethod
    def from_dict(sections: Mapping[str, Mapping[str, Any]], base_dir: Optional[PathLike] = None) -> "Scenario": ...
    def with_values(self, edits: Mapping[str, float]) -> "Scenario": ...
    def to_dict(self) -> Dict[str, Any]: ...
    def resolved(self) -> Dict[str, Any]: ...
    @property
    def vehicle(self) -> VehicleParams: ...
    @property
    def track(self) -> TrackParams: ...
    @property
    def speed(self) -> float:
        """m/s."""
    @property
    def first_wheel_offset(self) -> float:
        """m."""
    @property
    def spectrum(self) -> Spectrum: ...
    def grid_hz(self) -> F64: ...
    def warnings(self) -> List[str]: ...
    def model(self) -> CoupledModel: ...
    def run(self, parallel: bool = True) -> RunResult: ...
    def track_tables(self) -> TrackTables: ...
    def profile(self, length: float, spacing: Optional[float] = None, seed: int = 1, index: int = 0) -> Tuple[F64, F64]: ...
    def simulate(self, parallel: bool = True) -> Simulation: ...

class SweepTable:
    header: List[str]
    rows: F64
    """Shape (cases, columns)."""
    columns: Dict[str, F64]
    failures: List[BaseException]
    def __len__(self) -> int: ...

def sweep(
    base: Scenario,
    cases: Union[Mapping[str, ArrayLike], Sequence[Mapping[str, float]]],
    parallel: bool = True,
    progress: Optional[Callable[[int, int], Any]] = None,
) -> SweepTable: ...
def track_tables(f_hz: ArrayLike, track: Union[TrackParams, Mapping[str, Any], None] = None, positions: Optional[ArrayLike] = None) -> TrackTables: ...
def profile_sample(spectrum: Spectrum, length: float, spacing: float, wavelength_min: float, wavelength_max: float, seed: int = 1, index: int = 0) -> Tuple[F64, F64]: ...
def profile_samples(spectrum: Spectrum, length: float, spacing: float, wavelength_min: float, wavelength_max: float, count: int, seed: int = 1, parallel: bool = True) -> Tuple[F64, F64]: ...
def mean_square(spectrum: Spectrum, length: float, spacing: float, wavelength_min: float, wavelength_max: float) -> float: ...
def welch(z: ArrayLike, dx: float, segment: int) -> Tuple[F64, F64]: ...
