"""How far the reduced model of :mod:`locodrive.studies.reduced` is from the full model, measured.

:func:`reduction_error` compares, at any sample points, the damped roots below the report limit with the
full eigen-solution (:func:`locodrive.analysis.eigen.damped_modes`, size 254) and the gear-force amplitudes
with the direct solve (:func:`locodrive.analysis.response.harmonic_response`).  The error bound stated in
:mod:`locodrive.studies.reduced` is checked with it in ``tests/studies``; benchmarks and users can run it on
their own operating range.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from threadpoolctl import threadpool_limits

from ..analysis.eigen import damped_modes
from ..analysis.response import harmonic_response, pulsation_excitation
from ..drive.excitation import harmonics_at
from ..drive.model import DriveModel, OperatingPoint
from ..drive.system import drive_structure, drive_system
from ..system import LinearSystem
from .conditions import nominal_torque_value
from .reduced import Complex, ReducedDrive, gear_force, reduced_modes


@dataclass(frozen=True, slots=True)
class ReductionCheck:
    """Measured error of the reduced model against the full model at sample points.

    Attributes
    ----------
    points : tuple of OperatingPoint
    frequency_error : float
        Max over points and full-model roots with 0 < |lambda| / 2 pi < limit of
        ``|beta_reduced - beta_full| / beta_full`` (nearest reduced root) [-].
    eigenvalue_error : float
        Max of ``|lambda_reduced - lambda_full| / |lambda_full|`` over the same roots and the real ones [-].
    gear_force_error : float
        Max over points and harmonics of ``|F_reduced - F_full| / |F_full|`` against the direct solve [-].
    """

    points: tuple[OperatingPoint, ...]
    frequency_error: float
    eigenvalue_error: float
    gear_force_error: float


def _root_errors(full: Complex, reduced: Complex, limit_hz: float) -> tuple[float, float]:
    # |lambda| below the limit: stiffness-proportional damping makes the highest (truncated) modes
    # overdamped, and their real roots, far above the limit in magnitude, are not the reduced model's
    band = full[(np.abs(full) < 2.0 * np.pi * limit_hz) & (full != 0.0)]
    freq_err, eig_err = 0.0, 0.0
    for lam in band:
        near = reduced[np.argmin(np.abs(reduced - lam))]
        eig_err = max(eig_err, abs(near - lam) / abs(lam))
        if lam.imag > 0:
            freq_err = max(freq_err, abs(near.imag - lam.imag) / lam.imag)
    return freq_err, eig_err


def _full_roots(system: LinearSystem) -> Complex:
    return damped_modes(system).eigenvalues


def reduction_error(
    reduced: ReducedDrive, model: DriveModel, points: Sequence[OperatingPoint]
) -> ReductionCheck:
    """Compare the reduced model with the full model (eig of size 254, direct solve) at sample points.

    Parameters
    ----------
    reduced : ReducedDrive
    model : DriveModel
        Model with the creep law and wheel radius to use (same M and K as ``reduced``).
    points : sequence of OperatingPoint

    Returns
    -------
    ReductionCheck
    """
    with threadpool_limits(limits=1):  # small dense problems: threads only contend
        return _reduction_error(reduced, model, points)


def _reduction_error(
    reduced: ReducedDrive, model: DriveModel, points: Sequence[OperatingPoint]
) -> ReductionCheck:
    structure = drive_structure(model)
    f_err = e_err = g_err = 0.0
    for point in points:
        drive = drive_system(structure, point)
        state = drive.state
        modes = reduced_modes(reduced, state.rotor_speed, state.adhesion_damping)
        fe, ee = _root_errors(_full_roots(drive.system), modes.eigenvalues, reduced.limit_hz)
        full_force = harmonic_response(drive, pulsation_excitation(drive)).gear_force()
        red_force = gear_force(
            reduced,
            state.rotor_speed,
            state.adhesion_damping,
            nominal_torque_value(model, state),
            harmonics_at(model, state),
            modes,
        )
        g = np.max(np.abs(red_force - full_force) / np.abs(full_force))
        f_err, e_err, g_err = max(f_err, fe), max(e_err, ee), max(g_err, float(g))
    return ReductionCheck(
        points=tuple(points), frequency_error=f_err, eigenvalue_error=e_err, gear_force_error=g_err
    )
