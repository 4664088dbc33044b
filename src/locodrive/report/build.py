"""Building the drive assessment: run every analysis once and assemble the sections (issues 6 and 14).

:func:`build_report` takes a model, an operating point and the creepages to compare, runs the modal
analysis, the pulsation response at each creepage, the resonance report, the gear-force FRF and (when
available) the operating-range studies, and returns a :class:`~.document.Report` whose summary
(:mod:`.summary`) is assembled from those same results.  ``progress`` is called with a short text before
each step (the CLI prints it).
"""

from __future__ import annotations

import dataclasses
import datetime as _dt
import platform
from collections.abc import Callable, Sequence
from contextlib import nullcontext
from dataclasses import dataclass
from importlib import metadata
from typing import TYPE_CHECKING

from threadpoolctl import threadpool_limits

from .. import __version__
from ..analysis.frf import gear_force_frf
from ..analysis.modal import modal_analysis
from ..analysis.resonance import resonance_report
from ..analysis.response import harmonic_response, pulsation_excitation, time_grid
from ..drive.model import DriveModel, OperatingPoint
from ..drive.system import drive_structure, drive_system
from ..export.records import modal_records, operating_point_record, response_record, stability_record
from ..modelfile import text_hash
from .background import PendingStudies, run_studies, start_studies
from .document import Report, Section
from .sections import (
    CreepageResult,
    frf_figure,
    gearing_section,
    modal_section,
    model_section,
    operating_section,
    reproducibility_section,
    resonance_section,
    response_section,
    tab3_rows,
    validation_section,
)
from .summary import ModelFile, stability_margin, summary_section, validation_sentence

if TYPE_CHECKING:
    from ..studies.stability import StabilityMap

#: Number of modes in the modal table and the gearing-deformation figure.
TABLE_MODES = 10
#: Number of elastic modes whose shapes are drawn.
SHAPE_MODES = 6
#: Name of the built-in model file in the summary.
BUILTIN_FILE = "locodrive/modelfile/data/skoda_109e.toml"


def _versions() -> dict[str, str]:
    out = {"locodrive": __version__, "python": platform.python_version()}
    for package in ("numpy", "scipy", "matplotlib", "xarray"):
        try:
            out[package] = metadata.version(package)
        except metadata.PackageNotFoundError:
            out[package] = "not installed"
    out["platform"] = platform.platform()
    return out


def _calibrated(model: DriveModel) -> bool:
    return any("calibrated" in p.note for p in model.provenance.values())


@dataclass(frozen=True, slots=True)
class StudyResults:
    """What the operating-range studies add: their sections and the stability map (or None)."""

    sections: tuple[Section, ...]
    stability: StabilityMap | None = None
    damping: str = ""


@dataclass(frozen=True, slots=True)
class StudySplit:
    """Operating-range studies in two halves: one for the second process, one for this process.

    Each is called as ``studies(model, data_files, point=...)`` and returns :class:`StudyResults`; the
    report shows the foreground's sections first.  This process runs the foreground after its own
    analyses, while the background half runs in the second process (:mod:`.background`).
    """

    background: Callable[..., StudyResults]
    foreground: Callable[..., StudyResults]


def merged_studies(first: StudyResults, second: StudyResults) -> StudyResults:
    """Two halves' results as one: the sections in order; the second's stability map and damping first."""
    return StudyResults(
        first.sections + second.sections,
        first.stability if second.stability is None else second.stability,
        second.damping or first.damping,
    )


def build_report(
    model: DriveModel,
    point: OperatingPoint | None = None,
    creepages: Sequence[float] | None = None,
    command: str = "",
    progress: Callable[[str], None] = lambda _: None,
    studies: Callable[..., StudyResults] | StudySplit | None = None,
    model_file: str = "",
    parallel: bool = False,
) -> Report:
    """Run the analyses and assemble the report.

    Parameters
    ----------
    model : DriveModel
    point : OperatingPoint, optional
        Defaults to the model's operating point.
    creepages : sequence of float, optional
        Creepages compared in the forced response (default: the point's and 0.005, as Fig. 7); the
        first is the operating creepage of the summary.
    command : str
        The command line, recorded for reproducibility.
    progress : callable
        Receives a short text before each step.
    studies : callable or StudySplit, optional
        ``studies(model, data_files, point=...)`` adds operating-range sections (Campbell diagram,
        stability map) and the stability map the summary takes its margin from; a :class:`StudySplit`
        runs its background half in the second process and its foreground half here.
    model_file : str
        Path of the model file (shown with its sha256); default: the built-in file.
    parallel : bool
        Run the studies in a second, spawned process meanwhile (:mod:`.background`; same results either
        way).  A script that sets it needs the ``if __name__ == "__main__":`` guard; the CLI sets it.
    """
    point = model.operating_point if point is None else point
    creepages = (
        list(creepages) if creepages else [point.creepage, *([0.005] if point.creepage != 0.005 else [])]
    )
    point = dataclasses.replace(point, creepage=creepages[0])
    background, foreground = (
        (studies.background, studies.foreground) if isinstance(studies, StudySplit) else (studies, None)
    )
    pending = None if background is None else start_studies(background, model, point, parallel)
    # two processes on the cores: one BLAS thread each (small dense problems, threads only contend)
    threads = threadpool_limits(limits=1) if pending is not None and pending.future else nullcontext()
    try:
        with threads:
            return _build(model, point, creepages, command, progress, pending, model_file, foreground)
    except BaseException:
        if pending is not None:
            pending.cancel()
        raise


