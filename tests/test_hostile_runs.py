"""Hostile moments and states of a run (classes 5-8 of docs/production-runs.md, "Input checking").

5 an interrupt outside the sweep (parsing, loading the inputs, selecting the engine module, preparing the
  folder, writing the outputs, between cwc.csv and run.json): one line naming the stage, exit 130, the
  resume hint once a store exists, and never a folder that looks complete (run in this process, the
  interrupt raised where the signal handler would raise it; tests/test_hostile_interrupts.py sends real
  signals);
6 ``--force`` over a finished run, interrupted at each moment: the old run's complete-looking files never
  stay beside the new run's store;
7 a point without a valid critical wind speed gets no margin, no verdict and no critical wind speed;
8 a damaged store: unreadable records are recomputed and reported, whatever their damage.
"""
import csv
import json
import logging
import os
import re
import shutil
import signal
from pathlib import Path

import pytest

from tests.hostile_cases import (BEFORE, FAST, REFERENCE, REFUSED, judge, looks_like_result, record, run,
                                 scenario_text)



def _raise_interrupt(*args, **kwargs):
    raise KeyboardInterrupt


def _complete(out):
    try:
        return json.loads((out / "run.json").read_text()).get("complete") is True
    except (OSError, ValueError):
        return False


# --------------------------------------------------------------------------------------------------
# class 5: interrupts outside the sweep, in this process

def _interrupt_at(monkeypatch, where):
    """Make the run raise KeyboardInterrupt (what the CLI's SIGTERM handler and Ctrl-C raise) at ``where``."""
    import yaml

    from assessment.runs import cwc, store
    from assessment.commands import run as main_command
    from wind import records
    if where == "parsing the options":
        monkeypatch.setattr(main_command, "parser", _raise_interrupt)
    elif where == "loading the inputs":
        monkeypatch.setattr(records, "read_yaml", _raise_interrupt)
    elif where == "selecting the engine module":
        monkeypatch.setattr(cwc, "select_exudyn_module", _raise_interrupt)
    elif where == "taking the run lock":
        monkeypatch.setattr(store.RunLock, "acquire", classmethod(lambda cls, folder: _raise_interrupt()))
    elif where == "writing cwc.csv":
        monkeypatch.setattr(cwc.CWCResult, "to_csv", _raise_interrupt)
    elif where == "between cwc.csv and run.json":
        monkeypatch.setattr(yaml, "safe_dump", _raise_interrupt)
    else:
        raise ValueError(where)


STAGES = [("parsing the options", False), ("loading the inputs", False), ("selecting the engine module", False),
          ("taking the run lock", False), ("writing cwc.csv", True), ("between cwc.csv and run.json", True)]


@pytest.mark.parametrize("where, stored", STAGES)
@pytest.mark.parametrize("folder", ["new", "complete before (--force)",
                                    pytest.param("complete before (--resume)", marks=pytest.mark.slow)])
def test_interrupt_outside_the_sweep(tmp_path, monkeypatch, finished_run, where, stored, folder):
    out = tmp_path / "o"
    extra = []
    if folder != "new":
        shutil.copytree(finished_run, out)
        extra = ["--force"] if "force" in folder else ["--resume"]
    _interrupt_at(monkeypatch, where)
    code, err = run(FAST + extra + ["--out", out])
    monkeypatch.undo()
    lines = [line for line in err.splitlines() if line.strip()]
    if code == "raised" or "Traceback" in err:
        outcome = "traceback"
    elif code != 130:
        outcome = f"exit {code}"
    elif len(lines) != 1 or "interrupted" not in lines[0]:
        outcome = "exit 130, but not one line saying interrupted"
    elif stored and "--resume" not in lines[0]:
        outcome = "exit 130, but no resume hint"
    elif folder == "new" and looks_like_result(out):
        outcome = f"exit 130, but {looks_like_result(out)}"
    elif stored and _complete(out):
        outcome = "exit 130, but run.json says complete while the run is not"
    elif folder != "new" and not stored and not _complete(out):
        outcome = "exit 130, but the finished run stored before was marked unfinished without being touched"
    else:
        outcome = REFUSED
    record("5 interrupts", f"{where}, {folder} folder", outcome, err)
    assert outcome == REFUSED, err


