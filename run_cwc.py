#!/usr/bin/env python3
"""Characteristic wind curve (CWC) of a railway vehicle under crosswind, EN 14067-6 style.

Usage (defaults: the shipped vehicle and scenario, output in results/):

    python run_cwc.py [--vehicle FILE] [--scenario FILE] [--model five_mass] [--wind steady] [--out DIR] ...
    python run_cwc.py contact-geometry --help
    python run_cwc.py copy-inputs DIR
    python run_cwc.py report RESULTS_DIR [--out FILE.html]
    python run_cwc.py compare DIR1 DIR2 [...] [--out FILE.html]
    python run_cwc.py risk RESULTS_DIR --climate FILE [--aq 0] [--out DIR]
    python run_cwc.py worst-angle [--model quasi_static] [--angles-deg 30:150] --out DIR
    python run_cwc.py sensitivity --param KEY.PATH[,KEY.PATH...] [--rel-step 0.05] --out DIR
    python run_cwc.py optimise --param KEY.PATH=LO:HI [--param ...] --out DIR

Exit codes (assessment/exit_codes.py): 0 success; 2 input error (the message names the file, the key
path or the option and what was expected; also an output folder that the run could not write, that is
in use, or not empty without --resume/--force); 3 some points have no valid critical wind speed (see
their status and reason in cwc.csv); 4 internal error (rerun with --debug for a traceback); 130
interrupted (Ctrl-C or SIGTERM, at any stage): finished points are stored, continue with --resume.

This file parses the command line and dispatches to the library (``assessment.inputs``,
``assessment.cwc``, ``assessment.outputs``, ``assessment.contact_geometry``), which an interactive
session calls the same way (docs/examples/compute_cwc.py).
"""
import os

# One BLAS thread per process: the sweep runs one process per core, and numpy's default thread pool in
# each of them only competes for the same cores (two concurrent transient runs: 22-26 s with the default,
# 17-20 s with one thread, identical results; docs/benchmarks.md). Set before numpy is imported.
for _name in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_name, "1")

import argparse
import difflib
import logging
import math
import signal
import sys
import time
import traceback
from dataclasses import dataclass
from pathlib import Path

from assessment import checkpoints
from assessment.exit_codes import ExitCode

log = logging.getLogger("run_cwc")
MAX_RANGE_POINTS = 10_000
"""Most values a START:STOP:STEP or 'a,b,c' option may give (the scenario's lists have the same bound)."""
MAX_JOBS = 1024
"""Most worker processes --jobs may ask for."""


def _prog() -> str:
    """The program's name as it was started: ``run-cwc`` (the installed command) or ``run_cwc.py``."""
    return "run-cwc" if Path(sys.argv[0]).name == "run-cwc" else "run_cwc.py"


def _doc(page: str) -> str:
    """Where a documentation page is on this installation (``assessment.resources.doc``)."""
    from assessment.resources import doc
    return doc(page)


def _input(kind: str):
    """An input file option that also takes the name of a shipped input (``assessment.resources.shipped_input``):
    an existing file is taken as it is; a shipped name gives the shipped file; anything else is refused,
    naming the shipped ones."""
    from assessment.resources import INPUT_KINDS, shipped_input, shipped_inputs

    def parse(text):
        path = _path(text)
        if path.exists():
            return path
        shipped = shipped_input(kind, text)
        if shipped is not None:
            return shipped
        names = ", ".join(shipped_inputs(kind)) or "none"
        raise argparse.ArgumentTypeError(f"no file {_shown(text)}, and no shipped {INPUT_KINDS[kind]} of that name "
                                         f"(shipped: {names}; `{_prog()} copy-inputs --list` lists them all)")
    parse.__name__ = f"{INPUT_KINDS[kind]} file"   # argparse names the type in its messages
    return parse


def _shown(text):
    """An option's text for an error message, shortened."""
    return repr(text if len(text) <= 60 else text[:57] + "...")


def _did_you_mean(parser: argparse.ArgumentParser, message: str) -> str:
    """`` (did you mean --speeds-kmh?)`` for argparse's error ``message`` about a mistyped option (unrecognized or
    ambiguous) or an invalid choice: the nearest option strings of ``parser`` or choices of the option
    (``difflib``'s closeness, 0.6 or more; several when they are equally close); '' when none is near."""
    import ast
    import re

    def nearest(word: str, candidates) -> list[str]:
        scores = {c: difflib.SequenceMatcher(None, word, c).ratio() for c in dict.fromkeys(candidates)}
        best = max(scores.values(), default=0.0)
        return [c for c, score in scores.items() if score >= max(best, 0.6)]

    options = [o for o in parser._option_string_actions if o.startswith("--")]
    hints = []
    if match := re.match(r"unrecognized arguments: (.*)", message, re.S):
        typed = [token.split("=", 1)[0] for token in match.group(1).split() if token.startswith("--")]
        pairs = [(word, " or ".join(near)) for word in typed if (near := nearest(word, options))]
        hints = [near if len(pairs) == 1 else f"{near} for {word}" for word, near in pairs]
    elif match := re.match(r"ambiguous option: (-[^=\s]*)\S* could match (.*)", message, re.S):
        hints = [" or ".join(nearest(match.group(1), [c.strip() for c in match.group(2).split(",")]))]
    elif match := re.match(r"argument (\S+): invalid choice: (.*?) \(choose from", message, re.S):
        action = next((parser._option_string_actions[name] for name in match.group(1).split("/")
                       if name in parser._option_string_actions), None)
        if action is None:      # a positional argument: argparse names it by its metavar or dest
            action = next((a for a in parser._actions if match.group(1) in (a.metavar, a.dest)), None)
        try:
            value = str(ast.literal_eval(match.group(2)))
        except (ValueError, SyntaxError):
            value = match.group(2)
        if action is not None and action.choices:
            hints = [" or ".join(repr(c) for c in nearest(value, [str(c) for c in action.choices]))]
    hints = [h for h in hints if h]
    return f" (did you mean {', '.join(hints)}?)" if hints else ""


