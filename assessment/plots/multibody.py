"""Figures of the multibody car: the wheel-rail contact at an instant (seed Fig. 18) and the end-view animation.

The numbers come from ``vehicles.multibody.views`` (``contact_view``, ``end_view``); this module only draws
them and never imports Exudyn. Lateral positions are in the vehicle frame (y to the left); both figures
are seen from behind, looking in the direction of travel, so the vehicle's left is on the page's left.

The contact figure's numbers are written by the model that makes them (``vehicles.multibody.views``,
``save_contact_data``): a CSV of the drawn curves and points and a JSON file of the scalars beside it, which
:func:`plot_contact_file` draws again.
"""
from __future__ import annotations

import math

import numpy as np

from assessment.plots.legends import figure_legend_below, tight_layout_above
from vehicles.multibody.views import SIDES, load_contact_data

POINTS = ("point_m", "law_point_m")
WINDOW_MM = (55.0, 30.0, -35.0, 22.0)
"""The part of the cross-section drawn around a contact point [mm]: towards the track centre, towards the
field side, below and above it (the flange and the rail's gauge face are in it)."""
ARROW_MM = 14.0
"""Length of the drawn contact-force arrow [mm] (its value is written beside it)."""


# -- contact (seed Fig. 18) ---------------------------------------------------------------------------------
def angle_text(angle_rad: float) -> str:
    """How the figure writes a contact angle."""
    return f"γ = {angle_rad:.4f} rad ({math.degrees(angle_rad):.2f}°)"


def plot_contact_view(view: dict, title: str | None = None):
    """Wheel and rail profiles of the windward and the lee wheel with contact points, angles and forces.

    Parameters
    ----------
    view : dict
        ``vehicles.multibody.views.contact_view``'s result (or ``load_contact_data``'s), optionally
        with ``gear``, ``unloading_filtered`` and ``wind_speed_ms`` for the title.
    title : str, optional
        Replaces the generated title.

    Returns
    -------
    matplotlib.figure.Figure
        One axes per wheel (the left rail's on the left), in mm around the contact point: the wheel
        profile (blue), the rail profile (grey), the contact point of the geometry of eq. (8) (red dot,
        ``gid`` "contact_point"), the contact law's point (open circle), the rail's force on the wheel
        along the contact normal (arrow), and the contact angle and forces written in the axes; one legend for
        both under the figure.
    """
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 2, figsize=(10.0, 4.4))
    wheels = view["wheels"]
    by_rail = {wheels[s]["rail"]: s for s in SIDES}
    for ax, rail in zip(axes, ("left", "right")):
        side = by_rail[rail]
        _draw_wheel(ax, wheels[side], side, rail)
    if title is None:
        gear = view.get("gear")
        gear_text = "" if gear is None else f" ({'front' if gear == 0 else 'rear'} running gear)"
        title = f"wheelset {view['wheelset'] + 1}{gear_text} at t = {view['time_s']:.2f} s"
        if "unloading_filtered" in view:
            title += f": filtered dQ/Q0 = {view['unloading_filtered']:.3f}"
        if "wind_speed_ms" in view:
            title += f", wind {view['wind_speed_ms']:.2f} m/s"
        title += "\nseen from behind; wind from the " + ("right" if view["lee_sign"] > 0 else "left")
    fig.suptitle(title, fontsize="medium")
    # one legend for both wheels (the same items), under the figure: none covers a profile
    legend = figure_legend_below(fig, *axes[0].get_legend_handles_labels(), ncol=4)
    tight_layout_above(fig, legend)
    return fig


def _draw_wheel(ax, w: dict, side: str, rail: str) -> None:
    p = np.asarray(w["point_m"]) * 1e3
    wheel = np.asarray(w["wheel_profile_m"]) * 1e3
    rail_pts = np.asarray(w["rail_profile_m"]) * 1e3
    ax.fill_between(rail_pts[:, 0], rail_pts[:, 1], -60.0, color="0.85", zorder=0)
    ax.plot(rail_pts[:, 0], rail_pts[:, 1], "-", color="0.35", lw=1.2, label="rail profile", gid="rail_profile")
    ax.plot(wheel[:, 0], wheel[:, 1], "-", color="tab:blue", lw=1.2, label="wheel profile", gid="wheel_profile")
    ax.plot(*p, "o", color="tab:red", ms=6, label="contact point (eq. 8)", gid="contact_point")
    law = np.asarray(w["law_point_m"]) * 1e3
    ax.plot(*law, "o", mfc="none", mec="k", ms=9, label="contact law's point", gid="law_contact_point")
    n = np.asarray(w["normal"], dtype=float)
    ax.annotate("", xy=tuple(p + ARROW_MM * n), xytext=tuple(p), arrowprops={"arrowstyle": "-|>", "color": "tab:red"})
    inner, outer, below, above = WINDOW_MM
    outwards = 1.0 if rail == "left" else -1.0      # +y is the field side of the left rail
    ends = sorted((p[0] - outwards * inner, p[0] + outwards * outer))
    ax.set_xlim(ends[1], ends[0])   # seen from behind: +y (left) on the page's left
    ax.set_ylim(p[1] + below, p[1] + above)
    ax.set_aspect("equal")
    ax.set_xlabel("lateral position y [mm] (to the left)")
    ax.set_ylabel("height z above rail top [mm]")
    ax.set_title(f"{side} wheel ({rail} rail)", fontsize="medium")
    text = (f"{angle_text(w['contact_angle_rad'])}\nlaw: γ = {w['law_contact_angle_rad']:.4f} rad\n"
            f"N = {w['normal_force_n'] / 1e3:.1f} kN\nQ = {w['vertical_force_n'] / 1e3:.1f} kN\n"
            f"Y = {w['lateral_force_to_lee_n'] / 1e3:.1f} kN (to lee)\n"
            f"penetration {w['penetration_m'] * 1e6:.0f} µm")
    x, ha = (0.97, "right") if rail == "left" else (0.03, "left")     # on the track centre's side, above the flange
    ax.text(x, 0.97, text, transform=ax.transAxes, va="top", ha=ha, fontsize="small", gid="contact_text",
            bbox={"boxstyle": "round", "fc": "white", "ec": "0.7", "alpha": 0.9})
    ax.grid(True, alpha=0.3)


