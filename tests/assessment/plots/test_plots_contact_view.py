"""The contact figure of the multibody car (seed Fig. 18): written beside a point's time histories at the
instant the time-history figure marks, drawn from its own files, the contact point on both drawn profiles,
the contact angle in the figure that of ``contact_configuration``, everything inside the figure."""
import dataclasses
import json
import re

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt
import numpy as np
import pytest

from assessment.search.evaluation import PointModel, contact_view_file, filtered_unloading, open_point_case, \
    write_contact_view
from assessment.plots.multibody import plot_contact_file
from vehicles.multibody.views import load_contact_data
from tests.assessment.plots.test_plots_fit import assert_fits
from tests.vehicles.five_mass_fixtures import default_scenario, default_vehicle
from tests.vehicles.multibody.test_views import polyline_distance

SPEED_KMH = 200.0
WIND_MS = 20.0


@pytest.fixture(autouse=True)
def _close_figures():
    yield
    plt.close("all")


@pytest.fixture(scope="module")
def gust(tmp_path_factory):
    """A Chinese-hat gust evaluation of the default coach's multibody car and its contact files."""
    base = default_scenario()
    scenario = dataclasses.replace(base, model="multibody", wind_model="chinese_hat",
                                   solver=dataclasses.replace(base.solver, method="transient"))
    vehicle = default_vehicle()
    folder = tmp_path_factory.mktemp("time_histories")
    csv_file = contact_view_file(folder / "aq0.000_v0200.00.csv")
    with open_point_case(vehicle, scenario, SPEED_KMH / 3.6, 0.0) as case:
        model = PointModel(case, vehicle, scenario, SPEED_KMH / 3.6)
        model(WIND_MS)
        _, _, results = model.last
        filtered = [filtered_unloading(r, scenario) for r in results]
        view = write_contact_view(csv_file, model)
        config = [w for w in case.contact_configuration(view["time_s"]) if w.wheelset == view["wheelset"]]
        leading = case.leading_wheelset(view["gear"])
        # the instant's run is not the case's last one: the case runs it again for its states
        wind_speed, runs, _ = model.last
        others = [k for k in range(len(runs)) if k != view["run"]]
        case.transient(runs[others[0]].history, runs[others[0]].end_time_s)
        order = [view["run"], others[0]]
        model.last = (wind_speed, [runs[k] for k in order], [results[k] for k in order])
        again = write_contact_view(folder / "contact_again.csv", model)
    return {"scenario": scenario, "csv": csv_file, "view": view, "config": config, "filtered": filtered,
            "wheel_forces": [r.wheel_forces for r in results], "again": again,
            "times": [r.time_s for r in results], "leading": leading}


def test_the_instant_is_the_largest_filtered_unloading(gust):
    view = gust["view"]
    start = gust["scenario"].unsteady.assessment_start_time_s
    best = (-1.0, None, None)
    for k, (t, f) in enumerate(zip(gust["times"], gust["filtered"])):
        for g in range(f.shape[1]):
            best = max(best, (float(f[t >= start, g].max()), k, g), key=lambda x: x[0])
    assert view["unloading_filtered"] == pytest.approx(best[0], abs=1e-12)
    assert (view["run"], view["gear"]) == best[1:]
    t, f = gust["times"][view["run"]], gust["filtered"][view["run"]][:, view["gear"]]
    assert view["time_s"] == pytest.approx(t[int(np.argmax(np.where(t >= start, f, -1.0)))])
    assert view["wheelset"] == gust["leading"]
    # the states are those of the instant's run (the case re-runs it when it was not the last): its wheel forces
    i = int(np.argmin(np.abs(t - view["time_s"])))
    forces = gust["wheel_forces"][view["run"]][i, view["wheelset"]]
    assert [view["wheels"][s]["vertical_force_n"] for s in ("windward", "lee")] == pytest.approx(forces, rel=1e-9)
    again = gust["again"]
    assert again["run"] == 0 and again["time_s"] == view["time_s"]
    assert [again["wheels"][s]["vertical_force_n"] for s in ("windward", "lee")] == pytest.approx(forces, rel=1e-9)


def test_the_files_carry_the_drawn_numbers(gust):
    assert gust["csv"].name == "contact_aq0.000_v0200.00.csv" and gust["csv"].with_suffix(".json").is_file()
    back = load_contact_data(gust["csv"])
    for side in ("windward", "lee"):
        for key in ("wheel_profile_m", "rail_profile_m"):
            np.testing.assert_allclose(back["wheels"][side][key], gust["view"]["wheels"][side][key], rtol=1e-8)
    assert json.loads(gust["csv"].with_suffix(".json").read_text())["wind_speed_ms"] == WIND_MS


def drawn(ax, gid):
    line = next(ln for ln in ax.get_lines() if ln.get_gid() == gid)
    return np.column_stack([line.get_xdata(), line.get_ydata()]) / 1e3          # drawn in mm


