"""Type stubs of the native module (the Rust core); see the package docstring."""

from os import PathLike
from typing import Any, Callable, Dict, List, Literal, Optional, Sequence, Tuple, Union, final

import numpy as np
import numpy.typing as npt
from typing_extensions import Self, disjoint_base

__version__: str
__all__ = [
    "BloodflowError",
    "ParameterError",
    "ConfigurationError",
    "InvalidGeometryError",
    "NonPhysicalStateError",
    "BoundaryError",
    "InvalidTimeStepError",
    "NotConvergedError",
    "NumericalError",
    "InvalidInputError",
    "Geometry",
    "Wall",
    "PowerLawProfile",
    "Fluid",
    "Vessel",
    "Loss",
    "PeriodicSpline",
    "FourierSeries",
    "Boundary",
    "Initial",
    "SolverSpec",
    "Simulation",
    "Solver",
    "RadialField",
    "Table",
    "Network",
    "NetworkSolver",
    "SweepResult",
    "PeriodicSweepResult",
    "sweep_steady",
    "sweep_periodic",
    "__version__",
]

_Array = npt.NDArray[np.float64]
_WaveformLike = Union[float, "PeriodicSpline", "FourierSeries", Callable[[float], float]]
_VesselRef = Union[int, str]
_EndName = str  # "inlet" or "outlet"

# --- errors ---------------------------------------------------------------

class BloodflowError(Exception):
    """Base of every error: ``kind`` names the Rust variant, ``fields`` its
    fields (also attributes)."""

    kind: str
    fields: Dict[str, Any]
    # also ``vessel: str`` and ``vessel_index: int``, present only when the
    # failure was in one vessel of a network

class ParameterError(BloodflowError):
    """A parameter outside its admissible range."""

    parameter: str
    value: float
    expected: str

class ConfigurationError(BloodflowError):
    """An incomplete or inconsistent configuration (``reason``), or a property
    jump off the mesh nodes (``z``, ``nearest_node``)."""

class InvalidGeometryError(BloodflowError):
    z: float
    radius: float

class NonPhysicalStateError(BloodflowError):
    """The solution left the physical range; the solver keeps the last
    admissible state."""

    t: float
    z: float
    area: float
    flow: float

class BoundaryError(BloodflowError):
    t: float
    z: float
    reason: str

class InvalidTimeStepError(BloodflowError):
    t: float
    dt: float
    max_speed: float

class NotConvergedError(BloodflowError):
    """A steady (``SteadyStateNotReached``), periodic
    (``PeriodicStateNotReached``), Newton (``SteadyNewtonNotConverged``:
    ``iterations``, ``residual``, ``target``, ``history``...), junction or
    radial iteration did not converge."""

class NumericalError(BloodflowError):
    """A well-balanced fit, a breakpoint coupling, a radial resonance or an
    inconsistent user implementation."""

class InvalidInputError(BloodflowError):
    path: str
    line: int
    reason: str

# --- physics --------------------------------------------------------------

@final
class Geometry:
    """The reference radius R0(z) on [0, L]."""

    @staticmethod
    def uniform(length: float, radius: float) -> Geometry: ...
    @staticmethod
    def linear_taper(length: float, inlet_radius: float, outlet_radius: float) -> Geometry: ...
    @staticmethod
    def paper_stenosis(
        length: float, max_radius: float, severity: float, length_scale: float = 1.0
    ) -> Geometry:
        """The paper's stenosis (lengths in cm, or units where 1 cm = length_scale)."""
    @staticmethod
    def tabulated(z: Sequence[float], radius: Sequence[float]) -> Geometry: ...
    @staticmethod
    def piecewise(pieces: Sequence[Geometry]) -> Geometry:
        """Geometries joined end to end (R0 may jump where they meet)."""
    @property
    def length(self) -> float: ...
    def radius(self, z: float) -> float: ...
    def breakpoints(self) -> List[float]: ...

@final
class Wall:
    """The square-root tube law p1 = p_ext + G(z) (sqrt(A) - sqrt(A0(z)))."""

    def __new__(
        cls, stiffness: float, external_pressure: float = 0.0) -> Self: ...
    @staticmethod
    def thin_shell(
        wall_thickness: float,
        young_modulus: float,
        poisson_ratio: float,
        reference_radius: float,
        external_pressure: float = 0.0,
    ) -> Wall: ...
    @staticmethod
    def thin_shell_local(
        wall_thickness: float, young_modulus: float, poisson_ratio: float,
        external_pressure: float = 0.0,
    ) -> Wall: ...
    @staticmethod
    def thin_shell_empirical_thickness(
        young_modulus: float, poisson_ratio: float, external_pressure: float = 0.0
    ) -> Wall: ...
    @staticmethod
    def from_beta(beta: float, reference_area: float, external_pressure: float = 0.0) -> Wall: ...

