"""Where the CLI may write: no surprises.

Every output -- a directory (``--out DIR``) or a single file (``--json OUT``, ``--plot OUT.png``,
``--scenario OUT.toml``) -- goes through one mechanism, :class:`OutputDir`: the files are written
into a staging directory ``.impswitch-staging-*`` inside the target's directory, then checked
against the manifest ``.impswitch-manifest.json`` of that directory and only then moved into
place with :func:`os.replace` (which replaces a symbolic link or a file, never writes through
it). A target may be replaced only when the manifest lists it as written by the same command and
its content is unchanged since (same SHA-256). A foreign or modified file, a symbolic link, or a
directory in the way refuses the whole output: nothing is written and the staging directory is
removed. ``--overwrite`` lifts the rule for foreign and modified files and for symbolic links (a
link, at the name or as a subdirectory on the way, is replaced, never written through); the files
are then recorded in the manifest. The names are checked early too, before the computation.

Directory outputs (``--out DIR``)
    :class:`OutputDir` on ``DIR``; the manifest is ``DIR/.impswitch-manifest.json``. Where the
    names are known before the computation, :meth:`OutputDir.check` refuses early.

File outputs (``--json OUT``, ``--plot OUT.png``, ``--scenario OUT.toml``)
    :class:`FileOutputs`: the file outputs of one command, each recorded in the manifest of its
    own directory (``dirname(OUT)/.impswitch-manifest.json``) and committed together. ``-``
    (stdout) is always accepted. A path that is the same file as one of the command's inputs, or
    as another of its outputs, is refused even with ``--overwrite``. The content marks
    (:data:`GENERATOR`, :data:`PNG_METADATA`) are still written, but the manifest decides.

The manifest is a JSON object::

    {"format": "impswitch-output-manifest", "version": 1, "command": "sweep",
     "files": {"sweep.csv": {"sha256": "<64 hex digits>", "size": 1234, "command": "sweep"}, ...}}

``command`` is the last command that wrote into the directory; each file records the command that
wrote it. Paths are relative to the directory, with ``/`` separators.
"""

from __future__ import annotations

import argparse
import hashlib
import json
import math
import os
import shutil
import sys
import tempfile
from collections.abc import Iterable, Mapping, Sequence
from pathlib import Path, PurePosixPath
from types import TracebackType
from typing import Any

from hybrid.errors import ScenarioError

from .errors import OutputError

__all__ = ["write_json", "input_paths", "file_outputs",
           "GENERATOR", "PNG_METADATA", "FIGURE_FORMATS", "figure_format", "save_figure", "OutputError",
           "check_output_dir", "add_overwrite_option",
           "OutputDir", "FileOutputs",
           "MANIFEST", "MANIFEST_FORMAT", "MANIFEST_VERSION", "DERIVE_FILES", "reproduce_files", "sha256_file"]

GENERATOR = "impswitch"
"""The mark of a file output: the ``"generator"`` key of a JSON document, the ``Software`` text
chunk of a PNG (:data:`PNG_METADATA`), the first line ``# impswitch`` of a TOML scenario. It tells
a reader what wrote the file; whether a file may be replaced is decided by the manifest alone."""
PNG_METADATA = {"Software": GENERATOR}
"""``savefig(..., metadata=PNG_METADATA)`` marks a PNG as an output of this package."""

FIGURE_FORMATS = ("png", "svg", "pdf")
"""The formats of ``--plot OUT``, chosen by the extension of ``OUT`` (any case); any other is refused."""
_FIGURE_METADATA = {"png": PNG_METADATA, "svg": {"Creator": GENERATOR, "Date": None},
                    "pdf": {"Creator": GENERATOR, "CreationDate": None}}

MANIFEST = ".impswitch-manifest.json"
MANIFEST_FORMAT = "impswitch-output-manifest"
MANIFEST_VERSION = 1
_STAGING_PREFIX = ".impswitch-staging-"

#: The files of ``impswitch derive`` (``derivations.pdf`` only without ``--no-pdf``).
DERIVE_FILES = ("derivations.tex", "errata.json", "derivations.pdf")

