"""The report's parts without a run: the number rule, the comment and label reader, field docs (the verdict:
tests/assessment/criterion/test_verdict.py)."""
import pytest

from assessment.report.annotations import default_of, field_info, flag_legend, line_comment, yaml_notes
from assessment.report.page import Page, format_value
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
