"""Transient runs of the multibody car: start, symmetry, lift-off, the result's contents, implementation twins.

References: the static equilibrium (seed Fig. 17: the wheel loads start at the static ones), mirror
symmetry of the car, the 2 Hz filter of the assessment (lift-off), the Python twins of the symbolic
bump stops and of the compiled contact element (they compute the same formulas).
"""
import dataclasses

import numpy as np
import pytest

from assessment.search.evaluation import PointModel
from assessment.criterion.filtering import FilterSettings, filtered_maximum
from assessment.settings.resources import default_scenario_file
from assessment.settings.scenario import Scenario
from assessment.criterion.unloading import gear_unloading
from tests.vehicles.multibody import helpers as H
from vehicles.multibody import build as car
from vehicles.multibody.sampling import LIFT_FRACTION, LIFT_HOLD_S
from vehicles.wheel_rail import fast
from wind.records import load_record


@pytest.fixture(scope="module")
def ice3():
    return H.vehicle("ice3")


def test_wheel_loads_start_at_the_static_equilibrium_under_a_q(ice3):
    """The run starts from the static equilibrium under gravity and a_q (the ramp of eq. 10 is 0 at t = 0),
    so its first wheel loads are those of a static solution, computed here separately (seed Fig. 17)."""
    c = H.case(ice3, a_q_ms2=0.5)
    try:
        car.set_car_loads(c.mbs, c.handles, np.zeros(6), np.zeros(6))
        c.solve_static(c.static_settings, update_initial_values=False)
        static = c._current_wheel_forces()
        res = c.transient(H.steady_wind(ice3, c, 25.0, 1.0), 1.0)
    finally:
        c.close()
    first = res.wheel_forces[0]
    np.testing.assert_allclose(first, static, rtol=1e-9)                       # (windward, lee) = (right, left)
    assert res.time_s[0] == 0.0 and res.time_s[-1] == pytest.approx(1.0)
    # a_q moves load to the lee side: the start differs from Q0 (a_q = 0) by more than solver noise
    assert res.wheel_loads[0][:, 1].sum() - res.static_wheel_loads[:, 1].sum() > 1e3


