"""``worst-angle``: the wind angle with the lowest critical wind speed."""
from __future__ import annotations


from assessment.settings.exit_codes import ExitCode
from assessment.commands.options import (
    prog, doc, Parser, positive_float, angle_range, input_options, new_folder_options, new_output_folder,
)

NAME = 'worst-angle'
"""The subcommand's name (None: the main command)."""


def parser():
    """Options of ``run_cwc.py worst-angle``."""
    from assessment.studies.wind_angle import DEFAULT_ANGLE_TOLERANCE_DEG, DEFAULT_GRID_STEP_DEG, DEFAULT_RANGE_DEG
    p = Parser(prog=prog() + " worst-angle",
                description="For each train speed and a_q, the wind angle with the lowest critical wind speed (grid, "
                            "then a bounded search), steady wind; u_cr over the wind angle as CSV and figure. See "
                            + doc("studies.md") + ".")
    input_options(p, method=False)
    lo, hi = DEFAULT_RANGE_DEG
    p.add_argument("--angles-deg", type=angle_range, default=DEFAULT_RANGE_DEG, metavar="LO:HI",
                   help=f"wind-angle range [deg] (default {lo:g}:{hi:g}: sin(beta) >= 0.5; " + doc("studies.md") + ")")
    p.add_argument("--grid-step-deg", type=positive_float, default=DEFAULT_GRID_STEP_DEG,
                   help=f"largest grid spacing before the bounded search [deg] (default {DEFAULT_GRID_STEP_DEG:g})")
    p.add_argument("--angle-tolerance-deg", type=positive_float, default=DEFAULT_ANGLE_TOLERANCE_DEG,
                   help=f"xatol of the bounded search [deg] (default {DEFAULT_ANGLE_TOLERANCE_DEG:g})")
    new_folder_options(p, "worst_angle.png")
    return p


def run(args, state=None):
    from assessment.io.inputs import Overrides, load_inputs
    from assessment.studies.wind_angle import REFERENCE_ANGLE_DEG, worst_angle_study, write_worst_angle
    new_output_folder(args)
    overrides = Overrides(model=args.model, train_speeds_kmh=args.speeds_kmh, a_q_ms2=args.aq)
    inputs = load_inputs(args.vehicle, args.scenario, args.aero, None, overrides, strict=args.strict)
    lo, hi = args.angles_deg
    results = worst_angle_study(inputs, lo, hi, args.grid_step_deg, args.angle_tolerance_deg)
    note = "ILLUSTRATIVE coefficients" if inputs.vehicle.aerodynamics.illustrative else ""
    for path in write_worst_angle(args.out, results, REFERENCE_ANGLE_DEG, note, plot=not args.no_plot,
                                  max_wind_speed_ms=inputs.scenario.search.max_wind_speed_ms):
        print(path)
    failed = [r for r in results if r.status != "ok"]
    return ExitCode.POINTS_FAILED if failed else ExitCode.OK