class _Formatter(argparse.HelpFormatter):
    """argparse's help layout, but a line never breaks inside a word or at its hyphens: a file path or an option
    in the help stays whole, to be copied."""

    def _split_lines(self, text, width):
        import textwrap
        return textwrap.wrap(self._whitespace_matcher.sub(" ", text).strip(), width, break_on_hyphens=False,
                             break_long_words=False)

    def _fill_text(self, text, width, indent):
        import textwrap
        return textwrap.fill(self._whitespace_matcher.sub(" ", text).strip(), width, initial_indent=indent,
                             subsequent_indent=indent, break_on_hyphens=False, break_long_words=False)


class _Parser(argparse.ArgumentParser):
    def __init__(self, *args, **kwargs):
        kwargs.setdefault("formatter_class", _Formatter)
        super().__init__(*args, **kwargs)

    def error(self, message):  # exit code 2 with our wording, and the nearest option or choice to a mistyped one
        self.print_usage(sys.stderr)
        print(f"{self.prog}: input error: {message}{_did_you_mean(self, message)}", file=sys.stderr)
        raise SystemExit(ExitCode.INPUT)


def _floats(text):
    """'120,140,160' or 'start:stop:step' (inclusive stop) -> tuple of at most MAX_RANGE_POINTS finite floats."""
    try:
        if ":" in text:
            start, stop, step = (float(x) for x in text.split(":"))
            if not all(math.isfinite(v) for v in (start, stop, step)):
                raise ValueError
            if step <= 0 or stop < start:
                raise argparse.ArgumentTypeError(f"expected 'start:stop:step' with stop >= start and a positive "
                                                 f"step, found {_shown(text)}")
            span = (stop - start) / step          # may be inf for a tiny step: compared before int()
            if span + 1 > MAX_RANGE_POINTS:
                raise argparse.ArgumentTypeError(f"{_shown(text)} gives {span + 1:.3g} values, at most "
                                                 f"{MAX_RANGE_POINTS} allowed")
            n = int(math.floor(span + 1e-9)) + 1
            return tuple(start + i * step for i in range(n))
        items = text.split(",")
        if len(items) > MAX_RANGE_POINTS:
            raise argparse.ArgumentTypeError(f"{_shown(text)} gives {len(items)} values, at most "
                                             f"{MAX_RANGE_POINTS} allowed")
        values = tuple(float(x) for x in items if x.strip())
        if not values or not all(math.isfinite(v) for v in values):
            raise ValueError
        return values
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected finite numbers 'a,b,c' or 'start:stop:step', found "
                                         f"{_shown(text)}") from None


def _positive_int(text, largest=None):
    expected = f"an integer from 1 to {largest}" if largest else "an integer >= 1"
    try:
        value = int(text) if len(text) <= 30 else None
    except ValueError:
        value = None
    if value is None or value < 1 or (largest and value > largest):
        raise argparse.ArgumentTypeError(f"expected {expected}, found {_shown(text)}")
    return value


def _jobs(text):
    return _positive_int(text, MAX_JOBS)


def _integer(text):
    """An integer option (its range is the record's to check); the text is never echoed whole."""
    try:
        if len(text) <= 400:
            return int(text)
    except ValueError:
        pass
    raise argparse.ArgumentTypeError(f"expected an integer, found {_shown(text)}")


def _path(text):
    """A file or folder name: not empty (Path('') would mean the current folder)."""
    if not text.strip():
        raise argparse.ArgumentTypeError(f"expected a file or folder name, found {text!r}")
    return Path(text)


def _seconds(text):
    try:
        value = float(text)
    except ValueError:
        value = math.nan
    if not 0.0 < value < math.inf:
        raise argparse.ArgumentTypeError(f"expected a number of seconds > 0, found {text!r}")
    return value


def _file_options(p) -> None:
    """--vehicle, --aero, --scenario: a file, or the name of a shipped one."""
    from assessment.resources import shipped_inputs
    p.add_argument("--vehicle", type=_input("vehicles"), help="vehicle YAML file, or a shipped vehicle's name ("
                   + ", ".join(shipped_inputs("vehicles")) + "; default: ice3_intermediate, an ICE 3-like coach)")
    p.add_argument("--aero", type=_input("aero"), help="aerodynamic coefficient YAML, or a shipped one's name "
                   "(overrides the vehicle's)")
    p.add_argument("--scenario", type=_input("scenarios"), help="scenario YAML file, or a shipped scenario's name "
                   "(default: default, the steady-wind scenario)")


def _input_options(p, method: bool = True, aq_help: str = "a_q values [m/s^2], e.g. '0,0.5,1'") -> None:
    """The options that choose a run's inputs, shared by the main command and the studies."""
    from vehicles.contract import METHODS
    from vehicles.registry import MODELS
    _file_options(p)
    p.add_argument("--model", choices=sorted(MODELS), help="vehicle model (default: the scenario's)")
    if method:
        p.add_argument("--method", choices=METHODS, help="solution path (default: the scenario's)")
    p.add_argument("--speeds-kmh", type=_floats, help="train speeds, '120,200,300' or '120:400:20'")
    p.add_argument("--aq", type=_floats, help=aq_help)
    p.add_argument("--strict", action="store_true",
                   help="refuse vehicle data outside its plausibility envelope (default: a warning; "
                        + _doc("vehicles.md") + ")")


