"""``locodrive report``: write the drive assessment (HTML, PDF, figures, data) into a folder."""

from __future__ import annotations

import argparse
import shlex
import sys
import time

from ..report import build_report, write_report
from .common import (
    add_damping_options,
    add_model_options,
    load,
    model_file_label,
    model_header,
    operating_point,
)


def register(sub: argparse._SubParsersAction) -> None:
    """Add the command to the parser."""
    p = sub.add_parser("report", help="the drive's complete dynamic assessment as HTML + PDF + data")
    add_model_options(p)
    add_damping_options(p)
    p.add_argument(
        "--s0",
        nargs="+",
        metavar="S0",
        help="creepages compared in the forced response (first = "
        "operating point; default: the model's and 0.005)",
    )
    p.add_argument("--speed", metavar="KMH", help="vehicle speed [km/h], or with a unit")
    p.add_argument("--wheel-load", metavar="N", help="vertical wheel load N0 [N], or with a unit")
    p.add_argument("-o", "--output", default="report", metavar="DIR", help="output folder (default: report)")
    p.add_argument("--no-studies", action="store_true", help="leave out the operating-range studies")
    p.set_defaults(run=run, output_kind="folder")


def _studies():
    try:
        from ..studies.report_sections import REPORT_STUDIES
    except ImportError:
        return None
    return REPORT_STUDIES


def run(args: argparse.Namespace) -> str:
    """Run the command and return a one-line summary."""
    model = load(args)
    first = args.s0[0] if args.s0 else None
    point = operating_point(args, model, s0=first)
    creepages = [operating_point(args, model, s0=s).creepage for s in args.s0] if args.s0 else None
    start = time.perf_counter()

    def progress(step: str) -> None:
        print(f"[{time.perf_counter() - start:5.1f} s] {step} ...", file=sys.stderr, flush=True)

    command = (
        "locodrive " + " ".join(shlex.quote(a) for a in sys.argv[1:]) if sys.argv else "locodrive report"
    )
    model_file = model_file_label(args)
    report = build_report(
        model,
        point,
        creepages,
        command,
        progress,
        None if args.no_studies else _studies(),
        model_file,
        parallel=True,  # the studies in a second process while this one does the rest
    )
    progress("writing HTML, PDF, figures and data")
    path = write_report(report, args.output)
    summary = f"wrote {path} and {path.with_suffix('.pdf').name} ({time.perf_counter() - start:.1f} s)"
    return f"{model_header(args, model)}\n{summary}"
