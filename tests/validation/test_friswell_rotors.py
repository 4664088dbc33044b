"""Friswell, Penny, Garvey & Lees, *Dynamics of Rotating Machines* (CUP 2010), Examples 5.9.1-5.9.5 and
5.9.9: lateral natural frequencies at 0 and 4000 rev/min.

Model (benchmarks.md sec. 1.1): shaft 1.5 m, solid 0.05 m, E = 211 GPa, G = 81.2 GPa, rho = 7810 kg/m^3,
6 equal Timoshenko elements with Cowper's kappa, consistent mass, rotary inertia and gyroscopics; rigid
bored discs (bore 0.05 m) at nodes 2 and 4 with m = rho pi w (D^2 - d^2)/4, Ip = m (D^2 + d^2)/8,
Id = Ip/2 + m w^2/12; short bearings on the translations of nodes 0 and 6.  Friswell's bearing axes
(x, y) are locodrive's (y, z); swapping them is a rotation about the spin axis and leaves the eigenvalues
unchanged.

Reference values are from benchmarks.md table 1.2 ([C]: independent numpy FE, equal to ROSS's lateral
values [T] to the digits shown for 5.9.1, 5.9.2, 5.9.5, 5.9.9; [P-likely] for 5.9.3 and 5.9.4).
Tolerance 0.05 % (benchmarks.md sec. 1.5 and sec. 10: same discretisation, values rounded to 2 decimals in
rad/s or 3-5 significant digits in Hz).  Axial and torsional modes are filtered out by their
kinetic-energy fraction (benchmarks.md warning 1).
"""

from __future__ import annotations

import numpy as np
import pytest
import rotor_cases as rc

from locodrive.assembly import assemble
from locodrive.couplings import rotor_bearing

SPEED = 4000 * rc.RPM
REL = 5e-4  # 0.05 %, benchmarks.md sec. 10


def two_disc_rotor(bearings):
    return rc.shaft(6, 1.5, 0.05) + rc.friswell_discs() + bearings


def isotropic(k=1e6, c=0.0):
    return [rc.bearing(0, k, k, c, c), rc.bearing(6, k, k, c, c)]


def anisotropic(k_y, k_z):
    return [rc.bearing(0, k_y, k_z), rc.bearing(6, k_y, k_z)]


CROSS = [[1e6, 0.5e6], [0.5e6, 1e6]]


def cross_coupled():
    """Example 5.9.4: kxx = kyy = 1 MN/m, kxy = kyx = 0.5 MN/m (symmetric, benchmarks.md sec. 1.4)."""
    return [rc.full_bearing(0, CROSS), rc.full_bearing(6, CROSS)]


def overhung():
    """Example 5.9.9: bearings 10 MN/m at nodes 0 and 4 (z = 0, 1.0 m), disc 0.35 x 0.07 m at node 6."""
    disc = rc.disc(6, *rc.bored_disc(0.35, 0.07))
    return [*rc.shaft(6, 1.5, 0.05), disc, rc.bearing(0, 1e7, 1e7), rc.bearing(4, 1e7, 1e7)]


HZ = rc.HZ
# (model builder, speed, reference rad/s) -- benchmarks.md table 1.2
CASES = {
    # 5.9.1 isotropic [C] = ROSS lateral [T]
    "5.9.1-0rpm": (lambda: two_disc_rotor(isotropic()), 0.0, [86.66, 86.66, 274.31, 274.31, 716.79, 716.79]),
    "5.9.1-4000rpm": (
        lambda: two_disc_rotor(isotropic()),
        SPEED,
        [85.39, 87.80, 251.78, 294.71, 600.18, 827.08],
    ),
    # 5.9.2 anisotropic kxx = 1, kyy = 0.8 MN/m [C] = [T]
    "5.9.2-0rpm": (
        lambda: two_disc_rotor(anisotropic(1e6, 0.8e6)),
        0.0,
        [82.65, 86.66, 254.52, 274.31, 679.49, 716.79],
    ),
    "5.9.2-4000rpm": (
        lambda: two_disc_rotor(anisotropic(1e6, 0.8e6)),
        SPEED,
        [82.33, 86.86, 239.64, 287.25, 583.49, 806.89],
    ),
    # 5.9.3 mixed modes kyy = 0.2 MN/m [C], in Hz
    "5.9.3-0rpm": (
        lambda: two_disc_rotor(anisotropic(1e6, 0.2e6)),
        0.0,
        list(HZ * np.array([8.547, 13.792, 22.902, 43.658, 85.837, 114.080])),
    ),
    "5.9.3-4000rpm": (
        lambda: two_disc_rotor(anisotropic(1e6, 0.2e6)),
        SPEED,
        list(HZ * np.array([8.545, 13.771, 22.355, 44.064, 78.755, 120.38])),
    ),
    # 5.9.4 cross-coupled [C], in Hz
    "5.9.4-0rpm": (
        lambda: two_disc_rotor(cross_coupled()),
        0.0,
        list(HZ * np.array([11.663, 14.801, 33.970, 49.194, 97.967, 126.614])),
    ),
    "5.9.4-4000rpm": (
        lambda: two_disc_rotor(cross_coupled()),
        SPEED,
        list(HZ * np.array([11.652, 14.788, 33.155, 49.688, 89.415, 133.785])),
    ),
    # 5.9.9 overhung [T] = [C]
    "5.9.9-0rpm": (overhung, 0.0, [90.14, 90.14, 630.73, 630.73, 830.43, 830.43]),
    "5.9.9-4000rpm": (overhung, SPEED, [76.19, 103.91, 565.99, 634.23, 647.75, 1174.2]),
}


