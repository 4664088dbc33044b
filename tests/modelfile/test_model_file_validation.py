"""Model files: the built-in Skoda 109E file, its provenance, units and validation of bad files.

Bad files are made from the built-in text by targeted replacements (each replacement is asserted to have
happened), so that every test changes exactly one thing.
"""

from __future__ import annotations

import math
import tomllib
from importlib import resources

import numpy as np
import pytest

import locodrive
from locodrive.cli.main import main
from locodrive.errors import ModelError
from locodrive.modelfile import builtin_model, builtin_text, load_model, model_from_toml
from locodrive.modelfile.reader import Reader
from locodrive.units import to_si

TAGS = {"S", "D", "E", "T", "P"}
BARE_IDENTIFIERS = {"name", "description", "material", "law", "format"}

# The [adhesion] condition line of the built-in file, replaced by a valid custom Polach parameter set.
DRY_CONDITION = 'condition = { value = "dry", tag = "S", source = "Polach 2005 parameter set for dry rail'
CUSTOM_PARAMETERS = {
    "static_friction": "0.55",
    "ratio_limit_friction": "0.4",
    "friction_decay": "0.6",
    "k_adhesion": "0.3",
    "k_slip": "0.1",
}


@pytest.fixture(scope="module")
def model():
    return builtin_model()


@pytest.fixture(scope="module")
def text():
    return builtin_text()


def replace_once(text: str, old: str, new: str) -> str:
    """``text`` with the unique occurrence of ``old`` replaced by ``new``."""
    assert text.count(old) == 1, f"{old!r} occurs {text.count(old)} times in the built-in file"
    out = text.replace(old, new)
    assert out != text
    return out


def replace_line(text: str, section: str, key: str, new_line: str) -> str:
    """Replace the first line ``key = ...`` after the line ``section`` (a table header)."""
    lines = text.splitlines(keepends=True)
    start = next(i for i, line in enumerate(lines) if line.strip() == section)
    for i in range(start + 1, len(lines)):
        if lines[i].startswith(f"{key} =") or lines[i].startswith(f"{key}="):
            lines[i] = new_line.rstrip("\n") + "\n"
            out = "".join(lines)
            assert out != text
            return out
        assert not (lines[i].startswith("[") and i > start), f"{key!r} not found in {section}"
    raise AssertionError(f"{key!r} not found after {section}")


def custom_adhesion(text: str, extra: str = "", **changes: str) -> str:
    """The built-in text with ``condition = "custom"`` and an [adhesion.parameters] table."""
    parameters = {**CUSTOM_PARAMETERS, **changes}
    block = 'condition = "custom"\n\n[adhesion.parameters]\n'
    block += "".join(f"{key} = {value}\n" for key, value in parameters.items()) + extra
    lines = text.splitlines(keepends=True)
    index = [i for i, line in enumerate(lines) if line.startswith(DRY_CONDITION)]
    assert len(index) == 1
    lines[index[0]] = block
    return "".join(lines)


def load_error(text: str) -> ModelError:
    with pytest.raises(ModelError) as info:
        model_from_toml(text, "edited.toml")
    return info.value


def assert_names(err: ModelError, path: str, value: str) -> None:
    message = str(err)
    assert message.startswith(f"{path}: got "), message
    assert value in message, message
    assert err.field == path


# ---------------------------------------------------------------------------------------------------------
# The built-in model


def test_builtin_model_loads_with_127_coordinates(model):
    structure = locodrive.drive_structure(model)
    assert len(structure.dofs) == 127
    assert model.name.startswith("Skoda 109E")
    assert structure.dofs[0].name == "rotor.n1.u"
    assert structure.dofs.names[-1] == "wheelset.phi32"


def test_load_model_without_path_is_the_builtin(model):
    other = load_model()
    np.testing.assert_array_equal(
        locodrive.drive_system(other).system.stiffness, locodrive.drive_system(model).system.stiffness
    )


