"""The report's views (issue 14): the nominal mesh force, the drive-train mode shapes, the resonance
classes of the summary, the interactive figures and the label placement.

References: the gear geometry's closed form and virtual work through the mesh deformation vector
(eq. 13, 15), the rigid rotation of the drive (a mode with no deformation: the torsion referred to the
wheelset is the same at every station), the modal table (nearest mode by damped frequency) and JSON's
own rules (no NaN) for what plotly.js receives.
"""

from __future__ import annotations

import json

import numpy as np
import pytest

import locodrive as ld
from locodrive.analysis.modal import modal_analysis
from locodrive.analysis.resonance import DOMINANT_SHARE, resonance_report
from locodrive.analysis.response import harmonic_response, pulsation_excitation
from locodrive.couplings.gear_mesh import GearGeometry
from locodrive.drive.build import MESH
from locodrive.plots.drive_shape import SCALE_MM, drive_shape
from locodrive.plots.studies import spread_labels


@pytest.fixture(scope="module")
def drive():
    return ld.drive_system(ld.builtin_model())


@pytest.fixture(scope="module")
def modal(drive):
    return modal_analysis(drive)


def test_normal_force_of_a_spur_gear_is_torque_over_radius():
    spur = GearGeometry(
        pinion_radius=0.1,
        gear_radius=0.3,
        normal_pressure_angle=0.0,
        helix_angle=0.0,
        position_angle=0.3,
        stiffness=1e9,
    )
    assert spur.normal_force(250.0) == pytest.approx(2500.0, rel=1e-14)
    assert spur.normal_force(-250.0) == pytest.approx(2500.0, rel=1e-14)


def test_normal_force_does_the_virtual_work_of_the_pinion_torque(drive):
    """F_n delta_phi = M: the pinion-torsion entry of delta is the normal force's lever arm (eq. 13)."""
    model, layout = drive.model, drive.structure.layout
    delta = drive.system.deformation_vector(MESH)[0]
    lever = abs(delta[layout.node(model.rotor.pinion_node)[3]])
    torque = drive.state.motor_torque
    assert model.mesh.normal_force(torque) * lever == pytest.approx(torque, rel=1e-12)


def test_rigid_rotation_is_a_straight_line_on_the_torsional_chain(drive, modal):
    """Mode 1 deforms nothing: every station turns by the same referred angle, nothing deflects."""
    shape = drive_shape(modal, drive, 1)
    assert shape.chain_mm == pytest.approx(np.full(len(shape.chain_labels), shape.chain_mm[0]), rel=1e-6)
    assert abs(shape.chain_mm[0]) == pytest.approx(SCALE_MM)
    assert np.max(np.abs(shape.rotor_vertical)) < 1e-6
    assert shape.chain_labels[0].startswith("rotor")
    assert shape.chain_labels[-1].startswith("wheelset")


@pytest.mark.parametrize("index", [2, 5, 9])
def test_drive_shape_is_scaled_to_one_millimetre(drive, modal, index):
    s = drive_shape(modal, drive, index)
    largest = max(
        np.max(np.abs(a))
        for a in (
            s.rotor_vertical,
            s.rotor_longitudinal,
            s.stator_vertical,
            s.stator_longitudinal,
            s.chain_mm,
        )
    )
    assert largest == pytest.approx(SCALE_MM)
    assert sum(s.kinetic.values()) == pytest.approx(1.0, abs=1e-9)


def test_resonance_classes_and_nearest_mode(drive, modal):
    response = harmonic_response(drive, pulsation_excitation(drive))
    for h in resonance_report(response, modal):
        oscillating = [m for m in modal.modes if not m.overdamped]
        nearest = min(oscillating, key=lambda m: abs(m.beta_hz - h.f_hz))
        assert h.nearest.mode == nearest.index
        assert h.nearest.damping_factor == nearest.damping_factor
        if not h.in_band:
            assert h.category == "clear"
        else:
            resonant = max(c.share for c in h.in_band) >= DOMINANT_SHARE
            assert h.category == ("resonant" if resonant else "near")
        assert ("RESONANT" in h.verdict) == (h.category == "resonant")
        assert h.band == 0.05


