"""Shared pieces of the hostile-input tests: the command line run in-process, the verdict on its outcome.

Every hostile case is judged the same way (:func:`judge`): it must end with exit code 2, a message that
names the file, key path or option (``names``) and what was expected (``expect``), no traceback, and an
output folder that holds nothing that looks like a result (no ``cwc.csv`` or ``run.json`` saying
``complete: true``; no temp file). Other outcomes get a name ("internal error (exit 4)", "traceback",
"accepted (exit 0)", ...), so that a run of the same cases against an older version of the tool can
count them: with ``HOSTILE_REPORT=<file>`` in the environment, every judged case appends one JSON line
(class, case, outcome) to that file.
"""
from __future__ import annotations

import contextlib
import io
import json
import os
import traceback
from pathlib import Path

import run_cwc
from assessment.settings.resources import data_file

VEHICLE = data_file("vehicles", "ice3_intermediate.yaml")
SCENARIO = data_file("scenarios", "default.yaml")
AERO = data_file("aero", "illustrative_coach.yaml")
REFERENCE = data_file("reference_curves", "illustrative_aq0.yaml")
FAST = ["--speeds-kmh", "300", "--aq", "0.5", "--no-plot", "--quiet"]
"""Options of a quick run: the static steady path, one point, no figure (a later option replaces them)."""
ROOT = Path(__file__).resolve().parents[1]
ROOT_ENV = {"EXUDYN_SUPPRESS_UI_WINDOW_OPEN": "1", "MPLBACKEND": "Agg", "PYTHONPATH": str(ROOT)}
"""Environment of a command line started as a subprocess from the repository root."""
REFUSED = "refused"


def vehicle_text() -> str:
    """The shipped vehicle file with its coefficient file named by an absolute path."""
    return VEHICLE.read_text(encoding="utf-8").replace("../aero/illustrative_coach.yaml", str(AERO))


def scenario_text() -> str:
    """The shipped scenario file with its reference curve named by an absolute path."""
    return SCENARIO.read_text(encoding="utf-8").replace("../reference_curves/illustrative_aq0.yaml", str(REFERENCE))


def run(argv: list) -> tuple:
    """``run_cwc.main(argv)`` in this process: (exit code or "raised", stderr text)."""
    err = io.StringIO()
    with contextlib.redirect_stderr(err), contextlib.redirect_stdout(io.StringIO()):
        try:
            code = run_cwc.main([str(a) for a in argv])
        except BaseException:   # noqa: B036 - an escaping KeyboardInterrupt is one of the outcomes judged
            traceback.print_exc(file=err)
            code = "raised"
    return code, err.getvalue()


def _lexists(path) -> bool:
    try:
        return path is not None and os.path.lexists(path)
    except (OSError, ValueError):   # a name too long, a NUL character
        return False


def looks_like_result(out: Path | None) -> str:
    """Why the folder ``out`` holds something a reader could take for a result ('' when it does not)."""
    try:
        if out is None or not out.is_dir():
            return ""
    except (OSError, ValueError):
        return ""
    if (out / "cwc.csv").is_file():
        run_json = out / "run.json"
        if not run_json.is_file():
            return "cwc.csv without run.json"
        try:
            if json.loads(run_json.read_text()).get("complete") is not False:
                return "cwc.csv with a run.json that does not say complete: false"
        except ValueError:
            return "cwc.csv with an unreadable run.json"
    tmp = [p.name for p in out.rglob("*.tmp") if p.is_file()]
    if tmp:
        return f"temp files left: {tmp[:3]}"
    return ""


def judge(code, err: str, out: Path | None = None, names=(), expect=(), created: bool = False) -> str:
    """The outcome of a hostile case (:data:`REFUSED` when it was refused as it should be); ``created``:
    the output folder did not exist before and does now."""
    if code == "raised" or "Traceback" in err:
        return "traceback"
    if code == 4:
        return "internal error (exit 4)"
    if code in (0, 3):
        return f"accepted (exit {code})"
    if code != 2:
        return f"exit {code}"
    if len(err) > 3000:
        return "exit 2, message longer than 3000 characters"
    left = looks_like_result(out)
    if left:
        return f"exit 2, but {left}"
    if created:
        return "exit 2, but the output folder was created"
    lacking = [n for n in names if str(n) not in err] + [e for e in expect if e not in err]
    if lacking:
        return "exit 2, message lacks the name or the expectation"
    return REFUSED


def record(cls: str, case: str, outcome: str, err: str = "") -> None:
    """Append the outcome (and, unless refused, the end of stderr) to the report file named by
    HOSTILE_REPORT (if set)."""
    target = os.environ.get("HOSTILE_REPORT")
    if target:
        detail = "" if outcome == REFUSED else err.strip()[-300:]
        with open(target, "a", encoding="utf-8") as fh:
            fh.write(json.dumps({"class": cls, "case": case, "outcome": outcome, "stderr": detail}) + "\n")


def refused(cls: str, case: str, argv: list, out: Path | None = None, names=(), expect=()) -> str:
    """Run a hostile case through the command line and assert that it is refused; returns stderr."""
    existed = _lexists(out)
    code, err = run(argv)
    outcome = judge(code, err, out, names, expect, created=not existed and _lexists(out))
    record(cls, case, outcome, err)
    assert outcome == REFUSED, f"{case}: {outcome} (exit {code}): {err[-1500:]}"
    return err


BEFORE = os.environ.get("HOSTILE_BEFORE") == "1"
"""Set when the cases run against an older version of the tool, to count its outcomes: cases that would
hang, exhaust memory or start a run of thousands of points there are skipped and reported as such."""


def skip_before(cls: str, case: str, why: str) -> None:
    """Under HOSTILE_BEFORE, report the case as not run and skip it."""
    if BEFORE:
        import pytest
        record(cls, case, f"not run ({why})")
        pytest.skip(why)


def sample(cases: list, fast_share: int) -> tuple:
    """(every fast_share-th case, the others): the first go into the default suite, the rest are slow."""
    fast = [c for i, c in enumerate(cases) if i % fast_share == 0]
    slow = [c for i, c in enumerate(cases) if i % fast_share != 0]
    return fast, slow
