"""Benchmark: the Campbell diagram of the built-in 109E, roots tracked along the speed vs dense, one run.

Run by hand (never a timed unit test):
    .venv/bin/python benchmarks/bench_campbell.py [--speeds 22 40 100 200 1000] [--repeat 2]

For each number of speeds over 10-220 km/h (s0 = the model's, one BLAS thread) the diagram is computed
twice in this process, alternating ``--repeat`` times:

- ``tracked``: the roots tracked from speed to speed (:func:`locodrive.studies.lowrank.track_speeds`), the
  path :func:`locodrive.studies.campbell.campbell_diagram` takes from ``MIN_TRACKED_SPEEDS`` speeds on;
- ``dense``: one dense eigen-solution of the reduced model per speed (the path below that).

Printed side by side: the best time per speed of each, their ratio, the largest relative root difference
between the two diagrams (relative to max(|lambda|, 1 rad/s)), whether the crossings agree, and the peak
memory of this process.  The machine is shared: the load average is printed with the figures.
"""

from __future__ import annotations

import argparse
import os
import resource
import time

# One BLAS thread: on this shared 2-core machine multi-threaded BLAS under load is erratic (peers.md).
for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

import numpy as np  # noqa: E402

import locodrive as ld  # noqa: E402
from locodrive.studies import campbell  # noqa: E402


def _diagram(model, speeds: np.ndarray, tracked: bool):
    saved = campbell.MIN_TRACKED_SPEEDS
    campbell.MIN_TRACKED_SPEEDS = 2 if tracked else 10**9
    try:
        start = time.perf_counter()
        result = campbell.campbell_diagram(model, speeds)
        return result, time.perf_counter() - start
    finally:
        campbell.MIN_TRACKED_SPEEDS = saved


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--speeds", type=int, nargs="+", default=[22, 40, 100, 200, 1000])
    parser.add_argument("--repeat", type=int, default=2)
    args = parser.parse_args()
    model = ld.builtin_model()
    _diagram(model, np.linspace(10.0, 220.0, 8) / 3.6, True)  # warm-up: imports, reduced model
    threshold = campbell.MIN_TRACKED_SPEEDS
    print(f"load average {os.getloadavg()[0]:.2f} before; campbell.MIN_TRACKED_SPEEDS = {threshold}")
    print(f"{'speeds':>7} {'tracked [ms]':>13} {'dense [ms]':>11} {'ratio':>6} {'root diff':>10} crossings")
    for n in args.speeds:
        speeds = np.linspace(10.0, 220.0, n) / 3.6
        best = {True: np.inf, False: np.inf}
        results = {}
        for _ in range(args.repeat):
            for tracked in (True, False):
                results[tracked], seconds = _diagram(model, speeds, tracked)
                best[tracked] = min(best[tracked], seconds)
        a, b = results[True], results[False]
        diff = float(np.max(np.abs(a.eigenvalues - b.eigenvalues) / np.maximum(np.abs(b.eigenvalues), 1.0)))
        same = [(c.mode, c.excitation) for c in a.crossings] == [(c.mode, c.excitation) for c in b.crossings]
        verdict = f"{'same' if same else 'DIFFER'} ({len(b.crossings)})"
        print(
            f"{n:7d} {1e3 * best[True] / n:13.2f} {1e3 * best[False] / n:11.2f} "
            f"{best[False] / best[True]:6.2f} {diff:10.1e} {verdict}"
        )
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    print(f"peak RSS of this process {peak:.0f} MB; load average {os.getloadavg()[0]:.2f} after")


if __name__ == "__main__":
    main()
