"""The data of an individual wheelset drive: frozen dataclasses, SI units, no behaviour.

A :class:`DriveModel` describes a drive of the paper's kind: a flexible motor rotor (shaft elements,
rigid discs, short-circuit rings on copper bars) on two bearings inside a stator-with-gearbox rigid body
on silent blocks, a helical mesh to a gear wheel, a disc clutch, a hollow shaft, a gear clutch and a
torsional wheelset, with the motor characteristic, the excitation harmonics, the creep law and a default
operating point.  Node numbers are 1-based as in the paper (Tab. 1); every vector given in a frame says
which.

Frames (paper sec. 3): the *rotor frame* has x along the rotor axis from node 1 towards the pinion; the
*stator frame* is the stator's, with origin at its centre of gravity (point 20);
``stator_to_rotor`` (the paper's ``T_S,RM = diag(-1, 1, -1)``) rotates stator-frame vectors into the rotor
frame.  Torsion angles of the gear, hollow shaft and wheelset are positive about the stator's x axis.

Loaded from model files by :mod:`locodrive.modelfile`; turned into matrices by :mod:`locodrive.drive.build`.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field

import numpy as np

from ..couplings.gear_mesh import GearGeometry
from ..creep.law import CreepLaw


def _frozen_array(value: object) -> np.ndarray:
    arr = np.array(value, dtype=float)
    arr.flags.writeable = False
    return arr


@dataclass(frozen=True, slots=True, kw_only=True)
class Material:
    """An isotropic elastic material: E [Pa], G [Pa], rho [kg/m^3]."""

    name: str
    youngs_modulus: float
    shear_modulus: float
    density: float


@dataclass(frozen=True, slots=True, kw_only=True)
class ShaftSegment:
    """A shaft element between consecutive rotor nodes: diameters [m] and material."""

    outer_diameter: float
    inner_diameter: float
    material: Material


@dataclass(frozen=True, slots=True, kw_only=True)
class Disc:
    """A rigid disc at a shaft node (1-based): mass [kg], polar and diametral inertia [kg m^2]."""

    name: str
    node: int
    mass: float
    polar_inertia: float
    diametral_inertia: float


@dataclass(frozen=True, slots=True, kw_only=True)
class Ring:
    """A short-circuit ring: an extra rotor node, a rigid body tied to a packet node by the copper bars.

    ``axial_offset`` [m] is the ring's position along the rotor axis relative to ``attached_node``;
    ``free_length`` [m] is the bars' free length between the packet's end face and the ring (the rest of
    the offset lies inside the packet, rigid with the attached node).
    """

    name: str
    attached_node: int
    axial_offset: float
    free_length: float
    mass: float
    polar_inertia: float
    diametral_inertia: float


@dataclass(frozen=True, slots=True, kw_only=True)
class CopperBars:
    """The squirrel cage's bars between packet and rings: number, diameter [m], pitch radius [m]."""

    count: int
    diameter: float
    pitch_radius: float
    material: Material


@dataclass(frozen=True, slots=True, kw_only=True)
class Rotor:
    """The motor rotor: shaft nodes, elements, discs, rings and where it sits in the stator.

    Attributes
    ----------
    node_x : tuple of float
        Axial positions of the shaft nodes in the rotor frame [m], increasing.
    segments : tuple of ShaftSegment
        One per element (len(node_x) - 1).
    discs : tuple of Disc
        Packet of sheets, pinion ...
    rings : tuple of Ring
        Short-circuit rings (extra nodes after the shaft nodes).
    bars : CopperBars or None
        The copper bars tying the rings to the packet.
    position : ndarray (3,)
        Position of the rotor-frame origin (x = 0 on the axis) in the stator frame [m].
    packet_nodes : tuple of int
        Shaft nodes carrying the packet of sheets (the air-gap torque acts on them).
    pinion_node : int
        Shaft node of the pinion.
    """

    node_x: tuple[float, ...]
    segments: tuple[ShaftSegment, ...]
    discs: tuple[Disc, ...]
    rings: tuple[Ring, ...]
    bars: CopperBars | None
    position: np.ndarray
    packet_nodes: tuple[int, ...]
    pinion_node: int

    def __post_init__(self) -> None:
        object.__setattr__(self, "position", _frozen_array(self.position))

    @property
    def shaft_nodes(self) -> int:
        """Number of shaft nodes."""
        return len(self.node_x)

    @property
    def nodes(self) -> int:
        """Number of rotor nodes, rings included."""
        return len(self.node_x) + len(self.rings)


@dataclass(frozen=True, slots=True, kw_only=True)
class Bearing:
    """A rotor bearing at a shaft node: ``(k_xi, k_eta, k_zeta)`` [N/m], angle alpha [rad], damping."""

    name: str
    node: int
    stiffness: tuple[float, float, float]
    angle: float = 0.0
    damping: tuple[float, float, float] = (0.0, 0.0, 0.0)