@pytest.fixture(scope="session")
def finished_run(tmp_path_factory):
    """A finished one-point run (computed once per session; the tests copy it)."""
    folder = tmp_path_factory.mktemp("finished") / "o"
    code, err = run(FAST + ["--out", folder])
    assert code == 0, err
    return folder


def test_resume_after_an_interrupt_between_cwc_csv_and_run_json(tmp_path, monkeypatch, finished_run):
    out = tmp_path / "o"
    _interrupt_at(monkeypatch, "between cwc.csv and run.json")
    code, err = run(FAST + ["--out", out])
    monkeypatch.undo()
    assert code == 130 and (out / "cwc.csv").is_file() and not _complete(out), err
    assert run(FAST + ["--resume", "--out", out])[0] == 0
    assert _complete(out)
    assert (out / "cwc.csv").read_bytes() == (finished_run / "cwc.csv").read_bytes()


# --------------------------------------------------------------------------------------------------
# class 6: --force over a finished run, interrupted

def _force_interrupt(monkeypatch, where):
    from assessment.runs import points, store
    if where == "clearing the old store":
        monkeypatch.setattr(store.ResultStore, "clear", _raise_interrupt)
    elif where == "removing the old cwc.csv":
        real = Path.unlink

        def unlink(self, *args, **kwargs):
            if self.name == "cwc.csv":
                raise KeyboardInterrupt
            return real(self, *args, **kwargs)
        monkeypatch.setattr(Path, "unlink", unlink)
    elif where == "computing the point":
        monkeypatch.setattr(points, "evaluate_sweep_point", _raise_interrupt)
    else:
        _interrupt_at(monkeypatch, where)


FORCE_STAGES = ["clearing the old store", "removing the old cwc.csv", "between cwc.csv and run.json",
                pytest.param("computing the point", marks=pytest.mark.slow),
                pytest.param("writing cwc.csv", marks=pytest.mark.slow)]


@pytest.mark.parametrize("where", FORCE_STAGES)
def test_force_interrupted_leaves_nothing_complete_looking(tmp_path, monkeypatch, finished_run, where):
    out = tmp_path / "o"
    shutil.copytree(finished_run, out)
    _force_interrupt(monkeypatch, where)
    code, err = run(["--speeds-kmh", "200", "--aq", "0", "--no-plot", "--quiet", "--force", "--out", out])
    monkeypatch.undo()
    if code == "raised" or "Traceback" in err:
        outcome = "traceback"
    elif code != 130:
        outcome = f"exit {code}"
    elif _complete(out) or looks_like_result(out):
        outcome = "the old run's run.json still says complete beside the new run's store"
    else:
        outcome = REFUSED
    record("6 force after interrupt", f"--force interrupted while {where}", outcome, err)
    assert outcome == REFUSED, err
    # the interrupted --force run can be resumed to the new run's result
    code, err = run(["--speeds-kmh", "200", "--aq", "0", "--no-plot", "--quiet", "--resume", "--out", out])
    assert code == 0 and _complete(out), err
    rows = list(csv.DictReader((out / "cwc.csv").open()))
    assert [(r["train_speed_kmh"], r["a_q_ms2"]) for r in rows] == [("200", "0")]


# --------------------------------------------------------------------------------------------------
# class 7: no verdict for a point without a valid critical wind speed

VERDICT_CASES = [(5.0, 1e-4, "300,400"), (4.0, 1e-4, "200,250"), (3.0, 1e-5, "120,160"), (5.0, 1e-5, "350"),
                 (2.0, 1e-5, "220,380")]


@pytest.mark.parametrize("tol_ms, tol_unloading, speeds", VERDICT_CASES[:2] + [
    pytest.param(*c, marks=pytest.mark.slow) for c in VERDICT_CASES[2:]])