_REPORT_FIGURES = ("fig02_ellipses", "fig03_ellipses", "fig04_quadrant_switching", "fig05_force", "fig06_force",
                   "fig09_force", "fig10_allow", "fig11_skip", "fig12_readjust_paper", "fig12_readjust_midpoint",
                   "fig13_force", "fig14_rebound_mmax", "fig15_rebound_mmin", "fig16_rebound_ffmin",
                   "fig17_rebound_ffmax", "sliding_phase_plane", "certified_decay", "fig08_noise", "arm_payload",
                   "arm_sliding")


def reproduce_files(*, quick: bool, pdf: bool, noise: bool = True, arm: bool = True) -> tuple[str, ...]:
    """The files that ``impswitch reproduce`` writes, relative to ``--out`` (for the early check).

    Parameters
    ----------
    quick, pdf
        The options of the run: ``--quick`` skips the PDF and the robust certificate; ``pdf`` is
        whether the PDF will be compiled (requested and ``pdflatex`` found).
    noise
        Whether the noise study (Fig. 8) runs.
    arm
        Whether the arm's payload study runs (the ``robot`` extra is installed): its figures
        ``arm_payload`` and ``arm_sliding``.

    Returns
    -------
    tuple of str
        Relative paths with ``/`` separators. The final check of :class:`OutputDir` covers every
        file actually written, so a name missing here is still protected (only later).
    """
    names = ["report.md", "report.html", "derivations/derivations.tex", "derivations/errata.json",
             "certificates/paper_mass.json", "certificates/feedforward_band.json"]
    if pdf and not quick:
        names.append("derivations/derivations.pdf")
    if not quick:
        names.append("certificates/paper_mass_robust.json")
        from .tune_spec import COMPARED_SPECS

        names += ["tune/tune_comparison.csv", "tune/tune_comparison.md",
                  *(f"tune/pareto_{spec}.png" for spec in COMPARED_SPECS)]
    for stem in _REPORT_FIGURES:
        if (noise or stem != "fig08_noise") and (arm or stem not in ("arm_payload", "arm_sliding")):
            names += [f"{stem}.png", f"{stem}.csv"]
    return tuple(names)


def add_overwrite_option(parser: argparse.ArgumentParser, *, force_alias: bool = True,
                         help: str | None = None) -> None:
    """Add ``--overwrite`` (and its alias ``--force`` unless ``force_alias`` is false) to ``parser``.

    Parameters
    ----------
    parser
        A subcommand's parser; the flag is stored as ``args.overwrite``.
    force_alias
        ``False`` where ``--force`` means something else (``impswitch design``).
    help
        The help text (default: the common one).
    """
    names = ("--overwrite", "--force") if force_alias else ("--overwrite",)
    parser.add_argument(*names, dest="overwrite", action="store_true",
                        help=help or "replace existing files that are not (unchanged) earlier outputs of this "
                        "command, and symbolic links")


def check_output_dir(option: str, value: str, *, overwrite: bool = False) -> Path:
    """Check that ``value`` can be an output directory and return it as a path.

    Parameters
    ----------
    option
        The option's name, for the message (``"--out"``).
    value
        An existing directory, or a new one in an existing parent.
    overwrite
        Accept a symbolic link to a directory (and write into its target).

    Raises
    ------
    OutputError
        For an empty ``value`` (not the current directory), a symbolic link (unless ``overwrite``),
        a file, a missing parent, or a directory (or parent) that cannot be written.
    """
    if not value.strip():
        raise OutputError(f"{option}: expected a directory, got {value!r}")
    path = Path(value).expanduser()
    if path.is_symlink() and not overwrite:
        raise OutputError(f"{option}: expected a directory, got the symbolic link '{value}' "
                          f"(use --overwrite to write through it)")
    if path.exists() and not path.is_dir():
        raise OutputError(f"{option}: expected a directory, got the file '{value}'")
    if not path.exists() and not path.resolve().parent.is_dir():
        raise OutputError(f"{option}: expected a directory whose parent exists, got '{value}'")
    _check_staging(path if path.exists() else path.resolve().parent,
                   f"{option}: expected a directory that can be written, got '{value}'")
    return path


def _check_staging(where: Path, refusal: str) -> None:
    """That ``where`` takes a staging directory (created and removed at once): found out before the
    work, not after it; :class:`OutputError` ``refusal`` with the system's reason otherwise."""
    try:
        os.rmdir(tempfile.mkdtemp(prefix=_STAGING_PREFIX, dir=where))
    except OSError as err:
        raise OutputError(f"{refusal} ({err.strerror})") from err


