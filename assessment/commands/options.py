"""What the commands share: the parser (exit code 2 with our wording, the nearest name to a mistyped option, help
lines that never break a path), the option types (ranges, counts, files or the names of shipped inputs), the
option groups several commands take (the run's inputs, the report's issuer, a new output folder), the program's
name as it was started and where its documentation is."""
from __future__ import annotations

import argparse
import difflib
import math
import sys
from dataclasses import dataclass
from pathlib import Path

from assessment.settings.exit_codes import ExitCode

MAX_RANGE_POINTS = 10_000
"""Most values a START:STOP:STEP or 'a,b,c' option may give (the scenario's lists have the same bound)."""


MAX_JOBS = 1024
"""Most worker processes --jobs may ask for."""


def prog() -> str:
    """The program's name as it was started: ``run-cwc`` (the installed command) or ``run_cwc.py``."""
    return "run-cwc" if Path(sys.argv[0]).name == "run-cwc" else "run_cwc.py"


def doc(page: str) -> str:
    """Where a documentation page is on this installation (``assessment.settings.resources.doc``)."""
    from assessment.settings.resources import doc
    return doc(page)


def input_file(kind: str):
    """An input file option that also takes the name of a shipped input
    (``assessment.settings.resources.shipped_input``):
    an existing file is taken as it is; a shipped name gives the shipped file; anything else is refused,
    naming the shipped ones."""
    from assessment.settings.resources import INPUT_KINDS, shipped_input, shipped_inputs

    def parse(text):
        path = file_path(text)
        if path.exists():
            return path
        shipped = shipped_input(kind, text)
        if shipped is not None:
            return shipped
        names = ", ".join(shipped_inputs(kind)) or "none"
        raise argparse.ArgumentTypeError(f"no file {shown(text)}, and no shipped {INPUT_KINDS[kind]} of that name "
                                         f"(shipped: {names}; `{prog()} copy-inputs --list` lists them all)")
    parse.__name__ = f"{INPUT_KINDS[kind]} file"   # argparse names the type in its messages
    return parse


def shown(text):
    """An option's text for an error message, shortened."""
    return repr(text if len(text) <= 60 else text[:57] + "...")


def did_you_mean(parser: argparse.ArgumentParser, message: str) -> str:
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


class Formatter(argparse.HelpFormatter):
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


class Parser(argparse.ArgumentParser):
    def __init__(self, *args, **kwargs):
        kwargs.setdefault("formatter_class", Formatter)
        super().__init__(*args, **kwargs)

    def error(self, message):  # exit code 2 with our wording, and the nearest option or choice to a mistyped one
        self.print_usage(sys.stderr)
        print(f"{self.prog}: input error: {message}{did_you_mean(self, message)}", file=sys.stderr)
        raise SystemExit(ExitCode.INPUT)


def floats(text):
    """'120,140,160' or 'start:stop:step' (inclusive stop) -> tuple of at most MAX_RANGE_POINTS finite floats."""
    try:
        if ":" in text:
            start, stop, step = (float(x) for x in text.split(":"))
            if not all(math.isfinite(v) for v in (start, stop, step)):
                raise ValueError
            if step <= 0 or stop < start:
                raise argparse.ArgumentTypeError(f"expected 'start:stop:step' with stop >= start and a positive "
                                                 f"step, found {shown(text)}")
            span = (stop - start) / step          # may be inf for a tiny step: compared before int()
            if span + 1 > MAX_RANGE_POINTS:
                raise argparse.ArgumentTypeError(f"{shown(text)} gives {span + 1:.3g} values, at most "
                                                 f"{MAX_RANGE_POINTS} allowed")
            n = int(math.floor(span + 1e-9)) + 1
            return tuple(start + i * step for i in range(n))
        items = text.split(",")
        if len(items) > MAX_RANGE_POINTS:
            raise argparse.ArgumentTypeError(f"{shown(text)} gives {len(items)} values, at most "
                                             f"{MAX_RANGE_POINTS} allowed")
        values = tuple(float(x) for x in items if x.strip())
        if not values or not all(math.isfinite(v) for v in values):
            raise ValueError
        return values
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected finite numbers 'a,b,c' or 'start:stop:step', found "
                                         f"{shown(text)}") from None


def positive_int(text, largest=None):
    expected = f"an integer from 1 to {largest}" if largest else "an integer >= 1"
    try:
        value = int(text) if len(text) <= 30 else None
    except ValueError:
        value = None
    if value is None or value < 1 or (largest and value > largest):
        raise argparse.ArgumentTypeError(f"expected {expected}, found {shown(text)}")
    return value


def jobs(text):
    return positive_int(text, MAX_JOBS)


def integer(text):
    """An integer option (its range is the record's to check); the text is never echoed whole."""
    try:
        if len(text) <= 400:
            return int(text)
    except ValueError:
        pass
    raise argparse.ArgumentTypeError(f"expected an integer, found {shown(text)}")


def file_path(text):
    """A file or folder name: not empty (Path('') would mean the current folder)."""
    if not text.strip():
        raise argparse.ArgumentTypeError(f"expected a file or folder name, found {text!r}")
    return Path(text)


