"""``locodrive calibrate`` and ``locodrive sensitivity``: model updating and sensitivity tables."""

from __future__ import annotations

import argparse
import os
import sys
import warnings
from pathlib import Path

import numpy as np

from ..calibration.study import sensitivity_table
from ..calibration.tab3 import tab3_target
from ..calibration.targets import CalibrationTarget, load_target
from ..calibration.update import CalibrationResult, calibrate
from ..calibration.writer import updated_model_text
from ..errors import ModelError
from ..export import strict_json
from ..export.atomic import atomic_write, check_file_target
from ..modelfile import builtin_text, parse_toml
from ..modelfile.reader import read_text
from .common import add_model_options, file_header

#: Name of the shipped target file (the paper's Tab. 3, conservative column).
BUILTIN_TARGET = "tab3"
#: Generations without a 0.1 % fall of the best objective after which the global search stops.
DEFAULT_STALL = 20
DEFAULT_REFINE = 2


def register(sub: argparse._SubParsersAction) -> None:
    """Add both commands to the parser."""
    p = sub.add_parser("calibrate", help="fit uncertain parameters to target modes (model updating)")
    p.add_argument(
        "target", metavar="TARGET.toml", help=f"target file, or '{BUILTIN_TARGET}' for the paper's Tab. 3"
    )
    add_model_options(p)
    p.add_argument(
        "-o", "--output", metavar="FILE.toml", help="updated model file (default: calibrated-model.toml)"
    )
    p.add_argument(
        "--max-evaluations", type=int, default=80, metavar="N", help="local solver limit (default 80)"
    )
    p.add_argument(
        "--search",
        choices=("global", "local"),
        default="global",
        help="global: seeded differential evolution with character-aware pairing, then the local fit "
        "(default); local: the local fit alone",
    )
    p.add_argument(
        "--start",
        choices=("priors", "model"),
        default="priors",
        help="start of the fit: the target's priors (default) or the model's own values",
    )
    p.add_argument("--seed", type=int, default=1, metavar="N", help="seed of the global search (default 1)")
    p.add_argument(
        "--generations", type=int, default=30, metavar="N", help="global search limit (default 30)"
    )
    p.add_argument(
        "--stall",
        type=int,
        default=DEFAULT_STALL,
        metavar="N",
        help="stop the global search when its best objective has fallen by less than 0.1 %% over N "
        f"generations (default {DEFAULT_STALL}; 0: run all generations)",
    )
    p.add_argument(
        "--refine",
        type=int,
        default=DEFAULT_REFINE,
        metavar="N",
        help="refine the N best distinct members of the global search's final population by "
        f"character-aware least squares and keep the best (default {DEFAULT_REFINE}; 0: none)",
    )
    p.add_argument(
        "--workers",
        type=int,
        default=min(2, os.cpu_count() or 1),
        metavar="N",
        help="processes of the global search (default: 2, or 1 on a single core)",
    )
    p.add_argument(
        "--progress",
        action=argparse.BooleanOptionalAction,
        default=None,
        help="progress bar on stderr (default: when stderr is a terminal)",
    )
    p.add_argument("--format", choices=("table", "json"), default="table")
    p.set_defaults(run=run_calibrate)
    s = sub.add_parser("sensitivity", help="relative sensitivities (p/f) df/dp of the first modes")
    add_model_options(s)
    s.add_argument("--modes", type=int, default=10, metavar="N", help="number of elastic modes (default 10)")
    s.add_argument(
        "--parameter",
        action="append",
        default=[],
        metavar="PATH",
        help="TOML path (repeatable); default: all",
    )
    s.add_argument("--format", choices=("table", "csv", "json"), default="table")
    s.add_argument("--plot", metavar="DIR", help="write the heat map as PNG and SVG into DIR")
    s.set_defaults(run=run_sensitivity)


def _model_text(args: argparse.Namespace) -> tuple[str, str]:
    if args.model is None:
        return builtin_text(), "built-in"
    return read_text(args.model, "--model", "model file"), args.model


def _target(name: str, data: dict) -> CalibrationTarget:
    if name == BUILTIN_TARGET:
        return tab3_target(data)
    return load_target(name, data)


