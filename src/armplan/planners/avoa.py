"""AVOA: the African Vultures Optimization Algorithm, faithful to its authors' MATLAB code.

Reference semantics are avoa-spec sec. 2 (the authors' MATLAB repository, "[M]"); every place
where the paper, the MATLAB code and mealpy's ``OriginalAVOA`` differ (avoa-spec sec. 3) is a
parameter (avoa-spec sec. 4), so that each reading can be run and compared:

========================  =================  ========================================================
parameter                 default ([M])      meaning of the alternatives
========================  =================  ========================================================
``hunger``                ``'code'``         ``'paper'``: ``F = (2 r1 + 1) z (1 - tau) + h g(tau)``
``t_index``               ``'zero_based'``   ``'one_based'``: ``tau = (t + 1) / T`` (mealpy)
``prob_map``              ``'code'``         ``'paper'``: P2 picks siege/rotation, P3 accumulation/Levy
``levy_scale``            ``1.0``            ``0.01``: the paper's Levy factor
``levy_std``              ``'sigma'``        ``'sigma2'``: ``u ~ N(0, sigma_u**2)`` as *std* (mealpy)
``best_update``           ``'matlab'``       ``'current_top2'`` (mealpy), ``'top2_elitist'``
``denominator_eps``       ``0.0``            ``1e-9``: added to the accumulation denominator (mealpy)
========================  =================  ========================================================

:data:`MEALPY_SWITCHES` (or ``AVOA(preset="mealpy")``) sets all seven to mealpy's values.

The whole population moves in one vectorised update per iteration: every per-vulture draw
(``z``, the guide roulette, the branch draw, the scalar coefficients) is an ``(N,)`` array and
each of the six moves is applied to its rows through a boolean mask.

Coordinate frame: AVOA is neither translation- nor scale-invariant (it multiplies and takes the
sine of raw coordinates), so results depend on the frame of the search box; see
:mod:`armplan.planners.base` for the frame the path encoding uses.
"""
from __future__ import annotations

import math
from typing import Any, Callable, ClassVar

import numpy as np

from ..errors import InputError, UnknownNameError, did_you_mean
from .base import PopulationPlanner, PopulationState, register

#: The switch values under which AVOA reproduces mealpy 3.0.2 ``OriginalAVOA`` statistically
#: (avoa-spec sec. 4). Bit-for-bit agreement is impossible: the order of random draws differs.
MEALPY_SWITCHES: dict[str, Any] = {
    "hunger": "code", "t_index": "one_based", "prob_map": "code", "levy_scale": 1.0,
    "levy_std": "sigma2", "best_update": "current_top2", "denominator_eps": 1e-9,
}

#: The authors' MATLAB semantics (the defaults), for symmetry with :data:`MEALPY_SWITCHES`.
MATLAB_SWITCHES: dict[str, Any] = {
    "hunger": "code", "t_index": "zero_based", "prob_map": "code", "levy_scale": 1.0,
    "levy_std": "sigma", "best_update": "matlab", "denominator_eps": 0.0,
}

PRESETS: dict[str, dict[str, Any]] = {"matlab": MATLAB_SWITCHES, "mealpy": MEALPY_SWITCHES}

_CHOICES: dict[str, tuple[str, ...]] = {
    "hunger": ("code", "paper"),
    "t_index": ("zero_based", "one_based"),
    "prob_map": ("code", "paper"),
    "levy_std": ("sigma", "sigma2"),
    "best_update": ("matlab", "current_top2", "top2_elitist"),
}

LEVY_BETA = 1.5

#: names of the six moves, in the order of ``state.data["moves"]``
MOVES = ("E1", "E2", "X1", "X2", "X3", "X4")


def levy_sigma(beta: float = LEVY_BETA) -> float:
    """Mantegna's ``sigma_u`` for Levy index ``beta`` (0.696575... for beta = 1.5)."""
    num = math.gamma(1 + beta) * math.sin(math.pi * beta / 2)
    den = math.gamma((1 + beta) / 2) * beta * 2 ** ((beta - 1) / 2)
    return (num / den) ** (1 / beta)


