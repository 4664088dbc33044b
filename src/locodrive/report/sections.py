"""The content of the drive assessment report, section by section (issue 6 item 2).

Each builder takes the computed results and returns a :class:`~.document.Section`; the numbers come from
the same record functions as the CLI commands (:mod:`locodrive.export.records`), so report and commands
agree to the last digit.  Figures come from :mod:`locodrive.plots`.
"""

from __future__ import annotations

import csv
import io
from dataclasses import dataclass
from typing import Any

from ..analysis.frf import FrequencyResponse
from ..analysis.modal import ModalResult
from ..calibration.paths import locate
from ..drive.system import DriveSystem
from ..export import strict_json
from ..modelfile import parse_toml, text_hash
from ..reference import TAB3
from .document import Figure, Section, Table


@dataclass(frozen=True, slots=True)
class CreepageResult:
    """Response record (as ``locodrive response`` writes it) of one creepage."""

    creepage: float
    record: dict[str, Any]


def figure(fig, name: str, caption: str, interactive: dict | None = None) -> Figure:
    """Render a matplotlib figure into a report figure (PNG and SVG), optionally with a Plotly version.

    The layout engine runs for the first rendering only; the PNG reuses its positions (a third of the
    PNG's rendering time).
    """
    from ..plots.save import figure_bytes

    svg = figure_bytes(fig, "svg", close=False).decode("utf-8")
    fig.set_layout_engine("none")
    return Figure(name=name, caption=caption, png=figure_bytes(fig, "png"), svg=svg, interactive=interactive)


def csv_text(columns: tuple[str, ...], rows: list[tuple]) -> str:
    """CSV text of a table."""
    out = io.StringIO()
    writer = csv.writer(out, lineterminator="\n")
    writer.writerow(columns)
    writer.writerows(rows)
    return out.getvalue()


def _written(entry: Any) -> str:
    if isinstance(entry, dict) and "value" in entry:
        unit = entry.get("unit")
        return f"{entry['value']}" + (f" {unit}" if unit else "")
    return str(entry)


def model_section(drive: DriveSystem, data_files: dict[str, str]) -> Section:
    """Subsystems, coordinates, and every value with its unit and source."""
    model = drive.model
    counts: dict[str, int] = {}
    for d in drive.system.dofs:
        counts[d.subsystem] = counts.get(d.subsystem, 0) + 1
    groups: dict[str, int] = {}
    for c in drive.system.components:
        groups[c.group] = groups.get(c.group, 0) + 1
    doc = parse_toml(model.source_text) if model.source_text else {}
    rows = []
    for path, prov in model.provenance.items():
        try:
            loc = locate(doc, path)[0]
            written = _written(loc.table[loc.key])
        except Exception:
            written = "?"
        extra = f" [prior {prov.prior}, bounds {prov.bounds}; {prov.note}]" if prov.note else ""
        rows.append((path, written, prov.tag, prov.source + extra))
    columns = ("TOML path", "value as written", "tag", "source / reasoning")
    data_files["parameters.csv"] = csv_text(columns, rows)
    paragraphs = (
        f"{model.name}. {model.description}",
        f"{len(drive.system.dofs)} generalized coordinates in the order of the paper's Tab. 1: "
        + ", ".join(f"{k.replace('_', ' ')} {v}" for k, v in counts.items())
        + ".",
        "Components: " + ", ".join(f"{k} ({v})" for k, v in groups.items()) + ".",
        f"Gear ratio i = {model.gear_ratio:.4f}; wheel radius r = {model.wheel_radius:.4f} m; creep law "
        f"{getattr(model.creep_law, 'name', type(model.creep_law).__name__)}. Tags: S public source, "
        "D derived, E estimate, T tuned (calibrated), P fixed by the paper.",
        f"Pulsation source: {model.excitation.describe()}.",
    )
    table = Table("Model parameters", columns, tuple(rows), "parameters.csv")
    return Section("Model summary", paragraphs, (table,))


def operating_section(op: dict[str, Any], data_files: dict[str, str]) -> Section:
    """The operating point and what follows from it."""
    data_files["operating_point.json"] = strict_json.dumps(op, indent=1)
    rows = tuple((k, f"{v:.6g}") for k, v in op.items())
    return Section(
        "Operating point",
        (
            "Rotor speed from the vehicle speed, wheel radius and gear ratio; adhesion from the creep law; "
            "adhesion damping b = (d mu / d s) N0 r^2 / v per wheel (paper eqs. 18-21, erratum 4).",
        ),
        (
            Table(
                "Operating point and derived quantities (SI unless named)",
                ("quantity", "value"),
                rows,
                "operating_point.json",
            ),
        ),
    )


