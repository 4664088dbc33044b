"""Target files: parsing, and clear errors or warnings for bad ones (every error names its TOML path)."""

from __future__ import annotations

import math
import re
import warnings
from importlib import resources

import pytest
from calibration_cases import builtin_document

from locodrive.calibration import load_target, target_from_toml
from locodrive.calibration.paths import get_value, locate, with_value
from locodrive.errors import ModelError

MODE = """
[[modes]]
label = "Tab. 3 mode 2: torsion"
frequency = "4.07 Hz"
subsystems = ["rotor", "gear", "wheelset"]
motions = ["torsion"]
"""
CLUTCH = """
[[parameters]]
path = "disc_clutch.stiffness"
bounds = ["1e3 N m/rad", "1e8 N m/rad"]
"""


def _text(*blocks: str, regularization: float = 0.0) -> str:
    return f'[target]\nname = "test"\nregularization = {regularization}\n' + "".join(blocks)


def _parameter(path: str, bounds: str, extra: str = "") -> str:
    return f'\n[[parameters]]\npath = "{path}"\nbounds = {bounds}\n{extra}'


@pytest.fixture(scope="module")
def doc():
    return builtin_document()


def test_good_file_is_read_in_si(doc):
    text = _text(
        MODE,
        '\n[[modes]]\nlabel = "m"\nfrequency = "27.16 Hz"\nsubsystems = ["rotor", "stator"]\n'
        'motions = ["yaw"]\nstrain = ["silent blocks"]\nweight = 2\n'
        'damped = { alpha = "-1.55 Hz", beta = "0.5 Hz" }\n',
        _parameter("disc_clutch.stiffness", '["3e4 N m/rad", "1e8 N m/rad"]', 'prior = "1e5 N m/rad"\n'),
        _parameter("stator.mass", '["1 t", "5 t"]', "sigma = 0.15\n"),
        regularization=0.5,
    )
    target = target_from_toml(text, doc)
    assert target.name == "test"
    assert target.regularization == 0.5
    first, second = target.modes
    assert first.frequency_hz == pytest.approx(4.07)
    assert first.subsystems == ("rotor", "gear", "wheelset")
    assert first.motions == ("torsion",)
    assert first.strain == ()
    assert first.weight == 1.0
    assert first.damped_hz is None
    assert second.strain == ("silent blocks",)
    assert second.weight == 2.0
    assert second.damped_hz == pytest.approx(complex(-1.55, 0.5))
    clutch, mass = target.parameters
    assert (clutch.prior, clutch.lower, clutch.upper, clutch.sigma) == pytest.approx((1e5, 3e4, 1e8, 1.0))
    # default prior: the model's own value, in SI
    assert mass.prior == pytest.approx(get_value(doc, "stator.mass"))
    assert (mass.lower, mass.upper, mass.sigma) == pytest.approx((1000.0, 5000.0, 0.15))


def test_load_target_reads_a_file(doc, tmp_path):
    path = tmp_path / "target.toml"
    path.write_text(_text(MODE, CLUTCH), encoding="utf-8")
    assert load_target(path, doc).parameters[0].path == "disc_clutch.stiffness"
    with pytest.raises(ModelError, match="TARGET"):
        load_target(tmp_path / "missing.toml", doc)


def test_unknown_parameter_names_its_path(doc):
    text = _text(MODE, CLUTCH, _parameter("disc_clutch.stifness", "[1, 2]"))
    with pytest.raises(ModelError, match=r"parameters\[1\]\.path") as info:
        target_from_toml(text, doc)
    assert info.value.field == "parameters[1].path"
    assert info.value.value == "disc_clutch.stifness"
    assert "stifness" in str(info.value)


@pytest.mark.parametrize(
    ("path", "why"),
    [
        ("stator.silent_blocks[4].stiffness[2]", "an index below 4"),
        ("stator.silent_blocks[0].stiffness[3]", "index inside"),
        ("bearings[0].stiffness[*]", r"\[\*\] only on arrays of tables"),
        ("disc_clutch..stiffness", "separated by dots"),
        ("rotor.material", "numeric"),
        ("nothing.here", "existing table"),
    ],
)
def test_bad_parameter_paths(doc, path, why):
    with pytest.raises(ModelError, match=r"parameters\[0\]\.path") as info:
        target_from_toml(_text(MODE, _parameter(path, "[1, 2]")), doc)
    assert info.value.field == "parameters[0].path"
    assert re.search(why, str(info.value))


