"""What a run means for the parts: peak loads, rainflow counts, damage-equivalent loads, energy balance.

- :func:`peaks`: largest and smallest value of a series with their times.
- :func:`rainflow_counts`: cycle ranges and counts by the ``rainflow`` package (ASTM E1049-85 rainflow
  counting, half cycles counted 0.5), binned into ``bins`` ranges.
- :func:`damage_equivalent_load`: the constant-range load with the same Miner damage for an S-N curve
  ``N S^m = const`` of slope m: ``DEL = (sum_i n_i S_i^m / N_eq)^(1/m)``, ``N_eq = f_eq T`` equivalent
  cycles at the reference frequency f_eq over the run's duration T (the wind-energy convention, e.g.
  IEC 61400-13; f_eq = 1 Hz by default).
- :func:`energy_balance`: work of the air-gap torque against the change of kinetic and strain energy
  and the energy taken by damping and by the creep forces, from the physical coordinates (full M, K
  and B), by the trapezoidal rule on the recorded samples.

Used by the ``locodrive simulate`` command, the NetCDF export and the tests.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import rainflow

from ..component import Array
from .run import SimulationResult


@dataclass(frozen=True, slots=True)
class Peak:
    """Extremes of a series: value [SI] and time [s]."""

    maximum: float
    time_of_maximum: float
    minimum: float
    time_of_minimum: float

    @property
    def absolute(self) -> float:
        """max |x|."""
        return max(abs(self.maximum), abs(self.minimum))

    def as_dict(self) -> dict[str, float]:
        """For JSON."""
        return {
            "max": self.maximum,
            "t_max_s": self.time_of_maximum,
            "min": self.minimum,
            "t_min_s": self.time_of_minimum,
            "abs_max": self.absolute,
        }


def peaks(times: Array, values: Array) -> Peak:
    """Largest and smallest value with their times."""
    i, j = int(np.argmax(values)), int(np.argmin(values))
    return Peak(float(values[i]), float(times[i]), float(values[j]), float(times[j]))


@dataclass(frozen=True, slots=True)
class RainflowCounts:
    """Rainflow cycles of a series.

    Attributes
    ----------
    ranges : ndarray (k,)
        Cycle ranges (peak to valley) [SI].
    means : ndarray (k,)
    counts : ndarray (k,)
        1 for full cycles, 0.5 for half cycles.
    """

    ranges: Array
    means: Array
    counts: Array

    def histogram(self, bins: int = 32) -> tuple[Array, Array]:
        """(bin edges (bins+1,), counts per bin (bins,)) of the ranges."""
        top = float(self.ranges.max(initial=0.0))
        edges = np.linspace(0.0, top if top > 0 else 1.0, bins + 1)
        counts, _ = np.histogram(self.ranges, bins=edges, weights=self.counts)
        return edges, counts


def rainflow_counts(values: Array) -> RainflowCounts:
    """Rainflow cycles (ASTM E1049-85, the ``rainflow`` package)."""
    cycles = list(rainflow.extract_cycles(np.asarray(values, dtype=float)))
    if not cycles:
        return RainflowCounts(np.zeros(0), np.zeros(0), np.zeros(0))
    arr = np.array([c[:3] for c in cycles], dtype=float)
    return RainflowCounts(ranges=arr[:, 0], means=arr[:, 1], counts=arr[:, 2])


def damage_equivalent_load(counts: RainflowCounts, slope: float, equivalent_cycles: float) -> float:
    """DEL = (sum n_i S_i^m / N_eq)^(1/m) [SI range] for S-N slope m and N_eq cycles."""
    if equivalent_cycles <= 0 or counts.ranges.size == 0:
        return 0.0
    return float((np.sum(counts.counts * counts.ranges**slope) / equivalent_cycles) ** (1.0 / slope))


@dataclass(frozen=True, slots=True)
class EnergyBalance:
    """Energy terms of a run [J] (in the coordinates measured from the uniform rotation at the start).

    ``air_gap_work = kinetic_change + strain_change + damping_dissipation + creep_dissipation``.
    """

    air_gap_work: float
    kinetic_change: float
    strain_change: float
    damping_dissipation: float
    creep_dissipation: float

    @property
    def residual(self) -> float:
        """Work minus the other terms [J]."""
        return self.air_gap_work - (
            self.kinetic_change + self.strain_change + self.damping_dissipation + self.creep_dissipation
        )

    def record(self) -> dict[str, float]:
        """The terms as a flat record [J] with the relative residual (JSON, NetCDF attributes)."""
        return {
            "air_gap_work_j": self.air_gap_work,
            "kinetic_change_j": self.kinetic_change,
            "strain_change_j": self.strain_change,
            "damping_dissipation_j": self.damping_dissipation,
            "creep_dissipation_j": self.creep_dissipation,
            "relative_residual": self.relative_residual,
        }

    @property
    def relative_residual(self) -> float:
        """|residual| over the largest term [-]."""
        scale = max(
            abs(self.air_gap_work),
            abs(self.kinetic_change),
            abs(self.strain_change),
            abs(self.damping_dissipation),
            abs(self.creep_dissipation),
        )
        return abs(self.residual) / scale if scale > 0 else 0.0


def _trapezoid(y: Array, t: Array) -> float:
    return float(np.sum(0.5 * (y[1:] + y[:-1]) * np.diff(t)))


def _quadratic_forms(x: Array, matrix: Array) -> Array:
    """``x_t^T A x_t`` for every row t of x (one BLAS product; einsum over three indices is 10x slower)."""
    return np.sum((x @ matrix) * x, axis=1)


def energy_balance(result: SimulationResult) -> EnergyBalance:
    """Energy terms from the physical coordinates (full M, K, B_s) by the trapezoidal rule."""
    from ..analysis.response import air_gap_torque_vector

    setup = result.setup
    system = setup.drive.system
    q, rate = result.coordinates()
    t = result.times
    kinetic = 0.5 * _quadratic_forms(rate, system.mass)
    strain = 0.5 * _quadratic_forms(q, system.stiffness)
    damping_power = _quadratic_forms(rate, setup.structural_damping)
    backlash = setup.ports.backlash
    if backlash is not None and setup.flank_rows is not None:
        p_l, p_o = q @ setup.flank_rows[0], q @ setup.flank_rows[1] - backlash.clearance
        r_l, r_o = rate @ setup.flank_rows[0], rate @ setup.flank_rows[1]
        strain = strain - backlash.potential_correction(p_l, p_o)
        damping_power = damping_power + backlash.damping_correction(p_l, r_l, p_o, r_o)
    e = air_gap_torque_vector(setup.drive)
    air_power = result.torque * (rate @ e)
    wheel_rates = rate[:, list(setup.drive.structure.layout.wheels)]
    creep_torque = result.port_forces[:, :2] - setup.ports.contact.tangent_damping * wheel_rates
    creep_power = -np.sum(creep_torque * wheel_rates, axis=1)
    return EnergyBalance(
        air_gap_work=_trapezoid(air_power, t),
        kinetic_change=float(kinetic[-1] - kinetic[0]),
        strain_change=float(strain[-1] - strain[0]),
        damping_dissipation=_trapezoid(damping_power, t),
        creep_dissipation=_trapezoid(creep_power, t),
    )


#: Series whose rainflow counts and damage-equivalent loads are reported.
FATIGUE_SERIES = ("axle_torque_n_m", "clutch_torque_n_m")
#: Series whose peaks are reported (the JSON contract's three first).
PEAK_SERIES = (
    "gear_force_n",
    "clutch_torque_n_m",
    "axle_torque_n_m",
    "gear_clutch_torque_n_m",
    "air_gap_torque_n_m",
)


@dataclass(frozen=True, slots=True)
class LoadSummary:
    """Peaks, rainflow counts, damage-equivalent loads and the energy balance of a run."""

    peaks: dict[str, Peak]
    rainflow: dict[str, RainflowCounts]
    damage_equivalent: dict[str, float]
    sn_slope: float
    equivalent_cycles: float
    energy: EnergyBalance


def load_summary(result: SimulationResult) -> LoadSummary:
    """Everything :mod:`locodrive.simulate.loads` derives from a run."""
    series = result.series()
    scenario = result.setup.scenario
    duration = float(result.times[-1] - result.times[0])
    n_eq = scenario.equivalent_frequency_hz * duration
    counts = {name: rainflow_counts(series[name]) for name in FATIGUE_SERIES}
    return LoadSummary(
        peaks={name: peaks(result.times, series[name]) for name in PEAK_SERIES},
        rainflow=counts,
        damage_equivalent={
            name: damage_equivalent_load(c, scenario.sn_slope, n_eq) for name, c in counts.items()
        },
        sn_slope=scenario.sn_slope,
        equivalent_cycles=n_eq,
        energy=energy_balance(result),
    )