def _version_text() -> str:
    """The tool's version and the installed Exudyn's (from the package metadata: no import of Exudyn)."""
    from importlib.metadata import PackageNotFoundError, version
    from assessment.version import TOOL_VERSION
    try:
        exudyn = version("exudyn")
    except PackageNotFoundError:
        exudyn = "not installed"
    return f"{_prog()} {TOOL_VERSION} (exudyn {exudyn})"


def build_parser():
    """The main command's options."""
    from assessment.sweep import DEFAULT_START_METHOD, START_METHODS
    from assessment.wind_models import WIND_MODELS
    p = _Parser(prog=_prog(), description=__doc__.split("\n\n")[0],
                epilog=f"subcommands ({_prog()} NAME --help): " + ", ".join(SUBCOMMANDS))
    _input_options(p)
    p.add_argument("--version", action="version", version=_version_text(),
                   help="print the tool's version (and Exudyn's) and exit")
    p.add_argument("--wind-angle-deg", type=float, help="wind angle [deg] (90 = crosswind)")
    p.add_argument("--wind-side", choices=("right", "left"), help="side the wind comes from")
    p.add_argument("--wind", choices=sorted(WIND_MODELS),
                   help="wind model (default: the scenario's); unsteady models imply --method transient")
    p.add_argument("--realisations", type=_positive_int, help="stochastic: realisations per point (Annex J)")
    p.add_argument("--seed", type=_integer, help="stochastic: base seed of the random phases")
    p.add_argument("--time-histories", action="store_true",
                   help="write the time histories of each point at its critical wind speed to "
                        "OUT/time_histories/ (transient runs; refused on the static path, which has none)")
    p.add_argument("--jobs", type=_jobs, help=f"worker processes, at most {MAX_JOBS} (default: the number of "
                   "cores; 1 for the static steady path)")
    p.add_argument("--start-method", choices=START_METHODS, default=DEFAULT_START_METHOD,
                   help=f"how worker processes start (default {DEFAULT_START_METHOD}; see "
                        + _doc("production-runs.md") + ")")
    p.add_argument("--executor", choices=("local", "dask"), default="local",
                   help="where the points are computed: local worker processes (default) or a Dask cluster "
                        "(needs the extra: pip install \"crosswind-cwc[dask]\"; see "
                        + _doc("production-runs.md") + ")")
    p.add_argument("--scheduler", metavar="ADDRESS",
                   help="--executor dask: address of a running Dask scheduler, e.g. tcp://host:8786")
    p.add_argument("--dask-workers", type=_positive_int, metavar="N",
                   help="--executor dask: start a local Dask cluster of N worker processes for this run "
                        "(default without --scheduler: the number of cores)")
    p.add_argument("--point-timeout", type=_seconds, metavar="SECONDS",
                   help="fail a point still running after SECONDS (its worker is stopped, the other "
                        "points go on; recomputed by --resume); runs points in worker processes")
    p.add_argument("--resume", action="store_true", help="continue the run stored in --out")
    p.add_argument("--force", action="store_true", help="delete the results stored in --out and start again")
    p.add_argument("--reference", type=_input("reference_curves"), action="append", help="reference curve YAML, "
                   "or a shipped one's name (repeatable; replaces the scenario's reference_curves)")
    p.add_argument("--out", type=_path, default=Path("results"), help="output folder (default: results/)")
    p.add_argument("--no-plot", action="store_true", help="do not write cwc.png")
    p.add_argument("--report", action="store_true",
                   help=f"at the end of the run, write OUT/report.html (as `{_prog()} report OUT`)")
    _issuer_options(p, only_file=True)
    p.add_argument("--quiet", action="store_true", help="only errors on stderr")
    p.add_argument("--debug", action="store_true", help="tracebacks and debug logging")
    return p


def contact_geometry_parser():
    """Options of ``run_cwc.py contact-geometry``."""
    p = _Parser(prog=_prog() + " contact-geometry",
                description="Rigid wheel-rail contact geometry characteristic (y positive towards the right "
                            "rail). Defaults: the project's S1002 wheel and UIC 60 rail profiles.")
    p.add_argument("--wheel", type=_path, help="SIMPACK wheel profile (.prw); default: generated S1002")
    p.add_argument("--rail", type=_path, help="SIMPACK rail profile (.prr); default: generated UIC 60")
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
    p.add_argument("--out", type=_path, required=True, help="output CSV file")
    p.add_argument("--no-plot", action="store_true", help="do not write the PNG next to the CSV")
    return p


def copy_inputs_parser():
    """Options of ``run_cwc.py copy-inputs``."""
    p = _Parser(prog=_prog() + " copy-inputs",
                description="Copy the shipped input files (vehicles, coefficients, scenarios, reference curves, "
                            "wind climates) into a folder, to edit them.")
    p.add_argument("folder", type=_path, nargs="?", help="target folder (created; existing files are not overwritten)")
    p.add_argument("--list", action="store_true",
                   help="list the shipped inputs by name instead (each option that takes a file takes its name)")
    return p


