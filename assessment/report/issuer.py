"""Who issues a report, and how it is identified: the items ISO/IEC 17025:2017 sec. 7.8.2.1 asks of a report.

A test laboratory issues a report with a unique identification on every page, page numbers with the
total, the laboratory's name and address, the customer, the persons who wrote and authorised it, the
dates, the method (here: the decision rule, the standard's edition the user declares, the software and
its version) and the statement that the results relate only to the items tested (here: the inputs
listed). The tool cannot know who issues a report: :class:`ReportIssuer` holds those fields, read from a
small YAML file (``run_cwc.py report --issuer FILE``) or given as options; a field left empty is shown as
"not given", never left out, so that a missing signature is seen.

:func:`identification` renders the block at the top of the report, :func:`print_page_style` the running
header and footer of the printed pages (CSS page-margin boxes: the identifier at the top, "page x of y"
at the bottom), :func:`end_marker` the line that marks the report's end.
"""
from __future__ import annotations

import datetime as _dt
from dataclasses import dataclass, fields, replace

from assessment.report.page import esc
from wind.records import load_record, spec

NOT_GIVEN = "not given"
"""What an empty issuer field shows."""
NOT_DECLARED = "not declared"
"""What an empty ``standard_edition`` shows."""
SCOPE_STATEMENT = ("The results relate only to the inputs listed in this report (the vehicle, coefficient, scenario "
                   "and reference-curve files identified by their SHA-256 under Provenance) and to the models and "
                   "settings stated here; they describe no other vehicle, condition or variant.")
"""ISO/IEC 17025 sec. 7.8.2.1 l): the results relate only to the items tested."""


@dataclass(frozen=True)
class ReportIssuer:
    """Who issues a report (``run_cwc.py report --issuer FILE``; every field optional)."""

    organisation: str = spec("-", "name of the laboratory or organisation issuing the report", "")
    address: str = spec("-", "its address (where the work was done, if elsewhere: say so here)", "")
    customer: str = spec("-", "name and contact of the customer the assessment is made for", "")
    author: str = spec("-", "who performed the assessment and wrote the report", "")
    approver: str = spec("-", "who authorised the report (name and function)", "")
    approval_date: str = spec("-", "date of the approval (as the approver writes it)", "")
    title: str = spec("-", "the report's title (default: the tool's)", "")

    def with_options(self, **values) -> "ReportIssuer":
        """The record with the fields given (not None) replaced, e.g. by command-line options."""
        return replace(self, **{k: v for k, v in values.items() if v is not None})

    def rows(self) -> list[tuple[str, str]]:
        """(label, text) of every field but the title; an empty one says :data:`NOT_GIVEN`."""
        labels = {"organisation": "Issued by", "address": "Address", "customer": "Customer", "author": "Author",
                  "approver": "Approved by", "approval_date": "Approval date"}
        return [(labels[f.name], getattr(self, f.name).strip() or NOT_GIVEN) for f in fields(self)
                if f.name in labels]


def load_issuer(path) -> ReportIssuer:
    """Read an issuer file strictly (errors name the file and the key)."""
    return load_record(ReportIssuer, path)


def report_identifier(run_id: str, issued: _dt.datetime) -> str:
    """The report's unique identifier: the run's identifier and the report's issue time to the second.

    A run of a version that recorded no identifier is named by its inputs' hash instead
    (``run.json``'s ``inputs_sha256``), passed as ``run_id`` by the caller."""
    return f"{run_id}/R{issued.strftime('%Y%m%dT%H%M%SZ')}"


def _css_string(text: str) -> str:
    """A CSS string literal: quotes and backslashes escaped, no line breaks, and ``<`` ``>`` as CSS escapes (a
    ``</style>`` in a vehicle's name must not end the style sheet)."""
    text = text.replace("\\", "\\\\").replace('"', '\\"').replace("\n", " ")
    return '"' + text.replace("<", "\\3c ").replace(">", "\\3e ") + '"'


def print_page_style(report_id: str, vehicle: str) -> str:
    """The printed pages' running header (report identifier, vehicle) and footer (page x of y)."""
    return ("@page { margin: 18mm 12mm 16mm 12mm;"
            f" @top-left {{ content: {_css_string('Report ' + report_id)}; font-size: 7.5pt; color: #555; }}"
            f" @top-right {{ content: {_css_string(vehicle)}; font-size: 7.5pt; color: #555; }}"
            ' @bottom-right { content: "page " counter(page) " of " counter(pages); font-size: 7.5pt; color: #555; }'
            f" @bottom-left {{ content: {_css_string('crosswind-cwc report ' + report_id)}; font-size: 7.5pt;"
            " color: #555; } }")


def identification(issuer: ReportIssuer, report_id: str, run_id: str, issued: _dt.datetime, *, finished: str,
                   software: str, standard_edition: str, decision_rule: str) -> str:
    """The identification block at the top of the report (HTML)."""
    rows = [("Report identifier", f"<code>{esc(report_id)}</code>"), ("Run identifier", f"<code>{esc(run_id)}</code>"),
            ("Report issued", esc(issued.strftime("%Y-%m-%d %H:%M:%S UTC"))),
            ("Run finished", esc(finished or "not recorded")),
            ("Software", esc(software)),
            ("Standard (as declared)", esc(standard_edition.strip() or NOT_DECLARED)),
            ("Decision rule", esc(decision_rule))]
    rows += [(label, esc(text)) for label, text in issuer.rows()]
    missing = (esc(NOT_GIVEN), esc(NOT_DECLARED))
    items = "".join(f'<dt>{label}</dt><dd class="{"missing" if text in missing else "given"}">{text}</dd>'
                    for label, text in rows)
    return (f'<div class="identification" id="identification"><dl>{items}</dl>'
            f'<p class="scope" id="scope-statement">{esc(SCOPE_STATEMENT)}</p></div>')


def end_marker(report_id: str) -> str:
    """The line that marks the end of the report (ISO/IEC 17025 sec. 7.8.2.1 d)."""
    return f'<p class="end-of-report" id="end-of-report">End of report {esc(report_id)}.</p>'
