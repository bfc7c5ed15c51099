"""A new wind model is one class with its own parameter record and one registration: added here, in the test
file, read from a scenario's ``wind:`` block, checked, echoed, and run through a point's search and the command line.

The toy model is steady wind whose speed at the vehicle is ``scale`` times the searched (reported) one, run on the
transient path. Its critical wind speed must be the steady model's divided by the scale, within the two searches'
tolerances: an oracle the toy does not compute itself.
"""
import csv
import dataclasses
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pytest

import run_cwc
from assessment.search.evaluation import evaluate_point
from assessment.settings.wind_models import WIND_MODELS, Run, Steady, register
from tests.vehicles.five_mass_fixtures import default_scenario, default_vehicle
from wind.histories import steady_history, time_grid
from wind.records import InputError, load_record, spec

SCALE = 1.25
SPEED_KMH = 300.0
GOLDEN = Path(__file__).resolve().parents[2] / "data" / "golden"


@dataclass(frozen=True)
class ScaleParameters:
    """The toy model's own parameter record (a strict YAML record like the others)."""

    scale: float = spec("-", "wind speed at the vehicle over the searched (reported) one", 1.0, min_exclusive=0.1,
                        max=10.0)


class ScaledSteady(Steady):
    """Steady wind of ``toy_scale.scale`` times the searched speed, on the transient path only."""

    name = "toy_scaled_steady"
    label = "toy: scaled steady wind"
    transient_only = True
    parameters = {"toy_scale": ScaleParameters}

    def bracket(self, scenario, static_critical_ms):
        k = scenario.wind_block("toy_scale").scale
        return 0.995 * static_critical_ms / k, 1.005 * static_critical_ms / k

    def runs(self, ctx, wind_speed_ms):
        solver = ctx.scenario.solver
        t = time_grid(solver.end_time_s, ctx.time_step_s)
        u = ctx.scenario.wind_block("toy_scale").scale * wind_speed_ms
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
    own = (("toy_scale", ScaleParameters(scale=SCALE)),)
    scaled = evaluate_point(vehicle, _transient(scenario, wind_model=toy.name, wind_parameters=own), SPEED_KMH, 0.0)
    assert steady.status == scaled.status == "ok"
    tolerance = scenario.search.wind_speed_tolerance_ms
    assert scaled.critical_wind_speed_ms * SCALE == pytest.approx(steady.critical_wind_speed_ms,
                                                                  abs=tolerance * (1 + SCALE))
    assert abs(scaled.critical_wind_speed_ms - steady.critical_wind_speed_ms) > 5.0      # it did scale


def _toy_scenario(tmp_path, block=f"toy_scale: {{scale: {SCALE}}}"):
    path = tmp_path / "toy.yaml"
    path.write_text("schema_version: 1\nname: toy\nsource: test\nsolver: {method: transient}\n"
                    f"wind:\n  model: toy_scaled_steady\n  {block}\n")
    return path


def test_the_toy_models_parameters_are_read_checked_and_echoed(toy, tmp_path):
    scenario = load_record(type(default_scenario()), _toy_scenario(tmp_path))
    assert scenario.wind_block("toy_scale") == ScaleParameters(scale=SCALE)
    with pytest.raises(InputError) as err:
        load_record(type(default_scenario()), _toy_scenario(tmp_path, "toy_scale: {scale: 0}"))
    assert err.value.key_path == "wind.toy_scale.scale" and "expected a value > 0.1" in str(err.value)


def test_the_new_wind_model_runs_through_the_command_line(toy, tmp_path):
    import yaml
    out = tmp_path / "toy"
    assert run_cwc.main(["--scenario", str(_toy_scenario(tmp_path)), "--speeds-kmh", str(SPEED_KMH), "--aq", "0",
                         "--jobs", "1", "--no-plot", "--quiet", "--out", str(out)]) == 0
    echoed = yaml.safe_load((out / "inputs.yaml").read_text())["scenario"]
    assert echoed["wind_model"] == toy.name and echoed["wind_parameters"] == {"toy_scale": {"scale": SCALE}}
    from assessment.report import write_report
    html = write_report(out).read_text()       # the report shows the toy's parameter, found in the scenario file
    assert 'data-path="scenario.wind_parameters.toy_scale.scale"' in html
    (row,) = csv.DictReader((out / "cwc.csv").open())
    assert row["status"] == "ok" and row["wind_speed_definition"] == "steady wind speed"
    # the default job's steady result at this speed (static path; the transient steady path lands within the
    # search tolerance of it), scaled
    golden = {(float(r["train_speed_kmh"]), float(r["a_q_ms2"])): float(r["critical_wind_speed_ms"])
              for r in csv.DictReader((GOLDEN / "default_cwc.csv").open())}
    expected = golden[(SPEED_KMH, 0.0)] / SCALE
    assert float(row["critical_wind_speed_ms"]) == pytest.approx(expected, abs=0.03)
