"""Rotor bearings in the vibrating stator (``locodrive.couplings.rotor_bearing``; paper eqs. 5-9) and the
simple springs of ``locodrive.couplings.springs``.

The paper's eq. (8) is recomputed here independently with numpy, in the erratum-1 form (NOTES.md: lower
right block ``T_3,20^T K_3 T_3,20 + T_14,20^T K_14 T_14,20``), with ``T_i`` of eq. (7),
``T_i,20 = T_i T_S,RM [E3, R_i^T]`` (eq. 9), ``T_S,RM = diag(-1, 1, -1)`` and ``R_i`` the cross-product
operator of the bearing centre's radius vector in the stator frame.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from locodrive.assembly import assemble
from locodrive.component import coupling
from locodrive.couplings import (
    node_point,
    point_spring,
    rigid_body_point,
    rotor_bearing,
    torsion_damper,
    torsion_rotation,
    torsion_spring,
)
from locodrive.errors import ModelError

T_SRM = np.diag([-1.0, 1.0, -1.0])
# Global coordinates: rotor node 3 = 0..5, rotor node 14 = 6..11, stator point 20 = 12..17.
N3, N14, Q20 = tuple(range(6)), tuple(range(6, 12)), tuple(range(12, 18))
R20 = np.array([0.4, -0.05, 0.1])  # stator centre of gravity in the rotor frame
NODES = {3: np.array([0.05, 0.0, 0.0]), 14: np.array([0.72, 0.0, 0.0])}  # bearing centres, rotor frame


def cross(r):
    x, y, z = r
    return np.array([[0.0, -z, y], [z, 0.0, -x], [-y, x, 0.0]])


def eq7(alpha):
    c, s = math.cos(alpha), math.sin(alpha)
    return np.array([[1.0, 0.0, 0.0], [0.0, c, s], [0.0, -s, c]])


def stator_position(node: int) -> np.ndarray:
    """Bearing centre relative to point 20 in the stator frame (x_20, y_20, z_20)."""
    return T_SRM.T @ (NODES[node] - R20)


def bearing(node: int, stiffness, alpha: float, damping=None):
    dofs = N3 if node == 3 else N14
    housing = rigid_body_point(Q20, stator_position(node), to_frame=T_SRM)
    return rotor_bearing(f"bearing n{node}", dofs, stiffness, angle=alpha, housing=housing, damping=damping)


def rigid_motion(translation, rotation) -> np.ndarray:
    """Rotor nodes and stator moving as one rigid body (translation a, rotation w in the rotor frame)."""
    q = np.zeros(18)
    for node, dofs in ((3, N3), (14, N14)):
        q[dofs[0] : dofs[0] + 3] = translation + np.cross(rotation, NODES[node])
        q[dofs[3] : dofs[3] + 3] = rotation
    q[12:15] = T_SRM.T @ (translation + np.cross(rotation, R20))
    q[15:18] = T_SRM.T @ rotation
    return q


K3, A3 = (4e8, 6e8, 5e8), 0.3
K14, A14 = (0.0, 5e8, 7e8), -0.8


def test_rigid_motion_deforms_nothing():
    rng = np.random.default_rng(2)
    comps = [bearing(3, K3, A3), bearing(14, K14, A14)]
    k = assemble(comps, 18).stiffness
    for _ in range(10):
        q = rigid_motion(rng.normal(size=3), rng.normal(size=3))
        for comp in comps:
            d = comp.deformation @ q[list(comp.dofs)]
            assert np.abs(d).max() < 1e-14 * np.abs(q).max()
        assert np.abs(k @ q).max() < 1e-13 * np.abs(k).max() * np.abs(q).max()


def test_bearing_stiffness_symmetric_psd():
    for comp in (bearing(3, K3, A3), bearing(14, K14, A14)):
        k = comp.stiffness
        np.testing.assert_allclose(k, k.T, rtol=0, atol=1e-15 * np.abs(k).max())
        lam = np.linalg.eigvalsh(k)
        assert lam.min() > -1e-12 * lam.max()
        assert np.sum(lam > 1e-9 * lam.max()) == np.count_nonzero(comp.spring.diagonal())


def test_floating_bearing_leaves_axial_free():
    """k_xi = 0 (node 14): a relative axial slide of rotor and stator costs nothing."""
    k = assemble([bearing(14, K14, A14)], 18).stiffness
    q = np.zeros(18)
    q[6] = 1.0  # u_14
    np.testing.assert_allclose(k @ q, 0.0, atol=0)
    q[12] = 0.3  # and any axial stator motion on top
    np.testing.assert_allclose(k @ q, 0.0, atol=0)
    k3 = assemble([bearing(3, K3, A3)], 18).stiffness
    assert k3[0, 0] == pytest.approx(K3[0], rel=1e-15)


@pytest.mark.parametrize("alpha", [0.3, -1.1, 2.5])
def test_rotating_principal_directions_rotates_the_tensor(alpha):
    """K(alpha) = R K(0) R^T with R the rotation by alpha about x (eta = R e_y, zeta = R e_z)."""
    c, s = math.cos(alpha), math.sin(alpha)
    rot = np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])
    k0 = rotor_bearing("b", N3, K3).stiffness[:3, :3]
    ka = rotor_bearing("b", N3, K3, angle=alpha).stiffness
    np.testing.assert_allclose(ka[:3, :3], rot @ k0 @ rot.T, rtol=0, atol=1e-14 * max(K3))
    assert np.abs(ka[3:]).max() == 0.0  # no rotational stiffness (short bearing)
    np.testing.assert_allclose(
        ka[:3, :3], eq7(alpha).T @ np.diag(K3) @ eq7(alpha), rtol=0, atol=1e-14 * max(K3)
    )
    iso = rotor_bearing("b", N3, (1e8, 3e8, 3e8), angle=alpha).stiffness
    np.testing.assert_allclose(iso[:3, :3], np.diag([1e8, 3e8, 3e8]), rtol=0, atol=1e-7)


def test_assembled_stiffness_equals_eq8_with_erratum_1():
    comps = [bearing(3, K3, A3), bearing(14, K14, A14)]
    k = assemble(comps, 18).stiffness
    # Independent eq. (8) over (u_3, u_14, q_20): translations of the rotor nodes and the stator's 6 DOFs.
    t = {3: eq7(A3), 14: eq7(A14)}
    kk = {3: np.diag(K3), 14: np.diag(K14)}
    t20 = {i: t[i] @ T_SRM @ np.hstack([np.eye(3), cross(stator_position(i)).T]) for i in (3, 14)}
    z = np.zeros((3, 3))
    eq8 = np.block(
        [
            [t[3].T @ kk[3] @ t[3], z, -t[3].T @ kk[3] @ t20[3]],
            [z, t[14].T @ kk[14] @ t[14], -t[14].T @ kk[14] @ t20[14]],
            [
                -t20[3].T @ kk[3] @ t[3],
                -t20[14].T @ kk[14] @ t[14],
                t20[3].T @ kk[3] @ t20[3] + t20[14].T @ kk[14] @ t20[14],
            ],
        ]
    )
    sub = [0, 1, 2, 6, 7, 8, *range(12, 18)]
    np.testing.assert_allclose(k[np.ix_(sub, sub)], eq8, rtol=0, atol=1e-12 * np.abs(eq8).max())
    rest = [i for i in range(18) if i not in sub]  # rotor node rotations: untouched
    assert np.abs(k[rest]).max() == 0.0
    # Eq. (6): d_i = T_i [u_i - T_SRM (u_20 + R_i^T phi_20)] is the coupling's deformation.
    rng = np.random.default_rng(4)
    q = rng.normal(size=18)
    for comp, i, dofs in ((comps[0], 3, N3), (comps[1], 14, N14)):
        d6 = t[i] @ (q[dofs[0] : dofs[0] + 3] - T_SRM @ (q[12:15] + cross(stator_position(i)).T @ q[15:18]))
        np.testing.assert_allclose(comp.deformation @ q[list(comp.dofs)], d6, rtol=1e-13, atol=1e-14)


def test_bearing_damping_and_ground():
    comp = rotor_bearing("b", N3, (0.0, 1e6, 1e6), damping=(0.0, 3e3, 3e3))
    np.testing.assert_allclose(comp.damping[:3, :3], np.diag([0.0, 3e3, 3e3]), atol=1e-12)
    np.testing.assert_allclose(comp.stiffness[:3, :3], np.diag([0.0, 1e6, 1e6]), atol=1e-9)
    assert comp.labels == ("xi", "eta", "zeta")


def test_negative_stiffness_rejected():
    with pytest.raises(ModelError, match="stiffness"):
        rotor_bearing("b3", N3, (1e8, -1.0, 1e8))
    with pytest.raises(ModelError, match="damping"):
        rotor_bearing("b3", N3, (1e8, 1e8, 1e8), damping=(0.0, -1.0, 0.0))


def test_full_spring_matrix_coupling():
    """A full (m, m) spring on the deformations gives D^T k D (used for Friswell 5.9.4)."""
    spring = np.array([[1e6, 0.5e6], [0.5e6, 1e6]])
    comp = coupling("b", "bearings", (1, 2), np.eye(2), spring)
    np.testing.assert_array_equal(comp.stiffness, spring)
    d = np.array([[1.0, -1.0, 0.0], [0.0, 2.0, 1.0]])
    comp = coupling("c", "x", (0, 1, 2), d, spring)
    np.testing.assert_allclose(comp.stiffness, d.T @ spring @ d, rtol=1e-15)


def test_torsion_spring_and_damper():
    comp = torsion_spring("clutch", "clutch", 3, 7, 2.5e5, 40.0)
    k = assemble([comp], 8)
    np.testing.assert_array_equal(k.stiffness[np.ix_([3, 7], [3, 7])], 2.5e5 * np.array([[1, -1], [-1, 1]]))
    np.testing.assert_array_equal(k.damping[np.ix_([3, 7], [3, 7])], 40.0 * np.array([[1, -1], [-1, 1]]))
    relative = torsion_rotation(2, (1.0, 0.0, 0.0)) - torsion_rotation(5, (1.0, 0.0, 0.0))
    damper = torsion_damper("adhesion", "adhesion", relative.projected(np.array([[1.0, 0.0, 0.0]])), -12.0)
    np.testing.assert_array_equal(damper.damping, -12.0 * np.array([[1, -1], [-1, 1]]))
    assert damper.stiffness is None


def test_point_spring_along_directions():
    """Springs along unit rows n_j: K = sum_j k_j n_j n_j^T on the relative displacement."""
    n = np.array([[0.0, 0.6, 0.8], [1.0, 0.0, 0.0]])
    comp = point_spring("s", "silent block", node_point(N3, (0.0, 0.1, 0.0)), n, [2e6, 3e6])
    expected_t = 2e6 * np.outer(n[0], n[0]) + 3e6 * np.outer(n[1], n[1])
    np.testing.assert_allclose(comp.stiffness[:3, :3], expected_t, rtol=1e-14)
