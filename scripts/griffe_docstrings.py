"""Griffe extension for the API reference (mkdocs.yml, mkdocstrings ``extensions:``).

chute's docstrings are numpy style, often with an item's description on the item's own line after
two spaces (``v0 : quantity  Free-fall speed [m/s]``, ``BatchResult  Arrays of ...``). The numpy
parser would read that whole line as the type; this extension moves the description to the
indented line below, where the parser expects it, before the docstring is parsed.
"""

from __future__ import annotations

import re

import griffe

SECTIONS = {
    "parameters",
    "other parameters",
    "returns",
    "yields",
    "receives",
    "raises",
    "warns",
    "attributes",
}
NAMED = re.compile(r"^(\*{0,2}[\w.]+(?:, *\*{0,2}[\w.]+)* : \S.*?)  +(\S.*)$")  # name : type  desc
BARE = re.compile(r"^([\w.\[\]|]+)  +(\S.*)$")  # Type  description (Returns, Raises)


def split_items(text: str) -> str:
    """The docstring with ``head  description`` items of its sections split in two lines."""
    lines = text.split("\n")
    out: list[str] = []
    section = None
    for i, line in enumerate(lines):
        below = lines[i + 1] if i + 1 < len(lines) else ""
        if below.strip() and set(below.strip()) == {"-"} and line.strip():
            section = line.strip().lower()
        m = None
        if section in SECTIONS and line and not line[0].isspace():
            m = NAMED.match(line) or BARE.match(line)
        if m:
            out += [m[1], "    " + m[2]]
        else:
            out.append(line)
    return "\n".join(out)


class SplitItemLines(griffe.Extension):
    def on_instance(self, *, node, obj, agent, **kwargs) -> None:
        if obj.docstring is not None:
            obj.docstring.value = split_items(obj.docstring.value)


class RuntimeSignatures(griffe.Extension):
    """The ``chute.api`` commands that take a shared keyword group as ``**scenario`` (see
    :func:`chute.api.command`) are shown with the signature they publish (``__signature__``, what
    ``help()`` shows), which names each keyword of the group, instead of the one in the source."""

    def on_function_instance(self, *, func: griffe.Function, **kwargs) -> None:
        if not any(p.kind is griffe.ParameterKind.var_keyword for p in func.parameters):
            return
        if not any(str(d.value).startswith("command(") for d in func.decorators):
            return
        try:
            sig = griffe.dynamic_import(func.path).__signature__
        except (ImportError, AttributeError):
            return
        static = {p.name: p for p in func.parameters}
        params = []
        for p in sig.parameters.values():
            if p.name in static:
                params.append(static[p.name])
                continue
            params.append(
                griffe.Parameter(
                    p.name,
                    annotation=p.annotation,
                    kind=griffe.ParameterKind(p.kind.description),
                    default=repr(p.default),
                )
            )
        func.parameters = griffe.Parameters(*params)
