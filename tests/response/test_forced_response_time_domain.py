"""The steady solution of eq. (27)-(28) is a trajectory of eq. (23), and the time grid resolves Tab. 2.

Eq. (23) ``M q'' + (omega_0 G + B) q' + K q = f(t)`` with ``f(t) = sum_k Re{f_k e^{i w_k t}}`` (eq. 22,
erratum 5) is integrated by ``scipy.integrate.solve_ivp`` from ``q(0) = sum_k Re{q_k}``,
``q'(0) = sum_k Re{i w_k q_k}``.  By uniqueness of the initial value problem the exact trajectory *is*
the steady solution, whatever the homogeneous modes (the 109E's rigid-body root lambda = 0 included:
the steady solution has no drift component, and a linear ODE has one solution per initial state).

Tolerance: Radau (order 5, L-stable, exact constant Jacobian) with ``rtol = 1e-9`` and an absolute
tolerance of 1e-12 of each part's amplitude keeps every local error below ~1e-9 of the amplitude; for a
stable linear system the global error is at most the accumulated local errors, which over the ~4e3
steps of four 663 Hz periods stays well below 1e-7 = 100 rtol (observed: 2e-10).  A wrong steady
solution (the other sign of eq. 28's sine term, or one harmonic missing from the start) departs by
O(1e-2 .. 1) of the amplitude, which the same tolerance detects.
"""

from __future__ import annotations

import math
import time

import numpy as np
import pytest
from forced_response_cases import (
    TAB2_HZ,
    drive_109e,
    excitation,
    first_order,
    gear_force_row,
    single_threaded_blas,
    steady_state,
    two_mass_chain,
)
from scipy.integrate import solve_ivp

from locodrive.analysis.response import harmonic_response, pulsation_excitation, time_grid
from locodrive.errors import ModelError
from locodrive.system import LinearSystem

TRAJECTORY_REL = 1e-7  # 100 x rtol, see module docstring


@pytest.fixture(autouse=True, scope="module")
def _one_blas_thread():
    with single_threaded_blas():
        yield


def integrate_from_steady_start(response, periods: float, method: str = "Radau", perturb=None):
    """Integrate eq. (23) from the steady state at t = 0; errors relative to the largest amplitudes."""
    system = response.system
    n = system.size
    rhs, jac = first_order(system, response.excitation.forces, response.omegas)
    x0 = steady_state(response, 0.0)[:, 0]
    if perturb is not None:
        x0 = x0 + perturb
    q_scale = np.max(np.abs(response.amplitudes))
    v_scale = np.max(np.abs(response.omegas[None, :] * response.amplitudes))
    atol = np.concatenate([np.full(n, 1e-12 * q_scale), np.full(n, 1e-12 * v_scale)])
    t_end = periods / float(np.min(response.frequencies_hz))
    t_eval = np.linspace(0.0, t_end, 301)
    kwargs = {"jac": jac} if method == "Radau" else {}
    sol = solve_ivp(rhs, (0.0, t_end), x0, method=method, t_eval=t_eval, rtol=1e-9, atol=atol, **kwargs)
    assert sol.status == 0, sol.message
    exact = steady_state(response, sol.t)
    err_q = np.max(np.abs(sol.y[:n] - exact[:n])) / q_scale
    err_v = np.max(np.abs(sol.y[n:] - exact[n:])) / v_scale
    return sol, exact, err_q, err_v


def test_steady_solution_satisfies_eq23_pointwise_on_109e():
    """Residual of eq. (23) at 200 instants, with q, q', q'' of eq. (28) differentiated analytically."""
    drive = drive_109e()
    resp = harmonic_response(drive, pulsation_excitation(drive))
    s = drive.system
    times = np.linspace(0.0, 0.01, 200)
    phase = np.exp(1j * np.outer(resp.omegas, times))
    q = (resp.amplitudes @ phase).real
    v = ((1j * resp.omegas * resp.amplitudes) @ phase).real
    a = ((-(resp.omegas**2) * resp.amplitudes) @ phase).real
    f = (resp.excitation.forces @ phase).real
    residual = s.mass @ a + s.velocity_matrix @ v + s.stiffness @ q - f
    # 1e-9 of the largest term (inertia, elastic or external force): round-off of eq. (27)'s solve
    terms = max(np.max(np.abs(s.mass @ a)), np.max(np.abs(s.stiffness @ q)), np.max(np.abs(f)))
    assert np.max(np.abs(residual)) < 1e-9 * terms


