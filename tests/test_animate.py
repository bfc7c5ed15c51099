"""``run_cwc.py animate``: one multibody run with Exudyn's solution file, the end-view GIF and the contact
figure; its solution file against the run's own samples; bad options exit 2 naming the option."""
import json

import numpy as np
import pytest
import yaml
from PIL import Image

import run_cwc
from assessment.settings.resources import default_scenario_file
from vehicles.multibody.views import read_solution_file

END_S = 4.0
PERIOD_S = 0.05


@pytest.fixture(scope="module")
def animated(tmp_path_factory):
    folder = tmp_path_factory.mktemp("animate")
    scenario = yaml.safe_load(default_scenario_file().read_text())
    scenario["solver"]["end_time_s"] = END_S
    scenario_file = folder / "short.yaml"
    scenario_file.write_text(yaml.safe_dump(scenario))
    out = folder / "out"
    code = run_cwc.main(["animate", "--speed-kmh", "200", "--wind-speed", "28", "--scenario", str(scenario_file),
                         "--solution-period-s", str(PERIOD_S), "--frame-period-s", "0.25", "--out", str(out),
                         "--quiet"])
    return code, out


def test_it_writes_the_files_it_lists(animated):
    code, out = animated
    assert code == 0
    summary = json.loads((out / "animate.json").read_text())
    assert sorted(summary["written"]) == sorted(p.name for p in out.iterdir())
    assert summary["model"] == "multibody" and summary["train_speed_kmh"] == 200.0
    assert summary["wind_speed_ms"] == 28.0 and summary["end_time_s"] == pytest.approx(END_S)


def test_solution_file_rows_follow_the_period_and_hold_the_sampled_states(animated):
    _, out = animated
    summary = json.loads((out / "animate.json").read_text())
    sol = read_solution_file(out / "solution.txt")
    assert summary["solution_write_period_s"] == pytest.approx(PERIOD_S)
    assert len(sol["time_s"]) == summary["solution_rows"] == round(END_S / PERIOD_S) + 1
    np.testing.assert_allclose(np.diff(sol["time_s"]), PERIOD_S, rtol=1e-9)
    sampled = summary["car_body_sampled"]                     # the run's own sample at the assessed instant
    j = int(np.argmin(np.abs(sol["time_s"] - sampled["time_s"])))
    assert sol["time_s"][j] == pytest.approx(sampled["time_s"]) == pytest.approx(END_S)
    k = summary["car_body_ode2_index"]
    lee = 1.0 if summary["wind_side"] == "right" else -1.0
    assert lee * sol["ode2"][j, k + 1] == pytest.approx(sampled["lateral_to_lee_m"], abs=1e-9)
    assert -lee * sol["ode2"][j, k + 3] == pytest.approx(sampled["roll_to_lee_rad"], abs=1e-9)
    assert sampled["lateral_to_lee_m"] > 0.02


def test_the_gif_moves_and_states_its_exaggeration(animated):
    _, out = animated
    summary = json.loads((out / "animate.json").read_text())
    with Image.open(out / "end_view.gif") as gif:
        assert gif.n_frames == summary["gif_frames"] == round(END_S / 0.25) + 1
        first = np.asarray(gif.convert("RGB"), dtype=float)
        gif.seek(gif.n_frames - 1)
        last = np.asarray(gif.convert("RGB"), dtype=float)
    assert np.abs(first - last).mean() > 0.5                 # the car has moved between the first and last frame
    assert summary["exaggeration"] == 3.0


def test_the_contact_figure_is_written(animated):
    _, out = animated
    summary = json.loads((out / "animate.json").read_text())
    contact = json.loads((out / "contact.json").read_text())
    assert contact["wheels"]["lee"]["contact_angle_rad"] == summary["lee_contact_angle_rad"]
    assert contact["time_s"] == pytest.approx(END_S)
    assert (out / "contact.png").stat().st_size > 10_000


@pytest.mark.parametrize("argv, option", [
    (["--speed-kmh", "200", "--wind-speed", "-3"], "--wind-speed"),
    (["--speed-kmh", "fast", "--wind-speed", "20"], "--speed-kmh"),
    (["--speed-kmh", "200", "--wind-speed", "20", "--exaggeration", "0"], "--exaggeration"),
    (["--speed-kmh", "200", "--wind-speed", "20", "--model", "five_mass"], "--model"),
    (["--speed-kmh", "200", "--wind-speed", "500"], "--wind-speed"),
    (["--speed-kmh", "200", "--wind-speed", "20", "--wind", "hurricane"], "--wind"),
])
def test_a_bad_option_exits_2_naming_it(tmp_path, capsys, argv, option):
    assert run_cwc.main(["animate", *argv, "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err
    assert option in err and "input error" in err
    assert not (tmp_path / "o").exists()


def test_a_folder_that_is_not_empty_is_refused(tmp_path, capsys):
    (tmp_path / "keep.txt").write_text("mine")
    assert run_cwc.main(["animate", "--speed-kmh", "200", "--wind-speed", "20", "--out", str(tmp_path)]) == 2
    assert "--out" in capsys.readouterr().err and (tmp_path / "keep.txt").read_text() == "mine"


def test_a_failed_run_exits_3_and_says_so(tmp_path, capsys, monkeypatch):
    import assessment.io.animation
    from vehicles.contract import SimulationError

    def failing(*args, **kwargs):
        raise SimulationError("dynamic solver failed: overturned")

    monkeypatch.setattr(assessment.io.animation, "animate", failing)
    assert run_cwc.main(["animate", "--speed-kmh", "300", "--wind-speed", "25", "--out", str(tmp_path / "o")]) == 3
    err = capsys.readouterr().err
    assert "the run failed: dynamic solver failed: overturned" in err and "--wind-speed" in err
