"""Sensitivity of u_cr to the inputs (assessment/studies/sensitivity.py, run_cwc.py sensitivity)."""
import csv
import dataclasses
import json

import pytest
import yaml

import run_cwc
from assessment.io.inputs import Overrides, load_inputs
from assessment.settings.resources import data_file
from assessment.studies.sensitivity import Parameter, perturbed, rigid_elasticity_car_body_mass, sensitivity_study
from tests.vehicles.five_mass_fixtures import scaled_stiffness, with_mechanics
from tests.vehicles.test_quasi_static import lateral_only
from wind.records import InputError, dump_record

AERO = data_file("aero", "illustrative_coach.yaml")


@pytest.fixture(scope="module")
def qs_inputs():
    return load_inputs(overrides=Overrides(model="quasi_static", train_speeds_kmh=(200.0, 400.0), a_q_ms2=(0.0,)))


@pytest.mark.parametrize("key, message", [
    ("mechanics.car_body.weight", "no key 'weight'"),
    ("name", "not a number"),
    ("mechanics.primary.vertical_bump_stop", "not a number"),
    ("aerodynamics.c_fx.0", "no key"),
    ("mechanics..mass", "key path"),
])
def test_bad_parameters_are_input_errors_naming_the_option(qs_inputs, key, message):
    with pytest.raises(InputError, match=message) as err:
        perturbed(qs_inputs, Parameter.parse(key), 1.05)
    assert err.value.file == "command line" and "--param" in err.value.key_path


def test_a_perturbation_the_records_refuse_names_the_parameter(qs_inputs):
    with pytest.raises(InputError, match="perturbed input is refused") as err:
        perturbed(qs_inputs, Parameter.parse("scenario.search.unloading_limit"), 1.2)   # 0.9 x 1.2 > 1
    assert "scenario.search.unloading_limit" in err.value.key_path


def test_tables_are_scaled_entry_by_entry(qs_inputs):
    scaled = perturbed(qs_inputs, Parameter.parse("aerodynamics.c_mx"), 1.1)
    base = qs_inputs.vehicle.aerodynamics.c_mx
    assert scaled.vehicle.aerodynamics.c_mx == pytest.approx([1.1 * c for c in base], rel=1e-15)
    assert scaled.vehicle.aerodynamics.c_fy == qs_inputs.vehicle.aerodynamics.c_fy


