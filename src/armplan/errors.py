"""Errors raised by armplan.

Every error a user can cause with bad input is an :class:`ArmplanError`, a
``ValueError`` subclass whose one-line message names the field and the problem,
e.g. ``world.obstacles[3].radius: must be a finite number > 0, got -1``.
The CLI prints that line on stderr and exits with code 2.
"""
from __future__ import annotations

import difflib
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