def _report(result: CalibrationResult) -> str:
    lines = [f"target: {result.target.name}"]
    if result.search is not None:
        found = result.search
        lines.append(
            f"global search: differential evolution, seed {found.seed}, {found.generations} generations"
            f"{' (stopped: the best objective stalled)' if found.stalled else ''}, "
            f"{found.evaluations} evaluations, objective {found.objective:.4g}"
        )
        if found.refined:
            lines.append(
                f"refinement: {found.refined} members of the population, {found.refine_evaluations} "
                f"evaluations, best objective {found.refine_objective:.4g} at the local character weight "
                f"({', '.join(f'{v:.4g}' for v in found.refine_objectives)})"
            )
    lines += [f"local fit: {result.message} ({result.evaluations} evaluations)", ""]
    lines.append(
        f"{'target mode':<62} {'f* [Hz]':>8} {'start':>8} {'fitted':>8} {'res. %':>7}  model mode / match"
    )
    for m in result.modes:
        lines.append(
            f"{m.label[:62]:<62} {m.target_hz:8.2f} {m.initial_hz:8.2f} {m.fitted_hz:8.2f}"
            f" {m.residual_percent:7.2f}  {m.model_mode:>3} / {100 * m.description_score:.0f} %"
        )
    damped = [m for m in result.modes if m.damped_target_hz is not None]
    if damped:
        lines += ["", f"{'damped root lambda / 2 pi [Hz]':<62} {'target':>20} {'fitted':>20}"]
        for m in damped:
            lines.append(
                f"{m.label[:62]:<62} {_root(m.damped_target_hz):>20} {_root(m.damped_fitted_hz):>20}"
            )
    lines += ["", f"{'  # parameter':<44} {'prior':>10} {'fitted':>10} {'bounds':>24}  identifiability"]
    for k, p in enumerate(result.parameters, start=1):
        flag = " (at bound)" if p.at_bound else ""
        lines.append(
            f"{k:>3} {p.path:<40} {p.prior:10.4g} {p.fitted:10.4g} {f'[{p.lower:.3g}, {p.upper:.3g}]':>24}"
            f"  {p.verdict} ({100 * p.information:.0f} %){flag}"
        )
    labels = [m.label.split(":")[0] for m in result.modes if m.target_hz > 0]
    lines += ["", "relative sensitivities d ln f / d ln p at the fit (columns: parameter # above)"]
    lines.append(" " * 28 + "".join(f"{k:>7}" for k in range(1, len(result.parameters) + 1)))
    for label, row in zip(labels, result.sensitivity, strict=True):
        lines.append(f"{label[:28]:<28}" + "".join(f"{x:7.3f}" for x in row))
    lines += [
        "",
        "singular values of the relative sensitivity matrix: "
        + ", ".join(f"{s:.3g}" for s in result.singular_values),
    ]
    return "\n".join(lines)


def _root(value: complex | None) -> str:
    return (
        "-"
        if value is None
        else f"{value.real:.4g} {'+-' if value.imag >= 0 else '-'} i{abs(value.imag):.4g}"
    )


def _weak_match_warnings(result: CalibrationResult) -> list[str]:
    return [
        f"weak character match: {m.label} is paired with model mode {m.model_mode}, which fits its "
        f"description by {100 * m.description_score:.0f} % ({m.characteristic})"
        for m in result.weak_matches
    ]


def _json(result: CalibrationResult, output: str) -> str:
    return strict_json.dumps(
        {
            "target": result.target.name,
            "success": result.success,
            "message": result.message,
            "output_model": output,
            "max_residual_percent": result.max_residual_percent,
            "modes": [
                {
                    "label": m.label,
                    "target_hz": m.target_hz,
                    "initial_hz": m.initial_hz,
                    "fitted_hz": m.fitted_hz,
                    "residual_percent": m.residual_percent,
                    "model_mode": m.model_mode,
                    "description_score": m.description_score,
                    "characteristic": m.characteristic,
                    "damped_target_hz": _complex(m.damped_target_hz),
                    "damped_fitted_hz": _complex(m.damped_fitted_hz),
                }
                for m in result.modes
            ],
            "weak_matches": [m.label for m in result.weak_matches],
            "search": None
            if result.search is None
            else {
                "method": "differential evolution",
                "seed": result.search.seed,
                "generations": result.search.generations,
                "stalled": result.search.stalled,
                "evaluations": result.search.evaluations,
                "objective": result.search.objective,
                "refined": result.search.refined,
                "refine_evaluations": result.search.refine_evaluations,
                "refine_objective": result.search.refine_objective,
                "refine_objectives": list(result.search.refine_objectives),
            },
            "parameters": [
                {
                    "path": p.path,
                    "prior": p.prior,
                    "lower": p.lower,
                    "upper": p.upper,
                    "fitted": p.fitted,
                    "at_bound": p.at_bound,
                    "information": p.information,
                    "verdict": p.verdict,
                }
                for p in result.parameters
            ],
            "sensitivity": result.sensitivity.tolist(),
            "singular_values": result.singular_values.tolist(),
        },
        indent=1,
    )


