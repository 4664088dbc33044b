"""Couplings between subsystems (paper section 3), each derived from its deformation energy.

A coupling is built in two steps, both pure functions:

1. :mod:`.kinematics` describes how a material point moves: :class:`Motion` maps the coordinates of a
   shaft node, a rigid body (the stator) or a torsional coordinate to the displacement (or rotation) of a
   point, expressed in one chosen frame.
2. A coupling projects the *relative* motion of the two sides onto its deformation directions and puts
   springs and dashpots on them (:func:`locodrive.component.coupling`), so ``K = D^T k D``.

Modules: :mod:`.bearing` (rotor bearings in the vibrating stator, eqs. 5-9), :mod:`.gear_mesh` (helical
mesh, eqs. 10-16 derived consistently, NOTES errata 2-3), :mod:`.springs` (silent blocks, torsional
clutches and springs, linearized adhesion and motor air-gap dampers).
"""

from .bearing import rotor_bearing
from .gear_mesh import GearGeometry, gear_mesh
from .kinematics import (
    Motion,
    ground,
    node_point,
    node_rotation,
    rigid_body_point,
    rigid_body_rotation,
    torsion_point,
    torsion_rotation,
)
from .springs import point_spring, torsion_damper, torsion_spring

__all__ = [
    "GearGeometry",
    "Motion",
    "gear_mesh",
    "ground",
    "node_point",
    "node_rotation",
    "point_spring",
    "rigid_body_point",
    "rigid_body_rotation",
    "rotor_bearing",
    "torsion_damper",
    "torsion_point",
    "torsion_rotation",
    "torsion_spring",
]
