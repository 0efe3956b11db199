"""Air density from altitude: the ICAO Standard Atmosphere (1993) via the ``ambiance`` package.

With a temperature offset dT (an "ISA + dT" day) the pressure at a given geopotential altitude is
the standard one and the density follows from the ideal-gas law at T_ISA + dT:
``rho = p_ISA(h) / (R (T_ISA(h) + dT))``, with R the specific gas constant of air used by ambiance.
"""

from __future__ import annotations

import math

#: Altitude range of the ambiance ICAO implementation [m].
ALTITUDE_MIN_M = -5004.0
ALTITUDE_MAX_M = 81020.0


def isa_density(altitude_m: float, temperature_offset_k: float = 0.0) -> float:
    """Air density of the ICAO standard atmosphere [kg/m^3].

    Parameters
    ----------
    altitude_m : float  Geometric altitude above mean sea level [m], -5004 to 81020.
    temperature_offset_k : float  Deviation from the standard temperature [K] (default 0).

    Raises
    ------
    ValueError  Outside the altitude range, or when T_ISA + dT is not positive.
    """
    from ambiance import CONST, Atmosphere

    h = float(altitude_m)
    if not (math.isfinite(h) and ALTITUDE_MIN_M <= h <= ALTITUDE_MAX_M):
        raise ValueError(
            f"altitude {h:.6g} m is outside the ICAO atmosphere, {ALTITUDE_MIN_M:g} to {ALTITUDE_MAX_M:g} m"
        )
    atm = Atmosphere(h)
    if temperature_offset_k == 0.0:
        return float(atm.density[0])
    t = float(atm.temperature[0]) + float(temperature_offset_k)
    if t <= 0.0:
        raise ValueError(f"temperature offset {temperature_offset_k:g} K gives T <= 0")
    return float(atm.pressure[0]) / (CONST.R * t)
