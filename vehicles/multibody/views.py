"""What a user sees of the multibody car: plain data for the figures, and graphics for Exudyn's own viewer.

* :func:`contact_view`: the wheel and rail profiles of one wheelset in the track cross-section as the
  wheelset sits at an instant of the last run, with the contact points, angles and forces of
  ``MultibodyCase.contact_configuration`` (seed Fig. 18);
* :func:`end_view`: the end-view outlines and motions of the car body, bogie frames, wheels and track
  bodies of the leading running gear from Exudyn's coordinates solution file of a run (the animation of
  ``assessment.plots.multibody``);
* :func:`add_graphics`: boxes and cylinders on the bodies, so that ``mbs.SolutionViewer`` shows the car
  (``MultibodyCase(..., graphics=True)`` adds them before the system is assembled).

Everything returned is numbers and arrays (no Exudyn objects): the figures are drawn in
``assessment/plots/``, which never imports Exudyn. Lateral positions are in the vehicle frame
(docs/nomenclature.md: y to the left, z up from the rail-top plane).

The drawing dimensions of :class:`ViewGeometry` are for pictures only: the model has no outlines, only
masses, inertias, heights and spacings (which the outlines are placed by).
"""
from __future__ import annotations

import csv
import json
import math
import os
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from vehicles.wheel_rail import geometry


@dataclass(frozen=True)
class ViewGeometry:
    """Outline dimensions of the drawn bodies [m] (pictures only; not model data).

    Attributes
    ----------
    car_body_width, car_body_floor, car_body_roof : float
        Width of the car body, height of its floor and its roof above the rail-top plane.
    bogie_frame_height : float
        Height of the bogie frame's outline (its width is the primary spacing plus ``bogie_frame_overhang``
        on each side).
    bogie_frame_overhang : float
    wheel_width : float
        Width of a wheel seen from the end (its rim).
    rail_height, rail_head_width : float
    sleeper_length, sleeper_height : float
    car_body_overhang : float
        Car body beyond each bogie centre (its length is twice the bogie semi-spacing plus twice this).
    axle_radius : float
    """

    car_body_width: float = 2.95
    car_body_floor: float = 1.15
    car_body_roof: float = 3.9
    bogie_frame_height: float = 0.30
    bogie_frame_overhang: float = 0.25
    wheel_width: float = 0.135
    rail_height: float = 0.172
    rail_head_width: float = 0.072
    sleeper_length: float = 2.6
    sleeper_height: float = 0.22
    car_body_overhang: float = 3.4
    axle_radius: float = 0.08


# -- contact (seed Fig. 18) ---------------------------------------------------------------------------------
PROFILE_STEP = 0.2e-3
"""Spacing of the drawn profile points along the profile [m] (the contact geometry uses 0.05 mm)."""


def _pose(case, i: int, wheelset: int) -> dict:
    """The wheelset's pose against its track body at sample i: the contact law's inputs."""
    st = case._sampler.states(i)[wheelset]      # (disp, rot, vel, angvel) in the track marker frame
    return {"lateral_m": float(st[1]), "height_m": float(case.table.nominal_radius + st[2]),
            "roll_rad": float(st[3]), "yaw_rad": float(st[5])}


def resample(points: np.ndarray, step: float = PROFILE_STEP) -> np.ndarray:
    """A polyline's points at equal arc-length spacing (keeps its first and last point).

    Parameters
    ----------
    points : ndarray, shape (m, 2)
        Points in order along the curve.
    step : float
        Spacing along the curve [m].

    Returns
    -------
    ndarray, shape (k, 2)
    """
    points = np.asarray(points, dtype=float)
    arc = np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(points, axis=0).T))])
    at = np.append(np.arange(0.0, arc[-1], step), arc[-1])
    return np.column_stack([np.interp(at, arc, points[:, 0]), np.interp(at, arc, points[:, 1])])


