"""Exit codes of the command line and of the sweep engine: the one place they are defined."""
from enum import IntEnum


class ExitCode(IntEnum):
    """Process exit codes of ``run_cwc.py`` (documented in the README)."""

    OK = 0
    """Every point has a valid critical wind speed (or the subcommand succeeded)."""
    INPUT = 2
    """Bad input: the message names the file, the key path or the option and what was expected."""
    POINTS_FAILED = 3
    """Some points have no valid critical wind speed (``status`` and ``reason`` in cwc.csv)."""
    INTERNAL = 4
    """An unexpected internal error (rerun with --debug for a traceback)."""
    ENVIRONMENT = 5
    """A file could not be written (disk full, quota, read-only or failing file system): the message names the
    file; the points finished before are stored, so ``--resume`` continues once the cause is gone."""
    INTERRUPTED = 130
    """Ctrl-C or SIGTERM (both 130, at any stage): finished points are stored; continue with --resume. The worker
    processes are ended first; a SIGKILL of the command ends them too (they die with their parent)."""