def report_parser():
    """Options of ``run_cwc.py report``."""
    p = _Parser(prog=_prog() + " report",
                description="Write the report of a finished run: one self-contained HTML file (verdict, CWC, points, "
                            "time histories, every input with its source, constants, provenance); see "
                            + _doc("report.md") + ".")
    p.add_argument("results_dir", type=_path, metavar="RESULTS_DIR", help="the run's output folder (--out of the run)")
    p.add_argument("--out", type=_path, help="HTML file to write (default: RESULTS_DIR/report.html)")
    p.add_argument("--incomplete", action="store_true",
                   help="report a run that did not finish (marked incomplete) instead of refusing it")
    p.add_argument("--max-time-histories", type=_positive_int, default=None, metavar="N",
                   help="embed at most N time-history figures (default 40; the others are listed)")
    _issuer_options(p)
    return p


def _issuer_options(p, only_file: bool = False) -> None:
    """Who issues the report (ISO/IEC 17025 sec. 7.8.2.1): a YAML file and options that override its fields."""
    p.add_argument("--issuer", type=_path, metavar="FILE",
                   help="YAML file with the report's organisation, address, customer, author, approver, approval_date "
                        "and title (every key optional; fields not given are shown as 'not given'; "
                        + _doc("report.md") + ")")
    if only_file:
        return
    for name, what in (("organisation", "organisation issuing the report"), ("author", "author of the report"),
                       ("approver", "who approved the report"), ("customer", "the customer")):
        p.add_argument(f"--{name}", metavar="TEXT", help=f"{what} (overrides the --issuer file's)")


def _issuer(args):
    """The report's issuer from --issuer and the options."""
    from assessment.report.issuer import ReportIssuer, load_issuer
    issuer = load_issuer(args.issuer) if getattr(args, "issuer", None) else ReportIssuer()
    return issuer.with_options(**{k: getattr(args, k, None) for k in ("organisation", "author", "approver",
                                                                      "customer")})


def compare_parser():
    """Options of ``run_cwc.py compare``."""
    p = _Parser(prog=_prog() + " compare",
                description="Compare finished runs on one HTML page: their CWCs on one figure, their points side by "
                            "side, and exactly the inputs in which they differ; see " + _doc("report.md") + ".")
    p.add_argument("results_dirs", type=_path, nargs="+", metavar="DIR", help="run output folders (two or more)")
    p.add_argument("--out", type=_path, default=Path("comparison.html"),
                   help="HTML file to write (default: comparison.html)")
    p.add_argument("--labels", help="comma-separated names of the runs (default: the folder names)")
    return p


def animate_parser():
    """Options of ``run_cwc.py animate``."""
    from assessment.wind_models import WIND_MODELS
    from vehicles.registry import MODELS

    def positive(text):
        try:
            value = float(text)
        except ValueError:
            value = math.nan
        if not 0.0 < value < math.inf:
            raise argparse.ArgumentTypeError(f"expected a number > 0, found {_shown(text)}")
        return value

    p = _Parser(prog=_prog() + " animate",
                description="Run one case of the multibody car and write what a user watches: Exudyn's solution file "
                            "(replayed by mbs.SolutionViewer), an end-view GIF and the wheel-rail contact figure at "
                            "the assessed instant; see " + _doc("multibody.md") + ", 'What you see'.")
    p.add_argument("--speed-kmh", type=positive, required=True, help="train speed [km/h]")
    p.add_argument("--wind-speed", type=positive, required=True, help="(mean) wind speed [m/s]")
    p.add_argument("--out", type=_path, required=True, help="output folder (new or empty; --force to reuse)")
    _file_options(p)
    p.add_argument("--model", choices=sorted(MODELS), default="multibody", help="vehicle model (default multibody)")
    p.add_argument("--wind", choices=sorted(WIND_MODELS), help="wind model (default: the scenario's)")
    p.add_argument("--aq", type=float, help="a_q [m/s^2] (default: the scenario's first)")
    p.add_argument("--wind-angle-deg", type=float, help="wind angle [deg] (90 = crosswind)")
    p.add_argument("--wind-side", choices=("right", "left"), help="side the wind comes from")
    p.add_argument("--seed", type=_integer, help="stochastic: base seed of the random phases (realisation 0 is run)")
    p.add_argument("--exaggeration", type=positive, default=3.0,
                   help="factor on the displacements and rotations in the animation (default 3)")
    p.add_argument("--frame-period-s", type=positive, default=0.5,
                   help="simulated time between GIF frames [s] (default 0.5)")
    p.add_argument("--solution-period-s", type=positive,
                   help="write period of the solution file [s] (default 0.02, or the model's output sample period "
                        "if longer)")
    p.add_argument("--force", action="store_true", help="write into a folder that is not empty")
    p.add_argument("--strict", action="store_true", help="refuse vehicle data outside its plausibility envelope")
    p.add_argument("--quiet", action="store_true", help="only errors on stderr")
    p.add_argument("--debug", action="store_true", help="tracebacks and debug logging")
    return p


def run_animate(args):
    from assessment.animation import animate
    from assessment.inputs import Overrides, load_inputs
    _new_output_folder(args)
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
        print(f"{_prog()} animate: the run failed: {err}; {args.out / 'solution.txt'} holds the states up to "
              "the failure (a lower --wind-speed stays below overturning)", file=sys.stderr)
        return ExitCode.POINTS_FAILED
    if not args.quiet:
        print(f"wrote {', '.join(summary['written'])} in {args.out} in {summary['total_s']:.1f} s")
    return ExitCode.OK


