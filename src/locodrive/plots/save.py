"""Writing figures: PNG and SVG, atomically (no half-written file is left behind)."""

from __future__ import annotations

from pathlib import Path

from ..export.atomic import atomic_write


def save_figure(fig, folder: str | Path, stem: str, formats: tuple[str, ...] = ("png", "svg")) -> list[Path]:
    """Save ``fig`` as ``folder/stem.png`` and ``.svg``; returns the paths."""
    import matplotlib.pyplot as plt

    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    paths = []
    for fmt in formats:
        path = folder / f"{stem}.{fmt}"
        with atomic_write(path) as handle:
            fig.savefig(handle, format=fmt, dpi=150)
        paths.append(path)
    plt.close(fig)
    return paths


def figure_bytes(fig, fmt: str = "png", dpi: int = 110, close: bool = True) -> bytes:
    """The figure rendered to bytes (PNG or SVG), then closed."""
    import io

    import matplotlib.pyplot as plt

    buffer = io.BytesIO()
    fig.savefig(buffer, format=fmt, dpi=dpi)
    if close:
        plt.close(fig)
    return buffer.getvalue()
