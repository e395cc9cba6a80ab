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
from proofs.symbolic.compare import Verdict
from proofs.symbolic.errors import LatexError
from proofs.symbolic.latex import claim_counts, compile_pdf, prose, render_tex, write_outputs
from proofs.symbolic.texlayout import escape
from proofs.symbolic.verdicts import check_all

ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="module")
def report() -> proofs.Report:
    return check_all()


@pytest.fixture(scope="module")
def written(tmp_path_factory: pytest.TempPathFactory, report: proofs.Report) -> tuple[Path, float]:
    out = tmp_path_factory.mktemp("derive")
    from hybrid.warmup import warm_up

    warm_up()  # the engine's one-off compilation (or cache load) is not the derivations' time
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
        if os.environ.get("CI"):
            pytest.fail(f"pdflatex not found on PATH, but CI={os.environ['CI']}: CI must install texlive-latex-base")
        pytest.skip("pdflatex not found on PATH: install texlive-latex-base to compile derivations.tex")


@pytest.fixture(scope="module")
def compiled(tmp_path_factory: pytest.TempPathFactory, report: proofs.Report) -> tuple[Path, str]:
    """derivations.pdf of the full report, and the pdflatex log of its last run."""
    _need_pdflatex()
    out = tmp_path_factory.mktemp("pdf")
    pdf = compile_pdf(render_tex(report), out / "derivations.pdf", log=out / "derivations.log")
    return pdf, (out / "derivations.log").read_text(encoding="latin-1")


OVERFULL = re.compile(r"Overfull \\hbox \((\d+(?:\.\d+)?)pt too wide\)([^\n]*)")
MAX_OVERFULL_PT = 10.0


def overfull(log: str, limit: float = MAX_OVERFULL_PT) -> list[str]:
    """The ``Overfull \\hbox`` warnings of a pdflatex log wider than ``limit`` pt."""
    return [m.group(0) for m in OVERFULL.finditer(log) if float(m.group(1)) > limit]


def test_tex_compiles_to_pdf(compiled: tuple[Path, str]) -> None:
    assert compiled[0].read_bytes().startswith(b"%PDF")


def test_no_line_runs_off_the_page(compiled: tuple[Path, str]) -> None:
    """Every formula, note and heading of derivations.pdf fits the text width (10 pt of slack)."""
    log = compiled[1]
    assert "Output written on derivations.pdf" in log  # the log of the run that wrote the PDF
    assert not overfull(log), "\n".join(overfull(log))


def test_overfull_check_catches_a_line_off_the_page(tmp_path: Path) -> None:
    """The check above can fail: the log of the PDF before the line breaking (eq. (17) unbroken, 178 pt
    too wide), and a display that is too wide, compiled as derivations.pdf is."""
    before = ("Overfull \\hbox (177.58858pt too wide) detected at line 142\n"
              "Overfull \\hbox (22.52313pt too wide) in paragraph at lines 389--391\n"
              "Overfull \\hbox (3.63419pt too wide) in paragraph at lines 857--858\n")
    assert [w.split(")")[0] for w in overfull(before)] == ["Overfull \\hbox (177.58858pt too wide",
                                                            "Overfull \\hbox (22.52313pt too wide"]
    _need_pdflatex()
    wide = " + ".join(f"K_{{{k}}} x^{{{k}}}" for k in range(40))
    tex = ("\\documentclass[a4paper,10pt]{article}\\usepackage{amsmath}\\begin{document}\n"
           f"\\begin{{equation}}\n{wide}\n\\end{{equation}}\n\\end{{document}}\n")
    compile_pdf(tex, tmp_path / "x.pdf", log=tmp_path / "x.log")
    assert overfull((tmp_path / "x.log").read_text(encoding="latin-1"))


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

    monkeypatch.setattr(proofs, "write_outputs",
                        lambda out, pdf, progress=None: write_outputs(out, pdf=pdf, report=report, progress=progress))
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
SYMBOLS_AS_TEXT = re.compile(r"\\_|\\\^\{\}|\\textbackslash|\b[A-Za-z]d?dot\b")
"""What a symbol looks like when it was escaped as text: ``K\\_e``, ``J\\^{}T``, ``xdot``."""


def outside_math(tex: str) -> str:
    """``tex`` without its displays and its inline math (the text that is set as text)."""
    body = tex[tex.index(r"\begin{document}"):] if r"\begin{document}" in tex else tex
    body = re.sub(r"\\begin\{(equation\*?)\}.*?\\end\{\1\}", " ", body, flags=re.S)
    return re.sub(r"\$[^$]*\$", " ", body)


