"""The report of one run: a single self-contained HTML page a reviewer reads (docs/report.md).

Sections, in order: the verdict (with every warning), the CWC with its table of points, the time
histories, the stochastic wind (spectra, admittance), the vehicle (mechanics, with the label and
comment of every value from its file), the aerodynamic coefficients, the scenario (with where each
value came from), the reference curves, the wind model and its constants (with their sources), what is
assumed rather than normative, the provenance, and whatever else the run recorded. Every value of
``inputs.yaml`` and ``run.json`` appears with its key path (``data-path``; run.json paths start with
``run.``), formatted by :func:`assessment.report.page.format_value`.
"""
from __future__ import annotations

import datetime as _dt
import math
from collections import Counter
from collections.abc import Iterator
from pathlib import Path
from types import SimpleNamespace

from assessment.report.annotations import (
    ASSUMPTION_FLAG, default_of, field_info, flag_legend, join, leaves, lookup, mentions_assumption, read_notes,
    same_value,
)
from assessment.report.page import (
    Page, badge, contents, definition_list, document, esc, figure, figure_png, format_number, format_value, section,
    table, warning_list, write_page,
)
from assessment.report.issuer import (
    ReportIssuer, end_marker, identification, print_page_style, report_identifier,
)
from assessment.report.run_folder import RunFolder, read_run
from assessment.report.verdict import run_verdict
from assessment.settings.version import TOOL_VERSION
from wind.records import InputError, read_yaml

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

CONSTANT_INPUTS = {"air_density_kg_m3": "scenario.air_density", "reference_area_m2": "aerodynamics.reference_area",
                   "reference_height_m": "aerodynamics.reference_height",
                   "unloading_limit": "scenario.search.unloading_limit", "gravity_ms2": "scenario.gravity",
                   "contact_distance_m": "vehicle.mechanics.contact_distance",
                   "ramp_time_constant_s": "scenario.solver.ramp_time_constant_s"}
"""run.json ``constants`` -> the input they come from (``assessment.io.outputs.constants``)."""

CONSTANT_GROUPS = (
    ("filter", "Low-pass filter of the unloading (2 Hz)", "transient runs (every unsteady wind model, and steady wind "
     "with solver.method transient)"),
    ("gust", "Chinese-hat gust (EN 14067-6 Annex I structure)", "the chinese_hat wind model"),
    ("turbulence", "Turbulence: Cooper spectrum and synthesis grid (Annex J)", "the stochastic wind model"),
    ("admittance", "Aerodynamic admittance per load component (eq. 6-7)", "the stochastic wind model"),
    ("unsteady", "Gust timing and the statistics of the stochastic method", "the chinese_hat (timing) and stochastic "
     "(realisations, seed, confidence) wind models"),
)
USED_BY = {"gust": ("chinese_hat",), "turbulence": ("stochastic",), "admittance": ("stochastic",),
           "unsteady": ("chinese_hat", "stochastic")}

VEHICLE_HEADER = ("schema_version", "name", "source", "description", "aerodynamics_file")
SCENARIO_HEADER = ("schema_version", "name", "source", "description", "standard_edition", "reference_curve_source")
SCENARIO_GROUPS = tuple(g for g, _, _ in CONSTANT_GROUPS)
FLAG_WORDS = {ASSUMPTION_FLAG: "assumption"}
"""Label -> word; any other label names a source (the vehicle file's ``source`` text says which)."""


def _record_class(kind: str):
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


def _path(keys) -> str:
    out = ""
    for k in keys:
        out = join(out, k)
    return out


