"""The car under strong steady wind (ramped, eq. 10, then held): moment balance, the lee wheel's contact,
rigid wheelsets against IRW sets.

References: the whole-car moment balance about the lee rail written here (tests/vehicles/multibody/
helpers.py: gravity at the displaced centres of gravity, the aerodynamic resultant at its displaced body
point, the contact element's loads rotated from the track bodies' frames); the equilibrium of a wheel
without creep (tan gamma = Y/Q); the rigid-body moment balance of the car about its contact points,
which splits the rigid/IRW difference into its causes.
"""
import math

import exudyn as exu
import numpy as np
import pytest

from tests.vehicles.multibody import helpers as H
from vehicles.five_mass.case import FiveMassCase
from vehicles.contract import CaseSettings, SolverSettings
from vehicles.multibody import build as car
from wind.loads import steady_loads

END_S = 35.0    # ramp t0 = 2 s: the loads reach their value within 3e-8; the car settles within ~30 s (rigid, 28 m/s)


def _run(name, wind_ms, gear=None, a_q=0.0):
    v = H.vehicle(name)
    c = H.case(v, a_q_ms2=a_q, running_gear=gear)
    res = c.transient(H.steady_wind(v, c, wind_ms, END_S), END_S)
    loads = steady_loads(v.aerodynamics, 300 / 3.6, wind_ms, math.pi / 2, "right")
    out = {"result": res, "moments": H.lee_rail_moments(c, loads), "contact": c.contact_configuration(END_S),
           "vehicle": v, "static": c.static_wheel_loads, "positions": _positions(c), "loads": loads,
           "aero_point": H.aero_point(c), "wheels": _wheels_global(c), "rails": _rail_frames(c)}
    c.close()
    return out


def _positions(c):
    """Lateral positions of the vehicle bodies' centres of gravity, (mass, y) [kg, m]."""
    h, m, mb = c.handles, c.mech, c.mb
    pos = [H.node_position(c, n)[1] for n in [h.nodes["car_body"]] + h.nodes["bogies"] + h.nodes["wheelsets"]]
    masses = [m.car_body.mass] + [m.bogie.mass] * 2 + [mb.wheelset.mass] * h.n_wheelsets
    return np.array(masses), np.array(pos)


def _wheels_global(c):
    """Per wheel (side, y, z, Y, Q): contact point and rail force (towards the lee side, up) in the global
    frame, from ``contact_configuration`` (track-body frame) and the track bodies' positions and roll."""
    out = []
    for w in c.contact_configuration(END_S):
        node = c.handles.nodes["track_bodies"][w.wheelset]
        coords = np.asarray(c.mbs.GetNodeOutput(node, exu.OutputVariableType.Coordinates))
        roll = coords[3]
        rot = np.array([[math.cos(roll), -math.sin(roll)], [math.sin(roll), math.cos(roll)]])
        y, z = H.node_position(c, node)[1:] + rot @ np.asarray(w.law_point_track)   # where the law's forces act
        lateral, vertical = rot @ np.array([c.sign * w.lateral_force, w.vertical_force])
        out.append((w.side, y, z, c.sign * lateral, vertical))
    return out


def _rail_frames(c):
    """Per wheelset: the track body's roll [rad] and the wheelset's lateral shift [m] and roll [rad] relative
    to its track body (the contact law's inputs)."""
    states = c._sampler.states(len(c.last_run["time"]) - 1)
    rolls = [float(np.asarray(c.mbs.GetNodeOutput(n, exu.OutputVariableType.Coordinates))[3])
             for n in c.handles.nodes["track_bodies"]]
    return {"track_roll": np.array(rolls), "shift": states[:, 1].copy(), "roll": states[:, 3].copy()}


@pytest.fixture(scope="module")
def runs():
    return {"ice3_rigid": _run("ice3", 28.0), "ice3_irw": _run("ice3", 28.0, "irw"), "ngt_irw": _run("ngt", 22.0)}


def _settled(res):
    """Largest change of a running gear's windward wheel load over the last 5 s of the run, relative to Q0."""
    last = res.time_s >= res.time_s[-1] - 5.0
    q = res.wheel_loads[last][:, :, 0]
    return np.ptp(q, axis=0).max() / res.static_wheel_loads[:, 0].min()


