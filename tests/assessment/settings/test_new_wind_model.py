"""A new wind model is one class and one registration: added here, in the test file, and run through a point's
search and through the command line.

The toy model is steady wind whose speed at the vehicle is ``SCALE`` times the searched (reported) one, run on the
transient path. Its critical wind speed must be the steady model's divided by ``SCALE``, within the two searches'
tolerances: an oracle the toy does not compute itself.
"""
import csv
import dataclasses
from pathlib import Path

import numpy as np
import pytest

import run_cwc
from assessment.search.evaluation import evaluate_point
from assessment.settings.wind_models import WIND_MODELS, Run, Steady, register
from tests.vehicles.five_mass_fixtures import default_scenario, default_vehicle
from wind.histories import steady_history, time_grid

SCALE = 1.25
SPEED_KMH = 300.0
GOLDEN = Path(__file__).resolve().parents[2] / "data" / "golden"


class ScaledSteady(Steady):
    """Steady wind of SCALE times the searched speed, on the transient path only."""

    name = "toy_scaled_steady"
    label = "toy: steady wind scaled by 1.25"
    transient_only = True
    bracket_factors = (0.995 / SCALE, 1.005 / SCALE)

    def runs(self, ctx, wind_speed_ms):
        solver = ctx.scenario.solver
        t = time_grid(solver.end_time_s, ctx.time_step_s)
        u = SCALE * wind_speed_ms
        history = steady_history(ctx.aerodynamics, ctx.train_speed_ms, u, ctx.wind_angle_rad, t,
                                 solver.ramp_time_constant_s, **ctx.common())
        return [Run(history, np.full((len(ctx.gear_positions_m), t.size), u), solver.end_time_s)]


@pytest.fixture
def toy(monkeypatch):
    model = ScaledSteady()
    monkeypatch.setitem(WIND_MODELS, model.name, model)     # what register() does, undone after the test
    return model


def _transient(scenario, **changes):
    return dataclasses.replace(scenario, solver=dataclasses.replace(scenario.solver, method="transient"), **changes)


def test_register_refuses_a_name_given_twice():
    with pytest.raises(ValueError, match="already registered"):
        register(Steady())


def test_a_point_with_the_new_wind_model_is_the_steady_one_scaled(toy):
    vehicle, scenario = default_vehicle(), default_scenario()
    steady = evaluate_point(vehicle, _transient(scenario), SPEED_KMH, 0.0)
    scaled = evaluate_point(vehicle, _transient(scenario, wind_model=toy.name), SPEED_KMH, 0.0)
    assert steady.status == scaled.status == "ok"
    tolerance = scenario.search.wind_speed_tolerance_ms
    assert scaled.critical_wind_speed_ms * SCALE == pytest.approx(steady.critical_wind_speed_ms,
                                                                  abs=tolerance * (1 + SCALE))
    assert abs(scaled.critical_wind_speed_ms - steady.critical_wind_speed_ms) > 5.0      # it did scale


def test_the_new_wind_model_runs_through_the_command_line(toy, tmp_path):
    out = tmp_path / "toy"
    assert run_cwc.main(["--wind", toy.name, "--speeds-kmh", str(SPEED_KMH), "--aq", "0", "--jobs", "1",
                         "--no-plot", "--quiet", "--out", str(out)]) == 0
    (row,) = csv.DictReader((out / "cwc.csv").open())
    assert row["status"] == "ok" and row["wind_speed_definition"] == "steady wind speed"
    # the default job's steady result at this speed (static path; the transient steady path lands within the
    # search tolerance of it), scaled
    golden = {(float(r["train_speed_kmh"]), float(r["a_q_ms2"])): float(r["critical_wind_speed_ms"])
              for r in csv.DictReader((GOLDEN / "default_cwc.csv").open())}
    expected = golden[(SPEED_KMH, 0.0)] / SCALE
    assert float(row["critical_wind_speed_ms"]) == pytest.approx(expected, abs=0.03)
