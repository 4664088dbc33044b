"""Campbell (interference) diagram over locomotive speed, modes tracked by shape, excitation lines, crossings.

What it does.  :func:`campbell_diagram` evaluates the damped roots of the drive at each speed (reduced model
of :mod:`locodrive.studies.reduced`: gyroscopic term ``omega_0 G`` and the speed-dependent adhesion damping
``b(s0, v)`` at fixed creepage) and follows every mode from speed to speed by its shape: the MAC between the
tracked shape at the previous speed and each root at the next, maximized over all modes at once by an
optimal assignment (:func:`track_by_shape`).  Modes whose frequencies cross keep their identity (sorting
would swap them); modes that veer follow their branch while their shapes exchange.  Tracks are labelled
with the conservative mode paired (by shape) with the root at the first speed.

From :data:`MIN_TRACKED_SPEEDS` speeds on, the roots themselves come from tracking along the speed axis
(:func:`locodrive.studies.lowrank.track_speeds`: the previous speeds' roots and vectors start Newton on the
low-rank update of one decomposition) instead of a dense eigen-solution per speed; the two agree to
round-off (``tests/studies/test_studies_tracking.py``).

Excitation lines come from :mod:`locodrive.studies.excitation` (fixed harmonics of Tab. 2, inverter lines
``m f_c +- n f_1``, the gear mesh ``z_P f_rotor``, rotor orders).  :func:`crossings` lists where a tracked
damped frequency meets a line (linear interpolation between speeds).

Used by the ``locodrive campbell`` command.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import scipy.linalg as sla
from numpy.typing import NDArray
from threadpoolctl import threadpool_limits

from ..analysis.eigen import damped_modes
from ..assignment import optimal_assignment
from ..component import Array
from ..drive.model import DriveModel, OperatingPoint
from ..drive.operating import operating_state
from ..errors import ModelError
from ..system import LinearSystem
from .conditions import operating_model
from .excitation import ExcitationLine, excitation_lines
from .lowrank import track_speeds
from .reduced import LIMIT_HZ, reduced_drive, reduced_modes

Complex = NDArray[np.complex128]

_FREQUENCY_WEIGHT = 1e-2
#: From this many speeds on, the roots are tracked from speed to speed (:func:`track_speeds`) instead of
#: one dense eigen-solution per speed.  Measured on the 109E over 10-220 km/h (docs/studies.md): 8.7 against
#: 10.2 ms per speed at 40 speeds, 5.1 against 11.0 at 200; at 22 speeds tracking is slower (12.3 against
#: 9.9 ms: half the steps are too large for Newton and fall back).
MIN_TRACKED_SPEEDS = 40


def track_by_shape(
    eigenvalues: Sequence[Complex], shapes: Sequence[Complex], start: Sequence[int]
) -> NDArray:
    """Follow roots from step to step by shape (MAC) with an optimal assignment.

    Parameters
    ----------
    eigenvalues : sequence of ndarray (k_s,) complex
        Roots at each step [rad/s] (the count may change, e.g. when a pair becomes two real roots).
    shapes : sequence of ndarray (n, k_s) complex
        Their shapes in coordinates where the Euclidean MAC is meaningful (mass-normalized modal or
        ``M^(1/2)``-scaled physical coordinates).
    start : sequence of int
        Root index of each track at the first step.

    Returns
    -------
    ndarray (steps, tracks) int
        Root index of each track at each step.
    """
    index = np.zeros((len(eigenvalues), len(start)), dtype=int)
    index[0] = start
    for s in range(1, len(eigenvalues)):
        prev_shape = shapes[s - 1][:, index[s - 1]]
        prev_lam = eigenvalues[s - 1][index[s - 1]]
        cross = np.abs(prev_shape.conj().T @ shapes[s]) ** 2
        norms = np.outer(np.sum(np.abs(prev_shape) ** 2, axis=0), np.sum(np.abs(shapes[s]) ** 2, axis=0))
        lam = eigenvalues[s]
        distance = np.abs(lam[None, :] - prev_lam[:, None]) / (np.abs(prev_lam)[:, None] + np.abs(lam) + 1.0)
        rows, cols = optimal_assignment(1.0 - cross / norms + _FREQUENCY_WEIGHT * distance)
        index[s, rows] = cols
    return index


def track_systems(systems: Sequence[LinearSystem]) -> tuple[Complex, Array]:
    """Damped roots of a sequence of systems (one per speed) tracked by mass-weighted shape.

    The tracks start at the first system's roots in order of |lambda|.

    Returns
    -------
    eigenvalues : ndarray (steps, k) complex
        Root of each track at each step [rad/s].
    mac : ndarray (steps - 1, k)
        MAC between consecutive tracked shapes.
    """
    roots, shapes = [], []
    for system in systems:
        modes = damped_modes(system)
        upper = sla.cholesky(system.mass, lower=False)
        roots.append(modes.eigenvalues)
        shapes.append(upper @ modes.shapes)
    index = track_by_shape(roots, shapes, range(roots[0].size))
    return _tracked(roots, shapes, index)


def _tracked(roots: Sequence[Complex], shapes: Sequence[Complex], index: NDArray) -> tuple[Complex, Array]:
    lam = np.array([roots[s][index[s]] for s in range(len(roots))])
    mac = np.zeros((len(roots) - 1, index.shape[1]))
    for s in range(1, len(roots)):
        a, b = shapes[s - 1][:, index[s - 1]], shapes[s][:, index[s]]
        num = np.abs(np.sum(a.conj() * b, axis=0)) ** 2
        mac[s - 1] = num / (np.sum(np.abs(a) ** 2, axis=0) * np.sum(np.abs(b) ** 2, axis=0))
    return lam, mac


@dataclass(frozen=True, slots=True)
class Crossing:
    """A tracked mode meeting an excitation line: speed [m/s], mode, line, frequency [Hz], damping factor."""

    speed: float
    mode: int
    excitation: str
    frequency_hz: float
    damping_factor: float


@dataclass(frozen=True, slots=True)
class CampbellResult:
    """Damped natural frequencies over speed, tracked by shape, with excitation lines and crossings.

    Attributes
    ----------
    speeds : ndarray (s,)
        Vehicle speeds [m/s].
    modes : tuple of int
        Label of each track: the conservative mode (1-based) paired with it at the first speed.
    eigenvalues : ndarray (s, t) complex
        Tracked roots [rad/s].
    mac : ndarray (s - 1, t)
        MAC between consecutive tracked shapes (close to 1 where tracking is safe).
    rotor_hz : ndarray (s,)
        Rotor frequency at each speed [Hz].
    lines : tuple of ExcitationLine
    crossings : tuple of Crossing
    creepage, wheel_load : float
        Fixed s0 [-] and N0 [N].
    rail : str
    """

    speeds: Array
    modes: tuple[int, ...]
    eigenvalues: Complex
    mac: Array
    rotor_hz: Array
    lines: tuple[ExcitationLine, ...]
    crossings: tuple[Crossing, ...]
    creepage: float
    wheel_load: float
    rail: str

    @property
    def frequencies_hz(self) -> Array:
        """Damped natural frequencies beta [Hz] (s, t); 0 for real roots."""
        return self.eigenvalues.imag / (2.0 * np.pi)

    @property
    def damping_factors(self) -> Array:
        """D = -alpha / |lambda| (s, t)."""
        mag = np.abs(self.eigenvalues)
        return np.divide(-self.eigenvalues.real, mag, out=np.zeros(mag.shape), where=mag > 0)

    def plot(self, f_max_hz: float | None = None):
        """Campbell diagram; see :func:`locodrive.plots.studies.plot_campbell`."""
        from ..plots.studies import plot_campbell

        return plot_campbell(self, f_max_hz)


def crossings(
    speeds: Array,
    frequencies_hz: Array,
    damping: Array,
    modes: Sequence[int],
    lines: Sequence[ExcitationLine],
) -> tuple[Crossing, ...]:
    """Where tracked damped frequencies (s, t) meet excitation lines, by linear interpolation in speed."""
    out = []
    for j, mode in enumerate(modes):
        beta = frequencies_hz[:, j]
        for line in lines:
            gap = beta - line.frequencies_hz
            for i in np.flatnonzero((gap[:-1] * gap[1:] <= 0) & (beta[:-1] > 0) & (beta[1:] > 0)):
                if gap[i] == gap[i + 1]:
                    continue
                t = gap[i] / (gap[i] - gap[i + 1])
                out.append(
                    Crossing(
                        speed=float(speeds[i] + t * (speeds[i + 1] - speeds[i])),
                        mode=int(mode),
                        excitation=line.label,
                        frequency_hz=float(beta[i] + t * (beta[i + 1] - beta[i])),
                        damping_factor=float(damping[i, j] + t * (damping[i + 1, j] - damping[i, j])),
                    )
                )
    return tuple(sorted(out, key=lambda c: (c.speed, c.mode)))


def campbell_diagram(
    model: DriveModel,
    speeds: Sequence[float],
    *,
    creepage: float | None = None,
    wheel_load: float | None = None,
    rail: str = "model",
    count: int | None = None,
    limit_hz: float = LIMIT_HZ,
    line_options: dict | None = None,
) -> CampbellResult:
    """Damped natural frequencies over vehicle speed with modes tracked by shape.

    Parameters
    ----------
    model : DriveModel
    speeds : sequence of float
        Vehicle speeds [m/s], > 0, increasing.
    creepage, wheel_load : float, optional
        Fixed s0 [-] and N0 [N] (default: the model's operating point).
    rail : {"model", "dry", "wet"}
    count : int, optional
        Number of tracked modes reported (default: the modes below ``limit_hz``).
    limit_hz : float
        Report limit [Hz].
    line_options : dict, optional
        Keyword arguments of :func:`excitation_lines` (``carrier``, ``supply``, ``pinion_teeth`` ...).

    Returns
    -------
    CampbellResult

    Raises
    ------
    ModelError
        If the speeds are not positive and increasing.
    """
    v = np.asarray(speeds, dtype=float)
    if v.size < 2 or np.any(v <= 0) or np.any(np.diff(v) <= 0):
        raise ModelError("speeds [m/s]", v.tolist(), "at least two increasing speeds > 0")
    base = model.operating_point
    s0 = base.creepage if creepage is None else creepage
    n0 = base.wheel_load if wheel_load is None else wheel_load
    reduced = reduced_drive(model, limit_hz=limit_hz)
    conditions = operating_model(model, rail)
    states = [
        operating_state(conditions, OperatingPoint(creepage=s0, speed=speed, wheel_load=n0)) for speed in v
    ]
    spin = np.array([state.rotor_speed for state in states])
    b = np.array([state.adhesion_damping for state in states])
    with threadpool_limits(limits=1):  # small dense problems: threads only contend
        if v.size >= MIN_TRACKED_SPEEDS:
            modes, _ = track_speeds(reduced, spin, b)
        else:
            modes = [reduced_modes(reduced, w, bi) for w, bi in zip(spin, b, strict=True)]
    roots = [m.eigenvalues for m in modes]
    shapes = [m.shapes for m in modes]
    start = modes[0].paired
    count = reduced.report if count is None else min(count, reduced.size)
    lam, mac = _tracked(roots, shapes, track_by_shape(roots, shapes, start))
    lam, mac = lam[:, :count], mac[:, :count]
    rotor_hz = spin / (2.0 * np.pi)
    lines = excitation_lines(model, v, rotor_hz, **(line_options or {}))
    labels = tuple(range(1, count + 1))
    beta = lam.imag / (2 * np.pi)
    mag = np.abs(lam)
    damping = np.divide(-lam.real, mag, out=np.zeros(mag.shape), where=mag > 0)
    return CampbellResult(
        speeds=v,
        modes=labels,
        eigenvalues=lam,
        mac=mac,
        rotor_hz=rotor_hz,
        lines=lines,
        crossings=crossings(v, beta, damping, labels, lines),
        creepage=float(s0),
        wheel_load=float(n0),
        rail=rail,
    )
