"""The wind models of an assessment: one table of objects (seed sec. 2.1).

* ``steady``: u = const; a static equilibrium (where the vehicle model has one) or a ramped transient
  run to its steady state (eq. 10), whose settled, filtered unloading is the result;
* ``chinese_hat``: the quasi-steady gust of EN 14067-6 Annex I (constants are parameters), one run per
  running gear with the gust peak placed on it; the result is the maximum of the filtered unloading
  over time (after the ramp allowance) and running gears; the search runs on the mean wind speed and
  the result is reported as ``gust.reported_speed`` (peak or mean);
* ``stochastic``: EN 14067-6 Annex J: mean wind plus turbulence of one realisation (its phases fixed
  by the seed), one run; the critical mean wind speeds of the realisations are aggregated into their
  mean and confidence interval.

Every place that depends on the wind model asks its object here: the load histories of an
evaluation, how a run's unloading is read, the search bracket, the reported speed and its label, the
realisations, the yaw range the coefficient table must cover, whether the unsteady constants apply.
"""
from __future__ import annotations

import functools
import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from assessment.criterion.filtering import filtered_maximum, lowpass
from assessment.criterion.reference import WIND_SPEED_DEFINITIONS
from assessment.criterion.statistics import realisation_generator
from assessment.criterion.unloading import gear_unloading
from wind.gust import reported_from_mean_ms, running_gear_wind_speeds_ms
from wind.histories import gust_history, steady_history, time_grid, turbulent_history
from wind.turbulence import component_fluctuations, harmonic_components, simulation_duration_s

if TYPE_CHECKING:
    from vehicles.contract import CaseResult
# The methods take the scenario record (assessment.settings.scenario.Scenario) unannotated: the record imports
# this table (its wind_model choices), and the import goes one way.

SETTLE_WINDOW_S = 2.0
"""A steady-wind transient run counts as settled when its filtered unloading changes by less than
:data:`SETTLE_TOLERANCE` over this final window [s]."""
SETTLE_TOLERANCE = 1e-4


def _overturning_clipped(result: CaseResult) -> np.ndarray:
    """dQ/Q0 per running gear of a run; for a run that ended in overturning, limited to 1.

    A lifted wheel carries nothing, so dQ/Q0 = 1 is the end of the scale; the last samples of a run
    that the solver could not continue (the car tipping over) hold forces of a diverging state, which
    must not enter the filtered maximum or the search's next step.
    """
    u = gear_unloading(result.wheel_loads, result.static_wheel_loads)
    return np.minimum(u, 1.0) if result.overturned else u


def _overturned_peaks(peaks: np.ndarray, clipped: np.ndarray) -> np.ndarray:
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
    u = _overturning_clipped(result)
    return np.column_stack([lowpass(u[:, i], dt, scenario.filter) for i in range(u.shape[1])])


class WindModel:
    """Base of the table entries; subclasses say what differs."""

    name = ""
    label = ""
    transient_only = True
    aggregates_realisations = False
    uses_unsteady_constants = True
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
            u = _overturning_clipped(r)
            maxima = [filtered_maximum(r.time_s, u[:, g], s.filter, start_time_s=s.unsteady.assessment_start_time_s)
                      for g in range(u.shape[1])]
            peaks = np.array([m.value for m in maxima])
            g = int(np.argmax(peaks))
            if peaks[g] > best:
                best, place = peaks[g], (k, g, float(maxima[g].time_s))
            if r.overturned:    # the run ended with the windward wheels lifted off: dQ/Q0 = 1 there
                peaks = _overturned_peaks(peaks, u)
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


class Steady(WindModel):
    name = "steady"
    reads_maximum_over_time = False      # the settled end of a run
    label = "steady wind"
    transient_only = False
    uses_unsteady_constants = False
    bracket_factors = (0.995, 1.005)   # the transient steady path lands on the static result

    def wind_speed_key(self, scenario) -> str:
        return "steady"

    def runs(self, ctx: PointContext, wind_speed_ms: float) -> list[Run]:
        solver = ctx.scenario.solver
        t = time_grid(solver.end_time_s, ctx.time_step_s)
        history = steady_history(ctx.aerodynamics, ctx.train_speed_ms, wind_speed_ms, ctx.wind_angle_rad, t,
                                 solver.ramp_time_constant_s, **ctx.common())
        return [Run(history, np.full((len(ctx.gear_positions_m), t.size), wind_speed_ms), solver.end_time_s)]

    def unloading_and_place(self, ctx: PointContext, results: Sequence[CaseResult]) -> tuple[np.ndarray, tuple]:
        """:meth:`unloading` and its place: the run's end (the running gear with the larger value)."""
        values = self.unloading(ctx, results)
        return values, (0, int(np.argmax(values)), float(results[0].time_s[-1]))

    def unloading(self, ctx: PointContext, results: Sequence[CaseResult]) -> np.ndarray:
        """The settled end value of the filtered unloading of the ramped run.

        Under steady wind the transient run is the standard's way to reach the steady state (seed
        sec. 3.1), so its result is the filtered unloading at the end of the run; a run that has not
        settled is an error, not a result. The maximum over time would add the ramp's small dynamic
        overshoot (about 0.005 on the default coach), which belongs to unsteady wind, not to this path.
        """
        from vehicles.contract import SimulationError  # the contract's failure type
        (result,) = results
        filtered = filtered_unloading(result, ctx.scenario)
        if result.overturned:   # the model stopped the run: the windward wheels lifted off for good
            return _overturned_peaks(filtered.max(axis=0), _overturning_clipped(result))
        earlier = int(np.searchsorted(result.time_s, result.time_s[-1] - SETTLE_WINDOW_S))
        drift = np.abs(filtered[-1] - filtered[earlier]).max()
        if drift > SETTLE_TOLERANCE:
            raise SimulationError(f"transient run not settled after {ctx.scenario.solver.end_time_s} s (unloading "
                                  f"still changes by {drift:.2e} over {SETTLE_WINDOW_S:g} s); increase "
                                  "solver.end_time_s")
        return filtered[-1]

    def assessed_instant(self, scenario, time_s: Sequence[np.ndarray],
                         filtered: Sequence[np.ndarray]) -> AssessedInstant:
        """The settled end of the run (what :meth:`unloading` reads), the running gear with the larger value
        there; a run the model stopped early (lift-off) is read at its maximum over time."""
        (t,), (f,) = time_s, filtered
        t, f = np.asarray(t, dtype=float), np.asarray(f, dtype=float).reshape(len(t), -1)
        if t[-1] < scenario.solver.end_time_s - SETTLE_WINDOW_S:
            return largest_filtered_unloading([t], [f], 0.0)
        gear = int(np.argmax(f[-1]))
        return AssessedInstant(0, gear, len(t) - 1, float(t[-1]), float(f[-1, gear]))


