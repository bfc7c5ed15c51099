"""Quasi-static model: against the five-mass model, the rigid closed form, its own equations, the CLI.

The quasi-static model keeps the first-order terms of the equilibrium (docs/quasi-static.md); the
five-mass model is Exudyn's geometrically exact equilibrium of the same bodies and elements. Their
difference is therefore of second order in the displacements, and the tolerances below say so: with
phi the largest rotation or displacement-over-lever-arm of the equilibrium, the neglected terms are of
relative order phi^2 (checked separately: the difference falls by 4 when the loads are halved).
"""
import dataclasses
import math

import numpy as np
import pytest
from scipy.optimize import brentq

import run_cwc
from assessment.search.evaluation import evaluate_point
from assessment.criterion.unloading import gear_unloading
from tests.vehicles.five_mass_fixtures import (default_scenario, default_vehicle, five_mass_case, scaled_stiffness,
                                              with_mechanics, without_bump_stops)
from vehicles.contract import CaseSettings, SimulationError
from vehicles.quasi_static.case import (CAR_ROLL, CAR_Y, N_DOF, NoTransientPathError, QuasiStaticCase,
                                   quasi_static_model)
from wind.loads import steady_loads
from wind.records import FieldError

G = 9.81
SEARCH_TOLERANCE_MS = default_scenario().search.wind_speed_tolerance_ms


@pytest.fixture(scope="module")
def vehicle():
    return default_vehicle()


def lateral_only(vehicle):
    """The vehicle with the longitudinal effects of the loads switched off: no drag, no aerodynamic pitch
    and yaw moments (c_fx = c_my = c_mz = 0), so the two half cars carry equal loads."""
    zero = tuple(0.0 for _ in vehicle.aerodynamics.c_fx)
    aero = dataclasses.replace(vehicle.aerodynamics, c_fx=zero, c_my=zero, c_mz=zero)
    return dataclasses.replace(vehicle, aerodynamics=aero)


def qs_case(vehicle, a_q=0.0, side="right", v_ms=300 / 3.6):
    return QuasiStaticCase(vehicle, CaseSettings(train_speed_ms=v_ms, a_q_ms2=a_q, wind_side=side))


def smallness(mech, q):
    """phi: the largest rotation, or lateral displacement over the height of the car body's centre of
    gravity, of an equilibrium (the order of the neglected geometric terms is phi^2)."""
    rotations = np.abs(q[[CAR_ROLL, 3, 4, 7, 10]]).max()
    lateral = np.abs(q[[CAR_Y, 5, 8]]).max() / mech.car_body.height_cog
    return max(rotations, lateral)


def test_static_wheel_loads_equal_the_five_mass_models(vehicle):
    case = qs_case(vehicle)
    with five_mass_case() as fm:
        np.testing.assert_allclose(case.static_wheel_loads, fm.static_wheel_loads, rtol=1e-9)
    # no wind, a_q = 0: the design position is the equilibrium and the wheel loads are Q0
    np.testing.assert_allclose(case.static_wheel_forces(np.zeros(6), np.zeros(6)), case.static_wheel_loads,
                               rtol=1e-12)


@pytest.mark.validation
def test_linear_part_equals_the_five_mass_model_with_gravity(vehicle):
    """Without bump stops, the odd part (F(+L) - F(-L))/2 of the five-mass equilibrium is its linearisation
    about the design position under gravity (stiffness minus the weight terms) up to third order; the
    quasi-static model is that linearisation. All six load components, unequal half cars, so pitch, yaw,
    drag and lift terms are exercised. Tolerance: phi^2 (third-order terms relative to the first-order
    response) plus the static Newton tolerance 1e-10 of the five-mass solver."""
    mech = without_bump_stops(vehicle.mechanics)
    front = np.array([-300.0, 3000.0, 1000.0, -4500.0, 800.0, 400.0])
    rear = np.array([-200.0, 2300.0, 700.0, -3700.0, -500.0, 250.0])
    case = qs_case(with_mechanics(vehicle, mech), a_q=0.0)
    odd_qs = 0.5 * (case.static_wheel_forces(front, rear) - case.static_wheel_forces(-front, -rear))
    phi = smallness(mech, case.last_state.q)
    with five_mass_case(mech) as fm:
        odd_fm = 0.5 * (fm.static_wheel_forces(front, rear) - fm.static_wheel_forces(-front, -rear))
    assert 1e-4 < phi < 0.02          # small, but the weight terms matter (they are ~10 % of the response)
    np.testing.assert_allclose(odd_qs, odd_fm, rtol=0, atol=(phi ** 2 + 1e-9) * np.abs(odd_fm).max())


