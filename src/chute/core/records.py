"""The JSON-ready form of result records (their ``to_dict()``), one rule for all of them.

A result is a frozen dataclass whose scalar fields are its JSON keys (SI units in the names) and
whose arrays are left out of its repr (``field(repr=False)``); :func:`json_fields` turns the
fields named, or all those in the repr, into a dict: tuples and lists as lists, nested records
as their ``to_dict()``. A record whose JSON is all of those fields inherits its ``to_dict()``
from :class:`JsonRecord`. :func:`frozen_record` declares such a dataclass, its arrays out of the
repr without a ``field(repr=False)`` on each.
"""

from __future__ import annotations

import functools
import warnings
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field, fields, replace
from typing import Any, ParamSpec, TypeVar, dataclass_transform, get_args

_T = TypeVar("_T")
_P = ParamSpec("_P")


def json_value(value: Any) -> Any:
    """``value`` ready for JSON: a tuple or list as a list (each item so), a record as its
    ``to_dict()``, anything else as it is."""
    if isinstance(value, tuple | list):
        return [json_value(v) for v in value]
    to_dict = getattr(value, "to_dict", None)
    return to_dict() if callable(to_dict) else value


def json_fields(record: Any, *names: str) -> dict[str, Any]:
    """``{name: json_value(record.name)}`` for the fields ``names`` of a dataclass record, in
    that order (default: every field shown in its repr, in declaration order)."""
    if not names:
        names = tuple(f.name for f in fields(record) if f.repr)
    return {name: json_value(getattr(record, name)) for name in names}


def unit_twin(name: str, unit: str, what: str = "") -> Any:
    """A read-only property returning the field ``name``: its twin with the unit in the name
    (the attribute of the same name as the JSON key), e.g. ``t_max_s = unit_twin("t_max", "s")``.
    ``what`` opens its docstring (default: the field's name)."""
    doc = (
        f"{what} [{unit}] (:attr:`{name}`, its unit in the name)."
        if what
        else f"``{name}`` [{unit}]."
    )
    return property(lambda self: getattr(self, name), doc=doc)


def with_legacy_keys(d: dict[str, Any], legacy: dict[str, str]) -> dict[str, Any]:
    """``d`` (a record's JSON) with the legacy key ``legacy[key]`` of each suffixed ``key`` just
    before it, of the same value: the JSON keeps the old key beside its renamed twin."""
    out: dict[str, Any] = {}
    for key, value in d.items():
        if key in legacy:
            out[legacy[key]] = value
        out[key] = value
    return out


class JsonRecord:
    """Mixin of a result dataclass whose ``to_dict()`` is :func:`json_fields` of all its fields
    in the repr."""

    def to_dict(self) -> dict:
        """JSON-ready: every field in the repr, in declaration order (:func:`json_fields`)."""
        return json_fields(self)


def legacy_keywords(
    param: str,
    record: Callable[[], Any],
    renamed: Mapping[str, str],
    read: Mapping[str, Callable[[Any], Any]] | None = None,
) -> Callable[[Callable[_P, _T]], Callable[_P, _T]]:
    """A decorator: the function, which takes the record ``param`` (a keyword), accepts for one
    release the keywords that record replaced, with a :class:`DeprecationWarning` at its caller.

    ``renamed``: each old keyword -> the record's field it sets; ``read``: an old keyword ->
    how its value becomes the field's (default: as it is). The old keywords are applied over
    the record given, or ``record()`` (its defaults). The signature shown is the function's.
    """
    convert = dict(read or {})

    def decorate(func: Callable[_P, _T]) -> Callable[_P, _T]:
        @functools.wraps(func)
        def wrapper(*args: _P.args, **kwargs: _P.kwargs) -> _T:
            old = {k: kwargs.pop(k) for k in renamed if k in kwargs}
            if old:
                warnings.warn(
                    f"{func.__qualname__}: the keywords {', '.join(sorted(old))} are "
                    f"deprecated; pass {param}={getattr(record, '__name__', 'the record')}(...)",
                    DeprecationWarning,
                    stacklevel=2,
                )
                base: Any = kwargs.get(param)
                base = record() if base is None else base
                new = {renamed[k]: convert.get(k, _same)(v) for k, v in old.items()}
                kwargs[param] = replace(base, **new)
            return func(*args, **kwargs)

        return wrapper

    return decorate


def _same(value: Any) -> Any:
    return value


#: How an array field is annotated (the text of the annotation, or the class's name).
ARRAY_ANNOTATIONS = ("np.ndarray", "numpy.ndarray", "ndarray")


def _is_array(annotation: Any) -> bool:
    """Whether ``annotation`` (its text, or the type) is an array, or an array or None."""
    if isinstance(annotation, str):
        return annotation.removesuffix(" | None") in ARRAY_ANNOTATIONS
    named = [a for a in get_args(annotation) if a is not type(None)] or [annotation]
    return len(named) == 1 and getattr(named[0], "__name__", "") in ARRAY_ANNOTATIONS


@dataclass_transform(frozen_default=True, field_specifiers=(field,))
def frozen_record(cls: type[_T]) -> type[_T]:
    """``@dataclass(frozen=True)`` whose arrays are left out of the repr, and so of the JSON
    (:func:`json_fields`, ``to_dict``): a field annotated ``np.ndarray`` (or ``np.ndarray |
    None``) with nothing assigned to it is declared ``field(repr=False)`` here, the rule
    written once instead of on each array. A field given its own ``field(...)`` keeps it."""
    for name, annotation in cls.__dict__.get("__annotations__", {}).items():
        if name not in cls.__dict__ and _is_array(annotation):
            setattr(cls, name, field(repr=False))
    return dataclass(frozen=True)(cls)