def _complex(value: complex | None) -> list[float] | None:
    return None if value is None else [value.real, value.imag]


def run_calibrate(args: argparse.Namespace) -> str:
    """Run ``calibrate`` and return its report."""
    text, origin = _model_text(args)
    output = args.output or "calibrated-model.toml"
    if args.model is not None and Path(output).resolve() == Path(args.model).resolve():
        raise ModelError("--output", output, "a new file (the input model is never edited in place)")
    check_file_target(output, "--output")
    if args.max_evaluations < 2:
        raise ModelError("--max-evaluations", args.max_evaluations, "a solver limit >= 2 evaluations")
    data = parse_toml(text, origin)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        target = _target(args.target, data)
    for name in ("generations", "workers"):
        if getattr(args, name) < 1:
            raise ModelError(f"--{name}", getattr(args, name), "a whole number >= 1")
    for name in ("stall", "refine"):
        if getattr(args, name) < 0:
            raise ModelError(f"--{name}", getattr(args, name), "a whole number >= 0")
    progress = sys.stderr.isatty() if args.progress is None else args.progress
    result = calibrate(
        data,
        target,
        max_evaluations=args.max_evaluations,
        search=args.search,
        start=args.start,
        seed=args.seed,
        generations=args.generations,
        workers=args.workers,
        progress=progress,
        stall=args.stall,
        refine=args.refine if args.search == "global" else 0,
    )
    with atomic_write(output, "w", field="--output") as handle:
        handle.write(updated_model_text(text, data, result))
    if args.format == "json":
        report = _json(result, output)
    else:
        report = f"{file_header(args, text)}\n{_report(result)}\n\nwrote {output}"
    messages = [str(w.message) for w in caught] + _weak_match_warnings(result)
    for message in messages:  # to stderr: stdout stays valid JSON with --format json
        print(f"locodrive calibrate: warning: {message}", file=sys.stderr)
    return report


def run_sensitivity(args: argparse.Namespace) -> str:
    """Run ``sensitivity`` and return the table."""
    if args.modes < 1:
        raise ModelError("--modes", args.modes, "a number of elastic modes >= 1")
    text, origin = _model_text(args)
    data = parse_toml(text, origin)
    table = sensitivity_table(data, tuple(args.parameter) or None, args.modes)
    if args.plot:
        from ..plots.save import save_figure

        save_figure(table.plot(), args.plot, "sensitivity_heatmap")
    if args.format == "json":
        return strict_json.dumps(
            {
                "frequencies_hz": table.frequencies_hz.tolist(),
                "parameters": list(table.parameters),
                "values": table.values.tolist(),
                "relative_sensitivity": table.relative.tolist(),
            }
        )
    if args.format == "csv":
        head = "parameter,value," + ",".join(
            f"f{i + 1}={f:.6g}Hz" for i, f in enumerate(table.frequencies_hz)
        )
        rows = [
            f"{p},{v:.9g}," + ",".join(f"{x:.6g}" for x in table.relative[:, j])
            for j, (p, v) in enumerate(zip(table.parameters, table.values, strict=True))
        ]
        return "\n".join([head, *rows])
    order = np.argsort(-np.abs(table.relative).max(axis=0))
    lines = [
        file_header(args, text),
        "relative sensitivities (p/f) df/dp; modes: "
        + ", ".join(f"{f:.2f} Hz" for f in table.frequencies_hz),
    ]
    for j in order:
        lines.append(f"{table.parameters[j]:<44} " + " ".join(f"{x:7.3f}" for x in table.relative[:, j]))
    return "\n".join(lines)