def wheel_profile_in_track(pair, side: int, lateral_m: float, height_m: float, roll_rad: float) -> np.ndarray:
    """Points (y, z) of one wheel's profile in the track cross-section at a wheelset pose.

    Parameters
    ----------
    pair : vehicles.wheel_rail.geometry.WheelRailPair
        Profiles and setup.
    side : int
        ``geometry.RIGHT`` (+1) or ``geometry.LEFT`` (-1).
    lateral_m : float
        Lateral displacement of the wheelset centre, vehicle frame (y to the left) [m].
    height_m : float
        Height of the axle above the rail-top plane [m].
    roll_rad : float
        Roll angle, positive raising the left wheel [rad].

    Returns
    -------
    ndarray, shape (m, 2)
        (y, z) [m], from the flange back to the field side of the wheel, every :data:`PROFILE_STEP`
        along the profile.

    Notes
    -----
    A wheel point at profile coordinate s (towards the field side, from the tread datum) and profile
    height w(s) (= r0 - r) lies in the wheelset's frame at y_w = -side (d + s), z_w = -r0 + w(s), d the
    tread datums' half distance; rotated by the roll angle phi about x and moved to the wheelset
    centre: y = y_c + y_w cos(phi) - z_w sin(phi), z = z_c + y_w sin(phi) + z_w cos(phi). The section
    is the vertical plane through the axle (the yaw angle, about a milliradian, is not drawn).
    """
    wheel = pair.wheel
    s, w = resample(np.column_stack([wheel.y, wheel.z])).T
    r0 = pair.setup.nominal_radius
    y_w = -side * (pair.setup.datum_half_distance + s)
    z_w = -r0 + w
    c, sn = math.cos(roll_rad), math.sin(roll_rad)
    return np.column_stack([lateral_m + y_w * c - z_w * sn, height_m + y_w * sn + z_w * c])


def rail_profile_in_track(pair, side: int) -> np.ndarray:
    """Points (y, z) of one rail's surface in the track cross-section (vehicle frame) [m], gauge side first,
    every :data:`PROFILE_STEP` along the profile."""
    y, z = resample(np.column_stack([pair.rail_y, pair.rail_z])).T
    return np.column_stack([-side * y, z])


def _wheel_dict(w, side: int) -> dict:
    """A WheelContact as plain numbers; the normal of the rail on the wheel as a unit vector (y, z)."""
    towards_centre = 1.0 if side == geometry.RIGHT else -1.0    # +y for the right wheel
    gamma = w.contact_angle
    return {"side": w.side, "rail": "right" if side == geometry.RIGHT else "left",
            "point_m": [float(v) for v in w.point_track],
            "point_wheel_profile_m": [float(v) for v in w.point_wheel],
            "point_rail_profile_m": [float(v) for v in w.point_rail],
            "contact_angle_rad": float(gamma),
            "normal": [towards_centre * math.sin(gamma), math.cos(gamma)],
            "rolling_radius_m": float(w.rolling_radius), "penetration_m": float(w.penetration),
            "normal_force_n": float(w.normal_force), "vertical_force_n": float(w.vertical_force),
            "lateral_force_to_lee_n": float(w.lateral_force),
            "law_point_m": [float(v) for v in w.law_point_track], "law_contact_angle_rad": float(w.law_contact_angle)}


def contact_view(case, time_s: float, wheelset: int) -> dict:
    """Profiles, contact points, contact angles and forces of one wheelset at an instant (seed Fig. 18).

    Parameters
    ----------
    case : vehicles.multibody.case.MultibodyCase
        A case after a transient run (the instant must lie in its last run).
    time_s : float
        Time [s]; the nearest output sample is used.
    wheelset : int
        Wheelset index, front to rear.

    Returns
    -------
    dict
        ``time_s`` (of the sample), ``wheelset``, ``lee_sign`` (+1: the lee side is +y), ``pose``
        (the wheelset against its track body: ``lateral_m``, ``height_m``, ``roll_rad``, ``yaw_rad``),
        ``profile_step_m`` and ``wheels``: per side (windward, lee) the drawn ``wheel_profile_m`` and
        ``rail_profile_m`` ((y, z) lists), the contact ``point_m``, ``contact_angle_rad`` and ``normal``
        (unit vector of the rail's force on the wheel), the forces and the contact law's own point and
        angle (``contact_configuration``'s fields).
    """
    config = case.contact_configuration(time_s)
    i = int(np.argmin(np.abs(case.last_run["time"] - time_s)))
    pose = _pose(case, i, wheelset)
    wheels = {}
    for w in (c for c in config if c.wheelset == wheelset):
        windward_right = case.sign > 0                          # wind from the right: the right wheels
        side = geometry.RIGHT if (w.side == "windward") == windward_right else geometry.LEFT
        data = _wheel_dict(w, side)
        data["wheel_profile_m"] = wheel_profile_in_track(case.pair, side, pose["lateral_m"], pose["height_m"],
                                                         pose["roll_rad"]).tolist()
        data["rail_profile_m"] = rail_profile_in_track(case.pair, side).tolist()
        wheels[w.side] = data
    return {"time_s": float(case.last_run["time"][i]), "wheelset": int(wheelset), "lee_sign": float(case.sign),
            "pose": pose, "profile_step_m": PROFILE_STEP, "wheels": wheels,
            "profiles": {"wheel": case.mb.contact.wheel_profile, "rail": case.mb.contact.rail_profile}}


