"""Cooper spectrum, c_u, harmonic synthesis (direct and inverse FFT), statistics of generated series."""
import math
from pathlib import Path

import numpy as np
import pytest
from scipy import signal, special, stats
from scipy.integrate import quad

from wind.admittance import AdmittanceSet
from wind.turbulence import (
    TurbulenceParameters, component_fluctuations, cooper_spectrum, harmonic_amplitudes,
    harmonic_components, harmonic_sum, longitudinal_weight, simulation_duration_s,
    synthesise_uniform,
)

U_FIG16 = 22.307          # seed Fig. 16 [m/s]
V_FIG16 = 140.0 / 3.6     # [m/s]
PERPENDICULAR = math.pi / 2


def _path_angle_cos2(u, v, beta_w):
    """Independent vector form: cos^2 of the angle between the path through the frozen field
    (V_s = v e_x - w) and the wind w = u (-cos beta_w, sin beta_w)."""
    w = u * np.array([-math.cos(beta_w), math.sin(beta_w)])
    path = np.array([v, 0.0]) - w
    return float(np.dot(path, w) ** 2 / (np.dot(path, path) * np.dot(w, w)))


@pytest.mark.parametrize("beta_w_deg", [0.0, 30.0, 60.0, 90.0, 120.0, 170.0])
def test_longitudinal_weight_limits_and_vector_form(beta_w_deg):
    beta_w = math.radians(beta_w_deg)
    # v -> 0: a fixed point sees longitudinal turbulence only
    assert longitudinal_weight(20.0, 1e-9, beta_w) == pytest.approx(1.0, abs=1e-12)
    # u -> 0: the path is the track, c_u = cos^2 beta_w
    assert longitudinal_weight(1e-9, 50.0, beta_w) == pytest.approx(math.cos(beta_w) ** 2, abs=1e-9)
    assert longitudinal_weight(25.0, 70.0, beta_w) == pytest.approx(
        _path_angle_cos2(25.0, 70.0, beta_w), rel=1e-12)


def _von_karman_integrals():
    """Closed-form integrals over 0 < x < inf of the two normalised parts of eq. (4):
    int (1 + a x^2)^-p dx = sqrt(pi) G(p - 1/2) / (2 G(p) sqrt(a)),
    int x^2 (1 + a x^2)^-p dx = sqrt(pi) G(p - 3/2) / (4 G(p) a^(3/2)), a = 70.8."""
    a, g = 70.8, special.gamma
    longitudinal = 4 * math.sqrt(math.pi) * g(1 / 3) / (2 * g(5 / 6) * math.sqrt(a))
    lateral = 4 * (0.5 * math.sqrt(math.pi) * g(4 / 3) / (2 * g(11 / 6) * math.sqrt(a))
                   + 94.4 * math.sqrt(math.pi) * g(1 / 3) / (4 * g(11 / 6) * a**1.5))
    return longitudinal, lateral


@pytest.mark.validation
@pytest.mark.parametrize("u, v, beta_w_deg", [(20.0, 0.0, 90.0), (22.307, 38.9, 90.0),
                                              (30.0, 111.1, 90.0), (15.0, 60.0, 45.0)])
def test_spectrum_integral_closed_form(u, v, beta_w_deg):
    # Both parts integrate to sigma^2 up to the rounding of the printed constants 70.8 and 94.4
    # (about 0.99985 sigma^2); the closed form makes the check exact. Tolerance: quad's 1e-10
    # requested relative error, times 100.
    beta_w = math.radians(beta_w_deg)
    sigma2 = (0.245 * u) ** 2
    c_u = longitudinal_weight(u, v, beta_w)
    longitudinal, lateral = _von_karman_integrals()
    assert longitudinal == pytest.approx(1.0, abs=3e-4) and lateral == pytest.approx(1.0, abs=3e-4)
    spectrum = lambda f: float(cooper_spectrum(f, u, v, beta_w))  # noqa: E731
    total = (quad(spectrum, 0.0, 1.0, limit=200, epsrel=1e-11)[0]
             + quad(spectrum, 1.0, np.inf, limit=200, epsrel=1e-11)[0])
    assert total == pytest.approx(sigma2 * (c_u * longitudinal + (1 - c_u) * lateral), rel=1e-8)


