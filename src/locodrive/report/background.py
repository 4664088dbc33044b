"""The report's operating-range studies in a second process, while the first does everything else.

What it is.  ``locodrive report`` spends about half of its time in the operating-range studies (Campbell
diagram, stability map, transient loads, their figures) and the other half in the modal analysis, the
forced responses and their figures; the two halves share nothing but the model.  On a machine with two or
more cores, of which at least one is idle besides this process's own (:func:`idle_cores`),
:func:`start_studies` runs
the studies in one worker process (``spawn``: a fresh interpreter,
no state inherited from this one, so a calling script needs the ``__main__`` guard, as for the sweeps'
local workers) and :meth:`PendingStudies.result` collects their sections and data
files; with one core, on a busy machine (measured: with one of two cores taken by another job the two
processes take longer than one), or when the studies callable cannot be sent to another process, they run
in this process when collected.  Either way the results are the same numbers: the worker runs the same
code on the same model, with one BLAS thread as the studies always do.

The worker writes no file: its sections come back through the pipe and the report is written by the
caller alone, atomically (:mod:`locodrive.report.write`), so a kill leaves no half-written output.  Used
by :func:`locodrive.report.build.build_report`.
"""

from __future__ import annotations

import os
import pickle
from collections.abc import Callable
from concurrent.futures import Future
from dataclasses import dataclass
from typing import Any

from ..drive.model import DriveModel, OperatingPoint


def _run(studies: Callable[..., Any], model: DriveModel, point: OperatingPoint) -> tuple[Any, dict]:
    """Run ``studies`` with its own data-file dict (in the worker, or here); returns both."""
    from threadpoolctl import threadpool_limits

    files: dict[str, str] = {}
    with threadpool_limits(limits=1):  # as every study: small dense problems
        return studies(model, files, point=point), files


def run_studies(
    studies: Callable[..., Any], model: DriveModel, point: OperatingPoint, data_files: dict[str, str]
) -> Any:
    """Run ``studies`` in this process, as the worker would (one BLAS thread); adds its data files."""
    out, files = _run(studies, model, point)
    data_files.update(files)
    return out


def _cores() -> int:
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # not on Linux
        return os.cpu_count() or 1


def idle_cores() -> float:
    """Cores not taken by other runnable processes [-] (all cores if unknown).

    The smaller of two loads counts: the 1-minute load average (which lags: a job that just ended still
    counts) and the processes runnable right now (``/proc/loadavg``, this one included).
    """
    try:
        load = os.getloadavg()[0]
    except OSError:
        return float(_cores())
    try:
        with open("/proc/loadavg", encoding="ascii") as handle:
            load = min(load, float(handle.read().split()[3].split("/")[0]))
    except (OSError, IndexError, ValueError):  # not Linux
        pass
    return _cores() - load


@dataclass(frozen=True)
class PendingStudies:
    """Studies started by :func:`start_studies`; :meth:`result` waits for them (once)."""

    studies: Callable[..., Any]
    model: DriveModel
    point: OperatingPoint
    future: Future | None = None
    executor: Any = None

    def result(self, data_files: dict[str, str]) -> Any:
        """The studies' result; their data files are added to ``data_files``."""
        if self.future is None:
            return run_studies(self.studies, self.model, self.point, data_files)
        try:
            out, files = self.future.result()
        finally:
            self.executor.shutdown(wait=True)
        data_files.update(files)
        return out

    def cancel(self) -> None:
        """Stop the worker (after an error in this process)."""
        if self.executor is not None:
            self.executor.shutdown(wait=False, cancel_futures=True)


def start_studies(
    studies: Callable[..., Any], model: DriveModel, point: OperatingPoint, parallel: bool = True
) -> PendingStudies:
    """Start the studies in a worker process if that can help; else defer them to :meth:`result`.

    Parameters
    ----------
    studies : callable
        ``studies(model, data_files, point=...)`` as :func:`locodrive.studies.report_sections.study_sections`.
    model : DriveModel
    point : OperatingPoint
    parallel : bool
        False runs them in this process.
    """
    pending = PendingStudies(studies, model, point)
    # a second process pays only with a core to itself; on a busy machine it slows both halves down
    if not parallel or _cores() < 2 or idle_cores() < 1.0:
        return pending
    try:
        pickle.dumps((studies, model, point))
    except (pickle.PicklingError, AttributeError, TypeError):  # a local function: run it here
        return pending
    import multiprocessing
    from concurrent.futures import ProcessPoolExecutor

    from ..workers import exit_with_parent

    executor = ProcessPoolExecutor(
        max_workers=1, mp_context=multiprocessing.get_context("spawn"), initializer=exit_with_parent
    )
    return PendingStudies(studies, model, point, executor.submit(_run, studies, model, point), executor)
