"""Helpers for the drive tests: the built-in model, variants and rigid motions built from geometry alone."""

from __future__ import annotations

import dataclasses

import numpy as np

import locodrive as ld
from locodrive.drive.build import drive_coordinates


def builtin():
    return ld.builtin_model()


def without_silent_blocks(model):
    """The same drive with the stator floating (silent blocks of zero stiffness)."""
    blocks = tuple(dataclasses.replace(b, stiffness=(0.0, 0.0, 0.0)) for b in model.stator.silent_blocks)
    return dataclasses.replace(model, stator=dataclasses.replace(model.stator, silent_blocks=blocks))


def rotor_node_positions(model):
    """Position (stator frame) of every rotor node, rings included, from the model data only."""
    rotor, t = model.rotor, model.stator_to_rotor
    xs = list(rotor.node_x) + [rotor.node_x[g.attached_node - 1] + g.axial_offset for g in rotor.rings]
    return [rotor.position + t.T @ np.array([x, 0.0, 0.0]) for x in xs]


def stator_rigid_motion(model, translation, rotation):
    """Coordinates of a rigid motion of stator, rotor and gear together (stator frame vectors).

    Rotor nodes: u = T (u20 + phi20 x p_i), rotations T phi20.  The gear does not turn relative to the
    gearbox (phi_19 = 0); hollow shaft and wheelset follow the gear's absolute angle e_x . phi20.
    """
    dofs, layout = drive_coordinates(model)
    q = np.zeros(len(dofs))
    t = model.stator_to_rotor
    u20, phi20 = np.asarray(translation, float), np.asarray(rotation, float)
    for node, p in enumerate(rotor_node_positions(model), start=1):
        idx = list(layout.node(node))
        q[idx[:3]] = t @ (u20 + np.cross(phi20, p))
        q[idx[3:]] = t @ phi20
    q[list(layout.stator)] = np.concatenate([u20, phi20])
    q[list(layout.hollow_shaft) + list(layout.wheelset)] = phi20[0]
    return q


def drive_rotation(model):
    """The drive train turning with the gear ratio: rotor phi = 1, gear and beyond r_P / r_G."""
    dofs, layout = drive_coordinates(model)
    q = np.zeros(len(dofs))
    for node in range(1, model.rotor.nodes + 1):
        q[layout.node(node)[3]] = 1.0
    ratio = model.mesh.pinion_radius / model.mesh.gear_radius
    q[[layout.gear, *layout.hollow_shaft, *layout.wheelset]] = ratio
    return q
