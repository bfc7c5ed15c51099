"""The multibody car in its rigid limit against a moment balance about the lee rail written here.

With every suspension and track stiffness raised 1000x, the car is a rigid vehicle on its wheel-rail contacts:
its windward wheel loads follow from the balance of moments about the lee contact line, with the bodies at their
design positions moved by the wheelsets' lateral shift, the aerodynamic loads at rail level below the car's middle
(moving with it), the lee wheels' moments about the common axis and the lateral rail forces acting at the
contact points' heights. The contact points are the ones the car reports (its contact table at each wheelset's
shift). That balance uses none of the model's body positions.

What it explains: the balance with the nominal contact points (+-b/2 = +-0.75 m, no shift) puts dQ/Q0 0.02-0.03
lower (the car's critical wind 1.8-3.0 % higher) than the car computes, because under wind the wheelsets slide
about 5 mm to the lee side, the lee contacts move about 20 mm inboard to the flange root and the windward ones
outboard: the lever of the weight about the lee contact line shrinks by 3-4 %. With the reported points the gap
closes to the stiffened car's remaining flexibility, which shrinks like 1/stiffness (checked: 100x and 1000x).

The equilibria are static solutions (spin locked) reached by load steps of 2 m/s of wind: a balance holds for any
equilibrium, so the rolling steady state is not needed here.
"""
from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from tests.vehicles.multibody import helpers as H
from vehicles.multibody import build as car
from vehicles.multibody.case import wheel_vertical_forces
from vehicles.wheel_rail.fast import OUTPUTS
from wind.loads import steady_loads

WINDS_MS = (12.0, 24.0, 30.0)
"""Wind speeds checked (dQ/Q0 0.25, 0.55, 0.71 at 300 km/h)."""
_Y_RIGHT = OUTPUTS.index("y_right")


def stiffened(record, factor):
    """A record with every ``stiffness`` / ``torsional_stiffness`` in it (nested records included, except the
    contact, the bodies and the wheelset) times ``factor``."""
    changes = {}
    for f in dataclasses.fields(record):
        value = getattr(record, f.name)
        if f.name in ("stiffness", "torsional_stiffness"):
            changes[f.name] = value * factor
        elif dataclasses.is_dataclass(value) and f.name not in ("contact", "wheelset", "car_body", "bogie"):
            changes[f.name] = stiffened(value, factor)
    return dataclasses.replace(record, **changes)


