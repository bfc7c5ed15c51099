"""Plots of characteristic wind curves against reference curves (like seed Fig. 1 and Fig. 19).

:func:`plot_cwc` draws one run (one colour per a_q), :func:`plot_cwc_comparison` several runs on one
axes (one colour per run, one marker and line style per a_q), e.g. the five-mass and a multibody model
of one vehicle. A point is anything with the attributes of ``assessment.search.evaluation.CWCPoint`` that are
drawn (``train_speed_kmh``, ``a_q_ms2``, ``critical_wind_speed_ms``, ``status``, ``ci_low_ms``,
``ci_high_ms``, ``realisations``); a reference curve anything with those of
``assessment.criterion.reference.ReferenceCurve``. Every label and the legend lie inside the figure: the legend
goes below the axes, where it covers no point, and the figure grows with it.

What the figure marks besides the curves:

* points without a valid critical wind speed (``status`` not "ok"): a cross on the bottom axis at their train
  speed, in the colour of their a_q, legend "no valid u_cr" with their statuses;
* points whose verdict is :data:`~assessment.criterion.reference.VERDICT_FAIL` (below their reference curve) or
  :data:`~assessment.criterion.reference.VERDICT_NOT_COMPARABLE` (the curve holds another wind speed): a ring or a
  square around the point, one legend entry each. The verdicts are the result's own (``result.rows()``) or
  the points' ``verdict`` attribute (a report's points read from ``cwc.csv``);
* the confidence interval of a stochastic mean: a band over the train speed where a curve has two or more
  such points, error bars where it has one; the legend shows the artist drawn, with the confidence level;
* the vehicle and the run identifier (``result.vehicle``, ``result.run_id``) under the title, when known;
  in the comparison, each run's identifier (``CurveSet.run_id``) in its legend entries.
"""
from __future__ import annotations

import math
import textwrap
from dataclasses import dataclass
from typing import TYPE_CHECKING

from assessment.plots.legends import legend_below
from assessment.criterion.reference import VERDICT_FAIL, VERDICT_NOT_COMPARABLE

if TYPE_CHECKING:   # matplotlib is imported inside the functions
    from matplotlib.figure import Figure

MARKERS = ("o", "s", "^", "D", "v", "P", "X", "*")
LINE_STYLES = ("-", "-.", ":", (0, (5, 1)), (0, (3, 1, 1, 1, 1, 1)))
REFERENCE_STYLES = ("--", (0, (8, 3)), (0, (2, 2)), (0, (6, 2, 1, 2)))
LABEL_WIDTH = 46
"""Characters per line of the y-axis label before it wraps."""


@dataclass(frozen=True)
class CurveSet:
    """The points of one run to draw, with the label of the run (comparison plots).

    Attributes
    ----------
    label : str
        Legend name of the run.
    points : tuple
        CWC points (see the module docstring).
    wind_speed_definition : str
        What the critical wind speeds refer to (``CWCResult.wind_speed_definition``).
    references : tuple
        The run's reference curves (drawn once even when several runs share them).
    confidence : float
        The confidence level of its intervals (stochastic runs; NaN: not known), named in the legend.
    run_id : str
        The run's identifier (``CWCResult.run_id``), in the run's legend entries; empty: not shown.
    """

    label: str
    points: tuple
    wind_speed_definition: str = "steady wind speed"
    references: tuple = ()
    confidence: float = math.nan
    run_id: str = ""


def _finite(value) -> bool:
    return value is not None and isinstance(value, (int, float)) and math.isfinite(value)


def _ok_points(points):
    return [p for p in points if p.status == "ok" and _finite(p.critical_wind_speed_ms)]


def _level_text(level) -> str:
    """'95 % ' for a confidence level of 0.95 (empty when unknown)."""
    try:
        level = float(level)
    except (TypeError, ValueError):
        return ""
    return f"{100 * level:g} % " if math.isfinite(level) else ""


def _draw_points(ax, points, color, label, marker="o", linestyle="-", band_label=None,
                 failed_label=None, level=None) -> None:
    """One curve: the valid points joined, their confidence intervals, crosses on the bottom axis for the points
    without a valid critical wind speed."""
    ok = sorted(_ok_points(points), key=lambda p: p.train_speed_kmh)
    ax.plot([p.train_speed_kmh for p in ok], [p.critical_wind_speed_ms for p in ok], marker=marker,
            linestyle=linestyle, color=color, ms=4, label=label)
    with_ci = [p for p in ok if _finite(p.ci_low_ms) and _finite(p.ci_high_ms)]
    if with_ci:
        ci_label = band_label or (f"{_level_text(level)}confidence interval of the mean, "
                                  f"N = {with_ci[0].realisations}")
        _draw_intervals(ax, with_ci, color, ci_label)
    bad = [p for p in points if p not in ok]
    if bad:
        statuses = ", ".join(dict.fromkeys(str(p.status) for p in bad))
        # on the bottom axis (x in data, y in axes units): the crosses do not stretch the wind-speed axis
        ax.plot([p.train_speed_kmh for p in bad], [0.0] * len(bad), "x", color=color, ms=7, mew=1.5,
                transform=ax.get_xaxis_transform(), clip_on=False, zorder=5,
                label=f"{failed_label or 'no valid u_cr'} ({statuses})")


