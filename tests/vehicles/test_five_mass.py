"""Five-mass model: structure, static loads, rigid and linear limits, symmetry, bump stops."""
import dataclasses

import numpy as np
import pytest

from tests.vehicles.five_mass_fixtures import (default_scenario, default_vehicle, five_mass_case, scaled_stiffness,
                                              unloading_under, without_bump_stops)
from vehicles.characteristics import bump_stop_force
from wind.loads import steady_loads

G = 9.81


@pytest.fixture(scope="module")
def vehicle():
    return default_vehicle()


@pytest.fixture(scope="module")
def solver():
    return default_scenario().solver


@pytest.mark.parametrize("reaction_height", [None, 1.05])
def test_eleven_degrees_of_freedom_and_stiff_bogie_supports(vehicle, solver, reaction_height, monkeypatch):
    """The check path (wheelset bodies, bogies held by constraints) has exactly the 11 DOF of the five-mass
    model. The default holds each bogie's x, pitch and yaw by support springs instead: 17 DOF, whose 11
    lowest eigenfrequencies are the check path's and whose 6 support modes lie near
    BOGIE_SUPPORT_FREQUENCY_HZ (x exactly at it; pitch and yaw split by the supports' offset from the
    bogie's centre of gravity), above every mode of the vehicle.

    The vehicle's modes shift only through the supports' compliance: the shift must fall with their
    stiffness (at twice the frequency to at most a third), and at the default stay below 1e-4 (observed
    2e-6; a modal test of a vehicle resolves about 1e-2)."""
    from vehicles.five_mass import build as five_mass
    mech = dataclasses.replace(vehicle.mechanics, drag_reaction_height=reaction_height)

    def frequencies(bodies):
        with five_mass_case(mech, 0.0, "right", solver, wheelset_bodies=bodies) as case:
            dof = case.mbs.ComputeSystemDegreeOfFreedom()
            assert dof["redundantConstraints"] == 0
            assert dof["degreeOfFreedom"] == (11 if bodies else 17)
            ev, _ = case.mbs.ComputeODE2Eigenvalues(ignoreAlgebraicEquations=False)
        return np.sort(np.sqrt(np.abs(ev))) / (2 * np.pi)
    constrained = frequencies(True)
    default = frequencies(False)
    support = five_mass.BOGIE_SUPPORT_FREQUENCY_HZ
    vehicle_modes, supports = default[:11], default[11:]
    assert np.min(np.abs(supports - support)) < 1e-6 * support   # the x modes
    assert np.all(np.abs(supports / support - 1) < 0.15)
    assert supports.min() > 2 * vehicle_modes.max()
    shift = np.abs(vehicle_modes / constrained - 1).max()
    monkeypatch.setattr(five_mass, "BOGIE_SUPPORT_FREQUENCY_HZ", 2 * support)
    stiffer = np.abs(frequencies(False)[:11] / constrained - 1).max()
    assert shift < 1e-4
    assert stiffer < shift / 3


def test_static_wheel_loads_sum_to_weight_and_follow_mass_distribution(vehicle, solver):
    m = vehicle.mechanics
    with five_mass_case(m, 0.0, "right", solver) as case:
        q0 = case.static_wheel_loads
    assert q0.sum() == pytest.approx(m.total_mass * G, rel=1e-9)
    # symmetric car: each wheel carries a quarter of the car body plus half a bogie and half a wheelset
    per_wheel = (m.car_body.mass / 4 + m.bogie.mass / 2 + m.wheelset.mass / 2) * G
    np.testing.assert_allclose(q0, per_wheel, rtol=1e-9)


