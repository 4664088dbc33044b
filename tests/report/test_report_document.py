"""``locodrive report`` (issue 6): content, agreement with the commands, browser and PDF checks, atomicity.

References are the commands themselves (the report must hold the same numbers as ``locodrive modal``
and ``locodrive response``), a real headless browser (Debian's chromium, installed by ``make test``)
and pypdf for the PDF.
"""

from __future__ import annotations

import json
import shutil
import subprocess
from html import unescape
from pathlib import Path

import pytest

import locodrive as ld
from locodrive.cli.main import main
from locodrive.modelfile import builtin_text, model_from_toml
from locodrive.report import build_report, write_report
from locodrive.report import write as report_write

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
    assert (builtin_report / "figures" / "fig7_gear_force_amplitudes.svg").read_text().startswith("<?xml")
    assert not list(builtin_report.parent.glob(".*.part"))


def test_sections_in_the_issue_order(builtin_report):
    html = unescape((builtin_report / "report.html").read_text(encoding="utf-8"))
    positions = [html.index(f"{i}. {title}") for i, title in enumerate(SECTIONS, 1)]
    assert positions == sorted(positions)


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


def test_existing_report_replaced_only_when_complete(tmp_path, monkeypatch):
    folder = tmp_path / "report"
    folder.mkdir()
    (folder / "report.html").write_text("old report")
    report = build_report(ld.builtin_model())

    def broken(_report):
        raise RuntimeError("interrupted while writing the PDF")

    import locodrive.plots.pdf as pdf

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


def test_pdf_has_the_expected_pages(builtin_report):
    pypdf = pytest.importorskip("pypdf")
    reader = pypdf.PdfReader(str(builtin_report / "report.pdf"))
    figures = len(list((builtin_report / "figures").glob("*.svg")))
    assert len(reader.pages) >= 1 + len(SECTIONS) + figures
    first = reader.pages[0].extract_text()
    assert "Skoda 109E" in first
    assert "Validation against the paper" in first
    assert reader.metadata.title.startswith("Skoda 109E")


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


@pytest.mark.skipif(CHROMIUM is None, reason="chromium not installed (make test installs Debian's chromium)")
def test_html_renders_in_a_real_browser(builtin_report, tmp_path):
    url = (builtin_report / "report.html").as_uri()
    dom = _chromium("--virtual-time-budget=10000", "--dump-dom", url, cwd=tmp_path).stdout
    assert 'data-figures="ok"' in dom, dom[-2000:]
    assert "data-errors" not in dom
    figures = len(list((builtin_report / "figures").glob("*.svg")))
    assert f'data-figure-count="{figures}"' in dom
    shot = tmp_path / "report.png"
    _chromium(f"--screenshot={shot}", "--window-size=1280,4000", url, cwd=tmp_path)
    assert shot.exists()
    assert shot.stat().st_size > 50_000
    shutil.copy(shot, builtin_report / "screenshot.png")