@pytest.mark.validation
def test_standstill_is_fixed_point_von_karman():
    # ESDU / von Karman longitudinal spectrum, written here independently:
    # f S / sigma^2 = 4 x / (1 + 70.8 x^2)^(5/6), x = f xLu / u
    u, xlu = 20.0, 96.0395
    f = np.logspace(-3, 1, 50)
    x = f * xlu / u
    expected = (0.245 * u) ** 2 * 4.0 * x / (1.0 + 70.8 * x**2) ** (5.0 / 6.0) / f
    assert cooper_spectrum(f, u, 0.0, PERPENDICULAR) == pytest.approx(expected, rel=1e-12)


@pytest.mark.validation
def test_lateral_part_is_von_karman_lateral_with_half_length():
    # u -> 0 at beta_w = 90 deg gives c_u = 0: pure lateral spectrum with L_u = xLu sqrt(0.706) and
    # f~ = f L_u / v. ESDU lateral form with L_v = L_u / 2 (isotropy), x_v = f L_v / V:
    # f S / sigma^2 = 4 x_v (1 + 755.2 x_v^2) / (1 + 283.2 x_v^2)^(11/6)
    u, v = 1e-6, 60.0
    params = TurbulenceParameters()
    length_v = params.length_scale_m * math.sqrt(0.706) / 2.0
    f = np.logspace(-3, 1, 50)
    speed = math.hypot(v, u)
    xv = f * length_v / speed
    expected = (0.245 * u) ** 2 * 4 * xv * (1 + 755.2 * xv**2) / (1 + 283.2 * xv**2) ** (11 / 6) / f
    assert cooper_spectrum(f, u, v, PERPENDICULAR, params) == pytest.approx(expected, rel=1e-9)


def test_train_reference_velocity_is_seed_literal():
    # with u << v the two readings of f~ coincide (|V_rel| -> v); at standstill "train" is undefined
    relative = TurbulenceParameters()
    train = TurbulenceParameters(reference_velocity="train")
    f = np.logspace(-2, 1, 20)
    assert cooper_spectrum(f, 1e-3, 80.0, 1.0, train) == pytest.approx(
        cooper_spectrum(f, 1e-3, 80.0, 1.0, relative), rel=1e-4)
    with pytest.raises(ValueError, match="reference"):
        cooper_spectrum(f, 20.0, 0.0, 1.0, train)
    with pytest.raises(ValueError, match="valid keys"):
        TurbulenceParameters(reference_velocity="air")


def test_default_grid_is_integer_multiples_of_base_frequency():
    f = TurbulenceParameters().frequencies_hz()
    assert f.size == 1000 and f[0] == pytest.approx(0.01) and f[-1] == pytest.approx(10.0)
    assert np.allclose(f / 0.01, np.arange(1, 1001), atol=1e-9)


def test_simulation_duration():
    assert simulation_duration_s() == pytest.approx(110.0)
    assert simulation_duration_s(0.02, 5.0) == pytest.approx(55.0)


def _realisation(seed, params=TurbulenceParameters()):
    return harmonic_components(U_FIG16, V_FIG16, PERPENDICULAR, np.random.default_rng(seed), params)


def test_ifft_equals_harmonic_sum_110s_six_components():
    components = _realisation(3)
    time = np.arange(22_001) * 0.005          # 110 s at 5 ms, not a multiple of the 100 s period
    fast = component_fluctuations(time, components, AdmittanceSet(), method="ifft")
    direct = component_fluctuations(time, components, AdmittanceSet(), method="direct")
    assert fast.shape == (6, time.size)
    assert np.max(np.abs(fast - direct)) <= 1e-9 * np.max(np.abs(direct))


