"""Complete modal decomposition of the damped gyroscopic model for fast, exact harmonic responses.

The balanced first-order matrix ``A`` (:func:`~locodrive.analysis.eigen.balanced_first_order`) is
diagonalized, ``A V = V Lambda``.  For a force ``f e^{i omega t}`` the steady state is the modal
superposition over all 2n roots (nothing truncated)

    q(omega) = sum_r  u_r p_r / (i omega - lambda_r),   p = V^-1 b(f),   b(f) = (0, Phi^T f)

with ``u_r`` the displacement part of the right eigenvector ``v_r``.  The modal participations ``p`` of
an input are one LU solve with the factorized ``V`` (only the requested input column, never an inverse),
and one output costs O(n) per frequency: complex-conjugate roots with real input and output are summed
in pairs with real coefficients, one complex division per pair.  That makes dense frequency responses
cheap (issue 3 performance target) and gives every root's contribution, which the resonance report
needs.  Defective (non-diagonalizable) systems, such as an undamped rigid-body mode (double root 0),
are detected by the condition number of V and refused.

Used by :mod:`locodrive.analysis.response`, :mod:`locodrive.analysis.frf` and
:mod:`locodrive.analysis.resonance`.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.linalg as sla
from numpy.typing import NDArray

from ..component import Array
from ..errors import AnalysisError
from ..system import LinearSystem
from .eigen import ConservativeModes, balanced_first_order, conservative_modes, first_order_eigen

Complex = NDArray[np.complex128]

#: Reciprocal condition number of the eigenvector matrix below which the system counts as defective.
_DEFECTIVE_RCOND = 1e-12


@dataclass(frozen=True, slots=True)
class ModalStateSpace:
    """All 2n roots with their displacement shapes and the factorized eigenvector matrix.

    Attributes
    ----------
    eigenvalues : ndarray (2n,) complex
        lambda_r [rad/s].
    shapes : ndarray (n, 2n) complex
        Displacement parts u_r of the right eigenvectors (physical coordinates).
    modal_input : ndarray (n, n)
        ``Phi^T``: maps a physical force to the modal forces.
    factors : tuple
        LU factorization of the (balanced) right eigenvector matrix V.
    """

    eigenvalues: Complex
    shapes: Complex
    modal_input: Array
    factors: tuple

    def participation(self, force: Array | Complex) -> Complex:
        """Modal participations ``p = V^-1 (0, Phi^T f)`` of a force vector (2n,)."""
        n = self.modal_input.shape[0]
        b = np.zeros(2 * n, dtype=complex)
        b[n:] = self.modal_input @ force
        return sla.lu_solve(self.factors, b)

    def response(self, force: Array | Complex, omega: float) -> Complex:
        """Steady displacement amplitude for force amplitude ``force`` at ``omega`` [rad/s]."""
        return self.shapes @ (self.participation(force) / (1j * omega - self.eigenvalues))

    def contributions(self, output: Array, force: Array | Complex, omega: float) -> Complex:
        """Contribution of every root to the scalar output ``output @ q`` at ``omega`` (sums to it)."""
        return (output @ self.shapes) * self.participation(force) / (1j * omega - self.eigenvalues)

    def transfer(self, output: Array, force: Array | Complex, omegas: Array) -> Complex:
        """``output @ q(omega)`` per unit ``force`` at all ``omegas`` [rad/s]: O(n) per frequency."""
        residues = (output @ self.shapes) * self.participation(force)
        a = 1j * np.asarray(omegas, dtype=float)[:, None]
        lam = self.eigenvalues
        if np.iscomplexobj(output) or np.iscomplexobj(force):
            return (residues[None, :] / (a - lam[None, :])).sum(axis=1)
        upper, real = lam.imag > 0, lam.imag == 0
        r, root = residues[upper], lam[upper]
        # r/(a - root) + conj(r)/(a - conj(root))
        #   = (2 Re(r) a - 2 Re(r conj(root))) / (a^2 - 2 Re(root) a + |root|^2)
        numerator = 2.0 * r.real * a - 2.0 * (r * root.conj()).real
        denominator = a * a - 2.0 * root.real * a + (root.real**2 + root.imag**2)
        pairs = (numerator / denominator).sum(axis=1)
        return pairs + (residues[real][None, :] / (a - lam[real][None, :])).sum(axis=1)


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
    eig = first_order_eigen(a, basis.rigid, left=False)
    lam, v = eig.eigenvalues, eig.vectors
    if not np.all(np.isfinite(v)):
        raise AnalysisError(
            "the damped model is defective (a free motion without damping, a double root at 0): modal "
            "superposition does not apply; use the direct solution"
        )
    factors = sla.lu_factor(v)
    rcond, _ = sla.lapack.zgecon(factors[0], np.linalg.norm(v, 1), norm="1")
    if rcond < _DEFECTIVE_RCOND:
        raise AnalysisError(
            "the damped model is defective (repeated roots without independent shapes, e.g. an undamped "
            "rigid-body mode): modal superposition does not apply; use the direct solution"
        )
    shapes = basis.shapes @ (v[:n] / scale[:, None])
    return ModalStateSpace(eigenvalues=lam, shapes=shapes, modal_input=basis.shapes.T.copy(), factors=factors)
