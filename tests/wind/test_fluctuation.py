"""Load fluctuations of the stochastic wind: the consistent linearisation of eq. (1)-(2), the seed's literal
eq. (6) factor, the non-linear quasi-steady loads, and the in-band variance of the synthesised wind."""
import dataclasses
import math

import numpy as np
import pytest
from scipy.interpolate import PchipInterpolator
from scipy.integrate import quad

from assessment.settings.resources import data_file
from wind.admittance import (
    AdmittanceSet, admittance_matrix, admittance_squared, unity_admittance_set,
)
from wind.coefficients import COMPONENTS, AeroCoefficients
from wind.histories import check_load_fluctuation, turbulent_history
from wind.loads import load_sensitivity, wind_frame_loads
from wind.records import InputError, as_dict, from_mapping, load_record
from wind.relative import relative_wind
from wind.turbulence import (
    TurbulenceParameters, band_variance_fraction, component_amplitudes, component_fluctuations,
    cooper_spectrum, harmonic_amplitudes, harmonic_components, longitudinal_weight,
)

EPS = np.finfo(float).eps
RHO = 1.225
PERPENDICULAR = math.pi / 2
# train speeds [km/h] with mean wind speeds [m/s] near the default coach's steady critical wind speeds
CASES = [(120.0, 46.0), (250.0, 35.5), (400.0, 26.0)]
ARM = np.array([1.0, 1.0, 1.0, 3.0, 3.0, 3.0])    # h = 3 m for the moments


@pytest.fixture(scope="module")
def coach():
    return load_record(AeroCoefficients, data_file("aero", "illustrative_coach.yaml"))


def _pchip(coach):
    """Independent PCHIP of the table (scipy, built here): c, c', c'' as functions of the yaw angle."""
    yaw = np.radians(coach.yaw_angle_deg)
    table = np.array([getattr(coach, c) for c in COMPONENTS])
    p = PchipInterpolator(yaw, table, axis=1)
    return p, p.derivative(), p.derivative(2)


# --- the load factor ----------------------------------------------------------------------------------

@pytest.mark.parametrize("speed_kmh", [120.0, 250.0, 400.0])
@pytest.mark.parametrize("beta_w_deg", [60.0, 90.0, 120.0])
def test_linearised_factor_is_the_derivative_of_eq_1_2(coach, speed_kmh, beta_w_deg):
    # independent reference: central difference of eq. (1)-(2) in the mean wind speed, all six
    # components, head-, cross- and tail-wind angles. h = 1e-4 u: truncation (h/u)^2 k/6 with a
    # dimensionless third derivative k <~ 100 gives < 2e-7 of the load scale; round-off eps/1e-4 = 2e-12.
    # No table knot lies within the step (checked), so the PCHIP pieces are smooth there.
    v, beta_w, u = speed_kmh / 3.6, math.radians(beta_w_deg), 30.0
    h = 1e-4 * u
    yaws = relative_wind(v, np.array([u - h, u + h]), beta_w)[1]
    knots = np.radians(coach.yaw_angle_deg)
    assert not np.any((knots > yaws.min()) & (knots < yaws.max()))

    def loads(w):
        speed, yaw = relative_wind(v, w, beta_w)
        return wind_frame_loads(coach, speed, yaw, RHO)
    fd = (loads(u + h) - loads(u - h)) / (2 * h)
    speed, yaw = relative_wind(v, u, beta_w)
    scale = RHO * 10.0 * ARM * np.max(np.abs(coach.at(yaw))) * speed
    np.testing.assert_allclose(load_sensitivity(coach, v, u, beta_w, "linearised", RHO), fd, rtol=0,
                               atol=2e-7 * scale.max())


