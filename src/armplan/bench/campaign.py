"""Benchmark campaigns: every (world, planner, seed) combination, run locally or on Dask.

A campaign is a list of :class:`Task` objects. Each task runs in a worker (a local process, or a
Dask worker) through :func:`run_task`, which returns one plain dict; the coordinating process
writes that row to the :class:`~armplan.bench.store.Store` as soon as it arrives. Seeds are
``seed, seed + 1, ..., seed + runs - 1`` for every (world, planner), so planners are compared on
the same seeds.

Timing: each worker runs one untimed warm-up solve per (world, planner) before its first timed
run, so just-in-time compilation (numba) and lazy imports are not charged to the first seed.
With ``jobs > 1`` runs share the machine; keep ``jobs`` at or below the number of physical cores
when wall times matter.
"""
from __future__ import annotations

import importlib
import math
import os
import signal
import socket
import sys
import threading
import time
from collections import deque
from concurrent.futures import FIRST_COMPLETED, Future, ProcessPoolExecutor, wait
from concurrent.futures.process import BrokenProcessPool
from dataclasses import dataclass, field
from typing import Any, Callable, Sequence

import numpy as np

from ..backend import single_thread
from ..errors import ArmplanError, InputError, one_line
from .store import Store, budget_key, dumps, now, params_hash
from . import stats

EXECUTORS = ("local", "dask")
ERROR = "error"
"""Status of a run whose planner raised, or whose worker process died (``message`` says which)."""


@dataclass(frozen=True)
class PlannerSpec:
    """A planner in a campaign: registered ``name``, table ``label`` and its (user) parameters."""

    name: str
    label: str
    params: dict[str, Any] = field(default_factory=dict)
    module: str = ""            # module that registers the planner (imported by workers)
    full_params: dict[str, Any] = field(default_factory=dict)


@dataclass(frozen=True)
class Task:
    """One run: everything a worker needs, all picklable."""

    world: str          # world name or path, as given
    world_name: str     # the world's own name (the storage key; "name (paper)" for the paper preset of an arm world)
    planner: PlannerSpec
    seed: int
    budget_s: float | None
    optimum: float | None
    preset: str | None = None  # arm worlds: the problem preset (armplan.problems.ARM_PRESETS); None: point world
    problem_kw: tuple = ()     # (key, value) pairs of problem keys (make_problem), the same for every world

    @property
    def key(self) -> tuple:
        return (self.world_name, self.planner.name, params_hash(self.planner.full_params), self.seed,
                budget_key(self.budget_s))


# ------------------------------------------------------------------------------------------------
# worker side

_cache: dict[tuple, Any] = {}
#: arm worlds are benchmarked as ``armplan plan`` plans them (the cycle-time preset); ``--preset paper`` for the paper
DEFAULT_PRESET = "cycle-time"
_warm: set[tuple] = set()


def _problem(world: str, preset: str | None = None, problem_kw: tuple = ()) -> Any:
    from ..problems import make_problem

    key = (world, preset, problem_kw)
    if key not in _cache:
        kw = dict(problem_kw) if preset is None else {**dict(problem_kw), "preset": preset}
        _cache[key] = make_problem(world, **kw)
    return _cache[key]


def _planner(spec: PlannerSpec) -> Any:
    from .. import planners

    if spec.module and spec.module not in sys.modules:
        importlib.import_module(spec.module)  # plug-in planners register on import
    return planners.get(spec.name, **spec.params)


_bounds: dict[str, float | None] = {}


def _motion(world: str, problem: Any, joint_path: Any) -> dict[str, Any]:
    """Motion figures of an arm run: the executed motion, ``execute()`` (:mod:`armplan.trajectory.motion`).

    A motion that cannot be executed leaves the planning row intact and says why (``motion_error``)."""
    from ..trajectory.bounds import world_duration_bound
    from ..trajectory.motion import motion_figures

    if world not in _bounds:
        try:
            _bounds[world] = world_duration_bound(problem).duration_s
        except ArmplanError:  # flange-point ends on a chain without closed-form IK: no bound, the rest stays
            _bounds[world] = None
    try:
        d = motion_figures(problem, joint_path, _bounds[world]).to_dict()
    except Exception as e:  # noqa: BLE001 - the plan's own figures stay; the row says what failed
        return {"motion_error": one_line(f"{type(e).__name__}: {e}", 300)}
    return {k: v for k, v in d.items() if not isinstance(v, list)}


