"""Where the CLI may write: no surprises.

File outputs (``--json OUT``, ``--plot OUT.png``, ``--scenario OUT.toml``)
    A path is accepted when it is ``-`` (stdout), a new file in an existing directory, or an
    existing file that is already an output of the same kind (a JSON object, a PNG image, a TOML
    file written by ``impswitch``). Anything else -- a directory, a symbolic link, or a file that
    is not such an output (a scenario, a source file, ...) -- is refused with a one-line error
    unless ``--overwrite`` is given (:func:`check_output_file`).

Directory outputs (``--out DIR``)
    A command writes its files into a staging directory inside ``DIR`` (:class:`OutputDir`).
    When it has finished, every file is checked against the manifest ``DIR/.impswitch-manifest.json``
    and only then moved into place with :func:`os.replace`. A target may be replaced only when
    the manifest lists it as written by the same command and its content is unchanged since
    (same SHA-256). A foreign or modified file, a symbolic link, or a directory in the way refuses
    the whole output: nothing is written and the staging directory is removed. ``--overwrite``
    lifts the rule for foreign and modified files and for symbolic links (a link inside ``DIR`` is
    replaced, not written through); the files are then recorded in the manifest. Where the names
    are known before the computation, :meth:`OutputDir.check` refuses early.

The manifest is a JSON object::

    {"format": "impswitch-output-manifest", "version": 1, "command": "sweep",
     "files": {"sweep.csv": {"sha256": "<64 hex digits>", "size": 1234, "command": "sweep"}, ...}}

``command`` is the last command that wrote into ``DIR``; each file records the command that wrote
it. Paths are relative to ``DIR``, with ``/`` separators.
"""

from __future__ import annotations

import argparse
import hashlib
import json
import os
import shutil
import tempfile
from collections.abc import Iterable
from pathlib import Path, PurePosixPath
from types import TracebackType
from typing import Any

from .errors import OutputError

__all__ = ["GENERATOR", "PNG_METADATA", "OutputError", "check_output_file", "check_output_dir", "add_overwrite_option",
           "OutputDir",
           "MANIFEST", "MANIFEST_FORMAT", "MANIFEST_VERSION", "DERIVE_FILES", "reproduce_files", "sha256_file"]

_PNG = b"\x89PNG\r\n\x1a\n"
GENERATOR = "impswitch"
"""The mark of a file output: the ``"generator"`` key of a JSON document, the ``Software`` text
chunk of a PNG (:data:`PNG_METADATA`), the first line ``# impswitch`` of a TOML scenario. A file
without it is foreign (a user's ``config.json`` is a JSON object too) and is never replaced
without ``--overwrite``."""
PNG_METADATA = {"Software": GENERATOR}
"""``savefig(..., metadata=PNG_METADATA)`` marks a PNG as an output of this package."""

MANIFEST = ".impswitch-manifest.json"
MANIFEST_FORMAT = "impswitch-output-manifest"
MANIFEST_VERSION = 1
_STAGING_PREFIX = ".impswitch-staging-"

#: The files of ``impswitch derive`` (``derivations.pdf`` only without ``--no-pdf``).
DERIVE_FILES = ("derivations.tex", "errata.json", "derivations.pdf")

_REPORT_FIGURES = ("fig02_ellipses", "fig03_ellipses", "fig04_quadrant_switching", "fig05_force", "fig06_force",
                   "fig09_force", "fig10_allow", "fig11_skip", "fig12_readjust_paper", "fig12_readjust_midpoint",
                   "fig13_force", "fig14_rebound_mmax", "fig15_rebound_mmin", "fig16_rebound_ffmin",
                   "fig17_rebound_ffmax", "sliding_phase_plane", "certified_decay", "fig08_noise")


def reproduce_files(*, quick: bool, pdf: bool, noise: bool = True) -> tuple[str, ...]:
    """The files that ``impswitch reproduce`` writes, relative to ``--out`` (for the early check).

    Parameters
    ----------
    quick, pdf
        The options of the run: ``--quick`` skips the PDF and the robust certificate; ``pdf`` is
        whether the PDF will be compiled (requested and ``pdflatex`` found).
    noise
        Whether the noise study (Fig. 8) runs.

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
    for stem in _REPORT_FIGURES:
        if noise or stem != "fig08_noise":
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


def _is_output(path: Path, kind: str) -> bool:
    try:
        head = path.read_bytes()[:4096] if kind != "json" else path.read_bytes()
    except OSError:
        return False
    if kind == "png":
        return (path.suffix.lower() == ".png" and head.startswith(_PNG)
                and b"tEXtSoftware\x00" + GENERATOR.encode() in head)
    if kind == "json":
        if path.suffix.lower() != ".json":
            return False
        try:
            doc = json.loads(head.decode("utf-8"))
            return isinstance(doc, dict) and str(doc.get("generator", "")).startswith(GENERATOR)
        except (UnicodeDecodeError, json.JSONDecodeError):
            return False
    if kind == "toml":
        return path.suffix.lower() == ".toml" and head.startswith(b"# impswitch ")
    return False


def check_output_file(option: str, value: str | None, kind: str, *, overwrite: bool = False) -> None:
    """Refuse an unsafe path for a file output.

    Parameters
    ----------
    option
        The option's name, for the message (``"--json"``).
    value
        The path given, ``"-"`` (stdout) or ``None`` (not given): both always accepted.
    kind
        ``"json"``, ``"png"`` or ``"toml"``: what an earlier output looks like.
    overwrite
        Accept any existing file and write through a symbolic link.

    Raises
    ------
    OutputError
        For a symbolic link or a file that is not an earlier output of ``kind`` (unless
        ``overwrite``), a directory, or a path in a missing directory.
    """
    if value is None or value == "-":
        return
    path = Path(value).expanduser()
    if path.is_symlink() and not overwrite:
        raise OutputError(f"{option}: expected a regular file path, got the symbolic link '{value}' "
                          f"(use --overwrite to write through it)")
    if path.is_dir():
        raise OutputError(f"{option}: expected a file path, got the directory '{value}'")
    if not path.resolve().parent.is_dir():
        raise OutputError(f"{option}: expected a path in an existing directory, got '{value}'")
    if path.exists() and not overwrite and not _is_output(path, kind):
        raise OutputError(f"{option}: expected a new file or an earlier {kind.upper()} output, got the existing "
                          f"file '{value}' (use --overwrite to replace it)")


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
        For a symbolic link (unless ``overwrite``), a file, or a missing parent.
    """
    path = Path(value).expanduser()
    if path.is_symlink() and not overwrite:
        raise OutputError(f"{option}: expected a directory, got the symbolic link '{value}' "
                          f"(use --overwrite to write through it)")
    if path.exists() and not path.is_dir():
        raise OutputError(f"{option}: expected a directory, got the file '{value}'")
    if not path.exists() and not path.resolve().parent.is_dir():
        raise OutputError(f"{option}: expected a directory whose parent exists, got '{value}'")
    return path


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