@pytest.mark.validation
@pytest.mark.parametrize("key", ["ice3_rigid", "ice3_irw", "ngt_irw"])
def test_moment_balance_about_the_lee_rail_closes(runs, key):
    """Applied loads (gravity at the displaced CoGs, aerodynamics) and the contact loads balance about the lee
    rail within 1e-3 of the overturning moment (acceptance criterion): what remains are the residual accelerations of
    a settled run (checked) and the solver tolerance (1e-5 of the residual)."""
    r = runs[key]
    assert _settled(r["result"]) < 1e-3
    m = r["moments"]
    assert abs(m["overturning"]) > 1e5                      # a strong wind: > 100 kN m
    assert abs(m["residual"]) < 1e-3 * abs(m["overturning"]), m
    unloading = 1 - r["result"].wheel_loads[-1][:, 0] / r["static"][:, 0]
    assert unloading.max() > 0.6                            # strong: most of the way to the criterion


@pytest.mark.validation
def test_irw_lee_wheels_run_in_flange_root_contact_in_equilibrium(runs):
    """Under strong wind the IRW sets run to the flange root (contact angle > 0.2 rad, which S1002 / UIC 60
    1:40 reaches at 5.0 mm, docs/contact.md) and hold the side force there by the normal force alone:
    without an angle of attack there is no lateral creep, so Y/Q = tan(gamma) of the lee wheel. Tolerance
    2 %: the residual lateral creep of the slowly settling run and the table's angle interpolation."""
    for key in ("ngt_irw", "ice3_irw"):
        res = runs[key]["result"]
        lee = [w for w in runs[key]["contact"] if w.side == "lee"]
        for w in lee:
            angle = res.channels[f"wheelset{w.wheelset + 1}_contact_angle_lee_rad"][-1]   # the law's (table) angle
            assert angle == pytest.approx(w.law_contact_angle, abs=1e-12)
            assert angle > 0.2
            assert -w.lateral_force / w.vertical_force == pytest.approx(math.tan(angle), rel=0.02)


@pytest.mark.validation
def test_steady_wind_cannot_push_the_lee_wheel_onto_the_flange_face(runs):
    """The flange face (contact angle > 0.6 rad, y > 6.2 mm) needs Y/Q > tan(0.6) = 0.68 at the lee wheel. Under
    wind the side force comes with its roll moment: with the coefficients' ratio c_fy / (c_mx + c_fz b/(2h))
    the side force is at most F_y = M_lee / h_F, h_F = h (c_mx + c_fz b/(2h)) / c_fy the height of its
    line of action above rail, and M_lee <= W b/2 before lift-off, where the lee wheels carry Q <= W.
    So Y/Q <= (b/2) / h_F (0.36 for the illustrative coefficients) < 0.68: steady wind keeps the lee wheels
    at the flange root up to overturning. Checked on the runs: Y/Q of the lee wheels stays below the bound."""
    aero = runs["ngt_irw"]["vehicle"].aerodynamics
    i = list(aero.yaw_angle_deg).index(90.0)
    b, h = runs["ngt_irw"]["vehicle"].mechanics.contact_distance, aero.reference_height
    h_force = h * (aero.c_mx[i] + aero.c_fz[i] * b / (2 * h)) / aero.c_fy[i]
    bound = (b / 2) / h_force
    assert bound < math.tan(0.6)
    for key in ("ngt_irw", "ice3_irw", "ice3_rigid"):
        for w in runs[key]["contact"]:
            if w.side == "lee":
                assert -w.lateral_force / w.vertical_force < bound
                assert w.contact_angle < 0.6