def _rigid_closed_form(m, aero_loads_wind_frame, a_q):
    """Unloading per running gear of the rigid vehicle by moment balance about the lee rail.

    Independent of the model: whole-vehicle equilibrium with the wheel-rail forces at rail level, the
    drag reacted at the height of the car body's longitudinal support (its centre of gravity unless
    ``drag_reaction_height`` says otherwise), the roll moment split equally between two identical running
    gears (symmetric vehicle, no yaw moment).
    """
    drag, _side, lift, roll, pitch, _yaw = aero_loads_wind_frame
    b, a = m.contact_distance, m.bogie_semi_spacing
    weight = m.total_mass * G
    sum_mh = (m.car_body.mass * m.car_body.height_cog + 2 * m.bogie.mass * m.bogie.height_cog
              + 2 * m.wheelset.mass * m.wheelset.height_cog)
    # vertical load per running gear: total minus lift, split by the pitch balance about y
    # (nose-up pitch moment -> front unloaded; the drag, acting at rail level and reacted at height h_r,
    # pitches the nose down by h_r * drag)
    h_r = m.car_body.height_cog if m.drag_reaction_height is None else m.drag_reaction_height
    dv = (-pitch - h_r * (-drag)) / a  # Q_front - Q_rear (track frame, My = -pitch, Fx = -drag)
    v_front, v_rear = 0.5 * (weight - lift + dv), 0.5 * (weight - lift - dv)
    overturning = roll + a_q * sum_mh  # about the track centre line at rail level, towards the lee side
    q0 = weight / 4
    gear = [(q0 - (v / 2 - overturning / (2 * b))) / q0 for v in (v_front, v_rear)]
    whole = (roll + 0.5 * b * lift + a_q * sum_mh) / (weight * b / 2)  # rigid-vehicle balance about the lee rail
    return np.array(gear), whole


@pytest.mark.validation
@pytest.mark.parametrize("a_q, reaction_height", [(0.0, None), (0.8, None), (0.5, 1.05)])
def test_rigid_limit_matches_moment_balance_about_lee_rail(vehicle, solver, a_q, reaction_height):
    stiff = dataclasses.replace(scaled_stiffness(vehicle.mechanics, 1e4), drag_reaction_height=reaction_height)
    aero = dataclasses.replace(vehicle.aerodynamics, c_mz=tuple(0.0 for _ in vehicle.aerodynamics.c_mz))
    train, wind = 250 / 3.6, 32.0
    track = steady_loads(aero, train, wind, np.pi / 2)
    wind_frame = track * np.array([-1, 1, 1, -1, -1, 1])  # back to the coefficient convention (wind from the right)
    with five_mass_case(stiff, a_q, "right", solver) as case:
        per_gear = unloading_under(case, track / 2, track / 2)
        q = case.static_wheel_forces(track / 2, track / 2)
        whole = 1 - q[:, 0].sum() / case.static_wheel_loads[:, 0].sum()
    expected_gear, expected_whole = _rigid_closed_form(stiff, wind_frame, a_q)
    # tolerance 0.5 %: the 1e4 stiffer suspension leaves a centre-of-gravity shift of ~1e-5
    np.testing.assert_allclose(per_gear, expected_gear, rtol=5e-3)
    assert whole == pytest.approx(expected_whole, rel=5e-3)
    assert per_gear[0] != pytest.approx(per_gear[1], rel=1e-3)  # the pitch share is really exercised


def test_wind_from_the_left_mirrors_wind_from_the_right(vehicle, solver):
    loads = {side: steady_loads(vehicle.aerodynamics, 300 / 3.6, 30.0, np.pi / 2, side) for side in ("right", "left")}
    assert loads["left"][1] == pytest.approx(-loads["right"][1])
    result = {}
    for side in ("right", "left"):
        with five_mass_case(None, 0.7, side, solver) as case:
            result[side] = unloading_under(case, loads[side] / 2, loads[side] / 2)
    np.testing.assert_allclose(result["left"], result["right"], rtol=1e-8)


def test_positive_a_q_adds_to_the_wind_and_negative_relieves(vehicle, solver):
    track = steady_loads(vehicle.aerodynamics, 300 / 3.6, 25.0, np.pi / 2)
    values = []
    for a_q in (-0.5, 0.0, 0.5):
        with five_mass_case(None, a_q, "right", solver) as case:
            values.append(unloading_under(case, track / 2, track / 2).max())
    assert values[0] < values[1] < values[2]


def test_python_and_symbolic_bump_stops_agree(vehicle, solver):
    track = steady_loads(vehicle.aerodynamics, 250 / 3.6, 36.0, np.pi / 2)  # deep in both bump stops
    out = []
    for symbolic in (True, False):
        with five_mass_case(None, 1.0, "right", solver, symbolic=symbolic) as case:
            out.append(case.static_wheel_forces(track / 2, track / 2))
    np.testing.assert_allclose(out[0], out[1], rtol=1e-12)


def test_bump_stops_change_the_result(vehicle, solver):
    track = steady_loads(vehicle.aerodynamics, 250 / 3.6, 36.0, np.pi / 2)
    out = []
    for mech in (vehicle.mechanics, without_bump_stops(vehicle.mechanics)):
        with five_mass_case(mech, 1.0, "right", solver) as case:
            out.append(unloading_under(case, track / 2, track / 2).max())
    assert out[0] < out[1] - 0.01  # stops limit the roll and the CoG shift, so less unloading