def test_dump_equals_packaged_file_and_loads_back_to_identical_matrices(capsys, model):
    assert main(["model", "--dump"]) == 0
    dumped = capsys.readouterr().out
    packaged = (
        resources.files("locodrive.modelfile").joinpath("data", "skoda_109e.toml").read_text(encoding="utf-8")
    )
    assert dumped.rstrip("\n") == packaged.rstrip("\n")
    assert dumped.endswith("\n")
    again = model_from_toml(dumped, "dump.toml")
    a, b = locodrive.drive_system(model).system, locodrive.drive_system(again).system
    np.testing.assert_array_equal(a.mass, b.mass)
    np.testing.assert_array_equal(a.stiffness, b.stiffness)
    assert again.provenance == model.provenance


# ---------------------------------------------------------------------------------------------------------
# Provenance


def _leaves(node: object, path: str = ""):
    """(path, key, value, annotated) for every leaf of a TOML document."""
    if isinstance(node, dict):
        for key, value in node.items():
            sub = f"{path}.{key}" if path else key
            if isinstance(value, dict) and "value" in value:
                yield sub, key, value, True
            elif isinstance(value, dict):
                yield from _leaves(value, sub)
            elif isinstance(value, list) and value and all(isinstance(v, dict) for v in value):
                for k, item in enumerate(value):
                    yield from _leaves(item, f"{sub}[{k}]")
            else:
                yield sub, key, value, False


LEAVES = list(_leaves(tomllib.loads(builtin_text())))
ANNOTATED = [(p, v) for p, _, v, annotated in LEAVES if annotated]
BARE = [(p, k, v) for p, k, v, annotated in LEAVES if not annotated]


def test_builtin_file_has_many_annotated_values():
    assert len(ANNOTATED) >= 80


@pytest.mark.parametrize(("path", "entry"), ANNOTATED, ids=[p for p, _ in ANNOTATED])
def test_annotated_value_has_source_and_tag(path, entry):
    assert isinstance(entry.get("source"), str), path
    assert entry["source"].strip(), path
    assert entry.get("tag") in TAGS, (path, entry.get("tag"))


@pytest.mark.parametrize(
    ("path", "key", "value"),
    BARE,
    ids=[p for p, _, _ in BARE],
)
def test_only_identifiers_are_bare(path, key, value):
    assert key in BARE_IDENTIFIERS, f"{path} = {value!r} is a bare value without source and tag"


def test_bare_identifiers_are_strings_or_the_format_number():
    for path, key, value in BARE:
        if key in BARE_IDENTIFIERS - {"format"}:
            assert isinstance(value, str), path
        elif key == "format":
            assert isinstance(value, int), path


def test_provenance_has_an_entry_for_every_annotated_path(model):
    for path, entry in ANNOTATED:
        assert path in model.provenance, path
        assert model.provenance[path].source == entry["source"]
        assert model.provenance[path].tag == entry["tag"]
    # the pitch radii are derived from teeth, module and helix angle (tag D), not annotated in the file
    derived = {"gear_mesh.pinion_radius", "gear_mesh.gear_radius"}
    assert set(model.provenance) == {p for p, _ in ANNOTATED} | derived
    assert all(model.provenance[p].tag == "D" for p in derived)


# ---------------------------------------------------------------------------------------------------------
# Units


@pytest.mark.parametrize(
    ("value", "dimension", "si"),
    [
        ("1250 mm", "length", 1.25),
        ("200 km/h", "speed", 200 / 3.6),
        ("20 deg", "angle", math.radians(20)),
        ("2.5e9 N/m", "stiffness", 2.5e9),
        ("30 kg m^2", "inertia", 30.0),
        ("9.2e4 N m/rad", "torsional_stiffness", 9.2e4),
        ("100 kN", "force", 1e5),
        ("7850 kg/m^3", "density", 7850.0),
        ("80.8 GPa", "pressure", 80.8e9),
        (625, "length", 625.0),
    ],
)
def test_to_si(value, dimension, si):
    assert to_si(value, dimension, "field") == pytest.approx(si, rel=1e-12)


