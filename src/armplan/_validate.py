"""Field validation shared by the file loaders (worlds, robot models).

Every check raises the loader's own error class with a one-line message that names the field and
the problem, ``<where>: <problem>, got <value>``.

Parsing is bounded, so that no file, however malformed or hostile, costs more than its size in
time and memory or escapes as a non-armplan exception (see docs/world-format.md, "Limits"):

* files larger than :data:`MAX_FILE_BYTES` are refused before they are read;
* nesting deeper than :data:`MAX_DEPTH` is refused (deeper JSON would hit Python's recursion
  limit in the parser, and no armplan file needs more than a handful of levels);
* integers with more than :data:`MAX_INT_DIGITS` digits are kept as :class:`HugeInt` markers that
  every number check rejects by field (Python refuses to convert more than 4,300 digits at all);
* a key given twice in one object is an error naming it (JSON parsers silently keep the last one);
* YAML aliases (``*name``) are refused: they are how a few hundred bytes expand to gigabytes (the
  "billion laughs"), and a world file has no use for them;
* values quoted in messages are summarised, never serialised whole (:func:`short`).
"""
from __future__ import annotations

import json
import math
import re
from typing import Any

import numpy as np

from .errors import ArmplanError, InputError, did_you_mean, one_line

MAX_FILE_BYTES = 64 * 2**20
"""Largest input file the loaders read (64 MiB; the bundled worlds are a few kB)."""

MAX_DEPTH = 64
"""Deepest nesting of lists and objects a file may have."""

MAX_INT_DIGITS = 300
"""Longest integer literal kept as a number (1e300 is far beyond any coordinate limit)."""


class HugeInt:
    """Stands for an integer literal too long to be a sensible number; reported by field."""

    __slots__ = ("digits",)

    def __init__(self, text: str) -> None:
        self.digits = len(text.lstrip("+-"))

    def __repr__(self) -> str:
        return f"<an integer of {self.digits} digits>"


_SURROGATE = re.compile("[\ud800-\udfff]")


def _brief(v: Any, depth: int = 0) -> str:
    # bounded in work: at most a few items per level and two levels, whatever the value's size
    if v is None or isinstance(v, bool):
        return json.dumps(v)
    if isinstance(v, int):
        if v.bit_length() > 200:
            return f"<an integer of about {int(v.bit_length() * 0.30103) + 1} digits>"
        return str(v)
    if isinstance(v, float):
        return json.dumps(v) if math.isfinite(v) else repr(v)
    if isinstance(v, str):
        return json.dumps(v[:80] + ("..." if len(v) > 80 else ""), ensure_ascii=False)
    if isinstance(v, (list, tuple)):
        if depth >= 2:
            return "[...]" if v else "[]"
        items = [_brief(x, depth + 1) for x in v[:4]]
        return "[" + ", ".join(items + (["..."] if len(v) > 4 else [])) + "]"
    if isinstance(v, dict):
        if depth >= 2:
            return "{...}" if v else "{}"
        items = [f"{_brief(str(k))}: {_brief(x, depth + 1)}" for k, x in list(v.items())[:3]]
        return "{" + ", ".join(items + (["..."] if len(v) > 3 else [])) + "}"
    if isinstance(v, HugeInt):
        return repr(v)
    return f"<{type(v).__name__}>"


def short(v: Any) -> str:
    """A value as it appears in a message: JSON-like, one line, cut to 60 characters.

    Bounded: a huge or deeply nested value costs no more than a small one.
    """
    s = one_line(_brief(v))
    return s if len(s) <= 60 else s[:57] + "..."


def fail(err: type[ArmplanError], where: str, problem: str, got: Any = None, show_got: bool = True) -> ArmplanError:
    return err(f"{where}: {problem}" + (f", got {short(got)}" if show_got else ""))


def number(err: type[ArmplanError], v: Any, where: str, positive: bool = False, nonneg: bool = False,
           limit: float | None = None) -> float:
    """A finite number (``bool`` is not one); optionally ``> 0``, ``>= 0``, or ``|v| <= limit``."""
    ok = isinstance(v, (int, float)) and not isinstance(v, bool)
    if ok:
        try:
            f = float(v)
        except OverflowError:  # an int beyond the float range
            ok = False
        else:
            ok = math.isfinite(f)
    if not ok or (positive and f <= 0) or (nonneg and f < 0):
        raise fail(err, where, "must be a finite number" + (" > 0" if positive else " >= 0" if nonneg else ""), v)
    if limit is not None and abs(f) > limit:
        raise fail(err, where, f"must be at most {limit:g} in magnitude", v)
    return f


