"""Strict records: bad input is refused with the file, the key path and the expectation."""
import dataclasses

import pytest
import yaml

from assessment.settings.resources import data_file
from wind.records import InputError, as_dict, from_mapping, load_record, read_yaml
from assessment.criterion.reference import ReferenceCurve
from assessment.settings.scenario import Scenario
from vehicles.records import Vehicle, load_vehicle

VEHICLE = data_file("vehicles", "ice3_intermediate.yaml")
SCENARIO = data_file("scenarios", "default.yaml")


def _write(tmp_path, name, data):
    path = tmp_path / name
    path.write_text(yaml.safe_dump(data), encoding="utf-8")
    return path


def test_shipped_files_load_and_round_trip():
    vehicle = load_vehicle(VEHICLE)
    assert vehicle.aerodynamics.illustrative
    assert from_mapping(Vehicle, as_dict(vehicle.vehicle)) == vehicle.vehicle
    scenario = load_record(Scenario, SCENARIO)
    assert from_mapping(Scenario, as_dict(scenario)) == scenario
    assert len(scenario.train_speeds_kmh) == 15 and scenario.train_speeds_kmh[0] == 120.0
    curve = load_record(ReferenceCurve, data_file("reference_curves", "illustrative_aq0.yaml"))
    assert curve.illustrative and "NOT THE TSI" in curve.source


@pytest.mark.parametrize("mutate, key, expected", [
    (lambda d: d["mechanics"]["car_body"].update(mass=-1.0), "mechanics.car_body.mass", ">= 1.0"),
    (lambda d: d["mechanics"]["car_body"].update(mass="heavy"), "mechanics.car_body.mass", "a number"),
    (lambda d: d["mechanics"]["car_body"].update(mass=float("nan")), "mechanics.car_body.mass", "finite"),
    (lambda d: d["mechanics"]["bogie"].update(inertia=[1.0, 2.0]), "mechanics.bogie.inertia", "exactly 3"),
    (lambda d: d["mechanics"]["primary"]["vertical"].update(stiffnes=1.0), "mechanics.primary.vertical",
     "unknown key"),
    (lambda d: d["mechanics"]["secondary"].pop("height"), "mechanics.secondary", "secondary.height"),
    (lambda d: d["mechanics"]["secondary"]["lateral_bump_stop"].update(force=[0.0, 2.0, 1.0, 3.0]),
     "mechanics.secondary.lateral_bump_stop", "must not decrease"),
    (lambda d: d["mechanics"].update(bogie_semi_spacing=50.0), "mechanics.bogie_semi_spacing", "<= 20.0"),
])
def test_vehicle_errors_name_file_key_and_expectation(tmp_path, mutate, key, expected):
    data = read_yaml(VEHICLE)
    data["aerodynamics_file"] = str(VEHICLE.parent / data["aerodynamics_file"])
    mutate(data)
    path = _write(tmp_path, "bad_vehicle.yaml", data)
    with pytest.raises(InputError) as err:
        load_vehicle(path)
    text = str(err.value)
    assert "bad_vehicle.yaml" in text and key in text and expected in text


def test_all_missing_keys_are_listed_at_once(tmp_path):
    path = _write(tmp_path, "s.yaml", {"schema_version": 1, "description": "x"})
    with pytest.raises(InputError) as err:
        load_record(Scenario, path)
    assert "name" in str(err.value) and "source" in str(err.value)


def test_yaml_syntax_error_names_the_line(tmp_path):
    path = tmp_path / "broken.yaml"
    path.write_text("schema_version: 1\nname: [unclosed\nsource: x\n", encoding="utf-8")
    with pytest.raises(InputError, match=r"broken.yaml: YAML syntax error at line \d"):
        load_record(Scenario, path)


def test_missing_file_and_wrong_schema_version(tmp_path):
    with pytest.raises(InputError, match="file not found"):
        load_record(Scenario, tmp_path / "nope.yaml")
    path = _write(tmp_path, "v2.yaml", {"schema_version": 2, "name": "x", "source": "y"})
    with pytest.raises(InputError, match="schema_version"):
        load_record(Scenario, path)


def test_a_q_outside_the_standard_range_needs_an_explicit_override():
    base = {"name": "x", "source": "y"}
    with pytest.raises(InputError, match="outside the standard's range"):
        from_mapping(Scenario, {**base, "a_q_ms2": [1.5]})
    assert from_mapping(Scenario, {**base, "a_q_ms2": [1.5], "allow_a_q_outside_standard_range": True})


def test_exponent_floats_without_a_dot_are_numbers(tmp_path):
    path = tmp_path / "f.yaml"
    path.write_text("schema_version: 1\nname: x\nsource: y\nair_density: 1225e-3\n", encoding="utf-8")
    assert load_record(Scenario, path).air_density == pytest.approx(1.225)


def test_records_are_frozen():
    scenario = from_mapping(Scenario, {"name": "x", "source": "y"})
    with pytest.raises(dataclasses.FrozenInstanceError):
        scenario.name = "z"


def test_declared_standard_edition_and_reference_source_default_to_not_declared():
    scenario = from_mapping(Scenario, {"name": "x", "source": "y"})
    assert scenario.standard_edition == "" and scenario.reference_curve_source == ""
    declared = from_mapping(Scenario, {"name": "x", "source": "y", "standard_edition": "EN 14067-6:2018",
                                       "reference_curve_source": "TSI LOC&PAS, CRWC table"})
    assert as_dict(declared)["standard_edition"] == "EN 14067-6:2018"   # echoed in inputs.yaml
    with pytest.raises(InputError, match="standard_edition"):
        from_mapping(Scenario, {"name": "x", "source": "y", "standard_edition": 2018})


def test_non_linear_quasi_steady_loads_with_a_non_unity_admittance_are_refused_at_input(tmp_path):
    path = tmp_path / "s.yaml"
    path.write_text("schema_version: 1\nname: x\nsource: y\nwind_model: stochastic\nsolver: {method: transient}\n"
                    "turbulence: {load_fluctuation: quasi_steady_nonlinear}\n", encoding="utf-8")
    with pytest.raises(InputError, match="turbulence.load_fluctuation.*unity admittance"):
        load_record(Scenario, path)
