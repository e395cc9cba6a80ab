"""The CLI: exit codes, one-line errors without traceback, JSON output."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

from analysis.cli import main

ROOT = Path(__file__).resolve().parents[2]


def run(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "analysis.cli", *args], capture_output=True, text=True,
                          cwd=ROOT, timeout=120)


def test_sliding_exit_codes_gate_ci() -> None:
    assert main(["sliding", "example:fig06b_mmax20"]) == 0  # mass law: never slides
    assert main(["sliding", "example:fig09b_ffmax1200"]) == 1
    assert main(["sliding", "example:fig11_skip"]) == 0


def test_sliding_json_to_stdout(capsys: pytest.CaptureFixture) -> None:
    assert main(["sliding", "example:fig09c_ffmax2000", "--json", "-"]) == 1
    doc = json.loads(capsys.readouterr().out)
    first = doc["events"][0]
    assert first["kind"] == "switch" and first["surface"] == "v=0"
    assert first["predicted_sliding"] is True and first["filippov_sliding"] is True
    assert doc["sliding"]["t"] == first["t"]


def test_simulate_writes_json_and_plot(tmp_path: Path) -> None:
    out, png = tmp_path / "run.json", tmp_path / "run.png"
    assert main(["simulate", str(ROOT / "examples" / "paper_mass.toml"), "--json", str(out),
                 "--plot", str(png)]) == 0
    doc = json.loads(out.read_text())
    assert len(doc["events"]) > 10 and doc["sliding"] is None
    assert png.stat().st_size > 10_000


@pytest.mark.parametrize("args,needle", [
    (["simulate", "nope.toml"], "scenario file"),
    (["simulate", "example:fig9"], "example"),
    (["frobnicate"], "command: expected one of"),
    (["sliding"], "required"),
    (["simulate", "example:paper_mass", "--json", "/nonexistent-dir/x.json"], "--json"),
])
def test_bad_input_exits_2_with_one_line(args, needle) -> None:
    proc = run(*args)
    assert proc.returncode == 2, proc.stderr
    assert "Traceback" not in proc.stderr
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and needle in lines[0]


def test_certify_exit_codes_and_document(tmp_path: Path) -> None:
    out = tmp_path / "cert.json"
    assert main(["certify", "example:paper_mass", "--sectors", "16", "--json", str(out)]) == 0
    doc = json.loads(out.read_text())
    assert doc["status"] == "certified" and doc["exact_check"]["ok"]
    assert {"coordinates", "lyapunov", "alpha", "exact_rate", "solver", "solver_status", "margins", "cqlf",
            "zeta"} <= set(doc)
    sector = doc["lyapunov"]["sectors"][0]
    assert {"rays", "P", "P_float", "mu", "vertices", "lambda", "mode"} <= set(sector)
    assert main(["certify", "example:fig09b_ffmax1200"]) == 0  # the band certificate
    both = tmp_path / "both.toml"
    text = (ROOT / "examples" / "paper_mass.toml").read_text()
    both.write_text(text + "\n[switching.feedforward]\nmin = 1000.0\nmax = 1200.0\n")
    assert main(["certify", str(both)]) == 0  # both laws: the band certificate with the active mass
    assert main(["certify", "example:fig12_readjust_paper"]) == 3  # a history-dependent ff_max: cannot decide
    assert run("certify", "example:paper_mass", "--sectors", "6").returncode == 2
    proc = run("simulate", "example:paper_mass_robust")
    assert proc.returncode == 2 and "intervals are accepted by `impswitch certify` only" in proc.stderr


def test_invalid_field_in_file_exits_2(tmp_path: Path) -> None:
    text = (ROOT / "examples" / "paper_mass.toml").read_text().replace("mass = 10.0", "masss = 10.0", 1)
    bad = tmp_path / "bad.toml"
    bad.write_text(text)
    proc = run("sliding", str(bad))
    assert proc.returncode == 2
    assert proc.stderr.strip() == ("impswitch: error: impedance.masss: expected one of mass, damping, "
                                   "stiffness, feedforward, got an unknown key (did you mean 'mass'?)")


def test_outputs_never_clobber_a_non_output_file(tmp_path: Path) -> None:
    """A scenario (or any file that is not an earlier output of the kind) is not overwritten
    without --overwrite; an earlier output is; symbolic links are refused."""
    scenario = tmp_path / "mine.toml"
    scenario.write_text((ROOT / "examples" / "paper_mass.toml").read_text())
    before = scenario.read_text()
    proc = run("simulate", "example:paper_mass", "--json", str(scenario))
    assert proc.returncode == 2 and "--overwrite" in proc.stderr and scenario.read_text() == before
    out = tmp_path / "run.json"
    assert main(["simulate", "example:paper_mass", "--json", str(out)]) == 0
    assert main(["simulate", "example:paper_mass", "--json", str(out)]) == 0  # an earlier output: fine
    notes = tmp_path / "notes.json"
    notes.write_text("not json at all")
    assert main(["sliding", "example:paper_mass", "--json", str(notes)]) == 2
    assert main(["sliding", "example:paper_mass", "--json", str(notes), "--overwrite"]) == 0
    link = tmp_path / "link.json"
    link.symlink_to(out)
    assert main(["simulate", "example:paper_mass", "--json", str(link)]) == 2
    png = tmp_path / "fig.png"
    png.write_text("text, not a png")
    assert main(["simulate", "example:paper_mass", "--plot", str(png)]) == 2
    assert main(["design", "--force-ref", "100", "--velocity", "0.05", "--env-stiffness", "1e5",
                 "--scenario", str(scenario)]) == 2
    assert scenario.read_text() == before


# -- P10 habits: --version, examples with descriptions, example:NAME in Python ---------------------
def test_version_is_the_installed_distributions() -> None:
    from importlib.metadata import version

    proc = run("--version")
    assert proc.returncode == 0 and proc.stdout.strip() == f"impswitch {version('impedance-switching')}"


def test_examples_lists_each_example_with_its_description_and_shows_its_toml() -> None:
    from hybrid import example_names

    proc = run("examples")
    lines = proc.stdout.splitlines()
    assert proc.returncode == 0 and len(lines) == len(example_names()) == len(list((ROOT / "examples").glob("*.toml")))
    from hybrid.example_files import example_description

    for line, name in zip(lines, example_names(), strict=True):
        assert line.startswith(f"example:{name} ")
        shown, full = line[len(f"example:{name}"):].strip(), example_description(name)
        # the whole description, or its first sentence: never cut mid-sentence
        assert shown == full or (full.startswith(shown) and shown.endswith((".", ";"))), (shown, full)
    full_task = next(line for line in lines if line.startswith("example:full_task "))
    assert full_task.endswith("impact, force regulation.")  # the first sentence of a paragraph
    shown = run("examples", "--show", "example:paper_mass")
    assert shown.returncode == 0 and shown.stdout == (ROOT / "examples" / "paper_mass.toml").read_text()
    bad = run("examples", "--show", "paper_mas")
    assert bad.returncode == 2 and "did you mean 'paper_mass'?" in bad.stderr and "Traceback" not in bad.stderr


def test_load_scenario_reads_an_embedded_example_by_name() -> None:
    from hybrid import ScenarioError, load_example, load_scenario, load_scenario_box

    by_name = load_scenario("example:paper_mass")
    assert by_name == load_scenario(ROOT / "examples" / "paper_mass.toml") == load_example("paper_mass")
    scenario, box = load_scenario_box("example:paper_mass_robust")
    assert box.stiffness[0] < box.stiffness[1]
    with pytest.raises(ScenarioError, match="example: expected the name of an embedded example"):
        load_scenario("example:nope")


@pytest.mark.parametrize("argv", [["certify"], ["bogus"], ["simulate", "example:paper_mass", "--nope"]])
def test_usage_errors_have_one_prefix(argv: list[str]) -> None:
    """Not ``impswitch: error: impswitch certify: ...`` (P10)."""
    proc = run(*argv)
    assert proc.returncode == 2 and proc.stderr.count("impswitch") == 1, proc.stderr
    assert proc.stderr.startswith("impswitch: error: ") and len(proc.stderr.strip().splitlines()) == 1


FIGURE_MAGIC = {".png": b"\x89PNG\r\n\x1a\n", ".svg": b"<svg", ".pdf": b"%PDF-"}


@pytest.mark.parametrize("suffix", list(FIGURE_MAGIC))
def test_plot_is_written_in_the_format_its_extension_names(tmp_path: Path, suffix: str) -> None:
    """``--plot out.svg`` wrote PNG bytes named .svg (P12): the extension chooses the format."""
    out = tmp_path / f"fig{suffix.upper() if suffix == '.pdf' else suffix}"  # the case of the extension is free
    assert main(["simulate", "example:paper_mass", "--plot", str(out)]) == 0
    data = out.read_bytes()
    head = data[:8] if suffix == ".png" else data[:5] if suffix == ".pdf" else data[:4096]
    assert FIGURE_MAGIC[suffix] in head, head[:80]
    for other, magic in FIGURE_MAGIC.items():
        if other != suffix:
            assert not data.startswith(magic)


@pytest.mark.parametrize("name", ["fig.jpg", "fig.svgz", "noext"])
def test_a_plot_name_without_a_figure_extension_is_refused(tmp_path: Path, name: str,
                                                            capsys: pytest.CaptureFixture) -> None:
    """Any other extension (or none) is bad input: exit 2, one line naming --plot, nothing written;
    never a PNG under a name that says otherwise (P12)."""
    out = tmp_path / name
    assert main(["simulate", "example:paper_mass", "--plot", str(out)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "--plot: expected a file name ending in .png, .svg or .pdf" in err[0], err
    assert list(tmp_path.iterdir()) == []


def test_human_output_has_no_python_reprs() -> None:
    """``events: 26 (26 switch)``, not ``events: 26 {'switch': 26}`` (P10)."""
    proc = run("simulate", "example:fig09b_ffmax1200")
    assert proc.returncode == 0 and proc.stdout.startswith("events: ")
    assert not any(c in proc.stdout for c in "{}'"), proc.stdout


def test_a_mistyped_command_gets_did_you_mean(capsys: pytest.CaptureFixture) -> None:
    """``impswitch slide`` is answered like a mistyped key: one line naming the command, what was expected
    and what was given, with the closest command; exit 2, no usage block."""
    assert main(["slide", "example:paper_mass"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith("impswitch: error: command: expected one of simulate, sliding")
    assert err.rstrip().endswith("got 'slide' (did you mean 'sliding'?)"), err
    assert main(["verfy"]) == 2 and "(did you mean 'verify'?)" in capsys.readouterr().err
    assert main(["qqqq"]) == 2
    far = capsys.readouterr().err
    assert "got 'qqqq'" in far and "did you mean" not in far and far.count("\n") == 1