def string(err: type[ArmplanError], v: Any, where: str, single_line: bool = False) -> str:
    """A string of valid Unicode (no lone surrogates); ``single_line``: no control characters."""
    if not isinstance(v, str):
        raise fail(err, where, "must be a string", v)
    m = _SURROGATE.search(v)
    if m:
        raise fail(err, where, f"is not valid Unicode (lone surrogate \\u{ord(m.group()):04x} at "
                               f"character {m.start()})", v)
    if single_line:
        bad = next((c for c in v if ord(c) < 0x20 or ord(c) == 0x7f or c in "\u0085\u2028\u2029"), None)
        if bad is not None:
            raise fail(err, where, f"must be one line without control characters (found {one_line(bad)})", v)
    return v


def keys(err: type[ArmplanError], obj: dict, where: str, required: tuple, optional: tuple = ()) -> None:
    """Required keys present; no unknown keys except ``x-`` extensions (with a did-you-mean)."""
    for k in required:
        if k not in obj:
            raise err(f"{where}.{k}: missing required key")
    allowed = set(required) | set(optional)
    for k in obj:
        if k not in allowed and not str(k).startswith("x-"):
            raise err(f"{where}.{one_line(str(k), 60)}: unknown key{did_you_mean(str(k), allowed)}; "
                      f"allowed: {', '.join(sorted(allowed))} (or an 'x-' extension)")


# ----------------------------------------------------------------------------------------------
# parsing


def read_text(err: type[ArmplanError], path: Any, label: str) -> str:
    """The UTF-8 text of a file, refusing files over :data:`MAX_FILE_BYTES` before reading them."""
    from pathlib import Path

    p = Path(path)
    try:
        size = p.stat().st_size
        if size > MAX_FILE_BYTES:
            raise err(f"{label}: file is {size / 2**20:.0f} MiB, larger than the {MAX_FILE_BYTES // 2**20} MiB limit")
        return p.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise err(f"{label}: file not found") from None
    except UnicodeDecodeError as e:
        raise err(f"{label}: cannot read file (not UTF-8 text: byte {e.start}, {e.reason})") from None
    except OSError as e:
        raise err(f"{label}: cannot read file ({e.__class__.__name__}: {e.strerror or e})") from None
    except ValueError as e:  # a NUL byte in the name
        raise err(f"{label}: not a usable file name ({e})") from None


class _Constant(Exception):
    pass


def _reject_constant(name: str) -> float:
    # Python's json accepts NaN/Infinity, which JSON does not: report them instead
    raise _Constant(name)


class _DupDict(dict):
    """A parsed object in which a key appeared twice (``dup``); found and reported by the tree check."""

    dup: Any = None


def _pairs(pairs: list) -> dict:
    d = dict(pairs)
    if len(d) != len(pairs):
        seen: set = set()
        dup = next(k for k, _ in pairs if k in seen or seen.add(k))  # type: ignore[func-returns-value]
        d = _DupDict(d)
        d.dup = dup
    return d


def _int(text: str) -> int | HugeInt:
    return HugeInt(text) if len(text) > MAX_INT_DIGITS else int(text)


def _field_path(chain: tuple | None, root: str) -> str:
    parts = []
    while chain is not None:
        chain, key = chain
        parts.append(f"[{key}]" if isinstance(key, int) else f".{one_line(str(key), 60)}")
    parts.reverse()
    if len(parts) > 8:  # a deep path: its head, its length and its tail
        parts = parts[:4] + [f"...({len(parts) - 6} more levels)..."] + parts[-2:]
    return root + "".join(parts) if root else ("".join(parts).lstrip(".") or "top level")


#: value types of a parsed file that hold nothing nested (exact types: a dict or list subclass is walked)
_LEAF_TYPES = frozenset({int, float, str, bool, type(None), HugeInt})


def check_tree(err: type[ArmplanError], data: Any, root: str = "", label: str = "") -> None:
    """Refuse nesting deeper than :data:`MAX_DEPTH` and duplicated keys, naming the field.

    Iterative (no recursion), one pass over the parsed value.
    """
    pre = "" if root else (f"{label}: " if label else "")
    stack: list[tuple[Any, tuple | None, int]] = [(data, None, 0)]
    while stack:
        v, chain, depth = stack.pop()
        if isinstance(v, dict):
            values = v.values()
            if isinstance(v, _DupDict):
                raise err(f"{pre}{_field_path((chain, v.dup), root)}: duplicate key "
                          "(each key may appear only once in an object)")
        elif isinstance(v, list):
            values = v
        else:
            continue
        if depth >= MAX_DEPTH:
            raise err(f"{pre}{_field_path(chain, root)}: nested more than {MAX_DEPTH} levels deep")
        # only containers can fail; a list of numbers (most of a big file) is passed over in one C-level scan
        if set(map(type, values)) <= _LEAF_TYPES:
            continue
        items = v.items() if isinstance(v, dict) else enumerate(v)
        stack.extend((x, (chain, k), depth + 1) for k, x in items if type(x) not in _LEAF_TYPES)