def plot_contact_file(csv_path, title: str | None = None):
    """:func:`plot_contact_view` of the files ``vehicles.multibody.views.save_contact_data`` wrote."""
    return plot_contact_view(load_contact_data(csv_path), title)


# -- end-view animation -------------------------------------------------------------------------------------
COLOURS = {"car_body": "0.8", "bogie": "tab:blue", "wheelset": "0.3", "track": "saddlebrown"}


def placed_outline(body: dict, frame: int, exaggeration: float) -> list:
    """A body's outline polygons (y, z) [m] at a frame, its displacement and roll multiplied by ``exaggeration``."""
    dy, dz, roll = (exaggeration * float(v) for v in body["motion"][frame])
    c, s = math.cos(roll), math.sin(roll)
    y0, z0 = body["reference"]
    out = []
    for poly in body["outline"]:
        poly = np.asarray(poly, dtype=float)
        out.append(np.column_stack([y0 + dy + c * poly[:, 0] - s * poly[:, 1],
                                    z0 + dz + s * poly[:, 0] + c * poly[:, 1]]))
    return out


def animate_end_view(view: dict, gif_path, exaggeration: float = 3.0, frame_period_s: float = 0.5,
                     title: str = "", dpi: int = 80) -> int:
    """Write the end-view animation of a run as a GIF.

    Parameters
    ----------
    view : dict
        ``vehicles.multibody.views.end_view``'s result.
    gif_path : str or Path
        The GIF file.
    exaggeration : float
        Factor on every body's displacement and roll from its reference position (stated in the figure).
    frame_period_s : float
        Simulated time between frames [s] (the nearest rows of the solution file); played in real time.
    title : str
        First title line.
    dpi : int

    Returns
    -------
    int
        Number of frames written.

    Notes
    -----
    The axes, labels and title are drawn once; each frame restores them and draws only the bodies and the
    clock (blitting), and Pillow (matplotlib's own dependency) writes the frames. Matplotlib's
    ``PillowWriter`` renders the whole figure for every frame, which is much slower (docs/benchmarks.md,
    "The end-view animation").
    """
    import matplotlib.pyplot as plt
    from matplotlib.patches import Polygon
    from PIL import Image

    t = np.asarray(view["time_s"], dtype=float)
    wanted = np.arange(t[0], t[-1] + 1e-9, frame_period_s)
    frames = np.unique(np.clip(np.searchsorted(t, wanted - 1e-9), 0, len(t) - 1))
    fig, ax = plt.subplots(figsize=(5.6, 5.4), dpi=dpi)
    patches = []
    for body in view["bodies"]:
        for poly in placed_outline(body, frames[0], exaggeration):
            patch = Polygon(poly, closed=True, fc=COLOURS.get(body["kind"], "0.5"), ec="k", lw=0.6,
                            alpha=0.9 if body["kind"] != "car_body" else 0.6, animated=True)
            ax.add_patch(patch)
            patches.append((body, patch))
    ax.set_xlim(2.6, -2.6)          # seen from behind: +y (left) on the page's left
    ax.set_ylim(-0.6, 4.6)
    ax.set_aspect("equal")
    ax.set_xlabel("y [m] (to the left)")
    ax.set_ylabel("z above rail top [m]")
    windward = -view["lee_sign"]    # the windward side's sign of y
    ax.annotate("wind", xy=(windward * 1.7, 4.1), xytext=(windward * 2.5, 4.1), ha="center", va="bottom",
                arrowprops={"arrowstyle": "-|>", "color": "tab:green", "lw": 2}, color="tab:green")
    ax.set_title((f"{title}\n" if title else "") + f"displacements and rotations x {exaggeration:g}",
                 fontsize="medium")
    clock = ax.text(0.03, 0.97, "", transform=ax.transAxes, va="top", ha="left", animated=True)
    ax.grid(True, alpha=0.3)
    fig.tight_layout()
    canvas = fig.canvas
    canvas.draw()
    background = canvas.copy_from_bbox(fig.bbox)
    images = []
    for frame in frames:
        canvas.restore_region(background)
        placed = {}
        for body, patch in patches:
            if id(body) not in placed:
                placed[id(body)] = iter(placed_outline(body, frame, exaggeration))
            patch.set_xy(next(placed[id(body)]))
            ax.draw_artist(patch)
        clock.set_text(f"t = {t[frame]:.2f} s")
        ax.draw_artist(clock)
        rgb = Image.fromarray(np.asarray(canvas.buffer_rgba())[..., :3].copy())
        if not images:                  # the palette of the first frame (every colour is in it) for all frames
            images.append(rgb.quantize(colors=64, method=Image.Quantize.MEDIANCUT))
        else:
            images.append(rgb.quantize(palette=images[0], dither=Image.Dither.NONE))
    plt.close(fig)
    images[0].save(str(gif_path), save_all=True, append_images=images[1:], loop=0,
                   duration=max(20, int(round(1000.0 * frame_period_s))))
    return len(frames)