def sha256_file(path: str | Path) -> str:
    """The SHA-256 of the file's bytes, as 64 lower-case hex digits."""
    digest = hashlib.sha256()
    with open(path, "rb") as fh:
        for block in iter(lambda: fh.read(1 << 20), b""):
            digest.update(block)
    return digest.hexdigest()


def _valid_name(name: Any) -> bool:
    if not isinstance(name, str) or not name or "\\" in name or "\0" in name:
        return False
    p = PurePosixPath(name)
    return not p.is_absolute() and all(part not in ("", ".", "..") for part in name.split("/")) and name != MANIFEST


def _valid_entry(entry: Any) -> bool:
    return (isinstance(entry, dict) and isinstance(entry.get("sha256"), str) and len(entry["sha256"]) == 64
            and all(c in "0123456789abcdef" for c in entry["sha256"]) and isinstance(entry.get("command"), str))


class _Transaction:
    """``with``: :meth:`commit` when the block succeeds, :meth:`_cleanup` always."""

    def commit(self) -> list[Path]:
        raise NotImplementedError

    def _cleanup(self) -> None:
        raise NotImplementedError

    def __exit__(self, exc_type: type[BaseException] | None, exc: BaseException | None,
                 tb: TracebackType | None) -> None:
        try:
            if exc_type is None:
                self.commit()
        finally:
            self._cleanup()


