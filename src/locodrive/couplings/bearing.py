"""Rotor bearings inside the vibrating stator (paper eqs. 5-9, erratum 1).

The deformation of bearing i in its principal stiffness directions (xi axial, eta, zeta radial at angle
alpha_i to the rotor's y, z axes) is

    d_i = T_i [u_i - T_S,RM (u_20 + R_i^T phi_20)]                                     (eq. 6)

with ``T_i`` of eq. (7).  The energy ``d_i^T K_i d_i / 2`` with ``K_i = diag(k_xi, k_eta, k_zeta)`` gives
the stiffness of eq. (8) (with erratum 1, ``T_14,20^T K_14 T_14,20`` in the lower right block).  With no
housing the bearing ties the rotor node to the ground (validation cases).
"""

from __future__ import annotations

import numpy as np

from ..component import Array, Component
from .kinematics import Motion, ground, node_point
from .springs import point_spring


def bearing_directions(angle: float) -> Array:
    """``T_i`` of eq. (7): rows are the axial and the two principal radial directions [-]."""
    c, s = np.cos(angle), np.sin(angle)
    return np.array([[1.0, 0.0, 0.0], [0.0, c, s], [0.0, -s, c]])


def rotor_bearing(
    name: str,
    node_dofs: tuple[int, ...],
    stiffness: Array,
    angle: float = 0.0,
    housing: Motion | None = None,
    damping: Array | None = None,
) -> Component:
    """A rolling-element bearing between a rotor node and its housing.

    Parameters
    ----------
    name : str
        Name of the coupling.
    node_dofs : tuple of 6 int
        The rotor node's ``(u, v, w, phi, theta, psi)``.
    stiffness : array (3,)
        ``(k_xi, k_eta, k_zeta)``: axial and principal radial stiffnesses [N/m]; ``k_xi = 0`` for a
        radial-only (floating) bearing such as node 14.
    angle : float
        alpha_i, angle of the principal radial directions to the rotor's y, z axes [rad].
    housing : Motion, optional
        Displacement of the bearing centre fixed in the housing, in the rotor frame (for the stator:
        ``rigid_body_point(stator_dofs, R_i, T_S,RM)``); ``None`` for the ground.
    damping : array (3,), optional
        Dashpot rates in the same directions [N s/m].
    """
    relative = node_point(node_dofs) - (ground() if housing is None else housing)
    return point_spring(
        name, "bearings", relative, bearing_directions(angle), stiffness, damping, ("xi", "eta", "zeta")
    )
