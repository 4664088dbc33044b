"""Running many study points: chunks, local processes or a Dask cluster, progress bar, resumable store.

What it does.  A study is a list of :class:`StudyPoint` (model parameter replacements plus operating
conditions).  :func:`run_points` cuts it into chunks whose size depends only on the number of points, never
on the executor, evaluates every chunk with :func:`evaluate_chunk` (reduced model of
:mod:`locodrive.studies.reduced`, one BLAS thread) and returns flat arrays, one row per point.  Chunks run

- in this process (``workers=1``),
- on the local cores in a :class:`concurrent.futures.ProcessPoolExecutor` (default), or
- on an existing Dask distributed cluster (``scheduler="tcp://host:8786"`` or a ``distributed.Client``).

The arithmetic of a chunk is the same wherever it runs, so the results are identical (bit for bit).
With ``Settings.method="lowrank"`` (the default) the points of a chunk that differ only in creepage are
evaluated as one tracked line (:mod:`locodrive.studies.lowrank`); callers keep lines whole in a chunk
(``line=`` of :func:`run_points`).  Each process builds a reduced model once per model variant and
reuses it for all its chunks (:func:`reduced_for`, a small per-process cache).

Resume.  With ``store=DIR`` every finished chunk is saved atomically as ``DIR/chunk-NNNNN.npz`` and
recorded with its checksum in ``DIR/manifest.json`` under a key that hashes the model, the points, the
settings, the chunk size and the locodrive version (:mod:`locodrive.studies.store`).  A rerun with the same
key loads the intact finished chunks instead of computing them (damaged ones are recomputed, with a note);
a different key clears the store.  While it runs, the study holds ``DIR.lock`` (:mod:`locodrive.export.lock`)
so that a second run on the same store is refused.  The caller removes the store after writing the final
result.

Used by :mod:`locodrive.studies.sweep`, :mod:`~locodrive.studies.stability` and
:mod:`~locodrive.studies.montecarlo`.
"""

from __future__ import annotations

import contextlib
import hashlib
import math
import multiprocessing
import os
import pickle
from collections.abc import Callable, Iterator, Sequence
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from threadpoolctl import threadpool_limits

from .. import __version__
from ..drive.excitation import Harmonics
from ..drive.model import DriveModel, OperatingPoint
from ..errors import ModelError
from ..export.lock import output_lock
from ..modelfile import text_hash
from ..workers import exit_with_parent
from .conditions import operating_model
from .lowrank import MIN_LINE, evaluate_line
from .paths import with_values
from .reduced import LIMIT_HZ, ReducedDrive, ReducedPoint, evaluate_points, reduced_drive
from .store import ChunkStore

#: Largest chunk [points]; chunks are about 1/32 of the study so the progress bar moves.  At the end a
#: process waits for the other's last chunk: 100 points (one line of the issue-12 map, about 0.4 s)
#: halved that wait against 200 (per-chunk time stamps, two runs each: 0.07-0.66 s against 0.84-1.23 s).
MAX_CHUNK = 100
#: Evaluation methods of :class:`Settings`.
METHODS = ("lowrank", "dense")
#: Reduced models built in this process, by model, parameter changes and settings (workers reuse them).
_REDUCED_CACHE: dict[tuple, tuple[DriveModel, ReducedDrive]] = {}
_REDUCED_CACHE_SIZE = 8


@dataclass(frozen=True, slots=True)
class StudyPoint:
    """One point of a study: model parameter replacements and operating conditions (SI).

    Attributes
    ----------
    changes : tuple of (str, float)
        ``(dotted path, value)`` replacements of model parameters (:mod:`locodrive.studies.paths`).
    creepage : float
        s0 [-].
    speed : float
        v [m/s].
    wheel_load : float
        N0 [N].
    rail : str
        ``"model"``, ``"dry"`` or ``"wet"``.
    wheel_radius : float or None
        r [m]; None keeps the model's.
    """

    changes: tuple[tuple[str, float], ...]
    creepage: float
    speed: float
    wheel_load: float
    rail: str = "model"
    wheel_radius: float | None = None

    @property
    def operating_point(self) -> OperatingPoint:
        """The (s0, v, N0) part."""
        return OperatingPoint(creepage=self.creepage, speed=self.speed, wheel_load=self.wheel_load)


@dataclass(frozen=True, slots=True)
class Settings:
    """Settings of the reduced model shared by all points of a study.

    Attributes
    ----------
    report : int
        Number of reported modes (fixed across model variants).
    limit_hz : float
        Report limit of damped frequencies [Hz].
    basis_hz : float or None
        Basis cutoff [Hz] (default 1.05 ``limit_hz``).
    method : {"lowrank", "dense"}
        ``"lowrank"``: lines of points that differ only in creepage are tracked from one
        eigen-decomposition per line (:mod:`locodrive.studies.lowrank`); ``"dense"``: one eigen-solution
        per point (the brute-force path).  Both give the same numbers to the error recorded.
    """

    report: int
    limit_hz: float = LIMIT_HZ
    basis_hz: float | None = None
    method: str = "lowrank"

    def __post_init__(self) -> None:
        if self.method not in METHODS:
            raise ModelError("method", self.method, "one of " + ", ".join(METHODS))