def modal_section(
    result: ModalResult,
    drive: DriveSystem,
    modes: list[dict],
    shapes: int,
    data_files: dict[str, str],
    damping: str = "",
) -> Section:
    """Tab. 3 with mode-shape figures of the first elastic modes."""
    from ..plots.drive_shape import drive_shape
    from ..plots.interactive import mode_shape_spec
    from ..plots.modeshape import plot_mode_shape

    marked = any("stability" in m for m in modes)  # per-mode verdict, when the records carry it
    columns = (
        "v",
        "f_v [Hz]",
        "lambda_v = alpha ± i beta [Hz]",
        "D_v",
        "d_n (Fig. 6)",
        *(("stability",) if marked else ()),
        "characteristic",
    )
    rows = tuple(
        (
            str(m["index"]),
            f"{m['f_conservative_hz']:.2f}",
            f"{m['alpha_hz']:.4g} ± i{m['beta_hz']:.5g}",
            f"{m['damping_factor']:.3g}",
            f"{m['gear_deformation']:.4g}",
            *((m.get("stability", ""),) if marked else ()),
            m["characteristic"],
        )
        for m in modes
    )
    data_files["modes.json"] = strict_json.dumps(modes, indent=1)
    data_files["modes.csv"] = csv_text(
        ("index", "f_conservative_hz", "alpha_hz", "beta_hz", "damping_factor", "characteristic"),
        [
            (
                m["index"],
                m["f_conservative_hz"],
                m["alpha_hz"],
                m["beta_hz"],
                m["damping_factor"],
                m["characteristic"],
            )
            for m in modes
        ],
    )
    figures = tuple(
        figure(
            plot_mode_shape(result, drive, k),
            f"mode_shape_{k}",
            f"Mode {k} ({result.modes[k - 1].f_conservative_hz:.2f} Hz) on the drive train: rotor on its "
            "bearings in the stator (deflections) and the torsional chain to the wheelset (torsion as "
            "displacement at the wheel tread), all in mm with the mode scaled to 1 mm; energy shares beside "
            "(interactive: play one period of the vibration, or step through its phase)",
            mode_shape_spec(drive_shape(result, drive, k)),
        )
        for k in range(2, 2 + shapes)
    )
    return Section(
        "Modal table (Tab. 3)",
        (
            "Conservative model (17) and damped gyroscopic model (23), modes paired by shape (mass-weighted "
            "MAC). Eigenvalues lambda / 2 pi in Hz; D = -alpha / |lambda|.",
        ),
        (Table("Modal values", columns, rows, "modes.csv"),),
        figures,
        damping,
    )


def gearing_section(result: ModalResult, count: int, damping: str = "") -> Section:
    """Fig. 6: gearing deformation per mode."""

    rows = tuple(
        (
            str(m.index),
            f"{m.f_conservative_hz:.2f}",
            f"{m.gear_deformation:.4g}",
            "" if m.gear_strain_share is None else f"{100 * m.gear_strain_share:.3g} %",
        )
        for m in result.first(count)
    )
    return Section(
        "Gearing deformation per mode (Fig. 6)",
        (
            "Mesh deformation d_n = delta^T phi of each mass-normalized mode and the share of the mode's "
            "strain energy stored in the mesh.",
        ),
        (Table("Dynamic gearing deformation", ("mode", "f [Hz]", "d_n", "mesh strain share"), rows),),
        (figure(result.plot(count), "fig6_gearing_deformation", "Dynamic gearing deformation per mode"),),
        damping,
    )


def _harmonics_at(source: dict | None) -> str:
    """Where the harmonics of a response record were evaluated (f_c, f_1), for captions."""
    if source is None or source.get("carrier_hz") is None:
        return "fixed harmonics"
    return f"harmonics at f_c = {source['carrier_hz']:.6g} Hz, f_1 = {source['supply_hz']:.6g} Hz"


def frf_figure(frf: FrequencyResponse, modal: ModalResult) -> Figure:
    """The gear-force FRF with the harmonics and the natural frequencies marked (static and interactive)."""
    from ..plots.interactive import frf_spec

    return figure(
        frf.plot(),
        "frf_gear_force",
        "Gear-mesh force per unit air-gap torque over frequency at the operating point; excitation "
        "harmonics (red) and damped natural frequencies (grey) marked: which harmonic meets which mode",
        frf_spec(frf, modal),
    )


