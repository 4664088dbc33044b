"""Study parameters by TOML path: the same names as the model file and ``locodrive calibrate``."""

from __future__ import annotations

import dataclasses

import pytest

import locodrive as ld
from locodrive.calibration.writer import document_text
from locodrive.errors import ModelError
from locodrive.modelfile import builtin_text, parse_toml
from locodrive.studies.paths import model_value, with_value, with_values


def test_document_text_round_trips_the_builtin_document():
    doc = parse_toml(builtin_text())
    assert parse_toml(document_text(doc)) == doc


def test_toml_paths_of_the_model_file():
    model = ld.builtin_model()
    assert model_value(model, "gear_mesh.stiffness") == model.mesh.stiffness
    assert model_value(model, "gear.polar_inertia") == model.gear_inertia
    assert model_value(model, "wheelset.wheel_radius") == pytest.approx(0.625)
    assert model_value(model, "rotor.outer_diameter[2]") == pytest.approx(0.13)


def test_variants_of_variants_and_the_original_untouched():
    model = ld.builtin_model()
    a = with_value(model, "gear_mesh.stiffness", 2e9)
    b = with_values(a, (("disc_clutch.stiffness", 5e5), ("gear.polar_inertia", 35.0)))
    assert (b.mesh.stiffness, b.disc_clutch.stiffness, b.gear_inertia) == (2e9, 5e5, 35.0)
    assert model.mesh.stiffness != 2e9
    assert ld.drive_structure(b).dofs.names == ld.drive_structure(model).dofs.names
    assert b.source_text != model.source_text


def test_bad_paths_and_values_are_clear_errors():
    model = ld.builtin_model()
    with pytest.raises(ModelError, match="disc_clutch"):
        model_value(model, "disc_clutch.stifness")
    with pytest.raises(ModelError, match="finite"):
        with_value(model, "disc_clutch.stiffness", float("nan"))
    with pytest.raises(ModelError, match=r"rotor\.discs"):
        with_value(model, "rotor.discs[0].mass", -5.0)  # validated like a model file
    programmatic = dataclasses.replace(model, source_text="")
    with pytest.raises(ModelError, match="model file"):
        model_value(programmatic, "disc_clutch.stiffness")
