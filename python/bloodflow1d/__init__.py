"""bloodflow1d: one-dimensional blood flow in compliant (stenotic) arteries.

The classical and the extended 1D (A, Q) models of Canic et al., discontinuous
Galerkin in space and SSP Runge-Kutta in time, implemented in Rust; this
package builds vessels, solvers, networks (openBF YAML files among them) and
parameter sweeps from Python and returns numpy arrays.

Units are the caller's, consistently: the paper's stenosis cases are in CGS
(cm, g, s, dyn/cm^2), openBF's and Boileau's in SI.

>>> import bloodflow1d as bf
>>> vessel = bf.Vessel(
...     bf.Geometry.paper_stenosis(6.0, 0.18, 0.5),
...     bf.Wall.thin_shell(0.06, 5.02e6, 0.5, 0.18),
...     bf.PowerLawProfile(gamma=9.0),
...     bf.Fluid(1.055, 0.04),
... )
>>> solver = bf.Solver(vessel, model="extended", elements=100, degree=1,
...                    inlet=bf.Boundary.poiseuille_peak_velocity(45.0),
...                    outlet=bf.Boundary.pressure(0.0))
>>> report = solver.steady()
>>> profile = solver.sample(601)
>>> bool(profile.pressure[0] > profile.pressure[-1])
True

Errors raise exceptions derived from ``BloodflowError`` that carry the Rust
error's fields as attributes (``err.parameter``, ``err.t``, ``err.z`` ...).
"""

from ._native import (
    BloodflowError,
    Boundary,
    BoundaryError,
    ConfigurationError,
    Fluid,
    FourierSeries,
    Geometry,
    Initial,
    InvalidGeometryError,
    InvalidInputError,
    InvalidTimeStepError,
    Loss,
    Network,
    NetworkSolver,
    NonPhysicalStateError,
    NotConvergedError,
    NumericalError,
    ParameterError,
    PeriodicSpline,
    PeriodicSweepResult,
    PowerLawProfile,
    RadialField,
    Simulation,
    Solver,
    SolverSpec,
    SweepResult,
    Table,
    Vessel,
    Wall,
    __version__,
    sweep_periodic,
    sweep_steady,
)

__all__ = [
    "BloodflowError",
    "Boundary",
    "BoundaryError",
    "ConfigurationError",
    "Fluid",
    "FourierSeries",
    "Geometry",
    "Initial",
    "InvalidGeometryError",
    "InvalidInputError",
    "InvalidTimeStepError",
    "Loss",
    "Network",
    "NetworkSolver",
    "NonPhysicalStateError",
    "NotConvergedError",
    "NumericalError",
    "ParameterError",
    "PeriodicSpline",
    "PeriodicSweepResult",
    "PowerLawProfile",
    "RadialField",
    "Simulation",
    "Solver",
    "SolverSpec",
    "SweepResult",
    "Table",
    "Vessel",
    "Wall",
    "__version__",
    "sweep_periodic",
    "sweep_steady",
    "chunks",
]


def chunks(cases, size):
    """Splits a list of cases into consecutive chunks of ``size`` (the unit
    of work of a distributed sweep: warm starts carry over within a chunk).
    """
    if size < 1:
        raise ValueError(f"chunk size must be at least 1, not {size}")
    return [cases[i : i + size] for i in range(0, len(cases), size)]
