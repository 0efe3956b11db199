"""chute's public names held to docs/glossary.md (issue 29, item 4).

The glossary is parsed (its tables: legacy names, unit suffixes, parameters, JSON keys) and the
code's names are checked against it, both ways for the api keywords:

- every keyword of every ``chute.api`` command (``chute.api.COMMANDS``) and every field of
  :class:`chute.scenario.Scenario` has a row in the Parameters table, and every row there is a
  real keyword;
- every key of the JSON of the cheap commands, computed here, is documented by its base name
  (the key, or the key less its unit suffix) or matched by a data-label rule;
- the vocabulary rules hold over the keywords and those keys: ``sigma*`` only for drag areas,
  no ``hw``, no ``out``, an uncertainty only as ``_sd`` or a listed legacy name.

Each rule is a function returning its offenders, checked on fake offenders as well (the
self-tests at the end), so that a rule that could never fail would show.
"""

from __future__ import annotations

import inspect
import re
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, fields
from pathlib import Path
from typing import Any

import pytest

from chute import api
from chute.scenario import Scenario

ROOT = Path(__file__).resolve().parents[1]
GLOSSARY = ROOT / "docs" / "glossary.md"
FS2 = ROOT / "tests" / "data" / "flysight" / "ssscoring-fs2"

#: a name of the tables: lower case, digits, underscores (a suffix starts with one)
_NAME = re.compile(r"_?[a-z][a-z0-9_]*")
#: what a row says of a drag area (rule 1)
_DRAG_AREA = re.compile(r"drag[ -]area", re.IGNORECASE)
#: name parts that write an uncertainty other than ``_sd`` (rule 2)
_UNCERTAINTY_PARTS = frozenset({"sigma", "stderr", "se", "std", "stdev"})


# --------------------------------------------------------------------------------------------
# the glossary, parsed
# --------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class Glossary:
    """The tables of docs/glossary.md: each documented name -> the text of its row.

    Attributes
    ----------
    legacy : dict  Legacy names (the ``### Legacy names`` table of ``## Vocabulary rules``).
    suffixes : tuple of str  Unit suffixes (``## Unit suffixes``), longest first.
    parameters : dict  The Parameters table (``## Parameters``).
    json : dict  The JSON keys tables (every table under ``## JSON keys``).
    """

    legacy: dict[str, str]
    suffixes: tuple[str, ...]
    parameters: dict[str, str]
    json: dict[str, str]

    @classmethod
    def parse(cls, text: str) -> Glossary:
        """The glossary of a markdown text (the names are the backticked words of a table
        row's first cell; the header row and the separator have none)."""
        tables: dict[str, dict[str, str]] = {"legacy": {}, "suffix": {}, "param": {}, "json": {}}
        h2 = h3 = ""
        for line in text.splitlines():
            if line.startswith("## "):
                h2, h3 = line[3:].strip(), ""
                continue
            if line.startswith("### "):
                h3 = line[4:].strip()
                continue
            if not line.startswith("|"):
                continue
            cells = line.replace("\\|", "\x00").strip().strip("|").split("|")
            names = [n for n in re.findall(r"`([^`]+)`", cells[0]) if _NAME.fullmatch(n)]
            row = " | ".join(cells[1:]).replace("\x00", "|")
            table = (
                "legacy"
                if h2 == "Vocabulary rules" and h3 == "Legacy names"
                else {"Unit suffixes": "suffix", "Parameters": "param", "JSON keys": "json"}.get(h2)
            )
            if table is not None:
                for name in names:
                    tables[table].setdefault(name, row)
        return cls(
            legacy=tables["legacy"],
            suffixes=tuple(sorted(tables["suffix"], key=len, reverse=True)),
            parameters=tables["param"],
            json=tables["json"],
        )

    def documented(self) -> dict[str, str]:
        """Every documented name -> its row (the JSON keys first, then the parameters, then
        the legacy names)."""
        return {**self.legacy, **self.parameters, **self.json}

    def base_name(self, key: str) -> str:
        """``key`` less its unit suffix: the longest suffix of the table it ends with (rule
        10); the key itself when it has none."""
        for suffix in self.suffixes:
            if key.endswith(suffix) and len(key) > len(suffix):
                return key[: -len(suffix)]
        return key

    def entry(self, key: str) -> str | None:
        """The documented name that documents ``key``: the key itself, else its base name;
        None when neither is documented."""
        names = self.documented()
        if key in names:
            return key
        base = self.base_name(key)
        return base if base in names else None


