"""The last hostile inputs and environments, refused or reported with the file, key or path and what was expected.

A FIFO as an input (it would block the open), a time step that makes more steps than a run may take, a damaged
``run.json`` under ``--resume`` (its guard against other inputs would be gone), a full disk (an environment
error with the file and how to continue), a body of 1e-300 kg and springs a vehicle cannot stand on.
"""
from __future__ import annotations

import errno
import json
import os
import shutil
import time

import pytest
import yaml

import run_cwc
from assessment.settings.exit_codes import ExitCode
from assessment.settings.resources import data_file

FAST = ["--speeds-kmh", "200,300", "--aq", "0", "--no-plot", "--jobs", "1", "--quiet"]


def _vehicle(tmp_path, change):
    data = yaml.safe_load(open(data_file("vehicles", "ice3_intermediate.yaml"), encoding="utf-8"))
    aero = data_file("aero", "illustrative_coach.yaml")
    data["aerodynamics_file"] = str(aero)
    change(data["mechanics"])
    path = tmp_path / "vehicle.yaml"
    path.write_text(yaml.safe_dump(data), encoding="utf-8")
    return path


@pytest.mark.skipif(not hasattr(os, "mkfifo"), reason="no FIFOs here")
@pytest.mark.parametrize("option", ["--vehicle", "--scenario", "--reference", "--aero"])
def test_a_fifo_input_is_refused_at_once(tmp_path, capsys, option):
    import threading
    fifo = tmp_path / "input.yaml"
    os.mkfifo(fifo)
    done = threading.Event()

    def unblock():          # should the refusal regress, a blocked open gets a writer after 20 s (the test fails)
        if not done.wait(20.0):
            with open(fifo, "w", encoding="utf-8") as fh:
                fh.write("schema_version: 1\n")
    threading.Thread(target=unblock, daemon=True).start()
    t0 = time.monotonic()
    code = run_cwc.main([option, str(fifo), "--out", str(tmp_path / "o")])
    done.set()
    err = capsys.readouterr().err
    assert time.monotonic() - t0 < 5.0          # nobody writes into the FIFO: an open would block for ever
    assert code == ExitCode.INPUT and "input.yaml" in err and "FIFO" in err and "expected a regular file" in err


def test_a_time_step_making_too_many_steps_is_refused_with_its_key(tmp_path, capsys):
    scen = tmp_path / "s.yaml"
    scen.write_text("schema_version: 1\nname: s\nsource: t\nsolver: {method: transient, time_step_s: 1.0e-12}\n",
                    encoding="utf-8")
    code = run_cwc.main(["--scenario", str(scen), "--wind", "stochastic", "--out", str(tmp_path / "o")])
    err = capsys.readouterr().err
    assert code == ExitCode.INPUT and "s.yaml" in err and "solver.time_step_s" in err and "at most 1,000,000" in err
    assert not (tmp_path / "o").exists()


def test_a_vehicle_file_step_making_too_many_steps_is_refused_with_its_key(tmp_path, capsys):
    data = yaml.safe_load(open(data_file("vehicles", "ice3_intermediate.yaml"), encoding="utf-8"))
    data["aerodynamics_file"] = str(data_file("aero", "illustrative_coach.yaml"))
    data["multibody"]["time_step_s"] = 1e-12
    data["multibody"]["output_sample_period_s"] = 1e-12
    vehicle = tmp_path / "vehicle.yaml"
    vehicle.write_text(yaml.safe_dump(data), encoding="utf-8")
    code = run_cwc.main(["--vehicle", str(vehicle), "--model", "multibody", "--wind", "chinese_hat",
                         "--out", str(tmp_path / "o")])
    err = capsys.readouterr().err
    assert code == ExitCode.INPUT and "vehicle.yaml" in err and "multibody.time_step_s" in err


@pytest.mark.parametrize("damage", ["{\"complete\": fal", "[1, 2]", ""])
def test_resume_with_a_damaged_run_record_is_refused(tmp_path, capsys, damage):
    out = tmp_path / "o"
    assert run_cwc.main(FAST + ["--out", str(out)]) == 0
    (out / "run.json").write_text(damage, encoding="utf-8")
    code = run_cwc.main(FAST + ["--speeds-kmh", "200", "--resume", "--out", str(out)])
    err = capsys.readouterr().err
    assert code == ExitCode.INPUT and "run.json" in err and "cannot be read" in err and "--force" in err
    assert run_cwc.main(FAST + ["--force", "--out", str(out)]) == 0     # the way out it names


def test_a_full_disk_is_an_environment_error_naming_the_file_and_resume_completes(tmp_path, capsys, monkeypatch):
    from assessment.runs import store
    reference = tmp_path / "ref"
    assert run_cwc.main(FAST + ["--out", str(reference)]) == 0
    out = tmp_path / "o"
    original = store.os.fsync
    calls = []

    def full_disk(fd):
        calls.append(fd)
        if len(calls) == 2:       # the second record's flush: the disk is full (a descriptor names no file)
            raise OSError(errno.ENOSPC, "No space left on device")
        return original(fd)
    monkeypatch.setattr(store.os, "fsync", full_disk)
    code = run_cwc.main(FAST + ["--out", str(out)])
    err = capsys.readouterr().err
    assert code == ExitCode.ENVIRONMENT, err
    assert "No space left on device" in err and "--resume" in err and "internal error" not in err
    assert str(out / "points" / "aq0.000_v0300.00.json") in err           # the record it was writing
    assert json.loads((out / "run.json").read_text())["complete"] is False
    assert not list((out / "points").glob(".*"))                          # no temp file left
    monkeypatch.setattr(store.os, "fsync", original)
    assert run_cwc.main(FAST + ["--resume", "--out", str(out)]) == 0
    assert (out / "cwc.csv").read_text() == (reference / "cwc.csv").read_text()


