"""``risk``: the probability per passage that the crosswind exceeds a run's CWC under a wind climate."""
from __future__ import annotations

import sys

from assessment.settings.exit_codes import ExitCode
from assessment.commands.options import prog, doc, input_file, Parser, file_path

NAME = 'risk'
"""The subcommand's name (None: the main command)."""


def parser():
    """Options of ``run_cwc.py risk``."""
    p = Parser(prog=prog() + " risk",
                description="Probability per passage that the crosswind exceeds the CWC of a finished run, on a "
                            "line under a site wind climate (Weibull per direction sector); see "
                            + doc("studies.md") + ".")
    p.add_argument("results_dir", type=file_path, metavar="RESULTS_DIR", help="the run's output folder (its cwc.csv)")
    p.add_argument("--climate", type=input_file("climates"), required=True,
                   help="wind climate YAML (sectors, line bearing, running speeds), or a shipped one's name: "
                        "illustrative_climate is shipped (copy-inputs copies it)")
    p.add_argument("--aq", type=float, default=0.0, help="a_q of the CWC to use [m/s^2] (default 0)")
    p.add_argument("--method", choices=("normal-component", "wind-angle"), default="normal-component",
                   help="normal-component (default): the run's CWC against the wind's component normal to the "
                        "track; wind-angle: RESULTS_DIR is a worst-angle study, u_cr over the wind angle against "
                        "the whole wind of each sector (" + doc("studies.md") + ")")
    p.add_argument("--out", type=file_path, help="folder for risk.csv, risk.json, risk.png (default: RESULTS_DIR)")
    p.add_argument("--no-plot", action="store_true", help="do not write risk.png")
    return p


def run(args, state=None):
    from assessment.studies.risk import line_risk, load_climate, read_angle_grid, read_critical_curve, write_risk
    climate = load_climate(args.climate)
    read = read_angle_grid if args.method == "wind-angle" else read_critical_curve
    result = line_risk(read(args.results_dir, args.aq), climate, str(args.climate))
    out = args.out or args.results_dir
    for path in write_risk(out, result, plot=not args.no_plot):
        print(path)
    if climate.illustrative:
        print("note: the climate is ILLUSTRATIVE (its file says so): the probabilities describe no real site",
              file=sys.stderr)
    return ExitCode.OK

