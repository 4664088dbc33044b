"""Rigid bodies: discs on a shaft node and free 6-DOF bodies.

- :func:`disc_matrices`: a rigid disc (packet of sheets, pinion, short-circuit ring) at a rotor node,
  DOF order ``(u, v, w, phi, theta, psi)`` of that node, spin about the node's x axis.  Mass
  ``diag(m, m, m, I_p, I_d, I_d)``; gyroscopic coupling of the tilts ``G[theta, psi] = I_p``,
  ``G[psi, theta] = -I_p`` per unit spin speed (Euler's equations of a symmetric top linearized about
  steady spin; Friswell et al. 2010, eq. 3.70).
- :func:`rigid_body_mass`: the stator with gearbox, paper eq. (2): ``diag(m E, I_S)`` about the centre
  of gravity, coordinates ``(u, v, w, phi, theta, psi)`` of point 20.
"""

from __future__ import annotations

import numpy as np

from ..component import Array
from ..errors import ModelError


def disc_matrices(mass: float, polar_inertia: float, diametral_inertia: float) -> tuple[Array, Array]:
    """Mass and gyroscopic matrix (6 x 6) of a rigid disc at a shaft node.

    Parameters
    ----------
    mass : float
        m [kg], >= 0.
    polar_inertia : float
        I_p about the spin axis [kg m^2], >= 0.
    diametral_inertia : float
        I_d about a diameter through the centre [kg m^2], >= 0.

    Returns
    -------
    mass_matrix, gyroscopic : ndarray (6, 6)
    """
    for name, value in (
        ("mass", mass),
        ("polar_inertia", polar_inertia),
        ("diametral_inertia", diametral_inertia),
    ):
        if not (value >= 0.0 and np.isfinite(value)):
            raise ModelError(name, value, "a finite value >= 0")
    m = np.diag([mass, mass, mass, polar_inertia, diametral_inertia, diametral_inertia])
    g = np.zeros((6, 6))
    g[4, 5], g[5, 4] = polar_inertia, -polar_inertia
    return m, g


def rigid_body_mass(mass: float, inertia: Array) -> Array:
    """Mass matrix (6 x 6) of a rigid body about its centre of gravity (paper eq. 2).

    Parameters
    ----------
    mass : float
        m [kg], > 0.
    inertia : ndarray (3, 3)
        Inertia tensor about the centre of gravity in the body frame [kg m^2], symmetric positive
        definite.
    """
    inertia = np.asarray(inertia, dtype=float)
    if not (mass > 0.0):
        raise ModelError("mass", mass, "a mass > 0 kg")
    if inertia.shape != (3, 3) or not np.allclose(inertia, inertia.T):
        raise ModelError("inertia", inertia.tolist(), "a symmetric 3 x 3 inertia tensor")
    if np.linalg.eigvalsh(inertia).min() <= 0.0:
        raise ModelError("inertia", inertia.tolist(), "a positive definite inertia tensor")
    m = np.zeros((6, 6))
    m[:3, :3] = mass * np.eye(3)
    m[3:, 3:] = inertia
    return m
