"""Rigid discs, 6-DOF rigid bodies and torsional elements (``locodrive.elements.rigid``, ``.torsion``).

References: disc mass ``diag(m, m, m, Ip, Id, Id)`` and gyroscopic coupling of the tilts (Friswell et al.
2010, eq. 3.70); rigid-body mass ``diag(m E, I_S)`` (paper eq. 2); torsional shaft consistent mass
``rho J L / 6 [[2, 1], [1, 2]]`` and stiffness ``G J / L [[1, -1], [-1, 1]]`` (Friswell et al. 2010,
sec. 9.4; the openTorsion shaft element, benchmarks.md sec. 8).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from locodrive.elements import (
    beam_matrices,
    circular_section,
    disc_matrices,
    rigid_body_mass,
    torsional_shaft_matrices,
    torsional_spring_stiffness,
)
from locodrive.errors import ModelError


def test_disc_matrices():
    m, g = disc_matrices(32.59, 0.32956, 0.17809)
    np.testing.assert_array_equal(m, np.diag([32.59, 32.59, 32.59, 0.32956, 0.17809, 0.17809]))
    np.testing.assert_array_equal(g, -g.T)
    assert g[4, 5] == 0.32956
    assert np.count_nonzero(g) == 2


def test_disc_free_tilt_whirl_frequency():
    """Free disc, spin Omega: Id w^2 -/+ Ip Omega w = 0 gives |w| = 0 and (Ip/Id) Omega."""
    m, g = disc_matrices(1.0, 0.5, 0.3)
    omega = 100.0
    tilt = [4, 5]
    mm, gg = m[np.ix_(tilt, tilt)], omega * g[np.ix_(tilt, tilt)]
    # First-order form without inverse: det(lambda^2 M + lambda G) = 0 -> lambda (lambda M + G) = 0.
    lam = np.linalg.eigvals(np.linalg.solve(mm, -gg))
    assert sorted(np.abs(lam.imag)) == pytest.approx([0.5 / 0.3 * omega] * 2, rel=1e-14)


@pytest.mark.parametrize(
    ("args", "field"),
    [
        ((-1.0, 0.1, 0.1), "mass"),
        ((1.0, math.nan, 0.1), "polar_inertia"),
        ((1.0, 0.1, math.inf), "diametral_inertia"),
        ((1.0, 0.1, -0.1), "diametral_inertia"),
    ],
)
def test_disc_bad_input(args, field):
    with pytest.raises(ModelError, match=field) as info:
        disc_matrices(*args)
    assert info.value.field == field


def test_rigid_body_mass_and_kinetic_energy():
    inertia = np.array([[10.0, 1.0, -0.5], [1.0, 20.0, 0.3], [-0.5, 0.3, 15.0]])
    m = rigid_body_mass(1200.0, inertia)
    np.testing.assert_array_equal(m, m.T)
    np.testing.assert_array_equal(m[:3, :3], 1200.0 * np.eye(3))
    np.testing.assert_array_equal(m[3:, 3:], inertia)
    assert np.abs(m[:3, 3:]).max() == 0.0
    velocity, spin = np.array([0.3, -1.0, 2.0]), np.array([0.1, 0.2, -0.4])
    q = np.concatenate([velocity, spin])
    assert q @ m @ q == pytest.approx(1200.0 * velocity @ velocity + spin @ inertia @ spin, rel=1e-14)


@pytest.mark.parametrize(
    ("mass", "inertia", "field"),
    [
        (0.0, np.eye(3), "mass"),
        (-5.0, np.eye(3), "mass"),
        (1.0, np.array([[1.0, 0.2, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]), "inertia"),
        (1.0, np.diag([1.0, -1.0, 1.0]), "inertia"),
        (1.0, np.eye(2), "inertia"),
    ],
)
def test_rigid_body_bad_input(mass, inertia, field):
    with pytest.raises(ModelError, match=field) as info:
        rigid_body_mass(mass, inertia)
    assert info.value.field == field


def test_torsional_shaft_matrices():
    length, gj, rho_j = 2.5, 4.2726e6 * 2.5, 12.3
    m, k = torsional_shaft_matrices(length, gj, rho_j)
    assert m.sum() == pytest.approx(rho_j * length, rel=1e-14)  # rigid rotation: 1^T M 1 = rho J L
    np.testing.assert_allclose(m, rho_j * length / 6 * np.array([[2, 1], [1, 2]]), rtol=1e-14)
    np.testing.assert_allclose(k, gj / length * np.array([[1, -1], [-1, 1]]), rtol=1e-14)
    np.testing.assert_allclose(k @ np.ones(2), 0.0, atol=0)
    np.testing.assert_array_equal(m, m.T)


def test_torsional_shaft_equals_beam_torsion_block():
    s = circular_section(
        outer_diameter=0.1, inner_diameter=0.04, youngs_modulus=211e9, shear_modulus=81.2e9, density=7810.0
    )
    mb, kb, _ = beam_matrices(0.3, s)
    m, k = torsional_shaft_matrices(0.3, s.torsional_rigidity, s.polar_inertia_per_length)
    tor = np.ix_([3, 9], [3, 9])
    np.testing.assert_allclose(mb[tor], m, rtol=1e-14)
    np.testing.assert_allclose(kb[tor], k, rtol=1e-14)


def test_torsional_spring():
    np.testing.assert_array_equal(torsional_spring_stiffness(3.0), [[3.0, -3.0], [-3.0, 3.0]])
    np.testing.assert_array_equal(torsional_spring_stiffness(0.0), np.zeros((2, 2)))


@pytest.mark.parametrize("value", [-1.0, math.nan, math.inf])
def test_torsional_spring_bad_input(value):
    with pytest.raises(ModelError, match="stiffness") as info:
        torsional_spring_stiffness(value)
    assert info.value.field == "stiffness"


@pytest.mark.parametrize("length", [0.0, -1.0, math.nan])
def test_torsional_shaft_bad_length(length):
    with pytest.raises(ModelError, match="length") as info:
        torsional_shaft_matrices(length, 1.0, 1.0)
    assert info.value.field == "length"


@pytest.mark.parametrize(
    ("args", "field"),
    [
        ((1.0, 5.0, -1.0), "polar_inertia_per_length"),
        ((1.0, 5.0, math.nan), "polar_inertia_per_length"),
        ((1.0, -5.0, 1.0), "torsional_rigidity"),
    ],
)
def test_torsional_shaft_bad_section_names_the_field(args, field):
    with pytest.raises(ModelError) as info:
        torsional_shaft_matrices(*args)
    assert info.value.field == field
