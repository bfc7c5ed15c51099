"""Every label, title and legend of the tool's figures lies inside the figure (nothing is cut off when the
PNG is written without ``bbox_inches``): the tight bounding box of the drawn figure, which covers every
visible artist including tick labels and legends outside the axes, must lie within the figure's area."""
import math
from types import SimpleNamespace

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt
import numpy as np
import pytest

from assessment.plots.case import plot_case_file
from assessment.plots.cwc import CurveSet, plot_cwc, plot_cwc_comparison
from assessment.plots.wind import plot_admittance, plot_wheel_forces, plot_wind_history, plot_wind_spectra
from assessment.criterion.reference import ReferenceCurve


@pytest.fixture(autouse=True)
def _close_figures():
    yield
    plt.close("all")


def overflow_inches(fig):
    """How far the drawn content reaches beyond each figure edge (left, bottom, right, top) [in];
    all <= 0 when everything fits."""
    fig.canvas.draw()
    box = fig.get_tightbbox(fig.canvas.get_renderer())
    return (-box.x0, -box.y0, box.x1 - fig.get_figwidth(), box.y1 - fig.get_figheight())


def assert_fits(fig):
    over = overflow_inches(fig)
    assert max(over) <= 0.0, f"content beyond the figure (left, bottom, right, top) [in]: {over}"


def point(v, aq, u, n=None, status="ok", half_width=math.nan):
    return SimpleNamespace(train_speed_kmh=v, a_q_ms2=aq, critical_wind_speed_ms=u, status=status,
                           ci_low_ms=u - half_width, ci_high_ms=u + half_width, realisations=n)


REFERENCE = ReferenceCurve(name="illustrative reference curve", source="test", illustrative=True, a_q_ms2=0.0,
                           wind_angle_deg=90.0, train_speed_kmh=(120.0, 400.0), wind_speed_ms=(40.0, 27.0))


def stochastic_result():
    pts = [point(v, aq, 40 - v / 20 - 5 * aq, n=20, half_width=0.8) for aq in (0.0, 0.5, 1.0)
           for v in (120, 200, 300, 400)]
    pts.append(point(250, 1.0, math.nan, status="failed"))
    return SimpleNamespace(points=pts, references=(REFERENCE,),
                           wind_speed_definition="mean wind speed (mean over realisations)", confidence=0.95)


def test_the_overflow_measure_sees_a_label_that_is_cut_off():
    fig, ax = plt.subplots(figsize=(4, 3))
    ax.set_ylabel("a label far too long for a figure three inches high, so it runs out at both ends")
    assert max(overflow_inches(fig)) > 0.1


def test_stochastic_cwc_figure_fits_with_its_long_axis_label():
    fig = plot_cwc(stochastic_result())
    assert_fits(fig)
    label = fig.axes[0].get_ylabel()
    assert label.startswith("critical wind speed [m/s]") and "mean over realisations" in label
    legend = [t.get_text() for t in fig.axes[0].get_legend().get_texts()]
    assert any(t.startswith("95 % confidence interval of the mean") for t in legend), legend


def test_steady_cwc_figure_fits():
    pts = [point(v, 0.0, 45 - v / 20) for v in (120, 160, 200)]
    assert_fits(plot_cwc(SimpleNamespace(points=pts, references=(), wind_speed_definition="steady wind speed")))


def test_comparison_figure_fits_and_draws_each_run_and_each_reference_once():
    a = CurveSet("five_mass", tuple(point(v, aq, 40 - v / 20 - 5 * aq) for aq in (0.0, 1.0) for v in (120, 300)),
                 "steady wind speed", (REFERENCE,))
    b = CurveSet("multibody", tuple(point(v, aq, 39 - v / 20 - 5 * aq, n=20, half_width=0.5)
                                    for aq in (0.0, 1.0) for v in (120, 300)),
                 "mean wind speed (mean over realisations)", (REFERENCE,), confidence=0.95)
    fig = plot_cwc_comparison([a, b])
    assert_fits(fig)
    ax = fig.axes[0]
    labels = [t.get_text() for t in ax.get_legend().get_texts()]
    assert sum("illustrative reference curve" in t for t in labels) == 1
    assert sum(t.startswith("five_mass [steady wind speed], a_q") for t in labels) == 2
    assert sum(t.startswith("multibody [mean wind speed") for t in labels) == 2
    assert sum(t.endswith(": 95 % confidence interval of the mean") for t in labels) == 2    # the level stands beside
    assert "definitions differ" in ax.get_ylabel()


def test_wind_figures_fit():
    assert_fits(plot_wind_spectra())
    assert_fits(plot_admittance())
    time = np.linspace(0, 30, 301)
    assert_fits(plot_wind_history(time, {"front": 20 + np.sin(time)}))
    assert_fits(plot_wheel_forces(time, {"Q": 5e4 + 1e3 * np.sin(time)}, 0.5 + 0.1 * np.sin(time)))


def test_time_history_figure_fits(tmp_path):
    t = np.arange(0, 30.0, 0.02)
    columns = {"run": np.zeros_like(t), "time_s": t, "mean_wind_speed_ms": np.full_like(t, 19.0),
               "wind_front_ms": 19 + np.exp(-(t - 20) ** 2), "wind_rear_ms": 19 + np.exp(-(t - 20.2) ** 2)}
    for gear in ("front", "rear"):
        for side in ("windward", "lee"):
            columns[f"q_{gear}_{side}_n"] = 152055.0 + (1 if side == "lee" else -1) * 6e4 * np.tanh(t)
        columns[f"unloading_filtered_{gear}"] = 0.5 * np.tanh(t) + 0.3 * np.exp(-(t - 20) ** 2)
    path = tmp_path / "case.csv"
    np.savetxt(path, np.column_stack(list(columns.values())), delimiter=",", header=",".join(columns), comments="")
    fig = plot_case_file(path)
    assert_fits(fig)
    bottom = fig.axes[1]
    assert len(bottom.get_legend().get_texts()) == 8   # four wheel forces, two unloadings, the limit, the instant
