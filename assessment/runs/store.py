"""Result store of a sweep: one atomically written, self-checking JSON record per finished point.

Layout of an output folder ``<out>``::

    <out>/points/<point_id>.json     one record per finished point (ok or failed)
    <out>/points/.<point_id>.*.tmp   transient temp files of a write in progress (ignored, cleaned)
    <out>/.run.lock                  present while a run writes into <out> (assessment.runs.runlock)

A record is written to a temp file in the same folder, flushed, fsync'ed and renamed over the final
name with :func:`os.replace` (atomic on POSIX file systems); a crash at any moment leaves either the
old state or the complete new record, never a partial one.

Each record carries

* ``inputs_sha256``: sha256 of the canonical JSON (:func:`assessment.runs.canonical.canonical_json`) of the
  point's inputs, so a record computed from other inputs is *stale* and recomputed;
* ``record_sha256``: sha256 of the canonical JSON of the record without this key, so a truncated or
  edited record is *damaged*, reported and recomputed, never trusted.

This module holds the record (:class:`PointRecord`), what reading one found (:class:`LoadOutcome`), the
store (:class:`ResultStore`) and :func:`prepare`, which guards an output folder and opens its store. What
they stand on has a module each: the canonical JSON and its hashes (``canonical``), the folder's lock
(``runlock``), the temp files (``tempfiles``). Only pure Python (json, os): no numpy, no Exudyn.
"""
from __future__ import annotations

import json
import logging
import os
import re
import shutil
import stat
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable, Mapping

from assessment.runs.canonical import CanonicalJSONError, canonical_json, sha256_hex
from assessment.runs.errors import SweepInputError
from assessment.runs.runlock import LOCK_NAME, RunLock
from assessment.runs.tempfiles import TMP_SUFFIX, new_temp_file, remove_quietly

log = logging.getLogger(__name__)

RECORD_FORMAT = "crosswind-cwc/point-record"
RECORD_FORMAT_VERSION = 1
POINTS_DIR = "points"
_POINT_ID_RE = re.compile(r"^[A-Za-z0-9][A-Za-z0-9._-]{0,199}$")
STATUS_OK = "ok"
STATUS_FAILED = "failed"
MAX_RECORD_BYTES = 16 * 1024 * 1024
"""A record file larger than this is damaged (records are a few kB; a traceback is cut to 2000 characters)."""


class OutputFolderNotEmpty(SweepInputError):
    """The output folder holds files and neither ``resume`` nor ``force`` was given (exit code 2)."""


def check_point_id(point_id: Any) -> str:
    """Return ``point_id`` if it is a safe file name stem, else raise :class:`SweepInputError`."""
    if not isinstance(point_id, str) or not _POINT_ID_RE.match(point_id):
        raise SweepInputError(
            f"point_id {point_id!r}: expected a str of 1-200 characters from A-Z a-z 0-9 . _ - "
            "starting with a letter or digit")
    return point_id


# --------------------------------------------------------------------------------------------------
# records