@dataclass(frozen=True, slots=True, kw_only=True)
class SilentBlock:
    """An elastic support of the stator on the bogie frame.

    ``position`` [m] in the stator frame relative to the centre of gravity; ``stiffness`` and ``damping``
    along the stator axes [N/m, N s/m].
    """

    name: str
    position: np.ndarray
    stiffness: tuple[float, float, float]
    damping: tuple[float, float, float] = (0.0, 0.0, 0.0)

    def __post_init__(self) -> None:
        object.__setattr__(self, "position", _frozen_array(self.position))


@dataclass(frozen=True, slots=True, kw_only=True)
class Stator:
    """Stator with gearbox: a rigid body, mass [kg] and inertia tensor about point 20 [kg m^2]."""

    mass: float
    inertia: np.ndarray
    silent_blocks: tuple[SilentBlock, ...]

    def __post_init__(self) -> None:
        object.__setattr__(self, "inertia", _frozen_array(self.inertia))


@dataclass(frozen=True, slots=True, kw_only=True)
class TorsionalChain:
    """A purely torsional chain: inertias [kg m^2] and springs between consecutive coordinates."""

    inertias: tuple[float, ...]
    stiffnesses: tuple[float, ...]
    dampings: tuple[float, ...]


@dataclass(frozen=True, slots=True, kw_only=True)
class Clutch:
    """A torsional coupling: stiffness [N m/rad] and damping [N m s/rad].

    ``gear_angle`` (disc clutch only): ``"absolute"`` twists the gear's absolute angle (its rotation
    relative to the gearbox plus the gearbox's) against the hollow shaft; ``"paper"`` uses phi_19 alone.
    """

    stiffness: float
    damping: float = 0.0
    gear_angle: str = "absolute"


@dataclass(frozen=True, slots=True, kw_only=True)
class Motor:
    """The traction motor's torque characteristic.

    ``characteristic_slope`` b_E [N m s/rad] is ``-dM/d omega`` of the air-gap torque (> 0: torque falls
    as the rotor speeds up, damping).  ``form`` is ``"relative"`` (torque depends on rotor speed relative
    to the stator, coupled terms; NOTES erratum 8) or ``"paper"`` (eq. 24's diagonal form).
    """

    characteristic_slope: float
    form: str = "relative"


@dataclass(frozen=True, slots=True, kw_only=True)
class Excitation:
    """Torque pulsation harmonics (Tab. 2): frequencies [Hz], amplitudes relative to the nominal torque.

    ``nominal_torque`` is ``"motor"`` (2 mu N0 r / i, the motor torque carrying both wheels' adhesion),
    ``"paper"`` (mu N0 r, eq. 22) or a number [N m].
    """

    frequencies_hz: tuple[float, ...]
    relative_amplitudes: tuple[float, ...]
    nominal_torque: str | float = "motor"


@dataclass(frozen=True, slots=True, kw_only=True)
class OperatingPoint:
    """Creepage s0 [-], vehicle speed v [m/s] and vertical wheel load N0 [N]."""

    creepage: float
    speed: float
    wheel_load: float


@dataclass(frozen=True, slots=True, kw_only=True)
class Provenance:
    """Where a value came from: its source (or the reasoning behind an estimate) and a tag.

    Calibrated values also carry their prior, bounds and a note on the targets they served, as written
    in the model file (in the entry's unit).
    """

    source: str
    tag: str = ""
    prior: object = None
    bounds: object = None
    note: str = ""


@dataclass(frozen=True, slots=True, kw_only=True)
class DriveModel:
    """A complete individual wheelset drive.  See the module docstring for frames and numbering."""

    name: str
    stator_to_rotor: np.ndarray
    rotor_axes: tuple[str, str, str]
    stator_axes: tuple[str, str, str]
    rotor: Rotor
    bearings: tuple[Bearing, ...]
    gear_inertia: float
    mesh: GearGeometry
    stator: Stator
    disc_clutch: Clutch
    hollow_shaft: TorsionalChain
    gear_clutch: Clutch
    wheelset: TorsionalChain
    wheel_positions: tuple[int, ...]
    wheel_radius: float
    motor: Motor
    excitation: Excitation
    creep_law: CreepLaw
    operating_point: OperatingPoint
    description: str = ""
    provenance: Mapping[str, Provenance] = field(default_factory=dict)
    source_text: str = ""

    def __post_init__(self) -> None:
        object.__setattr__(self, "stator_to_rotor", _frozen_array(self.stator_to_rotor))

    @property
    def gear_ratio(self) -> float:
        """i = r_G / r_P [-]."""
        return self.mesh.ratio