def risk_parser():
    """Options of ``run_cwc.py risk``."""
    p = _Parser(prog=_prog() + " risk",
                description="Probability per passage that the crosswind exceeds the CWC of a finished run, on a "
                            "line under a site wind climate (Weibull per direction sector); see "
                            + _doc("studies.md") + ".")
    p.add_argument("results_dir", type=_path, metavar="RESULTS_DIR", help="the run's output folder (its cwc.csv)")
    p.add_argument("--climate", type=_input("climates"), required=True,
                   help="wind climate YAML (sectors, line bearing, running speeds), or a shipped one's name: "
                        "illustrative_climate is shipped (copy-inputs copies it)")
    p.add_argument("--aq", type=float, default=0.0, help="a_q of the CWC to use [m/s^2] (default 0)")
    p.add_argument("--method", choices=("normal-component", "wind-angle"), default="normal-component",
                   help="normal-component (default): the run's CWC against the wind's component normal to the "
                        "track; wind-angle: RESULTS_DIR is a worst-angle study, u_cr over the wind angle against "
                        "the whole wind of each sector (" + _doc("studies.md") + ")")
    p.add_argument("--out", type=_path, help="folder for risk.csv, risk.json, risk.png (default: RESULTS_DIR)")
    p.add_argument("--no-plot", action="store_true", help="do not write risk.png")
    return p


def _angle_range(text):
    try:
        lo, hi = (float(x) for x in text.split(":"))
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected LO:HI in degrees, e.g. 30:150, found {_shown(text)}") from None
    if not (math.isfinite(lo) and math.isfinite(hi)):
        raise argparse.ArgumentTypeError(f"expected finite angles LO:HI, found {_shown(text)}")
    return lo, hi


def _positive_float(text):
    try:
        value = float(text)
    except ValueError:
        value = math.nan
    if not 0.0 < value < math.inf:
        raise argparse.ArgumentTypeError(f"expected a number > 0, found {_shown(text)}")
    return value


def _new_folder_options(p, figure: str) -> None:
    """--out (a new or empty folder), --force and --no-plot of the studies that write one folder of results."""
    p.add_argument("--out", type=_path, required=True, help="output folder (new or empty; --force to reuse)")
    p.add_argument("--force", action="store_true", help="write into a folder that holds files")
    p.add_argument("--no-plot", action="store_true", help=f"do not write {figure}")


def worst_angle_parser():
    """Options of ``run_cwc.py worst-angle``."""
    from assessment.studies.wind_angle import DEFAULT_ANGLE_TOLERANCE_DEG, DEFAULT_GRID_STEP_DEG, DEFAULT_RANGE_DEG
    p = _Parser(prog=_prog() + " worst-angle",
                description="For each train speed and a_q, the wind angle with the lowest critical wind speed (grid, "
                            "then a bounded search), steady wind; u_cr over the wind angle as CSV and figure. See "
                            + _doc("studies.md") + ".")
    _input_options(p, method=False)
    lo, hi = DEFAULT_RANGE_DEG
    p.add_argument("--angles-deg", type=_angle_range, default=DEFAULT_RANGE_DEG, metavar="LO:HI",
                   help=f"wind-angle range [deg] (default {lo:g}:{hi:g}: sin(beta) >= 0.5; " + _doc("studies.md") + ")")
    p.add_argument("--grid-step-deg", type=_positive_float, default=DEFAULT_GRID_STEP_DEG,
                   help=f"largest grid spacing before the bounded search [deg] (default {DEFAULT_GRID_STEP_DEG:g})")
    p.add_argument("--angle-tolerance-deg", type=_positive_float, default=DEFAULT_ANGLE_TOLERANCE_DEG,
                   help=f"xatol of the bounded search [deg] (default {DEFAULT_ANGLE_TOLERANCE_DEG:g})")
    _new_folder_options(p, "worst_angle.png")
    return p


def sensitivity_parser():
    """Options of ``run_cwc.py sensitivity``."""
    from assessment.studies.sensitivity import DEFAULT_RELATIVE_STEP
    from assessment.sweep import DEFAULT_START_METHOD, START_METHODS
    p = _Parser(prog=_prog() + " sensitivity",
                description="Central differences du_cr/dp and elasticities (p/u_cr) du_cr/dp of the critical wind "
                            "speed for vehicle, coefficient or scenario parameters; all perturbed points in one "
                            "sweep (parallel, resumable); CSV, JSON, tornado figure. See " + _doc("studies.md") + ".")
    p.add_argument("--param", action="append", required=True, metavar="KEY.PATH[,KEY.PATH]",
                   help="numeric key path of the vehicle file (mechanics.car_body.mass), of the coefficients "
                        "(aerodynamics.c_mx: every entry scaled) or of the scenario (scenario.air_density); "
                        "comma-separated and/or repeated")
    p.add_argument("--rel-step", type=_positive_float, default=DEFAULT_RELATIVE_STEP,
                   help=f"relative step h of the central differences (default {DEFAULT_RELATIVE_STEP:g}; the "
                        "choice against the search tolerance: " + _doc("studies.md") + ")")
    _input_options(p)
    p.add_argument("--jobs", type=_jobs, help="worker processes (default: the number of cores; 1 for the static "
                   "steady path)")
    p.add_argument("--start-method", choices=START_METHODS, default=DEFAULT_START_METHOD,
                   help=f"how worker processes start (default {DEFAULT_START_METHOD})")
    p.add_argument("--tornado-speed-kmh", type=float, help="train speed of the tornado figure (default: the highest)")
    p.add_argument("--out", type=_path, required=True, help="output folder (its points/ hold the sweep's records)")
    p.add_argument("--resume", action="store_true", help="continue the study stored in --out")
    p.add_argument("--force", action="store_true", help="delete the study stored in --out and start again")
    p.add_argument("--no-plot", action="store_true", help="do not write sensitivity.png")
    p.add_argument("--quiet", action="store_true", help="only errors on stderr")
    return p


