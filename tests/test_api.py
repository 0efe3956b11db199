"""The signatures of ``chute.api``: what the source declares is what Python, an editor and a type
checker see (issue 29), and the wrapper's errors are InputErrors naming the keyword.

The reference for each signature is the source text itself, read with ``ast`` (independent of
``inspect``, which follows ``functools.wraps``).
"""

from __future__ import annotations

import ast
import inspect
import warnings
from pathlib import Path

import numpy as np
import pint
import pytest

from chute import api
from chute.errors import InputError
from chute.scenario import SCENARIO_FIELDS, Scenario

API_SOURCE = Path(api.__file__).read_text(encoding="utf-8")


def _commands() -> dict[str, ast.FunctionDef]:
    """Every function of api.py decorated with ``@command``, by name, from the source."""
    tree = ast.parse(API_SOURCE)
    found = {}
    for node in tree.body:
        if isinstance(node, ast.FunctionDef) and any(
            (isinstance(d, ast.Call) and getattr(d.func, "id", "") == "command")
            or getattr(d, "id", "") == "command"
            for d in node.decorator_list
        ):
            found[node.name] = node
    return found


COMMAND_FUNCTIONS = sorted(_commands())


def test_every_command_of_the_cli_is_an_api_function_from_the_source():
    assert set(api.COMMANDS.values()) == set(COMMAND_FUNCTIONS)
    assert len(COMMAND_FUNCTIONS) >= 16


@pytest.mark.parametrize("name", COMMAND_FUNCTIONS)
def test_signature_is_the_source_declaration(name, monkeypatch):
    monkeypatch.undo()  # conftest's autouse fixture lowers dispersion's human_n default
    node = _commands()[name]
    sig = inspect.signature(getattr(api, name))
    args = node.args
    assert not args.args and not args.posonlyargs and args.vararg is None
    assert args.kwarg is None, f"{name} takes **{args.kwarg.arg}"
    declared = [a.arg for a in args.kwonlyargs]
    assert list(sig.parameters) == declared
    for arg, default in zip(args.kwonlyargs, args.kw_defaults, strict=True):
        p = sig.parameters[arg.arg]
        assert p.kind is inspect.Parameter.KEYWORD_ONLY
        assert not arg.arg.startswith("_"), f"{name} has the public parameter {arg.arg}"
        assert arg.annotation is not None, f"{name}({arg.arg}) has no type"
        assert p.annotation == ast.unparse(arg.annotation)
        if default is None:
            assert p.default is inspect.Parameter.empty
        else:
            assert p.default == eval(compile(ast.Expression(default), "<source>", "eval"))
    assert node.returns is not None and sig.return_annotation == ast.unparse(node.returns)


SCENARIO_COMMANDS = [
    n for n in COMMAND_FUNCTIONS if "scenario" in inspect.signature(getattr(api, n)).parameters
]


def test_the_scenario_keywords_are_the_scenario_record_s_fields():
    assert api.SCENARIO_KEYWORDS == SCENARIO_FIELDS
    assert set(SCENARIO_COMMANDS) >= {
        "simulate", "compare", "dispersion", "design", "design_map", "scaling_view",
        "size_scaling", "k_scaling", "synth", "fit", "flysight",
    }  # fmt: skip


@pytest.mark.parametrize("name", SCENARIO_COMMANDS)
def test_scenario_keywords_have_one_type_everywhere(name):
    """Each scenario keyword a command takes has the Scenario field's type and default None."""
    record = inspect.signature(Scenario).parameters
    params = inspect.signature(getattr(api, name)).parameters
    shared = [n for n in params if n in record]
    assert shared == [n for n in SCENARIO_FIELDS if n in shared]  # the record's order
    for n in shared:
        assert params[n].annotation == record[n].annotation, (name, n)
        assert params[n].default is None


def test_positional_unknown_and_missing_keywords_are_input_errors():
    with pytest.raises(InputError) as e:
        api.simulate("205 lbf")  # type: ignore[misc]
    assert e.value.field == "model" and "keyword inputs only" in e.value.message
    with pytest.raises(InputError) as e:
        api.simulate(wieght="205 lbf")  # type: ignore[call-arg]
    assert e.value.field == "wieght"
    with pytest.raises(InputError) as e:
        api.v0(v_ff="176 ft/s")  # type: ignore[call-arg]
    assert e.value.field == "t_ep"
    assert "t_ep, sigma0, weight" in e.value.message


def test_a_scenario_record_is_taken_and_keywords_win_over_it():
    base = Scenario(weight="190 lbf", v_ff="50 m/s", canopy="Sabre 120")
    a = api.simulate(scenario=base)
    b = api.simulate(weight="190 lbf", v_ff="50 m/s", canopy="Sabre 120")
    assert a.to_dict() == b.to_dict()
    c = api.simulate(scenario=base, weight="230 lbf")
    assert c.inputs.params.weight == pytest.approx(230 * 4.4482216152605)
    with pytest.raises(InputError) as e:
        api.simulate(scenario={"weight": "190 lbf"})  # type: ignore[arg-type]
    assert e.value.field == "scenario"
    with pytest.raises(InputError) as e:
        api.size_scaling(scenario=Scenario(v0="39 m/s"))
    assert e.value.field == "v0"


