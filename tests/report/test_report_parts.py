"""The report's parts without a run: the number rule, the comment and label reader, field docs, the verdict."""
import math

import pytest

from assessment.criterion.reference import ReferenceCurve
from assessment.report.annotations import default_of, field_info, flag_legend, line_comment, yaml_notes
from assessment.report.page import Page, format_value
from assessment.report.run_folder import ResultPoint
from assessment.report.verdict import run_verdict
from assessment.settings.scenario import Scenario
from tests.report.page_check import shown
from vehicles.records import Vehicle


@pytest.mark.parametrize("value, text", [(None, "null"), (True, "true"), (False, "false"), (7, "7"),
                                         (47800.0, "47800"), (1e-05, "1e-05"), (96.0395, "96.0395"),
                                         (0.1 + 0.2, "0.3"), (2**63 - 1, "9223372036854775807"),
                                         (1.23456789012345, "1.23456789012"), ([], "[]"), ({}, "{}"),
                                         ("a <b> & 'c'", "a <b> & 'c'")])
def test_the_number_rule_and_the_tests_copy_of_it_agree(value, text):
    assert format_value(value) == text == shown(value)


def test_values_are_escaped_and_carry_their_paths():
    page = Page()
    html = page.value("<script>alert(1)</script>", "vehicle.name", "run.x")
    assert html == ('<span class="v str" data-path="vehicle.name run.x">&lt;script&gt;alert(1)&lt;/script&gt;'
                    "</span>")
    assert page.shown == {"vehicle.name": "<script>alert(1)</script>", "run.x": "<script>alert(1)</script>"}


@pytest.mark.parametrize("line, comment", [("mass: 1.0   # [G]", "[G]"), ("a: 'x # y'  # real", "real"),
                                           ('a: "x \\" # y" # z', "z"), ("url: http://x#frag", ""),
                                           ("# whole line", "whole line"), ("a: b", "")])
def test_line_comment(line, comment):
    assert line_comment(line) == comment


VEHICLE = """\
source: >-
  [G] A report (2014), table 3. [A] assumption of this project.
mechanics:
  mass: 1.0          # [G]
  inertia: [1.0, 2.0, 3.0]   # Ixx [A], Iyy [G], Izz [A]
  plain: 2.0         # no label here
  spring: {stiffness: 1.0e6, damping: 1.0e4}   # per element [G]
  stop:              # emergency stop [A]
    deflection: [0.0, 0.01]
    force:
      - 0.0
      - 1.0e4        # [G]
"""


def test_labels_own_per_item_inherited_and_absent():
    notes = yaml_notes(VEHICLE)
    assert notes["mechanics.mass"].flags == ("G",)
    assert [notes[f"mechanics.inertia[{i}]"].flags for i in range(3)] == [("A",), ("G",), ("A",)]
    assert notes["mechanics.plain"].flags == () and notes["mechanics.plain"].comment == "no label here"
    assert notes["mechanics.spring.damping"].flags == ("G",)
    assert notes["mechanics.spring.damping"].inherited_from == "mechanics.spring"
    assert notes["mechanics.stop.deflection[1]"].flags == ("A",)
    assert notes["mechanics.stop.force[0]"].flags == ("A",)
    assert notes["mechanics.stop.force[1]"].flags == ("G",) and not notes["mechanics.stop.force[1]"].inherited_from
    assert flag_legend("[G] A report (2014), table 3. [A] assumption of this project.") == {
        "G": "A report (2014), table 3.", "A": "assumption of this project."}


def test_units_and_meanings_from_spec_metadata_and_from_docstrings():
    assert field_info(Vehicle, ["mechanics", "car_body", "mass"]) == ("kg", "mass")
    assert field_info(Scenario, ["turbulence", "length_scale_m"]) == ("m", "Longitudinal turbulence length scale xLu.")
    assert field_info(Scenario, ["admittance", "side", "model"])[1].startswith("Key of ADMITTANCE_MODELS")
    assert field_info(Scenario, ["no_such_key"]) == ("", "")
    assert default_of(Scenario, ["gust", "peak_factor"]) == (True, 3.0)
    assert default_of(Scenario, ["name"]) == (False, None)


def _row(v, aq, u, ref, status="ok", ci=None):
    margin = "" if u is None or ref is None else format(u - ref, "g")
    verdict = "" if not margin else ("pass" if u >= ref else "fail")
    lo, hi = ci or ("", "")
    return ResultPoint({"train_speed_kmh": str(v), "a_q_ms2": str(aq), "wind_angle_deg": "90",
                        "critical_wind_speed_ms": "" if u is None else str(u), "status": status,
                        "reference_wind_speed_ms": "" if ref is None else str(ref), "margin_ms": margin,
                        "verdict": verdict, "ci_low_ms": str(lo), "ci_high_ms": str(hi), "reason": ""})


CURVE = ReferenceCurve(name="c", source="s", illustrative=False, a_q_ms2=0.0, wind_angle_deg=90.0,
                       train_speed_kmh=(100.0, 300.0), wind_speed_ms=(35.0, 25.0))


def test_verdict_states_and_where_the_minimum_margin_is():
    passing = [_row(120, 0, 40.0, 34.0), _row(250, 0, 28.0, 27.5), _row(200, 1, 30.0, None)]
    vd = run_verdict(passing, [CURVE])
    assert vd.state == "pass" and len(vd.compared) == 2 and len(vd.not_compared) == 1
    curve, worst = vd.worst
    assert worst.train_speed_kmh == 250 and math.isclose(worst.margin_ms, 0.5)
    assert run_verdict(passing + [_row(280, 0, 25.0, 25.8)], [CURVE]).state == "fail"
    assert run_verdict(passing + [_row(150, 0, None, 32.5, status="not_reached")], [CURVE]).state == "open"
    assert run_verdict(passing, []).state == "none"
    assert run_verdict(passing, [CURVE], complete=False).state == "incomplete"
    outside = run_verdict([_row(350, 0, 20.0, None)], [CURVE])
    assert outside.state == "none" and len(outside.curves[0].outside) == 1


def test_the_lower_confidence_bound_margin_of_stochastic_points():
    vd = run_verdict([_row(200, 0, 31.0, 30.0, ci=(29.5, 32.5)), _row(250, 0, 28.0, 27.5, ci=(27.9, 28.1))], [CURVE])
    point, margin = vd.curves[0].worst_lower_bound
    assert point.train_speed_kmh == 200 and math.isclose(margin, -0.5)
