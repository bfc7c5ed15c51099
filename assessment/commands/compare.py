"""``compare``: several finished runs on one HTML page."""
from __future__ import annotations

from pathlib import Path

from assessment.settings.exit_codes import ExitCode
from assessment.commands.options import prog, doc, Parser, file_path

NAME = 'compare'
"""The subcommand's name (None: the main command)."""


def parser():
    """Options of ``run_cwc.py compare``."""
    p = Parser(prog=prog() + " compare",
                description="Compare finished runs on one HTML page: their CWCs on one figure, their points side by "
                            "side, and exactly the inputs in which they differ; see " + doc("report.md") + ".")
    p.add_argument("results_dirs", type=file_path, nargs="+", metavar="DIR", help="run output folders (two or more)")
    p.add_argument("--out", type=file_path, default=Path("comparison.html"),
                   help="HTML file to write (default: comparison.html)")
    p.add_argument("--labels", help="comma-separated names of the runs (default: the folder names)")
    return p


def run(args, state=None):
    from assessment.report import write_comparison
    labels = None if args.labels is None else [s.strip() for s in args.labels.split(",")]
    print(write_comparison(args.results_dirs, args.out, labels))
    return ExitCode.OK