@dataclass(frozen=True)
class PointRecord:
    """Outcome of one point.

    Equality compares what a result file is made of (id, inputs hash, status, result, reason); the
    diagnostics (traceback text, wall time, where the record came from) do not take part, so records
    of runs with different ``jobs`` compare equal.

    Attributes
    ----------
    point_id : str
        Stable id of the point. [-]
    inputs_sha256 : str
        :func:`assessment.runs.canonical.inputs_hash` of the point. [-]
    status : str
        ``"ok"`` or ``"failed"``. [-]
    result : dict or None
        Plain-JSON result of ``evaluate`` (None when failed). [-]
    reason : str or None
        ``"<ExceptionType>: <message>"`` when failed. [-]
    failure_kind : str or None
        ``"exception"``, ``"non_finite"``, ``"invalid_result"`` or ``"worker_died"``. [-]
    traceback : str or None
        Formatted traceback of the failure, for ``--debug``. [-]
    wall_time_s : float or None
        Wall time of the evaluation. [s]
    origin : str
        ``"computed"`` (this run) or ``"store"`` (reused on resume). [-]
    """

    point_id: str
    inputs_sha256: str
    status: str
    result: dict | None = None
    reason: str | None = None
    failure_kind: str | None = None
    traceback: str | None = field(default=None, compare=False)
    wall_time_s: float | None = field(default=None, compare=False)
    origin: str = field(default="computed", compare=False)

    @property
    def ok(self) -> bool:
        """True when the point finished with a result."""
        return self.status == STATUS_OK

    def body(self) -> dict:
        """Record content as stored (without the self checksum)."""
        return {
            "format": RECORD_FORMAT, "format_version": RECORD_FORMAT_VERSION,
            "point_id": self.point_id, "inputs_sha256": self.inputs_sha256, "status": self.status,
            "result": self.result, "reason": self.reason, "failure_kind": self.failure_kind,
            "traceback": self.traceback, "wall_time_s": self.wall_time_s,
        }

    @classmethod
    def from_body(cls, body: Mapping[str, Any]) -> "PointRecord":
        """Rebuild a record read from the store (``origin="store"``)."""
        return cls(point_id=body["point_id"], inputs_sha256=body["inputs_sha256"],
                   status=body["status"], result=body["result"], reason=body["reason"],
                   failure_kind=body["failure_kind"], traceback=body["traceback"],
                   wall_time_s=body["wall_time_s"], origin="store")


@dataclass(frozen=True)
class LoadOutcome:
    """What :meth:`ResultStore.load` found for a point.

    Attributes
    ----------
    state : str
        ``"valid"``, ``"missing"``, ``"damaged"`` or ``"stale"``. [-]
    record : PointRecord or None
        The record when ``state == "valid"``. [-]
    detail : str
        Why a record was not trusted (empty when valid or missing). [-]
    """

    state: str
    record: PointRecord | None = None
    detail: str = ""


_BODY_KEYS = frozenset(PointRecord("x", "", STATUS_OK).body())


def _verify_body(data: Any, point_id: str) -> str:
    """Return '' when ``data`` is an intact record for ``point_id``, else why it is damaged."""
    if not isinstance(data, dict):
        return f"content is a {type(data).__name__}, expected a JSON object"
    claimed = data.get("record_sha256")
    body = {k: v for k, v in data.items() if k != "record_sha256"}
    if set(body) != _BODY_KEYS:
        return f"keys {sorted(body)} differ from the record format {sorted(_BODY_KEYS)}"
    try:
        actual = sha256_hex(canonical_json(body))
    except CanonicalJSONError as exc:
        return f"content is not canonical JSON data ({exc})"
    if claimed != actual:
        return f"checksum mismatch (stored {claimed!r}, content gives {actual!r})"
    if body["format"] != RECORD_FORMAT or body["format_version"] != RECORD_FORMAT_VERSION:
        return f"format {body['format']!r} version {body['format_version']!r} is not supported"
    if body["point_id"] != point_id:
        return f"record is for point {body['point_id']!r}"
    if body["status"] not in (STATUS_OK, STATUS_FAILED):
        return f"status {body['status']!r} is not 'ok' or 'failed'"
    for key, types in _BODY_TYPES.items():
        if not isinstance(body[key], types) or isinstance(body[key], bool) and bool not in types:
            return f"{key} is a {type(body[key]).__name__}, not of the record format"
    if (body["status"] == STATUS_OK) != isinstance(body["result"], dict):
        return "an ok record needs a result, a failed one none"
    return ""


_BODY_TYPES = {"inputs_sha256": (str,), "result": (dict, type(None)), "reason": (str, type(None)),
               "failure_kind": (str, type(None)), "traceback": (str, type(None)),
               "wall_time_s": (int, float, type(None))}


# --------------------------------------------------------------------------------------------------
# the store


