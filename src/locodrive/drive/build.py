"""From a :class:`~locodrive.drive.model.DriveModel` to named coordinates and components.

The coordinates follow the paper's Tab. 1: rotor nodes (shaft nodes, then the short-circuit rings), the
gear's torsion, the stator's six coordinates, the hollow shaft, the wheelset.  For the 109E that is
18 x 6 + 1 + 6 + 5 + 7 = 127.  Each subsystem and coupling of paper sections 2-3 becomes a
:class:`~locodrive.component.Component` built by the pure functions of :mod:`locodrive.elements` and
:mod:`locodrive.couplings`; nothing here computes a matrix entry itself.

Used by :mod:`locodrive.drive.system`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..component import Component
from ..couplings import (
    Motion,
    gear_mesh,
    ground,
    node_rotation,
    point_spring,
    rigid_body_point,
    rigid_body_rotation,
    rotor_bearing,
    torsion_damper,
    torsion_spring,
)
from ..couplings.kinematics import cross_matrix
from ..dofs import Dof, DofSet, node_dofs, torsion_dofs
from ..elements import BeamSection, beam_matrices, circular_section, disc_matrices, rigid_body_mass
from ..errors import ModelError
from .model import DriveModel, Ring

_ROTATION_NAMES = {"lateral": "pitch", "longitudinal": "roll", "vertical": "yaw"}
_AXIAL = np.array([[1.0, 0.0, 0.0]])

#: Component name of the gear mesh (its deformation row is the paper's delta).
MESH = "gear mesh"


@dataclass(frozen=True, slots=True)
class DriveLayout:
    """Global 0-based coordinate indices of the drive's parts."""

    rotor_nodes: tuple[tuple[int, ...], ...]
    gear: int
    stator: tuple[int, ...]
    hollow_shaft: tuple[int, ...]
    wheelset: tuple[int, ...]
    wheels: tuple[int, ...]

    def node(self, number: int) -> tuple[int, ...]:
        """The six coordinates of rotor node ``number`` (1-based)."""
        return self.rotor_nodes[number - 1]


def _directions(axes: tuple[str, str, str], shaft: bool) -> tuple[str, ...]:
    translations = ["axial" if shaft else axes[0], axes[1], axes[2]]
    rotations = ["torsion" if shaft else _ROTATION_NAMES[axes[0]]] + [_ROTATION_NAMES[a] for a in axes[1:]]
    return tuple(translations + rotations)


def _vehicle_directions(axes: tuple[str, str, str]) -> tuple[str, ...]:
    return tuple(list(axes) + [_ROTATION_NAMES[a] for a in axes])


def drive_coordinates(model: DriveModel) -> tuple[DofSet, DriveLayout]:
    """Named coordinates in Tab. 1 order and the layout of the parts.

    Parameters
    ----------
    model : DriveModel
        The drive.

    Returns
    -------
    dofs : DofSet
    layout : DriveLayout
    """
    dofs: list[Dof] = []
    rotor_dirs = _directions(model.rotor_axes, shaft=True)
    rotor_vehicle = _vehicle_directions(model.rotor_axes)
    for k in range(1, model.rotor.nodes + 1):
        dofs += node_dofs(len(dofs), "rotor", f"n{k}", k, rotor_dirs, rotor_vehicle)
    axle = _ROTATION_NAMES[model.stator_axes[0]]
    gear_number = model.rotor.nodes + 1
    dofs += torsion_dofs(len(dofs), "gear", [gear_number], axle)
    stator_number = gear_number + 1
    stator_dirs = _directions(model.stator_axes, shaft=False)
    dofs += node_dofs(len(dofs), "stator", "", stator_number, stator_dirs)
    n_hollow, n_wheelset = len(model.hollow_shaft.inertias), len(model.wheelset.inertias)
    first = stator_number + 1
    dofs += torsion_dofs(len(dofs), "hollow_shaft", range(first, first + n_hollow), axle)
    last = first + n_hollow + n_wheelset
    dofs += torsion_dofs(len(dofs), "wheelset", range(first + n_hollow, last), axle)
    rotor_size = 6 * model.rotor.nodes
    hollow = tuple(range(rotor_size + 7, rotor_size + 7 + n_hollow))
    wheelset = tuple(range(hollow[-1] + 1, hollow[-1] + 1 + n_wheelset))
    layout = DriveLayout(
        rotor_nodes=tuple(tuple(range(6 * k, 6 * k + 6)) for k in range(model.rotor.nodes)),
        gear=rotor_size,
        stator=tuple(range(rotor_size + 1, rotor_size + 7)),
        hollow_shaft=hollow,
        wheelset=wheelset,
        wheels=tuple(wheelset[p - 1] for p in model.wheel_positions),
    )
    return DofSet(tuple(dofs)), layout


