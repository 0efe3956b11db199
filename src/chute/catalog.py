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
from typing import Any, ClassVar

from chute.core.records import json_fields
from chute.core.results import Result, one_axes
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
    t_ep_s : float or None  Early-pressurization time of its reference deployment [s] (None:
        the reference scenario's 1.18 s).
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
    t_ep_s: float | None = None

    def to_dict(self) -> dict:
        """JSON-ready record, SI units in the key names (``chute canopies --json``)."""
        return json_fields(
            self, "name", "model", "cells", "area_m2", "modifications", "manufacturer",
            "sigma0_m2", "sigma_f_m2", "k", "t_ep_s", "provenance", "notes",
        )  # fmt: skip


def name_key(name: str) -> str:
    """The form of a canopy name that names are matched by (lower case, letters and digits)."""
    return re.sub(r"[^a-z0-9]", "", name.lower())


_key = name_key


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
        t_ep_s=(
            parse_quantity(_value(entry["t_ep"]), f"catalog {name}: t_ep", "time")
            if "t_ep" in entry
            else None
        ),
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
class SizeLawCheck:
    """A catalog canopy against the size laws from the Sabre 150 (issue 18's catalog check).

    Attributes
    ----------
    name : str  Catalog name.
    a_max_reference_g : float  a_max of the canopy's reference deployment (the paper's: W 205
        lbf, rho 0.00211 slug/ft^3, v_ff 176 ft/s; the canopy's own Sigma0, Sigma_f, K, t_ep) [g].
    a_max_size_laws_g : float  a_max of the Sabre 150 resized to this canopy's area by the size
        laws (Sigma0 x sigma^2, K x sigma^3, t_ep x sigma, Sigma_f = C_D(t_f) S), same deployment [g].
    note : str  Why the two differ (the inputs that are not the size laws', with their source),
        or that they agree.
    """

    name: str
    a_max_reference_g: float
    a_max_size_laws_g: float
    note: str

    def to_dict(self) -> dict:
        """The keys added to the canopy's record in ``chute canopies --json``."""
        d = json_fields(self, "a_max_reference_g", "a_max_size_laws_g")
        d["size_laws_note"] = self.note
        return d


@dataclass(frozen=True)
class Catalog(Result):
    """The canopy catalog as one result (:func:`chute.api.canopies`).

    Attributes
    ----------
    canopies : tuple of Canopy  In file order.
    checks : tuple of SizeLawCheck  Each canopy against the size laws (empty: not computed;
        :func:`chute.studies.canopies.checked_catalog` computes them).

    ``to_dict()`` is ``{"canopies": [...]}``; ``chute canopies --json`` prints that list
    (``JSON_LIST``, :func:`chute.core.results.json_document`).
    """

    JSON_LIST: ClassVar[str | None] = "canopies"

    canopies: tuple[Canopy, ...]
    checks: tuple[SizeLawCheck, ...] = ()

    def to_dict(self) -> dict[str, list[dict]]:
        """``{"canopies": [...]}``: each canopy's record (SI units in the key names) with its
        size-law check when computed."""
        checks = {c.name: c.to_dict() for c in self.checks}
        return {"canopies": [c.to_dict() | checks.get(c.name, {}) for c in self.canopies]}

    def to_frame(self):
        """One row a canopy (pandas DataFrame; provenance and notes left out)."""
        import pandas as pd

        rows = [
            {k: v for k, v in c.items() if k not in ("provenance", "notes")}
            for c in self.to_dict()["canopies"]
        ]
        return pd.DataFrame(rows)

    def plot(self, ax=None):
        """One bar pair a canopy on ``ax`` (one Axes; new if None); returns the Axes. With the
        size-law checks: a_max of its reference deployment beside the Sabre 150 resized to its
        area [g]; without: its drag areas Sigma0 and Sigma_f [m^2]."""
        import numpy as np

        ax = one_axes(ax, figsize=(8.0, 4.5))
        names = [c.name for c in self.canopies]
        x = np.arange(len(names))
        if self.checks:
            by_name = {c.name: c for c in self.checks}
            bars = (
                ("reference deployment", [by_name[n].a_max_reference_g for n in names]),
                ("size laws from the Sabre 150", [by_name[n].a_max_size_laws_g for n in names]),
            )
            ax.set_ylabel("a_max [g]")
            ax.set_title("catalog canopies: a_max, reference deployment vs size laws")
        else:
            bars = (
                ("Sigma0", [c.sigma0_m2 for c in self.canopies]),
                ("Sigma_f", [c.sigma_f_m2 for c in self.canopies]),
            )
            ax.set_ylabel("drag area [m^2]")
            ax.set_yscale("log")
            ax.set_title("catalog canopies: drag areas")
        for off, (label, values) in zip((-0.2, 0.2), bars, strict=True):
            ax.bar(x + off, values, 0.4, label=label)
        ax.set_xticks(x, names, rotation=30, ha="right", fontsize="small")
        ax.grid(True, axis="y", alpha=0.3)
        ax.legend(fontsize="small")
        return ax


def catalog(path: str | None = None) -> Catalog:
    """The whole catalog as a :class:`Catalog` (no size-law checks:
    :func:`chute.studies.canopies.checked_catalog` simulates them)."""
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
