"""The report a laboratory can issue (ISO/IEC 17025:2017 sec. 7.8.2.1): read back from the HTML of a real run.

Checked item by item: a unique report identifier (on the page, in the printed pages' running header, in every
figure's caption, at the end), the run's identifier, page x of y in print (the page-margin rules as the browser
parses them), organisation, address, customer, author and approver (from a file and options; empty ones shown as
"not given"), the statement that the results relate only to the inputs listed, the declared standard edition or
"not declared", the decision rule, the dates and the software version.
"""
import datetime as dt
import html
import json
import re
import shutil

import pytest
import yaml

import run_cwc
from assessment.runs.cwc import new_run_id
from assessment.report.issuer import NOT_DECLARED, NOT_GIVEN, SCOPE_STATEMENT, ReportIssuer, load_issuer
from assessment.report.run_folder import read_run
from assessment.report.run_report import RunReport
from assessment.settings.version import TOOL_VERSION
from tests.report.page_check import parse
from wind.records import InputError

ISSUED = dt.datetime(2026, 12, 25, 9, 30, 5, tzinfo=dt.timezone.utc)


def _identification(html_text: str) -> dict:
    """The identification block's <dt>/<dd> pairs (tags inside removed, entities decoded)."""
    block = re.search(r'<div class="identification" id="identification">(.*?)</div>', html_text, re.S)
    assert block, "no identification block"
    return {html.unescape(re.sub("<[^>]+>", "", k)): html.unescape(re.sub("<[^>]+>", "", v))
            for k, v in re.findall(r"<dt>(.*?)</dt><dd[^>]*>(.*?)</dd>", block.group(1), re.S)}


@pytest.fixture(scope="module")
def issued_report(steady_run):
    issuer = ReportIssuer(organisation="Example Test Lab GmbH", address="1 Track Road, Example Town",
                          author="A. Engineer", approver="B. Approver (head of laboratory)")
    return RunReport(read_run(steady_run), issuer=issuer, issued=ISSUED).build()


def test_identifiers_dates_software_and_the_issuer(issued_report, steady_run):
    run = json.loads((steady_run / "run.json").read_text())
    assert re.fullmatch(r"CWC-\d{8}T\d{6}Z-[0-9a-f]{8}", run["run_id"])
    report_id = f"{run['run_id']}/R20261225T093005Z"
    page = parse(issued_report)
    ident = _identification(issued_report)
    assert ident["Report identifier"] == report_id and ident["Run identifier"] == run["run_id"]
    assert ident["Report issued"] == "2026-12-25 09:30:05 UTC" and ident["Run finished"] == run["finished_utc"]
    assert f"crosswind-cwc {TOOL_VERSION}" in ident["Software"] and run["exudyn_version"] in ident["Software"]
    assert ident["Issued by"] == "Example Test Lab GmbH" and ident["Address"] == "1 Track Road, Example Town"
    assert ident["Author"] == "A. Engineer" and ident["Approved by"] == "B. Approver (head of laboratory)"
    assert ident["Customer"] == NOT_GIVEN and ident["Approval date"] == NOT_GIVEN    # shown empty, not left out
    assert ident["Standard (as declared)"] == NOT_DECLARED                             # the default scenario's
    assert ident["Decision rule"].startswith("simple acceptance")
    assert SCOPE_STATEMENT in page.text
    assert page.texts["end-of-report"] == f"End of report {report_id}."


def test_the_identifier_is_on_every_printed_page_and_every_figure(issued_report, steady_run):
    run_id = json.loads((steady_run / "run.json").read_text())["run_id"]
    report_id = f"{run_id}/R20261225T093005Z"
    style = re.search(r"<style>(.*?)</style>", issued_report, re.S).group(1)
    page_rule = style[style.rindex("@page"):]
    assert f'@top-left {{ content: "Report {report_id}"' in page_rule
    assert '@bottom-right { content: "page " counter(page) " of " counter(pages)' in page_rule
    captions = re.findall(r"<figcaption>(.*?)</figcaption>", issued_report, re.S)
    assert captions and all(f"[{report_id}]" in c for c in captions)
    assert f"report {report_id}" in issued_report.split("</header>")[0]      # and at the top of the screen page


def test_two_reports_and_two_runs_never_share_an_identifier(steady_run):
    folder = read_run(steady_run)
    later = ISSUED + dt.timedelta(seconds=1)
    assert RunReport(folder, issued=ISSUED).report_id != RunReport(folder, issued=later).report_id
    when = dt.datetime(2026, 1, 1, tzinfo=dt.timezone.utc)
    assert len({new_run_id(when) for _ in range(50)}) == 50          # the same second: the random part differs


def test_a_declared_standard_edition_is_shown(steady_run, tmp_path):
    copy = tmp_path / "run"
    shutil.copytree(steady_run, copy)
    inputs = yaml.safe_load((copy / "inputs.yaml").read_text())
    inputs["scenario"]["standard_edition"] = "EN 14067-6:2018"
    (copy / "inputs.yaml").write_text(yaml.safe_dump(inputs, sort_keys=False))
    ident = _identification(RunReport(read_run(copy), issued=ISSUED).build())
    assert ident["Standard (as declared)"] == "EN 14067-6:2018"


def test_the_issuer_from_a_file_and_options_on_the_command_line(steady_run, tmp_path, capsys):
    issuer = tmp_path / "issuer.yaml"
    issuer.write_text("schema_version: 1\norganisation: File Lab\nauthor: File Author\ntitle: Crosswind report 7\n")
    out = tmp_path / "report.html"
    code = run_cwc.main(["report", str(steady_run), "--out", str(out), "--issuer", str(issuer),
                         "--author", "Option Author", "--approver", "C. Signer"])
    assert code == 0
    ident = _identification(out.read_text())
    assert ident["Issued by"] == "File Lab" and ident["Author"] == "Option Author"     # the option wins
    assert ident["Approved by"] == "C. Signer" and "Crosswind report 7" in out.read_text()


def test_a_bad_issuer_file_is_an_input_error_naming_the_key(steady_run, tmp_path, capsys):
    bad = tmp_path / "issuer.yaml"
    bad.write_text("schema_version: 1\norganization: typo\n")
    with pytest.raises(InputError, match="organization"):
        load_issuer(bad)
    assert run_cwc.main(["report", str(steady_run), "--out", str(tmp_path / "r.html"), "--issuer", str(bad)]) == 2
    err = capsys.readouterr().err
    assert "issuer.yaml" in err and "organization" in err and "organisation" in err
    assert not (tmp_path / "r.html").exists()


def test_a_run_with_report_refuses_a_bad_issuer_before_it_starts(tmp_path, capsys):
    bad = tmp_path / "issuer.yaml"
    bad.write_text("schema_version: 1\nauthor: [not, text]\n")
    out = tmp_path / "o"
    assert run_cwc.main(["--speeds-kmh", "200", "--aq", "0", "--report", "--issuer", str(bad), "--out",
                         str(out)]) == 2
    assert "issuer.yaml" in capsys.readouterr().err and not out.exists()
