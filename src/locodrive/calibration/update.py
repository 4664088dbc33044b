"""Model updating: fit uncertain parameters to target modes, inside bounds, regularized toward priors.

Unknowns are ``x_j = ln(p_j / prior_j)`` (parameters spanning decades are fitted on a common footing).
Residuals, minimized by ``scipy.optimize.least_squares`` (trust-region reflective, which keeps every
iterate inside the bounds):

- frequency: ``w_i (f_i(p) - f_i*) / f_i*`` for each target with f* > 0 (a 0 Hz target is checked,
  not fitted: the rigid-body mode has no parameter);
- damped root (optional): ``w_i (lambda_i(p) / 2 pi - lambda_i*) / |lambda_i*|``, real and imaginary parts;
- character (when the target has a ``local_character_weight`` c > 0): ``w_i sqrt(c) (1 - s_i)`` with
  ``s_i`` the description score of the mode tracked for row i (Jacobian by forward differences);
- priors: ``sqrt(regularization) x_j / sigma_j``.

The Jacobian uses the analytic eigenvalue sensitivities of :mod:`.sensitivity`.  Modes are paired with
targets by description at the start and by shape (MAC with the previous iterate) afterwards, so that
modes may swap order while the fit converges.

After the fit: relative sensitivities ``d ln f / d ln p``, their singular values, and for each parameter
the share of its prior variance that the data remove (``1 - var_post / var_prior`` from the Gauss-Newton
posterior ``(J^T J + P)^-1``): "determined" (>= 0.5), "weakly determined" (>= 0.1) or "not determined".
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import scipy.linalg as sla

from ..analysis.eigen import ConservativeModes, conservative_modes, damped_modes, mass_mac
from ..analysis.energy import characteristic_text, energy_shares
from ..component import Array
from ..errors import ModelError
from ..system import LinearSystem
from .fast import fast_model, lowest_modes
from .pairing import assign, described_mask, description_scores, pair_by_shape, score_matrix
from .paths import get_value, with_value
from .search import CharacterObjective, SearchResult, global_search
from .sensitivity import (
    MatrixDerivative,
    damped_root_sensitivity,
    drive_from_data,
    frequency_sensitivities,
    matrix_derivative,
)
from .targets import CalibrationTarget

#: Lowest modes among which the local fit tracks its targets (by shape).
TRACKED_MODES = 40
#: A row whose paired mode has a description score below this is reported as a weak character match.
WEAK_MATCH = 0.5
#: Forward-difference step in ``x = ln(p / prior)`` of the character rows' Jacobian.
CHARACTER_STEP = 1e-4


@dataclass(frozen=True, slots=True)
class ModeFit:
    """Result for one target mode."""

    label: str
    target_hz: float
    initial_hz: float
    fitted_hz: float
    residual_percent: float
    model_mode: int
    description_score: float
    characteristic: str
    damped_target_hz: complex | None
    damped_fitted_hz: complex | None


@dataclass(frozen=True, slots=True)
class ParameterFit:
    """Result for one parameter (SI values)."""

    path: str
    prior: float
    lower: float
    upper: float
    fitted: float
    at_bound: bool
    information: float
    verdict: str


@dataclass(frozen=True, slots=True)
class CalibrationResult:
    """Everything a calibration reports; ``data`` is the updated model document."""

    target: CalibrationTarget
    modes: tuple[ModeFit, ...]
    parameters: tuple[ParameterFit, ...]
    sensitivity: Array
    singular_values: Array
    cost: float
    success: bool
    message: str
    evaluations: int
    data: dict = field(repr=False)
    search: SearchResult | None = None

    @property
    def weak_matches(self) -> tuple[ModeFit, ...]:
        """Target rows whose paired mode matches the description by less than ``WEAK_MATCH``."""
        return tuple(m for m in self.modes if m.description_score < WEAK_MATCH)

    @property
    def max_residual_percent(self) -> float:
        """Largest |residual| over the fitted (f > 0) targets [%]."""
        values = [abs(m.residual_percent) for m in self.modes if m.target_hz > 0]
        return max(values) if values else 0.0


class _Problem:
    """Exact fast evaluations, shape tracking and Jacobians of one calibration run (internal)."""

    def __init__(self, data: dict, target: CalibrationTarget) -> None:
        self.data, self.target = data, target
        groups = tuple(sorted({g for t in target.modes for g in t.strain}))
        paths = tuple(p.path for p in target.parameters)
        self.model_values = np.array([get_value(data, path) for path in paths])
        # The parts are taken at the priors, so that a fit does not depend on the values it starts from.
        at_priors = data
        for p in target.parameters:
            at_priors = with_value(at_priors, p.path, p.prior)
        self.fast = fast_model(at_priors, paths, groups, target.damping)
        self.prior = np.array([p.prior for p in target.parameters])
        self.lower = np.array([p.lower for p in target.parameters])
        self.upper = np.array([p.upper for p in target.parameters])
        self.masks = np.array([described_mask(self.fast.dofs, t) for t in target.modes], dtype=float)
        self.count = min(len(self.fast.dofs), max(TRACKED_MODES, 2 * len(target.modes)))
        self.x_cache: Array | None = None
        self.basis_cache: tuple[Array, ConservativeModes] | None = None
        self.shapes: Array | None = None
        self.evaluations = 0

    def values(self, x: Array) -> Array:
        return np.clip(self.prior * np.exp(np.asarray(x)), self.lower, self.upper)

    def document(self, x: Array) -> dict:
        return self.fast.document(self.values(x))

    def evaluate(self, x: Array) -> tuple[LinearSystem, ConservativeModes, np.ndarray]:
        if self.x_cache is not None and np.array_equal(x, self.x_cache):
            return self.cached
        matrices = self.fast.matrices(self.values(x))
        system = self.fast.system_of(matrices)
        modes = lowest_modes(matrices.mass, matrices.stiffness, self.fast.free, self.count)
        if self.shapes is None:
            scores = score_matrix(
                matrices.mass,
                matrices.stiffness,
                matrices.groups,
                self.masks,
                modes.shapes,
                self.target.modes,
            )
            paired = assign(scores, modes.frequencies_hz, self.target.modes)
        else:
            paired, _ = pair_by_shape(system, modes, self.shapes, self.target.modes)
        self.shapes = modes.shapes[:, paired]
        self.x_cache, self.cached = np.array(x), (system, modes, paired)
        self.evaluations += 1
        return self.cached

    @property
    def character_weight(self) -> float:
        return self.target.local_character_weight

    def _system(self, matrices) -> LinearSystem:
        return self.fast.system_of(matrices)

    def scores(self, x: Array, reference: Array | None = None) -> Array:
        """Description scores (T,) of the modes paired with the rows at x.

        ``reference`` (n, T): pair by shape with these shapes (the Jacobian's differences) instead of
        evaluating x (which pairs and tracks the shapes).
        """
        if reference is None:
            self.evaluate(x)
            reference = self.shapes
        matrices = self.fast.matrices(self.values(x))
        modes = lowest_modes(matrices.mass, matrices.stiffness, self.fast.free, self.count)
        paired, _ = pair_by_shape(self._system(matrices), modes, reference, self.target.modes)
        scores = score_matrix(
            matrices.mass, matrices.stiffness, matrices.groups, self.masks, modes.shapes, self.target.modes
        )
        return scores[np.arange(len(paired)), paired]

    def character_rows(self, x: Array) -> Array:
        """``w_i sqrt(c) (1 - s_i)`` of each row at x (c: the target's local character weight)."""
        if self.character_weight <= 0:
            return np.zeros(0)
        return self._character(self.scores(x))

    def _character(self, scores: Array) -> Array:
        w = np.array([t.weight for t in self.target.modes])
        return w * np.sqrt(self.character_weight) * (1.0 - scores)

    def character_jacobian(self, x: Array) -> Array:
        """Forward differences (T, P) of :meth:`character_rows`, the rows paired by shape at x."""
        if self.character_weight <= 0:
            return np.zeros((0, len(x)))
        base = self.character_rows(x)
        reference = self.shapes
        out = np.empty((len(base), len(x)))
        for k in range(len(x)):
            step = np.array(x, dtype=float)
            step[k] += CHARACTER_STEP
            out[:, k] = (self._character(self.scores(step, reference)) - base) / CHARACTER_STEP
        return out

    def basis(self, x: Array) -> ConservativeModes:
        """All conservative modes at x (the basis of the damped eigen-solution)."""
        if self.basis_cache is None or not np.array_equal(x, self.basis_cache[0]):
            system, _, _ = self.evaluate(x)
            full = lowest_modes(system.mass, system.stiffness, self.fast.free, system.size)
            self.basis_cache = (np.array(x), full)
        return self.basis_cache[1]

    def residuals(self, x: Array) -> Array:
        system, modes, paired = self.evaluate(x)
        out = []
        for t, j in zip(self.target.modes, paired, strict=True):
            if t.frequency_hz > 0:
                out.append(t.weight * (modes.frequencies_hz[j] - t.frequency_hz) / t.frequency_hz)
            if t.damped_hz is not None:
                lam = _damped_root(system, self.basis(x), modes.shapes[:, j]) / (2 * np.pi)
                d = t.weight * (lam - t.damped_hz) / max(abs(t.damped_hz), 1e-9)
                out += [d.real, d.imag]
        return np.concatenate([np.array(out), self.character_rows(x), self.prior_rows(x)])

    def prior_rows(self, x: Array) -> Array:
        sigma = np.array([p.sigma for p in self.target.parameters])
        return np.sqrt(self.target.regularization) * np.asarray(x) / sigma

    def derivatives(self, x: Array) -> list[MatrixDerivative]:
        """dM/dp, dK/dp, dC/dp: the exact parts of affine parameters, central differences otherwise."""
        values = self.values(x)
        out, doc = [], None
        for part, value in zip(self.fast.parts, values, strict=True):
            if part.rebuilt:
                doc = self.fast.document(values) if doc is None else doc
                out.append(matrix_derivative(doc, part.path, damped=True))
            else:
                out.append(
                    MatrixDerivative(part.path, float(value), part.mass, part.stiffness, part.velocity)
                )
        return out

    def jacobian(self, x: Array) -> Array:
        system, modes, paired = self.evaluate(x)
        derivatives = self.derivatives(x)
        values = np.array([d.value for d in derivatives])
        _, df = frequency_sensitivities(system, derivatives, modes)
        rows = []
        for t, j in zip(self.target.modes, paired, strict=True):
            if t.frequency_hz > 0:
                rows.append(t.weight * df[j] * values / t.frequency_hz)
            if t.damped_hz is not None:
                basis = self.basis(x)
                root = _damped_root(system, basis, modes.shapes[:, j])
                dl = damped_root_sensitivity(system, root, derivatives, basis)
                d = t.weight * dl * values / (2 * np.pi) / max(abs(t.damped_hz), 1e-9)
                rows += [d.real, d.imag]
        sigma = np.array([p.sigma for p in self.target.parameters])
        prior = np.diag(np.sqrt(self.target.regularization) / sigma)
        character = self.character_jacobian(x)
        self.evaluate(x)  # the differences leave the tracked shapes of x
        return np.vstack([np.array(rows).reshape(-1, len(values)), character, prior])


def _damped_root(system: LinearSystem, basis: ConservativeModes, shape: Array) -> complex:
    """The damped root (Im >= 0) whose shape best matches a conservative shape; ``basis``: all modes."""
    damped = damped_modes(system, basis)
    mac = mass_mac(shape[:, None], damped.shapes, system.mass)[0]
    return complex(damped.eigenvalues[int(np.argmax(mac))])


def _identifiability(jac: Array, target: CalibrationTarget, data_rows: int) -> Array:
    j_data = jac[:data_rows]
    sigma = np.array([p.sigma for p in target.parameters])
    if target.regularization > 0:
        prior_precision = np.diag(target.regularization / sigma**2)
        h = j_data.T @ j_data + prior_precision
        post = sla.cho_solve(sla.cho_factor(h), np.eye(len(sigma)))
        return 1.0 - np.diag(post) * target.regularization / sigma**2
    s = sla.svdvals(j_data)
    return np.full(len(sigma), 1.0 if s.size and s.min() > 1e-8 * s.max() else 0.0)


def _verdict(information: float) -> str:
    if information >= 0.5:
        return "determined"
    return "weakly determined" if information >= 0.1 else "not determined"


def calibrate(
    data: dict,
    target: CalibrationTarget,
    max_evaluations: int = 60,
    search: str = "local",
    start: str = "priors",
    seed: int = 1,
    generations: int = 120,
    population: int = 10,
    workers: int = 1,
    progress: bool = False,
    stall: int = 0,
    start_population: str = "uniform",
    refine: int = 0,
    refine_evaluations: int = 40,
) -> CalibrationResult:
    """Fit the target's parameters of the model document ``data`` (never modified).

    Parameters
    ----------
    data : dict
        Parsed model file (:func:`locodrive.modelfile.parse_toml`).
    target : CalibrationTarget
        Modes, parameters, priors and bounds.
    max_evaluations : int
        Limit of residual evaluations of the local least-squares solver.
    search : {"local", "global"}
        ``"global"`` first runs the seeded differential evolution of :mod:`.search` (character-aware
        pairing) and starts the local fit from its best point; ``"local"`` starts it at ``start``.
    start : {"priors", "model"}
        Start of the local fit (and a member of the global search's initial population): the target's
        priors (x = 0) or the model document's own values.
    seed, generations, population, workers, progress, stall, start_population, refine, refine_evaluations
        Of the global search (:func:`.search.global_search`).

    With a ``local_character_weight`` in the target, the local fit adds a residual
    ``w_i sqrt(c) (1 - s_i)`` per row (``s_i``: the description score of the mode tracked for row i;
    its Jacobian by forward differences of the fast evaluations), so that it keeps the characters the
    search found while it meets the frequencies and damped roots.
    """
    if search not in ("local", "global"):
        raise ModelError("search", search, "'local' or 'global'")
    if start not in ("priors", "model"):
        raise ModelError("start", start, "'priors' or 'model'")
    problem = _Problem(data, target)
    lower, upper = np.array([p.log_bounds for p in target.parameters]).T
    x_start = np.zeros(len(target.parameters))
    if start == "model":
        x_start = np.clip(np.log(problem.model_values / problem.prior), lower, upper)
    _, modes0, paired0 = problem.evaluate(x_start)
    initial = modes0.frequencies_hz[paired0]
    from scipy.optimize import least_squares  # slow to import: only where used

    found = None
    if search == "global":
        objective = CharacterObjective(problem.fast, target)
        found = global_search(
            objective,
            seed,
            generations,
            population,
            workers=workers,
            progress=progress,
            start=x_start,
            stall=stall,
            start_population=start_population,
            refine=refine,
            refine_evaluations=refine_evaluations,
        )
        problem.shapes = None  # pair the polish's start by description again
        x_start = found.x
    # least_squares needs a start strictly inside the bounds
    inside = np.clip(x_start, lower + 1e-9 * (upper - lower), upper - 1e-9 * (upper - lower))
    fit = least_squares(
        problem.residuals,
        inside,
        jac=problem.jacobian,
        bounds=(lower, upper),
        method="trf",
        x_scale=1.0,
        max_nfev=max_evaluations,
        xtol=1e-10,
        ftol=1e-12,
        gtol=1e-10,
    )
    doc = problem.document(fit.x)
    _, modes, paired = problem.evaluate(fit.x)
    jac = problem.jacobian(fit.x)
    data_rows = jac.shape[0] - len(target.parameters) - len(problem.character_rows(fit.x))
    information = _identifiability(jac, target, data_rows)
    drive = drive_from_data(doc, target.damping)
    conservative = drive.conservative()
    modes = conservative_modes(conservative)
    shares = energy_shares(conservative, modes.shapes[:, paired])
    mode_fits = []
    for i, (t, j) in enumerate(zip(target.modes, paired, strict=True)):
        f = float(modes.frequencies_hz[j])
        damped = None
        if t.damped_hz is not None:
            damped = _damped_root(drive.system, modes, modes.shapes[:, j]) / (2 * np.pi)
        score = float(description_scores(drive.system, modes, t)[j])
        mode_fits.append(
            ModeFit(
                label=t.label,
                target_hz=t.frequency_hz,
                initial_hz=float(initial[i]),
                fitted_hz=f,
                residual_percent=100 * (f - t.frequency_hz) / t.frequency_hz if t.frequency_hz > 0 else f,
                model_mode=int(j) + 1,
                description_score=score,
                characteristic=characteristic_text(shares[i], rigid=modes.eigenvalues[j] <= 0),
                damped_target_hz=t.damped_hz,
                damped_fitted_hz=damped,
            )
        )
    params = []
    for p, xj, info in zip(target.parameters, fit.x, information, strict=True):
        value = float(np.clip(p.prior * np.exp(xj), p.lower, p.upper))
        at_bound = bool(np.isclose(value, p.lower, rtol=1e-6) or np.isclose(value, p.upper, rtol=1e-6))
        params.append(
            ParameterFit(
                path=p.path,
                prior=p.prior,
                lower=p.lower,
                upper=p.upper,
                fitted=value,
                at_bound=at_bound,
                information=float(info),
                verdict=_verdict(float(info)),
            )
        )
    derivatives = problem.derivatives(fit.x)
    f_all, df = frequency_sensitivities(conservative, derivatives)
    values = np.array([d.value for d in derivatives])
    rel = np.array(
        [df[j] * values / f_all[j] for t, j in zip(target.modes, paired, strict=True) if t.frequency_hz > 0]
    )
    return CalibrationResult(
        target=target,
        modes=tuple(mode_fits),
        parameters=tuple(params),
        sensitivity=rel,
        singular_values=sla.svdvals(rel) if rel.size else np.array([]),
        cost=float(fit.cost),
        success=bool(fit.success),
        message=str(fit.message),
        evaluations=problem.evaluations,
        data=doc,
        search=found,
    )
