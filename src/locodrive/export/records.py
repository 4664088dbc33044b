"""JSON-ready records of analysis results.

The keys spelled out by the issues are contracts that outside checks rely on (``operating_point``,
``modes`` with ``index``, ``f_conservative_hz``, ``alpha_hz``, ``beta_hz``, ``damping_factor``,
``characteristic``, ``gear_deformation``): extend, never rename or drop.
"""

from __future__ import annotations

from typing import Any

from ..analysis.modal import ModalResult, Mode
from ..drive.operating import OperatingState


def operating_point_record(state: OperatingState) -> dict[str, Any]:
    """The operating point and what follows from it (SI, plus km/h and rpm for reading)."""
    p = state.point
    return {
        "creepage": p.creepage,
        "speed_kmh": p.speed * 3.6,
        "speed_m_s": p.speed,
        "wheel_load_n": p.wheel_load,
        "wheel_speed_rad_s": state.wheel_speed,
        "rotor_speed_rad_s": state.rotor_speed,
        "rotor_speed_rpm": state.rotor_speed_rpm,
        "adhesion_coefficient": state.adhesion_coefficient,
        "adhesion_slope": state.adhesion_slope,
        "adhesion_damping_n_m_s_per_rad": state.adhesion_damping,
        "motor_slope_n_m_s_per_rad": state.motor_slope,
        "paper_torque_n_m": state.paper_torque,
        "motor_torque_n_m": state.motor_torque,
    }


def _rounded(shares: dict[str, float]) -> dict[str, float]:
    return {k: round(v, 6) for k, v in sorted(shares.items(), key=lambda kv: -kv[1])}


def mode_record(mode: Mode) -> dict[str, Any]:
    """One mode as a dict."""
    return {
        "index": mode.index,
        "f_conservative_hz": mode.f_conservative_hz,
        "alpha_hz": mode.alpha_hz,
        "beta_hz": mode.beta_hz,
        "damping_factor": mode.damping_factor,
        "overdamped": mode.overdamped,
        "secondary_root_hz": mode.secondary_root_hz,
        "mac": mode.mac,
        "characteristic": mode.characteristic,
        "gear_deformation": mode.gear_deformation,
        "gear_strain_share": mode.gear_strain_share,
        "kinetic_energy": _rounded(mode.energy.kinetic_by_subsystem),
        "strain_energy": _rounded(mode.energy.strain_by_group),
    }


def modal_records(result: ModalResult, count: int | None = None) -> list[dict[str, Any]]:
    """The first ``count`` modes (all when None) as dicts."""
    modes = result.modes if count is None else result.first(count)
    return [mode_record(m) for m in modes]