def _scalar_extras(extras: dict[str, Any]) -> dict[str, Any]:
    out = {}
    for k, v in extras.items():
        if isinstance(v, (bool, int, float, str)) or v is None:
            out[k] = v
        elif isinstance(v, np.generic):
            out[k] = v.item()
    return out


def run_task(task: Task, warmup: bool = True) -> dict[str, Any]:
    """Run one task in this process and return its row.

    Never raises for the planner's sake: a planner (or its problem) that raises gives a failed row
    with status ``error`` and the exception in ``message``, and the campaign goes on.
    """
    t0 = time.perf_counter()
    try:
        return _run_task(task, warmup)
    except Exception as e:  # noqa: BLE001 - any planner bug becomes a row, not a dead campaign
        return failed_row(task, ERROR, f"{type(e).__name__}: {e}", time.perf_counter() - t0)


def failed_row(task: Task, status: str, message: str, time_s: float = 0.0) -> dict[str, Any]:
    """The row of a run that did not produce a result (an exception, a worker that died)."""
    return {
        "world": task.world_name, "planner": task.planner.name, "label": task.planner.label,
        "params_hash": params_hash(task.planner.full_params), "seed": int(task.seed),
        "budget_s": budget_key(task.budget_s), "params": dumps(task.planner.full_params),
        "success": 0, "status": status, "message": one_line(message, 500),
        "length": None, "nodes": None, "raw_nodes": None, "iterations": 0, "evaluations": 0,
        "time_s": float(time_s), "optimum": task.optimum, "gap_pct": None, "path": None,
        "history": dumps([]), "extras": dumps({}), "host": socket.gethostname(), "finished_at": now(),
    }


def _run_task(task: Task, warmup: bool) -> dict[str, Any]:
    problem = _problem(task.world, task.preset, task.problem_kw)
    planner = _planner(task.planner)
    wkey = (task.world, task.preset, task.problem_kw, task.planner.name, params_hash(task.planner.full_params))
    if warmup and wkey not in _warm:
        _warm.add(wkey)
        # short untimed solve: compiles kernels; its result is discarded
        planner.solve(problem, rng=task.seed, time_limit_s=min(0.05, task.budget_s or 0.05))
    res = planner.solve(problem, rng=task.seed, time_limit_s=task.budget_s)
    if hasattr(problem, "to_arm_result"):  # joint/pose spaces: rows speak of the flange path, as `armplan plan`
        res, problem = problem.to_arm_result(res), problem.arm
    ok = bool(res.success)
    extras = _scalar_extras(res.extras)
    if ok and res.joint_path is not None:  # arm worlds: how the robot would run the plan
        extras.update(_motion(task.world_name, problem, res.joint_path))
    length = float(res.length) if ok and math.isfinite(res.length) else None
    gap = None
    if length is not None and task.optimum is not None:
        gap = 100.0 * (length / task.optimum - 1.0)
    return {
        "world": task.world_name, "planner": task.planner.name, "label": task.planner.label,
        "params_hash": params_hash(task.planner.full_params), "seed": int(task.seed),
        "budget_s": budget_key(task.budget_s), "params": dumps(task.planner.full_params),
        "success": int(ok), "status": str(res.status), "message": res.message,
        "length": length, "nodes": int(res.nodes) if ok else None,
        "raw_nodes": int(res.raw_nodes) if ok else None,
        "iterations": int(res.iterations), "evaluations": int(res.evaluations), "time_s": float(res.time_s),
        "optimum": task.optimum, "gap_pct": gap,
        "path": dumps(res.path.tolist()) if res.path is not None else None,
        "history": dumps(np.asarray(res.history, dtype=float).tolist()),
        "extras": dumps(extras),
        "host": socket.gethostname(), "finished_at": now(),
    }


