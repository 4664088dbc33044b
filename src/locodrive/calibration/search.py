"""Global search for a calibration: differential evolution over ln p with character-aware pairing.

A local fit from the priors finds the nearest minimum, and with ten target frequencies and twenty or more
parameters that is rarely the one in which each target row has the character its description names
(the frequencies can be met with the modes in the wrong order).  :func:`global_search` therefore
minimizes, over the box of the bounds in ``x = ln(p / prior)``,

    J(x) = sum_i w_i^2 [ ln(f_j(i) / f_i*)^2 + c (1 - s_i j(i))^2 ]
           + regularization sum_k (x_k / sigma_k)^2  [+ sum_extra ln(f_top / f_j)^2]

where ``c`` is the target's ``character_weight``, ``s_ij`` the description score of model mode j for
target row i (kinetic-energy share in the named subsystems and motions, averaged with the strain-energy
share of the named couplings, as in :mod:`.pairing`) and ``j(i)`` the optimal assignment of rows to
modes on ``(1 - s) + FREQUENCY_WEIGHT |ln f / f*|``.  When the target's rows are the model's lowest modes
(``lowest = true``, as Tab. 3's "first 10 natural frequencies"), every unpaired mode below the highest
target frequency f_top adds ``ln(f_top / f_j)^2``.  Each evaluation is one exact re-assembly
(:mod:`.fast`) and one symmetric eigen-solution of the lowest modes.  The damped targets are left to the
local fit.  ``scipy.optimize.differential_evolution`` with a fixed seed makes the search reproducible.

Differential evolution in some thirty dimensions finds the region where every row has its character
long before it converges.  ``refine > 0`` therefore takes the best members of its final population that
lie apart (:func:`distinct_members`) and refines each by trust-region least squares on the residuals
``r`` with ``sum r^2 = J`` (:meth:`CharacterObjective.residuals`, forward-difference Jacobian of the fast
evaluations), stepping the character weight down to the target's ``local_character_weight``
(:func:`refine_weights`); the refined point of least objective at the last weight is the search's
result.  It starts the local trust-region fit of :mod:`.update` (analytic sensitivities).

Used by :func:`locodrive.calibration.update.calibrate` (``search="global"``) and ``locodrive calibrate``.
"""

from __future__ import annotations

import sys
from dataclasses import dataclass

import numpy as np

from ..component import Array
from ..errors import ModelError
from .fast import FastModel, lowest_modes
from .pairing import assign, described_mask, score_matrix
from .targets import CalibrationTarget

#: Number of lowest modes the rows are paired among.
SEARCH_MODES = 24
#: Distributions of the initial population (:func:`global_search`).
START_POPULATIONS = ("uniform", "prior")
#: Relative fall of the best objective below which a run of generations counts as a stall.
STALL_TOLERANCE = 1e-3


@dataclass(frozen=True, slots=True)
class SearchResult:
    """Best point of the global search (``x = ln(p / prior)``) and what it gives."""

    x: Array
    objective: float
    frequencies_hz: Array
    scores: Array
    paired: np.ndarray
    evaluations: int
    generations: int
    seed: int
    stalled: bool = False
    refined: int = 0
    refine_objective: float | None = None
    refine_evaluations: int = 0
    refine_objectives: tuple[float, ...] = ()