def response_section(
    results: list[CreepageResult],
    data_files: dict[str, str],
    frf: Figure | None = None,
    damping: str = "",
) -> Section:
    """Fig. 7, Fig. 8, bearing forces and clutch torques."""
    from ..plots.interactive import amplitudes_spec
    from ..plots.response import plot_harmonic_amplitudes, plot_time_course

    tables = []
    for r in results:
        rec = r.record
        data_files[f"response_s0_{r.creepage:g}.json"] = strict_json.dumps(rec, indent=1)
        rows = tuple(
            (f"{h['f_hz']:g}", f"{h['gear_force_amplitude_n']:.4g}", f"{h['gear_force_phase_rad']:.4f}")
            for h in rec["harmonics"]
        )
        tables.append(
            Table(
                f"Gear-mesh force per harmonic, s0 = {r.creepage:g} "
                f"(nominal torque {rec['nominal_torque_n_m']:.5g} N m, {rec['nominal_torque_kind']}; "
                f"{_harmonics_at(rec.get('excitation'))})",
                ("f_k [Hz]", "|F_G| [N]", "phase [rad]"),
                rows,
                f"response_s0_{r.creepage:g}.json",
            )
        )
        force_rows = []
        for comp, parts in rec["coupling_forces"].items():
            for label, v in parts.items():
                force_rows.append((comp, label, " / ".join(f"{a:.3g}" for a in v["amplitude"])))
        tables.append(
            Table(
                f"Bearing forces [N] and clutch torques [N m] per harmonic, s0 = {r.creepage:g}",
                ("coupling", "component", "amplitudes per harmonic"),
                tuple(force_rows),
            )
        )
    freqs = [h["f_hz"] for h in results[0].record["harmonics"]]
    amps = {
        f"s0 = {r.creepage:g}": [h["gear_force_amplitude_n"] for h in r.record["harmonics"]] for r in results
    }
    series = {f"s0 = {r.creepage:g}": r.record["gear_force_n"] for r in results}
    figures = (
        *((frf,) if frf is not None else ()),
        figure(
            plot_harmonic_amplitudes(freqs, amps),
            "fig7_gear_force_amplitudes",
            "Amplitudes of the gear-mesh force per harmonic, grouped by creepage (Fig. 7)",
            amplitudes_spec(freqs, amps),
        ),
        figure(
            plot_time_course(results[0].record["t_s"], series),
            "fig8_gear_force_time_course",
            "Time course of the gear-mesh force (Fig. 8)",
        ),
    )
    return Section(
        "Forced response to the torque pulsations",
        (
            "Steady response (paper eqs. 22, 26-28) by a direct solve of the dynamic stiffness; the motor's "
            "pulsation harmonics act on the packet of sheets with the reaction on the stator.",
        ),
        tuple(tables),
        figures,
        damping,
    )


def resonance_section(results: list[CreepageResult], damping: str = "") -> Section:
    """Modes near each harmonic, their shares of the gear force, and a verdict."""
    tables = []
    for r in results:
        rows = []
        for h in r.record["harmonics"]:
            near = (
                "; ".join(
                    f"mode {c['mode']} ({c['f_damped_hz']:.0f} Hz, {c['distance_percent']:+.1f} %, "
                    f"{100 * c['share']:.0f} %)"
                    for c in h["modes_in_band"]
                )
                or "none"
            )
            largest = "; ".join(
                f"mode {c['mode']} ({100 * c['share']:.0f} %)" for c in h["largest_contributions"]
            )
            rows.append((f"{h['f_hz']:g}", near, largest, h["verdict"]))
        tables.append(
            Table(
                f"Resonances, s0 = {r.creepage:g}",
                ("f_k [Hz]", "modes within band (distance, share)", "largest contributions", "verdict"),
                tuple(rows),
            )
        )
    return Section(
        "Resonances and modal contributions",
        (
            "Each mode's share is |c_j| / |F_G| of its exact contribution to the gear force (all damped "
            "roots, nothing truncated). Contributions of different modes partly cancel, so shares can "
            "exceed 100 %.",
        ),
        tuple(tables),
        damping=damping,
    )


