"""Excitation frequencies over speed for the Campbell diagram: fixed harmonics, inverter lines, mesh, orders.

:func:`excitation_lines` builds the lines: the model's fixed harmonics (Tab. 2), inverter lines
``m f_c +- n f_1`` from a carrier f_c and a supply frequency f_1 given as :class:`FrequencyLaw` of speed,
the gear mesh ``z_P f_rotor`` (``z_P = 27`` pinion teeth for the 109E, ``shared/research/parameters.md``
sec. 1: z1 = 27, z2 = 89; the model file has no tooth count, so it is an argument) and rotor speed orders
``k f_rotor``.  The default inverter orders (1, 3), (2, 0), (3, 3) are those that reproduce Tab. 2 with
f_c = 801 Hz and f_1 = 46 Hz (parameters.md sec. 1).

A :class:`FrequencyLaw` is a constant [Hz], a table of (speed [m/s], frequency [Hz]) interpolated linearly
and held constant beyond its ends, or an arithmetic expression of ``v`` [m/s] and ``f_rotor`` [Hz] (numbers,
``+ - * / **`` and parentheses; no other names or calls).  :func:`parse_frequency_law` reads the
command-line form, where tables and ``v_kmh`` are in km/h.

Used by :mod:`locodrive.studies.campbell` and the ``locodrive campbell`` command.
"""

from __future__ import annotations

import ast
import operator
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from ..component import Array
from ..drive.model import DriveModel
from ..errors import ModelError

#: Pinion teeth of the 109E (parameters.md sec. 1: z1 = 27, z2 = 89).
PINION_TEETH = 27
#: Inverter lines of Tab. 2: f_c +- 3 f_1, 2 f_c, 3 f_c +- 3 f_1 (parameters.md sec. 1).
PWM_ORDERS = ((1, 3), (2, 0), (3, 3))
_OPS = {ast.Add: operator.add, ast.Sub: operator.sub, ast.Mult: operator.mul, ast.Div: operator.truediv}
_OPS[ast.Pow] = operator.pow


@dataclass(frozen=True, slots=True)
class FrequencyLaw:
    """A frequency [Hz] as a function of speed v [m/s] and rotor frequency f_rotor [Hz].

    Attributes
    ----------
    text : str
        How it was given (for labels).
    constant : float or None
        A fixed frequency [Hz].
    table : tuple of (float, float)
        (speed [m/s], frequency [Hz]) points, increasing speed.
    expression : str or None
        An expression of ``v`` and ``f_rotor``.
    """

    text: str
    constant: float | None = None
    table: tuple[tuple[float, float], ...] = ()
    expression: str | None = None

    def __call__(self, speed: Array, rotor_hz: Array) -> Array:
        """Frequencies [Hz] at the speeds [m/s] with the rotor frequencies [Hz]."""
        speed, rotor_hz = np.asarray(speed, dtype=float), np.asarray(rotor_hz, dtype=float)
        if self.constant is not None:
            return np.full(speed.shape, self.constant)
        if self.table:
            v, f = np.array(self.table).T
            return np.interp(speed, v, f)
        tree = ast.parse(self.expression or "", mode="eval")
        return np.broadcast_to(
            _evaluate(tree.body, {"v": speed, "f_rotor": rotor_hz}, self.text), speed.shape
        )


def _evaluate(node: ast.AST, names: dict[str, Array], text: str):
    if isinstance(node, ast.Constant) and isinstance(node.value, int | float):
        return float(node.value)
    if isinstance(node, ast.Name) and node.id in names:
        return names[node.id]
    if isinstance(node, ast.UnaryOp) and isinstance(node.op, ast.USub | ast.UAdd):
        value = _evaluate(node.operand, names, text)
        return -value if isinstance(node.op, ast.USub) else value
    if isinstance(node, ast.BinOp) and type(node.op) in _OPS:
        return _OPS[type(node.op)](_evaluate(node.left, names, text), _evaluate(node.right, names, text))
    raise ModelError("frequency law", text, "a number, a table 'KMH:HZ,...' or an expression of v, f_rotor")


