"""Plots of the forced response: Fig. 7 (amplitudes per harmonic and creepage), Fig. 8 (time course),
and the frequency response with the harmonics and natural frequencies marked."""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

if TYPE_CHECKING:
    from ..analysis.frf import FrequencyResponse


def plot_harmonic_amplitudes(
    frequencies_hz: Sequence[float],
    amplitudes_by_label: dict[str, Sequence[float]],
    quantity: str = "gear force",
):
    """Fig. 7: grouped bars of force amplitudes [N] per harmonic, one group member per creepage."""
    fig, ax = plt.subplots(figsize=(7.0, 3.8), layout="constrained")
    k = np.arange(len(frequencies_hz))
    width = 0.8 / max(len(amplitudes_by_label), 1)
    for j, (label, values) in enumerate(amplitudes_by_label.items()):
        ax.bar(k + (j - (len(amplitudes_by_label) - 1) / 2) * width, values, width, label=label)
    ax.set_xticks(k, [f"{f:g} Hz" for f in frequencies_hz])
    ax.set_xlabel("pulsation harmonic")
    ax.set_ylabel(f"{quantity} amplitude [N]")
    ax.set_title(f"Amplitudes of the {quantity} per harmonic")
    ax.legend()
    ax.grid(axis="y", alpha=0.3)
    return fig


def plot_time_course(
    times_s: Sequence[float], series_by_label: dict[str, Sequence[float]], quantity: str = "gear force"
):
    """Fig. 8: time course of a force [N] over the interval, one line per creepage."""
    fig, ax = plt.subplots(figsize=(7.0, 3.8), layout="constrained")
    t_ms = 1e3 * np.asarray(times_s)
    for label, values in series_by_label.items():
        ax.plot(t_ms, values, lw=0.9, label=label)
    ax.set_xlabel("time t [ms]")
    ax.set_ylabel(f"{quantity} [N]")
    ax.set_title(f"Time course of the dynamic {quantity}")
    ax.legend()
    ax.grid(alpha=0.3)
    return fig


def plot_frequency_response(frf: FrequencyResponse):
    """|H(f)| on a log scale with harmonics (dashed) and damped natural frequencies (ticks) marked."""
    fig, ax = plt.subplots(figsize=(8.0, 4.0), layout="constrained")
    ax.semilogy(frf.frequencies_hz, np.abs(frf.values), lw=0.9, color="tab:blue", label="|H|")
    for k, f in enumerate(frf.harmonics_hz):
        ax.axvline(f, color="tab:red", ls="--", lw=0.8, label="harmonics" if k == 0 else None)
    lo, hi = ax.get_ylim()
    ax.vlines(
        frf.natural_frequencies_hz, lo, lo * (hi / lo) ** 0.06, color="k", lw=0.6, label="natural frequencies"
    )
    ax.set_ylim(lo, hi)
    ax.set_xlabel("frequency f [Hz]")
    ax.set_ylabel(f"|{frf.output} / {frf.input}|")
    ax.set_title("Frequency response")
    ax.legend(loc="upper right", fontsize=8)
    ax.grid(alpha=0.3, which="both")
    return fig
