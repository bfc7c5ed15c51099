"""Sweep engine: identical output for any jobs, failure isolation, resume after kill, Ctrl-C."""
import json
import math
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from assessment.runs.progress import Progress
from assessment.runs.canonical import inputs_hash
from assessment.runs.errors import SweepInputError
from assessment.runs.local_executor import DEFAULT_START_METHOD
from assessment.runs.store import ResultStore, prepare
from assessment.runs.sweep import EXIT_INTERRUPTED, EXIT_OK, EXIT_POINTS_FAILED, SweepInterrupted, run_sweep
from tests.assessment.sweep_dummies import make_points, polynomial, records_csv

REPO = Path(__file__).resolve().parents[3]
FAILING = {2: "raise", 3: "nan", 4: "exit", 5: "inf_nested", 6: "list"}


def _expected_y(point):
    """Independent evaluation of the dummy's y in this process (same float operations)."""
    a, b, c, x = point["a"], point["b"], point["c"], point["x"]
    return a * x * x + b * x + c


def test_jobs_1_and_2_give_identical_records_and_csv():
    points = make_points(9, sleep_s=0.01, modes=FAILING)
    r1 = run_sweep(points, polynomial, jobs=1)
    r2 = run_sweep(points, polynomial, jobs=2)
    assert r1.records == r2.records
    assert records_csv(r1) == records_csv(r2)
    assert [r.point_id for r in r2.records] == [p["point_id"] for p in points]  # point order
    for point, rec in zip(points, r2.records, strict=True):
        if rec.ok:  # bit for bit: the JSON round trip keeps every float exactly
            assert rec.result["y"].hex() == _expected_y(point).hex()


def test_in_process_run_is_identical_to_worker_run():
    points = make_points(6, modes={1: "raise", 2: "nan"})
    assert run_sweep(points, polynomial, in_process=True).records == \
        run_sweep(points, polynomial, jobs=2).records


def test_failures_are_isolated_and_reported():
    points = make_points(9, sleep_s=0.01, modes=FAILING)
    result = run_sweep(points, polynomial, jobs=2)
    by_id = {r.point_id: r for r in result.records}
    assert result.n_ok == 4 and result.n_failed == 5 and result.exit_code == EXIT_POINTS_FAILED
    assert [r.point_id for r in result.failures] == ["p002", "p003", "p004", "p005", "p006"]
    assert by_id["p002"].reason == "ValueError: impossible search range for p002"
    assert by_id["p002"].failure_kind == "exception" and "Traceback" in by_id["p002"].traceback
    assert by_id["p003"].reason == "NonFiniteResult: $.y is nan; expected a finite number"
    assert by_id["p004"].failure_kind == "worker_died" and by_id["p004"].reason.startswith("WorkerDied")
    assert by_id["p005"].reason == "NonFiniteResult: $.series[1] is inf; expected a finite number"
    assert by_id["p006"].failure_kind == "invalid_result"
    for i in (0, 1, 7, 8):  # the neighbours of the dying worker finished with their results
        assert by_id[f"p{i:03d}"].result["y"] == _expected_y(points[i])
    assert "failed p004: WorkerDied" in result.summary()


def test_worker_stdout_goes_to_stderr(capfd):
    result = run_sweep(make_points(2, modes={0: "chatty", 1: "chatty"}), polynomial, jobs=2)
    out, err = capfd.readouterr()
    assert result.n_ok == 2
    assert "chatter from p000" in err and "chatter from p001" in err and "chatter" not in out


def test_all_ok_gives_exit_code_0():
    result = run_sweep(make_points(3), polynomial, jobs=2)
    assert result.exit_code == EXIT_OK and result.failures == []


def test_resume_reuses_valid_and_recomputes_damaged_and_stale(tmp_path, caplog):
    points = make_points(5)
    first = run_sweep(points, polynomial, jobs=2, store=prepare(tmp_path))
    assert ResultStore(tmp_path).record_ids() == [p["point_id"] for p in points]
    st = prepare(tmp_path, resume=True)
    st.path_for("p001").write_text(st.path_for("p001").read_text()[:30])  # truncated
    data = json.loads(st.path_for("p002").read_text())
    data["result"]["y"] = 1.0  # edited payload
    st.path_for("p002").write_text(json.dumps(data))
    changed = [dict(p) for p in points]
    changed[3]["c"] = 10.0  # stale: the inputs of p003 changed since its record was written
    again = run_sweep(changed, polynomial, jobs=2, store=st, resume=True)
    assert (again.n_reused, again.n_damaged, again.n_stale) == (2, 2, 1)
    assert again.records[:3] == first.records[:3] and again.records[4] == first.records[4]
    assert again.records[3].result["y"] == _expected_y(changed[3])
    assert [r.origin for r in again.records] == ["store", "computed", "computed", "computed", "store"]
    assert "damaged record, recomputing point p001" in caplog.text
    for p in changed:  # the store is whole again
        assert st.load(p["point_id"], inputs_hash(p)).state == "valid"


