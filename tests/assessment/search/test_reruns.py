"""Reruns in windows (``assessment.search.reruns``): the windows planned on a full run, the growth-ratio test, and
the critical wind speeds of real stochastic searches with and without windows."""
import dataclasses
import math

import numpy as np
import pytest

from assessment.search import reruns
from assessment.search.reruns import MARGIN, Reference, plan_windows, read_windows
from vehicles.contract import RunState

STEP = 0.02
END = 110.0
START = 10.0        # the assessment start
SETTLING = 25.0
CUTOFF = 2.0        # lead 29 s, tail 4 s


def _grid():
    return np.round(np.arange(0.0, END + STEP / 2, STEP), 10)


def _bumps(t, peaks):
    """A smooth unloading of 0.3 with Gaussian bumps (time, height, width 0.3 s); two running gears, the rear one
    at 0.9 of the front."""
    f = 0.3 + sum((h - 0.3) * np.exp(-0.5 * ((t - c) / 0.3) ** 2) for c, h in peaks)
    return np.column_stack([f, 0.9 * f])


def _reference(peaks, wind_ms=25.0):
    t = _grid()
    states = [RunState(float(s), ("state", s)) for s in np.arange(0.0, END, 1.0)]
    return Reference(wind_ms, [t], [_bumps(t, peaks)], [tuple(states)], [END])


def _windows_of(ref, wind_ms=26.0):
    return plan_windows(ref, wind_ms, START, SETTLING, CUTOFF)


def _read(ref, windows, now):
    """read_windows on the windows' stretches of the unloading ``now`` (an array on the full grid)."""
    t = ref.time_s[0]
    times, filtered = [], []
    for w in windows:
        keep = (t >= w.start.time_s - 1e-9) & (t <= w.end_s + 1e-9)
        times.append(t[keep])
        filtered.append(now[keep])
    return read_windows(ref, windows, times, filtered, START)


def test_windows_cover_the_instants_near_the_maximum_only():
    """Peaks of 1.0 at 50 s and 0.96 at 90 s (within the 5 % margin) get a window each, started 29 s earlier
    from a recorded state, counted from the end of the lead to 4 s before their end; 0.9 at 70 s none."""
    windows = _windows_of(_reference([(50.0, 1.0), (70.0, 0.9), (90.0, 0.96)]))
    assert len(windows) == 2
    for w, centre in zip(windows, (50.0, 90.0), strict=True):
        assert w.run == 0
        assert w.start.time_s == math.floor(w.start.time_s) and w.start.data == ("state", w.start.time_s)
        assert w.count_from_s == pytest.approx(w.start.time_s + SETTLING + 4.0)
        assert w.count_from_s <= centre - 0.3 and w.count_from_s > centre - 2.0     # the hot span starts ~0.5 s early
        assert w.count_to_s == pytest.approx(w.end_s - 4.0) and centre < w.count_to_s < centre + 2.0
    assert reruns.MAX_STEP == 0.10 and MARGIN == 0.05


def test_an_early_maximum_starts_from_rest_and_counts_from_the_start():
    """A peak at 20 s: the window starts at the run's start (the rest state every run shares), exact from there."""
    (w,) = _windows_of(_reference([(20.0, 1.0)]))
    assert w.start.time_s == 0.0 and w.count_from_s == 0.0


def test_a_maximum_near_the_end_is_counted_to_the_end():
    (w,) = _windows_of(_reference([(108.0, 1.0)]))
    assert w.end_s == END and w.count_to_s == END


def test_close_peaks_share_one_window():
    """Peaks 20 s apart: one window (a restart between them would simulate a longer lead than the gap)."""
    (w,) = _windows_of(_reference([(50.0, 1.0), (70.0, 0.98)]))
    assert w.count_from_s < 50.0 < 70.0 < w.count_to_s


@pytest.mark.parametrize("wind_ms", [22.4, 27.6])
def test_a_step_beyond_ten_per_cent_is_a_full_run(wind_ms):
    assert _windows_of(_reference([(50.0, 1.0)]), wind_ms) is None


