"""A point is judged only against a reference curve of its own wind speed definition
(``assessment.criterion.reference``).

A stochastic CWC (mean wind speed over the realisations) against the shipped curve, which holds steady wind speeds,
is "not comparable" everywhere: in cwc.csv (verdict and its reason), on stdout, in the report, with a warning that
names the file. Against a curve declared for the stochastic mean, the same point is PASS or FAIL. A curve that
declares nothing is drawn, judged against by nothing, and the warning names the key to add.
"""
import csv
import logging
import math

import pytest

import run_cwc
from assessment.criterion.reference import (VERDICT_FAIL, VERDICT_NOT_COMPARABLE, VERDICT_PASS, ReferenceCurve,
                                  compare_point)
from tests.report.conftest import DATA, ILLUSTRATIVE
from tests.report.page_check import parse


def _rows(folder):
    with open(folder / "cwc.csv", newline="") as fh:
        return list(csv.DictReader(fh))


def _curve(definition):
    return ReferenceCurve(name="c", source="test", illustrative=True, a_q_ms2=0.0, wind_angle_deg=90.0,
                          train_speed_kmh=(100.0, 400.0), wind_speed_ms=(30.0, 20.0),
                          wind_speed_definition=definition)


@pytest.mark.parametrize("definition, point, verdict", [
    ("steady", "steady", VERDICT_PASS), ("stochastic_mean", "stochastic_mean", VERDICT_PASS),
    ("gust_peak", "gust_peak", VERDICT_PASS), ("steady", "stochastic_mean", VERDICT_NOT_COMPARABLE),
    ("gust_mean", "gust_peak", VERDICT_NOT_COMPARABLE), ("", "steady", VERDICT_NOT_COMPARABLE)])
def test_compare_point_judges_like_with_like_only(definition, point, verdict):
    ref, margin, got, why, _ = compare_point(_curve(definition), 250.0, 26.0, point)
    assert ref == pytest.approx(25.0) and got == verdict
    if verdict == VERDICT_NOT_COMPARABLE:
        assert math.isnan(margin) and why
        assert ("does not say which wind speed" in why and "wind_speed_definition" in why) if not definition \
            else ("is stated in" in why)
    else:
        assert margin == pytest.approx(1.0) and why == ""
    assert compare_point(_curve(definition), 250.0, 24.0, definition or "steady")[2] == (
        VERDICT_FAIL if definition else VERDICT_NOT_COMPARABLE)


def test_a_stochastic_cwc_against_a_steady_curve_is_not_comparable(unlike_run, report_of):
    rows = _rows(unlike_run)
    assert rows and all(r["verdict"] == VERDICT_NOT_COMPARABLE for r in rows if r["status"] == "ok")
    reason = "is stated in steady wind speed, the CWC in mean wind speed (mean over realisations)"
    assert all(reason in r["verdict_reason"] for r in rows)
    assert all(r["margin_ms"] == "" and r["reference_wind_speed_ms"] for r in rows)   # drawn, not judged
    page = parse(report_of(unlike_run))
    assert page.texts["verdict-summary"].startswith("NOT COMPARABLE")
    assert "is stated in steady wind speed" in page.texts["verdict-summary"]


def test_the_same_point_against_a_curve_of_its_definition_is_judged(stochastic_run):
    rows = _rows(stochastic_run)
    assert rows and all(r["verdict"] in (VERDICT_PASS, VERDICT_FAIL) and r["margin_ms"] for r in rows)
    assert all(r["verdict_reason"] == "" for r in rows)


def test_stdout_and_the_warning_say_not_comparable(tmp_path, capsys, caplog):
    with caplog.at_level(logging.WARNING):
        code = run_cwc.main(["--scenario", str(DATA / "short_stochastic.yaml"), "--reference", str(ILLUSTRATIVE),
                             "--jobs", "1", "--out", str(tmp_path / "run"), "--no-plot"])
    assert code == 0
    assert "not comparable" in capsys.readouterr().out
    warned = [r.getMessage() for r in caplog.records if r.levelno == logging.WARNING]
    assert any(str(ILLUSTRATIVE) in m and "not comparable" in m and "wind_speed_definition: steady" in m
               for m in warned), warned


def test_a_curve_without_the_field_is_drawn_judged_by_nothing_and_named(tmp_path, caplog):
    text = ILLUSTRATIVE.read_text().replace("wind_speed_definition: steady", "")
    undeclared = tmp_path / "undeclared.yaml"
    undeclared.write_text(text)
    with caplog.at_level(logging.WARNING):
        code = run_cwc.main(["--speeds-kmh", "200,300", "--aq", "0", "--reference", str(undeclared), "--quiet",
                             "--out", str(tmp_path / "run"), "--no-plot"])
    assert code == 0
    rows = _rows(tmp_path / "run")
    assert all(r["verdict"] == VERDICT_NOT_COMPARABLE and "add wind_speed_definition" in r["verdict_reason"]
               for r in rows)
    warned = [r.getMessage() for r in caplog.records if r.levelno == logging.WARNING]
    assert any(str(undeclared) in m and "add the key wind_speed_definition" in m for m in warned), warned


def test_the_report_states_the_decision_rule_and_the_confidence_level(stochastic_run, report_of):
    html = report_of(stochastic_run)
    page = parse(html)
    rule = page.texts["decision-rule"]
    assert rule.startswith("Decision rule: simple acceptance") and "confidence level of the intervals 95 %" in rule
    assert "the search's tolerance 0.01 m/s" in rule
    assert "95 % CI low [m/s]" in html and "95 % CI high [m/s]" in html
    rows = _rows(stochastic_run)
    assert all(r["ci_level"] == "0.95" and r["decision_rule"] == "simple_acceptance" for r in rows)
