"""A run's verdict (``assessment.criterion.verdict``): the state of each reference curve and of the run, the minimum
margin and where it is; the lines printed at the end of a run read the same states."""
import math
from types import SimpleNamespace

import pytest

from assessment.criterion.reference import ReferenceCurve
from assessment.criterion.verdict import STATES, run_verdict
from assessment.io.outputs import verdict_lines
from assessment.runs.cwc import CWCResult
from assessment.search.evaluation import CWCPoint

CURVE = ReferenceCurve(name="c", source="s", illustrative=False, a_q_ms2=0.0, wind_angle_deg=90.0,
                       train_speed_kmh=(100.0, 300.0), wind_speed_ms=(35.0, 25.0), wind_speed_definition="steady")


def _row(v, aq, u, ref, status="ok", ci=(math.nan, math.nan), verdict=None, reason=""):
    """A point as the verdict reads it (the attributes, and the row of cwc.csv)."""
    margin = math.nan if u is None or ref is None else u - ref
    if verdict is None:
        verdict = "" if math.isnan(margin) else ("pass" if u >= ref else "fail")
    row = {"train_speed_kmh": float(v), "a_q_ms2": float(aq), "wind_angle_deg": 90.0, "status": status,
           "critical_wind_speed_ms": math.nan if u is None else u, "margin_ms": margin, "verdict": verdict,
           "reference_wind_speed_ms": math.nan if ref is None else ref, "ci_low_ms": ci[0], "ci_high_ms": ci[1],
           "verdict_reason": reason, "straddles_reference": ""}
    return SimpleNamespace(row=row, **row)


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


@pytest.mark.parametrize("points, state", [
    ([_row(120, 0, 40.0, 34.0), _row(250, 0, 28.0, 27.5)], "pass"),
    ([_row(120, 0, 40.0, 34.0), _row(250, 0, 27.0, 27.5)], "fail"),
    ([_row(120, 0, 40.0, 34.0), _row(250, 0, None, 27.5, status="not_reached")], "open"),
    ([_row(250, 0, 27.0, 27.5), _row(120, 0, None, 34.0, status="not_reached")], "fail"),
    ([_row(250, 0, 28.0, 27.5, verdict="not comparable", reason="another wind speed")], "not_comparable"),
    ([_row(350, 0, 20.0, None), _row(120, 0, None, 34.0, status="not_reached")], "none"),
    ([_row(200, 1, 30.0, None)], "none"),
])
def test_the_state_of_one_curve(points, state):
    curve = run_verdict(points, [CURVE]).curves[0]
    assert curve.state == state and state in STATES
    if state == "not_comparable":
        assert curve.not_comparable_reason == "another wind speed"


def _point(v, aq, u, status="ok"):
    return CWCPoint(train_speed_kmh=float(v), a_q_ms2=float(aq), wind_angle_deg=90.0, critical_wind_speed_ms=u,
                    max_unloading=0.9, status=status, reason="", evaluations=3, critical_running_gear="front")


@pytest.mark.parametrize("points, line", [
    ([_point(120, 0, 40.0), _point(250, 0, 28.0)],
     "PASS: 2 points compared, minimum margin 0.50 m/s at 250 km/h"),
    ([_point(120, 0, 40.0), _point(250, 0, 27.0)],
     "FAIL: 2 points compared, minimum margin -0.50 m/s at 250 km/h"),
    ([_point(120, 0, 40.0), _point(250, 0, math.nan, "not_reached")],
     "NOT ESTABLISHED: 1 point compared, minimum margin 6.00 m/s at 120 km/h; 1 without a result"),
    ([_point(350, 0, 20.0)], "NOT COMPARED (no point with a result in its speed range)"),
])
def test_the_printed_line_of_a_curve_says_its_state(points, line):
    lines = verdict_lines(CWCResult(tuple(points), (CURVE,)))
    assert lines[0] == "verdict against 'c' (a_q 0 m/s^2, 90 deg): " + line
    assert lines[1] == "decision rule: simple_acceptance"


def test_the_printed_lines_name_what_no_curve_applies_to_and_a_curve_of_another_wind_speed():
    lines = verdict_lines(CWCResult((_point(250, 0, 28.0), _point(250, 1, 25.0)), (CURVE,),
                                    wind_speed_key="stochastic_mean"))
    assert lines[0].startswith("verdict against 'c' (a_q 0 m/s^2, 90 deg): NOT COMPARABLE: ")
    assert lines[-1] == "no reference curve for a_q = 1 m/s^2: those points are not judged"