def optimise_parser():
    """Options of ``run_cwc.py optimise``."""
    p = _Parser(prog=_prog() + " optimise",
                description="Vehicle parameters within bounds that maximise the smallest margin of the CWC to the "
                            "reference curve (scipy.optimize, bounded); history CSV, JSON, figure. See "
                            + _doc("studies.md") + ".")
    p.add_argument("--param", action="append", required=True, metavar="KEY.PATH=LO:HI",
                   help="parameter and its bounds (absolute values), e.g. mechanics.secondary.height=0.8:1.2; "
                        "repeat for several")
    p.add_argument("--xatol-rel", type=_positive_float, default=1e-3,
                   help="parameter tolerance as a fraction of each bound interval (default 1e-3)")
    p.add_argument("--max-evaluations", type=_positive_int, default=60, help="budget of CWC evaluations (default 60)")
    _input_options(p, aq_help="a_q values [m/s^2] (only those with a reference curve count)")
    p.add_argument("--reference", type=_path, action="append", help="reference curve YAML (repeatable; replaces "
                   "the scenario's)")
    _new_folder_options(p, "optimisation.png")
    return p


def _executor(args):
    """The executor the options ask for: None (local processes) or a DaskExecutor."""
    from assessment.store import SweepInputError
    if args.executor == "local":
        if args.scheduler is not None or args.dask_workers is not None:
            raise SweepInputError("--scheduler and --dask-workers need --executor dask")
        return None
    if args.jobs is not None:
        raise SweepInputError("--jobs sets local worker processes; with --executor dask give --dask-workers N "
                              "or the cluster of --scheduler")
    from assessment.dask_executor import DaskExecutor
    return DaskExecutor(scheduler=args.scheduler, n_workers=args.dask_workers, quiet=args.quiet, debug=args.debug)


def run_cwc(args, state=None):
    """The main job; returns the exit code."""
    from assessment.cwc import characteristic_wind_curve, preload_model
    from assessment.inputs import Overrides, check_time_histories, load_inputs
    from assessment.outputs import begin_outputs, check_output_folder, check_resume_inputs, summary, write_outputs
    from assessment.points import QUIET_ENV
    from assessment.progress import Progress
    from assessment.store import prepare

    state = state or _State()
    t0 = time.perf_counter()
    checkpoints.reach("folder")
    check_output_folder(args.out, resume=args.resume, force=args.force, time_histories=args.time_histories)
    checkpoints.reach("inputs")
    overrides = Overrides(model=args.model, method=args.method, train_speeds_kmh=args.speeds_kmh, a_q_ms2=args.aq,
                          wind_angle_deg=args.wind_angle_deg, wind_side=args.wind_side, wind=args.wind,
                          realisations=args.realisations, seed=args.seed)
    inputs = load_inputs(args.vehicle, args.scenario, args.aero, args.reference, overrides, strict=args.strict)
    if args.time_histories:
        check_time_histories(inputs.scenario)
    issuer = _issuer(args) if args.report else None    # a bad --issuer file is refused before the run
    if args.resume:
        check_resume_inputs(args.out, inputs)
    executor = _executor(args)
    checkpoints.reach("prepare")
    # takes the folder's run lock; run.json is marked incomplete before --force deletes anything
    if args.resume:      # a resumed folder holds stored points already: an error from here on names it
        state.out = args.out
    store = prepare(args.out, resume=args.resume, force=args.force,
                    on_locked=lambda: begin_outputs(args.out, keep_time_histories=args.resume, inputs=inputs))
    state.out = args.out
    quiet_before = os.environ.get(QUIET_ENV)
    try:
        if args.quiet:
            os.environ[QUIET_ENV] = "1"     # worker processes started anew stay silent too
        checkpoints.reach("preload")
        preload_model(inputs.scenario, quiet=args.quiet)
        checkpoints.reach("sweep")
        result = characteristic_wind_curve(
            inputs, store=store, resume=args.resume, jobs=args.jobs, start_method=args.start_method,
            point_timeout_s=args.point_timeout, progress=Progress(quiet=args.quiet),
            time_history_dir=args.out / "time_histories" if args.time_histories else None, executor=executor)
        checkpoints.reach("outputs")
        wall_s = time.perf_counter() - t0      # one wall time: run.json, stdout and the report show this one
        written = write_outputs(args.out, result, inputs, wall_s, plot=not args.no_plot,
                                point_timeout_s=args.point_timeout)
        checkpoints.reach("done")
    finally:
        store.release()
        if quiet_before is None:
            os.environ.pop(QUIET_ENV, None)
        else:
            os.environ[QUIET_ENV] = quiet_before
    if not args.quiet:
        print(summary(result, args.out, wall_s, written))
        if inputs.implausible:     # warned about at the start; said again where the run's end is read
            print(f"warning: {len(inputs.implausible)} vehicle value(s) outside the plausibility envelope: "
                  + ", ".join(w["key"] for w in inputs.implausible) + " (run.json implausible_inputs; --strict "
                  "refuses them)")
    if args.report:
        from assessment.report import write_report
        written = write_report(args.out, issuer=issuer)
        if not args.quiet:
            print(f"wrote {written}")
    if result.failures:
        print(f"{len(result.failures)} of {len(result.points)} points without a valid critical wind speed:",
              file=sys.stderr)
        for p in result.failures:
            print(f"  v = {p.train_speed_kmh:g} km/h, a_q = {p.a_q_ms2:g} m/s^2: {p.status}: {p.reason}",
                  file=sys.stderr)
        return ExitCode.POINTS_FAILED
    return ExitCode.OK


