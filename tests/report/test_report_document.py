"""``locodrive report`` (issues 6, 14): content, summary, agreement with the commands, browser and PDF
checks, atomicity.

References are the commands themselves (the report and its summary must hold the same numbers as
``locodrive modal``, ``locodrive response`` and the report's own stability data), a real headless
browser (Debian's chromium, installed by ``make test``) and pypdf for the PDF.
"""

from __future__ import annotations

import csv
import json
import re
import shutil
import subprocess
from html import unescape
from pathlib import Path

import numpy as np
import pytest

import locodrive as ld
from locodrive.cli.main import main
from locodrive.modelfile import builtin_text, model_from_toml
from locodrive.report import build as report_build
from locodrive.report import write as report_write
from locodrive.report import write_report

CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")
SECTIONS = (
    "Model summary",
    "Operating point",
    "Modal table (Tab. 3)",
    "Gearing deformation per mode (Fig. 6)",
    "Forced response to the torque pulsations",
    "Resonances and modal contributions",
    "Campbell diagram over the operating range",
    "Stability map",
    "Transient loads: motor short circuit and adhesion limit",
    "Validation against the paper's Tab. 3",
    "Reproducibility",
)


def _replace(text: str, old: str, new: str) -> str:
    assert text.count(old) == 1, old
    return text.replace(old, new)


def variant_text() -> str:
    """A 109E variant with worn wheels (r = 585 mm, parameters.md sec. 1) and a stiffer disc clutch."""
    text = builtin_text()
    text = _replace(
        text, 'wheel_radius = { value = 625, unit = "mm"', 'wheel_radius = { value = 585, unit = "mm"'
    )
    start = text.index("[disc_clutch]")
    head, tail = text[:start], text[start:]
    line = tail.splitlines()[1]
    assert line.startswith("stiffness")
    tail = tail.replace(
        line, 'stiffness = { value = 1e6, unit = "N m/rad", tag = "E", source = "stiffer clutch variant" }', 1
    )
    return head + tail


@pytest.fixture(scope="module")
def builtin_report(tmp_path_factory):
    folder = tmp_path_factory.mktemp("builtin") / "report"
    code = main(["report", "-o", str(folder)])
    assert code == 0
    return folder


@pytest.fixture(scope="module")
def variant_report(tmp_path_factory):
    base = tmp_path_factory.mktemp("variant")
    model_file = base / "worn.toml"
    model_file.write_text(variant_text(), encoding="utf-8")
    folder = base / "report"
    with pytest.MonkeyPatch.context() as patch:  # its numbers are what it is for: one mode-shape figure
        patch.setattr(report_build, "SHAPE_MODES", 1)  # (the built-in report has them all)
        assert main(["report", "--model", str(model_file), "-o", str(folder), "--no-studies"]) == 0
    return folder, model_file


def test_report_files_exist(builtin_report):
    assert (builtin_report / "report.html").stat().st_size > 10_000
    assert (builtin_report / "report.pdf").read_bytes().startswith(b"%PDF")
    for name in (
        "modes.csv",
        "modes.json",
        "parameters.csv",
        "validation.csv",
        "operating_point.json",
        "campbell_crossings.csv",
        "stability_boundaries.csv",
    ):
        assert (builtin_report / "data" / name).exists(), name
    for name in ("fig7_gear_force_amplitudes", "frf_gear_force", "campbell", "stability_map", "mode_shape_2"):
        assert (builtin_report / "figures" / f"{name}.svg").read_text().startswith("<?xml"), name
    assert not list(builtin_report.parent.glob(".*.part"))


def test_sections_in_the_issue_order(builtin_report):
    html = unescape((builtin_report / "report.html").read_text(encoding="utf-8"))
    positions = [html.index(f"{i}. {title}") for i, title in enumerate(SECTIONS, 1)]
    assert positions == sorted(positions)
    assert html.index('<section id="summary">') < html.index("<nav>") < positions[0]


def _summary_html(folder: Path) -> str:
    html = (folder / "report.html").read_text(encoding="utf-8")
    start = html.index('<section id="summary">')
    return unescape(html[start : html.index("</section>", start)])


def _boundaries(folder: Path) -> list[dict]:
    with (folder / "data" / "stability_boundaries.csv").open() as handle:
        return list(csv.DictReader(handle))


