"""The multibody car's case: the model contract (``vehicles.contract``) on ``vehicles.multibody.car``.

Start procedure (docs/multibody.md): the equilibrium on the track under gravity and a_q is found with
``SolveStatic`` (the rolling wheelset's creep forces at zero velocity are those of steady running on
straight track); the transient run starts from it under the load history, whose ramp (eq. (10))
starts at zero, so the wheel loads at t = 0 are the static ones (seed Fig. 17). Q0 is the
equilibrium without wind and with a_q = 0, per bogie and side, summed over the bogie's wheelsets.
"""
from __future__ import annotations

import dataclasses
import logging
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

import exudyn as exu

from vehicles.cases import ExudynCase
from vehicles.contract import CaseResult, CaseSettings, SimulationError, windward_lee
from vehicles.multibody import car, views
from vehicles.wheel_rail import geometry, profiles, tables
from vehicles.wheel_rail.element import vehicle_contact_loads, vehicle_contact_states
from vehicles.wheel_rail.fast import OUTPUTS, ElementParameters

log = logging.getLogger(__name__)

_Q_RIGHT = OUTPUTS.index("q_right")
_N_RIGHT = OUTPUTS.index("n_right")
_Y_RIGHT = OUTPUTS.index("y_right")

_TABLES: dict = {}
"""Contact tables of this process, per profile setup (building one takes about 1-2 s)."""


def _profile(name: str, kind: str, base: Path | None, gauge_side: str):
    if name.lower().endswith((".prw", ".prr")):
        path = Path(name) if base is None else base / name
        return profiles.read_simpack(path, rail_gauge_side=gauge_side), str(path.resolve())
    return profiles.builtin(name), name


def contact_pair_and_table(contact, base: Path | None = None):
    """The wheel-rail pair and contact table of a ``multibody.contact`` block (cached per process).

    Parameters
    ----------
    contact : vehicles.multibody.records.ContactData
        Profiles, setup and the regularisation alpha of eq. (8).
    base : Path, optional
        Folder that relative profile files are resolved against (the vehicle file's).

    Returns
    -------
    (geometry.WheelRailPair, tables.ContactTable)
    """
    wheel, wheel_key = _profile(contact.wheel_profile, "wheel", base, contact.rail_gauge_side)
    rail, rail_key = _profile(contact.rail_profile, "rail", base, contact.rail_gauge_side)
    setup = contact.setup()
    key = (wheel_key, rail_key, contact.rail_gauge_side, setup.track_gauge, setup.flange_back_spacing,
           setup.nominal_radius, setup.rail_inclination, contact.table_alpha)
    if key not in _TABLES:
        pair = geometry.WheelRailPair(wheel, rail, setup)
        _TABLES[key] = (pair, tables.build_table(pair, alpha=contact.table_alpha))
    return _TABLES[key]


def element_parameters(mb, speed_ms: float, running_gear: str | None = None) -> ElementParameters:
    """Contact law parameters of a multibody block at a train speed (``wheels`` from the running gear)."""
    c = mb.contact
    return ElementParameters(speed_ms=speed_ms, friction=c.friction, delta0=c.delta0, damping=c.damping,
                             wheels=running_gear or mb.running_gear, source="vehicle file, multibody.contact")


def wheel_vertical_forces(loads: np.ndarray) -> np.ndarray:
    """Track-frame vertical force Q of each wheel (right, left) from the contact law's outputs.

    Parameters
    ----------
    loads : ndarray, shape (..., 12)
        Law outputs per wheelset (``vehicles.wheel_rail.fast.OUTPUTS``).

    Returns
    -------
    ndarray, shape (..., 2)
        (Q_right, Q_left) [N].
    """
    loads = np.asarray(loads, dtype=float)
    return loads[..., _Q_RIGHT:_Q_RIGHT + 2].copy()