def test_bounds_that_exclude_the_prior(doc):
    # the model's own value as the default prior, outside the bounds
    value = get_value(doc, "disc_clutch.stiffness")
    text = _text(MODE, _parameter("disc_clutch.stiffness", f"[{2 * value!r}, {10 * value!r}]"))
    with pytest.raises(ModelError, match=r"parameters\[0\]\.prior") as info:
        target_from_toml(text, doc)
    assert "inside the bounds" in str(info.value)
    # an explicit prior outside
    text = _text(MODE, _parameter("stator.mass", "[1000, 5000]", "prior = 6000\n"))
    with pytest.raises(ModelError, match=r"parameters\[0\]\.prior"):
        target_from_toml(text, doc)


@pytest.mark.parametrize("bounds", ["[1e6, 1e4]", "[1e5, 1e5]", "[0, 1e6]", "[-1e5, 1e6]"])
def test_bounds_must_be_of_one_sign_and_increasing(doc, bounds):
    with pytest.raises(ModelError, match=r"parameters\[0\]\.bounds") as info:
        target_from_toml(_text(MODE, _parameter("disc_clutch.stiffness", bounds)), doc)
    assert "lower < upper" in str(info.value)


def test_a_negative_parameter_keeps_its_sign_in_ln_p(doc):
    """A block position on the negative axis: bounds of one sign, x = ln(p / prior) bounds ordered."""
    path = "stator.silent_blocks[0].position[0]"  # -0.45 m
    target = target_from_toml(_text(MODE, _parameter(path, "[-0.65, -0.25]")), doc)
    p = target.parameters[0]
    assert (p.lower, p.prior, p.upper) == (-0.65, pytest.approx(-0.45), -0.25)
    lo, hi = p.log_bounds
    assert lo == pytest.approx(math.log(0.25 / 0.45))
    assert hi == pytest.approx(math.log(0.65 / 0.45))
    with pytest.raises(ModelError, match=r"parameters\[0\]\.prior"):
        target_from_toml(_text(MODE, _parameter(path, "[0.25, 0.65]")), doc)


@pytest.mark.parametrize("bounds", ["[1e5]", "1e5", "[1e4, 1e5, 1e6]"])
def test_bounds_must_be_a_pair(doc, bounds):
    with pytest.raises(ModelError, match=r"parameters\[0\]\.bounds"):
        target_from_toml(_text(MODE, _parameter("disc_clutch.stiffness", bounds)), doc)


def test_more_parameters_than_data_without_regularization_is_an_error(doc):
    text = _text(MODE, CLUTCH, _parameter("stator.mass", "[1000, 5000]"), regularization=0.0)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)  # a warning before the error is fine too
        with pytest.raises(ModelError, match=r"target\.regularization") as info:
            target_from_toml(text, doc)
    assert "more parameters (2) than data (1)" in str(info.value)


def test_more_parameters_than_data_with_regularization_warns(doc):
    text = _text(MODE, CLUTCH, _parameter("stator.mass", "[1000, 5000]"), regularization=0.1)
    with pytest.warns(UserWarning, match="2 parameters but only 1 target values"):
        target = target_from_toml(text, doc)
    assert len(target.parameters) == 2


def test_data_count_includes_damped_roots_and_excludes_zero_hz(doc):
    """A damped root carries two values (real and imaginary parts); a 0 Hz target carries none."""
    damped = MODE + 'damped = { alpha = "-1.55 Hz", beta = "0 Hz" }\n'
    rigid = (
        '\n[[modes]]\nlabel = "rigid"\nfrequency = "0 Hz"\nsubsystems = ["rotor"]\nmotions = ["torsion"]\n'
    )
    three = (CLUTCH, _parameter("stator.mass", "[1000, 5000]"), _parameter("gear.polar_inertia", "[1, 1000]"))
    with warnings.catch_warnings():
        warnings.simplefilter("error", UserWarning)
        assert len(target_from_toml(_text(damped, *three), doc).parameters) == 3
    with (
        pytest.warns(UserWarning, match="only 1 target values"),
        pytest.raises(ModelError, match="regularization"),
    ):
        target_from_toml(_text(MODE, rigid, *three[:2]), doc)


@pytest.mark.parametrize(
    ("block", "field"),
    [
        (MODE + "shape = 3\n", "modes[0].shape"),
        (MODE + 'damped = { alpha = "-1 Hz", beta = "1 Hz", gamma = 1 }\n', "modes[0].damped.gamma"),
        (MODE.replace('"4.07 Hz"', '"4.07 kg"'), "modes[0].frequency"),
        (MODE.replace('"4.07 Hz"', '"-4 Hz"'), "modes[0].frequency"),
        (MODE.replace('label = "Tab. 3 mode 2: torsion"\n', ""), "modes[0].label"),
    ],
)
def test_bad_mode_entries_name_their_path(doc, block, field):
    with pytest.raises(ModelError) as info:
        target_from_toml(_text(block, CLUTCH), doc)
    assert info.value.field == field