class ChineseHat(WindModel):
    name = "chinese_hat"
    label = "Chinese-hat gust"

    def wind_speed_key(self, scenario) -> str:
        return f"gust_{scenario.gust.reported_speed}"

    def required_yaw_deg(self, scenario, largest_steady_yaw_deg: float) -> float:
        # gust peaks exceed the searched (mean) wind speed: require the supremum of the yaw angle
        return max(largest_steady_yaw_deg, scenario.wind_angle_deg)

    def runs(self, ctx: PointContext, wind_speed_ms: float) -> list[Run]:
        s, solver = ctx.scenario, ctx.scenario.solver
        end = s.unsteady.gust_end_time_s
        t = time_grid(end, ctx.time_step_s)
        gears = ctx.gear_positions_m
        out = []
        for gear in range(len(gears)):
            wind = running_gear_wind_speeds_ms(t, wind_speed_ms, ctx.train_speed_ms, ctx.wind_angle_rad,
                                               s.unsteady.gust_peak_time_s, gears, gear, s.gust)
            history = gust_history(ctx.aerodynamics, ctx.train_speed_ms, wind_speed_ms, ctx.wind_angle_rad, t,
                                   solver.ramp_time_constant_s, s.unsteady.gust_peak_time_s, gears, gear, s.gust,
                                   **ctx.common())
            out.append(Run(history, wind, end))
        return out

    def bracket(self, scenario, static_critical_ms: float) -> tuple[float, float]:
        g = scenario.gust.gust_factor      # the search runs on the mean wind; the peak does the damage
        return (0.95 / g * static_critical_ms,
                min(1.25 / g * static_critical_ms, scenario.search.max_wind_speed_ms))

    def reported_ms(self, scenario, wind_speed_ms: float) -> float:
        return float(reported_from_mean_ms(wind_speed_ms, scenario.gust)) if math.isfinite(wind_speed_ms) \
            else wind_speed_ms

    def run_duration_s(self, scenario) -> float:
        return scenario.unsteady.gust_end_time_s


class Stochastic(WindModel):
    name = "stochastic"
    label = "stochastic wind (Annex J)"
    aggregates_realisations = True
    # turbulence lowers the critical mean wind: 0.68-0.73 of the steady value on the default coach with the
    # linearised loads (docs/wind.md); a bracket that misses is widened by the search
    bracket_factors = (0.6, 0.85)

    def wind_speed_key(self, scenario) -> str:
        return "stochastic_mean"

    def realisations(self, scenario) -> tuple:
        return tuple(range(scenario.unsteady.realisations))

    def run_duration_s(self, scenario) -> float:
        return simulation_duration_s(scenario.turbulence.min_frequency_hz, ramp_allowance_s=10.0)

    def runs(self, ctx: PointContext, wind_speed_ms: float) -> list[Run]:
        s = ctx.scenario
        end = simulation_duration_s(s.turbulence.min_frequency_hz, ramp_allowance_s=10.0)
        t = time_grid(end, ctx.time_step_s)
        rng = realisation_generator(s.unsteady.seed, ctx.realisation)  # same phases at every wind speed
        comps = harmonic_components(wind_speed_ms, ctx.train_speed_ms, ctx.wind_angle_rad, rng, s.turbulence)
        history = turbulent_history(ctx.aerodynamics, ctx.train_speed_ms, wind_speed_ms, ctx.wind_angle_rad, t,
                                    s.solver.ramp_time_constant_s, comps, s.admittance, **ctx.common())

        def wind():   # the wind itself (unity admittance), for the time-history files
            return np.vstack([wind_speed_ms + component_fluctuations(t, comps, None)[1]] * len(ctx.gear_positions_m))
        return [Run(history, wind, end)]


WIND_MODELS = {m.name: m for m in (Steady(), ChineseHat(), Stochastic())}
"""name -> wind model: the one list of the wind models."""


def wind_model(name: str) -> WindModel:
    """The wind model of a name; the error lists the valid names."""
    try:
        return WIND_MODELS[name]
    except KeyError:
        raise ValueError(f"unknown wind model {name!r}; valid wind models are {sorted(WIND_MODELS)}") from None