def test_windows_covering_most_of_the_run_make_a_full_run():
    """Peaks every 35 s within the margin: windows over more than 75 % of the run."""
    assert _windows_of(_reference([(c, 1.0) for c in (25.0, 60.0, 95.0)])) is None


def test_no_recorded_states_no_windows():
    ref = _reference([(50.0, 1.0)])
    assert _windows_of(dataclasses.replace(ref, states=[()])) is None


def test_uniform_growth_is_accepted_with_the_maximum_of_the_windows():
    """Every instant grows by 4 %: the result is 1.04 at 50 s on the front gear; the rear gear's value is its
    largest in the windows."""
    ref = _reference([(50.0, 1.0), (90.0, 0.96)])
    windows = _windows_of(ref)
    values, place = _read(ref, windows, 1.04 * ref.filtered[0])
    assert values == pytest.approx([1.04, 0.936])
    assert place[:2] == (0, 0) and place[2] == pytest.approx(50.0)


def test_growth_ratios_spread_wider_than_the_margin_make_a_full_run():
    """The 0.96 peak grows by 8 %, the 1.0 peak by 2 %: the maximum moves to 90 s. The ratios' spread (1.06)
    times the largest (1.08) would lift an outside instant at 0.95 to 1.086 > 1.037: a full run."""
    ref = _reference([(50.0, 1.0), (90.0, 0.96)])
    windows = _windows_of(ref)
    t = ref.time_s[0]
    growth = np.where(t > 70.0, 1.08, 1.02)[:, None]
    assert _read(ref, windows, growth * ref.filtered[0]) is None


def test_a_small_spread_of_growth_is_accepted_where_the_maximum_moves():
    """Growth of 3.0 and 3.5 %: the 0.96 peak stays below; spread 1.005 times 1.035 lifts 0.95 to 0.988 < 1.03."""
    ref = _reference([(50.0, 1.0), (90.0, 0.96)])
    windows = _windows_of(ref)
    t = ref.time_s[0]
    growth = np.where(t > 70.0, 1.035, 1.03)[:, None]
    values, place = _read(ref, windows, growth * ref.filtered[0])
    assert values[0] == pytest.approx(1.03) and place[2] == pytest.approx(50.0)


def test_the_test_cannot_see_an_outside_peak_growing_faster_than_the_windows():
    """The heuristic's blind spot, stated as a test: the 0.9 peak at 70 s (outside the windows) grows by 20 % to
    1.08 while every window sample grows by 2 %; the windows' maximum, 1.02, is accepted although the run's
    maximum is 1.08. The module's assumption rules this out for the crosswind loads (every instant's loads scale
    alike with the wind speed); the full CWC with and without windows is its check."""
    ref = _reference([(50.0, 1.0), (70.0, 0.9), (90.0, 0.96)])
    windows = _windows_of(ref)
    t = ref.time_s[0]
    outside = np.abs(t - 70.0) < 2.0
    now = ref.filtered[0] * 1.02
    now[outside] = ref.filtered[0][outside] * 1.2
    assert now.max() == pytest.approx(1.08)
    values, place = _read(ref, windows, now)
    assert values[0] == pytest.approx(1.02) and place[2] == pytest.approx(50.0)


def test_a_negative_unloading_in_the_windows_makes_a_full_run():
    ref = _reference([(50.0, 1.0)])
    windows = _windows_of(ref)
    assert _read(ref, windows, -ref.filtered[0]) is None


def test_windows_off_the_reference_grid_make_a_full_run():
    ref = _reference([(50.0, 1.0)])
    (w,) = _windows_of(ref)
    t = ref.time_s[0]
    keep = (t >= w.start.time_s) & (t <= w.end_s)
    assert read_windows(ref, [w], [t[keep] + 0.005], [ref.filtered[0][keep]], START) is None


# -- real searches -------------------------------------------------------------------------------------------

