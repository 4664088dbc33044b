"""Eigen-solutions of the conservative model (17) and of the damped gyroscopic model (23).

- :func:`rigid_motions`: the free (rigid-body) motions, the null space of K found from the components
  themselves: a motion is free when it deforms no element and no coupling.  Each component's stiffness is
  scaled to unit norm before the null space is taken, so the answer does not depend on how stiff the
  components are relative to each other (a 1e8 x stiffer coupling, steel with E x 1e5 or a 0.06 mm beam
  element leave it unchanged) — unlike a threshold relative to the largest eigenvalue.
- :func:`conservative_modes`: the free motions as exact zero modes, and ``K phi = omega^2 M phi`` on their
  M-orthogonal complement by ``scipy.linalg.eigh``; mass-normalized shapes ``phi^T M phi = 1``.
- :func:`damped_modes`: ``(lambda^2 M + lambda (Omega G + B) + K) psi = 0`` in a balanced first-order form
  over the complete conservative modal basis, by ``scipy.linalg.eig``.  The positions of the free motions
  have zero columns in that form, so their roots are exactly 0 and are deflated before the eigen-solution.
  One eigenvalue of each complex-conjugate pair is kept (``Im lambda > 0``) together with every real root.
  Each root carries its round-off tolerance (:func:`root_tolerance`) and its stability verdict.

Used by :mod:`locodrive.analysis.modal`, :mod:`locodrive.analysis.state_space`, :mod:`locodrive.studies`.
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
#: Singular value (of the component-normalized stiffness stack) below which a motion deforms nothing.
#: Free motions give ~1e-15; the softest real deformation of a component relative to its own stiffest
#: one is far above (1e-6 for a 1e-7 mm beam element).
FREE_MOTION_TOLERANCE = 1e-9

_EPS = np.finfo(float).eps


@dataclass(frozen=True, slots=True)
class ConservativeModes:
    """Natural frequencies [Hz] (ascending) and mass-normalized shapes (columns) of model (17).

    ``rigid`` is the number of free motions: the first ``rigid`` modes have frequency exactly 0 and
    deform nothing.
    """

    frequencies_hz: Array
    shapes: Array
    eigenvalues: Array
    rigid: int = 0


def _stiffness_stack(system: LinearSystem) -> Array:
    """Every component's local stiffness scaled to unit spectral norm, stacked over global columns."""
    blocks = []
    for comp in system.components:
        k = comp.stiffness
        if k is None:
            continue
        norm = np.linalg.norm(k, 2)
        if not norm > 0.0:
            continue
        block = np.zeros((len(comp.dofs), system.size))
        block[:, list(comp.dofs)] = k / norm
        blocks.append(block)
    return np.vstack(blocks) if blocks else np.zeros((0, system.size))


def rigid_motions(system: LinearSystem) -> Array:
    """Orthonormal basis (n, r) of the motions that deform no component: the null space of K.

    A motion q is free exactly when ``K_c q_c = 0`` for every component c (each K_c is positive
    semi-definite), so the null space is taken of the stack of the components' stiffness matrices, each
    scaled by its own norm (``scipy.linalg.svd``; singular values below :data:`FREE_MOTION_TOLERANCE`).
    A system given as bare matrices (no components) uses its global K scaled to unit norm.
    """
    stack = _stiffness_stack(system)
    if stack.shape[0] == 0:  # matrices without components: the global K, scaled to unit norm
        norm = np.linalg.norm(system.stiffness, 2)
        if not norm > 0.0:
            return np.eye(system.size)
        stack = system.stiffness / norm
    _, sigma, vt = sla.svd(stack, full_matrices=True)
    sigma = np.concatenate([sigma, np.zeros(max(system.size - sigma.size, 0))])
    return vt[sigma[: system.size] <= FREE_MOTION_TOLERANCE].T


