"""Fast exact re-assembly of a drive for the values of its calibrated parameters.

Stiffnesses, masses, inertias and damping rates enter the assembled matrices linearly: a parameter
``p_j`` that only scales springs or inertias gives ``M(p) = M(p0) + (p_j - p0_j) dM_j`` exactly, and the
same for K, the velocity matrix ``C = omega_0 G + B`` and the stiffness of each component group (for the
strain-energy shares of the mode characters).  :func:`fast_model` finds out, once, which components each
parameter touches (by re-assembling the drive with the parameter changed and comparing component by
component), computes its matrix parts from two re-assemblies and checks the affinity numerically at a
third value.  A parameter that fails the check (a geometry value such as a block height or a helix
angle), and every affine parameter touching a component that such a parameter touches, is *rebuilt*:
:meth:`FastModel.matrices` then rebuilds the drive for them and adds only the affine parts of the
others.  When every component the rebuilt parameters touch belongs to a family with a builder of its
own (:data:`COMPONENT_FAMILIES`: the gear mesh; the stator body and its silent blocks), only those
components are rebuilt from the re-read model (about 1.5 ms for the 109E) and added to the fixed
matrices of all the others; otherwise the whole drive is re-assembled (about 5 ms).  The component
rebuild is checked against the full re-assembly at the check value and not used when they differ.
With affine parameters alone an evaluation costs one weighted sum of precomputed matrices (well under
a millisecond for the 109E) instead of re-reading the model document.

Used by :mod:`locodrive.calibration.update` (the local fit, whose Jacobian uses the exact parts) and
:mod:`locodrive.calibration.search` (the global search).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
import scipy.linalg as sla

from ..analysis.eigen import ConservativeModes, rigid_motions
from ..component import Array, Component
from ..dofs import DofSet
from ..drive.build import (
    DriveLayout,
    mesh_component,
    rotor_components,
    rotor_elements,
    stator_components,
)
from ..drive.model import DriveModel
from ..drive.system import DriveSystem, apply_damping
from ..errors import ModelError
from ..modelfile import model_from_data
from ..system import LinearSystem, linear_system
from .pairing import group_stiffness
from .paths import get_value, with_value, with_values
from .sensitivity import drive_from_data

#: Relative steps of the affinity check: the parts come from +STEP, the check from -STEP / 2.
STEP = 0.25
#: Eigenvalue given to the free motions, relative to the largest diagonal ratio K_ii / M_ii.
FREE_SHIFT = 10.0
#: Relative step of the affinity check where -STEP / 2 gives an invalid model.
CHECK_STEP = 1e-3
#: A parameter is affine when the check value's matrices agree with the parts to this relative accuracy.
AFFINE_TOLERANCE = 1e-9


@dataclass(frozen=True, slots=True)
class Matrices:
    """M, K, C = omega_0 G + B, and K of each requested component group (n, n) [SI]."""

    mass: Array
    stiffness: Array
    velocity: Array
    groups: dict[str, Array]


@dataclass(frozen=True, slots=True)
class ParameterPart:
    """What one parameter adds per SI unit of change (affine parameters; ``None`` when rebuilt)."""

    path: str
    base: float
    affine: bool
    rebuilt: bool
    components: tuple[str, ...]
    mass: Array | None
    stiffness: Array | None
    velocity: Array | None
    groups: dict[str, Array]


#: Builders of component families that can be rebuilt without the rest of the drive:
#: ``builder(model, layout, flank)`` returns the family's components (the gear mesh, whose matrices
#: depend on the helix angle through the tooth normal and the pitch radii; the stator body and its
#: silent blocks, whose matrices depend on the block positions; the rotor's shaft elements alone, and
#: its elements, discs and cage, whose matrices depend on the node positions).  A component belongs to
#: the first family that builds it, so a changed shaft element is rebuilt without the discs and cage.
COMPONENT_FAMILIES: tuple[Callable[[DriveModel, DriveLayout, int], list[Component]], ...] = (
    lambda model, layout, flank: [mesh_component(model, layout, flank)],
    lambda model, layout, flank: stator_components(model, layout),
    lambda model, layout, flank: rotor_elements(model, layout),
    lambda model, layout, flank: rotor_components(model, layout),
)


def _system(data: dict, damping: str) -> LinearSystem:
    return drive_from_data(data, damping).system


@dataclass(frozen=True, slots=True)
class _ComponentRebuild:
    """Rebuilds the named components of a drive document alone; ``fixed``: the matrices of all others.

    The components are built from the re-read model as :func:`locodrive.drive.system.drive_system`
    builds them; :func:`fast_model` uses the rebuild only where it reproduces the full re-assembly.
    """

    names: tuple[str, ...]
    families: tuple[int, ...]
    fixed: Matrices
    dofs: DofSet
    layout: DriveLayout
    flank: int
    spin_speed: float
    group_names: tuple[str, ...]
    damping: str

    def matrices(self, data: dict) -> Matrices:
        """M, K, C and the group stiffnesses of the document ``data``."""
        model = apply_damping(model_from_data(data, check_mass=False), self.damping)  # type: ignore[arg-type]
        built = [
            c
            for family in self.families
            for c in COMPONENT_FAMILIES[family](model, self.layout, self.flank)
            if c.name in self.names
        ]
        return _plus(
            self.fixed, _matrices(linear_system(built, self.dofs, self.spin_speed), self.group_names), 1.0
        )


def _component_rebuild(
    drive: DriveSystem, names: set[str], groups: tuple[str, ...], damping: str
) -> _ComponentRebuild | None:
    """A rebuild of the components ``names`` alone, or None when one of them has no builder."""
    model, layout, flank = drive.structure.model, drive.structure.layout, drive.structure.flank
    families = {}
    for i, family in enumerate(COMPONENT_FAMILIES):
        for c in family(model, layout, flank):
            families.setdefault(c.name, i)
    if not names or not names.issubset(families):
        return None
    system = drive.system
    others = [c for c in system.components if c.name not in names]
    fixed = _matrices(linear_system(others, system.dofs, system.spin_speed), groups)
    return _ComponentRebuild(
        names=tuple(sorted(names)),
        families=tuple(sorted({families[n] for n in names})),
        fixed=fixed,
        dofs=system.dofs,
        layout=drive.structure.layout,
        flank=drive.structure.flank,
        spin_speed=system.spin_speed,
        group_names=groups,
        damping=damping,
    )


def _matrices(system: LinearSystem, groups: tuple[str, ...]) -> Matrices:
    return Matrices(
        mass=np.array(system.mass),
        stiffness=np.array(system.stiffness),
        velocity=np.array(system.velocity_matrix),
        groups=group_stiffness(system, groups),
    )


def _touched(base: LinearSystem, other: LinearSystem) -> tuple[str, ...]:
    """Names of the components whose matrices differ between two assemblies of the same drive."""
    names = []
    for a, b in zip(base.components, other.components, strict=True):
        for attr in ("mass", "stiffness", "damping", "gyroscopic"):
            x, y = getattr(a, attr), getattr(b, attr)
            if (x is None) != (y is None) or (x is not None and not np.array_equal(x, y)):
                names.append(a.name)
                break
    return tuple(names)


def _difference(a: Matrices, b: Matrices, scale: float) -> Matrices:
    return Matrices(
        mass=(a.mass - b.mass) / scale,
        stiffness=(a.stiffness - b.stiffness) / scale,
        velocity=(a.velocity - b.velocity) / scale,
        groups={g: (a.groups[g] - b.groups[g]) / scale for g in a.groups},
    )


def _agrees(predicted: Matrices, actual: Matrices) -> bool:
    pairs = [(predicted.mass, actual.mass), (predicted.stiffness, actual.stiffness)]
    pairs.append((predicted.velocity, actual.velocity))
    for p, a in pairs:
        scale = max(np.abs(a).max(), 1e-300)
        if np.abs(p - a).max() > AFFINE_TOLERANCE * scale:
            return False
    return True


def _plus(a: Matrices, part: Matrices, amount: float) -> Matrices:
    return Matrices(
        mass=a.mass + amount * part.mass,
        stiffness=a.stiffness + amount * part.stiffness,
        velocity=a.velocity + amount * part.velocity,
        groups={g: a.groups[g] + amount * part.groups[g] for g in a.groups},
    )


def _named(m: Matrices) -> dict[str, Array]:
    out = {"mass": m.mass, "stiffness": m.stiffness, "velocity": m.velocity}
    out.update({f"group {g}": k for g, k in m.groups.items()})
    return out


@dataclass(frozen=True, slots=True)
class _Stack:
    """The affine parts as one (P, nnz) array per matrix over the entries that any part changes."""

    rows: tuple[int, ...]
    index: dict[str, np.ndarray]
    parts: dict[str, Array]


def _stack(parts: list[ParameterPart]) -> _Stack:
    rows = tuple(i for i, p in enumerate(parts) if not p.rebuilt)
    named = [_named(Matrices(p.mass, p.stiffness, p.velocity, p.groups)) for p in parts if not p.rebuilt]
    index, stacked = {}, {}
    for name in named[0] if named else ():
        flat = np.array([n[name].ravel() for n in named])
        nonzero = np.flatnonzero(np.any(flat != 0.0, axis=0))
        index[name], stacked[name] = nonzero, flat[:, nonzero]
    return _Stack(rows=rows, index=index, parts=stacked)


@dataclass(frozen=True, slots=True)
class FastModel:
    """Precomputed matrix parts of a drive document for a list of parameter paths.

    Attributes
    ----------
    data : dict
        The model document at the base values.
    dofs : DofSet
    base : Matrices
        The matrices at the base values.
    parts : tuple of ParameterPart
        One per parameter, in the order of ``paths``.
    """

    data: dict
    dofs: DofSet
    base: Matrices
    parts: tuple[ParameterPart, ...]
    group_names: tuple[str, ...]
    stack: _Stack
    free: Array
    damping: str = "paper"
    rebuild: _ComponentRebuild | None = None

    @property
    def paths(self) -> tuple[str, ...]:
        """The parameters' TOML paths."""
        return tuple(p.path for p in self.parts)

    @property
    def values(self) -> Array:
        """Base values [SI]."""
        return np.array([p.base for p in self.parts])

    @property
    def all_affine(self) -> bool:
        """True when no evaluation needs a re-assembly."""
        return not any(p.rebuilt for p in self.parts)

    def document(self, values: Array) -> dict:
        """The model document with the parameters set to ``values`` [SI]."""
        changed = {p.path: float(v) for p, v in zip(self.parts, values, strict=True) if v != p.base}
        return with_values(self.data, changed) if changed else self.data

    def matrices(self, values: Array) -> Matrices:
        """M, K, C and the group stiffnesses at ``values`` [SI], exact (see the module docstring)."""
        values = np.asarray(values, dtype=float)
        current = self.base
        rebuilt = [i for i, p in enumerate(self.parts) if p.rebuilt]
        if any(values[i] != self.parts[i].base for i in rebuilt):
            doc = with_values(self.data, {self.parts[i].path: float(values[i]) for i in rebuilt})
            if self.rebuild is not None:
                current = self.rebuild.matrices(doc)
            else:
                current = _matrices(_system(doc, self.damping), self.group_names)
        amounts = (values - self.values)[list(self.stack.rows)]
        out = {}
        for name, matrix in _named(current).items():
            matrix = matrix.copy()
            if name in self.stack.index and self.stack.index[name].size:
                matrix.flat[self.stack.index[name]] += amounts @ self.stack.parts[name]
            out[name] = matrix
        return Matrices(
            mass=out.pop("mass"),
            stiffness=out.pop("stiffness"),
            velocity=out.pop("velocity"),
            groups={g: out[f"group {g}"] for g in self.group_names},
        )

    def system(self, values: Array) -> LinearSystem:
        """A component-free :class:`LinearSystem` (M, K, C as damping) for the eigen-solvers."""
        return self.system_of(self.matrices(values))

    def system_of(self, matrices) -> LinearSystem:
        """The component-free :class:`LinearSystem` of matrices this model assembled (:meth:`matrices`)."""
        return LinearSystem(
            mass=matrices.mass,
            stiffness=matrices.stiffness,
            damping=matrices.velocity,
            gyroscopic=np.zeros_like(matrices.velocity),
            spin_speed=0.0,
            dofs=self.dofs,
            components=(),
        )


