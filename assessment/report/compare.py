"""A comparison of finished runs on one page: their CWCs on one figure (seed Fig. 19 style, e.g. the
five-mass and a multibody model of one vehicle, two vehicle variants, two wind models), their points
side by side, and exactly the inputs in which they differ.

The differences come from walking the runs' ``inputs.yaml`` together: every key path whose value is not
the same in all runs is one row (numbers compare by value, ``120`` equals ``120.0``); a block that some
runs lack altogether (e.g. a model's own block of the vehicle file) is one row. File names are listed
apart from the values, since the same values can come from files of different names.
"""
from __future__ import annotations

import re
from dataclasses import dataclass
from pathlib import Path

from assessment.criterion.verdict import run_verdict
from assessment.report.annotations import join, leaves, same_value
from assessment.report.page import (
    badge, definition_list, document, esc, figure, figure_png, format_number, format_value, section, table,
    warning_list, write_page,
)
from assessment.report.run_folder import read_run
from assessment.settings.version import TOOL_VERSION


class _Absent:
    """A key path a run does not have."""

    def __repr__(self):
        return "absent"


ABSENT = _Absent()
FILE_PATHS = re.compile(r"^(vehicle_file|aerodynamics_file|scenario_file|reference_files(\[\d+\])?|"
                        r"vehicle\.aerodynamics_file|scenario\.reference_curves(\[\d+\])?)$")
"""Key paths of inputs.yaml that name files rather than give values."""


@dataclass(frozen=True)
class Difference:
    """One key path whose value is not the same in all runs.

    Attributes
    ----------
    path : str
        Key path in inputs.yaml (``vehicle.mechanics.car_body.mass``).
    values : tuple
        The value in each run, in run order (:data:`ABSENT` where a run lacks the path; a whole block
        where a block is absent from some runs).
    is_file : bool
        Whether the path names a file (see :data:`FILE_PATHS`).
    """

    path: str
    values: tuple
    is_file: bool = False


def _diff(values: list, path: str, out: list) -> None:
    present = [v for v in values if v is not ABSENT]
    if len(present) < len(values) and present:
        out.append(Difference(path, tuple(values), bool(FILE_PATHS.match(path))))
        return
    if all(isinstance(v, dict) for v in present) and present:
        keys = list(dict.fromkeys(k for v in present for k in v))
        for k in keys:
            _diff([v.get(k, ABSENT) for v in values], join(path, k), out)
        return
    if all(isinstance(v, list) for v in present) and present and len({len(v) for v in present}) == 1:
        for i in range(len(present[0])):
            _diff([v[i] for v in values], join(path, i), out)
        return
    if not all(same_value(present[0], v) for v in present[1:]):
        out.append(Difference(path, tuple(values), bool(FILE_PATHS.match(path))))


def input_differences(inputs) -> list:
    """The key paths in which the runs' inputs differ, in the order of the first run's inputs.yaml.

    Parameters
    ----------
    inputs : sequence of dict
        The parsed ``inputs.yaml`` of each run.

    Returns
    -------
    list of Difference
    """
    out = []
    _diff(list(inputs), "", out)
    return out


def _show(value) -> str:
    if value is ABSENT:
        return badge("absent", "info")
    if value == "":
        return badge("empty", "info")
    if isinstance(value, dict):
        return f"block of {sum(1 for _ in leaves(value))} values"
    if isinstance(value, list) and value and not any(isinstance(v, (dict, list)) for v in value):
        return "[" + ", ".join(esc(format_value(v)) for v in value) + "]"
    return f'<span class="v">{esc(format_value(value))}</span>'


def _labels(folders, labels) -> list:
    if labels:
        return list(labels)
    names = [f.path.name for f in folders]
    if len(set(names)) < len(names):
        names = [f"{f.path.parent.name}/{f.path.name}" for f in folders]
    if len(set(names)) < len(names):
        names = [f"run {i + 1}: {n}" for i, n in enumerate(names)]
    return names


