"""Gear forces of the studies (locodrive.studies.forces) against direct solves of the complete system.

References: the full drive's harmonic response (``analysis.response.harmonic_response``: assembled
physical matrices, one LU solve of size 127 per harmonic, no modal transformation) and a direct LU of
the modal dynamic stiffness Z(omega) of all 127 modes.  The iteration truncates nothing, so
both must agree to round-off, not merely to the 1e-6 goal of issue 12.
"""

from __future__ import annotations

import numpy as np
import pytest

import locodrive as ld
from locodrive.drive.excitation import harmonics_at
from locodrive.drive.system import drive_structure, drive_system
from locodrive.studies import forces
from locodrive.studies.check import reduction_error
from locodrive.studies.conditions import operating_model
from locodrive.studies.reduced import reduced_modes, velocity_matrix

POINTS = [  # (s0, v [km/h]): the corners of the sweep range and a harmonic near a lightly damped mode
    (1e-4, 5.0),
    (2e-3, 200.0),
    (1e-2, 220.0),
    (0.02, 110.0),
    (0.2, 5.0),
]


def _state_and_modes(reduced, model, s0, v):
    point = ld.OperatingPoint(creepage=s0, speed=v / 3.6, wheel_load=1e5)
    drive = drive_system(drive_structure(model), point)
    state = drive.state
    return drive, state, reduced_modes(reduced, state.rotor_speed, state.adhesion_damping)


@pytest.mark.parametrize("rail", ["model", "wet"])
def test_gear_forces_equal_the_full_models_direct_solve(model, reduced, rail):
    """``reduction_error`` compares with ``harmonic_response`` of the full drive (another rail: another b)."""
    points = [ld.OperatingPoint(creepage=s0, speed=v / 3.6, wheel_load=1e5) for s0, v in POINTS]
    assert reduction_error(reduced, operating_model(model, rail), points).gear_force_error < 1e-9


def test_basis_resolvent_inverts_the_basis_block(model, reduced):
    """``sum_j x_j y_j^T / (i omega - lambda_j)`` equals the LU solve of Z_rr (free-motion rows included)."""
    _, state, modes = _state_and_modes(reduced, model, 2e-3, 200.0)
    m = reduced.size
    c = velocity_matrix(reduced, state.rotor_speed, state.adhesion_damping, m)
    rng = np.random.default_rng(3)
    omega = np.array([2 * np.pi * 7.0, 2 * np.pi * 663.0, 2 * np.pi * 2500.0])
    v = rng.standard_normal((omega.size, m)) + 1j * rng.standard_normal((omega.size, m))
    ours = modes.resolvent.apply(omega, v)
    for k, w in enumerate(omega):
        z = np.diag(reduced.omega2[:m] - w * w) + 1j * w * c
        exact = np.linalg.solve(z, v[k])
        assert np.linalg.norm(ours[k] - exact) < 1e-9 * np.linalg.norm(exact)


def test_direct_fallback_gives_the_same_forces(model, reduced, monkeypatch):
    """A point that does not converge within MAX_STEPS steps is solved directly: same numbers, counted."""
    _, state, modes = _state_and_modes(reduced, model, 1e-2, 220.0)
    h = harmonics_at(model, state)
    args = (
        reduced.omega2,
        (reduced.gyroscopic, reduced.damping),
        reduced.wheel_factor,
        np.array([[state.rotor_speed, 1.0, state.adhesion_damping]]),
        reduced.torque,
        reduced.mesh,
    )
    w = 2 * np.pi * h.frequencies_hz[None, :]
    iterated, direct = forces.mesh_forces(*args, [modes.resolvent], w)
    assert direct == 0
    with monkeypatch.context() as patch:
        patch.setattr(forces, "MAX_STEPS", 0)
        solved, direct = forces.mesh_forces(*args, [modes.resolvent], w)
    assert direct == 1
    assert np.max(np.abs(iterated - solved) / np.abs(solved)) < 1e-10
    without, direct = forces.mesh_forces(*args, [None], w)  # no eigenpairs: solved directly as well
    assert direct == 1
    np.testing.assert_array_equal(without, solved)