def read_csv(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def test_agrees_with_finite_differences_of_two_separate_runs(tmp_path, qs_inputs):
    """The study's u_cr(p(1 -+ h)) are those of two separate CWC runs with perturbed vehicle files, so its
    derivative equals their finite difference up to the 6 significant digits cwc.csv is written with."""
    h = 0.05
    assert run_cwc.main(["sensitivity", "--model", "quasi_static", "--speeds-kmh", "200,400", "--aq", "0",
                         "--param", "mechanics.car_body.mass", "--rel-step", str(h), "--no-plot", "--quiet",
                         "--out", str(tmp_path / "study")]) == 0
    rows = read_csv(tmp_path / "study" / "sensitivity.csv")
    runs = {}
    for name, factor in (("minus", 1 - h), ("plus", 1 + h)):
        variant = perturbed(qs_inputs, Parameter.parse("mechanics.car_body.mass"), factor)
        vehicle_file = tmp_path / f"{name}.yaml"
        vehicle_file.write_text(yaml.safe_dump(dump_record(variant.vehicle.vehicle), sort_keys=False))
        assert run_cwc.main(["--vehicle", str(vehicle_file), "--aero", str(AERO), "--model", "quasi_static",
                             "--speeds-kmh", "200,400", "--aq", "0", "--no-plot", "--quiet",
                             "--out", str(tmp_path / name)]) == 0
        runs[name] = {float(r["train_speed_kmh"]): float(r["critical_wind_speed_ms"])
                      for r in read_csv(tmp_path / name / "cwc.csv")}
    m = qs_inputs.vehicle.mechanics.car_body.mass
    for row in rows:
        v = float(row["train_speed_kmh"])
        for name in ("minus", "plus"):
            assert float(row[f"u_cr_{name}_ms"]) == pytest.approx(runs[name][v], rel=5e-6)
        separate = (runs["plus"][v] - runs["minus"][v]) / (2 * h * m)
        rounding = 2 * 5e-6 * runs["plus"][v] / (2 * h * m)
        assert float(row["du_cr_dp"]) == pytest.approx(separate, abs=rounding)
        assert float(row["elasticity"]) > 0.2        # a heavier car body resists longer


def closed_form_u(data, speed_kmh, a_q, mass_factor, limit):
    mech = dataclasses.replace(data.mechanics, car_body=dataclasses.replace(
        data.mechanics.car_body, mass=data.mechanics.car_body.mass * mass_factor))
    u, _ = rigid_elasticity_car_body_mass(with_mechanics(data, mech), speed_kmh, a_q, limit, 1.225)
    return u


@pytest.mark.validation
@pytest.mark.parametrize("model", ["quasi_static", "five_mass"])
def test_car_body_mass_elasticity_of_a_stiff_vehicle_matches_the_rigid_closed_form(model):
    """Every stiffness x 1e3 (x 1e4 would leave the records' ranges), longitudinal effects off:
    E = m_c (0.9 g b/2 - a_q h_c) / (u M'(u)) of the rigid vehicle (M: the aerodynamic moment about the lee
    rail). The study's central difference errs by the search noise (its noise bound delta/(h u)), by its
    truncation (the closed form's own central difference with the same h shows it: below 1e-3 here) and by
    what is left of the flexibility (up to 6e-4 of u_cr with 1e3 times the stiffness, observed; it nearly
    cancels in the difference, bounded by 6e-4/h). Observed: E within 2.2e-4 of the closed form for both
    models, noise bounds 0.004-0.007."""
    base = load_inputs(overrides=Overrides(model=model, train_speeds_kmh=(160.0, 360.0), a_q_ms2=(0.0, 0.8)))
    stiff = with_mechanics(lateral_only(base.vehicle), scaled_stiffness(base.vehicle.mechanics, 1e3))
    inputs = dataclasses.replace(base, vehicle=stiff)
    h = 0.05
    result = sensitivity_study(inputs, ["mechanics.car_body.mass"], h, jobs=1)
    limit = inputs.scenario.search.unloading_limit
    assert len(result.sweep.records) == 3 * 4
    for row in result.rows:
        u, exact = rigid_elasticity_car_body_mass(stiff, row.train_speed_kmh, row.a_q_ms2, limit, 1.225)
        u_minus, u_plus = (closed_form_u(stiff, row.train_speed_kmh, row.a_q_ms2, f, limit) for f in (1 - h, 1 + h))
        truncation = abs((u_plus - u_minus) / (2 * h * u) - exact)
        assert truncation < 1e-3
        assert row.elasticity == pytest.approx(exact, abs=row.noise_bound + truncation + 6e-4 / h)
        assert 0.2 < exact < 0.7


def test_the_study_is_one_resumable_sweep(tmp_path):
    args = ["sensitivity", "--model", "quasi_static", "--speeds-kmh", "250", "--aq", "0,1",
            "--param", "mechanics.car_body.height_cog,aerodynamics.c_mx", "--param", "scenario.air_density",
            "--out", str(tmp_path / "s"), "--quiet"]
    assert run_cwc.main(args) == 0
    first = json.loads((tmp_path / "s" / "sensitivity.json").read_text())
    assert first["points_computed"] == (2 * 3 + 1) * 2 and first["points_reused"] == 0
    assert len(list((tmp_path / "s" / "points").glob("*.json"))) == 14
    assert (tmp_path / "s" / "sensitivity.png").is_file()
    assert run_cwc.main(args + ["--resume"]) == 0
    again = json.loads((tmp_path / "s" / "sensitivity.json").read_text())
    assert again["points_reused"] == 14 and again["tornado"] == first["tornado"]
    e = first["tornado"]["elasticity"]
    assert e["aerodynamics.c_mx"] < 0 and e["scenario.air_density"] < 0 and e["mechanics.car_body.height_cog"] < 0
    # u_cr solves rho G(u) = const with G = V^2 c(yaw): E = -G/(u G') = -1/n for G ~ u^n; with the train
    # faster than the wind, V^2 grows slower than u^2 and c (~ sin(yaw)^1.1, yaw ~ u/v) about linearly:
    # 1 < n < 2.2
    assert -1.0 < e["scenario.air_density"] < -1 / 2.2
    assert run_cwc.main(args) == 2      # the folder holds a study: --resume or --force


@pytest.mark.parametrize("param, message", [
    ("mechanics.car_body.weight", "no key 'weight'"),
    ("scenario.search.unloading_limit", "perturbed input is refused"),
])
def test_a_bad_parameter_on_the_command_line_creates_no_output_folder(tmp_path, capsys, param, message):
    """The parameters (and their perturbed records) are checked before the study's folder and store are
    created: an input error leaves nothing behind."""
    out = tmp_path / "sens"
    code = run_cwc.main(["sensitivity", "--model", "quasi_static", "--speeds-kmh", "200", "--aq", "0",
                         "--param", param, "--rel-step", "0.2", "--no-plot", "--quiet", "--out", str(out)])
    assert code == 2 and message in capsys.readouterr().err
    assert not out.exists()
