"""Tests of locodrive.creep: the Polach (2005) creep law, adhesion damping and adhesion maximum.

Reference values come from ``shared/research/benchmarks.md`` section 9 (tag [C]: computed with an independent
implementation of the formulas, not published values) and ``shared/research/parameters.md`` section 3.1.  Each
test names its source; the tolerance is half a unit of the last printed digit unless stated otherwise.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from scipy.optimize import brentq

from locodrive.creep import (
    POLACH_DRY,
    POLACH_WET,
    ContactPatch,
    CreepLaw,
    PolachLaw,
    adhesion_damping,
    adhesion_maximum,
    polach_dry,
    polach_wet,
)
from locodrive.errors import ModelError

KMH = 1.0 / 3.6  # m/s per km/h

# benchmarks.md §9 "Full-chain reference curves": Q = 100 kN, a = b = 6 mm, G = 84 GPa, c11 = 4.12.
REF_LOAD = 1.0e5
REF_CONTACT = ContactPatch(
    semi_axis_longitudinal=6.0e-3,
    semi_axis_lateral=6.0e-3,
    reference_load=REF_LOAD,
    shear_modulus=84.0e9,
    kalker_c11=4.12,
)

# parameters.md §3.1 "Contact data used for the numbers": a = 8.30 mm, b = 5.11 mm, G = 80.8 GPa, c11 = 4.0
# at Q = 1e5 N; operating point s0 = 0.002, v = 200 km/h, N0 = 1e5 N, r = 0.625 m.
PAPER_CONTACT = ContactPatch(
    semi_axis_longitudinal=8.30e-3,
    semi_axis_lateral=5.11e-3,
    reference_load=1.0e5,
    shear_modulus=80.8e9,
    kalker_c11=4.0,
)
PAPER_S0 = 0.002
PAPER_V = 200.0 * KMH
PAPER_N0 = 1.0e5
PAPER_R = 0.625


def _law(kind: str, contact: ContactPatch = REF_CONTACT) -> PolachLaw:
    return polach_dry(contact) if kind == "dry" else polach_wet(contact)


# --------------------------------------------------------------------------------------------------------
# Normalised check, benchmarks.md §9 "Normalised check (geometry-free) [C]": F/(Q mu) = (2/pi) g(eps)
# --------------------------------------------------------------------------------------------------------

EPS_TABLE = [0.1, 0.5, 1.0, 2.0, 3.0, 5.0, 10.0, 20.0, 50.0, 100.0]
NORMALISED = {
    "dry": [0.08848, 0.38031, 0.56055, 0.68420, 0.74870, 0.82726, 0.90707, 0.95258, 0.98092, 0.99045],
    "wet": [0.02545, 0.12520, 0.23867, 0.40653, 0.50210, 0.58899, 0.69099, 0.80807, 0.91659, 0.95775],
    "kA=kS=1": [0.12648, 0.54982, 0.81831, 0.95948, 0.98615, 0.99676, 0.99958, 0.99995, 1.00000, 1.00000],
}


@pytest.mark.parametrize("kind", ["dry", "wet", "kA=kS=1"])
def test_normalised_characteristic(kind: str) -> None:
    """benchmarks.md §9, normalised check [C]; printed to 5 decimals, so tolerance 5e-6 (+ float slack).

    With B = 0 the friction is constant (f = mu0), so the creepage for a given eps is s = eps Q mu0 / kappa,
    kappa = (pi/4) G a b c11; mu / mu0 is then the tabulated F / (Q mu).
    """
    base = polach_dry(REF_CONTACT)
    if kind == "wet":
        base = polach_wet(REF_CONTACT)
    elif kind == "kA=kS=1":
        base = dataclasses.replace(base, k_adhesion=1.0, k_slip=1.0)
    law = dataclasses.replace(base, friction_decay=0.0)
    kappa = 0.25 * math.pi * REF_CONTACT.kalker_coefficient(REF_LOAD)
    eps = np.array(EPS_TABLE)
    s = eps * REF_LOAD * law.static_friction / kappa
    np.testing.assert_allclose(law.epsilon(s, 20.0, REF_LOAD), eps, rtol=1e-13)
    ratio = np.asarray(law.coefficient(s, 20.0, REF_LOAD)) / law.static_friction
    np.testing.assert_allclose(ratio, NORMALISED[kind], rtol=0.0, atol=5e-6 + 1e-12)


def test_normalised_characteristic_with_falling_friction() -> None:
    """benchmarks.md §9, normalised check [C]: mu / f(w) depends on eps only, whatever B does to f.

    For the dry set at 100 km/h (B = 0.6 s/m), the creepage giving each tabulated eps is found with brentq;
    mu / f there must be the tabulated value (5 decimals: tolerance 5e-6).
    """
    law = polach_dry(REF_CONTACT)
    v = 100.0 * KMH
    for eps, expected in zip(EPS_TABLE, NORMALISED["dry"], strict=True):
        s = brentq(lambda x, e=eps: law.epsilon(x, v, REF_LOAD) - e, 1e-9, 100.0, xtol=1e-16, rtol=1e-14)
        ratio = law.coefficient(s, v, REF_LOAD) / law.friction(s, v)
        assert ratio == pytest.approx(expected, abs=5e-6 + 1e-12)


# --------------------------------------------------------------------------------------------------------
# Full-chain reference curves, benchmarks.md §9 [C]
# --------------------------------------------------------------------------------------------------------

CURVE_S = [0.0005, 0.001, 0.002, 0.003, 0.005, 0.01, 0.02, 0.05, 0.1, 0.2, 0.4]
CURVES = {
    ("dry", 40.0): [0.0434, 0.0852, 0.1599, 0.2183, 0.2903, 0.3553, 0.4010, 0.4167, 0.3747, 0.3024, 0.2415],
    ("wet", 40.0): [0.0124, 0.0247, 0.0484, 0.0702, 0.1061, 0.1544, 0.1840, 0.2208, 0.2348, 0.2235, 0.1899],
    ("dry", 100.0): [0.0434, 0.0852, 0.1596, 0.2171, 0.2855, 0.3400, 0.3673, 0.3380, 0.2746, 0.2292, 0.2192],
    ("wet", 100.0): [0.0124, 0.0247, 0.0484, 0.0702, 0.1058, 0.1525, 0.1785, 0.2052, 0.2021, 0.1723, 0.1374],
}

# benchmarks.md §9 "Adhesion optimum" [C]: (s_max, f_max), printed to 4 decimals.
OPTIMA = {
    ("dry", 40.0): (0.0383, 0.4204),
    ("wet", 40.0): (0.1045, 0.2349),
    ("dry", 100.0): (0.0237, 0.3688),
    ("wet", 100.0): (0.0662, 0.2077),
}


@pytest.mark.parametrize(("kind", "v_kmh"), list(CURVES))
def test_full_chain_reference_curves(kind: str, v_kmh: float) -> None:
    """benchmarks.md §9, full-chain reference curves [C].

    The table is printed to 4 decimals, so a correct implementation lies within half a unit, 5e-5, of every
    entry (plus 1e-12 for floating point); no wider tolerance is needed.
    """
    law = _law(kind)
    mu = law.coefficient(np.array(CURVE_S), v_kmh * KMH, REF_LOAD)
    np.testing.assert_allclose(mu, CURVES[kind, v_kmh], rtol=0.0, atol=5e-5 + 1e-12)


@pytest.mark.parametrize(("kind", "v_kmh"), list(OPTIMA))
def test_adhesion_optimum_reference(kind: str, v_kmh: float) -> None:
    """benchmarks.md §9, adhesion optimum [C]: s_max and f_max printed to 4 decimals (tolerance 5e-5)."""
    s_ref, f_ref = OPTIMA[kind, v_kmh]
    s_max, f_max = adhesion_maximum(_law(kind), v_kmh * KMH, REF_LOAD)
    assert s_max == pytest.approx(s_ref, abs=5e-5 + 1e-12)
    assert f_max == pytest.approx(f_ref, abs=5e-5 + 1e-12)


@pytest.mark.parametrize(("kind", "v_kmh"), list(OPTIMA))
def test_adhesion_maximum_is_stationary_and_global(kind: str, v_kmh: float) -> None:
    """Property: the slope vanishes at s_max (relative to the initial slope) and no scanned mu exceeds
    mu_max."""
    law = _law(kind)
    v = v_kmh * KMH
    s_max, f_max = adhesion_maximum(law, v, REF_LOAD)
    assert abs(law.slope(s_max, v, REF_LOAD)) <= 1e-9 * law.initial_slope(REF_LOAD)
    grid = np.linspace(1e-6, 1.0, 200001)
    assert np.max(law.coefficient(grid, v, REF_LOAD)) <= f_max * (1.0 + 1e-14)
    assert law.coefficient(s_max, v, REF_LOAD) == f_max


def test_adhesion_maximum_at_end_point_for_rising_law() -> None:
    """Property: with A = 1 and B = 0 (constant friction) mu rises monotonically, so the maximum on
    (0, creepage_max] is the end point."""
    law = dataclasses.replace(polach_dry(REF_CONTACT), ratio_limit_friction=1.0, friction_decay=0.0)
    s_max, f_max = adhesion_maximum(law, 30.0, REF_LOAD, creepage_max=0.05)
    assert s_max == 0.05
    assert f_max == law.coefficient(0.05, 30.0, REF_LOAD)


# --------------------------------------------------------------------------------------------------------
# Exact invariants, benchmarks.md §9 "Invariants to unit-test"
# --------------------------------------------------------------------------------------------------------


def test_kalker_initial_slope() -> None:
    """benchmarks.md §9 invariant 1: with kA = kS = 1 and B = 0, dF/ds at 0 = G a b c11.

    Derivation: eps = (pi/4) G a b c11 s / (Q f) and g'(0) = kA + kS, so
    dF/ds(0) = Q (2 f / pi) (kA + kS) (pi/4) G a b c11 / (Q f) = (kA + kS)/2 G a b c11.
    The reference case prints 1.245888e7 N (= 84e9 * 0.006 * 0.006 * 4.12 exactly).
    """
    law = dataclasses.replace(polach_dry(REF_CONTACT), k_adhesion=1.0, k_slip=1.0, friction_decay=0.0)
    gabc = 84.0e9 * 6.0e-3 * 6.0e-3 * 4.12
    dfds = law.slope(0.0, 30.0, REF_LOAD) * REF_LOAD
    assert dfds == pytest.approx(gabc, rel=1e-12)
    assert dfds == pytest.approx(1.245888e7, rel=1e-12)
    assert law.initial_slope(REF_LOAD) * REF_LOAD == pytest.approx(gabc, rel=1e-12)


@pytest.mark.parametrize("kind", ["dry", "wet"])
@pytest.mark.parametrize("v", [1.0, 30.0, 80.0])
def test_initial_slope_with_reduction_factors(kind: str, v: float) -> None:
    """benchmarks.md §9 invariant 1 (general form): dF/ds(0) = (kA + kS)/2 G a b c11, for any speed and B.

    The falling friction does not enter at s = 0 because g(0) = 0.  Also checked against a one-sided
    finite difference mu(h)/h (h = 1e-9: error O(h) relative, about 1e-6).
    """
    law = _law(kind)
    gabc = REF_CONTACT.kalker_coefficient(REF_LOAD)
    expected = 0.5 * (law.k_adhesion + law.k_slip) * gabc / REF_LOAD
    assert law.slope(0.0, v, REF_LOAD) == pytest.approx(expected, rel=1e-12)
    h = 1e-9
    assert law.coefficient(h, v, REF_LOAD) / h == pytest.approx(expected, rel=1e-5)


@pytest.mark.parametrize("kind", ["dry", "wet"])
@pytest.mark.parametrize("v", [2.0, 100.0 * KMH, 200.0 * KMH, 80.0])
def test_slope_matches_finite_differences(kind: str, v: float) -> None:
    """Analytic slope vs a Richardson-extrapolated central difference (parameters.md §3.1 says the formula
    "was checked against a finite difference"), rel 1e-6, at creepages of both signs.

    Near the adhesion maximum the slope passes through zero, so the comparison also allows 1e-9 of the
    initial slope as absolute error (the finite difference's round-off is far below that).
    """
    law = _law(kind)
    s = np.concatenate([-np.geomspace(1e-4, 0.5, 40), np.geomspace(1e-4, 0.5, 40)])
    h = 1e-3 * np.abs(s)

    def central(step: np.ndarray) -> np.ndarray:
        up = np.asarray(law.coefficient(s + step, v, REF_LOAD))
        down = np.asarray(law.coefficient(s - step, v, REF_LOAD))
        return (up - down) / (2.0 * step)

    fd = (4.0 * central(h / 2.0) - central(h)) / 3.0
    analytic = np.asarray(law.slope(s, v, REF_LOAD))
    np.testing.assert_allclose(analytic, fd, rtol=1e-6, atol=1e-9 * law.initial_slope(REF_LOAD))


@pytest.mark.parametrize("kind", ["dry", "wet"])
def test_odd_and_bounded_by_friction(kind: str) -> None:
    """benchmarks.md §9 invariant 3: mu is odd in s (slope even) and |mu| <= f(w)."""
    law = _law(kind)
    s = np.geomspace(1e-6, 10.0, 300)
    for v in (1.0, 30.0, 90.0):
        mu_pos = np.asarray(law.coefficient(s, v, REF_LOAD))
        mu_neg = np.asarray(law.coefficient(-s, v, REF_LOAD))
        np.testing.assert_array_equal(mu_neg, -mu_pos)
        np.testing.assert_array_equal(law.slope(-s, v, REF_LOAD), law.slope(s, v, REF_LOAD))
        assert np.all(mu_pos > 0.0)
        assert np.all(mu_pos <= np.asarray(law.friction(s, v)))
    assert law.coefficient(0.0, 30.0, REF_LOAD) == 0.0


@pytest.mark.parametrize("kind", ["dry", "wet"])
def test_large_eps_limit_is_friction(kind: str) -> None:
    """benchmarks.md §9 invariant 2: as eps -> infinity, F -> Q f(w); at large s, f falls toward mu0 A.

    For large eps, 1 - mu/f = (2/pi)(1/kS - 1/kA)/eps + O(eps^-3) (expansions of arctan and of
    kA eps/(1 + (kA eps)^2)), so with a contact a million times stiffer (eps > 1e6) the computed 1 - mu/f
    must match that leading term to 1e-14 (cubic term and round-off are below 1e-15).
    """
    law = _law(kind)
    stiff = dataclasses.replace(
        law, contact=dataclasses.replace(REF_CONTACT, shear_modulus=REF_CONTACT.shear_modulus * 1e6)
    )
    s = np.array([-0.3, -0.05, 0.01, 0.05, 0.3])
    for v in (5.0, 50.0):
        eps = np.abs(np.asarray(stiff.epsilon(s, v, REF_LOAD)))
        assert np.all(eps > 1e6)
        leading = (2.0 / math.pi) * (1.0 / law.k_slip - 1.0 / law.k_adhesion) / eps
        ratio = np.asarray(stiff.coefficient(s, v, REF_LOAD)) / (np.sign(s) * stiff.friction(s, v))
        np.testing.assert_allclose(1.0 - ratio, leading, rtol=0.0, atol=1e-14)
        assert np.all(ratio < 1.0)
    # f -> mu0 A for w -> infinity: at s = 10, v = 50 m/s, exp(-B w) underflows below 1e-100.
    mu0_a = law.static_friction * law.ratio_limit_friction
    assert law.friction(10.0, 50.0) == pytest.approx(mu0_a, rel=1e-14)
    # and mu approaches it: eps ~ 4000 (dry) / 9000 (wet), 1 - mu/f < (2/pi) / (kS eps) < 1e-3.
    assert law.coefficient(10.0, 50.0, REF_LOAD) == pytest.approx(mu0_a, rel=1e-3)


# --------------------------------------------------------------------------------------------------------
# The paper's operating point, parameters.md §3.1 "Values at the paper's operating point"
# --------------------------------------------------------------------------------------------------------

# set: f(w), eps, mu(s0), dmu/ds, b [N m s/rad], mu_max, s at max  (3 significant digits; s_max 2 digits)
OPERATING_POINT = {
    "dry": (0.529, 0.409, 0.173, 68.2, 4.80e4, 0.331, 0.015),
    "wet": (0.296, 0.731, 0.053, 24.7, 1.74e4, 0.187, 0.044),
}
# parameters.md §3.1: "b ∝ 1/v. For the dry set: b = 1.97e5 at 50 km/h, 9.76e4 at 100 km/h and
# 6.45e4 at 150 km/h" (at s0 = 0.002).
DRY_DAMPING_BY_SPEED = {50.0: 1.97e5, 100.0: 9.76e4, 150.0: 6.45e4}

# The eps-dependent entries (eps, mu, dmu/ds, b) of that table do not reproduce from the printed inputs
# a = 8.30 mm, b = 5.11 mm, G = 80.8 GPa, c11 = 4.0 (G a b c11 = 1.3708e7 N; parameters.md rounds it to
# "1.38e7 N"): those give eps 0.407 / 0.727, dry mu 0.172, slopes 68.1 / 24.6, b 4.79e4 / 1.73e4, i.e.
# 0.4-0.6 % low.  Every printed digit of the table is reproduced when G a b c11 lies in 1.377e7-1.378e7 N
# (an unrounded a, b or c11 presumably); with exactly 1.38e7 eps (0.410) and the dry slope (68.3) miss.
TABLE_GABC = 1.3775e7


def _half_unit(value: float, digits: int) -> float:
    """Half a unit in the last of ``digits`` significant digits of ``value`` (rounding tolerance)."""
    return 0.5 * 10.0 ** (math.floor(math.log10(abs(value))) - digits + 1)


def _operating_point(law: PolachLaw) -> tuple[float, ...]:
    s0, v, n0 = PAPER_S0, PAPER_V, PAPER_N0
    s_max, mu_max = adhesion_maximum(law, v, n0)
    return (
        law.friction(s0, v),
        law.epsilon(s0, v, n0),
        law.coefficient(s0, v, n0),
        law.slope(s0, v, n0),
        adhesion_damping(law, s0, v, n0, PAPER_R),
        mu_max,
        s_max,
    )


@pytest.mark.parametrize("kind", ["dry", "wet"])
def test_operating_point_load_independent_entries(kind: str) -> None:
    """parameters.md §3.1 operating point, the entries that do not depend on G a b c11 much: f(w), mu_max and
    s at max (and the wet mu(s0), printed with 2 digits), with the printed contact data, at half a unit of
    the last printed digit."""
    law = _law(kind, PAPER_CONTACT)
    f, _, mu, _, _, mu_max, s_max = _operating_point(law)
    f_ref, _, mu_ref, _, _, mu_max_ref, s_max_ref = OPERATING_POINT[kind]
    assert f == pytest.approx(f_ref, abs=_half_unit(f_ref, 3))
    assert mu_max == pytest.approx(mu_max_ref, abs=_half_unit(mu_max_ref, 3))
    assert s_max == pytest.approx(s_max_ref, abs=_half_unit(s_max_ref, 2))
    if kind == "wet":
        assert mu == pytest.approx(mu_ref, abs=_half_unit(mu_ref, 2))


@pytest.mark.parametrize("kind", ["dry", "wet"])
def test_operating_point_table_with_its_contact_stiffness(kind: str) -> None:
    """parameters.md §3.1 operating point, all entries to every printed digit (half a unit), with the
    contact stiffness G a b c11 = 1.3775e7 N that the table was evidently computed with (see TABLE_GABC).

    c11 is scaled so that G a b c11 = TABLE_GABC; a, b and G stay as printed."""
    contact = dataclasses.replace(PAPER_CONTACT, kalker_c11=TABLE_GABC / (80.8e9 * 8.30e-3 * 5.11e-3))
    law = _law(kind, contact)
    values = _operating_point(law)
    digits = (3, 3, 3 if kind == "dry" else 2, 3, 3, 3, 2)
    for value, ref, n in zip(values, OPERATING_POINT[kind], digits, strict=True):
        assert value == pytest.approx(ref, abs=_half_unit(ref, n))
    if kind == "dry":
        for v_kmh, b_ref in DRY_DAMPING_BY_SPEED.items():
            b = adhesion_damping(law, PAPER_S0, v_kmh * KMH, PAPER_N0, PAPER_R)
            assert b == pytest.approx(b_ref, abs=_half_unit(b_ref, 3))


@pytest.mark.xfail(
    strict=True,
    reason="parameters.md §3.1 operating-point table: eps, mu, dmu/ds and b were computed with "
    "G a b c11 ≈ 1.3775e7 N, 0.5 % above the product of its printed contact data (1.3708e7 N)",
)
@pytest.mark.parametrize("kind", ["dry", "wet"])
def test_operating_point_eps_entries_with_printed_contact(kind: str) -> None:
    """parameters.md §3.1 operating point, eps-dependent entries with the printed contact data, at half a
    unit of the last digit: a recorded discrepancy of the reference table (strict xfail, see TABLE_GABC)."""
    law = _law(kind, PAPER_CONTACT)
    _, eps, mu, slope, b, _, _ = _operating_point(law)
    _, eps_ref, mu_ref, slope_ref, b_ref, _, _ = OPERATING_POINT[kind]
    assert eps == pytest.approx(eps_ref, abs=_half_unit(eps_ref, 3))
    assert slope == pytest.approx(slope_ref, abs=_half_unit(slope_ref, 3))
    assert b == pytest.approx(b_ref, abs=_half_unit(b_ref, 3))
    if kind == "dry":
        assert mu == pytest.approx(mu_ref, abs=_half_unit(mu_ref, 3))


# --------------------------------------------------------------------------------------------------------
# Adhesion damping
# --------------------------------------------------------------------------------------------------------


@pytest.mark.parametrize("kind", ["dry", "wet"])
def test_adhesion_damping_formula(kind: str) -> None:
    """NOTES.md erratum 4: b = (dmu/ds)(s0) N0 r^2 / v (v in m/s) = 3.6 (dmu/ds) N0 r^2 / v_kmh."""
    law = _law(kind, PAPER_CONTACT)
    b = adhesion_damping(law, PAPER_S0, PAPER_V, PAPER_N0, PAPER_R)
    slope = law.slope(PAPER_S0, PAPER_V, PAPER_N0)
    assert b == pytest.approx(slope * PAPER_N0 * PAPER_R**2 / PAPER_V, rel=1e-14)
    assert b == pytest.approx(3.6 * slope * PAPER_N0 * PAPER_R**2 / 200.0, rel=1e-14)
    assert isinstance(b, float)


@pytest.mark.parametrize("kind", ["dry", "wet"])
@pytest.mark.parametrize("v_kmh", [40.0, 100.0, 200.0])
def test_adhesion_damping_changes_sign_past_maximum(kind: str, v_kmh: float) -> None:
    """NOTES.md erratum 4 / parameters.md §3.1: b > 0 below the adhesion maximum, b < 0 beyond it (not
    clipped), and b = 0 at the maximum itself (to 1e-9 of its value at s_max / 2)."""
    law = _law(kind, PAPER_CONTACT)
    v = v_kmh * KMH
    s_max, _ = adhesion_maximum(law, v, PAPER_N0)
    below = [adhesion_damping(law, s, v, PAPER_N0, PAPER_R) for s in s_max * np.array([0.1, 0.5, 0.9])]
    above = [adhesion_damping(law, s, v, PAPER_N0, PAPER_R) for s in s_max * np.array([1.1, 2.0, 5.0])]
    assert all(b > 0.0 for b in below)
    assert all(b < 0.0 for b in above)
    at_max = adhesion_damping(law, s_max, v, PAPER_N0, PAPER_R)
    assert abs(at_max) <= 1e-9 * below[1]
    # Odd law: the damping at -s0 (braking) equals that at +s0.
    assert adhesion_damping(law, -2.0 * s_max, v, PAPER_N0, PAPER_R) == pytest.approx(above[1], rel=1e-14)


# --------------------------------------------------------------------------------------------------------
# Contact patch, Hertz load scaling
# --------------------------------------------------------------------------------------------------------


def test_hertz_load_scaling() -> None:
    """Hertz theory: semi-axes scale with (N0/N_ref)^(1/3) (shape b/a fixed), so G a b c11 scales with
    (N0/N_ref)^(2/3) and, at B = 0, eps and the initial slope dmu/ds(0) with (N0/N_ref)^(-1/3)."""
    c = PAPER_CONTACT
    a8, b8 = c.semi_axes(8.0 * c.reference_load)
    assert a8 == pytest.approx(2.0 * c.semi_axis_longitudinal, rel=1e-14)
    assert b8 == pytest.approx(2.0 * c.semi_axis_lateral, rel=1e-14)
    assert c.semi_axes(c.reference_load) == (c.semi_axis_longitudinal, c.semi_axis_lateral)
    for ratio in (0.3, 0.5, 1.7, 3.0):
        a, b = c.semi_axes(ratio * c.reference_load)
        assert a == pytest.approx(c.semi_axis_longitudinal * ratio ** (1 / 3), rel=1e-14)
        assert b / a == pytest.approx(c.semi_axis_lateral / c.semi_axis_longitudinal, rel=1e-14)
        assert c.kalker_coefficient(ratio * c.reference_load) == pytest.approx(
            c.kalker_coefficient(c.reference_load) * ratio ** (2 / 3), rel=1e-13
        )
    law = dataclasses.replace(polach_dry(c), friction_decay=0.0)
    n_ref = c.reference_load
    for ratio in (0.5, 2.0):
        assert law.epsilon(0.003, 50.0, ratio * n_ref) == pytest.approx(
            law.epsilon(0.003, 50.0, n_ref) * ratio ** (-1 / 3), rel=1e-13
        )
        assert law.slope(0.0, 50.0, ratio * n_ref) == pytest.approx(
            law.slope(0.0, 50.0, n_ref) * ratio ** (-1 / 3), rel=1e-13
        )


# --------------------------------------------------------------------------------------------------------
# Parameter sets, interface, shapes
# --------------------------------------------------------------------------------------------------------


def test_parameter_sets() -> None:
    """benchmarks.md §9 / parameters.md §3.1 parameter table (Polach 2005), and the Open Rails linear laws
    (benchmarks.md §9: A = 0.4, B = 1.6 mu0 - 0.28, kA = 2.8 mu0 - 0.54, kS = 1.2 mu0 - 0.26) pass exactly
    through both sets."""
    dry = polach_dry(REF_CONTACT)
    wet = polach_wet(REF_CONTACT)
    assert (dry.k_adhesion, dry.k_slip, dry.static_friction) == (1.00, 0.40, 0.55)
    assert (dry.ratio_limit_friction, dry.friction_decay) == (0.40, 0.60)
    assert (wet.k_adhesion, wet.k_slip, wet.static_friction) == (0.30, 0.10, 0.30)
    assert (wet.ratio_limit_friction, wet.friction_decay) == (0.40, 0.20)
    for params in (POLACH_DRY, POLACH_WET):
        mu0 = params["static_friction"]
        assert params["ratio_limit_friction"] == pytest.approx(0.4, abs=1e-12)
        assert params["friction_decay"] == pytest.approx(1.6 * mu0 - 0.28, abs=1e-12)
        assert params["k_adhesion"] == pytest.approx(2.8 * mu0 - 0.54, abs=1e-12)
        assert params["k_slip"] == pytest.approx(1.2 * mu0 - 0.26, abs=1e-12)
        assert "Polach" in params["source"]
        assert "10.1016/j.wear.2004.03.046" in params["source"]
        assert "Open Rails" in params["source"]
        with pytest.raises(TypeError):
            params["k_slip"] = 0.5  # type: ignore[index]
    assert dry.k_adhesion == POLACH_DRY["k_adhesion"]
    assert wet.friction_decay == POLACH_WET["friction_decay"]


def test_interface_and_shapes() -> None:
    """CreepLaw protocol is satisfied; scalars give floats, arrays keep their shape."""
    law = polach_dry(REF_CONTACT)
    assert isinstance(law, CreepLaw)
    assert isinstance(law.coefficient(0.01, 30.0, REF_LOAD), float)
    assert isinstance(law.slope(0.01, 30.0, REF_LOAD), float)
    assert isinstance(law.epsilon(0.01, 30.0, REF_LOAD), float)
    s = np.linspace(-0.1, 0.1, 12).reshape(3, 4)
    for method in (law.coefficient, law.slope, law.epsilon):
        out = method(s, 30.0, REF_LOAD)
        assert isinstance(out, np.ndarray)
        assert out.shape == (3, 4)
        np.testing.assert_array_equal(out.ravel(), [method(x, 30.0, REF_LOAD) for x in s.ravel()])
    assert law.coefficient([0.01, 0.02], 30.0, REF_LOAD).shape == (2,)


# --------------------------------------------------------------------------------------------------------
# Bad input
# --------------------------------------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("call", "field"),
    [
        (lambda law: law.coefficient(0.01, 30.0, -1e5), "wheel_load"),
        (lambda law: law.slope(0.01, 30.0, 0.0), "wheel_load"),
        (lambda law: law.coefficient(0.01, 0.0, 1e5), "speed"),
        (lambda law: law.slope(0.01, -5.0, 1e5), "speed"),
        (lambda law: law.epsilon(0.01, math.nan, 1e5), "speed"),
        (lambda law: law.coefficient([0.01, math.nan], 30.0, 1e5), "creepage"),
        (lambda law: adhesion_damping(law, 0.01, 30.0, 1e5, 0.0), "wheel_radius"),
        (lambda law: adhesion_damping(law, 0.01, 0.0, 1e5, 0.6), "speed"),
        (lambda law: adhesion_damping(law, 0.01, 30.0, -1.0, 0.6), "wheel_load"),
        (lambda law: adhesion_damping(law, [0.01, 0.02], 30.0, 1e5, 0.6), "creepage"),
        (lambda law: adhesion_maximum(law, 0.0, 1e5), "speed"),
        (lambda law: adhesion_maximum(law, 30.0, 1e5, creepage_max=-1.0), "creepage_max"),
    ],
)
def test_bad_call_arguments(call, field: str) -> None:
    """Bad arguments raise ModelError naming the argument."""
    with pytest.raises(ModelError) as info:
        call(polach_dry(REF_CONTACT))
    assert info.value.field == field
    assert field in str(info.value)


@pytest.mark.parametrize(
    ("changes", "field"),
    [
        ({"k_slip": 0.5, "k_adhesion": 0.4}, "k_slip"),
        ({"k_slip": 0.0}, "k_slip"),
        ({"k_adhesion": -0.1}, "k_adhesion"),
        ({"k_adhesion": 1.2}, "k_adhesion"),
        ({"static_friction": 0.0}, "static_friction"),
        ({"ratio_limit_friction": 0.0}, "ratio_limit_friction"),
        ({"ratio_limit_friction": 1.5}, "ratio_limit_friction"),
        ({"friction_decay": -0.1}, "friction_decay"),
        ({"friction_decay": math.inf}, "friction_decay"),
        ({"contact": None}, "contact"),
    ],
)
def test_bad_law_parameters(changes: dict, field: str) -> None:
    """Polach's conditions (0 < kS <= kA <= 1, 0 < A <= 1, B >= 0, mu0 > 0): ModelError naming the field."""
    with pytest.raises(ModelError) as info:
        dataclasses.replace(polach_dry(REF_CONTACT), **changes)
    assert info.value.field == field


@pytest.mark.parametrize(
    "field", ["semi_axis_longitudinal", "semi_axis_lateral", "reference_load", "shear_modulus", "kalker_c11"]
)
@pytest.mark.parametrize("value", [0.0, -1.0, math.nan, math.inf])
def test_bad_contact(field: str, value: float) -> None:
    """Every contact field must be finite and > 0; the ModelError names it."""
    with pytest.raises(ModelError) as info:
        dataclasses.replace(REF_CONTACT, **{field: value})
    assert info.value.field == field


def test_frozen() -> None:
    """Laws and contacts are immutable values (frozen dataclasses)."""
    law = polach_dry(REF_CONTACT)
    with pytest.raises(dataclasses.FrozenInstanceError):
        law.k_slip = 0.3  # type: ignore[misc]
    with pytest.raises(dataclasses.FrozenInstanceError):
        REF_CONTACT.kalker_c11 = 3.0  # type: ignore[misc]
