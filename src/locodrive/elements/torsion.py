"""Torsional elements: DOF order ``(phi_a, phi_b)``, angles about a common axis [rad].

- :func:`torsional_spring_stiffness`: a massless spring (clutches, given section stiffnesses),
  ``k [[1, -1], [-1, 1]]``.
- :func:`torsional_shaft_matrices`: a uniform shaft of torsional rigidity G J and polar inertia per
  length rho J with consistent mass ``rho J L / 6 [[2, 1], [1, 2]]`` (converges as O(h^2) in frequency
  to the continuum; Friswell et al. 2010, sec. 9.4).
"""

from __future__ import annotations

import numpy as np

from ..component import Array
from ..errors import ModelError


def torsional_spring_stiffness(stiffness: float) -> Array:
    """Stiffness matrix (2 x 2) of a torsional spring ``k`` [N m/rad] between two angles."""
    if not (stiffness >= 0.0 and np.isfinite(stiffness)):
        raise ModelError("stiffness", stiffness, "a torsional stiffness >= 0 N m/rad")
    return stiffness * np.array([[1.0, -1.0], [-1.0, 1.0]])


def torsional_shaft_matrices(
    length: float, torsional_rigidity: float, polar_inertia_per_length: float
) -> tuple[Array, Array]:
    """Consistent mass and stiffness (2 x 2) of a uniform torsional shaft element.

    Parameters
    ----------
    length : float
        L [m], > 0.
    torsional_rigidity : float
        G J [N m^2].
    polar_inertia_per_length : float
        rho J [kg m].
    """
    if not (0.0 < length < np.inf):
        raise ModelError("length", length, "a finite length > 0 m")
    if not (0.0 <= torsional_rigidity < np.inf):
        raise ModelError("torsional_rigidity", torsional_rigidity, "a finite G J >= 0 N m^2")
    if not (0.0 <= polar_inertia_per_length < np.inf):
        raise ModelError("polar_inertia_per_length", polar_inertia_per_length, "a finite rho J >= 0 kg m")
    m = polar_inertia_per_length * length / 6.0 * np.array([[2.0, 1.0], [1.0, 2.0]])
    return m, torsional_spring_stiffness(torsional_rigidity / length)