def test_summary_states_the_stability_margin_of_the_stability_data(builtin_report):
    """The margin is the map's boundary (model's creep law, operating speed) over the operating s0."""
    summary = _summary_html(builtin_report)
    op = json.loads((builtin_report / "data" / "operating_point.json").read_text())
    row = next(
        r
        for r in _boundaries(builtin_report)
        if r["rail"] == "model" and float(r["speed [km/h]"]) == pytest.approx(op["speed_kmh"])
    )
    boundary = float(row["unstable from s0"])
    margin = re.search(r"Stability margin: ([0-9.]+) x\. At ([0-9.]+) km/h .* s0 = ([0-9.]+) ", summary)
    assert margin, summary[:600]
    assert float(margin.group(1)) == pytest.approx(boundary / op["creepage"], abs=0.06)
    assert float(margin.group(2)) == pytest.approx(op["speed_kmh"])
    assert float(margin.group(3)) == pytest.approx(boundary, rel=1e-3)
    assert "checked over s0 = 0.0005-0.2 and 50-200 km/h" in summary


def test_summary_states_the_stability_of_locodrive_modal(builtin_report, capsys):
    assert main(["modal", "--format", "json"]) == 0
    stable = json.loads(capsys.readouterr().out)["stable"]
    words = "is stable" if stable else "is UNSTABLE"
    assert f"At the operating point the linearized drive {words}" in _summary_html(builtin_report)


def test_summary_verdicts_are_those_of_the_response_record(builtin_report):
    """One row per harmonic, with the amplitude and the verdict class of ``locodrive response``."""
    summary = _summary_html(builtin_report)
    record = json.loads((builtin_report / "data" / "response_s0_0.002.json").read_text())
    rows = re.findall(r"<tr><td>([0-9.]+)</td>(.*?)</tr>", summary)
    harmonics = [h for h in record["harmonics"]]
    # the harmonics of the operating point (m f_c + n f_1) are printed to the summary's digits
    printed = [h["f_hz"] for h in harmonics]
    verdict_rows = [
        (f, cells) for f, cells in rows if any(float(f) == pytest.approx(x, rel=1e-6) for x in printed)
    ]
    assert len(verdict_rows) == len(harmonics)
    for (f, cells), h in zip(verdict_rows, harmonics, strict=True):
        cells = re.findall(r"<td>(.*?)</td>", cells)
        assert float(f) == pytest.approx(h["f_hz"], rel=1e-6)
        assert float(cells[3]) == pytest.approx(h["gear_force_amplitude_n"], rel=5e-3)
        assert cells[-1].startswith(h["category"])
        assert ("RESONANT" in h["verdict"]) == (h["category"] == "resonant")
    label = ld.drive_system(ld.builtin_model()).damping_label  # the analysed system names its damping
    assert f"Damping: modal values, verdicts and loads use {label};" in summary
    assert "model file sha256" in summary
    assert "Tab. 3 validation:" in summary


def test_modal_table_holds_the_numbers_of_locodrive_modal(builtin_report, capsys):
    assert main(["modal", "--format", "json"]) == 0
    command = json.loads(capsys.readouterr().out)["modes"]
    report = json.loads((builtin_report / "data" / "modes.json").read_text())
    assert [m["f_conservative_hz"] for m in report] == [m["f_conservative_hz"] for m in command]
    assert [m["alpha_hz"] for m in report] == [m["alpha_hz"] for m in command]
    assert [m["characteristic"] for m in report] == [m["characteristic"] for m in command]


def test_response_tables_hold_the_numbers_of_locodrive_response(builtin_report, capsys):
    assert main(["response", "--s0", "0.002", "0.005", "--format", "json"]) == 0
    command = json.loads(capsys.readouterr().out)["results"]
    for result in command:
        report = json.loads(
            (builtin_report / "data" / f"response_s0_{result['creepage']:g}.json").read_text()
        )
        assert [h["gear_force_amplitude_n"] for h in report["harmonics"]] == [
            h["gear_force_amplitude_n"] for h in result["harmonics"]
        ]
        assert report["gear_force_n"] == result["gear_force_n"]


def test_second_model_file_gives_its_own_numbers(variant_report, builtin_report, capsys):
    folder, model_file = variant_report
    assert main(["modal", "--model", str(model_file), "--format", "json"]) == 0
    command = json.loads(capsys.readouterr().out)
    report = json.loads((folder / "data" / "modes.json").read_text())
    assert [m["f_conservative_hz"] for m in report] == [m["f_conservative_hz"] for m in command["modes"]]
    base = json.loads((builtin_report / "data" / "modes.json").read_text())
    assert report[1]["f_conservative_hz"] > 1.2 * base[1]["f_conservative_hz"]  # stiffer clutch mode
    op = json.loads((folder / "data" / "operating_point.json").read_text())
    assert op["rotor_speed_rad_s"] == pytest.approx(
        ld.operating_state(model_from_toml(variant_text())).rotor_speed
    )
    assert "585" in (folder / "data" / "parameters.csv").read_text()


