"""Exudyn force elements of the wheel-rail contact (docs/contact.md sec. 8).

* The vehicle element (:func:`add_vehicle_contact`): the contact of all wheelsets of a vehicle as
  one ``ObjectGenericODE2`` over the nodes of their track bodies, wheelsets and optional spin
  nodes; its user functions are the compiled ``_contact_c.VehicleContact`` or its Python twin
  :class:`vehicles.wheel_rail.vehicle_element.VehicleContact` (the same element, slower).
* The connector element (:func:`add_wheelset_contact`): one wheelset, a ``RigidBodySpringDamper``
  between a track marker (at the nominal axle height r0 above the rail-top plane of the track
  body) and the wheelset centre, whose ``springForceTorqueUserFunction`` receives the relative
  displacement, rotation, velocity and angular velocity in the track marker frame and returns the
  *spring force* convention of Exudyn, i.e. the negative of the force and moment acting on the
  wheelset.

This is the only module of :mod:`vehicles.wheel_rail` that imports exudyn.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import NamedTuple

import numpy as np
import exudyn as exu

from .fast import ElementParameters, make_evaluator, resolve_backend
from .tables import ContactTable


@dataclass(frozen=True)
class ContactHandles:
    """Exudyn items of one wheelset contact element.

    Attributes
    ----------
    connector : int
        Object number of the RigidBodySpringDamper.
    evaluate : callable
        The pure contact function (see :func:`vehicles.wheel_rail.fast.make_evaluator`).
    user_function : callable
        The Python user function installed on the connector (keep a reference).
    """

    connector: int
    evaluate: object
    user_function: object


def make_user_function(evaluate):
    """Wrap a contact function into Exudyn's springForceTorqueUserFunction signature.

    Parameters
    ----------
    evaluate : callable
        ``evaluate(disp, rot, vel, angvel)`` returning force and moment on the wheelset.

    Returns
    -------
    callable
        ``UF(mbs, t, itemNumber, displacement, rotation, velocity, angularVelocity, stiffness,
        damping, rotJ0, rotJ1, offset) -> [6]`` returning minus the load on the wheelset. For the
        compiled evaluator this is its own C method (no Python frame per call).
    """
    compiled_uf = getattr(evaluate, "user_function", None)
    if compiled_uf is not None:
        return compiled_uf

    def uf(mbs, t, itemNumber, displacement, rotation, velocity, angularVelocity,
           stiffness, damping, rotJ0, rotJ1, offset):
        f = evaluate(displacement, rotation, velocity, angularVelocity)
        return [-f[0], -f[1], -f[2], -f[3], -f[4], -f[5]]

    return uf


def add_wheelset_contact(mbs, track_body: int, wheelset_body: int, table: ContactTable,
                         params: ElementParameters, track_position=(0.0, 0.0, 0.0),
                         backend: str = "auto") -> ContactHandles:
    """Add the contact element of one wheelset.

    Parameters
    ----------
    mbs : exudyn.MainSystem
        System to add to.
    track_body, wheelset_body : int
        Object numbers of the (moving) track body and the wheelset body.
    table : ContactTable
        Contact table of the profile pair.
    params : ElementParameters
        Speed, friction, damping, wheel type.
    track_position : sequence of float
        Position of the track centre line on the rail-top plane in the track body frame [m].
    backend : {"auto", "compiled", "python"}
        Contact law implementation (see :func:`vehicles.wheel_rail.fast.make_evaluator`).

    Returns
    -------
    ContactHandles
    """
    evaluate = make_evaluator(table, params, backend)
    uf = make_user_function(evaluate)
    pos0 = [track_position[0], track_position[1], track_position[2] + table.nominal_radius]
    con = mbs.CreateRigidBodySpringDamper(
        itemNumbers=[track_body, wheelset_body], localPosition0=pos0, localPosition1=[0.0, 0.0, 0.0],
        stiffness=np.zeros((6, 6)), damping=np.zeros((6, 6)), useIntrinsicFormulation=False,
        springForceTorqueUserFunction=uf, show=False)
    return ContactHandles(con, evaluate, uf)


def connector_state(mbs, handles: ContactHandles, configuration=None):
    """Relative displacement, rotation, velocity and angular velocity of the element (J0 frame)."""
    cfg = configuration or exu.ConfigurationType.Current
    out = []
    ovt_all = exu.OutputVariableType
    for ovt in (ovt_all.DisplacementLocal, ovt_all.Rotation, ovt_all.VelocityLocal,
                ovt_all.AngularVelocityLocal):
        out.append(list(mbs.GetObjectOutput(handles.connector, ovt, configuration=cfg)))
    return out


class WheelLoads(NamedTuple):
    """Per-wheel forces of one wheelset [N] (outputs 6 to 11 of the contact law).

    ``normal_*``: normal contact forces N; ``vertical_*``: Q, the track-frame z force of the wheel
    on the wheelset (the wheel load of the crosswind criterion); ``lateral_*``: Y, the track-frame
    y force (to the left) of the wheel on the wheelset.
    """

    normal_right: float
    normal_left: float
    vertical_right: float
    vertical_left: float
    lateral_right: float
    lateral_left: float


def wheel_loads(mbs, handles: ContactHandles) -> WheelLoads:
    """Current per-wheel forces of the connector element: N, Q and Y of the right and left wheel.

    The fields are the normal forces, then Q, then Y, each (right, left).
    """
    f = handles.evaluate(*connector_state(mbs, handles))
    return WheelLoads(*f[6:12])


@dataclass(frozen=True)
class VehicleContactHandles:
    """Exudyn items of the contact of several wheelsets in one element.

    Attributes
    ----------
    item : int
        Object number of the ObjectGenericODE2.
    nodes : list
        Node numbers of the element, in coordinate order.
    contact : object
        Its user-function object: the compiled ``_contact_c.VehicleContact`` or its Python twin
        :class:`vehicles.wheel_rail.vehicle_element.VehicleContact` (same interface: ``loads``,
        ``states``, ``calls``, ``jacobian_calls``, ``n_wheelsets``).
    backend : str
        ``"compiled"`` or ``"python"``.
    """

    item: int
    nodes: list
    contact: object
    backend: str


def add_vehicle_contact(mbs, pairs, table: ContactTable, params: ElementParameters,
                        track_position=(0.0, 0.0, 0.0), backend: str = "auto") -> VehicleContactHandles:
    """Add the contact of several wheelsets (e.g. all of a car) as one element.

    One ``ObjectGenericODE2`` over the nodes of all track bodies and wheelsets, whose force user
    function evaluates every wheelset in one call (the interface cost is paid once per vehicle,
    see docs/contact.md sec. 10) and whose Jacobian user function is the element's own central
    differences. With the compiled law the user functions are the compiled ``VehicleContact``;
    without it (``backend="python"``, no compiler, or ``CROSSWIND_CONTACT_BACKEND=python``) they
    are its Python twin: the same element, slower.

    Parameters
    ----------
    mbs : exudyn.MainSystem
        System to add to.
    pairs : sequence of (int or None, int) or (int or None, int, int or None)
        Per wheelset (track body, wheelset body) or (track body, wheelset body, spin node): object
        numbers of the bodies; track None: the track is the ground (the rail-top plane z = 0 under
        the wheelset's reference position). Bodies must have NodeRigidBodyRxyz nodes with zero
        reference rotation. ``spin node``: None, or the number of a node with one ODE2 coordinate
        (``Node1D`` or a one-coordinate ``NodeGenericODE2``), the wheelset's spin perturbation
        angle [rad] about the axle (the track marker's y axis); its velocity is the spin rate
        omega_y of the law, and the law's pitch moment acts on it instead of on the wheelset body.
        The model builder must then fix the wheelset body's pitch (its relative pitch rate no
        longer enters the law) and give the spin node its inertia (e.g. ``RotationalMass1D`` with
        the wheelset's I_yy). The angle grows without bound in flange contact (pure rolling on a
        larger mean radius), which is why it must not be the pitch angle of an Rxyz body.
    table, params, track_position, backend
        As for :func:`add_wheelset_contact`.

    Returns
    -------
    VehicleContactHandles
    """
    from exudyn.itemInterface import ObjectGenericODE2
    kind = resolve_backend(backend)
    vc, nodes = make_vehicle_contact(mbs, pairs, table, params, track_position, kind)
    # the element's own Jacobian (central differences per wheelset): with Exudyn's numerical
    # Jacobian of a GenericODE2 the solver failed on the lateral-load case of the test model
    item = mbs.AddObject(ObjectGenericODE2(nodeNumbers=nodes, massMatrix=exu.MatrixContainer(),
                                           forceUserFunction=vc, jacobianUserFunction=vc.jacobian))
    return VehicleContactHandles(item, nodes, vc, kind)


def make_vehicle_contact(mbs, pairs, table: ContactTable, params: ElementParameters,
                         track_position=(0.0, 0.0, 0.0), backend: str = "auto") -> tuple[object, list]:
    """The ``VehicleContact`` of ``pairs`` and its node list, without adding an item.

    ``backend`` chooses the compiled class or its Python twin
    (:func:`vehicles.wheel_rail.fast.resolve_backend`).

    Returns
    -------
    (VehicleContact, list)
        The force/Jacobian user-function object and the node numbers in coordinate order.
    """
    nodes, offsets, layout = [], {}, []
    n_coords = 0

    def spin_of(node):
        nonlocal n_coords
        if node is None:
            return -1
        node = int(node)
        info = mbs.GetNode(node)
        n_node = len(np.atleast_1d(info["referenceCoordinates"]))
        if info["nodeType"] not in ("1D", "GenericODE2") or n_node != 1:
            raise ValueError(f"spin node {node}: needs one ODE2 coordinate (Node1D or a one-coordinate "
                             f"NodeGenericODE2), found {info['nodeType']} with {n_node}")
        if node in offsets:
            raise ValueError(f"spin node {node}: used twice (one spin node per wheelset)")
        nodes.append(node)
        offsets[node] = n_coords
        n_coords += 1
        return offsets[node]

    def node_of(body):
        nonlocal n_coords
        node = int(mbs.GetObject(body)["nodeNumber"])   # NodeIndex compares by identity
        info = mbs.GetNode(node)
        if info["nodeType"] != "RigidBodyRxyz":
            raise ValueError(f"body {body}: the vehicle contact element needs NodeRigidBodyRxyz nodes, "
                             f"found {info['nodeType']}")
        ref = [float(v) for v in info["referenceCoordinates"]]
        if any(abs(v) > 0.0 for v in ref[3:]):
            raise ValueError(f"body {body}: reference rotation must be zero, found {ref[3:]}")
        if node not in offsets:
            nodes.append(node)
            offsets[node] = n_coords
            n_coords += 6
        return offsets[node], ref[:3]

    marker = [float(track_position[0]), float(track_position[1]),
              float(track_position[2]) + table.nominal_radius]
    kind = resolve_backend(backend)
    law = make_evaluator(table, params, kind)   # stateless: one for all wheelsets
    for pair in pairs:
        if len(pair) not in (2, 3):
            raise ValueError(f"a pair is (track, wheelset) or (track, wheelset, spin_node), got {pair!r}")
        track, wheelset = pair[0], pair[1]
        ow, pw = node_of(wheelset)
        # a ground track: its frame at rail level on the centre line under the wheelset's reference
        ot, pt = (-1, [pw[0], 0.0, 0.0]) if track is None else node_of(track)
        os_ = spin_of(pair[2] if len(pair) == 3 else None)
        layout.append({"track": ot, "wheelset": ow, "spin": os_, "track_ref": pt, "wheelset_ref": pw,
                       "marker": marker})
    if kind == "compiled":
        from . import _contact_c
        return _contact_c.VehicleContact([law] * len(layout), layout, n_coords), nodes
    from .vehicle_element import VehicleContact
    return VehicleContact([law] * len(layout), layout, n_coords), nodes


def _node_coordinates(mbs, nodes, configuration):
    q, qt = [], []
    for n in nodes:     # a one-coordinate node returns a float
        q += np.atleast_1d(mbs.GetNodeOutput(n, exu.OutputVariableType.Coordinates,
                                             configuration=configuration)).tolist()
        qt += np.atleast_1d(mbs.GetNodeOutput(n, exu.OutputVariableType.Coordinates_t,
                                              configuration=configuration)).tolist()
    return q, qt


def vehicle_contact_loads(mbs, handles: VehicleContactHandles, configuration=None) -> list:
    """Per wheelset the 12 outputs of the law (:data:`vehicles.wheel_rail.fast.OUTPUTS`).

    The load on the wheelset (track frame), the normal forces (N_right, N_left), the vertical
    forces (Q_right, Q_left) and the lateral forces (Y_right, Y_left) of its wheels.
    """
    cfg = configuration or exu.ConfigurationType.Current
    return handles.contact.loads(*_node_coordinates(mbs, handles.nodes, cfg))


def vehicle_contact_states(mbs, handles: VehicleContactHandles, configuration=None) -> list:
    """Per wheelset the law's inputs [disp, rot, vel, angvel] (wheelset against its track marker).

    With a spin node, ``angvel[1]`` is the spin node's velocity.
    """
    cfg = configuration or exu.ConfigurationType.Current
    return handles.contact.states(*_node_coordinates(mbs, handles.nodes, cfg))