def test_failed_records_are_kept_on_resume_unless_retry_failed(tmp_path):
    points = make_points(3, modes={1: "nan"})
    run_sweep(points, polynomial, jobs=1, store=prepare(tmp_path))
    st = prepare(tmp_path, resume=True)
    assert run_sweep(points, polynomial, jobs=1, store=st, resume=True).n_reused == 3
    retried = run_sweep(points, polynomial, jobs=1, store=st, resume=True, retry_failed=True)
    assert retried.n_reused == 2 and retried.records[1].origin == "computed"


def test_a_point_that_raised_is_computed_again_on_resume(tmp_path):
    # an exception in evaluate is a programming error (the CWC's evaluate turns simulation failures into
    # results with a failed status), fixed before resuming: its record is not reused
    points = make_points(3, modes={1: "raise"})
    first = run_sweep(points, polynomial, jobs=1, store=prepare(tmp_path))
    assert first.records[1].failure_kind == "exception"
    again = run_sweep(points, polynomial, jobs=1, store=prepare(tmp_path, resume=True), resume=True)
    assert again.n_reused == 2 and again.records[1].origin == "computed"


def test_without_resume_the_store_is_rewritten(tmp_path):
    points = make_points(2)
    st = prepare(tmp_path)
    run_sweep(points, polynomial, jobs=1, store=st)
    assert run_sweep(points, polynomial, jobs=1, store=st).n_reused == 0


@pytest.mark.parametrize("points, match", [
    ([{"a": 1}], "point #0: key 'point_id' is missing"),
    ([{"point_id": "p"}, {"point_id": "p"}], "point_id 'p' repeats point #0"),
    ([{"point_id": "../p"}], "point_id"),
    ([{"point_id": "p", "x": math.nan}], r"point #0 \('p'\): \$\.x is nan"),
    ([("p", 1)], "point #0: a tuple, expected a dict"),
])
def test_bad_points_are_input_errors(points, match):
    with pytest.raises(SweepInputError, match=match):
        run_sweep(points, polynomial, jobs=1)


def test_bad_jobs_and_unpicklable_evaluate_are_input_errors():
    with pytest.raises(SweepInputError, match="jobs=0"):
        run_sweep(make_points(1), polynomial, jobs=0)
    with pytest.raises(SweepInputError, match="cannot be sent to worker processes"):
        run_sweep(make_points(1), lambda p: {}, jobs=1)
    with pytest.raises(SweepInputError, match="valid:"):
        run_sweep(make_points(1), polynomial, jobs=1, start_method="threads")


def test_keyboard_interrupt_in_process_raises_sweep_interrupted(tmp_path):
    calls = []

    class StopAfterTwo(Progress):
        def update(self, ok):
            calls.append(ok)
            if len(calls) == 2:
                raise KeyboardInterrupt

    st = prepare(tmp_path)
    with pytest.raises(SweepInterrupted, match="2 of 4 points finished.*resume with --resume"):
        run_sweep(make_points(4), polynomial, in_process=True, store=st, progress=StopAfterTwo(quiet=True))
    assert st.record_ids() == ["p000", "p001"]


# ---------------------------------------------------------------------------------- subprocess runs


def _driver(out, n, sleep_s, jobs, *extra):
    return subprocess.Popen(
        [sys.executable, "-m", "tests.assessment.sweep_driver", str(out), str(n), str(sleep_s),
         str(jobs), *extra], cwd=REPO, start_new_session=True, stdout=subprocess.PIPE,
        stderr=subprocess.PIPE, text=True)


def _wait_for_records(store, k, proc, timeout_s=30.0):
    t_end = time.monotonic() + timeout_s
    while len(store.record_ids()) < k:
        assert proc.poll() is None, f"driver ended early: {proc.communicate()}"
        assert time.monotonic() < t_end, "no progress in the driver"
        time.sleep(0.02)


def _group_members(pgid):
    """Pids of live (not zombie) processes in process group ``pgid``, read from /proc."""
    members = []
    for entry in os.listdir("/proc"):
        if entry.isdigit():
            try:
                stat = Path(f"/proc/{entry}/stat").read_text()
            except OSError:
                continue
            fields = stat.rsplit(")", 1)[1].split()  # after "(comm)": state, ppid, pgrp, ...
            if int(fields[2]) == pgid and fields[0] != "Z":
                members.append(int(entry))
    return members


