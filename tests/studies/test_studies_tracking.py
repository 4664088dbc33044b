"""Mode tracking by shape through a crossing and a veering (2-DOF models), and the Campbell diagram."""

from __future__ import annotations

import numpy as np
import pytest

import locodrive as ld
from locodrive.dofs import DofSet
from locodrive.studies.campbell import campbell_diagram, track_systems
from locodrive.studies.excitation import parse_frequency_law
from locodrive.system import LinearSystem


def two_dof(k2: float, coupling: float) -> LinearSystem:
    """Unit masses, k1 = (2 pi 10)^2 fixed, k2 swept, a light damping, an optional stiffness coupling."""
    k1 = (2 * np.pi * 10.0) ** 2
    k = np.array([[k1 + coupling, -coupling], [-coupling, k2 + coupling]])
    return LinearSystem(
        mass=np.eye(2),
        stiffness=k,
        damping=np.diag([0.02, 0.03]),
        gyroscopic=np.zeros((2, 2)),
        spin_speed=0.0,
        dofs=DofSet(()),
        components=(),
    )


def k2_sweep() -> np.ndarray:
    return (2 * np.pi * np.linspace(5.0, 15.0, 81)) ** 2


def test_crossing_keeps_identity_where_sorting_would_swap():
    lam, mac = track_systems([two_dof(k2, 0.0) for k2 in k2_sweep()])
    f = lam.imag / (2 * np.pi)
    # track 0 starts as the 5 Hz mode (coordinate 2), track 1 as the 10 Hz mode (coordinate 1)
    assert f[0, 0] == pytest.approx(5.0, rel=1e-3)
    assert f[0, 1] == pytest.approx(10.0, rel=1e-3)
    np.testing.assert_allclose(f[:, 1], 10.0, rtol=1e-3)  # stays on the constant mode through the crossing
    assert f[-1, 0] == pytest.approx(15.0, rel=1e-3)  # and the rising one rises above it
    assert mac.min() > 0.999
    sorted_f = np.sort(f, axis=1)
    assert not np.allclose(sorted_f[-1], f[-1])  # sorting would have swapped them


def test_veering_follows_the_branches_while_shapes_exchange():
    systems = [two_dof(k2, 60.0) for k2 in k2_sweep()]
    lam, mac = track_systems(systems)
    f = lam.imag / (2 * np.pi)
    assert np.all(f[:, 0] < f[:, 1])  # the lower branch stays lower: no jump across the veering gap
    gap = np.min(f[:, 1] - f[:, 0])
    assert 0.1 < gap < 1.0
    assert mac.min() > 0.8  # shapes change smoothly from step to step (fastest at the veering)
    # the lower branch starts as coordinate 2 and ends as coordinate 1: the shapes exchanged
    first = ld.analysis.damped_modes(systems[0]).shapes
    last = ld.analysis.damped_modes(systems[-1]).shapes
    low_first = first[:, np.argmin(np.abs(ld.analysis.damped_modes(systems[0]).eigenvalues))]
    low_last = last[:, np.argmin(np.abs(ld.analysis.damped_modes(systems[-1]).eigenvalues))]
    assert abs(low_first[1]) > 0.99 * np.linalg.norm(low_first)
    assert abs(low_last[0]) > 0.99 * np.linalg.norm(low_last)


def test_campbell_of_the_109e_tracks_and_lists_crossings():
    model = ld.builtin_model()
    speeds = np.linspace(20.0, 220.0, 21) / 3.6
    options = {"carrier": parse_frequency_law("801"), "supply": parse_frequency_law("0:20,220:46")}
    result = campbell_diagram(model, speeds, count=25, line_options=options)
    assert result.eigenvalues.shape == (21, 25)
    labels = {line.label for line in result.lines}
    assert {"mesh 27 f_rotor", "1 x rotor", "f_c - f_1", "3 f_c + f_1", "2 f_c"} <= labels
    mesh = next(line for line in result.lines if line.label.startswith("mesh"))
    np.testing.assert_allclose(mesh.frequencies_hz, 27 * result.rotor_hz)
    assert result.crossings
    for c in result.crossings:
        j = result.modes.index(c.mode)
        assert (
            np.min(result.frequencies_hz[:, j]) - 1e-6
            <= c.frequency_hz
            <= np.max(result.frequencies_hz[:, j]) + 1e-6
        )
    # a well-separated, lightly damped mode keeps its conservative frequency along the track: mode 19
    # of the built-in model (440 Hz, rotor bending, 57 Hz and more from its neighbours)
    f_cons = ld.modal_analysis(ld.drive_system(model)).modes[18].f_conservative_hz
    np.testing.assert_allclose(result.frequencies_hz[:, 18], f_cons, rtol=5e-3)


def test_campbell_tracked_along_the_speed_equals_one_eigen_solution_per_speed(monkeypatch):
    """From MIN_TRACKED_SPEEDS speeds on the roots are tracked from speed to speed (low-rank Newton);
    the reference is the dense eigen-solution of the same reduced model at every speed (scipy eig)."""
    from locodrive.studies import campbell

    model = ld.builtin_model()
    speeds = np.linspace(10.0, 220.0, campbell.MIN_TRACKED_SPEEDS + 10) / 3.6
    tracked = campbell_diagram(model, speeds, count=30)
    monkeypatch.setattr(campbell, "MIN_TRACKED_SPEEDS", 10**9)
    dense = campbell_diagram(model, speeds, count=30)
    scale = np.maximum(np.abs(dense.eigenvalues), 1.0)
    assert np.max(np.abs(tracked.eigenvalues - dense.eigenvalues) / scale) < 1e-9
    np.testing.assert_allclose(tracked.mac, dense.mac, atol=1e-9)
    assert [(c.mode, c.excitation) for c in tracked.crossings] == [
        (c.mode, c.excitation) for c in dense.crossings
    ]


def test_frequency_laws():
    v = np.array([0.0, 100 / 3.6, 220 / 3.6])
    rotor = np.array([0.0, 10.0, 20.0])
    np.testing.assert_allclose(parse_frequency_law("801")(v, rotor), 801.0)
    np.testing.assert_allclose(parse_frequency_law("0:0,200:100")(v, rotor), [0.0, 50.0, 100.0])
    np.testing.assert_allclose(parse_frequency_law("3*f_rotor + v_kmh/10")(v, rotor), [0.0, 40.0, 82.0])
    with pytest.raises(ld.ModelError):
        parse_frequency_law("__import__('os')")
