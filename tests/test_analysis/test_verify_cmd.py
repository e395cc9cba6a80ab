"""``impswitch verify CERT.json [SCENARIO]``: exit codes, JSON, no solver, the CI story."""

from __future__ import annotations

import copy
import json
import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

from analysis.cli import main

ROOT = Path(__file__).resolve().parents[2]


def run(*args: str, cwd: Path = ROOT) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "analysis.cli", *args], capture_output=True, text=True, cwd=cwd,
                          timeout=120)


@pytest.fixture(scope="module")
def stored(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A certificate committed to a repository, as a CI job would have it."""
    path = tmp_path_factory.mktemp("ci") / "paper_mass.cert.json"
    assert main(["certify", "example:paper_mass", "--sectors", "16", "--json", str(path)]) == 0
    return path


def test_a_stored_certificate_is_verified_with_and_without_its_scenario(stored: Path) -> None:
    proc = run("verify", str(stored))
    assert proc.returncode == 0, proc.stdout + proc.stderr
    assert proc.stdout.startswith("verified: ") and "not covered: solutions with infinitely many events" in proc.stdout
    assert "covers contact loss and re-impact: yes" in proc.stdout  # law (39), K_d = 0, ff > 0 (P13 section 3)
    proc = run("verify", str(stored), "example:paper_mass")
    assert proc.returncode == 0 and "covers SCENARIO example:paper_mass" in proc.stdout


def test_verify_imports_no_solver_and_no_symbolic_algebra(stored: Path) -> None:
    code = ("import sys\nfrom analysis.cli import main\n"
            f"rc = main(['verify', {str(stored)!r}, 'example:paper_mass'])\n"
            "heavy = sorted({m.split('.')[0] for m in sys.modules} & {'cvxpy', 'sympy', 'scipy', 'matplotlib', "
            "'clarabel', 'control'})\nprint(rc, heavy)\n")
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=ROOT, timeout=60)
    assert proc.stdout.strip().splitlines()[-1] == "0 []", proc.stdout + proc.stderr


def test_a_tampered_certificate_exits_1_naming_the_failure(stored: Path, tmp_path: Path) -> None:
    doc = json.loads(stored.read_text())
    bad = copy.deepcopy(doc)
    bad["lyapunov"]["sectors"] = bad["lyapunov"]["sectors"][:4]
    path = tmp_path / "bad.json"
    path.write_text(json.dumps(bad))
    proc = run("verify", str(path))
    assert proc.returncode == 1 and proc.stdout.startswith("NOT verified") and "consecutive" in proc.stdout
    assert "Traceback" not in proc.stderr


def test_a_scenario_that_is_not_covered_exits_3(stored: Path, tmp_path: Path) -> None:
    """A valid certificate of another scenario decides nothing about SCENARIO: exit 3 ("cannot decide"),
    with every differing field; exit 1 is for a document that fails its own re-check."""
    wide = tmp_path / "wide.toml"
    text = (ROOT / "examples" / "paper_mass.toml").read_text()
    wide.write_text(text.replace("stiffness = 1.0e5", "stiffness = [1.0e4, 1.0e6]", 1))
    assert "[1.0e4, 1.0e6]" in wide.read_text()
    proc = run("verify", str(stored), str(wide))
    assert proc.returncode == 3 and "SCENARIO" in proc.stdout and "normalised damping" in proc.stdout
    assert proc.stdout.startswith("cannot decide: the certificate is valid; it does not cover")
    proc = run("verify", str(stored), "example:fig09b_ffmax1200")
    assert proc.returncode == 3 and "feedforward-band" in proc.stdout


@pytest.mark.parametrize("content,needle", [
    (None, "No such file"),
    (b"{not json", "invalid JSON"),
    (b"\xff\xfe\x00", "UTF-8"),
    (b"[1, 2, 3]", "expected a certificate document"),
    (b'{"format": "impswitch-certificate/1", "kind": "magic"}', "kind: expected one of"),
    (b'{"kind": "piecewise-quadratic"}', "format: expected 'impswitch-certificate/1', got no format field"),
    (b'{"format": "impswitch-certificate/2", "kind": "piecewise-quadratic"}',
     "format: expected 'impswitch-certificate/1', got 'impswitch-certificate/2'"),
    (b'{"alpha": "1/2", "sectors": [], "boundaries": [], "continuity": []}', "only its 'lyapunov' part"),
    (b"[" * 100000 + b"]" * 100000, "JSON"),
])
def test_bad_input_exits_2_with_one_line(tmp_path: Path, content: bytes | None, needle: str) -> None:
    path = tmp_path / "cert.json"
    if content is not None:
        path.write_bytes(content)
    proc = run("verify", str(path))
    assert proc.returncode == 2, proc.stdout + proc.stderr
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and needle in lines[0] and "Traceback" not in proc.stderr


def test_json_gives_the_checked_conditions_failures_and_margins(stored: Path, capsys) -> None:
    assert main(["verify", str(stored), "--json", "-"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["verified"] is True and doc["failures"] == []
    # sectors, decrease at two zeta ends, switching rays, continuity rays; contact loss: 5 preconditions,
    # 12 identities, the factor's and the threshold's floats; the force bound from its initial state, rebuilt
    assert doc["checked"] == len(doc["conditions"]) == 16 + 2 * 16 + 4 + 12 + (5 + 12 + 2) + 1
    assert doc["conditions"][-1]["condition"].startswith("force bound rebuilt")
    assert set(doc["margins"]) == {"positive", "decrease", "boundary", "continuity", "energy", "factor"}
    assert all(c["ok"] for c in doc["conditions"])
    assert doc["rate"]["float"] <= json.loads(stored.read_text())["exact_rate"]


def test_certify_exit_codes_distinguish_failed_from_undecided(tmp_path: Path) -> None:
    sampled = tmp_path / "sampled.toml"
    text = (ROOT / "examples" / "paper_mass.toml").read_text()
    sampled.write_text(text.replace("[simulation]", "[simulation]\nsample_rate = 100.0\nrobot_mass = 50.0", 1))
    proc = run("certify", str(sampled), "--sectors", "8")
    assert proc.returncode == 1 and proc.stdout.startswith("infeasible: "), proc.stdout + proc.stderr
    assert "sampled-data loop at 100 Hz" in proc.stdout  # searched (sampled certificate) and not found
    law56 = tmp_path / "law56.toml"
    law56.write_text(re.sub(r"\[switching.mass\][^\n]*\nmin = 10.0\nmax = 20.0",
                            "[switching.feedforward]\nmin = 900.0\nmax = 1000.0", sampled.read_text()))
    proc = run("certify", str(law56))
    assert proc.returncode == 3 and proc.stdout.startswith("cannot decide: no certificate of convergence to the band")
    assert "at 100 Hz it has a period-2 orbit" in proc.stdout  # exact_sampled_band: why no band certificate
    undamped = tmp_path / "undamped.toml"
    undamped.write_text("[impedance]\nmass = 10.0\ndamping = 0.0\nstiffness = 0.0\nfeedforward = 1000.0\n"
                        "[environment]\nstiffness = 1.0e5\ndamping = 0.0\n"
                        "[switching.feedforward]\nmin = 1000.0\nmax = 1000.0\n[simulation]\nduration = 0.5\n")
    proc = run("certify", str(undamped))
    assert proc.returncode == 1 and proc.stdout.startswith("not stable"), proc.stdout + proc.stderr


@pytest.mark.parametrize("command", ["sliding", "simulate"])
def test_a_run_that_cannot_finish_exits_3_not_1(monkeypatch, capsys, command: str) -> None:
    """Exit 1 means "sliding found"; a run failure is "cannot decide" (3), on one line."""
    import importlib

    from hybrid import EventLimitError

    def zeno(scenario, **kwargs):
        raise EventLimitError(100_000, "v=0", 0.25, 1e-12)

    monkeypatch.setattr(importlib.import_module("hybrid.simulate"), "simulate", zeno)
    assert main([command, "example:fig09b_ffmax1200"]) == 3
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("impswitch: cannot decide: the run failed:") and "v=0" in err[0]


@pytest.mark.parametrize("content,needle", [
    (b'{"kind": "piecewise-quadratic", "kind": "feedforward-band"}', "twice"),
    (b'{"m_min": ' + b"1" * 5000 + b"}", "JSON"),
    (b'{"alpha": NaN, "kind": "piecewise-quadratic"}', "finite"),
])
def test_ambiguous_json_is_not_a_document(tmp_path: Path, content: bytes, needle: str) -> None:
    path = tmp_path / "cert.json"
    path.write_bytes(content)
    proc = run("verify", str(path))
    lines = proc.stderr.strip().splitlines()
    assert proc.returncode == 2 and len(lines) == 1 and needle in lines[0], proc.stderr


def test_a_closed_stdout_is_cannot_decide_not_bad_input(stored: Path, monkeypatch) -> None:
    class Closed:
        def write(self, text: str) -> int:
            raise BrokenPipeError(32, "Broken pipe")

        def flush(self) -> None:
            raise BrokenPipeError(32, "Broken pipe")

        def fileno(self) -> int:
            return sys.__stdout__.fileno()

    saved = os.dup(sys.__stdout__.fileno())
    monkeypatch.setattr(sys, "stdout", Closed())
    try:
        code = main(["verify", str(stored)])
    finally:
        os.dup2(saved, sys.__stdout__.fileno())
        os.close(saved)
    assert code == 3


@pytest.mark.parametrize("edit", ["min = 10.0\nmax = 20.0", "damping = 10.0"])
def test_extreme_magnitudes_give_one_line_and_a_decision(tmp_path: Path, edit: str) -> None:
    text = (ROOT / "examples" / "paper_mass.toml").read_text()
    new = {"min = 10.0\nmax = 20.0": "min = 1e-300\nmax = 20.0", "damping = 10.0": "damping = 1e300"}[edit]
    path = tmp_path / "x.toml"
    path.write_text(text.replace(edit, new, 1))
    proc = run("certify", str(path), "--sectors", "8")
    assert proc.returncode in (0, 1, 2, 3) and "Traceback" not in proc.stderr, proc.stderr


def test_an_endless_input_is_bad_input_not_a_crash() -> None:
    for args in (["verify", "/dev/zero"], ["simulate", "/dev/zero"]):
        proc = run(*args)
        lines = proc.stderr.strip().splitlines()
        assert proc.returncode == 2 and len(lines) == 1 and "MiB" in lines[0], proc.stderr