def _point_text(p) -> str:
    if p is None:
        return "–"
    if p.status != "ok":
        return f"<strong>{esc(p.status)}</strong>"
    text = esc(p.row.get("critical_wind_speed_ms", ""))
    if p.row.get("ci_low_ms"):
        text += f' <span class="note">[{esc(p.row["ci_low_ms"])}, {esc(p.row["ci_high_ms"])}]</span>'
    return text


def build_comparison(folders, labels=None) -> str:
    """The HTML page comparing runs read by :func:`assessment.report.run_folder.read_run`."""
    from assessment.plots.cwc import CurveSet, plot_cwc_comparison
    labels = _labels(folders, labels)
    verdicts = [run_verdict(f.points, f.references(), f.complete) for f in folders]
    warnings = []
    definitions = {f.wind_speed_definition for f in folders}
    if len(definitions) > 1:
        warnings.append("The critical wind speeds refer to different wind speeds ("
                        + "; ".join(f"{esc(lab)}: {esc(f.wind_speed_definition)}" for lab, f in zip(labels, folders,
                                                                                                  strict=True))
                        + "): compare the curves with that in mind.")
    for key, what in (("tool_version", "tool"), ("exudyn_version", "Exudyn")):
        found = {f.run.get(key) for f in folders}
        if len(found) > 1:
            warnings.append(f"The runs were made with different {what} versions: "
                            + ", ".join(f"{esc(lab)} {esc(f.run.get(key))}" for lab, f in zip(labels, folders,
                                                                                             strict=True)) + ".")
    for lab, vd in zip(labels, verdicts, strict=True):
        if vd.without_result:
            warnings.append(f"{esc(lab)}: {len(vd.without_result)} points without a valid critical wind speed.")
        for curve in vd.illustrative_curves:
            warnings.append(f"{esc(lab)}: reference curve “{esc(curve.name)}” is illustrative, NOT the TSI values.")

    rows = []
    for lab, f, vd in zip(labels, folders, verdicts, strict=True):
        worst = vd.worst
        margin = "–" if worst is None else (f"{format_number(worst[1].margin_ms)} m/s at "
                                            f"{esc(worst[1].row.get('train_speed_kmh'))} km/h, a_q = "
                                            f"{esc(worst[1].row.get('a_q_ms2'))}")
        state = {"pass": "pass", "fail": "fail"}.get(vd.state, "warn")
        rows.append([f"<strong>{esc(lab)}</strong>", f"<code>{esc(f.path.resolve())}</code>",
                     esc(f.vehicle.get("name", "")), esc(f.run.get("model", "")), esc(f.run.get("wind_model", "")),
                     esc(f.run.get("method", "")), esc(f.wind_speed_definition), str(len(f.points)),
                     str(len(vd.without_result)), margin, badge(vd.state, state)])
    runs = table(["run", "folder", "vehicle", "model", "wind", "method", "critical wind speed refers to", "points",
                  "without result", "minimum margin", "verdict"], rows, cls="num",
                 widths=(10, 13, 14, 8, 8, 8, 11, 6, 7, 10, 7))

    curves = [CurveSet(lab, tuple(f.points), f.wind_speed_definition, f.references(), f.ci_level,
                       run_id=f.run.get("run_id", "")) for lab, f in zip(labels, folders, strict=True)]
    fig = figure(figure_png(plot_cwc_comparison(curves)), "The runs' characteristic wind curves with their reference "
                 "curves (confidence bands of the mean for stochastic runs).", "characteristic wind curves compared",
                 "fig-compare")

    keys = list(dict.fromkeys((p.a_q_ms2, p.train_speed_kmh) for f in folders for p in f.points))
    keys.sort()
    index = [{(p.a_q_ms2, p.train_speed_kmh): p for p in f.points} for f in folders]
    point_rows = []
    for key in keys:
        cells = [esc(format_value(key[1])), esc(format_value(key[0]))]
        base = index[0].get(key)
        for i, idx in enumerate(index):
            p = idx.get(key)
            cells.append(_point_text(p))
            if i:
                ok = p is not None and base is not None and p.status == base.status == "ok"
                cells.append(format_number(p.critical_wind_speed_ms - base.critical_wind_speed_ms) if ok else "–")
        point_rows.append(cells)
    headers = ["train speed [km/h]", "a_q [m/s²]"]
    for i, lab in enumerate(labels):
        headers.append(f"{lab}: u_cr [m/s]")
        if i:
            headers.append(f"{lab} − {labels[0]} [m/s]")
    points = table(headers, point_rows, cls="num", caption="Critical wind speeds (cwc.csv; confidence interval "
                   "in brackets)")

    diffs = input_differences([f.inputs for f in folders])
    values = [d for d in diffs if not d.is_file]
    files = [d for d in diffs if d.is_file]
    diff_headers = ["input (key path in inputs.yaml)"] + labels

    def diff_rows(items):
        return [[f'<code class="path" data-diff="{esc(d.path)}">{esc(d.path)}</code>']
                + [_show(v) for v in d.values] for d in items]

    if values:
        diff_html = (f"<p>{len(values)} input values differ (every other value of inputs.yaml is the same in all "
                     "runs).</p>" + table(diff_headers, diff_rows(values), cls="num differences",
                                         caption="Input values that differ"))
    else:
        diff_html = "<p>No input value differs: the runs' inputs.yaml hold the same values.</p>"
    if files:
        diff_html += table(diff_headers, diff_rows(files), cls="files", caption="Input files that differ by name")

    prov_rows = [[esc(lab), esc(f.run.get("tool_version", "")), esc(f.run.get("exudyn_version", "")),
                  esc(f.run.get("python", "")), esc(f.run.get("numpy", "")), esc(f.run.get("scipy", "")),
                  esc((f.run.get("machine") or {}).get("node", "")), esc(format_value(f.run.get("wall_time_s"))),
                  "<code>" + esc(" ".join(f.run.get("command") or [])) + "</code>"]
                 for lab, f in zip(labels, folders, strict=True)]
    provenance = table(["run", "tool", "Exudyn", "Python", "numpy", "scipy", "machine", "wall time [s]", "command"],
                       prov_rows, cls="num", widths=(10, 7, 7, 7, 7, 7, 8, 7, 40))

    headline = (f'<p id="verdict-summary" class="headline"><strong>{len(folders)} runs compared</strong>: '
                + "; ".join(f"{esc(lab)} {esc(vd.state.upper())}" for lab, vd in zip(labels, verdicts, strict=True))
                + f"; {len(values)} input values differ.</p>")
    body = ('<header class="top"><h1>Crosswind assessment: characteristic wind curves compared</h1>'
            f"<p>{len(folders)} runs · written by crosswind-cwc {esc(TOOL_VERSION)}</p></header>"
            + section("verdict", "Runs", headline + warning_list(warnings) + runs, cls="verdict info")
            + section("curves", "Characteristic wind curves", fig + points)
            + section("differences", "Differences of the inputs", diff_html)
            + section("provenance", "Provenance", provenance + definition_list(
                [("reports of the single runs", "run <code>run_cwc.py report DIR</code> for each run")])))
    return document("CWC comparison: " + ", ".join(labels), body)


def write_comparison(results_dirs, out=None, labels=None) -> Path:
    """Write the comparison of finished runs as one self-contained HTML file.

    Parameters
    ----------
    results_dirs : sequence of str or Path
        The runs' folders (two or more).
    out : str or Path, optional
        The HTML file (default ``comparison.html`` in the current folder).
    labels : sequence of str, optional
        A name for each run (default: the folder names).

    Returns
    -------
    Path

    Raises
    ------
    wind.records.InputError
        Fewer than two runs, a folder that is not a finished run, or labels that do not match the runs.
    """
    from wind.records import InputError
    dirs = list(results_dirs)
    if len(dirs) < 2:
        raise InputError(f"a comparison needs two or more run folders, found {len(dirs)}")
    if labels is not None and len(labels) != len(dirs):
        raise InputError(f"expected one label per run ({len(dirs)}), found {len(labels)}")
    folders = [read_run(d) for d in dirs]
    target = Path(out) if out is not None else Path("comparison.html")
    write_page(target, build_comparison(folders, labels))
    return target
