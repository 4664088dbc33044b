"""Benchmark: this checkout against an earlier revision, in the same run (the machine's speed drifts).

Run by hand (never a timed unit test):
    .venv/bin/python benchmarks/bench_versions.py [--rev 3b6e459] [--repeat 4] [--map]

The earlier revision is checked out into a temporary git worktree and imported through ``PYTHONPATH``
(same interpreter and packages).  Printed, alternating the two versions ``--repeat`` times:

- the cost per point of the low-rank path in one process (three lines of 100 creepages at 5, 110 and
  220 km/h, one BLAS thread; each version on its own built-in model);
- with ``--map``, the wall time of the map of issue 12 (``locodrive sweep --s0 1e-4:0.02:100:log
  --speed 5:220:100 --workers 2``), both versions on this checkout's model file.

The figures of one run are comparable with each other, not with another day's: the shared host's speed
changed by a factor 1.5 within one session (docs/studies.md).
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
MODEL = ROOT / "src" / "locodrive" / "modelfile" / "data" / "skoda_109e.toml"

PER_POINT = """
import os, time
for var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS"):
    os.environ[var] = "1"
import numpy as np
import locodrive as ld
from locodrive.studies.lowrank import evaluate_line
from locodrive.studies.reduced import reduced_drive
model = ld.builtin_model()
reduced = reduced_drive(model)
lines = [[ld.OperatingPoint(creepage=s, speed=v / 3.6, wheel_load=1e5) for s in np.geomspace(1e-4, 0.02, 100)]
         for v in (5.0, 110.0, 220.0)]
evaluate_line(reduced, model, lines[0])
t0 = time.perf_counter()
for points in lines:
    evaluate_line(reduced, model, points)
print((time.perf_counter() - t0) / 300 * 1e3)
"""

MAP = [
    "sweep", "--model", str(MODEL), "--s0", "1e-4:0.02:100:log", "--speed", "5:220:100", "--workers", "2",
    "--no-progress",
]  # fmt: skip


def _env(src: Path) -> dict[str, str]:
    return {**os.environ, "PYTHONPATH": str(src), "OMP_NUM_THREADS": "1"}


def _per_point(src: Path) -> float:
    out = subprocess.run([sys.executable, "-c", PER_POINT], env=_env(src), capture_output=True, text=True)
    out.check_returncode()
    return float(out.stdout.strip().splitlines()[-1])


def _map(src: Path, folder: Path) -> float:
    code = "import sys; from locodrive.cli.main import main; sys.exit(main(sys.argv[1:]))"
    t0 = time.perf_counter()
    subprocess.run(
        [sys.executable, "-c", code, *MAP, "-o", str(folder / "map.nc")],
        env=_env(src),
        check=True,
        capture_output=True,
    )
    return time.perf_counter() - t0


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rev", default="3b6e459", help="earlier revision (default: the start of session 4)")
    parser.add_argument("--repeat", type=int, default=4, help="alternating runs of each version (default 4)")
    parser.add_argument("--map", action="store_true", help="also time the 100 x 100 map of issue 12")
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        old = Path(tmp) / "old"
        subprocess.run(["git", "-C", str(ROOT), "worktree", "add", "--detach", str(old), args.rev],
                       check=True, capture_output=True)  # fmt: skip
        try:
            versions = {"this checkout": ROOT / "src", args.rev: old / "src"}
            points: dict[str, list[float]] = {name: [] for name in versions}
            maps: dict[str, list[float]] = {name: [] for name in versions}
            for _ in range(args.repeat):
                for name, src in versions.items():
                    points[name].append(_per_point(src))
                    if args.map:
                        maps[name].append(_map(src, Path(tmp)))
        finally:
            subprocess.run(["git", "-C", str(ROOT), "worktree", "remove", "--force", str(old)], check=False)
    print(f"load average {os.getloadavg()[0]:.2f} after the runs; {args.repeat} alternating runs each")
    new, previous = list(points)
    for name in points:
        text = ", ".join(f"{v:.2f}" for v in points[name])
        print(f"  per point [ms], {name:>14s}: {text}")
        if args.map:
            print(f"  map [s],       {name:>14s}: " + ", ".join(f"{v:.1f}" for v in maps[name]))
    print(f"best of each: per point {min(points[previous]) / min(points[new]):.2f}x faster", end="")
    if args.map:
        print(f", map {min(maps[previous]) / min(maps[new]):.2f}x faster", end="")
    print()


if __name__ == "__main__":
    main()
