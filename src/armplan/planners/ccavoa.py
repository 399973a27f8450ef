"""CC-AVOA: AVOA with Logistic chaotic initialisation and Cauchy mutation (avoa-spec sec. 5).

The AVOA core is *exactly* :class:`~armplan.planners.avoa.AVOA` with the same switches, so the
two CC operators are the only difference between the arms of a comparison; each operator can be
switched off (``chaotic_init``, ``cauchy``) for ablations. With both off, CC-AVOA is AVOA bit for
bit (same seed, same draws).

Resolved ambiguities (avoa-spec 5.1-5.2):

* Logistic map ``s <- eta s (1 - s)`` with ``eta = 4`` (only eta = 4 covers (0, 1)); one orbit
  per dimension over the N individuals, ``x0_j ~ U(0, 1)`` from the run's rng, redrawn near the
  degenerate points {0, 1/4, 1/2, 3/4, 1} (and the fixed point ``1 - 1/eta``); an iterate that
  reaches exactly 0 or 1 is redrawn. Mapped linearly to the box.
* Cauchy mutation ``m = clamp(x' + sigma * C)``, ``C = tan((xi - 1/2) pi)`` with ``xi ~ U(0, 1)``
  (the paper's Eq. 24; D independent standard Cauchy draws), ``sigma = cauchy_c * (ub - lb)``,
  applied to every vulture after its AVOA move, every iteration. The ``(N, D)`` uniforms ``xi``
  are item 3 of the draw order of :mod:`armplan.planners.avoa` (drawn with the AVOA draws, before
  the move; the mutant starts from the evaluated, possibly repaired ``x'``). ``xi = 0`` would give
  ``C ~ -1.6e16``, which the clamp maps to the bound.
  ``cauchy_mode='greedy'`` (default) evaluates ``x'`` and ``m`` and keeps ``m`` only if strictly
  better (2N evaluations per iteration); ``'always'`` is the literal reading (``x' <- m``, N).
"""
from __future__ import annotations

from typing import Callable, ClassVar

import numpy as np

import time

from ..params import Param, extend
from ..problems.base import Problem
from ._seeding import roadmap_paths, waypoints_on_path
from .avoa import AVOA, MATLAB_SWITCHES
from .base import Outcome, PopulationState, prune, register

CAUCHY_MODES = ("greedy", "always")
#: initialisations: ``chaotic`` (the paper), ``roadmap`` (seeded), ``auto`` (roadmap in point worlds)
INITS = ("auto", "chaotic", "roadmap")

#: initial values of the Logistic map that lead to a fixed point or to 0 at eta = 4
_DEGENERATE = np.array([0.0, 0.25, 0.5, 0.75, 1.0])


def logistic_population(rng: np.random.Generator, n: int, d: int, eta: float = 4.0,
                        tol: float = 1e-6) -> np.ndarray:
    """``(n, d)`` Logistic-map samples in (0, 1): one orbit of length ``n`` per dimension.

    Row 0 is ``x0_j ~ U(0, 1)``, redrawn while within ``tol`` of a degenerate point; row ``i + 1``
    is ``eta * row_i * (1 - row_i)``. An iterate equal to 0 or 1 (the orbit would stick at 0)
    is replaced by a fresh non-degenerate draw. No burn-in.
    """
    bad_pts = np.append(_DEGENERATE, 1.0 - 1.0 / eta)

    def fresh(k: int) -> np.ndarray:
        v = rng.random(k)
        while True:
            redo = np.abs(v[:, None] - bad_pts[None, :]).min(axis=1) < tol
            if not redo.any():
                return v
            v[redo] = rng.random(int(redo.sum()))

    S = np.empty((n, d))
    S[0] = fresh(d)
    for i in range(1, n):  # the orbit is sequential in i; all d orbits advance at once
        s = eta * S[i - 1] * (1.0 - S[i - 1])
        stuck = (s <= 0.0) | (s >= 1.0)
        if stuck.any():
            s[stuck] = fresh(int(stuck.sum()))
        S[i] = s
    return S


def cauchy_variates(xi: np.ndarray) -> np.ndarray:
    """Standard Cauchy variates ``tan((xi - 1/2) pi)`` from uniforms (the paper's Eq. 24; both backends)."""
    return np.tan(np.pi * (xi - 0.5))


def cauchy_mutant(X: np.ndarray, C: np.ndarray, sigma: np.ndarray, lb: np.ndarray, ub: np.ndarray) -> np.ndarray:
    """``clamp(X + sigma * C)``, a pure function (numpy reference)."""
    return np.clip(X + sigma * C, lb, ub)


def greedy_select(Xn: np.ndarray, f: np.ndarray, Xm: np.ndarray, fm: np.ndarray) -> tuple[np.ndarray, np.ndarray, int]:
    """Keep the mutant row where strictly better (numpy reference); returns ``(X, f, kept)``."""
    keep = fm < f
    Xn[keep] = Xm[keep]
    return Xn, np.where(keep, fm, f), int(keep.sum())