class OutputDir(_Transaction):
    """A directory output written through a staging directory and committed against its manifest.

    Use it as a context manager; the body writes into the staging directory that ``with`` returns.
    On a normal exit every staged file is checked (:meth:`check`) and, only when all pass, moved
    into ``DIR`` and recorded in the manifest. On an exception, or a refusal, the staging directory
    is removed (and ``DIR`` too when this output created it and it is empty)::

        out = OutputDir("--out", args.out, "sweep", overwrite=args.overwrite)
        out.check(["sweep.csv"])            # fail fast, before the computation
        with out as stage:
            result.write_csv(stage / "sweep.csv")
        print(out.final(stage / "sweep.csv"))

    Parameters
    ----------
    option
        The option's name, for the messages (``"--out"``).
    value
        The directory: an existing one, or a new one in an existing parent.
    command
        The writing command (``"sweep"``): a file may be replaced only when the manifest records it
        as written by this command.
    overwrite
        Replace foreign and modified files and symbolic links too (and accept a symbolic link as
        ``DIR``, written through). A symbolic link as a subdirectory on the way is replaced by a
        real directory, never written through. Directories in the way are refused regardless.

    Raises
    ------
    OutputError
        From the constructor when ``value`` cannot be an output directory or holds a manifest that
        is not one (unless ``overwrite``).
    """

    def __init__(self, option: str, value: str, command: str, *, overwrite: bool = False) -> None:
        self._setup(option, check_output_dir(option, value, overwrite=overwrite), command, overwrite)
        self._prune = True  # DIR is this command's output: its earlier outputs not rewritten are stale

    @classmethod
    def _of_files(cls, option: str, directory: Path, command: str, overwrite: bool) -> OutputDir:
        """The existing directory of file outputs (see :class:`FileOutputs`), accepted as it is."""
        self = cls.__new__(cls)
        self._setup(option, directory, command, overwrite)
        return self

    def _setup(self, option: str, path: Path, command: str, overwrite: bool) -> None:
        self.option, self.command, self.overwrite = option, command, overwrite
        self.path = path
        self.staging: Path | None = None
        self.written: list[Path] = []
        self._created = False
        self._options: dict[str, str] = {}  # name -> its option, for file outputs
        self._manifest = self._read_manifest()
        self._prune = False  # a directory of file outputs holds independent runs: keep them all

    # -- the manifest -----------------------------------------------------------------------------
    @property
    def manifest_path(self) -> Path:
        """``DIR/.impswitch-manifest.json``."""
        return self.path / MANIFEST

    def _refuse(self, what: str, expected: str, found: str, *, hint: bool = True,
                name: str | None = None) -> OutputError:
        tail = " (use --overwrite to replace it)" if hint else ""
        option = self._options.get(name, self.option) if name is not None else self.option
        return OutputError(f"{option}: expected '{what}' to be {expected}, found {found}{tail}")

    def _read_manifest(self) -> dict[str, dict[str, Any]]:
        path = self.manifest_path
        if path.is_symlink():
            if self.overwrite:
                return {}
            raise self._refuse(str(path), f"the manifest of {self.option} (a regular file)", "a symbolic link")
        if not path.exists():
            return {}
        if not path.is_file():
            raise self._refuse(str(path), f"the manifest of {self.option} (a regular file)", "a directory",
                               hint=False)
        try:
            doc = json.loads(path.read_text(encoding="utf-8"))
        except (OSError, UnicodeDecodeError, json.JSONDecodeError):
            doc = None
        files = doc.get("files") if isinstance(doc, dict) else None
        ok = (isinstance(doc, dict) and doc.get("format") == MANIFEST_FORMAT and doc.get("version") == MANIFEST_VERSION
              and isinstance(files, dict) and all(_valid_name(k) and _valid_entry(v) for k, v in files.items()))
        if not ok:
            if self.overwrite:
                return {}
            raise self._refuse(str(path), f"an impswitch manifest ({MANIFEST_FORMAT} version {MANIFEST_VERSION})",
                               "a file that is not one")
        return dict(files)

    # -- checks -----------------------------------------------------------------------------------
    def check(self, names: Iterable[str]) -> None:
        """Refuse unless every name may be written: absent, or an unchanged earlier output.

        Parameters
        ----------
        names
            Paths relative to ``DIR`` with ``/`` separators (``"derivations/errata.json"``).

        Raises
        ------
        OutputError
            Naming the first file that may not be replaced, what was expected and what was found.
        """
        for name in names:
            self._check_one(name)

    def _check_one(self, name: str) -> None:
        if not _valid_name(name):
            raise OutputError(f"{self._options.get(name, self.option)}: expected a file name inside the directory "
                              f"'{self.path}', got '{name}'")
        parts = name.split("/")
        current = self.path
        for part in parts[:-1]:
            current = current / part
            if current.is_symlink():
                if not self.overwrite:
                    raise self._refuse(str(current), "a directory or absent", "a symbolic link", name=name)
            elif current.exists() and not current.is_dir():
                raise self._refuse(str(current), "a directory or absent", "a file", hint=False, name=name)
        target = self.path / name
        expected = (f"absent or an unchanged earlier output of `impswitch {self.command}` (listed in "
                    f"{self.manifest_path})")
        if target.is_symlink():
            if not self.overwrite:
                raise self._refuse(str(target), expected, "a symbolic link", name=name)
            return
        if not target.exists():
            return
        if not target.is_file():
            found = "a directory" if target.is_dir() else "a device, pipe or socket (not a regular file)"
            raise self._refuse(str(target), expected, found, hint=False, name=name)
        if self.overwrite:
            return
        entry = self._manifest.get(name)
        if entry is None:
            raise self._refuse(str(target), expected, "a file that the manifest does not list", name=name)
        if entry["command"] != self.command:
            raise self._refuse(str(target), expected, f"an output of `impswitch {entry['command']}`", name=name)
        if sha256_file(target) != entry["sha256"]:
            raise self._refuse(str(target), expected, "a file modified since it was written (its sha256 differs "
                               "from the manifest's)", name=name)

    # -- staging and commit -----------------------------------------------------------------------
    def __enter__(self) -> Path:
        if not self.path.exists():
            self.path.mkdir()
            self._created = True
        self.staging = Path(tempfile.mkdtemp(prefix=_STAGING_PREFIX, dir=self.path))
        return self.staging

    def final(self, staged: str | Path) -> Path:
        """The place in ``DIR`` of a file written at ``staged`` in the staging directory."""
        assert self.staging is not None, "final() needs the staging directory of `with`"
        return self.path / Path(staged).relative_to(self.staging)

    def stream(self, stream: Any) -> Any:
        """``stream`` (a text stream or ``None``) with the staging directory's path written as ``DIR``'s.

        For progress messages written while the command works in the staging directory.
        """
        return None if stream is None else _Rewriting(stream, self)

    def _staged_files(self) -> list[str]:
        assert self.staging is not None
        names = []
        for root, dirs, files in os.walk(self.staging):
            dirs.sort()
            for f in sorted(files):
                rel = (Path(root) / f).relative_to(self.staging)
                if (Path(root) / f).is_symlink():
                    raise OutputError(f"{self.option}: expected regular files from `impswitch {self.command}`, "
                                      f"got the symbolic link '{rel.as_posix()}'")
                names.append(rel.as_posix())
        return names

    def commit(self) -> list[Path]:
        """Check every staged file, then move them all into ``DIR`` and update the manifest.

        Returns
        -------
        list of Path
            The files written in ``DIR``.

        Raises
        ------
        OutputError
            If a target may not be replaced (nothing is moved).
        """
        return self._move(self._prepare())

    def _prepare(self) -> list[str]:
        """The staged names, each checked against the manifest as it is now (nothing moved)."""
        assert self.staging is not None, "commit() needs the staging directory of `with`"
        names = self._staged_files()
        self._manifest = self._read_manifest()  # as it is now, not as it was before the computation
        self.check(names)
        return names

    def _make_dirs(self, name: str) -> None:
        """The subdirectories on the way to ``name``: missing ones created, a symbolic link (accepted
        by the check only with ``overwrite``) replaced by a real directory, never followed."""
        current = self.path
        for part in name.split("/")[:-1]:
            current = current / part
            if current.is_symlink():
                current.unlink()
            if not current.is_dir():
                current.mkdir()

    def _move(self, names: list[str]) -> list[Path]:
        assert self.staging is not None
        entries: dict[str, dict[str, Any]] = {}
        pruned: set[str] = set()
        try:
            for name in names:
                src, dst = self.staging / name, self.path / name
                entry = {"sha256": sha256_file(src), "size": src.stat().st_size, "command": self.command}
                self._make_dirs(name)
                self.check([name])  # again, just before the move: a file may have appeared since
                _place(src, dst)
                entries[name] = entry
                self.written.append(dst)
            if self._prune:
                pruned = self._remove_stale(entries)
        finally:  # record what was moved, even when a move failed half-way
            kept = {n: e for n, e in self._manifest.items()
                    if n not in entries and n not in pruned and _is_regular(self.path, n)}
            doc = {"format": MANIFEST_FORMAT, "version": MANIFEST_VERSION, "command": self.command,
                   "files": dict(sorted({**kept, **entries}.items()))}
            tmp = self.staging / MANIFEST
            tmp.write_text(json.dumps(doc, indent=1) + "\n", encoding="utf-8")
            os.replace(tmp, self.manifest_path)
        return list(self.written)

    def _remove_stale(self, written: Mapping[str, Any]) -> set[str]:
        """Remove this command's earlier outputs that this run did not write (a heatmap of a metric
        no longer asked for, the PDF of a run with ``--no-pdf``), so that ``DIR`` holds one run's
        outputs: only files the manifest lists as this command's and unchanged since (a file edited
        by the user stays, and so does everything else); their emptied subdirectories go too."""
        removed: set[str] = set()
        for name, entry in self._manifest.items():
            if name in written or entry["command"] != self.command or not _is_regular(self.path, name):
                continue
            path = self.path / name
            if sha256_file(path) != entry["sha256"]:
                continue
            path.unlink()
            removed.add(name)
            parent = path.parent
            while parent != self.path and not any(parent.iterdir()):
                parent.rmdir()
                parent = parent.parent
        return removed

    def _cleanup(self) -> None:
        if self.staging is not None and self.staging.exists():
            shutil.rmtree(self.staging, ignore_errors=True)
        if self._created and self.path.is_dir() and not any(self.path.iterdir()):
            self.path.rmdir()