def lowest_modes(mass: Array, stiffness: Array, free: Array, count: int) -> ConservativeModes:
    """The ``count`` lowest modes of ``K phi = w^2 M phi`` whose free motions ``free`` (n, r) are known.

    The free motions (the kinematic null space, :func:`locodrive.analysis.eigen.rigid_motions`) do not
    depend on the values of stiffnesses and inertias, so they are found once.  They are M-orthonormalized
    to R and lifted out of the spectrum by ``K + s (M R)(M R)^T``, which leaves every elastic eigenpair
    unchanged (elastic shapes are M-orthogonal to R) and gives the free motions the eigenvalue s, far
    above the wanted ones.  One symmetric-definite eigen-solution of the lowest ``count - r`` then
    gives the elastic modes; the free motions are the first modes, at exactly 0 Hz, as in
    :func:`locodrive.analysis.eigen.conservative_modes`.
    """
    k = 0.5 * (stiffness + stiffness.T)
    r = free.shape[1]
    rigid = np.zeros((k.shape[0], 0))
    if r:
        w_r, y_r = sla.eigh(free.T @ mass @ free)
        rigid = free @ (y_r / np.sqrt(w_r))
        lifted = mass @ rigid
        shift = FREE_SHIFT * max(np.abs(np.diag(k)).max() / np.abs(np.diag(mass)).max(), 1.0)
        k = k + shift * (lifted @ lifted.T)
    count = min(count, k.shape[0])
    w2, y = sla.eigh(k, mass, subset_by_index=[0, count - r - 1], driver="gvx")
    w2 = np.concatenate([np.zeros(r), w2])
    f = np.sign(w2) * np.sqrt(np.abs(w2)) / (2.0 * np.pi)
    return ConservativeModes(frequencies_hz=f, shapes=np.hstack([rigid, y]), eigenvalues=w2, rigid=r)


