"""The decision rule (``scenario.decision_rule``, ``assessment.criterion.reference.DECISION_RULES``): simple acceptance
judges
the critical wind speed (the stochastic mean), guarded acceptance the lower end of its uncertainty. On a constructed
point whose confidence interval straddles the reference the two rules disagree, and the point is marked; steady
points carry the search's tolerance as their uncertainty."""
import math

import pytest

from assessment.runs.cwc import CWCResult
from assessment.search.evaluation import CWCPoint
from assessment.criterion.reference import ReferenceCurve, compare_point


def _curve(definition):
    return ReferenceCurve(name="c", source="test", illustrative=False, a_q_ms2=0.0, wind_angle_deg=90.0,
                          train_speed_kmh=(100.0, 400.0), wind_speed_ms=(25.0, 25.0),
                          wind_speed_definition=definition)


def _point(u, low=math.nan, high=math.nan, realisations=0):
    return CWCPoint(train_speed_kmh=200.0, a_q_ms2=0.0, wind_angle_deg=90.0, critical_wind_speed_ms=u,
                    max_unloading=0.9, status="ok", reason="", evaluations=3, critical_running_gear="front",
                    ci_low_ms=low, ci_high_ms=high, realisations=realisations)


@pytest.mark.parametrize("rule, verdict", [("simple_acceptance", "pass"), ("guarded", "fail")])
def test_a_straddling_interval_passes_simple_and_fails_guarded_acceptance(rule, verdict):
    result = CWCResult((_point(25.4, 24.6, 26.2, realisations=20),), (_curve("stochastic_mean"),),
                       wind_speed_key="stochastic_mean", decision_rule=rule, confidence=0.95, search_tolerance_ms=0.01)
    (row,) = result.rows()
    assert row["verdict"] == verdict and row["straddles_reference"] == "yes"
    assert row["margin_ms"] == pytest.approx(0.4) and row["ci_level"] == 0.95
    assert ("lower end 24.600 m/s lies below the reference 25.000" in row["verdict_reason"]) == (rule == "guarded")
    assert "decision_rule,verdict,straddles_reference" in result.to_csv().splitlines()[0]


def test_an_interval_above_the_curve_passes_both_and_is_not_marked():
    for rule in ("simple_acceptance", "guarded"):
        c = compare_point(_curve("stochastic_mean"), 200.0, 26.0, "stochastic_mean", rule, (25.2, 26.8))
        assert c.verdict == "pass" and not c.straddles and c.reason == ""


def test_steady_points_carry_the_search_tolerance_as_their_uncertainty():
    """25.005 m/s against 25: simple acceptance passes it; guarded acceptance judges 25.005 - 0.01 and fails it."""
    for rule, verdict in (("simple_acceptance", "pass"), ("guarded", "fail")):
        result = CWCResult((_point(25.005),), (_curve("steady"),), decision_rule=rule, search_tolerance_ms=0.01)
        (row,) = result.rows()
        assert row["verdict"] == verdict and row["straddles_reference"] == "yes"
        assert row["search_tolerance_ms"] == 0.01 and math.isnan(row["ci_level"])


def test_an_unknown_rule_is_refused():
    with pytest.raises(ValueError, match="decision rule"):
        compare_point(_curve("steady"), 200.0, 26.0, "steady", "lenient")
