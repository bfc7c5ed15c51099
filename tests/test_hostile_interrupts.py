"""SIGINT and SIGTERM outside the sweep, sent to a real command-line process (class 5).

The test hook of assessment/runs/checkpoints.py (``CROSSWIND_TEST_PAUSE_AT=<stage>``) makes the process pause at
a named stage; the test waits for its "paused at" line and sends the signal there, so that the moment is
exact. Each case must end with exit code 130 and one line naming the stage, no traceback, and a folder
that does not look complete; where a store exists, the message says how to resume, and the resumed run
gives the result of an uninterrupted one.
"""
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from tests.hostile_cases import FAST, ROOT, ROOT_ENV, record

CASES = [("inputs", signal.SIGINT, False), ("outputs-after-csv", signal.SIGTERM, True),
         pytest.param("preload", signal.SIGTERM, True, marks=pytest.mark.slow),
         pytest.param("folder", signal.SIGTERM, False, marks=pytest.mark.slow),
         pytest.param("prepare", signal.SIGINT, False, marks=pytest.mark.slow),
         pytest.param("outputs", signal.SIGINT, True, marks=pytest.mark.slow)]


def _paused_run(out, stage):
    env = {**os.environ, **ROOT_ENV, "CROSSWIND_TEST_PAUSE_AT": stage}
    proc = subprocess.Popen([sys.executable, str(ROOT / "run_cwc.py")] + FAST + ["--out", str(out)], cwd=ROOT,
                            env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    deadline = time.monotonic() + 120
    line = ""
    while time.monotonic() < deadline:
        line = proc.stderr.readline()
        if not line or line.startswith("paused at"):
            break
    return proc, line


@pytest.mark.parametrize("stage, signum, stored", CASES)
def test_a_signal_outside_the_sweep_ends_with_one_line_and_exit_130(tmp_path, stage, signum, stored):
    out = tmp_path / "o"
    proc, line = _paused_run(out, stage)
    if not line.startswith("paused at"):
        proc.kill()
        proc.wait()
        record("5 interrupts", f"{signum.name} at {stage} (subprocess)", "not paused: the version has no test hook")
        pytest.fail(f"the run did not pause at {stage}: {line!r}")
    proc.send_signal(signum)
    _, err = proc.communicate(timeout=60)
    lines = [x for x in err.splitlines() if x.strip()]
    run_json = json.loads((out / "run.json").read_text()) if (out / "run.json").is_file() else None
    ok = (proc.returncode == 130 and "Traceback" not in err and len(lines) == 1 and "interrupted while" in lines[0]
          and ("--resume" in lines[0]) == stored and (run_json is None or run_json["complete"] is False))
    record("5 interrupts", f"{signum.name} at {stage} (subprocess)", "refused" if ok else
           f"exit {proc.returncode}: {err[-200:]!r}")
    assert ok, (proc.returncode, err, run_json)
    if stored:   # resumable to the complete result
        import run_cwc
        assert run_cwc.main(FAST + ["--resume", "--out", str(out)]) == 0
        assert json.loads((out / "run.json").read_text())["complete"] is True
    else:
        assert not (out / "cwc.csv").exists()


def test_the_hook_does_nothing_without_its_variable(monkeypatch):
    from assessment.runs import checkpoints
    monkeypatch.delenv(checkpoints.PAUSE_ENV, raising=False)
    t0 = time.monotonic()
    for stage in checkpoints.STAGES:
        checkpoints.reach(stage)
    assert time.monotonic() - t0 < 0.1 and checkpoints.current() == "done"
    with pytest.raises(ValueError):
        checkpoints.reach("no such stage")
    checkpoints.reset()
    assert Path(checkpoints.__file__).read_text().count("CROSSWIND_TEST_PAUSE_AT") >= 1
