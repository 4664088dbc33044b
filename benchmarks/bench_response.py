"""Benchmark: modal analysis, full pulsation response and frequency response of the built-in 109E.

Run by hand (never a timed unit test):  .venv/bin/python benchmarks/bench_response.py

Reports the median of repeated runs and, because machines here are shared and noisy, ratios measured
in the same run.  Target of issue 3: one output to one input at 10,000 frequencies in under 0.1 s.
"""

from __future__ import annotations

import os
import platform
import statistics
import time

# One BLAS thread: on this shared 2-core machine multi-threaded BLAS under load is erratic (peers.md).
for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

import numpy as np  # noqa: E402
import scipy.linalg as sla  # noqa: E402

import locodrive as ld  # noqa: E402
from locodrive.analysis.frf import gear_force_frf  # noqa: E402
from locodrive.analysis.resonance import resonance_report  # noqa: E402
from locodrive.analysis.response import (  # noqa: E402
    air_gap_torque_vector,
    dynamic_stiffness,
    harmonic_response,
    pulsation_excitation,
    time_grid,
)
from locodrive.analysis.state_space import modal_state_space  # noqa: E402
from locodrive.drive.build import MESH  # noqa: E402


def timed(fn, repeat: int = 7) -> tuple[float, object]:
    """Median wall time [s] of ``repeat`` calls (after one warm-up) and the last result."""
    result = fn()
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        result = fn()
        times.append(time.perf_counter() - t0)
    return statistics.median(times), result


def main() -> None:
    print(
        f"python {platform.python_version()}, numpy {np.__version__}, cores {os.cpu_count()}, "
        f"load {os.getloadavg()[0]:.2f}, OMP_NUM_THREADS={os.environ.get('OMP_NUM_THREADS')}"
    )
    model = ld.builtin_model()
    t_build, drive = timed(lambda: ld.drive_system(model))
    t_modal, modal = timed(lambda: ld.modal_analysis(drive))

    def full_response():
        response = harmonic_response(drive, pulsation_excitation(drive))
        report = resonance_report(response, modal)
        times = time_grid(response.frequencies_hz)
        return response.time_course(response.gear_force(), times), report

    t_response, _ = timed(full_response)
    t_frf, frf = timed(lambda: gear_force_frf(drive), repeat=5)
    t_decomp, ss = timed(lambda: modal_state_space(drive.system))
    output = drive.system.deformation_vector(MESH)[0] * drive.mesh_stiffness
    force = air_gap_torque_vector(drive)
    omegas = 2 * np.pi * np.linspace(1.0, 3000.0, 10_000)
    t_10k, h = timed(lambda: ss.transfer(output, force, omegas))
    sample = omegas[::1000]

    def direct():
        return np.array([output @ sla.solve(dynamic_stiffness(drive.system, w), force) for w in sample])

    t_direct10, h_direct = timed(direct, repeat=3)
    err = np.max(np.abs(h[::1000] - h_direct) / np.abs(h_direct))
    print(f"build drive system             {t_build * 1e3:8.1f} ms")
    print(f"modal analysis (Tab. 3, all)   {t_modal * 1e3:8.1f} ms")
    print(f"full response (5 harmonics, resonance report, time course) {t_response * 1e3:8.1f} ms")
    print(
        f"frequency response 0-3000 Hz   {t_frf * 1e3:8.1f} ms, {frf.frequencies_hz.size} frequencies,"
        f" {frf.peak_frequencies_hz.size} peaks located"
    )
    print(f"modal decomposition (once per operating point) {t_decomp * 1e3:8.1f} ms")
    print(f"10,000 frequencies, 1 output x 1 input, from the decomposition {t_10k * 1e3:8.2f} ms")
    print(f"decomposition + 10,000 frequencies {1e3 * (t_decomp + t_10k):8.1f} ms (target < 100 ms)")
    per_direct = t_direct10 / sample.size
    print(
        f"direct solve per frequency     {per_direct * 1e3:8.3f} ms"
        f" -> 10,000 would take {per_direct * 1e4:.2f} s;"
        f" ratio direct/modal at 10k: {per_direct * 1e4 / (t_decomp + t_10k):.0f}x"
    )
    print(f"modal vs direct, max relative difference at 10 sample frequencies: {err:.2e}")


if __name__ == "__main__":
    main()