@final
class PowerLawProfile:
    """u_z ~ 1 - (r/R)^gamma; alpha = (gamma + 2)/(gamma + 1)."""

    def __new__(
        cls, gamma: float = 9.0) -> Self: ...
    @staticmethod
    def from_alpha(alpha: float) -> PowerLawProfile: ...
    def with_momentum_coefficient(self, alpha: float) -> PowerLawProfile: ...
    @property
    def gamma(self) -> float: ...
    @property
    def alpha(self) -> float: ...

@final
class Fluid:
    def __new__(
        cls, density: float, kinematic_viscosity: float) -> Self: ...
    @staticmethod
    def with_dynamic_viscosity(density: float, dynamic_viscosity: float) -> Fluid: ...
    @property
    def density(self) -> float: ...
    @property
    def kinematic_viscosity(self) -> float: ...

@final
class Vessel:
    def __new__(
        cls, geometry: Geometry, wall: Wall, profile: PowerLawProfile, fluid: Fluid
    ) -> Self: ...
    @property
    def length(self) -> float: ...
    @property
    def geometry(self) -> Geometry: ...

@final
class Loss:
    """A stenosis pressure loss (``loss=`` of Solver and SolverSpec)."""

    @staticmethod
    def expansion(coefficient: Optional[float] = None) -> Loss: ...
    @staticmethod
    def young_tsai(
        normal_diameter: float,
        throat_diameter: float,
        lesion_length: float,
        *,
        z0: Optional[float] = None,
        z1: Optional[float] = None,
        keep_wall_friction: bool = False,
    ) -> Loss: ...
    @property
    def name(self) -> str: ...

# --- boundary -------------------------------------------------------------

@final
class PeriodicSpline:
    """A periodic table interpolated by the periodic C2 cubic spline."""

    def __new__(
        cls,
        t: Sequence[float],
        y: Sequence[float],
        period: Optional[float] = None,
        linear: bool = False,
    ) -> Self: ...
    @staticmethod
    def read(path: Union[str, PathLike[str]], linear: bool = False) -> PeriodicSpline: ...
    @property
    def times(self) -> List[float]: ...
    @property
    def values(self) -> List[float]: ...
    @property
    def linear(self) -> bool: ...
    def scaled(self, time: float, value: float) -> PeriodicSpline: ...
    def __call__(self, t: float) -> float: ...
    @property
    def period(self) -> float: ...
    @property
    def mean(self) -> float: ...

@final
class FourierSeries:
    def __new__(
        cls, period: float, mean: float, cos: Sequence[float], sin: Sequence[float]
    ) -> Self: ...
    def __call__(self, t: float) -> float: ...
    @property
    def period(self) -> float: ...
    @property
    def mean(self) -> float: ...

@final
class Boundary:
    """The condition at one end of a vessel. Waveforms: a number, a
    PeriodicSpline, a FourierSeries or a callable f(t) (slower: the GIL per
    call)."""

    @staticmethod
    def flow(q: _WaveformLike) -> Boundary: ...
    @staticmethod
    def pressure(p: _WaveformLike) -> Boundary: ...
    @staticmethod
    def poiseuille_peak_velocity(v: _WaveformLike) -> Boundary: ...
    @staticmethod
    def non_reflecting() -> Boundary: ...
    @staticmethod
    def reflection(coefficient: float) -> Boundary: ...
    @staticmethod
    def windkessel(
        r1: float, r2: float, compliance: float, venous_pressure: float = 0.0
    ) -> Boundary: ...
    @staticmethod
    def resistance(resistance: float, outflow_pressure: float = 0.0) -> Boundary: ...

@final
class Initial:
    @staticmethod
    def rest() -> Initial: ...
    @staticmethod
    def rest_at(pressure: float) -> Initial: ...
    @staticmethod
    def uniform_flow(flow: float) -> Initial: ...
    @staticmethod
    def function(f: Callable[[float], Tuple[float, float]]) -> Initial: ...

# --- solvers --------------------------------------------------------------

@final
class Table:
    """Named numpy columns: ``t["pressure"]`` or ``t.pressure``."""

    @property
    def columns(self) -> List[str]: ...
    def __getitem__(self, name: str, /) -> _Array: ...
    def __getattr__(self, name: str) -> _Array: ...
    def __len__(self) -> int: ...
    def __contains__(self, name: str, /) -> bool: ...
    def to_dict(self) -> Dict[str, _Array]: ...
    def to_pandas(self) -> Any: ...

