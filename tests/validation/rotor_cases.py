"""Shared helpers for the rotor validation tests: model builders and a damped modal solver.

Equations of motion ``M q'' + (Omega G + B) q' + K q = 0`` (G per unit spin speed, spin about +x).  The
damped problem is solved in first-order form ``A z = lambda Bm z`` with ``z = (q, q')``,
``A = [[0, I], [-K, -(Omega G + B)]]`` and ``Bm = [[I, 0], [0, M]]`` (no explicit inverse), keeping the
eigenvalues with ``Im lambda > 0`` (one per conjugate pair; the damped natural frequency is
``Im lambda``).

Modes are classified by the fraction of their kinetic-energy norm ``Re(v_c^H M_cc v_c)`` carried by the
lateral (v, w, theta, psi), axial (u) and torsional (phi) coordinates of the 6-DOF shaft nodes.  The
shaft element, discs and translational bearings do not couple these classes, so a mode's fraction is
~1 in one class and ~0 in the others.

Whirl sense at a node: with x the spin axis, the orbit of ``v(t) = Re(V_v e^{i w t})``,
``w(t) = Re(V_w e^{i w t})`` turns from +y towards +z (the spin's sense, forward whirl) when the mean of
``v w' - w v'`` is positive.  For phasors this mean is ``w Im(V_v conj(V_w))``, so

    forward  <=>  Im(V_v * conj(V_w)) > 0    (check: v = cos wt, w = sin wt gives V_v = 1, V_w = -i).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import scipy.linalg as sl

from locodrive.assembly import Matrices, assemble
from locodrive.component import Component, coupling
from locodrive.couplings import rotor_bearing
from locodrive.elements import beam_matrices, circular_section, disc_matrices

RPM = 2.0 * math.pi / 60.0
HZ = 2.0 * math.pi

# Friswell et al. (2010) Examples 5.9.x steel (benchmarks.md sec. 1.1).
E_STEEL = 211e9
G_STEEL = 81.2e9
RHO_STEEL = 7810.0

# Coordinate class of each of the six node DOFs (u, v, w, phi, theta, psi).
NODE_CLASSES = ("axial", "lateral", "lateral", "torsion", "lateral", "lateral")


def node_dofs(node: int) -> tuple[int, ...]:
    """Global indices (u, v, w, phi, theta, psi) of a shaft node numbered from 0."""
    return tuple(range(6 * node, 6 * node + 6))


def bored_disc(outer: float, width: float, bore: float = 0.05, density: float = RHO_STEEL):
    """Mass, polar and diametral inertia of a disc with a bore (benchmarks.md sec. 1.1 formulas)."""
    mass = density * math.pi * width * (outer**2 - bore**2) / 4.0
    polar = mass * (outer**2 + bore**2) / 8.0
    diametral = polar / 2.0 + mass * width**2 / 12.0
    return mass, polar, diametral


def shaft(
    n_elements: int,
    length: float,
    outer: float,
    inner: float = 0.0,
    youngs_modulus: float = E_STEEL,
    shear_modulus: float = G_STEEL,
    density: float = RHO_STEEL,
    **section_options: bool,
) -> list[Component]:
    """A uniform shaft of equal elements, nodes 0..n_elements."""
    section = circular_section(
        outer_diameter=outer,
        inner_diameter=inner,
        youngs_modulus=youngs_modulus,
        shear_modulus=shear_modulus,
        density=density,
        **section_options,
    )
    m, k, g = beam_matrices(length / n_elements, section)
    return [
        Component(
            name=f"element {e}",
            group="shaft",
            dofs=tuple(range(6 * e, 6 * e + 12)),
            mass=m,
            stiffness=k,
            gyroscopic=g,
        )
        for e in range(n_elements)
    ]


def disc(node: int, mass: float, polar: float, diametral: float) -> Component:
    """A rigid disc at a shaft node."""
    m, g = disc_matrices(mass, polar, diametral)
    return Component(name=f"disc n{node}", group="disc", dofs=node_dofs(node), mass=m, gyroscopic=g)


def bearing(node: int, k_y: float, k_z: float, c_y: float = 0.0, c_z: float = 0.0) -> Component:
    """A short bearing to the ground acting on the translations v (y) and w (z) only."""
    damping = None if c_y == 0.0 and c_z == 0.0 else (0.0, c_y, c_z)
    return rotor_bearing(f"bearing n{node}", node_dofs(node), (0.0, k_y, k_z), damping=damping)


def full_bearing(node: int, stiffness) -> Component:
    """A bearing to the ground with a full 2 x 2 stiffness on the (v, w) deflection of a node."""
    dofs = node_dofs(node)[1:3]
    return coupling(f"bearing n{node}", "bearings", dofs, np.eye(2), np.asarray(stiffness, dtype=float))


def friswell_discs() -> list[Component]:
    """The two discs of Friswell Examples 5.9.1-5.9.5 at nodes 2 and 4 (bore 0.05 m)."""
    return [disc(2, *bored_disc(0.28, 0.07)), disc(4, *bored_disc(0.35, 0.07))]


def size_of(components: list[Component]) -> int:
    return 1 + max(max(c.dofs) for c in components)


@dataclass(frozen=True)
class Modes:
    """Damped modes with ``Im lambda > 0``, sorted by ``Im lambda``."""

    eigenvalues: np.ndarray  # complex (k,)
    shapes: np.ndarray  # complex (n, k), displacement part
    fractions: dict[str, np.ndarray]  # kinetic-energy fraction per coordinate class

    @property
    def frequencies(self) -> np.ndarray:
        """Damped natural frequencies Im(lambda) [rad/s]."""
        return self.eigenvalues.imag

    def select(self, cls: str, threshold: float = 0.99) -> Modes:
        keep = self.fractions[cls] > threshold
        return Modes(
            self.eigenvalues[keep], self.shapes[:, keep], {c: f[keep] for c, f in self.fractions.items()}
        )


def dof_classes(size: int) -> np.ndarray:
    """Class of every coordinate of a model made only of 6-DOF shaft nodes."""
    return np.array([NODE_CLASSES[i % 6] for i in range(size)])


def damped_modes(mats: Matrices, speed: float = 0.0, classes: np.ndarray | None = None) -> Modes:
    """Eigenvalues of the first-order form at spin speed ``speed`` [rad/s]."""
    n = mats.size
    eye, zero = np.eye(n), np.zeros((n, n))
    a = np.block([[zero, eye], [-mats.stiffness, -(speed * mats.gyroscopic + mats.damping)]])
    b = np.block([[eye, zero], [zero, mats.mass]])
    lam, vec = sl.eig(a, b)
    finite = np.isfinite(lam)
    lam, vec = lam[finite], vec[:n, finite]
    scale = np.abs(lam).max()
    keep = lam.imag > 1e-7 * scale
    lam, vec = lam[keep], vec[:, keep]
    order = np.argsort(lam.imag)
    lam, vec = lam[order], vec[:, order]
    classes = dof_classes(n) if classes is None else classes
    energies = {}
    for cls in np.unique(classes):
        idx = np.flatnonzero(classes == cls)
        sub = vec[idx]
        energies[str(cls)] = np.real(np.einsum("ik,ij,jk->k", sub.conj(), mats.mass[np.ix_(idx, idx)], sub))
    total = sum(energies.values())
    return Modes(lam, vec, {c: e / total for c, e in energies.items()})


def lateral_modes(components: list[Component], speed: float = 0.0) -> Modes:
    """Lateral damped modes of a model made only of 6-DOF shaft nodes."""
    mats = assemble(components, size_of(components))
    return damped_modes(mats, speed).select("lateral")


def whirl_sense(shape: np.ndarray, node: int) -> int:
    """+1 for forward whirl (orbit from +y towards +z, the spin's sense about +x), -1 for backward."""
    v, w = shape[6 * node + 1], shape[6 * node + 2]
    cross = float(np.imag(v * np.conj(w)))
    return 1 if cross > 0 else -1


def lateral_frequencies(mats: Matrices, speed: float = 0.0, classes: np.ndarray | None = None) -> np.ndarray:
    """Lateral natural frequencies [rad/s] from the lateral coordinates alone (fast path for big meshes).

    Valid because the lateral coordinates are uncoupled from the others in every matrix, which is
    checked here.  Undamped at zero speed: ``eigh(K, M)``; otherwise the first-order form, eigenvalues
    only, ``Im lambda > 0``.
    """
    classes = dof_classes(mats.size) if classes is None else classes
    lat = np.flatnonzero(classes == "lateral")
    other = np.flatnonzero(classes != "lateral")
    blocks = (mats.mass, mats.stiffness, mats.damping, mats.gyroscopic)
    for x in blocks:
        assert not np.any(x[np.ix_(lat, other)]), "lateral coordinates are coupled to others"
    m, k, c, g = (x[np.ix_(lat, lat)] for x in blocks)
    if speed == 0.0 and not np.any(c):
        return np.sqrt(np.abs(sl.eigh(k, m, eigvals_only=True)))
    n = lat.size
    eye, zero = np.eye(n), np.zeros((n, n))
    lam = sl.eigvals(np.block([[zero, eye], [-k, -(speed * g + c)]]), np.block([[eye, zero], [zero, m]]))
    lam = lam[np.isfinite(lam)]
    return np.sort(lam.imag[lam.imag > 1e-7 * np.abs(lam).max()])