def symbols_as_text(tex: str) -> list[str]:
    """Places outside math where a symbol is written as escaped text."""
    text = outside_math(tex)
    return [text[max(0, m.start() - 30):m.end() + 30] for m in SYMBOLS_AS_TEXT.finditer(text)]


def test_the_scan_finds_symbols_written_as_text() -> None:
    """The check of the PDF's prose can fail: the old rendering (escape) is caught."""
    old = escape("f = K_e (x - x_e) + B_e xdot; virtual work gives tau + J^T F.")
    assert len(symbols_as_text(old)) == 5  # K\_e, x\_e, B\_e, xdot, J\^{}T
    assert not symbols_as_text(prose("f = K_e (x - x_e) + B_e xdot; virtual work gives tau + J^T F."))



def test_prose_of_the_tex_sets_symbols_as_math(report: proofs.Report) -> None:
    """No ``K\\_e``, ``xdot`` or ``J\\^{}T`` in the text of derivations.tex: symbols are math there."""
    tex = render_tex(report)
    assert not symbols_as_text(tex), symbols_as_text(tex)[:10]
    assert "$f = K_{e} (x - x_{e}) + B_{e} \\dot{x}$ in contact" in tex


_MARKUP = re.compile(r"\\begin\{split\}|\\end\{split\}|^&\\qquad |^& |\\left\. |\\right\.| \\\\$|^\{\} ", re.M)
_SPACING = re.compile(r"\s+|\\quad|\\qquad|\\[ ,;:]")


def _unbroken(body: str) -> str:
    """A display body with the markup of the line breaking removed (and the spacing, which may
    move to a line end and be dropped there)."""
    while True:
        stripped = _MARKUP.sub("", body)
        if stripped == body:
            return _SPACING.sub("", body)
        body = "\n".join(line.strip() for line in stripped.splitlines())


def _display_before(tex: str, tag: str) -> str:
    end = tex.index(tag)
    start = tex.rindex("\\begin{equation", 0, end)
    return tex[tex.index("\n", start) + 1:end]


def test_each_printed_equation_is_the_checked_one(report: proofs.Report) -> None:
    """The line breaking only cuts: each derived equation of the PDF, its lines joined, is the LaTeX
    of the sympy object that was compared (and each transcription the transcription's LaTeX)."""
    from proofs.symbolic.latex import derived_latex

    tex = render_tex(report)
    assert "\\begin{split}" in _display_before(tex, "\\tag{17}")  # the widest one is broken
    for ev in report.equations:
        if ev.verdict is Verdict.NOT_CHECKABLE:
            assert _unbroken(_display_before(tex, f"\\tag*{{({ev.number})}}")) == _unbroken(ev.printed.latex)
            continue
        shown = _display_before(tex, f"\\tag{{{ev.number}}}")
        assert _unbroken(shown) == _unbroken(derived_latex(ev)), ev.number
        if ev.verdict is Verdict.DIFFERS:
            printed = _display_before(tex, f"\\tag*{{({ev.number}) printed}}")
            assert _unbroken(printed) == _unbroken(ev.printed.latex), ev.number


def _fast_check_all(report: proofs.Report):
    """check_all with the verdicts already computed, calling its progress as often as the real one."""

    def check_all(progress=None):
        for k in range(proofs.symbolic.verdicts.N_STEPS):
            if progress is not None:
                progress(f"step {k}")
        return report

    return check_all


@pytest.mark.parametrize("quiet", [True, False], ids=["quiet", "progress"])
def test_derive_progress_bar_on_stderr(tmp_path: Path, capsys: pytest.CaptureFixture[str], report: proofs.Report,
                                       monkeypatch: pytest.MonkeyPatch, quiet: bool) -> None:
    """`impswitch derive` shows a tqdm bar on stderr over every equation and claim; --quiet none."""
    import analysis.progress
    import proofs.symbolic.latex
    from analysis.cli import main

    monkeypatch.setattr(proofs.symbolic.latex, "check_all", _fast_check_all(report))
    monkeypatch.setattr(analysis.progress, "DELAY", 0.0)  # the fast run would end before the bar's delay
    code = main(["derive", "--out", str(tmp_path / "d"), "--no-pdf", *(["--quiet"] if quiet else [])])
    captured = capsys.readouterr()
    assert code == 0 and "verified" in captured.out
    if quiet:
        assert captured.err == ""
    else:
        total = proofs.output_steps(pdf=False)
        assert total == len(report.equations) + len(report.claims) + 1
        final = captured.err.replace("\r", "\n").strip().splitlines()[-1]
        assert final.startswith("derive: 100%") and f"{total}/{total}" in final, final
        assert "derivations.tex, errata.json" in final