@final
class RadialField:
    """The 2D velocity field: z, radius, pressure of shape (nz,); r, axial,
    radial of shape (nz, nr)."""

    z: _Array
    radius: _Array
    pressure: _Array
    r: _Array
    axial: _Array
    radial: _Array
    gaps: List[str]
    def write_csv(self, path: Union[str, PathLike[str]]) -> None: ...
    def write_vtk(self, path: Union[str, PathLike[str]]) -> None: ...

_RunReport = Dict[str, Any]  # t, steps, wall_s, stop, residual, cycles, periodic_change, periodic_distance
_NewtonReport = Dict[str, Any]  # iterations, residual, target, tolerance, floor, history, wall_s
_SampleDict = Dict[str, float]  # z, area, flow, velocity, pressure

@final
class SolverSpec:
    """Everything a solver is built from (data; the input of sweep_steady).
    Model: "classical", "extended" (default) or "extended-consistent"; flux
    "llf" or "hll"; time_stepper "ssp-rk3", "ssp-rk2", "rk4" or
    "forward-euler"; scheme "plain", "well-balanced" or
    "well-balanced-moving"; loss a Loss or None."""

    def __new__(
        cls,
        vessel: Vessel,
        *,
        model: str = "extended",
        elements: Optional[int] = None,
        nodes: Optional[Sequence[float]] = None,
        degree: int = 2,
        quadrature_points: Optional[int] = None,
        cfl: Optional[float] = None,
        time_step: Optional[float] = None,
        time_stepper: str = "ssp-rk3",
        flux: str = "llf",
        scheme: str = "plain",
        inlet: Optional[Boundary] = None,
        outlet: Optional[Boundary] = None,
        initial: Optional[Initial] = None,
        loss: Optional[Loss] = None,
    ) -> Self: ...
    def build(self) -> Solver: ...
    @property
    def model(self) -> str: ...
    @property
    def length(self) -> float: ...
    @property
    def degree(self) -> int: ...
    @property
    def loss(self) -> Optional[Loss]: ...

@disjoint_base
class Simulation:
    """The runs, probes and state that Solver and NetworkSolver share."""

    @property
    def time(self) -> float: ...
    @property
    def steps(self) -> int: ...
    @property
    def last_time_step(self) -> float: ...
    @property
    def degrees_of_freedom(self) -> int: ...
    @property
    def vessel_names(self) -> List[str]: ...
    def advance_to(self, t: float, progress: bool = False) -> _RunReport: ...
    def advance_steps(self, n: int) -> _RunReport: ...
    def steady(
        self, tolerance: Optional[float] = None, max_iterations: Optional[int] = None
    ) -> _NewtonReport: ...
    def run_to_steady(
        self,
        tolerance: Optional[float] = None,
        max_time: Optional[float] = None,
        progress: bool = False,
    ) -> _RunReport: ...
    def run_periodic(
        self,
        tolerance: Optional[float] = None,
        max_cycles: Optional[int] = None,
        samples_per_cycle: Optional[int] = None,
        period: Optional[float] = None,
        progress: bool = False,
        *,
        measure: Literal["change", "distance"] = "distance",
    ) -> _RunReport: ...
    def add_standard_probes(self, every: int = 1) -> None: ...
    def clear_probes(self) -> None: ...
    def probes(self) -> Dict[str, Table]: ...
    def state_vector(self) -> _Array: ...
    def set_state_vector(self, u: Sequence[float]) -> None: ...

@final
class Solver(Simulation):
    """A vessel's solver (the same arguments as SolverSpec)."""

    def __new__(
        cls,
        vessel: Vessel,
        *,
        model: str = "extended",
        elements: Optional[int] = None,
        nodes: Optional[Sequence[float]] = None,
        degree: int = 2,
        quadrature_points: Optional[int] = None,
        cfl: Optional[float] = None,
        time_step: Optional[float] = None,
        time_stepper: str = "ssp-rk3",
        flux: str = "llf",
        scheme: str = "plain",
        inlet: Optional[Boundary] = None,
        outlet: Optional[Boundary] = None,
        initial: Optional[Initial] = None,
        loss: Optional[Loss] = None,
    ) -> Self: ...
    @property
    def spec(self) -> SolverSpec: ...
    @property
    def nodes(self) -> _Array: ...
    def volume(self) -> float: ...
    def set_inlet(self, inlet: Boundary) -> None: ...
    def set_outlet(self, outlet: Boundary) -> None: ...
    def evaluate(self, z: float) -> _SampleDict: ...
    def sample(self, n: int = 601) -> Table: ...
    def sample_at(self, z: Sequence[float]) -> Table: ...
    def add_probe(self, name: str, z: float, every: int = 1) -> int: ...
    def auxiliary(self, side: _EndName, name: str) -> Optional[float]: ...
    def radial_field(
        self,
        nz: int = 121,
        nr: int = 21,
        reconstruction: str = "kinematic",
        z: Optional[Sequence[float]] = None,
    ) -> RadialField: ...
    def write_csv(self, path: Union[str, PathLike[str]], n: int = 601) -> None: ...

