"""Declared parameters: one :class:`Param` per tunable, one validator for all of them.

Planners declare ``PARAMS: ClassVar[tuple[Param, ...]]`` and problems declare their keys the same
way; :func:`check` is the only place that validates a value against its declaration (type, range,
choices, unknown names with a did-you-mean), and :func:`describe` is the only schema a listing
(``armplan planners --json``) prints. Validated values are stored in a :class:`FrozenParams`, a
read-only ``dict``: ``planner.params["population"] = 1`` raises; ``planner.with_params(population=1)``
returns a validated copy.

Types (``Param.type``) and what each accepts:

========  ==================================================================================
``int``   a Python or numpy integer; never a ``bool`` (``True`` is not a population size)
``float`` any finite real number (ints included, stored as ``float``); never a ``bool``
``number`` an int or a finite float, stored as given (keywords of libraries that convert themselves)
``bool``  ``True`` / ``False`` (Python or numpy); never ``0`` / ``1``
``str``   a string (usually with ``choices``)
``any``   anything (parameters of external libraries that validate their own arguments)
========  ==================================================================================

A parameter whose default is ``None`` also accepts ``None`` (the doc says what ``None`` means).
Ranges are closed unless ``open`` says otherwise; a ``None`` end is unbounded.
"""
from __future__ import annotations

import math
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ._validate import short
from .errors import InputError, InvalidChoiceError, UnknownNameError, did_you_mean

TYPES = ("int", "float", "number", "bool", "str", "any")


@dataclass(frozen=True)
class Param:
    """One declared parameter.

    Parameters
    ----------
    name : the keyword it is given by
    default : its value when not given (``None`` makes ``None`` a valid value)
    type : one of :data:`TYPES`
    doc : one line: what it does, its unit, what ``None`` means
    range : ``(lo, hi)`` for numbers; ``None`` for an unbounded end
    open : ``(lo_open, hi_open)``: which ends of ``range`` are excluded
    choices : the valid values (for ``str`` parameters, usually)
    nullable : accept ``None``; defaults to ``default is None``
    """

    name: str
    default: Any
    type: str
    doc: str
    range: tuple[float | None, float | None] | None = None
    open: tuple[bool, bool] = (False, False)
    choices: tuple[Any, ...] | None = None
    nullable: bool | None = None

    def __post_init__(self) -> None:
        if self.type not in TYPES:
            raise ValueError(f"Param {self.name}: type must be one of {TYPES}, got {self.type!r}")
        if self.nullable is None:
            object.__setattr__(self, "nullable", self.default is None)
        if self.choices is not None:
            object.__setattr__(self, "choices", tuple(self.choices))
        if self.range is not None and self.type not in ("int", "float", "number"):
            raise ValueError(f"Param {self.name}: a range needs a numeric type")
        if self.default is not None or not self.nullable:
            self.validate(self.default)  # a declaration whose default is invalid is a bug

    # -- validation ------------------------------------------------------------------------------
    def expected(self) -> str:
        """What a valid value is, as the message says it: ``an integer >= 2 or null``."""
        if self.choices is not None:
            s = "one of " + ", ".join(str(c) for c in self.choices)
        else:
            s = {"int": "an integer", "float": "a finite number", "number": "a finite number",
                 "bool": "true or false",
                 "str": "a string", "any": "a value"}[self.type]
            if self.range is not None:
                s += " " + self.interval_text()
        return s + (" or null" if self.nullable else "")

    def interval_text(self) -> str:
        """The range as text: ``>= 2``, ``> 0``, ``in (0, 4]``."""
        if self.range is None:
            return ""
        (lo, hi), (lo_open, hi_open) = self.range, self.open
        if lo is not None and hi is not None:
            return f"in {'(' if lo_open else '['}{lo:g}, {hi:g}{')' if hi_open else ']'}"
        if lo is not None:
            return f"{'>' if lo_open else '>='} {lo:g}"
        if hi is not None:
            return f"{'<' if hi_open else '<='} {hi:g}"
        return ""

    def _fail(self, value: Any, label: str | None) -> InputError:
        try:
            got = short(value)
        except ValueError:  # an int past Python's digit limit cannot even be printed
            got = "an integer too large to print"
        if self.choices is not None:
            hint = did_you_mean(str(value), [str(c) for c in self.choices]) if isinstance(value, str) else ""
            return InvalidChoiceError(f"{label or self.name}: must be {self.expected()}, got {got}{hint}")
        return InputError(f"{label or self.name}: must be {self.expected()}, got {got}")

    def validate(self, value: Any, label: str | None = None) -> Any:
        """The value, normalised (``int``, ``float``, ``bool``), or raise naming ``label`` (the name).

        Raises
        ------
        InputError
            wrong type or out of range; :class:`~armplan.errors.InvalidChoiceError` (an
            ``InputError`` and an ``UnknownNameError``) for a value not among ``choices``.
        """
        given = value
        if value is None:
            if self.nullable:
                return None
            raise self._fail(given, label)
        t = self.type
        if t == "bool":
            if not isinstance(value, (bool, np.bool_)):
                raise self._fail(given, label)
            value = bool(value)
        elif t == "int":
            if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, np.integer)):
                raise self._fail(given, label)
            value = int(value)
        elif t in ("float", "number"):
            if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, float, np.integer, np.floating)):
                raise self._fail(given, label)
            try:
                f = float(value)
            except OverflowError:  # an int of thousands of digits
                raise self._fail(given, label) from None
            if not math.isfinite(f):
                raise self._fail(given, label)
            if t == "float":
                value = f
        elif t == "str" and not isinstance(value, str):
            raise self._fail(given, label)
        if self.choices is not None:
            if value not in self.choices:
                raise self._fail(given, label)
        if self.range is not None and not self._in_range(value):
            raise self._fail(given, label)
        return value

    def _in_range(self, v: float) -> bool:
        (lo, hi), (lo_open, hi_open) = self.range, self.open  # type: ignore[misc]
        if lo is not None and (v < lo or (lo_open and v == lo)):
            return False
        if hi is not None and (v > hi or (hi_open and v == hi)):
            return False
        return True

    # -- schema ----------------------------------------------------------------------------------
    def describe(self) -> dict[str, Any]:
        """``{"default", "type", "range": [lo, hi] | "choices": [...], "doc", ...}`` (JSON-ready)."""
        d: dict[str, Any] = {"default": self.default, "type": self.type}
        if self.range is not None:
            d["range"] = [self.range[0], self.range[1]]
            d["interval"] = self.interval_text()
        if self.choices is not None:
            d["choices"] = list(self.choices)
        d["nullable"] = bool(self.nullable)
        d["doc"] = self.doc
        return d

    @classmethod
    def infer(cls, name: str, default: Any, doc: str = "") -> "Param":
        """A declaration from a default alone (for external libraries' keywords): the type of the
        default, no range; the library checks its own values."""
        if isinstance(default, (bool, np.bool_)):
            t = "bool"
        elif isinstance(default, (int, np.integer)):
            t = "int"
        elif isinstance(default, (float, np.floating)) and math.isfinite(default):
            t = "float"
        elif isinstance(default, str):
            t = "str"
        else:
            t = "any"
        # an int default of a library parameter may well take floats too: do not be stricter
        return cls(name, default, "number" if t in ("int", "float") else t, doc or "(undocumented)",
                   nullable=default is None or t == "any")


