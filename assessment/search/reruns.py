"""Reruns in windows: an evaluation near an earlier one simulates only where its maximum can lie.

A critical-wind search evaluates the same load histories (one turbulence realisation, one gust placement)
at wind speeds a few per cent apart, and each evaluation's result is the maximum over time of the filtered
unloading (seed sec. 2.4). The instant of that maximum hardly moves between such evaluations: the loads of
every instant grow with the wind speed by nearly the same factor (side force, lift and roll moment of
eq. (1)-(2), mean and fluctuation alike). So after a full run at u_ref, a run at u within
:data:`MAX_STEP` of it is simulated only in *windows*: around the instants where the filtered unloading at
u_ref came within :data:`MARGIN` of its maximum, each window started :func:`lead_s` earlier from the state
the full run recorded there (a model that can restart, ``vehicles.contract``).

What makes a window's values those of the full run at u:

* **Settling.** A run started from the state of the run at u_ref forgets it within the model's
  settling time (``restart_settling_s`` near the reference's mean loads: ten time constants of the model's
  slowest mode linearised there; five-mass 25.6 s on the default coach, to within 2e-6 in dQ/Q0 for steps of
  -10 to +10 %, 71 s on a vehicle with a slowly decaying mode, whose windows then cover too much of the run;
  the multibody car about 30 s, to within 2e-5 for steps of -10 to +3 %); the 2 Hz
  filter's own start and end transients take :data:`FILTER_TAIL_PERIODS` periods of its cut-off. Only
  the samples after both, and before the end transient, count. A window that starts at t = 0 starts from
  the equilibrium without wind, which every run shares: it is exact from its start. A model with no settling
  estimate at the reference (no loaded equilibrium or linearisation there) gets only such windows.
* **No instant outside the windows overtakes.** Outside them the unloading at u_ref lay below
  (1 - MARGIN) of its maximum M_ref. The growth ratios F(t; u) / F(t; u_ref) of the window samples above
  that level are measured; the evaluation is accepted only when an outside instant growing by the largest
  measured ratio *times the measured spread of the ratios* (a factor of safety on the spread) would still
  stay below the window's maximum: (1 - MARGIN) M_ref r_hi (r_hi / r_lo) < M(u), with F the largest value
  over the running gears at an instant. Otherwise, as when the windows would cover more than
  :data:`MAX_WINDOWED_SHARE` of the runs or a window fails (its solver, or its run overturns), the
  evaluation is a full run.

This is a heuristic bound, not a proof: it assumes that no instant outside the windows grows faster with
the wind speed than the spread measured inside them. Its check is empirical: the full stochastic CWC of the
default coach (300 realisation searches) gives every realisation's critical wind speed within 1.2e-5 m/s of
the searches without windows (docs/benchmarks.md); ``search.windowed_reruns: false`` runs every evaluation in full.
"""
from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from assessment.settings.wind_models import largest_filtered_unloading
from vehicles.contract import RunState

MARGIN = 0.05
"""Instants whose filtered unloading at the reference wind speed lies within this fraction of its maximum get
a window [-]."""
MAX_STEP = 0.10
"""Largest relative difference of the wind speed from the reference run's for a rerun in windows [-]."""
MAX_WINDOWED_SHARE = 0.75
"""Windows that would simulate more than this share of the runs' time make a full run instead [-]."""
STATE_PERIOD_S = 1.0
"""The full runs record their state this often (the windows start at these instants) [s]."""
FILTER_TAIL_PERIODS = 8.0
"""The zero-phase filter's transients at a window's start and end are allowed this many periods of its
cut-off frequency (4 s at 2 Hz; the default second-order Butterworth's impulse response falls below 3e-9 of its
first value after 2 s, below 1e-10 after 2.3 s)."""


def lead_s(settling_s: float, filter_cutoff_hz: float) -> float:
    """How long before the first counted sample a window starts: the model's settling and the filter's
    start transient [s]."""
    return settling_s + filter_tail_s(filter_cutoff_hz)


def filter_tail_s(filter_cutoff_hz: float) -> float:
    """Time allowed for the filter's transient at either end of a window [s]."""
    return FILTER_TAIL_PERIODS / filter_cutoff_hz


@dataclass(frozen=True)
class Window:
    """A stretch of one run to simulate: from a recorded state to ``end_s``, counted on [count_from_s,
    count_to_s].

    Attributes
    ----------
    run : int
        Index of the run (the wind model's order).
    start : vehicles.contract.RunState
        The reference run's state where the window starts.
    count_from_s, count_to_s : float
        The samples that count [s].
    end_s : float
        Where the simulation of the window ends [s].
    """

    run: int
    start: RunState
    count_from_s: float
    count_to_s: float
    end_s: float


@dataclass(frozen=True)
class Reference:
    """A full evaluation that windows start from.

    Attributes
    ----------
    wind_speed_ms : float
        Its (mean) wind speed [m/s].
    time_s : list of ndarray
        Each run's time grid [s].
    filtered : list of ndarray, shape (n, n_gears)
        Each run's filtered unloading [-].
    states : list of tuple of RunState
        Each run's recorded states, in time order.
    end_times_s : list of float
        Each run's simulated time [s].
    """

    wind_speed_ms: float
    time_s: list
    filtered: list
    states: list
    end_times_s: list

    def maximum(self, start_time_s: float) -> float:
        """The largest filtered unloading from the assessment start on, over runs and running gears [-]
        (``assessment.settings.wind_models.largest_filtered_unloading``, as the evaluation reads it)."""
        return largest_filtered_unloading(self.time_s, self.filtered, start_time_s).value


