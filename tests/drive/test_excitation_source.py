"""The pulsation source as a function of the operating point (issue 9 item 5) and the gear-ratio entry.

References: the paper's Tab. 2 (663, 939, 1602, 2265, 2541 Hz at 200 km/h, s0 = 0.002); the closed form
of the rotor frequency f_rotor = i v (1 + s0) / (2 pi r) (paper sec. 4, NOTES erratum 9) with the 109E's
teeth i = 89/27 and wheel radii 625 mm new, 585 mm worn (shared/research/parameters.md sec. 1); the
laws of the built-in file written out independently (f_1 = 3 f_rotor + f_slip, synchronized
f_c = (801/138) f_1); pitch radii r = z m_n / (2 cos beta) (ISO 21771 reference circle).
"""

from __future__ import annotations

import contextlib
import dataclasses
import io
import json
import math

import numpy as np
import pytest

import locodrive as ld
from locodrive.analysis.response import harmonic_response, pulsation_excitation
from locodrive.calibration.writer import document_text
from locodrive.cli.main import main
from locodrive.drive.excitation import (
    CarrierLaw,
    FixedSpectrum,
    harmonics_at,
    parse_frequency_law,
)
from locodrive.drive.model import OperatingPoint
from locodrive.errors import ModelError
from locodrive.modelfile import builtin_text, load_model, model_from_toml, parse_toml
from locodrive.modelfile.spectrum import read_spectrum_csv

TAB2_HZ = np.array([663.0, 939.0, 1602.0, 2265.0, 2541.0])  # paper Tab. 2
TAB2_ETA = np.array([0.15, 0.1, 0.276, 0.008, 0.075])  # paper Tab. 2
ORDERS = ((1, -1), (1, 1), (2, 0), (3, -1), (3, 1))  # Tab. 2 = m 801 + n 138 Hz


def rotor_hz(speed_kmh: float, s0: float = 0.002, radius: float = 0.625, ratio: float = 89 / 27) -> float:
    """Closed form f_rotor = i v (1 + s0) / (2 pi r) [Hz]."""
    return ratio * speed_kmh / 3.6 * (1.0 + s0) / (2.0 * math.pi * radius)


SLIP_HZ = 138.0 - 3.0 * rotor_hz(200.0)  # f_1 = 138 Hz at the paper's point


def inverter_harmonics(f_c: float, f_1: float) -> np.ndarray:
    return np.array([abs(m * f_c + n * f_1) for m, n in ORDERS])


def synchronized(speed_kmh: float, **kw) -> np.ndarray:
    f_1 = 3.0 * rotor_hz(speed_kmh, **kw) + SLIP_HZ
    return inverter_harmonics(801.0 / 138.0 * f_1, f_1)


@pytest.fixture(scope="module")
def model():
    return ld.builtin_model()


def at(model, speed_kmh: float, s0: float = 0.002):
    state = ld.operating_state(model, OperatingPoint(creepage=s0, speed=speed_kmh / 3.6, wheel_load=1e5))
    return harmonics_at(model, state)


# ---------------------------------------------------------------------------------------------------------
# Tab. 2 and how the harmonics follow the operating point


def test_tab2_is_reproduced_at_the_papers_operating_point(model):
    h = at(model, 200.0)
    np.testing.assert_allclose(h.frequencies_hz, TAB2_HZ, rtol=0, atol=1e-6)
    np.testing.assert_array_equal(h.relative_amplitudes, TAB2_ETA)
    assert h.carrier_hz == pytest.approx(801.0, abs=1e-6)
    assert h.supply_hz == pytest.approx(138.0, abs=1e-6)
    assert h.orders == ORDERS
    # the forces of eq. (22) are M0 eta_k e at those frequencies
    drive = ld.drive_system(model)
    exc = pulsation_excitation(drive)
    np.testing.assert_allclose(exc.frequencies_hz, TAB2_HZ, rtol=0, atol=1e-6)
    np.testing.assert_allclose(exc.forces.real, exc.nominal_torque * np.outer(exc.unit_torque, TAB2_ETA))