@dataclass(frozen=True)
class WheelContact:
    """Contact of one wheel at one instant (seed Fig. 18), lateral quantities in the vehicle frame (y left).

    Attributes
    ----------
    wheelset : int
        Wheelset index, front to rear.
    side : str
        "windward" or "lee".
    point_track : tuple
        Contact point (y, z) on the track cross-section: y from the track centre line (left
        positive), z from the rail-top plane [m].
    point_wheel : tuple
        Contact point on the wheel profile (s, z) in its profile frame (origin at the tread datum,
        s towards the field side, z = -(r - r0)) [m].
    point_rail : tuple
        Contact point on the rail profile (y, z) in its (canted) profile frame (y towards the field
        side, z up from the rail crown) [m].
    contact_angle : float
        Contact angle, positive when the normal force pushes the wheel towards the track centre [rad].
    rolling_radius : float
        [m].
    penetration : float
        Normal penetration of the contact geometry [m].
    normal_force : float
        Normal force of the contact law [N].
    vertical_force : float
        Track-frame vertical force Q of the wheel [N].
    lateral_force : float
        Track-frame lateral force of the rail on the wheel, towards the lee side positive [N].
    law_point_track : tuple
        The contact point the contact law applies the forces at (y, z) in the same frame: the tabulated
        lateral arm and rolling radius at the wheel's lateral position (docs/contact.md sec. 5) [m].
    law_contact_angle : float
        The tabulated contact angle the law uses [rad]; it differs from ``contact_angle`` (the direct
        geometry of eq. (8) at the actual pose) by the table's interpolation, most in the two-point zones.
    """

    wheelset: int
    side: str
    point_track: tuple
    point_wheel: tuple
    point_rail: tuple
    contact_angle: float
    rolling_radius: float
    penetration: float
    normal_force: float
    vertical_force: float
    lateral_force: float
    law_point_track: tuple
    law_contact_angle: float