@pytest.mark.parametrize("beta_w_deg", [45.0, 90.0, 135.0])
def test_linearised_minus_seed_literal_is_the_train_speed_term(coach, beta_w_deg):
    # the two forms differ by rho A h [c v cos beta_w + 1/2 c' v sin beta_w] exactly (same mean yaw),
    # so they coincide at v = 0 and the difference vanishes linearly as v -> 0
    u, beta_w = 25.0, math.radians(beta_w_deg)
    for v in (0.0, 1e-3, 2e-3, 30.0):
        yaw = relative_wind(v, u, beta_w)[1]
        term = RHO * 10.0 * ARM * v * (coach.at(yaw) * math.cos(beta_w)
                                       + 0.5 * coach.slope_at(yaw) * math.sin(beta_w))
        lin = load_sensitivity(coach, v, u, beta_w, "linearised", RHO)
        seed = load_sensitivity(coach, v, u, beta_w, "seed_literal", RHO)
        np.testing.assert_allclose(lin - seed, term, rtol=1e-12, atol=1e-12 * np.abs(seed).max())
        if v == 0.0:
            assert np.array_equal(lin, seed)


def test_default_equals_seed_literal_for_a_vehicle_at_rest(coach):
    t = np.arange(2000) * 0.02
    comps = harmonic_components(25.0, 0.0, PERPENDICULAR, np.random.default_rng(4))
    default = turbulent_history(coach, 0.0, 25.0, PERPENDICULAR, t, 2.0, comps, AdmittanceSet())
    seed = turbulent_history(coach, 0.0, 25.0, PERPENDICULAR, t, 2.0, comps, AdmittanceSet(),
                             load_fluctuation="seed_literal")
    assert comps.load_fluctuation == "linearised"
    assert np.array_equal(default.front, seed.front) and np.array_equal(default.rear, seed.rear)


# --- linearised vs non-linear quasi-steady loads -----------------------------------------------------

def _second_derivative_range(coach, v, u, half_width):
    """min and max over [u - w, u + w] of d^2 f_k / du^2 (beta_w = 90 deg), from the derived
    g_uu = 1/2 rho A h [c'' v^2 / V^2 + c' v 2u / V^2 + 2 c]; sampled densely and on both sides of
    every wind speed u_k = v tan(beta_k) at which the yaw angle crosses a table knot (c'' jumps there)."""
    c, c1, c2 = _pchip(coach)
    grid = np.linspace(u - half_width, u + half_width, 4001)
    knots = v * np.tan(np.radians(np.asarray(coach.yaw_angle_deg[1:-1])))
    near = knots[(knots > grid[0]) & (knots < grid[-1])]
    grid = np.sort(np.concatenate([grid, near * (1 - 1e-12), near * (1 + 1e-12)]))
    w = grid**2 + v**2
    beta = np.arctan2(grid, v)
    g2 = 0.5 * RHO * 10.0 * ARM[:, None] * (c2(beta) * v**2 / w + c1(beta) * v * 2 * grid / w + 2 * c(beta))
    return g2.min(axis=1), g2.max(axis=1)


def _histories(coach, v, u, intensity, form, seed=7):
    params = TurbulenceParameters(turbulence_intensity=intensity)
    comps = harmonic_components(u, v, PERPENDICULAR, np.random.default_rng(seed), params)
    t = np.arange(5500) * 0.02
    hist = turbulent_history(coach, v, u, PERPENDICULAR, t, 0.0, comps, unity_admittance_set(),
                             load_fluctuation=form)
    sign = np.array([-1.0, 1.0, 1.0, -1.0, -1.0, 1.0])          # track frame -> wind frame (wind from right)
    return 2.0 * hist.front * sign, component_fluctuations(t, comps)[0]


@pytest.mark.validation
@pytest.mark.parametrize("speed_kmh, u", CASES)
def test_linearised_equals_nonlinear_to_second_order(coach, speed_kmh, u):
    # Taylor with the integral remainder (f_k is C^1 with a piecewise continuous second derivative,
    # PCHIP being C^1): f(u + u') - f(u) - f'(u) u' = 1/2 u'^2 * (weighted mean of f'' over [u, u + u']),
    # so for every sample 1/2 m u'^2 <= nonlinear - linearised <= 1/2 M u'^2 with m, M the extremes of
    # f'' over the range of u + u'. Round-off: both histories are accurate to ~10 eps of the load.
    v = speed_kmh / 3.6
    loads, gust = _histories(coach, v, u, 0.01, "quasi_steady_nonlinear")
    linear, _ = _histories(coach, v, u, 0.01, "linearised")
    m, big_m = _second_derivative_range(coach, v, u, np.abs(gust).max())
    diff = loads - linear
    tol = 64 * EPS * np.abs(loads).max(axis=0)
    half_h2 = 0.5 * gust[:, None] ** 2
    assert np.all(diff >= half_h2 * m - tol) and np.all(diff <= half_h2 * big_m + tol)
    # the bound is tight enough to tell the forms apart: the seed's factor leaves a first-order error
    seed, _ = _histories(coach, v, u, 0.01, "seed_literal")
    if speed_kmh > 200:
        assert np.any(np.abs(loads - seed)[:, 1] > 10 * (half_h2[:, 0] * big_m[1] + tol[1]))


