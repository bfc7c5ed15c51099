"""The multibody car through the command line: a short CWC in the default run, the full 15 speeds as a slow
test, and the CWCs of both models of one vehicle file on one comparison figure (seed Fig. 19 style).

References: the five-mass run of the same vehicle file and speeds (a second model of the same physics); the
first-order explanation of their steady-state difference is tested in tests/vehicles/multibody/test_steady.py.
"""
import csv
import json

import pytest
import yaml

import run_cwc

STEADY = ["--wind", "steady", "--aq", "0", "--no-plot", "--quiet"]
SEARCH_TOLERANCE = 0.005      # |max dQ/Q0 - 0.9| at the root (the search's unloading tolerance)


def _rows(folder):
    return {float(r["train_speed_kmh"]): r for r in csv.DictReader((folder / "cwc.csv").open())}


def _runs(tmp_path, speeds):
    mb, fm = tmp_path / "multibody", tmp_path / "five_mass"
    assert run_cwc.main(STEADY + ["--model", "multibody", "--speeds-kmh", speeds, "--jobs", "2",
                                  "--out", str(mb)]) == 0
    assert run_cwc.main(STEADY + ["--speeds-kmh", speeds, "--out", str(fm)]) == 0
    return mb, fm


def _check(mb, fm, n):
    rows_mb, rows_fm = _rows(mb), _rows(fm)
    assert len(rows_mb) == n and all(r["status"] == "ok" for r in rows_mb.values())
    for r in rows_mb.values():
        assert abs(float(r["max_unloading"]) - 0.9) <= SEARCH_TOLERANCE
    u_mb = [float(rows_mb[v]["critical_wind_speed_ms"]) for v in sorted(rows_mb)]
    u_fm = [float(rows_fm[v]["critical_wind_speed_ms"]) for v in sorted(rows_fm)]
    assert u_mb == sorted(u_mb, reverse=True)               # a faster train, a lower critical wind speed
    # The multibody car unloads more (track roll, lee contact at the flange root, wheelset shift: all lower
    # the windward load, 1.7 % of Q0 at 28 m/s); near dQ/Q0 = 0.9 that is 1-2 % of u_cr.
    for a, b in zip(u_mb, u_fm, strict=True):
        assert 0.0 < (b - a) / b < 0.03, (u_mb, u_fm)
    assert json.loads((mb / "run.json").read_text())["complete"] is True
    assert yaml.safe_load((mb / "inputs.yaml").read_text())["scenario"]["model"] == "multibody"
    return u_mb, u_fm


def test_three_speed_multibody_cwc_through_the_cli(tmp_path):
    mb, fm = _runs(tmp_path, "200,300,400")
    _check(mb, fm, 3)
    page = tmp_path / "both.html"
    assert run_cwc.main(["compare", str(mb), str(fm), "--labels", "multibody,five-mass", "--out", str(page)]) == 0
    html = page.read_text()
    assert "multibody" in html and "five-mass" in html and "<img" in html
    assert "scenario.model" in html                        # the inputs that differ: the model


@pytest.mark.slow
def test_fifteen_speed_multibody_cwc_through_the_cli(tmp_path):
    mb, fm = _runs(tmp_path, "120:400:20")
    _check(mb, fm, 15)


@pytest.mark.slow
@pytest.mark.parametrize("wind, extra", [("chinese_hat", []), ("stochastic", ["--realisations", "2"])])
def test_unsteady_multibody_points_through_the_cli(tmp_path, wind, extra):
    """Gust and turbulence on the car (runs above the critical wind overturn it and end early): every point
    is found, at the unloading limit, below the five-mass model's critical wind speed of the same wind."""
    mb, fm = tmp_path / "mb", tmp_path / "fm"
    common = ["--wind", wind, "--aq", "0", "--speeds-kmh", "200,300", "--no-plot", "--quiet"] + extra
    assert run_cwc.main(common + ["--model", "multibody", "--jobs", "2", "--out", str(mb)]) == 0
    assert run_cwc.main(common + ["--jobs", "2", "--out", str(fm)]) == 0
    rows_mb, rows_fm = _rows(mb), _rows(fm)
    for v, r in rows_mb.items():
        assert r["status"] == "ok", r["reason"]
        assert abs(float(r["max_unloading"]) - 0.9) <= SEARCH_TOLERANCE
        assert float(r["critical_wind_speed_ms"]) < float(rows_fm[v]["critical_wind_speed_ms"])


@pytest.mark.parametrize("debug", [False, True])
def test_a_failing_multibody_point_is_a_failed_point_with_or_without_debug(tmp_path, debug):
    """A multibody point whose runs cannot converge (Newton tolerances no step can meet) fails with exit code 3
    and its reason in cwc.csv, on the fast module as on the regular one (--debug); --debug adds the traceback."""
    import os
    import subprocess
    import sys
    from pathlib import Path
    scen = tmp_path / "impossible.yaml"
    scen.write_text("schema_version: 1\nname: impossible\nsource: test\nmodel: multibody\nwind_model: chinese_hat\n"
                    "train_speeds_kmh: [260]\na_q_ms2: [0]\nsolver: {method: transient, newton_relative_tolerance: "
                    "1.0e-30, newton_absolute_tolerance: 1.0e-30}\n", encoding="utf-8")
    script = Path(run_cwc.__file__).resolve()
    argv = [sys.executable, str(script), "--scenario", str(scen), "--out", str(tmp_path / "o"), "--no-plot",
            "--jobs", "1"] + (["--debug"] if debug else [])
    env = {k: v for k, v in os.environ.items() if k != "EXUDYN_MODULE"}
    done = subprocess.run(argv, capture_output=True, text=True, env=env, timeout=300)
    assert done.returncode == 3, done.stderr[-2000:]
    text = (tmp_path / "o" / "cwc.csv").read_text()
    assert "failed" in text and "repeated with the time step times 0.5" in text
    assert ("Traceback" in done.stderr) == debug
    assert "internal error" not in done.stderr
