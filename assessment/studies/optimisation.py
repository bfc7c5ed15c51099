"""Optimisation: vehicle parameters that maximise the smallest margin of the CWC to a reference curve.

The objective of a parameter vector x is the smallest margin

    m(x) = min over the scenario's points (v, a_q) with a reference of  u_cr(v, a_q; x) - u_ref(v, a_q)

(``assessment.criterion.reference``: a point has a reference where a curve of its a_q and wind angle covers its
train speed). m is maximised within bounds by a bounded method of ``scipy.optimize``: one parameter by
``minimize_scalar`` (method "bounded", Brent's method on the interval), several by ``minimize`` (method
"Powell" with bounds). m is a minimum over points, so it has kinks where the critical point changes;
both methods need no gradient and cope with them. Every evaluation of m is a full CWC of the scenario's
points (``assessment.search.evaluation.evaluate_point``), each u_cr to the search tolerance, so m is resolved to
about that tolerance and the parameter tolerance ``xatol`` should not ask for more (docs/studies.md).

A best value within ``xatol`` of its lower or upper bound is reported (:class:`StoppedAtBound`): the
search stopped at the bound, and the optimum without it may lie beyond.
"""
from __future__ import annotations

import json
import math
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from scipy.optimize import minimize, minimize_scalar

from assessment.studies.sensitivity import Parameter, nominal_value, perturbed
from wind.records import InputError


@dataclass(frozen=True)
class Bound:
    """A parameter with its bounds (absolute values)."""

    parameter: Parameter
    low: float
    high: float

    @classmethod
    def parse(cls, text: str) -> Bound:
        """``KEY.PATH=LO:HI``."""
        key, sep, rest = text.partition("=")
        try:
            low, high = (float(x) for x in rest.split(":"))
        except ValueError:
            low = high = math.nan
        if not sep or not (math.isfinite(low) and math.isfinite(high) and low < high):
            raise InputError(f"expected KEY.PATH=LO:HI with LO < HI, found {text!r}", "command line", "--param")
        return cls(Parameter.parse(key.strip()), low, high)


@dataclass(frozen=True)
class Evaluation:
    """One evaluation of the objective."""

    index: int
    values: tuple
    margin_ms: float
    critical_point: str


@dataclass(frozen=True)
class StoppedAtBound:
    """The best value of a parameter lies at (within ``xatol`` of) one of its bounds."""

    key: str
    side: str
    """``"lower"`` or ``"upper"``."""
    bound: float
    """The bound's value (absolute)."""

    def message(self) -> str:
        return f"stopped at the {self.side} bound {self.bound:g} of {self.key}: the optimum may lie beyond it"


@dataclass(frozen=True)
class OptimisationResult:
    bounds: tuple
    history: tuple
    best: Evaluation
    method: str
    message: str
    at_bounds: tuple = ()
    """:class:`StoppedAtBound` of each parameter whose best value lies at a bound, in the order of ``bounds``."""


def stopped_at_bounds(bounds: list[Bound], values, xatol: list[float]) -> tuple[StoppedAtBound, ...]:
    """The parameters whose value lies within its ``xatol`` of its lower or upper bound (the nearer one)."""
    out = []
    for b, value, tol in zip(bounds, values, xatol, strict=True):
        below, above = value - b.low, b.high - value
        if min(below, above) <= tol:
            side, bound = ("lower", b.low) if below <= above else ("upper", b.high)
            out.append(StoppedAtBound(b.parameter.key, side, bound))
    return tuple(out)


def maximise(objective: Callable[[np.ndarray], tuple[float, str]], bounds: list[tuple[float, float]],
             xatol: list[float], max_evaluations: int = 60) -> tuple[list[Evaluation], str, str]:
    """Maximise ``objective(x) -> (margin, label)`` within bounds; returns (history, method, message).

    The best evaluated point is the answer (see :class:`OptimisationResult`); evaluations are cached, so a
    method that revisits a point costs nothing.
    """
    history: list[Evaluation] = []
    cache: dict = {}

    def negative(x):
        x = np.atleast_1d(np.asarray(x, dtype=float))
        key = tuple(float(v) for v in x)
        if key not in cache:
            if len(history) >= max_evaluations:
                raise _Budget()
            margin, label = objective(np.array(key))
            cache[key] = margin
            history.append(Evaluation(len(history), key, margin, label))
        value = cache[key]
        return -value if math.isfinite(value) else math.inf

    message = "converged"
    try:
        if len(bounds) == 1:
            method = "minimize_scalar(bounded)"
            res = minimize_scalar(negative, bounds=bounds[0], method="bounded",
                                  options={"xatol": xatol[0], "maxiter": max_evaluations})
            message = str(res.message) if not res.success else message
        else:
            method = "minimize(Powell, bounds)"
            low = np.array([lo for lo, _ in bounds])
            scale = np.array([hi - lo for lo, hi in bounds])
            # Powell on the parameters scaled to [0, 1] (start: the middle), one xtol for all of them
            res = minimize(lambda y: negative(low + y * scale), np.full(len(bounds), 0.5),
                           method="Powell", bounds=[(0.0, 1.0)] * len(bounds),
                           options={"xtol": float(min(a / s for a, s in zip(xatol, scale, strict=True))),
                                    "maxfev": max_evaluations})
            message = str(res.message) if not res.success else message
    except _Budget:
        message = f"stopped after {max_evaluations} evaluations"
    return history, method, message