def test_points_without_a_valid_critical_speed_get_no_verdict(tmp_path, tol_ms, tol_unloading, speeds):
    text = scenario_text().replace("wind_speed_tolerance_ms: 0.01", f"wind_speed_tolerance_ms: {tol_ms}")
    text = text.replace("unloading_tolerance: 0.005", f"unloading_tolerance: {tol_unloading}")
    scenario = tmp_path / "s.yaml"
    scenario.write_text(text)
    out = tmp_path / "o"
    code, err = run(["--scenario", scenario, "--reference", REFERENCE, "--speeds-kmh", speeds, "--aq", "0",
                     "--no-plot", "--quiet", "--out", out])
    rows = list(csv.DictReader((out / "cwc.csv").open())) if (out / "cwc.csv").is_file() else []
    bad = [r for r in rows if r["status"] != "ok"]
    assert bad, "the coarse tolerance must leave points without a valid critical wind speed"
    wrong = [r for r in bad if r["critical_wind_speed_ms"] or r["margin_ms"] or r["verdict"]]
    if code == "raised" or "Traceback" in err:
        outcome = "traceback"
    elif code != 3:
        outcome = f"exit {code}"
    elif wrong:
        first = wrong[0]
        outcome = f"{first['status']} with u_cr {first['critical_wind_speed_ms']!r}, verdict {first['verdict']!r}"
    elif not all(r["max_unloading"] and " m/s" in r["reason"] for r in bad):
        outcome = "the unloading found or the wind speed where it was found is missing"
    elif not all(r["reference_wind_speed_ms"] for r in rows):
        outcome = "the reference wind speed is missing"
    else:
        outcome = REFUSED
    record("7 verdict", f"tolerance {tol_ms} m/s, {tol_unloading}, speeds {speeds}", outcome, err)
    assert outcome == REFUSED, (err, rows)
    assert f"{len(bad)} of {len(rows)} points without a valid critical wind speed" in err


# --------------------------------------------------------------------------------------------------
# class 8: a damaged store

@pytest.fixture(scope="session")
def base_run(tmp_path_factory):
    """A finished two-point run with its store (computed once per session; the tests copy it)."""
    folder = tmp_path_factory.mktemp("store") / "o"
    code, err = run(["--speeds-kmh", "300", "--aq", "0,0.5", "--no-plot", "--quiet", "--out", folder])
    assert code == 0, err
    return folder


def _forged(record_path, change):
    """A record edited and given a matching checksum (the checksum finds damage, not intent)."""
    from assessment.runs.canonical import canonical_json, sha256_hex
    data = json.loads(record_path.read_text())
    body = {k: v for k, v in data.items() if k != "record_sha256"}
    change(body)
    return json.dumps(dict(body, record_sha256=sha256_hex(canonical_json(body))))