def test_bump_stop_characteristic_matches_its_table(vehicle):
    stop = vehicle.mechanics.secondary.lateral_bump_stop
    x = np.linspace(-0.1, 0.1, 401)
    d, f = np.array(stop.deflection), np.array(stop.force)
    slope = (f[-1] - f[-2]) / (d[-1] - d[-2])

    def table(dx):  # independent: interpolation in the table, linear continuation beyond it
        return np.where(dx <= d[-1], np.interp(dx, d, f), f[-1] + slope * (dx - d[-1]))
    expected = np.where(x > stop.clearance_positive, table(x - stop.clearance_positive), 0.0) - \
        np.where(-x > stop.clearance_negative, table(-x - stop.clearance_negative), 0.0)
    got = np.array([bump_stop_force(v, stop) for v in x])
    np.testing.assert_allclose(got, expected, rtol=1e-12, atol=1e-6)


def _node_coordinates(mbs, body):
    import exudyn as exu
    return mbs.GetNodeOutput(mbs.GetObject(body)["nodeNumber"], exu.OutputVariableType.Coordinates)


@pytest.mark.validation
@pytest.mark.parametrize("wheelset_bodies, vertical_gap", [(False, None), (True, None), (False, 0.005)])
def test_moment_balance_about_the_lee_rail_at_large_deflection(vehicle, solver, wheelset_bodies, vertical_gap):
    """Whole-vehicle equilibrium in the deformed state: the windward wheel loads balance the moments of
    gravity (at the displaced centres of gravity, tilted by a_q) and of the wind about the lee rail.

    This holds only if every internal element is moment-consistent (a Cartesian spring between points
    that drift apart would add a spurious couple and hide the lateral shift of the car body's weight),
    and only if the wheel loads read from the primary stages of ground-fixed wheelsets (or from the
    joints of wheelset bodies) are the rails' forces. With ``vertical_gap`` the secondary's vertical stops
    (at +-b in the stage element's law) close 5 mm into compression, so they carry load too.
    """
    import exudyn as exu
    a_q = 0.6
    track = steady_loads(vehicle.aerodynamics, 250 / 3.6, 36.0, np.pi / 2)  # bump stops engaged
    m = vehicle.mechanics
    if vertical_gap is not None:
        stop = dataclasses.replace(m.secondary.vertical_bump_stop, clearance_negative=vertical_gap)
        m = dataclasses.replace(m, secondary=dataclasses.replace(m.secondary, vertical_bump_stop=stop))
    with five_mass_case(m, a_q, "right", solver, wheelset_bodies=wheelset_bodies) as case:
        mbs, h = case.mbs, case.handles
        q = case.static_wheel_forces(track / 2, track / 2)
        lee_y, b = 0.5 * m.contact_distance, m.contact_distance
        bodies = [(h.car_body, m.car_body.mass, m.car_body.height_cog)]
        bodies += [(bg, m.bogie.mass, m.bogie.height_cog) for bg in h.bogies]
        moment = 0.0  # about the x axis through (y = lee_y, z = 0), positive overturning towards the lee
        for body, mass, height in bodies:
            c = _node_coordinates(mbs, body)
            y, z = c[1], height + c[2]
            fy, fz = mass * a_q, -mass * G
            moment += -((y - lee_y) * fz - z * fy)
        assert len(h.wheelsets) == (2 if wheelset_bodies else 0)
        for w in h.wheelsets:   # they do not move (rigid joints)
            np.testing.assert_allclose(_node_coordinates(mbs, w), 0.0, atol=1e-12)
        fy, fz = m.wheelset.mass * a_q, -m.wheelset.mass * G
        moment += -2 * ((0.0 - lee_y) * fz - m.wheelset.height_cog * fy)   # two wheelsets at y = 0
        car = mbs.GetObjectOutputBody(h.car_body, exu.OutputVariableType.Position, localPosition=[0, 0, 0])
        # the aero resultant acts at the rail-level point below the car's middle, moving with the car body
        p = mbs.GetObjectOutputBody(h.car_body, exu.OutputVariableType.Position,
                                    localPosition=[0, 0, -m.car_body.height_cog])
        moment += -((p[1] - lee_y) * track[2] - p[2] * track[1])
        moment += -track[3]
        b_s = m.secondary.lateral_semi_spacing
        vertical_stop_deflection = min(
            mbs.GetObjectOutput(i, exu.OutputVariableType.DisplacementLocal)[2]
            + side * b_s * mbs.GetObjectOutput(i, exu.OutputVariableType.Rotation)[0]
            for i in h.springs["secondary"] for side in (1.0, -1.0))
        # the lateral stops' force from their characteristic at the secondary elements' lateral deflection
        stop_force = max(abs(bump_stop_force(mbs.GetObjectOutput(i, exu.OutputVariableType.DisplacementLocal)[1],
                                             m.secondary.lateral_bump_stop)) for i in h.springs["secondary"])
    assert car[1] > 0.1 and stop_force > 1e4  # the car body drifted to the lee side, into its lateral stops
    if vertical_gap is not None:   # the lee-side vertical stop is in contact (deflection u_z -+ b theta_x)
        assert vertical_stop_deflection < -vertical_gap
    # about the lee rail: b * Q_windward = -(overturning moment); tolerance 1e-5 of the restoring moment
    # m g b/2 (observed 7e-6: the static Newton tolerance)
    restoring = m.total_mass * G * b / 2
    assert q[:, 0].sum() * b == pytest.approx(-moment, abs=1e-5 * restoring)


