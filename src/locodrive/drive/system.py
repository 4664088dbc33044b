"""The drive's equations of motion at an operating point (paper eqs. 17 and 23).

:func:`drive_structure` builds, once per model, the coordinates and the operating-point independent
components (M, K = K + K_RM,S + K_P,G + K_DC, G) and checks that the mass matrix is positive definite.
:func:`drive_system` adds the operating-point dependent damping ``B(s0, v)`` (motor characteristic b_E
and adhesion b at both wheels) and the spin speed omega_0, and returns a :class:`DriveSystem`.

Used by the analyses, the exports and the CLI.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.linalg as sla

from ..component import Array, Component
from ..dofs import DofSet
from ..errors import ModelError
from ..system import LinearSystem, linear_system
from .build import (
    MESH,
    DriveLayout,
    adhesion_components,
    drive_coordinates,
    motor_components,
    structural_components,
)
from .model import DriveModel, OperatingPoint
from .operating import OperatingState, operating_state


@dataclass(frozen=True, slots=True)
class DriveStructure:
    """Operating-point independent part of a drive model."""

    model: DriveModel
    dofs: DofSet
    layout: DriveLayout
    components: tuple[Component, ...]


@dataclass(frozen=True, slots=True)
class DriveSystem:
    """A drive linearized at an operating point.

    Attributes
    ----------
    structure : DriveStructure
    state : OperatingState
        Speeds, adhesion values and torques at the operating point.
    system : LinearSystem
        ``M, K, B, G, omega_0`` of eq. (23) with named coordinates and components.
    """

    structure: DriveStructure
    state: OperatingState
    system: LinearSystem

    @property
    def model(self) -> DriveModel:
        """The drive model."""
        return self.structure.model

    @property
    def gear_delta(self) -> Array:
        """Mesh deformation vector delta (n,): ``d_n = delta @ q`` (eq. 15)."""
        return self.system.deformation_vector(MESH)[0]

    @property
    def mesh_stiffness(self) -> float:
        """k_G [N/m]."""
        return self.model.mesh.stiffness

    def conservative(self) -> LinearSystem:
        """The conservative model (17): same M and K, no damping, no gyroscopic term."""
        s = self.system
        return LinearSystem(
            mass=s.mass,
            stiffness=s.stiffness,
            damping=np.zeros_like(s.damping),
            gyroscopic=np.zeros_like(s.gyroscopic),
            spin_speed=0.0,
            dofs=s.dofs,
            components=s.components,
        )


def _check_mass(system: LinearSystem) -> None:
    try:
        sla.cholesky(system.mass, lower=True)
    except sla.LinAlgError:
        diag = np.diag(system.mass)
        empty = [system.dofs[i].name for i in np.flatnonzero(diag <= 0.0)]
        detail = f"coordinates without inertia: {', '.join(empty[:6])}" if empty else "check the inertias"
        raise ModelError("model", "mass matrix", f"a positive definite mass matrix ({detail})") from None


def drive_structure(model: DriveModel) -> DriveStructure:
    """Coordinates and operating-point independent components of a drive model.

    Raises
    ------
    ModelError
        If the mass matrix is not positive definite (a coordinate without inertia).
    """
    dofs, layout = drive_coordinates(model)
    components = tuple(structural_components(model, layout))
    _check_mass(linear_system(components, dofs))
    return DriveStructure(model=model, dofs=dofs, layout=layout, components=components)


def drive_system(model: DriveModel | DriveStructure, point: OperatingPoint | None = None) -> DriveSystem:
    """The drive linearized at an operating point, eq. (23).

    Parameters
    ----------
    model : DriveModel or DriveStructure
        The drive (pass a structure to reuse it across operating points).
    point : OperatingPoint, optional
        Defaults to the model's operating point.

    Returns
    -------
    DriveSystem
    """
    structure = model if isinstance(model, DriveStructure) else drive_structure(model)
    state = operating_state(structure.model, point)
    damping = motor_components(structure.model, structure.layout) + adhesion_components(
        structure.layout, state.adhesion_damping
    )
    system = linear_system(structure.components + tuple(damping), structure.dofs, state.rotor_speed)
    return DriveSystem(structure=structure, state=state, system=system)
