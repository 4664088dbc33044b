"""Simple couplings: translational springs at a point, torsional springs and dampers.

- :func:`point_spring`: springs along given directions between two points (silent blocks A, B, C of the
  stator on the bogie frame: ``K_S,BF`` of eq. 3; rotor bearings to the ground in validation cases).
- :func:`torsion_spring`: a torsional spring/damper between two angles (disc clutch ``K_DC``, gear clutch,
  shaft sections of the torsional chain).
- :func:`torsion_damper`: a torsional damper on a rotation (linearized adhesion ``b(s0, v)`` at the
  wheels, eq. 21; the motor characteristic ``b_E``, eq. 24).
"""

from __future__ import annotations

import numpy as np

from ..component import Array, Component, coupling
from ..errors import ModelError
from .kinematics import Motion


def _non_negative(name: str, values: Array) -> Array:
    values = np.atleast_1d(np.asarray(values, dtype=float))
    if not np.all(np.isfinite(values)) or np.any(values < 0.0):
        raise ModelError(name, values.tolist(), "finite values >= 0")
    return values


def point_spring(
    name: str,
    group: str,
    relative: Motion,
    directions: Array,
    stiffness: Array,
    damping: Array | None = None,
    labels: tuple[str, ...] = (),
) -> Component:
    """Springs (and dashpots) along ``directions`` on a relative motion.

    Parameters
    ----------
    relative : Motion
        Relative displacement of the two attachment points (side a minus side b), 3 rows.
    directions : ndarray (m, 3)
        Unit row vectors of the spring directions in the working frame.
    stiffness : array (m,)
        Spring rates [N/m] (or [N m/rad] on a relative rotation).
    damping : array (m,), optional
        Dashpot rates [N s/m].
    """
    k = _non_negative(f"{name}.stiffness", stiffness)
    c = None if damping is None else _non_negative(f"{name}.damping", damping)
    projected = relative.projected(directions)
    return coupling(name, group, projected.dofs, projected.matrix, k, c, labels)


def torsion_spring(
    name: str, group: str, dof_a: int, dof_b: int, stiffness: float, damping: float = 0.0
) -> Component:
    """A torsional spring ``k`` [N m/rad] and damper ``c`` [N m s/rad] on the twist ``phi_a - phi_b``."""
    k = _non_negative(f"{name}.stiffness", stiffness)
    c = _non_negative(f"{name}.damping", damping)
    dashpot = c if c[0] > 0 else None
    return coupling(name, group, (dof_a, dof_b), np.array([[1.0, -1.0]]), k, dashpot, ("twist",))


def torsion_damper(name: str, group: str, rotation: Motion, damping: float) -> Component:
    """A rotational damper ``c`` [N m s/rad] on a (relative) rotation given as a one-row :class:`Motion`.

    ``damping`` may be negative: the linearized adhesion beyond the adhesion maximum (NOTES erratum 4)
    and a rising motor characteristic feed energy into the drive.
    """
    if not np.isfinite(damping):
        raise ModelError(f"{name}.damping", damping, "a finite damping rate")
    return coupling(name, group, rotation.dofs, rotation.matrix, None, np.array([damping]), ("rate",))