@dataclass(frozen=True, slots=True)
class ChunkTask:
    """A chunk of points to evaluate: what a worker receives."""

    model: DriveModel
    points: tuple[StudyPoint, ...]
    settings: Settings


def default_settings(
    model: DriveModel, limit_hz: float = LIMIT_HZ, basis_hz: float | None = None, method: str = "lowrank"
) -> Settings:
    """Settings with the number of reported modes taken from the nominal model.

    The nominal reduced model is built with one BLAS thread, as in the workers, and kept for the chunks
    that run in this process: the arithmetic is the same wherever a chunk runs.
    """
    with threadpool_limits(limits=1):
        reduced = reduced_drive(model, limit_hz=limit_hz, basis_hz=basis_hz)
    settings = Settings(report=reduced.report, limit_hz=limit_hz, basis_hz=basis_hz, method=method)
    _REDUCED_CACHE.setdefault(_cache_key(model, (), settings), (model, reduced))
    return settings


def reduced_for(model: DriveModel, changes: tuple, settings: Settings) -> tuple[DriveModel, ReducedDrive]:
    """The model variant with ``changes`` and its reduced model, built once per process.

    A worker process runs many chunks of one study; the reduced model (an ``eigh`` of the full model and
    the projections, about 0.1 s) is built for the first and reused for the rest.
    """
    key = _cache_key(model, changes, settings)
    if key not in _REDUCED_CACHE:
        variant = with_values(model, changes)
        with threadpool_limits(limits=1):
            built = reduced_drive(
                variant, limit_hz=settings.limit_hz, basis_hz=settings.basis_hz, report=settings.report
            )
        if len(_REDUCED_CACHE) >= _REDUCED_CACHE_SIZE:
            _REDUCED_CACHE.pop(next(iter(_REDUCED_CACHE)))
        _REDUCED_CACHE[key] = (variant, built)
    return _REDUCED_CACHE[key]


def _cache_key(model: DriveModel, changes: tuple, settings: Settings) -> tuple:
    digest = hashlib.sha256(pickle.dumps(model)).hexdigest()
    return (digest, changes, settings.limit_hz, settings.basis_hz, settings.report)


def _point_record(result: ReducedPoint) -> dict[str, Any]:
    state = result.state
    return {
        "eigenvalue": result.eigenvalues,
        "mac": result.mac,
        "f_conservative_hz": result.f_conservative_hz,
        "gear_force": result.gear_force,
        "max_real_part_hz": result.max_real_part_hz,
        "unstable_mode": result.unstable_mode,
        "real_part_tolerance_hz": result.real_part_tolerance_hz,
        "rotor_speed_rad_s": state.rotor_speed,
        "adhesion_coefficient": state.adhesion_coefficient,
        "adhesion_damping_n_m_s_per_rad": state.adhesion_damping,
        "nominal_torque_n_m": result.nominal_torque,
        **harmonic_columns(result.harmonics),
    }


def harmonic_columns(harmonics: Harmonics | None) -> dict[str, Any]:
    """Frequencies [Hz] of the harmonics at a point and the f_c, f_1 [Hz] they were evaluated at."""
    if harmonics is None:
        return {}
    nan = float("nan")
    return {
        "harmonic_hz": harmonics.frequencies_hz,
        "carrier_hz": nan if harmonics.carrier_hz is None else harmonics.carrier_hz,
        "supply_hz": nan if harmonics.supply_hz is None else harmonics.supply_hz,
    }


def _stack(records: list[dict[str, Any]]) -> dict[str, np.ndarray]:
    return {key: np.array([r[key] for r in records]) for key in records[0]}


def _variant_key(point: StudyPoint) -> tuple:
    """Points with the same key share the model variant and its conditions (dense path: one batch)."""
    return (point.changes, point.rail, point.wheel_radius)


def _line_key(point: StudyPoint) -> tuple:
    """Points with the same key differ only in creepage: one line of :mod:`locodrive.studies.lowrank`."""
    return (point.changes, point.rail, point.wheel_radius, point.wheel_load, point.speed)


