"""Transient simulation against independent references (issue 11's checks).

- ``linear=True`` from static equilibrium under the nominal torque: after the transients decay, the
  gear-force amplitude of each pulsation harmonic (least-squares fit of the time series) equals the
  steady harmonic response (:func:`locodrive.analysis.response.harmonic_response`, a direct solve of
  eq. 27) within 1 %, with the same damping.
- Free decay: the poles identified from the simulated axle and clutch torques by the matrix-pencil
  method (Y. Hua, T. K. Sarkar, IEEE Trans. ASSP 38 (1990) 814-824; implemented here, not in the code)
  equal the damped eigenvalues of :func:`locodrive.analysis.modal.modal_analysis` within 1 % in
  frequency and decay rate, for the wheelset twist and the drive torsion modes.
- Energy balance: work of the air-gap torque = change of kinetic + strain energy + energy taken by the
  dampers and the creep forces, within 1e-4 relative, computed from the physical coordinates (full M,
  K, B) with the trapezoidal rule.
- Adhesion limit: below the stability map's boundary creepage a perturbation decays, above it the
  wheelset twist grows at the unstable root's frequency into a limit cycle whose amplitude converges
  with the time step and the basis size.
- Backlash with zero clearance equals the linear mesh.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

import locodrive as ld
from locodrive.analysis.modal import modal_analysis
from locodrive.analysis.response import harmonic_response, pulsation_excitation
from locodrive.drive.system import DampingChoice, drive_system
from locodrive.modelfile import load_model
from locodrive.simulate import load_scenario, scenario_from_toml, simulate
from locodrive.simulate.loads import energy_balance
from locodrive.simulate.scenario import Backlash, TimeLaw
from locodrive.studies.stability import stability_map


@pytest.fixture(scope="module")
def model():
    return load_model(None)


def harmonic_fit(t, y, frequencies_hz):
    """Least-squares complex amplitudes a_k of y = c + sum Re(a_k exp(i w_k t))."""
    cols = [np.ones_like(t)]
    for f in frequencies_hz:
        cols += [np.cos(2 * np.pi * f * t), np.sin(2 * np.pi * f * t)]
    coef, *_ = np.linalg.lstsq(np.column_stack(cols), y, rcond=None)
    return coef[1::2] - 1j * coef[2::2]


def test_linear_run_reproduces_harmonic_response(model):
    damping = DampingChoice(modal_ratio=0.02)
    result = simulate(model, load_scenario("pulsation"), linear=True, damping=damping, t_end=0.12)
    drive = drive_system(model, damping=damping)
    excitation = pulsation_excitation(drive)
    reference = harmonic_response(drive, excitation).gear_force()
    late = result.times > 0.07  # a 600 Hz mode with zeta = 0.02 has decayed to exp(-0.02 2pi 600 0.07) = 5e-3
    fitted = harmonic_fit(result.times[late], result.gear_force()[late], excitation.frequencies_hz)
    np.testing.assert_allclose(np.abs(fitted), np.abs(reference), rtol=0.01)
    np.testing.assert_allclose(np.angle(fitted / reference), 0.0, atol=0.01)
    assert "modal damping zeta = 0.02" in result.setup.drive.damping_label


def matrix_pencil(y, dt, order_tolerance=1e-9):
    """Continuous-time poles [rad/s] of a sampled sum of damped exponentials (Hua & Sarkar 1990).

    The pencil parameter n/5 instead of the noise-optimal n/3..n/2: the record is free of noise, any
    pencil above the model order resolves the poles, and the SVD is five times cheaper (the drive modes'
    real parts within 0.18 % instead of 0.11 % on the decay test below).
    """
    n = y.size
    pencil = n // 5
    hankel = np.lib.stride_tricks.sliding_window_view(y, pencil + 1)
    _, s, vh = np.linalg.svd(hankel, full_matrices=False)
    order = int(np.sum(s > order_tolerance * s[0]))
    v = vh[:order].T
    v1, v2 = v[:-1], v[1:]
    z = np.linalg.eigvals(np.linalg.pinv(v1) @ v2)
    return np.log(z.astype(complex)) / dt


def torsion_share(mode):
    return sum(m.get("torsion", 0.0) for m in mode.energy.kinetic_by_motion.values())


def test_free_decay_matches_damped_eigenvalues(model):
    # The paper's damping: the calibrated 109E has two torsional drive modes 1.9 Hz apart (98 and 100 Hz),
    # which a decay record separates only while they ring for longer than 1 / 1.9 Hz; with the structural
    # damping (D ~ 0.06) they fade within 30 ms.
    model = ld.apply_damping(model, "paper")
    scenario = scenario_from_toml(
        """
