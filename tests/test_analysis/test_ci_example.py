"""examples/ci/: the shell gate (sliding, certify once, verify every run) and the GitHub Actions
workflow that calls it. The script runs against this checkout's CLI (IMPSWITCH="python -m
analysis.cli", PYTHONPATH pointing here), in a temporary directory.

The recipe of docs/guide/ci.md and the gate job of the workflow are run as printed: their commands
are read from the page and from the YAML (an edit that breaks them fails here) and run through bash
in a temporary repository, with an ``impswitch`` on the PATH that is this checkout's CLI. Only the
install step cannot run here (no network): it is checked to install from the repository, at a
pinned commit, not by name from the package index."""

from __future__ import annotations

import json
import os
import platform
import re
import shlex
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
CI_PAGE = ROOT / "docs" / "guide" / "ci.md"
#: what "installed from the repository, pinned" means: a direct reference to a git URL of the package at
#: a placeholder or a full commit hash (never a bare name, which pip would look up on the index)
PINNED_GIT = re.compile(r"^impedance-switching @ git\+https://\S+/impedance-switching@(COMMIT|[0-9a-f]{40})$")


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
    # nothing under examples/ci/; examples/specs/ (the specs of impswitch tune) is installed
    assert all("/" not in pattern.removeprefix("specs/") for pattern in data["hybrid.examples"])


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


# -- the recipe as printed ---------------------------------------------------------------------------
def _recipe_blocks() -> tuple[list[str], list[str]]:
    """The commands of the page's recipe block: those under ``# once, ...`` and those under ``# every CI
    run`` (one command a line, comments and blank lines dropped)."""
    blocks = re.findall(r"^```bash\n(.*?)^```", CI_PAGE.read_text(), flags=re.S | re.M)
    recipe = [b for b in blocks if "# every CI run" in b]
    assert len(recipe) == 1, "docs/guide/ci.md: expected one bash block with '# every CI run'"
    once, every = recipe[0].split("# every CI run", 1)

    def commands(text: str) -> list[str]:
        lines = (line.split("  #", 1)[0].strip() for line in text.splitlines())
        return [line for line in lines if line and not line.startswith("#")]

    return commands(once), commands(every)


def _install_requirement(command: str) -> str | None:
    """The requirement of a ``python -m pip install REQ`` command, or None for another command."""
    words = shlex.split(command)
    if words[:4] != ["python", "-m", "pip", "install"]:
        return None
    assert len(words) == 5, f"expected one requirement: {command}"
    return words[4]


def _checkout_cli(bindir: Path) -> dict[str, str]:
    """An environment whose ``impswitch`` (in ``bindir``) is this checkout's CLI."""
    bindir.mkdir(parents=True, exist_ok=True)
    shim = bindir / "impswitch"
    shim.write_text(f'#!/bin/sh\nexec {shlex.quote(sys.executable)} -m analysis.cli "$@"\n')
    shim.chmod(0o755)
    return {**os.environ, "PATH": os.pathsep.join([str(bindir), os.environ["PATH"]]),
            "PYTHONPATH": os.pathsep.join(filter(None, [str(ROOT), os.environ.get("PYTHONPATH")]))}


def _bash(command: str, cwd: Path, env: dict[str, str]) -> subprocess.CompletedProcess:
    if shutil.which("bash") is None or shutil.which("git") is None:
        pytest.skip("bash and git are needed to run the recipe")
    return subprocess.run(["bash", "-c", command], cwd=cwd, env=env, capture_output=True, text=True, timeout=600)


@pytest.fixture(scope="module")
def recipe_repo(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, dict[str, str]]:
    """A repository with ``my_robot.toml`` (the paper's mass case) after the page's ``# once`` commands,
    run as printed (certify, git add)."""
    repo = tmp_path_factory.mktemp("recipe")
    env = _checkout_cli(repo.parent / f"{repo.name}-bin")
    shown = subprocess.run([sys.executable, "-m", "analysis.cli", "examples", "--show", "paper_mass"], env=env,
                           capture_output=True, text=True, check=True)
    (repo / "my_robot.toml").write_text(shown.stdout)
    subprocess.run(["git", "init", "-q", str(repo)], check=True)
    once, _ = _recipe_blocks()
    assert once and once[0].startswith("impswitch certify ")
    for command in once:
        if "--json" in command:  # certify writes into certificates/: the directory is the user's
            (repo / shlex.split(command)[shlex.split(command).index("--json") + 1]).parent.mkdir(exist_ok=True)
        proc = _bash(command, repo, env)
        assert proc.returncode == 0, f"{command}: {proc.stdout}{proc.stderr}"
    return repo, env


def test_the_documented_install_is_from_the_repository_pinned_to_a_commit() -> None:
    """The page and the workflow install the package from its git repository at a pinned commit; a bare
    name (looked up on the package index, where the package is not published) fails."""
    _, every = _recipe_blocks()
    installs = [r for r in map(_install_requirement, every) if r is not None]
    assert installs and all(PINNED_GIT.match(r) for r in installs), installs
    yaml = pytest.importorskip("yaml")
    doc = yaml.safe_load(WORKFLOW.read_text())
    assert PINNED_GIT.match(doc["env"]["IMPSWITCH_PACKAGE"]), doc["env"]["IMPSWITCH_PACKAGE"]
    runs = [s["run"] for job in doc["jobs"].values() for s in job["steps"] if "pip install" in s.get("run", "")]
    assert runs and all(r.rstrip().endswith('-m pip install "$IMPSWITCH_PACKAGE"') for r in runs), runs
    text = CI_PAGE.read_text()
    assert "git rev-parse HEAD" in text and "python -m pip install ." in text  # how to pin; the checkout


