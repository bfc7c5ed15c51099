#!/usr/bin/env python3
"""Characteristic wind curve (CWC) of a railway vehicle under crosswind, EN 14067-6 style.

Usage (defaults: the shipped vehicle and scenario, output in results/):

    python run_cwc.py [--vehicle FILE] [--scenario FILE] [--model five_mass] [--wind steady] [--out DIR] ...
    python run_cwc.py contact-geometry --help
    python run_cwc.py copy-inputs DIR
    python run_cwc.py report RESULTS_DIR [--out FILE.html]
    python run_cwc.py compare DIR1 DIR2 [...] [--out FILE.html]
    python run_cwc.py risk RESULTS_DIR --climate FILE [--aq 0] [--out DIR]
    python run_cwc.py worst-angle [--model quasi_static] [--angles-deg 30:150] --out DIR
    python run_cwc.py sensitivity --param KEY.PATH[,KEY.PATH...] [--rel-step 0.05] --out DIR
    python run_cwc.py optimise --param KEY.PATH=LO:HI [--param ...] --out DIR

Exit codes (assessment/settings/exit_codes.py): 0 success; 2 input error (the message names the file, the key
path or the option and what was expected; also an output folder that the run could not write, that is
in use, or not empty without --resume/--force); 3 some points have no valid critical wind speed (see
their status and reason in cwc.csv); 4 internal error (rerun with --debug for a traceback); 130
interrupted (Ctrl-C or SIGTERM, at any stage): finished points are stored, continue with --resume.

This file only assembles and dispatches: each command declares its options beside what it runs
(``assessment.commands``, one module per command); the library they call is the one an interactive
session calls the same way (docs/examples/compute_cwc.py).
"""
import os

# One BLAS thread per process: the sweep runs one process per core, and numpy's default thread pool in
# each of them only competes for the same cores (slower, identical results: docs/benchmarks.md). Set before
# numpy is imported.
for _name in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_name, "1")

import difflib
import logging
import signal
import sys
import traceback

from assessment.runs import checkpoints
from assessment.commands import MAIN, SUBCOMMANDS
from assessment.commands.options import CommandState, print_error, prog as program_name
from assessment.settings.exit_codes import ExitCode



def main(argv=None):
    """Command-line entry point; returns the exit code.

    An interrupt (Ctrl-C, SIGTERM) at any stage, also while the options are parsed, the inputs
    loaded, the modules loaded or the outputs written, ends with one line naming the stage and exit
    code 130, never a traceback (``--debug`` adds one).
    """
    state = CommandState(prog=program_name())
    checkpoints.reset()
    previous = signal.signal(signal.SIGTERM, _terminate)  # batch systems stop jobs with SIGTERM
    try:
        return _dispatch(argv, state)
    except KeyboardInterrupt:
        if state.debug:
            traceback.print_exc()
        if state.out is None:
            after = "nothing was computed"
        elif checkpoints.current() == "done":
            after = f"the outputs in {str(state.out)!r} are complete"
        else:
            after = (f"the points finished so far are stored in {str(state.out)!r} (its run.json says "
                     "complete: false): continue with --resume")
        print(f"{state.prog}: interrupted while {checkpoints.doing()}; {after}", file=sys.stderr)
        return ExitCode.INTERRUPTED
    finally:
        signal.signal(signal.SIGTERM, previous)


