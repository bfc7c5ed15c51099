"""The run lock of an output folder (``<out>/.run.lock``): one run at a time writes into a folder.

:func:`assessment.runs.store.prepare` takes the lock before it looks at or deletes anything in the folder, and
the run gives it back when it ends. The lock file names its owner (host, pid, the process's start time, the
time the run began), so a lock whose process is gone, or whose pid now belongs to another process (its start
time, read from Linux's ``/proc``, differs), is stale and taken over: a ``--resume`` after a SIGKILL just
works. The helpers that tell whether a process is still the one that took the lock live here with it.
Only the standard library.
"""
from __future__ import annotations

import json
import logging
import os
import socket
import time
from pathlib import Path

from assessment.runs.errors import SweepInputError
from assessment.runs.tempfiles import TMP_SUFFIX, remove_quietly

log = logging.getLogger("assessment.runs.store")   # the name the CLI's log lines have always shown

LOCK_NAME = ".run.lock"


class OutputFolderBusy(SweepInputError):
    """Another live run holds the lock of the output folder (exit code 2)."""


def _process_start(pid: int) -> str | None:
    """Start time of a process in clock ticks since boot (Linux /proc), None where unknown."""
    try:
        stat = Path(f"/proc/{pid}/stat").read_text()
    except OSError:
        return None
    fields = stat[stat.rfind(")") + 2:].split()     # after "pid (comm) "
    return fields[19] if len(fields) > 19 else None  # field 22 of stat: starttime


def _alive(pid: int, start: str | None) -> bool:
    """Is process pid running and (where the start time is known) the same process as recorded?"""
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:  # exists, owned by someone else
        pass
    now = _process_start(pid)
    return start is None or now is None or now == start


def _same_process(a: dict, b: dict) -> bool:
    """Do two lock owners name the same process (host, pid and start time)?"""
    return all(a.get(k) == b.get(k) for k in ("host", "pid", "process_start"))


class RunLock:
    """Exclusive lock of an output folder: the file ``<folder>/.run.lock``, created atomically.

    It holds the owner's host, pid, process start time and the time the run began. A lock whose
    owner is gone (same host, pid not running, or running but started at another time: a reused
    pid) is stale and taken over with a warning, so a run killed with SIGKILL does not block its
    ``--resume``. A lock of another host cannot be checked and counts as live; the error says which
    file to delete when that run is known to be gone. The lock is re-entrant within one process
    (an interactive session may prepare a folder twice); it guards against other processes.
    Left open: two runs that start at the same moment on a folder with a *stale* lock may both
    remove it; the lock file itself is never seen half written.
    """

    def __init__(self, path: Path, owner: dict):
        self.path = path
        self.owner = owner

    @classmethod
    def acquire(cls, folder: str | os.PathLike) -> "RunLock":
        """Take the lock of ``folder`` (which must exist).

        Raises
        ------
        OutputFolderBusy
            A live run holds it; the message names that run and the lock file.
        """
        path = Path(folder) / LOCK_NAME
        pid = os.getpid()
        owner = {"host": socket.gethostname(), "pid": pid, "process_start": _process_start(pid),
                 "started": time.strftime("%Y-%m-%dT%H:%M:%S%z")}
        for _ in range(3):
            if cls._create(path, owner):
                return cls(path, owner)
            other = cls._read(path)
            if other is not None and _same_process(other, owner):
                return cls(path, other)  # held by this process already (re-entrant)
            if other is not None and cls._live(other):
                raise OutputFolderBusy(
                    f"output folder {str(Path(folder))!r} is in use by another run (host "
                    f"{other.get('host')}, pid {other.get('pid')}, started {other.get('started')}); "
                    f"wait for it to finish or choose another --out (if that run is gone, "
                    f"delete {str(path)!r})")
            log.warning("taking over the stale run lock %s (%s)", path,
                        "unreadable" if other is None else f"pid {other.get('pid')} is gone")
            remove_quietly(path)
        raise OutputFolderBusy(f"could not take the run lock {str(path)!r}: another run keeps creating it")

    @staticmethod
    def _create(path: Path, owner: dict) -> bool:
        """Create the lock file with its content in one step (False if it exists).

        The owner is written to a private temp file that is then hard-linked to the lock name, so
        no other process can ever read a lock file that is empty or half written (and take it for
        stale). Where hard links are not available, exclusive creation plus write is used.
        """
        tmp = path.with_name(f"{LOCK_NAME}.{owner['pid']}{TMP_SUFFIX}")
        tmp.write_text(json.dumps(owner))
        try:
            os.link(tmp, path)
            return True
        except FileExistsError:
            return False
        except OSError:  # no hard links on this file system
            try:
                fd = os.open(path, os.O_CREAT | os.O_EXCL | os.O_WRONLY, 0o644)
            except FileExistsError:
                return False
            with os.fdopen(fd, "w") as fh:
                json.dump(owner, fh)
            return True
        finally:
            remove_quietly(tmp)

    @staticmethod
    def _read(path: Path) -> dict | None:
        try:
            data = json.loads(path.read_text())
        except (OSError, ValueError):
            return None
        return data if isinstance(data, dict) and isinstance(data.get("pid"), int) else None

    @staticmethod
    def _live(owner: dict) -> bool:
        if owner.get("host") != socket.gethostname():
            return True
        return _alive(owner["pid"], owner.get("process_start"))

    def release(self) -> None:
        """Remove the lock file if it is still this process's (idempotent; a forked worker never
        removes its parent's lock)."""
        if os.getpid() != self.owner["pid"]:
            return
        current = self._read(self.path)
        if current is not None and _same_process(current, self.owner):
            remove_quietly(self.path)
