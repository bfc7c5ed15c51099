"""Stochastic critical wind speed of the default coach at 400 km/h with the linearised load fluctuation:
it tends to the steady value as the turbulence intensity goes to zero, and lies below it at the seed's
intensity. One realisation per intensity: the statements below hold for every realisation, not only on
average (see the comments)."""
import dataclasses

import pytest

from assessment.search.evaluation import evaluate_point
from tests.vehicles.five_mass_fixtures import default_scenario, default_vehicle

SPEED_KMH = 400.0
TOLERANCE_MS = 0.002
"""Search tolerance of these tests [m/s]: brentq returns a root within xtol of the exact one, and the
search keeps it or an evaluated point with a smaller residual, so each result is within 0.002 m/s and a
difference of two results within 0.004 m/s."""


def _scenario(intensity=None, load_fluctuation="linearised"):
    base = default_scenario()
    search = dataclasses.replace(base.search, wind_speed_tolerance_ms=TOLERANCE_MS)
    if intensity is None:
        return dataclasses.replace(base, search=search)
    return dataclasses.replace(
        base, wind_model="stochastic", search=search,
        solver=dataclasses.replace(base.solver, method="transient"),
        turbulence=dataclasses.replace(base.turbulence, turbulence_intensity=intensity,
                                       load_fluctuation=load_fluctuation))


def _critical(intensity=None, realisation=0, load_fluctuation="linearised"):
    point = evaluate_point(default_vehicle(), _scenario(intensity, load_fluctuation), SPEED_KMH, 0.0,
                           realisation=realisation)
    assert point.status == "ok", point.reason
    return point.critical_wind_speed_ms


@pytest.fixture(scope="module")
def steady():
    return _critical()


@pytest.mark.validation
def test_small_turbulence_tends_to_the_steady_critical_wind_speed(steady):
    # At zero intensity the stochastic path is the steady one run transiently (its results agree to
    # 1e-5 in dQ/Q0): within the 0.004 m/s of two searches.
    calm = _critical(0.0)
    assert calm == pytest.approx(steady, abs=2 * TOLERANCE_MS)
    # For small I the load fluctuation, and so the peak of the filtered unloading above its mean, is
    # proportional to I: the gap g(I) = u_cr(0) - u_cr(I) = k I (1 - q I). Each gap must exceed the
    # search error, and halving I must halve the gap. Tolerance on g(I/2)/g(I) - 1/2: the search
    # errors, (1/2)(2 tol/g(I) + 2 tol/g(I/2)), plus the O(I) term (1/2) q I with q <= 5 (q ~ 1.8 follows
    # from the gap at the seed's intensity, 0.245, being 0.57 of the linear extrapolation; 5 leaves room).
    gaps = {i: calm - _critical(i) for i in (0.01, 0.005)}
    assert gaps[0.01] > 10 * TOLERANCE_MS and gaps[0.005] > 10 * TOLERANCE_MS
    bound = 0.5 * (2 * TOLERANCE_MS / gaps[0.01] + 2 * TOLERANCE_MS / gaps[0.005]) + 0.5 * 5 * 0.01
    assert gaps[0.005] / gaps[0.01] == pytest.approx(0.5, abs=bound)
    # together: u_s - u_cr(I) = (u_s - u_cr(0)) + g(I) -> 0 linearly in I


@pytest.mark.slow
@pytest.mark.validation
def test_seed_intensity_lies_below_the_steady_critical_wind_speed(steady):
    # Over the assessed 100 s the fluctuation has zero mean, so its filtered unloading rises above the
    # steady value somewhere: at u_s every realisation's maximum exceeds 0.9, and as the unloading grows
    # with u, every realisation's critical mean wind lies below u_s (then so does their mean, whatever
    # the spread). Three realisations; each must lie below u_s by more than the search error.
    values = [_critical(0.245, k) for k in range(3)]
    assert max(values) < steady - 2 * TOLERANCE_MS
    # the seed's factor rho A c u is 11x smaller than the linearised one for side force, lift and roll
    # moment at 400 km/h, so the same realisation lies much closer to the steady value
    literal = _critical(0.245, 0, load_fluctuation="seed_literal")
    assert values[0] < literal < steady
