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
runs: a benchmark worker process runs one planner at a time with numba and OpenBLAS limited to one
thread (:func:`single_thread`), so ``--jobs`` = cores never oversubscribes the machine;
:func:`thread_report` says what a process runs with (docs/benchmarks.md, "Busy neighbour").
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


#: thread-count entry points of the OpenBLAS builds numpy/scipy wheels ship (get, set)
_OPENBLAS = (("scipy_openblas_get_num_threads64_", "scipy_openblas_set_num_threads64_"),
             ("scipy_openblas_get_num_threads", "scipy_openblas_set_num_threads"),
             ("openblas_get_num_threads64_", "openblas_set_num_threads64_"),
             ("openblas_get_num_threads", "openblas_set_num_threads"))


def _openblas() -> list:
    """``(get, set)`` ctypes functions of every OpenBLAS loaded in this process (Linux; else none)."""
    import ctypes

    found, seen = [], set()
    try:
        with open("/proc/self/maps") as f:
            paths = {line.split()[-1] for line in f if "openblas" in line.lower() and "/" in line}
    except OSError:  # pragma: no cover - not Linux
        return found
    for p in sorted(paths):
        if p in seen:
            continue
        seen.add(p)
        try:
            lib = ctypes.CDLL(p)
        except OSError:  # pragma: no cover
            continue
        for g, s in _OPENBLAS:
            if hasattr(lib, g) and hasattr(lib, s):
                found.append((getattr(lib, g), getattr(lib, s)))
                break
    return found


def single_thread() -> None:
    """Limit numba and OpenBLAS to one thread in this process (benchmark workers; see the module docstring).

    OpenBLAS starts a pool of one thread per core when numpy loads; a worker forked from the campaign keeps
    it, and a BLAS call then spins a second thread on the core the other worker (or a neighbour) uses."""
    for _, set_threads in _openblas():
        set_threads(1)
    if not NUMBA_AVAILABLE:
        return
    try:
        import numba
        from numba.np.ufunc import parallel

        if parallel._is_initialized:
            numba.set_num_threads(1)
        else:  # do not start the pool (set_num_threads would, loading OpenMP): size it, should it ever start
            numba.config.NUMBA_NUM_THREADS = 1
    except Exception:  # pragma: no cover - a threading layer that cannot be configured
        pass


def thread_report() -> dict:
    """How many threads this process may run: numba's setting and whether its pool was ever started
    (``numba_pool``: the threading layer's name, or ``"not started"``: no parallel kernel ran; every armplan
    kernel is serial, so it stays unstarted), the OpenBLAS
    pool size(s), whether an OpenMP runtime is loaded, and the OS threads alive now."""
    import os

    out: dict = {"blas_threads": [int(g()) for g, _ in _openblas()]}
    try:
        with open("/proc/self/maps") as f:
            out["openmp_loaded"] = any(k in line for line in f for k in ("libgomp", "libiomp", "libomp"))
        out["os_threads"] = len(os.listdir("/proc/self/task"))
    except OSError:  # pragma: no cover - not Linux
        pass
    if NUMBA_AVAILABLE:
        import numba
        from numba.np.ufunc import parallel

        started = parallel._is_initialized  # asking get_num_threads() would start the pool
        out["numba_threads"] = int(numba.get_num_threads() if started else numba.config.NUMBA_NUM_THREADS)
        out["numba_pool"] = numba.threading_layer() if started else "not started"
    return out


__all__ = ["BACKEND", "BACKENDS", "NUMBA_AVAILABLE", "resolve", "single_thread", "thread_report"]
