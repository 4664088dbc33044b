"""Plots of modal results: dynamic gearing deformation per mode (the paper's Fig. 6)."""

from __future__ import annotations

from typing import TYPE_CHECKING

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt

if TYPE_CHECKING:
    from ..analysis.modal import ModalResult


def plot_gear_deformation(result: ModalResult, count: int = 10):
    """Bar chart of the mesh deformation d_n of the first ``count`` mass-normalized modes.

    Returns
    -------
    matplotlib.figure.Figure
    """
    modes = result.first(count)
    fig, ax = plt.subplots(figsize=(7.0, 3.5), layout="constrained")
    labels = [f"{m.index}\n{m.f_conservative_hz:.0f} Hz" for m in modes]
    values = [abs(m.gear_deformation or 0.0) for m in modes]
    ax.bar(range(len(modes)), values, color="tab:blue")
    ax.set_xticks(range(len(modes)), labels, fontsize=8)
    ax.set_ylabel("|d_n| of mass-normalized mode")
    ax.set_xlabel("mode (conservative natural frequency)")
    ax.set_title("Dynamic gearing deformation per mode")
    return fig
