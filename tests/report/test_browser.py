"""The reports rendered in a real browser: headless Chromium (Debian's ``chromium``; ``.ci/run`` installs
it when missing). For each page: no console or log error (a script error, a refused load, a content
security policy violation would be one), every image decoded (``complete`` and ``naturalWidth > 0``),
the verdict inside the first screen, a screenshot, and a PDF printed with a page break before every
section. Set ``REPORT_SCREENSHOT_DIR`` to keep the screenshots and PDFs for a look.

Without Chromium these tests skip and say why; they never pass without a browser.
"""
import os
import re
from pathlib import Path

import pytest

from assessment.report import write_comparison
from tests.report.browser import check_page, chromium
from tests.report.page_check import parse


@pytest.fixture(scope="module")
def browser():
    found = chromium()
    if found is None:
        pytest.skip("chromium is not installed, so the browser checks of the report cannot run: install it "
                    "(Debian: apt-get install -y chromium; .ci/run does this when it can)")
    return found


def _keep(name, check):
    folder = os.environ.get("REPORT_SCREENSHOT_DIR")
    if folder:
        Path(folder).mkdir(parents=True, exist_ok=True)
        (Path(folder) / f"{name}.png").write_bytes(check.screenshot_png)
        (Path(folder) / f"{name}.pdf").write_bytes(check.pdf)


def pdf_pages(pdf: bytes) -> int:
    return len(re.findall(rb"/Type\s*/Page(?![s\w])", pdf))


def assert_renders(html_file: Path, browser, name: str):
    html = html_file.read_text()
    page = parse(html)
    check = check_page(html_file.resolve().as_uri(), ["#verdict-summary"], executable=browser)
    _keep(name, check)
    assert check.errors == [], check.messages
    assert len(check.images) == len(page.images) > 0
    assert all(i["complete"] and i["naturalWidth"] > 0 for i in check.images), check.images
    box = check.boxes["#verdict-summary"]
    assert box is not None and 0 <= box["top"] < box["bottom"] <= check.viewport_height, box
    assert check.screenshot_png.startswith(b"\x89PNG\r\n\x1a\n") and len(check.screenshot_png) > 20_000
    assert check.pdf.startswith(b"%PDF") and len(check.pdf) > 20_000
    assert check.print_media_sections == len(page.sections) - 1       # every section but the first on a new page
    assert pdf_pages(check.pdf) >= len(page.sections)
    return check


@pytest.mark.parametrize("kind", ["steady", pytest.param("gust", marks=pytest.mark.slow),
                                  pytest.param("stochastic", marks=pytest.mark.slow)])   # 10-14 s each
def test_run_report_renders_and_prints(request, report_of, browser, tmp_path, kind):
    folder = request.getfixturevalue(f"{kind}_run")
    html_file = tmp_path / "report.html"
    html_file.write_text(report_of(folder))
    check = assert_renders(html_file, browser, f"report-{kind}")
    # the printed pages' running header and footer, as Chromium parsed them (an unsupported margin rule would be
    # dropped from the parsed sheet): the report identifier at the top, "page x of y" at the bottom
    report_id = re.search(r'id="end-of-report">End of report (\S+)\.<', html_file.read_text()).group(1)
    margins = [r for r in check.page_rules if "@top-left" in r]
    assert len(margins) == 1 and f'content: "Report {report_id}"' in margins[0], check.page_rules
    assert '@bottom-right { content: "page " counter(page) " of " counter(pages)' in margins[0]


def test_comparison_renders_and_prints(steady_run, stochastic_run, browser, tmp_path):
    out = write_comparison([steady_run, stochastic_run], tmp_path / "comparison.html")
    assert_renders(out, browser, "comparison")


def test_the_browser_check_sees_errors_and_broken_images(browser, tmp_path):
    bad = tmp_path / "bad.html"
    bad.write_text('<!DOCTYPE html><html><head><meta http-equiv="Content-Security-Policy" '
                   "content=\"default-src 'none'; img-src data:; style-src 'unsafe-inline'; "
                   "script-src 'unsafe-inline'\"></head><body>"
                   '<p id="verdict-summary" style="margin-top:2000px">late</p>'
                   '<img src="data:image/png;base64,iVBORw0KGgo="><img src="https://example.invalid/x.png">'
                   "<script>undefinedFunction()</script></body></html>")
    check = check_page(bad.as_uri(), ["#verdict-summary"], executable=browser)
    assert any("undefinedFunction" in e for e in check.errors)
    assert any("Content Security Policy" in e for e in check.errors)
    assert [i["naturalWidth"] for i in check.images] == [0, 0]
    assert check.boxes["#verdict-summary"]["top"] > check.viewport_height

