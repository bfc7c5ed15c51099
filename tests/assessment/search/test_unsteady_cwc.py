"""Unsteady wind models on the five-mass model: limits that must reproduce the steady result."""
import dataclasses

import pytest

from assessment.search.evaluation import evaluate_point
from tests.vehicles.five_mass_fixtures import default_scenario, default_vehicle
from vehicles.registry import ESTIMATE_MODEL


@pytest.fixture(scope="module")
def inputs():
    scenario = default_scenario()
    return default_vehicle(), scenario, evaluate_point(default_vehicle(), scenario, 300.0, 0.5)


def _transient(scenario, **changes):
    search = dataclasses.replace(scenario.search, bracket_from_static_estimate=False)
    return dataclasses.replace(scenario, solver=dataclasses.replace(scenario.solver, method="transient"),
                               search=search, **changes)


@pytest.mark.validation
def test_turbulence_of_zero_intensity_reproduces_the_steady_critical_wind_speed(inputs):
    vehicle, scenario, steady = inputs
    calm = _transient(scenario, wind_model="stochastic",
                      turbulence=dataclasses.replace(scenario.turbulence, turbulence_intensity=0.0))
    point = evaluate_point(vehicle, calm, 300.0, 0.5, realisation=3)
    assert point.status == "ok"
    # both searches stop within 0.01 m/s of their roots (search tolerance); the runs themselves agree to 1e-5
    assert point.critical_wind_speed_ms == pytest.approx(steady.critical_wind_speed_ms, abs=0.02)


@pytest.mark.validation
def test_a_very_long_gust_gives_the_steady_result_at_its_peak_speed(inputs):
    vehicle, scenario, steady = inputs
    flat_gust = dataclasses.replace(scenario.gust, characteristic_frequency_hz=1e-7, reported_speed="peak")
    point = evaluate_point(vehicle, _transient(scenario, wind_model="chinese_hat", gust=flat_gust), 300.0, 0.5)
    assert point.status == "ok"
    assert point.critical_wind_speed_ms == pytest.approx(steady.critical_wind_speed_ms, abs=0.02)


def test_gust_and_turbulence_lower_the_critical_wind_speed_of_a_realistic_case(inputs):
    vehicle, scenario, steady = inputs
    gust = evaluate_point(vehicle, _transient(scenario, wind_model="chinese_hat",
                                              gust=dataclasses.replace(scenario.gust, reported_speed="mean")),
                          300.0, 0.5)
    assert gust.status == "ok"
    # the mean wind at which the gust peak unloads the vehicle lies well below the steady value
    assert gust.critical_wind_speed_ms < 0.8 * steady.critical_wind_speed_ms


@pytest.mark.validation
def test_the_quasi_static_start_finds_the_root_of_the_bracketed_search_in_fewer_runs(inputs):
    vehicle, scenario, _ = inputs
    stochastic = dataclasses.replace(scenario, wind_model="stochastic",
                                     solver=dataclasses.replace(scenario.solver, method="transient"))
    points = [evaluate_point(vehicle, dataclasses.replace(stochastic, search=dataclasses.replace(
        stochastic.search, quasi_static_guess=flag)), 400.0, 0.0, realisation=0) for flag in (True, False)]
    assert all(p.status == "ok" for p in points)
    # each search stops within its tolerance (0.01 m/s) of the same root
    assert points[0].critical_wind_speed_ms == pytest.approx(points[1].critical_wind_speed_ms, abs=0.02)
    assert points[0].evaluations <= 4 < points[1].evaluations


@pytest.mark.validation
@pytest.mark.parametrize("speed_kmh, realisation, overshoot", [(140.0, 2, False), (400.0, 1, False),
                                                                (240.0, 2, True), (400.0, 0, True)])
def test_a_secant_root_accepted_without_a_run_is_confirmed_by_the_run(inputs, speed_kmh, realisation,
                                                                     overshoot):
    """A stochastic search that ends on the secant root of its last two runs (no confirming run):
    running the model there shows the root within the wind-speed tolerance (0.01 m/s): the next secant
    correction, -f(u*)/slope with the slope of the last two runs, is below it, and |dQ/Q0 - 0.9| within
    the unloading tolerance. Without the acceptance the same search runs once more and stops within
    the tolerance of the same root. In the ``overshoot`` searches the second run lies further from the
    limit than the unloading tolerance (the tolerances hold for the root, not for the runs)."""
    import numpy as np

    from assessment.search.evaluation import PointModel, open_point_case
    from wind.units import kmh_to_ms
    vehicle, scenario, _ = inputs
    stochastic = dataclasses.replace(scenario, wind_model="stochastic",
                                     solver=dataclasses.replace(scenario.solver, method="transient"))
    point = evaluate_point(vehicle, stochastic, speed_kmh, 0.0, realisation=realisation)
    assert point.status == "ok" and point.evaluations == 2 and "secant root" in point.reason
    u_star = point.critical_wind_speed_ms
    u_a, u_b = (float(x) for x in point.reason.split("runs at ")[1].split(" m/s")[0].split(" and "))
    search = stochastic.search
    with open_point_case(vehicle, stochastic, kmh_to_ms(speed_kmh), 0.0) as case:
        model = PointModel(case, vehicle, stochastic, kmh_to_ms(speed_kmh), realisation)
        f_star, f_a, f_b = (float(np.max(model(u))) - search.unloading_limit for u in (u_star, u_a, u_b))
    slope = (f_b - f_a) / (u_b - u_a)
    assert (min(abs(f_a), abs(f_b)) > search.unloading_tolerance) == overshoot
    assert abs(f_star / slope) < search.wind_speed_tolerance_ms
    assert abs(f_star) <= search.unloading_tolerance
    confirmed = evaluate_point(vehicle, dataclasses.replace(stochastic, search=dataclasses.replace(
        search, accept_secant_root=False)), speed_kmh, 0.0, realisation=realisation)
    assert confirmed.evaluations == 3 and confirmed.reason == ""
    assert confirmed.critical_wind_speed_ms == pytest.approx(u_star, abs=search.wind_speed_tolerance_ms)