@pytest.mark.validation
def test_the_difference_to_the_five_mass_model_is_of_second_order(vehicle):
    """Halving the loads quarters the difference (no bump stops, which would change the segments)."""
    mech = without_bump_stops(vehicle.mechanics)
    loads = steady_loads(lateral_only(vehicle).aerodynamics, 300 / 3.6, 16.0, math.pi / 2) / 2
    case = qs_case(with_mechanics(vehicle, mech))
    with five_mass_case(mech) as fm:
        diff = [np.abs(fm.static_wheel_forces(s * loads, s * loads)
                       - case.static_wheel_forces(s * loads, s * loads)).max() for s in (1.0, 0.5)]
    # ratio 4 up to the third-order terms, relative phi ~ 0.06 here
    assert diff[0] / diff[1] == pytest.approx(4.0, rel=0.1)


CASES = [(160.0, 0.0), (300.0, 0.0), (400.0, 0.0), (200.0, 0.5), (300.0, 1.0), (400.0, 1.0)]


@pytest.mark.validation
@pytest.mark.parametrize("side", ["right", "left"])
def test_equals_the_five_mass_model_without_longitudinal_effects(vehicle, side):
    """Wheel loads of both models under steady wind with drag, pitch and yaw moments switched off, with
    the bump stops (they engage at these wind speeds): equal to phi^2 of Q0 (the neglected terms are
    the weight times a product of two small displacements)."""
    lat = lateral_only(vehicle)
    worst = 0.0
    for speed_kmh, a_q in CASES:
        case = qs_case(lat, a_q, side, speed_kmh / 3.6)
        with five_mass_case(None, a_q, side, train_speed_ms=speed_kmh / 3.6) as fm:
            for u in (15.0, 25.0, 32.0):
                half = steady_loads(lat.aerodynamics, speed_kmh / 3.6, u, math.pi / 2, side) / 2
                q_fm = fm.static_wheel_forces(half, half)
                q_qs = case.static_wheel_forces(half, half)
                phi = smallness(lat.mechanics, case.last_state.q)
                error = np.abs(q_qs - q_fm).max() / fm.static_wheel_loads.max()
                assert error <= phi ** 2, (speed_kmh, a_q, u, error, phi)
                worst = max(worst, error)
    assert worst > 1e-5   # the comparison is not vacuous: the geometric terms do differ


@pytest.mark.validation
@pytest.mark.parametrize("speed_kmh, a_q", CASES)
def test_critical_wind_speed_equals_the_five_mass_models(vehicle, speed_kmh, a_q):
    """u_cr of both models (longitudinal effects off): |u_qs - u_fm| <= 2 x the search tolerance (each
    search stops within it) + u phi^2 (the second-order model difference, in dQ/Q0, times u over the
    relative slope of dQ/Q0(u) ~ 2/u, taken as 1 for a bound)."""
    lat = lateral_only(vehicle)
    scenario = dataclasses.replace(default_scenario(), model="quasi_static")
    qs = evaluate_point(lat, scenario, speed_kmh, a_q)
    fm = evaluate_point(lat, dataclasses.replace(scenario, model="five_mass"), speed_kmh, a_q)
    assert qs.status == fm.status == "ok"
    case = qs_case(lat, a_q, "right", speed_kmh / 3.6)
    half = steady_loads(lat.aerodynamics, speed_kmh / 3.6, qs.critical_wind_speed_ms, math.pi / 2) / 2
    case.static_wheel_forces(half, half)
    phi = smallness(lat.mechanics, case.last_state.q)
    bound = 2 * SEARCH_TOLERANCE_MS + qs.critical_wind_speed_ms * phi ** 2
    assert abs(qs.critical_wind_speed_ms - fm.critical_wind_speed_ms) <= bound