_NOT_STRUCTURE = bytes(c for c in range(256) if chr(c) not in '[]{}"')


def json_nesting(text: str) -> int:
    """Deepest nesting of lists and objects in **valid** JSON text (0 for a bare scalar).

    A few C-level passes instead of a walk over every parsed value (10,000 boxes: 5 ms vs 23 ms): escaped
    backslashes, then escaped quotes are dropped (left to right, as JSON reads them), everything but
    brackets and quotes is deleted, and what lies between quotes (string contents) goes; the rest is
    the bracket sequence, whose running depth is the nesting.
    """
    b = text.encode("utf-8", "surrogatepass").replace(b"\\\\", b"").replace(b'\\"', b"")
    b = b.translate(None, _NOT_STRUCTURE)
    b = b"".join(b.split(b'"')[::2])
    if not b:
        return 0
    a = np.frombuffer(b, np.uint8)
    return int(np.cumsum(np.where((a == ord("[")) | (a == ord("{")), 1, -1)).max())


def loads_json(err: type[ArmplanError], text: str, label: str, root: str = "") -> Any:
    """Parse strict JSON (no NaN/Infinity, no duplicate keys, bounded depth and integer size).

    Errors name ``label`` and the position, or the field (``root`` starts its path, e.g. ``world``).
    """
    dups: list = []

    def pairs(p: list) -> dict:
        d = _pairs(p)
        if type(d) is _DupDict:
            dups.append(d)
        return d

    try:
        data = json.loads(text, parse_constant=_reject_constant, parse_int=_int, object_pairs_hook=pairs)
    except json.JSONDecodeError as e:
        raise err(f"{label}: not valid JSON ({e.msg} at line {e.lineno} column {e.colno})") from None
    except _Constant as e:
        raise err(f"{label}: not valid JSON ({e} is not a JSON number)") from None
    except RecursionError:
        raise err(f"{label}: nested more than {MAX_DEPTH} levels deep") from None
    except ValueError as e:  # e.g. a float literal Python cannot convert
        raise err(f"{label}: not valid JSON ({one_line(str(e), 120)})") from None
    if dups or json_nesting(text) > MAX_DEPTH:  # only then can the walk fail; it names the field
        check_tree(err, data, root, label)
    return data


def loads_yaml(err: type[ArmplanError], text: str, label: str, root: str = "", fast: bool = False) -> Any:
    """Parse YAML with JSON's data model: no aliases, no duplicate keys, bounded depth and integers.

    ``fast``: compose with libyaml (PyYAML's C parser, about 100x faster on MoveIt scenes) when it is
    there. libyaml composes recursively in C, so its input is first screened in one flat pass over the
    parser's events (iterative, bounded memory): aliases and nesting deeper than :data:`MAX_DEPTH` are
    refused there, with their line, before anything is composed.
    """
    try:
        import yaml
    except ImportError:
        raise err(f"{label}: reading YAML needs PyYAML (pip install pyyaml)") from None
    if fast and getattr(yaml, "__with_libyaml__", False):
        return _loads_yaml_c(yaml, err, text, label, root)
    loader = _yaml_loader(yaml)(text)
    try:
        data = loader.get_single_data()
    except RecursionError:
        raise err(f"{label}: nested more than {MAX_DEPTH} levels deep") from None
    except (yaml.YAMLError, ValueError, TypeError, OverflowError) as e:  # OverflowError etc.: a scalar PyYAML cannot convert
        raise _yaml_error(yaml, err, label, e) from None
    finally:
        loader.dispose()
    check_tree(err, data, root, label)
    return data