@pytest.mark.validation
@pytest.mark.parametrize("speed_kmh, u", CASES)
def test_difference_scales_with_the_square_of_the_intensity(coach, speed_kmh, u):
    # same phases: u'(I) = I u'(1) exactly, so diff(I) = 1/2 I^2 u'(1)^2 avg_I with avg_I in [m, M].
    # Halving the intensity must divide the difference by four, pointwise up to
    # |diff(2I) - 4 diff(I)| <= 1/2 (2I)^2 u'(1)^2 (M - m); a first-order error would give a factor two.
    v = speed_kmh / 3.6
    big = _histories(coach, v, u, 0.01, "quasi_steady_nonlinear")
    small = _histories(coach, v, u, 0.005, "quasi_steady_nonlinear")
    d_big = big[0] - _histories(coach, v, u, 0.01, "linearised")[0]
    d_small = small[0] - _histories(coach, v, u, 0.005, "linearised")[0]
    m, big_m = _second_derivative_range(coach, v, u, np.abs(big[1]).max())
    tol = 64 * EPS * np.abs(big[0]).max(axis=0)
    assert np.all(np.abs(d_big - 4 * d_small) <= 0.5 * big[1][:, None] ** 2 * (big_m - m) + 5 * tol)
    # in norm, where f'' keeps its sign over the range: ||d(2I)|| / ||d(I)|| in [4 m/M, 4 M/m]
    ratio = np.linalg.norm(d_big, axis=0) / np.linalg.norm(d_small, axis=0)
    definite = m * big_m > 0
    low = np.minimum(abs(m), abs(big_m)) / np.maximum(abs(m), abs(big_m))
    high = 1.0 / low
    assert definite[1:4].all()              # side, lift, roll: always sign-definite here
    assert np.all((ratio[definite] >= 4 * low[definite] * (1 - 1e-9))
                  & (ratio[definite] <= 4 * high[definite] * (1 + 1e-9)))


def test_nonlinear_needs_unity_admittance(coach):
    t = np.arange(500) * 0.02
    params = TurbulenceParameters(load_fluctuation="quasi_steady_nonlinear")
    comps = harmonic_components(25.0, 50.0, PERPENDICULAR, np.random.default_rng(2), params)
    with pytest.raises(ValueError, match="quasi_steady_nonlinear.*unity admittance"):
        turbulent_history(coach, 50.0, 25.0, PERPENDICULAR, t, 2.0, comps, AdmittanceSet())
    for unity in (None, unity_admittance_set()):
        turbulent_history(coach, 50.0, 25.0, PERPENDICULAR, t, 2.0, comps, unity)
        check_load_fluctuation("quasi_steady_nonlinear", unity)
    with pytest.raises(ValueError, match="quasi_steady_nonlinear"):
        check_load_fluctuation("quasi_steady_nonlinear", AdmittanceSet())
    with pytest.raises(ValueError, match="valid keys"):
        check_load_fluctuation("nonlinear", None)


def test_nonlinear_refuses_a_reversed_wind(coach):
    # u(t) < 0 turns the wind to the other side: a yaw angle below the table's 0 deg
    params = TurbulenceParameters(turbulence_intensity=2.0, load_fluctuation="quasi_steady_nonlinear")
    comps = harmonic_components(10.0, 20.0, PERPENDICULAR, np.random.default_rng(2), params)
    t = np.arange(5000) * 0.02
    assert (10.0 + component_fluctuations(t, comps)[0]).min() < 0
    with pytest.raises(ValueError, match="outside its table"):
        turbulent_history(coach, 20.0, 10.0, PERPENDICULAR, t, 2.0, comps, None)


