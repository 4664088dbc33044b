"""Fast evaluation of the drive at many operating points on a reduced modal basis.

What it does.  M, K and G of the drive do not depend on the operating point; only the spin speed
``omega_0 = i (1 + s0) v / r`` and the adhesion damping ``b(s0, v)`` of the two wheels change, and the
damping is affine in b: ``B = B_0 + b B_w`` (B_0: motor characteristic and structural dampers, B_w: a unit
damper on each wheel).  :func:`reduced_drive` therefore solves the conservative model (17) once
(``scipy.linalg.eigh``), keeps the mass-normalized modes below ``basis_hz`` (default 1.05 x 3 kHz) and
projects G, B_0, B_w, the air-gap torque vector and the mesh deformation row on them once.  Per operating
point :func:`reduced_modes` forms ``C = omega_0 G_r + B_0r + b B_wr`` (m x m), solves the balanced
first-order form of size 2m with ``scipy.linalg.eig`` (the same form as
:func:`locodrive.analysis.eigen.damped_modes`, only truncated) and pairs the roots with the conservative
modes by shape (MAC in modal coordinates, optimal assignment, as :func:`locodrive.analysis.modal_analysis`).
:func:`gear_force` solves ``(Lambda - omega^2 I + i omega C) y = Phi^T f`` for each harmonic on all n
modes, with the point's eigenpairs as the inverse of the basis block (:mod:`locodrive.studies.forces`).

Error bound (checked, not assumed).  The basis modes are exact modes of (17); the only approximation is
the velocity coupling (gyroscopic and damping) to the truncated modes.  :func:`refine_roots` corrects each
root for it by one Newton step on the exact condensed problem (Schur complement of the truncated modes),
with the left and right vectors of the reduced eigen-solution.  On the 109E (58 basis modes below 3150 Hz
of 127) over s0 in [1e-4, 0.02], v in [5, 220] km/h, the damped roots with |lambda| / 2 pi below 3 kHz
agree with the full model within 1e-8 relative (8e-5 without the correction), and the gear-force
amplitudes of the five harmonics, which truncate nothing, within 1e-9 relative of
:func:`locodrive.analysis.response.harmonic_response` (direct solve).
:func:`locodrive.studies.check.reduction_error` measures both at any sample points; ``tests/studies``
checks them.

Per point the work is one eig of size 2m with left and right vectors (about 8 ms for m = 58 with one BLAS
thread) and a few products per harmonic, against 2 x 127 for the full model (about 60 ms with pairing and
energy shares).

Where the data come from: the drive model (:func:`locodrive.drive.system.drive_structure`, the motor and
adhesion components of :mod:`locodrive.drive.build`, the air-gap torque of
:func:`locodrive.analysis.response.air_gap_torque_vector`).  Used by :mod:`locodrive.studies.sweep`,
:mod:`~locodrive.studies.campbell`, :mod:`~locodrive.studies.stability` and
:mod:`~locodrive.studies.montecarlo`.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from ..analysis.eigen import REAL_ROOT_TOLERANCE, conservative_modes, first_order_eigen
from ..assignment import optimal_assignment
from ..component import Array
from ..drive.build import MESH, adhesion_components, air_gap_twists
from ..drive.excitation import Harmonics, excitation_harmonics, harmonics_at
from ..drive.model import DriveModel, OperatingPoint
from ..drive.operating import OperatingState, operating_state
from ..drive.system import (
    ADHESION,
    DampingChoice,
    DriveStructure,
    DriveSystem,
    drive_structure,
    drive_system,
    operating_flank,
)
from ..errors import ModelError
from ..system import linear_system
from .conditions import nominal_torque_value
from .forces import BasisResolvent, mesh_forces

Complex = NDArray[np.complex128]

#: Damped frequencies are reported (and the error bound checked) below this frequency [Hz].
LIMIT_HZ = 3000.0
#: Default basis cutoff relative to the report limit.
BASIS_FACTOR = 1.05
#: Weight of the frequency distance in the pairing cost (as in :mod:`locodrive.analysis.modal`).
_FREQUENCY_WEIGHT = 1e-2


@dataclass(frozen=True, slots=True)
class ReducedDrive:
    """The drive in its conservative modal coordinates; operating-point independent.

    All n modes are kept in the projected matrices; the eigen-solution uses the first ``size`` of them, the
    forced response all n (:mod:`locodrive.studies.forces`).

    Attributes
    ----------
    model : DriveModel
        The model the basis was built from (its creep law and wheel radius are not used here).
    frequencies_hz : ndarray (n,)
        Conservative natural frequencies [Hz], ascending.
    omega2 : ndarray (n,)
        Their squared angular frequencies [rad^2/s^2].
    gyroscopic, damping, wheels : ndarray (n, n)
        ``Phi^T G Phi`` (per unit spin speed), ``Phi^T B_0 Phi``, ``Phi^T B_w Phi`` (per unit b).
    wheel_factor : ndarray (n, q)
        ``L`` with ``Phi^T B_w Phi = L L^T`` (q <= 2: a damper per wheel; eigenvalues below 1e-13 of the
        largest dropped as round-off).
    torque, mesh : ndarray (n,)
        Modal force of a unit air-gap torque ``Phi^T e`` and mesh deformation ``delta^T Phi``.
    mesh_spring, mesh_dashpot : float
        k_G [N/m] and the mesh damping [N s/m].
    size : int
        Modes in the eigen-solution (basis cutoff ``basis_hz``).
    report : int
        Number of modes reported (conservative frequency below ``limit_hz`` in the nominal model).
    limit_hz : float
        Report limit [Hz].
    rigid : int
        Number of free motions (exact zero modes, the first ones).
    flank : int
        Radial sign of the loaded flank of the mesh (-1 traction, +1 braking).
    damping_label : str
        The damping assumption, in words.
    """

    model: DriveModel
    frequencies_hz: Array
    omega2: Array
    gyroscopic: Array
    damping: Array
    wheels: Array
    wheel_factor: Array
    torque: Array
    mesh: Array
    mesh_spring: float
    mesh_dashpot: float
    size: int
    report: int
    limit_hz: float
    rigid: int = 0
    flank: int = -1
    damping_label: str = ""

    @property
    def scale(self) -> Array:
        """Balancing ``S = max(omega_i, 1 rad/s)`` of the state ``(S eta, eta')`` over the basis modes."""
        return np.maximum(np.sqrt(self.omega2[: self.size]), 1.0)


@dataclass(frozen=True, slots=True)
class ReducedModes:
    """Damped roots of the reduced model at one operating point.

    Attributes
    ----------
    eigenvalues : ndarray (k,) complex
        Roots lambda [rad/s] with Im >= 0 (complex pairs once, every real root), by |lambda|.
    shapes : ndarray (m, k) complex
        Their displacement shapes in modal coordinates, unit 2-norm (mass-normalized in physical terms).
    paired : ndarray (m,) int
        Root index paired with each basis mode (by shape).
    mac : ndarray (m,)
        MAC between each basis mode and its paired root [-].
    tolerance : float
        Round-off bound on the real parts [rad/s] (:func:`locodrive.analysis.eigen.root_tolerance`).
    resolvent : BasisResolvent or None
        The uncorrected eigenpairs as an expansion of the basis' dynamic compliance, for the gear forces
        (:mod:`locodrive.studies.forces`); None for an undamped free motion (a defective root 0).
    """

    eigenvalues: Complex
    shapes: Complex
    paired: NDArray[np.int_]
    mac: Array
    tolerance: float = 0.0
    resolvent: BasisResolvent | None = None

    @property
    def mode_eigenvalues(self) -> Complex:
        """The paired root of each basis mode (m,) [rad/s]."""
        return self.eigenvalues[self.paired]

    def max_real_part(self) -> tuple[float, int]:
        """Largest real part over all roots except the rigid-body root 0 [rad/s], and its mode (1-based).

        The mode is the basis mode paired with that root or, for the second real root of an overdamped
        mode, the basis mode whose shape it resembles most.
        """
        lam = self.eigenvalues
        candidates = np.flatnonzero(lam != 0.0)
        if candidates.size == 0:
            return -np.inf, 0
        root = int(candidates[np.argmax(lam.real[candidates])])
        owners = np.flatnonzero(self.paired == root)
        mode = int(owners[0]) if owners.size else int(np.argmax(np.abs(self.shapes[:, root])))
        return float(lam.real[root]), mode + 1


@dataclass(frozen=True, slots=True)
class ReducedPoint:
    """Everything a study records at one operating point (reported modes only).

    Attributes
    ----------
    eigenvalues : ndarray (report,) complex
        Damped root paired with each reported mode [rad/s].
    mac : ndarray (report,)
        Pairing MAC [-].
    f_conservative_hz : ndarray (report,)
        Conservative frequencies [Hz].
    gear_force : ndarray (K,) complex
        Gear-mesh force amplitude per harmonic [N].
    max_real_part_hz : float
        Largest alpha over all roots except the rigid-body root 0 [Hz]; unstable above the tolerance.
    unstable_mode : int
        Mode (1-based) owning that root.
    state : OperatingState
        Speeds, adhesion values and torques at the point.
    nominal_torque : float
        M0 [N m].
    harmonics : Harmonics or None
        The pulsation harmonics at the point (frequencies, f_c, f_1) the gear forces belong to.
    real_part_tolerance_hz : float
        Round-off bound on the real parts [Hz]: the point is unstable only if ``max_real_part_hz``
        exceeds it (:func:`locodrive.studies.roots.is_unstable`).
    """

    eigenvalues: Complex
    mac: Array
    f_conservative_hz: Array
    gear_force: Complex
    max_real_part_hz: float
    unstable_mode: int
    state: OperatingState
    nominal_torque: float
    harmonics: Harmonics | None = None
    real_part_tolerance_hz: float = 0.0


def _split_damping(drive: DriveSystem) -> tuple[Array, Array]:
    """``B = B_0 + b B_w``: all but adhesion (motor, structural damping) and a unit damper per wheel."""
    lin = drive.system
    rest = [c for c in lin.components if c.group != ADHESION]
    b0 = linear_system(rest, lin.dofs).damping
    bw = linear_system(adhesion_components(drive.structure.layout, 1.0), lin.dofs).damping
    return b0, bw


def report_count(frequencies_hz: Array, limit_hz: float = LIMIT_HZ) -> int:
    """Number of conservative modes below ``limit_hz`` (the rigid-body mode included)."""
    return int(np.count_nonzero(np.asarray(frequencies_hz) < limit_hz))


def reduced_drive(
    model: DriveModel | DriveStructure,
    limit_hz: float = LIMIT_HZ,
    basis_hz: float | None = None,
    report: int | None = None,
    damping: DampingChoice | str | None = None,
) -> ReducedDrive:
    """Build the modal model of a drive for fast evaluation (once per M and K; any operating point).

    Parameters
    ----------
    model : DriveModel or DriveStructure
        The drive.
    limit_hz : float
        Report limit [Hz]: modes below it are reported and meet the error bound.
    basis_hz : float, optional
        Cutoff of the eigen-solution's basis [Hz], default ``1.05 limit_hz``; at least ``report + 3``
        modes are kept.
    report : int, optional
        Number of reported modes (default: those below ``limit_hz``); fixed across model variants.
    damping : DampingChoice or {"structural", "paper"}, optional
        The damping (default: what the model carries, :func:`locodrive.drive.system.apply_damping`).

    Returns
    -------
    ReducedDrive

    Raises
    ------
    ModelError
        If the limits are not positive or the basis cutoff lies below the report limit.
    """
    if not limit_hz > 0:
        raise ModelError("limit_hz", limit_hz, "a report limit > 0 Hz")
    basis_hz = BASIS_FACTOR * limit_hz if basis_hz is None else basis_hz
    if not basis_hz >= limit_hz:
        raise ModelError("basis_hz", basis_hz, f"a basis cutoff >= the report limit {limit_hz:g} Hz")
    structure = model if isinstance(model, DriveStructure) else drive_structure(model)
    model = structure.model
    drive = drive_system(structure, None, damping)
    structure, base = drive.structure, drive.system
    cons = conservative_modes(base)
    f, n = cons.frequencies_hz, base.size
    report = report_count(f, limit_hz) if report is None else report
    size = min(max(report_count(f, basis_hz), report + 3), n)
    phi = cons.shapes
    b0, bw = _split_damping(drive)
    wheels = phi.T @ bw @ phi
    mesh_comp = base.component(MESH)
    return ReducedDrive(
        model=structure.model,
        frequencies_hz=f,
        omega2=np.maximum(cons.eigenvalues, 0.0),
        gyroscopic=phi.T @ base.gyroscopic @ phi,
        damping=phi.T @ b0 @ phi,
        wheels=wheels,
        wheel_factor=_psd_factor(wheels),
        torque=phi.T @ _torque_vector(structure),
        mesh=phi.T @ base.deformation_vector(MESH)[0],
        mesh_spring=float(mesh_comp.spring[0, 0]),  # type: ignore[index]
        mesh_dashpot=0.0 if mesh_comp.dashpot is None else float(mesh_comp.dashpot[0, 0]),
        size=size,
        report=report,
        limit_hz=float(limit_hz),
        rigid=cons.rigid,
        flank=structure.flank,
        damping_label=drive.damping_label,
    )


def _psd_factor(matrix: Array, cut: float = 1e-13) -> Array:
    """``L`` (n, q) with ``matrix = L L^T`` for a positive semi-definite matrix of low rank q."""
    values, vectors = np.linalg.eigh(matrix)
    keep = values > cut * max(values.max(initial=0.0), 1e-300)
    return vectors[:, keep] * np.sqrt(values[keep])


def _torque_vector(structure: DriveStructure) -> Array:
    """Generalized force of a unit air-gap torque (as ``analysis.response.air_gap_torque_vector``)."""
    twists = air_gap_twists(structure.model, structure.layout)
    vector = np.zeros(len(structure.dofs))
    for twist in twists:
        vector[list(twist.dofs)] += twist.matrix[0] / len(twists)
    return vector


def velocity_matrix(
    reduced: ReducedDrive, rotor_speed: float, adhesion_damping: float, size: int | None = None
) -> Array:
    """``C = omega_0 G_r + B_0r + b B_wr`` over the first ``size`` modes (default: all)."""
    s = slice(0, reduced.omega2.size if size is None else size)
    return (
        rotor_speed * reduced.gyroscopic[s, s]
        + reduced.damping[s, s]
        + adhesion_damping * reduced.wheels[s, s]
    )


def pair_by_shape(shapes: Complex, eigenvalues: Complex, omega: Array) -> tuple[NDArray[np.int_], Array]:
    """Pair basis modes with roots: maximal MAC in modal coordinates, optimal assignment.

    Parameters
    ----------
    shapes : ndarray (m, k) or (P, m, k) complex
        Root shapes in modal coordinates, unit 2-norm columns (of P points).
    eigenvalues : ndarray (k,) or (P, k) complex
        Roots [rad/s].
    omega : ndarray (m,)
        Conservative angular frequencies [rad/s].

    Returns
    -------
    paired : ndarray (m,) or (P, m) int
    mac : ndarray (m,) or (P, m)
    """
    single = shapes.ndim == 2
    shapes, eigenvalues = np.atleast_3d(shapes.T).T, np.atleast_2d(eigenvalues)  # (P, m, k), (P, k)
    mac = np.abs(shapes) ** 2
    w_c, w_d = omega[None, :, None], np.abs(eigenvalues)[:, None, :]
    cost = 1.0 - mac + _FREQUENCY_WEIGHT * np.abs(w_d - w_c) / (w_c + w_d + 2.0 * np.pi)
    paired = np.zeros((shapes.shape[0], omega.size), dtype=int)
    for i, point_cost in enumerate(cost):
        rows, cols = optimal_assignment(point_cost)
        paired[i, rows] = cols
    macs = np.take_along_axis(mac, paired[:, :, None], axis=2)[:, :, 0]
    return (paired[0], macs[0]) if single else (paired, macs)


def _eig_displacements(a: Array, m: int, free: int = 0) -> tuple[Complex, Complex, Complex, float]:
    """All eigenvalues of ``a`` (2m x 2m), the displacement parts of its right and left eigenvectors.

    The first ``free`` states are the free motions' positions (exact zero roots, deflated by
    :func:`locodrive.analysis.eigen.first_order_eigen`, one implementation with the full model).  Of a
    left eigenvector ``(w_1, w_2)`` of the balanced form (``w^H a = lambda w^H``), ``conj(w_2)`` is the
    left vector y of the quadratic problem (``y^T (lambda^2 I + lambda C + Lambda) = 0``), returned scaled so
    that the whole left vector times the whole right vector is 1 (the scaling
    :class:`~locodrive.studies.forces.BasisResolvent` needs; zero for the deflated states).  The tolerance
    returned is that of a well-conditioned root (the bound the studies have always used: one value per
    point).
    """
    eig = first_order_eigen(a, free, left=True)
    condition = eig.reciprocal_condition
    well_conditioned = eig.tolerance if condition is None else eig.tolerance * condition
    left = eig.left_vectors
    assert left is not None  # left=True
    norm = np.einsum("ij,ij->j", left.conj(), eig.vectors)  # 0 for the deflated free motions
    with np.errstate(divide="ignore", invalid="ignore"):
        scaled = np.where(norm != 0.0, left[m:].conj() / norm, 0.0)
    return eig.eigenvalues, eig.vectors[:m], scaled, float(np.max(well_conditioned, initial=0.0))


def refine_roots(
    reduced: ReducedDrive, coefficients: Array, roots: Complex, right: Complex, left: Complex
) -> Complex:
    """Correct the reduced model's roots for the velocity coupling to the truncated modes (one Newton step).

    In all n conservative modes the roots solve ``T(lambda) q = 0``, ``T = lambda^2 I + lambda C + Lambda``.
    Eliminating the truncated modes t leaves the nonlinear problem of the basis modes r
    ``S(lambda) = T_rr(lambda) - lambda^2 C_rt T_tt(lambda)^-1 C_tr``; the reduced model keeps only
    ``T_rr``.  One Newton step on ``y^T S(lambda) x = 0`` from a root lambda of ``T_rr`` with its right
    and left vectors x, y gives ``lambda + lambda^2 (y^T C_rt T_tt^-1 C_tr x) / (y^T (2 lambda I + C_rr) x)``
    (the derivative of the coupling term is of second order and left out), with ``T_tt`` by its diagonal:
    the error falls from O(|C_rt|^2 / omega_t^2) to its square (measured on the 109E: from 8e-5 to
    below 1e-7, ``tests/studies``).  Free-motion roots (0) stay exactly 0.

    The left vectors come scaled so that the whole left vector of the balanced first-order form times the
    whole right vector is 1 (:func:`_eig_displacements`, :func:`locodrive.studies.lowrank._left_vectors`).
    For the linearization of ``T`` that product is ``y^T (2 lambda I + C_rr) x`` (with
    ``w_1 = -S^-1 Lambda y / lambda`` and ``y^T T_rr(lambda) x = 0``), so the Newton slope is 1; a free
    motion's zero root has a zero left vector and stays 0.

    Parameters
    ----------
    reduced : ReducedDrive
    coefficients : ndarray (P, 3)
        ``(omega_0 [rad/s], 1, b [N m s/rad])`` of each point: ``C = omega_0 G + B_0 + b B_w``
        (:func:`velocity_matrix`).
    roots : ndarray (P, k) complex
        Roots of the reduced model [rad/s].
    right, left : ndarray (P, m, k) complex
        Their right and left displacement vectors in the m basis modes, scaled as above.

    Returns
    -------
    ndarray (P, k) complex
        The corrected roots [rad/s].
    """
    p, m, k = right.shape
    r, t = slice(0, m), slice(m, None)
    if reduced.omega2.size == m:
        return roots
    parts = np.stack([reduced.gyroscopic, reduced.damping, reduced.wheels]).reshape(3, -1)
    c = (coefficients @ parts).reshape(p, reduced.omega2.size, reduced.omega2.size)  # C of each point

    def times(block: Array, z: Complex) -> Complex:
        """``block[p] @ z[p]`` for real blocks (P, a, b) and complex z (P, b, k): two real products."""
        both = block @ np.concatenate([z.real, z.imag], axis=2)
        return both[:, :, :k] + 1j * both[:, :, k:]

    lam2 = roots * roots
    c_tt = np.diagonal(c, axis1=1, axis2=2)[:, t]  # (P, t)
    d_t = lam2[:, None, :] + roots[:, None, :] * c_tt[:, :, None] + reduced.omega2[None, t, None]
    to_t = times(c[:, t, r], right)  # C_tr x (P, t, k)
    from_t = times(c[:, r, t].transpose(0, 2, 1), left)  # C_rt^T y (P, t, k)
    coupling = np.einsum("ptk,ptk->pk", from_t, to_t / d_t)
    return roots + lam2 * coupling  # the slope y^T (2 lambda + C_rr) x is 1 (see above)


def velocity_coefficients(rotor_speed: float | Array, adhesion_damping: float | Array) -> Array:
    """``(omega_0, 1, b)``: the coefficients of ``(G, B_0, B_w)`` in C (:func:`velocity_matrix`).

    Scalars give shape (3,), arrays of P points (P, 3).
    """
    spin = np.asarray(rotor_speed, dtype=float)
    b = np.broadcast_to(np.asarray(adhesion_damping, dtype=float), spin.shape)
    return np.stack([spin, np.ones_like(spin), b], axis=-1)


def first_order_matrix(reduced: ReducedDrive, velocity: Array) -> Array:
    """The balanced first-order matrix ``[[0, S], [-Lambda S^-1, -C]]`` (2m x 2m) of the basis modes.

    ``velocity`` is C over at least the m basis modes (:func:`velocity_matrix`); its first m are used.
    """
    m, scale = reduced.size, reduced.scale
    a = np.zeros((2 * m, 2 * m))
    a[:m, m:] = np.diag(scale)
    a[m:, :m] = -np.diag(reduced.omega2[:m] / scale)
    a[m:, m:] = -velocity[:m, :m]
    return a


def reduced_modes(reduced: ReducedDrive, rotor_speed: float, adhesion_damping: float) -> ReducedModes:
    """Damped roots and shapes of the reduced model at spin speed omega_0 [rad/s] and adhesion b [N m s/rad].

    The roots of the m basis modes are corrected for the coupling to the truncated modes
    (:func:`refine_roots`); the shapes are those of the basis modes.

    Parameters
    ----------
    reduced : ReducedDrive
    rotor_speed : float
        omega_0 [rad/s].
    adhesion_damping : float
        b per wheel [N m s/rad] (negative beyond the adhesion maximum).

    Returns
    -------
    ReducedModes
    """
    c = velocity_matrix(reduced, rotor_speed, adhesion_damping, reduced.size)
    lam, top, left, tolerance = _eig_displacements(
        first_order_matrix(reduced, c), reduced.size, reduced.rigid
    )
    coefficients = velocity_coefficients(rotor_speed, adhesion_damping)[None]
    return modes_from_roots(reduced, coefficients, lam[None], top[None], left[None], [tolerance])[0]


def modes_from_roots(
    reduced: ReducedDrive,
    coefficients: Array,
    lam: Complex,
    top: Complex,
    left: Complex,
    tolerance: Sequence[float],
) -> list[ReducedModes]:
    """Roots and shapes as a study reports them, from eigenpairs of the balanced first-order matrix.

    Several points at once (the expensive products of :func:`refine_roots` are shared); each point's
    roots must number the same k.

    Parameters
    ----------
    reduced : ReducedDrive
    coefficients : ndarray (P, 3)
        ``(omega_0, 1, b)`` of each point (:func:`velocity_coefficients`).
    lam : ndarray (P, k) complex
        Eigenvalues [rad/s]: all 2m, or at least every real one and one of each complex pair.
    top : ndarray (P, m, k) complex
        The first m rows (``S eta``) of their right eigenvectors.
    left : ndarray (P, m, k) complex
        The displacement parts of their left vectors (``conj(w_2)``, scaled as
        :func:`_eig_displacements` returns them).
    tolerance : sequence of float
        Round-off bound on the real parts [rad/s] of each point.

    Returns
    -------
    list of ReducedModes
        Corrected roots with Im >= 0 by |lambda|, shapes in modal coordinates (unit 2-norm), pairing by
        shape.
    """
    shapes = top / reduced.scale[None, :, None]
    corrected = refine_roots(reduced, coefficients, lam, shapes, left)
    omega = np.sqrt(reduced.omega2[: reduced.size])
    real = np.abs(corrected.imag) <= REAL_ROOT_TOLERANCE * np.maximum(np.abs(corrected), 1.0)
    keep = real | (corrected.imag > 0)
    if keep.all():  # one of each pair already (tracked lines): all points at once
        points = [(np.where(real, corrected.real + 0j, corrected), shapes)]
    else:
        points = [
            (
                np.where(real[i], corrected[i].real + 0j, corrected[i])[None, keep[i]],
                shapes[i][None][:, :, keep[i]],
            )
            for i in range(corrected.shape[0])
        ]
    out = []
    for roots, vectors in points:
        vectors = vectors / np.linalg.norm(vectors, axis=1, keepdims=True)
        order = np.argsort(np.abs(roots), axis=1, kind="stable")
        roots = np.take_along_axis(roots, order, axis=1)
        vectors = np.take_along_axis(vectors, order[:, None, :], axis=2)
        paired, mac = pair_by_shape(vectors, roots, omega)
        for j in range(roots.shape[0]):
            i = len(out)
            out.append(
                ReducedModes(
                    eigenvalues=roots[j],
                    shapes=vectors[j],
                    paired=paired[j],
                    mac=mac[j],
                    tolerance=float(tolerance[i]),
                    resolvent=basis_resolvent(reduced, lam[i], shapes[i], left[i]),
                )
            )
    return out


def basis_resolvent(
    reduced: ReducedDrive, lam: Complex, shapes: Complex, left: Complex
) -> BasisResolvent | None:
    """The uncorrected eigenpairs of the basis as :class:`~locodrive.studies.forces.BasisResolvent`.

    ``lam`` holds the free motions' zero roots (their left vectors are 0) and either all other roots or one
    of each complex pair; ``left`` is scaled as :func:`_eig_displacements` returns it.  None if more roots
    are exactly 0 than there are free motions (an undamped free motion: a defective root).
    """
    zero = lam == 0.0
    if np.count_nonzero(zero) > reduced.rigid:
        return None
    real = np.abs(lam.imag) <= REAL_ROOT_TOLERANCE * np.maximum(np.abs(lam), 1.0)
    keep = np.flatnonzero(~zero & (real | (lam.imag > 0)))
    if keep.size and keep[-1] - keep[0] + 1 == keep.size:  # one block (the tracked roots): views
        keep = slice(int(keep[0]), int(keep[-1]) + 1)
    return BasisResolvent(
        roots=np.where(real, lam.real + 0j, lam)[keep],
        right=shapes[:, keep],
        left=left[:, keep],
        real=real[keep],
        free=reduced.rigid,
    )


def gear_force(
    reduced: ReducedDrive,
    rotor_speed: float,
    adhesion_damping: float,
    nominal_torque: float,
    harmonics: Harmonics | None = None,
    modes: ReducedModes | None = None,
) -> Complex:
    """Gear-mesh force amplitudes [N] of the model's pulsation harmonics (eq. 22, 27) on all n modes.

    Solved by :mod:`locodrive.studies.forces`: the basis modes' eigenpairs invert their block, a
    block Gauss-Seidel iteration couples all truncated modes; nothing is truncated.

    Parameters
    ----------
    reduced : ReducedDrive
    rotor_speed : float
        omega_0 [rad/s].
    adhesion_damping : float
        b per wheel [N m s/rad].
    nominal_torque : float
        M0 [N m] that the relative amplitudes of the harmonics scale.
    harmonics : Harmonics, optional
        The pulsation harmonics at the operating point (:func:`locodrive.drive.excitation.harmonics_at`);
        default: the model's, at the rotor speed given and the model's own vehicle speed.
    modes : ReducedModes, optional
        The point's modes (:func:`reduced_modes`), if already solved.

    Returns
    -------
    ndarray (K,) complex
    """
    if harmonics is None:
        model = reduced.model
        speed = model.operating_point.speed
        harmonics = excitation_harmonics(model.excitation, speed, rotor_speed / (2.0 * np.pi))
    if modes is None:
        modes = reduced_modes(reduced, rotor_speed, adhesion_damping)
    forces, _ = gear_forces(
        reduced,
        [modes],
        np.array([rotor_speed]),
        np.array([adhesion_damping]),
        harmonics.frequencies_hz[None, :],
        harmonics.torque_amplitudes(nominal_torque)[None, :],
    )
    return forces[0]


def gear_forces(
    reduced: ReducedDrive,
    modes: Sequence[ReducedModes],
    rotor_speeds: Array,
    adhesion_dampings: Array,
    frequencies_hz: Array,
    torque_amplitudes: Array,
) -> tuple[Complex, int]:
    """Gear-mesh force amplitudes [N] at many operating points at once (:func:`gear_force` of each).

    Parameters
    ----------
    reduced : ReducedDrive
    modes : sequence of ReducedModes
        The points' modes (their resolvents precondition the solve).
    rotor_speeds, adhesion_dampings : ndarray (P,)
        omega_0 [rad/s] and b per wheel [N m s/rad] of each point.
    frequencies_hz : ndarray (P, K)
        The harmonics' frequencies at each point [Hz].
    torque_amplitudes : ndarray (P, K)
        Their air-gap torque amplitudes [N m] (``Harmonics.torque_amplitudes``).

    Returns
    -------
    forces : ndarray (P, K) complex
    direct : int
        Points solved by direct LU instead (:func:`locodrive.studies.forces.mesh_forces`).

    Raises
    ------
    AnalysisError
        If a harmonic coincides with an undamped natural frequency (singular dynamic stiffness).
    """
    w = 2.0 * np.pi * np.atleast_2d(frequencies_hz)
    coefficients = velocity_coefficients(rotor_speeds, adhesion_dampings)
    transfer, direct = mesh_forces(
        reduced.omega2,
        (reduced.gyroscopic, reduced.damping),
        reduced.wheel_factor,
        coefficients,
        reduced.torque,
        reduced.mesh,
        [m.resolvent for m in modes],
        w,
    )
    eta = np.atleast_2d(torque_amplitudes)
    return eta * (reduced.mesh_spring + 1j * w * reduced.mesh_dashpot) * transfer, direct


def evaluate(reduced: ReducedDrive, model: DriveModel, point: OperatingPoint) -> ReducedPoint:
    """Damped modes, stability margin and gear forces at one operating point.

    Parameters
    ----------
    reduced : ReducedDrive
        Basis of the model's M and K.
    model : DriveModel
        The model supplying the creep law, wheel radius and excitation (same M and K as ``reduced``; see
        :func:`locodrive.studies.conditions.operating_model` for rail condition and wheel radius).
    point : OperatingPoint
        s0 [-], v [m/s], N0 [N].

    Returns
    -------
    ReducedPoint
    """
    return evaluate_points(reduced, model, [point])[0]


def evaluate_points(
    reduced: ReducedDrive, model: DriveModel, points: Sequence[OperatingPoint]
) -> list[ReducedPoint]:
    """:func:`evaluate` at many points: one eigen-solution per point, the gear forces of all in one batch."""
    states = [checked_state(reduced, model, p) for p in points]
    modes = [reduced_modes(reduced, s.rotor_speed, s.adhesion_damping) for s in states]
    return point_results(reduced, model, states, modes)


def point_results(
    reduced: ReducedDrive,
    model: DriveModel,
    states: Sequence[OperatingState],
    modes: Sequence[ReducedModes],
) -> list[ReducedPoint]:
    """What a study records at operating states whose modes are known; the gear forces in one batch."""
    torques = [nominal_torque_value(model, s) for s in states]
    harmonics = [harmonics_at(model, s) for s in states]
    forces, _ = gear_forces(
        reduced,
        modes,
        np.array([s.rotor_speed for s in states]),
        np.array([s.adhesion_damping for s in states]),
        np.array([h.frequencies_hz for h in harmonics]),
        np.array([h.torque_amplitudes(m0) for h, m0 in zip(harmonics, torques, strict=True)]),
    )
    return [
        point_result(reduced, state, mode, m0, harmonic, force)
        for state, mode, m0, harmonic, force in zip(states, modes, torques, harmonics, forces, strict=True)
    ]


def checked_state(reduced: ReducedDrive, model: DriveModel, point: OperatingPoint) -> OperatingState:
    """The operating state at ``point``, checked to load the gear flank the reduced model was built for.

    Raises
    ------
    ModelError
        If the torque sign (traction s0 > 0, braking s0 < 0) differs from the reduced model's.
    """
    state = operating_state(model, point)
    if operating_flank(model, state) != reduced.flank:
        raise ModelError(
            "creepage",
            point.creepage,
            "a creepage of the torque sign the reduced model was built for (the loaded gear flank changes "
            "between traction s0 > 0 and braking s0 < 0: study them separately)",
        )
    return state


def point_result(
    reduced: ReducedDrive,
    state: OperatingState,
    modes: ReducedModes,
    nominal_torque: float,
    harmonics: Harmonics,
    force: Complex,
) -> ReducedPoint:
    """What a study records at an operating state whose roots and gear forces are known."""
    alpha, mode = modes.max_real_part()
    n = reduced.report
    return ReducedPoint(
        eigenvalues=modes.mode_eigenvalues[:n],
        mac=modes.mac[:n],
        f_conservative_hz=reduced.frequencies_hz[:n],
        gear_force=force,
        harmonics=harmonics,
        max_real_part_hz=alpha / (2.0 * np.pi),
        unstable_mode=mode,
        state=state,
        nominal_torque=nominal_torque,
        real_part_tolerance_hz=modes.tolerance / (2.0 * np.pi),
    )
