"""The Chinese-hat gust of EN 14067-6 Annex I (its constants are parameters of the
scenario's ``gust`` block): one run per running gear with the gust peak placed on it; the result is the
maximum of the filtered unloading over time and running gears; the search runs on the mean wind speed and
the result is reported as ``gust.reported_speed`` (peak or mean)."""
from __future__ import annotations

import math

from assessment.settings.wind_models.base import PointContext, Run, WindModel
from assessment.settings.wind_models.unsteady import UnsteadySettings
from wind.gust import ChineseHatParameters, reported_from_mean_ms, running_gear_wind_speeds_ms
from wind.histories import gust_history, time_grid


class ChineseHat(WindModel):
    name = "chinese_hat"
    label = "Chinese-hat gust"
    parameters = {"gust": ChineseHatParameters, "unsteady": UnsteadySettings}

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

