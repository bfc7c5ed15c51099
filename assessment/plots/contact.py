"""Plot of the wheel-rail contact geometry characteristic (its legend below the axes, over no curve)."""
from __future__ import annotations

from assessment.plots.legends import legend_below


def plot_contact_characteristic(y_mm, delta_r_mm, angle_right_rad, angle_left_rad, roll_rad=None,
                                title: str = "", ax=None):
    """Rolling-radius difference and contact angles over the lateral displacement.

    Parameters
    ----------
    y_mm : array_like
        Lateral wheelset displacement, positive towards the right rail [mm].
    delta_r_mm : array_like
        Rolling-radius difference r_right - r_left [mm].
    angle_right_rad, angle_left_rad : array_like
        Contact angles of the right and left wheel [rad].
    roll_rad : array_like, optional
        Roll angle of the rigid wheelset [rad] (shown in mrad on the angle axis if given).
    title : str
        Figure title.
    ax : matplotlib.axes.Axes, optional
        Axes for delta_r; a second y axis carries the angles.

    Returns
    -------
    matplotlib.figure.Figure
    """
    import matplotlib.pyplot as plt

    own = ax is None
    if own:
        fig, ax = plt.subplots(figsize=(7, 4.2))
    else:
        fig = ax.figure
    ax.plot(y_mm, delta_r_mm, "k-", label=r"$\Delta r = r_R - r_L$")
    ax.set_xlabel("lateral displacement y towards the right rail [mm]")
    ax.set_ylabel(r"$\Delta r$ [mm]")
    ax.grid(True, alpha=0.3)
    ax2 = ax.twinx()
    ax2.plot(y_mm, angle_right_rad, "r--", label=r"$\gamma_R$")
    ax2.plot(y_mm, angle_left_rad, "b--", label=r"$\gamma_L$")
    if roll_rad is not None:
        import numpy as np
        ax2.plot(y_mm, 1e3 * np.asarray(roll_rad) / 10.0, "g:", label=r"roll / 10 [mrad]")
    ax2.set_ylabel("contact angle [rad]")
    lines = ax.get_lines() + ax2.get_lines()
    legend_below(ax, lines, [ln.get_label() for ln in lines], fontsize=8, ncol=len(lines), grow=own)
    if title:
        ax.set_title(title)
    fig.tight_layout()
    return fig
