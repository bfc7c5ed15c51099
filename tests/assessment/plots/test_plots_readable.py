"""Figures people can read: time-history titles that name the point (v, a_q, realisation, wind speed), no legend
over the curves, a unit on every axis, and a CWC figure that names the vehicle and the run, marks the points
without a valid u_cr, below their reference and not comparable with it, and whose legend shows the artist drawn
for a confidence interval (a patch for a band, a bar for error bars)."""
import math
from types import SimpleNamespace

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt
import numpy as np
import pytest
from matplotlib.collections import PolyCollection
from matplotlib.container import ErrorbarContainer
from matplotlib.lines import Line2D
from matplotlib.patches import Patch
from matplotlib.text import Text

from assessment.runs.cwc import CWCResult
from assessment.search.evaluation import CWCPoint
from assessment.plots.case import plot_case_file, point_of_file
from assessment.plots.contact import plot_contact_characteristic
from assessment.plots.cwc import VERDICT_MARKS, CurveSet, plot_cwc, plot_cwc_comparison
from assessment.plots.multibody import plot_contact_view
from assessment.plots.studies import plot_optimisation, plot_risk, plot_tornado, plot_wind_angle
from assessment.plots.wind import plot_admittance, plot_wheel_forces, plot_wind_history, plot_wind_spectra
from assessment.runs.points import point_id
from assessment.criterion.reference import VERDICT_FAIL, VERDICT_NOT_COMPARABLE, VERDICT_PASS, ReferenceCurve
from tests.assessment.plots.test_plots_fit import assert_fits, stochastic_result
from tests.assessment.plots.test_plots_time_history import write_case

RUN_ID = "CWC-20261225T011234Z-3fa2b1c9"
VEHICLE = "test coach"


@pytest.fixture(autouse=True)
def _close_figures():
    yield
    plt.close("all")


# -- measures ---------------------------------------------------------------------------------------------------
def legends(fig):
    return [ax.get_legend() for ax in fig.axes if ax.get_legend() is not None] + list(fig.legends)


def overlap_area(a, b) -> float:
    """Area common to two display boxes [px²] (0 when they only touch or are apart)."""
    width = min(a.x1, b.x1) - max(a.x0, b.x0)
    height = min(a.y1, b.y1) - max(a.y0, b.y0)
    return max(0.0, width) * max(0.0, height)


def legends_over_data(fig) -> list:
    """(legend, axes) pairs whose legend box overlaps the axes' data area, after drawing."""
    fig.canvas.draw()
    renderer = fig.canvas.get_renderer()
    found = legends(fig)
    assert found, "the figure has no legend to check"
    return [(leg, ax) for leg in found for ax in fig.axes
            if overlap_area(leg.get_window_extent(renderer), ax.get_window_extent(renderer)) > 0.0]


def axes_without_unit(fig) -> list:
    """'<axes title or index> x|y: <label>' of every shown numeric axis whose label has no [unit]."""
    fig.canvas.draw()
    missing = []
    for i, ax in enumerate(fig.axes):
        for name, axis in (("x", ax.xaxis), ("y", ax.yaxis)):
            shown = axis.get_visible() and any(t.get_visible() and t.get_text() for t in axis.get_ticklabels())
            if not shown or not _numeric(axis):
                continue
            label = axis.get_label_text()
            if not ("[" in label and "]" in label and label.index("[") < label.rindex("]")):
                missing.append(f"{ax.get_title() or i} {name}: {label!r}")
    return missing


def _numeric(axis) -> bool:
    """An axis of numbers (not of names, such as the bars of a tornado figure)."""
    texts = [t.get_text() for t in axis.get_ticklabels() if t.get_text()]
    return all(any(c.isdigit() for c in t) for t in texts)


def cwc_point(v, aq, u, status="ok", half_width=math.nan, n=0):
    return CWCPoint(train_speed_kmh=float(v), a_q_ms2=float(aq), wind_angle_deg=90.0, critical_wind_speed_ms=u,
                    max_unloading=0.9, status=status, reason="" if status == "ok" else "test", evaluations=5,
                    critical_running_gear="front", ci_low_ms=u - half_width, ci_high_ms=u + half_width,
                    realisations=n)


