"""3D Timoshenko shaft element with 6 DOF per node: axial, two bendings, torsion.

DOF order of the 12 x 12 element matrices: node a ``(u, v, w, phi, theta, psi)``, then node b, with u the
axial translation along the element's x axis, v, w the translations along y, z, phi the torsion about x and
theta, psi the rotations about y and z (right-hand rule; the paper's Tab. 1 order).  In the x-y plane the
slope is dv/dx = psi, in the x-z plane dw/dx = -theta (Euler-Bernoulli limit).

Bending uses the interdependent (exact) Timoshenko interpolation with ``Phi = 12 E I / (kappa G A L^2)``
(Friswell, Penny, Garvey & Lees, *Dynamics of Rotating Machines*, CUP 2010, sec. 5.4; Reddy 1997, Comm.
Numer. Meth. Eng. 13:495), integrated exactly by Gauss-Legendre quadrature:

- consistent mass  ``rho A int N_w^T N_w + rho I int N_b^T N_b``  (translation and rotary inertia),
- stiffness        ``E I int N_b'^T N_b' + kappa G A int (N_w' - N_b)^T (N_w' - N_b)``,
- gyroscopic       ``rho I_p int (N_theta^T N_psi - N_psi^T N_theta)`` per unit spin speed about +x,
  the distributed form of a disc's ``I_p Omega`` coupling (Friswell et al. eq. 5.100).

Axial and torsional parts are linear bar elements with consistent mass.  Used by the motor rotor
(:mod:`locodrive.drive.build`) and the copper-bar cage that ties the short-circuit rings to the packet.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import numpy as np

from ..component import Array
from ..errors import ModelError

_GAUSS_X, _GAUSS_W = np.polynomial.legendre.leggauss(6)
_XI = 0.5 * (_GAUSS_X + 1.0)  # points on [0, 1]
_WEIGHT = 0.5 * _GAUSS_W

# Indices of the planar sub-problems inside the 12-DOF element.
_AXIAL = (0, 6)
_TORSION = (3, 9)
_PLANE_V = (1, 5, 7, 11)  # (v, psi) with slope dv/dx = psi
_PLANE_W = (2, 4, 8, 10)  # (w, theta) with slope dw/dx = -theta
_SIGN_W = np.diag([1.0, -1.0, 1.0, -1.0])


@dataclass(frozen=True, slots=True, kw_only=True)
class BeamSection:
    """Section properties of a shaft element (per unit length, SI).

    Attributes
    ----------
    axial_rigidity : float
        E A [N].
    bending_rigidity : float
        E I [N m^2], the same in both planes.
    torsional_rigidity : float
        G J [N m^2].
    shear_rigidity : float
        kappa G A [N]; ``math.inf`` for Euler-Bernoulli (no shear deformation).
    mass_per_length : float
        rho A [kg/m].
    rotary_inertia_per_length : float
        rho I, diametral [kg m]; 0 neglects rotary inertia.
    polar_inertia_per_length : float
        rho I_p [kg m] (torsional inertia and gyroscopic effect).
    """

    axial_rigidity: float
    bending_rigidity: float
    torsional_rigidity: float
    shear_rigidity: float
    mass_per_length: float
    rotary_inertia_per_length: float
    polar_inertia_per_length: float

    def __post_init__(self) -> None:
        for name in self.__slots__:  # type: ignore[attr-defined]
            value = getattr(self, name)
            if not (value >= 0.0) or (math.isinf(value) and name != "shear_rigidity"):
                raise ModelError(f"section.{name}", value, "a finite number >= 0")
        if self.shear_rigidity <= 0.0:
            raise ModelError("section.shear_rigidity", self.shear_rigidity, "a number > 0 or inf")


def cowper_shear_coefficient(poisson_ratio: float, diameter_ratio: float) -> float:
    """Cowper's shear coefficient of a hollow circular section.

    ``kappa = 6 (1+nu)(1+m^2)^2 / ((7+6 nu)(1+m^2)^2 + (20+12 nu) m^2)`` with ``m = d_i/d_o``
    (Cowper 1966, J. Appl. Mech. 33:335; gives 0.88631 for a solid steel shaft with nu = 0.29926, the
    value behind Friswell's Example 5.9.1).
    """
    m2 = diameter_ratio**2
    nu = poisson_ratio
    return 6 * (1 + nu) * (1 + m2) ** 2 / ((7 + 6 * nu) * (1 + m2) ** 2 + (20 + 12 * nu) * m2)


def circular_section(
    *,
    outer_diameter: float,
    inner_diameter: float,
    youngs_modulus: float,
    shear_modulus: float,
    density: float,
    shear_deformation: bool = True,
    rotary_inertia: bool = True,
) -> BeamSection:
    """Section of a solid or hollow circular shaft.

    Parameters
    ----------
    outer_diameter, inner_diameter : float
        Diameters [m]; ``inner_diameter = 0`` for a solid shaft.
    youngs_modulus, shear_modulus : float
        E and G [Pa]; Poisson's ratio for Cowper's coefficient is ``E / 2G - 1``.
    density : float
        rho [kg/m^3].
    shear_deformation, rotary_inertia : bool
        Switch the Timoshenko effects off for Euler-Bernoulli comparisons.
    """
    if not (outer_diameter > 0.0):
        raise ModelError("outer_diameter", outer_diameter, "a diameter > 0 m")
    if not (0.0 <= inner_diameter < outer_diameter):
        raise ModelError("inner_diameter", inner_diameter, f"0 <= d < outer {outer_diameter} m")
    area = math.pi * (outer_diameter**2 - inner_diameter**2) / 4.0
    inertia = math.pi * (outer_diameter**4 - inner_diameter**4) / 64.0
    nu = youngs_modulus / (2.0 * shear_modulus) - 1.0
    kappa = cowper_shear_coefficient(nu, inner_diameter / outer_diameter)
    return BeamSection(
        axial_rigidity=youngs_modulus * area,
        bending_rigidity=youngs_modulus * inertia,
        torsional_rigidity=shear_modulus * 2.0 * inertia,
        shear_rigidity=kappa * shear_modulus * area if shear_deformation else math.inf,
        mass_per_length=density * area,
        rotary_inertia_per_length=density * inertia if rotary_inertia else 0.0,
        polar_inertia_per_length=density * 2.0 * inertia,
    )


def _planar_shape_functions(xi: float, length: float, phi: float) -> tuple[Array, ...]:
    """Timoshenko interpolation of deflection y and rotation beta (dy/dx = beta in the EB limit).

    Returns N_y, dN_y/dx, N_beta, dN_beta/dx as vectors over the planar DOFs (y_a, beta_a, y_b, beta_b).
    """
    L, c = length, 1.0 / (1.0 + phi)
    n_y = c * np.array(
        [
            1 - 3 * xi**2 + 2 * xi**3 + phi * (1 - xi),
            L * (xi - 2 * xi**2 + xi**3 + 0.5 * phi * (xi - xi**2)),
            3 * xi**2 - 2 * xi**3 + phi * xi,
            L * (-(xi**2) + xi**3 - 0.5 * phi * (xi - xi**2)),
        ]
    )
    dn_y = (c / L) * np.array(
        [
            -6 * xi + 6 * xi**2 - phi,
            L * (1 - 4 * xi + 3 * xi**2 + 0.5 * phi * (1 - 2 * xi)),
            6 * xi - 6 * xi**2 + phi,
            L * (-2 * xi + 3 * xi**2 - 0.5 * phi * (1 - 2 * xi)),
        ]
    )
    n_b = c * np.array(
        [
            6 * (xi**2 - xi) / L,
            1 - 4 * xi + 3 * xi**2 + phi * (1 - xi),
            6 * (xi - xi**2) / L,
            -2 * xi + 3 * xi**2 + phi * xi,
        ]
    )
    dn_b = (c / L) * np.array(
        [
            6 * (2 * xi - 1) / L,
            -4 + 6 * xi - phi,
            6 * (1 - 2 * xi) / L,
            -2 + 6 * xi + phi,
        ]
    )
    return n_y, dn_y, n_b, dn_b


def _planar_matrices(length: float, section: BeamSection) -> tuple[Array, Array, Array, Array]:
    """Planar bending matrices (4 x 4): translational mass, rotary mass, stiffness, rotation Gram."""
    ei, kga = section.bending_rigidity, section.shear_rigidity
    phi = 12.0 * ei / (kga * length**2) if math.isfinite(kga) else 0.0
    m_t, m_r, k, gram = (np.zeros((4, 4)) for _ in range(4))
    for xi, w in zip(_XI, _WEIGHT, strict=True):
        n_y, dn_y, n_b, dn_b = _planar_shape_functions(float(xi), length, phi)
        dx = w * length
        m_t += dx * np.outer(n_y, n_y)
        gram += dx * np.outer(n_b, n_b)
        k += dx * ei * np.outer(dn_b, dn_b)
        if math.isfinite(kga):
            shear = dn_y - n_b
            k += dx * kga * np.outer(shear, shear)
    m_r = section.rotary_inertia_per_length * gram
    return section.mass_per_length * m_t, m_r, k, gram


@functools.lru_cache(maxsize=4096)
def beam_matrices(length: float, section: BeamSection) -> tuple[Array, Array, Array]:
    """Mass, stiffness and gyroscopic matrices (12 x 12) of a Timoshenko shaft element.

    Pure and cached (a model rebuilt with other bearing or support values reuses its shaft elements);
    the returned arrays are read-only.

    Parameters
    ----------
    length : float
        Element length L [m], > 0.
    section : BeamSection
        Section properties.

    Returns
    -------
    mass : ndarray (12, 12)
        Consistent mass [kg, kg m, kg m^2].
    stiffness : ndarray (12, 12)
        Stiffness [N/m, N, N m/rad].
    gyroscopic : ndarray (12, 12)
        Skew-symmetric gyroscopic matrix per unit spin speed about +x [kg m^2]; the equations of motion
        contain ``Omega * G @ q'``.

    Examples
    --------
    >>> s = circular_section(outer_diameter=0.05, inner_diameter=0.0, youngs_modulus=211e9,
    ...                      shear_modulus=81.2e9, density=7810.0)
    >>> m, k, g = beam_matrices(0.25, s)
    >>> round(float(m[0].sum() + m[6].sum()), 6) == round(7810 * 3.14159265359 * 0.025**2 * 0.25, 6)
    True
    """
    if not (length > 0.0 and math.isfinite(length)):
        raise ModelError("length", length, "an element length > 0 m")
    m = np.zeros((12, 12))
    k = np.zeros((12, 12))
    g = np.zeros((12, 12))
    bar = np.array([[2.0, 1.0], [1.0, 2.0]]) * length / 6.0
    spring = np.array([[1.0, -1.0], [-1.0, 1.0]]) / length
    ax, tor = np.ix_(_AXIAL, _AXIAL), np.ix_(_TORSION, _TORSION)
    m[ax] = section.mass_per_length * bar
    k[ax] = section.axial_rigidity * spring
    m[tor] = section.polar_inertia_per_length * bar
    k[tor] = section.torsional_rigidity * spring

    m_t, m_r, k_b, gram = _planar_matrices(length, section)
    pv, pw = np.ix_(_PLANE_V, _PLANE_V), np.ix_(_PLANE_W, _PLANE_W)
    m[pv] = m_t + m_r
    k[pv] = k_b
    m[pw] = _SIGN_W @ (m_t + m_r) @ _SIGN_W
    k[pw] = _SIGN_W @ k_b @ _SIGN_W
    # theta(x) = -N_beta S q_w, psi(x) = N_beta q_v  ->  G[w, v] = -S Q, G[v, w] = Q S.
    q = section.polar_inertia_per_length * gram
    g[np.ix_(_PLANE_W, _PLANE_V)] = -_SIGN_W @ q
    g[np.ix_(_PLANE_V, _PLANE_W)] = q @ _SIGN_W
    for a in (m, k, g):
        a.flags.writeable = False
    return m, k, g