@register
class CCAVOA(AVOA):
    """CC-AVOA (Liang et al. 2026): AVOA + Logistic chaotic init + Cauchy mutation.

    Parameters
    ----------
    chaotic_init : use the Logistic-map initialisation (else AVOA's uniform S1)
    eta : Logistic control parameter, in (0, 4]; the paper asks for the chaotic regime >= 3.57
    cauchy : apply the Cauchy mutation
    cauchy_c : mutation scale as a fraction of each coordinate's range (``sigma_j = c (ub_j - lb_j)``)
    cauchy_mode : ``'greedy'`` (keep the mutant only if strictly better; 2N evaluations per
        iteration) or ``'always'`` (the literal reading; N evaluations per iteration)
    All AVOA parameters and switches apply unchanged (see :class:`~armplan.planners.avoa.AVOA`).

    ``state.data["cauchy_kept"]`` counts the mutants that were kept.

    Defaults are the spec's (greedy, c = 0.01, eta = 4). On 2d-dense at N=50, T=500 (docs/avoa.md)
    neither c = 0.001 nor c = 0.05 was better; ``'always'`` was clearly worse.
    """

    name: ClassVar[str] = "ccavoa"
    description: ClassVar[str] = ("CC-AVOA: AVOA with Logistic chaotic initialisation and Cauchy mutation "
                                  "(greedy by default)")
    reference: ClassVar[str] = ("Liang et al., Path Planning for Robotic Arm Obstacle Avoidance Based on the "
                                "Improved African Vulture Optimization Algorithm, Actuators 15(1) (2026) 43, "
                                "doi:10.3390/act15010043; core: " + AVOA.reference)
    PARAMS: ClassVar[tuple[Param, ...]] = extend(
        AVOA.PARAMS,
        Param("chaotic_init", True, "bool", "Logistic-map initial population (else AVOA's uniform S1)"),
        Param("eta", 4.0, "float", "Logistic control parameter (chaotic from 3.57; only 4 covers (0, 1))",
              range=(0.0, 4.0), open=(True, False)),
        Param("cauchy", True, "bool", "apply the Cauchy mutation after every move"),
        Param("cauchy_c", 0.01, "float", "mutation scale as a fraction of each coordinate's range",
              range=(0.0, None), open=(True, False)),
        Param("cauchy_mode", "greedy", "str", "'greedy': keep a mutant only if strictly better (2N evaluations "
              "per iteration); 'always': the literal reading (N)", choices=CAUCHY_MODES),
        # beyond the paper (docs/avoa.md, "Why the population never reaches a feasible path")
        Param("init", "auto", "str", "initial population: 'chaotic' (the paper), 'roadmap' (seed init_share of "
              "the vultures with roadmap paths), 'auto' (roadmap in point worlds, chaotic in arm worlds)",
              choices=INITS),
        Param("init_share", 0.2, "float", "fraction of the vultures seeded from roadmap paths (at least one per path)",
              range=(0.0, 1.0), open=(True, False)),
        Param("init_paths", 4, "int", "roadmap paths in distinct homotopy classes to seed from", range=(1, None)),
        Param("init_samples", None, "int", "roadmap samples per round (null: 400 in 2-D, 1200 in 3-D)",
              range=(10, None)),
        # rounds double after the third, so a world without a path pays for all of them. 8 since the
        # compiled free-space tests (session 4): 3-D no-path tuning worlds 0-19 end in at most 2.1 s
        # (0.66 s with 6 rounds), and the 3-D narrow tuning worlds connect 20/20 (19/20 with 6);
        # session 3 had 6 because the numpy tests made 10 rounds cost 20-127 s (docs/avoa.md)
        Param("init_rounds", 8, "int", "roadmap rounds before the chaotic population is used alone",
              range=(1, None)),
        # 2-D default 0: there uniform samples find the suite's slots, and bridge nodes in clutter crowd the
        # k nearest neighbours (longer seed paths on the tuning seeds); 3-D: the holes need them
        Param("init_bridge", None, "float", "bridge tests per roadmap round as a multiple of init_samples (nodes in "
              "narrow passages, point tests only); 0: uniform samples only; null: 4 in 3-D, 0 in 2-D",
              range=(0.0, None)),
    )

    def _fused_mode(self) -> int | None:
        cls = type(self)
        same = all(getattr(cls, m) is getattr(CCAVOA, m) for m in
                   ("step", "draw", "move", "_evaluate_offspring", "_update_bests", "_draws_cauchy", "_mutate",
                    "_cauchy_sigma"))
        if not same:
            return None
        if not self.params["cauchy"]:
            return 0
        return 1 if self.params["cauchy_mode"] == "greedy" else 2

    def _greedy(self) -> bool:
        return bool(self.params["cauchy"]) and self.params["cauchy_mode"] == "greedy"

    def evals_per_iteration(self, n: int) -> int:
        return 2 * n if self._greedy() else n

    @classmethod
    def presets(cls) -> dict[str, dict[str, Any]]:
        """AVOA's switch presets, plus ``"paper"``: the faithful CC-AVOA (chaotic initialisation only)."""
        return {**super().presets(), "paper": {**MATLAB_SWITCHES, "init": "chaotic"}}

    def initialize(self, rng: np.random.Generator, lb: np.ndarray, ub: np.ndarray, n: int) -> np.ndarray:
        """Logistic-map population mapped linearly to the box (or AVOA's S1 when ablated); with a
        roadmap initialisation, the first ``init_share`` of the vultures are the roadmap paths
        (exactly, then cycled with a small Gaussian spread of 1 % of the box)."""
        if not self.params["chaotic_init"]:
            X = super().initialize(rng, lb, ub, n)
        else:
            X = lb + logistic_population(rng, n, len(lb), float(self.params["eta"])) * (ub - lb)
        seeds = getattr(self, "_seed_rows", None)
        if seeds:
            m = min(n, max(len(seeds), int(round(float(self.params["init_share"]) * n))))
            for i in range(m):
                x = seeds[i % len(seeds)]
                if i >= len(seeds):
                    x = x + rng.normal(0.0, 0.01, x.shape) * (ub - lb)
                X[i] = x
        return X

    def init_mode(self, problem: Problem) -> str:
        """``"roadmap"`` or ``"chaotic"`` for this problem (``init="auto"``: roadmap in point worlds;
        in arm worlds every roadmap edge is a continuous whole-arm motion check, which costs more
        than the whole CC-AVOA run, so they keep the paper's initialisation)."""
        mode = self.params["init"]
        if mode == "auto":
            return "chaotic" if getattr(problem.world, "is_arm", False) else "roadmap"
        return mode

    def _plan(self, problem: Problem, rng: np.random.Generator, deadline: float | None) -> Outcome:
        if self.init_mode(problem) != "roadmap":
            return super()._plan(problem, rng, deadline)
        p = self.params
        t0 = time.perf_counter()
        samples = p["init_samples"] or (400 if problem.dim == 2 else 1200)
        paths, checks = roadmap_paths(problem, rng, deadline, int(samples), 12, int(p["init_paths"]),
                                      max_rounds=int(p["init_rounds"]),
                                      bridge=int(round(self._bridge(problem) * samples)))
        t_roadmap = time.perf_counter() - t0
        k = self._waypoints(problem)
        rows: list[np.ndarray] = []
        if paths:
            pruned = [prune(problem, q) for q in paths]
            if p["waypoints"] is None:  # enough waypoints for every bend of the roadmap paths
                k = max(k, max(len(q) - 2 for q in pruned))
            rows = [waypoints_on_path(q, k).ravel() for q in pruned if len(q) - 2 <= k]
        self._seed_rows = rows
        try:
            out = self._plan_k(problem, rng, deadline, k)
        finally:
            self._seed_rows = None
        out.extras.update(roadmap_checks=checks, roadmap_paths=len(rows), roadmap_s=t_roadmap, waypoints=k)
        if not rows and out.path is None:
            out.message += (f"; the roadmap initialisation found no path either ({p['init_rounds']} rounds of "
                            f"{samples} samples): start and goal may not be connected")
        return out

    def _bridge(self, problem: Problem) -> float:
        b = self.params["init_bridge"]
        return float(b) if b is not None else (4.0 if problem.dim >= 3 else 0.0)

    def setup(self, state: PopulationState) -> None:
        super().setup(state)
        state.data["cauchy_kept"] = 0

    def _draws_cauchy(self) -> bool:
        return bool(self.params["cauchy"])

    def _cauchy_sigma(self, lb: np.ndarray, ub: np.ndarray) -> np.ndarray:
        return self.params["cauchy_c"] * (ub - lb)

    def _mutate(self, state: PopulationState, X: np.ndarray, xi: np.ndarray | None = None) -> np.ndarray:
        """The clamped Cauchy mutant of ``X`` from the uniforms ``xi`` (drawn here if not given)."""
        r = self._run(state)
        if xi is None:
            xi = state.rng.random(X.shape)
        return r.ops.cauchy_mutant(X, cauchy_variates(xi), r.sigma, r.lb, r.ub)

    def _evaluate_offspring(self, state: PopulationState, Xn: np.ndarray,
                            evaluate: Callable[[np.ndarray], np.ndarray],
                            xi: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
        if not self.params["cauchy"]:
            return super()._evaluate_offspring(state, Xn, evaluate, xi)
        if self.params["cauchy_mode"] == "always":
            Xm = self._mutate(state, Xn, xi)
            state.data["cauchy_kept"] += len(Xm)
            return Xm, evaluate(Xm)
        f = evaluate(Xn)  # evaluate() may repair Xn in place; the mutant starts from the repaired x'
        Xm = self._mutate(state, Xn, xi)
        fm = evaluate(Xm)
        Xn, f, kept = self._run(state).ops.greedy_select(Xn, f, Xm, fm)
        state.data["cauchy_kept"] += int(kept)
        return Xn, f
