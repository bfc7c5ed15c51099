"""The HTML of the reports: escaping, the number rule, values that carry their key path, tables,
embedded figures and the page with its screen and print style sheet.

Everything written into a page passes :func:`esc` (``html.escape``). A page is self-contained: figures
are PNG data URIs, the style sheet is inline, there is no script, and the Content-Security-Policy of
the page forbids loading anything else (a browser refuses, and reports, any other source).
"""
from __future__ import annotations

import base64
import html
import io
import math
import os
from dataclasses import dataclass, field
from pathlib import Path

CONTENT_SECURITY_POLICY = "default-src 'none'; img-src data:; style-src 'unsafe-inline'"
"""Nothing but the page itself, its inline style and data-URI images."""


def esc(text) -> str:
    """``html.escape`` of the text of anything (quotes included)."""
    return html.escape(str(text), quote=True)


def format_value(value) -> str:
    """The text a value of ``inputs.yaml`` or ``run.json`` is shown as (the rule the tests check).

    ``None`` -> ``null``; booleans -> ``true`` / ``false`` (YAML spelling); integers -> their decimal
    digits; floats -> ``format(value, ".12g")``, i.e. up to 12 significant digits without trailing zeros
    (``47800.0`` -> ``47800``, ``1e-05`` -> ``1e-05``, ``96.0395`` -> ``96.0395``), which reproduces every
    number typed with at most 12 significant digits; ``nan``, ``inf``, ``-inf`` as such; strings as they
    are; an empty list ``[]``, an empty mapping ``{}``.

    Parameters
    ----------
    value : None, bool, int, float, str, list or dict
        A leaf of a parsed YAML or JSON file.

    Returns
    -------
    str
        The unescaped text.
    """
    if value is None:
        return "null"
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        if math.isnan(value):
            return "nan"
        if math.isinf(value):
            return "inf" if value > 0 else "-inf"
        return format(value, ".12g")
    if isinstance(value, (list, tuple)) and not value:
        return "[]"
    if isinstance(value, dict) and not value:
        return "{}"
    return str(value)


def format_number(value, digits: int = 2) -> str:
    """A result number for prose (margins, speeds): fixed decimals, a true minus sign, NaN as a dash."""
    if value is None or not math.isfinite(value):
        return "–"
    return f"{value:.{digits}f}".replace("-", "−")


@dataclass
class Page:
    """A report being written: the key paths of the values it shows (``data-path`` attributes).

    Attributes
    ----------
    shown : dict of str to str
        Key path -> the text shown for it (first occurrence).
    """

    shown: dict = field(default_factory=dict)

    def value(self, value, *paths: str, cls: str = "v") -> str:
        """A value as a ``<span>`` naming every key path it shows (one value may stand for equal leaves of
        inputs.yaml and run.json)."""
        text = format_value(value)
        for p in paths:
            self.shown.setdefault(p, text)
        attr = f' data-path="{esc(" ".join(paths))}"' if paths else ""
        kind = " str" if isinstance(value, str) else ""
        return f'<span class="{cls}{kind}"{attr}>{esc(text)}</span>'

    def values(self, items, path: str) -> str:
        """A list of scalars, each item with its own path ``path[i]``."""
        if not items:
            return self.value([], path)
        return "[" + ", ".join(self.value(v, f"{path}[{i}]") for i, v in enumerate(items)) + "]"


def table(headers, rows, cls: str = "", caption: str = "", widths=None) -> str:
    """A table; ``headers`` are plain text (escaped here), cells of ``rows`` are HTML already; ``widths``
    (percentages, one per column) fix the layout."""
    head = "".join(f"<th>{esc(h)}</th>" for h in headers)
    body = "".join("<tr>" + "".join(f"<td>{c}</td>" for c in row) + "</tr>" for row in rows)
    cap = f"<caption>{esc(caption)}</caption>" if caption else ""
    cols = ""
    if widths:
        cls = f"{cls} fixed".strip()
        cols = "<colgroup>" + "".join(f'<col style="width:{float(w):g}%">' for w in widths) + "</colgroup>"
    return (f'<table class="{esc(cls)}">{cap}{cols}<thead><tr>{head}</tr></thead>'
            f"<tbody>{body}</tbody></table>")


