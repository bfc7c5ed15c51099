"""What every wind model shares: the base class :class:`WindModel` (what a model says about itself and the
defaults: bracket, reading a run's maximum filtered unloading, the reported speed), a point's context, a run,
the assessed instant and the filtered unloading of a run."""
from __future__ import annotations

import functools
from collections.abc import Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from assessment.criterion.filtering import filtered_maximum, lowpass
from assessment.criterion.reference import WIND_SPEED_DEFINITIONS
from assessment.criterion.unloading import gear_unloading

if TYPE_CHECKING:
    from vehicles.contract import CaseResult
# The methods take the scenario record (assessment.settings.scenario.Scenario) unannotated: the record imports
# this table (its wind_model choices), and the import goes one way.

UNSTEADY_BLOCKS = ("gust", "turbulence", "admittance", "unsteady")
"""The scenario's own blocks of wind-model parameters (run.json's ``unsteady_constants``)."""
SETTLE_WINDOW_S = 2.0
"""A steady-wind transient run counts as settled when its filtered unloading changes by less than
:data:`SETTLE_TOLERANCE` over this final window [s]."""
SETTLE_TOLERANCE = 1e-4


def overturning_clipped(result: CaseResult) -> np.ndarray:
    """dQ/Q0 per running gear of a run; for a run that ended in overturning, limited to 1.

    A lifted wheel carries nothing, so dQ/Q0 = 1 is the end of the scale; the last samples of a run
    that the solver could not continue (the car tipping over) hold forces of a diverging state, which
    must not enter the filtered maximum or the search's next step.
    """
    u = gear_unloading(result.wheel_loads, result.static_wheel_loads)
    return np.minimum(u, 1.0) if result.overturned else u


def overturned_peaks(peaks: np.ndarray, clipped: np.ndarray) -> np.ndarray:
    """Per running gear of an overturned run: at least the final dQ/Q0 (1 on the lifted gear), at most 1.

    The run ends while the unloading still rises (the solver stops on the tipping car), where the 2 Hz
    filter's end padding extrapolates that rise beyond 1; a lifted wheel cannot unload more than fully.
    """
    return np.minimum(np.maximum(peaks, clipped[-1]), 1.0)


@dataclass(frozen=True)
class Run:
    """One transient run of an evaluation: its load history, the wind at each running gear, its length."""

    history: object              # wind.loads.LoadHistory
    wind: object
    """The wind at each running gear, (n_gears, n_t) [m/s], or a function that computes it: only the time-history
    files read it (:attr:`wind_at_gears_ms`), and synthesising the turbulent wind there is a sizeable part of a
    run's load synthesis (docs/benchmarks.md, "A run without element sensors")."""
    end_time_s: float

    @functools.cached_property
    def wind_at_gears_ms(self) -> np.ndarray:
        """(n_gears, n_t) [m/s]."""
        return self.wind() if callable(self.wind) else self.wind


@dataclass(frozen=True)
class PointContext:
    """What the load histories of one point depend on (besides the wind speed)."""

    aerodynamics: object          # wind.coefficients.AeroCoefficients
    scenario: object              # assessment.settings.scenario.Scenario
    train_speed_ms: float
    wind_angle_rad: float
    gear_positions_m: tuple
    time_step_s: float
    realisation: int = -1

    def common(self) -> dict:
        return dict(wind_side=self.scenario.wind_side, air_density=self.scenario.air_density)


@dataclass(frozen=True)
class AssessedInstant:
    """Where in its runs an evaluation's result is read: the instant a figure marks (seed Fig. 17, 18).

    Attributes
    ----------
    run : int
        Index of the run (the order of ``WindModel.runs``).
    gear : int
        Running gear (contract order, front first).
    sample : int
        Index of the sample in the run's time grid.
    time_s : float
        Its time [s].
    value : float
        The filtered unloading there [-].
    """

    run: int
    gear: int
    sample: int
    time_s: float
    value: float


def largest_filtered_unloading(time_s: Sequence[np.ndarray], filtered: Sequence[np.ndarray],
                               start_time_s: float = 0.0) -> AssessedInstant:
    """The largest filtered unloading over runs, running gears and time.

    Parameters
    ----------
    time_s : sequence of ndarray
        Time grid of each run [s].
    filtered : sequence of ndarray, shape (n, n_gears)
        Filtered unloading of each run [-].
    start_time_s : float
        Samples before it are not searched (in a run that ends before it, all are) [s].

    Returns
    -------
    AssessedInstant
    """
    best = None
    for k, (t, f) in enumerate(zip(time_s, filtered, strict=True)):
        t, f = np.asarray(t, dtype=float), np.asarray(f, dtype=float).reshape(len(t), -1)
        first = int(np.searchsorted(t, start_time_s)) if t[-1] >= start_time_s else 0
        i, g = np.unravel_index(np.argmax(f[first:]), f[first:].shape)
        i = int(i) + first
        if best is None or f[i, g] > best.value:
            best = AssessedInstant(k, int(g), i, float(t[i]), float(f[i, g]))
    return best


def filtered_unloading(result: CaseResult, scenario) -> np.ndarray:
    """Unloading time histories per running gear after the low-pass filter, shape (n, n_gears) [-]."""
    dt = float(result.time_s[1] - result.time_s[0])
    u = overturning_clipped(result)
    return np.column_stack([lowpass(u[:, i], dt, scenario.filter) for i in range(u.shape[1])])


