"""Legends that cover no trace: under an axes' tick labels and axis label, or under the whole figure.

A legend inside the axes hides part of what it explains, wherever ``loc="best"`` puts it. The figures of
:mod:`assessment.plots` therefore place every legend below its axes: :func:`legend_below` measures the x
axis's decorations (tick labels, label) and anchors the legend that far below the axes, in points, so it stays
clear of them whatever size the figure is laid out at; with ``grow`` the figure grows by the legend's height,
so the axes keep theirs. matplotlib is imported inside the functions.
"""
from __future__ import annotations

GAP_PT = 5.0
"""Space between the x axis's label (or tick labels) and the legend below it [pt]."""
CHARS_PER_INCH = 15.0
"""Legend text characters per inch of figure width at the legends' font size, for the first guess of the
number of columns (the measured width then decides) [1/in]."""


def _drop_in(ax) -> float:
    """How far the x axis's tick labels and label reach below the axes [in] (0 without them)."""
    box = ax.xaxis.get_tightbbox() if ax.xaxis.get_visible() else None
    if box is None:
        return 0.0
    return max(0.0, ax.get_window_extent().y0 - box.y0) / ax.figure.dpi


def _columns_guess(fig, labels, ncol) -> int:
    if ncol is not None:
        return max(1, min(int(ncol), len(labels)))
    longest = max((len(t) for t in labels), default=1)
    return max(1, min(len(labels), 3, int(fig.get_figwidth() * CHARS_PER_INCH // (longest + 6))))


def legend_below(ax, handles=None, labels=None, *, ncol: int | None = None, fontsize="small",
                 grow: bool = False, gap_pt: float = GAP_PT):
    """Put the legend of ``ax`` centred under its x tick labels and x label, outside the data area.

    Parameters
    ----------
    ax : matplotlib.axes.Axes
        The axes; its current legend is replaced.
    handles, labels : sequence, optional
        Legend entries (default: ``ax.get_legend_handles_labels()``).
    ncol : int, optional
        Columns (default: as many as fit the figure's width, at most 3). [-]
    fontsize : str or float
        Font size of the entries.
    grow : bool
        Grow the figure by the legend's height (a figure the caller made is the caller's: leave False).
    gap_pt : float
        Space between the axis label and the legend. [pt]

    Returns
    -------
    matplotlib.legend.Legend or None
        None when there is nothing to show.
    """
    from matplotlib.transforms import ScaledTranslation

    if handles is None:
        handles, labels = ax.get_legend_handles_labels()
    handles, labels = list(handles), list(labels)
    if ax.get_legend() is not None:
        ax.get_legend().remove()
    if not handles:
        return None
    fig = ax.figure
    drop = _drop_in(ax) + gap_pt / 72.0
    anchor = ax.transAxes + ScaledTranslation(0.0, -drop, fig.dpi_scale_trans)
    ncol = _columns_guess(fig, labels, ncol)
    while True:
        legend = ax.legend(handles, labels, loc="upper center", bbox_to_anchor=(0.5, 0.0), bbox_transform=anchor,
                           ncol=ncol, fontsize=fontsize, frameon=False, borderaxespad=0.0)
        if ncol == 1 or legend.get_window_extent().width <= 0.98 * fig.bbox.width:
            break
        ncol -= 1
    if grow:
        fig.set_figheight(fig.get_figheight() + legend.get_window_extent().height / fig.dpi + gap_pt / 72.0)
    return legend


def figure_legend_below(fig, handles, labels, *, ncol: int | None = None, fontsize="small"):
    """One legend for all axes of ``fig``, at the figure's bottom edge; the figure grows by its height.

    Lay the figure out afterwards with :func:`tight_layout_above` so the axes leave its room.

    Returns
    -------
    matplotlib.legend.Legend or None
    """
    handles, labels = list(handles), list(labels)
    if not handles:
        return None
    ncol = _columns_guess(fig, labels, ncol)
    while True:
        legend = fig.legend(handles, labels, loc="lower center", bbox_to_anchor=(0.5, 0.0), ncol=ncol,
                            fontsize=fontsize, frameon=False, borderaxespad=0.3)
        if ncol == 1 or legend.get_window_extent().width <= 0.98 * fig.bbox.width:
            break
        legend.remove()
        ncol -= 1
    fig.set_figheight(fig.get_figheight() + legend.get_window_extent().height / fig.dpi)
    return legend


def tight_layout_above(fig, legend) -> None:
    """``fig.tight_layout`` in the part of the figure above a :func:`figure_legend_below` legend."""
    if legend is None:
        fig.tight_layout()
        return
    bottom = (legend.get_window_extent().height + GAP_PT * fig.dpi / 72.0) / fig.bbox.height
    fig.tight_layout(rect=(0.0, min(bottom, 0.5), 1.0, 1.0))
