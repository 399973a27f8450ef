"""Command-line usage errors as one line (issue 11): what argparse refuses is an :class:`UsageError`.

argparse's own ``error()`` prints the whole usage block and then ``prog: error: ...`` (two or more
lines) and calls ``sys.exit(2)`` from inside the parser. :class:`OneLineParser` raises instead, so the
CLI prints the same single ``armplan: error: FIELD: ...`` line as for every other bad input and exits
with code 2; ``--help`` still prints the usage. Subparsers inherit the class (argparse builds them with
``type(parent)``).
"""
from __future__ import annotations

import argparse
import re
from typing import NoReturn

from .errors import InputError

__all__ = ["OneLineParser", "UsageError"]


class UsageError(InputError):
    """A command line that argparse refused (unknown option, missing or malformed value)."""


class OneLineParser(argparse.ArgumentParser):
    """An ``ArgumentParser`` whose errors are a :class:`UsageError` naming the option."""

    def error(self, message: str) -> NoReturn:
        # "argument -o/--output: expected one argument" -> "--output: expected one argument"
        m = re.match(r"argument ([^:]+): (.*)", message, re.S)
        if m:
            message = f"{m.group(1).split('/')[-1]}: {m.group(2)}"
        raise UsageError(f"{message} (see '{self.prog} --help')")
