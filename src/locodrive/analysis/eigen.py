"""Eigen-solutions of the conservative model (17) and of the damped gyroscopic model (23).

- :func:`conservative_modes`: ``K phi = omega^2 M phi`` by ``scipy.linalg.eigh`` (symmetric-definite),
  mass-normalized shapes ``phi^T M phi = 1``.
- :func:`damped_modes`: ``(lambda^2 M + lambda (Omega G + B) + K) psi = 0`` in a balanced first-order
  form over the complete conservative modal basis, by ``scipy.linalg.eig``.  One eigenvalue of each
  complex-conjugate pair is kept (``Im lambda > 0``) together with every real (overdamped) root.

Used by :mod:`locodrive.analysis.modal`.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.linalg as sla
from numpy.typing import NDArray

from ..component import Array
from ..system import LinearSystem

#: Relative size of Im(lambda) below which a root counts as real (overdamped).
REAL_ROOT_TOLERANCE = 1e-9
#: Roots smaller than this times the largest root are the rigid-body root lambda = 0.
ZERO_ROOT_TOLERANCE = 1e-12


@dataclass(frozen=True, slots=True)
class ConservativeModes:
    """Natural frequencies [Hz] (ascending) and mass-normalized shapes (columns) of model (17)."""

    frequencies_hz: Array
    shapes: Array
    eigenvalues: Array


@dataclass(frozen=True, slots=True)
class DampedModes:
    """Eigenvalues lambda [rad/s] (Im >= 0) and displacement parts of the eigenvectors of model (23)."""

    eigenvalues: NDArray[np.complex128]
    shapes: NDArray[np.complex128]

    @property
    def is_real(self) -> NDArray[np.bool_]:
        """True for real (overdamped or rigid-body) roots."""
        lam = self.eigenvalues
        return np.abs(lam.imag) <= REAL_ROOT_TOLERANCE * np.maximum(np.abs(lam), 1.0)


def conservative_modes(system: LinearSystem) -> ConservativeModes:
    """Natural frequencies and mass-normalized mode shapes of ``M q'' + K q = 0``.

    Negative eigenvalues from round-off of rigid-body modes are reported as 0 Hz; a genuinely negative
    eigenvalue (an unstable static configuration) gives a negative frequency ``-sqrt(-w2) / 2 pi``.
    """
    k = 0.5 * (system.stiffness + system.stiffness.T)
    w2, phi = sla.eigh(k, system.mass)
    scale = np.max(np.abs(w2)) if w2.size else 1.0
    w2 = np.where(np.abs(w2) < 1e-12 * scale, 0.0, w2)
    f = np.sign(w2) * np.sqrt(np.abs(w2)) / (2.0 * np.pi)
    return ConservativeModes(frequencies_hz=f, shapes=phi, eigenvalues=w2)


def damped_modes(system: LinearSystem, basis: ConservativeModes | None = None) -> DampedModes:
    """Eigenvalues and shapes of ``M q'' + (Omega G + B) q' + K q = 0`` from a first-order form.

    The first-order form is written in the mass-normalized conservative modal coordinates
    ``q = Phi eta`` (complete basis, no truncation) with the balanced state ``x = (S eta, eta')``,
    ``S = diag(max(omega_i, 1 rad/s))``:

        x' = [[0, S], [-Lambda S^-1, -Phi^T (Omega G + B) Phi]] x

    Every entry is then of the order of the natural frequencies instead of their squares, which keeps the
    round-off in the real parts of lightly damped roots near ``1e-16 max|lambda|`` (the plain form
    ``A z = lambda E z`` in physical coordinates gives spurious real parts of 1e-8 relative on the 109E).
    ``scipy.linalg.eig`` solves it; no matrix inverse is formed (S is diagonal).

    Parameters
    ----------
    system : LinearSystem
        The damped gyroscopic model.
    basis : ConservativeModes, optional
        The conservative modes of the same M and K (computed when not given).
    """
    basis = conservative_modes(system) if basis is None else basis
    a, scale = balanced_first_order(system, basis)
    n = system.size
    lam, z = sla.eig(a)
    shapes_all = basis.shapes @ (z[:n] / scale[:, None])
    lam = snap_zero_roots(lam)
    tol = REAL_ROOT_TOLERANCE * np.maximum(np.abs(lam), 1.0)
    real = np.abs(lam.imag) <= tol
    keep = real | (lam.imag > 0)
    lam = np.where(real, lam.real + 0j, lam)[keep]
    shapes = shapes_all[:, keep]
    order = np.argsort(np.abs(lam))
    return DampedModes(eigenvalues=lam[order], shapes=shapes[:, order])


def balanced_first_order(system: LinearSystem, basis: ConservativeModes) -> tuple[Array, Array]:
    """The balanced first-order matrix over the conservative modal basis and its scaling S.

    State ``x = (S eta, eta')`` with ``q = Phi eta``; ``x' = A x + (0, Phi^T f)``.

    Returns
    -------
    a : ndarray (2n, 2n)
    scale : ndarray (n,)
        ``diag(S) = max(omega_i, 1 rad/s)``.
    """
    phi, w2 = basis.shapes, np.maximum(basis.eigenvalues, 0.0)
    scale = np.maximum(np.sqrt(w2), 1.0)
    n = system.size
    a = np.zeros((2 * n, 2 * n))
    a[:n, n:] = np.diag(scale)
    a[n:, :n] = -np.diag(w2 / scale)
    a[n:, n:] = -(phi.T @ system.velocity_matrix @ phi)
    return a, scale


def snap_zero_roots(lam: NDArray[np.complex128]) -> NDArray[np.complex128]:
    """Set roots below ``ZERO_ROOT_TOLERANCE * max|lambda|`` to exactly 0 (rigid-body roots)."""
    magnitude = np.abs(lam)
    return np.where(magnitude <= ZERO_ROOT_TOLERANCE * magnitude.max(initial=1.0), 0.0, lam)


def mass_mac(phi: Array, psi: NDArray[np.complex128], mass: Array) -> Array:
    """Mass-weighted modal assurance criterion between real shapes ``phi`` and complex shapes ``psi``.

    ``MAC_ij = |phi_i^T M psi_j|^2 / ((phi_i^T M phi_i)(psi_j^H M psi_j))`` (Allemang 2003, Sound & Vib.
    37(8):14, with the mass matrix as weighting so that translations and rotations are comparable).
    """
    cross = phi.T @ mass @ psi
    a = np.einsum("ij,ij->j", phi, mass @ phi)
    b = np.einsum("ij,ij->j", psi.conj(), mass @ psi).real
    return np.abs(cross) ** 2 / np.outer(a, b)