def test_result_contents(ice3):
    """Shapes and orders of the contract, the channels, and the seed Fig. 18 contact state."""
    c = H.case(ice3)
    try:
        res = c.transient(H.steady_wind(ice3, c, 28.0, 3.0), 3.0)
        cfg = c.contact_configuration(3.0)
        n_ws = c.handles.n_wheelsets
        table = c.table
        disp_y = c._sampler.states(-1)[:, 1]              # the element's own kinematics at the last sample
    finally:
        c.close()
    n = res.time_s.size
    assert res.wheel_loads.shape == (n, 2, 2) and res.wheel_forces.shape == (n, n_ws, 2)
    np.testing.assert_allclose(res.wheel_loads, res.wheel_forces.reshape(n, 2, n_ws // 2, 2).sum(axis=2), rtol=1e-12)
    np.testing.assert_allclose(np.diff(res.time_s), ice3.vehicle.multibody.output_sample_period_s, rtol=1e-9)
    for name in ("car_body_lateral_to_lee_m", "car_body_roll_to_lee_rad", "windward_lifted"):
        assert res.channels[name].shape == (n,)
    for k in range(1, n_ws + 1):
        for name in ("lateral_to_lee_m", "lateral_on_track_to_lee_m", "contact_angle_lee_rad",
                     "contact_angle_windward_rad"):
            assert res.channels[f"wheelset{k}_{name}"].shape == (n,)
    assert res.channels["car_body_lateral_to_lee_m"][-1] > 0.05          # the wind pushes the car to the lee side
    on_track = [res.channels[f"wheelset{k}_lateral_on_track_to_lee_m"][-1] for k in range(1, n_ws + 1)]
    np.testing.assert_allclose(on_track, disp_y, rtol=0, atol=1e-12)   # numpy channel = the element's input
    assert len(cfg) == 2 * n_ws and [w.side for w in cfg[:2]] == ["windward", "lee"]
    for w in cfg:
        assert w.normal_force > 0 and w.vertical_force > 0
        k = w.wheelset + 1
        channel = res.channels[f"wheelset{k}_contact_angle_{w.side}_rad"]
        assert w.law_contact_angle == pytest.approx(channel[-1], abs=1e-12)
        assert abs(w.contact_angle - w.law_contact_angle) < 5e-3          # table vs direct geometry (docs/contact.md)
        assert w.vertical_force == pytest.approx(res.wheel_forces[-1][w.wheelset][0 if w.side == "windward" else 1])
        assert -0.07 <= w.point_wheel[0] <= 0.06                           # on the S1002 profile (inner face -70 mm)
        assert abs(abs(w.point_track[0]) - 0.75) < 0.05                   # near the tread datum
    assert table.nominal_radius == pytest.approx(0.46)


def test_wind_from_the_left_mirrors_wind_from_the_right(ice3):
    """The car is mirror-symmetric: the (windward, lee) wheel loads do not depend on the wind side. Tolerance
    1e-7 of Q0: the mirrored contact law and suspension are the same formulas with the signs turned."""
    out = []
    for side in ("right", "left"):
        c = H.case(ice3, wind_side=side, a_q_ms2=0.3)
        try:
            from wind.histories import steady_history, time_grid
            t = time_grid(6.0, c.time_step_s)
            hist = steady_history(ice3.aerodynamics, 300 / 3.6, 27.0, np.pi / 2, t, 2.0, side)
            out.append(c.transient(hist, 6.0))
        finally:
            c.close()
    q0 = out[0].static_wheel_loads.max()
    np.testing.assert_allclose(out[0].wheel_forces, out[1].wheel_forces, rtol=0, atol=1e-7 * q0)
    lateral = [r.channels["car_body_lateral_to_lee_m"] for r in out]
    np.testing.assert_allclose(lateral[0], lateral[1], atol=1e-9)


def test_an_overturning_run_ends_at_lift_off_with_the_criterion_exceeded():
    """Beyond its critical wind the car tips over: no equilibrium exists and the solver would diverge. The run
    ends once a running gear's windward wheels have stayed lifted (Q < 1 % of Q0) for 0.5 s; its 2 Hz
    filtered unloading (the assessment's default filter) then exceeds the 0.9 criterion, so a search reads
    the point as above the limit rather than failed."""
    v = H.vehicle("ngt")
    c = H.case(v, a_q_ms2=1.0)
    try:
        res = c.transient(H.steady_wind(v, c, 22.0, 30.0), 30.0)
    finally:
        c.close()
    assert res.time_s[-1] < 15.0                                   # stopped early
    lifted = res.channels["windward_lifted"]
    hold = int(round(LIFT_HOLD_S / (res.time_s[1] - res.time_s[0])))
    assert lifted[-hold:].all()
    u = gear_unloading(res.wheel_loads, res.static_wheel_loads)
    assert u[-1].max() > 1 - LIFT_FRACTION
    peak = max(filtered_maximum(res.time_s, u[:, g], FilterSettings()).value for g in range(2))
    assert peak > 0.9


def test_python_and_symbolic_bump_stops_agree(ice3):
    """The bump stops in contact (car body 0.13 m to the lee side): both twins compute one formula."""
    out = []
    for symbolic in (True, False):
        c = H.case(ice3, symbolic=symbolic)
        try:
            out.append(c.transient(H.steady_wind(ice3, c, 28.0, 6.0), 6.0))
        finally:
            c.close()
    assert out[0].channels["car_body_lateral_to_lee_m"].max() > 0.1            # beyond the 40 mm gap
    np.testing.assert_allclose(out[0].wheel_forces, out[1].wheel_forces, rtol=1e-10)


@pytest.mark.skipif(not fast.compiled_available(), reason="compiled contact law not built")
def test_compiled_and_python_contact_elements_agree():
    """The same car with the compiled vehicle contact element and with its Python twin (contact-twin: same
    formulas and order of operations); the IRW car, strong wind, flange-root contact. Tolerance 1e-9 of Q0:
    round-off through 300 steps (the twins agree bit for bit per evaluation in the contact tests)."""
    v = H.vehicle("ngt")
    out = []
    for backend in ("compiled", "python"):
        c = H.case(v, backend=backend)
        try:
            out.append(c.transient(H.steady_wind(v, c, 22.0, 3.0), 3.0))
        finally:
            c.close()
    assert max(out[0].channels[f"wheelset{k}_contact_angle_lee_rad"].max() for k in range(1, 5)) > 0.2
    q0 = out[0].static_wheel_loads.max()
    np.testing.assert_allclose(out[0].wheel_forces, out[1].wheel_forces, rtol=0, atol=1e-9 * q0)


@pytest.mark.slow
@pytest.mark.parametrize("name", ["ice3", "ngt"])
def test_no_drift_without_wind_over_110_s(name):
    """Started at its static equilibrium, the car stays there: lateral car-body displacement below 0.1 mm and
    wheel loads within 1e-5 of Q0 over the seed's 110 s (a start that is not an equilibrium of the running
    car, e.g. a spin or preload inconsistency, would move it)."""
    v = H.vehicle(name)
    c = H.case(v)
    try:
        res = c.transient(H.ramped(np.zeros(6), 110.0, c.time_step_s), 110.0)
    finally:
        c.close()
    assert np.abs(res.channels["car_body_lateral_to_lee_m"]).max() < 1e-4
    q0 = res.static_wheel_loads
    assert np.abs(res.wheel_loads - q0).max() < 1e-5 * q0.max()


def test_a_gust_that_tips_the_car_over_ends_the_run_as_overturned():
    """A Chinese-hat gust well above the critical wind tips the car over faster than the 0.5 s lift-off hold:
    the solver finds no equilibrium while the windward wheels are lifted. That is the same end as the hold
    (an overturning car), not a failed point: the run is returned up to there, marked ``overturned``, and the
    gust model reads it as above the criterion, with dQ/Q0 limited to 1 (the diverging last samples of the
    tipping car must not enter the filtered maximum or the search's next step)."""
    v = H.vehicle("ice3")
    base = load_record(Scenario, default_scenario_file())
    scenario = dataclasses.replace(base, wind_model="chinese_hat", model="multibody",
                                   solver=dataclasses.replace(base.solver, method="transient"))
    c = H.case(v, train_speed_kmh=200.0)
    try:
        model = PointModel(c, v, scenario, 200 / 3.6)
        # the gust's runs, one per gust position; centred on the rear running gear the gust tips the car
        # over within 0.2 s of the lift-off (the run centred on the front gear reaches the hold: slower)
        run = model.wind.runs(model.ctx, 30.0)[1]
        res = c.transient(run.history, run.end_time_s)
        values = model.wind.unloading(model.ctx, [res])
    finally:
        c.close()
    lifted = res.channels["windward_lifted"]
    assert res.overturned and res.time_s[-1] < run.end_time_s - 5.0
    assert lifted[-1] == 1.0 and lifted.sum() * (res.time_s[1] - res.time_s[0]) < LIFT_HOLD_S   # ended by the solver
    assert 1 - LIFT_FRACTION <= values.max() <= 1.0                 # limited to 1: no filter overshoot
    assert np.all(np.isfinite(values))
