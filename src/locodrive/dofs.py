"""Generalized coordinates: numbering, readable names and look-up.

A drive model has its coordinates in the order of the paper's Tab. 1 (rotor nodes, gear, stator, hollow
shaft, wheelset).  Each :class:`Dof` carries its 1-based number as in Tab. 1, a readable dotted name
(``rotor.n16.phi``, ``gear.phi19``, ``stator.w20``, ``wheelset.phi28``), the paper's symbol (``phi_28``),
the subsystem it belongs to and the kind of motion it describes (used by the automatic mode
characteristic).  :func:`find_dof` resolves whatever a user types: ``28``, ``"28"``, ``"phi28"``,
``"phi_28"`` or a full name.

Built by :mod:`locodrive.drive.build` and by the validation cases; used by every analysis and export.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from dataclasses import dataclass

from .errors import ModelError

#: Names of the six nodal coordinates, in the paper's order (Tab. 1): axial translation u, transverse
#: translations v and w, rotations phi (about the node's x axis), theta (about y), psi (about z).
NODE_COORDINATES: tuple[str, ...] = ("u", "v", "w", "phi", "theta", "psi")


@dataclass(frozen=True, slots=True)
class Dof:
    """One generalized coordinate.

    Attributes
    ----------
    index : int
        0-based position in the coordinate vector.
    name : str
        Readable dotted name, unique in a model.
    symbol : str
        The paper's symbol, e.g. ``phi_28`` (unique in a model).
    subsystem : str
        Subsystem name (``rotor``, ``gear``, ``stator``, ``hollow_shaft``, ``wheelset`` ...).
    coordinate : str
        One of ``u v w phi theta psi`` (``phi`` for purely torsional coordinates).
    direction : str
        What the coordinate moves, in the vehicle's words: ``axial``, ``lateral``, ``longitudinal``,
        ``vertical`` (translations), ``torsion``, ``roll``, ``pitch``, ``yaw`` (rotations).
    vehicle_direction : str
        The same motion in the vehicle's axes only (a rotor's axial translation along a lateral motor
        axis is ``lateral``, a torsion about the lateral axle is ``pitch``); equals ``direction`` where
        that already is a vehicle word.  Used to match mode descriptions such as the paper's "pitch G".
    """

    index: int
    name: str
    symbol: str
    subsystem: str
    coordinate: str
    direction: str
    vehicle_direction: str = ""

    @property
    def number(self) -> int:
        """1-based number as in the paper's Tab. 1."""
        return self.index + 1


@dataclass(frozen=True, slots=True)
class DofSet:
    """The ordered generalized coordinates of a model."""

    dofs: tuple[Dof, ...]

    def __len__(self) -> int:
        return len(self.dofs)

    def __iter__(self):
        return iter(self.dofs)

    def __getitem__(self, index: int) -> Dof:
        return self.dofs[index]

    @property
    def names(self) -> tuple[str, ...]:
        """Readable names in coordinate order."""
        return tuple(d.name for d in self.dofs)

    def indices(self, subsystem: str) -> tuple[int, ...]:
        """0-based indices of all coordinates of one subsystem."""
        return tuple(d.index for d in self.dofs if d.subsystem == subsystem)

    def index(self, name: str) -> int:
        """0-based index of the coordinate with this exact name."""
        for d in self.dofs:
            if d.name == name:
                return d.index
        raise ModelError("coordinate", name, "the name of a coordinate of the model")


def _normalised(text: str) -> str:
    return text.strip().lower().replace("_", "").replace(" ", "")


def find_dof(dofs: DofSet, key: int | str) -> Dof:
    """Resolve a coordinate given as Tab. 1 number, paper symbol or readable name.

    Parameters
    ----------
    dofs : DofSet
        The model's coordinates.
    key : int or str
        ``28``, ``"28"``, ``"phi28"``, ``"phi_28"``, ``"wheelset.phi28"`` ...

    Returns
    -------
    Dof
        The matching coordinate.

    Raises
    ------
    ModelError
        If nothing or more than one coordinate matches.
    """
    text = str(key).strip()
    if text.isdigit():
        number = int(text)
        if 1 <= number <= len(dofs):
            return dofs[number - 1]
        raise ModelError("coordinate", key, f"a Tab. 1 number from 1 to {len(dofs)}")
    wanted = _normalised(text)
    hits = [d for d in dofs if _normalised(d.name) == wanted]
    hits = hits or [d for d in dofs if _normalised(d.symbol) == wanted]
    if len(hits) == 1:
        return hits[0]
    expected = "a Tab. 1 number, a symbol such as phi_28 or a name such as rotor.n16.phi"
    if hits:
        expected = "an unambiguous coordinate (matches " + ", ".join(h.name for h in hits) + ")"
    raise ModelError("coordinate", key, expected)


def node_dofs(
    start: int,
    subsystem: str,
    node_label: str,
    node_number: int,
    directions: Sequence[str],
    vehicle_directions: Sequence[str] | None = None,
) -> tuple[Dof, ...]:
    """The six coordinates ``u v w phi theta psi`` of one node, starting at ``start``.

    Parameters
    ----------
    start : int
        0-based index of the node's first coordinate.
    subsystem : str
        Subsystem name.
    node_label : str
        Label used in the readable name (``n16``).
    node_number : int
        Node number used in the paper's symbol (``u_16``).
    directions : sequence of 6 str
        The direction word of each of the six coordinates.
    vehicle_directions : sequence of 6 str, optional
        The same in vehicle axes (defaults to ``directions``).
    """
    vehicle = directions if vehicle_directions is None else vehicle_directions
    return tuple(
        Dof(
            index=start + k,
            name=f"{subsystem}.{node_label}.{c}" if node_label else f"{subsystem}.{c}{node_number}",
            symbol=f"{c}_{node_number}",
            subsystem=subsystem,
            coordinate=c,
            direction=directions[k],
            vehicle_direction=vehicle[k],
        )
        for k, c in enumerate(NODE_COORDINATES)
    )


def torsion_dofs(
    start: int, subsystem: str, numbers: Iterable[int], vehicle_direction: str = "torsion"
) -> tuple[Dof, ...]:
    """Purely torsional coordinates ``phi_n`` of a subsystem, numbered as in the paper."""
    return tuple(
        Dof(
            index=start + k,
            name=f"{subsystem}.phi{n}",
            symbol=f"phi_{n}",
            subsystem=subsystem,
            coordinate="phi",
            direction="torsion",
            vehicle_direction=vehicle_direction,
        )
        for k, n in enumerate(numbers)
    )