def evaluate_chunk(task: ChunkTask) -> dict[str, np.ndarray]:
    """Evaluate the points of a chunk; one reduced basis per distinct set of model changes.

    With ``method="lowrank"`` the points of each line (same model, rail, radius, wheel load and speed) are
    tracked along the creepage from one eigen-decomposition
    (:func:`locodrive.studies.lowrank.evaluate_line`); lines shorter than
    :data:`locodrive.studies.lowrank.MIN_LINE` points and ``method="dense"`` use one eigen-solution per
    point.

    Parameters
    ----------
    task : ChunkTask

    Returns
    -------
    dict of str to ndarray
        One row per point: ``eigenvalue`` (report,) complex [rad/s], ``mac``, ``f_conservative_hz``,
        ``gear_force`` (K,) complex [N], ``max_real_part_hz``, ``unstable_mode``, ``real_part_tolerance_hz``,
        ``rotor_speed_rad_s``, ``adhesion_coefficient``, ``adhesion_damping_n_m_s_per_rad``,
        ``nominal_torque_n_m``, where the harmonics were: ``harmonic_hz`` (K,) [Hz], ``carrier_hz``,
        ``supply_hz`` (NaN for a fixed spectrum), and on the row of each tracked line's checkpoint (its
        largest creepage) ``lowrank_check_error`` (relative root difference to the dense solution there;
        NaN on other rows) and ``lowrank_fallbacks`` (points of the line solved densely; 0 on other rows).
    """
    s = task.settings
    lines: dict[tuple, list[int]] = {}
    for i, point in enumerate(task.points):
        lines.setdefault(_line_key(point) if s.method == "lowrank" else _variant_key(point), []).append(i)
    records: list[dict[str, Any] | None] = [None] * len(task.points)
    with threadpool_limits(limits=1):
        for indices in lines.values():
            first = task.points[indices[0]]
            variant, built = reduced_for(task.model, first.changes, s)
            conditions = operating_model(variant, first.rail, first.wheel_radius)
            operating = [task.points[i].operating_point for i in indices]
            check = np.full(len(indices), np.nan)
            fallbacks = np.zeros(len(indices), dtype=np.int32)
            if s.method == "lowrank" and len(indices) >= MIN_LINE:
                line = evaluate_line(built, conditions, operating)
                results = line.points
                checkpoint = int(np.argmax([p.creepage for p in operating]))
                check[checkpoint], fallbacks[checkpoint] = line.check_error, line.fallbacks
            else:
                results = tuple(evaluate_points(built, conditions, operating))
            for k, (i, result) in enumerate(zip(indices, results, strict=True)):
                records[i] = {
                    **_point_record(result),
                    "lowrank_check_error": check[k],
                    "lowrank_fallbacks": fallbacks[k],
                }
    return _stack(records)  # type: ignore[arg-type]


def chunk_size_for(count: int) -> int:
    """Chunk size for a study of ``count`` points: about 1/32 of it, at most :data:`MAX_CHUNK`."""
    return max(1, min(MAX_CHUNK, math.ceil(count / 32)))


def study_key(model: DriveModel, points: Sequence[StudyPoint], settings: Settings, chunk: int) -> str:
    """SHA-256 identifying a study's model, points, settings, chunking and locodrive version."""
    digest = hashlib.sha256()
    for part in (pickle.dumps(model), repr(tuple(points)), repr(settings), str(chunk), __version__):
        digest.update(part if isinstance(part, bytes) else part.encode("utf-8"))
    return digest.hexdigest()


def _local_results(
    tasks: dict[int, ChunkTask], workers: int | None, meanwhile: Callable[[], None] | None = None
) -> Iterator[tuple[int, dict[str, np.ndarray]]]:
    """Results of the chunks, computed by ``workers`` processes: this one and ``workers - 1`` spawned ones.

    This process is already warm (model read, nominal reduced model built), so it takes a share of the
    work instead of waiting: every chunk is submitted to the pool, and this process computes, from the
    back, each chunk that no worker has started yet (``Future.cancel`` succeeds exactly for those), then
    collects the workers' results.  ``meanwhile`` is called once, after this process's first chunk (the
    workers have started by then, a spawned process needs about 0.5 s).  Which process
    computes a chunk does not change its numbers (one BLAS thread everywhere).
    """
    count = workers or os.cpu_count() or 1
    if count == 1 or len(tasks) == 1:
        for index, task in tasks.items():
            yield index, evaluate_chunk(task)
        return
    context = multiprocessing.get_context("spawn")
    with ProcessPoolExecutor(max_workers=count - 1, mp_context=context, initializer=exit_with_parent) as pool:
        futures = {pool.submit(evaluate_chunk, task): index for index, task in tasks.items()}
        pending = meanwhile
        for future in reversed(list(futures)):
            if future.cancel():
                index = futures.pop(future)
                yield index, evaluate_chunk(tasks[index])
            if pending is not None:  # after the first chunk: the workers have started by now
                pending()
                pending = None
        if pending is not None:
            pending()
        for future in as_completed(futures):
            yield futures[future], future.result()