def test_steady_solution_is_a_trajectory_of_the_109e():
    """Radau with the constant Jacobian over four periods of 663 Hz (about 7 s on one core)."""
    drive = drive_109e()
    resp = harmonic_response(drive, pulsation_excitation(drive))
    start = time.perf_counter()
    sol, _, err_q, err_v = integrate_from_steady_start(resp, periods=4.0)
    elapsed = time.perf_counter() - start
    assert err_q < TRAJECTORY_REL, f"{err_q:.2e} after {elapsed:.1f} s"
    assert err_v < TRAJECTORY_REL, f"{err_v:.2e} after {elapsed:.1f} s"
    # the gear force k_G d_n along the trajectory is the steady one of eq. (28)
    n = drive.system.size
    force = gear_force_row(drive.system) @ sol.y[:n]
    expected = resp.time_course(resp.gear_force(), sol.t)
    assert np.max(np.abs(force - expected)) < TRAJECTORY_REL * np.max(np.abs(expected))
    # sensitivity: the other sign of the sine term in eq. (28) is far off the trajectory
    wt = np.outer(resp.omegas, sol.t)
    wrong = resp.amplitudes.real @ np.cos(wt) + resp.amplitudes.imag @ np.sin(wt)
    assert np.max(np.abs(sol.y[:n] - wrong)) > 1e-2 * np.max(np.abs(resp.amplitudes))


def gyroscopic_chain() -> LinearSystem:
    """The 2-DOF chain with light damping plus a skew velocity term: a non-symmetric C = G + B."""
    base = two_mass_chain(3.0, 0.5, 9.0e4, 2.0e4, c1=4.0, c2=0.5)
    return LinearSystem(
        mass=base.mass,
        stiffness=base.stiffness,
        damping=base.damping,
        gyroscopic=np.array([[0.0, 0.02], [-0.02, 0.0]]),
        spin_speed=100.0,
        dofs=base.dofs,
        components=base.components,
    )


def chain_response():
    freqs = np.array([11.0, 26.0, 37.0])
    forces = np.array([[1.0, 0.5j, -0.2], [0.3, 0.0, 1.0j]])
    return harmonic_response(gyroscopic_chain(), excitation(freqs, forces))


def test_steady_solution_is_a_trajectory_of_a_reduced_gyroscopic_chain():
    """Non-stiff 2-DOF case: DOP853 (order 8), rtol 1e-9, six periods of 11 Hz (observed error 8e-9)."""
    _, _, err_q, err_v = integrate_from_steady_start(chain_response(), periods=6.0, method="DOP853")
    assert err_q < TRAJECTORY_REL
    assert err_v < TRAJECTORY_REL


def test_time_integration_detects_a_wrong_start():
    """Sensitivity: starting without the 26 Hz harmonic's contribution leaves the steady solution."""
    resp = chain_response()
    k = 1
    qk = resp.amplitudes[:, k]
    perturb = -np.concatenate([qk.real, (1j * resp.omegas[k] * qk).real])
    _, _, err_q, err_v = integrate_from_steady_start(resp, periods=6.0, method="DOP853", perturb=perturb)
    assert max(err_q, err_v) > 1e3 * TRAJECTORY_REL


# ---------------------------------------------------------------------------------------------------------
# 7. time grid


def test_default_time_grid_resolves_the_highest_harmonic():
    t = time_grid(np.array(TAB2_HZ))
    assert t[0] == 0.0
    assert t[-1] == pytest.approx(0.01, abs=1e-15)  # Fig. 8: t in <0, 0.01> s
    dt = np.diff(t)
    assert np.allclose(dt, dt[0], rtol=1e-9)
    assert 1.0 / (max(TAB2_HZ) * dt.max()) >= 20.0  # at least 20 samples per 2541 Hz period


@pytest.mark.parametrize("t_end", [1e-4, 0.02, 0.1])
def test_time_grid_scales_with_end_time(t_end):
    t = time_grid(np.array(TAB2_HZ), t_end=t_end)
    assert t[-1] == pytest.approx(t_end, rel=1e-12)
    assert 1.0 / (max(TAB2_HZ) * np.diff(t).max()) >= 20.0


@pytest.mark.parametrize("t_end", [0.0, -0.01, math.nan])
def test_time_grid_refuses_a_bad_end_time(t_end):
    with pytest.raises(ModelError, match="t-end"):
        time_grid(np.array(TAB2_HZ), t_end=t_end)