def _run_task_remote(task: Task) -> dict[str, Any]:
    return run_task(task)


# ------------------------------------------------------------------------------------------------
# coordinator side


def resolve_planners(planners: Sequence[Any], planner_params: dict[str, dict[str, Any]] | None = None
                     ) -> list[PlannerSpec]:
    """Planner specs from names, ``(label, name, params)`` tuples or ``PlannerSpec`` objects.

    Instantiates each planner once so that unknown names and parameters fail before any run.
    """
    from .. import planners as reg

    planner_params = planner_params or {}
    out: list[PlannerSpec] = []
    for p in planners:
        if isinstance(p, PlannerSpec):
            name, label, params = p.name, p.label, dict(p.params)
        elif isinstance(p, str):
            name, label, params = p, p, {}
        else:
            label, name, params = p
            params = dict(params)
        # --set applies by registered name and, more specifically, by label
        extra = planner_params.get(label, {}) if label != name else {}
        params = {**planner_params.get(name, {}), **extra, **params}
        inst = reg.get(name, **params)
        full = dict(inst.params)
        out.append(PlannerSpec(name=name, label=label, params=params, module=type(inst).__module__,
                               full_params=full))
    labels = [s.label for s in out]
    dup = {x for x in labels if labels.count(x) > 1}
    if dup:
        raise InputError(f"planners: label(s) {', '.join(sorted(dup))} given twice; use (label, name, params)")
    return out


def not_applicable(spec: PlannerSpec, problem: Any) -> str | None:
    """Why planner ``spec`` cannot run on ``problem`` at all (``Planner.not_applicable``, e.g. a
    joint-space planner on a point world), or None. Such pairs are skipped with a note instead of
    failing every seed."""
    from .. import planners as reg

    return reg.get(spec.name, **spec.params).not_applicable(problem)


def make_tasks(worlds: Sequence[str], specs: Sequence[PlannerSpec], runs: int, seed: int,
               budget_s: float | None, skipped: list[tuple[str, str, str]] | None = None,
               preset: str = DEFAULT_PRESET, problem_params: dict[str, Any] | None = None) -> list[Task]:
    """Every (world, planner, seed) task; pairs that cannot run are appended to ``skipped`` as
    ``(world, planner label, reason)`` instead. Arm worlds are planned with ``preset`` (default
    ``cycle-time``, as ``armplan plan``); a run of another preset stores its world as ``"name (preset)"``, and
    ``problem_params`` (problem keys of every world, e.g. ``margin``) are named there too: ``"name (margin=0)"``."""
    from ..optimum import best_known_length
    from ..problems import ARM_PRESETS
    from ..world import load_world

    if preset not in ARM_PRESETS:
        raise InputError(f"preset: must be one of {', '.join(ARM_PRESETS)}, got {preset!r}")
    pkw = tuple(sorted((problem_params or {}).items()))
    tasks = []
    for w in worlds:
        world = load_world(w)
        pre = preset if world.is_arm else None
        tags = ([] if pre in (None, DEFAULT_PRESET) else [pre]) + [f"{k}={v}" for k, v in pkw]
        name = world.name if not tags else f"{world.name} ({', '.join(tags)})"
        try:
            problem = _problem(w, pre, pkw)
        except InputError as e:  # e.g. the paper preset on a world with joint-space ends: skip it, say why
            if skipped is not None:
                skipped.extend((name, s.label, f"preset {pre}: {e}") for s in specs)
            continue
        opt = None
        for s in specs:
            why = not_applicable(s, problem)
            if why is not None:
                if skipped is not None:
                    skipped.append((name, s.label, why))
                continue
            if opt is None:
                opt = best_known_length(world)
            for k in range(runs):
                tasks.append(Task(world=w, world_name=name, planner=s, seed=seed + k,
                                  budget_s=budget_s, optimum=opt, preset=pre, problem_kw=pkw))
    return tasks


