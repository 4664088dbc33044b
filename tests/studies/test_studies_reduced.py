"""The reduced modal model against the full model over the sweep range (its stated error bound)."""

from __future__ import annotations

import numpy as np
import pytest

import locodrive as ld
from locodrive.studies.check import reduction_error
from locodrive.studies.conditions import operating_model
from locodrive.studies.reduced import evaluate, reduced_drive

#: Goal of issue 12: roots and gear forces of the reduced model within 1e-6 relative of the full model
#: (eig of size 254 and the direct solve).  Measured: roots 1.4e-8 (1.4e-5 before the Newton correction
#: of ``refine_roots``); gear forces 1.4e-10 (all 127 modes coupled, ``studies/forces.py``; 2.3e-8 with
#: the previous 82 coupled modes and a diagonal Schur complement).
ERROR_BOUND = 1e-6


def sample_points():
    """Corners and interior of the sweep range: s0 1e-4..0.2, v 5..220 km/h, two wheel loads."""
    return [
        ld.OperatingPoint(creepage=s0, speed=v / 3.6, wheel_load=n0)
        for s0, v, n0 in [
            (1e-4, 5.0, 1e5),
            (2e-3, 200.0, 1e5),
            (1e-2, 220.0, 1e5),  # a harmonic near a lightly damped mode: the hardest gear-force case
            (5e-2, 120.0, 8e4),
            (0.2, 220.0, 1.2e5),
            (0.2, 5.0, 1e5),
        ]
    ]


def test_basis_and_sizes(reduced):
    assert reduced.report == 55  # modes below 3 kHz
    assert reduced.size == 58
    assert np.all(reduced.frequencies_hz[: reduced.report] < 3000.0)


@pytest.mark.parametrize("rail", ["dry", "wet"])
def test_reduced_model_within_its_error_bound(model, reduced, rail):
    check = reduction_error(reduced, operating_model(model, rail), sample_points())
    assert check.frequency_error < ERROR_BOUND
    assert check.eigenvalue_error < ERROR_BOUND
    assert check.gear_force_error < ERROR_BOUND


def test_root_correction_is_what_meets_the_bound(model, reduced):
    """Without the Newton correction the truncation error is 1e-5..1e-4: the test above can fail."""
    from locodrive.studies import reduced as red

    point = [ld.OperatingPoint(creepage=2e-3, speed=5.0 / 3.6, wheel_load=1e5)]
    with pytest.MonkeyPatch.context() as patch:
        patch.setattr(red, "refine_roots", lambda reduced, coefficients, roots, right, left: roots)
        check = reduction_error(reduced, model, point)
    assert check.eigenvalue_error > 10 * ERROR_BOUND
    assert reduction_error(reduced, model, point).eigenvalue_error < ERROR_BOUND


def _slopes(reduced, modes, rotor_speed, adhesion_damping):
    """``y^T (2 lambda I + C_rr) x`` of every root from its right and left vectors."""
    from locodrive.studies.reduced import velocity_matrix

    res = modes.resolvent
    c = velocity_matrix(reduced, rotor_speed, adhesion_damping, reduced.size)
    return 2 * res.roots * np.einsum("ik,ik->k", res.left, res.right) + np.einsum(
        "ik,ik->k", res.left, c @ res.right
    )


def test_left_vectors_are_scaled_to_a_unit_newton_slope(model, reduced):
    """refine_roots takes the slope y^T (2 lambda + C_rr) x as 1: the linearization's normalization.

    Checked from the vectors both paths hand over (the dense eigen-solution and a tracked line), at a
    point with complex and real roots.
    """
    from locodrive.studies import lowrank
    from locodrive.studies.reduced import checked_state, reduced_modes

    points = [ld.OperatingPoint(creepage=s0, speed=5.0 / 3.6, wheel_load=1e5) for s0 in (1e-3, 2e-3, 3e-3)]
    states = [checked_state(reduced, model, p) for p in points]
    dense = reduced_modes(reduced, states[-1].rotor_speed, states[-1].adhesion_damping)
    spin = states[0].rotor_speed / (1 + states[0].point.creepage)
    tracked, *_ = lowrank.track_line(
        reduced, spin, [s.point.creepage for s in states], [s.adhesion_damping for s in states]
    )
    assert np.any(np.abs(dense.resolvent.roots.imag) == 0)  # real roots among them
    for modes in (dense, tracked[-1]):
        slopes = _slopes(reduced, modes, states[-1].rotor_speed, states[-1].adhesion_damping)
        np.testing.assert_allclose(slopes, 1.0, atol=1e-9)


def test_pairing_matches_the_modal_table(model, reduced):
    point = ld.OperatingPoint(creepage=0.002, speed=200 / 3.6, wheel_load=1e5)
    fast = evaluate(reduced, model, point)
    full = ld.modal_analysis(ld.drive_system(model, point))
    lam = np.array([m.eigenvalue for m in full.modes[: reduced.report]])
    np.testing.assert_allclose(fast.eigenvalues, lam, rtol=1e-6, atol=1e-6)
    np.testing.assert_allclose(
        fast.f_conservative_hz, [m.f_conservative_hz for m in full.modes[:55]], rtol=1e-12
    )


def test_bad_limits_are_model_errors(model):
    with pytest.raises(ld.ModelError, match="basis_hz"):
        reduced_drive(model, basis_hz=100.0)
    with pytest.raises(ld.ModelError, match="limit_hz"):
        reduced_drive(model, limit_hz=-1.0)
