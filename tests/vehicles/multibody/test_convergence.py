"""Convergence of the assessed quantity, the 2 Hz filtered maximum unloading of a 110 s stochastic run
(EN 14067-6 Annex J as in the seed sec. 5.2), in the time step and in the contact regularisation.

Criterion: 1e-4 in dQ/Q0, about 0.002 m/s of critical wind speed (dQ/Q0 rises by about 0.065 per m/s
near the criterion), a fifth of the search's wind-speed tolerance (0.01 m/s) and a fiftieth of its
unloading tolerance (0.005). The runs sit at the critical point of each car (dQ/Q0 0.80-0.95).
Long (110 s runs at steps down to 2.5 ms): marked slow; results in docs/multibody.md.
"""
import dataclasses

import numpy as np
import pytest

from assessment.search.evaluation import PointModel
from assessment.settings.resources import data_file
from assessment.settings.scenario import Scenario
from tests.vehicles.multibody import helpers as H
from wind.records import load_record

CRITERION = 1e-4
POINTS = {"ice3": 21.0, "ngt": 17.0, "dytsi": 17.6}   # mean wind speeds [m/s], about 0.96 of each car's critical one
# (realisation 0 at 300 km/h with the linearised load fluctuation: 21.74, 17.61 and 18.26 m/s)


def filtered_maximum_unloading(v, wind_ms, train_speed_kmh=300.0, realisation=0, details=False):
    """Per running gear the 2 Hz filtered maximum unloading of one stochastic 110 s run (with ``details``
    also the smallest wheel force over its static value and the static penetration of the wheels)."""
    base = load_record(Scenario, data_file("scenarios", "default.yaml"))
    scenario = dataclasses.replace(base, model="multibody", wind_model="stochastic",
                                   solver=dataclasses.replace(base.solver, method="transient"))
    c = H.case(v, train_speed_kmh=train_speed_kmh, solver=scenario.solver)
    try:
        model = PointModel(c, v, scenario, train_speed_kmh / 3.6, realisation=realisation)
        values = np.asarray(model(wind_ms))
        if not details:
            return values
        q0 = c.static_wheel_forces_.mean()
        forces = model.last[2][0].wheel_forces
        penetration = (q0 / c.table.evaluate(0.0)["c_h"]) ** (2 / 3)
        return values, forces.min() / q0, penetration
    finally:
        c.close()


@pytest.mark.slow
@pytest.mark.validation
@pytest.mark.parametrize("name", ["ice3", "ngt", "dytsi"])
def test_default_time_step_is_converged(name):
    v = H.vehicle(name)
    h = v.vehicle.multibody.time_step_s
    default = filtered_maximum_unloading(v, POINTS[name])
    fine = filtered_maximum_unloading(H.vehicle(name, time_step_s=h / 4, output_sample_period_s=h / 4), POINTS[name])
    assert default.max() > 0.75                            # a point near the criterion
    np.testing.assert_allclose(default, fine, rtol=0, atol=CRITERION)


@pytest.mark.slow
@pytest.mark.validation
@pytest.mark.parametrize("name", [
    pytest.param("ice3", marks=pytest.mark.xfail(strict=True, reason=(
        "at 21 m/s under the linearised load fluctuation the filtered maximum moves by about 2e-4 with alpha "
        "(rear gear 0.82711 / 0.82611 / 0.82591 / 0.82570 for alpha 10 / 5 / 2.5 / 1.25 um; front within 2e-4 "
        "without a trend): above the 1e-4 criterion, below the search tolerance (about 0.003 m/s of u_cr)"))),
    "ngt"])
def test_contact_point_regularisation_is_converged(name):
    """alpha of eq. (8): halving it from the default changes the result by less than the criterion, and by
    less than doubling it does (convergence as alpha -> 0, first order)."""
    v = H.vehicle(name)
    alpha = v.vehicle.multibody.contact.table_alpha
    u = {a: filtered_maximum_unloading(H.with_contact(v, table_alpha=a), POINTS[name])
         for a in (alpha / 2, alpha, 2 * alpha)}
    coarse, fine = np.abs(u[2 * alpha] - u[alpha]).max(), np.abs(u[alpha] - u[alpha / 2]).max()
    assert fine < CRITERION
    assert fine < coarse


@pytest.mark.slow
@pytest.mark.validation
def test_hertz_regularisation_does_not_enter_above_lift_off():
    """delta0 of eq. (9) only shapes the normal force where the penetration is below delta0. At the critical
    point the least loaded wheel keeps Q / Q0 >= q_min, i.e. a penetration delta_s q_min^(2/3) (delta_s the
    static one, Hertz); where that exceeds the largest delta0 tried (10 um), every wheel stays on the Hertz
    branch and the result is the same for delta0 = 2.5, 5 and 10 um to round-off."""
    v = H.vehicle("ice3")
    delta0 = v.vehicle.multibody.contact.delta0
    runs = [filtered_maximum_unloading(H.with_contact(v, delta0=d), POINTS["ice3"], details=True)
            for d in (delta0 / 2, delta0, 2 * delta0)]
    _, q_min, penetration = runs[1]
    assert penetration * q_min ** (2 / 3) > 2 * delta0           # above the largest delta0 at every instant
    np.testing.assert_allclose(runs[0][0], runs[1][0], rtol=0, atol=1e-12)
    np.testing.assert_allclose(runs[2][0], runs[1][0], rtol=0, atol=1e-12)
