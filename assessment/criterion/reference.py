"""Reference wind curves (e.g. a CRWC the user transcribed from the TSI) and the comparison of a
characteristic wind curve with them (margin and verdict per point).

A comparison is only made like with like: a reference curve declares which wind speed its values are
(``wind_speed_definition``, one of :data:`WIND_SPEED_DEFINITIONS`), and a point is compared only with a curve of
its own definition (the wind model's, ``assessment.settings.wind_models``). Otherwise the point's verdict is
:data:`VERDICT_NOT_COMPARABLE`, with the reason; a curve that declares nothing is still drawn, but nothing is
judged against it."""
from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from wind.records import spec

VERDICT_PASS, VERDICT_FAIL, VERDICT_NONE = "pass", "fail", ""
VERDICT_NOT_COMPARABLE = "not comparable"

DECISION_RULES = ("simple_acceptance", "guarded")
"""How a point's uncertainty enters its verdict (ILAC-G8 terms): ``simple_acceptance`` judges the critical wind
speed itself (for the stochastic method the mean over the realisations, as EN 14067-6 Annex J reads as the seed
describes it); ``guarded`` judges the lower end of its uncertainty (the confidence interval's lower bound, or the
search's tolerance below a steady or gust result), so a point passes only when that lies on or above the curve."""

WIND_SPEED_DEFINITIONS = {
    "steady": "steady wind speed",
    "gust_peak": "gust peak wind speed",
    "gust_mean": "gust mean wind speed",
    "stochastic_mean": "mean wind speed (mean over realisations)",
}
"""Which wind speed a critical wind speed (and a reference curve) is stated in: key -> the text the outputs carry
(``wind_speed_definition`` of cwc.csv). Steady wind; the Chinese-hat gust's peak or its mean wind speed
(``gust.reported_speed``); the stochastic method's mean wind speed, averaged over the realisations (EN 14067-6
Annex J as the seed describes it)."""


@dataclass(frozen=True)
class ReferenceCurve:
    """Points of a reference wind curve with their provenance."""

    name: str = spec("-", "curve name")
    source: str = spec("-", "where the points come from (document, table, page)")
    illustrative: bool = spec("-", "true when the points are NOT an official reference (e.g. not the TSI)")
    a_q_ms2: float = spec("m/s^2", "unbalanced lateral acceleration the curve applies to", min=-3.0, max=3.0)
    wind_angle_deg: float = spec("deg", "wind angle the curve applies to", min=0.0, max=180.0)
    train_speed_kmh: tuple = spec("km/h", "train speeds", min=0.0, max=600.0, increasing=True, min_length=2)
    wind_speed_ms: tuple = spec("m/s", "reference wind speed at each train speed", min=0.0, max=200.0,
                                same_length_as="train_speed_kmh")
    wind_speed_definition: str = spec(
        "-", "which wind speed the curve's values are: steady (steady wind), gust_peak or gust_mean (the Chinese-hat "
        "gust's peak or mean wind speed), stochastic_mean (the mean wind speed, averaged over realisations); a point "
        "is judged only against a curve of its own definition; empty: not declared, nothing is judged against the "
        "curve (it is drawn)", "", choices=("",) + tuple(WIND_SPEED_DEFINITIONS))
    description: str = spec("-", "free text", "")


def reference_for(curves: Sequence[ReferenceCurve], a_q_ms2: float, wind_angle_deg: float,
                  atol: float = 1e-9) -> ReferenceCurve | None:
    """The reference curve that applies to (a_q, wind angle), or None."""
    for curve in curves:
        if abs(curve.a_q_ms2 - a_q_ms2) <= atol and abs(curve.wind_angle_deg - wind_angle_deg) <= atol:
            return curve
    return None


