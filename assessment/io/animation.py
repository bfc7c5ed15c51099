"""One run of the multibody car that a user can watch: Exudyn's solution file, an end-view GIF, the contact figure.

:func:`animate` is what ``run_cwc.py animate`` calls (and an interactive session the same way): it opens
the case of one point as a CWC run does (``assessment.search.evaluation.open_point_case``, with graphics on the
bodies), runs the wind model's first run at one wind speed with Exudyn's coordinates solution file switched
on, and writes into the output folder:

* ``solution.txt``: Exudyn's coordinates solution file (text), which ``mbs.SolutionViewer`` replays on the
  same system (docs/examples/interactive_session.py);
* ``end_view.gif``: the car body, the leading running gear's bogie frame, leading wheelset and track body
  seen from behind, displacements exaggerated by a stated factor (``assessment.plots.multibody``);
* ``contact.png`` with ``contact.csv`` and ``contact.json``: the wheel-rail contact of that wheelset at the
  assessed instant (seed Fig. 18);
* ``animate.json``: what was run and written.

Batch runs never write solution files; only this does.
"""
from __future__ import annotations

import json
import time
from pathlib import Path

from assessment.io.inputs import Inputs
from vehicles.registry import MODELS
from wind.records import InputError

SOLUTION_FILE = "solution.txt"
GIF_FILE = "end_view.gif"
CONTACT_FILE = "contact.csv"
SUMMARY_FILE = "animate.json"
SOLUTION_PERIOD_S = 0.02
"""Default write period of the solution file [s] (a smooth replay at 50 frames per second)."""


