"""Optimisation of the smallest margin to the reference curve (assessment/studies/optimisation.py)."""
import json

import pytest

import run_cwc
from assessment.io.inputs import Overrides, load_inputs
from assessment.studies.optimisation import (Bound, Evaluation, OptimisationResult, StoppedAtBound, maximise,
                                             optimise, reference_points, smallest_margin, stopped_at_bounds,
                                             write_optimisation)
from assessment.studies.sensitivity import Parameter, perturbed
from wind.records import InputError


def best(history):
    return max(history, key=lambda e: e.margin_ms)


def test_one_parameter_finds_the_kink_of_a_max_min_objective():
    """m(x) = min(3 - x, x - 1): the optimum x = 2, m = 1 sits on the kink; bounded Brent gets it to xatol."""
    history, method, message = maximise(lambda x: (min(3 - x[0], x[0] - 1), ""), [(0.0, 5.0)], [1e-4])
    b = best(history)
    assert method.startswith("minimize_scalar") and message == "converged"
    assert b.values[0] == pytest.approx(2.0, abs=2e-4)        # within 2 xatol (the final bracket)
    assert b.margin_ms == pytest.approx(1.0, abs=2e-4)         # slope 1 on both sides of the kink


def test_two_parameters_smooth_and_kinked():
    smooth = lambda x: (1 - (x[0] - 1.5) ** 2 - 2 * (x[1] - 1.0) ** 2 - 0.5 * (x[0] - 1.5) * (x[1] - 1.0), "")  # noqa
    history, method, message = maximise(smooth, [(0.0, 4.0), (0.0, 4.0)], [1e-4, 1e-4], 200)
    assert message == "converged" and method.startswith("minimize(Powell")
    assert best(history).values == pytest.approx((1.5, 1.0), abs=1e-3)
    # three planes meeting at (1.5, 1.0), m = 0.5: Powell's line searches creep along the ridges and use the
    # budget, but the best evaluated point is the optimum to 1e-3
    kinked = lambda x: (min(3 - x[0] - x[1], x[0] - 1, x[1] - 0.5), "")  # noqa: E731
    history, _, message = maximise(kinked, [(0.0, 4.0), (0.0, 4.0)], [1e-4, 1e-4], 200)
    assert best(history).values == pytest.approx((1.5, 1.0), abs=1e-3)
    assert best(history).margin_ms == pytest.approx(0.5, abs=1e-3)


def test_the_budget_stops_the_search():
    history, _, message = maximise(lambda x: (-(x[0] - 1) ** 2, ""), [(0.0, 5.0)], [1e-9], max_evaluations=5)
    assert len(history) <= 5 and message != "converged"   # scipy's maxiter or our budget, whichever first


@pytest.fixture(scope="module")
def qs_inputs():
    return load_inputs(overrides=Overrides(model="quasi_static", train_speeds_kmh=(160.0, 300.0, 400.0),
                                           a_q_ms2=(0.0, 1.0)))


def test_a_known_optimum_at_the_bound_of_the_car_body_mass(qs_inputs):
    """A heavier car body raises every u_cr (its elasticity is positive: test_sensitivity), so within
    40-52 t the optimum is the upper bound; only the a_q = 0 points have the (illustrative) reference."""
    points = reference_points(qs_inputs)
    assert {a for _, a, _ in points} == {0.0} and len(points) == 3
    result = optimise(qs_inputs, [Bound.parse("mechanics.car_body.mass=40000:52000")], xatol_rel=1e-3)
    assert result.best.values[0] == pytest.approx(52000.0, abs=2 * 1e-3 * 12000)
    direct, label = smallest_margin(perturbed(qs_inputs, Parameter.parse("mechanics.car_body.mass"),
                                              52000.0 / 47800.0), points)
    slope = 0.00037 * 2 * 12    # du/dm ~ 3.7e-4 m/s per kg (test_sensitivity's range) over 2 xatol
    assert result.best.margin_ms == pytest.approx(direct, abs=slope + 0.02)
    assert result.best.critical_point == label == "400 km/h, a_q 0"
    assert result.at_bounds == (StoppedAtBound("mechanics.car_body.mass", "upper", 52000.0),)


