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
