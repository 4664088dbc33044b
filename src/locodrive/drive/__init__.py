"""The individual wheelset drive of the paper: data (:mod:`.model`), coordinates and components
(:mod:`.build`), operating point (:mod:`.operating`) and equations of motion (:mod:`.system`)."""

from .model import DriveModel, OperatingPoint
from .operating import OperatingState, operating_state
from .system import DriveStructure, DriveSystem, drive_structure, drive_system

__all__ = [
    "DriveModel",
    "DriveStructure",
    "DriveSystem",
    "OperatingPoint",
    "OperatingState",
    "drive_structure",
    "drive_system",
    "operating_state",
]