DAMAGE = {
    "nested 200000 levels": lambda p: p.write_text("[" * 200_000 + "]" * 200_000),
    "an integer of 5000 digits": lambda p: p.write_text('{"point_id": ' + "9" * 5000 + "}"),
    "a number 1e999": lambda p: p.write_text(re.sub(r'"wall_time_s": [^,\n}]+', '"wall_time_s": 1e999',
                                                    p.read_text())),
    "truncated": lambda p: p.write_text(p.read_text()[: len(p.read_text()) // 2]),
    "empty": lambda p: p.write_text(""),
    "binary garbage": lambda p: p.write_bytes(b"\xff\xfe\x00\x01" * 100),
    "JSON null": lambda p: p.write_text("null"),
    "a JSON list": lambda p: p.write_text("[1, 2]"),
    "forged: result of the wrong type": lambda p: p.write_text(_forged(p, lambda b: b.update(result=5))),
    "forged: ok without a result": lambda p: p.write_text(_forged(p, lambda b: b.update(result=None))),
    "forged: wall time a string": lambda p: p.write_text(_forged(p, lambda b: b.update(wall_time_s="x"))),
    "a dangling link": lambda p: (p.unlink(), p.symlink_to(p.parent / "nowhere.json")),
    "larger than 16 MB": lambda p: p.write_text(" " * (17 * 1024 * 1024)),
    "a FIFO": lambda p: (p.unlink(), os.mkfifo(p)),
    "a link to /dev/zero": lambda p: (p.unlink(), p.symlink_to("/dev/zero")),
}
SLOW_DAMAGE = ("larger than 16 MB", "a FIFO", "a link to /dev/zero", "forged: wall time a string", "JSON null",
               "empty")
DANGEROUS_BEFORE = ("a FIFO", "a link to /dev/zero")


class _Timeout(Exception):
    pass


@pytest.mark.parametrize("damage", [d if d not in SLOW_DAMAGE else pytest.param(d, marks=pytest.mark.slow)
                                    for d in DAMAGE])
def test_damaged_records_are_recomputed_and_reported(tmp_path, caplog, base_run, damage):
    if BEFORE and damage in DANGEROUS_BEFORE:
        record("8 damaged store", f"record: {damage}", "skipped (would block or exhaust memory)")
        pytest.skip("blocks or exhausts memory in the version under test")
    out = tmp_path / "o"
    shutil.copytree(base_run, out, symlinks=True)
    victim = sorted((out / "points").glob("*.json"))[0]
    DAMAGE[damage](victim)
    caplog.set_level(logging.WARNING)    # the warning of the damaged record (this process's logging)

    def alarm(signum, frame):
        raise _Timeout
    previous = signal.signal(signal.SIGALRM, alarm)
    signal.alarm(60)
    try:
        code, err = run(["--speeds-kmh", "300", "--aq", "0,0.5", "--no-plot", "--resume", "--out", out])
    except _Timeout:
        code, err = "hung", ""
    finally:
        signal.alarm(0)
        signal.signal(signal.SIGALRM, previous)
    if code == "hung":
        outcome = "hung (no end within 60 s)"
    elif code == "raised" or "Traceback" in err:
        outcome = "traceback"
    elif code != 0:
        outcome = f"exit {code}"
    else:
        run_json = json.loads((out / "run.json").read_text())
        same = (out / "cwc.csv").read_bytes() == (base_run / "cwc.csv").read_bytes()
        reported = run_json["sweep"]["damaged_records_recomputed"] == 1 and "damaged record" in caplog.text
        outcome = REFUSED if same and reported and _complete(out) else (
            f"exit 0, but {'not reported' if not reported else 'another result'}")
    record("8 damaged store", f"record: {damage}", outcome, err)
    assert outcome == REFUSED, err[-2000:]
    assert victim.is_file() and not victim.is_symlink()


@pytest.mark.parametrize("how", ["points is a file", "points is a link", "a record path is a folder",
                                 "a temp name is a folder"])
def test_unusable_store_is_refused_at_the_start(tmp_path, base_run, how):
    out = tmp_path / "o"
    shutil.copytree(base_run, out)
    points = out / "points"
    if how == "points is a file":
        shutil.rmtree(points)
        points.write_text("x")
    elif how == "points is a link":
        shutil.move(points, tmp_path / "elsewhere")
        points.symlink_to(tmp_path / "elsewhere")
    elif how == "a record path is a folder":
        victim = sorted(points.glob("*.json"))[0]
        victim.unlink()
        victim.mkdir()
    else:
        (points / ".aq0.000_v0300.00.abc.tmp").mkdir()
    before = sorted(str(p.relative_to(out)) for p in out.rglob("*"))
    code, err = run(["--speeds-kmh", "300", "--aq", "0,0.5", "--no-plot", "--quiet", "--resume", "--out", out])
    outcome = judge(code, err, None, ["--out", "points"], ["expected" if "file" in how else ""])
    record("8 damaged store", f"unusable store: {how}", outcome, err)
    assert outcome == REFUSED, err
    assert sorted(str(p.relative_to(out)) for p in out.rglob("*")) == before     # nothing touched
