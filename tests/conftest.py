"""Test-session set-up shared by all test folders: one BLAS thread per process.

The test problems are small dense matrices (a few hundred rows at most).  Multi-threaded OpenBLAS gains
nothing on them and, on a shared two-core machine, its spinning threads make single tests up to 7x slower
(the free-decay test: 20 s with the default threads under load, 3 s with one).  The limit is set in the
environment too, so the CLI subprocesses and the studies' worker processes inherit it.  Results do not
depend on it: the studies already run their chunks with one BLAS thread.
"""

from __future__ import annotations

import os

for _name in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_name, "1")

from threadpoolctl import threadpool_limits  # noqa: E402  (after the environment is set)

_LIMIT = threadpool_limits(limits=1)
