"""``contact-geometry``: the rigid wheel-rail contact geometry characteristic of a profile pair."""
from __future__ import annotations


from assessment.settings.exit_codes import ExitCode
from assessment.commands.options import prog, Parser, file_path

NAME = 'contact-geometry'
"""The subcommand's name (None: the main command)."""


def parser():
    """Options of ``run_cwc.py contact-geometry``."""
    p = Parser(prog=prog() + " contact-geometry",
                description="Rigid wheel-rail contact geometry characteristic (y positive towards the right "
                            "rail). Defaults: the project's S1002 wheel and UIC 60 rail profiles.")
    p.add_argument("--wheel", type=file_path, help="SIMPACK wheel profile (.prw); default: generated S1002")
    p.add_argument("--rail", type=file_path, help="SIMPACK rail profile (.prr); default: generated UIC 60")
    p.add_argument("--rail-gauge-side", choices=("-y", "+y"), default="-y",
                   help="side of the rail file's y axis that faces the track centre (default -y)")
    p.add_argument("--gauge-mm", type=float, default=1435.0, help="track gauge [mm]")
    p.add_argument("--flange-back-mm", type=float, default=1360.0, help="flange-back spacing [mm]")
    p.add_argument("--radius-mm", type=float, default=460.0, help="nominal rolling radius [mm]")
    p.add_argument("--rail-cant", type=float, default=0.025,
                   help="rail inclination as a ratio (1:40 = 0.025); 0 for an already canted rail file")
    p.add_argument("--y-mm", default="-10:10:0.5", help="lateral displacements START:STOP:STEP [mm]")
    p.add_argument("--alpha-mm", type=float, default=0.0,
                   help="regularisation alpha of eq. (8) for the reported contact point [mm]; 0 = rigid")
    p.add_argument("--out", type=file_path, required=True, help="output CSV file")
    p.add_argument("--no-plot", action="store_true", help="do not write the PNG next to the CSV")
    return p


def prepare_argv(argv):
    """``--y-mm -10:10:0.5``: argparse would take the negative range for an option."""
    out = list(argv)
    for i in range(len(out) - 1):
        if out[i] == "--y-mm" and out[i + 1].startswith("-"):
            out[i:i + 2] = [f"--y-mm={out[i + 1]}", ""]
    return [a for a in out if a != ""]


def run(args, state=None):
    import json

    from assessment.io.contact_geometry import contact_geometry, lateral_range_mm
    summary = contact_geometry(args.out, lateral_range_mm(args.y_mm), wheel=args.wheel, rail=args.rail,
                               rail_gauge_side=args.rail_gauge_side, gauge_mm=args.gauge_mm,
                               flange_back_mm=args.flange_back_mm, radius_mm=args.radius_mm,
                               rail_cant=args.rail_cant, alpha_mm=args.alpha_mm, plot=not args.no_plot)
    print(json.dumps(summary, indent=1))
    return ExitCode.OK

