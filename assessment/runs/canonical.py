"""Canonical JSON (version 1) of a point's inputs and results, and the sha256 hashes taken of it.

Everything the store hashes or compares goes through :func:`canonical_json`: a point's inputs (its
``inputs_sha256``: a record computed from other inputs is stale), a record's content (its ``record_sha256``:
an edited or truncated record is damaged), and every result on its way from a worker (floats by ``repr``,
so they round-trip bit for bit and a run gives the same records for any ``jobs``). The rules are stated in
docs/production-runs.md, "Canonical JSON"; the errors name the key path of the value refused
(``$.speeds[3] is nan; expected a finite number``). Only the standard library: no numpy (numpy values
are recognised by their ``item``/``tolist`` methods), no Exudyn.
"""
from __future__ import annotations

import hashlib
import json
import math
from typing import Any, Mapping

from assessment.runs.errors import SweepInputError


class CanonicalJSONError(SweepInputError):
    """A value cannot be put into canonical JSON; the message names its key path."""


class NonFiniteValueError(CanonicalJSONError):
    """A NaN or infinite number where canonical JSON needs a finite one; the message names its key path."""


def _plain_scalar(value: Any, path: str) -> Any:
    """Return a JSON scalar for ``value`` (numpy scalars via ``.item()``), or raise with its path."""
    if value is None or isinstance(value, (bool, str)):
        return value
    if isinstance(value, int):
        return int(value)
    if isinstance(value, float):
        if not math.isfinite(value):
            raise NonFiniteValueError(f"{path} is {value!r}; expected a finite number")
        return float(value)
    item = getattr(value, "item", None)  # numpy scalar or 0-d array, without importing numpy
    if callable(item) and getattr(value, "shape", None) == ():
        return _plain_scalar(item(), path)
    raise CanonicalJSONError(  # type only: a default repr holds a memory address (not reproducible)
        f"{path}: a value of type {type(value).__name__} is not JSON data "
        "(expected dict with str keys, list, str, int, float, bool or None)")


def to_plain(obj: Any, path: str = "$") -> Any:
    """Convert ``obj`` to plain JSON data: dicts with str keys, lists, finite numbers, str, bool, None.

    Tuples become lists; numpy scalars and arrays become Python numbers and (nested) lists.

    Parameters
    ----------
    obj : Any
        Data to convert. [-]
    path : str
        Key path of ``obj`` used in error messages (JSONPath-like, ``$.a[2].b``). [-]

    Returns
    -------
    Any
        The converted data.

    Raises
    ------
    CanonicalJSONError
        For a non-str key, a NaN or infinite number, or a type JSON cannot hold; the message names
        the key path and the value found.
    """
    if isinstance(obj, Mapping):
        out = {}
        for key, value in obj.items():
            if not isinstance(key, str):
                raise CanonicalJSONError(f"{path}: key {key!r} is a {type(key).__name__}; expected str")
            out[key] = to_plain(value, f"{path}.{key}")
        return out
    if isinstance(obj, (list, tuple)):
        return [to_plain(v, f"{path}[{i}]") for i, v in enumerate(obj)]
    tolist = getattr(obj, "tolist", None)  # numpy array
    if callable(tolist) and getattr(obj, "shape", ()) != ():
        return to_plain(tolist(), path)
    return _plain_scalar(obj, path)


def canonical_json(obj: Any) -> str:
    """Canonical JSON text of ``obj``: the input of every hash in the store.

    Parameters
    ----------
    obj : Any
        Plain data (see :func:`to_plain`; converted first). [-]

    Returns
    -------
    str
        The canonical text.

    Notes
    -----
    Canonicalisation (version 1): the data is first converted by :func:`to_plain`; then
    ``json.dumps(sort_keys=True, separators=(",", ":"), ensure_ascii=False, allow_nan=False)``:
    keys sorted by code point, no whitespace, strings as UTF-8, floats by ``repr`` (the shortest text
    that reads back to the same IEEE double, so a float round-trips bit for bit), ints as ints.
    Consequently ``1`` and ``1.0`` hash differently, as do ``0.0`` and ``-0.0``; the records layer
    should give each input a fixed type. NaN and inf are rejected.
    """
    return json.dumps(to_plain(obj), sort_keys=True, separators=(",", ":"), ensure_ascii=False,
                      allow_nan=False)


def sha256_hex(text: str) -> str:
    """Hex sha256 of the UTF-8 encoding of ``text``."""
    return hashlib.sha256(text.encode("utf-8")).hexdigest()


def inputs_hash(point: Mapping[str, Any]) -> str:
    """sha256 (hex) of the canonical JSON of a point's inputs (the whole point dict, incl. point_id)."""
    return sha256_hex(canonical_json(point))