# --- closed form of the load variance ----------------------------------------------------------------

@pytest.mark.validation
@pytest.mark.parametrize("speed_kmh, u", CASES)
def test_side_force_std_of_one_realisation_is_factor_times_in_band_sigma(coach, speed_kmh, u):
    # Over exactly one base period T = 1/df sampled at M = T/dt = 5000 points, the harmonics f_i = k_i df
    # (0 < k_i <= 1000 < M/2) are discretely orthogonal: the sample mean of u' is 0 and its sample
    # variance sum A_i^2 / 2 for any phases, so the record's side-force standard deviation is
    # deterministic: |G_y| sigma_u sqrt(band fraction). Only round-off remains (FFT and sums, ~1e-13
    # relative); tolerance 1e-10.
    v = speed_kmh / 3.6
    params = TurbulenceParameters()
    comps = harmonic_components(u, v, PERPENDICULAR, np.random.default_rng(11), params)
    t = np.arange(5000) * 0.02
    factor = load_sensitivity(coach, v, u, PERPENDICULAR)[1]
    sigma_band = 0.245 * u * math.sqrt(band_variance_fraction(u, v, PERPENDICULAR, params))
    hist = turbulent_history(coach, v, u, PERPENDICULAR, t, 0.0, comps, None)
    side = hist.front[:, 1] + hist.rear[:, 1]
    assert side.std() == pytest.approx(abs(factor) * sigma_band, rel=1e-10)
    assert side.mean() == pytest.approx(wind_frame_loads(coach, *relative_wind(v, u, PERPENDICULAR))[1],
                                        rel=1e-10)
    # with the admittance: each harmonic scaled by |X(f_i)|, variance sum A_i^2 |X_i|^2 / 2
    filtered = turbulent_history(coach, v, u, PERPENDICULAR, t, 0.0, comps, AdmittanceSet())
    x2 = admittance_matrix(comps.frequency_hz, comps.relative_speed_ms, comps.yaw_angle_rad,
                           comps.compound_length_m, AdmittanceSet())[1]
    expected = abs(factor) * math.sqrt(np.sum(comps.amplitude**2 * x2) / 2)
    assert (filtered.front[:, 1] + filtered.rear[:, 1]).std() == pytest.approx(expected, rel=1e-10)
    # rescaled to sigma_u: the full specified standard deviation
    full = harmonic_components(u, v, PERPENDICULAR, np.random.default_rng(11),
                               dataclasses.replace(params, rescale_to_sigma_u=True))
    rescaled = turbulent_history(coach, v, u, PERPENDICULAR, t, 0.0, full, None)
    assert (rescaled.front[:, 1] + rescaled.rear[:, 1]).std() == pytest.approx(abs(factor) * 0.245 * u,
                                                                                rel=1e-10)


# --- in-band variance and its rescaling --------------------------------------------------------------

def test_band_fraction_is_the_synthesised_share_and_rescaling_restores_sigma():
    u, v = 22.307, 140 / 3.6
    params = TurbulenceParameters()
    f, amplitude = harmonic_amplitudes(u, v, PERPENDICULAR, params)
    sigma2 = (0.245 * u) ** 2
    fraction = band_variance_fraction(u, v, PERPENDICULAR, params)
    assert fraction == pytest.approx(np.sum(amplitude**2) / 2 / sigma2, rel=1e-12)
    assert 0.93 < fraction < 0.96       # the documented 3.0 % above and 2.4 % below the band
    scaled = dataclasses.replace(params, rescale_to_sigma_u=True)
    _, amplitude_s = harmonic_amplitudes(u, v, PERPENDICULAR, scaled)
    assert np.sum(amplitude_s**2) / 2 == pytest.approx(sigma2, rel=1e-12)
    np.testing.assert_allclose(amplitude_s / amplitude, 1 / math.sqrt(fraction), rtol=1e-12)  # shape kept
    comps = harmonic_components(u, v, PERPENDICULAR, np.random.default_rng(1), scaled)
    assert comps.rescaled and comps.band_fraction == pytest.approx(fraction, rel=1e-12)
    assert band_variance_fraction(u, v, PERPENDICULAR, scaled) == fraction    # the share before rescaling
    assert band_variance_fraction(u, v, PERPENDICULAR, dataclasses.replace(params, turbulence_intensity=0.0)) == 1.0


