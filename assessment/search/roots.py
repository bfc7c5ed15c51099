"""Critical wind speed search: the wind speed at which the maximum unloading reaches the limit.

The seed's ``find_Vcwc`` (sec. 4) iterates simulations while varying the wind speed in a range vW until
90 % unloading. Here the search takes any callable ``unloading_at(wind_speed_ms) -> float`` (a model,
or an analytic function in the tests), widens the initial bracket when the root lies outside it, and
then runs Brent's method (scipy.optimize.brentq).
"""
import math
from collections.abc import Callable
from dataclasses import dataclass, field

from scipy.optimize import brentq

STATUS_OK = "ok"
STATUS_NOT_REACHED = "not_reached"
STATUS_AT_ZERO_WIND = "exceeded_without_wind"
STATUS_TOLERANCE = "tolerance_not_met"
STATUS_BUDGET = "max_evaluations"


class _Budget(Exception):
    pass


@dataclass(frozen=True)
class SearchResult:
    """Outcome of one critical wind speed search.

    ``wind_speed_ms`` is NaN unless ``status == "ok"`` or ``"tolerance_not_met"``; ``history`` holds every
    (wind speed [m/s], unloading [-]) evaluated, in order. ``interpolated_between`` is the pair of
    evaluated wind speeds whose secant root the result is (``unloading`` then the secant's value there,
    the limit), or None when the result is an evaluated wind speed.
    """

    wind_speed_ms: float
    unloading: float
    status: str
    reason: str
    evaluations: int
    history: tuple = field(default=(), repr=False)
    interpolated_between: tuple | None = None

    @property
    def ok(self) -> bool:
        """True when the critical wind speed was found within the tolerances."""
        return self.status == STATUS_OK


class _Counted:
    def __init__(self, func, limit, budget):
        self.func, self.limit, self.budget, self.history = func, limit, budget, []
        self.cache = {}

    def __call__(self, u):
        u = float(u)
        if u not in self.cache:
            if len(self.history) >= self.budget:
                raise _Budget()
            value = float(self.func(u))
            if not math.isfinite(value):
                raise ValueError(f"unloading is not finite at wind speed {u} m/s")
            self.cache[u] = value
            self.history.append((u, value))
        return self.cache[u] - self.limit


def _bracket(f, lo, hi, u_max):
    """Widen [lo, hi] until f changes sign; returns (lo, hi) or a status string."""
    while f(hi) < 0:
        if hi >= u_max:
            return STATUS_NOT_REACHED
        lo, hi = hi, min(u_max, hi + 1.0 * (hi - lo) + 0.5 * hi)
    while f(lo) > 0:
        if lo <= 0:
            return STATUS_AT_ZERO_WIND
        hi, lo = lo, (lo * 0.5 if lo > 2.0 else 0.0)
    return lo, hi


def critical_wind_speed(unloading_at: Callable[[float], float], limit: float = 0.9,
                        bracket_ms: tuple[float, float] = (20.0, 30.0), max_wind_speed_ms: float = 80.0,
                        tolerance_ms: float = 0.01, unloading_tolerance: float = 0.005,
                        max_evaluations: int = 60) -> SearchResult:
    """Find the wind speed at which ``unloading_at`` reaches ``limit``.

    Parameters
    ----------
    unloading_at : callable
        Maximum unloading dQ/Q0 [-] as a function of the wind speed [m/s]; assumed to grow with it.
    limit : float
        Target unloading [-] (0.9 in EN 14067-6).
    bracket_ms : (float, float)
        Initial search range [m/s] (the seed's vW), widened as needed.
    max_wind_speed_ms : float
        Upper end of the physical range [m/s]; beyond it the point is ``not_reached``.
    tolerance_ms : float
        Tolerance of the root on the wind speed [m/s].
    unloading_tolerance : float
        Accepted |dQ/Q0 - limit| at the returned wind speed [-] (the seed's ``tolerance``).
    max_evaluations : int
        Budget of calls to ``unloading_at``.

    Returns
    -------
    SearchResult
    """
    f = _Counted(unloading_at, limit, max_evaluations)
    lo, hi = float(bracket_ms[0]), float(min(bracket_ms[1], max_wind_speed_ms))
    try:
        found = _bracket(f, lo, hi, max_wind_speed_ms)
        if isinstance(found, str):
            return _no_root(found, f, limit, max_wind_speed_ms)
        lo, hi = found
        root = lo if f(lo) == 0 else hi if f(hi) == 0 else brentq(
            f, lo, hi, xtol=tolerance_ms, rtol=1e-12, maxiter=max_evaluations)
        # brentq returns its best estimate; the closest evaluated point may be better still
        u = min((p[0] for p in f.history if lo <= p[0] <= hi), key=lambda x: abs(f(x)))
        u = root if abs(f(root)) <= abs(f(u)) else u
    except _Budget:
        return SearchResult(math.nan, math.nan, STATUS_BUDGET,
                            f"no result within {max_evaluations} model evaluations", len(f.history),
                            tuple(f.history))
    value = f(u) + limit
    if abs(value - limit) > unloading_tolerance:
        return SearchResult(u, value, STATUS_TOLERANCE,
                            f"unloading {value:.4f} at {u:.3f} m/s misses {limit} by more than "
                            f"{unloading_tolerance} (discontinuous response?)", len(f.history), tuple(f.history))
    return SearchResult(u, value, STATUS_OK, "", len(f.history), tuple(f.history))


