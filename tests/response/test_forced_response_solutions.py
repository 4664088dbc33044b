"""Steady harmonic response (paper sec. 6, eqs. 26-28): direct vs modal, closed forms, linearity, resonance.

References:
- 1-DOF ``m x'' + c x' + k x = F e^{i w t}``: ``X = F / (k - m w^2 + i c w)``, so
  ``|X| = F / sqrt((k - m w^2)^2 + (c w)^2)`` and ``arg X = -atan2(c w, k - m w^2)`` (the response lags).
- Eq. (28) with erratum 5: ``x(t) = Re{X e^{i w t}} = Re{X} cos wt - Im{X} sin wt``.
- 2-DOF chain: ``Z X = F`` with the 2x2 dynamic stiffness of eq. (27) solved by Cramer's rule;
  the undamped absorber (c2 = 0) at ``w^2 = k2 / m2`` gives ``X1 = 0`` and ``X2 = -F1 / k2`` (tuned
  absorber, Den Hartog, Mechanical Vibrations, sec. 3.2), so the absorber spring carries ``F1``.
- Natural frequencies of the undamped 2-DOF chain: roots of ``det(K - w^2 M) = 0``, a quadratic in w^2.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from forced_response_cases import (
    TAB2_HZ,
    drive_109e,
    excitation,
    oscillator,
    random_gyroscopic_system,
    single_threaded_blas,
    two_mass_chain,
)

from locodrive.analysis.eigen import conservative_modes
from locodrive.analysis.response import harmonic_response, pulsation_excitation
from locodrive.analysis.state_space import modal_state_space
from locodrive.errors import AnalysisError, ModelError

TRANSLATIONS = ("u", "v", "w")


@pytest.fixture(autouse=True, scope="module")
def _one_blas_thread():
    with single_threaded_blas():
        yield


def assert_same_amplitudes(direct, modal, classes, rel=1e-6, floor=1e-12):
    """Per coordinate ``|dq| <= rel |q| + floor * max|q|`` over the coordinates of the same unit.

    The floor: the modal sum adds 2n terms, each carrying round-off of ~1e-16 of the largest amplitude;
    coordinates that are 1e-8 of the largest (the wheelset at 2541 Hz, isolated behind the clutches) can
    only be compared absolutely.  Observed on the 109E: |dq| ~ 1e-13 of the class maximum.
    """
    for idx in classes:
        qd, qm = direct[idx], modal[idx]
        scale = np.max(np.abs(qd), axis=0, keepdims=True)
        assert np.all(np.abs(qd - qm) <= rel * np.abs(qd) + floor * scale)


def unit_classes(system):
    """Coordinate indices grouped by unit: translations [m] and rotations [rad]."""
    trans = [d.index for d in system.dofs if d.coordinate in TRANSLATIONS]
    rot = [d.index for d in system.dofs if d.coordinate not in TRANSLATIONS]
    return [c for c in (trans, rot) if c]


# ---------------------------------------------------------------------------------------------------------
# 1. direct solve == modal superposition


@pytest.mark.parametrize("speed_kmh", [200.0, 120.0])
@pytest.mark.parametrize("s0", [0.002, 0.005])
def test_direct_and_modal_agree_on_109e(s0, speed_kmh):
    drive = drive_109e(s0, speed_kmh)
    exc = pulsation_excitation(drive)
    direct = harmonic_response(drive, exc, method="direct")
    modal = harmonic_response(drive, exc, method="modal")
    assert direct.method == "direct"
    assert modal.method == "modal"
    assert direct.amplitudes.shape == (127, 5)
    assert_same_amplitudes(direct.amplitudes, modal.amplitudes, unit_classes(drive.system))
    np.testing.assert_allclose(modal.gear_force(), direct.gear_force(), rtol=1e-6, atol=0)
    assert np.all(np.abs(direct.gear_force()) > 0)


@pytest.mark.parametrize(("seed", "n"), [(1, 3), (2, 4), (3, 6), (4, 8), (5, 8)])
def test_direct_and_modal_agree_on_random_gyroscopic_systems(seed, n):
    rng = np.random.default_rng(seed)
    system = random_gyroscopic_system(rng, n)
    assert np.allclose(system.gyroscopic, -system.gyroscopic.T)
    assert np.min(np.linalg.eigvalsh(system.damping)) > -1e-12
    lam = modal_state_space(system).eigenvalues
    gaps = np.abs(lam[:, None] - lam[None, :])
    np.fill_diagonal(gaps, np.inf)
    assert gaps.min() > 1e-3 * np.abs(lam).max()  # distinct roots: superposition is well conditioned
    beta = np.abs(lam.imag)
    freqs = rng.uniform(0.5 * beta.min(), 1.5 * beta.max(), size=4) / (2 * np.pi)
    forces = rng.normal(size=(n, 4)) + 1j * rng.normal(size=(n, 4))
    exc = excitation(freqs, forces)
    direct = harmonic_response(system, exc, "direct")
    modal = harmonic_response(system, exc, "modal")
    assert_same_amplitudes(direct.amplitudes, modal.amplitudes, [list(range(n))])
    np.testing.assert_allclose(modal.gear_force(), direct.gear_force(), rtol=1e-6, atol=0)


def test_unknown_method_is_refused():
    system = oscillator(1.0, 0.1, 100.0)
    with pytest.raises(ModelError, match="method"):
        harmonic_response(system, excitation([1.0], [1.0]), method="fft")


# ---------------------------------------------------------------------------------------------------------
# 2. closed forms


M1, C1, K1 = 2.0, 3.0, 5.0e3  # omega_n = 50 rad/s, D = c / (2 sqrt(k m)) = 0.015


@pytest.mark.parametrize("ratio", [0.3, 0.999, 1.0, 1.7, 4.0])
def test_oscillator_amplitude_and_phase(ratio):
    w = ratio * math.sqrt(K1 / M1)
    force = 7.0
    resp = harmonic_response(oscillator(M1, C1, K1), excitation([w / (2 * math.pi)], [force]))
    x = resp.coordinate(1)[0]
    amplitude = force / math.sqrt((K1 - M1 * w**2) ** 2 + (C1 * w) ** 2)
    phase = -math.atan2(C1 * w, K1 - M1 * w**2)
    assert abs(x) == pytest.approx(amplitude, rel=1e-12)
    assert np.angle(x) == pytest.approx(phase, rel=1e-12, abs=1e-14)
    assert -math.pi <= phase <= 0.0  # the displacement lags the force
    if ratio == 1.0:
        assert phase == pytest.approx(-math.pi / 2, rel=1e-12)


def test_oscillator_time_course_follows_eq28_and_solves_the_ode():
    w = 1.3 * math.sqrt(K1 / M1)
    force = 7.0 * np.exp(0.4j)
    resp = harmonic_response(oscillator(M1, C1, K1), excitation([w / (2 * math.pi)], [force]))
    x_hat = resp.coordinate("osc.phi1")
    assert x_hat.shape == (1,)
    times = np.linspace(0.0, 0.5, 1001)
    course = resp.time_course(x_hat, times)
    # eq. (28): Re{X} cos wt - Im{X} sin wt
    eq28 = x_hat[0].real * np.cos(w * times) - x_hat[0].imag * np.sin(w * times)
    np.testing.assert_allclose(course, eq28, rtol=0, atol=1e-13 * abs(x_hat[0]))
    # the closed form |X| cos(wt + arg F + phi) satisfies m x'' + c x' + k x = Re{F e^{iwt}} pointwise
    amp = abs(force) / math.sqrt((K1 - M1 * w**2) ** 2 + (C1 * w) ** 2)
    arg = w * times + np.angle(force) - math.atan2(C1 * w, K1 - M1 * w**2)
    x, v, a = amp * np.cos(arg), -amp * w * np.sin(arg), -amp * w**2 * np.cos(arg)
    residual = M1 * a + C1 * v + K1 * x - (force * np.exp(1j * w * times)).real
    assert np.max(np.abs(residual)) < 1e-10 * abs(force)
    np.testing.assert_allclose(course, x, rtol=0, atol=1e-12 * amp)
    # the opposite sign of the sine term (the paper's printed form without erratum 5 read as e^{-iwt})
    wrong = x_hat[0].real * np.cos(w * times) + x_hat[0].imag * np.sin(w * times)
    assert np.max(np.abs(wrong - x)) > 0.1 * amp


def cramer_2x2(m1, m2, k1, k2, c1, c2, w, f1, f2):
    """X = Z^-1 F for the chain of two_mass_chain, by Cramer's rule."""
    z11 = k1 + k2 - m1 * w**2 + 1j * w * (c1 + c2)
    z12 = z21 = -(k2 + 1j * w * c2)
    z22 = k2 - m2 * w**2 + 1j * w * c2
    det = z11 * z22 - z12 * z21
    return (f1 * z22 - z12 * f2) / det, (z11 * f2 - z21 * f1) / det