class _Progress:
    """tqdm on stderr when available and stderr is a terminal; else a one-line counter."""

    def __init__(self, total: int, enabled: bool) -> None:
        self.enabled = enabled and total > 0 and sys.stderr.isatty()
        self.n, self.total, self._bar = 0, total, None
        if self.enabled:
            try:
                from tqdm import tqdm

                self._bar = tqdm(total=total, file=sys.stderr, unit="run", dynamic_ncols=True)
            except ImportError:
                self._bar = None

    def update(self, desc: str = "") -> None:
        self.n += 1
        if not self.enabled:
            return
        if self._bar is not None:
            self._bar.set_postfix_str(desc, refresh=False)
            self._bar.update(1)
        else:
            sys.stderr.write(f"\r{self.n}/{self.total} {desc[:60]:<60}")
            sys.stderr.flush()

    def close(self) -> None:
        if not self.enabled:
            return
        if self._bar is not None:
            self._bar.close()
        else:
            sys.stderr.write("\n")


class Campaign:
    """The runs of one campaign (stored and new), with summaries and tests.

    Attributes
    ----------
    store : Store
    tasks : list of Task
    ran : int, runs executed by this call (the others were already stored)
    skipped : list of ``(world, planner label, reason)`` pairs that cannot run and were skipped
    """

    def __init__(self, store: Store, tasks: list[Task], specs: list[PlannerSpec], ran: int,
                 skipped: list[tuple[str, str, str]] | None = None) -> None:
        self.store, self.tasks, self.specs, self.ran = store, tasks, specs, ran
        self.skipped = list(skipped or [])
        self._keys = [t.key for t in tasks]

    def errors(self) -> list[dict[str, Any]]:
        """The runs that raised or whose worker died (status ``error``), with their messages."""
        return [r for r in self.rows() if r["status"] == ERROR]

    @property
    def order(self) -> list[str]:
        return [s.label for s in self.specs]

    def rows(self) -> list[dict[str, Any]]:
        """One dict per run of this campaign (JSON columns decoded)."""
        return self.store.rows(self._keys)

    def summary(self) -> list[dict[str, Any]]:
        """One dict per (world, planner): see :func:`armplan.bench.stats.summarize`."""
        return stats.summarize(self.rows(), self.order)

    def tests(self, metric: str = "length") -> list[dict[str, Any]]:
        """Pairwise Mann-Whitney U tests per world (see :func:`~armplan.bench.stats.pairwise_tests`)."""
        return stats.pairwise_tests(self.rows(), metric, self.order)


