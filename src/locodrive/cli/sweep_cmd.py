"""``locodrive sweep``: damped modes and gear forces over a grid of operating and model parameters."""

from __future__ import annotations

import argparse
import math
from pathlib import Path

import numpy as np

from ..budget import check_budget
from ..errors import ModelError
from ..export import strict_json
from ..studies.sweep import Axis, sweep
from .common import add_damping_options, add_model_options, load, model_header
from .study_options import (
    add_execution_options,
    add_output_options,
    check_workers,
    csv_text,
    parse_values,
    save_dataset,
    study_output,
)

#: Printed as one row per point up to this many points; beyond, a summary.
_TABLE_ROWS = 200


def register(sub: argparse._SubParsersAction) -> None:
    """Add the command to the parser."""
    p = sub.add_parser("sweep", help="damped modes and gear forces over a grid (xarray/NetCDF)")
    add_model_options(p)
    add_damping_options(p)
    p.add_argument("--s0", metavar="VALUES", help="creepages, e.g. '0.001,0.01' or '1e-4:0.1:50:log'")
    p.add_argument("--speed", metavar="VALUES", help="speeds [km/h], e.g. '20:220:11'")
    p.add_argument("--wheel-load", metavar="VALUES", help="wheel loads [N]")
    p.add_argument("--rail", nargs="+", choices=("dry", "wet", "model"), help="rail conditions")
    p.add_argument("--wheel-radius", metavar="VALUES", help="wheel radii [m] (new 0.625, worn 0.585)")
    p.add_argument(
        "--param",
        action="append",
        default=[],
        metavar="PATH=VALUES",
        help="model parameter axis, e.g. 'disc_clutch.stiffness=5e4,9.2e4,2e5' (SI, repeatable)",
    )
    p.add_argument("--limit-hz", type=float, default=3000.0, metavar="HZ", help="report modes below (3000)")
    add_execution_options(p)
    add_output_options(p, "write maps of the largest real part and the gear force into DIR")
    p.set_defaults(run=run)


def axes_from(args: argparse.Namespace) -> list[Axis]:
    """Grid axes from the options, in the order s0, speed, wheel load, rail, radius, parameters."""
    axes = []
    specs = (
        ("creepage", args.s0, "dimensionless", ""),
        ("speed", args.speed, "speed", "km/h"),
        ("wheel_load", args.wheel_load, "force", "N"),
        ("wheel_radius", args.wheel_radius, "length", "m"),
    )
    option = {
        "creepage": "--s0",
        "speed": "--speed",
        "wheel_load": "--wheel-load",
        "wheel_radius": "--wheel-radius",
    }
    for name, text, dimension, unit in specs:
        if text is not None:
            axes.append(Axis(name, parse_values(text, option[name], dimension, unit, force=args.force)))
    if args.rail:
        axes.append(Axis("rail", tuple(dict.fromkeys(args.rail))))
    for spec in args.param:
        path, sep, values = spec.partition("=")
        if not sep or not path.strip():
            raise ModelError("--param", spec, "PATH=VALUES, e.g. disc_clutch.stiffness=5e4,9.2e4")
        axes.append(Axis(path.strip(), parse_values(values, "--param", force=args.force)))
    if not axes:
        raise ModelError(
            "sweep", "no axis", "at least one of --s0, --speed, --wheel-load, --rail, --wheel-radius, --param"
        )
    return axes


def point_rows(ds) -> list[dict]:
    """One record per grid point: axis values, stability, gear-force amplitudes and their frequencies."""
    grid = [d for d in ds["max_real_part_hz"].dims]
    stacked = ds.stack(point=grid)
    amps = stacked["gear_force_amplitude_n"].transpose("point", "harmonic").values
    freqs = stacked["harmonic_frequency_hz"].transpose("point", "harmonic").values
    damping = stacked["damping_factor"].transpose("point", "mode").values
    coords = {d: stacked[d].values for d in grid}  # each array read once, not once per point
    columns = {
        key: stacked[key].values
        for key in ("max_real_part_hz", "real_part_tolerance_hz", "unstable", "unstable_mode")
    }
    harmonic_hz = ds["harmonic_hz"].values
    rows = []
    for i in range(stacked.sizes["point"]):
        row = {}
        for d in grid:
            value = coords[d][i]
            row[d] = value * 3.6 if d == "speed" else (str(value) if d == "rail" else float(value))
        row = {("speed_kmh" if k == "speed" else k): v for k, v in row.items()}
        row["max_real_part_hz"] = float(columns["max_real_part_hz"][i])
        row["real_part_tolerance_hz"] = float(columns["real_part_tolerance_hz"][i])
        row["unstable"] = bool(columns["unstable"][i])
        row["unstable_mode"] = int(columns["unstable_mode"][i])
        row["min_damping_factor"] = float(np.min(damping[i][1:])) if damping.shape[1] > 1 else 0.0
        # column names keep the harmonics of the model's own operating point (Tab. 2 for the 109E);
        # harmonic_K_hz is where harmonic K lies at this point
        for k, f in enumerate(harmonic_hz):
            row[f"gear_force_{f:g}_hz_n"] = float(amps[i, k])
        for k in range(freqs.shape[1]):
            row[f"harmonic_{k + 1}_hz"] = float(freqs[i, k])
        rows.append(row)
    return rows


def render_table(ds, rows: list[dict], header: str = "") -> str:
    """Header and one line per point (or a summary for large grids)."""
    dims = ", ".join(f"{d} {n}" for d, n in ds.sizes.items())
    lines = [header or ds.attrs["model_name"], f"sweep over {dims}"]
    if len(rows) > _TABLE_ROWS:
        worst = max(rows, key=lambda r: r["max_real_part_hz"])
        lines.append(
            f"{len(rows)} points; largest real part {worst['max_real_part_hz']:.4g} Hz at "
            + ", ".join(f"{k} = {v}" for k, v in worst.items() if k not in ("max_real_part_hz",))
        )
        return "\n".join(lines)
    keys = list(rows[0])
    lines.append("  ".join(f"{k:>14}" for k in keys))
    for r in rows:
        lines.append("  ".join(f"{v:>14.6g}" if isinstance(v, float) else f"{v!s:>14}" for v in r.values()))
    return "\n".join(lines)


def run(args: argparse.Namespace) -> str:
    """Run the command and return its output (the ``--netcdf`` output locked while it runs)."""
    with study_output(args) as store:
        return _run(args, store)


def _run(args: argparse.Namespace, store: Path | None) -> str:
    check_workers(args)
    model = load(args)
    axes = axes_from(args)
    count = math.prod(len(a.values) for a in axes)
    check_budget("sweep", f"{count} points", "sweep point", count, workers=args.workers, force=args.force)
    ds = sweep(
        model,
        axes,
        limit_hz=args.limit_hz,
        scheduler=args.scheduler,
        workers=args.workers,
        store=store,
        progress=not args.no_progress,
    )
    save_dataset(args, ds, store)
    if args.plot:
        from ..plots.save import save_figure
        from ..plots.studies import plot_sweep_map

        save_figure(plot_sweep_map(ds, "max_real_part_hz"), args.plot, "sweep_max_real_part")
        save_figure(plot_sweep_map(ds, "gear_force_amplitude_n"), args.plot, "sweep_gear_force")
    rows = point_rows(ds)
    if args.format == "json":
        attrs = {k: v for k, v in ds.attrs.items() if k != "model_file"}
        return strict_json.dumps({"model": model.name, "attrs": attrs, "points": rows}, indent=1)
    if args.format == "csv":
        return csv_text(rows)
    return render_table(ds, rows, model_header(args, model))
