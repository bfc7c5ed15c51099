"""A finished run's folder as a report reads it: ``run.json``, ``inputs.yaml``, ``cwc.csv``,
``realisations.csv`` and the figures the run wrote; nothing is recomputed.

A folder is a run when it holds ``run.json``; it is finished when that file says ``"complete": true``
(``assessment.io.outputs``). An unfinished run is refused unless the caller accepts it (its report is
then marked incomplete throughout).
"""
from __future__ import annotations

import csv
import json
import math
import re
from dataclasses import dataclass, field
from pathlib import Path

import yaml

from assessment.io.outputs import RUN_FILE, file_sha256
from assessment.criterion.reference import ReferenceCurve
from wind.records import InputError, from_mapping

POINT_FILE = re.compile(r"^aq(m?)(\d+(?:\.\d+)?)_v(\d+(?:\.\d+)?)(?:_r(\d+))?$")
"""Time-history file stems (``assessment.runs.points.point_id``): a_q, train speed, realisation."""


def _float(text) -> float:
    try:
        return float(text)
    except (TypeError, ValueError):
        return math.nan


@dataclass(frozen=True)
class ResultPoint:
    """One row of ``cwc.csv`` (or ``realisations.csv``): the numbers parsed, the row's text kept.

    Attributes
    ----------
    row : dict of str to str
        The row as written (the report shows these texts).
    """

    row: dict

    def number(self, column: str) -> float:
        """A numeric column (NaN when empty)."""
        return _float(self.row.get(column))

    @property
    def train_speed_kmh(self) -> float:
        return self.number("train_speed_kmh")

    @property
    def a_q_ms2(self) -> float:
        return self.number("a_q_ms2")

    @property
    def wind_angle_deg(self) -> float:
        return self.number("wind_angle_deg")

    @property
    def critical_wind_speed_ms(self) -> float:
        return self.number("critical_wind_speed_ms")

    @property
    def ci_low_ms(self) -> float:
        return self.number("ci_low_ms")

    @property
    def ci_high_ms(self) -> float:
        return self.number("ci_high_ms")

    @property
    def margin_ms(self) -> float:
        return self.number("margin_ms")

    @property
    def reference_wind_speed_ms(self) -> float:
        return self.number("reference_wind_speed_ms")

    @property
    def realisations(self) -> int | None:
        value = self.number("realisations")
        return int(value) if math.isfinite(value) else None

    @property
    def status(self) -> str:
        return self.row.get("status", "")

    @property
    def verdict(self) -> str:
        return self.row.get("verdict", "")

    @property
    def reason(self) -> str:
        return self.row.get("reason", "")


@dataclass(frozen=True)
class TimeHistoryFigure:
    """A time-history file of the run and what its name says about the point."""

    csv: Path
    png: Path | None
    train_speed_kmh: float
    a_q_ms2: float
    realisation: int | None


@dataclass(frozen=True)
class RunFolder:
    """What a run left in its folder.

    Attributes
    ----------
    path : Path
    run : dict
        ``run.json``.
    inputs : dict
        ``inputs.yaml`` (empty for an unfinished run).
    points : tuple of ResultPoint
        ``cwc.csv``.
    realisations : tuple of ResultPoint
        ``realisations.csv`` (stochastic runs).
    figures : dict of str to Path
        Figures of the run by file name (``cwc.png``, ``wind_spectra.png``, ``admittance.png``).
    time_histories : tuple of TimeHistoryFigure
    """

    path: Path
    run: dict
    inputs: dict = field(default_factory=dict)
    points: tuple = ()
    realisations: tuple = ()
    figures: dict = field(default_factory=dict)
    time_histories: tuple = ()

    @property
    def complete(self) -> bool:
        """Whether run.json says the run finished."""
        return self.run.get("complete") is True

    @property
    def scenario(self) -> dict:
        return self.inputs.get("scenario") or {}

    @property
    def vehicle(self) -> dict:
        return self.inputs.get("vehicle") or {}

    @property
    def aerodynamics(self) -> dict:
        return self.inputs.get("aerodynamics") or {}

    @property
    def wind_speed_definition(self) -> str:
        return self.run.get("wind_speed_definition") or (self.points[0].row.get("wind_speed_definition", "")
                                                         if self.points else "")

    @property
    def ci_level(self) -> float:
        """The confidence level of the run's intervals: cwc.csv's ``ci_level`` (NaN for runs without one)."""
        for p in self.points:
            level = p.number("ci_level")
            if math.isfinite(level):
                return level
        return math.nan

    def references(self) -> tuple:
        """The reference curves of the run as records (from inputs.yaml)."""
        out = []
        for i, data in enumerate(self.inputs.get("reference_curves") or []):
            data = {k: v for k, v in data.items() if k != "schema_version"}
            out.append(from_mapping(ReferenceCurve, data, file=self.path / "inputs.yaml",
                                    path=f"reference_curves[{i}]"))
        return tuple(out)

    def file_sha256(self, name: str) -> str | None:
        """sha256 of a file of the folder (None when absent)."""
        return file_sha256(self.path / name)


