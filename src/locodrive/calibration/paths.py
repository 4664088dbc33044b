"""Model parameters addressed by their TOML path, read and written in the parsed model document.

A path names a value as the model file and its error messages do: ``disc_clutch.stiffness``,
``bearings[0].stiffness[0]``, ``stator.inertia[1][1]``, ``wheelset.stiffnesses[2]``.  ``[*]`` addresses
every entry of an array of tables at once: ``stator.silent_blocks[*].stiffness[1]`` is one parameter, the
radial stiffness of all silent blocks (its value is the first entry's; setting it scales all entries by
one factor, so entries that differ keep their ratios).  Values are read in SI and written back in the
unit the file uses for them, so an updated document stays readable.

Used by calibration and sensitivity studies (and by parameter sweeps that vary model values).
"""

from __future__ import annotations

import copy
import re
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

from ..errors import ModelError
from ..units import any_to_si, split_quantity, unit_scale

_TOKEN = re.compile(r"([A-Za-z_][A-Za-z0-9_]*)|\[(\*|\d+)\]")
_ALL = -1  # token of [*]


@dataclass(frozen=True, slots=True)
class Location:
    """One addressed number: the table holding the entry, the entry's key and the index path into it."""

    table: dict
    key: str
    indices: tuple[int, ...]
    table_path: str


def _tokens(path: str) -> list[str | int]:
    tokens: list[str | int] = []
    pos = 0
    for match in _TOKEN.finditer(path):
        if match.start() != pos and path[pos : match.start()] != ".":
            raise ModelError("parameter path", path, "names and [index] separated by dots")
        name, index = match.groups()
        tokens.append(name if name else (_ALL if index == "*" else int(index)))
        pos = match.end()
    if pos != len(path) or not tokens or not isinstance(tokens[0], str):
        raise ModelError("parameter path", path, "a path such as 'stator.silent_blocks[*].stiffness[1]'")
    return tokens


def locate(data: dict, path: str) -> list[Location]:
    """All numbers addressed by ``path`` in the parsed document ``data``."""
    tokens = _tokens(path)
    # Split into (tables..., key, trailing indices into the key's value).
    last_name = max(i for i, t in enumerate(tokens) if isinstance(t, str))
    head, key, tail = tokens[:last_name], str(tokens[last_name]), tokens[last_name + 1 :]
    tables: list[tuple[Any, str]] = [(data, "")]
    for token in head:
        nxt = []
        for node, where in tables:
            if isinstance(token, str):
                if not isinstance(node, dict) or token not in node:
                    raise ModelError(
                        "parameter path", path, f"an existing table (no {token!r} in {where or 'the model'})"
                    )
                nxt.append((node[token], f"{where}.{token}" if where else token))
            else:
                if not isinstance(node, list):
                    raise ModelError("parameter path", path, f"an array of tables at {where}")
                picks = range(len(node)) if token == _ALL else [token]
                for i in picks:
                    if i >= len(node):
                        raise ModelError("parameter path", path, f"an index below {len(node)} at {where}")
                    nxt.append((node[i], f"{where}[{i}]"))
        tables = nxt
    if any(t == _ALL for t in tail):
        raise ModelError("parameter path", path, "[*] only on arrays of tables")
    out = []
    for node, where in tables:
        if not isinstance(node, dict) or key not in node:
            raise ModelError(
                "parameter path", path, f"an existing value ({key!r} missing in {where or 'model'})"
            )
        out.append(Location(table=node, key=key, indices=tuple(int(t) for t in tail), table_path=where))
    return out


def _container(loc: Location) -> tuple[Any, str | None]:
    entry = loc.table[loc.key]
    if isinstance(entry, dict) and "value" in entry:
        return entry["value"], entry.get("unit")
    return entry, None


def _element(value: Any, indices: tuple[int, ...], path: str) -> Any:
    for i in indices:
        if not isinstance(value, list) or i >= len(value):
            raise ModelError("parameter path", path, "an index inside the value's list")
        value = value[i]
    return value