def test_ifft_exact_for_shifted_grid_and_start_time():
    # f_1 not a multiple of df and t_0 != 0: the carrier form must still match the direct sum
    f = 0.013 + 0.02 * np.arange(300)
    rng = np.random.default_rng(11)
    amplitude, phase = rng.uniform(0.1, 1.0, f.size), rng.uniform(0, 2 * np.pi, f.size)
    dt, n, t0 = 0.01, 12_345, 7.3
    fast = synthesise_uniform(dt, n, f, amplitude, phase, start_time_s=t0)
    direct = harmonic_sum(t0 + dt * np.arange(n), f, amplitude, phase)
    assert np.max(np.abs(fast - direct)) <= 1e-9 * np.max(np.abs(direct))
    with pytest.raises(ValueError, match="whole number"):
        synthesise_uniform(0.0071, 100, f, amplitude, phase)


def test_same_seed_same_series_different_seed_different():
    time = np.arange(20_000) * 0.005
    first = component_fluctuations(time, _realisation(42))[1]
    again = component_fluctuations(time, _realisation(42))[1]
    other = component_fluctuations(time, _realisation(43))[1]
    assert np.array_equal(first, again)
    # independent phases: the correlation over one period is ~N(0, 1/n_eff); |r| > 0.9 would be
    # a copy, not chance
    assert abs(np.corrcoef(first, other)[0, 1]) < 0.9
    assert np.max(np.abs(first - other)) > 0.5 * first.std()


def test_one_period_parseval_mean_and_variance_exact():
    # harmonics f_i = i df are orthogonal over T = 1/df: mean 0 and variance sum A_i^2/2 exactly
    components = _realisation(5)
    series = component_fluctuations(np.arange(20_000) * 0.005, components)[0]
    assert abs(series.mean()) < 1e-12 * series.std()
    assert np.mean(series**2) == pytest.approx(components.variance, rel=1e-10)


@pytest.mark.validation
def test_band_variance_matches_integral_of_spectrum():
    # sum A_i^2/2 = sum S(f_i) df is the midpoint rule for the integral over [f_1 - df/2, f_n + df/2];
    # its error is bounded by (b - a) df^2 max|S''| / 24 (S'' estimated by finite differences).
    params = TurbulenceParameters()
    f, amplitude = harmonic_amplitudes(U_FIG16, V_FIG16, PERPENDICULAR, params)
    step = params.frequency_step_hz
    low, high = f[0] - step / 2, f[-1] + step / 2
    spectrum = lambda x: cooper_spectrum(x, U_FIG16, V_FIG16, PERPENDICULAR, params)  # noqa: E731
    exact = quad(lambda x: float(spectrum(x)), low, high, limit=400, epsrel=1e-10)[0]
    fine = np.linspace(low, high, 200_001)
    second = np.gradient(np.gradient(spectrum(fine), fine), fine)
    bound = (high - low) * step**2 * np.max(np.abs(second)) / 24.0
    assert abs(np.sum(amplitude**2) / 2.0 - exact) <= bound + 1e-9 * exact


def test_mean_over_110s_within_statistical_band():
    # Over [0, T] the time average of A sin(2 pi f t + phi) has variance
    # A^2 (1 - cos(2 pi f T)) / (2 pi f T)^2 for a uniform phase; 300 realisations give a
    # chi-square test of the spread of the means and a z-test of their average (4 sigma each).
    params = TurbulenceParameters()
    f, amplitude = harmonic_amplitudes(U_FIG16, V_FIG16, PERPENDICULAR, params)
    duration = 110.0
    var_mean = np.sum(amplitude**2 * (1 - np.cos(2 * np.pi * f * duration))
                      / (2 * np.pi * f * duration) ** 2)
    time = np.linspace(0.0, duration, 22_001)
    weights = np.full(time.size, 1.0)
    weights[[0, -1]] = 0.5                     # trapezoidal time average = integral mean
    rng = np.random.default_rng(2024)
    n = 300
    means = np.empty(n)
    for k in range(n):
        phase = rng.uniform(0, 2 * np.pi, f.size)
        series = synthesise_uniform(0.005, time.size, f, amplitude, phase)
        means[k] = np.sum(weights * series) / np.sum(weights)
    assert abs(means.mean()) < 4.0 * math.sqrt(var_mean / n)
    ratio = means.var(ddof=1) / var_mean
    low, high = stats.chi2.ppf([3e-5, 1 - 3e-5], n - 1) / (n - 1)
    assert low < ratio < high


