"""Operating-range sections of the assessment report: Campbell diagram, stability map, transient loads.

Kept small on purpose: a Campbell diagram at the model's creepage over 10-220 km/h and a stability map on
a coarse s0 x v grid for the model's creep law and (for a Polach law) dry and wet rail, at three speeds
and the operating speed, both on the reduced model, without workers, so that the whole report stays
within 15 s.  The summary's stability margin is the boundary of the model's creep law at the operating
speed.  The full studies are the ``campbell`` and ``stability`` commands.

Two halves.  :data:`REPORT_STUDIES` splits them for ``locodrive report``: the stability map and the
transient loads (:func:`range_sections`) run in the report's second process, the Campbell diagram
(:func:`campbell_sections`) in the report's own process after its modal part, so that the two processes
finish together (measured: the second process was the report's long pole by 10 s when it ran all three).
:func:`study_sections` runs all three in one process.  Used by
:func:`locodrive.report.build.build_report` through ``locodrive report``.
"""

from __future__ import annotations

import numpy as np

from ..creep import PolachLaw
from ..drive.model import DriveModel, OperatingPoint
from ..drive.system import damping_label
from ..plots.interactive import campbell_spec, stability_spec
from ..report.build import StudyResults, StudySplit, merged_studies
from ..report.document import Section, Table
from ..report.sections import csv_text, figure
from .campbell import campbell_diagram
from .stability import stability_map

#: Speeds of the report's Campbell diagram [km/h].
CAMPBELL_KMH = np.linspace(10.0, 220.0, 22)
#: Grid of the report's stability map: creepages [-] and speeds [km/h].
STABILITY_S0 = np.geomspace(5e-4, 0.2, 11)
STABILITY_KMH = np.array([50.0, 120.0, 200.0])


def study_sections(
    model: DriveModel, data_files: dict[str, str], point: OperatingPoint | None = None
) -> StudyResults:
    """The Campbell, stability and transient-loads sections of the report, all in this process.

    Parameters
    ----------
    model : DriveModel
    data_files : dict
        Receives the CSV files of the crossings, the boundaries and the transient loads.
    point : OperatingPoint, optional
        Operating point (default: the model's); its speed is added to the stability map.

    Returns
    -------
    StudyResults
        The sections of :func:`campbell_sections` then :func:`range_sections`, and the stability map.
    """
    return merged_studies(
        campbell_sections(model, data_files, point), range_sections(model, data_files, point)
    )


def campbell_sections(
    model: DriveModel, data_files: dict[str, str], point: OperatingPoint | None = None
) -> StudyResults:
    """The Campbell section: damped frequencies over speed at the point's creepage, with crossings.

    The section states the damping of the reduced model it runs on (the model's own, from
    :func:`locodrive.drive.system.damping_label`).
    """
    point = model.operating_point if point is None else point
    damping = f"{damping_label(model)} (reduced modal model)"
    campbell = campbell_diagram(model, CAMPBELL_KMH / 3.6, limit_hz=3000.0, creepage=point.creepage)
    rows = tuple(
        (
            f"{3.6 * c.speed:.1f}",
            str(c.mode),
            c.excitation,
            f"{c.frequency_hz:.1f}",
            f"{c.damping_factor:.3g}",
        )
        for c in campbell.crossings
    )
    columns = ("speed [km/h]", "mode", "excitation", "f [Hz]", "D")
    data_files["campbell_crossings.csv"] = csv_text(columns, list(rows))
    campbell_section = Section(
        "Campbell diagram over the operating range",
        (
            f"Damped natural frequencies at s0 = {campbell.creepage:g} over 10-220 km/h, modes tracked by "
            "shape (MAC between neighbouring speeds), with the excitation lines and their crossings. The "
            "full study with other excitation laws is `locodrive campbell`.",
        ),
        (
            Table(
                "Crossings of tracked modes with excitation lines",
                columns,
                rows[:60],
                "campbell_crossings.csv",
            ),
        ),
        (
            figure(
                campbell.plot(),
                "campbell",
                "Campbell diagram: damped natural frequencies over speed, tracked by shape; excitation "
                "lines dashed, crossings circled (interactive: markers coloured by log10 D, hover for the "
                "mode; the buttons zoom to the range of interest, 0-200 Hz or all modes)",
                campbell_spec(campbell),
            ),
        ),
        damping,
    )
    return StudyResults((campbell_section,), None, damping)


def range_sections(
    model: DriveModel, data_files: dict[str, str], point: OperatingPoint | None = None
) -> StudyResults:
    """The stability map over creepage and speed (and rails) and the transient loads.

    The stability section states the damping of the reduced model; the stability map is returned for the
    summary's margin.
    """
    point = model.operating_point if point is None else point
    damping = f"{damping_label(model)} (reduced modal model)"
    rails = ("model", "dry", "wet") if isinstance(model.creep_law, PolachLaw) else ("model",)
    speeds = np.unique(np.append(STABILITY_KMH / 3.6, point.speed))
    stability = stability_map(
        model, STABILITY_S0, speeds, rails=rails, wheel_load=point.wheel_load, workers=1, progress=False
    )
    rows = tuple(
        (
            b.rail,
            f"{3.6 * b.speed:g}",
            "stable" if np.isnan(b.creepage) else f"{b.creepage:.4g}",
            str(b.mode) if b.mode else "-",
            f"{b.adhesion_maximum_creepage:.4g}",
            f"{b.adhesion_maximum:.3f}",
        )
        for b in stability.boundaries
    )
    columns = ("rail", "speed [km/h]", "unstable from s0", "mode", "s0 at adhesion maximum", "mu max")
    data_files["stability_boundaries.csv"] = csv_text(columns, list(rows))
    stability_section = Section(
        "Stability map",
        (
            "Largest real part of the damped roots over creepage and speed for the model's creep law and "
            "dry and wet rail; beyond the "
            "adhesion maximum the slope of the creep law is negative and the linearized adhesion feeds the "
            "torsional vibration (NOTES erratum 4). Full study: `locodrive stability`.",
        ),
        (Table("Stability boundaries", columns, rows, "stability_boundaries.csv"),),
        (
            figure(
                stability.plot(),
                "stability_map",
                "Stability map: largest real part of the damped roots over creepage and speed, with the "
                "stability boundary (solid) and the adhesion maximum (dotted)",
                stability_spec(stability),
            ),
        ),
        damping,
    )
    from ..simulate.report_section import transient_section  # the time simulations of issue 11

    transient = transient_section(model, data_files)
    return StudyResults((stability_section, transient), stability, damping)


#: The report's split: the range studies in its second process, the Campbell diagram in its own.
REPORT_STUDIES = StudySplit(background=range_sections, foreground=campbell_sections)