def _place(src: Path, dst: Path) -> None:
    """Move ``src`` to ``dst``: a new name by a hard link, which fails if a file appeared there
    (no replacement by surprise), an existing name (already checked) by :func:`os.replace`."""
    if not os.path.lexists(dst):
        try:
            os.link(src, dst)
        except FileExistsError as err:
            raise OutputError(f"--out: expected '{dst}' to be absent, found a file created while impswitch was "
                              "writing (nothing replaced)") from err
        except OSError:  # no hard links on this file system
            os.replace(src, dst)
        else:
            os.unlink(src)
        return
    os.replace(src, dst)


def _is_regular(root: Path, name: str) -> bool:
    """Whether ``root/name`` is a regular file reached without a symbolic link under ``root``."""
    current = root
    for part in name.split("/"):
        current = current / part
        if current.is_symlink():
            return False
    return current.is_file()


def _same_file(a: Path, b: Path) -> bool:
    try:
        if os.path.realpath(a) == os.path.realpath(b):
            return True
        return a.exists() and b.exists() and os.path.samefile(a, b)
    except OSError:
        return False


class FileOutputs(_Transaction):
    """The file outputs of one command (``--json OUT``, ``--plot OUT.png``, ...), written safely.

    Each output is recorded in the manifest of its own directory (``dirname(OUT)``), by the
    mechanism of :class:`OutputDir`: :meth:`add` checks a path before the computation; inside
    ``with`` the command writes to :meth:`target` (a file in a staging directory next to ``OUT``);
    on a normal exit every output is checked again and, only when all pass, moved into place with
    :func:`os.replace` (a symbolic link that appeared in the meantime is replaced, never written
    through) and recorded::

        outs = FileOutputs("certify", overwrite=args.overwrite, inputs=[args.scenario])
        outs.add("--json", args.json)       # refuses early
        ...                                 # the computation
        with outs:
            write_json(doc, outs.target("--json"))

    Parameters
    ----------
    command
        The writing command (``"certify"``): an existing file may be replaced only when the manifest
        of its directory lists it as written by this command, unchanged since.
    overwrite
        Replace foreign and modified files and symbolic links too.
    inputs
        The files the command reads: an output that is the same file as one of them is refused,
        even with ``overwrite``.
    """

    def __init__(self, command: str, *, overwrite: bool = False, inputs: Iterable[str | Path] = ()) -> None:
        self.command, self.overwrite = command, overwrite
        self.inputs = [Path(p).expanduser() for p in inputs]
        self._values: dict[str, str] = {}  # option -> value as given
        self._where: dict[str, tuple[OutputDir, str]] = {}  # option -> (its directory, name)
        self._dirs: dict[str, OutputDir] = {}
        self.written: list[Path] = []

    def add(self, option: str, value: str | None) -> None:
        """Check the output ``option`` (``"--json"``) with the path ``value`` before the work.

        ``None`` (not given) and ``"-"`` (stdout) are accepted, except ``--plot -`` (a PNG).

        Raises
        ------
        OutputError
            For the same file as an input or another output (always), a path in a missing
            directory, a directory, or an existing file that is not an unchanged earlier output of
            the command, or a symbolic link (these two unless ``overwrite``).
        """
        if value == "-" and option == "--plot":
            raise OutputError("--plot: expected a file path, got '-' (a figure is not written to standard output)")
        self._values[option] = "-" if value == "-" else value or ""
        if value is None or value == "-":
            return
        path = Path(value).expanduser()
        for given in self.inputs:
            if _same_file(path, given):
                raise OutputError(f"{option}: expected a file other than the input '{given}', got '{value}' "
                                  f"(an input is never replaced, not even with --overwrite)")
        for other, (out, name) in self._where.items():
            if _same_file(path, out.path / name):
                raise OutputError(f"{option}: expected a file other than the {other} output, got '{value}'")
        if option == "--plot":
            figure_format(option, value)  # refused before the work
        parent = path.parent
        if not parent.is_dir():
            raise OutputError(f"{option}: expected a path in an existing directory, got '{value}'")
        # the staging directory goes next to the output
        _check_staging(parent, f"{option}: expected a path in a writable directory, got '{value}'")
        key = os.path.realpath(parent)
        out = self._dirs.get(key)
        if out is None:
            out = self._dirs[key] = OutputDir._of_files(option, parent, self.command, self.overwrite)
        out._options[path.name] = option
        out._check_one(path.name)
        self._where[option] = (out, path.name)

    def target(self, option: str) -> str:
        """Where the command writes ``option`` inside ``with``: ``"-"``, or a staged file."""
        value = self._values.get(option, "")
        if value == "-" or option not in self._where:
            return value
        out, name = self._where[option]
        assert out.staging is not None, "target() needs `with`"
        return str(out.staging / name)

    def __enter__(self) -> FileOutputs:
        try:
            for out in self._dirs.values():
                out.__enter__()
        except BaseException:
            self._cleanup()
            raise
        return self

    def commit(self) -> list[Path]:
        """Check every written output, then move them all into place (see :meth:`OutputDir.commit`)."""
        prepared = [(out, out._prepare()) for out in self._dirs.values()]  # every check before the first move
        for out, names in prepared:
            if names:
                self.written += out._move(names)
        return list(self.written)

    def _cleanup(self) -> None:
        for out in self._dirs.values():
            out._cleanup()


