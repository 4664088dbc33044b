"""Pairing target modes with model modes: by their description first, then by shape.

- :func:`description_scores`: how well each model mode fits a target's description: the share of the
  kinetic energy in the named subsystems and motions (either the coordinate's own direction word or
  its vehicle direction, see :class:`locodrive.dofs.Dof`), averaged with the share of strain energy in
  the named couplings when the target names them.
- :func:`score_matrix`: the same scores for many shapes and targets from the matrices alone (M, K and the
  stiffness of each component group), as the fast evaluations of the global search need them.
- :func:`assign` / :func:`pair_by_description`: optimal assignment of targets to modes on description
  and frequency.
- :func:`pair_by_shape`: optimal assignment on the mass-weighted MAC with the previously paired shapes,
  so that modes keep their partners while an updating iteration swaps their order.
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np

from ..analysis.eigen import ConservativeModes, mass_mac
from ..assignment import optimal_assignment
from ..component import Array
from ..dofs import Dof, DofSet
from ..system import LinearSystem
from .targets import TargetMode

#: Weight of the frequency distance |ln(f / f_target)| in the pairing costs.
FREQUENCY_WEIGHT = 0.5


def group_stiffness(system: LinearSystem, groups: tuple[str, ...]) -> dict[str, Array]:
    """Global stiffness matrix (n, n) of each named component group (strain-energy bookkeeping)."""
    out = {g: np.zeros((system.size, system.size)) for g in groups}
    for comp in system.components:
        if comp.stiffness is not None and comp.group in out:
            idx = np.asarray(comp.dofs)
            np.add.at(out[comp.group], (idx[:, None], idx[None, :]), comp.stiffness)
    return out


def _described(dof: Dof, target: TargetMode) -> bool:
    """Whether a coordinate belongs to the target's description.

    ``motions`` entries are motion words (``"yaw"``) for all named subsystems, or ``"subsystem:motion"``
    pairs (``"gear:pitch"``) that apply to one subsystem only.
    """
    if target.subsystems and dof.subsystem not in target.subsystems:
        return False
    if not target.motions:
        return True
    words = {dof.direction, dof.vehicle_direction}
    for motion in target.motions:
        sub, _, word = motion.rpartition(":")
        if (not sub or sub == dof.subsystem) and word in words:
            return True
    return False


def described_mask(dofs: DofSet, target: TargetMode) -> np.ndarray:
    """Boolean mask (n,) of the coordinates that belong to the target's description."""
    return np.array([_described(d, target) for d in dofs])


def score_matrix(
    mass: Array,
    stiffness: Array,
    groups: Mapping[str, Array],
    masks: Array,
    shapes: Array,
    targets: tuple[TargetMode, ...],
) -> Array:
    """Description scores (T, N): agreement (0..1) of each of N mode shapes with each target.

    The kinetic share of the target's coordinates (``masks`` (T, n), :func:`described_mask`), averaged
    with the strain share of its named couplings (``groups``: stiffness of each group) when it names any.
    """
    kinetic = shapes * (mass @ shapes)
    kinetic = kinetic / kinetic.sum(axis=0, keepdims=True)
    scores = masks @ kinetic
    total = np.einsum("im,im->m", shapes, stiffness @ shapes)
    positive = total > 1e-9 * np.abs(total).max(initial=0.0)
    for i, t in enumerate(targets):
        if t.strain:
            part = sum(np.einsum("im,im->m", shapes, groups[g] @ shapes) for g in t.strain)
            strain = np.divide(part, total, out=np.zeros_like(total), where=positive)
            scores[i] = 0.5 * scores[i] + 0.5 * strain
    return np.clip(scores, 0.0, 1.0)


def description_scores(system: LinearSystem, modes: ConservativeModes, target: TargetMode) -> Array:
    """Agreement (0..1) of every model mode with the target's description."""
    mask = described_mask(system.dofs, target)[None, :].astype(float)
    groups = group_stiffness(system, target.strain)
    return score_matrix(system.mass, system.stiffness, groups, mask, modes.shapes, (target,))[0]


def _log_distance(f_model: Array, f_target: float) -> Array:
    if f_target <= 0:
        return np.where(np.abs(f_model) < 1e-6, 0.0, 10.0)
    return np.abs(np.log(np.maximum(np.abs(f_model), 1e-9) / f_target))


def assign(scores: Array, frequencies_hz: Array, targets: tuple[TargetMode, ...]) -> np.ndarray:
    """Optimal assignment of targets to modes on ``(1 - score) + FREQUENCY_WEIGHT |ln f / f*|``."""
    cost = np.array(
        [
            (1.0 - scores[i]) + FREQUENCY_WEIGHT * _log_distance(frequencies_hz, t.frequency_hz)
            for i, t in enumerate(targets)
        ]
    )
    rows, cols = optimal_assignment(cost)
    paired = np.empty(len(targets), dtype=int)
    paired[rows] = cols
    return paired


def pair_by_description(
    system: LinearSystem, modes: ConservativeModes, targets: tuple[TargetMode, ...]
) -> tuple[np.ndarray, Array]:
    """Model mode index (0-based) for each target, and the description scores of the pairs."""
    masks = np.array([described_mask(system.dofs, t) for t in targets], dtype=float)
    groups = group_stiffness(system, tuple({g for t in targets for g in t.strain}))
    scores = score_matrix(system.mass, system.stiffness, groups, masks, modes.shapes, targets)
    paired = assign(scores, modes.frequencies_hz, targets)
    return paired, scores[np.arange(len(targets)), paired]


def pair_by_shape(
    system: LinearSystem, modes: ConservativeModes, previous: Array, targets: tuple[TargetMode, ...]
) -> tuple[np.ndarray, Array]:
    """Model mode index for each target by MAC with the previously paired shapes ``previous`` (n, T)."""
    mac = mass_mac(previous, modes.shapes.astype(complex), system.mass)
    f = modes.frequencies_hz
    cost = np.array(
        [
            (1.0 - mac[i]) + 0.1 * FREQUENCY_WEIGHT * _log_distance(f, t.frequency_hz)
            for i, t in enumerate(targets)
        ]
    )
    rows, cols = optimal_assignment(cost)
    paired = np.empty(len(targets), dtype=int)
    paired[rows] = cols
    return paired, mac[np.arange(len(targets)), paired]
