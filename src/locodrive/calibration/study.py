"""Sensitivity table: relative sensitivities ``(p / f_v) d f_v / d p`` of the first modes to model values.

:func:`model_parameters` lists every numeric value of a model document that can be varied (scalars and
list entries, by TOML path; integers that are node numbers or counts, zero values, frames and the
operating point are left out); :func:`sensitivity_table` evaluates the analytic sensitivities of
:mod:`.sensitivity` for them.  Used by ``locodrive sensitivity`` and its heat-map plot.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from ..component import Array
from .paths import get_value
from .sensitivity import drive_from_data, frequency_sensitivities, matrix_derivative

_SKIP_TABLES = ("model", "frames", "operating_point", "excitation", "adhesion", "motor")
_SKIP_KEYS = {
    "node",
    "attached_node",
    "packet_nodes",
    "pinion_node",
    "wheel_positions",
    "count",
    "format",
    "loaded_flank",
    "angle",
}


@dataclass(frozen=True, slots=True)
class SensitivityTable:
    """Relative sensitivities (modes x parameters) with the base frequencies and parameter values."""

    frequencies_hz: Array
    parameters: tuple[str, ...]
    values: Array
    relative: Array

    def plot(self):  # matplotlib objects: imported only in plots/
        """Heat map; see :func:`locodrive.plots.sensitivity.plot_sensitivity`."""
        from ..plots.sensitivity import plot_sensitivity

        return plot_sensitivity(self)


def _walk(node: Any, path: str):
    if isinstance(node, dict) and "value" in node:
        yield from _walk(node["value"], path)
    elif isinstance(node, dict):
        for key, value in node.items():
            yield from _walk(value, f"{path}.{key}" if path else key)
    elif isinstance(node, list):
        for i, v in enumerate(node):
            yield from _walk(v, f"{path}[{i}]")
    elif isinstance(node, int | float | str) and not isinstance(node, bool):
        yield path


def model_parameters(data: dict) -> tuple[str, ...]:
    """TOML paths of all numeric values that a sensitivity study can vary."""
    out = []
    for path in _walk(data, ""):
        top = path.split(".")[0].split("[")[0]
        key = path.split(".")[-1].split("[")[0]
        if top in _SKIP_TABLES or key in _SKIP_KEYS:
            continue
        try:
            value = get_value(data, path)
        except Exception:
            continue
        if value != 0.0:
            out.append(path)
    return tuple(out)


def sensitivity_table(
    data: dict, parameters: tuple[str, ...] | None = None, modes: int = 10
) -> SensitivityTable:
    """Relative sensitivities of the first ``modes`` natural frequencies (the rigid mode excluded)."""
    parameters = model_parameters(data) if parameters is None else parameters
    drive = drive_from_data(data)
    derivatives = [matrix_derivative(data, p) for p in parameters]
    f, df = frequency_sensitivities(drive.conservative(), derivatives)
    values = np.array([d.value for d in derivatives])
    elastic = np.flatnonzero(f > 1e-6)[:modes]
    rel = df[elastic] * values[None, :] / f[elastic, None]
    return SensitivityTable(frequencies_hz=f[elastic], parameters=parameters, values=values, relative=rel)
