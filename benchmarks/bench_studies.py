"""Benchmark: a 100 x 100 (s0, v) sweep of the built-in 109E, local processes vs a local Dask cluster.

Run by hand (never a timed unit test):  .venv/bin/python benchmarks/bench_studies.py [--size 100]

At every point: damped modes below 3 kHz (paired by shape) and the five gear-force amplitudes, with the
reduced modal model of ``locodrive.studies.reduced``.  Reports the per-point cost of the reduced and of
the full model in this process, the sweep on the default local executor (2 processes) and on a local Dask
cluster of 2 single-threaded worker processes (cluster start-up reported separately), their ratio, and
whether both datasets are identical.  Target of issue 5: under 60 s, aim 20 s.  The machine is shared:
the load average is printed with the figures.
"""

from __future__ import annotations

import argparse
import os
import platform
import time

# One BLAS thread: on this shared 2-core machine multi-threaded BLAS under load is erratic (peers.md).
for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

import numpy as np  # noqa: E402
import scipy.linalg as sla  # noqa: E402

import locodrive as ld  # noqa: E402
from locodrive.analysis.eigen import damped_modes  # noqa: E402
from locodrive.analysis.response import harmonic_response, pulsation_excitation  # noqa: E402
from locodrive.studies.reduced import evaluate, reduced_drive  # noqa: E402
from locodrive.studies.sweep import Axis, sweep  # noqa: E402


def per_point_costs(model: ld.DriveModel) -> tuple[float, float]:
    """Seconds per point of the reduced and of the full model (eig 254 + direct solves), in this process."""
    reduced = reduced_drive(model)
    structure = ld.drive_structure(model)
    points = [
        ld.OperatingPoint(creepage=s, speed=v, wheel_load=1e5) for s in (1e-3, 0.05) for v in (10.0, 60.0)
    ]
    t0 = time.perf_counter()
    for _ in range(25):
        for p in points:
            evaluate(reduced, model, p)
    fast = (time.perf_counter() - t0) / (25 * len(points))
    t0 = time.perf_counter()
    for p in points:
        drive = ld.drive_system(structure, p)
        damped_modes(drive.system)
        harmonic_response(drive, pulsation_excitation(drive))
    full = (time.perf_counter() - t0) / len(points)
    return fast, full


def _eig_work(seed: int) -> float:
    """Wall time [s] of 100 dense eigen-solutions of the sweep's size (116 x 116)."""
    a = np.random.default_rng(seed).random((116, 116))
    t0 = time.perf_counter()
    for _ in range(100):
        sla.lapack.dgeev(a)
    return time.perf_counter() - t0


def free_cores() -> float:
    """How many cores this benchmark really gets: 2 x single time / time of two simultaneous copies."""
    from concurrent.futures import ProcessPoolExecutor

    with ProcessPoolExecutor(2) as pool:
        list(pool.map(_eig_work, [0, 1]))  # start-up
        single = pool.submit(_eig_work, 2).result()
        t0 = time.perf_counter()
        list(pool.map(_eig_work, [3, 4]))
        both = time.perf_counter() - t0
    return 2.0 * single / both


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--size", type=int, default=100, help="grid points per axis (default 100)")
    size = parser.parse_args().size
    model = ld.builtin_model()
    axes = [
        Axis("creepage", tuple(np.geomspace(1e-4, 0.1, size))),
        Axis("speed", tuple(np.linspace(5.0, 220.0, size) / 3.6)),
    ]
    print(
        f"python {platform.python_version()}, numpy {np.__version__}, cores {os.cpu_count()}, "
        f"load {os.getloadavg()[0]:.2f}, OMP_NUM_THREADS={os.environ.get('OMP_NUM_THREADS')}, "
        f"grid {size} x {size} = {size * size} points"
    )
    cores = free_cores()
    print(f"effective free cores (two simultaneous dense eig jobs vs one): {cores:.2f} of 2")
    fast, full = per_point_costs(model)
    print(
        f"per point, this process: reduced {fast * 1e3:.2f} ms, full model {full * 1e3:.1f} ms"
        f" (ratio {full / fast:.1f}x); serial estimate {fast * size * size:.1f} s"
    )
    t0 = time.perf_counter()
    local = sweep(model, axes, progress=False)
    t_local = time.perf_counter() - t0
    print(
        f"local executor (2 processes):   {t_local:7.1f} s  ({t_local / size**2 * 1e3:.2f} ms/point)"
        f"  load {os.getloadavg()[0]:.2f}"
    )
    from distributed import Client, LocalCluster

    t0 = time.perf_counter()
    with (
        LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cluster,
        Client(cluster) as client,
    ):
        t_start = time.perf_counter() - t0
        t0 = time.perf_counter()
        remote = sweep(model, axes, scheduler=client, progress=False)
        t_dask = time.perf_counter() - t0
    print(
        f"Dask LocalCluster (2 workers):  {t_dask:7.1f} s  ({t_dask / size**2 * 1e3:.2f} ms/point),"
        f" cluster start {t_start:.1f} s  load {os.getloadavg()[0]:.2f}"
    )
    print(
        f"ratio Dask / local: {t_dask / t_local:.2f}; serial estimate / local: {fast * size**2 / t_local:.2f}"
    )
    print(
        f"datasets identical: {local.identical(remote)}; "
        f"unstable points: {int((local['max_real_part_hz'] > 0).sum())} of {size * size}"
    )


if __name__ == "__main__":
    main()