@pytest.mark.parametrize("speed_kmh", [40.0, 100.0, 160.0, 230.0])
def test_harmonics_follow_the_speed_as_the_laws_say(model, speed_kmh):
    h = at(model, speed_kmh)
    np.testing.assert_allclose(h.frequencies_hz, synchronized(speed_kmh), rtol=1e-9)
    assert h.rotor_hz == pytest.approx(rotor_hz(speed_kmh), rel=1e-12)
    # synchronized modulation: every harmonic is a fixed multiple of f_1 (the ratio of Tab. 2)
    np.testing.assert_allclose(h.frequencies_hz / h.supply_hz, TAB2_HZ / 138.0, rtol=1e-9)


def test_worn_wheel_and_other_gear_ratio_move_the_harmonics(model):
    worn = dataclasses.replace(model, wheel_radius=0.585)
    np.testing.assert_allclose(at(worn, 200.0).frequencies_hz, synchronized(200.0, radius=0.585), rtol=1e-9)
    # a worn wheel turns faster: every harmonic rises (f_rotor by 625/585 = +6.8 %)
    assert np.all(at(worn, 200.0).frequencies_hz > TAB2_HZ * 1.06)
    mesh = dataclasses.replace(model.mesh, pinion_teeth=29, gear_teeth=87)
    other = dataclasses.replace(model, mesh=mesh)
    assert other.gear_ratio == 3.0
    np.testing.assert_allclose(at(other, 200.0).frequencies_hz, synchronized(200.0, ratio=3.0), rtol=1e-9)


def test_creepage_moves_the_rotor_and_so_the_harmonics(model):
    """s0 = (3.6 r omega_W - v) / v: at 0.005 the wheel and rotor turn 0.3 % faster than at 0.002."""
    h = at(model, 200.0, 0.005)
    np.testing.assert_allclose(h.frequencies_hz, synchronized(200.0, s0=0.005), rtol=1e-9)


def test_at_100_kmh_at_least_three_harmonics_move_by_more_than_5_percent(model):
    moved = np.abs(at(model, 100.0).frequencies_hz / TAB2_HZ - 1.0)
    assert np.count_nonzero(moved > 0.05) >= 3
    assert np.all(moved > 0.45)  # synchronized: all of them, by the ratio of f_1 (67.9 / 138 Hz)


def test_asynchronous_alternative_moves_only_the_sidebands(model):
    """A fixed 801 Hz carrier (the documented alternative): 2 f_c stays, m f_c +- f_1 shift by -+ df_1."""
    text = builtin_text()
    line = next(li for li in text.splitlines() if li.startswith("pulse_ratio = "))
    fixed = model_from_toml(text.replace(line, 'law = { value = "801 Hz", tag = "E", source = "test" }'))
    assert isinstance(fixed.excitation.source.carrier, CarrierLaw)
    np.testing.assert_allclose(at(fixed, 200.0).frequencies_hz, TAB2_HZ, rtol=0, atol=1e-6)
    f_1 = 3.0 * rotor_hz(100.0) + SLIP_HZ
    h = at(fixed, 100.0)
    np.testing.assert_allclose(h.frequencies_hz, inverter_harmonics(801.0, f_1), rtol=1e-12)
    assert h.frequencies_hz[2] == pytest.approx(1602.0, abs=1e-9)
    moved = np.abs(h.frequencies_hz / TAB2_HZ - 1.0)
    assert np.count_nonzero(moved > 0.05) == 2  # only f_c +- f_1: why the built-in file synchronizes


def run(*argv: str) -> tuple[int, str, str]:
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        code = main(list(argv))
    return code, out.getvalue(), err.getvalue()


def test_response_json_at_200_and_100_kmh():
    code, out, _ = run("response", "--format", "json")
    assert code == 0
    r200 = json.loads(out)["results"][0]
    np.testing.assert_allclose([h["f_hz"] for h in r200["harmonics"]], TAB2_HZ, rtol=0, atol=1e-6)
    assert r200["excitation"]["carrier_hz"] == pytest.approx(801.0, abs=1e-6)
    code, out, _ = run("response", "--speed", "100", "--format", "json")
    assert code == 0
    r100 = json.loads(out)["results"][0]
    f100 = np.array([h["f_hz"] for h in r100["harmonics"]])
    assert np.count_nonzero(np.abs(f100 / TAB2_HZ - 1.0) > 0.05) >= 3
    np.testing.assert_allclose(f100, synchronized(100.0), rtol=1e-9)
    assert r100["excitation"]["supply_hz"] == pytest.approx(3.0 * rotor_hz(100.0) + SLIP_HZ, rel=1e-9)


