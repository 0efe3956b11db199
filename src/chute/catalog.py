"""The canopy catalog (``chute/data/canopies.toml``): the paper's Table 1 with provenance.

Values are stored with units and provenance; :func:`get_canopy` returns SI floats. Names match
case-insensitively, ignoring spaces and punctuation (``"sabre150"`` finds ``"Sabre 150"``).
"""

from __future__ import annotations

import re
import tomllib
from dataclasses import dataclass, field
from functools import lru_cache
from importlib import resources
from pathlib import Path
from typing import Any

from chute.errors import InputError
from chute.units import parse_quantity, parse_weight

#: dimensional fields of the reference scenario (weight is parsed apart: force or mass)
_SCENARIO_DIMS = {
    "v_ff": "speed",
    "t_ep": "time",
    "sigma0": "area",
    "density": "density",
    "altitude": "length",
    "v0_stated": "speed",
}


@dataclass(frozen=True)
class Canopy:
    """One catalog canopy, in SI.

    Attributes
    ----------
    name : str  Catalog name, e.g. "Sabre 150".
    model : str  Model name.
    cells : int  Number of load-bearing cells.
    area_m2 : float  Surface area S_f (span x chord) [m^2].
    modifications : str  Configurations flight-tested in the paper.
    manufacturer : str  Manufacturer.
    sigma0_m2 : float  Drag area before slider descent [m^2].
    sigma_f_m2 : float  Drag area at the end of slider descent, C_D(t_f) S_f [m^2].
    k : float  Spreading-rate constant K [-] (an assumed default; see provenance).
    provenance : dict  Field name -> where the value comes from.
    notes : tuple of str  What the paper says of this canopy.
    """

    name: str
    model: str
    cells: int
    area_m2: float
    modifications: str
    manufacturer: str
    sigma0_m2: float
    sigma_f_m2: float
    k: float
    provenance: dict = field(default_factory=dict, compare=False)
    notes: tuple[str, ...] = ()

    def to_dict(self) -> dict:
        """JSON-ready record, SI units in the key names (``chute canopies --json``)."""
        return {
            "name": self.name,
            "model": self.model,
            "cells": self.cells,
            "area_m2": self.area_m2,
            "modifications": self.modifications,
            "manufacturer": self.manufacturer,
            "sigma0_m2": self.sigma0_m2,
            "sigma_f_m2": self.sigma_f_m2,
            "k": self.k,
            "provenance": self.provenance,
            "notes": list(self.notes),
        }


def _key(name: str) -> str:
    return re.sub(r"[^a-z0-9]", "", name.lower())


@lru_cache(maxsize=4)
def _raw(path: str | None) -> dict[str, Any]:
    if path is None:
        text = resources.files("chute.data").joinpath("canopies.toml").read_text("utf-8")
    else:
        try:
            text = Path(path).read_text("utf-8")
        except OSError as exc:
            raise InputError("catalog", f"cannot read {path!r}: {exc.strerror}") from None
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise InputError("catalog", f"{path or 'canopies.toml'} is not valid TOML: {exc}") from None


def _value(entry: Any) -> Any:
    return entry["value"] if isinstance(entry, dict) else entry


def _provenance(entry: Any) -> str:
    return entry.get("provenance", "") if isinstance(entry, dict) else ""


def defaults(path: str | None = None) -> dict[str, float]:
    """Catalog-wide default coefficients (cd_final, cd_flat_plate, ...) [-]."""
    return {k: float(_value(v)) for k, v in _raw(path)["defaults"].items()}


