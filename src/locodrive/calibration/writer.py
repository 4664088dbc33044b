"""Writing an updated model file: the input text with the calibrated entries rewritten in place.

Comments, order and every untouched line of the user's file stay as they are.  Each calibrated entry is
rewritten as one annotated inline table that records its fitted value, its prior and bounds (in the
entry's unit), the tag ``T`` and a note naming the targets it served; its original source stays in
``source``.  The input file is never modified: callers write the returned text to a new file.
"""

from __future__ import annotations

import copy
import re
from typing import Any

from ..errors import ModelError
from ..units import split_quantity, unit_scale
from .paths import locate, ratios
from .update import CalibrationResult

_HEADER = re.compile(r"^\s*(\[\[?)\s*([A-Za-z0-9_.\-]+)\s*\]\]?\s*(#.*)?$")
_KEY = re.compile(r"^(\s*)([A-Za-z0-9_\-]+)\s*=")


def toml_value(value: Any) -> str:
    """Serialize a TOML value on one line (numbers, strings, booleans, lists, inline tables)."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, int | float):
        return repr(value) if isinstance(value, int) else f"{value:.12g}"
    if isinstance(value, str):
        return '"' + value.replace("\\", "\\\\").replace('"', '\\"') + '"'
    if isinstance(value, list):
        return "[" + ", ".join(toml_value(v) for v in value) + "]"
    if isinstance(value, dict):
        return "{ " + ", ".join(f"{k} = {toml_value(v)}" for k, v in value.items()) + " }"
    raise ModelError("model file", value, "a TOML-serializable value")


def _line_index(lines: list[str], table_path: str, key: str) -> int:
    """Index of the line ``key = ...`` inside the table at ``table_path`` (``a.b[2]`` for arrays)."""
    counters: dict[str, int] = {}
    current = ""
    for i, line in enumerate(lines):
        header = _HEADER.match(line)
        if header:
            name = header.group(2)
            if header.group(1) == "[[":
                counters[name] = counters.get(name, -1) + 1
                current = f"{name}[{counters[name]}]"
            else:
                current = name
            # nested tables of array entries, e.g. [rotor.copper_bars] after [[rotor.rings]]
            continue
        m = _KEY.match(line)
        if m and m.group(2) == key and current == table_path:
            return i
    raise ModelError(
        "model file", f"{table_path}.{key}", "an entry written on one line that can be rewritten"
    )


def _scaled(values: Any, factor: float) -> Any:
    if isinstance(values, list):
        return [_scaled(v, factor) for v in values]
    return float(f"{values / factor:.12g}") if isinstance(values, int | float) else values


def updated_model_text(original_text: str, original_data: dict, result: CalibrationResult) -> str:
    """The original model file's text with every calibrated entry rewritten from ``result.data``."""
    lines = original_text.splitlines()
    targets = _target_list([m.label.split(":")[0] for m in result.modes if m.target_hz > 0])
    touched: dict[tuple[str, str], list] = {}
    for fit in result.parameters:
        for loc, ratio in zip(locate(result.data, fit.path), ratios(original_data, fit.path), strict=True):
            touched.setdefault((loc.table_path, loc.key), []).append((fit, loc, ratio))
    for (table_path, key), fits in touched.items():
        entry = fits[0][1].table[key]
        before = locate(original_data, f"{table_path}.{key}" if table_path else key)[0].table[key]
        new = dict(entry) if isinstance(entry, dict) else {"value": entry}
        old_value = before["value"] if isinstance(before, dict) and "value" in before else before
        unit = new.get("unit") or _string_unit(old_value)
        scale = unit_scale(unit or "")
        prior: Any = copy.deepcopy(old_value)
        bounds: Any = _pairs(old_value)
        value = copy.deepcopy(new["value"])
        for fit, loc, ratio in fits:
            limits = [ratio * fit.lower / scale, ratio * fit.upper / scale]
            if loc.indices:
                _set(prior, loc.indices, ratio * fit.prior / scale)
                _set(bounds, loc.indices, limits)
                _set(value, loc.indices, _rounded(_get(value, loc.indices)))  # only calibrated entries
            else:
                prior, bounds, value = ratio * fit.prior / scale, limits, _rounded(value)
        with_unit = isinstance(old_value, str)
        new["value"] = value
        new["prior"] = _as_written(_clean(prior), unit if with_unit else None)
        new["bounds"] = _as_written(_clean(bounds), unit if with_unit else None)
        new["tag"] = "T"
        new.setdefault("source", "")
        new["note"] = f"calibrated by locodrive to '{result.target.name}': {targets}"
        i = _line_index(lines, table_path, key)
        indent = _KEY.match(lines[i]).group(1)  # type: ignore[union-attr]
        lines[i] = f"{indent}{key} = {toml_value(new)}"
    return "\n".join(lines) + "\n"