# ---------------------------------------------------------------------------------------------------------
# Old-style files, measured spectra


def fixed_text(frequencies, amplitudes) -> str:
    doc = parse_toml(builtin_text())
    doc["excitation"] = {"frequencies": frequencies, "relative_amplitudes": amplitudes}
    return document_text(doc)


def test_old_style_fixed_frequencies_keep_working_and_do_not_move():
    old = model_from_toml(fixed_text([663, 939, 1602, 2265, 2541], TAB2_ETA.tolist()))
    assert isinstance(old.excitation.source, FixedSpectrum)
    for v in (100.0, 200.0):
        h = at(old, v)
        np.testing.assert_array_equal(h.frequencies_hz, TAB2_HZ)
        assert h.carrier_hz is None
        assert h.supply_hz is None
    assert "does not follow the speed" in old.excitation.describe()


def write(path, text: str | bytes):
    if isinstance(text, bytes):
        path.write_bytes(text)
    else:
        path.write_text(text, encoding="utf-8")
    return path


def spectrum_model(tmp_path, csv_text: str | bytes, name: str = "spectrum.csv"):
    write(tmp_path / name, csv_text)
    doc = parse_toml(builtin_text())
    doc["excitation"] = {"spectrum": name, "nominal_torque": "motor"}
    return load_model(write(tmp_path / "drive.toml", document_text(doc)))  # CSV relative to the file


def test_measured_spectrum_of_relative_amplitudes(tmp_path):
    model = spectrum_model(tmp_path, "f [Hz],eta\n500,0.1\n1200,0.05\n")
    drive = ld.drive_system(model, OperatingPoint(creepage=0.002, speed=100 / 3.6, wheel_load=1e5))
    exc = pulsation_excitation(drive)
    np.testing.assert_array_equal(exc.frequencies_hz, [500.0, 1200.0])
    np.testing.assert_allclose(exc.forces.real, exc.nominal_torque * np.outer(exc.unit_torque, [0.1, 0.05]))
    assert "measured, spectrum.csv" in exc.harmonics.source


def test_measured_spectrum_of_torques_does_not_scale_with_the_nominal_torque(tmp_path):
    model = spectrum_model(tmp_path, "f_hz,torque_n_m\n663,900\n1602,1500\n")
    drive = ld.drive_system(model)
    for choice in ("motor", "paper", 1234.0):
        exc = pulsation_excitation(drive, choice)
        np.testing.assert_allclose(exc.forces.real, np.outer(exc.unit_torque, [900.0, 1500.0]), rtol=1e-15)


@pytest.mark.parametrize(
    ("content", "expected"),
    [
        ("hz,amplitude\n500,0.1\n", "CSV header"),
        ("f,eta,phase\n500,0.1,0\n", "CSV header"),
        ("f,eta\n500,abc\n", "two numbers"),
        ("f,eta\n-5,0.1\n", "frequency > 0"),
        ("f,eta\n500,0.1\n500,0.2\n", "distinct frequencies"),
        ("f,eta\n", "at least one row"),
        ("", "empty"),
        (b"f,eta\n500,0.1\xff\n", "UTF-8"),
    ],
)
def test_bad_spectrum_files_name_the_field(tmp_path, content, expected):
    with pytest.raises(ModelError) as info:
        spectrum_model(tmp_path, content)
    assert info.value.field.startswith("excitation.spectrum"), str(info.value)
    assert expected in str(info.value)


def test_missing_spectrum_file_and_mixed_keys(tmp_path):
    with pytest.raises(ModelError, match="readable CSV") as info:
        read_spectrum_csv(tmp_path / "nope.csv")
    assert info.value.field == "excitation.spectrum"
    doc = parse_toml(builtin_text())
    doc["excitation"]["spectrum"] = "x.csv"
    with pytest.raises(ModelError) as info:
        model_from_toml(document_text(doc))
    assert info.value.field.startswith("excitation.")
    assert "spectrum" in str(info.value)