def definition_list(items) -> str:
    """``<dl>`` from (term, HTML description) pairs."""
    return "<dl>" + "".join(f"<dt>{esc(t)}</dt><dd>{d}</dd>" for t, d in items) + "</dl>"


def png_data_uri(data: bytes) -> str:
    """A PNG as a data URI."""
    return "data:image/png;base64," + base64.b64encode(data).decode("ascii")


def figure(png: bytes, caption: str, alt: str, figure_id: str = "") -> str:
    """An embedded PNG with its caption (plain text, escaped here)."""
    ident = f' id="{esc(figure_id)}"' if figure_id else ""
    return (f'<figure{ident}><img src="{png_data_uri(png)}" alt="{esc(alt)}">'
            f"<figcaption>{esc(caption)}</figcaption></figure>")


def badge(text: str, kind: str) -> str:
    """A small coloured label (kind: pass, fail, warn, info, assumption, source)."""
    return f'<span class="badge {esc(kind)}">{esc(text)}</span>'


def warning_list(warnings) -> str:
    """The warnings as a list (HTML items); nothing when there are none."""
    if not warnings:
        return ""
    return '<ul class="warnings">' + "".join(f'<li class="warn">{w}</li>' for w in warnings) + "</ul>"


def section(ident: str, title: str, body: str, cls: str = "") -> str:
    """A report section with its heading (``id`` for the table of contents and the print breaks)."""
    extra = f" {esc(cls)}" if cls else ""
    return f'<section id="{esc(ident)}" class="sect{extra}"><h2>{esc(title)}</h2>{body}</section>'


def contents(sections) -> str:
    """The table of contents from (id, title) pairs."""
    links = "".join(f'<li><a href="#{esc(i)}">{esc(t)}</a></li>' for i, t in sections)
    return f'<nav aria-label="contents"><ol>{links}</ol></nav>'


