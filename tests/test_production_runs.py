"""Production runs through the CLI: parallel = serial, kill and resume, damaged records, failures."""
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

import run_cwc

ROOT = Path(__file__).resolve().parents[1]
SHORT = ["--speeds-kmh", "200,300,400", "--aq", "0,1", "--no-plot", "--quiet"]
TRANSIENT = ["--method", "transient", "--speeds-kmh", "200,250,300,350,400", "--aq", "0", "--no-plot", "--quiet"]
BUSY = ["--model", "multibody", "--wind", "steady", "--speeds-kmh", "120:200:20", "--aq", "0", "--no-plot", "--quiet"]
"""Five multibody points: a run that lasts long enough (seconds a point) for a second run to meet its lock."""


def test_jobs_1_and_2_give_identical_csv(tmp_path):
    assert run_cwc.main(SHORT + ["--jobs", "1", "--out", str(tmp_path / "a")]) == 0
    assert run_cwc.main(SHORT + ["--jobs", "2", "--out", str(tmp_path / "b")]) == 0
    assert (tmp_path / "a" / "cwc.csv").read_bytes() == (tmp_path / "b" / "cwc.csv").read_bytes()


@pytest.mark.slow   # 14 s: a fresh interpreter running two sweeps
def test_workers_use_the_exudyn_module_already_loaded_by_the_caller(tmp_path):
    # An interactive session (or a test process) that imported exudyn before calling main(): the
    # spawned workers must load the same module (normal or fast) as the caller, or jobs 1
    # (in-process) and jobs 2 (workers) differ in the last bits. (Forked workers inherit it.)
    script = (
        "import os, sys\n"
        "os.environ.pop('EXUDYN_MODULE', None)\n"
        "os.environ['EXUDYN_SUPPRESS_UI_WINDOW_OPEN'] = '1'\n"
        "import exudyn\n"
        "import run_cwc\n"
        f"args = {TRANSIENT!r} + ['--speeds-kmh', '200,300']\n"
        "rc1 = run_cwc.main(args + ['--jobs', '1', '--out', sys.argv[1] + '/a'])\n"
        "rc2 = run_cwc.main(args + ['--jobs', '2', '--start-method', 'spawn', '--out', sys.argv[1] + '/b'])\n"
        "sys.exit(10 * rc1 + rc2)\n")
    env = {k: v for k, v in os.environ.items() if k != "EXUDYN_MODULE"}
    proc = subprocess.run([sys.executable, "-c", script, str(tmp_path)], cwd=ROOT, env=env,
                          capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr[-2000:]
    # the stored records hold every double exactly (cwc.csv rounds them)
    for rec in sorted((tmp_path / "a" / "points").glob("*.json")):
        other = tmp_path / "b" / "points" / rec.name
        assert json.loads(rec.read_text())["result"] == json.loads(other.read_text())["result"], rec.name


def test_refuses_a_non_empty_output_folder(tmp_path, capsys):
    out = tmp_path / "o"
    out.mkdir()
    (out / "notes.txt").write_text("mine")
    assert run_cwc.main(SHORT + ["--out", str(out)]) == 2
    assert "--resume" in capsys.readouterr().err and (out / "notes.txt").read_text() == "mine"


def _same_exudyn_module_env():
    """The environment of a CLI subprocess that loads this process's Exudyn module (normal or fast)."""
    fast = "exudyn.exudynCPPfast" in sys.modules
    return {**os.environ, "EXUDYN_SUPPRESS_UI_WINDOW_OPEN": "1", "MPLBACKEND": "Agg",
            "EXUDYN_MODULE": "fast" if fast else ""}


def _cli(args):
    """The CLI as a subprocess on this process's Exudyn module: its records resume in-process."""
    return subprocess.Popen([sys.executable, str(ROOT / "run_cwc.py")] + args, cwd=ROOT, env=_same_exudyn_module_env(),
                            stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)


def test_sigkill_then_resume_equals_an_uninterrupted_run(tmp_path):
    full, cut = tmp_path / "full", tmp_path / "cut"
    assert run_cwc.main(TRANSIENT + ["--jobs", "1", "--out", str(full)]) == 0
    proc = _cli(TRANSIENT + ["--jobs", "1", "--out", str(cut)])
    deadline = time.monotonic() + 120
    while len(list((cut / "points").glob("*.json"))) < 2 and time.monotonic() < deadline:
        time.sleep(0.05)
    proc.send_signal(signal.SIGKILL)
    proc.wait(timeout=30)
    done = list((cut / "points").glob("*.json"))
    assert 2 <= len(done) < 5, "the kill must land in the middle of the run"
    for record in done:  # no partial record survives: every record file is complete JSON
        json.loads(record.read_text())
    assert (cut / ".run.lock").exists()          # left by the killed run: stale, taken over below
    assert run_cwc.main(TRANSIENT + ["--jobs", "1", "--resume", "--out", str(cut)]) == 0
    assert not (cut / ".run.lock").exists()
    run = json.loads((cut / "run.json").read_text())
    assert run["sweep"]["reused_points"] == len(done)
    assert (cut / "cwc.csv").read_bytes() == (full / "cwc.csv").read_bytes()


@pytest.mark.slow   # 20 s; the lock itself is tested in tests/assessment/runs/test_store.py
def test_a_second_run_into_a_busy_folder_is_refused_and_the_first_completes(tmp_path, capsys):
    out = tmp_path / "o"
    first = _cli(BUSY + ["--jobs", "1", "--out", str(out)])
    deadline = time.monotonic() + 120
    while not list((out / "points").glob("*.json")) and time.monotonic() < deadline:
        time.sleep(0.05)
    assert first.poll() is None, "the first run must still be running"
    # --force would delete the first run's records: the lock refuses before anything is touched
    for extra in (["--force"], ["--resume"]):
        assert run_cwc.main(BUSY + extra + ["--jobs", "1", "--out", str(out)]) == 2
        err = capsys.readouterr().err
        assert "in use by another run" in err and f"pid {first.pid}" in err
    assert first.wait(timeout=300) == 0, first.stderr.read().decode()
    assert len(list((out / "points").glob("*.json"))) == 5
    assert len((out / "cwc.csv").read_text().splitlines()) == 1 + 5
    assert not (out / ".run.lock").exists()


@pytest.mark.slow   # 7 s through the CLI; the sweep-level timeout tests stay in the default run
def test_point_timeout_fails_slow_points_and_resume_recomputes_them(tmp_path, capsys):
    out = tmp_path / "o"
    two = ["--method", "transient", "--speeds-kmh", "200,300", "--aq", "0", "--no-plot", "--quiet",
           "--jobs", "1"]
    # a transient point takes several solves of about 0.3 s: 0.05 s is far too short for any
    assert run_cwc.main(two + ["--point-timeout", "0.05", "--out", str(out)]) == 3
    err = capsys.readouterr().err
    assert err.count("Timeout: the point was still running after 0.05 s") == 2
    assert json.loads((out / "run.json").read_text())["point_timeout_s"] == 0.05
    assert run_cwc.main(two + ["--resume", "--point-timeout", "600", "--out", str(out)]) == 0
    run = json.loads((out / "run.json").read_text())
    assert run["sweep"]["reused_points"] == 0 and run["failed_points"] == 0
    assert run_cwc.main(two + ["--out", str(tmp_path / "plain")]) == 0
    assert (out / "cwc.csv").read_bytes() == (tmp_path / "plain" / "cwc.csv").read_bytes()


@pytest.mark.parametrize("bad", ["0", "-3", "inf", "nan"])
def test_bad_point_timeout_is_an_input_error(tmp_path, capsys, bad):
    assert run_cwc.main(SHORT + ["--point-timeout", bad, "--out", str(tmp_path / "o")]) == 2
    assert "--point-timeout" in capsys.readouterr().err
    assert not (tmp_path / "o").exists()


def test_damaged_record_is_recomputed(tmp_path):
    out = tmp_path / "o"
    assert run_cwc.main(SHORT + ["--out", str(out)]) == 0
    reference = (out / "cwc.csv").read_bytes()
    victim = sorted((out / "points").glob("*.json"))[1]
    text = victim.read_text()
    victim.write_text(text.replace('"critical_wind_speed_ms": ', '"critical_wind_speed_ms": 1', 1))
    assert run_cwc.main(SHORT + ["--resume", "--out", str(out)]) == 0
    run = json.loads((out / "run.json").read_text())
    assert run["sweep"]["damaged_records_recomputed"] == 1 and run["sweep"]["reused_points"] == 5
    assert (out / "cwc.csv").read_bytes() == reference


def test_failing_points_are_reported_while_the_others_finish(tmp_path, capsys):
    scen = tmp_path / "s.yaml"
    scen.write_text("schema_version: 1\nname: capped\nsource: test\ntrain_speeds_kmh: [120, 400]\n"
                    "a_q_ms2: [0]\nsearch: {max_wind_speed_ms: 35.0}\n", encoding="utf-8")
    out = tmp_path / "o"
    assert run_cwc.main(["--scenario", str(scen), "--out", str(out), "--no-plot", "--quiet"]) == 3
    rows = (out / "cwc.csv").read_text().splitlines()[1:]
    assert rows[0].split(",")[5] == "not_reached" and "35" in rows[0]
    assert rows[1].split(",")[5] == "ok"
    assert "1 of 2 points" in capsys.readouterr().err


def test_sigterm_stops_cleanly_and_says_how_to_resume(tmp_path):
    out = tmp_path / "t"
    proc = _cli(TRANSIENT + ["--jobs", "2", "--out", str(out)])
    deadline = time.monotonic() + 120
    while len(list((out / "points").glob("*.json"))) < 1 and time.monotonic() < deadline:
        time.sleep(0.05)
    proc.send_signal(signal.SIGTERM)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 130, err
    assert b"--resume" in err
    assert run_cwc.main(TRANSIENT + ["--jobs", "1", "--resume", "--out", str(out)]) == 0


# ---------------------------------------------------------------------------------- on Dask

SHORT_SCENARIOS = {   # few, short transient runs: what is compared is the engine, not the physics
    "steady": "solver: {method: transient, end_time_s: 20.0}\ntrain_speeds_kmh: [200, 300]\n",
    "gust": ("wind_model: chinese_hat\nsolver: {method: transient}\ntrain_speeds_kmh: [200, 300]\n"
             "unsteady: {assessment_start_time_s: 4.0, gust_peak_time_s: 8.0, gust_end_time_s: 12.0}\n"),
    "stochastic": ("wind_model: stochastic\nsolver: {method: transient}\ntrain_speeds_kmh: [300]\n"
                   "turbulence: {min_frequency_hz: 0.05, n_frequencies: 200}\nunsteady: {realisations: 2}\n"),
}


def _short_scenario(folder, kind):
    path = folder / f"{kind}.yaml"
    path.write_text(f"schema_version: 1\nname: short-{kind}\nsource: test\na_q_ms2: [0.0]\n"
                    + SHORT_SCENARIOS[kind], encoding="utf-8")
    return path


@pytest.mark.parametrize("kind", sorted(SHORT_SCENARIOS))
def test_dask_runs_write_the_files_of_local_runs(kind, tmp_path, dask_cluster):
    base = ["--scenario", str(_short_scenario(tmp_path, kind)), "--no-plot", "--quiet"]
    assert run_cwc.main(base + ["--jobs", "2", "--out", str(tmp_path / "local")]) == 0
    # on the 2 workers of an existing cluster (--dask-workers, a cluster of the run's own, is
    # exercised by the SIGKILL test below and by the sweep driver in tests/assessment)
    dask = ["--executor", "dask", "--scheduler", dask_cluster.scheduler_address]
    assert run_cwc.main(base + dask + ["--out", str(tmp_path / "dask")]) == 0
    names = ["cwc.csv"] + (["realisations.csv"] if kind == "stochastic" else [])
    for name in names:
        assert (tmp_path / "dask" / name).read_bytes() == (tmp_path / "local" / name).read_bytes(), name
    assert (kind == "stochastic") == (tmp_path / "local" / "realisations.csv").exists()


@pytest.mark.slow
def test_a_dask_run_killed_with_sigkill_resumes_on_dask_to_the_local_result(tmp_path, dask_cluster):
    full, cut = tmp_path / "full", tmp_path / "cut"
    assert run_cwc.main(TRANSIENT + ["--jobs", "2", "--out", str(full)]) == 0
    with open(tmp_path / "stderr.txt", "wb") as err:
        proc = subprocess.Popen([sys.executable, str(ROOT / "run_cwc.py")] + TRANSIENT
                                + ["--executor", "dask", "--dask-workers", "2", "--out", str(cut)],
                                cwd=ROOT, env=_same_exudyn_module_env(), stdout=subprocess.DEVNULL, stderr=err)
        deadline = time.monotonic() + 180
        while len(list((cut / "points").glob("*.json"))) < 2 and time.monotonic() < deadline:
            assert proc.poll() is None, (tmp_path / "stderr.txt").read_text()[-2000:]
            time.sleep(0.05)
        proc.send_signal(signal.SIGKILL)
        proc.wait(timeout=30)
    done = list((cut / "points").glob("*.json"))
    assert 2 <= len(done) < 5, "the kill must land in the middle of the run"
    assert run_cwc.main(TRANSIENT + ["--executor", "dask", "--scheduler", dask_cluster.scheduler_address,
                                     "--resume", "--out", str(cut)]) == 0
    assert json.loads((cut / "run.json").read_text())["sweep"]["reused_points"] == len(done)
    assert (cut / "cwc.csv").read_bytes() == (full / "cwc.csv").read_bytes()
    for record in sorted((full / "points").glob("*.json")):   # every double, not only cwc.csv's digits
        assert json.loads(record.read_text())["result"] == \
            json.loads((cut / "points" / record.name).read_text())["result"], record.name


def test_resume_with_other_inputs_is_refused_and_the_stored_run_kept(tmp_path, capsys):
    """--resume continues the run stored in the folder: with other inputs (here: another speed list, or the
    vehicle file left out) it is refused before anything changes, naming the stored run's command line."""
    out = tmp_path / "o"
    assert run_cwc.main(SHORT + ["--out", str(out)]) == 0
    before = {p.name: p.read_bytes() for p in out.iterdir() if p.is_file()}
    capsys.readouterr()
    other = ["--speeds-kmh", "250", "--aq", "0", "--no-plot", "--quiet", "--resume", "--out", str(out)]
    assert run_cwc.main(other) == 2
    err = capsys.readouterr().err
    assert "--resume" in err and "differ" in err and "--force" in err and "stored run:" in err
    assert {p.name: p.read_bytes() for p in out.iterdir() if p.is_file()} == before
    # the same inputs resume (every point reused)
    assert run_cwc.main(SHORT + ["--resume", "--out", str(out)]) == 0
    assert json.loads((out / "run.json").read_text())["sweep"]["reused_points"] == 6
    # a run stored by another version of the tool: refused with the versions named
    stored = json.loads((out / "run.json").read_text())
    (out / "run.json").write_text(json.dumps({**stored, "tool_version": "0.0.1"}))
    capsys.readouterr()
    assert run_cwc.main(SHORT + ["--resume", "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert "version 0.0.1" in err and "--force" in err and "Traceback" not in err
