"""Critical wind speed search against analytic surrogate unloading functions (milliseconds, no model)."""
import math

import numpy as np
import pytest

from assessment.search.roots import critical_wind_speed, critical_wind_speed_from_guess


def quadratic(u_cr, limit=0.9):
    """dQ/Q0 grows with the square of the wind speed, as the quasi-static balance at v = 0 does."""
    return lambda u: limit * (u / u_cr) ** 2


@pytest.mark.parametrize("u_cr", [12.0, 24.3, 29.999, 47.5, 75.0])
def test_finds_the_root_inside_and_outside_the_initial_bracket(u_cr):
    res = critical_wind_speed(quadratic(u_cr), bracket_ms=(20.0, 30.0), tolerance_ms=0.01,
                              unloading_tolerance=1e-3)
    assert res.ok
    assert res.wind_speed_ms == pytest.approx(u_cr, abs=0.01)
    assert abs(res.unloading - 0.9) <= 1e-3
    assert res.evaluations <= 14


def test_reproduces_the_limit_within_its_tolerance_for_an_offset_sigmoid():
    def f(u):  # unloading with an a_q offset and saturation, monotonic
        return 0.15 + 0.85 * math.tanh((u / 33.0) ** 2)
    res = critical_wind_speed(f, limit=0.9, tolerance_ms=1e-4, unloading_tolerance=1e-4)
    exact = 33.0 * math.sqrt(math.atanh((0.9 - 0.15) / 0.85))
    assert res.wind_speed_ms == pytest.approx(exact, abs=1e-4)
    assert f(res.wind_speed_ms) == pytest.approx(0.9, abs=1e-4)


def test_vehicle_that_cannot_be_unloaded_gets_a_clear_status():
    res = critical_wind_speed(lambda u: 0.5 * (u / 80.0) ** 2, max_wind_speed_ms=80.0)
    assert res.status == "not_reached"
    assert math.isnan(res.wind_speed_ms)
    assert "80" in res.reason and res.unloading == pytest.approx(0.5)


def test_limit_exceeded_without_wind():
    res = critical_wind_speed(lambda u: 0.95 + 0.001 * u)
    assert res.status == "exceeded_without_wind"
    assert res.unloading == pytest.approx(0.95)


def test_evaluation_budget_is_respected():
    calls = []

    def f(u):
        calls.append(u)
        return 0.9 * (u / 47.0) ** 2
    res = critical_wind_speed(f, max_evaluations=4)
    assert res.status == "max_evaluations" and len(calls) == 4


def test_discontinuous_response_is_reported_not_hidden():
    res = critical_wind_speed(lambda u: 0.5 if u < 25.0 else 1.0, tolerance_ms=1e-3, unloading_tolerance=1e-3)
    assert res.status == "tolerance_not_met"
    assert res.wind_speed_ms == pytest.approx(25.0, abs=1e-3)


def test_non_finite_unloading_raises():
    with pytest.raises(ValueError, match="not finite"):
        critical_wind_speed(lambda u: float("nan"))


def test_from_a_good_guess_the_secant_search_needs_three_evaluations():
    def f(u):
        return 0.1 + 0.8 * (u / 33.0) ** 2   # reaches 0.9 at 33 m/s
    exact = 33.0
    slope = 2 * 0.8 * 32.0 / 33.0 ** 2        # the slope of a surrogate 3 % off the root
    res = critical_wind_speed_from_guess(f, 32.0, slope)
    assert res.ok and abs(res.wind_speed_ms - exact) < 0.01 and res.evaluations <= 3
    # the same root as the bracketed search, to its tolerance
    assert abs(res.wind_speed_ms - critical_wind_speed(f).wind_speed_ms) < 0.01


def test_a_wrong_slope_or_guess_falls_back_on_the_bracketed_search():
    def f(u):
        return 0.9 * (u / 40.0) ** 3
    for guess, slope in ((20.0, -1.0), (70.0, None), (39.0, 1e-6)):
        res = critical_wind_speed_from_guess(f, guess, slope)
        assert res.ok and abs(res.wind_speed_ms - 40.0) < 0.01, (guess, slope, res)


def test_the_secant_search_reports_an_unreachable_limit():
    res = critical_wind_speed_from_guess(lambda u: 0.5 * u / 80.0, 40.0, 0.01, max_wind_speed_ms=80.0)
    assert res.status == "not_reached"


def _root(f, lo=1.0, hi=80.0):
    from scipy.optimize import brentq
    return brentq(lambda u: f(u) - 0.9, lo, hi, xtol=1e-12)


