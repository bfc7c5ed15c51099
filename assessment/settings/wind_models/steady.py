"""Steady wind: u = const; a static equilibrium (where the vehicle model has one) or a ramped
transient run to its steady state (seed eq. 10), whose settled, filtered unloading is the result."""
from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING

import numpy as np

from assessment.settings.wind_models.base import (
    SETTLE_TOLERANCE, SETTLE_WINDOW_S, AssessedInstant, PointContext, Run, WindModel, filtered_unloading,
    largest_filtered_unloading, overturned_peaks, overturning_clipped,
)
from wind.histories import steady_history, time_grid

if TYPE_CHECKING:
    from vehicles.contract import CaseResult


class Steady(WindModel):
    name = "steady"
    reads_maximum_over_time = False      # the settled end of a run
    label = "steady wind"
    transient_only = False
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
            return overturned_peaks(filtered.max(axis=0), overturning_clipped(result))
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

