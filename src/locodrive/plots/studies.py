"""Plots of operating-range studies: Campbell diagram, stability map, sweep maps, Monte Carlo histograms.

Each function takes a study result from :mod:`locodrive.studies` and returns a ``matplotlib.figure.Figure``.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

if TYPE_CHECKING:
    import xarray as xr

    from ..studies.campbell import CampbellResult
    from ..studies.stability import StabilityMap


def plot_campbell(result: CampbellResult, f_max_hz: float | None = None):
    """Tracked damped frequencies [Hz] over speed [km/h], excitation lines dashed, crossings marked."""
    fig, ax = plt.subplots(figsize=(8.0, 5.5), layout="constrained")
    kmh = 3.6 * result.speeds
    beta = np.where(result.frequencies_hz > 0, result.frequencies_hz, np.nan)
    for j, mode in enumerate(result.modes):
        ax.plot(kmh, beta[:, j], lw=0.9, label=None if j else "damped modes (tracked)")
        ax.annotate(str(mode), (kmh[-1], beta[-1, j]), fontsize=5, xytext=(2, 0), textcoords="offset points")
    for line in result.lines:
        ax.plot(kmh, line.frequencies_hz, ls="--", lw=0.7, color="0.4")
        ax.annotate(line.label, (kmh[-1], line.frequencies_hz[-1]), fontsize=6, color="0.3")
    if result.crossings:
        ax.plot(
            [3.6 * c.speed for c in result.crossings],
            [c.frequency_hz for c in result.crossings],
            "o",
            ms=3,
            mfc="none",
            color="tab:red",
            label="crossings",
        )
    top = f_max_hz or float(np.nanmax(beta)) * 1.05
    ax.set_ylim(0.0, top)
    ax.set_xlabel("vehicle speed v [km/h]")
    ax.set_ylabel("frequency [Hz]")
    ax.set_title(f"Campbell diagram (s0 = {result.creepage:g}, {result.rail} rail)")
    ax.legend(loc="upper left", fontsize=7)
    ax.grid(alpha=0.3)
    return fig


def plot_stability(result: StabilityMap):
    """Largest real part over (s0, v) per rail with the boundary, and mu(s) with the onset marked."""
    ds = result.dataset
    rails = [str(r) for r in ds["rail"].values]
    fig, axes = plt.subplots(
        2, len(rails), figsize=(5.0 * len(rails), 7.5), layout="constrained", squeeze=False
    )
    s, kmh = ds["creepage"].values, 3.6 * ds["speed"].values
    for k, rail in enumerate(rails):
        alpha = ds["max_real_part_hz"].sel(rail=rail).values
        ax = axes[0, k]
        limit = max(float(np.nanmax(np.abs(alpha))), 1e-12)
        mesh = ax.pcolormesh(
            s,
            kmh,
            alpha,
            cmap="RdBu_r",
            shading="auto",
            norm=matplotlib.colors.SymLogNorm(linthresh=limit * 1e-4, vmin=-limit, vmax=limit),
            rasterized=True,  # one image in SVG/PDF instead of a path per cell
        )
        fig.colorbar(mesh, ax=ax, label="max Re(lambda) / 2 pi [Hz]")
        bounds = [b for b in result.boundaries if b.rail == rail]
        ax.plot([b.creepage for b in bounds], [3.6 * b.speed for b in bounds], "k-", lw=1.2, label="boundary")
        ax.plot(
            [b.adhesion_maximum_creepage for b in bounds],
            [3.6 * b.speed for b in bounds],
            "k:",
            lw=1.0,
            label="adhesion maximum",
        )
        ax.set_xscale("log")
        ax.set(xlabel="creepage s0 [-]", ylabel="speed v [km/h]", title=f"{rail} rail")
        ax.legend(fontsize=7)
        _adhesion_curves(axes[1, k], result, rail, bounds)
    return fig


def _adhesion_curves(ax, result: StabilityMap, rail: str, bounds) -> None:
    from ..studies.conditions import operating_model

    law = operating_model(result.model, rail).creep_law
    load = result.model.operating_point.wheel_load
    s = np.geomspace(result.dataset["creepage"].values[0], result.dataset["creepage"].values[-1], 300)
    picks = bounds[:: max(1, len(bounds) // 5)]
    for b in picks:
        mu = np.asarray(law.coefficient(s, b.speed, load))
        (line,) = ax.plot(s, mu, lw=1.0, label=f"{3.6 * b.speed:.0f} km/h")
        if np.isfinite(b.creepage):
            ax.plot(b.creepage, law.coefficient(b.creepage, b.speed, load), "o", color=line.get_color())
    ax.set_xscale("log")
    ax.set(xlabel="creepage s [-]", ylabel="adhesion coefficient mu [-]", title="onset of instability (o)")
    ax.legend(fontsize=7)
    ax.grid(alpha=0.3)


def plot_sweep_map(ds: xr.Dataset, variable: str = "max_real_part_hz"):
    """A 2-D map of a per-point variable over the first two grid axes (others at their first value)."""
    grid = [d for d in ds[variable].dims if d not in ("mode", "harmonic")]
    data = ds[variable]
    for extra in [d for d in data.dims if d not in grid[:2]]:
        data = data.isel({extra: 0})
    fig, ax = plt.subplots(figsize=(6.5, 4.5), layout="constrained")
    if len(grid) >= 2:
        mesh = ax.pcolormesh(ds[grid[1]].values, ds[grid[0]].values, data.values, shading="auto")
        fig.colorbar(mesh, ax=ax, label=f"{variable} [{ds[variable].attrs.get('units', '')}]")
        ax.set(xlabel=grid[1], ylabel=grid[0])
    else:
        ax.plot(ds[grid[0]].values, data.values, "o-")
        ax.set(xlabel=grid[0], ylabel=variable)
    ax.set_title(f"sweep: {variable}")
    return fig


def plot_montecarlo(ds: xr.Dataset, modes: int = 12):
    """Histograms of the gear-force amplitudes per harmonic and box plots of the damped frequencies."""
    fig, (top, bottom) = plt.subplots(2, 1, figsize=(8.0, 7.0), layout="constrained")
    for k, f in enumerate(ds["harmonic_hz"].values):
        top.hist(ds["gear_force_amplitude_n"].isel(harmonic=k).values, bins=30, alpha=0.5, label=f"{f:g} Hz")
    top.set(xlabel="gear force amplitude [N]", ylabel="samples", title="Gear-force amplitudes")
    top.legend(fontsize=7)
    beta = ds["beta_hz"].isel(mode=slice(0, modes)).values
    bottom.boxplot([b[b > 0] if np.any(b > 0) else [0.0] for b in beta.T], showfliers=False)
    for f in ds["harmonic_hz"].values:
        bottom.axhline(f, ls="--", lw=0.7, color="tab:red")
    bottom.set(xlabel="mode", ylabel="damped frequency [Hz]", title="Natural frequencies (harmonics dashed)")
    return fig
