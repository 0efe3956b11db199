"""The whole opening as one model: line stretch, early pressurization, slider descent, glide.

Two point masses in the vertical plane, x forward, z **downward** (speeds positive downward as in
the rest of chute), time zero at line stretch:

- the payload (mass m_p, drag area Sigma_p);
- the canopy (mass m_c plus an included/apparent air mass ``m_a = c_a rho Sigma^{3/2}``, which
  has inertia but no weight), drag area Sigma(t), and lift after full inflation;

joined by the lines and risers as a tension-only spring-damper of rest length L0, stiffness k_l
and damping c_l::

    T = max(0, k_l (L - L0) + c_l dL/dt)   (T = 0 while L < L0, slack lines)
    m_p dv_p/dt = m_p g e_z + T e - 1/2 rho Sigma_p |v_p| v_p
    d/dt((m_c + m_a) v_c) = m_c g e_z - T e - 1/2 rho Sigma_D |v_c| v_c + 1/2 rho Sigma_L |v_c| n
    d^2 Sigma/dt^2 = K |v_c|^2   (slider descent only: Eq. 6 with the canopy's airspeed)

with e the unit vector from payload to canopy and ``n = (w_c, -u_c)/|v_c|`` the lift direction
(perpendicular to the canopy's air velocity, the canopy flying toward +x). Stages, each ended by a
solve_ivp event or a time:

``line_stretch``  from t = 0 (lines just taut, canopy ``snatch_dv`` slower than the payload along
    the path, drag area Sigma0) to the end of the first line rebound (dL/dt back to 0 from below):
    the snatch.
``early_pressurization``  Sigma = Sigma0 until t = t_ep (counted from line stretch).
``slider_descent``  Eq. 6 from Sigma0, dSigma/dt = 0, until Sigma = Sigma_f (terminal event).
``glide``  the flying canopy: drag area relaxes from Sigma_f to the flying value Sigma_g and lift
    area grows to ``glide_ratio x Sigma_g`` with time constant tau_g; Sigma_g is set so the canopy
    alone would hold the total weight in a steady glide at ``glide_ratio`` with vertical speed
    ``glide_sink``: ``Sigma_g = 2 W / (rho v_z^2 (1 + GR^2)^{3/2})``.

With ``line_stiffness=None`` the lines are rigid: one body of mass m_p + m_c + m_a (an inelastic
snatch at t = 0 exchanges momentum), with the riser force recovered from the payload's equation.

Every solve is bounded: each stage has a maximum time derived from the inputs' scales and a
right-hand-side evaluation limit; exceeding either raises :class:`ModelError` naming it.
See docs/sequence.md for the equations, assumptions and the source of each default.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from chute.core.constants import G0
from chute.errors import InputError, check_positive

STAGES = ("line_stretch", "early_pressurization", "slider_descent", "glide")
LS, EP, SD, GLIDE = range(4)
#: e^-1, so that ``_E1 ** x`` is exp(-x) for floats and arrays alike.
_E1 = math.exp(-1.0)


@dataclass(frozen=True)
class OpeningParameters:
    """Inputs of one whole-opening solve, in SI. Defaults: see docs/sequence.md.

    Attributes
    ----------
    m_p : float  Payload (jumper) mass [kg].
    m_c : float  Canopy mass (canopy, lines, slider) [kg]; 0 allowed with rigid lines.
    density : float  Air density [kg/m^3].
    v_ff : float  Payload speed at line stretch [m/s].
    t_ep : float  Start of slider descent after line stretch [s].
    k : float  Spreading-rate constant K of Eq. (6) [-].
    sigma0, sigma_f : float  Drag areas before and at the end of slider descent [m^2].
    path_angle : float  Path angle below the horizontal at line stretch [rad] (pi/2 = vertical).
    snatch_dv : float  Canopy speed below the payload's at line stretch [m/s].
    line_length : float  Rest length payload to canopy L0 [m].
    line_stiffness : float or None  k_l [N/m]; None = rigid lines.
    line_damping : float  Damping ratio zeta of the line mode [-]; c_l = 2 zeta sqrt(k_l m_r).
    apparent_mass_coeff : float  c_a in m_a = c_a rho Sigma^{3/2} [-].
    payload_drag_area : float  Sigma_p [m^2].
    glide_ratio : float  Steady glide ratio L/D of the flying canopy [-] (0 = no lift).
    glide_sink : float  Steady vertical speed in glide the flying drag area is set for [m/s].
    glide_tau : float  Time constant of the transition to flying coefficients [s].
    glide_duration : float  Time simulated after full inflation [s].
    t_fill : float  The drag area grows linearly from 0 to Sigma0 over this time after line
        stretch (bag strip, initial pressurization) [s]; 0 (default): Sigma0 at once, as Eq. 8.
    g : float  Acceleration of gravity [m/s^2].
    """

    m_p: float
    m_c: float
    density: float
    v_ff: float
    t_ep: float
    k: float
    sigma0: float
    sigma_f: float
    path_angle: float = math.pi / 2
    snatch_dv: float = 10.0
    line_length: float = 3.0
    line_stiffness: float | None = None
    line_damping: float = 0.15
    apparent_mass_coeff: float = 0.02
    payload_drag_area: float = 0.5
    glide_ratio: float = 2.5
    glide_sink: float = 5.0
    glide_tau: float = 1.0
    glide_duration: float = 4.0
    t_fill: float = 0.0
    g: float = G0

    def __post_init__(self) -> None:
        pos = ("m_p", "density", "v_ff", "sigma0", "sigma_f", "line_length", "glide_sink")
        pos += ("glide_tau", "glide_duration", "g")
        for name in pos:
            object.__setattr__(self, name, check_positive(name, getattr(self, name)))
        nonneg = ("m_c", "t_ep", "k", "snatch_dv", "line_damping", "apparent_mass_coeff")
        for name in nonneg + ("payload_drag_area", "glide_ratio", "t_fill"):
            object.__setattr__(self, name, check_positive(name, getattr(self, name), True))
        if self.line_stiffness is not None:
            object.__setattr__(
                self, "line_stiffness", check_positive("line_stiffness", self.line_stiffness)
            )
            if self.m_c <= 0.0:
                raise InputError("m_c", "must be > 0 with elastic lines (a massless canopy)")
        if self.sigma_f <= self.sigma0:
            raise InputError("sigma_f", f"must be greater than sigma0 = {self.sigma0:.6g} m^2")
        if not 0.0 <= self.path_angle <= math.pi / 2:
            raise InputError("path_angle", "must be between 0 and 90 degrees below the horizontal")
        if self.snatch_dv >= self.v_ff:
            raise InputError("snatch_dv", f"must be below v_ff = {self.v_ff:.6g} m/s")
        if self.t_fill > self.t_ep:
            raise InputError("t_fill", f"must not exceed t_ep = {self.t_ep:.6g} s")
        if self.k == 0.0:
            raise InputError("k", "must be > 0: with K = 0 the canopy never opens")

    @property
    def weight(self) -> float:
        """Total weight (m_p + m_c) g [N]."""
        return (self.m_p + self.m_c) * self.g

    @property
    def reduced_mass(self) -> float:
        """m_p M_c / (m_p + M_c) with M_c = m_c + m_a(Sigma_f) [kg]."""
        mc = self.m_c + apparent_mass(self.apparent_mass_coeff, self.density, self.sigma_f)
        return self.m_p * mc / (self.m_p + mc)

    @property
    def line_damping_coeff(self) -> float:
        """c_l = 2 zeta sqrt(k_l m_r) [N s/m] (0 for rigid lines)."""
        if self.line_stiffness is None:
            return 0.0
        return 2.0 * self.line_damping * math.sqrt(self.line_stiffness * self.reduced_mass)

    @property
    def sigma_glide(self) -> float:
        """Flying drag area Sigma_g = 2 W / (rho v_z^2 (1 + GR^2)^{3/2}) [m^2]."""
        gr = self.glide_ratio
        return 2.0 * self.weight / (self.density * self.glide_sink**2 * (1.0 + gr * gr) ** 1.5)


def apparent_mass(c_a: float, density: float, sigma):
    """Included/apparent air mass ``c_a rho Sigma^{3/2}`` [kg]."""
    return c_a * density * sigma**1.5


def stiffness_from_frequency(
    frequency: float, m_p: float, m_c: float, c_a: float, density: float, sigma_f: float
) -> float:
    """Line stiffness giving the two-body axial mode ``frequency`` at full inflation [N/m].

    ``k_l = (2 pi f)^2 m_r``, m_r the reduced mass of the payload and the canopy with its apparent
    mass at Sigma_f.

    Parameters
    ----------
    frequency : float  Natural frequency [Hz].
    m_p, m_c : float  Payload and canopy masses [kg].
    c_a : float  Apparent-mass coefficient [-].
    density : float  Air density [kg/m^3].
    sigma_f : float  Final drag area [m^2].
    """
    check_positive("line_frequency", frequency)
    mc = m_c + apparent_mass(c_a, density, sigma_f)
    return (2.0 * math.pi * frequency) ** 2 * m_p * mc / (m_p + mc)


def stiffness_from_ea(ea: float, length: float) -> float:
    """Line stiffness from the axial stiffness EA of all lines and risers in parallel [N/m]."""
    return check_positive("line_ea", ea) / check_positive("line_length", length)


# ---------------------------------------------------------------- right-hand sides
# Written with arithmetic only (no math.*), so that the same function gives the derivatives at
# one state (floats) and along a sampled solution (numpy arrays).


def aero_areas(stage, t, s, q):
    """Drag and lift areas acting on the canopy [m^2] (floats or arrays).

    Parameters
    ----------
    stage : int  Stage index (:data:`STAGES`).
    t : float or array  Time since line stretch [s].
    s : float or array  Drag-area state Sigma [m^2].
    q : tuple  ``(Sigma_g, Sigma_L, tau_g, t_full, t_fill)``, the last item of :func:`stage_args`.
    """
    sig_g, sig_l, tau, t_full, t_fill = q
    if stage == GLIDE:
        e = _E1 ** ((t - t_full) / tau)
        return sig_g + (s - sig_g) * e, sig_l * (1.0 - e)
    if stage != SD and t_fill > 0.0:
        x = t / t_fill  # linear growth to Sigma0 over t_fill: s min(1, t/t_fill)
        return s * 0.5 * (x + 1.0 - abs(x - 1.0)), 0.0 * s
    return s, 0.0 * s


def _elastic(t, y, p):
    """Derivatives and riser tension of the two-body state (floats or arrays)."""
    stage, mp, mc, rho, kk, sp, ca, kl, cl, l0, g, q = p
    _xp, _zp, up, wp, dx, dz, uc, wc, s, ds = y
    ll = (dx * dx + dz * dz) ** 0.5
    ex, ez = dx / ll, dz / ll
    ldot = (uc - up) * ex + (wc - wp) * ez
    stretch = ll - l0
    taut = stretch >= 0.0
    tr = kl * stretch * taut + cl * ldot * taut
    tension = 0.5 * (tr + abs(tr))
    hp = 0.5 * rho * sp * (up * up + wp * wp) ** 0.5
    dup = (tension * ex - hp * up) / mp
    dwp = (tension * ez - hp * wp) / mp + g
    vc2 = uc * uc + wc * wc
    sd, sl = aero_areas(stage, t, s, q)
    hc = 0.5 * rho * vc2**0.5
    m_tot = mc + ca * rho * abs(s) ** 1.5
    dm = 1.5 * ca * rho * abs(s) ** 0.5 * ds
    duc = (-tension * ex - hc * (sd * uc - sl * wc) - dm * uc) / m_tot
    dwc = (mc * g - tension * ez - hc * (sd * wc + sl * uc) - dm * wc) / m_tot
    dds = kk * vc2 if stage == SD else 0.0 * vc2
    dy = (up, wp, dup, dwp, uc - up, wc - wp, duc, dwc, ds, dds)
    return dy, tension, ldot


def _rigid(t, y, p):
    """Derivatives and riser tension of the one-body (rigid-line) state (floats or arrays)."""
    stage, mp, mc, rho, kk, sp, ca, _kl, _cl, _l0, g, q = p
    x, z, u, w, s, ds = y
    v2 = u * u + w * w
    h = 0.5 * rho * v2**0.5
    sd, sl = aero_areas(stage, t, s, q)
    m_tot = mp + mc + ca * rho * abs(s) ** 1.5
    dm = 1.5 * ca * rho * abs(s) ** 0.5 * ds
    du = (-h * ((sd + sp) * u - sl * w) - dm * u) / m_tot
    dw = ((mp + mc) * g - h * ((sd + sp) * w + sl * u) - dm * w) / m_tot
    dds = kk * v2 if stage == SD else 0.0 * v2
    # riser force on the payload: m_p a_p - m_p g - drag_p
    tx = mp * du + h * sp * u
    tz = mp * (dw - g) + h * sp * w
    return (u, w, du, dw, ds, dds), (tx * tx + tz * tz) ** 0.5, 0.0 * v2


def rhs(t: float, y: np.ndarray, p: tuple) -> np.ndarray:
    """Right-hand side of the two-body (elastic-line) model, ``f(t, y, p)``.

    Parameters
    ----------
    t : float  Time since line stretch [s].
    y : array of 10 floats  ``(x_p, z_p, u_p, w_p, r_x, r_z, u_c, w_c, Sigma, dSigma/dt)``:
        payload position [m] (z down), payload velocity [m/s], canopy position relative to the
        payload [m], canopy velocity [m/s], drag area [m^2], its rate [m^2/s].
    p : tuple  ``(stage, m_p, m_c, rho, K, Sigma_p, c_a, k_l, c_l, L0, g, glide)`` from
        :func:`stage_args`; ``glide = (Sigma_g, Sigma_L, tau_g, t_full, t_fill)``.
    """
    return np.array(_elastic(t, y.tolist(), p)[0])


def rhs_rigid(t: float, y: np.ndarray, p: tuple) -> np.ndarray:
    """Right-hand side of the rigid-line model: state ``(x, z, u, w, Sigma, dSigma/dt)``."""
    return np.array(_rigid(t, y.tolist(), p)[0])


def stage_args(params: OpeningParameters, stage: int, t_full: float = 0.0) -> tuple:
    """The parameter tuple ``p`` of :func:`rhs` for one stage."""
    pp = params
    kl = 0.0 if pp.line_stiffness is None else pp.line_stiffness
    sg = pp.sigma_glide
    q = (sg, pp.glide_ratio * sg, pp.glide_tau, t_full, pp.t_fill)
    return (
        stage,
        pp.m_p,
        pp.m_c,
        pp.density,
        pp.k,
        pp.payload_drag_area,
        pp.apparent_mass_coeff,
        kl,
        pp.line_damping_coeff,
        pp.line_length,
        pp.g,
        q,
    )
