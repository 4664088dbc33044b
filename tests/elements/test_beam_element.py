"""Properties of the 3D Timoshenko shaft element (``locodrive.elements.beam``).

References: the closed-form Timoshenko stiffness ``EI/(L^3(1+Phi)) [[12, 6L, -12, 6L], ...]`` and the
Euler-Bernoulli consistent and rotary mass matrices are the textbook forms (Friswell, Penny, Garvey &
Lees, *Dynamics of Rotating Machines*, CUP 2010, sec. 5.4; Przemieniecki 1968).  Cowper's coefficient
0.88631 for a solid shaft with nu = 0.29926 is benchmarks.md sec. 1.1 [C]; the thin-walled-tube limit
``2 (1 + nu) / (4 + 3 nu)`` is Cowper (1966), J. Appl. Mech. 33:335, Table 1.

DOF order per node (u, v, w, phi, theta, psi); slopes dv/dx = psi, dw/dx = -theta.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
import scipy.linalg as sl

from locodrive.elements import beam_matrices, circular_section, cowper_shear_coefficient
from locodrive.errors import ModelError

E, G, RHO = 211e9, 81.2e9, 7810.0
PLANE_V = [1, 5, 7, 11]  # (v, psi) of nodes a, b
PLANE_W = [2, 4, 8, 10]  # (w, theta) of nodes a, b
SIGN_W = np.diag([1.0, -1.0, 1.0, -1.0])


def section(outer=0.05, inner=0.0, **kw):
    return circular_section(
        outer_diameter=outer, inner_diameter=inner, youngs_modulus=E, shear_modulus=G, density=RHO, **kw
    )


def timoshenko_stiffness(ei: float, length: float, phi: float) -> np.ndarray:
    """Closed-form planar Timoshenko stiffness over (y_a, beta_a, y_b, beta_b), dy/dx = beta."""
    L = length
    return (
        ei
        / (L**3 * (1 + phi))
        * np.array(
            [
                [12, 6 * L, -12, 6 * L],
                [6 * L, (4 + phi) * L**2, -6 * L, (2 - phi) * L**2],
                [-12, -6 * L, 12, -6 * L],
                [6 * L, (2 - phi) * L**2, -6 * L, (4 + phi) * L**2],
            ]
        )
    )


def rigid_modes(length: float) -> dict[str, np.ndarray]:
    """The six rigid-body motions of a free element about its midpoint."""
    half = length / 2
    out = {}
    for name, dofs in (("x", (0, 6)), ("y", (1, 7)), ("z", (2, 8)), ("spin", (3, 9))):
        q = np.zeros(12)
        q[list(dofs)] = 1.0
        out[name] = q
    tilt_y = np.zeros(12)  # rotation about y: theta = 1, w = -(x - L/2) theta
    tilt_y[[4, 10]] = 1.0
    tilt_y[2], tilt_y[8] = half, -half
    tilt_z = np.zeros(12)  # rotation about z: psi = 1, v = (x - L/2) psi
    tilt_z[[5, 11]] = 1.0
    tilt_z[1], tilt_z[7] = -half, half
    out["tilt_y"], out["tilt_z"] = tilt_y, tilt_z
    return out


@pytest.fixture(
    params=[(0.05, 0.0, 0.25), (0.08, 0.03, 0.2), (0.1, 0.0, 0.05)], ids=["solid", "hollow", "stubby"]
)
def element(request):
    outer, inner, length = request.param
    s = section(outer, inner)
    return s, length, *beam_matrices(length, s)


def test_symmetry_and_skew(element):
    _, _, m, k, g = element
    scale_m, scale_k, scale_g = (np.abs(a).max() for a in (m, k, g))
    np.testing.assert_allclose(m, m.T, rtol=0, atol=1e-14 * scale_m)
    np.testing.assert_allclose(k, k.T, rtol=0, atol=1e-14 * scale_k)
    np.testing.assert_allclose(g, -g.T, rtol=0, atol=1e-14 * scale_g)


def test_mass_positive_definite_and_stiffness_has_six_rigid_modes(element):
    _, length, m, k, _ = element
    assert np.linalg.eigvalsh(m).min() > 0.0
    lam = sl.eigh(k, m, eigvals_only=True)
    assert lam.min() > -1e-9 * lam.max()
    assert np.sum(lam < 1e-9 * lam.max()) == 6
    for name, q in rigid_modes(length).items():
        assert np.abs(k @ q).max() < 1e-12 * np.abs(k).max() * max(1.0, length), name


def test_rigid_body_kinetic_energy(element):
    """q^T M q of rigid motions: rho A L (translation), rho Ip L (spin), rho A L^3/12 + rho I L (tilt)."""
    s, length, m, _, _ = element
    modes = rigid_modes(length)
    ra, ri, rip = s.mass_per_length, s.rotary_inertia_per_length, s.polar_inertia_per_length
    for name in ("x", "y", "z"):
        assert modes[name] @ m @ modes[name] == pytest.approx(ra * length, rel=1e-13)
    assert modes["spin"] @ m @ modes["spin"] == pytest.approx(rip * length, rel=1e-13)
    for name in ("tilt_y", "tilt_z"):
        assert modes[name] @ m @ modes[name] == pytest.approx(ra * length**3 / 12 + ri * length, rel=1e-12)


def test_gyroscopic_of_rigid_tilt_equals_disc_coupling(element):
    """A rigid element is a disc with Ip = rho Ip L: tilt_y^T G tilt_z = +rho Ip L, as disc G[theta, psi]."""
    s, length, _, _, g = element
    modes = rigid_modes(length)
    assert modes["tilt_y"] @ g @ modes["tilt_z"] == pytest.approx(
        s.polar_inertia_per_length * length, rel=1e-12
    )
    # G couples only the bending DOFs.
    bending = PLANE_V + PLANE_W
    other = [i for i in range(12) if i not in bending]
    assert np.abs(g[other]).max() == 0.0
    assert np.abs(g[:, other]).max() == 0.0


def test_total_mass_of_solid_shaft_element():
    s = section(0.05)
    m, _, _ = beam_matrices(0.25, s)
    q = rigid_modes(0.25)["y"]
    assert q @ m @ q == pytest.approx(RHO * math.pi * 0.05**2 / 4 * 0.25, rel=1e-13)


@pytest.mark.parametrize(
    ("outer", "inner", "length"), [(0.05, 0.0, 0.25), (0.08, 0.03, 0.2), (0.1, 0.0, 0.05)]
)
def test_stiffness_equals_closed_form_timoshenko(outer, inner, length):
    s = section(outer, inner)
    _, k, _ = beam_matrices(length, s)
    area = math.pi * (outer**2 - inner**2) / 4
    inertia = math.pi * (outer**4 - inner**4) / 64
    kappa = cowper_shear_coefficient(E / (2 * G) - 1, inner / outer)
    phi = 12 * E * inertia / (kappa * G * area * length**2)
    k_plane = timoshenko_stiffness(E * inertia, length, phi)
    scale = np.abs(k_plane).max()
    np.testing.assert_allclose(k[np.ix_(PLANE_V, PLANE_V)], k_plane, rtol=0, atol=1e-12 * scale)
    np.testing.assert_allclose(
        k[np.ix_(PLANE_W, PLANE_W)], SIGN_W @ k_plane @ SIGN_W, rtol=0, atol=1e-12 * scale
    )
    bar = np.array([[1.0, -1.0], [-1.0, 1.0]]) / length
    np.testing.assert_allclose(k[np.ix_([0, 6], [0, 6])], E * area * bar, rtol=1e-14)
    np.testing.assert_allclose(k[np.ix_([3, 9], [3, 9])], G * 2 * inertia * bar, rtol=1e-14)
    # No coupling between axial, torsion and the two bending planes.
    blocks = [[0, 6], [3, 9], PLANE_V, PLANE_W]
    mask = np.ones((12, 12), dtype=bool)
    for b in blocks:
        mask[np.ix_(b, b)] = False
    assert np.abs(k[mask]).max() == 0.0


def test_euler_bernoulli_limit_has_phi_zero():
    s = section(0.05, shear_deformation=False)
    assert math.isinf(s.shear_rigidity)
    length = 0.25
    _, k, _ = beam_matrices(length, s)
    k_eb = timoshenko_stiffness(E * math.pi * 0.05**4 / 64, length, 0.0)
    np.testing.assert_allclose(k[np.ix_(PLANE_V, PLANE_V)], k_eb, rtol=0, atol=1e-12 * np.abs(k_eb).max())
    np.testing.assert_allclose(
        k[np.ix_(PLANE_W, PLANE_W)], SIGN_W @ k_eb @ SIGN_W, rtol=0, atol=1e-12 * np.abs(k_eb).max()
    )


@pytest.mark.parametrize("rotary", [False, True])
def test_euler_bernoulli_consistent_mass(rotary):
    """EB limit: rho A L/420 [[156, 22L, 54, -13L], ...] plus rho I/(30 L) [[36, 3L, -36, 3L], ...]."""
    L = 0.3
    s = section(0.06, 0.02, shear_deformation=False, rotary_inertia=rotary)
    m, _, _ = beam_matrices(L, s)
    trans = (
        s.mass_per_length
        * L
        / 420
        * np.array(
            [
                [156, 22 * L, 54, -13 * L],
                [22 * L, 4 * L**2, 13 * L, -3 * L**2],
                [54, 13 * L, 156, -22 * L],
                [-13 * L, -3 * L**2, -22 * L, 4 * L**2],
            ]
        )
    )
    rot = (
        RHO
        * math.pi
        * (0.06**4 - 0.02**4)
        / 64
        / (30 * L)
        * np.array(
            [
                [36, 3 * L, -36, 3 * L],
                [3 * L, 4 * L**2, -3 * L, -(L**2)],
                [-36, -3 * L, 36, -3 * L],
                [3 * L, -(L**2), -3 * L, 4 * L**2],
            ]
        )
    )
    expected = trans + (rot if rotary else 0.0)
    atol = 1e-13 * np.abs(expected).max()
    np.testing.assert_allclose(m[np.ix_(PLANE_V, PLANE_V)], expected, rtol=0, atol=atol)
    np.testing.assert_allclose(m[np.ix_(PLANE_W, PLANE_W)], SIGN_W @ expected @ SIGN_W, rtol=0, atol=atol)
    bar = np.array([[2.0, 1.0], [1.0, 2.0]]) * L / 6
    np.testing.assert_allclose(m[np.ix_([0, 6], [0, 6])], s.mass_per_length * bar, rtol=1e-14)
    np.testing.assert_allclose(m[np.ix_([3, 9], [3, 9])], s.polar_inertia_per_length * bar, rtol=1e-14)


def test_cowper_coefficient():
    nu = E / (2 * G) - 1
    assert nu == pytest.approx(0.29926, abs=5e-6)  # benchmarks.md sec. 1.1
    assert cowper_shear_coefficient(nu, 0.0) == pytest.approx(0.88631, abs=5e-6)  # [C] sec. 1.1
    # Solid circle: 6 (1 + nu) / (7 + 6 nu); thin-walled tube (m -> 1): 2 (1 + nu) / (4 + 3 nu).
    assert cowper_shear_coefficient(0.3, 0.0) == pytest.approx(6 * 1.3 / 8.8, rel=1e-14)
    assert cowper_shear_coefficient(0.3, 1.0 - 1e-9) == pytest.approx(2 * 1.3 / 4.9, rel=1e-8)
    assert section(0.05).shear_rigidity == pytest.approx(0.88631 * G * math.pi * 0.05**2 / 4, rel=1e-5)


def test_hollow_section_properties():
    outer, inner = 0.08, 0.03
    s = section(outer, inner)
    area = math.pi * (outer**2 - inner**2) / 4
    inertia = math.pi * (outer**4 - inner**4) / 64
    kappa = cowper_shear_coefficient(E / (2 * G) - 1, inner / outer)
    assert s.axial_rigidity == pytest.approx(E * area, rel=1e-14)
    assert s.bending_rigidity == pytest.approx(E * inertia, rel=1e-14)
    assert s.torsional_rigidity == pytest.approx(G * 2 * inertia, rel=1e-14)
    assert s.shear_rigidity == pytest.approx(kappa * G * area, rel=1e-14)
    assert s.mass_per_length == pytest.approx(RHO * area, rel=1e-14)
    assert s.rotary_inertia_per_length == pytest.approx(RHO * inertia, rel=1e-14)
    assert s.polar_inertia_per_length == pytest.approx(RHO * 2 * inertia, rel=1e-14)
    assert section(outer, inner, rotary_inertia=False).rotary_inertia_per_length == 0.0


def _assembled(n_elements: int, length: float):
    s = section(0.05)
    m, k, g = beam_matrices(length / n_elements, s)
    size = 6 * (n_elements + 1)
    big = [np.zeros((size, size)) for _ in range(3)]
    for e in range(n_elements):
        idx = np.ix_(range(6 * e, 6 * e + 12), range(6 * e, 6 * e + 12))
        for total, local in zip(big, (m, k, g), strict=True):
            total[idx] += local
    return big


def test_bending_planes_give_equal_frequencies():
    m, k, _ = _assembled(8, 1.2)
    n = m.shape[0]
    plane_v = [i for i in range(n) if i % 6 in (1, 5)]
    plane_w = [i for i in range(n) if i % 6 in (2, 4)]
    # Simply supported: v = 0 (w = 0) at both ends.
    keep_v = [i for i in plane_v if i not in (1, n - 5)]
    keep_w = [i for i in plane_w if i not in (2, n - 4)]
    fv = sl.eigh(k[np.ix_(keep_v, keep_v)], m[np.ix_(keep_v, keep_v)], eigvals_only=True)
    fw = sl.eigh(k[np.ix_(keep_w, keep_w)], m[np.ix_(keep_w, keep_w)], eigvals_only=True)
    np.testing.assert_allclose(fv, fw, rtol=1e-11)


def test_matrices_invariant_to_rotation_about_the_axis():
    """Axisymmetric section: Q^T X Q = X for a rotation of (v, w) and (theta, psi) about x."""
    m, k, g = beam_matrices(0.2, section(0.08, 0.03))
    c, s = math.cos(0.7), math.sin(0.7)
    r = np.array([[1.0, 0, 0], [0, c, -s], [0, s, c]])
    q = sl.block_diag(r, r, r, r)
    for x in (m, k, g):
        np.testing.assert_allclose(q.T @ x @ q, x, rtol=0, atol=1e-12 * np.abs(x).max())


def test_bad_input_raises_model_error_naming_the_field():
    with pytest.raises(ModelError, match="length"):
        beam_matrices(0.0, section(0.05))
    with pytest.raises(ModelError, match="inner_diameter"):
        section(0.05, 0.05)
    with pytest.raises(ModelError, match="outer_diameter"):
        section(-0.05)