class _Rewriting:
    """A text stream that writes the final paths of an :class:`OutputDir` for its staging paths."""

    def __init__(self, stream: Any, out: OutputDir) -> None:
        self._stream, self._out = stream, out

    def write(self, text: str) -> int:
        if self._out.staging is not None:
            text = text.replace(str(self._out.staging), str(self._out.path))
        return self._stream.write(text)

    def flush(self) -> None:
        self._stream.flush()


# -- what the commands call ------------------------------------------------------------------------
def figure_format(option: str, path: str | Path) -> str:
    """The format of the figure file ``path``, one of :data:`FIGURE_FORMATS`, from its extension.

    Raises
    ------
    OutputError
        For any other extension, or none: a figure is never written in a format its name does not say.
    """
    fmt = Path(path).suffix.lower().removeprefix(".")
    if fmt not in FIGURE_FORMATS:
        raise OutputError(f"{option}: expected a file name ending in .png, .svg or .pdf (the figure's format), "
                          f"got '{path}'")
    return fmt


def save_figure(fig: Any, path: str | Path, *, dpi: int = 110) -> Path:
    """Save the matplotlib figure ``fig`` to ``path`` in the format of its extension, marked as an output.

    Raises
    ------
    OutputError
        For an extension other than those of :data:`FIGURE_FORMATS` (see :func:`figure_format`).
    """
    fmt = figure_format("--plot", path)
    fig.savefig(path, dpi=dpi, format=fmt, metadata=_FIGURE_METADATA[fmt])
    return Path(path)