def _linear_stiffness(m):
    """Independent 11x11 stiffness of the five-mass model without gravity and preload (small motions).

    Coordinates: front bogie (y, z, roll), rear bogie (y, z, roll), car body (y, z, roll, pitch, yaw).
    Each stage of a running gear is lumped at the running-gear centre (lateral k_y, vertical k_z, roll
    k_z b^2, plus the anti-roll bar in the secondary stage); wheelsets are fixed.
    """
    K = np.zeros((11, 11))
    a = m.bogie_semi_spacing

    def point_jacobian(body, r):
        """d(displacement of a body point)/dq for the y and z components and the roll angle."""
        J = np.zeros((3, 11))
        if body is None:
            return J
        if body in (0, 1):
            i = 3 * body
            J[0, i], J[1, i + 1], J[2, i + 2] = 1.0, 1.0, 1.0
            J[0, i + 2] = -r[2]       # y += -z_r * roll
            J[1, i + 2] = r[1]        # z += y_r * roll
            return J
        J[0, 6], J[1, 7], J[2, 8] = 1.0, 1.0, 1.0
        J[0, 8], J[1, 8] = -r[2], r[1]
        J[1, 9] = -r[0]               # pitch: z += -x_r * theta
        J[0, 10] = r[0]               # yaw: y += x_r * psi
        return J

    for gear, x in enumerate((a, -a)):
        for stage, lower, upper, lower_h, upper_h in (
                (m.primary, None, gear, m.wheelset.height_cog, m.bogie.height_cog),
                (m.secondary, gear, "car", m.bogie.height_cog, m.car_body.height_cog)):
            n, bs = stage.elements_per_side, stage.lateral_semi_spacing
            k = np.diag([2 * n * stage.lateral.stiffness, 2 * n * stage.vertical.stiffness,
                         2 * n * stage.vertical.stiffness * bs ** 2])
            if stage is m.secondary:
                k[2, 2] += m.anti_roll_bar.torsional_stiffness
            r_low = np.array([0.0, 0.0, stage.height - lower_h])
            r_up = np.array([x if upper == "car" else 0.0, 0.0, stage.height - upper_h])
            G_ = point_jacobian(upper, r_up) - point_jacobian(lower, r_low)
            K += G_.T @ k @ G_
    return K


@pytest.mark.validation
def test_linear_limit_equals_independent_stiffness_solution(vehicle, solver):
    """Without gravity and bump stops, small loads: Exudyn's equilibrium equals K^-1 f.

    Loads are applied with both signs and the difference is compared, which cancels the second-order
    (geometric) terms; the remaining third-order error is ~(1e-4 rad)^2, far below 1e-6.
    """
    m = without_bump_stops(vehicle.mechanics)
    K = _linear_stiffness(m)
    a, hc = m.bogie_semi_spacing, m.car_body.height_cog
    load = np.array([0.0, 300.0, 150.0, -400.0, 250.0, 120.0])  # half-car loads, front
    load_rear = np.array([0.0, 200.0, -100.0, -300.0, -150.0, 80.0])
    f = np.zeros(11)
    for half, x in ((load, a), (load_rear, -a)):
        r = np.array([x, 0.0, -hc])
        torque = np.cross(r, half[:3]) + half[3:]
        f[6:11] += [half[1], half[2], torque[0], torque[1], torque[2]]
    expected = np.linalg.solve(K, f)
    got = []
    with five_mass_case(m, 0.0, "right", solver, gravity=0.0) as case:
        case.static_settings.staticSolver.newton.relativeTolerance = 1e-13
        for sign in (1.0, -1.0):
            case.static_wheel_forces(sign * load, sign * load_rear)
            q = [_node_coordinates(case.mbs, b) for b in case.handles.bogies] + \
                [_node_coordinates(case.mbs, case.handles.car_body)]
            got.append(np.concatenate([q[0][[1, 2, 3]], q[1][[1, 2, 3]], q[2][[1, 2, 3, 4, 5]]]))
    exudyn_linear = 0.5 * (got[0] - got[1])
    np.testing.assert_allclose(exudyn_linear, expected, rtol=1e-6, atol=1e-6 * np.abs(expected).max())


