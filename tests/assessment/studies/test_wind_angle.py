"""The worst wind angle (assessment/studies/wind_angle.py, run_cwc.py worst-angle)."""
import dataclasses
import math

import numpy as np
import pytest
import yaml

import run_cwc
from assessment.search.evaluation import evaluate_point
from assessment.io.inputs import Overrides, load_inputs
from assessment.studies.wind_angle import (DEFAULT_ANGLE_TOLERANCE_DEG, DEFAULT_RANGE_DEG, check_angle_coverage,
                                           worst_angle, worst_angle_study)
from wind.records import InputError, dump_record


def surrogate(beta):
    """A smooth, asymmetric, non-quadratic u_cr(beta) shaped like the coach's (minimum below 90 deg)."""
    x = math.radians(beta)
    return 30.0 / math.sin(x) ** 0.6 * (1 - 0.25 * math.cos(x))


def surrogate_minimum():
    grid = np.linspace(30.0, 150.0, 1_200_001)
    values = [surrogate(b) for b in grid[::100]]
    i = int(np.argmin(values))
    fine = np.linspace(grid[::100][max(i - 1, 0)], grid[::100][i + 1], 20001)
    fv = np.array([surrogate(b) for b in fine])
    return float(fine[np.argmin(fv)]), float(fv.min())


def test_the_search_finds_the_minimum_of_an_analytic_surrogate():
    """Exact function: the angle within the bounded search's xatol (scipy's bounded Brent stops when the
    bracket is below 2 xatol around its best point), the value to second order in that."""
    beta_star, u_star = surrogate_minimum()
    angle, value, evaluations, grid, _ = worst_angle(surrogate, *DEFAULT_RANGE_DEG)
    assert abs(angle - beta_star) <= 2 * DEFAULT_ANGLE_TOLERANCE_DEG
    curvature = (surrogate(beta_star + 1) - 2 * u_star + surrogate(beta_star - 1))   # per deg^2
    assert u_star <= value <= u_star + 0.5 * curvature * (2 * DEFAULT_ANGLE_TOLERANCE_DEG) ** 2 + 1e-12
    assert evaluations < len(grid) + 15
    assert 60 < beta_star < 85


def test_invalid_angles_are_skipped_and_no_valid_angle_is_nan():
    angle, value, *_ = worst_angle(lambda b: math.nan if b > 100 else surrogate(b), 30.0, 150.0)
    assert math.isfinite(value) and angle < 100
    angle, value, *_ = worst_angle(lambda b: math.nan, 30.0, 150.0)
    assert math.isnan(angle) and math.isnan(value)


@pytest.fixture(scope="module")
def qs_inputs():
    return load_inputs(overrides=Overrides(model="quasi_static", train_speeds_kmh=(300.0,), a_q_ms2=(0.0,)))


@pytest.mark.validation
def test_agrees_with_a_dense_grid_on_the_default_coach(qs_inputs):
    """Quasi-static model, static path, 300 km/h: a 0.5 degree grid over 60-90 deg (which holds the minimum,
    see the 10-degree grid of the study) against the study. Each u_cr carries the search tolerance delta;
    the grid's minimum lies within c/2 (0.25 deg)^2 + delta of the true one (c = u'' from the grid), the
    study's within delta, so the values agree to 2 delta + c/8 and the angles to sqrt(2 (2 delta) / c)
    (where a parabola of curvature c rises by 2 delta) plus the half grid step."""
    scenario, vehicle = qs_inputs.scenario, qs_inputs.vehicle
    delta = scenario.search.wind_speed_tolerance_ms
    found = worst_angle_study(qs_inputs)[0]
    betas = np.arange(60.0, 90.0001, 0.5)
    dense = np.array([evaluate_point(vehicle, dataclasses.replace(scenario, wind_angle_deg=float(b)), 300.0,
                                     0.0).critical_wind_speed_ms for b in betas])
    i = int(np.argmin(dense))
    c = float(np.polyfit(betas[max(i - 10, 0):i + 11], dense[max(i - 10, 0):i + 11], 2)[0] * 2)
    assert c > 0
    assert abs(found.critical_wind_speed_ms - dense[i]) <= 2 * delta + c / 8
    assert abs(found.wind_angle_deg - betas[i]) <= math.sqrt(4 * delta / c) + 0.25
    # the minimum is inside the default range, well below the range ends and below 90 degrees
    assert found.grid_ms[0] > found.critical_wind_speed_ms + 5 and found.wind_angle_deg < 85
    assert found.critical_wind_speed_ms < found.grid_ms[found.grid_deg.index(90.0)] - 0.5


def truncated_aerodynamics(vehicle, top_deg):
    aero = vehicle.aerodynamics
    n = aero.yaw_angle_deg.index(top_deg) + 1
    cut = {k: getattr(aero, k)[:n] for k in ("yaw_angle_deg", "c_fx", "c_fy", "c_fz", "c_mx", "c_my", "c_mz")}
    return dataclasses.replace(aero, **cut)


def test_the_coefficient_table_must_cover_the_whole_range(qs_inputs):
    vehicle = dataclasses.replace(qs_inputs.vehicle, aerodynamics=truncated_aerodynamics(qs_inputs.vehicle, 90.0))
    scenario = dataclasses.replace(qs_inputs.scenario, train_speeds_kmh=(120.0,))
    check_angle_coverage(vehicle, scenario, 80.0, 100.0)    # yaw stays below 90 deg there
    with pytest.raises(InputError, match="wind-angle range 30-150 deg") as err:   # wind from behind: yaw > 90
        check_angle_coverage(vehicle, scenario, 30.0, 150.0)
    assert err.value.key_path == "yaw_angle_deg"


def test_the_command_line_writes_the_study_and_refuses_an_uncovered_range(tmp_path, qs_inputs, capsys):
    out = tmp_path / "wa"
    assert run_cwc.main(["worst-angle", "--model", "quasi_static", "--speeds-kmh", "200,400", "--aq", "0",
                         "--grid-step-deg", "20", "--out", str(out)]) == 0
    rows = (out / "worst_angle.csv").read_text().splitlines()
    assert len(rows) == 3 and rows[0].startswith("train_speed_kmh,a_q_ms2,worst_wind_angle_deg")
    assert (out / "worst_angle.png").is_file() and (out / "worst_angle_grid.csv").is_file()
    aero = tmp_path / "short.yaml"
    aero.write_text(yaml.safe_dump(dump_record(truncated_aerodynamics(qs_inputs.vehicle, 90.0)), sort_keys=False))
    capsys.readouterr()
    assert run_cwc.main(["worst-angle", "--model", "quasi_static", "--aero", str(aero), "--speeds-kmh", "200",
                         "--out", str(tmp_path / "bad")]) == 2
    err = capsys.readouterr().err
    assert "short.yaml" in err and "yaw_angle_deg" in err and "--angles-deg" in err
    assert run_cwc.main(["worst-angle", "--angles-deg", "100:20", "--out", str(tmp_path / "bad")]) == 2