def _draw_intervals(ax, points, color, label) -> None:
    """Confidence intervals of stochastic means: a band where two or more points have one (seed Fig. 19), error
    bars at a single point; the legend entry is the artist drawn (a patch for the band, a bar for the bars)."""
    v = [p.train_speed_kmh for p in points]
    if len(points) >= 2:
        ax.fill_between(v, [p.ci_low_ms for p in points], [p.ci_high_ms for p in points], color=color, alpha=0.2,
                        linewidth=0.0, label=label)
        return
    ax.errorbar(v, [p.critical_wind_speed_ms for p in points],
                yerr=[[p.critical_wind_speed_ms - p.ci_low_ms for p in points],
                      [p.ci_high_ms - p.critical_wind_speed_ms for p in points]],
                fmt="none", ecolor=color, elinewidth=1.0, capsize=3, alpha=0.8, label=label)


VERDICT_MARKS = {
    VERDICT_FAIL: ({"marker": "o", "ms": 11, "mfc": "none", "mec": "red", "mew": 1.6},
                   "below its reference curve (verdict fail)"),
    VERDICT_NOT_COMPARABLE: ({"marker": "s", "ms": 11, "mfc": "none", "mec": "0.35", "mew": 1.4},
                             "not comparable with its reference curve (other wind speed)"),
}
"""Verdict -> (marker style, legend text) of the marks drawn around the points of that verdict."""


def point_verdicts(result, points) -> list:
    """The verdict of each point: from ``result.rows()`` (a ``CWCResult``) when the result has them, otherwise
    each point's ``verdict`` attribute (``assessment.report.run_folder.ResultPoint``), "" without one."""
    rows = getattr(result, "rows", None)
    if callable(rows):
        table = rows()
        if len(table) == len(points):
            return [str(r.get("verdict", "") or "") for r in table]
    return [str(getattr(p, "verdict", "") or "") for p in points]


def _draw_verdicts(ax, points, verdicts) -> None:
    """A ring around each point below its reference, a square around each that is not comparable with it; a point
    without a valid u_cr goes on the bottom axis (it has its cross there already, the mark says its verdict)."""
    for verdict, (style, text) in VERDICT_MARKS.items():
        marked = [p for p, vd in zip(points, verdicts, strict=True) if vd == verdict]
        if not marked:
            continue
        valid = [p for p in marked if p in _ok_points(marked)]
        others = [p for p in marked if p not in valid]
        if valid:
            ax.plot([p.train_speed_kmh for p in valid], [p.critical_wind_speed_ms for p in valid], linestyle="none",
                    zorder=4, label=text, gid=f"verdict {verdict}", **style)
        if others:
            ax.plot([p.train_speed_kmh for p in others], [0.0] * len(others), linestyle="none", zorder=4,
                    transform=ax.get_xaxis_transform(), clip_on=False, label="_nolegend_" if valid else text,
                    gid=f"verdict {verdict}", **style)


def _reference_key(curve) -> tuple:
    return (curve.name, curve.a_q_ms2, curve.wind_angle_deg, tuple(curve.train_speed_kmh),
            tuple(curve.wind_speed_ms))


def _draw_references(ax, references) -> None:
    """Reference curves in black, dashed; one line per distinct curve."""
    seen = []
    for curve in references:
        key = _reference_key(curve)
        if key in seen:
            continue
        seen.append(key)
        tag = " (illustrative, NOT the TSI values)" if curve.illustrative else ""
        ax.plot(curve.train_speed_kmh, curve.wind_speed_ms, color="k", lw=1.2,
                linestyle=REFERENCE_STYLES[(len(seen) - 1) % len(REFERENCE_STYLES)],
                label=f"{curve.name}, a_q = {curve.a_q_ms2:g} m/s$^2${tag}")


def _axis_label(definitions) -> str:
    """y-axis label: the unit, then (wrapped) what the wind speed is when all curves share it."""
    distinct = list(dict.fromkeys(definitions))
    what = distinct[0] if len(distinct) == 1 else "definitions differ: see the legend"
    return "\n".join(["critical wind speed [m/s]"] + textwrap.wrap(what, LABEL_WIDTH))


def identity_line(vehicle: str = "", run_id: str = "") -> str:
    """The line under a CWC figure's title naming the vehicle and the run ("" when neither is known)."""
    parts = ([f"vehicle {vehicle}"] if vehicle else []) + ([f"run {run_id}"] if run_id else [])
    return ", ".join(parts)