def leading_wheelset(case, gear: int) -> int:
    """Index of the leading wheelset (the first in the direction of travel) of a running gear."""
    return int(next(k for k, g in enumerate(case.handles.gear_of_wheelset) if g == gear))


# -- Exudyn's viewer ---------------------------------------------------------------------------------------
def _outlines(mech, mb, pair, geo: ViewGeometry) -> dict:
    """Per kind of body the boxes of its outline in its body frame: (centre (x, y, z), size (x, y, z)) [m].

    The car body spans floor to roof, the bogie frame sits at its centre of gravity and spans the primary
    stage, a wheelset is its axle and two wheels (cylinders along y, drawn here by their bounding boxes),
    a track body two rail heads and a sleeper below the rail-top plane.
    """
    h_car = mech.car_body.height_cog
    length = 2.0 * mech.bogie_semi_spacing + 2.0 * geo.car_body_overhang
    bogie_width = 2.0 * (mech.primary.lateral_semi_spacing + geo.bogie_frame_overhang)
    bogie_length = 2.0 * mb.semi_wheelbase + 1.0
    r0 = pair.setup.nominal_radius
    d = pair.setup.datum_half_distance
    wheel_y = d + 0.5 * geo.wheel_width - 0.03         # the tread datum lies 30-40 mm inside the rim's outer face
    rail_y = 0.5 * pair.setup.track_gauge + 0.5 * geo.rail_head_width
    return {
        "car_body": [((0.0, 0.0, 0.5 * (geo.car_body_floor + geo.car_body_roof) - h_car),
                      (length, geo.car_body_width, geo.car_body_roof - geo.car_body_floor))],
        "bogie": [((0.0, 0.0, 0.0), (bogie_length, bogie_width, geo.bogie_frame_height))],
        "wheelset": [((0.0, 0.0, 0.0), (2.0 * geo.axle_radius, 2.0 * (d - 0.05), 2.0 * geo.axle_radius))]
        + [((0.0, side * wheel_y, 0.0), (2.0 * r0, geo.wheel_width, 2.0 * r0)) for side in (1.0, -1.0)],
        "track": [((0.0, side * rail_y, -0.5 * geo.rail_height), (0.3, geo.rail_head_width, geo.rail_height))
                  for side in (1.0, -1.0)]
        + [((0.0, 0.0, -geo.rail_height - 0.5 * geo.sleeper_height), (0.3, geo.sleeper_length, geo.sleeper_height))],
    }


def _bodies(handles) -> list:
    """(kind, name, body number, node number) of every drawn body, front to rear per kind."""
    h = handles
    out = [("car_body", "car body", h.car_body, h.nodes["car_body"])]
    out += [("bogie", f"bogie frame {g + 1}", b, n) for g, (b, n) in enumerate(zip(h.bogies, h.nodes["bogies"]))]
    out += [("wheelset", f"wheelset {k + 1}", b, n) for k, (b, n) in enumerate(zip(h.wheelsets, h.nodes["wheelsets"]))]
    out += [("track", f"track body {k + 1}", b, n)
            for k, (b, n) in enumerate(zip(h.track_bodies, h.nodes["track_bodies"]))]
    return out