@pytest.mark.validation
def test_flange_contact_under_a_side_force_without_roll_moment():
    """A side force at rail level (no roll moment: the limit of a low line of action) of 200 kN on the
    47 t IRW car: 50 kN per IRW set, Y/Q = 0.87 at the lee wheel > tan(0.6), so the lee wheels reach the
    flange (static equilibrium, which for IRW sets is the steady state: no spin coordinate). The moment
    balance about the lee rail closes to 1e-5 of the weight's moment W b/2: the lumped intrinsic elements are
    moment-consistent to second order in their rotations (the five-mass model's balance closes to 7e-6 of
    m g b/2); the residual does not change with the static solver's tolerance (1e-9 or 1e-12).
    The transient run does not converge there (docs/multibody.md, limitations)."""
    v = H.vehicle("ngt")
    c = H.case(v)
    try:
        for force in np.arange(50e3, 201e3, 25e3):            # load steps: each solve starts from the last
            loads = np.array([0.0, force, 0.0, 0.0, 0.0, 0.0])
            car.set_car_loads(c.mbs, c.handles, loads / 2, loads / 2)
            c.solve_static(c.static_settings, update_initial_values=True)
        law, states = c._contact_now()
        lee_angles = [c.table.evaluate(st[1])["angle"] for st in states]   # lee = left wheel: u = -Y = y
        m = H.lee_rail_moments(c, loads)
    finally:
        c.close()
    assert min(lee_angles) > 0.6
    weight_moment = v.mechanics.total_mass * H.G * v.mechanics.contact_distance / 2
    assert abs(m["residual"]) < 1e-5 * weight_moment, m


@pytest.mark.validation
def test_rigid_wheelsets_and_irw_sets_differ_by_what_the_moment_balance_explains(runs):
    """Same car, same wind: the IRW sets (no longitudinal creep, hence no yaw moment from the rolling-radius
    difference and no self-centring) run to the flange root; the rigid wheelsets stay near the centre, held
    by lateral creep at a small angle of attack (yaw, from the longitudinal creep moment). The difference in
    the windward wheel loads follows from the car's moment balance about the lee rail (axis y_R = b/2,
    z = 0), written per wheel with global contact points (y_c, z_c) and rail forces (Y, Q):

        sum_windward (y_R - y_c) Q = A + B + C + D,
        A = sum m_i g (y_R - y_i)                 the bodies' lateral shift (gravity at the CoGs),
        B = M_aero about the axis                 (the aerodynamic resultant at its displaced point),
        C = sum_lee (y_c - y_R) Q                 the lee contacts moving inboard to the flange root,
        D = -sum_all z_c Y                        the lateral forces acting below the rail-top plane.

    Predicted windward load: (A + B + C + D) / mean(y_R - y_c,windward); the approximation (one lever arm for
    all windward wheels, which lie within 3 mm of each other) is good to 0.2 % of Q_w, i.e. within 5 % of the
    difference. The terms' shares are the explanation (printed on failure)."""
    terms, seen = {}, {}
    for key in ("ice3_rigid", "ice3_irw"):
        r = runs[key]
        masses, ys = r["positions"]
        y_r = 0.5 * r["vehicle"].mechanics.contact_distance        # lee: +y (wind from the right)
        loads, (y_p, z_p) = r["loads"], r["aero_point"]
        wheels = r["wheels"]
        windward = [w for w in wheels if w[0] == "windward"]
        a = np.sum(masses * H.G * (y_r - ys))
        b = loads[3] + (y_p - y_r) * loads[2] - z_p * loads[1]
        c = sum((w[1] - y_r) * w[4] for w in wheels if w[0] == "lee")
        d = -sum(w[2] * w[3] for w in wheels)
        lever = np.mean([y_r - w[1] for w in windward])
        terms[key] = np.array([a, b, c, d]) / lever
        seen[key] = sum(w[4] for w in windward)
    q0 = runs["ice3_rigid"]["static"][:, 0].sum()
    observed = (seen["ice3_rigid"] - seen["ice3_irw"]) / q0          # IRW minus rigid, in dQ/Q0
    shares = (terms["ice3_rigid"] - terms["ice3_irw"]) / q0
    assert observed > 0.005, shares                                   # IRW sets unload more: a real difference
    assert shares.sum() == pytest.approx(observed, rel=0.05), dict(zip("ABCD", shares))
    assert shares[0] > 0 and shares[2] > 0                            # lateral shift and inboard lee contact


def _five_mass_windward_sum(v, loads, a_q=0.0):
    """The five-mass model's static windward wheel loads, summed over the running gears [N] (same vehicle file,
    same whole-car loads split evenly between the half cars)."""
    settings = CaseSettings(train_speed_ms=300 / 3.6, a_q_ms2=a_q, wind_side="right",
                            solver=SolverSettings(method="static"), gravity=H.G)
    with FiveMassCase(v, settings) as fm:
        return float(fm.static_wheel_forces(0.5 * loads, 0.5 * loads)[:, 0].sum()), fm.static_wheel_forces(
            0.5 * loads, 0.5 * loads)


