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

**Structure of one iteration.** Every random number the iteration needs is drawn first (:func:`draw`),
then the move is a pure function of the population, the draws and the guides (:func:`plan_moves`
turns the uniforms into hunger rates and move codes, :func:`apply_moves` moves every vulture).
Both exist twice: the vectorised numpy reference here (boolean masks per move) and numba loops in
:mod:`armplan.planners._avoa_kernels`, with the same signatures behind one dispatch
(:mod:`armplan.planners._avoa_ops`); ``backend`` picks one (``'auto'``: numba when it imports).
Both backends consume the same random stream, so they follow the same trajectory up to the ulp
differences of ``cos``/``sin``/``pow`` (which chaos amplifies over long runs).

**Draw order** (per iteration; one Generator call each, always in this order):

1. ``rng.random(2 + 5 N)``: ``h = -2 + 4 u[0]`` and ``r1 = u[1]`` (S3, shared by all vultures),
   then the per-vulture block ``U = u[2:].reshape(N, 5)``, columns
   ``[z', guide, branch, q1, q2]``: ``z = -1 + 2 z'`` (S4), the guide roulette (Best1 iff
   ``guide <= l1``), the branch draw against P1 / P2 / P3, and the two coefficient draws
   ``c = 2 q1`` (E1, X1), ``(r2, r3) = (q1, q2)`` (E2), ``r4 = q2`` (X1), ``(r5, r6) = (q1, q2)``
   (X2). Each vulture takes one move, so every scalar it uses is a fresh independent draw.
2. ``rng.standard_normal((K4, 2 D))``: ``K4`` is the number of vultures whose move is X4, which
   block 1 alone determines; one row per X4 vulture in index order, ``[n_1..n_D, m_1..m_D]``, Levy
   step ``levy_scale * std * n_j / |m_j|^(1/beta)`` (S8).
3. CC-AVOA with ``cauchy=True`` only: ``rng.random((N, D))``, the Cauchy uniforms ``xi``
   (:mod:`armplan.planners.ccavoa`).
4. Only if the move produced NaN coordinates (S12, rare): ``rng.random(k)`` for the ``k`` NaN
   coordinates in row-major order, ``x = lb_j + u (ub_j - lb_j)``.

Per-run constants (the ``tau`` and ``g(tau)`` schedules, probabilities, the Levy factor, the switches
as ints, work arrays) are computed once in :meth:`AVOA.setup` (``state.data["_run"]``).

Coordinate frame: AVOA is neither translation- nor scale-invariant (it multiplies and takes the
sine of raw coordinates), so results depend on the frame of the search box; see
:mod:`armplan.planners.base` for the frame the path encoding uses.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Callable, ClassVar, NamedTuple

import numpy as np

from ..backend import BACKEND, resolve
from ..errors import UnknownNameError, did_you_mean
from ..params import Param, extend
from ._avoa_ops import Ops, implementation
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

#: ``paper``: the faithful AVOA of docs/reproduction.md, the authors' MATLAB semantics (the defaults)
PRESETS: dict[str, dict[str, Any]] = {"matlab": MATLAB_SWITCHES, "mealpy": MEALPY_SWITCHES, "paper": MATLAB_SWITCHES}

_CHOICES: dict[str, tuple[str, ...]] = {
    "hunger": ("code", "paper"),
    "t_index": ("zero_based", "one_based"),
    "prob_map": ("code", "paper"),
    "levy_std": ("sigma", "sigma2"),
    "best_update": ("matlab", "current_top2", "top2_elitist"),
}

LEVY_BETA = 1.5

#: names of the six moves, in the order of ``state.data["moves"]`` (and of the move codes 0..5)
MOVES = ("E1", "E2", "X1", "X2", "X3", "X4")
E1, E2, X1, X2, X3, X4 = range(6)

#: columns of the per-vulture uniform block ``U`` (draw order item 1)
U_Z, U_GUIDE, U_BRANCH, U_Q1, U_Q2 = range(5)
N_UNIFORM = 5


#: iterations whose ``tau``/``g(tau)`` are precomputed per run; later ones are computed per block, so
#: memory does not grow with the iteration budget
SCHEDULE_CAP = 1 << 14


def schedule_tau(t0: int, t1: int, T: int, one_based: bool) -> np.ndarray:
    """``tau`` of iterations ``t0 .. t1 - 1`` of ``T`` (``t / T``, or ``(t + 1) / T`` one-based)."""
    return (np.arange(t0, t1) + (1 if one_based else 0)) / T


def levy_sigma(beta: float = LEVY_BETA) -> float:
    """Mantegna's ``sigma_u`` for Levy index ``beta`` (0.696575... for beta = 1.5)."""
    num = math.gamma(1 + beta) * math.sin(math.pi * beta / 2)
    den = math.gamma((1 + beta) / 2) * beta * 2 ** ((beta - 1) / 2)
    return (num / den) ** (1 / beta)


def hunger_g(tau: float | np.ndarray, w: float) -> float | np.ndarray:
    """The disturbance term ``g(tau) = sin^w(pi tau / 2) + cos(pi tau / 2) - 1`` (avoa-spec S3)."""
    a = np.pi * np.asarray(tau) / 2
    return np.sin(a) ** w + np.cos(a) - 1


def hunger_rates(z: np.ndarray, h: float, r1: float, tau: float, g: float, paper: bool = False) -> np.ndarray:
    """S3-S4: ``F`` for every vulture. Code form ``((2 r1 + 1)(1 - tau) + h g) z``; paper form
    ``(2 r1 + 1) z (1 - tau) + h g`` (``h ~ U(-2, 2)``, ``r1 ~ U(0, 1)`` shared, ``z ~ U(-1, 1)``)."""
    if paper:
        return (2.0 * r1 + 1.0) * z * (1.0 - tau) + h * g
    return ((2.0 * r1 + 1.0) * (1.0 - tau) + h * g) * z


def move_codes(F: np.ndarray, branch: np.ndarray, p1: float, pa: float, pb: float) -> np.ndarray:
    """Move code (0..5, see :data:`MOVES`) of every vulture from its hunger rate and branch draw.

    ``|F| >= 1``: E1 if ``branch < p1`` else E2; ``0.5 <= |F| < 1``: X1 if ``branch < pa`` else
    X2; ``|F| < 0.5``: X3 if ``branch < pb`` else X4. ``(pa, pb)`` is ``(p3, p2)`` under
    ``prob_map='code'`` and ``(p2, p3)`` under ``'paper'``.
    """
    a = np.abs(F)
    code = np.where(a >= 1.0, np.where(branch < p1, E1, E2),
                    np.where(a >= 0.5, np.where(branch < pa, X1, X2), np.where(branch < pb, X3, X4)))
    return code.astype(np.int64)


def plan_moves(U: np.ndarray, h: float, r1: float, tau: float, g: float, hunger_paper: bool,
               p1: float, pa: float, pb: float) -> tuple[np.ndarray, np.ndarray]:
    """Hunger rates ``F`` (:func:`hunger_rates`) and move codes (:func:`move_codes`) from the
    uniform block ``U`` and the iteration's ``h``, ``r1``."""
    F = hunger_rates(-1.0 + 2.0 * U[:, U_Z], h, r1, tau, g, hunger_paper)
    return F, move_codes(F, U[:, U_BRANCH], p1, pa, pb)


class Draws(NamedTuple):
    """The random numbers of one iteration (see the module docstring for the draw order)."""

    h: float
    r1: float
    U: np.ndarray  # (N, 5) per-vulture uniforms
    F: np.ndarray  # (N,) hunger rates (derived from h, r1, U)
    code: np.ndarray  # (N,) move codes (derived from F and U)
    G: np.ndarray  # (K4, 2D) Levy normals of the X4 vultures
    xi: np.ndarray | None  # (N, D) Cauchy uniforms, CC-AVOA only


def draw(rng: np.random.Generator, n: int, d: int, tau: float, g: float, hunger_paper: bool,
         p1: float, pa: float, pb: float, cauchy: bool = False) -> Draws:
    """Items 1-3 of the draw order with numpy Generator calls (the reference)."""
    u = rng.random(2 + N_UNIFORM * n)
    h, r1 = -2.0 + 4.0 * float(u[0]), float(u[1])
    U = u[2:].reshape(n, N_UNIFORM)
    F, code = plan_moves(U, h, r1, tau, g, hunger_paper, p1, pa, pb)
    G = rng.standard_normal((int(np.count_nonzero(code == X4)), 2 * d))
    xi = rng.random((n, d)) if cauchy else None
    return Draws(h, r1, U, F, code, G, xi)


def levy_steps(G: np.ndarray, levy_c: float) -> np.ndarray:
    """S8: the ``(K4, D)`` Levy steps ``levy_c * n / |m|^(1/beta)`` from the normals ``G = [n | m]``;
    ``levy_c = levy_scale * std`` (``std`` = sigma_u or sigma_u**2, ``levy_std``). Both backends."""
    d = G.shape[1] // 2
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        return levy_c * G[:, :d] / np.abs(G[:, d:]) ** (1.0 / LEVY_BETA)


def nan_guard(Xn: np.ndarray, rng: np.random.Generator, lb: np.ndarray, ub: np.ndarray) -> int:
    """S12 (draw item 4), in place: every NaN coordinate of ``Xn`` becomes ``lb_j + u (ub_j - lb_j)``.

    0/0 in X3 (or inf - inf) gives NaN, which a clamp would not remove. One ``rng.random(k)`` for
    the ``k`` NaN coordinates in row-major order; returns ``k``.
    """
    bad = np.isnan(Xn)
    cols = np.nonzero(bad)[1]
    lo, hi = lb[cols], ub[cols]
    Xn[bad] = np.clip(lo + rng.random(len(cols)) * (hi - lo), lo, hi)
    return len(cols)


def apply_moves(X: np.ndarray, F: np.ndarray, code: np.ndarray, U: np.ndarray, L: np.ndarray,
                b1: np.ndarray, b2: np.ndarray, lb: np.ndarray, ub: np.ndarray, l1: float,
                eps: float) -> tuple[np.ndarray, int]:
    """S4-S9 for the whole population, a pure function (numpy reference, masks per move).

    ``L`` holds the Levy steps (:func:`levy_steps`) of the X4 vultures in index order; ``eps`` is
    ``denominator_eps``. Returns ``(x', n_nan)``: ``x'`` clamped to ``[lb, ub]`` except for NaN
    coordinates, which are left in place for the S12 guard (it needs draw item 4) and counted.
    """
    n, d = X.shape
    q1, q2 = U[:, U_Q1, None], U[:, U_Q2, None]
    R = np.where((U[:, U_GUIDE] <= l1)[:, None], b1, b2)  # [M] roulette: first u <= cumsum([L1, L2])
    Fc = F[:, None]
    Xn = np.empty_like(X)
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        m = code == E1
        if m.any():
            Xn[m] = R[m] - np.abs(2.0 * q1[m] * R[m] - X[m]) * Fc[m]
        m = code == E2  # the scalar F is subtracted from every coordinate
        if m.any():
            Xn[m] = R[m] - Fc[m] + q1[m] * (lb + q2[m] * (ub - lb))
        m = code == X1  # siege
        if m.any():
            Xn[m] = np.abs(2.0 * q1[m] * R[m] - X[m]) * (Fc[m] + q2[m]) - (R[m] - X[m])
        m = code == X2  # rotational flight; trig of the raw coordinates (radians)
        if m.any():
            xm, Rm = X[m], R[m]
            s1 = Rm * (q1[m] * xm / (2.0 * np.pi)) * np.cos(xm)
            s2 = Rm * (q2[m] * xm / (2.0 * np.pi)) * np.sin(xm)
            Xn[m] = Rm - (s1 + s2)
        m = code == X3  # accumulation: both bests, F multiplies the whole quotient
        if m.any():
            xm = X[m]
            A1 = b1 - (b1 * xm) / (b1 - xm * xm + eps) * Fc[m]
            A2 = b2 - (b2 * xm) / (b2 - xm * xm + eps) * Fc[m]
            Xn[m] = (A1 + A2) / 2.0
        m = code == X4  # aggressive Levy flight, a D-vector per vulture
        if m.any():
            Rm = R[m]
            Xn[m] = Rm - np.abs(Rm - X[m]) * L[: len(Rm)] * Fc[m]
    n_nan = int(np.count_nonzero(np.isnan(Xn)))
    np.clip(Xn, lb, ub, out=Xn)  # S9; also maps +-inf to the bounds; NaN stays NaN
    return Xn, n_nan


def archive_update(X: np.ndarray, f: np.ndarray, best1: tuple[np.ndarray, float],
                   best2: tuple[np.ndarray, float], mode: str) -> tuple[tuple[np.ndarray, float],
                                                                         tuple[np.ndarray, float]]:
    """S2 guide archive update, numpy reference; returns the new ``(Best1, Best2)`` as (x, f) pairs.

    ``'matlab'`` is [M]'s sequential rule (index order, strict comparisons, the old Best1 is
    discarded, not demoted), computed in closed form: Best1 is the first minimiser if it beats
    the old Best1; Best2 is the first minimiser among the vultures that were strictly worse than
    the running Best1 when they were visited, if it beats the old Best2. ``'current_top2'``: the
    two best of ``f`` (mealpy); ``'top2_elitist'``: the best two ever seen (a demoting archive).
    Ties go to the lower index, as in a sequential scan.
    """
    (x1, f1), (x2, f2) = best1, best2
    if mode == "matlab":
        run = np.minimum.accumulate(np.concatenate(([f1], f)))[:-1]  # Best1 before visiting i
        cand = np.where(f > run, f, np.inf)
        j = int(np.argmin(cand))
        if cand[j] < f2:
            x2, f2 = X[j].copy(), float(cand[j])
        i = int(np.argmin(f))
        if f[i] < f1:
            x1, f1 = X[i].copy(), float(f[i])
        return (x1, f1), (x2, f2)
    if mode == "current_top2":
        pool_x, pool_f = X, f
    else:
        pool_x = np.vstack([x1[None], x2[None], X])
        pool_f = np.concatenate(([f1, f2], f))
    o = np.argsort(pool_f, kind="stable")[:2]  # stable = index order on ties, as a sequential scan
    return (pool_x[o[0]].copy(), float(pool_f[o[0]])), (pool_x[o[1]].copy(), float(pool_f[o[1]]))


@dataclass
class _Run:
    """Per-run constants and work arrays (built once in ``setup``; ``state.data["_run"]``)."""

    key: tuple  # (N, D, planner, T, lb, ub) it was built for
    ops: Ops  # the backend's operators (armplan.planners._avoa_ops)
    cauchy: bool
    tau: np.ndarray  # (min(T, SCHEDULE_CAP),) tau_t
    g: np.ndarray  # (min(T, SCHEDULE_CAP),) g(tau_t)
    hunger_paper: bool
    p1: float
    pa: float
    pb: float
    l1: float
    levy_c: float
    eps: float
    mode: int  # 0 matlab, 1 current_top2, 2 top2_elitist
    lb: np.ndarray
    ub: np.ndarray
    sigma: np.ndarray | None  # Cauchy scale (CC-AVOA)


_MODES = {"matlab": 0, "current_top2": 1, "top2_elitist": 2}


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
    backend : ``'auto'`` (numba kernels when numba imports, else numpy), ``'numba'`` or
        ``'numpy'`` (the vectorised reference). Same random stream either way.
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
    PARAMS: ClassVar[tuple[Param, ...]] = extend(
        PopulationPlanner.PARAMS,
        Param("l1", 0.8, "float", "probability that the guide is Best1", range=(0.0, 1.0)),
        Param("l2", 0.2, "float", "nominal probability of Best2 (no effect, as in [M]: Best2 has 1 - l1)",
              range=(0.0, 1.0)),
        Param("w", 2.5, "float", "exponent of the hunger disturbance term g(tau)", range=(0.0, None),
              open=(True, False)),
        Param("p1", 0.6, "float", "exploration: probability of move E1 (else E2)", range=(0.0, 1.0)),
        Param("p2", 0.4, "float", "exploitation branch probability (stage per prob_map)", range=(0.0, 1.0)),
        Param("p3", 0.6, "float", "exploitation branch probability (stage per prob_map)", range=(0.0, 1.0)),
        Param("hunger", "code", "str", "hunger-rate formula: 'code' ([M]) or 'paper'", choices=_CHOICES["hunger"]),
        Param("t_index", "zero_based", "str", "tau = t / T ('zero_based', [M]) or (t + 1) / T (mealpy)",
              choices=_CHOICES["t_index"]),
        Param("prob_map", "code", "str", "which exploitation stage P2 and P3 belong to ('code' [M] or 'paper')",
              choices=_CHOICES["prob_map"]),
        Param("levy_scale", 1.0, "float", "Levy step factor (1.0 [M]; the paper's 0.01)", range=(0.0, None),
              open=(True, False)),
        Param("levy_std", "sigma", "str", "Levy numerator std: sigma_u ([M]) or sigma_u**2 (mealpy)",
              choices=_CHOICES["levy_std"]),
        Param("best_update", "matlab", "str", "guide-archive update rule ([M], mealpy's, or elitist top 2)",
              choices=_CHOICES["best_update"]),
        Param("denominator_eps", 0.0, "float", "added to the accumulation denominator (0 [M]; 1e-9 mealpy)",
              range=(0.0, None)),
        BACKEND,
    )

    def __init__(self, preset: str | None = None, **params: Any) -> None:
        if preset is not None:
            presets = self.presets()
            if preset not in presets:
                raise UnknownNameError(f"planner '{self.name}': unknown preset '{preset}'"
                                       f"{did_you_mean(preset, presets)}; valid: {', '.join(sorted(presets))}")
            params = {**presets[preset], **params}
        super().__init__(**params)

    @classmethod
    def presets(cls) -> dict[str, dict[str, Any]]:
        """Named parameter sets (``preset=NAME``)."""
        return PRESETS

    def uses_numba(self) -> bool:
        """Whether this planner runs the numba kernels (``backend`` and numba's availability)."""
        return resolve(self.params["backend"]) == "numba"

    # -- per-run constants -----------------------------------------------------------------------
    def _draws_cauchy(self) -> bool:
        """Whether an iteration draws the Cauchy uniforms (draw item 3); CC-AVOA overrides."""
        return False

    def _cauchy_sigma(self, lb: np.ndarray, ub: np.ndarray) -> np.ndarray | None:
        return None

    def _make_run(self, state: PopulationState) -> _Run:
        p = self.params
        n, d = state.X.shape
        T = int(state.T)
        tau = schedule_tau(0, min(T, SCHEDULE_CAP), T, p["t_index"] == "one_based")
        pa, pb = (p["p3"], p["p2"]) if p["prob_map"] == "code" else (p["p2"], p["p3"])
        sig = levy_sigma(LEVY_BETA)
        lb = np.ascontiguousarray(state.lb, dtype=float)
        ub = np.ascontiguousarray(state.ub, dtype=float)
        return _Run(key=(n, d, self, T, state.lb, state.ub), ops=implementation(self.params["backend"]),
                    cauchy=self._draws_cauchy(), tau=tau, g=np.asarray(hunger_g(tau, float(p["w"])), dtype=float),
                    hunger_paper=p["hunger"] == "paper", p1=float(p["p1"]), pa=float(pa), pb=float(pb),
                    l1=float(p["l1"]), levy_c=float(p["levy_scale"]) * (sig if p["levy_std"] == "sigma" else sig ** 2),
                    eps=float(p["denominator_eps"]), mode=_MODES[p["best_update"]], lb=lb, ub=ub,
                    sigma=self._cauchy_sigma(lb, ub))

    def _run(self, state: PopulationState) -> _Run:
        """The run constants of ``state`` (rebuilt if the state's shape, T or box changed)."""
        r = state.data.get("_run")
        if r is None or r.key[4] is not state.lb or r.key[5] is not state.ub or r.key[3] != state.T \
                or r.key[:2] != state.X.shape[:2] or r.key[2] is not self:
            r = state.data["_run"] = self._make_run(state)
        return r

    # -- population -----------------------------------------------------------------------------
    def initialize(self, rng: np.random.Generator, lb: np.ndarray, ub: np.ndarray, n: int) -> np.ndarray:
        """S1: ``x_ij = lb_j + U(0, 1) (ub_j - lb_j)``."""
        return lb + rng.random((n, len(lb))) * (ub - lb)

    def setup(self, state: PopulationState) -> None:
        """S2 on the evaluated initial population; Best1 = Best2 = (0-vector, +inf) before it."""
        d = state.X.shape[1]
        state.data.update(best1_x=np.zeros(d), best1_f=np.inf, best2_x=np.zeros(d), best2_f=np.inf,
                          nan_repairs=0, moves=np.zeros(len(MOVES), dtype=np.int64))
        state.data["_run"] = self._make_run(state)
        self._update_bests(state)

    def step(self, state: PopulationState, evaluate: Callable[[np.ndarray], np.ndarray]) -> None:
        """One iteration: draw, move all N vultures (S3-S9, S12), evaluate, replace (S10), bests (S2)."""
        dr = self.draw(state)
        Xn = self.move(state, dr)
        state.X, state.fit = self._evaluate_offspring(state, Xn, evaluate, dr.xi)
        self._update_bests(state)

    def _iterate(self, state: PopulationState, evaluate: Callable[[np.ndarray], np.ndarray], objective: Any,
                 t0: int, max_ev: int | None, deadline: float | None, best: dict[str, Any], count: list[int],
                 hist: list[float]) -> str:
        """The backend's loop: the numba one runs the fused loop (:mod:`armplan.planners._avoa_fused`,
        same numbers) when the objective is a compiled point-world objective and no subclass changed a
        step (:meth:`_fused_mode`); else, and for numpy, the reference loop."""
        return self._run(state).ops.iterate(self, state, evaluate, objective, t0, max_ev, deadline, best, count,
                                            hist)

    def _fused_mode(self) -> int | None:
        """0 for plain AVOA, or ``None`` when a subclass changed the iteration (no fused loop)."""
        cls = type(self)
        same = all(getattr(cls, m) is getattr(AVOA, m) for m in
                   ("step", "draw", "move", "_evaluate_offspring", "_update_bests", "_draws_cauchy"))
        return 0 if same else None

    def _evaluate_offspring(self, state: PopulationState, Xn: np.ndarray,
                            evaluate: Callable[[np.ndarray], np.ndarray],
                            xi: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
        """The new population and its fitness; AVOA replaces unconditionally (S10)."""
        return Xn, evaluate(Xn)

    # -- S2: the guide archive ---------------------------------------------------------------
    def _update_bests(self, state: PopulationState) -> None:
        """Update Best1/Best2 from the evaluated population ``state.X, state.fit`` (see
        :func:`archive_update`)."""
        d = state.data
        (d["best1_x"], d["best1_f"]), (d["best2_x"], d["best2_f"]) = self._run(state).ops.archive_update(
            state.X, state.fit, (d["best1_x"], d["best1_f"]), (d["best2_x"], d["best2_f"]), self.params["best_update"])

    # -- S3-S9: draws, then the pure move ------------------------------------------------------
    def draw(self, state: PopulationState) -> Draws:
        """Draw items 1-3 of the module docstring for iteration ``state.t``.

        The numba backend draws the same numbers with one compiled call (needs a real
        ``numpy.random.Generator``; any other rng object goes through the numpy calls). Counts the
        moves in ``state.data["moves"]``.
        """
        r, rng = self._run(state), state.rng
        n, d = state.X.shape
        t = int(state.t)
        if 0 <= t < len(r.tau):
            tau, g = float(r.tau[t]), float(r.g[t])
        else:
            # past the precomputed schedule: the same array formula, so the fused loop agrees
            ta = schedule_tau(t, t + 1, state.T, self.params["t_index"] == "one_based")
            tau, g = float(ta[0]), float(np.asarray(hunger_g(ta, float(self.params["w"])))[0])
        dr = r.ops.draw(rng, n, d, tau, g, r.hunger_paper, r.p1, r.pa, r.pb, r.cauchy)
        state.data["moves"] += np.bincount(dr.code, minlength=len(MOVES))
        return dr

    def move(self, state: PopulationState, draws: Draws | None = None) -> np.ndarray:
        """S3-S9 and the S12 NaN guard for the whole population; returns the clamped ``x'``.

        ``draws`` defaults to :meth:`draw` (which also counts the moves in ``state.data``).
        """
        r = self._run(state)
        dr = self.draw(state) if draws is None else draws
        d = state.data
        X = state.X
        L = levy_steps(dr.G, r.levy_c)
        Xn, n_nan = r.ops.apply_moves(X, dr.F, dr.code, dr.U, L, d["best1_x"], d["best2_x"], r.lb, r.ub, r.l1, r.eps)
        if n_nan:
            d["nan_repairs"] += nan_guard(Xn, state.rng, r.lb, r.ub)
        return Xn
