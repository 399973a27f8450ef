"""Just-in-time compilation (numba): a notice while it happens, and its seconds kept out of timings.

The kernels are compiled on their first call and cached on disk (``cache=True``), so the first run
after an install (or after the sources change) spends seconds to a minute compiling. Two things
follow, both handled here in one place:

* people should be told: :func:`enable_notice` (the CLI turns it on) prints one line on stderr,
  ``armplan: compiling numba kernels ...``, when the first compilation of the process starts;
* timings must not include it: :func:`compile_seconds` is the wall time this process has spent
  inside numba compilations so far (a listener on numba's ``numba:compile`` event, outermost
  compilations only). ``Planner.solve`` subtracts what accrued during the solve from ``time_s``
  and records it as ``extras["compile_s"]``.

Loading a kernel from the disk cache is not a compilation and is not counted (milliseconds).
:func:`warm_up` runs a compile-only call once per process and key, before a clock starts; arm and
point problems use it for their kernels (an untimed call with tiny inputs of the real types).
"""
from __future__ import annotations

import sys
import threading
import time
from typing import Any, Callable, TextIO

#: the one compile notice of a process (library code never prints; the CLI enables it); it covers every
#: kernel family, the arm's included, so a first arm run says it once
NOTICE = ("armplan: compiling numba kernels (first run after install or an update, up to a minute or two; "
          "cached for later runs, not counted in time_s)...")

_lock = threading.Lock()
_state: dict[str, Any] = {"seconds": 0.0, "depth": 0, "t0": 0.0, "stream": None, "noticed": False,
                          "installed": False}
_warm: set = set()


def _install() -> None:
    if _state["installed"]:
        return
    _state["installed"] = True
    try:
        from numba.core import event as ev
    except ImportError:  # pragma: no cover - numba is a core dependency; keep the library usable
        return

    class _Listener(ev.Listener):
        def on_start(self, event: Any) -> None:
            with _lock:
                if _state["depth"] == 0:
                    _state["t0"] = time.perf_counter()
                    stream = _state["stream"]
                    if stream is not None and not _state["noticed"]:
                        _state["noticed"] = True
                        try:
                            stream.write(NOTICE + "\n")
                            stream.flush()
                        except (OSError, ValueError):
                            pass
                _state["depth"] += 1

        def on_end(self, event: Any) -> None:
            with _lock:
                _state["depth"] = max(0, _state["depth"] - 1)
                if _state["depth"] == 0:
                    _state["seconds"] += time.perf_counter() - _state["t0"]

    ev.register("numba:compile", _Listener())


def compile_seconds() -> float:
    """Wall seconds this process has spent compiling numba kernels (monotonic; includes one in progress)."""
    _install()
    with _lock:
        s = _state["seconds"]
        if _state["depth"]:
            s += time.perf_counter() - _state["t0"]
        return s


def enable_notice(stream: TextIO | None = None) -> None:
    """Print :data:`NOTICE` on ``stream`` (default stderr) when this process first compiles a kernel."""
    _install()
    _state["stream"] = sys.stderr if stream is None else stream


def disable_notice() -> None:
    """No notice (bench workers: the coordinator owns stderr)."""
    _state["stream"] = None


def warm_up(key: Any, fn: Callable[[], Any]) -> None:
    """Call ``fn()`` once per process for ``key`` (e.g. compile a problem's kernels before a clock starts)."""
    _install()
    if key in _warm:
        return
    fn()
    _warm.add(key)


class StartTime(float):
    """A ``time.perf_counter()`` reading that also remembers :func:`compile_seconds` at that moment.

    It is a float, so code that does ``time.perf_counter() - t0`` or ``t0 + limit`` keeps working;
    :func:`elapsed` uses the remembered value to leave compilation out.
    """

    c0: float


def start_clock() -> StartTime:
    """Start a timing: ``t0 = start_clock()`` ... ``elapsed(t0)``."""
    c0 = compile_seconds()
    t = StartTime(time.perf_counter())
    t.c0 = c0
    return t


def elapsed(t0: float) -> tuple[float, float]:
    """``(seconds since t0 without compilation, compile seconds since t0)``; plain floats: no correction."""
    now = time.perf_counter()
    c0 = getattr(t0, "c0", None)
    comp = 0.0 if c0 is None else max(0.0, compile_seconds() - c0)
    return max(0.0, now - t0 - comp), comp
