"""Element matrices: pure functions of geometry and material, each stating DOF order, units and source.

- :mod:`.beam`: 3D Timoshenko shaft element, 6 DOF per node (motor rotor).
- :mod:`.rigid`: rigid discs (packet of sheets, pinion, short-circuit rings) and 6-DOF rigid bodies
  (stator with gearbox).
- :mod:`.torsion`: torsional inertias, springs and shafts (gear wheel, hollow shaft, wheelset).
"""

from .beam import BeamSection, beam_matrices, circular_section, cowper_shear_coefficient
from .rigid import disc_matrices, rigid_body_mass
from .torsion import torsional_shaft_matrices, torsional_spring_stiffness

__all__ = [
    "BeamSection",
    "beam_matrices",
    "circular_section",
    "cowper_shear_coefficient",
    "disc_matrices",
    "rigid_body_mass",
    "torsional_shaft_matrices",
    "torsional_spring_stiffness",
]