class OutputDir:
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
        ``DIR``, written through). Directories in the way are refused regardless.

    Raises
    ------
    OutputError
        From the constructor when ``value`` cannot be an output directory or holds a manifest that
        is not one (unless ``overwrite``).
    """

    def __init__(self, option: str, value: str, command: str, *, overwrite: bool = False) -> None:
        self.option, self.command, self.overwrite = option, command, overwrite
        self.path = check_output_dir(option, value, overwrite=overwrite)
        self.staging: Path | None = None
        self.written: list[Path] = []
        self._created = False
        self._manifest = self._read_manifest()

    # -- the manifest -----------------------------------------------------------------------------
    @property
    def manifest_path(self) -> Path:
        """``DIR/.impswitch-manifest.json``."""
        return self.path / MANIFEST

    def _refuse(self, what: str, expected: str, found: str, *, hint: bool = True) -> OutputError:
        tail = " (use --overwrite to replace it)" if hint else ""
        return OutputError(f"{self.option}: expected '{what}' to be {expected}, found {found}{tail}")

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
            raise OutputError(f"{self.option}: expected a file name inside the directory, got '{name}'")
        parts = name.split("/")
        current = self.path
        for part in parts[:-1]:
            current = current / part
            if current.is_symlink():
                if not self.overwrite:
                    raise self._refuse(str(current), "a directory or absent", "a symbolic link")
            elif current.exists() and not current.is_dir():
                raise self._refuse(str(current), "a directory or absent", "a file", hint=False)
        target = self.path / name
        expected = (f"absent or an unchanged earlier output of `impswitch {self.command}` (listed in "
                    f"{self.manifest_path})")
        if target.is_symlink():
            if not self.overwrite:
                raise self._refuse(str(target), expected, "a symbolic link")
            return
        if not target.exists():
            return
        if not target.is_file():
            raise self._refuse(str(target), expected, "a directory", hint=False)
        if self.overwrite:
            return
        entry = self._manifest.get(name)
        if entry is None:
            raise self._refuse(str(target), expected, "a file that the manifest does not list")
        if entry["command"] != self.command:
            raise self._refuse(str(target), expected, f"an output of `impswitch {entry['command']}`")
        if sha256_file(target) != entry["sha256"]:
            raise self._refuse(str(target), expected, "a file modified since it was written (its sha256 differs "
                               "from the manifest's)")

    # -- staging and commit -----------------------------------------------------------------------
    def __enter__(self) -> Path:
        if not self.path.exists():
            self.path.mkdir()
            self._created = True
        self.staging = Path(tempfile.mkdtemp(prefix=_STAGING_PREFIX, dir=self.path))
        return self.staging

    def __exit__(self, exc_type: type[BaseException] | None, exc: BaseException | None,
                 tb: TracebackType | None) -> None:
        try:
            if exc_type is None:
                self.commit()
        finally:
            self._cleanup()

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
        assert self.staging is not None, "commit() needs the staging directory of `with`"
        names = self._staged_files()
        self._manifest = self._read_manifest()  # as it is now, not as it was before the computation
        self.check(names)
        entries = {n: e for n, e in self._manifest.items() if (self.path / n).is_file()}
        try:
            for name in names:
                src, dst = self.staging / name, self.path / name
                entry = {"sha256": sha256_file(src), "size": src.stat().st_size, "command": self.command}
                dst.parent.mkdir(parents=True, exist_ok=True)
                os.replace(src, dst)
                entries[name] = entry
                self.written.append(dst)
        finally:  # record what was moved, even when a move failed half-way
            doc = {"format": MANIFEST_FORMAT, "version": MANIFEST_VERSION, "command": self.command,
                   "files": dict(sorted(entries.items()))}
            tmp = self.staging / MANIFEST
            tmp.write_text(json.dumps(doc, indent=1) + "\n", encoding="utf-8")
            os.replace(tmp, self.manifest_path)
        return list(self.written)

    def _cleanup(self) -> None:
        if self.staging is not None and self.staging.exists():
            shutil.rmtree(self.staging, ignore_errors=True)
        if self._created and self.path.is_dir() and not any(self.path.iterdir()):
            self.path.rmdir()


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
