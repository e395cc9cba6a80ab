"""examples/ci/: the shell gate (sliding, certify once, verify every run) and the GitHub Actions
workflow that calls it. The script runs against this checkout's CLI (IMPSWITCH="python -m
analysis.cli", PYTHONPATH pointing here), in a temporary directory."""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
import tomllib
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
CI = ROOT / "examples" / "ci"
GATE = CI / "gate.sh"
WORKFLOW = CI / "github-actions.yml"
SCENARIO = "example:paper_mass"  # no sliding regime (mass law) and certified


def gate(cwd: Path, *args: str) -> subprocess.CompletedProcess:
    if shutil.which("bash") is None:
        pytest.skip("bash is not available")
    env = {**os.environ, "IMPSWITCH": f"{sys.executable} -m analysis.cli",
           "PYTHONPATH": os.pathsep.join(filter(None, [str(ROOT), os.environ.get("PYTHONPATH")]))}
    return subprocess.run(["bash", str(GATE), *args], cwd=cwd, env=env, capture_output=True, text=True, timeout=600)


def test_ci_folder_is_not_an_example_and_is_not_installed() -> None:
    from hybrid.example_files import example_names

    assert GATE.is_file() and WORKFLOW.is_file() and os.access(GATE, os.X_OK)
    assert not any(n in example_names() for n in ("gate", "github-actions", "ci"))
    data = tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["setuptools"]["package-data"]
    assert all("/" not in pattern for pattern in data["hybrid.examples"])  # nothing under examples/ci/


def test_every_urdf_of_an_example_is_installed_with_it() -> None:
    """A relative robot.urdf of an example (the template's) resolves next to it in the installed
    package hybrid.examples too: the file is in examples/ and matches the package data."""
    from fnmatch import fnmatch

    patterns = tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["setuptools"]["package-data"]
    found = 0
    for path in (ROOT / "examples").glob("*.toml"):
        urdf = tomllib.loads(path.read_text()).get("robot", {}).get("urdf")
        if urdf is not None:
            found += 1
            assert (path.parent / urdf).is_file() and "/" not in urdf, urdf
            assert any(fnmatch(urdf, p) for p in patterns["hybrid.examples"]), urdf
    assert found >= 1


def test_gate_without_a_stored_certificate_is_bad_input(tmp_path: Path) -> None:
    proc = gate(tmp_path, SCENARIO, "cert.json")
    assert proc.returncode == 2, proc.stdout + proc.stderr
    assert "gate: sliding: pass" in proc.stdout
    assert "no stored certificate 'cert.json'; run 'gate.sh --store example:paper_mass cert.json'" in proc.stderr
    assert gate(tmp_path).returncode == 2  # usage
    bad = gate(tmp_path, "example:paper_mas", "cert.json")
    assert bad.returncode == 2 and "did you mean 'paper_mass'?" in bad.stderr


@pytest.mark.slow
def test_gate_stores_once_verifies_every_run_and_catches_tampering(tmp_path: Path) -> None:
    stored = gate(tmp_path, "--store", SCENARIO, "cert.json")
    assert stored.returncode == 0, stored.stdout + stored.stderr
    assert "gate: certify: pass" in stored.stdout and "gate: verify: pass" in stored.stdout
    cert = tmp_path / "cert.json"
    assert json.loads(cert.read_text())["status"] == "certified"
    again = gate(tmp_path, SCENARIO, "cert.json")  # every CI run: no solver
    assert again.returncode == 0 and "certify" not in again.stdout, again.stdout + again.stderr
    assert "gate: sliding: pass" in again.stdout and "gate: verify: pass" in again.stdout

    text = cert.read_text()
    doc = json.loads(text)
    doc["m_max"] = 25.0  # tampered: claims a wider mass range
    cert.write_text(json.dumps(doc))
    tampered = gate(tmp_path, SCENARIO, "cert.json")
    assert tampered.returncode == 1 and "gate: verify: check FAILED (exit 1)" in tampered.stdout
    cert.write_text(text.replace('"alpha_lower_bound": "', '"alpha_lower_bound": "2', 1))
    assert gate(tmp_path, SCENARIO, "cert.json").returncode == 1
    cert.write_text(text[: len(text) // 2])  # truncated: not a certificate
    assert gate(tmp_path, SCENARIO, "cert.json").returncode == 2
    cert.write_text(text)
    other = gate(tmp_path, "example:fig06c_mmax50", "cert.json")  # the scenario changed: not covered
    assert other.returncode == 3 and "gate: sliding: pass" in other.stdout
    assert "gate: verify: cannot decide (exit 3)" in other.stdout
    slides = gate(tmp_path, "example:fig10_allow", "cert.json")  # a sliding regime fails the gate
    assert slides.returncode == 1 and "gate: sliding: check FAILED (exit 1)" in slides.stdout


def test_workflow_runs_the_gate_on_push_and_pull_request() -> None:
    text = WORKFLOW.read_text()
    assert "bash ci/gate.sh" in text and "gate.sh --store" in text
    yaml = pytest.importorskip("yaml")
    doc = yaml.safe_load(text)
    triggers = doc.get("on", doc.get(True))  # YAML 1.1 reads the key `on` as true
    assert {"push", "pull_request"} <= set(triggers)
    steps = doc["jobs"]["gate"]["steps"]
    runs = [s.get("run", "") for s in steps]
    assert any(r.startswith("bash ci/gate.sh ") for r in runs) and any("pip install" in r for r in runs)
    entry = doc["jobs"]["gate"]["strategy"]["matrix"]["include"][0]
    assert entry["scenario"].endswith(".toml") and entry["cert"].endswith(".json")
    assert "impswitch certify" in doc["jobs"]["recertify"]["steps"][-1]["run"]
