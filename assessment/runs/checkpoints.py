"""The stage a command-line run has reached (named in the message of an interrupt), and a test hook.

:func:`reach` records the stage, one of :data:`STAGES`. **Test hook**: when the environment variable
``CROSSWIND_TEST_PAUSE_AT`` names a stage, :func:`reach` writes ``paused at <stage>`` to stderr on
arriving there and sleeps (at most 60 s), so that a test can send SIGINT or SIGTERM at that exact
moment (tests/test_hostile_interrupts.py). The variable is meant for tests only; without it
:func:`reach` does nothing but remember the stage.
"""
from __future__ import annotations

import os
import sys
import time

PAUSE_ENV = "CROSSWIND_TEST_PAUSE_AT"
PAUSE_S = 60.0
STAGES = {
    "start": "starting",
    "folder": "checking the output folder",
    "inputs": "loading the inputs",
    "prepare": "preparing the output folder",
    "preload": "loading the model's modules",
    "sweep": "computing the points",
    "outputs": "writing the outputs",
    "outputs-after-csv": "writing the outputs (cwc.csv written, run.json not yet)",
    "done": "finishing",
}
"""{stage: what the run is doing there}."""

_stage = "start"


def reach(stage: str) -> None:
    """Record that the run has reached ``stage`` (a key of :data:`STAGES`); the test hook may pause here."""
    global _stage
    if stage not in STAGES:
        raise ValueError(f"unknown stage {stage!r}; stages are {list(STAGES)}")
    _stage = stage
    if os.environ.get(PAUSE_ENV) == stage:
        print(f"paused at {stage}", file=sys.stderr, flush=True)
        time.sleep(PAUSE_S)


def current() -> str:
    """The stage last reached."""
    return _stage


def doing() -> str:
    """What the run was doing at the stage last reached ("loading the inputs", ...)."""
    return STAGES[_stage]


def reset() -> None:
    """Back to the start (each command-line run begins with it)."""
    global _stage
    _stage = "start"
