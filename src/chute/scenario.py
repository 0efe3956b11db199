"""The scenario: one opening's inputs as a user gives them, and the one resolver to SI.

:class:`Scenario` is **the** scenario record of chute: canopy, jumper, air and deployment, each
field a quantity with its unit (a string such as ``"205 lbf"`` or a pint Quantity of any registry;
bare numbers refused), K and the C_D-like factors dimensionless, None = not given. Every command
of :mod:`chute.api` takes its fields as keywords (and a whole record as ``scenario=``).

:func:`resolve_inputs` (also :meth:`Scenario.resolve`) is the one resolver: it parses every
value, fills the gaps from the canopy catalog or the paper's reference deployment, applies the
size laws when ``area`` (the planform area S, in every command) is given, checks each value
against :mod:`chute.core.envelope` and returns :class:`ResolvedInputs` with the source of every
value. :mod:`chute.simulation` solves and diagnoses them; the FlySight workflow takes the same
record and holds its drag areas, weight and air fixed across jumps.

**The records built from a resolved scenario**, each holding something it cannot:

- :class:`chute.core.solve.IPMParameters`: the slider-descent stage alone (v0, no v_ff/t_ep), the
  pure core's input, which knows no catalog and no sources;
- :class:`chute.core.opening.model.OpeningParameters`: the whole-opening model (two bodies, line
  stiffness, lift), whose inputs the IPM does not have;
- :class:`chute.catalog.ReferenceScenario`: the paper's stated reference deployment as read from
  the catalog, with the v0 the paper states (which Eq. 8 does not give) and each value's
  provenance: the source the defaults of ResolvedInputs come from;
- :class:`chute.studies.dispersion.spec.Nominal`: the fixed values of a Monte Carlo, flattened
  to plain floats for the numba kernel;
- :class:`chute.core.two_stage.ReferenceDeployment`: a deployment described from free fall
  (v_ff, t_ep, K, Sigma0, Sigma_f) with no v0 yet: the size laws scale these and Eq. 8 makes v0;
- :class:`chute.riser.fit_model.Configuration` and :class:`chute.flysight.fit.FixedInputs`: what
  the fits hold fixed across jumps (no v0, no t_ep: they are measured or fitted per jump), the
  former with the riser masses;
- :class:`chute.riser.synth.SynthConfig`: a synthetic riser record's truth plus its sensor and
  line-dynamics parameters.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field, fields, replace
from typing import TYPE_CHECKING, Any

from chute.catalog import defaults as catalog_defaults
from chute.catalog import get_canopy, reference_scenario
from chute.core import envelope
from chute.core.atmosphere import isa_density
from chute.core.constants import G0
from chute.core.inputs import sigma0_from_slider, sigma_f_from_area, v0_from_early_pressurization
from chute.core.results import Renamed, Result, one_axes
from chute.core.solve import IPMParameters
from chute.errors import InputError, check_positive
from chute.units import parse_dimensionless, parse_mass, parse_quantity, parse_weight

if TYPE_CHECKING:
    from chute.units import NumberLike, QuantityLike


@dataclass(frozen=True, kw_only=True)
class Scenario:
    """One opening scenario as given: the inputs of every chute command that models an opening.

    Every field is optional (None: the canopy catalog's value, or the paper's Sabre 150 reference
    deployment's, or a size law's; :func:`reference_defaults` lists them). Dimensional fields are
    quantities with units: strings (``"205 lbf"``) or pint Quantities of any registry; a bare
    number is refused. In :func:`chute.api.dispersion` and :func:`chute.api.design` a field may
    hold a distribution (``"normal(205 lbf, 15 lbf)"``).

    Attributes
    ----------
    canopy : str  Catalog name [e.g. "Sabre 150"] (``chute canopies``), or ``"custom"`` with
        ``area`` or the drag areas.
    weight : quantity  Total suspended weight [force, or a mass times g0; e.g. "205 lbf"].
    mass : quantity  Total mass [e.g. "93 kg"] (default weight / gravity).
    density : quantity  Air density [e.g. "0.00211 slug/ft^3"] (or ``altitude``).
    altitude : quantity  Altitude MSL for the ICAO standard atmosphere [e.g. "4000 ft"].
    temperature_offset : quantity  ISA temperature deviation [e.g. "10 K"], with ``altitude``.
    v0 : quantity  Speed at the start of slider descent [e.g. "39 m/s"] (or ``v_ff`` and ``t_ep``,
        Eq. 8).
    v_ff : quantity  Free-fall speed at deployment [e.g. "176 ft/s"].
    t_ep : quantity  Early-pressurization time [e.g. "1.18 s"].
    k : number  Spreading-rate constant K of Eq. 6 [-].
    sigma0 : quantity  Drag area before slider descent Sigma0 [e.g. "20 ft^2"].
    sigma_f : quantity  Drag area at the end of slider descent Sigma_f [e.g. "375 ft^2"].
    dsigma0 : quantity  Initial drag-area rate dSigma/dt(0) [e.g. "0 m^2/s"].
    area : quantity  The canopy's planform area S [e.g. "170 ft^2"]: the canopy is resized by the
        paper's size laws (sigma = sqrt(S / S_ref): Sigma0 x sigma^2, K x sigma^3, t_ep x sigma,
        each where not given; Sigma_f = cd_final x S).
    cd_final : number  C_D(t_f), with ``area`` [-] (default 2.5, the paper's 2-3).
    slider_area : quantity  Slider area [e.g. "6 ft^2"]; then Sigma0 = sigma0_factor x slider_area.
    sigma0_factor : number  Sigma0 / slider area [-] (default 6.5, the paper's 5-8).
    gravity : quantity  Local gravity relating weight and mass [e.g. "9.81 m/s^2"] (default g0).
    """

    canopy: str | None = None
    weight: QuantityLike | None = None
    mass: QuantityLike | None = None
    density: QuantityLike | None = None
    altitude: QuantityLike | None = None
    temperature_offset: QuantityLike | None = None
    v0: QuantityLike | None = None
    v_ff: QuantityLike | None = None
    t_ep: QuantityLike | None = None
    k: NumberLike | None = None
    sigma0: QuantityLike | None = None
    sigma_f: QuantityLike | None = None
    dsigma0: QuantityLike | None = None
    area: QuantityLike | None = None
    cd_final: NumberLike | None = None
    slider_area: QuantityLike | None = None
    sigma0_factor: NumberLike | None = None
    gravity: QuantityLike | None = None

    def given(self, *, without: tuple[str, ...] = ()) -> dict[str, Any]:
        """The fields given (not None), by name, less those in ``without``."""
        return {
            f.name: getattr(self, f.name)
            for f in fields(self)
            if getattr(self, f.name) is not None and f.name not in without
        }

    def with_values(self, values: dict[str, Any]) -> Scenario:
        """This scenario with the scenario fields among ``values`` that are not None put in (the
        keywords of an api call over its ``scenario=`` record)."""
        changes = {n: values[n] for n in SCENARIO_FIELDS if values.get(n) is not None}
        return replace(self, **changes) if changes else self

    def resolve(self) -> ResolvedInputs:
        """The scenario in SI with every gap filled and every value's source
        (:func:`resolve_inputs`)."""
        return resolve_inputs(**self.given())

    def to_dict(self) -> dict[str, Any]:
        """The fields given, each as text (``"205 lbf"``; a number as it is)."""
        return {
            n: v if isinstance(v, int | float | str) else str(v) for n, v in self.given().items()
        }


#: the fields of :class:`Scenario`, in order: the scenario keywords of every command
SCENARIO_FIELDS: tuple[str, ...] = tuple(f.name for f in fields(Scenario))


def reference_defaults() -> dict[str, Any]:
    """What each scenario field is when not given, with the default canopy (the paper's Sabre 150
    reference deployment, :mod:`chute.catalog`): text with units, as a user would give them."""
    ref = reference_scenario()
    cat = get_canopy(ref.canopy)
    coeff = catalog_defaults()
    ft2 = 0.3048**2
    return {
        "canopy": ref.canopy,
        "weight": f"{ref.weight / 4.4482216152605:.6g} lbf",
        "density": f"{ref.density / 515.3788183931961:.6g} slug/ft^3",
        "v_ff": f"{ref.v_ff / 0.3048:.6g} ft/s",
        "t_ep": f"{ref.t_ep:.6g} s",
        "k": cat.k,
        "sigma0": f"{ref.sigma0 / ft2:.6g} ft^2",
        "sigma_f": f"{cat.sigma_f_m2 / ft2:.6g} ft^2",
        "dsigma0": "0 m^2/s",
        "area": f"{cat.area_m2 / ft2:.6g} ft^2",
        "cd_final": coeff["cd_final"],
        "sigma0_factor": coeff["sigma0_over_slider_area"],
        "gravity": f"{G0:g} m/s^2",
    }


@dataclass(frozen=True)
class ResolvedInputs:
    """Inputs of one scenario after parsing and defaulting, in SI.

    Attributes
    ----------
    params : IPMParameters  The slider-descent inputs.
    v_ff : float or None  Free-fall speed at deployment [m/s] (None if v0 was given directly).
    t_ep : float or None  Early-pressurization time [s] (None if v0 was given directly).
    label : str  What was simulated: a catalog name (``"Sabre 150"``), or for a canopy given
        by its size ``"custom 170 ft^2 scaled from Sabre 150"`` (never a catalog canopy whose
        values were not used). Formerly ``canopy`` (deprecated alias; the JSON key ``canopy``
        keeps it).
    altitude : float or None  Altitude MSL [m] when density came from the ISA.
    sources : dict  Input name -> where its value came from.
    warnings : tuple of str  Inputs outside their usual range (:mod:`chute.core.envelope`).
    area : float or None  The canopy's planform area S [m^2]: given, the catalog canopy's, or
        Sigma_f / C_D(t_f) for a custom canopy given by its drag areas.
    reference : str  The catalog canopy the values were taken or scaled from.
    scale : float or None  Linear scale factor sqrt(S / S_reference) [-] when the canopy was
        sized by ``area`` (None: catalog values used as they are). Formerly ``sigma``
        (deprecated alias).
    """

    params: IPMParameters
    v_ff: float | None
    t_ep: float | None
    label: str
    altitude: float | None
    sources: dict = field(default_factory=dict, compare=False)
    warnings: tuple[str, ...] = field(default=(), compare=False)
    area: float | None = None
    reference: str = ""
    scale: float | None = None

    canopy = Renamed("label")  # the deprecated name, one release

    sigma = Renamed("scale")  # the deprecated name, one release

    def values(self, *names: str) -> dict[str, Any]:
        """The SI values ``names`` by name, each from this record or, where it has no such
        field (``weight``, ``density``, ``k``, ...), from :attr:`params`: the keywords of the
        records built from a scenario (``Configuration(**inputs.values("weight", ...))``)."""
        return {n: getattr(self if n in _OWN_FIELDS else self.params, n) for n in names}


#: the fields of ResolvedInputs itself (the others are the IPMParameters')
_OWN_FIELDS = frozenset(ResolvedInputs.__dataclass_fields__) | {"canopy", "sigma"}


@dataclass(frozen=True)
class SizeScaling:
    """A canopy given by its size, scaled from a catalog canopy (paper, section Size Scaling).

    Every construction length is multiplied by ``sigma = sqrt(S / S_ref)``: chord, span, line
    length and slider side (so slider area ~ sigma^2). Then Sigma0 ~ sigma^2, Sigma_f = C_D(t_f) S
    ~ sigma^2, t_ep ~ sigma (t_ep is proportional to the chord) and, by Eq. 7 with the slider
    mass held, K ~ sigma^3 (Eq. 14). Held: C_D, F_K, the air, the payload and the slider mass.

    Attributes
    ----------
    reference : str  Catalog canopy scaled from.
    scale : float  Linear scale factor sigma of the paper [-] (``sigma``: deprecated alias; the
        ``sources`` text keeps the paper's "sigma").
    area : float  Planform area S of the new canopy [m^2].
    label : str  What was simulated, e.g. ``"custom 170 ft^2 scaled from Sabre 150"``.
    basis : str  Where S comes from (``"area"`` or ``"Sigma_f / C_D(t_f)"``).
    """

    reference: str
    scale: float
    area: float
    label: str
    basis: str = "area"

    sigma = Renamed("scale")  # the deprecated name, one release

    def source(self, rule: str) -> str:
        """The ``sources`` entry of a value scaled by ``rule`` (e.g. ``"0.0786 x sigma^3"``)."""
        return f"scaled from {self.reference} by sigma = {self.scale:.5g}: {rule}"


#: name of the canopy given by its size or drag areas (``canopy="custom"``)
CUSTOM = "custom"


def _area_label(s_m2: float, given: Any) -> str:
    """``170 ft^2`` or ``15.79 m^2``: the area in the unit family it was given in."""
    if re.search(r"ft|foot|feet|inch|\bin\b|yd|yard", str(given)):
        return f"{s_m2 / 0.3048**2:.4g} ft^2"
    return f"{s_m2:.4g} m^2"


def resolve_inputs(
    canopy: str | None = None,
    weight: Any = None,
    mass: Any = None,
    density: Any = None,
    altitude: Any = None,
    temperature_offset: Any = None,
    v0: Any = None,
    v_ff: Any = None,
    t_ep: Any = None,
    k: Any = None,
    sigma0: Any = None,
    sigma_f: Any = None,
    dsigma0: Any = None,
    area: Any = None,
    cd_final: Any = None,
    slider_area: Any = None,
    sigma0_factor: Any = None,
    gravity: Any = None,
) -> ResolvedInputs:
    """Parse quantities with units, fill the gaps from the catalog, return SI inputs.

    Parameters
    ----------
    canopy : str, optional  Catalog name (default: the reference scenario's Sabre 150), or
        ``"custom"`` with ``area`` or the drag areas (``sigma_f``, optionally ``sigma0``, ``k``):
        the gaps are then scaled from the Sabre 150 (:class:`SizeScaling`).
    weight : quantity, optional  Total weight (force, or mass times G0) [e.g. "205 lbf"].
    mass : quantity, optional  Total mass [e.g. "93 kg"]; default weight / G0.
    density : quantity, optional  Air density [e.g. "0.00211 slug/ft^3"]; or give ``altitude``.
    altitude : quantity, optional  Altitude MSL for the ICAO standard atmosphere [e.g. "4000 ft"].
    temperature_offset : quantity, optional  ISA temperature deviation [e.g. "10 K"], with altitude.
    v0 : quantity, optional  Speed at the start of slider descent; or give v_ff and t_ep (Eq. 8).
    v_ff : quantity, optional  Free-fall speed at deployment [e.g. "176 ft/s"].
    t_ep : quantity, optional  Early-pressurization time [e.g. "1.18 s"].
    k : number, optional  Spreading-rate constant K [-].
    sigma0, sigma_f : quantity, optional  Drag areas before and after slider descent [e.g. "20 ft^2"].
    dsigma0 : quantity, optional  Initial drag-area rate [e.g. "0 m^2/s"] (default 0).
    area : quantity, optional  The canopy's planform area S [e.g. "170 ft^2"]: the canopy (the
        catalog ``canopy``, default the Sabre 150) is resized to it by the paper's size scaling
        (:class:`SizeScaling`): sigma = sqrt(S / S_ref), Sigma0 x sigma^2, K x sigma^3 (Eq. 14),
        t_ep x sigma, each where not given, and Sigma_f = cd_final x S.
    cd_final : number, optional  C_D(t_f) for ``area`` [-] (default 2.5, the paper's 2-3).
    slider_area : quantity, optional  Slider area; then Sigma0 = sigma0_factor x slider_area.
    sigma0_factor : number, optional  Sigma0 / slider area [-] (default 6.5, the paper's 5-8).
    gravity : quantity, optional  Local gravity [e.g. "9.81 m/s^2"] relating weight and mass
        (default standard gravity G0).

    Notes
    -----
    Every value is checked against :mod:`chute.core.envelope`: impossible values raise InputError
    naming the field; unusual ones are listed in ``warnings``.
    """
    ref = reference_scenario()
    sources: dict[str, str] = {}
    warn: list[str] = []
    cat, use_ref, custom = _resolve_canopy(canopy, ref, sources)
    w, m = _resolve_weight_and_mass(weight, mass, gravity, ref, sources, warn)
    rho, alt = _resolve_air(density, altitude, temperature_offset, ref, sources, warn)
    s0, sf, kk, ds0, size = _resolve_canopy_shape(
        cat,
        use_ref,
        custom,
        ref,
        sigma0=sigma0,
        sigma_f=sigma_f,
        k=k,
        dsigma0=dsigma0,
        area=area,
        cd_final=cd_final,
        slider_area=slider_area,
        sigma0_factor=sigma0_factor,
        sources=sources,
        warn=warn,
    )

    for name, value in (("weight", w), ("density", rho), ("sigma0", s0)):
        check_positive(name, value)
    if kk == 0.0 and ds0 == 0.0:
        raise InputError("k", "must be > 0: with K = 0 and dSigma/dt(0) = 0 the canopy never opens")

    v0_si, vff_si, tep_si = _resolve_v0(
        v0, v_ff, t_ep, s0, w, rho, m, ref, sources, warn, size, None if use_ref else cat
    )
    if sf <= s0:
        field_f = "sigma_f" if sigma_f is not None else ("area" if area is not None else "sigma0")
        raise InputError(
            field_f, f"Sigma_f = {sf:.6g} m^2 must be greater than Sigma0 = {s0:.6g} m^2"
        )
    params = IPMParameters(w, rho, v0_si, kk, s0, sf, mass=m, dsigma0=ds0)
    warn += envelope.check_dimensionless(params.r_p, params.z0, sf / s0)
    if size is not None:
        label, s_area, sig = size.label, size.area, size.scale
    else:
        label, s_area, sig = (CUSTOM if custom else cat.name), cat.area_m2, None
    return ResolvedInputs(
        params=params,
        v_ff=vff_si,
        t_ep=tep_si,
        label=label,
        altitude=alt,
        sources=sources,
        warnings=tuple(warn),
        area=s_area,
        reference=cat.name,
        scale=sig,
    )


def _pick(sources: dict[str, str], name: str, given, parse, fallback, fallback_source: str):
    """The parsed ``given`` value, or ``fallback`` when it is None; record the source of either.

    Parameters
    ----------
    sources : dict  Input name -> source, updated with ``name``.
    name : str  Input name.
    given : quantity or None  The caller's value.
    parse : callable  ``given`` -> SI value.
    fallback : float or None  Value [SI] when ``given`` is None.
    fallback_source : str  Where ``fallback`` comes from.
    """
    if given is not None:
        sources[name] = "option"
        return parse(given)
    sources[name] = fallback_source
    return fallback


def _resolve_canopy(canopy, ref, sources: dict[str, str]):
    """Look the canopy up in the catalog (default, and for ``"custom"``: the reference
    scenario's).

    Returns ``(catalog canopy, use_ref, custom)``: ``use_ref`` is True when the reference
    scenario's values (rather than the catalog entry's) fill the gaps; ``custom`` when the
    canopy is given by its size or drag areas.
    """
    if canopy is not None and not isinstance(canopy, str):
        raise InputError("canopy", f"expected a catalog name (a string), got {canopy!r:.60}")
    custom = canopy is not None and canopy.strip().lower() == CUSTOM
    cat = get_canopy(canopy if canopy is not None and not custom else ref.canopy)
    sources["canopy"] = "option" if canopy is not None else "reference scenario"
    use_ref = canopy is None or custom or cat.name == ref.canopy
    return cat, use_ref, custom


def _resolve_weight_and_mass(weight, mass, gravity, ref, sources: dict[str, str], warn: list[str]):
    """Parse gravity, weight and mass, and derive the missing ones from each other.

    Returns
    -------
    w : float  Total weight [N] (given, mass x local gravity, or the reference scenario's).
    m : float or None  Total mass [kg] (given, weight / gravity when gravity is given, else None).
    """
    g_loc = G0
    if gravity is not None:
        g_loc = parse_quantity(gravity, "gravity", "acceleration")
        warn += envelope.check_all({"gravity": (g_loc, "gravity")})
        sources["gravity"] = "option"
    w = _pick(
        sources,
        "weight",
        weight,
        lambda q: parse_weight(q, "weight", g_loc),
        None,
        "reference scenario",
    )
    if w is not None:
        warn += envelope.check_all({"weight": (w, "weight")})
    m = parse_mass(mass, "mass", g_loc) if mass is not None else None
    if m is not None:
        sources["mass"] = "option"
        warn += envelope.check_all({"mass": (m, "mass")})
    if w is None:
        w = m * g_loc if m is not None else ref.weight
        if m is not None:
            sources["weight"] = "mass x G0" if gravity is None else "mass x gravity"
    elif m is not None:
        gw = envelope.check_gravity(w, m, g_loc, "mass", "gravity" if gravity else "")
        warn += [gw] if gw else []
    if m is None and gravity is not None:
        m = w / g_loc
    return w, m


def _resolve_air(density, altitude, temperature_offset, ref, sources: dict[str, str], warn):
    """The air density: given, from the ISA at an altitude, or the reference scenario's.

    Returns
    -------
    rho : float  Air density [kg/m^3].
    alt : float or None  Altitude MSL [m] when the density came from the ISA.
    """
    if density is not None and altitude is not None:
        raise InputError("density", "give density or altitude, not both")
    alt = None
    if density is not None:
        if temperature_offset is not None:
            raise InputError("temperature_offset", "applies to altitude, not to a given density")
        rho = parse_quantity(density, "density", "density")
        warn += envelope.check_all({"density": (rho, "density")})
        sources["density"] = "option"
    elif altitude is not None:
        alt = parse_quantity(altitude, "altitude", "length")
        d_t = 0.0
        if temperature_offset is not None:
            d_t = parse_quantity(temperature_offset, "temperature_offset", "temperature_difference")
        warn += envelope.check_all(
            {"altitude": (alt, "altitude"), "temperature_offset": (d_t, "temperature_offset")}
        )
        try:
            rho = isa_density(alt, d_t)
        except ValueError as exc:
            raise InputError("altitude", str(exc)) from None
        sources["density"] = f"ICAO standard atmosphere at {alt:.6g} m, ISA{d_t:+g} K"
    else:
        if temperature_offset is not None:
            raise InputError("temperature_offset", "needs altitude")
        rho = ref.density
        sources["density"] = "reference scenario"
    return rho, alt


def _resolve_canopy_shape(
    cat,
    use_ref,
    custom,
    ref,
    *,
    sigma0,
    sigma_f,
    k,
    dsigma0,
    area,
    cd_final,
    slider_area,
    sigma0_factor,
    sources: dict[str, str],
    warn: list[str],
):
    """Sigma0, Sigma_f, K and dSigma/dt(0): given, derived from the slider area, scaled to the
    canopy's ``area`` (:class:`SizeScaling`), or filled from the catalog (the reference
    scenario's Sigma0 for its canopy).

    Returns
    -------
    s0 : float  Drag area before slider descent [m^2].
    sf : float  Drag area at the end of slider descent [m^2].
    kk : float  Spreading-rate constant K [-].
    ds0 : float  Initial drag-area rate [m^2/s] (0 unless given).
    size : SizeScaling or None  The size scaling applied (None: catalog values as they are).
    """
    catalog_src = f"catalog {cat.name}"
    s0_default = ref.sigma0 if use_ref else cat.sigma0_m2
    s0_source = "reference scenario" if use_ref else catalog_src
    coeff = catalog_defaults()
    from_slider = _area_from(
        slider_area,
        "slider_area",
        sigma0,
        "sigma0",
        sigma0_factor,
        "sigma0_factor",
        coeff["sigma0_over_slider_area"],
        sigma0_from_slider,
        warn,
    )
    if from_slider is not None:
        s0_default, factor = from_slider[0], from_slider[1]
        s0_source = f"slider area x {factor:g} (Input Parameters: Sigma0 is 5-8 slider areas)"
    sf_default, sf_source = cat.sigma_f_m2, catalog_src
    from_area = _area_from(
        area,
        "area",
        sigma_f,
        "sigma_f",
        cd_final,
        "cd_final",
        coeff["cd_final"],
        sigma_f_from_area,
        warn,
    )
    size = _size_scaling(cat, custom, area, sigma_f, from_area, coeff["cd_final"])
    if size is not None:
        if from_slider is None:
            s0_default = s0_default * size.scale**2
            s0_source = size.source(
                f"{s0_default / size.scale**2 / 0.3048**2:.4g} ft^2 x sigma^2 "
                "(Size Scaling: Sigma0 ~ sigma^2)"
            )
    if from_area is not None:
        sf_default, cd = from_area[0], from_area[1]
        sf_source = f"C_D(t_f) {cd:g} x area (Final Drag Area)"
        if size is not None:
            sf_source = size.source(f"Sigma_f = C_D(t_f) {cd:g} x area ~ sigma^2 (Final Drag Area)")
    k_default, k_source = cat.k, catalog_src
    if size is not None:
        k_default = cat.k * size.scale**3
        k_source = size.source(f"{cat.k:g} x sigma^3 (Eq. 14; Eq. 7 with the slider mass held)")
    s0 = _pick(
        sources,
        "sigma0",
        sigma0,
        lambda q: parse_quantity(q, "sigma0", "area"),
        s0_default,
        s0_source,
    )
    sf = _pick(
        sources,
        "sigma_f",
        sigma_f,
        lambda q: parse_quantity(q, "sigma_f", "area"),
        sf_default,
        sf_source,
    )
    kk = _pick(sources, "k", k, lambda q: parse_dimensionless(q, "k"), k_default, k_source)
    ds0 = 0.0
    if dsigma0 is not None:
        ds0 = parse_quantity(dsigma0, "dsigma0", "area_rate")
        sources["dsigma0"] = "option"
    given = {
        "sigma0": (s0, "slider_area" if slider_area is not None else "sigma0"),
        "sigma_f": (sf, "area" if area is not None else "sigma_f"),
        "k": (kk, "k"),
        "dsigma0": (ds0, "dsigma0"),
    }
    warn += envelope.check_all(given)
    return s0, sf, kk, ds0, size


def _size_scaling(cat, custom, area, sigma_f, from_area, cd_default) -> SizeScaling | None:
    """The size scaling of a canopy given by its planform area (or, for ``canopy="custom"``
    given by its drag areas, by S = Sigma_f / C_D(t_f)); None when the catalog values stand."""
    if from_area is not None:
        s_area, basis = from_area[2], "area"
        label = _area_label(s_area, area)
    elif custom and sigma_f is not None:
        s_area = parse_quantity(sigma_f, "sigma_f", "area") / cd_default
        basis = f"Sigma_f / C_D(t_f) {cd_default:g}"
        label = f"{_area_label(s_area, sigma_f)} (Sigma_f / {cd_default:g})"
    elif custom:
        raise InputError(
            "canopy",
            "custom needs the canopy's size: give area (its planform area S), or its drag "
            "areas (sigma_f, and sigma0 and k as known)",
        )
    else:
        return None
    sigma = (s_area / cat.area_m2) ** 0.5
    return SizeScaling(cat.name, sigma, s_area, f"custom {label} scaled from {cat.name}", basis)


def _resolve_v0(
    v0,
    v_ff,
    t_ep,
    s0,
    w,
    rho,
    m,
    ref,
    sources: dict[str, str],
    warn: list[str],
    size=None,
    cat=None,
):
    """The speed at the start of slider descent: given, or from v_ff and t_ep by Eq. 8.

    Parameters
    ----------
    v0, v_ff, t_ep : quantity or None  The caller's speeds and time.
    s0 : float  Sigma0 [m^2].
    w : float  Total weight [N].
    rho : float  Air density [kg/m^3].
    m : float or None  Total mass [kg] (None: w / G0).
    size : SizeScaling or None  Scales the default t_ep by sigma (t_ep ~ chord).
    cat : Canopy or None  A catalog canopy (not the reference's) whose t_ep, if it has one, is
        the default.

    Returns
    -------
    v0_si : float  Speed at the start of slider descent [m/s].
    vff_si, tep_si : float or None  Free-fall speed [m/s] and early-pressurization time [s]
        (None when v0 was given).
    """
    if v0 is not None:
        if v_ff is not None or t_ep is not None:
            raise InputError("v0", "give v0, or v_ff and t_ep (Eq. 8), not both")
        v0_si = parse_quantity(v0, "v0", "speed")
        warn += envelope.check_all({"v0": (v0_si, "v0")})
        sources["v0"] = "option"
        return v0_si, None, None
    vff_si = _pick(
        sources,
        "v_ff",
        v_ff,
        lambda q: parse_quantity(q, "v_ff", "speed"),
        ref.v_ff,
        "reference scenario",
    )
    tep_default, tep_source = ref.t_ep, "reference scenario"
    if cat is not None and cat.t_ep_s is not None:
        tep_default, tep_source = cat.t_ep_s, f"catalog {cat.name}"
    if size is not None:
        tep_source = size.source(f"{tep_default:.4g} s x sigma (Size Scaling: t_ep ~ chord)")
        tep_default = tep_default * size.scale
    tep_si = _pick(
        sources,
        "t_ep",
        t_ep,
        lambda q: parse_quantity(q, "t_ep", "time"),
        tep_default,
        tep_source,
    )
    warn += envelope.check_all({"v_ff": (vff_si, "v_ff"), "t_ep": (tep_si, "t_ep")})
    v0_si = v0_from_early_pressurization(vff_si, tep_si, s0, w, rho, m)
    sources["v0"] = "Eq. (8) from v_ff and t_ep"
    try:  # a derived v0 out of range is the inputs' doing: say so, do not refuse
        _warn(warn, envelope.check("v0", v0_si, "Eq. 8's v0"))
    except InputError:
        warn.append(
            f"Eq. 8's v0 = {v0_si:.6g} m/s from v_ff, t_ep, Sigma0 and W is beyond "
            f"{envelope.ENVELOPE['v0'].high:g} m/s, where the IPM's incompressible air fails"
        )
    return v0_si, vff_si, tep_si


def _area_from(
    base, base_field, direct, direct_field, coeff, coeff_field, default_coeff, combine, warn
):
    """A drag area derived from another area and a coefficient, e.g. Sigma_f = C_D(t_f) x area.

    Returns ``(value [m^2], coefficient, base [m^2])``, or None when ``base`` is not given. Refuses the
    derived value beside the direct one, and a coefficient without its base area.
    """
    if base is None:
        if coeff is not None:
            raise InputError(coeff_field, f"needs {base_field}")
        return None
    if direct is not None:
        raise InputError(base_field, f"give {direct_field} or {base_field}, not both")
    c = default_coeff
    if coeff is not None:
        c = parse_dimensionless(coeff, coeff_field)
        _warn(warn, envelope.check(coeff_field, c))
    base_si = parse_quantity(base, base_field, "area")
    _warn(warn, envelope.check(base_field, base_si))
    return combine(base_si, c), c, base_si


def _warn(warn: list[str], message: str | None) -> None:
    if message:
        warn.append(message)


@dataclass(frozen=True)
class EarlyPressurization(Result):
    """Eq. 8 for one scenario (:func:`chute.api.v0`).

    Attributes
    ----------
    inputs : ResolvedInputs  What went in, in SI.
    v_t_m_s : float  Terminal speed under Sigma0, sqrt(2 W / (rho Sigma0)) [m/s].
    """

    inputs: ResolvedInputs
    v_t_m_s: float

    @property
    def v0_m_s(self) -> float:
        """Speed at the start of slider descent [m/s] (Eq. 8)."""
        return self.inputs.params.v0

    v0 = Renamed("v0_m_s")  # the deprecated name, one release

    v_t = Renamed("v_t_m_s")  # the deprecated name, one release

    def to_dict(self) -> dict[str, Any]:
        """What ``chute v0 --json`` prints (SI units in the key names)."""
        i, p = self.inputs, self.inputs.params
        return {
            "v0_m_s": p.v0,
            "v_t_m_s": self.v_t_m_s,
            "v_ff_m_s": i.v_ff,
            "t_ep_s": i.t_ep,
            "sigma0_m2": p.sigma0,
            "weight_n": p.weight,
            "mass_kg": p.total_mass,
            "density_kg_m3": p.density,
            "warnings": list(i.warnings),
        }

    def to_frame(self):
        """One row: the scalar keys of :meth:`to_dict` (pandas DataFrame)."""
        import pandas as pd

        return pd.DataFrame([{k: v for k, v in self.to_dict().items() if k != "warnings"}])

    def plot(self, ax=None):
        """v(t) [m/s] through early pressurization under a constant Sigma0 (the closed form
        behind Eq. 8) from v_ff at line stretch to v0 at t_ep, with v_T dashed, on ``ax`` (one
        Axes; a new figure if None). Returns the Axes."""
        import numpy as np

        from chute.core.two_stage import early_pressurization_speed

        i, p = self.inputs, self.inputs.params
        ax = one_axes(ax, figsize=(6.5, 4.0))
        t = np.linspace(0.0, i.t_ep, 200)
        v = early_pressurization_speed(t, i.v_ff, p.sigma0, p.weight, p.density, p.total_mass)
        ax.plot(t, v, color="C0", label="v(t), Eq. 8 (constant Sigma0)")
        ax.axhline(self.v_t_m_s, color="0.5", ls="--", lw=1, label=f"v_T {self.v_t_m_s:.4g} m/s")
        ax.plot([i.t_ep], [p.v0], "ko", label=f"v0 {p.v0:.4g} m/s at t_ep {i.t_ep:.3g} s")
        ax.set_xlabel("time since line stretch [s]")
        ax.set_ylabel("speed [m/s]")
        ax.set_title("early pressurization (Eq. 8)", fontsize="medium")
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize="small")
        return ax


def early_pressurization(**kwargs: Any) -> EarlyPressurization:
    """Resolve v_ff, t_ep, Sigma0, W and the air (keywords of :func:`resolve_inputs`), apply
    Eq. 8 and return v0 with the terminal speed under Sigma0."""
    from chute.core.ipm import terminal_speed

    i = resolve_inputs(**kwargs)
    p = i.params
    return EarlyPressurization(i, terminal_speed(p.weight, p.density, p.sigma0))
