"""Mode-shape figures: the rotor's deflected shape along its axis, the stator's rigid-body motion and the
torsional chain, for one mode of a modal result."""

from __future__ import annotations

from typing import TYPE_CHECKING

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

if TYPE_CHECKING:
    from ..analysis.modal import ModalResult
    from ..drive.system import DriveSystem


def plot_mode_shape(result: ModalResult, drive: DriveSystem, index: int):
    """Four panels of conservative mode ``index`` (1-based), normalized to its largest entry."""
    shape = result.conservative.shapes[:, index - 1]
    shape = shape / np.max(np.abs(shape))
    model, layout = drive.model, drive.structure.layout
    x = np.asarray(model.rotor.node_x)
    nodes = np.array([layout.node(k + 1) for k in range(model.rotor.shaft_nodes)])
    mode = result.modes[index - 1]
    fig, axes = plt.subplots(2, 2, figsize=(8.0, 5.2), layout="constrained")
    fig.suptitle(f"Mode {index}: {mode.f_conservative_hz:.2f} Hz", fontsize=11)
    ax = axes[0, 0]
    for k, label in ((0, "u (axial)"), (1, "v"), (2, "w")):
        ax.plot(x, shape[nodes[:, k]], marker="o", ms=3, label=label)
    ax.set_title("rotor translations along the axis", fontsize=9)
    ax.set_xlabel("x [m]")
    ax.legend(fontsize=7)
    ax = axes[0, 1]
    for k, label in ((3, "phi (torsion)"), (4, "theta"), (5, "psi")):
        ax.plot(x, shape[nodes[:, k]], marker="o", ms=3, label=label)
    ax.set_title("rotor rotations along the axis", fontsize=9)
    ax.set_xlabel("x [m]")
    ax.legend(fontsize=7)
    ax = axes[1, 0]
    labels = ["u20", "v20", "w20", "phi20", "theta20", "psi20"]
    ax.bar(labels, shape[list(layout.stator)], color="tab:gray")
    ax.set_title("stator with gearbox (rigid body)", fontsize=9)
    ax = axes[1, 1]
    chain = [layout.gear, *layout.hollow_shaft, *layout.wheelset]
    ax.plot(range(len(chain)), shape[chain], marker="s", color="tab:green")
    ax.set_xticks(
        range(len(chain)), [drive.system.dofs[i].symbol.replace("phi_", "") for i in chain], fontsize=7
    )
    ax.set_title("torsional chain: gear, hollow shaft, wheelset (phi_k)", fontsize=9)
    for a in axes.flat:
        a.grid(alpha=0.3)
        a.axhline(0, color="k", lw=0.5)
    return fig