def run_campaign(worlds: Sequence[str] | str, planners: Sequence[Any] | str, runs: int, seed: int = 0,
                 jobs: int | None = None, budget_s: float | None = None, store: str | Store | None = None,
                 resume: bool = False, executor: str = "local", scheduler: Any = None, progress: bool = False,
                 planner_params: dict[str, dict[str, Any]] | None = None, warmup: bool = True,
                 on_row: Callable[[dict[str, Any]], None] | None = None, preset: str = "cycle-time",
                 problem_params: dict[str, Any] | None = None) -> Campaign:
    """Run every (world, planner, seed) combination and store one row per run.

    Parameters
    ----------
    worlds : world names or paths
    planners : planner names, or ``(label, name, params)`` tuples to run one planner several ways
    runs : runs per (world, planner); seeds ``seed .. seed + runs - 1``
    jobs : local worker processes (default ``os.cpu_count()``; 1 runs in this process)
    budget_s : wall-time budget of every run (``time_limit_s`` of :meth:`Planner.solve`)
    store : SQLite file, a :class:`Store`, or None (in memory)
    resume : run only the combinations missing from ``store``; without it, a store that already
        holds some of these runs is an error (so that no run is ever doubled or silently reused)
    executor : ``"local"`` or ``"dask"`` (then ``scheduler`` is the address ``tcp://host:port``, a
        ``distributed.Client`` or a cluster object)
    progress : show a progress bar on stderr (only when stderr is a terminal)
    planner_params : ``{planner: {param: value}}`` applied to every run of that planner
    warmup : one untimed solve per (world, planner) in each worker before the timed runs
    preset : the problem preset of arm worlds (``cycle-time``, the default of ``armplan plan``, or ``paper``,
        the paper's Cartesian formulation; :data:`armplan.problems.ARM_PRESETS`); point worlds have none
    problem_params : problem keys given to every world's :func:`~armplan.problems.make_problem` (e.g.
        ``{"margin": 0.0}``; stored with the world's name, see :func:`make_tasks`)

    Returns
    -------
    Campaign
    """
    if isinstance(worlds, str):
        worlds = [worlds]
    if isinstance(planners, str):
        planners = [p for p in planners.split(",") if p]
    if not worlds:
        raise InputError("worlds: give at least one world")
    if not planners:
        raise InputError("planners: give at least one planner")
    if not (isinstance(runs, (int, np.integer)) and runs >= 1):
        raise InputError(f"runs: must be an integer >= 1, got {runs!r}")
    if not (isinstance(seed, (int, np.integer)) and seed >= 0):
        raise InputError(f"seed: must be an integer >= 0, got {seed!r}")
    if budget_s is not None and not (np.isfinite(budget_s) and budget_s > 0):
        raise InputError(f"budget_s: must be a finite number > 0, got {budget_s!r}")
    if executor not in EXECUTORS:
        raise InputError(f"executor: must be one of {', '.join(EXECUTORS)}, got '{executor}'")
    if executor == "dask" and scheduler is None:
        raise InputError("scheduler: the dask executor needs a scheduler address (tcp://host:port)")
    jobs = (os.cpu_count() or 1) if jobs is None else int(jobs)
    if jobs < 1:
        raise InputError(f"jobs: must be >= 1, got {jobs}")

    specs = resolve_planners(planners, planner_params)
    skipped: list[tuple[str, str, str]] = []
    tasks = make_tasks(list(worlds), specs, int(runs), int(seed), budget_s, skipped, preset, problem_params)
    if not tasks:
        w, p, why = skipped[0]
        raise InputError(f"planners: none applies to any of the worlds ({why})")
    st = store if isinstance(store, Store) else Store(store or ":memory:")
    have = st.existing_keys()
    todo = [t for t in tasks if t.key not in have]
    if len(todo) < len(tasks) and not resume:
        raise InputError(f"store {st.path}: already holds {len(tasks) - len(todo)} of these {len(tasks)} runs; "
                         "pass resume=True (--resume) to finish the campaign, or use another store")
    bar = _Progress(len(todo), progress)

    def done(row: dict[str, Any]) -> None:
        st.insert(row)
        if on_row is not None:
            on_row(row)
        bar.update(f"{row['world']} {row['label']} seed {row['seed']}")

    try:
        if not todo:
            pass
        elif executor == "dask":
            _run_dask(todo, scheduler, done)
        elif jobs == 1:
            for t in todo:
                done(run_task(t, warmup))
        else:
            _run_local(todo, jobs, warmup, done)
    finally:
        bar.close()
    return Campaign(st, tasks, specs, len(todo), skipped)


