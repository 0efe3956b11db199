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

from chute.core.records import json_fields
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
        return {
            "a_max_reference_g": self.a_max_reference_g,
            "a_max_size_laws_g": self.a_max_size_laws_g,
            "size_laws_note": self.note,
        }


#: relative difference of an input or of a_max under which a catalog canopy "follows" the size
#: laws (the catalog rounds its assumed values to 3 digits)
SIZE_LAW_TOLERANCE = 0.01


def size_law_check(canopy: Canopy) -> SizeLawCheck:
    """Simulate ``canopy``'s reference deployment and the Sabre 150 resized to its area, and say
    which of its inputs (Sigma0, K, t_ep, Sigma_f) differ from the size laws' and why."""
    from chute.simulation import simulate

    ref_name = reference_scenario().canopy
    cat = simulate(canopy=canopy.name)
    law = simulate(area=f"{canopy.area_m2!r} m^2")
    a_cat, a_law = cat.solution.a_max_g, law.solution.a_max_g
    if _key(canopy.name) == _key(ref_name):
        return SizeLawCheck(canopy.name, a_cat, a_law, "the reference canopy of the size laws")
    pc, pl = cat.inputs.params, law.inputs.params
    ft2 = 0.3048**2
    diffs = []
    for label, field_name, vc, vl, unit, scale in (
        ("Sigma0", "sigma0", pc.sigma0, pl.sigma0, "ft^2", ft2),
        ("K", "k", pc.k, pl.k, "", 1.0),
        ("t_ep", "t_ep", cat.inputs.t_ep, law.inputs.t_ep, "s", 1.0),
        ("Sigma_f", "sigma_f", pc.sigma_f, pl.sigma_f, "ft^2", ft2),
    ):
        if abs(vc - vl) > SIZE_LAW_TOLERANCE * abs(vl):
            src = canopy.provenance.get(field_name) or cat.inputs.sources.get(field_name, "")
            diffs.append(
                f"{label} {vc / scale:.4g}{' ' + unit if unit else ''} ({src}) where the size "
                f"laws give {vl / scale:.4g}{' ' + unit if unit else ''}"
            )
    if diffs:
        way = "softer" if a_cat < a_law else "harder"
        note = f"opens {way} than the size laws predict: " + "; ".join(diffs)
    elif abs(a_cat - a_law) <= SIZE_LAW_TOLERANCE * a_law:
        note = f"follows the size laws from the {ref_name} (its values are them, rounded)"
    else:
        note = "differs through inputs rounded in the catalog"
    return SizeLawCheck(canopy.name, a_cat, a_law, note)


@dataclass(frozen=True)
class Catalog:
    """The canopy catalog as one result (:func:`chute.api.canopies`).

    Attributes
    ----------
    canopies : tuple of Canopy  In file order.
    checks : tuple of SizeLawCheck  Each canopy against the size laws (empty: not computed).
    """

    canopies: tuple[Canopy, ...]
    checks: tuple[SizeLawCheck, ...] = ()

    def to_dict(self) -> list[dict]:
        """The list ``chute canopies --json`` prints (SI units in the key names), with each
        canopy's size-law check when computed."""
        checks = {c.name: c.to_dict() for c in self.checks}
        return [c.to_dict() | checks.get(c.name, {}) for c in self.canopies]

    def to_frame(self):
        """One row a canopy (pandas DataFrame; provenance and notes left out)."""
        import pandas as pd

        rows = [
            {k: v for k, v in c.items() if k not in ("provenance", "notes")} for c in self.to_dict()
        ]
        return pd.DataFrame(rows)


def catalog(path: str | None = None, check: bool = False) -> Catalog:
    """The whole catalog as a :class:`Catalog`; with ``check``, each canopy's
    :func:`size_law_check` (built-in catalog only: the checks use it)."""
    cans = _canopies(path)
    return Catalog(cans, tuple(size_law_check(c) for c in cans) if check else ())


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
