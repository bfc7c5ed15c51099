"""Key paths into a run's records (``inputs.yaml``, ``run.json``) and the blocks the report shows them in.

A key path is the text ``a.b[2].c`` (:func:`assessment.report.annotations.join` writes one, :func:`keys_of` reads
it); :func:`field_rows` walks a record mapping field by field; :func:`record_class` is the record class of an
inputs.yaml block (for units, meanings and defaults). The header keys of the vehicle and scenario blocks are shown
above their tables, the scenario's constant groups in the section on the wind model and its constants
(``assessment.report.provenance_sections``), not among the scenario's values (``assessment.report.input_sections``).
"""
from __future__ import annotations

from collections.abc import Iterator

from assessment.report.annotations import join
from wind.records import InputError, read_yaml

CONSTANT_GROUPS = (
    ("filter", "Low-pass filter of the unloading (2 Hz)", "transient runs (every unsteady wind model, and steady wind "
     "with solver.method transient)"),
    ("gust", "Chinese-hat gust (EN 14067-6 Annex I structure)", "the chinese_hat wind model"),
    ("turbulence", "Turbulence: Cooper spectrum and synthesis grid (Annex J)", "the stochastic wind model"),
    ("admittance", "Aerodynamic admittance per load component (eq. 6-7)", "the stochastic wind model"),
    ("unsteady", "Gust timing and the statistics of the stochastic method", "the chinese_hat (timing) and stochastic "
     "(realisations, seed, confidence) wind models"),
)
VEHICLE_HEADER = ("schema_version", "name", "source", "description", "aerodynamics_file")
SCENARIO_HEADER = ("schema_version", "name", "source", "description", "standard_edition", "reference_curve_source")
SCENARIO_GROUPS = tuple(g for g, _, _ in CONSTANT_GROUPS)


def record_class(kind: str):
    """The record class of an inputs.yaml block (for units, meanings and defaults)."""
    if kind == "vehicle":
        from vehicles.records import Vehicle
        return Vehicle
    if kind == "aerodynamics":
        from wind.coefficients import AeroCoefficients
        return AeroCoefficients
    if kind == "scenario":
        from assessment.settings.scenario import Scenario
        return Scenario
    from assessment.criterion.reference import ReferenceCurve
    return ReferenceCurve


def field_rows(data: dict, keys: tuple = ()) -> Iterator[tuple]:
    """``(keys, value)`` of the fields of a record mapping: scalars and lists of scalars as they are,
    mappings and lists of mappings opened."""
    for key, value in data.items():
        here = (*keys, key)
        if isinstance(value, dict) and value:
            yield from field_rows(value, here)
        elif isinstance(value, list) and value and all(isinstance(v, dict) for v in value):
            for i, item in enumerate(value):
                yield from field_rows(item, (*here, i))
        else:
            yield here, value


def key_path(keys) -> str:
    """``["a", "b", 2, "c"]`` -> ``a.b[2].c`` (the inverse of :func:`keys_of`)."""
    out = ""
    for k in keys:
        out = join(out, k)
    return out


def keys_of(path: str) -> list:
    """``a.b[2].c`` -> ``["a", "b", 2, "c"]``."""
    out = []
    for part in path.split("."):
        if not part:
            continue
        name, _, rest = part.partition("[")
        if name:
            out.append(name)
        while rest:
            index, _, rest = rest.partition("]")
            out.append(int(index))
            rest = rest[1:] if rest.startswith("[") else rest
    return out


def read_mapping(path) -> dict:
    """A YAML file's mapping, empty when it cannot be read."""
    try:
        return read_yaml(path)
    except InputError:
        return {}
