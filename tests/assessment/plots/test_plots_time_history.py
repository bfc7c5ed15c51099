"""The time-history figure (seed Fig. 17): every wheel of a model with wheelsets, the running gears' forces of
the five-mass model, and the instant the assessment reads marked where the wind model reads it."""
import dataclasses

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt
import numpy as np
import pytest

from assessment.plots.case import plot_case_file, time_history_instant
from tests.assessment.plots.test_plots_fit import assert_fits
from tests.vehicles.five_mass_fixtures import default_scenario

GEAR_COLUMNS = ["run", "time_s", "mean_wind_speed_ms", "wind_front_ms", "wind_rear_ms"] + \
    [f"{h}_{c}" for h in ("front", "rear") for c in ("fx_n", "fy_n", "fz_n", "mx_nm", "my_nm", "mz_nm")] + \
    [f"q_{g}_{s}_n" for g in ("front", "rear") for s in ("windward", "lee")] + \
    ["unloading_filtered_front", "unloading_filtered_rear"]


@pytest.fixture(autouse=True)
def _close_figures():
    yield
    plt.close("all")


def write_case(path, n_wheelsets=0, runs=1, end_time_s=30.0):
    """A time-history CSV with the columns of write_time_histories; run k peaks at 15 + 5 k s."""
    t = np.arange(0.0, end_time_s + 1e-9, 0.02)
    blocks = []
    for k in range(runs):
        peak = 0.6 * np.tanh(t / 3) + (0.2 + 0.05 * k) * np.exp(-((t - 15 - 5 * k) / 1.0) ** 2)
        cols = {"run": np.full_like(t, k), "time_s": t, "mean_wind_speed_ms": np.full_like(t, 25.0),
                "wind_front_ms": 25 + np.exp(-(t - 15) ** 2), "wind_rear_ms": 25 + np.exp(-(t - 15.3) ** 2)}
        cols.update({c: np.zeros_like(t) for c in GEAR_COLUMNS if c.endswith(("_nm", "fx_n", "fy_n", "fz_n"))})
        for g, scale in (("front", 1.0), ("rear", 0.8)):
            cols[f"q_{g}_windward_n"] = 1.5e5 * (1 - scale * peak)
            cols[f"q_{g}_lee_n"] = 1.5e5 * (1 + scale * peak)
            cols[f"unloading_filtered_{g}"] = scale * peak
        for w in range(1, n_wheelsets + 1):
            cols[f"q_wheelset{w}_windward_n"] = 7.5e4 * (1 - peak) + 100.0 * w
            cols[f"q_wheelset{w}_lee_n"] = 7.5e4 * (1 + peak) - 100.0 * w
        blocks.append(np.column_stack([cols[c] for c in list(cols)]))
    header = list(cols)
    np.savetxt(path, np.vstack(blocks), delimiter=",", header=",".join(header), comments="", fmt="%.9g")
    return np.genfromtxt(path, delimiter=",", names=True)


def force_lines(fig):
    return [ln for ln in fig.axes[1].get_lines() if ln.get_label().startswith("Q ")]


def marker(fig):
    """(time, value) of the dot that marks the assessed instant on the unloading axis."""
    dots = [ln for ln in fig.axes[2].get_lines() if ln.get_marker() == "o"]
    assert len(dots) == 1
    return dots[0].get_xdata()[0], dots[0].get_ydata()[0]


def test_every_wheel_is_drawn_from_its_own_column(tmp_path):
    data = write_case(tmp_path / "mb.csv", n_wheelsets=4)
    fig = plot_case_file(tmp_path / "mb.csv")
    lines = force_lines(fig)
    assert len(lines) == 8
    for ln in lines:
        _, _, k, side = ln.get_label().split()
        np.testing.assert_allclose(ln.get_ydata(), data[f"q_wheelset{k}_{side}_n"] / 1e3)   # drawn in kN
    colours = {ln.get_label().split()[-1]: ln.get_color() for ln in lines}
    assert colours["windward"] != colours["lee"]
    assert_fits(fig)


def test_the_five_mass_file_draws_the_running_gears(tmp_path):
    data = write_case(tmp_path / "fm.csv", n_wheelsets=0)
    fig = plot_case_file(tmp_path / "fm.csv")
    labels = sorted(ln.get_label() for ln in force_lines(fig))
    assert labels == sorted(f"Q {g} {s}" for g in ("front", "rear") for s in ("windward", "lee"))
    line = next(ln for ln in force_lines(fig) if ln.get_label() == "Q rear lee")
    np.testing.assert_allclose(line.get_ydata(), data["q_rear_lee_n"] / 1e3)
    assert_fits(fig)


def test_the_marked_instant_is_where_the_wind_model_reads_the_result(tmp_path):
    data = write_case(tmp_path / "gust.csv", n_wheelsets=4, runs=2)
    base = default_scenario()
    gust = dataclasses.replace(base, wind_model="chinese_hat",
                               solver=dataclasses.replace(base.solver, method="transient"))
    fig = plot_case_file(tmp_path / "gust.csv", scenario=gust)
    t_mark, value = marker(fig)
    run1 = data[data["run"] == 1]                          # the second run's peak (20 s) is the larger
    i = int(np.argmax(run1["unloading_filtered_front"]))
    assert (t_mark, value) == pytest.approx((run1["time_s"][i], run1["unloading_filtered_front"][i]))
    assert "run 1" in fig.axes[0].get_title()

    steady = dataclasses.replace(base, wind_model="steady",
                                 solver=dataclasses.replace(base.solver, method="transient", end_time_s=30.0))
    write_case(tmp_path / "steady.csv", n_wheelsets=4, runs=1)
    fig = plot_case_file(tmp_path / "steady.csv", scenario=steady)
    assert marker(fig)[0] == pytest.approx(30.0)           # the settled end, not the peak at 15 s
    assert any("settled" in t.get_text() for t in fig.axes[1].get_legend().get_texts())   # in the legend


def test_the_instant_without_a_scenario_is_the_largest_value(tmp_path):
    data = write_case(tmp_path / "c.csv", n_wheelsets=0, runs=3)
    instant = time_history_instant(data)
    assert instant.run == 2 and instant.gear == 0
    assert instant.value == pytest.approx(data["unloading_filtered_front"].max())