def test_existing_report_replaced_only_when_complete(tmp_path, monkeypatch, plain_report):
    folder = tmp_path / "report"
    folder.mkdir()
    (folder / "report.html").write_text("old report")
    report = plain_report

    def broken(_report):
        raise RuntimeError("interrupted while writing the PDF")

    import locodrive.report.pdf as pdf

    monkeypatch.setattr(pdf, "render_pdf", broken)
    with pytest.raises(RuntimeError):
        write_report(report, folder)
    assert (folder / "report.html").read_text() == "old report"
    assert not list(tmp_path.glob(".*.part"))
    assert not list(tmp_path.glob(".*.old"))
    monkeypatch.undo()
    write_report(report, folder)
    assert (folder / "report.html").read_text().startswith("<!DOCTYPE html>")
    assert report_write.PDF_NAME == "report.pdf"


def _squeezed(text: str) -> str:
    return re.sub(r"\s+", "", text)


def test_pdf_title_page_summary_and_every_table_column(builtin_report):
    """Typeset PDF: the summary on the title page, every column heading of every table in the text,
    the validation table on a landscape page with the mode characteristics (issue 14)."""
    pypdf = pytest.importorskip("pypdf")
    reader = pypdf.PdfReader(str(builtin_report / "report.pdf"))
    first = reader.pages[0].extract_text()
    for words in ("Skoda 109E", "Summary", "Stability margin:"):
        assert words in first
    assert reader.metadata.title.startswith("Skoda 109E")
    text = _squeezed("".join(page.extract_text() for page in reader.pages))
    for i, title in enumerate(SECTIONS, 1):
        assert _squeezed(f"{i}. {title}") in text, title
    html = unescape((builtin_report / "report.html").read_text(encoding="utf-8"))
    headings = set(re.findall(r"<th>(.*?)</th>", html))
    assert len(headings) > 30
    missing = [h for h in headings if _squeezed(h) not in text]
    assert not missing
    validation = next(p for p in reader.pages if "Tab. 3 side by side" in p.extract_text())
    assert validation.mediabox.width > validation.mediabox.height  # landscape
    modes = json.loads((builtin_report / "data" / "modes.json").read_text())
    assert _squeezed(modes[1]["characteristic"])[:60] in _squeezed(validation.extract_text())
    fonts = str(reader.pages[0]["/Resources"])
    assert "/Font" in fonts


def test_pdf_falls_back_to_plain_pages_without_typst(monkeypatch, capsys, plain_report):
    import locodrive.report.pdf as pdf

    def missing(_report):
        raise ImportError("No module named 'typst'")

    monkeypatch.setattr(pdf, "typeset_pdf", missing)
    data = pdf.render_pdf(plain_report)
    assert data.startswith(b"%PDF")
    assert "writing the plain matplotlib PDF instead" in capsys.readouterr().err
    pypdf = pytest.importorskip("pypdf")
    import io

    first = pypdf.PdfReader(io.BytesIO(data)).pages[0].extract_text()
    assert "Stability margin: not checked" in first


def _chromium(*args: str, cwd: Path) -> subprocess.CompletedProcess:
    flags = [
        "--headless",
        "--no-sandbox",
        "--disable-gpu",
        "--disable-quic",
        "--no-first-run",
        "--disable-background-networking",
        "--disable-component-update",
        "--disable-sync",
        f"--user-data-dir={cwd / 'profile'}",
    ]
    return subprocess.run([CHROMIUM, *flags, *args], capture_output=True, text=True, timeout=120, cwd=cwd)


INTERACTIVE = (
    *(f"mode_shape_{k}" for k in range(2, 8)),
    "frf_gear_force",
    "fig7_gear_force_amplitudes",
    "campbell",
    "stability_map",
)