def parse_frequency_law(text: str) -> FrequencyLaw:
    """Read a frequency law from the command line.

    Accepted: a number [Hz] (``"801"``); a table of ``speed_kmh:frequency_hz`` pairs
    (``"0:801,120:801,220:650"``); an expression of ``v_kmh`` [km/h], ``v`` [m/s] and ``f_rotor`` [Hz]
    (``"3*f_rotor"``, ``"46*v_kmh/65"``).

    Raises
    ------
    ModelError
        If the text is none of these.
    """
    text = text.strip()
    try:
        return FrequencyLaw(text=text, constant=float(text))
    except ValueError:
        pass
    if ":" in text:
        try:
            pairs = [tuple(float(x) for x in item.split(":")) for item in text.split(",")]
            table = tuple(sorted((v / 3.6, f) for v, f in pairs))
        except ValueError:
            raise ModelError("frequency law", text, "a table 'KMH:HZ,KMH:HZ,...'") from None
        if any(len(p) != 2 for p in pairs):
            raise ModelError("frequency law", text, "a table 'KMH:HZ,KMH:HZ,...'")
        return FrequencyLaw(text=text, table=table)
    law = FrequencyLaw(text=text, expression=text.replace("v_kmh", "(v*3.6)"))
    law(np.array([1.0]), np.array([1.0]))  # validates the expression
    return law


@dataclass(frozen=True, slots=True)
class ExcitationLine:
    """An excitation frequency over the speeds: a label and frequencies [Hz] (one per speed)."""

    label: str
    frequencies_hz: Array


def excitation_lines(
    model: DriveModel,
    speeds: Array,
    rotor_hz: Array,
    *,
    fixed: bool = True,
    carrier: FrequencyLaw | None = None,
    supply: FrequencyLaw | None = None,
    pwm_orders: Sequence[tuple[int, int]] = PWM_ORDERS,
    pinion_teeth: int | None = PINION_TEETH,
    rotor_orders: Sequence[int] = (1,),
) -> tuple[ExcitationLine, ...]:
    """The excitation lines of a Campbell diagram.

    Parameters
    ----------
    model : DriveModel
        Its Tab. 2 harmonics are the fixed lines.
    speeds : ndarray
        Vehicle speeds [m/s].
    rotor_hz : ndarray
        Rotor frequency ``omega_0 / 2 pi`` at each speed [Hz].
    fixed : bool
        Include the model's fixed harmonics.
    carrier, supply : FrequencyLaw, optional
        Inverter carrier f_c and supply f_1; both needed for the lines ``m f_c +- n f_1``.
    pwm_orders : sequence of (m, n)
        Orders of the inverter lines.
    pinion_teeth : int or None
        z_P for the mesh line ``z_P f_rotor`` (None: no mesh line).
    rotor_orders : sequence of int
        Rotor speed orders ``k f_rotor``.

    Returns
    -------
    tuple of ExcitationLine
    """
    lines = []
    if fixed:
        lines += [
            ExcitationLine(f"{f:g} Hz (Tab. 2)", np.full(speeds.shape, float(f)))
            for f in model.excitation.frequencies_hz
        ]
    if carrier is not None and supply is not None:
        fc, f1 = carrier(speeds, rotor_hz), supply(speeds, rotor_hz)
        for m, n in pwm_orders:
            signs = (1, -1) if n else (1,)
            for sign in signs:
                label = f"{m} f_c" + (f" {'+' if sign > 0 else '-'} {n} f_1" if n else "")
                lines.append(ExcitationLine(label, m * fc + sign * n * f1))
    if pinion_teeth:
        if pinion_teeth < 1:
            raise ModelError("pinion_teeth", pinion_teeth, "a number of pinion teeth >= 1")
        lines.append(ExcitationLine(f"mesh {pinion_teeth} f_rotor", pinion_teeth * rotor_hz))
    lines += [ExcitationLine(f"{k} x rotor", k * rotor_hz) for k in rotor_orders]
    return tuple(lines)