def test_to_si_wrong_dimension_names_the_field():
    with pytest.raises(ModelError, match=r"^wheelset\.wheel_radius: got '5 kg'"):
        to_si("5 kg", "length", "wheelset.wheel_radius")


def test_to_si_unknown_unit():
    with pytest.raises(ModelError, match="unknown unit 'furlong'"):
        to_si("3 furlong", "length", "x")


def test_annotated_array_with_unit_is_converted():
    r = Reader({"x": {"value": [100, 250], "unit": "mm", "source": "s", "tag": "E"}}, "rotor", {})
    assert r.vector("x", "length") == pytest.approx((0.1, 0.25))
    assert r.provenance["rotor.x"].tag == "E"


def test_builtin_units_are_converted(model):
    assert model.rotor.node_x[-1] == pytest.approx(1.234)  # [.., 1234] mm (the calibrated pinion node)
    assert model.wheel_radius == pytest.approx(0.625)
    assert model.mesh.normal_pressure_angle == pytest.approx(math.radians(20))
    assert model.gear_clutch.stiffness == pytest.approx(3e7)  # "3e7" with unit "N m/rad"
    assert model.gear_inertia == pytest.approx(21.0)  # calibrated (issue 10): 18-40 kg m^2, prior 30
    assert model.disc_clutch.stiffness == pytest.approx(8.942e4)  # calibrated to the paper's 4.07 Hz
    assert model.operating_point.speed == pytest.approx(200 / 3.6)


@pytest.mark.parametrize(
    ("section", "key", "line", "read", "si"),
    [
        ("[wheelset]", "wheel_radius", 'wheel_radius = "1250 mm"', lambda m: m.wheel_radius, 1.25),
        ("[operating_point]", "speed", 'speed = "200 km/h"', lambda m: m.operating_point.speed, 200 / 3.6),
        (
            "[gear_mesh]",
            "normal_pressure_angle",
            'normal_pressure_angle = "20 deg"',
            lambda m: m.mesh.normal_pressure_angle,
            math.pi / 9,
        ),
        ("[gear_mesh]", "stiffness", 'stiffness = "2.5e9 N/m"', lambda m: m.mesh.stiffness, 2.5e9),
        ("[gear]", "polar_inertia", 'polar_inertia = "30 kg m^2"', lambda m: m.gear_inertia, 30.0),
        (
            "[disc_clutch]",
            "stiffness",
            'stiffness = "9.2e4 N m/rad"',
            lambda m: m.disc_clutch.stiffness,
            9.2e4,
        ),
        ("[disc_clutch]", "stiffness", "stiffness = 9.2e4", lambda m: m.disc_clutch.stiffness, 9.2e4),
        (
            "[rotor]",
            "node_x",
            "node_x = { value = [0, 0.06, 0.12, 0.22, 0.29, 0.34, 0.44, 0.54, 0.64, 0.74, "
            '0.83, 0.9, 0.98, 1.06, 1.16, 1.26], unit = "m" }',
            lambda m: m.rotor.node_x[-1],
            1.26,
        ),
        (
            "[hollow_shaft]",
            "stiffnesses",
            'stiffnesses = { value = ["6.39e7 N m/rad", 6.39e7, "63.9e6 N m/rad", 6.39e7] }',
            lambda m: m.hollow_shaft.stiffnesses,
            (6.39e7,) * 4,
        ),
    ],
    ids=lambda v: v if isinstance(v, str) and "=" in v else None,
)
def test_plain_and_string_quantities_in_a_model_file(text, section, key, line, read, si):
    assert read(model_from_toml(replace_line(text, section, key, line))) == pytest.approx(si, rel=1e-12)


def test_wrong_dimension_in_model_file_names_the_toml_path(text):
    err = load_error(replace_line(text, "[wheelset]", "wheel_radius", 'wheel_radius = "5 kg"'))
    assert_names(err, "wheelset.wheel_radius", "'5 kg'")
    assert "length" in str(err)


