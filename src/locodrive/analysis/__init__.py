"""Analyses: functions that take a system and return frozen result objects.

- :mod:`.eigen`: eigen-solutions of models (17) and (23).
- :mod:`.energy`: energy shares and the automatic mode characteristic.
- :mod:`.modal`: the paired modal table of Tab. 3.
"""

from .eigen import ConservativeModes, DampedModes, conservative_modes, damped_modes, mass_mac
from .energy import EnergyShares, characteristic_text, energy_shares
from .modal import ModalResult, Mode, modal_analysis

__all__ = [
    "ConservativeModes",
    "DampedModes",
    "EnergyShares",
    "ModalResult",
    "Mode",
    "characteristic_text",
    "conservative_modes",
    "damped_modes",
    "energy_shares",
    "mass_mac",
    "modal_analysis",
]
