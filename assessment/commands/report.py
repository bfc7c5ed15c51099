"""``report``: the self-contained HTML report of a finished run."""
from __future__ import annotations


from assessment.settings.exit_codes import ExitCode
from assessment.commands.options import prog, doc, Parser, positive_int, file_path, issuer_options, issuer_of

NAME = 'report'
"""The subcommand's name (None: the main command)."""


def parser():
    """Options of ``run_cwc.py report``."""
    p = Parser(prog=prog() + " report",
                description="Write the report of a finished run: one self-contained HTML file (verdict, CWC, points, "
                            "time histories, every input with its source, constants, provenance); see "
                            + doc("report.md") + ".")
    p.add_argument("results_dir", type=file_path, metavar="RESULTS_DIR",
                   help="the run's output folder (--out of the run)")
    p.add_argument("--out", type=file_path, help="HTML file to write (default: RESULTS_DIR/report.html)")
    p.add_argument("--incomplete", action="store_true",
                   help="report a run that did not finish (marked incomplete) instead of refusing it")
    p.add_argument("--max-time-histories", type=positive_int, default=None, metavar="N",
                   help="embed at most N time-history figures (default 40; the others are listed)")
    issuer_options(p)
    return p


def run(args, state=None):
    from assessment.report import write_report
    options = {} if args.max_time_histories is None else {"max_time_histories": args.max_time_histories}
    print(write_report(args.results_dir, args.out, allow_incomplete=args.incomplete, issuer=issuer_of(args), **options))
    return ExitCode.OK

