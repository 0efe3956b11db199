"""Settings and result of FlySight opening detection: :class:`DetectionSettings`, :class:`Opening`.

The thresholds and why each has its value are in :mod:`chute.flysight.detect` (the detection).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields

from chute.core.constants import G0
from chute.flysight.signals import NUM_SV_MIN, S_ACC_MAX

#: Half-width of the differentiating and averaging windows of every FlySight stage, by default
#: [s] (detection, stages, fit comparison, plots: one default, written here only).
HALF_WIDTH = 0.25


class Record:
    """Base of the FlySight pipeline's frozen dataclass records.

    :meth:`to_dict` is the JSON object by attribute name (JSON key = attribute name): nested
    records by their own ``to_dict``, tuples as lists; fields declared ``repr=False`` (arrays,
    models) are left out. A renamed attribute keeps its old name for one release as a
    :class:`chute.core.results.Renamed` line in the class body.
    """

    def to_dict(self) -> dict:
        """JSON object, by attribute name."""
        out = {}
        for f in fields(self):  # type: ignore[arg-type]
            if not f.repr:
                continue
            v = getattr(self, f.name)
            out[f.name] = v.to_dict() if isinstance(v, Record) else (
                list(v) if isinstance(v, tuple) else v
            )  # fmt: skip
        return out


#: Kinds of jump told apart by the detection.
KINDS = ("free_fall", "hop_and_pop")
#: A hop-and-pop deploys before the vertical speed has reached 80 % of terminal: from rest,
#: v_z = v_t tanh(g t / v_t), so within (v_t / g) atanh(0.8) of exit, 5.8 s for a belly-to-earth
#: terminal speed of 52 m/s (``chute.flysight.detect.JUMPER_TERMINAL_SPEED``) [s]. (A longer delay without a steady fall, a track or a flare, is a
#: free fall that was not steady.)
HOP_AND_POP_MAX_S = 52.0 / G0 * math.atanh(0.8)


@dataclass(frozen=True)
class DetectionSettings:
    """Thresholds of :func:`detect_opening` (see the module docstring for why each value).

    Attributes
    ----------
    s_acc_max : float  Largest usable GNSS speed accuracy [m/s].
    num_sv_min : int  Fewest usable satellites [-].
    v_exit : float  Vertical speed marking exit from the aircraft [m/s].
    f_open : float  GNSS specific force marking an opening [g].
    v_canopy_max : float  Median vertical speed of canopy flight stays below [m/s].
    deploy_rel : float  Relative rise of the specific force above the jumper's own drag that
        marks the canopy's drag [-] (early pressurization at Sigma0 is 1.3-3x the jumper's drag
        area on top of it).
    deploy_g : float  The rise is at least this [g] (about 2x the GNSS noise of |f|).
    quiet : float  Shortest quiet stretch before the deployment [s].
    steady_g : float  Largest RMS slope of a steady free fall [g].
    min_free_fall : float  Shortest exit-to-deployment time of a free fall [s]; a deployment
        sooner is a hop-and-pop (HOP_AND_POP_MAX_S: before the vertical speed reaches 80 % of
        terminal).
    half_width : float  Half-width of the differentiating window [s].
    """

    s_acc_max: float = S_ACC_MAX
    num_sv_min: int = NUM_SV_MIN
    v_exit: float = 10.0
    f_open: float = 1.5
    v_canopy_max: float = 12.0
    deploy_rel: float = 0.6
    deploy_g: float = 0.25
    quiet: float = 0.5
    steady_g: float = 0.25
    min_free_fall: float = HOP_AND_POP_MAX_S
    half_width: float = HALF_WIDTH


@dataclass(frozen=True)
class Opening:
    """A detected opening. Times are UTC POSIX seconds [s].

    Attributes
    ----------
    speed_kind : str  Which speed was used (``"total"``, ``"vertical"`` or ``"air"``).
    kind : str  ``"free_fall"`` or ``"hop_and_pop"``.
    t_exit : float  Exit: when the jumper left the aircraft [s].
    t_deploy : float  Deployment: start of the canopy's drag (~ line stretch) [s].
    t_peak : float  Time of the largest GNSS specific force of the opening [s].
    t_end : float  End of the opening: speed settled into canopy flight [s].
    v_ff : float  Speed at deployment [m/s].
    free_fall_a_rms_g : float  RMS slope of the speed over the 2 s before deployment [g].
    altitude_m : float  hMSL at t_deploy [m].
    a_max_g : float  Largest GNSS deceleration -d|V|/dt in [t_deploy, t_end] [g].
    half_width : float  Half-width of the differentiating window [s].
    n_filtered : int  GNSS rows dropped by the quality filter.
    wind_n, wind_e : float  Horizontal velocity removed as wind (``"air"`` only, else 0) [m/s].
    notes : tuple of str  What the detection had to assume.
    """

    speed_kind: str
    kind: str
    t_exit: float
    t_deploy: float
    t_peak: float
    t_end: float
    v_ff: float
    free_fall_a_rms_g: float
    altitude_m: float
    a_max_g: float
    half_width: float
    n_filtered: int = 0
    wind_n: float = 0.0
    wind_e: float = 0.0
    notes: tuple[str, ...] = ()

    @property
    def free_fall_s(self) -> float:
        """Free-fall time, exit to deployment [s]."""
        return self.t_deploy - self.t_exit

    @property
    def duration(self) -> float:
        """Opening duration, deployment to end of the opening [s]."""
        return self.t_end - self.t_deploy
