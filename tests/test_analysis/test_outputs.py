"""No clobbering: no writing command replaces a file that is not an earlier output of its kind.

Directory outputs (``derive``, ``reproduce``, ``sweep``) are checked against the manifest
``DIR/.impswitch-manifest.json`` (sha256 per file, the command that wrote it); file outputs
(``--json``, ``--plot``, ``--scenario`` of ``simulate``, ``sliding``, ``certify``, ``verify``,
``design``, ``arm``) against the manifest of their directory, the same way. Every output is
written next to its target and moved into place with ``os.replace`` (a link is replaced, never
written through). A refusal is exit 2 with one line naming the file, and leaves every file
byte-identical and nothing else written.
"""

from __future__ import annotations

import json
import os
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import pytest

from analysis.cli import build_parser, main
from analysis.errors import OutputError
from analysis.outputs import MANIFEST, MANIFEST_FORMAT, MANIFEST_VERSION, OutputDir, reproduce_files, sha256_file

ROOT = Path(__file__).resolve().parents[2]
MASS = ROOT / "examples" / "paper_mass.toml"
ARM = ROOT / "examples" / "arm_planar2.toml"
PNG = b"\x89PNG\r\n\x1a\n"
FOREIGN = b"a user's own file: must survive\n"


def listing(root: Path) -> dict[str, object]:
    """Every entry under ``root``, hidden ones too: file bytes, ``"dir"`` or ``("link", target)``."""
    out: dict[str, object] = {}
    for dirpath, dirs, files in os.walk(root):
        for name in dirs + files:
            path = Path(dirpath) / name
            rel = path.relative_to(root).as_posix()
            if path.is_symlink():
                out[rel] = ("link", os.readlink(path))
            elif path.is_dir():
                out[rel] = "dir"
            else:
                out[rel] = path.read_bytes()
    return out


def run(capsys: pytest.CaptureFixture, *argv: object) -> tuple[int, str]:
    """``impswitch ARGV`` in this process: the exit code and stderr."""
    capsys.readouterr()
    code = main([str(a) for a in argv])
    return code, capsys.readouterr().err


def assert_refused(code: int, err: str, *named: str) -> None:
    assert code == 2, err
    assert err.startswith("impswitch: error: --") and err.count("\n") == 1 and "Traceback" not in err
    for text in named:
        assert text in err, err


def manifest(out: Path) -> dict:
    return json.loads((out / MANIFEST).read_text(encoding="utf-8"))


# -- the directory mechanism ---------------------------------------------------------------------------
def test_manifest_records_hash_size_command_and_version(tmp_path: Path) -> None:
    out = OutputDir("--out", str(tmp_path / "d"), "sweep")
    with out as stage:
        (stage / "a.csv").write_text("1\n")
        (stage / "sub").mkdir()
        (stage / "sub" / "b.png").write_bytes(PNG)
    doc = manifest(tmp_path / "d")
    assert doc["format"] == MANIFEST_FORMAT and doc["version"] == MANIFEST_VERSION and doc["command"] == "sweep"
    assert set(doc["files"]) == {"a.csv", "sub/b.png"}
    for name, entry in doc["files"].items():
        path = tmp_path / "d" / name
        assert entry == {"sha256": sha256_file(path), "size": path.stat().st_size, "command": "sweep"}
    assert sorted(p.name for p in (tmp_path / "d").iterdir()) == [MANIFEST, "a.csv", "sub"]  # no staging left
    assert out.written == [tmp_path / "d" / "a.csv", tmp_path / "d" / "sub" / "b.png"]


def test_a_refusal_at_commit_moves_nothing(tmp_path: Path) -> None:
    """The check runs on every staged file before the first move: a foreign file that appeared
    during the computation stops the whole output."""
    d = tmp_path / "d"
    with OutputDir("--out", str(d), "sweep") as stage:
        (stage / "a.csv").write_text("first\n")
    before = listing(d)
    out = OutputDir("--out", str(d), "sweep")
    with pytest.raises(OutputError, match=r"expected '.*b\.csv' to be absent or an unchanged earlier output"):
        with out as stage:
            (stage / "a.csv").write_text("second\n")
            (stage / "b.csv").write_text("second\n")
            (d / "b.csv").write_bytes(FOREIGN)  # appears while the command works
    assert listing(d) == {**before, "b.csv": FOREIGN}


def test_an_exception_removes_the_staging_directory_and_a_new_directory(tmp_path: Path) -> None:
    with pytest.raises(RuntimeError):
        with OutputDir("--out", str(tmp_path / "new"), "sweep") as stage:
            (stage / "a.csv").write_text("x\n")
            raise RuntimeError("the computation failed")
    assert not (tmp_path / "new").exists()
    (tmp_path / "old").mkdir()
    (tmp_path / "old" / "keep.txt").write_bytes(FOREIGN)
    with pytest.raises(RuntimeError):
        with OutputDir("--out", str(tmp_path / "old"), "sweep") as stage:
            raise RuntimeError("the computation failed")
    assert listing(tmp_path / "old") == {"keep.txt": FOREIGN}