def _welch_dof(window, overlap, n_segments):
    """Equivalent degrees of freedom of a Welch estimate (Welch 1967, eq. for overlapped segments)."""
    shift = len(window) - overlap
    rho = [np.sum(window[: len(window) - j * shift] * window[j * shift:]) ** 2
           / np.sum(window**2) ** 2 for j in range(1, n_segments) if j * shift < len(window)]
    correction = 1 + 2 * sum((1 - (j + 1) / n_segments) * r for j, r in enumerate(rho))
    return 2 * n_segments / correction


@pytest.mark.validation
def test_welch_psd_matches_target_within_chi_square_band():
    # a long series: df = 0.001 Hz (period 1000 s), 10 000 harmonics up to 10 Hz, fs = 50 Hz
    params = TurbulenceParameters(min_frequency_hz=0.001, max_frequency_hz=10.0,
                                  n_frequencies=10_000)
    components = _realisation(7, params)
    fs, nperseg = 50.0, 1000
    series = synthesise_uniform(1 / fs, 50_000, components.frequency_hz, components.amplitude,
                                components.phase_rad)
    freq, psd = signal.welch(series, fs=fs, window="hann", nperseg=nperseg, noverlap=nperseg // 2)
    band = (freq >= 0.5) & (freq <= 8.0)       # resolved: >= 10 bins, below the grid's top
    ratio = psd[band] / cooper_spectrum(freq[band], U_FIG16, V_FIG16, PERPENDICULAR, params)
    window = signal.get_window("hann", nperseg)
    n_segments = (series.size - nperseg) // (nperseg // 2) + 1
    dof = _welch_dof(window, nperseg // 2, n_segments)
    # each bin ~ chi2(dof)/dof for a Gaussian process: Bonferroni over the bins for a family-wise
    # level of 1e-3. With fixed amplitudes and a record of exactly one period the random-phase series
    # scatters less than a Gaussian one (observed spread about a third), so the band is conservative;
    # it still rejects an amplitude error of sqrt(2) (ratio 0.5 or 2).
    alpha = 1e-3 / band.sum()
    low, high = stats.chi2.ppf([alpha / 2, 1 - alpha / 2], dof) / dof
    assert np.all((ratio > low) & (ratio < high))
    # the band average: variance 2/dof (1 + 2 sum_k rho_k^2)/n_bins, rho_k the correlation of bins
    # k apart of the window's spectrum (4/9 and 1/36 for Hann); 4 sigma
    w2 = window**2
    rho2 = [abs(np.sum(w2 * np.exp(-2j * np.pi * k * np.arange(nperseg) / nperseg))
                / np.sum(w2)) ** 2 for k in (1, 2, 3)]
    sd = math.sqrt(2 / dof * (1 + 2 * sum(rho2)) / band.sum())
    assert abs(ratio.mean() - 1.0) < 4 * sd


def test_zero_intensity_gives_zero_fluctuations():
    params = TurbulenceParameters(turbulence_intensity=0.0)
    series = component_fluctuations(np.arange(1000) * 0.01, _realisation(1, params))
    assert np.all(series == 0.0)


def test_modules_import_with_exudyn_blocked():
    import subprocess
    import sys

    code = ("import sys; sys.modules['exudyn'] = None\n"
            "import wind.turbulence, wind.admittance, wind.gust\n"
            "import assessment.criterion.filtering, assessment.criterion.statistics, assessment.plots.wind\n")
    root = Path(__file__).resolve().parents[2]
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60,
                          cwd=root)
    assert done.returncode == 0, done.stderr