def test_wrong_dimension_in_annotated_value(text):
    bad = replace_once(
        text, 'wheel_radius = { value = 625, unit = "mm"', 'wheel_radius = { value = 5, unit = "kg"'
    )
    err = load_error(bad)
    assert_names(err, "wheelset.wheel_radius", "5 kg")


def test_wrong_dimension_in_an_array_names_the_element(text):
    bad = replace_once(text, "node_x = { value = [0, 60, 120,", 'node_x = { value = [0, "60 kg", 120,')
    err = load_error(bad)
    assert_names(err, "rotor.node_x[1]", "60 kg")


# ---------------------------------------------------------------------------------------------------------
# Bad files


def test_unknown_key_of_an_optional_value_names_its_path(text):
    bad = replace_line(text, "[disc_clutch]", "stiffness", "stiffness = 9.2e4\ndampng = 10.0")
    err = load_error(bad)
    assert_names(err, "disc_clutch.dampng", "10.0")
    assert "unknown key" in str(err)


def test_unknown_key_in_an_array_of_tables(text):
    bad = replace_once(text, 'name = "pinion"\n', 'name = "pinion"\nmas = 3\n')
    assert_names(load_error(bad), "rotor.discs[5].mas", "3")


def test_unknown_top_level_section(text):
    bad = replace_once(text, "[model]\n", "[modle]\nname = 'x'\n\n[model]\n")
    err = load_error(bad)
    assert err.field == "modle"
    assert "unknown key" in str(err)


def test_unknown_annotation_key(text):
    bad = replace_once(
        text, 'pinion_node = { value = 16, tag = "P",', 'pinion_node = { value = 16, tga = "x", tag = "P",'
    )
    err = load_error(bad)
    assert err.field == "rotor.pinion_node"
    assert "tga" in str(err)


def test_typo_of_a_required_key_is_an_error(text):
    bad = replace_once(text, "[disc_clutch]\nstiffness =", "[disc_clutch]\nstifness =")
    err = load_error(bad)
    assert err.field.startswith("disc_clutch.")


def test_typo_of_a_required_key_names_the_typo(text):
    bad = replace_once(text, "[disc_clutch]\nstiffness =", "[disc_clutch]\nstifness =")
    assert "disc_clutch.stifness" in str(load_error(bad))


def test_negative_disc_mass(text):
    bad = replace_once(
        text,
        'mass = { value = 118, unit = "kg", tag = "E", source = "parameters.md',
        'mass = { value = -118, unit = "kg", tag = "E", source = "parameters.md',
    )
    err = load_error(bad)
    assert_names(err, "rotor.discs[0].mass", "-118")


def test_bearing_node_out_of_range(text):
    bad = replace_once(text, "node = { value = 3, tag", "node = { value = 25, tag")
    err = load_error(bad)
    assert_names(err, "bearings[0].node", "25")
    assert "1 to 16" in str(err)


def test_disc_node_out_of_range(text):
    bad = replace_once(text, 'name = "pinion"\nnode = { value = 16,', 'name = "pinion"\nnode = { value = 17,')
    err = load_error(bad)
    assert_names(err, "rotor.discs[5].node", "17")
    assert "1 to 16" in str(err)


@pytest.mark.parametrize(("positions", "index", "value"), [("[3, 9]", 1, "9"), ("[0, 5]", 0, "0")])
def test_wheel_positions_out_of_range(text, positions, index, value):
    bad = replace_once(
        text, "wheel_positions = { value = [3, 5]", f"wheel_positions = {{ value = {positions}"
    )
    err = load_error(bad)
    assert_names(err, f"wheelset.wheel_positions[{index}]", value)
    assert "1 to 7" in str(err)


@pytest.mark.parametrize(
    ("old", "new", "coordinate"),
    [
        ("inertias = { value = [2, 0.3, 134.1,", "inertias = { value = [0, 0.3, 134.1,", "wheelset.phi26"),
        ("value = [4.3025, 0.605, 0.605", "value = [4.3025, 0.0, 0.605", "hollow_shaft.phi22"),
    ],
)
def test_zero_torsional_inertia_makes_mass_matrix_singular(text, old, new, coordinate):
    err = load_error(replace_once(text, old, new))
    assert "positive definite" in str(err)
    assert coordinate in str(err)