CHAIN = {"m1": 3.0, "m2": 0.5, "k1": 9.0e4, "k2": 2.0e4}


@pytest.mark.parametrize(("c1", "c2"), [(0.0, 0.0), (4.0, 0.0), (4.0, 1.5), (0.0, 2.5)])
@pytest.mark.parametrize("method", ["direct", "modal"])
def test_two_mass_chain_matches_cramer(c1, c2, method):
    system = two_mass_chain(**CHAIN, c1=c1, c2=c2)
    f = np.array([1.0, 0.3j])
    freqs = np.array([3.0, 17.0, 25.0, 41.0, 80.0])  # around and between both modes (~24 and ~34 Hz)
    resp = harmonic_response(system, excitation(freqs, np.repeat(f[:, None], freqs.size, 1)), method)
    for k, fk in enumerate(freqs):
        x1, x2 = cramer_2x2(**CHAIN, c1=c1, c2=c2, w=2 * math.pi * fk, f1=f[0], f2=f[1])
        assert resp.coordinate(1)[k] == pytest.approx(x1, rel=1e-9)
        assert resp.coordinate("chain.phi2")[k] == pytest.approx(x2, rel=1e-9)
        assert resp.gear_force()[k] == pytest.approx(CHAIN["k2"] * (x1 - x2), rel=1e-9)


