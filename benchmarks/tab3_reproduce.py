"""Check: the built-in 109E model is exactly the output of the default Tab. 3 calibration.

Run by hand (or ``make check-tab3``):  .venv/bin/python benchmarks/tab3_reproduce.py [--workers N]

Runs ``locodrive calibrate tab3 --start priors -o FILE`` on the built-in model with the defaults (the
search starts from the recorded priors, so the result does not depend on the values the file holds),
prints the wall time and compares FILE byte for byte with the shipped ``skoda_109e.toml``.  Exit status
0 when they are identical, 1 otherwise (the first differing line is printed).  Takes 2-3 minutes on two
cores; docs/validation.md quotes its time.
"""

from __future__ import annotations

import argparse
import subprocess
import sys
import tempfile
import time
from importlib import resources
from pathlib import Path


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--workers", type=int, default=2, help="processes of the global search (default 2)")
    args = parser.parse_args()
    shipped = resources.files("locodrive.modelfile").joinpath("data", "skoda_109e.toml").read_text("utf-8")
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "calibrated-model.toml"
        command = [
            str(Path(sys.executable).with_name("locodrive")),
            "calibrate",
            "tab3",
            "--start",
            "priors",
            "-o",
            str(out),
            "--workers",
            str(args.workers),
            "--no-progress",
        ]
        start = time.perf_counter()
        subprocess.run(command, check=True, stdout=subprocess.DEVNULL)
        wall = time.perf_counter() - start
        written = out.read_text("utf-8")
    print(f"{' '.join(command[1:])}: {wall:.1f} s wall")
    if written == shipped:
        print("identical to the shipped skoda_109e.toml")
        return 0
    for number, (a, b) in enumerate(zip(written.splitlines(), shipped.splitlines(), strict=False), start=1):
        if a != b:
            print(f"differs from the shipped skoda_109e.toml at line {number}:")
            print(f"  written: {a}\n  shipped: {b}")
            break
    else:
        print("differs from the shipped skoda_109e.toml in its length")
    return 1


if __name__ == "__main__":
    sys.exit(main())