@pytest.fixture(scope="module")
def glossary() -> Glossary:
    return Glossary.parse(GLOSSARY.read_text(encoding="utf-8"))


# --------------------------------------------------------------------------------------------
# the rules: each returns its offenders, each message naming the offender
# --------------------------------------------------------------------------------------------


def is_data_label(key: str, g: Glossary, labels: Iterable[str] = ()) -> bool:
    """A key that is data, not a name (the glossary's "Data labels"): a percentile level
    (``"99.9"``), ``p`` and a level (``p25``), ``p`` and a level before a documented name
    (``p99_a_max_g``), or one of ``labels`` (the catalog's canopy names)."""
    if re.fullmatch(r"p?\d+(\.\d+)?", key) or key in set(labels):
        return True
    m = re.fullmatch(r"p\d+(?:\.\d+)?_(.+)", key)
    return m is not None and g.entry(m[1]) is not None


def undocumented_keys(keys: Iterable[str], g: Glossary, labels: Iterable[str] = ()) -> list[str]:
    """The keys that neither the glossary nor a data-label rule documents."""
    labels = set(labels)
    return sorted(
        f"{k}: no entry for {k!r} or its base name {g.base_name(k)!r} in docs/glossary.md"
        for k in set(keys)
        if g.entry(k) is None and not is_data_label(k, g, labels)
    )


def parameter_table_mismatch(names: Iterable[str], g: Glossary) -> list[str]:
    """The keywords without a row in the Parameters table, and the rows that are no keyword."""
    names = set(names)
    missing = [
        f"{n}: a keyword with no row in the Parameters table" for n in names - set(g.parameters)
    ]
    extra = [f"{n}: a Parameters row that is no api keyword" for n in set(g.parameters) - names]
    return sorted(missing + extra)


def sigma_offenders(names: Iterable[str], g: Glossary) -> list[str]:
    """Rule 1: a name starting with ``sigma`` must be a drag-area entry (its row says "drag
    area") or a listed legacy name."""
    out = []
    for name in set(names):
        if not name.startswith("sigma"):
            continue
        entry = g.entry(name)
        if entry in g.legacy:
            continue
        row = g.documented().get(entry or "", "")
        if not _DRAG_AREA.search(row):
            out.append(f"{name}: starts with 'sigma' but is not a drag area in the glossary")
    return sorted(out)


def uncertainty_offenders(names: Iterable[str], g: Glossary) -> list[str]:
    """Rule 2: an uncertainty is ``_sd`` (at the end of the base name); a name writing one as
    ``_sigma`` (at its end), ``_stderr``, ``_se``, ``_std``, or using ``sd`` anywhere but at
    the end, must be a listed legacy name."""
    out = []
    for name in set(names):
        base = g.base_name(name)
        parts = base.split("_")
        bad = [p for p in parts[1:] if p in _UNCERTAINTY_PARTS - {"sigma"}]
        if len(parts) > 1 and parts[-1] == "sigma":
            bad.append("sigma")
        if "sd" in parts[:-1]:
            bad.append("sd (not at the end)")
        if bad and name not in g.legacy and base not in g.legacy:
            out.append(
                f"{name}: writes an uncertainty as {', '.join(bad)} and is not a legacy name "
                "(use _sd)"
            )
    return sorted(out)


def hw_offenders(names: Iterable[str]) -> list[str]:
    """Rule 8: the half-width of a window is ``half_width``, never ``hw``."""
    return sorted(
        f"{n}: 'hw' in a name (write half_width)" for n in set(names) if "hw" in n.split("_")
    )


def out_offenders(names: Iterable[str]) -> list[str]:
    """Rule 7: an output path is ``output``, never ``out``."""
    return sorted(
        f"{n}: 'out' in a keyword (write output)" for n in set(names) if "out" in n.split("_")
    )


