"""The stochastic method of EN 14067-6 Annex J: mean wind plus turbulence of one
realisation (its phases fixed by the seed; ``turbulence``, ``admittance`` and ``unsteady`` blocks), one
run; the critical mean wind speeds of the realisations are aggregated into their mean and confidence
interval."""
from __future__ import annotations

import numpy as np

from assessment.criterion.statistics import realisation_generator
from assessment.settings.wind_models.base import PointContext, Run, WindModel
from assessment.settings.wind_models.unsteady import UnsteadySettings
from wind.admittance import AdmittanceSet
from wind.histories import time_grid, turbulent_history
from wind.turbulence import TurbulenceParameters, component_fluctuations, harmonic_components, simulation_duration_s


class Stochastic(WindModel):
    name = "stochastic"
    label = "stochastic wind (Annex J)"
    parameters = {"turbulence": TurbulenceParameters, "admittance": AdmittanceSet, "unsteady": UnsteadySettings}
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

