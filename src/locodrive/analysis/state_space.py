"""Complete modal decomposition of the damped gyroscopic model for fast, exact harmonic responses.

The balanced first-order matrix ``A`` (:func:`~locodrive.analysis.eigen.balanced_first_order`) is
diagonalized with left and right eigenvectors, ``A v_r = lambda_r v_r``, ``w_r^H A = lambda_r w_r^H``.
For a force ``f e^{i omega t}`` the steady amplitude is the modal superposition (all 2n roots, nothing
truncated)

    q(omega) = sum_r  u_r  (w_r^H b(f)) / ((w_r^H v_r) (i omega - lambda_r)),   b(f) = (0, Phi^T f)

with ``u_r`` the displacement part of ``v_r``.  One output row and one input column cost O(2n) per
frequency, which makes dense frequency responses cheap (issue 3 performance target), and every term
is the contribution of one root, which the resonance report needs.  Defective (non-diagonalizable)
systems, such as an undamped rigid-body mode, are detected and refused.

Used by :mod:`locodrive.analysis.response` and :mod:`locodrive.analysis.frf`.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.linalg as sla
from numpy.typing import NDArray

from ..component import Array
from ..errors import AnalysisError
from ..system import LinearSystem
from .eigen import ConservativeModes, balanced_first_order, conservative_modes, snap_zero_roots

Complex = NDArray[np.complex128]

#: |w^H v| below this (vectors normalized) means a defective eigenvalue.
_DEFECTIVE = 1e-9


@dataclass(frozen=True, slots=True)
class ModalStateSpace:
    """All 2n roots with their displacement shapes and input projections.

    Attributes
    ----------
    eigenvalues : ndarray (2n,) complex
        lambda_r [rad/s].
    shapes : ndarray (n, 2n) complex
        Displacement parts u_r of the right eigenvectors (physical coordinates).
    participation : ndarray (2n, n) complex
        Row r maps a physical force vector f to ``(w_r^H b(f)) / (w_r^H v_r)``.
    """

    eigenvalues: Complex
    shapes: Complex
    participation: Complex

    def response(self, force: Array | Complex, omega: float) -> Complex:
        """Steady displacement amplitude for force amplitude ``force`` at ``omega`` [rad/s]."""
        return self.shapes @ (self.participation @ force / (1j * omega - self.eigenvalues))

    def contributions(self, output: Array, force: Array | Complex, omega: float) -> Complex:
        """Contribution of every root to the scalar output ``output @ q`` at ``omega`` (sums to it)."""
        return (output @ self.shapes) * (self.participation @ force) / (1j * omega - self.eigenvalues)

    def transfer(self, output: Array, force: Array | Complex, omegas: Array) -> Complex:
        """``output @ q(omega)`` per unit ``force`` at all ``omegas`` [rad/s]: O(2n) per frequency."""
        residues = (output @ self.shapes) * (self.participation @ force)
        return (residues[None, :] / (1j * np.asarray(omegas)[:, None] - self.eigenvalues[None, :])).sum(
            axis=1
        )


def modal_state_space(system: LinearSystem, basis: ConservativeModes | None = None) -> ModalStateSpace:
    """Diagonalize the first-order form of ``system``.

    Raises
    ------
    AnalysisError
        If the system is defective (for example an undamped rigid-body mode, a double root at 0), where
        modal superposition does not exist; use the direct solution instead.
    """
    basis = conservative_modes(system) if basis is None else basis
    a, scale = balanced_first_order(system, basis)
    n = system.size
    lam, w, v = sla.eig(a, left=True, right=True)
    norm = np.einsum("ir,ir->r", w.conj(), v)
    if np.min(np.abs(norm)) < _DEFECTIVE:
        raise AnalysisError(
            "the damped model is defective (repeated roots without independent shapes, e.g. an undamped "
            "rigid-body mode): modal superposition does not apply; use the direct solution"
        )
    shapes = basis.shapes @ (v[:n] / scale[:, None])
    participation = (w[n:].conj().T @ basis.shapes.T) / norm[:, None]
    return ModalStateSpace(eigenvalues=snap_zero_roots(lam), shapes=shapes, participation=participation)
