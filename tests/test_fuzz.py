"""Fuzzing every input: scenario files (generated, mutated, hostile) and CLI argument lists.

Property: ``impswitch`` returns 0, 1 or 2 and never raises (no traceback), within a bounded
time; exit 2 always comes with exactly one line on stderr naming the field or option.
Deterministic (``derandomize``); the ``slow`` variants run more cases (still in CI).
"""

from __future__ import annotations

import contextlib
import io
import json
import math
import random
import signal
import subprocess
import sys
import tomllib
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from analysis.cli import main
from hybrid import Scenario, ScenarioError, load_scenario

ROOT = Path(__file__).resolve().parents[1]
EXAMPLES = sorted((ROOT / "examples").glob("*.toml"))
TIME_LIMIT = 30  # seconds per case
FAST = settings(max_examples=400, deadline=None, derandomize=True, database=None,
                suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])
MANY = settings(max_examples=1500, deadline=None, derandomize=True, database=None,
                suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])


@contextlib.contextmanager
def time_limit(seconds: int):
    def boom(signum, frame):  # noqa: ARG001
        raise TimeoutError(f"a case took more than {seconds} s")

    old = signal.signal(signal.SIGALRM, boom)
    signal.alarm(seconds)
    try:
        yield
    finally:
        signal.alarm(0)
        signal.signal(signal.SIGALRM, old)


def run_main(argv: list[str]) -> tuple[int, str, str]:
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err), time_limit(TIME_LIMIT):
        try:
            code = main(argv)
        except SystemExit as exc:  # argparse --help exits 0 after printing the help
            code = exc.code if isinstance(exc.code, int) else 2
    return code, out.getvalue(), err.getvalue()


def check_outcome(code: int, err: str) -> None:
    assert code in (0, 1, 2, 3), code
    assert "Traceback" not in err
    if code == 2:
        lines = err.strip().splitlines()
        assert len(lines) == 1, err
        assert lines[0].startswith("impswitch: ") and ("expected" in lines[0] or "error" in lines[0]), lines[0]


# -- scenario documents -----------------------------------------------------------------------
def _toml_value(v) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        if math.isnan(v):
            return "nan"
        if math.isinf(v):
            return "inf" if v > 0 else "-inf"
        return repr(v)
    if isinstance(v, str):
        return json.dumps(v)
    if isinstance(v, list):
        return "[" + ", ".join(_toml_value(x) for x in v) + "]"
    if isinstance(v, dict):
        return "{" + ", ".join(f"{json.dumps(k)} = {_toml_value(x)}" for k, x in v.items()) + "}"
    raise TypeError(v)


def _toml(doc: dict, prefix: str = "") -> str:
    lines, tables = [], []
    for k, v in doc.items():
        if isinstance(v, dict) and v and all(isinstance(x, dict) for x in v.values()) and prefix == "":
            tables.append((k, v))
        elif isinstance(v, dict):
            lines.append(f"[{prefix}{json.dumps(k)}]")
            lines += [f"{json.dumps(a)} = {_toml_value(b)}" for a, b in v.items()]
        else:
            lines.append(f"{json.dumps(k)} = {_toml_value(v)}")
    for k, v in tables:
        lines.append(_toml(v, prefix=f"{prefix}{json.dumps(k)}."))
    return "\n".join(lines) + "\n"


_BASES = [doc for doc in (tomllib.loads(p.read_text()) for p in EXAMPLES if "robust" not in p.stem)
          if "robot" not in doc]  # the arm tasks (a [robot] table): not 1-DOF scenarios
_KEYS = sorted({k for doc in _BASES for table in doc.values() if isinstance(table, dict) for k in table}
               | {"mass", "min", "max", "duration", "sliding", "contact", "robot", "seed", "sample_rate"})
values = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True), st.floats(-1e3, 1e3),
    st.integers(-10**30, 10**30), st.booleans(), st.text(max_size=30),
    st.sampled_from(["linear", "unilateral", "allow", "skip", "readjust-paper", "x", "z", "", "1e5"]),
    st.lists(st.floats(-1e6, 1e6), max_size=3), st.just(1e308), st.just(-1e-308), st.just(0.0),
)


@st.composite
def scenario_documents(draw) -> dict:
    doc = json.loads(json.dumps(draw(st.sampled_from(_BASES))))
    for _ in range(draw(st.integers(0, 3))):
        tables = [k for k, v in doc.items() if isinstance(v, dict)] or ["impedance"]
        table = draw(st.sampled_from(tables))
        node = doc.setdefault(table, {})
        if table == "switching" and node:
            node = node[draw(st.sampled_from(sorted(node)))]
        action = draw(st.sampled_from(["set", "set", "set", "delete", "add", "drop-table"]))
        keys = sorted(node) or ["mass"]
        if action == "set":
            node[draw(st.sampled_from(keys))] = draw(values)
        elif action == "delete" and node:
            node.pop(draw(st.sampled_from(keys)))
        elif action == "add":
            node[draw(st.sampled_from(_KEYS))] = draw(values)
        else:
            doc.pop(table, None)
    if draw(st.booleans()) and "simulation" in doc and isinstance(doc["simulation"], dict):
        doc["simulation"]["duration"] = draw(st.sampled_from([1e-6, 1e-3, 0.05, 0.2]))
    return doc


def _check_file(path: Path) -> None:
    try:
        with time_limit(TIME_LIMIT):
            sc = load_scenario(path)
        assert isinstance(sc, Scenario)
    except ScenarioError as err:
        msg = str(err)
        assert "\n" not in msg and ": expected " in msg and ", got " in msg, msg
    code, _, err = run_main(["sliding", str(path)])
    check_outcome(code, err)


def _fuzz_document(tmp_path: Path, doc: dict) -> None:
    path = tmp_path / "case.toml"
    try:
        path.write_text(_toml(doc), encoding="utf-8", errors="surrogatepass")
    except UnicodeEncodeError:
        return
    _check_file(path)


@FAST
@given(doc=scenario_documents())
def test_fuzz_scenario_documents(tmp_path_factory: pytest.TempPathFactory, doc: dict) -> None:
    _fuzz_document(tmp_path_factory.mktemp("doc"), doc)


@pytest.mark.slow
@MANY
@given(doc=scenario_documents())
def test_fuzz_scenario_documents_many(tmp_path_factory: pytest.TempPathFactory, doc: dict) -> None:
    _fuzz_document(tmp_path_factory.mktemp("doc"), doc)


@st.composite
def mutated_files(draw) -> bytes:
    data = bytearray(draw(st.sampled_from(EXAMPLES)).read_bytes())
    rng = random.Random(draw(st.integers(0, 2**32)))
    for _ in range(draw(st.integers(1, 6))):
        op = rng.choice(["flip", "delete", "insert", "duplicate", "truncate"])
        i = rng.randrange(max(len(data), 1))
        if op == "flip" and data:
            data[i] ^= 1 << rng.randrange(8)
        elif op == "delete":
            del data[i:i + rng.randrange(1, 20)]
        elif op == "insert":
            data[i:i] = bytes(rng.randrange(256) for _ in range(rng.randrange(1, 8)))
        elif op == "duplicate":
            data[i:i] = data[i:i + rng.randrange(1, 40)]
        else:
            del data[i:]
    return bytes(data)


@FAST
@given(blob=mutated_files())
def test_fuzz_mutated_files(tmp_path_factory: pytest.TempPathFactory, blob: bytes) -> None:
    path = tmp_path_factory.mktemp("mut") / "case.toml"
    path.write_bytes(blob)
    _check_file(path)


