"""The instant a figure marks is the one the assessment reads: each wind model's ``assessed_instant`` gives
the value its ``unloading`` returns (the reference), at a sample whose filtered unloading is that value."""
import dataclasses

import numpy as np
import pytest

from assessment.settings.wind_models import PointContext, filtered_unloading, wind_model
from tests.vehicles.five_mass_fixtures import default_scenario
from vehicles.contract import CaseResult

Q0 = np.full((2, 2), 1e5)


def result(time_s, unloading_front, unloading_rear):
    """A case result whose windward wheels carry (1 - u) Q0 (lee side: the rest)."""
    u = np.column_stack([unloading_front, unloading_rear])
    loads = np.stack([(1 - u) * 1e5, (1 + u) * 1e5], axis=-1)
    return CaseResult(np.asarray(time_s, dtype=float), loads, Q0)


def context(scenario):
    return PointContext(aerodynamics=None, scenario=scenario, train_speed_ms=80.0, wind_angle_rad=np.pi / 2,
                        gear_positions_m=(8.7, -8.7), time_step_s=0.01)


@pytest.fixture(scope="module")
def scenario():
    return default_scenario()


def test_unsteady_models_mark_the_maximum_after_the_assessment_start(scenario):
    s = dataclasses.replace(scenario, wind_model="chinese_hat",
                            solver=dataclasses.replace(scenario.solver, method="transient"))
    t = np.arange(0.0, 30.0, 0.01)
    early = 0.95 * np.exp(-((t - 5.0) / 0.5) ** 2)            # larger, but before the assessment start (10 s)
    runs = [result(t, 0.6 * np.exp(-((t - 20.0) / 0.8) ** 2) + early, 0.3 + 0 * t),
            result(t, 0.2 + 0 * t, 0.7 * np.exp(-((t - 21.0) / 0.8) ** 2))]
    model = wind_model("chinese_hat")
    expected = float(np.max(model.unloading(context(s), runs)))
    filtered = [filtered_unloading(r, s) for r in runs]
    instant = model.assessed_instant(s, [r.time_s for r in runs], filtered)
    assert instant.value == pytest.approx(expected, rel=1e-12)
    assert (instant.run, instant.gear) == (1, 1)
    assert instant.time_s == pytest.approx(21.0, abs=0.3)         # the 2 Hz filter delays the peak a little
    assert filtered[instant.run][instant.sample, instant.gear] == instant.value
    assert instant.time_s >= s.unsteady.assessment_start_time_s
    # the place the search compares (read in the same filter pass as the values) is this instant
    values, place = model.unloading_and_place(context(s), runs)
    np.testing.assert_array_equal(values, model.unloading(context(s), runs))
    assert place[:2] == (instant.run, instant.gear) and place[2] == pytest.approx(instant.time_s, abs=1e-12)


def test_steady_wind_marks_the_settled_end_not_the_ramp_overshoot(scenario):
    s = dataclasses.replace(scenario, wind_model="steady", solver=dataclasses.replace(scenario.solver, end_time_s=30.0))
    t = np.arange(0.0, 30.0 + 1e-9, 0.01)
    rise = 1 - np.exp(-t / 2.0)
    overshoot = 0.05 * np.exp(-((t - 8.0) / 1.5) ** 2)
    r = result(t, 0.85 * rise + overshoot, 0.8 * rise)
    model = wind_model("steady")
    expected = model.unloading(context(s), [r])
    filtered = [filtered_unloading(r, s)]
    instant = model.assessed_instant(s, [t], filtered)
    assert instant.value == pytest.approx(expected.max(), rel=1e-12)
    values, place = model.unloading_and_place(context(s), [r])
    assert place == (instant.run, instant.gear, instant.time_s)
    assert instant.gear == 0 and instant.sample == len(t) - 1
    assert filtered[0][:, 0].max() > instant.value + 0.02          # the overshoot is larger, and not marked


def test_a_steady_run_stopped_at_lift_off_marks_its_maximum(scenario):
    s = dataclasses.replace(scenario, wind_model="steady", solver=dataclasses.replace(scenario.solver, end_time_s=60.0))
    t = np.arange(0.0, 12.0, 0.01)                                 # the model ended the run at 12 s of 60
    u = np.minimum(t / 8.0, 1.0)
    instant = wind_model("steady").assessed_instant(s, [t], [filtered_unloading(result(t, u, 0.5 * u), s)])
    assert instant.value > 0.95 and instant.gear == 0


@pytest.mark.parametrize("wind", ["chinese_hat", "stochastic"])
def test_a_run_that_overturns_before_the_assessment_start_reads_as_overturned(scenario, wind):
    """A gust or turbulent run whose car tips over in the load ramp ends before the assessment start (10 s): it
    has no sample to search after it, and reads as dQ/Q0 = 1 on its lifted gear, not as an error (it was a
    ValueError, an internal error of the point, before)."""
    s = dataclasses.replace(scenario, wind_model=wind, solver=dataclasses.replace(scenario.solver, method="transient"))
    t = np.arange(0.0, 6.0, 0.01)
    lifted = np.minimum(t / 5.0, 1.0)                          # the front gear's windward wheels lift off at 5 s
    run = dataclasses.replace(result(t, lifted, 0.5 * lifted), overturned=True)
    model = wind_model(wind)
    runs = [run] * (2 if wind == "chinese_hat" else 1)
    values, place = model.unloading_and_place(context(s), runs)
    assert values[0] == 1.0 and 0.5 <= values[1] <= 1.0
    assert place[1] == 0
