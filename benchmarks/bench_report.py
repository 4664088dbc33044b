"""Benchmark: ``locodrive report`` of the built-in 109E, step by step (issue 12: the report in <= 15 s).

Run by hand (never a timed unit test):  .venv/bin/python benchmarks/bench_report.py [OUTPUT_DIR]

Builds the report twice in one run, as the CLI does (the operating-range studies in a second process,
``parallel=True``, the new path) and all in this process (``parallel=False``, the old path), and prints
per step the wall time and the CPU time of this process, the totals side by side with their ratio, the
peak memory of this process, and whether the two reports agree (every table cell and data file; the
reproducibility section's time stamp excepted).  On a shared machine give the load average with it: the
second process only helps when a second core is free.
"""

from __future__ import annotations

import itertools
import os
import resource
import sys
import tempfile
import time
from pathlib import Path

# One BLAS thread: on this shared 2-core machine multi-threaded BLAS under load is erratic (peers.md).
for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

import locodrive as ld  # noqa: E402
from locodrive.report import build_report, write_report  # noqa: E402
from locodrive.studies.report_sections import REPORT_STUDIES  # noqa: E402


def _run(parallel: bool, folder: Path):
    steps: list[tuple[str, float, float]] = []

    def progress(step: str) -> None:
        steps.append((step, time.perf_counter(), time.process_time()))

    wall0, cpu0 = time.perf_counter(), time.process_time()
    report = build_report(ld.builtin_model(), progress=progress, studies=REPORT_STUDIES, parallel=parallel)
    progress("writing HTML, PDF, figures and data")
    html = write_report(report, folder)
    progress("done")
    return report, steps, wall0, cpu0, html


def _cells(report) -> list:
    sections = [s for s in report.sections if "eproducib" not in s.title]
    return [(t.caption, t.rows) for s in sections for t in s.tables] + sorted(
        (k, v) for k, v in report.data_files.items() if k != "reproducibility.json"
    )


def main() -> None:
    from locodrive.report.background import idle_cores

    idle = idle_cores()
    busy = "" if idle >= 1.0 else "(< 1: both runs in one process)"
    print(f"idle cores by the load average: {idle:.2f}", busy)
    with tempfile.TemporaryDirectory() as tmp:
        base = Path(sys.argv[1]) if len(sys.argv) > 1 else Path(tmp)
        runs = {}
        build_report(ld.builtin_model())  # warm-up (imports, font cache), not timed
        for label, parallel in (("new: studies in a second process", True), ("old: one process", False)):
            runs[label] = _run(parallel, base / ("report" if parallel else "report-serial"))
            _, steps, wall0, cpu0, html = runs[label]
            print(f"\n{label}\n{'step':<42} {'wall [s]':>9} {'cpu [s]':>9}")
            for (name, wall, cpu), (_, wall_next, cpu_next) in itertools.pairwise(steps):
                print(f"{name:<42} {wall_next - wall:9.2f} {cpu_next - cpu:9.2f}")
            print(f"{'total':<42} {steps[-1][1] - wall0:9.2f} {steps[-1][2] - cpu0:9.2f}")
            sizes = html.stat().st_size, html.with_suffix(".pdf").stat().st_size
            print(f"report.html {sizes[0] / 1e6:.2f} MB, report.pdf {sizes[1] / 1e6:.2f} MB")
        (new, s_new, w_new, *_), (old, s_old, w_old, *_) = runs.values()
        t_new, t_old = s_new[-1][1] - w_new, s_old[-1][1] - w_old
        print(f"\nwall: new {t_new:.2f} s, old {t_old:.2f} s, ratio old/new {t_old / t_new:.2f}")
        print(f"peak RSS of this process {resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024:.0f} MB")
        print("tables and data files identical:", _cells(new) == _cells(old))
        print(f"load average at the end: {os.getloadavg()[0]:.2f} on {os.cpu_count()} cores")


if __name__ == "__main__":
    main()