def _no_root(status, f, limit, u_max):
    if status == STATUS_NOT_REACHED:
        value = f(u_max) + limit
        reason = (f"unloading only {value:.3f} at the upper end of the physical range {u_max} m/s; "
                  f"the limit {limit} is not reached")
    else:
        value = f(0.0) + limit
        reason = f"unloading {value:.3f} already without wind reaches the limit {limit}"
    return SearchResult(math.nan, value, status, reason, len(f.history), tuple(f.history))


def secant_error_bound(u_root: float, u_a: float, u_b: float) -> float:
    """Bound on the error of the secant root u_root of two evaluations at u_a and u_b [m/s].

    Linear interpolation of a smooth f between u_a and u_b misses the root by about
    |f''/(2 f')| |u_root - u_a| |u_root - u_b| (the derivatives at points between them). For an
    unloading growing like u^p the factor is (p - 1)/(2u); the bound takes p = 5, i.e. 2/u: twice the
    factor of p = 3, and four times or more that of the exponents of the stochastic five-mass searches
    (1.1-1.9 measured between their first two runs in 160 searches: docs/benchmarks.md). The factor is
    the one near the root: with one run 15-30 % away from it, an unloading steeper than u^4 can miss by up
    to 1.35x the bound (random checks of power laws; at the measured exponents the misses stayed below a
    quarter of the tolerance).
    """
    return 2.0 * abs(u_root - u_a) * abs(u_root - u_b) / max(abs(u_root), 1e-9)