@pytest.mark.skipif(CHROMIUM is None, reason="chromium not installed (make test installs Debian's chromium)")
def test_html_renders_in_a_real_browser(builtin_report, tmp_path):
    """Every static figure decodes, every interactive one is drawn by plotly.js, no script error."""
    url = (builtin_report / "report.html").as_uri()
    run = _chromium("--enable-logging=stderr", "--virtual-time-budget=20000", "--dump-dom", url, cwd=tmp_path)
    dom = run.stdout
    assert 'data-figures="ok"' in dom, dom[-2000:]
    assert "data-errors" not in dom
    assert f'data-interactive="drawn:{len(INTERACTIVE)}/{len(INTERACTIVE)}"' in dom
    for name in INTERACTIVE:
        assert re.search(rf'<div class="plot[^"]*js-plotly-plot[^"]*" id="fig-{name}"', dom) or re.search(
            rf'id="fig-{name}"[^>]*class="[^"]*js-plotly-plot', dom
        ), name
    figures = len(list((builtin_report / "figures").glob("*.svg")))
    assert f'data-figure-count="{figures}"' in dom
    console_errors = [line for line in run.stderr.splitlines() if "CONSOLE" in line and "rror" in line]
    assert not console_errors, console_errors


@pytest.mark.skipif(CHROMIUM is None, reason="chromium not installed (make test installs Debian's chromium)")
def test_summary_screenshot_has_the_expected_structure(builtin_report, tmp_path):
    """The summary box is the first thing on the page, its frame where the DOM puts it (not pixels)."""
    import matplotlib.image as mpimg

    url = (builtin_report / "report.html").as_uri()
    dom = _chromium("--virtual-time-budget=20000", "--window-size=1280,1400", "--dump-dom", url, cwd=tmp_path)
    box = re.search(r'data-summary-box="([0-9.]+),([0-9.]+),([0-9.]+),([0-9.]+)"', dom.stdout)
    assert box, dom.stdout[-1500:]
    left, top, width, height = (float(v) for v in box.groups())
    assert top < 160
    assert width > 900
    assert 300 < height < 1400
    rows = re.search(r'data-summary-rows="([0-9]+)"', dom.stdout)
    record = json.loads((builtin_report / "data" / "response_s0_0.002.json").read_text())
    assert int(rows.group(1)) == len(record["harmonics"])
    shot = tmp_path / "summary.png"
    _chromium(
        f"--screenshot={shot}",
        "--window-size=1280,1400",
        "--force-device-scale-factor=1",
        "--virtual-time-budget=20000",
        url,
        cwd=tmp_path,
    )
    image = mpimg.imread(shot)[..., :3]
    frame = np.array([0x44, 0x44, 0x66]) / 255  # border colour of #summary in the style sheet

    def is_frame(y: int, x: int) -> bool:
        return bool(np.all(np.abs(image[y, x] - frame) < 0.08))

    x_mid, y_mid = int(left + width / 2), int(top + height / 2)
    assert is_frame(int(top) + 1, x_mid), "top edge of the summary frame"
    assert is_frame(y_mid, int(left) + 1), "left edge of the summary frame"
    inside = image[int(top) + 10 : int(top + height) - 10, int(left) + 10 : int(left + width) - 10]
    assert np.mean(np.all(inside > 0.9, axis=-1)) > 0.5  # light background with text, not a blank page
    assert np.mean(np.all(inside < 0.3, axis=-1)) > 0.01  # and there is text in it
    shutil.copy(shot, builtin_report / "screenshot.png")


def test_transient_section_holds_the_loads_of_locodrive_simulate(builtin_report, capsys):
    """Issue 11: the report's short-circuit and adhesion-limit loads are those of the simulate command."""
    html = (builtin_report / "report.html").read_text(encoding="utf-8")
    assert "Transient loads: motor short circuit and adhesion limit" in html
    for scenario in ("short-circuit", "adhesion-limit"):
        assert main(["simulate", scenario, "--no-progress", "--format", "json"]) == 0
        command = json.loads(capsys.readouterr().out)
        report = json.loads((builtin_report / "data" / f"transient_{scenario}.json").read_text())
        assert report["damping"] == command["damping"]
        for key in ("gear_force_n", "clutch_torque_n_m", "axle_torque_n_m"):
            assert report["peaks"][key]["min"] == pytest.approx(command["peaks"][key]["min"], rel=1e-12)
            assert report["peaks"][key]["max"] == pytest.approx(command["peaks"][key]["max"], rel=1e-12)
    # the short circuit raises the gear force above its steady traction level (the run starts there)
    short = json.loads((builtin_report / "data" / "transient_short-circuit.json").read_text())
    assert abs(short["peaks"]["gear_force_n"]["min"]) > abs(short["peaks"]["gear_force_n"]["max"])
