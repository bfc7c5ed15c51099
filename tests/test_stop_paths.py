"""Every stop path ends the worker processes that ran the points (docs/production-runs.md, "Stopping").

A multibody point with a 3000 s steady-wind transient runs for minutes, in compiled code most of the time. The
command must return within a few seconds of a point timeout, of SIGINT or SIGTERM to it, and its workers must be
gone (checked by their process ids, read from /proc while the run is going); when the parent is killed with
SIGKILL, the workers must follow within 10 s. Before, a timed-out point's worker ran on at 100 % CPU and the
command did not return (Python 3.9-3.13 drop the executor's process table in ``shutdown``).
"""
from __future__ import annotations

import importlib.util
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
LONG = ("schema_version: 1\nname: long\nsource: test\nmodel: multibody\ntrain_speeds_kmh: [200, 300]\n"
        "a_q_ms2: [0]\nsolver: {method: transient, end_time_s: 3000.0}\n")

pytestmark = pytest.mark.skipif(not Path("/proc/self/stat").exists(), reason="reads process ids from /proc")


def _children(pid: int) -> set:
    found = set()
    for name in os.listdir("/proc"):
        if name.isdigit():
            try:
                with open(f"/proc/{name}/stat", encoding="utf-8") as fh:
                    fields = fh.read().rsplit(")", 1)[1].split()
            except OSError:
                continue
            if int(fields[1]) == pid and fields[0] != "Z":
                found.add(int(name))
    return found


def _descendants(pid: int) -> set:
    found, todo = set(), [pid]
    while todo:
        kids = _children(todo.pop())
        todo += list(kids - found)
        found |= kids
    return found


def _alive(pid: int) -> bool:
    try:
        with open(f"/proc/{pid}/stat", encoding="utf-8") as fh:
            return fh.read().rsplit(")", 1)[1].split()[0] != "Z"
    except OSError:
        return False


def _start(tmp_path, jobs: int, *extra):
    scen = tmp_path / "long.yaml"
    scen.write_text(LONG, encoding="utf-8")
    argv = [sys.executable, str(ROOT / "run_cwc.py"), "--scenario", str(scen),
            "--out", str(tmp_path / "o"), "--no-plot", "--quiet", *extra]
    if "--executor" not in extra:
        argv += ["--jobs", str(jobs)]
    env = {k: v for k, v in os.environ.items() if k != "EXUDYN_MODULE"}
    return subprocess.Popen(argv, cwd=tmp_path, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)


def _workers(proc, jobs: int, timeout_s: float = 60.0) -> set:
    """The worker processes of the run, once ``jobs`` of them run (with --jobs 1 the point may run in a
    worker or in the parent: then the set may be empty after the wait)."""
    deadline = time.monotonic() + timeout_s
    seen = set()
    while time.monotonic() < deadline and proc.poll() is None:
        seen |= _descendants(proc.pid)
        if len(seen) >= jobs:
            time.sleep(8.0)        # inside the long run (a Dask cluster starts its workers in a few seconds)
            return seen | _descendants(proc.pid)
        time.sleep(0.2)
    return seen


def _gone(pids, within_s: float) -> bool:
    deadline = time.monotonic() + within_s
    while time.monotonic() < deadline:
        if not any(_alive(p) for p in pids):
            return True
        time.sleep(0.2)
    return False


def _cleanup(pids):
    for p in pids:
        try:
            os.kill(p, signal.SIGKILL)
        except OSError:
            pass


@pytest.mark.parametrize("jobs", [pytest.param(1, marks=pytest.mark.slow), 2])
def test_a_point_timeout_returns_and_leaves_no_worker(tmp_path, jobs):
    t0 = time.monotonic()
    proc = _start(tmp_path, jobs, "--point-timeout", "6")
    pids = _workers(proc, jobs)
    try:
        _, err = proc.communicate(timeout=2 * 6 + 10 + 30)      # two points one after the other with --jobs 1
        took = time.monotonic() - t0
        assert proc.returncode == 3, err[-1500:]
        assert "Timeout" in err
        assert took < (2 if jobs == 1 else 1) * 6 + 10 + 25    # timeouts + start-up (about 6 s here)
        assert _gone(pids, 5.0), [p for p in pids if _alive(p)]
    finally:
        _cleanup(pids)


DASK = ["--executor", "dask", "--dask-workers", "2"]
needs_dask = pytest.mark.skipif(importlib.util.find_spec("distributed") is None,
                                reason="the dask extra is not installed")


@pytest.mark.slow
@needs_dask
def test_a_point_timeout_on_dask_returns_and_leaves_no_worker(tmp_path):
    t0 = time.monotonic()
    proc = _start(tmp_path, 2, "--point-timeout", "10", *DASK)
    pids = _workers(proc, 2)
    try:
        _, err = proc.communicate(timeout=120)
        assert proc.returncode == 3, err[-1500:]
        assert "Timeout" in err and time.monotonic() - t0 < 10 + 60
        assert _gone(pids, 10.0), [p for p in pids if _alive(p)]
    finally:
        _cleanup(pids)


@pytest.mark.parametrize("signum, executor", [(signal.SIGINT, []),
                                              pytest.param(signal.SIGTERM, [], marks=pytest.mark.slow),
                                              pytest.param(signal.SIGINT, DASK, marks=[pytest.mark.slow, needs_dask]),
                                              pytest.param(signal.SIGTERM, DASK, marks=[pytest.mark.slow, needs_dask])])
def test_a_signal_to_the_parent_ends_it_and_its_workers(tmp_path, signum, executor):
    proc = _start(tmp_path, 2, *executor)
    pids = _workers(proc, 2)
    try:
        assert len(pids) >= 2
        t0 = time.monotonic()
        proc.send_signal(signum)
        _, err = proc.communicate(timeout=60)
        assert time.monotonic() - t0 < (15.0 if not executor else 30.0)
        assert proc.returncode == 130, err[-1500:]      # the documented code for SIGINT and SIGTERM
        assert "interrupted" in err and "interrupted: interrupted" not in err and "Traceback" not in err
        assert _gone(pids, 10.0), [p for p in pids if _alive(p)]
    finally:
        _cleanup(pids)


@pytest.mark.parametrize("executor", [[], pytest.param(DASK, marks=[pytest.mark.slow, needs_dask])])
def test_workers_die_with_a_killed_parent(tmp_path, executor):
    proc = _start(tmp_path, 2, *executor)
    pids = _workers(proc, 2)
    try:
        assert len(pids) >= 2
        proc.kill()
        proc.wait(timeout=10)
        assert _gone(pids, 10.0), [p for p in pids if _alive(p)]
    finally:
        _cleanup(pids)