class RunReport:
    """Builds the page of one run (``build`` returns the HTML)."""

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
        self.scenario_file = (_read(name) if exists else {}, exists,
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
                found, other = lookup({"run": self.f.run}, _keys(target))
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
        name = lookup(self.f.inputs, _keys(path_in_inputs))[1]
        run_path = f"run.input_files_sha256.{role}.file"
        found, recorded = lookup({"run": self.f.run}, _keys(run_path))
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

    def warnings(self) -> list:
        f, vd = self.f, self.verdict
        out = []
        if not f.complete:
            out.append("<strong>Incomplete run</strong>: run.json does not say <code>\"complete\": true</code> "
                       f"(status: {esc(f.run.get('status', 'unknown'))}). Nothing below is a result; finish the run "
                       "with <code>--resume</code>.")
        if vd.without_result:
            out.append(f"<strong>{len(vd.without_result)} of {_count(len(f.points), 'point')} without a valid "
                       "critical wind speed</strong> (listed below with the reason): the CWC is not established "
                       "there.")
        for c in vd.curves:
            if not c.curve.illustrative:
                continue
            files = f.inputs.get("reference_files") or []
            shipped = c.index < len(files) and _is_shipped(files[c.index])
            what = "the demonstration curve shipped with the tool" if shipped else "an illustrative curve"
            out.append(f"<strong>Illustrative reference curve</strong>: “{esc(c.curve.name)}” is marked "
                       f"<code>illustrative: true</code>: it is {what}, NOT the TSI values; the comparison with it "
                       "has no normative meaning.")
        if f.aerodynamics.get("illustrative") is True:
            name = esc(f.aerodynamics.get("name", ""))
            out.append(f"<strong>Illustrative aerodynamic coefficients</strong>: “{name}” is marked "
                       "<code>illustrative: true</code> (not measured): the critical wind speeds describe no real "
                       "vehicle.")
        if f.inputs and not self.references:
            out.append("<strong>No reference curve</strong>: the run compared the CWC with nothing.")
        if f.inputs and not f.scenario.get("standard_edition"):
            out.append("<strong>Standard edition not declared</strong>: the scenario's <code>standard_edition</code> "
                       "is empty.")
        if f.inputs and self.references and not f.scenario.get("reference_curve_source"):
            out.append("<strong>Reference-curve source not declared</strong>: the scenario's "
                       "<code>reference_curve_source</code> is empty.")
        for item in f.run.get("implausible_inputs") or []:
            out.append(f"<strong>Implausible input</strong>: <code>{esc(item.get('file', ''))}</code> "
                       f"<code>{esc(item.get('key', ''))}</code>: {esc(item.get('message', ''))} "
                       f"(envelope source: {esc(item.get('source', ''))}).")
        for role, entry in self.files.items():
            kind, text = self.file_state(role, (entry or {}).get("file"))
            if kind == "warn":
                out.append(f"Input file ({esc(role)}) <code>{esc((entry or {}).get('file'))}</code> {esc(text)}: "
                           "labels and comments read from it may not describe the values the run used.")
        return out

    @property
    def ci_level(self) -> float:
        """The confidence level of the stochastic points' intervals (cwc.csv's ci_level, else the scenario's)."""
        for p in self.f.points:
            level = p.number("ci_level")
            if math.isfinite(level):
                return level
        try:
            return float((self.f.scenario.get("unsteady") or {}).get("confidence"))
        except (TypeError, ValueError):
            return math.nan

    def decision_rule_text(self) -> str:
        rule = self.f.scenario.get("decision_rule") or next(
            (p.row.get("decision_rule") for p in self.f.points if p.row.get("decision_rule")), "")
        if rule == "guarded":
            what = ("guarded acceptance: a point passes when the lower end of its uncertainty lies on or above the "
                    "reference (the confidence interval's lower bound; steady and gust points: the search's tolerance "
                    "below the result)")
        elif rule == "simple_acceptance":
            what = ("simple acceptance: a point passes when its critical wind speed (for the stochastic method the "
                    "mean over the realisations) lies on or above the reference")
        else:
            what = "not recorded (a run of an earlier version: simple acceptance on the critical wind speed)"
        tol = next((p.row.get("search_tolerance_ms") for p in self.f.points if p.row.get("search_tolerance_ms")), "")
        level = self.ci_level
        parts = [what]
        if self.stochastic and math.isfinite(level):
            parts.append(f"confidence level of the intervals {100 * level:g} %")
        if tol:
            parts.append(f"numerical uncertainty of every point: the search's tolerance {tol} m/s")
        return "; ".join(parts) + "."

    def verdict_section(self) -> str:
        vd = self.verdict
        unit = "m/s"
        worst = vd.worst
        if vd.state == "incomplete":
            headline = "<strong>NO VERDICT</strong>: the run is incomplete."
        elif vd.state == "none":
            headline = "<strong>NOT COMPARED</strong>: no point of the CWC has a reference curve to be compared with."
        elif vd.state == "not_comparable":
            reasons = sorted({c.not_comparable_reason for c in vd.curves if c.not_comparable})
            headline = ("<strong>NOT COMPARABLE</strong>: no point of the CWC could be judged against its reference "
                        f"curve: {esc('; '.join(reasons))}.")
        else:
            n_fail = sum(len(c.failed) for c in vd.curves)
            n_cmp = len(vd.compared)
            where = ""
            if worst is not None:
                c, p = worst
                where = (f"; minimum margin {format_number(p.margin_ms)} {unit} at {format_value(p.train_speed_kmh)} "
                         f"km/h, a_q = {format_value(p.a_q_ms2)} m/s² (against “{esc(c.curve.name)}”)")
            if vd.state == "fail":
                headline = (f"<strong>FAIL</strong>: the CWC lies below its reference curve at {n_fail} of "
                            f"{_count(n_cmp, 'compared point')}{where}.")
            elif vd.state == "open":
                headline = (f"<strong>NOT ESTABLISHED</strong>: {_count(len(vd.without_result), 'point')} without a "
                            f"result; {_count(n_cmp, 'compared point')} on or above the reference curve{where}.")
            else:
                headline = (f"<strong>PASS</strong>: the CWC lies on or above its reference curve at "
                            f"{'the' if n_cmp == 1 else 'all'} {_count(n_cmp, 'compared point')}{where}.")
            if vd.illustrative_curves:
                headline += " <em>Against an illustrative curve: no normative meaning.</em>"
        body = [f'<p id="verdict-summary" class="headline">{headline}</p>', warning_list(self.warnings())]
        body.append(f'<p id="decision-rule">Decision rule: {esc(self.decision_rule_text())}</p>')
        straddling = [p for c in vd.curves for p in c.compared if p.row.get("straddles_reference") == "yes"]
        if straddling:
            body.append("<p><strong>The confidence interval straddles the reference curve</strong> at "
                        + ", ".join(f"{format_value(p.train_speed_kmh)} km/h (a_q = {format_value(p.a_q_ms2)} m/s²)"
                                    for p in straddling)
                        + ": the verdict there depends on the decision rule.</p>")
        rows = []
        for c in vd.curves:
            w = c.worst
            lower = c.worst_lower_bound
            tag = badge("illustrative", "warn") if c.curve.illustrative else badge("not marked illustrative", "info")
            state = (badge("fail", "fail") if c.failed else badge("pass", "pass") if c.compared
                     else badge("not comparable", "warn") if c.not_comparable else badge("–", "info"))
            row = [f"{esc(c.curve.name)} {tag}", esc(format_value(c.curve.a_q_ms2)),
                   esc(format_value(c.curve.wind_angle_deg)), str(len(c.compared)), str(len(c.passed)),
                   str(len(c.failed)), "–" if w is None else _margin_at(w.margin_ms, w)]
            if self.stochastic:
                row.append("–" if lower is None else _margin_at(lower[1], lower[0]))
            rows.append(row + [str(len(c.not_comparable)), str(len(c.outside)), str(len(c.without_result)), state])
        if rows:
            headers = ["reference curve", "a_q [m/s²]", "wind angle [deg]", "compared", "on or above", "below",
                       "minimum margin [m/s]"]
            if self.stochastic:
                headers.append("minimum margin of the confidence interval's lower bound [m/s]")
            body.append(table(headers + ["not comparable", "outside its speed range", "without result", "verdict"],
                              rows, cls="num",
                              caption="The CWC against each reference curve (margin = u_cr − u_ref, from cwc.csv"
                                      + ("; u_cr is the mean over the realisations)" if self.stochastic else ")")))
        for c in vd.curves:
            if c.not_comparable:
                body.append(f"<p><strong>Not comparable</strong> with “{esc(c.curve.name)}”: "
                            f"{_count(len(c.not_comparable), 'point')}; {esc(c.not_comparable_reason)}.</p>")
        if vd.not_compared:
            pairs = sorted({(p.a_q_ms2, p.wind_angle_deg) for p in vd.not_compared})
            body.append("<p>Not compared (no reference curve for a_q and wind angle, or outside its speed range): "
                        + ", ".join(f"a_q = {format_value(a)} m/s², {format_value(b)} deg" for a, b in pairs)
                        + f" ({len(vd.not_compared)} points).</p>")
        if vd.without_result:
            body.append(table(["train speed [km/h]", "a_q [m/s²]", "status", "reason"],
                              [[esc(p.row.get("train_speed_kmh")), esc(p.row.get("a_q_ms2")),
                                f"<strong>{esc(p.status)}</strong>", esc(p.reason)] for p in vd.without_result],
                              caption="Points without a valid critical wind speed, and why"))
        else:
            body.append("<p>Every point has a valid critical wind speed.</p>" if self.f.points else
                        "<p>The run wrote no points.</p>")
        return section("verdict", "Verdict", "".join(body), cls=f"verdict {vd.state}")

    def results_section(self) -> str:
        f = self.f
        body = []
        if "cwc.png" in f.figures:
            body.append(self.figure(f.figures["cwc.png"].read_bytes(), "The characteristic wind curve with its "
                               "reference curves (cwc.png as the run wrote it).", "characteristic wind curve",
                               "fig-cwc"))
        elif f.points:
            from assessment.plots.cwc import plot_cwc
            result = SimpleNamespace(points=f.points, references=self.references,
                                     wind_speed_definition=f.wind_speed_definition, confidence=self.ci_level,
                                     run_id=f.run.get("run_id", ""), vehicle=f.vehicle.get("name", ""))
            body.append(self.figure(figure_png(plot_cwc(result)), "The characteristic wind curve with its reference "
                               "curves, drawn by the report from cwc.csv (the run wrote no cwc.png).",
                               "characteristic wind curve", "fig-cwc"))
        body.append(f"<p>Critical wind speed: {self.v(f.wind_speed_definition, 'wind_speed_definition')}. "
                    "Values as written in cwc.csv (6 significant digits).</p>" if f.points else
                    "<p>No cwc.csv.</p>")
        columns = [("train_speed_kmh", "train speed [km/h]"), ("a_q_ms2", "a_q [m/s²]"),
                   ("wind_angle_deg", "wind angle [deg]"), ("critical_wind_speed_ms", "u_cr [m/s]")]
        if self.stochastic:
            level = f"{100 * self.ci_level:g} % " if math.isfinite(self.ci_level) else ""
            columns += [("ci_low_ms", f"{level}CI low [m/s]"), ("ci_high_ms", f"{level}CI high [m/s]"),
                        ("realisations", "realisations")]
        columns += [("max_unloading", "dQ/Q0 at u_cr"), ("critical_running_gear", "critical running gear"),
                    ("evaluations", "model evaluations"), ("reference_wind_speed_ms", "reference [m/s]"),
                    ("margin_ms", "margin [m/s]"), ("verdict", "verdict"), ("status", "status"), ("reason", "reason")]
        rows = [[self._result_cell(p, key) for key, _ in columns] for p in f.points]
        if rows:
            body.append(table([h for _, h in columns], rows, cls="num points", caption="Points of the CWC (cwc.csv)"))
        if f.realisations:
            rcols = ["train_speed_kmh", "a_q_ms2", "realisation", "critical_wind_speed_ms", "max_unloading", "status",
                     "critical_running_gear", "evaluations", "reason"]
            body.append(table(["train speed [km/h]", "a_q [m/s²]", "realisation", "u_cr [m/s]", "dQ/Q0",
                               "status", "critical running gear", "evaluations", "reason"],
                              [[esc(p.row.get(c, "")) for c in rcols] for p in f.realisations], cls="num",
                              caption="Critical mean wind speed of each realisation (realisations.csv)"))
        return section("results", "Characteristic wind curve", "".join(body))

    @staticmethod
    def _result_cell(p, key: str) -> str:
        text = esc(p.row.get(key, ""))
        if key == "verdict" and text:
            return badge(text, "pass" if text == "pass" else "fail")
        if key == "status" and text != "ok":
            return f"<strong>{text}</strong>"
        return text

    def time_history_section(self) -> str:
        f = self.f
        items = f.time_histories
        if not items:
            return section("time-histories", "Time histories", "<p>The run wrote no time histories (they are "
                           "written with <code>--time-histories</code>, on transient paths).</p>")
        shown, missing = [], []
        for th in items:
            if th.png is None:
                missing.append(th)
                continue
            if len(shown) >= self.max_time_histories:
                missing.append(th)
                continue
            what = (f"v = {format_value(th.train_speed_kmh)} km/h, a_q = {format_value(th.a_q_ms2)} m/s²"
                    + ("" if th.realisation is None else f", realisation {th.realisation}"))
            shown.append(self.figure(th.png.read_bytes(), f"{what}: wind at the running gears (top), wheel forces and "
                                f"filtered unloading (bottom) at the critical wind speed ({th.png.name}).",
                                f"time histories {what}"))
        body = [f"<p>{len(items)} time histories; the figures show the run (gust or realisation) with the largest "
                "filtered unloading at the point's critical wind speed.</p>", '<div class="figs">', *shown, "</div>"]
        if missing:
            body.append("<p>Not shown here (" + ("no figure written" if any(t.png is None for t in missing) else
                        f"more than {self.max_time_histories}") + "): "
                        + ", ".join(f"<code>{esc(t.csv.name)}</code>" for t in missing) + ".</p>")
        return section("time-histories", "Time histories", "".join(body))

    def stochastic_section(self) -> str:
        f = self.f
        body = []
        if "wind_spectra.png" in f.figures:
            body.append(self.figure(f.figures["wind_spectra.png"].read_bytes(), "Cooper spectra of the wind at the "
                               "run's largest train speed with the run's turbulence parameters (wind_spectra.png; seed "
                               "Fig. 5).", "wind spectra"))
        if "admittance.png" in f.figures:
            body.append(self.figure(f.figures["admittance.png"].read_bytes(), "Aerodynamic admittance of eq. (7) for "
                               "illustrative parameter triples, as the run wrote it (admittance.png; seed Fig. 6). "
                               "The run's own parameters follow.", "admittance, illustrative triples"))
        own = self._own_admittance_figure()
        if own:
            body.append(own)
        if not body:
            body.append("<p>The run wrote no spectra or admittance figures (<code>--no-plot</code>).</p>")
        return section("stochastic-wind", "Stochastic wind: spectra and admittance", '<div class="figs">'
                       + "".join(body) + "</div>")

    def _own_admittance_figure(self) -> str:
        data = self.f.scenario.get("admittance")
        ok = [p for p in self.f.points if p.status == "ok" and math.isfinite(p.critical_wind_speed_ms)]
        if not isinstance(data, dict) or not ok:
            return ""
        from assessment.plots.wind import plot_admittance
        from wind.admittance import AdmittanceParameters
        from wind.relative import relative_wind
        from wind.units import deg_to_rad, kmh_to_ms
        p = ok[0]
        _, yaw = relative_wind(kmh_to_ms(p.train_speed_kmh), p.critical_wind_speed_ms, deg_to_rad(p.wind_angle_deg))
        params = {}
        try:
            for name, entry in data.items():
                if isinstance(entry, dict):
                    params[name] = AdmittanceParameters(**entry)
        except (TypeError, ValueError):
            return ""
        fig = plot_admittance(params, yaw_angle_rad=float(yaw))
        fig.axes[0].set_title("this run's admittance per load component")
        return self.figure(figure_png(fig), "The run's admittance |X|² per load component (scenario.admittance), drawn "
                      f"by the report at the mean yaw angle {math.degrees(float(yaw)):.1f} deg of the first point "
                      f"(v = {format_value(p.train_speed_kmh)} km/h at its critical wind speed).",
                      "admittance of this run")

    def _label_cell(self, notes: dict, rel: str, value, file_data, file_ok: bool) -> tuple:
        """(label HTML, note HTML) of one vehicle value from the file's comments."""
        if not file_ok:
            return badge("unknown: file gone", "warn"), ""
        keys = _keys(rel)
        found, now = lookup(file_data, keys)
        note = notes.get(rel)
        item_notes = [notes.get(f"{rel}[{i}]") for i in range(len(value))] if isinstance(value, list) else []
        comment = ""
        if note and note.comment and not note.inherited_from:
            comment = esc(note.comment)
        elif note and note.inherited_from:
            parent = notes.get(note.inherited_from)
            comment = (f'<span class="note">label of <code>{esc(note.inherited_from)}</code>: '
                       f"{esc(parent.comment if parent else '')}</span>")
        if found and not same_value(now, value):
            comment += f' {badge("file now: " + format_value(now), "warn")}'
        if not found:
            return badge("not in the file: tool default", "info"), comment
        if item_notes and all(n and n.flags for n in item_notes) and len({n.flags for n in item_notes}) > 1:
            return " ".join(f"[{i}] " + _flag_badges(n.flags) for i, n in enumerate(item_notes)), comment
        if note and note.flags:
            return _flag_badges(note.flags), comment
        return badge("not labelled", "info"), comment

    def vehicle_section(self) -> str:
        f = self.f
        data = f.vehicle
        name = f.inputs.get("vehicle_file", "")
        file_ok = bool(name) and Path(name).is_file()
        notes = read_notes(name) if file_ok else {}
        file_data = _read(name) if file_ok else {}
        legend = flag_legend(file_data.get("source", "") if file_ok else data.get("source", ""))
        head = [("file", self.file_cell("vehicle_file", "vehicle"))]
        head += [(k, self.cell(data[k], f"vehicle.{k}")) for k in VEHICLE_HEADER if k in data]
        body = [definition_list(head)]
        if file_ok:
            body.append("<p>Labels and comments are read from the vehicle file named above: "
                        + " ".join(f"{badge('[' + k + ']', _flag_kind(k))} {esc(v)}" for k, v in legend.items())
                        + ("" if legend else "no label legend in its <code>source</code>.") + "</p>")
        else:
            state = self.file_state("vehicle", name)[1]
            body.append('<ul class="warnings"><li class="warn">The vehicle file named in inputs.yaml is '
                        f"{esc(state.replace('no longer exists', 'gone'))}: the values below are the run's "
                        "(inputs.yaml); their labels [A] / [G] cannot be read (they are comments in the "
                        "file).</li></ul>")
        counts = self.vehicle_counts
        rows = []
        cls = _record_class("vehicle")
        for keys, value in field_rows({k: v for k, v in data.items() if k not in VEHICLE_HEADER}):
            rel, path = _path(keys), "vehicle." + _path(keys)
            unit, meaning = field_info(cls, keys)
            label, comment = self._label_cell(notes, rel, value, file_data, file_ok)
            in_file = lookup(file_data, keys)[0]
            for i in range(len(value)) if isinstance(value, list) and value else [None]:
                counts[_leaf_label(notes, rel, i, in_file, file_ok)] += 1
            rows.append([f'<code class="path">{esc(rel)}</code>', self.cell(value, path), esc(unit), esc(meaning),
                         label, comment])
        summary = ", ".join(f"{n} {k}" for k, n in sorted(counts.items()))
        body.append(f"<p>Values: {esc(summary)}.</p>")
        body.append(table(["parameter", "value", "unit", "meaning", "label", "comment in the file"], rows,
                          cls="num", caption="Vehicle data as the run used it (inputs.yaml)",
                          widths=(21, 12, 7, 23, 15, 22)))
        return section("vehicle", "Inputs: vehicle", "".join(body))

    def aerodynamics_section(self) -> str:
        data = self.f.aerodynamics
        yaw = data.get("yaw_angle_deg") or []
        columns = [k for k, v in data.items() if k != "yaw_angle_deg" and isinstance(v, list) and len(v) == len(yaw)]
        head = [("file", self.file_cell("aerodynamics_file", "aerodynamics"))]
        for k, v in data.items():
            if k in columns or k == "yaw_angle_deg":
                continue
            shown = self.cell(v, f"aerodynamics.{k}")
            if k == "illustrative" and v is True:
                shown += " " + badge("illustrative: not measured", "warn")
            head.append((k, shown))
        cls = _record_class("aerodynamics")
        rows = [[self.v(y, f"aerodynamics.yaw_angle_deg[{i}]")] + [self.v(data[c][i], f"aerodynamics.{c}[{i}]")
                                                                    for c in columns] for i, y in enumerate(yaw)]
        units = {c: field_info(cls, [c])[0] for c in ["yaw_angle_deg", *columns]}
        body = definition_list(head) + table([f"yaw angle [{units['yaw_angle_deg'] or 'deg'}]"] + columns, rows,
                                             cls="num", caption="Aerodynamic coefficients over the yaw angle")
        return section("aerodynamics", "Inputs: aerodynamic coefficients", body)

    def _origin(self, keys, value, file_data, file_ok: bool, changed: bool) -> str:
        if not file_ok:
            return badge("unknown: file gone", "warn")
        found, in_file = lookup(file_data, keys)
        if found and same_value(in_file, value):
            return badge("scenario file", "source")
        if found:
            why = "the file changed since the run" if changed else "command line"
            return badge(f"{why} (file: {format_value(in_file)})", "warn")
        has_default, default = default_of(_record_class("scenario"), keys)
        if has_default and same_value(default, value):
            return badge("tool default", "assumption")
        return badge("command line", "warn")

    def scenario_section(self) -> str:
        data = self.f.scenario
        name = self.f.inputs.get("scenario_file", "")
        file_data, file_ok, changed = self.scenario_file
        notes = read_notes(name) if file_ok else {}
        head = [("file", self.file_cell("scenario_file", "scenario"))]
        for k in SCENARIO_HEADER:
            if k not in data:
                continue
            shown = self.cell(data[k], f"scenario.{k}")
            if k in ("standard_edition", "reference_curve_source") and not data[k]:
                shown += " " + badge("not declared", "warn")
            head.append((k, shown))
        rows = []
        cls = _record_class("scenario")
        for keys, value in field_rows({k: v for k, v in data.items() if k not in SCENARIO_HEADER + SCENARIO_GROUPS}):
            unit, meaning = field_info(cls, keys)
            note = notes.get(_path(keys))
            rows.append([f'<code class="path">{esc(_path(keys))}</code>', self.cell(value, "scenario." + _path(keys)),
                         esc(unit), esc(meaning), self._origin(keys, value, file_data, file_ok, changed),
                         esc(note.comment) if note and note.comment else ""])
        body = (definition_list(head) + "<p>Origin: <em>scenario file</em> (as written there), <em>tool default</em> "
                "(not in the file: the record's default), <em>command line</em> (an option of the run changed it).</p>"
                + table(["parameter", "value", "unit", "meaning", "origin", "comment in the file"], rows, cls="num",
                        caption="What was computed, the search and the solver (inputs.yaml)",
                        widths=(21, 13, 7, 32, 13, 14)))
        return section("scenario", "Inputs: scenario", body)

    def reference_section(self) -> str:
        curves = self.f.inputs.get("reference_curves") or []
        if not curves:
            return section("reference-curves", "Inputs: reference curves", "<p>The run had no reference curve.</p>")
        body = []
        for i, data in enumerate(curves):
            role = f"reference_{i}"
            head = [("file", self.file_cell(f"reference_files[{i}]", role))]
            for k, v in data.items():
                if k in ("train_speed_kmh", "wind_speed_ms"):
                    continue
                shown = self.cell(v, f"reference_curves[{i}].{k}")
                if k == "illustrative":
                    shown += " " + (badge("illustrative: NOT the TSI values", "warn") if v else
                                    badge("not marked illustrative by its file", "info"))
                head.append((k, shown))
            speeds, winds = data.get("train_speed_kmh") or [], data.get("wind_speed_ms") or []
            rows = [[self.v(s, f"reference_curves[{i}].train_speed_kmh[{j}]"),
                     self.v(winds[j], f"reference_curves[{i}].wind_speed_ms[{j}]") if j < len(winds) else ""]
                    for j, s in enumerate(speeds)]
            body.append(f"<h3>{esc(data.get('name', f'curve {i}'))}</h3>" + definition_list(head)
                        + table(["train speed [km/h]", "reference wind speed [m/s]"], rows, cls="num"))
        return section("reference-curves", "Inputs: reference curves", "".join(body))

    def constants_section(self) -> str:
        f, run = self.f, self.f.run
        wind = f.scenario.get("wind_model", run.get("wind_model", ""))
        body = []
        try:
            from assessment.settings.wind_models import wind_model
            label = wind_model(wind).label
        except ValueError:
            label = "a wind model this tool version does not know"
        body.append(definition_list([
            ("wind model", f"{self.v(wind, 'scenario.wind_model')} ({esc(label)})"),
            ("critical wind speed refers to", self.rv(run.get("wind_speed_definition"), "wind_speed_definition")
             if "wind_speed_definition" in run else "–"),
            ("solution path", self.v(f.scenario.get("solver", {}).get("method"), "scenario.solver.method")),
        ]))
        constants = run.get("constants") or {}
        rows = []
        for key, value in constants.items():
            if key == "source":
                continue
            src = CONSTANT_INPUTS.get(key, "")
            unit = field_info(_record_class(src.split(".")[0]), _keys(src)[1:])[0] if src else ""
            rows.append([f"<code>{esc(key)}</code>", self.rv(value, f"constants.{key}"), esc(unit),
                         f"<code>{esc(src)}</code>" if src else "–"])
        source = constants.get("source", "")
        body.append("<h3>Physical constants and the criterion</h3>"
                    + f"<p>Source: {self.rv(source, 'constants.source')} {_assumption_badge(source)}</p>"
                    + table(["constant", "value", "unit", "input it comes from"], rows, cls="num"))
        if "unsteady_constants" in run and run["unsteady_constants"] is None:
            body.append(f"<p>run.json records the unsteady constants as {self.rv(None, 'unsteady_constants')}: the "
                        f"{esc(wind)} wind model does not use them. inputs.yaml holds them all the same; they follow "
                        "for completeness.</p>")
        for group, title, used_by in CONSTANT_GROUPS:
            data = f.scenario.get(group)
            if not isinstance(data, dict):
                continue
            body.append(self._constant_group(group, title, used_by, data, wind))
        return section("constants", "Wind model and constants", "".join(body))

    def _constant_group(self, group: str, title: str, used_by: str, data: dict, wind: str) -> str:
        if group == "filter":
            used = (self.f.scenario.get("solver") or {}).get("method") == "transient"
        else:
            used = wind in USED_BY.get(group, ())
        state = badge("used by this run", "pass") if used else badge("not used by this run", "info")
        file_data, file_ok, changed = self.scenario_file
        cls = _record_class("scenario")
        parts = [f"<h3>{esc(title)} {state}</h3><p class=\"note\">Applies to {esc(used_by)}.</p>"]
        if group == "admittance":
            components = [k for k, v in data.items() if isinstance(v, dict)]
            fields = list(dict.fromkeys(k for c in components for k in data[c]))
            rows = [[f"<code>{esc(c)}</code>"] + [self.v(data[c].get(k), f"scenario.admittance.{c}.{k}") if k in data[c]
                                                   else "" for k in fields] for c in components]
            parts.append(table(["component"] + fields, rows, cls="num"))
            data = {k: v for k, v in data.items() if k not in components}
        source = data.get("source")
        if source is not None:
            parts.append(f"<p>Source: {self.v(source, f'scenario.{group}.source')} {_assumption_badge(source)}</p>")
        rows = []
        for keys, value in field_rows({k: v for k, v in data.items() if k != "source"}, (group,)):
            unit, meaning = field_info(cls, keys)
            rows.append([f'<code class="path">{esc(_path(keys))}</code>', self.cell(value, "scenario." + _path(keys)),
                         esc(unit), esc(meaning), self._origin(keys, value, file_data, file_ok, changed)])
        if rows:
            parts.append(table(["parameter", "value", "unit", "meaning", "origin"], rows, cls="num",
                               widths=(25, 12, 7, 42, 14)))
        return "".join(parts)

    def assumptions_section(self) -> str:
        f = self.f
        items = []
        counts = self.vehicle_counts
        if counts:
            items.append("Vehicle values: " + ", ".join(f"{n} {esc(k)}" for k, n in sorted(counts.items()))
                         + " (labels from the vehicle file, see Inputs: vehicle); [A] marks the project's "
                         "assumptions.")
        if f.aerodynamics.get("illustrative") is True:
            items.append("Aerodynamic coefficients: illustrative, not measured (<code>illustrative: true</code>).")
        for curve in self.references:
            if curve.illustrative:
                items.append(f"Reference curve “{esc(curve.name)}”: illustrative, NOT the TSI values.")
        sources = [("constants", (f.run.get("constants") or {}).get("source", ""))]
        sources += [(g, (f.scenario.get(g) or {}).get("source", "")) for g in SCENARIO_GROUPS]
        sources += [(f"admittance.{c}", v.get("source", "")) for c, v in (f.scenario.get("admittance") or {}).items()
                    if isinstance(v, dict)]
        flagged = [(g, s) for g, s in sources if s and mentions_assumption(s)]
        if flagged:
            items.append("Constants whose source names assumptions: " + "; ".join(
                f"<code>{esc(g)}</code>" for g, _ in flagged) + " (sources quoted under Wind model and constants).")
        file_data, file_ok, _ = self.scenario_file
        if file_ok:
            groups = {}
            for keys, _ in field_rows({k: v for k, v in f.scenario.items() if k not in SCENARIO_HEADER}):
                total, default = groups.get(keys[0], (0, []))
                if not lookup(file_data, keys)[0]:
                    default.append(_path(keys))
                groups[keys[0]] = (total + 1, default)
            listed = [(f"<code>{esc(g)}</code> (all {n} values)" if len(d) == n and n > 1 else
                       ", ".join(f"<code>{esc(p)}</code>" for p in d)) for g, (n, d) in groups.items() if d]
            if listed:
                items.append("Scenario values that are the tool's defaults (not in the scenario file): "
                             + "; ".join(listed) + ".")
        edition = f.scenario.get("standard_edition")
        items.append(f"Standard edition declared: {esc(edition)}." if edition else
                     "Standard edition: not declared.")
        items.append("Normative values: the project holds none of EN 14067-6 or of the TSI. Sources reading "
                     "“EN 14067-6 … as quoted by Heckmann &amp; Grether” are second-hand quotations, not checked "
                     "against the standard; enter the values of the edition you assess to.")
        body = "<ul>" + "".join(f"<li>{i}</li>" for i in items) + "</ul>"
        return section("assumptions", "What is assumed rather than normative", body)

    def provenance_section(self) -> str:
        f, run = self.f, self.f.run
        rv = self.rv
        command = run.get("command") or []
        command_html = " ".join((f'"{rv(a, f"command[{i}]")}"' if (" " in a or not a) else rv(a, f"command[{i}]"))
                                for i, a in enumerate(command))
        items = []
        for key, label in (("tool", "tool"), ("tool_version", "tool version"), ("exudyn_version", "Exudyn"),
                           ("python", "Python"), ("numpy", "numpy"), ("scipy", "scipy"), ("platform", "platform"),
                           ("contact_backend", "wheel-rail contact law")):
            if key in run:
                items.append((label, rv(run[key], key)))
        for key, value in (run.get("machine") or {}).items():
            items.append((f"machine {key}", rv(value, f"machine.{key}")))
        items.append(("command line", f"<code>{command_html}</code>"))
        for key, label in (("run_id", "run identifier"), ("vehicle", "vehicle (its file's name)"),
                           ("working_directory", "working folder"), ("finished_utc", "finished (UTC)"),
                           ("inputs_sha256", "inputs (SHA-256 of every input record)")):
            if key in run:
                items.append((label, rv(run[key], key)))
        if "implausible_inputs" in run:
            implausible = run["implausible_inputs"] or []
            shown = "; ".join(f"{rv(w.get('key'), f'implausible_inputs[{i}].key')}: "
                              f"{rv(w.get('message'), f'implausible_inputs[{i}].message')}"
                              for i, w in enumerate(implausible) if isinstance(w, dict))
            items.append(("vehicle values outside the plausibility envelope",
                          shown or rv(implausible, "implausible_inputs")))
        for key, label in (("complete", "complete"), ("wall_time_s", "wall time [s]"), ("executor", "executor"),
                           ("jobs", "worker processes"),
                           ("point_timeout_s", "point timeout [s]"), ("points", "points"),
                           ("failed_points", "points without result"), ("model_evaluations", "model evaluations"),
                           ("windowed_evaluations", "of them rerun in windows"),
                           ("retried_evaluations", "of them repeated with a smaller time step")):
            if key in run:
                items.append((label, rv(run[key], key)))
        sweep = run.get("sweep")
        if isinstance(sweep, dict):
            items.append(("sweep", ", ".join(f"{esc(k)} {rv(v, f'sweep.{k}')}" for k, v in sweep.items())))
        elif "sweep" in run:
            items.append(("sweep", rv(sweep, "sweep")))
        unsteady = f.scenario.get("unsteady") or {}
        if self.stochastic:
            seed = self.v(unsteady.get("seed"), "scenario.unsteady.seed")
            count = self.v(unsteady.get("realisations"), "scenario.unsteady.realisations")
            items.append(("random seed", f"{seed}: realisation k uses SeedSequence(seed).spawn; {count} realisations "
                          "per point"))
        else:
            items.append(("random seed", "none used (deterministic wind model)"))
        for key in ("standard_edition", "reference_curve_source"):
            value = f.scenario.get(key)
            items.append((key.replace("_", " ") + " (declared)",
                          esc(value) if value else badge("not declared", "warn")))
        body = [definition_list(items)]
        rows = []
        roles = {"vehicle": "vehicle_file", "aerodynamics": "aerodynamics_file", "scenario": "scenario_file"}
        for role, entry in self.files.items():
            entry = entry or {}
            in_inputs = roles.get(role) or (f"reference_files[{role.split('_')[-1]}]" if role.startswith("reference_")
                                            else "")
            found, name = lookup(f.inputs, _keys(in_inputs)) if in_inputs else (False, None)
            paths = [f"run.input_files_sha256.{role}.file"]
            if found and name == entry.get("file") and in_inputs not in self.page.shown:
                paths.insert(0, in_inputs)
            kind, state = self.file_state(role, entry.get("file"))
            rows.append([esc(role), f"<code>{self.page.value(entry.get('file'), *paths)}</code>",
                         f'<span class="hash">{rv(entry.get("sha256"), f"input_files_sha256.{role}.sha256")}</span>',
                         badge(state, kind)])
        body.append(table(["input", "file", "sha256 at the run", "now"], rows, caption="Input files"))
        from assessment.io.outputs import RUN_FILE
        read = [(name, f.file_sha256(name)) for name in ("cwc.csv", "realisations.csv", "inputs.yaml", RUN_FILE)]
        body.append(f'<p class="note">This report was written {esc(_now())} by crosswind-cwc {esc(TOOL_VERSION)}'
                    " from the run's files " + ", ".join(f"<code>{esc(n)}</code> (sha256 <span class=\"hash\">"
                                                         f"{esc(h)}</span>)" for n, h in read if h) + ".</p>")
        return section("provenance", "Provenance", "".join(body))

    def other_values_section(self) -> str:
        rows = []
        for path, value in leaves(self.f.inputs):
            if path and path not in self.page.shown:
                rows.append([f'<code class="path">{esc(path)}</code>', self.page.value(value, path)])
        for path, value in leaves(self.f.run, "run"):
            if path not in self.page.shown:
                rows.append([f'<code class="path">{esc(path)}</code>', self.page.value(value, path)])
        body = ("<p>Values of inputs.yaml and run.json not shown in the sections above.</p>"
                + table(["key path", "value"], rows) if rows else
                "<p>None: every value of inputs.yaml and run.json is shown in the sections above.</p>")
        return section("other-values", "Other recorded values", body)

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


def _count(n: int, noun: str) -> str:
    return f"{n} {noun}" + ("" if n == 1 else "s")


def _is_shipped(name: str) -> bool:
    """Whether a file is one of the inputs shipped with the tool (assessment/data)."""
    from assessment.settings.resources import data_dir
    try:
        return Path(name).resolve().is_relative_to(data_dir().resolve())
    except (OSError, ValueError):
        return False


def _margin_at(margin: float, point) -> str:
    return f"{format_number(margin)} at {esc(point.row.get('train_speed_kmh'))} km/h"


def _title_of(section_html: str) -> str:
    start = section_html.index("<h2>") + 4
    import html as _html
    return _html.unescape(section_html[start:section_html.index("</h2>", start)])


def _keys(path: str) -> list:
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


def _read(path) -> dict:
    try:
        return read_yaml(path)
    except InputError:
        return {}


def _flag_kind(flag: str) -> str:
    return "assumption" if flag == ASSUMPTION_FLAG else "source"


def _flag_word(flag: str) -> str:
    return f"[{flag}] {FLAG_WORDS.get(flag, 'source')}"


def _leaf_label(notes: dict, rel: str, index, in_file: bool, file_ok: bool) -> str:
    """What one value (or list item) is labelled: assumption, [G], ..., not labelled, tool default, unknown."""
    if not file_ok:
        return "unknown (file gone)"
    if not in_file:
        return "tool default (not in the file)"
    note = (notes.get(f"{rel}[{index}]") if index is not None else None) or notes.get(rel)
    flags = set(note.flags) if note else set()
    if len(flags) == 1:
        return _flag_word(flags.pop())
    return "mixed labels" if flags else "not labelled"


def _flag_badges(flags) -> str:
    return " ".join(badge(f"[{f}] {FLAG_WORDS.get(f, 'source')}", _flag_kind(f)) for f in dict.fromkeys(flags))


def _assumption_badge(text: str) -> str:
    return badge("names assumptions", "assumption") if mentions_assumption(text) else ""


def _file_time(path: Path) -> str:
    try:
        stamp = path.stat().st_mtime
    except OSError:
        return "at an unknown time"
    return _dt.datetime.fromtimestamp(stamp, _dt.timezone.utc).strftime("%Y-%m-%d %H:%M UTC") + " (file time)"


def _now() -> str:
    return _dt.datetime.now(_dt.timezone.utc).strftime("%Y-%m-%d %H:%M UTC")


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