def test_a_spurious_static_root_is_not_taken_for_the_equilibrium(vehicle, solver):
    """With the drag reacted at 1.05 m, Newton's method from the design position once converged, at
    160 km/h and exactly 30 m/s, to the car body upside down (roll 3.08 rad, unloading -25). The case
    recognises the spurious root and solves again with load steps; the result must lie between its
    neighbours at 29.99 and 30.01 m/s (the unloading is smooth and increasing there)."""
    mech = dataclasses.replace(vehicle.mechanics, drag_reaction_height=1.05)
    values = []
    with five_mass_case(mech, 0.0, "right", solver) as case:
        for u in (29.99, 30.0, 30.01):
            half = 0.5 * steady_loads(vehicle.aerodynamics, 160 / 3.6, u, np.pi / 2)
            values.append(unloading_under(case, half, half))
    values = np.array(values)
    assert np.all(values[0] < values[1]) and np.all(values[1] < values[2])


@pytest.mark.validation
def test_ground_fixed_wheelsets_equal_wheelset_bodies_with_joint_reactions(vehicle, solver, monkeypatch):
    """The default structure (ground-fixed wheelsets, Q from the primary stages by five_mass.rail_wrench,
    bogies on stiff supports) against the check path: wheelset bodies held by rigid joints, Q from the
    joint reactions, bogies held by constraints. Static (bump stops engaged, a_q of both signs) and
    transient (turbulent wind, 110 s).

    Static: the supports' compliance is the only difference. It falls with their stiffness, i.e. with
    BOGIE_SUPPORT_FREQUENCY_HZ squared: at twice the frequency the difference must be at most a third
    (4x smaller but for the 1e-10 static Newton tolerance), and at the default it must stay below 1e-7 of
    Q0 (observed 3e-8). Transient to 1e-5 in dQ/Q0, a Newton relative tolerance of 1e-5 acting on
    differently sized systems (observed 2e-6)."""
    from assessment.search.evaluation import PointModel
    from vehicles.five_mass import build as five_mass
    cases = ((0.6, 250, 36.0), (-0.5, 120, 31.0), (0.0, 300, 25.0))
    difference = {}
    for frequency in (five_mass.BOGIE_SUPPORT_FREQUENCY_HZ, 2 * five_mass.BOGIE_SUPPORT_FREQUENCY_HZ):
        monkeypatch.setattr(five_mass, "BOGIE_SUPPORT_FREQUENCY_HZ", frequency)
        q = {}
        for bodies in (False, True):
            for a_q, speed, u in cases:
                track = steady_loads(vehicle.aerodynamics, speed / 3.6, u, np.pi / 2)
                with five_mass_case(None, a_q, "right", solver, wheelset_bodies=bodies) as case:
                    q[bodies, a_q] = case.static_wheel_forces(track / 2, track / 2)
                    q0 = case.static_wheel_loads.max()
        difference[frequency] = max(np.abs(q[False, a_q] - q[True, a_q]).max() for a_q, _, _ in cases) / q0
        monkeypatch.undo()
    default, stiffer = difference.values()
    assert default < 1e-7
    assert stiffer < default / 3
    scenario = default_scenario()
    scenario = dataclasses.replace(scenario, wind_model="stochastic", solver=dataclasses.replace(
        scenario.solver, method="transient", newton_relative_tolerance=1e-5))
    peaks = []
    for bodies in (False, True):
        with five_mass_case(None, 0.0, "right", scenario.solver, wheelset_bodies=bodies) as case:
            peaks.append(PointModel(case, vehicle, scenario, 300 / 3.6, realisation=1)(22.3))
    assert peaks[0].max() > 0.8       # near the critical point, the lateral bump stops engaged
    np.testing.assert_allclose(peaks[0], peaks[1], atol=1e-5)


