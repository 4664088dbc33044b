"""Where a mode's energy sits: the automatic mode characteristic.

For a mass-normalized conservative mode ``phi`` with ``omega^2``:

- kinetic energy share of each coordinate ``phi_i (M phi)_i`` (sums to 1), grouped by subsystem and by
  motion (axial, lateral, longitudinal, vertical, torsion, roll, pitch, yaw; see :mod:`locodrive.dofs`);
- strain energy share of each component ``phi_c^T K_c phi_c / omega^2`` (sums to 1 for omega > 0),
  grouped by component group (rotor shaft, bearings, gear mesh, silent blocks, disc clutch ...).

:func:`characteristic_text` turns these into words with percentages, as the last column of the paper's
Tab. 3 ("torsion drive with large deformation of disc clutch").  Used by :mod:`locodrive.analysis.modal`.
"""

from __future__ import annotations

from collections import defaultdict
from dataclasses import dataclass

import numpy as np

from ..component import Array
from ..system import LinearSystem

#: Shares below this are left out of the words.
WORD_THRESHOLD = 0.05


@dataclass(frozen=True, slots=True)
class EnergyShares:
    """Kinetic and strain energy shares of one mode (fractions that sum to 1)."""

    kinetic_by_subsystem: dict[str, float]
    kinetic_by_motion: dict[str, dict[str, float]]
    strain_by_group: dict[str, float]
    strain_by_component: dict[str, float]


def _kinetic(system: LinearSystem, shapes: Array) -> Array:
    """Per-coordinate kinetic shares (n, modes)."""
    raw = shapes * (system.mass @ shapes)
    return raw / raw.sum(axis=0, keepdims=True)


def _strain(system: LinearSystem, shapes: Array) -> tuple[list[str], list[str], Array]:
    names, groups, rows = [], [], []
    for comp in system.components:
        if comp.stiffness is None:
            continue
        local = shapes[list(comp.dofs), :]
        rows.append(np.einsum("im,ij,jm->m", local, comp.stiffness, local))
        names.append(comp.name)
        groups.append(comp.group)
    energy = np.array(rows) if rows else np.zeros((0, shapes.shape[1]))
    total = energy.sum(axis=0, keepdims=True)
    shares = np.divide(
        energy, total, out=np.zeros_like(energy), where=total > 1e-12 * np.abs(energy).max(initial=1.0)
    )
    return names, groups, shares


def energy_shares(system: LinearSystem, shapes: Array) -> list[EnergyShares]:
    """Energy shares of each column of ``shapes`` (real mode shapes).

    Parameters
    ----------
    system : LinearSystem
        Gives M, the components and the coordinates' subsystems and motions.
    shapes : ndarray (n, modes)
        Mode shapes (any normalization).
    """
    kinetic = _kinetic(system, shapes)
    names, groups, strain = _strain(system, shapes)
    out = []
    for m in range(shapes.shape[1]):
        by_sub: dict[str, float] = defaultdict(float)
        by_motion: dict[str, dict[str, float]] = defaultdict(lambda: defaultdict(float))
        for dof in system.dofs:
            share = float(kinetic[dof.index, m])
            by_sub[dof.subsystem] += share
            by_motion[dof.subsystem][dof.direction] += share
        by_group: dict[str, float] = defaultdict(float)
        by_comp = {}
        for name, group, share in zip(names, groups, strain[:, m], strict=True):
            by_group[group] += float(share)
            by_comp[name] = float(share)
        out.append(
            EnergyShares(
                kinetic_by_subsystem=dict(by_sub),
                kinetic_by_motion={k: dict(v) for k, v in by_motion.items()},
                strain_by_group=dict(by_group),
                strain_by_component=by_comp,
            )
        )
    return out


def _ranked(shares: dict[str, float]) -> list[tuple[str, float]]:
    return sorted(((k, v) for k, v in shares.items() if v >= WORD_THRESHOLD), key=lambda kv: -kv[1])


def characteristic_text(shares: EnergyShares, rigid: bool = False) -> str:
    """Words with percentages: which subsystems and motions move, which couplings deform.

    Example: ``"kinetic: rotor 62 % (torsion 60 %), wheelset 30 % (torsion 30 %); strain: disc clutch 97 %"``.
    """
    parts = []
    for sub, share in _ranked(shares.kinetic_by_subsystem):
        motions = _ranked(shares.kinetic_by_motion[sub])
        detail = ", ".join(f"{m} {100 * s:.0f} %" for m, s in motions)
        parts.append(f"{sub.replace('_', ' ')} {100 * share:.0f} %" + (f" ({detail})" if detail else ""))
    kinetic = "kinetic: " + ", ".join(parts)
    if rigid:
        return f"rigid-body motion with no deformation; {kinetic}"
    strain = ", ".join(f"{g} {100 * s:.0f} %" for g, s in _ranked(shares.strain_by_group))
    return f"{kinetic}; strain: {strain or 'distributed'}"