@pytest.mark.parametrize("c1", [0.0, 6.0])
def test_tuned_absorber_antiresonance(c1):
    m1, m2, k1, k2 = CHAIN["m1"], CHAIN["m2"], CHAIN["k1"], CHAIN["k2"]
    f_anti = math.sqrt(k2 / m2) / (2 * math.pi)
    f1 = 2.0
    resp = harmonic_response(two_mass_chain(m1, m2, k1, k2, c1=c1), excitation([f_anti], [f1, 0.0]))
    x1, x2 = resp.coordinate(1)[0], resp.coordinate(2)[0]
    # closed form at w^2 = k2/m2: X1 = 0, X2 = -F1/k2; the absorber spring carries the whole force
    assert abs(x1) < 1e-10 * f1 / k2
    assert x2 == pytest.approx(-f1 / k2, rel=1e-10)
    assert resp.gear_force()[0] == pytest.approx(f1, rel=1e-10)
    # Cramer at the same frequency agrees, and the driven mass really is at a minimum
    c_x1, c_x2 = cramer_2x2(m1, m2, k1, k2, c1, 0.0, 2 * math.pi * f_anti, f1, 0.0)
    assert abs(c_x1) < 1e-10 * f1 / k2
    assert x2 == pytest.approx(c_x2, rel=1e-10)
    near = harmonic_response(
        two_mass_chain(m1, m2, k1, k2, c1=c1), excitation([0.98 * f_anti, 1.02 * f_anti], [[f1, f1], [0, 0]])
    )
    assert np.all(np.abs(near.coordinate(1)) > 1e3 * abs(x1))


# ---------------------------------------------------------------------------------------------------------
# 4. linearity