def _cage_section(model: DriveModel, ring: Ring) -> BeamSection:
    """Equivalent beam of the copper-bar cage between packet and ring (massless; mass is in the ring).

    n bars of diameter d at pitch radius R, free length l, clamped in packet and ring:
    EA = n E A_b; EI = E n (I_b + A_b R^2 / 2); torsion k = n (12 E I_b R^2 / l^3 + G J_b / l);
    shear such that translation without end rotation has stiffness n 12 E I_b / l^3 (the bars bend).
    """
    bars = model.rotor.bars
    if bars is None:
        raise ModelError(
            "rotor.copper_bars", None, "the copper bars that tie the short-circuit rings to the packet"
        )
    n, e, g = bars.count, bars.material.youngs_modulus, bars.material.shear_modulus
    area, inertia = math.pi * bars.diameter**2 / 4.0, math.pi * bars.diameter**4 / 64.0
    length, radius = ring.free_length, bars.pitch_radius
    bending = e * n * (inertia + area * radius**2 / 2.0)
    torsion = n * (12.0 * e * inertia * radius**2 / length**3 + g * 2.0 * inertia / length) * length
    phi = bending / (n * e * inertia) - 1.0
    shear = 12.0 * bending / (phi * length**2) if phi > 0 else math.inf
    return BeamSection(
        axial_rigidity=n * e * area,
        bending_rigidity=bending,
        torsional_rigidity=torsion,
        shear_rigidity=shear,
        mass_per_length=0.0,
        rotary_inertia_per_length=0.0,
        polar_inertia_per_length=0.0,
    )


def _cage(model: DriveModel, layout: DriveLayout, ring: Ring, ring_node: int) -> Component:
    """Copper bars between the packet's end face and a ring: a massless equivalent beam.

    The bars' root sits rigidly on the attached node at ``lever = offset - sign(offset) free_length``
    along the axis; its six motions are ``[[E, -[lever]x], [0, E]]`` times the node's (a rigid offset).
    """
    _, k, _ = beam_matrices(ring.free_length, _cage_section(model, ring))
    lever = ring.axial_offset - math.copysign(ring.free_length, ring.axial_offset)
    offset = np.eye(6)
    offset[:3, 3:] = -cross_matrix(np.array([lever, 0.0, 0.0]))
    # Element order along +x: ring first if it lies towards node 1.
    ring_first = ring.axial_offset < 0
    t = np.zeros((12, 12))
    root, tip = (slice(6, 12), slice(0, 6)) if ring_first else (slice(0, 6), slice(6, 12))
    t[root, 0:6] = offset
    t[tip, 6:12] = np.eye(6)
    dofs = layout.node(ring.attached_node) + layout.node(ring_node)
    return Component(f"copper bars {ring.name}", "copper bars", dofs, stiffness=t.T @ k @ t)


def rotor_components(model: DriveModel, layout: DriveLayout) -> list[Component]:
    """Shaft elements, discs, rings and copper bars: ``M_RM, K_RM, G_RM`` (paper sec. 2.1)."""
    rotor, out = model.rotor, rotor_elements(model, layout)
    bodies = list(rotor.discs) + [
        (ring, rotor.shaft_nodes + i) for i, ring in enumerate(rotor.rings, start=1)
    ]
    for body in bodies:
        disc, node = (body, body.node) if not isinstance(body, tuple) else body
        m, g = disc_matrices(disc.mass, disc.polar_inertia, disc.diametral_inertia)
        out.append(Component(disc.name, "rotor bodies", layout.node(node), mass=m, gyroscopic=g))
    for i, ring in enumerate(rotor.rings, start=1):
        out.append(_cage(model, layout, ring, rotor.shaft_nodes + i))
    return out


def rotor_elements(model: DriveModel, layout: DriveLayout) -> list[Component]:
    """The rotor's Timoshenko shaft elements alone (part of :func:`rotor_components`)."""
    rotor, out = model.rotor, []
    for e, seg in enumerate(rotor.segments, start=1):
        section = circular_section(
            outer_diameter=seg.outer_diameter,
            inner_diameter=seg.inner_diameter,
            youngs_modulus=seg.material.youngs_modulus,
            shear_modulus=seg.material.shear_modulus,
            density=seg.material.density,
        )
        m, k, g = beam_matrices(rotor.node_x[e] - rotor.node_x[e - 1], section)
        dofs = layout.node(e) + layout.node(e + 1)
        out.append(Component(f"rotor element {e}", "rotor shaft", dofs, mass=m, stiffness=k, gyroscopic=g))
    return out