def hunger_g(tau: float | np.ndarray, w: float) -> float | np.ndarray:
    """The disturbance term ``g(tau) = sin^w(pi tau / 2) + cos(pi tau / 2) - 1`` (avoa-spec S3)."""
    a = np.pi * np.asarray(tau) / 2
    return np.sin(a) ** w + np.cos(a) - 1


def _is_num(v: Any) -> bool:
    return isinstance(v, (int, float, np.integer, np.floating)) and not isinstance(v, bool) and math.isfinite(v)


@register
class AVOA(PopulationPlanner):
    """African Vultures Optimization Algorithm (avoa-spec sec. 2, the authors' MATLAB semantics).

    Parameters
    ----------
    l1, l2 : probability that the guide is Best1 / nominal probability of Best2 (as in [M],
        ``l2`` has no effect: the guide is Best2 with probability ``1 - l1``)
    w : exponent of the hunger disturbance term
    p1 : exploration, probability of move E1 (else E2)
    p2, p3 : exploitation branch probabilities; which stage each belongs to is ``prob_map``
    hunger, t_index, prob_map, levy_scale, levy_std, best_update, denominator_eps :
        the switches of avoa-spec sec. 4 (see the module docstring); defaults are [M]
    preset : optional ``"matlab"`` or ``"mealpy"``; fills in the seven switches (explicit
        keyword arguments win). Not stored: ``params`` always holds the expanded values.
    population, iterations, waypoints, max_evaluations, time_limit_s, repair :
        see :class:`~armplan.planners.base.PopulationPlanner`

    ``state.data`` holds the guide archive (``best1_x``, ``best1_f``, ``best2_x``, ``best2_f``),
    the number of NaN coordinates replaced by the S12 guard (``nan_repairs``) and how often each
    move was used (``moves``, counts in the order of :data:`MOVES`).
    """

    name: ClassVar[str] = "avoa"
    description: ClassVar[str] = ("African Vultures Optimization Algorithm, the authors' MATLAB semantics "
                                  "(switches reproduce the paper or mealpy)")
    reference: ClassVar[str] = ("B. Abdollahzadeh, F. S. Gharehchopogh, S. Mirjalili, African vultures "
                                "optimization algorithm: A new nature-inspired metaheuristic algorithm for "
                                "global optimization problems, Comput. Ind. Eng. 158 (2021) 107408; "
                                "MATLAB code github.com/Benyamin-abdollahzadeh/"
                                "African-vultures-optimization-algorithm @30adc95")
    defaults: ClassVar[dict[str, Any]] = {
        **PopulationPlanner.defaults,
        "l1": 0.8, "l2": 0.2, "w": 2.5, "p1": 0.6, "p2": 0.4, "p3": 0.6,
        **MATLAB_SWITCHES,
    }

    def __init__(self, preset: str | None = None, **params: Any) -> None:
        if preset is not None:
            if preset not in PRESETS:
                raise UnknownNameError(f"planner '{self.name}': unknown preset '{preset}'"
                                       f"{did_you_mean(preset, PRESETS)}; valid: {', '.join(sorted(PRESETS))}")
            params = {**PRESETS[preset], **params}
        super().__init__(**params)

    def _check_params(self, p: dict[str, Any]) -> None:
        super()._check_params(p)
        for k in ("l1", "l2", "p1", "p2", "p3"):
            if not (_is_num(p[k]) and 0.0 <= p[k] <= 1.0):
                raise InputError(f"{k}: must be a probability in [0, 1], got {p[k]!r}")
        if not (_is_num(p["w"]) and p["w"] > 0):
            raise InputError(f"w: must be a finite number > 0, got {p['w']!r}")
        if not (_is_num(p["levy_scale"]) and p["levy_scale"] > 0):
            raise InputError(f"levy_scale: must be a finite number > 0, got {p['levy_scale']!r}")
        if not (_is_num(p["denominator_eps"]) and p["denominator_eps"] >= 0):
            raise InputError(f"denominator_eps: must be a finite number >= 0, got {p['denominator_eps']!r}")
        for k, valid in _CHOICES.items():
            if p[k] not in valid:
                raise UnknownNameError(f"{k}: unknown value {p[k]!r}{did_you_mean(str(p[k]), valid)}; "
                                       f"valid: {', '.join(valid)}")

    # -- population -----------------------------------------------------------------------------
    def initialize(self, rng: np.random.Generator, lb: np.ndarray, ub: np.ndarray, n: int) -> np.ndarray:
        """S1: ``x_ij = lb_j + U(0, 1) (ub_j - lb_j)``."""
        return lb + rng.random((n, len(lb))) * (ub - lb)

    def setup(self, state: PopulationState) -> None:
        """S2 on the evaluated initial population; Best1 = Best2 = (0-vector, +inf) before it."""
        d = state.X.shape[1]
        state.data.update(best1_x=np.zeros(d), best1_f=np.inf, best2_x=np.zeros(d), best2_f=np.inf,
                          nan_repairs=0, moves=np.zeros(len(MOVES), dtype=np.int64))
        self._update_bests(state)

    def step(self, state: PopulationState, evaluate: Callable[[np.ndarray], np.ndarray]) -> None:
        """One iteration: move all N vultures (S3-S9, S12), evaluate, replace (S10), update bests (S2)."""
        Xn = self.move(state)
        state.X, state.fit = self._evaluate_offspring(state, Xn, evaluate)
        self._update_bests(state)

    def _evaluate_offspring(self, state: PopulationState, Xn: np.ndarray,
                            evaluate: Callable[[np.ndarray], np.ndarray]) -> tuple[np.ndarray, np.ndarray]:
        """The new population and its fitness; AVOA replaces unconditionally (S10)."""
        return Xn, evaluate(Xn)

    # -- S2: the guide archive ---------------------------------------------------------------
    def _update_bests(self, state: PopulationState) -> None:
        """Update Best1/Best2 from the evaluated population ``state.X, state.fit``.

        ``'matlab'`` is [M]'s sequential rule (index order, strict comparisons, the old Best1 is
        discarded, not demoted), computed in closed form: Best1 is the first minimiser if it beats
        the old Best1; Best2 is the first minimiser among the vultures that were strictly worse than
        the running Best1 when they were visited, if it beats the old Best2.
        """
        d, X, f = state.data, state.X, state.fit
        mode = self.params["best_update"]
        if mode == "matlab":
            run = np.minimum.accumulate(np.concatenate(([d["best1_f"]], f)))[:-1]  # Best1 before visiting i
            cand = np.where(f > run, f, np.inf)
            j = int(np.argmin(cand))
            if cand[j] < d["best2_f"]:
                d["best2_x"], d["best2_f"] = X[j].copy(), float(cand[j])
            i = int(np.argmin(f))
            if f[i] < d["best1_f"]:
                d["best1_x"], d["best1_f"] = X[i].copy(), float(f[i])
            return
        if mode == "current_top2":  # mealpy: the two best of the current population, no memory
            pool_x, pool_f = X, f
        else:  # top2_elitist: the best two ever seen (a demoting archive)
            pool_x = np.vstack([d["best1_x"][None], d["best2_x"][None], X])
            pool_f = np.concatenate(([d["best1_f"], d["best2_f"]], f))
        o = np.argsort(pool_f, kind="stable")[:2]  # stable = index order on ties, as a sequential scan
        d["best1_x"], d["best1_f"] = pool_x[o[0]].copy(), float(pool_f[o[0]])
        d["best2_x"], d["best2_f"] = pool_x[o[1]].copy(), float(pool_f[o[1]])

    # -- S3-S9: the vectorised move ----------------------------------------------------------
    def hunger_rate(self, state: PopulationState, z: np.ndarray) -> np.ndarray:
        """S3-S4: ``F`` for every vulture; ``h`` and ``r1`` are drawn once per iteration."""
        p, rng = self.params, state.rng
        t = state.t + (1 if p["t_index"] == "one_based" else 0)
        tau = t / state.T
        h = rng.uniform(-2.0, 2.0)
        r1 = rng.random()
        g = float(hunger_g(tau, p["w"]))
        if p["hunger"] == "code":
            return ((2 * r1 + 1) * (1 - tau) + h * g) * z
        return (2 * r1 + 1) * z * (1 - tau) + h * g

    def levy(self, rng: np.random.Generator, shape: tuple[int, ...]) -> np.ndarray:
        """S8: Mantegna Levy steps ``levy_scale * u / |v|^(1/beta)``."""
        sig = levy_sigma(LEVY_BETA)
        std = sig if self.params["levy_std"] == "sigma" else sig ** 2
        u = rng.normal(0.0, std, shape)
        v = rng.normal(0.0, 1.0, shape)
        return self.params["levy_scale"] * u / np.abs(v) ** (1 / LEVY_BETA)

    def move(self, state: PopulationState) -> np.ndarray:
        """S3-S9 and the S12 NaN guard for the whole population; returns the clamped ``x'``."""
        p, rng = self.params, state.rng
        X, lb, ub = state.X, state.lb, state.ub
        n, _ = X.shape
        d = state.data
        b1, b2 = d["best1_x"], d["best2_x"]

        # per-vulture draws (arrays, one entry per vulture; entries of unused branches are discarded)
        z = rng.uniform(-1.0, 1.0, n)
        F = self.hunger_rate(state, z)
        use_b1 = rng.random(n) <= p["l1"]  # [M] roulette: first index with u <= cumsum([L1, L2])
        branch = rng.random(n)
        q1 = rng.random(n)  # c = 2 q1 (E1, X1); r2 (E2); r5 (X2)
        q2 = rng.random(n)  # r3 (E2); r4 (X1); r6 (X2) -- independent of q1: "a fresh draw at each use"
        R = np.where(use_b1[:, None], b1, b2)

        a = np.abs(F)
        explore = a >= 1
        stage1 = (a >= 0.5) & ~explore
        stage2 = a < 0.5
        pa, pb = (p["p3"], p["p2"]) if p["prob_map"] == "code" else (p["p2"], p["p3"])
        masks = (explore & (branch < p["p1"]), explore & (branch >= p["p1"]),
                 stage1 & (branch < pa), stage1 & (branch >= pa),
                 stage2 & (branch < pb), stage2 & (branch >= pb))
        d["moves"] += [int(m.sum()) for m in masks]
        Fc = F[:, None]
        Xn = np.empty_like(X)
        with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
            m = masks[0]  # E1
            if m.any():
                Xn[m] = R[m] - np.abs(2 * q1[m, None] * R[m] - X[m]) * Fc[m]
            m = masks[1]  # E2: the scalar F is subtracted from every coordinate
            if m.any():
                Xn[m] = R[m] - Fc[m] + q1[m, None] * (lb + q2[m, None] * (ub - lb))
            m = masks[2]  # X1 siege
            if m.any():
                Xn[m] = np.abs(2 * q1[m, None] * R[m] - X[m]) * (Fc[m] + q2[m, None]) - (R[m] - X[m])
            m = masks[3]  # X2 rotational flight; trig of the raw coordinates (radians)
            if m.any():
                xm, Rm = X[m], R[m]
                s1 = Rm * (q1[m, None] * xm / (2 * np.pi)) * np.cos(xm)
                s2 = Rm * (q2[m, None] * xm / (2 * np.pi)) * np.sin(xm)
                Xn[m] = Rm - (s1 + s2)
            m = masks[4]  # X3 accumulation: both bests, F multiplies the whole quotient
            if m.any():
                xm, eps = X[m], p["denominator_eps"]
                A1 = b1 - (b1 * xm) / (b1 - xm * xm + eps) * Fc[m]
                A2 = b2 - (b2 * xm) / (b2 - xm * xm + eps) * Fc[m]
                Xn[m] = (A1 + A2) / 2
            m = masks[5]  # X4 aggressive Levy flight, a D-vector per vulture
            if m.any():
                Rm = R[m]
                Xn[m] = Rm - np.abs(Rm - X[m]) * self.levy(rng, Rm.shape) * Fc[m]

        # S12: 0/0 in X3 (or inf - inf) gives NaN, which a clamp would not remove
        bad = np.isnan(Xn)
        if bad.any():
            cols = np.nonzero(bad)[1]
            Xn[bad] = lb[cols] + rng.random(len(cols)) * (ub[cols] - lb[cols])
            d["nan_repairs"] += int(bad.sum())
        return np.clip(Xn, lb, ub)  # S9; also maps +-inf to the bounds