class ResultStore:
    """Per-point result records under ``<folder>/points/``.

    Parameters
    ----------
    folder : str or os.PathLike
        Output folder of the run; the records live in its ``points`` sub-folder. [-]

    Notes
    -----
    Only the sweep's parent process writes; workers return their results to it. Two runs cannot
    write into one folder at the same time: :func:`prepare` takes the folder's :class:`RunLock`
    (held in ``lock``; :meth:`release` gives it back).
    """

    def __init__(self, folder: str | os.PathLike):
        self.folder = Path(folder)
        self.points_dir = self.folder / POINTS_DIR
        self.lock: RunLock | None = None

    def release(self) -> None:
        """Give back the folder's run lock (idempotent)."""
        if self.lock is not None:
            self.lock.release()
            self.lock = None

    def __repr__(self) -> str:
        return f"ResultStore({str(self.folder)!r})"

    def path_for(self, point_id: str) -> Path:
        """Path of the record of ``point_id``."""
        return self.points_dir / f"{check_point_id(point_id)}.json"

    def write(self, record: PointRecord) -> Path:
        """Write ``record`` atomically (temp file in the same folder, flush, fsync, os.replace)."""
        body = record.body()
        data = dict(body, record_sha256=sha256_hex(canonical_json(body)))
        text = json.dumps(data, sort_keys=True, indent=1, ensure_ascii=False, allow_nan=False) + "\n"
        final = self.path_for(record.point_id)
        self.points_dir.mkdir(parents=True, exist_ok=True)
        fd, tmp = new_temp_file(self.points_dir, f".{record.point_id}.")
        try:
            with os.fdopen(fd, "w", encoding="utf-8") as fh:
                fh.write(text)
                fh.flush()
                os.fsync(fh.fileno())
            os.replace(tmp, final)
        except OSError as err:      # e.g. a full disk: the caller names the file
            remove_quietly(Path(tmp))
            if err.errno is None:
                raise
            raise type(err)(err.errno, err.strerror, str(final)) from err    # the record, not its temp file
        except BaseException:
            remove_quietly(Path(tmp))
            raise
        # No fsync of the folder: if a power loss undoes the rename, the record is just missing
        # and recomputed on resume; the file's own fsync before the rename is what guarantees
        # that a record under its final name is complete. Saves one disk flush per point.
        return final

    def load(self, point_id: str, expected_inputs_sha256: str) -> LoadOutcome:
        """Read and verify the record of ``point_id`` against the current inputs hash."""
        path = self.path_for(point_id)
        try:
            info = path.lstat()
        except FileNotFoundError:
            return LoadOutcome("missing")
        except OSError as exc:
            return LoadOutcome("damaged", detail=f"{path}: unreadable ({type(exc).__name__}: {exc})")
        if not stat.S_ISREG(info.st_mode):   # never opened: a FIFO would block, a folder cannot be read
            return LoadOutcome("damaged", detail=f"{path}: not a regular file")
        if info.st_size > MAX_RECORD_BYTES:
            return LoadOutcome("damaged", detail=f"{path}: {info.st_size} bytes, larger than any record")
        try:
            with open(path, "rb") as fh:
                text = fh.read(MAX_RECORD_BYTES + 1).decode("utf-8")
        except (OSError, UnicodeDecodeError) as exc:
            return LoadOutcome("damaged", detail=f"{path}: unreadable ({type(exc).__name__}: {exc})")
        try:
            data = json.loads(text)
        except (ValueError, RecursionError, MemoryError) as exc:   # JSONDecodeError, int digits, nesting
            return LoadOutcome("damaged", detail=f"{path}: not valid JSON (truncated?): "
                               f"{type(exc).__name__}: {str(exc)[:200]}")
        problem = _verify_body(data, point_id)
        if problem:
            return LoadOutcome("damaged", detail=f"{path}: {problem}")
        if data["inputs_sha256"] != expected_inputs_sha256:
            return LoadOutcome("stale", detail=f"{path}: computed from other inputs "
                               f"(stored hash {data['inputs_sha256'][:12]}..., "
                               f"current {expected_inputs_sha256[:12]}...)")
        return LoadOutcome("valid", record=PointRecord.from_body(data))

    def record_ids(self) -> list[str]:
        """Sorted point ids that have a final record file (temp files are not listed)."""
        if not self.points_dir.is_dir():
            return []
        return sorted(p.stem for p in self.points_dir.glob("*.json") if not p.name.startswith("."))

    def temp_files(self) -> list[Path]:
        """Left-over temp files of interrupted writes."""
        if not self.points_dir.is_dir():
            return []
        return sorted(self.points_dir.glob(f".*{TMP_SUFFIX}"))

    def remove_temp_files(self) -> int:
        """Delete left-over temp files (files only: a folder of such a name is left); return how many."""
        found = [p for p in self.temp_files() if not p.is_dir() or p.is_symlink()]
        for path in found:
            remove_quietly(path)
        if found:
            log.info("removed %d left-over temp file(s) of interrupted writes in %s",
                     len(found), self.points_dir)
        return len(found)

    def clear(self) -> None:
        """Delete the ``points`` folder with all records and temp files (nothing else)."""
        if self.points_dir.exists():
            shutil.rmtree(self.points_dir)
            log.info("cleared the result store %s", self.points_dir)