class _Budget(Exception):
    pass


def reference_points(inputs) -> list[tuple[float, float, float]]:
    """(train speed, a_q, u_ref) of every scenario point with a reference of the scenario's wind speed definition
    (``assessment.criterion.reference``: like with like)."""
    from assessment.criterion.reference import comparability, compare_point, reference_for
    from assessment.settings.wind_models import wind_model
    s = inputs.scenario
    key = wind_model(s.wind_model).wind_speed_key(s)
    out, unlike = [], []
    for a in s.a_q_ms2:
        curve = reference_for(inputs.references, a, s.wind_angle_deg)
        if curve is not None and comparability(curve, key):
            unlike.append(comparability(curve, key))
            continue
        for v in s.train_speeds_kmh:
            ref = compare_point(curve, v, 0.0, key).reference_ms
            if math.isfinite(ref):
                out.append((float(v), float(a), ref))
    if not out:
        why = f" ({'; '.join(unlike)})" if unlike else ""
        raise InputError("no point of the scenario has a reference curve of its wind speed definition (a curve of "
                         f"its a_q and wind angle that covers its train speed){why}: nothing to optimise",
                         inputs.scenario_file or "scenario", "reference_curves")
    return out


def smallest_margin(inputs, points) -> tuple[float, str]:
    """m and the label of the point where it occurs (NaN when a point has no valid u_cr)."""
    from assessment.search.evaluation import evaluate_point
    worst, label = math.inf, ""
    for v, a, ref in points:
        p = evaluate_point(inputs.vehicle, inputs.scenario, v, a)
        if p.status != "ok":
            return math.nan, f"{v:g} km/h, a_q {a:g}: {p.status}"
        if p.critical_wind_speed_ms - ref < worst:
            worst, label = p.critical_wind_speed_ms - ref, f"{v:g} km/h, a_q {a:g}"
    return worst, label


def optimise(inputs, bounds: list[Bound], xatol_rel: float = 1e-3, max_evaluations: int = 60) -> OptimisationResult:
    """Maximise the smallest margin to the reference curve over the parameters within their bounds."""
    points = reference_points(inputs)
    nominal = [nominal_value(inputs, b.parameter) for b in bounds]
    for b in bounds:
        if b.low * b.high <= 0:
            raise InputError(f"{b.parameter.key}: bounds {b.low:g}:{b.high:g} must not include 0 (the parameter is "
                             "scaled from its nominal value)", "command line", "--param")

    def objective(x):
        variant = inputs
        for b, p0, value in zip(bounds, nominal, x, strict=True):
            variant = perturbed(variant, b.parameter, value / p0)
        return smallest_margin(variant, points)

    xatol = [xatol_rel * (b.high - b.low) for b in bounds]
    history, method, message = maximise(objective, [(b.low, b.high) for b in bounds], xatol, max_evaluations)
    finite = [h for h in history if math.isfinite(h.margin_ms)]
    if not finite:
        raise InputError("no evaluation gave a valid margin (every u_cr failed?)", "command line", "--param")
    best = max(finite, key=lambda h: h.margin_ms)
    return OptimisationResult(tuple(bounds), tuple(history), best, method, message,
                              stopped_at_bounds(bounds, best.values, xatol))


def write_optimisation(out: str | Path, result: OptimisationResult, note: str = "", plot: bool = True) -> list[Path]:
    """optimisation_history.csv, optimisation.json, optimisation.png."""
    from assessment.io.outputs import save_figure, write_text_atomic
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    keys = [b.parameter.key for b in result.bounds]
    lines = ["evaluation," + ",".join(keys) + ",smallest_margin_ms,critical_point"]
    for h in result.history:
        values = ",".join(f"{v:.10g}" for v in h.values)
        lines.append(f"{h.index},{values},{h.margin_ms:.6f},\"{h.critical_point}\"")
    files = [out / "optimisation_history.csv", out / "optimisation.json"]
    write_text_atomic(files[0], "\n".join(lines) + "\n")
    record = {"tool": "crosswind-cwc", "study": "optimisation", "note": note, "method": result.method,
              "message": result.message, "evaluations": len(result.history),
              "bounds": {b.parameter.key: [b.low, b.high] for b in result.bounds},
              "best": {"values": dict(zip(keys, result.best.values, strict=True)),
                       "smallest_margin_ms": result.best.margin_ms, "critical_point": result.best.critical_point},
              "stopped_at_bounds": [{"parameter": a.key, "side": a.side, "bound": a.bound, "message": a.message()}
                                    for a in result.at_bounds]}
    write_text_atomic(files[1], json.dumps(record, indent=2) + "\n")
    if plot:
        from assessment.plots.studies import plot_optimisation
        files.append(out / "optimisation.png")
        save_figure(plot_optimisation(keys, result.history, result.best, note), files[-1])
    return files