def animate(inputs: Inputs, out, wind_speed_ms: float, *, exaggeration: float = 3.0, frame_period_s: float = 0.5,
            solution_period_s: float | None = None, progress=None) -> dict:
    """Run one case with Exudyn's solution file and write the files a user watches.

    Parameters
    ----------
    inputs : assessment.io.inputs.Inputs
        Vehicle and scenario; the point is the scenario's first train speed and first a_q, its wind model,
        wind angle and side (the first realisation of a stochastic model, the first run of a gust).
    out : str or Path
        Output folder (created).
    wind_speed_ms : float
        (Mean) wind speed [m/s].
    exaggeration : float
        Factor on the bodies' displacements and roll in the animation.
    frame_period_s : float
        Simulated time between frames of the GIF [s].
    solution_period_s : float, optional
        Write period of the solution file [s], rounded to a multiple of the time step; default
        :data:`SOLUTION_PERIOD_S` or the model's output sample period if that is longer.
    progress : callable, optional
        Called with a line of text at each stage.

    Returns
    -------
    dict
        The summary written to ``animate.json``: the settings, the files, the assessed instant, the lee and
        windward contact angles there, timings, and ``car_body_ode2_index`` (the first of the car body's
        six columns among the solution file's ODE2 coordinates) with the car body's sampled lateral
        displacement and roll at the assessed instant (``car_body_sampled``, towards the lee side).

    Raises
    ------
    wind.records.InputError
        A model without bodies to show, or a wind speed beyond the scenario's search range.
    """
    from assessment.search.evaluation import PointModel, filtered_unloading, open_point_case
    from assessment.plots.multibody import animate_end_view, plot_contact_view
    from vehicles.multibody.views import save_contact_data
    from assessment.settings.wind_models import wind_model
    from vehicles.multibody.views import end_view
    from wind.units import kmh_to_ms

    say = progress or (lambda text: None)
    scenario = inputs.scenario
    animated = [name for name, entry in MODELS.items() if entry.animated]
    if not MODELS[scenario.model].animated:
        raise InputError(f"--model {scenario.model}: animate shows the bodies of the {' or '.join(animated)} model "
                         f"(this one has no wheels or track to show); give --model {animated[0]}")
    if not 0.0 < wind_speed_ms <= scenario.search.max_wind_speed_ms:
        raise InputError(f"--wind-speed {wind_speed_ms:g}: expected a wind speed above 0 and at most the scenario's "
                         f"search.max_wind_speed_ms ({scenario.search.max_wind_speed_ms:g} m/s)")
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    speed_kmh, a_q = float(scenario.train_speeds_kmh[0]), float(scenario.a_q_ms2[0])
    wind = wind_model(scenario.wind_model)
    realisation = wind.realisations(scenario)[0]
    t0 = time.perf_counter()
    say(f"opening the {scenario.model} case at {speed_kmh:g} km/h, a_q = {a_q:g} m/s^2")
    with open_point_case(inputs.vehicle, scenario, kmh_to_ms(speed_kmh), a_q, graphics=True) as case:
        model = PointModel(case, inputs.vehicle, scenario, kmh_to_ms(speed_kmh), realisation)
        run = wind.runs(model.ctx, wind_speed_ms)[0]
        period = solution_period_s or max(SOLUTION_PERIOD_S, case.sample_period_s)
        every = max(1, round(period / case.time_step_s))
        case.solution_file = out / SOLUTION_FILE
        case.solution_write_period_s = every * case.time_step_s
        say(f"running {run.end_time_s:g} s of {wind.label} at {wind_speed_ms:g} m/s "
            f"(solution file every {case.solution_write_period_s:g} s)")
        t_run = time.perf_counter()
        result = case.transient(run.history, run.end_time_s)
        run_s = time.perf_counter() - t_run
        case.solution_file = None
        filtered = filtered_unloading(result, scenario)
        instant = wind.assessed_instant(scenario, [result.time_s], [filtered])
        view = case.contact_view(instant.time_s, case.leading_wheelset(instant.gear))
        extra = {"gear": instant.gear, "unloading_filtered": instant.value, "wind_speed_ms": float(wind_speed_ms)}
        save_contact_data(view, out / CONTACT_FILE, extra)
        motion = end_view(case, out / SOLUTION_FILE, gear=instant.gear)
        car_index = case.mbs.GetNodeODE2Index(case.handles.nodes["car_body"])
        car_sampled = {"time_s": instant.time_s,
                       "lateral_to_lee_m": float(result.channels["car_body_lateral_to_lee_m"][instant.sample]),
                       "roll_to_lee_rad": float(result.channels["car_body_roll_to_lee_rad"][instant.sample])}
        rows = len(motion["time_s"])
        write_period = case.solution_write_period_s
        end_time = float(result.time_s[-1])
    _save(plot_contact_view({**view, **extra}), out / "contact.png")
    say(f"drawing {GIF_FILE}")
    t_gif = time.perf_counter()
    title = f"{speed_kmh:g} km/h, {wind.label} {wind_speed_ms:g} m/s"
    frames = animate_end_view(motion, out / GIF_FILE, exaggeration, frame_period_s, title)
    lee = view["wheels"]["lee"]
    summary = {
        "files": {"solution": SOLUTION_FILE, "animation": GIF_FILE, "contact_figure": "contact.png",
                  "contact_data": [CONTACT_FILE, "contact.json"]},
        "vehicle_file": inputs.vehicle.vehicle_file, "scenario_file": inputs.scenario_file,
        "model": scenario.model, "wind_model": scenario.wind_model, "realisation": int(realisation),
        "train_speed_kmh": speed_kmh, "a_q_ms2": a_q, "wind_speed_ms": float(wind_speed_ms),
        "wind_angle_deg": float(scenario.wind_angle_deg), "wind_side": scenario.wind_side,
        "end_time_s": end_time, "time_step_s": case.time_step_s,
        "solution_write_period_s": write_period, "solution_rows": rows,
        "gif_frames": frames, "frame_period_s": float(frame_period_s), "exaggeration": float(exaggeration),
        "assessed_instant": {"time_s": instant.time_s, "gear": instant.gear, "unloading_filtered": instant.value},
        "car_body_ode2_index": int(car_index),
        "car_body_sampled": car_sampled,
        "lee_contact_angle_rad": lee["contact_angle_rad"], "windward_contact_angle_rad":
            view["wheels"]["windward"]["contact_angle_rad"],
        "run_s": round(run_s, 3), "gif_s": round(time.perf_counter() - t_gif, 3),
        "total_s": round(time.perf_counter() - t0, 3),
        "replay": "open the same case with graphics=True, run it with case.solution_file set, then "
                  "case.mbs.SolutionViewer(exudyn.utilities.LoadSolutionFile(file)); see "
                  "docs/examples/interactive_session.py",
    }
    summary["written"] = [SOLUTION_FILE, GIF_FILE, "contact.png", CONTACT_FILE, "contact.json", SUMMARY_FILE]
    (out / SUMMARY_FILE).write_text(json.dumps(summary, indent=1) + "\n", encoding="utf-8")
    return summary


def _save(fig, path) -> None:
    import matplotlib.pyplot as plt

    try:
        fig.savefig(path, dpi=110)
    finally:
        plt.close(fig)