def test_size_scaling_says_why_it_takes_no_v0():
    with pytest.raises(InputError) as e:
        api.size_scaling(v0="39 m/s")  # type: ignore[call-arg]
    assert e.value.field == "v0" and "Eq. 8" in e.value.message


def test_deprecated_keywords_warn_and_give_the_same_result():
    with pytest.warns(DeprecationWarning, match="use scale="):
        old = api.size_scaling(sigma="0.9", opening="nominal")  # type: ignore[call-arg]
    new = api.size_scaling(scale="0.9", opening="nominal")
    assert old.to_dict() == new.to_dict()
    with pytest.raises(InputError) as e, warnings.catch_warnings():
        warnings.simplefilter("ignore", DeprecationWarning)
        api.size_scaling(sigma="0.9", scale="0.8")  # type: ignore[call-arg]
    assert e.value.field == "sigma"


@pytest.mark.parametrize(
    "registry", [pint.UnitRegistry(), pint.get_application_registry()], ids=["own", "application"]
)
def test_a_quantity_of_any_pint_registry_is_a_quantity(registry):
    """The README promises strings with units "or pint Quantities": any registry's."""
    q = registry.Quantity
    with_strings = api.simulate(weight="205 lbf", v_ff="176 ft/s", sigma0="20 ft^2").to_dict()
    with_quantities = api.simulate(
        weight=q(205, "lbf"), v_ff=q(176, "ft/s"), sigma0=q(20, "ft**2")
    ).to_dict()
    for key in ("a_max_g", "t_max_s", "v0_m_s"):
        assert with_quantities[key] == pytest.approx(with_strings[key], rel=1e-12)
    assert api.v0(
        v_ff=q(176, "ft/s"), t_ep=q(1.18, "s"), sigma0=q(20, "ft^2"), weight=q(93, "kg"),
        altitude=q(4000, "ft"),
    ).v0_m_s == pytest.approx(api.v0(
        v_ff="176 ft/s", t_ep="1.18 s", sigma0="20 ft^2", weight="93 kg", altitude="4000 ft"
    ).v0_m_s, rel=1e-12)  # fmt: skip
    with pytest.raises(InputError) as e:
        api.simulate(weight=q(3, "m/s"))
    assert e.value.field == "weight"


def test_numpy_scalars_are_numbers():
    ref = api.simulate(k=1).to_dict()
    for value in (np.int64(1), np.float32(1.0), np.float64(1.0)):
        assert api.simulate(k=value).to_dict()["a_max_g"] == ref["a_max_g"]  # type: ignore[arg-type]
    with pytest.raises(InputError) as e:
        api.simulate(k=np.bool_(True))  # type: ignore[arg-type]
    assert e.value.field == "k"


def test_defaults_give_the_values_actually_used():
    d = api.defaults(api.simulate)
    assert d["weight"] == "205 lbf" and d["k"] == 0.0786 and d["v_ff"] == "176 ft/s"
    assert d["model"] == "ipm"
    sim = api.simulate()
    for name in ("weight", "v_ff", "t_ep", "sigma0", "sigma_f", "density"):
        from chute.units import parse_quantity, parse_weight

        dim = {"v_ff": "speed", "t_ep": "time", "sigma0": "area", "sigma_f": "area"}
        dim["density"] = "density"
        value = (
            parse_weight(d[name]) if name == "weight" else parse_quantity(d[name], name, dim[name])
        )
        got = sim.inputs.params.weight if name == "weight" else None
        got = {
            "v_ff": sim.inputs.v_ff, "t_ep": sim.inputs.t_ep, "sigma0": sim.inputs.params.sigma0,
            "sigma_f": sim.inputs.params.sigma_f, "density": sim.inputs.params.density,
        }.get(name, got)  # fmt: skip
        assert value == pytest.approx(got, rel=1e-5), name


def test_every_seeded_command_defaults_to_seed_0():
    for name in COMMAND_FUNCTIONS:
        p = inspect.signature(getattr(api, name)).parameters.get("seed")
        if p is not None and p.default is not None:
            assert p.default == 0, name


def test_the_half_width_default_is_the_flysight_constant():
    """One default (issue 29: the 0.25 s was written in five places): the api's signature shows
    it with its unit, and equals the constant the FlySight pipeline uses."""
    from chute.flysight.types import HALF_WIDTH
    from chute.units import parse_quantity

    default = api.defaults(api.flysight)["half_width"]
    assert parse_quantity(default, "half_width", "time") == HALF_WIDTH


def test_reference_defaults_only_where_the_keyword_is_the_scenario_s():
    """``sweep``'s ``weight`` is a range (default: the sweep's own ranges) and ``v0`` needs a
    density or an altitude: neither defaults to the reference deployment's value."""
    assert api.defaults(api.sweep)["weight"] is None
    assert api.defaults(api.v0)["density"] is None
    assert api.defaults(api.dispersion)["weight"] == "205 lbf"
