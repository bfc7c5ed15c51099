"""The 2 Hz low-pass filter on wheel-unloading signals (EN 14067-6: 2 Hz; order and type not available).

Convention: ``FilterSettings.cutoff_hz`` is the -3 dB frequency of the filter *as applied*. A zero-phase
(forward-backward) application squares the magnitude of the designed filter, so the design frequency
is raised until the applied magnitude is 1/sqrt(2) at ``cutoff_hz`` (solved with scipy.optimize on the
exact digital response).

Default: second-order Butterworth applied forward-backward (zero phase, effective fourth-order
magnitude), -3 dB at 2 Hz. Rationale (assumption, the standard's order and type are not available):
Butterworth is maximally flat in the pass band, and zero phase keeps the time of the maximum unloading
and adds no delay; order and type are parameters so that their sensitivity can be shown.

Start transient: each pass starts in its steady state for the first sample it sees
(``scipy.signal.sosfilt_zi`` scaled by that sample), so a constant signal passes unchanged and the
simulations, which start at rest under static load with the loads ramped in (seed eq. 10), produce no
artificial start-up peak. No padding is used.
"""
from __future__ import annotations

import functools
import logging
import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

logger = logging.getLogger(__name__)

FILTER_SOURCE = ("2 Hz: EN 14067-6 as quoted by Heckmann & Grether 2015 sec. 4; order, type and "
                 "zero-phase application: assumption (not available to the project)")


def _signal():
    """scipy.signal, imported on first use (its import is slow, and static runs never need it)."""
    from scipy import signal
    return signal


def _butterworth(order, frequency_hz, sample_rate_hz):
    return _signal().butter(order, frequency_hz, btype="low", output="sos", fs=sample_rate_hz)


def _bessel(order, frequency_hz, sample_rate_hz):
    return _signal().bessel(order, frequency_hz, btype="low", norm="mag", output="sos",
                         fs=sample_rate_hz)


FILTER_KINDS = {"butterworth": _butterworth, "bessel": _bessel}
"""kind -> design function (order, design frequency [Hz], sample rate [Hz]) -> sos."""


@dataclass(frozen=True)
class FilterSettings:
    """Low-pass filter on the unloading signals.

    Parameters
    ----------
    cutoff_hz : float
        -3 dB frequency of the filter as applied. [Hz]
    order : int
        Order of the designed filter (zero phase doubles the magnitude roll-off). [-]
    kind : str
        Key of :data:`FILTER_KINDS`. [-]
    zero_phase : bool
        Forward-backward application (``sosfiltfilt``) if true, causal (``sosfilt``) otherwise. [-]
    source : str
        Provenance. [-]
    """

    cutoff_hz: float = 2.0
    order: int = 2
    kind: str = "butterworth"
    zero_phase: bool = True
    source: str = FILTER_SOURCE

    def __post_init__(self):
        if self.kind not in FILTER_KINDS:
            raise ValueError(f"unknown filter kind {self.kind!r}; valid keys: {sorted(FILTER_KINDS)}")
        if self.cutoff_hz <= 0 or int(self.order) != self.order or self.order < 1:
            raise ValueError("need cutoff_hz > 0 and an integer order >= 1")


def applied_gain(sos: np.ndarray, frequency_hz: ArrayLike, sample_rate_hz: float, zero_phase: bool) -> np.ndarray:
    """Magnitude of the filter as applied (|H|^2 for zero phase, |H| otherwise) [-].

    Parameters
    ----------
    sos : numpy.ndarray
        Second-order sections. [-]
    frequency_hz : array_like
        Frequencies. [Hz]
    sample_rate_hz : float
        Sampling rate. [Hz]
    zero_phase : bool
        Whether the filter is applied forward and backward. [-]
    """
    _, response = _signal().freqz_sos(sos, worN=np.atleast_1d(frequency_hz), fs=sample_rate_hz)
    magnitude = np.abs(response)
    return magnitude**2 if zero_phase else magnitude


def design_sos(settings: FilterSettings, sample_rate_hz: float) -> np.ndarray:
    """Second-order sections whose applied response is -3 dB at ``settings.cutoff_hz`` (cached).

    Parameters
    ----------
    settings : FilterSettings
        Filter definition. [-]
    sample_rate_hz : float
        Sampling rate, above twice the cutoff. [Hz]
    """
    return _design_sos_cached(settings, float(sample_rate_hz)).copy()