def _json_default(obj: Any) -> Any:
    raise TypeError(f"not JSON serialisable: {type(obj).__name__}")


def _strict(obj: Any) -> Any:
    """Replace non-finite floats by None so that the output is strict JSON."""
    if isinstance(obj, float) and not math.isfinite(obj):
        return None
    if isinstance(obj, dict):
        return {k: _strict(v) for k, v in obj.items()}
    if isinstance(obj, list | tuple):
        return [_strict(v) for v in obj]
    return obj


def write_json(doc: dict, target: str) -> None:
    """Write ``doc`` as strict JSON, marked ``"generator": "impswitch <version>"`` (an output)."""
    from importlib.metadata import PackageNotFoundError, version

    try:
        mark = f"{GENERATOR} {version('impedance-switching')}"
    except PackageNotFoundError:  # a source checkout that is not installed
        mark = GENERATOR
    text = json.dumps(_strict({"generator": mark, **doc}), indent=2, default=_json_default, allow_nan=False) + "\n"
    if target == "-":
        sys.stdout.write(text)
    else:
        Path(target).write_text(text, encoding="utf-8")


def input_paths(*args: str | None) -> list[Path]:
    """The files behind the command's inputs (a path, or ``example:NAME``), to refuse them as outputs."""
    from .examples_index import example_path

    paths = []
    for arg in args:
        if arg is None:
            continue
        if not arg.startswith("example:"):
            paths.append(Path(arg))
            continue
        try:
            paths.append(example_path(arg.removeprefix("example:")))
        except ScenarioError:  # reported when the scenario is read
            pass
    return paths


def file_outputs(command: str, args: argparse.Namespace, *options: tuple[str, str | None],
                 inputs: Sequence[str | None] = ()) -> FileOutputs:
    """The file outputs ``(option, path)`` of ``command``, checked before the work; write them inside
    ``with`` to ``.target(option)`` (see :class:`analysis.outputs.FileOutputs`)."""
    outs = FileOutputs(command, overwrite=getattr(args, "overwrite", False), inputs=input_paths(*inputs))
    for option, value in options:
        outs.add(option, value)
    return outs
