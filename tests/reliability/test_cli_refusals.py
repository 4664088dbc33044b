"""Every case of issue 13's campaign ends with exit 2 and one line naming the field (or with strict JSON).

Cases by class: unreadable input files, output paths that cannot be written (for ``-o`` and ``--plot``
of every command), unbounded work refused with the estimate, unsafe frequency laws, values that used to
be replaced silently, extreme but finite model values, malformed structure, calibration bounds, strict
JSON, and the last-resort handler (exit 3, one line) for what is a bug.
"""

from __future__ import annotations

import pytest
from reliability_cases import (
    assert_clean_outcome,
    assert_error_line,
    replaced_model,
    run_cli,
    strict_json,
    write,
)

from locodrive.calibration.tab3 import tab3_target_text


@pytest.fixture
def model_file(tmp_path):
    """Write a mutated built-in model file and return its path as text."""

    def make(old: str, new: str) -> str:
        return str(write(tmp_path / "model.toml", replaced_model(old, new)))

    return make


def test_model_and_target_files_that_are_not_utf8(tmp_path):
    bad = tmp_path / "latin1.toml"
    bad.write_bytes("name = 'Škoda'".encode("cp1250") + b"\xff\xfe")
    assert_error_line(*run_cli("modal", "--model", str(bad))[::2], "modal", "--model", "UTF-8")
    assert_error_line(*run_cli("sensitivity", "--model", str(bad))[::2], "sensitivity", "--model", "UTF-8")
    assert_error_line(
        *run_cli("calibrate", str(bad), "-o", str(tmp_path / "c.toml"))[::2], "calibrate", "TARGET"
    )


# (command line, option); every command with an output option, each pointed at a file and at a folder.
_PLOT_COMMANDS = [
    ["modal"],
    ["frf", "--points", "20"],
    ["response"],
    ["sensitivity", "--modes", "2"],
    ["sweep", "--speed", "10,20"],
    ["stability", "--s0", "0.001,0.01", "--speed", "10,20", "--rail", "dry"],
    ["campbell", "--speeds", "5:50:3"],
    ["montecarlo", "--param", "disc_clutch.stiffness=normal(nominal,1000)", "--samples", "2"],
]


@pytest.mark.parametrize("argv", _PLOT_COMMANDS, ids=lambda a: a[0])
def test_plot_into_a_file_or_an_unwritable_place(tmp_path, argv):
    a_file = write(tmp_path / "plots", "I am a file")
    code, _, err = run_cli(*argv, "--plot", str(a_file))
    assert_error_line(code, err, argv[0], "--plot", "a file of that name exists")
    code, _, err = run_cli(*argv, "--plot", "/proc/locodrive-plots")
    assert_error_line(code, err, argv[0], "--plot", "/proc")


@pytest.mark.parametrize(
    "argv", [a for a in _PLOT_COMMANDS if a[0] in ("sweep", "stability", "campbell", "montecarlo")]
)
def test_netcdf_onto_a_folder_or_into_an_unwritable_place(tmp_path, argv):
    (tmp_path / "x.nc").mkdir()
    assert_error_line(*run_cli(*argv, "-o", str(tmp_path / "x.nc"))[::2], argv[0], "--netcdf", "folder")
    assert_error_line(*run_cli(*argv, "-o", "/proc/x.nc")[::2], argv[0], "--netcdf", "/proc")


def test_file_outputs_onto_folders(tmp_path):
    (tmp_path / "m.npz").mkdir()
    (tmp_path / "c.toml").mkdir()
    assert_error_line(*run_cli("export", "-o", str(tmp_path / "m.npz"))[::2], "export", "--output", "folder")
    assert_error_line(*run_cli("export", "-o", "/proc/m.npz")[::2], "export", "--output", "/proc")
    code, _, err = run_cli("calibrate", "tab3", "-o", str(tmp_path / "c.toml"))
    assert_error_line(code, err, "calibrate", "--output", "folder")