def test_interactive_figures_are_plain_json(drive, modal):
    from locodrive.analysis.frf import gear_force_frf
    from locodrive.plots.interactive import campbell_spec, frf_spec, stability_spec
    from locodrive.studies.campbell import campbell_diagram
    from locodrive.studies.stability import stability_map

    frf = gear_force_frf(drive, 500.0, 2700.0, 300)
    spec = frf_spec(frf, modal)
    json.dumps(spec, allow_nan=False)
    marked = sorted(s["x0"] for s in spec["layout"]["shapes"])
    from locodrive.drive import harmonics_at

    expected = sorted(harmonics_at(drive.model, drive.state).frequencies_hz)  # of the operating point
    assert marked == pytest.approx(expected, rel=1e-12)
    model = drive.model
    campbell = campbell_diagram(model, np.array([50.0, 120.0, 200.0]) / 3.6)
    spec = campbell_spec(campbell)
    json.dumps(spec, allow_nan=False)
    top = 1.1 * max(float(np.max(line.frequencies_hz)) for line in campbell.lines)
    assert spec["layout"]["yaxis"]["range"] == [0, pytest.approx(top)]
    stability = stability_map(
        model, [1e-3, 1e-2, 1e-1], [120 / 3.6], rails=("model",), workers=1, progress=False
    )
    spec = stability_spec(stability)
    json.dumps(spec, allow_nan=False)
    assert [t["type"] for t in spec["data"]].count("heatmap") == 1


def test_spread_labels_keeps_order_and_gap():
    y = np.array([10.0, 10.5, 11.0, 30.0, 10.2])
    out = spread_labels(y, 2.0)
    order = np.argsort(y, kind="stable")
    assert np.all(np.diff(out[order]) >= 2.0 - 1e-12)
    assert np.all(np.diff(out[order]) >= 0)
    far = np.array([0.0, 5.0, 10.0])
    assert spread_labels(far, 2.0) == pytest.approx(far)


def test_report_builds_with_another_operating_creepage(plain_report):
    """The summary's operating creepage is the first one compared (here not the model's: conftest)."""
    report = plain_report
    assert "s0 = 0.004" in report.summary.tables[1].caption
    assert "not checked" in report.summary.paragraphs[0]


def test_mode_shape_animation_moves_the_deformed_traces(drive, modal):
    """Each frame rescales the four deformed traces by cos(2 pi k / steps); frame 0 is the shape itself."""
    from locodrive.plots.interactive import mode_shape_spec

    shape = drive_shape(modal, drive, 3)
    spec = mode_shape_spec(shape, steps=8)
    json.dumps(spec, allow_nan=False)
    traces = spec["frames"][0]["traces"]
    assert [spec["data"][i]["name"] for i in traces] == [
        "rotor, vertical",
        "rotor, longitudinal",
        "stator, vertical",
        "torsion at the wheel",
    ]
    for i, moved in zip(traces, spec["frames"][0]["data"], strict=True):
        assert moved["y"] == spec["data"][i]["y"]
    half = spec["frames"][4]["data"][3]["y"]  # cos(pi) = -1
    assert half == pytest.approx([-y for y in spec["data"][traces[3]]["y"]], abs=1e-5)


def test_monte_carlo_frequency_panel_keeps_modes_off_the_harmonic_axis():
    """Modes at 4-120 Hz and harmonics at 663-2541 Hz: the panel shows each mode's relative spread."""
    import matplotlib.pyplot as plt
    import xarray as xr

    from locodrive.plots.studies import plot_montecarlo

    rng = np.random.default_rng(1)
    medians = np.array([4.0, 23.0, 48.0, 120.0])
    ds = xr.Dataset(
        {
            "gear_force_amplitude_n": (("sample", "harmonic"), rng.uniform(1, 100, (50, 2))),
            "beta_hz": (("sample", "mode"), medians * (1 + 0.02 * rng.standard_normal((50, 4)))),
        },
        coords={"harmonic_hz": ("harmonic", [663.0, 2541.0])},
    )
    fig = plot_montecarlo(ds, modes=4)
    bottom = fig.axes[1]
    lo, hi = bottom.get_ylim()
    assert "[%]" in bottom.get_ylabel()
    assert hi < 50.0
    assert lo > -50.0  # a 2 % spread, not an axis up to 2541 Hz
    labels = [t.get_text() for t in bottom.texts]
    assert labels == [f"{m:.4g} Hz" for m in np.median(ds["beta_hz"].values, axis=0)]
    plt.close(fig)
