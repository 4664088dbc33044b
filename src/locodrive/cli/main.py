"""Entry point of the ``locodrive`` command."""

from __future__ import annotations

import argparse
import os
import sys
from collections.abc import Sequence

from .. import __version__
from ..errors import AnalysisError, ModelError
from . import (
    calibrate_cmd,
    campbell_cmd,
    export_cmd,
    frf_cmd,
    modal_cmd,
    model_cmd,
    montecarlo_cmd,
    report_cmd,
    response_cmd,
    stability_cmd,
    sweep_cmd,
)


def parser() -> argparse.ArgumentParser:
    """The argument parser with all commands."""
    p = argparse.ArgumentParser(
        prog="locodrive",
        description="Vibration and modal analysis of railway traction drives (built-in: Skoda 109E).",
    )
    p.add_argument("--version", action="version", version=f"locodrive {__version__}")
    sub = p.add_subparsers(dest="command", metavar="COMMAND")
    for module in (
        report_cmd,
        modal_cmd,
        response_cmd,
        frf_cmd,
        calibrate_cmd,
        model_cmd,
        export_cmd,
        sweep_cmd,
        campbell_cmd,
        stability_cmd,
        montecarlo_cmd,
    ):
        module.register(sub)
    return p


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line; returns the exit code (0 ok, 2 bad input)."""
    p = parser()
    args = p.parse_args(argv)
    if not hasattr(args, "run"):
        p.print_help()
        return 2
    try:
        output = args.run(args)
    except (ModelError, AnalysisError) as exc:
        print(f"locodrive {args.command}: error: {exc}", file=sys.stderr)
        return 2
    if output:
        try:
            print(output)
            sys.stdout.flush()
        except BrokenPipeError:  # output piped into `head` and the like
            devnull = os.open(os.devnull, os.O_WRONLY)
            os.dup2(devnull, sys.stdout.fileno())
    return 0


if __name__ == "__main__":
    sys.exit(main())
