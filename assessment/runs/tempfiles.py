"""Temp files of an output folder: created with the permissions of any other output file, removed quietly.

Every file of a run is written to a temp file beside its final name and renamed over it, so a crash leaves
the old file or the whole new one: the records of the store (``assessment.runs.store``), the lock of the
folder (``assessment.runs.runlock``) and the output files (``assessment.io.outputs``). The temp files all end
in :data:`TMP_SUFFIX`, which is how the store recognises and cleans the left-overs of interrupted writes.
Only the standard library.
"""
from __future__ import annotations

import os
import tempfile
from pathlib import Path

TMP_SUFFIX = ".tmp"
"""How every temp file of an output folder ends."""


def file_mode() -> int:
    """Permission bits of a new file as ``open()`` would create it: 0o666 less the process umask."""
    try:   # Linux: read without changing it (os.umask sets it, for every thread, for a moment)
        line = next(x for x in Path("/proc/self/status").read_text().splitlines() if x.startswith("Umask:"))
        mask = int(line.split()[1], 8)
    except (OSError, StopIteration, ValueError, IndexError):
        mask = os.umask(0o022)
        os.umask(mask)
    return 0o666 & ~mask


def new_temp_file(folder: str | os.PathLike, prefix: str) -> tuple[int, str]:
    """A new temp file in ``folder`` (``<prefix><random>.tmp``) with the permissions of any other output
    file (:func:`tempfile.mkstemp` alone gives 0o600); returns (file descriptor, path)."""
    raw = os.fsencode(prefix)
    if len(raw) > 120:   # leaves room for the random part and the suffix within a 255-byte name
        prefix = os.fsdecode(raw[:120])
    fd, tmp = tempfile.mkstemp(dir=folder, prefix=prefix, suffix=TMP_SUFFIX)
    try:
        os.fchmod(fd, file_mode())
    except BaseException:
        os.close(fd)
        remove_quietly(Path(tmp))
        raise
    return fd, tmp


def remove_quietly(path: Path) -> None:
    """Delete the file ``path``; one that is already gone is no error."""
    try:
        path.unlink()
    except FileNotFoundError:
        pass