# ---------------------------------------------------------------------------------------------------------
# Model-file laws and their errors


def with_supply(text: str, table: str) -> str:
    start = text.index("[excitation.supply]")
    end = text.index("[excitation.carrier]")
    return text[:start] + "[excitation.supply]\n" + table + "\n\n" + text[end:]


def test_supply_law_as_table_and_expression():
    text = builtin_text()
    table = model_from_toml(with_supply(text, 'law = "0:0,200:138"'))
    h = at(table, 100.0)
    assert h.supply_hz == pytest.approx(69.0, rel=1e-12)  # linear table, read in km/h
    expr = model_from_toml(with_supply(text, 'law = "3*f_rotor"'))
    assert at(expr, 150.0).supply_hz == pytest.approx(3.0 * rotor_hz(150.0), rel=1e-12)


@pytest.mark.parametrize(
    ("table", "field"),
    [
        ('law = "__import__(1)"', "excitation.supply.law"),
        ('law = "1/0"', "excitation.supply.law"),
        ("pole_pairs = 0", "excitation.supply.pole_pairs"),
        ('pole_pairs = 3\nlaw = "3*f_rotor"', "excitation.supply.pole_pairs"),
        ("pole_pairs = 3\nslip = 2", "excitation.supply.slip"),
    ],
)
def test_bad_supply_laws_name_the_field(table, field):
    with pytest.raises(ModelError) as info:
        model_from_toml(with_supply(builtin_text(), table))
    assert info.value.field == field, str(info.value)


def test_bad_orders_and_amplitudes_name_the_field():
    text = builtin_text()
    line = next(li for li in text.splitlines() if li.startswith("orders = "))
    for bad in ("orders = [[1, -1], [1]]", "orders = [[1.5, 0]]", "orders = []"):
        with pytest.raises(ModelError) as info:
            model_from_toml(text.replace(line, bad))
        assert info.value.field == "excitation.orders", str(info.value)
    with pytest.raises(ModelError) as info:
        model_from_toml(text.replace(line, "orders = [[1, -1], [1, 1]]"))
    assert info.value.field == "excitation.relative_amplitudes"


@pytest.mark.parametrize("text", ["v + f_rotor", "3*f_rotor + v_kmh/10", "-(v**2)/1e3 + 801", "2.5e2"])
def test_frequency_law_accepts_arithmetic(text):
    law = parse_frequency_law(text)
    v, f = np.array([10.0, 50.0]), np.array([5.0, 20.0])
    expected = eval(text, {"__builtins__": {}}, {"v": v, "f_rotor": f, "v_kmh": 3.6 * v})  # reference
    np.testing.assert_allclose(law(v, f), np.broadcast_to(expected, v.shape), rtol=1e-15)


@pytest.mark.parametrize(
    "text",
    [
        "",
        "   ",
        "1/0",
        "10**10**10",
        "x + 1",
        "f_1 * 2",
        "abs(v)",
        "v.real",
        "__import__('os').system('true')",
        "[1, 2]",
        "'801'",
        "True",
        "(" * 300 + "1" + ")" * 300,
        "1" + "+1" * 400,
        "nan",
        "inf",
        "0:801,0:802",
        "0:801,a:b",
    ],
)
def test_frequency_law_refuses_with_a_message(text):
    with pytest.raises(ModelError) as info:
        parse_frequency_law(text)
    assert info.value.field == "frequency law"
    assert "expected" in str(info.value)


def test_frequency_law_failing_later_is_a_model_error():
    law = parse_frequency_law("801 / (v - 10)")
    with pytest.raises(ModelError, match="finite"):
        law(np.array([10.0]), np.array([1.0]))


# ---------------------------------------------------------------------------------------------------------
# Gear ratio from tooth numbers


def with_mesh_lines(*lines: str, drop: tuple[str, ...] = ()) -> str:
    text = builtin_text()
    out = []
    for li in text.splitlines():
        if any(li.startswith(f"{k} =") for k in drop):
            continue
        out.append(li)
        if li == "[gear_mesh]":
            out += list(lines)
    return "\n".join(out) + "\n"