def prepare(folder: str | os.PathLike, resume: bool = False, force: bool = False,
            on_locked: Callable[[], None] | None = None) -> ResultStore:
    """Open the result store of an output folder, guarding against overwriting a previous run.

    Parameters
    ----------
    folder : str or os.PathLike
        Output folder; created if absent. [-]
    resume : bool
        Keep the valid records so that only missing (or damaged, stale) points are computed. [-]
    force : bool
        Delete the store's records (only ``<folder>/points``; other files are left for the caller
        to overwrite) and start again. [-]
    on_locked : callable, optional
        Called once the lock is held and the folder may be used, before any record is deleted: the
        caller marks its own outputs as unfinished there (``assessment.io.outputs.begin_outputs``), so that
        no moment exists at which an earlier run's complete-looking files sit beside a cleared store.

    Returns
    -------
    ResultStore
        The store, with left-over temp files removed, holding the folder's :class:`RunLock`
        (call :meth:`ResultStore.release` when the run ends).

    Raises
    ------
    OutputFolderBusy
        Another live run holds the folder's lock (checked before anything is deleted).
    OutputFolderNotEmpty
        ``folder`` is not empty and neither ``resume`` nor ``force`` is set.
    SweepInputError
        ``resume`` and ``force`` are both set, or ``folder`` is a file.
    """
    path = Path(folder)
    if resume and force:
        raise SweepInputError("--resume and --force exclude each other: resume keeps the stored "
                              "results, force deletes them")
    if path.exists() and not path.is_dir():
        raise SweepInputError(f"output folder {str(path)!r} is a file; expected a folder")
    existed = path.is_dir()
    path.mkdir(parents=True, exist_ok=True)
    lock = RunLock.acquire(path)
    try:
        entries = sorted(p.name for p in path.iterdir() if not p.name.startswith(LOCK_NAME))  # lock, its temp
        if entries and not (resume or force):
            shown = ", ".join(entries[:5]) + (", ..." if len(entries) > 5 else "")
            raise OutputFolderNotEmpty(
                f"output folder {str(path)!r} is not empty ({len(entries)} entries: {shown}); "
                "pass --resume to continue the run stored there, or --force to delete its stored "
                "results and start again")
        store = ResultStore(path)
        store.lock = lock
        if on_locked is not None:
            on_locked()
        if force:
            store.clear()
        store.remove_temp_files()
    except BaseException:
        lock.release()
        if not existed:
            _remove_empty_dir(path)
        raise
    return store


def _remove_empty_dir(path: Path) -> None:
    try:
        path.rmdir()
    except OSError:
        pass
