"""Model parameters of a study addressed by their TOML path in the model file.

Sweeps and Monte Carlo studies vary model values by the same paths that the model file, its error
messages and ``locodrive calibrate`` use: ``disc_clutch.stiffness``, ``gear_mesh.stiffness``,
``gear.polar_inertia``, ``wheelset.stiffnesses[2]``, ``bearings[0].stiffness[1]``,
``stator.inertia[1][1]``, ``stator.silent_blocks[*].stiffness[2]`` (one factor for all entries).
:func:`with_values` applies the changes to the model's parsed document
(:mod:`locodrive.calibration.paths`) and validates the result like any model file; the variant's source
text is the changed document, so variants of variants work and a variant's hash differs from the
original's.  Values are SI.

Used by parameter sweeps (:mod:`locodrive.studies.sweep`) and Monte Carlo studies
(:mod:`locodrive.studies.montecarlo`).
"""

from __future__ import annotations

import functools
import math

from ..calibration.paths import get_value
from ..calibration.paths import with_value as document_with_value
from ..calibration.writer import document_text
from ..drive.model import DriveModel
from ..errors import ModelError
from ..modelfile import model_from_data, parse_toml


@functools.lru_cache(maxsize=64)
def _parsed(text: str) -> dict:
    return parse_toml(text)


def _document(model: DriveModel, path: str) -> dict:
    if not model.source_text:
        raise ModelError("parameter path", path, "a model loaded from a model file (paths address its TOML)")
    return _parsed(model.source_text)


def model_value(model: DriveModel, path: str) -> float:
    """The number at the TOML ``path`` of the model's file [SI].

    Raises
    ------
    ModelError
        If the path does not name a number of the model file.

    Examples
    --------
    >>> import locodrive as ld
    >>> model_value(ld.builtin_model(), "gear_mesh.normal_pressure_angle") == 20 * 3.141592653589793 / 180
    True
    """
    return get_value(_document(model, path), path)


def with_values(model: DriveModel, changes: tuple[tuple[str, float], ...]) -> DriveModel:
    """A new model with each ``(path, value)`` applied to its model file [SI]; the input is not changed.

    Raises
    ------
    ModelError
        If a path does not name a number of the model file, a value is not finite, or the changed model
        is invalid (for example a negative mass).
    """
    if not changes:
        return model
    data = _document(model, changes[0][0])
    for path, value in changes:
        if not math.isfinite(float(value)):
            raise ModelError(path, value, "a finite number")
        data = document_with_value(data, path, float(value))
    return model_from_data(data, document_text(data))


def with_value(model: DriveModel, path: str, value: float) -> DriveModel:
    """A new model with the number at ``path`` replaced by ``value`` [SI] (see :func:`with_values`)."""
    return with_values(model, ((path, value),))
