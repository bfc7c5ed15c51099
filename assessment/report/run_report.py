"""The report of one run: a single self-contained HTML page a reviewer reads (docs/report.md).

Sections, in order: the verdict (with every warning), the CWC with its table of points, the time
histories, the stochastic wind (spectra, admittance), the vehicle (mechanics, with the label and
comment of every value from its file), the aerodynamic coefficients, the scenario (with where each
value came from), the reference curves, the wind model and its constants (with their sources), what is
assumed rather than normative, the provenance, and whatever else the run recorded. Every value of
``inputs.yaml`` and ``run.json`` appears with its key path (``data-path``; run.json paths start with
``run.``), formatted by :func:`assessment.report.page.format_value`.

This module holds :class:`RunReport`'s core (the run folder read, its values with their key paths, the
input files' state, the header and identification, the assembly of the page) and :func:`build_report`,
:func:`write_report`; the sections are its parts: ``assessment.report.result_sections`` (verdict, results,
time histories, stochastic wind), ``assessment.report.input_sections`` (vehicle, aerodynamics, scenario,
reference curves) and ``assessment.report.provenance_sections`` (constants, assumptions, provenance, other
values); ``assessment.report.record_paths`` walks the records' key paths.
"""
from __future__ import annotations

import datetime as _dt
from collections import Counter
from pathlib import Path

from assessment.criterion.verdict import run_verdict
from assessment.report.annotations import lookup, same_value
from assessment.report.input_sections import InputSections
from assessment.report.issuer import (
    ReportIssuer, end_marker, identification, print_page_style, report_identifier,
)
from assessment.report.page import Page, badge, contents, document, esc, figure, write_page
from assessment.report.provenance_sections import ProvenanceSections
from assessment.report.record_paths import keys_of, read_mapping
from assessment.report.result_sections import ResultSections
from assessment.report.run_folder import RunFolder, read_run
from assessment.settings.scenario import top_level_spelling
from assessment.settings.version import TOOL_VERSION

MAX_TIME_HISTORY_FIGURES = 40
"""Time-history figures embedded at most (the others are listed by file name)."""

MIRRORS = (("scenario.solver.method", "run.method"), ("scenario.solver", "run.solver"),
           ("scenario.search", "run.search"), ("scenario.filter", "run.filter"),
           ("scenario.gust", "run.unsteady_constants.gust"),
           ("scenario.turbulence", "run.unsteady_constants.turbulence"),
           ("scenario.admittance", "run.unsteady_constants.admittance"),
           ("scenario.unsteady", "run.unsteady_constants.unsteady"), ("scenario.model", "run.model"),
           ("scenario.wind_model", "run.wind_model"), ("wind_speed_definition", "run.wind_speed_definition"))
"""inputs.yaml key paths whose values run.json records again (shown once, naming both paths)."""