class CharacterObjective:
    """J(x) of the module docstring on a :class:`FastModel` (picklable for worker processes)."""

    def __init__(self, fast: FastModel, target: CalibrationTarget, modes: int = SEARCH_MODES) -> None:
        self.fast, self.target = fast, target
        self.count = min(modes, len(fast.dofs))
        self.prior = np.array([p.prior for p in target.parameters])
        self.sigma = np.array([p.sigma for p in target.parameters])
        self.masks = np.array([described_mask(fast.dofs, t) for t in target.modes], dtype=float)
        self.weights = np.array([t.weight for t in target.modes])
        self.f_target = np.array([t.frequency_hz for t in target.modes])

    def values(self, x: Array) -> Array:
        """Parameter values [SI] at ``x``, clipped to the bounds."""
        lower = np.array([p.lower for p in self.target.parameters])
        upper = np.array([p.upper for p in self.target.parameters])
        return np.clip(self.prior * np.exp(np.asarray(x)), lower, upper)

    def modes(self, x: Array) -> tuple[Array, Array, Array]:
        """Frequencies [Hz] (N,), shapes (n, N) of the lowest modes and the score matrix (T, N)."""
        m = self.fast.matrices(self.values(x))
        modes = lowest_modes(m.mass, m.stiffness, self.fast.free, self.count)
        f, phi = modes.frequencies_hz, modes.shapes
        scores = score_matrix(m.mass, m.stiffness, m.groups, self.masks, phi, self.target.modes)
        return f, phi, scores

    def _parts(self, x: Array, character_weight: float) -> tuple[Array, Array, Array, np.ndarray]:
        """Residual vector r (sum r^2 = J), the paired frequencies, scores and the pairing."""
        f, _, scores = self.modes(x)
        paired = assign(scores, f, self.target.modes)
        fp = f[paired]
        sp = scores[np.arange(len(paired)), paired]
        elastic = self.f_target > 0
        log_error = np.zeros_like(fp)
        log_error[elastic] = np.log(np.maximum(fp[elastic], 1e-9) / self.f_target[elastic])
        extra = np.zeros(self.count)
        if self.target.lowest:  # the rows are the lowest modes: no other mode may lie among them
            top = self.f_target.max()
            unpaired = np.setdiff1d(np.flatnonzero((f > 0) & (f < top)), paired)
            extra[unpaired] = np.log(top / f[unpaired])
        r = np.concatenate(
            [
                self.weights * log_error,
                self.weights * np.sqrt(character_weight) * (1.0 - sp),
                extra,
                np.sqrt(self.target.regularization) * np.asarray(x) / self.sigma,
            ]
        )
        return r, fp, sp, paired

    def residuals(self, x: Array, character_weight: float | None = None) -> Array:
        """Residuals r(x) with ``sum r^2 = J(x)`` at ``character_weight`` (default: the target's)."""
        weight = self.target.character_weight if character_weight is None else character_weight
        return self._parts(x, weight)[0]

    def terms(self, x: Array) -> tuple[float, Array, Array, np.ndarray]:
        """J(x), the paired frequencies, the paired scores and the pairing."""
        r, fp, sp, paired = self._parts(x, self.target.character_weight)
        return float(r @ r), fp, sp, paired

    def __call__(self, x: Array) -> float:
        return self.terms(x)[0]


_INSTALLED: CharacterObjective | None = None


_THREADS = None


def _install(objective: CharacterObjective) -> None:
    global _INSTALLED, _THREADS
    from threadpoolctl import threadpool_limits

    from ..workers import exit_with_parent

    exit_with_parent()
    _INSTALLED = objective
    # one BLAS thread per worker: the evaluations are small dense problems, and two workers with a
    # thread per core each made the search 3.6x slower on two cores (420 s instead of 115 s)
    _THREADS = threadpool_limits(limits=1)


def _evaluate_installed(x: Array) -> float:
    assert _INSTALLED is not None
    return _INSTALLED(x)


def _refine_installed(task: tuple[Array, tuple[float, ...], int]) -> tuple[Array, float, int]:
    assert _INSTALLED is not None
    return refine_point(_INSTALLED, *task)


class _InstalledObjective:
    """The installed objective of a worker process (sent once per worker, not once per task)."""

    def __init__(self, pool) -> None:
        self.pool = pool

    def map(self, func, iterable):
        return self.pool.map(_evaluate_installed, list(iterable))

    def refine(self, tasks):
        return self.pool.imap(_refine_installed, list(tasks), chunksize=1)

    def close(self) -> None:
        self.pool.close()

    def join(self) -> None:
        self.pool.join()


def _pool(objective: CharacterObjective, workers: int) -> _InstalledObjective | None:
    if workers <= 1:
        return None
    import multiprocessing

    context = multiprocessing.get_context("spawn" if sys.platform == "win32" else "fork")
    return _InstalledObjective(context.Pool(workers, initializer=_install, initargs=(objective,)))


def _population(u: Array, lo: Array, hi: Array, sigma: Array, kind: str) -> Array:
    """Points (size, P) in ``x = ln(p / prior)`` at the probabilities ``u`` (size, P) in (0, 1).

    ``"uniform"``: uniform over [lo, hi]; ``"prior"``: the normal N(0, sigma^2) truncated to [lo, hi]
    (inverse of its distribution function).
    """
    if kind == "uniform":
        return lo + (hi - lo) * u
    from scipy.special import ndtr, ndtri  # slow to import: only where used

    a, b = ndtr(lo / sigma), ndtr(hi / sigma)
    return np.clip(sigma * ndtri(a + (b - a) * u), lo, hi)