# --------------------------------------------------------------------------------------------
# the names of the code
# --------------------------------------------------------------------------------------------


def api_keywords() -> dict[str, list[str]]:
    """Every keyword of every api command function -> the commands that take it."""
    out: dict[str, list[str]] = {}
    for command, func in api.COMMANDS.items():
        for name in inspect.signature(getattr(api, func)).parameters:
            out.setdefault(name, []).append(command)
    return out


def json_keys(value: Any) -> set[str]:
    """Every key of every object in a JSON value (nested in objects and lists)."""
    keys: set[str] = set()
    stack = [value]
    while stack:
        v = stack.pop()
        if isinstance(v, Mapping):
            keys.update(str(k) for k in v)
            stack.extend(v.values())
        elif isinstance(v, list | tuple):
            stack.extend(v)
    return keys


@pytest.fixture(scope="module")
def cheap_json(tmp_path_factory) -> dict[str, Any]:
    """The JSON (``to_dict()``) of the cheap commands, by command (about 5-8 s in all, most of
    it the FlySight jump)."""
    tmp = tmp_path_factory.mktemp("glossary")
    results = {
        "simulate": api.simulate(),
        "v0": api.v0(
            v_ff="176 ft/s", t_ep="1.18 s", sigma0="20 ft^2", weight="205 lbf", altitude="4000 ft"
        ),
        "canopies": api.canopies(),
        "size-scaling": api.size_scaling(),
        "k-scaling": api.k_scaling(),
        "universal": api.universal(r_p=1e3, z0=1, sigma_ratio=15),
        "compare": api.compare(),
        "synth": api.synth(output=tmp / "ref.csv"),
        "flysight": api.flysight(track=FS2 / "TRACK.CSV", sensor=FS2 / "SENSOR.CSV"),
    }
    return {name: r.to_dict() for name, r in results.items()}


@pytest.fixture(scope="module")
def canopy_names() -> list[str]:
    from chute.catalog import catalog

    return [c.name for c in catalog().canopies]


# --------------------------------------------------------------------------------------------
# the code against the glossary
# --------------------------------------------------------------------------------------------


def test_the_glossary_parses_into_its_tables(glossary):
    # the parser found the tables (a parser that found nothing would pass every check below)
    assert len(glossary.parameters) >= 100
    assert len(glossary.json) >= 300
    assert {"_s", "_m_s", "_m2", "_n", "_kg", "_kg_m3", "_g", "_hz", "_m", "_g_s"} <= set(
        glossary.suffixes
    )
    assert {"k_sigma", "t_ep_sigma", "k_stderr", "first_order_se"} <= set(glossary.legacy)
    assert glossary.base_name("dsigma0_m2_s") == "dsigma0"
    assert glossary.base_name("t_ep_sigma_s") == "t_ep_sigma"
    assert glossary.base_name("a_max_g_measured") == "a_max_g_measured"


def test_every_api_keyword_and_scenario_field_has_a_parameters_row_and_back(glossary):
    names = set(api_keywords()) | {f.name for f in fields(Scenario)}
    offenders = parameter_table_mismatch(names, glossary)
    assert not offenders, "\n".join(offenders)


def test_every_json_key_of_the_cheap_commands_is_documented(glossary, cheap_json, canopy_names):
    offenders = [
        f"chute {command}: {message}"
        for command, value in cheap_json.items()
        for message in undocumented_keys(json_keys(value), glossary, canopy_names)
    ]
    assert not offenders, "\n".join(offenders)


def test_the_vocabulary_rules_hold_over_the_api_keywords(glossary):
    names = set(api_keywords())
    offenders = (
        sigma_offenders(names, glossary)
        + uncertainty_offenders(names, glossary)
        + hw_offenders(names)
        + out_offenders(names)
    )
    assert not offenders, "\n".join(offenders)


def test_the_vocabulary_rules_hold_over_the_json_keys(glossary, cheap_json, canopy_names):
    keys = {k for v in cheap_json.values() for k in json_keys(v)}
    keys = {k for k in keys if not is_data_label(k, glossary, canopy_names)}
    offenders = (
        sigma_offenders(keys, glossary) + uncertainty_offenders(keys, glossary) + hw_offenders(keys)
    )
    assert not offenders, "\n".join(offenders)