def node_position(model: DriveModel, node: int, lever: np.ndarray | None = None) -> np.ndarray:
    """Position in the stator frame [m] of rotor shaft node ``node`` (plus a lever in the rotor frame)."""
    local = np.array([model.rotor.node_x[node - 1], 0.0, 0.0])
    if lever is not None:
        local = local + lever
    return model.rotor.position + model.stator_to_rotor.T @ local


def _block_labels(axes: np.ndarray) -> tuple[str, str, str]:
    """Deformation labels of a silent block: the stator axes' names when aligned with them."""
    return ("x", "y", "z") if np.array_equal(axes, np.eye(3)) else ("axis 1", "axis 2", "axis 3")


def stator_components(model: DriveModel, layout: DriveLayout) -> list[Component]:
    """Stator body ``M_S`` (eq. 2) and its silent blocks ``K_S,BF`` on the bogie frame at rest.

    Each block's springs act along its principal axes (the rows of ``block.axes``, stator frame), so the
    block contributes ``D^T A^T diag(k) A D`` with ``D`` the relative motion of its attachment point.
    """
    st = model.stator
    out = [Component("stator", "stator body", layout.stator, mass=rigid_body_mass(st.mass, st.inertia))]
    for block in st.silent_blocks:
        relative = rigid_body_point(layout.stator, block.position) - ground()
        damping = block.damping if any(block.damping) else None
        out.append(
            point_spring(
                f"silent block {block.name}",
                "silent blocks",
                relative,
                block.axes,
                block.stiffness,
                damping,
                _block_labels(block.axes),
            )
        )
    return out


def bearing_components(model: DriveModel, layout: DriveLayout) -> list[Component]:
    """Rotor bearings in the vibrating stator, ``K_RM,S`` (eqs. 5-9)."""
    out = []
    for b in model.bearings:
        housing = rigid_body_point(layout.stator, node_position(model, b.node), model.stator_to_rotor)
        damping = b.damping if any(b.damping) else None
        out.append(
            rotor_bearing(f"bearing {b.name}", layout.node(b.node), b.stiffness, b.angle, housing, damping)
        )
    return out


def gear_absolute_angle(layout: DriveLayout) -> Motion:
    """The gear's absolute rotation about its axis: ``phi_19 + e_x . phi_20`` (stator axes, eq. 14).

    phi_19 is the gear's rotation relative to the gearbox; the gear axis is the stator's x axis.
    """
    return Motion((layout.gear,), np.ones((1, 1))) + rigid_body_rotation(layout.stator).projected(_AXIAL)


def gear_wheel(model: DriveModel, layout: DriveLayout) -> Component:
    """Kinetic energy of the gear's rotation about its axis, ``I_G (phi_19' + phi_20')^2 / 2``.

    DOF order ``(phi_19, u_20, v_20, w_20, phi_20, theta_20, psi_20)`` [rad, m, rad]; mass in kg m^2.  When
    the stator's inertia tensor already holds I_G about the gear axis (``gear_inertia_in_stator``), its
    ``I_G phi_20'^2 / 2`` is taken off again, leaving ``I_G (phi_19'^2 + 2 phi_19' phi_20') / 2``.
    """
    absolute = gear_absolute_angle(layout)
    mass = model.gear_inertia * absolute.matrix.T @ absolute.matrix
    if model.gear_inertia_in_stator:
        carried = rigid_body_rotation(layout.stator).projected(_AXIAL)
        rows = [absolute.dofs.index(d) for d in carried.dofs]
        mass[np.ix_(rows, rows)] -= model.gear_inertia * carried.matrix.T @ carried.matrix
    return Component("gear wheel", "gear", absolute.dofs, mass=mass)


def mesh_component(model: DriveModel, layout: DriveLayout, flank: int) -> Component:
    """The helical mesh ``K_P,G`` (eqs. 10-16, errata 2-3) with the loaded flank's radial sign ``flank``."""
    geometry, pinion = model.mesh, model.rotor.pinion_node
    pitch_point = node_position(model, pinion, geometry.pinion_radius * geometry.centre_line)
    carrier = rigid_body_point(layout.stator, pitch_point, model.stator_to_rotor)
    gear_axis = model.stator_to_rotor[:, 0]
    pinion_inertia = sum(d.polar_inertia for d in model.rotor.discs if d.node == pinion)
    if geometry.damping_ratio > 0 and not pinion_inertia > 0:
        raise ModelError(
            "gear_mesh.damping_ratio", geometry.damping_ratio, "a pinion disc with a polar inertia"
        )
    c = geometry.viscous_damping(pinion_inertia, model.gear_inertia) if geometry.damping_ratio else None
    return gear_mesh(MESH, geometry, layout.node(pinion), layout.gear, gear_axis, carrier, flank, c)