#: Significant digits of calibrated values written to the model file.
DIGITS = 4


def _rounded(value: Any) -> Any:
    if isinstance(value, list):
        return [_rounded(v) for v in value]
    if isinstance(value, float):
        return float(f"{value:.{DIGITS}g}")
    if isinstance(value, str):  # "85.0000001 deg"
        number, unit = split_quantity(value)
        return f"{number:.{DIGITS}g} {unit}".strip()
    return value


def _string_unit(value: Any) -> str | None:
    """The unit of a value written as a string with unit (``"80 deg"`` -> ``"deg"``)."""
    if isinstance(value, str):
        return split_quantity(value)[1] or None
    return None


def _as_written(value: Any, unit: str | None) -> Any:
    """Numbers in the entry's unit, as strings with that unit where the file writes the value so."""
    if unit is None:
        return value
    if isinstance(value, list):
        return [_as_written(v, unit) for v in value]
    return f"{value:.12g} {unit}"


def _get(container: Any, indices: tuple[int, ...]) -> Any:
    for i in indices:
        container = container[i]
    return container


def _target_list(labels: list[str]) -> str:
    """``["Tab. 3 mode 2", "Tab. 3 mode 3"]`` -> ``"Tab. 3 modes 2, 3"`` (plain join otherwise)."""
    parts = [re.match(r"^(.*?)\s*(\d+)$", label) for label in labels]
    if parts and all(parts) and len({p.group(1) for p in parts if p}) == 1:
        head = parts[0].group(1)  # type: ignore[union-attr]
        return f"{head}s " + ", ".join(p.group(2) for p in parts if p)
    return ", ".join(labels)


def _pairs(value: Any) -> Any:
    if isinstance(value, list):
        return [_pairs(v) for v in value]
    return [value, value]


def _set(container: Any, indices: tuple[int, ...], value: Any) -> None:
    for i in indices[:-1]:
        container = container[i]
    if isinstance(container, list) and indices:
        container[indices[-1]] = value


def _clean(value: Any) -> Any:
    if isinstance(value, list):
        return [_clean(v) for v in value]
    if isinstance(value, float):
        return float(f"{value:.12g}")
    return value


def document_text(data: dict) -> str:
    """A whole parsed model document as TOML text (no comments), e.g. for the source text of a variant.

    Tables become ``[a.b]`` sections, lists of tables ``[[a.b]]`` entries, everything else one-line
    values (annotated values as inline tables).
    """
    lines: list[str] = []

    def is_table(v: Any) -> bool:
        return isinstance(v, dict) and "value" not in v

    def is_table_list(v: Any) -> bool:
        return isinstance(v, list) and bool(v) and all(is_table(x) for x in v)

    def emit(table: dict, path: str) -> None:
        for key, value in table.items():
            if not is_table(value) and not is_table_list(value):
                lines.append(f"{key} = {toml_value(value)}")
        for key, value in table.items():
            sub = f"{path}.{key}" if path else key
            if is_table(value):
                lines.extend(["", f"[{sub}]"])
                emit(value, sub)
            elif is_table_list(value):
                for entry in value:
                    lines.extend(["", f"[[{sub}]]"])
                    emit(entry, sub)

    emit(data, "")
    return "\n".join(lines).lstrip("\n") + "\n"
