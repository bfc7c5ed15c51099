"""The plausibility envelopes of vehicle data: what falls outside (the usual unit mistakes), what stays inside
(every shipped vehicle), and how a run reports it (a warning naming file and key, run.json, the report;
``--strict`` an error with exit code 2)."""
import dataclasses
import json
import logging
import math
from pathlib import Path

import pytest
import yaml

import run_cwc
from assessment.io.inputs import load_inputs
from assessment.settings.resources import data_file, shipped_inputs
from vehicles.plausibility import ENVELOPE, ENVELOPE_SOURCE, check_vehicle
from vehicles.records import load_vehicle
from wind.records import InputError

DEFAULT = data_file("vehicles", "ice3_intermediate.yaml")


def _variant(tmp_path, edit, name="variant.yaml"):
    """The default vehicle file with ``edit(data)`` applied; its coefficients by absolute path."""
    data = yaml.safe_load(DEFAULT.read_text())
    data["aerodynamics_file"] = str((DEFAULT.parent / data["aerodynamics_file"]).resolve())
    edit(data)
    path = tmp_path / name
    path.write_text(yaml.safe_dump(data, sort_keys=False))
    return path


def _car_body_in_kg_as_t(data):
    data["mechanics"]["car_body"]["mass"] = 47.8            # 47.8 t written as if the unit were t


@pytest.mark.parametrize("name", sorted(shipped_inputs("vehicles")))
def test_every_shipped_vehicle_lies_inside_every_envelope(name):
    vehicle = load_vehicle(shipped_inputs("vehicles")[name]).vehicle
    assert check_vehicle(vehicle) == []
    values = [e.value(vehicle) for e in ENVELOPE]
    assert sum(v is not None for v in values) >= 14            # the multibody block's too: nothing skipped


def test_the_frequencies_are_the_single_mass_formula():
    """An independent evaluation of f = sqrt(k/m) / 2 pi on the default coach (four air springs under 47.8 t)."""
    vehicle = load_vehicle(DEFAULT).vehicle
    by_key = {e.key: e.value(vehicle) for e in ENVELOPE}
    m = vehicle.mechanics
    assert math.isclose(by_key["mechanics.secondary.vertical.stiffness"],
                        math.sqrt(4 * 3.5e5 / 47800.0) / (2 * math.pi), rel_tol=1e-12)
    assert m.secondary.vertical.stiffness == 3.5e5 and m.car_body.mass == 47800.0
    assert 0.8 < by_key["mechanics.secondary.vertical.stiffness"] < 0.9   # the air-spring coach's ~0.86 Hz


@pytest.mark.parametrize("edit, key", [
    (_car_body_in_kg_as_t, "mechanics.car_body.mass"),
    (lambda d: d["mechanics"]["secondary"]["vertical"].update(stiffness=3.5e8),      # 1000x: N/mm given as N/m
     "mechanics.secondary.vertical.stiffness"),                                        # (1000x softer: refused
                                                                                       # by the record's sag check)
    (lambda d: d["mechanics"]["secondary"]["lateral"].update(stiffness=120.0), "mechanics.secondary.lateral.stiffness"),
    (lambda d: d.pop("multibody") and d["mechanics"].update(contact_distance=0.75),           # b/2 given for b
     "mechanics.contact_distance"),
    (lambda d: d["mechanics"]["car_body"].update(height_cog=17.0 / 10), None),                # 1.7 m: plausible
    (lambda d: d.pop("multibody") and d["mechanics"]["wheelset"].update(height_cog=0.046),   # a shifted decimal
     "mechanics.wheelset.height_cog"),
    (lambda d: d["multibody"]["contact"].update(track_gauge=1.0, flange_back_spacing=0.93)    # metre gauge:
     or d["mechanics"].update(contact_distance=1.07), None),                                   # plausible
])
def test_a_unit_mistake_falls_outside_and_names_its_key(tmp_path, edit, key):
    try:
        vehicle = load_vehicle(_variant(tmp_path, edit)).vehicle
    except InputError as err:        # a record check refused it first: then the envelope is not the last line
        pytest.fail(f"the record refused the variant before the envelope could: {err}")
    found = check_vehicle(vehicle)
    if key is None:
        assert found == []
    else:
        assert key in [f.envelope.key for f in found]