def test_pitch_radii_from_teeth_and_module(model):
    beta = model.mesh.helix_angle  # the model file's (calibrated to Tab. 3, docs/validation.md)
    assert 8.0 <= math.degrees(beta) <= 25.0
    assert (model.mesh.pinion_teeth, model.mesh.gear_teeth) == (27, 89)
    assert model.mesh.pinion_radius == pytest.approx(27 * 0.009 / (2 * math.cos(beta)), rel=1e-14)
    assert model.mesh.gear_radius == pytest.approx(89 * 0.009 / (2 * math.cos(beta)), rel=1e-14)
    assert model.gear_ratio == 89 / 27
    assert model.provenance["gear_mesh.pinion_radius"].tag == "D"
    state = ld.operating_state(model)
    assert state.rotor_speed == pytest.approx(2 * math.pi * rotor_hz(200.0), rel=1e-14)


def test_radii_given_with_teeth_must_agree():
    # beta = 8 deg: r = z m_n / (2 cos beta) = 122.694 mm and 404.436 mm
    agree = model_from_toml(with_mesh_lines('pinion_radius = "122.7 mm"', 'gear_radius = "404.4 mm"'))
    assert agree.mesh.pinion_radius == pytest.approx(0.1227)  # within 0.1 mm: the given radius is used
    assert agree.gear_ratio == 89 / 27  # the speed ratio is the teeth's
    with pytest.raises(ModelError) as info:
        model_from_toml(with_mesh_lines('pinion_radius = "130 mm"'))
    assert info.value.field == "gear_mesh.pinion_radius"
    assert "z m_n / (2 cos beta)" in str(info.value)
    # teeth without module: the radii must have the teeth's ratio
    bad = with_mesh_lines('pinion_radius = "125.8 mm"', 'gear_radius = "400 mm"', drop=("normal_module",))
    with pytest.raises(ModelError) as info:
        model_from_toml(bad)
    assert info.value.field == "gear_mesh.gear_radius"
    assert "89/27" in str(info.value)


def test_files_with_radii_only_keep_working():
    text = with_mesh_lines(
        'pinion_radius = "125.8 mm"',
        'gear_radius = "414.6 mm"',
        drop=("pinion_teeth", "gear_teeth", "normal_module"),
    )
    old = model_from_toml(text)
    assert old.mesh.pinion_teeth is None
    assert old.gear_ratio == pytest.approx(414.6 / 125.8, rel=1e-14)
    with pytest.raises(ModelError) as info:
        model_from_toml(with_mesh_lines(drop=("gear_teeth",)))
    assert "pinion_teeth" in info.value.field


def test_other_teeth_in_the_model_file_give_radii_and_harmonics_by_the_closed_form():
    text = builtin_text().replace("pinion_teeth = { value = 27,", "pinion_teeth = { value = 29,")
    text = text.replace("gear_teeth = { value = 89,", "gear_teeth = { value = 87,")
    other = model_from_toml(text)
    assert other.gear_ratio == 3.0
    assert other.mesh.pinion_radius == pytest.approx(
        29 * 0.009 / (2 * math.cos(other.mesh.helix_angle)), rel=1e-14
    )
    np.testing.assert_allclose(at(other, 160.0).frequencies_hz, synchronized(160.0, ratio=3.0), rtol=1e-9)


def test_moving_harmonics_change_only_the_frequencies_not_the_forces_per_torque(model):
    """Cross-check: the source at 100 km/h gives the same response as a fixed spectrum at its frequencies."""
    point = OperatingPoint(creepage=0.002, speed=100 / 3.6, wheel_load=1e5)
    h = harmonics_at(model, ld.operating_state(model, point))
    fixed = dataclasses.replace(
        model, excitation=ld.drive.Excitation.fixed(h.frequencies_hz, h.relative_amplitudes, "motor")
    )
    own = ld.drive_system(model, point)
    moving = harmonic_response(own, pulsation_excitation(own))
    drive = ld.drive_system(fixed, point)
    same = harmonic_response(drive, pulsation_excitation(drive))
    np.testing.assert_allclose(same.gear_force(), moving.gear_force(), rtol=1e-12)