def test_the_lee_contact_point_lies_on_both_drawn_profiles(gust):
    fig = plot_contact_file(gust["csv"])
    lee = next(ax for ax in fig.axes if ax.get_title().startswith("lee wheel"))
    point = drawn(lee, "contact_point")[0]
    w = gust["view"]["wheels"]["lee"]
    step = gust["view"]["profile_step_m"]
    assert point == pytest.approx(w["point_m"], abs=1e-9)
    assert polyline_distance(drawn(lee, "rail_profile"), point) < 0.05 * step
    assert polyline_distance(drawn(lee, "wheel_profile"), point) <= w["penetration_m"] + 0.05 * step
    assert w["penetration_m"] < 0.2e-3


def test_the_contact_angle_in_the_figure_is_contact_configurations(gust):
    fig = plot_contact_file(gust["csv"])
    for w in gust["config"]:
        ax = next(a for a in fig.axes if a.get_title().startswith(f"{w.side} wheel"))
        text = next(t.get_text() for t in ax.texts if t.get_gid() == "contact_text")
        shown = float(re.match(r"γ = ([-0-9.]+) rad", text).group(1))
        assert shown == pytest.approx(w.contact_angle, abs=5e-5)
        assert f"Q = {w.vertical_force / 1e3:.1f} kN" in text
    assert_fits(fig)


def test_the_run_figures_draw_it_and_the_report_leaves_it_out(gust, tmp_path):
    from assessment.io.outputs import _run_figures
    from assessment.report.run_folder import _time_histories

    folder = tmp_path / "time_histories"
    folder.mkdir()
    for suffix in (".csv", ".json"):
        (folder / gust["csv"].with_suffix(suffix).name).write_bytes(gust["csv"].with_suffix(suffix).read_bytes())
    written = _run_figures(tmp_path, gust["scenario"])
    assert written == ["time_histories/contact_aq0.000_v0200.00.png"]
    assert (tmp_path / written[0]).stat().st_size > 10_000
    assert _time_histories(tmp_path) == ()


def test_a_point_with_time_histories_writes_the_contact_at_the_marked_instant(tmp_path):
    """evaluate_point of the multibody car writes contact_<point>.csv beside <point>.csv, at the instant
    the time-history figure marks (steady wind: the settled end)."""
    from assessment.search.evaluation import evaluate_point
    from assessment.plots.case import time_history_instant

    base = default_scenario()
    scenario = dataclasses.replace(base, model="multibody", train_speeds_kmh=(SPEED_KMH,), a_q_ms2=(0.0,),
                                   solver=dataclasses.replace(base.solver, method="transient", end_time_s=40.0))
    history = tmp_path / "aq0.000_v0200.00.csv"
    point = evaluate_point(default_vehicle(), scenario, SPEED_KMH, 0.0, time_history_file=str(history))
    assert point.status == "ok"
    contact = load_contact_data(tmp_path / "contact_aq0.000_v0200.00.csv")
    marked = time_history_instant(np.genfromtxt(history, delimiter=",", names=True), scenario)
    assert contact["time_s"] == pytest.approx(marked.time_s) == pytest.approx(40.0)
    assert (contact["gear"], contact["unloading_filtered"]) == (marked.gear, pytest.approx(marked.value, abs=1e-6))
    assert contact["wind_speed_ms"] == pytest.approx(point.critical_wind_speed_ms)


@pytest.mark.slow   # 12 s through the CLI with --report; the point-level test above writes the same files
def test_a_multibody_run_with_time_histories_writes_and_reports_the_contact_figure(tmp_path):
    """Through the command line: contact_<point>.png beside <point>.png, and the report of the run lists the
    point's time history once (the contact files are not time histories)."""
    import yaml

    import run_cwc
    from assessment.settings.resources import default_scenario_file

    scenario = yaml.safe_load(default_scenario_file().read_text())
    scenario["solver"]["end_time_s"] = 40.0
    scenario["reference_curves"] = []
    (tmp_path / "short.yaml").write_text(yaml.safe_dump(scenario))
    out = tmp_path / "run"
    assert run_cwc.main(["--scenario", str(tmp_path / "short.yaml"), "--model", "multibody", "--speeds-kmh", "200",
                         "--aq", "0", "--time-histories", "--jobs", "1", "--report", "--quiet",
                         "--out", str(out)]) == 0
    names = sorted(p.name for p in (out / "time_histories").iterdir())
    assert names == ["aq0.000_v0200.00.csv", "aq0.000_v0200.00.png", "contact_aq0.000_v0200.00.csv",
                     "contact_aq0.000_v0200.00.json", "contact_aq0.000_v0200.00.png"]
    html = (out / "report.html").read_text()
    assert "aq0.000_v0200.00" in html and "contact_aq0.000_v0200.00" not in html