def _wait_group_gone(pgid, timeout_s=10.0):
    t_end = time.monotonic() + timeout_s
    while _group_members(pgid) and time.monotonic() < t_end:
        time.sleep(0.05)
    return _group_members(pgid)


def _kill_group(proc):
    try:
        os.killpg(proc.pid, signal.SIGKILL)
    except ProcessLookupError:
        pass


@pytest.mark.skipif(not Path("/proc/self/stat").exists(), reason="needs /proc to watch the workers")
def test_sigkill_then_resume_gives_the_uninterrupted_results(tmp_path):
    n, sleep_s = 12, 0.15
    points = make_points(n, sleep_s)
    reference = run_sweep(make_points(n), polynomial, jobs=2)  # same floats, no sleeps
    st = ResultStore(tmp_path)
    proc = _driver(tmp_path, n, sleep_s, 2)
    try:
        _wait_for_records(st, 4, proc)
        os.kill(proc.pid, signal.SIGKILL)  # the run's main process only, mid-flight
        proc.wait(timeout=10)
        # its workers notice the dead parent and exit by themselves (watchdog polls every 0.5 s)
        assert _wait_group_gone(proc.pid) == []
    finally:
        _kill_group(proc)
        proc.communicate()
    ids = st.record_ids()
    assert 4 <= len(ids) < n
    for p in points:  # no partial record survived: each record file present verifies completely
        state = st.load(p["point_id"], inputs_hash(p)).state
        assert state == ("valid" if p["point_id"] in ids else "missing")
    (st.points_dir / ".p011.x1y2.tmp").write_text('{"format": "crosswind')  # a torn temp file
    resumed = run_sweep(points, polynomial, jobs=2, store=prepare(tmp_path, resume=True), resume=True)
    assert resumed.n_reused == len(ids) and resumed.n_damaged == 0
    assert [r.result for r in resumed.records] == [r.result for r in reference.records]
    assert records_csv(resumed) == records_csv(reference)
    assert st.temp_files() == []


@pytest.mark.skipif(not Path("/proc/self/stat").exists(), reason="needs /proc to watch the workers")
def test_ctrl_c_stops_cleanly_and_says_how_to_resume(tmp_path):
    proc = _driver(tmp_path, 40, 0.2, 2)
    try:
        _wait_for_records(ResultStore(tmp_path), 2, proc)
        os.killpg(proc.pid, signal.SIGINT)  # what a terminal sends on Ctrl-C: the whole group
        _, err = proc.communicate(timeout=20)
        assert _wait_group_gone(proc.pid) == []
    finally:
        _kill_group(proc)
    assert proc.returncode == EXIT_INTERRUPTED, err
    assert "resume with --resume" in err and "Traceback" not in err
    done = len(ResultStore(tmp_path).record_ids())
    assert 2 <= done < 40
    proc = _driver(tmp_path, 40, 0.0, 2)  # without --resume the folder is refused
    _, err = proc.communicate(timeout=30)
    assert proc.returncode == 2 and "--resume" in err


def test_exudyn_transients_are_bit_identical_for_any_jobs():
    # A real Exudyn transient per point (bench workload): worker processes (spawn) and the caller's
    # process must give the same doubles, compared by their hex text, not within a tolerance.
    pytest.importorskip("exudyn")
    from bench.sweep_workloads import exudyn_bodies

    points = [{"point_id": f"e{i}", "end_time_s": 0.5, "side_force": 1.0e3 * (i + 1)} for i in range(3)]
    runs = [run_sweep(points, exudyn_bodies, jobs=2),
            run_sweep(points, exudyn_bodies, jobs=1),
            run_sweep(points, exudyn_bodies, in_process=True)]
    assert all(r.n_ok == 3 for r in runs)
    hexes = [[(r.result["y_top_m"].hex(), r.result["z_top_m"].hex()) for r in run.records]
             for run in runs]
    assert hexes[0] == hexes[1] == hexes[2]
    assert len({h for h in hexes[0]}) == 3  # the side force changes the answer: not a constant


# ---------------------------------------------------------------------------------- point timeout


def test_point_timeout_fails_the_hanging_point_and_the_others_complete(tmp_path):
    points = make_points(6, sleep_s=0.05)
    points[2]["sleep_s"] = 120.0                      # hangs (for this test's purposes)
    t0 = time.monotonic()
    # fork: workers start in milliseconds, so the 2 s limit (counted from submission, start-up
    # included) is the hang's and not a slow interpreter start's
    res = run_sweep(points, polynomial, jobs=2, point_timeout_s=2.0, start_method="fork")
    wall = time.monotonic() - t0
    assert wall < 60.0                                # did not wait for the 120 s point
    rec = res.records[2]
    assert not rec.ok and rec.failure_kind == "timeout" and "2 s" in rec.reason
    assert rec.wall_time_s >= 2.0
    for point, r in zip(points, res.records, strict=True):
        if point["point_id"] != "p002":               # the innocent points, re-run if in flight
            assert r.ok and r.result["y"].hex() == _expected_y(point).hex()
    assert res.exit_code == EXIT_POINTS_FAILED


