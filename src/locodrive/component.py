"""The one currency of assembly: a :class:`Component`.

Every element (beam, disc, rigid body, torsional shaft) and every coupling (bearing, gear mesh, clutch,
silent block, adhesion, motor air gap) is a :class:`Component`: local matrices over a tuple of global
coordinate indices.  A coupling also carries its *deformation matrix* ``D`` (deformations ``d = D q_local``)
and the spring and dashpot matrices acting on ``d``, so that its stiffness is ``D^T k D`` (derived from the
deformation energy ``E = d^T k d / 2``) and its forces ``k d`` can be recovered from any motion.

Created by :mod:`locodrive.elements` and :mod:`locodrive.couplings`; consumed by
:func:`locodrive.assembly.assemble`, which knows nothing about what kind of component it adds.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

Array = NDArray[np.float64]


def _frozen(a: object | None, shape: tuple[int, ...] | None = None) -> Array | None:
    if a is None:
        return None
    arr = np.array(a, dtype=float)
    if shape is not None and arr.shape != shape:
        raise ValueError(f"matrix of shape {arr.shape}, expected {shape}")
    arr.flags.writeable = False
    return arr


@dataclass(frozen=True, slots=True)
class Component:
    """Local matrices of one element or coupling.

    Attributes
    ----------
    name : str
        Unique, readable name (``"bearing n3"``, ``"rotor element 4"``).
    group : str
        What it is, for energy bookkeeping (``"rotor shaft"``, ``"bearings"``, ``"gear mesh"`` ...).
    dofs : tuple of int
        Global 0-based coordinate indices of the local matrices' rows and columns.
    mass, stiffness, damping, gyroscopic : ndarray (n, n) or None
        Local matrices [SI].  ``gyroscopic`` is per unit spin speed (multiplied by omega_0).
    deformation : ndarray (m, n) or None
        Deformation matrix D of a coupling: its m deformations are ``D @ q[dofs]``.
    spring, dashpot : ndarray (m, m) or None
        Stiffness and damping acting on the deformations; the coupling's local stiffness and damping
        are ``D^T spring D`` and ``D^T dashpot D``.
    """

    name: str
    group: str
    dofs: tuple[int, ...]
    mass: Array | None = None
    stiffness: Array | None = None
    damping: Array | None = None
    gyroscopic: Array | None = None
    deformation: Array | None = None
    spring: Array | None = None
    dashpot: Array | None = None
    labels: tuple[str, ...] = field(default=())

    def __post_init__(self) -> None:
        n = len(self.dofs)
        for name in ("mass", "stiffness", "damping", "gyroscopic"):
            object.__setattr__(self, name, _frozen(getattr(self, name), (n, n)))
        if self.deformation is not None:
            d = _frozen(self.deformation)
            if d is None or d.ndim != 2 or d.shape[1] != n:
                raise ValueError(f"{self.name}: deformation matrix must have {n} columns")
            m = d.shape[0]
            object.__setattr__(self, "deformation", d)
            object.__setattr__(self, "spring", _frozen(self.spring, (m, m)))
            object.__setattr__(self, "dashpot", _frozen(self.dashpot, (m, m)))


def coupling(
    name: str,
    group: str,
    dofs: tuple[int, ...],
    deformation: Array,
    spring: Array | None = None,
    dashpot: Array | None = None,
    labels: tuple[str, ...] = (),
) -> Component:
    """A coupling from its deformation matrix and the springs/dashpots acting on the deformations.

    Parameters
    ----------
    name, group : str
        See :class:`Component`.
    dofs : tuple of int
        Global coordinate indices of the columns of ``deformation``.
    deformation : ndarray (m, n)
        Deformation matrix D.
    spring, dashpot : ndarray (m,) or (m, m), optional
        Diagonal (given as a vector) or full stiffness/damping on the deformations [SI].
    labels : tuple of str
        Names of the m deformations (``"xi"``, ``"eta"``, ``"zeta"``, ``"normal"`` ...).

    Returns
    -------
    Component
        With ``stiffness = D^T spring D`` and ``damping = D^T dashpot D``.
    """
    d = np.asarray(deformation, dtype=float)
    d = d.reshape(1, -1) if d.ndim == 1 else d

    def square(x: Array | None) -> Array | None:
        if x is None:
            return None
        x = np.asarray(x, dtype=float)
        return np.diag(x) if x.ndim == 1 else x

    k, c = square(spring), square(dashpot)
    return Component(
        name=name,
        group=group,
        dofs=tuple(int(i) for i in dofs),
        stiffness=None if k is None else d.T @ k @ d,
        damping=None if c is None else d.T @ c @ d,
        deformation=d,
        spring=k,
        dashpot=c,
        labels=labels,
    )