def run_contact_geometry(args):
    import json

    from assessment.contact_geometry import contact_geometry, lateral_range_mm
    summary = contact_geometry(args.out, lateral_range_mm(args.y_mm), wheel=args.wheel, rail=args.rail,
                               rail_gauge_side=args.rail_gauge_side, gauge_mm=args.gauge_mm,
                               flange_back_mm=args.flange_back_mm, radius_mm=args.radius_mm,
                               rail_cant=args.rail_cant, alpha_mm=args.alpha_mm, plot=not args.no_plot)
    print(json.dumps(summary, indent=1))
    return ExitCode.OK


SHIPPED_OPTIONS = {"vehicles": "--vehicle", "aero": "--aero", "scenarios": "--scenario",
                   "reference_curves": "--reference", "climates": "risk --climate"}
"""The option that takes each kind of shipped input by name."""


def shipped_listing() -> str:
    """The shipped inputs by kind: the option, the names, the files."""
    from assessment.resources import INPUT_KINDS, shipped_inputs
    lines = []
    for kind, what in INPUT_KINDS.items():
        lines.append(f"{what} ({SHIPPED_OPTIONS[kind]} NAME):")
        lines += [f"  {name:28s} {path}" for name, path in shipped_inputs(kind).items()]
    return "\n".join(lines)


def run_copy_inputs(args):
    from assessment.outputs import check_output_folder
    from assessment.resources import copy_inputs
    from wind.records import InputError
    if args.list:
        print(shipped_listing())
        return ExitCode.OK
    if args.folder is None:
        raise InputError("FOLDER: give the folder to copy the shipped inputs into (or --list to list them)")
    check_output_folder(args.folder, option="FOLDER")
    try:
        copied, kept = copy_inputs(args.folder)
    except OSError as err:
        raise InputError(f"FOLDER {str(args.folder)!r}: cannot copy the inputs there ({err})") from None
    for path in copied:
        print(path)
    if kept:
        print(f"{len(kept)} file(s) already in {str(args.folder)!r} kept as they are (not overwritten): "
              + ", ".join(str(p.relative_to(args.folder)) for p in kept), file=sys.stderr)
    return ExitCode.OK


def run_report(args):
    from assessment.report import write_report
    options = {} if args.max_time_histories is None else {"max_time_histories": args.max_time_histories}
    print(write_report(args.results_dir, args.out, allow_incomplete=args.incomplete, issuer=_issuer(args), **options))
    return ExitCode.OK


def run_compare(args):
    from assessment.report import write_comparison
    labels = None if args.labels is None else [s.strip() for s in args.labels.split(",")]
    print(write_comparison(args.results_dirs, args.out, labels))
    return ExitCode.OK


def run_risk(args):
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


def _new_output_folder(args):
    """Refuse an output folder that holds files unless --force (the studies' results replace its own)."""
    from assessment.outputs import check_output_folder
    from wind.records import InputError
    check_output_folder(args.out)
    if args.out.is_dir() and any(args.out.iterdir()) and not args.force:
        raise InputError(f"--out {str(args.out)!r}: is not empty; give a new folder or --force")


def run_worst_angle(args):
    from assessment.inputs import Overrides, load_inputs
    from assessment.studies.wind_angle import REFERENCE_ANGLE_DEG, worst_angle_study, write_worst_angle
    _new_output_folder(args)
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


def run_sensitivity(args):
    from assessment.inputs import Overrides, load_inputs
    from assessment.outputs import check_output_folder
    from assessment.progress import Progress
    from assessment.store import prepare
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


def run_optimise(args):
    from assessment.inputs import Overrides, load_inputs
    from assessment.studies.optimisation import Bound, optimise, write_optimisation
    _new_output_folder(args)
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


def _contact_argv(argv):
    """``--y-mm -10:10:0.5``: argparse would take the negative range for an option."""
    out = list(argv)
    for i in range(len(out) - 1):
        if out[i] == "--y-mm" and out[i + 1].startswith("-"):
            out[i:i + 2] = [f"--y-mm={out[i + 1]}", ""]
    return [a for a in out if a != ""]


SUBCOMMANDS = {
    "contact-geometry": (contact_geometry_parser, run_contact_geometry, _contact_argv),
    "copy-inputs": (copy_inputs_parser, run_copy_inputs, list),
    "report": (report_parser, run_report, list),
    "compare": (compare_parser, run_compare, list),
    "animate": (animate_parser, run_animate, list),
    "risk": (risk_parser, run_risk, list),
    "worst-angle": (worst_angle_parser, run_worst_angle, list),
    "sensitivity": (sensitivity_parser, run_sensitivity, list),
    "optimise": (optimise_parser, run_optimise, list),
}


@dataclass
class _State:
    """What the message of an interrupt needs to know about the run so far."""

    prog: str = ""
    debug: bool = False
    out: Path | None = None
    """The output folder, once the run has prepared its store there."""


