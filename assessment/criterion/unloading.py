"""Wheel unloading dQ/Q0 (the EN 14067-6 criterion as the seed describes it, sec. 1.2)."""
import numpy as np
from numpy.typing import ArrayLike


def wheel_unloading(windward_load: ArrayLike, static_load: ArrayLike) -> np.ndarray:
    """dQ/Q0 = (Q0 - Q)/Q0 of the windward wheels of a running gear.

    Parameters
    ----------
    windward_load : float or array_like
        Vertical force Q of the windward wheel(s) [N].
    static_load : float or array_like
        Static value Q0 (vehicle at rest on straight, level track, no wind) [N], > 0.

    Returns
    -------
    float or ndarray
        Unloading [-]: 0 without change, 1 when the wheel is fully unloaded.
    """
    q0 = np.asarray(static_load, dtype=float)
    if np.any(q0 <= 0):
        raise ValueError("static wheel load Q0 must be positive")
    return (q0 - np.asarray(windward_load, dtype=float)) / q0


def critical_gear(unloading_per_gear: ArrayLike) -> tuple[int, float]:
    """Index and value of the running gear with the largest unloading (last axis = running gears)."""
    values = np.asarray(unloading_per_gear, dtype=float)
    index = int(np.argmax(values))
    return index, float(values.flat[index])


def gear_unloading(wheel_loads: ArrayLike, static_wheel_loads: ArrayLike) -> np.ndarray:
    """dQ/Q0 of the windward side of each running gear from wheel forces of the model contract.

    Parameters
    ----------
    wheel_loads : array_like, shape (..., n_gears, 2)
        Vertical forces per running gear and side (windward, lee) [N] (``vehicles.contract``).
    static_wheel_loads : array_like, shape (n_gears, 2)
        Q0 in the same order [N].

    Returns
    -------
    ndarray, shape (..., n_gears)
        Unloading of each running gear [-].
    """
    return wheel_unloading(np.asarray(wheel_loads, dtype=float)[..., 0],
                           np.asarray(static_wheel_loads, dtype=float)[:, 0])
