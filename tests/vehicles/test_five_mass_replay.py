"""The transient runs' wheel loads come from the bogies' node coordinates: ``five_mass.primary_outputs``
replays the ground-fixed primary elements. Checked against the elements' own outputs, and its pieces
(rotation matrices and angular velocity of the Rxyz node, logarithm of SO(3), inverse left Jacobian) against
Exudyn's utilities and closed forms."""
import dataclasses

import numpy as np
import pytest

import exudyn.rigidBodyUtilities as rbu
from exudyn.itemInterface import SensorObject

from assessment.search.evaluation import PointModel
from tests.vehicles.five_mass_fixtures import default_scenario, default_vehicle, five_mass_case, with_mechanics
from vehicles.five_mass import build as five_mass
from vehicles.records import BumpStop


def _with_primary_bump_stops(mech):
    """The default mechanics with progressive primary stops whose gaps (0.5 mm vertical, 1 mm lateral) close
    under the wind, so that the replayed law includes the stops' hinges."""
    def stop(gap):
        return BumpStop(deflection=(0.0, 0.001, 0.002), force=(0.0, 2e3, 1e4), clearance_positive=gap,
                        clearance_negative=gap)
    return dataclasses.replace(mech, primary=dataclasses.replace(mech.primary, vertical_bump_stop=stop(0.0005),
                                                                 lateral_bump_stop=stop(0.001)))


@pytest.mark.validation
@pytest.mark.parametrize("primary_stops", [False, True])
def test_primary_outputs_replay_the_element_over_a_turbulent_run(primary_stops):
    """Every output that rail_wrench reads (force, torque, rotation vector, displacement) replayed from the
    bogie's node sensors equals the element's own output at every step of a turbulent 110 s run near the
    critical wind, to round-off: 1e-9 of each output's largest value (the replay repeats the element's
    arithmetic in another order)."""
    vehicle, scenario = default_vehicle(), default_scenario()
    mech = _with_primary_bump_stops(vehicle.mechanics) if primary_stops else None
    scenario = dataclasses.replace(scenario, wind_model="stochastic",
                                   solver=dataclasses.replace(scenario.solver, method="transient"))
    with five_mass_case(mech, 0.0, "right", scenario.solver) as case:
        h, mbs = case.handles, case.mbs
        own = [[mbs.AddSensor(SensorObject(objectNumber=e, outputVariableType=o, storeInternal=True,
                                           writeToFile=False)) for o in five_mass.PRIMARY_OUTPUTS]
               for e in h.springs["primary"]]
        mbs.Assemble()
        model = PointModel(case, vehicle if mech is None else with_mechanics(vehicle, mech), scenario, 300 / 3.6,
                           realisation=1)
        model(22.3)
        for gear in range(2):
            nodes = [mbs.GetSensorStoredData(s)[:, 1:] for s in case.sensors[gear]]
            replayed = five_mass.primary_outputs(h, gear, *nodes)
            for sensor, value in zip(own[gear], replayed, strict=True):
                expected = mbs.GetSensorStoredData(sensor)[:, 1:]
                np.testing.assert_allclose(value, expected, rtol=0, atol=1e-9 * np.abs(expected).max())
        rotation = np.abs(mbs.GetSensorStoredData(own[0][2])[:, 1:]).max()
        displacement = np.abs(mbs.GetSensorStoredData(own[0][3])[:, 1:]).max(axis=0)
    assert rotation > 0.005                         # the bogie rolls (8-22 mrad): the rotation terms act
    if primary_stops:
        assert displacement[1] > 0.001 and displacement[2] > 0.0005   # both stops closed during the run


def test_rxyz_kinematics_agree_with_exudyn():
    rng = np.random.default_rng(3)
    angles, rates = rng.uniform(-0.6, 0.6, (20, 3)), rng.normal(0.0, 1.0, (20, 3))
    matrices = np.moveaxis(five_mass._rxyz_matrices(angles.T), -1, 0)      # component-first in, rows here
    omega = five_mass._rxyz_angular_velocity(angles.T, rates.T).T
    for a, r, m, w in zip(angles, rates, matrices, omega, strict=True):
        np.testing.assert_allclose(m, rbu.RotXYZ2RotationMatrix(a), rtol=0, atol=1e-15)
        np.testing.assert_allclose(w, rbu.RotXYZ2G(a) @ r, rtol=0, atol=1e-14)


def test_rotation_vector_is_the_logarithm():
    """Against Exudyn's RotationMatrix2RotationVector and the round trip through Rodrigues' formula, from
    1e-10 rad to 3 rad."""
    rng = np.random.default_rng(4)
    axes = rng.normal(size=(40, 3))
    axes /= np.linalg.norm(axes, axis=1)[:, None]
    theta = axes * np.geomspace(1e-10, 3.0, 40)[:, None]
    matrices = np.array([rbu.RotationVector2RotationMatrix(t) for t in theta])
    logs = five_mass._rotation_vector(np.moveaxis(matrices, 0, -1)).T
    np.testing.assert_allclose(logs, theta, rtol=1e-9, atol=1e-15)
    for m, log in zip(matrices[10:], logs[10:], strict=True):
        np.testing.assert_allclose(log, rbu.RotationMatrix2RotationVector(m), rtol=1e-9, atol=1e-15)


def test_left_jacobian_inverse_inverts_the_left_jacobian():
    """The left Jacobian J_l(theta) = sum_k [theta]x^k / (k + 1)! (its power series, summed here to 40 terms)
    applied to the result gives back the vector, on both sides of the series' switch at 0.05 rad."""
    rng = np.random.default_rng(5)
    axes = rng.normal(size=(30, 3))
    axes /= np.linalg.norm(axes, axis=1)[:, None]
    theta = axes * np.concatenate([np.geomspace(1e-6, 0.0499, 15), np.geomspace(0.0501, 2.5, 15)])[:, None]
    v = rng.normal(size=(30, 3))
    result = five_mass._left_jacobian_inverse(theta.T, v.T).T
    for t, x, r in zip(theta, v, result, strict=True):
        skew = np.array([[0, -t[2], t[1]], [t[2], 0, -t[0]], [-t[1], t[0], 0]])
        jl, term = np.eye(3), np.eye(3)
        for k in range(1, 40):
            term = term @ skew / (k + 1)
            jl = jl + term
        np.testing.assert_allclose(jl @ r, x, rtol=0, atol=1e-13 * np.abs(x).max())


def test_transient_records_node_sensors_only():
    """The default structure records two node outputs per bogie and no element outputs (the cost of a run,
    docs/benchmarks.md); the check path with wheelset bodies still records its joint reactions."""
    with five_mass_case(None, 0.0, "right") as case:
        for gear in case.sensors:
            assert tuple(case.mbs.GetSensor(s)["outputVariableType"] for s in gear) == five_mass.PRIMARY_NODE_OUTPUTS
            assert all(case.mbs.GetSensor(s)["sensorType"] == "Node" for s in gear)
    with five_mass_case(None, 0.0, "right", wheelset_bodies=True) as case:
        assert all(case.mbs.GetSensor(s)["sensorType"] == "Object" for gear in case.sensors for s in gear)