def _positive(text, what: str) -> float:
    """A finite number > 0, or an option error naming ``what`` was expected."""
    try:
        value = float(text)
    except ValueError:
        value = math.nan
    if not 0.0 < value < math.inf:
        raise argparse.ArgumentTypeError(f"expected {what} > 0, found {shown(text)}")
    return value


def seconds(text):
    return _positive(text, "a number of seconds")


def positive_float(text):
    return _positive(text, "a number")


def angle_range(text):
    try:
        lo, hi = (float(x) for x in text.split(":"))
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected LO:HI in degrees, e.g. 30:150, found {shown(text)}") from None
    if not (math.isfinite(lo) and math.isfinite(hi)):
        raise argparse.ArgumentTypeError(f"expected finite angles LO:HI, found {shown(text)}")
    return lo, hi


def file_options(p) -> None:
    """--vehicle, --aero, --scenario: a file, or the name of a shipped one."""
    from assessment.settings.resources import shipped_inputs
    p.add_argument("--vehicle", type=input_file("vehicles"), help="vehicle YAML file, or a shipped vehicle's name ("
                   + ", ".join(shipped_inputs("vehicles")) + "; default: ice3_intermediate, an ICE 3-like coach)")
    p.add_argument("--aero", type=input_file("aero"), help="aerodynamic coefficient YAML, or a shipped one's name "
                   "(overrides the vehicle's)")
    p.add_argument("--scenario", type=input_file("scenarios"), help="scenario YAML file, or a shipped scenario's name "
                   "(default: default, the steady-wind scenario)")


def input_options(p, method: bool = True, aq_help: str = "a_q values [m/s^2], e.g. '0,0.5,1'") -> None:
    """The options that choose a run's inputs, shared by the main command and the studies."""
    from vehicles.contract import METHODS
    from vehicles.registry import MODELS
    file_options(p)
    p.add_argument("--model", choices=sorted(MODELS), help="vehicle model (default: the scenario's)")
    if method:
        p.add_argument("--method", choices=METHODS, help="solution path (default: the scenario's)")
    p.add_argument("--speeds-kmh", type=floats, help="train speeds, '120,200,300' or '120:400:20'")
    p.add_argument("--aq", type=floats, help=aq_help)
    p.add_argument("--strict", action="store_true",
                   help="refuse vehicle data outside its plausibility envelope (default: a warning; "
                        + doc("vehicles.md") + ")")


def version_text() -> str:
    """The tool's version and the installed Exudyn's (from the package metadata: no import of Exudyn)."""
    from importlib.metadata import PackageNotFoundError, version
    from assessment.settings.version import TOOL_VERSION
    try:
        exudyn = version("exudyn")
    except PackageNotFoundError:
        exudyn = "not installed"
    return f"{prog()} {TOOL_VERSION} (exudyn {exudyn})"


def issuer_options(p, only_file: bool = False) -> None:
    """Who issues the report (ISO/IEC 17025 sec. 7.8.2.1): a YAML file and options that override its fields."""
    p.add_argument("--issuer", type=file_path, metavar="FILE",
                   help="YAML file with the report's organisation, address, customer, author, approver, approval_date "
                        "and title (every key optional; fields not given are shown as 'not given'; "
                        + doc("report.md") + ")")
    if only_file:
        return
    for name, what in (("organisation", "organisation issuing the report"), ("author", "author of the report"),
                       ("approver", "who approved the report"), ("customer", "the customer")):
        p.add_argument(f"--{name}", metavar="TEXT", help=f"{what} (overrides the --issuer file's)")


def issuer_of(args):
    """The report's issuer from --issuer and the options."""
    from assessment.report.issuer import ReportIssuer, load_issuer
    issuer = load_issuer(args.issuer) if getattr(args, "issuer", None) else ReportIssuer()
    return issuer.with_options(**{k: getattr(args, k, None) for k in ("organisation", "author", "approver",
                                                                      "customer")})


def new_folder_options(p, figure: str) -> None:
    """--out (a new or empty folder), --force and --no-plot of the studies that write one folder of results."""
    p.add_argument("--out", type=file_path, required=True, help="output folder (new or empty; --force to reuse)")
    p.add_argument("--force", action="store_true", help="write into a folder that holds files")
    p.add_argument("--no-plot", action="store_true", help=f"do not write {figure}")


def new_output_folder(args):
    """Refuse an output folder that holds files unless --force (the studies' results replace its own)."""
    from assessment.io.outputs import check_output_folder
    from wind.records import InputError
    check_output_folder(args.out)
    if args.out.is_dir() and any(args.out.iterdir()) and not args.force:
        raise InputError(f"--out {str(args.out)!r}: is not empty; give a new folder or --force")


def print_error(text: str) -> None:
    """One message on stderr, its documentation paths resolved (``assessment.settings.resources.resolve_doc_paths``)."""
    from assessment.settings.resources import resolve_doc_paths
    print(resolve_doc_paths(text), file=sys.stderr)


@dataclass
class CommandState:
    """What the message of an interrupt needs to know about the run so far."""

    prog: str = ""
    debug: bool = False
    out: Path | None = None
    """The output folder, once the run has prepared its store there."""
