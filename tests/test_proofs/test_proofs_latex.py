"""Rendering: errata.json structure and determinism, the LaTeX, the PDF, the derive command,
and a guard against string parsing in :mod:`proofs`."""

from __future__ import annotations

import argparse
import json
import os
import re
import shutil
import time
from pathlib import Path

import pytest

import proofs
from proofs.compare import Verdict
from proofs.errors import LatexError
from proofs.latex import claim_counts, compile_pdf, render_tex, write_outputs
from proofs.verdicts import check_all

ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="module")
def report() -> proofs.Report:
    return check_all()


@pytest.fixture(scope="module")
def written(tmp_path_factory: pytest.TempPathFactory, report: proofs.Report) -> tuple[Path, float]:
    out = tmp_path_factory.mktemp("derive")
    start = time.perf_counter()
    write_outputs(out, pdf=False)  # a full run: verdicts recomputed
    return out, time.perf_counter() - start


def test_errata_structure(written: tuple[Path, float]) -> None:
    doc = json.loads((written[0] / "errata.json").read_text(encoding="utf-8"))
    assert list(doc) == ["equations", "claims", "counts"]
    numbers = [e["number"] for e in doc["equations"]]
    assert numbers == sorted(numbers) == list(range(1, 71))
    for entry in doc["equations"]:
        assert list(entry) == ["number", "verdict", "category", "printed", "derived", "note"]
        assert isinstance(entry["number"], int)
        assert entry["verdict"] in {"verified", "differs", "not_checkable"}
        assert (entry["category"] in {"notation", "mathematical"}) == (entry["verdict"] == "differs")
        assert isinstance(entry["printed"], str) and entry["printed"]
        assert isinstance(entry["derived"], str) and isinstance(entry["note"], str)
        if entry["verdict"] == "differs":
            assert entry["derived"] and "Counterexample" in entry["note"]
    by_number = {e["number"]: e for e in doc["equations"]}
    assert by_number[31]["verdict"] == "differs" and "x^2 - x_\\infty" in by_number[31]["printed"]
    assert by_number[13]["category"] == "notation" and by_number[19]["category"] == "mathematical"
    for claim in doc["claims"]:
        assert list(claim) == ["id", "equations", "verdict", "statement", "derived", "note", "scope", "reason"]
        assert claim["verdict"] in {"confirmed", "contradicted", "refined", "not_checkable", "editorial"}
        assert bool(claim["reason"]) == (claim["verdict"] in {"not_checkable", "editorial"})
        assert claim["scope"] in {"general", "paper values"}
        assert all(isinstance(n, int) for n in claim["equations"])
    counts = doc["counts"]  # the counts are those of the entries
    for word in ("verified", "differs", "not_checkable"):
        assert counts["equations"][word] == sum(e["verdict"] == word for e in doc["equations"])
    for word in ("notation", "mathematical"):
        assert counts["equations"][word] == sum(e["category"] == word for e in doc["equations"])
    assert counts["equations"]["notation"] + counts["equations"]["mathematical"] == counts["equations"]["differs"]
    for word in ("confirmed", "contradicted", "refined", "not_checkable", "editorial"):
        assert counts["claims"][word] == sum(c["verdict"] == word for c in doc["claims"])


def test_outputs_are_deterministic(written: tuple[Path, float], tmp_path: Path) -> None:
    out, _ = written
    write_outputs(tmp_path, pdf=False)
    for name in ("errata.json", "derivations.tex"):
        assert (tmp_path / name).read_bytes() == (out / name).read_bytes(), name


def test_write_outputs_is_fast_enough(written: tuple[Path, float]) -> None:
    assert written[1] < 30.0


def test_tex_separates_notation_slips_and_counts_every_claim_word(report: proofs.Report) -> None:
    tex = render_tex(report)
    assert "mathematical errata" in tex and "notation slips" in tex
    assert "Equation (13): differs (notation)" in tex and "Equation (19): differs (mathematical)" in tex
    assert "editorial" in tex and "at the paper" in tex
    for word, count in claim_counts(report).items():
        assert f"{count} {word.replace('_', ' ')}" in tex


def test_tex_is_article_with_amsmath_only(report: proofs.Report) -> None:
    tex = render_tex(report)
    assert tex.startswith("\\documentclass[a4paper,10pt]{article}")
    assert re.findall(r"\\usepackage(?:\[[^]]*\])?\{([^}]*)\}", tex) == ["amsmath"]
    for n in (19, 31, 38, 70):
        assert f"\\tag{{{n}}}" in tex
    assert tex.count("\\begin{equation}") == tex.count("\\end{equation}")
    assert "\\end{document}" in tex


