"""Options shared by the study commands (sweep, campbell, stability, montecarlo): value lists, execution,
output.  Units are converted here, at the edge: speeds in km/h unless a unit is given."""

from __future__ import annotations

import argparse
import contextlib
import csv
import io
import math
import shutil
from collections.abc import Iterator
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from ..budget import add_force_option, check_budget
from ..errors import ModelError
from ..export.atomic import check_file_target
from ..export.lock import output_lock
from ..modelfile.ranges import check_plausible
from ..studies.sweep import write_netcdf
from ..units import to_si

if TYPE_CHECKING:  # imported where a dataset is written (start-up time)
    import xarray as xr

_HELP_VALUES = "values: 'A,B,C' or 'START:STOP:COUNT' (linear) or 'START:STOP:COUNT:log'"


def parse_values(
    text: str,
    option: str,
    dimension: str = "dimensionless",
    unit: str = "",
    *,
    kind: str = "sweep point",
    force: bool = False,
) -> tuple[float, ...]:
    """A list ``a,b,c`` or a range ``start:stop:count[:log]`` in ``unit`` (when bare), converted to SI.

    A range's count is checked against the work budget (:mod:`locodrive.budget`, items of ``kind``)
    before its values are made, so that a mistyped count fails at once.

    Raises
    ------
    ModelError
        If the text is neither form, a count is < 1, a log range includes a value <= 0, or the count
        alone exceeds the budget (unless ``force``).
    """

    def number(item: str) -> float:
        item = item.strip()
        try:
            float(item)
        except ValueError:
            value = to_si(item, dimension, option)
        else:
            value = to_si(f"{item} {unit}" if unit else item, dimension, option)
        if not math.isfinite(value):
            raise ModelError(option, item, "finite values")
        check_plausible(option, item, value, dimension)
        return value

    parts = text.split(":")
    if len(parts) in (3, 4) and "," not in text:
        try:
            count = int(parts[2])
        except ValueError:
            raise ModelError(option, text, _HELP_VALUES) from None
        start, stop = number(parts[0]), number(parts[1])
        if count < 1 or (len(parts) == 4 and (parts[3] != "log" or start <= 0 or stop <= 0)):
            raise ModelError(option, text, _HELP_VALUES + " (count >= 1, log needs values > 0)")
        check_budget(option, text, kind, count, force=force)
        grid = np.geomspace(start, stop, count) if len(parts) == 4 else np.linspace(start, stop, count)
        return tuple(float(x) for x in grid)
    if ":" in text:
        raise ModelError(option, text, _HELP_VALUES)
    return tuple(number(item) for item in text.split(",") if item.strip())


def add_execution_options(p: argparse.ArgumentParser) -> None:
    """``--workers``, ``--scheduler``, ``--no-resume``, ``--no-progress``."""
    p.add_argument(
        "--workers",
        type=int,
        metavar="N",
        help="processes that compute, this one included (default: all cores)",
    )
    p.add_argument("--scheduler", metavar="ADDRESS", help="run on an existing Dask cluster (tcp://host:8786)")
    p.add_argument("--no-resume", action="store_true", help="ignore finished chunks of an interrupted run")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    add_force_option(p)


def add_output_options(p: argparse.ArgumentParser, plot_help: str) -> None:
    """``--format``, ``--plot DIR``, ``--netcdf FILE`` (alias ``-o``)."""
    p.add_argument("--format", choices=("table", "csv", "json"), default="table")
    p.add_argument("--plot", metavar="DIR", help=plot_help)
    p.add_argument("-o", "--netcdf", metavar="FILE.nc", help="write the dataset as NetCDF (atomically)")


def store_for(args: argparse.Namespace) -> Path | None:
    """Resume folder next to the NetCDF output (``FILE.nc.partial``); None without ``--netcdf``."""
    if not args.netcdf:
        return None
    path = check_file_target(args.netcdf, "--netcdf")
    store = path.with_name(path.name + ".partial")
    if store.exists() and not store.is_dir():
        raise ModelError("--netcdf", str(path), f"an output whose resume folder {store} is not a file")
    if args.no_resume and store.exists():
        shutil.rmtree(store)
    return store


@contextlib.contextmanager
def study_output(args: argparse.Namespace) -> Iterator[Path | None]:
    """The resume folder of ``--netcdf`` (:func:`store_for`), with the output locked for the whole run.

    Raises
    ------
    ModelError
        If another run writes the same ``--netcdf`` file (:func:`locodrive.export.lock.output_lock`).
    """
    if not args.netcdf:
        yield None
        return
    with output_lock(args.netcdf, "--netcdf"):
        yield store_for(args)


def finish_store(store: Path | None) -> None:
    """Remove the resume folder once the result is written."""
    if store is not None and store.exists():
        shutil.rmtree(store)


def save_dataset(args: argparse.Namespace, ds: xr.Dataset, store: Path | None) -> None:
    """Write ``ds`` to ``--netcdf`` (if given), then drop the resume folder that produced it."""
    if args.netcdf:
        write_netcdf(ds, args.netcdf)
        finish_store(store)


def csv_text(rows: list[dict]) -> str:
    """Rows of dicts as CSV (header from the first row)."""
    if not rows:
        return ""
    out = io.StringIO()
    writer = csv.DictWriter(out, fieldnames=list(rows[0]), lineterminator="\n")
    writer.writeheader()
    writer.writerows(rows)
    return out.getvalue().rstrip("\n")


def check_workers(args: argparse.Namespace) -> None:
    """Raise :class:`ModelError` for ``--workers`` < 1."""
    if args.workers is not None and args.workers < 1:
        raise ModelError("--workers", args.workers, "a number of worker processes >= 1")
