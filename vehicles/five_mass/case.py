"""The five-mass model's case of the model contract (``vehicles.contract``): static equilibrium, transient runs
with restart, wheel forces per running gear and side, on the shared Exudyn base (``vehicles.exudyn_case``)."""
from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from vehicles.exudyn_case import ExudynCase, exu   # first: it imports Exudyn with its notes sent to stderr
from exudyn.itemInterface import SensorNode, SensorObject
from vehicles.contract import CaseResult, CaseSettings, RunState, SimulationError, windward_lee
from vehicles.five_mass import build as five_mass
from wind.loads import LoadHistory


class FiveMassCase(ExudynCase):
    """The five-mass model (EN 14067-6 Annex H structure) of one vehicle for one case.

    Parameters
    ----------
    vehicle : vehicles.records.VehicleData
        The vehicle; the model reads its ``mechanics`` block.
    settings : CaseSettings
        Train speed (unused by this model), a_q, wind side, solver settings, g.
    symbolic : bool
        Symbolic (fast) or Python bump-stop user functions.
    wheelset_bodies, separate_anti_roll_bars : bool
        The check paths of ``five_mass.build``: wheelsets as bodies held by joints (and bogies held by
        constraints) instead of track frames; anti-roll bars as elements of their own.
    """

    has_static_path = True
    DEFAULT_TIME_STEP_S = 0.02
    """Within 1.5-3.4e-4 in dQ/Q0 of 5 ms with tight Newton tolerances (turbulent 110 s runs near the critical
    wind at 140-400 km/h; at most 0.006 m/s of u_cr; tests check 300 km/h)."""
    DEFAULT_NEWTON_RELATIVE_TOLERANCE = 1e-3
    """Within 5e-6 in dQ/Q0 of 1e-8 over turbulent 110 s runs (30x below the 20 ms step's error); against 1e-5
    such a run takes fewer Newton iterations and far fewer Jacobians (docs/benchmarks.md, "The stochastic CWC
    after the cost work")."""
    JACOBIAN_REFRESH_STEPS = 10
    """A Jacobian from the start of a turbulent run contracts by only about 0.1 per iteration once the wind has
    moved the vehicle (lateral bump stops closing, the car body shifted and rolled), so with Exudyn's rule alone
    every step takes two iterations; refreshed after a two-iteration step, at most every 10 steps, nearly every
    step takes one, which saves more than the refreshed Jacobians cost (the interval's table in
    docs/benchmarks.md, "A run without element sensors, with a refreshed Jacobian"). The tolerances are the same:
    the results move by up to 7e-6 in dQ/Q0 (8 turbulent runs at 120-400 km/h), both rules staying within 5e-6
    of runs at a relative tolerance of 1e-8."""

    restarts = True

    def __init__(self, vehicle, settings: CaseSettings, symbolic: bool = True, wheelset_bodies: bool = False,
                 separate_anti_roll_bars: bool = False):
        super().__init__(settings, self.DEFAULT_TIME_STEP_S)
        mech = vehicle.mechanics
        self.handles = five_mass.build(self.mbs, mech, gravity=self.gravity, symbolic=symbolic,
                                       wheelset_bodies=wheelset_bodies,
                                       separate_anti_roll_bars=separate_anti_roll_bars)
        self.running_gear_positions_m = tuple(float(x) for x in self.handles.bogie_x)
        h = self.handles
        if wheelset_bodies:   # the joint reactions
            outputs = (exu.OutputVariableType.ForceLocal, exu.OutputVariableType.TorqueLocal)
            self.sensors = [[self.mbs.AddSensor(SensorObject(objectNumber=joint, outputVariableType=o,
                                                             storeInternal=True, writeToFile=False)) for o in outputs]
                            for joint in h.wheelset_joints]
        else:                 # the bogies' coordinates and velocities (five_mass.primary_outputs, rail_wrench)
            nodes = [self.mbs.GetObject(bogie)["nodeNumber"] for bogie in h.bogies]
            self.sensors = [[self.mbs.AddSensor(SensorNode(nodeNumber=node, outputVariableType=o, storeInternal=True,
                                                           writeToFile=False)) for o in five_mass.PRIMARY_NODE_OUTPUTS]
                            for node in nodes]
        self.mbs.Assemble()
        self.static_settings = self._static_settings()
        self.static_wheel_loads = windward_lee(self._solve_static(), self.sign)  # Q0: no wind, a_q = 0
        five_mass.set_gravity(self.mbs, self.handles, self.sign * settings.a_q_ms2, self.gravity)

    STATIC_RELATIVE_TOLERANCE = 1e-10
    """Newton's relative tolerance of the static solutions."""

    MAX_PLAUSIBLE_ROTATION_RAD = 0.5
    """A static equilibrium with a body rotated further than this is a spurious root of Newton's method
    (seen once: the car body upside down), not the vehicle's equilibrium."""
    MAX_PLAUSIBLE_DISPLACEMENT_M = 1.0

    def _solve_static(self) -> np.ndarray:
        """The equilibrium from the design position; if Newton lands on a spurious root (a body rotated
        by more than :data:`MAX_PLAUSIBLE_ROTATION_RAD`), again with the loads applied in steps."""
        self.solve_static(self.static_settings, update_initial_values=False)
        if not self._plausible():
            stepped = self._static_settings()
            stepped.staticSolver.numberOfLoadSteps = 20
            self.solve_static(stepped, update_initial_values=False, what="static solution with load steps")
            if not self._plausible():
                raise SimulationError("the static solver found no plausible equilibrium (a body rotated by more "
                                      f"than {self.MAX_PLAUSIBLE_ROTATION_RAD} rad), also with load steps")
        q = five_mass.wheel_loads(self.mbs, self.handles)
        if not np.isfinite(q).all():
            raise SimulationError("static solver returned non-finite wheel loads")
        return q

    def _plausible(self) -> bool:
        h = self.handles
        for body in [h.car_body] + h.bogies:
            q = self.mbs.GetNodeOutput(self.mbs.GetObject(body)["nodeNumber"], exu.OutputVariableType.Coordinates)
            if not (np.all(np.abs(q[3:]) < self.MAX_PLAUSIBLE_ROTATION_RAD)
                    and np.all(np.abs(q[:3]) < self.MAX_PLAUSIBLE_DISPLACEMENT_M)):
                return False
        return True

    def static_wheel_forces(self, front: ArrayLike, rear: ArrayLike) -> np.ndarray:
        """Equilibrium wheel forces (2 gears x (windward, lee)) [N] under constant half-car loads."""
        five_mass.set_car_loads(self.mbs, self.handles, front, rear)
        return windward_lee(self._solve_static(), self.sign)

    def set_car_loads(self, front: ArrayLike, rear: ArrayLike) -> None:
        """Constant half-car loads on the car body (the static path and the linearisation)."""
        five_mass.set_car_loads(self.mbs, self.handles, front, rear)

    def check_equilibrium(self) -> None:
        """A SimulationError when the solved equilibrium is a spurious root (a body rotated too far)."""
        if not self._plausible():
            raise SimulationError("the loaded equilibrium is not plausible (a body rotated by more than "
                                  f"{self.MAX_PLAUSIBLE_ROTATION_RAD} rad)")

    def restart_settling_s(self, front: ArrayLike, rear: ArrayLike) -> float:
        """How long a run started from the state of a run at another wind speed takes to become its own, near
        constant half-car loads: :data:`SETTLING_TIME_CONSTANTS` over :meth:`slowest_decay_rate` at them [s].

        The difference from the run of its own decays like the slowest mode of the model linearised at the loaded
        equilibrium: the lateral bump stops the wind closes slow it down (default coach: 0.39 1/s at its critical
        wind against 0.65 1/s at rest). On turbulent runs the difference decays at 0.39, 0.13 and 0.30 1/s for
        the three shipped vehicles, whose linearised rates are 0.39, 0.141 and 0.28 1/s. Ten time constants
        (25.6 s on the default coach) bring the filtered unloading within 2e-6 of the full run's for wind speeds
        10 % below to 10 % above (largest seen 1.2e-6; tests/vehicles/test_restart.py); the 20 ms step's own
        error is 1.5-3.4e-4. Infinite when a mode does not decay.
        """
        return super().restart_settling_s(front, rear)

    def transient(self, history: LoadHistory, end_time_s: float, start: RunState | None = None,
                  state_period_s: float | None = None) -> CaseResult:
        """Run the model under a load history from the equilibrium without wind (with a_q), or from a state.

        Parameters
        ----------
        history : wind.loads.LoadHistory
            Half-car loads on a uniform time grid covering [0, end_time_s].
        end_time_s : float
            Simulated time [s].
        start : RunState, optional
            Start there instead (a state this case recorded); the result then covers [start.time_s,
            end_time_s].
        state_period_s : float, optional
            Record the run's states this often (:attr:`CaseResult.states`).
        """
        mbs, h = self.mbs, self.handles
        before = mbs.systemData.GetSystemState(exu.ConfigurationType.Initial) if start is not None else None
        if start is None:
            five_mass.set_car_loads(mbs, h, np.zeros(6), np.zeros(6))
            self.solve_static(self.static_settings, update_initial_values=True, what="initial static solution")
            if not self._plausible():
                raise SimulationError("the initial static solution is not plausible (a body rotated by more than "
                                      f"{self.MAX_PLAUSIBLE_ROTATION_RAD} rad)")
        try:
            states = self.solve_dynamic(history, end_time_s, h.force_load, h.torque_load, h.bogie_x[0],
                                        start=start, state_period_s=state_period_s)
        finally:
            if before is not None:   # the initial values as they were (the static path and the next run start there)
                mbs.systemData.SetSystemState(before, configuration=exu.ConfigurationType.Initial)
        data = [[mbs.GetSensorStoredData(s) for s in gear] for gear in self.sensors]
        time = self.uniform_time(data[0][0][:, 0], self.time_step_s)
        loads = np.empty((len(time), 2, 2))
        for i, gear in enumerate(data):
            if h.wheelset_joints:
                # Exudyn 1.13's dynamic solver reports the joint reaction with the opposite sign of the static
                # solver (measured; the static/transient agreement test guards this)
                f_rail, m_rail = -gear[0][:, 1:], -gear[1][:, 1:]
            else:
                outputs = five_mass.primary_outputs(h, i, *(d[:, 1:] for d in gear))
                f_rail, m_rail = five_mass.rail_wrench(h, i, *outputs)
            loads[:, i] = five_mass.wheel_forces_from_rail_wrench(f_rail, m_rail, h.contact_distance)
        if not np.isfinite(loads).all():
            raise SimulationError("transient run produced non-finite wheel loads")
        return CaseResult(time, np.ascontiguousarray(windward_lee(loads, self.sign)), self.static_wheel_loads,
                          states=states)