@pytest.mark.parametrize("case", list(CASES))
def test_lateral_frequencies(case):
    build, speed, reference = CASES[case]
    modes = rc.lateral_modes(build(), speed)
    assert modes.frequencies[:6] == pytest.approx(reference, rel=REL)


PUBLISHED_LIKELY = {
    # 5.9.4 [P-likely] (sec. 1.4): ROSS's Hz array, reproduced only at 0 rev/min with kxy = kyx.
    "5.9.4-0rpm": (cross_coupled, 0.0, [11.66, 14.80, 33.97, 49.19, 97.97, 126.61]),
    # 5.9.3 [P-likely]: ROSS's Hz array for 4000 rev/min.
    "5.9.3-4000rpm": (lambda: anisotropic(1e6, 0.2e6), SPEED, [8.545, 13.77, 22.35, 44.06, 78.76, 120.4]),
}


@pytest.mark.parametrize("case", list(PUBLISHED_LIKELY))
def test_published_likely_values(case):
    bearings, speed, reference = PUBLISHED_LIKELY[case]
    modes = rc.lateral_modes(two_disc_rotor(bearings()), speed)
    assert modes.frequencies[:6] / HZ == pytest.approx(reference, rel=REL)


def test_cross_coupled_bearing_equals_rotated_principal_bearing():
    """[[1, .5], [.5, 1]] MN/m has principal rates 1.5 and 0.5 MN/m at 45 degrees to y, z."""
    principal = [
        rotor_bearing(f"b{n}", rc.node_dofs(n), (0.0, 1.5e6, 0.5e6), angle=np.pi / 4) for n in (0, 6)
    ]
    a = assemble(two_disc_rotor(cross_coupled()), 42).stiffness
    b = assemble(two_disc_rotor(principal), 42).stiffness
    np.testing.assert_allclose(a, b, rtol=0, atol=1e-9 * np.abs(a).max())


@pytest.mark.parametrize("speed", [0.0, SPEED])
def test_damped_example_595(speed):
    """5.9.5: bearings 1 MN/m and 3 kN s/m.  Im(lambda) [C] and |lambda| (= ROSS wn [T]), in Hz."""
    reference_im, reference_abs = {
        0.0: ([13.888] * 2 + [46.541] * 2 + [103.225] * 2, [13.91] * 2 + [48.18] * 2 + [137.06] * 2),
        SPEED: (
            [13.682, 14.072, 41.983, 50.649, 104.248, 105.663],
            [13.70, 14.09, 43.61, 52.18, 122.37, 149.81],
        ),
    }[speed]
    modes = rc.lateral_modes(two_disc_rotor(isotropic(1e6, 3e3)), speed)
    assert modes.frequencies[:6] / HZ == pytest.approx(reference_im, rel=REL)
    assert np.abs(modes.eigenvalues[:6]) / HZ == pytest.approx(reference_abs, rel=REL)
    assert np.all(modes.eigenvalues.real < 0.0)  # damped, stable


def test_whirl_criterion_on_a_circular_orbit():
    """v = cos(wt), w = sin(wt) turns from +y to +z: phasors V_v = 1, V_w = -i are forward."""
    shape = np.zeros(6, dtype=complex)
    shape[1], shape[2] = 1.0, -1j
    assert rc.whirl_sense(shape, 0) == 1
    assert rc.whirl_sense(shape.conj(), 0) == -1


@pytest.mark.parametrize(
    ("case", "nodes"),
    [
        ("5.9.1-4000rpm", (2, 4)),
        ("5.9.2-4000rpm", (2, 4)),
        ("5.9.4-4000rpm", (2, 4)),
        ("5.9.9-4000rpm", (6,)),
    ],
)
def test_lower_member_of_each_pair_whirls_backward(case, nodes):
    """benchmarks.md sec. 1.5 item 4: at 4000 rev/min the modes whirl B, F, B, F, B, F at the discs.

    (5.9.3 is left out on purpose: its modes are mixed, backward at one disc and forward at the other.)
    """
    build, speed, _ = CASES[case]
    modes = rc.lateral_modes(build(), speed)
    for node in nodes:
        senses = [rc.whirl_sense(modes.shapes[:, j], node) for j in range(6)]
        assert senses == [-1, 1, -1, 1, -1, 1], node


def test_damped_whirl_595():
    modes = rc.lateral_modes(two_disc_rotor(isotropic(1e6, 3e3)), SPEED)
    for node in (2, 4):
        assert [rc.whirl_sense(modes.shapes[:, j], node) for j in range(6)] == [-1, 1, -1, 1, -1, 1]


def test_mode_classes_are_clean():
    """Lateral, axial and torsional coordinates do not couple: every mode is pure (fraction ~1)."""
    comps = two_disc_rotor(isotropic())
    mats = assemble(comps, rc.size_of(comps))
    modes = rc.damped_modes(mats, SPEED)
    top = np.max(np.vstack(list(modes.fractions.values())), axis=0)
    assert top.min() > 1.0 - 1e-9
    # The first torsional mode of ROSS's 6-DOF model, 650.41 rad/s (benchmarks.md sec. 1.4 [T]).
    assert modes.select("torsion").frequencies[0] == pytest.approx(650.41, rel=REL)
