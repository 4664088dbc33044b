"""Damping options, stability verdicts and the gear inertia through the command line (issue 9, done-when).

References: the damping ratio asked for (``--modal-damping``), the adhesion maximum of the creep law for
stability (s0 = 0.05 lies beyond the dry-rail maximum of the Polach law at 200 km/h, s0 = 0.002 before it;
``tests/studies`` locates the boundary), and I_G of the model file for the mass matrix.
"""

from __future__ import annotations

import json

import numpy as np
import pytest

import locodrive as ld
from locodrive.cli.main import main
from locodrive.creep import adhesion_maximum


def run(capsys, *argv: str) -> tuple[int, str, str]:
    code = main(list(argv))
    captured = capsys.readouterr()
    return code, captured.out, captured.err


def modal(capsys, *argv: str) -> tuple[dict, str]:
    code, out, err = run(capsys, "modal", "--format", "json", "--modes", "60", *argv)
    assert code == 0, err
    return json.loads(out), err


def test_modal_damping_gives_every_elastic_mode_at_least_that_ratio(capsys):
    doc, _ = modal(capsys, "--modal-damping", "0.01")
    assert "modal damping zeta = 0.01" in doc["damping"]
    elastic = [m for m in doc["modes"] if m["f_conservative_hz"] > 0]
    assert len(elastic) == 59
    assert min(m["damping_factor"] for m in elastic) >= 0.01


def test_paper_damping_is_adhesion_and_motor_only(capsys):
    paper, _ = modal(capsys, "--damping", "paper")
    structural, _ = modal(capsys)
    assert paper["damping"].startswith("paper")
    assert structural["damping"].startswith("structural")
    # without structural damping some modes stay undamped to round-off (issue 9: 17 of 56 below 3 kHz)
    light = [m for m in paper["modes"] if 0 < m["f_conservative_hz"] < 3000 and m["damping_factor"] < 1e-6]
    assert light
    assert all(m["damping_factor"] > 1e-6 for m in structural["modes"] if m["f_conservative_hz"] > 0)
    # conservative frequencies do not depend on damping
    assert [m["f_conservative_hz"] for m in paper["modes"]] == [
        m["f_conservative_hz"] for m in structural["modes"]
    ]


@pytest.mark.parametrize("damping", ["structural", "paper"])
def test_stability_before_and_beyond_the_adhesion_maximum(capsys, damping):
    model = ld.builtin_model()
    v, n0 = model.operating_point.speed, model.operating_point.wheel_load
    s_max, _ = adhesion_maximum(model.creep_law, v, n0)
    assert 0.002 < s_max < 0.05
    doc, err = modal(capsys, "--s0", "0.002", "--damping", damping)
    assert doc["stable"] is True
    assert err == ""
    if damping == "structural":
        assert {m["stability"] for m in doc["modes"][1:]} == {"stable"}
    else:  # adhesion and motor only leave some modes undamped to round-off: marginal, never unstable
        assert {m["stability"] for m in doc["modes"][1:]} <= {"stable", "marginal"}
        marginal = [m for m in doc["modes"][1:] if m["stability"] == "marginal"]
        assert all(m["damping_factor"] < 1e-6 for m in marginal)
        assert all(m["stability"] == "stable" for m in doc["modes"][1:10])  # the Tab. 3 rows
    assert doc["modes"][0]["stability"] == "marginal"  # the free rotation: root exactly 0
    assert doc["rigid_modes"] == 1
    doc, err = modal(capsys, "--s0", "0.05", "--damping", damping)
    assert doc["stable"] is False
    assert "unstable" in {m["stability"] for m in doc["modes"]}
    assert "unstable root" in err


def test_table_marks_unstable_modes(capsys):
    code, out, err = run(capsys, "modal", "--s0", "0.05")
    assert code == 0
    assert "UNSTABLE" in out
    assert "unstable root" in err


def test_export_mass_couples_gear_and_gearbox(capsys, tmp_path):
    path = tmp_path / "m.npz"
    code, _, err = run(capsys, "export", "-o", str(path))
    assert code == 0, err
    with np.load(path) as data:
        dofs = list(data["dofs"])
        m = data["M"]
    g, s = dofs.index("gear.phi19"), dofs.index("stator.phi20")
    assert m[g, g] == pytest.approx(ld.builtin_model().gear_inertia, rel=1e-15)
    assert abs(m[g, s]) == pytest.approx(m[g, g], rel=1e-15)


@pytest.mark.parametrize(
    ("argv", "field"),
    [
        (("--modal-damping", "1.5"), "--modal-damping"),
        (("--modal-damping", "nan"), "--modal-damping"),
        (("--rayleigh", "1"), "--rayleigh"),
        (("--rayleigh=-1,0",), "--rayleigh"),
        (("--speed", "1000"), "--speed"),
    ],
)
def test_bad_damping_and_speed_options_name_the_option(capsys, argv, field):
    code, out, err = run(capsys, "modal", *argv)
    assert code == 2
    assert out == ""
    assert field in err
    assert len(err.strip().splitlines()) == 1
