"""A five-mass run restarted from a recorded state (the model contract's restart): against the full run under the
same loads, and after ``restart_settling_s`` against the full run under other loads, on three vehicles."""
import dataclasses
import math

import exudyn as exu
import numpy as np
import pytest

from assessment.criterion.filtering import lowpass
from assessment.search.reruns import filter_tail_s
from assessment.criterion.unloading import gear_unloading
from assessment.settings.wind_models import PointContext, wind_model
from assessment.settings.resources import data_file
from tests.vehicles.five_mass_fixtures import default_scenario, default_vehicle, five_mass_case
from vehicles.exudyn_case import ExudynCase
from vehicles.five_mass.case import FiveMassCase
from vehicles.contract import CaseSettings
from vehicles.records import load_vehicle
from wind.loads import steady_loads


def _turbulent(case, train_speed_kmh, realisation, vehicle=None):
    """(scenario, the runs at a mean wind speed) of a stochastic point of a vehicle (default: the default coach)."""
    scenario = default_scenario()
    scenario = dataclasses.replace(scenario, wind_model="stochastic",
                                   solver=dataclasses.replace(scenario.solver, method="transient"))
    ctx = PointContext((vehicle or default_vehicle()).aerodynamics, scenario, train_speed_kmh / 3.6, np.pi / 2,
                       case.running_gear_positions_m, case.time_step_s, realisation)
    return scenario, (lambda u: wind_model("stochastic").runs(ctx, u)[0])


def _settling(case, vehicle, train_speed_kmh, wind_ms):
    half = 0.5 * steady_loads(vehicle.aerodynamics, train_speed_kmh / 3.6, wind_ms, np.pi / 2, "right", 1.225)
    return case.restart_settling_s(half, half)


def _filtered(result, scenario):
    u = gear_unloading(result.wheel_loads, result.static_wheel_loads)
    return lowpass(u.T, result.time_s[1] - result.time_s[0], scenario.filter).T


def _state_at(states, time_s):
    return next(s for s in states if abs(s.time_s - time_s) < 1e-9)


def test_states_are_recorded_on_the_period_from_the_start():
    """One state per period from t = 0 to the end (the state at t = 0 is the rest state every run starts from)."""
    with five_mass_case() as case:
        scenario, run_at = _turbulent(case, 260, 1)
        run = run_at(24.0)
        result = case.transient(run.history, 12.0, state_period_s=1.0)
        assert [s.time_s for s in result.states] == pytest.approx(np.arange(12.0))
        again = case.transient(run.history, 12.0)
        assert again.states == ()
        rest = case.mbs.systemData.GetSystemState(exu.ConfigurationType.Initial)     # the run's initial values
        np.testing.assert_array_equal(result.states[0].data[0], rest[0])


@pytest.mark.parametrize("train_speed_kmh, realisation, wind_ms", [(260, 1, 24.0), (400, 5, 19.0)])
def test_a_restart_under_the_same_loads_continues_the_run(train_speed_kmh, realisation, wind_ms):
    """From the states recorded at 40 s and 60 s, the restarted run repeats the full run's wheel loads within
    2e-5 of Q0 in its first seconds (the generalized-alpha accelerations are recomputed at the restart and
    Newton's iterations, converged to 1e-3, differ from the full run's: the transient tests' Newton criterion;
    1.7e-5 the largest seen), and within 1e-7 of Q0 after ``restart_settling_s`` (measured below 2e-8)."""
    with five_mass_case() as case:
        scenario, run_at = _turbulent(case, train_speed_kmh, realisation)
        run = run_at(wind_ms)
        full = case.transient(run.history, run.end_time_s, state_period_s=1.0)
        q0 = full.static_wheel_loads.max()
        for start in (40.0, 60.0):
            part = case.transient(run.history, start + 30.0, start=_state_at(full.states, start))
            assert part.time_s[0] == pytest.approx(start) and part.time_s[-1] == pytest.approx(start + 30.0)
            i = int(round(start / case.time_step_s))
            error = np.abs(part.wheel_loads - full.wheel_loads[i:i + len(part.time_s)]).max(axis=(1, 2)) / q0
            assert error.max() < 2e-5
            settled = part.time_s >= start + _settling(case, default_vehicle(), train_speed_kmh, wind_ms)
            assert error[settled].max() < 1e-7
        # a run from rest afterwards is the first run again (the rest state is restored)
        again = case.transient(run.history, run.end_time_s)
        np.testing.assert_allclose(again.wheel_loads, full.wheel_loads, rtol=0, atol=1e-9 * q0)


SLOW = pytest.mark.slow
ICE3, NGT, DYTSI = "ice3_intermediate.yaml", "ngt_like_intermediate.yaml", "dytsi_cooperrider.yaml"


