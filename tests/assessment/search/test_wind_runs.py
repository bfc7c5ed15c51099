"""The stochastic wind model's runs: the wind at the running gears (read only by the time-history files) is
computed when it is read, and equals the synthesis written out here."""
import dataclasses
import math

import numpy as np

from assessment.criterion.statistics import realisation_generator
from assessment.settings.wind_models import PointContext, wind_model
from tests.vehicles.five_mass_fixtures import default_scenario, default_vehicle
from wind.histories import time_grid
from wind.turbulence import component_fluctuations, harmonic_components, simulation_duration_s


def test_stochastic_wind_at_the_gears_is_computed_when_read():
    vehicle, scenario = default_vehicle(), default_scenario()
    scenario = dataclasses.replace(scenario, wind_model="stochastic",
                                   solver=dataclasses.replace(scenario.solver, method="transient"))
    ctx = PointContext(vehicle.aerodynamics, scenario, 300 / 3.6, math.radians(scenario.wind_angle_deg),
                       (8.5, -8.5), 0.02, 3)
    (run,) = wind_model("stochastic").runs(ctx, 22.0)
    assert "wind_at_gears_ms" not in vars(run)          # not synthesised by the run itself
    s = scenario.turbulence
    t = time_grid(simulation_duration_s(s.min_frequency_hz, ramp_allowance_s=10.0), 0.02)
    rng = realisation_generator(scenario.unsteady.seed, 3)
    comps = harmonic_components(22.0, 300 / 3.6, ctx.wind_angle_rad, rng, s)
    expected = 22.0 + component_fluctuations(t, comps, None)[1]
    wind = run.wind_at_gears_ms
    assert wind.shape == (2, t.size)
    np.testing.assert_array_equal(wind, np.vstack([expected, expected]))
    assert run.wind_at_gears_ms is wind                 # computed once
    assert abs(wind.mean() - 22.0) < 0.1 * wind.std()   # turbulence about the mean wind
