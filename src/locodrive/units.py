"""Units at the edges of locodrive.

Inside the library every quantity is SI (m, kg, s, rad, N, Pa, N/m, N·m/rad, kg·m², Hz only where a name
says ``_hz``).  Model files and command-line options may give quantities as strings with units, for example
``"1250 mm"``, ``"2.5e9 N/m"``, ``"20 deg"`` or ``"30 kg m^2"``; :func:`to_si` converts them, checking the
physical dimension against what the field expects.  Bare numbers are taken as SI.

Used by :mod:`locodrive.modelfile` (model files) and :mod:`locodrive.cli` (options).
"""

from __future__ import annotations

import functools
import math
import re

from .errors import ModelError

# Base dimensions: (m, kg, s, rad).  Angles are tracked so that "N m/rad" and "N m" can be told apart
# loosely: rad is treated as dimensionless when comparing (a torque per radian is a torque per unit angle).
_Dim = tuple[int, int, int]

_UNITS: dict[str, tuple[float, _Dim]] = {
    # length
    "m": (1.0, (1, 0, 0)),
    "mm": (1e-3, (1, 0, 0)),
    "cm": (1e-2, (1, 0, 0)),
    "um": (1e-6, (1, 0, 0)),
    "µm": (1e-6, (1, 0, 0)),
    "km": (1e3, (1, 0, 0)),
    # mass
    "kg": (1.0, (0, 1, 0)),
    "g": (1e-3, (0, 1, 0)),
    "t": (1e3, (0, 1, 0)),
    # time
    "s": (1.0, (0, 0, 1)),
    "ms": (1e-3, (0, 0, 1)),
    "h": (3600.0, (0, 0, 1)),
    "min": (60.0, (0, 0, 1)),
    # frequency
    "Hz": (1.0, (0, 0, -1)),
    "kHz": (1e3, (0, 0, -1)),
    "rpm": (2.0 * math.pi / 60.0, (0, 0, -1)),
    # force, pressure, energy
    "N": (1.0, (1, 1, -2)),
    "kN": (1e3, (1, 1, -2)),
    "MN": (1e6, (1, 1, -2)),
    "Pa": (1.0, (-1, 1, -2)),
    "kPa": (1e3, (-1, 1, -2)),
    "MPa": (1e6, (-1, 1, -2)),
    "GPa": (1e9, (-1, 1, -2)),
    "J": (1.0, (2, 1, -2)),
    # angles (dimensionless)
    "rad": (1.0, (0, 0, 0)),
    "deg": (math.pi / 180.0, (0, 0, 0)),
    "°": (math.pi / 180.0, (0, 0, 0)),
    "1": (1.0, (0, 0, 0)),
    "%": (1e-2, (0, 0, 0)),
}

#: Named physical dimensions that model fields expect, as (m, kg, s) exponents.
DIMENSIONS: dict[str, _Dim] = {
    "dimensionless": (0, 0, 0),
    "angle": (0, 0, 0),
    "length": (1, 0, 0),
    "mass": (0, 1, 0),
    "time": (0, 0, 1),
    "frequency": (0, 0, -1),
    "speed": (1, 0, -1),
    "force": (1, 1, -2),
    "pressure": (-1, 1, -2),
    "density": (-3, 1, 0),
    "inertia": (2, 1, 0),
    "stiffness": (0, 1, -2),
    "torsional_stiffness": (2, 1, -2),
    "damping": (0, 1, -1),
    "torsional_damping": (2, 1, -1),
    "torque": (2, 1, -2),
}

_NUMBER = r"[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?"
_QUANTITY = re.compile(rf"^\s*({_NUMBER})\s*(.*?)\s*$")
_FACTOR = re.compile(r"^([^\^]+?)(?:\^?([-+]?\d+))?$")


@functools.lru_cache(maxsize=512)
def _parse_unit(text: str) -> tuple[float, _Dim]:
    """Scale to SI and dimension of a unit expression such as ``"N m/rad"`` or ``"kg/m^3"``."""
    scale, dim = 1.0, [0, 0, 0]
    text = text.replace("·", " ").replace("*", " ").replace("²", "^2").replace("³", "^3")
    if text in ("km/h", "kmh", "kph"):
        return 1.0 / 3.6, (1, 0, -1)
    numerator, *denominators = text.split("/")
    groups = [(numerator, 1)] + [(d, -1) for d in denominators]
    for group, sign in groups:
        for token in group.split():
            match = _FACTOR.match(token)
            if match is None or match.group(1) not in _UNITS:
                raise KeyError(token)
            factor, factor_dim = _UNITS[match.group(1)]
            power = sign * int(match.group(2) or 1)
            scale *= factor**power
            dim = [d + power * fd for d, fd in zip(dim, factor_dim, strict=True)]
    return scale, (dim[0], dim[1], dim[2])


def unit_scale(unit: str) -> float:
    """SI scale factor of a unit expression (``"mm"`` -> 1e-3, ``"km/h"`` -> 1/3.6); KeyError if unknown."""
    return _parse_unit(unit)[0] if unit else 1.0


def split_quantity(text: str) -> tuple[float, str]:
    """``"1250 mm"`` -> ``(1250.0, "mm")``; raises ValueError if it is not ``<number> <unit>``."""
    match = _QUANTITY.match(text)
    if match is None:
        raise ValueError(text)
    return float(match.group(1)), match.group(2)


def any_to_si(value: object, unit: str | None = None) -> float:
    """A number (in ``unit``, SI if None) or a ``"<number> <unit>"`` string of any dimension, in SI.

    For values whose dimension the caller cannot know (parameter paths); raises ValueError or KeyError.
    """
    if isinstance(value, str):
        number, text_unit = split_quantity(value)
        return number * unit_scale(text_unit)
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise ValueError(value)
    return float(value) * unit_scale(unit or "")


def to_si(value: object, dimension: str, field: str) -> float:
    """Convert a number or a quantity string to an SI float of the expected dimension.

    Parameters
    ----------
    value : float, int or str
        A bare number (taken as SI) or a string ``"<number> <unit>"`` such as ``"1250 mm"``.
    dimension : str
        A key of :data:`DIMENSIONS`, for example ``"length"`` or ``"torsional_stiffness"``.
    field : str
        Name of the field for error messages (a TOML path).

    Returns
    -------
    float
        The value in SI units.

    Raises
    ------
    ModelError
        If the value is not a number, its unit is unknown or its dimension is not the expected one.

    Examples
    --------
    >>> to_si("1250 mm", "length", "wheel.diameter")
    1.25
    >>> round(to_si("200 km/h", "speed", "v"), 6)
    55.555556
    """
    expected = DIMENSIONS[dimension]
    if isinstance(value, bool):
        raise ModelError(field, value, f"a number or a quantity string of dimension {dimension}")
    if isinstance(value, int | float):
        if not math.isfinite(value):
            raise ModelError(field, value, "a finite number")
        return float(value)
    if not isinstance(value, str):
        raise ModelError(field, value, f"a number or a quantity string of dimension {dimension}")
    match = _QUANTITY.match(value)
    if match is None:
        raise ModelError(field, value, f"'<number> <unit>' of dimension {dimension}")
    number, unit = float(match.group(1)), match.group(2)
    if not unit:
        return number
    try:
        scale, dim = _parse_unit(unit)
    except KeyError as exc:
        raise ModelError(field, value, f"a known unit (unknown unit {exc.args[0]!r})") from None
    if dim != expected:
        raise ModelError(field, value, f"a quantity of dimension {dimension}")
    return number * scale