def test_a_run_removes_its_earlier_outputs_that_it_did_not_rewrite(tmp_path: Path) -> None:
    """DIR holds one run's outputs: a heatmap of a metric no longer asked for goes (with its emptied
    subdirectory); a file the user edited, a foreign file and another command's output stay."""
    d = tmp_path / "d"
    with OutputDir("--out", str(d), "sweep") as stage:
        (stage / "a.png").write_bytes(PNG)
        (stage / "b.png").write_bytes(PNG + b"b")
        (stage / "sub").mkdir()
        (stage / "sub" / "s.csv").write_text("1\n")
    (d / "b.png").write_bytes(PNG + b"edited")
    (d / "keep.txt").write_bytes(FOREIGN)
    doc = manifest(d)
    doc["files"]["other.json"] = {"sha256": sha256_file(d / "keep.txt"), "size": len(FOREIGN), "command": "derive"}
    (d / "other.json").write_bytes(FOREIGN)
    (d / MANIFEST).write_text(json.dumps(doc), encoding="utf-8")
    with OutputDir("--out", str(d), "sweep") as stage:
        (stage / "c.png").write_bytes(PNG + b"c")
    files = {k: v for k, v in listing(d).items() if k != MANIFEST}
    assert files == {"b.png": PNG + b"edited", "c.png": PNG + b"c", "keep.txt": FOREIGN, "other.json": FOREIGN}
    assert set(manifest(d)["files"]) == {"b.png", "c.png", "other.json"}
    with OutputDir("--out", str(d), "sweep") as stage:  # a file that vanished is dropped from the manifest
        (stage / "a.png").write_bytes(PNG + b"new")
    assert (d / "a.png").read_bytes() == PNG + b"new" and "c.png" not in manifest(d)["files"]