def critical_wind_speed_from_guess(unloading_at: Callable[[float], float], guess_ms: float,
                                   slope_per_ms: float | None = None, limit: float = 0.9,
                                   max_wind_speed_ms: float = 80.0, tolerance_ms: float = 0.01,
                                   unloading_tolerance: float = 0.005, max_evaluations: int = 60,
                                   secant_steps: int = 5, accept_secant_root: bool = False,
                                   amplified_slope: bool = False,
                                   same_branch: Callable[[float, float], bool] | None = None) -> SearchResult:
    """Critical wind speed from a good first guess: a Newton step with an estimated slope, then secant steps.

    For an expensive model (a transient run per evaluation) a guess within a few per cent and an
    estimated slope (from a cheap surrogate) reach the tolerance in two or three evaluations, where a
    bracketed Brent search needs five to seven. The iteration is safeguarded: a step is limited to
    30 % of the wind speed, and when the slope of the evaluated points is not positive or the steps do
    not converge within ``secant_steps``, the evaluated points seed the bracketed search of
    :func:`critical_wind_speed` (which reuses them).

    Parameters
    ----------
    unloading_at : callable
        Maximum unloading dQ/Q0 [-] as a function of the wind speed [m/s], increasing.
    guess_ms : float
        First guess of the critical wind speed [m/s].
    slope_per_ms : float or None
        Estimated d(dQ/Q0)/du at the guess [1/(m/s)]; None: a 3 % step for the second point.
    limit, max_wind_speed_ms, tolerance_ms, unloading_tolerance, max_evaluations
        As for :func:`critical_wind_speed`.
    secant_steps : int
        Steps after the first before the bracketed search takes over.
    amplified_slope : bool
        The guess is the root of a surrogate (its unloading is ``limit`` there): scale the surrogate's slope
        by the model's unloading over the surrogate's at the guess for the first step, i.e. assume the
        model's amplification of the surrogate holds for the slope too.
    accept_secant_root : bool
        Also accept the secant root u* of the last two evaluations without evaluating it, when they
        bracket the limit, :func:`secant_error_bound` is within ``tolerance_ms`` and the unloading's
        error it implies (the bound times the secant's slope) within ``unloading_tolerance``, and
        ``same_branch`` (if given) says both lie on one smooth branch of the unloading: the run at u*
        would only confirm it (it saves that run in most stochastic searches). Both tolerances are
        applied to u*, the result: the runs themselves may lie further from the limit (a first step that
        overshoots by 0.05-0.25 m/s, the miss of the quasi-static start). The bound assumes a smooth
        unloading; a maximum that switches between peaks of the time history has a kink, which
        ``same_branch`` is there to exclude.
    same_branch : callable or None
        ``same_branch(u_a, u_b)``: True when the evaluations at u_a and u_b take their maximum at the same
        place (run, running gear, instant), so that the unloading between them is one smooth branch.

    Returns
    -------
    SearchResult
        Accepted at an evaluated wind speed u_k when the next secant correction is below
        ``tolerance_ms`` and |dQ/Q0 - limit| <= ``unloading_tolerance`` there; or, with
        ``accept_secant_root``, at the secant root (``interpolated_between`` set).
    """
    f = _Counted(unloading_at, limit, max_evaluations)

    def clamp(u, around):
        return min(max(u, 0.7 * around, 1e-3), 1.3 * around, max_wind_speed_ms)

    try:
        u0 = min(max(float(guess_ms), 1e-3), max_wind_speed_ms)
        f0 = f(u0)
        if slope_per_ms is not None and math.isfinite(slope_per_ms) and slope_per_ms > 0:
            slope = slope_per_ms * (f0 + limit) / limit if amplified_slope and f0 + limit > 0 else slope_per_ms
            u1 = clamp(u0 - f0 / slope, u0)
        else:
            u1 = clamp(u0 * (1.03 if f0 < 0 else 0.97), u0)
        for _ in range(secant_steps):
            if u1 == u0:
                break
            f1 = f(u1)
            slope = (f1 - f0) / (u1 - u0)
            if not (math.isfinite(slope) and slope > 0):
                break
            step = -f1 / slope
            if abs(step) < tolerance_ms and abs(f1) <= unloading_tolerance:
                return SearchResult(u1, f1 + limit, STATUS_OK, "", len(f.history), tuple(f.history))
            root = u1 + step
            bound = secant_error_bound(root, u0, u1)
            if (accept_secant_root and f0 * f1 < 0 and bound <= tolerance_ms and slope * bound <= unloading_tolerance
                    and (same_branch is None or same_branch(u0, u1))):
                return SearchResult(root, limit, STATUS_OK,
                                    f"secant root of the runs at {min(u0, u1):.3f} and {max(u0, u1):.3f} m/s, "
                                    f"not run (error bound {bound:.4f} m/s)", len(f.history), tuple(f.history),
                                    interpolated_between=(u0, u1))
            u0, f0, u1 = u1, f1, clamp(root, u1)
    except _Budget:
        return SearchResult(math.nan, math.nan, STATUS_BUDGET, f"no result within {max_evaluations} model "
                            "evaluations", len(f.history), tuple(f.history))
    # fall back on the bracketed search, seeded with the closest evaluated points on each side
    below = [u for u, v in f.history if v < limit]
    above = [u for u, v in f.history if v > limit]
    lo = max(below) if below else min(u for u, _ in f.history) * 0.9
    hi = min(above) if above else max(u for u, _ in f.history) * 1.1
    if lo >= hi:
        lo, hi = min(lo, hi), max(lo, hi) * 1.001
    cached = dict(f.history)
    result = critical_wind_speed(lambda u: cached[u] if u in cached else unloading_at(u), limit,
                                 (lo, min(hi, max_wind_speed_ms)), max_wind_speed_ms, tolerance_ms,
                                 unloading_tolerance, max_evaluations - len(f.history))
    history = tuple(f.history) + tuple(p for p in result.history if p[0] not in cached)
    return SearchResult(result.wind_speed_ms, result.unloading, result.status, result.reason, len(history),
                        history)
