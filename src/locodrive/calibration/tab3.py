"""The paper's Tab. 3 as a calibration target, and the pairing of its rows with a model's modes.

The shipped target file ``data/tab3_conservative.toml`` translates the paper's mode descriptions into
locodrive's words; :func:`tab3_pairing` pairs its rows with the modes of any drive model by description
and frequency (the same pairing the calibration starts from), so that comparisons with Tab. 3 are made
mode by mode and not by order.  Used by reports, docs/validation.md and the accuracy test of the
built-in model.
"""

from __future__ import annotations

from importlib import resources

import numpy as np

from ..analysis.modal import ModalResult
from .pairing import pair_by_description
from .targets import CalibrationTarget, modes_from_toml, target_from_toml

TAB3_TARGET = "tab3_conservative.toml"


def tab3_target_text() -> str:
    """Text of the shipped Tab. 3 target file."""
    return resources.files("locodrive.calibration").joinpath("data", TAB3_TARGET).read_text(encoding="utf-8")


def tab3_target(model_data: dict) -> CalibrationTarget:
    """The Tab. 3 target, validated against a parsed model document."""
    return target_from_toml(tab3_target_text(), model_data, "tab3")


def tab3_pairing(result: ModalResult) -> tuple[np.ndarray, np.ndarray]:
    """Model mode index (0-based) paired with each Tab. 3 row, and the description scores."""
    modes = modes_from_toml(tab3_target_text(), "tab3")
    return pair_by_description(result.system, result.conservative, modes)