def _dispatch(argv, state):
    argv = list(sys.argv[1:] if argv is None else argv)
    name = argv[0] if argv and argv[0] in SUBCOMMANDS else None
    if argv and name is None and not argv[0].startswith("-"):     # the main command takes no positional argument
        close = difflib.get_close_matches(argv[0], SUBCOMMANDS, n=1)
        hint = f" (did you mean {close[0]!r}?)" if close else ""
        print(f"{program_name()}: unknown subcommand {argv[0]!r}{hint}; the subcommands are "
              f"{', '.join(SUBCOMMANDS)}; the main command takes options only ({program_name()} --help)",
              file=sys.stderr)
        return ExitCode.INPUT
    state.prog = program_name() + (f" {name}" if name else "")
    command = SUBCOMMANDS.get(name, MAIN)
    prepare_argv = getattr(command, "prepare_argv", list)
    try:
        parser = command.parser(tuple(SUBCOMMANDS)) if command is MAIN else command.parser()
        args = parser.parse_args(prepare_argv(argv[1:] if name else argv))
    except SystemExit as stop:
        return int(stop.code or 0)
    debug = state.debug = getattr(args, "debug", False)
    quiet = getattr(args, "quiet", False)
    logging.basicConfig(level=logging.DEBUG if debug else logging.ERROR if quiet else logging.WARNING,
                        format="%(levelname)s %(name)s: %(message)s")
    os.environ.setdefault("EXUDYN_SUPPRESS_UI_WINDOW_OPEN", "1")
    os.environ.setdefault("MPLBACKEND", "Agg")
    from assessment.runs.cwc import PointsEnvironmentError, PointsInternalError, select_exudyn_module
    from assessment.runs.errors import SweepInputError
    from assessment.runs.sweep import SweepInterrupted
    from wind.records import InputError
    if command is MAIN:
        select_exudyn_module(fast=not debug)   # production runs: Exudyn's module without range checks
    prog = state.prog
    try:
        return int(command.run(args, state))
    except (InputError, SweepInputError) as err:
        print_error(f"{prog}: input error: {err}")
        if debug:
            raise
        return ExitCode.INPUT
    except SweepInterrupted as stop:
        print_error(f"{prog}: {stop}")     # the message starts with "interrupted: "
        return ExitCode.INTERRUPTED
    except BrokenPipeError:        # the reader of our output went away (e.g. `| head`): not an error of ours
        sys.stdout = open(os.devnull, "w")   # replaces the closed stream for the interpreter's exit
        return ExitCode.OK
    except PointsEnvironmentError as err:      # a worker could not write (its time-history files)
        print_error(f"{prog}: {err}; the other points are stored in {str(state.out)!r}: continue with --resume "
                    "once the cause is gone")
        return ExitCode.ENVIRONMENT
    except OSError as err:
        from assessment.settings.exit_codes import ENVIRONMENT_ERRNOS
        if err.errno not in ENVIRONMENT_ERRNOS:
            return _internal_error(prog, err, debug)
        where = f" {str(err.filename)!r}" if err.filename else ""
        stored = (f"; the points finished so far are stored in {str(state.out)!r}: continue with --resume once "
                  "the cause is gone" if state.out is not None else "")
        print_error(f"{prog}: cannot write{where}: {err.strerror or err}{stored}")
        if debug:
            traceback.print_exc()
        return ExitCode.ENVIRONMENT
    except PointsInternalError as err:
        print_error(f"{prog}: internal error: {err} (rerun with --debug for a traceback)")
        if debug:
            print(err.records[0].traceback or "", file=sys.stderr)
        return ExitCode.INTERNAL
    except Exception as err:  # the last line of defence: one line, no traceback
        return _internal_error(prog, err, debug)


def _internal_error(prog: str, err: Exception, debug: bool) -> int:
    if debug:
        raise err
    print_error(f"{prog}: internal error: {type(err).__name__}: {str(err)[:500]} (rerun with --debug for a "
                "traceback)")
    return ExitCode.INTERNAL


_MAIN_PID = os.getpid()


def _terminate(signum, frame):
    """SIGTERM takes the Ctrl-C path: stop the workers, keep the finished points, say how to resume.

    Forked workers inherit this handler; in them SIGTERM keeps its default meaning (the engine stops
    its workers with it)."""
    if os.getpid() != _MAIN_PID:
        signal.signal(signal.SIGTERM, signal.SIG_DFL)
        os.kill(os.getpid(), signal.SIGTERM)
        return
    raise KeyboardInterrupt


def cli():
    """Console-script entry point."""
    raise SystemExit(main())


if __name__ == "__main__":
    cli()
