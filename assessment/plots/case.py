"""Figure of one case's time histories (seed Fig. 16 and 17) from a time-history CSV of run_cwc.py.

The title says which point it is: train speed v and a_q from the file's name (``assessment.runs.points.point_id``,
e.g. ``aq0.500_v0300.00_r0007.csv``), the realisation of a stochastic point, and the mean wind speed the case ran
at from the file's ``mean_wind_speed_ms`` column. Both legends lie below their axes, where they cover no curve;
the assessed instant is a dot on the unloading with its value in the legend, not a text over the curves.
"""
from __future__ import annotations

import re
from pathlib import Path
from typing import NamedTuple

import numpy as np

from assessment.plots.legends import legend_below
from assessment.settings.wind_models import AssessedInstant, largest_filtered_unloading, wind_model

_GEARS = ("front", "rear")


_POINT_NAME = re.compile(r"aq(m?)(\d+(?:\.\d+)?)_v(\d+(?:\.\d+)?)(?:_r(\d+))?")
"""The name ``assessment.runs.points.point_id`` gives a point's files (``m``: a negative a_q)."""


class FilePoint(NamedTuple):
    """The point a time-history file belongs to, read from its name."""

    train_speed_kmh: float
    a_q_ms2: float
    realisation: int
    """-1: not a realisation of a stochastic point."""


def point_of_file(path) -> FilePoint | None:
    """Train speed, a_q and realisation from a time-history file's name (``aq0.500_v0300.00_r0007.csv``), or None
    when the name is not a point's."""
    found = _POINT_NAME.fullmatch(Path(path).stem)
    if found is None:
        return None
    sign, a_q, speed, realisation = found.groups()
    return FilePoint(float(speed), -float(a_q) if sign else float(a_q), -1 if realisation is None else int(realisation))


def case_title(path, mean_wind_speed_ms: float, run: int, runs: int, scenario=None) -> str:
    """Two lines: the point (v [km/h], a_q [m/s²], the realisation), then the wind (the wind model when the
    scenario is known, the mean wind speed [m/s], the run shown when the file has several: its number in the
    file's ``run`` column)."""
    point = point_of_file(path)
    first = ""
    if point is not None:
        first = f"v = {point.train_speed_kmh:g} km/h, a_q = {point.a_q_ms2:g} m/s²"
        if point.realisation >= 0:
            first += f", realisation {point.realisation}"
    model = f"{wind_model(scenario.wind_model).label}: " if scenario is not None else ""
    second = f"{model}mean wind speed {mean_wind_speed_ms:.3f} m/s"
    if runs > 1:
        second += f" (run {run} of runs 0-{runs - 1})"
    return f"{first}\n{second}" if first else second


def _wheel_columns(names) -> list:
    """Wheelset numbers of the per-wheel columns ``q_wheelset{k}_{windward|lee}_n`` (empty without them)."""
    found = []
    k = 1
    while f"q_wheelset{k}_windward_n" in names and f"q_wheelset{k}_lee_n" in names:
        found.append(k)
        k += 1
    return found


def _wheel_forces(d, wheelsets) -> tuple[dict, dict]:
    """Curves and styles: every wheel (windward blue, lee red; one shade per wheelset), or the running gears'
    sums where the file has no per-wheel columns (the five-mass model)."""
    import matplotlib.pyplot as plt

    forces, styles = {}, {}
    if not wheelsets:
        for g in _GEARS:
            for side in ("windward", "lee"):
                forces[f"Q {g} {side}"] = d[f"q_{g}_{side}_n"]
        return forces, styles
    shades = np.linspace(0.95, 0.45, len(wheelsets))
    for side, cmap in (("windward", plt.cm.Blues), ("lee", plt.cm.Reds)):
        for k, shade in zip(wheelsets, shades):
            label = f"Q wheelset {k} {side}"
            forces[label] = d[f"q_wheelset{k}_{side}_n"]
            styles[label] = {"color": cmap(shade), "linestyle": "-" if k % 2 else "--"}
    return forces, styles