def gearing_components(model: DriveModel, layout: DriveLayout, flank: int) -> list[Component]:
    """Gear inertia I_G, mesh ``K_P,G`` on the loaded flank and disc clutch ``K_DC``."""
    return [gear_wheel(model, layout), mesh_component(model, layout, flank), disc_clutch(model, layout)]


def disc_clutch(model: DriveModel, layout: DriveLayout) -> Component:
    """Disc clutch ``K_DC`` between the gear and the first hollow-shaft coordinate.

    phi_19 is the gear's rotation *relative to the gearbox* (eq. 14), so the gear's absolute angle about
    its axis is ``phi_19 + e_x . phi_20`` (stator axes).  The clutch twist is that angle minus phi_21
    (``gear_angle = "absolute"``, default); the paper's ``phi_19 - phi_21`` is available as
    ``gear_angle = "paper"``.  Only the absolute form lets a rigid rotation of the suspended block about
    the axle, with the drive train following, go without deforming the clutch.
    """
    clutch = model.disc_clutch
    gear = Motion((layout.gear,), np.ones((1, 1)))
    if clutch.gear_angle == "absolute":
        gear = gear_absolute_angle(layout)
    twist = gear - Motion((layout.hollow_shaft[0],), np.ones((1, 1)))
    return point_spring(
        "disc clutch",
        "disc clutch",
        twist,
        np.eye(1),
        [clutch.stiffness],
        [clutch.damping] if clutch.damping > 0 else None,
        ("twist",),
    )


def torsional_components(model: DriveModel, layout: DriveLayout) -> list[Component]:
    """Hollow shaft and wheelset ``M_T, K_T`` with the gear clutch (paper sec. 2.3)."""
    out = []
    for label, chain, dofs in (
        ("hollow shaft", model.hollow_shaft, layout.hollow_shaft),
        ("wheelset", model.wheelset, layout.wheelset),
    ):
        out.append(Component(label, label, dofs, mass=np.diag(chain.inertias)))
        for j, (k, c) in enumerate(zip(chain.stiffnesses, chain.dampings, strict=True), start=1):
            out.append(torsion_spring(f"{label} section {j}", label, dofs[j - 1], dofs[j], k, c))
    out.append(
        torsion_spring(
            "gear clutch",
            "gear clutch",
            layout.hollow_shaft[-1],
            layout.wheelset[0],
            model.gear_clutch.stiffness,
            model.gear_clutch.damping,
        )
    )
    return out


def structural_components(model: DriveModel, layout: DriveLayout, flank: int) -> list[Component]:
    """M, K and G of eq. (17) and (23) with the mesh on the flank of radial sign ``flank``.

    Everything but the loaded flank is independent of the operating point; the flank follows the sign of
    the torque (:func:`locodrive.couplings.gear_mesh.flank_sign`).
    """
    return (
        rotor_components(model, layout)
        + stator_components(model, layout)
        + bearing_components(model, layout)
        + gearing_components(model, layout, flank)
        + torsional_components(model, layout)
    )


def air_gap_twists(model: DriveModel, layout: DriveLayout) -> list[Motion]:
    """Rotation of each packet node relative to the stator about the rotor axis (one row each).

    The air-gap torque acts on these twists: the motor characteristic damps them (erratum 8) and the
    pulsating torque drives them, the reaction landing on the stator (eq. 22).
    """
    stator = rigid_body_rotation(layout.stator, model.stator_to_rotor)
    return [(node_rotation(layout.node(n)) - stator).projected(_AXIAL) for n in model.rotor.packet_nodes]


def motor_components(model: DriveModel, layout: DriveLayout) -> list[Component]:
    """Motor characteristic b_E (eq. 24): relative form (default) or the paper's diagonal form."""
    slope, packet = model.motor.characteristic_slope, model.rotor.packet_nodes
    share = slope / len(packet)
    if model.motor.form == "relative":
        return [
            torsion_damper(f"motor characteristic n{n}", "motor characteristic", twist, share)
            for n, twist in zip(packet, air_gap_twists(model, layout), strict=True)
        ]
    out = [
        torsion_damper(
            f"motor characteristic n{n}",
            "motor characteristic",
            node_rotation(layout.node(n)).projected(_AXIAL),
            share,
        )
        for n in packet
    ]
    stator = rigid_body_rotation(layout.stator, model.stator_to_rotor).projected(_AXIAL)
    out.append(torsion_damper("motor characteristic stator", "motor characteristic", stator, slope))
    return out


def adhesion_components(layout: DriveLayout, damping: float) -> list[Component]:
    """Linearized adhesion ``B_ad(s0, v)`` (eq. 21): a damper b on each wheel's torsion."""
    return [
        torsion_damper(f"adhesion wheel {k}", "adhesion", Motion((dof,), np.ones((1, 1))), damping)
        for k, dof in enumerate(layout.wheels, start=1)
    ]