class MultibodyCase(ExudynCase):
    """The multibody car of one vehicle for one case.

    Parameters
    ----------
    vehicle : vehicles.records.VehicleData
        The vehicle; the model reads its ``mechanics`` and ``multibody`` blocks.
    settings : CaseSettings
        Train speed (creepages), a_q, wind side, solver settings, g.
    symbolic : bool
        Symbolic (fast) or Python bump-stop user functions.
    backend : {"auto", "compiled", "python"}
        Contact law implementation.
    contact : {"wheel_rail", "linear"}
        The contact element or linear springs in its place (cost reference, not an assessment model).
    running_gear : {"rigid", "irw"}, optional
        Overrides the vehicle file's kind of running gear (comparisons).
    graphics : bool
        Put boxes and cylinders on the bodies (``views.add_graphics``) for Exudyn's renderer and
        ``mbs.SolutionViewer``; the model is the same.
    """

    has_static_path = False
    retries_with_reduced_step = True
    ADAPT_INITIAL_RESIDUAL = False
    """Exudyn's default (True) accepted diverged steps as converged when a wheel crossed the contact-point jump
    of S1002 / UIC 60 within a step (docs/multibody.md sec. 4); with False such a step fails and Exudyn
    halves it."""

    def __init__(self, vehicle, settings: CaseSettings, symbolic: bool = True, backend: str = "auto",
                 contact: str = "wheel_rail", running_gear: str | None = None, graphics: bool = False):
        mb = vehicle.vehicle.multibody
        super().__init__(settings, mb.time_step_s)
        self.mb, self.mech = mb, vehicle.mechanics
        self.sample_period_s = self.time_step_s * max(1, round(mb.output_sample_period_s / self.time_step_s))
        base = Path(vehicle.vehicle_file).parent if vehicle.vehicle_file else None
        self.pair, self.table = contact_pair_and_table(mb.contact, base)
        self.params = element_parameters(mb, settings.train_speed_ms, running_gear)
        self.handles = car.build(self.mbs, self.mech, mb, self.table, self.params, gravity=self.gravity,
                                 symbolic=symbolic, contact=contact, backend=backend)
        self.contact_kind = contact
        h = self.handles
        self.running_gear_positions_m = tuple(float(x) for x in h.bogie_x)
        if graphics:
            views.add_graphics(self.mbs, h, self.mech, mb, self.pair)
        self.mbs.Assemble()
        self.static_settings = self._static_settings()
        self.solve_static(self.static_settings, update_initial_values=True, what="static solution without wind")
        self.static_wheel_forces_ = self._current_wheel_forces()          # (n_ws, 2) right, left
        self.static_wheel_loads = windward_lee(self._per_gear(self.static_wheel_forces_), self.sign)
        car.set_gravity(self.mbs, h, self.sign * settings.a_q_ms2, self.gravity)
        # the start of every transient run: the equilibrium under gravity and a_q, solved once, so that a run is
        # a function of its inputs only (a static solution started from the last one's end would differ in the
        # last bits, and a run near a hard step can amplify such a difference: docs/multibody.md sec. 4)
        self.solve_static(self.static_settings, update_initial_values=True, what="initial static solution")
        self.start_state = self.mbs.systemData.GetSystemState(exu.ConfigurationType.Initial)
        self.last_run = None

    # -- static ----------------------------------------------------------------------------------------
    def _per_gear(self, per_wheelset: np.ndarray) -> np.ndarray:
        """Sum over the wheelsets of each bogie: (..., n_ws, 2) -> (..., 2, 2)."""
        n = self.mb.wheelsets_per_bogie
        return np.stack([per_wheelset[..., g * n:(g + 1) * n, :].sum(axis=-2) for g in range(2)], axis=-2)

    def _contact_now(self):
        """Law outputs and kinematics of every wheelset in the current state."""
        h = self.handles
        if self.contact_kind != "wheel_rail":
            loads = _linear_loads(self.mbs, h.contact, self.mech.contact_distance)
            return np.array(loads), np.zeros((h.n_wheelsets, 12))
        loads = np.array(vehicle_contact_loads(self.mbs, h.contact), dtype=float)
        states = np.array([np.concatenate(s) for s in vehicle_contact_states(self.mbs, h.contact)], dtype=float)
        return loads, states

    def _current_wheel_forces(self) -> np.ndarray:
        loads, _ = self._contact_now()
        q = wheel_vertical_forces(loads)
        if not np.isfinite(q).all():
            raise SimulationError("static solution gave non-finite wheel forces")
        return q

    # -- transient -------------------------------------------------------------------------------------
    def transient(self, history, end_time_s: float) -> CaseResult:
        """Run the car under a load history from its equilibrium on the track under gravity and a_q.

        Parameters
        ----------
        history : wind.loads.LoadHistory
            Half-car loads on a uniform time grid covering [0, end_time_s].
        end_time_s : float
            Simulated time [s].

        Returns
        -------
        CaseResult
            Sampled every ``multibody.output_sample_period_s``; ``wheel_forces`` per wheelset and side.
            A run in which a running gear's windward wheels stay lifted for :data:`LIFT_HOLD_S`, or in
            which the solver fails right after they were, with the lee wheels carrying the gear's load and
            the car body's roll growing, ends there (the car overturns: ``overturned``, the evidence in
            ``diagnostics["overturning"]``), so its time grid is then shorter than ``end_time_s``.

        Raises
        ------
        SimulationError
            The dynamic solver failed without that evidence, or a sample's state is not the car's (non-finite,
            a wheelset off its rails, a running gear unloaded without the evidence): the message names the
            time and what happened.
        """
        mbs, h = self.mbs, self.handles
        car.set_car_loads(mbs, h, np.zeros(6), np.zeros(6))
        for configuration in (exu.ConfigurationType.Initial, exu.ConfigurationType.Current):   # sample 0 reads Current
            mbs.systemData.SetSystemState(self.start_state, configuration=configuration)
        sampler = _Sampler(self, int(round(self.sample_period_s / self.time_step_s)))
        if not sampler.record(0.0):
            raise SimulationError(f"the start state is not the car's: {sampler.failure}")
        mbs.SetPostStepUserFunction(sampler)
        car.set_spin_locks(mbs, h, False)
        self._sampler = sampler
        t0, c0 = time.perf_counter(), time.process_time()
        try:
            self.solve_dynamic(history, end_time_s, h.force_load, h.torque_load, h.bogie_x[0], self.sample_period_s)
            if sampler.failure is not None:        # the sampler stopped a run whose state is not the car's
                raise SimulationError(sampler.failure)
        except SimulationError as err:
            # a fast load (a gust) tips the car over before the lift-off has lasted LIFT_HOLD_S: the solver
            # then finds no equilibrium (its last steps may already hold a diverging state). With the
            # evidence of an overturning just before (windward wheels lifted, the lee wheels carrying the
            # running gear's load, the car body rolling to the lee side), it is the same end: the run is kept
            # up to the last lifted sample. Without that evidence the failure is the run's result
            if sampler.failure is not None:
                raise
            if sampler.stopped_at is None and not sampler.truncate_at_lift_off(OVERTURN_WINDOW_S):
                raise SimulationError(f"{err} (at t = {sampler.solver_time():.4f} s; {sampler.describe_end()})") \
                    from None
            log.info("run ended at t = %.2f s: no equilibrium with the windward wheels lifted (overturning): %s",
                     sampler.stopped_at, err)
        finally:
            mbs.SetPostStepUserFunction(0)
            car.set_spin_locks(mbs, h, True)
        t1, c1 = time.perf_counter(), time.process_time()
        if sampler.stopped_at is not None:
            log.info("run ended at t = %.2f s: overturning (%s)", sampler.stopped_at, sampler.evidence)
        run = sampler.arrays()
        self.last_timing = {"solve_s": t1 - t0, "solve_cpu_s": c1 - c0, "postprocess_s": time.perf_counter() - t1}
        times = self.uniform_time(run["time"], self.sample_period_s)
        forces = wheel_vertical_forces(run["loads"])                                  # (n, n_ws, 2) right, left
        if not np.isfinite(forces).all():
            raise SimulationError("transient run produced non-finite wheel forces")
        self.last_run = dict(run, time=times, forces=forces)
        diagnostics = {"time_step_s": self.time_step_s, "reduced_steps": sampler.reduced_steps,
                       "smallest_step_s": sampler.smallest_step_s}
        if sampler.evidence:
            diagnostics["overturning"] = sampler.evidence
        if sampler.reduced_steps:
            log.info("Exudyn reduced the step %d times (smallest %.3g s) after Newton failures", sampler.reduced_steps,
                     sampler.smallest_step_s)
        return CaseResult(times, np.ascontiguousarray(windward_lee(self._per_gear(forces), self.sign)),
                          self.static_wheel_loads, np.ascontiguousarray(windward_lee(forces, self.sign)),
                          self._channels(run, times), overturned=sampler.stopped_at is not None,
                          diagnostics=diagnostics)

    def _channels(self, run, times) -> dict:
        s = self.sign
        ch = {"car_body_lateral_to_lee_m": s * run["car"][:, 1],
              "car_body_roll_to_lee_rad": -s * run["car"][:, 3],
              "windward_lifted": run["lifted"]}
        yc = -run["lateral_on_track"]
        angle_right = self.table.evaluate_dense(yc, "angle")
        angle_left = self.table.evaluate_dense(-yc, "angle")
        lee, windward = (angle_left, angle_right) if s > 0 else (angle_right, angle_left)
        for k in range(self.handles.n_wheelsets):
            ch[f"wheelset{k + 1}_lateral_to_lee_m"] = s * run["wheelsets"][:, k, 1]
            ch[f"wheelset{k + 1}_lateral_on_track_to_lee_m"] = s * run["lateral_on_track"][:, k]
            ch[f"wheelset{k + 1}_contact_angle_lee_rad"] = lee[:, k]
            ch[f"wheelset{k + 1}_contact_angle_windward_rad"] = windward[:, k]
        return ch

    # -- inspection ------------------------------------------------------------------------------------
    def contact_configuration(self, time_s: float) -> list:
        """Contact of every wheel at a time of the last transient run (seed Fig. 18).

        Parameters
        ----------
        time_s : float
            Time [s]; the nearest output sample is used.

        Returns
        -------
        list of WheelContact
            Per wheelset (front to rear) the windward and the lee wheel.
        """
        if self.last_run is None:
            raise ValueError("no transient run yet: call transient() first")
        run = self.last_run
        i = int(np.argmin(np.abs(run["time"] - time_s)))
        states = self._sampler.states(i)
        out = []
        for k in range(self.handles.n_wheelsets):
            st = states[k]
            pose = (-st[1], self.table.nominal_radius + st[2], st[3], st[5])   # frame C: Y, z, roll, yaw
            per_side = {}
            for side, name, col in ((geometry.RIGHT, "right", 0), (geometry.LEFT, "left", 1)):
                c = self.pair.contact(side, *pose, alpha=self.table.alpha)
                tab = self.table.evaluate(side * pose[0])          # the law's columns at u = s Y
                per_side[name] = WheelContact(
                    wheelset=k, side="", point_track=(-c.y_contact, c.z_contact),
                    point_wheel=(c.s, float(self.pair._wheel_spline(c.s))),
                    point_rail=self._rail_point(abs(c.y_contact), c.z_contact),
                    contact_angle=c.contact_angle, rolling_radius=c.rolling_radius,
                    penetration=c.normal_penetration, normal_force=float(run["loads"][i, k, _N_RIGHT + col]),
                    vertical_force=float(run["forces"][i, k, col]),
                    lateral_force=self.sign * float(run["loads"][i, k, _Y_RIGHT + col]),
                    law_point_track=(st[1] - side * tab["arm"], pose[1] - tab["radius"]),
                    law_contact_angle=tab["angle"])
            order = ("right", "left") if self.sign > 0 else ("left", "right")
            for name, label in zip(order, ("windward", "lee")):
                out.append(dataclasses.replace(per_side[name], side=label))
        return out

    def contact_view(self, time_s: float, wheelset: int) -> dict:
        """Profiles, contact points, angles and forces of one wheelset at a time of the last run
        (``views.contact_view``: plain numbers for ``assessment.plots.multibody``)."""
        if self.last_run is None:
            raise ValueError("no transient run yet: call transient() first")
        return views.contact_view(self, time_s, wheelset)

    def leading_wheelset(self, gear: int) -> int:
        """Index of the leading wheelset of a running gear (contract order, front first)."""
        return views.leading_wheelset(self, gear)

    def _rail_point(self, y_track: float, z_track: float) -> tuple:
        """A right-rail point (distance from the centre line, height above the rail-top plane) in the canted
        rail profile's own frame: the inverse of the placement in ``WheelRailPair``."""
        if not hasattr(self, "_rail_offset"):
            incl = self.pair.setup.rail_inclination
            canted = profiles.cant_rail(self.pair.rail_profile, incl) if incl else self.pair.rail_profile
            self._rail_offset = (float(self.pair.rail_y[0] - canted.y[0]), float(self.pair.rail_z[0] - canted.z[0]))
        dy, dz = self._rail_offset
        return (y_track - dy, z_track - dz)


