"""chute: parachute opening dynamics, starting with Potvin's Ideal Parachute Model (IPM)."""

from chute.api import Simulation, resolve_inputs, simulate
from chute.core.solve import (
    DimensionlessSolution,
    IPMParameters,
    IPMSolution,
    solve_dimensionless,
    solve_ipm,
)
from chute.errors import ChuteError, InputError, ModelError

__version__ = "0.1.0"

__all__ = [
    "ChuteError",
    "DimensionlessSolution",
    "IPMParameters",
    "IPMSolution",
    "InputError",
    "ModelError",
    "Simulation",
    "resolve_inputs",
    "simulate",
    "solve_dimensionless",
    "solve_ipm",
]