@pytest.mark.validation
def test_integral_band_fraction_plus_the_parts_outside_is_the_whole_spectrum():
    # the "integral" share and the two tails, integrated independently, add up to the integral of eq. (4)
    # over all f (itself checked against its closed form in test_turbulence). Tolerance 1e-7: about 7x
    # the relative error quad is asked for in band_variance_fraction (1.5e-8); the tails are 2.4 % and
    # 3.0 % of sigma_u^2 (the values documented in TurbulenceParameters, to their printed digit)
    u, v = 22.307, 140 / 3.6
    params = TurbulenceParameters()
    sigma2 = (0.245 * u) ** 2
    step = params.frequency_step_hz
    spectrum = lambda x: float(cooper_spectrum(x, u, v, PERPENDICULAR, params))  # noqa: E731
    below = quad(spectrum, 0.0, params.min_frequency_hz - step / 2, epsrel=1e-11, limit=200)[0]
    above = quad(spectrum, params.max_frequency_hz + step / 2, np.inf, epsrel=1e-11, limit=200)[0]
    whole = quad(spectrum, 0.0, 1.0, epsrel=1e-11, limit=200)[0] + quad(spectrum, 1.0, np.inf, epsrel=1e-11,
                                                                        limit=200)[0]
    inside = band_variance_fraction(u, v, PERPENDICULAR, params, method="integral") * sigma2
    assert inside + below + above == pytest.approx(whole, rel=1e-7)
    assert below / sigma2 == pytest.approx(0.024, abs=5e-4) and above / sigma2 == pytest.approx(0.030, abs=5e-4)
    with pytest.raises(ValueError, match="valid keys"):
        band_variance_fraction(u, v, PERPENDICULAR, params, method="trapezoid")


# --- options as inputs --------------------------------------------------------------------------------

def test_options_are_record_fields_with_checked_keys():
    params = from_mapping(TurbulenceParameters, {"load_fluctuation": "seed_literal", "rescale_to_sigma_u": True})
    assert params.load_fluctuation == "seed_literal" and params.rescale_to_sigma_u
    echoed = as_dict(TurbulenceParameters())
    assert echoed["load_fluctuation"] == "linearised" and echoed["rescale_to_sigma_u"] is False
    with pytest.raises(InputError, match="valid keys"):
        from_mapping(TurbulenceParameters, {"load_fluctuation": "linear"})
    with pytest.raises(InputError, match="true or false"):
        from_mapping(TurbulenceParameters, {"rescale_to_sigma_u": "yes"})


def test_admittance_follows_the_spectrum_reference_speed():
    # the "turbulence_length" basis is the f~ of eq. (4): f L_u / |V_rel| by default, f L_u / v with
    # reference_velocity "train" (the seed's printed form); "vehicle_length" keeps |V_rel|
    u, v = 25.0, 60.0
    side = AdmittanceSet().side
    for reference, speed in (("relative", math.hypot(u, v)), ("train", v)):
        params = TurbulenceParameters(reference_velocity=reference)
        comps = harmonic_components(u, v, PERPENDICULAR, np.random.default_rng(3), params)
        c_u = longitudinal_weight(u, v, PERPENDICULAR)
        length = params.length_scale_m * math.sqrt(c_u + 0.706 * (1 - c_u))
        expected = comps.amplitude * np.sqrt(admittance_squared(comps.frequency_hz * length / speed, side,
                                                                comps.yaw_angle_rad))
        np.testing.assert_allclose(component_amplitudes(comps, AdmittanceSet())[1], expected, rtol=1e-12)
    vehicle = AdmittanceSet(frequency_basis="vehicle_length", vehicle_length_m=25.0)
    comps = harmonic_components(u, v, PERPENDICULAR, np.random.default_rng(3),
                                TurbulenceParameters(reference_velocity="train"))
    expected = comps.amplitude * np.sqrt(admittance_squared(comps.frequency_hz * 25.0 / math.hypot(u, v),
                                                            vehicle.side, comps.yaw_angle_rad))
    np.testing.assert_allclose(component_amplitudes(comps, vehicle)[1], expected, rtol=1e-12)
