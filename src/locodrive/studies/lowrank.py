"""Exact low-rank evaluation of a line of operating points: one eigen-decomposition per line, tracked roots.

What varies along a line.  On a line of a study (speed v, wheel load, rail, wheel radius and the model
fixed; the creepage s0 varying) only two terms of the reduced first-order matrix of
:mod:`locodrive.studies.reduced` change: the adhesion damping b(s0) of the two wheels and the spin speed
``omega_0 = omega_v (1 + s0)``, ``omega_v = i v / r``.  Relative to a reference point (s_ref, b_ref)

    A(s0) = A_ref - [0; I] ((s0 - s_ref) omega_v G_r + (b - b_ref) W_r) [0, I],

where everything that does not depend on s0 (M, K, motor, mesh and structural damping, ``omega_v G_r``)
is in A_ref, ``W_r = L L^T`` is the rank-2 adhesion damping of the two wheels in modal coordinates and
``G_r = U_G V_G^T`` the gyroscopic matrix (rank 34 of 58 on the 109E; its SVD is cut at
:data:`RANK_CUT` of the largest singular value, i.e. at round-off).  In the eigenbasis
``A_ref = X diag(mu) X^-1`` (one ``dgeev`` per line; the free motions' exact zero roots are deflated first,
as in :func:`locodrive.analysis.eigen.first_order_eigen`, and not tracked)

    T(s0) = X^-1 A(s0) X = diag(mu) - db P Q^T - ds F,   P = X^-1 [0; L],  Q^T = L^T [0, I] X,
    F = omega_v X^-1 [0; U_G] V_G^T [0, I] X    (db = b - b_ref, ds = s0 - s_ref).

The (1 + s0) factor of the spin is kept exactly: it is the ``ds F`` term, of rank 34 but small (at
s0 = 0.02 and 220 km/h it moves the roots by 9e-4 relative).  All roots of a point are found at once by
Newton's method on ``(T - lambda) z = 0, w^H z = 1`` (columns of one array, no loop over roots), the
Jacobian's rank-2 part solved exactly by Sherman-Morrison-Woodbury (``M = diag(mu - lambda) - db P Q^T``,
a 2 x 2 capacitance matrix per root) and ``ds F`` kept in the residual:

    g = M^-1 F z,  c = M^-1 z,  d lambda = (1 - ds w^H g) / (w^H c),  z <- ds g + d lambda c.

With ds = 0 this is exact Newton (inverse iteration with a Rayleigh shift); otherwise it converges
linearly at a rate of about ``|ds| ||F|| / gap``.  The roots start from the neighbouring points' roots
(extrapolated in s0) and their vectors; a root is accepted when its residual ``||(T - lambda) z|| / ||z||``
is below :data:`RESIDUAL_TOLERANCE` of ``max(|lambda|, 1e-2 max|mu|)`` (a step test alone stops too early:
for a mode of the undamped model the spin moves the root only at second order, ``phi^T G phi = 0``).

Safeguards, at every point: every root converges within :data:`MAX_ITERATIONS`; the roots together with
the complex conjugates of the complex ones number 2m (minus the deflated ones) and are pairwise separated
by more than :data:`SEPARATION` relative (no two tracks ended on one root, so none is missing); no complex
root lies within :data:`REAL_AXIS_MARGIN` of the real axis (a complex pair about to split into two real
roots, or two real roots about to merge); the tracked vectors are independent (the solve for the left
vectors succeeds).  If any fails, the point is solved by a dense eigen-solution (the
brute-force path) and becomes the new reference.  Checkpoint: the last point of every line is solved
densely as well; the largest relative difference of its roots is returned (``check_error``) and, if it
exceeds :data:`CHECK_TOLERANCE`, the whole line is recomputed densely.

Shapes, root correction and pairing.  After a line is tracked, its points are finished in batches (points
with the same reference and number of real roots).  The eigenvectors in A_RR's own coordinates are
``X z``, one product per batch.  The reduced model corrects each root for the coupling to the truncated
modes (:func:`locodrive.studies.reduced.refine_roots`), which needs the left vectors: the tracked vectors
with the conjugates of the complex ones are the complete eigenvector matrix of the real matrix A_RR,
``[a + i b, a - i b] = [a, b] [[I, I], [i I, -i I]]``, so one real LU of ``[a, b]`` per point gives the
velocity parts of the left vectors (:func:`_left_vectors`; a quarter of the work of the complex LU of the
complete matrix in T's coordinates).  Correction, filtering and pairing with the conservative modes are
then the dense path's own (:func:`locodrive.studies.reduced.modes_from_roots`, batched), so a mode is
identified the same way on both paths.

Gear forces.  The harmonics' frequencies differ per point (laws of the rotor speed), so no factorization at
a fixed frequency can be shared along a line.  The tracked eigenpairs (uncorrected, with the left vectors
of the correction) invert the basis block of the dynamic stiffness at any frequency, and the forces of
all points of a line are solved in one batch on all n modes (:func:`locodrive.studies.reduced.gear_forces`,
:mod:`locodrive.studies.forces`, the arithmetic of the dense path).

Used by :mod:`locodrive.studies.engine` for every line of at least :data:`MIN_LINE` points, and along the
speed axis by :mod:`locodrive.studies.campbell` (:func:`track_speeds`).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import scipy.linalg as sla

from ..analysis.eigen import REAL_ROOT_TOLERANCE, first_order_eigen, root_tolerance
from ..component import Array
from ..drive.model import DriveModel, OperatingPoint
from .reduced import (
    Complex,
    ReducedDrive,
    ReducedModes,
    ReducedPoint,
    checked_state,
    first_order_matrix,
    modes_from_roots,
    point_results,
    reduced_modes,
    velocity_coefficients,
    velocity_matrix,
)

#: Lines shorter than this are evaluated point by point (the decomposition would not pay).
MIN_LINE = 4
#: Newton steps per point before the point falls back to a dense eigen-solution.
MAX_ITERATIONS = 8
#: Newton stops when ||(T - lambda) z|| <= this times max(|lambda|, 1e-2 max|mu|) ||z|| (backward error).
RESIDUAL_TOLERANCE = 1e-11
#: Smallest relative distance between two tracked roots that tracking accepts.
SEPARATION = 1e-7
#: Complex roots closer than this (relative) to the real axis are ambiguous for tracking.
REAL_AXIS_MARGIN = 1e-6
#: Largest relative root difference at a line's dense checkpoint before the line is recomputed densely.
CHECK_TOLERANCE = 1e-8
#: Singular values of G_r below this fraction of the largest are round-off (G_r is exactly of lower rank).
RANK_CUT = 1e-13
#: Points finished together (left vectors, correction, pairing): their (points x 115 x 57) arrays then stay
#: in the cache (about 1.6 MB); a whole line of 100 (10 MB) was 3-6 % slower per point.
FINISH_BATCH = 16


@dataclass(frozen=True, slots=True)
class LineResult:
    """Points of a line evaluated by tracking, with what the safeguards measured.

    Attributes
    ----------
    points : tuple of ReducedPoint
        In the order the operating points were given.
    check_error : float
        Largest relative root difference between tracking and the dense eigen-solution at the checkpoint
        (the line's largest creepage) [-]; 0 when the line was solved densely throughout.
    fallbacks : int
        Points solved densely because tracking was ambiguous (the reference point of a line not counted).
    iterations : int
        Newton steps over the line (all roots of a point at once).
    """

    points: tuple[ReducedPoint, ...]
    check_error: float
    fallbacks: int
    iterations: int = 0


@dataclass(frozen=True, slots=True)
class _Factors:
    """``W_r = L L^T`` and ``G_r = U V^T`` on the basis modes, and the parts of ||A||_F that do not move."""

    wheels: Array  # L (m, 2)
    gyro_left: Array  # U diag(sigma) (m, k)
    gyro_right: Array  # V^T (k, m)
    gram: Array  # Frobenius inner products of (G_r, B_0r, W_r) (3, 3)
    fixed_norm2: float  # ||A_RR||_F^2 without the velocity block


@dataclass(frozen=True, slots=True)
class _Reference:
    """Eigen-decomposition of A_RR at the reference point of a line and the update in its eigenbasis."""

    creepage: float
    damping: float
    mu: Complex  # eigenvalues of A_RR (r,)
    p: Complex  # X^-1 [0; L] (r, 2)
    qt: Complex  # L^T [0, I] X (2, r)
    qp: Complex  # Q^T[a] * P[:, b] for (a, b) = 00, 01, 10, 11 (4, r)
    f_left: Complex  # omega_v X^-1 [0; U sigma] (r, k)
    f_right: Complex  # V^T [0, I] X (k, r)
    f_norm: float  # an upper bound of ||F||_2 = ||f_left f_right||_2
    tracked: np.ndarray  # indices of the tracked roots (Im > 0 or real)
    partner: np.ndarray  # conj(X[:, i]) = X[:, partner[i]]: a conjugate root's vector is conj(z)[partner]
    velocity_inverse: Complex  # X^-1 [0; I] (r, m): the velocity columns of the left vectors
    vectors: Complex  # X (r, r): rows the positions not deflated (m - d), then the velocities (m)


def _factors(reduced: ReducedDrive) -> _Factors:
    m, d = reduced.size, reduced.rigid
    u, sv, vt = np.linalg.svd(reduced.gyroscopic[:m, :m])
    k = int(np.count_nonzero(sv > RANK_CUT * max(sv.max(initial=0.0), 1e-300)))
    parts = [reduced.gyroscopic[:m, :m], reduced.damping[:m, :m], reduced.wheels[:m, :m]]
    gram = np.array([[float(np.sum(a * b)) for b in parts] for a in parts])
    scale, w2 = reduced.scale, reduced.omega2[:m]
    fixed = float(np.sum(scale[d:] ** 2) + np.sum((w2[d:] / scale[d:]) ** 2))
    return _Factors(
        wheels=reduced.wheel_factor[:m],
        gyro_left=u[:, :k] * sv[:k],
        gyro_right=vt[:k],
        gram=gram,
        fixed_norm2=fixed,
    )


def _tolerance(reduced: ReducedDrive, factors: _Factors, spin: Array, b: Array) -> Array:
    """Round-off bound of the dense path's roots at each point (``root_tolerance`` of ||A_RR||_F) [rad/s]."""
    coefficients = velocity_coefficients(spin, b).T
    norm2 = factors.fixed_norm2 + np.einsum("ip,ij,jp->p", coefficients, factors.gram, coefficients)
    size = 2 * reduced.size - reduced.rigid
    return root_tolerance(1.0, size, np.ones(spin.size)) * np.sqrt(np.maximum(norm2, 0.0))


def _reference(
    reduced: ReducedDrive, factors: _Factors, spin_v: float, s0: float, b: float
) -> _Reference | None:
    """The decomposition at (s0, b); None if an undamped free motion is deflated (no tracking then)."""
    m, d = reduced.size, reduced.rigid
    a = first_order_matrix(reduced, velocity_matrix(reduced, spin_v * (1.0 + s0), b, m))
    eig = first_order_eigen(a, d, left=False)
    if np.count_nonzero(eig.tolerance == 0.0) != d:
        return None
    mu, x = eig.eigenvalues[d:], eig.vectors[d:, d:]
    x_vel = x[m - d :]
    unit = np.zeros((mu.size, m), dtype=complex)
    unit[m - d :] = np.eye(m)
    velocity_inverse = sla.lu_solve(sla.lu_factor(x, check_finite=False), unit, check_finite=False)
    nw = factors.wheels.shape[1]
    p, qt = np.zeros((mu.size, 2), dtype=complex), np.zeros((2, mu.size), dtype=complex)
    p[:, :nw], qt[:nw] = velocity_inverse @ factors.wheels, factors.wheels.T @ x_vel
    f_left, f_right = velocity_inverse @ (spin_v * factors.gyro_left), factors.gyro_right @ x_vel
    real = np.abs(mu.imag) <= REAL_ROOT_TOLERANCE * np.maximum(np.abs(mu), 1.0)
    partner = np.argmin(np.abs(mu[:, None] - mu.conj()[None, :]), axis=1)
    return _Reference(
        creepage=s0,
        damping=b,
        mu=mu,
        p=p,
        qt=qt,
        qp=np.stack([qt[i] * p[:, j] for i in range(2) for j in range(2)]),
        f_left=f_left,
        f_right=f_right,
        f_norm=_product_norm(f_left, f_right),
        tracked=np.flatnonzero(real | (mu.imag > 0)),
        partner=partner,
        velocity_inverse=velocity_inverse,
        vectors=x,
    )


def _product_norm(left: Complex, right: Complex) -> float:
    """``||left @ right||_2`` (r x k times k x r) from the R factors of two thin QRs, with a margin."""
    if left.size == 0:
        return 0.0
    r_left = np.linalg.qr(left, mode="r")
    r_right = np.linalg.qr(right.conj().T, mode="r")
    return float(np.linalg.norm(r_left @ r_right.conj().T, 2)) * (1.0 + 1e-6)


def _newton_step(
    ref: _Reference, la: Complex, za: Complex, fz: Complex, ds: float, db: float
) -> tuple[Complex, Complex]:
    """One Newton step for the roots ``la`` with vectors ``za`` (columns) and ``fz = F za``.

    ``M = diag(mu - lambda) - db P Q^T`` per root, inverted by Sherman-Morrison-Woodbury with the 2 x 2
    capacitance ``K = I - db Q^T D^-1 P`` (``D = diag(mu - lambda)``):
    ``M^-1 v = D^-1 v + db D^-1 P K^-1 Q^T D^-1 v``.  The step is ``z_new = M^-1 (ds F z + d lambda z)``
    with ``d lambda = (z^H z - ds z^H M^-1 F z) / (z^H M^-1 z)``; both scalars come from the Woodbury form
    (``z^H D^-1 v`` plus a rank-2 term), so ``M^-1`` is applied once, to the combined right-hand side.
    O(r) per root.  Returns the new vectors and the root steps.
    """
    inv = 1.0 / (ref.mu[:, None] - la[None, :])  # D^-1, one column per root
    k = db * (ref.qp @ inv)  # Q^T D^-1 P, entries 00, 01, 10, 11
    k00, k11, k01, k10 = 1.0 - k[0], 1.0 - k[3], -k[1], -k[2]
    det = k00 * k11 - k01 * k10

    def capacitance_solve(q: Complex) -> Complex:  # K^-1 q for (2, roots)
        return np.stack([k11 * q[0] - k01 * q[1], k00 * q[1] - k10 * q[0]]) / det

    d_fz, d_z = fz * inv, za * inv  # D^-1 F z, D^-1 z
    y_fz, y_z = capacitance_solve(ref.qt @ d_fz), capacitance_solve(ref.qt @ d_z)
    h = za.conj() * inv  # z^H D^-1, one row per root
    hp = ref.p.T @ h  # z^H D^-1 P (2, roots)
    w_g = np.einsum("ij,ij->j", h, fz) + db * np.sum(hp * y_fz, axis=0)  # z^H M^-1 F z
    w_c = np.einsum("ij,ij->j", h, za) + db * np.sum(hp * y_z, axis=0)  # z^H M^-1 z
    zz = np.einsum("ij,ij->j", za.conj(), za).real
    delta = (zz - ds * w_g) / w_c
    new = ds * d_fz
    new += delta * d_z
    new += inv * (ref.p @ (db * (ds * y_fz + delta * y_z)))
    return new, delta


def _newton(
    ref: _Reference, lam: Complex, z: Complex, s0: float, b: float
) -> tuple[Complex, Complex, bool, int]:
    """Refine the tracked roots ``lam`` with vectors ``z`` (columns, eigenbasis coordinates) at (s0, b).

    A root is accepted when its residual ``||(T - lambda) z||`` is at most :data:`RESIDUAL_TOLERANCE`
    times ``max(|lambda|, 1e-2 max|mu|) ||z||``.  After a step the residual is known without computing it:
    ``M z_new = ds F z + d lambda z``, so ``(T - lambda_new) z_new = (ds F + d lambda)(z - z_new)`` and
    ``||.|| <= (|ds| ||F||_2 + |d lambda|) ||z - z_new||``; roots whose bound passes are accepted, the
    others are checked by their computed residual in the next step.  Returns the roots, their vectors
    (unit 2-norm), whether every root was accepted, and the steps taken.
    """
    ds, db = s0 - ref.creepage, b - ref.damping
    lam, z = lam.copy(), z.copy()
    active = np.arange(lam.size)
    floor = 1e-2 * np.max(np.abs(ref.mu))
    mu = ref.mu[:, None]

    def unconverged(za: Complex, la: Complex, fz: Complex) -> np.ndarray:
        residual = (mu - la) * za - db * (ref.p @ (ref.qt @ za)) - ds * fz
        bound = RESIDUAL_TOLERANCE * np.maximum(np.abs(la), floor)
        return np.linalg.norm(residual, axis=0) > bound * np.linalg.norm(za, axis=0)

    steps = 0
    while True:
        za, la = z[:, active], lam[active]
        fz = ref.f_left @ (ref.f_right @ za)
        if steps > 0 or MAX_ITERATIONS == 0:  # the first start is a prediction: step at once
            keep = unconverged(za, la, fz)
            if not keep.any():
                break
            if steps == MAX_ITERATIONS:
                return lam, z / np.linalg.norm(z, axis=0), False, steps
            active, za, la, fz = active[keep], za[:, keep], la[keep], fz[:, keep]
        new, delta = _newton_step(ref, la, za, fz, ds, db)
        z[:, active], lam[active] = new, la + delta
        steps += 1
        estimate = (abs(ds) * ref.f_norm + np.abs(delta)) * np.linalg.norm(za - new, axis=0)
        bound = RESIDUAL_TOLERANCE * np.maximum(np.abs(lam[active]), floor)
        active = active[estimate > bound * np.linalg.norm(new, axis=0)]
        if active.size == 0:
            break
    return lam, z / np.linalg.norm(z, axis=0), True, steps


def _upper(lam: Complex) -> tuple[Complex, np.ndarray]:
    """Roots as the dense path keeps them (Im >= 0: a track may end on the conjugate), and which flipped."""
    lower = lam.imag < 0
    return np.where(lower, lam.conj(), lam), lower


def _unambiguous(lam: Complex, size: int) -> bool:
    """True if the tracked roots and their conjugates are ``size`` distinct roots, none near the real axis.

    Complex roots outside the margin are more than 2 ``REAL_AXIS_MARGIN`` |lambda| from every conjugate,
    so only the tracked (upper) roots need to be compared with each other.
    """
    upper, _ = _upper(lam)
    magnitude = np.maximum(np.abs(upper), 1.0)
    real = upper.imag <= REAL_ROOT_TOLERANCE * magnitude
    if np.any(~real & (upper.imag <= REAL_AXIS_MARGIN * magnitude)):
        return False
    if np.count_nonzero(real) + 2 * np.count_nonzero(~real) != size:
        return False
    distance = np.abs(upper[:, None] - upper[None, :]) / np.maximum(magnitude[:, None], magnitude[None, :])
    np.fill_diagonal(distance, np.inf)
    return bool(distance.min(initial=np.inf) > SEPARATION)


def _batch_modes(
    reduced: ReducedDrive,
    tracked: Sequence[tuple[_Reference, Complex, Complex]],
    tolerance: Array,
    coefficients: Array,
) -> list[ReducedModes | None]:
    """The points' modes from tracked roots and vectors, by the dense path's correction, filter and pairing.

    Points with the same reference and the same number of real roots are solved together.  None for a
    point whose tracked vectors are dependent (tracking was ambiguous there).
    """
    groups: dict[tuple[int, int], list[int]] = {}
    reals = []
    for i, (ref, lam, _) in enumerate(tracked):
        real = np.abs(lam.imag) <= REAL_ROOT_TOLERANCE * np.maximum(np.abs(lam), 1.0)
        reals.append(real)
        groups.setdefault((id(ref), int(np.count_nonzero(real))), []).append(i)
    out: list[ReducedModes | None] = [None] * len(tracked)
    m = reduced.size
    batches = [m[i : i + FINISH_BATCH] for m in groups.values() for i in range(0, len(m), FINISH_BATCH)]
    for members in batches:
        ref = tracked[members[0]][0]
        lam = np.stack([tracked[i][1] for i in members])
        z = np.stack([tracked[i][2] for i in members])
        p, r, k = z.shape
        flat = z.transpose(1, 0, 2).reshape(r, p * k)
        vectors = (ref.vectors @ flat).reshape(r, p, k).transpose(1, 0, 2)  # X z: A_RR's own coordinates
        left, solved = _left_vectors(vectors, np.stack([reals[i] for i in members]), m)
        if not solved.any():
            continue
        members = [i for i, ok in zip(members, solved, strict=True) if ok]
        found = _group_modes(
            reduced,
            lam[solved],
            vectors[solved],
            left[solved],
            tolerance[members],
            coefficients[members],
        )
        for i, modes in zip(members, found, strict=True):
            out[i] = modes
    return out


def _left_vectors(vectors: Complex, real: np.ndarray, m: int) -> tuple[Complex, np.ndarray]:
    """Velocity parts of the tracked roots' left vectors (P, m, k), and which points had independent vectors.

    The tracked right vectors u_j (in A_RR's coordinates, P x r x k) with the conjugates of the complex ones
    are the complete eigenvector matrix of the real matrix A_RR, whose inverse has the left vectors as
    rows.  Written as ``[a + i b, a - i b] = [a, b] [[I, I], [i I, -i I]]`` (and a real root's vector as
    its phase times a real vector) it is a real matrix R times a block-diagonal one, so one real LU of R
    (a quarter of the work of the complex one) gives them: the row of ``a + i b`` is
    ``(R^-1_a - i R^-1_b) / 2``, that of a real root ``R^-1_c / phase``.  Only the velocity columns are
    solved for.
    """
    p, r, k = vectors.shape
    rhs = np.zeros((r, m))
    rhs[r - m :] = np.eye(m)
    count = np.count_nonzero(~real[0])  # the same number of complex roots in the group
    order = np.argsort(real, axis=1, kind="stable")  # complex first, then real, per point
    picked = np.take_along_axis(vectors, order[:, None, :], axis=2)
    pairs, singles = picked[:, :, :count], picked[:, :, count:]
    at = np.argmax(np.abs(singles), axis=1)
    phase = np.take_along_axis(singles, at[:, None, :], axis=1)[:, 0]
    phase = phase / np.abs(phase)
    real_matrix = np.concatenate([pairs.real, pairs.imag, (singles / phase[:, None, :]).real], axis=2)
    solved = np.ones(p, dtype=bool)
    try:
        inverse = np.linalg.solve(real_matrix, np.broadcast_to(rhs, (p, r, m)))
    except np.linalg.LinAlgError:  # find the singular ones
        inverse = np.zeros((p, r, m))
        for j in range(p):
            try:
                inverse[j] = np.linalg.solve(real_matrix[j], rhs)
            except np.linalg.LinAlgError:
                solved[j] = False
    rows = np.concatenate(
        [
            0.5 * (inverse[:, :count] - 1j * inverse[:, count : 2 * count]),
            inverse[:, 2 * count :] / phase[:, :, None],
        ],
        axis=1,
    )  # (P, k, m) in the sorted order
    left = np.empty((p, k, m), dtype=complex)
    np.put_along_axis(left, order[:, :, None], rows, axis=1)
    return left.transpose(0, 2, 1), solved


def _group_modes(
    reduced: ReducedDrive,
    lam: Complex,
    vectors: Complex,
    left: Complex,
    tolerance: Array,
    coefficients: Array,
) -> list[ReducedModes]:
    """:func:`~locodrive.studies.reduced.modes_from_roots` for points tracked from one reference.

    ``vectors`` are the right vectors in A_RR's coordinates (P, r, k): the positions ``S eta`` of the
    modes not deflated, then the velocities; a free motion's position is its velocity over lambda.
    """
    p = vectors.shape[0]
    m, d = reduced.size, reduced.rigid
    free_rows = vectors[:, m - d : m] * reduced.scale[None, :d, None]
    with np.errstate(divide="ignore", invalid="ignore"):
        top = np.concatenate([free_rows / lam[:, None, :], vectors[:, : m - d]], axis=1)
    upper = lam.copy()
    lower = lam.imag < 0  # a track may end on the conjugate: the dense path keeps Im >= 0
    upper[lower] = lam[lower].conj()
    top = np.where(lower[:, None, :], top.conj(), top)
    left = np.where(lower[:, None, :], left.conj(), left)
    free = np.broadcast_to(np.eye(m, d, dtype=complex), (p, m, d))
    roots = np.concatenate([np.zeros((p, d), dtype=complex), upper], axis=1)
    return modes_from_roots(
        reduced,
        coefficients,
        roots,
        np.concatenate([free, top], axis=2),
        np.concatenate([np.zeros_like(free), left], axis=2),
        tolerance,
    )


def _root_difference(a: Complex, b: Complex) -> float:
    """Largest relative distance from a root of ``a`` to the nearest root of ``b`` and vice versa [-]."""
    if a.size != b.size:
        return np.inf
    da = np.abs(a[:, None] - b[None, :]) / np.maximum(np.abs(a), 1.0)[:, None]
    return float(max(da.min(axis=1).max(initial=0.0), da.min(axis=0).max(initial=0.0)))


def _predict(history: list[tuple[float, Complex, Complex]], s0: float) -> tuple[Complex, Complex]:
    """Starting roots and vectors at s0: Lagrange extrapolation through the last (up to) three points.

    Newton normalizes each vector on its predecessor, so the phases of a track's vectors agree.
    """
    known = history[-3:]
    lam, z = np.zeros_like(known[-1][1]), np.zeros_like(known[-1][2])
    for i, (si, li, zi) in enumerate(known):
        weight = np.prod([(s0 - sj) / (si - sj) for j, (sj, _, _) in enumerate(known) if j != i])
        lam, z = lam + weight * li, z + weight * zi
    return lam, z


def _first_guess(ref: _Reference, s0: float, b: float) -> Complex:
    """First-order perturbation ``mu_j + (T(s0) - diag(mu))_jj`` of the reference roots."""
    idx = ref.tracked
    f_diag = np.einsum("ia,ai->i", ref.f_left[idx], ref.f_right[:, idx])
    w_diag = np.einsum("ia,ai->i", ref.p[idx], ref.qt[:, idx])
    return ref.mu[idx] - (b - ref.damping) * w_diag - (s0 - ref.creepage) * f_diag


def track_line(
    reduced: ReducedDrive, spin_per_unit: float, creepages: Sequence[float], dampings: Sequence[float]
) -> tuple[list[ReducedModes], float, int, int]:
    """Roots along a line of increasing creepage at one speed, by tracking from one decomposition.

    Parameters
    ----------
    reduced : ReducedDrive
    spin_per_unit : float
        omega_v = omega_0 / (1 + s0) [rad/s] of the line.
    creepages : sequence of float
        s0 [-] of the points, increasing.
    dampings : sequence of float
        b(s0) per wheel [N m s/rad] at those points.

    Returns
    -------
    modes : list of ReducedModes
    check_error : float
        Relative root difference at the dense checkpoint (last point) [-]; above :data:`CHECK_TOLERANCE`
        every point is solved densely.
    fallbacks : int
        Points solved densely because tracking was ambiguous (all of them after a failed checkpoint).
    iterations : int
        Newton steps taken over the line.
    """
    factors = _factors(reduced)
    s_all, b_all = np.asarray(creepages, dtype=float), np.asarray(dampings, dtype=float)
    tolerance = _tolerance(reduced, factors, spin_per_unit * (1.0 + s_all), b_all)

    def dense(i: int) -> ReducedModes:
        return reduced_modes(reduced, spin_per_unit * (1.0 + s_all[i]), b_all[i])

    ref = _reference(reduced, factors, spin_per_unit, s_all[0], b_all[0])
    if ref is None:  # an undamped free motion: the update would move a deflated state
        return [dense(i) for i in range(s_all.size)], 0.0, s_all.size, 0
    size = ref.mu.size
    lam, z = ref.mu[ref.tracked], np.eye(size, dtype=complex)[:, ref.tracked]
    history = [(ref.creepage, lam, z)]
    tracked = [(ref, lam, z)]
    fallbacks = iterations = 0
    for i in range(1, s_all.size):
        s0, b = s_all[i], b_all[i]
        if len(history) == 1:
            start, z_start = _first_guess(ref, s0, b), z
        else:
            start, z_start = _predict(history, s0)
        new_lam, new_z, converged, steps = _newton(ref, start, z_start, s0, b)
        iterations += steps
        if converged and _unambiguous(new_lam, size):
            lam, z = new_lam, new_z
            history = [*history[-2:], (s0, lam, z)]
        else:  # ambiguous: the brute-force path at this point, and a new reference
            fallbacks += 1
            ref = _reference(reduced, factors, spin_per_unit, s0, b)
            assert ref is not None  # the deflated states do not depend on the point
            lam, z = ref.mu[ref.tracked], np.eye(size, dtype=complex)[:, ref.tracked]
            history = [(s0, lam, z)]
        tracked.append((ref, lam, z))
    coefficients = velocity_coefficients(spin_per_unit * (1.0 + s_all), b_all)
    found = _batch_modes(reduced, tracked, tolerance, coefficients)
    modes = []
    for i, point in enumerate(found):
        if point is None:  # dependent tracked vectors: ambiguous as well
            fallbacks += 1
            point = dense(i)
        modes.append(point)
    check = 0.0
    if s_all.size > 1:
        check = _root_difference(modes[-1].eigenvalues, dense(s_all.size - 1).eigenvalues)
    if not check <= CHECK_TOLERANCE:  # tracking went wrong somewhere unnoticed: the whole line densely
        return [dense(i) for i in range(s_all.size)], check, s_all.size, iterations
    return modes, check, fallbacks, iterations


def track_speeds(
    reduced: ReducedDrive, rotor_speeds: Sequence[float], dampings: Sequence[float]
) -> tuple[list[ReducedModes], int]:
    """Roots along a line of increasing spin speed (a Campbell diagram's speeds at one creepage), tracked.

    The same tracking as along the creepage (:func:`track_line`), parametrized by the spin: with
    ``omega_v = omega_0[0]`` and ``s = omega_0 / omega_v - 1`` the update ``ds omega_v G_r`` is the change
    of the spin, and b(v) changes with the speed as b(s0) does along a creepage line.  The spin changes far
    more along a Campbell line (a factor 20 over the speed range) than along a creepage line (2 %), so Newton
    contracts only over small speed steps; where a step is too large the safeguards solve the point densely
    and make it the new reference.  If the checkpoint (the last speed, dense) differs by more than
    :data:`CHECK_TOLERANCE`, every speed is solved densely.

    Parameters
    ----------
    reduced : ReducedDrive
    rotor_speeds : sequence of float
        omega_0 [rad/s] at each speed, increasing.
    dampings : sequence of float
        b per wheel [N m s/rad] at each speed.

    Returns
    -------
    modes : list of ReducedModes
        As :func:`~locodrive.studies.reduced.reduced_modes` at each speed.
    dense : int
        Speeds solved densely (fallbacks, or all of them after a failed checkpoint).
    """
    spin = np.asarray(rotor_speeds, dtype=float)
    modes, _, fallbacks, _ = track_line(reduced, float(spin[0]), spin / spin[0] - 1.0, dampings)
    return modes, fallbacks


def evaluate_line(reduced: ReducedDrive, model: DriveModel, points: Sequence[OperatingPoint]) -> LineResult:
    """Evaluate operating points that differ only in creepage (one line of a study) by tracking.

    Parameters
    ----------
    reduced : ReducedDrive
    model : DriveModel
        Model with the creep law and wheel radius of the line (as for
        :func:`locodrive.studies.reduced.evaluate`).
    points : sequence of OperatingPoint
        Same speed and wheel load, distinct creepages in any order (else solved point by point).

    Returns
    -------
    LineResult
        The same quantities as :func:`~locodrive.studies.reduced.evaluate` at every point.
    """
    order = np.argsort([p.creepage for p in points], kind="stable")
    states = [checked_state(reduced, model, points[i]) for i in order]
    creepages = np.array([s.point.creepage for s in states])
    dampings = np.array([s.adhesion_damping for s in states])
    spin = states[0].rotor_speed / (1.0 + creepages[0])
    if len(states) >= 2 and np.all(np.diff(creepages) > 0):
        modes, check, fallbacks, iterations = track_line(reduced, spin, creepages, dampings)
    else:  # not a line that can be tracked: point by point
        modes = [reduced_modes(reduced, s.rotor_speed, s.adhesion_damping) for s in states]
        check, fallbacks, iterations = np.inf, len(states), 0
    results: list[ReducedPoint | None] = [None] * len(points)
    for i, result in zip(order, point_results(reduced, model, states, modes), strict=True):
        results[i] = result
    return LineResult(
        points=tuple(results),  # type: ignore[arg-type]
        check_error=check,
        fallbacks=fallbacks,
        iterations=iterations,
    )