def _linear_loads(mbs, springs, contact_distance):
    """Cost-reference contact (linear springs): per wheelset 12 outputs with only Q_right, Q_left set,
    Q = F_z / 2 -+ M_x / b from the spring's reaction in the track frame."""
    out = []
    for item in springs:
        f = mbs.GetObjectOutput(item, exu.OutputVariableType.ForceLocal)
        m = mbs.GetObjectOutput(item, exu.OutputVariableType.TorqueLocal)
        row = [0.0] * len(OUTPUTS)
        row[_Q_RIGHT], row[_Q_RIGHT + 1] = -0.5 * f[2] + m[0] / contact_distance, -0.5 * f[2] - m[0] / contact_distance
        out.append(row)
    return out


LIFT_FRACTION = 0.01
"""A running gear's windward wheels count as lifted when their vertical force is below this fraction
of their static value Q0 (dQ/Q0 > 0.99)."""
LEE_LOAD_FRACTION = 0.5
"""... and only while the same gear's lee wheels carry at least this fraction of the gear's static load (windward
plus lee Q0): in an overturning the car's weight moves onto the lee wheels. A gear whose wheels all carry
(almost) nothing has not tipped over: a wheelset has left its rails (a diverging step), which is a failure."""
LIFT_HOLD_S = 0.5
"""A run ends when the windward wheels of a running gear have stayed lifted this long [s], with the car body's
roll to the lee side growing: the car is overturning (no equilibrium exists beyond; the solver diverges about a
second later), and the unloading has been 1 for a full period of the 2 Hz filter, so the filtered unloading
shows it."""


