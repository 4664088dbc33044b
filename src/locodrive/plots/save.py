"""Writing figures: PNG and SVG, atomically (no half-written file is left behind).

Used by every plotting command (``--plot DIR``) and by the report (:mod:`locodrive.report.sections`).
"""

from __future__ import annotations

from pathlib import Path

from ..errors import ModelError
from ..export.atomic import atomic_write, check_folder_target

#: SVG text stays text (``<text>`` elements, searchable and a third smaller) instead of a path per glyph,
#: which took a quarter of each figure's SVG rendering (measured on the report's mode shapes).
SVG_TEXT = {"svg.fonttype": "none"}


def save_figure(fig, folder: str | Path, stem: str, formats: tuple[str, ...] = ("png", "svg")) -> list[Path]:
    """Save ``fig`` as ``folder/stem.png`` and ``.svg``; returns the paths.

    Raises
    ------
    ModelError
        Naming ``--plot`` if the folder cannot be created or written.
    """
    import matplotlib
    import matplotlib.pyplot as plt

    folder = check_folder_target(folder, "--plot")
    try:
        folder.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        plt.close(fig)
        raise ModelError("--plot", str(folder), f"a folder that can be created ({exc.strerror})") from None
    paths = []
    try:
        for fmt in formats:
            path = folder / f"{stem}.{fmt}"
            with atomic_write(path, field="--plot") as handle, matplotlib.rc_context(SVG_TEXT):
                fig.savefig(handle, format=fmt, dpi=150)
            paths.append(path)
    finally:
        plt.close(fig)
    return paths


def figure_bytes(fig, fmt: str = "png", dpi: int = 110, close: bool = True) -> bytes:
    """The figure rendered to bytes (PNG or SVG), then closed."""
    import io

    import matplotlib
    import matplotlib.pyplot as plt

    buffer = io.BytesIO()
    with matplotlib.rc_context(SVG_TEXT):
        fig.savefig(buffer, format=fmt, dpi=dpi)
    if close:
        plt.close(fig)
    return buffer.getvalue()
