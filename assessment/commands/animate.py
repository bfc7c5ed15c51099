"""``animate``: one run of the multibody car, written to be watched."""
from __future__ import annotations

import sys

from assessment.commands.options import (
    Parser, doc, file_options, file_path, integer, new_output_folder, positive_float, prog,
)
from assessment.settings.exit_codes import ExitCode

NAME = 'animate'
"""The subcommand's name (None: the main command)."""


def parser():
    """Options of ``run_cwc.py animate``."""
    from assessment.settings.wind_models import WIND_MODELS
    from vehicles.registry import MODELS

    p = Parser(prog=prog() + " animate",
                description="Run one case of the multibody car and write what a user watches: Exudyn's solution file "
                            "(replayed by mbs.SolutionViewer), an end-view GIF and the wheel-rail contact figure at "
                            "the assessed instant; see " + doc("multibody.md") + ", 'What you see'.")
    p.add_argument("--speed-kmh", type=positive_float, required=True, help="train speed [km/h]")
    p.add_argument("--wind-speed", type=positive_float, required=True, help="(mean) wind speed [m/s]")
    p.add_argument("--out", type=file_path, required=True, help="output folder (new or empty; --force to reuse)")
    file_options(p)
    animated = next(name for name, entry in MODELS.items() if entry.animated)
    p.add_argument("--model", choices=sorted(MODELS), default=animated, help=f"vehicle model (default {animated})")
    p.add_argument("--wind", choices=sorted(WIND_MODELS), help="wind model (default: the scenario's)")
    p.add_argument("--aq", type=float, help="a_q [m/s^2] (default: the scenario's first)")
    p.add_argument("--wind-angle-deg", type=float, help="wind angle [deg] (90 = crosswind)")
    p.add_argument("--wind-side", choices=("right", "left"), help="side the wind comes from")
    p.add_argument("--seed", type=integer, help="stochastic: base seed of the random phases (realisation 0 is run)")
    p.add_argument("--exaggeration", type=positive_float, default=3.0,
                   help="factor on the displacements and rotations in the animation (default 3)")
    p.add_argument("--frame-period-s", type=positive_float, default=0.5,
                   help="simulated time between GIF frames [s] (default 0.5)")
    p.add_argument("--solution-period-s", type=positive_float,
                   help="write period of the solution file [s] (default 0.02, or the model's output sample period "
                        "if longer)")
    p.add_argument("--force", action="store_true", help="write into a folder that is not empty")
    p.add_argument("--strict", action="store_true", help="refuse vehicle data outside its plausibility envelope")
    p.add_argument("--quiet", action="store_true", help="only errors on stderr")
    p.add_argument("--debug", action="store_true", help="tracebacks and debug logging")
    return p


def run(args, state=None):
    from assessment.io.animation import animate
    from assessment.io.inputs import Overrides, load_inputs
    new_output_folder(args)
    overrides = Overrides(model=args.model, method="transient", train_speeds_kmh=(args.speed_kmh,),
                          a_q_ms2=None if args.aq is None else (args.aq,), wind_angle_deg=args.wind_angle_deg,
                          wind_side=args.wind_side, wind=args.wind, seed=args.seed)
    inputs = load_inputs(args.vehicle, args.scenario, args.aero, (), overrides,   # no reference curves drawn
                         strict=args.strict)
    from vehicles.contract import SimulationError
    try:
        summary = animate(inputs, args.out, args.wind_speed, exaggeration=args.exaggeration,
                          frame_period_s=args.frame_period_s, solution_period_s=args.solution_period_s,
                          progress=None if args.quiet else (lambda text: print(text, file=sys.stderr)))
    except SimulationError as err:     # e.g. beyond overturning: the run has no result to show
        print(f"{prog()} animate: the run failed: {err}; {args.out / 'solution.txt'} holds the states up to "
              "the failure (a lower --wind-speed stays below overturning)", file=sys.stderr)
        return ExitCode.POINTS_FAILED
    if not args.quiet:
        print(f"wrote {', '.join(summary['written'])} in {args.out} in {summary['total_s']:.1f} s")
    return ExitCode.OK