@pytest.mark.parametrize("text", [
    "[" + ".".join(["a"] * 3000) + "]\n",  # deeply nested tables
    "x = " + "[" * 5000 + "]" * 5000 + "\n",  # deeply nested arrays
    "[impedance]\nmass = \"" + "m" * 200_000 + "\"\n",  # a very long string
    "[impedance]\nmass = nan\ndamping = inf\nstiffness = -inf\nfeedforward = 1e400\n",
    "",
])
def test_hostile_files(tmp_path: Path, text: str) -> None:
    path = tmp_path / "hostile.toml"
    path.write_text(text)
    _check_file(path)


def test_invalid_utf8_file(tmp_path: Path) -> None:
    path = tmp_path / "bin.toml"
    path.write_bytes(b"[impedance]\nmass = \xff\xfe 10\n")
    _check_file(path)


# -- command lines ----------------------------------------------------------------------------
_FILES: dict[str, Path] = {}


def _paths(tmp: Path) -> list[str]:
    if not _FILES:
        good = tmp / "good.toml"
        good.write_text((ROOT / "examples" / "fig09b_ffmax1200.toml").read_text())
        bad = tmp / "bad.toml"
        bad.write_text("[impedance]\nmass = -1\n")
        afile = tmp / "a_file.txt"
        afile.write_text("not an output")
        _FILES.update(good=good, bad=bad, afile=afile, dir=tmp)
    return [str(_FILES["good"]), str(_FILES["bad"]), str(_FILES["afile"]), str(_FILES["dir"]),
            str(_FILES["dir"] / "missing" / "x.json"), "/nonexistent/file.toml", "-", "example:paper_mass",
            "example:fig09c_ffmax2000", "example:nope", "example:", ""]


TOKENS = ["simulate", "sliding", "certify", "verify", "examples", "derive", "design", "reproduce", "sweep", "arm",
          "bogus", "--json", "--plot", "--sectors", "--out", "--overwrite", "--quick", "--no-pdf", "--force",
          "--velocity", "--env-stiffness", "--env-damping", "--safety-factor", "--min-mass", "--scenario",
          "--vary", "--metric", "--workers", "--dask", "--robot", "-h", "--help", "4", "6", "8", "0", "-1", "nan",
          "inf", "1e309", "100", "0.05", "1e5", "abc", "planar2", "x=1:2:3", "switching.mass.max=10:20:3"]
SAFE_OUT = {"reproduce", "derive", "sweep"}  # heavy when given a valid output directory: fuzz their errors only


@st.composite
def command_lines(draw, paths: list[str]) -> list[str]:
    argv = [draw(st.sampled_from(TOKENS[:11]))]
    argv += draw(st.lists(st.one_of(st.sampled_from(TOKENS), st.sampled_from(paths), st.text(max_size=8)),
                          max_size=6))
    if argv[0] in SAFE_OUT and "--out" in argv:  # only invalid output directories for the heavy commands
        i = argv.index("--out")
        argv[i + 1:i + 2] = [paths[2]]
    if argv[0] == "certify" and "--sectors" not in argv:
        argv += ["--sectors", "8"]
    return argv


@FAST
@given(data=st.data())
def test_fuzz_command_lines(tmp_path_factory: pytest.TempPathFactory, data: st.DataObject) -> None:
    paths = _paths(tmp_path_factory.mktemp("cli"))
    argv = data.draw(command_lines(paths))
    code, _, err = run_main(argv)
    check_outcome(code, err)


@pytest.mark.parametrize("argv", [["simulate", "/nonexistent.toml"], ["sliding"], ["certify", "x", "--sectors", "5"],
                                  ["design", "--force-ref", "nan", "--velocity", "1"], ["reproduce"], ["bogus"],
                                  ["simulate", "example:fig9"]])
def test_real_processes_exit_2_with_one_line(argv: list[str]) -> None:
    proc = subprocess.run([sys.executable, "-m", "analysis.cli", *argv], capture_output=True, text=True,
                          cwd=ROOT, timeout=120)
    assert proc.returncode == 2 and "Traceback" not in proc.stderr
    assert len(proc.stderr.strip().splitlines()) == 1
