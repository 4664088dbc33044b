"""Heat map of relative eigenfrequency sensitivities (modes x parameters)."""

from __future__ import annotations

from typing import TYPE_CHECKING

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

if TYPE_CHECKING:
    from ..calibration.study import SensitivityTable


def plot_sensitivity(table: SensitivityTable, max_parameters: int = 40):
    """``(p/f) df/dp`` as a diverging heat map; the most influential parameters first."""
    order = np.argsort(-np.abs(table.relative).max(axis=0))[:max_parameters]
    data = table.relative[:, order]
    limit = max(np.abs(data).max(), 1e-12)
    fig, ax = plt.subplots(
        figsize=(1.2 + 0.28 * len(order), 1.6 + 0.35 * data.shape[0]), layout="constrained"
    )
    image = ax.imshow(data, cmap="RdBu_r", vmin=-limit, vmax=limit, aspect="auto")
    ax.set_xticks(range(len(order)), [table.parameters[j] for j in order], rotation=90, fontsize=7)
    ax.set_yticks(range(data.shape[0]), [f"{f:.1f} Hz" for f in table.frequencies_hz], fontsize=8)
    ax.set_title("Relative sensitivity (p / f) df / dp")
    fig.colorbar(image, ax=ax, shrink=0.8)
    return fig