class WindModel:
    """Base of the table entries; subclasses say what differs."""

    name = ""
    label = ""
    transient_only = True
    aggregates_realisations = False
    parameters: dict = {}
    """The model's parameter records: block name -> record class (a strict YAML record like the others). A block
    that is one of the scenario's own (``gust``, ``turbulence``, ``admittance``, ``unsteady``) is read there; any
    other is read from the scenario's ``wind:`` block into ``Scenario.wind_parameters``. inputs.yaml, run.json and
    the report echo them."""

    @property
    def parameter_blocks(self) -> tuple:
        """The names of the model's parameter blocks."""
        return tuple(self.parameters)

    @property
    def uses_unsteady_constants(self) -> bool:
        """Whether the run records the scenario's unsteady constants (a model that reads any of their blocks)."""
        return any(block in UNSTEADY_BLOCKS for block in self.parameters)
    bracket_factors = (1.0, 1.0)
    """Search bracket around the static steady critical wind speed u_s, as multiples of u_s."""
    reads_maximum_over_time = True
    """The result is the maximum of the filtered unloading over time (so an evaluation near an earlier one can be
    rerun in windows around that one's largest values, ``assessment.search.reruns``)."""

    def wind_speed_key(self, scenario) -> str:
        """Which wind speed ``critical_wind_speed_ms`` is: a key of
        ``assessment.criterion.reference.WIND_SPEED_DEFINITIONS``
        (the reference curves declare theirs, and only like is compared with like)."""
        raise NotImplementedError

    def wind_speed_definition(self, scenario) -> str:
        """What ``critical_wind_speed_ms`` refers to, in words (cwc.csv, the figures, the report)."""
        return WIND_SPEED_DEFINITIONS[self.wind_speed_key(scenario)]

    def realisations(self, scenario) -> tuple:
        """Realisation indices of a point (-1: a deterministic model)."""
        return (-1,)

    def required_yaw_deg(self, scenario, largest_steady_yaw_deg: float) -> float:
        """Largest yaw angle the coefficient table must cover [deg]."""
        return largest_steady_yaw_deg

    def runs(self, ctx: PointContext, wind_speed_ms: float) -> list[Run]:
        """The transient runs of one evaluation at (mean) wind speed ``wind_speed_ms``."""
        raise NotImplementedError

    def run_duration_s(self, scenario) -> float:
        """Simulated time of one transient run [s] (the steady path's ``solver.end_time_s``)."""
        return scenario.solver.end_time_s

    def unloading(self, ctx: PointContext, results: Sequence[CaseResult]) -> np.ndarray:
        """dQ/Q0 per running gear from the runs' results: the maximum of the filtered unloading over time
        (from the assessment start) and runs."""
        return self.unloading_and_place(ctx, results)[0]

    def unloading_and_place(self, ctx: PointContext, results: Sequence[CaseResult]) -> tuple[np.ndarray, tuple]:
        """:meth:`unloading` and where its largest value is read: (run, running gear, time [s]); one filter
        pass for both (the search compares the places of two evaluations)."""
        s = ctx.scenario
        per_gear, place, best = None, None, -np.inf
        for k, r in enumerate(results):
            u = overturning_clipped(r)
            maxima = [filtered_maximum(r.time_s, u[:, g], s.filter, start_time_s=s.unsteady.assessment_start_time_s)
                      for g in range(u.shape[1])]
            peaks = np.array([m.value for m in maxima])
            g = int(np.argmax(peaks))
            if peaks[g] > best:
                best, place = peaks[g], (k, g, float(maxima[g].time_s))
            if r.overturned:    # the run ended with the windward wheels lifted off: dQ/Q0 = 1 there
                peaks = overturned_peaks(peaks, u)
            per_gear = peaks if per_gear is None else np.maximum(per_gear, peaks)
        return per_gear, place

    def assessed_instant(self, scenario, time_s: Sequence[np.ndarray],
                         filtered: Sequence[np.ndarray]) -> AssessedInstant:
        """The run, running gear and sample whose filtered unloading is the evaluation's result.

        Parameters
        ----------
        scenario : assessment.settings.scenario.Scenario
            The scenario (assessment start time, end time).
        time_s : sequence of ndarray
            Time grid of each run [s].
        filtered : sequence of ndarray, shape (n, n_gears)
            Filtered unloading of each run (:func:`filtered_unloading`) [-].

        Returns
        -------
        AssessedInstant
            Unsteady models: the maximum over runs, running gears and time from
            ``unsteady.assessment_start_time_s`` on, the value :meth:`unloading` returns.
        """
        return largest_filtered_unloading(time_s, filtered, scenario.unsteady.assessment_start_time_s)

    def bracket(self, scenario, static_critical_ms: float) -> tuple[float, float]:
        """Search bracket from the static steady critical wind speed [m/s]."""
        lo, hi = self.bracket_factors
        return (lo * static_critical_ms, min(hi * static_critical_ms, scenario.search.max_wind_speed_ms))

    def reported_ms(self, scenario, wind_speed_ms: float) -> float:
        """The wind speed a result is reported in, from the searched one [m/s]."""
        return wind_speed_ms