def add_graphics(mbs, handles, mech, mb, pair, geometry: ViewGeometry | None = None) -> None:
    """Boxes and cylinders on the car's bodies, so that Exudyn's renderer and ``mbs.SolutionViewer`` show it.

    Parameters
    ----------
    mbs : exudyn.MainSystem
        The system, before ``Assemble``.
    handles : vehicles.multibody.build.MultibodyHandles
    mech : vehicles.records.VehicleMechanics
    mb : vehicles.multibody.records.MultibodyData
    pair : vehicles.wheel_rail.geometry.WheelRailPair
        Gauge, tread datums, nominal radius.
    geometry : ViewGeometry, optional
        Drawing dimensions.

    Notes
    -----
    The graphics change nothing in the model (masses, inertias and the contact are as built); they are
    the same outlines :func:`end_view` draws, with the wheels as cylinders.
    """
    import exudyn.graphics as gr

    geo = geometry or ViewGeometry()
    outlines = _outlines(mech, mb, pair, geo)
    colours = {"car_body": gr.color.lightgrey, "bogie": gr.color.steelblue, "wheelset": gr.color.darkgrey,
               "track": gr.color.brown}
    for kind, _, body, _ in _bodies(handles):
        boxes = outlines[kind]
        if kind == "wheelset":
            axle, *wheels = boxes
            data = [gr.Cylinder(pAxis=[0.0, -0.5 * axle[1][1], 0.0], vAxis=[0.0, axle[1][1], 0.0],
                                radius=geo.axle_radius, color=colours[kind], nTiles=16)]
            data += [gr.Cylinder(pAxis=[0.0, c[1] - 0.5 * size[1], 0.0], vAxis=[0.0, size[1], 0.0],
                                 radius=0.5 * size[2], color=gr.color.grey, nTiles=32) for c, size in wheels]
        else:
            data = [gr.Brick(centerPoint=list(c), size=list(size), color=colours[kind]) for c, size in boxes]
        mbs.SetObjectParameter(body, "VgraphicsData", data)


def _rectangle(centre, size) -> np.ndarray:
    """Corners (y, z) of a box's end view, closed."""
    y, z = centre[1], centre[2]
    hy, hz = 0.5 * size[1], 0.5 * size[2]
    return np.array([[y - hy, z - hz], [y + hy, z - hz], [y + hy, z + hz], [y - hy, z + hz], [y - hy, z - hz]])


def read_solution_file(path) -> dict:
    """Exudyn's coordinates solution file (text) as arrays.

    Returns
    -------
    dict
        ``time_s`` (n,), ``ode2`` (n, n_ODE2) the ODE2 coordinates (displacements from the reference
        configuration), ``columns_exported`` (Exudyn's sizes [nODE2, nVel2, nAcc2, nODE1, nVel1,
        nAlgebraic, nData]).
    """
    from exudyn.utilities import LoadSolutionFile

    sol = LoadSolutionFile(str(path), verbose=False)
    data = np.atleast_2d(np.asarray(sol["data"], dtype=float))
    n2 = int(sol["columnsExported"][0])
    return {"time_s": data[:, 0].copy(), "ode2": data[:, 1:1 + n2].copy(),
            "columns_exported": [int(v) for v in sol["columnsExported"]]}


def end_view(case, solution_file, gear: int = 0, geometry: ViewGeometry | None = None) -> dict:
    """End-view outlines and motions of one running gear's bodies from a solution file of a run.

    Parameters
    ----------
    case : vehicles.multibody.case.MultibodyCase
        The case whose transient run wrote the file (for its bodies' coordinate indices and references).
    solution_file : str or Path
        Exudyn's coordinates solution file (``case.solution_file``).
    gear : int
        The running gear drawn (its bogie frame, leading wheelset and that wheelset's track body, with
        the car body).
    geometry : ViewGeometry, optional
        Drawing dimensions.

    Returns
    -------
    dict
        ``time_s`` (n,); ``bodies``: per body ``name``, ``kind``, ``outline`` (list of closed polygons
        (y, z) in the body frame [m]), ``reference`` (y, z) of its node [m] and ``motion`` (n, 3): its
        lateral and vertical displacement [m] and roll angle [rad] from the reference; ``lee_sign``.
        Lateral positions in the vehicle frame (y left).
    """
    geo = geometry or ViewGeometry()
    sol = read_solution_file(solution_file)
    outlines = _outlines(case.mech, case.mb, case.pair, geo)
    mbs, h = case.mbs, case.handles
    ws = leading_wheelset(case, gear)
    chosen = {("car_body", 0), ("bogie", gear), ("wheelset", ws), ("track", ws)}
    counters, bodies = {}, []
    for kind, name, _, node in _bodies(h):
        index = counters[kind] = counters.get(kind, -1) + 1
        if (kind, index) not in chosen:
            continue
        i0 = mbs.GetNodeODE2Index(node)
        ref = mbs.GetNode(node)["referenceCoordinates"]
        motion = sol["ode2"][:, [i0 + 1, i0 + 2, i0 + 3]]
        bodies.append({"name": name, "kind": kind, "outline": [_rectangle(c, size) for c, size in outlines[kind]],
                       "reference": (float(ref[1]), float(ref[2])), "motion": motion})
    order = ("track", "wheelset", "bogie", "car_body")
    bodies.sort(key=lambda b: order.index(b["kind"]))
    return {"time_s": sol["time_s"], "bodies": bodies, "lee_sign": float(case.sign)}