def _new_figure(ax):
    import matplotlib.pyplot as plt
    if ax is not None:
        return ax.figure, ax
    return plt.subplots(figsize=(7.5, 4.4))


def _finish(fig, ax, ylabel: str, title: str, own_figure: bool, identity: str = "") -> None:
    """Labels, grid, the title (with the identity line under it), the legend below the axes; an own figure grows
    with the legend and is laid out."""
    ax.set_xlabel("train speed [km/h]")
    ax.set_ylabel(ylabel)
    ax.set_title(f"{title}\n{identity}" if identity else title, fontsize="medium")
    ax.grid(True, alpha=0.3)
    longest = max((len(t) for t in ax.get_legend_handles_labels()[1]), default=0)
    legend_below(ax, fontsize=8, ncol=1 if longest > 48 else 2, grow=own_figure)
    if own_figure:
        fig.tight_layout()


def plot_cwc(result, ax=None, title: str | None = None) -> Figure:
    """Critical wind speed over train speed, one line per a_q, references dashed (seed Fig. 1).

    Parameters
    ----------
    result : assessment.runs.cwc.CWCResult
        Or anything with ``points``, ``references`` and ``wind_speed_definition`` (optional: ``confidence``,
        ``rows()`` or points with a ``verdict``, ``vehicle``, ``run_id``).
    ax : matplotlib.axes.Axes, optional
        Axes to draw into (the caller then arranges the figure).
    title : str, optional
        Figure title (default "Characteristic wind curve"); the vehicle and the run identifier follow it on a line
        of their own when the result names them.

    Returns
    -------
    matplotlib.figure.Figure
    """
    points = list(result.points)
    by_aq = {}
    for p in points:
        by_aq.setdefault(p.a_q_ms2, []).append(p)
    definition = getattr(result, "wind_speed_definition", "steady wind speed")
    level = getattr(result, "confidence", None)
    fig, ax_ = _new_figure(ax)
    for i, (aq, pts) in enumerate(sorted(by_aq.items())):
        _draw_points(ax_, pts, f"C{i}", f"CWC, a_q = {aq:g} m/s$^2$",
                     failed_label=f"no valid u_cr, a_q = {aq:g} m/s$^2$", level=level)
    _draw_verdicts(ax_, points, point_verdicts(result, points))
    _draw_references(ax_, result.references)
    identity = identity_line(str(getattr(result, "vehicle", "") or ""), str(getattr(result, "run_id", "") or ""))
    _finish(fig, ax_, _axis_label([definition]), title or "Characteristic wind curve", ax is None, identity)
    return fig


def plot_cwc_comparison(curves, ax=None, title: str | None = None) -> Figure:
    """Several runs' CWCs on one axes (seed Fig. 19 style): one colour per run, one marker and line
    style per a_q, the runs' reference curves once each.

    Parameters
    ----------
    curves : sequence of CurveSet
        One per run, in legend order; a run's identifier (``run_id``) follows its name in the legend.
    ax : matplotlib.axes.Axes, optional
        Axes to draw into.
    title : str, optional
        Figure title (default "Characteristic wind curves compared").

    Returns
    -------
    matplotlib.figure.Figure
    """
    a_q_values = sorted({p.a_q_ms2 for c in curves for p in c.points})
    style = {aq: (MARKERS[i % len(MARKERS)], LINE_STYLES[i % len(LINE_STYLES)]) for i, aq in enumerate(a_q_values)}
    definitions = [c.wind_speed_definition for c in curves]
    shared = len(set(definitions)) == 1
    references = [r for c in curves for r in c.references]
    fig, ax_ = _new_figure(ax)
    points, verdicts = [], []
    for i, c in enumerate(curves):
        by_aq = {}
        for p in c.points:
            by_aq.setdefault(p.a_q_ms2, []).append(p)
        run = f" ({c.run_id})" if getattr(c, "run_id", "") else ""
        name = f"{c.label}{run}" if shared else f"{c.label}{run} [{c.wind_speed_definition}]"
        for aq, pts in sorted(by_aq.items()):
            marker, linestyle = style[aq]
            _draw_points(ax_, pts, f"C{i}", f"{name}, a_q = {aq:g} m/s$^2$", marker=marker, linestyle=linestyle,
                         band_label=f"{c.label}, a_q = {aq:g}: {_level_text(c.confidence)}confidence interval of "
                                    "the mean",
                         failed_label=f"{c.label}, a_q = {aq:g}: no valid u_cr")
        points += list(c.points)
        verdicts += point_verdicts(None, list(c.points))
    _draw_verdicts(ax_, points, verdicts)
    _draw_references(ax_, references)
    _finish(fig, ax_, _axis_label(definitions), title or "Characteristic wind curves compared", ax is None)
    return fig