def _build(
    model: DriveModel,
    point: OperatingPoint,
    creepages: list[float],
    command: str,
    progress: Callable[[str], None],
    pending: PendingStudies | None,
    model_file: str,
    foreground: Callable[..., StudyResults] | None = None,
) -> Report:
    data_files: dict[str, str] = {}
    progress("model and operating point")
    structure = drive_structure(model)
    drive = drive_system(structure, point)
    damping = drive.damping_label  # the analysed system states its damping; every section repeats it
    sections = [
        model_section(drive, data_files),
        operating_section(operating_point_record(drive.state), data_files),
    ]
    progress("modal analysis")
    modal = modal_analysis(drive)
    sections.append(
        modal_section(modal, drive, modal_records(modal, TABLE_MODES), SHAPE_MODES, data_files, damping)
    )
    sections.append(gearing_section(modal, TABLE_MODES, damping))
    results, responses = [], []
    frf = None
    for s0 in creepages:
        progress(f"forced response at s0 = {s0:g}")
        at = (
            drive
            if s0 == point.creepage
            else drive_system(structure, dataclasses.replace(point, creepage=s0))
        )
        responses.append((s0, at, harmonic_response(at, pulsation_excitation(at))))
    # one time grid for all creepages (the harmonics move slightly with s0 through the rotor speed)
    times = time_grid([max(float(r.frequencies_hz.max()) for _, _, r in responses)])
    for s0, at, response in responses:
        resonances = resonance_report(response, modal if at is drive else modal_analysis(at))
        record = response_record(response, resonances, times)
        record = {"creepage": s0, "operating_point": operating_point_record(at.state), **record}
        results.append(CreepageResult(creepage=s0, record=record))
        if at is drive:
            progress("gear-force FRF")
            frf = gear_force_frf(drive, modal=response.modal)
    mesh_force = model.mesh.normal_force(drive.state.motor_torque)
    sections.append(response_section(results, data_files, frf_figure(frf, modal) if frf else None, damping))
    sections.append(resonance_section(results, damping))
    extra = StudyResults(sections=())
    if foreground is not None:
        progress("operating-range studies (this process)")
        extra = run_studies(foreground, model, point, data_files)
    if pending is not None:
        progress("operating-range studies")
        extra = merged_studies(extra, pending.result(data_files))
    sections += extra.sections
    progress("validation against Tab. 3")
    calibrated = _calibrated(model)
    tab3 = tab3_rows(modal, calibrated)
    sections.append(validation_section(tab3, data_files, damping))
    when = _dt.datetime.now(_dt.UTC).strftime("%Y-%m-%d %H:%M:%S")
    sections.append(reproducibility_section(model.source_text, command, _versions(), when, model_file))
    summary = summary_section(
        model_name=model.name,
        model_file=ModelFile(model_file or f"built-in ({BUILTIN_FILE})", text_hash(model.source_text)),
        operating=operating_point_record(drive.state),
        record=results[0].record,
        mesh_force=mesh_force,
        margin=None
        if extra.stability is None
        else stability_margin(extra.stability, point.creepage, point.speed),
        stability=stability_record(modal),
        flank=drive.flank_label,
        validation=validation_sentence(tab3, calibrated),
        damping=damping,
        study_damping=extra.damping or damping,
    )
    subtitle = (
        f"Dynamic assessment at s0 = {point.creepage:g}, v = {point.speed * 3.6:g} km/h, "
        f"N0 = {point.wheel_load:g} N; generated by locodrive {__version__} on {when} UTC"
    )
    return Report(
        title=f"{model.name}: drive assessment",
        subtitle=subtitle,
        sections=tuple(sections),
        data_files=data_files,
        summary=summary,
    )