def test_report_into_a_file_or_an_unwritable_place_fails_before_any_work(tmp_path):
    write(tmp_path / "rep", "a file")
    code, _, err = run_cli("report", "--no-studies", "-o", str(tmp_path / "rep"))
    assert_error_line(code, err, "report", "--output", "a file of that name exists")
    assert "writing HTML" not in err  # refused before the report was computed
    code, _, err = run_cli("report", "--no-studies", "-o", "/proc/report")
    assert_error_line(code, err, "report", "--output", "/proc")


@pytest.mark.parametrize(
    ("argv", "field"),
    [
        (["frf", "--points", "10000000"], "--points"),
        (["response", "--t-end", "1e9"], "--t-end"),
        (["sweep", "--speed", "1:200:2147483648"], "--speed"),
        (["sweep", "--speed", "1:200:50000", "--s0", "0.001:0.01:50000"], "sweep"),
        (["stability", "--s0", "1e-4:0.2:4000", "--speed", "10:220:4000"], "stability"),
        (["campbell", "--speeds", "1:200:100000"], "--speeds"),
        (
            ["montecarlo", "--param", "disc_clutch.stiffness=normal(nominal,1000)", "--samples", "100000000"],
            "--samples",
        ),
    ],
    ids=lambda v: v[0] if isinstance(v, list) else v,
)
def test_unbounded_work_is_refused_with_the_estimate(argv, field):
    line = assert_error_line(*run_cli(*argv)[::2], argv[0], field, "estimated", "--force")
    assert "within 10 min and 2 GiB" in line


@pytest.mark.parametrize(
    "law",
    [
        "10**10**10",
        "1/0",
        "",
        "   ",
        "nan",
        "inf",
        "1/(v-v)",
        "3*",
        "f_rotor(",
        "__import__('os')",
        "(" * 300,
        "0:nan,100:800",
    ],
)
def test_campbell_frequency_laws_that_cannot_be_evaluated(law):
    code, _, err = run_cli("campbell", "--speeds", "5:220:3", "--pwm-carrier", law, "--pwm-supply", "50")
    assert_error_line(code, err, "campbell", "--pwm-carrier")


@pytest.mark.parametrize(
    ("argv", "field"),
    [
        (["montecarlo", "--param", "disc_clutch.stiffness=normal(nominal,1000)", "--seed", "-1"], "--seed"),
        (["frf", "--points", "0"], "--points"),
        (["frf", "--points", "1"], "--points"),
        (["frf", "--f-max", "inf"], "--f-max"),
        (["frf", "--f-min", "nan"], "--f-min"),
        (["calibrate", "tab3", "--max-evaluations", "1"], "--max-evaluations"),
        (["sensitivity", "--modes", "0"], "--modes"),
        (["montecarlo", "--param", "disc_clutch.stiffness=normal(nominal,1000)", "--modes", "0"], "--modes"),
        (["modal", "--speed", "1e300"], "--speed"),
        (["modal", "--speed", "1e-9"], "--speed"),
        (["modal", "--wheel-load", "1e300"], "--wheel-load"),
        (["sweep", "--speed", "1e-9,10"], "--speed"),
        (["response", "--t-end", "inf"], "--t-end"),
    ],
    ids=lambda v: " ".join(v) if isinstance(v, list) else v,
)
def test_values_refused_instead_of_replaced_or_overflowing(argv, field):
    assert_error_line(*run_cli(*argv)[::2], argv[0], field)