def _canopy(entry: dict[str, Any], cd_final: float) -> Canopy:
    name = entry["name"]
    area = parse_quantity(_value(entry["area"]), f"catalog {name}: area", "area")
    prov = {k: _provenance(v) for k, v in entry.items() if isinstance(v, dict)}
    if "sigma_f" in entry:
        sigma_f = parse_quantity(_value(entry["sigma_f"]), f"catalog {name}: sigma_f", "area")
    else:
        sigma_f = cd_final * area
        prov["sigma_f"] = f"assumed: C_D(t_f) = {cd_final:g} x S_f (Final Drag Area)"
    return Canopy(
        name=name,
        model=entry.get("model", name),
        cells=int(entry["cells"]),
        area_m2=area,
        modifications=entry.get("modifications", ""),
        manufacturer=entry.get("manufacturer", ""),
        sigma0_m2=parse_quantity(_value(entry["sigma0"]), f"catalog {name}: sigma0", "area"),
        sigma_f_m2=sigma_f,
        k=float(_value(entry["k"])),
        provenance=prov,
        notes=tuple(entry.get("notes", ())),
    )


@lru_cache(maxsize=4)
def _canopies(path: str | None) -> tuple[Canopy, ...]:
    raw = _raw(path)
    cd_final = float(_value(raw["defaults"]["cd_final"]))
    return tuple(_canopy(e, cd_final) for e in raw["canopy"])


def canopies(path: str | None = None) -> list[Canopy]:
    """All canopies of the catalog, in file order (parsed once per catalog file)."""
    return list(_canopies(path))


@dataclass(frozen=True)
class Catalog:
    """The canopy catalog as one result (:func:`chute.api.canopies`).

    Attributes
    ----------
    canopies : tuple of Canopy  In file order.
    """

    canopies: tuple[Canopy, ...]

    def to_dict(self) -> list[dict]:
        """The list ``chute canopies --json`` prints (SI units in the key names)."""
        return [c.to_dict() for c in self.canopies]

    def to_frame(self):
        """One row a canopy (pandas DataFrame; provenance and notes left out)."""
        import pandas as pd

        rows = [
            {k: v for k, v in c.to_dict().items() if k not in ("provenance", "notes")}
            for c in self.canopies
        ]
        return pd.DataFrame(rows)


def catalog(path: str | None = None) -> Catalog:
    """The whole catalog as a :class:`Catalog`."""
    return Catalog(_canopies(path))


def get_canopy(name: str, path: str | None = None) -> Canopy:
    """The canopy called ``name`` (case, spaces and punctuation ignored).

    Raises
    ------
    InputError  If no canopy has that name (the message lists the known names).
    """
    found = [c for c in canopies(path) if _key(c.name) == _key(name)]
    if not found:
        known = ", ".join(c.name for c in canopies(path))
        raise InputError("canopy", f"unknown canopy {name!r}; known: {known}")
    return found[0]


@dataclass(frozen=True)
class ReferenceScenario:
    """The paper's reference deployment (Sabre 150, standard brakes), in SI.

    Attributes
    ----------
    canopy : str  Catalog canopy name.
    v_ff : float  Free-fall speed at deployment [m/s].
    t_ep : float  Early-pressurization time [s].
    sigma0 : float  Drag area before slider descent [m^2].
    weight : float  Total weight [N].
    density : float  Air density [kg/m^3].
    altitude : float  Deployment altitude MSL [m].
    v0_stated : float  The v0 the paper states for this set [m/s] (Eq. 8 gives a slightly higher one).
    provenance : dict  Field name -> source.
    """

    canopy: str
    v_ff: float
    t_ep: float
    sigma0: float
    weight: float
    density: float
    altitude: float
    v0_stated: float
    provenance: dict = field(default_factory=dict, compare=False)


@lru_cache(maxsize=4)
def reference_scenario(path: str | None = None) -> ReferenceScenario:
    """The built-in default scenario: the paper's Sabre 150 reference deployment."""
    raw = _raw(path)["reference_scenario"]
    values: dict[str, Any] = {"canopy": raw["canopy"]}
    for name, dim in _SCENARIO_DIMS.items():
        values[name] = parse_quantity(_value(raw[name]), f"reference_scenario: {name}", dim)
    values["weight"] = parse_weight(_value(raw["weight"]), "reference_scenario: weight")
    prov = {k: _provenance(v) for k, v in raw.items() if isinstance(v, dict)}
    return ReferenceScenario(provenance=prov, **values)