def _equilibria(gear: str, factor: float) -> dict:
    """Per wind speed of :data:`WINDS_MS`: the car's dQ/Q0 and the balance's, the nominal balance's, and the
    lateral force check."""
    v0 = H.vehicle("ice3")
    mech, mb = stiffened(v0.mechanics, factor), stiffened(v0.vehicle.multibody, factor)
    mb = dataclasses.replace(mb, running_gear=gear)
    v = dataclasses.replace(v0, vehicle=dataclasses.replace(v0.vehicle, mechanics=mech, multibody=mb))
    c = H.case(v)
    out = {}
    try:
        h = c.handles
        nodes = [h.nodes["car_body"]] + h.nodes["bogies"] + h.nodes["wheelsets"]
        masses = [mech.car_body.mass] + [mech.bogie.mass] * 2 + [mb.wheelset.mass] * h.n_wheelsets
        design = [np.asarray(c.mbs.GetNode(n)["referenceCoordinates"][1:3], dtype=float) for n in nodes]
        q0 = c.static_wheel_forces_[:, 0].sum()                    # windward = right (wind from the right)
        weight = sum(masses) * H.G
        for wind in np.arange(2.0, max(WINDS_MS) + 0.1, 2.0):      # load steps: each solve starts from the last
            loads = steady_loads(v.aerodynamics, 300 / 3.6, wind, math.pi / 2, "right")   # whole car, rail level
            car.set_car_loads(c.mbs, h, loads / 2, loads / 2)
            c.solve_static(c.static_settings, update_initial_values=True)
            if wind not in WINDS_MS:
                continue
            law, states = c._contact_now()
            q = wheel_vertical_forces(law)                          # (n_ws, 2): right (windward), left (lee)
            lateral = law[:, _Y_RIGHT:_Y_RIGHT + 2]
            shift = states[:, 1]                                    # each wheelset's lateral shift on its track
            # the reported contact points (the law's, from the contact table at the wheelset's shift)
            y_w, y_l, z_w, z_l = [], [], [], []
            for st in states:
                centre_z = c.table.nominal_radius + st[2]
                right, left = c.table.evaluate(-st[1]), c.table.evaluate(st[1])
                y_w.append(st[1] - right["arm"])
                z_w.append(centre_z - right["radius"])
                y_l.append(st[1] + left["arm"])
                z_l.append(centre_z - left["radius"])
            y_w, y_l, z_w, z_l = map(np.array, (y_w, y_l, z_w, z_l))
            axis = float(y_l.mean())                                # the lee contact line (z = 0)
            # the rigid car moves with its wheelsets' lateral shift (their roll of 0.2-0.3 mrad on the contacts'
            # own compliance, as stiff as the stiffened springs, is not carried over to the bodies)
            s = float(shift.mean())
            gravity = sum(m * H.G * (axis - (y + s)) for m, (y, _) in zip(masses, design))
            aero = loads[3] + (s - axis) * loads[2]                 # (Mx; Fy acts at rail level, z = 0)
            lee = float(np.sum((y_l - axis) * q[:, 1]))
            rail_lateral = -float(np.sum(z_w * lateral[:, 0] + z_l * lateral[:, 1]))
            windward = (gravity + aero + lee + rail_lateral) / float(np.mean(axis - y_w))
            half_b = 0.5 * mech.contact_distance
            nominal = (weight * half_b - half_b * loads[2] + loads[3]) / (2 * half_b)
            out[wind] = {"car": 1 - q[:, 0].sum() / q0, "balance": 1 - windward / q0, "nominal": 1 - nominal / q0,
                         "lateral_sum": float(lateral.sum()), "side_force": float(loads[1]),
                         "shift_m": s, "lee_inboard_m": half_b - axis}
    finally:
        c.close()
    return out


@pytest.fixture(scope="module", params=["rigid", "irw"])
def limits(request):
    return {factor: _equilibria(request.param, factor) for factor in (100.0, 1000.0)}


@pytest.mark.validation
def test_rigid_limit_matches_the_balance_with_the_reported_contact_points(limits):
    """At 1000x the car and the balance agree within 5e-4 in dQ/Q0 (seen: 3e-5 to 2.8e-4). Where the gap at 100x
    is the flexibility's (2.2e-3 to 3.4e-3 at dQ/Q0 0.55 and 0.71) it shrinks at least fivefold (seen: 8-100x), as
    the remaining flexibility does; the remainder of 1-3e-4 at dQ/Q0 0.25 (1.2e-3 at 100x) is not explained by it
    and is left as the tolerance's part (it is 1 % of what the contact points' shift makes, the next test)."""
    stiff, softer = limits[1000.0], limits[100.0]
    for wind in WINDS_MS:
        gap = abs(stiff[wind]["car"] - stiff[wind]["balance"])
        assert gap < 5e-4, (wind, stiff[wind])
        if wind >= 24.0:
            assert gap < abs(softer[wind]["car"] - softer[wind]["balance"]) / 5, (wind, stiff[wind], softer[wind])
        # the rails hold the side force (a statics check of the contact forces the balance uses)
        assert stiff[wind]["lateral_sum"] == pytest.approx(-stiff[wind]["side_force"], rel=1e-4)


@pytest.mark.validation
def test_the_nominal_contact_points_explain_why_the_car_lies_below_the_simple_balance(limits):
    """With +-b/2 and no shift the balance misses by 0.02-0.03 in dQ/Q0 (4 % at dQ/Q0 0.7): the wheelsets run
    about 5 mm to the lee side and the lee contacts 20-23 mm inboard at the flange root (dQ/Q0 0.55 and 0.71)."""
    stiff = limits[1000.0]
    for wind in WINDS_MS[1:]:
        r = stiff[wind]
        assert 0.02 < r["car"] - r["nominal"] < 0.04, r
        assert 4e-3 < r["shift_m"] < 6e-3 and 0.015 < r["lee_inboard_m"] < 0.025, r

