"""Physical plausibility of a fitted FlySight opening (issue 21, item 3).

A fitted or measured quantity outside its stated range makes the jump ``plausible: false`` with a
note saying which and why. The ranges:

- **K**: the catalog's K for the canopy class x/÷ 10 (:data:`K_FACTOR`). The class is the catalog
  canopy used, else the catalog canopy whose Sigma_f is nearest the one used.
- **R_p** (Eq. 10): the paper's 1000-3000 for manned canopies, x/÷ 10 (:data:`R_P_RANGE`,
  100-30 000): outside that the slider-descent stage is not the paper's.
- **Sigma0** (the canopy's, measured from the plateau or given): 5-60 ft^2 (:data:`SIGMA0_FT2`),
  the paper's 20-25 ft^2 for 120-150 ft^2 canopies x/÷ about 3.
- **t_ep**: 0 < t_ep <= 5 s (:data:`T_EP_RANGE`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

#: x/÷ this around the catalog K for the canopy class [-].
K_FACTOR = 10.0
#: The paper's R_p range for manned canopies [-] and the factor allowed around it.
R_P_PAPER = (1000.0, 3000.0)
R_P_FACTOR = 10.0
R_P_RANGE = (R_P_PAPER[0] / R_P_FACTOR, R_P_PAPER[1] * R_P_FACTOR)
#: Canopy Sigma0 range [ft^2].
SIGMA0_FT2 = (5.0, 60.0)
#: Early pressurization range [s] (lower bound exclusive).
T_EP_RANGE = (0.0, 5.0)
M2_PER_FT2 = 0.09290304


@dataclass(frozen=True)
class Plausibility:
    """Which fitted quantities are physically plausible.

    Attributes
    ----------
    plausible : bool  All checked quantities inside their ranges.
    k_class : str  Catalog canopy whose K is the class reference.
    k_catalog : float  Its K [-].
    k_over_catalog : float  Fitted K / k_catalog [-].
    failed : tuple of str  Names of the quantities out of range.
    notes : tuple of str  One sentence per failure.
    """

    plausible: bool
    k_class: str
    k_catalog: float
    k_over_catalog: float
    failed: tuple[str, ...]
    notes: tuple[str, ...]

    def to_dict(self) -> dict:
        """JSON object (ranges stated)."""
        kc = self.k_catalog
        return {
            "plausible": self.plausible,
            "failed": list(self.failed),
            "k_class": self.k_class,
            "k_catalog": kc,
            "k_over_catalog": self.k_over_catalog,
            "ranges": {
                "k": [kc / K_FACTOR, kc * K_FACTOR],
                "r_p": list(R_P_RANGE),
                "sigma0_ft2": list(SIGMA0_FT2),
                "t_ep_s": list(T_EP_RANGE),
            },
            "notes": list(self.notes),
        }


def catalog_k(canopy_label: str, sigma_f: float) -> tuple[str, float]:
    """(name, K) of the catalog canopy named ``canopy_label``, else the one whose Sigma_f is
    nearest ``sigma_f`` [m^2]."""
    from chute.catalog import canopies, get_canopy
    from chute.errors import InputError

    try:
        c = get_canopy(canopy_label)
        return c.name, c.k
    except InputError:
        pass
    best = min(canopies(), key=lambda c: abs(math.log(c.sigma_f_m2 / sigma_f)))
    return best.name, best.k


def k_range(canopy_label: str, sigma_f: float) -> tuple[float, float]:
    """K's physical range for the canopy class [-]: the catalog's K (:func:`catalog_k`) x/÷
    :data:`K_FACTOR` (the fit's search range, and the range :func:`check` states)."""
    kc = catalog_k(canopy_label, sigma_f)[1]
    return kc / K_FACTOR, kc * K_FACTOR


def check(
    *,
    k: float,
    r_p: float,
    sigma0: float | None,
    t_ep: float,
    canopy_label: str,
    sigma_f: float,
    k_fixed: bool = False,
) -> Plausibility:
    """Check the fitted K, R_p, the canopy's Sigma0 [m^2] and t_ep [s] (ranges: module doc).

    ``k_fixed``: K was given, not fitted (it is still checked: a given K can be implausible).
    """
    name, kc = catalog_k(canopy_label, sigma_f)
    failed, notes = [], []
    ratio = k / kc if kc > 0 else math.nan
    if not (1.0 / K_FACTOR <= ratio <= K_FACTOR):
        failed.append("k")
        notes.append(
            f"K {k:.3g} is {ratio:.3g} x the catalog's {kc:.3g} ({name}), outside x/÷ "
            f"{K_FACTOR:g}: {'the given' if k_fixed else 'the fitted'} spreading rate is not "
            "a physical one for this canopy class"
        )
    if not (R_P_RANGE[0] <= r_p <= R_P_RANGE[1]):
        failed.append("r_p")
        notes.append(
            f"R_p {r_p:.3g} is outside x/÷ {R_P_FACTOR:g} of the paper's "
            f"{R_P_PAPER[0]:g}-{R_P_PAPER[1]:g} ({R_P_RANGE[0]:g}-{R_P_RANGE[1]:g})"
        )
    if sigma0 is not None and math.isfinite(sigma0):
        s_ft2 = sigma0 / M2_PER_FT2
        if not (SIGMA0_FT2[0] <= s_ft2 <= SIGMA0_FT2[1]):
            failed.append("sigma0")
            notes.append(
                f"the canopy's Sigma0 {s_ft2:.1f} ft^2 is outside {SIGMA0_FT2[0]:g}-"
                f"{SIGMA0_FT2[1]:g} ft^2"
            )
    if not (T_EP_RANGE[0] < t_ep <= T_EP_RANGE[1]):
        failed.append("t_ep")
        notes.append(f"t_ep {t_ep:.2f} s is outside (0, {T_EP_RANGE[1]:g}] s")
    return Plausibility(not failed, name, kc, ratio, tuple(failed), tuple(notes))
