"""Plots of characteristic wind curves against reference curves (like seed Fig. 1 and Fig. 19).

:func:`plot_cwc` draws one run (one colour per a_q), :func:`plot_cwc_comparison` several runs on one
axes (one colour per run, one marker and line style per a_q), e.g. the five-mass and a multibody model
of one vehicle. A point is anything with the attributes of ``assessment.evaluation.CWCPoint`` that are
drawn (``train_speed_kmh``, ``a_q_ms2``, ``critical_wind_speed_ms``, ``status``, ``ci_low_ms``,
``ci_high_ms``, ``realisations``); a reference curve anything with those of
``assessment.reference.ReferenceCurve``. Every label and the legend lie inside the figure: the legend
goes below the axes and the figure grows with it.
"""
from __future__ import annotations

import math
import textwrap
from dataclasses import dataclass
from typing import TYPE_CHECKING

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
    """

    label: str
    points: tuple
    wind_speed_definition: str = "steady wind speed"
    references: tuple = ()
    confidence: float = math.nan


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
    """One curve: the valid points joined, its confidence band, crosses at 0 for points without result."""
    ok = sorted(_ok_points(points), key=lambda p: p.train_speed_kmh)
    ax.plot([p.train_speed_kmh for p in ok], [p.critical_wind_speed_ms for p in ok], marker=marker,
            linestyle=linestyle, color=color, ms=4, label=label)
    band = [p for p in ok if _finite(p.ci_low_ms) and _finite(p.ci_high_ms)]
    if band:  # stochastic method: confidence band of the mean (seed Fig. 19), bars where it has one point
        n = band[0].realisations
        ax.fill_between([p.train_speed_kmh for p in band], [p.ci_low_ms for p in band],
                        [p.ci_high_ms for p in band], color=color, alpha=0.2,
                        label=band_label or f"{_level_text(level)}confidence interval of the mean, N = {n}")
        ax.errorbar([p.train_speed_kmh for p in band], [p.critical_wind_speed_ms for p in band],
                    yerr=[[p.critical_wind_speed_ms - p.ci_low_ms for p in band],
                          [p.ci_high_ms - p.critical_wind_speed_ms for p in band]],
                    fmt="none", ecolor=color, elinewidth=1.0, capsize=3, alpha=0.8)
    bad = [p for p in points if p not in ok]
    if bad:
        ax.plot([p.train_speed_kmh for p in bad], [0.0] * len(bad), "x", color=color, ms=7,
                label=failed_label or "no result")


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


def _new_figure(ax):
    import matplotlib.pyplot as plt
    if ax is not None:
        return ax.figure, ax
    return plt.subplots(figsize=(7.5, 5.0))


def _finish(fig, ax, ylabel: str, title: str, own_figure: bool) -> None:
    """Labels, grid, the legend below the axes; an own figure grows with the legend and is laid out."""
    ax.set_xlabel("train speed [km/h]")
    ax.set_ylabel(ylabel)
    ax.set_title(title)
    ax.grid(True, alpha=0.3)
    handles, labels = ax.get_legend_handles_labels()
    ncol = 1 if max((len(t) for t in labels), default=0) > 48 else 2
    ax.legend(handles, labels, fontsize=8, loc="upper center", bbox_to_anchor=(0.5, -0.13), ncol=ncol,
              frameon=False)
    if own_figure:
        fig.set_figheight(4.3 + 0.19 * math.ceil(len(labels) / ncol))
        fig.tight_layout()


def plot_cwc(result, ax=None, title: str | None = None) -> Figure:
    """Critical wind speed over train speed, one line per a_q, references dashed (seed Fig. 1).

    Parameters
    ----------
    result : assessment.cwc.CWCResult
        Or anything with ``points``, ``references`` and ``wind_speed_definition``.
    ax : matplotlib.axes.Axes, optional
        Axes to draw into (the caller then arranges the figure).
    title : str, optional
        Figure title (default "Characteristic wind curve").

    Returns
    -------
    matplotlib.figure.Figure
    """
    by_aq = {}
    for p in result.points:
        by_aq.setdefault(p.a_q_ms2, []).append(p)
    definition = getattr(result, "wind_speed_definition", "steady wind speed")
    level = getattr(result, "confidence", None)
    fig, ax_ = _new_figure(ax)
    for i, (aq, pts) in enumerate(sorted(by_aq.items())):
        _draw_points(ax_, pts, f"C{i}", f"CWC, a_q = {aq:g} m/s$^2$", failed_label=f"no result (a_q = {aq:g})",
                     level=level)
    _draw_references(ax_, result.references)
    _finish(fig, ax_, _axis_label([definition]), title or "Characteristic wind curve", ax is None)
    return fig


def plot_cwc_comparison(curves, ax=None, title: str | None = None) -> Figure:
    """Several runs' CWCs on one axes (seed Fig. 19 style): one colour per run, one marker and line
    style per a_q, the runs' reference curves once each.

    Parameters
    ----------
    curves : sequence of CurveSet
        One per run, in legend order.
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
    for i, c in enumerate(curves):
        by_aq = {}
        for p in c.points:
            by_aq.setdefault(p.a_q_ms2, []).append(p)
        name = c.label if shared else f"{c.label} [{c.wind_speed_definition}]"
        for aq, pts in sorted(by_aq.items()):
            marker, linestyle = style[aq]
            _draw_points(ax_, pts, f"C{i}", f"{name}, a_q = {aq:g} m/s$^2$", marker=marker, linestyle=linestyle,
                         band_label=f"{c.label}, a_q = {aq:g}: {_level_text(c.confidence)}confidence interval of "
                                    "the mean",
                         failed_label=f"{c.label}, a_q = {aq:g}: no result")
    _draw_references(ax_, references)
    _finish(fig, ax_, _axis_label(definitions), title or "Characteristic wind curves compared", ax is None)
    return fig
