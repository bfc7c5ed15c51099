"""Nonlinear force characteristics of suspension elements (pure Python; no Exudyn).

A bump stop's piecewise-linear characteristic is written as a sum of hinges,
F(d) = sum_k c_k max(d - d_k, 0), with d the deflection beyond contact, d_k the table deflections and c_k
the slope changes. The same expression is evaluated with Python's ``max`` (tests, Python user
functions) or with ``exudyn.symbolic`` (symbolic user functions), so both versions are one formula.
"""
from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from vehicles.records import BumpStop


def hinge_terms(deflection: Sequence[float], force: Sequence[float]) -> list[tuple[float, float]]:
    """Hinge positions and slope changes of a piecewise-linear characteristic through (0, 0).

    Parameters
    ----------
    deflection : sequence of float
        Increasing deflections beyond contact, starting at 0 [m].
    force : sequence of float
        Force at each deflection, starting at 0 [N].

    Returns
    -------
    list of (float, float)
        (d_k, c_k): hinge position [m] and slope change [N/m]; the last slope continues beyond the table.
    """
    pairs = zip(deflection, deflection[1:], force, force[1:], strict=False)   # consecutive table points
    slopes = [(f1 - f0) / (d1 - d0) for d0, d1, f0, f1 in pairs]
    terms, previous = [], 0.0
    for d, s in zip(deflection, slopes, strict=False):  # one slope fewer than points
        if s != previous:
            terms.append((float(d), s - previous))
        previous = s
    return terms


def bump_stop_force(x: Any, stop: BumpStop, maximum: Callable = max, select: Callable | None = None) -> Any:
    """Force of a bump stop at relative displacement x, with the sign of a spring force (like k*x).

    Parameters
    ----------
    x : float or symbolic
        Relative displacement from the design position [m].
    stop : records.vehicle.BumpStop
        Gaps and characteristic.
    maximum : callable
        ``max`` for floats, ``exudyn.symbolic.max`` when recording a symbolic user function.
    select : callable, optional
        ``select(condition, if_true, if_false)``: when given, each direction's sum of hinges is evaluated
        only beyond its gap (``exudyn.symbolic.IfThenElse`` in a symbolic user function, which then skips
        the hinges while the stop is open, so an open stop costs one comparison; docs/benchmarks.md, "Bogie
        supports, anti-roll bar in the secondary element").
        The value is the same: every hinge of a direction is zero up to its gap.

    Returns
    -------
    float or symbolic
        Positive beyond the positive gap, negative beyond the negative gap, zero in between [N].
    """
    terms = hinge_terms(stop.deflection, stop.force)
    total = 0.0
    for clearance, sign in ((stop.clearance_positive, 1.0), (stop.clearance_negative, -1.0)):
        if clearance is None:
            continue
        beyond = sign * x - clearance          # deflection beyond contact (> 0 in contact)
        part = 0.0
        for d, c in terms:
            part = part + c * maximum(beyond - d, 0.0)
        total = total + sign * (part if select is None else select(beyond > 0.0, part, 0.0))
    return total


def float_select(condition: Any, if_true: Any, if_false: Any) -> Any:
    """The ``select`` of :func:`bump_stop_force` for floats (the twin of ``exudyn.symbolic.IfThenElse``)."""
    return if_true if condition else if_false
