"""A linear(ized) mechanical system ready for analysis.

:class:`LinearSystem` holds ``M q'' + (Omega G + B) q' + K q = f`` for one operating point: the global
matrices, the spin speed Omega, the named coordinates and the components they were assembled from (so
that analyses can split energies by subsystem and coupling and recover coupling forces).  Built by
:func:`linear_system` from any list of components: the 109E drive (:mod:`locodrive.drive.system`) and the
validation cases alike.  Consumed by :mod:`locodrive.analysis`.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from .assembly import assemble
from .component import Array, Component
from .dofs import DofSet


@dataclass(frozen=True, slots=True)
class LinearSystem:
    """Matrices of ``M q'' + (Omega G + B) q' + K q = f`` and what they were built from.

    Attributes
    ----------
    mass, stiffness, damping, gyroscopic : ndarray (n, n)
        M, K (all stiffness), B (all damping), G (per unit spin speed).
    spin_speed : float
        Omega = omega_0, the rotor's spin speed [rad/s].
    dofs : DofSet
        Named coordinates.
    components : tuple of Component
        Elements and couplings the matrices were assembled from.
    """

    mass: Array
    stiffness: Array
    damping: Array
    gyroscopic: Array
    spin_speed: float
    dofs: DofSet
    components: tuple[Component, ...]

    @property
    def size(self) -> int:
        """Number of coordinates."""
        return self.mass.shape[0]

    @property
    def velocity_matrix(self) -> Array:
        """``Omega G + B``: everything that multiplies the velocities."""
        return self.spin_speed * self.gyroscopic + self.damping

    def component(self, name: str) -> Component:
        """The component with this name."""
        for c in self.components:
            if c.name == name:
                return c
        raise KeyError(name)

    def deformation_vector(self, name: str) -> Array:
        """Deformation rows of a coupling as global vectors, shape (m, n): ``d = D_global @ q``."""
        comp = self.component(name)
        if comp.deformation is None:
            raise KeyError(f"{name} has no deformation matrix")
        out = np.zeros((comp.deformation.shape[0], self.size))
        out[:, list(comp.dofs)] = comp.deformation
        return out


def linear_system(components: Sequence[Component], dofs: DofSet, spin_speed: float = 0.0) -> LinearSystem:
    """Assemble components into a :class:`LinearSystem`.

    Parameters
    ----------
    components : sequence of Component
        All elements and couplings.
    dofs : DofSet
        The coordinates the component indices refer to.
    spin_speed : float
        Omega [rad/s].
    """
    matrices = assemble(components, len(dofs))
    return LinearSystem(
        mass=matrices.mass,
        stiffness=matrices.stiffness,
        damping=matrices.damping,
        gyroscopic=matrices.gyroscopic,
        spin_speed=float(spin_speed),
        dofs=dofs,
        components=tuple(components),
    )
