"""The one backend convention: which implementation of a kernel runs, and numba's threading policy.

Every package with compiled kernels keeps a **numpy reference** and a **numba implementation with
the same signature** behind one dispatch; callers pass ``backend`` (one of :data:`BACKENDS`) and
resolve it here, once, with :func:`resolve`:

* ``"numpy"``: the vectorised reference (readable, the one tests compare against);
* ``"numba"``: the compiled kernels; an error if numba does not import (never a silent fallback);
* ``"auto"``: numba when it imports, else numpy.

**Threading policy: every numba kernel is serial** (no ``parallel=True``, no ``prange``). Measured
on the two-core machines this project runs on: numba's thread pool made the population kernels
several-fold slower (erratic, up to 100x on a ~30 us call) whenever the other core was busy, and
a ~30 us call gains nothing from threads anyway. Parallelism lives one level up, in independent
runs: a benchmark worker process runs one planner at a time with numba limited to one thread
(:func:`single_thread`), so ``--jobs`` = cores never oversubscribes the machine.
"""
from __future__ import annotations

from .errors import InputError
from .params import Param

#: the valid values of every ``backend`` argument and parameter
BACKENDS = ("auto", "numba", "numpy")

#: the declaration every ``backend`` parameter uses (planners, problems)
BACKEND = Param("backend", "auto", "str", "kernels: 'numba', 'numpy' (the reference) or 'auto' (numba when "
                "it imports); same results either way", choices=BACKENDS)


def _numba_imports() -> bool:
    try:
        import numba  # noqa: F401
    except Exception:  # pragma: no cover - numba is a dependency; a broken install is reported by resolve
        return False
    return True


#: whether numba imports in this process (tests monkeypatch it to exercise the fallback)
NUMBA_AVAILABLE: bool = _numba_imports()


def resolve(backend: str, field: str = "backend") -> str:
    """``"numba"`` or ``"numpy"``: the implementation that ``backend`` selects here.

    Parameters
    ----------
    backend : one of :data:`BACKENDS`
    field : the name the error message gives the value (``backend``, ``problem.backend``, ...)

    Raises
    ------
    InputError
        ``backend`` is not one of :data:`BACKENDS` (an :class:`~armplan.errors.InvalidChoiceError`,
        with a did-you-mean), or is ``"numba"`` while numba does not import.
    """
    BACKEND.validate(backend, label=field)
    if backend == "numpy":
        return "numpy"
    if not NUMBA_AVAILABLE:
        if backend == "numba":
            raise InputError(f"{field}: 'numba' was asked for but numba does not import; use 'auto' or 'numpy'")
        return "numpy"
    return "numba"


def single_thread() -> None:
    """Limit numba to one thread in this process (benchmark workers; see the module docstring)."""
    if not NUMBA_AVAILABLE:
        return
    try:
        import numba

        numba.set_num_threads(1)
    except Exception:  # pragma: no cover - a threading layer that cannot be configured
        pass


__all__ = ["BACKEND", "BACKENDS", "NUMBA_AVAILABLE", "resolve", "single_thread"]