def test_missing_pdflatex_is_reported(
    tmp_path: Path, report: proofs.Report, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setattr(shutil, "which", lambda name: None)
    result = write_outputs(tmp_path, pdf=True, report=report)
    assert result.pdf is None and result.pdf_message == "pdflatex not found: PDF skipped"
    assert (tmp_path / "errata.json").exists() and (tmp_path / "derivations.tex").exists()


def test_out_dir_must_not_be_a_file(tmp_path: Path, report: proofs.Report) -> None:
    target = tmp_path / "afile"
    target.write_text("x")
    with pytest.raises(NotADirectoryError, match="out_dir"):
        write_outputs(target, pdf=False, report=report)


def _need_pdflatex() -> None:
    if shutil.which("pdflatex") is None:
        if os.environ.get("CI") == "true":
            pytest.fail("pdflatex not found on PATH, but CI=true: CI must install texlive-latex-base")
        pytest.skip("pdflatex not found on PATH: install texlive-latex-base to compile derivations.tex")


def test_tex_compiles_to_pdf(tmp_path: Path, report: proofs.Report) -> None:
    _need_pdflatex()
    pdf = compile_pdf(render_tex(report), tmp_path / "derivations.pdf")
    assert pdf.read_bytes().startswith(b"%PDF")


def test_failed_compile_reports_the_first_error_line(tmp_path: Path) -> None:
    _need_pdflatex()
    broken = "\\documentclass{article}\\begin{document}\\undefinedmacro\\end{document}\n"
    with pytest.raises(LatexError, match="! Undefined control sequence"):
        compile_pdf(broken, tmp_path / "x.pdf")
    assert not (tmp_path / "x.pdf").exists()


def test_derive_command(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], report: proofs.Report, monkeypatch: pytest.MonkeyPatch
) -> None:
    from analysis.derive_cmd import add_derive_parser

    monkeypatch.setattr(proofs, "write_outputs", lambda out, pdf: write_outputs(out, pdf=pdf, report=report))
    parser = argparse.ArgumentParser(prog="impswitch")
    add_derive_parser(parser.add_subparsers(dest="command", required=True))
    args = parser.parse_args(["derive", "--out", str(tmp_path / "new"), "--no-pdf"])
    assert args.func(args) == 0
    out = capsys.readouterr().out
    n = {v: len(report.numbers(v)) for v in Verdict}
    maths, notation = (report.numbers(Verdict.DIFFERS, c) for c in ("mathematical", "notation"))
    assert len(maths) + len(notation) == n[Verdict.DIFFERS]
    summary = (f"{n[Verdict.VERIFIED]} verified, {n[Verdict.DIFFERS]} differ ({len(maths)} mathematical, "
               f"{len(notation)} notation), {n[Verdict.NOT_CHECKABLE]} not checkable")
    assert summary in out
    assert "mathematical errata: " + ", ".join(f"({k})" for k in maths) in out
    assert ", ".join(f"({k})" for k in report.numbers(Verdict.DIFFERS)) in out
    assert "PDF not requested" in out
    assert (tmp_path / "new" / "errata.json").exists()


def test_derive_command_rejects_a_file(tmp_path: Path) -> None:
    from analysis.cli import UsageError
    from analysis.derive_cmd import add_derive_parser

    target = tmp_path / "file.txt"
    target.write_text("")
    parser = argparse.ArgumentParser(prog="impswitch")
    add_derive_parser(parser.add_subparsers(dest="command", required=True))
    args = parser.parse_args(["derive", "--out", str(target)])
    with pytest.raises(UsageError, match="--out"):
        args.func(args)


def test_derive_command_requires_out() -> None:
    from analysis.derive_cmd import add_derive_parser

    parser = argparse.ArgumentParser(prog="impswitch", exit_on_error=False)
    add_derive_parser(parser.add_subparsers(dest="command", required=True))
    with pytest.raises((argparse.ArgumentError, SystemExit)):
        parser.parse_args(["derive"])


def test_no_string_parsing_in_proofs() -> None:
    forbidden = ("sympify(", "eval(", "exec(", "parse_expr(")
    hits = []
    for path in sorted((ROOT / "proofs").rglob("*.py")):
        text = path.read_text(encoding="utf-8")
        hits += [f"{path.name}: {word}" for word in forbidden if word in text]
    assert not hits, hits


def test_public_api() -> None:
    for name in ("derive_all", "check_all", "write_outputs", "feedforward_sliding_margin_symbolic"):
        assert name in proofs.__all__ and callable(getattr(proofs, name))
    assert sorted(proofs.__all__) == sorted(set(proofs.__all__))
    assert proofs.__doc__ and proofs.__doc__.startswith("proofs: symbolic derivations")