@pytest.mark.validation
@pytest.mark.parametrize("train_speed_kmh, realisation", [
    (300, 1), pytest.param(140, 0, marks=pytest.mark.slow), pytest.param(400, 2, marks=pytest.mark.slow)])
def test_stochastic_searches_with_and_without_windows_agree(train_speed_kmh, realisation):
    """The critical wind speed of a realisation's search with reruns in windows equals the one with full runs
    only within 3e-5 m/s (the windows' documented accuracy, 2e-6 in dQ/Q0, moves a root by up to 2.2e-5 m/s at
    the unloading's slope of about 0.09 per m/s near 0.9); the searches take the same number of evaluations
    and at least one was in windows."""
    from assessment.search.evaluation import evaluate_point
    from tests.vehicles.five_mass_fixtures import default_scenario, default_vehicle
    vehicle, scenario = default_vehicle(), default_scenario()
    scenario = dataclasses.replace(scenario, wind_model="stochastic",
                                   solver=dataclasses.replace(scenario.solver, method="transient"))
    off = dataclasses.replace(scenario, search=dataclasses.replace(scenario.search, windowed_reruns=False))
    with_windows = evaluate_point(vehicle, scenario, train_speed_kmh, 0.0, realisation)
    full = evaluate_point(vehicle, off, train_speed_kmh, 0.0, realisation)
    assert with_windows.status == full.status == "ok"
    assert with_windows.windowed_evaluations >= 1 and full.windowed_evaluations == 0
    assert with_windows.evaluations == full.evaluations
    assert with_windows.critical_wind_speed_ms == pytest.approx(full.critical_wind_speed_ms, abs=3e-5)


@pytest.mark.validation
def test_time_histories_after_a_windowed_search_are_a_full_run(tmp_path):
    """The time-history file of a search whose last evaluations were in windows covers the whole run."""
    import csv

    from assessment.search.evaluation import evaluate_point
    from tests.vehicles.five_mass_fixtures import default_scenario, default_vehicle
    scenario = default_scenario()
    scenario = dataclasses.replace(scenario, wind_model="stochastic",
                                   solver=dataclasses.replace(scenario.solver, method="transient"))
    path = tmp_path / "th.csv"
    point = evaluate_point(default_vehicle(), scenario, 300, 0.0, 1, time_history_file=str(path))
    assert point.windowed_evaluations >= 1
    with open(path, newline="") as fh:
        times = [float(row["time_s"]) for row in csv.DictReader(fh)]
    assert times[0] == 0.0 and times[-1] == pytest.approx(110.0)


# -- the point model's fallbacks ------------------------------------------------------------------------------

def _point_model(realisation=1, train_speed_kmh=300):
    from assessment.search.evaluation import PointModel, open_point_case
    from tests.vehicles.five_mass_fixtures import default_scenario, default_vehicle
    vehicle, scenario = default_vehicle(), default_scenario()
    scenario = dataclasses.replace(scenario, wind_model="stochastic",
                                   solver=dataclasses.replace(scenario.solver, method="transient"))
    case = open_point_case(vehicle, scenario, train_speed_kmh / 3.6, 0.0)
    return case, PointModel(case, vehicle, scenario, train_speed_kmh / 3.6, realisation)


def test_a_window_the_solver_fails_on_makes_a_full_run(monkeypatch):
    """A SimulationError in a window (a restart the solver could not take) makes the evaluation a full run,
    which becomes the new reference; the values are those of a plain full run."""
    from vehicles.contract import SimulationError
    case, model = _point_model()
    with case:
        model(22.5)
        transient = case.transient

        def failing(history, end_time_s, start=None, **options):
            if start is not None:
                raise SimulationError("dynamic solver failed: test")
            return transient(history, end_time_s, start=start, **options)
        monkeypatch.setattr(case, "transient", failing)
        values = model(22.9)
        assert model.windowed == 0 and model.last[0] == 22.9 and model._reference.wind_speed_ms == 22.9
        monkeypatch.setattr(case, "transient", transient)
        model.windowed_reruns = False
        np.testing.assert_allclose(model(22.9), values, rtol=0, atol=1e-12)


