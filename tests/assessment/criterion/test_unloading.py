"""Wheel unloading definition."""
import numpy as np
import pytest

from assessment.criterion.unloading import critical_gear, wheel_unloading


def test_unloading_values_and_guard():
    np.testing.assert_allclose(wheel_unloading([100.0, 10.0, 0.0, -5.0], 100.0), [0.0, 0.9, 1.0, 1.05])
    with pytest.raises(ValueError, match="positive"):
        wheel_unloading(1.0, 0.0)


def test_critical_gear_is_the_most_unloaded():
    assert critical_gear([0.3, 0.7]) == (1, 0.7)