@pytest.mark.validation
@pytest.mark.parametrize("vehicle_file, train_speed_kmh, realisation, wind_ms, factor", [
    (ICE3, 120, 3, 30.0, 0.90), (ICE3, 400, 5, 19.0, 1.10), (ICE3, 260, 1, 24.0, 1.06),
    (NGT, 240, 17, 22.3, 1.10), (DYTSI, 240, 18, 21.2, 0.90)] + [
    pytest.param(ICE3, v, k, u, f, marks=SLOW) for (v, k, u), f in [
        ((120, 3, 30.0), 0.96), ((120, 3, 30.0), 1.06), ((120, 3, 30.0), 1.10), ((260, 1, 24.0), 0.90),
        ((260, 1, 24.0), 0.96), ((260, 1, 24.0), 1.10), ((400, 5, 19.0), 0.90), ((400, 5, 19.0), 0.96),
        ((400, 5, 19.0), 1.06)]] + [
    pytest.param(NGT, 240, 17, 22.3, 0.90, marks=SLOW), pytest.param(DYTSI, 240, 18, 21.2, 1.10, marks=SLOW)])
def test_a_restart_from_another_wind_speed_settles_within_its_settling_time(vehicle_file, train_speed_kmh, realisation,
                                                                           wind_ms, factor):
    """A run at factor x u (0.90-1.10: the windows' largest step) started from the state of the run at u: from the
    case's ``restart_settling_s`` near the mean loads at u, plus the filter's transient, after its start to the
    filter's transient before its end, its filtered unloading equals the full run's at factor x u within 2e-6
    (largest seen 1.2e-6; the 20 ms step's own error is 1.5-3.4e-4). Three shipped vehicles whose slowest modes
    decay at 0.39, 0.28 and 0.14 1/s near their critical wind (settling 25.6, 35.7 and 71 s); started at 10 s and,
    where the run is long enough, at 30 s."""
    vehicle = load_vehicle(data_file("vehicles", vehicle_file))
    settings = CaseSettings(train_speed_ms=train_speed_kmh / 3.6, a_q_ms2=0.0, wind_side="right",
                            solver=default_scenario().solver)
    with FiveMassCase(vehicle, settings) as case:
        scenario, run_at = _turbulent(case, train_speed_kmh, realisation, vehicle)
        settling = _settling(case, vehicle, train_speed_kmh, wind_ms)
        reference = case.transient(run_at(wind_ms).history, 110.0, state_period_s=1.0)
        run = run_at(factor * wind_ms)
        full = _filtered(case.transient(run.history, run.end_time_s), scenario)
        tail = filter_tail_s(scenario.filter.cutoff_hz)
        length = math.ceil(settling + 2 * tail + 6.0)     # whole seconds: on the time grid
        for start in (s for s in (10.0, 30.0) if s + length <= 110.0):
            part = case.transient(run.history, start + length, start=_state_at(reference.states, start))
            counted = (part.time_s >= start + settling + tail) & (part.time_s <= part.time_s[-1] - tail)
            i = int(round(start / case.time_step_s))
            error = np.abs(_filtered(part, scenario) - full[i:i + len(part.time_s)])[counted]
            assert counted.sum() > 100 and error.max() < 2e-6, (start, error.max())


def test_the_settling_follows_the_slowest_loaded_mode():
    """The default coach's slowest mode decays at 0.65 1/s at rest and at 0.39 1/s under the wind at its critical
    speed (the lateral bump stops closed); ten time constants of it are the settling (25.6 s)."""
    vehicle = default_vehicle()
    loads = np.array([0.0, 4e4, -1e4, 2e4, 0.0, 0.0])
    half = 0.5 * steady_loads(vehicle.aerodynamics, 260 / 3.6, 24.0, np.pi / 2, "right", 1.225)
    with five_mass_case() as untouched:     # the same case without any rate computed: the reference
        scenario, run_at = _turbulent(untouched, 260, 1)
        run = run_at(24.0)
        static_before = untouched.static_wheel_forces(loads, loads)
        run_before = untouched.transient(run.history, 20.0).wheel_loads
    with five_mass_case() as case:
        zero = np.zeros(6)
        assert case.slowest_decay_rate(zero, zero) == pytest.approx(0.65, abs=0.005)    # before any run
        rate = case.slowest_decay_rate(half, half)
        assert rate == pytest.approx(0.39, abs=0.005)
        assert case.restart_settling_s(half, half) == pytest.approx(10.0 / rate)
        # no side effect on the static path or on a run from rest, before or after the first run
        np.testing.assert_array_equal(case.static_wheel_forces(loads, loads), static_before)
        np.testing.assert_array_equal(case.transient(run.history, 20.0).wheel_loads, run_before)
        case.slowest_decay_rate(half, half)
        np.testing.assert_array_equal(case.transient(run.history, 20.0).wheel_loads, run_before)


def test_a_restart_leaves_the_static_path_at_rest():
    """The initial values are back at the rest state after a restarted run: a static solution afterwards is the
    one before (the static path starts from the initial values)."""
    with five_mass_case() as case:
        scenario, run_at = _turbulent(case, 260, 1)
        run = run_at(24.0)
        loads = np.array([0.0, 4e4, -1e4, 2e4, 0.0, 0.0])
        before = case.static_wheel_forces(loads, loads)
        full = case.transient(run.history, 70.0, state_period_s=1.0)
        case.transient(run.history, 70.0, start=_state_at(full.states, 50.0))
        np.testing.assert_allclose(case.static_wheel_forces(loads, loads), before, rtol=1e-9)


def test_only_the_five_mass_model_restarts():
    """The contract's flag: the Exudyn base (and so the multibody car) does not restart."""
    assert ExudynCase.restarts is False and FiveMassCase.restarts is True
