"""Fuzz test of the input hardening: 240 mutated vehicle and scenario files through the CLI.

Every mutation must end in exit code 2 with a message that names the file and the key path, or in a
valid result (exit 0 or 3); never an uncaught exception (exit 4) or a traceback.
"""
import copy
import math
import random

import pytest
import yaml

from assessment.settings.resources import data_file
import run_cwc
from wind.records import read_yaml

VEHICLE = data_file("vehicles", "ice3_intermediate.yaml")
SCENARIO = data_file("scenarios", "default.yaml")
AERO = data_file("aero", "illustrative_coach.yaml")

BAD_VALUES = [None, "text", True, [], {}, math.nan, math.inf, -math.inf, -1.0, 0.0, 1e30, -1e30, 1e-30,
              [1.0, "x"], 3, "1.5 m"]


def _paths(data, prefix=()):
    if isinstance(data, dict):
        for k, v in data.items():
            yield prefix + (k,)
            yield from _paths(v, prefix + (k,))
    elif isinstance(data, list) and data and isinstance(data[0], dict):
        for i, v in enumerate(data):
            yield from _paths(v, prefix + (i,))


def _mutate(data, rng):
    data = copy.deepcopy(data)
    path = rng.choice(list(_paths(data)))
    parent = data
    for key in path[:-1]:
        parent = parent[key]
    kind = rng.random()
    if kind < 0.25:
        del parent[path[-1]]
        what = "delete"
    elif kind < 0.35:
        parent[f"{path[-1]}_typo"] = parent.pop(path[-1])
        what = "rename"
    elif kind < 0.45 and isinstance(parent[path[-1]], (int, float)) and not isinstance(parent[path[-1]], bool):
        parent[path[-1]] = parent[path[-1]] * rng.choice([1000.0, 0.001, -1.0])  # wrong units / sign
        what = "scale"
    else:
        parent[path[-1]] = rng.choice(BAD_VALUES)
        what = "value"
    return data, f"{what} {'.'.join(map(str, path))}"


def _cases():
    rng = random.Random(14067)
    vehicle, scenario = read_yaml(VEHICLE), read_yaml(SCENARIO)
    vehicle["aerodynamics_file"] = str(AERO)
    scenario["reference_curves"] = [str(data_file("reference_curves", "illustrative_aq0.yaml"))]
    cases = []
    for _ in range(120):
        cases.append(("vehicle",) + _mutate(vehicle, rng))
        cases.append(("scenario",) + _mutate(scenario, rng))
    return cases, vehicle, scenario


CASES, VEHICLE_DATA, SCENARIO_DATA = _cases()


def _write_yaml(path, data):
    text = yaml.safe_dump(data, sort_keys=False).replace(".nan", ".nan").replace("!!python", "")
    path.write_text(text, encoding="utf-8")


def test_broken_yaml_is_refused(tmp_path, capsys):
    bad = tmp_path / "broken.yaml"
    bad.write_text("schema_version: 1\nname: [x\n", encoding="utf-8")
    assert run_cwc.main(["--scenario", str(bad), "--out", str(tmp_path / "o")]) == 2
    assert "broken.yaml" in capsys.readouterr().err


DEFAULT_SHARE = 4
"""Every 4th mutation runs in the default suite (60 of 240, ~7 s); all of them with -m slow."""


@pytest.mark.parametrize("index", [i if i % DEFAULT_SHARE == 0 else pytest.param(i, marks=pytest.mark.slow)
                                   for i in range(len(CASES))])
def test_mutated_input_gives_exit_2_naming_the_key_or_a_result(tmp_path, capsys, index):
    which, data, what = CASES[index]
    vehicle, scenario = tmp_path / "vehicle.yaml", tmp_path / "scenario.yaml"
    _write_yaml(vehicle, data if which == "vehicle" else VEHICLE_DATA)
    _write_yaml(scenario, data if which == "scenario" else SCENARIO_DATA)
    code = run_cwc.main(["--vehicle", str(vehicle), "--scenario", str(scenario), "--speeds-kmh", "300",
                         "--aq", "0.5", "--jobs", "1", "--no-plot", "--quiet", "--out", str(tmp_path / "o")])
    err = capsys.readouterr().err
    assert "Traceback" not in err and "internal error" not in err, f"{what}: {err}"
    assert code in (0, 2, 3), f"{what}: exit {code}: {err}"
    if code == 2:
        key = what.split(" ", 1)[1].split(".")[-1]
        named = f"{which}.yaml" in err or "command line" in err
        assert named, f"{what}: the error does not name the file: {err}"
        assert key.split("_typo")[0] in err or "missing key" in err or "unknown key" in err, \
            f"{what}: the error does not name the key: {err}"
