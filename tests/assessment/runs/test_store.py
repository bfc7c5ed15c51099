"""Result store: canonical hashing, atomic writes, detection of damaged and stale records, guard."""
import hashlib
import json
import os
import re

import numpy as np
import pytest

from assessment.runs import runlock
from assessment.runs import store as store_mod
from assessment.runs.canonical import CanonicalJSONError, NonFiniteValueError, canonical_json, inputs_hash
from assessment.runs.errors import SweepInputError
from assessment.runs.runlock import LOCK_NAME, OutputFolderBusy, RunLock
from assessment.runs.store import OutputFolderNotEmpty, PointRecord, ResultStore, prepare


def _record(point_id="p001", y=0.1, inputs="a" * 64):
    return PointRecord(point_id=point_id, inputs_sha256=inputs, status="ok",
                       result={"y": y, "series": [1.0 / 3.0, 2.5]}, wall_time_s=0.25)


# ---------------------------------------------------------------------------------- canonical JSON


def test_canonical_json_matches_hand_written_text():
    # Independent reference: the canonical text written out by hand from the documented rules
    # (sorted keys, no whitespace, floats by repr, tuples as lists, numpy scalars as numbers).
    obj = {"b": (0.1, np.float64(2.5)), "a": np.int64(3), "c": {"z": None, "y": True}, "d": "é"}
    expected = '{"a":3,"b":[0.1,2.5],"c":{"y":true,"z":null},"d":"é"}'
    assert canonical_json(obj) == expected
    assert inputs_hash(obj) == hashlib.sha256(expected.encode("utf-8")).hexdigest()


def test_inputs_hash_ignores_key_order_but_sees_the_last_bit():
    a = {"point_id": "p", "x": 0.1, "y": [1, 2]}
    b = {"y": [1, 2], "x": 0.1, "point_id": "p"}
    assert inputs_hash(a) == inputs_hash(b)
    c = dict(a, x=np.nextafter(0.1, 1.0))  # one ulp away: repr differs, so must the hash
    assert inputs_hash(c) != inputs_hash(a)


def test_floats_round_trip_bit_for_bit():
    values = [0.1, 1.0 / 3.0, np.pi, 5e-324, 1.7976931348623157e308, -0.0]
    back = json.loads(canonical_json({"v": values}))["v"]
    assert [v.hex() for v in back] == [float(v).hex() for v in values]


@pytest.mark.parametrize("bad, path", [({"x": float("nan")}, "$.x"), ({"x": [1.0, float("inf")]}, "$.x[1]")])
def test_non_finite_values_are_rejected_with_their_path(bad, path):
    with pytest.raises(NonFiniteValueError, match="^" + re.escape(path) + " is "):
        canonical_json(bad)


def test_non_json_values_and_keys_are_rejected():
    with pytest.raises(CanonicalJSONError, match=r"\$\.f: a value of type set"):
        canonical_json({"f": {1, 2}})
    with pytest.raises(CanonicalJSONError, match="key 1 is a int; expected str"):
        canonical_json({1: 2})


# ---------------------------------------------------------------------------------- records


def test_write_then_load_round_trip(tmp_path):
    st = ResultStore(tmp_path)
    rec = _record()
    path = st.write(rec)
    assert path == tmp_path / "points" / "p001.json"
    got = st.load("p001", "a" * 64)
    assert got.state == "valid" and got.record == rec and got.record.origin == "store"
    assert got.record.wall_time_s == 0.25
    assert st.record_ids() == ["p001"] and st.temp_files() == []


def test_missing_record(tmp_path):
    assert ResultStore(tmp_path).load("p001", "a" * 64).state == "missing"


