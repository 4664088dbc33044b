"""Torsional chains: openTorsion test cases and Friswell et al. (2010) chapter 9 (benchmarks.md sec. 8).

Built from ``torsional_spring_stiffness``, ``torsional_shaft_matrices`` and ``assemble``; rigid gears are
kinematic constraints ``q = T p`` (generalised-coordinate reduction ``T^T M T``, ``T^T K T``).  Values are
[T] (openTorsion ``opentorsion/tests/tests.py``), reproduced by [C]; the continuum column of 9.09 is [C]
and is also recomputed here from the wave equation.  Tolerance 1e-4 relative (sec. 8: exact discrete
problems), or half a unit of the last printed digit where a value is printed with fewer digits.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
import scipy.linalg as sl
from scipy.optimize import brentq

from locodrive.assembly import assemble
from locodrive.component import Component
from locodrive.elements import torsional_shaft_matrices, torsional_spring_stiffness

HZ = 2 * math.pi
REL = 1e-4


def inertia(dof: int, value: float) -> Component:
    return Component(name=f"J{dof}", group="inertia", dofs=(dof,), mass=[[value]])


def spring(a: int, b: int, k: float) -> Component:
    return Component(name=f"k{a}-{b}", group="spring", dofs=(a, b), stiffness=torsional_spring_stiffness(k))


def frequencies_hz(components, size, constraint=None) -> np.ndarray:
    """Undamped frequencies [Hz] with the single rigid-body zero checked and removed."""
    mats = assemble(components, size)
    m, k = mats.mass, mats.stiffness
    if constraint is not None:
        m, k = constraint.T @ m @ constraint, constraint.T @ k @ constraint
    lam = sl.eigh(k, m, eigvals_only=True)
    assert abs(lam[0]) < 1e-9 * lam[-1]  # one rigid rotation
    assert lam[1] > 1e-6 * lam[-1]
    return np.sqrt(lam[1:]) / HZ


def test_two_disc_shaft():
    """openTorsion test_shaft: J = 211.4, 8.3 kg m^2, k = 9.775e6 N m/rad -> 176.1 Hz [T], 176.08 [C]."""
    f = frequencies_hz([inertia(0, 211.4), inertia(1, 8.3), spring(0, 1, 9.775e6)], 2)
    assert f == pytest.approx([176.08], rel=REL)
    assert f[0] == pytest.approx(176.1, abs=0.05)
    assert f[0] == pytest.approx(math.sqrt(9.775e6 * (1 / 211.4 + 1 / 8.3)) / HZ, rel=1e-12)


def test_friswell_971():
    """Friswell Example 9.7.1 (openTorsion test_friswell_ex971): 81.21, 141.21, 378.95, 536.36 Hz [T]."""
    j = [3.5e-3, 3.5e-3, 3.5e-3, 0.15, 0.05]
    k = [12e3, 12e3, 14e3, 10e3]
    comps = [inertia(i, v) for i, v in enumerate(j)] + [spring(i, i + 1, v) for i, v in enumerate(k)]
    f = frequencies_hz(comps, 5)
    assert f == pytest.approx([81.208, 141.214, 378.953, 536.363], rel=REL)  # [C]
    assert np.round(f, 2) == pytest.approx([81.21, 141.21, 378.95, 536.36], abs=1e-9)  # [T] freqs.round(2)


def test_friswell_pagex():
    """openTorsion test_friswell_pagex: motor 400e-6 - k 1e4 - gear 25e-6 meshing 1:1 with gear 25e-6;
    each gear drives a 700e-6 kg m^2 rotor through k_R = 5e3.  0, 425.4, 634.1, 3247.2 Hz [T] = [C].

    Coordinates: 0 motor, 1 gear a, 2 gear b (counter-rotating, phi_b = -phi_a), 3, 4 rotors.
    """
    comps = [inertia(0, 400e-6), inertia(1, 25e-6), inertia(2, 25e-6), inertia(3, 700e-6), inertia(4, 700e-6)]
    comps += [spring(0, 1, 1e4), spring(1, 3, 5e3), spring(2, 4, 5e3)]
    t = np.zeros((5, 4))
    t[0, 0] = t[1, 1] = t[3, 2] = t[4, 3] = 1.0
    t[2, 1] = -1.0
    f = frequencies_hz(comps, 5, t)
    assert f == pytest.approx([425.4, 634.1, 3247.2], abs=0.05)  # printed to 0.1 Hz


def test_friswell_963_geared_branched_system():
    """Friswell Example 9.6.3: 10.304, 20.479, 24.423 Hz [T] = [C].

    Disc 3200 - k1 - gear 1 (200, R 0.5); gear 1 meshes with gear 2 (200, R 0.5) and gear 3 (800, R 0.8);
    gear 2 meshes with gear 4 (800, R 0.8); gears 3, 4 drive discs of 450 kg m^2 through k2.
    k = G pi D^4 / (32 L), G = 68 GPa: k1 (L 2.5 m, D 0.2 m), k2 (L 3.5 m, D 0.25 m), massless shafts.
    """
    g = 68e9
    k1 = g * math.pi * 0.2**4 / (32 * 2.5)
    k2 = g * math.pi * 0.25**4 / (32 * 3.5)
    assert k1 == pytest.approx(4.2726e6, rel=2e-5)
    assert k2 == pytest.approx(7.4508e6, rel=2e-5)
    # 0 disc, 1..4 gears, 5, 6 discs
    comps = [inertia(i, v) for i, v in enumerate([3200, 200, 200, 800, 800, 450, 450])]
    comps += [spring(0, 1, k1), spring(3, 5, k2), spring(4, 6, k2)]
    n = 0.5 / 0.8
    t = np.zeros((7, 4))  # p = (disc, gear 1, disc 3, disc 4)
    t[0, 0] = t[1, 1] = t[5, 2] = t[6, 3] = 1.0
    t[2, 1] = -1.0  # gear 2 counter-rotates, 1:1
    t[3, 1] = -n  # gear 3 driven by gear 1
    t[4, 1] = n  # gear 4 driven by gear 2
    mats = assemble(comps, 7)
    np.testing.assert_allclose(
        np.diag(t.T @ mats.mass @ t), [3200, 200 + 200 + 2 * 800 * n**2, 450, 450], rtol=1e-14
    )
    f = frequencies_hz(comps, 7, t)
    assert f == pytest.approx([10.304, 20.479, 24.423], rel=REL)


# ----------------------------------------------------------------------------------------------------
# Friswell 9.09 long tube (openTorsion test_friswell_09_09)
# ----------------------------------------------------------------------------------------------------
TUBE_L, TUBE_G, TUBE_RHO = 800.0, 75e9, 8000.0
TUBE_J = math.pi * (0.78**4 - 0.65**4) / 32
END_A, END_B = 200.0, 10.0


def tube_frequencies(n_elements: int) -> np.ndarray:
    m, k = torsional_shaft_matrices(TUBE_L / n_elements, TUBE_G * TUBE_J, TUBE_RHO * TUBE_J)
    comps = [
        Component(name=f"tube {e}", group="shaft", dofs=(e, e + 1), mass=m, stiffness=k)
        for e in range(n_elements)
    ]
    comps += [inertia(0, END_A), inertia(n_elements, END_B)]
    return frequencies_hz(comps, n_elements + 1)[:4]


def continuum_frequencies() -> np.ndarray:
    """Wave equation with end inertias: -Ja w^2 th(0) = GJ th'(0), -Jb w^2 th(L) = -GJ th'(L)."""
    c, gj = math.sqrt(TUBE_G / TUBE_RHO), TUBE_G * TUBE_J

    def residual(w: float) -> float:
        k = w / c
        b = -END_A * w**2 / (gj * k)  # theta = cos(kx) + b sin(kx) satisfies the x = 0 condition
        theta = math.cos(k * TUBE_L) + b * math.sin(k * TUBE_L)
        slope = k * (-math.sin(k * TUBE_L) + b * math.cos(k * TUBE_L))
        return -END_B * w**2 * theta + gj * slope

    grid = np.linspace(1.0, 55.0, 5401)
    values = [residual(w) for w in grid]
    roots = [
        brentq(residual, grid[i], grid[i + 1], xtol=1e-14)
        for i in range(grid.size - 1)
        if values[i] * values[i + 1] < 0
    ]
    return np.array(roots[:4]) / HZ


@pytest.mark.parametrize(
    ("n", "reference"),
    [
        (5, [1.9417, 4.0719, 6.5437, 9.1547]),
        (8, [1.9225, 3.9187, 6.0625, 8.4185]),
        (50, [1.9106, 3.8232, 5.7394, 7.6613]),
    ],
)
def test_long_tube_fe(n, reference):
    assert tube_frequencies(n) == pytest.approx(reference, rel=REL)  # [T] FE columns


def test_long_tube_continuum_and_h2_convergence():
    exact = continuum_frequencies()
    assert exact == pytest.approx([1.9103, 3.8207, 5.7310, 7.6413], rel=REL)  # [C] continuum column
    meshes = np.array([10, 20, 40, 80])
    errors = np.array([tube_frequencies(int(n)) / exact - 1 for n in meshes])
    assert np.all(errors > 0.0)
    assert np.all(np.diff(errors, axis=0) < 0.0)
    for j in range(4):
        slope = np.polyfit(np.log(1.0 / meshes), np.log(errors[:, j]), 1)[0]
        assert slope == pytest.approx(2.0, abs=0.2), j
