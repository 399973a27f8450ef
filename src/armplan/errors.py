"""Errors raised by armplan.

Every error a user can cause with bad input is an :class:`ArmplanError`, a
``ValueError`` subclass whose one-line message names the field and the problem,
e.g. ``world.obstacles[3].radius: must be a finite number > 0, got -1``.
The CLI prints that line on stderr and exits with code 2.
"""
from __future__ import annotations

import difflib
import unicodedata
from collections.abc import Iterable


class ArmplanError(ValueError):
    """Base class of every input error armplan raises on purpose."""


class WorldError(ArmplanError):
    """A world file is unreadable, malformed or inconsistent."""


class RobotModelError(ArmplanError):
    """A robot model file is malformed."""


class UnknownNameError(ArmplanError, KeyError):
    """An unknown planner, parameter, world or robot name."""

    def __str__(self) -> str:  # KeyError would add quotes around the message
        return str(self.args[0]) if self.args else ""


class InputError(ArmplanError):
    """A bad argument to a public function (shape, NaN, out of range)."""


class InvalidChoiceError(InputError, UnknownNameError):
    """A value that is not one of a parameter's choices (both a bad input and an unknown name)."""


# characters that would break a one-line message or crash printing: controls (newlines, tabs,
# escapes), line/paragraph separators, lone surrogates (not encodable), unassigned code points
_UNSAFE = frozenset(("Cc", "Cs", "Zl", "Zp", "Cn"))


def one_line(text: str, limit: int = 400) -> str:
    """``text`` as one printable line: unsafe characters escaped (``\\n``, ``\\ud800``), cut to ``limit``.

    Every message armplan prints for bad input goes through this, so a newline or a lone surrogate
    inside a user's value can neither split the line nor crash the printing.
    """
    s = str(text)
    out = []
    n = 0
    for ch in s:
        if unicodedata.category(ch) in _UNSAFE:
            o = ord(ch)
            esc = {"\n": "\\n", "\r": "\\r", "\t": "\\t"}.get(ch)
            ch = esc or (f"\\x{o:02x}" if o < 0x100 else f"\\u{o:04x}" if o < 0x10000 else f"\\U{o:08x}")
        out.append(ch)
        n += len(ch)
        if n > limit:
            return "".join(out)[:limit - 3] + "..."
    return "".join(out)


def did_you_mean(name: str, valid: Iterable[str]) -> str:
    """Return ``" (did you mean 'x'?)"`` for the closest valid name, or ``""``."""
    close = difflib.get_close_matches(str(name), list(valid), n=1, cutoff=0.5)
    return f" (did you mean '{close[0]}'?)" if close else ""


def unknown(kind: str, name: str, valid: Iterable[str]) -> UnknownNameError:
    """Build the standard error for an unknown name, listing the valid ones."""
    valid = sorted(valid)
    return UnknownNameError(
        f"unknown {kind} '{name}'{did_you_mean(name, valid)}; valid: {', '.join(valid)}"
    )