def test_the_47_8_car_body_warns_naming_file_and_key(tmp_path, caplog):
    light = _variant(tmp_path, _car_body_in_kg_as_t, "light.yaml")
    with caplog.at_level(logging.WARNING, logger="assessment.io.inputs"):
        inputs = load_inputs(light)
    first = inputs.implausible[0]
    assert first["key"] == "mechanics.car_body.mass" and first["value"] == 47.8 and first["file"] == str(light)
    assert first["source"] == ENVELOPE_SOURCE and first["low"] == 3000.0
    text = caplog.text
    assert "light.yaml" in text and "mechanics.car_body.mass" in text and "47.8 kg" in text and "--strict" in text


def test_strict_refuses_the_47_8_car_body_with_exit_code_2(tmp_path, capsys):
    light = _variant(tmp_path, _car_body_in_kg_as_t, "light.yaml")
    with pytest.raises(InputError, match="mechanics.car_body.mass"):
        load_inputs(light, strict=True)
    out = tmp_path / "o"
    code = run_cwc.main(["--vehicle", str(light), "--strict", "--speeds-kmh", "200", "--aq", "0", "--out", str(out)])
    err = capsys.readouterr().err
    assert code == 2 and "light.yaml: mechanics.car_body.mass" in err and "--strict" in err
    assert "also outside" in err and "secondary.vertical.stiffness" in err     # the others are named too
    assert "Traceback" not in err and not out.exists()                        # nothing started, nothing written


def test_a_run_records_the_warning_in_run_json_and_the_report(tmp_path, caplog):
    from assessment.report import write_report
    light = _variant(tmp_path, _car_body_in_kg_as_t, "light.yaml")
    out = tmp_path / "o"
    with caplog.at_level(logging.WARNING, logger="assessment.io.inputs"):
        code = run_cwc.main(["--vehicle", str(light), "--speeds-kmh", "200", "--aq", "0", "--no-plot", "--out",
                             str(out)])
    assert code == 0                                      # a warning: the run goes on
    assert "mechanics.car_body.mass" in caplog.text
    run = json.loads((out / "run.json").read_text())
    keys = [w["key"] for w in run["implausible_inputs"]]
    assert keys[0] == "mechanics.car_body.mass" and len(keys) >= 2
    html = write_report(out).read_text()
    assert "Implausible input" in html and "mechanics.car_body.mass" in html and "47.8 kg" in html


def test_a_plausible_run_records_none(tmp_path):
    out = tmp_path / "o"
    assert run_cwc.main(["--speeds-kmh", "200", "--aq", "0", "--no-plot", "--quiet", "--out", str(out)]) == 0
    assert json.loads((out / "run.json").read_text())["implausible_inputs"] == []


def test_docs_list_every_envelope():
    text = (Path(__file__).resolve().parents[2] / "docs" / "vehicles.md").read_text()
    for e in ENVELOPE:
        assert f"| `{e.key}` | {e.quantity} | {e.low:g} to {e.high:g} | {e.unit} |" in text, e.key


def test_an_envelope_record_is_frozen():
    with pytest.raises(dataclasses.FrozenInstanceError):
        ENVELOPE[0].low = 0.0


def test_the_wheel_load_is_the_seeds_for_the_ngt_like_car():
    """The NGT-like car's masses are chosen to give the seed's static wheel load of 57 727 N (its file says so)."""
    vehicle = load_vehicle(shipped_inputs("vehicles")["ngt_like_intermediate"]).vehicle
    wheel_load = next(e for e in ENVELOPE if e.quantity == "static wheel load").value(vehicle)
    assert abs(wheel_load - 57.727) < 0.005