@functools.lru_cache(maxsize=64)
def _design_sos_cached(settings: FilterSettings, sample_rate_hz: float) -> np.ndarray:
    """Design by root finding on the design frequency.

    Notes
    -----
    Solves applied_gain(f_c; f_design) = 1/sqrt(2) for f_design with Brent's method; the applied
    gain at f_c rises monotonically with the design frequency.
    """
    nyquist = sample_rate_hz / 2.0
    if settings.cutoff_hz >= nyquist:
        raise ValueError(f"cutoff {settings.cutoff_hz} Hz is not below the Nyquist frequency "
                         f"{nyquist} Hz")
    design = FILTER_KINDS[settings.kind]

    def excess(frequency_hz):
        sos = design(settings.order, frequency_hz, sample_rate_hz)
        gain = applied_gain(sos, settings.cutoff_hz, sample_rate_hz, settings.zero_phase)[0]
        return gain - 1.0 / math.sqrt(2.0)

    upper = nyquist * (1.0 - 1e-9)
    if excess(upper) < 0:
        raise ValueError(f"no {settings.kind} design of order {settings.order} reaches -3 dB at "
                         f"{settings.cutoff_hz} Hz for a sample rate of {sample_rate_hz} Hz")
    from scipy import optimize  # lazy, see _signal
    design_hz = optimize.brentq(excess, settings.cutoff_hz * 1e-3, upper, xtol=1e-12, rtol=1e-13)
    return design(settings.order, design_hz, sample_rate_hz)


def lowpass(values: ArrayLike, time_step_s: float, settings: FilterSettings = FilterSettings()) -> np.ndarray:
    """Low-pass filter a uniformly sampled signal along its last axis.

    Parameters
    ----------
    values : array_like
        Signal(s), e.g. wheel unloading dQ/Q0, time along the last axis. [any]
    time_step_s : float
        Sampling interval. [s]
    settings : FilterSettings
        Filter definition (default: 2 Hz, as documented in the module). [-]

    Returns
    -------
    numpy.ndarray
        Filtered signal, same shape.
    """
    x = np.asarray(values, dtype=float)
    sos = design_sos(settings, 1.0 / time_step_s)
    if settings.zero_phase:
        return _signal().sosfiltfilt(sos, x, axis=-1, padtype=None)
    steady = _signal().sosfilt_zi(sos)                       # (n_sections, 2) for a unit input
    steady = steady.reshape((steady.shape[0],) + (1,) * (x.ndim - 1) + (2,))
    return _signal().sosfilt(sos, x, axis=-1, zi=steady * x[..., 0][None, ..., None])[0]


@dataclass(frozen=True)
class FilteredMaximum:
    """Maximum of the filtered unloading over time and running gears.

    Attributes
    ----------
    value : float
        max over t and gears of the filtered dQ/Q0. [-]
    gear_index : int
        Running gear where it occurs. [-]
    time_s : float
        Time at which it occurs. [s]
    """

    value: float
    gear_index: int
    time_s: float


def filtered_maximum(time_s: ArrayLike, unloading: ArrayLike, settings: FilterSettings = FilterSettings(),
                     start_time_s: float = 0.0) -> FilteredMaximum:
    """Filter the unloading of each running gear and take the maximum over time and gears.

    Parameters
    ----------
    time_s : array_like
        Uniform time grid, shape (n_t,). [s]
    unloading : array_like
        dQ/Q0 per running gear, shape (n_gears, n_t). [-]
    settings : FilterSettings
        Filter definition. [-]
    start_time_s : float
        Samples before this time are filtered but not searched (e.g. to skip the load ramp); in a run that ends
        before it (an overturning in the ramp), all are. [s]
    """
    t = np.asarray(time_s, dtype=float)
    steps = np.diff(t)
    if np.ptp(steps) > 1e-9 * steps.mean():
        raise ValueError("filtered_maximum needs a uniform time grid")
    filtered = np.atleast_2d(lowpass(unloading, float(steps.mean()), settings))
    window = t >= start_time_s
    if not window.any():     # a run that ended before the start (the car overturned in the ramp): all samples
        window[:] = True
    gear, index = np.unravel_index(np.argmax(filtered[:, window]), filtered[:, window].shape)
    return FilteredMaximum(float(filtered[gear, window][index]), int(gear),
                           float(t[window][index]))