def conservative_modes(system: LinearSystem) -> ConservativeModes:
    """Natural frequencies and mass-normalized mode shapes of ``M q'' + K q = 0``.

    The free motions (:func:`rigid_motions`) are the first modes, at exactly 0 Hz, mass-normalized.  The
    elastic modes are the eigenpairs of K and M restricted to the M-orthogonal complement of the free
    motions, so no eigenvalue is set to zero by a threshold.  A negative eigenvalue (a statically unstable
    configuration, impossible with springs >= 0) gives a negative frequency ``-sqrt(-w2) / 2 pi``.
    """
    mass = system.mass
    k = 0.5 * (system.stiffness + system.stiffness.T)
    free = rigid_motions(system)
    r = free.shape[1]
    if r:
        w_r, y_r = sla.eigh(free.T @ mass @ free)
        rigid_shapes = free @ (y_r / np.sqrt(w_r))
        complement = sla.null_space(rigid_shapes.T @ mass)
    else:
        rigid_shapes, complement = np.zeros((system.size, 0)), np.eye(system.size)
    w2, y = sla.eigh(complement.T @ k @ complement, complement.T @ mass @ complement)
    shapes = np.hstack([rigid_shapes, complement @ y])
    w2 = np.concatenate([np.zeros(r), w2])
    f = np.sign(w2) * np.sqrt(np.abs(w2)) / (2.0 * np.pi)
    return ConservativeModes(frequencies_hz=f, shapes=shapes, eigenvalues=w2, rigid=r)


def balanced_first_order(system: LinearSystem, basis: ConservativeModes) -> tuple[Array, Array]:
    """The balanced first-order matrix over the conservative modal basis and its scaling S.

    State ``x = (S eta, eta')`` with ``q = Phi eta``, ``S = diag(max(omega_i, 1 rad/s))``;
    ``x' = A x + (0, Phi^T f)``:

        A = [[0, S], [-Lambda S^-1, -Phi^T (Omega G + B) Phi]]

    Every entry is of the order of the natural frequencies instead of their squares, which keeps the
    round-off in the real parts of lightly damped roots near ``1e-16 max|lambda|``.  The columns of the
    free motions' positions are exactly zero.

    Returns
    -------
    a : ndarray (2n, 2n)
    scale : ndarray (n,)
        ``diag(S)``.
    """
    phi, w2 = basis.shapes, np.maximum(basis.eigenvalues, 0.0)
    scale = np.maximum(np.sqrt(w2), 1.0)
    n = system.size
    a = np.zeros((2 * n, 2 * n))
    a[:n, n:] = np.diag(scale)
    a[n:, :n] = -np.diag(w2 / scale)
    a[n:, n:] = -(phi.T @ system.velocity_matrix @ phi)
    return a, scale


@dataclass(frozen=True, slots=True)
class FirstOrderEigen:
    """All 2n roots of a balanced first-order matrix with the free motions deflated.

    Attributes
    ----------
    eigenvalues : ndarray (2n,) complex
        The r free-motion roots (exactly 0) first, then the others [rad/s].
    vectors : ndarray (2n, 2n) complex
        Right eigenvectors (columns).
    tolerance : ndarray (2n,)
        Round-off tolerance of each root's real part [rad/s] (0 for the exact free-motion roots).
    left_vectors : ndarray (2n, 2n) complex or None
        Left eigenvectors (columns, ``w^H a = lambda w^H``) of the roots other than the free motions
        (whose columns are 0); None when not computed.
    reciprocal_condition : ndarray (2n,) or None
        s_j of :func:`root_tolerance` per root (1 for the free motions and when ``left`` was off).
    """

    eigenvalues: NDArray[np.complex128]
    vectors: NDArray[np.complex128]
    tolerance: Array
    left_vectors: NDArray[np.complex128] | None = None
    reciprocal_condition: Array | None = None