@pytest.mark.parametrize("method", ["direct", "modal"])
def test_doubling_eta_doubles_every_amplitude(method):
    """Eq. (27) is linear in f_k = M0 eta_k e: every coordinate and the gear force double (1e-12)."""
    drive = drive_109e()
    one = pulsation_excitation(drive)
    two = pulsation_excitation(drive, amplitude_scale=2.0)
    np.testing.assert_allclose(two.forces, 2.0 * one.forces, rtol=1e-12, atol=0)
    r1, r2 = harmonic_response(drive, one, method), harmonic_response(drive, two, method)
    np.testing.assert_allclose(r2.amplitudes, 2.0 * r1.amplitudes, rtol=1e-12, atol=0)
    np.testing.assert_allclose(r2.gear_force(), 2.0 * r1.gear_force(), rtol=1e-12, atol=0)
    for name in ("bearing B1 n3", "bearing B2 n14"):
        np.testing.assert_allclose(
            r2.coupling_forces(name), 2.0 * r1.coupling_forces(name), rtol=1e-12, atol=0
        )


# ---------------------------------------------------------------------------------------------------------
# 5. resonance refused


def chain_natural_frequencies_hz(m1, m2, k1, k2):
    """Roots of det(K - w^2 M) = m1 m2 w^4 - (m1 k22 + m2 k11) w^2 + (k11 k22 - k12^2) = 0."""
    k11, k22, k12 = k1 + k2, k2, -k2
    b = m1 * k22 + m2 * k11
    disc = math.sqrt(b * b - 4 * m1 * m2 * (k11 * k22 - k12 * k12))
    return [math.sqrt((b + s * disc) / (2 * m1 * m2)) / (2 * math.pi) for s in (-1, 1)]


@pytest.mark.parametrize("mode", [0, 1])
@pytest.mark.parametrize("method", ["direct", "modal"])
def test_harmonic_at_undamped_natural_frequency_is_refused(mode, method):
    f_n = chain_natural_frequencies_hz(**CHAIN)[mode]
    system = two_mass_chain(**CHAIN)
    with pytest.raises(AnalysisError, match="resonance") as info:
        harmonic_response(system, excitation([100.0, f_n], [[1.0, 1.0], [0.0, 0.0]]), method)
    assert f"{f_n:.6g} Hz" in str(info.value)
    # 1e-6 off the root the response is finite and equals Cramer's rule
    off = f_n * (1 + 1e-6)
    resp = harmonic_response(system, excitation([off], [1.0, 0.0]), method)
    x1, _ = cramer_2x2(**CHAIN, c1=0.0, c2=0.0, w=2 * math.pi * off, f1=1.0, f2=0.0)
    assert resp.coordinate(1)[0] == pytest.approx(x1, rel=1e-6)


def test_conservative_109e_resonance_is_refused_with_the_frequency():
    drive = drive_109e()
    conservative = drive.conservative()
    f_n = conservative_modes(conservative).frequencies_hz[20]
    forces = pulsation_excitation(drive).forces[:, :1]
    with pytest.raises(AnalysisError, match="resonance") as info:
        harmonic_response(conservative, excitation([f_n], forces))
    assert f"{f_n:.6g} Hz" in str(info.value)
    # off resonance the direct solve works; modal superposition is refused (double root 0: defective)
    resp = harmonic_response(conservative, excitation([1.01 * f_n], forces))
    assert resp.modal is None
    assert np.all(np.isfinite(resp.amplitudes))
    with pytest.raises(AnalysisError, match="defective"):
        harmonic_response(conservative, excitation([1.01 * f_n], forces), method="modal")


def test_damped_109e_undamped_root_is_refused():
    """The damped 109E has exactly undamped roots (D ~ 1e-16: modes without any damper's motion)."""
    drive = drive_109e()
    lam = modal_state_space(drive.system).eigenvalues
    upper = lam[lam.imag > 0]
    undamped = upper[np.abs(upper.real) <= 1e-12 * np.abs(upper)]
    assert undamped.size > 0
    f_n = float(np.min(undamped.imag)) / (2 * math.pi)
    assert f_n > max(TAB2_HZ)  # the Tab. 2 harmonics themselves are not affected
    with pytest.raises(AnalysisError, match="resonance") as info:
        harmonic_response(drive, excitation([f_n], pulsation_excitation(drive).forces[:, :1]))
    assert f"{f_n:.6g} Hz" in str(info.value)
