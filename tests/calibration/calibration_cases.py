"""Shared helpers of the calibration tests: the built-in document, mode descriptions, target files.

The reference data of these tests is self-consistent: frequencies synthesized by the model itself from a
perturbed copy of its own document, finite differences of re-solved eigenproblems, exact properties.
"""

from __future__ import annotations

import copy
from collections import defaultdict
from functools import cache

import numpy as np

from locodrive.analysis.eigen import conservative_modes
from locodrive.calibration.paths import get_value, with_value
from locodrive.calibration.sensitivity import structure_from_data
from locodrive.modelfile import builtin_text, parse_toml

#: Kinetic-energy share above which a (subsystem, motion) pair enters a synthesized mode description.
DESCRIPTION_SHARE = 0.1


@cache
def _builtin_document() -> dict:
    return parse_toml(builtin_text(), "built-in")


def builtin_document() -> dict:
    """A fresh copy of the parsed built-in model file (tests may not share mutable state)."""
    return copy.deepcopy(_builtin_document())


def perturbed(data: dict, factors: dict[str, float]) -> dict:
    """A copy of ``data`` with each parameter path multiplied by its factor."""
    out = data
    for path, factor in factors.items():
        out = with_value(out, path, get_value(data, path) * factor)
    return out


def modes_of(data: dict):
    """(structure, conservative modes) of a model document."""
    structure = structure_from_data(data)
    return structure, conservative_modes(structure)


def kinetic_shares(system, shape: np.ndarray) -> dict[tuple[str, str], float]:
    """Kinetic-energy share of each (subsystem, motion) pair of one mass-normalized mode shape."""
    kinetic = shape * (system.mass @ shape)
    kinetic = kinetic / kinetic.sum()
    shares: dict[tuple[str, str], float] = defaultdict(float)
    for dof in system.dofs:
        shares[(dof.subsystem, dof.direction)] += float(kinetic[dof.index])
    return dict(shares)


def description(system, shape: np.ndarray) -> tuple[list[str], list[str]]:
    """Subsystems and ``subsystem:motion`` words where a mode's kinetic energy sits (share >= 10 %)."""
    picks = sorted(k for k, v in kinetic_shares(system, shape).items() if v >= DESCRIPTION_SHARE)
    return sorted({s for s, _ in picks}), [f"{s}:{m}" for s, m in picks]


def _toml_list(words: list[str]) -> str:
    return "[" + ", ".join(f'"{w}"' for w in words) + "]"


def mode_block(label: str, frequency_hz: float, subsystems: list[str], motions: list[str]) -> str:
    """One ``[[modes]]`` table of a target file."""
    return (
        f'[[modes]]\nlabel = "{label}"\nfrequency = "{float(frequency_hz)!r} Hz"\n'
        f"subsystems = {_toml_list(subsystems)}\nmotions = {_toml_list(motions)}\n"
    )


def parameter_block(path: str, lower: float, upper: float, prior: float | None = None) -> str:
    """One ``[[parameters]]`` table (SI numbers)."""
    text = f'[[parameters]]\npath = "{path}"\nbounds = [{float(lower)!r}, {float(upper)!r}]\n'
    if prior is not None:
        text += f"prior = {float(prior)!r}\n"
    return text


def target_text(blocks: list[str], regularization: float = 0.0, name: str = "synthetic") -> str:
    """A whole target file from mode and parameter blocks."""
    head = f'[target]\nname = "{name}"\nregularization = {float(regularization)!r}\n\n'
    return head + "\n".join(blocks)


def synthetic_modes(truth: dict, indices: range | list[int]) -> list[str]:
    """Mode blocks with the truth model's frequencies and descriptions (kinetic-energy shares)."""
    system, modes = modes_of(truth)
    blocks = []
    for i in indices:
        subsystems, motions = description(system, modes.shapes[:, i])
        blocks.append(mode_block(f"mode {i + 1}", modes.frequencies_hz[i], subsystems, motions))
    return blocks