class FrozenParams(dict):
    """A read-only ``dict`` of validated parameter values (JSON-serialisable, picklable).

    Every mutating method raises ``TypeError``; use ``with_params(...)`` on the owner for a copy
    with other values.
    """

    def _readonly(self, *args: Any, **kw: Any) -> None:
        raise TypeError("params are read-only; use .with_params(name=value) for a validated copy")

    __setitem__ = __delitem__ = _readonly  # type: ignore[assignment]
    clear = pop = popitem = setdefault = update = __ior__ = _readonly  # type: ignore[assignment]

    def __reduce__(self) -> tuple:  # pickle through the constructor (the default calls __setitem__)
        return (type(self), (dict(self),))

    def __copy__(self) -> "FrozenParams":
        return self

    def __deepcopy__(self, memo: dict) -> "FrozenParams":
        return self


# ------------------------------------------------------------------------------------------------
# sets of declarations


def extend(base: Iterable[Param], *more: Param, drop: Iterable[str] = ()) -> tuple[Param, ...]:
    """``base`` with ``more`` added; a declaration in ``more`` replaces the one of the same name
    in place (a subclass changing a default or a range); names in ``drop`` are removed."""
    out = [p for p in base if p.name not in set(drop)]
    index = {p.name: i for i, p in enumerate(out)}
    for p in more:
        if p.name in index:
            out[index[p.name]] = p
        else:
            index[p.name] = len(out)
            out.append(p)
    return tuple(out)


def by_name(decls: Iterable[Param]) -> dict[str, Param]:
    """``{name: Param}``; raises ``ValueError`` on a name declared twice."""
    out: dict[str, Param] = {}
    for p in decls:
        if p.name in out:
            raise ValueError(f"parameter '{p.name}' declared twice")
        out[p.name] = p
    return out


def defaults(decls: Iterable[Param]) -> dict[str, Any]:
    """``{name: default}`` in declaration order."""
    return {p.name: p.default for p in decls}


def unknown_name(owner: str, key: str, valid: Iterable[str], kind: str = "parameter") -> UnknownNameError:
    """The error for a key no declaration has, with a did-you-mean and the valid names."""
    valid = sorted(valid)
    return UnknownNameError(f"{owner}: unknown {kind} '{key}'{did_you_mean(key, valid)}; "
                            f"valid: {', '.join(valid)}")


def check(decls: Iterable[Param], values: Mapping[str, Any], owner: str) -> FrozenParams:
    """Validate ``values`` against ``decls``; the defaults filled in, in declaration order.

    ``owner`` names whose parameters these are in the unknown-name message
    (``planner 'ccavoa': unknown parameter 'populaton' (did you mean 'population'?); valid: ...``).
    Value errors name the parameter alone (``population: must be an integer >= 2, got 1``).
    """
    table = by_name(decls)
    for k in values:
        if k not in table:
            raise unknown_name(owner, str(k), table)
    return FrozenParams({n: p.validate(values[n]) if n in values else p.default for n, p in table.items()})


def describe(decls: Iterable[Param]) -> dict[str, dict[str, Any]]:
    """``{name: Param.describe()}`` in declaration order."""
    return {p.name: p.describe() for p in decls}


__all__ = ["Param", "FrozenParams", "TYPES", "check", "defaults", "describe", "extend", "by_name",
           "unknown_name"]
