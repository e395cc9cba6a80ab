"""`impswitch reproduce --quick`: every figure, its data, the certificates and the report."""

from __future__ import annotations

import csv
from pathlib import Path

import pytest

from analysis.cli import main

FIGURES = ["fig02_ellipses", "fig03_ellipses", "fig04_quadrant_switching", "fig05_force", "fig06_force",
           "fig09_force", "fig10_allow", "fig11_skip", "fig12_readjust_paper", "fig12_readjust_midpoint",
           "fig13_force", "fig14_rebound_mmax", "fig15_rebound_mmin", "fig16_rebound_ffmin", "fig17_rebound_ffmax",
           "sliding_phase_plane", "certified_decay", "fig08_noise"]


# ``report_dir``: one ``reproduce --quick`` for the session (tests/conftest.py)


@pytest.mark.parametrize("name", FIGURES)
def test_every_figure_and_its_data_are_written(report_dir: Path, name: str) -> None:
    png, data = report_dir / f"{name}.png", report_dir / f"{name}.csv"
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and png.stat().st_size > 10_000
    with data.open() as fh:
        rows = list(csv.reader(fh))
    assert len(rows) > 10 and all(rows[0])


def test_report_pages_and_certificates(report_dir: Path) -> None:
    md = (report_dir / "report.md").read_text()
    html = (report_dir / "report.html").read_text()
    assert "## The paper's claims" in md and "| verdict |" in md
    for verdict in ("confirmed", "contradicted", "refined"):
        assert f"| {verdict} |" in md
    assert html.count("data:image/png;base64,") >= len(FIGURES)  # self-contained
    assert "src='fig" not in html and 'src="fig' not in html
    for cert in ("paper_mass.json", "feedforward_band.json"):
        assert (report_dir / "certificates" / cert).stat().st_size > 500
    assert (report_dir / "derivations" / "errata.json").exists()


def test_bad_output_directory_is_refused(tmp_path: Path) -> None:
    f = tmp_path / "a_file"
    f.write_text("x")
    assert main(["reproduce", "--out", str(f)]) == 2


def test_the_manifest_lists_every_file_written(report_dir: Path) -> None:
    """A real run: every file is recorded with its hash, and the early check knows every name."""
    import json

    from analysis.outputs import MANIFEST, reproduce_files, sha256_file

    doc = json.loads((report_dir / MANIFEST).read_text(encoding="utf-8"))
    files = {p.relative_to(report_dir).as_posix() for p in report_dir.rglob("*") if p.is_file()} - {MANIFEST}
    assert doc["command"] == "reproduce" and set(doc["files"]) == files
    for name in files:
        assert doc["files"][name]["sha256"] == sha256_file(report_dir / name)
        assert doc["files"][name]["command"] == "reproduce"
    assert files <= set(reproduce_files(quick=True, pdf=False))
    assert not [p for p in report_dir.iterdir() if p.name.startswith(".impswitch-staging-")]


def test_progress_says_when_a_step_starts_and_when_it_ends() -> None:
    """``reproduce`` used to print nothing for the first 15 s: a line only when a step ended (P10)."""
    import io

    from analysis.report import StepProgress

    stream = io.StringIO()
    tick = StepProgress(2, stream)
    tick.start("derivations")
    assert stream.getvalue().splitlines()[-1].endswith("derivations ...")
    tick("derivations")
    tick.start("sliding")
    lines = stream.getvalue().splitlines()
    assert [line[:7] for line in lines] == ["[ 1/2] ", "[ 1/2] ", "[ 2/2] "]
    assert lines[1].endswith("derivations: done") and lines[2].endswith("sliding ...")
    quiet = StepProgress(2, None)
    quiet.start("x")
    quiet("x")  # no stream: nothing, and no error
