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


@pytest.fixture(scope="module")
def model():
    return ld.builtin_model()


@pytest.fixture(scope="module")
def reduced(model):
    return reduced_drive(model)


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
        patch.setattr(red, "refine_roots", lambda reduced, velocity, roots, right, left: roots)
        check = reduction_error(reduced, model, point)
    assert check.eigenvalue_error > 10 * ERROR_BOUND
    assert reduction_error(reduced, model, point).eigenvalue_error < ERROR_BOUND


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