def test_a_write_error_names_the_file_not_its_temp_file(tmp_path, monkeypatch):
    from assessment.io import outputs
    target = tmp_path / "cwc.csv"

    def full(src, dst):       # a failed rename names its source: the temp file, removed right after
        raise OSError(errno.ENOSPC, "No space left on device", src)
    monkeypatch.setattr(outputs.os, "replace", full)
    with pytest.raises(OSError) as caught:
        outputs.write_text_atomic(target, "text")
    assert caught.value.filename == str(target) and caught.value.errno == errno.ENOSPC
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("change, key, expected", [
    (lambda m: m["car_body"].update(mass=1e-300), "mechanics.car_body.mass", ">= 1.0"),
    (lambda m: m["secondary"]["vertical"].update(stiffness=1e-3), "mechanics.secondary.vertical.stiffness",
     "cannot stand"),
    (lambda m: m["primary"]["vertical"].update(stiffness=1.0), "mechanics.primary.vertical.stiffness",
     "cannot stand"),
])
@pytest.mark.parametrize("model", ["quasi_static", "five_mass"])
def test_a_vehicle_that_cannot_stand_is_refused_by_every_model(tmp_path, capsys, change, key, expected, model):
    vehicle = _vehicle(tmp_path, change)
    code = run_cwc.main(["--vehicle", str(vehicle), "--model", model, "--out", str(tmp_path / "o")] + FAST)
    err = capsys.readouterr().err
    assert code == ExitCode.INPUT and "vehicle.yaml" in err and key in err and expected in err


def _small_tmpfs(folder, size: str) -> bool:
    import subprocess
    folder.mkdir()
    done = subprocess.run(["mount", "-t", "tmpfs", "-o", f"size={size}", "tmpfs", str(folder)], capture_output=True)
    return done.returncode == 0


def test_a_really_full_disk_exits_5_and_the_copied_folder_resumes(tmp_path, capsys):
    """A 24 kB tmpfs (where this machine lets the tests mount one; as root on Linux): the run's small files fill
    it; the command ends with exit 5 naming the file, and the folder, copied to a disk with space, resumes to the
    result of an uninterrupted run."""
    import subprocess
    disk = tmp_path / "tiny"
    if not _small_tmpfs(disk, "24k"):
        pytest.skip("cannot mount a tmpfs here (not root, or no permission): the injected write error covers it")
    try:
        code = run_cwc.main(FAST + ["--out", str(disk / "o")])
        err = capsys.readouterr().err
        assert code == ExitCode.ENVIRONMENT, err
        assert "No space left on device" in err and str(disk / "o") in err and "--resume" in err
        shutil.copytree(disk / "o", tmp_path / "o")
    finally:
        subprocess.run(["umount", "-l", str(disk)], capture_output=True)
    assert json.loads((tmp_path / "o" / "run.json").read_text())["complete"] is False
    assert run_cwc.main(FAST + ["--resume", "--out", str(tmp_path / "o")]) == 0
    assert run_cwc.main(FAST + ["--out", str(tmp_path / "ref")]) == 0
    assert (tmp_path / "o" / "cwc.csv").read_text() == (tmp_path / "ref" / "cwc.csv").read_text()


def test_a_worker_that_cannot_write_its_time_histories_exits_5(tmp_path, capsys, monkeypatch):
    from assessment.search import evaluation
    def full(path, *args, **kwargs):
        raise OSError(errno.ENOSPC, "No space left on device", str(path))
    monkeypatch.setattr(evaluation, "write_time_histories", full)
    code = run_cwc.main(["--speeds-kmh", "200", "--aq", "0", "--method", "transient", "--time-histories",
                         "--no-plot", "--jobs", "1", "--quiet", "--out", str(tmp_path / "o")])
    err = capsys.readouterr().err
    assert code == ExitCode.ENVIRONMENT, err
    assert "No space left on device" in err and "time_histories" in err and "--resume" in err


@pytest.mark.parametrize("stage", ["primary", "secondary"])
def test_the_sag_limit_is_the_five_mass_models_own_static_deflection(tmp_path, stage):
    """The refusal's static deflection is the five-mass model's preload per side over the side's springs
    (``vehicles.five_mass.build._preloads``, the offsets the model builds): a stiffness giving 0.49 m there is accepted,
    0.51 m refused."""
    from vehicles.five_mass import build as five_mass
    from vehicles.records import MAX_STATIC_DEFLECTION_M, STANDARD_GRAVITY, load_vehicle
    from wind.records import InputError
    base = load_vehicle(data_file("vehicles", "ice3_intermediate.yaml")).mechanics
    primary, secondary = five_mass._preloads(base, STANDARD_GRAVITY)
    preload = {"primary": primary, "secondary": secondary}[stage]
    n = getattr(base, stage).elements_per_side
    for sag, refused in ((0.98 * MAX_STATIC_DEFLECTION_M, False), (1.02 * MAX_STATIC_DEFLECTION_M, True)):
        k = preload / (n * sag)
        path = _vehicle(tmp_path, lambda m, k=k: m[stage]["vertical"].update(stiffness=k))
        if refused:
            with pytest.raises(InputError, match=f"mechanics.{stage}.vertical.stiffness"):
                load_vehicle(path)
        else:
            load_vehicle(path)