@pytest.mark.parametrize("p", [1.3, 2.0, 3.0])
@pytest.mark.parametrize("guess_error", [-0.06, -0.02, 0.02, 0.06])
def test_an_accepted_secant_root_lies_within_its_bound_of_the_root(p, guess_error):
    """Power-law unloading (exponents up to 3; the bound assumes 5): a surrogate slope 20 % too low (the
    quasi-static start's typical error) and a guess a few per cent off; an accepted secant root is within
    its stated error bound, which is within the tolerance, of the exact root."""
    def f(u):
        return 0.9 * (u / 30.0) ** p
    exact = _root(f)
    res = critical_wind_speed_from_guess(f, exact * (1 + guess_error), 0.8 * 0.9 * p / 30.0,
                                         accept_secant_root=True)
    assert res.ok
    assert abs(res.wind_speed_ms - exact) < 0.01
    if res.interpolated_between is not None:
        from assessment.search.roots import secant_error_bound
        bound = secant_error_bound(res.wind_speed_ms, *res.interpolated_between)
        assert abs(res.wind_speed_ms - exact) <= bound <= 0.01
        assert res.wind_speed_ms not in [u for u, _ in res.history] and res.unloading == 0.9


def test_a_secant_root_is_accepted_when_the_second_run_overshoots_the_unloading_tolerance():
    """u^1.5 with the root at 30 m/s, a guess 2 % above and a surrogate slope 20 % low: the second run lands
    0.15 m/s past the root, 0.0067 below the limit (outside the unloading tolerance 0.005); the secant
    root of the two runs is accepted, because both tolerances hold for it (error bound 0.006 m/s, times
    the slope 3e-4 in dQ/Q0), and it lies within its bound of the exact root."""
    from assessment.search.roots import secant_error_bound

    def f(u):
        return 0.9 * (u / 30.0) ** 1.5
    u0 = 30.6
    slope = (f(u0) - 0.9) / (u0 - 29.85)
    res = critical_wind_speed_from_guess(f, u0, slope, accept_secant_root=True)
    (_, s0), (u1, s1) = res.history
    assert u1 == pytest.approx(29.85) and abs(s1 - 0.9) > 0.005 and s0 > 0.9
    assert res.ok and res.evaluations == 2 and res.interpolated_between is not None
    bound = secant_error_bound(res.wind_speed_ms, *res.interpolated_between)
    assert abs(res.wind_speed_ms - 30.0) <= bound <= 0.01
    assert bound * (s0 - s1) / (u0 - u1) <= 0.005


def test_a_secant_root_is_accepted_only_between_runs_on_both_sides_of_the_limit():
    def f(u):
        return 0.9 * (u / 30.0) ** 2
    # a guess below the root with a slope that undershoots: both runs below the limit
    res = critical_wind_speed_from_guess(f, 29.0, 10.0, accept_secant_root=True)
    assert res.ok and abs(res.wind_speed_ms - 30.0) < 0.01
    first_two = [v for _, v in res.history[:2]]
    assert all(v < 0.9 for v in first_two) and res.evaluations >= 3


def test_a_kinked_unloading_keeps_the_accepted_secant_root_within_the_tolerance():
    """The maximum over time switches peaks as the wind speed grows: the unloading is the maximum of
    smooth branches (exponents 1.3 and 1.9, the range of the five-mass runs), with a kink near the root.
    A secant root across the kink can miss the root by more than the tolerance (it does here without the
    branch test); with ``same_branch`` (which peak is the maximum at either run) a secant root is only
    accepted on one branch, and every result lies within the tolerance of the exact root."""
    worst = {True: 0.0, False: 0.0}
    for kink in np.linspace(28.5, 31.5, 31):
        scale = 0.9 * (kink / 30.0) ** 1.3 / (kink / 30.0) ** 1.9

        def branches(u, c=scale):
            return 0.9 * (u / 30.0) ** 1.3, c * (u / 30.0) ** 1.9

        def f(u):
            return max(branches(u))

        def branch(u):
            return int(np.argmax(branches(u)))
        exact = _root(f)
        for guess_error in (-0.08, -0.04, 0.04, 0.08):
            for slope_error in (0.6, 0.8, 1.25):
                for check in (True, False):
                    res = critical_wind_speed_from_guess(
                        f, exact * (1 + guess_error), slope_error * 0.9 * 1.3 / 30.0, accept_secant_root=True,
                        same_branch=(lambda a, b: branch(a) == branch(b)) if check else None)
                    assert res.ok
                    worst[check] = max(worst[check], abs(res.wind_speed_ms - exact))
    assert worst[True] < 0.01
    assert worst[False] > 0.01     # the failure the branch test prevents


def test_the_first_step_scales_the_surrogate_slope_by_the_amplification():
    """The model amplifies the surrogate by 5 % (a dynamic amplification): at the surrogate's root the
    amplified slope is the model's, so the first step lands where Newton's method with the exact slope
    would (error 1e-4 relative, second order); the surrogate's own slope lands 3x further off."""
    def surrogate(u):
        return 0.9 * (u / 30.0) ** 2

    def model(u):
        return 1.05 * surrogate(u)
    exact = 30.0 / math.sqrt(1.05)
    second = {}
    for amplified in (True, False):
        res = critical_wind_speed_from_guess(model, 30.0, 2 * 0.9 / 30.0, amplified_slope=amplified)
        assert res.ok and abs(res.wind_speed_ms - exact) < 0.01
        second[amplified] = res.history[1][0]
    newton = 30.0 - (model(30.0) - 0.9) / (2 * 1.05 * 0.9 / 30.0)
    assert second[True] == pytest.approx(newton, rel=1e-12)
    assert abs(second[False] - exact) > 3 * abs(second[True] - exact)