def _to_si(raw: Any, unit: str | None, path: str) -> float:
    try:
        return any_to_si(raw, unit)
    except (ValueError, KeyError):
        raise ModelError("parameter path", path, f"a numeric value (found {raw!r})") from None


def get_value(data: dict, path: str) -> float:
    """The SI value of the first number addressed by ``path``."""
    loc = locate(data, path)[0]
    value, unit = _container(loc)
    return _to_si(_element(value, loc.indices, path), unit, path)


def _from_si(raw: Any, unit: str | None, si: float) -> Any:
    if isinstance(raw, str):
        _, text_unit = split_quantity(raw)
        return f"{si / unit_scale(text_unit):.12g} {text_unit}".strip()
    return float(f"{si / unit_scale(unit or ''):.12g}")


def with_value(data: dict, path: str, si: float) -> dict:
    """A copy of ``data`` with the number(s) addressed by ``path`` set so that the first equals ``si``.

    A ``[*]`` path addressing several entries scales them all by the same factor ``si / first``: entries
    of equal value all become ``si``, entries that differ keep their ratios (one parameter, one factor).
    """
    return with_values(data, {path: si})


def with_values(data: dict, values: Mapping[str, float]) -> dict:
    """A copy of ``data`` with each path of ``values`` set as :func:`with_value` sets one.

    Only the tables and arrays on the paths to the changed values are copied (and each changed entry
    deeply); everything else is shared with ``data``, which is never modified.
    """
    out = dict(data)
    for path in values:
        _copy_along(out, path)
    for path, si in values.items():
        _set_value(out, get_value(data, path), path, si)
    return out


def _copy_along(out: dict, path: str) -> None:
    """Replace, in ``out``, the containers on ``path`` by copies (the addressed entry deeply)."""
    tokens = _tokens(path)
    last_name = max(i for i, t in enumerate(tokens) if isinstance(t, str))
    nodes: list[Any] = [out]
    for token in tokens[:last_name]:
        nxt = []
        for node in nodes:
            if isinstance(token, str):
                if not isinstance(node, dict) or token not in node:
                    return  # locate() reports the error
                child = node[token]
                node[token] = dict(child) if isinstance(child, dict) else list(child)
                nxt.append(node[token])
            else:
                if not isinstance(node, list):
                    return
                picks = range(len(node)) if token == _ALL else [token] if token < len(node) else []
                for i in picks:
                    node[i] = dict(node[i]) if isinstance(node[i], dict) else node[i]
                    nxt.append(node[i])
        nodes = nxt
    key = str(tokens[last_name])
    for node in nodes:
        if isinstance(node, dict) and key in node:
            node[key] = copy.deepcopy(node[key])


def _set_value(out: dict, first: float, path: str, si: float) -> None:
    locations = locate(out, path)
    for loc in locations:
        entry = loc.table[loc.key]
        annotated = isinstance(entry, dict) and "value" in entry
        value, unit = _container(loc)
        raw = _element(value, loc.indices, path)
        target = si if len(locations) == 1 or first == 0.0 else _to_si(raw, unit, path) * si / first
        if not loc.indices:
            new = _from_si(value, unit, target)
            if annotated:
                entry["value"] = new
            else:
                loc.table[loc.key] = new
            continue
        parent = _element(value, loc.indices[:-1], path)
        parent[loc.indices[-1]] = _from_si(parent[loc.indices[-1]], unit, target)


def ratios(data: dict, path: str) -> list[float]:
    """Value of every entry addressed by ``path`` relative to the first (1.0 for a single entry)."""
    first = get_value(data, path)
    out = []
    for loc in locate(data, path):
        value, unit = _container(loc)
        out.append(_to_si(_element(value, loc.indices, path), unit, path) / first if first else 1.0)
    return out
