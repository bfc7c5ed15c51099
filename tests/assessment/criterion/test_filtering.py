"""2 Hz low-pass filter on the unloading signals."""
import math

import numpy as np
import pytest

from assessment.criterion.filtering import (
    FilterSettings, applied_gain, design_sos, filtered_maximum, lowpass,
)

FS = 200.0            # 5 ms, the simulations' output step
ALL_SETTINGS = [FilterSettings(kind=k, order=n, zero_phase=z)
                for k in ("butterworth", "bessel") for n in (1, 2, 4) for z in (True, False)]


def _fitted_amplitude(time, series, frequency):
    """Least-squares amplitude of a sinusoid of known frequency (exact for a pure sinusoid)."""
    basis = np.column_stack([np.sin(2 * np.pi * frequency * time), np.cos(2 * np.pi * frequency * time)])
    coefficients, *_ = np.linalg.lstsq(basis, series, rcond=None)
    return float(np.hypot(*coefficients))


@pytest.mark.parametrize("settings", [FilterSettings(), FilterSettings(zero_phase=False),
                                      FilterSettings(kind="bessel", order=4)])
def test_minus_3db_at_2hz_in_the_time_domain(settings):
    # filter a unit 2 Hz sine over 60 s and fit its amplitude on 10..50 s, where the start and end
    # transients (time constants ~0.1 s) have died out to far below 1e-9
    time = np.arange(0.0, 60.0, 1 / FS)
    out = lowpass(np.sin(2 * np.pi * 2.0 * time), 1 / FS, settings)
    middle = (time > 10) & (time < 50)
    assert _fitted_amplitude(time[middle], out[middle], 2.0) == pytest.approx(1 / math.sqrt(2),
                                                                              rel=1e-7)


@pytest.mark.validation
@pytest.mark.parametrize("order", [1, 2, 3, 4])
def test_zero_phase_butterworth_closed_form(order):
    # bilinear Butterworth: |H|^2 = 1/(1 + (tan(pi f/fs)/tan(pi f_d/fs))^(2n)); applied twice, the
    # -3 dB condition at 2 Hz gives (tan(2 pi/fs)/tan(pi f_d/fs))^(2n) = sqrt(2) - 1, hence
    # G(f) = 1/(1 + (sqrt(2) - 1)(tan(pi f/fs)/tan(2 pi/fs))^(2n))
    settings = FilterSettings(order=order)
    f = np.array([0.0, 0.5, 1.0, 2.0, 3.0, 5.0, 10.0])
    ratio = np.tan(np.pi * f / FS) / np.tan(np.pi * 2.0 / FS)
    expected = 1.0 / (1.0 + (math.sqrt(2) - 1) * ratio ** (2 * order))
    got = applied_gain(design_sos(settings, FS), f, FS, zero_phase=True)
    assert got == pytest.approx(expected, rel=1e-9)


@pytest.mark.parametrize("settings", ALL_SETTINGS)
def test_constant_passes_unchanged_and_dc_gain_one(settings):
    constant = np.full((2, 3000), 0.43)
    assert lowpass(constant, 1 / FS, settings) == pytest.approx(constant, abs=1e-13)
    assert applied_gain(design_sos(settings, FS), 0.0, FS, settings.zero_phase)[0] == pytest.approx(
        1.0, abs=1e-12)


def test_filtered_maximum_over_time_and_gears():
    time = np.arange(0.0, 20.0, 1 / FS)
    unloading = np.vstack([np.full(time.size, 0.3), 0.5 + 0.2 * np.sin(2 * np.pi * 0.05 * time)])
    result = filtered_maximum(time, unloading)
    # a 0.05 Hz sine is passed with gain 1 - O((0.05/2)^8): max at t = 5 s on gear 1
    assert result.gear_index == 1
    assert result.value == pytest.approx(0.7, abs=1e-6)
    assert result.time_s == pytest.approx(5.0, abs=1 / FS)


def test_short_spike_is_attenuated():
    time = np.arange(0.0, 10.0, 1 / FS)
    spike = np.where(np.abs(time - 5.0) < 0.006, 1.0, 0.0)      # 3 samples of 15 ms
    # the response of a 15 ms pulse is about its area times the peak of the impulse response
    # (~2 f_c ~ 4 /s for a 2 Hz filter): ~0.06, far below 1
    assert filtered_maximum(time, spike[None, :]).value < 0.15


def test_invalid_settings():
    with pytest.raises(ValueError, match="valid keys"):
        FilterSettings(kind="chebyshev")
    with pytest.raises(ValueError, match="Nyquist"):
        design_sos(FilterSettings(cutoff_hz=60.0), 100.0)
    with pytest.raises(ValueError, match="integer order"):
        FilterSettings(order=0)