def main(argv=None):
    """Command-line entry point; returns the exit code.

    An interrupt (Ctrl-C, SIGTERM) at any stage, also while the options are parsed, the inputs
    loaded, the modules loaded or the outputs written, ends with one line naming the stage and exit
    code 130, never a traceback (``--debug`` adds one).
    """
    state = _State(prog=_prog())
    checkpoints.reset()
    previous = signal.signal(signal.SIGTERM, _terminate)  # batch systems stop jobs with SIGTERM
    try:
        return _dispatch(argv, state)
    except KeyboardInterrupt:
        if state.debug:
            traceback.print_exc()
        if state.out is None:
            after = "nothing was computed"
        elif checkpoints.current() == "done":
            after = f"the outputs in {str(state.out)!r} are complete"
        else:
            after = (f"the points finished so far are stored in {str(state.out)!r} (its run.json says "
                     "complete: false): continue with --resume")
        print(f"{state.prog}: interrupted while {checkpoints.doing()}; {after}", file=sys.stderr)
        return ExitCode.INTERRUPTED
    finally:
        signal.signal(signal.SIGTERM, previous)


def _dispatch(argv, state):
    argv = list(sys.argv[1:] if argv is None else argv)
    name = argv[0] if argv and argv[0] in SUBCOMMANDS else None
    if argv and name is None and not argv[0].startswith("-"):     # the main command takes no positional argument
        close = difflib.get_close_matches(argv[0], SUBCOMMANDS, n=1)
        hint = f" (did you mean {close[0]!r}?)" if close else ""
        print(f"{_prog()}: unknown subcommand {argv[0]!r}{hint}; the subcommands are {', '.join(SUBCOMMANDS)}; "
              f"the main command takes options only ({_prog()} --help)", file=sys.stderr)
        return ExitCode.INPUT
    state.prog = _prog() + (f" {name}" if name else "")
    make_parser, job, prepare_argv = SUBCOMMANDS.get(name, (build_parser, run_cwc, list))
    try:
        args = make_parser().parse_args(prepare_argv(argv[1:] if name else argv))
    except SystemExit as stop:
        return int(stop.code or 0)
    debug = state.debug = getattr(args, "debug", False)
    quiet = getattr(args, "quiet", False)
    logging.basicConfig(level=logging.DEBUG if debug else logging.ERROR if quiet else logging.WARNING,
                        format="%(levelname)s %(name)s: %(message)s")
    os.environ.setdefault("EXUDYN_SUPPRESS_UI_WINDOW_OPEN", "1")
    os.environ.setdefault("MPLBACKEND", "Agg")
    from assessment.cwc import PointsEnvironmentError, PointsInternalError, select_exudyn_module
    from assessment.store import SweepInputError
    from assessment.sweep import SweepInterrupted
    from wind.records import InputError
    if job is run_cwc:
        select_exudyn_module(fast=not debug)   # production runs: Exudyn's module without range checks
    prog = state.prog
    try:
        return int(job(args, state) if job is run_cwc else job(args))
    except (InputError, SweepInputError) as err:
        print_error(f"{prog}: input error: {err}")
        if debug:
            raise
        return ExitCode.INPUT
    except SweepInterrupted as stop:
        print_error(f"{prog}: {stop}")     # the message starts with "interrupted: "
        return ExitCode.INTERRUPTED
    except BrokenPipeError:        # the reader of our output went away (e.g. `| head`): not an error of ours
        sys.stdout = open(os.devnull, "w")   # replaces the closed stream for the interpreter's exit
        return ExitCode.OK
    except PointsEnvironmentError as err:      # a worker could not write (its time-history files)
        print_error(f"{prog}: {err}; the other points are stored in {str(state.out)!r}: continue with --resume "
                    "once the cause is gone")
        return ExitCode.ENVIRONMENT
    except OSError as err:
        from assessment.exit_codes import ENVIRONMENT_ERRNOS
        if err.errno not in ENVIRONMENT_ERRNOS:
            return _internal_error(prog, err, debug)
        where = f" {str(err.filename)!r}" if err.filename else ""
        stored = (f"; the points finished so far are stored in {str(state.out)!r}: continue with --resume once "
                  "the cause is gone" if state.out is not None else "")
        print_error(f"{prog}: cannot write{where}: {err.strerror or err}{stored}")
        if debug:
            traceback.print_exc()
        return ExitCode.ENVIRONMENT
    except PointsInternalError as err:
        print_error(f"{prog}: internal error: {err} (rerun with --debug for a traceback)")
        if debug:
            print(err.records[0].traceback or "", file=sys.stderr)
        return ExitCode.INTERNAL
    except Exception as err:  # the last line of defence: one line, no traceback
        return _internal_error(prog, err, debug)


def print_error(text: str) -> None:
    """One message on stderr, its documentation paths resolved (``assessment.resources.resolve_doc_paths``)."""
    from assessment.resources import resolve_doc_paths
    print(resolve_doc_paths(text), file=sys.stderr)


def _internal_error(prog: str, err: Exception, debug: bool) -> int:
    if debug:
        raise err
    print_error(f"{prog}: internal error: {type(err).__name__}: {str(err)[:500]} (rerun with --debug for a "
                "traceback)")
    return ExitCode.INTERNAL


_MAIN_PID = os.getpid()



def _terminate(signum, frame):
    """SIGTERM takes the Ctrl-C path: stop the workers, keep the finished points, say how to resume.

    Forked workers inherit this handler; in them SIGTERM keeps its default meaning (the engine stops
    its workers with it)."""
    if os.getpid() != _MAIN_PID:
        signal.signal(signal.SIGTERM, signal.SIG_DFL)
        os.kill(os.getpid(), signal.SIGTERM)
        return
    raise KeyboardInterrupt


def cli():
    """Console-script entry point."""
    raise SystemExit(main())


if __name__ == "__main__":
    cli()
