"""The aerodynamic yaw moment's share between the running gears on the multibody car (c_mz != 0).

The five-mass tests run with c_mz = 0; here the default coefficients' yaw moment (c_mz = 0.6 sin(2 beta): 36.8 kN m
at 20 m/s and 300 km/h) acts on the car. A yaw moment only moves load between the running gears: it makes the front
gear unload more than the rear one and leaves their mean as it is; the difference is linear in c_mz. Against the
five-mass model (the same vehicle file and loads, its static path), the multibody car's difference may deviate by
no more than the two models' overall unloading does (docs/multibody.md sec. 6 explains that term by term), plus
1 % for the linearity. Steady wind, ramped (eq. 10), the state after 35 s.
"""
from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from tests.vehicles.multibody import helpers as H
from vehicles.five_mass.case import FiveMassCase
from vehicles.contract import CaseSettings, SolverSettings
from wind.loads import steady_loads

END_S = 35.0
WIND_MS = 20.0
FACTORS = (0.0, 1.0, 2.0)
"""c_mz of the default coefficients times these."""


def _unloading(gear: str, factor: float) -> tuple[np.ndarray, np.ndarray, float]:
    """(multibody dQ/Q0 per gear, five-mass dQ/Q0 per gear, Mz [N m]) with c_mz times ``factor``."""
    v = H.vehicle("ice3")
    v = dataclasses.replace(v, aerodynamics=dataclasses.replace(
        v.aerodynamics, c_mz=tuple(factor * np.asarray(v.aerodynamics.c_mz))))
    c = H.case(v, running_gear=gear)
    try:
        res = c.transient(H.steady_wind(v, c, WIND_MS, END_S), END_S)
        multibody = 1 - res.wheel_loads[-1][:, 0] / res.static_wheel_loads[:, 0]
    finally:
        c.close()
    loads = steady_loads(v.aerodynamics, 300 / 3.6, WIND_MS, math.pi / 2, "right")
    settings = CaseSettings(train_speed_ms=300 / 3.6, a_q_ms2=0.0, wind_side="right",
                            solver=SolverSettings(method="static"), gravity=H.G)
    with FiveMassCase(v, settings) as fm:
        five_mass = 1 - fm.static_wheel_forces(0.5 * loads, 0.5 * loads)[:, 0] / fm.static_wheel_loads[:, 0]
    return multibody, five_mass, float(loads[5])


@pytest.fixture(scope="module", params=["rigid", "irw"])
def shares(request):
    return {f: _unloading(request.param, f) for f in FACTORS}


@pytest.mark.validation
def test_the_yaw_moment_moves_load_between_the_gears_only(shares):
    mb0, _, _ = shares[0.0]
    for f in FACTORS[1:]:
        mb, _, mz = shares[f]
        assert mz > 3e4 * f                                            # a real yaw moment
        moved = (mb[0] - mb[1]) - (mb0[0] - mb0[1])
        assert moved > 0.01 * f                                        # the front gear unloads more
        assert abs(mb.mean() - mb0.mean()) < 0.02 * moved               # the mean stays
    once = (shares[1.0][0][0] - shares[1.0][0][1]) - (mb0[0] - mb0[1])
    twice = (shares[2.0][0][0] - shares[2.0][0][1]) - (mb0[0] - mb0[1])
    assert twice == pytest.approx(2 * once, rel=0.01)


@pytest.mark.validation
def test_the_yaw_share_agrees_with_the_five_mass_model(shares):
    mb0, fm0, _ = shares[0.0]
    mb1, fm1, _ = shares[1.0]
    moved_mb = (mb1[0] - mb1[1]) - (mb0[0] - mb0[1])
    moved_fm = (fm1[0] - fm1[1]) - (fm0[0] - fm0[1])
    overall = abs(mb0.mean() / fm0.mean() - 1.0)                       # 2.1 % rigid, 6.2 % IRW
    assert abs(moved_mb / moved_fm - 1.0) <= overall + 0.01, (moved_mb, moved_fm, overall)