def _csv_rows(path: Path) -> tuple:
    if not path.is_file():
        return ()
    with path.open(newline="", encoding="utf-8") as f:
        return tuple(ResultPoint(dict(r)) for r in csv.DictReader(f))


def _time_histories(folder: Path) -> tuple:
    out = []
    for csv_file in sorted((folder / "time_histories").glob("*.csv")):
        if csv_file.name.startswith("contact_"):     # the multibody car's contact figure data (seed Fig. 18)
            continue
        m = POINT_FILE.match(csv_file.stem)
        png = csv_file.with_suffix(".png")
        if m:
            a_q = float(m.group(2)) * (-1.0 if m.group(1) else 1.0)
            speed, realisation = float(m.group(3)), int(m.group(4)) if m.group(4) else None
        else:
            a_q = speed = math.nan
            realisation = None
        out.append(TimeHistoryFigure(csv_file, png if png.is_file() else None, speed, a_q, realisation))
    return tuple(out)


def read_run(folder, allow_incomplete: bool = False) -> RunFolder:
    """Read a run's folder.

    Parameters
    ----------
    folder : str or Path
        The run's ``--out`` folder.
    allow_incomplete : bool
        Accept a run whose run.json does not say ``"complete": true`` (its files may be missing).

    Raises
    ------
    wind.records.InputError
        No run.json, unreadable files, or an unfinished run when not allowed.
    """
    path = Path(folder)
    run_file = path / RUN_FILE
    if not run_file.is_file():
        raise InputError(f"no {RUN_FILE}: not the folder of a run of this tool", path)
    try:
        run = json.loads(run_file.read_text(encoding="utf-8"))
    except (OSError, ValueError) as err:
        raise InputError(f"cannot read {RUN_FILE}: {err}", run_file) from None
    if not isinstance(run, dict):
        raise InputError("expected a JSON object", run_file)
    if run.get("complete") is not True and not allow_incomplete:
        raise InputError(f"the run is not complete ({RUN_FILE} has \"complete\": {json.dumps(run.get('complete'))}"
                         f"; status: {run.get('status', 'unknown')}): finish it with --resume, or ask for a report "
                         "marked incomplete (--incomplete)", run_file, "complete")
    inputs = {}
    inputs_file = path / "inputs.yaml"
    if inputs_file.is_file():
        try:
            inputs = yaml.safe_load(inputs_file.read_text(encoding="utf-8")) or {}
        except (OSError, yaml.YAMLError) as err:
            raise InputError(f"cannot read inputs.yaml: {err}", inputs_file) from None
    elif run.get("complete") is True:
        raise InputError("the run says it is complete but its inputs.yaml is missing", inputs_file)
    figures = {name: path / name for name in ("cwc.png", "wind_spectra.png", "admittance.png")
               if (path / name).is_file()}
    return RunFolder(path, run, inputs, _csv_rows(path / "cwc.csv"), _csv_rows(path / "realisations.csv"), figures,
                     _time_histories(path))
