"""The multibody car's restart (the model contract's ``RunState``, ``vehicles.contract``).

A run started from a state that a full run recorded is that full run from there on: its filtered unloading
agrees with the full run's after the car's settling time (``restart_settling_s``) to within 1e-6, rigid
wheelsets and IRW sets, also from a state inside a flange-contact phase. Started from the state of a run at
another wind speed, it becomes the run of its own wind speed within the settling time, to within what the
assessment needs (1e-3 m/s of critical wind speed). The settling time itself is checked against the decay
rate measured on such a pair of runs.
"""
from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from assessment.search.evaluation import PointModel
from assessment.io.inputs import Overrides, load_inputs
from assessment.search.reruns import filter_tail_s
from assessment.settings.wind_models import filtered_unloading
from tests.vehicles.multibody.helpers import case as open_case
from tests.vehicles.multibody.helpers import vehicle
from wind.loads import steady_loads

SPEED_KMH = 300.0
WIND_MS = 21.7
"""Near the default car's critical mean wind of realisation 0 at 300 km/h (u_cr 21.73-21.74 m/s, both gears)."""
STATE_PERIOD_S = 1.0

SLOPE_PER_MS = 0.065
"""d(dQ/Q0)/du near the limit on the default car (0.856 at 21.0 m/s, 0.90 at 21.73 m/s: 0.06 per m/s)."""
RESULT_TOLERANCE = 1e-3 * SLOPE_PER_MS
"""What a rerun may differ from the full run without moving a critical wind speed by more than 1e-3 m/s."""


def _inputs():
    inp = load_inputs(overrides=Overrides(model="multibody", wind="stochastic", a_q_ms2=(0.0,)))
    return inp.scenario


@pytest.fixture(scope="module", params=["rigid", "irw"])
def runs(request):
    """The full 110 s stochastic run (realisation 0) with its states, the case still open."""
    scenario = _inputs()
    v = vehicle("ice3")
    c = open_case(v, SPEED_KMH, solver=scenario.solver, running_gear=request.param)
    model = PointModel(c, v, scenario, SPEED_KMH / 3.6, realisation=0)
    (run,) = model.wind.runs(model.ctx, WIND_MS)
    full = c.transient(run.history, run.end_time_s, state_period_s=STATE_PERIOD_S)
    half = 0.5 * steady_loads(v.aerodynamics, SPEED_KMH / 3.6, WIND_MS, model.ctx.wind_angle_rad,
                              scenario.wind_side, scenario.air_density)
    yield dict(gear=request.param, case=c, model=model, run=run, full=full, scenario=scenario,
               settling=c.restart_settling_s(half, half), half=half)
    c.close()


def _restarted(r, state, history=None, end_s=None):
    run = r["run"]
    return r["case"].transient(history or run.history, end_s or run.end_time_s, start=state)


def _difference_after(r, part, full, after_s):
    """Largest |filtered unloading| difference from ``after_s`` after the restart to the filter's end transient."""
    scenario = r["scenario"]
    fp, ff = filtered_unloading(part, scenario), filtered_unloading(full, scenario)
    i0 = int(round((part.time_s[0] - full.time_s[0]) / (full.time_s[1] - full.time_s[0])))
    np.testing.assert_allclose(part.time_s, full.time_s[i0:i0 + len(part.time_s)], atol=1e-9)   # the same grid
    t = part.time_s
    counted = (t >= t[0] + after_s) & (t <= t[-1] - filter_tail_s(scenario.filter.cutoff_hz))
    return float(np.abs(fp[counted] - ff[i0:i0 + len(t)][counted]).max())


def test_states_are_recorded_on_the_grid(runs):
    full = runs["full"]
    times = [s.time_s for s in full.states]
    assert times[0] == 0.0 and len(times) >= 100                   # a state a second (some may be skipped)
    assert all(abs(t / STATE_PERIOD_S - round(t / STATE_PERIOD_S)) < 1e-9 for t in times)
    assert runs["case"].restarts


def test_settling_estimate_is_the_linearised_cars(runs):
    """Ten time constants of the slowest mode at the mean loads: about 30 s on the default car (0.33 1/s, the car
    body's lateral mode against the closed bump stops), not the 15 s of the car at rest (0.65 1/s)."""
    c = runs["case"]
    rates = c.linearised_rates(runs["half"], runs["half"])
    assert rates[0] == pytest.approx(0.33, abs=0.02)
    assert runs["settling"] == pytest.approx(10.0 / rates[0])
    zero = np.zeros(6)
    assert c.slowest_decay_rate(zero, zero) == pytest.approx(0.646, abs=0.01)


@pytest.mark.parametrize("where", ["plain", "flange"])
def test_restart_from_its_own_state_is_the_full_run(runs, where):
    """From a state of the same run, the restart differs from the full run only by the integrator's restart (its
    algorithmic accelerations start from the computed ones, and Newton's iterations differ within their
    tolerance): within 1e-6 after the settling time. ``flange``: the recorded state with the largest lee
    contact angle (IRW sets: 0.25 rad, up the flange; rigid wheelsets: 0.10 rad, the flange root)."""
    full = runs["full"]
    if where == "plain":
        state = next(s for s in full.states if s.time_s == 20.0)
    else:
        angle = np.max([full.channels[f"wheelset{k + 1}_contact_angle_lee_rad"]
                        for k in range(runs["case"].handles.n_wheelsets)], axis=0)
        index = [int(round(s.time_s / (full.time_s[1] - full.time_s[0]))) for s in full.states]
        state = full.states[int(np.argmax(angle[index]))]
        largest = float(angle[index].max())
        assert largest > (0.2 if runs["gear"] == "irw" else 0.09)
        assert state.time_s <= full.time_s[-1] - runs["settling"] - 10.0, "the test needs time after the settling"
    part = _restarted(runs, state)
    assert part.time_s[0] == pytest.approx(state.time_s)
    np.testing.assert_allclose(part.wheel_loads[0], full.wheel_loads[int(round(state.time_s / 0.01))], rtol=1e-12)
    assert _difference_after(runs, part, full, runs["settling"]) < 1e-6


def test_restart_from_another_wind_speed_settles(runs):
    """From the state at 20 s of the run at 21.7 m/s, a run at 3 % more wind becomes the full run at that wind
    within the settling time (to within 1e-3 m/s of critical wind speed, :data:`RESULT_TOLERANCE`), and its
    difference from it decays at the rate of the linearised car's slowest mode (within 25 %)."""
    c, model = runs["case"], runs["model"]
    (other,) = model.wind.runs(model.ctx, 1.03 * WIND_MS)
    full_other = c.transient(other.history, other.end_time_s)
    state = next(s for s in runs["full"].states if s.time_s == 20.0)
    part = _restarted(runs, state, other.history, other.end_time_s)
    settling = runs["settling"]
    assert _difference_after(runs, part, full_other, settling) < RESULT_TOLERANCE
    # the decay: the difference 8 s and 16 s after the restart (after the filter's own start transient)
    d8, d16 = (_difference_after(runs, part, full_other, s) for s in (8.0, 16.0))
    rate = math.log(d8 / d16) / 8.0
    assert rate == pytest.approx(10.0 / settling, rel=0.25)


def test_restart_refuses_a_start_off_the_sample_grid(runs):
    state = runs["full"].states[5]
    off = dataclasses.replace(state, time_s=state.time_s + 0.003)
    with pytest.raises(ValueError, match="sample grid"):
        _restarted(runs, off)
