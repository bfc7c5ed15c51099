"""A point's evaluation: only simulation failures are point failures; everything else is an internal error."""
import json

import pytest

import assessment.search.evaluation as evaluation
import run_cwc
from assessment.search.evaluation import evaluate_point
from tests.vehicles.five_mass_fixtures import default_scenario, default_vehicle
from vehicles.contract import SimulationError


def _raise(error):
    def unloading(*args, **kwargs):
        raise error
    return unloading


def test_a_simulation_failure_is_a_failed_point(monkeypatch):
    monkeypatch.setattr(evaluation, "static_unloading", _raise(SimulationError("static solver did not converge")))
    point = evaluate_point(default_vehicle(), default_scenario(), 300.0, 0.0)
    assert point.status == "failed" and "did not converge" in point.reason


def test_a_programming_error_is_not_a_failed_point(monkeypatch):
    monkeypatch.setattr(evaluation, "static_unloading", _raise(TypeError("unsupported operand")))
    with pytest.raises(TypeError, match="unsupported operand"):
        evaluate_point(default_vehicle(), default_scenario(), 300.0, 0.0)


def test_the_command_line_reports_a_programming_error_as_internal(monkeypatch, tmp_path, capsys):
    monkeypatch.setattr(evaluation, "static_unloading", _raise(TypeError("unsupported operand")))
    out = tmp_path / "o"
    code = run_cwc.main(["--speeds-kmh", "200", "--aq", "0", "--jobs", "1", "--no-plot", "--out", str(out)])
    err = capsys.readouterr().err
    assert code == 4 and "internal error" in err and "unsupported operand" in err and "Traceback" not in err
    assert not (out / "cwc.csv").exists()
    assert json.loads((out / "run.json").read_text())["complete"] is False
    # the record is kept with its traceback; a resumed run computes the point again
    record = json.loads(next((out / "points").glob("*.json")).read_text())
    assert record["failure_kind"] == "exception" and "TypeError" in record["traceback"]
    monkeypatch.undo()
    assert run_cwc.main(["--speeds-kmh", "200", "--aq", "0", "--jobs", "1", "--no-plot", "--quiet", "--resume",
                         "--out", str(out)]) == 0
    assert json.loads((out / "run.json").read_text())["complete"] is True


class _FlakyCase:
    """A case whose transient run fails until its time step is reduced (``fails_at_steps``)."""

    retries_with_reduced_step = True

    def __init__(self, fails_at_steps):
        self.time_step_s, self.fails_at_steps, self.calls = 0.01, fails_at_steps, []

    def transient(self, history, end_time_s, **options):
        self.calls.append(self.time_step_s)
        if any(abs(self.time_step_s - h) < 1e-12 for h in self.fails_at_steps):
            from vehicles.contract import SimulationError
            raise SimulationError(f"diverged at step {self.time_step_s:g}")
        return ("result", self.time_step_s)

    def reduced_time_step(self, factor):
        import contextlib

        @contextlib.contextmanager
        def reduced():
            before = self.time_step_s
            self.time_step_s = before * factor
            try:
                yield self
            finally:
                self.time_step_s = before
        return reduced()


def _model_on(case):
    from assessment.search.evaluation import PointModel
    model = PointModel.__new__(PointModel)
    model.case, model.retried, model._retried_now = case, 0, False
    return model


def test_a_failed_run_is_repeated_once_with_half_the_step():
    from assessment.search.evaluation import RETRY_STEP_FACTOR
    case = _FlakyCase(fails_at_steps=(0.01,))
    model = _model_on(case)
    assert model.transient(None, 1.0) == ("result", 0.01 * RETRY_STEP_FACTOR)
    assert case.calls == [0.01, 0.01 * RETRY_STEP_FACTOR] and model._retried_now   # counted once per evaluation
    assert case.time_step_s == 0.01                        # the case's own step afterwards


def test_a_run_failing_twice_fails_with_both_reasons():
    from vehicles.contract import SimulationError
    case = _FlakyCase(fails_at_steps=(0.01, 0.005))
    model = _model_on(case)
    with pytest.raises(SimulationError, match=r"diverged at step 0.01; repeated with the time step times 0.5: "
                                              r"diverged at step 0.005"):
        model.transient(None, 1.0)
    assert not model._retried_now and case.time_step_s == 0.01


def test_a_model_without_the_capability_keeps_a_failure_a_failure():
    from vehicles.contract import SimulationError
    case = _FlakyCase(fails_at_steps=(0.01,))
    case.retries_with_reduced_step = False
    with pytest.raises(SimulationError, match="diverged at step 0.01$"):
        _model_on(case).transient(None, 1.0)
    assert case.calls == [0.01]