def test_toml_syntax_error(text):
    bad = replace_once(text, "[gear]\n", "[gear\n")
    err = load_error(bad)
    assert err.field == "edited.toml"
    assert "TOML" in str(err)
    assert "line" in str(err)


def test_missing_section(text):
    lines = text.splitlines(keepends=True)
    start = lines.index("[gear]\n")
    assert lines[start + 1].startswith("polar_inertia =")
    end = lines.index("\n", start)  # the section ends at the next blank line
    bad = "".join(lines[:start] + lines[end:])
    err = load_error(bad)
    assert_names(err, "gear", "None")
    assert "missing" in str(err)


def test_missing_key(text):
    bad = replace_line(text, "[wheelset]", "wheel_radius", "")
    err = load_error(bad)
    assert_names(err, "wheelset.wheel_radius", "None")
    assert "missing" in str(err)


@pytest.mark.parametrize(("inner", "shown"), [("100", "0.1"), ("90", "0.09")])
def test_inner_diameter_not_less_than_outer(text, inner, shown):
    bad = replace_once(text, "inner_diameter = { value = 0,", f"inner_diameter = {{ value = {inner},")
    err = load_error(bad)
    assert_names(err, "rotor.inner_diameter[0]", shown)
    assert "outer diameter" in str(err)


@pytest.mark.parametrize(
    "matrix",
    [
        "[[-1, 0, 0], [0, 1, 0], [0, 0, 1]]",  # a reflection (determinant -1)
        "[[-2, 0, 0], [0, 1, 0], [0, 0, -1]]",  # not orthonormal
        "[[1, 0, 0], [0, 1, 0]]",  # wrong shape
    ],
)
def test_stator_to_rotor_must_be_a_rotation(text, matrix):
    bad = replace_once(
        text,
        "stator_to_rotor = { value = [[-1, 0, 0], [0, 1, 0], [0, 0, -1]]",
        f"stator_to_rotor = {{ value = {matrix}",
    )
    err = load_error(bad)
    assert err.field == "frames.stator_to_rotor"
    assert str(err).startswith("frames.stator_to_rotor: got [[")


def test_custom_polach_set_loads(text):
    model = model_from_toml(custom_adhesion(text))
    assert model.creep_law.k_slip == pytest.approx(0.1)
    assert model.creep_law.k_adhesion == pytest.approx(0.3)


def test_custom_polach_ks_greater_than_ka(text):
    err = load_error(custom_adhesion(text, k_slip="0.5"))
    assert_names(err, "adhesion.parameters.k_slip", "0.5")
    assert "0.3" in str(err)


def test_custom_polach_negative_friction(text):
    err = load_error(custom_adhesion(text, static_friction="-0.55"))
    assert_names(err, "adhesion.parameters.static_friction", "-0.55")


def test_custom_polach_unknown_parameter(text):
    err = load_error(custom_adhesion(text, extra="k_slp = 0.1\n"))
    assert_names(err, "adhesion.parameters.k_slp", "0.1")


def test_custom_polach_wrong_dimension_names_the_path_once(text):
    err = load_error(custom_adhesion(text, static_friction='"0.55 kg"'))
    assert_names(err, "adhesion.parameters.static_friction", "0.55 kg")


def test_unknown_condition(text):
    bad = replace_once(text, 'condition = { value = "dry"', 'condition = { value = "icy"')
    assert_names(load_error(bad), "adhesion.condition", "'icy'")


@pytest.mark.parametrize(
    ("new", "value"), [('value = 9, unit = "kg"', "9 kg"), ('value = -9, unit = "mm"', "-9")]
)
def test_gear_mesh_quantity_error_names_the_path_once(text, new, value):
    bad = replace_once(text, 'normal_module = { value = 9, unit = "mm"', f"normal_module = {{ {new}")
    assert_names(load_error(bad), "gear_mesh.normal_module", value)