def comparability(curve: ReferenceCurve, definition: str) -> str:
    """Why a point whose wind speed is of ``definition`` (a key of :data:`WIND_SPEED_DEFINITIONS`) cannot be judged
    against ``curve``; empty when it can."""
    if not curve.wind_speed_definition:
        return (f"the reference curve {curve.name!r} does not say which wind speed it holds (add "
                f"wind_speed_definition: one of {', '.join(WIND_SPEED_DEFINITIONS)})")
    if curve.wind_speed_definition != definition:
        stated = WIND_SPEED_DEFINITIONS[curve.wind_speed_definition]
        return (f"the reference curve {curve.name!r} is stated in {stated}, "
                f"the CWC in {WIND_SPEED_DEFINITIONS.get(definition, definition)}")
    return ""


class Comparison(NamedTuple):
    """One CWC point against its reference curve."""

    reference_ms: float
    """The reference wind speed at the point's train speed [m/s] (NaN: no curve, or outside its range)."""
    margin_ms: float
    """u_cr - u_ref [m/s] (NaN when not judged)."""
    verdict: str
    """"pass", "fail", :data:`VERDICT_NOT_COMPARABLE`, or "" (no curve, outside its range, no result)."""
    reason: str
    """Why the point was not comparable, or what the guarded rule decided on; empty otherwise."""
    straddles: bool
    """The point's uncertainty interval contains the reference wind speed (lower < u_ref <= upper)."""


def compare_point(curve: ReferenceCurve | None, train_speed_kmh: float, critical_wind_speed_ms: float,
                  definition: str = "steady", rule: str = "simple_acceptance",
                  interval_ms: tuple[float, float] = (math.nan, math.nan)) -> Comparison:
    """One CWC point against its reference curve, by the decision rule.

    Parameters
    ----------
    curve : ReferenceCurve or None
        The curve for the point's a_q and wind angle (:func:`reference_for`).
    train_speed_kmh, critical_wind_speed_ms : float
        The point [km/h, m/s].
    definition : str
        Which wind speed ``critical_wind_speed_ms`` is (a key of :data:`WIND_SPEED_DEFINITIONS`).
    rule : str
        One of :data:`DECISION_RULES`.
    interval_ms : (float, float)
        The point's uncertainty interval (lower, upper) [m/s]: the confidence interval of a stochastic mean, or
        u_cr -+ the search's tolerance.

    Returns
    -------
    Comparison
        Verdict "pass" when the judged value (u_cr, or with ``guarded`` the interval's lower end) lies on or above
        the reference, "fail" below; :data:`VERDICT_NOT_COMPARABLE` when the curve holds another wind speed or does
        not say which (margin NaN, the reason given); "" without a curve, outside its speed range, or without a
        critical wind speed.
    """
    if rule not in DECISION_RULES:
        raise ValueError(f"decision rule {rule!r}: expected one of {', '.join(DECISION_RULES)}")
    if curve is None:
        return Comparison(math.nan, math.nan, VERDICT_NONE, "", False)
    v = curve.train_speed_kmh
    if not v[0] <= train_speed_kmh <= v[-1]:
        return Comparison(math.nan, math.nan, VERDICT_NONE, "", False)
    ref = float(np.interp(train_speed_kmh, v, curve.wind_speed_ms))
    if not math.isfinite(critical_wind_speed_ms):
        return Comparison(ref, math.nan, VERDICT_NONE, "", False)
    why = comparability(curve, definition)
    if why:
        return Comparison(ref, math.nan, VERDICT_NOT_COMPARABLE, why, False)
    low, high = interval_ms
    straddles = bool(math.isfinite(low) and math.isfinite(high) and low < ref <= high)
    margin = critical_wind_speed_ms - ref
    if rule == "guarded":
        if not math.isfinite(low):
            raise ValueError("the guarded decision rule needs the point's uncertainty interval")
        passed = low >= ref
        reason = "" if passed == (margin >= 0) else (
            f"guarded acceptance: the interval's lower end {low:.3f} m/s lies below the reference {ref:.3f} m/s")
    else:
        passed, reason = margin >= 0, ""
    return Comparison(ref, margin, VERDICT_PASS if passed else VERDICT_FAIL, reason, straddles)
