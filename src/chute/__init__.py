"""chute: parachute opening dynamics, starting with Potvin's Ideal Parachute Model (IPM).

The public names below are imported on first use (PEP 562), so that ``import chute`` and every
``chute`` command pay only for what they use (scipy, numba and pint are loaded lazily).
"""

from __future__ import annotations

import importlib
from typing import Any

__version__ = "0.1.0"

#: public name -> module that defines it
_EXPORTS = {
    "Simulation": "chute.simulation",
    "resolve_inputs": "chute.scenario",
    "simulate": "chute.simulation",
    "BatchResult": "chute.core.batch",
    "solve_batch": "chute.core.batch",
    "DimensionlessSolution": "chute.core.dimensionless",
    "IPMParameters": "chute.core.solve",
    "IPMSolution": "chute.core.solve",
    "solve_dimensionless": "chute.core.dimensionless",
    "solve_ipm": "chute.core.solve",
    "universal_lookup": "chute.core.universal",
    "ChuteError": "chute.errors",
    "InputError": "chute.errors",
    "ModelError": "chute.errors",
}

__all__ = sorted(_EXPORTS)


def __getattr__(name: str) -> Any:
    if name in _EXPORTS:
        value = getattr(importlib.import_module(_EXPORTS[name]), name)
        globals()[name] = value
        return value
    raise AttributeError(f"module 'chute' has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted(list(globals()) + __all__)
