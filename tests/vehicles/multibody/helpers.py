"""Shared inputs of the multibody tests: the shipped vehicles, cases of them, runs and checks."""
from __future__ import annotations

import dataclasses
import math

import numpy as np

import exudyn as exu
from assessment.settings.resources import data_file
from vehicles.contract import CaseSettings, SolverSettings
from vehicles.multibody.case import MultibodyCase
from vehicles.records import load_vehicle
from wind.histories import steady_history
from wind.histories import time_grid
from wind.loads import LoadHistory, load_ramp

G = 9.81
VEHICLES = {"ice3": "ice3_intermediate.yaml", "dytsi": "dytsi_cooperrider.yaml", "ngt": "ngt_like_intermediate.yaml"}


def vehicle(name: str, **multibody_changes):
    """A shipped vehicle, optionally with fields of its multibody block replaced."""
    v = load_vehicle(data_file("vehicles", VEHICLES[name]))
    if multibody_changes:
        mb = dataclasses.replace(v.vehicle.multibody, **multibody_changes)
        v = dataclasses.replace(v, vehicle=dataclasses.replace(v.vehicle, multibody=mb))
    return v


def with_contact(v, **changes):
    """The vehicle with fields of its multibody.contact block replaced."""
    mb = v.vehicle.multibody
    mb = dataclasses.replace(mb, contact=dataclasses.replace(mb.contact, **changes))
    return dataclasses.replace(v, vehicle=dataclasses.replace(v.vehicle, multibody=mb))


def case(v, train_speed_kmh=300.0, a_q_ms2=0.0, wind_side="right", solver=None, **options):
    """A MultibodyCase of a vehicle (the caller closes it)."""
    settings = CaseSettings(train_speed_ms=train_speed_kmh / 3.6, a_q_ms2=a_q_ms2, wind_side=wind_side,
                            solver=solver or SolverSettings(method="transient"), gravity=G)
    return MultibodyCase(v, settings, **options)


def ramped(whole_car_loads, end_time_s, step_s, t0=2.0):
    """A load history of constant whole-car loads (track frame) applied with the ramp of eq. (10)."""
    t = time_grid(end_time_s, step_s)
    return LoadHistory.from_uniform(t, np.outer(load_ramp(t, t0), np.asarray(whole_car_loads, dtype=float)))


def steady_wind(v, c, wind_speed_ms, end_time_s, train_speed_kmh=300.0):
    """Steady wind from the right at 90 deg on the vehicle's coefficients, ramped (eq. 10)."""
    t = time_grid(end_time_s, c.time_step_s)
    return steady_history(v.aerodynamics, train_speed_kmh / 3.6, wind_speed_ms, math.pi / 2, t, 2.0, "right")


def _rot(c):
    a, b, g = c
    ca, sa, cb, sb, cg, sg = math.cos(a), math.sin(a), math.cos(b), math.sin(b), math.cos(g), math.sin(g)
    return np.array([[cb * cg, -cb * sg, sb], [sa * sb * cg + ca * sg, -sa * sb * sg + ca * cg, -sa * cb],
                     [-ca * sb * cg + sa * sg, ca * sb * sg + sa * cg, ca * cb]])


def node_position(c, node):
    """Current position of a node [m]."""
    return np.asarray(c.mbs.GetNodeOutput(node, exu.OutputVariableType.Position))


def aero_point(c):
    """Current (y, z) of the car-body point the aerodynamic resultant acts at (rail level below the car's
    middle in the reference attitude, moving with the car body) [m]."""
    node = c.handles.nodes["car_body"]
    coords = np.asarray(c.mbs.GetNodeOutput(node, exu.OutputVariableType.Coordinates))
    reference_z = float(c.mbs.GetNode(node)["referenceCoordinates"][2])
    point = node_position(c, node) + _rot(coords[3:]) @ np.array([0.0, 0.0, -reference_z])
    return point[1], point[2]


def lee_rail_moments(c, whole_car_loads):
    """Roll moments about the lee rail (x axis through y = lee b/2, z = 0) in the current state [N m].

    Computed here from node positions and the element's own outputs, independently of the model's
    assembly: gravity (with a_q) at the displaced centres of gravity of every vehicle body, the
    aerodynamic resultant at its (displaced) body point and its torque, and the contact loads of
    every wheelset (force and moment about the wheelset centre, rotated from the track-body frame).

    Returns
    -------
    dict
        ``applied`` (gravity + aerodynamics), ``overturning`` (aerodynamic and a_q parts only),
        ``contact``, ``residual`` = applied + contact.
    """
    mbs, h, mech, mb = c.mbs, c.handles, c.mech, c.mb
    y_lee = c.sign * 0.5 * mech.contact_distance
    a_y = c.sign * c.settings.a_q_ms2

    def moment(point, force):
        return (point[1] - y_lee) * force[2] - point[2] * force[1]

    def position(node):
        return np.asarray(mbs.GetNodeOutput(node, exu.OutputVariableType.Position))

    masses = [(h.nodes["car_body"], mech.car_body.mass)] + [(n, mech.bogie.mass) for n in h.nodes["bogies"]] \
        + [(n, mb.wheelset.mass) for n in h.nodes["wheelsets"]]
    grav = sum(moment(position(n), m * np.array([0.0, a_y, -G])) for n, m in masses)
    grav_aq = sum(moment(position(n), m * np.array([0.0, a_y, 0.0])) for n, m in masses)
    loads = np.asarray(whole_car_loads, dtype=float)
    y_p, z_p = aero_point(c)
    aero = moment((0.0, y_p, z_p), loads[:3]) + loads[3]
    contact = 0.0
    law = c.handles.contact.contact
    from vehicles.wheel_rail.element import _node_coordinates
    q, qt = _node_coordinates(mbs, c.handles.contact.nodes, exu.ConfigurationType.Current)
    for k, out in enumerate(law.loads(q, qt)):
        rot_t = _rot(np.asarray(mbs.GetNodeOutput(h.nodes["track_bodies"][k], exu.OutputVariableType.Coordinates))[3:])
        f, m = rot_t @ np.asarray(out[:3]), rot_t @ np.asarray(out[3:6])
        contact += moment(position(h.nodes["wheelsets"][k]), f) + m[0]
    return {"applied": grav + aero, "overturning": aero + grav_aq, "contact": contact,
            "residual": grav + aero + contact}
