"""Quasi-static crosswind model: the equilibrium of car body, bogies and wheelsets, pure numpy.

The bodies and suspension data of the five-mass model (``mechanics`` block, docs/five-mass.md), solved
for directly: small displacements of the car body (lateral, vertical, roll, and the rigid-body pitch
and yaw that share the loads between the running gears) and of the two bogies (lateral, vertical,
roll); the wheelsets are fixed to the track. Each suspension stage of a running gear is lumped as in
the five-mass model (lateral 2 n k_y, vertical 2 n k_z, roll 2 n k_z b^2, the anti-roll bar in
parallel with the secondary roll stiffness), with the bump stops as piecewise-linear characteristics.
Besides the linear stiffness, the equilibrium keeps the first-order terms of the forces that are not
small, the weight carried by the vertical springs and the aerodynamic loads, acting at displaced
points (the "m g y" terms of the displaced centres of gravity; gravity tilted by a_q). The wheel loads
follow from the moment balance of each wheelset about the rail-level point below it. The derivation
is written out in docs/quasi-static.md.

The model has a static path only; :class:`QuasiStaticCase` implements the model contract
(``vehicles.contract``) and refuses transient runs with :class:`NoTransientPathError`.
"""
from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from vehicles.characteristics import hinge_terms
from vehicles.contract import CaseResult, CaseSettings, SimulationError, windward_lee

N_DOF = 11
"""Unknowns: car body (y, z, roll, pitch, yaw), front bogie (y, z, roll), rear bogie (y, z, roll)."""
CAR_Y, CAR_Z, CAR_ROLL, CAR_PITCH, CAR_YAW = range(5)
DOF_NAMES = ("car_y_m", "car_z_m", "car_roll_rad", "car_pitch_rad", "car_yaw_rad",
             "front_bogie_y_m", "front_bogie_z_m", "front_bogie_roll_rad",
             "rear_bogie_y_m", "rear_bogie_z_m", "rear_bogie_roll_rad")
MAX_ITERATIONS = 60
"""Active-set steps on the piecewise-linear characteristics before the solve is given up."""


class NoTransientPathError(SimulationError):
    """The quasi-static model has no transient path: it is assessed by its static path only."""


@dataclass(frozen=True)
class _Body:
    """A body of the model: where its centre of gravity is and which unknowns move it."""

    x: float
    height: float
    y: int | None = None
    z: int | None = None
    roll: int | None = None
    pitch: int | None = None
    yaw: int | None = None

    def point_rows(self, point) -> np.ndarray:
        """Rows (lateral, vertical, roll) of the small displacement of a body point, shape (3, 11).

        For a point at r = point - centre of gravity: dy = y + yaw r_x - roll r_z,
        dz = z + roll r_y - pitch r_x (small Rxyz rotations, as the five-mass model's bodies).
        """
        rows = np.zeros((3, N_DOF))
        if self.y is None:          # a wheelset: fixed to the track
            return rows
        rx, ry, rz = point[0] - self.x, point[1], point[2] - self.height
        rows[0, self.y], rows[1, self.z], rows[2, self.roll] = 1.0, 1.0, 1.0
        rows[0, self.roll], rows[1, self.roll] = -rz, ry
        if self.yaw is not None:
            rows[0, self.yaw], rows[1, self.pitch] = rx, -rx
        return rows

    def unit(self, name: str) -> np.ndarray:
        """Row selecting one of the body's unknowns (zero for a fixed body)."""
        row = np.zeros(N_DOF)
        index = getattr(self, name)
        if index is not None:
            row[index] = 1.0
        return row