@pytest.mark.validation
def test_five_mass_and_multibody_differ_by_the_first_order_estimate(runs):
    """Same vehicle file, same suspension data and wind (ICE 3-like, rigid wheelsets, 28 m/s): the multibody car
    unloads its windward wheels more than the five-mass model. The five-mass model holds its wheelsets at rail
    level with the contact points at +-b/2; the multibody car differs, to first order, by

      T  the track bodies' roll: each rolls by (Q_lee - Q_wind) (b/2) / k_roll under its wheelset (closed form
         with the five-mass loads), the wheelset on it by its own small roll; the vehicle above stands on a
         track canted towards the lee: for the suspension that is gravity with a lateral component g phi, i.e.
         the five-mass model at a_q = g phi (T_g), while the wind loads stay horizontal, which turns them by
         -phi in the track's frame (T_a);
      S  the wheelsets shifted towards the lee in the gauge by dy (creep balance): the weight on the wheels
         W moves with them, -W dy / b;
      L  the lee contact point off the nominal rail point y_R = b/2 (towards the flange root),
         sum_lee (y_c - y_R) Q / b; the same for the windward wheels (R);
      D  the lateral contact forces acting below the rail-top plane, -sum z_c Y / b.

    A pure lateral translation of the track (its lateral compliance) changes nothing: the bodies and the contact
    points move together. The estimate neglects products of first-order effects, so its error is of the order
    eps |estimate|, eps the relative change of the windward load itself (0.07 here): that is the tolerance.
    """
    r = runs["ice3_rigid"]
    v, loads = r["vehicle"], r["loads"]
    b = v.mechanics.contact_distance
    y_r = 0.5 * b
    five_mass, q5 = _five_mass_windward_sum(v, loads)
    wheels = {}
    for w in r["contact"]:
        wheels.setdefault(w.wheelset, {})[w.side] = w
    order = sorted(wheels)
    q_w = np.array([wheels[k]["windward"].vertical_force for k in order])
    q_l = np.array([wheels[k]["lee"].vertical_force for k in order])
    observed = q_w.sum() - five_mass
    assert q_w.sum() == pytest.approx(r["result"].wheel_loads[-1][:, 0].sum(), rel=1e-9)

    rails = r["rails"]
    k_roll = v.vehicle.multibody.track.roll.stiffness
    phi = np.repeat(0.5 * (q5[:, 1] - q5[:, 0]), 2) * y_r / k_roll      # per wheelset: half the gear's loads
    assert np.abs(rails["track_roll"]) == pytest.approx(phi, rel=0.05)   # the closed form, to 1st order
    tilt = float(np.mean(np.sign(rails["track_roll"]) * phi + rails["roll"]))   # global roll, lee side down
    t_g = _five_mass_windward_sum(v, loads, a_q=-H.G * tilt)[0] - five_mass
    y_p, z_p = r["aero_point"]
    f_y, f_z = loads[1], loads[2]
    turned_y = math.cos(tilt) * f_y + math.sin(tilt) * f_z
    turned_z = -math.sin(tilt) * f_y + math.cos(tilt) * f_z
    t_a = ((y_p - y_r) * (turned_z - f_z) - z_p * (turned_y - f_y)) / b
    s = -(q_w.sum() + q_l.sum()) * float(np.mean(rails["shift"])) / b
    lee = np.sum([(wheels[k]["lee"].law_point_track[0] - y_r) * wheels[k]["lee"].vertical_force for k in order]) / b
    wind = np.sum([(wheels[k]["windward"].law_point_track[0] + y_r) * wheels[k]["windward"].vertical_force
                   for k in order]) / b
    d = -sum(w.law_point_track[1] * w.lateral_force for w in r["contact"]) / b
    terms = {"track roll (suspension)": t_g, "track roll (wind turned)": t_a, "gauge shift": s,
             "lee contact": lee, "windward contact": wind, "below rail top": d}
    estimate = sum(terms.values())
    eps = abs(observed) / five_mass
    assert observed < -0.01 * r["static"][:, 0].sum(), terms          # a real difference: > 1 % of Q0
    assert estimate == pytest.approx(observed, abs=eps * abs(estimate)), (observed, terms)
    # the explanation: the track's roll compliance and the lee contact at the flange root carry most of it
    assert t_g < 0 and lee < 0 and s < 0
    assert (t_g + lee) / observed > 0.7, terms