@pytest.mark.validation
@pytest.mark.parametrize("speed_kmh, a_q", [(200.0, 0.0), (300.0, 0.5), (400.0, 1.0)])
def test_critical_wind_speed_with_every_load_component(vehicle, speed_kmh, a_q):
    """The default coach with drag, pitch and yaw moments on (the load sharing between the running gears by
    pitch and yaw enters; the same running gear is critical); the same bound. The drag's first-order
    roll-yaw term changes u_cr by only 0.005-0.013 m/s, below what this comparison resolves: its linear
    counterpart is checked by the odd-part test above."""
    scenario = dataclasses.replace(default_scenario(), model="quasi_static")
    qs = evaluate_point(vehicle, scenario, speed_kmh, a_q)
    fm = evaluate_point(vehicle, dataclasses.replace(scenario, model="five_mass"), speed_kmh, a_q)
    assert qs.status == fm.status == "ok" and qs.critical_running_gear == fm.critical_running_gear
    case = qs_case(vehicle, a_q, "right", speed_kmh / 3.6)
    half = steady_loads(vehicle.aerodynamics, speed_kmh / 3.6, qs.critical_wind_speed_ms, math.pi / 2) / 2
    case.static_wheel_forces(half, half)
    assert abs(half[0]) > 100.0                     # the drag is really on
    phi = smallness(vehicle.mechanics, case.last_state.q)
    bound = 2 * SEARCH_TOLERANCE_MS + qs.critical_wind_speed_ms * phi ** 2
    assert abs(qs.critical_wind_speed_ms - fm.critical_wind_speed_ms) <= bound


def rigid_critical_wind_speed(vehicle, speed_kmh, a_q, limit=0.9):
    """u_cr of the rigid vehicle, closed form: the windward wheels carry limit-unloaded loads when the
    overturning moment about the lee rail, M_x + (b/2) F_z + a_q sum(m h), reaches limit m g b/2
    (longitudinal effects off: both running gears alike)."""
    m = vehicle.mechanics
    b = m.contact_distance
    sum_mh = (m.car_body.mass * m.car_body.height_cog + 2 * m.bogie.mass * m.bogie.height_cog
              + 2 * m.wheelset.mass * m.wheelset.height_cog)
    restoring = m.total_mass * G * b / 2

    def excess(u):
        loads = steady_loads(vehicle.aerodynamics, speed_kmh / 3.6, u, math.pi / 2)   # wind from the right
        return -loads[3] + 0.5 * b * loads[2] + a_q * sum_mh - limit * restoring

    return brentq(excess, 1.0, 80.0, xtol=1e-9)


@pytest.mark.validation
@pytest.mark.parametrize("speed_kmh, a_q", [(160.0, 0.0), (300.0, 0.5), (400.0, 1.0)])
def test_both_models_reach_the_rigid_closed_form_when_every_stiffness_is_large(vehicle, speed_kmh, a_q):
    """Every stiffness x 1e4 (no bump stops): the flexible-vehicle effect (~0.2-2 % of u_cr with the
    real stiffness) falls to ~1e-6, so both u_cr equal the rigid closed form within the search
    tolerance (plus 1e-4 of u_cr for what is left of the flexibility)."""
    stiff = with_mechanics(lateral_only(vehicle), scaled_stiffness(vehicle.mechanics, 1e4))
    expected = rigid_critical_wind_speed(stiff, speed_kmh, a_q)
    for model in ("quasi_static", "five_mass"):
        point = evaluate_point(stiff, dataclasses.replace(default_scenario(), model=model), speed_kmh, a_q)
        assert point.status == "ok"
        assert point.critical_wind_speed_ms == pytest.approx(expected, abs=SEARCH_TOLERANCE_MS + 1e-4 * expected)
    # and the flexible vehicle is really different (the comparison above is not trivially met)
    flexible = evaluate_point(lateral_only(vehicle), dataclasses.replace(default_scenario(), model="quasi_static"),
                              speed_kmh, a_q)
    assert abs(flexible.critical_wind_speed_ms - expected) > 10 * SEARCH_TOLERANCE_MS


def test_the_equilibrium_solves_the_piecewise_linear_equations(vehicle):
    """At a point deep in the bump stops, the returned state satisfies the model's own equations to
    round-off, and every stop force is the stop's characteristic (vehicles.characteristics) at its
    deflection."""
    from vehicles.characteristics import bump_stop_force
    model = quasi_static_model(vehicle.mechanics, G)
    loads = steady_loads(vehicle.aerodynamics, 250 / 3.6, 36.0, math.pi / 2)
    state = model.solve(loads, 0.6)
    assert np.abs(state.stop_forces).max() > 1e4          # the stops carry load
    deflection = model.stops.rows @ state.q
    records = []
    for name in model.stop_names:
        stage = vehicle.mechanics.primary if "_primary_" in name else vehicle.mechanics.secondary
        records.append(stage.lateral_bump_stop if name.endswith("_lateral") else stage.vertical_bump_stop)
    np.testing.assert_allclose(state.stop_forces, [bump_stop_force(d, s) for d, s in zip(deflection, records)],
                               rtol=1e-12, atol=1e-6)
    matrix = model.base_matrix.copy()
    matrix[CAR_ROLL, CAR_ROLL] -= model.aero_arm * loads[2]
    matrix[4, CAR_ROLL] += model.drag_arm * loads[0]
    residual = model.load_map @ loads + 0.6 * model.lateral_mass - matrix @ state.q \
        - model.stops.rows.T @ state.stop_forces
    assert np.abs(residual).max() < 1e-9 * np.abs(model.load_map @ loads).max()
    # the same equilibrium, to the last bit, from other starts (the result is the solve of its own pattern,
    # so results never depend on which points a worker computed before)
    for start in (np.full(N_DOF, 0.01), np.zeros(N_DOF), -state.q):
        again = model.solve(loads, 0.6, start=start)
        assert again.q.tobytes() == state.q.tobytes() and again.wheel_forces.tobytes() == state.wheel_forces.tobytes()