def root_tolerance(norm_fro: float, size: int, reciprocal_condition: Array) -> Array:
    """Round-off bound on the computed roots of a matrix [same unit as the matrix].

    LAPACK's ``dgeev`` returns the exact eigenvalues of ``A + E`` with ``||E||_F <= p(n) eps ||A||_F``
    (backward stability, p(n) a modest function of n; LAPACK Users' Guide, 3rd ed., sec. 4.8, "Error
    bounds for the nonsymmetric eigenproblem").  A simple root lambda_j then moves by at most
    ``||E||_2 / s_j`` to first order, with ``s_j = |y_j^H x_j| / (||x_j|| ||y_j||)`` from its left and
    right eigenvectors.  With p(n) = n this is the tolerance: a real part within it of 0 cannot be told
    from 0 (``"marginal"``), a real part above it is unstable.

    Parameters
    ----------
    norm_fro : float
        ``||A||_F``.
    size : int
        n, the order of A.
    reciprocal_condition : ndarray
        s_j per root (1 where unknown: the bound is then that of a well-conditioned root).
    """
    s = np.maximum(np.asarray(reciprocal_condition, dtype=float), _EPS)
    return size * _EPS * norm_fro / s


def stability(real_part: Array, tolerance: Array) -> NDArray[np.str_]:
    """``"unstable"`` where Re lambda > tolerance, ``"marginal"`` within it of 0, else ``"stable"``."""
    real_part, tolerance = np.asarray(real_part, dtype=float), np.asarray(tolerance, dtype=float)
    out = np.where(real_part > tolerance, "unstable", "stable")
    return np.where(np.abs(real_part) <= tolerance, "marginal", out)


def _undamped_free(a: Array, free: int) -> list[int]:
    """Free motions whose velocity state is decoupled (no damping, no gyroscopic coupling on them)."""
    n = a.shape[0] // 2
    velocity = a[n:, n:]
    scale = np.abs(velocity).max(initial=0.0)
    return [
        j
        for j in range(free)
        if np.abs(velocity[:, j]).max() <= 1e-14 * scale and np.abs(velocity[j, :]).max() <= 1e-14 * scale
    ]


def first_order_eigen(a: Array, free: int, left: bool = True) -> FirstOrderEigen:
    """Roots and right eigenvectors of a balanced first-order matrix with ``free`` free motions first.

    The free motions' positions have zero columns, and the velocity of an undamped free motion is
    decoupled too; with these states D first, ``a = [[a_DD, a_DR], [0, a_RR]]`` (a_DD nilpotent).  So
    their roots are exactly 0 with the free motions as eigenvectors (an undamped free motion is a double,
    defective root 0), and the others are the eigenvalues mu of ``a_RR`` with vectors
    ``((mu I - a_DD)^-1 a_DR w, w)``.  Tolerances come from :func:`root_tolerance` with the left and right
    eigenvectors of ``a_RR`` (``left=False`` skips the left vectors and assumes well-conditioned roots).
    Since a_DD is nilpotent, the left vector of a root mu != 0 is 0 on the deflated states and that of
    ``a_RR`` on the rest.
    """
    size = a.shape[0]
    n = size // 2
    undamped = _undamped_free(a, free)
    deflated = list(range(free)) + [n + j for j in undamped]
    rest = [i for i in range(size) if i not in set(deflated)]
    a_rr = a[np.ix_(rest, rest)]
    if left:
        mu, y, w = sla.eig(a_rr, left=True, right=True)
        s = np.abs(np.einsum("ij,ij->j", y.conj(), w)) / (
            np.linalg.norm(y, axis=0) * np.linalg.norm(w, axis=0)
        )
    else:
        mu, w = sla.eig(a_rr)
        y, s = None, np.ones(mu.size)
    tol = root_tolerance(float(np.linalg.norm(a_rr)), a_rr.shape[0], s)
    d = len(deflated)
    a_dd, a_dr = a[np.ix_(deflated, deflated)], a[np.ix_(deflated, rest)]
    vectors = np.zeros((size, size), dtype=complex)
    for k, j in enumerate(list(range(free)) + undamped):
        vectors[j, k] = 1.0  # the free motion's position (twice for an undamped one: defective)
    coupled = a_dr @ w
    vectors[np.ix_(rest, range(d, size))] = w
    with np.errstate(divide="ignore", invalid="ignore"):
        if not undamped:  # a_DD = 0
            vectors[np.ix_(deflated, range(d, size))] = coupled / mu[None, :]
        else:
            for k in range(mu.size):
                vectors[deflated, d + k] = np.linalg.solve(mu[k] * np.eye(d) - a_dd, coupled[:, k])
    left_vectors = None
    if y is not None:
        left_vectors = np.zeros((size, size), dtype=complex)
        left_vectors[np.ix_(rest, range(d, size))] = y
    return FirstOrderEigen(
        eigenvalues=np.concatenate([np.zeros(d, dtype=complex), mu]),
        vectors=vectors,
        tolerance=np.concatenate([np.zeros(d), tol]),
        left_vectors=left_vectors,
        reciprocal_condition=np.concatenate([np.ones(d), s]),
    )