OVERTURN_WINDOW_S = 0.1
"""A solver failure within this time after a sample with a running gear's windward wheels lifted (as above), the
car body's roll to the lee side growing over this time before it, ends the run as overturned (the car tips over
faster than :data:`LIFT_HOLD_S`)."""


def _resample(times: np.ndarray, values: np.ndarray, grid: np.ndarray, nearest: bool = False) -> np.ndarray:
    """Values sampled at ``times`` (increasing) on ``grid``: linear interpolation along the first axis, or
    the nearest sample (flags)."""
    i = np.clip(np.searchsorted(times, grid, side="right") - 1, 0, len(times) - 2)
    w = np.clip((grid - times[i]) / (times[i + 1] - times[i]), 0.0, 1.0)
    if nearest:
        return np.where(w < 0.5, values[i], values[i + 1])
    shape = (-1,) + (1,) * (values.ndim - 1)
    return values[i] * (1.0 - w).reshape(shape) + values[i + 1] * w.reshape(shape)


class _Sampler:
    """Post-step function that keeps the state every ``every`` steps, stops the run at overturning and refuses
    states that are not the car's.

    Per sample it stores the global coordinate vectors and the contact law's outputs (one call of the
    element's ``loads``); the contact kinematics are evaluated after the run (:meth:`arrays`). A sample with a
    non-finite state, a wheelset beyond the contact table's lateral range against its track (off its rails),
    or a running gear whose wheels all carry nothing ends the run with :attr:`failure` set (the case raises a
    SimulationError naming it): such a state comes from a diverging step, never from an overturning. It also
    counts the steps Exudyn reduced below the nominal step after Newton failures (:attr:`reduced_steps`).
    """

    def __init__(self, case: MultibodyCase, every: int):
        self.case, self.every, self.last = case, max(int(every), 1), 0
        self.inv_h = 1.0 / case.time_step_s
        h, mbs = case.handles, case.mbs
        self.mbs = mbs
        self.get_q, self.get_qt = mbs.systemData.GetODE2Coordinates, mbs.systemData.GetODE2Coordinates_t
        index = mbs.GetNodeODE2Index
        self.car_index = index(h.nodes["car_body"])
        self.ws_index = np.array([index(n) for n in h.nodes["wheelsets"]])
        self.tr_index = np.array([index(n) for n in h.nodes["track_bodies"]])
        def references(nodes):
            return np.array([mbs.GetNode(n)["referenceCoordinates"][:3] for n in nodes], dtype=float)
        self.ws_ref, self.tr_ref = references(h.nodes["wheelsets"]), references(h.nodes["track_bodies"])
        # lateral offset wheelset - track body in the reference configuration, and the contact table's range
        self.y_offset = (self.ws_ref[:, 1] - self.tr_ref[:, 1]).tolist()
        self.y_ws = [int(i) + 1 for i in self.ws_index]
        self.y_tr = [int(i) + 1 for i in self.tr_index]
        self.y_max = min(abs(float(case.table.u[0])), abs(float(case.table.u[-1])))
        self.linear = None if case.contact_kind == "wheel_rail" else (h.contact, case.mech.contact_distance)
        if self.linear is None:
            self.vc = h.contact.contact
            self.vc_index = np.concatenate([np.arange(index(n), index(n) + (1 if mbs.GetNode(n)["nodeType"] == "1D"
                                                                             else 6)) for n in h.contact.nodes])
        side = 0 if case.sign > 0 else 1                       # windward wheel: right for wind from the right
        self.windward, self.lee = _Q_RIGHT + side, _Q_RIGHT + 1 - side
        n = case.mb.wheelsets_per_bogie
        self.gears = [range(g * n, (g + 1) * n) for g in range(2)]
        q0 = case.static_wheel_loads
        self.lift_limit = [LIFT_FRACTION * q for q in q0[:, 0]]
        self.gear_load = [float(q0[g].sum()) for g in range(len(q0))]
        self.hold_steps = int(round(LIFT_HOLD_S / case.sample_period_s))
        self.window_samples = max(1, int(round(OVERTURN_WINDOW_S / case.sample_period_s)))
        self.lifted = 0
        self.stopped_at = None
        self.failure = None
        self.evidence = ""
        self.reduced_steps, self.smallest_step_s = 0, case.time_step_s
        self.it = None
        self.times, self.q, self.qt, self.loads, self.lift_flags, self.lifted_gear = [], [], [], [], [], []
        self.roll = []

    def _refuse(self, t: float, q, loads) -> str | None:
        """Why the state at t is not the car's (None: it is)."""
        if not np.isfinite(loads).all():
            return f"the contact forces became non-finite at t = {t:.4f} s (a diverging step)"
        for k, (iw, it, off) in enumerate(zip(self.y_ws, self.y_tr, self.y_offset)):
            dy = q[iw] - q[it] + off
            if abs(dy) > self.y_max:
                return (f"wheelset {k + 1} left its rails at t = {t:.4f} s ({1e3 * dy:.1f} mm against its track, "
                        f"beyond the contact table's +-{1e3 * self.y_max:.0f} mm): a diverging step")
        for g, gear in enumerate(self.gears):
            total = sum(loads[k][self.windward] + loads[k][self.lee] for k in gear)
            if total < LIFT_FRACTION * self.gear_load[g]:
                before = ""
                if self.loads:
                    was = sum(self.loads[-1][k][self.windward] + self.loads[-1][k][self.lee] for k in gear)
                    before = f", {was / 1e3:.1f} kN at t = {self.times[-1]:.4f} s"
                return (f"all wheels of running gear {g + 1} unloaded at t = {t:.4f} s (they carry "
                        f"{total / 1e3:.3g} kN{before}): a wheelset thrown off its rails by a diverging step, "
                        "not an overturning")
        return None

    def record(self, t: float) -> bool:
        q, qt = self.get_q(), self.get_qt()
        if not (np.isfinite(q).all() and np.isfinite(qt).all()):   # before the law, which refuses NaN inputs
            refused = f"the state became non-finite at t = {t:.4f} s (a diverging step)"
        else:
            if self.linear is None:
                loads = self.vc.loads(q[self.vc_index].tolist(), qt[self.vc_index].tolist())
            else:
                loads = _linear_loads(self.case.mbs, *self.linear)
            refused = self._refuse(t, q, loads)
        if refused is not None:
            # at the very end of a real overturning all wheels may be unloaded too, after the evidence
            if not self.truncate_at_lift_off(OVERTURN_WINDOW_S, then=refused):
                self.failure = refused
            return False
        self.times.append(t)
        self.q.append(q)
        self.qt.append(qt)
        self.loads.append(loads)
        self.roll.append(-self.case.sign * float(q[self.car_index + 3]))
        w, lee = self.windward, self.lee
        gear = -1
        for g, (ks, limit) in enumerate(zip(self.gears, self.lift_limit)):
            if (sum(loads[k][w] for k in ks) < limit
                    and sum(loads[k][lee] for k in ks) >= LEE_LOAD_FRACTION * self.gear_load[g]):
                gear = g
                break
        self.lift_flags.append(1.0 if gear >= 0 else 0.0)
        self.lifted_gear.append(gear)
        if gear >= 0:
            self.lifted += 1
            first = len(self.times) - self.lifted
            if self.lifted > self.hold_steps and self.roll[-1] > self.roll[first]:
                self.stopped_at = t
                self.evidence = self._evidence(first, len(self.times) - 1)
                return False
        else:
            self.lifted = 0
        return True

    def _evidence(self, first: int, last: int) -> str:
        g = self.lifted_gear[last]
        lee = sum(self.loads[last][k][self.lee] for k in self.gears[g])
        return (f"windward wheels of running gear {g + 1} lifted (Q < {LIFT_FRACTION:.0%} of Q0) from "
                f"t = {self.times[first]:.2f} s to {self.times[last]:.2f} s, its lee wheels carrying "
                f"{lee / self.gear_load[g]:.0%} of its static load, car-body roll to the lee side growing from "
                f"{1e3 * self.roll[first]:.1f} to {1e3 * self.roll[last]:.1f} mrad")

    def solver_time(self) -> float:
        return float(self.mbs.sys["dynamicSolver"].it.currentTime)

    def describe_end(self) -> str:
        """The last sample before a failure, for its message."""
        if not self.times:
            return "no sample"
        g = [sum(self.loads[-1][k][self.windward] for k in ks) / 1e3 for ks in self.gears]
        return (f"last sample t = {self.times[-1]:.4f} s, windward wheel loads per running gear "
                + ", ".join(f"{x:.1f}" for x in g) + " kN")

    def truncate_at_lift_off(self, window_s: float, then: str = "no equilibrium (solver failure)") -> bool:
        """After a solver failure (or a refused state, ``then``): keep the samples up to the last one with lifted
        windward wheels (lee wheels carrying the gear's load), if it lies within ``window_s`` of the last sample and
        the car body's roll to the lee side grew over the ``window_s`` before it, and mark the run stopped there
        (True); else False."""
        lifted = [i for i, f in enumerate(self.lift_flags) if f and self.times[-1] - self.times[i] <= window_s]
        if not lifted:
            return False
        last = lifted[-1]
        before = max(0, last - self.window_samples)
        if not self.roll[last] > self.roll[before]:
            return False
        first = last
        while first > 0 and self.lift_flags[first - 1]:
            first -= 1
        self.evidence = f"{self._evidence(first, last)}; then {then}"
        keep = last + 1
        for name in ("times", "q", "qt", "loads", "lift_flags", "lifted_gear", "roll"):
            del getattr(self, name)[keep:]
        self.stopped_at = self.times[-1]
        return True

    def __call__(self, mbs, t):
        if self.it is None:
            self.it = mbs.sys["dynamicSolver"].it      # the running solver's iteration data (about 0.3 us a read)
        step = self.it.currentStepSize
        if step < self.case.time_step_s * (1 - 1e-9):
            self.reduced_steps += 1
            self.smallest_step_s = min(self.smallest_step_s, step)
        # a sample at the first step that reaches the next sample time; after a step reduction (a Newton
        # failure: Exudyn halves the step and may keep it) the steps no longer land on the sample grid,
        # so the samples keep their own times and are interpolated onto the grid afterwards (arrays())
        period = self.every * self.case.time_step_s
        if t >= (self.last + 1) * period - 1e-6 * self.case.time_step_s:
            self.last = int(t / period + 1e-6)
            return self.record(t)
        return True

    def arrays(self) -> dict:
        """Per sample: time, car-body and wheelset coordinates, the law's outputs, the lifted flag and each
        wheelset's lateral displacement against its track marker (the law's input disp_y, evaluated here
        with numpy: the track body turns about x only, so disp_y = cos(phi_t) dy + sin(phi_t) dz)."""
        q, qt, loads = np.array(self.q), np.array(self.qt), np.array(self.loads, dtype=float)
        times, lifted = np.array(self.times), np.array(self.lift_flags)
        period = self.every * self.case.time_step_s
        grid = period * np.arange(int(round(times[-1] / period + 1e-9)) + 1)
        if len(grid) != len(times) or np.abs(times - grid).max() > 1e-6 * self.case.time_step_s:
            q, qt, loads = (_resample(times, a, grid) for a in (q, qt, loads))
            lifted = _resample(times, lifted, grid, nearest=True)
            times = grid
        self.q_all, self.qt_all = q, qt
        ws = self.ws_index[:, None] + np.arange(6)
        tr = self.tr_index[:, None] + np.arange(6)
        dy = (self.ws_ref[:, 1] + q[:, ws[:, 1]]) - (self.tr_ref[:, 1] + q[:, tr[:, 1]])
        dz = (self.ws_ref[:, 2] + q[:, ws[:, 2]]) - (self.tr_ref[:, 2] + q[:, tr[:, 2]])
        roll = q[:, tr[:, 3]]
        return {"time": times, "car": q[:, self.car_index:self.car_index + 6], "wheelsets": q[:, ws],
                "loads": loads, "lifted": lifted,
                "lateral_on_track": np.cos(roll) * dy + np.sin(roll) * dz}

    def states(self, i: int) -> np.ndarray:
        """The contact law's inputs (disp, rot, vel, angvel) of every wheelset at sample i, shape (n_ws, 12)."""
        if self.linear is not None:
            return np.zeros((len(self.ws_index), 12))
        q, qt = self.q_all[i, self.vc_index].tolist(), self.qt_all[i, self.vc_index].tolist()
        return np.array([s[0] + s[1] + s[2] + s[3] for s in self.vc.states(q, qt)], dtype=float)