def test_wheel_forces_carry_the_weight_and_the_lift(vehicle):
    model = quasi_static_model(vehicle.mechanics, G)
    loads = steady_loads(vehicle.aerodynamics, 300 / 3.6, 30.0, math.pi / 2)
    state = model.solve(loads, 0.5)
    assert state.wheel_forces.sum() == pytest.approx(vehicle.mechanics.total_mass * G - loads[2], rel=1e-12)


def test_wind_from_the_left_mirrors_wind_from_the_right(vehicle):
    got = {}
    for side in ("right", "left"):
        half = steady_loads(vehicle.aerodynamics, 300 / 3.6, 30.0, math.pi / 2, side) / 2
        case = qs_case(vehicle, 0.7, side)
        got[side] = gear_unloading(case.static_wheel_forces(half, half), case.static_wheel_loads)
    np.testing.assert_allclose(got["left"], got["right"], rtol=1e-12)
    assert got["right"].max() > 0.3


def test_an_unstable_vehicle_is_a_simulation_failure(vehicle):
    """A car body on a secondary suspension with about 1000x less roll stiffness (its springs 0.03x as far
    apart), without anti-roll bar, falls over under its own weight (the weight terms exceed the roll stiffness):
    the linear equations would still have a solution, the unstable equilibrium, so the model refuses with a
    SimulationError (a failed point). (A 1000x softer vertical spring would do too, but such a vehicle, sagging
    by metres, is refused as input already: tests/test_refusals.py.)"""
    mech = without_bump_stops(vehicle.mechanics)
    soft = dataclasses.replace(mech, anti_roll_bar=dataclasses.replace(mech.anti_roll_bar, torsional_stiffness=0.0),
                               secondary=dataclasses.replace(mech.secondary, lateral_semi_spacing=0.03
                                                             * mech.secondary.lateral_semi_spacing))
    case = qs_case(with_mechanics(vehicle, soft))
    assert case.model.stability_margin < 0
    with pytest.raises(SimulationError, match="no stable"):
        case.static_wheel_forces(np.zeros(6), np.zeros(6))
    assert quasi_static_model(vehicle.mechanics, G).stability_margin > 0


def test_transient_runs_are_refused(vehicle):
    case = qs_case(vehicle)
    with pytest.raises(NoTransientPathError):
        case.transient(None, 10.0)
    assert issubclass(NoTransientPathError, SimulationError)
    scenario = default_scenario()
    with pytest.raises(FieldError, match="no transient runs"):
        dataclasses.replace(scenario, model="quasi_static",
                            solver=dataclasses.replace(scenario.solver, method="transient"))


def test_the_command_line_computes_the_quasi_static_curve(tmp_path, vehicle):
    out = tmp_path / "qs"
    assert run_cwc.main(["--model", "quasi_static", "--speeds-kmh", "160,320", "--aq", "0,1", "--no-plot",
                         "--quiet", "--out", str(out)]) == 0
    rows = (out / "cwc.csv").read_text().splitlines()
    assert len(rows) == 1 + 4
    header = rows[0].split(",")
    first = dict(zip(header, rows[1].split(",")))
    expected = evaluate_point(vehicle, dataclasses.replace(default_scenario(), model="quasi_static"), 160.0, 0.0)
    assert float(first["critical_wind_speed_ms"]) == pytest.approx(expected.critical_wind_speed_ms, abs=1e-3)
    assert first["status"] == "ok"
    code = run_cwc.main(["--model", "quasi_static", "--method", "transient", "--no-plot", "--quiet",
                         "--out", str(tmp_path / "bad")])
    assert code == 2