class RunReport(ResultSections, InputSections, ProvenanceSections):
    """Builds the page of one run (``build`` returns the HTML); its sections are the methods of the classes it
    inherits (``assessment.report.result_sections``, ``input_sections``, ``provenance_sections``)."""

    def __init__(self, folder: RunFolder, max_time_histories: int = MAX_TIME_HISTORY_FIGURES,
                 issuer: ReportIssuer | None = None, issued: _dt.datetime | None = None):
        self.f = folder
        self.page = Page()
        self.issuer = issuer or ReportIssuer()
        self.issued = (issued or _dt.datetime.now(_dt.timezone.utc)).replace(microsecond=0)
        sha = folder.run.get("inputs_sha256") or ""
        self.run_id = folder.run.get("run_id") or (f"not recorded (inputs {sha[:12]})" if sha else "not recorded")
        self.report_id = report_identifier(folder.run.get("run_id") or f"RUN-{sha[:12] or 'UNKNOWN'}", self.issued)
        """Unique per report: the run's identifier (or its inputs' hash) and the issue time."""
        self.max_time_histories = max_time_histories
        self.references = folder.references() if folder.inputs else ()
        self.verdict = run_verdict(folder.points, self.references, folder.complete)
        self.files = folder.run.get("input_files_sha256") or {}
        self.stochastic = _aggregates_realisations(folder.scenario.get("wind_model")) or bool(folder.realisations)
        self.vehicle_counts = Counter()     # labels of the vehicle values (filled by vehicle_section)
        name = folder.inputs.get("scenario_file", "")
        exists = bool(name) and Path(name).is_file()
        self.scenario_file = (top_level_spelling(read_mapping(name)) if exists else {}, exists,
                              self.file_state("scenario", name)[0] == "warn" if exists else False)
        """The scenario file now: (its data, whether it exists, whether it changed since the run)."""

    # --- values -----------------------------------------------------------------------------------------

    def figure(self, png: bytes, caption: str, alt: str, figure_id: str = "") -> str:
        """An embedded figure whose caption names the report (every figure carries the identifier)."""
        return figure(png, f"{caption} [{self.report_id}]", alt, figure_id)

    def mirrors(self, path: str, value) -> list:
        """run.json paths that record the same value as inputs.yaml path ``path``."""
        out = []
        for a, b in MIRRORS:
            if path == a or path.startswith(a + ".") or path.startswith(a + "["):
                target = b + path[len(a):]
                found, other = lookup({"run": self.f.run}, keys_of(target))
                if found and same_value(other, value) and type(other) is type(value):
                    out.append(target)
        return out

    def v(self, value, path: str, *more: str) -> str:
        """A value of inputs.yaml (``path``) with the run.json paths that repeat it."""
        return self.page.value(value, path, *more, *self.mirrors(path, value))

    def cell(self, value, path: str) -> str:
        """A value or a list of values (each item with its path)."""
        if isinstance(value, list) and value and not any(isinstance(x, (dict, list)) for x in value):
            return "[" + ", ".join(self.v(x, f"{path}[{i}]") for i, x in enumerate(value)) + "]"
        return self.v(value, path)

    def rv(self, value, path: str) -> str:
        """A value of run.json (``path`` without the ``run.`` prefix)."""
        return self.page.value(value, "run." + path if path else "run")

    # --- files -------------------------------------------------------------------------------------------

    def file_state(self, role: str, name: str) -> tuple:
        """(kind, text) of an input file now: unchanged / changed since the run / gone."""
        recorded = (self.files.get(role) or {}).get("sha256")
        path = Path(name) if name else None
        if path is None or not path.is_file():
            if path is not None and not path.is_absolute():
                return "warn", "not found from the current folder (the run recorded a relative path)"
            return "warn", "no longer exists"
        from assessment.io.outputs import file_sha256
        now = file_sha256(path)
        if recorded is None:
            return "info", "exists (the run recorded no sha256)"
        if now == recorded:
            return "pass", "unchanged since the run (same sha256)"
        return "warn", "changed since the run (sha256 differs)"

    def file_cell(self, path_in_inputs: str, role: str) -> str:
        name = lookup(self.f.inputs, keys_of(path_in_inputs))[1]
        run_path = f"run.input_files_sha256.{role}.file"
        found, recorded = lookup({"run": self.f.run}, keys_of(run_path))
        extra = (run_path,) if found and recorded == name else ()
        kind, text = self.file_state(role, name)
        return f'<code>{self.page.value(name, path_in_inputs, *extra)}</code> {badge(text, kind)}'

    # --- sections ----------------------------------------------------------------------------------------

    def identification(self) -> str:
        """Report and run identifiers, dates, software, standard, decision rule, issuer (ISO/IEC 17025 7.8.2.1)."""
        f, run = self.f, self.f.run
        software = (f"crosswind-cwc {run.get('tool_version', '?')} with Exudyn {run.get('exudyn_version', '?')} "
                    f"(the run); report by crosswind-cwc {TOOL_VERSION}")
        title = self.issuer.title.strip()
        heading = f"<p class=\"report-title\">{esc(title)}</p>" if title else ""
        return heading + identification(self.issuer, self.report_id, self.run_id, self.issued,
                                        finished=run.get("finished_utc", ""), software=software,
                                        standard_edition=str(f.scenario.get("standard_edition") or ""),
                                        decision_rule=self.decision_rule_text())

    def header(self) -> str:
        f, run = self.f, self.f.run
        vehicle = f.vehicle.get("name", "unknown vehicle")
        from assessment.io.outputs import RUN_FILE
        written = (f"{run['finished_utc']} (finished)" if run.get("finished_utc")
                   else _file_time(f.path / RUN_FILE))
        return ('<header class="top"><h1>Crosswind assessment: characteristic wind curve</h1>'
                f"<p>{esc(vehicle)} · model {esc(run.get('model', '?'))} · wind {esc(run.get('wind_model', '?'))}"
                f" · method {esc(run.get('method', '?'))}</p>"
                f'<p class="report-id">report <code>{esc(self.report_id)}</code> (identification below the '
                "verdict)</p>"
                f"<p>run folder <code>{esc(f.path.resolve())}</code> · run.json written {esc(written)}"
                f" · crosswind-cwc {esc(run.get('tool_version', '?'))}</p></header>")

    def build(self) -> str:
        f = self.f
        parts = [("verdict", self.verdict_section)]
        if f.complete or f.points:
            parts += [("results", self.results_section), ("time-histories", self.time_history_section)]
            if self.stochastic:
                parts.append(("stochastic-wind", self.stochastic_section))
        if f.inputs:
            parts += [("vehicle", self.vehicle_section), ("aerodynamics", self.aerodynamics_section),
                      ("scenario", self.scenario_section), ("reference-curves", self.reference_section),
                      ("constants", self.constants_section), ("assumptions", self.assumptions_section)]
        parts += [("provenance", self.provenance_section), ("other-values", self.other_values_section)]
        html = {}
        for ident, make in parts:   # in this order: later sections show what earlier ones did not
            html[ident] = make()
        titles = [(ident, _title_of(html[ident])) for ident, _ in parts]
        body = (self.header() + html["verdict"] + self.identification() + contents(titles[1:])
                + "".join(html[i] for i, _ in parts[1:]))
        body += (f"<footer>{end_marker(self.report_id)}<p>crosswind-cwc {esc(TOOL_VERSION)} · report of "
                 f"<code>{esc(f.path.resolve())}</code> · self-contained: figures embedded, nothing loaded from "
                 "elsewhere.</p></footer>")
        vehicle = f.vehicle.get("name", f.path.name)
        title = f"CWC report {self.report_id}: {vehicle}" + ("" if f.complete else " (INCOMPLETE RUN)")
        return document(title, body, print_page_style(self.report_id, str(vehicle)))


