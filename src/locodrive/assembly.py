"""The generic assembler: components in, global matrices out.

:func:`assemble` adds every component's local matrices into dense global ``M, K, B, G`` at the component's
coordinate indices.  It never looks at what kind of component it adds.  Dense storage is deliberate: drive
models have O(100) coordinates, where dense LAPACK is fastest and simplest.

Used by :mod:`locodrive.drive.system` and by every validation case.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass

import numpy as np

from .component import Array, Component


@dataclass(frozen=True, slots=True)
class Matrices:
    """Global matrices of a linear model ``M q'' + (Omega G + B) q' + K q = f``.

    Attributes
    ----------
    mass, stiffness, damping, gyroscopic : ndarray (n, n)
        M [kg, kg m^2], K [N/m, N m/rad], B [N s/m ...], G (per unit spin speed).
    """

    mass: Array
    stiffness: Array
    damping: Array
    gyroscopic: Array

    @property
    def size(self) -> int:
        """Number of coordinates."""
        return self.mass.shape[0]


def assemble(components: Iterable[Component], size: int) -> Matrices:
    """Add the local matrices of all components into global dense matrices.

    Parameters
    ----------
    components : iterable of Component
        Elements and couplings; each contributes its non-``None`` matrices.
    size : int
        Number of global coordinates.

    Returns
    -------
    Matrices
        Read-only global matrices.
    """
    totals = {name: np.zeros((size, size)) for name in ("mass", "stiffness", "damping", "gyroscopic")}
    for comp in components:
        idx = np.asarray(comp.dofs, dtype=int)
        if idx.size and (idx.min() < 0 or idx.max() >= size):
            raise ValueError(f"{comp.name}: coordinate index outside 0..{size - 1}")
        for name, total in totals.items():
            local = getattr(comp, name)
            if local is not None:
                np.add.at(total, (idx[:, None], idx[None, :]), local)
    for total in totals.values():
        total.flags.writeable = False
    return Matrices(**totals)
