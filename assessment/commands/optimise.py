"""``optimise``: vehicle parameters within bounds that maximise the smallest margin to the reference."""
from __future__ import annotations


from assessment.settings.exit_codes import ExitCode
from assessment.commands.options import (
    prog, doc, Parser, positive_int, file_path, positive_float, input_options, new_folder_options,
    new_output_folder,
)

NAME = 'optimise'
"""The subcommand's name (None: the main command)."""


def parser():
    """Options of ``run_cwc.py optimise``."""
    p = Parser(prog=prog() + " optimise",
                description="Vehicle parameters within bounds that maximise the smallest margin of the CWC to the "
                            "reference curve (scipy.optimize, bounded); history CSV, JSON, figure. See "
                            + doc("studies.md") + ".")
    p.add_argument("--param", action="append", required=True, metavar="KEY.PATH=LO:HI",
                   help="parameter and its bounds (absolute values), e.g. mechanics.secondary.height=0.8:1.2; "
                        "repeat for several")
    p.add_argument("--xatol-rel", type=positive_float, default=1e-3,
                   help="parameter tolerance as a fraction of each bound interval (default 1e-3)")
    p.add_argument("--max-evaluations", type=positive_int, default=60, help="budget of CWC evaluations (default 60)")
    input_options(p, aq_help="a_q values [m/s^2] (only those with a reference curve count)")
    p.add_argument("--reference", type=file_path, action="append", help="reference curve YAML (repeatable; replaces "
                   "the scenario's)")
    new_folder_options(p, "optimisation.png")
    return p


def run(args, state=None):
    from assessment.io.inputs import Overrides, load_inputs
    from assessment.studies.optimisation import Bound, optimise, write_optimisation
    new_output_folder(args)
    overrides = Overrides(model=args.model, method=args.method, train_speeds_kmh=args.speeds_kmh, a_q_ms2=args.aq)
    inputs = load_inputs(args.vehicle, args.scenario, args.aero, args.reference, overrides, strict=args.strict)
    bounds = [Bound.parse(text) for text in args.param]
    result = optimise(inputs, bounds, args.xatol_rel, args.max_evaluations)
    illustrative = inputs.vehicle.aerodynamics.illustrative or any(r.illustrative for r in inputs.references)
    note = "ILLUSTRATIVE coefficients or reference curve" if illustrative else ""
    for path in write_optimisation(args.out, result, note, plot=not args.no_plot):
        print(path)
    best = ", ".join(f"{b.parameter.key} = {v:.6g}" for b, v in zip(result.bounds, result.best.values, strict=True))
    print(f"best: {best}; smallest margin {result.best.margin_ms:.3f} m/s at {result.best.critical_point} "
          f"({len(result.history)} evaluations, {result.method}: {result.message})")
    for at_bound in result.at_bounds:      # the search ended on a bound: widen it, if the design allows
        print(at_bound.message())
    return ExitCode.OK

