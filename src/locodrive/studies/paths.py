"""Model parameters addressed by a dotted path on the :class:`~locodrive.drive.model.DriveModel` dataclasses.

A path names a number in the model's frozen dataclasses: ``disc_clutch.stiffness``, ``gear_inertia``,
``mesh.stiffness``, ``wheelset.stiffnesses[2]``, ``bearings[0].stiffness[1]``, ``stator.inertia[1][1]``,
``rotor.discs[3].mass``.  :func:`model_value` reads it, :func:`with_value` returns a new model with the value
replaced (``dataclasses.replace`` all the way down; nothing is mutated).  Values are SI, as in the model.

Used by parameter sweeps (:mod:`locodrive.studies.sweep`) and Monte Carlo studies
(:mod:`locodrive.studies.montecarlo`).
"""

from __future__ import annotations

import dataclasses
import math
import re
from typing import Any

import numpy as np

from ..drive.model import DriveModel
from ..errors import ModelError

_TOKEN = re.compile(r"\.?([A-Za-z_][A-Za-z0-9_]*)|\[(\d+)\]")
_EXPECTED = "a dotted path to a number of the model, e.g. disc_clutch.stiffness or wheelset.stiffnesses[2]"


def _tokens(path: str) -> list[str | int]:
    """Split ``a.b[2].c`` into ``["a", "b", 2, "c"]``; raise :class:`ModelError` on anything else."""
    tokens: list[str | int] = []
    pos = 0
    for match in _TOKEN.finditer(path):
        if match.start() != pos:
            break
        tokens.append(match.group(1) if match.group(1) else int(match.group(2)))
        pos = match.end()
    if pos != len(path) or not tokens or not isinstance(tokens[0], str):
        raise ModelError("parameter path", path, _EXPECTED)
    return tokens


def _child(node: Any, token: str | int, path: str) -> Any:
    if isinstance(token, str):
        if not dataclasses.is_dataclass(node) or token not in {f.name for f in dataclasses.fields(node)}:
            raise ModelError("parameter path", path, f"{_EXPECTED} ({token!r} is not a field there)")
        return getattr(node, token)
    if not isinstance(node, tuple | list | np.ndarray) or token >= len(node):
        raise ModelError("parameter path", path, f"{_EXPECTED} (index [{token}] out of range)")
    return node[token]


def _replaced(node: Any, tokens: list[str | int], value: float, path: str) -> Any:
    if not tokens:
        if isinstance(node, bool) or not isinstance(node, int | float | np.floating):
            raise ModelError("parameter path", path, f"{_EXPECTED} (it names a {type(node).__name__})")
        return round(value) if isinstance(node, int) else float(value)
    token, rest = tokens[0], tokens[1:]
    child = _replaced(_child(node, token, path), rest, value, path)
    if isinstance(token, str):
        return dataclasses.replace(node, **{token: child})
    if isinstance(node, np.ndarray):
        out = np.array(node, dtype=float)
        out[token] = child
        return out
    items = list(node)
    items[token] = child
    return type(node)(items)


def model_value(model: DriveModel, path: str) -> float:
    """The number at ``path`` [SI].

    Parameters
    ----------
    model : DriveModel
        The drive model.
    path : str
        Dotted path, e.g. ``"disc_clutch.stiffness"``.

    Returns
    -------
    float

    Raises
    ------
    ModelError
        If the path does not name a number of the model.

    Examples
    --------
    >>> import locodrive as ld
    >>> model_value(ld.builtin_model(), "disc_clutch.stiffness")
    92000.0
    """
    node: Any = model
    for token in _tokens(path):
        node = _child(node, token, path)
    if isinstance(node, bool) or not isinstance(node, int | float | np.floating):
        raise ModelError("parameter path", path, f"{_EXPECTED} (it names a {type(node).__name__})")
    return float(node)


def with_value(model: DriveModel, path: str, value: float) -> DriveModel:
    """A copy of ``model`` with the number at ``path`` replaced by ``value`` [SI].

    Parameters
    ----------
    model : DriveModel
        The drive model (not changed).
    path : str
        Dotted path, e.g. ``"wheelset.stiffnesses[2]"``.
    value : float
        New value in SI units; must be finite.

    Returns
    -------
    DriveModel

    Raises
    ------
    ModelError
        If the path does not name a number of the model or the value is not finite.
    """
    if not math.isfinite(float(value)):
        raise ModelError(path, value, "a finite number")
    return _replaced(model, _tokens(path), float(value), path)


def with_values(model: DriveModel, changes: tuple[tuple[str, float], ...]) -> DriveModel:
    """Apply several ``(path, value)`` replacements in order (see :func:`with_value`)."""
    for path, value in changes:
        model = with_value(model, path, value)
    return model
