"""Worker processes that do not outlive the process that started them.

What it is.  :func:`exit_with_parent` is the initializer of every worker pool locodrive starts (the
sweeps' local processes, the report's studies process, the calibration's search).  A pool's workers wait
for tasks on a pipe; when the parent is killed (SIGKILL leaves no chance to shut the pool down) they would
otherwise go on computing, or wait, for ever.  The initializer starts a daemon thread that waits on the
parent's sentinel and ends the worker the moment the parent is gone.  A worker writes no output file, so
ending it at any point leaves nothing half-written.

Who uses it: :mod:`locodrive.studies.engine`, :mod:`locodrive.report.background`,
:mod:`locodrive.calibration.search`; ``tests/reliability/test_worker_orphans.py`` kills a parent and checks.
"""

from __future__ import annotations

import multiprocessing
import os
import threading
from multiprocessing.connection import wait


def _watch(sentinel: int) -> None:
    wait([sentinel])  # returns when the parent process has ended
    os._exit(1)  # no cleanup: the parent, which would receive the results, is gone


def exit_with_parent() -> None:
    """Pool initializer: end this worker process as soon as its parent process ends."""
    parent = multiprocessing.parent_process()
    if parent is None:  # not a multiprocessing child
        return
    threading.Thread(target=_watch, args=(parent.sentinel,), daemon=True, name="exit-with-parent").start()
