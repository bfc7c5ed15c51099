"""The base class of every input error of production runs: :class:`SweepInputError` (exit code 2).

It sits alone at the bottom of ``assessment.runs`` so that each module derives its own errors from it
(``canonical``: the canonical-JSON errors, ``runlock``: a busy folder, ``store``: a non-empty folder,
``dask_executor``: a refused worker) and the command line catches them all with one class, without an
import circle. Only the standard library.
"""
from __future__ import annotations


class SweepInputError(ValueError):
    """Bad input to the sweep engine or the store (the CLI maps it to exit code 2)."""