def curve(aq, speeds, winds, definition="steady"):
    return ReferenceCurve(name=f"reference {aq:g}", source="test", illustrative=False, a_q_ms2=aq, wind_angle_deg=90.0,
                          train_speed_kmh=tuple(speeds), wind_speed_ms=tuple(winds), wind_speed_definition=definition)


def judged_result(run_id=RUN_ID, vehicle=VEHICLE):
    """a_q 0: three passes, one below the curve at 300 km/h, one without u_cr at 250 km/h; a_q 1: judged against a
    curve of gust peaks, so not comparable (at 200 km/h)."""
    points = (cwc_point(120, 0.0, 38.0), cwc_point(200, 0.0, 34.0), cwc_point(250, 0.0, math.nan, "not_found"),
              cwc_point(300, 0.0, 24.0), cwc_point(400, 0.0, 30.0), cwc_point(200, 1.0, 28.0))
    references = (curve(0.0, (120, 400), (35.0, 25.0)), curve(1.0, (120, 400), (30.0, 20.0), "gust_peak"))
    return CWCResult(points=points, references=references, run_id=run_id, vehicle=vehicle)


def entry(ax, text):
    """The legend's (handle, label) whose label contains ``text`` (exactly one)."""
    found = [(h, lab) for h, lab in zip(*ax.get_legend_handles_labels(), strict=True) if text in lab]
    assert len(found) == 1, (text, ax.get_legend_handles_labels()[1])
    shown = [t.get_text() for t in ax.get_legend().get_texts()]
    assert found[0][1] in shown
    return found[0]


# -- the measures see what they measure -------------------------------------------------------------------------
def test_the_measures_see_a_legend_over_the_data_and_an_axis_without_unit():
    fig, ax = plt.subplots()
    ax.plot([0, 1], [0, 1], label="a line")
    ax.legend(loc="upper left")
    ax.set_xlabel("time")
    ax.set_ylabel("speed [m/s]")
    assert legends_over_data(fig) and axes_without_unit(fig) == ["0 x: 'time'"]


# -- time histories ---------------------------------------------------------------------------------------------
def test_the_point_of_a_file_is_read_back_from_the_name_points_gives_it():
    for v, aq, k in ((300.0, 0.5, 7), (120.0, -1.25, -1), (87.5, 0.0, 123)):
        assert point_of_file(f"/x/time_histories/{point_id(v, aq, k)}.csv") == (v, aq, k)
    assert point_of_file("case.csv") is None
    assert point_of_file(f"contact_{point_id(200.0, 0.0)}.csv") is None     # the contact files are not a point's


@pytest.mark.parametrize("wheelsets", [0, 4])
def test_the_time_history_title_names_the_point_and_the_legends_cover_no_curve(tmp_path, wheelsets):
    path = tmp_path / f"{point_id(300.0, 0.5, 7)}.csv"
    write_case(path, n_wheelsets=wheelsets, runs=2)
    fig = plot_case_file(path)
    title = fig.axes[0].get_title()
    for text in ("v = 300 km/h", "a_q = 0.5 m/s²", "realisation 7", "mean wind speed 25.000 m/s", "run 1"):
        assert text in title, title
    assert legends_over_data(fig) == []
    assert len(legends(fig)) == 2                      # the wind's and the forces' (with the unloading and the instant)
    assert axes_without_unit(fig) == []
    assert not any(t.get_text() for ax in fig.axes for t in ax.texts)      # no text written over the curves
    assert_fits(fig)


def test_a_steady_point_has_no_realisation_and_a_negative_a_q_keeps_its_sign(tmp_path):
    path = tmp_path / f"{point_id(120.0, -0.5)}.csv"
    write_case(path, runs=1)
    title = plot_case_file(path).axes[0].get_title()
    assert "v = 120 km/h, a_q = -0.5 m/s²" in title and "realisation" not in title and "run" not in title


# -- the CWC figure ---------------------------------------------------------------------------------------------
def figure_texts(fig) -> str:
    return "\n".join(t.get_text() for t in fig.findobj(Text))


def test_the_cwc_figure_names_the_vehicle_and_the_run():
    fig = judged_result().plot()
    texts = figure_texts(fig)
    assert RUN_ID in texts and VEHICLE in texts
    fig = judged_result(run_id="", vehicle="").plot()
    assert fig.axes[0].get_title() == "Characteristic wind curve"       # nothing made up when unknown
    assert "run " not in figure_texts(fig) and "vehicle " not in figure_texts(fig)