def test_truncated_record_is_damaged(tmp_path):
    st = ResultStore(tmp_path)
    path = st.write(_record())
    text = path.read_text()
    path.write_text(text[: len(text) // 2])
    got = st.load("p001", "a" * 64)
    assert got.state == "damaged" and "not valid JSON" in got.detail


def test_edited_payload_is_damaged(tmp_path):
    st = ResultStore(tmp_path)
    path = st.write(_record(y=0.1))
    data = json.loads(path.read_text())
    data["result"]["y"] = 0.2  # a plausible edit that still parses
    path.write_text(json.dumps(data))
    got = st.load("p001", "a" * 64)
    assert got.state == "damaged" and "checksum mismatch" in got.detail


def test_record_of_other_point_or_format_is_damaged(tmp_path):
    st = ResultStore(tmp_path)
    st.write(_record("p001"))
    os.replace(st.path_for("p001"), st.path_for("p002"))  # renamed by hand
    assert "record is for point 'p001'" in st.load("p002", "a" * 64).detail
    st.path_for("p003").write_text("[1, 2]")
    assert "expected a JSON object" in st.load("p003", "a" * 64).detail


def test_wrong_inputs_hash_is_stale(tmp_path):
    st = ResultStore(tmp_path)
    st.write(_record(inputs="a" * 64))
    got = st.load("p001", "b" * 64)
    assert got.state == "stale" and got.record is None


def test_failed_write_leaves_old_record_and_no_temp_file(tmp_path, monkeypatch):
    st = ResultStore(tmp_path)
    st.write(_record(y=0.1))

    def crash(*args, **kwargs):
        raise OSError("disk gone")

    monkeypatch.setattr(store_mod.os, "replace", crash)
    with pytest.raises(OSError, match="disk gone"):
        st.write(_record(y=0.2))
    monkeypatch.undo()
    assert st.load("p001", "a" * 64).record.result["y"] == 0.1
    assert st.temp_files() == []


def test_truncated_temp_file_is_ignored_and_cleaned(tmp_path):
    st = ResultStore(tmp_path)
    st.write(_record("p001"))
    text = st.path_for("p001").read_text()
    tmp = st.points_dir / ".p002.k3j2.tmp"  # what a crash between write and rename leaves
    tmp.write_text(text[:40])
    assert st.record_ids() == ["p001"]
    assert st.load("p002", "a" * 64).state == "missing"
    prepare(tmp_path, resume=True)
    assert not tmp.exists() and st.load("p001", "a" * 64).state == "valid"


@pytest.mark.parametrize("bad", ["", "../x", ".hidden", "a/b", "a b", "x" * 201, 7])
def test_unsafe_point_ids_are_rejected(tmp_path, bad):
    with pytest.raises(SweepInputError, match="point_id"):
        ResultStore(tmp_path).path_for(bad)


# ---------------------------------------------------------------------------------- guard


def test_prepare_creates_and_accepts_empty_folder(tmp_path):
    st = prepare(tmp_path / "new")
    assert st.folder.is_dir()
    prepare(tmp_path / "new")  # still empty: fine


def test_prepare_refuses_non_empty_folder(tmp_path):
    (tmp_path / "cwc.csv").write_text("x\n")
    with pytest.raises(OutputFolderNotEmpty, match="--resume.*--force"):
        prepare(tmp_path)
    assert issubclass(OutputFolderNotEmpty, SweepInputError)


def test_prepare_resume_keeps_and_force_clears_only_the_store(tmp_path):
    st = ResultStore(tmp_path)
    st.write(_record())
    (tmp_path / "notes.txt").write_text("keep me")
    assert prepare(tmp_path, resume=True).record_ids() == ["p001"]
    assert prepare(tmp_path, force=True).record_ids() == []
    assert (tmp_path / "notes.txt").read_text() == "keep me"


def test_prepare_rejects_resume_with_force_and_a_file(tmp_path):
    with pytest.raises(SweepInputError, match="exclude each other"):
        prepare(tmp_path, resume=True, force=True)
    (tmp_path / "f").write_text("")
    with pytest.raises(SweepInputError, match="is a file"):
        prepare(tmp_path / "f")


# ---------------------------------------------------------------------------------- run lock


def _write_lock(folder, **owner):
    (folder / LOCK_NAME).write_text(json.dumps(owner))


def _other_process():
    import subprocess
    import sys
    return subprocess.Popen([sys.executable, "-c", "import time; time.sleep(60)"])


def test_lock_of_a_live_run_refuses_before_anything_is_deleted(tmp_path):
    import socket
    st = ResultStore(tmp_path)
    st.write(_record())
    proc = _other_process()
    try:
        _write_lock(tmp_path, host=socket.gethostname(), pid=proc.pid,
                    process_start=runlock._process_start(proc.pid), started="then")
        for kw in ({"force": True}, {"resume": True}):
            with pytest.raises(OutputFolderBusy, match=f"in use by another run .*pid {proc.pid}.*{LOCK_NAME}"):
                prepare(tmp_path, **kw)
        assert st.record_ids() == ["p001"]          # --force deleted nothing
        assert issubclass(OutputFolderBusy, SweepInputError)
    finally:
        proc.kill()
        proc.wait()
    # the owner is gone: the lock is stale and taken over
    st2 = prepare(tmp_path, resume=True)
    assert json.loads((tmp_path / LOCK_NAME).read_text())["pid"] == os.getpid()
    st2.release()
    assert not (tmp_path / LOCK_NAME).exists()


def test_reused_pid_unreadable_lock_and_other_host(tmp_path):
    import socket
    host = socket.gethostname()
    proc = _other_process()
    try:   # a live pid whose start time differs from the recorded one: a reused pid, stale
        _write_lock(tmp_path, host=host, pid=proc.pid, process_start="1", started="then")
        if runlock._process_start(proc.pid) is not None:
            prepare(tmp_path).release()
    finally:
        proc.kill()
        proc.wait()
    (tmp_path / LOCK_NAME).write_text("{not json")
    prepare(tmp_path).release()                       # damaged lock: stale
    _write_lock(tmp_path, host=host + "-elsewhere", pid=1, process_start=None, started="then")
    with pytest.raises(OutputFolderBusy, match="elsewhere"):
        prepare(tmp_path)                             # cannot be checked: counts as live


def test_lock_is_reentrant_in_one_process_and_a_forked_child_keeps_it(tmp_path):
    st = prepare(tmp_path / "o")
    assert prepare(tmp_path / "o").lock.owner == st.lock.owner
    pid = os.fork()
    if pid == 0:                                        # child: must not remove its parent's lock
        st.release()
        os._exit(0)
    os.waitpid(pid, 0)
    assert (tmp_path / "o" / LOCK_NAME).exists()
    st.release()
    st.release()                                        # idempotent
    assert not (tmp_path / "o" / LOCK_NAME).exists()


def test_failed_prepare_gives_the_lock_back(tmp_path):
    (tmp_path / "cwc.csv").write_text("x")
    with pytest.raises(OutputFolderNotEmpty):
        prepare(tmp_path)
    assert not (tmp_path / LOCK_NAME).exists()
    assert RunLock.acquire(tmp_path).owner["pid"] == os.getpid()


def test_lock_file_is_created_whole_and_leaves_no_temp_file(tmp_path):
    owner = {"host": "h", "pid": os.getpid(), "process_start": None, "started": "now"}
    assert RunLock._create(tmp_path / LOCK_NAME, owner)
    assert json.loads((tmp_path / LOCK_NAME).read_text()) == owner
    assert not RunLock._create(tmp_path / LOCK_NAME, dict(owner, pid=1))   # exists: not replaced
    assert json.loads((tmp_path / LOCK_NAME).read_text()) == owner
    assert sorted(p.name for p in tmp_path.iterdir()) == [LOCK_NAME]
