"""Aerodynamic car-body loads as the vehicle models apply them (pure Python; no Exudyn).

The assessment hands a model half-car loads (Fx, Fy, Fz, Mx, My, Mz) [N, N m] in the track frame,
one set per running gear, each referred to the rail-level point below that running gear
(``wind.loads.LoadHistory``). A model applies their resultant about the rail-level point below the
middle of the car to its car body: one force and one torque, equivalent for a rigid car body.
"""
from __future__ import annotations

from collections.abc import Callable

import numpy as np
from numpy.typing import ArrayLike

from wind.loads import LoadHistory


def resultant_loads(front: ArrayLike, rear: ArrayLike, bogie_semi_spacing: float) -> np.ndarray:
    """Resultant (Fx, Fy, Fz, Mx, My, Mz) about the rail-level point below the car's middle.

    Parameters
    ----------
    front, rear : array_like, shape (6,) or (n, 6)
        Half-car loads referred to the rail-level points below the front (x = +a) and rear (x = -a)
        running gears [N, N m].
    bogie_semi_spacing : float
        a [m].

    Notes
    -----
    M = M_f + M_r + r_f x F_f + r_r x F_r with r = (+-a, 0, 0): the lever arms of the reference attitude
    (the coefficients refer to the vehicle at rest).
    """
    front, rear = np.asarray(front, dtype=float), np.asarray(rear, dtype=float)
    force = front[..., :3] + rear[..., :3]
    arm = np.array([bogie_semi_spacing, 0.0, 0.0])
    torque = front[..., 3:] + rear[..., 3:] + np.cross(arm, front[..., :3]) + np.cross(-arm, rear[..., :3])
    return np.concatenate([force, torque], axis=-1)


def load_updater(set_load: Callable, force_load: int, torque_load: int, history: LoadHistory,
                 bogie_semi_spacing: float) -> Callable[[object, float], bool]:
    """Pre-step function that applies a load history as the resultant force and torque.

    Parameters
    ----------
    set_load : callable
        ``mbs.SetLoadParameter`` of the Exudyn system.
    force_load, torque_load : int
        Load items of the car body's force (at the rail-level point below its middle) and torque.
    history : wind.loads.LoadHistory
        Half-car loads on a uniform grid.
    bogie_semi_spacing : float
        a [m].

    Returns
    -------
    callable
        ``pre_step(mbs, t) -> True``. Exudyn calls it with t at the end of the step; the resultant
        loads are interpolated linearly on the history grid (plain lists: a call per step on a few
        values, where Python floats are cheaper than numpy's small-array calls). At a grid time (the
        histories are built on the model's time grid) the grid values are applied as they are, without
        the interpolation's arithmetic.
    """
    t0, dt = float(history.time_s[0]), history.step_s
    n = len(history.time_s)
    total = resultant_loads(history.front, history.rear, bogie_semi_spacing)
    forces, torques = total[:, :3].tolist(), total[:, 3:].tolist()

    def pre_step(mbs_, t):
        x = (t - t0) / dt
        k = round(x)
        if abs(x - k) < 1e-9 and 0 <= k < n:
            set_load(force_load, "loadVector", forces[k])
            set_load(torque_load, "loadVector", torques[k])
            return True
        i = min(max(int(x), 0), n - 2)
        w = min(max(x - i, 0.0), 1.0)
        f0, f1, m0, m1 = forces[i], forces[i + 1], torques[i], torques[i + 1]
        set_load(force_load, "loadVector", [f0[0] + w * (f1[0] - f0[0]), f0[1] + w * (f1[1] - f0[1]),
                                            f0[2] + w * (f1[2] - f0[2])])
        set_load(torque_load, "loadVector", [m0[0] + w * (m1[0] - m0[0]), m0[1] + w * (m1[1] - m0[1]),
                                             m0[2] + w * (m1[2] - m0[2])])
        return True
    return pre_step