class _Progress:
    """Generation counter, stall test and tqdm bar on stderr (``callback`` of differential evolution).

    The search stops (the callback returns True) when the best objective has not fallen by more than
    ``STALL_TOLERANCE`` (relative) over the last ``stall`` generations.
    """

    def __init__(self, total: int, show: bool, stall: int = 0) -> None:
        self.generations = 0
        self.stall = stall
        self.best: list[float] = []
        self.stalled = False
        self.bar = None
        if show:
            from tqdm import tqdm

            self.bar = tqdm(total=total, desc="global search", unit="gen", file=sys.stderr, leave=False)

    def __call__(self, intermediate_result) -> bool:
        self.generations += 1
        self.best.append(float(intermediate_result.fun))
        if self.bar is not None:
            self.bar.set_postfix(J=f"{intermediate_result.fun:.3g}", refresh=False)
            self.bar.update(1)
        if self.stall and len(self.best) > self.stall:
            before = self.best[-self.stall - 1]
            self.stalled = before - self.best[-1] <= STALL_TOLERANCE * abs(before)
        return self.stalled

    def close(self) -> None:
        if self.bar is not None:
            self.bar.close()
            self.bar = None


#: Relative finite-difference step in ``x = ln(p / prior)`` of the refinement's Jacobian.
REFINE_STEP = 1e-4
#: Members of the final population closer than this (RMS of the coordinates scaled to the bounds' box)
#: to a better chosen member are not refined again.
DISTINCT = 0.05


def refine_weights(target: CalibrationTarget, steps: int = 3) -> tuple[float, ...]:
    """Character weights of the refinement: from the search's weight down to the local fit's.

    ``steps`` values geometrically spaced from ``character_weight`` (excluded) to
    ``local_character_weight`` (included); with a local weight of 0, one and two decades below the
    search's weight and then 0.
    """
    c, c_local = target.character_weight, target.local_character_weight
    if c <= 0:
        return (c_local,)
    if c_local > 0:
        return tuple(float(w) for w in np.geomspace(c, c_local, steps + 1)[1:])
    return (*(c * 10.0**-k for k in range(1, steps)), 0.0)


def refine_point(
    objective: CharacterObjective, x: Array, weights: tuple[float, ...], max_evaluations: int
) -> tuple[Array, float, int]:
    """Character-aware least squares from ``x``, one run per character weight in turn.

    Each run minimizes ``sum r^2`` of :meth:`CharacterObjective.residuals` at its weight (trust-region
    reflective inside the bounds, forward-difference Jacobian of the fast evaluations) from the end of
    the previous one.  Returns the end point, its ``sum r^2`` at the last weight and the number of
    evaluations.
    """
    from scipy.optimize import least_squares  # slow to import: only where used

    lo, hi = np.array([p.log_bounds for p in objective.target.parameters]).T
    margin = 1e-9 * (hi - lo)
    point = np.clip(np.asarray(x, dtype=float), lo + margin, hi - margin)
    evaluations = 0
    for weight in weights:
        fit = least_squares(
            objective.residuals,
            point,
            args=(weight,),
            bounds=(lo, hi),
            method="trf",
            diff_step=REFINE_STEP,
            x_scale=1.0,
            max_nfev=max_evaluations,
        )
        point = np.clip(fit.x, lo + margin, hi - margin)
        evaluations += int(fit.nfev) * (len(point) + 1)
    r = objective.residuals(point, weights[-1])
    return point, float(r @ r), evaluations


def distinct_members(population: Array, energies: Array, lo: Array, hi: Array, count: int) -> list[int]:
    """Indices of up to ``count`` best members of ``population`` (P, n), pairwise at least ``DISTINCT``
    apart (RMS of the coordinates scaled to the box [lo, hi])."""
    chosen: list[int] = []
    scaled = (np.asarray(population) - lo) / (hi - lo)
    for i in np.argsort(energies, kind="stable"):
        if len(chosen) == count:
            break
        if all(np.sqrt(np.mean((scaled[i] - scaled[j]) ** 2)) >= DISTINCT for j in chosen):
            chosen.append(int(i))
    return chosen


