"""Yaw derivatives of the coefficient tables (the c_k' of the linearised loads) and out-of-table yaw."""
import dataclasses
import math

import numpy as np
import pytest

from assessment.settings.resources import data_file
from wind.coefficients import COMPONENTS, AeroCoefficients
from wind.records import load_record


@pytest.fixture(scope="module")
def coach():
    return load_record(AeroCoefficients, data_file("aero", "illustrative_coach.yaml"))


def _linear_set(yaw_deg, rows):
    return AeroCoefficients(name="lin", source="test", illustrative=True, reference_area=10.0,
                            reference_height=3.0, yaw_angle_deg=tuple(yaw_deg),
                            **{c: tuple(r) for c, r in zip(COMPONENTS, rows)}, interpolation="linear")


def test_pchip_slope_matches_central_differences_of_the_interpolant(coach):
    # central difference of the interpolant at angles away from the knots (no knot within +-h):
    # truncation h^2 |c'''| / 6 with |c'''| <~ max|c| / (5 deg)^3 = 1.4e4, i.e. 2e-9, and round-off
    # eps max|c| / h = 2e-9 for h = 1e-6 rad; tolerance 1e-7
    h = 1e-6
    yaw = np.radians(np.array([2.3, 13.2, 27.1, 54.2, 88.0, 121.7, 163.4]))
    fd = (coach.at(yaw + h) - coach.at(yaw - h)) / (2 * h)
    np.testing.assert_allclose(coach.slope_at(yaw), fd, rtol=0, atol=1e-7)
    assert coach.slope_at(0.3).shape == (6,)


def test_linear_slope_segment_knot_and_ends():
    yaw_deg = (0.0, 30.0, 90.0)
    rows = [(0.0, 3.0, 6.0), (1.0, 4.0, 1.0)] + [(0.0, 1.0, 1.0)] * 4
    c = _linear_set(yaw_deg, rows)
    per_rad = 180.0 / math.pi
    s1 = np.array([3 / 30, 3 / 30]) * per_rad             # rows 0 and 1 on 0-30 deg
    s2 = np.array([3 / 60, -3 / 60]) * per_rad            # rows 0 and 1 on 30-90 deg
    np.testing.assert_allclose(c.slope_at(math.radians(10.0))[:2], s1, rtol=1e-13)     # first segment
    np.testing.assert_allclose(c.slope_at(math.radians(50.0))[:2], s2, rtol=1e-13)     # second segment
    np.testing.assert_allclose(c.slope_at(math.radians(30.0))[:2], (s1 + s2) / 2, rtol=1e-13)  # knot
    np.testing.assert_allclose(c.slope_at(0.0)[:2], s1, rtol=1e-13)                    # ends: one-sided
    np.testing.assert_allclose(c.slope_at(math.radians(90.0))[:2], s2, rtol=1e-13)
    assert c.slope_at(np.radians([10.0, 50.0])).shape == (6, 2)
    with pytest.raises(ValueError, match="outside its table"):
        c.slope_at(math.radians(91.0))


def test_knot_slope_is_the_least_squares_slope_for_symmetric_fluctuations():
    # the documented reason for the mean slope at a kink: regressing the kinked interpolant on a
    # symmetric fluctuation about the knot gives (left + right) / 2 (exact for symmetric samples)
    c = _linear_set((0.0, 30.0, 90.0), [(0.0, 3.0, 6.0)] + [(0.0, 1.0, 1.0)] * 5)
    dx = np.radians(np.linspace(-5.0, 5.0, 201))
    y = c.at(math.radians(30.0) + dx)[0]
    slope = np.polyfit(dx, y, 1)[0]
    assert slope == pytest.approx(c.slope_at(math.radians(30.0))[0], rel=1e-10)


def test_out_of_table_yaw_is_refused_with_a_short_message(coach):
    short = dataclasses.replace(coach, yaw_angle_deg=coach.yaw_angle_deg[:19],
                                **{c: getattr(coach, c)[:19] for c in COMPONENTS})
    with pytest.raises(ValueError, match=r"3 angles in \[100, 120\] deg"):
        short.at(np.radians([10.0, 100.0, 110.0, 120.0]))
    with pytest.raises(ValueError, match="outside its table"):
        short.slope_at(math.radians(95.0))