def test_point_timeout_applies_to_the_isolated_rerun_after_a_worker_death():
    points = make_points(2, sleep_s=0.0, modes={0: "exit"})
    points[1]["sleep_s"] = 120.0
    t0 = time.monotonic()
    res = run_sweep(points, polynomial, jobs=2, point_timeout_s=2.0, start_method="fork")
    assert [r.failure_kind for r in res.records] == ["worker_died", "timeout"]
    assert time.monotonic() - t0 < 60.0               # the hanging isolated worker was killed


def test_timed_out_points_are_recomputed_on_resume(tmp_path):
    flag = tmp_path / "hold"
    flag.write_text("")
    points = make_points(3, sleep_s=0.0, modes={1: "hang_while_flag", 2: "nan"})
    points[1]["flag"] = str(flag)
    store = prepare(tmp_path / "out")
    first = run_sweep(points, polynomial, jobs=2, store=store, point_timeout_s=1.5, start_method="fork")
    assert [r.status for r in first.records] == ["ok", "failed", "failed"]
    assert first.records[1].failure_kind == "timeout"
    flag.unlink()                                       # the cause of the hang is gone
    again = run_sweep(points, polynomial, jobs=2, store=store, resume=True, point_timeout_s=1.5,
                      start_method="fork")
    assert again.records[1].ok and again.records[1].result["y"] == _expected_y(points[1])
    assert again.records[2] == first.records[2]       # a non-finite result is kept (deterministic)
    assert again.n_reused == 2


@pytest.mark.parametrize("bad", [0, -1.0, math.inf, math.nan, "5", True])
def test_bad_point_timeouts_are_input_errors(bad):
    with pytest.raises(SweepInputError, match="point_timeout_s"):
        run_sweep(make_points(1), polynomial, jobs=1, point_timeout_s=bad)


def test_point_timeout_needs_worker_processes():
    with pytest.raises(SweepInputError, match="worker processes"):
        run_sweep(make_points(1), polynomial, in_process=True, point_timeout_s=5.0)


# ---------------------------------------------------------------------------------- executor seam


def test_an_explicit_local_executor_is_the_default_engine():
    from assessment.runs.executor import InProcess
    from assessment.runs.local_executor import LocalProcesses
    points = make_points(5, modes={1: "raise", 3: "exit"})
    default = run_sweep(points, polynomial, jobs=2)
    assert run_sweep(points, polynomial, executor=LocalProcesses(2)).records == default.records
    # in this process only the points that do not end their process
    assert run_sweep(points[:3], polynomial, executor=InProcess()).records == default.records[:3]


def test_an_executor_excludes_jobs_start_method_and_in_process():
    from assessment.runs.local_executor import LocalProcesses
    for extra in ({"jobs": 2}, {"in_process": True}, {"start_method": "spawn" if
                                                      DEFAULT_START_METHOD != "spawn" else "fork"}):
        with pytest.raises(SweepInputError, match="executor= replaces"):
            run_sweep(make_points(1), polynomial, executor=LocalProcesses(1), **extra)
    with pytest.raises(SweepInputError, match="jobs=0"):
        LocalProcesses(0)


@pytest.mark.skipif("forkserver" not in __import__("multiprocessing").get_all_start_methods(),
                    reason="no forkserver start method here")
def test_forkserver_workers_run_their_points():
    """Forkserver workers are children of multiprocessing's forkserver, not of the caller: their parent check
    (they exit when their parent dies) must watch the forkserver, or every worker exits at start."""
    points = make_points(3)
    res = run_sweep(points, polynomial, jobs=2, start_method="forkserver")
    assert [r.ok for r in res.records] == [True, True, True]


def test_a_point_that_cannot_write_is_an_environment_failure_and_recomputed_on_resume(tmp_path):
    from assessment.runs.store import ResultStore
    from assessment.runs.executor import ENVIRONMENT_KIND
    points = make_points(2, modes={1: "enospc"})
    store = ResultStore(tmp_path)
    first = run_sweep(points, polynomial, jobs=1, store=store, in_process=True)
    assert first.records[1].failure_kind == ENVIRONMENT_KIND and "No space left" in first.records[1].reason
    again = run_sweep(make_points(2), polynomial, jobs=1, store=store, resume=True, in_process=True)
    assert [r.ok for r in again.records] == [True, True]