def test_the_cwc_figure_marks_failing_and_not_comparable_points_and_its_legend_covers_nothing():
    result = judged_result()
    verdicts = {(r["train_speed_kmh"], r["a_q_ms2"]): r["verdict"] for r in result.rows()}
    assert verdicts[(300.0, 0.0)] == VERDICT_FAIL and verdicts[(200.0, 1.0)] == VERDICT_NOT_COMPARABLE
    assert verdicts[(120.0, 0.0)] == VERDICT_PASS
    fig = plot_cwc(result)
    ax = fig.axes[0]

    handle, label = entry(ax, "no valid u_cr")
    assert "not_found" in label and handle.get_marker() == "x"
    assert list(handle.get_xdata()) == [250.0]
    low = ax.get_ylim()[0]
    assert low > 15.0                         # the cross sits on the bottom axis; it does not stretch the axis to 0

    for verdict, where in ((VERDICT_FAIL, (300.0, 24.0)), (VERDICT_NOT_COMPARABLE, (200.0, 28.0))):
        handle, _ = entry(ax, VERDICT_MARKS[verdict][1])
        assert isinstance(handle, Line2D) and handle.get_gid() == f"verdict {verdict}"
        assert list(zip(handle.get_xdata(), handle.get_ydata(), strict=True)) == [where]
    passes = [ln for ln in ax.get_lines() if (ln.get_gid() or "").startswith("verdict")]
    assert len(passes) == 2                   # the passing points carry no mark

    assert legends_over_data(fig) == []
    assert axes_without_unit(fig) == []
    assert_fits(fig)


def test_the_confidence_band_has_a_patch_in_the_legend():
    fig = plot_cwc(stochastic_result())
    ax = fig.axes[0]
    entries = _ci_entries(ax)
    assert len(entries) == 3 and all(isinstance(h, PolyCollection) for h, _ in entries)
    assert not ax.containers                                               # a band, no error bars
    legend = ax.get_legend()
    shown = [h for h, t in zip(legend.legend_handles, legend.get_texts(), strict=True)
             if "confidence interval of the mean" in t.get_text()]
    assert len(shown) == 3 and all(isinstance(h, Patch) for h in shown)     # drawn in the legend as a patch
    assert legends_over_data(fig) == [] and axes_without_unit(fig) == []


def _ci_entries(ax):
    found = [(h, lab) for h, lab in zip(*ax.get_legend_handles_labels(), strict=True)
             if "confidence interval of the mean" in lab]
    assert found
    return found


def test_a_single_confidence_interval_is_error_bars_and_so_is_its_legend_entry():
    pts = (cwc_point(200, 0.0, 30.0, half_width=0.8, n=20), cwc_point(300, 0.0, math.nan, "failed"))
    fig = plot_cwc(CWCResult(points=pts, wind_speed_definition="mean wind speed (mean over realisations)",
                             confidence=0.9))
    ax = fig.axes[0]
    (handle, label), = _ci_entries(ax)
    assert isinstance(handle, ErrorbarContainer) and label.startswith("90 % confidence interval")
    assert not [c for c in ax.collections if isinstance(c, PolyCollection)]    # no band drawn
    low, high = handle.lines[2][0].get_segments()[0][:, 1]
    assert (low, high) == pytest.approx((29.2, 30.8))
    assert legends_over_data(fig) == []


def test_the_comparison_names_each_run_marks_its_verdicts_and_keeps_its_legend_off_the_curves():
    def read(v, aq, u, verdict, status="ok"):       # like the report's points from cwc.csv
        return SimpleNamespace(train_speed_kmh=v, a_q_ms2=aq, critical_wind_speed_ms=u, status=status,
                               ci_low_ms=math.nan, ci_high_ms=math.nan, realisations=None, verdict=verdict)

    a = CurveSet("five_mass", (read(120, 0.0, 38.0, VERDICT_PASS), read(300, 0.0, 24.0, VERDICT_FAIL)),
                 run_id=RUN_ID)
    b = CurveSet("multibody", (read(120, 0.0, 36.0, VERDICT_NOT_COMPARABLE), read(300, 0.0, math.nan, "", "failed")))
    fig = plot_cwc_comparison([a, b])
    ax = fig.axes[0]
    labels = ax.get_legend_handles_labels()[1]
    assert f"five_mass ({RUN_ID}), a_q = 0 m/s$^2$" in labels
    assert "multibody, a_q = 0 m/s$^2$" in labels                 # no identifier: none shown
    assert list(entry(ax, VERDICT_MARKS[VERDICT_FAIL][1])[0].get_xdata()) == [300.0]
    assert list(entry(ax, VERDICT_MARKS[VERDICT_NOT_COMPARABLE][1])[0].get_xdata()) == [120.0]
    assert list(entry(ax, "multibody, a_q = 0: no valid u_cr")[0].get_xdata()) == [300.0]
    assert legends_over_data(fig) == [] and axes_without_unit(fig) == []
    assert_fits(fig)