def _client(scheduler: Any):
    try:
        from distributed import Client
    except ImportError:  # pragma: no cover - depends on the installation
        raise ModelError(
            "--scheduler", scheduler, "dask distributed installed (pip install 'locodrive[cluster]')"
        ) from None
    if isinstance(scheduler, Client):
        return scheduler, False
    try:
        return Client(scheduler, timeout="10s"), True
    except (OSError, TimeoutError, ValueError) as exc:
        raise ModelError(
            "--scheduler", scheduler, f"the address of a running Dask scheduler ({exc})"
        ) from None


def _dask_results(tasks: dict[int, ChunkTask], scheduler: Any) -> Iterator[tuple[int, dict[str, np.ndarray]]]:
    from distributed import as_completed as dask_completed

    client, owned = _client(scheduler)
    try:
        futures = {client.submit(evaluate_chunk, task, pure=False): index for index, task in tasks.items()}
        for future in dask_completed(futures):
            yield futures[future], future.result()
    finally:
        if owned:
            client.close()


def run_points(
    model: DriveModel,
    points: Sequence[StudyPoint],
    settings: Settings,
    *,
    scheduler: Any = None,
    workers: int | None = None,
    store: str | Path | None = None,
    progress: bool = True,
    on_chunk: Callable[[int], None] | None = None,
    line: int = 1,
    meanwhile: Callable[[], None] | None = None,
) -> dict[str, np.ndarray]:
    """Evaluate all points, in parallel, resumably; one row per point in the order given.

    Parameters
    ----------
    model : DriveModel
        The nominal model (points carry their parameter replacements).
    points : sequence of StudyPoint
    settings : Settings
    scheduler : str or distributed.Client, optional
        Run on this Dask cluster instead of local processes.
    workers : int, optional
        Local processes that compute, this one included (default: all cores; 1 runs in this process
        alone).
    store : str or Path, optional
        Folder for finished chunks (resume); created as needed.
    progress : bool
        Show a progress bar on a terminal (stderr).
    on_chunk : callable, optional
        Called with the index of each chunk as it finishes (used by tests).
    line : int
        Points per line of creepage (consecutive points that differ only in s0): chunks hold whole lines
        so that the low-rank path can track them.
    meanwhile : callable, optional
        Called once while the local workers compute (e.g. to import what the caller needs next); not
        called on a Dask cluster or when this process computes alone.

    Returns
    -------
    dict of str to ndarray
        See :func:`evaluate_chunk`.

    Raises
    ------
    ModelError
        If there are no points or the scheduler cannot be reached.
    """
    if not points:
        raise ModelError("points", 0, "at least one study point")
    if workers is not None and workers < 1:
        raise ModelError("--workers", workers, "a number of worker processes >= 1")
    size = line * math.ceil(chunk_size_for(len(points)) / line)
    chunks = [tuple(points[i : i + size]) for i in range(0, len(points), size)]
    with contextlib.ExitStack() as stack:
        chunk_store = None
        if store is not None:
            stack.enter_context(output_lock(store, "resume store"))
            meta = {"model_sha256": text_hash(model.source_text), "points": len(points), "chunk_size": size}
            chunk_store = ChunkStore(store, study_key(model, points, settings, size), meta)
        return _run_chunks(
            chunks, model, settings, chunk_store, scheduler, workers, progress, on_chunk, meanwhile
        )


def _run_chunks(
    chunks: list[tuple[StudyPoint, ...]],
    model: DriveModel,
    settings: Settings,
    chunk_store: ChunkStore | None,
    scheduler: Any,
    workers: int | None,
    progress: bool,
    on_chunk: Callable[[int], None] | None,
    meanwhile: Callable[[], None] | None = None,
) -> dict[str, np.ndarray]:
    points = sum(len(c) for c in chunks)
    results: dict[int, dict[str, np.ndarray]] = {}
    if chunk_store is not None:
        for index, chunk in enumerate(chunks):
            loaded = chunk_store.load(index, len(chunk), set(results[min(results)]) if results else None)
            if loaded is not None:
                results[index] = loaded
    todo = {i: ChunkTask(model, c, settings) for i, c in enumerate(chunks) if i not in results}
    from tqdm import tqdm  # only when a study runs

    bar = tqdm(total=points, unit="pt", disable=None if progress else True, desc="locodrive")
    bar.update(sum(len(chunks[i]) for i in results))
    source = (
        _dask_results(todo, scheduler) if scheduler is not None else _local_results(todo, workers, meanwhile)
    )
    with bar:
        for index, arrays in source:
            if chunk_store is not None:
                chunk_store.save(index, arrays)
            results[index] = arrays
            bar.update(len(chunks[index]))
            if on_chunk is not None:
                on_chunk(index)
    return {key: np.concatenate([results[i][key] for i in range(len(chunks))]) for key in results[0]}
