"""Reference wind curves (e.g. a CRWC the user transcribed from the TSI) and the comparison of a
characteristic wind curve with them (margin and verdict per point).

A comparison is only made like with like: a reference curve declares which wind speed its values are
(``wind_speed_definition``, one of :data:`WIND_SPEED_DEFINITIONS`), and a point is compared only with a curve of
its own definition (the wind model's, ``assessment.wind_models``). Otherwise the point's verdict is
:data:`VERDICT_NOT_COMPARABLE`, with the reason; a curve that declares nothing is still drawn, but nothing is
judged against it."""
from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from wind.records import spec

VERDICT_PASS, VERDICT_FAIL, VERDICT_NONE = "pass", "fail", ""
VERDICT_NOT_COMPARABLE = "not comparable"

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
        return (f"the reference curve {curve.name!r} holds {WIND_SPEED_DEFINITIONS[curve.wind_speed_definition]}s, "
                f"the CWC {WIND_SPEED_DEFINITIONS.get(definition, definition)}s")
    return ""


def compare_point(curve: ReferenceCurve | None, train_speed_kmh: float, critical_wind_speed_ms: float,
                  definition: str = "steady") -> tuple[float, float, str, str]:
    """Reference wind speed, margin, verdict and the verdict's reason of one CWC point.

    Parameters
    ----------
    curve : ReferenceCurve or None
        The curve for the point's a_q and wind angle (:func:`reference_for`).
    train_speed_kmh, critical_wind_speed_ms : float
        The point [km/h, m/s].
    definition : str
        Which wind speed ``critical_wind_speed_ms`` is (a key of :data:`WIND_SPEED_DEFINITIONS`).

    Returns
    -------
    (float, float, str, str)
        Reference wind speed at the train speed [m/s] (linear interpolation, NaN outside the curve's
        range), margin u_cr - u_ref [m/s], and "pass" (margin >= 0), "fail", :data:`VERDICT_NOT_COMPARABLE`
        (the curve holds another wind speed, or does not say which: margin NaN, the reason given) or "" (no
        curve, outside its range, no critical wind speed).
    """
    if curve is None:
        return math.nan, math.nan, VERDICT_NONE, ""
    v = curve.train_speed_kmh
    if not v[0] <= train_speed_kmh <= v[-1]:
        return math.nan, math.nan, VERDICT_NONE, ""
    ref = float(np.interp(train_speed_kmh, v, curve.wind_speed_ms))
    if not math.isfinite(critical_wind_speed_ms):
        return ref, math.nan, VERDICT_NONE, ""
    why = comparability(curve, definition)
    if why:
        return ref, math.nan, VERDICT_NOT_COMPARABLE, why
    margin = critical_wind_speed_ms - ref
    return ref, margin, VERDICT_PASS if margin >= 0 else VERDICT_FAIL, ""