def tab3_rows(result: ModalResult, calibrated: bool) -> list[dict[str, Any]]:
    """Tab. 3 of the paper row by row with the model mode paired by description (not by order).

    One dict per paper row: ``index``, ``paper_f_hz``, ``model_mode``, ``model_f_hz``,
    ``difference_percent``, ``f_is`` ("fitted" where the model was calibrated, else "predicted"), the
    damped eigenvalues and damping factors of both, both characteristics and ``description_match``.
    Used by the validation section and the summary's one-line status.
    """
    from ..calibration.tab3 import tab3_pairing

    paired, scores = tab3_pairing(result)
    rows = []
    for paper, j, score in zip(TAB3, paired, scores, strict=True):
        mode = result.modes[int(j)]
        f_paper = paper.f_conservative_hz
        rows.append(
            {
                "index": paper.index,
                "paper_f_hz": f_paper,
                "model_mode": mode.index,
                "model_f_hz": mode.f_conservative_hz,
                "difference_percent": 100 * (mode.f_conservative_hz - f_paper) / f_paper if f_paper else 0.0,
                "f_is": "fitted" if calibrated and f_paper > 0 else "predicted",
                "paper_alpha_hz": paper.alpha_hz,
                "paper_beta_hz": paper.beta_hz,
                "model_alpha_hz": mode.alpha_hz,
                "model_beta_hz": mode.beta_hz,
                "paper_damping_factor": paper.damping_factor,
                "model_damping_factor": mode.damping_factor,
                "paper_characteristic": paper.characteristic,
                "model_characteristic": mode.characteristic,
                "description_match": float(score),
            }
        )
    return rows


def validation_section(rows: list[dict[str, Any]], data_files: dict[str, str], damping: str = "") -> Section:
    """Tab. 3 of the paper side by side with the model (rows from :func:`tab3_rows`)."""
    cells = tuple(
        (
            str(r["index"]),
            f"{r['paper_f_hz']:.2f}",
            f"{r['model_mode']}",
            f"{r['model_f_hz']:.2f}",
            f"{r['difference_percent']:+.2f} %",
            r["f_is"],
            f"{r['paper_alpha_hz']:.3g} ± i{r['paper_beta_hz']:.4g}",
            f"{r['model_alpha_hz']:.3g} ± i{r['model_beta_hz']:.4g}",
            f"{r['paper_damping_factor']:.3g}",
            f"{r['model_damping_factor']:.3g}",
            r["paper_characteristic"],
            f"{r['model_characteristic']} (match {100 * r['description_match']:.0f} %)",
        )
        for r in rows
    )
    columns = (
        "v",
        "paper f [Hz]",
        "model mode",
        "model f [Hz]",
        "difference",
        "f is",
        "paper lambda [Hz]",
        "model lambda [Hz]",
        "paper D",
        "model D",
        "paper characteristic",
        "model characteristic",
    )
    keys = [k for k in rows[0] if not k.endswith("characteristic")] if rows else []
    data_files["validation.csv"] = csv_text(tuple(keys), [tuple(r[k] for k in keys) for r in rows])
    return Section(
        "Validation against the paper's Tab. 3",
        (
            "Each row of Tab. 3 is paired with the model mode whose energy distribution best fits the "
            "paper's description (calibration/data/tab3_conservative.toml). Where the model was calibrated "
            "to Tab. 3 (parameter table: tag T), all ten conservative frequencies are fitted, and so are the "
            "damped roots of rows 2 and 5 under the paper's damping (adhesion and motor only); the other "
            "damped eigenvalues and damping factors are predictions and depend on the damping this table "
            "used (stated with it). docs/validation.md gives each row's character, the rows the fit does not "
            "reproduce (in frequency or in character) and why, and what remains uncertain.",
        ),
        (Table("Tab. 3 side by side", columns, cells, "validation.csv"),),
        damping=damping,
    )


def reproducibility_section(
    model_text: str, command: str, versions: dict[str, str], when: str, model_file: str = ""
) -> Section:
    """Versions, the exact command, the model file and its hash."""
    head = (
        ("command", command),
        ("model file", model_file or "built-in"),
        ("model file sha256", text_hash(model_text)),
        ("date (UTC)", when),
    )
    rows = (*head, *versions.items())
    return Section(
        "Reproducibility",
        ("Run the same command with the same versions to reproduce this report.",),
        (Table("Provenance of this report", ("item", "value"), rows),),
    )
