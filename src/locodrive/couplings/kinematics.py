"""Small-motion kinematics of material points, as linear maps from generalized coordinates.

A :class:`Motion` is ``x = A q[dofs]``: the displacement (3 rows) or rotation (3 rows) of a material point,
or any projection of it, as a matrix over a tuple of global coordinate indices.  Motions add and subtract
(coordinates are merged), and :meth:`Motion.projected` projects them.  All vectors are expressed in one
*working frame* chosen by the caller; ``to_frame`` rotates a body's own frame into it (for the stator,
the paper's ``T_S,RM = diag(-1, 1, -1)``).

Rigid-body kinematics (paper eq. 6): a point at ``r`` from the body's reference point moves by
``u + phi x r = u + R^T phi`` with ``R`` the cross-product matrix of ``r``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..component import Array


def cross_matrix(r: Array) -> Array:
    """Cross-product matrix ``[r]x`` with ``[r]x a = r x a``."""
    x, y, z = np.asarray(r, dtype=float)
    return np.array([[0.0, -z, y], [z, 0.0, -x], [-y, x, 0.0]])


@dataclass(frozen=True, slots=True)
class Motion:
    """A linear map from coordinates to a motion: ``x = matrix @ q[dofs]``.

    Attributes
    ----------
    dofs : tuple of int
        Global coordinate indices (columns).
    matrix : ndarray (rows, len(dofs))
    """

    dofs: tuple[int, ...]
    matrix: Array

    def __post_init__(self) -> None:
        m = np.array(self.matrix, dtype=float, ndmin=2)
        if m.shape[1] != len(self.dofs):
            raise ValueError(f"motion matrix has {m.shape[1]} columns for {len(self.dofs)} coordinates")
        m.flags.writeable = False
        object.__setattr__(self, "matrix", m)

    def _merged(self, other: Motion, sign: float) -> Motion:
        dofs = tuple(dict.fromkeys(self.dofs + other.dofs))
        rows = max(self.matrix.shape[0], other.matrix.shape[0])
        out = np.zeros((rows, len(dofs)))
        where = {d: k for k, d in enumerate(dofs)}
        for motion, s in ((self, 1.0), (other, sign)):
            cols = [where[d] for d in motion.dofs]
            out[: motion.matrix.shape[0], cols] += s * motion.matrix
        return Motion(dofs, out)

    def __add__(self, other: Motion) -> Motion:
        return self._merged(other, 1.0)

    def __sub__(self, other: Motion) -> Motion:
        return self._merged(other, -1.0)

    def projected(self, directions: Array) -> Motion:
        """The motion projected on the rows of ``directions``: ``directions @ matrix``."""
        return Motion(self.dofs, np.asarray(directions, dtype=float) @ self.matrix)


def ground(rows: int = 3) -> Motion:
    """The motion of a point fixed in space (the bogie frame at rest)."""
    return Motion((), np.zeros((rows, 0)))


def node_point(
    dofs: tuple[int, ...], lever: Array = (0.0, 0.0, 0.0), to_frame: Array | None = None
) -> Motion:
    """Displacement of a point rigidly attached to a 6-DOF node at ``lever`` from it.

    ``u + theta x lever`` with the node's ``(u, v, w, phi, theta, psi)`` given by ``dofs``; ``lever`` in
    the node's frame [m]; ``to_frame`` rotates the result into the working frame (identity by default).
    """
    a = np.hstack([np.eye(3), -cross_matrix(lever)])
    t = np.eye(3) if to_frame is None else np.asarray(to_frame, dtype=float)
    return Motion(tuple(dofs), t @ a)


def node_rotation(dofs: tuple[int, ...], to_frame: Array | None = None) -> Motion:
    """Rotation vector ``(phi, theta, psi)`` of a 6-DOF node, rotated into the working frame."""
    t = np.eye(3) if to_frame is None else np.asarray(to_frame, dtype=float)
    return Motion(tuple(dofs), t @ np.hstack([np.zeros((3, 3)), np.eye(3)]))


def rigid_body_point(dofs: tuple[int, ...], position: Array, to_frame: Array | None = None) -> Motion:
    """Displacement of a point of a 6-DOF rigid body: ``T (u_20 + R^T phi_20)`` (paper eq. 6).

    Parameters
    ----------
    dofs : tuple of 6 int
        The body's ``(u, v, w, phi, theta, psi)`` at its reference point (the centre of gravity).
    position : array (3,)
        The point relative to the reference point, in the body frame [m].
    to_frame : ndarray (3, 3), optional
        Rotation from the body frame into the working frame (``T_S,RM`` for the stator).
    """
    return node_point(dofs, position, to_frame)


def rigid_body_rotation(dofs: tuple[int, ...], to_frame: Array | None = None) -> Motion:
    """Rotation vector of a 6-DOF rigid body, rotated into the working frame."""
    return node_rotation(dofs, to_frame)


def torsion_point(dof: int, axis: Array, lever: Array) -> Motion:
    """Displacement ``phi * (axis x lever)`` of a point at ``lever`` from a torsional axis.

    ``axis`` is the unit vector about which the angle ``phi`` is positive, ``lever`` the point relative
    to the axis, both in the working frame.
    """
    return Motion((int(dof),), np.cross(axis, lever).reshape(3, 1))


def torsion_rotation(dof: int, axis: Array) -> Motion:
    """Rotation vector ``phi * axis`` of a torsional coordinate."""
    return Motion((int(dof),), np.asarray(axis, dtype=float).reshape(3, 1))
