"""Benchmark: the (s0, v) operating map of the built-in 109E, exact low-rank path vs brute force, one run.

Run by hand (never a timed unit test):
    .venv/bin/python benchmarks/bench_studies.py [--size 100] [--workers 2] [--dask]

The map of issue 12 (``locodrive sweep --s0 1e-4:0.02:100:log --speed 5:220:100 --workers 2``): damped
modes below 3 kHz paired by shape, the largest real part and the five gear-force amplitudes at every point
of the reduced modal model.  Both paths run as fresh processes (start-up, worker spawn, reduced-model
build and dataset included), one after the other in this run:

- ``lowrank``: lines of creepage tracked from one eigen-decomposition per line
  (:mod:`locodrive.studies.lowrank`);
- ``dense``: one dense eigen-solution per point (the brute-force path of issue 5).

Printed side by side: wall time, ratio, peak memory (largest resident set of the main process and of any
worker), the difference between the two maps (roots relative to max(|lambda|, 1 rad/s), gear-force
amplitudes) and the errors each dataset records (against the dense path and against the full model).
Then the per-point cost of both paths in this process (one BLAS thread), free of start-up.  The machine
is shared: the load average is printed with the figures.  Targets of issue 12: <= 10 s, aim 3 s.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

# One BLAS thread: on this shared 2-core machine multi-threaded BLAS under load is erratic (peers.md).
for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

import numpy as np  # noqa: E402

_ERROR_KEYS = (
    "lowrank_vs_dense_root_error",
    "lowrank_vs_dense_gear_force_error",
    "lowrank_checked_lines",
    "lowrank_fallback_points",
    "reduced_vs_full_frequency_error",
    "reduced_vs_full_eigenvalue_error",
    "reduced_vs_full_gear_force_error",
)


def _axes(size: int):
    from locodrive.studies.sweep import Axis

    return [
        Axis("creepage", tuple(np.geomspace(1e-4, 0.02, size))),
        Axis("speed", tuple(np.linspace(5.0, 220.0, size) / 3.6)),
    ]


def _child(method: str, size: int, workers: int, out: str, dask: bool) -> None:
    """Run one path (in its own process) and print wall time and peak memory as JSON."""
    t0 = time.perf_counter()
    import locodrive as ld
    from locodrive.studies.sweep import sweep, write_netcdf

    model = ld.builtin_model()
    if dask:
        from distributed import Client, LocalCluster

        with (
            LocalCluster(n_workers=workers, threads_per_worker=1, dashboard_address=None) as cluster,
            Client(cluster) as client,
        ):
            ds = sweep(model, _axes(size), scheduler=client, progress=False, method=method)
    else:
        ds = sweep(model, _axes(size), workers=workers, progress=False, method=method)
    write_netcdf(ds, out)
    wall = time.perf_counter() - t0
    own = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    workers_rss = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss
    print(json.dumps({"wall": wall, "rss_main_kb": own, "rss_worker_kb": workers_rss}))


def _run(method: str, size: int, workers: int, folder: Path, dask: bool) -> tuple[dict, Path]:
    out = folder / f"{method}.nc"
    command = [sys.executable, __file__, "--child", method, "--size", str(size), "--workers", str(workers)]
    command += ["--out", str(out)] + (["--dask"] if dask else [])
    t0 = time.perf_counter()
    done = subprocess.run(command, check=True, capture_output=True, text=True)
    figures = json.loads(done.stdout.strip().splitlines()[-1])
    figures["process_wall"] = time.perf_counter() - t0
    return figures, out


def _per_point(size: int) -> tuple[float, float, int]:
    """Seconds per point of the two paths on three lines of ``size`` creepages, in this process."""
    from threadpoolctl import threadpool_limits

    import locodrive as ld
    from locodrive.studies.lowrank import evaluate_line
    from locodrive.studies.reduced import evaluate, reduced_drive

    model = ld.builtin_model()
    reduced = reduced_drive(model)
    lines = [
        [ld.OperatingPoint(creepage=s, speed=v / 3.6, wheel_load=1e5) for s in np.geomspace(1e-4, 0.02, size)]
        for v in (5.0, 110.0, 220.0)
    ]
    count = sum(len(points) for points in lines)
    with threadpool_limits(limits=1):
        t0 = time.perf_counter()
        fallbacks = sum(evaluate_line(reduced, model, points).fallbacks for points in lines)
        fast = (time.perf_counter() - t0) / count
        t0 = time.perf_counter()
        for points in lines:
            for point in points:
                evaluate(reduced, model, point)
        dense = (time.perf_counter() - t0) / count
    return fast, dense, fallbacks


def _compare(fast_path: Path, dense_path: Path) -> tuple[float, float, dict, dict]:
    from locodrive.studies.sweep import read_netcdf

    fast, dense = read_netcdf(fast_path), read_netcdf(dense_path)
    lam_f = fast["alpha_hz"].values + 1j * fast["beta_hz"].values
    lam_d = dense["alpha_hz"].values + 1j * dense["beta_hz"].values
    roots = float(np.max(np.abs(lam_f - lam_d) / np.maximum(np.abs(lam_d), 1.0 / (2 * np.pi))))
    a_f, a_d = fast["gear_force_amplitude_n"].values, dense["gear_force_amplitude_n"].values
    force = float(np.max(np.abs(a_f - a_d) / a_d))
    return roots, force, dict(fast.attrs), dict(dense.attrs)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--size", type=int, default=100, help="grid points per axis (default 100)")
    parser.add_argument("--workers", type=int, default=2, help="worker processes (default 2)")
    parser.add_argument("--dask", action="store_true", help="on a local Dask cluster instead of processes")
    parser.add_argument("--child", choices=("lowrank", "dense"), help=argparse.SUPPRESS)
    parser.add_argument("--out", help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.child:
        _child(args.child, args.size, args.workers, args.out, args.dask)
        return
    size = args.size
    print(
        f"python {platform.python_version()}, numpy {np.__version__}, cores {os.cpu_count()}, "
        f"OMP_NUM_THREADS={os.environ.get('OMP_NUM_THREADS')}, grid {size} x {size} = {size * size} points, "
        f"{args.workers} {'Dask workers' if args.dask else 'worker processes'}"
    )
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        load0 = os.getloadavg()[0]
        fast, fast_nc = _run("lowrank", size, args.workers, folder, args.dask)
        load1 = os.getloadavg()[0]
        dense, dense_nc = _run("dense", size, args.workers, folder, args.dask)
        load2 = os.getloadavg()[0]
        roots, force, fast_attrs, dense_attrs = _compare(fast_nc, dense_nc)
    rows = [
        ("wall time, whole command [s]", fast["process_wall"], dense["process_wall"], ".2f"),
        ("  of which in the sweep process [s]", fast["wall"], dense["wall"], ".2f"),
        ("peak RSS main process [MB]", fast["rss_main_kb"] / 1024, dense["rss_main_kb"] / 1024, ".0f"),
        ("peak RSS largest worker [MB]", fast["rss_worker_kb"] / 1024, dense["rss_worker_kb"] / 1024, ".0f"),
        ("load average before the run", load0, load1, ".2f"),
    ]
    print(f"{'':36s}{'low-rank (new)':>16s}{'dense (old)':>16s}")
    for label, new, old, fmt in rows:
        print(f"{label:36s}{new:16{fmt}}{old:16{fmt}}")
    print(f"{'load average after the runs':36s}{load2:16.2f}")
    for key in _ERROR_KEYS:
        print(f"{key:36s}{fast_attrs[key]:16.3g}{dense_attrs[key]:16.3g}")
    print(
        f"speed-up dense / low-rank (whole command): {dense['process_wall'] / fast['process_wall']:.2f}x; "
        f"maps differ by {roots:.2e} (roots, relative) and {force:.2e} (gear-force amplitudes)"
    )
    fast_pt, dense_pt, fallbacks = _per_point(size)
    print(
        f"per point in this process (3 lines of {size}): low-rank {fast_pt * 1e3:.2f} ms, dense "
        f"{dense_pt * 1e3:.2f} ms, ratio {dense_pt / fast_pt:.2f}x ({fallbacks} safeguard fallbacks)"
    )


if __name__ == "__main__":
    main()