def _loads_yaml_c(yaml: Any, err: type[ArmplanError], text: str, label: str, root: str) -> Any:
    depth = 0
    try:
        for ev in yaml.parse(text, Loader=yaml.CSafeLoader):
            if isinstance(ev, (yaml.MappingStartEvent, yaml.SequenceStartEvent)):
                depth += 1
                if depth > MAX_DEPTH:
                    raise err(f"{label}: nested more than {MAX_DEPTH} levels deep (line {ev.start_mark.line + 1})")
            elif isinstance(ev, (yaml.MappingEndEvent, yaml.SequenceEndEvent)):
                depth -= 1
            elif isinstance(ev, yaml.AliasEvent) or getattr(ev, "anchor", None):
                raise err(f"{label}: not valid YAML (aliases (*name) are not allowed in armplan files at line "
                          f"{ev.start_mark.line + 1} column {ev.start_mark.column + 1})")
        loader = _yaml_loader_c(yaml)(text)
        try:
            data = loader.get_single_data()
        finally:
            loader.dispose()
    except ArmplanError:
        raise
    except (yaml.YAMLError, ValueError, TypeError, OverflowError) as e:
        raise _yaml_error(yaml, err, label, e) from None
    check_tree(err, data, root, label)
    return data


def _yaml_error(yaml: Any, err: type[ArmplanError], label: str, e: Exception) -> ArmplanError:
    """One line for a YAML parse or conversion error, with its line and column when PyYAML knows them."""
    if isinstance(e, yaml.MarkedYAMLError):
        where = f" at line {e.problem_mark.line + 1} column {e.problem_mark.column + 1}" if e.problem_mark else ""
        return err(f"{label}: not valid YAML ({one_line(str(e.problem or e.context or 'syntax error'), 120)}{where})")
    if isinstance(e, yaml.YAMLError):
        return err(f"{label}: not valid YAML ({one_line(str(e).splitlines()[0] if str(e) else 'error', 120)})")
    return err(f"{label}: not valid YAML ({type(e).__name__}: {one_line(str(e), 120)})")


_YAML_LOADER_C: Any = None


def _yaml_loader_c(yaml: Any) -> type:
    """:func:`_yaml_loader`'s constructor checks (duplicate keys, huge integers) on libyaml's parser."""
    global _YAML_LOADER_C
    if _YAML_LOADER_C is None:
        base = _yaml_loader(yaml)

        class CLoader(yaml.CSafeLoader):  # the same checks, by delegation (they call SafeConstructor)
            def construct_mapping(self, node: Any, deep: bool = False) -> Any:
                return base.construct_mapping(self, node, deep)  # type: ignore[arg-type]

            def construct_yaml_int(self, node: Any) -> Any:
                return base.construct_yaml_int(self, node)  # type: ignore[arg-type]

        CLoader.add_constructor("tag:yaml.org,2002:int", CLoader.construct_yaml_int)
        _YAML_LOADER_C = CLoader
    return _YAML_LOADER_C


_YAML_LOADER: Any = None


def _yaml_loader(yaml: Any) -> type:
    global _YAML_LOADER
    if _YAML_LOADER is not None:
        return _YAML_LOADER

    class Loader(yaml.SafeLoader):
        def compose_node(self, parent: Any, index: Any) -> Any:
            if self.check_event(yaml.AliasEvent):
                ev = self.peek_event()
                raise yaml.composer.ComposerError(None, None, "aliases (*name) are not allowed in armplan files",
                                                  ev.start_mark)
            return super().compose_node(parent, index)

        def construct_mapping(self, node: Any, deep: bool = False) -> Any:
            seen: set = set()
            for k, _ in node.value:
                key = self.construct_object(k, deep=True)
                try:
                    dup = key in seen
                    seen.add(key)
                except TypeError:
                    raise yaml.constructor.ConstructorError(None, None, "a mapping key must be a plain value",
                                                            k.start_mark) from None
                if dup:
                    raise yaml.constructor.ConstructorError(
                        None, None, f"duplicate key {short(key)} (each key may appear only once)", k.start_mark)
            return yaml.SafeLoader.construct_mapping(self, node, deep)

        def construct_yaml_int(self, node: Any) -> Any:
            text = str(node.value).replace("_", "")
            if len(text) > MAX_INT_DIGITS:
                return HugeInt(text)
            return yaml.SafeLoader.construct_yaml_int(self, node)

    Loader.add_constructor("tag:yaml.org,2002:int", Loader.construct_yaml_int)
    _YAML_LOADER = Loader
    return Loader


def require_finite(a: np.ndarray, name: str) -> np.ndarray:
    """Raise ``InputError`` naming the first non-finite entry, e.g. ``q[3][2]: must be finite, got nan``."""
    bad = ~np.isfinite(a)
    if bad.any():
        idx = tuple(int(i) for i in np.argwhere(bad)[0])
        raise InputError(f"{name}{''.join(f'[{i}]' for i in idx)}: must be finite, got {a[idx]}")
    return a