@dataclass(frozen=True, slots=True)
class DampedModes:
    """Eigenvalues lambda [rad/s] (Im >= 0) and displacement parts of the eigenvectors of model (23).

    ``tolerance`` is each root's round-off tolerance on its real part [rad/s] (:func:`root_tolerance`).
    """

    eigenvalues: NDArray[np.complex128]
    shapes: NDArray[np.complex128]
    tolerance: Array | None = None

    @property
    def is_real(self) -> NDArray[np.bool_]:
        """True for real (overdamped or rigid-body) roots."""
        lam = self.eigenvalues
        return np.abs(lam.imag) <= REAL_ROOT_TOLERANCE * np.maximum(np.abs(lam), 1.0)

    @property
    def stability(self) -> NDArray[np.str_]:
        """``"stable"``, ``"marginal"`` or ``"unstable"`` per root (see :func:`stability`)."""
        tol = np.zeros(self.eigenvalues.size) if self.tolerance is None else self.tolerance
        return stability(self.eigenvalues.real, tol)


def damped_modes(system: LinearSystem, basis: ConservativeModes | None = None) -> DampedModes:
    """Eigenvalues and shapes of ``M q'' + (Omega G + B) q' + K q = 0`` from a first-order form.

    The first-order form is :func:`balanced_first_order` in the complete conservative modal basis; the
    free motions' positions are deflated (:func:`first_order_eigen`), so their roots are exactly 0.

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
    eig = first_order_eigen(a, basis.rigid)
    lam, z = eig.eigenvalues, eig.vectors
    shapes_all = basis.shapes @ (z[:n] / scale[:, None])
    tol = REAL_ROOT_TOLERANCE * np.maximum(np.abs(lam), 1.0)
    real = np.abs(lam.imag) <= tol
    keep = real | (lam.imag > 0)
    lam = np.where(real, lam.real + 0j, lam)[keep]
    shapes = shapes_all[:, keep]
    tolerance = eig.tolerance[keep]
    order = np.argsort(np.abs(lam), kind="stable")
    return DampedModes(eigenvalues=lam[order], shapes=shapes[:, order], tolerance=tolerance[order])


def mass_mac(phi: Array, psi: NDArray[np.complex128], mass: Array) -> Array:
    """Mass-weighted modal assurance criterion between real shapes ``phi`` and complex shapes ``psi``.

    ``MAC_ij = |phi_i^T M psi_j|^2 / ((phi_i^T M phi_i)(psi_j^H M psi_j))`` (Allemang 2003, Sound & Vib.
    37(8):14, with the mass matrix as weighting so that translations and rotations are comparable).
    """
    cross = phi.T @ mass @ psi
    a = np.einsum("ij,ij->j", phi, mass @ phi)
    b = np.einsum("ij,ij->j", psi.conj(), mass @ psi).real
    return np.abs(cross) ** 2 / np.outer(a, b)
