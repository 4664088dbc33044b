"""Model updating and sensitivity studies (issue 4).

- :mod:`.paths`: model values addressed by TOML path, read and written in the parsed document.
- :mod:`.targets`: target files (modes with descriptions, uncertain parameters with priors and bounds).
- :mod:`.sensitivity`: analytic eigenvalue sensitivities (conservative and damped).
- :mod:`.pairing`: pairing targets with modes by description, then by shape (MAC).
- :mod:`.update`: the regularized, bounded least-squares fit and its report.
- :mod:`.writer`: the updated model file, with prior, bounds and targets recorded per value.
- :mod:`.study`: the sensitivity table of a model.
"""

from .study import SensitivityTable, model_parameters, sensitivity_table
from .targets import CalibrationTarget, TargetMode, UncertainParameter, load_target, target_from_toml
from .update import CalibrationResult, ModeFit, ParameterFit, calibrate
from .writer import updated_model_text

__all__ = [
    "CalibrationResult",
    "CalibrationTarget",
    "ModeFit",
    "ParameterFit",
    "SensitivityTable",
    "TargetMode",
    "UncertainParameter",
    "calibrate",
    "load_target",
    "model_parameters",
    "sensitivity_table",
    "target_from_toml",
    "updated_model_text",
]