@pytest.mark.validation
def test_the_power_law_secant_of_the_quasi_static_guess_finds_the_bracketed_root(inputs):
    """The quasi-static guess's root of S(u) = limit by secant steps on log S over log u, against the
    bracketed Brent search of the same S (the second path), at 140, 200, 260 and 400 km/h: both stop within
    the guess tolerance (0.02 m/s) of the root, so they agree to twice that; their slopes are two secants of
    the same smooth S across at most 1 % of u, so they agree to the curvature's share of it (5 %). The
    secant needs fewer evaluations of S in all (not at every point: a lucky bracket can tie)."""
    from assessment.search import evaluation
    from wind.units import kmh_to_ms
    vehicle, scenario, _ = inputs
    stochastic = dataclasses.replace(scenario, wind_model="stochastic",
                                     solver=dataclasses.replace(scenario.solver, method="transient"))
    counts = {"secant": 0, "bracketed": 0}
    # at 200 km/h, realisation 6, the first step's S lies within the tolerance of the limit: the slope must
    # still carry a measured exponent (1.4 there), not the assumed 2
    for speed_kmh, realisation in ((140.0, 0), (200.0, 6), (260.0, 0), (400.0, 1)):
        v = kmh_to_ms(speed_kmh)
        with evaluation.open_point_case(vehicle, stochastic, v, 0.0) as case:
            ctx = evaluation.PointModel(case, vehicle, stochastic, v, realisation).ctx
        with evaluation.open_point_case(vehicle, stochastic, v, 0.0, model=ESTIMATE_MODEL) as other:
            ctx = dataclasses.replace(ctx, gear_positions_m=other.running_gear_positions_m)
            guess = evaluation.QuasiStaticGuess(other, ctx, vehicle.mechanics.contact_distance)
            unloading = guess.unloading
            found = {}
            for path, method in (("secant", guess._power_law_root), ("bracketed", guess._bracketed_guess)):
                calls = []
                def counted(u, calls=calls, unloading=unloading):
                    calls.append(u)
                    return unloading(u)
                guess.unloading = counted
                found[path] = method(stochastic.search)
                counts[path] += len(calls)
        assert found["secant"] is not None
        assert found["secant"][0] == pytest.approx(found["bracketed"][0], abs=2 * evaluation.QS_TOLERANCE_MS)
        assert found["secant"][1] == pytest.approx(found["bracketed"][1], rel=0.05)
    assert counts["secant"] < counts["bracketed"]


@pytest.mark.parametrize("root_ms, found", [(100.0, False), (79.0, True)])
def test_the_power_law_secant_reports_no_root_above_the_largest_wind_speed(monkeypatch, root_ms, found):
    """S = 0.9 (u / root)^2 with the largest wind speed 80 m/s: the secant is held at 80 m/s and S stays
    below the limit there when the root is 100 m/s (no root, None: the bracketed search then says so);
    a root at 79 m/s is found, with the slope 2 S / u."""
    import types

    from assessment.search import evaluation
    from assessment.search.roots import SearchResult

    class Wind:
        def bracket(self, scenario, u):
            return (40.0, 50.0)
    monkeypatch.setattr(evaluation, "critical_wind_speed", lambda *a, **k: SearchResult(40.0, 0.9, "ok", "", 1))
    monkeypatch.setattr(evaluation, "wind_model", lambda name: Wind())
    search = types.SimpleNamespace(unloading_limit=0.9, max_wind_speed_ms=80.0, initial_bracket_ms=(20.0, 30.0),
                                   max_evaluations=60)
    guess = evaluation.QuasiStaticGuess.__new__(evaluation.QuasiStaticGuess)
    guess.case = None
    guess.ctx = types.SimpleNamespace(scenario=types.SimpleNamespace(wind_model="stochastic", search=search))
    guess.unloading = lambda u: 0.9 * (u / root_ms) ** 2
    result = guess._power_law_root(search)
    if not found:
        assert result is None
    else:
        assert result[0] == pytest.approx(root_ms, abs=evaluation.QS_TOLERANCE_MS)
        assert result[1] == pytest.approx(2 * 0.9 / root_ms, rel=1e-3)