@dataclass(frozen=True)
class _Stops:
    """All bump stops, written as hinges: the one form the solver needs.

    A stop's deflection is v = row @ q (positive: +y for lateral stops, extension for vertical ones);
    its force has the sign of a spring force (``vehicles.characteristics.bump_stop_force``: a sum of
    hinges c_k max(v - g_+ - d_k, 0) - c_k max(-v - g_- - d_k, 0)) and acts as -force on the upper
    body, +force on the lower one, along the stop's axis. Hinge h of a stop has the row
    s_h = sign_h * row (sign +1 on the side beyond ``clearance_positive``, -1 beyond
    ``clearance_negative``), the start e_h = clearance + d_k >= 0 and the slope change c_h; then the
    generalized forces of all stops are S^T (c * max(S q - e, 0)) and their tangent S^T diag(c active) S,
    with "active" the hinges passed (S q > e).
    """

    rows: np.ndarray             # (n_stops, 11) deflection rows of the stops
    hinge_rows: np.ndarray       # (n_hinges, 11) S
    hinge_start: np.ndarray      # (n_hinges,) e [m]
    hinge_slope: np.ndarray      # (n_hinges,) c [N/m]
    hinge_to_stop: np.ndarray    # (n_stops, n_hinges): stop force = hinge_to_stop @ (c * max(S q - e, 0))

    @classmethod
    def build(cls, entries) -> "_Stops":
        rows, hinge_rows, start, slope, owner = [], [], [], [], []
        for index, (row, data) in enumerate(entries):
            rows.append(row)
            for side, clearance in ((1.0, data.clearance_positive), (-1.0, data.clearance_negative)):
                if clearance is None:
                    continue
                for d, c in hinge_terms(data.deflection, data.force):
                    hinge_rows.append(side * np.asarray(row))
                    start.append(clearance + d)
                    slope.append(c)
                    owner.append((index, side))
        to_stop = np.zeros((len(rows), len(owner)))
        for h, (index, side) in enumerate(owner):
            to_stop[index, h] = side
        return cls(np.array(rows).reshape(-1, N_DOF), np.array(hinge_rows).reshape(-1, N_DOF), np.array(start),
                   np.array(slope), to_stop)

    def linearise(self, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Generalized forces of all stops at q, shape (11,), and the active pattern of the hinges."""
        opening = self.hinge_rows @ q - self.hinge_start
        active = opening > 0.0
        return self.hinge_rows.T @ (self.hinge_slope * np.where(active, opening, 0.0)), active

    def piece(self, active: np.ndarray) -> tuple[np.ndarray | float, np.ndarray | float]:
        """The stop forces on the segments of the pattern ``active`` as T q - o: the tangent T = S_a^T diag(c_a)
        S_a, shape (11, 11), and the offset o = S_a^T (c_a e_a), shape (11,)."""
        if not active.any():
            return 0.0, 0.0
        s, c = self.hinge_rows[active], self.hinge_slope[active]
        return (s.T * c) @ s, s.T @ (c * self.hinge_start[active])

    def forces(self, q: np.ndarray) -> np.ndarray:
        """Force of every stop at q [N], with the sign of a spring force."""
        opening = self.hinge_rows @ q - self.hinge_start
        return self.hinge_to_stop @ (self.hinge_slope * np.maximum(opening, 0.0))


@dataclass(frozen=True)
class QuasiStaticState:
    """An equilibrium of the quasi-static model.

    Attributes
    ----------
    q : ndarray, shape (11,)
        Displacements of the centres of gravity [m] and rotations [rad], order :data:`DOF_NAMES`.
    stop_forces : ndarray
        Force of every bump stop [N] (order of ``QuasiStaticModel.stop_names``).
    wheel_forces : ndarray, shape (2, 2)
        Vertical wheel-rail force per running gear (front, rear) and side (right y < 0, left y > 0),
        summed over the wheelsets of the running gear [N].
    iterations : int
        Newton steps on the piecewise-linear characteristic.
    """

    q: np.ndarray
    stop_forces: np.ndarray
    wheel_forces: np.ndarray
    iterations: int


class QuasiStaticModel:
    """The equilibrium equations of one vehicle, assembled once (see the module docstring).

    Parameters
    ----------
    mech : vehicles.records.VehicleMechanics
        Masses, geometry, suspension (the vehicle file's ``mechanics`` block).
    gravity : float
        g [m/s^2].

    Notes
    -----
    The unknowns q solve (K - G - G_a(F) + K_s) q = A R + a_y m_y - f_s with K the suspension stiffness,
    G the first-order terms of the preload (weight) in the vertical springs, G_a those of the
    aerodynamic force acting at the displaced car body, K_s and f_s the bump stops on their current
    segment, A the map of the aerodynamic resultant R = (Fx, Fy, Fz, Mx, My, Mz) about the rail-level
    point below the middle of the car, and a_y m_y the lateral part of the tilted gravity; see
    docs/quasi-static.md.
    """

    def __init__(self, mech, gravity: float = 9.81):
        self.mech, self.gravity = mech, float(gravity)
        a = float(mech.bogie_semi_spacing)
        self.gear_x = (a, -a)
        self.car = _Body(0.0, mech.car_body.height_cog, CAR_Y, CAR_Z, CAR_ROLL, CAR_PITCH, CAR_YAW)
        self.bogies = [_Body(x, mech.bogie.height_cog, 5 + 3 * i, 6 + 3 * i, 7 + 3 * i)
                       for i, x in enumerate(self.gear_x)]
        self.wheelsets = [_Body(x, mech.wheelset.height_cog) for x in self.gear_x]
        self.secondary_preload = 0.5 * mech.car_body.mass * gravity                 # per running gear [N]
        self.primary_preload = self.secondary_preload + mech.bogie.mass * gravity    # per running gear [N]
        K = np.zeros((N_DOF, N_DOF))
        G = np.zeros((N_DOF, N_DOF))
        stops, self.stop_names = [], []
        self.primary_rows = []
        for i, x in enumerate(self.gear_x):
            for name, stage, lower, upper, preload, extra_roll in (
                    ("primary", mech.primary, self.wheelsets[i], self.bogies[i], self.primary_preload, 0.0),
                    ("secondary", mech.secondary, self.bogies[i], self.car, self.secondary_preload,
                     mech.anti_roll_bar.torsional_stiffness)):
                n, b = stage.elements_per_side, stage.lateral_semi_spacing
                k = np.array([2 * n * stage.lateral.stiffness, 2 * n * stage.vertical.stiffness,
                              2 * n * stage.vertical.stiffness * b * b + extra_roll])
                point = np.array([x, 0.0, stage.height])
                rows = upper.point_rows(point) - lower.point_rows(point)
                K += rows.T @ (k[:, None] * rows)
                G += self._preload_terms(lower, upper, point, rows, preload)
                if name == "primary":
                    self.primary_rows.append((rows, k))
                gear = ("front", "rear")[i]
                if stage.vertical_bump_stop is not None:
                    for side in (-1.0, 1.0):
                        p = np.array([x, side * b, stage.height])
                        stops.append(((upper.point_rows(p) - lower.point_rows(p))[1], stage.vertical_bump_stop))
                        self.stop_names.append(f"{gear}_{name}_vertical_{'right' if side < 0 else 'left'}")
                if stage.lateral_bump_stop is not None:
                    stops.append((rows[0], stage.lateral_bump_stop))
                    self.stop_names.append(f"{gear}_{name}_lateral")
        self.stiffness = K
        self.preload_terms = G
        self.stops = _Stops.build(stops)
        self.stop_sides = np.array([_stop_lateral_position(n, mech) for n in self.stop_names], dtype=float)
        self.stop_gear = np.array([0 if n.startswith("front") else 1 for n in self.stop_names], dtype=int)
        self.stop_is_primary = np.array(["_primary_" in n for n in self.stop_names], dtype=bool)
        self.stop_is_lateral = np.array([n.endswith("_lateral") for n in self.stop_names], dtype=bool)
        h_c = mech.car_body.height_cog
        h_r = h_c if mech.drag_reaction_height is None else mech.drag_reaction_height
        self.load_map = np.zeros((N_DOF, 6))      # generalized forces of the resultant (Fx, Fy, Fz, Mx, My, Mz)
        self.load_map[CAR_Y, 1] = 1.0
        self.load_map[CAR_Z, 2] = 1.0
        self.load_map[CAR_ROLL, [1, 3]] = (h_c, 1.0)
        self.load_map[CAR_PITCH, [0, 4]] = (-h_r, 1.0)
        self.load_map[CAR_YAW, 5] = 1.0
        self.aero_arm = h_c            # the load point (rail level below the car's middle) lies h_c below the CoG
        self.drag_arm = h_r
        lateral = np.zeros(N_DOF)      # generalized forces of a unit lateral gravity component
        lateral[CAR_Y] = mech.car_body.mass
        for body in self.bogies:
            lateral[body.y] = mech.bogie.mass
        self.lateral_mass = lateral
        # wheel_forces is linear in (q, stop forces, a_y): its matrices, read off once (exact for a linear map)
        n_stops = len(self.stop_names)
        self.wheel_constant = self.wheel_forces(np.zeros(N_DOF), np.zeros(n_stops), 0.0).ravel()
        self.wheel_by_q = np.column_stack([self.wheel_forces(e, np.zeros(n_stops), 0.0).ravel() - self.wheel_constant
                                           for e in np.eye(N_DOF)])
        self.wheel_by_stops = np.array([self.wheel_forces(np.zeros(N_DOF), e, 0.0).ravel() - self.wheel_constant
                                        for e in np.eye(n_stops)]).reshape(n_stops, 4).T
        self.wheel_by_lateral_gravity = (self.wheel_forces(np.zeros(N_DOF), np.zeros(n_stops), 1.0).ravel()
                                         - self.wheel_constant)
        self.base_matrix = self.stiffness - self.preload_terms
        # stable without the bump stops (they only add stiffness: positive slopes) and without wind: every
        # eigenvalue of the stiffness minus the weight terms has a positive real part
        self.stability_margin = float(np.linalg.eigvals(self.base_matrix).real.min())
        self.latest_q = None
        """The latest equilibrium of a case of this vehicle (a start for the next case's first solve)."""

    @staticmethod
    def _preload_terms(lower: _Body, upper: _Body, point: np.ndarray, rows: np.ndarray, preload: float):
        """First-order generalized forces of the preload N of a lumped vertical spring, as a matrix.

        The element pushes the upper body up and the lower body down with N in the design position.
        Displaced, (i) the force follows the element's mid-frame, rotated by the mean roll of the two
        bodies (the five-mass model's intrinsic formulation), which gives a lateral component -N
        (roll_l + roll_u)/2 on the upper body; and (ii) it acts at the mid-point of the two displaced
        attachment points, which moves the lever arms about the centres of gravity. Products of N with
        displacements are kept, everything of second order is dropped (docs/quasi-static.md).
        """
        G = np.zeros((N_DOF, N_DOF))
        mid_roll = 0.5 * (upper.unit("roll") + lower.unit("roll"))
        v_y = rows[0]
        for body, sign, half in ((upper, 1.0, -0.5), (lower, -1.0, 0.5)):
            if body.y is None:
                continue
            r_z = point[2] - body.height
            own_y = body.point_rows(point)[0] - body.unit("y")        # lateral motion of its point by rotation
            G[body.y] += -sign * preload * mid_roll
            G[body.roll] += sign * preload * (own_y + half * v_y) + sign * preload * r_z * mid_roll
            if body.yaw is not None:
                G[body.yaw] += -sign * (point[0] - body.x) * preload * mid_roll
        return G

    # -- solving -----------------------------------------------------------------------------------
    def solve(self, resultant: ArrayLike, lateral_gravity: float, start: np.ndarray | None = None) -> QuasiStaticState:
        """Equilibrium under the aerodynamic resultant and the tilted gravity.

        Parameters
        ----------
        resultant : array_like, shape (6,)
            (Fx, Fy, Fz, Mx, My, Mz) about the rail-level point below the middle of the car, track
            frame (``vehicles.loading.resultant_loads``) [N, N m].
        lateral_gravity : float
            a_y, the lateral component of the tilted gravity (0, a_y, -g) [m/s^2].
        start : ndarray, optional
            Displacements to start from (a previous equilibrium: its active set of bump-stop segments
            is usually the new one, so one linear solve and one check suffice). The result does not
            depend on it, not even in the last bit: it is the linear solve of its own pattern.

        Returns
        -------
        QuasiStaticState

        Raises
        ------
        vehicles.contract.SimulationError
            When the equations are singular (the vehicle has no stable equilibrium, e.g. a weight
            term larger than the suspension's roll stiffness) or the iteration does not converge.

        Notes
        -----
        Active-set iteration on the piecewise-linear characteristics: with the segment of every
        bump-stop characteristic fixed, the equations are linear and solved exactly; the segments are
        then read off the solution, and the iteration ends when they no longer change (the solution
        then satisfies the piecewise-linear equations exactly, to round-off). When a new segment
        pattern does not lower the residual, the step is halved (a damped Newton step on the
        piecewise-linear residual), which ends cycling between patterns.
        """
        load = np.asarray(resultant, dtype=float)
        if load.shape != (6,) or not math.isfinite(float(load @ load)):
            raise SimulationError(f"the quasi-static model needs six finite resultant loads, got {load!r}")
        if self.stability_margin <= 0.0:
            raise SimulationError("the vehicle has no stable quasi-static equilibrium: the weight terms exceed the "
                                  "suspension stiffness (smallest eigenvalue of the stiffness minus the weight "
                                  f"terms {self.stability_margin:.3g})")
        rhs = self.load_map @ load + lateral_gravity * self.lateral_mass
        matrix = self.base_matrix.copy()
        matrix[CAR_ROLL, CAR_ROLL] -= self.aero_arm * load[2]      # lift acting at the displaced load point
        matrix[CAR_YAW, CAR_ROLL] += self.drag_arm * load[0]       # drag (Fx) and its reaction, displaced
        stops = self.stops
        q = np.zeros(N_DOF) if start is None else np.array(start, dtype=float)
        generalized, active = stops.linearise(q)
        r = rhs - matrix @ q - generalized
        for steps in range(1, MAX_ITERATIONS + 1):  # noqa: B007 (the count is returned)
            tangent, offset = stops.piece(active)
            try:
                target = np.linalg.solve(matrix + tangent, rhs + offset)   # exact on this pattern
            except np.linalg.LinAlgError:
                raise SimulationError("the quasi-static equilibrium equations are singular (no stable "
                                      "equilibrium: the weight terms exceed the suspension stiffness?)") from None
            scale, norm = 1.0, float(r @ r)
            while True:
                trial = target if scale == 1.0 else q + scale * (target - q)
                g_t, a_t = stops.linearise(trial)
                r_t = rhs - matrix @ trial - g_t
                same = a_t.tobytes() == active.tobytes()
                if (scale == 1.0 and same) or float(r_t @ r_t) < norm or scale < 1e-6:
                    break          # same segments: the linear solve was exact; else a lower residual
                scale *= 0.5
            q, active, r = trial, a_t, r_t
            if same and scale == 1.0:
                break
        else:
            raise SimulationError(f"the quasi-static equilibrium did not converge in {MAX_ITERATIONS} steps")
        if not math.isfinite(float(q @ q)):
            raise SimulationError("the quasi-static equilibrium is not finite")
        force = stops.forces(q)
        wheel = self.wheel_constant + self.wheel_by_q @ q + self.wheel_by_stops @ force \
            + lateral_gravity * self.wheel_by_lateral_gravity
        return QuasiStaticState(q, force, wheel.reshape(2, 2), steps)

    # -- wheel loads -------------------------------------------------------------------------------
    def wheel_forces(self, q: np.ndarray, stop_forces: np.ndarray, lateral_gravity: float) -> np.ndarray:
        """Vertical wheel forces (gear, (right, left)) from the balance of each fixed wheelset [N].

        The forces on wheelset i: the primary suspension at the mid-point of its displaced attachment
        points (its preload, rotated by half the bogie roll, plus its deflection forces), the primary
        roll torque, the primary bump stops, and the wheelset's weight (tilted by a_q); the rails react
        them with the lateral force and the two vertical wheel forces b apart, so Q_left + Q_right is
        their vertical sum and (b/2)(Q_left - Q_right) balances their moment about the rail-level
        point below the wheelset.
        """
        mech, g = self.mech, self.gravity
        out = np.empty((2, 2))
        n_p, h_p, h_w = self.primary_preload, mech.primary.height, mech.wheelset.height_cog
        m_w, b = mech.wheelset.mass, mech.contact_distance
        for i, bogie in enumerate(self.bogies):
            rows, k = self.primary_rows[i]
            v = rows @ q
            mine = (self.stop_gear == i) & self.stop_is_primary
            lateral_stop = float(stop_forces[mine & self.stop_is_lateral].sum())
            vertical = mine & ~self.stop_is_lateral
            roll_b = q[bogie.roll]
            marker_y = (bogie.point_rows(np.array([self.gear_x[i], 0.0, h_p]))[0] @ q)
            f_y = -n_p * 0.5 * roll_b - k[0] * v[0] - lateral_stop      # on the bogie
            f_z = n_p - k[1] * v[1] - float(stop_forces[vertical].sum())
            moment = (-0.5 * marker_y * n_p + h_p * f_y + k[2] * v[2]
                      + float(self.stop_sides[vertical] @ stop_forces[vertical]) - h_w * m_w * lateral_gravity)
            total = f_z + m_w * g
            difference = -2.0 * moment / b
            out[i] = (0.5 * (total - difference), 0.5 * (total + difference))
        return out

    def static_wheel_loads(self) -> np.ndarray:
        """Q0 per running gear and side (right, left): no wind, a_q = 0 [N]."""
        q0 = 0.5 * (self.primary_preload + self.mech.wheelset.mass * self.gravity)
        return np.full((2, 2), q0)


@functools.lru_cache(maxsize=32)
def quasi_static_model(mech, gravity: float = 9.81) -> QuasiStaticModel:
    """The assembled equations of a vehicle's mechanics (cached: a sweep opens one case per point, and
    the model holds no state between solves)."""
    return QuasiStaticModel(mech, gravity)


def _stop_lateral_position(name: str, mech) -> float:
    """y of a stop's attachment point: +-lateral_semi_spacing for vertical stops, 0 for lateral ones [m]."""
    if name.endswith("_lateral"):
        return 0.0
    stage = mech.primary if "_primary_" in name else mech.secondary
    return (1.0 if name.endswith("_left") else -1.0) * stage.lateral_semi_spacing


class QuasiStaticCase:
    """The quasi-static model of one vehicle for one case (the model contract, ``vehicles.contract``).

    Parameters
    ----------
    vehicle : vehicles.records.VehicleData
        The vehicle; the model reads its ``mechanics`` block.
    settings : CaseSettings
        a_q, wind side, g (train speed and solver settings are not used: the model has no dynamics).
    """

    has_static_path = True
    restarts = False     # the model contract: no transient runs to restart
    time_step_s = 0.02
    """Not used (no transient path); the contract asks every case for one."""

    def __init__(self, vehicle, settings: CaseSettings):
        self.settings = settings
        self.sign = settings.lee_sign
        self.model = quasi_static_model(vehicle.mechanics, settings.gravity)
        self.running_gear_positions_m = tuple(float(x) for x in self.model.gear_x)
        self.static_wheel_loads = windward_lee(self.model.static_wheel_loads(), self.sign)
        self.lateral_gravity = self.sign * settings.a_q_ms2
        self.last_state: QuasiStaticState | None = None

    def static_wheel_forces(self, front: ArrayLike, rear: ArrayLike) -> np.ndarray:
        """Equilibrium wheel forces (2 gears x (windward, lee)) [N] under constant half-car loads.

        Each solve starts from the previous equilibrium of this case, the first one from the latest
        equilibrium of the same vehicle in this process (along a search the bump-stop segments rarely
        change); the result does not depend on the start, to the last bit (``QuasiStaticModel.solve``).
        """
        f, r = np.asarray(front, dtype=float), np.asarray(rear, dtype=float)
        a = self.model.gear_x[0]
        total = f + r   # resultant_loads of vehicles.loading for (6,) loads, written out (no np.cross)
        total[4] += a * (r[2] - f[2])
        total[5] += a * (f[1] - r[1])
        start = self.model.latest_q if self.last_state is None else self.last_state.q
        self.last_state = self.model.solve(total, self.lateral_gravity, start)
        self.model.latest_q = self.last_state.q
        return windward_lee(self.last_state.wheel_forces, self.sign)

    def transient(self, history, end_time_s: float) -> CaseResult:
        """Refused: the quasi-static model has equilibria only."""
        raise NoTransientPathError("the quasi_static model has no transient path (no masses in motion, no "
                                   "damping); assess it with steady wind and solver.method: static")

    def close(self) -> None:
        """Nothing to free."""

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()