STYLE = """
:root { --ink: #1b1f24; --muted: #57606a; --line: #d0d7de; --pass: #1a7f37; --pass-bg: #e6f4ea;
  --fail: #b42318; --fail-bg: #fdecea; --warn: #8a5a00; --warn-bg: #fff4d6; --info-bg: #eef3f8; }
* { box-sizing: border-box; }
html { -webkit-print-color-adjust: exact; print-color-adjust: exact; }
body { font: 14px/1.45 system-ui, -apple-system, "Segoe UI", Roboto, "Liberation Sans", Arial, sans-serif;
  color: var(--ink); margin: 0 auto; padding: 0.8rem 1.2rem 2rem; max-width: 72rem; }
header.top { border-bottom: 2px solid var(--ink); padding-bottom: 0.3rem; margin-bottom: 0.6rem; }
header.top h1 { font-size: 1.35rem; margin: 0; }
header.top p { margin: 0.15rem 0 0; color: var(--muted); font-size: 0.85em; }
h2 { font-size: 1.15rem; border-bottom: 1px solid var(--line); padding-bottom: 0.15rem; margin: 1.4rem 0 0.5rem; }
h3 { font-size: 1rem; margin: 1rem 0 0.35rem; }
.verdict { border: 2px solid var(--muted); border-radius: 6px; padding: 0.2rem 0.9rem 0.6rem; }
.verdict h2 { border: 0; margin-top: 0.5rem; }
.verdict.pass { border-color: var(--pass); background: var(--pass-bg); }
.verdict.fail { border-color: var(--fail); background: var(--fail-bg); }
.verdict.open, .verdict.incomplete { border-color: var(--warn); background: var(--warn-bg); }
.verdict.info { border-color: var(--muted); background: var(--info-bg); }
.headline { font-size: 1.12em; margin: 0.2rem 0 0.5rem; }
.headline strong { letter-spacing: 0.03em; }
ul.warnings { list-style: none; padding: 0; margin: 0.4rem 0; }
li.warn { background: var(--warn-bg); border-left: 4px solid var(--warn); padding: 0.3rem 0.6rem; margin: 0.25rem 0; }
.verdict li.warn { background: #fffaf0; }
.badge { display: inline-block; border-radius: 3px; padding: 0 0.35em; font-size: 0.85em; font-weight: 600;
  border: 1px solid currentColor; white-space: nowrap; }
.badge.pass, .badge.source { color: var(--pass); }
.badge.fail { color: var(--fail); }
.badge.warn, .badge.assumption { color: var(--warn); }
.badge.info { color: var(--muted); }
nav ol { columns: 3; font-size: 0.85em; margin: 0.6rem 0; padding-left: 1.4rem; }
table { border-collapse: collapse; width: 100%; margin: 0.3rem 0 0.8rem; font-size: 0.82em; }
caption { text-align: left; font-weight: 600; padding: 0.2rem 0; }
th, td { border: 1px solid var(--line); padding: 0.15rem 0.35rem; text-align: left; vertical-align: top; }
th { background: #f0f2f4; }
tbody tr:nth-child(even) { background: #fafbfc; }
td { overflow-wrap: anywhere; }
table.fixed { table-layout: fixed; }
table.num td:not(:first-child) { font-variant-numeric: tabular-nums; }
code, .path { font-family: ui-monospace, "DejaVu Sans Mono", Menlo, Consolas, monospace; font-size: 0.9em; }
.hash { font-family: ui-monospace, "DejaVu Sans Mono", monospace; font-size: 0.85em; word-break: break-all; }
.v { font-variant-numeric: tabular-nums; }
.v.str { white-space: pre-wrap; }
.note { color: var(--muted); font-size: 0.9em; }
dl { display: grid; grid-template-columns: max-content 1fr; gap: 0.1rem 0.8rem; margin: 0.3rem 0 0.8rem; }
dt { font-weight: 600; } dd { margin: 0; overflow-wrap: anywhere; }
figure { margin: 0.5rem 0 1rem; text-align: center; }
figure img { max-width: 100%; height: auto; border: 1px solid var(--line); }
figcaption { font-size: 0.82em; color: var(--muted); margin-top: 0.2rem; }
.figs { display: grid; grid-template-columns: repeat(auto-fit, minmax(22rem, 1fr)); gap: 0.6rem; }
pre { white-space: pre-wrap; overflow-wrap: anywhere; background: #f6f8fa; padding: 0.4rem; font-size: 0.78em; }
.identification dl { margin: 0.2rem 0 0.4rem; font-size: 0.9em; }
.identification dd.missing { color: #9a3412; font-style: italic; }
.scope { font-size: 0.88em; }
.end-of-report { font-weight: 600; color: var(--fg, #111); }
footer { margin-top: 2rem; color: var(--muted); font-size: 0.78em; border-top: 1px solid var(--line); }
@page { size: A4; margin: 14mm 12mm 14mm 12mm; }
@media print {
  body { font-size: 9.5pt; max-width: none; padding: 0; }
  nav { display: none; }
  section.sect { break-before: page; }
  section.verdict { break-before: avoid; }
  h2, h3 { break-after: avoid; }
  figure, tr, li.warn, dl { break-inside: avoid; }
  thead { display: table-header-group; }
  table { font-size: 7.5pt; }
  .badge { white-space: normal; }
  a { color: inherit; text-decoration: none; }
}
"""


def document(title: str, body: str, page_style: str = "") -> str:
    """The whole page: head (charset, content security policy, style sheet and ``page_style``, e.g. the printed
    pages' running header and footer) and ``body`` (HTML)."""
    return ("<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">"
            f'<meta http-equiv="Content-Security-Policy" content="{esc(CONTENT_SECURITY_POLICY)}">'
            '<meta name="viewport" content="width=device-width, initial-scale=1">'
            f"<title>{esc(title)}</title><style>{STYLE}{page_style}</style></head>\n<body>\n{body}\n</body></html>\n")


def figure_png(fig, dpi: int = 110) -> bytes:
    """A matplotlib figure as PNG bytes (the figure is closed)."""
    import matplotlib.pyplot as plt
    buffer = io.BytesIO()
    try:
        fig.savefig(buffer, format="png", dpi=dpi)
    finally:
        plt.close(fig)
    return buffer.getvalue()


def write_page(path, text: str) -> None:
    """Write a page atomically (temporary file, then rename); the folder is created."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.name}.tmp")
    try:
        tmp.write_text(text, encoding="utf-8")
        os.replace(tmp, path)
    finally:
        if tmp.exists():
            tmp.unlink()