def fast_model(
    data: dict, paths: tuple[str, ...], groups: tuple[str, ...] = (), damping: str = "paper"
) -> FastModel:
    """Precompute the matrix parts of the parameters at ``paths`` around the document ``data``.

    Parameters
    ----------
    data : dict
        Parsed model document (not modified).
    paths : tuple of str
        TOML paths of the parameters (non-zero values).
    groups : tuple of str
        Component groups whose stiffness matrices are wanted as well (strain-energy shares).
    damping : {"paper", "structural"}
        Damping assumption of the velocity matrix C (default: the paper's, adhesion and motor only).

    Returns
    -------
    FastModel
    """
    base_drive = drive_from_data(data, damping)
    base_system = base_drive.system
    base = _matrices(base_system, groups)
    parts = []
    for path in paths:
        value = get_value(data, path)
        up_system = _system(with_value(data, path, value * (1 + STEP)), damping)
        touched = _touched(base_system, up_system)
        part = _difference(_matrices(up_system, groups), base, value * STEP)
        check, step = _check_value(data, path, value, damping, groups)
        affine = _agrees(_plus(base, part, -value * step), check)
        parts.append((path, value, affine, touched, part))
    geometry = {name for _, _, affine, touched, _ in parts if not affine for name in touched}
    rebuild = _component_rebuild(base_drive, geometry, groups, damping)
    if rebuild is not None and not _rebuild_agrees(rebuild, data, parts, groups, damping):
        rebuild = None
    out = []
    for path, value, affine, touched, part in parts:
        rebuilt = not affine or bool(geometry.intersection(touched))
        out.append(
            ParameterPart(
                path=path,
                base=value,
                affine=affine,
                rebuilt=rebuilt,
                components=touched,
                mass=None if rebuilt else part.mass,
                stiffness=None if rebuilt else part.stiffness,
                velocity=None if rebuilt else part.velocity,
                groups={} if rebuilt else part.groups,
            )
        )
    return FastModel(
        data=data,
        dofs=base_system.dofs,
        base=base,
        parts=tuple(out),
        group_names=groups,
        stack=_stack(out),
        free=rigid_motions(base_system),
        damping=damping,
        rebuild=rebuild,
    )


def _check_value(
    data: dict, path: str, value: float, damping: str, groups: tuple[str, ...]
) -> tuple[Matrices, float]:
    """The matrices at the check value ``value (1 - step)`` and the step: ``STEP / 2``, or
    ``CHECK_STEP`` where that value is not a valid model (a node position passing its neighbour)."""
    for step in (STEP / 2, CHECK_STEP):
        try:
            return _matrices(_system(with_value(data, path, value * (1 - step)), damping), groups), step
        except ModelError:
            if step == CHECK_STEP:
                raise
    raise AssertionError("unreachable")


def _rebuild_agrees(
    rebuild: _ComponentRebuild, data: dict, parts: list, groups: tuple[str, ...], damping: str
) -> bool:
    """Whether the component rebuild reproduces the full re-assembly with the geometry values changed."""
    for step in (STEP / 2, CHECK_STEP):
        changed = {path: value * (1 - step) for path, value, affine, _, _ in parts if not affine}
        doc = with_values(data, changed)
        try:
            full = _matrices(_system(doc, damping), groups)
        except ModelError:
            if step == CHECK_STEP:
                raise
            continue
        return _agrees(rebuild.matrices(doc), full)
    raise AssertionError("unreachable")