# -- the other figures ------------------------------------------------------------------------------------------
def _risk():
    c = SimpleNamespace(train_speed_kmh=(120.0, 300.0), critical_wind_speed_ms=(35.0, 28.0), a_q_ms2=0.0,
                        wind_angle_deg=90.0)
    seg = SimpleNamespace(name="A-B", speed_kmh=200.0, critical_wind_speed_ms=31.0, probability=1e-6)
    return SimpleNamespace(curve=c, segments=(seg,), line_correlated=1e-6, line_independent=2e-6,
                           climate=SimpleNamespace(name="test climate", line_bearing_deg=30.0))


def _optimisation():
    history = [SimpleNamespace(index=i, values=(4e4 + 1e3 * i, 200.0 + i), margin_ms=0.5 * i) for i in range(4)]
    return ["mechanics.car_body.mass", "scenario.train_speed_kmh"], history, history[-1]


def _contact_view():
    """A contact view of made-up numbers: a wheel and a rail parabola touching at y = +-0.75 m."""
    y = np.linspace(-0.04, 0.04, 41)

    def wheel(rail, sign):
        return {"rail": rail, "point_m": (sign * 0.75, 0.0), "law_point_m": (sign * 0.75, 0.0),
                "wheel_profile_m": [(sign * 0.75 + u, 0.3 * u * u) for u in y],
                "rail_profile_m": [(sign * 0.75 + u, -3.0 * u * u) for u in y], "normal": (0.0, 1.0),
                "contact_angle_rad": 0.03, "law_contact_angle_rad": 0.03, "normal_force_n": 6e4,
                "vertical_force_n": 6e4, "lateral_force_to_lee_n": 2e3, "penetration_m": 1e-5}

    return {"wheels": {"windward": wheel("right", -1.0), "lee": wheel("left", 1.0)}, "wheelset": 0, "gear": 0,
            "time_s": 20.0, "unloading_filtered": 0.8, "wind_speed_ms": 25.0, "lee_sign": 1}


OTHER_FIGURES = {
    "contact view": lambda: plot_contact_view(_contact_view()),
    "wind spectra": plot_wind_spectra,
    "admittance": plot_admittance,
    "wind history": lambda: plot_wind_history(np.linspace(0, 30, 301), {"front": 20 + np.sin(np.linspace(0, 30, 301))}),
    "wheel forces": lambda: plot_wheel_forces(np.linspace(0, 30, 301), {"Q": 5e4 + np.zeros(301)}, np.zeros(301),
                                              maximum=(10.0, 0.0, "assessed: max 0.000 (front) at t = 10.00 s")),
    "contact characteristic": lambda: plot_contact_characteristic(np.linspace(-8, 8, 50), np.linspace(-1, 1, 50),
                                                                  np.full(50, 0.05), np.full(50, 0.04),
                                                                  np.zeros(50), title="test"),
    "risk": lambda: plot_risk(_risk()),
    "wind angle": lambda: plot_wind_angle({200.0: ([60.0, 90.0, 120.0], [30.0, 28.0, 31.0])}, {200.0: (90.0, 28.0)}),
    "tornado": lambda: plot_tornado([("mass", 0.3), ("height", -0.5)], "at 200 km/h"),
    "optimisation": lambda: plot_optimisation(*_optimisation()),
}


@pytest.mark.parametrize("name", sorted(OTHER_FIGURES))
def test_the_other_figures_have_units_and_legends_off_the_curves(name):
    fig = OTHER_FIGURES[name]()
    assert axes_without_unit(fig) == []
    if name != "tornado":                           # the tornado has no legend
        assert legends_over_data(fig) == []
    assert_fits(fig)