def time_history_instant(data, scenario=None) -> AssessedInstant:
    """The instant a time-history figure marks, from the file's filtered unloading columns.

    Parameters
    ----------
    data : numpy structured array
        The CSV of ``--time-histories`` (``numpy.genfromtxt(..., names=True)``).
    scenario : assessment.settings.scenario.Scenario, optional
        With it, the instant the scenario's wind model reads its result at
        (``WindModel.assessed_instant``); without, the largest filtered unloading of all runs.

    Returns
    -------
    AssessedInstant
        ``run`` is the file's run number.
    """
    run = data["run"]
    numbers = np.unique(run)
    times = [data["time_s"][run == r] for r in numbers]
    filtered = [np.column_stack([data[f"unloading_filtered_{g}"][run == r] for g in _GEARS]) for r in numbers]
    if scenario is None:
        instant = largest_filtered_unloading(times, filtered)
    else:
        instant = wind_model(scenario.wind_model).assessed_instant(scenario, times, filtered)
    return AssessedInstant(int(numbers[instant.run]), instant.gear, instant.sample, instant.time_s, instant.value)


def plot_case_file(csv_path, limit=0.9, scenario=None):
    """Wind at the running gears (top); wheel forces, filtered unloading and the assessed instant (bottom).

    Parameters
    ----------
    csv_path : str or Path
        File written by ``--time-histories`` (columns as in assessment.search.evaluation.write_time_histories).
    limit : float
        Unloading criterion drawn as a line [-].
    scenario : assessment.settings.scenario.Scenario, optional
        The run's scenario: the figure shows the run and marks the instant its wind model reads the
        result at (gust and turbulence: the maximum after the assessment start; steady wind: the settled
        end); without it, the run and instant of the largest filtered unloading.

    Returns
    -------
    matplotlib.figure.Figure

    Notes
    -----
    Files of models with wheelsets (the multibody car) carry the vertical force of every wheel,
    ``q_wheelset{k}_{windward|lee}_n``: the figure draws each wheel, as the seed's Fig. 17 does; files of
    the five-mass model have the running gears' forces per side only, which it draws instead.
    """
    import matplotlib.pyplot as plt

    from assessment.plots.wind import plot_wheel_forces, plot_wind_history

    data = np.genfromtxt(csv_path, delimiter=",", names=True)
    instant = time_history_instant(data, scenario)
    d = data[data["run"] == instant.run]
    wheelsets = _wheel_columns(data.dtype.names)
    fig, (top, bottom) = plt.subplots(2, 1, figsize=(7.5, 6.6 if wheelsets else 6.2), sharex=True)
    plot_wind_history(d["time_s"], {"front running gear": d["wind_front_ms"], "rear running gear": d["wind_rear_ms"]},
                      ax=top)
    forces, styles = _wheel_forces(d, wheelsets)
    settled = (scenario is not None and not wind_model(scenario.wind_model).reads_maximum_over_time
               and instant.sample == len(d) - 1)
    text = (f"assessed: {'settled' if settled else 'max'} {instant.value:.3f} ({_GEARS[instant.gear]}) "
            f"at t = {instant.time_s:.2f} s")
    plot_wheel_forces(d["time_s"], forces, {"filtered dQ/Q0 front": d["unloading_filtered_front"],
                                            "filtered dQ/Q0 rear": d["unloading_filtered_rear"]},
                      limit=limit, ax=bottom, styles=styles, maximum=(instant.time_s, instant.value, text))
    if wheelsets:   # the lee wheels' force and the unloading would share one height: separate them
        twin = fig.axes[-1]
        bottom.set_ylim(0.0, 1.3e-3 * max(float(np.max(f)) for f in forces.values()))   # plotted in kN
        low, high = twin.get_ylim()
        twin.set_ylim(min(low, -0.02), max(high, 1.0))
    top.set_title(case_title(csv_path, float(d["mean_wind_speed_ms"][0]), int(instant.run), len(np.unique(data["run"])),
                             scenario), fontsize="medium")
    top.set_xlabel("")   # the time axis is the lower one's (shared)
    legend_below(top, ncol=2, fontsize="small", grow=True)     # the legends below their axes: they hide no curve
    handles, labels = (a + b for a, b in zip(bottom.get_legend_handles_labels(),
                                             fig.axes[-1].get_legend_handles_labels(), strict=True))
    legend_below(bottom, handles, labels, ncol=3, fontsize="small", grow=True)
    fig.tight_layout()
    return fig