# --- networks -------------------------------------------------------------

@final
class Network:
    """A network under construction."""

    def __new__(
        cls,
        continuity: str = "total",
        multirate: Optional[int] = None,
        cfl: Optional[float] = None,
        time_step: Optional[float] = None,
        time_stepper: str = "ssp-rk3",
    ) -> Self: ...
    def add_vessel(self, name: str, spec: SolverSpec) -> int: ...
    def join(self, ends: Sequence[Tuple[int, _EndName]]) -> None: ...
    def build(self) -> NetworkSolver: ...
    def __len__(self) -> int: ...

@final
class NetworkSolver(Simulation):
    @staticmethod
    def from_openbf(
        path: Union[str, PathLike[str]],
        *,
        lenient: bool = False,
        model: str = "classical",
        degree: int = 2,
        element_length: float = 0.02,
        momentum: str = "openbf",
        from_steady: bool = False,
    ) -> NetworkSolver: ...
    @property
    def warnings(self) -> List[str]: ...
    def settle(
        self, ends: Sequence[Tuple[_VesselRef, _EndName, Boundary]], tolerance: Optional[float] = None
    ) -> _NewtonReport: ...
    def evaluate(self, vessel: _VesselRef, z: float) -> _SampleDict: ...
    def sample(self, vessel: _VesselRef, n: int = 101) -> Table: ...
    def sample_at(self, vessel: _VesselRef, z: Sequence[float]) -> Table: ...
    def auxiliary(self, vessel: _VesselRef, side: _EndName, name: str) -> Optional[float]: ...
    def set_boundary(self, vessel: _VesselRef, side: _EndName, end: Boundary) -> None: ...
    def volume(self, vessel: _VesselRef) -> float: ...
    def add_probe(self, vessel: _VesselRef, name: str, z: float, every: int = 1) -> int: ...
    def radial_field(
        self,
        vessel: _VesselRef,
        nz: int = 121,
        nr: int = 21,
        reconstruction: str = "kinematic",
        z: Optional[Sequence[float]] = None,
    ) -> RadialField: ...

# --- sweeps ---------------------------------------------------------------

@final
class SweepResult:
    pressure: _Array  # (cases, points)
    flow: _Array
    area: _Array
    velocity: _Array
    iterations: npt.NDArray[np.int64]
    residual: _Array
    ok: npt.NDArray[np.bool_]
    errors: List[Optional[BloodflowError]]
    fractions: List[float]
    wall_s: float
    threads: int
    @property
    def failures(self) -> int: ...
    def __len__(self) -> int: ...
    def to_pandas(self) -> Any: ...

def sweep_steady(
    cases: Sequence[SolverSpec],
    *,
    fractions: Optional[Sequence[float]] = None,
    threads: Optional[int] = None,
    chunk: Optional[int] = None,
    warm_start: bool = True,
    reuse_pattern: bool = True,
    tolerance: Optional[float] = None,
    max_iterations: Optional[int] = None,
    progress: Union[None, bool, Callable[[int, int], Any]] = None,
) -> SweepResult:
    """Steady states of many cases on all cores, results in input order,
    failed cases reported in place."""

@final
class PeriodicSweepResult:
    probe_names: List[str]
    p_max: _Array  # (cases, probes)
    p_min: _Array
    p_mean: _Array
    q_mean: _Array
    cycles: npt.NDArray[np.int64]
    periodic_change: _Array
    periodic_distance: _Array
    case_wall_s: _Array
    ok: npt.NDArray[np.bool_]
    errors: List[Optional[BloodflowError]]
    waveforms: Optional[List[Optional[Dict[str, Table]]]]
    wall_s: float
    @property
    def failures(self) -> int: ...
    def __len__(self) -> int: ...

def sweep_periodic(
    cases: Sequence[Union[SolverSpec, Network]],
    *,
    fractions: Optional[Sequence[float]] = None,
    tolerance: Optional[float] = None,
    max_cycles: Optional[int] = None,
    samples_per_cycle: Optional[int] = None,
    measure: Literal["change", "distance"] = "distance",
    waveforms: bool = False,
    threads: Optional[int] = None,
    chunk: int = 1,
    progress: Union[None, bool, Callable[[int, int], Any]] = None,
) -> PeriodicSweepResult:
    """Every case (a vessel or a network) to its periodic state on all cores,
    results in input order, failed cases reported in place."""