def test_the_documented_recipe_runs_as_printed(recipe_repo: tuple[Path, dict[str, str]]) -> None:
    """The page's ``# every CI run`` commands, run as printed after its ``# once`` commands: every one
    passes (verify: certified and covers it; sliding: no sliding regime)."""
    repo, env = recipe_repo
    _, every = _recipe_blocks()
    ran = 0
    for command in every:
        if _install_requirement(command) is not None:
            continue  # no network here: checked by the test above; `impswitch` is this checkout
        proc = _bash(command, repo, env)
        assert proc.returncode == 0, f"{command}: {proc.stdout}{proc.stderr}"
        ran += 1
    assert ran >= 2 and any(c.startswith("impswitch verify ") for c in every)
    assert any(c.startswith("impswitch sliding ") for c in every)


def _expand(text: str, context: dict[str, str]) -> str:
    """``${{ a.b }}`` of a workflow, from ``context`` (a KeyError for an expression the test does not know)."""
    return re.sub(r"\$\{\{\s*([\w.-]+)\s*\}\}", lambda m: context[m.group(1)], text)


def _condition(text: str, context: dict[str, str]) -> bool:
    """A step's ``if: A != 'B'`` or ``A == 'B'`` (the only forms the gate job uses)."""
    match = re.fullmatch(r"\s*([\w.-]+)\s*(!=|==)\s*'([^']*)'\s*", text)
    assert match, f"if: expected A != 'B' or A == 'B', got {text!r}"
    value = context.get(match.group(1), "")
    return (value != match.group(3)) if match.group(2) == "!=" else (value == match.group(3))


def test_the_workflow_gate_job_runs_as_written(tmp_path: Path, recipe_repo: tuple[Path, dict[str, str]]) -> None:
    """The gate job's steps, run as the YAML writes them (on a cache miss) in a repository laid out as
    the header says (ci/gate.sh, the matrix's scenario and stored certificate); its cache holds the
    installed environment and NUMBA_CACHE_DIR, keyed by the package and the exact Python version."""
    yaml = pytest.importorskip("yaml")
    text = WORKFLOW.read_text()
    doc = yaml.safe_load(text)
    job = doc["jobs"]["gate"]
    entry = job["strategy"]["matrix"]["include"][0]
    store = re.search(r"^#\s+(ci/gate\.sh --store .*)$", text, flags=re.M)
    assert store and shlex.split(store.group(1))[2:] == [entry["scenario"], entry["cert"]]

    repo = tmp_path / "repo"
    (repo / "ci").mkdir(parents=True)
    shutil.copy(GATE, repo / "ci" / "gate.sh")
    scenario, cert = repo / entry["scenario"], repo / entry["cert"]
    scenario.parent.mkdir(parents=True, exist_ok=True)
    shutil.copy(recipe_repo[0] / "my_robot.toml", scenario)
    shutil.copy(recipe_repo[0] / "certificates" / "my_robot.json", cert)  # what the store command wrote

    context = {"github.workspace": str(repo), "runner.os": "Linux", "steps.cache.outputs.cache-hit": "false",
               "steps.python.outputs.python-version": platform.python_version(),
               **{f"matrix.{k}": str(v) for k, v in entry.items()}}
    env_doc = {k: _expand(str(v), context) for k, v in doc["env"].items()}
    context.update({f"env.{k}": v for k, v in env_doc.items()})
    home = Path(env_doc["IMPSWITCH_HOME"])
    cache = next(s for s in job["steps"] if str(s.get("uses", "")).startswith("actions/cache@"))
    assert Path(_expand(cache["with"]["path"], context)) == home
    assert Path(env_doc["NUMBA_CACHE_DIR"]).is_relative_to(home)  # numba's cache, with the environment
    key = cache["with"]["key"]
    assert "env.IMPSWITCH_PACKAGE" in key and "steps.python.outputs.python-version" in key and "runner.os" in key

    github_path = tmp_path / "github_path"
    github_path.write_text("")
    # NUMBA_CACHE_DIR stays the suite's own (warm): an empty one would compile the engine (a minute)
    env = {**recipe_repo[1], **{k: v for k, v in env_doc.items() if k != "NUMBA_CACHE_DIR"},
           "GITHUB_PATH": str(github_path), "RUNNER_TEMP": str(tmp_path)}
    env.pop("IMPSWITCH", None)
    ran = []
    for step in job["steps"]:
        if "run" not in step or ("if" in step and not _condition(step["if"], context)):
            continue
        command = _expand(step["run"], context)
        if "pip install" in command:  # no network: the environment it makes gets this checkout's CLI
            assert '"$IMPSWITCH_HOME/venv/bin/python" -m pip install "$IMPSWITCH_PACKAGE"' in command
            _checkout_cli(home / "venv" / "bin")
            ran.append("install")
            continue
        step_env = {**env, "PATH": os.pathsep.join([*github_path.read_text().split(), os.environ["PATH"]])}
        proc = _bash(command, repo, step_env)
        assert proc.returncode == 0, f"{command}: {proc.stdout}{proc.stderr}"
        ran.append(command)
    assert ran[0] == "install" and ran[-1].startswith("bash ci/gate.sh "), ran
    assert github_path.read_text().split() == [str(home / "venv" / "bin")]