def test_gear_mesh_loaded_flank(text):
    bad = replace_once(text, 'loaded_flank = { value = "auto",', "loaded_flank = { value = 3,")
    assert_names(load_error(bad), "gear_mesh.loaded_flank", "3")
    bad = replace_once(text, 'loaded_flank = { value = "auto",', 'loaded_flank = { value = "Traction",')
    assert_names(load_error(bad), "gear_mesh.loaded_flank", "Traction")


def test_stator_inertia_not_positive_definite_names_the_path(text):
    bad = replace_once(
        text,
        "[[266.2, 0, 0], [0, 461.2, 0], [0, 0, 358.6]]",
        "[[266.2, 0, 0], [0, -461.2, 0], [0, 0, 358.6]]",
    )
    err = load_error(bad)
    assert err.field == "stator.inertia"


def test_stator_inertia_not_positive_definite_is_a_model_error(text):
    bad = replace_once(
        text,
        "[[266.2, 0, 0], [0, 461.2, 0], [0, 0, 358.6]]",
        "[[266.2, 0, 0], [0, -461.2, 0], [0, 0, 358.6]]",
    )
    assert "positive definite" in str(load_error(bad))


@pytest.mark.parametrize(
    ("old", "new", "path", "value"),
    [
        ('material = "steel"\nnode_x', 'material = "stel"\nnode_x', "rotor.material", "'stel'"),
        (
            "packet_nodes = { value = [6, 7, 8, 9, 10]",
            "packet_nodes = { value = [6, 7, 8, 9, 20]",
            "rotor.packet_nodes[4]",
            "20",
        ),
        ("node_x = { value = [0, 60, 120,", "node_x = { value = [0, 160, 120,", "rotor.node_x", "0.16"),
        (
            "outer_diameter = { value = [90, 120,",
            "outer_diameter = { value = [120,",
            "rotor.outer_diameter",
            "[120",
        ),
        (
            "value = [6.39e7, 6.39e7, 6.39e7, 6.39e7]",
            "value = [6.39e7, 6.39e7, 6.39e7]",
            "hollow_shaft.stiffnesses",
            "63900000.0",
        ),
        (
            "inertias = { value = [2, 0.3, 134.1,",
            "inertias = { value = [-2, 0.3, 134.1,",
            "wheelset.inertias[0]",
            "-2",
        ),
        ('form = { value = "relative"', 'form = { value = "absolute"', "motor.form", "'absolute'"),
        ("count = { value = 46,", "count = { value = 0,", "rotor.copper_bars.count", "0"),
        ("creepage = { value = 0.002", "creepage = { value = 1.5", "operating_point.creepage", "1.5"),
        ("node = { value = 3, tag", "node = { value = true, tag", "bearings[0].node", "True"),
        ('value = "210 GPa"', 'value = "210 GPascal"', "materials.steel.youngs_modulus", "GPascal"),
        (
            'free_length = { value = 40, unit = "mm", tag = "E", source = "usual',
            'free_length = { value = 400, unit = "mm", tag = "E", source = "usual',
            "rotor.rings[0].free_length",
            "0.4",
        ),
    ],
)
def test_other_invalid_values(text, old, new, path, value):
    assert_names(load_error(replace_once(text, old, new)), path, value)


def test_missing_model_file_is_a_model_error(tmp_path):
    with pytest.raises(ModelError, match=r"^--model: got '.*nope\.toml'"):
        load_model(tmp_path / "nope.toml")


def test_load_model_reads_a_file(tmp_path, text, model):
    path = tmp_path / "copy.toml"
    path.write_text(text, encoding="utf-8")
    loaded = load_model(path)
    assert loaded.source_text == text
    np.testing.assert_array_equal(
        locodrive.drive_system(loaded).system.mass, locodrive.drive_system(model).system.mass
    )


def test_load_model_error_uses_file_name_for_syntax_errors(tmp_path):
    path = tmp_path / "broken.toml"
    path.write_text("[model\n", encoding="utf-8")
    with pytest.raises(ModelError) as info:
        load_model(path)
    assert info.value.field == str(path)