name = "free decay"
t_end_s = 1.0
dt_s = 2e-4
[torque]
harmonics = false
[perturbation]
wheel_twist_rate_rad_s = 0.05
[reduction]
cutoff_hz = 1200
static_correction = false
"""
    )
    result = simulate(model, scenario, linear=True)
    # The static level is the pole at 0; the decaying modes are the others.
    poles = np.concatenate(
        [
            matrix_pencil(result.axle_torque(), result.setup.step),
            matrix_pencil(result.clutch_torque(), result.setup.step),
        ]
    )
    modal = modal_analysis(drive_system(model))
    twist = [
        m for m in modal.modes if m.energy.kinetic_by_subsystem.get("wheelset", 0) > 0.9 and not m.overdamped
    ]
    drive_modes = [m for m in modal.modes if 60 < m.f_conservative_hz < 200 and torsion_share(m) > 0.25]
    targets = twist[:1] + drive_modes
    assert twist
    assert drive_modes
    for mode in targets:
        lam = mode.eigenvalue
        nearest = poles[np.argmin(np.abs(poles - lam))]
        assert abs(nearest.imag - lam.imag) <= 0.01 * abs(lam.imag), (mode.index, nearest, lam)
        assert abs(nearest.real - lam.real) <= 0.01 * abs(lam.real), (mode.index, nearest, lam)


def test_energy_balance_nonlinear_run(model):
    scenario = dataclasses.replace(
        load_scenario("wet-patch"),
        t_end_s=0.08,
        dt_s=1e-5,
        torque_factor=TimeLaw((0.0, 0.03, 0.06), (1.0, 1.6, 1.2)),
        wet_fraction=TimeLaw((0.0, 0.02, 0.05), (0.0, 1.0, 0.5)),
        slip_control=None,
    )
    balance = energy_balance(simulate(model, scenario))
    assert balance.relative_residual < 1e-4, balance
    assert balance.creep_dissipation != 0.0
    assert balance.damping_dissipation > 0.0


def test_energy_balance_backlash_reversal(model):
    # The drive follows the reversal through its overdamped torsion mode (the soft disc clutch of the
    # calibrated 109E): the loaded flank opens and the other flank is struck within the scenario's 0.3 s.
    scenario = load_scenario("backlash-reversal")
    result = simulate(model, scenario)
    force = result.gear_force()
    assert np.any(force == 0.0), "the reversal must open the mesh"
    assert force[0] < 0.0 < force[-1], "traction flank first, braking flank at the end"
    balance = energy_balance(result)
    assert balance.relative_residual < 1e-4, balance


def test_zero_clearance_backlash_is_the_linear_mesh(model):
    base = load_scenario("pulsation")
    linear_mesh = simulate(model, base, t_end=0.01)
    backlash = simulate(model, dataclasses.replace(base, backlash=Backlash(clearance_m=0.0)), t_end=0.01)
    scale = np.max(np.abs(linear_mesh.gear_force()))
    np.testing.assert_allclose(backlash.gear_force(), linear_mesh.gear_force(), rtol=0, atol=1e-9 * scale)
    np.testing.assert_allclose(backlash.axle_torque(), linear_mesh.axle_torque(), rtol=0, atol=1e-9 * scale)


def limit_scenario(s0: float, dt: float, cutoff: float, t_end: float = 4.0):
    return scenario_from_toml(
        f"""
name = "limit cycle"
t_end_s = {t_end}
dt_s = {dt}
dt_out_s = 2e-4
[start]
creepage = {s0}
[torque]
harmonics = false
[perturbation]
wheel_twist_rate_rad_s = 0.5
[reduction]
cutoff_hz = {cutoff}
"""
    )


def window_amplitudes(result, width=0.25):
    t, y = result.times, result.axle_torque()
    starts = np.arange(0.0, t[-1] - width + 1e-9, width)
    return np.array([np.ptp(y[(t >= a) & (t < a + width)]) / 2 for a in starts])


@pytest.mark.slow
def test_adhesion_limit_decay_below_and_limit_cycle_above_the_boundary(model):
    speed = model.operating_point.speed
    boundary = stability_map(
        model, np.geomspace(0.005, 0.05, 12), [speed], rails=("model",), progress=False, workers=1
    ).boundaries[0]
    s_star = boundary.creepage
    assert boundary.adhesion_maximum_creepage < s_star < 0.05

    below = window_amplitudes(simulate(model, limit_scenario(0.8 * s_star, 1e-4, 300.0, t_end=1.5)))
    assert np.all(np.diff(below) < 0), below
    assert below[-1] < 0.1 * below[0], below

    above = simulate(model, limit_scenario(1.3 * s_star, 1e-4, 300.0))
    amp = window_amplitudes(above)
    assert amp[2] > 1.5 * amp[0], "the twist must grow first"
    assert abs(amp[-1] / amp[-2] - 1.0) < 1e-3, "and saturate"

    # Frequency of the growth against the unstable root of the linearized drive at that creepage.
    point = dataclasses.replace(model.operating_point, creepage=1.3 * s_star)
    lam = modal_analysis(drive_system(model, point)).damped.eigenvalues
    unstable = lam[np.argmax(lam.real)]
    assert unstable.real > 0
    t, y = above.times, above.axle_torque()
    early = (t > 0.05) & (t < 0.75)
    centred = y[early] - np.mean(y[early])
    crossings = np.flatnonzero(np.diff(np.sign(centred)) > 0)
    f_sim = (crossings.size - 1) / (t[early][crossings[-1]] - t[early][crossings[0]])
    assert abs(f_sim - unstable.imag / (2 * np.pi)) < 0.01 * unstable.imag / (2 * np.pi)

    # Converged with time step and basis size.
    finer = window_amplitudes(simulate(model, limit_scenario(1.3 * s_star, 5e-5, 300.0)))
    larger = window_amplitudes(simulate(model, limit_scenario(1.3 * s_star, 1e-4, 1000.0)))
    assert abs(finer[-1] / amp[-1] - 1.0) < 1e-3
    assert abs(larger[-1] / amp[-1] - 1.0) < 1e-3
