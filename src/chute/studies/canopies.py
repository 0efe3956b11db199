"""The canopy catalog checked against the size laws (``chute canopies``): each canopy's
reference deployment simulated beside the Sabre 150 resized to its area.

The catalog itself (:mod:`chute.catalog`) only reads ``canopies.toml``; simulating is this
module's, above the simulation layer (no import circle catalog -> simulation -> catalog).
"""

from __future__ import annotations

from chute.catalog import Canopy, Catalog, SizeLawCheck, canopies, name_key, reference_scenario
from chute.simulation import simulate

#: relative difference of an input or of a_max under which a catalog canopy "follows" the size
#: laws (the catalog rounds its assumed values to 3 digits)
SIZE_LAW_TOLERANCE = 0.01


def size_law_check(canopy: Canopy) -> SizeLawCheck:
    """Simulate ``canopy``'s reference deployment and the Sabre 150 resized to its area, and say
    which of its inputs (Sigma0, K, t_ep, Sigma_f) differ from the size laws' and why."""
    ref_name = reference_scenario().canopy
    cat = simulate(canopy=canopy.name)
    law = simulate(area=f"{canopy.area_m2!r} m^2")
    a_cat, a_law = cat.solution.a_max_g, law.solution.a_max_g
    if name_key(canopy.name) == name_key(ref_name):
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


def checked_catalog(path: str | None = None) -> Catalog:
    """The whole catalog with each canopy's :func:`size_law_check` (what
    :func:`chute.api.canopies` returns; the checks simulate the built-in catalog's canopies)."""
    cans = tuple(canopies(path))
    return Catalog(cans, tuple(size_law_check(c) for c in cans))