def test_bad_bounds_and_a_scenario_without_reference_are_input_errors(qs_inputs):
    for text in ("mechanics.car_body.mass", "mechanics.car_body.mass=5:1", "mechanics.car_body.mass=a:b"):
        with pytest.raises(InputError, match="KEY.PATH=LO:HI"):
            Bound.parse(text)
    with pytest.raises(InputError, match="must not include 0"):
        optimise(qs_inputs, [Bound.parse("mechanics.car_body.mass=-1:5")])
    import dataclasses
    with pytest.raises(InputError, match="no point of the scenario has a reference"):
        reference_points(dataclasses.replace(qs_inputs, references=()))


def test_the_command_line_writes_history_and_figure(tmp_path):
    out = tmp_path / "opt"
    assert run_cwc.main(["optimise", "--model", "quasi_static", "--speeds-kmh", "200,400", "--aq", "0",
                         "--param", "mechanics.secondary.height=0.7:1.2", "--max-evaluations", "12",
                         "--out", str(out)]) == 0
    record = json.loads((out / "optimisation.json").read_text())
    rows = (out / "optimisation_history.csv").read_text().splitlines()
    assert len(rows) == 1 + record["evaluations"] and record["evaluations"] <= 12
    assert (out / "optimisation.png").is_file() and "ILLUSTRATIVE" in record["note"]
    assert run_cwc.main(["optimise", "--param", "mechanics.car_body.mass", "--out", str(tmp_path / "x")]) == 2


def test_a_best_value_within_xatol_of_a_bound_is_named_with_that_bound():
    bounds = [Bound.parse("mechanics.car_body.mass=40000:52000"), Bound.parse("mechanics.secondary.height=0.7:1.2"),
              Bound.parse("mechanics.secondary.x=-5:-1"), Bound.parse("mechanics.secondary.y=1e5:1.2e6")]
    xatol = [12.0, 5e-4, 4e-3, 1100.0]
    found = stopped_at_bounds(bounds, (40011.0, 0.95, -1.0035, 1.2e6 - 1100.0), xatol)
    assert found == (StoppedAtBound("mechanics.car_body.mass", "lower", 40000.0),
                     StoppedAtBound("mechanics.secondary.x", "upper", -1.0),
                     StoppedAtBound("mechanics.secondary.y", "upper", 1.2e6))
    assert found[2].message() == ("stopped at the upper bound 1.2e+06 of mechanics.secondary.y: the optimum may "
                                  "lie beyond it")
    # just beyond xatol from either bound: inside, nothing to say
    assert stopped_at_bounds(bounds, (40013.0, 1.2 - 6e-4, -1.005, 1e5 + 1101.0), xatol) == ()


def test_the_json_lists_the_bounds_the_search_stopped_at(tmp_path):
    bounds = (Bound.parse("mechanics.secondary.height=0.7:1.2"), Bound.parse("mechanics.car_body.mass=4e4:5.2e4"))
    best = Evaluation(0, (1.2, 45000.0), -0.5, "400 km/h, a_q 0")
    for at_bounds, expected in (((), []), ((StoppedAtBound("mechanics.secondary.height", "upper", 1.2),), [
            {"parameter": "mechanics.secondary.height", "side": "upper", "bound": 1.2,
             "message": "stopped at the upper bound 1.2 of mechanics.secondary.height: the optimum may lie "
                        "beyond it"}])):
        result = OptimisationResult(bounds, (best,), best, "minimize(Powell, bounds)", "converged", at_bounds)
        write_optimisation(tmp_path, result, plot=False)
        assert json.loads((tmp_path / "optimisation.json").read_text())["stopped_at_bounds"] == expected


def test_the_command_line_says_when_the_optimum_stopped_at_a_bound(tmp_path, capsys):
    """The air-spring height's optimum lies above 1.2 m (docs/studies.md): within 0.7-1.0 m Brent's method ends
    within its xatol (0.3 mm) of the upper bound, in 16 CWCs of the quasi-static model (about 1 s)."""
    out = tmp_path / "opt"
    assert run_cwc.main(["optimise", "--model", "quasi_static", "--speeds-kmh", "200,400", "--aq", "0",
                         "--param", "mechanics.secondary.height=0.7:1.0", "--no-plot", "--out", str(out)]) == 0
    line = "stopped at the upper bound 1 of mechanics.secondary.height: the optimum may lie beyond it"
    assert line in capsys.readouterr().out.splitlines()
    record = json.loads((out / "optimisation.json").read_text())
    assert record["stopped_at_bounds"] == [{"parameter": "mechanics.secondary.height", "side": "upper",
                                            "bound": 1.0, "message": line}]
    assert record["best"]["values"]["mechanics.secondary.height"] == pytest.approx(1.0, abs=3e-4)
