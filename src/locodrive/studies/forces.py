"""Gear-mesh forces of the pulsation harmonics on all n conservative modes, from the basis modes' eigenpairs.

What it solves.  At a harmonic omega the modal amplitudes of the drive solve, over all n conservative
modes of :mod:`locodrive.studies.reduced` (mass-normalized, so M = I and K = Lambda),

    Z(omega) y = p,   Z = Lambda - omega^2 I + i omega C,   C = omega_0 G + B_0 + b B_w,

and the mesh force is ``(k_G + i omega c_G) m^T y eta`` (m: the mesh deformation row, p: the modal force
of a unit air-gap torque, eta the harmonic's torque amplitude; eq. 22 and 27 of the paper).  Nothing is
truncated: the forces are those of the full model, whatever the basis.

How.  The m basis modes r are the block of Z that the eigen-solution of the point has already
diagonalized: with the roots lambda_j of the basis' first-order problem, their right displacement vectors
x_j and left velocity vectors y_j normalized to one over the whole first-order vector,

    Z_rr(omega)^-1 = sum_j x_j y_j^T / (i omega - lambda_j)      (over all roots, conjugates included),

an O(m k) product instead of an LU per harmonic.  This inverse and the diagonal of the truncated block
``Z_tt`` make a block Gauss-Seidel preconditioner, applied to the residual of the complete system:

    e = p - Z y,   d_r = Z_rr^-1 e_r,   d_t = D_t^-1 (e_t - Z_tr d_r),   y <- y + d.

In this residual form the fixed point is the exact solution whatever the accuracy of the eigenpairs
(they set only the rate).  It contracts by the velocity coupling of the basis to the truncated modes and
among the truncated modes (gyroscopic, damping): on the 109E by about 1e-6 per step at 5 km/h and 1e-3
at 220 km/h, where the highest harmonic nears the first truncated modes, so the mesh force is converged
to round-off in three to five steps.  The points of a group step together until every harmonic's step
changes ``m^T y`` by less than :data:`STEP_TOLERANCE` relative; a point that has not converged after
:data:`MAX_STEPS` steps (a harmonic next to a lightly damped truncated mode, where the diagonal of Z_tt
is a poor inverse) is solved directly (``numpy.linalg.solve`` of Z, size n) and counted.

Free motions.  A free motion's position state is deflated from the first-order problem (its root is 0
and its left vector vanishes); in the forced response its position is its velocity over i omega, so its
rows of x_j are scaled by ``lambda_j / (i omega)``.  An undamped free motion (a defective root 0) has no
such expansion: its points have no resolvent (None) and are solved directly.

Cost per point with one BLAS thread: a few products of size m and n per step and harmonic, against
five 82 x 82 LU solves (1.1 ms) of the previous Schur-complement method, which coupled only the 82 modes
below three times the highest harmonic (2.3e-8 off the full model).

Used by :mod:`locodrive.studies.reduced` (:func:`~locodrive.studies.reduced.gear_forces`: the dense path and
the single-point ``gear_force``) and
:mod:`locodrive.studies.lowrank` (tracked lines); checked against the full model's direct solve by
:func:`locodrive.studies.check.reduction_error` and ``tests/studies/test_studies_forces.py``.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from ..component import Array
from ..errors import AnalysisError

Complex = NDArray[np.complex128]

#: A point has converged when no harmonic's step changes m^T y by more than this, relative (the change
#: estimates the error before the step; at most 1e-3 of it is left after).
STEP_TOLERANCE = 1e-11
#: Steps after the first before a point is solved directly.
MAX_STEPS = 12
#: Points iterated together: their (points x harmonics x n) arrays then stay in the cache.
BATCH = 16


@dataclass(frozen=True, slots=True)
class BasisResolvent:
    """The eigenpairs of the basis modes at one operating point, as an expansion of ``Z_rr(omega)^-1``.

    Attributes
    ----------
    roots : ndarray (k,) complex
        Roots of the basis' first-order problem [rad/s] (uncorrected: exact for ``Z_rr``), one of each
        complex pair (Im > 0) and every real root, zero roots (deflated free motions) left out.
    right : ndarray (m, k) complex
        Displacement parts x_j of the right vectors in modal coordinates (free-motion rows: position of
        the eigenvector, velocity / lambda_j).
    left : ndarray (m, k) complex
        Velocity parts y_j of the left vectors (``y_j^T`` times the first-order input), scaled so that the
        whole left vector times the whole right vector is 1.
    real : ndarray (k,) bool
        Real roots (their conjugate is themselves: no partner term).
    free : int
        Number of free motions (the first rows).
    """

    roots: Complex
    right: Complex
    left: Complex
    real: NDArray[np.bool_]
    free: int = 0

    def apply(self, omega: Array, v: Complex) -> Complex:
        """``Z_rr(omega_k)^-1 v[k]`` for each harmonic: omega (K,) [rad/s], v (K, m) -> (K, m)."""
        return _apply(
            self.roots[None],
            self.right[None],
            self.left[None],
            self.real[None],
            self.free,
            omega[None],
            v[None],
        )[0]


def _apply(roots, right, left, real, free: int, omega, v) -> Complex:
    """Batched ``Z_rr^-1 v``: roots (P, k), right/left (P, m, k), real (P, k), omega (P, K), v (P, K, m)."""
    return _apply_pairs(_pairs(roots, right, left, real), free, omega, v)


def _pairs(roots, right, left, real) -> tuple[Complex, Complex, Complex, Complex]:
    """Every root with its conjugate partner: (P, 2k) roots, (P, m, 2k) left, (P, 2k, m) right^T, weights.

    A real root's partner slot gets weight 0 (it is its own conjugate).
    """
    all_roots = np.concatenate([roots, roots.conj()], axis=1)
    all_left = np.concatenate([left, left.conj()], axis=2)
    all_right_t = np.concatenate([right, right.conj()], axis=2).transpose(0, 2, 1)
    weight = np.concatenate([np.ones(real.shape), np.where(real, 0.0, 1.0)], axis=1)
    return all_roots, all_left, np.ascontiguousarray(all_right_t), weight


def _apply_pairs(pairs, free: int, omega, v) -> Complex:
    """``Z_rr^-1 v`` from :func:`_pairs`: two batched products per application."""
    roots, left, right_t, weight = pairs
    iw = 1j * omega[:, :, None]  # (P, K, 1)
    a = (v @ left) * (weight[:, None, :] / (iw - roots[:, None, :]))  # (P, K, 2k)
    out = a @ right_t  # (P, K, m)
    if free:
        # free-motion rows: the forced position is velocity / (i omega), the eigenvector's velocity / lambda
        out[:, :, :free] = ((a * roots[:, None, :]) @ right_t[:, :, :free]) / iw
    return out


def mesh_forces(
    omega2: Array,
    parts: tuple[Array, Array],
    wheel_factor: Array,
    coefficients: Array,
    torque: Array,
    mesh: Array,
    resolvents: Sequence[BasisResolvent | None],
    omega: Array,
) -> tuple[Complex, int]:
    """``m^T Z(omega)^-1 p`` at many points and harmonics, by the block Gauss-Seidel iteration.

    Parameters
    ----------
    omega2 : ndarray (n,)
        Squared conservative angular frequencies [rad^2/s^2] (Lambda).
    parts : tuple of two ndarray (n, n)
        ``(G, B_0)`` in modal coordinates.
    wheel_factor : ndarray (n, q)
        ``L`` of the wheels' unit dampers ``B_w = L L^T`` (rank q <= 2).
    coefficients : ndarray (P, 3)
        ``(omega_0 [rad/s], 1, b [N m s/rad])`` at each point: ``C = omega_0 G + B_0 + b B_w``.
    torque, mesh : ndarray (n,)
        p and m.
    resolvents : sequence of BasisResolvent or None
        Per point; None solves that point directly.
    omega : ndarray (P, K)
        Angular frequencies of the harmonics [rad/s].

    Returns
    -------
    transfer : ndarray (P, K) complex
        ``m^T y`` [m per N m].
    direct : int
        Points solved directly (no resolvent, or not converged in :data:`MAX_STEPS`).

    Raises
    ------
    AnalysisError
        If a harmonic coincides with an undamped natural frequency (singular Z).
    """
    omega = np.atleast_2d(np.asarray(omega, dtype=float))
    out = np.empty(omega.shape, dtype=complex)
    iterative = [i for i, r in enumerate(resolvents) if r is not None]
    todo = [i for i, r in enumerate(resolvents) if r is None]
    if iterative:
        groups: dict[tuple, list[int]] = {}
        for i in iterative:
            r = resolvents[i]
            groups.setdefault((r.roots.size, r.free), []).append(i)  # type: ignore[union-attr]
        batches = [g[i : i + BATCH] for g in groups.values() for i in range(0, len(g), BATCH)]
        for idx in batches:
            done, transfer = _iterate(
                omega2,
                _Velocity(*parts, wheel_factor),
                coefficients[idx],
                torque,
                mesh,
                [resolvents[i] for i in idx],
                omega[idx],
            )
            out[idx] = transfer
            todo += [i for i, ok in zip(idx, done, strict=True) if not ok]
    for i in todo:
        dense = (*parts, wheel_factor @ wheel_factor.T)
        out[i] = _direct(omega2, dense, coefficients[i], torque, mesh, omega[i])
    return out, len(todo)


@dataclass(frozen=True, slots=True)
class _Velocity:
    """``C = omega_0 G + B_0 + b L L^T`` in modal coordinates (G, B_0 dense, the wheel dampers of rank q)."""

    gyroscopic: Array
    damping: Array
    wheel_factor: Array

    def diagonal(self, coefficients: Array, index: slice) -> Array:
        """``diag(C)[index]`` at each point (P, len)."""
        wheels = np.sum(self.wheel_factor[index] ** 2, axis=1)
        parts = np.stack([np.diag(self.gyroscopic)[index], np.diag(self.damping)[index], wheels])
        return coefficients @ parts

    def times(self, coefficients: Array, y: Complex, rows: slice, cols: slice) -> Complex:
        """``C[rows, cols] y`` for y (P, K, cols) complex: one real product for all points and harmonics."""
        p, k, n = y.shape
        flat = y.reshape(p * k, n)
        both = np.concatenate([flat.real, flat.imag])  # (2 P K, cols)
        dense = np.hstack([self.gyroscopic[rows, cols].T, self.damping[rows, cols].T])
        product = (both @ dense).reshape(2, p, k, 2, -1)
        wheels = ((both @ self.wheel_factor[cols]) @ self.wheel_factor[rows].T).reshape(2, p, k, -1)
        c = coefficients[:, None, :, None]  # (P, 1, 3, 1)
        total = product[:, :, :, 0] * c[:, :, 0] + product[:, :, :, 1] * c[:, :, 1] + wheels * c[:, :, 2]
        return total[0] + 1j * total[1]


def _iterate(omega2, velocity: _Velocity, coefficients, torque, mesh, resolvents, omega):
    """Block Gauss-Seidel steps on the residual of ``Z y = p`` for points whose resolvents have one shape.

    With the residual ``e = p - Z y``: ``d_r = Z_rr^-1 e_r``, ``d_t = D_t^-1 (e_t - Z_tr d_r)`` (D_t the
    diagonal of Z_tt), ``y += d``.  In this residual form the iteration's fixed point is the exact
    solution whatever the accuracy of the eigenpairs (they only set the rate).  All points and harmonics
    of the group at once, until every point has converged.  Returns which points converged and their
    ``m^T y`` (P, K).
    """
    free = resolvents[0].free
    basis = _pairs(
        np.stack([r.roots for r in resolvents]),
        np.stack([r.right for r in resolvents]),
        np.stack([r.left for r in resolvents]),
        np.stack([r.real for r in resolvents]),
    )
    n, m = omega2.size, basis[2].shape[2]
    r, t, every = slice(0, m), slice(m, None), slice(None)
    iw = 1j * omega[:, :, None]
    d_t = (
        omega2[None, None, t] - (omega * omega)[:, :, None] + iw * velocity.diagonal(coefficients, t)[:, None]
    )
    stiffness = omega2[None, None, :] - (omega * omega)[:, :, None]
    y = np.zeros((*omega.shape, n), dtype=complex)
    residual = np.broadcast_to(torque, y.shape)
    transfer = np.zeros(omega.shape, dtype=complex)
    done = np.zeros(omega.shape[0], dtype=bool)
    for step in range(MAX_STEPS + 1):
        if step:
            residual = torque - stiffness * y - iw * velocity.times(coefficients, y, every, every)
        d_r = _apply_pairs(basis, free, omega, residual[:, :, r])
        d_t_step = (residual[:, :, t] - iw * velocity.times(coefficients, d_r, t, r)) / d_t
        y[:, :, r] += d_r
        y[:, :, t] += d_t_step
        change = d_r @ mesh[r] + d_t_step @ mesh[t]
        transfer = transfer + change
        done = np.all(np.abs(change) <= STEP_TOLERANCE * np.abs(transfer), axis=1)
        if done.all():
            break
    return done, transfer


def _direct(omega2, parts, coefficients, torque, mesh, omega) -> Complex:
    """``m^T Z^-1 p`` for the harmonics of one point by LU solves of size n."""
    c = sum(ci * part for ci, part in zip(coefficients, parts, strict=True))
    out = np.empty(omega.size, dtype=complex)
    for k, w in enumerate(omega):
        z = np.diag(omega2 - w * w) + 1j * w * c
        try:
            out[k] = mesh @ np.linalg.solve(z, torque)
        except np.linalg.LinAlgError:
            raise AnalysisError(
                "a harmonic coincides with an undamped natural frequency (singular dynamic stiffness)"
            ) from None
    return out
