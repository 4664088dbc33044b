"""No worker outlives a killed parent (locodrive/workers.py: exit_with_parent).

SIGKILL on the command leaves its pool no chance to shut down; before the initializer, the report's
studies process and the sweep's workers went on running (found in session 3: a report's worker was still
alive 12 s after its parent had been killed).  Each case starts the command as a subprocess, waits until
its worker processes exist, kills the command with SIGKILL and requires every worker to end within 10 s.
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

pytestmark = pytest.mark.skipif(not Path("/proc").is_dir(), reason="process table read from /proc")


def _children(pid: int) -> list[int]:
    """Processes whose parent is ``pid`` (from /proc)."""
    out = []
    for entry in Path("/proc").iterdir():
        if not entry.name.isdigit():
            continue
        try:
            fields = (entry / "stat").read_text().rsplit(")", 1)[1].split()
        except OSError:
            continue
        if int(fields[1]) == pid:
            out.append(int(entry.name))
    return out


def _alive(pid: int) -> bool:
    try:
        state = (Path("/proc") / str(pid) / "stat").read_text().rsplit(")", 1)[1].split()[0]
    except OSError:
        return False
    return state != "Z"


def _kill_when_workers_run(args: list[str], workers: int, tmp_path: Path) -> list[int] | None:
    """Start the command, SIGKILL it once ``workers`` workers run; None if it never started them."""
    code = "import sys; from locodrive.cli.main import main; sys.exit(main(sys.argv[1:]))"
    env = {**os.environ, "OMP_NUM_THREADS": "1"}
    proc = subprocess.Popen(
        [sys.executable, "-c", code, *args],
        cwd=tmp_path,
        env=env,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
    )
    deadline = time.monotonic() + 60.0
    spawned: list[int] = []
    while time.monotonic() < deadline and proc.poll() is None:
        # the workers, not multiprocessing's resource tracker (which ends by itself with its pipe)
        spawned = [c for c in _children(proc.pid) if b"spawn_main" in _cmdline(c)]
        if len(spawned) >= workers:
            break
        time.sleep(0.05)
    if proc.poll() is not None or len(spawned) < workers:
        proc.kill()
        proc.wait()
        return None
    time.sleep(1.0)  # the workers are computing now
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    return spawned


def _cmdline(pid: int) -> bytes:
    try:
        return (Path("/proc") / str(pid) / "cmdline").read_bytes()
    except OSError:
        return b""


def _all_end(pids: list[int], seconds: float = 10.0) -> list[int]:
    deadline = time.monotonic() + seconds
    while time.monotonic() < deadline:
        left = [p for p in pids if _alive(p)]
        if not left:
            return []
        time.sleep(0.1)
    return [p for p in pids if _alive(p)]


def test_sweep_workers_end_with_their_killed_parent(tmp_path):
    # three computing processes: this one and two spawned workers
    args = ["sweep", "--s0", "1e-4:0.02:40:log", "--speed", "5:220:40", "--workers", "3", "-o", "m.nc"]
    workers = _kill_when_workers_run(args, 2, tmp_path)
    assert workers is not None, "the sweep did not start its two workers"
    assert _all_end(workers) == []


def test_report_studies_process_ends_with_its_killed_parent(tmp_path):
    # the report uses its second process only when a core is idle: the check runs where it does
    from locodrive.report.background import idle_cores

    if os.cpu_count() is None or os.cpu_count() < 2 or idle_cores() < 1.0:
        pytest.skip("the report keeps its studies in one process on a busy or single-core machine")
    workers = _kill_when_workers_run(["report", "-o", "rep"], 1, tmp_path)
    if workers is None:  # the machine got busy meanwhile: the report decided for one process
        pytest.skip("the report ran in one process")
    assert _all_end(workers) == []
    assert not (tmp_path / "rep").exists()
