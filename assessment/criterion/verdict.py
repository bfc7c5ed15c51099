"""The verdict of a run: its points against each reference curve, the minimum margin and where it occurs,
the points without a result. The one place that decides the state of a curve and of a run; the summary
printed at the end of a run (``assessment.io.outputs.verdict_lines``) and the reports (``assessment.report``)
both read it.

A point is anything with the attributes ``status``, ``verdict``, ``margin_ms``, ``a_q_ms2``,
``wind_angle_deg``, ``train_speed_kmh``, ``ci_low_ms``, ``reference_wind_speed_ms`` and a ``row`` mapping
(the point's columns of cwc.csv: ``verdict_reason``, ``straddles_reference``, ...): a row of a finished run's
cwc.csv as the report reads it, or a row of ``assessment.runs.cwc.CWCResult.rows``.

The comparison itself is the run's (``reference_wind_speed_ms``, ``margin_ms`` and ``verdict`` of each
point, :func:`assessment.criterion.reference.compare_point`); here it is summarised per reference curve
(:attr:`CurveVerdict.state`) and overall (:attr:`Verdict.state`):

* ``fail``: at least one point lies below its reference curve (margin < 0);
* ``open``: no point lies below, but some points have no valid critical wind speed, so the curve is not
  established everywhere (for one curve: some of its points are compared, some have no result);
* ``pass``: every point has a result and every compared point lies on or above its reference curve
  (points no curve applies to are listed as not compared);
* ``not_comparable``: no point lies below, and the points a curve applies to could not be judged against it:
  the curve holds another wind speed than the CWC, or does not say which (``assessment.criterion.reference``);
* ``none``: no point could be compared (no reference curve for its a_q and wind angle, or outside the
  curve's speed range);
* ``incomplete``: the run did not finish; there is no verdict (a run's state only).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

from assessment.criterion.reference import VERDICT_FAIL, VERDICT_NOT_COMPARABLE, VERDICT_PASS, reference_for

STATES = ("pass", "fail", "open", "not_comparable", "none", "incomplete")


@dataclass(frozen=True)
class CurveVerdict:
    """The points of a run that one reference curve applies to.

    Attributes
    ----------
    curve : assessment.criterion.reference.ReferenceCurve
    index : int
        Position of the curve in the run's reference curves (inputs.yaml's ``reference_curves``).
    compared, passed, failed : tuple of points
        Points with a margin; those on or above, those below the curve.
    outside : tuple of points
        Points with a result outside the curve's speed range (not compared).
    without_result : tuple of points
        Points of the curve's a_q and wind angle without a valid critical wind speed.
    not_comparable : tuple of points
        Points with a result that could not be judged against the curve (another wind speed definition, or none
        declared); their reason is in their row's ``verdict_reason``.
    """

    curve: object
    index: int
    compared: tuple
    passed: tuple
    failed: tuple
    outside: tuple
    without_result: tuple
    not_comparable: tuple = ()

    @property
    def state(self) -> str:
        """The curve's state (one of :data:`STATES` but ``incomplete``): ``fail`` (a point below it), ``open``
        (none below, some of its points without a result), ``pass`` (points compared, all on or above),
        ``not_comparable`` (none compared, some not comparable), ``none`` (no point compared)."""
        if self.failed:
            return "fail"
        if self.compared:
            return "open" if self.without_result else "pass"
        return "not_comparable" if self.not_comparable else "none"

    @property
    def not_comparable_reason(self) -> str:
        """Why the curve's points were not judged (the first point's reason), or empty."""
        return self.not_comparable[0].row.get("verdict_reason", "") if self.not_comparable else ""

    @property
    def worst(self):
        """The compared point with the smallest margin (None when none was compared)."""
        return min(self.compared, key=lambda p: p.margin_ms) if self.compared else None

    @property
    def worst_lower_bound(self) -> tuple | None:
        """(point, margin of its confidence interval's lower bound) with the smallest such margin, for
        stochastic runs; None otherwise."""
        rows = [(p, p.ci_low_ms - p.reference_wind_speed_ms) for p in self.compared
                if math.isfinite(p.ci_low_ms) and math.isfinite(p.reference_wind_speed_ms)]
        return min(rows, key=lambda r: r[1]) if rows else None


@dataclass(frozen=True)
class Verdict:
    """A run's verdict.

    Attributes
    ----------
    state : str
        One of :data:`STATES` (see the module docstring).
    curves : tuple of CurveVerdict
    without_result : tuple of points
        Every point without a valid critical wind speed (status other than ``ok``).
    not_compared : tuple of points
        Points with a result that no reference curve applies to (or outside its speed range); the points a curve
        applies to but that could not be judged against it are the curves' ``not_comparable``.
    """

    state: str
    curves: tuple
    without_result: tuple
    not_compared: tuple

    @property
    def compared(self) -> tuple:
        return tuple(p for c in self.curves for p in c.compared)

    @property
    def worst(self) -> tuple | None:
        """(curve verdict, point) with the smallest margin over all curves; None when nothing was compared."""
        rows = [(c, c.worst) for c in self.curves if c.worst is not None]
        return min(rows, key=lambda r: r[1].margin_ms) if rows else None

    @property
    def illustrative_curves(self) -> tuple:
        """The reference curves marked illustrative (not an official reference)."""
        return tuple(c.curve for c in self.curves if c.curve.illustrative)


def run_verdict(points, references, complete: bool = True) -> Verdict:
    """Summarise a run's comparison with its reference curves.

    Parameters
    ----------
    points : sequence of points
        The run's points (the rows of cwc.csv), each with the attributes the module docstring names.
    references : sequence of assessment.criterion.reference.ReferenceCurve
        The run's reference curves (inputs.yaml).
    complete : bool
        Whether the run finished; an unfinished run has state ``incomplete``.

    Returns
    -------
    Verdict
    """
    without = tuple(p for p in points if p.status != "ok")
    curves, covered = [], set()
    for i, curve in enumerate(references):
        own = [p for p in points if reference_for([curve], p.a_q_ms2, p.wind_angle_deg) is curve]
        covered.update(id(p) for p in own)
        compared = tuple(p for p in own if p.verdict in (VERDICT_PASS, VERDICT_FAIL) and math.isfinite(p.margin_ms))
        unlike = tuple(p for p in own if p.status == "ok" and p.verdict == VERDICT_NOT_COMPARABLE)
        curves.append(CurveVerdict(
            curve, i, compared, tuple(p for p in compared if p.verdict == VERDICT_PASS),
            tuple(p for p in compared if p.verdict == VERDICT_FAIL),
            tuple(p for p in own if p.status == "ok" and p not in compared and p not in unlike),
            tuple(p for p in own if p.status != "ok"), unlike))
    not_compared = tuple(p for p in points if p.status == "ok" and
                         (id(p) not in covered or not any(p in c.compared for c in curves))
                         and not any(p in c.not_comparable for c in curves))
    if not complete:
        state = "incomplete"
    elif any(c.failed for c in curves):
        state = "fail"
    elif without:
        state = "open"
    elif any(c.compared for c in curves):
        state = "pass"
    elif any(c.not_comparable for c in curves):
        state = "not_comparable"
    else:
        state = "none"
    return Verdict(state, tuple(curves), without, not_compared)
