"""The low-rank path (tracked lines of creepage) against the dense eigen-solution of the same reduced model.

Reference: :func:`locodrive.studies.reduced.evaluate`, one dense ``dgeev`` per point (the brute-force path
of issue 5).  Both solve the same matrices; tracking must reproduce its roots to round-off of the
residual criterion (1e-11 relative), and the test allows 1e-9.
"""

from __future__ import annotations

import numpy as np
import pytest

import locodrive as ld
from locodrive.studies import lowrank
from locodrive.studies.reduced import evaluate
from locodrive.studies.sweep import Axis, sweep

#: Tracked against dense: relative root difference allowed (Newton stops at a 1e-11 backward error).
EXACT = 1e-9


def line(model, speed_kmh, creepages):
    n0 = model.operating_point.wheel_load
    return [ld.OperatingPoint(creepage=s, speed=speed_kmh / 3.6, wheel_load=n0) for s in creepages]


def assert_same(tracked, dense):
    """Every recorded quantity of the tracked points equals the dense path's."""
    for a, b in zip(tracked, dense, strict=True):
        scale = np.maximum(np.abs(b.eigenvalues), 1.0)
        assert np.max(np.abs(a.eigenvalues - b.eigenvalues) / scale) < EXACT
        np.testing.assert_allclose(a.mac, b.mac, atol=EXACT)
        assert abs(a.max_real_part_hz - b.max_real_part_hz) < EXACT * max(1.0, abs(b.max_real_part_hz))
        assert a.unstable_mode == b.unstable_mode
        np.testing.assert_allclose(a.real_part_tolerance_hz, b.real_part_tolerance_hz, rtol=1e-12)
        np.testing.assert_allclose(a.gear_force, b.gear_force, rtol=1e-12)


def test_line_across_the_adhesion_maximum_equals_the_dense_path(model, reduced):
    points = line(model, 220.0, np.geomspace(1e-4, 0.02, 40))
    result = lowrank.evaluate_line(reduced, model, points)
    dense = [evaluate(reduced, model, p) for p in points]
    slopes = [p.state.adhesion_damping for p in dense]
    assert min(slopes) < 0 < max(slopes)  # b changes sign: the line crosses the adhesion maximum
    assert any(p.max_real_part_hz > 0 for p in dense)
    assert any(p.max_real_part_hz < 0 for p in dense)
    assert result.check_error < EXACT
    assert result.fallbacks < len(points) // 4  # tracked, not solved densely throughout
    assert_same(result.points, dense)


def test_line_with_real_roots_equals_the_dense_path(model, reduced):
    points = line(model, 5.0, np.geomspace(1e-4, 0.02, 30))
    dense = [evaluate(reduced, model, p) for p in points]
    assert all(np.any(p.eigenvalues.imag == 0.0) for p in dense[1:])  # overdamped: a real-root pair
    result = lowrank.evaluate_line(reduced, model, points)
    assert result.fallbacks < len(points) // 4
    assert_same(result.points, dense)


def test_points_in_any_order(model, reduced):
    points = line(model, 120.0, np.geomspace(1e-3, 0.01, 8))[::-1]
    result = lowrank.evaluate_line(reduced, model, points)
    assert_same(result.points, [evaluate(reduced, model, p) for p in points])


def test_ambiguous_tracking_falls_back_to_dense(model, reduced, monkeypatch):
    points = line(model, 150.0, np.geomspace(1e-4, 0.01, 8))
    monkeypatch.setattr(lowrank, "MAX_ITERATIONS", 0)  # no Newton step: no point can be accepted
    result = lowrank.evaluate_line(reduced, model, points)
    assert result.fallbacks == len(points) - 1  # every point after the reference solved densely
    assert_same(result.points, [evaluate(reduced, model, p) for p in points])


def test_failed_checkpoint_recomputes_the_line(model, reduced, monkeypatch):
    points = line(model, 150.0, np.geomspace(1e-4, 0.01, 6))
    monkeypatch.setattr(lowrank, "CHECK_TOLERANCE", -1.0)  # no checkpoint can pass
    result = lowrank.evaluate_line(reduced, model, points)
    assert result.fallbacks == len(points)
    assert_same(result.points, [evaluate(reduced, model, p) for p in points])


def test_unambiguous_detects_lost_and_doubled_roots():
    lam = np.array([-1.0 + 100j, -2.0 + 200j, -50.0 + 0j])
    assert lowrank._unambiguous(lam, 5)  # two complex pairs and a real root
    assert not lowrank._unambiguous(lam, 6)  # one root missing
    assert not lowrank._unambiguous(np.array([-1.0 + 100j, -1.0 - 100j, -50.0 + 0j]), 5)  # a pair twice
    assert not lowrank._unambiguous(np.array([-100.0 + 1e-5j, -2.0 + 200j, -50.0 + 0j]), 5)  # near the axis


AXES = (Axis("speed", (40.0, 61.0)), Axis("creepage", tuple(np.geomspace(2e-4, 0.02, 6))))


@pytest.fixture(scope="module")
def tracked_map(model):
    return sweep(model, AXES, workers=1, progress=False)


def test_sweep_tracks_and_records_its_errors(model, tracked_map):
    ds = tracked_map
    dense = sweep(model, AXES, workers=1, progress=False, method="dense")
    for name in ("alpha_hz", "beta_hz", "max_real_part_hz"):
        np.testing.assert_allclose(ds[name], dense[name], rtol=EXACT, atol=EXACT)
    np.testing.assert_allclose(ds["gear_force_amplitude_n"], dense["gear_force_amplitude_n"], rtol=1e-12)
    assert (ds["unstable"] == dense["unstable"]).all()
    assert ds.attrs["evaluation"] == "lowrank"
    assert dense.attrs["evaluation"] == "dense"
    assert ds.attrs["lowrank_checked_lines"] == 2
    assert dense.attrs["lowrank_checked_lines"] == 0
    assert ds.attrs["lowrank_vs_dense_root_error"] < EXACT
    assert ds.attrs["lowrank_vs_dense_gear_force_error"] < 1e-12
    # the reduced model against the full model at the sample points (bound of test_studies_reduced.py)
    assert 0 < ds.attrs["reduced_vs_full_frequency_error"] < 1e-4
    assert 0 < ds.attrs["reduced_vs_full_gear_force_error"] < 1e-4


def test_chunks_and_workers_do_not_change_the_map(model, tracked_map):
    parallel = sweep(model, AXES, workers=2, progress=False)
    assert parallel.identical(tracked_map)