# -- the contact view's numbers in files (drawn by assessment.plots.multibody) ----------------------------------

SIDES = ("windward", "lee")
CURVES = ("wheel_profile_m", "rail_profile_m")
"""The curves of a wheel in a contact view (lists of (y, z) points), written as CSV rows."""


def save_contact_data(view: dict, csv_path, extra: dict | None = None) -> tuple[Path, Path]:
    """Write a contact view's drawn numbers: curves and points as CSV, scalars as JSON beside it.

    Parameters
    ----------
    view : dict
        ``vehicles.multibody.views.contact_view``'s result.
    csv_path : str or Path
        The CSV file; the JSON file has the same name with ``.json``.
    extra : dict, optional
        More scalars for the title (e.g. ``gear``, ``unloading_filtered``, ``wind_speed_ms``).

    Returns
    -------
    (Path, Path)
        The CSV and the JSON file.

    Notes
    -----
    CSV columns ``side, item, y_m, z_m``: ``item`` is ``wheel_profile`` or ``rail_profile`` (one row per
    drawn point) or ``contact_point``, ``law_contact_point`` (one row each).
    """
    csv_path = Path(csv_path)
    rows = []
    for side in SIDES:
        w = view["wheels"][side]
        for key in CURVES:
            rows += [(side, key[:-2], y, z) for y, z in w[key]]
        rows.append((side, "contact_point", *w["point_m"]))
        rows.append((side, "law_contact_point", *w["law_point_m"]))
    scalars = {k: v for k, v in view.items() if k != "wheels"}
    scalars["wheels"] = {side: {k: v for k, v in view["wheels"][side].items() if k not in CURVES}
                         for side in SIDES}
    scalars.update(extra or {})
    json_path = csv_path.with_suffix(".json")
    # each file complete or absent (an interrupted point leaves no half file), the JSON first: a CSV has its JSON
    tmp = json_path.with_name(f".{json_path.name}.tmp")
    tmp.write_text(json.dumps(scalars, indent=1) + "\n", encoding="utf-8")
    os.replace(tmp, json_path)
    tmp = csv_path.with_name(f".{csv_path.name}.tmp")
    with tmp.open("w", newline="", encoding="utf-8") as f:
        out = csv.writer(f)
        out.writerow(("side", "item", "y_m", "z_m"))
        out.writerows((s, i, f"{y:.9g}", f"{z:.9g}") for s, i, y, z in rows)
    os.replace(tmp, csv_path)
    return csv_path, json_path


def load_contact_data(csv_path) -> dict:
    """A contact view as :func:`save_contact_data` wrote it (the form ``assessment.plots.multibody.plot_contact_view``
    draws)."""
    csv_path = Path(csv_path)
    view = json.loads(csv_path.with_suffix(".json").read_text(encoding="utf-8"))
    curves = {side: {key: [] for key in CURVES} for side in SIDES}
    with csv_path.open(newline="", encoding="utf-8") as f:
        for row in csv.DictReader(f):
            key = f"{row['item']}_m"
            if key in CURVES:
                curves[row["side"]][key].append((float(row["y_m"]), float(row["z_m"])))
    for side in SIDES:
        view["wheels"][side].update(curves[side])
    return view