def test_unknown_keys_elsewhere(doc):
    with pytest.raises(ModelError) as info:
        target_from_toml(_text(MODE, CLUTCH + "sigm = 1\n"), doc)
    assert info.value.field == "parameters[0].sigm"
    with pytest.raises(ModelError) as info:
        target_from_toml(_text(MODE, CLUTCH) + "\n[extra]\na = 1\n", doc)
    assert info.value.field == "extra"
    with pytest.raises(ModelError, match="each parameter path once"):
        target_from_toml(_text(MODE, MODE, CLUTCH, CLUTCH), doc)
    with pytest.raises(ModelError, match="TOML syntax"):
        target_from_toml("[target\n", doc)


def test_star_path_is_one_parameter_for_all_entries(doc):
    path = "stator.silent_blocks[*].stiffness[2]"
    first = get_value(doc, "stator.silent_blocks[0].stiffness[2]")
    target = target_from_toml(_text(MODE, _parameter(path, '["1e6 N/m", "1e9 N/m"]')), doc)
    assert target.parameters[0].path == path
    assert target.parameters[0].prior == pytest.approx(get_value(doc, "stator.silent_blocks[0].stiffness[2]"))
    locations = locate(doc, path)
    count = len(doc["stator"]["silent_blocks"])  # blocks A, B, C and the reaction rod R
    assert [loc.table_path for loc in locations] == [f"stator.silent_blocks[{i}]" for i in range(count)]
    assert all(loc.key == "stiffness" and loc.indices == (2,) for loc in locations)
    changed = with_value(doc, path, 4.5e7)
    for i in range(count):
        # one factor for all entries: the first becomes 4.5e7, the others keep their ratio to it
        original = get_value(doc, f"stator.silent_blocks[{i}].stiffness[2]")
        assert get_value(changed, f"stator.silent_blocks[{i}].stiffness[2]") == pytest.approx(
            original * 4.5e7 / first, rel=1e-10
        )
        # the other entries of the same list stay
        assert get_value(changed, f"stator.silent_blocks[{i}].stiffness[1]") == get_value(
            doc, f"stator.silent_blocks[{i}].stiffness[1]"
        )
    assert get_value(doc, "stator.silent_blocks[0].stiffness[2]") == first  # input untouched
    # the changed value is written back in the entry's unit, the annotation kept
    entry = changed["stator"]["silent_blocks"][0]["stiffness"]
    assert entry["unit"] == "N/m"
    assert entry["value"][2] == 4.5e7
    assert entry["tag"] == doc["stator"]["silent_blocks"][0]["stiffness"]["tag"]


def test_paths_read_and_write_in_the_files_unit(doc):
    node_x, inertia, angle = (
        doc["rotor"]["node_x"],
        doc["stator"]["inertia"],
        doc["gear_mesh"]["position_angle"],
    )
    assert (node_x["unit"], inertia["unit"], angle["unit"]) == ("mm", "kg m^2", "deg")
    assert get_value(doc, "rotor.node_x[8]") == pytest.approx(node_x["value"][8] / 1000)
    assert get_value(doc, "stator.inertia[1][1]") == inertia["value"][1][1]
    assert get_value(doc, "gear_mesh.position_angle") == pytest.approx(math.radians(angle["value"]))
    changed = with_value(doc, "rotor.node_x[8]", 0.65)
    assert changed["rotor"]["node_x"]["value"][8] == pytest.approx(650.0)
    assert changed["rotor"]["node_x"]["unit"] == "mm"
    assert doc["rotor"]["node_x"]["value"][8] == node_x["value"][8]


def test_shipped_tab3_target_reads_against_the_builtin_model(doc):
    text = (resources.files("locodrive.calibration") / "data" / "tab3_conservative.toml").read_text()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)  # more parameters than the nine frequencies: by design
        target = target_from_toml(text, doc, "tab3")
    assert len(target.modes) == 10
    assert [m.frequency_hz for m in target.modes][:2] == [0.0, pytest.approx(4.07)]
    assert target.regularization > 0
    for p in target.parameters:
        assert p.lower <= p.prior <= p.upper


def test_description_words_must_be_lists(doc):
    text = _text(MODE.replace('["rotor", "gear", "wheelset"]', '"rotor"'), CLUTCH)
    with pytest.raises(ModelError, match=r"modes\[0\]\.subsystems"):
        target_from_toml(text, doc)


def test_unknown_subsystem_word_is_an_error(doc):
    text = _text(MODE.replace('"rotor", "gear"', '"rotr", "gear"'), CLUTCH)
    with pytest.raises(ModelError, match=r"modes\[0\]\.subsystems"):
        target_from_toml(text, doc)
