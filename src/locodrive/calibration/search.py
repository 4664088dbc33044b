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
local fit.  ``scipy.optimize.differential_evolution`` with a fixed seed makes the search reproducible;
its result starts the local trust-region fit of :mod:`.update` (analytic sensitivities).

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

    def terms(self, x: Array) -> tuple[float, Array, Array, np.ndarray]:
        """J(x), the paired frequencies, the paired scores and the pairing."""
        f, _, scores = self.modes(x)
        paired = assign(scores, f, self.target.modes)
        fp = f[paired]
        sp = scores[np.arange(len(paired)), paired]
        elastic = self.f_target > 0
        log_error = np.zeros_like(fp)
        log_error[elastic] = np.log(np.maximum(fp[elastic], 1e-9) / self.f_target[elastic])
        value = np.sum(self.weights**2 * (log_error**2 + self.target.character_weight * (1.0 - sp) ** 2))
        if self.target.lowest:  # the rows are the lowest modes: no other mode may lie among them
            top = self.f_target.max()
            extra = np.setdiff1d(np.flatnonzero((f > 0) & (f < top)), paired)
            value += np.sum(np.log(top / f[extra]) ** 2)
        value += self.target.regularization * np.sum((np.asarray(x) / self.sigma) ** 2)
        return float(value), fp, sp, paired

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


class _InstalledObjective:
    """The installed objective of a worker process (sent once per worker, not once per task)."""

    def __init__(self, pool) -> None:
        self.pool = pool

    def map(self, func, iterable):
        return self.pool.map(_evaluate_installed, list(iterable))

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
    finally:
        threads.restore_original_limits()
        bar.close()
        if pool is not None:
            pool.close()
            pool.join()
    value, fp, sp, paired = objective.terms(result.x)
    return SearchResult(
        x=np.asarray(result.x),
        objective=value,
        frequencies_hz=fp,
        scores=sp,
        paired=paired,
        evaluations=int(result.nfev),
        generations=bar.generations,
        seed=seed,
        stalled=bar.stalled,
    )