@pytest.mark.validation
def test_anti_roll_bar_in_the_secondary_element_equals_a_torsional_element(vehicle, solver):
    """The anti-roll bar as roll stiffness and damping of the secondary element (default) against a
    torsional element of its own (``separate_anti_roll_bars``). The two measure the relative roll of car
    body and bogie differently at second order in the rotations: the roll component of the intrinsic
    element's rotation vector against the torsional element's angle about its axis, which differ by at
    most |theta_x| (|theta_y| + |theta_z|) for the relative rotation theta. The wheel loads must agree
    within the moment k_arb |theta_x| (|theta_y| + |theta_z|) over b/2 per running gear, taken from the
    state (bump stops engaged, car body rolled by 0.03-0.08 rad)."""
    import exudyn as exu
    m = vehicle.mechanics
    for a_q, speed, u in ((0.6, 250, 36.0), (-0.5, 120, 31.0), (0.0, 300, 25.0)):
        track = steady_loads(vehicle.aerodynamics, speed / 3.6, u, np.pi / 2)
        q = {}
        for separate in (False, True):
            with five_mass_case(None, a_q, "right", solver, separate_anti_roll_bars=separate) as case:
                q[separate] = case.static_wheel_forces(track / 2, track / 2)
                assert len(case.handles.anti_roll_bars) == (2 if separate else 0)
                if not separate:
                    theta = np.array([case.mbs.GetObjectOutput(i, exu.OutputVariableType.Rotation)
                                      for i in case.handles.springs["secondary"]])
        assert np.abs(theta[:, 0]).min() > 0.01          # the bars are twisted
        bound = m.anti_roll_bar.torsional_stiffness * np.max(np.abs(theta[:, 0]) * np.abs(theta[:, 1:]).sum(axis=1))
        assert np.abs(q[False] - q[True]).max() <= bound / (0.5 * m.contact_distance)


def test_stage_law_skipping_closed_stops_equals_the_plain_sum(vehicle):
    """The stage law with its outer tests (a stop's force only where |u_y|, or |u_z| + b |theta_x|, exceeds
    its smaller gap) against the same law without any test (every hinge summed), in states from open stops
    to every stop in contact on either side; and its numpy form (np.maximum, np.where, as primary_outputs
    replays it) against the scalar one, vectorised over the same states."""
    from vehicles.five_mass import build as five_mass
    from vehicles.characteristics import float_select
    from vehicles.records import BumpStop
    stop = BumpStop(deflection=(0.0, 0.01, 0.02), force=(0.0, 1e4, 5e4), clearance_positive=0.03,
                    clearance_negative=0.02)
    stage = dataclasses.replace(vehicle.mechanics.secondary, vertical_bump_stop=stop, lateral_bump_stop=stop)
    k, d, off = np.diag([0, 1e5, 3e5, 3e5, 0, 0.0]), np.diag([0, 2e4, 2e4, 1e4, 0, 0.0]), [0.0, 0.0, 0.01, 0, 0, 0]
    gated = five_mass._stage_law(k, d, off, stage, max, float_select)
    plain = five_mass._stage_law(k, d, off, stage, max, None)
    vectorised = five_mass._stage_law(k, d, off, stage, np.maximum, np.where)
    rng = np.random.default_rng(7)
    states = rng.uniform(-0.08, 0.08, (400, 12))      # u, theta, v, omega; |u| up to 0.08 m: stops in contact
    states[:, 3] *= 0.5                                # relative roll up to 0.04 rad
    engaged = 0
    for x in states:
        args = (None, 0.0, 0, x[0:3], x[3:6], x[6:9], x[9:12], None, None, None, None, None)
        np.testing.assert_allclose(gated(*args), plain(*args), rtol=1e-14, atol=1e-9)
        engaged += abs(x[2]) + stage.lateral_semi_spacing * abs(x[3]) > 0.02
    assert 50 < engaged < 400                          # both open and closed vertical stops are met
    columns = [states[:, 3 * i:3 * i + 3].T for i in range(4)]
    result = vectorised(None, 0.0, 0, *columns, None, None, None, None, None)
    expected = np.array([plain(None, 0.0, 0, *(x[3 * i:3 * i + 3] for i in range(4)), None, None, None, None, None)
                         for x in states])
    for i in range(6):
        np.testing.assert_allclose(np.broadcast_to(result[i], len(states)), expected[:, i], rtol=1e-14, atol=1e-9)