def _aggregates_realisations(name) -> bool:
    """Whether a wind model averages realisations (the stochastic method); False for unknown names."""
    from assessment.settings.wind_models import WIND_MODELS
    entry = WIND_MODELS.get(name)
    return bool(entry and entry.aggregates_realisations)


def _title_of(section_html: str) -> str:
    start = section_html.index("<h2>") + 4
    import html as _html
    return _html.unescape(section_html[start:section_html.index("</h2>", start)])


def _file_time(path: Path) -> str:
    try:
        stamp = path.stat().st_mtime
    except OSError:
        return "at an unknown time"
    return _dt.datetime.fromtimestamp(stamp, _dt.timezone.utc).strftime("%Y-%m-%d %H:%M UTC") + " (file time)"


def build_report(folder: RunFolder, max_time_histories: int = MAX_TIME_HISTORY_FIGURES,
                 issuer: ReportIssuer | None = None) -> str:
    """The HTML page of a run read by :func:`assessment.report.run_folder.read_run`."""
    return RunReport(folder, max_time_histories, issuer).build()


def write_report(results_dir, out=None, *, allow_incomplete: bool = False,
                 max_time_histories: int = MAX_TIME_HISTORY_FIGURES, issuer: ReportIssuer | None = None) -> Path:
    """Write the report of a run as one self-contained HTML file.

    Parameters
    ----------
    results_dir : str or Path
        The run's folder (``--out`` of the run).
    out : str or Path, optional
        The HTML file (default ``results_dir/report.html``); written atomically.
    allow_incomplete : bool
        Report a run that did not finish (marked incomplete throughout) instead of refusing it.
    max_time_histories : int
        Time-history figures embedded at most.
    issuer : assessment.report.issuer.ReportIssuer, optional
        Who issues the report (organisation, author, approver, ...); empty fields are shown as "not given".

    Returns
    -------
    Path
        The file written.

    Raises
    ------
    wind.records.InputError
        Not a run folder, unreadable files, or an unfinished run without ``allow_incomplete``.
    """
    folder = read_run(results_dir, allow_incomplete=allow_incomplete)
    target = Path(out) if out is not None else folder.path / "report.html"
    write_page(target, build_report(folder, max_time_histories, issuer))
    return target