def test_file_outputs_in_one_directory_are_independent_runs(tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    """Two `simulate --json` outputs side by side: the second run leaves the first one's file."""
    for name in ("a.json", "b.json"):
        assert main(["simulate", "example:paper_mass", "--json", str(tmp_path / name)]) == 0
    assert (tmp_path / "a.json").is_file() and set(manifest(tmp_path)["files"]) == {"a.json", "b.json"}


def test_an_unwritable_directory_of_a_file_output_is_refused_before_the_work(
        tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    assert main(["simulate", "example:paper_mass", "--json", "/proc/impswitch-test.json", "--overwrite"]) == 2
    captured = capsys.readouterr()
    assert captured.out == ""  # refused before the run: nothing printed as if it had been written
    assert captured.err.startswith("impswitch: error: --json: expected a path in a writable directory, got "
                                   "'/proc/impswitch-test.json'") and captured.err.count("\n") == 1


@pytest.mark.parametrize("text", ["not json", json.dumps({"format": MANIFEST_FORMAT, "version": 99, "files": {}}),
                                  json.dumps({"format": MANIFEST_FORMAT, "version": MANIFEST_VERSION,
                                              "files": {"../outside.txt": {"sha256": "0" * 64, "command": "sweep"}}}),
                                  json.dumps({"format": MANIFEST_FORMAT, "version": MANIFEST_VERSION,
                                              "files": {"a.csv": {"sha256": "short", "command": "sweep"}}})])
def test_a_manifest_that_is_not_one_is_refused(tmp_path: Path, text: str) -> None:
    (tmp_path / MANIFEST).write_text(text)
    with pytest.raises(OutputError, match=r"expected '.*impswitch-manifest\.json' to be an impswitch manifest"):
        OutputDir("--out", str(tmp_path), "sweep")
    with OutputDir("--out", str(tmp_path), "sweep", overwrite=True) as stage:
        (stage / "a.csv").write_text("1\n")
    assert manifest(tmp_path)["version"] == MANIFEST_VERSION and set(manifest(tmp_path)["files"]) == {"a.csv"}


def test_links_and_directories_in_the_way(tmp_path: Path) -> None:
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    d = tmp_path / "d"
    d.mkdir()
    (d / "sub").symlink_to(elsewhere, target_is_directory=True)
    with pytest.raises(OutputError, match=r"expected '.*sub' to be a directory or absent, found a symbolic link"):
        OutputDir("--out", str(d), "reproduce").check(["sub/x.json"])
    (d / "sweep.csv").mkdir()
    with pytest.raises(OutputError, match=r"sweep\.csv' .* found a directory$"):  # even with --overwrite
        OutputDir("--out", str(d), "sweep", overwrite=True).check(["sweep.csv"])
    (d / "file").write_bytes(FOREIGN)
    with pytest.raises(OutputError, match=r"expected '.*file' to be a directory or absent, found a file$"):
        OutputDir("--out", str(d), "reproduce", overwrite=True).check(["file/x.json"])
    assert not any(elsewhere.iterdir())


# -- directory commands --------------------------------------------------------------------------------
REPORT_SUBSET = ("report.md", "report.html", "derivations/errata.json", "certificates/paper_mass.json",
                 "fig02_ellipses.png", "fig02_ellipses.csv")


@dataclass(frozen=True)
class DirCommand:
    name: str
    argv: Callable[[Path], list[object]]
    names: tuple[str, ...]  # output names the command writes (a subset is enough)


DIR_COMMANDS = {
    "sweep": DirCommand("sweep", lambda d: ["sweep", MASS, "--vary", "switching.mass.max=10:20:2", "--metric",
                                            "first_peak", "--quiet", "--out", d], ("sweep.csv", "first_peak.png")),
    "derive": DirCommand("derive", lambda d: ["derive", "--out", d, "--no-pdf"], ("derivations.tex", "errata.json")),
    "reproduce": DirCommand("reproduce", lambda d: ["reproduce", "--out", d, "--quick"],
                            ("report.md", "derivations/errata.json", "fig02_ellipses.png")),
}


@pytest.fixture
def cheap(monkeypatch: pytest.MonkeyPatch) -> dict[str, int]:
    """The derivations with an empty report (the real writer, no sympy work), a reproduce that
    writes a few of its files (the command layer is what is under test), the real sweep. Returns
    how often each was called."""
    import analysis.report
    import analysis.sweep_cmd
    import proofs
    from proofs import Report, write_outputs

    calls = {"derive": 0, "reproduce": 0, "sweep": 0}
    real_sweep = analysis.sweep_cmd.sweep

    def sweep(*args, **kwargs):
        calls["sweep"] += 1
        return real_sweep(*args, **kwargs)

    def derive(out: Path, pdf: bool = True, progress=None):
        calls["derive"] += 1
        return write_outputs(out, pdf=pdf, report=Report([], []), progress=progress)

    def reproduce(out: Path, *, quick: bool = False, pdf: bool = True, progress=None, noise=None, arm=None):
        calls["reproduce"] += 1
        for name in REPORT_SUBSET:
            (Path(out) / name).parent.mkdir(parents=True, exist_ok=True)
            (Path(out) / name).write_text(f"{name} of this run\n", encoding="utf-8")
        return analysis.report.Report(Path(out))

    monkeypatch.setattr(proofs, "write_outputs", derive)
    monkeypatch.setattr(analysis.report, "reproduce", reproduce)
    monkeypatch.setattr(analysis.sweep_cmd, "sweep", sweep)
    return calls


def _dir_cases() -> list:
    return [pytest.param(c, n, id=f"{c.name}-{n}") for c in DIR_COMMANDS.values() for n in c.names]


@pytest.mark.parametrize("command,name", _dir_cases())
def test_a_foreign_file_in_the_directory_is_refused_before_the_work(
        tmp_path: Path, capsys: pytest.CaptureFixture, cheap: dict[str, int], command: DirCommand, name: str) -> None:
    d = tmp_path / "out"
    (d / name).parent.mkdir(parents=True, exist_ok=True)
    (d / name).write_bytes(FOREIGN)
    before = listing(d)
    code, err = run(capsys, *command.argv(d))
    assert_refused(code, err, str(d / name), "the manifest does not list", "--overwrite")
    assert listing(d) == before  # the file byte-identical, no manifest, no staging directory
    assert cheap[command.name] == 0  # refused before the computation


@pytest.mark.parametrize("command", DIR_COMMANDS.values(), ids=list(DIR_COMMANDS))
def test_an_unchanged_earlier_output_is_replaced(tmp_path: Path, capsys: pytest.CaptureFixture,
                                                 cheap: dict[str, int], command: DirCommand) -> None:
    d = tmp_path / "out"
    code, err = run(capsys, *command.argv(d))
    assert code == 0, err
    first = manifest(d)
    assert first["command"] == command.name and set(command.names) <= set(first["files"])
    inodes = {n: (d / n).stat().st_ino for n in command.names}
    code, err = run(capsys, *command.argv(d))
    assert code == 0, err
    for n in command.names:
        assert (d / n).stat().st_ino != inodes[n]  # a new file moved into place
        assert manifest(d)["files"][n]["sha256"] == sha256_file(d / n)
    assert not [p for p in d.iterdir() if p.name.startswith(".impswitch-staging-")]


@pytest.mark.parametrize("command,name", _dir_cases())
def test_a_modified_earlier_output_is_refused(tmp_path: Path, capsys: pytest.CaptureFixture,
                                              cheap: dict[str, int], command: DirCommand, name: str) -> None:
    d = tmp_path / "out"
    assert run(capsys, *command.argv(d))[0] == 0
    with (d / name).open("ab") as fh:
        fh.write(b"edited by hand\n")
    before = listing(d)
    code, err = run(capsys, *command.argv(d))
    assert_refused(code, err, str(d / name), "modified since it was written")
    assert listing(d) == before


@pytest.mark.parametrize("command,name", _dir_cases())
def test_overwrite_replaces_a_foreign_file_and_records_it(
        tmp_path: Path, capsys: pytest.CaptureFixture, cheap: dict[str, int], command: DirCommand, name: str) -> None:
    d = tmp_path / "out"
    (d / name).parent.mkdir(parents=True, exist_ok=True)
    (d / name).write_bytes(FOREIGN)
    code, err = run(capsys, *command.argv(d), "--overwrite")
    assert code == 0, err
    assert (d / name).read_bytes() != FOREIGN
    assert manifest(d)["files"][name] == {"sha256": sha256_file(d / name), "size": (d / name).stat().st_size,
                                          "command": command.name}
    assert run(capsys, *command.argv(d))[0] == 0  # now an earlier output


@pytest.mark.parametrize("command,name", _dir_cases())
def test_a_symbolic_link_in_the_directory_is_refused(
        tmp_path: Path, capsys: pytest.CaptureFixture, cheap: dict[str, int], command: DirCommand, name: str) -> None:
    target = tmp_path / "target.txt"
    target.write_bytes(FOREIGN)
    d = tmp_path / "out"
    (d / name).parent.mkdir(parents=True, exist_ok=True)
    (d / name).symlink_to(target)
    before = listing(d)
    code, err = run(capsys, *command.argv(d))
    assert_refused(code, err, str(d / name), "found a symbolic link")
    assert listing(d) == before and target.read_bytes() == FOREIGN
    assert run(capsys, *command.argv(d), "--overwrite")[0] == 0  # the link is replaced, not written through
    assert not (d / name).is_symlink() and target.read_bytes() == FOREIGN


@pytest.mark.parametrize("command", DIR_COMMANDS.values(), ids=list(DIR_COMMANDS))
def test_a_symbolic_link_as_the_directory_is_refused(tmp_path: Path, capsys: pytest.CaptureFixture,
                                                     cheap: dict[str, int], command: DirCommand) -> None:
    real = tmp_path / "real"
    real.mkdir()
    link = tmp_path / "link"
    link.symlink_to(real, target_is_directory=True)
    code, err = run(capsys, *command.argv(link))
    assert_refused(code, err, str(link), "symbolic link")
    assert not any(real.iterdir())


@pytest.mark.parametrize("value", ["", " "])
@pytest.mark.parametrize("command", DIR_COMMANDS.values(), ids=list(DIR_COMMANDS))
def test_an_empty_directory_name_is_refused(tmp_path: Path, capsys: pytest.CaptureFixture,
                                           monkeypatch: pytest.MonkeyPatch, cheap: dict[str, int],
                                           command: DirCommand, value: str) -> None:
    """``--out ''`` is not the current directory (it was: the outputs went there, silently)."""
    monkeypatch.chdir(tmp_path)
    code, err = run(capsys, *command.argv(value), "--overwrite")
    assert_refused(code, err, f"--out: expected a directory, got {value!r}")
    assert not any(tmp_path.iterdir()) and cheap[command.name] == 0


@pytest.mark.skipif(not Path("/proc/sys").is_dir(), reason="needs /proc (a tree that takes no new entry)")
@pytest.mark.parametrize("value", ["/proc/impswitch-out", "/proc/sys"])  # a new directory, an existing one
@pytest.mark.parametrize("command", DIR_COMMANDS.values(), ids=list(DIR_COMMANDS))
def test_a_directory_that_cannot_be_written_is_refused_before_the_work(capsys: pytest.CaptureFixture,
                                                                      cheap: dict[str, int], command: DirCommand,
                                                                      value: str) -> None:
    """The output directory (or the parent of a new one) must take the staging directory: checked
    before the work, and the message names the option (it was a bare 'No such file or directory')."""
    code, err = run(capsys, *command.argv(value))
    assert_refused(code, err, f"--out: expected a directory that can be written, got '{value}' (")
    assert cheap[command.name] == 0


def test_an_output_of_another_command_is_refused(tmp_path: Path, capsys: pytest.CaptureFixture,
                                                 cheap: dict[str, int]) -> None:
    d = tmp_path / "out"
    with OutputDir("--out", str(d), "derive") as stage:  # a derive output named like a sweep output
        (stage / "sweep.csv").write_bytes(FOREIGN)
    before = listing(d)
    code, err = run(capsys, *DIR_COMMANDS["sweep"].argv(d))
    assert_refused(code, err, str(d / "sweep.csv"), "found an output of `impswitch derive`")
    assert listing(d) == before


def test_a_file_that_appears_during_the_sweep_stops_the_whole_output(
        tmp_path: Path, capsys: pytest.CaptureFixture, monkeypatch: pytest.MonkeyPatch) -> None:
    import analysis.sweep_cmd

    d = tmp_path / "out"
    d.mkdir()
    real = analysis.sweep_cmd.sweep

    def racing(*args, **kwargs):
        (d / "first_peak.png").write_bytes(FOREIGN)
        return real(*args, **kwargs)

    monkeypatch.setattr(analysis.sweep_cmd, "sweep", racing)
    code, err = run(capsys, *DIR_COMMANDS["sweep"].argv(d))
    assert_refused(code, err, str(d / "first_peak.png"))
    assert listing(d) == {"first_peak.png": FOREIGN}  # sweep.csv was not moved in either


def test_other_files_in_the_directory_are_left_alone(tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    d = tmp_path / "out"
    d.mkdir()
    (d / "notes.txt").write_bytes(FOREIGN)
    assert run(capsys, *DIR_COMMANDS["sweep"].argv(d))[0] == 0
    assert (d / "notes.txt").read_bytes() == FOREIGN and "notes.txt" not in manifest(d)["files"]


def test_the_early_check_knows_what_reproduce_writes() -> None:
    quick = set(reproduce_files(quick=True, pdf=False))
    full = set(reproduce_files(quick=False, pdf=True))
    assert {"report.md", "report.html", "derivations/errata.json", "fig08_noise.png"} <= quick
    assert full - quick == {"derivations/derivations.pdf", "certificates/paper_mass_robust.json",
                            "tune/tune_comparison.csv", "tune/tune_comparison.md", "tune/pareto_paper.png",
                            "tune/pareto_stiff.png", "tune/pareto_soft.png"}
    assert "fig08_noise.png" not in reproduce_files(quick=True, pdf=False, noise=False)


# -- file commands ----------------------------------------------------------------------------------------
@dataclass(frozen=True)
class FileOutput:
    option: str
    filename: str
    looks_right: Callable[[bytes], bool]  # the bytes are an output of the kind
    earlier: bytes  # a small earlier output of the kind
    edited: Callable[[bytes], bytes]  # an output edited so that it is no longer of the kind


def _is_json_object(data: bytes) -> bool:
    try:
        return isinstance(json.loads(data), dict)
    except ValueError:
        return False


JSON = FileOutput("--json", "out.json", _is_json_object, b'{"generator": "impswitch 0.1.0", "earlier": true}\n',
                  lambda b: b"edited by hand\n" + b)
PLOT = FileOutput("--plot", "out.png", lambda b: b.startswith(PNG), PNG + b"\x00\x00\x00\x12tEXtSoftware\x00impswitch",
                  lambda b: b"X" + b[1:])
TOML = FileOutput("--scenario", "out.toml", lambda b: b.startswith(b"# impswitch "), b"# impswitch design: earlier\n",
                  lambda b: b"# my edits\n" + b)

FILE_COMMANDS: dict[str, tuple[list[str], tuple[FileOutput, ...]]] = {
    "simulate": (["simulate", "example:paper_mass"], (JSON, PLOT)),
    "sliding": (["sliding", "example:paper_mass"], (JSON,)),
    "certify": (["certify", "example:paper_mass", "--sectors", "4"], (JSON,)),
    "design": (["design", "--force-ref", "100", "--velocity", "0.05", "--env-stiffness", "1e5"], (JSON, TOML)),
    "arm": (["arm", str(ARM)], (JSON, PLOT)),
}


def _file_cases() -> list:
    return [pytest.param(c, o, id=f"{c}{o.option}") for c, (_, outs) in FILE_COMMANDS.items() for o in outs]


def _file_argv(command: str, d: Path) -> list[object]:
    base, outs = FILE_COMMANDS[command]
    if command == "arm":
        pytest.importorskip("pinocchio")
    return [*base, *(x for o in outs for x in (o.option, d / o.filename))]


@pytest.mark.parametrize("command,output", _file_cases())
def test_a_foreign_file_output_is_refused(tmp_path: Path, capsys: pytest.CaptureFixture, command: str,
                                          output: FileOutput) -> None:
    argv = _file_argv(command, tmp_path)
    (tmp_path / output.filename).write_bytes(FOREIGN)
    code, err = run(capsys, *argv)
    assert_refused(code, err, output.option, str(tmp_path / output.filename), "--overwrite")
    assert listing(tmp_path) == {output.filename: FOREIGN}  # and no other output written


@pytest.mark.parametrize("command,output", _file_cases())
def test_an_earlier_file_output_is_replaced(tmp_path: Path, capsys: pytest.CaptureFixture, command: str,
                                            output: FileOutput) -> None:
    argv = _file_argv(command, tmp_path)
    code, err = run(capsys, *argv)
    assert code != 2, err
    path = tmp_path / output.filename
    assert output.looks_right(path.read_bytes())
    assert manifest(tmp_path)["files"][output.filename] == {"sha256": sha256_file(path), "size": path.stat().st_size,
                                                            "command": command}
    inode = path.stat().st_ino
    code, err = run(capsys, *argv)
    assert code != 2, err
    assert path.stat().st_ino != inode and output.looks_right(path.read_bytes())  # a new file moved into place
    assert manifest(tmp_path)["files"][output.filename]["sha256"] == sha256_file(path)
    outs = {o.filename for o in FILE_COMMANDS[command][1]}
    assert set(listing(tmp_path)) == outs | {MANIFEST}  # no temporary file left behind


@pytest.mark.parametrize("command,output", _file_cases())
def test_a_marked_file_that_the_manifest_does_not_list_is_refused(
        tmp_path: Path, capsys: pytest.CaptureFixture, command: str, output: FileOutput) -> None:
    """The content mark does not make a file replaceable: the manifest decides."""
    argv = _file_argv(command, tmp_path)
    (tmp_path / output.filename).write_bytes(output.earlier)
    code, err = run(capsys, *argv)
    assert_refused(code, err, output.option, str(tmp_path / output.filename), "the manifest does not list")
    assert listing(tmp_path) == {output.filename: output.earlier}


@pytest.mark.parametrize("command,output", _file_cases())
def test_an_edited_file_output_that_keeps_its_mark_is_refused(
        tmp_path: Path, capsys: pytest.CaptureFixture, command: str, output: FileOutput) -> None:
    """`design --scenario my.toml`, edit my.toml, `design` again: the edits are kept."""
    argv = _file_argv(command, tmp_path)
    assert run(capsys, *argv)[0] != 2
    path = tmp_path / output.filename
    with path.open("ab") as fh:
        fh.write(b"\n# my edits\n" if output is TOML else b"\n")
    assert output.looks_right(path.read_bytes())
    before = listing(tmp_path)
    code, err = run(capsys, *argv)
    assert_refused(code, err, output.option, str(path), "modified since it was written")
    assert listing(tmp_path) == before


@pytest.mark.parametrize("command,output", _file_cases())
def test_an_edited_file_output_is_refused(tmp_path: Path, capsys: pytest.CaptureFixture, command: str,
                                          output: FileOutput) -> None:
    """An earlier output edited so that it is no longer an output of its kind is a user's file."""
    argv = _file_argv(command, tmp_path)
    assert run(capsys, *argv)[0] != 2
    path = tmp_path / output.filename
    path.write_bytes(output.edited(path.read_bytes()))
    before = listing(tmp_path)
    code, err = run(capsys, *argv)
    assert_refused(code, err, output.option, str(path))
    assert listing(tmp_path) == before


@pytest.mark.parametrize("command,output", _file_cases())
def test_overwrite_replaces_a_foreign_file_output(tmp_path: Path, capsys: pytest.CaptureFixture, command: str,
                                                  output: FileOutput) -> None:
    argv = _file_argv(command, tmp_path)
    (tmp_path / output.filename).write_bytes(FOREIGN)
    code, err = run(capsys, *argv, "--overwrite")
    assert code != 2, err
    assert output.looks_right((tmp_path / output.filename).read_bytes())


@pytest.mark.parametrize("command,output", _file_cases())
def test_a_symbolic_link_file_output_is_refused(tmp_path: Path, capsys: pytest.CaptureFixture, command: str,
                                                output: FileOutput) -> None:
    d = tmp_path / "d"
    d.mkdir()
    argv = _file_argv(command, d)
    target = tmp_path / ("target" + Path(output.filename).suffix)
    target.write_bytes(output.earlier)  # even a link to an earlier output
    (d / output.filename).symlink_to(target)
    before = listing(d)
    code, err = run(capsys, *argv)
    assert_refused(code, err, output.option, "symbolic link")
    assert listing(d) == before and target.read_bytes() == output.earlier


def test_an_output_of_another_command_is_refused_as_a_file_output(tmp_path: Path,
                                                                   capsys: pytest.CaptureFixture) -> None:
    """`simulate --json cert.json` does not replace a certificate with a trajectory."""
    cert = tmp_path / "cert.json"
    assert run(capsys, "certify", "example:paper_mass", "--sectors", "4", "--json", cert)[0] == 0
    before = listing(tmp_path)
    code, err = run(capsys, "simulate", "example:paper_mass", "--json", cert)
    assert_refused(code, err, "--json", str(cert), "found an output of `impswitch certify`", "--overwrite")
    assert listing(tmp_path) == before
    code, err = run(capsys, "sliding", "example:paper_mass", "--json", cert)
    assert_refused(code, err, str(cert), "found an output of `impswitch certify`")
    assert run(capsys, "simulate", "example:paper_mass", "--json", cert, "--overwrite")[0] == 0
    assert manifest(tmp_path)["files"]["cert.json"]["command"] == "simulate"


@pytest.mark.parametrize("overwrite", [[], ["--overwrite"]], ids=["plain", "overwrite"])
def test_an_input_is_never_an_output(tmp_path: Path, capsys: pytest.CaptureFixture, overwrite: list[str]) -> None:
    """`verify CERT --json CERT`, `certify S.toml --json S.toml`: refused, even with --overwrite."""
    cert = tmp_path / "cert.json"
    assert run(capsys, "certify", "example:paper_mass", "--sectors", "4", "--json", cert)[0] == 0
    scenario = tmp_path / "s.toml"
    scenario.write_bytes(MASS.read_bytes())
    link = tmp_path / "link.json"
    link.symlink_to(cert)
    before = listing(tmp_path)
    for argv, named in ((["verify", cert, "--json", cert], cert),
                        (["verify", cert, scenario, "--json", scenario], scenario),
                        (["verify", cert, "--json", link], cert),
                        (["certify", scenario, "--sectors", "4", "--json", scenario], scenario),
                        (["simulate", scenario, "--plot", scenario], scenario),
                        (["sliding", scenario, "--json", scenario], scenario)):
        code, err = run(capsys, *argv, *overwrite)
        assert_refused(code, err, "expected a file other than the input", str(named))
        assert listing(tmp_path) == before
    assert run(capsys, "verify", cert)[0] == 0  # the certificate is still one


def test_two_outputs_at_one_path_are_refused(tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    out = tmp_path / "both"
    for argv in (["simulate", "example:paper_mass", "--json", out, "--plot", out],
                 ["design", "--force-ref", "100", "--velocity", "0.05", "--env-stiffness", "1e5", "--json", out,
                  "--scenario", out]):
        code, err = run(capsys, *argv, "--overwrite")
        assert_refused(code, err, "expected a file other than the --json output", str(out))
        assert listing(tmp_path) == {}


RACES = {  # a file output, and the computation during which a link may appear at it
    "simulate--json": (["simulate", "example:paper_mass", "--json"], "hybrid.simulate", "simulate"),
    "simulate--plot": (["simulate", "example:paper_mass", "--plot"], "hybrid.simulate", "simulate"),
    "certify--json": (["certify", "example:paper_mass", "--sectors", "4", "--json"],
                      "proofs.certificates.issuers.certify", "certify"),
    "design--scenario": (["design", "--force-ref", "100", "--velocity", "0.05", "--env-stiffness", "1e5", "--scenario"],
                         "analysis.design", "select_parameters"),
}


@pytest.mark.parametrize("case", RACES.values(), ids=list(RACES))
def test_a_link_that_appears_during_the_computation_is_never_written_through(
        tmp_path: Path, capsys: pytest.CaptureFixture, monkeypatch: pytest.MonkeyPatch, case: tuple) -> None:
    """The target is checked again just before the move, and replaced with os.replace."""
    import importlib

    argv, module, function = case
    victim = tmp_path / "victim.txt"
    victim.write_bytes(FOREIGN)
    suffix = ".png" if "--plot" in argv else ".toml" if "--scenario" in argv else ".json"
    target = tmp_path / f"race{suffix}"
    mod = importlib.import_module(module)
    real = getattr(mod, function)

    def racing(*args, **kwargs):
        result = real(*args, **kwargs)
        if target.is_symlink():
            target.unlink()
        target.symlink_to(victim)  # after the early check, before the write
        return result

    monkeypatch.setattr(mod, function, racing)
    code, err = run(capsys, *argv, target)
    assert_refused(code, err, str(target), "found a symbolic link")
    assert listing(tmp_path) == {"victim.txt": FOREIGN, target.name: ("link", str(victim))}
    code, err = run(capsys, *argv, target, "--overwrite")
    assert code != 2, err
    assert victim.read_bytes() == FOREIGN and target.is_file() and not target.is_symlink()
    assert set(listing(tmp_path)) == {"victim.txt", target.name, MANIFEST}


def test_a_refusal_at_the_move_writes_none_of_the_outputs(tmp_path: Path, capsys: pytest.CaptureFixture,
                                                            monkeypatch: pytest.MonkeyPatch) -> None:
    import importlib

    mod = importlib.import_module("hybrid.simulate")  # the module (`hybrid.simulate` is also the function)
    real = mod.simulate

    def racing(*args, **kwargs):
        (tmp_path / "b.png").write_bytes(FOREIGN)
        return real(*args, **kwargs)

    monkeypatch.setattr(mod, "simulate", racing)
    code, err = run(capsys, "simulate", "example:paper_mass", "--json", tmp_path / "a.json",
                    "--plot", tmp_path / "b.png")
    assert_refused(code, err, "--plot", str(tmp_path / "b.png"), "the manifest does not list")
    assert listing(tmp_path) == {"b.png": FOREIGN}  # a.json was not moved in either


# -- symbolic links as subdirectories -----------------------------------------------------------------
def test_overwrite_replaces_a_linked_subdirectory_instead_of_writing_through_it(tmp_path: Path) -> None:
    elsewhere = tmp_path / "T"
    elsewhere.mkdir()
    (elsewhere / "keep").write_bytes(FOREIGN)
    d = tmp_path / "d"
    d.mkdir()
    (d / "sub").symlink_to(elsewhere, target_is_directory=True)
    with pytest.raises(OutputError, match=r"'.*sub' to be a directory or absent, found a symbolic link"):
        with OutputDir("--out", str(d), "reproduce") as stage:
            (stage / "sub").mkdir()
            (stage / "sub" / "x.json").write_text("x\n")
    with OutputDir("--out", str(d), "reproduce", overwrite=True) as stage:
        (stage / "sub").mkdir()
        (stage / "sub" / "x.json").write_text("x\n")
    assert listing(elsewhere) == {"keep": FOREIGN}
    assert (d / "sub").is_dir() and not (d / "sub").is_symlink() and (d / "sub" / "x.json").read_text() == "x\n"
    assert set(manifest(d)["files"]) == {"sub/x.json"}


def test_reproduce_overwrite_replaces_a_linked_certificates_directory(
        tmp_path: Path, capsys: pytest.CaptureFixture, cheap: dict[str, int]) -> None:
    """`ln -s $PWD/T R5/certificates; impswitch reproduce --out R5 --overwrite` leaves T alone."""
    elsewhere = tmp_path / "T"
    elsewhere.mkdir()
    (elsewhere / "keep").write_bytes(b"mine\n")
    d = tmp_path / "R5"
    d.mkdir()
    (d / "certificates").symlink_to(elsewhere, target_is_directory=True)
    before = listing(d)
    code, err = run(capsys, *DIR_COMMANDS["reproduce"].argv(d))
    assert_refused(code, err, str(d / "certificates"), "found a symbolic link")
    assert listing(d) == before and cheap["reproduce"] == 0
    code, err = run(capsys, *DIR_COMMANDS["reproduce"].argv(d), "--overwrite")
    assert code == 0, err
    assert listing(elsewhere) == {"keep": b"mine\n"}
    assert not (d / "certificates").is_symlink() and (d / "certificates" / "paper_mass.json").is_file()
    assert manifest(d)["files"]["certificates/paper_mass.json"]["sha256"] == sha256_file(
        d / "certificates" / "paper_mass.json")


# -- the option itself --------------------------------------------------------------------------------------
@pytest.mark.parametrize("argv", [["simulate", "x"], ["sliding", "x"], ["certify", "x"], ["verify", "c.json"],
                                  ["derive", "--out", "d"],
                                  ["reproduce", "--out", "d"], ["sweep", "x", "--vary", "a=1:2:2", "--out", "d"],
                                  ["arm", "x"], ["design", "--force-ref", "1", "--velocity", "1"], ["tune", "x"]],
                         ids=lambda a: a[0])
def test_every_writing_command_accepts_overwrite(argv: list[str]) -> None:
    parser = build_parser()
    assert parser.parse_args(argv).overwrite is False
    assert parser.parse_args([*argv, "--overwrite"]).overwrite is True
    if argv[0] != "design":
        assert parser.parse_args([*argv, "--force"]).overwrite is True
    else:  # there --force is the deprecated spelling of --force-ref (for one release)
        assert parser.parse_args(argv).force_ref == 1.0
        assert parser.parse_args([*argv[:1], "--force", "2", *argv[3:]]).force_deprecated == 2.0


@pytest.mark.parametrize("foreign", [b'{"my": "config", "gains": [1, 2]}\n', PNG + b"a user's picture"])
def test_a_users_json_object_or_png_is_not_an_earlier_output(tmp_path: Path, capsys: pytest.CaptureFixture,
                                                              foreign: bytes) -> None:
    """Only files marked as outputs of impswitch (the "generator" key, the PNG Software chunk) count."""
    name = "config.json" if foreign.startswith(b"{") else "picture.png"
    target = tmp_path / name
    target.write_bytes(foreign)
    option = "--json" if name.endswith(".json") else "--plot"
    code, err = run(capsys, "simulate", "example:paper_mass", option, str(target))
    assert code == 2 and "--overwrite" in err and target.read_bytes() == foreign


def test_a_file_that_appears_between_the_check_and_its_move_is_not_replaced(tmp_path: Path, monkeypatch) -> None:
    """The second review's race: a user's file created after the final check of every name, while
    the earlier names are being moved, must survive (each name is re-checked just before its move,
    and a new name is placed by a hard link, which fails rather than replace)."""
    from analysis import outputs

    d = tmp_path / "d"
    d.mkdir()
    real_hash = outputs.sha256_file

    def hash_then_race(path: Path) -> str:
        if Path(path).name == "a.csv" and not (d / "b.csv").exists():
            (d / "b.csv").write_bytes(FOREIGN)  # appears after the check, before b.csv is moved
        return real_hash(path)

    monkeypatch.setattr(outputs, "sha256_file", hash_then_race)
    with pytest.raises(OutputError, match="b.csv"):
        with OutputDir("--out", str(d), "sweep") as stage:
            (stage / "a.csv").write_text("mine\n")
            (stage / "b.csv").write_text("mine\n")
    assert (d / "b.csv").read_bytes() == FOREIGN


def test_a_plot_cannot_go_to_standard_output(tmp_path: Path, capsys: pytest.CaptureFixture, monkeypatch) -> None:
    """`--plot -` used to write ./-.png through any symbolic link of that name."""
    monkeypatch.chdir(tmp_path)
    (tmp_path / "victim.txt").write_bytes(FOREIGN)
    (tmp_path / "-.png").symlink_to(tmp_path / "victim.txt")
    code, err = run(capsys, "simulate", "example:paper_mass", "--plot", "-")
    assert code == 2 and "--plot" in err and (tmp_path / "victim.txt").read_bytes() == FOREIGN


def test_a_device_is_named_as_such(capsys: pytest.CaptureFixture) -> None:
    code, err = run(capsys, "simulate", "example:paper_mass", "--json", os.devnull)
    assert code == 2 and "device, pipe or socket" in err