def plan_windows(ref: Reference, wind_speed_ms: float, start_time_s: float, settling_s: float,
                 filter_cutoff_hz: float) -> list[Window] | None:
    """The windows of a rerun at ``wind_speed_ms``, or None when it must be a full run.

    Parameters
    ----------
    ref : Reference
        The full evaluation.
    wind_speed_ms : float
        The rerun's wind speed [m/s].
    start_time_s : float
        The assessment start (samples before it are not searched) [s].
    settling_s : float
        The model's ``restart_settling_s`` near the reference's loads [s].
    filter_cutoff_hz : float
        The unloading filter's cut-off [Hz].
    """
    if not (ref.wind_speed_ms > 0 and abs(wind_speed_ms / ref.wind_speed_ms - 1.0) <= MAX_STEP):
        return None
    peak = ref.maximum(start_time_s)
    if not (math.isfinite(peak) and peak > 0):
        return None
    lead, tail = lead_s(settling_s, filter_cutoff_hz), filter_tail_s(filter_cutoff_hz)
    windows = []
    for k, (t, f, states, end) in enumerate(zip(ref.time_s, ref.filtered, ref.states, ref.end_times_s,
                                                strict=True)):
        hot = t[(t >= start_time_s) & (f.max(axis=1) >= (1.0 - MARGIN) * peak)]
        if not len(hot):
            continue
        if not states:
            return None
        # clusters: a gap longer than a window's lead and tail is cheaper to restart across than to simulate
        breaks = np.flatnonzero(np.diff(hot) > lead + tail) + 1
        for first, last in ((c[0], c[-1]) for c in np.split(hot, breaks)):
            start = _state_before(states, first - lead)
            exact = start.time_s <= states[0].time_s     # the run's own start: the shared rest state
            step = t[1] - t[0]     # the window ends on the run's time grid (a run keeps its fixed step)
            end_s = min(end, float(t[0] + math.ceil((last + tail - t[0]) / step - 1e-9) * step))
            count_to = end if end_s >= end else end_s - tail
            windows.append(Window(k, start, start.time_s if exact else start.time_s + lead, count_to, end_s))
    simulated = sum(w.end_s - w.start.time_s for w in windows)
    if not windows or simulated > MAX_WINDOWED_SHARE * sum(ref.end_times_s):
        return None
    return windows


def _state_before(states: Sequence[RunState], time_s: float) -> RunState:
    """The latest recorded state at or before ``time_s`` (the first one before the first)."""
    times = [s.time_s for s in states]
    i = int(np.searchsorted(times, time_s + 1e-9, side="right")) - 1
    return states[max(i, 0)]


def read_windows(ref: Reference, windows: Sequence[Window], time_s: Sequence[np.ndarray],
                 filtered: Sequence[np.ndarray], start_time_s: float) -> tuple[np.ndarray, tuple] | None:
    """dQ/Q0 per running gear and the place of the maximum, (run, running gear, time [s]), from the windows'
    filtered unloading; None when the growth-ratio test of the module docstring fails.

    Parameters
    ----------
    ref : Reference
        The full evaluation the windows were planned on.
    windows : sequence of Window
        The windows.
    time_s, filtered : sequence of ndarray
        Each window's time grid [s] and filtered unloading, shape (n, n_gears) [-].
    start_time_s : float
        The assessment start [s].

    Notes
    -----
    The value of the critical running gear is the maximum of the run at u; another running gear's may be
    lower than its own maximum over the whole run (it is read in the windows only). The search uses the
    largest value and its running gear.
    """
    peak_ref = ref.maximum(start_time_s)
    level = (1.0 - MARGIN) * peak_ref
    per_gear, place, best, ratios = None, None, -np.inf, []
    for w, t, f in zip(windows, time_s, filtered, strict=True):
        counted = (t >= w.count_from_s - 1e-9) & (t <= w.count_to_s + 1e-9) & (t >= start_time_s)
        if not counted.any():
            return None
        tc, fc = t[counted], f[counted]
        t_ref, f_ref = ref.time_s[w.run], ref.filtered[w.run]
        idx = np.rint((tc - t_ref[0]) / (t_ref[1] - t_ref[0])).astype(int)
        if idx.min() < 0 or idx.max() >= len(t_ref) or np.abs(t_ref[idx] - tc).max() > 1e-6:
            return None       # not the reference's time grid
        now, before = fc.max(axis=1), f_ref[idx].max(axis=1)
        hot = before >= level
        if (now[hot] <= 0).any():
            return None
        ratios.append(now[hot] / before[hot])
        peaks = fc.max(axis=0)
        i, g = np.unravel_index(int(np.argmax(fc)), fc.shape)
        if fc[i, g] > best:
            best, place = float(fc[i, g]), (w.run, int(g), float(tc[i]))
        per_gear = peaks if per_gear is None else np.maximum(per_gear, peaks)
    r = np.concatenate(ratios)
    if not len(r):
        return None
    r_lo, r_hi = float(r.min()), float(r.max())
    if not level * r_hi * (r_hi / r_lo) < best:
        return None
    return per_gear, place