def _run_local(todo: list[Task], jobs: int, warmup: bool, done: Callable[[dict[str, Any]], None]) -> None:
    # Feed at most 2 x jobs tasks at a time: rows arrive in roughly task order and a kill leaves
    # few runs in flight. A worker that dies (killed, out of memory, a crash in native code) breaks
    # the pool, and the runs in flight cannot tell which of them did it: each is then run again
    # alone in a fresh pool; one that breaks the pool alone is recorded as an error row. So one bad
    # run neither stops the campaign nor costs the other runs their results.
    queue = deque(todo)
    suspects: deque[Task] = deque()
    while queue or suspects:
        pending: dict[Future, Task] = {}
        alone = False  # the one run in flight is a suspect running by itself
        with ProcessPoolExecutor(max_workers=jobs, initializer=_worker_init, initargs=(os.getpid(),)) as ex:
            try:
                while queue or suspects or pending:
                    alone = alone and bool(pending)
                    if suspects or alone:
                        if not pending:
                            t = suspects.popleft()
                            pending[ex.submit(run_task, t, warmup)] = t
                            alone = True
                    else:
                        while queue and len(pending) < 2 * jobs:
                            t = queue.popleft()
                            pending[ex.submit(run_task, t, warmup)] = t
                    fin, _ = wait(list(pending), return_when=FIRST_COMPLETED)
                    for f in fin:
                        row = f.result()  # raises BrokenProcessPool while f is still pending
                        del pending[f]
                        done(row)
            except BrokenProcessPool:
                lost = sorted(pending.values(), key=todo.index)
                if alone and len(lost) == 1:
                    done(failed_row(lost[0], ERROR, "worker process died during this run (killed, out of "
                                                    "memory, or a crash in native code)"))
                else:
                    suspects.extend(lost)
            except BaseException:
                for f in pending:
                    f.cancel()
                raise


def _run_dask(todo: list[Task], scheduler: Any, done: Callable[[dict[str, Any]], None]) -> None:
    try:
        from dask.distributed import Client, as_completed
    except ImportError as e:  # pragma: no cover - depends on the environment
        raise InputError("executor 'dask' needs dask.distributed (pip install 'dask[distributed]')") from e
    own = False
    if isinstance(scheduler, Client):
        client = scheduler
    else:
        addr = getattr(scheduler, "scheduler_address", scheduler)
        client = Client(addr)
        own = True
    try:
        futs = {}
        for t in todo:
            futs[client.submit(_run_task_remote, t, pure=False)] = t
        for f in as_completed(list(futs)):
            t = futs[f]
            try:
                row = f.result()
            except Exception as e:  # the worker died or dask lost the task: a failed row, go on
                row = failed_row(t, ERROR, f"dask could not run it: {type(e).__name__}: {e}")
            done(row)
    finally:
        if own:
            client.close()


def _worker_init(parent_pid: int) -> None:
    """Set up a local worker process: die with the campaign, one thread, no compile notice."""
    _exit_with_parent(parent_pid)
    from .. import _jit

    _jit.disable_notice()  # the coordinator owns stderr (progress bar)
    _one_thread_per_worker()


PR_SET_PDEATHSIG = 1


def _exit_with_parent(parent_pid: int, poll_s: float = 0.5) -> None:
    """Make this worker exit when the campaign process dies, even by SIGKILL.

    On Linux the kernel sends SIGKILL to the worker when its parent dies (``prctl(PR_SET_PDEATHSIG)``);
    everywhere, a daemon thread also checks every ``poll_s`` seconds that the parent is still there
    (a worker whose parent died is re-parented, so ``os.getppid()`` changes).
    """
    if sys.platform.startswith("linux"):
        try:
            import ctypes

            libc = ctypes.CDLL(None, use_errno=True)
            libc.prctl(PR_SET_PDEATHSIG, int(signal.SIGKILL), 0, 0, 0)
        except (OSError, AttributeError):  # pragma: no cover - no prctl: the watchdog still works
            pass
    ppid = os.getppid()

    def gone() -> bool:
        if os.getppid() != ppid:
            return True
        if ppid != parent_pid:  # started through a fork server: watch the campaign itself
            try:
                os.kill(parent_pid, 0)
            except ProcessLookupError:
                return True
            except PermissionError:
                pass
        return False

    if gone():  # the parent died before the prctl took effect
        os._exit(1)

    def watch() -> None:
        while True:
            time.sleep(poll_s)
            if gone():
                os._exit(1)

    threading.Thread(target=watch, name="armplan-parent-watchdog", daemon=True).start()


def _one_thread_per_worker() -> None:
    """Worker processes already use the cores: numba gets one thread each (the threading policy
    of :mod:`armplan.backend`), so ``--jobs`` = cores does not oversubscribe the machine."""
    single_thread()