@pytest.mark.parametrize(
    ("old", "new", "field"),
    [
        ('value = 2561000000, unit = "N/m"', 'value = 1e300, unit = "N/m"', "gear_mesh.stiffness"),
        (
            'polar_inertia = { value = 21, unit = "kg m^2"',
            'polar_inertia = { value = 1e-300, unit = "kg m^2"',
            "gear.polar_inertia",
        ),
        ("value = [0, 60, 120,", "value = [0, 0.0000001, 120,", "rotor.node_x"),
        ("value = [0, 60, 120,", "value = [0, 0.05, 120,", "rotor.node_x[1]"),  # a 0.05 mm element
        ("count = { value = 46,", "count = { value = 9223372036854775807,", "rotor.copper_bars.count"),
        ('speed = { value = "200 km/h"', 'speed = { value = "1e300 km/h"', "operating_point.speed"),
        ("packet_nodes = { value = [6, 7, 8, 9, 10]", "packet_nodes = { value = []", "rotor.packet_nodes"),
        (
            "packet_nodes = { value = [6, 7, 8, 9, 10]",
            "packet_nodes = { value = [6, 7, 7, 9, 10]",
            "rotor.packet_nodes",
        ),
        (
            "wheel_positions = { value = [3, 5]",
            "wheel_positions = { value = [3, 3]",
            "wheelset.wheel_positions",
        ),
        (
            'rotor_axes = { value = ["lateral", "longitudinal", "vertical"]',
            'rotor_axes = { value = ["lateral", "lateral", "vertical"]',
            "frames.rotor_axes",
        ),
        ("format = 1", "format = 2", "model.format"),
        ('value = "210 GPa"', 'value = "210e300 GPa"', "materials.steel.youngs_modulus"),
        ('value = "7850 kg/m^3"', 'value = "1e-200 kg/m^3"', "materials.steel.density"),
    ],
    ids=lambda v: v if isinstance(v, str) and "." in v and " " not in v else None,
)
def test_extreme_or_malformed_model_values(model_file, old, new, field):
    code, _, err = run_cli("modal", "--model", model_file(old, new))
    line = assert_error_line(code, err, "modal", field)
    if "plausible" in line:
        assert " to " in line  # the range is stated, with its unit


def _target(tmp_path, old: str, new: str) -> str:
    text = tab3_target_text()
    assert old in text
    return str(write(tmp_path / "target.toml", text.replace(old, new, 1)))


@pytest.mark.parametrize(
    ("new", "part"),
    [
        ('bounds = ["4e4 kg", "2.5e5 kg"]', "dimension torsional_stiffness"),
        ("bounds = [4e4, inf]", "finite"),
        ("bounds = [4e4, 1e300]", "plausible torsional stiffness"),
        ('bounds = ["4e4 N m/rad", "2.5e5 N/m"]', "dimension torsional_stiffness"),
    ],
)
def test_calibration_bounds_in_the_wrong_unit_or_infinite(tmp_path, new, part):
    target = _target(tmp_path, 'bounds = ["4e4 N m/rad", "2.5e5 N m/rad"]', new)  # the disc clutch
    code, _, err = run_cli("calibrate", target, "-o", str(tmp_path / "c.toml"))
    assert_error_line(code, err, "calibrate", "parameters[0].bounds", part)
    assert not (tmp_path / "c.toml").exists()


def test_stability_without_a_boundary_is_strict_json_with_null():
    code, out, err = run_cli(
        "stability",
        "--s0",
        "1e-4,2e-4",
        "--speed",
        "50",
        "--rail",
        "dry",
        "--format",
        "json",
        "--workers",
        "1",
    )
    doc = assert_clean_outcome(code, out, err)
    assert doc["boundaries"][0]["boundary_creepage"] is None  # no boundary on the grid: null, not NaN


def test_json_outputs_are_strict():
    for argv in (["frf", "--points", "50"], ["modal"], ["campbell", "--speeds", "5:50:3"]):
        code, out, err = run_cli(*argv, "--format", "json")
        assert code == 0, err
        strict_json(out)


def test_an_unexpected_exception_is_one_line_and_exit_3(monkeypatch):
    from locodrive.cli import modal_cmd

    def broken(args):
        raise RuntimeError("a bug\nwith a second line")

    monkeypatch.setattr(modal_cmd, "run", broken)
    code, _, err = run_cli("modal")
    assert code == 3
    lines = err.strip().splitlines()
    assert len(lines) == 1
    assert lines[0].startswith("locodrive modal: internal error: RuntimeError")
    assert "please report it" in lines[0]
    assert "Traceback" not in err
