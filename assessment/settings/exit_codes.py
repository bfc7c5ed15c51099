"""Exit codes of the command line and of the sweep engine: the one place they are defined."""
import errno
from enum import IntEnum

ENVIRONMENT_ERRNOS = frozenset({errno.ENOSPC, errno.EDQUOT, errno.EROFS, errno.EIO})
"""Write errors of the machine, not of the inputs or the tool (exit code 5, naming the file): disk full, quota,
read-only or failing file system. A permission error stays an input error of the output folder (checked before
the run) or an internal error."""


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