# --------------------------------------------------------------------------------------------
# the rules can fail: each fed a fake offender
# --------------------------------------------------------------------------------------------

FAKE_GLOSSARY = """
## Vocabulary rules

### Legacy names

| legacy name (base) | what it is | rule | name by the rules |
|---|---|---|---|
| `k_sigma` | uncertainty of K | 2 | `k_sd` |
| `sigma` | a scale factor | 1 | `scale` |

## Unit suffixes

| suffix | unit | example |
|---|---|---|
| `_s` | second | `t_ep_s` |
| `_m_s` | metre per second | `v0_m_s` |
| `_m2` | square metre | `sigma0_m2` |

## Parameters

| name | meaning | unit / type | commands |
|---|---|---|---|
| `sigma0` | drag area Sigma0 | area | simulate |
| `sigma_scale` | a size factor | - | size-scaling |

## JSON keys

### one command

| key (base name) | meaning | unit |
|---|---|---|
| `t_ep`, `v0` | early-pressurization time; speed at the start of slider descent | s, m/s |
| `a_max_g_model` | the model's \\|f\\| peak | g |
"""


@pytest.fixture()
def fake() -> Glossary:
    return Glossary.parse(FAKE_GLOSSARY)


def test_the_parser_reads_each_table(fake):
    assert fake.legacy.keys() == {"k_sigma", "sigma"}
    assert fake.suffixes == ("_m_s", "_m2", "_s")
    assert fake.parameters.keys() == {"sigma0", "sigma_scale"}
    assert fake.json.keys() == {"t_ep", "v0", "a_max_g_model"}
    assert "|f|" in fake.json["a_max_g_model"]  # an escaped bar stays in its cell
    assert fake.base_name("v0_m_s") == "v0" and fake.base_name("_s") == "_s"


def test_an_undocumented_key_is_named(fake):
    keys = ["t_ep_s", "v0_m_s", "k_sigma", "99.9", "p25", "p99_t_ep_s", "Sabre 150", "mystery_s"]
    assert undocumented_keys(keys, fake, ["Sabre 150"]) == [
        "mystery_s: no entry for 'mystery_s' or its base name 'mystery' in docs/glossary.md"
    ]
    assert undocumented_keys(["p99_mystery"], fake)[0].startswith("p99_mystery:")


def test_a_parameters_row_missing_or_extra_is_named(fake):
    assert parameter_table_mismatch({"sigma0", "k"}, fake) == [
        "k: a keyword with no row in the Parameters table",
        "sigma_scale: a Parameters row that is no api keyword",
    ]
    assert not parameter_table_mismatch({"sigma0", "sigma_scale"}, fake)


def test_a_sigma_that_is_no_drag_area_is_named(fake):
    # sigma0 is a drag area, sigma a listed legacy name: only the size factor offends
    assert sigma_offenders(["sigma0", "sigma0_m2", "sigma", "sigma_scale"], fake) == [
        "sigma_scale: starts with 'sigma' but is not a drag area in the glossary"
    ]
    assert sigma_offenders(["sigma_nowhere_m2"], fake) == [
        "sigma_nowhere_m2: starts with 'sigma' but is not a drag area in the glossary"
    ]


def test_an_uncertainty_not_written_sd_is_named(fake):
    names = ["k_sigma", "k_sd", "t_ep_sd_s", "geometric_sd", "t_ep_sigma_s", "k_stderr", "x_se"]
    names += ["sigma_sd_total_m2", "a_max_sigma_kept_g"]
    assert [m.split(":")[0] for m in uncertainty_offenders(names, fake)] == [
        "k_stderr",
        "sigma_sd_total_m2",
        "t_ep_sigma_s",
        "x_se",
    ]


def test_hw_and_out_are_named():
    assert hw_offenders(["half_width", "hw", "smooth_hw", "shw"]) == [
        "hw: 'hw' in a name (write half_width)",
        "smooth_hw: 'hw' in a name (write half_width)",
    ]
    assert out_offenders(["output", "out", "out_dir", "outside"]) == [
        "out: 'out' in a keyword (write output)",
        "out_dir: 'out' in a keyword (write output)",
    ]