def test_a_rejected_window_reading_makes_a_full_run(monkeypatch):
    """When the growth-ratio test rejects the windows, the evaluation is a full run (and the new reference);
    when it accepts, the evaluation counts as windowed and the reference stays."""
    case, model = _point_model()
    with case:
        model(22.5)
        model(22.9)
        assert model.windowed == 1 and model._reference.wind_speed_ms == 22.5
        monkeypatch.setattr(reruns, "read_windows", lambda *a: None)
        model(23.1)
        assert model.windowed == 1 and model._reference.wind_speed_ms == 23.1 and model.last[0] == 23.1


def test_models_that_cannot_restart_and_steady_wind_never_use_windows():
    from assessment.search.evaluation import PointModel
    from tests.vehicles.five_mass_fixtures import default_scenario, default_vehicle
    vehicle, scenario = default_vehicle(), default_scenario()
    transient = dataclasses.replace(scenario.solver, method="transient")

    class NoRestart:             # the contract without the restart (the multibody car's case)
        running_gear_positions_m, time_step_s, restarts = (9.5, -9.5), 0.01, False

    class Restarts(NoRestart):
        restarts = True
    stochastic = dataclasses.replace(scenario, wind_model="stochastic", solver=transient)
    assert not PointModel(NoRestart(), vehicle, stochastic, 80.0, 0).windowed_reruns
    assert PointModel(Restarts(), vehicle, stochastic, 80.0, 0).windowed_reruns
    steady = dataclasses.replace(scenario, wind_model="steady", solver=transient)
    assert not PointModel(Restarts(), vehicle, steady, 80.0).windowed_reruns
    off = dataclasses.replace(stochastic, search=dataclasses.replace(stochastic.search, windowed_reruns=False))
    assert not PointModel(Restarts(), vehicle, off, 80.0, 0).windowed_reruns


def test_no_settling_estimate_leaves_only_windows_from_rest(monkeypatch):
    """A model without a settling estimate at the reference (its loaded equilibrium or linearisation failed):
    no window starts from a recorded state other than the run's start, and the search goes on."""
    from vehicles.contract import SimulationError
    case, model = _point_model()
    with case:
        def no_estimate(front, rear):
            raise SimulationError("no linearisation at the loaded equilibrium: test")
        monkeypatch.setattr(case, "restart_settling_s", no_estimate)
        planned = []
        plan = reruns.plan_windows
        monkeypatch.setattr(reruns, "plan_windows", lambda *a: planned.append(plan(*a)) or planned[-1])
        model(22.5)
        values = model(22.9)
        assert model._settling[1] == math.inf and np.isfinite(values).all() and len(planned) == 1


def test_an_infinite_settling_plans_only_windows_from_rest():
    """With no settling estimate, a maximum at 50 s gets one window from the run's start (exact), counted from
    there; one at 100 s would need the whole run: a full run."""
    (w,) = plan_windows(_reference([(50.0, 1.0)]), 26.0, START, math.inf, CUTOFF)
    assert w.start.time_s == 0.0 and w.count_from_s == 0.0 and w.count_to_s == pytest.approx(50.115, abs=0.02)
    assert plan_windows(_reference([(100.0, 1.0)]), 26.0, START, math.inf, CUTOFF) is None


@pytest.mark.parametrize("cutoff_hz", [1.7, 3.0])
def test_windows_end_on_the_time_grid(cutoff_hz):
    """A filter tail that is not a whole number of steps (8 periods of 1.7 or 3 Hz): the window still ends on
    the run's time grid (a run keeps its fixed step), at least a tail after its last hot instant."""
    ref = _reference([(50.0, 1.0)])
    (w,) = plan_windows(ref, 26.0, START, SETTLING, cutoff_hz)
    steps = w.end_s / STEP
    assert steps == pytest.approx(round(steps), abs=1e-9)
    assert w.end_s - w.count_to_s == pytest.approx(8.0 / cutoff_hz, abs=STEP)