def global_search(
    objective: CharacterObjective,
    seed: int = 1,
    generations: int = 120,
    population: int = 10,
    workers: int = 1,
    progress: bool = False,
    start: Array | None = None,
    stall: int = 0,
    start_population: str = "uniform",
    refine: int = 0,
    refine_evaluations: int = 40,
) -> SearchResult:
    """Differential evolution of ``objective`` over the bounds in ``ln(p / prior)``.

    Parameters
    ----------
    objective : CharacterObjective
    seed : int
        Seed of the random initial population and of the mutations (reproducible results).
    generations : int
        Upper limit of generations (the time bound: evaluations <= (generations + 1) population P).
    population : int
        Population size per parameter (scipy's ``popsize``).
    workers : int
        Processes evaluating the population (1: in this process).
    progress : bool
        Show a progress bar on stderr.
    start : ndarray, optional
        A point placed into the initial population (for instance the priors, x = 0).
    stall : int
        Stop early when the best objective has fallen by no more than ``STALL_TOLERANCE`` (relative)
        over this many generations (0: run all ``generations``).
    start_population : {"uniform", "prior"}
        Distribution of the Latin hypercube initial population: uniform over the bounds (default), or
        the priors' (ln p normal about the prior with the parameter's sigma, truncated to the bounds:
        denser where the prior knowledge puts the values, and less diverse).
    refine : int
        Refine this many best distinct members of the final population (:func:`distinct_members`) by
        character-aware least squares (:func:`refine_point`, weights :func:`refine_weights`) and return
        the refined point of least objective at the last weight (0: the best member as it is).  The
        refinements are independent, so the worker processes share them with the same result.
    refine_evaluations : int
        Limit of each refinement run's iterations (each costs about P + 1 evaluations).
    """
    if start_population not in START_POPULATIONS:
        raise ModelError(
            "start_population", start_population, " or ".join(f"'{i}'" for i in START_POPULATIONS)
        )
    target = objective.target
    bounds = [p.log_bounds for p in target.parameters]
    size = population * len(bounds)
    rng = np.random.default_rng(seed)
    lo, hi = np.array(bounds).T
    # Latin hypercube initial population, with the start point as one member.
    strata = rng.permuted(np.tile(np.arange(size), (len(bounds), 1)), axis=1).T + rng.random(
        (size, len(bounds))
    )
    init = _population(strata / size, lo, hi, objective.sigma, start_population)
    if start is not None:
        init[0] = np.clip(start, lo, hi)
    bar = _Progress(generations, progress, stall)
    pool = _pool(objective, workers)
    from threadpoolctl import threadpool_limits

    threads = threadpool_limits(limits=1)  # this process evaluates too (workers=1, the start)
    try:
        from scipy.optimize import differential_evolution  # slow to import: only where used

        result = differential_evolution(
            objective,
            bounds,
            init=init,
            maxiter=generations,
            seed=seed,
            polish=False,
            tol=1e-8,
            atol=0.0,
            mutation=(0.5, 1.0),
            recombination=0.9,
            updating="deferred",  # the same generations whatever the number of workers
            workers=1 if pool is None else pool.map,
            callback=bar,
        )
        best, refined_value, refined_evaluations, chosen, ends = np.asarray(result.x), None, 0, [], []
        if refine > 0:
            bar.close()
            chosen = distinct_members(result.population, result.population_energies, lo, hi, refine)
            weights = refine_weights(target)
            tasks = [(result.population[i], weights, refine_evaluations) for i in chosen]
            runs = pool.refine(tasks) if pool is not None else (refine_point(objective, *t) for t in tasks)
            if progress:
                from tqdm import tqdm

                runs = tqdm(runs, total=len(tasks), desc="refinement", unit="start", file=sys.stderr)
            ends = list(runs)
            k = min(range(len(ends)), key=lambda k: ends[k][1])
            best, refined_value = ends[k][0], ends[k][1]
            refined_evaluations = sum(e[2] for e in ends)
    finally:
        threads.restore_original_limits()
        bar.close()
        if pool is not None:
            pool.close()
            pool.join()
    value, fp, sp, paired = objective.terms(best)
    return SearchResult(
        x=best,
        objective=value,
        frequencies_hz=fp,
        scores=sp,
        paired=paired,
        evaluations=int(result.nfev),
        generations=bar.generations,
        seed=seed,
        stalled=bar.stalled,
        refined=len(chosen),
        refine_objective=refined_value,
        refine_evaluations=refined_evaluations,
        refine_objectives=tuple(float(e[1]) for e in ends),
    )
