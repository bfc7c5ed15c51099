"""``sensitivity``: the critical wind speed's derivatives with respect to vehicle parameters."""
from __future__ import annotations

import sys

from assessment.settings.exit_codes import ExitCode
from assessment.commands.options import prog, doc, Parser, jobs, file_path, positive_float, input_options

NAME = 'sensitivity'
"""The subcommand's name (None: the main command)."""


def parser():
    """Options of ``run_cwc.py sensitivity``."""
    from assessment.studies.sensitivity import DEFAULT_RELATIVE_STEP
    from assessment.runs.local_executor import DEFAULT_START_METHOD, START_METHODS
    p = Parser(prog=prog() + " sensitivity",
                description="Central differences du_cr/dp and elasticities (p/u_cr) du_cr/dp of the critical wind "
                            "speed for vehicle, coefficient or scenario parameters; all perturbed points in one "
                            "sweep (parallel, resumable); CSV, JSON, tornado figure. See " + doc("studies.md") + ".")
    p.add_argument("--param", action="append", required=True, metavar="KEY.PATH[,KEY.PATH]",
                   help="numeric key path of the vehicle file (mechanics.car_body.mass), of the coefficients "
                        "(aerodynamics.c_mx: every entry scaled) or of the scenario (scenario.air_density); "
                        "comma-separated and/or repeated")
    p.add_argument("--rel-step", type=positive_float, default=DEFAULT_RELATIVE_STEP,
                   help=f"relative step h of the central differences (default {DEFAULT_RELATIVE_STEP:g}; the "
                        "choice against the search tolerance: " + doc("studies.md") + ")")
    input_options(p)
    p.add_argument("--jobs", type=jobs, help="worker processes (default: the number of cores; 1 for the static "
                   "steady path)")
    p.add_argument("--start-method", choices=START_METHODS, default=DEFAULT_START_METHOD,
                   help=f"how worker processes start (default {DEFAULT_START_METHOD})")
    p.add_argument("--tornado-speed-kmh", type=float, help="train speed of the tornado figure (default: the highest)")
    p.add_argument("--out", type=file_path, required=True, help="output folder (its points/ hold the sweep's records)")
    p.add_argument("--resume", action="store_true", help="continue the study stored in --out")
    p.add_argument("--force", action="store_true", help="delete the study stored in --out and start again")
    p.add_argument("--no-plot", action="store_true", help="do not write sensitivity.png")
    p.add_argument("--quiet", action="store_true", help="only errors on stderr")
    return p


def run(args, state=None):
    from assessment.io.inputs import Overrides, load_inputs
    from assessment.io.outputs import check_output_folder
    from assessment.runs.progress import Progress
    from assessment.runs.store import prepare
    from assessment.studies.sensitivity import plan_sensitivity, sensitivity_study, write_sensitivity
    check_output_folder(args.out, resume=args.resume, force=args.force)
    overrides = Overrides(model=args.model, method=args.method, train_speeds_kmh=args.speeds_kmh, a_q_ms2=args.aq)
    inputs = load_inputs(args.vehicle, args.scenario, args.aero, None, overrides, strict=args.strict)
    keys = [k.strip() for group in args.param for k in group.split(",") if k.strip()]
    plan = plan_sensitivity(inputs, keys, args.rel_step)   # a bad --param or --rel-step creates no folder
    store = prepare(args.out, resume=args.resume, force=args.force)
    try:
        result = sensitivity_study(inputs, plan, store=store, resume=args.resume, jobs=args.jobs,
                                   progress=Progress(quiet=args.quiet), start_method=args.start_method)
        note = "ILLUSTRATIVE coefficients" if inputs.vehicle.aerodynamics.illustrative else ""
        files = write_sensitivity(args.out, result, args.tornado_speed_kmh, note=note, plot=not args.no_plot)
    finally:
        store.release()
    for path in files:
        print(path)
    if result.failures:
        print(f"{len(result.failures)} rows without a valid critical wind speed (see sensitivity.json)",
              file=sys.stderr)
        return ExitCode.POINTS_FAILED
    return ExitCode.OK

